//! Motion control in the closed loop (paper Sec. IV): the trunk controller, the leg-odometry
//! estimate and push recovery, measured against ground truth, and the paper's push outcomes as
//! checks of direction (the full tables are `rcf reproduce`), with the full controller (kinematic
//! adjustment on).

use rcf_control::controller::{Command, ControllerParams};
use rcf_lab::closed_loop::{hyq_on_flat_ground, hyq_on_flat_ground_with};
use rcf_lab::engines::EngineChoice;
use rcf_lab::experiments::{push_once_on, PushSpec};
use rcf_sim::{Axes, Disturbance, DisturbanceKind, SensorConfig, SimConfig, Start};

#[path = "support/push_recovery.rs"]
mod support;
use support::with_pr;

/// Roll of the trunk [rad] from ground truth.
fn roll(cl: &rcf_lab::closed_loop::ClosedLoop) -> f64 {
    cl.world.truth().base_orientation.euler_angles().0
}

/// Standing; a roll torque (170 N·m for 0.3 s) tilts the trunk by about 1.6° (2.3° without the
/// trunk controller; the stance legs resist it too); after its release, the time until
/// |roll| stays below 0.5°.
fn settle_after_tilt(trunk_on: bool) -> (f64, f64) {
    let mut p = ControllerParams::default();
    p.trunk.enabled = trunk_on;
    let mut cl = hyq_on_flat_ground(p).unwrap();
    cl.run_and_measure(2.0, 2.0).unwrap();
    let torque = Disturbance {
        body: "trunk".into(),
        kind: DisturbanceKind::Torque { torque: nalgebra::Vector3::new(170.0, 0.0, 0.0) },
        axes: Axes::World,
        start: Start::At(2.5),
        duration: 0.3,
    };
    cl.world.add_disturbance(torque).unwrap();
    let mut peak: f64 = 0.0;
    while cl.world.time() < 2.8 {
        cl.step().unwrap();
        peak = peak.max(roll(&cl).abs());
    }
    let mut last_outside = 2.8;
    while cl.world.time() < 6.0 {
        cl.step().unwrap();
        if roll(&cl).abs() > 0.5f64.to_radians() {
            last_outside = cl.world.time();
        }
    }
    (peak, last_outside - 2.8)
}

#[test]
fn trunk_controller_levels_a_tilted_standing_robot() {
    let (peak_on, t_on) = settle_after_tilt(true);
    let (peak_off, t_off) = settle_after_tilt(false);
    eprintln!(
        "tilt: peak roll {:.2}° (trunk controller on) / {:.2}° (off); settles below 0.5° in {t_on:.3} s / {t_off:.3} s",
        peak_on.to_degrees(),
        peak_off.to_degrees()
    );
    // The push tilts the robot by more than a degree, and it comes back level within a second.
    assert!(peak_on.to_degrees() > 1.0, "the torque should tilt the trunk ({}°)", peak_on.to_degrees());
    assert!(t_on < 1.0, "settling {t_on} s");
    // The controller resists the tilt.
    assert!(peak_on < peak_off, "peak on {peak_on} vs off {peak_off}");
}

/// Lateral velocity estimate (Eq. 30, horizontal frame) against ground truth while trotting at
/// 0.35 m/s; RMS over 10 s after the start-up.
fn estimator_rms(sensors: SensorConfig) -> (f64, f64) {
    let cfg = SimConfig { sensors, ..SimConfig::default() };
    let mut cl = hyq_on_flat_ground_with(ControllerParams::default(), cfg).unwrap();
    cl.run_and_measure(2.0, 2.0).unwrap();
    cl.controller.set_command(Command { walk: true, forward_velocity: 0.35, ..Command::default() }).unwrap();
    cl.run_and_measure(5.0, 5.0).unwrap();
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    while cl.world.time() < 15.0 {
        cl.step().unwrap();
        let t = cl.world.truth();
        let yaw = t.base_orientation.euler_angles().2;
        let (s, c) = yaw.sin_cos();
        let v = t.base_linear_velocity;
        let (vx_h, vy_h) = (c * v.x + s * v.y, -s * v.x + c * v.y);
        let est = cl.controller.state.base_velocity_h;
        sx += (est.x - vx_h).powi(2);
        sy += (est.y - vy_h).powi(2);
        n += 1.0;
    }
    ((sx / n).sqrt(), (sy / n).sqrt())
}

