//! The push experiments of `rcf reproduce`: each builds its trials for the push-trial engine
//! ([`crate::experiments`]), runs them in parallel on the [`Runner`]'s physics engine and names
//! their outcomes.

use super::results::{
    params, BeyondThePaper, HeldCount, Impulse, LateralPush, LateralPushes, Limits, NarrowStance, PairScan, PhaseScan,
    RollResponse, TableI, YawComparison, CONFIGS, TABLE_I,
};
use super::Runner;
use crate::closed_loop::{hyq_on_flat_ground, hyq_on_flat_ground_with, ClosedLoop};
use crate::engines::OnEngine;
use crate::experiments::{PushOutcome, PushSpec, Warmup};
use crate::limits::{physical_limits, LimitSetup};
use crate::view::{Replay, ReplayRecorder};
use anyhow::{ensure, Context, Result};
use rayon::prelude::*;
use rcf_control::controller::{Controller, ControllerParams};
use rcf_control::push_recovery::CaptureModel;
use rcf_sim::{Engine, SensorConfig, SimConfig};

/// One trial: a push from its own warm-up.
#[derive(Debug, Clone, Copy)]
struct PushJob {
    params: ControllerParams,
    config: SimConfig,
    spec: PushSpec,
    record: bool,
}

impl PushJob {
    /// With the default simulator configuration, no trace.
    fn new(params: ControllerParams, spec: PushSpec) -> Self {
        Self { params, config: SimConfig::default(), spec, record: false }
    }

    fn with_config(self, config: SimConfig) -> Self {
        Self { config, ..self }
    }

    fn recorded(self) -> Self {
        Self { record: true, ..self }
    }
}

/// A progress bar of `n` steps (hidden unless `on`).
pub(super) fn bar(n: usize, msg: &str, on: bool) -> indicatif::ProgressBar {
    let b = if on { indicatif::ProgressBar::new(n as u64) } else { indicatif::ProgressBar::hidden() };
    if let Ok(s) = indicatif::ProgressStyle::with_template("{msg:28} [{bar:30}] {pos}/{len} {elapsed}") {
        b.set_style(s.progress_chars("=> "));
    }
    b.set_message(msg.to_string());
    b
}

/// Runs the trials in parallel; the outcomes in the jobs' order.
fn run_pushes(jobs: &[PushJob], msg: &str, run: Runner) -> Result<Vec<PushOutcome>> {
    Ok(run_trials(jobs, msg, run)?.into_iter().map(|(o, _)| o).collect())
}

/// [`run_pushes`] with, for each recorded job, the 3D replay of its trial (from the push start).
fn run_trials(jobs: &[PushJob], msg: &str, run: Runner) -> Result<Vec<(PushOutcome, Option<Replay>)>> {
    let b = bar(jobs.len(), msg, run.progress);
    let out: Result<Vec<_>> = jobs
        .par_iter()
        .map(|j| {
            let r = run_trial(j, run);
            b.inc(1);
            r
        })
        .collect();
    b.finish_and_clear();
    out.with_context(|| format!("{msg}: a simulation step failed"))
}

/// One trial, on the runner's engine, from its own warm-up.
fn run_trial(j: &PushJob, run: Runner) -> Result<(PushOutcome, Option<Replay>)> {
    j.spec.validate()?;
    let start = hyq_on_flat_ground_with(j.params, j.config).context("warm-up: the robot on the ground")?;
    run.engine.run(start, j)
}

impl OnEngine for &PushJob {
    type Output = (PushOutcome, Option<Replay>);

    /// The trial on `cl`; a recorded one also records its replay (which only reads the closed
    /// loop, so the outcome is the same as without).
    fn run<E: Engine + Clone + Send + Sync>(self, cl: ClosedLoop<E>) -> Result<Self::Output> {
        let j = self;
        let warmup = Warmup::on(cl, j.spec.pair_leg)?;
        if !j.record {
            return Ok((warmup.push(&j.spec, false)?, None));
        }
        let mut recorder: Option<ReplayRecorder> = None;
        let mut failed: Option<anyhow::Error> = None;
        let outcome = warmup.push_watched(&j.spec, true, |cl| {
            let r = match recorder.as_mut() {
                Some(rec) => rec.record_if_due(cl),
                None => ReplayRecorder::new(cl, j.spec.observe).map(|rec| recorder = Some(rec)),
            };
            if let Err(e) = r {
                failed.get_or_insert(e);
            }
        })?;
        if let Some(e) = failed {
            return Err(e);
        }
        Ok((outcome, recorder.map(|r| r.finish("push trial"))))
    }
}

