//! Terrains: the ground the robot walks on, as a signed-distance query.
//!
//! Every terrain answers one question for a point `p` (world frame): how far is it from the
//! surface, along which outward normal, and which surface point is closest. A contact of a sphere
//! of radius `r` centred at `p` penetrates by `r - distance` when that is positive.

use nalgebra::Vector3;

/// Answer of [`Terrain::query`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceQuery {
    /// Signed distance from the point to the surface [m]: positive outside (above), negative inside.
    pub distance: f64,
    /// Unit outward normal of the surface at `point` (for a point inside, the direction of least
    /// penetration).
    pub normal: Vector3<f64>,
    /// Closest point on the surface, world frame [m].
    pub point: Vector3<f64>,
}

/// The ground.
#[derive(Debug, Clone, PartialEq)]
pub enum Terrain {
    /// The plane z = `height`.
    Flat {
        /// Height of the plane [m].
        height: f64,
    },
}

impl Default for Terrain {
    fn default() -> Self {
        Terrain::Flat { height: 0.0 }
    }
}

impl Terrain {
    /// Signed distance, normal and closest point for a world point `p`. Allocation-free.
    pub fn query(&self, p: &Vector3<f64>) -> SurfaceQuery {
        match self {
            Terrain::Flat { height } => {
                SurfaceQuery { distance: p.z - height, normal: Vector3::z(), point: Vector3::new(p.x, p.y, *height) }
            }
        }
    }

    /// Height of the top surface below/above `(x, y)` [m] (for plots and metrics).
    pub fn height_at(&self, _x: f64, _y: f64) -> f64 {
        match self {
            Terrain::Flat { height } => *height,
        }
    }
}
