//! `rcf reproduce`: the paper's simulated experiments (Sec. V-A, Figs. 4, 6, 7, 8, Table I) with
//! one default parameter set, written to `DIR/report.md` with SVG figures, and a summary table
//! "paper vs measured".
//!
//! Every trial is independent and deterministic; the trials of an experiment run in parallel
//! (`rayon`), so the results do not depend on the number of threads.

use crate::closed_loop::hyq_on;
use crate::experiments::{push_once_with, PushOutcome, PushSpec};
use crate::plot::{plot, Extras, Segment, Segments, Series};
use anyhow::{Context, Result};
use rayon::prelude::*;
use rcf_control::controller::{Command, ControllerParams};
use rcf_control::output_filter::StepDepthMode;
use rcf_control::push_recovery::{capture_time, CaptureModel};
use rcf_sim::terrain::{Aabb, RoughConfig};
use rcf_sim::{SimConfig, Terrain};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What to run and where to write.
#[derive(Debug, Clone)]
pub struct Options {
    /// Reduced sizes (fewer seeds, shorter runs, coarser scans) for CI.
    pub quick: bool,
    /// Output directory (created).
    pub out: PathBuf,
    /// Show progress bars.
    pub progress: bool,
}

/// One row of the summary: what the paper reports, what we measured, whether they agree.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Experiment and condition.
    pub experiment: String,
    /// The paper's result.
    pub paper: String,
    /// Ours.
    pub measured: String,
    /// The paper's claim holds in our measurement.
    pub matches: bool,
}

/// The measured results, for the report and for tests.
#[derive(Debug, Clone, Default)]
pub struct Results {
    /// Table I: (torque \[N·m\], PR on outcome, PR off outcome).
    pub yaw: Vec<(f64, PushOutcome, PushOutcome)>,
    /// Table I with the kinematic adjustment off: (torque \[N·m\], PR on, PR off).
    pub yaw_ka_off: Vec<(f64, PushOutcome, PushOutcome)>,
    /// Table I with the torque from the start of swing of the other pair, RF/LH (KA on).
    pub yaw_pair1: Vec<(f64, PushOutcome, PushOutcome)>,
    /// Lateral pushes: (force \[N\], \[PR+KA, PR only, neither\] outcomes).
    pub lateral: Vec<(f64, [PushOutcome; 3])>,
    /// Each configuration's unpushed control trial fell.
    pub control_fell: [bool; 3],
    /// For each configuration, the largest force of the scan up to which every push was held at
    /// both diagonal pairs' swing start \[N\] (0: the smallest already fell).
    pub lateral_margin: [f64; 3],
    /// The forces of the lateral scan \[N\].
    pub scan: Vec<f64>,
    /// For each configuration, (pushes held, pushes tried) over the scan at both pairs.
    pub lateral_held: [(usize, usize); 3],
    /// Per configuration and pair (LF/RH, RF/LH): every push of the scan held up to \[N\].
    pub lateral_margin_pair: [[f64; 2]; 3],
    /// The 400 N push with typical sensor noise over several seeds at both pairs, per
    /// configuration: (held, tried).
    pub noisy_400: [(usize, usize); 3],
    /// Length of each rough-terrain walk \[s\].
    pub walk_time: f64,
    /// Narrow stance: each foot's distance from the centre line \[m\].
    pub narrow_stance_width: f64,
    /// Narrow stance, PR off: the scan (force, held).
    pub narrow_scan: Vec<(f64, bool)>,
    /// Narrow stance: the largest force up to which every push of the scan was held \[N\].
    pub narrow_margin: f64,
    /// Fig. 7: the push force \[N\] and (PR on, PR off) outcomes with traces.
    pub roll_response: (f64, PushOutcome, PushOutcome),
    /// Rough terrain: per seed, (adaptive, fixed) runs.
    pub rough: Vec<(u64, RoughRun, RoughRun)>,
    /// Fig. 4: LF's step depth at its first touchdown on the 5 cm step \[m\] (None: never reached).
    pub step_z_td: Option<f64>,
    /// Beyond the paper: short lateral impulses (0.1 s) — (impulse \[N·s\], held with \[PR off,
    /// PR with the paper's capture point, PR with the stiff-stance capture point\]).
    pub impulses: Vec<(f64, [bool; 3])>,
    /// Beyond the paper: the 1 s lateral-push margin with the stiff-stance capture point and KA \[N\].
    pub stiff_margin: f64,
    /// Beyond the paper: (held, tried) over the scan with the stiff-stance capture point.
    pub stiff_held: (usize, usize),
    /// Beyond the paper: 100 N·m of yaw torque with the stiff-stance capture point.
    pub stiff_yaw_100: PushOutcome,
    /// Beyond the paper: the lateral scan at μ = 2, \[PR off, PR + KA\]: (every push held up to \[N\],
    /// (held, tried)).
    pub grippy: [(f64, (usize, usize)); 2],
    /// Beyond the paper: the standing robot's net lateral stiffness (four feet) \[N/m\].
    pub standing_stiffness: f64,
}

/// One rough-terrain walk.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RoughRun {
    /// The trunk fell.
    pub fell: bool,
    /// Largest forward position of the trunk reached \[m\].
    pub max_x: f64,
    /// Trunk (t, x, y) every 50 ms \[s, m, m\].
    pub path: Vec<(f64, f64, f64)>,
}

