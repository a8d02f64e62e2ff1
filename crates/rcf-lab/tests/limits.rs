//! The physical limit of push recovery (`rcf_lab::limits`): sanity checks of the optimistic model
//! on HyQ, and the upper-bound checks against the simulator — a trial above the computed limit
//! is not held.

use rcf_control::controller::ControllerParams;
use rcf_dynamics::hyq;
use rcf_lab::experiments::{trotting_in_place, PushSpec, Warmup};
use rcf_lab::limits::geometry::StandingGeometry;
use rcf_lab::limits::{physical_limits, reach, LimitError, LimitSetup, PhysicalLimits, StepWorkspace, FALL_ROLL};

fn hyq_limits(setup: &LimitSetup) -> PhysicalLimits {
    physical_limits(&hyq::model(), setup).unwrap()
}

#[test]
fn hyq_limits_hang_together() {
    let model = hyq::model();
    let setup = LimitSetup::hyq(&model);
    let l = hyq_limits(&setup);
    eprintln!("{l:#?}");
    // The model's own numbers.
    assert!((l.mass_kg - model.total_mass()).abs() < 1e-12);
    assert!(l.com_height_m > 0.5 && l.com_height_m < 0.6, "z0 {}", l.com_height_m);
    assert!((l.omega_rad_s - (9.81 / l.com_height_m).sqrt()).abs() < 1e-12);
    assert!((l.first_touchdown_s - 0.45 / 1.604).abs() < 1e-2);
    // The stance before the push is reachable, and the reach is a leg's length: no foot lands
    // more than hip width (0.207 m) + thigh + shank + HAA offset (0.08 + 0.35 + 0.35 m) out.
    for (r, y) in l.reach.iter().zip(l.stance_lateral_m) {
        assert!(r.lateral_min < y && y < r.lateral_max, "{y} outside {r:?}");
        assert!(r.lateral_max < 0.207 + 0.78 && r.radius_max < 0.3735f64.hypot(0.207) + 0.78, "{r:?}");
    }
    // Ordering of the variants: the credit and the lateral-only relaxation only add.
    assert!(l.lateral_push_without_flywheel_n < l.lateral_push_1s_n);
    assert!(l.lateral_push_diagonal_n < l.lateral_push_without_flywheel_n);
    assert!(l.diagonal_reach_m.iter().all(|&d| d < l.lateral_reach_m));
    // At the limit the pendulum needs more than friction alone can hold still, and recovers
    // after the push ends.
    assert!(l.lateral_push_1s_n > l.friction_force_n, "{} vs μ m g {}", l.lateral_push_1s_n, l.friction_force_n);
    assert!(l.lateral_at_limit.time > setup.push_duration);
    // The yaw limit lies between the friction moments of the stance and of the furthest
    // footholds.
    let (stance, furthest) = (l.stance_radius_m.iter().fold(0.0f64, |a, &b| a.max(b)), l.max_radius_m);
    assert!(l.yaw_torque_1s_nm > l.friction_force_n * stance && l.yaw_torque_1s_nm < l.friction_force_n * furthest);
}

#[test]
fn the_step_workspace_only_takes_footholds_away() {
    let setup = LimitSetup::hyq(&hyq::model());
    let l = hyq_limits(&setup);
    let (clamped, clamped_diagonal) = (l.lateral_push_clamped_n.unwrap(), l.lateral_push_clamped_diagonal_n.unwrap());
    eprintln!(
        "clamped {clamped:.1} N (bound {:.1}), diagonal {clamped_diagonal:.1} N ({:.1})",
        l.lateral_push_1s_n, l.lateral_push_diagonal_n
    );
    // The controller's clamps cut the reach: both variants fall, each below its unclamped one.
    assert!(clamped < l.lateral_push_1s_n - 1.0);
    assert!(clamped_diagonal < l.lateral_push_diagonal_n - 1.0);
    assert!(clamped_diagonal < clamped);
    // A workspace wider than the legs' reach (bar the centre line) lies between the two.
    let wide = StepWorkspace { lateral: 5.0, sagittal: f64::INFINITY, min_midline_distance: 0.0 };
    let w = hyq_limits(&LimitSetup { step_workspace: Some(wide), ..setup.clone() });
    let (wc, wd) = (w.lateral_push_clamped_n.unwrap(), w.lateral_push_clamped_diagonal_n.unwrap());
    eprintln!("wide: {wc:.1} N, diagonal {wd:.1} N");
    assert!(clamped < wc && wc <= l.lateral_push_1s_n + 0.02, "{wc}");
    assert!(clamped_diagonal < wd && wd <= l.lateral_push_diagonal_n + 0.02, "{wd}");
    // None: not computed; a negative clamp: a clear error.
    assert_eq!(hyq_limits(&LimitSetup { step_workspace: None, ..setup.clone() }).lateral_push_clamped_n, None);
    let bad = StepWorkspace { lateral: -0.1, ..wide };
    let err = physical_limits(&hyq::model(), &LimitSetup { step_workspace: Some(bad), ..setup }).unwrap_err();
    assert!(err.to_string().contains("step_workspace.lateral"), "{err}");
}

