//! Motion control, Sec. IV-A and IV-C: the stance-foot Jacobian in a fixed horizontal frame
//! (Eqs. 10–15), the null-space trunk controller (Eqs. 16–17) and the leg-odometry velocity
//! estimate (Eq. 30) with its fusion with the IMU acceleration.
//!
//! Coordinates `q̇_h = \[q̇ of all 12 joints, Ẋ_b^h (3), Φ̇_b (3)\]` (18, [`crate::coords::trunk`]).
//! The paper stacks only the stance legs' joints; here the swing legs' columns are present but
//! zero and only stance rows are filled, which is the same projection (zero columns give zero rows
//! of `J_H⁺`), with a fixed size and no allocation.

use crate::coords::{leg_values, trunk, NJ, NV};
use crate::leg_ik::LegGeometry;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// `R_b^h(Φ)` = R_z(ψ) R_y(θ) R_x(φ) and its partial derivatives with respect to φ, θ, ψ (the
/// columns of `M(Φ_b, q)` in Eq. 13 are these applied to the foot position).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseRotation {
    /// `R_b^h`.
    pub r: Matrix3<f64>,
    /// `∂R/∂φ`, `∂R/∂θ`, `∂R/∂ψ`.
    pub partials: [Matrix3<f64>; 3],
}

impl BaseRotation {
    /// The rotation of Euler angles roll `phi`, pitch `theta`, yaw `psi` \[rad\] and its partials.
    pub fn new(phi: f64, theta: f64, psi: f64) -> Self {
        let (sf, cf) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        let (sp, cp) = psi.sin_cos();
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cf, -sf, 0.0, sf, cf);
        let ry = Matrix3::new(ct, 0.0, st, 0.0, 1.0, 0.0, -st, 0.0, ct);
        let rz = Matrix3::new(cp, -sp, 0.0, sp, cp, 0.0, 0.0, 0.0, 1.0);
        let drx = Matrix3::new(0.0, 0.0, 0.0, 0.0, -sf, -cf, 0.0, cf, -sf);
        let dry = Matrix3::new(-st, 0.0, ct, 0.0, 0.0, 0.0, -ct, 0.0, -st);
        let drz = Matrix3::new(-sp, -cp, 0.0, cp, -sp, 0.0, 0.0, 0.0, 0.0);
        Self { r: rz * ry * rx, partials: [rz * ry * drx, rz * dry * rx, drz * ry * rx] }
    }

    /// `M(Φ_b, q)` of Eq. (13) for a foot at `x_b` (base frame): `∂(R x_b)/∂Φ`, column by column.
    pub fn attitude_jacobian(&self, x_b: &Vector3<f64>) -> Matrix3<f64> {
        let [d_phi, d_theta, d_psi] = &self.partials;
        Matrix3::from_columns(&[d_phi * x_b, d_theta * x_b, d_psi * x_b])
    }
}

/// The stacked stance Jacobian `J_H` of Eq. (15) (rows: 3 per stance leg, packed first; unused
/// rows zero; columns in the order of [`crate::coords::trunk`]) and the number of rows used, for
/// joint positions `q` and the base rotation `rot`.
pub fn stance_jacobian(
    legs: &[LegGeometry; 4],
    q: &[f64; NJ],
    rot: &BaseRotation,
    stance: &[bool; 4],
) -> (SMatrix<f64, MAX_ROWS, NV>, usize) {
    let mut j = SMatrix::<f64, MAX_ROWS, NV>::zeros();
    let mut row = 0;
    for i in 0..4 {
        if !stance[i] {
            continue;
        }
        let ql = leg_values(q, i);
        let xb = legs[i].forward(&ql);
        let jb = legs[i].jacobian(&ql);
        // Eq. (13): J_h,i = [R_b^h J_b,i   I   M(Φ_b, q_r,i)], M = ∂R/∂Φ · X_f^b column by column.
        j.fixed_view_mut::<3, 3>(row, trunk::leg(i).start).copy_from(&(rot.r * jb));
        j.fixed_view_mut::<3, 3>(row, trunk::BASE_POSITION.start).copy_from(&Matrix3::identity());
        j.fixed_view_mut::<3, 3>(row, trunk::BASE_ATTITUDE.start).copy_from(&rot.attitude_jacobian(&xb));
        row += 3;
    }
    (j, row)
}

