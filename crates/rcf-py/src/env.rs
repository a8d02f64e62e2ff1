//! The closed loop as a reinforcement-learning environment (`rcf.gym.TrotEnv` wraps it):
//! HyQ trotting on flat ground under the RCF controller, a policy adding a residual to the
//! controller's joint torques.
//!
//! - **Observation** ([`OBS`] = 49 float64): what the controller measures — joint positions (12),
//!   velocities (12) and torques (12), the IMU orientation `(w, x, y, z)` (4), angular velocity
//!   (3) and specific force (3) — and the command `(vx, vy, yaw_rate)` (3).
//! - **Action** ([`ACT`] = 12 in \[−1, 1\]): a residual on the controller's torques,
//!   `τ = τ_rcf + residual_scale · a` \[N·m\] (the simulator saturates at the effort limits);
//!   `a = 0` is the RCF controller alone.
//! - **Step**: `decimation` control ticks of 1 ms with the same action.
//! - **Reward** per step (ground truth, which only the reward sees):
//!   `1 − ‖v_xy − v_cmd‖ − 0.25 |ψ̇ − ψ̇_cmd| − 0.01 ‖a‖² / 12`, with `v_xy` the trunk's velocity in
//!   its heading frame \[m/s\] and `ψ̇` its yaw rate \[rad/s\].
//! - **Termination**: the robot is down (`rcf_lab::closed_loop::has_fallen`: trunk below 0.35 m or
//!   tilted beyond 45°), the controller reports a fault, or a step fails. **Truncation** after
//!   `max_steps` steps.
//! - **Reset**: a copy of one warm-up (stood up, trotting in place at t = 5 s, computed once per
//!   environment), then the command. Deterministic: the same command gives the same episode.

use crate::arrays::{runtime_err, value_err};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;
use rcf_control::controller::{Command, ControllerParams, Status, NJ};
use rcf_lab::closed_loop::{has_fallen, measurement, ClosedLoop};
use rcf_lab::experiments::trotting_in_place;
use rcf_lab::run_log::horizontal_velocity;

/// Observation size.
pub const OBS: usize = 3 * NJ + 4 + 3 + 3 + 3;
/// Action size.
pub const ACT: usize = NJ;

/// How an environment steps.
#[derive(Debug, Clone, Copy)]
struct Settings {
    residual_scale: f64,
    decimation: usize,
    max_steps: usize,
}

impl Settings {
    fn checked(residual_scale: f64, decimation: usize, max_steps: usize) -> PyResult<Self> {
        if !(residual_scale.is_finite() && residual_scale >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "residual_scale: expected a finite value ≥ 0, found {residual_scale}"
            )));
        }
        if !(1..=1000).contains(&decimation) {
            return Err(PyValueError::new_err(format!("decimation: expected 1 to 1000 ticks, found {decimation}")));
        }
        if max_steps == 0 {
            return Err(PyValueError::new_err("max_steps: expected at least 1, found 0"));
        }
        Ok(Self { residual_scale, decimation, max_steps })
    }
}

/// What one step returns.
#[derive(Debug, Clone, Copy)]
struct StepResult {
    reward: f64,
    terminated: bool,
    truncated: bool,
}

/// One environment: the warm-up it resets to and the running loop.
#[derive(Debug, Clone)]
struct Core {
    warm: ClosedLoop,
    cl: ClosedLoop,
    settings: Settings,
    command: [f64; 3],
    steps: usize,
    done: bool,
    error: Option<String>,
}

impl Core {
    fn new(settings: Settings) -> PyResult<Self> {
        let warm = trotting_in_place(ControllerParams::default()).map_err(runtime_err)?;
        Ok(Self { cl: warm.clone(), warm, settings, command: [0.0; 3], steps: 0, done: false, error: None })
    }

    /// Back to the warm-up, walking with `command` `(vx, vy, yaw_rate)`.
    fn reset(&mut self, command: [f64; 3]) -> PyResult<()> {
        self.cl = self.warm.clone();
        let c = Command {
            walk: true,
            forward_velocity: command[0],
            lateral_velocity: command[1],
            yaw_rate: command[2],
            ..Command::default()
        };
        self.cl.controller.set_command(c).map_err(value_err)?;
        (self.command, self.steps, self.done, self.error) = (command, 0, false, None);
        Ok(())
    }

