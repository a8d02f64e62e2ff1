//! How often the simulator's contact iteration stops at its pass cap during a push trial:
//!
//! `cargo run --release -p rcf-lab --example solver_passes -- [FORCE] [PAIR] [CAP]`
//!
//! (a lateral push of FORCE N, default 400, for 1 s at the start of swing of PAIR's diagonal,
//! default 0 = LF/RH, push recovery on; the trial of `rcf_lab::experiments`, ending at a fall;
//! CAP overrides `SimConfig::max_contact_iterations`).
use anyhow::Result;
use clap::Parser;
use rcf_control::controller::ControllerParams;
use rcf_lab::experiments::{AfterFall, PushSpec, Warmup};
use rcf_sim::SimConfig;

#[derive(Parser)]
#[command(about = "Contact-iteration passes per step during a lateral push")]
struct Args {
    /// Lateral force [N].
    #[arg(default_value_t = 400.0)]
    force: f64,
    /// The push starts at the swing start of this leg's diagonal pair (0 = LF/RH, 1 = RF/LH).
    #[arg(default_value_t = 0)]
    pair: usize,
    /// The simulator's pass cap (default: `SimConfig::default()`'s).
    cap: Option<usize>,
}

fn main() -> Result<()> {
    let a = Args::parse();
    let mut cfg = SimConfig::default();
    if let Some(c) = a.cap {
        cfg.max_contact_iterations = c;
    }
    let cap = cfg.max_contact_iterations;
    let mut p = ControllerParams::default();
    p.push_recovery.enabled = true;
    let spec = PushSpec { pair_leg: a.pair, after_fall: AfterFall::Stop, ..PushSpec::lateral(a.force) };
    let (mut steps, mut at_cap, mut passes) = (0usize, 0usize, 0usize);
    let o = Warmup::new(p, cfg, a.pair)?.push_watched(&spec, false, |cl| {
        let n = cl.world.truth().solver_passes;
        steps += 1;
        passes += n;
        at_cap += usize::from(n >= cap);
    })?;
    println!(
        "{} N, pair {}, cap {cap}: {steps} steps, {at_cap} at the cap, mean passes {:.3}, fell {}, max roll {:.1}°",
        a.force,
        a.pair,
        passes as f64 / steps as f64,
        o.fell,
        o.max_roll.to_degrees()
    );
    Ok(())
}
