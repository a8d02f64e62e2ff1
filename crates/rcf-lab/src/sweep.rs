//! A robustness map: the largest push HyQ holds while trotting in place, over the push direction
//! and the moment of the gait cycle at which the push starts (`rcf sweep`).
//!
//! # The trial
//!
//! Every trial starts from one shared warm-up ([`Warmup`]): the robot stands up for 2 s, is
//! commanded to trot in place (`Command { walk: true, forward_velocity: 0, .. }`, the default trot
//! at 1.604 Hz), settles until t = 5 s and runs on to the next start of swing of the LF/RH pair
//! (leg 0), as `rcf_lab::experiments::push_trial` does. A trial at `phase` then steps on for
//! `round(phase · T / dt)` ticks (`T` the gait period) and starts a force of `force` \[N\] in the
//! horizontal world direction `direction_deg` (0° = +x forward, 90° = +y left) for `duration`
//! \[s\]. It ends [`RECOVERY_WINDOW_S`] after the push ends, or as soon as the robot falls (the
//! criterion of [`has_fallen`]); the push is *held* when the robot did not fall.
//!
//! The warm-up is forked by cloning the closed loop (world and controller), so every trial is
//! independent of every other and of the thread it runs on: results are bit-identical for any
//! thread count and any sharding.
//!
//! # Point of application
//!
//! The force acts where a person pushing in that direction would put their hand: on the surface
//! of the trunk's collision box (half sizes [`TRUNK_HALF_EXTENTS`], centred at the trunk origin),
//! at the point hit by a horizontal ray from the trunk origin pointing *against* the force, at the
//! height of the trunk origin. The direction is taken relative to the trunk's heading at the
//! start of the push; the point is then fixed on the trunk while the force keeps its world
//! direction. A push to the left (90°) acts at the centre of the right side, (0, −0.17, 0) m, as
//! in the paper (Sec. V-A); a push forward (0°) at the centre of the rear face, (−0.5, 0, 0) m; a
//! diagonal push at the long side or the end face, whichever the ray meets first ([`push_point`]).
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
//! In this closed loop the assumption does not hold: trotting in place with push recovery off, a
//! lateral push at the start of swing of LF/RH was held up to 100 N, fell at 110 and 120 N, was
//! held again at 130 and 180 N and fell from 190 N on (10 N steps, `examples/push_scan.rs -- 90 0
//! 300 10 off`, measured in session 5 after the inverse dynamics' contact set became the loaded
//! legs). So a sweep tests the result in every cell
//! ([`largest_push_held_checked`], [`SweepGrid::checks`]): it pushes at a few forces evenly below
//! the force found, and when one of them falls, bisects again below it. The result is then a force
//! held next to one that fell, with every checked force below it held; the number of such
//! restarts is reported per cell.

use crate::closed_loop::{has_fallen, hyq_on_flat_ground, ClosedLoop};
use anyhow::{anyhow, bail, ensure, Context, Result};
use indicatif::ProgressBar;
use nalgebra::Vector3;
use rayon::prelude::*;
use rcf_control::controller::{Command, ControllerParams};
use rcf_control::push_recovery::CaptureModel;
use rcf_sim::{Disturbance, Start};
use std::fmt;
use std::path::Path;
use std::str::FromStr;

/// Half sizes (x, y, z) \[m\] of HyQ's trunk collision box (1.0 × 0.34 × 0.18 m, centred at the
/// trunk origin: `models/hyq/hyq.urdf`).
pub const TRUNK_HALF_EXTENTS: [f64; 3] = [0.5, 0.17, 0.09];

/// Standing-up time before the trot is commanded \[s\].
pub const STAND_UP_S: f64 = 2.0;

/// Simulated time up to which the trot settles before the swing start that phase 0 refers to \[s\].
pub const SETTLE_UNTIL_S: f64 = 5.0;

/// How long a trial goes on after the push has ended \[s\] (with a 1 s push the trial lasts 4 s
/// from the start of the push, as in `rcf reproduce`).
pub const RECOVERY_WINDOW_S: f64 = 3.0;

/// Names the scenario in the grid header of the CSV files, so that shards of a changed scenario
/// do not merge with old ones.
pub const SCENARIO: &str = "trot-in-place-v1";

/// One push: a horizontal force on the trunk of the trotting robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushTrial {
    /// Magnitude of the force \[N\] (≥ 0).
    pub force: f64,
    /// Direction of the force in the horizontal world plane \[deg\]: 0 = +x (forward), 90 = +y
    /// (left).
    pub direction_deg: f64,
    /// When the push starts, as the fraction of the gait cycle after the start of swing of the
    /// LF/RH pair, in \[0, 1).
    pub phase: f64,
    /// Duration of the push \[s\] (> 0).
    pub duration: f64,
    /// Push recovery (capture-point step adjustment) on.
    pub push_recovery: bool,
    /// The capture point's model when push recovery is on.
    pub capture_model: CaptureModel,
}

impl Default for PushTrial {
    /// The paper's lateral push: 1 s at the start of swing of LF/RH, to the left, push recovery
    /// off, no force yet.
    fn default() -> Self {
        Self {
            force: 0.0,
            direction_deg: 90.0,
            phase: 0.0,
            duration: 1.0,
            push_recovery: false,
            capture_model: CaptureModel::Lip,
        }
    }
}

impl PushTrial {
    fn validate(&self) -> Result<()> {
        ensure!(
            self.force.is_finite() && self.force >= 0.0,
            "push force must be finite and ≥ 0 N, found {}",
            self.force
        );
        ensure!(self.direction_deg.is_finite(), "push direction must be finite, found {}", self.direction_deg);
        ensure!(
            self.phase.is_finite() && (0.0..1.0).contains(&self.phase),
            "push phase must be in [0, 1), found {}",
            self.phase
        );
        ensure!(
            self.duration.is_finite() && self.duration > 0.0,
            "push duration must be finite and > 0 s, found {}",
            self.duration
        );
        Ok(())
    }
}

