//! Floating-base inverse dynamics with contacts, for the joint controller's feed-forward
//! (Sec. III-C; the paper cites Mistry et al. 2010).
//!
//! The equation of motion with stance-foot forces `λ` (world frame, one 3-vector per stance foot):
//! `M q̈ + h = Sᵀ τ + J_cᵀ λ`. Splitting its rows into the six base rows (b) and the joint rows (j):
//! `J_c,bᵀ λ = (M q̈ + h)_b` and `τ = (M q̈ + h)_j − J_c,jᵀ λ`.
//!
//! Mistry's orthogonal decomposition removes `λ` by projecting onto the null space of `J_cᵀ`; with
//! two stance feet (a trot) the base rows fix `λ` uniquely and every contact-consistent method gives
//! the same torques. With three or four stance feet `λ` has a null space (internal forces):
//! the pseudo-inverse of the orthogonal decomposition then picks the minimum-norm `τ`, which can
//! ask for large tangential internal forces that friction cannot supply (Righetti et al. 2013).
//! DEVIATION (documented in docs/paper-map.md): we pick the minimum-norm contact forces instead,
//! `min ‖λ‖²` subject to `J_c,bᵀ λ = b_b`, then `τ = b_j − J_c,jᵀ λ`. With fewer than two stance
//! feet the base rows are met in the least-squares sense (what a robot can do). A 6 × 6 Cholesky
//! solve on fixed-size matrices: nothing allocates.

use crate::coords::{dynamics, NJ, NV};
use nalgebra::{SMatrix, SVector};

/// Stacked contact forces `λ`: three per foot, four feet.
pub const FORCES: usize = 12;

/// Contact-consistent joint torques.
///
/// - `b`: `M q̈_des + h` (nv = 18 in the order of [`crate::coords::dynamics`]: base wrench rows,
///   then joint rows), e.g. from RNEA;
/// - `jc`: rows of the stance-foot Jacobians: `jc\[k\]` is the 3 × 18 linear Jacobian
///   (LocalWorldAligned) of stance foot `k`; only the first `n_stance` are used;
/// - returns the 12 joint torques and the contact forces `λ` (world frame, zero for unused slots).
pub fn contact_consistent_torques(
    b: &SVector<f64, NV>,
    jc: &[SMatrix<f64, 3, NV>; 4],
    n_stance: usize,
) -> (SVector<f64, NJ>, SVector<f64, FORCES>) {
    let n = n_stance.min(4);
    // A (18 × 12): the columns of J_cᵀ for the stance feet, zero elsewhere.
    let mut a = SMatrix::<f64, NV, FORCES>::zeros();
    for k in 0..n {
        let jt = jc[k].transpose();
        a.fixed_view_mut::<NV, 3>(0, 3 * k).copy_from(&jt);
    }
    // Minimum-norm λ with the base rows exact: λ = Cᵀ (C Cᵀ)⁻¹ b_b, C = J_c,bᵀ (6 × 3n) — the
    // limit w → ∞ of the weighted problem above, by a 6 × 6 Cholesky solve. With fewer than two
    // stance feet C Cᵀ is singular; then the base rows are met in the least-squares sense,
    // λ = (Cᵀ C + ε I)⁻¹ Cᵀ b_b, which reduces to the same 6 × 6 system with ε I added.
    let c = a.fixed_view::<6, FORCES>(dynamics::BASE.start, 0).into_owned();
    let bb = SVector::<f64, 6>::from_fn(|r, _| b[dynamics::BASE.start + r]);
    let mut cct = c * c.transpose();
    let scale = cct.diagonal().amax().max(1e-12);
    let eps = if n >= 2 { 1e-12 * scale } else { 1e-6 * scale };
    for r in 0..6 {
        cct[(r, r)] += eps;
    }
    let lambda = match cct.cholesky() {
        Some(ch) => c.transpose() * ch.solve(&bb),
        None => SVector::<f64, FORCES>::zeros(),
    };
    let full = a * lambda;
    let mut tau = SVector::<f64, NJ>::zeros();
    for (r, k) in dynamics::JOINTS.enumerate() {
        tau[r] = b[k] - full[k];
    }
    (tau, lambda)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_feet_satisfy_the_base_rows_exactly() {
        // A random-ish but well-conditioned two-foot Jacobian.
        let mut jc = [SMatrix::<f64, 3, 18>::zeros(); 4];
        for k in 0..2 {
            for r in 0..3 {
                for c in 0..18 {
                    jc[k][(r, c)] =
                        ((r * 7 + c * 3 + k * 11) % 13) as f64 / 13.0 - 0.4 + if c == r { 1.0 } else { 0.0 };
                }
            }
        }
        let b = SVector::<f64, 18>::from_fn(|r, _| (r as f64 * 0.37).sin() * 100.0);
        let (tau, lambda) = contact_consistent_torques(&b, &jc, 2);
        // Reconstruct Sᵀτ + J_cᵀλ and compare with b.
        let mut res = b;
        for k in 0..2 {
            let f = SVector::<f64, 3>::new(lambda[3 * k], lambda[3 * k + 1], lambda[3 * k + 2]);
            res -= jc[k].transpose() * f;
        }
        for (r, k) in dynamics::JOINTS.enumerate() {
            res[k] -= tau[r];
        }
        assert!(res.amax() < 1e-6 * b.amax(), "residual {res:?}");
    }
}
