//! Touchdown detection from joint torques (Sec. III-A: "the foot touchdown event is recognized").
//!
//! The force the ground exerts on foot `i` is estimated from the leg's measured joint torques
//! minus the torques the leg needs for its own motion: with `τ = b_j − J_c,jᵀ λ` (see
//! [`crate::inverse_dynamics`]), the robot's generalised external force
//! `e = M q̈ + h − τ_S = Σ J_iᵀ f_i (+ a push)` is read from the measured torques, velocities and
//! accelerations ([`ExternalForceObserver`]), and `f_i = (J_i,legᵀ)⁻¹ e_leg`, where `J_i,leg` is
//! the 3 × 3 block of the foot's Jacobian on the leg's own joints and `e_leg` the leg's rows of `e`.

use crate::coords::{dynamics, NJ, NV};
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
    /// Time constant of the external-force observer: the first-order low pass the estimated
    /// generalised external force goes through \[s\] (default 0.0025, 64 Hz; see
    /// [`ExternalForceObserver`]). The estimate lags the stance feet's real loads by this much,
    /// and they weight the leg odometry and time the touchdowns: measured with typical sensor
    /// noise (`SensorConfig::typical`), 5 ms cost push recovery its effect at Table I's 300 N·m
    /// (50 trials: yaw with / without 1.00 and 1.02 on two seed sets, against 0.84 and 0.84 with
    /// 2.5 ms). Shorter lets the noise through: the largest force a foot read after 15 ms in the
    /// air was 35 N with 1 ms, 20 N with 2.5 ms (the touchdown threshold is 50 N).
    pub observer_tau: f64,
}

impl Default for TouchdownParams {
    fn default() -> Self {
        Self { force_threshold: 50.0, confirm_time: 0.001, bounce_time: 0.0, observer_tau: 0.0025 }
    }
}

/// The robot's generalised external force `e = M(q) q̈ + h(q, q̇) − τ_S` (the ground forces and any
/// push through their Jacobians), from real sensors only and low-passed: a discrete
/// generalised-momentum observer.
///
/// The momentum observer (De Luca and Mattone, ICRA 2005; used for contact estimation on legged
/// robots since MIT's Cheetah 3) integrates `ṗ = τ_S + e − Cᵀq̇ + g` with `p = M q̇` and returns
/// `r` with `ṙ = (e − r)/τ`: the external force through a first-order low pass, without
/// differentiating a velocity. At a fixed tick the same `r` is the low pass of the residual
/// `M Δq̇/Δt + h − τ_S` (the momentum's increment less the known forces' impulse, `M` changing
/// by a negligible amount in a tick), which is how it is computed here: [`Self::accelerations`]
/// gives the raw finite differences of the gyro and the joint velocities, the controller's RNEA
/// turns them (with the accelerometer's reading) into `M q̈ + h`, and [`Self::filter`] low-passes
/// the residual. Every term goes through the same filter.
///
/// DEVIATION (docs/paper-map.md, Sec. III-A): the paper does not say how its torque-based
/// estimate obtains the leg's dynamics. With the *desired* accelerations, a swing leg that lags
/// its target (a capture step retargeted at 1–2 m/s) read its own inertia as ground force
/// (a 300 N·m yaw push: an airborne foot read 111 N, was taken as touched down 2 cm above the
/// ground, and the trunk fell over the one foot left). With low-passed accelerations against raw
/// torques (this estimate's previous form), a torque step in the air — the swing PD at lift-off,
/// a retargeted capture step — moves `q̈` at once but its filtered copy 5 ms later, and the
/// leg's `M Δq̈` was read as ground force: bounding front feet in the air read −260…−365 N
/// sideways and were taken as struck by an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExternalForceObserver {
    /// Last tick's readings, `[ω_b (3), q̇ (NJ)]`; `None` before the first.
    previous: Option<[f64; 3 + NJ]>,
    /// The filtered external force (the order of [`crate::coords::dynamics`]); `None` before the
    /// first tick.
    external: Option<SVector<f64, NV>>,
}

