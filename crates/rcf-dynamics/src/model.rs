//! `Model`: the immutable description of a kinematic tree, and its builder.
//!
//! Joints are stored in topological order (every parent before its children), depth-first. Each
//! movable joint carries one rigid body: the merged inertia of every link rigidly attached to it
//! (fixed joints are lumped into their parent body, as Pinocchio does). Every link, and every joint,
//! is also a named [`Frame`] fixed on some joint's body (or on the world, for links welded to a
//! fixed root).

use crate::error::{DynamicsError, Result};
use crate::joint::JointType;
use crate::spatial::{Inertia, InertiaOrigin, Se3};
use nalgebra::{SymmetricEigen, Vector3};
use std::collections::HashSet;

/// The most degrees of freedom a model loaded from a URDF may have: a [`crate::Data`] holds the
/// `nv × nv` joint-space inertia, 128 MiB at this size (a 100,000-joint URDF asked for 80 GB and
/// aborted); a quadruped has 18. [`ModelBuilder`] builds larger trees for code that needs no
/// `Data` (e.g. timing the build).
pub const MAX_NV: usize = 4096;

/// Index of a joint in [`Model::joints`].
pub type JointId = usize;
/// Index of a frame in [`Model::frames`].
pub type FrameId = usize;

/// Position, velocity and effort limits of a one-DoF joint (SI units; ±∞ when unbounded).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit \[rad or m\].
    pub lower: f64,
    /// Upper position limit \[rad or m\].
    pub upper: f64,
    /// Velocity limit, magnitude \[rad/s or m/s\].
    pub velocity: f64,
    /// Effort limit, magnitude \[N·m or N\].
    pub effort: f64,
}

impl JointLimits {
    /// No limits at all.
    pub fn unbounded() -> Self {
        Self { lower: f64::NEG_INFINITY, upper: f64::INFINITY, velocity: f64::INFINITY, effort: f64::INFINITY }
    }
}

/// One joint and the body it moves.
#[derive(Debug, Clone)]
pub struct Joint {
    /// Name (the URDF joint name; `root_joint` for an added free-flyer).
    pub name: String,
    /// Joint model.
    pub jtype: JointType,
    /// Parent joint, or `None` when the parent is the world.
    pub parent: Option<JointId>,
    /// `parent_x_joint` at zero displacement (in the world frame for a root joint).
    pub placement: Se3,
    /// First index of this joint in `q`.
    pub idx_q: usize,
    /// First index of this joint in `v`.
    pub idx_v: usize,
    /// Limits (one-DoF joints; unbounded for a free-flyer).
    pub limits: JointLimits,
    /// Viscous damping coefficient \[N·m·s/rad or N·s/m\] (kept from the URDF; the algorithms
    /// here do not apply it, the simulator may).
    pub damping: f64,
    /// Coulomb friction \[N·m or N\] (kept from the URDF).
    pub friction: f64,
    /// Inertia of the body this joint moves, in the joint frame (all lumped links).
    pub inertia: Inertia,
}

impl Joint {
    /// Number of configuration coordinates.
    #[inline]
    pub fn nq(&self) -> usize {
        self.jtype.nq()
    }
    /// Number of velocity coordinates.
    #[inline]
    pub fn nv(&self) -> usize {
        self.jtype.nv()
    }
}

/// What a frame stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FrameKind {
    /// A URDF link.
    Link,
    /// A URDF joint (movable or fixed): its frame at the joint origin.
    Joint,
    /// Added by the user.
    Operational,
}

/// A named frame rigidly attached to a joint's body.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Name (link or joint name).
    pub name: String,
    /// Joint whose body carries the frame, `None` for the world.
    pub parent: Option<JointId>,
    /// `joint_x_frame`: the frame in its parent joint's coordinates.
    pub placement: Se3,
    /// Origin of the frame.
    pub kind: FrameKind,
}

