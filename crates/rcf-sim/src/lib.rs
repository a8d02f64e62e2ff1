//! The simulated robot (in progress): see the module docs.
#![warn(missing_docs)]

pub mod terrain;

pub use terrain::{SurfaceQuery, Terrain};
