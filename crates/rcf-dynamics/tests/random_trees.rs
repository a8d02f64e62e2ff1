//! The algorithms checked against each other, and against finite differences, on random trees
//! (Pinocchio's and spatial_v2's habit). Each property runs on `SEEDS` seeded trees of 1–10
//! one-DoF joints (revolute or prismatic, random axes), half of them on a free-flyer root and half
//! fixed to the world (possibly a forest). See `common::random_tree`.
//!
//! Scales: masses 0.1–5 kg, lever arms up to a few metres (chains of 0.3 m offsets), velocities
//! and accelerations within ±1 (±2 for accelerations), so every quantity compared is O(1)–O(100).
//! Errors are measured against `max(1, |reference|)` ("scaled error"); each tolerance is stated
//! beside its check with the reason for it, and the worst measured error is printed.

mod common;

use common::*;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, Vector3};
use rand::Rng;
use rcf_dynamics::*;

const SEEDS: u64 = 100;
const G: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// The random tree of one seed: even seeds float, odd seeds are fixed to the world.
fn tree(seed: u64) -> (RandomTree, rand_chacha::ChaCha8Rng) {
    let mut r = rng(seed);
    let n = r.gen_range(1..=10);
    let t = random_tree(&mut r, n, seed % 2 == 0, G);
    (t, r)
}

/// The tree of `seed` with its random state: a configuration `q` and velocities `v` within ±1
/// (drawn in that order from the tree's generator, which goes on for the test's other draws).
fn tree_state(seed: u64) -> (RandomTree, rand_chacha::ChaCha8Rng, Vec<f64>, Vec<f64>) {
    let (t, mut r) = tree(seed);
    let q = random_q(&t.model, &mut r);
    let v = random_vec(&mut r, t.model.nv, 1.0);
    (t, r, q, v)
}

fn scaled(err: f64, reference: f64) -> f64 {
    err / reference.max(1.0)
}

fn vee_skew_part(a: &Matrix3<f64>) -> Vector3<f64> {
    let s = (a - a.transpose()) * 0.5;
    Vector3::new(s[(2, 1)], s[(0, 2)], s[(1, 0)])
}

#[test]
fn crba_columns_equal_rnea_differences_and_mass_matrix_is_spd() {
    let mut worst = Worst::new("CRBA vs RNEA columns (scaled)");
    let mut worst_cond = 0.0f64;
    for seed in 0..SEEDS {
        let (t, mut r) = tree(seed);
        let m = &t.model;
        let mut d = Data::new(m);
        let q = random_q(m, &mut r);
        let zero = vec![0.0; m.nv];
        let g = rnea(m, &mut d, &q, &zero, &zero).unwrap().clone();
        let mm = crba(m, &mut d, &q).unwrap().clone();
        // Symmetric by construction (both halves are written from one number): exact.
        assert_eq!((&mm - mm.transpose()).amax(), 0.0, "seed {seed}: M not symmetric");
        for k in 0..m.nv {
            let mut ek = zero.clone();
            ek[k] = 1.0;
            let col = rnea(m, &mut d, &q, &zero, &ek).unwrap() - &g;
            // Both sides sum O(nv) products of O(1–100) numbers in f64, and the RNEA column is a
            // difference against g (|g| up to ~1e3 N·m for 8 bodies at a few metres), so the
            // expected error is ~1e-13 of max(|M|, |g|); 1e-11 leaves room for cancellation.
            let scale = mm.amax().max(g.amax());
            let err = (col - mm.column(k)).amax();
            worst.check(scaled(err, scale), 1e-11, &format!("seed {seed}, column {k}"));
        }
        // Positive definite: every body has a positive-definite inertia and every joint moves
        // one, so M is SPD; Cholesky must succeed and the smallest eigenvalue be positive.
        assert!(mm.clone().cholesky().is_some(), "seed {seed}: M not positive definite");
        let eig = mm.clone().symmetric_eigen().eigenvalues;
        assert!(eig.min() > 0.0, "seed {seed}: eigenvalues {eig}");
        worst_cond = worst_cond.max(eig.max() / eig.min());
    }
    eprintln!("largest condition number of M over the trees: {worst_cond:.3e}");
}

