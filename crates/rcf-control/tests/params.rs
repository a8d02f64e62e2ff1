//! `ControllerParams::validate` (issue #16): NaN, infinite, negative or out-of-range gains and
//! parameters are rejected by `Controller::new` with an error naming the field.

use rcf_control::controller::{ControlError, Controller, ControllerParams};

fn rejected(p: ControllerParams) -> String {
    match Controller::new(rcf_dynamics::hyq::model(), p) {
        Ok(_) => panic!("expected an error"),
        Err(e) => {
            assert!(matches!(e, ControlError::Param { .. }), "{e}");
            e.to_string()
        }
    }
}

#[test]
fn the_default_parameters_are_valid() {
    ControllerParams::default().validate().unwrap();
}

#[test]
fn nan_negative_and_infinite_gains_are_rejected_naming_the_field() {
    let d = ControllerParams::default;
    let cases: Vec<(ControllerParams, &str)> = vec![
        (ControllerParams { kp_stance: f64::NAN, ..d() }, "kp_stance"),
        (ControllerParams { kd_swing: -1.0, ..d() }, "kd_swing"),
        (ControllerParams { dt: 0.0, ..d() }, "dt"),
        (ControllerParams { stand_up_time: f64::INFINITY, ..d() }, "stand_up_time"),
        (ControllerParams { velocity_filter_tau: 0.0, ..d() }, "velocity_filter_tau"),
        (
            ControllerParams {
                ground_plane: rcf_control::ground_plane::GroundPlaneParams { pitch_share: 1.5, ..d().ground_plane },
                ..d()
            },
            "ground_plane.pitch_share",
        ),
        (ControllerParams { stance_offset: Some([f64::NAN, 0.0]), ..d() }, "stance_offset"),
        (
            ControllerParams { trunk: rcf_control::trunk::TrunkParams { kp_roll: f64::NAN, ..d().trunk }, ..d() },
            "trunk.kp_roll",
        ),
        (
            ControllerParams {
                push_recovery: rcf_control::push_recovery::PushRecoveryParams { gain: -2.0, ..d().push_recovery },
                ..d()
            },
            "push_recovery.gain",
        ),
        (
            ControllerParams {
                filter: rcf_control::output_filter::FilterParams { k_c: f64::NAN, ..d().filter },
                ..d()
            },
            "filter.k_c",
        ),
        (
            ControllerParams {
                touchdown: rcf_control::touchdown::TouchdownParams { force_threshold: -5.0, ..d().touchdown },
                ..d()
            },
            "touchdown.force_threshold",
        ),
    ];
    for (p, field) in cases {
        let m = rejected(p);
        assert!(m.contains(&format!("parameter {field} =")) && m.contains("expected"), "{field}: {m}");
    }
}
