//! The 3D view of a run, shared by the replay page (`rcf run … --out DIR` writes `DIR/NAME.html`)
//! and the live page (`rcf serve`).
//!
//! The robot is drawn from the model's collision primitives (boxes, cylinders, spheres, capsules)
//! plus one "bone" per joint-to-joint segment, so that links without geometry (HyQ's hip assembly
//! and thigh) are still seen. Per sample the page gets the world pose of every body, computed here
//! by the dynamics crate's forward kinematics, so the page does no kinematics of its own.
//!
//! * [`scene`]: what does not change during a run (bodies, shapes, bones, feet, terrain), as JSON.
//! * [`frame`]: one sample of a run (body poses, foot forces, push, command, ...) as `f32`s, with
//!   its layout named once for the page.
//! * [`page`]: the HTML around it: three.js (vendored, embedded) and the page's own scripts.
//! * [`replay`]: a recorder stepping alongside a scenario run, and the replay file.

pub mod frame;
pub mod page;
pub mod replay;
pub mod scene;

pub use frame::{FrameCapture, FrameLayout};
pub use replay::{write_replay, Replay, ReplayRecorder};
pub use scene::Scene;
