//! The push-recovery behaviour tests, one function per behaviour, generic over the physics
//! engine: `motion_control.rs` runs them on rcf-sim, `push_recovery_mujoco.rs` on MuJoCo (the
//! `mujoco` feature), with the same pushes and the same thresholds.

use rcf_control::controller::ControllerParams;
use rcf_lab::engines::EngineChoice;
use rcf_lab::experiments::{push_once_on, PushOutcome, PushSpec};
use rcf_sim::{SensorConfig, SimConfig};

/// The default controller with push recovery on or off (kinematic adjustment on).
pub fn with_pr(enabled: bool) -> ControllerParams {
    let mut p = ControllerParams::default();
    p.push_recovery.enabled = enabled;
    p
}

/// The sensor configurations the count tests run over, with their seeds: ideal sensors (seed 0)
/// and typical noise with seeds 1–3.
pub fn ideal_and_noisy_sensors() -> impl Iterator<Item = (u64, SimConfig)> {
    (0..=3).map(|seed| {
        let sensors = if seed == 0 { SensorConfig::default() } else { SensorConfig::typical() };
        (seed, SimConfig { sensors, seed, ..SimConfig::default() })
    })
}

/// One push trial on `engine` (the default simulator configuration).
pub fn push(engine: EngineChoice, params: ControllerParams, spec: &PushSpec) -> PushOutcome {
    push_once_on(engine, params, SimConfig::default(), spec).unwrap()
}

/// Table I (issue #12's criterion): push recovery turns the trot at least 25 % less than without
/// it under a 1 s yaw torque, at 100 and 200 N·m from both pairs' swing starts and at 150 N·m from
/// LF–RH's (`rcf reproduce` on rcf-sim: 0.5° / 34.1° and 0.1° / 33.8° at 100 N·m, 5.6° / 61.9°
/// and 5.2° / 63.5° at 200). 300 N·m, near the friction limit, is rcf-sim's
/// `push_recovery_turns_less_under_300_nm_without_falling` (a count over sensor seeds).
pub fn yaw_displacement_reduced_by_a_quarter(engine: EngineChoice) {
    for (t, pairs) in [(100.0, &[0, 1][..]), (150.0, &[0][..]), (200.0, &[0, 1][..])] {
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

/// The robustness map's forward cost is gone (issue #12): a 1 s forward push of 400 N at the
/// trunk's rear face fells the trot without push recovery and is held in some trials with it (the
/// sagittal capture point with the sustained-push term). Near the limit the outcome depends on
/// small differences, so this is a count over both pairs' swing starts, ideal sensors and typical
/// noise with seeds 1–3 (rcf-sim, `push_table lateral --direction 0 --levels 200,250,300,350,400`:
/// 300 N held in all 8 trials with and without; 350 N in 5 of 8 with and without; 400 N in 4 of 8
/// with, none without).
pub fn forward_push_held_that_fells_the_trot_without_it(engine: EngineChoice) {
    let (mut with, mut without) = (0, 0);
    for (_, cfg) in ideal_and_noisy_sensors() {
        for pair_leg in [0, 1] {
            let s = PushSpec { pair_leg, ..PushSpec::along(400.0, 0.0) };
            let held = |p: ControllerParams| !push_once_on(engine, p, cfg, &s).unwrap().fell;
            with += held(with_pr(true)) as usize;
            without += held(with_pr(false)) as usize;
        }
    }
    eprintln!("{}: forward 400 N, 8 trials: held {with} with push recovery, {without} without", engine.name());
    assert!(with >= 3, "held {with} of 8 with push recovery");
    assert_eq!(without, 0, "held {without} of 8 without push recovery");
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
