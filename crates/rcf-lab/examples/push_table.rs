//! Push outcomes over force × diagonal pair, push recovery off and on:
//! `cargo run --release -p rcf-lab --example push_table -- [lateral|yaw]`.
use rcf_control::controller::ControllerParams;
use rcf_lab::experiments::{push_once, PushSpec};

fn main() {
    let yaw = std::env::args().nth(1).as_deref() == Some("yaw");
    let levels: Vec<f64> =
        if yaw { vec![50.0, 100.0, 150.0, 200.0, 300.0] } else { (2..=10).map(|k| 50.0 * k as f64).collect() };
    for pr in [false, true] {
        for pair in [0usize, 1] {
            let mut row = format!("PR {pr:5} pair {pair}:");
            for &f in &levels {
                let mut p = ControllerParams::default();
                p.push_recovery.enabled = pr;
                p.kinematic_adjustment = std::env::var("NOKA").is_err();
                if std::env::var("STIFF").is_ok() {
                    p.push_recovery.model = rcf_control::push_recovery::CaptureModel::StiffStance;
                }
                p.push_recovery.gain = std::env::var("PRGAIN").map(|x| x.parse().unwrap()).unwrap_or(1.0);
                if let Ok(k) = std::env::var("KP_STANCE") {
                    p.kp_stance = k.parse().unwrap();
                }
                p.inverse_dynamics = std::env::var("NO_ID").is_err();
                let s = PushSpec { pair_leg: pair, ..if yaw { PushSpec::yaw(f) } else { PushSpec::lateral(f) } };
                let o = push_once(p, &s, false).unwrap();
                row += &if yaw {
                    format!(" {f}:{}{:.0}°", if o.fell { "F" } else { "" }, o.yaw_displacement.to_degrees())
                } else {
                    format!(" {f}:{}", if o.fell { "F" } else { "ok" })
                };
            }
            println!("{row}");
        }
    }
}
