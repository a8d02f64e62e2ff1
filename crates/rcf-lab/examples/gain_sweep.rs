//! The gain sweep behind the controller defaults: each configuration trots 18 s in place,
//! forward at 0.35 m/s, sideways at 0.15 m/s and turning at 0.3 rad/s; prints fell (`F`) or `ok`,
//! the mean speed (or yaw rate), the largest roll and pitch \[deg\].
//!
//! `cargo run --release -p rcf-lab --example gain_sweep -- [--trunk-kp 300,600] [--stance-kp 300,450]
//! [--kinematic-adjustment false,true] [--max-acceleration 0.25,1.0]`
//!
//! Every combination of the lists is run; the trunk controller's roll/pitch D gains are a tenth of
//! the P gain, the stance joints' D gain a thirtieth.
use anyhow::Result;
use clap::Parser;
use rcf_control::controller::{Command, ControllerParams};
use rcf_lab::closed_loop::hyq_on_flat_ground;

#[derive(Parser)]
#[command(about = "Trot in place, forward, sideways and turning for every combination of the gains")]
struct Args {
    /// Trunk-controller roll and pitch P gains [N·m/rad].
    #[arg(long, value_delimiter = ',', default_value = "300,600")]
    trunk_kp: Vec<f64>,
    /// Stance joint P gains [N·m/rad].
    #[arg(long, value_delimiter = ',', default_value = "300,450")]
    stance_kp: Vec<f64>,
    /// Kinematic adjustment off and/or on.
    #[arg(long, value_delimiter = ',', default_value = "false,true")]
    kinematic_adjustment: Vec<bool>,
    /// Limits of the commanded acceleration [m/s²].
    #[arg(long, value_delimiter = ',', default_value = "0.25,1.0")]
    max_acceleration: Vec<f64>,
}

/// One motion with `p`: prints its outcome.
fn run(p: ControllerParams, vx: f64, vy: f64, wz: f64) -> Result<String> {
    let mut cl = hyq_on_flat_ground(p)?;
    cl.run_and_measure(2.0, 2.0)?;
    cl.controller.set_command(Command {
        walk: true,
        forward_velocity: vx,
        lateral_velocity: vy,
        yaw_rate: wz,
        ..Command::default()
    })?;
    let m = cl.run_and_measure(4.0, 22.0)?;
    Ok(format!(
        "{}{:.2}/{:.2}/{:.1}",
        if m.fell { "F" } else { "ok " },
        m.mean_forward_speed.max(m.mean_lateral_speed).max(m.mean_yaw_rate),
        m.max_roll.to_degrees(),
        m.max_pitch.to_degrees()
    ))
}

fn main() -> Result<()> {
    let a = Args::parse();
    for &ka in &a.kinematic_adjustment {
        for &acc in &a.max_acceleration {
            for &tkp in &a.trunk_kp {
                for &kps in &a.stance_kp {
                    let mut p = ControllerParams {
                        kinematic_adjustment: ka,
                        kp_stance: kps,
                        kd_stance: kps / 30.0,
                        max_acceleration: acc,
                        ..ControllerParams::default()
                    };
                    p.trunk.kp_roll = tkp;
                    p.trunk.kp_pitch = tkp;
                    p.trunk.kd_roll = tkp / 10.0;
                    p.trunk.kd_pitch = tkp / 10.0;
                    let r = [(0.0, 0.0, 0.0), (0.35, 0.0, 0.0), (0.0, 0.15, 0.0), (0.0, 0.0, 0.3)]
                        .iter()
                        .map(|&(vx, vy, wz)| run(p, vx, vy, wz))
                        .collect::<Result<Vec<String>>>()?;
                    println!("KA {ka:5} acc {acc} TKP {tkp} KPs {kps}: {}", r.join("  "));
                }
            }
        }
    }
    Ok(())
}
