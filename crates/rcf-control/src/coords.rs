//! The index ranges of the controller's generalised coordinates. Two orderings of the same 18
//! velocities sit side by side in the controller, and one configuration layout:
//!
//! - [`dynamics`]: rcf-dynamics' generalised velocity `v` (free-flyer first): base twist, then the
//!   12 joints. The inverse dynamics, the touchdown estimate and the foot Jacobians use it.
//! - [`trunk`]: the trunk controller's `q̇_h` of Eqs. (10)–(16): the 12 joints, then the base
//!   position `X_b^h` and the base Euler angles `Φ_b` in the horizontal frame.
//! - [`config`]: rcf-dynamics' configuration `q`: base position, base quaternion, joints.
//!
//! Joints are in the paper's leg order LF, RF, LH, RH, three per leg (HAA, HFE, KFE).

use std::ops::Range;

/// Number of generalised velocities of a four-legged robot with three joints per leg.
pub const NV: usize = 18;
/// Number of actuated joints.
pub const NJ: usize = 12;

/// The three joints of leg `leg` (0 = LF … 3 = RH) within a block of 12 joint coordinates that
/// starts at `start`.
const fn leg_block(start: usize, leg: usize) -> Range<usize> {
    start + 3 * leg..start + 3 * leg + 3
}

/// rcf-dynamics' velocity order `v = [base linear (3), base angular (3), joints (12)]` (base
/// velocities in the base frame).
pub mod dynamics {
    use std::ops::Range;

    /// The base twist (the free-flyer's six coordinates).
    pub const BASE: Range<usize> = 0..6;
    /// Linear part of the base twist.
    pub const BASE_LINEAR: Range<usize> = 0..3;
    /// Angular part of the base twist.
    pub const BASE_ANGULAR: Range<usize> = 3..6;
    /// The 12 joints.
    pub const JOINTS: Range<usize> = 6..18;

    /// The three joints of leg `leg` (0 = LF … 3 = RH).
    pub const fn leg(leg: usize) -> Range<usize> {
        super::leg_block(JOINTS.start, leg)
    }
}

/// The trunk controller's order `q̇_h = [joints (12), Ẋ_b^h (3), Φ̇_b (3)]` (Eqs. 10–16).
pub mod trunk {
    use std::ops::Range;

    /// The 12 joints.
    pub const JOINTS: Range<usize> = 0..12;
    /// The base position `X_b^h` in the horizontal frame.
    pub const BASE_POSITION: Range<usize> = 12..15;
    /// The base Euler angles `Φ_b = (φ, θ, ψ)`.
    pub const BASE_ATTITUDE: Range<usize> = 15..18;
    /// The six base coordinates.
    pub const BASE: Range<usize> = 12..18;
    /// The vertical base coordinate (the height term of `Υ_des`).
    pub const HEIGHT: usize = BASE_POSITION.start + 2;
    /// Roll `φ`.
    pub const ROLL: usize = BASE_ATTITUDE.start;
    /// Pitch `θ`.
    pub const PITCH: usize = BASE_ATTITUDE.start + 1;

    /// The three joints of leg `leg` (0 = LF … 3 = RH).
    pub const fn leg(leg: usize) -> Range<usize> {
        super::leg_block(JOINTS.start, leg)
    }
}

/// rcf-dynamics' configuration `q = [base position (3), base quaternion (4: x, y, z, w), joints (12)]`.
pub mod config {
    use std::ops::Range;

    /// The base position.
    pub const BASE_POSITION: Range<usize> = 0..3;
    /// The base orientation quaternion.
    pub const BASE_ORIENTATION: Range<usize> = 3..7;
    /// The 12 joints.
    pub const JOINTS: Range<usize> = 7..19;
}

/// The three joints of leg `leg` (0 = LF … 3 = RH) in a 12-joint array.
pub const fn leg_joints(leg: usize) -> Range<usize> {
    leg_block(0, leg)
}

/// Leg `leg`'s three joint values from a 12-joint array.
pub fn leg_values(q: &[f64; NJ], leg: usize) -> [f64; 3] {
    [q[3 * leg], q[3 * leg + 1], q[3 * leg + 2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_orderings_partition_their_vectors() {
        assert_eq!((dynamics::BASE.len(), dynamics::JOINTS.len(), dynamics::JOINTS.end), (6, NJ, NV));
        assert_eq!((trunk::JOINTS.len(), trunk::BASE.len(), trunk::BASE.end), (NJ, 6, NV));
        assert_eq!(dynamics::leg(3), 15..18);
        assert_eq!(trunk::leg(1), 3..6);
        assert_eq!((trunk::HEIGHT, trunk::ROLL, trunk::PITCH), (14, 15, 16));
        assert_eq!(config::JOINTS.len(), NJ);
        assert_eq!(leg_values(&std::array::from_fn(|k| k as f64), 2), [6.0, 7.0, 8.0]);
    }
}
