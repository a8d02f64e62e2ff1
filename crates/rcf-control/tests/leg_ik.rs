//! Leg inverse kinematics against the dynamics library's forward kinematics on HyQ.

use nalgebra::{DMatrix, Vector3};
use rcf_control::leg_ik::{hyq_legs, LegGeometry};
use rcf_dynamics::{self as dy, ReferenceFrame};

const FEET: [&str; 4] = ["lf_foot", "rf_foot", "lh_foot", "rh_foot"];

fn model_feet(model: &dy::Model, q: &[f64]) -> Vec<Vector3<f64>> {
    let mut data = dy::Data::new(model);
    dy::forward_kinematics(model, &mut data, q).unwrap();
    FEET.iter().map(|f| dy::frame_position(model, &data, model.frame_id(f).unwrap()).unwrap()).collect()
}

/// A seeded uniform [0, 1) generator (a 64-bit LCG; enough for sampling test configurations).
fn uniform_from(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn forward_geometry_equals_the_model_fk() {
    let model = dy::hyq::model();
    let legs = hyq_legs(&model).unwrap();
    let mut uniform = uniform_from(7);
    for _ in 0..200 {
        let mut q = dy::random_configuration(&model, &mut uniform);
        q[..7].copy_from_slice(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]); // base frame = world
        let feet = model_feet(&model, &q);
        for (leg, foot) in legs.iter().zip(&feet) {
            let ql = [q[leg.idx_q], q[leg.idx_q + 1], q[leg.idx_q + 2]];
            // The URDF writes π/2 as 1.57079632679, so agreement is to ~1e-11 m, not 1e-16.
            assert!((leg.forward(&ql) - foot).amax() < 1e-9, "{:?} vs {:?}", leg.forward(&ql), foot);
        }
    }
}

#[test]
fn inverse_recovers_the_joint_angles_within_limits() {
    let model = dy::hyq::model();
    let legs = hyq_legs(&model).unwrap();
    let mut uniform = uniform_from(11);
    let mut worst: f64 = 0.0;
    for _ in 0..500 {
        let q = dy::random_configuration(&model, &mut uniform);
        for leg in &legs {
            let ql = [q[leg.idx_q], q[leg.idx_q + 1], q[leg.idx_q + 2]];
            let sol = leg.inverse(&leg.forward(&ql));
            // Random angles within limits: the knee never straightens (|KFE| ≥ 20°), so the
            // solution is unique and the target reachable.
            assert!(!sol.clamped_reach && !sol.clamped_limits, "{ql:?} -> {sol:?}");
            for k in 0..3 {
                worst = worst.max((sol.q[k] - ql[k]).abs());
            }
        }
    }
    assert!(worst < 1e-9, "worst joint error {worst:e} rad");
}

#[test]
fn standing_pose_round_trips() {
    let model = dy::hyq::model();
    let legs = hyq_legs(&model).unwrap();
    let mut q = dy::hyq::standing(&model);
    q[2] = 0.0;
    let feet = model_feet(&model, &q);
    for (leg, foot) in legs.iter().zip(&feet) {
        let sol = leg.inverse(foot);
        assert!(
            (sol.q[0] + 0.2).abs() < 1e-9
                && (sol.q[1].abs() - 0.75).abs() < 1e-9
                && (sol.q[2].abs() - 1.5).abs() < 1e-9,
            "{sol:?}"
        );
    }
}

#[test]
fn out_of_reach_is_clamped_and_flagged_never_nan() {
    let model = dy::hyq::model();
    let leg: LegGeometry = hyq_legs(&model).unwrap()[0];
    for target in [
        leg.hip + Vector3::new(0.0, 0.0, -5.0),
        leg.hip,
        leg.hip + Vector3::new(0.0, 0.0, -0.08),
        Vector3::new(f64::MAX / 4.0, 0.0, 0.0),
    ] {
        let sol = leg.inverse(&target);
        assert!(sol.q.iter().all(|x| x.is_finite()), "{target:?} -> {sol:?}");
        assert!(sol.clamped_reach || sol.clamped_limits, "{target:?} -> {sol:?}");
    }
}

#[test]
fn analytic_jacobian_equals_the_model_jacobian() {
    let model = dy::hyq::model();
    let legs = hyq_legs(&model).unwrap();
    let mut data = dy::Data::new(&model);
    let mut q = dy::hyq::standing(&model);
    q[..7].copy_from_slice(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    q[8] += 0.3;
    q[13] -= 0.2;
    dy::compute_joint_jacobians(&model, &mut data, &q).unwrap();
    let mut j = DMatrix::zeros(6, model.nv);
    for (leg, foot) in legs.iter().zip(FEET) {
        dy::frame_jacobian(&model, &data, model.frame_id(foot).unwrap(), ReferenceFrame::LocalWorldAligned, &mut j)
            .unwrap();
        let ql = [q[leg.idx_q], q[leg.idx_q + 1], q[leg.idx_q + 2]];
        let ja = leg.jacobian(&ql);
        for r in 0..3 {
            for c in 0..3 {
                assert!(
                    (ja[(r, c)] - j[(r, leg.idx_v + c)]).abs() < 1e-9,
                    "{foot} ({r},{c}): {} vs {}",
                    ja[(r, c)],
                    j[(r, leg.idx_v + c)]
                );
            }
        }
    }
}
