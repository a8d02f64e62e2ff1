//! A driver for instruction counts (callgrind) of the CRBAs on the scaling benchmark's models:
//! `CALLS` calls of `crba` or `crba_local` on model `NAME`, cycling the bench's 256 inputs. The
//! per-call count is the difference of two runs (`CALLS` and 0) divided by `CALLS`, so the model
//! building and the input generation cancel out (docs/benchmarks.md, "Fourth attempt").
//!
//!     cargo build --release -p rcf-dynamics --example crba_calls
//!     valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/crba_calls hyq crba 1000

#[path = "../benches/common/scaling_models.rs"]
mod scaling_models;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rcf_dynamics as rd;
use std::hint::black_box;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: crba_calls NAME crba|crba_local CALLS";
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
    let f = match which.as_str() {
        "crba" => rd::crba,
        "crba_local" => rd::crba_local,
        _ => panic!("{usage}"),
    };
    let mut acc = 0.0;
    for k in 0..calls {
        acc += f(&model, &mut data, black_box(&qs[k % 256])).expect("sizes")[(0, 0)];
    }
    println!("{acc}");
}
