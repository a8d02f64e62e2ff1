//! # rcf-dynamics
//!
//! Rigid-body dynamics of floating-base trees, written for legged robots: spatial algebra,
//! [`Model`] (immutable tree) and [`Data`] (preallocated workspace), URDF loading, forward
//! kinematics, frame Jacobians and their drift, RNEA, CRBA, ABA with external forces, centre of
//! mass, energy and momentum, and configuration integration on SE(3).
//!
//! Conventions follow Pinocchio so that results compare entry by entry: `q = [x y z qx qy qz qw,
//! joints]`, the base twist in `v` is `[v_lin, ω]` in the **local** base frame, spatial vectors
//! flatten as `[lin; ang]`, and Jacobians have their linear rows first.
//!
//! ```
//! use rcf_dynamics as dyn_;
//! let model = dyn_::hyq::model();
//! let mut data = dyn_::Data::new(&model);
//! let q = dyn_::hyq::standing(&model);
//! let g = dyn_::generalized_gravity(&model, &mut data, &q).unwrap();
//! // The base must carry the whole weight: m g ≈ 851 N.
//! assert!((g[2] - model.total_mass() * 9.81).abs() < 1e-9);
//! ```
#![warn(missing_docs)]

pub mod aba;
pub mod com;
pub mod config;
pub mod crba;
pub mod data;
pub mod error;
pub mod hyq;
pub mod jacobian;
pub mod joint;
pub mod kinematics;
mod lanes;
pub mod model;
pub mod rnea;
pub mod spatial;
pub mod urdf;

pub use aba::{aba, world_force_to_local};
pub use com::{center_of_mass, jacobian_center_of_mass, kinetic_energy, potential_energy, spatial_momentum_world};
pub use config::{check_configuration, difference, integrate, neutral, random_configuration};
pub use crba::{crba, crba_local};
pub use data::Data;
pub use error::{DynamicsError, Result};
pub use jacobian::{compute_joint_jacobians, compute_joint_jacobians_at_placements, frame_jacobian};
pub use joint::JointType;
pub use kinematics::{
    forward_kinematics, forward_kinematics_acc, forward_kinematics_vel, frame_acceleration,
    frame_classical_acceleration, frame_jacobian_drift, frame_placement, frame_position, frame_velocity,
    update_frame_placements, ReferenceFrame,
};
pub use model::{
    Collision, Frame, FrameId, FrameKind, Joint, JointId, JointLimits, Model, ModelBuilder, Shape, Supports, MAX_NV,
};
pub use rnea::{generalized_gravity, nonlinear_effects, nonlinear_effects_at_placements, rnea, rnea_at_last_state};
pub use spatial::{Force, Inertia, InertiaOrigin, Motion, Se3};
pub use urdf::{model_from_urdf_file, model_from_urdf_str, RootJoint};