#[test]
fn the_lateral_limit_grows_with_friction_up_to_the_kinematic_limit() {
    let setup = LimitSetup::hyq(&hyq::model());
    let at = |mu: f64| hyq_limits(&LimitSetup { friction: mu, ..setup.clone() });
    let limits: Vec<(f64, f64, f64)> = [0.3, 0.5, 0.8, 1.2, 3.0, 30.0]
        .into_iter()
        .map(|mu| {
            let l = at(mu);
            (mu, l.lateral_push_1s_n, l.yaw_torque_1s_nm)
        })
        .collect();
    eprintln!("(μ, lateral N, yaw N·m): {limits:.1?}");
    // (Within the bisection's 0.01 N.)
    for w in limits.windows(2) {
        assert!(w[1].1 > w[0].1 - 0.02, "lateral limit fell from μ {} to μ {}: {limits:?}", w[0].0, w[1].0);
    }
    // Friction binds at the simulator's μ = 0.8 ...
    assert!(limits[2].1 > limits[1].1 + 10.0 && limits[3].1 > limits[2].1 + 10.0, "{limits:?}");
    // ... and not any more once μ z0 exceeds every lever the reach gives: the kinematic limit.
    assert!((limits[5].1 - limits[4].1).abs() < 0.05, "{limits:?}");
    // The friction moment scales with μ.
    for &(mu, _, yaw) in &limits {
        assert!((yaw / mu - limits[2].2 / 0.8).abs() < 1e-6 * yaw, "{limits:?}");
    }
}

#[test]
fn a_wider_stance_before_the_push_raises_the_lateral_limit() {
    let setup = LimitSetup::hyq(&hyq::model());
    let wide = LimitSetup { stance: setup.stance.map(|[x, y]| [x, 1.3 * y]), ..setup.clone() };
    let (a, b) = (hyq_limits(&setup), hyq_limits(&wide));
    assert!(b.lateral_push_1s_n > a.lateral_push_1s_n + 10.0, "{} vs {}", b.lateral_push_1s_n, a.lateral_push_1s_n);
    assert!(b.yaw_torque_1s_nm > a.yaw_torque_1s_nm);
}

#[test]
fn bad_setups_are_errors() {
    let model = hyq::model();
    let setup = LimitSetup::hyq(&model);
    let err = physical_limits(&model, &LimitSetup { friction: -0.1, ..setup.clone() }).unwrap_err();
    assert!(err.to_string().contains("friction"), "{err}");
    let err = physical_limits(&model, &LimitSetup { duty_factor: 1.2, ..setup.clone() }).unwrap_err();
    assert!(err.to_string().contains("duty_factor"), "{err}");
    let mut frames = setup.foot_frames.clone();
    frames[2] = "no_such_foot".into();
    let err = physical_limits(&model, &LimitSetup { foot_frames: frames, ..setup.clone() }).unwrap_err();
    assert!(err.to_string().contains("no_such_foot"), "{err}");
    let fixed = rcf_dynamics::model_from_urdf_str(hyq::HYQ_URDF, rcf_dynamics::RootJoint::Fixed).unwrap();
    let fixed_setup = LimitSetup { standing: rcf_dynamics::neutral(&fixed), ..setup };
    assert!(matches!(physical_limits(&fixed, &fixed_setup), Err(LimitError::NoFloatingBase)));
}

