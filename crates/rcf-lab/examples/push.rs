//! Lateral push (force at the centre of the trunk's side) and yaw torque during a trot, push
//! recovery on and off. `cargo run --release -p rcf-lab --example push -- [force_N] [yaw_torque_Nm]`
use rcf_control::controller::{Command, ControllerParams};
use rcf_lab::closed_loop::hyq_on_flat_ground;
use rcf_sim::{Axes, Disturbance, DisturbanceKind, Start};

fn main() {
    let force: f64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(400.0);
    let yaw_torque: f64 = std::env::args().nth(2).map(|s| s.parse().unwrap()).unwrap_or(0.0);
    for pr in [false, true] {
        let mut p = ControllerParams::default();
        p.push_recovery.enabled = pr;
        if let Ok(l) = std::env::var("YAW_LEVER") {
            p.push_recovery.yaw_lever = l.parse().unwrap();
        }
        p.push_recovery.stance_legs = std::env::var("STANCE").is_ok();
        if let Ok(l) = std::env::var("MAX_OFFSET") {
            p.push_recovery.max_offset = l.parse().unwrap();
        }
        let mut cl = hyq_on_flat_ground(p);
        cl.run_and_measure(2.0, 2.0).unwrap();
        cl.controller.set_command(Command { walk: true, forward_velocity: 0.0, ..Command::default() }).unwrap();
        let kind = if yaw_torque != 0.0 {
            DisturbanceKind::Torque { torque: nalgebra::Vector3::new(0.0, 0.0, yaw_torque) }
        } else {
            DisturbanceKind::Force {
                force: nalgebra::Vector3::new(0.0, force, 0.0),
                point: nalgebra::Vector3::new(0.0, -0.17, 0.0),
            }
        };
        let id = cl
            .world
            .add_disturbance(Disturbance {
                body: "trunk".into(),
                kind,
                axes: Axes::World,
                start: Start::OnTrigger,
                duration: 1.0,
            })
            .unwrap();
        cl.run_and_measure(5.0, 5.0).unwrap();
        // Trigger at the start of swing of the LF/RH pair.
        let t_max = cl.world.time() + 2.0;
        assert!(cl.step_until_swing_start(0, t_max).unwrap(), "no swing start");
        cl.world.trigger_disturbance(id).unwrap();
        let yaw0 = cl.world.truth().base_orientation.euler_angles().2;
        let y0 = cl.world.truth().base_position.y;
        let t_push = cl.world.time();
        if std::env::var("TRACE").is_ok() {
            while cl.world.time() < t_push + 1.5 {
                cl.step().unwrap();
                if ((cl.world.time() - t_push) * 1000.0).round() as i64 % 50 == 0 {
                    let t = cl.world.truth();
                    let (r, _, y) = t.base_orientation.euler_angles();
                    println!(
                        "  t+{:.2} y {:.3} vy {:.2} (est {:.2}) roll {:.1} yaw {:.1} dyc {:?} stance {:?} z {:.3}",
                        cl.world.time() - t_push,
                        t.base_position.y,
                        t.base_linear_velocity.y,
                        cl.controller.state.base_velocity_h.y,
                        r.to_degrees(),
                        y.to_degrees(),
                        cl.controller.state.capture_offsets.map(|x| (x * 1000.0).round() / 1000.0),
                        cl.controller.state.stance,
                        t.base_position.z
                    );
                }
            }
        }
        let m = cl.run_and_measure(cl.world.time(), t_push + 4.0).unwrap();
        let t = cl.world.truth();
        println!(
            "PR {pr:5}: fell {} max roll {:.1}° lateral displacement {:.3} m yaw {:.1}° (PR offsets now {:?})",
            m.fell,
            m.max_roll.to_degrees(),
            t.base_position.y - y0,
            (t.base_orientation.euler_angles().2 - yaw0).to_degrees(),
            cl.controller.state.capture_offsets.map(|x| (x * 1000.0).round() / 1000.0)
        );
    }
}
