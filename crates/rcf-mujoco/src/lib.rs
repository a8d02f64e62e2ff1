//! MuJoCo as a second physics engine for the closed loop.
//!
//! [`mjcf()`] writes the MuJoCo model of a robot from its rcf-dynamics model (no MuJoCo needed);
//! with the `mujoco` feature, `MujocoWorld` steps it with MuJoCo 3.17.0 and implements
//! [`rcf_sim::Engine`], so the same controller runs on either engine. Set-up:
//! `eval "$(scripts/setup-mujoco.sh)"`, then build with `--features mujoco`.
#![warn(missing_docs)]

pub mod mjcf;
#[cfg(feature = "mujoco")]
pub mod world;

pub use mjcf::{mjcf, ContactGeom, ContactPreset, Mjcf, MjcfError, MjcfOptions, TerrainGeoms};
#[cfg(feature = "mujoco")]
pub use world::{MujocoError, MujocoWorld};