/// Collision shape primitives (from URDF `<collision>`).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Sphere of `radius` \[m\] centred at the origin.
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
    /// Box of full side lengths `size` \[m\], centred.
    Box {
        /// Side lengths along x, y, z \[m\].
        size: Vector3<f64>,
    },
    /// Cylinder along z, centred, of `radius` and `length` \[m\].
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Length \[m\].
        length: f64,
    },
    /// Capsule along z (cylinder `length` plus hemispherical ends of `radius`).
    Capsule {
        /// Radius \[m\].
        radius: f64,
        /// Length of the cylindrical part \[m\].
        length: f64,
    },
    /// A mesh file (kept by name; not used for contact here).
    Mesh {
        /// The file name as written in the URDF.
        filename: String,
    },
}

/// A collision shape fixed on a body.
#[derive(Debug, Clone)]
pub struct Collision {
    /// The link it belongs to.
    pub link: String,
    /// The link's frame.
    pub frame: FrameId,
    /// Joint whose body carries it, `None` for the world.
    pub parent: Option<JointId>,
    /// `joint_x_shape`.
    pub placement: Se3,
    /// Geometry.
    pub shape: Shape,
}

/// The immutable description of a rigid-body tree. Build it with [`ModelBuilder`] or
/// [`crate::urdf::model_from_urdf_str`].
#[derive(Debug, Clone)]
pub struct Model {
    /// Robot name.
    pub name: String,
    /// Joints, parents before children.
    pub joints: Vec<Joint>,
    /// Named frames (links, joints, user frames).
    pub frames: Vec<Frame>,
    /// Collision shapes.
    pub collisions: Vec<Collision>,
    /// Configuration size.
    pub nq: usize,
    /// Velocity size.
    pub nv: usize,
    /// Gravity, world frame \[m/s²\] (default `[0, 0, -9.81]`).
    pub gravity: Vector3<f64>,
    /// For each joint `i`, the end of its subtree: the joints of the subtree (`i` first) are the
    /// contiguous range `i..subtree_end[i]`.
    pub subtree_end: Vec<JointId>,
    /// For each velocity index, the joint it belongs to.
    pub v_joint: Vec<JointId>,
    /// Mass attached to the world (links welded to a fixed root), kept for the total mass.
    pub world_inertia: Inertia,
    /// Each joint's body inertia in origin form (derived from `joints[i].inertia` when the model
    /// is built; used by CRBA).
    pub body_inertia_origin: Vec<InertiaOrigin>,
}

impl Model {
    /// Index of the frame called `name`.
    pub fn frame_id(&self, name: &str) -> Result<FrameId> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .ok_or_else(|| DynamicsError::UnknownName { kind: "frame", name: name.to_string() })
    }
    /// Index of the joint called `name`.
    pub fn joint_id(&self, name: &str) -> Result<JointId> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| DynamicsError::UnknownName { kind: "joint", name: name.to_string() })
    }
    /// Total mass of the moving bodies and of the links welded to the world \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.joints.iter().map(|j| j.inertia.mass).sum::<f64>() + self.world_inertia.mass
    }
    /// True when the first joint is a free-flyer (a floating-base robot).
    pub fn has_floating_base(&self) -> bool {
        matches!(self.joints.first().map(|j| j.jtype), Some(JointType::FreeFlyer))
    }
    /// Number of joints (bodies).
    pub fn njoints(&self) -> usize {
        self.joints.len()
    }
    /// The joints that support joint `j`: its ancestors and itself, root first. Walks the
    /// subtree ranges (skipping each sibling subtree whole), so nothing per joint is stored.
    pub fn supports(&self, j: JointId) -> Supports<'_> {
        Supports { subtree_end: &self.subtree_end, next: 0, target: j }
    }
    /// Adds an operational frame fixed on joint `parent`'s body; returns its id.
    pub fn add_frame(&mut self, name: &str, parent: Option<JointId>, placement: Se3) -> Result<FrameId> {
        if self.frames.iter().any(|f| f.name == name) {
            return Err(DynamicsError::DuplicateName { kind: "frame", name: name.to_string() });
        }
        if let Some(p) = parent {
            if p >= self.joints.len() {
                return Err(DynamicsError::BadParent { joint: name.to_string(), parent: p, count: self.joints.len() });
            }
        }
        self.frames.push(Frame { name: name.to_string(), parent, placement, kind: FrameKind::Operational });
        Ok(self.frames.len() - 1)
    }
}

