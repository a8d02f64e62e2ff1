//! # rcf-sim
//!
//! The simulated HyQ: a floating-base robot (dynamics from `rcf-dynamics`) on a compliant,
//! frictional terrain, with external disturbances and the sensors of the real robot.
//! See `crates/rcf-sim/README.md` for the integrator, time step, contact parameters and the
//! measurements behind them.
//!
//! - [`World`]: stepping ([`World::step`], staged as in `world`'s docs), disturbances, snapshots;
//!   its [`WorldState`] is everything saved to resume (a [`Snapshot`] is a clone of it);
//! - [`SimConfig`]: every parameter, validated at construction;
//! - [`SensorReadings`]: what a controller gets; [`GroundTruth`]: what only metrics get;
//! - [`Terrain`]: the ground as a signed-distance query.
#![warn(missing_docs)]

pub mod config;
pub mod contact;
pub mod disturbance;
pub mod engine;
pub mod error;
pub mod linalg;
pub mod sensors;
pub mod terrain;
pub mod truth;
pub mod world;

pub use config::{CollisionOptions, ContactParams, JointOptions, Noise, Noise3, SensorConfig, SimConfig};
pub use contact::{ContactPoint, ContactShape, ContactState};
pub use disturbance::{Axes, Disturbance, DisturbanceId, DisturbanceKind, Start};
pub use engine::Engine;
pub use error::{Result, SimError};
pub use sensors::{ImuReading, SensorModel, SensorReadings, TrueSignals};
pub use terrain::{SurfaceQuery, Terrain};
pub use truth::GroundTruth;
pub use world::{Snapshot, World, WorldState, MAX_ROTATION_PER_STEP};
