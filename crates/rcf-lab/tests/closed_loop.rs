//! Behaviour of the whole loop (controller ↔ simulated HyQ) on flat ground. The controller sees
//! only sensor readings; the metrics come from ground truth.

use rcf_control::cadence::CadenceMode;
use rcf_control::controller::{Command, ControllerParams};
use rcf_control::cpg::Gait;
use rcf_lab::closed_loop::{has_fallen, hyq_on_flat_ground, hyq_on_flat_ground_with, WalkMetrics};
use rcf_lab::gait_change::{cycle_distance, liftoff_lags};

const STAND_UP: f64 = 2.0;

fn walk(command: Command, walk_for: f64, measure_after: f64) -> WalkMetrics {
    let mut cl = hyq_on_flat_ground(ControllerParams::default()).unwrap();
    cl.run_and_measure(STAND_UP, STAND_UP).unwrap();
    cl.controller.set_command(command).unwrap();
    let m = cl.run_and_measure(STAND_UP + measure_after, STAND_UP + walk_for).unwrap();
    eprintln!("{command:?}\n  -> {m:?}");
    m
}

#[test]
fn a_configuration_the_simulator_refuses_is_an_error_not_a_panic() {
    let mut config = rcf_sim::SimConfig::default();
    config.contact.friction = -1.0;
    let e = hyq_on_flat_ground_with(ControllerParams::default(), config).unwrap_err().to_string();
    assert!(e.contains("contact.friction"), "{e}");
}

#[test]
fn stands_still_for_5_s() {
    let mut cl = hyq_on_flat_ground(ControllerParams::default()).unwrap();
    let m = cl.run_and_measure(STAND_UP, STAND_UP + 5.0).unwrap();
    eprintln!("stand: {m:?}");
    assert!(!m.fell);
    // Steady: the base height varies by well under a millimetre, attitude under 0.5° (the CoM is
    // 1.5 cm off the centre line, so the trunk is level but not exactly).
    assert!(m.height_std < 1e-3, "height std {}", m.height_std);
    assert!(m.max_roll.to_degrees() < 0.5 && m.max_pitch.to_degrees() < 0.5, "{m:?}");
    assert!(m.mean_forward_speed.abs() < 1e-3 && m.mean_lateral_speed.abs() < 1e-3);
}

#[test]
fn trots_in_place_for_10_s() {
    let m = walk(Command { walk: true, ..Command::default() }, 10.0, 1.0);
    assert!(!m.fell, "{m:?}");
}

/// The forward trot: 0.35 m/s, L_s 0.12 m (so f = V_f D_f / L_s = 1.604 Hz), H_s 0.08 m,
/// D_f 0.55, 20 s.
#[test]
fn trots_forward_at_0_35_m_per_s() {
    let c = Command { walk: true, forward_velocity: 0.35, ..Command::default() };
    let m = walk(c, 20.0, 2.0);
    // No fall, speed within 15 % (the threshold), step frequency and duty factor within
    // 10 % (from the feet's contact flags: a touch counts from the first contact, so the measured
    // duty factor is the real one), roll and pitch within ±5°.
    m.tracks_trot(&c).unwrap();
}

#[test]
fn turns_on_the_spot() {
    let c = Command { walk: true, yaw_rate: 0.3, ..Command::default() };
    let m = walk(c, 10.0, 2.0);
    assert!(!m.fell, "{m:?}");
    // Turning the commanded way at a rate within a third of the command.
    assert!(m.mean_yaw_rate > 0.2 && m.mean_yaw_rate < 0.4, "yaw rate {}", m.mean_yaw_rate);
}

#[test]
fn walks_sideways() {
    let c = Command { walk: true, lateral_velocity: 0.15, ..Command::default() };
    let m = walk(c, 10.0, 2.0);
    assert!(!m.fell, "{m:?}");
    assert!(m.mean_lateral_speed > 0.1, "lateral speed {}", m.mean_lateral_speed);
}

/// Pace and bound in place at D_f 0.6, 2.5 Hz, in their own pattern (lift-off lags within 0.02
/// cycle). At the paper's 1.6 Hz and D_f 0.55 both fall: each pair stands alone for 0.28 s and
/// the trunk tips about its line (docs/gaits.md). (Before the coupling locked any pattern, this
/// test passed at 1.6 Hz because both networks stayed in the trot they were seeded with.)
#[test]
fn pace_and_bound_run_in_place() {
    for gait in [Gait::Pace, Gait::Bound] {
        let mut cl = hyq_on_flat_ground(ControllerParams::default()).unwrap();
        cl.run_and_measure(STAND_UP, STAND_UP).unwrap();
        let c = Command { walk: true, gait, duty_factor: 0.6, step_frequency_hz: 2.5, ..Command::default() };
        cl.controller.set_command(c).unwrap();
        let m = cl.run_and_measure(STAND_UP + 1.0, STAND_UP + 5.0).unwrap();
        let lags = liftoff_lags(&mut cl, 2.0).unwrap();
        assert!(!m.fell && !has_fallen(cl.world.truth()), "{gait:?}: {m:?}");
        let t = gait.phase_lags();
        assert!((0..3).all(|i| cycle_distance(lags[i], t[i + 1]) < 0.02), "{gait:?}: lags {lags:?}");
    }
}

