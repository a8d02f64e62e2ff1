//! Recursive Newton–Euler inverse dynamics (Featherstone, RBDA §5.3), in local body frames.

use crate::data::Data;
use crate::error::Result;
use crate::kinematics::{check_data, check_len, joint_transform};
use crate::model::Model;
use crate::spatial::{Force, Motion};
use nalgebra::Vector3;

/// Inverse dynamics `τ = M(q) a + C(q, v) v + g(q)`: the generalised forces (for a floating base,
/// the first six entries are the base wrench `[f; n]` in the base frame) that produce the
/// generalised accelerations `a`. Writes `data.tau` and returns it.
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<&'d nalgebra::DVector<f64>> {
    check_len("q", model.nq, q.len())?;
    check_len("v", model.nv, v.len())?;
    check_len("a", model.nv, a.len())?;
    check_data(model, data)?;
    rnea_impl(model, data, Some(q), Some(v), Some(a), true);
    Ok(&data.tau)
}

/// Nonlinear effects `C(q, v) v + g(q)` (= RNEA with `a = 0`). Writes `data.nle`.
pub fn nonlinear_effects<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<&'d nalgebra::DVector<f64>> {
    check_len("q", model.nq, q.len())?;
    check_len("v", model.nv, v.len())?;
    check_data(model, data)?;
    rnea_impl(model, data, Some(q), Some(v), None, true);
    data.nle.copy_from(&data.tau);
    Ok(&data.nle)
}

/// [`nonlinear_effects`] at the joint placements `data.parent_x_joint` already holds (written by
/// [`crate::crba()`], [`crate::forward_kinematics`] or any other algorithm that takes `q`):
/// the same result, to the last bit, as `nonlinear_effects` at that `q`, without recomputing the
/// joint transforms. Writes `data.nle`.
pub fn nonlinear_effects_at_placements<'d>(
    model: &Model,
    data: &'d mut Data,
    v: &[f64],
) -> Result<&'d nalgebra::DVector<f64>> {
    check_len("v", model.nv, v.len())?;
    check_data(model, data)?;
    rnea_impl(model, data, None, Some(v), None, true);
    data.nle.copy_from(&data.tau);
    Ok(&data.nle)
}

/// [`rnea`] at the state `(q, v)` of the last [`rnea`], [`nonlinear_effects`] or
/// [`nonlinear_effects_at_placements`] call on `data`, with new accelerations `a`: the same
/// result, to the last bit, as `rnea(q, v, a)`, reusing that call's placements, twists and
/// velocity products (`parent_x_joint`, `v`, `c`, `velocity_force`) instead of recomputing them.
/// Nothing may have rewritten those since (the Jacobian and frame calls do not; every other
/// algorithm that takes `q` or `v` does). Writes `data.tau` and returns it.
pub fn rnea_at_last_state<'d>(model: &Model, data: &'d mut Data, a: &[f64]) -> Result<&'d nalgebra::DVector<f64>> {
    check_len("a", model.nv, a.len())?;
    check_data(model, data)?;
    let a_world = Motion { lin: -model.gravity, ang: Vector3::zeros() };
    for (i, j) in model.joints.iter().enumerate() {
        let sa = j.jtype.motion(&a[j.idx_v..j.idx_v + j.nv()]);
        let a_parent = j.parent.map_or(a_world, |p| data.a_gf[p]);
        let ai = data.parent_x_joint[i].inv_act_motion(&a_parent) + sa + data.c[i];
        data.a_gf[i] = ai;
        data.f[i] = j.inertia.mul_motion(&ai) + data.velocity_force[i];
    }
    backward_pass(model, data);
    Ok(&data.tau)
}

/// Generalised gravity `g(q)` (= RNEA with `v = a = 0`). Writes `data.g`.
pub fn generalized_gravity<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d nalgebra::DVector<f64>> {
    check_len("q", model.nq, q.len())?;
    check_data(model, data)?;
    rnea_impl(model, data, Some(q), None, None, true);
    data.g.copy_from(&data.tau);
    Ok(&data.g)
}

/// The shared recursion. `None` stands for a zero vector; `q = None` uses the placements already
/// in `data.parent_x_joint`.
pub(crate) fn rnea_impl(
    model: &Model,
    data: &mut Data,
    q: Option<&[f64]>,
    v: Option<&[f64]>,
    a: Option<&[f64]>,
    gravity: bool,
) {
    let a_world = Motion { lin: if gravity { -model.gravity } else { Vector3::zeros() }, ang: Vector3::zeros() };
    // Forward pass: placements, twists, accelerations (with the gravity offset), body forces.
    for i in 0..model.njoints() {
        let j = &model.joints[i];
        let x = match q {
            Some(q) => {
                let x = joint_transform(model, i, q);
                data.parent_x_joint[i] = x;
                x
            }
            None => data.parent_x_joint[i],
        };
        let sm = match v {
            Some(v) => j.jtype.motion(&v[j.idx_v..j.idx_v + j.nv()]),
            None => Motion::zero(),
        };
        let sa = match a {
            Some(a) => j.jtype.motion(&a[j.idx_v..j.idx_v + j.nv()]),
            None => Motion::zero(),
        };
        let (v_parent, a_parent) = match j.parent {
            Some(p) => (data.v[p], data.a_gf[p]),
            None => (Motion::zero(), a_world),
        };
        let vi = x.inv_act_motion(&v_parent) + sm;
        let ci = vi.cross_motion(&sm);
        let ai = x.inv_act_motion(&a_parent) + sa + ci;
        data.v[i] = vi;
        data.joint_motion[i] = sm;
        data.c[i] = ci;
        data.a_gf[i] = ai;
        let h = j.inertia.mul_motion(&vi);
        let fv = vi.cross_force(&h);
        data.velocity_force[i] = fv;
        data.f[i] = j.inertia.mul_motion(&ai) + fv;
    }
    backward_pass(model, data);
}

/// The backward pass of RNEA: each body's force `f` projected on its joint's axes (`tau`), the
/// rest passed to the parent.
fn backward_pass(model: &Model, data: &mut Data) {
    for i in (0..model.njoints()).rev() {
        let j = &model.joints[i];
        let fi = data.f[i];
        j.jtype.project_force(&fi, &mut data.tau.as_mut_slice()[j.idx_v..j.idx_v + j.nv()]);
        if let Some(p) = j.parent {
            let fp: Force = data.parent_x_joint[i].act_force(&fi);
            data.f[p] += fp;
        }
    }
}
