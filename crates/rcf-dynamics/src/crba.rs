//! Composite rigid-body algorithm for the joint-space mass matrix (Featherstone, RBDA §6.2).

use crate::data::Data;
use crate::error::Result;
use crate::kinematics::{check_len, joint_transform};
use crate::model::Model;
use crate::spatial::{Force, InertiaOrigin};
use nalgebra::DMatrix;

/// Joint-space inertia matrix `M(q)` (full symmetric, nv × nv). Writes `data.mass_matrix`,
/// `data.ycrb` and `data.parent_x_joint`.
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>> {
    check_len("q", model.nq, q.len())?;
    let n = model.njoints();
    for i in 0..n {
        let x = joint_transform(model, i, q);
        data.parent_x_joint[i] = x;
        data.ycrb[i] = InertiaOrigin::from(&model.joints[i].inertia);
    }
    let m = &mut data.mass_matrix;
    for i in (0..n).rev() {
        let ji = &model.joints[i];
        let yi = data.ycrb[i];
        for k in 0..ji.nv() {
            // F = Ic_i S_i[:, k], carried up the support chain in each ancestor's frame.
            let mut f: Force = yi.mul_motion(&ji.jtype.subspace_column(k));
            let col = ji.idx_v + k;
            let mut jj = i;
            loop {
                let jm = &model.joints[jj];
                for r in 0..jm.nv() {
                    let val = project(&jm.jtype, &f, r);
                    m[(jm.idx_v + r, col)] = val;
                    m[(col, jm.idx_v + r)] = val;
                }
                match jm.parent {
                    Some(p) => {
                        f = data.parent_x_joint[jj].act_force(&f);
                        jj = p;
                    }
                    None => break,
                }
            }
        }
        if let Some(p) = ji.parent {
            let yp = yi.act(&data.parent_x_joint[i]);
            data.ycrb[p] += yp;
        }
    }
    Ok(&data.mass_matrix)
}

#[inline]
fn project(jt: &crate::joint::JointType, f: &Force, r: usize) -> f64 {
    match jt {
        crate::joint::JointType::FreeFlyer => {
            if r < 3 {
                f.lin[r]
            } else {
                f.ang[r - 3]
            }
        }
        _ => jt.project_force_1(f),
    }
}
