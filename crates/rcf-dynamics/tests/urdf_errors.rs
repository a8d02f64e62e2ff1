//! Bad input gives a typed error that names the element, never a panic; good input loads with
//! the expected structure. Covers the URDF loader, the model builder's validation, and the
//! algorithms' argument checks.

use nalgebra::{DMatrix, Vector3};
use rcf_dynamics::*;

// ---------------------------------------------------------------------------------------------
// URDF snippets.

fn link(name: &str) -> String {
    link_with(name, "1", "0.1")
}

fn link_with(name: &str, mass: &str, ixx: &str) -> String {
    format!(
        r#"  <link name="{name}">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
"#
    )
}

fn joint(name: &str, jtype: &str, parent: &str, child: &str) -> String {
    joint_with(name, jtype, parent, child, r#"<origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>"#, "-1", "1")
}

fn joint_with(name: &str, jtype: &str, parent: &str, child: &str, extra: &str, lower: &str, upper: &str) -> String {
    format!(
        r#"  <joint name="{name}" type="{jtype}">
    <parent link="{parent}"/>
    <child link="{child}"/>
    {extra}
    <limit lower="{lower}" upper="{upper}" effort="10" velocity="5"/>
  </joint>
"#
    )
}

fn robot(body: &[String]) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"test\">\n{}</robot>\n", body.concat())
}

/// A valid two-link robot, to be broken one piece at a time.
fn two_links(j: String) -> String {
    robot(&[link("a"), link("b"), j])
}

fn load(text: &str) -> Result<Model> {
    model_from_urdf_str(text, RootJoint::FreeFlyer)
}

fn err(text: &str) -> DynamicsError {
    match load(text) {
        Ok(m) => panic!("expected an error, got a model with {} joints", m.njoints()),
        Err(e) => {
            // Every error prints as one line that says what went wrong.
            let msg = e.to_string();
            assert!(!msg.is_empty() && !msg.contains('\n'), "message: {msg:?}");
            e
        }
    }
}

fn line_of(text: &str, needle: &str) -> u32 {
    text.lines().position(|l| l.contains(needle)).expect("needle in text") as u32 + 1
}

#[test]
fn the_valid_base_case_loads() {
    // The fixtures below differ from this by one defect each.
    let m = load(&two_links(joint("j", "revolute", "a", "b"))).unwrap();
    assert_eq!((m.nq, m.nv, m.njoints()), (8, 7, 2));
}

// ---------------------------------------------------------------------------------------------
// The loader's errors.

#[test]
fn malformed_xml_is_a_parse_error_with_a_location() {
    let text = "<?xml version=\"1.0\"?>\n<robot name=\"t\">\n  <link name=\"a\">\n</robot>\n";
    match err(text) {
        DynamicsError::UrdfParse { location: Some(loc), message } => {
            assert!(loc.contains("line 4"), "location {loc:?} (message {message:?})");
        }
        e => panic!("wrong variant: {e:?}"),
    }
    // Not XML at all, and XML that is not a robot.
    assert!(matches!(err("this is not xml"), DynamicsError::UrdfParse { location: Some(_), .. }));
}

/// Regression: urdf-rs reads any root element as a robot, so a document whose root was not
/// `<robot>` loaded (as `Empty`, or as a model when it had `<link>` children) instead of being
/// refused; the root-element check only ran after a parser failure (and always said line 1).
#[test]
fn non_robot_root_element_regression() {
    for text in [
        "<?xml version=\"1.0\"?>\n<scene name=\"t\"/>\n".to_string(),
        format!("<?xml version=\"1.0\"?>\n<scene name=\"t\">\n{}</scene>\n", link("a")),
    ] {
        match err(&text) {
            DynamicsError::UrdfParse { message, location } => {
                assert!(message.contains("<scene>") && message.contains("<robot>"), "{message}");
                assert_eq!(location.as_deref(), Some("line 2"));
            }
            e => panic!("wrong variant: {e:?}"),
        }
    }
}

#[test]
fn unknown_joint_type_names_the_joint_and_line() {
    let text = two_links(joint("elbow", "hinge", "a", "b"));
    match err(&text) {
        DynamicsError::UnknownJointType { joint, found, line } => {
            assert_eq!(joint, "elbow");
            assert_eq!(found, "hinge");
            assert_eq!(line, Some(line_of(&text, "<joint name=\"elbow\"")));
        }
        e => panic!("wrong variant: {e:?}"),
    }
}

