//! Tick-level trace of a lateral push with push recovery (debugging aid):
//! `cargo run --release -p rcf-lab --example push_debug -- FORCE T_FROM T_TO` (`YAW`: a yaw torque
//! of FORCE N·m instead; `DIR=deg`: a push along that direction at the sweep's point).
use rcf_control::controller::ControllerParams;
use rcf_lab::experiments::{trotting_in_place, PushSpec};
use rcf_sim::{Axes, Disturbance, DisturbanceKind, Start};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let f: f64 = a.get(1).map(|s| s.parse().unwrap()).unwrap_or(100.0);
    let t_from: f64 = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(0.3);
    let t_to: f64 = a.get(3).map(|s| s.parse().unwrap()).unwrap_or(0.6);
    let mut p = ControllerParams::default();
    p.push_recovery.enabled = std::env::var("NOPR").is_err();
    if std::env::var("STIFF").is_ok() {
        p.push_recovery.model = rcf_control::push_recovery::CaptureModel::StiffStance;
    }
    let mut cl = trotting_in_place(p).unwrap();
    let s = match std::env::var("DIR") {
        // A push along `DIR` degrees (0 forward, 90 left) at the sweep's point.
        Ok(d) => PushSpec::along(f, d.parse().unwrap()),
        Err(_) => PushSpec::lateral(f),
    };
    let id = cl
        .world
        .add_disturbance(Disturbance {
            body: "trunk".into(),
            kind: if std::env::var("YAW").is_ok() {
                DisturbanceKind::Torque { torque: nalgebra::Vector3::new(0.0, 0.0, f) }
            } else {
                DisturbanceKind::Force { force: s.force, point: s.point }
            },
            axes: Axes::World,
            start: Start::OnTrigger,
            duration: std::env::var("DUR").map(|d| d.parse().unwrap()).unwrap_or(1.0),
        })
        .unwrap();
    let tm = cl.world.time() + 2.0;
    cl.step_until_swing_start(std::env::var("PAIR").map(|d| d.parse().unwrap()).unwrap_or(0), tm).unwrap();
    cl.world.trigger_disturbance(id).unwrap();
    let t0 = cl.world.time();
    let legs = rcf_control::leg_ik::hyq_legs(cl.world.model()).unwrap();
    let feet: Vec<usize> =
        ["lf_foot", "rf_foot", "lh_foot", "rh_foot"].iter().map(|n| cl.world.contact_index(n).unwrap()).collect();
    while cl.world.time() < t0 + t_to {
        let out = cl.step().unwrap();
        let t = cl.world.time() - t0;
        if t < t_from || ((t * 1000.0).round() as i64) % 10 != 0 {
            continue;
        }
        let tr = cl.world.truth();
        let (r, _, _) = tr.base_orientation.euler_angles();
        let st = &cl.controller.state;
        let fz: Vec<String> = feet.iter().map(|&i| format!("{:4.0}", tr.contacts[i].force.z)).collect();
        let fy: Vec<String> = feet.iter().map(|&i| format!("{:4.0}", tr.contacts[i].force.y)).collect();
        let taumax = out.tau.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let q = &cl.world.sensors().joint_position;
        let err: Vec<String> = (0..12).map(|j| format!("{:5.2}", out.q_des[j] - q[j])).collect();
        let tau: Vec<String> = out.tau.iter().map(|x| format!("{:4.0}", x)).collect();
        if let Ok(l) = std::env::var("LEG") {
            let i: usize = l.parse().unwrap();
            let qi = [q[3 * i], q[3 * i + 1], q[3 * i + 2]];
            let qd = [out.q_des[3 * i], out.q_des[3 * i + 1], out.q_des[3 * i + 2]];
            let (a, d) = (legs[i].forward(&qi), legs[i].forward(&qd));
            let v = cl.world.sensors().joint_velocity.clone();
            let vel = legs[i].jacobian(&qi) * nalgebra::Vector3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
            let vd = legs[i].jacobian(&qd)
                * nalgebra::Vector3::new(out.qd_des[3 * i], out.qd_des[3 * i + 1], out.qd_des[3 * i + 2]);
            println!(
                "   leg {i}: foot ({:.3},{:.3},{:.3}) target ({:.3},{:.3},{:.3}) vel ({:.2},{:.2},{:.2}) target vel ({:.2},{:.2},{:.2}) slip {}",
                a.x, a.y, a.z, d.x, d.y, d.z, vel.x, vel.y, vel.z, vd.x, vd.y, vd.z, tr.contacts[feet[i]].slipping
            );
        }
        if std::env::var("WORLD").is_ok() {
            let c = &tr.contacts[feet[std::env::var("WLEG").map(|s| s.parse().unwrap()).unwrap_or(0)]];
            println!(
                "   base y {:.3} z {:.3}; foot point ({:.3},{:.3},{:.3}) pen {:.4} slip {} f ({:.0},{:.0},{:.0})",
                tr.base_position.y,
                tr.base_position.z,
                c.point.x,
                c.point.y,
                c.point.z,
                c.penetration,
                c.slipping,
                c.force.x,
                c.force.y,
                c.force.z
            );
        }
        if std::env::var("PARTS").is_ok() {
            // Foot force (base frame) each torque source asks for, per stance leg: τ = Jᵀ f.
            let tp = &st.torque_parts;
            let mut line = String::from("   foot forces ff/trunk/pd:");
            for i in 0..4 {
                if !st.stance[i] {
                    continue;
                }
                let qi = [q[3 * i], q[3 * i + 1], q[3 * i + 2]];
                let jt = legs[i].jacobian(&qi).transpose();
                if let Some(inv) = jt.try_inverse() {
                    for (name, t) in [("ff", &tp.feed_forward), ("tc", &tp.trunk), ("pd", &tp.pd)] {
                        let f = inv * nalgebra::Vector3::new(t[3 * i], t[3 * i + 1], t[3 * i + 2]);
                        line += &format!(" L{i}{name}({:.0},{:.0},{:.0})", f.x, f.y, f.z);
                    }
                }
            }
            println!("{line}");
        }
        if std::env::var("JOINTS").is_ok() {
            println!("   qerr [{}]\n   tau  [{}]", err.join(","), tau.join(","));
        }
        let (_, _, yaw) = tr.base_orientation.euler_angles();
        if std::env::var("YAW").is_ok() {
            println!(
                "   yaw {:6.1} wz {:5.2} est wz {:5.2}",
                yaw.to_degrees(),
                tr.base_angular_velocity.z,
                cl.world.sensors().imu.angular_velocity.z
            );
        }
        println!(
            "t {t:.3} roll {:5.1} vy {:5.2} est {:5.2} st {:?} dyc {:?} fz [{}] fy [{}] |tau| {taumax:5.0} clamp {} trunk {} fzest {:?} ztd {:?} zf {:?}",
            r.to_degrees(),
            tr.base_linear_velocity.y,
            st.base_velocity_h.y,
            st.stance.map(|b| b as u8),
            st.capture_offsets.map(|x| (x * 1000.0).round() / 1000.0),
            fz.join(","),
            fy.join(","),
            out.ik_clamped,
            st.trunk_active,
            st.foot_force_z.map(|x| x.round()),
            st.filters.map(|f| (f.z_td * 1000.0).round() / 1000.0),
            st.filters.map(|f| (f.pos.z * 1000.0).round() / 1000.0),
        );
    }
}
