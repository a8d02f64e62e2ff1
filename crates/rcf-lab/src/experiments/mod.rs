//! Push trials (the paper's Sec. V-A and the robustness sweep): HyQ trotting in place, a force or
//! a torque on the trunk from a chosen moment of the gait cycle, and what ground truth saw.
//!
//! This is the one push-trial engine of `rcf reproduce`, `rcf sweep` and the examples:
//!
//! 1. the warm-up ([`Warmup::new`]): [`STAND_UP_S`] standing, the trot in place
//!    ([`trot_in_place`]) until [`SETTLE_UNTIL_S`], then on to the next start of swing of the
//!    push's diagonal pair;
//! 2. the push ([`PushSpec`]): `phase` of a gait cycle later (rounded to whole ticks), a force at a
//!    point of the trunk or a pure torque, in world axes, for its duration;
//! 3. the trial ([`Warmup::push`]): the closed loop runs for the observed time; the robot *fell*
//!    when [`crate::closed_loop::has_fallen`] holds at any tick after the push started
//!    ([`PushOutcome`]).
//!
//! What differs between the callers is data of the [`PushSpec`]: `rcf reproduce` watches 4 s
//! after the push starts and on after a fall ([`AfterFall::WatchOn`]: its tables show the roll
//! and yaw of fallen trials); `rcf sweep` watches the push and 3 s after it and stops at the fall
//! ([`AfterFall::Stop`]), and places a push in direction θ at [`push_point`] of θ relative to the
//! trunk's heading at the push.

mod push;
mod trial;
mod warmup;

pub(crate) use push::{check_duration, check_phase};
pub use push::{push_point, AfterFall, PushSpec, TRUNK_HALF_EXTENTS, TRUNK_SIDE_CENTRE};
pub use trial::{PushOutcome, TrunkSample};
pub use warmup::{
    trot_in_place, trotting_in_place, trotting_in_place_on, trotting_in_place_with, Warmup, SETTLE_UNTIL_S, STAND_UP_S,
    SWING_START_WAIT_S,
};

use crate::closed_loop::ClosedLoop;
use crate::engines::{EngineChoice, OnEngine};
use anyhow::Result;
use rcf_control::controller::ControllerParams;
use rcf_sim::{Engine, SimConfig};

/// Runs one push from its own warm-up with `params` (the default simulator configuration).
pub fn push_once(params: ControllerParams, push: &PushSpec, record: bool) -> Result<PushOutcome> {
    push_once_with(params, SimConfig::default(), push, record)
}

/// [`push_once_with`] on a physics engine: the warm-up and the push on `engine` (HyQ placed by
/// rcf-sim with `config`, then moved to the engine, [`EngineChoice::run`]).
pub fn push_once_on(
    engine: EngineChoice,
    params: ControllerParams,
    config: SimConfig,
    push: &PushSpec,
) -> Result<PushOutcome> {
    push.validate()?;
    let start = crate::closed_loop::hyq_on_flat_ground_with(params, config)?;
    engine.run(start, PushOn(push))
}

/// [`push_once_on`]'s work.
struct PushOn<'a>(&'a PushSpec);

impl OnEngine for PushOn<'_> {
    type Output = PushOutcome;

    fn run<E: Engine + Clone + Send + Sync>(self, cl: ClosedLoop<E>) -> Result<PushOutcome> {
        Warmup::on(cl, self.0.pair_leg)?.push(self.0, false)
    }
}

/// [`push_once`] with a simulator configuration.
pub fn push_once_with(
    params: ControllerParams,
    config: SimConfig,
    push: &PushSpec,
    record: bool,
) -> Result<PushOutcome> {
    push.validate()?;
    Warmup::new(params, config, push.pair_leg)?.push(push, record)
}
