//! Packed 3-vector algebra for the root-frame CRBA ([`crate::crba()`]): a 3-vector is two
//! two-lane values, its `(x, y)` pair and `(z, z)`. With that layout LLVM emits SSE2's packed
//! two-lane arithmetic (`mulpd`, `addpd`), the instruction set of the x86-64 baseline, where
//! nalgebra's `Vector3` / `Matrix3` arithmetic mostly compiles to one scalar operation per entry;
//! `z` costs the same in both lanes as in one, and is at hand when it multiplies a pair. Every
//! field is one 16-byte aligned pair, so the stores and loads of a value match each other (a
//! 16-byte load over two narrower stores stalls the processor's store forwarding). Plain arrays,
//! no intrinsics (the workspace denies `unsafe_code`). Only the CRBA uses it.
//!
//! The operations are the usual ones in a different order of summation, so results agree with
//! nalgebra's to rounding, not to the bit.

use crate::spatial::{InertiaOrigin, Se3};
use nalgebra::{Matrix3, Vector3};
use std::ops::{Add, AddAssign, Mul, Sub};

/// Two lanes of `f64`, added and multiplied lane by lane.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(align(16))]
pub(crate) struct P2(pub [f64; 2]);

impl P2 {
    /// Both lanes `s`.
    #[inline(always)]
    pub fn splat(s: f64) -> P2 {
        P2([s, s])
    }
    /// The lanes exchanged.
    #[inline(always)]
    pub fn swap(self) -> P2 {
        P2([self.0[1], self.0[0]])
    }
    /// Sum of the two lanes.
    #[inline(always)]
    pub fn sum(self) -> f64 {
        self.0[0] + self.0[1]
    }
}

impl Add for P2 {
    type Output = P2;
    #[inline(always)]
    fn add(self, o: P2) -> P2 {
        P2([self.0[0] + o.0[0], self.0[1] + o.0[1]])
    }
}

impl Sub for P2 {
    type Output = P2;
    #[inline(always)]
    fn sub(self, o: P2) -> P2 {
        P2([self.0[0] - o.0[0], self.0[1] - o.0[1]])
    }
}

impl Mul for P2 {
    type Output = P2;
    #[inline(always)]
    fn mul(self, o: P2) -> P2 {
        P2([self.0[0] * o.0[0], self.0[1] * o.0[1]])
    }
}

impl Mul<f64> for P2 {
    type Output = P2;
    #[inline(always)]
    fn mul(self, s: f64) -> P2 {
        self * P2::splat(s)
    }
}

/// A 3-vector: the packed pair `(x, y)` and `(z, z)`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct V3 {
    /// `(x, y)`.
    pub xy: P2,
    /// `(z, z)`.
    pub zz: P2,
}

impl V3 {
    /// From nalgebra's vector.
    #[inline(always)]
    pub fn from_vector(v: &Vector3<f64>) -> V3 {
        V3 { xy: P2([v.x, v.y]), zz: P2::splat(v.z) }
    }
    /// To nalgebra's vector.
    #[inline(always)]
    pub fn to_vector(self) -> Vector3<f64> {
        Vector3::new(self.xy.0[0], self.xy.0[1], self.zz.0[0])
    }
    /// `self · s`.
    #[inline(always)]
    pub fn scale(self, s: f64) -> V3 {
        V3 { xy: self.xy * s, zz: self.zz * s }
    }
    /// Dot product.
    #[inline(always)]
    pub fn dot(self, o: V3) -> f64 {
        (self.xy * o.xy).sum() + self.zz.0[0] * o.zz.0[0]
    }
    /// Cross product `self × o`.
    #[inline(always)]
    pub fn cross(self, o: V3) -> V3 {
        // (y o_z − z o_y, z o_x − x o_z): the pair (y, x) times o_z minus z times (o_y, o_x), the
        // second lane negated.
        let d = self.xy.swap() * o.zz - o.xy.swap() * self.zz;
        let p = self.xy * o.xy.swap();
        V3 { xy: P2([d.0[0], -d.0[1]]), zz: P2::splat(p.0[0] - p.0[1]) }
    }
}

impl Add for V3 {
    type Output = V3;
    #[inline(always)]
    fn add(self, o: V3) -> V3 {
        V3 { xy: self.xy + o.xy, zz: self.zz + o.zz }
    }
}

