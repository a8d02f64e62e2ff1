//! Joint models: free-flyer, revolute and prismatic (fixed joints are merged at load time).
//!
//! Every joint frame moves with its body: the joint's placement maps the joint frame at zero
//! displacement into its parent joint's frame, and the joint's own transform `M_j(q)` is applied
//! after it, so `parent_x_joint(q) = placement * M_j(q)` (Pinocchio's `liMi`). The motion subspace
//! `S` is constant in the joint frame for every joint here, so the bias `c_j = Ṡ q̇` is zero.

use crate::spatial::{skew, Force, Motion, Se3};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Which joint, with its axis where it has one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointType {
    /// Six-DoF floating base: `q = \[x, y, z, qx, qy, qz, qw\]` (position in the parent frame and a
    /// unit Hamilton quaternion, scalar last), `v = \[v_lin, ω\]` in the **local** body frame.
    FreeFlyer,
    /// One rotational DoF about a unit `axis` of the joint frame \[rad\].
    Revolute {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
    /// One translational DoF along a unit `axis` of the joint frame \[m\].
    Prismatic {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
}

impl JointType {
    /// Number of configuration coordinates.
    #[inline]
    pub fn nq(&self) -> usize {
        match self {
            JointType::FreeFlyer => 7,
            _ => 1,
        }
    }
    /// Number of velocity coordinates.
    #[inline]
    pub fn nv(&self) -> usize {
        match self {
            JointType::FreeFlyer => 6,
            _ => 1,
        }
    }
    /// Short name for printing.
    pub fn kind_name(&self) -> &'static str {
        match self {
            JointType::FreeFlyer => "free-flyer",
            JointType::Revolute { .. } => "revolute",
            JointType::Prismatic { .. } => "prismatic",
        }
    }

    /// The joint's own transform `M_j(q)` (`q` is this joint's slice of the configuration).
    #[inline]
    pub fn transform(&self, q: &[f64]) -> Se3 {
        match self {
            JointType::FreeFlyer => {
                let quat = UnitQuaternion::new_normalize(Quaternion::new(q[6], q[3], q[4], q[5]));
                Se3::from_quaternion(&quat, Vector3::new(q[0], q[1], q[2]))
            }
            JointType::Revolute { axis } => Se3 { rot: axis_rotation(axis, q[0]), trans: Vector3::zeros() },
            JointType::Prismatic { axis } => Se3 { rot: Matrix3::identity(), trans: axis * q[0] },
        }
    }

    /// `S q̇`: the joint's contribution to its body's twist (`v` is this joint's velocity slice).
    #[inline(always)]
    pub fn motion(&self, v: &[f64]) -> Motion {
        match self {
            JointType::FreeFlyer => Motion { lin: Vector3::new(v[0], v[1], v[2]), ang: Vector3::new(v[3], v[4], v[5]) },
            JointType::Revolute { axis } => Motion { lin: Vector3::zeros(), ang: axis * v[0] },
            JointType::Prismatic { axis } => Motion { lin: axis * v[0], ang: Vector3::zeros() },
        }
    }

    /// The `k`-th column of the motion subspace `S` (a unit motion of DoF `k`).
    #[inline]
    pub fn subspace_column(&self, k: usize) -> Motion {
        match self {
            JointType::FreeFlyer => {
                let mut m = Motion::zero();
                if k < 3 {
                    m.lin[k] = 1.0;
                } else {
                    m.ang[k - 3] = 1.0;
                }
                m
            }
            JointType::Revolute { axis } => Motion { lin: Vector3::zeros(), ang: *axis },
            JointType::Prismatic { axis } => Motion { lin: *axis, ang: Vector3::zeros() },
        }
    }

    /// `Sᵀ f` for a one-DoF joint (revolute or prismatic); for a free-flyer, the first component.
    #[inline]
    pub fn project_force_1(&self, f: &Force) -> f64 {
        match self {
            JointType::FreeFlyer => f.lin.x,
            JointType::Revolute { axis } => axis.dot(&f.ang),
            JointType::Prismatic { axis } => axis.dot(&f.lin),
        }
    }

    /// `Sᵀ f` written into `out` (length `nv`).
    #[inline]
    pub fn project_force(&self, f: &Force, out: &mut [f64]) {
        match self {
            JointType::FreeFlyer => {
                out[0] = f.lin.x;
                out[1] = f.lin.y;
                out[2] = f.lin.z;
                out[3] = f.ang.x;
                out[4] = f.ang.y;
                out[5] = f.ang.z;
            }
            _ => out[0] = self.project_force_1(f),
        }
    }
}

/// Rotation by `angle` about the unit `axis` (Rodrigues' formula).
#[inline]
pub fn axis_rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let k = skew(axis);
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}
