//! CPG (Eqs. 1–6) and output filter (Eqs. 7–9) behaviour.

use nalgebra::Vector3;
use rcf_control::cpg::{derivative, sigma_1, sigma_2, step_lags_toward, Coupling, Cpg, CpgParams, CpgState, Gait};
use rcf_control::output_filter::{FilterParams, LegFilter, StepDepthMode};

const DT: f64 = 1e-3;

/// Runs the network and returns (time, w per leg) samples after `settle` seconds.
fn run(p: CpgParams, seconds: f64, settle: f64) -> (Cpg, Vec<[f64; 4]>) {
    let mut cpg = Cpg::new(p).unwrap();
    let mut out = Vec::new();
    let n = (seconds / DT) as usize;
    for k in 0..n {
        cpg.step(DT, &[0.0; 4]);
        if k as f64 * DT >= settle {
            out.push(cpg.state.w);
        }
    }
    (cpg, out)
}

/// Up-crossings of w through 0 for leg i (lift-off instants), in samples.
fn liftoffs(ws: &[[f64; 4]], i: usize) -> Vec<f64> {
    let mut t = Vec::new();
    for k in 1..ws.len() {
        let (a, b) = (ws[k - 1][i], ws[k][i]);
        if a <= 0.0 && b > 0.0 {
            t.push((k - 1) as f64 + a / (a - b));
        }
    }
    t
}

#[test]
fn normalised_form_is_eqs_1_and_3() {
    // Eqs. (1) and (3) written literally in x̄, z̄, for random states and per-leg step heights.
    let p = CpgParams { step_height: [0.08, 0.1, 0.06, 0.12], ..Default::default() };
    let s = CpgState { u: [0.3, -0.7, 0.9, -0.1], w: [0.5, 0.2, -0.4, -0.9], y: [0.0; 4] };
    let d = derivative(&p, &s, &[0.0; 4]);
    let c = Coupling::from_lags(&p.lags).in_phase;
    let ls = p.step_length;
    for i in 0..4 {
        let hs = p.step_height[i];
        let (x, z) = (s.u[i] * ls / 2.0, s.w[i] * hs);
        let r = 1.0 - 4.0 * x * x / (ls * ls) - z * z / (hs * hs);
        // Eq. (4) with V_f / L_s = f / D_f.
        let ws = std::f64::consts::PI * p.step_frequency_hz / p.duty_factor
            * (p.duty_factor / (1.0 - p.duty_factor) * sigma_1(p.b_p, z / hs) + sigma_2(p.b_p, z / hs));
        let xd = p.alpha * r * x + ws * ls / (2.0 * hs) * z;
        let mut coup = 0.0;
        for j in 0..4 {
            coup += c[i][j] * hs / p.step_height[j] * s.w[j] * p.step_height[j];
        }
        let zd = p.gamma * r * z - ws * 2.0 * hs / ls * x + p.coupling_gain * coup;
        assert!((d.u[i] * ls / 2.0 - xd).abs() < 1e-12 && (d.w[i] * hs - zd).abs() < 1e-12);
    }
}