/// The whole output.
#[derive(Debug, Clone)]
pub struct Report {
    /// Summary rows.
    pub rows: Vec<Row>,
    /// Raw results.
    pub results: Results,
    /// Path of the written report.
    pub report_path: PathBuf,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// The paper's Table I (yaw displacement \[deg\], PR on / off) for 100, 200, 300 N·m.
pub const TABLE_I: [(f64, f64, f64); 3] = [(100.0, 23.5, 31.5), (200.0, 47.0, 60.2), (300.0, 60.7, 85.4)];

fn params(pr: bool, ka: bool) -> ControllerParams {
    let mut p = ControllerParams::default();
    p.push_recovery.enabled = pr;
    p.kinematic_adjustment = ka;
    p
}

/// The three configurations of Fig. 6: (label, push recovery, kinematic adjustment).
pub const CONFIGS: [(&str, bool, bool); 3] =
    [("PR + KA", true, true), ("PR only", true, false), ("neither", false, false)];

fn bar(n: usize, msg: &str, on: bool) -> indicatif::ProgressBar {
    let b = if on { indicatif::ProgressBar::new(n as u64) } else { indicatif::ProgressBar::hidden() };
    if let Ok(s) = indicatif::ProgressStyle::with_template("{msg:28} [{bar:30}] {pos}/{len} {elapsed}") {
        b.set_style(s.progress_chars("=> "));
    }
    b.set_message(msg.to_string());
    b
}

fn run_pushes(jobs: &[(ControllerParams, PushSpec, bool)], msg: &str, progress: bool) -> Result<Vec<PushOutcome>> {
    let jobs: Vec<_> = jobs.iter().map(|&(p, s, r)| (p, SimConfig::default(), s, r)).collect();
    run_pushes_with(&jobs, msg, progress)
}

fn run_pushes_with(
    jobs: &[(ControllerParams, SimConfig, PushSpec, bool)],
    msg: &str,
    progress: bool,
) -> Result<Vec<PushOutcome>> {
    let b = bar(jobs.len(), msg, progress);
    let out: Result<Vec<PushOutcome>> = jobs
        .par_iter()
        .map(|(p, c, s, rec)| {
            let r = push_once_with(*p, *c, s, *rec);
            b.inc(1);
            r
        })
        .collect();
    b.finish_and_clear();
    out.with_context(|| format!("{msg}: a simulation step failed"))
}

/// The largest force of an increasing scan up to which every push was held (0 if the first fell).
pub fn margin(scan: &[(f64, bool)]) -> f64 {
    let mut m = 0.0;
    for &(f, held) in scan {
        if !held {
            break;
        }
        m = f;
    }
    m
}

/// One rough-terrain walk: the paper's Fig. 8 gait (H_s = L_s = 0.12 m, D_f 0.55, 0.35 m/s, no
/// heading control) for `walk_time` seconds after standing up.
pub fn rough_walk(seed: u64, adaptive: bool, walk_time: f64) -> Result<(RoughRun, Vec<Aabb>)> {
    let cfg = RoughConfig::default();
    let terrain = Terrain::rough(seed, &cfg).context("rough terrain")?;
    let boxes = match &terrain {
        Terrain::Boxes(b) => b.boxes().to_vec(),
        _ => Vec::new(),
    };
    let mut p = ControllerParams::default();
    p.filter.mode = if adaptive { StepDepthMode::Adaptive } else { StepDepthMode::Fixed };
    let mut cl = hyq_on(terrain, p, SimConfig::default());
    cl.run_and_measure(2.0, 2.0)?;
    let c = Command {
        walk: true,
        forward_velocity: 0.35,
        step_height: 0.12,
        duty_factor: 0.55,
        step_frequency_hz: 0.35 * 0.55 / 0.12,
        ..Command::default()
    };
    cl.controller.set_command(c).context("rough-terrain command")?;
    let mut run = RoughRun::default();
    let t0 = cl.world.time();
    let mut k = 0usize;
    while cl.world.time() < t0 + walk_time - 1e-12 {
        cl.step()?;
        k += 1;
        let t = cl.world.truth();
        run.max_x = run.max_x.max(t.base_position.x);
        if k % 50 == 0 {
            run.path.push((cl.world.time() - t0, t.base_position.x, t.base_position.y));
        }
        if crate::closed_loop::has_fallen(t) {
            run.fell = true;
            break;
        }
    }
    Ok((run, boxes))
}

/// The standing robot's net lateral stiffness on four feet \[N/m\]: a 50 N lateral force at the trunk
/// origin from 3.5 s, the trunk's displacement at 6 s.
pub fn standing_lateral_stiffness() -> Result<f64> {
    use rcf_sim::{Axes, Disturbance, DisturbanceKind, Start};
    let mut cl = crate::closed_loop::hyq_on_flat_ground(ControllerParams::default());
    cl.run_and_measure(3.0, 3.0)?;
    let y0 = cl.world.truth().base_position.y;
    let f = 50.0;
    let kind = DisturbanceKind::Force { force: nalgebra::Vector3::new(0.0, f, 0.0), point: nalgebra::Vector3::zeros() };
    cl.world.add_disturbance(Disturbance {
        body: "trunk".into(),
        kind,
        axes: Axes::World,
        start: Start::At(3.5),
        duration: 10.0,
    })?;
    cl.run_and_measure(6.0, 6.0)?;
    let dy = cl.world.truth().base_position.y - y0;
    anyhow::ensure!(dy > 1e-6, "standing stiffness: the trunk did not move ({dy} m)");
    Ok(f / dy)
}

/// Fig. 4's curves: the primitive (x̄, z̄) and the filter output, and LF's z_td at its first
/// touchdown on the step \[m\].
pub type StepCurves = (Vec<(f64, f64)>, Vec<(f64, f64)>, Option<f64>);

/// Fig. 4: the LF foot's primitive (ellipse) and filtered (cut) trajectories walking onto a 5 cm
/// step at 0.2 m/s.
pub fn step_trajectories() -> Result<StepCurves> {
    let step = Aabb::on_floor(0.75, 4.0, -1.5, 1.5, 0.0, 0.05);
    let terrain = Terrain::boxes(0.0, vec![step]).context("step terrain")?;
    let mut cl = hyq_on(terrain, ControllerParams::default(), SimConfig::default());
    cl.run_and_measure(2.0, 2.0)?;
    let c = Command { walk: true, forward_velocity: 0.2, ..Command::default() };
    cl.controller.set_command(c).context("step command")?;
    let lf = cl.world.contact_index("lf_foot").context("no lf_foot")?;
    let (mut prim, mut filt) = (Vec::new(), Vec::new());
    let mut was_down = true;
    let mut z_td = None;
    let l_s = 0.2 * c.duty_factor / c.step_frequency_hz;
    while cl.world.time() < 2.0 + 6.0 {
        cl.step()?;
        let s = &cl.controller.state;
        let f = &s.filters[0];
        if cl.world.time() > 5.0 {
            prim.push((s.cpg.state.u[0] * l_s / 2.0, s.cpg.state.w[0] * c.step_height));
            filt.push((f.pos.x, f.pos.z));
        }
        if f.touched_down && !was_down && z_td.is_none() && cl.world.truth().contacts[lf].point.x > 0.72 {
            z_td = Some(f.z_td);
        }
        was_down = f.touched_down;
    }
    Ok((prim, filt, z_td))
}

/// Static limits of a sustained lateral push for the push-recovery workspace (see the report's
/// "What the physics allows").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushBounds {
    /// Height of the push and of the CoM above the ground \[m\].
    pub h: f64,
    /// Largest shift of the middle of a diagonal pair toward the push \[m\].
    pub d_diag: f64,
    /// The push the shifted diagonal balances statically, `m g d / h` \[N\].
    pub f_static_diag: f64,
    /// Estimated largest 1 s push that can still be caught afterwards with that shift,
    /// `F_static (1 + τ / T)`, `τ = √(h/g)`, `T` = 1 s (a LIP estimate) \[N\].
    pub f_1s_diag: f64,
    /// The outer feet stepped out fully: their distance from the centre line \[m\].
    pub d_outer: f64,
    /// The push four feet with the outer pair stepped out balance statically \[N\].
    pub f_static_outer: f64,
}

/// [`PushBounds`] for controller parameters `p`, robot mass `m` \[kg\] and gravity `g` \[m/s²\]. Two
/// diagonal feet cannot make a moment about the line through them: a sustained lateral push F at
/// height h needs the support line `F h / (m g)` beside the CoM. The outer foot can step out by
/// `max_offset`, the inner one in by `max_offset` or until it is `min_midline_distance` from the
/// centre line.
pub fn push_bounds(p: &ControllerParams, m: f64, g: f64) -> PushBounds {
    let pr = &p.push_recovery;
    let h = p.stance_height + rcf_dynamics::hyq::FOOT_RADIUS;
    let outer = pr.max_offset;
    let inner = pr.max_offset.min((p.stance_width - pr.min_midline_distance).max(0.0));
    let d_diag = (outer + inner) / 2.0;
    let f_static_diag = m * g * d_diag / h;
    let tau = (h / g).sqrt();
    let d_outer = p.stance_width + pr.max_offset;
    PushBounds {
        h,
        d_diag,
        f_static_diag,
        f_1s_diag: f_static_diag * (1.0 + tau / 1.0),
        d_outer,
        f_static_outer: m * g * d_outer / h,
    }
}

