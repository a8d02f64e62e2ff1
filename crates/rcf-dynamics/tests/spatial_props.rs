//! Identities of the spatial algebra (`spatial.rs`) as `proptest` properties, on a fixed seed
//! (deterministic, no regression files written).
//!
//! Inputs are O(1): rotations uniform, translations in [-1, 1]³, motions and forces in
//! [-2, 2]⁶, inertias with masses 0.1–5 kg and CoM within 0.5 m. Every identity below is exact
//! in real arithmetic, so the tolerances only cover f64 rounding: `TOL` = 1e-13 absolute on
//! O(1)–O(10) results (a few hundred ε: each side is a handful of 3×3 products and sums),
//! scaled by the size of the quantities where they can be larger.

use nalgebra::{Matrix3, Matrix4, Matrix6, Quaternion, UnitQuaternion, Vector3, Vector6};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rcf_dynamics::spatial::InertiaOrigin;
use rcf_dynamics::spatial::{act_inertia_matrix, exp3, exp6, log3, log6, skew};
use rcf_dynamics::{Force, Inertia, Motion, Se3};

const TOL: f64 = 1e-13;

fn config() -> Config {
    Config { cases: 512, rng_seed: RngSeed::Fixed(0x5EED_5EED), failure_persistence: None, ..Config::default() }
}

fn vec3(s: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-s..s, -s..s, -s..s).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn rotation() -> impl Strategy<Value = Matrix3<f64>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("a quaternion away from zero", |(w, x, y, z)| w * w + x * x + y * y + z * z > 0.01)
        .prop_map(|(w, x, y, z)| {
            UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)).to_rotation_matrix().into_inner()
        })
}

fn se3() -> impl Strategy<Value = Se3> {
    (rotation(), vec3(1.0)).prop_map(|(r, t)| Se3::new(r, t))
}

fn motion() -> impl Strategy<Value = Motion> {
    (vec3(2.0), vec3(2.0)).prop_map(|(l, a)| Motion::new(l, a))
}

fn force() -> impl Strategy<Value = Force> {
    (vec3(2.0), vec3(2.0)).prop_map(|(l, a)| Force::new(l, a))
}

/// A physically consistent inertia (principal moments from positive second moments).
fn inertia() -> impl Strategy<Value = Inertia> {
    (0.1..5.0f64, vec3(0.5), 1e-3..2e-2f64, 1e-3..2e-2f64, 1e-3..2e-2f64, rotation()).prop_map(
        |(m, c, sx, sy, sz, r)| {
            let d = Matrix3::from_diagonal(&Vector3::new(m * (sy + sz), m * (sx + sz), m * (sx + sy)));
            let i = r * d * r.transpose();
            Inertia::new(m, c, (i + i.transpose()) * 0.5)
        },
    )
}

/// A symmetric positive semi-definite 6×6 matrix (an articulated-body inertia is one, but not in
/// general a rigid-body inertia).
fn sym6() -> impl Strategy<Value = Matrix6<f64>> {
    prop::collection::vec(-1.0..1.0f64, 36).prop_map(|x| {
        let b = Matrix6::from_column_slice(&x);
        b * b.transpose()
    })
}

/// A rotation vector with angle log-uniform in [1e-12, 3] rad (both Taylor and closed-form
/// branches of exp/log, and the neighbourhood of π).
fn rotvec() -> impl Strategy<Value = Vector3<f64>> {
    (vec3(1.0).prop_filter("an axis", |v| v.norm() > 0.1), -12.0..3f64.log10())
        .prop_map(|(a, e)| a.normalize() * 10f64.powf(e))
}

fn motion_matrix_inv_t(x: &Se3) -> Matrix6<f64> {
    x.to_motion_matrix().try_inverse().unwrap().transpose()
}

/// 6×6 matrix of `m ×ₘ` in `[lin; ang]` ordering.
fn crm(m: &Motion) -> Matrix6<f64> {
    let mut x = Matrix6::zeros();
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(&m.ang));
    x.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&m.lin));
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&skew(&m.ang));
    x
}

fn expm_twist(m: &Motion) -> Se3 {
    let mut t = Matrix4::zeros();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(&m.ang));
    t.fixed_view_mut::<3, 1>(0, 3).copy_from(&m.lin);
    let e = t.exp();
    Se3::new(e.fixed_view::<3, 3>(0, 0).into_owned(), e.fixed_view::<3, 1>(0, 3).into_owned())
}

