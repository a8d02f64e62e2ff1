//! URDF loading for any tree robot, through the `urdf-rs` parser.
//!
//! - Joint order: depth-first from the root link, children in the order their joints appear in
//!   the document (for HyQ: LF, RF, LH, RH — the paper's leg order). Pinocchio sorts siblings by
//!   name instead (LF, LH, RF, RH); look joints up by name when comparing.
//! - Fixed joints are merged: the links they carry are lumped into the parent body (inertia
//!   summed, every link kept as a [`Frame`](crate::Frame)).
//! - Every link and every joint is a named frame; collision primitives are kept per body.
//! - Continuous joints are revolute joints without position limits.

use crate::error::{DynamicsError, Result};
use crate::joint::JointType;
use crate::model::{
    check_inertia, Collision, FrameKind, JointId, JointLimits, Model, ModelBuilder, Shape, Triangle, MAX_NV,
};
use crate::spatial::{Inertia, Se3};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;

/// How the URDF's root link is attached to the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RootJoint {
    /// A free-flyer joint named `root_joint` (a legged robot).
    FreeFlyer,
    /// Welded to the world (a manipulator).
    Fixed,
}

/// The largest URDF file [`model_from_urdf_file`] reads \[bytes\] (64 MiB; a 4,000-link chain
/// is about 2.4 MB; a model has at most [`crate::model::MAX_NV`] degrees of freedom).
pub const MAX_URDF_BYTES: u64 = 64 << 20;

/// The deepest element nesting a URDF may have (a URDF is about five levels deep; the parser
/// recurses per level, so an unbounded depth would overflow the stack).
pub const MAX_URDF_DEPTH: usize = 64;

/// Builds a model from URDF text.
pub fn model_from_urdf_str(text: &str, root: RootJoint) -> Result<Model> {
    check_depth(text)?;
    let robot = match urdf_rs::read_from_string(text) {
        Ok(r) => r,
        Err(e) => return Err(diagnose(text, &e.to_string())),
    };
    if let Ok(doc) = roxmltree::Document::parse(text) {
        // urdf-rs reads any root element as a robot: check that it is <robot>.
        if let Some(e) = not_a_robot(&doc) {
            return Err(e);
        }
        missing_limits(&doc)?;
    }
    let model = build(&robot, root)?;
    if model.nv > MAX_NV {
        return Err(DynamicsError::ModelTooLarge { nv: model.nv, max: MAX_NV });
    }
    Ok(model)
}

/// Checks that elements nest at most [`MAX_URDF_DEPTH`] deep, scanning the text without parsing
/// it (comments, processing instructions, CDATA and declarations are skipped; quoted attribute
/// values may contain `>`).
fn check_depth(text: &str) -> Result<()> {
    let b = text.as_bytes();
    let (mut i, mut depth) = (0usize, 0usize);
    let skip_to = |from: usize, end: &str| text[from..].find(end).map_or(b.len(), |k| from + k + end.len());
    while let Some(k) = text[i..].find('<') {
        let s = i + k;
        let rest = &text[s..];
        i = if rest.starts_with("<!--") {
            skip_to(s, "-->")
        } else if rest.starts_with("<![CDATA[") {
            skip_to(s, "]]>")
        } else if rest.starts_with("<?") {
            skip_to(s, "?>")
        } else if rest.starts_with("<!") {
            skip_to(s, ">")
        } else if rest.starts_with("</") {
            depth = depth.saturating_sub(1);
            skip_to(s, ">")
        } else {
            let mut j = s + 1;
            let mut quote = None;
            while j < b.len() {
                match (quote, b[j]) {
                    (None, b'"' | b'\'') => quote = Some(b[j]),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => break,
                    _ => {}
                }
                j += 1;
            }
            if j >= b.len() || b[j - 1] != b'/' {
                depth += 1;
            }
            if depth > MAX_URDF_DEPTH {
                let line = text[..s].bytes().filter(|&c| c == b'\n').count() + 1;
                return Err(DynamicsError::UrdfParse {
                    message: format!("elements nest deeper than {MAX_URDF_DEPTH} levels (a URDF needs about 5)"),
                    location: Some(format!("line {line}")),
                });
            }
            j + 1
        };
        if i >= b.len() {
            break;
        }
    }
    Ok(())
}

