//! Regression tests of issue #16 for the dynamics crate: calls documented as never panicking
//! return errors for a frame out of range or a `Data` of another model, and the URDF loader
//! rejects what it used to accept silently or crash on (deep nesting, unbounded files, revolute
//! joints without limits, impossible inertias), with messages that read right.

use nalgebra::DMatrix;
use rcf_dynamics::*;

fn two_link_urdf(joint_type: &str, limit: &str, inertia: &str) -> String {
    format!(
        r#"<robot name="t">
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="b"><inertial><mass value="1"/>{inertia}</inertial></link>
  <joint name="j" type="{joint_type}"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>{limit}</joint>
</robot>"#
    )
}

const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="10" velocity="5"/>"#;
const INERTIA: &str = r#"<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>"#;

#[test]
fn frame_functions_reject_a_frame_index_out_of_range() {
    let m = hyq::model();
    let mut d = Data::new(&m);
    forward_kinematics(&m, &mut d, &hyq::standing(&m)).unwrap();
    let bad = m.frames.len();
    let want = DynamicsError::FrameOutOfRange { frame: bad, count: m.frames.len() };
    assert_eq!(frame_placement(&m, &d, bad).unwrap_err(), want);
    assert!(frame_position(&m, &d, usize::MAX).unwrap_err().to_string().contains("not a frame"));
    let rf = ReferenceFrame::World;
    assert_eq!(frame_velocity(&m, &d, bad, rf).unwrap_err(), want);
    assert_eq!(frame_acceleration(&m, &d, bad, rf).unwrap_err(), want);
    assert_eq!(frame_classical_acceleration(&m, &d, bad, rf).unwrap_err(), want);
    assert_eq!(frame_jacobian_drift(&m, &d, bad, rf).unwrap_err(), want);
    let mut j = DMatrix::zeros(6, m.nv);
    assert_eq!(frame_jacobian(&m, &d, bad, rf, &mut j).unwrap_err(), want);
}

#[test]
fn algorithms_reject_a_data_made_for_another_model() {
    let m = hyq::model();
    let small = model_from_urdf_str(&two_link_urdf("revolute", LIMIT, INERTIA), RootJoint::Fixed).unwrap();
    let mut d = Data::new(&small);
    let q = hyq::standing(&m);
    let v = vec![0.0; m.nv];
    let is_mismatch =
        |e: DynamicsError| matches!(e, DynamicsError::DataMismatch { .. }) && e.to_string().contains("another model");
    assert!(is_mismatch(forward_kinematics(&m, &mut d, &q).unwrap_err()));
    assert!(is_mismatch(forward_kinematics_vel(&m, &mut d, &q, &v).unwrap_err()));
    assert!(is_mismatch(rnea(&m, &mut d, &q, &v, &v).unwrap_err()));
    assert!(is_mismatch(nonlinear_effects(&m, &mut d, &q, &v).unwrap_err()));
    assert!(is_mismatch(generalized_gravity(&m, &mut d, &q).unwrap_err()));
    assert!(is_mismatch(crba(&m, &mut d, &q).unwrap_err()));
    assert!(is_mismatch(aba(&m, &mut d, &q, &v, &v, None).unwrap_err()));
    assert!(is_mismatch(update_frame_placements(&m, &mut d).unwrap_err()));
    assert!(is_mismatch(frame_placement(&m, &d, 0).unwrap_err()));
}

#[test]
fn a_urdf_nested_100000_deep_is_an_error_not_a_stack_overflow() {
    let n = 100_000;
    let text = format!("<robot name=\"x\">{}{}</robot>", "<a>".repeat(n), "</a>".repeat(n));
    let e = model_from_urdf_str(&text, RootJoint::FreeFlyer).unwrap_err();
    assert!(e.to_string().contains("nest deeper than"), "{e}");
    // Comments, declarations and self-closing tags do not count as nesting.
    let ok = two_link_urdf("revolute", LIMIT, INERTIA).replace("<robot", "<?xml version=\"1.0\"?><!-- a > b --><robot");
    assert!(model_from_urdf_str(&ok, RootJoint::FreeFlyer).is_ok());
}

