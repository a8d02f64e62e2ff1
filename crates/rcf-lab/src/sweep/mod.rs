//! A robustness map: the largest push HyQ holds while trotting in place, over the push direction
//! and the moment of the gait cycle at which the push starts (`rcf sweep`).
//!
//! - [`bisection`]: one trial of the map ([`PushTrial`] on the push-trial engine
//!   [`crate::experiments`]) and the checked bisection on the force in one cell;
//! - [`grid`]: the direction × phase grid, its shards, and the cells run in parallel;
//! - [`csv`]: the CSV files of a sweep or of its shards, and their merge;
//! - [`heatmap`]: the SVG map.
//!
//! # The trial
//!
//! Every trial starts from one shared warm-up ([`warmup`], the engine's [`Warmup`](crate::experiments::Warmup)): the robot
//! stands up for 2 s, is commanded to trot in place (the default trot at 1.604 Hz), settles until
//! t = 5 s and runs on to the next start of swing of the LF/RH pair (leg 0). A trial at `phase`
//! then steps on for `round(phase · T / dt)` ticks (`T` the gait period) and starts a force of
//! `force` \[N\] in the horizontal world direction `direction_deg` (0° = +x forward, 90° = +y left)
//! for `duration` \[s\]. It ends [`RECOVERY_WINDOW_S`] after the push ends, or as soon as the robot
//! falls (the criterion of [`crate::closed_loop::has_fallen`]); the push is *held* when the robot
//! did not fall.
//!
//! The warm-up is forked by cloning the closed loop (world and controller), so every trial is
//! independent of every other and of the thread it runs on: results are bit-identical for any
//! thread count and any sharding.
//!
//! # Point of application
//!
//! The force acts where a person pushing in that direction would put their hand: on the surface
//! of the trunk's collision box (half sizes [`crate::experiments::TRUNK_HALF_EXTENTS`], centred at
//! the trunk origin), at the point hit by a horizontal ray from the trunk origin pointing
//! *against* the force, at the height of the trunk origin. The direction is taken relative to the
//! trunk's heading at the start of the push; the point is then fixed on the trunk while the force
//! keeps its world direction. A push to the left (90°) acts at the centre of the right side,
//! (0, −0.17, 0) m, as in the paper (Sec. V-A); a push forward (0°) at the centre of the rear face,
//! (−0.5, 0, 0) m; a diagonal push at the long side or the end face, whichever the ray meets first
//! ([`crate::experiments::push_point`]).
//!
//! # Largest push held
//!
//! [`largest_push_held`] bisects on the force between a lower bound that is held and an upper
//! bound that makes the robot fall. This **assumes monotonicity** (a push held at F is held at
//! every smaller force). The closed loop is not guaranteed to behave so — a push can, for
//! example, throw the robot at a particular moment of its step while a stronger one makes it step
//! out in time — so the result is *a* force held next to a force that fell, less than `tolerance`
//! apart, not necessarily the smallest force that makes the robot fall. When the lower bound
//! already falls, or the upper bound is held, the result says so ([`Bracket`]).
//!
//! In this closed loop the assumption does not hold (`examples/push_scan.rs` scans the force in
//! one cell; `docs/history.md` gives a scan where a push was held, fell and was held again as the
//! force grew). So a sweep tests the result in every cell ([`largest_push_held_checked`],
//! [`SweepGrid::checks`]): it pushes at a few forces evenly below the force found, and when one of
//! them falls, bisects again below it. The result is then a force held next to one that fell,
//! with every checked force below it held; the number of such restarts is reported per cell.

pub mod bisection;
pub mod csv;
pub mod grid;
pub mod heatmap;

pub use bisection::{
    largest_push_held, largest_push_held_checked, push_trial_from, warmup, Bisection, Bracket, CheckedPush,
    LargestPush, PushTrial, MAX_RESTARTS, RECOVERY_WINDOW_S,
};
pub use csv::{merge, parse_csv, read_csv, to_csv, write_csv, SweepFile, CSV_COLUMNS};
pub use grid::{run_sweep, run_sweep_with, Cell, CellResult, Shard, SweepGrid, SCENARIO};
pub use heatmap::{viridis, write_heatmap};

use rcf_control::push_recovery::CaptureModel;

/// The name of a capture model in the CSV grid line.
fn model_name(m: CaptureModel) -> &'static str {
    match m {
        CaptureModel::Lip => "lip",
        CaptureModel::StiffStance => "stiff_stance",
    }
}

fn on_off(b: bool) -> &'static str {
    if b {
        "on"
    } else {
        "off"
    }
}