/// What one push did (ground truth).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialOutcome {
    /// The robot did not fall before the end of the trial.
    pub held: bool,
    /// Simulated time from the start of the push to the fall \[s\] (`None` when held).
    pub time_to_fall: Option<f64>,
    /// Largest |roll| from the start of the push to the end of the trial (or the fall) \[rad\].
    pub max_roll: f64,
    /// Largest |pitch| over the same time \[rad\].
    pub max_pitch: f64,
    /// Displacement of the trunk origin along world y (left) from the start of the push to the
    /// end of the trial (or the fall) \[m\].
    pub lateral_displacement: f64,
    /// Horizontal displacement of the trunk origin along the push direction over the same time
    /// \[m\].
    pub displacement_along_push: f64,
}

/// The point of application \[m\] (trunk frame) of a horizontal push in direction `direction_deg`
/// relative to the trunk's heading (0 = pushing forward, 90 = pushing to the left): where a
/// horizontal ray from the trunk origin, pointing against the force, leaves the trunk box
/// ([`TRUNK_HALF_EXTENTS`]).
pub fn push_point(direction_deg: f64) -> Vector3<f64> {
    let (s, c) = direction_deg.to_radians().sin_cos();
    let (ux, uy) = (-c, -s);
    let [a, b, _] = TRUNK_HALF_EXTENTS;
    let tx = if ux.abs() > 1e-12 { a / ux.abs() } else { f64::INFINITY };
    let ty = if uy.abs() > 1e-12 { b / uy.abs() } else { f64::INFINITY };
    let t = tx.min(ty);
    Vector3::new(t * ux, t * uy, 0.0)
}

/// The shared start of every trial: the robot trotting in place at a known moment of its gait
/// cycle (see the module documentation). Cloning it is cheap next to a trial.
#[derive(Debug, Clone)]
pub struct Warmup {
    cl: ClosedLoop,
    push_recovery: bool,
    capture_model: CaptureModel,
    period: f64,
    ticks_after_swing: u64,
}

impl Warmup {
    /// Runs the warm-up with the default controller parameters, push recovery on or off.
    pub fn new(push_recovery: bool) -> Result<Self> {
        Self::new_with(push_recovery, CaptureModel::Lip)
    }

    /// [`Warmup::new`] with a capture model for push recovery.
    pub fn new_with(push_recovery: bool, capture_model: CaptureModel) -> Result<Self> {
        let mut params = ControllerParams::default();
        params.push_recovery.enabled = push_recovery;
        params.push_recovery.model = capture_model;
        Self::with_params(params)
    }

    /// Runs the warm-up with the given controller parameters (push recovery as in `params`).
    pub fn with_params(params: ControllerParams) -> Result<Self> {
        let push_recovery = params.push_recovery.enabled;
        let capture_model = params.push_recovery.model;
        let mut cl = hyq_on_flat_ground(params);
        let stand = cl.run_and_measure(STAND_UP_S, STAND_UP_S).context("warm-up: standing up")?;
        ensure!(!stand.fell, "warm-up: the robot fell while standing up");
        let command = Command { walk: true, forward_velocity: 0.0, ..Command::default() };
        cl.controller.set_command(command).context("warm-up: trot command")?;
        let settle = cl.run_and_measure(STAND_UP_S, SETTLE_UNTIL_S).context("warm-up: settling into the trot")?;
        ensure!(!settle.fell, "warm-up: the robot fell while settling into the trot");
        let t_max = cl.world.time() + 2.0;
        let found = cl.step_until_swing_start(0, t_max).context("warm-up: waiting for the swing start")?;
        ensure!(found, "warm-up: no swing start of leg LF within 2 s after t = {SETTLE_UNTIL_S} s");
        ensure!(!has_fallen(cl.world.truth()), "warm-up: the robot fell before the first push");
        Ok(Self { cl, push_recovery, capture_model, period: 1.0 / command.step_frequency_hz, ticks_after_swing: 0 })
    }

    /// Push recovery on in this warm-up's controller.
    pub fn push_recovery(&self) -> bool {
        self.push_recovery
    }

    /// The gait period \[s\].
    pub fn gait_period(&self) -> f64 {
        self.period
    }

    /// The closed loop at this point of the warm-up.
    pub fn closed_loop(&self) -> &ClosedLoop {
        &self.cl
    }

    /// Ticks from the swing start of LF/RH to the push at `phase`.
    pub fn phase_ticks(&self, phase: f64) -> u64 {
        (phase * self.period / self.cl.world.dt()).round() as u64
    }

    /// This warm-up stepped on to the moment of a push at `phase` (so that pushes at that phase
    /// need not repeat the steps; the trials are bit-identical to those from `self`).
    pub fn advanced_to(&self, phase: f64) -> Result<Self> {
        let mut w = self.clone();
        w.advance_to(phase)?;
        Ok(w)
    }

    fn advance_to(&mut self, phase: f64) -> Result<()> {
        ensure!(phase.is_finite() && (0.0..1.0).contains(&phase), "push phase must be in [0, 1), found {phase}");
        let target = self.phase_ticks(phase);
        ensure!(
            target >= self.ticks_after_swing,
            "the warm-up is already {} ticks past the swing start, after the push at phase {phase} ({target} ticks)",
            self.ticks_after_swing
        );
        while self.ticks_after_swing < target {
            self.cl.step().context("stepping to the push phase")?;
            self.ticks_after_swing += 1;
        }
        Ok(())
    }
}

/// Runs one push trial from its own warm-up (several seconds of simulation: to run many trials,
/// make one [`Warmup`] and use [`push_trial_from`]).
pub fn push_trial(trial: &PushTrial) -> Result<TrialOutcome> {
    push_trial_from(&Warmup::new_with(trial.push_recovery, trial.capture_model)?, trial)
}

