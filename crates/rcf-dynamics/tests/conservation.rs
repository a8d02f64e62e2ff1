//! Conservation laws of the forward dynamics: a free-floating tree without gravity and without
//! torques keeps its kinetic energy and its world spatial momentum; a tree in gravity keeps its
//! total energy. The motion is integrated with ABA for 10 s.
//!
//! Integrator: Runge–Kutta–Munthe-Kaas of order 4 (RKMK4, classic RK4 tableau) on the Lie group
//! SE(3) × ℝⁿ, dt = 1 ms. The configuration moves only through `integrate` (q ⊕ ξ, the base by
//! the right SE(3) exponential of its local twist); the stages are expressed in the tangent
//! space at the step's start, ξ' = dexp⁻¹_{−ξ}(v) ≈ v + ½ [ξ, v] + 1/12 [ξ, [ξ, v]] (truncating
//! after two brackets keeps order 4; Munthe-Kaas 1998). The velocity v is a plain vector.
//! `rkmk4_is_fourth_order` checks the order empirically: ratio 15.3 when dt halves (measured;
//! with the bracket terms removed, or with the sign of ½[ξ, v] flipped, it is 4.1 and HyQ's
//! momentum drifts by 5e-7–1.5e-6 over 10 s instead of 1.5e-10).
//!
//! Measured drifts over 10 s at dt = 1 ms (printed with `--nocapture`): random trees ≤ 2e-11,
//! HyQ without gravity 6.3e-11 (energy) and 1.5e-10 (momentum), HyQ in free fall 1.1e-13 (total
//! energy) and 2.4e-10 (linear momentum against p0 + m g t), the pendulum tree 2.9e-12. The bound
//! asserted, 1e-9, is 4–10× the worst of them: well above the round-off and truncation of a
//! 4th-order method at (ω dt) ≈ 1e-2, well below what an order-2 error (≥ 5e-7) would give.

mod common;

use common::*;
use nalgebra::{DVector, Vector3};
use rcf_dynamics::*;

/// The forward dynamics, ABA with zero torques.
struct Dynamics<'m> {
    model: &'m Model,
    data: Data,
    tau: Vec<f64>,
}

impl<'m> Dynamics<'m> {
    fn new(model: &'m Model) -> Self {
        Self { model, data: Data::new(model), tau: vec![0.0; model.nv] }
    }

    fn accel(&mut self, q: &[f64], v: &[f64]) -> DVector<f64> {
        aba(self.model, &mut self.data, q, v, &self.tau, None).unwrap().clone()
    }

    /// ξ' = dexp⁻¹_{−ξ}(w) on the free-flyer block (identity on the ℝ joints).
    fn dexpinv(&self, xi: &[f64], w: &[f64]) -> Vec<f64> {
        let mut out = w.to_vec();
        if self.model.has_floating_base() {
            let x = Motion::new(Vector3::new(xi[0], xi[1], xi[2]), Vector3::new(xi[3], xi[4], xi[5]));
            let m = Motion::new(Vector3::new(w[0], w[1], w[2]), Vector3::new(w[3], w[4], w[5]));
            let xm = x.cross_motion(&m);
            let corr = (xm * 0.5 + x.cross_motion(&xm) * (1.0 / 12.0)).to_vector6();
            for k in 0..6 {
                out[k] += corr[k];
            }
        }
        out
    }

    /// One RKMK4 step of length `dt`.
    fn step(&mut self, q: &mut [f64], v: &mut [f64], dt: f64) {
        let nv = self.model.nv;
        let (c, b) = ([0.0, 0.5, 0.5, 1.0], [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0]);
        let mut kxi: Vec<Vec<f64>> = Vec::with_capacity(4);
        let mut kw: Vec<DVector<f64>> = Vec::with_capacity(4);
        for s in 0..4 {
            // Explicit RK4 tableau: stage s uses only stage s − 1, with weight c[s].
            let (xi, w): (Vec<f64>, Vec<f64>) = if s == 0 {
                (vec![0.0; nv], v.to_vec())
            } else {
                (
                    (0..nv).map(|k| dt * c[s] * kxi[s - 1][k]).collect(),
                    (0..nv).map(|k| v[k] + dt * c[s] * kw[s - 1][k]).collect(),
                )
            };
            let qs = integrate_scaled(self.model, q, &xi, 1.0);
            kw.push(self.accel(&qs, &w));
            kxi.push(self.dexpinv(&xi, &w));
        }
        let xi: Vec<f64> = (0..nv).map(|k| dt * (0..4).map(|s| b[s] * kxi[s][k]).sum::<f64>()).collect();
        let q_new = integrate_scaled(self.model, q, &xi, 1.0);
        q.copy_from_slice(&q_new);
        for k in 0..nv {
            v[k] += dt * (0..4).map(|s| b[s] * kw[s][k]).sum::<f64>();
        }
    }

