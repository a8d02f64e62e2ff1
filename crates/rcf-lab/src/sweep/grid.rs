//! The grid of a sweep (push directions × push phases), its shards, and the cells run in
//! parallel from one shared warm-up.

use super::bisection::{largest_push_held_checked, sweep_params, Bisection, Bracket, CheckedPush};
use super::{model_name, on_off};
use crate::closed_loop::{hyq_on_flat_ground, ClosedLoop};
use crate::engines::{EngineChoice, OnEngine};
use crate::experiments::{check_duration, Warmup};
use anyhow::{anyhow, bail, ensure, Context, Result};
use indicatif::ProgressBar;
use rayon::prelude::*;
use rcf_control::push_recovery::CaptureModel;
use rcf_sim::Engine;
use std::fmt;
use std::str::FromStr;

/// Names the scenario in the grid header of the CSV files, so that shards of a changed scenario
/// do not merge with old ones.
pub const SCENARIO: &str = "trot-in-place-v1";

/// Most push directions of a grid (0.1° apart).
pub const MAX_DIRECTIONS: usize = 3600;
/// Most push phases of a grid.
pub const MAX_PHASES: usize = 1000;
/// Most halvings of a cell's bisection (2^30: a tolerance of 1 µN over 1 kN).
pub const MAX_BISECTION_STEPS: u32 = 30;
/// Longest push of a sweep \[s\].
pub const MAX_PUSH_DURATION_S: f64 = 60.0;
/// Most check pushes below the largest push held per cell.
pub const MAX_CHECKS: usize = 100;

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
    /// The physics engine of the trials (named in the grid line unless rcf-sim, so that shards
    /// of different engines do not merge).
    pub engine: EngineChoice,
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
    /// Checks the numbers: 1–[`MAX_DIRECTIONS`] directions, 1–[`MAX_PHASES`] phases, a valid
    /// bisection of at most [`MAX_BISECTION_STEPS`] halvings, a push of at most
    /// [`MAX_PUSH_DURATION_S`] and at most [`MAX_CHECKS`] check pushes.
    pub fn validate(&self) -> Result<()> {
        ensure!(
            (1..=MAX_DIRECTIONS).contains(&self.directions),
            "a sweep needs 1 to {MAX_DIRECTIONS} directions, found {}",
            self.directions
        );
        ensure!(
            (1..=MAX_PHASES).contains(&self.phases),
            "a sweep needs 1 to {MAX_PHASES} phases, found {}",
            self.phases
        );
        self.bisection.validate()?;
        let b = &self.bisection;
        let steps = ((b.hi - b.lo) / b.tolerance).log2();
        ensure!(
            steps <= MAX_BISECTION_STEPS as f64,
            "the force tolerance must be at least (max − min) / 2^{MAX_BISECTION_STEPS} = {} N, found {}",
            (b.hi - b.lo) / (1u64 << MAX_BISECTION_STEPS) as f64,
            b.tolerance
        );
        check_duration(self.duration)?;
        ensure!(
            self.duration <= MAX_PUSH_DURATION_S,
            "push duration must be at most {MAX_PUSH_DURATION_S} s, found {}",
            self.duration
        );
        ensure!(self.checks <= MAX_CHECKS, "at most {MAX_CHECKS} check pushes per cell, found {}", self.checks);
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
        ) + &match self.engine {
            EngineChoice::RcfSim => String::new(),
            e => format!(" engine={}", e.key()),
        }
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
        let engine = match kv.remove("engine") {
            None => EngineChoice::RcfSim,
            Some(k) => EngineChoice::from_key(k).ok_or_else(|| {
                anyhow!("expected engine=mujoco-matched or mujoco-default in the grid line, found '{k}'")
            })?,
        };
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
            engine,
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

    /// Checks the numbers: `index < count`.
    pub fn validate(&self) -> Result<()> {
        ensure!(self.count >= 1 && self.index < self.count, "expected a shard i/N with i < N, found {self}");
        Ok(())
    }

    /// The shard of this process from a cluster scheduler's environment, read through `var`
    /// (`std::env::var` in the CLI):
    ///
    /// - Slurm job arrays: `SLURM_ARRAY_TASK_ID` − `SLURM_ARRAY_TASK_MIN` (0 when unset) of
    ///   `SLURM_ARRAY_TASK_COUNT` (an array of consecutive task ids, e.g. `--array=0-7` or `1-8`);
    /// - Kubernetes Indexed Jobs: `JOB_COMPLETION_INDEX` of `RCF_SHARD_COUNT` (Kubernetes does not
    ///   pass the completion count to the pod: set it to the Job's `completions`).
    ///
    /// An error naming the variable when neither is set or a value is not a valid shard.
    pub fn from_env(var: &dyn Fn(&str) -> Option<String>) -> Result<Shard> {
        let num = |k: &str| -> Result<Option<usize>> {
            var(k)
                .map(|v| {
                    v.trim().parse::<usize>().map_err(|_| anyhow!("{k}: expected a whole number ≥ 0, found '{v}'"))
                })
                .transpose()
        };
        let (index, count) = if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let count = num("SLURM_ARRAY_TASK_COUNT")?
                .ok_or_else(|| anyhow!("SLURM_ARRAY_TASK_COUNT: expected the array's task count, found it unset"))?;
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let index = id.checked_sub(min).ok_or_else(|| {
                anyhow!("SLURM_ARRAY_TASK_ID: expected a task id ≥ SLURM_ARRAY_TASK_MIN ({min}), found {id}")
            })?;
            (index, count)
        } else if let Some(index) = num("JOB_COMPLETION_INDEX")? {
            let count = num("RCF_SHARD_COUNT")?.ok_or_else(|| {
                anyhow!("RCF_SHARD_COUNT: expected the Indexed Job's completions (a shard count), found it unset")
            })?;
            (index, count)
        } else {
            bail!(
                "--shard auto: expected SLURM_ARRAY_TASK_ID (a Slurm job array) or JOB_COMPLETION_INDEX (a Kubernetes Indexed Job) in the environment, found neither"
            );
        };
        let shard = Shard { index, count };
        shard.validate().context("--shard auto")?;
        Ok(shard)
    }

    /// True when cell `cell_index` belongs to this shard (of a valid shard: [`Shard::validate`]).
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
        let o = r.at_largest_held.as_ref();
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
            lateral_displacement: o.map(|o| o.lateral_displacement()),
            displacement_along_push: o.map(|o| o.displacement_along(cell.direction_deg)),
        }
    }
}

