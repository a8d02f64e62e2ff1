//! Behaviour of every shipped robot (issue #13's 'Done when'): stands 10 s, trots in place,
//! trots forward at HyQ's 0.35 m/s matched by Froude number, turns on the spot, catches a lateral
//! impulse scaled by mass (A1: not at every phase with the kinematic adjustment on, see
//! `a1_catches_a_mass_scaled_push`) and by dynamic similarity, and catches a 0.2 g push while
//! walking with push recovery on. Everything robot-specific comes from the robot file and the scaling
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
    eprintln!(
        "{name} stands: height std {:.2e} m, max roll/pitch {:.3}°/{:.3}°",
        m.height_std,
        m.max_roll.to_degrees(),
        m.max_pitch.to_degrees()
    );
    assert!(!m.fell && m.height_std < 1e-3, "{name}: {m:?}");
}

fn trots_in_place(name: &str) {
    let (_, m) = walk(name, |r| Command { walk: true, ..r.command() }, 10.0);
    eprintln!("{name}: in place max roll/pitch {:.2}°/{:.2}°", m.max_roll.to_degrees(), m.max_pitch.to_degrees());
    assert!(!m.fell, "{name}: {m:?}");
}

fn trots_forward(name: &str) {
    let (r, m) = walk(name, |r| Command { walk: true, forward_velocity: r.froude_speed(0.35), ..r.command() }, 12.0);
    let v = r.froude_speed(0.35);
    eprintln!(
        "{name}: Froude speed {v:.4} m/s (λ = {:.4}), measured {:.4} m/s, max roll/pitch {:.2}°/{:.2}°",
        r.scale.height,
        m.mean_forward_speed,
        m.max_roll.to_degrees(),
        m.max_pitch.to_degrees()
    );
    assert!(!m.fell, "{name}: {m:?}");
    assert!((m.mean_forward_speed - v).abs() / v < 0.10, "{name}: speed {} for {v}", m.mean_forward_speed);
    assert!(m.max_roll.to_degrees() < 3.0 && m.max_pitch.to_degrees() < 3.0, "{name}: {m:?}");
}

fn turns(name: &str) {
    // HyQ's 0.3 rad/s scaled like a step frequency (1/√λ); within 25 % of it, in place.
    let (r, m) = walk(name, |r| Command { walk: true, yaw_rate: 0.3 / r.scale.height.sqrt(), ..r.command() }, 10.0);
    let w = 0.3 / r.scale.height.sqrt();
    eprintln!(
        "{name}: turns at {:.3} rad/s for {w:.3}, drifting {:.3} m/s",
        m.mean_yaw_rate,
        m.mean_forward_speed.hypot(m.mean_lateral_speed)
    );
    assert!(!m.fell && (m.mean_yaw_rate - w).abs() < 0.25 * w, "{name}: {m:?}");
    assert!(m.mean_forward_speed.hypot(m.mean_lateral_speed) < 0.05, "{name}: {m:?}");
}

/// HyQ's 80 N·s lateral impulse (100 N for 0.8 s, as `scenarios/lateral_push_100.toml` but
/// 0.8 s) times `scale`, from the first LF/RH swing start after `after` s of trotting in place
/// with push recovery on; the largest |roll| \[°\] and whether it fell.
fn push(name: &str, scale: impl Fn(&Robot) -> f64, after: f64, kinematic_adjustment: bool) -> (f64, bool) {
    let r = Robot::shipped(name).unwrap();
    let mut params = r.controller_params();
    params.push_recovery.enabled = true;
    params.kinematic_adjustment = kinematic_adjustment;
    let mut cl = r.on(rcf_sim::Terrain::default(), params, r.sim_config()).unwrap();
    cl.run_and_measure(STAND_UP, STAND_UP).unwrap();
    cl.controller.set_command(Command { walk: true, ..r.command() }).unwrap();
    cl.run_and_measure(after, after).unwrap();
    assert!(cl.step_until_swing_start(0, after + 2.0).unwrap(), "{name}: no LF/RH swing");
    let force = nalgebra::Vector3::new(0.0, 100.0 * scale(&r), 0.0);
    let at = Start::At(cl.world.time());
    cl.world.add_disturbance(Disturbance::force(&r.base_link, nalgebra::Vector3::zeros(), force, at, 0.8)).unwrap();
    let m = cl.run_and_measure(cl.world.time(), cl.world.time() + 4.0).unwrap();
    eprintln!(
        "{name} push {:.2} N for 0.8 s after {after} s: fell {}, max roll {:.1}°",
        force.y,
        m.fell,
        m.max_roll.to_degrees()
    );
    (m.max_roll.to_degrees(), m.fell)
}

