//! HyQ standing under a joint PD with static-balance feed-forward, and pushed: the stand holds its
//! height for 10 s, and a push changes the momentum exactly by the external impulse.
//!
//! The controller (tests/common): τ = Kp (q_des − q) − Kd q̇ + τ_ff with Kp = 400 N·m/rad,
//! Kd = 15 N·m·s/rad on the encoder readings, q_des the SRDF standing joint angles, and τ_ff the
//! joint torques that statically balance gravity with the four feet on the ground
//! (`τ_ff = g_j − J_c,jᵀ λ`, λ the minimum-norm foot forces with `J_c,baseᵀ λ = g_base`).

mod common;

use common::*;
use nalgebra::Vector3;
use rcf_dynamics::{self as rd, hyq};
use rcf_sim::{Disturbance, SimConfig, Start};

const G: f64 = 9.81;

/// Expected standing base height: the feet centres at r − δ_i with Σ k δ_i = m g, i.e. the base
/// at `r − m g / (4 k) − mean_i(h_i)`, h_i the foot-centre height below the base at q_des.
fn expected_base_height(k: f64) -> f64 {
    let model = hyq::model();
    let q = standing_q(&model, 0.0);
    let mut data = rd::Data::new(&model);
    rd::forward_kinematics(&model, &mut data, &q).unwrap();
    let mean_h = hyq::FOOT_FRAMES
        .iter()
        .map(|f| rd::frame_position(&model, &data, model.frame_id(f).unwrap()).unwrap().z - q[2])
        .sum::<f64>()
        / 4.0;
    hyq::FOOT_RADIUS - model.total_mass() * G / (4.0 * k) - mean_h
}

#[test]
fn pd_stand_holds_its_height_for_ten_seconds() {
    let cfg = SimConfig::default();
    let z_exp = expected_base_height(cfg.contact.stiffness);
    let mut w = hyq_world(cfg, 0.0);
    let ctl = StandController::hyq(w.model(), 400.0, 15.0);
    let (mut zmin, mut zmax, mut tilt, mut drift, mut bad_contacts) =
        (f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64, 0);
    let mut joint_err: f64 = 0.0;
    run_stand(&mut w, &ctl, 10.0, |w| {
        let t = w.truth();
        if t.time >= 1.0 {
            zmin = zmin.min(t.base_position.z);
            zmax = zmax.max(t.base_position.z);
            let (r, p, _) = t.base_orientation.euler_angles();
            tilt = tilt.max(r.abs()).max(p.abs());
            drift = drift.max(t.base_position.xy().norm());
            for j in 0..12 {
                joint_err = joint_err.max((w.q()[7 + j] - ctl.q_des[j]).abs());
            }
        }
        if t.time >= 0.05 && !(t.active_contacts == 4 && (0..4).all(|i| t.contacts[i].touching)) {
            bad_contacts += 1;
        }
    });
    let z = w.truth().base_position.z;
    eprintln!(
        "stand 10 s: base z {z:.6} m (expected {z_exp:.6}, error {:+.3} mm), range over 1-10 s [{:.6}, {:.6}], max roll/pitch {:.2e} rad, horizontal drift {:.2e} m, max joint error {:.2e} rad, steps not on exactly the 4 feet: {bad_contacts}",
        (z - z_exp) * 1e3,
        zmin,
        zmax
        ,tilt, drift, joint_err
    );
    // The feet rest where they touched down; the PD holds the posture up to the mismatch between
    // the feed-forward's minimum-norm forces and the springs' (joint error ~1e-3 rad, i.e.
    // ≲ 0.3 mm at the feet): 0.5 mm.
    assert!((z - z_exp).abs() < 5e-4);
    assert!(zmax - zmin < 1e-4, "the height stays put after the first second");
    assert!(tilt < 5e-3 && drift < 1e-3);
    assert_eq!(bad_contacts, 0);
}

/// Momentum balance of a lateral push of `force` [N] at the centre of the trunk's right side
/// for 1 s from t = 1 s, observed until t = 2.5 s.
struct PushRun {
    /// |Δp − J_ext| / |F T| over the whole window.
    lin_err: f64,
    /// |ΔL − M_ext| / (|F T| · 0.6 m) over the whole window (about the world origin).
    ang_err: f64,
    /// Same as `lin_err` over the first 50 ms of the push.
    err50: f64,
    /// Δp_y, push impulse and contact impulse (y) over the first 50 ms [N·s].
    first50: (f64, f64, f64),
    /// Largest lateral base displacement [m] and the contacts at the end.
    ymax: f64,
    contacts_end: usize,
    feet_end: usize,
}