impl AddAssign for V3 {
    #[inline(always)]
    fn add_assign(&mut self, o: V3) {
        *self = *self + o;
    }
}

impl Sub for V3 {
    type Output = V3;
    #[inline(always)]
    fn sub(self, o: V3) -> V3 {
        V3 { xy: self.xy - o.xy, zz: self.zz - o.zz }
    }
}

/// A 3 × 3 matrix by columns.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct M3 {
    /// The three columns.
    pub c: [V3; 3],
}

impl M3 {
    /// From nalgebra's (column-major) matrix.
    #[inline(always)]
    pub fn from_matrix(m: &Matrix3<f64>) -> M3 {
        let s = m.as_slice();
        let col = |k: usize| V3 { xy: P2([s[3 * k], s[3 * k + 1]]), zz: P2::splat(s[3 * k + 2]) };
        M3 { c: [col(0), col(1), col(2)] }
    }
    /// `self · v` for `v = (x, y, z)` given as three numbers.
    #[inline(always)]
    pub fn mul_xyz(&self, x: f64, y: f64, z: f64) -> V3 {
        self.c[0].scale(x) + self.c[1].scale(y) + self.c[2].scale(z)
    }
    /// `self · v`.
    #[inline(always)]
    pub fn mul_vec(&self, v: V3) -> V3 {
        self.mul_xyz(v.xy.0[0], v.xy.0[1], v.zz.0[0])
    }
    /// `self · m` for nalgebra's matrix `m`.
    #[inline(always)]
    pub fn mul_matrix(&self, m: &Matrix3<f64>) -> M3 {
        let s = m.as_slice();
        let col = |k: usize| self.mul_xyz(s[3 * k], s[3 * k + 1], s[3 * k + 2]);
        M3 { c: [col(0), col(1), col(2)] }
    }
}

/// A symmetric 3 × 3 matrix by its six distinct entries, paired as the packed algebra uses them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Sym3 {
    /// `(xx, yy)`.
    pub diag: P2,
    /// `(xz, yz)`: the x and y entries of the third column.
    pub col2: P2,
    /// `(zz, xy)`.
    pub zz_xy: P2,
}

impl Sym3 {
    /// From nalgebra's matrix (its upper triangle).
    #[inline(always)]
    pub fn from_matrix(m: &Matrix3<f64>) -> Sym3 {
        Sym3 { diag: P2([m[(0, 0)], m[(1, 1)]]), col2: P2([m[(0, 2)], m[(1, 2)]]), zz_xy: P2([m[(2, 2)], m[(0, 1)]]) }
    }
    /// To nalgebra's matrix (both triangles).
    pub fn to_matrix(self) -> Matrix3<f64> {
        let (d, c, [zz, xy]) = (self.diag.0, self.col2.0, self.zz_xy.0);
        Matrix3::new(d[0], xy, c[0], xy, d[1], c[1], c[0], c[1], zz)
    }
    /// `self · w`.
    #[inline(always)]
    pub fn mul_vec(&self, w: V3) -> V3 {
        let [zz, xy] = self.zz_xy.0;
        let x_y = self.diag * w.xy + P2::splat(xy) * w.xy.swap() + self.col2 * w.zz;
        V3 { xy: x_y, zz: P2::splat((self.col2 * w.xy).sum() + zz * w.zz.0[0]) }
    }
    /// `R S Rᵀ` for the rotation `r`: with `P = R S`, entry `(i, j)` is row `i` of `P` dotted with
    /// row `j` of `R`, the sum over `k` of `P(i, k) R(j, k)`: `(00, 11)` is the sum of the
    /// products of the columns' `(x, y)` pairs, `(02, 12)` of `P`'s pairs times `R`'s `z`, `22` of
    /// the `z`s, `01` the first lane of `P`'s pairs times `R`'s pairs exchanged.
    #[inline(always)]
    pub fn rotate(&self, r: &M3) -> Sym3 {
        let (d, c, [zz, xy]) = (self.diag.0, self.col2.0, self.zz_xy.0);
        let p = [r.mul_xyz(d[0], xy, c[0]), r.mul_xyz(xy, d[1], c[1]), r.mul_xyz(c[0], c[1], zz)];
        let term = |k: usize| {
            let (pk, rk) = (p[k], r.c[k]);
            (pk.xy * rk.xy, pk.xy * rk.zz, pk.zz * rk.zz, pk.xy * rk.xy.swap())
        };
        // The k = 0 term first, then k = 1 and 2 added (no sum starts from a zero).
        let (mut diag, mut col2, mut zz, mut xy) = term(0);
        for k in 1..3 {
            let t = term(k);
            diag = diag + t.0;
            col2 = col2 + t.1;
            zz = zz + t.2;
            xy = xy + t.3;
        }
        Sym3 { diag, col2, zz_xy: P2([zz.0[0], xy.0[0]]) }
    }
}

