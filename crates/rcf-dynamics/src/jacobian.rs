//! Joint and frame Jacobians.

use crate::data::Data;
use crate::error::Result;
use crate::kinematics::{check_len, forward_kinematics, frame_placement, ReferenceFrame};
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

/// The Jacobian columns from the current `world_x_joint` (no kinematics).
pub(crate) fn fill_joint_jacobians(model: &Model, data: &mut Data) {
    for (i, j) in model.joints.iter().enumerate() {
        let x = data.world_x_joint[i];
        for k in 0..j.nv() {
            let m = x.act_motion(&j.jtype.subspace_column(k));
            let c = j.idx_v + k;
            data.jacobian[(0, c)] = m.lin.x;
            data.jacobian[(1, c)] = m.lin.y;
            data.jacobian[(2, c)] = m.lin.z;
            data.jacobian[(3, c)] = m.ang.x;
            data.jacobian[(4, c)] = m.ang.y;
            data.jacobian[(5, c)] = m.ang.z;
        }
    }
}

/// The 6 × nv Jacobian of a frame (rows `[lin; ang]`) in `rf`, written into `out`. Needs
/// [`compute_joint_jacobians`]. Columns of joints that do not move the frame are zero.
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
    out.fill(0.0);
    let Some(jf) = model.frames[frame].parent else { return Ok(()) };
    let wf = frame_placement(model, data, frame);
    let p = wf.trans;
    for &ji in &model.supports[jf] {
        let j = &model.joints[ji];
        for k in 0..j.nv() {
            let c = j.idx_v + k;
            let mut lin = nalgebra::Vector3::new(data.jacobian[(0, c)], data.jacobian[(1, c)], data.jacobian[(2, c)]);
            let mut ang = nalgebra::Vector3::new(data.jacobian[(3, c)], data.jacobian[(4, c)], data.jacobian[(5, c)]);
            match rf {
                ReferenceFrame::World => {}
                ReferenceFrame::LocalWorldAligned => lin += ang.cross(&p),
                ReferenceFrame::Local => {
                    lin = wf.rot.tr_mul(&(lin + ang.cross(&p)));
                    ang = wf.rot.tr_mul(&ang);
                }
            }
            out[(0, c)] = lin.x;
            out[(1, c)] = lin.y;
            out[(2, c)] = lin.z;
            out[(3, c)] = ang.x;
            out[(4, c)] = ang.y;
            out[(5, c)] = ang.z;
        }
    }
    Ok(())
}
