//! Held or fell over a range of forces for one push direction and phase of `rcf sweep` (from one
//! warm-up): shows where the outcome is not monotonic in the force, which the sweep's bisection
//! assumes.
//!
//! `cargo run --release -p rcf-lab --example push_scan -- [DIRECTION_DEG] [PHASE] [MAX_N] [STEP_N] [on|off]`
//! (defaults `90 0 300 10 off`: pushes to the left at the swing start of LF/RH, 0–300 N in 10 N
//! steps, push recovery off).
use anyhow::{ensure, Result};
use clap::{Parser, ValueEnum};
use rcf_control::push_recovery::CaptureModel;
use rcf_lab::sweep::{push_trial_from, warmup, PushTrial};

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum OnOff {
    On,
    Off,
}

#[derive(Parser)]
#[command(
    about = "Held or fell over a range of forces for one direction and phase of the sweep",
    allow_negative_numbers = true
)]
struct Args {
    /// Push direction [deg] (0 forward, 90 left).
    #[arg(default_value_t = 90.0)]
    direction_deg: f64,
    /// Push phase: fraction of the gait cycle after the swing start of LF/RH, in [0, 1).
    #[arg(default_value_t = 0.0)]
    phase: f64,
    /// Largest force [N].
    #[arg(default_value_t = 300.0)]
    max: f64,
    /// Force step [N] (> 0).
    #[arg(default_value_t = 10.0)]
    step: f64,
    /// Push recovery.
    #[arg(value_enum, default_value = "off")]
    push_recovery: OnOff,
}

fn main() -> Result<()> {
    let a = Args::parse();
    ensure!(a.step.is_finite() && a.step > 0.0, "STEP_N: expected a force step > 0 N, found {}", a.step);
    ensure!(a.max.is_finite(), "MAX_N: expected a finite force, found {}", a.max);
    let push_recovery = a.push_recovery == OnOff::On;
    let w = warmup(push_recovery, CaptureModel::Lip)?;
    let mut line = String::new();
    let mut f = 0.0;
    while f <= a.max + 1e-9 {
        let trial = PushTrial {
            force: f,
            direction_deg: a.direction_deg,
            phase: a.phase,
            push_recovery,
            ..PushTrial::default()
        };
        let o = push_trial_from(&w, &trial)?;
        line.push_str(&format!("{f:.0}:{} ", if o.fell { "FELL" } else { "held" }));
        f += a.step;
    }
    let pr = if push_recovery { "on" } else { "off" };
    println!("direction {}°, phase {}, push recovery {pr}: {line}", a.direction_deg, a.phase);
    Ok(())
}
