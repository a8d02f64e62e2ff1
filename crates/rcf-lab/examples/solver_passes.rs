//! How often the simulator's contact iteration stops at its pass cap during a push trial:
//! `cargo run --release -p rcf-lab --example solver_passes -- FORCE PAIR [CAP]`
//! (a lateral push of FORCE N for 1 s at the start of swing of PAIR's diagonal, push recovery on).
use rcf_control::controller::ControllerParams;
use rcf_lab::experiments::{trotting_in_place_with, PushSpec};
use rcf_sim::{Axes, Disturbance, DisturbanceKind, SimConfig, Start};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let f: f64 = a.get(1).map(|s| s.parse().unwrap()).unwrap_or(400.0);
    let pair: usize = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(0);
    let mut cfg = SimConfig::default();
    if let Some(c) = a.get(3) {
        cfg.max_contact_iterations = c.parse().unwrap();
    }
    let cap = cfg.max_contact_iterations;
    let mut p = ControllerParams::default();
    p.push_recovery.enabled = true;
    let mut cl = trotting_in_place_with(p, cfg).unwrap();
    let s = PushSpec::lateral(f);
    let id = cl
        .world
        .add_disturbance(Disturbance {
            body: "trunk".into(),
            kind: DisturbanceKind::Force { force: s.force, point: s.point },
            axes: Axes::World,
            start: Start::OnTrigger,
            duration: 1.0,
        })
        .unwrap();
    let (mut steps, mut at_cap, mut passes) = (0usize, 0usize, 0usize);
    let mut count = |cl: &rcf_lab::closed_loop::ClosedLoop| {
        let n = cl.world.truth().solver_passes;
        steps += 1;
        passes += n;
        at_cap += (n >= cap) as usize;
    };
    let tm = cl.world.time() + 2.0;
    cl.step_until_swing_start(pair, tm).unwrap();
    cl.world.trigger_disturbance(id).unwrap();
    let t0 = cl.world.time();
    let mut max_roll: f64 = 0.0;
    while cl.world.time() < t0 + 4.0 {
        cl.step().unwrap();
        count(&cl);
        max_roll = max_roll.max(cl.world.truth().base_orientation.euler_angles().0.abs());
        if rcf_lab::closed_loop::has_fallen(cl.world.truth()) {
            break;
        }
    }
    println!(
        "{f} N, pair {pair}, cap {cap}: {steps} steps, {at_cap} at the cap, mean passes {:.3}, fell {}, max roll {:.1}°",
        passes as f64 / steps as f64,
        rcf_lab::closed_loop::has_fallen(cl.world.truth()),
        max_roll.to_degrees()
    );
}
