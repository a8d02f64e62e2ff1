//! The gain sweep behind the controller defaults: each configuration trots 18 s in place,
//! forward at 0.35 m/s, sideways at 0.15 m/s and turning at 0.3 rad/s; prints fell/ok, the
//! mean speed (or yaw rate), the largest roll and pitch [deg]. `TKPS=600,2000 KA_ONLY=1` picks
//! the trunk-controller gains and only the kinematic-adjustment-on cases.
//! `cargo run --release -p rcf-lab --example gain_sweep`
use rcf_control::controller::{Command, ControllerParams};
use rcf_lab::closed_loop::hyq_on_flat_ground;

fn run(p: ControllerParams, vx: f64, vy: f64, wz: f64) -> String {
    let mut cl = hyq_on_flat_ground(p);
    cl.run_and_measure(2.0, 2.0).unwrap();
    cl.controller
        .set_command(Command {
            walk: true,
            forward_velocity: vx,
            lateral_velocity: vy,
            yaw_rate: wz,
            ..Command::default()
        })
        .unwrap();
    let m = cl.run_and_measure(4.0, 22.0).unwrap();
    format!(
        "{}{:.2}/{:.2}/{:.1}",
        if m.fell { "F" } else { "ok " },
        m.mean_forward_speed.max(m.mean_lateral_speed).max(m.mean_yaw_rate),
        m.max_roll.to_degrees(),
        m.max_pitch.to_degrees()
    )
}

fn main() {
    let tkps: Vec<f64> =
        std::env::var("TKPS").map(|v| v.split(',').map(|x| x.parse().unwrap()).collect()).unwrap_or(vec![300.0, 600.0]);
    let kas: Vec<bool> = if std::env::var("KA_ONLY").is_ok() { vec![true] } else { vec![false, true] };
    let accs: Vec<f64> = if std::env::var("KA_ONLY").is_ok() { vec![0.5] } else { vec![0.25, 1.0] };
    for &ka in &kas {
        for &acc in &accs {
            for &tkp in &tkps {
                for kps in [300.0, 450.0] {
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
                    let r: Vec<String> = [(0.0, 0.0, 0.0), (0.35, 0.0, 0.0), (0.0, 0.15, 0.0), (0.0, 0.0, 0.3)]
                        .iter()
                        .map(|&(a, b, c)| run(p, a, b, c))
                        .collect();
                    println!("KA {ka:5} acc {acc} TKP {tkp} KPs {kps}: {}", r.join("  "));
                }
            }
        }
    }
}
