//! Every change among trot, walk, pace and bound while walking at 0.3 m/s
//! ([`rcf_lab::gait_change`]): no fall, no stop, and the oscillators' lift-off pattern after the
//! change is the new gait's. Run with `--release` (twelve closed-loop runs of 21 s each).
//!
//! The cadence is D_f 0.6, 2.5 Hz: pace and bound stand on one pair of legs between the pairs'
//! stances, and the trunk tips about that pair's line (roll in a pace, pitch in a bound) for the
//! whole single-pair phase; at the paper's 1.6 Hz and D_f 0.55 that phase lasts 0.28 s and a pace
//! or a bound started from standing falls (docs/gaits.md); at 2.5 Hz and D_f 0.6 it lasts 0.16 s.
//!
//! Not asserted: the bound's speed. Since the kinematic adjustment maps stance feet toward the
//! level trunk (`rcf_control::kinematic_adjustment`), the stance pair turns the bound's pitch
//! into horizontal foot forces (a pair's feet exert no moment about their own line), and the
//! bound drifts backward (−0.13 m/s for 0.3 commanded; with the paper's adjustment it made
//! 0.14–0.15 m/s). Every other gait keeps at least 0.1 m/s before, during and after its change.
use rcf_control::cadence::CadenceMode;
use rcf_control::controller::Command;
use rcf_control::cpg::Gait;
use rcf_lab::gait_change::gait_change;

#[test]
fn every_gait_change_at_0_3_m_s_reaches_the_new_pattern_without_a_fall_or_a_stop() {
    let c = Command { forward_velocity: 0.3, duty_factor: 0.6, step_frequency_hz: 2.5, ..Command::default() };
    let gaits = [Gait::Trot, Gait::Walk, Gait::Pace, Gait::Bound];
    let mut failures = Vec::new();
    for a in gaits {
        for b in gaits.into_iter().filter(|&b| b != a) {
            let g = gait_change(a, b, &c).unwrap();
            let slowest = [g.before, g.during, g.after].iter().map(|m| m.mean_forward_speed).fold(f64::MAX, f64::min);
            eprintln!(
                "{a:?} → {b:?}: fell {}, speed {:.2}/{:.2}/{:.2} m/s, lags {:.3} {:.3} {:.3}",
                g.fell(),
                g.before.mean_forward_speed,
                g.during.mean_forward_speed,
                g.after.mean_forward_speed,
                g.lags[0],
                g.lags[1],
                g.lags[2]
            );
            let bounding = a == Gait::Bound || b == Gait::Bound;
            if g.fell() || (!bounding && slowest < 0.1) || g.pattern_error() > 0.02 {
                failures.push(format!("{a:?} → {b:?}: {g:?}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The same twelve changes with the cadence following the speed ([`CadenceMode::FromSpeed`]:
/// each gait's own cadence, `rcf_control::cadence::anchors`, blended from the old gait's into
/// the new one's while the phase pattern moves): no fall, the new pattern reached, and every gait,
/// the bound too, keeps at least half the commanded 0.3 m/s before, during and after the change.
#[test]
fn every_gait_change_with_the_cadence_from_the_speed_keeps_walking() {
    let c = Command { forward_velocity: 0.3, cadence: CadenceMode::FromSpeed, ..Command::default() };
    let gaits = [Gait::Trot, Gait::Walk, Gait::Pace, Gait::Bound];
    let mut failures = Vec::new();
    for a in gaits {
        for b in gaits.into_iter().filter(|&b| b != a) {
            let g = gait_change(a, b, &c).unwrap();
            let speeds = [g.before, g.during, g.after].map(|m| m.mean_forward_speed);
            let tilt = [g.before, g.during, g.after].map(|m| m.max_roll.max(m.max_pitch).to_degrees());
            eprintln!(
                "{a:?} → {b:?}: fell {}, speed {:.2}/{:.2}/{:.2} m/s, max tilt {:.1}/{:.1}/{:.1}°, lags {:.3} {:.3} {:.3}",
                g.fell(),
                speeds[0],
                speeds[1],
                speeds[2],
                tilt[0],
                tilt[1],
                tilt[2],
                g.lags[0],
                g.lags[1],
                g.lags[2]
            );
            if g.fell() || speeds.iter().any(|&v| v < 0.15) || g.pattern_error() > 0.02 {
                failures.push(format!("{a:?} → {b:?}: {g:?}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