/// Runs one push trial from a shared warm-up, which must have the same push-recovery setting and
/// must not be past the trial's phase.
pub fn push_trial_from(warmup: &Warmup, trial: &PushTrial) -> Result<TrialOutcome> {
    trial.validate()?;
    ensure!(
        trial.push_recovery == warmup.push_recovery,
        "the trial asks for push recovery {}, but the warm-up was run with push recovery {}",
        on_off(trial.push_recovery),
        on_off(warmup.push_recovery)
    );
    ensure!(
        !trial.push_recovery || trial.capture_model == warmup.capture_model,
        "the trial asks for the capture model {:?}, but the warm-up was run with {:?}",
        trial.capture_model,
        warmup.capture_model
    );
    let mut w = warmup.clone();
    w.advance_to(trial.phase)?;
    let cl = &mut w.cl;
    let t0 = cl.world.truth();
    let yaw0 = t0.base_orientation.euler_angles().2;
    let p0 = t0.base_position;
    let (s, c) = trial.direction_deg.to_radians().sin_cos();
    let dir = Vector3::new(c, s, 0.0);
    let point = push_point(trial.direction_deg - yaw0.to_degrees());
    let id = cl
        .world
        .add_disturbance(Disturbance::force("trunk", point, trial.force * dir, Start::OnTrigger, trial.duration))
        .context("adding the push")?;
    cl.world.trigger_disturbance(id).context("starting the push")?;
    let t_start = cl.world.time();
    let t_end = t_start + trial.duration + RECOVERY_WINDOW_S;
    let (mut max_roll, mut max_pitch) = (0.0f64, 0.0f64);
    let mut time_to_fall = None;
    while cl.world.time() < t_end - 1e-12 {
        cl.step().with_context(|| {
            format!("simulating a push of {} N at {}° (phase {})", trial.force, trial.direction_deg, trial.phase)
        })?;
        let t = cl.world.truth();
        let (roll, pitch, _) = t.base_orientation.euler_angles();
        max_roll = max_roll.max(roll.abs());
        max_pitch = max_pitch.max(pitch.abs());
        if has_fallen(t) {
            time_to_fall = Some(cl.world.time() - t_start);
            break;
        }
    }
    let d = cl.world.truth().base_position - p0;
    Ok(TrialOutcome {
        held: time_to_fall.is_none(),
        time_to_fall,
        max_roll,
        max_pitch,
        lateral_displacement: d.y,
        displacement_along_push: d.x * c + d.y * s,
    })
}

/// The force range and resolution of a bisection \[N\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bisection {
    /// Lower bound \[N\] (expected to be held).
    pub lo: f64,
    /// Upper bound \[N\] (expected to make the robot fall).
    pub hi: f64,
    /// Stop when the held and fallen forces are at most this far apart \[N\] (> 0).
    pub tolerance: f64,
}

impl Bisection {
    fn validate(&self) -> Result<()> {
        ensure!(self.lo.is_finite() && self.lo >= 0.0, "the lowest force must be finite and ≥ 0 N, found {}", self.lo);
        ensure!(
            self.hi.is_finite() && self.hi > self.lo,
            "the highest force must be finite and above the lowest ({} N), found {}",
            self.lo,
            self.hi
        );
        ensure!(
            self.tolerance.is_finite() && self.tolerance > 0.0,
            "the force tolerance must be finite and > 0 N, found {}",
            self.tolerance
        );
        Ok(())
    }
}

/// How the bisection range related to the robot's behaviour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Bracket {
    /// Held at the lower bound, fell at the upper: the result is a bracket `tolerance` wide.
    Bracketed,
    /// Held even at the upper bound: the largest push held is at least that.
    HeldAtMax,
    /// Fell already at the lower bound: no push in the range was held.
    FellAtMin,
}

impl Bracket {
    /// The name used in the CSV files.
    pub fn name(self) -> &'static str {
        match self {
            Bracket::Bracketed => "bracketed",
            Bracket::HeldAtMax => "held_at_max",
            Bracket::FellAtMin => "fell_at_min",
        }
    }
}

impl FromStr for Bracket {
    type Err = anyhow::Error;
    fn from_str(s: &str) -> Result<Self> {
        [Bracket::Bracketed, Bracket::HeldAtMax, Bracket::FellAtMin]
            .into_iter()
            .find(|b| b.name() == s)
            .ok_or_else(|| anyhow!("expected a status bracketed, held_at_max or fell_at_min, found '{s}'"))
    }
}

/// The result of [`largest_push_held`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LargestPush {
    /// How the range related to the behaviour.
    pub status: Bracket,
    /// The largest force found held \[N\] (`None` when the lower bound fell).
    pub largest_held: Option<f64>,
    /// The smallest force found to make the robot fall \[N\] (`None` when the upper bound was
    /// held).
    pub smallest_fell: Option<f64>,
    /// Trials run.
    pub trials: usize,
    /// The trial at [`LargestPush::largest_held`].
    pub at_largest_held: Option<TrialOutcome>,
}

/// The largest push held in direction `direction_deg` \[deg\] at `phase` (pushes of `duration`
/// \[s\]), by bisection on the force in `bisection`'s range, from a shared warm-up.
///
/// First the upper bound is tried (held: [`Bracket::HeldAtMax`], one trial), then the lower
/// bound (fell: [`Bracket::FellAtMin`]), then the bracket is halved until it is at most
/// `tolerance` wide. Assumes that the outcome is monotonic in the force (see the module
/// documentation): the result is then the largest push held to within `tolerance`.
pub fn largest_push_held(
    warmup: &Warmup,
    direction_deg: f64,
    phase: f64,
    duration: f64,
    bisection: &Bisection,
) -> Result<LargestPush> {
    bisection.validate()?;
    let (push_recovery, capture_model) = (warmup.push_recovery, warmup.capture_model);
    let run = |force: f64| {
        push_trial_from(warmup, &PushTrial { force, direction_deg, phase, duration, push_recovery, capture_model })
            .with_context(|| format!("push of {force} N at {direction_deg}°, phase {phase}"))
    };
    let top = run(bisection.hi)?;
    if top.held {
        return Ok(LargestPush {
            status: Bracket::HeldAtMax,
            largest_held: Some(bisection.hi),
            smallest_fell: None,
            trials: 1,
            at_largest_held: Some(top),
        });
    }
    let bottom = run(bisection.lo)?;
    if !bottom.held {
        return Ok(LargestPush {
            status: Bracket::FellAtMin,
            largest_held: None,
            smallest_fell: Some(bisection.lo),
            trials: 2,
            at_largest_held: None,
        });
    }
    let (mut lo, mut hi, mut held, mut trials) = (bisection.lo, bisection.hi, bottom, 2);
    while hi - lo > bisection.tolerance {
        let mid = 0.5 * (lo + hi);
        let o = run(mid)?;
        trials += 1;
        if o.held {
            (lo, held) = (mid, o);
        } else {
            hi = mid;
        }
    }
    Ok(LargestPush {
        status: Bracket::Bracketed,
        largest_held: Some(lo),
        smallest_fell: Some(hi),
        trials,
        at_largest_held: Some(held),
    })
}

