//! Errors of model construction, URDF loading and the algorithms' argument checks.

use thiserror::Error;

/// Everything that can go wrong building a model or calling an algorithm with bad arguments.
///
/// Each variant says what was expected, what was found, and where (the URDF element or the
/// argument).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DynamicsError {
    /// The URDF text is not well-formed XML, or not a URDF the parser understands.
    #[error("URDF parse error{}: {message}", location.as_ref().map(|l| format!(" at {l}")).unwrap_or_default())]
    UrdfParse {
        /// What the parser said.
        message: String,
        /// Line:column, or the element, where known.
        location: Option<String>,
    },
    /// A joint `type` that URDF does not define.
    #[error("joint '{joint}': unknown joint type '{found}' (expected revolute, continuous, prismatic, fixed, floating, planar or spherical){}", line.map(|l| format!(" at line {l}")).unwrap_or_default())]
    UnknownJointType {
        /// The joint's name.
        joint: String,
        /// The type found.
        found: String,
        /// Line in the URDF, where known.
        line: Option<u32>,
    },
    /// A URDF joint type this library does not simulate (floating, planar inside a tree).
    #[error("joint '{joint}': joint type '{kind}' is not supported (supported: revolute, continuous, prismatic, fixed; a floating base is added with RootJoint::FreeFlyer)")]
    UnsupportedJointType {
        /// The joint's name.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("joint '{joint}': its {role} link '{link}' is not defined in the URDF")]
    MissingLink {
        /// The joint's name.
        joint: String,
        /// The missing link's name.
        link: String,
        /// "parent" or "child".
        role: &'static str,
    },
    /// Two links or two joints (or frames) share a name.
    #[error("duplicate {kind} name '{name}'")]
    DuplicateName {
        /// "link", "joint" or "frame".
        kind: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A link is the child of more than one joint.
    #[error(
        "link '{link}' is the child of several joints ('{first}' and '{second}'): a tree needs one parent per link"
    )]
    MultipleParents {
        /// The link.
        link: String,
        /// First joint naming it as child.
        first: String,
        /// Second joint naming it as child.
        second: String,
    },
    /// More than one link has no parent joint.
    #[error("the URDF has several root links {roots:?}: expected exactly one link without a parent joint")]
    MultipleRoots {
        /// The parentless links.
        roots: Vec<String>,
    },
    /// No link is without a parent: the joints form a loop.
    #[error("the joints form a kinematic loop through link '{link}': expected a tree")]
    KinematicLoop {
        /// A link on the loop.
        link: String,
    },
    /// The URDF has no links.
    #[error("the URDF defines no links")]
    Empty,
    /// Mass negative, or zero with a non-zero inertia.
    #[error("{link}: mass must be positive (or zero together with a zero inertia), found {mass}")]
    NonPositiveMass {
        /// The element: `link 'name'`, or a joint's body or subtree.
        link: String,
        /// The mass found.
        mass: f64,
    },
    /// A rotational inertia that is not symmetric positive (semi-)definite.
    #[error("{element}: rotational inertia is not positive {what}: eigenvalues {eigenvalues:?}")]
    InertiaNotPositiveDefinite {
        /// The link or body.
        element: String,
        /// "definite" or "semi-definite".
        what: &'static str,
        /// Eigenvalues of the inertia about the centre of mass \[kg·m²\].
        eigenvalues: [f64; 3],
    },
    /// Principal moments of inertia that no rigid body has: one larger than the sum of the other
    /// two (the triangle inequality `I_a + I_b ≥ I_c`).
    #[error("{element}: principal moments of inertia {moments:?} break the triangle inequality (expected each ≤ the sum of the other two)")]
    InertiaTriangleInequality {
        /// The link or body.
        element: String,
        /// Principal moments about the centre of mass, ascending \[kg·m²\].
        moments: [f64; 3],
    },
    /// A size that must be finite and ≥ 0 is not.
    #[error("{element}: {field} must be finite and ≥ 0, found {value}")]
    NegativeSize {
        /// The element (link collision).
        element: String,
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// A frame index that is not a frame of the model.
    #[error("frame index {frame} is not a frame of the model (it has {count} frames)")]
    FrameOutOfRange {
        /// The index given.
        frame: usize,
        /// Number of frames of the model.
        count: usize,
    },
    /// A `Data` made for another model (its buffers do not have this model's sizes).
    #[error("data: made for another model: expected buffers for {expected_joints} joints, {expected_frames} frames and nv = {expected_nv}, found {found_joints}, {found_frames} and {found_nv}")]
    DataMismatch {
        /// Joints of the model.
        expected_joints: usize,
        /// Frames of the model.
        expected_frames: usize,
        /// Velocity dimension of the model.
        expected_nv: usize,
        /// Joints the data was made for.
        found_joints: usize,
        /// Frames the data was made for.
        found_frames: usize,
        /// Velocity dimension the data was made for.
        found_nv: usize,
    },
    /// A number that must be finite is not.
    #[error("{element}: {field} must be finite, found {value}")]
    NonFinite {
        /// The element (link, joint, argument).
        element: String,
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// A joint axis of zero length.
    #[error("joint '{joint}': axis must be a non-zero vector, found {axis:?}")]
    ZeroAxis {
        /// The joint.
        joint: String,
        /// The axis found.
        axis: [f64; 3],
    },
    /// Lower limit above the upper, or a negative velocity or effort limit.
    #[error("joint '{joint}': invalid limits: {message}")]
    InvalidLimits {
        /// The joint.
        joint: String,
        /// What is wrong.
        message: String,
    },
    /// A free-flyer joint that is not the root of the tree.
    #[error("joint '{joint}': a free-flyer joint must be the root of the tree")]
    FreeFlyerNotRoot {
        /// The joint.
        joint: String,
    },
    /// A parent index that does not precede the joint (the builder needs parents first).
    #[error("joint '{joint}': parent index {parent} does not name an earlier joint (there are {count})")]
    BadParent {
        /// The joint.
        joint: String,
        /// The index given.
        parent: usize,
        /// Joints defined so far.
        count: usize,
    },
    /// A joint index given to a builder method that is not a joint of the tree built so far.
    #[error("{what}: joint index {joint} is not a joint of the tree (it has {count} joints)")]
    JointOutOfRange {
        /// The method or element that names the joint.
        what: String,
        /// The index given.
        joint: usize,
        /// Joints defined.
        count: usize,
    },
    /// A URDF with more degrees of freedom than a `Data` is sized for.
    #[error("the model has {nv} degrees of freedom: expected at most {max} (a Data holds an nv × nv matrix)")]
    ModelTooLarge {
        /// Degrees of freedom found.
        nv: usize,
        /// The largest supported ([`crate::model::MAX_NV`]).
        max: usize,
    },
    /// A vector or matrix argument of the wrong size.
    #[error("{what}: expected length {expected}, found {found}")]
    SizeMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Size given.
        found: usize,
    },
    /// A name that is not a frame (or joint) of the model.
    #[error("no {kind} named '{name}' in the model")]
    UnknownName {
        /// "frame" or "joint".
        kind: &'static str,
        /// The name asked for.
        name: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, DynamicsError>;