/// The URDF specification requires a `<limit>` on revolute and prismatic joints (urdf-rs would
/// otherwise read zero effort and velocity limits).
fn missing_limits(doc: &roxmltree::Document) -> Result<()> {
    let joints = doc.root_element().children().filter(|n| n.has_tag_name("joint"));
    for node in joints {
        let needs = matches!(node.attribute("type"), Some("revolute" | "prismatic"));
        if needs && !node.children().any(|c| c.has_tag_name("limit")) {
            let line = doc.text_pos_at(node.range().start).row;
            return Err(DynamicsError::InvalidLimits {
                joint: node.attribute("name").unwrap_or("<unnamed>").to_string(),
                message: format!(
                    "a {} joint needs a <limit> element (lower, upper, effort, velocity) at line {line}",
                    node.attribute("type").unwrap_or_default()
                ),
            });
        }
    }
    Ok(())
}

/// The error for a document whose root element is not `<robot>`, if it is not.
fn not_a_robot(doc: &roxmltree::Document) -> Option<DynamicsError> {
    let root = doc.root_element();
    (!root.has_tag_name("robot")).then(|| DynamicsError::UrdfParse {
        message: format!("the root element is <{}>, expected <robot>", root.tag_name().name()),
        location: Some(format!("line {}", doc.text_pos_at(root.range().start).row)),
    })
}

/// Builds a model from a URDF file of at most [`MAX_URDF_BYTES`].
pub fn model_from_urdf_file(path: &std::path::Path, root: RootJoint) -> Result<Model> {
    use std::io::Read;
    let cannot = |e: String| DynamicsError::UrdfParse {
        message: format!("cannot read '{}': {e}", path.display()),
        location: None,
    };
    let file = std::fs::File::open(path).map_err(|e| cannot(e.to_string()))?;
    let mut text = String::new();
    file.take(MAX_URDF_BYTES + 1).read_to_string(&mut text).map_err(|e| cannot(e.to_string()))?;
    if text.len() as u64 > MAX_URDF_BYTES {
        return Err(cannot(format!("expected a file of at most {MAX_URDF_BYTES} bytes, found more")));
    }
    model_from_urdf_str(&text, root)
}

/// Turns a parser failure into a precise error: the XML position, or the offending joint.
fn diagnose(text: &str, parser_message: &str) -> DynamicsError {
    let doc = match roxmltree::Document::parse(text) {
        Ok(d) => d,
        Err(e) => {
            return DynamicsError::UrdfParse { message: one_line(&e.to_string()), location: xml_location(text, &e) }
        }
    };
    const KNOWN: [&str; 7] = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical"];
    for node in
        doc.descendants().filter(|n| n.has_tag_name("joint") && n.parent().is_some_and(|p| p.has_tag_name("robot")))
    {
        let name = node.attribute("name").unwrap_or("<unnamed>").to_string();
        let line = doc.text_pos_at(node.range().start).row;
        match node.attribute("type") {
            Some(t) if !KNOWN.contains(&t) => {
                return DynamicsError::UnknownJointType { joint: name, found: t.to_string(), line: Some(line) };
            }
            None => {
                return DynamicsError::UrdfParse {
                    message: format!("joint '{name}' has no type attribute"),
                    location: Some(format!("line {line}")),
                };
            }
            _ => {}
        }
        for role in ["parent", "child"] {
            if !node.children().any(|c| c.has_tag_name(role) && c.attribute("link").is_some()) {
                return DynamicsError::UrdfParse {
                    message: format!("joint '{name}' has no <{role} link=\"...\"/> element"),
                    location: Some(format!("line {line}")),
                };
            }
        }
    }
    if let Some(e) = not_a_robot(&doc) {
        return e;
    }
    DynamicsError::UrdfParse { message: one_line(parser_message), location: None }
}

/// Where an XML error is: its line and column, or for the errors the XML parser gives no position
/// (it reports line 1, column 1) the end of the text, where a truncated file stops.
fn xml_location(text: &str, e: &roxmltree::Error) -> Option<String> {
    use roxmltree::Error as E;
    match e {
        E::NoRootNode if text.trim().is_empty() => Some("line 1 (the text is empty)".to_string()),
        E::UnexpectedEndOfStream | E::UnclosedRootNode => {
            let lines = text.lines().count().max(1);
            Some(format!("line {lines} (the end of the text: it stops before the document is complete)"))
        }
        E::NoRootNode
        | E::DtdDetected
        | E::NodesLimitReached
        | E::AttributesLimitReached
        | E::NamespacesLimitReached => None,
        _ => {
            let p = e.pos();
            Some(format!("line {}, column {}", p.row, p.col))
        }
    }
}