fn frac((a, b): (usize, usize)) -> String {
    format!("{a}/{b}")
}

fn yaw_txt(o: Option<&PushOutcome>) -> String {
    match o {
        Some(o) => format!("{:.1}°{}", o.yaw_displacement.abs().to_degrees(), if o.fell { " (fell)" } else { "" }),
        None => "not run".into(),
    }
}

fn deg(x: f64) -> f64 {
    x.to_degrees()
}

fn outcome_text(o: &PushOutcome) -> &'static str {
    if o.fell {
        "fell"
    } else {
        "held"
    }
}

/// Runs every experiment and writes the report.
pub fn reproduce(opts: &Options) -> Result<Report> {
    let start = std::time::Instant::now();
    std::fs::create_dir_all(&opts.out).with_context(|| format!("creating {}", opts.out.display()))?;
    let mut res = Results::default();
    let quick = opts.quick;

    // Table I: yaw torques.
    let torques: Vec<f64> = if quick { vec![100.0] } else { TABLE_I.iter().map(|r| r.0).collect() };
    let jobs: Vec<_> = torques
        .iter()
        .flat_map(|&t| {
            // (KA, pair): the paper's pair with KA on and off, then the other pair with KA on.
            [(true, 0), (false, 0), (true, 1)].map(|(ka, pair_leg)| {
                let y = PushSpec { pair_leg, ..PushSpec::yaw(t) };
                [(params(true, ka), y, false), (params(false, ka), y, false)]
            })
        })
        .flatten()
        .collect();
    let o = run_pushes(&jobs, "Table I (yaw torque)", opts.progress)?;
    let pick = |k: usize| -> Vec<(f64, PushOutcome, PushOutcome)> {
        torques.iter().enumerate().map(|(i, &t)| (t, o[6 * i + 2 * k].clone(), o[6 * i + 2 * k + 1].clone())).collect()
    };
    res.yaw = pick(0);
    res.yaw_ka_off = pick(1);
    res.yaw_pair1 = pick(2);

    // Fig. 6: lateral pushes in three configurations, plus an unpushed control trial each, plus
    // a force scan for each configuration's margin.
    let forces: Vec<f64> = if quick { vec![400.0] } else { vec![400.0, 500.0, 600.0] };
    let scan: Vec<f64> = if quick { vec![100.0, 200.0, 300.0] } else { (1..=12).map(|k| 50.0 * k as f64).collect() };
    let mut jobs = Vec::new();
    for &f in &forces {
        for &(_, pr, ka) in &CONFIGS {
            jobs.push((params(pr, ka), PushSpec::lateral(f), true));
        }
    }
    for &(_, pr, ka) in &CONFIGS {
        jobs.push((params(pr, ka), PushSpec::lateral(0.0), false));
    }
    for &(_, pr, ka) in &CONFIGS {
        for &f in &scan {
            for pair_leg in [0, 1] {
                jobs.push((params(pr, ka), PushSpec { pair_leg, ..PushSpec::lateral(f) }, false));
            }
        }
    }
    let o = run_pushes(&jobs, "Fig. 6 (lateral pushes)", opts.progress)?;
    res.scan = scan.clone();
    let nf = forces.len() * 3;
    res.lateral = forces.iter().enumerate().map(|(i, &f)| (f, [0, 1, 2].map(|c| o[3 * i + c].clone()))).collect();
    res.control_fell = [0, 1, 2].map(|c| o[nf + c].fell);
    for c in 0..3 {
        let base = nf + 3 + c * 2 * scan.len();
        let held = |k: usize, pair: usize| !o[base + 2 * k + pair].fell;
        let s: Vec<(f64, bool)> = scan.iter().enumerate().map(|(k, &f)| (f, held(k, 0) && held(k, 1))).collect();
        res.lateral_margin[c] = margin(&s);
        for pair in [0, 1] {
            let sp: Vec<(f64, bool)> = scan.iter().enumerate().map(|(k, &f)| (f, held(k, pair))).collect();
            res.lateral_margin_pair[c][pair] = margin(&sp);
        }
        res.lateral_held[c] =
            ((0..scan.len()).map(|k| held(k, 0) as usize + held(k, 1) as usize).sum(), 2 * scan.len());
    }

    // The paper's 400 N with typical sensor noise: near the workspace's limit the outcome depends on
    // small differences, so a count over seeds and both pairs.
    let seeds: Vec<u64> = if quick { vec![1] } else { (1..=10).collect() };
    let mut jobs = Vec::new();
    for &(_, pr, ka) in &CONFIGS {
        for &seed in &seeds {
            let cfg = SimConfig { sensors: rcf_sim::SensorConfig::typical(), seed, ..SimConfig::default() };
            for pair_leg in [0, 1] {
                jobs.push((params(pr, ka), cfg, PushSpec { pair_leg, ..PushSpec::lateral(400.0) }, false));
            }
        }
    }
    let o = run_pushes_with(&jobs, "Fig. 6 (400 N, noisy sensors)", opts.progress)?;
    let per = 2 * seeds.len();
    res.noisy_400 = [0, 1, 2].map(|c| (o[c * per..(c + 1) * per].iter().filter(|x| !x.fell).count(), per));

    // Narrow stance (legs parallel: feet under the hip joints), PR off.
    let model = rcf_dynamics::hyq::model();
    let legs = rcf_control::leg_ik::hyq_legs(&model).context("HyQ legs")?;
    // `stance_width` is each foot's distance from the centre line; under the hip joint it is the
    // hip's lateral position.
    let parallel_width = legs[0].hip.y.abs();
    res.narrow_stance_width = parallel_width;
    let step = if quick { 60.0 } else { 20.0 };
    let nscan: Vec<f64> = (1..=(300.0 / step) as usize).map(|k| step * k as f64).collect();
    let jobs: Vec<_> = nscan
        .iter()
        .map(|&f| {
            let mut p = params(false, true);
            p.stance_width = parallel_width;
            (p, PushSpec::lateral(f), false)
        })
        .collect();
    let o = run_pushes(&jobs, "narrow stance (PR off)", opts.progress)?;
    res.narrow_scan = nscan.iter().zip(&o).map(|(&f, o)| (f, !o.fell)).collect();
    res.narrow_margin = margin(&res.narrow_scan);

    // Beyond the paper: short impulses, and the stiff-stance capture point.
    let stiff = || {
        let mut p = params(true, true);
        p.push_recovery.model = CaptureModel::StiffStance;
        p
    };
    let impulses: Vec<f64> = if quick { vec![40.0] } else { vec![20.0, 40.0, 60.0, 80.0] };
    let mut jobs = Vec::new();
    for &j in &impulses {
        let s = PushSpec { duration: 0.1, ..PushSpec::lateral(j / 0.1) };
        jobs.push((params(false, true), s, false));
        jobs.push((params(true, true), s, false));
        jobs.push((stiff(), s, false));
    }
    for &f in &scan {
        for pair_leg in [0, 1] {
            jobs.push((stiff(), PushSpec { pair_leg, ..PushSpec::lateral(f) }, false));
        }
    }
    jobs.push((stiff(), PushSpec::yaw(100.0), false));
    let o = run_pushes(&jobs, "impulses, stiff-stance PR", opts.progress)?;
    res.stiff_yaw_100 = o[o.len() - 1].clone();
    res.impulses = impulses.iter().enumerate().map(|(k, &j)| (j, [0, 1, 2].map(|c| !o[3 * k + c].fell))).collect();
    let ni = 3 * impulses.len();
    let held = |k: usize, pair: usize| !o[ni + 2 * k + pair].fell;
    let s: Vec<(f64, bool)> = scan.iter().enumerate().map(|(k, &f)| (f, held(k, 0) && held(k, 1))).collect();
    res.stiff_margin = margin(&s);
    res.stiff_held = ((0..scan.len()).map(|k| held(k, 0) as usize + held(k, 1) as usize).sum(), 2 * scan.len());

    // Beyond the paper: the same lateral scan on grippier ground (μ = 2), PR off and PR + KA.
    let mut grippy = SimConfig::default();
    grippy.contact.friction = 2.0;
    let mut jobs = Vec::new();
    for pr in [false, true] {
        for &f in &scan {
            for pair_leg in [0, 1] {
                jobs.push((params(pr, true), grippy, PushSpec { pair_leg, ..PushSpec::lateral(f) }, false));
            }
        }
    }
    let o = run_pushes_with(&jobs, "lateral scan at μ = 2", opts.progress)?;
    for c in 0..2 {
        let base = c * 2 * scan.len();
        let held = |k: usize, pair: usize| !o[base + 2 * k + pair].fell;
        let s: Vec<(f64, bool)> = scan.iter().enumerate().map(|(k, &f)| (f, held(k, 0) && held(k, 1))).collect();
        res.grippy[c] =
            (margin(&s), ((0..scan.len()).map(|k| held(k, 0) as usize + held(k, 1) as usize).sum(), 2 * scan.len()));
    }

    // Fig. 7: the roll response to one lateral push, PR on and off.
    let f7 = 200.0;
    let jobs = [(params(true, true), PushSpec::lateral(f7), true), (params(false, true), PushSpec::lateral(f7), true)];
    let o = run_pushes(&jobs, "Fig. 7 (roll response)", opts.progress)?;
    res.roll_response = (f7, o[0].clone(), o[1].clone());

    // Fig. 8: rough terrain, adaptive vs fixed step depth.
    let seeds: Vec<u64> = if quick { vec![1, 2] } else { (1..=5).collect() };
    let walk_time = if quick { 8.0 } else { 20.0 };
    res.walk_time = walk_time;
    let jobs: Vec<(u64, bool)> = seeds.iter().flat_map(|&s| [(s, true), (s, false)]).collect();
    let b = bar(jobs.len() + 1, "Fig. 8 (rough terrain), Fig. 4", opts.progress);
    let walks: Result<Vec<(RoughRun, Vec<Aabb>)>> = jobs
        .par_iter()
        .map(|&(s, a)| {
            let r = rough_walk(s, a, walk_time);
            b.inc(1);
            r
        })
        .collect();
    let walks = walks?;
    let (prim, filt, z_td) = step_trajectories()?;
    res.standing_stiffness = standing_lateral_stiffness()?;
    b.finish_and_clear();
    res.step_z_td = z_td;
    res.rough =
        seeds.iter().enumerate().map(|(i, &s)| (s, walks[2 * i].0.clone(), walks[2 * i + 1].0.clone())).collect();

    // Figures.
    let out = &opts.out;
    figures(out, &res, &walks[0].1, &prim, &filt)?;
    let rows = summary_rows(&res, quick);
    let md = markdown(&res, &rows, opts, parallel_width, start.elapsed().as_secs_f64());
    let report_path = out.join("report.md");
    std::fs::write(&report_path, md).with_context(|| format!("writing {}", report_path.display()))?;
    Ok(Report { rows, results: res, report_path, seconds: start.elapsed().as_secs_f64() })
}

