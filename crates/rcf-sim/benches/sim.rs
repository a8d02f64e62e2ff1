//! Criterion benches of the simulator step: HyQ standing on its four feet on flat ground, with
//! constant joint torques (physics only) and with a joint PD stand controller reading the
//! sensors, at dt = 1 ms (the default) and 2 ms. The anchor is MuJoCo 4.0.1 on the same HyQ on
//! this machine: 8.7 µs per step at dt = 2 ms, a real-time factor of ~230
//! (`shared/anchors/RESULTS.md`).
//!
//!     cargo bench -p rcf-sim --bench sim
//!
//! Each case starts from a state settled for 2 s under the PD stand, and restores that snapshot
//! every 500 steps (the constant-torque stand has no feedback and would slowly sag); the restore
//! is amortised over those steps. After criterion, a plain timing loop prints µs per step and
//! the real-time factor `dt / t_step` for each case.

use criterion::{black_box, Criterion};
use rcf_sim::{SimConfig, Snapshot, World};
use std::time::Instant;

#[path = "../tests/common/mod.rs"]
mod common;
use common::{hyq_world, StandController};

const RESTORE_EVERY: usize = 500;

fn settled(dt: f64) -> (World, Snapshot, StandController) {
    let config = SimConfig { dt, ..SimConfig::default() };
    let mut w = hyq_world(config, 0.0);
    let ctl = StandController::hyq(w.model(), 400.0, 15.0);
    let mut tau = vec![0.0; 12];
    for _ in 0..(2.0 / dt).round() as usize {
        ctl.torques(w.sensors(), &mut tau);
        w.step(&tau).unwrap();
    }
    assert_eq!(w.truth().active_contacts, 4);
    let snap = w.snapshot();
    (w, snap, ctl)
}

/// One step of each case; `pd` selects the PD stand, else constant feed-forward torques.
fn run_steps(
    w: &mut World,
    snap: &Snapshot,
    ctl: &StandController,
    pd: bool,
    n: usize,
    tau: &mut [f64],
    count: &mut usize,
) {
    for _ in 0..n {
        if *count % RESTORE_EVERY == 0 {
            w.restore(snap).unwrap();
        }
        *count += 1;
        if pd {
            ctl.torques(w.sensors(), tau);
        } else {
            tau.copy_from_slice(&ctl.tau_ff);
        }
        w.step(black_box(tau)).unwrap();
    }
}

fn bench_stand(c: &mut Criterion) {
    let mut g = c.benchmark_group("hyq_stand");
    for dt in [1e-3, 2e-3] {
        let (mut w, snap, ctl) = settled(dt);
        for pd in [false, true] {
            let name = format!("{}_dt{}ms", if pd { "pd_stand" } else { "constant_torque" }, dt * 1e3);
            let mut tau = vec![0.0; 12];
            let mut count = 0;
            g.bench_function(&name, |b| b.iter(|| run_steps(&mut w, &snap, &ctl, pd, 1, &mut tau, &mut count)));
        }
    }
    g.finish();
}

/// Median of 5 timed runs of 20 000 steps per case: µs/step and real-time factor.
fn rtf_summary() {
    println!("\nreal-time factor (median of 5 runs x 20000 steps):");
    for dt in [1e-3, 2e-3] {
        let (mut w, snap, ctl) = settled(dt);
        for pd in [false, true] {
            let mut tau = vec![0.0; 12];
            let mut count = 0;
            run_steps(&mut w, &snap, &ctl, pd, 2000, &mut tau, &mut count);
            let mut times: Vec<f64> = (0..5)
                .map(|_| {
                    let t0 = Instant::now();
                    run_steps(&mut w, &snap, &ctl, pd, 20_000, &mut tau, &mut count);
                    t0.elapsed().as_secs_f64() / 20_000.0
                })
                .collect();
            times.sort_by(f64::total_cmp);
            let t = times[2];
            println!(
                "  {:<16} dt {:.0} ms: {:.2} us/step, real-time factor {:.0} (MuJoCo 4.0.1 anchor: 8.71 us/step at 2 ms, RTF 230); contacts at the end: {}",
                if pd { "pd_stand" } else { "constant_torque" },
                dt * 1e3,
                t * 1e6,
                dt / t,
                w.truth().active_contacts
            );
        }
    }
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench_stand(&mut c);
    c.final_summary();
    rtf_summary();
}
