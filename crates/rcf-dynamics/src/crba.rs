//! Composite rigid-body algorithm for the joint-space mass matrix (Featherstone, RBDA §6.2), in
//! two conventions (Pinocchio's names):
//!
//! - [`crba`] works in each tree's **root frame** (Pinocchio's `WORLD` convention, with the root
//!   joint's frame in place of the world so that the numbers do not grow with the distance from
//!   the world origin): every body's inertia is moved once into that frame, composites are plain
//!   sums, and `M[a][c] = s_aᵀ (I^c_c s_c)` is one six-term product per entry, `s` being the
//!   joints' motion columns in the root frame.
//! - [`crba_local`] works in each joint's own frame (Featherstone's original, Pinocchio's
//!   `LOCAL`): the force column `I^c_c s_c` is carried up the support chain one joint at a time.
//!   It costs a force transform per entry; the simulator and the controller use it because their
//!   recorded runs depend on its rounding.
//!
//! Composite inertias are kept in origin form (`InertiaOrigin`: mass, first moment, inertia
//! about the frame's origin), in which adding a child's composite is a plain sum. Both return the
//! same matrix up to rounding (the tests compare them and Pinocchio's).

use crate::data::Data;
use crate::error::Result;
use crate::joint::JointType;
use crate::kinematics::{check_len, joint_transform, joint_transform_inlined};
use crate::lanes::{Composite, Frame, Spatial, V3};
use crate::model::Model;
use crate::spatial::{Force, InertiaOrigin, Motion};
use nalgebra::{DMatrix, Vector3};

/// Joint-space inertia matrix `M(q)` (full symmetric, nv × nv), computed in each tree's root
/// frame. Writes `data.mass_matrix` and `data.parent_x_joint`, and its own workspace (the
/// placements, motion columns, force columns and composites in the root frame, in the packed
/// layout of `lanes`).
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>> {
    check_len("q", model.nq, q.len())?;
    crate::kinematics::check_data(model, data)?;
    root_frame_placements(model, data, q);
    composites_and_forces(model, data);
    mass_matrix_rows(model, data);
    Ok(&data.mass_matrix)
}

/// The backward pass of [`crba`]: each subtree's composite inertia (plain sums in the root frame)
/// and each one-DoF joint's force column `F_c = I^c s_c`.
fn composites_and_forces(model: &Model, data: &mut Data) {
    let w = &mut data.root_frame;
    for i in (0..model.njoints()).rev() {
        let j = &model.joints[i];
        let yi = w.composites[i];
        if j.nv() == 1 {
            w.forces[j.idx_v] = yi.mul_motion(&w.columns[j.idx_v]);
        }
        if let Some(p) = j.parent {
            w.composites[p] += yi;
        }
    }
}

/// `M` row by row: a joint's row holds its entries with the DoFs of its subtree (a contiguous
/// range, the joints being in depth-first order), `M[r][c] = s_rᵀ F_c`; a free-flyer root's six
/// rows are the forces themselves (its columns are the unit motions of the root frame) and its
/// own block its composite. Both triangles are written.
fn mass_matrix_rows(model: &Model, data: &mut Data) {
    let nv = model.nv;
    let w = &data.root_frame;
    let m = data.mass_matrix.as_mut_slice();
    for (a, ja) in model.joints.iter().enumerate() {
        let end = model.joints.get(model.subtree_end[a]).map_or(nv, |j| j.idx_v);
        let r = ja.idx_v;
        if let JointType::FreeFlyer = ja.jtype {
            free_flyer_block(m, nv, r, &w.composites[a].to_inertia_origin());
            free_flyer_rows(m, nv, r, &w.forces[r + 6..end]);
        } else {
            let s = w.columns[r];
            for (c, f) in w.forces.iter().enumerate().take(end).skip(r) {
                set_symmetric(m, nv, r, c, s.dot(f));
            }
        }
    }
}

/// A free-flyer's six rows `b..b + 6` and columns with the DoFs `b + 6..` of its subtree, whose
/// force columns are `forces`: `M[b + k][c] = M[c][b + k] = F_c[k]`. Column `c`'s six entries
/// are one contiguous run, and so are row `b + k`'s entries (column `b + k`, `M` being
/// symmetric): each written as a run.
fn free_flyer_rows(m: &mut [f64], nv: usize, b: usize, forces: &[Spatial]) {
    let first = b + 6;
    for (c, f) in (first..).zip(forces) {
        m[c * nv + b..c * nv + b + 6].copy_from_slice(&f.six());
    }
    for k in 0..6 {
        let start = (b + k) * nv + first;
        for (x, f) in m[start..start + forces.len()].iter_mut().zip(forces) {
            *x = f.six()[k];
        }
    }
}

/// `M[b + k][c] = M[c][b + k] = six[k]` for the six rows `b..b + 6` of a free-flyer: one
/// contiguous run of column `c`, then row by row.
#[inline(always)]
fn set_free_flyer_rows(m: &mut [f64], nv: usize, b: usize, c: usize, six: [f64; 6]) {
    m[c * nv + b..c * nv + b + 6].copy_from_slice(&six);
    for (k, &x) in six.iter().enumerate() {
        m[(b + k) * nv + c] = x;
    }
}

