//! The general leg kinematics ([`rcf_control::leg_chain`]) against the dynamics library's forward
//! kinematics and Jacobians on every leg of every shipped robot.

use nalgebra::{DMatrix, Vector3};
use rcf_control::robot::{LegNames, RobotBinding};
use rcf_dynamics::{self as dy, ReferenceFrame};

/// The shipped robots' URDFs and their leg names (paper order LF, RF, LH, RH: prefix, then the
/// HAA, HFE, KFE and foot suffixes).
fn robots() -> Vec<(&'static str, dy::Model, [LegNames; 4])> {
    let names = |legs: [&str; 4], s: [&str; 4]| {
        legs.map(|l| LegNames {
            haa: format!("{l}{}", s[0]),
            hfe: format!("{l}{}", s[1]),
            kfe: format!("{l}{}", s[2]),
            foot: format!("{l}{}", s[3]),
        })
    };
    let load = |text: &str| dy::model_from_urdf_str(text, dy::RootJoint::FreeFlyer).unwrap();
    vec![
        ("hyq", dy::hyq::model(), rcf_control::robot::hyq_leg_names()),
        (
            "anymal_c",
            load(include_str!("../../../models/anymal_c/anymal_c.urdf")),
            names(["LF", "RF", "LH", "RH"], ["_HAA", "_HFE", "_KFE", "_FOOT_centre"]),
        ),
        (
            "a1",
            load(include_str!("../../../models/a1/a1.urdf")),
            names(["FL", "FR", "RL", "RR"], ["_hip_joint", "_thigh_joint", "_calf_joint", "_foot"]),
        ),
        (
            "solo12",
            load(include_str!("../../../models/solo12/solo12.urdf")),
            names(["FL", "FR", "HL", "HR"], ["_HAA", "_HFE", "_KFE", "_FOOT"]),
        ),
    ]
}

fn uniform_from(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A configuration with the base at the origin and every joint uniform in ±1.2 rad (within the
/// limits where they are narrower).
fn random_q(model: &dy::Model, uniform: &mut impl FnMut() -> f64) -> Vec<f64> {
    let mut q = dy::neutral(model);
    for j in &model.joints[2..] {
        let (lo, hi) = (j.limits.lower.max(-1.2), j.limits.upper.min(1.2));
        q[j.idx_q] = lo + (hi - lo) * uniform();
    }
    q
}

#[test]
fn forward_kinematics_and_jacobians_equal_the_models_on_every_leg() {
    let mut uniform = uniform_from(3);
    for (name, model, names) in robots() {
        let b = RobotBinding::new(&model, &names).unwrap();
        let mut data = dy::Data::new(&model);
        let mut j = DMatrix::zeros(6, model.nv);
        let (mut worst_p, mut worst_j) = (0.0f64, 0.0f64);
        for _ in 0..200 {
            let q = random_q(&model, &mut uniform);
            dy::forward_kinematics(&model, &mut data, &q).unwrap();
            dy::compute_joint_jacobians(&model, &mut data, &q).unwrap();
            for (leg, &frame) in b.legs.iter().zip(&b.foot_frames) {
                let ql = [q[leg.idx_q], q[leg.idx_q + 1], q[leg.idx_q + 2]];
                let foot = dy::frame_position(&model, &data, frame).unwrap();
                worst_p = worst_p.max((leg.forward(&ql) - foot).amax());
                dy::frame_jacobian(&model, &data, frame, ReferenceFrame::LocalWorldAligned, &mut j).unwrap();
                let jl = j.view((0, leg.idx_v), (3, 3));
                worst_j = worst_j.max((leg.jacobian(&ql) - jl).amax());
            }
        }
        eprintln!("{name}: largest foot position error {worst_p:e} m, Jacobian error {worst_j:e}");
        assert!(worst_p < 1e-9 && worst_j < 1e-9, "{name}: {worst_p:e} m, {worst_j:e}");
        assert_eq!(b.legs.iter().all(|l| l.sagittal), name == "hyq", "{name}: the HyQ form only on HyQ");
    }
}

#[test]
fn inverse_kinematics_reaches_every_reachable_target_on_every_leg() {
    let mut uniform = uniform_from(5);
    for (name, model, names) in robots() {
        let b = RobotBinding::new(&model, &names).unwrap();
        let mut worst = 0.0f64;
        for _ in 0..500 {
            let q = random_q(&model, &mut uniform);
            for leg in &b.legs {
                let ql = [q[leg.idx_q], q[leg.idx_q + 1], q[leg.idx_q + 2]];
                // Either knee reaches the target; the leg bent as in `ql` must reproduce it.
                let leg = leg.with_knee_of(&ql);
                let target = leg.forward(&ql);
                let sol = leg.inverse(&target);
                if sol.clamped_limits || sol.clamped_reach {
                    continue; // the other knee or HAA branch falls outside the limits
                }
                worst = worst.max((leg.forward(&sol.q) - target).amax());
            }
        }
        eprintln!("{name}: largest IK foot error {worst:e} m");
        assert!(worst < 1e-9, "{name}: {worst:e} m");
    }
}

#[test]
fn out_of_reach_targets_are_clamped_and_flagged_never_nan() {
    for (name, model, names) in robots() {
        let b = RobotBinding::new(&model, &names).unwrap();
        for leg in &b.legs {
            for target in [leg.hip + Vector3::new(0.0, 0.0, -5.0), leg.hip, Vector3::new(1e300, 0.0, 0.0)] {
                let sol = leg.inverse(&target);
                assert!(sol.q.iter().all(|x| x.is_finite()), "{name}: {target:?} -> {sol:?}");
                assert!(sol.clamped_reach || sol.clamped_limits, "{name}: {target:?} -> {sol:?}");
            }
        }
    }
}
