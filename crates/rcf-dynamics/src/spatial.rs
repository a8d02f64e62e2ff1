//! Spatial algebra: motion and force vectors, rigid transforms (Plücker), spatial inertia.
//!
//! Conventions (the same as Pinocchio's, so that results compare entry by entry):
//! - A spatial vector has a linear and an angular part, stored as two `Vector3` fields. When
//!   flattened into six numbers the **linear part comes first**: `[lin; ang]`.
//! - A motion vector (twist) `Motion { lin: v_O, ang: ω }` is expressed in some frame with origin
//!   `O`: `v_O` is the velocity of the body point that coincides with `O`.
//! - A force vector (wrench) `Force { lin: f, ang: n_O }`: `n_O` is the moment about `O`.
//! - A transform `a_x_b: Se3` maps coordinates of frame `b` to frame `a`:
//!   `p_a = rot * p_b + trans` (Featherstone's `^A X_B` in its Plücker form).

use nalgebra::{Matrix3, Matrix6, Rotation3, UnitQuaternion, Vector3, Vector6};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// Skew-symmetric matrix `[v]×` such that `[v]× w = v × w`.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// A spatial motion vector (twist or spatial acceleration).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Linear part: velocity of the point at the frame's origin \[m/s\] (or m/s² for accelerations).
    pub lin: Vector3<f64>,
    /// Angular part: angular velocity \[rad/s\] (or rad/s²).
    pub ang: Vector3<f64>,
}

/// A spatial force vector (wrench).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// Linear part: force \[N\].
    pub lin: Vector3<f64>,
    /// Angular part: moment about the frame's origin \[N·m\].
    pub ang: Vector3<f64>,
}

macro_rules! spatial_vector_ops {
    ($t:ident) => {
        impl $t {
            /// The zero vector.
            #[inline]
            pub fn zero() -> Self {
                Self { lin: Vector3::zeros(), ang: Vector3::zeros() }
            }
            /// Builds a vector from its linear and angular parts.
            #[inline]
            pub fn new(lin: Vector3<f64>, ang: Vector3<f64>) -> Self {
                Self { lin, ang }
            }
            /// Builds a vector from six numbers `[lin; ang]`.
            #[inline]
            pub fn from_vector6(x: &Vector6<f64>) -> Self {
                Self { lin: Vector3::new(x[0], x[1], x[2]), ang: Vector3::new(x[3], x[4], x[5]) }
            }
            /// The six numbers `[lin; ang]`.
            #[inline]
            pub fn to_vector6(&self) -> Vector6<f64> {
                Vector6::new(self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z)
            }
            /// Largest absolute component.
            #[inline]
            pub fn amax(&self) -> f64 {
                self.lin.amax().max(self.ang.amax())
            }
            /// True when all six components are finite.
            #[inline]
            pub fn is_finite(&self) -> bool {
                self.lin.iter().chain(self.ang.iter()).all(|x| x.is_finite())
            }
        }
        impl Add for $t {
            type Output = $t;
            #[inline]
            fn add(self, o: $t) -> $t {
                $t { lin: self.lin + o.lin, ang: self.ang + o.ang }
            }
        }
        impl Sub for $t {
            type Output = $t;
            #[inline]
            fn sub(self, o: $t) -> $t {
                $t { lin: self.lin - o.lin, ang: self.ang - o.ang }
            }
        }
        impl AddAssign for $t {
            #[inline]
            fn add_assign(&mut self, o: $t) {
                self.lin += o.lin;
                self.ang += o.ang;
            }
        }
        impl SubAssign for $t {
            #[inline]
            fn sub_assign(&mut self, o: $t) {
                self.lin -= o.lin;
                self.ang -= o.ang;
            }
        }
        impl Neg for $t {
            type Output = $t;
            #[inline]
            fn neg(self) -> $t {
                $t { lin: -self.lin, ang: -self.ang }
            }
        }
        impl Mul<f64> for $t {
            type Output = $t;
            #[inline]
            fn mul(self, s: f64) -> $t {
                $t { lin: self.lin * s, ang: self.ang * s }
            }
        }
    };
}
spatial_vector_ops!(Motion);
spatial_vector_ops!(Force);