#[test]
fn an_endless_urdf_file_is_an_error_not_a_hang() {
    let t0 = std::time::Instant::now();
    let e = model_from_urdf_file(std::path::Path::new("/dev/zero"), RootJoint::FreeFlyer).unwrap_err();
    assert!(e.to_string().contains("at most"), "{e}");
    assert!(t0.elapsed().as_secs_f64() < 20.0);
}

#[test]
fn a_revolute_or_prismatic_joint_without_limit_is_an_error() {
    for t in ["revolute", "prismatic"] {
        let e = model_from_urdf_str(&two_link_urdf(t, "", INERTIA), RootJoint::FreeFlyer).unwrap_err();
        assert!(matches!(&e, DynamicsError::InvalidLimits { joint, .. } if joint == "j"), "{e}");
        assert!(e.to_string().contains("<limit>"), "{e}");
    }
    // A continuous joint needs none.
    assert!(model_from_urdf_str(&two_link_urdf("continuous", "", INERTIA), RootJoint::FreeFlyer).is_ok());
}

#[test]
fn an_inertia_breaking_the_triangle_inequality_is_an_error() {
    let bad = r#"<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.1"/>"#;
    let e = model_from_urdf_str(&two_link_urdf("revolute", LIMIT, bad), RootJoint::FreeFlyer).unwrap_err();
    assert!(
        matches!(&e, DynamicsError::InertiaTriangleInequality { element, .. } if element == "body of joint 'j'"),
        "{e}"
    );
    // A thin rod (0, I, I) is the limit case and loads.
    let rod = r#"<inertia ixx="0" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>"#;
    assert!(model_from_urdf_str(&two_link_urdf("revolute", LIMIT, rod), RootJoint::FreeFlyer).is_ok());
}

#[test]
fn a_fixed_link_breaking_the_triangle_inequality_loads_when_its_lumped_body_obeys_it() {
    // As ANYmal C's camera links: a small link whose own numbers break the inequality, welded to
    // a body whose lumped inertia obeys it. The dynamics only see the lumped body.
    let bad = r#"<inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.0007" iyz="0" izz="0.0014"/>"#;
    let urdf = two_link_urdf("fixed", "", bad);
    let m = model_from_urdf_str(&urdf, RootJoint::FreeFlyer).expect("the lumped body obeys the inequality");
    assert!((m.total_mass() - 2.0).abs() < 1e-12);
}

#[test]
fn urdf_messages_name_things_once_and_say_what_is_wrong() {
    let neg = two_link_urdf("revolute", LIMIT, INERTIA).replacen(
        r#"<link name="b"><inertial><mass value="1"/>"#,
        r#"<link name="b"><inertial><mass value="-1"/>"#,
        1,
    );
    let e = model_from_urdf_str(&neg, RootJoint::FreeFlyer).unwrap_err().to_string();
    assert!(e.starts_with("link 'b': mass") && !e.contains("link 'link"), "{e}");
    let sphere = two_link_urdf("revolute", LIMIT, INERTIA).replace(
        "</inertial></link>\n  <joint",
        "</inertial><collision><geometry><sphere radius=\"-0.1\"/></geometry></collision></link>\n  <joint",
    );
    let e = model_from_urdf_str(&sphere, RootJoint::FreeFlyer).unwrap_err().to_string();
    assert!(e.contains("finite and ≥ 0") && e.contains("-0.1"), "{e}");
    let e = model_from_urdf_str(&two_link_urdf("hinge", LIMIT, INERTIA), RootJoint::FreeFlyer).unwrap_err().to_string();
    assert!(e.contains("spherical"), "{e}");
}

