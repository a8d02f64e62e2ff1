//! The kinematics of a general 3-DoF leg (HAA, HFE, KFE) with any offsets, read from the model.
//!
//! The one structural assumption (checked when the leg is read): the HFE and KFE axes are
//! parallel and both perpendicular to the HAA axis — true of HyQ, ANYmal, the Unitree robots and
//! Solo. Offsets are free: the HFE may sit anywhere from the HAA axis (a lateral offset, ANYmal's
//! and A1's), and the thigh, the shank and the foot need not lie on one line (ANYmal's shank).
//!
//! Geometry, in the base frame at the zero configuration: the HAA joint at `o0` with the axis
//! `e1`; the HFE axis `e2`; `e3 = e1 × e2`. Along `e2` the foot keeps the constant offset `d`
//! (rotations about `e2` leave it alone). In the plane of `e3` and `e1`, written as a complex
//! number `re·e3 + im·e1` (a rotation by θ about `e2` multiplies by `e^{iθ}`), the foot is
//! `P = s₁ + e^{i q₁} (s₂ + e^{i κ q₂} s₃)` with `s₁` the HFE origin from the HAA, `s₂` the KFE
//! from the HFE and `s₃` the foot from the KFE, `κ = ±1` the KFE axis' sense along `e2`. The
//! HAA then rotates `(d, re P)` about `e1` by `q₀`.
//!
//! Inverse kinematics is closed-form: the HAA angle from the foot's distance to the HAA axis and
//! the offset `d`, the knee from the law of cosines, the HFE from the remaining angle.

use nalgebra::{Matrix3, Vector2, Vector3};
use std::f64::consts::{PI, TAU};

/// One leg's geometry in the general form (see the module documentation). All in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegChain {
    /// HAA joint origin `o0` \[m\].
    pub origin: Vector3<f64>,
    /// `e1` (the HAA axis), `e2` (the HFE axis at the zero configuration), `e3 = e1 × e2`.
    pub axes: [Vector3<f64>; 3],
    /// The foot's constant offset along `e2` from the HAA origin \[m\].
    pub lateral: f64,
    /// `s₁`, `s₂`, `s₃` as (`e3`, `e1`) components \[m\].
    pub links: [Vector2<f64>; 3],
    /// `κ`: +1 when the KFE axis points along `e2`, −1 when against.
    pub knee_axis_sense: f64,
}

/// A 2-D vector as a complex number (re, im) rotated by `angle`.
fn rotate(v: &Vector2<f64>, angle: f64) -> Vector2<f64> {
    let (s, c) = angle.sin_cos();
    Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// `i·v`: the derivative of a rotation, (re, im) → (−im, re).
fn perp(v: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

/// `x` moved by a whole turn into `[lo, hi]` when that is possible, else `x` unchanged.
fn fit_range(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo && x + TAU <= hi {
        x + TAU
    } else if x > hi && x - TAU >= lo {
        x - TAU
    } else {
        x
    }
}

/// The distance from `x` to the interval `[lo, hi]` (0 inside).
fn range_distance(x: f64, (lo, hi): (f64, f64)) -> f64 {
    (lo - x).max(x - hi).max(0.0)
}

/// An angle wrapped into (−π, π].
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(TAU);
    if w > PI {
        w - TAU
    } else {
        w
    }
}

/// Result of [`LegChain::inverse`]: the angles (not yet clamped to the limits) and whether the
/// target was out of reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainSolution {
    /// HAA, HFE, KFE \[rad\].
    pub q: [f64; 3],
    /// The target was out of reach and was brought to the nearest reachable point.
    pub clamped_reach: bool,
}

impl LegChain {
    /// The chain from the base-frame positions at the zero configuration of the HAA, HFE and KFE
    /// joints and the foot (`points`) and the base-frame unit axes of the three joints (`axes`).
    /// `Err` with the reason when the axes do not have the structure of the module documentation.
    pub fn from_points(points: &[Vector3<f64>; 4], axes: &[Vector3<f64>; 3]) -> Result<Self, String> {
        let (e1, e2) = (axes[0], axes[1]);
        if e1.dot(&e2).abs() > 1e-6 {
            return Err(format!("the HFE axis {e2:?} is not perpendicular to the HAA axis {e1:?}"));
        }
        if e2.cross(&axes[2]).norm() > 1e-6 {
            return Err(format!("the KFE axis {:?} is not parallel to the HFE axis {e2:?}", axes[2]));
        }
        let e3 = e1.cross(&e2);
        let plane = |v: Vector3<f64>| Vector2::new(e3.dot(&v), e1.dot(&v));
        let (v1, v2, v3) = (points[1] - points[0], points[2] - points[1], points[3] - points[2]);
        let chain = Self {
            origin: points[0],
            axes: [e1, e2, e3],
            lateral: e2.dot(&(points[3] - points[0])),
            links: [plane(v1), plane(v2), plane(v3)],
            knee_axis_sense: e2.dot(&axes[2]).signum(),
        };
        if chain.links[1].norm() < 1e-6 || chain.links[2].norm() < 1e-6 {
            return Err("a thigh or shank of zero length".into());
        }
        Ok(chain)
    }

    /// The foot in the (`e3`, `e1`) plane of the HAA body for HFE, KFE angles `q1`, `q2`, and the
    /// part of it after the HFE (`P − s₁`).
    fn planar(&self, q1: f64, q2: f64) -> (Vector2<f64>, Vector2<f64>) {
        let [s1, s2, s3] = self.links;
        let after_hfe = rotate(&(s2 + rotate(&s3, self.knee_axis_sense * q2)), q1);
        (s1 + after_hfe, after_hfe)
    }