/// `s` on one line: line breaks and other control characters escaped (a parser may quote the
/// offending character).
fn one_line(s: &str) -> String {
    s.chars().flat_map(|c| if c.is_control() { c.escape_default().collect::<Vec<_>>() } else { vec![c] }).collect()
}

fn pose(element: &str, p: &urdf_rs::Pose) -> Result<Se3> {
    for v in p.xyz.0.iter().chain(p.rpy.0.iter()) {
        if !v.is_finite() {
            return Err(DynamicsError::NonFinite { element: element.to_string(), field: "origin", value: *v });
        }
    }
    Ok(Se3::from_xyz_rpy(p.xyz.0, p.rpy.0))
}

fn link_inertia(link: &urdf_rs::Link) -> Result<Inertia> {
    let el = format!("link '{}'", link.name);
    let ine = &link.inertial;
    let i = &ine.inertia;
    let tensor = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
    let frame = pose(&format!("{el} inertial"), &ine.origin)?;
    let inertia = Inertia::new(ine.mass.value, frame.trans, frame.rot * tensor * frame.rot.transpose());
    // The triangle inequality is checked on the lumped bodies (`ModelBuilder::build`).
    check_inertia(&el, &inertia, Triangle::Unchecked)?;
    Ok(inertia)
}

fn shape(link: &str, g: &urdf_rs::Geometry) -> Result<Shape> {
    let pos = |field: &'static str, v: f64| -> Result<f64> {
        if !v.is_finite() || v < 0.0 {
            return Err(DynamicsError::NegativeSize { element: format!("link '{link}' collision"), field, value: v });
        }
        Ok(v)
    };
    Ok(match g {
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: pos("radius", *radius)? },
        urdf_rs::Geometry::Box { size } => {
            Shape::Box { size: Vector3::new(pos("size", size.0[0])?, pos("size", size.0[1])?, pos("size", size.0[2])?) }
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            Shape::Cylinder { radius: pos("radius", *radius)?, length: pos("length", *length)? }
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            Shape::Capsule { radius: pos("radius", *radius)?, length: pos("length", *length)? }
        }
        urdf_rs::Geometry::Mesh { filename, .. } => Shape::Mesh { filename: filename.clone() },
    })
}

/// The model joint a URDF joint becomes: `None` for a fixed joint (a frame only), else its type
/// (axis) and limits (a continuous joint is an unbounded revolute). Checks that the limits are
/// finite and that the type is supported.
fn joint_kind(j: &urdf_rs::Joint) -> Result<Option<(JointType, JointLimits)>> {
    let axis = Vector3::from(j.axis.xyz.0);
    let lim = &j.limit;
    for (field, v) in [
        ("limit lower", lim.lower),
        ("limit upper", lim.upper),
        ("limit velocity", lim.velocity),
        ("limit effort", lim.effort),
    ] {
        if !v.is_finite() {
            return Err(DynamicsError::NonFinite { element: format!("joint '{}'", j.name), field, value: v });
        }
    }
    let limits = JointLimits { lower: lim.lower, upper: lim.upper, velocity: lim.velocity, effort: lim.effort };
    Ok(match j.joint_type {
        urdf_rs::JointType::Fixed => None,
        urdf_rs::JointType::Revolute => Some((JointType::Revolute { axis }, limits)),
        urdf_rs::JointType::Continuous => Some((
            JointType::Revolute { axis },
            JointLimits { lower: f64::NEG_INFINITY, upper: f64::INFINITY, ..limits },
        )),
        urdf_rs::JointType::Prismatic => Some((JointType::Prismatic { axis }, limits)),
        ref other => {
            return Err(DynamicsError::UnsupportedJointType {
                joint: j.name.clone(),
                kind: format!("{other:?}").to_lowercase(),
            })
        }
    })
}

