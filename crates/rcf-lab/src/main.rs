//! `rcf`: the command-line front end of the project.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use rcf_dynamics::{self as dy, Model, RootJoint};
use std::path::PathBuf;

use rcf_lab::model_report;

#[derive(Parser)]
#[command(
    name = "rcf",
    version,
    about = "Reactive Controller Framework for quadrupeds: dynamics, simulation, experiments"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print a robot model: bodies, joints (axes, limits), total mass, CoM and feet in a pose.
    Model {
        /// A URDF file to load instead of the embedded HyQ.
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// Weld the URDF's root link to the world instead of adding a free-flyer base.
        #[arg(long)]
        fixed_base: bool,
    },
    /// Run the paper's simulated experiments (Table I, Figs. 4, 6, 7, 8, the narrow stance) and write
    /// DIR/report.md with tables and SVG figures; prints the summary "paper vs measured".
    Reproduce {
        /// Output directory.
        #[arg(long, default_value = "out/reproduce")]
        out: PathBuf,
        /// Reduced sizes (one torque, one force, coarse scans, two terrain seeds, 8 s walks).
        #[arg(long)]
        quick: bool,
        /// No progress bars.
        #[arg(long)]
        quiet: bool,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Closed loop on flat ground: HyQ stands up, then walks with the given command; prints the
    /// measured speed, attitude, duty factor and step frequency (ground truth).
    Walk {
        /// Gait: trot, walk, pace or bound.
        #[arg(long, default_value = "trot")]
        gait: String,
        /// Forward velocity (m/s).
        #[arg(long, default_value_t = 0.35)]
        vx: f64,
        /// Lateral velocity (m/s).
        #[arg(long, default_value_t = 0.0)]
        vy: f64,
        /// Yaw rate (rad/s).
        #[arg(long, default_value_t = 0.0)]
        yaw_rate: f64,
        /// Step frequency (Hz).
        #[arg(long, default_value_t = 0.35 * 0.55 / 0.12)]
        frequency: f64,
        /// Duty factor.
        #[arg(long, default_value_t = 0.55)]
        duty_factor: f64,
        /// Step height (m).
        #[arg(long, default_value_t = 0.08)]
        step_height: f64,
        /// Seconds of walking.
        #[arg(long, default_value_t = 20.0)]
        duration: f64,
    },
    /// Run a scenario file: writes a per-tick CSV log and SVG plots (base position, attitude,
    /// estimated vs true lateral velocity) and prints a summary (fell or not, distance, max
    /// roll/pitch).
    Run {
        /// The scenario (TOML; see the examples in scenarios/).
        scenario: PathBuf,
        /// Output directory for NAME.csv and the plots (default: out/NAME, NAME the scenario name).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override the scenario's duration (simulated seconds from t = 0).
        #[arg(long)]
        duration: Option<f64>,
        /// Print nothing on success.
        #[arg(long)]
        quiet: bool,
    },
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn run() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Model { urdf, fixed_base } => {
            let root = if fixed_base { RootJoint::Fixed } else { RootJoint::FreeFlyer };
            let (model, q, pose_name): (Model, Vec<f64>, &str) = match &urdf {
                None => {
                    let m = dy::hyq::model();
                    let q = dy::hyq::standing(&m);
                    (m, q, "standing (hyq.srdf)")
                }
                Some(p) => {
                    let m = dy::model_from_urdf_file(p, root).with_context(|| format!("loading {}", p.display()))?;
                    let q = dy::neutral(&m);
                    (m, q, "neutral")
                }
            };
            print!("{}", model_report::report(&model, &q, pose_name)?);
        }
        Command::Reproduce { out, quick, quiet, threads } => {
            if let Some(n) = threads {
                anyhow::ensure!(n >= 1, "--threads: expected at least 1, found {n}");
                rayon::ThreadPoolBuilder::new().num_threads(n).build_global().context("starting the thread pool")?;
            }
            let opts = rcf_lab::reproduce::Options { quick, out, progress: !quiet };
            let r = rcf_lab::reproduce::reproduce(&opts)?;
            print!("{}", rcf_lab::reproduce::summary_table(&r.rows));
            let n = r.rows.iter().filter(|r| r.matches).count();
            println!(
                "\n{n} of {} results match the paper; report: {} ({:.1} s)",
                r.rows.len(),
                r.report_path.display(),
                r.seconds
            );
        }
        Command::Walk { gait, vx, vy, yaw_rate, frequency, duty_factor, step_height, duration } => {
            use rcf_control::controller::{Command as Cmd, ControllerParams};
            let gait = rcf_control::cpg::Gait::from_name(&gait)?;
            let cmd = Cmd {
                walk: true,
                gait,
                step_height,
                duty_factor,
                step_frequency_hz: frequency,
                forward_velocity: vx,
                lateral_velocity: vy,
                yaw_rate,
            };
            let mut cl = rcf_lab::closed_loop::hyq_on_flat_ground(ControllerParams::default());
            let stand = cl.run_and_measure(0.5, 2.0)?;
            println!("standing up 2 s: height {:.4} m, fell {}", stand.mean_height, stand.fell);
            cl.controller.set_command(cmd)?;
            let t0 = std::time::Instant::now();
            let m = cl.run_and_measure(4.0, 2.0 + duration)?;
            let wall = t0.elapsed().as_secs_f64();
            println!("walking {duration} s ({gait:?}), measured from t = 4 s:");
            println!("  fell:             {}", m.fell);
            println!(
                "  speed:            forward {:.3} m/s, lateral {:.3} m/s, yaw {:.3} rad/s",
                m.mean_forward_speed, m.mean_lateral_speed, m.mean_yaw_rate
            );
            println!("  max |roll|/|pitch|: {:.2} / {:.2} deg", m.max_roll.to_degrees(), m.max_pitch.to_degrees());
            println!("  duty factor:      {:.3} (commanded {duty_factor})", m.duty_factor);
            println!("  step frequency:   {:.3} Hz (commanded {frequency:.3})", m.step_frequency_hz);
            println!("  base height:      {:.4} ± {:.4} m", m.mean_height, m.height_std);
            println!("  wall time:        {wall:.2} s ({:.0}x real time)", duration / wall);
        }
        Command::Run { scenario, out, duration, quiet } => run_scenario(&scenario, out, duration, quiet)?,
    }
    Ok(())
}

fn run_scenario(path: &std::path::Path, out: Option<PathBuf>, duration: Option<f64>, quiet: bool) -> Result<()> {
    let mut scenario = rcf_lab::scenario::Scenario::from_file(path)?;
    if let Some(d) = duration {
        anyhow::ensure!(d.is_finite() && d > 0.0 && d <= 3600.0, "--duration: expected (0, 3600] s, found {d}");
        scenario.duration = d;
    }
    let mut run = scenario.build()?;
    let name = run.name().to_string();
    let t0 = std::time::Instant::now();
    let summary = run.run()?;
    let wall = t0.elapsed().as_secs_f64();
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(&name));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let csv = dir.join(format!("{name}.csv"));
    run.log().save_csv(&csv).with_context(|| format!("writing {}", csv.display()))?;
    let plots = run.log().write_plots(&dir, &name).with_context(|| format!("writing plots into {}", dir.display()))?;
    if !quiet {
        println!("{summary}");
        println!("({wall:.2} s wall time.) Log: {} ({} rows); plots:", csv.display(), run.log().rows());
        for p in plots {
            println!("  {}", p.display());
        }
    }
    Ok(())
}
