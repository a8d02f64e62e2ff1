//! The walking experiments of `rcf reproduce`: rough terrain (Fig. 8) and the step of Fig. 4.

use super::pushes::bar;
use super::results::{PathPoint, RoughRun, RoughSeed, RoughTerrain, StepCurves};
use super::Runner;
use crate::closed_loop::{hyq_on, ClosedLoop};
use crate::engines::{EngineChoice, OnEngine};
use crate::view::{Replay, ReplayRecorder};
use anyhow::{Context, Result};
use rayon::prelude::*;
use rcf_control::controller::{Command, ControllerParams};
use rcf_control::output_filter::StepDepthMode;
use rcf_sim::terrain::{Aabb, RoughConfig};
use rcf_sim::{Engine, SimConfig, Terrain};

/// Fig. 8's walking speed \[m/s\].
pub const FIG8_SPEED: f64 = 0.35;

/// Fig. 8's step length `L_s` and step height `H_s` \[m\].
pub const FIG8_STEP: f64 = 0.12;

/// Fig. 8's duty factor `D_f`.
pub const FIG8_DUTY_FACTOR: f64 = 0.55;

/// The paper's Fig. 8 gait: a trot at [`FIG8_SPEED`] with `H_s = L_s =` [`FIG8_STEP`] and
/// [`FIG8_DUTY_FACTOR`], so the step frequency `V D_f / L_s`; no heading control.
pub fn rough_walk_command() -> Command {
    Command {
        walk: true,
        forward_velocity: FIG8_SPEED,
        step_height: FIG8_STEP,
        duty_factor: FIG8_DUTY_FACTOR,
        step_frequency_hz: FIG8_SPEED * FIG8_DUTY_FACTOR / FIG8_STEP,
        ..Command::default()
    }
}

/// One rough-terrain walk on `engine`: the paper's Fig. 8 gait ([`rough_walk_command`]) for
/// `walk_time` seconds after standing up; with the terrain's boxes and, if `replay`, its 3D
/// replay (from the start of the walk; recording only reads the run).
pub fn rough_walk(engine: EngineChoice, seed: u64, adaptive: bool, walk_time: f64, replay: bool) -> Result<RoughWalk> {
    let cfg = RoughConfig::default();
    let terrain = Terrain::rough(seed, &cfg).context("rough terrain")?;
    let boxes = match &terrain {
        Terrain::Boxes(b) => b.boxes().to_vec(),
        _ => Vec::new(),
    };
    let mut p = ControllerParams::default();
    p.filter.mode = if adaptive { StepDepthMode::Adaptive } else { StepDepthMode::Fixed };
    let cl = hyq_on(terrain, p, SimConfig::default())?;
    let (run, replay) = engine.run(cl, RoughWalkJob { seed, adaptive, walk_time, replay })?;
    Ok(RoughWalk { run, boxes, replay })
}

/// [`rough_walk`]'s walk on an engine.
struct RoughWalkJob {
    seed: u64,
    adaptive: bool,
    walk_time: f64,
    replay: bool,
}

impl OnEngine for RoughWalkJob {
    type Output = (RoughRun, Option<Replay>);

    fn run<E: Engine + Clone + Send + Sync>(self, mut cl: ClosedLoop<E>) -> Result<Self::Output> {
        let RoughWalkJob { seed, adaptive, walk_time, replay } = self;
        cl.run_and_measure(2.0, 2.0)?;
        cl.controller.set_command(rough_walk_command()).context("rough-terrain command")?;
        let mut run = RoughRun::default();
        let mut recorder = if replay { Some(ReplayRecorder::new(&cl, walk_time)?) } else { None };
        let t0 = cl.world.time();
        let mut k = 0usize;
        while cl.world.time() < t0 + walk_time - 1e-12 {
            cl.step()?;
            if let Some(r) = recorder.as_mut() {
                r.record_if_due(&cl)?;
            }
            k += 1;
            let t = cl.world.truth();
            run.max_x = run.max_x.max(t.base_position.x);
            if k % 50 == 0 {
                run.path.push(PathPoint { t: cl.world.time() - t0, x: t.base_position.x, y: t.base_position.y });
            }
            if crate::closed_loop::has_fallen(t) {
                run.fell = true;
                break;
            }
        }
        let depth = if adaptive { "adaptive" } else { "fixed" };
        let replay = recorder.map(|r| r.finish(&format!("Fig. 8: rough terrain, seed {seed}, {depth} step depth")));
        Ok((run, replay))
    }
}

