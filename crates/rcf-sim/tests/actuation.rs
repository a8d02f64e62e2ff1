//! Actuation and passive joint effects: position limits as stiff one-sided springs, viscous
//! damping and Coulomb friction; disturbance axes.

mod common;

use common::*;
use nalgebra::{UnitQuaternion, Vector3};
use rcf_dynamics::{self as rd, hyq, Shape};
use rcf_sim::{Axes, Disturbance, DisturbanceKind, JointOptions, SimConfig, Start, Terrain, World};

/// HyQ floating without gravity, high above the ground.
fn floating(joints: JointOptions, v: &[f64]) -> World {
    let mut model = hyq::model();
    model.gravity = Vector3::zeros();
    let mut q = hyq::standing(&model);
    q[2] = 5.0;
    let mut w = World::new(model, Terrain::default(), SimConfig { joints, ..SimConfig::default() }).unwrap();
    w.set_state(&q, v).unwrap();
    w
}

/// A saturated actuator (150 N·m) driving the LF knee into its upper limit (−20°) holds it past
/// the limit by τ / k_limit = 7.5 mrad, and the limit spring never pulls.
#[test]
fn position_limit_is_a_stiff_one_sided_spring() {
    let jo = JointOptions::default();
    let mut w = floating(jo, &[0.0; 18]);
    let upper = w.model().joints[3].limits.upper;
    let mut cmd = [0.0; 12];
    cmd[2] = 150.0; // lf_kfe
    let mut worst_pull: f64 = 0.0;
    for _ in 0..3000 {
        w.step(&cmd).unwrap();
        worst_pull = worst_pull.max(w.truth().joint_passive_torque[2] - (-0.1 * w.v()[8]));
    }
    let over = w.q()[9] - upper;
    let expected = 150.0 / jo.limit_stiffness;
    eprintln!(
        "knee pushed into its limit: {:.3} mrad past it (expected {:.3}); limit torque {:.2} N m",
        over * 1e3,
        expected * 1e3,
        w.truth().joint_passive_torque[2]
    );
    assert!((over / expected - 1.0).abs() < 0.01);
    // The limit torque only ever pushes back (negative at an upper limit).
    assert!(worst_pull <= 1e-9, "{worst_pull}");
}

/// With viscous joint damping d and no other dissipation, the kinetic energy lost equals
/// ∫ Σ d q̇² dt (power balance), to the integrator's own energy error (~1e-3 of E over 2 s).
#[test]
fn joint_damping_dissipates_its_power() {
    let d = 0.5;
    let jo = JointOptions { damping: Some(d), position_limits: false, ..JointOptions::default() };
    let mut v = vec![0.0; 18];
    for j in 0..12 {
        v[6 + j] = 1.5 * ((j as f64) * 0.9).cos();
    }
    let mut w = floating(jo, &v);
    let e0 = w.truth().kinetic_energy;
    let mut work = 0.0;
    for _ in 0..2000 {
        w.step(&[0.0; 12]).unwrap();
        work += d * w.v()[6..].iter().map(|x| x * x).sum::<f64>() * w.dt();
    }
    let lost = e0 - w.truth().kinetic_energy;
    eprintln!("damping {d} N m s/rad: energy lost {lost:.4} J, dissipated power integral {work:.4} J (E0 {e0:.3} J)");
    assert!((lost - work).abs() < 2e-3 * e0);
}

/// Coulomb joint friction stops a freely spinning joint; without it the joint keeps going.
#[test]
fn coulomb_friction_stops_a_joint() {
    let mut v = vec![0.0; 18];
    v[6] = 1.0; // lf_haa
    for (f, stops) in [(5.0, true), (0.0, false)] {
        let jo =
            JointOptions { damping: Some(0.0), friction: Some(f), position_limits: false, ..JointOptions::default() };
        let mut w = floating(jo, &v);
        for _ in 0..1000 {
            w.step(&[0.0; 12]).unwrap();
        }
        let rate = (w.v()[6] - w.v()[3]).abs(); // relative to the base roll it drives
        eprintln!("friction {f} N m: lf_haa rate after 1 s {:.4} rad/s", w.v()[6]);
        if stops {
            assert!(w.v()[6].abs() < 1e-2, "{rate}");
        } else {
            assert!(w.v()[6].abs() > 0.1);
        }
    }
}

/// A force given in body axes turns with the body: a body yawed by 90° and pushed along its own
/// x axis accelerates along world y.
#[test]
fn body_axes_disturbance_turns_with_the_body() {
    let mut model = single_body(2.0, [0.01; 3], Shape::Sphere { radius: 0.05 });
    model.gravity = Vector3::zeros();
    let mut w = World::new(model, Terrain::default(), SimConfig::default()).unwrap();
    let mut q = rd::neutral(w.model());
    q[2] = 1.0;
    let c = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2).coords;
    q[3..7].copy_from_slice(&[c[0], c[1], c[2], c[3]]);
    w.set_state(&q, &[0.0; 6]).unwrap();
    w.add_disturbance(Disturbance {
        body: "body".into(),
        kind: DisturbanceKind::Force { force: Vector3::new(4.0, 0.0, 0.0), point: Vector3::zeros() },
        axes: Axes::Body,
        start: Start::At(0.0),
        duration: 0.1,
    })
    .unwrap();
    for _ in 0..200 {
        w.step(&[]).unwrap();
    }
    let p = w.truth().linear_momentum;
    eprintln!("body-axes push: momentum {:?} N s (expected [0, 0.4, 0])", p.as_slice());
    assert!((p - Vector3::new(0.0, 0.4, 0.0)).norm() < 1e-12);
}
