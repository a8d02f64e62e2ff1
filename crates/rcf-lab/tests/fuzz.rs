//! Property tests of the lab's readers and of the CLI (issue #16): generated scenario files,
//! sweep shards and command lines give a result or a clear one-line error within a time bound —
//! never a panic, an abort or a hang.
//!
//! CI runs a bounded number of cases (64 per property, 16 for the CLI); a longer campaign:
//! `PROPTEST_CASES=5000 cargo test --release -p rcf-lab --test fuzz`.

use proptest::prelude::*;
use rcf_lab::scenario::Scenario;
use rcf_lab::sweep::{merge, parse_csv, CSV_COLUMNS};

fn config(default_cases: u32) -> ProptestConfig {
    let mut c = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = default_cases;
    }
    c
}

/// A TOML value of any type, including the numbers that break ranges.
fn value() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        any::<f64>().prop_map(|x| format!("{x:?}")),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e300".to_string()),
        Just("-1e-300".to_string()),
        (-5i64..5000).prop_map(|x| x.to_string()),
        Just("true".to_string()),
        Just("1979-05-27T07:32:00Z".to_string()),
        prop::sample::select(vec!["trot", "walk", "boxes", "rough", "LF_RH", "typical", "dropout", "offset", "lip"])
            .prop_map(|s| format!("\"{s}\"")),
    ];
    leaf.prop_recursive(2, 12, 5, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..5).prop_map(|v| format!("[{}]", v.join(", "))),
            prop::collection::vec((key(), inner), 0..4).prop_map(|kv| {
                let items: Vec<String> = kv.into_iter().map(|(k, v)| format!("{k} = {v}")).collect();
                format!("{{ {} }}", items.join(", "))
            }),
        ]
    })
}

fn key() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "duration",
        "seed",
        "name",
        "kind",
        "height",
        "boxes",
        "x",
        "y",
        "x_min",
        "x_max",
        "coverage",
        "urdf",
        "model",
        "step_frequency_hz",
        "duty_factor",
        "step_height",
        "schedule",
        "at",
        "vx",
        "walk",
        "force",
        "point",
        "torque",
        "at_swing_start",
        "after",
        "push_recovery",
        "kp_stance",
        "noise",
        "noise_scale",
        "encoder_delay",
        "fault",
        "value",
        "interval",
        "upright",
    ])
}

fn section() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "",
        "[robot]",
        "[terrain]",
        "[gait]",
        "[[disturbance]]",
        "[controller]",
        "[sensors]",
        "[log]",
        "[expect]",
        "[[gait]]",
        "[sensors.fault]",
    ])
    .prop_map(str::to_string)
}

fn scenario_text() -> impl Strategy<Value = String> {
    prop::collection::vec((section(), prop::collection::vec((key(), value()), 0..4)), 0..5).prop_map(|sections| {
        let mut s = String::new();
        for (head, kvs) in sections {
            s.push_str(&head);
            s.push('\n');
            for (k, v) in kvs {
                s.push_str(&format!("{k} = {v}\n"));
            }
        }
        s
    })
}

fn grid_line() -> impl Strategy<Value = String> {
    let num = prop_oneof![
        Just("0".to_string()),
        Just("1".to_string()),
        Just("4294967296".to_string()),
        Just("-1".to_string()),
        Just("nan".to_string()),
        Just("1e308".to_string()),
        (0u64..5000).prop_map(|x| x.to_string()),
    ];
    (num.clone(), num.clone(), num.clone(), num.clone(), num).prop_map(|(d, p, lo, hi, tol)| {
        format!("# rcf sweep grid: scenario=trot-in-place-v1 directions={d} phases={p} min_force_N={lo} max_force_N={hi} tolerance_N={tol} push_duration_s=1 push_recovery=off capture_model=lip checks_below=4")
    })
}

fn row() -> impl Strategy<Value = String> {
    let field = prop_oneof![
        Just(String::new()),
        Just("0".to_string()),
        Just("-5".to_string()),
        Just("1e308".to_string()),
        Just("nan".to_string()),
        Just("bracketed".to_string()),
        Just("held_at_max".to_string()),
        Just("fell_at_min".to_string()),
        (0u32..1000).prop_map(|x| x.to_string()),
        any::<f64>().prop_map(|x| x.to_string()),
    ];
    prop::collection::vec(field, 10..14).prop_map(|f| f.join(","))
}

proptest! {
    #![proptest_config(config(64))]

    #[test]
    fn generated_scenarios_parse_build_or_give_a_one_line_error(text in scenario_text()) {
        let t0 = std::time::Instant::now();
        match Scenario::parse(&text, "gen.toml") {
            Ok(s) => {
                if let Err(e) = s.build() {
                    let m = e.to_string();
                    prop_assert!(!m.contains('\n') && m.contains("expected"), "{m}");
                }
            }
            Err(e) => {
                let m = e.to_string();
                prop_assert!(!m.contains('\n') && m.starts_with("gen.toml"), "{m}");
            }
        }
        prop_assert!(t0.elapsed().as_secs_f64() < 20.0);
    }

    #[test]
    fn generated_shards_merge_or_give_an_error(head in grid_line(), rows in prop::collection::vec(row(), 0..6)) {
        let t0 = std::time::Instant::now();
        let text = format!("{head}\n{CSV_COLUMNS}\n{}\n", rows.join("\n"));
        if let Ok(f) = parse_csv("gen.csv", &text) {
            if let Ok((grid, merged)) = merge(&[f]) {
                prop_assert_eq!(merged.len(), grid.cell_count());
            }
        }
        prop_assert!(t0.elapsed().as_secs_f64() < 20.0);
    }
}

fn cli_args() -> impl Strategy<Value = Vec<String>> {
    let v = prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("1e9".to_string()),
        Just("/dev/zero".to_string()),
        Just("/nonexistent".to_string()),
        Just("auto".to_string()),
        Just("3/2".to_string()),
        "[ -~]{0,12}",
    ];
    let cmd = prop::sample::select(vec![
        vec!["walk", "--duration"],
        vec!["walk", "--frequency"],
        vec!["walk", "--duty-factor"],
        vec!["walk", "--vx"],
        vec!["model", "--urdf"],
        vec!["run"],
        vec!["trace", "--every"],
        vec!["sweep", "merge", "--out", "/nonexistent/x"],
        vec!["sweep", "--push-duration"],
        vec!["sweep", "--tolerance"],
        vec!["sweep", "--shard"],
        vec!["bogus"],
    ]);
    (cmd, v).prop_map(|(c, v)| {
        let mut a: Vec<String> = c.iter().map(|s| s.to_string()).collect();
        a.push(v);
        a
    })
}

proptest! {
    #![proptest_config(config(16))]

    #[test]
    fn generated_command_lines_succeed_or_fail_cleanly(args in cli_args()) {
        // `sweep` with a valid value would run a whole sweep: give it a bad force range so that
        // every sweep line is an error, whatever the generated value.
        let mut args = args;
        if args[0] == "sweep" && args[1] != "merge" {
            args.extend(["--min-force".into(), "5".into(), "--max-force".into(), "1".into()]);
        }
        let t0 = std::time::Instant::now();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_rcf")).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        prop_assert!(!err.contains("panicked"), "{args:?}: {err}");
        prop_assert!(out.status.success() || matches!(out.status.code(), Some(1 | 2)), "{args:?}: {:?} {err}", out.status);
        prop_assert!(t0.elapsed().as_secs_f64() < 20.0, "{args:?}");
    }
}
