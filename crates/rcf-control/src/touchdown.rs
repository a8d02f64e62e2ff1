//! Touchdown detection from joint torques (Sec. III-A: "the foot touchdown event is recognized").
//!
//! The force the ground exerts on foot `i` is estimated from the leg's measured joint torques
//! minus the torques the leg needs for its own motion: with `τ = b_j − J_c,jᵀ λ` (see
//! [`crate::inverse_dynamics`]), `λ_i = −(J_i,legᵀ)⁻¹ (τ_meas − b_leg)`, where `J_i,leg` is the
//! 3 × 3 block of the foot's Jacobian on the leg's own joints and `b_leg` the leg's rows of
//! `M q̈ + h` (from RNEA).

use crate::coords::{dynamics, leg_values, NJ, NV};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Touchdown detection parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TouchdownParams {
    /// Vertical force threshold \[N\] (default 50, the notes' ≈ 50 N).
    pub force_threshold: f64,
}

impl Default for TouchdownParams {
    fn default() -> Self {
        Self { force_threshold: 50.0 }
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
    match jl.transpose().try_inverse() {
        Some(inv) => -(inv * r),
        None => Vector3::zeros(),
    }
}
