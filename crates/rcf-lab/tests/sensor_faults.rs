//! Sensor plausibility in closed loop (issue #16): each fault injected for 0.1 s while trotting
//! is detected as its typed `Fault`, the robot does not fall, and the controller recovers (it
//! walks again); injected for 1 s the controller damps (a slow sit-down, torques bounded) and
//! recovers once the data is sane. Normal noisy sensors trip nothing.

use rcf_control::controller::{Command, ControllerParams, Fault, Status};
use rcf_lab::closed_loop::{has_fallen, hyq_on_flat_ground, hyq_on_flat_ground_with};
use rcf_lab::sensor_faults::{FaultKind, FaultWindow, SensorFaults};

const FAULT_AT: f64 = 4.0;

/// Trots in place from t = 2 s with `kind` injected at 4 s for `duration`; runs to `end`.
/// Returns the faults seen, whether the robot fell, its status at the end and the largest |τ|.
fn trot_with(kind: FaultKind, duration: f64, end: f64) -> (Vec<Fault>, bool, Status, f64) {
    let mut cl = hyq_on_flat_ground(ControllerParams::default()).unwrap();
    cl.faults = SensorFaults::new(vec![FaultWindow { kind, at: FAULT_AT, duration }]);
    let mut seen = Vec::new();
    let (mut fell, mut max_tau) = (false, 0.0f64);
    while cl.world.time() < end {
        if (cl.world.time() - 2.0).abs() < 5e-4 {
            cl.controller.set_command(Command { walk: true, ..Command::default() }).unwrap();
        }
        let out = cl.step().unwrap();
        if let Status::Fault(f) = out.status {
            if !seen.contains(&f) {
                seen.push(f);
            }
        }
        max_tau = out.tau.iter().fold(max_tau, |a, t| a.max(t.abs()));
        fell |= has_fallen(cl.world.truth());
    }
    (seen, fell, cl.controller.state.status, max_tau)
}

fn kinds() -> [(FaultKind, &'static str); 5] {
    [
        (FaultKind::Dropout, "dropout"),
        (FaultKind::Stuck, "stuck"),
        (FaultKind::Offset(0.5), "offset"),
        (FaultKind::Noise(1e3), "noise"),
        (FaultKind::ImuRate(1e3), "imu"),
    ]
}

#[test]
fn a_0_1_s_fault_of_any_kind_is_detected_and_does_not_make_the_robot_fall() {
    let runs = kinds().map(|(kind, name)| (name, trot_with(kind, 0.1, FAULT_AT + 3.0)));
    for (name, (seen, fell, status, _)) in &runs {
        eprintln!("{name}: faults {seen:?}, fell {fell}, final {status:?}");
    }
    for (name, (seen, fell, status, _)) in runs {
        assert!(!seen.is_empty(), "{name}: not detected");
        assert!(!fell, "{name}: fell");
        assert_eq!(status, Status::Walking, "{name}: did not walk again");
    }
}

#[test]
fn a_1_s_fault_damps_with_bounded_torques_and_recovers() {
    for (kind, name) in kinds() {
        let (seen, _, status, max_tau) = trot_with(kind, 1.0, FAULT_AT + 4.0);
        eprintln!("{name}: faults {seen:?}, final {status:?}, max |tau| {max_tau:.1}");
        assert!(!seen.is_empty(), "{name}: not detected");
        assert!(max_tau <= 200.0, "{name}: torque {max_tau}");
        assert!(!matches!(status, Status::Fault(_)), "{name}: no recovery: {status:?}");
    }
}

#[test]
fn typical_sensor_noise_trips_no_plausibility_check() {
    let config = rcf_sim::SimConfig { sensors: rcf_sim::SensorConfig::typical(), ..Default::default() };
    let mut cl = hyq_on_flat_ground_with(ControllerParams::default(), config).unwrap();
    while cl.world.time() < 6.0 {
        if (cl.world.time() - 2.0).abs() < 5e-4 {
            cl.controller.set_command(Command { walk: true, forward_velocity: 0.3, ..Command::default() }).unwrap();
        }
        let out = cl.step().unwrap();
        assert!(!matches!(out.status, Status::Fault(_)), "t = {}: {:?}", cl.world.time(), out.status);
    }
}

#[test]
fn scenario_sensor_keys_inject_faults_that_the_log_reports() {
    let text = r#"
duration = 5.0
[gait]
schedule = [{ at = 2.0, walk = true }]
[sensors]
noise = "typical"
noise_scale = 2.0
encoder_bias = 0.001
encoder_delay = 1
imu_delay = 1
fault = [
  { kind = "dropout", at = 3.0, duration = 0.1 },
  { kind = "imu_rate", at = 4.0, duration = 0.1, value = 1e3 },
]
[expect]
upright = true
"#;
    let mut run = rcf_lab::scenario::Scenario::parse(text, "faults.toml").unwrap().build().unwrap();
    let summary = run.run().unwrap();
    assert!(!summary.fell, "{summary}");
    let faults = run.log().statuses().iter().filter(|s| matches!(s, Status::Fault(_))).count();
    assert!(faults >= 2, "{faults} fault rows");
    for (bad, key) in [
        ("[sensors]\nnoise_scale = -1.0\n", "sensors.noise_scale"),
        ("[sensors]\nencoder_delay = 1000\n", "sensors.encoder_delay"),
        ("[sensors]\nfault = [{ kind = \"offset\", at = 1.0, duration = 0.1 }]\n", "sensors.fault[0]"),
        (
            "[sensors]\nfault = [{ kind = \"stuck\", at = 1.0, duration = 0.1, value = 2.0 }]\n",
            "sensors.fault[0].value",
        ),
        ("[sensors]\nfault = [{ kind = \"dropout\", at = 1.0, duration = -0.1 }]\n", "sensors.fault[0].duration"),
    ] {
        let e = rcf_lab::scenario::Scenario::parse(bad, "bad.toml").expect_err("an error");
        assert_eq!(e.key(), Some(key), "{e}");
    }
}