#[test]
fn joint_without_type_or_parent_is_a_parse_error_naming_it() {
    let text = two_links(joint("elbow", "revolute", "a", "b").replace(" type=\"revolute\"", ""));
    match err(&text) {
        DynamicsError::UrdfParse { message, location } => {
            assert!(message.contains("elbow"), "{message}");
            assert_eq!(location, Some(format!("line {}", line_of(&text, "<joint name=\"elbow\""))));
        }
        e => panic!("wrong variant: {e:?}"),
    }
    let text = two_links(joint("elbow", "revolute", "a", "b").replace("<parent link=\"a\"/>", ""));
    match err(&text) {
        DynamicsError::UrdfParse { message, .. } => {
            assert!(message.contains("elbow") && message.contains("parent"), "{message}")
        }
        e => panic!("wrong variant: {e:?}"),
    }
}

#[test]
fn joint_naming_a_missing_link() {
    match err(&two_links(joint("j", "revolute", "nope", "b"))) {
        DynamicsError::MissingLink { joint, link, role } => {
            assert_eq!((joint.as_str(), link.as_str(), role), ("j", "nope", "parent"))
        }
        e => panic!("wrong variant: {e:?}"),
    }
    match err(&two_links(joint("j", "revolute", "a", "nope"))) {
        DynamicsError::MissingLink { joint, link, role } => {
            assert_eq!((joint.as_str(), link.as_str(), role), ("j", "nope", "child"))
        }
        e => panic!("wrong variant: {e:?}"),
    }
}

#[test]
fn kinematic_loop() {
    // A → B → A: no link without a parent.
    let text = robot(&[link("a"), link("b"), joint("j1", "revolute", "a", "b"), joint("j2", "revolute", "b", "a")]);
    match err(&text) {
        DynamicsError::KinematicLoop { link } => assert!(link == "a" || link == "b", "{link}"),
        e => panic!("wrong variant: {e:?}"),
    }
    // A loop beside a proper root: the root exists, the loop is unreachable from it.
    let text = robot(&[
        link("root"),
        link("a"),
        link("b"),
        joint("j1", "revolute", "a", "b"),
        joint("j2", "revolute", "b", "a"),
    ]);
    match err(&text) {
        DynamicsError::KinematicLoop { link } => assert!(link == "a" || link == "b", "{link}"),
        e => panic!("wrong variant: {e:?}"),
    }
}

#[test]
fn several_roots() {
    match err(&robot(&[link("a"), link("b")])) {
        DynamicsError::MultipleRoots { roots } => assert_eq!(roots, vec!["a".to_string(), "b".to_string()]),
        e => panic!("wrong variant: {e:?}"),
    }
}

#[test]
fn link_with_two_parents() {
    let text = robot(&[
        link("a"),
        link("b"),
        link("c"),
        joint("j1", "revolute", "a", "b"),
        joint("j2", "revolute", "a", "c"),
        joint("j3", "revolute", "b", "c"),
    ]);
    match err(&text) {
        DynamicsError::MultipleParents { link, first, second } => {
            assert_eq!((link.as_str(), first.as_str(), second.as_str()), ("c", "j2", "j3"))
        }
        e => panic!("wrong variant: {e:?}"),
    }
}

#[test]
fn negative_mass() {
    let text = robot(&[link("a"), link_with("b", "-1", "0.1"), joint("j", "revolute", "a", "b")]);
    match err(&text) {
        DynamicsError::NonPositiveMass { link, mass } => {
            assert!(link.contains("'b'"), "{link}");
            assert_eq!(mass, -1.0);
        }
        e => panic!("wrong variant: {e:?}"),
    }
    // A massless leaf body on a movable joint makes M singular: refused at build time.
    let text = robot(&[
        link("a"),
        link_with("b", "0", "0").replace("iyy=\"0.1\"", "iyy=\"0\"").replace("izz=\"0.1\"", "izz=\"0\""),
        joint("j", "revolute", "a", "b"),
    ]);
    match err(&text) {
        DynamicsError::NonPositiveMass { link, .. } => assert!(link.contains("'j'"), "{link}"),
        e => panic!("wrong variant: {e:?}"),
    }
}

