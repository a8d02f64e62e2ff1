//! The push-trial engine: one warm-up, one fall criterion, the two ways a trial treats a fall,
//! and the checks of a push's numbers.

use rcf_control::controller::ControllerParams;
use rcf_lab::experiments::{AfterFall, PushSpec, Warmup};
use rcf_lab::sweep::PushTrial;
use rcf_sim::SimConfig;

#[test]
fn a_fall_ends_the_trial_or_is_watched_on_with_the_same_verdict() {
    let w = Warmup::new(ControllerParams::default(), SimConfig::default(), 0).unwrap();
    let huge = PushSpec::lateral(3000.0);
    let on = w.clone().push(&huge, true).unwrap();
    let stop = w.clone().push(&PushSpec { after_fall: AfterFall::Stop, ..huge }, true).unwrap();
    assert!(on.fell && stop.fell, "{on:?} {stop:?}");
    assert_eq!(on.time_to_fall, stop.time_to_fall);
    let t_fall = stop.time_to_fall.unwrap();
    assert!(t_fall < 1.0, "fell after {t_fall} s");
    // Watching on covers the whole window; stopping ends at the fall.
    assert!(stop.trace.len() < on.trace.len() && on.trace.last().unwrap().t > 3.9);
    assert!(stop.trace.last().map_or(0.0, |s| s.t) <= t_fall);
    assert!(stop.max_roll <= on.max_roll);
    // A small push is held either way, with the same numbers.
    let small = PushSpec::lateral(25.0);
    let a = w.clone().push(&small, false).unwrap();
    let b = w.clone().push(&PushSpec { after_fall: AfterFall::Stop, ..small }, false).unwrap();
    assert!(!a.fell && a.time_to_fall.is_none());
    assert_eq!(a, b);
    // The push must start from the warm-up's pair, not before the warm-up's moment.
    let e = w.clone().push(&PushSpec { pair_leg: 1, ..small }, false).unwrap_err().to_string();
    assert!(e.contains("leg 1") && e.contains("leg 0"), "{e}");
    let late = w.advanced_to(0.5).unwrap();
    let e = late.push(&PushSpec { phase: 0.25, ..small }, false).unwrap_err().to_string();
    assert!(e.contains("already"), "{e}");
}

#[test]
fn a_push_checks_its_numbers() {
    let both = PushSpec { torque: nalgebra::Vector3::new(0.0, 0.0, 10.0), ..PushSpec::lateral(100.0) };
    assert!(both.validate().unwrap_err().to_string().contains("not both"));
    assert!(PushSpec { phase: 1.0, ..PushSpec::lateral(1.0) }.validate().is_err());
    assert!(PushSpec { duration: 0.0, ..PushSpec::lateral(1.0) }.validate().is_err());
    assert!(PushSpec { observe: f64::NAN, ..PushSpec::lateral(1.0) }.validate().is_err());
    assert!(PushSpec::yaw(100.0).validate().is_ok() && PushSpec::lateral(0.0).validate().is_ok());
}

/// The sweep's trial is the engine's push along its direction, at the point relative to the
/// heading, watched 3 s past the push and stopped at a fall.
#[test]
fn a_sweep_trial_is_an_engine_push() {
    let t = PushTrial { force: 200.0, direction_deg: 30.0, phase: 0.25, ..PushTrial::default() };
    let s = t.spec(0.0);
    assert_eq!(s.force, PushSpec::along(200.0, 30.0).force);
    assert_eq!(s.point, PushSpec::along(200.0, 30.0).point);
    assert_eq!((s.phase, s.observe, s.after_fall, s.pair_leg), (0.25, 4.0, AfterFall::Stop, 0));
    // Heading 90° left: a push along +y (world) is a push forward for the trunk, at its rear face.
    let turned = PushTrial { direction_deg: 90.0, ..t }.spec(std::f64::consts::FRAC_PI_2);
    assert!((turned.point - rcf_lab::experiments::push_point(0.0)).norm() < 1e-12, "{:?}", turned.point);
}

/// `scenarios/lateral_push_100.toml` says it is the engine's 100 N lateral push with push recovery
/// on, bit for bit: the same push start and the same displacement 4 s later.
#[test]
fn the_lateral_push_100_scenario_is_the_engine_push() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/lateral_push_100.toml");
    let mut scenario = rcf_lab::scenario::Scenario::from_file(&path).unwrap();
    scenario.duration = 10.0;
    let mut run = scenario.build().unwrap();
    while run.push_time(0).is_none() {
        run.step().unwrap();
    }
    let (t0, p0) = (run.time(), run.closed_loop.world.truth().base_position);
    while run.time() < t0 + 4.0 - 1e-12 {
        run.step().unwrap();
    }
    let displacement = run.closed_loop.world.truth().base_position - p0;

    let mut params = ControllerParams::default();
    params.push_recovery.enabled = true;
    let w = Warmup::new(params, SimConfig::default(), 0).unwrap();
    assert_eq!(w.closed_loop().world.time(), t0, "the push starts at the same tick");
    let o = w.push(&PushSpec::lateral(100.0), false).unwrap();
    assert_eq!(o.displacement, displacement);
}
