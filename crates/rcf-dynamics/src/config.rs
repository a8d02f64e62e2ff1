//! Configuration-space operations: neutral and random configurations, `integrate` and
//! `difference` on the Lie group (SE(3) for a free-flyer, ℝ for one-DoF joints).

use crate::error::{DynamicsError, Result};
use crate::joint::JointType;
use crate::kinematics::check_len;
use crate::model::Model;
use crate::spatial::{exp6, log6, Motion, Se3};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// The neutral configuration: base at the origin with identity orientation, joints at zero.
pub fn neutral(model: &Model) -> Vec<f64> {
    let mut q = vec![0.0; model.nq];
    for j in &model.joints {
        if let JointType::FreeFlyer = j.jtype {
            q[j.idx_q + 6] = 1.0;
        }
    }
    q
}

/// A random configuration: one-DoF joints uniform within their limits (within ±π, or ±1 m for
/// prismatic joints, where a limit is infinite), a free-flyer uniform in `[-1, 1]³` with a uniform
/// random orientation. `uniform` must return numbers uniform in `[0, 1)`.
pub fn random_configuration(model: &Model, uniform: &mut dyn FnMut() -> f64) -> Vec<f64> {
    let mut q = vec![0.0; model.nq];
    for j in &model.joints {
        match j.jtype {
            JointType::FreeFlyer => {
                for k in 0..3 {
                    q[j.idx_q + k] = 2.0 * uniform() - 1.0;
                }
                // Shoemake's uniform random rotation.
                let (u1, u2, u3) = (uniform(), uniform(), uniform());
                let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
                let tau = std::f64::consts::TAU;
                let quat = [a * (tau * u2).sin(), a * (tau * u2).cos(), b * (tau * u3).sin(), b * (tau * u3).cos()];
                q[j.idx_q + 3..j.idx_q + 7].copy_from_slice(&quat);
            }
            JointType::Revolute { .. } | JointType::Prismatic { .. } => {
                let span = if matches!(j.jtype, JointType::Revolute { .. }) { std::f64::consts::PI } else { 1.0 };
                let lo = if j.limits.lower.is_finite() { j.limits.lower } else { -span };
                let hi = if j.limits.upper.is_finite() { j.limits.upper } else { span };
                q[j.idx_q] = lo + (hi - lo) * uniform();
            }
        }
    }
    q
}

/// Base pose of a free-flyer configuration slice `[x y z qx qy qz qw]`.
pub fn free_flyer_pose(qj: &[f64]) -> Se3 {
    let quat = UnitQuaternion::new_normalize(Quaternion::new(qj[6], qj[3], qj[4], qj[5]));
    Se3::from_quaternion(&quat, Vector3::new(qj[0], qj[1], qj[2]))
}

/// `q_out = q ⊕ v`: the configuration reached from `q` by moving with the constant generalised
/// velocity `v` for unit time (scale `v` by `dt` for a time step). A free-flyer moves by the SE(3)
/// exponential of its local twist, so `v` is the base velocity in the base frame.
pub fn integrate(model: &Model, q: &[f64], v: &[f64], q_out: &mut [f64]) -> Result<()> {
    check_len("q", model.nq, q.len())?;
    check_len("v", model.nv, v.len())?;
    check_len("q_out", model.nq, q_out.len())?;
    for j in &model.joints {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match j.jtype {
            JointType::FreeFlyer => {
                let m = Motion {
                    lin: Vector3::new(v[iv], v[iv + 1], v[iv + 2]),
                    ang: Vector3::new(v[iv + 3], v[iv + 4], v[iv + 5]),
                };
                let x = free_flyer_pose(&q[iq..iq + 7]).compose(&exp6(&m));
                // Renormalise from the rotation (keeps the quaternion continuous with the input's sign).
                let mut quat = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(x.rot));
                let q_in = Quaternion::new(q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]);
                if quat.coords.dot(&q_in.coords) < 0.0 {
                    quat = UnitQuaternion::new_unchecked(-quat.into_inner());
                }
                let c = quat.coords; // [i, j, k, w]
                q_out[iq..iq + 7].copy_from_slice(&[x.trans.x, x.trans.y, x.trans.z, c[0], c[1], c[2], c[3]]);
            }
            _ => q_out[iq] = q[iq] + v[iv],
        }
    }
    Ok(())
}

/// `v = q1 ⊖ q0`: the generalised velocity with `integrate(q0, v) = q1`.
pub fn difference(model: &Model, q0: &[f64], q1: &[f64], v_out: &mut [f64]) -> Result<()> {
    check_len("q0", model.nq, q0.len())?;
    check_len("q1", model.nq, q1.len())?;
    check_len("v_out", model.nv, v_out.len())?;
    for j in &model.joints {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match j.jtype {
            JointType::FreeFlyer => {
                let x0 = free_flyer_pose(&q0[iq..iq + 7]);
                let x1 = free_flyer_pose(&q1[iq..iq + 7]);
                let m = log6(&x0.inverse().compose(&x1));
                v_out[iv..iv + 3].copy_from_slice(m.lin.as_slice());
                v_out[iv + 3..iv + 6].copy_from_slice(m.ang.as_slice());
            }
            _ => v_out[iv] = q1[iq] - q0[iq],
        }
    }
    Ok(())
}

/// Checks a configuration: right size, finite, unit quaternions (within 1e-6).
pub fn check_configuration(model: &Model, q: &[f64]) -> Result<()> {
    check_len("q", model.nq, q.len())?;
    if let Some((k, &x)) = q.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(DynamicsError::NonFinite { element: format!("q[{k}]"), field: "configuration", value: x });
    }
    for j in &model.joints {
        if let JointType::FreeFlyer = j.jtype {
            let n: f64 = q[j.idx_q + 3..j.idx_q + 7].iter().map(|x| x * x).sum::<f64>().sqrt();
            if (n - 1.0).abs() > 1e-6 {
                return Err(DynamicsError::NonFinite {
                    element: format!("joint '{}' quaternion", j.name),
                    field: "unit norm (|q| = 1)",
                    value: n,
                });
            }
        }
    }
    Ok(())
}