#[test]
fn inertia_not_positive_semi_definite() {
    let text = robot(&[link("a"), link_with("b", "1", "-1"), joint("j", "revolute", "a", "b")]);
    match err(&text) {
        DynamicsError::InertiaNotPositiveDefinite { element, eigenvalues, .. } => {
            assert!(element.contains("'b'"), "{element}");
            assert!(eigenvalues.iter().any(|&e| e < 0.0), "{eigenvalues:?}");
        }
        e => panic!("wrong variant: {e:?}"),
    }
    // Triangle-inequality violations are indefinite too when an off-diagonal term dominates.
    let text = robot(&[link("a"), link("b").replace("ixy=\"0\"", "ixy=\"0.5\""), joint("j", "revolute", "a", "b")]);
    assert!(matches!(err(&text), DynamicsError::InertiaNotPositiveDefinite { .. }));
}

#[test]
fn non_finite_numbers() {
    let cases: Vec<(String, &str, &str)> = vec![
        (
            two_links(joint_with(
                "j",
                "revolute",
                "a",
                "b",
                r#"<origin xyz="nan 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>"#,
                "-1",
                "1",
            )),
            "'j'",
            "origin",
        ),
        (
            two_links(joint_with(
                "j",
                "revolute",
                "a",
                "b",
                r#"<origin xyz="0 0 0" rpy="0 inf 0"/><axis xyz="0 0 1"/>"#,
                "-1",
                "1",
            )),
            "'j'",
            "origin",
        ),
        (robot(&[link("a"), link_with("b", "inf", "0.1"), joint("j", "revolute", "a", "b")]), "'b'", "mass"),
        (robot(&[link("a"), link_with("b", "1", "NaN"), joint("j", "revolute", "a", "b")]), "'b'", "inertia"),
        (
            robot(&[
                link("a"),
                link("b").replace("xyz=\"0 0 0.1\"", "xyz=\"0 -inf 0\""),
                joint("j", "revolute", "a", "b"),
            ]),
            "'b'",
            "origin",
        ),
        (two_links(joint_with("j", "revolute", "a", "b", r#"<axis xyz="0 nan 1"/>"#, "-1", "1")), "'j'", "axis"),
        (two_links(joint_with("j", "revolute", "a", "b", "", "nan", "1")), "'j'", "limit lower"),
        (two_links(joint_with("j", "prismatic", "a", "b", "", "-1", "inf")), "'j'", "limit upper"),
    ];
    for (text, element_has, field_is) in cases {
        match err(&text) {
            DynamicsError::NonFinite { element, field, value } => {
                assert!(element.contains(element_has), "{element} should name {element_has}");
                assert_eq!(field, field_is, "for {element}");
                assert!(!value.is_finite());
            }
            e => panic!("wrong variant for {element_has}/{field_is}: {e:?}"),
        }
    }
}

#[test]
fn zero_axis() {
    let text = two_links(joint_with("j", "revolute", "a", "b", r#"<axis xyz="0 0 0"/>"#, "-1", "1"));
    match err(&text) {
        DynamicsError::ZeroAxis { joint, axis } => {
            assert_eq!(joint, "j");
            assert_eq!(axis, [0.0; 3]);
        }
        e => panic!("wrong variant: {e:?}"),
    }
    // A fixed joint's axis means nothing: accepted.
    let text = two_links(joint_with("j", "fixed", "a", "b", r#"<axis xyz="0 0 0"/>"#, "-1", "1"));
    assert!(load(&text).is_ok());
}

#[test]
fn lower_limit_above_upper() {
    match err(&two_links(joint_with("j", "revolute", "a", "b", r#"<axis xyz="0 0 1"/>"#, "1", "-1"))) {
        DynamicsError::InvalidLimits { joint, message } => {
            assert_eq!(joint, "j");
            assert!(message.contains("lower"), "{message}");
        }
        e => panic!("wrong variant: {e:?}"),
    }
    // Negative effort and negative damping are invalid limits too.
    let text = two_links(joint("j", "revolute", "a", "b").replace("effort=\"10\"", "effort=\"-10\""));
    assert!(matches!(err(&text), DynamicsError::InvalidLimits { joint, .. } if joint == "j"));
    let text = two_links(
        joint("j", "revolute", "a", "b").replace("</joint>", "<dynamics damping=\"-1\" friction=\"0\"/></joint>"),
    );
    assert!(matches!(err(&text), DynamicsError::InvalidLimits { joint, .. } if joint == "j"));
    // A continuous joint ignores position limits, whatever they say.
    let text = two_links(joint_with("j", "continuous", "a", "b", r#"<axis xyz="0 0 1"/>"#, "1", "-1"));
    assert!(load(&text).is_ok());
}

#[test]
fn duplicate_names() {
    match err(&robot(&[link("a"), link("a")])) {
        DynamicsError::DuplicateName { kind, name } => assert_eq!((kind, name.as_str()), ("link", "a")),
        e => panic!("wrong variant: {e:?}"),
    }
    let text =
        robot(&[link("a"), link("b"), link("c"), joint("j", "revolute", "a", "b"), joint("j", "revolute", "b", "c")]);
    match err(&text) {
        DynamicsError::DuplicateName { kind, name } => assert_eq!((kind, name.as_str()), ("joint", "j")),
        e => panic!("wrong variant: {e:?}"),
    }
}

#[test]
fn empty_robot() {
    assert_eq!(err("<?xml version=\"1.0\"?>\n<robot name=\"empty\">\n</robot>\n"), DynamicsError::Empty);
    assert_eq!(err("<robot name=\"empty\"/>"), DynamicsError::Empty);
}

#[test]
fn planar_and_floating_joints_are_unsupported() {
    for kind in ["planar", "floating"] {
        match err(&two_links(joint("j", kind, "a", "b"))) {
            DynamicsError::UnsupportedJointType { joint, kind: k } => {
                assert_eq!((joint.as_str(), k.as_str()), ("j", kind))
            }
            e => panic!("wrong variant for {kind}: {e:?}"),
        }
    }
}

#[test]
fn missing_file_is_a_parse_error_naming_the_path() {
    let path = std::path::Path::new("/nonexistent/robot.urdf");
    match model_from_urdf_file(path, RootJoint::Fixed) {
        Err(DynamicsError::UrdfParse { message, .. }) => {
            assert!(message.contains("/nonexistent/robot.urdf"), "{message}")
        }
        other => panic!("wrong result: {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// The builder's own checks (models built in code).

#[test]
fn builder_rejects_bad_trees() {
    let body = Inertia::new(1.0, Vector3::zeros(), nalgebra::Matrix3::identity() * 0.01);
    let rev = JointType::Revolute { axis: Vector3::z() };
    let mut b = ModelBuilder::new("t");
    assert!(matches!(
        b.add_joint("j", Some(3), rev, Se3::identity(), JointLimits::unbounded(), body),
        Err(DynamicsError::BadParent { parent: 3, count: 0, .. })
    ));
    // A free-flyer below another joint.
    let mut b = ModelBuilder::new("t");
    b.add_joint("j0", None, rev, Se3::identity(), JointLimits::unbounded(), body).unwrap();
    b.add_joint("ff", Some(0), JointType::FreeFlyer, Se3::identity(), JointLimits::unbounded(), body).unwrap();
    assert!(matches!(b.build(), Err(DynamicsError::FreeFlyerNotRoot { joint }) if joint == "ff"));
    // A non-finite placement.
    let mut b = ModelBuilder::new("t");
    let bad = Se3::from_translation(Vector3::new(0.0, f64::NAN, 0.0));
    b.add_joint("j0", None, rev, bad, JointLimits::unbounded(), body).unwrap();
    assert!(matches!(b.build(), Err(DynamicsError::NonFinite { element, .. }) if element.contains("j0")));
    // Joints not in depth-first order (a subtree split by a sibling): an error, not a panic.
    let mut b = ModelBuilder::new("t");
    b.add_joint("j0", None, rev, Se3::identity(), JointLimits::unbounded(), body).unwrap();
    b.add_joint("j1", None, rev, Se3::identity(), JointLimits::unbounded(), body).unwrap();
    b.add_joint("j2", Some(0), rev, Se3::identity(), JointLimits::unbounded(), body).unwrap();
    assert!(matches!(b.build(), Err(DynamicsError::BadParent { .. })));
    // Duplicate joint names.
    let mut b = ModelBuilder::new("t");
    b.add_joint("j", None, rev, Se3::identity(), JointLimits::unbounded(), body).unwrap();
    b.add_joint("j", Some(0), rev, Se3::identity(), JointLimits::unbounded(), body).unwrap();
    assert!(matches!(b.build(), Err(DynamicsError::DuplicateName { kind: "joint", .. })));
    // An operational frame with a taken name.
    let mut m = hyq::model();
    assert!(matches!(
        m.add_frame("lf_foot", Some(1), Se3::identity()),
        Err(DynamicsError::DuplicateName { kind: "frame", .. })
    ));
    assert!(matches!(m.add_frame("new", Some(99), Se3::identity()), Err(DynamicsError::BadParent { .. })));
    assert!(m.add_frame("new", Some(1), Se3::identity()).is_ok());
}

// ---------------------------------------------------------------------------------------------
// Argument checks of the algorithms.

fn size_mismatch<T: std::fmt::Debug>(r: Result<T>, what_has: &str, expected: usize, found: usize) {
    match r {
        Err(DynamicsError::SizeMismatch { what, expected: e, found: f }) => {
            assert!(what.contains(what_has), "'{what}' should mention '{what_has}'");
            assert_eq!((e, f), (expected, found), "for {what}");
        }
        other => panic!("expected SizeMismatch for {what_has}, got {other:?}"),
    }
}

#[test]
fn wrong_sizes_are_size_mismatch_errors() {
    let m = hyq::model();
    let mut d = Data::new(&m);
    let q = hyq::standing(&m);
    let (nq, nv) = (m.nq, m.nv);
    let v = vec![0.0; nv];
    let short_q = vec![0.0; nq - 1];
    let long_v = vec![0.0; nv + 1];
    size_mismatch(forward_kinematics(&m, &mut d, &short_q), "q", nq, nq - 1);
    size_mismatch(forward_kinematics_vel(&m, &mut d, &q, &long_v), "v", nv, nv + 1);
    size_mismatch(forward_kinematics_acc(&m, &mut d, &q, &v, &long_v), "a", nv, nv + 1);
    size_mismatch(rnea(&m, &mut d, &short_q, &v, &v), "q", nq, nq - 1);
    size_mismatch(rnea(&m, &mut d, &q, &long_v, &v), "v", nv, nv + 1);
    size_mismatch(rnea(&m, &mut d, &q, &v, &long_v), "a", nv, nv + 1);
    size_mismatch(nonlinear_effects(&m, &mut d, &q, &long_v), "v", nv, nv + 1);
    size_mismatch(generalized_gravity(&m, &mut d, &short_q), "q", nq, nq - 1);
    size_mismatch(crba(&m, &mut d, &short_q), "q", nq, nq - 1);
    size_mismatch(aba(&m, &mut d, &q, &v, &long_v, None), "tau", nv, nv + 1);
    size_mismatch(aba(&m, &mut d, &q, &long_v, &v, None), "v", nv, nv + 1);
    let fext = vec![Force::zero(); m.njoints() - 1];
    size_mismatch(aba(&m, &mut d, &q, &v, &v, Some(&fext)), "fext", m.njoints(), m.njoints() - 1);
    size_mismatch(compute_joint_jacobians(&m, &mut d, &short_q), "q", nq, nq - 1);
    size_mismatch(center_of_mass(&m, &mut d, &short_q), "q", nq, nq - 1);
    size_mismatch(jacobian_center_of_mass(&m, &mut d, &short_q), "q", nq, nq - 1);
    compute_joint_jacobians(&m, &mut d, &q).unwrap();
    let foot = m.frame_id("lf_foot").unwrap();
    let mut j = DMatrix::zeros(6, nv - 1);
    size_mismatch(frame_jacobian(&m, &d, foot, ReferenceFrame::Local, &mut j), "columns", nv, nv - 1);
    let mut j = DMatrix::zeros(3, nv);
    size_mismatch(frame_jacobian(&m, &d, foot, ReferenceFrame::Local, &mut j), "rows", 6, 3);
    let mut q_out = vec![0.0; nq + 2];
    size_mismatch(integrate(&m, &q, &v, &mut q_out), "q_out", nq, nq + 2);
    let mut q_out = vec![0.0; nq];
    size_mismatch(integrate(&m, &q, &long_v, &mut q_out), "v", nv, nv + 1);
    let mut v_out = vec![0.0; nv - 1];
    size_mismatch(difference(&m, &q, &q, &mut v_out), "v_out", nv, nv - 1);
    size_mismatch(check_configuration(&m, &short_q), "q", nq, nq - 1);
    // A non-unit quaternion and a NaN are reported by check_configuration.
    let mut bad = q.clone();
    bad[6] = 2.0;
    assert!(matches!(check_configuration(&m, &bad), Err(DynamicsError::NonFinite { .. })));
    bad[6] = f64::NAN;
    assert!(
        matches!(check_configuration(&m, &bad), Err(DynamicsError::NonFinite { element, .. }) if element == "q[6]")
    );
}

#[test]
fn unknown_names() {
    let m = hyq::model();
    assert_eq!(m.frame_id("lf_toe"), Err(DynamicsError::UnknownName { kind: "frame", name: "lf_toe".into() }));
    assert_eq!(m.joint_id("lf_knee"), Err(DynamicsError::UnknownName { kind: "joint", name: "lf_knee".into() }));
    assert!(matches!(hyq::pose(&m, "sitting"), Err(DynamicsError::UnknownName { kind: "pose", .. })));
}

// ---------------------------------------------------------------------------------------------
// Good input.

#[test]
fn fixed_base_two_link_arm() {
    let text = robot(&[
        link("base"),
        link("upper"),
        link("lower"),
        link_with("tool", "0.1", "0.001")
            .replace("iyy=\"0.1\"", "iyy=\"0.001\"")
            .replace("izz=\"0.1\"", "izz=\"0.001\""),
        joint("shoulder", "revolute", "base", "upper"),
        joint_with(
            "elbow",
            "revolute",
            "upper",
            "lower",
            r#"<origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>"#,
            "-2",
            "2",
        ),
        joint_with("tool_joint", "fixed", "lower", "tool", r#"<origin xyz="0.4 0 0" rpy="0 0 0"/>"#, "0", "0"),
    ]);
    let m = model_from_urdf_str(&text, RootJoint::Fixed).unwrap();
    assert!(!m.has_floating_base());
    assert_eq!((m.nq, m.nv, m.njoints()), (2, 2, 2));
    assert_eq!(m.joints[0].name, "shoulder");
    assert_eq!(m.joints[0].parent, None);
    assert_eq!(m.joints[1].parent, Some(0));
    assert_eq!(m.joints[1].jtype, JointType::Revolute { axis: Vector3::y() });
    assert_eq!((m.joints[1].limits.lower, m.joints[1].limits.upper), (-2.0, 2.0));
    // Every link and joint is a frame; the base link is welded to the world, and its mass too.
    for name in ["base", "upper", "lower", "tool", "shoulder", "elbow", "tool_joint"] {
        m.frame_id(name).unwrap_or_else(|_| panic!("no frame {name}"));
    }
    assert_eq!(m.frames[m.frame_id("base").unwrap()].parent, None);
    assert_eq!(m.frames[m.frame_id("tool").unwrap()].parent, Some(1));
    assert!((m.total_mass() - 3.1).abs() < 1e-12);
    assert!((m.world_inertia.mass - 1.0).abs() < 1e-12);
    // The tool is 0.4 m beyond the elbow, which is 0.5 m from the shoulder, which is 0.2 m up.
    let mut d = Data::new(&m);
    forward_kinematics(&m, &mut d, &[0.0, 0.0]).unwrap();
    let tool = frame_position(&m, &d, m.frame_id("tool").unwrap()).unwrap();
    assert!((tool - Vector3::new(0.9, 0.0, 0.2)).amax() < 1e-12, "{tool}");
}

#[test]
fn continuous_and_prismatic_joints() {
    let text = robot(&[
        link("base"),
        link("wheel"),
        link("slider"),
        joint_with("spin", "continuous", "base", "wheel", r#"<axis xyz="0 2 0"/>"#, "0", "0"),
        joint_with("slide", "prismatic", "base", "slider", r#"<axis xyz="1 0 1"/>"#, "-0.1", "0.3"),
    ]);
    let m = model_from_urdf_str(&text, RootJoint::FreeFlyer).unwrap();
    assert!(m.has_floating_base());
    assert_eq!((m.nq, m.nv, m.njoints()), (9, 8, 3));
    let spin = &m.joints[m.joint_id("spin").unwrap()];
    assert_eq!(spin.jtype, JointType::Revolute { axis: Vector3::y() }, "axis normalised");
    assert_eq!((spin.limits.lower, spin.limits.upper), (f64::NEG_INFINITY, f64::INFINITY));
    let slide = &m.joints[m.joint_id("slide").unwrap()];
    match slide.jtype {
        JointType::Prismatic { axis } => assert!((axis - Vector3::new(1.0, 0.0, 1.0).normalize()).amax() < 1e-15),
        other => panic!("slide is {other:?}"),
    }
    assert_eq!((slide.limits.lower, slide.limits.upper), (-0.1, 0.3));
    assert_eq!((spin.idx_q, spin.idx_v, slide.idx_q, slide.idx_v), (7, 6, 8, 7));
    for name in ["base", "wheel", "slider", "spin", "slide"] {
        m.frame_id(name).unwrap();
    }
}

#[test]
fn embedded_hyq() {
    let m = hyq::model();
    assert_eq!(m.njoints(), 13, "root + 12");
    assert_eq!((m.nq, m.nv), (19, 18));
    assert_eq!(m.joints[0].name, "root_joint");
    assert_eq!(m.joints[0].jtype, JointType::FreeFlyer);
    // Every URDF link and joint is a frame.
    let doc = roxmltree::Document::parse(hyq::HYQ_URDF).unwrap();
    let mut n = 0;
    for node in doc.root_element().children().filter(|c| c.has_tag_name("link") || c.has_tag_name("joint")) {
        let name = node.attribute("name").unwrap();
        m.frame_id(name).unwrap_or_else(|_| panic!("no frame for {} '{name}'", node.tag_name().name()));
        n += 1;
    }
    assert_eq!(n, 37, "19 links (with trunk_imu) and 18 joints in the URDF");
    for foot in hyq::FOOT_FRAMES {
        let f = &m.frames[m.frame_id(foot).unwrap()];
        assert_eq!(f.kind, FrameKind::Link);
        let kfe = m.joint_id(&format!("{}_kfe_joint", &foot[..2])).unwrap();
        assert_eq!(f.parent, Some(kfe), "{foot} rides on its knee's body");
    }
    // Collision geometry: four foot spheres and the trunk box.
    let spheres: Vec<&Collision> = m.collisions.iter().filter(|c| matches!(c.shape, Shape::Sphere { .. })).collect();
    assert_eq!(spheres.len(), 4);
    for c in &spheres {
        assert_eq!(c.shape, Shape::Sphere { radius: hyq::FOOT_RADIUS });
        assert_eq!(hyq::FOOT_RADIUS, 0.02175);
        assert!(hyq::FOOT_FRAMES.contains(&c.link.as_str()), "sphere on {}", c.link);
    }
    let boxes: Vec<&Collision> = m.collisions.iter().filter(|c| matches!(c.shape, Shape::Box { .. })).collect();
    assert_eq!(boxes.len(), 1);
    assert_eq!(boxes[0].link, "trunk");
    assert_eq!(boxes[0].parent, Some(0));
    assert_eq!(boxes[0].shape, Shape::Box { size: Vector3::new(1.0, 0.34, 0.18) });
    // Leg joints: damping, limits.
    for j in &m.joints[1..] {
        assert!(matches!(j.jtype, JointType::Revolute { .. }), "{}", j.name);
        assert_eq!(j.damping, 0.1, "{}", j.name);
        assert_eq!(j.friction, 0.0, "{}", j.name);
        assert_eq!(j.limits.effort, 150.0, "{}", j.name);
        assert_eq!(j.limits.velocity, 12.0, "{}", j.name);
        assert!(j.limits.lower < j.limits.upper, "{}", j.name);
    }
    let kfe = &m.joints[m.joint_id("lf_kfe_joint").unwrap()];
    assert_eq!(kfe.limits.lower, -2.44346095279);
    assert_eq!(kfe.limits.upper, -0.349065850399);
    assert_eq!(kfe.limits.effort, 150.0);
    // Paper leg order: LF, RF, LH, RH, each HAA, HFE, KFE.
    let names: Vec<&str> = m.joints[1..].iter().map(|j| j.name.as_str()).collect();
    let expected: Vec<String> =
        ["lf", "rf", "lh", "rh"].iter().flat_map(|l| ["haa", "hfe", "kfe"].map(|j| format!("{l}_{j}_joint"))).collect();
    assert_eq!(names, expected);
    // Mass: 60.96 kg trunk + 4 × (2.93 + 2.638 + 0.881) kg legs + 0.018 kg IMU + 5 × 1e-6 kg
    // dummies (base link and feet).
    let expected = 60.96 + 4.0 * (2.93 + 2.638 + 0.881) + 0.018 + 5e-6;
    assert!((m.total_mass() - expected).abs() < 1e-9, "{}", m.total_mass());
    m.frame_id("trunk_imu").unwrap();
}