/// The lateral-sequence walk (LF → RH → RF → LH a quarter cycle apart) at 0.15 m/s at the
/// cadences where it has no two-leg support on a lateral pair and swings shorter than 0.4 s
/// (docs/gaits.md: D_f 0.7 at 0.8 Hz, D_f 0.8 at 0.8 and 1.2 Hz): speed within 0.03 m/s, roll and
/// pitch below 5°, the quarter phases held.
#[test]
fn walk_gait_walks() {
    for (df, f) in [(0.7, 0.8), (0.8, 0.8), (0.8, 1.2)] {
        let mut cl = hyq_on_flat_ground(ControllerParams::default()).unwrap();
        cl.run_and_measure(STAND_UP, STAND_UP).unwrap();
        let c = Command {
            walk: true,
            gait: Gait::Walk,
            duty_factor: df,
            step_frequency_hz: f,
            forward_velocity: 0.15,
            ..Command::default()
        };
        cl.controller.set_command(c).unwrap();
        let m = cl.run_and_measure(STAND_UP + 4.0, STAND_UP + 12.0).unwrap();
        let lags = liftoff_lags(&mut cl, 4.0).unwrap();
        eprintln!("walk D_f {df}, {f} Hz: {m:?}, lags {lags:?}");
        assert!(!m.fell && (m.mean_forward_speed - 0.15).abs() < 0.03, "D_f {df} {f} Hz: {m:?}");
        assert!(m.max_roll.to_degrees() < 5.0 && m.max_pitch.to_degrees() < 5.0, "D_f {df} {f} Hz: {m:?}");
        let t = Gait::Walk.phase_lags();
        assert!((0..3).all(|i| cycle_distance(lags[i], t[i + 1]) < 0.02), "D_f {df} {f} Hz: lags {lags:?}");
    }
}