impl Motion {
    /// Motion cross product `self ×ₘ m` (the derivative of `m` in a frame moving with `self`).
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion { lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang), ang: self.ang.cross(&m.ang) }
    }
    /// Force cross product `self ×* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force { lin: self.ang.cross(&f.lin), ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin) }
    }
    /// Power pairing `mᵀ f` (the same number in every frame).
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }
}

/// A rigid transform `a_x_b` (rotation + translation): `p_a = rot * p_b + trans`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Se3 {
    /// Rotation matrix taking `b` coordinates to `a` coordinates.
    pub rot: Matrix3<f64>,
    /// Position of `b`'s origin in `a` coordinates \[m\].
    pub trans: Vector3<f64>,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    /// The identity transform.
    #[inline]
    pub fn identity() -> Self {
        Self { rot: Matrix3::identity(), trans: Vector3::zeros() }
    }
    /// From a rotation matrix and a translation.
    #[inline]
    pub fn new(rot: Matrix3<f64>, trans: Vector3<f64>) -> Self {
        Self { rot, trans }
    }
    /// A pure translation.
    #[inline]
    pub fn from_translation(trans: Vector3<f64>) -> Self {
        Self { rot: Matrix3::identity(), trans }
    }
    /// From a unit quaternion and a translation.
    #[inline]
    pub fn from_quaternion(q: &UnitQuaternion<f64>, trans: Vector3<f64>) -> Self {
        Self { rot: q.to_rotation_matrix().into_inner(), trans }
    }
    /// URDF origin: translation `xyz` and fixed-axis roll–pitch–yaw, `R = Rz(y) Ry(p) Rx(r)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let (sr, cr) = rpy[0].sin_cos();
        let (sp, cp) = rpy[1].sin_cos();
        let (sy, cy) = rpy[2].sin_cos();
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr);
        let ry = Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
        let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
        Self { rot: rz * ry * rx, trans: Vector3::from(xyz) }
    }
    /// The inverse transform `b_x_a`.
    #[inline]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rot.transpose();
        Se3 { rot: rt, trans: -(rt * self.trans) }
    }
    /// Composition `a_x_c = a_x_b * b_x_c`.
    #[inline]
    pub fn compose(&self, b_x_c: &Se3) -> Se3 {
        Se3 { rot: self.rot * b_x_c.rot, trans: self.rot * b_x_c.trans + self.trans }
    }
    /// Transforms a point from `b` to `a` coordinates.
    #[inline]
    pub fn act_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rot * p + self.trans
    }
    /// Transforms a point from `a` to `b` coordinates.
    #[inline]
    pub fn inv_act_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rot.tr_mul(&(p - self.trans))
    }
    /// Motion from `b` to `a` coordinates.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let ang = self.rot * m.ang;
        Motion { lin: self.rot * m.lin + self.trans.cross(&ang), ang }
    }
    /// Motion from `a` to `b` coordinates.
    #[inline]
    pub fn inv_act_motion(&self, m: &Motion) -> Motion {
        Motion { lin: self.rot.tr_mul(&(m.lin - self.trans.cross(&m.ang))), ang: self.rot.tr_mul(&m.ang) }
    }
    /// Force from `b` to `a` coordinates.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = self.rot * f.lin;
        Force { lin, ang: self.rot * f.ang + self.trans.cross(&lin) }
    }
    /// Force from `a` to `b` coordinates.
    #[inline]
    pub fn inv_act_force(&self, f: &Force) -> Force {
        Force { lin: self.rot.tr_mul(&f.lin), ang: self.rot.tr_mul(&(f.ang - self.trans.cross(&f.lin))) }
    }
    /// Spatial inertia from `b` to `a` coordinates.
    #[inline]
    pub fn act_inertia(&self, i: &Inertia) -> Inertia {
        Inertia {
            mass: i.mass,
            com: self.rot * i.com + self.trans,
            inertia_com: self.rot * i.inertia_com * self.rot.transpose(),
        }
    }
    /// The 6×6 motion transform matrix (`[lin; ang]` ordering), `b` to `a`.
    pub fn to_motion_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&(skew(&self.trans) * self.rot));
        x
    }
    /// Rotation as a unit quaternion.
    pub fn quaternion(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(self.rot))
    }
    /// Largest absolute entry of `self - other` (rotation and translation together).
    pub fn distance_amax(&self, other: &Se3) -> f64 {
        (self.rot - other.rot).amax().max((self.trans - other.trans).amax())
    }
}