    /// Kinetic energy, potential energy and world spatial momentum at (q, v).
    fn observe(&mut self, q: &[f64], v: &[f64]) -> (f64, f64, Force) {
        forward_kinematics_vel(self.model, &mut self.data, q, v).unwrap();
        (
            kinetic_energy(self.model, &self.data),
            potential_energy(self.model, &self.data),
            spatial_momentum_world(self.model, &self.data),
        )
    }
}

/// Worst deviations over a run.
#[derive(Debug, Default)]
struct Drift {
    /// max |T(t) − T(0)| / T(0) (no gravity) or max |E(t) − E(0)| / max T (gravity).
    energy: f64,
    /// max |p(t) − p_expected(t)| / |p(0)| (floating base only: a fixed base takes reactions).
    linear_momentum: f64,
    /// max |L(t) − L(0)| / |L(0)| (about the world origin; no gravity only).
    angular_momentum: f64,
}

/// Integrates for `duration` from (q, v) and measures the drifts. With gravity the energy is
/// total (kinetic + potential) and the expected linear momentum grows by m g t.
fn run(model: &Model, q0: &[f64], v0: &[f64], dt: f64, duration: f64) -> Drift {
    let mut dynamics = Dynamics::new(model);
    let (mut q, mut v) = (q0.to_vec(), v0.to_vec());
    let gravity_on = model.gravity.norm() > 0.0;
    let (t0, u0, h0) = dynamics.observe(&q, &v);
    let e0 = if gravity_on { t0 + u0 } else { t0 };
    let mut drift = Drift::default();
    let mut t_max = t0;
    let steps = (duration / dt).round() as usize;
    let mut energy_dev = 0.0f64;
    for n in 1..=steps {
        dynamics.step(&mut q, &mut v, dt);
        let (t, u, h) = dynamics.observe(&q, &v);
        t_max = t_max.max(t);
        let e = if gravity_on { t + u } else { t };
        energy_dev = energy_dev.max((e - e0).abs());
        if model.has_floating_base() {
            let p_expected = h0.lin + model.gravity * (model.total_mass() * n as f64 * dt);
            drift.linear_momentum = drift.linear_momentum.max((h.lin - p_expected).norm() / h0.lin.norm());
        }
        if !gravity_on {
            drift.angular_momentum = drift.angular_momentum.max((h.ang - h0.ang).norm() / h0.ang.norm());
        }
    }
    drift.energy = energy_dev / if gravity_on { t_max } else { t0 };
    drift
}

fn floating_tree(seed: u64) -> (RandomTree, Vec<f64>, Vec<f64>) {
    let mut r = rng(seed);
    let t = random_tree(&mut r, 6, true, Vector3::zeros());
    let q = random_q(&t.model, &mut r);
    let v = random_vec(&mut r, t.model.nv, 1.0);
    (t, q, v)
}

fn hyq_state(model: &Model, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut r = rng(seed);
    let q = hyq::standing(model);
    // Base: 0.5 m/s and 1 rad/s per axis at most; legs: 3 rad/s.
    let mut v = random_vec(&mut r, model.nv, 3.0);
    v[..3].copy_from_slice(&random_vec(&mut r, 3, 0.5));
    v[3..6].copy_from_slice(&random_vec(&mut r, 3, 1.0));
    (q, v)
}

const DT: f64 = 1e-3;
const T_END: f64 = 10.0;
/// Relative drift allowed over 10 s (module header: 4–10× the measured worst).
const BOUND: f64 = 1e-9;