/// The push at four phases of the trot (the first LF/RH swing start after 4, 5, 6, 7 s), with
/// the kinematic adjustment on (the default) or off.
fn catches_pushes_ka(name: &str, scale: impl Fn(&Robot) -> f64, kinematic_adjustment: bool) {
    for after in [4.0, 5.0, 6.0, 7.0] {
        let (roll, fell) = push(name, &scale, after, kinematic_adjustment);
        assert!(!fell, "{name}: fell after a push at the first LF/RH swing after {after} s (max roll {roll:.1}°)");
    }
}

/// [`catches_pushes_ka`] with the default controller.
fn catches_pushes(name: &str, scale: impl Fn(&Robot) -> f64) {
    catches_pushes_ka(name, scale, true)
}

/// The issue's rule: the impulse scaled by mass (80 N·s × m / 86.8 kg), the same Δv on every robot.
fn catches_a_mass_scaled_push(name: &str) {
    catches_pushes(name, |r| r.scale.mass)
}

/// Dynamic similarity: Δv scaled like every speed, by √λ (80 N·s × μ √λ).
fn catches_a_froude_scaled_push(name: &str) {
    catches_pushes(name, |r| r.scale.mass * r.scale.height.sqrt())
}

/// Trotting forward at the Froude speed of HyQ's 0.3 m/s with push recovery on, from the first
/// LF/RH swing start after `after` s, pushed sideways (world +y, at the trunk origin) with a 0.2 g
/// push (2 m/s² × the robot's mass) for 1 s; runs to 4 s after the push's start.
/// Returns whether it fell and how many times a stumble reflex engaged (each engagement is a
/// side strike confirmed on a swing foot; on flat ground every one is false).
fn walk_pushed(name: &str, after: f64) -> (bool, usize) {
    let r = Robot::shipped(name).unwrap();
    let mut params = r.controller_params();
    params.push_recovery.enabled = true;
    let mut cl = r.on(rcf_sim::Terrain::default(), params, r.sim_config()).unwrap();
    cl.run_and_measure(STAND_UP, STAND_UP).unwrap();
    cl.controller.set_command(Command { walk: true, forward_velocity: r.froude_speed(0.3), ..r.command() }).unwrap();
    let mut engaged = 0;
    let mut idle = [true; 4];
    let mut count = |cl: &ClosedLoop| {
        for (i, r) in cl.controller.state.stumble.iter().enumerate() {
            if idle[i] && !r.is_idle() {
                engaged += 1;
            }
            idle[i] = r.is_idle();
        }
    };
    while cl.world.time() < after {
        cl.step().unwrap();
        count(&cl);
    }
    assert!(cl.step_until_swing_start(0, after + 2.0).unwrap(), "{name}: no LF/RH swing");
    let start = cl.world.time();
    let force = nalgebra::Vector3::new(0.0, 2.0 * r.model.total_mass(), 0.0);
    cl.world
        .add_disturbance(Disturbance::force(&r.base_link, nalgebra::Vector3::zeros(), force, Start::At(start), 1.0))
        .unwrap();
    let mut fell = false;
    while cl.world.time() < start + 4.0 && !fell {
        cl.step().unwrap();
        count(&cl);
        let t = cl.world.truth();
        fell = rcf_lab::closed_loop::is_down(t, t.base_position.z, cl.fall_height);
    }
    eprintln!("{name} walking, pushed after {after} s: fell {fell}, reflex engaged {engaged} times");
    (fell, engaged)
}

