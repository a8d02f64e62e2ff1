//! The lateral-sequence walk over its cadences: D_f 0.6, 0.7, 0.8 × 0.5, 0.8, 1.2 Hz at 0.15 m/s
//! (default controller and coupling). Prints whether HyQ fell, its speed, largest roll and pitch,
//! and the oscillators' lift-off lags of RF, LH, RH behind LF (target 0.5, 0.75, 0.25).
//!
//! `cargo run --release -p rcf-lab --example walk_gait [speed]`
use rcf_control::controller::{Command, ControllerParams};
use rcf_control::cpg::Gait;
use rcf_lab::closed_loop::hyq_on_flat_ground;

fn main() -> anyhow::Result<()> {
    let v: f64 = std::env::args().nth(1).map(|s| s.parse()).transpose()?.unwrap_or(0.15);
    println!("| D_f | f (Hz) | L_s (m) | fell | speed (m/s) | max roll / pitch (°) | duty factor (feet) |");
    println!("|---|---|---|---|---|---|---|");
    for df in [0.6, 0.7, 0.8] {
        for f in [0.5, 0.8, 1.2] {
            let mut cl = hyq_on_flat_ground(ControllerParams::default())?;
            cl.run_and_measure(2.0, 2.0)?;
            let c = Command {
                walk: true,
                gait: Gait::Walk,
                duty_factor: df,
                step_frequency_hz: f,
                forward_velocity: v,
                ..Command::default()
            };
            cl.controller.set_command(c)?;
            let m = cl.run_and_measure(6.0, 22.0)?;
            println!(
                "| {df} | {f} | {:.3} | {} | {:.3} | {:.1} / {:.1} | {:.2} |",
                v * df / f,
                if m.fell { "**yes**" } else { "no" },
                m.mean_forward_speed,
                m.max_roll.to_degrees(),
                m.max_pitch.to_degrees(),
                m.duty_factor
            );
        }
    }
    Ok(())
}