#[test]
fn leg_odometry_tracks_the_trunk_velocity() {
    let (ex, ey) = estimator_rms(SensorConfig::default());
    let (nx, ny) = estimator_rms(SensorConfig::typical());
    eprintln!("estimator RMS error: clean forward {ex:.4} lateral {ey:.4} m/s; with typical noise forward {nx:.4} lateral {ny:.4} m/s");
    // The target for a clean trot: RMS ≤ 0.05 m/s on the lateral velocity.
    assert!(ey <= 0.05, "lateral RMS {ey}");
    assert!(ex <= 0.1, "forward RMS {ex}");
    assert!(ny.is_finite() && nx.is_finite());
}

#[test]
fn trunk_controller_keeps_the_trot_level() {
    let run = |on: bool| {
        let mut p = ControllerParams::default();
        p.trunk.enabled = on;
        let mut cl = hyq_on_flat_ground(p).unwrap();
        cl.run_and_measure(2.0, 2.0).unwrap();
        cl.controller.set_command(Command { walk: true, forward_velocity: 0.35, ..Command::default() }).unwrap();
        cl.run_and_measure(4.0, 12.0).unwrap()
    };
    let (on, off) = (run(true), run(false));
    eprintln!(
        "trot 0.35 m/s: trunk controller on: fell {}, max roll {:.2}°, pitch {:.2}°; off: fell {}, max roll {:.2}°, pitch {:.2}°",
        on.fell,
        on.max_roll.to_degrees(),
        on.max_pitch.to_degrees(),
        off.fell,
        off.max_roll.to_degrees(),
        off.max_pitch.to_degrees()
    );
    assert!(!on.fell);
    assert!(on.max_roll < off.max_roll && on.max_pitch < off.max_pitch);
}

/// One lateral push (trunk side centre, +y, from the start of swing of `pair_leg`'s pair).
fn held(params: ControllerParams, force: f64, duration: f64, pair_leg: usize) -> bool {
    let s = rcf_lab::experiments::PushSpec { duration, pair_leg, ..rcf_lab::experiments::PushSpec::lateral(force) };
    !rcf_lab::experiments::push_once(params, &s, false).unwrap().fell
}

/// Short lateral impulses (0.1 s) of up to 40 N·s (Δv = 0.46 m/s) at either diagonal pair's swing
/// start: the trot in place catches them, with push recovery off and on. (Before the simulator's sliding
/// friction was fixed, 10 N·s could fell it through a slip at touchdown. With the rigid stance
/// model it caught 80 N·s; on the paper's pendulum stance 60 N·s falls at LF/RH with and without
/// push recovery: the trunk is free to move over its feet until the next touchdown.)
#[test]
fn trot_catches_lateral_impulses() {
    for pr in [false, true] {
        for pair in [0, 1] {
            for j in [20.0, 40.0] {
                assert!(held(with_pr(pr), j / 0.1, 0.1, pair), "{j} N·s at pair {pair}, PR {pr}");
            }
        }
    }
}

/// [`support::lateral_300_n_held_that_fells_the_trot_without_it`] on rcf-sim.
#[test]
fn push_recovery_holds_300_n_lateral_pushes_that_fell_the_trot_without_it() {
    support::lateral_300_n_held_that_fells_the_trot_without_it(EngineChoice::RcfSim);
}