/// The result of [`largest_push_held_checked`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckedPush {
    /// The last bisection (all its check pushes held).
    pub result: LargestPush,
    /// The largest push held found by the first bisection \[N\] (what [`largest_push_held`]
    /// alone returns).
    pub first_largest_held: Option<f64>,
    /// How many times a check push below the force found fell, so that the bisection started
    /// again below it (0: the checks agree with monotonicity).
    pub restarts: usize,
    /// Trials run in all (bisections and checks).
    pub trials: usize,
}

/// Bisections at most started by [`largest_push_held_checked`] (its checks always narrow the
/// range, so this only bounds the work).
pub const MAX_RESTARTS: usize = 32;

/// [`largest_push_held`] with a test of the monotonicity assumption: after each bisection, pushes
/// at `checks` forces evenly spaced strictly between `bisection.lo` and the largest force held, in
/// increasing order; when one falls, bisects again between `lo` and that force. Ends when every
/// check push is held, or after [`MAX_RESTARTS`] restarts, in which case the last bisection's
/// result is returned unchecked. With `checks == 0` it is [`largest_push_held`].
pub fn largest_push_held_checked(
    warmup: &Warmup,
    direction_deg: f64,
    phase: f64,
    duration: f64,
    bisection: &Bisection,
    checks: usize,
) -> Result<CheckedPush> {
    let mut r = largest_push_held(warmup, direction_deg, phase, duration, bisection)?;
    let first_largest_held = r.largest_held;
    let (mut restarts, mut trials) = (0, r.trials);
    let (push_recovery, capture_model) = (warmup.push_recovery, warmup.capture_model);
    'bisections: while let Some(held) = r.largest_held {
        if restarts >= MAX_RESTARTS {
            break;
        }
        for j in 1..=checks {
            let force = bisection.lo + (held - bisection.lo) * j as f64 / (checks + 1) as f64;
            let o = push_trial_from(
                warmup,
                &PushTrial { force, direction_deg, phase, duration, push_recovery, capture_model },
            )
            .with_context(|| format!("check push of {force} N at {direction_deg}°, phase {phase}"))?;
            trials += 1;
            if !o.held {
                restarts += 1;
                r = largest_push_held(warmup, direction_deg, phase, duration, &Bisection { hi: force, ..*bisection })?;
                trials += r.trials;
                continue 'bisections;
            }
        }
        break;
    }
    Ok(CheckedPush { result: r, first_largest_held, restarts, trials })
}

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

/// The grid of a sweep: `directions` push directions evenly over 0–360° (from 0°), `phases`
/// push phases evenly over \[0, 1) (from 0), one bisection per cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepGrid {
    /// Number of directions (≥ 1): 360° · i / `directions`.
    pub directions: usize,
    /// Number of phases (≥ 1): k / `phases`.
    pub phases: usize,
    /// Force range and tolerance \[N\].
    pub bisection: Bisection,
    /// Push duration \[s\].
    pub duration: f64,
    /// Push recovery on.
    pub push_recovery: bool,
    /// The capture point's model when push recovery is on.
    pub capture_model: CaptureModel,
    /// Check pushes below the largest push held after each bisection
    /// ([`largest_push_held_checked`]; 0: plain bisection).
    pub checks: usize,
}

/// One cell of a [`SweepGrid`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Index in the grid: `direction_index · phases + phase_index`.
    pub index: usize,
    /// Index of the direction.
    pub direction_index: usize,
    /// Index of the phase.
    pub phase_index: usize,
    /// Push direction \[deg\].
    pub direction_deg: f64,
    /// Push phase (fraction of the gait cycle).
    pub phase: f64,
}

impl SweepGrid {
    /// Checks the numbers.
    pub fn validate(&self) -> Result<()> {
        ensure!(self.directions >= 1, "a sweep needs at least 1 direction, found {}", self.directions);
        ensure!(self.phases >= 1, "a sweep needs at least 1 phase, found {}", self.phases);
        self.bisection.validate()?;
        ensure!(
            self.duration.is_finite() && self.duration > 0.0,
            "push duration must be finite and > 0 s, found {}",
            self.duration
        );
        Ok(())
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.directions * self.phases
    }

    /// Direction `i` \[deg\].
    pub fn direction_deg(&self, i: usize) -> f64 {
        360.0 * i as f64 / self.directions as f64
    }

    /// Phase `k`.
    pub fn phase(&self, k: usize) -> f64 {
        k as f64 / self.phases as f64
    }

    /// Cell `index` (< [`SweepGrid::cell_count`]).
    pub fn cell(&self, index: usize) -> Cell {
        let (direction_index, phase_index) = (index / self.phases, index % self.phases);
        Cell {
            index,
            direction_index,
            phase_index,
            direction_deg: self.direction_deg(direction_index),
            phase: self.phase(phase_index),
        }
    }