/// `M[r][c] = M[c][r] = val` in a column-major `nv × nv` slice.
#[inline(always)]
fn set_symmetric(m: &mut [f64], nv: usize, r: usize, c: usize, val: f64) {
    m[c * nv + r] = val;
    m[r * nv + c] = val;
}

/// The forward pass of [`crba`]: each joint's placement in its parent (`parent_x_joint`) and in
/// its tree's root frame (a root's children: their placement itself), its body's inertia in that
/// frame (summed into composites by the backward pass) and its motion columns there (a root's are
/// its own subspace columns).
fn root_frame_placements(model: &Model, data: &mut Data, q: &[f64]) {
    // The joint transforms first, in a loop of their own: they are independent of one another
    // (each a `sin_cos`), and the processor overlaps them there.
    for i in 0..model.njoints() {
        data.parent_x_joint[i] = joint_transform_inlined(model, i, q);
    }
    let w = &mut data.root_frame;
    for i in 0..model.njoints() {
        let j = &model.joints[i];
        let px = &data.parent_x_joint[i];
        let body = &model.body_inertia_origin[i];
        match j.parent {
            None => {
                w.composites[i] = Composite::from_inertia_origin(body);
                for k in 0..j.nv() {
                    w.columns[j.idx_v + k] = packed_motion(&j.jtype.subspace_column(k));
                }
            }
            Some(p) => {
                let rx = match model.joints[p].parent {
                    None => Frame::from_se3(px),
                    Some(_) => w.placements[p].compose(px),
                };
                w.placements[i] = rx;
                w.composites[i] = Composite::moved(body, &rx);
                w.columns[j.idx_v] = one_dof_column(&j.jtype, &rx);
            }
        }
    }
}

/// A motion vector in the packed layout.
fn packed_motion(m: &Motion) -> Spatial {
    Spatial { lin: V3::from_vector(&m.lin), ang: V3::from_vector(&m.ang) }
}

/// The motion column of a one-DoF joint whose frame is `x` in the root frame: `x · S`. An axis
/// along a coordinate axis of the joint frame (most URDF joints) selects a column of the rotation
/// instead of multiplying by it.
#[inline]
fn one_dof_column(jtype: &JointType, x: &Frame) -> Spatial {
    let rotate = |axis: &Vector3<f64>| -> V3 {
        match (0..3).find(|&k| axis[k] == 1.0 && axis[(k + 1) % 3] == 0.0 && axis[(k + 2) % 3] == 0.0) {
            Some(k) => x.rot.c[k],
            None => x.rot.mul_vec(V3::from_vector(axis)),
        }
    };
    match jtype {
        JointType::Revolute { axis } => {
            let w = rotate(axis);
            Spatial { lin: x.trans.cross(w), ang: w }
        }
        JointType::Prismatic { axis } => Spatial { lin: rotate(axis), ang: V3::default() },
        // A free-flyer is always a root (ModelBuilder::build checks it): never reached.
        JointType::FreeFlyer => Spatial::default(),
    }
}

/// A free-flyer root's own 6 × 6 block: its composite inertia `y` in its frame, `[lin; ang]`
/// ordering, `[[m I, −[h]×], [[h]×, I_O]]` (a free-flyer is always the root: no ancestors).
fn free_flyer_block(m: &mut [f64], nv: usize, b: usize, y: &InertiaOrigin) {
    let hx = crate::spatial::skew(&y.first_moment);
    for r in 0..3 {
        for c in 0..3 {
            set_symmetric(m, nv, b + r, b + c, if r == c { y.mass } else { 0.0 });
            set_symmetric(m, nv, b + r, b + 3 + c, -hx[(r, c)]);
            set_symmetric(m, nv, b + 3 + r, b + 3 + c, y.inertia_origin[(r, c)]);
        }
    }
}

/// Joint-space inertia matrix `M(q)` (full symmetric, nv × nv) in the local convention: each
/// force column carried up its support chain in each ancestor's frame. Writes
/// `data.mass_matrix`, `data.ycrb` (composites in each joint's frame) and `data.parent_x_joint`.
/// The simulator and the controller use it (their run logs depend on its rounding); [`crba`] is
/// the faster general-purpose call.
pub fn crba_local<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>> {
    check_len("q", model.nq, q.len())?;
    crate::kinematics::check_data(model, data)?;
    let n = model.njoints();
    let nv = model.nv;
    for i in 0..n {
        data.parent_x_joint[i] = joint_transform(model, i, q);
        data.ycrb[i] = model.body_inertia_origin[i];
    }
    let m = data.mass_matrix.as_mut_slice();
    for i in (0..n).rev() {
        let ji = &model.joints[i];
        let yi: InertiaOrigin = data.ycrb[i];
        if let JointType::FreeFlyer = ji.jtype {
            free_flyer_block(m, nv, ji.idx_v, &yi);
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
                    JointType::FreeFlyer => set_free_flyer_rows(m, nv, jm.idx_v, col, force_six(&f)),
                    _ => set_symmetric(m, nv, jm.idx_v, col, jm.jtype.project_force_1(&f)),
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

/// The six numbers `[lin; ang]` of a force.
#[inline(always)]
fn force_six(f: &Force) -> [f64; 6] {
    [f.lin.x, f.lin.y, f.lin.z, f.ang.x, f.ang.y, f.ang.z]
}