#[test]
fn free_floating_random_trees_conserve_energy_and_momentum_without_gravity() {
    for seed in [1, 2, 3] {
        let (t, q, v) = floating_tree(seed);
        let d = run(&t.model, &q, &v, DT, T_END);
        eprintln!("random tree seed {seed} (nv {}), RKMK4 dt = 1 ms, 10 s, no gravity: {d:?}", t.model.nv);
        // Bound: see the module header (measured ≤ 2e-11 for these trees).
        assert!(d.energy < BOUND, "seed {seed}: energy drift {:e}", d.energy);
        assert!(d.linear_momentum < BOUND, "seed {seed}: linear momentum drift {:e}", d.linear_momentum);
        assert!(d.angular_momentum < BOUND, "seed {seed}: angular momentum drift {:e}", d.angular_momentum);
    }
}

#[test]
fn free_floating_hyq_conserves_energy_and_momentum_without_gravity() {
    let mut model = hyq::model();
    model.gravity = Vector3::zeros();
    let (q, v) = hyq_state(&model, 7);
    let d = run(&model, &q, &v, DT, T_END);
    eprintln!("HyQ, RKMK4 dt = 1 ms, 10 s, no gravity: {d:?}");
    assert!(d.energy < BOUND, "energy drift {:e}", d.energy);
    assert!(d.linear_momentum < BOUND, "linear momentum drift {:e}", d.linear_momentum);
    assert!(d.angular_momentum < BOUND, "angular momentum drift {:e}", d.angular_momentum);
}

#[test]
fn trees_in_gravity_conserve_total_energy() {
    // A fixed-base revolute tree (a chaotic multi-pendulum: no prismatic joints, which would
    // fall without bound) and HyQ falling freely.
    let mut r = rng(11);
    let t = random_tree_with(&mut r, 5, false, Vector3::new(0.0, 0.0, -9.81), 0.0);
    let q = random_q(&t.model, &mut r);
    let v = random_vec(&mut r, t.model.nv, 1.0);
    let d = run(&t.model, &q, &v, DT, T_END);
    eprintln!("fixed-base random pendulum tree (nv {}), RKMK4 dt = 1 ms, 10 s, gravity: {d:?}", t.model.nv);
    assert!(d.energy < BOUND, "pendulum tree: total energy drift {:e}", d.energy);

    let model = hyq::model();
    let (q, v) = hyq_state(&model, 7);
    let d = run(&model, &q, &v, DT, T_END);
    eprintln!("HyQ falling, RKMK4 dt = 1 ms, 10 s, gravity: {d:?}");
    assert!(d.energy < BOUND, "HyQ: total energy drift {:e}", d.energy);
    // In free fall the linear momentum is p(0) + m g t, exactly.
    assert!(d.linear_momentum < BOUND, "HyQ: linear momentum vs p0 + m g t: {:e}", d.linear_momentum);
}

#[test]
fn rkmk4_is_fourth_order() {
    // The end state after 1 s with dt and dt/2, against a dt/8 reference: a 4th-order method
    // divides the error by 2⁴ = 16 when dt halves. Asserted > 10 (an order-2 method gives 4).
    let mut model = hyq::model();
    model.gravity = Vector3::zeros();
    let (q0, v0) = hyq_state(&model, 7);
    let end = |dt: f64| {
        let mut dy = Dynamics::new(&model);
        let (mut q, mut v) = (q0.clone(), v0.clone());
        for _ in 0..(1.0 / dt).round() as usize {
            dy.step(&mut q, &mut v, dt);
        }
        (q, v)
    };
    let (qr, vr) = end(0.5e-3);
    let err = |dt: f64| {
        let (q, v) = end(dt);
        let mut dq = vec![0.0; model.nv];
        difference(&model, &qr, &q, &mut dq).unwrap();
        amax(&dq).max(max_diff(&v, &vr))
    };
    let (e1, e2) = (err(8e-3), err(4e-3));
    eprintln!("RKMK4 end-state error after 1 s: dt 8 ms {e1:.3e}, dt 4 ms {e2:.3e}, ratio {:.1}", e1 / e2);
    assert!(e1 / e2 > 10.0, "order check: ratio {}", e1 / e2);
}
