//! The MuJoCo model (MJCF) of a robot, generated from its rcf-dynamics [`Model`] (the URDF as
//! loaded) and the contact bodies rcf-sim uses: one MuJoCo body per joint with the lumped inertia,
//! the collision primitives (foot spheres, shank cylinders and capsules, the trunk box; meshes are
//! left out, as rcf-sim leaves them out), a torque motor per actuated joint clamped to the URDF
//! effort, and an IMU site on the trunk (framequat, gyro, accelerometer). Only robot–floor contacts
//! exist (no self-collision), as in rcf-sim. The ground is rcf-sim's terrain: a plane, and for a
//! box field its boxes as static box geoms ([`TerrainGeoms`]). Pure text: no MuJoCo needed to
//! generate it.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use rcf_dynamics::{JointType, Model, Shape};
use rcf_sim::Terrain;

/// Appends one formatted line to a `String` (infallible, unlike `writeln!` on `fmt::Write`).
macro_rules! w {
    ($s:expr, $($a:tt)*) => {{
        $s.push_str(&format!($($a)*));
        $s.push('\n');
    }};
}

/// How MuJoCo's contact is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactPreset {
    /// rcf-sim's contact law as MuJoCo parameters: elliptic friction cone, constant impedance
    /// (`solimp` d = 0.5), direct `solref` (−25105, −150.6) — measured on HyQ as 1e5 N/m and
    /// 600 N·s/m per foot, rcf-sim's defaults — and `impratio` 100 (sticking feet). The numbers
    /// are HyQ's: on another robot the stiffness seen per foot differs.
    Matched,
    /// MuJoCo's own defaults (pyramidal cone, `solref` (0.02, 1), `solimp` (0.9, 0.95, 0.001),
    /// `impratio` 1), with rcf-sim's friction coefficient: the feet creep under load.
    MujocoDefault,
}

impl ContactPreset {
    /// The preset of a name as written on the command line (`matched`, `mujoco-default`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "matched" => Some(Self::Matched),
            "mujoco-default" => Some(Self::MujocoDefault),
            _ => None,
        }
    }
}

/// What the generated model needs beyond the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct MjcfOptions {
    /// The contact preset.
    pub contact: ContactPreset,
    /// Time step \[s\] (rcf-sim's default 1 ms).
    pub dt: f64,
    /// Coulomb friction coefficient of the feet on the floor (rcf-sim's default 0.8).
    pub friction: f64,
    /// IMU position in the trunk frame \[m\].
    pub imu_position: Vector3<f64>,
    /// The ground: rcf-sim's flat plane or box field (inclines and height maps are not written).
    pub terrain: Terrain,
}

impl Default for MjcfOptions {
    fn default() -> Self {
        Self {
            contact: ContactPreset::Matched,
            dt: 1e-3,
            friction: 0.8,
            imu_position: Vector3::zeros(),
            terrain: Terrain::default(),
        }
    }
}

/// Why a model cannot be written as MJCF.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MjcfError {
    /// The root joint is not a free-flyer (a fixed-base robot).
    #[error("MJCF: the robot's first joint must be a free-flyer (a floating base), found `{0}`")]
    NoFloatingBase(String),
    /// A free-flyer below the root.
    #[error("MJCF: joint `{0}` is a free-flyer below the root")]
    InnerFreeFlyer(String),
    /// A terrain the generated model does not write.
    #[error("MJCF: the terrain must be flat or a box field, found {0} (not written as MuJoCo geoms)")]
    Terrain(&'static str),
}

/// The name of the IMU site on the trunk.
pub const IMU_SITE: &str = "imu";

/// A robot geom that touches the ground, in MuJoCo's geom order after the ground's (geom
/// `k +` [`TerrainGeoms::count`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactGeom {
    /// The link whose collision shape it is.
    pub link: String,
    /// The joint whose body carries it.
    pub body: usize,
    /// Its centre in the joint frame \[m\].
    pub position: Vector3<f64>,
    /// It is a sphere (a foot).
    pub sphere: bool,
    /// It is a box (the trunk).
    pub is_box: bool,
}

/// A generated model: the MJCF text and its contact geoms.
#[derive(Debug, Clone, PartialEq)]
pub struct Mjcf {
    /// The MJCF document.
    pub xml: String,
    /// The robot's contact geoms, in MuJoCo's order (after the ground's).
    pub geoms: Vec<ContactGeom>,
    /// The ground's geoms.
    pub ground: TerrainGeoms,
}

