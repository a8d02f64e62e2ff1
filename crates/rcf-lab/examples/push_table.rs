//! Push outcomes over size × diagonal pair, push recovery off and on, while trotting in place:
//! `cargo run --release -p rcf-lab --example push_table -- [lateral|yaw|impulse]`.
//! - `lateral`: 1 s forces 100–500 N at the trunk's side centre; `ok` held, `F` fell;
//! - `yaw`: 1 s torques 50–300 N·m; the yaw displacement (`F` before it: fell);
//! - `impulse`: 0.1 s lateral forces giving 10–80 N·s.
//!
//! Environment switches for experiments: `STIFF` (stiff-stance capture point), `NOKA` (kinematic
//! adjustment off), `PRGAIN=k` (scale of the offsets), `KP_STANCE=k`, `NO_ID` (no inverse dynamics),
//! `MU=μ` (ground friction), `NOISE_SEED=s` (typical sensor noise, seed s), `LEVELS=a,b,...` (the push sizes), `DIR=deg` (lateral mode: push along
//! that direction at the sweep's point), `NO_YAW_PR` (push recovery without its yaw term),
//! `KA_GAIN=k` (kinematic adjustment gain), `ID_LOADED_ONLY` (the inverse dynamics' contact set: only the
//! planned-stance legs whose foot is loaded).
use rcf_control::controller::ControllerParams;
use rcf_lab::experiments::{push_once_with, PushSpec};

fn params(pr: bool) -> ControllerParams {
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
    p.id_loaded_legs_only = std::env::var("ID_LOADED_ONLY").is_ok();
    if std::env::var("NO_YAW_PR").is_ok() {
        p.push_recovery.yaw_lever = Some(0.0);
    }
    if let Ok(k) = std::env::var("KA_GAIN") {
        p.kinematic_adjustment_gain = k.parse().unwrap();
    }
    p
}

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_else(|| "lateral".into());
    let levels: Vec<f64> = match std::env::var("LEVELS") {
        Ok(l) => l.split(',').map(|x| x.parse().unwrap()).collect(),
        Err(_) => default_levels(&mode),
    };

    for pr in [false, true] {
        for pair in [0usize, 1] {
            let mut row = format!("PR {pr:5} pair {pair}:");
            for &f in &levels {
                let s = match mode.as_str() {
                    "yaw" => PushSpec::yaw(f),
                    "impulse" => PushSpec { duration: 0.1, ..PushSpec::lateral(f / 0.1) },
                    _ => match std::env::var("DIR") {
                        // A push along `DIR` degrees (0 forward, 90 left) at the sweep's point.
                        Ok(d) => PushSpec::along(f, d.parse().unwrap()),
                        Err(_) => PushSpec::lateral(f),
                    },
                };
                let mut cfg = rcf_sim::SimConfig::default();
                if let Ok(mu) = std::env::var("MU") {
                    cfg.contact.friction = mu.parse().unwrap();
                }
                if let Ok(seed) = std::env::var("NOISE_SEED") {
                    cfg.sensors = rcf_sim::SensorConfig::typical();
                    cfg.seed = seed.parse().unwrap();
                }
                let o = push_once_with(params(pr), cfg, &PushSpec { pair_leg: pair, ..s }, false).unwrap();
                let mark = if o.fell { "F" } else { "ok" };
                row += &match mode.as_str() {
                    "yaw" => format!(" {f}:{}{:.0}°", if o.fell { "F" } else { "" }, o.yaw_displacement.to_degrees()),
                    "impulse" => format!(" {f}N·s:{mark}"),
                    _ => format!(" {f}:{mark}"),
                };
            }
            println!("{row}");
        }
    }
}

fn default_levels(mode: &str) -> Vec<f64> {
    match mode {
        "yaw" => vec![50.0, 100.0, 150.0, 200.0, 300.0],
        "impulse" => (1..=8).map(|k| 10.0 * k as f64).collect(),
        _ => (2..=10).map(|k| 50.0 * k as f64).collect(),
    }
}