/// Rows of `J_H`: three per foot, four feet (the rows of swing feet are left zero).
pub const MAX_ROWS: usize = 12;

/// Trunk-controller parameters (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrunkParams {
    /// On/off (default on).
    pub enabled: bool,
    /// Roll stiffness of Υ_des \[N·m/rad\] (default 2000, the notes' real-robot gain; they suggest
    /// about half in simulation, measured worse here: see [`TrunkParams::default`]).
    pub kp_roll: f64,
    /// Roll damping \[N·m·s/rad\] (default 200).
    pub kd_roll: f64,
    /// Pitch stiffness \[N·m/rad\] (default 2000).
    pub kp_pitch: f64,
    /// Pitch damping \[N·m·s/rad\] (default 200).
    pub kd_pitch: f64,
    /// Stiffness of the optional trunk-height term of Υ_des (vertical base force) \[N/m\]
    /// (default 5000; 0 = off, the paper's roll/pitch-only controller).
    pub kp_height: f64,
    /// Its damping \[N·s/m\] (default 400).
    pub kd_height: f64,
    /// `W⁻¹` on the six base coordinates (1 on the joints): a small weight on the base minimises
    /// the floating-base forces (default 1000, the notes' value).
    pub base_weight_inv: f64,
    /// Damping added to `J W⁻¹ Jᵀ` before inversion (default 1e-4, the notes' value).
    pub damping: f64,
}

impl Default for TrunkParams {
    fn default() -> Self {
        // Roll/pitch: the notes' real-robot gains, 2000 / 200. Measured with
        // crates/rcf-lab/examples/gain_sweep.rs (KA on, stance centred under the CoM, 18 s per
        // motion): max roll in place / forward 0.35 m/s / sideways / turning 0.18 / 0.65 / 0.47 /
        // 0.13° at 2000, 0.53 / 2.83 / 0.94 / 0.45° at 600. Height: the notes' 10000 / 800
        // (real robot) halved for simulation.
        Self {
            enabled: true,
            kp_roll: 2000.0,
            kd_roll: 200.0,
            kp_pitch: 2000.0,
            kd_pitch: 200.0,
            kp_height: 5000.0,
            kd_height: 400.0,
            base_weight_inv: 1000.0,
            damping: 1e-4,
        }
    }
}

/// `W⁻¹` of Eq. (17) for coordinate `c` of [`crate::coords::trunk`]: 1 on the joints,
/// `base_weight_inv` on the base.
fn weight_inv(c: usize, p: &TrunkParams) -> f64 {
    if trunk::BASE.contains(&c) {
        p.base_weight_inv
    } else {
        1.0
    }
}

/// `J W⁻¹ Jᵀ + δ I` of Eq. (17) with `J W⁻¹`; the unused rows beyond `rows` get 1 on the diagonal
/// (their zero rows would make the matrix singular).
///
/// Only the `rows × rows` block of `J W⁻¹ Jᵀ` is computed (a third of the work with two stance
/// legs): the rows of `J` beyond `rows` are zero, and each stance row has zero columns (the other
/// legs' joints), so every entry outside the block is `+0` exactly. The block's entries are the
/// same sums in the same order as nalgebra's product `jw * jᵀ` (its `gemm` for fixed sizes adds
/// the column products `jw[(i, c)] j[(k, c)]` for `c = 0, 1, …` in turn), so the matrix is the
/// same to the last bit (`gram_block_equals_the_full_product_bit_for_bit`).
fn weighted_gram(
    j: &SMatrix<f64, MAX_ROWS, NV>,
    rows: usize,
    p: &TrunkParams,
) -> (SMatrix<f64, MAX_ROWS, NV>, SMatrix<f64, MAX_ROWS, MAX_ROWS>) {
    let jw = SMatrix::<f64, MAX_ROWS, NV>::from_fn(|r, c| j[(r, c)] * weight_inv(c, p));
    let mut a = SMatrix::<f64, MAX_ROWS, MAX_ROWS>::zeros();
    for k in 0..rows {
        for i in 0..rows {
            let mut s = jw[(i, 0)] * j[(k, 0)];
            for c in 1..NV {
                s += jw[(i, c)] * j[(k, c)];
            }
            a[(i, k)] = s;
        }
    }
    for k in 0..MAX_ROWS {
        a[(k, k)] += if k < rows { p.damping } else { 1.0 };
    }
    (jw, a)
}