fn figures(out: &Path, res: &Results, boxes: &[Aabb], prim: &[(f64, f64)], filt: &[(f64, f64)]) -> Result<()> {
    // Fig. 6: the trunk's z axis every 50 ms, drawn at (lateral displacement, height).
    for (f, o) in &res.lateral {
        let groups: Vec<Vec<Segment>> = o
            .iter()
            .map(|o| {
                let y0 = o.trace.first().map(|s| s.position.y).unwrap_or(0.0);
                o.trace
                    .iter()
                    .step_by(5)
                    .take_while(|s| s.t <= 2.5)
                    .map(|s| {
                        let (y, z) = (s.position.y - y0, s.position.z);
                        ((y, z), (y + 0.15 * s.z_axis.y, z + 0.15 * s.z_axis.z))
                    })
                    .collect()
            })
            .collect();
        let segs: Vec<Segments> = CONFIGS
            .iter()
            .zip(&groups)
            .zip(o)
            .map(|((c, g), o)| Segments { label: leak(format!("{} ({})", c.0, outcome_text(o))), segments: g })
            .collect();
        plot(
            &out.join(format!("fig6_lateral_{f:.0}N.svg")),
            &format!("Lateral push {f:.0} N for 1 s: trunk z axis every 50 ms (first 2.5 s)"),
            "lateral displacement [m]",
            "trunk height [m]",
            &[],
            &Extras { rects: &[], segments: &segs },
        )?;
    }
    // Fig. 7: roll vs time.
    let (f7, on, off) = &res.roll_response;
    let roll = |o: &PushOutcome| o.trace.iter().map(|s| (s.t, deg(s.rpy.x))).collect::<Vec<_>>();
    let (r_on, r_off) = (roll(on), roll(off));
    let force: Vec<(f64, f64)> = vec![(0.0, 0.0), (0.0, f7 / 10.0), (1.0, f7 / 10.0), (1.0, 0.0), (4.0, 0.0)];
    plot(
        &out.join("fig7_roll.svg"),
        &format!("Roll response to a {f7:.0} N lateral push for 1 s"),
        "time since push start [s]",
        "roll [deg]; push force [10 N]",
        &[
            Series { label: leak(format!("PR on ({})", outcome_text(on))), points: &r_on },
            Series { label: leak(format!("PR off ({})", outcome_text(off))), points: &r_off },
            Series { label: "push force / 10 [N]", points: &force },
        ],
        &Extras::default(),
    )?;
    // Fig. 8: x(t), y(t) and the bird's-eye view.
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let mut xy = Vec::new();
    let mut labels = Vec::new();
    for (seed, a, f) in &res.rough {
        for (name, r) in [("adaptive", a), ("fixed", f)] {
            labels.push(format!("{name} z_td, seed {seed}{}", if r.fell { " (fell)" } else { "" }));
            xs.push(r.path.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>());
            ys.push(r.path.iter().map(|p| (p.0, p.2)).collect::<Vec<_>>());
            xy.push(r.path.iter().map(|p| (p.1, p.2)).collect::<Vec<_>>());
        }
    }
    fn series<'a>(labels: &'a [String], d: &'a [Vec<(f64, f64)>]) -> Vec<Series<'a>> {
        labels.iter().zip(d).map(|(l, p)| Series { label: l.as_str(), points: p.as_slice() }).collect()
    }
    plot(
        &out.join("fig8_x.svg"),
        "Rough terrain: forward position",
        "time [s]",
        "x [m]",
        &series(&labels, &xs),
        &Extras::default(),
    )?;
    plot(
        &out.join("fig8_y.svg"),
        "Rough terrain: lateral position",
        "time [s]",
        "y [m]",
        &series(&labels, &ys),
        &Extras::default(),
    )?;
    let rects: Vec<(f64, f64, f64, f64)> = boxes
        .iter()
        .filter(|b| b.min.x < 4.0 && b.max.y > -0.8 && b.min.y < 0.8)
        .map(|b| (b.min.x, b.min.y.max(-0.8), b.max.x.min(4.0), b.max.y.min(0.8)))
        .collect();
    let seed1: Vec<Series> = series(&labels, &xy).into_iter().take(2).collect();
    plot(
        &out.join("fig8_birdseye.svg"),
        "Rough terrain, seed 1: trunk paths from above (grey: obstacles 2-10 cm)",
        "x [m]",
        "y [m]",
        &seed1,
        &Extras { rects: &rects, segments: &[] },
    )?;
    plot(
        &out.join("fig4_cpg.svg"),
        "LF foot in the horizontal frame walking onto a 5 cm step (Fig. 4)",
        "x relative to the ellipse origin [m]",
        "z relative to the ellipse origin [m]",
        &[
            Series { label: "CPG primitive X_p (Eqs. 1-6): the ellipse", points: prim },
            Series { label: "filter output X_f (Eqs. 7-9): cut at touchdown", points: filt },
        ],
        &Extras::default(),
    )?;
    Ok(())
}

