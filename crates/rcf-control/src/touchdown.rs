//! Touchdown detection from joint torques (Sec. III-A: "the foot touchdown event is recognized").
//!
//! The force the ground exerts on foot `i` is estimated from the leg's measured joint torques
//! minus the torques the leg needs for its own motion: with `τ = b_j − J_c,jᵀ λ` (see
//! [`crate::inverse_dynamics`]), `λ_i = −(J_i,legᵀ)⁻¹ (τ_meas − b_leg)`, where `J_i,leg` is the
//! 3 × 3 block of the foot's Jacobian on the leg's own joints and `b_leg` the leg's rows of
//! `M q̈ + h` (from RNEA) at the *measured* accelerations ([`MeasuredAcceleration`]).

use crate::coords::{dynamics, leg_values, NJ, NV};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Touchdown detection parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TouchdownParams {
    /// Vertical force threshold \[N\] (notes: ≈ 50 N; default 50).
    pub force_threshold: f64,
    /// How long the estimated force must stay above the threshold before a touchdown is accepted,
    /// and at or below it before a young stance is taken as a false touchdown \[s\] (default
    /// 0.001: one sample at 1 kHz, the notes' rule). A longer window filters the estimate's
    /// spikes but the target keeps descending into the ground until the touchdown is accepted
    /// (measured with 10 ms: the trot without push recovery fell at 150 N instead of 250 N,
    /// `examples/push_table.rs --touchdown-confirm`).
    pub confirm_time: f64,
    /// A stance whose foot unloads within this time of its touchdown was a false touchdown (a
    /// brush against the ground, a bounce): the leg searches on \[s\] (default 0: never). Later in
    /// the stance an unloading foot is real (a leg lifted by the trunk's roll under a push) and
    /// must be left alone: extending it rolls the trunk further (measured: rejecting at any time
    /// in the first half of the stance felled the trot at 250 N with and without push recovery).
    pub bounce_time: f64,
    /// Time constant of the low-pass filter on the finite-differenced joint and trunk angular
    /// velocities that give the foot-force estimate its accelerations \[s\] (default 0.005; see
    /// [`MeasuredAcceleration`]).
    pub acceleration_filter_tau: f64,
}

impl Default for TouchdownParams {
    fn default() -> Self {
        Self { force_threshold: 50.0, confirm_time: 0.001, bounce_time: 0.0, acceleration_filter_tau: 0.005 }
    }
}

/// The generalised acceleration the foot-force estimate subtracts, from real sensors only:
/// the trunk's linear acceleration from the accelerometer, its angular acceleration and the joint
/// accelerations as low-passed finite differences of the gyro and the joint velocity readings.
///
/// DEVIATION (docs/paper-map.md, Sec. III-A): the paper does not say which accelerations its
/// torque-based touchdown estimate uses. With the *desired* ones, a swing leg that lags its
/// target (a capture step retargeted at 1–2 m/s) reads its own inertia as ground force: measured
/// in a 300 N·m yaw push, an airborne foot read 111 N, was taken as touched down 2 cm above the
/// ground and stayed in the air for its whole stance, and the trunk fell over the one foot left.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeasuredAcceleration {
    /// Last tick's readings, `[ω_b (3), q̇ (NJ)]`; `None` before the first.
    previous: Option<[f64; 3 + NJ]>,
    /// The filtered derivative of the same, `[ω̇_b, q̈]`.
    filtered: [f64; 3 + NJ],
}

impl MeasuredAcceleration {
    /// Takes this tick's gyro reading `gyro` (base axes) \[rad/s\] and joint velocities `qd`
    /// \[rad/s\]; returns the filtered `[ω̇_b, q̈]` (zero on the first tick). `dt` is the tick and
    /// `tau` the filter's time constant \[s\] (0: the raw difference).
    pub fn update(&mut self, gyro: &Vector3<f64>, qd: &[f64; NJ], dt: f64, tau: f64) -> [f64; 3 + NJ] {
        let mut now = [0.0; 3 + NJ];
        now[..3].copy_from_slice(gyro.as_slice());
        now[3..].copy_from_slice(qd);
        if let Some(prev) = self.previous {
            let alpha = dt / (tau + dt);
            for k in 0..3 + NJ {
                let raw = (now[k] - prev[k]) / dt;
                self.filtered[k] += alpha * (raw - self.filtered[k]);
            }
        }
        self.previous = Some(now);
        self.filtered
    }
}

