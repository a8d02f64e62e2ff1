//! Determinism is a contract: the same inputs and seed give bit-identical states and sensor
//! streams, and a snapshot resumes bit for bit (in the same world or in a fresh one).

mod common;

use common::*;
use nalgebra::Vector3;
use rcf_sim::{Disturbance, SensorConfig, SimConfig, Start, World};

/// Noise on every channel, delays, a triggered push and a timed yaw torque.
fn noisy_world(seed: u64) -> World {
    let mut sensors = SensorConfig::typical();
    sensors.encoder_delay = 2;
    sensors.imu_delay = 3;
    sensors.torque_delay = 1;
    sensors.imu_angular_velocity.bias = Vector3::new(0.01, -0.02, 0.005);
    let cfg = SimConfig { sensors, seed, ..SimConfig::default() };
    let mut w = hyq_world(cfg, 0.02);
    w.add_disturbance(Disturbance::force(
        "trunk",
        Vector3::new(0.0, -0.17, 0.0),
        Vector3::new(0.0, 150.0, 0.0),
        Start::OnTrigger,
        0.3,
    ))
    .unwrap();
    w.add_disturbance(Disturbance::torque("trunk", Vector3::new(0.0, 0.0, 50.0), Start::At(1.2), 0.5)).unwrap();
    w
}

/// Every bit of the state and of the sensor readings after a step.
fn record(w: &World, out: &mut Vec<u64>) {
    out.extend(w.q().iter().chain(w.v()).map(|x| x.to_bits()));
    let s = w.sensors();
    out.push(s.time.to_bits());
    out.extend(s.joint_position.iter().chain(&s.joint_velocity).chain(&s.joint_torque).map(|x| x.to_bits()));
    out.extend(
        s.imu
            .orientation
            .coords
            .iter()
            .chain(&s.imu.angular_velocity)
            .chain(&s.imu.linear_acceleration)
            .map(|x| x.to_bits()),
    );
    out.extend(w.truth().contacts.iter().flat_map(|c| c.force.iter().map(|x| x.to_bits())));
}

/// Runs `seconds` with the PD stand on the (noisy, delayed) sensors, triggering the push at
/// 0.5 s.
fn run(w: &mut World, seconds: f64, out: &mut Vec<u64>) {
    let ctl = StandController::hyq(w.model(), 400.0, 15.0);
    let mut tau = vec![0.0; 12];
    let n = (seconds / w.dt()).round() as usize;
    for _ in 0..n {
        if w.step_count() == 500 {
            w.trigger_disturbance(rcf_sim::DisturbanceId(0)).unwrap();
        }
        ctl.torques(w.sensors(), &mut tau);
        w.step(&tau).unwrap();
        record(w, out);
    }
}

#[test]
fn same_inputs_give_bit_identical_runs() {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    run(&mut noisy_world(7), 2.0, &mut a);
    run(&mut noisy_world(7), 2.0, &mut b);
    eprintln!("two 2 s runs with noise: {} numbers each, identical: {}", a.len(), a == b);
    assert_eq!(a, b);
    // The seed matters (the noise is really on).
    let mut c = Vec::new();
    run(&mut noisy_world(8), 2.0, &mut c);
    assert_ne!(a, c);
}

#[test]
fn snapshot_resumes_bit_for_bit() {
    let mut w = noisy_world(3);
    let mut warmup = Vec::new();
    run(&mut w, 1.0, &mut warmup);
    let snap = w.snapshot();
    let (truth_at, sensors_at) = (w.truth().clone(), w.sensors().clone());
    let mut first = Vec::new();
    run(&mut w, 1.0, &mut first);
    // Restore in the same world.
    w.restore(&snap).unwrap();
    // The outputs too are those of the snapshot (every contact's anchor included).
    assert_eq!((w.truth(), w.sensors()), (&truth_at, &sensors_at));
    let mut second = Vec::new();
    run(&mut w, 1.0, &mut second);
    // Restore in a fresh world built the same way.
    let mut fresh = noisy_world(3);
    fresh.restore(&snap).unwrap();
    let mut third = Vec::new();
    run(&mut fresh, 1.0, &mut third);
    eprintln!(
        "snapshot at t = 1 s (step {}), resumed for 1 s: same world identical {}, fresh world identical {}",
        snap.step_count(),
        first == second,
        first == third
    );
    assert_eq!(first, second);
    assert_eq!(first, third);
}
