//! `rcf`: the command-line front end of the project.

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use rcf_dynamics::{self as dy, Model, RootJoint};
use std::io::Write;
use std::path::PathBuf;

/// `outln!` to standard output that returns an error (e.g. a closed pipe) instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => { writeln!(std::io::stdout(), $($arg)*)? };
}

/// `print!` to standard output that returns an error instead of panicking.
macro_rules! out {
    ($($arg:tt)*) => { write!(std::io::stdout(), $($arg)*)? };
}

use rcf_lab::model_report;
use rcf_lab::sweep::{self, Shard, SweepGrid};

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
        #[arg(long, conflicts_with = "robot")]
        urdf: Option<PathBuf>,
        /// A shipped robot (hyq, anymal_c, a1, solo12) or a robot file (*.toml), in its standing pose.
        #[arg(long)]
        robot: Option<String>,
        /// Weld the URDF's root link to the world instead of adding a free-flyer base (needs
        /// --urdf).
        #[arg(long, requires = "urdf")]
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
        /// The physics engine: rcf-sim (embedded) or mujoco (a build with `--features mujoco`,
        /// after `eval "$(scripts/setup-mujoco.sh)"`); a MuJoCo report also runs rcf-sim and ends
        /// with where the two engines disagree.
        #[arg(long, value_enum, default_value_t = EngineArg::RcfSim)]
        engine: EngineArg,
        /// MuJoCo's contact preset: matched (rcf-sim's law) or mujoco-default.
        #[arg(long, value_enum, default_value_t = ContactArg::Matched)]
        contact: ContactArg,
    },
    /// Closed loop on flat ground: HyQ (or `--robot`) stands up, then walks with the given
    /// command; prints the measured speed, attitude, duty factor and step frequency (ground truth).
    /// Without `--frequency`, `--duty-factor` and `--step-height` the cadence follows the speed
    /// (rcf_control::cadence: the paper's trot up to 0.35 m/s, the flying trot at 1.3 m/s, a
    /// running trot at 3 m/s); with any of them it is fixed, the others at their defaults.
    Walk(WalkArgs),
    /// The speed table: HyQ trots on flat ground at each commanded forward velocity with the
    /// cadence following the speed; prints and writes DIR/speed.md (speed, tracking error,
    /// roll/pitch, velocity-estimate error, slip, cost of transport) and DIR/speed.svg.
    Speed {
        /// Commanded forward velocities (m/s), comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "0.2,0.5,1.0,1.5,2.0,2.5,3.0")]
        speeds: Vec<f64>,
        /// Seconds of walking per speed, in (2, 3600].
        #[arg(long, default_value_t = 20.0)]
        duration: f64,
        /// Output directory.
        #[arg(long, default_value = "out/speed")]
        out: PathBuf,
    },
    /// The terrain suite: HyQ walks blind with Fig. 8's gait over rough fields (10, 15 cm), single
    /// steps up and down (10, 15 cm), inclines (±10°, ±20°), stairs (15 cm rise, 30 cm run) and a
    /// random heightfield, adaptive against fixed step depth, seeds 1..=N each; prints and writes
    /// DIR/terrain_suite.md (success, distance, speed, peak foot force, side hits) and
    /// DIR/terrain_suite.svg.
    TerrainSuite {
        /// Seeded variants of each terrain.
        #[arg(long, default_value_t = 20)]
        seeds: u64,
        /// Seconds of walking per run, in (2, 3600].
        #[arg(long, default_value_t = 20.0)]
        duration: f64,
        /// Only these terrains, comma-separated (rough10, rough15, step-up10, step-up15,
        /// step-down10, step-down15, up10, up20, down10, down20, stairs, heightfield).
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
        /// Output directory.
        #[arg(long, default_value = "out/terrain-suite")]
        out: PathBuf,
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
        /// The physics engine: rcf-sim (embedded) or mujoco (a build with `--features mujoco`,
        /// after `eval "$(scripts/setup-mujoco.sh)"`; flat ground or boxes, not inclines or height
        /// maps).
        #[arg(long, value_enum, default_value_t = EngineArg::RcfSim)]
        engine: EngineArg,
        /// MuJoCo's contact preset: matched (rcf-sim's law) or mujoco-default.
        #[arg(long, value_enum, default_value_t = ContactArg::Matched)]
        contact: ContactArg,
    },
    /// Run the push trials MuJoCo supports (Table I's yaw torques from LF/RH, PR on/off; the
    /// lateral pushes of 400/500/600 N in the three configurations) on rcf-sim and on MuJoCo with
    /// the same controller; prints a markdown table side by side with where the engines disagree
    /// (needs a build with `--features mujoco`, after `eval "$(scripts/setup-mujoco.sh)"`).
    EnginesCompare {
        /// Also write the table to this markdown file.
        #[arg(long)]
        out: Option<PathBuf>,
        /// MuJoCo's contact preset: matched (rcf-sim's law) or mujoco-default.
        #[arg(long, value_enum, default_value_t = ContactArg::Matched)]
        contact: ContactArg,
    },
    /// Run a scenario file and print a trace for debugging, every N simulation steps: base pose,
    /// the controller's velocity estimate against the truth, status, per leg the stance flags,
    /// simulated contacts, foot forces (simulated and estimated) and capture offsets; more by
    /// flag. Push starts and a fall are marked; the summary ends it.
    Trace(TraceArgs),
    /// Robustness map: the largest push held while trotting in place, by bisection on the force,
    /// over push directions and push phases. Writes DIR/robustness.csv and DIR/robustness.svg
    /// (or, with --shard, one CSV shard to merge later with `rcf sweep merge`).
    Sweep(SweepCommand),
    /// Run HyQ's closed loop in real time and serve its 3D view: drive with the keyboard (W/S,
    /// A/D, Q/E, space) or a gamepad, pick the gait, flip push recovery, kinematic adjustment and
    /// adaptive step depth, push the trunk, reset. Prints the address to open.
    Serve {
        /// A shipped robot (hyq, anymal_c, a1, solo12) or a robot file (*.toml).
        #[arg(long, default_value = "hyq")]
        robot: String,
        /// Address to listen on (default loopback only; another address exposes the page, and
        /// its controls, to the network).
        #[arg(long, default_value = "127.0.0.1")]
        host: std::net::IpAddr,
        /// Port (0: any free port).
        #[arg(long, default_value_t = 8080)]
        port: u16,
    },
}