/// The ground's MuJoCo geoms: the floor plane (geom 0) and the terrain's boxes (geoms
/// `1..count`). MuJoCo numbers the world body's geoms before every other body's, so they come
/// first whatever their place in the document; the robot's geoms follow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TerrainGeoms {
    /// The number of ground geoms.
    pub count: usize,
}

impl TerrainGeoms {
    /// Geom `g` is part of the ground.
    pub fn is_ground(&self, g: usize) -> bool {
        g < self.count
    }

    /// The index into [`Mjcf::geoms`] of the robot geom `g`, or `None` for a ground geom.
    pub fn robot_geom(&self, g: usize) -> Option<usize> {
        g.checked_sub(self.count)
    }
}

/// The MJCF of `model` with `opts`. The MuJoCo body of joint `j` is named as the joint, and body
/// `j + 1` in MuJoCo's order is joint `j` (bodies are written in the model's depth-first joint
/// order); the motors are in the model's joint order; the accelerometer is the only sensor.
pub fn mjcf(model: &Model, opts: &MjcfOptions) -> Result<Mjcf, MjcfError> {
    check_tree(model)?;
    let (base, boxes) = ground(&opts.terrain)?;
    let mut out = Mjcf { xml: String::new(), geoms: Vec::new(), ground: TerrainGeoms { count: 1 + boxes.len() } };
    header(&mut out.xml, model, opts);
    out.xml.push_str("  <worldbody>\n");
    floor(&mut out.xml, base);
    terrain_boxes(&mut out.xml, boxes);
    body(&mut out, model, 0, 2, opts);
    out.xml.push_str("  </worldbody>\n");
    actuators(&mut out.xml, model);
    sensors(&mut out.xml);
    out.xml.push_str("</mujoco>\n");
    Ok(out)
}

/// The root is the only free-flyer, and joints come in depth-first order (a parent before its
/// children), so that writing children in index order keeps MuJoCo's body order the joint order.
fn check_tree(model: &Model) -> Result<(), MjcfError> {
    let root = model.joints.first().ok_or_else(|| MjcfError::NoFloatingBase(String::new()))?;
    if root.jtype != JointType::FreeFlyer {
        return Err(MjcfError::NoFloatingBase(root.name.clone()));
    }
    match model.joints.iter().skip(1).find(|j| j.jtype == JointType::FreeFlyer) {
        Some(j) => Err(MjcfError::InnerFreeFlyer(j.name.clone())),
        None => Ok(()),
    }
}

/// Compiler, simulation options and the contact defaults of the preset.
fn header(s: &mut String, model: &Model, opts: &MjcfOptions) {
    let g = model.gravity;
    let mu = opts.friction;
    w!(s, "<mujoco model=\"{}\">", xml_escape(&model.name));
    s.push_str("  <compiler angle=\"radian\" autolimits=\"true\" boundmass=\"1e-6\" boundinertia=\"1e-10\"/>\n");
    let (cone, impratio, contact) = match opts.contact {
        ContactPreset::Matched => (
            "elliptic",
            100.0,
            format!("friction=\"{mu} 0 0\" solimp=\"0.5 0.5 0.001 0.5 2\" solref=\"-25105 -150.6\""),
        ),
        ContactPreset::MujocoDefault => ("pyramidal", 1.0, format!("friction=\"{mu} 0.005 0.0001\"")),
    };
    w!(
        s,
        "  <option timestep=\"{}\" gravity=\"{} {} {}\" cone=\"{cone}\" impratio=\"{impratio}\"/>",
        opts.dt,
        g.x,
        g.y,
        g.z
    );
    w!(s, "  <default>\n    <geom condim=\"3\" contype=\"1\" conaffinity=\"0\" {contact}/>\n  </default>");
}

/// The floor's height and the boxes on it of a flat terrain or a box field.
fn ground(t: &Terrain) -> Result<(f64, &[rcf_sim::terrain::Aabb]), MjcfError> {
    match t {
        Terrain::Flat { height } => Ok((*height, &[])),
        Terrain::Boxes(b) => Ok((b.base(), b.boxes())),
        Terrain::Incline(_) => Err(MjcfError::Terrain("an incline")),
        Terrain::Heightfield(_) => Err(MjcfError::Terrain("a height map")),
    }
}