/// The signed time a foot's load has kept its side of the threshold \[s\]: positive while the
/// estimated vertical force `fz` \[N\] stays above `threshold`, negative while it stays at or
/// below; `timer` is last tick's value, `dt` the tick. A change of side restarts the count.
pub fn load_timer(timer: f64, fz: f64, threshold: f64, dt: f64) -> f64 {
    if fz > threshold {
        timer.max(0.0) + dt
    } else {
        timer.min(0.0) - dt
    }
}

/// Estimated ground force on foot `leg` (world frame) \[N\]. `j_foot` is the foot's 3 × 18 linear
/// Jacobian (LocalWorldAligned), `b` the RNEA output `M q̈ + h` (both in the order of
/// [`crate::coords::dynamics`]), `tau_meas` the 12 measured torques.
pub fn foot_force_from_torques(
    j_foot: &SMatrix<f64, 3, NV>,
    b: &SVector<f64, NV>,
    tau_meas: &[f64; NJ],
    leg: usize,
) -> Vector3<f64> {
    let c0 = dynamics::leg(leg).start;
    let jl: Matrix3<f64> = j_foot.fixed_view::<3, 3>(0, c0).into_owned();
    let t = leg_values(tau_meas, leg);
    let r = Vector3::new(t[0] - b[c0], t[1] - b[c0 + 1], t[2] - b[c0 + 2]);
    // A leg at a singularity gives no force estimate (a torque there maps to any force).
    match crate::leg_ik::leg_jacobian_inverse(&jl.transpose()) {
        Some(inv) => -(inv * r),
        None => Vector3::zeros(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_load_timer_counts_each_side_of_the_threshold_and_restarts_on_a_change() {
        let (th, dt) = (50.0, 0.001);
        let mut t = 0.0;
        for k in 1..=3 {
            t = load_timer(t, 60.0, th, dt);
            assert!((t - k as f64 * dt).abs() < 1e-15, "{t}");
        }
        // At the threshold counts as unloaded; the count restarts from zero.
        t = load_timer(t, 50.0, th, dt);
        assert_eq!(t, -dt);
        t = load_timer(t, 10.0, th, dt);
        assert_eq!(t, -2.0 * dt);
        assert_eq!(load_timer(t, 51.0, th, dt), dt);
    }

    #[test]
    fn the_measured_acceleration_differentiates_a_ramp_and_starts_at_zero() {
        let (dt, tau) = (0.001, 0.005);
        let mut m = MeasuredAcceleration::default();
        // Velocities growing at 2 rad/s² (gyro) and 3 rad/s² (joints).
        let at = |k: f64| (Vector3::repeat(2.0 * k * dt), [3.0 * k * dt; NJ]);
        let (w, qd) = at(0.0);
        assert_eq!(m.update(&w, &qd, dt, tau), [0.0; 3 + NJ]);
        let mut a = [0.0; 3 + NJ];
        for k in 1..200 {
            let (w, qd) = at(k as f64);
            a = m.update(&w, &qd, dt, tau);
        }
        // After 40 time constants the filter has converged to the ramp's slope.
        for (k, v) in a.iter().enumerate() {
            let e = if k < 3 { 2.0 } else { 3.0 };
            assert!((v - e).abs() < 1e-9, "{k}: {v}");
        }
        // tau = 0: the raw difference at once.
        let mut raw = MeasuredAcceleration::default();
        raw.update(&Vector3::zeros(), &[0.0; NJ], dt, 0.0);
        let a = raw.update(&Vector3::new(0.001, 0.0, 0.0), &[0.002; NJ], dt, 0.0);
        assert!((a[0] - 1.0).abs() < 1e-12 && (a[3] - 2.0).abs() < 1e-12);
    }
}
