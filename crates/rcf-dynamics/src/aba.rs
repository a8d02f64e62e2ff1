//! Articulated-body algorithm for forward dynamics (Featherstone, RBDA §7.3), in local frames.
//!
//! A free-flyer root is handled as a 6-DoF joint whose motion subspace is the identity: its
//! articulated inertia is solved with a 6×6 Cholesky factorisation.

use crate::data::Data;
use crate::error::Result;
use crate::joint::JointType;
use crate::kinematics::{check_len, joint_transform};
use crate::model::Model;
use crate::spatial::{act_inertia_matrix, Force, Motion};
use nalgebra::{DVector, Vector3, Vector6};

/// Forward dynamics `q̈ = M(q)⁻¹ (τ + Σ J_iᵀ f_ext,i − C(q, v) v − g(q))`. `fext`, when given, holds
/// one external spatial force per joint body, expressed in that joint's local frame (see
/// [`crate::world_force_to_local`]). Writes `data.ddq` and returns it; also leaves the body
/// twists `data.v`, accelerations `data.a` (without gravity) and placements up to date.
pub fn aba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    fext: Option<&[Force]>,
) -> Result<&'d DVector<f64>> {
    check_len("q", model.nq, q.len())?;
    check_len("v", model.nv, v.len())?;
    check_len("tau", model.nv, tau.len())?;
    crate::kinematics::check_data(model, data)?;
    if let Some(f) = fext {
        check_len("fext (one force per joint)", model.njoints(), f.len())?;
    }
    let n = model.njoints();
    let a_world = Motion { lin: -model.gravity, ang: Vector3::zeros() };
    // Pass 1: kinematics, velocity-product terms, rigid-body inertias and bias forces.
    for i in 0..n {
        let j = &model.joints[i];
        let x = joint_transform(model, i, q);
        data.parent_x_joint[i] = x;
        let sm = j.jtype.motion(&v[j.idx_v..j.idx_v + j.nv()]);
        data.joint_motion[i] = sm;
        let vi = match j.parent {
            Some(p) => {
                data.world_x_joint[i] = data.world_x_joint[p].compose(&x);
                x.inv_act_motion(&data.v[p]) + sm
            }
            None => {
                data.world_x_joint[i] = x;
                sm
            }
        };
        data.v[i] = vi;
        data.c[i] = vi.cross_motion(&sm);
        data.yaba[i] = j.inertia.to_matrix();
        let mut pa = vi.cross_force(&j.inertia.mul_motion(&vi));
        if let Some(f) = fext {
            pa -= f[i];
        }
        data.pa[i] = pa;
    }
    // Pass 2: articulated inertias and bias forces, leaves to root.
    for i in (0..n).rev() {
        let j = &model.joints[i];
        match j.jtype {
            JointType::FreeFlyer => {
                // The root: nothing to pass on (a free-flyer is always the root).
            }
            _ => {
                let s = j.jtype.subspace_column(0).to_vector6();
                let ia = data.yaba[i];
                let u_col = ia * s;
                let d = s.dot(&u_col);
                let dinv = 1.0 / d;
                let u = tau[j.idx_v] - j.jtype.project_force_1(&data.pa[i]);
                data.u_col[i] = u_col;
                data.dinv[i] = dinv;
                data.u[i] = u;
                if let Some(p) = j.parent {
                    let ia_red = ia - u_col * u_col.transpose() * dinv;
                    let c = data.c[i].to_vector6();
                    let pa_red = data.pa[i].to_vector6() + ia_red * c + u_col * (u * dinv);
                    let x = data.parent_x_joint[i];
                    data.yaba[p] += act_inertia_matrix(&x, &ia_red);
                    let pa_p = x.act_force(&Force::from_vector6(&pa_red));
                    data.pa[p] += pa_p;
                }
            }
        }
    }
    // Pass 3: accelerations, root to leaves.
    for i in 0..n {
        let j = &model.joints[i];
        let a_parent = match j.parent {
            Some(p) => data.a_gf[p],
            None => a_world,
        };
        let mut ai = data.parent_x_joint[i].inv_act_motion(&a_parent) + data.c[i];
        match j.jtype {
            JointType::FreeFlyer => {
                let rhs = Vector6::from_column_slice(&tau[j.idx_v..j.idx_v + 6]) - data.pa[i].to_vector6();
                let sol = match data.yaba[i].cholesky() {
                    Some(ch) => ch.solve(&rhs),
                    None => data.yaba[i].lu().solve(&rhs).unwrap_or_else(|| Vector6::repeat(f64::NAN)),
                };
                let a_total = Motion::from_vector6(&sol);
                let dd = a_total - ai;
                data.ddq.as_mut_slice()[j.idx_v..j.idx_v + 6].copy_from_slice(dd.to_vector6().as_slice());
                ai = a_total;
            }
            _ => {
                let qdd = data.dinv[i] * (data.u[i] - data.u_col[i].dot(&ai.to_vector6()));
                data.ddq[j.idx_v] = qdd;
                ai += j.jtype.subspace_column(0) * qdd;
            }
        }
        data.a_gf[i] = ai;
    }
    // Accelerations without gravity, for the user.
    for i in 0..n {
        let g_local = data.world_x_joint[i].inv_act_motion(&a_world);
        data.a[i] = data.a_gf[i] - g_local;
    }
    Ok(&data.ddq)
}

/// Converts a force `force_world` \[N\] acting at the world point `point_world` \[m\] into the local
/// spatial force of joint `joint`'s body (the form [`aba`] takes). Needs `world_x_joint`.
pub fn world_force_to_local(
    data: &Data,
    joint: usize,
    force_world: &Vector3<f64>,
    point_world: &Vector3<f64>,
) -> Force {
    let wf = Force { lin: *force_world, ang: point_world.cross(force_world) };
    data.world_x_joint[joint].inv_act_force(&wf)
}