/// What [`rough_walk`] gives: the walk, the terrain's boxes and the replay if recorded.
pub struct RoughWalk {
    /// The walk.
    pub run: RoughRun,
    /// The terrain's boxes.
    pub boxes: Vec<Aabb>,
    /// Its 3D replay.
    pub replay: Option<Replay>,
}

/// Fig. 8: adaptive and fixed step depth over the terrain seeds (in parallel); with the first
/// seed's boxes for the bird's-eye figure.
pub fn rough_terrain(quick: bool, run: Runner) -> Result<(RoughTerrain, Vec<Aabb>)> {
    let seeds: Vec<u64> = if quick { vec![1, 2] } else { (1..=5).collect() };
    let walk_time = if quick { 8.0 } else { 20.0 };
    let jobs: Vec<(u64, bool)> = seeds.iter().flat_map(|&s| [(s, true), (s, false)]).collect();
    let b = bar(jobs.len(), "Fig. 8 (rough terrain)", run.progress);
    let mut walks: Vec<RoughWalk> = jobs
        .par_iter()
        .map(|&(s, a)| {
            // The first seed's two walks are replayed.
            let r = rough_walk(run.engine, s, a, walk_time, s == seeds[0]);
            b.inc(1);
            r
        })
        .collect::<Result<_>>()?;
    b.finish_and_clear();
    let obstacles = walks.first().map(|w| w.boxes.clone()).unwrap_or_default();
    let replays = [walks.first_mut().and_then(|w| w.replay.take()), walks.get_mut(1).and_then(|w| w.replay.take())];
    let seeds = seeds
        .iter()
        .zip(walks.chunks_exact(2))
        .map(|(&seed, w)| RoughSeed { seed, adaptive: w[0].run.clone(), fixed: w[1].run.clone() })
        .collect();
    Ok((RoughTerrain { walk_time, seeds, replays }, obstacles))
}

/// Fig. 4 on `engine`: the LF foot's primitive (ellipse) and filtered (cut) trajectories walking
/// onto a 5 cm step at 0.2 m/s, and LF's z_td at its first touchdown on the step.
pub fn step_trajectories(engine: EngineChoice) -> Result<StepCurves> {
    let step = Aabb::on_floor(0.75, 4.0, -1.5, 1.5, 0.0, 0.05);
    let terrain = Terrain::boxes(0.0, vec![step]).context("step terrain")?;
    engine.run(hyq_on(terrain, ControllerParams::default(), SimConfig::default())?, StepWalk)
}

/// [`step_trajectories`]' walk on an engine.
struct StepWalk;

impl OnEngine for StepWalk {
    type Output = StepCurves;

    fn run<E: Engine + Clone + Send + Sync>(self, mut cl: ClosedLoop<E>) -> Result<StepCurves> {
        cl.run_and_measure(2.0, 2.0)?;
        let c = Command { walk: true, forward_velocity: 0.2, ..Command::default() };
        cl.controller.set_command(c).context("step command")?;
        let lf = cl.world.contact_index("lf_foot").context("no lf_foot")?;
        let (mut primitive, mut filtered) = (Vec::new(), Vec::new());
        let mut was_down = true;
        let mut z_td = None;
        let l_s = 0.2 * c.duty_factor / c.step_frequency_hz;
        while cl.world.time() < 2.0 + 6.0 {
            cl.step()?;
            let s = &cl.controller.state;
            let f = &s.filters[0];
            if cl.world.time() > 5.0 {
                primitive.push((s.cpg.state.u[0] * l_s / 2.0, s.cpg.state.w[0] * c.step_height));
                filtered.push((f.pos.x, f.pos.z));
            }
            if f.touched_down && !was_down && z_td.is_none() && cl.world.truth().contacts[lf].point.x > 0.72 {
                z_td = Some(f.z_td);
            }
            was_down = f.touched_down;
        }
        Ok(StepCurves { primitive, filtered, z_td })
    }
}