/// The 0.2 g push while walking, at four phases of the trot: no fall. Measured before
/// `StumbleParams::max_recoil`: ANYmal C fell after the push from the first phase. Its feet,
/// flung backward just after lift-off (the capture offsets step there and the feed-forward
/// saturates the light leg's joints), were taken for feet struck by a face; the reflex raised
/// them 10 cm, they landed late, and the trunk dropped. With the rule: no fall, and the reflex
/// engaged once at two of the four phases (on flat ground every engagement is a false strike:
/// what is left is printed, not asserted).
fn catches_a_push_while_walking(name: &str) {
    for after in [4.0, 5.0, 6.0, 7.0] {
        let (fell, engaged) = walk_pushed(name, after);
        assert!(!fell, "{name}: fell after a 0.2 g push at the first LF/RH swing after {after} s ({engaged} strikes)");
    }
}

macro_rules! robot_tests {
    ($($robot:ident),*) => {$(
        mod $robot {
            #[test] fn stands_10_s() { super::stands(stringify!($robot)) }
            #[test] fn trots_in_place_10_s() { super::trots_in_place(stringify!($robot)) }
            #[test] fn trots_forward_at_the_froude_speed() { super::trots_forward(stringify!($robot)) }
            #[test] fn turns_on_the_spot() { super::turns(stringify!($robot)) }
            #[test] fn catches_a_froude_scaled_push() { super::catches_a_froude_scaled_push(stringify!($robot)) }
            #[test] fn catches_a_push_while_walking() { super::catches_a_push_while_walking(stringify!($robot)) }
        }
    )*};
}

robot_tests!(hyq, anymal_c, a1, solo12);

#[test]
fn hyq_catches_a_mass_scaled_push() {
    catches_a_mass_scaled_push("hyq")
}

#[test]
fn anymal_c_catches_a_mass_scaled_push() {
    catches_a_mass_scaled_push("anymal_c")
}

#[test]
fn solo12_catches_a_mass_scaled_push() {
    catches_a_mass_scaled_push("solo12")
}

/// A1 used to fall here at one of the four phases (max roll 19–24°, HyQ 7°), though the push
/// (15.8 N for 0.8 s) is 0.13 of A1's computed lateral limit for a 0.8 s push (123.5 N,
/// [`rcf_lab::limits`]). The cause was the kinematic adjustment mapping the *stance* feet with the
/// current attitude: the stance legs followed the trunk's rotation, and about a trot's diagonal
/// the trunk controller cannot hold it. Stance legs now keep their touchdown's attitude
/// (`rcf_control::kinematic_adjustment`, DEVIATION in docs/paper-map.md).
#[test]
fn a1_catches_a_mass_scaled_push() {
    catches_a_mass_scaled_push("a1")
}

/// The same push with the kinematic adjustment off: the comparison the paper's Fig. 6 makes.
#[test]
fn a1_catches_a_mass_scaled_push_without_the_kinematic_adjustment() {
    catches_pushes_ka("a1", |r| r.scale.mass, false)
}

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

/// Solo12 tipping over: a 40 N lateral push for 0.2 s (3.2 m/s on 2.5 kg; it catches 10 N, 0.8 m/s,
/// since its stance legs resist the trunk's roll) while trotting at
/// 0.1 m/s with push recovery on, with about HyQ's step frequency and height (0.07 m, just under
/// Solo12's scaled limit of 0.075 m): too much for it. `GAIT` is replaced by the gait lines.
const SOLO_TIPS_OVER: &str = r#"
duration = 3.0
[robot]
name = "ROBOT"
[gait]
kind = "trot"
GAIT
schedule = [ { at = 2.0, walk = true, vx = 0.1 } ]
[[disturbance]]
force = [0.0, 40.0, 0.0]
point = [0.0, 0.0, 0.0]
axes = "world"
at = 2.0
duration = 0.2
[controller]
push_recovery = true
"#;

