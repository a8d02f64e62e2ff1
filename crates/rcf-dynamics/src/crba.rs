//! Composite rigid-body algorithm for the joint-space mass matrix (Featherstone, RBDA §6.2).
//!
//! Composite inertias are kept in origin form (`InertiaOrigin`: mass, first moment, inertia
//! about the joint origin), in which adding a child's composite is a plain sum.

use crate::data::Data;
use crate::error::Result;
use crate::joint::JointType;
use crate::kinematics::{check_len, joint_transform};
use crate::model::Model;
use crate::spatial::{Force, InertiaOrigin};
use nalgebra::DMatrix;

/// Joint-space inertia matrix `M(q)` (full symmetric, nv × nv). Writes `data.mass_matrix`,
/// `data.ycrb` and `data.parent_x_joint`.
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>> {
    check_len("q", model.nq, q.len())?;
    crate::kinematics::check_data(model, data)?;
    let n = model.njoints();
    let nv = model.nv;
    for i in 0..n {
        data.parent_x_joint[i] = joint_transform(model, i, q);
        data.ycrb[i] = model.body_inertia_origin[i];
    }
    let m = data.mass_matrix.as_mut_slice();
    // Column-major nv × nv: entry (r, c) is m[c * nv + r]; both triangles are written.
    let mut set = |r: usize, c: usize, val: f64| {
        m[c * nv + r] = val;
        m[r * nv + c] = val;
    };
    for i in (0..n).rev() {
        let ji = &model.joints[i];
        let yi: InertiaOrigin = data.ycrb[i];
        if let JointType::FreeFlyer = ji.jtype {
            // The root block is the composite inertia itself, [lin; ang] ordering:
            // [[m I, −[h]×], [[h]×, I_O]] (a free-flyer is always the root: no ancestors).
            let (b, h) = (ji.idx_v, yi.first_moment);
            let hx = crate::spatial::skew(&h);
            for r in 0..3 {
                for c in 0..3 {
                    set(b + r, b + c, if r == c { yi.mass } else { 0.0 });
                    set(b + r, b + 3 + c, -hx[(r, c)]);
                    set(b + 3 + r, b + 3 + c, yi.inertia_origin[(r, c)]);
                }
            }
            continue;
        }
        for k in 0..ji.nv() {
            // F = Ic_i S_i[:, k], carried up the support chain in each ancestor's frame.
            let col = ji.idx_v + k;
            let mut f: Force = yi.mul_motion(&ji.jtype.subspace_column(k));
            let mut jj = i;
            loop {
                let jm = &model.joints[jj];
                match jm.jtype {
                    JointType::FreeFlyer => {
                        let b = jm.idx_v;
                        for r in 0..3 {
                            set(b + r, col, f.lin[r]);
                            set(b + 3 + r, col, f.ang[r]);
                        }
                    }
                    _ => set(jm.idx_v, col, jm.jtype.project_force_1(&f)),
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
