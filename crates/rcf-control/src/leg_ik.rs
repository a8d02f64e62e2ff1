//! Analytic inverse kinematics of 3-DoF legs (HAA, HFE, KFE), Sec. III (the `k⁻¹` block of
//! Fig. 2), with the geometry read from the model, not hard-coded. Two forms:
//!
//! - *Sagittal* (HyQ): the HAA axis is the trunk's ±x axis through the hip; the HFE joint sits
//!   `hfe_offset` below the HAA axis along the leg; HFE and KFE rotate about the leg's lateral
//!   axis (+y at zero angles), the thigh is `thigh` long and the shank `shank` long to the foot
//!   centre, and at zero angles the leg hangs straight down. Positive HFE/KFE swing the foot
//!   backward (−x); the knee bends with the sign of the KFE range (HyQ: front legs negative,
//!   hind positive). Used when the model's leg has this form to 1e-10 m.
//! - *General* ([`crate::leg_chain`]): any offsets (ANYmal, A1, Solo), HFE and KFE axes parallel
//!   and perpendicular to the HAA axis. Every other leg.

use crate::leg_chain::LegChain;
use crate::robot::LegNames;
use nalgebra::{Matrix3, Vector3};
use rcf_dynamics::{self as dy, JointType, Model};
use thiserror::Error;

/// Why a leg could not be described analytically.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LegError {
    /// The model does not have the expected joint or frame.
    #[error("leg '{leg}': {message}")]
    Geometry {
        /// Leg prefix (e.g. "lf").
        leg: String,
        /// What is missing or unexpected.
        message: String,
    },
}

/// The dimensions and signs of one leg, in the trunk (base) frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegGeometry {
    /// HAA joint origin in the base frame \[m\].
    pub hip: Vector3<f64>,
    /// +1 when the HAA joint rotates about +x of the base, −1 when about −x.
    pub haa_sign: f64,
    /// Distance from the HAA axis to the HFE axis, along the leg \[m\].
    pub hfe_offset: f64,
    /// HFE → KFE \[m\].
    pub thigh: f64,
    /// KFE → foot centre \[m\].
    pub shank: f64,
    /// Sign of the knee angle (−1 front, +1 hind on HyQ).
    pub knee_sign: f64,
    /// Velocity index of the HAA joint in `v` (HFE, KFE follow).
    pub idx_v: usize,
    /// Configuration index of the HAA joint in `q`.
    pub idx_q: usize,
    /// Joint position limits \[rad\], (lower, upper) for HAA, HFE, KFE.
    pub limits: [(f64, f64); 3],
    /// The leg in the general form (always read; used when `sagittal` is false).
    pub chain: LegChain,
    /// The leg has the sagittal form (module documentation): `forward`, `inverse` and
    /// `jacobian` use `hip`, `haa_sign`, `hfe_offset`, `thigh`, `shank`; else `chain`.
    pub sagittal: bool,
}

/// Result of [`LegGeometry::inverse`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// HAA, HFE, KFE \[rad\].
    pub q: [f64; 3],
    /// The target was out of the leg's reach and was clamped to the workspace.
    pub clamped_reach: bool,
    /// A joint angle was clamped to its limits.
    pub clamped_limits: bool,
}

fn axis_in_parent(model: &Model, j: usize) -> Option<Vector3<f64>> {
    match model.joints[j].jtype {
        JointType::Revolute { axis } => Some(model.joints[j].placement.rot * axis),
        _ => None,
    }
}

impl LegGeometry {
    /// Reads the geometry of leg `prefix` (joints `{prefix}_haa_joint`, `_hfe_joint`,
    /// `_kfe_joint`, frame `{prefix}_foot`) from a model whose base is the root body.
    pub fn from_model(model: &Model, prefix: &str) -> Result<Self, LegError> {
        Self::read(model, prefix, &LegNames::hyq_pattern(prefix))
    }