const HYQ_LIKE_GAIT: &str = "step_frequency_hz = 1.6041666666666667\nstep_height = 0.07";

/// With the real actuators' limits (models/LICENSES.md) the run ends as a reported fall at its
/// full duration; the controller never asks more than the 2.7 N·m effort, and the 1 ms step stays
/// finite and stable with the light links driven at saturated torque: the fastest joint turns well
/// under [`rcf_sim::MAX_ROTATION_PER_STEP`] per step (measured 179 rad/s, 0.18 rad per step: the
/// simulator bounds the torque, not the speed — the drivers' 80 rad/s cut-off is not modelled,
/// and 2.7 N·m over a shank's ±2.8 rad range gives about √(2 τ Δθ / I) ≈ 300 rad/s).
#[test]
fn solo12_tipping_over_ends_as_a_fall() {
    let text = SOLO_TIPS_OVER.replace("ROBOT", "solo12").replace("GAIT", HYQ_LIKE_GAIT);
    let mut run = rcf_lab::scenario::Scenario::parse(&text, "solo_push.toml").unwrap().build().unwrap();
    let (mut max_tau, mut max_qd, mut saturated) = (0.0f64, 0.0f64, 0usize);
    while !run.finished() {
        run.step().unwrap();
        let cl = &run.closed_loop;
        let tau = cl.last.expect("a controller output").tau;
        max_tau = tau.iter().fold(max_tau, |m, t| m.max(t.abs()));
        saturated += tau.iter().filter(|t| t.abs() >= 2.7).count();
        assert!(cl.world.q().iter().chain(cl.world.v()).all(|x| x.is_finite()), "t = {}", run.time());
        max_qd = cl.world.v()[6..].iter().fold(max_qd, |m, v| m.max(v.abs()));
    }
    let summary = run.summary();
    eprintln!("{summary}\n  largest |tau| {max_tau:.3} N·m ({saturated} saturated joint-ticks), largest |qd| {max_qd:.1} rad/s");
    assert!(summary.fell && summary.stopped_after_fall.is_none(), "{summary}");
    assert!((summary.duration - 3.0).abs() < 1e-9, "{summary}");
    assert!(max_tau <= 2.7 && saturated > 0, "{max_tau} {saturated}");
    assert!(max_qd * 1e-3 < 0.7 * rcf_sim::MAX_ROTATION_PER_STEP, "{max_qd}");
}

