//! The 3D view without a browser: the scene of HyQ, the replay file (self-contained, compact,
//! and recording does not change a run), and the live simulation's answers to the page.

use rcf_lab::scenario::Scenario;
use rcf_lab::serve::protocol::{PushKind, Reply, Request, Switch};
use rcf_lab::serve::sim::LiveSim;
use rcf_lab::view::{ReplayRecorder, Scene};

fn scenario(name: &str) -> Scenario {
    Scenario::from_file(format!("{}/../../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR")).as_ref()).unwrap()
}

#[test]
fn hyq_scene_has_its_trunk_legs_and_feet() {
    let model = rcf_dynamics::hyq::model();
    let scene = Scene::new("hyq", &model, &rcf_dynamics::hyq::FOOT_FRAMES, &rcf_sim::Terrain::default());
    assert_eq!(scene.bodies.len(), model.njoints());
    assert_eq!(scene.bodies.len(), 13, "the free-flyer and 12 leg joints");
    let kinds = |k: &str| scene.shapes.iter().filter(|s| s.kind == k).count();
    assert_eq!((kinds("box"), kinds("cylinder"), kinds("sphere")), (1, 4, 4), "trunk, shanks, feet");
    assert_eq!(scene.bones.len(), 8, "HAA→HFE and HFE→KFE per leg");
    assert_eq!(scene.feet.len(), 4);
    assert!(scene.shapes.iter().filter(|s| s.kind == "box").all(|s| s.body == scene.base));
    assert_eq!(scene.layout.stride, 1 + 7 * 13 + 3 * 4 + 4 + 3 + 3 + 3 + 3 + 3 + 4 + 4 + 1);
}

#[test]
fn recording_a_replay_changes_nothing_and_the_file_stands_alone() {
    let plain = {
        let mut run = scenario("lateral_push_100").build().unwrap();
        let summary = run.run().unwrap();
        let mut csv = Vec::new();
        run.log().write_csv(&mut csv).unwrap();
        (summary, csv)
    };
    let mut run = scenario("lateral_push_100").build().unwrap();
    let mut replay = ReplayRecorder::new(&run.closed_loop, run.duration()).unwrap();
    while !run.finished() {
        run.step().unwrap();
        replay.record_if_due(&run.closed_loop).unwrap();
    }
    let mut csv = Vec::new();
    run.log().write_csv(&mut csv).unwrap();
    assert_eq!((run.summary(), csv), plain, "recording the replay changed the run");
    assert_eq!(replay.samples(), 9 * 50 + 1, "a sample every 20 ms of 9 s, and t = 0");
    let html = replay.finish("lateral_push_100").html();
    assert!(html.len() < 2_000_000, "9 s take {} bytes", html.len());
    for external in ["<script src", "<link", "import(\"http", "from 'http", "from \"http"] {
        assert!(!html.contains(external), "the page loads something from outside: `{external}`");
    }
    assert!(html.contains("<script type=\"importmap\">") && html.contains("\"three\":\"data:text/javascript;base64,"));
}

fn ack(r: Reply) -> rcf_lab::serve::protocol::Settings {
    match r {
        Reply::Ack { settings, .. } => settings,
        other => panic!("expected an ack, found {other:?}"),
    }
}

#[test]
fn live_simulation_answers_requests_and_refuses_bad_ones() {
    let mut sim = LiveSim::new().unwrap();
    sim.advance_to(2.0).unwrap();
    let s = ack(sim.handle(&Request::Drive { vx: 0.2, vy: 0.0, yaw_rate: 0.1 }));
    assert!(s.walk && s.drive == [0.2, 0.0, 0.1]);
    let s = ack(sim.handle(&Request::Switch { name: Switch::PushRecovery, on: true }));
    assert!(s.push_recovery);
    let s = ack(sim.handle(&Request::Push { kind: PushKind::Lateral, magnitude: 100.0, duration: 0.3 }));
    assert_eq!(s.pushes, 1);
    sim.advance_to(2.5).unwrap();
    // Malformed or out of range: an error, and nothing changed.
    for bad in [
        "{",
        r#"{"type":"drive","vx":0.1}"#,
        r#"{"type":"drive","vx":9,"vy":0,"yaw_rate":0}"#,
        r#"{"type":"push","kind":"lateral","magnitude":100,"duration":0}"#,
        r#"{"type":"push","kind":"sideways","magnitude":100,"duration":1}"#,
        r#"{"type":"gait","name":"gallop"}"#,
        r#"{"type":"reset","now":true}"#,
    ] {
        let e = Request::parse(bad).expect_err(bad);
        assert!(e.starts_with("bad message"), "{bad}: {e}");
    }
    // Well-formed but refused by the controller (a step too long for the legs): nothing changes.
    let before = sim.settings();
    match sim.handle(&Request::Drive { vx: 2.0, vy: 0.0, yaw_rate: 0.0 }) {
        Reply::Error { message } => assert!(message.contains("refused"), "{message}"),
        other => panic!("expected an error, found {other:?}"),
    }
    assert_eq!(sim.settings(), before);
    assert_eq!(Request::parse(r#"{"type":"reset"}"#), Ok(Request::Reset {}));
    let s = ack(sim.handle(&Request::Reset {}));
    assert!(!s.walk && s.push_recovery && s.pushes == 0 && s.drive == [0.0; 3]);
    assert!(sim.time() < 1e-9);
}

#[test]
fn the_live_simulation_runs_any_shipped_robot() {
    for name in ["a1", "anymal_c"] {
        let robot = rcf_lab::robot::Robot::shipped(name).unwrap();
        let mut sim = LiveSim::for_robot(robot).unwrap();
        assert!(sim.scene_name().starts_with(name), "{}", sim.scene_name());
        sim.advance_to(2.0).unwrap();
        let s = ack(sim.handle(&Request::Drive { vx: 0.1, vy: 0.0, yaw_rate: 0.0 }));
        assert!(s.walk);
        // A flipped switch keeps the robot's leg binding (a HyQ-named controller would be refused).
        let s = ack(sim.handle(&Request::Switch { name: Switch::PushRecovery, on: true }));
        assert!(s.push_recovery);
        let s = ack(sim.handle(&Request::Push { kind: PushKind::Lateral, magnitude: 10.0, duration: 0.2 }));
        assert_eq!(s.pushes, 1);
        sim.advance_to(4.0).unwrap();
        assert!(!sim.sample_bytes().unwrap().is_empty());
    }
}