/// The paper's lateral push (Fig. 6): 400 N for 1 s. Near our workspace's limit the outcome depends
/// on small differences (it is not monotonic in the force), so this is a count: over typical sensor
/// noise (`SensorConfig::typical`, seeds 1–10) at both pairs, push recovery holds at least 12 of the
/// 20 trials (15 when written with the rigid stance model, 15 with the pendulum stance and the
/// load-weighted odometry, 20 with the sustained-push term: the report's noisy-sensor row) and the trot without it holds none.
#[test]
fn push_recovery_holds_most_400_n_pushes_and_none_are_held_without_it() {
    let (mut with, mut without) = (0, 0);
    for seed in 1..=10 {
        let cfg = SimConfig { sensors: SensorConfig::typical(), seed, ..SimConfig::default() };
        for pair_leg in [0, 1] {
            let s = rcf_lab::experiments::PushSpec { pair_leg, ..rcf_lab::experiments::PushSpec::lateral(400.0) };
            let held = |p: ControllerParams| !rcf_lab::experiments::push_once_with(p, cfg, &s, false).unwrap().fell;
            with += held(with_pr(true)) as usize;
            without += held(with_pr(false)) as usize;
        }
    }
    eprintln!("400 N, 20 noisy trials: held {with} with push recovery, {without} without");
    assert!(with >= 12, "held {with} of 20 with push recovery");
    assert_eq!(without, 0, "held {without} of 20 without push recovery");
}

/// [`support::yaw_displacement_reduced_by_a_quarter`] on rcf-sim.
#[test]
fn push_recovery_reduces_the_yaw_displacement_by_a_quarter() {
    support::yaw_displacement_reduced_by_a_quarter(EngineChoice::RcfSim);
}

/// [`support::forward_push_held_that_fells_the_trot_without_it`] on rcf-sim.
#[test]
fn push_recovery_holds_a_forward_push_that_fells_the_trot_without_it() {
    support::forward_push_held_that_fells_the_trot_without_it(EngineChoice::RcfSim);
}

/// Table I's 300 N·m (issue #12), on rcf-sim: the stance's yaw balance and the yaw step along the
/// hip's circle (`PushRecoveryParams::stance_yaw_balance`, the sagittal capture point) keep the
/// trot up and turn it less than without push recovery. Near the friction limit (the ground can
/// return about 330–390 N·m, `rcf trace --contacts`) the outcome depends on small differences, so
/// this runs both pairs' swing starts with ideal sensors and typical noise (seeds 1–3), and asks
/// the 25 % of Table I's own trials (ideal sensors) and 15 % over all eight. Measured
/// (this test; LF/RH, RF/LH): with push recovery 95.7°/87.8° (ideal), 159.5°/135.4°,
/// 175.4°/77.4°, 142.9°/124.8° (seeds 1–3); without 170.6°/161.9°, 164.4°/148.0°, 169.2°/163.2°,
/// 166.4°/149.3°: 23 % less in all. Before the change push recovery fell from LF/RH's start (ideal
/// sensors) and turned more than without from RF/LH's.
#[test]
fn push_recovery_turns_less_under_300_nm_without_falling() {
    let (mut on_total, mut off_total) = (0.0, 0.0);
    for (seed, cfg) in support::ideal_and_noisy_sensors() {
        for pair_leg in [0, 1] {
            let s = PushSpec { pair_leg, ..PushSpec::yaw(300.0) };
            let on = push_once_on(EngineChoice::RcfSim, with_pr(true), cfg, &s).unwrap();
            let off = push_once_on(EngineChoice::RcfSim, with_pr(false), cfg, &s).unwrap();
            eprintln!(
                "300 N·m, seed {seed}, pair {pair_leg}: PR on {:.1}° (fell {}), off {:.1}° (fell {})",
                on.yaw_displacement.to_degrees(),
                on.fell,
                off.yaw_displacement.to_degrees(),
                off.fell
            );
            assert!(!on.fell, "fell with push recovery: seed {seed}, pair {pair_leg}");
            if seed == 0 {
                // Table I's own trials (ideal sensors): the 25 %.
                assert!(on.yaw_displacement.abs() <= 0.75 * off.yaw_displacement.abs(), "pair {pair_leg}");
            }
            on_total += on.yaw_displacement.abs();
            off_total += off.yaw_displacement.abs();
        }
    }
    assert!(on_total <= 0.85 * off_total, "{on_total} vs {off_total}");
}