/// Iterator over the supports of a joint, root first (see [`Model::supports`]).
#[derive(Debug, Clone)]
pub struct Supports<'m> {
    subtree_end: &'m [JointId],
    next: JointId,
    target: JointId,
}

impl Iterator for Supports<'_> {
    type Item = JointId;
    #[inline]
    fn next(&mut self) -> Option<JointId> {
        // Joints are in depth-first order: `i` supports `target` iff `i ≤ target < subtree_end[i]`;
        // a joint that does not is skipped with its whole subtree.
        while self.next <= self.target && self.next < self.subtree_end.len() {
            let i = self.next;
            let end = self.subtree_end[i];
            if end > self.target {
                self.next = i + 1;
                return Some(i);
            }
            self.next = end;
        }
        None
    }
}

/// Builds a [`Model`] joint by joint, then validates it once in [`ModelBuilder::build`].
#[derive(Debug, Clone)]
pub struct ModelBuilder {
    name: String,
    joints: Vec<Joint>,
    frames: Vec<Frame>,
    collisions: Vec<Collision>,
    world_inertia: Inertia,
    gravity: Vector3<f64>,
    /// The first call that named a joint the tree does not have ([`ModelBuilder::build`] returns it).
    misuse: Option<DynamicsError>,
}

impl ModelBuilder {
    /// An empty tree.
    pub fn new(name: &str) -> Self {
        Self {
            name: name.to_string(),
            joints: Vec::new(),
            frames: Vec::new(),
            collisions: Vec::new(),
            world_inertia: Inertia::zero(),
            gravity: Vector3::new(0.0, 0.0, -9.81),
            misuse: None,
        }
    }

    /// Sets gravity (world frame, m/s²).
    pub fn gravity(&mut self, g: Vector3<f64>) -> &mut Self {
        self.gravity = g;
        self
    }

    /// Adds a joint below `parent` (`None` = world) at `placement` (`parent_x_joint` at zero),
    /// carrying a body of `inertia` (joint frame). Returns its id.
    pub fn add_joint(
        &mut self,
        name: &str,
        parent: Option<JointId>,
        jtype: JointType,
        placement: Se3,
        limits: JointLimits,
        inertia: Inertia,
    ) -> Result<JointId> {
        if let Some(p) = parent {
            if p >= self.joints.len() {
                return Err(DynamicsError::BadParent { joint: name.to_string(), parent: p, count: self.joints.len() });
            }
        }
        let jtype = match jtype {
            JointType::Revolute { axis } => JointType::Revolute { axis: normalised_axis(name, axis)? },
            JointType::Prismatic { axis } => JointType::Prismatic { axis: normalised_axis(name, axis)? },
            JointType::FreeFlyer => JointType::FreeFlyer,
        };
        self.joints.push(Joint {
            name: name.to_string(),
            jtype,
            parent,
            placement,
            idx_q: 0,
            idx_v: 0,
            limits,
            damping: 0.0,
            friction: 0.0,
            inertia,
        });
        Ok(self.joints.len() - 1)
    }

    /// Sets a joint's damping and friction (a `joint` the tree does not have is an error of
    /// [`Self::build`]).
    pub fn set_joint_dynamics(&mut self, joint: JointId, damping: f64, friction: f64) {
        if let Some(j) = self.joint_mut("set_joint_dynamics", joint) {
            j.damping = damping;
            j.friction = friction;
        }
    }