#[test]
fn crba_in_the_root_frame_equals_crba_in_the_local_frames() {
    // The two conventions sum the same products in a different order (composites in the root
    // frame vs carried joint by joint): equal to rounding, ~1e-15 of |M|; 1e-12 leaves room.
    let mut worst = Worst::new("crba vs crba_local (scaled)");
    for seed in 0..SEEDS {
        let (t, mut r) = tree(seed);
        let m = &t.model;
        let mut d = Data::new(m);
        let q = random_q(m, &mut r);
        let root = crba(m, &mut d, &q).unwrap().clone();
        let local = crba_local(m, &mut d, &q).unwrap().clone();
        assert_eq!((&local - local.transpose()).amax(), 0.0, "seed {seed}: crba_local not symmetric");
        worst.check(scaled((&root - &local).amax(), local.amax()), 1e-12, &format!("seed {seed}"));
    }
}

#[test]
fn aba_inverts_rnea() {
    let mut worst_a = Worst::new("ABA(RNEA(a)) - a, relative to cond(M)·|a|");
    let mut worst_abs = 0.0f64;
    let mut worst_tau = Worst::new("RNEA(ABA(tau)) - tau (scaled)");
    for seed in 0..SEEDS {
        let (t, mut r, q, v) = tree_state(seed);
        let m = &t.model;
        let mut d = Data::new(m);
        let a = random_vec(&mut r, m.nv, 2.0);
        let tau = rnea(m, &mut d, &q, &v, &a).unwrap().clone();
        let a2 = aba(m, &mut d, &q, &v, tau.as_slice(), None).unwrap().clone();
        let eig = crba(m, &mut d, &q).unwrap().clone().symmetric_eigen().eigenvalues;
        let cond = eig.max() / eig.min();
        // Solving M a = τ − nle loses up to cond(M)·ε relative; the recursions add a few ε per
        // body. 1e-13·cond(M) (≈ 500 ε · cond) bounds it with a margin for the longest chains.
        let err = max_diff(a2.as_slice(), &a);
        worst_abs = worst_abs.max(err);
        worst_a.check(err / (cond * amax(&a).max(1.0)), 1e-13, &format!("seed {seed}, cond {cond:e}"));
        // The other way round is a forward computation: τ is reproduced to rounding of the
        // recursion (a few ε of |τ|, which is up to ~1e3).
        let tau_r = random_vec(&mut r, m.nv, 10.0);
        let a3 = aba(m, &mut d, &q, &v, &tau_r, None).unwrap().clone();
        let tau3 = rnea(m, &mut d, &q, &v, a3.as_slice()).unwrap().clone();
        let err = max_diff(tau3.as_slice(), &tau_r);
        worst_tau.check(scaled(err, amax(&tau_r)), 1e-11, &format!("seed {seed}"));
    }
    eprintln!("worst |ABA(RNEA(a)) - a| (absolute): {worst_abs:.3e}");
}