    /// The observation into `out` ([`OBS`] values).
    fn observe(&self, out: &mut [f64]) -> PyResult<()> {
        let m = measurement(self.cl.world.sensors()).map_err(runtime_err)?;
        let q = m.imu.orientation;
        let parts: [&[f64]; 7] = [
            &m.joint_position,
            &m.joint_velocity,
            &m.joint_torque,
            &[q.w, q.i, q.j, q.k],
            m.imu.angular_velocity.as_slice(),
            m.imu.linear_acceleration.as_slice(),
            &self.command,
        ];
        let mut k = 0;
        for p in parts {
            out[k..k + p.len()].copy_from_slice(p);
            k += p.len();
        }
        Ok(())
    }

    /// One environment step with `action` (clamped to \[−1, 1\]; non-finite entries count as 0).
    fn step(&mut self, action: &[f64]) -> StepResult {
        if self.done {
            return StepResult { reward: 0.0, terminated: true, truncated: false };
        }
        let a: [f64; ACT] =
            std::array::from_fn(|i| if action[i].is_finite() { action[i].clamp(-1.0, 1.0) } else { 0.0 });
        let mut faulted = false;
        for _ in 0..self.settings.decimation {
            match self.tick(&a) {
                Ok(status) => faulted |= matches!(status, Status::Fault(_)),
                Err(e) => {
                    self.error = Some(e);
                    break;
                }
            }
        }
        self.steps += 1;
        let terminated = self.error.is_some() || faulted || has_fallen(self.cl.world.truth());
        let truncated = !terminated && self.steps >= self.settings.max_steps;
        self.done = terminated || truncated;
        StepResult { reward: self.reward(&a), terminated, truncated }
    }

    fn tick(&mut self, a: &[f64; ACT]) -> Result<Status, String> {
        let m = measurement(self.cl.world.sensors()).map_err(|e| e.to_string())?;
        let out = self.cl.controller.step(&m).map_err(|e| e.to_string())?;
        let tau: [f64; NJ] = std::array::from_fn(|i| out.tau[i] + self.settings.residual_scale * a[i]);
        self.cl.world.step(&tau).map_err(|e| e.to_string())?;
        Ok(out.status)
    }

    fn reward(&self, a: &[f64; ACT]) -> f64 {
        let t = self.cl.world.truth();
        let yaw = t.base_orientation.euler_angles().2;
        let v = horizontal_velocity(&t.base_linear_velocity, yaw);
        let dv = ((v[0] - self.command[0]).powi(2) + (v[1] - self.command[1]).powi(2)).sqrt();
        let dyaw = (t.base_angular_velocity.z - self.command[2]).abs();
        let effort = a.iter().map(|x| x * x).sum::<f64>() / ACT as f64;
        1.0 - dv - 0.25 * dyaw - 0.01 * effort
    }
}

fn command3(vx: f64, vy: f64, yaw_rate: f64) -> PyResult<[f64; 3]> {
    let c = [vx, vy, yaw_rate];
    if c.iter().all(|x| x.is_finite()) {
        Ok(c)
    } else {
        Err(PyValueError::new_err(format!("command: expected finite vx, vy, yaw_rate, found {c:?}")))
    }
}

/// One environment (the core of `rcf.gym.TrotEnv`; see the module documentation).
#[pyclass(module = "rcf")]
pub struct TrotCore {
    core: Core,
}

#[pymethods]
impl TrotCore {
    #[new]
    #[pyo3(signature = (residual_scale = 10.0, decimation = 10, max_steps = 1000))]
    fn new(residual_scale: f64, decimation: usize, max_steps: usize) -> PyResult<Self> {
        Ok(Self { core: Core::new(Settings::checked(residual_scale, decimation, max_steps)?)? })
    }

    /// Resets to the warm-up with the command; returns the observation.
    #[pyo3(signature = (vx = 0.0, vy = 0.0, yaw_rate = 0.0))]
    fn reset<'py>(&mut self, py: Python<'py>, vx: f64, vy: f64, yaw_rate: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.core.reset(command3(vx, vy, yaw_rate)?)?;
        let mut obs = [0.0; OBS];
        self.core.observe(&mut obs)?;
        Ok(PyArray1::from_slice(py, &obs))
    }

    /// One step: `(observation, reward, terminated, truncated)`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: crate::arrays::Vector<'py>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool, bool)> {
        let a = crate::arrays::fixed::<ACT>(&action, "action")?;
        let core = &mut self.core;
        let r = py.detach(|| core.step(&a));
        let mut obs = [0.0; OBS];
        self.core.observe(&mut obs)?;
        Ok((PyArray1::from_slice(py, &obs), r.reward, r.terminated, r.truncated))
    }

    /// The simulated time \[s\].
    #[getter]
    fn time(&self) -> f64 {
        self.core.cl.world.time()
    }

    /// Why the last step failed, if it did.
    #[getter]
    fn error(&self) -> Option<String> {
        self.core.error.clone()
    }
}