/// Legend labels live as long as the figure; a handful of small strings per report.
fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

fn summary_rows(res: &Results, quick: bool) -> Vec<Row> {
    let mut rows = Vec::new();
    for (t, on, off) in &res.yaw {
        let paper = TABLE_I.iter().find(|r| r.0 == *t).map(|r| (r.1, r.2)).unwrap_or((f64::NAN, f64::NAN));
        let show =
            |o: &PushOutcome| format!("{:.1}°{}", deg(o.yaw_displacement.abs()), if o.fell { " (fell)" } else { "" });
        rows.push(Row {
            experiment: format!("Table I: yaw torque {t:.0} N·m, PR on / off"),
            paper: format!("{:.1}° / {:.1}°", paper.0, paper.1),
            measured: format!("{} / {}", show(on), show(off)),
            matches: !on.fell && (off.fell || on.yaw_displacement.abs() < off.yaw_displacement.abs()),
        });
    }
    let expected = |f: f64| -> [bool; 3] { [true, f <= 500.0, false] }; // held? PR+KA, PR only, neither
    for (f, o) in &res.lateral {
        let e = expected(*f);
        let txt = |held: [bool; 3]| {
            CONFIGS
                .iter()
                .zip(held)
                .map(|(c, h)| format!("{} {}", c.0, if h { "held" } else { "fell" }))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let got = [!o[0].fell, !o[1].fell, !o[2].fell];
        rows.push(Row {
            experiment: format!("Fig. 6: lateral push {f:.0} N, 1 s"),
            paper: txt(e),
            measured: txt(got),
            matches: e == got,
        });
    }
    let (a, b, c) = (res.noisy_400[0], res.noisy_400[1], res.noisy_400[2]);
    rows.push(Row {
        experiment: format!("Fig. 6: lateral push 400 N, 1 s, noisy sensors ({} trials: seeds × both pairs)", a.1),
        paper: "PR + KA held, PR only held, neither fell".into(),
        measured: format!("held: PR + KA {}, PR only {}, neither {}", frac(a), frac(b), frac(c)),
        matches: 2 * a.0 > a.1 && 2 * b.0 > b.1 && c.0 == 0,
    });
    rows.push(Row {
        experiment: format!(
            "Lateral push, 1 s, both pairs: every push held up to ({:.0} N steps)",
            scan_step_of(&res.scan)
        ),
        paper: "PR + KA ≥ 600 N, PR only ≥ 500 N, neither < 400 N".into(),
        measured: format!(
            "PR + KA {:.0} N ({} held), PR only {:.0} N ({}), neither {:.0} N ({}){}",
            res.lateral_margin[0],
            frac(res.lateral_held[0]),
            res.lateral_margin[1],
            frac(res.lateral_held[1]),
            res.lateral_margin[2],
            frac(res.lateral_held[2]),
            if quick { " (quick scan)" } else { "" }
        ),
        matches: res.lateral_margin[0] >= 600.0 && res.lateral_margin[1] >= 500.0,
    });
    rows.push(Row {
        experiment: "Narrow stance, PR off: largest lateral push held".into(),
        paper: "120 N".into(),
        measured: format!(
            "{:.0} N (all pushes up to it held; scan step {:.0} N)",
            res.narrow_margin,
            scan_step(&res.narrow_scan)
        ),
        matches: (res.narrow_margin - 120.0).abs() <= 40.0,
    });
    let (f7, on, off) = &res.roll_response;
    rows.push(Row {
        experiment: format!("Fig. 7: roll under a {f7:.0} N push, PR on vs off"),
        paper: "PR on: roll recovers; PR off: roll grows (falls)".into(),
        measured: format!(
            "PR on {} (max roll {:.1}°), PR off {} (max roll {:.1}°)",
            outcome_text(on),
            deg(on.max_roll),
            outcome_text(off),
            deg(off.max_roll)
        ),
        matches: !on.fell && off.fell,
    });
    let n = res.rough.len();
    let crossed =
        |pick: fn(&(u64, RoughRun, RoughRun)) -> &RoughRun| res.rough.iter().filter(|r| pick(r).max_x > 1.0).count();
    let (ca, cf) = (crossed(|r| &r.1), crossed(|r| &r.2));
    let mean = |pick: fn(&(u64, RoughRun, RoughRun)) -> &RoughRun| {
        res.rough.iter().map(|r| pick(r).max_x).sum::<f64>() / n.max(1) as f64
    };
    rows.push(Row {
        experiment: format!("Fig. 8: rough terrain, {n} seeds: runs past x = 1 m, adaptive / fixed z_td"),
        paper: "adaptive crosses; fixed never passes x = 1 m (match: most adaptive runs cross, no fixed run)".into(),
        measured: format!(
            "adaptive {ca}/{n} (mean furthest x {:.2} m), fixed {cf}/{n} (mean {:.2} m)",
            mean(|r| &r.1),
            mean(|r| &r.2)
        ),
        matches: 2 * ca > n && cf == 0,
    });
    rows.push(Row {
        experiment: "Fig. 4: step depth z_td at LF's first touchdown on a 5 cm step".into(),
        paper: "the ellipse is cut where the foot meets the obstacle".into(),
        measured: match res.step_z_td {
            Some(z) => format!("z_td = {:.3} m", z),
            None => "LF never reached the step".into(),
        },
        matches: res.step_z_td.map(|z| (z - 0.05).abs() < 0.02).unwrap_or(false),
    });
    rows
}

fn scan_step_of(f: &[f64]) -> f64 {
    if f.len() >= 2 {
        f[1] - f[0]
    } else {
        0.0
    }
}

fn scan_step(scan: &[(f64, bool)]) -> f64 {
    if scan.len() >= 2 {
        scan[1].0 - scan[0].0
    } else {
        0.0
    }
}

/// The summary as a Markdown table.
pub fn summary_table(rows: &[Row]) -> String {
    let mut s = String::from("| experiment | paper | measured | matches |\n|---|---|---|---|\n");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            r.experiment,
            r.paper,
            r.measured,
            if r.matches { "yes" } else { "**no**" }
        );
    }
    s
}