#[test]
fn trot_locks_diagonal_pairs_at_the_commanded_frequency_and_duty_factor() {
    let p = CpgParams::default(); // V_f 0.35, L_s 0.12, D_f 0.55 → f = 1.604 Hz
    let (_, ws) = run(p, 12.0, 4.0);
    let lo: Vec<Vec<f64>> = (0..4).map(|i| liftoffs(&ws, i)).collect();
    let period = (lo[0].last().unwrap() - lo[0][0]) / (lo[0].len() - 1) as f64 * DT;
    let f = 1.0 / period;
    eprintln!("trot: measured step frequency {f:.4} Hz (Eq. 4 predicts {:.4} Hz)", p.step_frequency_hz);
    // Coupling and the finite convergence gains shift the period a little (notes: measure it).
    assert!((f - p.step_frequency_hz).abs() / p.step_frequency_hz < 0.05, "{f}");
    // Phase of each leg's lift-off relative to LF, as a fraction of the period.
    let rel = |i: usize| {
        let t0 = lo[0][2];
        let t = lo[i].iter().copied().find(|&t| t >= t0 - 0.01).unwrap();
        ((t - t0) * DT / period).rem_euclid(1.0)
    };
    let (rf, lh, rh) = (rel(1), rel(2), rel(3));
    eprintln!("trot phases: RF {rf:.3}, LH {lh:.3}, RH {rh:.3} (expected 0.5, 0.5, 0)");
    assert!((rf - 0.5).abs() < 0.03 && (lh - 0.5).abs() < 0.03 && (rh.min(1.0 - rh)) < 0.03);
    // Duty factor: fraction of the cycle with z̄ < 0 (the stance half).
    let stance = ws.iter().filter(|w| w[0] < 0.0).count() as f64 / ws.len() as f64;
    eprintln!("trot: measured duty factor {stance:.3} (commanded {})", p.duty_factor);
    assert!((stance - p.duty_factor).abs() < 0.03, "{stance}");
}

#[test]
fn pace_and_bound_lock_their_pairs() {
    for (gait, pairs) in [(Gait::Pace, [(0, 2), (1, 3)]), (Gait::Bound, [(0, 1), (2, 3)])] {
        let p = CpgParams { lags: gait.phase_lags(), ..Default::default() };
        let mut cpg = Cpg::new(p).unwrap();
        // Seed: pair members together, pairs opposite.
        cpg.state = CpgState::default();
        for (k, &(a, b)) in pairs.iter().enumerate() {
            let s = if k == 0 { 1e-3 } else { -1e-3 };
            cpg.state.u[a] = s;
            cpg.state.u[b] = s;
            cpg.state.w[a] = -s;
            cpg.state.w[b] = -s;
        }
        for _ in 0..6000 {
            cpg.step(DT, &[0.0; 4]);
        }
        let st = cpg.state;
        for &(a, b) in &pairs {
            assert!((st.w[a] - st.w[b]).abs() < 0.05 && (st.u[a] - st.u[b]).abs() < 0.05, "{gait:?} {st:?}");
        }
        let (a, b) = (pairs[0].0, pairs[1].0);
        assert!((st.w[a] + st.w[b]).abs() < 0.05, "{gait:?}: pairs not in anti-phase {st:?}");
    }
}

#[test]
fn stepping_in_place_is_well_defined() {
    let p = CpgParams { step_length: 0.0, step_frequency_hz: 1.6, ..Default::default() };
    let mut cpg = Cpg::new(p).unwrap();
    for _ in 0..3000 {
        cpg.step(DT, &[0.0; 4]);
    }
    let (x, xd) = cpg.primitive(0, &[0.0; 4]);
    assert!(x.iter().chain(xd.iter()).all(|v| v.is_finite()));
    assert_eq!(x[0], 0.0);
}

#[test]
fn lateral_offset_converges_to_the_capture_point_offset() {
    let mut cpg = Cpg::new(CpgParams::default()).unwrap();
    let dy = [0.05, -0.03, 0.0, 0.1];
    for _ in 0..1000 {
        cpg.step(DT, &dy);
    }
    for i in 0..4 {
        assert!((cpg.state.y[i] - dy[i]).abs() < 1e-6, "{:?}", cpg.state.y);
    }
}

#[test]
fn bad_parameters_are_rejected() {
    assert!(Gait::from_name("gallop").is_err());
    assert_eq!(Gait::from_name("Trot").unwrap(), Gait::Trot);
    for f in [
        |p: &mut CpgParams| p.duty_factor = 1.0,
        |p: &mut CpgParams| p.duty_factor = 0.0,
        |p: &mut CpgParams| p.step_height[2] = 0.0,
        |p: &mut CpgParams| p.step_length = -0.1,
        |p: &mut CpgParams| p.step_frequency_hz = f64::NAN,
    ] {
        let mut p = CpgParams::default();
        f(&mut p);
        assert!(Cpg::new(p).is_err(), "{p:?}");
    }
}

