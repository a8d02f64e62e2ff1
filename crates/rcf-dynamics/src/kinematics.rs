//! Forward kinematics: joint and frame placements, body velocities and accelerations, frame
//! velocities and classical accelerations.

use crate::data::Data;
use crate::error::{DynamicsError, Result};
use crate::model::{FrameId, Model};
use crate::spatial::{Motion, Se3};
use nalgebra::Vector3;

/// In which frame a frame quantity (velocity, acceleration, Jacobian) is expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReferenceFrame {
    /// The frame's own axes and origin.
    Local,
    /// World axes, reference point at the world origin (spatial/Plücker world coordinates).
    World,
    /// World axes, reference point at the frame's origin (the usual "foot velocity in world").
    LocalWorldAligned,
}

pub(crate) fn check_len(what: &'static str, expected: usize, found: usize) -> Result<()> {
    if expected != found {
        return Err(DynamicsError::SizeMismatch { what, expected, found });
    }
    Ok(())
}

/// Checks that `data` was made for `model` ([`Data::new`]): its buffers have the model's joint,
/// frame and velocity counts.
pub(crate) fn check_data(model: &Model, data: &Data) -> Result<()> {
    let found = (data.parent_x_joint.len(), data.world_x_frame.len(), data.tau.len());
    if found != (model.njoints(), model.frames.len(), model.nv) {
        return Err(DynamicsError::DataMismatch {
            expected_joints: model.njoints(),
            expected_frames: model.frames.len(),
            expected_nv: model.nv,
            found_joints: found.0,
            found_frames: found.1,
            found_nv: found.2,
        });
    }
    Ok(())
}

/// Checks that `frame` is a frame of `model` and `data` was made for it.
pub(crate) fn check_frame(model: &Model, data: &Data, frame: FrameId) -> Result<()> {
    if frame >= model.frames.len() {
        return Err(DynamicsError::FrameOutOfRange { frame, count: model.frames.len() });
    }
    check_data(model, data)
}

/// Joint `i`'s frame in its parent: `placement_i * M_j(q_i)`.
///
/// Revolute joints about a coordinate axis (every HyQ joint) take a fast path: the placement's
/// columns are rotated in place (12 multiplications instead of Rodrigues' formula and a 3×3
/// product).
#[inline]
pub(crate) fn joint_transform(model: &Model, i: usize, q: &[f64]) -> Se3 {
    joint_transform_inlined(model, i, q)
}

/// [`joint_transform`], always inlined: the root-frame CRBA's loop of joint transforms keeps the
/// result in registers (a call returns it through memory, written in 8- and 16-byte pieces at
/// other offsets than the copy's 16-byte loads, which stalls the processor's store forwarding).
#[inline(always)]
pub(crate) fn joint_transform_inlined(model: &Model, i: usize, q: &[f64]) -> Se3 {
    let j = &model.joints[i];
    if let crate::joint::JointType::Revolute { axis } = j.jtype {
        let p = &j.placement.rot;
        let (c0, c1, c2) = (p.column(0).into_owned(), p.column(1).into_owned(), p.column(2).into_owned());
        let cols = if axis.x == 0.0 && axis.y == 0.0 {
            let (s, c) = (q[j.idx_q] * axis.z).sin_cos();
            Some([c0 * c + c1 * s, c1 * c - c0 * s, c2])
        } else if axis.y == 0.0 && axis.z == 0.0 {
            let (s, c) = (q[j.idx_q] * axis.x).sin_cos();
            Some([c0, c1 * c + c2 * s, c2 * c - c1 * s])
        } else if axis.x == 0.0 && axis.z == 0.0 {
            let (s, c) = (q[j.idx_q] * axis.y).sin_cos();
            Some([c0 * c - c2 * s, c1, c0 * s + c2 * c])
        } else {
            None
        };
        if let Some([a, b, c]) = cols {
            return Se3 { rot: nalgebra::Matrix3::from_columns(&[a, b, c]), trans: j.placement.trans };
        }
    }
    let mj = j.jtype.transform(&q[j.idx_q..j.idx_q + j.nq()]);
    j.placement.compose(&mj)
}

