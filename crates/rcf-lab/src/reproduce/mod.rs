//! `rcf reproduce`: the paper's simulated experiments (Sec. V-A, Figs. 4, 6, 7, 8, Table I) with
//! one default parameter set, written to `DIR/report.md` with SVG figures, and a summary table
//! "paper vs measured".
//!
//! - [`pushes`]: the push experiments (Table I, Fig. 6, the narrow stance, Fig. 7, beyond the
//!   paper), on the push-trial engine [`crate::experiments`];
//! - [`terrain`]: the walks (Fig. 8's rough terrain, Fig. 4's step);
//! - [`results`]: what they measured, as named types, with the counts and verdicts;
//! - [`summary`], [`report`], [`figures`]: the summary rows, the Markdown report, the SVGs;
//! - [`summary_json`]: the machine-readable `summary.json`;
//! - [`bounds`]: the static push limits the report compares with;
//! - [`compare`]: the same experiments on two engines, and where they disagree.
//!
//! Every experiment runs on the physics engine of [`Options::engine`] (rcf-sim by default;
//! MuJoCo with the `mujoco` feature, [`crate::engines`]); a MuJoCo report also runs rcf-sim and
//! ends with the comparison. Every trial is independent and deterministic; the trials of an
//! experiment run in parallel (`rayon`), so the results do not depend on the number of threads.

pub mod bounds;
pub mod compare;
pub mod figures;
pub mod pushes;
pub mod replays;
pub mod report;
pub mod results;
pub mod summary;
pub mod summary_json;
pub mod terrain;

pub use bounds::{push_bounds, PushBounds};
pub use pushes::{standing_lateral_response, standing_lateral_stiffness, LateralResponse};
pub use results::{margin, Limits, Results, RoughRun, StepCurves, CONFIGS, TABLE_I};
pub use summary::{summary_rows, summary_table, Row};
pub use terrain::{rough_walk, step_trajectories};

use crate::engines::EngineChoice;
use anyhow::{Context, Result};
use rcf_sim::terrain::Aabb;
use std::path::PathBuf;

/// What to run and where to write.
#[derive(Debug, Clone)]
pub struct Options {
    /// Reduced sizes (fewer seeds, shorter runs, coarser scans) for CI.
    pub quick: bool,
    /// Output directory (created).
    pub out: PathBuf,
    /// Show progress bars.
    pub progress: bool,
    /// The physics engine of the experiments.
    pub engine: EngineChoice,
}

/// Where the trials run: the physics engine, and whether progress bars show.
#[derive(Debug, Clone, Copy)]
pub struct Runner {
    /// The physics engine.
    pub engine: EngineChoice,
    /// Show progress bars.
    pub progress: bool,
}

/// The whole output.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Report {
    /// Summary rows.
    pub rows: Vec<Row>,
    /// The measured results.
    pub results: Results,
    /// Path of the written report.
    pub report_path: PathBuf,
    /// On another engine than rcf-sim: the comparison with rcf-sim's run.
    pub comparison: Option<compare::Comparison>,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Runs every experiment and writes the report and its figures (on MuJoCo, rcf-sim's run too
/// and the comparison).
pub fn reproduce(opts: &Options) -> Result<Report> {
    let start = std::time::Instant::now();
    crate::output::create_dir(&opts.out)?;
    let run = Runner { engine: opts.engine, progress: opts.progress };
    let (results, obstacles) = experiments(opts.quick, run)?;
    let rows = summary_rows(&results, opts.quick);
    let comparison = match opts.engine {
        EngineChoice::RcfSim => None,
        _ => {
            let (sim, _) = experiments(opts.quick, Runner { engine: EngineChoice::RcfSim, ..run })
                .context("rcf-sim's run, for the comparison")?;
            let sim_rows = summary_rows(&sim, opts.quick);
            Some(compare::Comparison::of(&sim, &sim_rows, &results, &rows))
        }
    };

    figures::write_figures(&opts.out, &results, &obstacles)?;
    replays::write_replays(&opts.out, &results)?;
    let info = report::RunInfo {
        quick: opts.quick,
        seconds: start.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
        engine: opts.engine,
    };
    let report_path = opts.out.join("report.md");
    let mut md = report::markdown(&results, &rows, &info);
    if let Some(c) = &comparison {
        md += &c.markdown(opts.engine.name());
    }
    crate::output::write(&report_path, md.as_bytes())?;
    let json_path = opts.out.join("summary.json");
    let json =
        serde_json::to_string_pretty(&summary_json::summary(&results, &rows)).context("encoding summary.json")?;
    crate::output::write(&json_path, (json + "\n").as_bytes())?;
    Ok(Report { rows, results, report_path, comparison, seconds: start.elapsed().as_secs_f64() })
}

/// Every experiment on the runner's engine; with the first terrain seed's boxes (Fig. 8).
fn experiments(quick: bool, run: Runner) -> Result<(Results, Vec<Aabb>)> {
    let scan = pushes::lateral_scan(quick);
    let table_i = pushes::table_i(quick, run)?;
    let lateral = pushes::lateral_pushes(&scan, quick, run)?;
    let narrow = pushes::narrow_stance(quick, run)?;
    let beyond = pushes::beyond_the_paper(&scan, quick, run)?;
    let roll_response = pushes::roll_response(run)?;
    let (rough, obstacles) = terrain::rough_terrain(quick, run)?;
    let step = terrain::step_trajectories(run.engine)?;
    let limits = pushes::limits()?;
    Ok((Results { table_i, lateral, narrow, roll_response, rough, step, beyond, limits }, obstacles))
}
