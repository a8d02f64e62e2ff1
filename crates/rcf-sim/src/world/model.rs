//! [`WorldModel`]: what a [`crate::World`] is made of and never changes while it steps (the
//! registered disturbances excepted, which [`crate::World::add_disturbance`] appends).

use super::laws::{ContactLaw, LimitLaw};
use crate::config::SimConfig;
use crate::contact::{contact_points, ContactPoint};
use crate::disturbance::DisturbanceSlot;
use crate::error::{Result, SimError};
use crate::linalg::{TreeSparsity, NONE};
use crate::terrain::Terrain;
use nalgebra::Vector3;
use rcf_dynamics::Model;

/// The static description of a world: the robot, the terrain, the parameters and everything
/// derived from them once at construction.
#[derive(Debug, Clone)]
pub(crate) struct WorldModel {
    /// The robot's rigid-body model (a free-flyer root, then one-DoF joints).
    pub robot: Model,
    /// The ground.
    pub terrain: Terrain,
    /// Every parameter, as validated by [`WorldModel::new`].
    pub config: SimConfig,
    /// The contact points, in the order of [`crate::GroundTruth::contacts`].
    pub points: Vec<ContactPoint>,
    /// The degree-of-freedom tree: the sparsity of `M` and of the step's matrix.
    pub tree: TreeSparsity,
    /// For each body (joint index), the dofs that move it, deepest first: the body's last dof,
    /// then its ancestors (the non-zero columns of a Jacobian of a point on the body).
    pub body_dofs: Vec<Vec<usize>>,
    /// Number of actuated joints `nj = nv − 6`.
    pub nj: usize,
    /// Per actuated joint: effort, damping, friction and position limits.
    pub joints: JointTable,
    /// The contact law for the step `dt`.
    pub contact_law: ContactLaw,
    /// The position-limit law for the step `dt`.
    pub limit_law: LimitLaw,
    /// Total mass of the robot \[kg\].
    pub total_mass: f64,
    /// The registered disturbances, indexed by [`crate::DisturbanceId`].
    pub disturbances: Vec<DisturbanceSlot>,
}

/// The actuated joints' parameters, in the model's joint order (index `j` is dof `6 + j`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JointTable {
    /// Effort limit \[N·m\] (the URDF's).
    pub effort: Vec<f64>,
    /// Viscous damping \[N·m·s/rad\] (the URDF's, or [`crate::JointOptions::damping`]).
    pub damping: Vec<f64>,
    /// Coulomb friction \[N·m\] (the URDF's, or [`crate::JointOptions::friction`]).
    pub friction: Vec<f64>,
    /// Lower position limit \[rad or m\] (infinite when unbounded).
    pub lower: Vec<f64>,
    /// Upper position limit \[rad or m\] (infinite when unbounded).
    pub upper: Vec<f64>,
}

impl WorldModel {
    /// Validates the configuration, the robot (a free-flyer root) and the terrain, and derives
    /// the contact points, the dof tree, the joint table and the force laws.
    pub fn new(robot: Model, terrain: Terrain, config: SimConfig) -> Result<WorldModel> {
        config.validate()?;
        if !robot.has_floating_base() {
            return Err(SimError::NoFloatingBase { model: robot.name.clone() });
        }
        check_terrain(&terrain)?;
        let (tree, body_dofs) = dof_tree(&robot);
        let jo = &config.joints;
        let act = &robot.joints[1..];
        let joints = JointTable {
            effort: act.iter().map(|j| j.limits.effort).collect(),
            damping: act.iter().map(|j| jo.damping.unwrap_or(j.damping)).collect(),
            friction: act.iter().map(|j| jo.friction.unwrap_or(j.friction)).collect(),
            lower: act.iter().map(|j| j.limits.lower).collect(),
            upper: act.iter().map(|j| j.limits.upper).collect(),
        };
        Ok(WorldModel {
            points: contact_points(&robot, &config.collision),
            tree,
            body_dofs,
            nj: robot.nv - 6,
            joints,
            contact_law: ContactLaw::new(&config.contact, config.dt),
            limit_law: LimitLaw::new(&config.joints, config.dt),
            total_mass: robot.joints.iter().map(|j| j.inertia.mass).sum(),
            disturbances: Vec::new(),
            robot,
            terrain,
            config,
        })
    }
}

/// The dof tree of `robot` (each dof's parent: the previous dof of its joint, or the last dof
/// of the parent joint) and each body's supporting dofs, deepest first.
fn dof_tree(robot: &Model) -> (TreeSparsity, Vec<Vec<usize>>) {
    let mut dof_parent = vec![NONE; robot.nv];
    for j in &robot.joints {
        for k in 0..j.nv() {
            let dof = j.idx_v + k;
            dof_parent[dof] = if k > 0 {
                dof - 1
            } else {
                match j.parent {
                    Some(p) => robot.joints[p].idx_v + robot.joints[p].nv() - 1,
                    None => NONE,
                }
            };
        }
    }
    let tree = TreeSparsity::new(&dof_parent);
    let body_dofs = robot
        .joints
        .iter()
        .map(|j| {
            let leaf = j.idx_v + j.nv() - 1;
            std::iter::once(leaf).chain(tree.ancestors(leaf).iter().copied()).collect()
        })
        .collect();
    (tree, body_dofs)
}

/// A terrain must answer with finite numbers and a unit normal.
fn check_terrain(t: &Terrain) -> Result<()> {
    let s = t.query(&Vector3::zeros());
    let finite = s.distance.is_finite() && s.normal.iter().chain(s.point.iter()).all(|x| x.is_finite());
    if !finite || (s.normal.norm() - 1.0).abs() > 1e-9 {
        return Err(SimError::InvalidTerrain {
            message: format!(
                "query at the origin gave distance {}, normal {:?}, point {:?}",
                s.distance, s.normal, s.point
            ),
        });
    }
    Ok(())
}