/// Placements of every joint: writes `parent_x_joint` and `world_x_joint`.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    check_len("q", model.nq, q.len())?;
    check_data(model, data)?;
    for i in 0..model.njoints() {
        data.parent_x_joint[i] = joint_transform(model, i, q);
    }
    world_placements(model, data);
    Ok(())
}

/// `world_x_joint` from the placements `data.parent_x_joint` already holds (root first).
pub(crate) fn world_placements(model: &Model, data: &mut Data) {
    for i in 0..model.njoints() {
        let x = data.parent_x_joint[i];
        data.world_x_joint[i] = match model.joints[i].parent {
            Some(p) => data.world_x_joint[p].compose(&x),
            None => x,
        };
    }
}

/// Placements and body twists: writes `parent_x_joint`, `world_x_joint`, `joint_motion` and `v`.
pub fn forward_kinematics_vel(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    check_len("v", model.nv, v.len())?;
    forward_kinematics(model, data, q)?;
    for i in 0..model.njoints() {
        let j = &model.joints[i];
        let sm = j.jtype.motion(&v[j.idx_v..j.idx_v + j.nv()]);
        data.joint_motion[i] = sm;
        data.v[i] = match j.parent {
            Some(p) => data.parent_x_joint[i].inv_act_motion(&data.v[p]) + sm,
            None => sm,
        };
    }
    Ok(())
}

/// Placements, twists and spatial accelerations (without gravity): writes what
/// [`forward_kinematics_vel`] writes, and `a`.
pub fn forward_kinematics_acc(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: &[f64]) -> Result<()> {
    check_len("a", model.nv, a.len())?;
    forward_kinematics_vel(model, data, q, v)?;
    for i in 0..model.njoints() {
        let j = &model.joints[i];
        let sa = j.jtype.motion(&a[j.idx_v..j.idx_v + j.nv()]);
        data.a[i] = match j.parent {
            Some(p) => {
                data.parent_x_joint[i].inv_act_motion(&data.a[p]) + sa + data.v[i].cross_motion(&data.joint_motion[i])
            }
            None => sa + data.v[i].cross_motion(&data.joint_motion[i]),
        };
    }
    Ok(())
}

/// Writes `world_x_frame` for every frame (after [`forward_kinematics`]).
pub fn update_frame_placements(model: &Model, data: &mut Data) -> Result<()> {
    check_data(model, data)?;
    for (k, f) in model.frames.iter().enumerate() {
        data.world_x_frame[k] = match f.parent {
            Some(j) => data.world_x_joint[j].compose(&f.placement),
            None => f.placement,
        };
    }
    Ok(())
}

/// Placement of one frame in the world (after [`forward_kinematics`]), without touching `data`.
/// An error for a frame index out of range or a `data` of another model.
#[inline]
pub fn frame_placement(model: &Model, data: &Data, frame: FrameId) -> Result<Se3> {
    check_frame(model, data, frame)?;
    Ok(placement(model, data, frame))
}

/// [`frame_placement`] of a checked frame.
fn placement(model: &Model, data: &Data, frame: FrameId) -> Se3 {
    let f = &model.frames[frame];
    match f.parent {
        Some(j) => data.world_x_joint[j].compose(&f.placement),
        None => f.placement,
    }
}

fn express(model: &Model, data: &Data, frame: FrameId, m_joint: &Motion, rf: ReferenceFrame) -> Motion {
    let f = &model.frames[frame];
    let local = f.placement.inv_act_motion(m_joint);
    match rf {
        ReferenceFrame::Local => local,
        ReferenceFrame::World => match f.parent {
            Some(j) => data.world_x_joint[j].act_motion(m_joint),
            None => Motion::zero(),
        },
        ReferenceFrame::LocalWorldAligned => {
            let r = placement(model, data, frame).rot;
            Motion { lin: r * local.lin, ang: r * local.ang }
        }
    }
}

/// Twist of a frame (after [`forward_kinematics_vel`]). An error for a frame index out of range
/// or a `data` of another model.
pub fn frame_velocity(model: &Model, data: &Data, frame: FrameId, rf: ReferenceFrame) -> Result<Motion> {
    check_frame(model, data, frame)?;
    Ok(match model.frames[frame].parent {
        Some(j) => express(model, data, frame, &data.v[j], rf),
        None => Motion::zero(),
    })
}

