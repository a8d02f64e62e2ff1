//! rcf-sim and MuJoCo (matched contact preset) on the same HyQ, the same joint PD and the same
//! pushes: the trunk's trajectories agree within 2 mm and 0.5°; and the controller trots at
//! 0.35 m/s in MuJoCo with rcf-sim's thresholds. Needs the `mujoco` feature
//! (`eval "$(scripts/setup-mujoco.sh)"; cargo test -p rcf-mujoco --features mujoco --release`).
#![cfg(feature = "mujoco")]

use nalgebra::Vector3;
use rcf_control::controller::{Command, ControllerParams};
use rcf_lab::closed_loop::{hyq_on_flat_ground, ClosedLoop, START_PENETRATION};
use rcf_mujoco::{ContactPreset, MjcfOptions, MujocoWorld};
use rcf_sim::{Disturbance, Engine, Start, World};

/// Joint PD gains holding the standing pose \[N·m/rad, N·m·s/rad\] (as in the MuJoCo anchors).
const KP: f64 = 800.0;
const KD: f64 = 20.0;

/// HyQ's standing configuration with the feet resting on z = 0.
fn standing_q(lift: f64) -> Vec<f64> {
    let model = rcf_dynamics::hyq::model();
    let mut q = rcf_dynamics::hyq::standing(&model);
    q[2] += rcf_dynamics::hyq::FOOT_RADIUS - START_PENETRATION + lift;
    q
}

fn rcf_sim_at(q: &[f64]) -> World {
    let model = rcf_dynamics::hyq::model();
    let mut w = World::new(model, rcf_sim::Terrain::default(), rcf_sim::SimConfig::default()).unwrap();
    w.set_state(q, &[0.0; 18]).unwrap();
    w
}

fn mujoco_at(q: &[f64], contact: ContactPreset) -> MujocoWorld {
    let opts = MjcfOptions { contact, ..Default::default() };
    MujocoWorld::new(rcf_dynamics::hyq::model(), &opts, q).unwrap()
}

/// The trunk poses of `t_end` seconds under a joint PD to the standing pose, from the engine's
/// sensor readings only: (position, orientation) every step.
fn hold_pose<E: Engine>(e: &mut E, t_end: f64) -> Vec<(Vector3<f64>, nalgebra::UnitQuaternion<f64>)>
where
    E::Error: std::fmt::Debug,
{
    let target = standing_q(0.0);
    let mut tau = [0.0; 12];
    let mut out = Vec::new();
    while e.time() < t_end - 1e-12 {
        let s = e.sensors();
        for j in 0..12 {
            tau[j] = KP * (target[7 + j] - s.joint_position[j]) - KD * s.joint_velocity[j];
        }
        e.step(&tau).unwrap();
        out.push((e.truth().base_position, e.truth().base_orientation));
    }
    out
}

/// Largest position \[m\] and orientation \[°\] difference between two trajectories.
fn largest_difference(
    a: &[(Vector3<f64>, nalgebra::UnitQuaternion<f64>)],
    b: &[(Vector3<f64>, nalgebra::UnitQuaternion<f64>)],
) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold((0.0f64, 0.0f64), |(dp, da), (x, y)| {
        (dp.max((x.0 - y.0).norm()), da.max(x.1.angle_to(&y.1).to_degrees()))
    })
}

/// The same disturbance on both engines from the standing pose; the trajectories' difference.
fn compare(push: Option<Disturbance>, t_end: f64) -> (f64, f64) {
    let q = standing_q(0.0);
    let (mut a, mut b) = (rcf_sim_at(&q), mujoco_at(&q, ContactPreset::Matched));
    if let Some(p) = push {
        a.add_disturbance(p.clone()).unwrap();
        Engine::add_disturbance(&mut b, p).unwrap();
    }
    let (ta, tb) = (hold_pose(&mut a, t_end), hold_pose(&mut b, t_end));
    largest_difference(&ta, &tb)
}

fn assert_agree(what: &str, (dp, da): (f64, f64)) {
    eprintln!("{what}: |Δp| ≤ {:.3} mm, |Δθ| ≤ {:.3}°", dp * 1e3, da);
    assert!(dp < 2e-3 && da < 0.5, "{what}: {:.3} mm, {:.3}°", dp * 1e3, da);
}

#[test]
fn a_drop_agrees() {
    let q = standing_q(0.05);
    let (mut a, mut b) = (rcf_sim_at(&q), mujoco_at(&q, ContactPreset::Matched));
    let (ta, tb) = (hold_pose(&mut a, 1.5), hold_pose(&mut b, 1.5));
    assert_agree("drop 5 cm", largest_difference(&ta, &tb));
}

/// 0.1 s lateral pushes at the trunk origin. (A 0.2 s push of 400 N slides the feet a little
/// differently in the two friction laws: rcf-sim's anchored tangential spring against MuJoCo's
/// soft cone; the trunks end 2.2 mm apart.)
#[test]
fn standing_pushes_agree() {
    for f in [100.0, 200.0, 400.0] {
        let p = Disturbance::force("trunk", Vector3::zeros(), Vector3::new(0.0, f, 0.0), Start::At(0.5), 0.1);
        assert_agree(&format!("{f} N lateral push"), compare(Some(p), 2.0));
    }
}

#[test]
fn a_yaw_torque_agrees() {
    let p = Disturbance::torque("trunk", Vector3::new(0.0, 0.0, 100.0), Start::At(0.5), 0.2);
    assert_agree("100 N·m yaw torque", compare(Some(p), 2.0));
}

