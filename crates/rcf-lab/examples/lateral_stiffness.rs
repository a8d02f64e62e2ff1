//! Lateral stiffness of the standing robot's legs: the model's per-leg stiffness and capture
//! factor, then small constant lateral forces on the trunk and the steady displacement
//! (`rcf_lab::reproduce::standing_lateral_response`; `rcf reproduce` reports the 50 N one).
//!
//! `cargo run --release -p rcf-lab --example lateral_stiffness -- [--forces 25,50,100]`
use anyhow::Result;
use clap::Parser;
use rcf_control::controller::{Command, ControllerParams};
use rcf_lab::closed_loop::hyq_on_flat_ground;
use rcf_lab::engines::EngineChoice;
use rcf_lab::reproduce::{standing_lateral_response, Runner};

#[derive(Parser)]
#[command(about = "The standing robot's lateral stiffness under small constant forces")]
struct Args {
    /// Lateral forces on the trunk origin [N].
    #[arg(long, value_delimiter = ',', default_value = "25,50,100")]
    forces: Vec<f64>,
}

fn main() -> Result<()> {
    let a = Args::parse();
    let p = ControllerParams::default();
    let c = Command::default();
    let cl = hyq_on_flat_ground(p)?;
    let k_leg = cl.controller.nominal_stance().leg_lateral_stiffness;
    let m = cl.world.model().total_mass();
    let (g, h) = (cl.world.model().gravity.norm(), p.stance_height);
    let k2 = 2.0 * k_leg / m;
    let t = rcf_control::push_recovery::capture_time(h, g, k2, c.duty_factor / c.step_frequency_hz);
    println!(
        "model: one stance leg's lateral stiffness {:.0} N/m (from the joint PD), two legs over the mass {k2:.1} 1/s², g/h {:.1} 1/s²; capture factor {t:.4} s vs the paper's {:.4} s",
        k_leg,
        g / h,
        (h / g).sqrt()
    );
    for &f in &a.forces {
        let r = standing_lateral_response(f, Runner { engine: EngineChoice::RcfSim, progress: false })?;
        println!(
            "F {f:5.0} N: Δy {:.4} m, Δroll {:.3}°, stiffness F/Δy {:.0} N/m (4 legs; m g / h = {:.0} N/m), slipping {}",
            r.displacement,
            r.roll_change.to_degrees(),
            r.stiffness(),
            m * g / 0.595,
            r.slipping
        );
    }
    Ok(())
}
