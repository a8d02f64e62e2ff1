//! Stability and accuracy of the step against the time step, with the default contact
//! parameters: for each dt, the PD stand (5 s), a drop from 10 cm onto the PD-held posture
//! (4 s), a limp fall (zero torques, 8 s) and a free flight (energy drift, 10 s).
//!
//!     cargo run --release -p rcf-sim --example dt_sweep
//!
//! "stable" means: no error from the step, and the end state at rest where it should be (stand:
//! base height within 1 mm of the expected; drop: at rest on its four feet with the mean foot
//! penetration within 5 % of m g / (4 k); limp: at rest, nothing deeper than 1 cm).

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use rcf_dynamics::{self as rd, hyq};
use rcf_sim::{JointOptions, SimConfig, Terrain, World};

fn stand(dt: f64) -> Result<f64, String> {
    let cfg = SimConfig { dt, ..SimConfig::default() };
    let k = cfg.contact.stiffness;
    let mut w = hyq_world(cfg, 0.0);
    let ctl = StandController::hyq(w.model(), 400.0, 15.0);
    let mut tau = vec![0.0; 12];
    for _ in 0..(5.0 / dt).round() as usize {
        ctl.torques(w.sensors(), &mut tau);
        w.step(&tau).map_err(|e| e.to_string())?;
    }
    let model = hyq::model();
    let q = standing_q(&model, 0.0);
    let mut data = rd::Data::new(&model);
    rd::forward_kinematics(&model, &mut data, &q).unwrap();
    let mean_h = hyq::FOOT_FRAMES
        .iter()
        .map(|f| rd::frame_position(&model, &data, model.frame_id(f).unwrap()).unwrap().z - q[2])
        .sum::<f64>()
        / 4.0;
    let z_exp = hyq::FOOT_RADIUS - model.total_mass() * 9.81 / (4.0 * k) - mean_h;
    let err = w.truth().base_position.z - z_exp;
    if err.abs() > 1e-3 || w.truth().base_linear_velocity.norm() > 1e-2 {
        return Err(format!("height error {:.2} mm, |v| {:.2e}", err * 1e3, w.truth().base_linear_velocity.norm()));
    }
    Ok(err)
}

fn drop(dt: f64) -> Result<(f64, f64), String> {
    let cfg = SimConfig { dt, ..SimConfig::default() };
    let k = cfg.contact.stiffness;
    let mut w = hyq_world(cfg, 0.1);
    let ctl = StandController::hyq(w.model(), 500.0, 20.0);
    let mut tau = vec![0.0; 12];
    let mut fmax: f64 = 0.0;
    for _ in 0..(4.0 / dt).round() as usize {
        ctl.torques(w.sensors(), &mut tau);
        w.step(&tau).map_err(|e| e.to_string())?;
        fmax = fmax.max(w.truth().contact_force.z);
    }
    let t = w.truth();
    let mean = (0..4).map(|i| t.contacts[i].penetration).sum::<f64>() / 4.0;
    let exp = w.model().total_mass() * 9.81 / (4.0 * k);
    let rel = mean / exp - 1.0;
    if t.active_contacts != 4 || t.base_linear_velocity.norm() > 1e-2 || rel.abs() > 0.05 {
        return Err(format!(
            "{} contacts, |v| {:.2e}, penetration error {:+.1} %",
            t.active_contacts,
            t.base_linear_velocity.norm(),
            rel * 100.0
        ));
    }
    Ok((rel, fmax))
}

fn limp(dt: f64) -> Result<f64, String> {
    let cfg = SimConfig { dt, ..SimConfig::default() };
    let mut w = hyq_world(cfg, 0.0);
    for _ in 0..(8.0 / dt).round() as usize {
        w.step(&[0.0; 12]).map_err(|e| e.to_string())?;
    }
    let t = w.truth();
    let deepest = t.contacts.iter().map(|c| c.penetration).fold(f64::NEG_INFINITY, f64::max);
    if t.base_linear_velocity.norm() > 1e-2 || deepest > 0.01 {
        return Err(format!("|v| {:.2e}, deepest {:.1} mm", t.base_linear_velocity.norm(), deepest * 1e3));
    }
    Ok(deepest)
}

fn free_flight(dt: f64) -> f64 {
    let mut model = hyq::model();
    model.gravity = nalgebra::Vector3::zeros();
    let cfg = SimConfig {
        dt,
        joints: JointOptions { damping: Some(0.0), position_limits: false, ..JointOptions::default() },
        ..SimConfig::default()
    };
    let mut q = hyq::standing(&model);
    q[2] = 10.0;
    let mut w = World::new(model, Terrain::default(), cfg).unwrap();
    let mut v = vec![0.3, -0.2, 0.1, 0.5, -0.3, 0.8];
    v.extend((0..12).map(|j| 1.2 * ((j as f64) * 1.7 + 0.3).sin()));
    w.set_state(&q, &v).unwrap();
    let e0 = w.truth().kinetic_energy;
    for _ in 0..(10.0 / dt).round() as usize {
        if w.step(&[0.0; 12]).is_err() {
            return f64::NAN;
        }
    }
    w.truth().kinetic_energy / e0 - 1.0
}

fn main() {
    println!("dt [ms] | PD stand: height error | drop: mean penetration error, peak GRF | limp fall: deepest at rest | free flight: energy drift 10 s");
    for dt_ms in [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 15.0, 20.0] {
        let dt = dt_ms * 1e-3;
        let s = match stand(dt) {
            Ok(e) => format!("{:+.3} mm", e * 1e3),
            Err(e) => format!("UNSTABLE ({e})"),
        };
        let d = match drop(dt) {
            Ok((rel, f)) => format!("{:+.3} %, {:.0} N", rel * 100.0, f),
            Err(e) => format!("UNSTABLE ({e})"),
        };
        let l = match limp(dt) {
            Ok(p) => format!("{:.2} mm", p * 1e3),
            Err(e) => format!("UNSTABLE ({e})"),
        };
        println!("{dt_ms:>5} | {s} | {d} | {l} | {:+.2e}", free_flight(dt));
    }
}
