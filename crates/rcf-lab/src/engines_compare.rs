//! `rcf engines-compare`: the core push trials of `rcf reproduce` (Table I from LF/RH, Fig. 6's
//! pushes), on rcf-sim and on MuJoCo with the same controller, side by side (`rcf reproduce
//! --engine mujoco` compares every experiment).
//!
//! 1. the trials ([`trials`]): Table I's yaw torques (100/200/300 N·m for 1 s, PR on and off, KA
//!    on, from LF/RH's swing start) and the paper's lateral pushes (400/500/600 N for 1 s in the
//!    three configurations PR + KA, PR only, neither);
//! 2. each trial on one engine ([`run_trials`], from its own warm-up, [`crate::experiments`]);
//! 3. the rows ([`compare`]), with where the engines disagree ([`disagreement`]), as a markdown
//!    table ([`markdown`]).

use crate::closed_loop::ClosedLoop;
use crate::experiments::{PushOutcome, PushSpec, Warmup};
use crate::reproduce::results::{params, CONFIGS};
use anyhow::{Context, Result};
use rayon::prelude::*;
use rcf_control::controller::ControllerParams;
use rcf_sim::Engine;

/// Two outcomes disagree when one held and the other fell, or when the measured quantity (yaw for
/// a torque, lateral displacement for a force) differs by more than this fraction of rcf-sim's.
pub const DISAGREE_FRACTION: f64 = 0.2;

/// One trial of the comparison.
#[derive(Debug, Clone, Copy)]
pub struct Trial {
    /// What was pushed: "yaw 100 N·m", "lateral 400 N".
    pub push: &'static str,
    /// The controller's configuration: "PR on", "PR + KA", ...
    pub configuration: &'static str,
    /// The controller's parameters.
    pub params: ControllerParams,
    /// The push.
    pub spec: PushSpec,
}

impl Trial {
    /// A pure torque (yaw) push, as opposed to a force.
    pub fn is_yaw(&self) -> bool {
        self.spec.force == nalgebra::Vector3::zeros()
    }
}

/// The trials: Table I's LF/RH rows (KA on; PR on, PR off) then the lateral pushes (PR + KA, PR
/// only, neither).
pub fn trials() -> Vec<Trial> {
    let yaw = [(100.0, "yaw 100 N·m"), (200.0, "yaw 200 N·m"), (300.0, "yaw 300 N·m")];
    let mut t: Vec<Trial> = yaw
        .iter()
        .flat_map(|&(torque, push)| {
            [(true, "PR on"), (false, "PR off")].map(|(pr, configuration)| Trial {
                push,
                configuration,
                params: params(pr, true),
                spec: PushSpec { pair_leg: 0, ..PushSpec::yaw(torque) },
            })
        })
        .collect();
    let lateral = [(400.0, "lateral 400 N"), (500.0, "lateral 500 N"), (600.0, "lateral 600 N")];
    t.extend(lateral.iter().flat_map(|&(force, push)| {
        CONFIGS.map(|c| Trial { push, configuration: c.label, params: c.params(), spec: PushSpec::lateral(force) })
    }));
    t
}

/// Runs every trial (in parallel, each from its own warm-up) on the engine that `on_ground` puts
/// HyQ on (standing at time 0 with a controller of the given parameters); the outcomes in the
/// trials' order.
pub fn run_trials<E, F>(trials: &[Trial], on_ground: F) -> Result<Vec<PushOutcome>>
where
    E: Engine + Clone,
    F: Fn(ControllerParams) -> Result<ClosedLoop<E>> + Sync,
{
    trials
        .par_iter()
        .map(|t| {
            let warmup = Warmup::on(on_ground(t.params)?, t.spec.pair_leg)?;
            warmup.push(&t.spec, false).with_context(|| format!("{} with {}", t.push, t.configuration))
        })
        .collect()
}

/// One row: a trial and its outcome on both engines.
#[derive(Debug, Clone)]
pub struct Row {
    /// The trial.
    pub trial: Trial,
    /// On rcf-sim.
    pub rcf_sim: PushOutcome,
    /// On MuJoCo.
    pub mujoco: PushOutcome,
}

/// The rows of the trials' outcomes on both engines (in the trials' order).
pub fn compare(trials: &[Trial], rcf_sim: Vec<PushOutcome>, mujoco: Vec<PushOutcome>) -> Vec<Row> {
    let pairs = rcf_sim.into_iter().zip(mujoco);
    trials.iter().zip(pairs).map(|(&trial, (rcf_sim, mujoco))| Row { trial, rcf_sim, mujoco }).collect()
}

/// The measured quantity of a trial: |yaw change| \[°\] for a torque, lateral displacement \[cm\]
/// for a force.
pub fn measure(yaw: bool, o: &PushOutcome) -> f64 {
    if yaw {
        o.yaw_displacement.abs().to_degrees()
    } else {
        100.0 * o.lateral_displacement()
    }
}

/// Where the engines disagree on a row: "held vs fell", "yaw +35 %", or empty.
pub fn disagreement(row: &Row) -> String {
    outcome_disagreement(row.trial.is_yaw(), &row.rcf_sim, &row.mujoco)
}