    /// Reads the geometry of the leg with the joints and foot frame `names` from a model whose
    /// base is the root body (errors name the leg by its foot frame).
    pub fn from_names(model: &Model, names: &LegNames) -> Result<Self, LegError> {
        Self::read(model, &names.foot, names)
    }

    fn read(model: &Model, label: &str, names: &LegNames) -> Result<Self, LegError> {
        let err = |m: String| LegError::Geometry { leg: label.to_string(), message: m };
        let id = |n: &str| model.joint_id(n).map_err(|e| err(e.to_string()));
        let (haa, hfe, kfe) = (id(&names.haa)?, id(&names.hfe)?, id(&names.kfe)?);
        let foot = model.frame_id(&names.foot).map_err(|e| err(e.to_string()))?;
        let links = [
            ("hfe", &names.hfe, model.joints[hfe].parent, ("haa", &names.haa, haa)),
            ("kfe", &names.kfe, model.joints[kfe].parent, ("hfe", &names.hfe, hfe)),
            ("foot", &names.foot, model.frames[foot].parent, ("kfe", &names.kfe, kfe)),
        ];
        for (role, name, parent, (parent_role, parent_name, expected)) in links {
            if parent != Some(expected) {
                let found = parent.map_or("the world".to_string(), |p| format!("joint '{}'", model.joints[p].name));
                return Err(err(format!(
                    "expected the chain HAA → HFE → KFE → foot: {role} '{name}' moved by {parent_role} \
                     '{parent_name}', found it moved by {found}"
                )));
            }
        }
        let (jv, jq) = (|j: usize| model.joints[j].idx_v, |j: usize| model.joints[j].idx_q);
        if jv(hfe) != jv(haa) + 1 || jv(kfe) != jv(haa) + 2 || jq(hfe) != jq(haa) + 1 || jq(kfe) != jq(haa) + 2 {
            return Err(err("expected HAA, HFE, KFE to be one-dof joints with consecutive coordinates".into()));
        }
        let a = axis_in_parent(model, haa).ok_or_else(|| err("HAA is not revolute".into()))?;
        let (points, axes) = zero_configuration(model, [haa, hfe, kfe], foot).map_err(err)?;
        let chain = LegChain::from_points(&points, &axes).map_err(err)?;
        let sagittal = is_sagittal(&points, &axes);
        let knee_range = model.joints[kfe].limits;
        let knee_sign = if !sagittal || knee_range.upper > 0.0 { 1.0 } else { -1.0 };
        let lim = |j: usize| (model.joints[j].limits.lower, model.joints[j].limits.upper);
        Ok(Self {
            hip: model.joints[haa].placement.trans,
            haa_sign: a.x.signum(),
            hfe_offset: model.joints[hfe].placement.trans.norm(),
            thigh: model.joints[kfe].placement.trans.norm(),
            shank: model.frames[foot].placement.trans.norm(),
            knee_sign,
            idx_v: model.joints[haa].idx_v,
            idx_q: model.joints[haa].idx_q,
            limits: [lim(haa), lim(hfe), lim(kfe)],
            chain,
            sagittal,
        })
    }

    /// The leg with its knee bent as in the reference joint angles `q` (a standing pose). Only
    /// general legs take it (a sagittal leg's knee sign comes from its KFE range).
    pub fn with_knee_of(self, q: &[f64; 3]) -> Self {
        if self.sagittal {
            self
        } else {
            Self { knee_sign: self.chain.knee_sign_of(q), ..self }
        }
    }

    /// Foot position in the base frame for joint angles `q` (forward kinematics of the same
    /// geometry, for checks and for the controller's own use).
    pub fn forward(&self, q: &[f64; 3]) -> Vector3<f64> {
        if !self.sagittal {
            return self.chain.forward(q);
        }
        let phi = self.haa_sign * q[0];
        let (t1, t12) = (q[1], q[1] + q[2]);
        let a = -self.thigh * t1.sin() - self.shank * t12.sin();
        let b = -self.hfe_offset - self.thigh * t1.cos() - self.shank * t12.cos();
        let (s, c) = phi.sin_cos();
        self.hip + Vector3::new(a, -s * b, c * b)
    }

