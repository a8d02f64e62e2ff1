//! Shared helpers of the integration tests: seeded random trees built with `ModelBuilder`,
//! random configurations and velocities, and small numerical utilities.
#![allow(dead_code)]

use nalgebra::{DMatrix, Matrix3, Quaternion, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rcf_dynamics::*;

/// A seeded, platform-independent generator.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Uniform in `[lo, hi)`.
pub fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.gen::<f64>()
}

/// Uniform in the cube `[-s, s]³`.
pub fn random_vec3(rng: &mut ChaCha8Rng, s: f64) -> Vector3<f64> {
    Vector3::new(uniform(rng, -s, s), uniform(rng, -s, s), uniform(rng, -s, s))
}

/// A uniformly distributed unit vector (normalised Gaussian, by rejection from the cube).
pub fn random_unit_vector(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = random_vec3(rng, 1.0);
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

/// A uniformly distributed rotation (Shoemake).
pub fn random_rotation(rng: &mut ChaCha8Rng) -> Matrix3<f64> {
    let (u1, u2, u3): (f64, f64, f64) = (rng.gen(), rng.gen(), rng.gen());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let q = Quaternion::new(b * (tau * u3).cos(), a * (tau * u2).sin(), a * (tau * u2).cos(), b * (tau * u3).sin());
    UnitQuaternion::from_quaternion(q).to_rotation_matrix().into_inner()
}

/// A random rigid transform: uniform rotation, translation in `[-s, s]³`.
pub fn random_se3(rng: &mut ChaCha8Rng, s: f64) -> Se3 {
    Se3::new(random_rotation(rng), random_vec3(rng, s))
}

/// A random physically consistent spatial inertia: mass in [0.1, 5] kg, CoM within 0.1 m, and
/// principal moments built from positive second moments σ (I_x = m(σ_y + σ_z), ...), which makes
/// them satisfy the triangle inequality strictly, rotated by a random rotation.
pub fn random_inertia(rng: &mut ChaCha8Rng) -> Inertia {
    let m = uniform(rng, 0.1, 5.0);
    let s = Vector3::new(uniform(rng, 1e-3, 2e-2), uniform(rng, 1e-3, 2e-2), uniform(rng, 1e-3, 2e-2));
    let d = Matrix3::from_diagonal(&Vector3::new(m * (s.y + s.z), m * (s.x + s.z), m * (s.x + s.y)));
    let r = random_rotation(rng);
    let i = r * d * r.transpose();
    Inertia::new(m, random_vec3(rng, 0.1), (i + i.transpose()) * 0.5)
}

/// A random tree and what the tests need to know about it.
pub struct RandomTree {
    /// The model. Joint `i` is named `j{i}`; it carries one operational frame `f{i}` at a random
    /// placement on its body.
    pub model: Model,
    /// Frame id of `f{i}` for each joint `i`.
    pub frames: Vec<FrameId>,
}

/// A random tree of `n_dof` one-DoF joints (revolute or prismatic, random unit axes, random
/// placements with translations within ±0.3 m, random inertias). Topology: each new joint picks a
/// random earlier joint or the root as its parent (the root is the world for a fixed base, so a
/// fixed-base tree may be a forest; the free-flyer for a floating one). The builder wants subtrees
/// as contiguous ranges, so the joints are renumbered depth-first before they are added. Half of
/// the fixed-base trees also get a random mass welded to the world.
pub fn random_tree(rng: &mut ChaCha8Rng, n_dof: usize, floating: bool, gravity: Vector3<f64>) -> RandomTree {
    random_tree_with(rng, n_dof, floating, gravity, 0.4)
}

/// [`random_tree`] with a chosen probability that a joint is prismatic (0 for revolute only).
pub fn random_tree_with(
    rng: &mut ChaCha8Rng,
    n_dof: usize,
    floating: bool,
    gravity: Vector3<f64>,
    p_prismatic: f64,
) -> RandomTree {
    // Topology in generation order: parent[k] = None (root) or an earlier k.
    let parent: Vec<Option<usize>> =
        (0..n_dof).map(|k| if rng.gen_range(0..=k) == k { None } else { Some(rng.gen_range(0..k)) }).collect();
    // Depth-first renumbering.
    let mut order = Vec::with_capacity(n_dof);
    let mut stack: Vec<usize> = (0..n_dof).filter(|&k| parent[k].is_none()).rev().collect();
    while let Some(k) = stack.pop() {
        order.push(k);
        for c in (0..n_dof).rev().filter(|&c| parent[c] == Some(k)) {
            stack.push(c);
        }
    }
    let mut new_index = vec![0; n_dof];
    for (new, &old) in order.iter().enumerate() {
        new_index[old] = new;
    }
    let mut b = ModelBuilder::new("random_tree");
    b.gravity(gravity);
    let offset = usize::from(floating);
    if floating {
        let ff = b
            .add_joint(
                "root_joint",
                None,
                JointType::FreeFlyer,
                random_se3(rng, 0.3),
                JointLimits::unbounded(),
                random_inertia(rng),
            )
            .unwrap();
        assert_eq!(ff, 0);
    }
    for (new, &old) in order.iter().enumerate() {
        let p = match parent[old] {
            Some(po) => Some(new_index[po] + offset),
            None if floating => Some(0),
            None => None,
        };
        let axis = random_unit_vector(rng);
        let jt =
            if rng.gen::<f64>() < p_prismatic { JointType::Prismatic { axis } } else { JointType::Revolute { axis } };
        let id = b
            .add_joint(
                &format!("j{}", new + offset),
                p,
                jt,
                random_se3(rng, 0.3),
                JointLimits::unbounded(),
                random_inertia(rng),
            )
            .unwrap();
        assert_eq!(id, new + offset);
    }
    if !floating && rng.gen_bool(0.5) {
        // Mass welded to the world (a URDF's fixed root link): counts in the total mass and the
        // centre of mass, not in the dynamics.
        b.add_inertia(None, random_inertia(rng));
    }
    let n = n_dof + offset;
    let frames =
        (0..n).map(|i| b.add_frame(&format!("f{i}"), Some(i), random_se3(rng, 0.3), FrameKind::Operational)).collect();
    RandomTree { model: b.build().expect("random trees are valid"), frames }
}

/// A random configuration (free-flyer uniform in [-1, 1]³ with a uniform orientation; one-DoF
/// joints within ±π rad or ±1 m).
pub fn random_q(model: &Model, rng: &mut ChaCha8Rng) -> Vec<f64> {
    random_configuration(model, &mut || rng.gen::<f64>())
}

/// A random vector of length `n` with entries in `[-s, s]`.
pub fn random_vec(rng: &mut ChaCha8Rng, n: usize, s: f64) -> Vec<f64> {
    (0..n).map(|_| uniform(rng, -s, s)).collect()
}

/// `integrate(q, v · t)` into a new vector.
pub fn integrate_scaled(model: &Model, q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    let vt: Vec<f64> = v.iter().map(|x| x * t).collect();
    let mut out = vec![0.0; model.nq];
    integrate(model, q, &vt, &mut out).unwrap();
    out
}

/// Largest absolute entry of a slice.
pub fn amax(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Largest absolute entry of `a - b`.
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// The 6 × nv Jacobian of a frame, freshly computed at `q`.
pub fn frame_jacobian_at(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    rf: ReferenceFrame,
) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(6, model.nv);
    compute_joint_jacobians(model, data, q).unwrap();
    frame_jacobian(model, data, frame, rf, &mut j).unwrap();
    j
}

/// Tracks the worst value of a named error figure and prints it at the end of a test.
pub struct Worst {
    name: &'static str,
    value: f64,
}

impl Worst {
    pub fn new(name: &'static str) -> Self {
        Self { name, value: 0.0 }
    }
    /// Records `err` and asserts `err <= tol`.
    pub fn check(&mut self, err: f64, tol: f64, context: &str) {
        assert!(err <= tol, "{}: error {err:e} above tolerance {tol:e} ({context})", self.name);
        self.value = self.value.max(err);
    }
    pub fn value(&self) -> f64 {
        self.value
    }
}

impl Drop for Worst {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            eprintln!("worst {}: {:.3e}", self.name, self.value);
        }
    }
}