/// The grid-and-bisection reach against plain random sampling of the joints: no random
/// configuration puts a foot (within 0.5 mm of its standing height) further out than the reach.
#[test]
fn the_reach_contains_every_randomly_sampled_foothold() {
    let model = hyq::model();
    let setup = LimitSetup::hyq(&model);
    let q0 = &setup.standing;
    let g = StandingGeometry::new(&model, q0, &setup.foot_frames, setup.foot_radius, &setup.push_point).unwrap();
    let reach: Vec<_> = setup.foot_frames.iter().map(|f| reach::foot_reach(&model, q0, &g, f).unwrap().reach).collect();
    let frames: Vec<_> = setup.foot_frames.iter().map(|f| model.frame_id(f).unwrap()).collect();
    let mut data = rcf_dynamics::Data::new(&model);
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut seen = [(f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0usize); 4];
    for _ in 0..300_000 {
        let mut q = rcf_dynamics::random_configuration(&model, &mut uniform);
        q[..7].copy_from_slice(&q0[..7]);
        rcf_dynamics::forward_kinematics(&model, &mut data, &q).unwrap();
        for (k, &f) in frames.iter().enumerate() {
            let p = rcf_dynamics::frame_placement(&model, &data, f).unwrap().trans;
            if (p.z - g.feet[k].z).abs() < 5e-4 {
                let (x, y) = g.horizontal(&p);
                let s = &mut seen[k];
                *s = (s.0.min(y), s.1.max(y), s.2.max(x.hypot(y)), s.3 + 1);
            }
        }
    }
    for (r, s) in reach.iter().zip(seen) {
        eprintln!("reach {r:?}; sampled: lateral {:.4} .. {:.4}, radius {:.4} ({} samples)", s.0, s.1, s.2, s.3);
        assert!(s.3 > 200, "too few samples on the stance plane: {}", s.3);
        // Nothing sampled beyond the reach (the 0.5 mm band moves the extremes by about as much) ...
        let tol = 1.5e-3;
        assert!(s.0 > r.lateral_min - tol && s.1 < r.lateral_max + tol && s.2 < r.radius_max + tol, "{r:?} {s:?}");
        // ... and the reach is not far beyond what sampling finds.
        assert!(s.0 < r.lateral_min + 0.05 && s.1 > r.lateral_max - 0.05 && s.2 > r.radius_max - 0.05, "{r:?} {s:?}");
    }
}

#[test]
fn the_flywheel_budget_is_the_simulators_fall_roll() {
    let mut t = rcf_sim::GroundTruth { base_position: nalgebra::Vector3::new(0.0, 0.0, 0.6), ..Default::default() };
    t.base_orientation = nalgebra::UnitQuaternion::from_euler_angles(FALL_ROLL - 1e-3, 0.0, 0.0);
    assert!(!rcf_lab::closed_loop::has_fallen(&t));
    t.base_orientation = nalgebra::UnitQuaternion::from_euler_angles(FALL_ROLL + 1e-3, 0.0, 0.0);
    assert!(rcf_lab::closed_loop::has_fallen(&t));
}

fn full_controller() -> ControllerParams {
    let mut p = ControllerParams::default();
    p.push_recovery.enabled = true;
    p.kinematic_adjustment = true;
    p
}

/// The upper bound in the simulator: a 1 s lateral push 10 % above the limit, from either
/// pair's swing start, with push recovery and kinematic adjustment on, is not held.
#[test]
fn no_simulated_trial_holds_a_lateral_push_above_the_limit() {
    let l = hyq_limits(&LimitSetup::hyq(&hyq::model()));
    let trotting = trotting_in_place(full_controller()).unwrap();
    for pair in 0..2 {
        let force = 1.1 * l.lateral_push_by_pair_n[pair];
        let push = PushSpec { pair_leg: pair, observe: 3.0, ..PushSpec::lateral(force) };
        let out = Warmup::from_loop(trotting.clone(), pair).unwrap().push(&push, false).unwrap();
        eprintln!(
            "pair {pair}: {force:.0} N (1.1 × limit; {:.2} × the diagonal estimate): fell {}, max roll {:.1}°, lateral displacement {:.2} m",
            force / l.lateral_push_diagonal_n,
            out.fell,
            out.max_roll.to_degrees(),
            out.lateral_displacement()
        );
        assert!(out.fell, "a {force:.0} N push from pair {pair}'s swing start was held: {out:?}");
    }
}

/// A 1 s yaw torque 10 % above the heading-hold limit leaves the simulated robot still turning
/// (whole-body angular momentum about the vertical through its centre of mass) when the push
/// ends.
#[test]
fn a_yaw_torque_above_the_limit_is_still_turning_at_the_push_end() {
    let l = hyq_limits(&LimitSetup::hyq(&hyq::model()));
    let trotting = trotting_in_place(full_controller()).unwrap();
    for pair in 0..2 {
        let torque = 1.1 * l.yaw_torque_by_pair_nm[pair];
        let push = PushSpec { pair_leg: pair, observe: 1.0, ..PushSpec::yaw(torque) };
        let mut lz = 0.0;
        let warmup = Warmup::from_loop(trotting.clone(), pair).unwrap();
        let out = warmup.push_watched(&push, false, |cl| lz = cl.world.truth().angular_momentum_com.z).unwrap();
        eprintln!(
            "pair {pair}: {torque:.0} N·m: L_z at the push end {lz:.1} kg·m²/s, yaw {:.1}°, fell {}",
            out.yaw_displacement.to_degrees(),
            out.fell
        );
        assert!(lz > 0.0, "the yaw rotation under {torque:.0} N·m stopped within the push: L_z = {lz}");
    }
}
