//! Behaviour of every shipped robot (issue #13's 'Done when'): stands 10 s, trots in place,
//! trots forward at HyQ's 0.35 m/s matched by Froude number, turns on the spot, catches a lateral
//! impulse scaled by mass. Everything robot-specific comes from the robot file and the scaling
//! rule ([`rcf_lab::robot`]).

use rcf_control::controller::Command;
use rcf_lab::closed_loop::{ClosedLoop, WalkMetrics};
use rcf_lab::robot::Robot;
use rcf_sim::{Disturbance, Start};

const STAND_UP: f64 = 2.0;

fn on_ground(name: &str) -> (Robot, ClosedLoop) {
    let r = Robot::shipped(name).unwrap();
    let mut cl = r.on_flat_ground().unwrap();
    let m = cl.run_and_measure(STAND_UP, STAND_UP).unwrap();
    assert!(!m.fell, "{name} fell standing up: {m:?}");
    (r, cl)
}

fn walk(name: &str, f: impl Fn(&Robot) -> Command, duration: f64) -> (Robot, WalkMetrics) {
    let (r, mut cl) = on_ground(name);
    let c = f(&r);
    cl.controller.set_command(c).unwrap();
    let m = cl.run_and_measure(STAND_UP + 2.0, STAND_UP + duration).unwrap();
    eprintln!("{name} {c:?}\n  -> {m:?}");
    (r, m)
}

fn stands(name: &str) {
    let (_, mut cl) = on_ground(name);
    let m = cl.run_and_measure(STAND_UP, STAND_UP + 10.0).unwrap();
    eprintln!("{name} stands: {m:?}");
    assert!(!m.fell && m.height_std < 1e-3, "{name}: {m:?}");
}

fn trots_in_place(name: &str) {
    let (_, m) = walk(name, |r| Command { walk: true, ..r.command() }, 10.0);
    assert!(!m.fell, "{name}: {m:?}");
}

fn trots_forward(name: &str) {
    let (r, m) = walk(name, |r| Command { walk: true, forward_velocity: r.froude_speed(0.35), ..r.command() }, 12.0);
    let v = r.froude_speed(0.35);
    assert!(!m.fell, "{name}: {m:?}");
    assert!((m.mean_forward_speed - v).abs() / v < 0.10, "{name}: speed {} for {v}", m.mean_forward_speed);
    assert!(m.max_roll.to_degrees() < 3.0 && m.max_pitch.to_degrees() < 3.0, "{name}: {m:?}");
}

fn turns(name: &str) {
    let (_, m) = walk(name, |r| Command { walk: true, yaw_rate: 0.3 / r.scale.height.sqrt(), ..r.command() }, 10.0);
    assert!(!m.fell && m.mean_yaw_rate > 0.1, "{name}: {m:?}");
}

/// HyQ's 80 N·s lateral impulse (100 N for 0.8 s, as `scenarios/lateral_push_100.toml` but
/// 0.8 s) scaled by mass, from the first LF/RH swing start after 5 s of trotting in place with
/// push recovery on.
fn catches_a_push(name: &str) {
    let r = Robot::shipped(name).unwrap();
    let mut params = r.controller_params();
    params.push_recovery.enabled = true;
    let mut cl = r.on(rcf_sim::Terrain::default(), params, r.sim_config()).unwrap();
    cl.run_and_measure(STAND_UP, STAND_UP).unwrap();
    cl.controller.set_command(Command { walk: true, ..r.command() }).unwrap();
    cl.run_and_measure(5.0, 5.0).unwrap();
    assert!(cl.step_until_swing_start(0, 7.0).unwrap(), "{name}: no LF/RH swing");
    let force = nalgebra::Vector3::new(0.0, 100.0 * r.scale.mass, 0.0);
    let at = Start::At(cl.world.time());
    cl.world.add_disturbance(Disturbance::force(&r.base_link, nalgebra::Vector3::zeros(), force, at, 0.8)).unwrap();
    let m = cl.run_and_measure(cl.world.time(), cl.world.time() + 4.0).unwrap();
    eprintln!("{name} push {:.1} N for 0.8 s: {m:?}", force.y);
    assert!(!m.fell, "{name}: {m:?}");
}

macro_rules! robot_tests {
    ($($robot:ident),*) => {$(
        mod $robot {
            #[test] fn stands_10_s() { super::stands(stringify!($robot)) }
            #[test] fn trots_in_place_10_s() { super::trots_in_place(stringify!($robot)) }
            #[test] fn trots_forward_at_the_froude_speed() { super::trots_forward(stringify!($robot)) }
            #[test] fn turns_on_the_spot() { super::turns(stringify!($robot)) }
            #[test] fn catches_a_lateral_push() { super::catches_a_push(stringify!($robot)) }
        }
    )*};
}

robot_tests!(hyq, anymal_c, a1, solo12);

/// A scenario names its robot (`[robot] name`): the robot's scaled defaults, its feet, its base
/// link for the push and its fall height.
#[test]
fn a_scenario_runs_a_shipped_robot_by_name() {
    let text = r#"
duration = 8.0
[robot]
name = "a1"
[gait]
kind = "trot"
step_frequency_hz = 2.46
step_height = 0.036
schedule = [{ at = 2.0, walk = true }]
[[disturbance]]
force = [0.0, 15.0, 0.0]
axes = "world"
at_swing_start = "LF_RH"
after = 5.0
duration = 0.8
[controller]
push_recovery = true
"#;
    let s = rcf_lab::scenario::Scenario::parse(text, "a1.toml").unwrap();
    let mut run = s.build().unwrap();
    let summary = run.run().unwrap();
    eprintln!("{summary}");
    assert_eq!(run.fell_at(), None, "{summary}");
    assert!(run.push_time(0).is_some_and(|t| t > 5.0), "{summary}");
    let e = rcf_lab::scenario::Scenario::parse(&text.replace("\"a1\"", "\"go2\""), "go2.toml").unwrap().build();
    let e = e.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("robot.name") && e.contains("shipped: hyq, anymal_c, a1, solo12"), "{e}");
}