/// The right generalised inverse of Eq. (17), `J⁺ = W⁻¹ Jᵀ (J W⁻¹ Jᵀ + δ I)⁻¹` (18 × 12; the
/// columns beyond `rows` are zero). `None` when `J W⁻¹ Jᵀ` cannot be factorised.
pub fn right_inverse(
    j: &SMatrix<f64, MAX_ROWS, NV>,
    rows: usize,
    p: &TrunkParams,
) -> Option<SMatrix<f64, NV, MAX_ROWS>> {
    let (jw, a) = weighted_gram(j, rows, p);
    let inv = a.cholesky()?.inverse();
    let mut jp = jw.transpose() * inv;
    for r in 0..NV {
        for c in rows..MAX_ROWS {
            jp[(r, c)] = 0.0;
        }
    }
    Some(jp)
}

/// Eq. (16): `τ_tc = S (I − J_Hᵀ J_H⁺ᵀ) Υ_des` — joint torques from a desired generalised force
/// `upsilon` (in the order of [`crate::coords::trunk`]: joints, base force, base Euler torques).
/// `None` with fewer than two stance legs or a singular `J_H` (the caller records the fallback).
pub fn trunk_torques(
    j: &SMatrix<f64, MAX_ROWS, NV>,
    rows: usize,
    upsilon: &SVector<f64, NV>,
    p: &TrunkParams,
) -> Option<SVector<f64, NJ>> {
    if rows < 6 {
        return None;
    }
    // (I − Jᵀ J⁺ᵀ) Υ = Υ − Jᵀ (J⁺ᵀ Υ), and J⁺ᵀ Υ = A⁻¹ J W⁻¹ Υ with A = J W⁻¹ Jᵀ + δ I symmetric:
    // one Cholesky solve instead of forming J⁺ (same result as `right_inverse`, tested).
    let mut winv_up = *upsilon;
    for k in trunk::BASE {
        winv_up[k] *= p.base_weight_inv;
    }
    let (_, a) = weighted_gram(j, rows, p);
    let chol = match rows {
        6 => gram_factor::<6>(&a),
        9 => gram_factor::<9>(&a),
        _ => gram_factor::<MAX_ROWS>(&a),
    }?;
    let mut y = j * winv_up;
    chol.solve_lower_triangular_unchecked_mut(&mut y);
    chol.ad_solve_lower_triangular_unchecked_mut(&mut y);
    for k in rows..MAX_ROWS {
        y[k] = 0.0;
    }
    let proj = upsilon - j.transpose() * y;
    let tau = SVector::<f64, NJ>::from_fn(|r, _| proj[trunk::JOINTS.start + r]);
    tau.iter().all(|x| x.is_finite()).then_some(tau)
}

