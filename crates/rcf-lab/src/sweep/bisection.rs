//! One trial of the robustness map ([`PushTrial`]: a horizontal push on the trotting robot, run
//! by the push-trial engine [`crate::experiments`]) and the bisection on its force in one cell.

use super::on_off;
use crate::experiments::{check_duration, check_phase, push_point, AfterFall, PushOutcome, PushSpec, Warmup};
use anyhow::{anyhow, ensure, Context, Result};
use rcf_control::controller::ControllerParams;
use rcf_control::push_recovery::CaptureModel;
use rcf_sim::{Engine, SimConfig};
use std::str::FromStr;

/// How long a trial goes on after the push has ended \[s\] (with a 1 s push the trial lasts 4 s
/// from the start of the push, as in `rcf reproduce`).
pub const RECOVERY_WINDOW_S: f64 = 3.0;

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
        check_phase(self.phase)?;
        check_duration(self.duration)
    }

    /// The engine's push for this trial when the trunk's heading at the push is `heading` \[rad\]:
    /// the force along `direction_deg` in world axes, at [`push_point`] of the direction relative
    /// to the heading, watched to [`RECOVERY_WINDOW_S`] after the push or to the fall.
    pub fn spec(&self, heading: f64) -> PushSpec {
        PushSpec {
            point: push_point(self.direction_deg - heading.to_degrees()),
            duration: self.duration,
            phase: self.phase,
            observe: self.duration + RECOVERY_WINDOW_S,
            after_fall: AfterFall::Stop,
            ..PushSpec::along(self.force, self.direction_deg)
        }
    }
}

/// The shared warm-up of a sweep's trials: the engine's [`Warmup`] with the default controller
/// (push recovery on or off, with `capture_model`) and simulator, at the start of swing of LF/RH.
pub fn warmup(push_recovery: bool, capture_model: CaptureModel) -> Result<Warmup> {
    Warmup::new(sweep_params(push_recovery, capture_model), SimConfig::default(), 0)
}

/// The controller of a sweep: the default, push recovery on or off, with `capture_model`.
pub fn sweep_params(push_recovery: bool, capture_model: CaptureModel) -> ControllerParams {
    let mut params = ControllerParams::default();
    params.push_recovery.enabled = push_recovery;
    params.push_recovery.model = capture_model;
    params
}

/// Runs one push trial from a shared warm-up ([`warmup`]), which must have the same push-recovery
/// setting and must not be past the trial's phase.
pub fn push_trial_from<E: Engine + Clone>(warmup: &Warmup<E>, trial: &PushTrial) -> Result<PushOutcome> {
    trial.validate()?;
    let pr = warmup.closed_loop().controller.params().push_recovery;
    ensure!(
        trial.push_recovery == pr.enabled,
        "the trial asks for push recovery {}, but the warm-up was run with push recovery {}",
        on_off(trial.push_recovery),
        on_off(pr.enabled)
    );
    ensure!(
        !trial.push_recovery || trial.capture_model == pr.model,
        "the trial asks for the capture model {:?}, but the warm-up was run with {:?}",
        trial.capture_model,
        pr.model
    );
    ensure!(warmup.pair_leg() == 0, "a sweep's warm-up starts at the swing of LF/RH, found leg {}", warmup.pair_leg());
    let w = warmup.advanced_to(trial.phase)?;
    let spec = trial.spec(w.heading());
    w.push(&spec, false).with_context(|| {
        format!("simulating a push of {} N at {}° (phase {})", trial.force, trial.direction_deg, trial.phase)
    })
}

/// The push-recovery switch and capture model of a warm-up's controller, for its trials.
fn warmup_settings<E: Engine + Clone>(warmup: &Warmup<E>) -> (bool, CaptureModel) {
    let pr = warmup.closed_loop().controller.params().push_recovery;
    (pr.enabled, pr.model)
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
    /// Checks the numbers.
    pub fn validate(&self) -> Result<()> {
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
#[derive(Debug, Clone, PartialEq)]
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
    pub at_largest_held: Option<PushOutcome>,
}

/// The largest push held in direction `direction_deg` \[deg\] at `phase` (pushes of `duration`
/// \[s\]), by bisection on the force in `bisection`'s range, from a shared warm-up.
///
/// First the upper bound is tried (held: [`Bracket::HeldAtMax`], one trial), then the lower
/// bound (fell: [`Bracket::FellAtMin`]), then the bracket is halved until it is at most
/// `tolerance` wide. Assumes that the outcome is monotonic in the force (see the module
/// documentation): the result is then the largest push held to within `tolerance`.
pub fn largest_push_held<E: Engine + Clone>(
    warmup: &Warmup<E>,
    direction_deg: f64,
    phase: f64,
    duration: f64,
    bisection: &Bisection,
) -> Result<LargestPush> {
    bisection.validate()?;
    let (push_recovery, capture_model) = warmup_settings(warmup);
    let run = |force: f64| {
        push_trial_from(warmup, &PushTrial { force, direction_deg, phase, duration, push_recovery, capture_model })
            .with_context(|| format!("push of {force} N at {direction_deg}°, phase {phase}"))
    };
    let top = run(bisection.hi)?;
    if !top.fell {
        return Ok(LargestPush {
            status: Bracket::HeldAtMax,
            largest_held: Some(bisection.hi),
            smallest_fell: None,
            trials: 1,
            at_largest_held: Some(top),
        });
    }
    let bottom = run(bisection.lo)?;
    if bottom.fell {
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
        if !o.fell {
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
#[derive(Debug, Clone, PartialEq)]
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
pub fn largest_push_held_checked<E: Engine + Clone>(
    warmup: &Warmup<E>,
    direction_deg: f64,
    phase: f64,
    duration: f64,
    bisection: &Bisection,
    checks: usize,
) -> Result<CheckedPush> {
    let mut r = largest_push_held(warmup, direction_deg, phase, duration, bisection)?;
    let first_largest_held = r.largest_held;
    let (mut restarts, mut trials) = (0, r.trials);
    let (push_recovery, capture_model) = warmup_settings(warmup);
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
            if o.fell {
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