    /// The cell at `direction_deg` and `phase`, if they are values of this grid.
    pub fn find_cell(&self, direction_deg: f64, phase: f64) -> Option<Cell> {
        let i = (direction_deg / 360.0 * self.directions as f64).round();
        let k = (phase * self.phases as f64).round();
        if !(0.0..self.directions as f64).contains(&i) || !(0.0..self.phases as f64).contains(&k) {
            return None;
        }
        let c = self.cell(i as usize * self.phases + k as usize);
        ((c.direction_deg - direction_deg).abs() < 1e-9 && (c.phase - phase).abs() < 1e-12).then_some(c)
    }

    /// The grid definition as the comment line that heads the CSV files.
    pub fn header(&self) -> String {
        format!(
            "# rcf sweep grid: scenario={SCENARIO} directions={} phases={} min_force_N={} max_force_N={} tolerance_N={} push_duration_s={} push_recovery={} capture_model={} checks_below={}",
            self.directions,
            self.phases,
            self.bisection.lo,
            self.bisection.hi,
            self.bisection.tolerance,
            self.duration,
            on_off(self.push_recovery),
            model_name(self.capture_model),
            self.checks
        )
    }

    /// Parses [`SweepGrid::header`].
    pub fn from_header(line: &str) -> Result<Self> {
        let rest = line.strip_prefix("# rcf sweep grid:").ok_or_else(|| {
            anyhow!("expected a first line '# rcf sweep grid: ...' (the grid definition), found '{line}'")
        })?;
        let mut kv = std::collections::BTreeMap::new();
        for item in rest.split_whitespace() {
            let (k, v) =
                item.split_once('=').ok_or_else(|| anyhow!("expected key=value in the grid line, found '{item}'"))?;
            ensure!(kv.insert(k, v).is_none(), "the grid line names '{k}' twice");
        }
        let mut take = |k: &str| kv.remove(k).ok_or_else(|| anyhow!("the grid line has no '{k}=' (line: '{line}')"));
        let scenario = take("scenario")?;
        ensure!(scenario == SCENARIO, "expected scenario {SCENARIO}, found '{scenario}'");
        fn num<T: FromStr>(k: &str, v: &str) -> Result<T> {
            v.parse().map_err(|_| anyhow!("expected a number for '{k}' in the grid line, found '{v}'"))
        }
        let directions = num("directions", take("directions")?)?;
        let phases = num("phases", take("phases")?)?;
        let lo = num("min_force_N", take("min_force_N")?)?;
        let hi = num("max_force_N", take("max_force_N")?)?;
        let tolerance = num("tolerance_N", take("tolerance_N")?)?;
        let duration = num("push_duration_s", take("push_duration_s")?)?;
        let push_recovery = match take("push_recovery")? {
            "on" => true,
            "off" => false,
            v => bail!("expected push_recovery=on or off in the grid line, found '{v}'"),
        };
        let capture_model = match take("capture_model")? {
            "lip" => CaptureModel::Lip,
            "stiff_stance" => CaptureModel::StiffStance,
            v => bail!("expected capture_model=lip or stiff_stance in the grid line, found '{v}'"),
        };
        let checks = num("checks_below", take("checks_below")?)?;
        if let Some(k) = kv.keys().next() {
            bail!("unexpected key '{k}' in the grid line '{line}'");
        }
        let g = Self {
            directions,
            phases,
            bisection: Bisection { lo, hi, tolerance },
            duration,
            push_recovery,
            capture_model,
            checks,
        };
        g.validate().with_context(|| format!("grid line '{line}'"))?;
        Ok(g)
    }
}

/// A share of the grid's cells: those whose index `% count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    /// This shard's number, below `count`.
    pub index: usize,
    /// Number of shards (≥ 1).
    pub count: usize,
}

impl Shard {
    /// The whole grid.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// True when cell `cell_index` belongs to this shard.
    pub fn contains(&self, cell_index: usize) -> bool {
        cell_index % self.count == self.index
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = anyhow::Error;
    /// Parses `i/N` with `0 ≤ i < N`.
    fn from_str(s: &str) -> Result<Self> {
        let (i, n) = s.split_once('/').ok_or_else(|| anyhow!("expected a shard i/N (e.g. 0/4), found '{s}'"))?;
        let parse = |x: &str, what: &str| {
            x.trim()
                .parse::<usize>()
                .map_err(|_| anyhow!("expected a shard i/N with whole numbers, found {what} '{x}' in '{s}'"))
        };
        let (index, count) = (parse(i, "index")?, parse(n, "count")?);
        ensure!(count >= 1, "expected a shard count N ≥ 1 in i/N, found '{s}'");
        ensure!(index < count, "expected a shard index i below the count N in i/N (0 ≤ i < {count}), found '{s}'");
        Ok(Self { index, count })
    }
}

/// The result of one cell, as a CSV row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellResult {
    /// Push direction \[deg\].
    pub direction_deg: f64,
    /// Push phase.
    pub phase: f64,
    /// How the bisection range related to the behaviour.
    pub status: Bracket,
    /// Largest force held \[N\] (`None`: fell at the lowest force).
    pub largest_force_held: Option<f64>,
    /// Smallest force that made the robot fall \[N\] (`None`: held at the highest force).
    pub smallest_force_fell: Option<f64>,
    /// Trials run (bisections and checks).
    pub trials: usize,
    /// Bisections restarted because a check push below the force found fell
    /// ([`CheckedPush::restarts`]; > 0: the outcome is not monotonic in the force here).
    pub restarts: usize,
    /// The largest force held found by the first bisection \[N\].
    pub first_largest_held: Option<f64>,
    /// Largest |roll| in the trial at the largest force held \[deg\].
    pub max_roll_deg: Option<f64>,
    /// Largest |pitch| in that trial \[deg\].
    pub max_pitch_deg: Option<f64>,
    /// Trunk displacement along world y in that trial \[m\].
    pub lateral_displacement: Option<f64>,
    /// Trunk displacement along the push in that trial \[m\].
    pub displacement_along_push: Option<f64>,
}

