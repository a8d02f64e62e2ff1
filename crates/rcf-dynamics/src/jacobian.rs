//! Joint and frame Jacobians.

use crate::data::Data;
use crate::error::Result;
use crate::kinematics::{
    check_data, check_frame, check_len, forward_kinematics, frame_placement, world_placements, ReferenceFrame,
};
use crate::model::{FrameId, Model};
use nalgebra::DMatrix;

/// Forward kinematics plus the world-frame joint Jacobian `data.jacobian` (6 × nv, rows
/// `[lin; ang]`): column `k` is the world-frame spatial motion (Plücker coordinates, reference
/// point at the world origin) produced by a unit rate of velocity coordinate `k`.
pub fn compute_joint_jacobians(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    forward_kinematics(model, data, q)?;
    fill_joint_jacobians(model, data);
    Ok(())
}

/// [`compute_joint_jacobians`] at the joint placements `data.parent_x_joint` already holds
/// (written by [`crate::rnea()`], [`crate::crba()`] or any other algorithm that takes `q`): the
/// same `world_x_joint` and `data.jacobian`, to the last bit, without recomputing the joint
/// transforms. An error for a `data` made for another model.
pub fn compute_joint_jacobians_at_placements(model: &Model, data: &mut Data) -> Result<()> {
    check_data(model, data)?;
    world_placements(model, data);
    fill_joint_jacobians(model, data);
    Ok(())
}

/// The Jacobian columns from the current `world_x_joint` (no kinematics).
pub(crate) fn fill_joint_jacobians(model: &Model, data: &mut Data) {
    for (i, j) in model.joints.iter().enumerate() {
        let x = data.world_x_joint[i];
        for k in 0..j.nv() {
            let m = x.act_motion(&j.jtype.subspace_column(k));
            let col = &mut data.jacobian.as_mut_slice()[6 * (j.idx_v + k)..6 * (j.idx_v + k) + 6];
            col.copy_from_slice(&[m.lin.x, m.lin.y, m.lin.z, m.ang.x, m.ang.y, m.ang.z]);
        }
    }
}

/// The 6 × nv Jacobian of a frame (rows `[lin; ang]`) in `rf`, written into `out`. Needs
/// [`compute_joint_jacobians`]. Columns of joints that do not move the frame are zero. An error
/// for a frame index out of range, a `data` of another model or an `out` not 6 × nv.
/// `J v` is the frame's twist in `rf` (see [`crate::frame_velocity`]).
pub fn frame_jacobian(
    model: &Model,
    data: &Data,
    frame: FrameId,
    rf: ReferenceFrame,
    out: &mut DMatrix<f64>,
) -> Result<()> {
    check_len("frame Jacobian rows", 6, out.nrows())?;
    check_len("frame Jacobian columns (nv)", model.nv, out.ncols())?;
    check_frame(model, data, frame)?;
    out.as_mut_slice().fill(0.0);
    let Some(jf) = model.frames[frame].parent else { return Ok(()) };
    let wf = frame_placement(model, data, frame)?;
    let p = wf.trans;
    // Column-major 6 × nv storage: column c is the slice [6c, 6c + 6).
    let src = data.jacobian.as_slice();
    for ji in model.supports(jf) {
        let j = &model.joints[ji];
        for k in 0..j.nv() {
            let c = j.idx_v + k;
            let s = &src[6 * c..6 * c + 6];
            let mut lin = nalgebra::Vector3::new(s[0], s[1], s[2]);
            let mut ang = nalgebra::Vector3::new(s[3], s[4], s[5]);
            match rf {
                ReferenceFrame::World => {}
                ReferenceFrame::LocalWorldAligned => lin += ang.cross(&p),
                ReferenceFrame::Local => {
                    lin = wf.rot.tr_mul(&(lin + ang.cross(&p)));
                    ang = wf.rot.tr_mul(&ang);
                }
            }
            out.as_mut_slice()[6 * c..6 * c + 6].copy_from_slice(&[lin.x, lin.y, lin.z, ang.x, ang.y, ang.z]);
        }
    }
    Ok(())
}
