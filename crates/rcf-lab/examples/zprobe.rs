// scratch probe, not committed
use rayon::prelude::*;
use rcf_lab::closed_loop::{hyq_on, is_down, FALL_HEIGHT};
use rcf_lab::reproduce::terrain::rough_walk_command;
use rcf_lab::terrain_suite::{suite_params, SuiteTerrain, GOAL_X};
use rcf_sim::SimConfig;
fn env(k: &str) -> Option<f64> {
    std::env::var(k).ok().and_then(|v| v.parse().ok())
}
fn main() {
    let s0 = env("S0").unwrap_or(1.0) as u64;
    let s1 = env("S1").unwrap_or(20.0) as u64;
    let terr = match std::env::var("TERR").unwrap_or("stairs".into()).as_str() {
        "rough15" => SuiteTerrain::Rough15,
        "rough10" => SuiteTerrain::Rough10,
        "stepup15" => SuiteTerrain::StepUp15,
        "stepup10" => SuiteTerrain::StepUp10,
        "stepdown15" => SuiteTerrain::StepDown15,
        "stepdown10" => SuiteTerrain::StepDown10,
        "up20" => SuiteTerrain::InclineUp20,
        "down20" => SuiteTerrain::InclineDown20,
        "up10" => SuiteTerrain::InclineUp10,
        "down10" => SuiteTerrain::InclineDown10,
        "hf" => SuiteTerrain::Heightfield,
        _ => SuiteTerrain::Stairs,
    };
    let walk_time = env("WT").unwrap_or(20.0);
    let res: Vec<_> = (s0..=s1)
        .into_par_iter()
        .map(|seed| {
            let mut p = suite_params(env("FIXED").is_none());
            if let Some(v) = env("SH") {
                p.stance_height = v;
            }
            if env("GP0").is_some() {
                p.ground_plane.enabled = false;
            }
            if env("KA0").is_some() {
                p.kinematic_adjustment = false;
            }
            if env("ST0").is_some() {
                p.stumble.enabled = false;
            }
            if env("SWS0").is_some() {
                p.filter.swing_from_foot = false;
            }
            if env("CG0").is_some() {
                p.careful_gait.enabled = false;
            }
            if let Some(v) = env("PS") {
                p.ground_plane.pitch_share = v;
            }
            if let Some(v) = env("CGD") {
                p.careful_gait.duty_factor = v;
            }
            if let Some(v) = env("CGL") {
                p.careful_gait.step_length = v;
            }
            if let Some(v) = env("CGT") {
                p.careful_gait.hold_time = v;
            }
            if let Some(v) = env("HEAD") {
                p.heading_gain = Some(v);
            }
            let ground = terr.build(seed).unwrap();
            let mut sc = SimConfig::default();
            if let Some(v) = env("MU") {
                sc.contact.friction = v;
            }
            if env("NOCYL").is_some() {
                sc.collision.cylinders = false;
            }
            if seed == s0 && env("V").is_some() {
                if let rcf_sim::Terrain::Boxes(b) = &ground {
                    eprintln!("x0 {:?}", b.boxes()[0]);
                }
            }
            let mut cl = hyq_on(ground.clone(), p, sc).unwrap();
            cl.run_and_measure(2.0, 2.0).unwrap();
            let mut c = rough_walk_command();
            if let Some(v) = env("HS") {
                c.step_height = v;
            }
            if let Some(v) = env("VX") {
                c.forward_velocity = v;
            }
            if let Some(v) = env("DF") {
                c.duty_factor = v;
            }
            if let Some(v) = env("F") {
                c.step_frequency_hz = v;
            } else {
                c.step_frequency_hz = c.forward_velocity * c.duty_factor / 0.12;
            }
            if env("WALK").is_some() {
                c.gait = rcf_control::cpg::Gait::Walk;
            }
            if env("CAD").is_some() {
                c.cadence = rcf_control::cadence::CadenceMode::FromSpeed;
            }
            cl.controller.set_command(c).unwrap();
            let t0 = cl.world.time();
            let (mut dist, mut fell, mut tf) = (0.0f64, false, 0.0);
            let mut maxroll = 0.0f64;
            let mut yaw = 0.0;
            while cl.world.time() < t0 + walk_time - 1e-12 {
                if cl.step().is_err() {
                    fell = true;
                    break;
                }
                let t = cl.world.truth();
                let b = t.base_position;
                dist = dist.max(b.x);
                let (r, _p, y) = t.base_orientation.euler_angles();
                maxroll = maxroll.max(r.abs());
                yaw = y;
                if env("TL").is_some() && ((cl.world.time() - t0) * 1000.0).round() as i64 % 500 == 0 {
                    let s = &cl.controller.state;
                    let feet: Vec<String> = cl
                        .foot_contacts()
                        .iter()
                        .map(|&k| {
                            let c = &t.contacts[k];
                            format!("({:.2},{:.2},{})", c.point.x, c.point.z, c.touching as u8)
                        })
                        .collect();
                    eprintln!(
                        "t {:.1} x {:.2} z {:.2} pitch {:.0} yaw {:.0} care {:.2} stance {:?} feet {}",
                        cl.world.time() - t0,
                        b.x,
                        b.z,
                        _p.to_degrees(),
                        y.to_degrees(),
                        s.careful_level,
                        s.stance.map(|x| x as u8),
                        feet.join(" ")
                    );
                }
                if let Some(li) = env("TRL") {
                    let li = li as usize;
                    let tt = cl.world.time() - t0;
                    let ms = (tt * 1000.0).round() as i64;
                    if tt >= env("TA").unwrap_or(0.0) && tt <= env("TB").unwrap_or(1.0) && ms % 10 == 0 {
                        let s = &cl.controller.state;
                        let k = cl.foot_contacts()[li];
                        let c = &t.contacts[k];
                        let f = &s.filters[li];
                        eprintln!(
                            "{:.2} st {} str {:.3} off ({:.3},{:.3}) tgt ({:.3},{:.3}) ztd {:.3} foot ({:.3},{:.3}) {} bx {:.3}",
                            tt, s.stance[li] as u8, s.strike_timer[li], s.stumble[li].offset.x, s.stumble[li].offset.z,
                            f.pos.x, f.pos.z, f.z_td, c.point.x, c.point.z, c.touching as u8, b.x
                        );
                    }
                }
                if is_down(t, b.z - ground.height_at(b.x, b.y), FALL_HEIGHT) {
                    fell = true;
                    tf = cl.world.time() - t0;
                    break;
                }
                if env("FULL").is_none() && b.x >= GOAL_X + 0.3 {
                    tf = cl.world.time() - t0;
                    break;
                }
            }
            (seed, !fell && dist >= GOAL_X, fell, dist, tf, maxroll.to_degrees(), yaw.to_degrees())
        })
        .collect();
    let ok = res.iter().filter(|r| r.1).count();
    let fl = res.iter().filter(|r| r.2).count();
    let md: f64 = res.iter().map(|r| r.3).sum::<f64>() / res.len() as f64;
    if env("V").is_some() {
        for r in &res {
            println!(
                "seed {:2} ok {} fell {} x {:.2} t {:.1} maxroll {:.0} yaw {:.0}",
                r.0, r.1 as u8, r.2 as u8, r.3, r.4, r.5, r.6
            );
        }
    }
    println!("SUMMARY ok {ok}/{} fell {fl} meanx {md:.2}", res.len());
}