impl CellResult {
    /// The row of a cell from its checked bisection.
    pub fn new(cell: &Cell, c: &CheckedPush) -> Self {
        let r = &c.result;
        let o = r.at_largest_held;
        Self {
            direction_deg: cell.direction_deg,
            phase: cell.phase,
            status: r.status,
            largest_force_held: r.largest_held,
            smallest_force_fell: r.smallest_fell,
            trials: c.trials,
            restarts: c.restarts,
            first_largest_held: c.first_largest_held,
            max_roll_deg: o.map(|o| o.max_roll.to_degrees()),
            max_pitch_deg: o.map(|o| o.max_pitch.to_degrees()),
            lateral_displacement: o.map(|o| o.lateral_displacement),
            displacement_along_push: o.map(|o| o.displacement_along_push),
        }
    }
}

/// The column names of the CSV files.
pub const CSV_COLUMNS: &str = "direction_deg,phase,largest_force_held_N,smallest_force_fell_N,status,trials,restarts,first_bisection_held_N,max_roll_deg,max_pitch_deg,lateral_displacement_m,displacement_along_push_m";

/// Runs the cells of `shard` of `grid` in parallel (rayon's current pool), each from one shared
/// warm-up (stepped once to each phase), and returns their rows in cell order. `progress`
/// advances by one per cell.
pub fn run_sweep(grid: &SweepGrid, shard: Shard, progress: &ProgressBar) -> Result<Vec<CellResult>> {
    grid.validate()?;
    let base = Warmup::new_with(grid.push_recovery, grid.capture_model)?;
    let mut used = vec![false; grid.phases];
    for c in (0..grid.cell_count()).filter(|&i| shard.contains(i)) {
        used[grid.cell(c).phase_index] = true;
    }
    let warmups: Vec<Option<Warmup>> = (0..grid.phases)
        .into_par_iter()
        .map(|k| used[k].then(|| base.advanced_to(grid.phase(k))).transpose())
        .collect::<Result<_>>()?;
    run_sweep_with(grid, shard, progress, |cell| {
        let w = warmups[cell.phase_index].as_ref().expect("warm-up for a used phase");
        let r =
            largest_push_held_checked(w, cell.direction_deg, cell.phase, grid.duration, &grid.bisection, grid.checks)?;
        Ok(CellResult::new(cell, &r))
    })
}

/// [`run_sweep`] with another evaluation of a cell (e.g. a cheap stand-in in tests).
pub fn run_sweep_with<F>(grid: &SweepGrid, shard: Shard, progress: &ProgressBar, eval: F) -> Result<Vec<CellResult>>
where
    F: Fn(&Cell) -> Result<CellResult> + Sync,
{
    grid.validate()?;
    ensure!(shard.count >= 1 && shard.index < shard.count, "expected a shard i/N with i < N, found {shard}");
    let cells: Vec<Cell> = (0..grid.cell_count()).filter(|&i| shard.contains(i)).map(|i| grid.cell(i)).collect();
    progress.set_length(cells.len() as u64);
    cells
        .par_iter()
        .map(|c| {
            let r = eval(c)
                .with_context(|| format!("cell {} (direction {}°, phase {})", c.index, c.direction_deg, c.phase));
            progress.inc(1);
            r
        })
        .collect()
}

fn opt(x: Option<f64>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}

/// The CSV text of `rows` of `grid` (a shard line follows the grid line unless `shard` is the
/// whole grid). Numbers are written in Rust's shortest round-trip form, so reading them back gives
/// the same bits.
pub fn to_csv(grid: &SweepGrid, shard: Shard, rows: &[CellResult]) -> String {
    let mut s = grid.header();
    s.push('\n');
    if shard.count > 1 {
        s.push_str(&format!("# shard {shard}: cells with index % {} == {}\n", shard.count, shard.index));
    }
    s.push_str(CSV_COLUMNS);
    s.push('\n');
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.direction_deg,
            r.phase,
            opt(r.largest_force_held),
            opt(r.smallest_force_fell),
            r.status.name(),
            r.trials,
            r.restarts,
            opt(r.first_largest_held),
            opt(r.max_roll_deg),
            opt(r.max_pitch_deg),
            opt(r.lateral_displacement),
            opt(r.displacement_along_push)
        ));
    }
    s
}

/// Writes [`to_csv`] to `path`.
pub fn write_csv(path: &Path, grid: &SweepGrid, shard: Shard, rows: &[CellResult]) -> Result<()> {
    std::fs::write(path, to_csv(grid, shard, rows)).with_context(|| format!("writing {}", path.display()))
}

/// A parsed CSV file of a sweep or of a shard of one.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepFile {
    /// Name used in error messages (usually the path).
    pub name: String,
    /// The grid of the file's header.
    pub grid: SweepGrid,
    /// The shard the file declares ([`Shard::ALL`] without a shard line).
    pub shard: Shard,
    /// The rows with their line numbers (1-based).
    pub rows: Vec<(usize, CellResult)>,
}

/// Parses the CSV text of a sweep file; `name` is used in error messages.
pub fn parse_csv(name: &str, text: &str) -> Result<SweepFile> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let (_, first) = lines.next().ok_or_else(|| anyhow!("{name}: expected a sweep CSV file, found an empty file"))?;
    let grid = SweepGrid::from_header(first).with_context(|| format!("{name}: line 1"))?;
    let mut shard = Shard::ALL;
    let mut columns_seen = false;
    let mut rows = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        if let Some(rest) = line.strip_prefix("# shard ") {
            ensure!(!columns_seen && rows.is_empty(), "{name}: line {n}: the shard line must come before the rows");
            let spec = rest.split(':').next().unwrap_or("").trim();
            shard = spec.parse().with_context(|| format!("{name}: line {n}"))?;
            continue;
        }
        if line.starts_with('#') {
            continue;
        }
        if !columns_seen {
            ensure!(line == CSV_COLUMNS, "{name}: line {n}: expected the column names '{CSV_COLUMNS}', found '{line}'");
            columns_seen = true;
            continue;
        }
        rows.push((n, parse_row(line).with_context(|| format!("{name}: line {n}"))?));
    }
    ensure!(columns_seen, "{name}: expected a line of column names '{CSV_COLUMNS}', found none");
    Ok(SweepFile { name: name.to_string(), grid, shard, rows })
}

