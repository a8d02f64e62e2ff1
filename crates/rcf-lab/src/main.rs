//! `rcf`: the command-line front end of the project.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use rcf_dynamics::{self as dy, Model, RootJoint};
use std::path::PathBuf;

mod model_report;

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
    }
    Ok(())
}
