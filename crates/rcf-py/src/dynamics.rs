//! `rcf.Model`: a rigid-body model and its workspace, with Pinocchio's algorithms.

use crate::arrays::{array1, array2_col_major, value_err, values, Vector};
use nalgebra::DMatrix;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rcf_dynamics::{Data, FrameId, ReferenceFrame, RootJoint};
use std::path::PathBuf;

/// A rigid-body tree (from a URDF, or the embedded HyQ) with its workspace.
///
/// Configurations `q` have `nq` entries (a floating base first: position, then the quaternion
/// `x, y, z, w`), velocities and accelerations `nv` (the base twist in the base frame first).
#[pyclass(module = "rcf")]
pub struct Model {
    pub(crate) model: rcf_dynamics::Model,
    data: Data,
    jacobian: DMatrix<f64>,
}

impl Model {
    pub(crate) fn wrap(model: rcf_dynamics::Model) -> Self {
        let data = Data::new(&model);
        let jacobian = DMatrix::zeros(6, model.nv);
        Self { model, data, jacobian }
    }

    /// A frame given by name or index.
    fn frame(&self, frame: &Bound<'_, PyAny>) -> PyResult<FrameId> {
        if let Ok(i) = frame.extract::<usize>() {
            if i < self.model.frames.len() {
                return Ok(i);
            }
            return Err(PyValueError::new_err(format!(
                "frame: expected an index below {}, found {i}",
                self.model.frames.len()
            )));
        }
        let name: String =
            frame.extract().map_err(|_| PyValueError::new_err("frame: expected a frame name (str) or index (int)"))?;
        self.model.frame_id(&name).map_err(value_err)
    }
}

fn reference_frame(name: &str) -> PyResult<ReferenceFrame> {
    match name {
        "local" => Ok(ReferenceFrame::Local),
        "world" => Ok(ReferenceFrame::World),
        "local_world_aligned" => Ok(ReferenceFrame::LocalWorldAligned),
        _ => Err(PyValueError::new_err(format!(
            "reference: expected 'local', 'world' or 'local_world_aligned', found '{name}'"
        ))),
    }
}

#[pymethods]
impl Model {
    /// The model of a URDF file; `floating=True` puts a free-flyer joint under its root link.
    #[staticmethod]
    #[pyo3(signature = (path, floating = true))]
    fn from_urdf(path: PathBuf, floating: bool) -> PyResult<Self> {
        let root = if floating { RootJoint::FreeFlyer } else { RootJoint::Fixed };
        let m = rcf_dynamics::model_from_urdf_file(&path, root)
            .map_err(|e| PyValueError::new_err(format!("{}: {e}", path.display())))?;
        Ok(Self::wrap(m))
    }

    /// The embedded HyQ (floating base).
    #[staticmethod]
    fn hyq() -> Self {
        Self::wrap(rcf_dynamics::hyq::model())
    }