impl ExternalForceObserver {
    /// Takes this tick's gyro reading `gyro` (base axes) \[rad/s\] and joint velocities `qd`
    /// \[rad/s\]; returns the raw finite differences `[ω̇_b, q̈]` over the tick `dt` (zero on the
    /// first tick).
    pub fn accelerations(&mut self, gyro: &Vector3<f64>, qd: &[f64; NJ], dt: f64) -> [f64; 3 + NJ] {
        let mut now = [0.0; 3 + NJ];
        now[..3].copy_from_slice(gyro.as_slice());
        now[3..].copy_from_slice(qd);
        let acc = match self.previous {
            Some(prev) => std::array::from_fn(|k| (now[k] - prev[k]) / dt),
            None => [0.0; 3 + NJ],
        };
        self.previous = Some(now);
        acc
    }

    /// Takes this tick's raw external force `raw` (`M q̈ + h − τ_S` at [`Self::accelerations`]);
    /// returns it low-passed with the time constant `tau` \[s\] over the tick `dt` (0: `raw`
    /// itself). The first tick's value starts the filter.
    pub fn filter(&mut self, raw: &SVector<f64, NV>, dt: f64, tau: f64) -> SVector<f64, NV> {
        let alpha = dt / (tau + dt);
        let e = match self.external {
            Some(e) => e + (raw - e) * alpha,
            None => *raw,
        };
        self.external = Some(e);
        e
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
/// Jacobian (LocalWorldAligned), `external` the generalised external force
/// ([`ExternalForceObserver`]), both in the order of [`crate::coords::dynamics`].
pub fn foot_force_from_torques(j_foot: &SMatrix<f64, 3, NV>, external: &SVector<f64, NV>, leg: usize) -> Vector3<f64> {
    let c0 = dynamics::leg(leg).start;
    let jl: Matrix3<f64> = j_foot.fixed_view::<3, 3>(0, c0).into_owned();
    let e = external.fixed_rows::<3>(c0).into_owned();
    // A leg at a singularity gives no force estimate (a torque there maps to any force).
    match crate::leg_ik::leg_jacobian_inverse(&jl.transpose()) {
        Some(inv) => inv * e,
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
    fn the_observer_differences_the_velocities_without_a_filter() {
        let dt = 0.001;
        let mut o = ExternalForceObserver::default();
        // Velocities growing at 2 rad/s² (gyro) and 3 rad/s² (joints): the slope from the second
        // tick on, zero on the first.
        let at = |k: f64| (Vector3::repeat(2.0 * k * dt), [3.0 * k * dt; NJ]);
        let (w, qd) = at(0.0);
        assert_eq!(o.accelerations(&w, &qd, dt), [0.0; 3 + NJ]);
        let (w, qd) = at(1.0);
        let a = o.accelerations(&w, &qd, dt);
        for (k, v) in a.iter().enumerate() {
            let e = if k < 3 { 2.0 } else { 3.0 };
            assert!((v - e).abs() < 1e-9, "{k}: {v}");
        }
    }

    #[test]
    fn the_observer_starts_at_the_first_reading_and_low_passes_the_rest() {
        let (dt, tau) = (0.001, 0.005);
        let mut o = ExternalForceObserver::default();
        let first = SVector::<f64, NV>::repeat(100.0);
        assert_eq!(o.filter(&first, dt, tau), first);
        // A step to 0: one tick moves it by dt / (tau + dt); after 40 time constants it is there.
        let zero = SVector::<f64, NV>::zeros();
        let one = o.filter(&zero, dt, tau);
        assert!((one[0] - 100.0 * (1.0 - dt / (tau + dt))).abs() < 1e-12, "{}", one[0]);
        let mut e = one;
        for _ in 0..200 {
            e = o.filter(&zero, dt, tau);
        }
        assert!(e.amax() < 1e-9, "{e}");
        // tau = 0: the raw value at once.
        assert_eq!(ExternalForceObserver::default().filter(&first, dt, 0.0), first);
        assert_eq!(o.filter(&first, dt, 0.0), first);
    }
}