impl AddAssign for Sym3 {
    #[inline(always)]
    fn add_assign(&mut self, o: Sym3) {
        self.diag = self.diag + o.diag;
        self.col2 = self.col2 + o.col2;
        self.zz_xy = self.zz_xy + o.zz_xy;
    }
}

/// A spatial vector (motion or force) in the packed layout: linear part, angular part.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Spatial {
    /// Linear part.
    pub lin: V3,
    /// Angular part.
    pub ang: V3,
}

impl Spatial {
    /// The pairing `selfᵀ o` of a motion and a force.
    #[inline(always)]
    pub fn dot(&self, o: &Spatial) -> f64 {
        (self.lin.xy * o.lin.xy + self.ang.xy * o.ang.xy).sum()
            + (self.lin.zz.0[0] * o.lin.zz.0[0] + self.ang.zz.0[0] * o.ang.zz.0[0])
    }
    /// The six numbers `[lin; ang]`.
    #[inline(always)]
    pub fn six(&self) -> [f64; 6] {
        let (l, a) = (self.lin.xy.0, self.ang.xy.0);
        [l[0], l[1], self.lin.zz.0[0], a[0], a[1], self.ang.zz.0[0]]
    }
}

/// A rigid transform in the packed layout: `p_a = rot · p_b + trans`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Frame {
    /// Rotation.
    pub rot: M3,
    /// Translation.
    pub trans: V3,
}

impl Frame {
    /// From nalgebra's transform.
    #[inline(always)]
    pub fn from_se3(x: &Se3) -> Frame {
        Frame { rot: M3::from_matrix(&x.rot), trans: V3::from_vector(&x.trans) }
    }
    /// `self ∘ x` (`a_x_c = a_x_b ∘ b_x_c`).
    #[inline(always)]
    pub fn compose(&self, x: &Se3) -> Frame {
        let t = &x.trans;
        Frame { rot: self.rot.mul_matrix(&x.rot), trans: self.rot.mul_xyz(t.x, t.y, t.z) + self.trans }
    }
}

/// A spatial inertia in origin form (mass, first moment `h`, inertia about the origin `I_O`) in
/// the packed layout, `I_O` by its six distinct entries.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Composite {
    /// `(m, m)`: the mass.
    pub mass: P2,
    /// First moment of mass `h = m c`.
    pub h: V3,
    /// Rotational inertia about the origin.
    pub io: Sym3,
}

