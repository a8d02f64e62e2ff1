//! Gait transitions while moving ([`rcf_lab::gait_change`]): for every pair of trot, walk, pace
//! and bound at 0.3 m/s, whether HyQ fell, its speed before, during and after the change, the
//! largest roll and pitch, and the lift-off lags of RF, LH, RH behind LF after the change.
//!
//! `cargo run --release -p rcf-lab --example gait_transitions [D_f] [f_Hz]` (default: the paper's
//! cadence, D_f 0.55, 1.604 Hz)
use rcf_control::controller::Command;
use rcf_control::cpg::Gait;
use rcf_lab::gait_change::gait_change;

fn main() -> anyhow::Result<()> {
    let arg =
        |n: usize, default: f64| std::env::args().nth(n).map(|s| s.parse()).transpose().map(|x| x.unwrap_or(default));
    let (df, f) = (arg(1, 0.55)?, arg(2, 0.35 * 0.55 / 0.12)?);
    let c = Command { forward_velocity: 0.3, duty_factor: df, step_frequency_hz: f, ..Command::default() };
    println!("0.3 m/s, D_f {df}, {f:.3} Hz");
    let gaits = [Gait::Trot, Gait::Walk, Gait::Pace, Gait::Bound];
    println!("| from → to | fell | speed before / during / after [m/s] | max roll / pitch [°] | lags RF, LH, RH after (target) | pattern error |");
    println!("|---|---|---|---|---|---|");
    for a in gaits {
        for b in gaits.into_iter().filter(|&b| b != a) {
            let g = gait_change(a, b, &c)?;
            let roll = [g.before, g.during, g.after].iter().map(|m| m.max_roll).fold(0.0, f64::max);
            let pitch = [g.before, g.during, g.after].iter().map(|m| m.max_pitch).fold(0.0, f64::max);
            let t = b.phase_lags();
            println!(
                "| {a:?} → {b:?} | {} | {:.2} / {:.2} / {:.2} | {:.1} / {:.1} | {:.2} {:.2} {:.2} ({} {} {}) | {:.3} |",
                if g.fell() { "**yes**" } else { "no" },
                g.before.mean_forward_speed,
                g.during.mean_forward_speed,
                g.after.mean_forward_speed,
                roll.to_degrees(),
                pitch.to_degrees(),
                g.lags[0],
                g.lags[1],
                g.lags[2],
                t[1],
                t[2],
                t[3],
                g.pattern_error()
            );
        }
    }
    Ok(())
}