/// The options of `rcf walk`.
#[derive(Args)]
struct WalkArgs {
    /// A shipped robot (hyq, anymal_c, a1, solo12) or a robot file (*.toml). Its defaults of
    /// `--vx`, `--frequency` and `--step-height` are HyQ's scaled by Froude number.
    #[arg(long)]
    robot: Option<String>,
    /// Gait: trot, walk, pace or bound.
    #[arg(long, default_value = "trot")]
    gait: String,
    /// Forward velocity (m/s) [default: 0.35, HyQ's; scaled for `--robot`].
    #[arg(long)]
    vx: Option<f64>,
    /// Lateral velocity (m/s).
    #[arg(long, default_value_t = 0.0)]
    vy: f64,
    /// Yaw rate (rad/s).
    #[arg(long, default_value_t = 0.0)]
    yaw_rate: f64,
    /// Step frequency (Hz) [default: from the speed; with another cadence flag 1.604, HyQ's,
    /// scaled for `--robot`].
    #[arg(long)]
    frequency: Option<f64>,
    /// Duty factor [default: from the speed; with another cadence flag 0.55].
    #[arg(long)]
    duty_factor: Option<f64>,
    /// Step height (m) [default: from the speed; with another cadence flag 0.08, HyQ's,
    /// scaled for `--robot`].
    #[arg(long)]
    step_height: Option<f64>,
    /// Seconds of walking, in (2, 3600] (the metrics are measured from t = 4 s, 2 s into the
    /// walk).
    #[arg(long, default_value_t = 20.0)]
    duration: f64,
}

