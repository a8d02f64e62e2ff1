//! Short lateral impulses (0.1 s) during a trot in place, push recovery off and on:
//! `cargo run --release -p rcf-lab --example impulse_table`.
use rcf_control::controller::ControllerParams;
use rcf_lab::experiments::{push_once, PushSpec};

fn main() {
    let dur: f64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(0.1);
    for pr in [false, true] {
        for pair in [0usize, 1] {
            let mut row = format!("PR {pr:5} pair {pair}:");
            for k in 1..=8 {
                // Impulse k·10 N·s: Δv = k·10/86.8 m/s.
                let f = 10.0 * k as f64 / dur;
                let mut p = ControllerParams::default();
                p.push_recovery.enabled = pr;
                p.kinematic_adjustment = std::env::var("NOKA").is_err();
                if std::env::var("STIFF").is_ok() {
                    p.push_recovery.model = rcf_control::push_recovery::CaptureModel::StiffStance;
                }
                p.push_recovery.gain = std::env::var("PRGAIN").map(|x| x.parse().unwrap()).unwrap_or(1.0);
                if let Ok(k) = std::env::var("TRUNK_SCALE") {
                    let k: f64 = k.parse().unwrap();
                    p.trunk.kp_roll *= k;
                    p.trunk.kd_roll *= k;
                    p.trunk.kp_pitch *= k;
                    p.trunk.kd_pitch *= k;
                }
                if let Ok(k) = std::env::var("HEIGHT_SCALE") {
                    let k: f64 = k.parse().unwrap();
                    p.trunk.kp_height *= k;
                    p.trunk.kd_height *= k;
                }
                let s = PushSpec { pair_leg: pair, duration: dur, ..PushSpec::lateral(f) };
                let o = push_once(p, &s, false).unwrap();
                row += &format!(" {}N·s:{}", 10 * k, if o.fell { "F" } else { "ok" });
            }
            println!("{row}");
        }
    }
}