/// Spatial acceleration of a frame (after [`forward_kinematics_acc`]). An error for a frame index
/// out of range or a `data` of another model.
pub fn frame_acceleration(model: &Model, data: &Data, frame: FrameId, rf: ReferenceFrame) -> Result<Motion> {
    check_frame(model, data, frame)?;
    Ok(match model.frames[frame].parent {
        Some(j) => express(model, data, frame, &data.a[j], rf),
        None => Motion::zero(),
    })
}

/// Classical acceleration of a frame: `[p̈ of the frame origin; ω̇]`, in `Local` or world-aligned
/// axes (`World` is treated as `LocalWorldAligned`: a classical acceleration has no reference
/// point to move). Needs `a` from [`forward_kinematics_acc`]. An error for a frame index out of
/// range or a `data` of another model.
pub fn frame_classical_acceleration(model: &Model, data: &Data, frame: FrameId, rf: ReferenceFrame) -> Result<Motion> {
    check_frame(model, data, frame)?;
    let Some(j) = model.frames[frame].parent else { return Ok(Motion::zero()) };
    Ok(classical(model, data, frame, &data.a[j], rf))
}

fn classical(model: &Model, data: &Data, frame: FrameId, a_joint: &Motion, rf: ReferenceFrame) -> Motion {
    let f = &model.frames[frame];
    let j = f.parent.expect("frame on a body");
    let v = f.placement.inv_act_motion(&data.v[j]);
    let a = f.placement.inv_act_motion(a_joint);
    let local = Motion { lin: a.lin + v.ang.cross(&v.lin), ang: a.ang };
    match rf {
        ReferenceFrame::Local => local,
        _ => {
            let r = placement(model, data, frame).rot;
            Motion { lin: r * local.lin, ang: r * local.ang }
        }
    }
}

/// The drift term `J̇ q̇` of a frame's classical acceleration: `[p̈; ω̇]` with all joint
/// accelerations zero. Needs [`forward_kinematics_vel`] only (walks the frame's support chain).
/// An error for a frame index out of range or a `data` of another model.
pub fn frame_jacobian_drift(model: &Model, data: &Data, frame: FrameId, rf: ReferenceFrame) -> Result<Motion> {
    check_frame(model, data, frame)?;
    let Some(jf) = model.frames[frame].parent else { return Ok(Motion::zero()) };
    let mut a = Motion::zero();
    for k in model.supports(jf) {
        let bias = data.v[k].cross_motion(&data.joint_motion[k]);
        a = if model.joints[k].parent.is_some() { data.parent_x_joint[k].inv_act_motion(&a) + bias } else { bias };
    }
    Ok(classical(model, data, frame, &a, rf))
}

/// World position of a frame's origin (after [`forward_kinematics`]). An error for a frame index
/// out of range or a `data` of another model.
#[inline]
pub fn frame_position(model: &Model, data: &Data, frame: FrameId) -> Result<Vector3<f64>> {
    Ok(frame_placement(model, data, frame)?.trans)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::joint::JointType;
    use crate::model::{JointLimits, ModelBuilder};
    use crate::spatial::Inertia;
    use nalgebra::{Matrix3, Vector3};

    /// The axis-aligned fast path of `joint_transform` equals the generic Rodrigues path.
    #[test]
    fn axis_aligned_fast_path_equals_rodrigues() {
        let place = Se3::from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.5, 0.6]);
        for axis in [Vector3::x(), Vector3::y(), Vector3::z(), -Vector3::x(), -Vector3::y(), -Vector3::z()] {
            let mut b = ModelBuilder::new("one");
            let body = Inertia::new(1.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::identity() * 0.01);
            b.add_joint("j", None, JointType::Revolute { axis }, place, JointLimits::unbounded(), body).unwrap();
            let m = b.build().unwrap();
            for q in [0.0, 0.7, -2.3] {
                let fast = joint_transform(&m, 0, &[q]);
                let slow = place.compose(&JointType::Revolute { axis }.transform(&[q]));
                assert!(fast.distance_amax(&slow) < 1e-15, "{axis:?} {q}");
            }
        }
    }
}