/// Where two outcomes of a trial (yaw: a torque; else a force) disagree: "held vs fell" when one
/// fell, "yaw +35 %" when the measured quantity ([`measure`]) of `b` is more than
/// [`DISAGREE_FRACTION`] off `a`'s, or empty.
pub fn outcome_disagreement(yaw: bool, a: &PushOutcome, b: &PushOutcome) -> String {
    if a.fell != b.fell {
        let word = |o: &PushOutcome| if o.fell { "fell" } else { "held" };
        return format!("{} vs {}", word(a), word(b));
    }
    match relative_difference(measure(yaw, a), measure(yaw, b)) {
        Some(rel) => format!("{} {:+.0} %", if yaw { "yaw" } else { "lateral" }, 100.0 * rel),
        None => String::new(),
    }
}

/// `(b − a) / |a|` when it exceeds [`DISAGREE_FRACTION`] in size.
pub fn relative_difference(a: f64, b: f64) -> Option<f64> {
    let rel = (b - a) / a.abs().max(f64::MIN_POSITIVE);
    (rel.abs() > DISAGREE_FRACTION).then_some(rel)
}

/// A cell: "held, 23.1°" / "fell at 1.23 s, 97.0°" (cm of lateral displacement for a force).
pub fn cell(yaw: bool, o: &PushOutcome) -> String {
    let m = measure(yaw, o);
    let value = if yaw { format!("{m:.1}°") } else { format!("{m:.1} cm") };
    match o.time_to_fall {
        Some(t) => format!("fell at {t:.2} s, {value}"),
        None => format!("held, {value}"),
    }
}

/// The markdown table of the rows; `mujoco` heads MuJoCo's column (e.g. with its contact preset).
pub fn markdown(rows: &[Row], mujoco: &str) -> String {
    let mut s = format!(
        "| push | configuration | rcf-sim | {mujoco} | disagreement (held/fell, or > {:.0} %) |\n|---|---|---|---|---|\n",
        100.0 * DISAGREE_FRACTION
    );
    for r in rows {
        let yaw = r.trial.is_yaw();
        s += &format!(
            "| {} | {} | {} | {} | {} |\n",
            r.trial.push,
            r.trial.configuration,
            cell(yaw, &r.rcf_sim),
            cell(yaw, &r.mujoco),
            disagreement(r)
        );
    }
    s
}

/// HyQ standing on MuJoCo's flat ground with the contact `preset` at time 0 (rcf-sim's start
/// state moved to MuJoCo), with a controller of `params`.
#[cfg(feature = "mujoco")]
pub fn hyq_on_mujoco(
    params: ControllerParams,
    preset: rcf_mujoco::ContactPreset,
) -> Result<ClosedLoop<rcf_mujoco::MujocoWorld>> {
    let start = crate::closed_loop::hyq_on_flat_ground(params).context("HyQ on the ground")?;
    let world = crate::engines::mujoco_world(&start.world, preset)?;
    Ok(ClosedLoop::new(world, params)?)
}

/// The comparison of `trials` on rcf-sim and on MuJoCo with the contact `preset`.
#[cfg(feature = "mujoco")]
pub fn run_comparison(trials: &[Trial], preset: rcf_mujoco::ContactPreset) -> Result<Vec<Row>> {
    let on_rcf_sim = |p| Ok(crate::closed_loop::hyq_on_flat_ground(p)?);
    let rcf_sim = run_trials(trials, on_rcf_sim).context("on rcf-sim")?;
    let mujoco = run_trials(trials, |p| hyq_on_mujoco(p, preset)).context("on MuJoCo")?;
    Ok(compare(trials, rcf_sim, mujoco))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_trials_are_table_i_lf_rh_then_the_lateral_pushes() {
        let t = trials();
        assert_eq!(t.len(), 6 + 9);
        assert!(t[..6].iter().all(Trial::is_yaw));
        assert!(t[6..].iter().all(|t| !t.is_yaw()));
    }

    #[test]
    fn a_fall_on_one_engine_only_or_a_fifth_more_yaw_is_a_disagreement() {
        let t = trials()[0];
        let held = PushOutcome {
            fell: false,
            time_to_fall: None,
            max_roll: 0.0,
            max_pitch: 0.0,
            displacement: nalgebra::Vector3::zeros(),
            yaw_displacement: 0.5,
            trace: Vec::new(),
        };
        let fell = PushOutcome { fell: true, time_to_fall: Some(1.0), ..held.clone() };
        let close = PushOutcome { yaw_displacement: 0.55, ..held.clone() };
        let far = PushOutcome { yaw_displacement: 0.7, ..held.clone() };
        let row = |m: &PushOutcome| Row { trial: t, rcf_sim: held.clone(), mujoco: m.clone() };
        assert_eq!(disagreement(&row(&fell)), "held vs fell");
        assert_eq!(disagreement(&row(&close)), "");
        assert_eq!(disagreement(&row(&far)), "yaw +40 %");
        let md = markdown(&[row(&far)], "MuJoCo");
        assert!(md.contains("| yaw 100 N·m | PR on | held, 28.6° | held, 40.1° | yaw +40 % |"), "{md}");
    }
}
