//! The sensors: what they read at rest and in free fall, their delay, noise, bias, and the
//! torque reading after saturation.

mod common;

use common::*;
use nalgebra::{UnitQuaternion, Vector3};
use rcf_dynamics::{self as rd, hyq, Shape};
use rcf_sim::{Noise, SensorConfig, SimConfig, Terrain, World};

/// Standing still (after 8 s of the PD stand), the accelerometer reads the reaction to gravity, `Rᵀ (0, 0, 9.81)`, and the
/// gyro reads zero; orientation is the true one.
#[test]
fn imu_at_rest_reads_minus_gravity() {
    let mut w = hyq_world(SimConfig::default(), 0.0);
    let ctl = StandController::hyq(w.model(), 400.0, 15.0);
    run_stand(&mut w, &ctl, 8.0, |_| {});
    let (s, t) = (w.sensors(), w.truth());
    let expected = t.base_orientation.inverse() * Vector3::new(0.0, 0.0, 9.81);
    let err = (s.imu.linear_acceleration - expected).norm();
    eprintln!(
        "at rest: specific force {:?} (expected {:?}, error {err:.2e}), gyro {:.2e}",
        s.imu.linear_acceleration.as_slice(),
        expected.as_slice(),
        s.imu.angular_velocity.norm()
    );
    // The stand's slowest mode decays by about 3× per second: after 8 s the residual motion
    // is below 1e-5 m/s² (measured); 1e-4.
    assert!(err < 1e-4);
    assert!(s.imu.angular_velocity.norm() < 1e-4);
    assert_eq!(s.imu.orientation, t.base_orientation);
}

/// In free fall from rest (zero torques) every body accelerates with g, so the accelerometer
/// reads zero.
#[test]
fn imu_in_free_fall_reads_zero() {
    let model = hyq::model();
    let mut q = hyq::standing(&model);
    q[2] = 5.0;
    let mut w = World::new(model, Terrain::default(), SimConfig::default()).unwrap();
    w.set_state(&q, &[0.0; 18]).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        w.step(&[0.0; 12]).unwrap();
        worst = worst.max(w.sensors().imu.linear_acceleration.norm());
    }
    eprintln!("free fall: |specific force| <= {worst:.2e} m/s^2 over 0.2 s");
    assert!(worst < 1e-9);
}

/// An IMU mounted 0.3 m ahead of the centre of a body spinning at 2 rad/s about z (no gravity)
/// reads the centripetal acceleration −ω² r. The reading is the mean acceleration over the step
/// expressed at its end, ω dt / 2 = 1e-3 off in direction: 2e-3.
#[test]
fn offset_imu_reads_the_centripetal_acceleration() {
    let mut model = single_body(10.0, [0.1, 0.1, 0.1], Shape::Sphere { radius: 0.1 });
    model.gravity = Vector3::zeros();
    let mut cfg = SimConfig::default();
    cfg.sensors.imu_position = Vector3::new(0.3, 0.0, 0.0);
    let mut w = World::new(model, Terrain::default(), cfg).unwrap();
    let mut q = rd::neutral(w.model());
    q[2] = 1.0;
    w.set_state(&q, &[0.0, 0.0, 0.0, 0.0, 0.0, 2.0]).unwrap();
    for _ in 0..100 {
        w.step(&[]).unwrap();
    }
    let a = w.sensors().imu.linear_acceleration;
    let exact = Vector3::new(-4.0 * 0.3, 0.0, 0.0);
    eprintln!("spinning: offset IMU reads {:?}, exact {:?}", a.as_slice(), exact.as_slice());
    assert!((a - exact).norm() < 2e-3 * exact.norm());
}