/// `n` environments stepped together, in parallel on all cores with the GIL released.
#[pyclass(module = "rcf")]
pub struct VecTrot {
    cores: Vec<Core>,
}

impl VecTrot {
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let a = PyArray2::<f64>::zeros(py, [self.cores.len(), OBS], false);
        {
            let mut w = a.readwrite();
            let s = w.as_slice_mut().expect("a new array is contiguous");
            for (c, row) in self.cores.iter().zip(s.chunks_mut(OBS)) {
                c.observe(row)?;
            }
        }
        Ok(a)
    }
}

#[pymethods]
impl VecTrot {
    #[new]
    #[pyo3(signature = (n, residual_scale = 10.0, decimation = 10, max_steps = 1000))]
    fn new(py: Python<'_>, n: usize, residual_scale: f64, decimation: usize, max_steps: usize) -> PyResult<Self> {
        if !(1..=4096).contains(&n) {
            return Err(PyValueError::new_err(format!("n: expected 1 to 4096 environments, found {n}")));
        }
        let settings = Settings::checked(residual_scale, decimation, max_steps)?;
        let first = py.detach(|| Core::new(settings))?;
        Ok(Self { cores: vec![first; n] })
    }

    /// The number of environments.
    fn __len__(&self) -> usize {
        self.cores.len()
    }

    /// Resets every environment with its row of `commands` (shape `(n, 3)`: vx, vy, yaw_rate);
    /// returns the observations `(n, 49)`.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        commands: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.cores.len();
        if commands.shape() != [n, 3] {
            return Err(PyValueError::new_err(format!(
                "commands: expected shape ({n}, 3), found {:?}",
                commands.shape()
            )));
        }
        let c = commands.as_array();
        for (i, core) in self.cores.iter_mut().enumerate() {
            core.reset(command3(c[[i, 0]], c[[i, 1]], c[[i, 2]])?)?;
        }
        self.observations(py)
    }

    /// Resets environment `i` only (e.g. after it terminated); returns its observation.
    #[pyo3(signature = (i, vx = 0.0, vy = 0.0, yaw_rate = 0.0))]
    fn reset_one<'py>(
        &mut self,
        py: Python<'py>,
        i: usize,
        vx: f64,
        vy: f64,
        yaw_rate: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.cores.len();
        let core = self
            .cores
            .get_mut(i)
            .ok_or_else(|| PyValueError::new_err(format!("i: expected an index below {n}, found {i}")))?;
        core.reset(command3(vx, vy, yaw_rate)?)?;
        let mut obs = [0.0; OBS];
        core.observe(&mut obs)?;
        Ok(PyArray1::from_slice(py, &obs))
    }

    /// Steps every environment with its row of `actions` (shape `(n, 12)`); returns
    /// `(observations (n, 49), rewards (n,), terminated (n,), truncated (n,))`. A finished
    /// environment stays finished (reward 0) until it is reset.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>, Vec<bool>, Vec<bool>)> {
        let n = self.cores.len();
        if actions.shape() != [n, ACT] {
            return Err(PyValueError::new_err(format!(
                "actions: expected shape ({n}, {ACT}), found {:?}",
                actions.shape()
            )));
        }
        let a: Vec<f64> = actions.as_array().iter().copied().collect();
        let cores = &mut self.cores;
        let results: Vec<StepResult> =
            py.detach(|| cores.par_iter_mut().zip(a.par_chunks(ACT)).map(|(c, a)| c.step(a)).collect());
        let rewards: Vec<f64> = results.iter().map(|r| r.reward).collect();
        Ok((
            self.observations(py)?,
            PyArray1::from_vec(py, rewards),
            results.iter().map(|r| r.terminated).collect(),
            results.iter().map(|r| r.truncated).collect(),
        ))
    }
}