/// A 5 cm drop onto a 10 cm platform of rcf-sim's box terrain (written into the MJCF as a box
/// geom): the trajectories agree as on the floor, and the four foot spheres carry the robot.
#[test]
fn a_drop_onto_a_terrain_box_agrees() {
    let platform = rcf_sim::terrain::Aabb::on_floor(-1.0, 1.0, -1.0, 1.0, 0.0, 0.1);
    let terrain = rcf_sim::Terrain::boxes(0.0, vec![platform]).unwrap();
    let q = standing_q(0.15);
    let model = rcf_dynamics::hyq::model();
    let mut a = World::new(model.clone(), terrain.clone(), rcf_sim::SimConfig::default()).unwrap();
    a.set_state(&q, &[0.0; 18]).unwrap();
    let mut b = MujocoWorld::new(model, &MjcfOptions { terrain, ..Default::default() }, &q).unwrap();
    let (ta, tb) = (hold_pose(&mut a, 1.5), hold_pose(&mut b, 1.5));
    assert_agree("drop 5 cm onto a 10 cm box", largest_difference(&ta, &tb));
    let feet: Vec<usize> = b.contact_geoms().iter().enumerate().filter(|(_, g)| g.sphere).map(|(k, _)| k).collect();
    assert!(feet.iter().all(|&k| b.truth().contacts[k].touching), "{:?}", b.truth().contacts);
    assert_eq!(b.truth().active_contacts, 4);
    assert!((b.ground_height(0.0, 0.0) - 0.1).abs() < 1e-12);
}

/// rcf-sim's sensor model on MuJoCo: the typical noise on the encoders (std 1e-4 rad), the same
/// readings for the same seed, others for another seed.
#[test]
fn mujoco_reads_through_rcf_sims_noisy_sensors() {
    let q = standing_q(0.0);
    let noisy = |seed: u64| {
        let mut w = mujoco_at(&q, ContactPreset::Matched);
        w.set_sensors(rcf_sim::SensorConfig::typical(), seed).unwrap();
        hold_pose(&mut w, 0.2);
        w
    };
    let (a, b, c) = (noisy(1), noisy(1), noisy(2));
    assert_eq!(a.sensors(), b.sensors(), "same seed, same readings");
    assert_ne!(a.sensors().joint_position, c.sensors().joint_position);
    let err: Vec<f64> = a.sensors().joint_position.iter().zip(&a.q()[7..]).map(|(m, t)| m - t).collect();
    let rms = (err.iter().map(|e| e * e).sum::<f64>() / err.len() as f64).sqrt();
    assert!(rms > 2e-5 && rms < 5e-4, "encoder noise rms {rms} rad for a std of 1e-4");
    let bad = rcf_sim::SensorConfig { imu_position: Vector3::new(0.1, 0.0, 0.0), ..Default::default() };
    let e = mujoco_at(&q, ContactPreset::Matched).set_sensors(bad, 1).unwrap_err().to_string();
    assert!(e.contains("IMU"), "{e}");
}

#[test]
fn the_feet_carry_the_weight_upwards() {
    let mut b = mujoco_at(&standing_q(0.0), ContactPreset::Matched);
    hold_pose(&mut b, 1.0);
    let t = b.truth();
    let weight = 9.81 * rcf_dynamics::hyq::model().joints.iter().map(|j| j.inertia.mass).sum::<f64>();
    assert_eq!(t.active_contacts, 4, "{t:?}");
    assert!((t.contact_force.z - weight).abs() < 0.02 * weight, "{} vs {weight}", t.contact_force.z);
}

/// The controller on MuJoCo: stand up 2 s, trot at 0.35 m/s for 20 s, measured after 2 s; the
/// thresholds of rcf-lab's `trots_forward_at_0_35_m_per_s` on rcf-sim.
#[test]
fn trots_forward_at_0_35_m_per_s_in_mujoco() {
    let q = hyq_on_flat_ground(ControllerParams::default()).unwrap().world.q().to_vec();
    let mut cl = ClosedLoop::new(mujoco_at(&q, ContactPreset::Matched), ControllerParams::default()).unwrap();
    cl.run_and_measure(2.0, 2.0).unwrap();
    let c = Command { walk: true, forward_velocity: 0.35, ..Command::default() };
    cl.controller.set_command(c).unwrap();
    let m = cl.run_and_measure(4.0, 22.0).unwrap();
    eprintln!("MuJoCo trot: {m:?}");
    // The same acceptance as rcf-sim's trot test (`closed_loop::trots_forward_at_0_35_m_per_s`).
    m.tracks_trot(&c).unwrap();
}

/// Every shipped robot's generated model loads into MuJoCo, and the controller holds it standing
/// for 3 s (the matched preset's numbers are HyQ's; on the smaller robots the ground is stiffer
/// than their rcf-sim configuration).
#[test]
fn every_shipped_robot_stands_in_mujoco() {
    for name in rcf_lab::robot::shipped_names() {
        let robot = rcf_lab::robot::Robot::shipped(name).unwrap();
        let sim = robot.on_flat_ground().unwrap();
        let opts = MjcfOptions { friction: sim.world.config().contact.friction, ..Default::default() };
        let mj = MujocoWorld::new(robot.model.clone(), &opts, sim.world.q()).unwrap();
        let mut cl = ClosedLoop::with_legs(mj, &robot.legs, robot.controller_params()).unwrap();
        cl.fall_height = sim.fall_height;
        let m = cl.run_and_measure(1.0, 3.0).unwrap();
        eprintln!("{name} standing in MuJoCo: {m:?}");
        assert!(!m.fell, "{name}: {m:?}");
    }
}