/// The floor: the plane z = `height`, colliding with every robot geom and with nothing else.
fn floor(s: &mut String, height: f64) {
    w!(
        s,
        "    <geom name=\"floor\" type=\"plane\" size=\"0 0 1\" pos=\"0 0 {height}\" contype=\"0\" conaffinity=\"1\"/>"
    );
}

/// The terrain's boxes as static geoms of the world body (geoms 1, 2, ...: [`TerrainGeoms`]),
/// colliding like the floor.
fn terrain_boxes(s: &mut String, boxes: &[rcf_sim::terrain::Aabb]) {
    for b in boxes {
        let (c, h) = ((b.min + b.max) / 2.0, (b.max - b.min) / 2.0);
        w!(
            s,
            "    <geom type=\"box\" pos=\"{} {} {}\" size=\"{} {} {}\" contype=\"0\" conaffinity=\"1\"/>",
            c.x,
            c.y,
            c.z,
            h.x,
            h.y,
            h.z
        );
    }
}

/// Joint `j`'s body (its placement, joint, inertia, collision geoms, the IMU on the root) and,
/// recursively, its children.
fn body(out: &mut Mjcf, model: &Model, j: usize, indent: usize, opts: &MjcfOptions) {
    let jt = &model.joints[j];
    let pad = " ".repeat(2 * indent);
    w!(out.xml, "{pad}<body name=\"{}\" {}>", xml_escape(&jt.name), pose_attrs(&jt.placement.rot, &jt.placement.trans));
    match jt.jtype {
        JointType::FreeFlyer => {
            w!(out.xml, "{pad}  <freejoint name=\"{}\"/>", xml_escape(&jt.name));
            let p = opts.imu_position;
            w!(out.xml, "{pad}  <site name=\"{IMU_SITE}\" pos=\"{} {} {}\"/>", p.x, p.y, p.z);
        }
        JointType::Revolute { axis } | JointType::Prismatic { axis } => {
            let kind = if matches!(jt.jtype, JointType::Revolute { .. }) { "hinge" } else { "slide" };
            let l = &jt.limits;
            let range = if l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper {
                format!(" range=\"{} {}\"", l.lower, l.upper)
            } else {
                String::new()
            };
            w!(
                out.xml,
                "{pad}  <joint name=\"{}\" type=\"{kind}\" axis=\"{} {} {}\" damping=\"{}\" frictionloss=\"{}\"{range}/>",
                xml_escape(&jt.name),
                axis.x,
                axis.y,
                axis.z,
                jt.damping,
                jt.friction
            );
        }
    }
    inertial(&mut out.xml, &pad, &jt.inertia);
    for c in model.collisions.iter().filter(|c| c.parent == Some(j)) {
        if let Some(g) = geom_attrs(&c.shape) {
            w!(out.xml, "{pad}  <geom {g} {}/>", pose_attrs(&c.placement.rot, &c.placement.trans));
            let (sphere, is_box) = (matches!(c.shape, Shape::Sphere { .. }), matches!(c.shape, Shape::Box { .. }));
            out.geoms.push(ContactGeom { link: c.link.clone(), body: j, position: c.placement.trans, sphere, is_box });
        }
    }
    for child in (0..model.joints.len()).filter(|&c| model.joints[c].parent == Some(j)) {
        body(out, model, child, indent + 1, opts);
    }
    w!(out.xml, "{pad}</body>");
}

/// `pos` and `quat` (w x y z) attributes of a placement.
fn pose_attrs(rot: &Matrix3<f64>, trans: &Vector3<f64>) -> String {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*rot));
    format!("pos=\"{} {} {}\" quat=\"{} {} {} {}\"", trans.x, trans.y, trans.z, q.w, q.i, q.j, q.k)
}

/// The body's inertia at its centre of mass, in the body axes.
fn inertial(s: &mut String, pad: &str, i: &rcf_dynamics::Inertia) {
    let c = i.com;
    let m = i.inertia_com;
    w!(
        s,
        "{pad}  <inertial pos=\"{} {} {}\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>",
        c.x,
        c.y,
        c.z,
        i.mass,
        m[(0, 0)],
        m[(1, 1)],
        m[(2, 2)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 2)]
    );
}