/// With the source URDF's placeholder limits (1000 N·m, ±10 rad, 1000 rad/s) the controller drives
/// a leg with hundreds of N·m and the simulation diverges: a clear error naming the joint, before
/// any number goes astray; if the robot had already fallen, the run stops there with the fall
/// reported and why.
#[test]
fn a_diverging_simulation_is_an_error_or_after_a_fall_ends_the_run() {
    let dir = std::env::temp_dir().join(format!("rcf-solo-placeholders-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/solo12/solo12.urdf")).unwrap();
    let mut placeholders = String::new();
    for line in urdf.lines() {
        let l = if line.trim_start().starts_with("<limit effort=\"2.7\"") {
            "    <limit effort=\"1000\" lower=\"-10\" upper=\"10\" velocity=\"1000\" />"
        } else {
            line
        };
        placeholders.push_str(l);
        placeholders.push('\n');
    }
    std::fs::write(dir.join("solo12_placeholders.urdf"), placeholders).unwrap();
    let file = Robot::shipped_text("solo12").replace("urdf = \"solo12\"", "urdf = \"solo12_placeholders.urdf\"");
    std::fs::write(dir.join("solo12_placeholders.toml"), file).unwrap();
    let run = |gait: &str| {
        let scenario = dir.join("solo_push.toml");
        std::fs::write(&scenario, SOLO_TIPS_OVER.replace("ROBOT", "solo12_placeholders.toml").replace("GAIT", gait))
            .unwrap();
        rcf_lab::scenario::Scenario::from_file(&scenario).unwrap().build().unwrap().run()
    };
    let (own_gait, hyq_like) = (run(""), run(HYQ_LIKE_GAIT));
    std::fs::remove_dir_all(&dir).ok();
    // Its own (scaled) gait: the divergence comes before a fall.
    let e = own_gait.expect_err("diverges").to_string();
    eprintln!("{e}");
    // It names the joint (which one depends on the controller's last torques).
    let names_a_joint = ["_HAA'", "_HFE'", "_KFE'"].iter().any(|j| e.contains(j));
    assert!(e.contains("diverges") && names_a_joint && e.contains("rad in one step"), "{e}");
    // HyQ's: it falls first.
    let summary = hyq_like.unwrap();
    eprintln!("{summary}");
    let (stop, why) = summary.stopped_after_fall.clone().expect("the run stops after the fall");
    assert!(summary.fell_at.is_some_and(|t| t <= stop) && why.contains("diverges"), "{summary}");
    assert!(summary.to_string().contains("after the fall"), "{summary}");
}

/// The mass-scaled push against each robot's physical limit ([`rcf_lab::limits`], the optimistic
/// bound for a push of this duration on the robot's own trot, footholds and friction): about an
/// eighth of it on every robot (HyQ 0.12, ANYmal C 0.14, A1 0.13, Solo12 0.11), so A1's fall is
/// not beyond its physics.
#[test]
fn the_mass_scaled_push_is_far_below_every_robots_physical_limit() {
    use rcf_lab::limits::{geometry::StandingGeometry, physical_limits, LimitSetup};
    for name in rcf_lab::robot::shipped_names() {
        let r = Robot::shipped(name).unwrap();
        let c = r.command();
        let feet = r.legs.clone().map(|l| l.foot);
        let mut q = r.standing.clone();
        q[2] += r.foot_radius;
        let push_point = nalgebra::Vector3::zeros();
        let g = StandingGeometry::new(&r.model, &q, &feet, r.foot_radius, &push_point).unwrap();
        let setup = LimitSetup {
            standing: q,
            foot_frames: feet,
            foot_radius: r.foot_radius,
            stance: g.stance(),
            step_frequency_hz: c.step_frequency_hz,
            duty_factor: c.duty_factor,
            friction: r.sim_config().contact.friction,
            push_point,
            push_duration: 0.8,
            step_workspace: None,
        };
        let l = physical_limits(&r.model, &setup).unwrap();
        let ratio = 100.0 * r.scale.mass / l.lateral_push_1s_n;
        eprintln!(
            "{name}: {:.2} N for 0.8 s against a limit of {:.1} N (diagonal estimate {:.1} N): {ratio:.3}",
            100.0 * r.scale.mass,
            l.lateral_push_1s_n,
            l.lateral_push_diagonal_n
        );
        assert!(ratio < 0.2, "{name}: {ratio}");
    }
}