#[test]
fn aba_with_external_forces_equals_mass_matrix_solve() {
    let mut worst = Worst::new("ABA(fext) vs M⁻¹(τ + Σ Jᵀf − nle), relative to cond(M)");
    for seed in 0..SEEDS {
        let (t, mut r, q, v) = tree_state(seed);
        let m = &t.model;
        let mut d = Data::new(m);
        let tau = random_vec(&mut r, m.nv, 10.0);
        forward_kinematics(m, &mut d, &q).unwrap();
        update_frame_placements(m, &mut d).unwrap();
        // Forces of up to 20 N at random world points near one to three random bodies.
        let mut fext = vec![Force::zero(); m.njoints()];
        let mut gen_force = DVector::from_column_slice(&tau);
        for _ in 0..r.gen_range(1..=3) {
            let body = r.gen_range(0..m.njoints());
            let f = random_vec3(&mut r, 20.0);
            let p = d.world_x_frame[t.frames[body]].trans + random_vec3(&mut r, 0.3);
            fext[body] += world_force_to_local(&d, body, &f, &p);
            // Reference: the world-frame (Plücker, about the origin) Jacobian of a frame on that
            // body, transposed, times the wrench [f; p × f].
            let j = frame_jacobian_at(m, &mut d, &q, t.frames[body], ReferenceFrame::World);
            let w = nalgebra::Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0);
            let pxf = p.cross(&f);
            let w = w + nalgebra::Vector6::new(0.0, 0.0, 0.0, pxf.x, pxf.y, pxf.z);
            gen_force += j.transpose() * w;
        }
        let nle = nonlinear_effects(m, &mut d, &q, &v).unwrap().clone();
        let mm = crba(m, &mut d, &q).unwrap().clone();
        let eig = mm.clone().symmetric_eigen().eigenvalues;
        let cond = eig.max() / eig.min();
        let a_ref = mm.cholesky().unwrap().solve(&(gen_force - nle));
        let a = aba(m, &mut d, &q, &v, &tau, Some(&fext)).unwrap().clone();
        // Two different solves of the same system: each accurate to ~cond(M)·ε relative.
        let err = (a - &a_ref).amax();
        worst.check(err / (cond * a_ref.amax().max(1.0)), 1e-13, &format!("seed {seed}, cond {cond:e}"));
    }
}

#[test]
fn nonlinear_effects_and_gravity_are_rnea_special_cases() {
    let mut worst = Worst::new("nle / g vs RNEA (scaled)");
    for seed in 0..SEEDS {
        let (t, _, q, v) = tree_state(seed);
        let m = &t.model;
        let mut d = Data::new(m);
        let zero = vec![0.0; m.nv];
        let nle = nonlinear_effects(m, &mut d, &q, &v).unwrap().clone();
        let tau = rnea(m, &mut d, &q, &v, &zero).unwrap().clone();
        // The same recursion with a zero acceleration: identical to a few ε (in fact bit-equal).
        worst.check(scaled((&nle - &tau).amax(), tau.amax()), 1e-15, &format!("seed {seed}: nle"));
        let g = generalized_gravity(m, &mut d, &q).unwrap().clone();
        let tau = rnea(m, &mut d, &q, &zero, &zero).unwrap().clone();
        worst.check(scaled((&g - &tau).amax(), tau.amax()), 1e-15, &format!("seed {seed}: g"));
        // And gravity really is in there: with v = 0, nle = g.
        let nle0 = nonlinear_effects(m, &mut d, &q, &zero).unwrap().clone();
        worst.check(scaled((&nle0 - &g).amax(), g.amax()), 1e-15, &format!("seed {seed}: nle(v = 0)"));
    }
}

#[test]
fn rnea_at_last_state_equals_rnea_bit_for_bit() {
    for seed in 0..SEEDS {
        let (t, mut r, q, v) = tree_state(seed);
        let m = &t.model;
        let mut d = Data::new(m);
        let (a1, a2) = (random_vec(&mut r, m.nv, 2.0), random_vec(&mut r, m.nv, 2.0));
        let expected = rnea(m, &mut d, &q, &v, &a2).unwrap().clone();
        // After an rnea, an nle and an nle at placements at (q, v), and with a Jacobian call in
        // between (it leaves the velocity terms alone): the same bits, signed zeros included.
        let mut bits = Vec::new();
        rnea(m, &mut d, &q, &v, &a1).unwrap();
        bits.push(rnea_at_last_state(m, &mut d, &a2).unwrap().map(f64::to_bits));
        nonlinear_effects(m, &mut d, &q, &v).unwrap();
        compute_joint_jacobians_at_placements(m, &mut d).unwrap();
        bits.push(rnea_at_last_state(m, &mut d, &a2).unwrap().map(f64::to_bits));
        crba(m, &mut d, &q).unwrap();
        nonlinear_effects_at_placements(m, &mut d, &v).unwrap();
        bits.push(rnea_at_last_state(m, &mut d, &a2).unwrap().map(f64::to_bits));
        for (k, b) in bits.iter().enumerate() {
            assert_eq!(b, &expected.map(f64::to_bits), "seed {seed}, case {k}");
        }
    }
}

