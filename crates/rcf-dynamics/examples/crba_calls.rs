//! A driver for instruction counts (callgrind) of the CRBAs (and, to check that they are unchanged
//! by a CRBA change, RNEA and ABA) on the scaling benchmark's models: `CALLS` calls of `crba`,
//! `crba_local`, `rnea` or `aba` on model `NAME`, cycling the bench's 256 configurations (RNEA's
//! and ABA's `v`, `a`, `τ` fixed). The per-call count is the difference of two runs (`CALLS` and
//! 0) divided by `CALLS`, so the model building and the input generation cancel out
//! (docs/benchmarks.md, "Fourth attempt" and "Fifth attempt").
//!
//!     cargo build --release -p rcf-dynamics --example crba_calls
//!     valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/crba_calls hyq crba 1000

#[path = "../benches/common/scaling_models.rs"]
mod scaling_models;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rcf_dynamics as rd;
use std::hint::black_box;

/// One call on the data and a configuration, returning one entry of its result.
type Call<'a> = Box<dyn Fn(&mut rd::Data, &[f64]) -> f64 + 'a>;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: crba_calls NAME crba|crba_local|rnea|aba CALLS";
    let (name, which, calls) = match args.as_slice() {
        [_, n, w, c] => (n.clone(), w.clone(), c.parse::<usize>().expect(usage)),
        _ => panic!("{usage}"),
    };
    let s = scaling_models::scaling_models().into_iter().find(|s| s.name == name).expect("a scaling model name");
    let root = if s.floating { rd::RootJoint::FreeFlyer } else { rd::RootJoint::Fixed };
    let model = rd::model_from_urdf_str(&s.urdf, root).expect("generated URDF");
    let mut rng = ChaCha8Rng::seed_from_u64(12345);
    let qs: Vec<Vec<f64>> = (0..256).map(|_| rd::random_configuration(&model, &mut || rng.gen::<f64>())).collect();
    let mut data = rd::Data::new(&model);
    let (v, a) = (vec![0.5; model.nv], vec![-0.25; model.nv]);
    // Chosen once, called through a pointer (as the count's earlier driver did).
    let f: Call = match which.as_str() {
        "crba" => Box::new(|d, q| rd::crba(&model, d, q).expect("sizes")[(0, 0)]),
        "crba_local" => Box::new(|d, q| rd::crba_local(&model, d, q).expect("sizes")[(0, 0)]),
        "rnea" => Box::new(|d, q| rd::rnea(&model, d, q, &v, &a).expect("sizes")[0]),
        "aba" => Box::new(|d, q| rd::aba(&model, d, q, &v, &a, None).expect("sizes")[0]),
        _ => panic!("{usage}"),
    };
    let mut acc = 0.0;
    for k in 0..calls {
        acc += f(&mut data, black_box(&qs[k % 256]));
    }
    println!("{acc}");
}