    /// Lumps `inertia` (given in the parent joint's frame) into a joint's body, or into the world
    /// (a `joint` the tree does not have is an error of [`Self::build`]).
    pub fn add_inertia(&mut self, joint: Option<JointId>, inertia: Inertia) {
        match joint {
            Some(j) => {
                if let Some(j) = self.joint_mut("add_inertia", j) {
                    j.inertia += inertia;
                }
            }
            None => self.world_inertia += inertia,
        }
    }

    /// Joint `joint`, or `None` with the misuse recorded for [`Self::build`].
    fn joint_mut(&mut self, what: &str, joint: JointId) -> Option<&mut Joint> {
        let count = self.joints.len();
        if joint >= count && self.misuse.is_none() {
            self.misuse = Some(DynamicsError::JointOutOfRange { what: what.to_string(), joint, count });
        }
        self.joints.get_mut(joint)
    }

    /// Adds a named frame fixed on `parent`'s body.
    pub fn add_frame(&mut self, name: &str, parent: Option<JointId>, placement: Se3, kind: FrameKind) -> FrameId {
        self.frames.push(Frame { name: name.to_string(), parent, placement, kind });
        self.frames.len() - 1
    }

    /// Adds a collision shape.
    pub fn add_collision(&mut self, c: Collision) {
        self.collisions.push(c);
    }

    /// Validates and freezes the model.
    pub fn build(self) -> Result<Model> {
        if let Some(e) = self.misuse {
            return Err(e);
        }
        let n = self.joints.len();
        for (i, &g) in self.gravity.iter().enumerate() {
            if !g.is_finite() {
                let field = ["gravity x", "gravity y", "gravity z"][i];
                return Err(DynamicsError::NonFinite { element: "model".to_string(), field, value: g });
            }
        }
        let mut joints = self.joints;
        check_unique_names(&joints, &self.frames)?;
        // Topology, free-flyer position, numbers.
        let (mut nq, mut nv) = (0, 0);
        let mut v_joint = Vec::new();
        for i in 0..n {
            let j = &mut joints[i];
            if let Some(p) = j.parent {
                if p >= i {
                    return Err(DynamicsError::BadParent { joint: j.name.clone(), parent: p, count: i });
                }
            }
            if matches!(j.jtype, JointType::FreeFlyer) && (j.parent.is_some() || i != 0) {
                return Err(DynamicsError::FreeFlyerNotRoot { joint: j.name.clone() });
            }
            check_se3(&format!("joint '{}'", j.name), &j.placement)?;
            let l = &j.limits;
            for (field, val) in [
                ("lower limit", l.lower),
                ("upper limit", l.upper),
                ("velocity limit", l.velocity),
                ("effort limit", l.effort),
            ] {
                if val.is_nan() {
                    return Err(DynamicsError::NonFinite { element: format!("joint '{}'", j.name), field, value: val });
                }
            }
            if l.lower > l.upper {
                return Err(DynamicsError::InvalidLimits {
                    joint: j.name.clone(),
                    message: format!("lower {} is above upper {}", l.lower, l.upper),
                });
            }
            if l.velocity < 0.0 || l.effort < 0.0 {
                return Err(DynamicsError::InvalidLimits {
                    joint: j.name.clone(),
                    message: format!("velocity {} and effort {} must be non-negative", l.velocity, l.effort),
                });
            }
            for (field, val) in [("damping", j.damping), ("friction", j.friction)] {
                if !val.is_finite() || val < 0.0 {
                    return Err(DynamicsError::InvalidLimits {
                        joint: j.name.clone(),
                        message: format!("{field} must be finite and non-negative, found {val}"),
                    });
                }
            }
            check_inertia(&format!("body of joint '{}'", j.name), &j.inertia, Triangle::Checked)?;
            j.idx_q = nq;
            j.idx_v = nv;
            nq += j.nq();
            nv += j.nv();
            for _ in 0..j.nv() {
                v_joint.push(i);
            }
        }
        let subtree_end = subtree_ends(&joints)?;
        check_subtrees_move(&joints)?;
        for f in &self.frames {
            check_se3(&format!("frame '{}'", f.name), &f.placement)?;
            check_on_a_joint(&format!("frame '{}'", f.name), f.parent, n)?;
        }
        for c in &self.collisions {
            check_se3(&format!("collision of '{}'", c.link), &c.placement)?;
            check_on_a_joint(&format!("collision of '{}'", c.link), c.parent, n)?;
            if c.frame >= self.frames.len() {
                return Err(DynamicsError::FrameOutOfRange { frame: c.frame, count: self.frames.len() });
            }
        }
        let body_inertia_origin = joints.iter().map(|j| InertiaOrigin::from(&j.inertia)).collect();
        Ok(Model {
            name: self.name,
            joints,
            frames: self.frames,
            collisions: self.collisions,
            nq,
            nv,
            gravity: self.gravity,
            subtree_end,
            v_joint,
            world_inertia: self.world_inertia,
            body_inertia_origin,
        })
    }
}