    /// The SRDF-style standing configuration of the embedded HyQ's joints applied to this model
    /// (`models/hyq/standing.toml`; base at the origin, foot-sphere centres on z = 0).
    fn standing<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = rcf_dynamics::hyq::pose(&self.model, "standing").map_err(value_err)?;
        Ok(array1(py, &q))
    }

    /// Configuration size.
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq
    }

    /// Velocity size.
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv
    }

    /// Joint names, the root joint first.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Frame names (links and joints), by index.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model.frames.iter().map(|f| f.name.clone()).collect()
    }

    /// Total mass \[kg\].
    #[getter]
    fn mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// The neutral configuration (base at the origin, identity orientation, joints at zero).
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &rcf_dynamics::neutral(&self.model))
    }

    /// Inverse dynamics `τ = M(q) a + C(q, v) v + g(q)` (shape `(nv,)`).
    fn rnea<'py>(
        &mut self,
        py: Python<'py>,
        q: Vector<'py>,
        v: Vector<'py>,
        a: Vector<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (nq, nv) = (self.model.nq, self.model.nv);
        let (q, v, a) = (values(&q, "q", nq)?, values(&v, "v", nv)?, values(&a, "a", nv)?);
        let tau = rcf_dynamics::rnea(&self.model, &mut self.data, &q, &v, &a).map_err(value_err)?;
        Ok(array1(py, tau.as_slice()))
    }

    /// The joint-space mass matrix `M(q)` (shape `(nv, nv)`, symmetric).
    fn crba<'py>(&mut self, py: Python<'py>, q: Vector<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = values(&q, "q", self.model.nq)?;
        let m = rcf_dynamics::crba(&self.model, &mut self.data, &q).map_err(value_err)?;
        Ok(array2_col_major(py, m.nrows(), m.ncols(), m.as_slice()))
    }

    /// Forward dynamics `q̈ = M⁻¹ (τ − C v − g)` (shape `(nv,)`).
    fn aba<'py>(
        &mut self,
        py: Python<'py>,
        q: Vector<'py>,
        v: Vector<'py>,
        tau: Vector<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (nq, nv) = (self.model.nq, self.model.nv);
        let (q, v, tau) = (values(&q, "q", nq)?, values(&v, "v", nv)?, values(&tau, "tau", nv)?);
        let ddq = rcf_dynamics::aba(&self.model, &mut self.data, &q, &v, &tau, None).map_err(value_err)?;
        Ok(array1(py, ddq.as_slice()))
    }

    /// The placement of `frame` (name or index) in the world at `q`: a 4 × 4 homogeneous matrix.
    fn frame_placement<'py>(
        &mut self,
        py: Python<'py>,
        q: Vector<'py>,
        frame: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let f = self.frame(frame)?;
        let q = values(&q, "q", self.model.nq)?;
        rcf_dynamics::forward_kinematics(&self.model, &mut self.data, &q).map_err(value_err)?;
        let x = rcf_dynamics::frame_placement(&self.model, &self.data, f).map_err(value_err)?;
        let mut h = nalgebra::Matrix4::<f64>::identity();
        h.fixed_view_mut::<3, 3>(0, 0).copy_from(&x.rot);
        h.fixed_view_mut::<3, 1>(0, 3).copy_from(&x.trans);
        Ok(array2_col_major(py, 4, 4, h.as_slice()))
    }

    /// The 6 × nv Jacobian of `frame` at `q` (rows linear then angular) in `reference`:
    /// `"local_world_aligned"` (default: world axes at the frame's origin), `"local"` or `"world"`.
    #[pyo3(signature = (q, frame, reference = "local_world_aligned"))]
    fn frame_jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: Vector<'py>,
        frame: &Bound<'py, PyAny>,
        reference: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let f = self.frame(frame)?;
        let rf = reference_frame(reference)?;
        let q = values(&q, "q", self.model.nq)?;
        rcf_dynamics::compute_joint_jacobians(&self.model, &mut self.data, &q).map_err(value_err)?;
        rcf_dynamics::frame_jacobian(&self.model, &self.data, f, rf, &mut self.jacobian).map_err(value_err)?;
        Ok(array2_col_major(py, 6, self.model.nv, self.jacobian.as_slice()))
    }

    /// The centre of mass in the world at `q` (shape `(3,)`).
    fn center_of_mass<'py>(&mut self, py: Python<'py>, q: Vector<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = values(&q, "q", self.model.nq)?;
        let c = rcf_dynamics::center_of_mass(&self.model, &mut self.data, &q).map_err(value_err)?;
        Ok(array1(py, c.as_slice()))
    }

    fn __repr__(&self) -> String {
        format!(
            "rcf.Model(nq={}, nv={}, joints={}, frames={}, mass={:.3} kg)",
            self.model.nq,
            self.model.nv,
            self.model.joints.len(),
            self.model.frames.len(),
            self.model.total_mass()
        )
    }
}

/// The embedded HyQ's URDF text (the project's own file, `models/hyq/hyq.urdf`, Apache-2.0),
/// e.g. to load the same robot into another simulator.
#[pyfunction]
pub fn hyq_urdf() -> &'static str {
    rcf_dynamics::hyq::HYQ_URDF
}
