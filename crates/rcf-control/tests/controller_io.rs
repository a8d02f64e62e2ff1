//! The controller's contract at its interface: bad commands are refused with a clear error and
//! the previous command stays; bad sensor values give a fault status and finite torques; a tick
//! allocates nothing.
#![allow(unsafe_code)]

use nalgebra::{UnitQuaternion, Vector3};
use rcf_control::controller::{Command, ControlError, Controller, ControllerParams, Fault, Imu, Measurement, Status};
use rcf_control::cpg::Gait;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;
thread_local! {
    static COUNT: Cell<usize> = const { Cell::new(0) };
    static ARMED: Cell<bool> = const { Cell::new(false) };
}
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if ARMED.with(|a| a.get()) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}
#[global_allocator]
static A: Counting = Counting;

/// The standing pose as a robot would measure it (level trunk, at rest).
fn standing_measurement(t: f64) -> Measurement {
    let model = rcf_dynamics::hyq::model();
    let q = rcf_dynamics::hyq::standing(&model);
    let mut jp = [0.0; 12];
    jp.copy_from_slice(&q[7..]);
    Measurement {
        time: t,
        joint_position: jp,
        joint_velocity: [0.0; 12],
        joint_torque: [0.0; 12],
        imu: Imu {
            orientation: UnitQuaternion::identity(),
            angular_velocity: Vector3::zeros(),
            linear_acceleration: Vector3::new(0.0, 0.0, 9.81),
        },
    }
}

fn controller() -> Controller {
    Controller::new(rcf_dynamics::hyq::model(), ControllerParams::default()).unwrap()
}

#[test]
fn infeasible_commands_are_refused_and_the_old_one_kept() {
    let mut c = controller();
    let good = Command { walk: true, forward_velocity: 0.2, ..Command::default() };
    c.set_command(good).unwrap();
    for (bad, field) in [
        (Command { duty_factor: 1.0, ..good }, "duty_factor"),
        (Command { duty_factor: 0.0, ..good }, "duty_factor"),
        (Command { step_height: -0.01, ..good }, "step_height"),
        (Command { step_frequency_hz: 0.0, ..good }, "step_frequency_hz"),
        (Command { forward_velocity: f64::NAN, ..good }, "forward_velocity"),
        (Command { forward_velocity: 3.0, ..good }, "forward_velocity"),
        // A step too long for the legs names the velocity that asks for most of it.
        (Command { lateral_velocity: 3.0, ..good }, "lateral_velocity"),
        (Command { yaw_rate: 1e9, ..good }, "yaw_rate"),
        (Command { forward_velocity: -3.0, yaw_rate: 0.5, ..good }, "forward_velocity"),
    ] {
        match c.set_command(bad) {
            Err(ControlError::Command { field: f, .. }) => assert_eq!(f, field, "{bad:?}"),
            other => panic!("{bad:?}: expected a command error on {field}, got {other:?}"),
        }
        assert_eq!(*c.command(), good);
    }
    let msg = c.set_command(Command { forward_velocity: 3.0, ..good }).unwrap_err().to_string();
    assert!(msg.contains("step length") && msg.contains("0.4 m"), "{msg}");
    assert!(Gait::from_name("gallop").unwrap_err().to_string().contains("gallop"));
}

#[test]
fn bad_configuration_is_refused() {
    let bad = ControllerParams { dt: 0.0, ..ControllerParams::default() };
    assert!(matches!(Controller::new(rcf_dynamics::hyq::model(), bad), Err(ControlError::Param { field: "dt", .. })));
    // A model without HyQ's legs.
    let arm = r#"<robot name="arm"><link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#;
    let m = rcf_dynamics::model_from_urdf_str(arm, rcf_dynamics::RootJoint::FreeFlyer).unwrap();
    assert!(matches!(Controller::new(m, ControllerParams::default()), Err(ControlError::Leg(_))));
}

#[test]
fn non_finite_sensors_give_a_fault_and_finite_torques() {
    let mut c = controller();
    // No valid measurement yet: damping only, fault reported.
    let mut m = standing_measurement(0.0);
    m.joint_velocity[4] = f64::NAN;
    let out = c.step(&m).unwrap();
    assert_eq!(out.status, Status::Fault(Fault::NonFiniteMeasurement));
    assert!(out.tau.iter().all(|t| t.is_finite()));
    // After valid ticks, a bad one holds the last valid measurement.
    for k in 1..50 {
        let out = c.step(&standing_measurement(k as f64 * 1e-3)).unwrap();
        assert!(out.tau.iter().all(|t| t.is_finite()));
    }
    for bad in 0..4 {
        let mut m = standing_measurement(0.05);
        match bad {
            0 => m.joint_position[0] = f64::INFINITY,
            1 => m.joint_torque[11] = f64::NAN,
            2 => m.imu.angular_velocity.y = f64::NAN,
            _ => m.imu.linear_acceleration.z = f64::NEG_INFINITY,
        }
        let out = c.step(&m).unwrap();
        assert_eq!(out.status, Status::Fault(Fault::NonFiniteMeasurement), "case {bad}");
        assert!(out.tau.iter().chain(&out.q_des).all(|t| t.is_finite()), "case {bad}: {out:?}");
    }
    // Recovery when the sensors are good again.
    let out = c.step(&standing_measurement(0.06)).unwrap();
    assert!(!matches!(out.status, Status::Fault(_)), "{:?}", out.status);
}