/// The command checks and a scenario's gait defaults follow the robot (`robots/README.md`): a
/// scenario naming Solo12 without gait values trots with Solo12's step frequency and height, and
/// HyQ's 0.08 m step height is refused for it at its scaled limit (0.2 m × λ), as is a step
/// length beyond 0.4 m × λ; HyQ's limits are HyQ's.
#[test]
fn command_checks_and_gait_defaults_scale_with_the_robot() {
    let solo = Robot::shipped("solo12").unwrap();
    let lambda = solo.scale.height;
    let l = solo.controller_params().command_limits;
    assert_eq!((l.max_step_height, l.max_step_length), (0.2 * lambda, 0.4 * lambda));
    assert_eq!(l.max_step_frequency_hz, 4.0 / lambda.sqrt());
    let hyq = Robot::shipped("hyq").unwrap().controller_params().command_limits;
    assert_eq!(hyq, rcf_control::controller::CommandLimits::default());
    let text = "duration = 3.0\n[robot]\nname = \"solo12\"\n[gait]\nschedule = [{ at = 2.0, walk = true }]\n";
    let run = rcf_lab::scenario::Scenario::parse(text, "solo.toml").unwrap().build().unwrap();
    let c = *run.closed_loop.controller.command();
    assert_eq!((c.step_frequency_hz, c.step_height), (solo.command().step_frequency_hz, solo.command().step_height));
    let high = text.replace("[gait]\n", "[gait]\nstep_height = 0.08\n");
    let e = rcf_lab::scenario::Scenario::parse(&high, "solo.toml").unwrap().build().err().unwrap().to_string();
    assert!(e.contains("gait.step_height") && e.contains(&format!("{}", 0.2 * lambda)), "{e}");
    let fast = text.replace("walk = true", "walk = true, vx = 1.0");
    let e = rcf_lab::scenario::Scenario::parse(&fast, "solo.toml").unwrap().build().err().unwrap().to_string();
    assert!(e.contains("gait.schedule[0].vx") && e.contains(&format!("≤ {} m", 0.4 * lambda)), "{e}");
    // HyQ takes 0.08 m and 0.5 m/s (a 0.17 m step).
    let hyq_text = high.replace("name = \"solo12\"", "name = \"hyq\"").replace("walk = true", "walk = true, vx = 0.5");
    assert!(rcf_lab::scenario::Scenario::parse(&hyq_text, "hyq.toml").unwrap().build().is_ok());
}

/// A1's robot file with its URDF's foot collision spheres replaced by `replacement` (a mesh, as
/// in many vendors' URDFs, or another sphere), written to a directory of its own.
fn a1_with_feet(tag: &str, replacement: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rcf-a1-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/a1/a1.urdf")).unwrap();
    assert_eq!(urdf.matches("<sphere radius=\"0.02\" />").count(), 4, "A1's four foot spheres");
    std::fs::write(dir.join("a1_feet.urdf"), urdf.replace("<sphere radius=\"0.02\" />", replacement)).unwrap();
    let file = Robot::shipped_text("a1").replace("urdf = \"a1\"", "urdf = \"a1_feet.urdf\"");
    std::fs::write(dir.join("a1_feet.toml"), file).unwrap();
    dir
}

/// Feet whose URDF collision is a mesh (the simulator samples primitives only) get the robot
/// file's `foot_radius` sphere at the foot link's origin: the robot stands and trots as with
/// the spheres of its own URDF. Without it the robot fell through the ground.
#[test]
fn feet_with_mesh_collisions_get_the_robot_files_sphere() {
    let dir = a1_with_feet("mesh", "<mesh filename=\"package://a1/meshes/foot.stl\" />");
    let r = Robot::from_file(&dir.join("a1_feet.toml"));
    std::fs::remove_dir_all(&dir).ok();
    let r = r.unwrap();
    assert_eq!(r.added_foot_spheres, ["FL_foot", "FR_foot", "RL_foot", "RR_foot"]);
    let own = Robot::shipped("a1").unwrap();
    assert!(own.added_foot_spheres.is_empty());
    for leg in &r.legs {
        let spheres: Vec<_> = r
            .model
            .collisions
            .iter()
            .filter(|c| {
                c.link == leg.foot && matches!(c.shape, rcf_dynamics::Shape::Sphere { radius } if radius == 0.02)
            })
            .collect();
        assert_eq!(spheres.len(), 1, "{}: {spheres:?}", leg.foot);
    }
    assert_eq!(r.standing, own.standing);
    let mut cl = r.on_flat_ground().unwrap();
    cl.controller.set_command(Command { walk: true, ..r.command() }).unwrap();
    let m = cl.run_and_measure(STAND_UP, STAND_UP + 4.0).unwrap();
    assert!(!m.fell && (m.mean_height - 0.265).abs() < 0.02, "{m:?}");
}