impl Mul for Se3 {
    type Output = Se3;
    #[inline]
    fn mul(self, rhs: Se3) -> Se3 {
        self.compose(&rhs)
    }
}

/// Spatial inertia of a rigid body: mass, centre of mass and rotational inertia about the CoM,
/// all in the body's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass in the body frame \[m\].
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, body-frame axes \[kg·m²\] (symmetric).
    pub inertia_com: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

/// `S(d) = (dᵀd) I − d dᵀ`: the rotational inertia of a unit point mass at offset `d`.
#[inline]
fn point_inertia(d: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * d.norm_squared() - d * d.transpose()
}

impl Inertia {
    /// No mass.
    pub fn zero() -> Self {
        Self { mass: 0.0, com: Vector3::zeros(), inertia_com: Matrix3::zeros() }
    }
    /// From mass, centre of mass and inertia about the centre of mass.
    pub fn new(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Self {
        Self { mass, com, inertia_com }
    }
    /// Momentum `I v` of a body moving with twist `v` (both in the body frame).
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        let lin = (v.lin - self.com.cross(&v.ang)) * self.mass;
        Force { lin, ang: self.inertia_com * v.ang + self.com.cross(&lin) }
    }
    /// Rotational inertia about the frame origin: `I_c + m S(c)`.
    pub fn inertia_origin(&self) -> Matrix3<f64> {
        self.inertia_com + point_inertia(&self.com) * self.mass
    }
    /// Kinetic energy `½ vᵀ I v` \[J\].
    #[inline]
    pub fn kinetic_energy(&self, v: &Motion) -> f64 {
        0.5 * v.dot(&self.mul_motion(v))
    }
    /// The 6×6 matrix in `[lin; ang]` ordering.
    pub fn to_matrix(&self) -> Matrix6<f64> {
        let mc = skew(&self.com) * self.mass;
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * self.mass));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-mc));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&mc);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.inertia_origin());
        m
    }
}

impl Add for Inertia {
    type Output = Inertia;
    /// Two bodies rigidly joined, expressed in the same frame.
    fn add(self, o: Inertia) -> Inertia {
        let mass = self.mass + o.mass;
        if mass <= 0.0 {
            return Inertia { mass, com: Vector3::zeros(), inertia_com: self.inertia_com + o.inertia_com };
        }
        let com = (self.com * self.mass + o.com * o.mass) / mass;
        let inertia_com = self.inertia_com
            + point_inertia(&(self.com - com)) * self.mass
            + o.inertia_com
            + point_inertia(&(o.com - com)) * o.mass;
        Inertia { mass, com, inertia_com }
    }
}

impl AddAssign for Inertia {
    fn add_assign(&mut self, o: Inertia) {
        *self = *self + o;
    }
}

/// Transforms a 6×6 articulated-body inertia (maps motion to force, `[lin; ang]` ordering)
/// from frame `b` to frame `a`: `I_a = X* I_b X⁻¹`, with `a_x_b = x`.
#[inline]
pub fn act_inertia_matrix(x: &Se3, ib: &Matrix6<f64>) -> Matrix6<f64> {
    // Blocks of I_b: [[A, B], [Bᵀ, C]]; rotate each, then apply the shear of the translation.
    let r = &x.rot;
    let a = ib.fixed_view::<3, 3>(0, 0);
    let b = ib.fixed_view::<3, 3>(0, 3);
    let c = ib.fixed_view::<3, 3>(3, 3);
    let ar = r * a * r.transpose();
    let br = r * b * r.transpose();
    let cr = r * c * r.transpose();
    let t = skew(&x.trans);
    // With X* = [[I, 0], [T, I]] (after rotation): new B = B' − A' T, new C = C' − (T A' + B'ᵀ) T + T B'.
    let ta = t * ar;
    let nb = br - ar * t;
    let nc = cr - (ta + br.transpose()) * t + t * br;
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&ar);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&nb);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&nb.transpose());
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&nc);
    out
}

/// Exponential map of SO(3): rotation by the vector `w` (axis × angle).
pub fn exp3(w: &Vector3<f64>) -> Matrix3<f64> {
    let th2 = w.norm_squared();
    let k = skew(w);
    let (a, b) = if th2 < 1e-8 {
        // Taylor series of sin θ/θ and (1 − cos θ)/θ².
        (1.0 - th2 / 6.0, 0.5 - th2 / 24.0)
    } else {
        let th = th2.sqrt();
        (th.sin() / th, (1.0 - th.cos()) / th2)
    };
    Matrix3::identity() + k * a + k * k * b
}