fn push_run(force: f64) -> PushRun {
    let cfg = SimConfig::default();
    let dt = cfg.dt;
    let mut w = hyq_world(cfg, 0.0);
    let ctl = StandController::hyq(w.model(), 400.0, 15.0);
    let push = Vector3::new(0.0, force, 0.0);
    // Centre of the right side of the trunk box (1.0 × 0.34 × 0.18), pushing to the left.
    w.add_disturbance(Disturbance::force("trunk", Vector3::new(0.0, -0.17, 0.0), push, Start::At(1.0), 1.0)).unwrap();
    run_stand(&mut w, &ctl, 1.0, |_| {});
    let m = w.model().total_mass();
    let weight = w.model().gravity * m;
    let (p0, l0, y0) = (w.truth().linear_momentum, w.truth().angular_momentum_origin, w.truth().base_position.y);
    let mut com_prev = w.truth().com;
    let (mut imp, mut imp_contact, mut ang_imp, mut imp_push) =
        (Vector3::zeros(), Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    let mut early = None;
    let mut ymax: f64 = 0.0;
    run_stand(&mut w, &ctl, 1.5, |w| {
        let t = w.truth();
        imp += (t.contact_force + t.disturbance_force + weight) * dt;
        imp_contact += t.contact_force * dt;
        imp_push += t.disturbance_force * dt;
        // Moments about the world origin; gravity acts at the centre of mass of the step's start
        // (the configuration the forces were evaluated at).
        ang_imp += (t.contact_torque_origin + t.disturbance_torque_origin + com_prev.cross(&weight)) * dt;
        com_prev = t.com;
        ymax = ymax.max(t.base_position.y - y0);
        if early.is_none() && t.time >= 1.05 - 1e-9 {
            early = Some((t.linear_momentum - p0, imp_push, imp_contact, imp));
        }
    });
    let t = w.truth();
    let scale = force * 1.0;
    let (dp50, push50, contact50, imp50) = early.unwrap();
    assert!((imp_push.y - force).abs() < 1e-9, "the push lasts exactly round(1 s / dt) steps");
    let run = PushRun {
        lin_err: (t.linear_momentum - p0 - imp).norm() / scale,
        ang_err: (t.angular_momentum_origin - l0 - ang_imp).norm() / (scale * 0.6),
        err50: (dp50 - imp50).norm() / push50.norm(),
        first50: (dp50.y, push50.y, contact50.y),
        ymax,
        contacts_end: t.active_contacts,
        feet_end: (0..4).filter(|&i| t.contacts[i].touching).count(),
    };
    eprintln!(
        "push {force} N x 1 s: |dp - J_ext| / |F T| = {:.2e}, |dL - M_ext| / (|F T| 0.6 m) = {:.2e}; first 50 ms: dp_y {:.4} N s = push {:.4} + contacts {:.4} (error {:.2e}); max lateral displacement {:.3} m; at the end {} contacts, {} feet",
        run.lin_err, run.ang_err, run.first50.0, run.first50.1, run.first50.2, run.err50, run.ymax, run.contacts_end, run.feet_end
    );
    run
}

/// A 150 N lateral push for 1 s, which the PD stand withstands: over the push and 0.5 s after,
/// the change of total linear momentum equals the external impulse
/// ∫(F_push + Σ contact forces + m g) dt, and the angular momentum about the world origin the external moment. The discrete
/// update balances the momentum of (q_k, v⁺) exactly; the ground truth evaluates it at
/// (q_{k+1}, v⁺), an O(dt · Δv) difference per step that mostly cancels over the window.
/// Measured 2.5e-7 (linear) and 2.2e-7 (angular): threshold 1e-5. Over the first 50 ms (the
/// onset of the push, not yet cancelled) 3e-5: threshold 1e-3.
#[test]
fn lateral_push_changes_momentum_by_the_external_impulse() {
    let r = push_run(150.0);
    assert!(r.lin_err < 1e-5);
    assert!(r.ang_err < 1e-5);
    // In the first 50 ms the push dominates; the feet's friction takes a few per cent.
    assert!(r.err50 < 1e-3);
    assert!(r.first50.0 > 0.9 * r.first50.1 && r.first50.2 < 0.0);
    // It moves to the left and stays on its feet.
    assert!(r.ymax > 0.01 && r.ymax < 0.2);
    assert_eq!((r.contacts_end, r.feet_end), (4, 4));
}

/// A 300 N push knocks the PD stand over (the paper's robot needs push recovery for such pushes);
/// the momentum balance still holds to the brief's 1 % through the impacts of the fall (steps
/// with large Δv make the O(dt · Δv) term visible; measured 9e-3 linear, 2e-3 angular), and to
/// 1e-3 over the first 50 ms (measured 6e-5).
#[test]
fn a_300_newton_push_knocks_the_stand_over_with_momentum_balanced() {
    let r = push_run(300.0);
    assert!(r.lin_err < 1e-2);
    assert!(r.ang_err < 1e-2);
    assert!(r.err50 < 1e-3);
    assert!(r.ymax > 0.5, "it is pushed over");
}

/// A yaw torque (the paper's Table I disturbance) triggered by an event acts from the next step
/// for exactly its duration.
#[test]
fn triggered_yaw_torque_acts_for_its_duration() {
    let cfg = SimConfig::default();
    let mut w = hyq_world(cfg, 0.0);
    let ctl = StandController::hyq(w.model(), 400.0, 15.0);
    let id =
        w.add_disturbance(Disturbance::torque("trunk", Vector3::new(0.0, 0.0, 100.0), Start::OnTrigger, 1.0)).unwrap();
    run_stand(&mut w, &ctl, 0.5, |w| assert_eq!(w.truth().disturbance_torque_origin, Vector3::zeros()));
    assert!(!w.disturbance_active(id));
    w.trigger_disturbance(id).unwrap();
    assert!(w.disturbance_active(id));
    let mut steps_on = 0;
    let (_, _, yaw0) = w.truth().base_orientation.euler_angles();
    let mut yaw_max: f64 = 0.0;
    run_stand(&mut w, &ctl, 2.0, |w| {
        let t = w.truth();
        if t.disturbance_torque_origin.z == 100.0 {
            steps_on += 1;
        }
        yaw_max = yaw_max.max(t.base_orientation.euler_angles().2 - yaw0);
    });
    eprintln!(
        "yaw torque 100 N m x 1 s (triggered at t = 0.5 s): applied for {steps_on} steps, max yaw {:.2} deg",
        yaw_max.to_degrees()
    );
    assert_eq!(steps_on, 1000);
    assert!(yaw_max > 0.0);
}