#[test]
fn frame_jacobians_equal_frame_velocities_and_finite_differences() {
    let mut worst_jv = Worst::new("J v vs frame_velocity, three frames (scaled)");
    let mut worst_fd = Worst::new("LocalWorldAligned J columns vs central differences (scaled)");
    let mut worst_vfd = Worst::new("J v vs central difference along q(t) = q ⊕ v t (scaled)");
    // Central differences with h = 1e-5: truncation h²/6·|p'''| ≲ 1e-10 for the O(1–10) third
    // derivatives here, rounding ε·|p|/h ≲ 1e-10; 1e-8 is a ≥ 100× margin over both.
    let h = 1e-5;
    let fd_tol = 1e-8;
    for seed in 0..SEEDS {
        let (t, _, q, v) = tree_state(seed);
        let m = &t.model;
        let mut d = Data::new(m);
        forward_kinematics_vel(m, &mut d, &q, &v).unwrap();
        let vel: Vec<[Motion; 3]> = t
            .frames
            .iter()
            .map(|&f| {
                [ReferenceFrame::Local, ReferenceFrame::World, ReferenceFrame::LocalWorldAligned]
                    .map(|rf| frame_velocity(m, &d, f, rf).unwrap())
            })
            .collect();
        let vv = DVector::from_column_slice(&v);
        for (k, &f) in t.frames.iter().enumerate() {
            for (ri, rf) in [ReferenceFrame::Local, ReferenceFrame::World, ReferenceFrame::LocalWorldAligned]
                .into_iter()
                .enumerate()
            {
                let j = frame_jacobian_at(m, &mut d, &q, f, rf);
                let jv = &j * &vv;
                let reference = vel[k][ri].to_vector6();
                // Two evaluations of the same linear map in different orders: rounding only,
                // a few ε of the O(10) entries.
                let err = (jv - DVector::from_column_slice(reference.as_slice())).amax();
                worst_jv.check(scaled(err, reference.amax()), 1e-13, &format!("seed {seed}, frame {k}, {rf:?}"));
            }
            let jl = frame_jacobian_at(m, &mut d, &q, f, ReferenceFrame::LocalWorldAligned);
            let placement_at = |d: &mut Data, qq: &[f64]| {
                forward_kinematics(m, d, qq).unwrap();
                frame_placement(m, d, f).unwrap()
            };
            // Column by column: the origin's world velocity and the world angular velocity of
            // the frame produced by a unit rate of coordinate c.
            for c in 0..m.nv {
                let mut e = vec![0.0; m.nv];
                e[c] = 1.0;
                let xp = placement_at(&mut d, &integrate_scaled(m, &q, &e, h));
                let xm = placement_at(&mut d, &integrate_scaled(m, &q, &e, -h));
                let lin = (xp.trans - xm.trans) / (2.0 * h);
                let ang = vee_skew_part(&(xp.rot * xm.rot.transpose())) / (2.0 * h);
                let col = jl.column(c);
                let err = (0..3).map(|i| (col[i] - lin[i]).abs().max((col[i + 3] - ang[i]).abs())).fold(0.0, f64::max);
                worst_fd.check(scaled(err, col.amax()), fd_tol, &format!("seed {seed}, frame {k}, column {c}"));
            }
            // Along a general velocity, through `integrate` with a scaled v.
            let xp = placement_at(&mut d, &integrate_scaled(m, &q, &v, h));
            let xm = placement_at(&mut d, &integrate_scaled(m, &q, &v, -h));
            let lin = (xp.trans - xm.trans) / (2.0 * h);
            let ang = vee_skew_part(&(xp.rot * xm.rot.transpose())) / (2.0 * h);
            let jv = &jl * &vv;
            let err = (0..3).map(|i| (jv[i] - lin[i]).abs().max((jv[i + 3] - ang[i]).abs())).fold(0.0, f64::max);
            worst_vfd.check(scaled(err, jv.amax()), fd_tol, &format!("seed {seed}, frame {k}"));
        }
    }
}