/// A frame or collision of `element` is carried by the world or by one of the `count` joints.
fn check_on_a_joint(element: &str, parent: Option<JointId>, count: usize) -> Result<()> {
    match parent {
        Some(joint) if joint >= count => {
            Err(DynamicsError::JointOutOfRange { what: element.to_string(), joint, count })
        }
        _ => Ok(()),
    }
}

/// Joint names are unique, and frame names within each [`FrameKind`] (hashed: linear time).
fn check_unique_names(joints: &[Joint], frames: &[Frame]) -> Result<()> {
    let mut seen = HashSet::with_capacity(joints.len());
    for j in joints {
        if !seen.insert(j.name.as_str()) {
            return Err(DynamicsError::DuplicateName { kind: "joint", name: j.name.clone() });
        }
    }
    let mut seen = HashSet::with_capacity(frames.len());
    for f in frames {
        if !seen.insert((f.name.as_str(), f.kind)) {
            return Err(DynamicsError::DuplicateName { kind: "frame", name: f.name.clone() });
        }
    }
    Ok(())
}

/// The end of each joint's subtree (`Model::subtree_end`), in one pass with the stack of open
/// ancestors; fails when the joints are not in depth-first order (a subtree split by a joint
/// outside it, so that a later joint's parent is already closed). Parents come before their
/// children (checked by the caller).
fn subtree_ends(joints: &[Joint]) -> Result<Vec<JointId>> {
    let n = joints.len();
    let mut end = vec![n; n];
    let mut open: Vec<JointId> = Vec::new();
    for (k, j) in joints.iter().enumerate() {
        // Close every open joint that is not the parent of `k`, deepest first.
        while let Some(&top) = open.last() {
            if Some(top) == j.parent {
                break;
            }
            end[top] = k;
            open.pop();
        }
        if let (Some(p), None) = (j.parent, open.last()) {
            return Err(DynamicsError::BadParent { joint: j.name.clone(), parent: p, count: n });
        }
        open.push(k);
    }
    Ok(end)
}

/// A joint that moves nothing (no mass and no rotational inertia in its whole subtree) makes the
/// mass matrix singular: an error. Subtree sums accumulated leaves first (linear time).
fn check_subtrees_move(joints: &[Joint]) -> Result<()> {
    let mut mass: Vec<f64> = joints.iter().map(|j| j.inertia.mass).collect();
    let mut trace: Vec<f64> = joints.iter().map(|j| j.inertia.inertia_com.trace()).collect();
    for (i, j) in joints.iter().enumerate().rev() {
        if let Some(p) = j.parent {
            mass[p] += mass[i];
            trace[p] += trace[i];
        }
    }
    match (0..joints.len()).find(|&i| mass[i] <= 0.0 && trace[i] <= 0.0) {
        Some(i) => Err(DynamicsError::NonPositiveMass {
            link: format!("subtree of joint '{}'", joints[i].name),
            mass: mass[i],
        }),
        None => Ok(()),
    }
}