/// The Cholesky factor of `weighted_gram`'s matrix `a` with `R` stance rows, the same matrix to
/// the last bit as nalgebra's `a.cholesky()` holds (`unpack_dirty`: the lower triangle is `L`),
/// factorised on the `R × R` block only: outside it `a` is the identity with `+0` off the diagonal,
/// so nalgebra's column steps leave its `+0`s and ones as they are, and inside it they are the
/// same operations on the same entries (`trunk_torques_equal_nalgebra_s_full_solve_bit_for_bit`).
/// `None` when the block is not positive definite (then neither is `a`).
fn gram_factor<const R: usize>(a: &SMatrix<f64, MAX_ROWS, MAX_ROWS>) -> Option<SMatrix<f64, MAX_ROWS, MAX_ROWS>> {
    let block = a.fixed_view::<R, R>(0, 0).into_owned().cholesky()?.unpack_dirty();
    let mut chol = *a;
    chol.fixed_view_mut::<R, R>(0, 0).copy_from(&block);
    Some(chol)
}

/// Eq. (30): the trunk's translational velocity in the horizontal frame from leg odometry,
/// `Ẋ_b = −(R J_b q̇ + M Φ̇)` for each stance leg (feet assumed still), for joint positions `q`,
/// rates `qd`, the base rotation `rot` and Euler rates `phi_dot`, averaged with the weights
/// `weights` (a leg with weight 0 is not used). `None` when no leg has a positive weight.
///
/// DEVIATION from Eq. (30)'s plain average: the controller weights each leg by its estimated
/// vertical load. A lightly loaded stance foot is the one that slides (friction scales with the
/// load), and a sliding foot reads as a slower trunk: in a 350 N lateral push the unloaded
/// trailing foot slid and the plain average lagged the true lateral velocity by 0.2–0.3 m/s.
pub fn leg_odometry(
    legs: &[LegGeometry; 4],
    q: &[f64; NJ],
    qd: &[f64; NJ],
    rot: &BaseRotation,
    phi_dot: &Vector3<f64>,
    weights: &[f64; 4],
) -> Option<Vector3<f64>> {
    let used = weights.map(|w| w > 0.0);
    let (j, rows) = stance_jacobian(legs, q, rot, &used);
    if rows == 0 {
        return None;
    }
    // The used legs in order, as stance_jacobian stacks their rows.
    let mut w_used = [0.0; 4];
    let mut n = 0;
    for (i, &w) in weights.iter().enumerate() {
        if used[i] {
            w_used[n] = w;
            n += 1;
        }
    }
    let (mut sum, mut total) = (Vector3::zeros(), 0.0);
    for k in 0..rows / 3 {
        let mut v = Vector3::zeros();
        for r in 0..3 {
            let jr = j.row(3 * k + r);
            let mut acc = 0.0;
            for c in 0..NJ {
                acc += jr[trunk::JOINTS.start + c] * qd[c];
            }
            for c in 0..3 {
                acc += jr[trunk::BASE_ATTITUDE.start + c] * phi_dot[c];
            }
            v[r] = -acc;
        }
        sum += v * w_used[k];
        total += w_used[k];
    }
    Some(sum / total)
}

/// Odometry samples further than this from the IMU prediction of the velocity estimate are
/// rejected as outliers (a slipping or still-moving stance foot) \[m/s\].
pub const ODOMETRY_GATE: f64 = 0.5;