    /// Joint angles that put the foot centre at `foot_b` (base frame). Never NaN: a target out
    /// of reach is brought to the nearest reachable distance and flagged; angles outside the
    /// joint limits are clamped and flagged.
    pub fn inverse(&self, foot_b: &Vector3<f64>) -> IkSolution {
        if !self.sagittal {
            let sol = self.chain.inverse(foot_b, &self.limits, self.knee_sign);
            let (q, clamped_limits) = clamp_to_limits(sol.q, &self.limits);
            return IkSolution { q, clamped_reach: sol.clamped_reach, clamped_limits };
        }
        let p = foot_b - self.hip;
        // HAA: the leg plane contains the x axis and the foot (the foot has no lateral offset
        // from the HAA axis in the leg frame): p = R_x(φ) (a, 0, b), b < 0.
        let mut clamped_reach = false;
        let r_yz = (p.y * p.y + p.z * p.z).sqrt();
        // Two solutions: the foot below the HAA axis in the leg plane (b < 0, the usual one) or
        // above it (b > 0, the leg folded up). Take the one within the HAA range, else the nearer.
        let (haa, b) = if r_yz < 1e-9 {
            (0.0, 0.0)
        } else {
            let below = self.haa_sign * p.y.atan2(-p.z);
            let above = self.haa_sign * (-p.y).atan2(p.z);
            let (lo, hi) = self.limits[0];
            let dist = |x: f64| (lo - x).max(x - hi).max(0.0);
            if dist(above) < dist(below) {
                (above, r_yz)
            } else {
                (below, -r_yz)
            }
        };
        // Sagittal plane, relative to HFE.
        let x = p.x;
        let z = b + self.hfe_offset;
        let (l1, l2) = (self.thigh, self.shank);
        let d_max = (l1 + l2) * (1.0 - 1e-6);
        let d_min = (l1 - l2).abs() + 1e-6 * (l1 + l2);
        let mut d = (x * x + z * z).sqrt();
        let (mut x, mut z) = (x, z);
        if d > d_max || d < d_min {
            clamped_reach = true;
            let target = d.clamp(d_min, d_max);
            if d < 1e-12 {
                (x, z) = (0.0, -target);
            } else {
                (x, z) = (x * target / d, z * target / d);
            }
            d = target;
        }
        let c2 = ((d * d - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
        let kfe = self.knee_sign * c2.acos();
        let (k1, k2) = (l1 + l2 * kfe.cos(), l2 * kfe.sin());
        let hfe = (-x).atan2(-z) - k2.atan2(k1);
        let (q, clamped_limits) = clamp_to_limits([haa, hfe, kfe], &self.limits);
        IkSolution { q, clamped_reach, clamped_limits }
    }

    /// Whether the IK ([`Self::inverse`]) puts the foot at `foot_b` (base frame) without clamping
    /// it to the leg's reach, with every joint at least `margin` \[rad\] inside its limits.
    pub fn reaches(&self, foot_b: &Vector3<f64>, margin: f64) -> bool {
        let sol = self.inverse(foot_b);
        !(sol.clamped_reach || sol.clamped_limits)
            && sol.q.iter().zip(&self.limits).all(|(&q, &(lo, hi))| q >= lo + margin && q <= hi - margin)
    }

    /// How far along the segment from `from` to `to` (base frame) the foot stays reachable
    /// ([`Self::reaches`] with `margin` \[rad\]): the fraction `s` ∈ \[0, 1\] of the segment, 1
    /// when `to` is reachable, else found by bisection to 2⁻¹⁰ of the segment (on the reachable
    /// side). `None` when `from` itself is out of reach (or not finite): then no fraction of the
    /// segment helps. Assumes the reachable part of the segment is one piece from `from`, as it is
    /// for a segment inside one leg's workspace cross-section; allocation-free.
    pub fn reach_along(&self, from: &Vector3<f64>, to: &Vector3<f64>, margin: f64) -> Option<f64> {
        if !(from.iter().chain(to.iter()).all(|x| x.is_finite()) && self.reaches(from, margin)) {
            return None;
        }
        if self.reaches(to, margin) {
            return Some(1.0);
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..10 {
            let mid = 0.5 * (lo + hi);
            if self.reaches(&from.lerp(to, mid), margin) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo)
    }

    /// The 3×3 Jacobian ∂(foot position in the base frame)/∂(HAA, HFE, KFE), analytic.
    pub fn jacobian(&self, q: &[f64; 3]) -> Matrix3<f64> {
        if !self.sagittal {
            return self.chain.jacobian(q);
        }
        let phi = self.haa_sign * q[0];
        let (t1, t12) = (q[1], q[1] + q[2]);
        let (s1, c1, s12, c12) = (t1.sin(), t1.cos(), t12.sin(), t12.cos());
        let b = -self.hfe_offset - self.thigh * c1 - self.shank * c12;
        let (da1, da2) = (-self.thigh * c1 - self.shank * c12, -self.shank * c12);
        let (db1, db2) = (self.thigh * s1 + self.shank * s12, self.shank * s12);
        let (s, c) = phi.sin_cos();
        let hs = self.haa_sign;
        Matrix3::new(0.0, da1, da2, -c * b * hs, -s * db1, -s * db2, -s * b * hs, c * db1, c * db2)
    }
}

/// `q` clamped to `limits`, and whether any angle was outside.
fn clamp_to_limits(mut q: [f64; 3], limits: &[(f64, f64); 3]) -> ([f64; 3], bool) {
    let mut clamped = false;
    for k in 0..3 {
        let (lo, hi) = limits[k];
        if q[k] < lo || q[k] > hi {
            q[k] = q[k].clamp(lo, hi);
            clamped = true;
        }
    }
    (q, clamped)
}

/// A leg at the zero configuration: the base-frame positions of the HAA, HFE, KFE joints and
/// the foot, and the joints' unit axes.
type ZeroConfiguration = ([Vector3<f64>; 4], [Vector3<f64>; 3]);

/// The base-frame positions of the joints `j` (HAA, HFE, KFE) and of the frame `foot`, and the
/// joints' unit axes, at the zero configuration (the base at the origin).
fn zero_configuration(model: &Model, j: [usize; 3], foot: usize) -> Result<ZeroConfiguration, String> {
    let mut data = dy::Data::new(model);
    dy::forward_kinematics(model, &mut data, &dy::neutral(model)).map_err(|e| e.to_string())?;
    let mut axes = [Vector3::zeros(); 3];
    for (axis, &k) in axes.iter_mut().zip(&j) {
        let JointType::Revolute { axis: local } = model.joints[k].jtype else {
            return Err(format!("joint '{}' is not revolute", model.joints[k].name));
        };
        *axis = data.world_x_joint[k].rot * local;
    }
    let at = |k: usize| data.world_x_joint[k].trans;
    let foot = dy::frame_position(model, &data, foot).map_err(|e| e.to_string())?;
    Ok(([at(j[0]), at(j[1]), at(j[2]), foot], axes))
}

/// Whether the leg at the zero configuration (`points`: HAA, HFE, KFE, foot; `axes`: their unit
/// axes) has the sagittal form of the module documentation to 1e-10: HAA about ±x, HFE and KFE
/// about +y, each link straight down.
fn is_sagittal(points: &[Vector3<f64>; 4], axes: &[Vector3<f64>; 3]) -> bool {
    const TOL: f64 = 1e-10;
    let haa_x = (axes[0].x.abs() - 1.0).abs() < TOL;
    let lateral = |a: &Vector3<f64>| (a - Vector3::y()).amax() < TOL;
    let down = |v: Vector3<f64>| v.x.abs() < TOL && v.y.abs() < TOL && v.z < 0.0;
    haa_x
        && lateral(&axes[1])
        && lateral(&axes[2])
        && down(points[1] - points[0])
        && down(points[2] - points[1])
        && down(points[3] - points[2])
}

/// How close to a kinematic singularity a leg may be for its Jacobian to be inverted: the
/// determinant over the product of the columns' norms (1 for orthogonal columns, 0 for a
/// stretched or folded knee) must be at least this. Below it, a foot velocity maps to joint rates
/// without bound (a leg at 1e-3 is about 0.06° from straight or folded; HyQ's legs stay far from
/// it, a light robot's folded knee does not: issue #13, Solo12 tipping over).
pub const SINGULAR_LEG: f64 = 1e-3;

/// The inverse of a leg's 3 × 3 Jacobian `j`, or `None` when the leg is at or near a kinematic
/// singularity ([`SINGULAR_LEG`]) or `j` is not finite.
pub fn leg_jacobian_inverse(j: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let norms = j.column(0).norm() * j.column(1).norm() * j.column(2).norm();
    let det = j.determinant();
    if !(norms.is_finite() && det.is_finite() && norms > 0.0 && det.abs() >= SINGULAR_LEG * norms) {
        return None;
    }
    j.try_inverse()
}

/// The four legs of a HyQ-like model in the paper's order (1 = LF, 2 = RF, 3 = LH, 4 = RH).
pub fn hyq_legs(model: &Model) -> Result<[LegGeometry; 4], LegError> {
    Ok([
        LegGeometry::from_model(model, "lf")?,
        LegGeometry::from_model(model, "rf")?,
        LegGeometry::from_model(model, "lh")?,
        LegGeometry::from_model(model, "rh")?,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_leg_jacobian_is_inverted_away_from_a_singularity_only() {
        let legs = hyq_legs(&rcf_dynamics::hyq::model()).unwrap();
        let leg = &legs[0];
        // Bent knee: the plain inverse.
        let j = leg.jacobian(&[0.0, 0.7, -1.4]);
        assert!(leg_jacobian_inverse(&j).is_some());
        assert_eq!(leg_jacobian_inverse(&j), j.try_inverse());
        // Straight knee: singular (rank 2), no inverse, however the rounding falls.
        assert!(leg_jacobian_inverse(&leg.jacobian(&[0.0, 0.7, 0.0])).is_none());
        assert!(leg_jacobian_inverse(&leg.jacobian(&[0.0, 0.7, 1e-5])).is_none());
        assert!(leg_jacobian_inverse(&(j * f64::NAN)).is_none());
    }

    #[test]
    fn the_reach_along_a_segment_ends_where_a_joint_limit_or_the_reach_begins() {
        let legs = hyq_legs(&rcf_dynamics::hyq::model()).unwrap();
        let lf = &legs[0];
        // LF's foot 0.58 m below its hip: reachable; 1 m outward along y: not (the HAA range ends).
        let from = lf.hip + Vector3::new(0.0, 0.12, -0.58);
        let to = from + Vector3::new(0.0, 1.0, 0.0);
        assert!(lf.reaches(&from, 0.0) && !lf.reaches(&to, 0.0));
        let s = lf.reach_along(&from, &to, 0.0).unwrap();
        assert!(s > 0.05 && s < 0.95, "{s}");
        // The point found is reachable, one bisection step further is not.
        assert!(lf.reaches(&from.lerp(&to, s), 0.0));
        assert!(!lf.reaches(&from.lerp(&to, s + 2.0 / 1024.0), 0.0));
        // A margin inside the joint limits shortens it; a reachable end gives the whole segment.
        assert!(lf.reach_along(&from, &to, 0.1).unwrap() < s);
        let near = from + Vector3::new(0.0, 0.01, 0.0);
        assert_eq!(lf.reach_along(&from, &near, 0.0), Some(1.0));
        // From a point out of reach (or not finite) no fraction is given.
        assert_eq!(lf.reach_along(&to, &from, 0.0), None);
        assert_eq!(lf.reach_along(&(from * f64::NAN), &from, 0.0), None);
    }
}
