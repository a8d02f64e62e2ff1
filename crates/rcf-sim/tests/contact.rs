//! The contact model: a drop settles with the weight's penetration, bounces less with more
//! damping, friction sticks below atan μ and slides above it, box faces push along their normals,
//! and a fallen robot lies on the ground instead of sinking.

mod common;

use common::*;
use nalgebra::{DMatrix, UnitQuaternion, Vector3};
use rcf_dynamics::{self as rd, hyq, Shape};
use rcf_sim::terrain::Aabb;
use rcf_sim::{Disturbance, SimConfig, Start, Terrain, World};

const G: f64 = 9.81;

/// The vertical effective mass of a foot, `((J M⁻¹ Jᵀ)⁻¹)_zz`, in the standing pose: the mass the
/// ground spring sees at touchdown, which sets the default damping (≈ critical, 2 √(k m)).
#[test]
fn foot_effective_mass_sets_the_default_damping() {
    let model = hyq::model();
    let q = standing_q(&model, 0.0);
    let mut data = rd::Data::new(&model);
    rd::crba(&model, &mut data, &q).unwrap();
    let minv = data.mass_matrix.clone().try_inverse().unwrap();
    rd::compute_joint_jacobians(&model, &mut data, &q).unwrap();
    let mut jf = DMatrix::zeros(6, model.nv);
    let cfg = SimConfig::default();
    for foot in hyq::FOOT_FRAMES {
        rd::frame_jacobian(
            &model,
            &data,
            model.frame_id(foot).unwrap(),
            rd::ReferenceFrame::LocalWorldAligned,
            &mut jf,
        )
        .unwrap();
        let jl = jf.rows(0, 3).into_owned();
        let lambda = (&jl * &minv * jl.transpose()).try_inverse().unwrap();
        let m = lambda[(2, 2)];
        let c_crit = 2.0 * (cfg.contact.stiffness * m).sqrt();
        eprintln!(
            "{foot}: vertical effective mass {m:.3} kg, critical damping {c_crit:.0} N s/m (default {})",
            cfg.contact.damping
        );
        // The default is within 20 % of critical for every foot.
        assert!((cfg.contact.damping / c_crit - 1.0).abs() < 0.2, "{foot}: m = {m}");
    }
}

/// HyQ dropped from 10 cm with its posture held by a stiff joint PD (+ static-balance
/// feed-forward) comes to rest on its four feet; the mean foot penetration is m g / (4 k)
/// (statics, the spring is linear), each foot's is that of a rigid body on four equal springs.
#[test]
fn drop_settles_with_the_penetration_of_the_weight() {
    let cfg = SimConfig::default();
    let k = cfg.contact.stiffness;
    let mut w = hyq_world(cfg, 0.10);
    let ctl = StandController::hyq(w.model(), 500.0, 20.0);
    let mut max_speed_late: f64 = 0.0;
    let cap = cfg.max_contact_iterations;
    let mut at_cap = 0;
    run_stand(&mut w, &ctl, 4.0, |w| {
        if w.time() > 3.0 {
            max_speed_late = max_speed_late.max(w.truth().base_linear_velocity.norm());
        }
        at_cap += (w.truth().solver_passes >= cap) as usize;
    });
    let t = w.truth();
    let m = w.model().total_mass();
    let expected_mean = m * G / (4.0 * k);
    // The contact iteration converges through the landing (an approaching foot that is switched
    // on stays on while it pushes; it used to alternate between on and off until the cap).
    assert_eq!(at_cap, 0, "steps that ended at the pass cap");
    let pen: Vec<f64> = (0..4).map(|i| t.contacts[i].penetration).collect();
    let mean = pen.iter().sum::<f64>() / 4.0;
    // Rigid body on four equal vertical springs: the planar (minimum-norm) load distribution.
    let (_, lambda) = static_balance(w.model(), &standing_q(w.model(), 0.0));
    eprintln!(
        "drop: |v| over the last second <= {max_speed_late:.2e} m/s, {} contacts; penetration per foot {:?} mm, mean {:.4} mm vs m g/(4k) = {:.4} mm ({:+.3} %)",
        t.active_contacts,
        pen.iter().map(|p| (p * 1e4).round() / 10.0).collect::<Vec<_>>(),
        mean * 1e3,
        expected_mean * 1e3,
        100.0 * (mean / expected_mean - 1.0)
    );
    for i in 0..4 {
        let rigid = lambda[3 * i + 2] / k;
        eprintln!(
            "  foot {i}: {:.4} mm, rigid-body share {:.4} mm ({:+.2} %), equal share {:+.1} %",
            pen[i] * 1e3,
            rigid * 1e3,
            100.0 * (pen[i] / rigid - 1.0),
            100.0 * (pen[i] / expected_mean - 1.0)
        );
        // The split between the two diagonals is statically indeterminate (it depends on the leg
        // compliance and on where the feet anchored at landing): 5 %.
        assert!((pen[i] / rigid - 1.0).abs() < 0.05);
    }
    // At rest.
    assert!(max_speed_late < 1e-3, "still moving: {max_speed_late}");
    assert_eq!(t.active_contacts, 4, "only the feet touch");
    // Σ f_n = m g at rest, f_n = k δ: the mean is exact up to the residual motion: 0.5 %.
    assert!((mean / expected_mean - 1.0).abs() < 5e-3);
}