fn build(robot: &urdf_rs::Robot, root: RootJoint) -> Result<Model> {
    if robot.links.is_empty() {
        return Err(DynamicsError::Empty);
    }
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (k, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), k).is_some() {
            return Err(DynamicsError::DuplicateName { kind: "link", name: l.name.clone() });
        }
    }
    let mut seen_joint: HashMap<&str, ()> = HashMap::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (k, j) in robot.joints.iter().enumerate() {
        if seen_joint.insert(j.name.as_str(), ()).is_some() {
            return Err(DynamicsError::DuplicateName { kind: "joint", name: j.name.clone() });
        }
        let p = *link_index.get(j.parent.link.as_str()).ok_or_else(|| DynamicsError::MissingLink {
            joint: j.name.clone(),
            link: j.parent.link.clone(),
            role: "parent",
        })?;
        let c = *link_index.get(j.child.link.as_str()).ok_or_else(|| DynamicsError::MissingLink {
            joint: j.name.clone(),
            link: j.child.link.clone(),
            role: "child",
        })?;
        if let Some(prev) = parent_joint[c] {
            return Err(DynamicsError::MultipleParents {
                link: j.child.link.clone(),
                first: robot.joints[prev].name.clone(),
                second: j.name.clone(),
            });
        }
        parent_joint[c] = Some(k);
        children[p].push(k);
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
    if roots.is_empty() {
        return Err(DynamicsError::KinematicLoop { link: robot.links[0].name.clone() });
    }
    if roots.len() > 1 {
        return Err(DynamicsError::MultipleRoots {
            roots: roots.iter().map(|&l| robot.links[l].name.clone()).collect(),
        });
    }
    // Every link must be reachable from the root; unreachable links sit on a loop.
    let mut reached = vec![false; robot.links.len()];
    let mut stack = vec![roots[0]];
    while let Some(l) = stack.pop() {
        reached[l] = true;
        for &jk in &children[l] {
            stack.push(link_index[robot.joints[jk].child.link.as_str()]);
        }
    }
    if let Some(l) = reached.iter().position(|r| !r) {
        return Err(DynamicsError::KinematicLoop { link: robot.links[l].name.clone() });
    }

    let mut b = ModelBuilder::new(&robot.name);
    let root_link = roots[0];
    let root_ctx: Option<JointId> = match root {
        RootJoint::FreeFlyer => Some(b.add_joint(
            "root_joint",
            None,
            JointType::FreeFlyer,
            Se3::identity(),
            JointLimits::unbounded(),
            Inertia::zero(),
        )?),
        RootJoint::Fixed => None,
    };
    // Depth-first walk over (URDF joint to create, parent body, parent link's placement in it);
    // `None` stands for the root link. A joint is created when it is popped, so every subtree's
    // joints are contiguous.
    let mut stack: Vec<(Option<usize>, Option<JointId>, Se3)> = vec![(None, root_ctx, Se3::identity())];
    while let Some((jk, parent_ctx, parent_x)) = stack.pop() {
        let (l, ctx, x) = match jk {
            None => (root_link, parent_ctx, parent_x),
            Some(jk) => {
                let j = &robot.joints[jk];
                let child = link_index[j.child.link.as_str()];
                let origin = pose(&format!("joint '{}'", j.name), &j.origin)?;
                let placement = parent_x.compose(&origin);
                let new_joint = joint_kind(j)?;
                match new_joint {
                    None => {
                        b.add_frame(&j.name, parent_ctx, placement, FrameKind::Joint);
                        (child, parent_ctx, placement)
                    }
                    Some((jt, limits)) => {
                        let id = b.add_joint(&j.name, parent_ctx, jt, placement, limits, Inertia::zero())?;
                        if let Some(d) = &j.dynamics {
                            b.set_joint_dynamics(id, d.damping, d.friction);
                        }
                        b.add_frame(&j.name, Some(id), Se3::identity(), FrameKind::Joint);
                        (child, Some(id), Se3::identity())
                    }
                }
            }
        };
        let link = &robot.links[l];
        let frame = b.add_frame(&link.name, ctx, x, FrameKind::Link);
        b.add_inertia(ctx, x.act_inertia(&link_inertia(link)?));
        for c in &link.collision {
            let cp = pose(&format!("link '{}' collision", link.name), &c.origin)?;
            b.add_collision(Collision {
                link: link.name.clone(),
                frame,
                parent: ctx,
                placement: x.compose(&cp),
                shape: shape(&link.name, &c.geometry)?,
            });
        }
        // Push children in reverse so that they pop in document order.
        for &ck in children[l].iter().rev() {
            stack.push((Some(ck), ctx, x));
        }
    }
    b.build()
}