fn markdown(res: &Results, rows: &[Row], opts: &Options, parallel_width: f64, seconds: f64) -> String {
    let p = ControllerParams::default();
    let c = Command::default();
    let m = rcf_dynamics::hyq::model();
    let mass = m.total_mass();
    let g = m.gravity.norm();
    let mut s = String::new();
    let _ = writeln!(s, "# rcf: the paper's simulated experiments\n");
    let _ = writeln!(
        s,
        "Barasuol et al., *A reactive controller framework for quadrupedal locomotion on challenging terrain*, \
         ICRA 2013, Sec. V-A. Written by `rcf reproduce{}` in {:.1} s of wall time ({} threads). Every number in \
         the tables, figures and verdicts was measured in this run (the simulator is deterministic: the same \
         command gives the same report); the explanations also cite what was found while developing, and say so.\n",
        if opts.quick { " --quick (reduced sizes)" } else { "" },
        seconds,
        rayon::current_num_threads()
    );
    let _ = writeln!(s, "## Summary: paper vs measured\n\n{}", summary_table(rows));
    let matched = rows.iter().filter(|r| r.matches).count();
    let _ = writeln!(
        s,
        "{matched} of {} results match the paper. The differences are discussed under each experiment.\n",
        rows.len()
    );

    let _ = writeln!(s, "## Set-up\n");
    let _ = writeln!(
        s,
        "* Robot: the embedded HyQ model (`models/hyq/hyq.urdf`), {mass:.1} kg, on flat ground (contact k 1e5 N/m, \
         c 600 N·s/m, μ 0.8), 1 kHz control and simulation, no sensor noise.\n\
         * Gait for the pushes: trot in place, {:.3} Hz, D_f {}, H_s {} m; 2 s standing, 3 s trotting, then the push \
         at the start of swing of LF/RH; outcome read 4 s after the push start. Fell = trunk below 0.35 m or \
         |roll| or |pitch| above 45° at any time.\n\
         * Lateral push: +y in world axes at the centre of the trunk's right side (trunk frame (0, −0.17, 0) m), \
         1 s. Yaw disturbance: a pure torque about the vertical, 1 s.\n\
         * Controller: `ControllerParams::default()` for every experiment; an experiment changes only what the \
         paper changes (push recovery, kinematic adjustment, step-depth mode, stance width). Trunk controller \
         roll/pitch PD {}/{} (and height {}/{}), joint PD stance {}/{} swing {}/{}, push recovery clamp ±{} m with \
         the feet ≥ {} m from the midline, yaw lever I_bz/(m r) from the model.\n\
         * Narrow stance: feet under the hip joints, {:.3} m from the centre line instead of {:.2} m (legs parallel), PR off.\n\
         * Rough terrain: `RoughConfig::default()` (boxes 2–10 cm high, 5–40 cm footprints, coverage 0.3, from \
         x = 0.5 m), seeds {}; H_s = L_s = 0.12 m, D_f 0.55, 0.35 m/s ({:.3} Hz), no heading control.\n",
        c.step_frequency_hz,
        c.duty_factor,
        c.step_height,
        p.trunk.kp_roll,
        p.trunk.kd_roll,
        p.trunk.kp_height,
        p.trunk.kd_height,
        p.kp_stance,
        p.kd_stance,
        p.kp_swing,
        p.kd_swing,
        p.push_recovery.max_offset,
        p.push_recovery.min_midline_distance,
        parallel_width,
        p.stance_width,
        res.rough.iter().map(|r| r.0.to_string()).collect::<Vec<_>>().join(", "),
        0.35 * 0.55 / 0.12
    );

    // Table I.
    let _ = writeln!(
        s,
        "## Table I: yaw torque for 1 s\n\nThe summary uses the full controller (KA on) with the torque from the \
         start of swing of LF/RH; the next columns repeat the trials with the kinematic adjustment off, then \
         from the start of swing of RF/LH (the paper does not say which pair it used).\n\n| torque [N·m] | \
         paper PR on | paper PR off | PR on | PR off | PR on, KA off | PR off, KA off | PR on, RF/LH | \
         PR off, RF/LH |\n|---|---|---|---|---|---|---|---|---|"
    );
    for (((t, on, off), (_, on_k, off_k)), (_, on_p, off_p)) in res.yaw.iter().zip(&res.yaw_ka_off).zip(&res.yaw_pair1)
    {
        let paper = TABLE_I.iter().find(|r| r.0 == *t).map(|r| (r.1, r.2)).unwrap_or((f64::NAN, f64::NAN));
        let show =
            |o: &PushOutcome| format!("{:.1}°{}", deg(o.yaw_displacement.abs()), if o.fell { " fell" } else { "" });
        let _ = writeln!(
            s,
            "| {t:.0} | {:.1}° | {:.1}° | {} | {} | {} | {} | {} | {} |",
            paper.0,
            paper.1,
            show(on),
            show(off),
            show(on_k),
            show(off_k),
            show(on_p),
            show(off_p)
        );
    }
    let yaw_ok = rows.iter().filter(|r| r.experiment.starts_with("Table I")).all(|r| r.matches);
    if !yaw_ok {
        let reduced = |v: &[(f64, PushOutcome, PushOutcome)]| {
            let l: Vec<String> = v
                .iter()
                .filter(|(_, on, off)| !on.fell && (off.fell || on.yaw_displacement.abs() < off.yaw_displacement.abs()))
                .map(|(t, _, _)| format!("{t:.0}"))
                .collect();
            if l.is_empty() {
                "none".to_string()
            } else {
                l.join(", ") + " N·m"
            }
        };
        let _ = writeln!(
            s,
            "\n**Does not match**{}. With the full controller, push recovery reduces the yaw \
             displacement at: {}; with the kinematic adjustment off, at: {}; from the other pair's swing \
             start, at: {}.{} Our displacements depend on the stance joint stiffness, which the paper does not \
             give.",
            if rows.iter().any(|r| r.experiment.starts_with("Table I") && r.matches) { " (in part)" } else { "" },
            reduced(&res.yaw),
            reduced(&res.yaw_ka_off),
            reduced(&res.yaw_pair1),
            match res.yaw.first() {
                Some((t, _, off)) if !off.fell => {
                    let paper = TABLE_I.iter().find(|r| r.0 == *t).map(|r| r.2).unwrap_or(f64::NAN);
                    format!(
                        " Without push recovery our displacement is {:.1}× the paper's at {t:.0} N·m.",
                        deg(off.yaw_displacement.abs()) / paper
                    )
                }
                _ => String::new(),
            }
        );
    }

    // Fig. 6.
    let _ = writeln!(
        s,
        "\n## Fig. 6: lateral pushes of 1 s\n\n| force [N] | PR + KA | PR only | neither |\n|---|---|---|---|"
    );
    for (f, o) in &res.lateral {
        let cell = |o: &PushOutcome| format!("{} (max roll {:.0}°)", outcome_text(o), deg(o.max_roll));
        let _ = writeln!(s, "| {f:.0} | {} | {} | {} |", cell(&o[0]), cell(&o[1]), cell(&o[2]));
    }
    let _ = writeln!(
        s,
        "\nUnpushed control trials (same warm-up, no force): {}.\n\nScan of 1 s pushes ({}), each at the \
         start of swing of LF/RH and of RF/LH: held {} (PR + KA), {} (PR only), {} (neither); every push held up \
         to PR + KA {:.0} N, PR only {:.0} N, neither {:.0} N.\n",
        CONFIGS
            .iter()
            .zip(res.control_fell)
            .map(|(c, f)| format!("{} {}", c.0, if f { "fell" } else { "stayed up" }))
            .collect::<Vec<_>>()
            .join(", "),
        res.scan.iter().map(|f| format!("{f:.0}")).collect::<Vec<_>>().join(", ") + " N",
        frac(res.lateral_held[0]),
        frac(res.lateral_held[1]),
        frac(res.lateral_held[2]),
        res.lateral_margin[0],
        res.lateral_margin[1],
        res.lateral_margin[2]
    );
    for (f, _) in &res.lateral {
        let _ = writeln!(s, "![lateral push {f:.0} N](fig6_lateral_{f:.0}N.svg)\n");
    }
    let b = push_bounds(&p, mass, g);
    let _ = writeln!(
        s,
        "**What the physics allows.** With two diagonal feet (a trot) the ground forces have no moment about \
         the line through the feet, so a sustained lateral push F at the trunk's height h = {:.3} m is balanced \
         only if the support line lies d = F h / (m g) beside the CoM. The push-recovery workspace (±{:.2} m, \
         feet ≥ {:.2} m from the midline) shifts the middle of a diagonal pair by at most {:.3} m, which balances \
         {:.0} N; a 1 s push can then be caught afterwards up to about {:.0} N (a linear-inverted-pendulum \
         estimate, `push_bounds`). Four feet with the outer pair stepped out fully ({:.3} m from the centre \
         line) balance {:.0} N.\n",
        b.h,
        p.push_recovery.max_offset,
        p.push_recovery.min_midline_distance,
        b.d_diag,
        b.f_static_diag,
        b.f_1s_diag,
        b.d_outer,
        b.f_static_outer
    );
    let lat_ok = rows.iter().filter(|r| r.experiment.starts_with("Fig. 6")).all(|r| r.matches);
    let held_list = |k: usize| {
        res.lateral.iter().map(|(_, o)| if o[k].fell { "fell" } else { "held" }).collect::<Vec<_>>().join(" / ")
    };
    if !lat_ok {
        let _ = writeln!(
            s,
            "**Does not match** (in part). With ideal sensors, held at {}: PR + KA {}; PR only {}; neither {}. \
             With typical sensor noise the 400 N push is held in {} trials with PR + KA, {} with PR only and {} \
             without push recovery: near the limit the outcome depends on small differences. Over the scan the \
             kinematic adjustment {} (every push held up to {:.0} N with it, {:.0} N without).{}\n",
            res.lateral.iter().map(|(f, _)| format!("{f:.0}")).collect::<Vec<_>>().join(" / ") + " N",
            held_list(0),
            held_list(1),
            held_list(2),
            frac(res.noisy_400[0]),
            frac(res.noisy_400[1]),
            frac(res.noisy_400[2]),
            match res.lateral_margin[0].partial_cmp(&res.lateral_margin[1]) {
                Some(std::cmp::Ordering::Greater) => "raises the margin, as in the paper",
                Some(std::cmp::Ordering::Less) => "lowers the margin, unlike the paper",
                _ => "leaves the margin unchanged",
            },
            res.lateral_margin[0],
            res.lateral_margin[1],
            {
                let beyond: Vec<String> =
                    res.lateral.iter().filter(|(f, _)| *f > b.f_1s_diag).map(|(f, _)| format!("{f:.0}")).collect();
                if beyond.is_empty() {
                    String::new()
                } else {
                    format!(
                        " {} N for 1 s lie beyond the {:.0} N estimate above for our workspace.",
                        beyond.join(" and "),
                        b.f_1s_diag
                    )
                }
            }
        );
    }

    // Narrow stance.
    let _ = writeln!(s, "## Narrow stance, push recovery off\n\n| force [N] | outcome |\n|---|---|");
    for (f, held) in &res.narrow_scan {
        let _ = writeln!(s, "| {f:.0} | {} |", if *held { "held" } else { "fell" });
    }
    let _ = writeln!(
        s,
        "\nLargest force up to which every push was held: **{:.0} N** (paper: 120 N).{}\n",
        res.narrow_margin,
        if res.narrow_scan.windows(2).any(|w| !w[0].1 && w[1].1) {
            " The outcome is not monotonic in the force (a larger push is held after a smaller one fell; \
             we have not analysed why), so a bisection would not be meaningful and the report gives the scan."
        } else {
            ""
        }
    );

    // Fig. 7.
    let (f7, on, off) = &res.roll_response;
    let _ = writeln!(
        s,
        "## Fig. 7: roll response to a {f7:.0} N push\n\nThe paper's Fig. 7 is a hardware experiment; this is its \
         simulated counterpart at a fixed force. PR on: {} (max roll {:.1}°); PR off: {} (max roll {:.1}°).\n\n\
         ![roll response](fig7_roll.svg)\n",
        outcome_text(on),
        deg(on.max_roll),
        outcome_text(off),
        deg(off.max_roll)
    );

    // Fig. 8.
    let _ = writeln!(s, "## Fig. 8: rough terrain, adaptive vs fixed step depth\n\n| seed | adaptive: furthest x [m] | fixed: furthest x [m] |\n|---|---|---|");
    for (seed, a, f) in &res.rough {
        let cell = |r: &RoughRun| format!("{:.2}{}", r.max_x, if r.fell { " (fell)" } else { "" });
        let _ = writeln!(s, "| {seed} | {} | {} |", cell(a), cell(f));
    }
    let _ = writeln!(
        s,
        "\nThe obstacle field starts at x = 0.5 m (the front feet are 0.37 m ahead of the trunk origin). \
         The paper's fixed-z_td robot never passes x = 1 m.{}\n\n![x(t)](fig8_x.svg)\n\n![y(t)](fig8_y.svg)\n\n\
         ![bird's-eye](fig8_birdseye.svg)\n",
        {
            let n = res.rough.len();
            let fixed_past = res.rough.iter().filter(|r| r.2.max_x > 1.0).count();
            let adaptive_past = res.rough.iter().filter(|r| r.1.max_x > 1.0).count();
            let mean_a = res.rough.iter().map(|r| r.1.max_x).sum::<f64>() / n.max(1) as f64;
            let mean_f = res.rough.iter().map(|r| r.2.max_x).sum::<f64>() / n.max(1) as f64;
            if fixed_past > 0 {
                format!(
                    " **Differs in part:** {fixed_past} of our {n} fixed-z_td runs get past x = 1 m (adaptive: \
                     {adaptive_past} of {n}). With a fixed step depth the foot target keeps descending to the \
                     floor's height even where the foot has met an obstacle (by construction, Fig. 4); {}{}",
                    {
                        let fell = res.rough.iter().filter(|r| r.2.fell).count();
                        let wt = res.walk_time;
                        if fell == 0 {
                            format!(
                                "our trot survives that: none of the {n} fixed-z_td runs fell within the {wt:.0} s."
                            )
                        } else {
                            format!("{fell} of the {n} fixed-z_td runs fell within the {wt:.0} s.")
                        }
                    },
                    if mean_a > mean_f {
                        format!(
                            " The direction of the paper's result holds: the adaptive filter goes further on \
                             average ({mean_a:.2} m vs {mean_f:.2} m)."
                        )
                    } else {
                        String::new()
                    }
                )
            } else {
                String::new()
            }
        }
    );

    // Fig. 4.
    let _ = writeln!(
        s,
        "## Fig. 4: the ellipse and the cut ellipse\n\nLF walking at 0.2 m/s onto a 5 cm step (riser at x = 0.75 m). \
         LF's z_td at its first touchdown on the step: {}.\n\n![CPG trajectories](fig4_cpg.svg)\n",
        match res.step_z_td {
            Some(z) => format!("{z:.3} m"),
            None => "never reached".into(),
        }
    );
    // Beyond the paper.
    let k_leg = rcf_control::controller::Controller::new(m.clone(), ControllerParams::default())
        .map_or(f64::NAN, |c| c.nominal_stance().leg_lateral_stiffness);
    let h0 = p.stance_height;
    let k2m = 2.0 * k_leg / mass;
    let t_st = c.duty_factor / c.step_frequency_hz;
    let f_stiff = capture_time(h0, g, k2m, t_st);
    let _ = writeln!(
        s,
        "## Beyond the paper: what we found\n\n\
         **Sliding friction (a simulator bug, fixed).** A slipping contact's Coulomb force kept the direction \
         it had when the sliding began: when the sliding turned without the contact sticking again, friction \
         pushed the foot along. In a 200 N push trace a loaded stance foot slid 0.5 m under the trunk within \
         60 ms while the ground pushed it the same way; the robot rolled over it. The force now turns with the \
         sliding: it is linearised in the sliding velocity within the solve and re-evaluated between the \
         solver's passes (`rcf-sim` test `sliding_friction_turns_with_the_velocity`, against the Coulomb ODE). \
         Before the fix, and with the loaded contact set below (the previous session's full report, not \
         re-run), the full scan held 7/24 (PR + KA), 8/24 (PR only) and 5/24 (neither).\n\n\
         **Kinematic adjustment.** Per pair (LF/RH / RF/LH), every push of the scan held up to: PR + KA \
         {:.0} / {:.0} N, PR only {:.0} / {:.0} N. The paper found the adjustment decisive at 600 N, which our \
         trot does not hold either way.\n\n\
         **Stance stiffness and the stiff-stance capture point.** The stance joint PD ({:.0} N·m/rad) \
         through the leg Jacobian at the nominal stance gives each stance leg a lateral stiffness of \
         {k_leg:.0} N/m; standing on four legs, the robot's measured net lateral stiffness is {:.0} N/m (50 N at \
         the trunk, `standing_lateral_stiffness`). Two stance legs ({:.0} N/m) compare with gravity's \
         m g / h = {:.0} N/m. `CaptureModel::StiffStance` (ours, an option) solves the pendulum of Eqs. 18–29 \
         with that stiffness for zero velocity when the other pair lands ({t_st:.3} s later): \
         Δy = v (h/g) λ coth(λT), λ² = g/h − K/m, Δy/v = {f_stiff:.3} s instead of τ = √(h/g) = {:.3} s. Its \
         premise, a trunk that translates without rolling, braked by the legs, ignores that two diagonal feet \
         cannot resist toppling about the line through them whatever the legs' stiffness. The scan below \
         compares it with the paper's capture point, which stays the default.\n",
        res.lateral_margin_pair[0][0],
        res.lateral_margin_pair[0][1],
        res.lateral_margin_pair[1][0],
        res.lateral_margin_pair[1][1],
        p.kp_stance,
        res.standing_stiffness,
        2.0 * k_leg,
        mass * g / h0,
        (h0 / g).sqrt()
    );
    let _ = writeln!(
        s,
        "**Short impulses** (a lateral force for 0.1 s at the trunk's side, from the start of swing of \
         LF/RH; held or fell):\n\n| impulse [N·s] | Δv [m/s] | PR off | PR, paper's capture point | PR, stiff-stance capture point |\n|---|---|---|---|---|"
    );
    for (j, h) in &res.impulses {
        let t = |b: bool| if b { "held" } else { "fell" };
        let _ = writeln!(s, "| {j:.0} | {:.2} | {} | {} | {} |", j / mass, t(h[0]), t(h[1]), t(h[2]));
    }
    let _ = writeln!(
        s,
        "\nThe 1 s lateral-push scan (both pairs) with the stiff-stance capture point and KA: held {}, every push \
         held up to **{:.0} N** (paper's capture point with KA: held {}, up to {:.0} N; PR off, KA off: held {}, \
         up to {:.0} N). On grippier ground (μ = 2 instead of 0.8) the same scan holds {} with PR off (every \
         push up to {:.0} N) and {} with PR + KA (up to {:.0} N): friction matters, and the paper does not give \
         its simulator's.\n\n\
         **Load distribution at touchdown.** Before the friction fix, a foot landing late slid as soon as \
         the inverse dynamics asked it for its share of the weight, and the trot fell after 10 N·s \
         impulses; counting only loaded stance legs (`ControllerParams::id_loaded_legs_only`) hid that. \
         With the friction fixed the two contact sets trade (development runs of `examples/push_table.rs` \
         against `ID_LOADED_ONLY`, every push held up to, LF/RH / RF/LH): PR + KA 400 / 250 N with every \
         planned-stance leg against 300 / 300 N with the loaded ones; PR only 300 / 350 against 350 / 450 N; \
         short impulses with PR all held against two falls (60 and 80 N·s at LF/RH). The default is the \
         paper's set, because it is the paper's; the loaded set is an option.\n\n\
         **Yaw.** Gravity has no moment about the vertical, so a foot placed at the yaw capture point resists \
         yaw only through the horizontal force the stance leg then exerts. In the paper's model that force is \
         the leg's axial force tilted by the offset; in our controller it comes from the stance PD's error. \
         At 100 N·m (KA on): PR off {}, paper's capture point {}, stiff-stance capture point {}.\n\n\
         **Tried and measured worse** while developing, all before the friction fix (`examples/push_table.rs`): updating the \
         stance legs' offsets every tick; laterally compliant stance feet (the lateral target following the \
         measured foot); re-anchoring the lateral target at touchdown; dropping the trunk controller's \
         demand about the support line; ramping a new stance leg's load share over 30 ms; adding the lean \
         F̂ h / (m g) for an external force estimated from the IMU and the joint torques; lower stance \
         gains (150, 80 N·m/rad); and, also after the fix, rejecting a touchdown whose foot stays unloaded.\n",
        frac(res.stiff_held),
        res.stiff_margin,
        frac(res.lateral_held[0]),
        res.lateral_margin[0],
        frac(res.lateral_held[2]),
        res.lateral_margin[2],
        frac(res.grippy[0].1),
        res.grippy[0].0,
        frac(res.grippy[1].1),
        res.grippy[1].0,
        yaw_txt(res.yaw.first().map(|y| &y.2)),
        yaw_txt(res.yaw.first().map(|y| &y.1)),
        yaw_txt(Some(&res.stiff_yaw_100)),
    );
    let _ = writeln!(
        s,
        "## Parameter set\n\n```text\n{p:#?}\n```\n\nGait command (Fig. 8 changes H_s, L_s):\n\n```text\n{c:#?}\n```"
    );
    s
}
