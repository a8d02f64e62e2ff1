//! One controller tick (`Controller::step`) on measurements recorded from a closed-loop trot at
//! 0.35 m/s with every block of motion control on (push recovery too, with the stiff-stance
//! capture point), and one closed-loop step (controller + simulator).
//! `cargo bench -p rcf-lab --bench controller_tick`

use criterion::{criterion_group, criterion_main, Criterion};
use rcf_control::controller::{Command, ControllerParams};
use rcf_lab::closed_loop::{hyq_on_flat_ground, measurement};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let mut params = ControllerParams::default();
    params.push_recovery.enabled = true;
    params.push_recovery.model = rcf_control::push_recovery::CaptureModel::StiffStance;
    let mut cl = hyq_on_flat_ground(params).unwrap();
    cl.run_and_measure(2.0, 2.0).unwrap();
    cl.controller.set_command(Command { walk: true, forward_velocity: 0.35, ..Command::default() }).unwrap();
    cl.run_and_measure(4.0, 4.0).unwrap();
    // 2000 ticks of real sensor data, and the controller state at their start.
    let start = cl.controller.clone();
    let mut recorded = Vec::with_capacity(2000);
    for _ in 0..2000 {
        recorded.push(measurement(cl.world.sensors()).unwrap());
        cl.step().unwrap();
    }
    let mut g = c.benchmark_group("controller");
    g.warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3)).sample_size(50);
    let mut ctrl = start.clone();
    let mut k = 0;
    g.bench_function("tick_trot", |b| {
        b.iter(|| {
            if k == recorded.len() {
                ctrl = start.clone();
                k = 0;
            }
            let out = ctrl.step(black_box(&recorded[k]));
            k += 1;
            black_box(out)
        })
    });
    g.bench_function("closed_loop_step", |b| b.iter(|| black_box(cl.step().unwrap())));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