fn parse_row(line: &str) -> Result<CellResult> {
    let f: Vec<&str> = line.split(',').collect();
    let want = CSV_COLUMNS.split(',').count();
    ensure!(f.len() == want, "expected {want} comma-separated fields, found {} in '{line}'", f.len());
    let cols: Vec<&str> = CSV_COLUMNS.split(',').collect();
    let num = |i: usize| -> Result<f64> {
        f[i].parse::<f64>().map_err(|_| anyhow!("expected a number for {}, found '{}'", cols[i], f[i]))
    };
    let opt_num = |i: usize| -> Result<Option<f64>> {
        if f[i].is_empty() {
            Ok(None)
        } else {
            num(i).map(Some)
        }
    };
    let whole = |i: usize| -> Result<usize> {
        f[i].parse::<usize>().map_err(|_| anyhow!("expected a whole number for {}, found '{}'", cols[i], f[i]))
    };
    let r = CellResult {
        direction_deg: num(0)?,
        phase: num(1)?,
        largest_force_held: opt_num(2)?,
        smallest_force_fell: opt_num(3)?,
        status: f[4].parse()?,
        trials: whole(5)?,
        restarts: whole(6)?,
        first_largest_held: opt_num(7)?,
        max_roll_deg: opt_num(8)?,
        max_pitch_deg: opt_num(9)?,
        lateral_displacement: opt_num(10)?,
        displacement_along_push: opt_num(11)?,
    };
    let consistent = match r.status {
        Bracket::Bracketed => r.largest_force_held.is_some() && r.smallest_force_fell.is_some(),
        Bracket::HeldAtMax => r.largest_force_held.is_some() && r.smallest_force_fell.is_none(),
        Bracket::FellAtMin => r.largest_force_held.is_none() && r.smallest_force_fell.is_some(),
    };
    ensure!(consistent, "status {} does not match the force columns in '{line}'", r.status.name());
    Ok(r)
}

/// Reads and parses a sweep CSV file.
pub fn read_csv(path: &Path) -> Result<SweepFile> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    parse_csv(&path.display().to_string(), &text)
}

/// Merges shard files into the rows of the whole grid (cell order), checking that they come from
/// the same grid, that every row is a cell of the grid in the shard its file declares, and that
/// every cell appears exactly once.
pub fn merge(files: &[SweepFile]) -> Result<(SweepGrid, Vec<CellResult>)> {
    let first = files.first().ok_or_else(|| anyhow!("expected at least one shard file to merge, found none"))?;
    let grid = first.grid;
    let mut slots: Vec<Option<(usize, usize, CellResult)>> = vec![None; grid.cell_count()];
    for (fi, f) in files.iter().enumerate() {
        ensure!(
            f.grid == grid,
            "{} comes from another grid than {}: expected '{}', found '{}'",
            f.name,
            first.name,
            grid.header(),
            f.grid.header()
        );
        for &(line, r) in &f.rows {
            let c = grid.find_cell(r.direction_deg, r.phase).ok_or_else(|| {
                anyhow!(
                    "{} line {line}: direction {}°, phase {} is not a cell of the grid ({} directions × {} phases)",
                    f.name,
                    r.direction_deg,
                    r.phase,
                    grid.directions,
                    grid.phases
                )
            })?;
            ensure!(
                f.shard.contains(c.index),
                "{} line {line}: cell {} (direction {}°, phase {}) does not belong to shard {} that the file declares",
                f.name,
                c.index,
                c.direction_deg,
                c.phase,
                f.shard
            );
            if let Some((pf, pl, _)) = slots[c.index] {
                bail!(
                    "cell (direction {}°, phase {}) appears twice: in {} line {pl} and in {} line {line}",
                    c.direction_deg,
                    c.phase,
                    files[pf].name,
                    f.name
                );
            }
            slots[c.index] = Some((fi, line, r));
        }
    }
    let missing: Vec<usize> = (0..slots.len()).filter(|&i| slots[i].is_none()).collect();
    if !missing.is_empty() {
        let examples: Vec<String> = missing
            .iter()
            .take(5)
            .map(|&i| {
                let c = grid.cell(i);
                format!("(direction {}°, phase {})", c.direction_deg, c.phase)
            })
            .collect();
        let mut msg = format!(
            "expected all {} cells of the grid, found {} missing: {}{}",
            grid.cell_count(),
            missing.len(),
            examples.join(", "),
            if missing.len() > 5 { ", …" } else { "" }
        );
        let n = first.shard.count;
        if files.iter().all(|f| f.shard.count == n) {
            let absent: Vec<String> = (0..n)
                .filter(|&i| !files.iter().any(|f| f.shard.index == i))
                .map(|i| Shard { index: i, count: n }.to_string())
                .collect();
            if !absent.is_empty() {
                msg.push_str(&format!("; no file for shard(s) {}", absent.join(", ")));
            }
        }
        bail!(msg);
    }
    Ok((grid, slots.into_iter().map(|s| s.expect("checked").2).collect()))
}

