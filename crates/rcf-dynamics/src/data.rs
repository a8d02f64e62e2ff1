//! `Data`: every buffer the algorithms write, sized once by [`Data::new`] and never resized.

use crate::lanes::{Composite, Frame, Spatial};
use crate::model::Model;
use crate::spatial::{Force, InertiaOrigin, Motion, Se3};
use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};

/// Preallocated workspace of the algorithms for one [`Model`]. The algorithms are free functions
/// that take `(&Model, &mut Data, ...)` and leave their results here. Spatial quantities of body
/// `i` are expressed in joint `i`'s frame unless the name says otherwise.
#[derive(Debug, Clone)]
pub struct Data {
    /// `parent_x_joint\[i\]` = `placement_i * M_j(q_i)`: joint `i`'s frame in its parent's. Written
    /// by every algorithm that takes `q`.
    pub parent_x_joint: Vec<Se3>,
    /// `world_x_joint\[i\]`: joint `i`'s frame in the world. [`crate::forward_kinematics`],
    /// [`crate::compute_joint_jacobians`], [`crate::aba()`], [`crate::center_of_mass`].
    pub world_x_joint: Vec<Se3>,
    /// The workspace of [`crate::crba()`] (in the tree's root frame, packed layout).
    pub(crate) root_frame: RootFrameWork,
    /// `world_x_frame\[f\]`: frame `f` in the world. [`crate::update_frame_placements`].
    pub world_x_frame: Vec<Se3>,
    /// `v\[i\]`: twist of body `i`, local frame. Forward kinematics with velocities, RNEA, ABA.
    pub v: Vec<Motion>,
    /// `S_i q̇_i`: joint `i`'s own contribution to `v\[i\]`, local frame.
    pub joint_motion: Vec<Motion>,
    /// `a\[i\]`: spatial acceleration of body `i`, local frame, without gravity.
    /// [`crate::forward_kinematics_acc`], [`crate::aba()`].
    pub a: Vec<Motion>,
    /// `a_gf\[i\]`: spatial acceleration of body `i` plus the gravity offset (`a − g`), local frame.
    /// RNEA, ABA.
    pub a_gf: Vec<Motion>,
    /// `f\[i\]`: spatial force transmitted by joint `i` to its body (RNEA), local frame.
    pub f: Vec<Force>,
    /// `τ` (nv): RNEA output.
    pub tau: DVector<f64>,
    /// `C(q, v) v + g(q)` (nv): [`crate::nonlinear_effects`].
    pub nle: DVector<f64>,
    /// `g(q)` (nv): [`crate::generalized_gravity`].
    pub g: DVector<f64>,
    /// `q̈` (nv): ABA output.
    pub ddq: DVector<f64>,
    /// `M(q)` (nv × nv, full symmetric): CRBA output.
    pub mass_matrix: DMatrix<f64>,
    /// World-frame joint Jacobian (6 × nv, rows `[lin; ang]`, the linear rows are the velocity of
    /// the point at the world origin): [`crate::compute_joint_jacobians`].
    pub jacobian: DMatrix<f64>,
    /// Composite rigid-body inertia of each subtree in the joint's frame: [`crate::crba_local`].
    pub ycrb: Vec<InertiaOrigin>,
    /// Articulated-body inertia, local frame, `[lin; ang]` ordering (ABA).
    pub yaba: Vec<Matrix6<f64>>,
    /// Articulated bias force, local frame (ABA).
    pub pa: Vec<Force>,
    /// `U = I^A S` for one-DoF joints (ABA).
    pub u_col: Vec<Vector6<f64>>,
    /// `D⁻¹ = (Sᵀ U)⁻¹` for one-DoF joints (ABA).
    pub dinv: Vec<f64>,
    /// `u = τ − Sᵀ p^A` for one-DoF joints (ABA).
    pub u: Vec<f64>,
    /// Velocity-product acceleration `c\[i\] = v\[i\] × S q̇`, local frame (RNEA, ABA).
    pub c: Vec<Motion>,
    /// Velocity-product force `v\[i\] ×* (I_i v\[i\])` of body `i`, local frame (RNEA; reused by
    /// [`crate::rnea_at_last_state`]).
    pub velocity_force: Vec<Force>,
    /// Mass of each subtree \[kg\] ([`crate::center_of_mass`]).
    pub subtree_mass: Vec<f64>,
    /// Centre of mass of each subtree, world frame \[m\] ([`crate::center_of_mass`]).
    pub subtree_com: Vec<Vector3<f64>>,
    /// Whole-body centre of mass, world frame \[m\] ([`crate::center_of_mass`]).
    pub com: Vector3<f64>,
    /// Jacobian of the centre of mass (3 × nv), world frame ([`crate::jacobian_center_of_mass`]).
    pub jacobian_com: DMatrix<f64>,
    /// A scratch vector of size nv.
    pub scratch_v: DVector<f64>,
}

impl Data {
    /// Allocates every buffer for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.njoints();
        let nv = model.nv;
        Self {
            parent_x_joint: vec![Se3::identity(); n],
            world_x_joint: vec![Se3::identity(); n],
            root_frame: RootFrameWork {
                placements: vec![Frame::default(); n],
                columns: vec![Spatial::default(); nv],
                forces: vec![Spatial::default(); nv],
                composites: vec![Composite::default(); n],
            },
            world_x_frame: vec![Se3::identity(); model.frames.len()],
            v: vec![Motion::zero(); n],
            joint_motion: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            a_gf: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            tau: DVector::zeros(nv),
            nle: DVector::zeros(nv),
            g: DVector::zeros(nv),
            ddq: DVector::zeros(nv),
            mass_matrix: DMatrix::zeros(nv, nv),
            jacobian: DMatrix::zeros(6, nv),
            ycrb: vec![InertiaOrigin::default(); n],
            yaba: vec![Matrix6::zeros(); n],
            pa: vec![Force::zero(); n],
            u_col: vec![Vector6::zeros(); n],
            dinv: vec![0.0; n],
            u: vec![0.0; n],
            c: vec![Motion::zero(); n],
            velocity_force: vec![Force::zero(); n],
            subtree_mass: vec![0.0; n],
            subtree_com: vec![Vector3::zeros(); n],
            com: Vector3::zeros(),
            jacobian_com: DMatrix::zeros(3, nv),
            scratch_v: DVector::zeros(nv),
        }
    }
}

/// The buffers of [`crate::crba()`], in each tree's root frame.
#[derive(Debug, Clone)]
pub(crate) struct RootFrameWork {
    /// Each non-root joint's frame in its root's frame (unused for roots).
    pub placements: Vec<Frame>,
    /// The motion column of each DoF.
    pub columns: Vec<Spatial>,
    /// `I^c s_c` of each one-DoF joint `c`.
    pub forces: Vec<Spatial>,
    /// The composite inertia of each joint's subtree.
    pub composites: Vec<Composite>,
}