/// Fig. 4: the filter output follows the ellipse in swing and cuts it at z_td.
#[test]
fn filter_cuts_the_ellipse_at_the_step_depth() {
    let p = CpgParams::default();
    let v = Vector3::new(0.35, 0.0, 0.0);
    for (mode, z_cut) in [(StepDepthMode::Fixed, 0.0), (StepDepthMode::Adaptive, 0.04)] {
        let mut cpg = Cpg::new(p).unwrap();
        let fp = FilterParams { mode, ..Default::default() };
        let (x0, _) = cpg.primitive(0, &[0.0; 4]);
        let mut f = LegFilter::new(Vector3::from(x0));
        let (mut zmin, mut zmax) = (f64::MAX, f64::MIN);
        for k in 0..8000 {
            cpg.step(DT, &[0.0; 4]);
            let (x, xd) = cpg.primitive(0, &[0.0; 4]);
            let (x, xd) = (Vector3::from(x), Vector3::from(xd));
            // A "ground" at z_cut above the ellipse origin: touchdown when the output reaches it.
            let touchdown = f.pos.z <= z_cut + 1e-3;
            f.adapt(x.z, xd.z, p.step_height[0], touchdown, false, None);
            f.step(&fp, DT, &x, &xd, p.step_height[0], &v);
            if k > 4000 {
                zmin = zmin.min(f.pos.z);
                zmax = zmax.max(f.pos.z);
            }
        }
        eprintln!("{mode:?}: filter z range [{zmin:.4}, {zmax:.4}] m, H_s {}", p.step_height[0]);
        // The bottom of the output is the cut, not the ellipse bottom (−H_s); the top is H_s.
        let expected_bottom = if mode == StepDepthMode::Fixed { 0.0 } else { z_cut };
        assert!((zmin - expected_bottom).abs() < 0.01, "{mode:?}: zmin {zmin}");
        assert!((zmax - p.step_height[0]).abs() < 0.01, "{mode:?}: zmax {zmax}");
    }
}

/// Lift-off-time lags of RF, LH, RH behind LF (cycles) over the last `window` seconds.
fn liftoff_lags(cpg: &mut Cpg, window: f64) -> [f64; 3] {
    let mut ws = Vec::new();
    for _ in 0..(window / DT) as usize {
        cpg.step(DT, &[0.0; 4]);
        ws.push(cpg.state.w);
    }
    let lo: Vec<Vec<f64>> = (0..4).map(|i| liftoffs(&ws, i)).collect();
    let n = lo[0].len();
    let period = (lo[0][n - 1] - lo[0][1]) / (n - 2) as f64;
    let t0 = lo[0][n - 2];
    [1, 2, 3].map(|i| {
        let t = lo[i].iter().copied().find(|&t| t >= t0).unwrap();
        ((t - t0) / period).rem_euclid(1.0)
    })
}

/// Distance between two lags on the cycle.
fn cycle_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}

#[test]
fn the_gaits_matrices_are_the_notes() {
    let notes = [
        (Gait::Trot, [[0., -1., -1., 1.], [-1., 0., 1., -1.], [-1., 1., 0., -1.], [1., -1., -1., 0.]]),
        (Gait::Pace, [[0., -1., 1., -1.], [-1., 0., -1., 1.], [1., -1., 0., -1.], [-1., 1., -1., 0.]]),
        (Gait::Bound, [[0., 1., -1., -1.], [1., 0., -1., -1.], [-1., -1., 0., 1.], [-1., -1., 1., 0.]]),
    ];
    for (gait, m) in notes {
        let k = Coupling::from_lags(&gait.phase_lags());
        assert_eq!(k.in_phase, m, "{gait:?}");
        assert_eq!(k.quadrature, [[0.0; 4]; 4], "{gait:?}");
    }
    assert_eq!(CpgState::seed_on(&Gait::Trot.phase_lags()), CpgState::seed());
}