#[test]
fn jacobian_drift_equals_derivative_of_jacobian_times_velocity() {
    let mut worst_fd = Worst::new("frame_jacobian_drift (LWA) vs d/dt (J v) (scaled)");
    let mut worst_spatial = Worst::new("frame_acceleration(a = 0).unwrap() World/Local vs d/dt (J v) (scaled)");
    let mut worst_cl = Worst::new("classical acceleration(a = 0) vs drift (scaled)");
    // As for the Jacobians: h = 1e-5 central differences, truncation and rounding ≲ 1e-10 on
    // quantities whose derivatives are O(10); 1e-8 is the margin.
    let h = 1e-5;
    for seed in 0..SEEDS {
        let (t, _, q, v) = tree_state(seed);
        let m = &t.model;
        let mut d = Data::new(m);
        let vv = DVector::from_column_slice(&v);
        let zero = vec![0.0; m.nv];
        let qp = integrate_scaled(m, &q, &v, h);
        let qm = integrate_scaled(m, &q, &v, -h);
        for (k, &f) in t.frames.iter().enumerate() {
            let ctx = format!("seed {seed}, frame {k}");
            let rate = |d: &mut Data, rf| {
                let jp = frame_jacobian_at(m, d, &qp, f, rf);
                let jm = frame_jacobian_at(m, d, &qm, f, rf);
                (jp * &vv - jm * &vv) / (2.0 * h)
            };
            let fd_lwa = rate(&mut d, ReferenceFrame::LocalWorldAligned);
            let fd_world = rate(&mut d, ReferenceFrame::World);
            let fd_local = rate(&mut d, ReferenceFrame::Local);
            forward_kinematics_vel(m, &mut d, &q, &v).unwrap();
            let drift = frame_jacobian_drift(m, &d, f, ReferenceFrame::LocalWorldAligned).unwrap().to_vector6();
            let err = (0..6).map(|i| (drift[i] - fd_lwa[i]).abs()).fold(0.0, f64::max);
            worst_fd.check(scaled(err, drift.amax()), 1e-8, &ctx);
            // The Local drift is the same classical acceleration in the frame's axes.
            let rot = frame_placement(m, &d, f).unwrap().rot;
            let dl = frame_jacobian_drift(m, &d, f, ReferenceFrame::Local).unwrap();
            let err = (rot * dl.lin - Vector3::new(drift[0], drift[1], drift[2]))
                .amax()
                .max((rot * dl.ang - Vector3::new(drift[3], drift[4], drift[5])).amax());
            worst_cl.check(scaled(err, drift.amax()), 1e-13, &format!("{ctx}: Local drift"));
            // With q̈ = 0 the classical acceleration from forward_kinematics_acc is the drift
            // (two recursions for the same sum: rounding only).
            forward_kinematics_acc(m, &mut d, &q, &v, &zero).unwrap();
            let cl = frame_classical_acceleration(m, &d, f, ReferenceFrame::LocalWorldAligned).unwrap().to_vector6();
            worst_cl.check(scaled((cl - drift).amax(), drift.amax()), 1e-13, &ctx);
            // The spatial acceleration is the rate of the twist in World (Plücker) and in Local
            // coordinates (for a body frame, the derivative of its body twist).
            for (rf, fd) in [(ReferenceFrame::World, &fd_world), (ReferenceFrame::Local, &fd_local)] {
                let a = frame_acceleration(m, &d, f, rf).unwrap().to_vector6();
                let err = (0..6).map(|i| (a[i] - fd[i]).abs()).fold(0.0, f64::max);
                worst_spatial.check(scaled(err, a.amax()), 1e-8, &format!("{ctx}: {rf:?}"));
            }
        }
    }
}

