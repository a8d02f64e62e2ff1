//! Lateral stiffness of the standing robot's legs: a small constant lateral force on the trunk,
//! the steady displacement. `cargo run --release -p rcf-lab --example lateral_stiffness`.
use rcf_control::controller::ControllerParams;
use rcf_lab::closed_loop::hyq_on_flat_ground;
use rcf_sim::{Axes, Disturbance, DisturbanceKind, Start};

fn main() {
    {
        let cl = hyq_on_flat_ground(ControllerParams::default());
        let k_leg = cl.controller.nominal_stance().leg_lateral_stiffness;
        let m = cl.world.model().total_mass();
        let k2 = 2.0 * k_leg / m;
        let t = rcf_control::push_recovery::capture_time(0.58, 9.81, k2, 0.55 / 1.604);
        println!(
            "model: one stance leg's lateral stiffness {:.0} N/m (from the joint PD), two legs over the mass {k2:.1} 1/s², g/h {:.1} 1/s²; capture factor {t:.4} s vs the paper's {:.4} s",
            k_leg,
            9.81 / 0.58,
            (0.58f64 / 9.81).sqrt()
        );
    }
    for f in [25.0, 50.0, 100.0] {
        let mut cl = hyq_on_flat_ground(ControllerParams::default());
        cl.run_and_measure(3.0, 3.0).unwrap();
        let y0 = cl.world.truth().base_position.y;
        let r0 = cl.world.truth().base_orientation.euler_angles().0;
        cl.world
            .add_disturbance(Disturbance {
                body: "trunk".into(),
                kind: DisturbanceKind::Force {
                    force: nalgebra::Vector3::new(0.0, f, 0.0),
                    point: nalgebra::Vector3::zeros(),
                },
                axes: Axes::World,
                start: Start::At(3.5),
                duration: 10.0,
            })
            .unwrap();
        cl.run_and_measure(6.0, 6.0).unwrap();
        let t = cl.world.truth();
        let dy = t.base_position.y - y0;
        let dr = t.base_orientation.euler_angles().0 - r0;
        let slip = t.contacts.iter().any(|c| c.slipping);
        println!(
            "F {f:5.0} N: Δy {:.4} m, Δroll {:.3}°, stiffness F/Δy {:.0} N/m (4 legs; m g / h = {:.0} N/m), slipping {slip}",
            dy,
            dr.to_degrees(),
            f / dy,
            cl.world.model().total_mass() * 9.81 / 0.595
        );
    }
}
