//! Free flight: HyQ high above the ground, no gravity, no dissipation (joint damping and friction
//! off, position limits off), all joints and the base moving. The energy stays constant up to the
//! integrator's bounded oscillation, and the linear and angular momenta are conserved.

mod common;

use rcf_dynamics::hyq;
use rcf_sim::{JointOptions, SimConfig, Terrain, World};

/// (relative energy drift at the end, max |ΔE|/E, max |Δp|/|p|, max |ΔL|/|L|, E0 [J], mean power the
/// URDF joint damping (0.1 N·m·s/rad) would dissipate [W]).
fn free_flight(dt: f64, seconds: f64) -> (f64, f64, f64, f64, f64, f64) {
    let mut model = hyq::model();
    model.gravity = nalgebra::Vector3::zeros();
    let cfg = SimConfig {
        dt,
        joints: JointOptions {
            damping: Some(0.0),
            friction: Some(0.0),
            position_limits: false,
            ..JointOptions::default()
        },
        ..SimConfig::default()
    };
    let mut q = hyq::standing(&model);
    q[2] = 10.0;
    let mut w = World::new(model, Terrain::Flat { height: 0.0 }, cfg).unwrap();
    // Base twist (local) and joint rates of about 1 rad/s, all different.
    let mut v = vec![0.3, -0.2, 0.1, 0.5, -0.3, 0.8];
    v.extend((0..12).map(|j| 1.2 * ((j as f64) * 1.7 + 0.3).sin()));
    w.set_state(&q, &v).unwrap();
    let t0 = w.truth().clone();
    let e0 = t0.kinetic_energy;
    let (mut de_max, mut dp_max, mut dl_max) = (0.0f64, 0.0f64, 0.0f64);
    let mut e_end = e0;
    let mut damping_work = 0.0;
    let n = (seconds / dt).round() as usize;
    for _ in 0..n {
        w.step(&[0.0; 12]).unwrap();
        let t = w.truth();
        assert_eq!(t.active_contacts, 0);
        de_max = de_max.max((t.kinetic_energy - e0).abs() / e0);
        dp_max = dp_max.max((t.linear_momentum - t0.linear_momentum).norm() / t0.linear_momentum.norm());
        dl_max = dl_max.max((t.angular_momentum_com - t0.angular_momentum_com).norm() / t0.angular_momentum_com.norm());
        e_end = t.kinetic_energy;
        damping_work += 0.1 * w.v()[6..].iter().map(|x| x * x).sum::<f64>() * dt;
    }
    ((e_end - e0) / e0, de_max, dp_max, dl_max, e0, damping_work / seconds)
}

/// Semi-implicit Euler in free flight (10 s, every joint at ~1 rad/s, the base tumbling at
/// ~1 rad/s). The velocity-product terms are explicit, so the energy error is first order in dt
/// and grows linearly in time (a slow gain, measured in the README); the momenta drift at first
/// order too (the update balances the momentum of (q_k, v⁺), the state's is that of
/// (q_{k+1}, v⁺)). The thresholds scale with dt from the 1 ms measurement (energy 4.9e-3,
/// momenta 2.7e-3 and 1.2e-3) with a factor 2 of margin, and halving dt must shrink every
/// error (first order). The energy gain is compared with what the URDF's own joint damping
/// (0.1 N·m·s/rad, turned off here) dissipates in the same motion.
#[test]
fn free_flight_conserves_energy_and_momentum() {
    let mut prev: Option<[f64; 3]> = None;
    for dt in [1e-3, 5e-4] {
        let (drift, de_max, dp_max, dl_max, e0, p_damp) = free_flight(dt, 10.0);
        let gain_w = drift * e0 / 10.0;
        eprintln!(
            "free flight 10 s, dt {} ms: E0 {e0:.2} J, energy drift {:+.2e} (end), max |dE|/E {:.2e} (mean gain {:.2e} W vs {:.2} W the URDF joint damping would dissipate); max |dp|/|p| {:.2e}, max |dL_com|/|L| {:.2e}",
            dt * 1e3,
            drift,
            de_max,
            gain_w,
            p_damp,
            dp_max,
            dl_max
        );
        let s = dt / 1e-3;
        assert!(de_max < 1e-2 * s);
        assert!(dp_max < 5e-3 * s && dl_max < 5e-3 * s);
        // The numerical gain is negligible next to the robot's real dissipation.
        assert!(gain_w < 0.05 * p_damp);
        let now = [de_max, dp_max, dl_max];
        if let Some(p) = prev {
            for k in 0..3 {
                assert!(now[k] < 0.75 * p[k], "first order: the error shrinks with dt ({now:?} vs {p:?})");
            }
        }
        prev = Some(now);
    }
}