/// `exp` of the 4×4 twist matrix (nalgebra's Padé approximant): an SE(3) exponential that does
/// not share code with `spatial::exp6`.
fn expm_twist(lin: Vector3<f64>, ang: Vector3<f64>) -> Se3 {
    let mut t = Matrix4::zeros();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(&rcf_dynamics::spatial::skew(&ang));
    t.fixed_view_mut::<3, 1>(0, 3).copy_from(&lin);
    let e = t.exp();
    Se3::new(e.fixed_view::<3, 3>(0, 0).into_owned(), e.fixed_view::<3, 1>(0, 3).into_owned())
}

fn base_pose(q: &[f64]) -> Se3 {
    rcf_dynamics::config::free_flyer_pose(&q[..7])
}

#[test]
fn integrate_and_difference_are_inverse_and_match_the_se3_exponential() {
    let mut worst_inv = Worst::new("difference(q, integrate(q, v)) - v");
    let mut worst_small = Worst::new("same, v scaled to 1e-6, relative");
    let mut worst_back = Worst::new("integrate(q0, difference(q0, q1)) vs q1 (poses)");
    let mut worst_exp = Worst::new("integrate(base twist) vs q ∘ expm");
    for seed in 0..SEEDS {
        let (t, mut r) = tree(seed);
        let m = &t.model;
        let q = random_q(m, &mut r);
        // |ω| ≤ √3 < π, inside the domain where log6 inverts exp6.
        let v = random_vec(&mut r, m.nv, 1.0);
        let q1 = integrate_scaled(m, &q, &v, 1.0);
        let mut back = vec![0.0; m.nv];
        difference(m, &q, &q1, &mut back).unwrap();
        // exp/log of O(1) twists: a few ε of the O(1) entries (log3 goes through a quaternion
        // and acos/atan2, good to ~1e-15).
        worst_inv.check(max_diff(&back, &v), 1e-13, &format!("seed {seed}"));
        // Small steps (a simulator's v·dt) take the Taylor branches. q is stored in absolute
        // coordinates (positions and quaternion entries O(1), each rounded to ε), so the step
        // comes back with relative accuracy ~ε·|q|/|v dt| ≈ 1e-10–1e-9 (measured 1.4e-9).
        let vs: Vec<f64> = v.iter().map(|x| x * 1e-6).collect();
        let q2 = integrate_scaled(m, &q, &vs, 1.0);
        difference(m, &q, &q2, &mut back).unwrap();
        worst_small.check(max_diff(&back, &vs) / 1e-6, 1e-8, &format!("seed {seed}"));
        // The other way round, for a random target (any rotation angle ≤ π).
        let qt = random_q(m, &mut r);
        difference(m, &q, &qt, &mut back).unwrap();
        let q3 = integrate_scaled(m, &q, &back, 1.0);
        if m.has_floating_base() {
            worst_back.check(base_pose(&q3).distance_amax(&base_pose(&qt)), 1e-12, &format!("seed {seed}"));
            worst_back.check(max_diff(&q3[7..], &qt[7..]), 1e-12, &format!("seed {seed}"));
            // A pure base twist moves the base by the SE(3) exponential of the local twist,
            // applied on the right, and leaves the joints alone.
            let mut vb = vec![0.0; m.nv];
            vb[..6].copy_from_slice(&random_vec(&mut r, 6, 2.0));
            let qb = integrate_scaled(m, &q, &vb, 1.0);
            let expected = base_pose(&q)
                .compose(&expm_twist(Vector3::new(vb[0], vb[1], vb[2]), Vector3::new(vb[3], vb[4], vb[5])));
            // Padé vs closed form on O(1) numbers: ~1e-15.
            worst_exp.check(base_pose(&qb).distance_amax(&expected), 1e-13, &format!("seed {seed}"));
            assert_eq!(&qb[7..], &q[7..]);
            let nq: f64 = qb[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((nq - 1.0).abs() < 1e-14, "seed {seed}: quaternion norm {nq}");
        } else {
            worst_back.check(max_diff(&q3, &qt), 1e-12, &format!("seed {seed}"));
        }
    }
}

#[test]
fn com_jacobian_equals_finite_differences_of_center_of_mass() {
    let mut worst_fd = Worst::new("J_com columns vs central differences (scaled)");
    let mut worst_p = Worst::new("J_com v vs linear momentum / mass (scaled)");
    let h = 1e-5; // as for the frame Jacobians: truncation and rounding ≲ 1e-10, tolerance 1e-8
    for seed in 0..SEEDS {
        let (t, mut r) = tree(seed);
        let m = &t.model;
        let mut d = Data::new(m);
        let q = random_q(m, &mut r);
        jacobian_center_of_mass(m, &mut d, &q).unwrap();
        let jc = d.jacobian_com.clone();
        for c in 0..m.nv {
            let mut e = vec![0.0; m.nv];
            e[c] = 1.0;
            let cp = center_of_mass(m, &mut d, &integrate_scaled(m, &q, &e, h)).unwrap();
            let cm = center_of_mass(m, &mut d, &integrate_scaled(m, &q, &e, -h)).unwrap();
            let fd = (cp - cm) / (2.0 * h);
            let err = (0..3).map(|i| (jc[(i, c)] - fd[i]).abs()).fold(0.0, f64::max);
            worst_fd.check(scaled(err, fd.amax()), 1e-8, &format!("seed {seed}, column {c}"));
        }
        // ċ = p / m: the CoM velocity is the linear momentum over the total mass.
        let v = random_vec(&mut r, m.nv, 1.0);
        forward_kinematics_vel(m, &mut d, &q, &v).unwrap();
        let p = spatial_momentum_world(m, &d).lin / m.total_mass();
        let cdot = &jc * DVector::from_column_slice(&v);
        let err = (0..3).map(|i| (cdot[i] - p[i]).abs()).fold(0.0, f64::max);
        worst_p.check(scaled(err, p.amax()), 1e-13, &format!("seed {seed}"));
    }
}

#[test]
fn generalized_gravity_is_the_gradient_of_potential_energy() {
    let mut worst = Worst::new("g vs central differences of potential_energy (scaled)");
    // h = 1e-5: truncation h²/6·|U‴| and rounding ε·|U|/h, with U‴, U ~ |g| × (lever arm)^±1,
    // are both ≲ 1e-10 of |g|; 1e-8 relative to max(1, |g|) is a 100× margin.
    let h = 1e-5;
    for seed in 0..SEEDS {
        let (t, mut r) = tree(seed);
        let m = &t.model;
        let mut d = Data::new(m);
        let q = random_q(m, &mut r);
        let g = generalized_gravity(m, &mut d, &q).unwrap().clone();
        let mut energy = |qq: &[f64]| {
            forward_kinematics(m, &mut d, qq).unwrap();
            potential_energy(m, &d)
        };
        for c in 0..m.nv {
            let mut e = vec![0.0; m.nv];
            e[c] = 1.0;
            let fd = (energy(&integrate_scaled(m, &q, &e, h)) - energy(&integrate_scaled(m, &q, &e, -h))) / (2.0 * h);
            worst.check(scaled((fd - g[c]).abs(), g.amax()), 1e-8, &format!("seed {seed}, coordinate {c}"));
        }
    }
}

#[test]
fn kinetic_energy_is_half_v_m_v() {
    let mut worst = Worst::new("kinetic_energy vs ½ vᵀ M v (relative)");
    for seed in 0..SEEDS {
        let (t, _, q, v) = tree_state(seed);
        let m = &t.model;
        let mut d = Data::new(m);
        let mm: DMatrix<f64> = crba(m, &mut d, &q).unwrap().clone();
        let vv = DVector::from_column_slice(&v);
        let reference = 0.5 * vv.dot(&(&mm * &vv));
        forward_kinematics_vel(m, &mut d, &q, &v).unwrap();
        let ke = kinetic_energy(m, &d);
        // A sum of positive O(1–100) terms both ways: relative rounding of a few ε.
        worst.check((ke - reference).abs() / reference, 1e-13, &format!("seed {seed}"));
    }
}
