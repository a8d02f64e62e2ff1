//! Property tests of the URDF loader (issue #16): for any text — random bytes, or the embedded
//! HyQ URDF cut, duplicated, re-nested or with numbers replaced — loading gives a model or a
//! one-line error, never a panic, an abort or a hang.
//!
//! CI runs a bounded number of cases (64 per property); a longer campaign:
//! `PROPTEST_CASES=20000 cargo test --release -p rcf-dynamics --test fuzz_urdf`.

use proptest::prelude::*;
use rcf_dynamics::{model_from_urdf_str, RootJoint};

const HYQ: &str = include_str!("../../../models/hyq/hyq.urdf");

/// 64 cases unless `PROPTEST_CASES` asks for more.
fn config() -> ProptestConfig {
    let mut c = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = 64;
    }
    c
}

/// Loads `text` both ways; an error must be one line.
fn load_is_total(text: &str) -> Result<(), TestCaseError> {
    let t0 = std::time::Instant::now();
    for root in [RootJoint::FreeFlyer, RootJoint::Fixed] {
        if let Err(e) = model_from_urdf_str(text, root) {
            let m = e.to_string();
            prop_assert!(!m.is_empty() && !m.contains('\n'), "{m:?}");
        }
    }
    prop_assert!(t0.elapsed().as_secs_f64() < 20.0);
    Ok(())
}

/// A char boundary at or before byte `i` of `s`.
fn floor(s: &str, i: usize) -> usize {
    let mut i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// An edit of the HyQ URDF.
#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Insert(usize, String),
    Number(usize, String),
}

fn edit() -> impl Strategy<Value = Edit> {
    let n = HYQ.len();
    let number = prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-1e308".to_string()),
        Just("1e309".to_string()),
        Just("-0".to_string()),
        Just("".to_string()),
        any::<f64>().prop_map(|x| x.to_string()),
    ];
    let markup = prop_oneof![
        Just("<".to_string()),
        Just("<link name=\"x\"/>".to_string()),
        Just("<joint name=\"j\" type=\"revolute\"><parent link=\"x\"/><child link=\"trunk\"/></joint>".to_string()),
        (1usize..200).prop_map(|k| "<a>".repeat(k)),
        (1usize..200).prop_map(|k| "</a>".repeat(k)),
        "[ -~]{0,40}",
    ];
    prop_oneof![
        (0..n, 0usize..2000).prop_map(|(a, l)| Edit::Delete(a, l)),
        (0..n, 0usize..2000).prop_map(|(a, l)| Edit::Duplicate(a, l)),
        (0..n, markup).prop_map(|(a, s)| Edit::Insert(a, s)),
        (0..n, number).prop_map(|(a, s)| Edit::Number(a, s)),
    ]
}

fn apply(text: &str, e: &Edit) -> String {
    let mut s = text.to_string();
    match e {
        Edit::Delete(a, l) => {
            let (a, b) = (floor(&s, *a), floor(&s, a + l));
            s.replace_range(a..b, "");
        }
        Edit::Duplicate(a, l) => {
            let (a, b) = (floor(&s, *a), floor(&s, a + l));
            let piece = s[a..b].to_string();
            s.insert_str(b, &piece);
        }
        Edit::Insert(a, t) => {
            let a = floor(&s, *a);
            s.insert_str(a, t);
        }
        Edit::Number(a, t) => {
            // Replace the next quoted value after `a`.
            let a = floor(&s, *a);
            if let Some(q) = s[a..].find('"') {
                let start = a + q + 1;
                if let Some(len) = s[start..].find('"') {
                    s.replace_range(start..start + len, t);
                }
            }
        }
    }
    s
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_text_loads_or_is_a_one_line_error(text in "\\PC{0,400}") {
        load_is_total(&text)?;
    }

    #[test]
    fn edited_hyq_urdf_loads_or_is_a_one_line_error(edits in prop::collection::vec(edit(), 1..4)) {
        let text = edits.iter().fold(HYQ.to_string(), |t, e| apply(&t, e));
        load_is_total(&text)?;
    }
}