/// The geom type and size of a collision primitive (MuJoCo half-sizes), or `None` for a mesh.
fn geom_attrs(shape: &Shape) -> Option<String> {
    match shape {
        Shape::Sphere { radius } => Some(format!("type=\"sphere\" size=\"{radius}\"")),
        Shape::Box { size } => {
            Some(format!("type=\"box\" size=\"{} {} {}\"", size.x / 2.0, size.y / 2.0, size.z / 2.0))
        }
        Shape::Cylinder { radius, length } => Some(format!("type=\"cylinder\" size=\"{radius} {}\"", length / 2.0)),
        Shape::Capsule { radius, length } => Some(format!("type=\"capsule\" size=\"{radius} {}\"", length / 2.0)),
        Shape::Mesh { .. } => None,
    }
}

/// A torque motor on every one-DoF joint, in joint order, clamped to ± the URDF effort.
fn actuators(s: &mut String, model: &Model) {
    s.push_str("  <actuator>\n");
    for jt in model.joints.iter().filter(|j| j.jtype != JointType::FreeFlyer) {
        let e = jt.limits.effort;
        let range = if e.is_finite() && e > 0.0 { format!(" forcerange=\"{} {e}\"", -e) } else { String::new() };
        w!(s, "    <motor name=\"{0}\" joint=\"{0}\" gear=\"1\"{range}/>", xml_escape(&jt.name));
    }
    s.push_str("  </actuator>\n");
}

/// The IMU's accelerometer on [`IMU_SITE`] (`sensordata[0..3]`: specific force, trunk axes); its
/// orientation and angular velocity are the trunk's, read from the free joint.
fn sensors(s: &mut String) {
    w!(s, "  <sensor>\n    <accelerometer name=\"imu_acc\" site=\"{IMU_SITE}\"/>\n  </sensor>");
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;").replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hyq_has_a_body_per_joint_a_motor_per_actuated_joint_and_its_contact_geoms() {
        let model = rcf_dynamics::hyq::model();
        let m = mjcf(&model, &MjcfOptions::default()).unwrap();
        let x = &m.xml;
        assert_eq!(m.geoms.iter().filter(|g| g.sphere).count(), 4);
        assert_eq!(x.matches("<body ").count(), model.joints.len());
        assert_eq!(x.matches("<motor ").count(), model.nv - 6);
        assert_eq!(x.matches("type=\"sphere\"").count(), 4, "the four feet");
        assert!(x.contains("type=\"box\""), "the trunk");
        assert!(x.contains("solref=\"-25105 -150.6\"") && x.contains("cone=\"elliptic\""));
        let d = mjcf(&model, &MjcfOptions { contact: ContactPreset::MujocoDefault, ..Default::default() }).unwrap().xml;
        assert!(!d.contains("solref") && d.contains("cone=\"pyramidal\""));
    }

    #[test]
    fn a_box_field_is_written_as_world_geoms_and_other_terrains_are_refused() {
        let model = rcf_dynamics::hyq::model();
        let step = rcf_sim::terrain::Aabb::on_floor(0.75, 4.0, -1.5, 1.5, 0.0, 0.05);
        let terrain = Terrain::boxes(0.0, vec![step]).unwrap();
        let m = mjcf(&model, &MjcfOptions { terrain, ..Default::default() }).unwrap();
        let first_body = m.xml.find("<body ").unwrap();
        let step_geom = m.xml.find("pos=\"2.375 0 0.025\" size=\"1.625 1.5 0.025\"").expect("the step's box");
        assert!(step_geom < first_body, "the world's geoms (MuJoCo numbers them first) come first");
        let g = m.ground;
        assert_eq!(g.count, 2, "the floor and the step");
        assert!(g.is_ground(1) && !g.is_ground(2));
        assert_eq!((g.robot_geom(1), g.robot_geom(2)), (None, Some(0)));
        let incline = Terrain::incline(0.1, 0.0, 0.0).unwrap();
        let e = mjcf(&model, &MjcfOptions { terrain: incline, ..Default::default() }).unwrap_err();
        assert_eq!(e, MjcfError::Terrain("an incline"));
    }

    #[test]
    fn presets_are_named_as_on_the_command_line() {
        assert_eq!(ContactPreset::from_name("matched"), Some(ContactPreset::Matched));
        assert_eq!(ContactPreset::from_name("mujoco-default"), Some(ContactPreset::MujocoDefault));
        assert_eq!(ContactPreset::from_name("soft"), None);
    }
}
