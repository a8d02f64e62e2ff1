//! Walk-gait cadences and CPG coupling gains with the default controller: which ones walk
//! (`rcf walk --gait walk` runs one cadence with the default coupling).
//!
//! `cargo run --release -p rcf-lab --example walk_gait`
use rcf_control::controller::{Command, ControllerParams};
use rcf_control::cpg::Gait;
use rcf_lab::closed_loop::hyq_on_flat_ground;

fn main() -> anyhow::Result<()> {
    for (df, f, v, h) in [
        (0.65, 1.2, 0.15, 0.08),
        (0.6, 1.2, 0.15, 0.08),
        (0.7, 1.0, 0.1, 0.08),
        (0.75, 0.8, 0.1, 0.05),
        (0.65, 1.4, 0.2, 0.08),
        (0.6, 1.6, 0.2, 0.08),
    ] {
        for cg in [0.5, 1.0, 2.0] {
            let mut cl = hyq_on_flat_ground(ControllerParams::default())?;
            cl.run_and_measure(2.0, 2.0)?;
            cl.controller.set_command(Command {
                walk: true,
                gait: Gait::Walk,
                duty_factor: df,
                step_frequency_hz: f,
                forward_velocity: v,
                step_height: h,
                ..Command::default()
            })?;
            let mut p = *cl.controller.state.cpg.params();
            p.coupling_gain = cg;
            cl.controller.state.cpg.set_params(p)?;
            let m = cl.run_and_measure(4.0, 14.0)?;
            println!(
                "Df {df} f {f} v {v} H {h} coupling {cg}: fell {} v {:.3} roll {:.1} pitch {:.1} Df {:.2}",
                m.fell,
                m.mean_forward_speed,
                m.max_roll.to_degrees(),
                m.max_pitch.to_degrees(),
                m.duty_factor
            );
        }
    }
    Ok(())
}
