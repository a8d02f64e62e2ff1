//! One push with a printed trace: `cargo run --release -p rcf-lab --example push_trace -- FORCE PR(0|1) [PAIR] [DURATION]`.
use rcf_control::controller::ControllerParams;
use rcf_lab::experiments::{push_once, PushSpec};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let f: f64 = a.get(1).map(|s| s.parse().unwrap()).unwrap_or(100.0);
    let mut p = ControllerParams::default();
    p.push_recovery.enabled = a.get(2).map(|s| s == "1").unwrap_or(false);
    if std::env::var("STIFF").is_ok() {
        p.push_recovery.model = rcf_control::push_recovery::CaptureModel::StiffStance;
    }
    let pair = a.get(3).map(|s| s.parse().unwrap()).unwrap_or(0);
    let dur: f64 = a.get(4).map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let o = push_once(p, &PushSpec { pair_leg: pair, duration: dur, ..PushSpec::lateral(f) }, true).unwrap();
    for s in o.trace.iter().step_by(5) {
        println!(
            "t {:.2} y {:.3} z {:.3} roll {:6.1} pitch {:6.1} yaw {:6.1}",
            s.t,
            s.position.y,
            s.position.z,
            s.rpy.x.to_degrees(),
            s.rpy.y.to_degrees(),
            s.rpy.z.to_degrees()
        );
    }
    println!("fell {} max roll {:.1}", o.fell, o.max_roll.to_degrees());
}