/// The jobs of a scan of lateral pushes with `params`: for each force, from LF/RH then RF/LH
/// (the order [`PairScan::new`] reads).
fn pair_scan_jobs(params: ControllerParams, config: SimConfig, forces: &[f64]) -> Vec<PushJob> {
    pair_scan_jobs_at(params, config, forces, 0.0)
}

/// [`pair_scan_jobs`] with each push starting `phase` of the gait cycle after its pair's swing
/// start ([`PushSpec::phase`]).
fn pair_scan_jobs_at(params: ControllerParams, config: SimConfig, forces: &[f64], phase: f64) -> Vec<PushJob> {
    forces
        .iter()
        .flat_map(|&f| {
            [0, 1].map(|pair_leg| PushJob::new(params, PushSpec { pair_leg, phase, ..PushSpec::lateral(f) }))
        })
        .map(|j| j.with_config(config))
        .collect()
}

/// The push phases of the phase scans ([`PhaseScan`]): every 1/16 of the cycle over the half
/// cycle from one pair's swing start to the other's (with both pairs, every instant of a trot's
/// cycle, each seen from both sides); the swing start and a quarter cycle for CI.
pub fn scan_phases(quick: bool) -> Vec<f64> {
    if quick {
        vec![0.0, 0.25]
    } else {
        (0..8).map(|k| k as f64 / 16.0).collect()
    }
}

/// The physical limits of a 1 s push on HyQ in its default stance and trot (the optimistic model
/// of [`crate::limits`]).
pub fn limits() -> Result<Limits> {
    let model = rcf_dynamics::hyq::model();
    let l = physical_limits(&model, &LimitSetup::hyq(&model)).context("computing the physical push limits")?;
    Ok(Limits {
        lateral_push_1s_n: l.lateral_push_1s_n,
        lateral_push_by_pair_n: l.lateral_push_by_pair_n,
        lateral_push_diagonal_n: l.lateral_push_diagonal_n,
        lateral_push_clamped_n: match (l.lateral_push_clamped_n, l.lateral_push_clamped_diagonal_n) {
            (Some(c), Some(d)) => [c, d],
            _ => anyhow::bail!("the physical limits: HyQ's setup has a step workspace, but no clamped limit came back"),
        },
        yaw_torque_1s_nm: l.yaw_torque_1s_nm,
    })
}

/// The forces of the lateral scans \[N\].
pub fn lateral_scan(quick: bool) -> Vec<f64> {
    if quick {
        vec![100.0, 200.0, 300.0]
    } else {
        (1..=12).map(|k| 50.0 * k as f64).collect()
    }
}

/// Table I: the paper's torques with push recovery on and off, with KA on and off from LF/RH's
/// swing start, and with KA on from RF/LH's.
pub fn table_i(quick: bool, run: Runner) -> Result<TableI> {
    let torques: Vec<f64> = if quick { vec![100.0] } else { TABLE_I.iter().map(|r| r.0).collect() };
    let variants = [(true, 0), (false, 0), (true, 1)]; // (KA, pair)
    let jobs: Vec<PushJob> = torques
        .iter()
        .flat_map(|&t| {
            variants.into_iter().flat_map(move |(ka, pair_leg)| {
                let y = PushSpec { pair_leg, ..PushSpec::yaw(t) };
                [PushJob::new(params(true, ka), y), PushJob::new(params(false, ka), y)]
            })
        })
        .collect();
    let o = run_pushes(&jobs, "Table I (yaw torque)", run)?;
    let mut table = TableI { lf_rh: Vec::new(), ka_off: Vec::new(), rf_lh: Vec::new() };
    // Per torque, per variant: PR on, PR off.
    for (&torque, runs) in torques.iter().zip(o.chunks_exact(2 * variants.len())) {
        let mut by_variant =
            runs.chunks_exact(2).map(|r| YawComparison { torque, pr_on: r[0].clone(), pr_off: r[1].clone() });
        table.lf_rh.extend(by_variant.next());
        table.ka_off.extend(by_variant.next());
        table.rf_lh.extend(by_variant.next());
    }
    Ok(table)
}