/// Logarithm of SO(3): the rotation vector of `r` (a rotation matrix), with full relative
/// accuracy at small angles.
pub fn log3(r: &Matrix3<f64>) -> Vector3<f64> {
    // Shepperd's closed form (not `UnitQuaternion::from_matrix`, whose iteration stops on an
    // absolute step of ε and so loses relative accuracy as the angle goes to zero: 2e-7 at 1e-9 rad).
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r)).scaled_axis()
}

/// Exponential map of SE(3): the displacement after moving for unit time with the constant
/// body twist `m`.
pub fn exp6(m: &Motion) -> Se3 {
    let w = &m.ang;
    let th2 = w.norm_squared();
    let k = skew(w);
    let (b, c) = if th2 < 1e-8 {
        (0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0)
    } else {
        let th = th2.sqrt();
        ((1.0 - th.cos()) / th2, (th - th.sin()) / (th2 * th))
    };
    let v = Matrix3::identity() + k * b + k * k * c;
    Se3 { rot: exp3(w), trans: v * m.lin }
}

/// Logarithm of SE(3): the body twist `m` with `exp6(m) = x`.
pub fn log6(x: &Se3) -> Motion {
    let w = log3(&x.rot);
    let th2 = w.norm_squared();
    let k = skew(&w);
    // V⁻¹ = I − ½ K + d K², d = (1 − θ/2 · cot(θ/2)) / θ².
    let d = if th2 < 1e-8 {
        1.0 / 12.0 + th2 / 720.0
    } else {
        let th = th2.sqrt();
        (1.0 - 0.5 * th / (0.5 * th).tan()) / th2
    };
    let vinv = Matrix3::identity() - k * 0.5 + k * k * d;
    Motion { lin: vinv * x.trans, ang: w }
}

/// Spatial inertia in "origin form": mass, first moment `h = m c` and rotational inertia about
/// the frame's origin. Sums of bodies are plain sums in this form, which makes it the cheap
/// representation for composite inertias (CRBA).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InertiaOrigin {
    /// Mass \[kg\].
    pub mass: f64,
    /// First moment of mass `h = m c` \[kg·m\].
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin \[kg·m²\].
    pub inertia_origin: Matrix3<f64>,
}

impl Default for InertiaOrigin {
    fn default() -> Self {
        Self { mass: 0.0, first_moment: Vector3::zeros(), inertia_origin: Matrix3::zeros() }
    }
}

impl From<&Inertia> for InertiaOrigin {
    fn from(i: &Inertia) -> Self {
        Self { mass: i.mass, first_moment: i.com * i.mass, inertia_origin: i.inertia_origin() }
    }
}

impl InertiaOrigin {
    /// Centre of mass \[m\] (the origin for zero mass).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }
    /// Momentum `I v`: `f = m v − h × ω`, `n = I_O ω + h × v`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        Force {
            lin: v.lin * self.mass - self.first_moment.cross(&v.ang),
            ang: self.inertia_origin * v.ang + self.first_moment.cross(&v.lin),
        }
    }
    /// The same inertia expressed in frame `a`, given `a_x_b = x` (self in `b`).
    #[inline]
    pub fn act(&self, x: &Se3) -> InertiaOrigin {
        let (m, t) = (self.mass, &x.trans);
        let hr = x.rot * self.first_moment;
        // I_O' = R I_O Rᵀ + (2 h_r·t + m |t|²) I − (h_r tᵀ + t h_rᵀ + m t tᵀ).
        let outer = hr * t.transpose();
        let io = x.rot * self.inertia_origin * x.rot.transpose()
            + Matrix3::identity() * (2.0 * hr.dot(t) + m * t.norm_squared())
            - outer
            - outer.transpose()
            - t * t.transpose() * m;
        InertiaOrigin { mass: m, first_moment: hr + t * m, inertia_origin: io }
    }
}

impl AddAssign for InertiaOrigin {
    #[inline]
    fn add_assign(&mut self, o: InertiaOrigin) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.inertia_origin += o.inertia_origin;
    }
}