/// The lateral-sequence walk LF → RH → RF → LH locks to quarter phases over the walk's cadences:
/// D_f 0.6–0.8, 0.5–1.2 Hz (the notes' ±1 walk matrix has no stiffness at a quarter offset).
#[test]
fn walk_locks_to_quarter_phases_at_every_walking_cadence() {
    for (df, f) in [(0.6, 0.5), (0.6, 1.2), (0.7, 0.8), (0.8, 0.5), (0.8, 1.2)] {
        let p = CpgParams {
            duty_factor: df,
            step_frequency_hz: f,
            ..CpgParams::from_speed(Gait::Walk, 0.1, 0.1, 0.08, df)
        };
        let mut cpg = Cpg::new(p).unwrap();
        cpg.start_on_cycle(DT, 3.0);
        let l = liftoff_lags(&mut cpg, 8.0);
        let target = &Gait::Walk.phase_lags()[1..];
        eprintln!("walk D_f {df}, {f} Hz: RF {:.3} LH {:.3} RH {:.3} behind LF", l[0], l[1], l[2]);
        assert!((0..3).all(|i| cycle_distance(l[i], target[i]) < 0.01), "D_f {df} {f} Hz: {l:?}");
    }
}

/// Every change among the four gaits: the pattern moves at 0.1 cycle per stride and the network
/// follows, ending in the new gait's lift-off pattern (within 0.02 cycle 4 s after the ramp).
#[test]
fn every_gait_change_reaches_the_new_pattern() {
    let gaits = [Gait::Trot, Gait::Walk, Gait::Pace, Gait::Bound];
    for a in gaits {
        for b in gaits.into_iter().filter(|&b| b != a) {
            let mut cpg = Cpg::new(CpgParams { lags: a.phase_lags(), ..Default::default() }).unwrap();
            cpg.start_on_cycle(DT, 3.0);
            while cpg.params().lags != b.phase_lags() {
                let p = *cpg.params();
                let lags = step_lags_toward(&p.lags, &b.phase_lags(), 0.1 * p.step_frequency_hz * DT);
                cpg.set_params(CpgParams { lags, ..p }).unwrap();
                cpg.step(DT, &[0.0; 4]);
            }
            let l = liftoff_lags(&mut cpg, 4.0);
            let target = &b.phase_lags()[1..];
            assert!((0..3).all(|i| cycle_distance(l[i], target[i]) < 0.02), "{a:?} → {b:?}: {l:?}");
        }
    }
}

#[test]
fn a_lag_half_a_cycle_away_is_delayed_and_the_target_is_taken_exactly() {
    let l = step_lags_toward(&Gait::Trot.phase_lags(), &Gait::Pace.phase_lags(), 0.01);
    assert_eq!(l, [0.0, 0.5, 0.51, 0.01]);
    let l = step_lags_toward(&[0.0, 0.5, 0.995, 0.49], &Gait::Pace.phase_lags(), 0.01);
    assert_eq!(l, Gait::Pace.phase_lags());
    // The shorter way round: 0.25 → 0 goes down.
    assert_eq!(step_lags_toward(&[0.0, 0.5, 0.75, 0.25], &Gait::Trot.phase_lags(), 0.01)[3], 0.24);
}

#[test]
fn the_pattern_distance_takes_the_shorter_way_round() {
    use rcf_control::cpg::pattern_distance;
    let trot = Gait::Trot.phase_lags();
    assert_eq!(pattern_distance(&trot, &trot), 0.0);
    assert_eq!(pattern_distance(&trot, &Gait::Pace.phase_lags()), 0.5);
    assert!((pattern_distance(&[0.0, 0.95, 0.0, 0.0], &[0.0, 0.05, 0.0, 0.0]) - 0.1).abs() < 1e-12);
    assert!((pattern_distance(&trot, &Gait::Walk.phase_lags()) - 0.25).abs() < 1e-12);
}