/// Fig. 6: the paper's lateral pushes in the three configurations, an unpushed control trial each,
/// the force scan of each, and 400 N with typical sensor noise over seeds at both pairs.
pub fn lateral_pushes(scan: &[f64], quick: bool, run: Runner) -> Result<LateralPushes> {
    let forces: Vec<f64> = if quick { vec![400.0] } else { vec![400.0, 500.0, 600.0] };
    let mut jobs: Vec<PushJob> = forces
        .iter()
        .flat_map(|&f| CONFIGS.map(|c| PushJob::new(c.params(), PushSpec::lateral(f)).recorded()))
        .collect();
    jobs.extend(CONFIGS.map(|c| PushJob::new(c.params(), PushSpec::lateral(0.0))));
    for c in &CONFIGS {
        jobs.extend(pair_scan_jobs(c.params(), SimConfig::default(), scan));
    }
    // The scans at the later phases (the first, the swing start, is the scan above).
    let phases = scan_phases(quick);
    for c in &CONFIGS {
        for &phase in &phases[1..] {
            jobs.extend(pair_scan_jobs_at(c.params(), SimConfig::default(), scan, phase));
        }
    }
    let (o, replays): (Vec<PushOutcome>, Vec<Option<Replay>>) =
        run_trials(&jobs, "Fig. 6 (lateral pushes)", run)?.into_iter().unzip();
    let (pushed, rest) = o.split_at(3 * forces.len());
    let (control, rest) = rest.split_at(3);
    let per_scan = 2 * scan.len();
    let (scans, later) = rest.split_at(3 * per_scan);
    let pushes = forces
        .iter()
        .zip(pushed.chunks_exact(3).zip(replays.chunks_exact(3)))
        .map(|(&force, (o, r))| LateralPush {
            force,
            outcomes: [o[0].clone(), o[1].clone(), o[2].clone()],
            replays: [r[0].clone(), r[1].clone(), r[2].clone()],
        })
        .collect();
    let scan_of = |c: usize| PairScan::new(scan, &scans[c * per_scan..(c + 1) * per_scan]);
    let per_config = (phases.len() - 1) * per_scan;
    let phase_scan_of = |c: usize| {
        let at_later =
            later[c * per_config..(c + 1) * per_config].chunks_exact(per_scan).map(|o| PairScan::new(scan, o));
        PhaseScan::new(phases.clone(), std::iter::once(scan_of(c)).chain(at_later).collect())
    };
    Ok(LateralPushes {
        pushes,
        control_fell: [0, 1, 2].map(|c| control[c].fell),
        scans: [scan_of(0), scan_of(1), scan_of(2)],
        phase_scans: [phase_scan_of(0), phase_scan_of(1), phase_scan_of(2)],
        noisy_400: noisy_400(quick, run)?,
    })
}

/// The paper's 400 N with typical sensor noise: near the workspace's limit the outcome depends on
/// small differences, so a count over seeds and both pairs, per configuration.
fn noisy_400(quick: bool, run: Runner) -> Result<[HeldCount; 3]> {
    let seeds: Vec<u64> = if quick { vec![1] } else { (1..=10).collect() };
    let mut jobs = Vec::new();
    for c in &CONFIGS {
        for &seed in &seeds {
            let cfg = SimConfig { sensors: SensorConfig::typical(), seed, ..SimConfig::default() };
            jobs.extend(pair_scan_jobs(c.params(), cfg, &[400.0]));
        }
    }
    let o = run_pushes(&jobs, "Fig. 6 (400 N, noisy sensors)", run)?;
    let per = 2 * seeds.len();
    Ok([0, 1, 2].map(|c| HeldCount::of(&o[c * per..(c + 1) * per])))
}

/// The narrow stance (legs parallel: feet under the hip joints): a scan of lateral pushes with
/// PR off, and Table I (from LF/RH, KA on), Fig. 6 and Fig. 7 again in that stance.
pub fn narrow_stance(quick: bool, run: Runner) -> Result<NarrowStance> {
    let model = rcf_dynamics::hyq::model();
    let legs = rcf_control::leg_ik::hyq_legs(&model).context("HyQ legs")?;
    // `stance_width` is each foot's distance from the centre line; under the hip joint it is the
    // hip's lateral position.
    let width = legs[0].hip.y.abs();
    let step = if quick { 60.0 } else { 20.0 };
    let forces: Vec<f64> = (1..=(300.0 / step) as usize).map(|k| step * k as f64).collect();
    let narrow = |p: ControllerParams| ControllerParams { stance_width: width, ..p };
    let jobs: Vec<PushJob> =
        forces.iter().map(|&f| PushJob::new(narrow(params(false, true)), PushSpec::lateral(f))).collect();
    let o = run_pushes(&jobs, "narrow stance (PR off)", run)?;
    let (scan, margin) = NarrowStance::scan(&forces, &o);
    Ok(NarrowStance {
        stance_width: width,
        scan,
        margin,
        table_i: narrow_table_i(quick, &narrow, run)?,
        pushes: fig6_pushes(quick, &narrow, run)?,
        roll_response: roll_response_with(&narrow, run)?,
    })
}

