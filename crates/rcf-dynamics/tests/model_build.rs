//! Model building: `Model::supports` against the parent links, the depth-first check, and
//! linear-time building of long chains and wide stars.

mod common;
#[path = "../benches/common/scaling_models.rs"]
mod scaling_models;

use common::{random_tree, rng};
use nalgebra::Vector3;
use rcf_dynamics::*;
use std::time::Instant;

/// The supports of a joint by walking its parent links, root first.
fn supports_by_parents(model: &Model, j: JointId) -> Vec<JointId> {
    let mut s = vec![j];
    while let Some(p) = model.joints[*s.last().expect("non-empty")].parent {
        s.push(p);
    }
    s.reverse();
    s
}

#[test]
fn supports_are_the_ancestors_root_first() {
    let mut r = rng(7);
    for case in 0..60 {
        let tree = random_tree(&mut r, 1 + case % 17, case % 2 == 0, Vector3::new(0.0, 0.0, -9.81));
        let m = &tree.model;
        for j in 0..m.njoints() {
            assert_eq!(m.supports(j).collect::<Vec<_>>(), supports_by_parents(m, j), "case {case} joint {j}");
            let end = m.subtree_end[j];
            for k in 0..m.njoints() {
                let in_subtree = supports_by_parents(m, k).contains(&j);
                assert_eq!(in_subtree, (j..end).contains(&k), "case {case}: is {k} below {j}");
            }
        }
    }
}

#[test]
fn long_chains_and_wide_stars_build_in_linear_time() {
    for builder in [scaling_models::chain_builder(20_000), scaling_models::star_builder(20_000)] {
        let t = Instant::now();
        let m = builder.build().expect("valid model");
        // Quadratic building took minutes here; linear takes milliseconds (generous bound).
        assert!(t.elapsed().as_secs_f64() < 10.0, "{} s", t.elapsed().as_secs_f64());
        assert_eq!(m.njoints(), 20_000);
        let last = m.njoints() - 1;
        assert_eq!(m.supports(last).count(), if m.name == "chain" { 20_000 } else { 2 });
        assert_eq!(m.subtree_end[0], 20_000);
    }
}

#[test]
fn generated_scaling_models_load() {
    for s in scaling_models::scaling_models() {
        let root = if s.floating { RootJoint::FreeFlyer } else { RootJoint::Fixed };
        let m = model_from_urdf_str(&s.urdf, root).expect(&s.name);
        let dof: usize =
            if s.name == "hyq" { 18 } else { s.name.trim_start_matches(char::is_alphabetic).parse().expect("size") };
        assert_eq!(m.nv, dof, "{}", s.name);
    }
}