fn normalised_axis(name: &str, axis: Vector3<f64>) -> Result<Vector3<f64>> {
    if axis.iter().any(|x| !x.is_finite()) {
        return Err(DynamicsError::NonFinite {
            element: format!("joint '{name}'"),
            field: "axis",
            value: axis.iter().copied().find(|x| !x.is_finite()).unwrap_or(f64::NAN),
        });
    }
    let n = axis.norm();
    if n < 1e-12 {
        return Err(DynamicsError::ZeroAxis { joint: name.to_string(), axis: [axis.x, axis.y, axis.z] });
    }
    Ok(axis / n)
}

fn check_se3(element: &str, x: &Se3) -> Result<()> {
    for v in x.rot.iter().chain(x.trans.iter()) {
        if !v.is_finite() {
            return Err(DynamicsError::NonFinite { element: element.to_string(), field: "placement", value: *v });
        }
    }
    Ok(())
}

/// Below this mass \[kg\] a link is a placeholder (URDFs give virtual links such as HyQ's
/// `base_link` 1e-6 kg and an arbitrary tiny tensor) and its inertia is not held to the triangle
/// inequality.
pub(crate) const PLACEHOLDER_MASS: f64 = 1e-3;

/// Whether [`check_inertia`] holds the principal moments to the triangle inequality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Triangle {
    /// A body the dynamics integrate (a joint's body, fixed links lumped in): checked.
    Checked,
    /// One URDF link before lumping: not checked. Vendor URDFs carry small links whose numbers
    /// break it (ANYmal C's `depth_camera_front_camera`, 8.7e-6 + 6.7e-4 < 1.4e-3 kg·m²) and
    /// that only ever move as part of their parent's body, which is checked.
    Unchecked,
}

/// Checks a link's or body's inertia: finite, mass ≥ 0 (zero only with a zero tensor), and a
/// symmetric positive semi-definite rotational inertia about the CoM whose principal moments obey,
/// with [`Triangle::Checked`], the triangle inequality (each at most the sum of the other two, as
/// for every rigid body) unless the mass is below [`PLACEHOLDER_MASS`].
pub(crate) fn check_inertia(element: &str, i: &Inertia, triangle: Triangle) -> Result<()> {
    let fields = [("mass", i.mass)]
        .into_iter()
        .chain(i.com.iter().map(|v| ("centre of mass", *v)))
        .chain(i.inertia_com.iter().map(|v| ("inertia", *v)));
    for (field, value) in fields {
        if !value.is_finite() {
            return Err(DynamicsError::NonFinite { element: element.to_string(), field, value });
        }
    }
    let scale = i.inertia_com.amax();
    if i.mass < 0.0 || (i.mass == 0.0 && scale > 0.0) {
        return Err(DynamicsError::NonPositiveMass { link: element.to_string(), mass: i.mass });
    }
    let eig = SymmetricEigen::new(i.inertia_com).eigenvalues;
    let tol = 1e-12 * scale.max(1e-300);
    if eig.iter().any(|&e| e < -tol) {
        return Err(DynamicsError::InertiaNotPositiveDefinite {
            element: element.to_string(),
            what: "semi-definite",
            eigenvalues: [eig[0], eig[1], eig[2]],
        });
    }
    let mut m = [eig[0], eig[1], eig[2]];
    m.sort_by(f64::total_cmp);
    if triangle == Triangle::Checked && i.mass >= PLACEHOLDER_MASS && m[2] > m[0] + m[1] + tol {
        return Err(DynamicsError::InertiaTriangleInequality { element: element.to_string(), moments: m });
    }
    Ok(())
}