/// Table I's torques from LF/RH (KA on), PR on and off, with the parameters `adjust` makes.
fn narrow_table_i(
    quick: bool,
    adjust: &dyn Fn(ControllerParams) -> ControllerParams,
    run: Runner,
) -> Result<Vec<YawComparison>> {
    let torques: Vec<f64> = if quick { vec![100.0] } else { TABLE_I.iter().map(|r| r.0).collect() };
    let jobs: Vec<PushJob> = torques
        .iter()
        .flat_map(|&t| [true, false].map(|pr| PushJob::new(adjust(params(pr, true)), PushSpec::yaw(t))))
        .collect();
    let o = run_pushes(&jobs, "narrow stance: Table I", run)?;
    Ok(torques
        .iter()
        .zip(o.chunks_exact(2))
        .map(|(&torque, r)| YawComparison { torque, pr_on: r[0].clone(), pr_off: r[1].clone() })
        .collect())
}

/// Fig. 6's pushes in the three configurations, with the parameters `adjust` makes (no traces).
fn fig6_pushes(
    quick: bool,
    adjust: &dyn Fn(ControllerParams) -> ControllerParams,
    run: Runner,
) -> Result<Vec<LateralPush>> {
    let forces: Vec<f64> = if quick { vec![400.0] } else { vec![400.0, 500.0, 600.0] };
    let jobs: Vec<PushJob> =
        forces.iter().flat_map(|&f| CONFIGS.map(|c| PushJob::new(adjust(c.params()), PushSpec::lateral(f)))).collect();
    let o = run_pushes(&jobs, "narrow stance: Fig. 6", run)?;
    Ok(forces
        .iter()
        .zip(o.chunks_exact(3))
        .map(|(&force, o)| LateralPush {
            force,
            outcomes: [o[0].clone(), o[1].clone(), o[2].clone()],
            replays: [None, None, None],
        })
        .collect())
}

/// Fig. 7: the roll response to one lateral push, PR on and off (KA on), with traces.
pub fn roll_response(run: Runner) -> Result<RollResponse> {
    roll_response_with(&|p| p, run)
}

/// [`roll_response`] with the parameters `adjust` makes.
fn roll_response_with(adjust: &dyn Fn(ControllerParams) -> ControllerParams, run: Runner) -> Result<RollResponse> {
    let force = 200.0;
    let jobs = [true, false].map(|pr| PushJob::new(adjust(params(pr, true)), PushSpec::lateral(force)).recorded());
    let mut o = run_trials(&jobs, "Fig. 7 (roll response)", run)?.into_iter();
    let (Some((pr_on, on)), Some((pr_off, off))) = (o.next(), o.next()) else {
        anyhow::bail!("Fig. 7: expected two trials");
    };
    Ok(RollResponse { force, pr_on, pr_off, replays: [on, off] })
}

/// The full controller with the stiff-stance capture point.
fn stiff() -> ControllerParams {
    let mut p = params(true, true);
    p.push_recovery.model = CaptureModel::StiffStance;
    p
}

/// The full controller with the paper's capture point alone: velocity-only (Eqs. 28–29, no
/// sustained-push term) and lateral and yaw only (no sagittal point).
fn paper_capture_point() -> ControllerParams {
    let mut p = params(true, true);
    p.push_recovery.disturbance_tau = None;
    p.push_recovery.sagittal_capture = false;
    p
}