/// The velocity estimate one tick `dt` \[s\] on: `v` predicted with the acceleration `a_h`, then
/// corrected toward the odometry `odometry` (when there is one) with time constant `tau` \[s\];
/// an odometry sample further than [`ODOMETRY_GATE`] from the prediction is rejected.
pub fn fuse_velocity(
    v: &Vector3<f64>,
    a_h: &Vector3<f64>,
    odometry: Option<Vector3<f64>>,
    dt: f64,
    tau: f64,
) -> Vector3<f64> {
    let mut v = *v;
    v += a_h * dt;
    if let Some(o) = odometry {
        // The raw odometry jumps at touchdowns and slips: a first-order correction.
        let innovation = o - v;
        if innovation.norm() <= ODOMETRY_GATE {
            v += innovation * (dt / (tau + dt));
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::leg_ik::hyq_legs;

    fn setup() -> ([LegGeometry; 4], [f64; 12]) {
        let model = rcf_dynamics::hyq::model();
        let legs = hyq_legs(&model).unwrap();
        let q = [-0.2, 0.75, -1.5, -0.1, 0.8, -1.4, -0.2, -0.75, 1.5, -0.25, -0.7, 1.6];
        (legs, q)
    }

    /// `weighted_gram`'s block product is nalgebra's full `jw * jᵀ` to the last bit (signed
    /// zeros included), for every stance set of two to four legs, at several joint positions
    /// and attitudes: the closed loop's run logs depend on it.
    #[test]
    fn gram_block_equals_the_full_product_bit_for_bit() {
        let (legs, q0) = setup();
        let p = TrunkParams::default();
        for step in 0..5 {
            let s = step as f64;
            let q = q0.map(|x| x + 0.05 * s * (x * 7.0).sin());
            let rot = BaseRotation::new(0.03 * s - 0.05, 0.02 - 0.01 * s, 0.3 * s);
            for mask in 0..16u32 {
                let stance = [0, 1, 2, 3].map(|i| mask & (1 << i) != 0);
                let (j, rows) = stance_jacobian(&legs, &q, &rot, &stance);
                if rows < 6 {
                    continue;
                }
                let (jw, a) = weighted_gram(&j, rows, &p);
                let mut full = jw * j.transpose();
                for k in 0..MAX_ROWS {
                    full[(k, k)] += if k < rows { p.damping } else { 1.0 };
                }
                for (x, y) in a.iter().zip(full.iter()) {
                    assert_eq!(x.to_bits(), y.to_bits(), "stance {stance:?}, step {step}: {x} vs {y}");
                }
            }
        }
    }

    /// `trunk_torques` (block Gram product, block factorisation, nalgebra's triangular solves)
    /// equals the full computation it replaced, `J W⁻¹ Jᵀ` and `cholesky().solve` on all 12 × 12,
    /// to the last bit, for every stance set of two to four legs and several states.
    #[test]
    fn trunk_torques_equal_nalgebra_s_full_solve_bit_for_bit() {
        let (legs, q0) = setup();
        let p = TrunkParams::default();
        let full = |j: &SMatrix<f64, MAX_ROWS, NV>, rows: usize, ups: &SVector<f64, NV>| {
            let mut winv_up = *ups;
            for k in trunk::BASE {
                winv_up[k] *= p.base_weight_inv;
            }
            let jw = SMatrix::<f64, MAX_ROWS, NV>::from_fn(|r, c| j[(r, c)] * weight_inv(c, &p));
            let mut a = jw * j.transpose();
            for k in 0..MAX_ROWS {
                a[(k, k)] += if k < rows { p.damping } else { 1.0 };
            }
            let mut y = a.cholesky().unwrap().solve(&(j * winv_up));
            for k in rows..MAX_ROWS {
                y[k] = 0.0;
            }
            let proj = ups - j.transpose() * y;
            SVector::<f64, NJ>::from_fn(|r, _| proj[trunk::JOINTS.start + r])
        };
        for step in 0..5 {
            let s = step as f64;
            let q = q0.map(|x| x - 0.04 * s * (x * 5.0).cos());
            let rot = BaseRotation::new(0.02 * s - 0.04, 0.03 - 0.01 * s, -0.2 * s);
            let ups =
                SVector::<f64, NV>::from_fn(|k, _| if k >= 12 { 40.0 * ((k as f64) * 1.3 + s).sin() } else { 0.0 });
            for mask in 0..16u32 {
                let stance = [0, 1, 2, 3].map(|i| mask & (1 << i) != 0);
                let (j, rows) = stance_jacobian(&legs, &q, &rot, &stance);
                if rows < 6 {
                    continue;
                }
                let tau = trunk_torques(&j, rows, &ups, &p).unwrap();
                for (x, y) in tau.iter().zip(full(&j, rows, &ups).iter()) {
                    assert_eq!(x.to_bits(), y.to_bits(), "stance {stance:?}, step {step}: {x} vs {y}");
                }
            }
        }
    }

    /// Eq. (10) by finite differences: X_f^h = X_b^h + R(Φ) k(q).
    #[test]
    fn stance_jacobian_equals_finite_differences_of_eq_10() {
        let (legs, q) = setup();
        let phi = Vector3::new(0.05, -0.08, 0.0);
        let stance = [true, false, false, true];
        let (j, rows) = stance_jacobian(&legs, &q, &BaseRotation::new(phi.x, phi.y, phi.z), &stance);
        assert_eq!(rows, 6);
        let feet = |q: &[f64; 12], xb: &Vector3<f64>, ph: &Vector3<f64>| {
            let r = BaseRotation::new(ph.x, ph.y, ph.z).r;
            let mut out = [0.0; 6];
            for (k, &i) in [0usize, 3].iter().enumerate() {
                let x = xb + r * legs[i].forward(&[q[3 * i], q[3 * i + 1], q[3 * i + 2]]);
                out[3 * k..3 * k + 3].copy_from_slice(x.as_slice());
            }
            out
        };
        let h = 1e-6;
        for c in 0..18 {
            let (mut qp, mut qm) = (q, q);
            let (mut xp, mut xm) = (Vector3::zeros(), Vector3::zeros());
            let (mut pp, mut pm) = (phi, phi);
            if c < 12 {
                qp[c] += h;
                qm[c] -= h;
            } else if c < 15 {
                xp[c - 12] += h;
                xm[c - 12] -= h;
            } else {
                pp[c - 15] += h;
                pm[c - 15] -= h;
            }
            let (fp, fm) = (feet(&qp, &xp, &pp), feet(&qm, &xm, &pm));
            for r in 0..6 {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                assert!((fd - j[(r, c)]).abs() < 1e-8, "({r},{c}): {fd} vs {}", j[(r, c)]);
            }
        }
    }

    #[test]
    fn right_inverse_is_a_right_inverse_and_the_projection_removes_contact_forces() {
        let (legs, q) = setup();
        let phi = Vector3::new(0.02, 0.03, 0.0);
        for stance in [[true, false, false, true], [true, true, true, true], [false, true, true, false]] {
            let (j, rows) = stance_jacobian(&legs, &q, &BaseRotation::new(phi.x, phi.y, phi.z), &stance);
            let p = TrunkParams { damping: 0.0, ..Default::default() };
            let jp = right_inverse(&j, rows, &p).unwrap();
            let jjp = j * jp;
            for r in 0..rows {
                for c in 0..rows {
                    let e = if r == c { 1.0 } else { 0.0 };
                    assert!((jjp[(r, c)] - e).abs() < 1e-9, "{stance:?} J J+ ({r},{c}) = {}", jjp[(r, c)]);
                }
            }
            // (I − Jᵀ J⁺ᵀ) Jᵀ f = 0 for any stance-foot force f: the projection passes no contact force.
            let f = SVector::<f64, 12>::from_fn(|r, _| if r < rows { (r as f64 * 1.3).cos() * 50.0 } else { 0.0 });
            let up = j.transpose() * f;
            let proj = up - j.transpose() * (jp.transpose() * up);
            assert!(proj.amax() < 1e-8 * up.amax(), "{stance:?}: {}", proj.amax());
        }
    }

    #[test]
    fn trunk_torques_equal_the_explicit_projection() {
        let (legs, q) = setup();
        let (j, rows) = stance_jacobian(&legs, &q, &BaseRotation::new(0.03, -0.02, 0.0), &[true, false, false, true]);
        let p = TrunkParams::default();
        let ups = SVector::<f64, 18>::from_fn(|r, _| (r as f64 * 0.7).sin() * 30.0);
        let tau = trunk_torques(&j, rows, &ups, &p).unwrap();
        let jp = right_inverse(&j, rows, &p).unwrap();
        let proj = ups - j.transpose() * (jp.transpose() * ups);
        for k in 0..12 {
            assert!((tau[k] - proj[k]).abs() < 1e-9 * ups.amax(), "{k}: {} vs {}", tau[k], proj[k]);
        }
    }

    #[test]
    fn too_few_stance_legs_give_no_torque() {
        let (legs, q) = setup();
        let (j, rows) = stance_jacobian(&legs, &q, &BaseRotation::new(0.0, 0.0, 0.0), &[true, false, false, false]);
        assert!(trunk_torques(&j, rows, &SVector::<f64, 18>::repeat(1.0), &TrunkParams::default()).is_none());
    }

    #[test]
    fn leg_odometry_recovers_a_trunk_velocity() {
        // Feet still in the horizontal frame while the trunk moves at v: joint rates from J_b⁻¹.
        let (legs, q) = setup();
        let phi = Vector3::new(0.03, -0.02, 0.0);
        let phi_dot = Vector3::new(0.2, -0.1, 0.0);
        let v = Vector3::new(0.3, -0.15, 0.05);
        let stance = [true, true, true, true];
        let rot = BaseRotation::new(phi.x, phi.y, phi.z);
        let mut qd = [0.0; 12];
        for i in 0..4 {
            let ql = [q[3 * i], q[3 * i + 1], q[3 * i + 2]];
            let xb = legs[i].forward(&ql);
            let m = rot.attitude_jacobian(&xb);
            // 0 = v + R J q̇ + M Φ̇  →  q̇ = −(R J)⁻¹ (v + M Φ̇).
            let rj = rot.r * legs[i].jacobian(&ql);
            let qdl = -(rj.try_inverse().unwrap() * (v + m * phi_dot));
            qd[3 * i..3 * i + 3].copy_from_slice(qdl.as_slice());
        }
        let est = leg_odometry(&legs, &q, &qd, &rot, &phi_dot, &stance.map(|s| if s { 1.0 } else { 0.0 })).unwrap();
        assert!((est - v).amax() < 1e-12, "{est:?}");
        // Weighted: a leg reading a slower trunk (a sliding foot) counts by its weight.
        let mut qd_slide = qd;
        for c in 0..3 {
            qd_slide[c] = 0.0; // LF's joints still: it reads the trunk as moving with its foot
        }
        let w = [1.0, 3.0, 3.0, 3.0];
        let est = leg_odometry(&legs, &q, &qd_slide, &rot, &phi_dot, &w).unwrap();
        let lf = leg_odometry(&legs, &q, &qd_slide, &rot, &phi_dot, &[1.0, 0.0, 0.0, 0.0]).unwrap();
        assert!((est - (lf + v * 9.0) / 10.0).amax() < 1e-12, "{est:?}");
        assert_eq!(leg_odometry(&legs, &q, &qd, &rot, &phi_dot, &[0.0; 4]), None);
    }

    #[test]
    fn the_velocity_estimate_predicts_corrects_and_rejects_outliers() {
        let (v, a, dt, tau) = (Vector3::new(0.1, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), 1e-3, 0.05);
        // No odometry: the IMU prediction alone.
        assert_eq!(fuse_velocity(&v, &a, None, dt, tau), v + a * dt);
        // A sample near the prediction pulls the estimate by dt / (τ + dt) of the difference.
        let pred = v + a * dt;
        let o = Vector3::new(0.3, 0.1, 0.0);
        let est = fuse_velocity(&v, &a, Some(o), dt, tau);
        assert!((est - (pred + (o - pred) * (dt / (tau + dt)))).amax() < 1e-15, "{est:?}");
        // One beyond the gate is rejected.
        let far = pred + Vector3::new(0.0, ODOMETRY_GATE * 1.01, 0.0);
        assert_eq!(fuse_velocity(&v, &a, Some(far), dt, tau), pred);
    }
}