impl Composite {
    /// Unpacked.
    pub fn to_inertia_origin(self) -> InertiaOrigin {
        InertiaOrigin { mass: self.mass.0[0], first_moment: self.h.to_vector(), inertia_origin: self.io.to_matrix() }
    }
    /// The body inertia `y` (in frame `b`) expressed in frame `a`, given `a_x_b = x`. With
    /// `h_r = R h` and `u = h_r + m t` (the new first moment),
    /// `I_O' = R I_O Rᵀ + ((h_r + u)·t) I − (u tᵀ + t h_rᵀ)`.
    #[inline(always)]
    pub fn moved(y: &InertiaOrigin, x: &Frame) -> Composite {
        let (m, t) = (y.mass, x.trans);
        let hr = x.rot.mul_vec(V3::from_vector(&y.first_moment));
        let u = hr + t.scale(m);
        let k = (hr + u).dot(t);
        let rot = Sym3::from_matrix(&y.inertia_origin).rotate(&x.rot);
        // The six distinct entries of u tᵀ + t h_rᵀ: (00, 11), (02, 12), 22 and 01.
        let diag = u.xy * t.xy + t.xy * hr.xy;
        let col2 = u.xy * t.zz + t.xy * hr.zz;
        let zz = u.zz * t.zz + t.zz * hr.zz;
        let xy = u.xy * t.xy.swap() + t.xy * hr.xy.swap();
        let io = Sym3 {
            diag: rot.diag - diag + P2::splat(k),
            col2: rot.col2 - col2,
            zz_xy: rot.zz_xy - P2([zz.0[0], xy.0[0]]) + P2([k, 0.0]),
        };
        Composite { mass: P2::splat(m), h: u, io }
    }
    /// The body inertia `y` as it is (a root's, in its own frame).
    #[inline(always)]
    pub fn from_inertia_origin(y: &InertiaOrigin) -> Composite {
        Composite {
            mass: P2::splat(y.mass),
            h: V3::from_vector(&y.first_moment),
            io: Sym3::from_matrix(&y.inertia_origin),
        }
    }
    /// Momentum `I v`: `f = m v − h × ω`, `n = I_O ω + h × v`.
    #[inline(always)]
    pub fn mul_motion(&self, v: &Spatial) -> Spatial {
        let lin = V3 { xy: v.lin.xy * self.mass, zz: v.lin.zz * self.mass } - self.h.cross(v.ang);
        Spatial { lin, ang: self.io.mul_vec(v.ang) + self.h.cross(v.lin) }
    }
}

impl AddAssign for Composite {
    #[inline(always)]
    fn add_assign(&mut self, o: Composite) {
        self.mass = self.mass + o.mass;
        self.h += o.h;
        self.io += o.io;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::{Force, Motion};

    fn frame(k: f64) -> Se3 {
        Se3::from_xyz_rpy([0.3 * k, -0.7, 1.1 * k], [0.4 * k, -1.3, 2.2 - k])
    }

    fn body(k: f64) -> InertiaOrigin {
        let i = crate::spatial::Inertia::new(
            2.5 + k,
            Vector3::new(0.1, -0.2 * k, 0.3),
            Matrix3::new(0.4, 0.01 * k, -0.02, 0.01 * k, 0.5, 0.03, -0.02, 0.03, 0.6 + k),
        );
        InertiaOrigin::from(&i)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-13 * (1.0 + b.abs())
    }

    #[test]
    fn packed_algebra_equals_nalgebra_s_to_rounding() {
        for k in [0.0, 0.5, 1.0, 2.0] {
            let (x, y) = (frame(k), body(k));
            let (a, b) = (Vector3::new(0.3, -1.2 * k, 0.7), Vector3::new(-0.5, 0.2, 1.0 + k));
            let (pa, pb) = (V3::from_vector(&a), V3::from_vector(&b));
            let cross = pa.cross(pb).to_vector();
            assert!((0..3).all(|i| close(cross[i], a.cross(&b)[i])), "cross {cross} {}", a.cross(&b));
            assert!(close(pa.dot(pb), a.dot(&b)));
            // The composite moved into frame a equals InertiaOrigin::act.
            let fx = Frame::from_se3(&x);
            let moved = Composite::moved(&y, &fx).to_inertia_origin();
            let reference = y.act(&x);
            assert!(close(moved.mass, reference.mass));
            assert!((0..3).all(|i| close(moved.first_moment[i], reference.first_moment[i])));
            let (mi, ri) = (moved.inertia_origin, reference.inertia_origin);
            assert!((0..9).all(|i| close(mi[i], ri[i])), "{mi} {ri}");
            // Momentum and the motion-force pairing.
            let v = Motion::new(a, b);
            let f: Force = reference.mul_motion(&v);
            let pv = Spatial { lin: pa, ang: pb };
            let pf = Composite::moved(&y, &fx).mul_motion(&pv);
            let six = pf.six();
            assert!((0..6).all(|i| close(six[i], f.to_vector6()[i])), "{six:?} {f:?}");
            assert!(close(pv.dot(&pf), v.dot(&f)));
            // Composition with nalgebra's transform.
            let composed = fx.compose(&frame(k + 1.0));
            let reference = x.compose(&frame(k + 1.0));
            for c in 0..3 {
                let col = composed.rot.c[c].to_vector();
                assert!((0..3).all(|i| close(col[i], reference.rot[(i, c)])));
            }
            assert!((0..3).all(|i| close(composed.trans.to_vector()[i], reference.trans[i])));
        }
    }
}
