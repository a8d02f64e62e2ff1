//! The embedded HyQ model (`models/hyq/`), compiled into the library so the default robot needs
//! no file at run time. It is loaded through the same URDF path as any user robot.

use crate::error::{DynamicsError, Result};
use crate::model::Model;
use crate::urdf::{model_from_urdf_str, RootJoint};
use serde::Deserialize;
use std::collections::BTreeMap;

/// The project's HyQ URDF (written from example-robot-data 6.0.0 `hyq_no_sensors.urdf`).
pub const HYQ_URDF: &str = include_str!("../../../models/hyq/hyq.urdf");
/// The reference poses of HyQ (from `hyq.srdf`), TOML.
pub const HYQ_POSES: &str = include_str!("../../../models/hyq/standing.toml");
/// Radius of HyQ's foot spheres \[m\].
pub const FOOT_RADIUS: f64 = 0.02175;
/// HyQ's foot frames in the paper's leg order (1 = LF, 2 = RF, 3 = LH, 4 = RH).
pub const FOOT_FRAMES: [&str; 4] = ["lf_foot", "rf_foot", "lh_foot", "rh_foot"];

/// HyQ with a free-flyer base.
pub fn model() -> Model {
    model_from_urdf_str(HYQ_URDF, RootJoint::FreeFlyer).expect("the embedded HyQ URDF is valid (tested)")
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Pose {
    base_position: [f64; 3],
    base_quaternion_xyzw: [f64; 4],
    joints: BTreeMap<String, f64>,
}

/// A named pose of `models/hyq/standing.toml` (`"standing"` or `"straight_standing"`) as a
/// configuration vector of `model` (which must have a free-flyer root and HyQ's joint names).
pub fn pose(model: &Model, name: &str) -> Result<Vec<f64>> {
    let poses: BTreeMap<String, Pose> = toml::from_str(HYQ_POSES)
        .map_err(|e| DynamicsError::UrdfParse { message: format!("standing.toml: {e}"), location: None })?;
    let p = poses.get(name).ok_or_else(|| DynamicsError::UnknownName { kind: "pose", name: name.to_string() })?;
    let mut q = crate::config::neutral(model);
    q[..3].copy_from_slice(&p.base_position);
    q[3..7].copy_from_slice(&p.base_quaternion_xyzw);
    for (jn, val) in &p.joints {
        let j = model.joint_id(jn)?;
        q[model.joints[j].idx_q] = *val;
    }
    Ok(q)
}

/// The SRDF `standing` pose (base at z = 0.5775 m: foot-sphere centres on z ≈ 0).
pub fn standing(model: &Model) -> Vec<f64> {
    pose(model, "standing").expect("the embedded standing pose is valid (tested)")
}