/// Every gait with the cadence following the speed (`rcf walk --gait G`, each gait's own anchors,
/// `rcf_control::cadence::anchors`) at 0.1, 0.35 and 0.5 m/s: no fall, the speed within 0.05 m/s
/// (measured: trot −0.012…−0.004, walk +0.010…+0.022, pace +0.002…+0.009, bound −0.036…−0.024),
/// roll and pitch below 5° (at most 2.1°). At the trot's cadence the pace rolled 33° and the
/// bound pitched 43° and went sideways at 0.42 m/s.
#[test]
fn every_gait_walks_at_its_own_cadence() {
    let mut failures = Vec::new();
    for gait in [Gait::Trot, Gait::Walk, Gait::Pace, Gait::Bound] {
        for v in [0.1, 0.35, 0.5] {
            let mut cl = hyq_on_flat_ground(ControllerParams::default()).unwrap();
            cl.run_and_measure(STAND_UP, STAND_UP).unwrap();
            let c = Command {
                walk: true,
                gait,
                forward_velocity: v,
                cadence: CadenceMode::FromSpeed,
                ..Command::default()
            };
            cl.controller.set_command(c).unwrap();
            let m = cl.run_and_measure(STAND_UP + 4.0, STAND_UP + 10.0).unwrap();
            let tilt = m.max_roll.max(m.max_pitch).to_degrees();
            eprintln!("{gait:?} {v} m/s: speed {:.3} m/s, max tilt {tilt:.2}°", m.mean_forward_speed);
            if m.fell || (m.mean_forward_speed - v).abs() > 0.05 || tilt >= 5.0 {
                failures.push(format!("{gait:?} at {v} m/s: {m:?}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn stops_and_stands_again() {
    let mut cl = hyq_on_flat_ground(ControllerParams::default()).unwrap();
    cl.run_and_measure(STAND_UP, STAND_UP).unwrap();
    cl.controller.set_command(Command { walk: true, forward_velocity: 0.3, ..Command::default() }).unwrap();
    cl.run_and_measure(STAND_UP + 6.0, STAND_UP + 6.0).unwrap();
    cl.controller.set_command(Command { walk: false, ..*cl.controller.command() }).unwrap();
    let m = cl.run_and_measure(STAND_UP + 10.0, STAND_UP + 13.0).unwrap();
    eprintln!("after stopping: {m:?}");
    assert!(!m.fell);
    assert_eq!(cl.controller.state.status, rcf_control::controller::Status::Standing);
    // Standing still again: no drift, all four feet down.
    assert!(m.mean_forward_speed.abs() < 0.01 && m.duty_factor > 0.99, "{m:?}");
}

/// The paper's Fig. 4 (right): walking into a 5 cm step, the adaptive filter cuts the ellipse
/// where the foot meets the step. LF's step depth z_td at each touchdown: about 0 on the floor,
/// about +4–5 cm where it first meets the step (the trunk has not risen yet). Writes the
/// trajectory plot (`fig4_step.svg` in the test's temporary target directory).
///
/// Known: at 0.2 m/s the front foot meets the step at its edge and the trot then stumbles
/// (later touchdowns at −3 to −8 cm, the robot pushed back): the filter does its part; the
/// gait over a step is not robust yet.
#[test]
fn adaptive_filter_cuts_the_ellipse_on_a_5_cm_step() {
    use rcf_control::output_filter::StepDepthMode;
    use rcf_sim::terrain::Aabb;
    let step = Aabb::on_floor(0.75, 4.0, -1.5, 1.5, 0.0, 0.05);
    let terrain = rcf_sim::Terrain::boxes(0.0, vec![step]).unwrap();
    let mut params = ControllerParams::default();
    params.filter.mode = StepDepthMode::Adaptive;
    let mut cl = rcf_lab::closed_loop::hyq_on(terrain, params, rcf_sim::SimConfig::default()).unwrap();
    cl.run_and_measure(STAND_UP, STAND_UP).unwrap();
    cl.controller.set_command(Command { walk: true, forward_velocity: 0.2, ..Command::default() }).unwrap();
    let lf = cl.world.contact_index("lf_foot").unwrap();
    let (mut traj, mut touch_depths) = (Vec::new(), Vec::new());
    let mut was_down = true;
    while cl.world.time() < STAND_UP + 8.0 {
        cl.step().unwrap();
        let f = &cl.controller.state.filters[0];
        traj.push((f.pos.x, f.pos.z));
        let down = f.touched_down;
        if down && !was_down {
            let foot_x = cl.world.truth().contacts[lf].point.x;
            touch_depths.push((foot_x, f.z_td));
        }
        was_down = down;
    }
    eprintln!("LF touchdowns (foot x [m], z_td [m]): {touch_depths:?}");
    // The touchdowns before the foot first meets the step (its riser is at x = 0.75 m; the foot
    // sphere's centre is within 2.2 cm of it then), and that first touchdown.
    let k_up = touch_depths.iter().position(|(x, _)| *x > 0.75 - 0.03).expect("LF reached the step");
    let floor: Vec<f64> = touch_depths[..k_up].iter().map(|p| p.1).collect();
    let first_up = touch_depths[k_up].1;
    assert!(floor.len() >= 2, "{touch_depths:?}");
    assert!(floor.iter().all(|z| z.abs() < 0.015), "floor touchdowns {floor:?}");
    assert!((first_up - 0.05).abs() < 0.02, "first touchdown on the step at z_td {first_up}");
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fig4_step.svg");
    rcf_lab::plot::line_plot(
        &path,
        "LF foot target in the horizontal frame, stepping onto a 5 cm step (adaptive z_td)",
        "x̄ relative to the ellipse origin [m]",
        "z̄ [m]",
        &[rcf_lab::plot::Series { label: "filter output X_f (Eqs. 7-9)", points: &traj }],
    )
    .unwrap();
    assert!(std::fs::metadata(&path).unwrap().len() > 1000);
}

/// Starting crouched (trunk 0.40 m up, feet under the hips), the robot stands up to its nominal
/// height within the stand-up time and stays up.
#[test]
fn stands_up_from_a_crouch() {
    let model = rcf_dynamics::hyq::model();
    let legs = rcf_control::leg_ik::hyq_legs(&model).unwrap();
    let mut q = rcf_dynamics::neutral(&model);
    let z_trunk = 0.40;
    q[2] = z_trunk;
    for leg in &legs {
        let target =
            nalgebra::Vector3::new(leg.hip.x, leg.hip.y.signum() * 0.33, -(z_trunk - rcf_dynamics::hyq::FOOT_RADIUS));
        let sol = leg.inverse(&target);
        assert!(!sol.clamped_reach && !sol.clamped_limits, "{sol:?}");
        q[leg.idx_q..leg.idx_q + 3].copy_from_slice(&sol.q);
    }
    let mut world = rcf_sim::World::new(model, rcf_sim::Terrain::default(), rcf_sim::SimConfig::default()).unwrap();
    world.set_state(&q, &[0.0; 18]).unwrap();
    let mut cl = rcf_lab::closed_loop::ClosedLoop::new(world, ControllerParams::default()).unwrap();
    let m = cl.run_and_measure(2.0, 4.0).unwrap();
    eprintln!("from a crouch: {m:?}");
    assert!(!m.fell);
    // Nominal: 0.58 m from trunk to foot centres plus the sphere radius, less the contact sag.
    assert!((m.mean_height - 0.60).abs() < 0.01 && m.height_std < 1e-3, "{m:?}");
}