    /// The base-frame point with `e1` component `w1`, and (`d`, `w3`) rotated by the HAA angle.
    fn place(&self, w1: f64, w3: f64, q0: f64) -> Vector3<f64> {
        let [e1, e2, e3] = self.axes;
        let (s, c) = q0.sin_cos();
        let d = self.lateral;
        self.origin + e1 * w1 + e2 * (c * d - s * w3) + e3 * (s * d + c * w3)
    }

    /// Foot position in the base frame for joint angles `q`.
    pub fn forward(&self, q: &[f64; 3]) -> Vector3<f64> {
        let (p, _) = self.planar(q[1], q[2]);
        self.place(p.y, p.x, q[0])
    }

    /// ∂(foot position)/∂(HAA, HFE, KFE) in the base frame.
    pub fn jacobian(&self, q: &[f64; 3]) -> Matrix3<f64> {
        let [e1, e2, e3] = self.axes;
        let (p, after_hfe) = self.planar(q[1], q[2]);
        let knee = rotate(&self.links[2], q[1] + self.knee_axis_sense * q[2]);
        let (d_hfe, d_kfe) = (perp(&after_hfe), perp(&knee) * self.knee_axis_sense);
        let (s, c) = q[0].sin_cos();
        let d = self.lateral;
        let haa = e2 * (-s * d - c * p.x) + e3 * (c * d - s * p.x);
        let col = |dp: Vector2<f64>| e1 * dp.y + e2 * (-s * dp.x) + e3 * (c * dp.x);
        Matrix3::from_columns(&[haa, col(d_hfe), col(d_kfe)])
    }

    /// The joint angles that put the foot at `target` (base frame), before the joint limits
    /// `limits` clamp them; of the two HAA solutions (the foot on either side of the HAA axis) the
    /// one nearer the HAA range, of the two knees the one nearer the KFE range, `knee_sign`
    /// deciding a tie (+1: `κ q₂ + α` in (0, π), α the angle from `s₂` to `s₃`).
    pub fn inverse(&self, target: &Vector3<f64>, limits: &[(f64, f64); 3], knee_sign: f64) -> ChainSolution {
        let [e1, e2, e3] = self.axes;
        let p = target - self.origin;
        let (x, y, z) = (e1.dot(&p), e2.dot(&p), e3.dot(&p));
        let d = self.lateral;
        let r2 = y * y + z * z;
        let mut clamped_reach = r2 < d * d;
        let w3_abs = (r2 - d * d).max(0.0).sqrt();
        // The two HAA solutions: the foot at w3 = ±|w3| in the HAA body.
        let haa_for = |w3: f64| fit_range(wrap(z.atan2(y) - w3.atan2(d)), limits[0].0, limits[0].1);
        let hanging = self.links.iter().map(|l| l.x).sum::<f64>().signum();
        let (w3, q0) = [hanging, -hanging]
            .map(|sgn| (sgn * w3_abs, haa_for(sgn * w3_abs)))
            .into_iter()
            .min_by(|a, b| range_distance(a.1, limits[0]).total_cmp(&range_distance(b.1, limits[0])))
            .unwrap_or((w3_abs, 0.0));
        // The sagittal plane: the target relative to the HFE.
        let [s1, s2, s3] = self.links;
        let mut t = Vector2::new(w3, x) - s1;
        let (l2, l3) = (s2.norm(), s3.norm());
        let (d_min, d_max) = ((l2 - l3).abs() + 1e-6 * (l2 + l3), (l2 + l3) * (1.0 - 1e-6));
        let dist = t.x.hypot(t.y);
        if !(dist <= d_max && dist >= d_min) {
            clamped_reach = true;
            let target = dist.clamp(d_min, d_max);
            // A target at the HFE or at infinity: straight along the leg's hanging direction.
            t = if dist < 1e-12 || !dist.is_finite() { Vector2::new(-target, 0.0) } else { t * (target / dist) };
        }
        let dist = t.norm();
        let cos_knee = ((dist * dist - l2 * l2 - l3 * l3) / (2.0 * l2 * l3)).clamp(-1.0, 1.0);
        let alpha = s3.y.atan2(s3.x) - s2.y.atan2(s2.x);
        let kappa = self.knee_axis_sense;
        let knee_for = |sgn: f64| fit_range(wrap(kappa * (sgn * cos_knee.acos() - alpha)), limits[2].0, limits[2].1);
        let (a, b) = (knee_for(knee_sign), knee_for(-knee_sign));
        let q2 = if range_distance(b, limits[2]) < range_distance(a, limits[2]) { b } else { a };
        let reach = s2 + rotate(&s3, kappa * q2);
        let q1 = fit_range(wrap(t.y.atan2(t.x) - reach.y.atan2(reach.x)), limits[1].0, limits[1].1);
        ChainSolution { q: [q0, q1, q2], clamped_reach }
    }

    /// The knee sign (see [`Self::inverse`]) of the configuration `q`.
    pub fn knee_sign_of(&self, q: &[f64; 3]) -> f64 {
        let [_, s2, s3] = self.links;
        let alpha = s3.y.atan2(s3.x) - s2.y.atan2(s2.x);
        let bend = wrap(self.knee_axis_sense * q[2] + alpha);
        if bend < 0.0 {
            -1.0
        } else {
            1.0
        }
    }
}