fn d6(a: &Vector6<f64>, b: &Vector6<f64>) -> f64 {
    (a - b).amax()
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn transform_times_inverse_is_identity(x in se3()) {
        prop_assert!(x.compose(&x.inverse()).distance_amax(&Se3::identity()) < TOL);
        prop_assert!(x.inverse().compose(&x).distance_amax(&Se3::identity()) < TOL);
        let m = x.to_motion_matrix() * x.inverse().to_motion_matrix();
        prop_assert!((m - Matrix6::identity()).amax() < TOL);
    }

    #[test]
    fn composition_acts_like_acting_twice(a_x_b in se3(), b_x_c in se3(), m in motion(), f in force(), p in vec3(2.0)) {
        let a_x_c = a_x_b * b_x_c;
        prop_assert!(d6(&a_x_c.act_motion(&m).to_vector6(), &a_x_b.act_motion(&b_x_c.act_motion(&m)).to_vector6()) < TOL);
        prop_assert!(d6(&a_x_c.act_force(&f).to_vector6(), &a_x_b.act_force(&b_x_c.act_force(&f)).to_vector6()) < TOL);
        prop_assert!((a_x_c.act_point(&p) - a_x_b.act_point(&b_x_c.act_point(&p))).amax() < TOL);
        prop_assert!((a_x_c.to_motion_matrix() - a_x_b.to_motion_matrix() * b_x_c.to_motion_matrix()).amax() < TOL);
    }

    #[test]
    fn act_and_inv_act_are_inverse(x in se3(), m in motion(), f in force(), p in vec3(2.0)) {
        prop_assert!(d6(&x.inv_act_motion(&x.act_motion(&m)).to_vector6(), &m.to_vector6()) < TOL);
        prop_assert!(d6(&x.act_motion(&x.inv_act_motion(&m)).to_vector6(), &m.to_vector6()) < TOL);
        prop_assert!(d6(&x.inv_act_force(&x.act_force(&f)).to_vector6(), &f.to_vector6()) < TOL);
        prop_assert!(d6(&x.act_force(&x.inv_act_force(&f)).to_vector6(), &f.to_vector6()) < TOL);
        prop_assert!((x.inv_act_point(&x.act_point(&p)) - p).amax() < TOL);
        // inv_act is acting with the inverse transform.
        prop_assert!(d6(&x.inv_act_motion(&m).to_vector6(), &x.inverse().act_motion(&m).to_vector6()) < TOL);
        prop_assert!(d6(&x.inv_act_force(&f).to_vector6(), &x.inverse().act_force(&f).to_vector6()) < TOL);
        // And the matrices: motion X, force X* = X⁻ᵀ.
        prop_assert!(d6(&x.act_motion(&m).to_vector6(), &(x.to_motion_matrix() * m.to_vector6())) < TOL);
        prop_assert!(d6(&x.act_force(&f).to_vector6(), &(motion_matrix_inv_t(&x) * f.to_vector6())) < TOL);
    }

    #[test]
    fn power_is_frame_invariant(x in se3(), m in motion(), f in force()) {
        let p = m.dot(&f);
        prop_assert!((x.act_motion(&m).dot(&x.act_force(&f)) - p).abs() < TOL);
        prop_assert!((x.inv_act_motion(&m).dot(&x.inv_act_force(&f)) - p).abs() < TOL);
    }

    #[test]
    fn cross_products_are_dual(m1 in motion(), m2 in motion(), f in force(), x in se3()) {
        // (m1 ×ₘ m2) · f = −m2 · (m1 ×* f), i.e. ×* = −(×ₘ)ᵀ. Products of three O(2) vectors: O(10).
        let lhs = m1.cross_motion(&m2).dot(&f);
        let rhs = -m2.dot(&m1.cross_force(&f));
        prop_assert!((lhs - rhs).abs() < 10.0 * TOL);
        prop_assert!(d6(&m1.cross_motion(&m2).to_vector6(), &(crm(&m1) * m2.to_vector6())) < 10.0 * TOL);
        prop_assert!(d6(&m1.cross_force(&f).to_vector6(), &(-crm(&m1).transpose() * f.to_vector6())) < 10.0 * TOL);
        // A transform is a Lie algebra morphism: X (m1 × m2) = (X m1) × (X m2); and for forces.
        let a = x.act_motion(&m1.cross_motion(&m2)).to_vector6();
        let b = x.act_motion(&m1).cross_motion(&x.act_motion(&m2)).to_vector6();
        prop_assert!(d6(&a, &b) < 100.0 * TOL);
        let a = x.act_force(&m1.cross_force(&f)).to_vector6();
        let b = x.act_motion(&m1).cross_force(&x.act_force(&f)).to_vector6();
        prop_assert!(d6(&a, &b) < 100.0 * TOL);
    }

    #[test]
    fn inertia_times_motion_equals_matrix_product(i in inertia(), v in motion()) {
        let a = i.mul_motion(&v).to_vector6();
        prop_assert!(d6(&a, &(i.to_matrix() * v.to_vector6())) < 10.0 * TOL);
        prop_assert!((i.kinetic_energy(&v) - 0.5 * v.to_vector6().dot(&(i.to_matrix() * v.to_vector6()))).abs() < 10.0 * TOL);
        // Physical: symmetric positive definite.
        let m = i.to_matrix();
        prop_assert!((m - m.transpose()).amax() == 0.0);
        prop_assert!(m.cholesky().is_some());
    }

    #[test]
    fn transforming_inertias(x in se3(), i in inertia(), v in motion(), a in sym6()) {
        // Rigid-body inertia: X.act_inertia(I) as a matrix equals act_inertia_matrix(X, I) and
        // X* I X⁻¹.
        let moved = x.act_inertia(&i).to_matrix();
        let by_blocks = act_inertia_matrix(&x, &i.to_matrix());
        let xinv = x.inverse().to_motion_matrix();
        let reference = xinv.transpose() * i.to_matrix() * xinv;
        prop_assert!((moved - reference).amax() < 10.0 * TOL);
        prop_assert!((by_blocks - reference).amax() < 10.0 * TOL);
        // A general symmetric 6×6 (an articulated inertia, as ABA transforms): X* A X⁻¹.
        let reference = xinv.transpose() * a * xinv;
        prop_assert!((act_inertia_matrix(&x, &a) - reference).amax() < 100.0 * TOL);
        // Momentum is covariant: (X I)(X v) = X* (I v).
        let h1 = x.act_inertia(&i).mul_motion(&x.act_motion(&v)).to_vector6();
        let h2 = x.act_force(&i.mul_motion(&v)).to_vector6();
        prop_assert!(d6(&h1, &h2) < 10.0 * TOL);
    }

    #[test]
    fn inertia_sum_is_matrix_sum(i1 in inertia(), i2 in inertia(), x in se3()) {
        // Two bodies in one frame (the second moved by x, so the CoMs differ).
        let i2 = x.act_inertia(&i2);
        let sum = (i1 + i2).to_matrix();
        prop_assert!((sum - (i1.to_matrix() + i2.to_matrix())).amax() < 10.0 * TOL);
        let mut acc = i1;
        acc += i2;
        prop_assert!((acc.to_matrix() - sum).amax() == 0.0);
        prop_assert!(((i1 + Inertia::zero()).to_matrix() - i1.to_matrix()).amax() < TOL);
    }

    /// The origin form used by CRBA transforms and multiplies like the CoM form.
    #[test]
    fn origin_form_inertia_agrees_with_the_com_form(x in se3(), i in inertia(), v in motion()) {
        let a = InertiaOrigin::from(&x.act_inertia(&i));
        let b = InertiaOrigin::from(&i).act(&x);
        prop_assert!((a.mass - b.mass).abs() < 1e-12);
        prop_assert!((a.first_moment - b.first_moment).amax() < 1e-10);
        prop_assert!((a.inertia_origin - b.inertia_origin).amax() < 1e-9 * (1.0 + a.inertia_origin.amax()));
        let f1 = i.mul_motion(&v);
        let f2 = InertiaOrigin::from(&i).mul_motion(&v);
        prop_assert!((f1 - f2).amax() < 1e-10 * (1.0 + f1.amax()));
    }

    #[test]
    fn exp6_and_log6_are_inverse(w in rotvec(), lin in vec3(2.0), x in se3()) {
        let m = Motion::new(lin, w);
        let back = log6(&exp6(&m));
        // Relative to the twist's size: the small-angle branches must keep full accuracy.
        prop_assert!(d6(&back.to_vector6(), &m.to_vector6()) < 10.0 * TOL * m.amax().max(1e-12) + 1e-15,
            "log6(exp6(m)) = {back:?} for {m:?}");
        prop_assert!(exp6(&log6(&x)).distance_amax(&x) < 10.0 * TOL);
        // exp6 is the matrix exponential of the twist.
        prop_assert!(exp6(&m).distance_amax(&expm_twist(&m)) < 10.0 * TOL);
    }

    #[test]
    fn exp3_is_a_rotation(w in rotvec()) {
        let r = exp3(&w);
        prop_assert!((r.transpose() * r - Matrix3::identity()).amax() < TOL);
        prop_assert!((r.determinant() - 1.0).abs() < TOL);
        // It rotates about w, and log3 gives w back (relative accuracy on tiny angles too).
        prop_assert!((r * w - w).amax() < TOL * w.norm().max(1e-300));
        prop_assert!((log3(&r) - w).amax() < TOL * w.norm().max(1e-300) + 1e-300, "log3(exp3({w})) = {}", log3(&r));
        prop_assert!((r - expm_twist(&Motion::new(Vector3::zeros(), w)).rot).amax() < TOL);
    }
}

/// Regression: `log3` went through `UnitQuaternion::from_matrix`, an iteration that stops when
/// its step is below ε in absolute terms, so the rotation vector of a small rotation came back
/// with an absolute error of ~ε rad: relative error 2e-7 at 1e-9 rad (`difference` of two close
/// configurations inherited it). The closed form keeps ~ε relative at every angle.
#[test]
fn log3_small_angle_precision_regression() {
    for e in -15..=0 {
        let w = Vector3::new(0.3, -0.5, 0.8).normalize() * 10f64.powi(e);
        let back = log3(&exp3(&w));
        let rel = (back - w).amax() / w.norm();
        assert!(rel < 1e-14, "angle 1e{e}: relative error {rel:e}");
    }
    // And the neighbourhood of π (the other branch of the closed form): absolute accuracy.
    let w = Vector3::new(0.0, 0.0, std::f64::consts::PI - 1e-9);
    assert!((log3(&exp3(&w)) - w).amax() < 1e-8);
    let w = Vector3::new(0.6, 0.0, -0.8) * 3.0;
    assert!((log3(&exp3(&w)) - w).amax() < TOL);
}
