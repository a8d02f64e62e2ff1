//! `rcf.Sim`: rcf's simulator (compliant ground, terrains, pushes, sensors) without the
//! controller — step it with any torques.

use crate::arrays::{array1, fixed, runtime_err, value_err, values, Vector};
use crate::control::Measurement;
use crate::options;
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rcf_lab::closed_loop::{is_down, measurement};
use rcf_sim::{Axes, Disturbance, DisturbanceKind, Start, World};

/// The simulated robot: `Sim(robot="hyq", terrain=None, sensors=None, seed=0)`, `robot` as for
/// `Controller` (a shipped robot's name, a robot file or a URDF).
///
/// `terrain` and `sensors` are the scenario files' `[terrain]` and `[sensors]` tables as dicts
/// (e.g. `terrain={"kind": "rough"}`, `sensors={"noise": "typical"}`); the robot starts standing
/// at the origin, resting on the terrain, as in a scenario. The time step is 1 ms.
#[pyclass(module = "rcf")]
pub struct Sim {
    world: World,
    /// The robot's fall height \[m\] (0.35 m for HyQ, scaled with the standing height).
    fall_height: f64,
}

fn axes(name: &str) -> PyResult<Axes> {
    match name {
        "world" => Ok(Axes::World),
        "body" => Ok(Axes::Body),
        _ => Err(PyValueError::new_err(format!("axes: expected 'world' or 'body', found '{name}'"))),
    }
}

#[pymethods]
impl Sim {
    #[new]
    #[pyo3(signature = (robot = "hyq", terrain = None, sensors = None, seed = 0))]
    fn new(
        robot: &str,
        terrain: Option<&Bound<'_, PyDict>>,
        sensors: Option<&Bound<'_, PyDict>>,
        seed: u64,
    ) -> PyResult<Self> {
        let mut sections = toml::Table::new();
        sections.insert("seed".into(), toml::Value::Integer(i64::try_from(seed).map_err(value_err)?));
        sections.insert("robot".into(), toml::Value::Table(options::robot_table(robot)));
        if let Some(t) = terrain {
            sections.insert("terrain".into(), toml::Value::Table(options::table("terrain", t)?));
        }
        if let Some(s) = sensors {
            sections.insert("sensors".into(), toml::Value::Table(options::table("sensors", s)?));
        }
        let run = options::scenario(sections)?.build().map_err(value_err)?;
        let fall_height = run.closed_loop.fall_height;
        Ok(Self { world: run.closed_loop.world, fall_height })
    }

    /// One step of `dt` with the joint torque commands `tau` (one per joint \[N·m\], saturated at
    /// the effort limits).
    fn step(&mut self, tau: Vector<'_>) -> PyResult<()> {
        let tau = values(&tau, "tau", self.world.num_joints())?;
        self.world.step(&tau).map_err(runtime_err)
    }

    /// What the robot's sensors read after the last step (with the configured noise and delay).
    fn sensors(&self) -> PyResult<Measurement> {
        Ok(Measurement::wrap(measurement(self.world.sensors()).map_err(value_err)?))
    }

    /// The ground truth after the last step: a dict of NumPy arrays and floats (`time`,
    /// `base_position`, `base_orientation` `(w, x, y, z)`, `base_linear_velocity` and
    /// `base_angular_velocity` (world axes), `com`, `com_velocity`, `kinetic_energy`,
    /// `potential_energy`, `contact_forces` (points × 3, world) and `contact_links`).
    fn truth<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.world.truth();
        let d = PyDict::new(py);
        let q = t.base_orientation;
        d.set_item("time", t.time)?;
        d.set_item("base_position", array1(py, t.base_position.as_slice()))?;
        d.set_item("base_orientation", array1(py, &[q.w, q.i, q.j, q.k]))?;
        d.set_item("base_linear_velocity", array1(py, t.base_linear_velocity.as_slice()))?;
        d.set_item("base_angular_velocity", array1(py, t.base_angular_velocity.as_slice()))?;
        d.set_item("com", array1(py, t.com.as_slice()))?;
        d.set_item("com_velocity", array1(py, t.com_velocity.as_slice()))?;
        d.set_item("kinetic_energy", t.kinetic_energy)?;
        d.set_item("potential_energy", t.potential_energy)?;
        let forces: Vec<[f64; 3]> = t.contacts.iter().map(|c| [c.force.x, c.force.y, c.force.z]).collect();
        d.set_item(
            "contact_forces",
            numpy::PyArray2::from_vec2(py, &forces.iter().map(|f| f.to_vec()).collect::<Vec<_>>())
                .map_err(value_err)?,
        )?;
        let links: Vec<&str> = self.world.contact_points().iter().map(|p| p.link.as_str()).collect();
        d.set_item("contact_links", links)?;
        Ok(d)
    }

    /// Pushes `body` (default the trunk) from now for `duration` \[s\]: a `force` \[N\] at `point`
    /// (body frame \[m\]) or, if `torque` is given instead, a torque \[N·m\]; `axes` `"world"` or
    /// `"body"`.
    #[pyo3(signature = (force = None, point = None, duration = 1.0, torque = None, axes = "world", body = "trunk"))]
    fn push(
        &mut self,
        force: Option<Vector<'_>>,
        point: Option<Vector<'_>>,
        duration: f64,
        torque: Option<Vector<'_>>,
        axes: &str,
        body: &str,
    ) -> PyResult<()> {
        let kind = match (force, torque) {
            (Some(f), None) => DisturbanceKind::Force {
                force: fixed::<3>(&f, "force")?.into(),
                point: match point {
                    Some(p) => fixed::<3>(&p, "point")?.into(),
                    None => nalgebra::Vector3::zeros(),
                },
            },
            (None, Some(t)) => DisturbanceKind::Torque { torque: fixed::<3>(&t, "torque")?.into() },
            _ => return Err(PyValueError::new_err("push: expected exactly one of force and torque")),
        };
        let start = Start::At(self.world.time());
        let d = Disturbance { body: body.into(), kind, axes: self::axes(axes)?, start, duration };
        self.world.add_disturbance(d).map_err(value_err)?;
        Ok(())
    }

    /// Sets the configuration `q` (nq) and velocity `v` (nv).
    fn set_state(&mut self, q: Vector<'_>, v: Vector<'_>) -> PyResult<()> {
        let m = self.world.model();
        let (nq, nv) = (m.nq, m.nv);
        let (q, v) = (values(&q, "q", nq)?, values(&v, "v", nv)?);
        self.world.set_state(&q, &v).map_err(value_err)
    }

    /// The configuration (nq: base position, quaternion `x, y, z, w`, joints).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.world.q())
    }
    /// The velocity (nv: base twist in the base frame, joints).
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.world.v())
    }
    /// Simulated time \[s\].
    #[getter]
    fn time(&self) -> f64 {
        self.world.time()
    }
    /// Time step \[s\].
    #[getter]
    fn dt(&self) -> f64 {
        self.world.dt()
    }
    /// The robot is down: its base below the fall height above z = 0 (0.35 m for HyQ, scaled with
    /// the standing height for other robots) or tilted beyond 45° (ground truth).
    fn is_down(&self) -> bool {
        let t = self.world.truth();
        is_down(t, t.base_position.z, self.fall_height)
    }
}