/// A foot-like sphere (r = 21.75 mm, 1 kg, the vertical effective mass of a HyQ foot) dropped
/// from 10 cm: the rebound falls as the ground damping rises, and at the default damping it does
/// not bounce off the ground at all.
#[test]
fn bounce_falls_as_damping_rises() {
    let mut rebounds = Vec::new();
    for c in [50.0, 150.0, 300.0, 600.0] {
        let model = single_body(1.0, [4e-4; 3], Shape::Sphere { radius: hyq::FOOT_RADIUS });
        let mut cfg = SimConfig::default();
        cfg.contact.damping = c;
        let mut w = World::new(model, Terrain::Flat { height: 0.0 }, cfg).unwrap();
        let mut q = rd::neutral(w.model());
        q[2] = hyq::FOOT_RADIUS + 0.1;
        w.set_state(&q, &[0.0; 6]).unwrap();
        let (mut touched, mut left, mut top) = (false, false, f64::NEG_INFINITY);
        for _ in 0..1500 {
            w.step(&[]).unwrap();
            let t = w.truth();
            let on = t.contacts[0].touching;
            touched |= on;
            if touched && !on {
                left = true;
            }
            if left {
                top = top.max(t.base_position.z - hyq::FOOT_RADIUS);
            }
        }
        let rebound = if left { top.max(0.0) } else { 0.0 };
        let zeta = c / (2.0 * (1e5f64).sqrt());
        eprintln!(
            "damping {c:>5} N s/m (zeta {zeta:.2}): rebound {:.2} mm (restitution {:.3})",
            rebound * 1e3,
            (rebound / 0.1).sqrt()
        );
        rebounds.push(rebound);
    }
    for k in 1..rebounds.len() {
        assert!(rebounds[k] < rebounds[k - 1] || rebounds[k] == 0.0, "{rebounds:?}");
    }
    assert!(rebounds[0] > 0.02, "light damping bounces: {rebounds:?}");
    assert!(*rebounds.last().unwrap() < 1e-3, "the default damping (critical) does not bounce: {rebounds:?}");
}

/// A box resting on an incline of angle θ (Terrain::incline): it sticks for θ below atan μ and
/// slides with acceleration g (sin θ − μ cos θ) above it.
#[test]
fn friction_sticks_below_atan_mu_and_slides_above() {
    let cfg = SimConfig::default();
    let mu = cfg.contact.friction;
    let crit = mu.atan();
    for (dtheta, slides) in [(-2f64.to_radians(), false), (2f64.to_radians(), true)] {
        let theta = crit + dtheta;
        // Ramp rising along −x (pitch θ: descends along +x).
        let terrain = Terrain::incline(0.0, theta, 0.0).unwrap();
        let n = Vector3::new(theta.sin(), 0.0, theta.cos());
        let downhill = Vector3::new(theta.cos(), 0.0, -theta.sin());
        let size = Vector3::new(0.4, 0.3, 0.1);
        let model = single_body(20.0, [0.17, 0.28, 0.42], Shape::Box { size });
        let mut w = World::new(model, terrain, cfg).unwrap();
        let rot = UnitQuaternion::from_euler_angles(0.0, theta, 0.0);
        let centre = n * (0.5 * size.z);
        let mut q = rd::neutral(w.model());
        q[..3].copy_from_slice(centre.as_slice());
        let c = rot.coords;
        q[3..7].copy_from_slice(&[c[0], c[1], c[2], c[3]]);
        w.set_state(&q, &[0.0; 6]).unwrap();
        let along = |w: &World| (w.truth().base_position - centre).dot(&downhill);
        let mut v_at_half = 0.0;
        for k in 0..2000 {
            w.step(&[]).unwrap();
            if k == 499 {
                v_at_half = w.truth().base_linear_velocity.dot(&downhill);
            }
        }
        let (s, v_end) = (along(&w), w.truth().base_linear_velocity.dot(&downhill));
        let a_meas = (v_end - v_at_half) / 1.5;
        let a_theory = G * (theta.sin() - mu * theta.cos());
        let slipping = w.truth().contacts.iter().filter(|c| c.slipping).count();
        eprintln!(
            "incline {:.2} deg (atan mu = {:.2}): slid {:.4} m in 2 s, v {:.4} m/s, a {:.4} m/s^2 (theory {:.4}), {} slipping of {} touching",
            theta.to_degrees(),
            crit.to_degrees(),
            s,
            v_end,
            a_meas,
            a_theory.max(0.0),
            slipping,
            w.truth().active_contacts
        );
        if slides {
            // Coulomb sliding: the measured acceleration matches within 2 % (the slip force
            // uses the normal force of the previous pass).
            assert!((a_meas / a_theory - 1.0).abs() < 0.02);
            assert_eq!(slipping, w.truth().active_contacts);
        } else {
            // Stuck: the stick springs stretch by m g sin θ / (N k_t) ≈ 0.1 mm, no creep.
            assert!(s.abs() < 1e-3 && v_end.abs() < 1e-4, "crept {s} m, v {v_end}");
            assert_eq!(slipping, 0);
        }
    }
}