/// Runs the cells of `shard` of `grid` in parallel (rayon's current pool) on the grid's engine,
/// each from one shared warm-up (stepped once to each phase), and returns their rows in cell
/// order. `progress` advances by one per cell.
pub fn run_sweep(grid: &SweepGrid, shard: Shard, progress: &ProgressBar) -> Result<Vec<CellResult>> {
    grid.validate()?;
    shard.validate()?;
    let start = hyq_on_flat_ground(sweep_params(grid.push_recovery, grid.capture_model))
        .context("warm-up: the robot on the ground")?;
    grid.engine.run(start, Sweep { grid, shard, progress })
}

/// [`run_sweep`]'s work on an engine.
struct Sweep<'a> {
    grid: &'a SweepGrid,
    shard: Shard,
    progress: &'a ProgressBar,
}

impl OnEngine for Sweep<'_> {
    type Output = Vec<CellResult>;

    fn run<E: Engine + Clone + Send + Sync>(self, cl: ClosedLoop<E>) -> Result<Vec<CellResult>> {
        let Sweep { grid, shard, progress } = self;
        let base = Warmup::on(cl, 0)?;
        run_cells(grid, shard, progress, &base)
    }
}

/// The cells of `shard` from the warm-up `base`.
fn run_cells<E: Engine + Clone + Send + Sync>(
    grid: &SweepGrid,
    shard: Shard,
    progress: &ProgressBar,
    base: &Warmup<E>,
) -> Result<Vec<CellResult>> {
    let mut used = vec![false; grid.phases];
    for c in (0..grid.cell_count()).filter(|&i| shard.contains(i)) {
        used[grid.cell(c).phase_index] = true;
    }
    let warmups: Vec<Option<Warmup<E>>> = (0..grid.phases)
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
    shard.validate()?;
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