/// A colour for `t` in \[0, 1\]: the viridis map (dark blue-violet → green → yellow), piecewise
/// linear through 9 of its points.
pub fn viridis(t: f64) -> (u8, u8, u8) {
    const P: [(f64, f64, f64); 9] = [
        (68.0, 1.0, 84.0),
        (71.0, 44.0, 122.0),
        (59.0, 81.0, 139.0),
        (44.0, 113.0, 142.0),
        (33.0, 144.0, 141.0),
        (39.0, 173.0, 129.0),
        (92.0, 200.0, 99.0),
        (170.0, 220.0, 50.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * (P.len() - 1) as f64;
    let i = (x.floor() as usize).min(P.len() - 2);
    let u = x - i as f64;
    let lerp = |a: f64, b: f64| (a + (b - a) * u).round() as u8;
    (lerp(P[i].0, P[i + 1].0), lerp(P[i].1, P[i + 1].1), lerp(P[i].2, P[i + 1].2))
}

/// The smallest of 1, 2, 2.5, 5 × 10^k at or above `x` (> 0).
fn nice_ceil(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let e = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0].iter().map(|m| m * e).find(|&v| v >= x * (1.0 - 1e-12)).unwrap_or(10.0 * e)
}

/// A number with at most 3 decimals, trailing zeros dropped.
fn short(x: f64) -> String {
    let s = format!("{x:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Writes the robustness map as an SVG heatmap: push direction on x \[deg\], push phase on y,
/// colour the largest force held \[N\] (colour bar on the right, from the lowest force to a round
/// number at or above the largest force that fell, or to the highest force when a cell held it).
/// Cells where the lowest force already fell are grey; the numbers are printed in the cells when
/// they fit, with `*` where the bisection was restarted because a check push below its result
/// fell ([`CellResult::restarts`]).
pub fn write_heatmap(path: &Path, grid: &SweepGrid, rows: &[CellResult]) -> Result<()> {
    use plotters::prelude::*;
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let (lo, hi) = (grid.bisection.lo, grid.bisection.hi);
    let top = if rows.iter().any(|r| r.status == Bracket::HeldAtMax) {
        hi
    } else {
        let m = rows.iter().filter_map(|r| r.smallest_force_fell).fold(lo, f64::max);
        (lo + nice_ceil(m - lo)).min(hi).max(lo + grid.bisection.tolerance)
    };
    let colour = |f: f64| {
        let (r, g, b) = viridis((f - lo) / (top - lo));
        RGBColor(r, g, b)
    };
    let (w, h) = (360.0 / grid.directions as f64, 1.0 / grid.phases as f64);
    let root = SVGBackend::new(path, (1000, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let (plot, notes) = root.split_vertically(560);
    let (main, side) = plot.split_horizontally(860);
    let title = format!(
        "Largest push held while trotting in place ({} s push, push recovery {}{})",
        grid.duration,
        on_off(grid.push_recovery),
        if grid.push_recovery { format!(", {} capture point", model_name(grid.capture_model)) } else { String::new() }
    );
    let mut chart = ChartBuilder::on(&main)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(-0.5 * w..360.0 - 0.5 * w, -0.5 * h..1.0 - 0.5 * h)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .axis_desc_style(("sans-serif", 15))
        .x_desc("push direction (deg; 0 = forward, 90 = left, world axes)")
        .y_desc("push start (fraction of gait cycle after LF/RH swing start)")
        .draw()?;
    let annotate = grid.directions <= 24 && grid.phases <= 16;
    let mut any_not_monotonic = false;
    for r in rows {
        let (x, y) = (r.direction_deg, r.phase);
        let rect = [(x - 0.5 * w, y - 0.5 * h), (x + 0.5 * w, y + 0.5 * h)];
        let star = if r.restarts > 0 { "*" } else { "" };
        any_not_monotonic |= r.restarts > 0;
        let (fill, label) = match (r.status, r.largest_force_held) {
            (Bracket::FellAtMin, _) | (_, None) => (RGBColor(190, 190, 190), format!("<{lo}")),
            (Bracket::HeldAtMax, Some(f)) => (colour(f), format!("≥{f:.0}{star}")),
            (Bracket::Bracketed, Some(f)) => (colour(f), format!("{f:.0}{star}")),
        };
        chart.draw_series(std::iter::once(Rectangle::new(rect, fill.filled())))?;
        chart.draw_series(std::iter::once(Rectangle::new(rect, WHITE.stroke_width(1))))?;
        if annotate {
            let luma = 0.299 * f64::from(fill.0) + 0.587 * f64::from(fill.1) + 0.114 * f64::from(fill.2);
            let style = ("sans-serif", 14)
                .into_font()
                .color(if luma < 128.0 { &WHITE } else { &BLACK })
                .pos(Pos::new(HPos::Center, VPos::Center));
            chart.draw_series(std::iter::once(Text::new(label, (x, y), style)))?;
        }
    }
    // Tick labels at the cell centres (plotters would put them at round numbers).
    let tick = ("sans-serif", 13).into_font().color(&BLACK);
    let every_dir = grid.directions.div_ceil(16).max(1);
    for i in (0..grid.directions).step_by(every_dir) {
        let (px, py) = chart.backend_coord(&(grid.direction_deg(i), -0.5 * h));
        let style = tick.clone().pos(Pos::new(HPos::Center, VPos::Top));
        root.draw(&Text::new(short(grid.direction_deg(i)), (px, py + 6), style))?;
    }
    let every_phase = grid.phases.div_ceil(16).max(1);
    for k in (0..grid.phases).step_by(every_phase) {
        let (px, py) = chart.backend_coord(&(-0.5 * w, grid.phase(k)));
        let style = tick.clone().pos(Pos::new(HPos::Right, VPos::Center));
        root.draw(&Text::new(short(grid.phase(k)), (px - 6, py), style))?;
    }
    let mut bar = ChartBuilder::on(&side)
        .margin_top(50)
        .margin_bottom(67)
        .margin_right(20)
        .y_label_area_size(85)
        .build_cartesian_2d(0.0..1.0, lo..top)?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(8)
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .y_desc("largest push held (N)")
        .draw()?;
    let n = 100;
    bar.draw_series((0..n).map(|k| {
        let (a, b) = (lo + (top - lo) * k as f64 / n as f64, lo + (top - lo) * (k + 1) as f64 / n as f64);
        Rectangle::new([(0.0, a), (1.0, b)], colour(0.5 * (a + b)).filled())
    }))?;
    let mut note = format!(
        "bisection {lo}-{hi} N, tolerance {} N;  grey: fell already at {lo} N;  ≥: held even at {hi} N",
        grid.bisection.tolerance
    );
    if any_not_monotonic {
        note.push_str(";  *: a smaller check push fell, bisected again below it");
    }
    notes.draw(&Text::new(note, (92, 8), ("sans-serif", 13).into_font().color(&BLACK)))?;
    root.present()?;
    Ok(())
}