/// The largest power of the friction of a slipping contact on a single translating body \[W\]
/// (Coulomb friction never does positive work).
fn friction_power(w: &World) -> f64 {
    let t = w.truth();
    t.contacts
        .iter()
        .filter(|c| c.touching && c.slipping)
        .map(|c| (c.force - c.normal * c.normal.dot(&c.force)).dot(&t.base_linear_velocity))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// A 20 kg box (0.4 × 0.3 × 0.1 m) resting on flat ground at the default contact parameters,
/// moving along x at `vx`; returns the world, the mass and μ.
fn box_on_flat_ground(vx: f64) -> (World, f64, f64) {
    let cfg = SimConfig::default();
    let (m, size) = (20.0, Vector3::new(0.4, 0.3, 0.1));
    let model = single_body(m, [0.17, 0.28, 0.42], Shape::Box { size });
    let mut w = World::new(model, Terrain::Flat { height: 0.0 }, cfg).unwrap();
    let mut q = rd::neutral(w.model());
    // Sunk by its weight's share on the 9 bottom samples, m g / (9 k) ≈ 0.2 mm: about at rest.
    q[2] = 0.5 * size.z - m * G / (9.0 * cfg.contact.stiffness);
    w.set_state(&q, &[vx, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
    (w, m, cfg.contact.friction)
}

/// Stick–slip through a reversal: a box on flat ground is driven along +x by 300 N (above μ m g) for
/// 0.3 s, then along −x by 400 N. It must decelerate, stop, and slide back at (400 − μ m g)/m, and
/// the friction of a slipping contact must never do positive work. (In one dimension the sliding
/// velocity passes through zero, so the contact sticks on the way: this case passed with the frozen
/// slip direction too; `sliding_friction_turns_with_the_velocity` is the one that caught it.)
#[test]
fn sliding_friction_follows_a_reversal() {
    let (mut w, m, mu) = box_on_flat_ground(0.0);
    let centre = Vector3::zeros();
    w.add_disturbance(Disturbance::force("body", centre, Vector3::new(300.0, 0.0, 0.0), Start::At(0.2), 0.3)).unwrap();
    w.add_disturbance(Disturbance::force("body", centre, Vector3::new(-400.0, 0.0, 0.0), Start::At(0.5), 10.0))
        .unwrap();
    let mut worst_power: f64 = 0.0;
    let v_at = |w: &World| w.truth().base_linear_velocity.x;
    let (mut v1, mut v2) = (0.0, 0.0);
    for k in 0..1100 {
        w.step(&[]).unwrap();
        worst_power = worst_power.max(friction_power(&w));
        if k == 799 {
            v1 = v_at(&w);
        }
        if k == 1099 {
            v2 = v_at(&w);
        }
    }
    let a_back = (v2 - v1) / 0.3;
    let a_theory = -(400.0 - mu * m * G) / m;
    eprintln!("sliding back: a {a_back:.3} m/s^2 (theory {a_theory:.3}); largest friction power {worst_power:.3} W");
    assert!(v2 < -0.5, "slides back: v {v2}");
    assert!((a_back / a_theory - 1.0).abs() < 0.02, "a {a_back} vs {a_theory}");
    assert!(worst_power <= 1e-6, "friction did positive work: {worst_power} W");
}

/// The sliding direction turns without the contact ever sticking: a box sliding along +x at
/// 2 m/s is pushed along +y by 400 N (above μ m g). Coulomb friction turns with the velocity: it
/// never does positive work, the box never moves backwards along x, and its velocity after 1 s
/// matches the Coulomb ODE `m v̇ = F − μ m g v/|v|` (integrated here): within 10 % along x (0.36
/// vs 0.39 m/s: the spring–damper contact is not rigid) and 1 % along y. (A slip force
/// frozen at the direction of the onset of sliding, −x, kept braking x after the x motion had died
/// out and drove the box backwards: vx −5.9 m/s after 1 s.)
#[test]
fn sliding_friction_turns_with_the_velocity() {
    let (mut w, m, mu) = box_on_flat_ground(2.0);
    let push = Vector3::new(0.0, 400.0, 0.0);
    w.add_disturbance(Disturbance::force("body", Vector3::zeros(), push, Start::At(0.0), 10.0)).unwrap();
    let (mut worst_power, mut min_vx): (f64, f64) = (0.0, f64::INFINITY);
    for _ in 0..1000 {
        w.step(&[]).unwrap();
        worst_power = worst_power.max(friction_power(&w));
        min_vx = min_vx.min(w.truth().base_linear_velocity.x);
    }
    // The Coulomb ODE, explicit Euler at 10 µs.
    let mut v = Vector3::new(2.0, 0.0, 0.0);
    for _ in 0..100_000 {
        v += (push / m - v.normalize() * (mu * G)) * 1e-5;
    }
    let sim = w.truth().base_linear_velocity;
    eprintln!(
        "after 1 s: v ({:.3}, {:.3}) m/s (Coulomb ODE ({:.3}, {:.3})), lowest vx {min_vx:.4}, largest friction power {worst_power:.3} W",
        sim.x, sim.y, v.x, v.y
    );
    assert!(worst_power <= 1e-6, "friction did positive work: {worst_power} W");
    assert!(min_vx > -1e-6, "the box moved backwards: vx {min_vx}");
    assert!((sim.x / v.x - 1.0).abs() < 0.1 && (sim.y / v.y - 1.0).abs() < 0.01, "v {sim:?} vs ODE {v:?}");
}

/// A foot sphere pushed (50 N, no gravity) against the side face of a box gets a horizontal
/// normal force; one resting on the box's top gets a vertical one.
#[test]
fn box_face_pushes_horizontally_and_box_top_vertically() {
    let r = hyq::FOOT_RADIUS;
    let terrain = Terrain::boxes(0.0, vec![Aabb::on_floor(0.5, 1.0, -0.5, 0.5, 0.0, 0.3)]).unwrap();
    // Side face x = 0.5, pushed along +x at mid-height, gravity off.
    let mut model = single_body(1.0, [2e-4; 3], Shape::Sphere { radius: r });
    model.gravity = Vector3::zeros();
    let mut w = World::new(model, terrain.clone(), SimConfig::default()).unwrap();
    let mut q = rd::neutral(w.model());
    q[..3].copy_from_slice(&[0.5 - r, 0.0, 0.15]);
    w.set_state(&q, &[0.0; 6]).unwrap();
    w.add_disturbance(Disturbance::force("body", Vector3::zeros(), Vector3::new(50.0, 0.0, 0.0), Start::At(0.0), 10.0))
        .unwrap();
    for _ in 0..1000 {
        w.step(&[]).unwrap();
    }
    let c = w.truth().contacts[0];
    eprintln!(
        "side face: force {:?} N, normal {:?}, penetration {:.3} mm",
        c.force.as_slice(),
        c.normal.as_slice(),
        c.penetration * 1e3
    );
    assert!(c.touching);
    assert!((c.normal - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);
    // Static: the face carries the push; no vertical component (1e-9 N).
    assert!((c.force.x + 50.0).abs() < 1e-6 && c.force.z.abs() < 1e-9 && c.force.y.abs() < 1e-9);
    assert!((c.penetration - 50.0 / 1e5).abs() < 1e-8);

    // On the top face z = 0.3, with gravity.
    let model = single_body(1.0, [2e-4; 3], Shape::Sphere { radius: r });
    let mut w = World::new(model, terrain, SimConfig::default()).unwrap();
    let mut q = rd::neutral(w.model());
    q[..3].copy_from_slice(&[0.75, 0.0, 0.3 + r + 0.02]);
    w.set_state(&q, &[0.0; 6]).unwrap();
    for _ in 0..1500 {
        w.step(&[]).unwrap();
    }
    let c = w.truth().contacts[0];
    eprintln!("top face: force {:?} N, normal {:?}", c.force.as_slice(), c.normal.as_slice());
    assert!((c.normal - Vector3::z()).norm() < 1e-12);
    assert!((c.force.z - G).abs() < 1e-6 && c.force.x.abs() < 1e-9 && c.force.y.abs() < 1e-9);
}

/// HyQ with zero joint torques collapses (its joints stop at their limits) and lies on the
/// ground: the trunk and shank samples carry it, nothing sinks deeper than a few millimetres.
/// On slippery ground (μ = 0.3), so that the feet slide apart: at the default μ = 0.8 friction
/// holds the feet and the robot comes to rest on its folded legs, at their joint limits.
#[test]
fn limp_robot_falls_and_lies_on_the_ground() {
    let mut cfg = SimConfig::default();
    cfg.contact.friction = 0.3;
    let mut w = hyq_world(cfg, 0.0);
    let zero = [0.0; 12];
    let mut deepest: f64 = 0.0;
    for _ in 0..4000 {
        w.step(&zero).unwrap();
        let t = w.truth();
        deepest = deepest.max(t.contacts.iter().map(|c| c.penetration).fold(f64::NEG_INFINITY, f64::max));
    }
    let t = w.truth();
    let resting = t.contacts.iter().map(|c| c.penetration).fold(f64::NEG_INFINITY, f64::max);
    let touching: Vec<&str> =
        w.contact_points().iter().zip(&t.contacts).filter(|(_, c)| c.touching).map(|(p, _)| p.link.as_str()).collect();
    let trunk = touching.iter().filter(|l| **l == "trunk").count();
    let shanks = touching.iter().filter(|l| l.ends_with("_lowerleg")).count();
    let m = w.model().total_mass();
    eprintln!(
        "limp fall: base z {:.4} m, |v| {:.2e}, deepest penetration at impact {:.2} mm, at rest {:.2} mm, {} contacts (trunk {trunk}, shanks {shanks}), support {:.1} N of {:.1}",
        t.base_position.z,
        t.base_linear_velocity.norm(),
        deepest * 1e3,
        resting * 1e3,
        t.active_contacts,
        t.contact_force.z,
        m * G
    );
    // Nothing sinks. At rest the weight spreads over the contacts: m g / (N k) ≈ 1 mm for
    // N ≈ 8; 5 mm allows an uneven share. At impact a knee (a few kg at ≤ 3 m/s) compresses the
    // spring by about v √(m / k) ≈ 2 cm: 3 cm.
    assert!(resting < 5e-3);
    assert!(deepest < 0.03);
    assert!(trunk + shanks > 0, "the body, not only the feet, carries the fallen robot");
    assert!(t.base_linear_velocity.norm() < 1e-2);
    assert!((t.contact_force.z / (m * G) - 1.0).abs() < 1e-2);
}

/// HyQ dropped upside down from 0.5 m lands on its back: the trunk box rests on the ground at its
/// half-height (0.09 m) minus a millimetre of spring, instead of sinking through.
#[test]
fn upside_down_fall_rests_on_the_trunk() {
    let model = hyq::model();
    let mut q = hyq::standing(&model);
    q[2] = 0.5;
    let flip = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let c = flip.coords;
    q[3..7].copy_from_slice(&[c[0], c[1], c[2], c[3]]);
    let mut w = World::new(model, Terrain::Flat { height: 0.0 }, SimConfig::default()).unwrap();
    w.set_state(&q, &[0.0; 18]).unwrap();
    let ctl = StandController::hyq(w.model(), 300.0, 10.0);
    run_stand(&mut w, &ctl, 3.0, |_| {});
    let t = w.truth();
    let trunk_touching =
        w.contact_points().iter().zip(&t.contacts).filter(|(p, c)| p.link == "trunk" && c.touching).count();
    eprintln!(
        "upside down: base z {:.4} m (trunk half-height 0.09), {} contacts, {trunk_touching} on the trunk",
        t.base_position.z, t.active_contacts
    );
    assert!(trunk_touching >= 4);
    assert!(t.base_position.z > 0.085 && t.base_position.z < 0.09);
}
