//! Criterion benches of the dynamics calls on HyQ (free-flyer + 12 revolute joints), with the
//! methodology of the Pinocchio anchor (`shared/anchors/pinocchio_bench.cpp`): 256 random but
//! fixed inputs, generated once from a fixed seed with the anchor's ranges, cycled through one
//! per call; the figure is ns per call. See `docs/benchmarks.md` for the comparison.
//!
//!     cargo bench -p rcf-dynamics --bench dynamics
//!
//! Input ranges (as in the anchor):
//! - `q`: `random_configuration`: base position uniform in `[-1, 1]³` (the anchor sets the
//!   free-flyer position limits to ±1), uniform random base orientation, joints uniform within
//!   their URDF limits;
//! - `v`, `a`: uniform in `[-1, 1]` (Eigen's `VectorXd::Random`);
//! - `tau`: uniform in `[-50, 50]`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rcf_dynamics as rd;
use rcf_dynamics::{Data, Model, ReferenceFrame};
use std::time::Duration;

/// Number of fixed inputs cycled through (the anchor's `N_CONF`).
const N_CONF: usize = 256;

struct Inputs {
    q: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    a: Vec<Vec<f64>>,
    tau: Vec<Vec<f64>>,
}

fn inputs(model: &Model) -> Inputs {
    let mut rng = ChaCha8Rng::seed_from_u64(12345);
    let sym = |rng: &mut ChaCha8Rng, scale: f64| -> Vec<f64> {
        (0..model.nv).map(|_| scale * (2.0 * rng.gen::<f64>() - 1.0)).collect()
    };
    let mut inp = Inputs { q: vec![], v: vec![], a: vec![], tau: vec![] };
    for _ in 0..N_CONF {
        let q = rd::random_configuration(model, &mut || rng.gen::<f64>());
        inp.q.push(q);
        inp.v.push(sym(&mut rng, 1.0));
        inp.a.push(sym(&mut rng, 1.0));
        inp.tau.push(sym(&mut rng, 50.0));
    }
    inp
}

/// Cycles over the fixed inputs, one per call.
struct Cycle(usize);

impl Cycle {
    #[inline(always)]
    fn next(&mut self) -> usize {
        let i = self.0;
        self.0 = (i + 1) % N_CONF;
        i
    }
}

fn benches(c: &mut Criterion) {
    let model = rd::hyq::model();
    let mut data = Data::new(&model);
    let inp = inputs(&model);
    let feet: Vec<_> = rd::hyq::FOOT_FRAMES.iter().map(|n| model.frame_id(n).expect("HyQ foot frame")).collect();
    let mut jf: Vec<DMatrix<f64>> = (0..4).map(|_| DMatrix::zeros(6, model.nv)).collect();

    // Sanity check (as the anchor's): M * aba(q, v, tau) + nle(q, v) == tau and rnea(aba) == tau.
    {
        let mut err: f64 = 0.0;
        for i in 0..N_CONF {
            let m = rd::crba(&model, &mut data, &inp.q[i]).unwrap().clone();
            let nle = rd::nonlinear_effects(&model, &mut data, &inp.q[i], &inp.v[i]).unwrap().clone();
            let ddq = rd::aba(&model, &mut data, &inp.q[i], &inp.v[i], &inp.tau[i], None).unwrap().clone();
            let tau = nalgebra::DVector::from_column_slice(&inp.tau[i]);
            err = err.max((&m * &ddq + &nle - &tau).amax());
            let t2 = rd::rnea(&model, &mut data, &inp.q[i], &inp.v[i], ddq.as_slice()).unwrap();
            err = err.max((t2 - &tau).amax());
        }
        assert!(err < 1e-6, "sanity check failed: max error {err:e}");
    }

    let mut k = Cycle(0);
    c.bench_function("rnea", |b| {
        b.iter(|| {
            let i = k.next();
            black_box(rd::rnea(&model, &mut data, &inp.q[i], &inp.v[i], &inp.a[i]).unwrap()[0])
        })
    });
    c.bench_function("nonlinear_effects", |b| {
        b.iter(|| {
            let i = k.next();
            black_box(rd::nonlinear_effects(&model, &mut data, &inp.q[i], &inp.v[i]).unwrap()[0])
        })
    });
    c.bench_function("aba", |b| {
        b.iter(|| {
            let i = k.next();
            black_box(rd::aba(&model, &mut data, &inp.q[i], &inp.v[i], &inp.tau[i], None).unwrap()[0])
        })
    });
    c.bench_function("crba", |b| {
        b.iter(|| {
            let i = k.next();
            black_box(rd::crba(&model, &mut data, &inp.q[i]).unwrap()[(0, 0)])
        })
    });
    c.bench_function("jacobians_4_feet", |b| {
        b.iter(|| {
            let i = k.next();
            rd::compute_joint_jacobians(&model, &mut data, &inp.q[i]).unwrap();
            rd::update_frame_placements(&model, &mut data).unwrap();
            for (f, j) in feet.iter().zip(jf.iter_mut()) {
                rd::frame_jacobian(&model, &data, *f, ReferenceFrame::LocalWorldAligned, j).unwrap();
            }
            black_box(jf[i & 3][(0, 0)])
        })
    });
    c.bench_function("fk_frames", |b| {
        b.iter(|| {
            let i = k.next();
            rd::forward_kinematics(&model, &mut data, &inp.q[i]).unwrap();
            rd::update_frame_placements(&model, &mut data).unwrap();
            black_box(data.world_x_frame[feet[0]].trans.z)
        })
    });
    c.bench_function("joint_jacobians", |b| {
        b.iter(|| {
            let i = k.next();
            rd::compute_joint_jacobians(&model, &mut data, &inp.q[i]).unwrap();
            black_box(data.jacobian[(0, 0)])
        })
    });
}

fn config() -> Criterion {
    // A 2-core shared machine: short runs, enough samples for a stable median.
    Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .sample_size(50)
        .noise_threshold(0.05)
}

criterion_group! {
    name = dynamics;
    config = config();
    targets = benches
}
criterion_main!(dynamics);