/// With delays of d steps the readings are the noiseless truth of d steps ago, bit for bit.
#[test]
fn delays_are_whole_steps() {
    let mut cfg = SimConfig::default();
    cfg.sensors.encoder_delay = 3;
    cfg.sensors.imu_delay = 2;
    cfg.sensors.torque_delay = 1;
    let mut w = hyq_world(cfg, 0.03);
    let ctl = StandController::hyq(w.model(), 400.0, 15.0);
    type Sample = (Vec<f64>, Vec<f64>, UnitQuaternion<f64>, Vec<f64>);
    let mut hist: Vec<Sample> = Vec::new();
    let (q0, v0, o0) = (w.q()[7..].to_vec(), w.v()[6..].to_vec(), w.truth().base_orientation);
    let mut tau = vec![0.0; 12];
    for k in 0..300 {
        ctl.torques(w.sensors(), &mut tau);
        w.step(&tau).unwrap();
        hist.push((
            w.q()[7..].to_vec(),
            w.v()[6..].to_vec(),
            w.truth().base_orientation,
            w.truth().joint_torque.clone(),
        ));
        let s = w.sensors();
        let (qe, ve) = if k >= 3 { (&hist[k - 3].0, &hist[k - 3].1) } else { (&q0, &v0) };
        assert_eq!(&s.joint_position, qe);
        assert_eq!(&s.joint_velocity, ve);
        assert_eq!(s.imu.orientation, if k >= 2 { hist[k - 2].2 } else { o0 });
        if k >= 1 {
            assert_eq!(s.joint_torque, hist[k - 1].3);
        }
    }
}

/// Noise and bias: over 2000 samples of 12 joints, the mean error is the bias (within 4 σ/√N)
/// and the spread the configured σ (within 5 %); the same for the gyro per axis.
#[test]
fn noise_and_bias_have_the_configured_statistics() {
    let mut cfg = SimConfig {
        sensors: SensorConfig { joint_position: Noise { std: 1e-3, bias: 2e-3 }, ..SensorConfig::default() },
        ..SimConfig::default()
    };
    cfg.sensors.imu_angular_velocity.std = Vector3::new(0.01, 0.02, 0.03);
    cfg.sensors.imu_angular_velocity.bias = Vector3::new(0.1, 0.0, -0.1);
    let mut w = hyq_world(cfg, 0.0);
    let ctl = StandController::hyq(w.model(), 400.0, 15.0);
    let (mut e, mut e2, mut g, mut g2) = (0.0, 0.0, Vector3::zeros(), Vector3::zeros());
    let n = 2000;
    let mut tau = vec![0.0; 12];
    for _ in 0..n {
        ctl.torques(w.sensors(), &mut tau);
        w.step(&tau).unwrap();
        for j in 0..12 {
            let d = w.sensors().joint_position[j] - w.q()[7 + j];
            e += d;
            e2 += d * d;
        }
        let d = w.sensors().imu.angular_velocity - Vector3::new(w.v()[3], w.v()[4], w.v()[5]);
        g += d;
        g2 += d.component_mul(&d);
    }
    let m = (n * 12) as f64;
    let (mean, sd) = (e / m, (e2 / m - (e / m).powi(2)).sqrt());
    eprintln!("encoder noise: mean {mean:.3e} (bias 2e-3), std {sd:.3e} (1e-3)");
    assert!((mean - 2e-3).abs() < 4.0 * 1e-3 / m.sqrt());
    assert!((sd / 1e-3 - 1.0).abs() < 0.05);
    let nn = n as f64;
    for k in 0..3 {
        let (mu, s) = (g[k] / nn, (g2[k] / nn - (g[k] / nn).powi(2)).sqrt());
        let (b, sig) = ([0.1, 0.0, -0.1][k], [0.01, 0.02, 0.03][k]);
        eprintln!("gyro axis {k}: mean {mu:.4} (bias {b}), std {s:.4} ({sig})");
        assert!((mu - b).abs() < 4.0 * sig / nn.sqrt());
        assert!((s / sig - 1.0).abs() < 0.05);
    }
}

/// Commands beyond the URDF effort limit (150 N·m) are applied, and read back, saturated.
#[test]
fn torque_reading_is_the_saturated_command() {
    let mut w = hyq_world(SimConfig::default(), 0.0);
    let mut cmd = [200.0; 12];
    cmd[3] = -1000.0;
    cmd[5] = 20.0;
    w.step(&cmd).unwrap();
    let s = &w.sensors().joint_torque;
    assert_eq!(s[0], 150.0);
    assert_eq!(s[3], -150.0);
    assert_eq!(s[5], 20.0);
    assert_eq!(&w.truth().joint_torque, s);
    let mut cfg = SimConfig::default();
    cfg.joints.saturate_torques = false;
    let mut w = hyq_world(cfg, 0.0);
    w.step(&cmd).unwrap();
    assert_eq!(w.sensors().joint_torque[0], 200.0);
}