/// A robot file whose `foot_radius` disagrees with the URDF's foot spheres is an error naming
/// the foot and both radii.
#[test]
fn a_foot_radius_that_disagrees_with_the_urdf_is_an_error() {
    let dir = a1_with_feet("radius", "<sphere radius=\"0.03\" />");
    let e = Robot::from_file(&dir.join("a1_feet.toml")).expect_err("0.02 against 0.03").to_string();
    std::fs::remove_dir_all(&dir).ok();
    assert!(e.contains("FL_foot") && e.contains("foot_radius = 0.02 m") && e.contains("radius 0.03 m"), "{e}");
}

/// Joint friction the URDF declares (Go1's: 0.2 N·m per joint) is compensated by the controller
/// along the desired joint velocity. A1 with 0.2 N·m of Coulomb friction in every joint, declared
/// in its URDF, trots at its Froude speed as A1 without friction does (measured: +8.6 % against
/// +8.3 %); the same friction unknown to the controller (set in the simulator only) slows it
/// by a fifth (−10.7 %; Go1 before the compensation: 0.203 m/s for 0.232).
#[test]
fn joint_friction_from_the_urdf_is_compensated() {
    let dir = std::env::temp_dir().join(format!("rcf-a1-friction-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/a1/a1.urdf")).unwrap();
    let with = urdf.replace("<dynamics damping=\"0\" friction=\"0\" />", "<dynamics damping=\"0\" friction=\"0.2\" />");
    assert_eq!(with.matches("friction=\"0.2\"").count(), 12);
    std::fs::write(dir.join("a1_friction.urdf"), with).unwrap();
    let file = Robot::shipped_text("a1").replace("urdf = \"a1\"", "urdf = \"a1_friction.urdf\"");
    std::fs::write(dir.join("a1_friction.toml"), file).unwrap();
    let known = Robot::from_file(&dir.join("a1_friction.toml"));
    std::fs::remove_dir_all(&dir).ok();
    let (known, plain) = (known.unwrap(), Robot::shipped("a1").unwrap());
    let v = plain.froude_speed(0.35);
    let trot = |r: &Robot, config: rcf_sim::SimConfig| {
        let mut cl = r.on(rcf_sim::Terrain::default(), r.controller_params(), config).unwrap();
        cl.run_and_measure(STAND_UP, STAND_UP).unwrap();
        cl.controller.set_command(Command { walk: true, forward_velocity: v, ..r.command() }).unwrap();
        cl.run_and_measure(STAND_UP + 2.0, STAND_UP + 10.0).unwrap()
    };
    let compensated = trot(&known, known.sim_config());
    let mut unknown_config = plain.sim_config();
    unknown_config.joints.friction = Some(0.2);
    let unknown = trot(&plain, unknown_config);
    let frictionless = trot(&plain, plain.sim_config());
    let error = |m: &WalkMetrics| (m.mean_forward_speed - v) / v;
    let (e0, e_comp, e_unknown) = (error(&frictionless), error(&compensated), error(&unknown));
    eprintln!("A1 at {v:.3} m/s: no friction {e0:+.3}, 0.2 N·m compensated {e_comp:+.3}, unknown {e_unknown:+.3}");
    assert!(!compensated.fell && (e_comp - e0).abs() < 0.03, "{compensated:?}");
    assert!(e_unknown < e0 - 0.10, "no friction {e0:+.3}, unknown {e_unknown:+.3}");
}