/// A URDF cut short, or empty: the XML parser gives these errors no position (it says line 1,
/// column 1); the message points at the end of the text, where the file stops, or says it is empty.
#[test]
fn a_truncated_or_empty_urdf_points_at_where_it_stops() {
    let full = two_link_urdf("revolute", LIMIT, INERTIA);
    let lines = full.lines().count();
    for cut in [full.len() / 2, full.len() - 3, full.find("<link").unwrap()] {
        let e = model_from_urdf_str(&full[..cut], RootJoint::FreeFlyer).unwrap_err().to_string();
        let last = full[..cut].lines().count();
        assert!(e.contains(&format!("line {last} (the end of the text")) && !e.contains("column 1"), "{e}");
        assert!(last <= lines);
    }
    let e = model_from_urdf_str(" \n", RootJoint::FreeFlyer).unwrap_err().to_string();
    assert!(e.contains("empty"), "{e}");
}

/// The builder's calls that name a joint by index do not panic on one the tree does not have:
/// `build` returns an error naming the call, the index and the joint count; frames and
/// collisions on a missing joint or frame, and a non-finite gravity, are errors too.
#[test]
fn model_builder_rejects_joints_and_frames_it_does_not_have() {
    let one_joint = || {
        let mut b = ModelBuilder::new("t");
        let inertia = Inertia::new(1.0, nalgebra::Vector3::zeros(), nalgebra::Matrix3::identity() * 0.1);
        b.add_joint("j", None, JointType::FreeFlyer, Se3::identity(), JointLimits::unbounded(), inertia).unwrap();
        b
    };
    let err = |b: ModelBuilder| b.build().unwrap_err();
    let mut b = one_joint();
    b.set_joint_dynamics(3, 0.1, 0.1);
    let e = err(b);
    assert!(matches!(e, DynamicsError::JointOutOfRange { joint: 3, count: 1, .. }), "{e:?}");
    assert!(e.to_string().contains("set_joint_dynamics") && e.to_string().contains("index 3"), "{e}");
    let mut b = one_joint();
    b.add_inertia(Some(1), Inertia::zero());
    assert!(err(b).to_string().starts_with("add_inertia: joint index 1"));
    let mut b = one_joint();
    b.add_frame("f", Some(5), Se3::identity(), FrameKind::Operational);
    let e = err(b).to_string();
    assert!(e.contains("frame 'f'") && e.contains("index 5"), "{e}");
    let mut b = one_joint();
    let shape = Shape::Sphere { radius: 0.1 };
    b.add_collision(Collision { link: "c".into(), frame: 7, parent: Some(0), placement: Se3::identity(), shape });
    assert!(matches!(err(b), DynamicsError::FrameOutOfRange { frame: 7, count: 0 }));
    let mut b = one_joint();
    b.gravity(nalgebra::Vector3::new(0.0, 0.0, f64::NAN));
    let e = err(b).to_string();
    assert!(e.contains("gravity z") && e.contains("NaN"), "{e}");
    assert!(one_joint().build().is_ok());
}

/// A URDF with more degrees of freedom than a `Data` is sized for (`Data::new` allocates the
/// nv × nv joint-space inertia: a 100 000-joint URDF asked `rcf model` for 80 GB and aborted) is an
/// error of the loader; one at the limit loads.
#[test]
fn a_urdf_beyond_max_nv_is_an_error_not_an_abort() {
    let chain = |n: usize| {
        let link = |i: usize| format!(r#"<link name="l{i}"><inertial><mass value="1"/>{INERTIA}</inertial></link>"#);
        let mut u = String::from("<robot name=\"chain\">") + &link(0);
        for i in 0..n {
            u += &link(i + 1);
            u += &format!(
                r#"<joint name="j{i}" type="continuous"><parent link="l{i}"/><child link="l{}"/><axis xyz="0 0 1"/></joint>"#,
                i + 1
            );
        }
        u + "</robot>"
    };
    let e = model_from_urdf_str(&chain(MAX_NV + 1), RootJoint::Fixed).unwrap_err();
    assert_eq!(e, DynamicsError::ModelTooLarge { nv: MAX_NV + 1, max: MAX_NV });
    assert!(e.to_string().contains("expected at most 4096"), "{e}");
    assert_eq!(model_from_urdf_str(&chain(MAX_NV - 6), RootJoint::FreeFlyer).unwrap().nv, MAX_NV);
}
