//! The 3D view in a real browser: headless Chromium opens the replay page of a scenario run and
//! the live page of `rcf serve`, and the tests drive them as a person would (slider, keys,
//! buttons). Screenshots are kept in `$CARGO_TARGET_TMPDIR/browser/`.
//!
//! Chromium must be installed (`.ci/install-browser`); without it these tests fail with the fix,
//! unless `RCF_SKIP_BROWSER_TESTS=1` says to skip them (they then print SKIPPED).

#[path = "support/cdp.rs"]
mod cdp;

use cdp::{chromium_or_skip, Browser};
use rcf_lab::scenario::Scenario;
use rcf_lab::view::{write_replay, ReplayRecorder};
use serde_json::Value;
use std::path::PathBuf;

/// One browser test at a time: they share two cores with the rest of the suite.
static ONE_AT_A_TIME: tokio::sync::Mutex<()> = tokio::sync::Mutex::const_new(());

fn artefacts() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("browser");
    std::fs::create_dir_all(&dir).expect("creating the artefact directory");
    dir
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("expected a number, found {v}"))
}

/// The pixel where the trunk is drawn is not the sky's colour.
fn assert_trunk_drawn(stats: &Value) {
    let px: Vec<f64> = stats["trunkPixel"].as_array().expect("trunkPixel").iter().map(f).collect();
    let sky: Vec<f64> = stats["sky"].as_array().expect("sky").iter().map(f).collect();
    let d: f64 = px.iter().zip(&sky).map(|(a, b)| (a - b).abs()).sum();
    assert!(d > 40.0, "the trunk's pixel {px:?} is the sky's {sky:?}: the robot is not drawn ({stats})");
    assert!(f(&stats["drawCalls"]) >= 10.0 && f(&stats["meshes"]) >= 10.0, "too little drawn: {stats}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn replay_page_draws_the_robot_where_the_log_says() {
    let Some(chromium) = chromium_or_skip("replay_page_draws_the_robot_where_the_log_says") else { return };
    let _one = ONE_AT_A_TIME.lock().await;
    let dir = artefacts();
    // The scenario run as `rcf run` does it, with its replay.
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/lateral_push_100.toml");
    let mut run = Scenario::from_file(file.as_ref()).expect("scenario").build().expect("build");
    let mut replay = ReplayRecorder::new(&run.closed_loop, run.duration()).expect("recorder");
    while !run.finished() {
        run.step().expect("step");
        replay.record_if_due(&run.closed_loop).expect("record");
    }
    let samples = replay.samples();
    let html = dir.join("lateral_push_100.html");
    write_replay(&html, &replay.finish(run.name())).expect("writing the replay");
    let size = std::fs::metadata(&html).expect("replay file").len();
    assert!(size < 4_000_000, "a 9 s replay should take a few MB at most, found {size} bytes");

    let mut b = Browser::launch(&chromium, &dir).await;
    b.navigate(&format!("file://{}", html.display())).await;
    b.wait_for("window.rcf && window.rcf.ready", 30.0).await;
    assert_eq!(f(&b.eval("rcf.samples").await) as usize, samples);

    // At t = 0 and after the push (t = 6.5 s) the trunk is drawn at the log's position.
    let (time, x, y) = {
        let log = run.log();
        (log.column("time").unwrap(), log.column("base_x").unwrap(), log.column("base_y").unwrap())
    };
    let mut seen = Vec::new();
    for t in [0.0, 6.5] {
        let i = (t / rcf_lab::view::replay::REPLAY_INTERVAL).round() as usize;
        b.eval(&format!(
            "(() => {{ const s = document.getElementById('slider'); s.value = '{i}'; \
             s.dispatchEvent(new Event('input')); }})()"
        ))
        .await;
        let stats = b.eval("rcf.stats()").await;
        assert_trunk_drawn(&stats);
        let k = time.iter().position(|&lt| (lt - t).abs() < 1e-6).expect("a log row at t");
        let trunk: Vec<f64> = stats["trunk"].as_array().unwrap().iter().map(f).collect();
        assert!(
            (trunk[0] - x[k]).abs() < 1e-4 && (trunk[1] - y[k]).abs() < 1e-4,
            "at t = {t}: drawn at {trunk:?}, log says ({}, {})",
            x[k],
            y[k]
        );
        seen.push(trunk);
        if t > 0.0 {
            let png = b.screenshot(&dir.join("replay.png")).await;
            assert!(png > 20_000, "the screenshot is too small to show anything ({png} bytes)");
        }
    }
    assert!((seen[0][1] - seen[1][1]).abs() > 0.01, "the slider did not move the robot: {seen:?}");

    // A real key press steps the replay by one sample.
    let before = f(&b.eval("rcf.current()").await);
    b.press("ArrowRight", "ArrowRight").await;
    assert_eq!(f(&b.eval("rcf.current()").await), before + 1.0);
    let errors = b.errors();
    assert!(errors.is_empty(), "console errors: {errors:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn live_page_drives_pushes_and_refuses_bad_messages() {
    let Some(chromium) = chromium_or_skip("live_page_drives_pushes_and_refuses_bad_messages") else { return };
    let _one = ONE_AT_A_TIME.lock().await;
    let dir = artefacts();
    let server = rcf_lab::serve::start("127.0.0.1:0".parse().unwrap()).await.expect("starting the server");
    let mut b = Browser::launch(&chromium, &dir).await;
    b.navigate(&format!("http://{}/", server.addr)).await;
    b.wait_for("window.rcf && rcf.connected && rcf.view && rcf.samples > 5", 30.0).await;
    assert_trunk_drawn(&b.eval("rcf.stats()").await);
    // Standing up takes 1.5 s of simulated (= wall) time.
    b.wait_for("rcf.last[rcf.layout.status] === 1", 20.0).await;

    // Four presses of W: 0.2 m/s forward, commanded by the controller and then measured.
    for _ in 0..4 {
        b.press("w", "KeyW").await;
    }
    b.wait_for("Math.abs(rcf.last[rcf.layout.command] - 0.2) < 1e-6", 5.0).await;
    b.wait_for(
        "(() => { const L = rcf.layout, f = rcf.last, yaw = f[L.rpy + 2]; \
         return Math.cos(yaw) * f[L.velocity] + Math.sin(yaw) * f[L.velocity + 1] > 0.1; })()",
        15.0,
    )
    .await;

    // The push button: the server logs the push, the sample carries its force, the trunk moves left.
    b.click("push-left").await;
    let moved = b
        .eval(
            "new Promise((done) => { let force = 0, vy = 0; const t0 = performance.now(); \
             const h = setInterval(() => { const L = rcf.layout, f = rcf.last, yaw = f[L.rpy + 2]; \
             force = Math.max(force, f[L.push_force + 1] * Math.cos(yaw) - f[L.push_force] * Math.sin(yaw)); \
             vy = Math.max(vy, -Math.sin(yaw) * f[L.velocity] + Math.cos(yaw) * f[L.velocity + 1]); \
             if (performance.now() - t0 > 1500) { clearInterval(h); done({ force, vy }); } }, 20); })",
        )
        .await;
    assert!(f(&moved["force"]) > 100.0, "no push force in the samples: {moved}");
    assert!(f(&moved["vy"]) > 0.05, "the trunk did not move left: {moved}");
    b.wait_for("rcf.settings.pushes === 1", 5.0).await;
    let acked = b.eval("rcf.replies.some((r) => r.type === 'ack' && /^push 1 Lateral 150 N/.test(r.message))").await;
    assert_eq!(acked, Value::Bool(true), "no ack for the push");
    b.screenshot(&dir.join("live.png")).await;

    // Malformed messages: an error reply each, and nothing changes.
    let before = b.eval("JSON.stringify(rcf.settings)").await;
    let n = f(&b.eval("rcf.replies.filter((r) => r.type === 'error').length").await);
    for bad in [
        "not json",
        r#"{"type":"drive","vx":"fast","vy":0,"yaw_rate":0}"#,
        r#"{"type":"push","kind":"lateral","magnitude":1e9,"duration":1}"#,
        r#"{"type":"launch"}"#,
    ] {
        b.eval(&format!("rcf.send({})", serde_json::to_string(bad).unwrap())).await;
    }
    b.wait_for(&format!("rcf.replies.filter((r) => r.type === 'error').length === {}", n + 4.0), 5.0).await;
    assert_eq!(b.eval("JSON.stringify(rcf.settings)").await, before, "a bad message changed the settings");
    let errors = b.errors();
    assert!(errors.is_empty(), "console errors: {errors:?}");
    drop(b);
    drop(server);
}
