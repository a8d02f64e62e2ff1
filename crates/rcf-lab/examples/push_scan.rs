//! Held or fell over a range of forces for one push direction and phase (from one warm-up): shows
//! where the outcome is not monotonic in the force, which the bisection of `rcf sweep` assumes.
//! `cargo run --release -p rcf-lab --example push_scan -- [direction_deg] [phase] [max_N] [step_N] [on|off]`
use rcf_lab::sweep::{push_trial_from, PushTrial, Warmup};

fn main() -> anyhow::Result<()> {
    let arg = |i: usize, d: &str| std::env::args().nth(i).unwrap_or_else(|| d.to_string());
    let direction_deg: f64 = arg(1, "90").parse()?;
    let phase: f64 = arg(2, "0").parse()?;
    let max: f64 = arg(3, "300").parse()?;
    let step: f64 = arg(4, "10").parse()?;
    let push_recovery = arg(5, "off") == "on";
    let warmup = Warmup::new(push_recovery)?;
    let mut line = String::new();
    let mut f = 0.0;
    while f <= max + 1e-9 {
        let o = push_trial_from(
            &warmup,
            &PushTrial { force: f, direction_deg, phase, duration: 1.0, push_recovery, ..PushTrial::default() },
        )?;
        line.push_str(&format!("{f:.0}:{} ", if o.held { "held" } else { "FELL" }));
        f += step;
    }
    println!("direction {direction_deg}°, phase {phase}, push recovery {}: {line}", arg(5, "off"));
    Ok(())
}
