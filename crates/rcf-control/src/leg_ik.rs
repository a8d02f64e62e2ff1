//! Analytic inverse kinematics of HyQ-like 3-DoF legs (HAA, HFE, KFE), Sec. III (the `k⁻¹`
//! block of Fig. 2).
//!
//! Geometry (read from the model, not hard-coded): the HAA axis is the trunk's ±x axis through
//! the hip; the HFE joint sits `hfe_offset` below the HAA axis along the leg; HFE and KFE rotate
//! about the leg's lateral axis, the thigh is `thigh` long and the shank `shank` long to the foot
//! centre. At zero angles the leg hangs straight down. Positive HFE/KFE swing the foot backward
//! (−x); the knee bends with the sign of the KFE range (HyQ: front legs negative, hind positive).

use nalgebra::{Matrix3, Vector3};
use rcf_dynamics::{JointType, Model};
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
        let err = |m: String| LegError::Geometry { leg: prefix.to_string(), message: m };
        let id = |n: &str| model.joint_id(&format!("{prefix}_{n}_joint")).map_err(|e| err(e.to_string()));
        let (haa, hfe, kfe) = (id("haa")?, id("hfe")?, id("kfe")?);
        let foot = model.frame_id(&format!("{prefix}_foot")).map_err(|e| err(e.to_string()))?;
        if model.joints[hfe].parent != Some(haa)
            || model.joints[kfe].parent != Some(hfe)
            || model.frames[foot].parent != Some(kfe)
        {
            return Err(err("expected the chain HAA → HFE → KFE → foot".into()));
        }
        let a = axis_in_parent(model, haa).ok_or_else(|| err("HAA is not revolute".into()))?;
        if (a.x.abs() - 1.0).abs() > 1e-6 {
            return Err(err(format!("HAA axis must be ±x of the base, found {a:?}")));
        }
        let knee_range = model.joints[kfe].limits;
        let knee_sign = if knee_range.upper <= 0.0 { -1.0 } else { 1.0 };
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
        })
    }

    /// Foot position in the base frame for joint angles `q` (forward kinematics of the same
    /// geometry, for checks and for the controller's own use).
    pub fn forward(&self, q: &[f64; 3]) -> Vector3<f64> {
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
        let mut q = [haa, hfe, kfe];
        let mut clamped_limits = false;
        for k in 0..3 {
            let (lo, hi) = self.limits[k];
            if q[k] < lo || q[k] > hi {
                q[k] = q[k].clamp(lo, hi);
                clamped_limits = true;
            }
        }
        IkSolution { q, clamped_reach, clamped_limits }
    }

    /// The 3×3 Jacobian ∂(foot position in the base frame)/∂(HAA, HFE, KFE), analytic.
    pub fn jacobian(&self, q: &[f64; 3]) -> Matrix3<f64> {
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

/// The four legs of a HyQ-like model in the paper's order (1 = LF, 2 = RF, 3 = LH, 4 = RH).
pub fn hyq_legs(model: &Model) -> Result<[LegGeometry; 4], LegError> {
    Ok([
        LegGeometry::from_model(model, "lf")?,
        LegGeometry::from_model(model, "rf")?,
        LegGeometry::from_model(model, "lh")?,
        LegGeometry::from_model(model, "rh")?,
    ])
}
