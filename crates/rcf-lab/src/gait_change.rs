//! Gait changes while moving: HyQ walks in one gait, the command switches to another at the same
//! speed and cadence, and the oscillators' footfall pattern is measured once the change is over.
//!
//! The CPG's phase pattern moves to the new gait's at `ControllerParams::gait_change_rate`
//! (`rcf_control::cpg::step_lags_toward`); switching the coupling matrix alone does not change a
//! trot into a pace or a bound, because the trot is an equilibrium of those networks.

use crate::closed_loop::{hyq_on_flat_ground, ClosedLoop, LoopError, WalkMetrics};
use rcf_control::controller::{Command, ControllerParams};
use rcf_control::cpg::Gait;

/// Standing up before the first gait starts \[s\].
const STAND_UP: f64 = 2.0;
/// Walking in the first gait before the change \[s\].
const BEFORE: f64 = 6.0;
/// From the command's change until the pattern is measured: the ramp (at most half a cycle at
/// 0.1 cycle per stride, five strides) and the network's settling \[s\].
const CHANGE: f64 = 7.0;
/// The window the lift-off pattern and the final walk are measured over \[s\].
const AFTER: f64 = 4.0;

/// What one gait change did.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitChange {
    /// The gait walked first.
    pub from: Gait,
    /// The gait changed to.
    pub to: Gait,
    /// The walk before the change (its last 3 s).
    pub before: WalkMetrics,
    /// The walk while the pattern changes (from the command's change on).
    pub during: WalkMetrics,
    /// The walk after it.
    pub after: WalkMetrics,
    /// Lift-off times of RF, LH, RH behind LF's \[cycles\] in the window after the change: the
    /// oscillators' upward zero crossings of `w`, averaged over the window's strides.
    pub lags: [f64; 3],
}

impl GaitChange {
    /// The largest distance on the cycle between the measured lags and the new gait's \[cycles\].
    pub fn pattern_error(&self) -> f64 {
        let target = self.to.phase_lags();
        (0..3).map(|i| cycle_distance(self.lags[i], target[i + 1])).fold(0.0, f64::max)
    }

    /// Whether the robot fell at any point of the run.
    pub fn fell(&self) -> bool {
        self.before.fell || self.during.fell || self.after.fell
    }
}

/// HyQ on flat ground walks `from` with the command `c` (its gait replaced), then `to`.
pub fn gait_change(from: Gait, to: Gait, c: &Command) -> Result<GaitChange, LoopError> {
    let mut cl = hyq_on_flat_ground(ControllerParams::default())?;
    cl.run_and_measure(STAND_UP, STAND_UP)?;
    let c = Command { walk: true, gait: from, ..*c };
    cl.controller.set_command(c)?;
    let t_change = STAND_UP + BEFORE;
    let before = cl.run_and_measure(t_change - 3.0, t_change)?;
    cl.controller.set_command(Command { gait: to, ..c })?;
    let during = cl.run_and_measure(t_change, t_change + CHANGE)?;
    let lags = liftoff_lags(&mut cl, AFTER)?;
    let after = cl.run_and_measure(t_change + CHANGE + AFTER, t_change + CHANGE + 2.0 * AFTER)?;
    Ok(GaitChange { from, to, before, during, after, lags })
}

/// Steps `seconds` and returns the mean lift-off lags of RF, LH, RH behind LF \[cycles\] (the
/// oscillators' upward zero crossings of `w`).
pub fn liftoff_lags(cl: &mut ClosedLoop, seconds: f64) -> Result<[f64; 3], LoopError> {
    let dt = cl.controller.params().dt;
    let mut liftoffs: [Vec<f64>; 4] = Default::default();
    let mut last_w = cl.controller.state.cpg.state.w;
    for k in 0..(seconds / dt).round() as usize {
        cl.step()?;
        let w = cl.controller.state.cpg.state.w;
        for i in 0..4 {
            if last_w[i] <= 0.0 && w[i] > 0.0 {
                liftoffs[i].push((k as f64 + last_w[i] / (last_w[i] - w[i])) * dt);
            }
        }
        last_w = w;
    }
    Ok(mean_lags(&liftoffs))
}

/// For each of LF's strides (lift-off to lift-off), the first lift-off of each other leg in it;
/// the circular mean of its fraction of the stride. NaN when a leg never lifted off.
fn mean_lags(liftoffs: &[Vec<f64>; 4]) -> [f64; 3] {
    let lf = &liftoffs[0];
    [1, 2, 3].map(|i| {
        let (mut s, mut c) = (0.0, 0.0);
        for w in lf.windows(2) {
            if let Some(t) = liftoffs[i].iter().find(|&&t| t >= w[0] && t < w[1]) {
                let (si, ci) = (std::f64::consts::TAU * (t - w[0]) / (w[1] - w[0])).sin_cos();
                s += si;
                c += ci;
            }
        }
        if s == 0.0 && c == 0.0 {
            f64::NAN
        } else {
            (s.atan2(c) / std::f64::consts::TAU).rem_euclid(1.0)
        }
    })
}

/// Distance between two lags on the cycle \[cycles\].
pub fn cycle_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}