/// Beyond the paper: short impulses, the stiff-stance capture point (lateral scan and 100 N·m of
/// yaw), the paper's capture point alone (lateral scan and Table I's torques from LF/RH), the
/// lateral scan on grippier ground (μ = 2), and the standing robot's lateral stiffness.
pub fn beyond_the_paper(scan: &[f64], quick: bool, run: Runner) -> Result<BeyondThePaper> {
    let impulses: Vec<f64> = if quick { vec![40.0] } else { vec![20.0, 40.0, 60.0, 80.0] };
    let mut jobs: Vec<PushJob> = impulses
        .iter()
        .flat_map(|&j| {
            let s = PushSpec { duration: 0.1, ..PushSpec::lateral(j / 0.1) };
            [params(false, true), params(true, true), stiff()].map(|p| PushJob::new(p, s))
        })
        .collect();
    jobs.extend(pair_scan_jobs(stiff(), SimConfig::default(), scan));
    jobs.push(PushJob::new(stiff(), PushSpec::yaw(100.0)));
    jobs.extend(pair_scan_jobs(paper_capture_point(), SimConfig::default(), scan));
    let torques: Vec<f64> = if quick { vec![TABLE_I[0].0] } else { TABLE_I.iter().map(|t| t.0).collect() };
    jobs.extend(torques.iter().map(|&t| PushJob::new(paper_capture_point(), PushSpec::yaw(t))));
    let o = run_pushes(&jobs, "impulses, stiff-stance and paper's PR", run)?;
    let (impulse_o, rest) = o.split_at(3 * impulses.len());
    let (scan_o, rest) = rest.split_at(2 * scan.len());
    let (yaw_o, rest) = rest.split_at(1);
    let (paper_scan_o, paper_yaw_o) = rest.split_at(2 * scan.len());

    let mut grippy = SimConfig::default();
    grippy.contact.friction = 2.0;
    let jobs: Vec<PushJob> =
        [false, true].iter().flat_map(|&pr| pair_scan_jobs(params(pr, true), grippy, scan)).collect();
    let g = run_pushes(&jobs, "lateral scan at μ = 2", run)?;
    let (g_off, g_on) = g.split_at(2 * scan.len());

    Ok(BeyondThePaper {
        impulses: impulses
            .iter()
            .zip(impulse_o.chunks_exact(3))
            .map(|(&impulse, o)| Impulse { impulse, held: [!o[0].fell, !o[1].fell, !o[2].fell] })
            .collect(),
        stiff_scan: PairScan::new(scan, scan_o),
        stiff_yaw_100: yaw_o[0].clone(),
        paper_scan: PairScan::new(scan, paper_scan_o),
        paper_yaw: torques.iter().zip(paper_yaw_o).map(|(&t, o)| (t, o.clone())).collect(),
        grippy: [PairScan::new(scan, g_off), PairScan::new(scan, g_on)],
        standing_stiffness: standing_lateral_stiffness(run)?,
        leg_lateral_stiffness: Controller::new(rcf_dynamics::hyq::model(), ControllerParams::default())
            .context("the default controller")?
            .nominal_stance()
            .leg_lateral_stiffness,
    })
}

/// The standing robot's response to a sustained lateral force at the trunk origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralResponse {
    /// The force \[N\] (world +y, from 3.5 s).
    pub force: f64,
    /// The trunk's lateral displacement from 3 s to 6 s \[m\].
    pub displacement: f64,
    /// The trunk's roll change over the same time \[rad\].
    pub roll_change: f64,
    /// A foot was slipping at 6 s.
    pub slipping: bool,
}

impl LateralResponse {
    /// The net lateral stiffness `force / displacement` \[N/m\].
    pub fn stiffness(&self) -> f64 {
        self.force / self.displacement
    }
}

/// The standing robot (four feet, default controller) under a lateral force `force` \[N\] at the
/// trunk origin from 3.5 s on the runner's engine: the trunk's displacement from 3 s to 6 s.
pub fn standing_lateral_response(force: f64, run: Runner) -> Result<LateralResponse> {
    run.engine.run(hyq_on_flat_ground(ControllerParams::default())?, StandingPush(force))
}

/// [`standing_lateral_response`]'s work.
struct StandingPush(f64);

impl OnEngine for StandingPush {
    type Output = LateralResponse;

    fn run<E: Engine + Clone + Send + Sync>(self, mut cl: ClosedLoop<E>) -> Result<LateralResponse> {
        use rcf_sim::{Disturbance, Start};
        let force = self.0;
        cl.run_and_measure(3.0, 3.0)?;
        let (y0, r0) = (cl.world.truth().base_position.y, cl.world.truth().base_orientation.euler_angles().0);
        let f = nalgebra::Vector3::new(0.0, force, 0.0);
        let d = Disturbance::force("trunk", nalgebra::Vector3::zeros(), f, Start::At(3.5), 10.0);
        cl.world.add_disturbance(d)?;
        cl.run_and_measure(6.0, 6.0)?;
        let t = cl.world.truth();
        Ok(LateralResponse {
            force,
            displacement: t.base_position.y - y0,
            roll_change: t.base_orientation.euler_angles().0 - r0,
            slipping: t.contacts.iter().any(|c| c.slipping),
        })
    }
}

/// The standing robot's net lateral stiffness on four feet \[N/m\]: 50 N
/// ([`standing_lateral_response`]).
pub fn standing_lateral_stiffness(run: Runner) -> Result<f64> {
    let r = standing_lateral_response(50.0, run)?;
    ensure!(r.displacement > 1e-6, "standing stiffness: the trunk did not move ({} m)", r.displacement);
    Ok(r.stiffness())
}
