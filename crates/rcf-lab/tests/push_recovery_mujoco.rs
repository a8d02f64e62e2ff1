//! The push-recovery behaviour tests of `motion_control.rs` on MuJoCo (the `mujoco` feature,
//! `matched` contact): the same functions ([`support`]), the same pushes and thresholds.
#![cfg(feature = "mujoco")]

#[path = "support/push_recovery.rs"]
mod support;

use rcf_lab::engines::EngineChoice;
use rcf_mujoco::ContactPreset;

const MUJOCO: EngineChoice = EngineChoice::Mujoco(ContactPreset::Matched);

#[test]
fn push_recovery_reduces_the_yaw_displacement_by_a_quarter_on_mujoco() {
    support::yaw_displacement_reduced_by_a_quarter(MUJOCO);
}

#[test]
fn push_recovery_holds_a_forward_push_that_fells_the_trot_without_it_on_mujoco() {
    support::forward_push_held_that_fells_the_trot_without_it(MUJOCO);
}

#[test]
fn push_recovery_holds_300_n_lateral_pushes_that_fell_the_trot_without_it_on_mujoco() {
    support::lateral_300_n_held_that_fells_the_trot_without_it(MUJOCO);
}
