//! The oscillator network alone (no robot): the footfall pattern each gait's coupling locks to
//! over a range of cadences, and the pattern after every gait change. Phases are lift-off times
//! (the oscillator's `w` crossing zero upward) behind LF's, in cycles.
//!
//! `cargo run --release -p rcf-control --example cpg_patterns`
use rcf_control::cpg::{step_lags_toward, Cpg, CpgParams, Gait};

const DT: f64 = 1e-3;
const GAITS: [Gait; 4] = [Gait::Trot, Gait::Walk, Gait::Pace, Gait::Bound];

/// Lift-off-time lags of RF, LH, RH behind LF over the last `window` seconds of a run.
fn lags_over(cpg: &mut Cpg, window: f64) -> [f64; 3] {
    let mut last = [0.0; 4];
    let mut lo: [Vec<f64>; 4] = Default::default();
    for k in 0..(window / DT) as usize {
        let w0 = cpg.state.w;
        cpg.step(DT, &[0.0; 4]);
        for i in 0..4 {
            let (a, b) = (w0[i], cpg.state.w[i]);
            if a <= 0.0 && b > 0.0 && cpg.state.u[i] < 0.0 {
                last[i] = (k as f64 + a / (a - b)) * DT;
                lo[i].push(last[i]);
            }
        }
    }
    let n = lo[0].len();
    let period = (lo[0][n - 1] - lo[0][1]) / (n - 2) as f64;
    let t0 = lo[0][n - 2];
    [1, 2, 3].map(|i| {
        let t = lo[i].iter().copied().find(|&t| t >= t0).unwrap_or(f64::NAN);
        ((t - t0) / period).rem_euclid(1.0)
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let k = std::env::args().nth(1).map(|s| s.parse()).transpose()?.unwrap_or(0.5);
    println!("coupling gain {k}");
    for gait in GAITS {
        for (df, f) in [(0.55, 1.6), (0.6, 0.5), (0.6, 1.2), (0.7, 0.8), (0.8, 0.5), (0.8, 1.2)] {
            let p = CpgParams {
                duty_factor: df,
                step_frequency_hz: f,
                coupling_gain: k,
                ..CpgParams::from_speed(gait, 0.3, 0.12, 0.08, df)
            };
            let mut cpg = Cpg::new(p)?;
            cpg.start_on_cycle(DT, 3.0);
            let l = lags_over(&mut cpg, 10.0);
            println!(
                "{gait:?} D_f {df} f {f}: RF {:.3} LH {:.3} RH {:.3}  (target {:?})",
                l[0],
                l[1],
                l[2],
                &gait.phase_lags()[1..]
            );
        }
    }
    let rate = std::env::args().nth(2).map(|s| s.parse()).transpose()?.unwrap_or(0.1);
    for a in GAITS {
        for b in GAITS {
            if a == b {
                continue;
            }
            let p = CpgParams {
                step_frequency_hz: 1.6,
                coupling_gain: k,
                ..CpgParams::from_speed(a, 0.3, 0.12, 0.08, 0.55)
            };
            let mut cpg = Cpg::new(p)?;
            cpg.start_on_cycle(DT, 3.0);
            let mut t = 0.0;
            while cpg.params().lags != b.phase_lags() {
                let p = *cpg.params();
                let lags = step_lags_toward(&p.lags, &b.phase_lags(), rate * p.step_frequency_hz * DT);
                cpg.set_params(CpgParams { lags, ..p })?;
                cpg.step(DT, &[0.0; 4]);
                t += DT;
            }
            let l1 = lags_over(&mut cpg, 2.0);
            let l = lags_over(&mut cpg, 4.0);
            println!("{a:?} -> {b:?}: ramp {t:.2} s; 2 s after: {:.3} {:.3} {:.3}; 6 s after: {:.3} {:.3} {:.3} (target {:?})", l1[0], l1[1], l1[2], l[0], l[1], l[2], &b.phase_lags()[1..]);
        }
    }
    Ok(())
}
