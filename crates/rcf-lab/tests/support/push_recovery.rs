//! The push-recovery behaviour tests, one function per behaviour, generic over the physics
//! engine: `motion_control.rs` runs them on rcf-sim, `push_recovery_mujoco.rs` on MuJoCo (the
//! `mujoco` feature), with the same pushes and the same thresholds.

use rcf_control::controller::ControllerParams;
use rcf_lab::engines::EngineChoice;
use rcf_lab::experiments::{push_once_on, PushOutcome, PushSpec};
use rcf_sim::SimConfig;

/// The default controller with push recovery on or off (kinematic adjustment on).
pub fn with_pr(enabled: bool) -> ControllerParams {
    let mut p = ControllerParams::default();
    p.push_recovery.enabled = enabled;
    p
}

/// One push trial on `engine` (the default simulator configuration).
pub fn push(engine: EngineChoice, params: ControllerParams, spec: &PushSpec) -> PushOutcome {
    push_once_on(engine, params, SimConfig::default(), spec).unwrap()
}

/// Table I (issue #12's criterion): push recovery turns the trot at least 25 % less than without
/// it under a 1 s yaw torque, at 100 N·m from both pairs' swing starts and at 150 and 200 N·m from
/// LF–RH's (`rcf reproduce`: 3.9° / 34.0° and 1.2° / 34.1° at 100 N·m, 17.2° / 62.0° at 200). Not
/// asserted where it is not met: 200 N·m from RF–LH (51.0° / 63.6°) and 300 N·m, whose balancing
/// footholds lie beyond the ±0.25 m clamp.
pub fn yaw_displacement_reduced_by_a_quarter(engine: EngineChoice) {
    for (t, pairs) in [(100.0, &[0, 1][..]), (150.0, &[0][..]), (200.0, &[0][..])] {
        for &pair_leg in pairs {
            let s = PushSpec { pair_leg, ..PushSpec::yaw(t) };
            let on = push(engine, with_pr(true), &s);
            let off = push(engine, with_pr(false), &s);
            eprintln!(
                "{}: yaw {t} N·m, pair {pair_leg}: PR on {:.1}° (fell {}), off {:.1}° (fell {})",
                engine.name(),
                on.yaw_displacement.to_degrees(),
                on.fell,
                off.yaw_displacement.to_degrees(),
                off.fell
            );
            assert!(!on.fell && !off.fell);
            assert!(on.yaw_displacement.abs() <= 0.75 * off.yaw_displacement.abs(), "{t} N·m, pair {pair_leg}");
        }
    }
}

/// The robustness map's forward cost is gone (issue #12): a 1 s forward push of 250 N at the
/// trunk's rear face, from either pair's swing start, is held with push recovery (the sagittal
/// capture point with the sustained-push term) and fells the trot without it (`push_table lateral
/// --direction 0`, noiseless and 3 noise seeds: held 250 N in all 8 trials with, in none without;
/// `rcf sweep --directions 8 --phases 2`, 0°: 344 N held with, 203 N without).
pub fn forward_push_held_that_fells_the_trot_without_it(engine: EngineChoice) {
    for pair_leg in [0, 1] {
        let s = PushSpec { pair_leg, ..PushSpec::along(250.0, 0.0) };
        let on = push(engine, with_pr(true), &s);
        let off = push(engine, with_pr(false), &s);
        eprintln!("{}: forward 250 N, pair {pair_leg}: fell with PR {}, without {}", engine.name(), on.fell, off.fell);
        assert!(!on.fell, "PR on, pair {pair_leg}");
        assert!(off.fell, "PR off, pair {pair_leg}");
    }
}

/// Lateral pushes of 1 s at the trunk's side centre, from the start of swing of either pair: with
/// push recovery (and the kinematic adjustment) the trot holds 300 N; without push recovery, with or
/// without the kinematic adjustment, it falls (`push_table lateral`: without push recovery 250 N is
/// held with the kinematic adjustment, not without it).
pub fn lateral_300_n_held_that_fells_the_trot_without_it(engine: EngineChoice) {
    let mut neither = with_pr(false);
    neither.kinematic_adjustment = false;
    for pair_leg in [0, 1] {
        let s = PushSpec { pair_leg, ..PushSpec::lateral(300.0) };
        let fell = |p: ControllerParams| push(engine, p, &s).fell;
        let (on, off, none) = (fell(with_pr(true)), fell(with_pr(false)), fell(neither));
        eprintln!("{}: lateral 300 N, pair {pair_leg}: fell PR on {on}, PR off {off}, neither {none}", engine.name());
        assert!(!on, "PR on, pair {pair_leg}");
        assert!(off, "PR off, pair {pair_leg}");
        assert!(none, "PR off, KA off, pair {pair_leg}");
    }
}