#[test]
fn a_tick_allocates_nothing() {
    // Every block on, push recovery too (with the stiff-stance capture point), the pendulum
    // stance model and every touchdown option.
    let mut p = ControllerParams::default();
    p.push_recovery.enabled = true;
    p.push_recovery.model = rcf_control::push_recovery::CaptureModel::StiffStance;
    p.stance_model = rcf_control::controller::StanceModel::Pendulum;
    p.touchdown.confirm_time = 0.003;
    p.touchdown.bounce_time = 0.04;
    p.filter.search_depth = Some(0.005);
    p.push_recovery.sagittal_max_offset = Some(0.2);
    let mut c = Controller::new(rcf_dynamics::hyq::model(), p).unwrap();
    c.set_command(Command { walk: true, forward_velocity: 0.3, ..Command::default() }).unwrap();
    // Warm up through stand-up into walking (the stand-up lasts 1.5 s).
    let mut t = 0.0;
    let m0 = standing_measurement(0.0);
    for _ in 0..1600 {
        c.step(&Measurement { time: t, ..m0 }).unwrap();
        t += 1e-3;
    }
    COUNT.with(|n| n.set(0));
    // Measurements made beforehand (building one parses the URDF).
    let ms: Vec<Measurement> = (0..500).map(|k| standing_measurement(t + k as f64 * 1e-3)).collect();
    ARMED.with(|a| a.set(true));
    for m in &ms {
        std::hint::black_box(c.step(m).unwrap());
    }
    ARMED.with(|a| a.set(false));
    assert_eq!(c.state.status, Status::Walking);
    assert_eq!(COUNT.with(|n| n.get()), 0, "the controller tick allocated");
    // The counter counts: an allocation in the armed region is seen.
    ARMED.with(|a| a.set(true));
    let v: Vec<u8> = std::hint::black_box(Vec::with_capacity(8));
    ARMED.with(|a| a.set(false));
    drop(v);
    assert_eq!(COUNT.with(|n| n.get()), 1);
}

/// A general leg (ANYmal C's offsets, its legs bound by name) ticks without allocating too.
#[test]
fn a_tick_with_general_legs_allocates_nothing() {
    use rcf_control::robot::{LegNames, RobotBinding};
    let model = rcf_dynamics::model_from_urdf_str(
        include_str!("../../../models/anymal_c/anymal_c.urdf"),
        rcf_dynamics::RootJoint::FreeFlyer,
    )
    .unwrap();
    let names = ["LF", "RF", "LH", "RH"].map(|l| LegNames {
        haa: format!("{l}_HAA"),
        hfe: format!("{l}_HFE"),
        kfe: format!("{l}_KFE"),
        foot: format!("{l}_FOOT_centre"),
    });
    let mut q = rcf_dynamics::neutral(&model);
    for (k, v) in [-0.1, 0.7, -1.0, 0.1, 0.7, -1.0, -0.1, -0.7, 1.0, 0.1, -0.7, 1.0].into_iter().enumerate() {
        q[7 + k] = v;
    }
    let binding = RobotBinding::new(&model, &names).unwrap().with_knees_of(&q);
    assert!(binding.legs.iter().all(|l| !l.sagittal));
    let mut c = Controller::with_binding(model, binding, ControllerParams::default()).unwrap();
    c.set_command(Command { walk: true, forward_velocity: 0.3, ..Command::default() }).unwrap();
    let mut m = standing_measurement(0.0);
    m.joint_position.copy_from_slice(&q[7..]);
    for k in 0..1600 {
        c.step(&Measurement { time: k as f64 * 1e-3, ..m }).unwrap();
    }
    COUNT.with(|n| n.set(0));
    ARMED.with(|a| a.set(true));
    for k in 1600..2100 {
        std::hint::black_box(c.step(&Measurement { time: k as f64 * 1e-3, ..m }).unwrap());
    }
    ARMED.with(|a| a.set(false));
    assert_eq!(c.state.status, Status::Walking);
    assert_eq!(COUNT.with(|n| n.get()), 0, "the controller tick allocated");
}
