//! Centre of mass, its Jacobian, energy and momentum.

use crate::data::Data;
use crate::error::Result;
use crate::jacobian::compute_joint_jacobians;
use crate::kinematics::forward_kinematics;
use crate::model::Model;
use crate::spatial::Force;
use nalgebra::Vector3;

/// Whole-body centre of mass in the world \[m\]. Runs forward kinematics; writes `data.com`,
/// `data.subtree_mass` and `data.subtree_com` (world frame).
pub fn center_of_mass(model: &Model, data: &mut Data, q: &[f64]) -> Result<Vector3<f64>> {
    forward_kinematics(model, data, q)?;
    subtree_coms(model, data);
    Ok(data.com)
}

fn subtree_coms(model: &Model, data: &mut Data) {
    let n = model.njoints();
    for i in 0..n {
        let b = &model.joints[i].inertia;
        data.subtree_mass[i] = b.mass;
        data.subtree_com[i] = data.world_x_joint[i].act_point(&b.com) * b.mass;
    }
    for i in (0..n).rev() {
        if let Some(p) = model.joints[i].parent {
            data.subtree_mass[p] += data.subtree_mass[i];
            let s = data.subtree_com[i];
            data.subtree_com[p] += s;
        }
    }
    let w = &model.world_inertia;
    let mut total_m = w.mass;
    let mut total_mc = w.com * w.mass;
    for i in 0..n {
        if model.joints[i].parent.is_none() {
            total_m += data.subtree_mass[i];
            total_mc += data.subtree_com[i];
        }
    }
    for i in 0..n {
        if data.subtree_mass[i] > 0.0 {
            data.subtree_com[i] /= data.subtree_mass[i];
        }
    }
    data.com = if total_m > 0.0 { total_mc / total_m } else { Vector3::zeros() };
}

/// The centre-of-mass Jacobian (3 × nv, world frame): `ċ = J_c v`. Writes `data.jacobian_com`,
/// `data.jacobian` and everything [`center_of_mass`] writes.
pub fn jacobian_center_of_mass(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    compute_joint_jacobians(model, data, q)?;
    subtree_coms(model, data);
    let total = model.total_mass();
    for (i, j) in model.joints.iter().enumerate() {
        let w = data.subtree_mass[i] / total;
        let c = data.subtree_com[i];
        for k in 0..j.nv() {
            let col = j.idx_v + k;
            let lin = Vector3::new(data.jacobian[(0, col)], data.jacobian[(1, col)], data.jacobian[(2, col)]);
            let ang = Vector3::new(data.jacobian[(3, col)], data.jacobian[(4, col)], data.jacobian[(5, col)]);
            let vc = (lin + ang.cross(&c)) * w;
            for r in 0..3 {
                data.jacobian_com[(r, col)] = vc[r];
            }
        }
    }
    Ok(())
}

/// Kinetic energy `½ vᵀ M v` \[J\] from the body twists (after [`crate::forward_kinematics_vel`]).
pub fn kinetic_energy(model: &Model, data: &Data) -> f64 {
    model.joints.iter().enumerate().map(|(i, j)| j.inertia.kinetic_energy(&data.v[i])).sum()
}

/// Potential energy in gravity `−Σ m_i gᵀ c_i` \[J\] (after [`forward_kinematics`]).
pub fn potential_energy(model: &Model, data: &Data) -> f64 {
    let mut e = -model.world_inertia.mass * model.gravity.dot(&model.world_inertia.com);
    for (i, j) in model.joints.iter().enumerate() {
        let c = data.world_x_joint[i].act_point(&j.inertia.com);
        e -= j.inertia.mass * model.gravity.dot(&c);
    }
    e
}

/// Spatial momentum of the whole tree in world coordinates, about the world origin
/// (`lin` = linear momentum \[kg·m/s\], `ang` = angular momentum about the origin \[kg·m²/s\]).
/// Needs the body twists (after [`crate::forward_kinematics_vel`]).
pub fn spatial_momentum_world(model: &Model, data: &Data) -> Force {
    let mut h = Force::zero();
    for (i, j) in model.joints.iter().enumerate() {
        h += data.world_x_joint[i].act_force(&j.inertia.mul_motion(&data.v[i]));
    }
    h
}
