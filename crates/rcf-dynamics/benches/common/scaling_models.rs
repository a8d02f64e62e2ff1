//! The generated models of the scaling benchmark (`benches/scaling.rs`, `benches/scaling/run.sh`):
//! URDF text, so that rcf and Pinocchio load exactly the same trees, and `ModelBuilder` chains and
//! stars for the model-building times. Shared by the bench, the `scaling_urdfs` example and the
//! tests through `#[path]`.
#![allow(dead_code)]

use nalgebra::{Matrix3, Vector3};
use rcf_dynamics::{Inertia, JointLimits, JointType, ModelBuilder, Se3};

/// Revolute links of the chains.
pub const CHAIN_LINKS: [usize; 4] = [6, 12, 24, 48];
/// Revolute links per leg of the four-legged trees (free-flyer + 4 legs: 18, 30, 42, 54 dof).
pub const LEG_LINKS: [usize; 4] = [3, 6, 9, 12];

/// One generated model: its name, URDF text and whether its root is a free-flyer.
pub struct ScalingModel {
    /// `chain6`, `tree18`, ...
    pub name: String,
    /// The URDF.
    pub urdf: String,
    /// True for the legged trees (free-flyer root), false for the fixed-base chains.
    pub floating: bool,
}

/// Every model of the ratio table: HyQ (the repository's URDF), the chains, then the trees.
pub fn scaling_models() -> Vec<ScalingModel> {
    let hyq = ScalingModel { name: "hyq".to_string(), urdf: rcf_dynamics::hyq::HYQ_URDF.to_string(), floating: true };
    let chains =
        CHAIN_LINKS.iter().map(|&n| ScalingModel { name: format!("chain{n}"), urdf: chain_urdf(n), floating: false });
    let trees = LEG_LINKS.iter().map(|&k| ScalingModel {
        name: format!("tree{}", 6 + 4 * k),
        urdf: legged_urdf(k),
        floating: true,
    });
    std::iter::once(hyq).chain(chains).chain(trees).collect()
}

/// The axis of the `k`-th revolute joint: z, y, x in turn (axis-aligned, as in most robots).
fn axis(k: usize) -> &'static str {
    ["0 0 1", "0 1 0", "1 0 0"][k % 3]
}

/// A link with a mass that varies with `k` and an off-axis CoM and inertia.
fn link(out: &mut String, name: &str, k: usize) {
    let m = 1.0 + 0.1 * (k % 7) as f64;
    out.push_str(&format!(
        r#"  <link name="{name}"><inertial><origin xyz="0.02 0.01 0.05" rpy="0 0 0"/><mass value="{m}"/><inertia ixx="0.011" ixy="0.001" ixz="0.0005" iyy="0.012" iyz="0.0008" izz="0.006"/></inertial></link>
"#
    ));
}

/// A revolute joint from `parent` to `child` with a general placement.
fn joint(out: &mut String, name: &str, parent: &str, child: &str, k: usize, xyz: &str) {
    out.push_str(&format!(
        r#"  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}" rpy="0.1 -0.2 0.3"/><axis xyz="{}"/><limit lower="-3" upper="3" effort="100" velocity="10"/></joint>
"#,
        axis(k)
    ));
}

/// A fixed-base serial chain of `n` revolute links.
pub fn chain_urdf(n: usize) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n");
    link(&mut s, "base", 0);
    for k in 0..n {
        let parent = if k == 0 { "base".to_string() } else { format!("l{}", k - 1) };
        joint(&mut s, &format!("j{k}"), &parent, &format!("l{k}"), k, "0.05 0 0.1");
        link(&mut s, &format!("l{k}"), k + 1);
    }
    s.push_str("</robot>\n");
    s
}

/// A trunk (free-flyer root once loaded) with four legs of `per_leg` revolute links each.
pub fn legged_urdf(per_leg: usize) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"legged\">\n");
    link(&mut s, "trunk", 0);
    for (leg, hip) in ["lf", "rf", "lh", "rh"].iter().zip(["0.3 0.2 0", "0.3 -0.2 0", "-0.3 0.2 0", "-0.3 -0.2 0"]) {
        for k in 0..per_leg {
            let parent = if k == 0 { "trunk".to_string() } else { format!("{leg}{}", k - 1) };
            let xyz = if k == 0 { hip } else { "0.03 0 -0.1" };
            joint(&mut s, &format!("{leg}_j{k}"), &parent, &format!("{leg}{k}"), k, xyz);
            link(&mut s, &format!("{leg}{k}"), k + 1);
        }
    }
    s.push_str("</robot>\n");
    s
}

/// The body of every generated builder joint.
fn body() -> Inertia {
    Inertia::new(1.0, Vector3::new(0.02, 0.01, 0.05), Matrix3::from_diagonal(&Vector3::new(0.011, 0.012, 0.006)))
}

/// A `ModelBuilder` loaded with a serial chain of `n` revolute joints (not yet built).
pub fn chain_builder(n: usize) -> ModelBuilder {
    let mut b = ModelBuilder::new("chain");
    let place = Se3::from_xyz_rpy([0.05, 0.0, 0.1], [0.1, -0.2, 0.3]);
    for k in 0..n {
        let parent = k.checked_sub(1);
        let jt = JointType::Revolute { axis: Vector3::z() };
        b.add_joint(&format!("j{k}"), parent, jt, place, JointLimits::unbounded(), body()).expect("valid joint");
    }
    b
}

/// A `ModelBuilder` loaded with a star: `n` revolute joints all on one root joint (not yet built).
pub fn star_builder(n: usize) -> ModelBuilder {
    let mut b = ModelBuilder::new("star");
    let place = Se3::from_xyz_rpy([0.05, 0.0, 0.1], [0.1, -0.2, 0.3]);
    let jt = JointType::Revolute { axis: Vector3::z() };
    b.add_joint("root", None, jt, place, JointLimits::unbounded(), body()).expect("valid joint");
    for k in 1..n {
        b.add_joint(&format!("j{k}"), Some(0), jt, place, JointLimits::unbounded(), body()).expect("valid joint");
    }
    b
}