#[derive(Args)]
struct TraceArgs {
    /// The scenario (TOML; see scenarios/, e.g. scenarios/lateral_push_100.toml).
    scenario: PathBuf,
    /// Print every N simulation steps (1 ms each).
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
    every: u64,
    /// Print from this simulated time on (s); the run starts at 0 all the same.
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    from: f64,
    /// Stop the run at this simulated time (s; default: the scenario's duration).
    #[arg(long, value_name = "S")]
    to: Option<f64>,
    /// The estimated ground plane's slopes and the trunk attitude it asks for; per leg: foot
    /// position and velocity against their targets (base frame), the output filter's touchdown
    /// depth and height, foot force and slip.
    #[arg(long)]
    legs: bool,
    /// The simulated contact points in world: the feet, and any other point touching.
    #[arg(long)]
    contacts: bool,
    /// Joint positions, tracking errors (target - actual) and torques.
    #[arg(long)]
    joints: bool,
    /// Per stance leg, the foot force each torque source asks for (feed-forward, trunk, PD).
    #[arg(long)]
    torques: bool,
}

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepCommand {
    #[command(subcommand)]
    action: Option<SweepAction>,
    #[command(flatten)]
    run: SweepRun,
}

#[derive(Subcommand)]
enum SweepAction {
    /// Merge CSV shards of one grid (from `rcf sweep --shard i/N`) into DIR/robustness.csv and
    /// DIR/robustness.svg; checks that every cell of the grid appears exactly once.
    Merge {
        /// The shard CSV files.
        #[arg(required = true, value_name = "SHARD.csv")]
        shards: Vec<PathBuf>,
        /// Output directory (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum EngineArg {
    RcfSim,
    Mujoco,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ContactArg {
    Matched,
    MujocoDefault,
}

impl EngineArg {
    /// The engine of `--engine` with the preset of `--contact`.
    fn choice(self, contact: ContactArg) -> rcf_lab::engines::EngineChoice {
        use rcf_lab::engines::EngineChoice;
        match self {
            EngineArg::RcfSim => EngineChoice::RcfSim,
            EngineArg::Mujoco => EngineChoice::Mujoco(contact.preset()),
        }
    }
}

impl ContactArg {
    /// The MuJoCo contact preset of `--contact`.
    fn preset(self) -> rcf_mujoco::ContactPreset {
        match self {
            ContactArg::Matched => rcf_mujoco::ContactPreset::Matched,
            ContactArg::MujocoDefault => rcf_mujoco::ContactPreset::MujocoDefault,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ModelArg {
    Lip,
    StiffStance,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum OnOff {
    On,
    Off,
}

#[derive(Args)]
struct SweepRun {
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", default_value = "sweep")]
    out: PathBuf,
    /// Number of push directions, evenly over 0-360 deg from 0 (0 = forward, 90 = left).
    #[arg(long, value_name = "N", default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=3600))]
    directions: u32,
    /// Number of push phases, evenly over [0, 1) of the gait cycle after the swing start of LF/RH.
    #[arg(long, value_name = "N", default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=1000))]
    phases: u32,
    /// Lowest force of the bisection (N); expected to be held.
    #[arg(long, value_name = "F", default_value_t = 0.0)]
    min_force: f64,
    /// Highest force of the bisection (N); expected to make the robot fall.
    #[arg(long, value_name = "F", default_value_t = 1000.0)]
    max_force: f64,
    /// Bisection stops when the held and fallen forces are at most this far apart (N).
    #[arg(long, value_name = "F", default_value_t = 25.0)]
    tolerance: f64,
    /// Duration of each push (s), in (0, 60].
    #[arg(long, value_name = "S", default_value_t = 1.0)]
    push_duration: f64,
    /// Check pushes at forces evenly below the largest push held after each bisection (the
    /// bisection assumes monotonicity); when one falls, bisect again below it (0: plain bisection).
    #[arg(long, value_name = "K", default_value_t = 4)]
    check_below: usize,
    /// Push recovery (capture-point step adjustment) on or off.
    #[arg(long, value_enum, value_name = "on|off", default_value = "off")]
    push_recovery: OnOff,
    /// The capture point's model with push recovery on: lip (the paper's) or stiff-stance.
    #[arg(long, value_enum, value_name = "lip|stiff-stance", default_value = "lip")]
    capture_model: ModelArg,
    /// Run only the cells whose index % N == i (0 <= i < N), writing DIR/robustness.shard-i-of-N.csv.
    /// `auto`: i and N from the scheduler's environment (Slurm job arrays:
    /// SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT; Kubernetes Indexed
    /// Jobs: JOB_COMPLETION_INDEX and RCF_SHARD_COUNT); see docs/cluster.md.
    #[arg(long, value_name = "i/N|auto")]
    shard: Option<ShardArg>,
    /// Worker threads (default: rayon's, i.e. RAYON_NUM_THREADS or one per core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// No progress bar and no summary; only errors.
    #[arg(long)]
    quiet: bool,
    /// The physics engine: rcf-sim (embedded) or mujoco (a build with `--features mujoco`,
    /// after `eval "$(scripts/setup-mujoco.sh)"`); named in the CSV's grid line.
    #[arg(long, value_enum, default_value_t = EngineArg::RcfSim)]
    engine: EngineArg,
    /// MuJoCo's contact preset: matched (rcf-sim's law) or mujoco-default.
    #[arg(long, value_enum, default_value_t = ContactArg::Matched)]
    contact: ContactArg,
}

/// A `--shard` value: explicit, or from the scheduler's environment.
#[derive(Clone, Copy)]
enum ShardArg {
    Explicit(Shard),
    Auto,
}

impl std::str::FromStr for ShardArg {
    type Err = anyhow::Error;
    fn from_str(s: &str) -> Result<Self> {
        if s == "auto" {
            Ok(Self::Auto)
        } else {
            s.parse().map(Self::Explicit)
        }
    }
}

fn main() {
    if let Err(e) = run() {
        // A reader that went away (`rcf run ... | head`): stop quietly, as the Unix tools do.
        if is_broken_pipe(&e) {
            std::process::exit(0);
        }
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

/// True when the error comes from writing to a closed pipe.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe))
}

/// `rcf walk`: stand up, walk with the command, print the measured gait.
fn walk(args: WalkArgs) -> Result<()> {
    use rcf_control::cadence::CadenceMode;
    use rcf_control::controller::{Command as Cmd, ControllerParams};
    let WalkArgs { robot, gait, vx, vy, yaw_rate, frequency, duty_factor, step_height, duration } = args;
    anyhow::ensure!(
            duration.is_finite() && duration > 2.0 && duration <= 3600.0,
            "--duration: expected a walking time in (2, 3600] s (the metrics are measured from t = 4 s, 2 s into the walk), found {duration}"
        );
    let gait = rcf_control::cpg::Gait::from_name(&gait)?;
    let robot = robot.map(|r| rcf_lab::robot::Robot::named_or_file(&r)).transpose()?;
    let defaults = robot.as_ref().map_or(Cmd::default(), |r| r.command());
    let fixed = frequency.is_some() || duty_factor.is_some() || step_height.is_some();
    let cmd = Cmd {
        walk: true,
        gait,
        step_height: step_height.unwrap_or(defaults.step_height),
        duty_factor: duty_factor.unwrap_or(defaults.duty_factor),
        step_frequency_hz: frequency.unwrap_or(defaults.step_frequency_hz),
        forward_velocity: vx.unwrap_or_else(|| robot.as_ref().map_or(0.35, |r| r.froude_speed(0.35))),
        lateral_velocity: vy,
        yaw_rate,
        cadence: if fixed { CadenceMode::Fixed } else { CadenceMode::FromSpeed },
        ..defaults
    };
    // The heading hold keeps a commanded straight line straight (`rcf speed` uses it too).
    let heading_gain = Some(rcf_lab::speed::HEADING_GAIN);
    let mut cl = match &robot {
        Some(r) => r.on(
            rcf_sim::Terrain::default(),
            ControllerParams { heading_gain, ..r.controller_params() },
            r.sim_config(),
        )?,
        None => rcf_lab::closed_loop::hyq_on_flat_ground(ControllerParams { heading_gain, ..Default::default() })?,
    };
    let stand = cl.run_and_measure(0.5, 2.0)?;
    outln!("standing up 2 s: height {:.4} m, fell {}", stand.mean_height, stand.fell);
    cl.controller.set_command(cmd)?;
    // The cadence walked at the target speed (the rule's, once the velocity has ramped up).
    let target = cmd.with_cadence_at(
        rcf_control::cadence::command_speed(
            cmd.forward_velocity,
            vy,
            yaw_rate,
            cl.controller.params().command_limits.yaw_lever_arm,
        ),
        cl.controller.params().stance_height,
    );
    let (duty_factor, frequency) = (target.duty_factor, target.step_frequency_hz);
    let t0 = std::time::Instant::now();
    let m = cl.run_and_measure(4.0, 2.0 + duration)?;
    let wall = t0.elapsed().as_secs_f64();
    outln!("walking {duration} s ({gait:?}), measured from t = 4 s:");
    outln!("  fell:             {}", m.fell);
    outln!(
        "  speed:            forward {:.3} m/s, lateral {:.3} m/s, yaw {:.3} rad/s (commanded {:.3}, {vy:.3}, {yaw_rate:.3})",
        m.mean_forward_speed,
        m.mean_lateral_speed,
        m.mean_yaw_rate,
        cmd.forward_velocity
    );
    outln!("  max |roll|/|pitch|: {:.2} / {:.2} deg", m.max_roll.to_degrees(), m.max_pitch.to_degrees());
    outln!("  duty factor:      {:.3} (commanded {duty_factor})", m.duty_factor);
    outln!("  step frequency:   {:.3} Hz (commanded {frequency:.3})", m.step_frequency_hz);
    outln!("  base height:      {:.4} ± {:.4} m", m.mean_height, m.height_std);
    outln!("  wall time:        {wall:.2} s ({:.0}x real time)", duration / wall);
    Ok(())
}

fn run() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Model { urdf, robot, fixed_base } => {
            let root = if fixed_base { RootJoint::Fixed } else { RootJoint::FreeFlyer };
            let mut added_spheres = Vec::new();
            let (model, q, pose_name): (Model, Vec<f64>, &str) = match (&urdf, robot) {
                (_, Some(name)) => {
                    let r = rcf_lab::robot::Robot::named_or_file(&name)?;
                    added_spheres = r.added_foot_spheres;
                    (r.model, r.standing, "standing (its robot file)")
                }
                (None, None) => {
                    let m = dy::hyq::model();
                    let q = dy::hyq::standing(&m);
                    (m, q, "standing (hyq.srdf)")
                }
                (Some(p), None) => {
                    let m = dy::model_from_urdf_file(p, root).with_context(|| format!("loading {}", p.display()))?;
                    let q = dy::neutral(&m);
                    (m, q, "neutral")
                }
            };
            out!("{}", model_report::report(&model, &q, pose_name)?);
            if !added_spheres.is_empty() {
                out!(
                    "foot spheres from the robot file's foot_radius (no collision sphere on these links in the URDF): {}",
                    added_spheres.join(", ")
                );
            }
        }
        Command::Reproduce { out, quick, quiet, threads, engine, contact } => {
            if let Some(n) = threads {
                anyhow::ensure!(n >= 1, "--threads: expected at least 1, found {n}");
                rayon::ThreadPoolBuilder::new().num_threads(n).build_global().context("starting the thread pool")?;
            }
            let opts = rcf_lab::reproduce::Options { quick, out, progress: !quiet, engine: engine.choice(contact) };
            let r = rcf_lab::reproduce::reproduce(&opts)?;
            out!("{}", rcf_lab::reproduce::summary_table(&r.rows));
            if let Some(c) = &r.comparison {
                let n = c.disagreements().count();
                outln!("\n{n} of {} measured quantities differ from rcf-sim's (listed in the report)", c.items.len());
            }
            let n = r.rows.iter().filter(|r| r.matches).count();
            outln!(
                "\n{n} of {} results match the paper; report: {} ({:.1} s)",
                r.rows.len(),
                r.report_path.display(),
                r.seconds
            );
        }
        Command::Walk(args) => walk(args)?,
        Command::Speed { speeds, duration, out } => {
            anyhow::ensure!(
                duration.is_finite() && duration > 2.0 && duration <= 3600.0,
                "--duration: expected a walking time in (2, 3600] s, found {duration}"
            );
            rcf_lab::output::create_dir(&out)?; // before the runs: a bad folder loses nothing
            let runs = rcf_lab::speed::speed_runs(&speeds, duration)?;
            out!("{}", rcf_lab::speed::speed_table(&runs));
            for p in rcf_lab::speed::write_speed_outputs(&out, &runs, duration)? {
                outln!("wrote {}", p.display());
            }
        }
        Command::TerrainSuite { seeds, duration, only, out } => {
            use rcf_lab::terrain_suite::{run_suite, suite_table, write_suite, SuiteTerrain};
            anyhow::ensure!(
                duration.is_finite() && duration > 2.0 && duration <= 3600.0,
                "--duration: expected a walking time in (2, 3600] s, found {duration}"
            );
            let terrains = if only.is_empty() {
                SuiteTerrain::ALL.to_vec()
            } else {
                only.iter().map(|id| SuiteTerrain::from_id(id)).collect::<Result<Vec<_>>>()?
            };
            rcf_lab::output::create_dir(&out)?; // before the runs: a bad folder loses nothing
            let cells = run_suite(&terrains, seeds, duration)?;
            out!("{}", suite_table(&cells));
            for p in write_suite(&out, &cells, seeds, duration)? {
                outln!("wrote {}", p.display());
            }
        }
        Command::Run { scenario, out, duration, quiet, engine, contact } => {
            run_scenario(&scenario, out, duration, quiet, engine.choice(contact))?
        }
        Command::EnginesCompare { out, contact } => out!("{}", engines_compare(out, contact.preset())?),
        Command::Trace(a) => trace_scenario(a)?,
        Command::Sweep(SweepCommand { action: Some(SweepAction::Merge { shards, out, quiet }), .. }) => {
            let files = shards.iter().map(|p| sweep::read_csv(p)).collect::<Result<Vec<_>>>()?;
            let (grid, rows) = sweep::merge(&files)?;
            let written = write_map(&out, &grid, &rows)?;
            if !quiet {
                outln!("merged {} files: {} cells", files.len(), rows.len());
                summary(&rows, &grid)?;
                for p in written {
                    outln!("wrote {}", p.display());
                }
            }
        }
        Command::Sweep(SweepCommand { action: None, run }) => run_sweep(run)?,
        Command::Serve { robot, host, port } => {
            let robot = rcf_lab::robot::Robot::named_or_file(&robot)?;
            rcf_lab::serve::serve(std::net::SocketAddr::new(host, port), robot)?
        }
    }
    Ok(())
}

fn run_sweep(a: SweepRun) -> Result<()> {
    let grid = SweepGrid {
        directions: a.directions as usize,
        phases: a.phases as usize,
        bisection: sweep::Bisection { lo: a.min_force, hi: a.max_force, tolerance: a.tolerance },
        duration: a.push_duration,
        push_recovery: a.push_recovery == OnOff::On,
        capture_model: match a.capture_model {
            ModelArg::Lip => rcf_control::push_recovery::CaptureModel::Lip,
            ModelArg::StiffStance => rcf_control::push_recovery::CaptureModel::StiffStance,
        },
        checks: a.check_below,
        engine: a.engine.choice(a.contact),
    };
    grid.validate()?;
    rcf_lab::output::create_dir(&a.out)?; // before the sweep: a bad folder loses nothing
    let shard = match a.shard {
        None => Shard::ALL,
        Some(ShardArg::Explicit(s)) => s,
        Some(ShardArg::Auto) => Shard::from_env(&|k| std::env::var(k).ok())?,
    };
    let progress = if a.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let style =
            indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} cells, eta {eta} {msg}")?
                .progress_chars("=> ");
        indicatif::ProgressBar::new(0).with_style(style)
    };
    let t0 = std::time::Instant::now();
    let rows = match a.threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n as usize)
            .build()
            .context("building the thread pool")?
            .install(|| sweep::run_sweep(&grid, shard, &progress))?,
        None => sweep::run_sweep(&grid, shard, &progress)?,
    };
    progress.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();
    let written = if shard.count > 1 {
        rcf_lab::output::create_dir(&a.out)?;
        let p = a.out.join(format!("robustness.shard-{}-of-{}.csv", shard.index, shard.count));
        sweep::write_csv(&p, &grid, shard, &rows)?;
        vec![p]
    } else {
        write_map(&a.out, &grid, &rows)?
    };
    if !a.quiet {
        let trials: usize = rows.iter().map(|r| r.trials).sum();
        outln!(
            "{} cells ({} trials) of {} in {wall:.1} s wall time ({} threads)",
            rows.len(),
            trials,
            grid.cell_count(),
            a.threads.map_or_else(rayon::current_num_threads, |n| n as usize)
        );
        summary(&rows, &grid)?;
        for p in written {
            outln!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// Writes DIR/robustness.csv and DIR/robustness.svg.
fn write_map(out: &std::path::Path, grid: &SweepGrid, rows: &[sweep::CellResult]) -> Result<Vec<PathBuf>> {
    rcf_lab::output::create_dir(out)?;
    let (csv, svg) = (out.join("robustness.csv"), out.join("robustness.svg"));
    sweep::write_csv(&csv, grid, Shard::ALL, rows)?;
    sweep::write_heatmap(&svg, grid, rows).with_context(|| format!("writing {}", svg.display()))?;
    Ok(vec![csv, svg])
}

/// Prints the map as a table: one row per phase, one column per direction.
fn summary(rows: &[sweep::CellResult], grid: &SweepGrid) -> Result<()> {
    let mut dirs: Vec<f64> = rows.iter().map(|r| r.direction_deg).collect();
    dirs.sort_by(f64::total_cmp);
    dirs.dedup();
    let mut phases: Vec<f64> = rows.iter().map(|r| r.phase).collect();
    phases.sort_by(f64::total_cmp);
    phases.dedup();
    outln!(
        "largest push held (N), push recovery {} (*: a smaller check push fell, bisected again below it):",
        if grid.push_recovery { "on" } else { "off" }
    );
    out!("  phase \\ dir");
    for d in &dirs {
        out!(" {:>6}", format!("{d}°"));
    }
    outln!();
    for p in &phases {
        out!("  {p:>11.3}");
        for d in &dirs {
            let cell = rows.iter().find(|r| r.direction_deg == *d && r.phase == *p);
            let s = match cell {
                None => "".to_string(),
                Some(r) => match (r.status, r.largest_force_held) {
                    (sweep::Bracket::HeldAtMax, Some(f)) => format!(">={f:.0}"),
                    (_, Some(f)) => format!("{f:.0}{}", if r.restarts > 0 { "*" } else { "" }),
                    (_, None) => format!("<{}", grid.bisection.lo),
                },
            };
            out!(" {s:>6}");
        }
        outln!();
    }
    Ok(())
}

fn run_scenario(
    path: &std::path::Path,
    out: Option<PathBuf>,
    duration: Option<f64>,
    quiet: bool,
    engine: rcf_lab::engines::EngineChoice,
) -> Result<()> {
    let mut scenario = rcf_lab::scenario::Scenario::from_file(path)?;
    if let Some(d) = duration {
        anyhow::ensure!(d.is_finite() && d > 0.0 && d <= 3600.0, "--duration: expected (0, 3600] s, found {d}");
        scenario.duration = d;
    }
    // The output folder before the run: a bad one loses nothing.
    rcf_lab::output::create_dir(&out.clone().unwrap_or_else(|| PathBuf::from("out").join(scenario.name())))?;
    let summary = match engine {
        rcf_lab::engines::EngineChoice::RcfSim => run_on_rcf_sim(&scenario, out, quiet)?,
        rcf_lab::engines::EngineChoice::Mujoco(preset) => run_on_mujoco(&scenario, out, quiet, preset)?,
    };
    if let Some(unmet) = scenario.expect.unmet(&summary) {
        anyhow::bail!("{}: {unmet}", scenario.file());
    }
    Ok(())
}

/// `rcf run` on rcf-sim.
fn run_on_rcf_sim(
    scenario: &rcf_lab::scenario::Scenario,
    out: Option<PathBuf>,
    quiet: bool,
) -> Result<rcf_lab::scenario::RunSummary> {
    run_and_write(scenario.build()?, out, quiet)
}

/// Runs a built scenario on its engine and writes the log, the plots and the 3D replay.
fn run_and_write<E: rcf_sim::Engine>(
    mut run: rcf_lab::scenario::ScenarioRun<E>,
    out: Option<PathBuf>,
    quiet: bool,
) -> Result<rcf_lab::scenario::RunSummary> {
    let t0 = std::time::Instant::now();
    let mut replay = rcf_lab::view::ReplayRecorder::new(&run.closed_loop, run.duration())?;
    while !run.finished() {
        run.step()?;
        replay.record_if_due(&run.closed_loop)?;
    }
    let wall = t0.elapsed().as_secs_f64();
    let dir = write_run(&run, out, wall, quiet)?;
    let html = dir.join(format!("{}.html", run.name()));
    rcf_lab::view::write_replay(&html, &replay.finish(run.name()))?;
    if !quiet {
        outln!("3D replay (open in a browser): {}", html.display());
    }
    Ok(run.summary())
}

/// `rcf run --engine mujoco`.
#[cfg(feature = "mujoco")]
fn run_on_mujoco(
    scenario: &rcf_lab::scenario::Scenario,
    out: Option<PathBuf>,
    quiet: bool,
    preset: rcf_mujoco::ContactPreset,
) -> Result<rcf_lab::scenario::RunSummary> {
    run_and_write(scenario.build_on(|w| Ok(rcf_lab::engines::mujoco_world(&w, preset)?))?, out, quiet)
}

/// Without the `mujoco` feature: the error saying how to build with it.
#[cfg(not(feature = "mujoco"))]
fn run_on_mujoco(
    _scenario: &rcf_lab::scenario::Scenario,
    _out: Option<PathBuf>,
    _quiet: bool,
    _preset: rcf_mujoco::ContactPreset,
) -> Result<rcf_lab::scenario::RunSummary> {
    Err(rcf_lab::engines::EngineError::NotBuilt("--engine mujoco").into())
}

/// `rcf engines-compare`: the table of [`rcf_lab::engines_compare`], also written to `out`.
#[cfg(feature = "mujoco")]
fn engines_compare(out: Option<PathBuf>, preset: rcf_mujoco::ContactPreset) -> Result<String> {
    use rcf_lab::engines_compare as ec;
    let rows = ec::run_comparison(&ec::trials(), preset)?;
    let table = ec::markdown(&rows, &format!("MuJoCo ({preset:?} contact)"));
    if let Some(path) = out {
        std::fs::write(&path, &table).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(table)
}

/// Without the `mujoco` feature: the error saying how to build with it.
#[cfg(not(feature = "mujoco"))]
fn engines_compare(_out: Option<PathBuf>, _preset: rcf_mujoco::ContactPreset) -> Result<String> {
    Err(rcf_lab::engines::EngineError::NotBuilt("engines-compare").into())
}

/// Writes a finished run's CSV log and plots into `out` (default out/NAME) and prints the
/// summary unless `quiet`; returns the directory.
fn write_run<E: rcf_sim::Engine>(
    run: &rcf_lab::scenario::ScenarioRun<E>,
    out: Option<PathBuf>,
    wall: f64,
    quiet: bool,
) -> Result<PathBuf> {
    let name = run.name().to_string();
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(&name));
    rcf_lab::output::create_dir(&dir)?;
    let csv = dir.join(format!("{name}.csv"));
    run.log().save_csv(&csv).with_context(|| format!("writing {}", csv.display()))?;
    let plots = run.log().write_plots(&dir, &name).with_context(|| format!("writing plots into {}", dir.display()))?;
    if !quiet {
        outln!("{}", run.summary());
        outln!("({wall:.2} s wall time.) Log: {} ({} rows); plots:", csv.display(), run.log().rows());
        for p in plots {
            outln!("  {}", p.display());
        }
    }
    Ok(dir)
}

fn trace_scenario(a: TraceArgs) -> Result<()> {
    let mut run = rcf_lab::scenario::Scenario::from_file(&a.scenario)?.build()?;
    let options = rcf_lab::scenario::TraceOptions {
        every: a.every,
        from: a.from,
        to: a.to,
        legs: a.legs,
        contacts: a.contacts,
        joints: a.joints,
        torques: a.torques,
    };
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    rcf_lab::scenario::trace(&mut run, &options, &mut out)?;
    std::io::Write::flush(&mut out).context("writing the trace")?;
    Ok(())
}
