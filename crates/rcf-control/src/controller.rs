//! The controller: the paper's Fig. 2 wired into one `step` per control tick.
//!
//! Inputs are what a real robot measures ([`Measurement`]: joint encoders and torques, an IMU);
//! the output is joint torques plus the desired joint positions and velocities for logging. The
//! controller never sees simulator ground truth.
//!
//! Per tick: attitude from the IMU → CPG (Eqs. 1–6) → output filters (Eqs. 7–9) with touchdown
//! adaptation → foot targets in the horizontal frame → kinematic adjustment (Sec. III-B) → leg IK
//! → joint PD + contact-consistent inverse dynamics (Sec. III-C) → torque saturation.

use crate::cpg::{derivative, Cpg, CpgError, CpgParams, Gait};
use crate::inverse_dynamics::contact_consistent_torques;
use crate::kinematic_adjustment::{horizontal_to_base, Attitude};
use crate::leg_ik::{hyq_legs, LegError, LegGeometry};
use crate::output_filter::{FilterParams, LegFilter, StepDepthMode};
use crate::push_recovery::{capture_offsets_with, capture_time, CaptureModel, PushRecoveryParams};
use crate::touchdown::{foot_force_from_torques, TouchdownParams};
use crate::trunk::{leg_odometry, stance_jacobian, trunk_torques, TrunkParams};
use nalgebra::{DMatrix, SMatrix, SVector, UnitQuaternion, Vector3};
use rcf_dynamics::{self as dy, Model, ReferenceFrame};
use thiserror::Error;

/// Number of actuated joints (4 legs × HAA, HFE, KFE, paper leg order LF, RF, LH, RH).
pub const NJ: usize = 12;

/// The IMU reading, as a robot gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Imu {
    /// Orientation of the trunk in the world (gravity-aligned, yaw arbitrary).
    pub orientation: UnitQuaternion<f64>,
    /// Angular velocity, trunk frame \[rad/s\].
    pub angular_velocity: Vector3<f64>,
    /// Specific force (acceleration minus gravity), trunk frame \[m/s²\].
    pub linear_acceleration: Vector3<f64>,
}

/// One tick of sensor data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Robot clock \[s\].
    pub time: f64,
    /// Joint positions \[rad\], leg order LF, RF, LH, RH; HAA, HFE, KFE each.
    pub joint_position: [f64; NJ],
    /// Joint velocities \[rad/s\].
    pub joint_velocity: [f64; NJ],
    /// Measured joint torques \[N·m\].
    pub joint_torque: [f64; NJ],
    /// The trunk IMU.
    pub imu: Imu,
}

impl Measurement {
    fn is_finite(&self) -> bool {
        let j = self.joint_position.iter().chain(&self.joint_velocity).chain(&self.joint_torque).all(|x| x.is_finite());
        let q = self.imu.orientation.coords.iter().all(|x| x.is_finite());
        let w = self.imu.angular_velocity.iter().chain(self.imu.linear_acceleration.iter()).all(|x| x.is_finite());
        j && q && w && self.time.is_finite()
    }
}

/// What the user asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Walk (true) or stand (false).
    pub walk: bool,
    /// Gait.
    pub gait: Gait,
    /// Step height `H_s` \[m\].
    pub step_height: f64,
    /// Duty factor `D_f` ∈ (0, 1).
    pub duty_factor: f64,
    /// Step frequency \[Hz\].
    pub step_frequency_hz: f64,
    /// Forward velocity `V_f` \[m/s\] (horizontal frame x).
    pub forward_velocity: f64,
    /// Lateral velocity \[m/s\] (horizontal frame y).
    pub lateral_velocity: f64,
    /// Yaw rate \[rad/s\].
    pub yaw_rate: f64,
}

impl Default for Command {
    /// Stand; when walking, the paper's trot (H_s 0.08, D_f 0.55, 1.604 Hz ⇔ L_s 0.12 at 0.35 m/s).
    fn default() -> Self {
        Self {
            walk: false,
            gait: Gait::Trot,
            step_height: 0.08,
            duty_factor: 0.55,
            step_frequency_hz: 0.35 * 0.55 / 0.12,
            forward_velocity: 0.0,
            lateral_velocity: 0.0,
            yaw_rate: 0.0,
        }
    }
}

/// Why the controller refused a command or a configuration.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ControlError {
    /// Bad CPG parameters.
    #[error(transparent)]
    Cpg(#[from] CpgError),
    /// The model's legs do not have the expected structure.
    #[error(transparent)]
    Leg(#[from] LegError),
    /// A command outside the feasible range.
    #[error("command {field} = {value}: expected {expected}")]
    Command {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The valid range.
        expected: String,
    },
    /// A configuration parameter outside its range.
    #[error("controller parameter {field} = {value}: expected {expected}")]
    Param {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The valid range.
        expected: &'static str,
    },
}

/// What the controller is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Moving the feet from where they are to the nominal stance.
    StandingUp,
    /// Standing on four feet.
    Standing,
    /// Walking.
    Walking,
    /// Walking to a halt: the velocity ramps to zero, then the gait ends with four feet down.
    Stopping,
    /// A fault: the last valid targets are held with damping.
    Fault(Fault),
}

/// Faults reported in the status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// A sensor value was not finite; the tick used the last valid measurement.
    NonFiniteMeasurement,
    /// The dynamics produced a non-finite torque; damping only.
    NonFiniteTorque,
}

/// Controller parameters (SI units). Defaults in [`ControllerParams::default`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerParams {
    /// Control period \[s\] (default 1 ms).
    pub dt: f64,
    /// Ellipse-origin height below the trunk origin, `z_p0` \[m\] (default 0.58, the standing height).
    pub stance_height: f64,
    /// Lateral position of the ellipse origins from the trunk's centre line \[m\] (default 0.33).
    pub stance_width: f64,
    /// Longitudinal position of the ellipse origins \[m\] (default 0.3735, under the hips).
    pub stance_length: f64,
    /// Horizontal offset of the centre of the four ellipse origins from the trunk origin \[m\].
    /// NaN (the default) means: computed by [`Controller::new`] as the
    /// horizontal position of the robot's centre of mass in the nominal stance, so that both
    /// diagonal support lines of a trot pass under the CoM (HyQ's CoM is 3.9 cm ahead of and
    /// 1.5 cm left of the trunk origin; uncentred, gravity rocks the trunk about each diagonal).
    pub stance_offset: [f64; 2],
    /// Output filter.
    pub filter: FilterParams,
    /// Kinematic adjustment on/off.
    pub kinematic_adjustment: bool,
    /// Scale of the compensated angles (1 = full, the paper's figures).
    pub kinematic_adjustment_gain: f64,
    /// Joint PD stiffness in swing \[N·m/rad\].
    pub kp_swing: f64,
    /// Joint PD damping in swing \[N·m·s/rad\].
    pub kd_swing: f64,
    /// Joint PD stiffness in stance \[N·m/rad\].
    pub kp_stance: f64,
    /// Joint PD damping in stance \[N·m·s/rad\].
    pub kd_stance: f64,
    /// Inverse-dynamics feed-forward on/off.
    pub inverse_dynamics: bool,
    /// Duration of the stand-up motion \[s\].
    pub stand_up_time: f64,
    /// Touchdown detection.
    pub touchdown: TouchdownParams,
    /// The null-space trunk controller (Sec. IV-A).
    pub trunk: TrunkParams,
    /// Capture-point push recovery (Sec. IV-B). A NaN `yaw_lever` (the default) is computed from the model.
    pub push_recovery: PushRecoveryParams,
    /// Largest rate of change of the velocity command \[m/s² and rad/s²\] (default 0.5).
    pub max_acceleration: f64,
    /// A leg enters the odometry this long after its touchdown, once the impact has died out
    /// \[s\] (default 0.04).
    pub odometry_settle_time: f64,
    /// Fuse the IMU's linear acceleration into the velocity estimate (prediction), the leg odometry
    /// correcting it (default true).
    pub imu_fusion: bool,
    /// With IMU fusion, odometry samples that differ from the prediction by more than this are
    /// rejected \[m/s\] (default 0.5).
    pub odometry_gate: f64,
    /// Time constant of the low-pass filter on the leg-odometry velocity \[s\] (default 0.05).
    pub velocity_filter_tau: f64,
    /// Use the leg-odometry velocity (Eq. 30) as the base velocity of the inverse dynamics
    /// (otherwise zero).
    pub id_uses_velocity_estimate: bool,
    /// The inverse dynamics distributes the load only over planned-stance legs whose estimated
    /// foot force is above the touchdown threshold (default false: every planned-stance leg, as
    /// in the paper). An option: it was the default while the simulator's sliding friction was
    /// wrong; with the friction fixed the two sets trade robustness to different pushes
    /// (docs/paper-map.md).
    pub id_loaded_legs_only: bool,
}

impl Default for ControllerParams {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            stance_height: 0.58,
            stance_width: 0.33,
            stance_length: 0.3735,
            stance_offset: [f64::NAN, f64::NAN],
            filter: FilterParams::default(),
            kinematic_adjustment: true,
            kinematic_adjustment_gain: 1.0,
            kp_swing: 250.0,
            kd_swing: 8.0,
            kp_stance: 300.0,
            kd_stance: 10.0,
            inverse_dynamics: true,
            stand_up_time: 1.5,
            touchdown: TouchdownParams::default(),
            trunk: TrunkParams::default(),
            push_recovery: PushRecoveryParams::default(),
            id_uses_velocity_estimate: false,
            velocity_filter_tau: 0.05,
            imu_fusion: true,
            odometry_gate: 0.5,
            odometry_settle_time: 0.04,
            max_acceleration: 0.5,
            id_loaded_legs_only: false,
        }
    }
}

/// What the controller carries between ticks (Clone: a run can be snapshotted).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerState {
    /// Oscillators.
    pub cpg: Cpg,
    /// Output filters, paper leg order.
    pub filters: [LegFilter; 4],
    /// Status.
    pub status: Status,
    /// Time at which the current status began \[s\].
    pub status_since: f64,
    /// Foot positions (base frame) when standing up began.
    pub stand_start: [Vector3<f64>; 4],
    /// Last valid measurement.
    pub last_measurement: Option<Measurement>,
    /// Stance flags used by the inverse dynamics, per leg.
    pub stance: [bool; 4],
    /// Touchdown detected this tick, per leg.
    pub touchdown: [bool; 4],
    /// Estimated vertical foot force \[N\], per leg.
    pub foot_force_z: [f64; 4],
    /// The trunk's translational velocity in the horizontal frame from leg odometry (Eq. 30)
    /// \[m/s\]; held when no leg is in stance.
    pub base_velocity_h: Vector3<f64>,
    /// Time since each leg's stance began \[s\].
    pub stance_time: [f64; 4],
    /// How long the velocity command has been zero while stepping \[s\].
    pub stopped_for: f64,
    /// The velocity command in force (forward, lateral \[m/s\], yaw rate \[rad/s\]), ramped toward
    /// the user's command at `max_acceleration`.
    pub velocity_command: Vector3<f64>,
    /// Capture-point offsets fed to the CPG (Eq. 2) \[m\], per leg; updated only while the leg swings.
    pub capture_offsets: [f64; 4],
    /// The trunk controller produced torques this tick (false: off, fewer than two stance legs,
    /// or a singular J_H).
    pub trunk_active: bool,
    /// The last tick's joint torques by source, before saturation \[N·m\]: inverse-dynamics
    /// feed-forward, trunk controller (Eq. 16), joint PD. For diagnosis.
    pub torque_parts: TorqueParts,
}

/// Joint torques by source \[N·m\] (see [`ControllerState::torque_parts`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TorqueParts {
    /// Inverse-dynamics feed-forward.
    pub feed_forward: [f64; NJ],
    /// Trunk controller.
    pub trunk: [f64; NJ],
    /// Joint PD.
    pub pd: [f64; NJ],
}

/// The output of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output {
    /// Joint torque commands \[N·m\] (saturated at the model's effort limits).
    pub tau: [f64; NJ],
    /// Desired joint positions \[rad\].
    pub q_des: [f64; NJ],
    /// Desired joint velocities \[rad/s\].
    pub qd_des: [f64; NJ],
    /// Status after this tick.
    pub status: Status,
    /// A leg target was out of reach or beyond a joint limit and was clamped.
    pub ik_clamped: bool,
}

impl Output {
    /// No torque, no targets, in `status`.
    fn idle(status: Status) -> Self {
        Self { tau: [0.0; NJ], q_des: [0.0; NJ], qd_des: [0.0; NJ], status, ik_clamped: false }
    }
}

/// The Reactive Controller Framework's motion generation with joint-space control.
#[derive(Debug, Clone)]
pub struct Controller {
    model: Model,
    data: dy::Data,
    legs: [LegGeometry; 4],
    foot_frames: [usize; 4],
    params: ControllerParams,
    command: Command,
    /// Carried between ticks.
    pub state: ControllerState,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    jac: DMatrix<f64>,
    effort: [f64; NJ],
    /// Total mass \[kg\].
    mass: f64,
}

fn check_command(c: &Command) -> Result<(), ControlError> {
    let bad =
        |field, value: f64, expected: &str| Err(ControlError::Command { field, value, expected: expected.to_string() });
    if !(c.duty_factor > 0.0 && c.duty_factor < 1.0) {
        return bad("duty_factor", c.duty_factor, "in (0, 1)");
    }
    if !(c.step_height > 0.0 && c.step_height <= 0.2) {
        return bad("step_height", c.step_height, "in (0, 0.2] m");
    }
    if !(c.step_frequency_hz > 0.0 && c.step_frequency_hz <= 4.0) {
        return bad("step_frequency_hz", c.step_frequency_hz, "in (0, 4] Hz");
    }
    for (f, v) in
        [("forward_velocity", c.forward_velocity), ("lateral_velocity", c.lateral_velocity), ("yaw_rate", c.yaw_rate)]
    {
        if !v.is_finite() {
            return bad(f, v, "finite");
        }
    }
    // Step length L = |V| D_f / f must fit the legs' workspace (±0.2 m around the origin).
    let speed = (c.forward_velocity.powi(2) + c.lateral_velocity.powi(2)).sqrt() + c.yaw_rate.abs() * 0.5;
    let step = speed * c.duty_factor / c.step_frequency_hz;
    if step > 0.4 {
        return bad(
            "forward_velocity",
            c.forward_velocity,
            &format!("a step length |V| D_f / f ≤ 0.4 m (this command needs {step:.3} m)"),
        );
    }
    Ok(())
}

impl Controller {
    /// A controller for a HyQ-like `model` (free-flyer root, legs `lf`, `rf`, `lh`, `rh`).
    pub fn new(model: Model, params: ControllerParams) -> Result<Self, ControlError> {
        if !(params.dt > 0.0 && params.dt <= 0.01) {
            return Err(ControlError::Param { field: "dt", value: params.dt, expected: "in (0, 0.01] s" });
        }
        let legs = hyq_legs(&model)?;
        let foot_frames = [
            model.frame_id("lf_foot").map_err(|e| LegError::Geometry { leg: "lf".into(), message: e.to_string() })?,
            model.frame_id("rf_foot").map_err(|e| LegError::Geometry { leg: "rf".into(), message: e.to_string() })?,
            model.frame_id("lh_foot").map_err(|e| LegError::Geometry { leg: "lh".into(), message: e.to_string() })?,
            model.frame_id("rh_foot").map_err(|e| LegError::Geometry { leg: "rh".into(), message: e.to_string() })?,
        ];
        let mut params = params;
        // I_bz / (m_b r) of Eqs. (28)–(29): the whole robot's yaw inertia about the base's vertical
        // axis in the nominal standing pose (CRBA), its mass, and r = half the hip distance.
        let mut q_stand = dy::neutral(&model);
        for (i, leg) in legs.iter().enumerate() {
            let sol = leg.inverse(&Self::origins_of(&params)[i]);
            q_stand[leg.idx_q..leg.idx_q + 3].copy_from_slice(&sol.q);
        }
        let mut d0 = dy::Data::new(&model);
        if params.stance_offset.iter().any(|x| x.is_nan()) {
            params.stance_offset = [0.0, 0.0];
            for (i, leg) in legs.iter().enumerate() {
                let sol = leg.inverse(&Self::origins_of(&params)[i]);
                q_stand[leg.idx_q..leg.idx_q + 3].copy_from_slice(&sol.q);
            }
            if let Ok(c) = dy::center_of_mass(&model, &mut d0, &q_stand) {
                params.stance_offset = [c.x, c.y];
            }
            for (i, leg) in legs.iter().enumerate() {
                let sol = leg.inverse(&Self::origins_of(&params)[i]);
                q_stand[leg.idx_q..leg.idx_q + 3].copy_from_slice(&sol.q);
            }
        }
        if !params.push_recovery.leg_lateral_stiffness.is_finite() {
            // (J⁻ᵀ K_p J⁻¹)_yy = k_p ((J Jᵀ)⁻¹)_yy at the nominal stance, averaged over the legs.
            let (mut k, mut n) = (0.0, 0.0);
            for leg in legs.iter() {
                let ql = [q_stand[leg.idx_q], q_stand[leg.idx_q + 1], q_stand[leg.idx_q + 2]];
                let j = leg.jacobian(&ql);
                if let Some(inv) = (j * j.transpose()).try_inverse() {
                    k += params.kp_stance * inv[(1, 1)];
                    n += 1.0;
                }
            }
            // No invertible leg Jacobian: no stiffness (the pendulum of the paper).
            params.push_recovery.leg_lateral_stiffness = if n > 0.0 { k / n } else { 0.0 };
        }
        if !params.push_recovery.yaw_lever.is_finite() {
            // Without a CRBA (never for a valid model) the yaw term is dropped rather than NaN.
            params.push_recovery.yaw_lever = match dy::crba(&model, &mut d0, &q_stand) {
                Ok(m) => m[(5, 5)] / (model.total_mass() * params.stance_length),
                Err(_) => 0.0,
            };
        }
        let command = Command::default();
        let cpg = Cpg::new(cpg_params(&command))?;
        let data = dy::Data::new(&model);
        let mut effort = [0.0; NJ];
        for (k, e) in effort.iter_mut().enumerate() {
            *e = model.joints[model.v_joint[6 + k]].limits.effort;
        }
        let nq = model.nq;
        let nv = model.nv;
        let origins = Self::origins_of(&params);
        Ok(Self {
            mass: model.total_mass(),
            data,
            legs,
            foot_frames,
            params,
            command,
            state: ControllerState {
                cpg,
                filters: origins.map(|_| LegFilter::new(Vector3::zeros())),
                status: Status::StandingUp,
                status_since: f64::NAN,
                stand_start: origins,
                last_measurement: None,
                stance: [true; 4],
                touchdown: [false; 4],
                foot_force_z: [0.0; 4],
                base_velocity_h: Vector3::zeros(),
                capture_offsets: [0.0; 4],
                velocity_command: Vector3::zeros(),
                stopped_for: 0.0,
                stance_time: [0.0; 4],
                trunk_active: false,
                torque_parts: TorqueParts::default(),
            },
            q: vec![0.0; nq],
            v: vec![0.0; nv],
            a: vec![0.0; nv],
            jac: DMatrix::zeros(6, nv),
            effort,
            model,
        })
    }

    fn origins_of(p: &ControllerParams) -> [Vector3<f64>; 4] {
        let (x, y, z) = (p.stance_length, p.stance_width, -p.stance_height);
        let (cx, cy) = (p.stance_offset[0], p.stance_offset[1]);
        [
            Vector3::new(cx + x, cy + y, z),
            Vector3::new(cx + x, cy - y, z),
            Vector3::new(cx - x, cy + y, z),
            Vector3::new(cx - x, cy - y, z),
        ]
    }

    /// The parameters.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// Sets the command (validated; on error the previous command stays in force).
    pub fn set_command(&mut self, c: Command) -> Result<(), ControlError> {
        check_command(&c)?;
        self.state.cpg.set_params(cpg_params(&c))?;
        self.command = c;
        Ok(())
    }

    /// The current command.
    pub fn command(&self) -> &Command {
        &self.command
    }

    /// One control tick. Never returns non-finite torques.
    pub fn step(&mut self, m: &Measurement) -> Output {
        let mut fault = None;
        let meas = if m.is_finite() {
            self.state.last_measurement = Some(*m);
            *m
        } else {
            fault = Some(Fault::NonFiniteMeasurement);
            match self.state.last_measurement {
                Some(last) => last,
                None => return self.damp_only(Fault::NonFiniteMeasurement),
            }
        };
        let dt = self.params.dt;
        if self.state.status_since.is_nan() {
            self.state.status_since = meas.time;
            for i in 0..4 {
                let l = &self.legs[i];
                self.state.stand_start[i] = l.forward(&leg_q(&meas.joint_position, i));
            }
        }
        // Attitude from the IMU: R = Rz(ψ) Ry(θ) Rx(φ), Euler rates from the gyro.
        let r = meas.imu.orientation.to_rotation_matrix().into_inner();
        let roll = r[(2, 1)].atan2(r[(2, 2)]);
        let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
        let w = meas.imu.angular_velocity;
        let (sr, cr) = roll.sin_cos();
        let (tp, cp) = (pitch.tan(), pitch.cos().max(1e-6));
        let att = Attitude {
            roll,
            pitch,
            roll_rate: w.x + sr * tp * w.y + cr * tp * w.z,
            pitch_rate: cr * w.y - sr * w.z,
            roll_acc: 0.0,
            pitch_acc: 0.0,
        };
        let yaw_rate = (sr * w.y + cr * w.z) / cp;

        // Status transitions.
        let t_in = meas.time - self.state.status_since;
        match self.state.status {
            Status::StandingUp if t_in >= self.params.stand_up_time => self.set_status(Status::Standing, meas.time),
            Status::Standing if self.command.walk => {
                self.state.cpg.start_on_cycle(dt, 3.0);
                for f in &mut self.state.filters {
                    *f = LegFilter::new(Vector3::zeros());
                    f.touched_down = true;
                }
                self.set_status(Status::Walking, meas.time)
            }
            Status::Walking if !self.command.walk => self.set_status(Status::Stopping, meas.time),
            Status::Stopping if self.command.walk => self.set_status(Status::Walking, meas.time),
            // Stopping: the velocity command ramps to zero while the legs keep stepping; once it is
            // zero and a full step period has passed (every foot has landed back on its ellipse
            // origin), the first instant with all four legs in stance ends the gait.
            Status::Stopping
                if self.state.velocity_command.amax() < 1e-9
                    && self.state.stopped_for >= 1.0 / self.command.step_frequency_hz
                    && self.state.stance.iter().all(|&s| s) =>
            {
                self.state.stopped_for = 0.0;
                self.set_status(Status::Standing, meas.time)
            }
            Status::Fault(_) if fault.is_none() => self.set_status(Status::Standing, meas.time),
            _ => {}
        }

        // Foot targets in the horizontal frame (relative to the trunk origin).
        let origins = Self::origins_of(&self.params);
        let mut x_h = origins;
        let mut xd_h = [Vector3::zeros(); 4];
        let mut xdd_h = [Vector3::zeros(); 4];
        let walking = matches!(self.state.status, Status::Walking | Status::Stopping);
        // Push recovery, Eqs. (28)–(29): new offsets only for the swing legs (stance legs keep
        // theirs, so a planted foot is not dragged sideways).
        if walking && self.params.push_recovery.enabled {
            let v = &self.state.base_velocity_h;
            let pr = &self.params.push_recovery;
            let g = self.model.gravity.norm();
            let t = match pr.model {
                // Eqs. (28)–(29): √(−z_0 / g), z_0 = −stance_height.
                CaptureModel::Lip => (self.params.stance_height / g).sqrt(),
                CaptureModel::StiffStance => {
                    // The stance after this leg lands: about 4·D_f legs (a trot's pair) for D_f/f.
                    let c = &self.command;
                    let n_stance = (4.0 * c.duty_factor).floor().max(1.0);
                    let k_over_m = n_stance * pr.leg_lateral_stiffness / self.mass;
                    capture_time(self.params.stance_height, g, k_over_m, c.duty_factor / c.step_frequency_hz)
                }
            };
            // The scale acts before the clamp to the workspace.
            let d = capture_offsets_with(v.y, yaw_rate, &[t * pr.gain; 4], pr);
            let m = self.params.push_recovery.min_midline_distance;
            for i in 0..4 {
                if !self.state.stance[i] || self.params.push_recovery.stance_legs {
                    // The foot stays at least `m` from the trunk's centre line on its own side (a
                    // foot across the midline makes a support line under the CoM with no lateral
                    // margin, and the legs would collide).
                    let y0 = origins[i].y;
                    let dy = if y0 > 0.0 { d[i].max(m - y0) } else { d[i].min(-m - y0) };
                    self.state.capture_offsets[i] = dy;
                }
            }
        } else {
            self.state.capture_offsets = [0.0; 4];
        }
        let mut swing_leg = [false; 4];
        // Legs well inside their stance (σ_f2 > 0.99), away from touchdown and lift-off.
        let mut deep_stance = [true; 4];
        if walking {
            let dy_c = self.state.capture_offsets;
            self.state.cpg.step(dt, &dy_c);
            let p = *self.state.cpg.params();
            let d = derivative(&p, &self.state.cpg.state, &dy_c);
            // The commanded velocity is approached at a bounded acceleration (a step command would
            // ask the feet for a jump in stance velocity).
            let c = self.command;
            let target = if self.state.status == Status::Stopping {
                Vector3::zeros()
            } else {
                Vector3::new(c.forward_velocity, c.lateral_velocity, c.yaw_rate)
            };
            let max_dv = self.params.max_acceleration * dt;
            let dv = (target - self.state.velocity_command).map(|x| x.clamp(-max_dv, max_dv));
            self.state.velocity_command += dv;
            self.state.stopped_for =
                if self.state.velocity_command.amax() < 1e-9 { self.state.stopped_for + dt } else { 0.0 };
            let (vx, vy, wz) =
                (self.state.velocity_command.x, self.state.velocity_command.y, self.state.velocity_command.z);
            for i in 0..4 {
                let o = origins[i];
                // Stance velocity for omni-directional motion (notes): V_i = [V_x − ψ̇ y_i, V_y + ψ̇ x_i, 0].
                let vi = Vector3::new(vx - wz * o.y, vy + wz * o.x, 0.0);
                let speed = vi.norm();
                let dir = if speed > 1e-9 { vi / speed } else { Vector3::x() };
                let l_i = speed * c.duty_factor / c.step_frequency_hz;
                let s = &self.state.cpg.state;
                let xp = dir * (s.u[i] * l_i / 2.0) + Vector3::new(0.0, s.y[i], s.w[i] * c.step_height);
                let xdp = dir * (d.u[i] * l_i / 2.0) + Vector3::new(0.0, d.y[i], d.w[i] * c.step_height);
                let f = &mut self.state.filters[i];
                if self.params.filter.mode == StepDepthMode::Adaptive {
                    f.adapt(xp.z, xdp.z, c.step_height, self.state.touchdown[i]);
                }
                f.step(&self.params.filter, dt, &xp, &xdp, c.step_height, &vi);
                let z_td = if self.params.filter.mode == StepDepthMode::Fixed { 0.0 } else { f.z_td };
                swing_leg[i] = xp.z > z_td;
                deep_stance[i] =
                    crate::output_filter::sigma_f2(self.params.filter.b_f, xp.z, z_td, c.step_height) > 0.99;
                x_h[i] = o + f.pos;
                xd_h[i] = f.vel;
                xdd_h[i] = f.acc;
            }
        } else if self.state.status == Status::StandingUp {
            // Smooth interpolation from the initial feet to the nominal stance (in the base frame;
            // the kinematic adjustment below is skipped while standing up).
            let s = (t_in / self.params.stand_up_time).clamp(0.0, 1.0);
            let (h, hd) = (s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / self.params.stand_up_time);
            for i in 0..4 {
                let a0 = self.state.stand_start[i];
                x_h[i] = a0 + (origins[i] - a0) * h;
                xd_h[i] = (origins[i] - a0) * hd;
            }
        }
        for i in 0..4 {
            self.state.stance_time[i] = if swing_leg[i] { 0.0 } else { self.state.stance_time[i] + dt };
        }
        self.state.stance = [!swing_leg[0], !swing_leg[1], !swing_leg[2], !swing_leg[3]];

        // Kinematic adjustment (Sec. III-B) and leg IK.
        let use_ka = self.params.kinematic_adjustment && self.state.status != Status::StandingUp;
        let k = if use_ka { self.params.kinematic_adjustment_gain } else { 0.0 };
        let mut out = Output::idle(self.state.status);
        let mut qdd_des = [0.0; NJ];
        for i in 0..4 {
            let (xb, xdb, xddb) = horizontal_to_base(&att, k, &x_h[i], &xd_h[i], &xdd_h[i]);
            let leg = &self.legs[i];
            let sol = leg.inverse(&xb);
            out.ik_clamped |= sol.clamped_reach || sol.clamped_limits;
            let j = leg.jacobian(&sol.q);
            let (qd, qdd) = match j.try_inverse() {
                Some(ji) => (ji * xdb, ji * xddb),
                None => (Vector3::zeros(), Vector3::zeros()),
            };
            for c in 0..3 {
                out.q_des[3 * i + c] = sol.q[c];
                out.qd_des[3 * i + c] = qd[c];
                qdd_des[3 * i + c] = qdd[c];
            }
        }

        // State estimation, Eq. (30): leg odometry over the stance legs that carry load (estimated
        // vertical foot force above the touchdown threshold on the previous tick) and are well
        // inside their stance: a foot near touchdown or lift-off is still moving, and its joint
        // rates would be read as trunk motion.
        let mut odometry_legs = [false; 4];
        for i in 0..4 {
            odometry_legs[i] = deep_stance[i]
                && self.state.stance_time[i] >= self.params.odometry_settle_time
                && self.state.foot_force_z[i] > self.params.touchdown.force_threshold;
        }
        let phi = Vector3::new(att.roll, att.pitch, 0.0);
        let phi_dot = Vector3::new(att.roll_rate, att.pitch_rate, yaw_rate);
        // Fusion with the IMU (optional): predict with the measured acceleration in the horizontal
        // frame, a_h = R_b^h f + g (f: specific force), then correct toward the odometry.
        let odometry =
            leg_odometry(&self.legs, &meas.joint_position, &meas.joint_velocity, &phi, &phi_dot, &odometry_legs);
        if self.params.imu_fusion {
            let r = crate::trunk::rotation_and_partials(att.roll, att.pitch, 0.0)[0];
            let a_h = r * meas.imu.linear_acceleration + self.model.gravity;
            self.state.base_velocity_h += a_h * dt;
        }
        if let Some(v) = odometry {
            // The raw odometry jumps at touchdowns and slips: a first-order correction with time
            // constant `velocity_filter_tau`; with the IMU prediction, samples further than
            // `odometry_gate` from it are rejected as outliers.
            let innovation = v - self.state.base_velocity_h;
            if !self.params.imu_fusion || innovation.norm() <= self.params.odometry_gate {
                let a = dt / (self.params.velocity_filter_tau + dt);
                self.state.base_velocity_h += innovation * a;
            }
        }

        // Trunk controller, Eqs. (10)–(17): Υ_des from a PD on roll and pitch (desired zero).
        let mut tau_tc = [0.0; NJ];
        self.state.trunk_active = false;
        if self.params.trunk.enabled && self.state.status != Status::StandingUp {
            let tp = &self.params.trunk;
            let (jh, rows) = stance_jacobian(&self.legs, &meas.joint_position, &phi, &self.state.stance);
            let mut ups = SVector::<f64, 18>::zeros();
            ups[15] = -tp.kp_roll * att.roll - tp.kd_roll * att.roll_rate;
            ups[16] = -tp.kp_pitch * att.pitch - tp.kd_pitch * att.pitch_rate;
            // Optional height term (notes): a vertical base force toward the nominal height of the
            // trunk above its stance feet (measured by the legs' kinematics in the horizontal frame).
            if tp.kp_height > 0.0 && rows >= 6 {
                let r = crate::trunk::rotation_and_partials(att.roll, att.pitch, 0.0)[0];
                let (mut h, mut n) = (0.0, 0.0);
                for i in 0..4 {
                    if self.state.stance[i] {
                        h -= (r * self.legs[i].forward(&leg_q(&meas.joint_position, i))).z;
                        n += 1.0;
                    }
                }
                h /= n;
                ups[14] = tp.kp_height * (self.params.stance_height - h) - tp.kd_height * self.state.base_velocity_h.z;
            }
            if let Some(t) = trunk_torques(&jh, rows, &ups, tp) {
                tau_tc.copy_from_slice(t.as_slice());
                self.state.trunk_active = true;
            }
        }

        // Inverse dynamics feed-forward (Sec. III-C) and touchdown detection, in the controller's
        // own model: base orientation from the IMU, base at the origin, base linear velocity zero
        // from the leg-odometry estimate (Eq. 30).
        let mut ff = [0.0; NJ];
        let q = &mut self.q;
        q[..3].copy_from_slice(&[0.0, 0.0, 0.0]);
        let c = meas.imu.orientation.coords;
        q[3..7].copy_from_slice(&[c[0], c[1], c[2], c[3]]);
        q[7..].copy_from_slice(&meas.joint_position);
        // Base linear velocity in the base frame from the horizontal-frame estimate.
        let v_local = if self.params.id_uses_velocity_estimate {
            crate::trunk::rotation_and_partials(att.roll, att.pitch, 0.0)[0].transpose() * self.state.base_velocity_h
        } else {
            Vector3::zeros()
        };
        self.v[..3].copy_from_slice(v_local.as_slice());
        self.v[3..6].copy_from_slice(meas.imu.angular_velocity.as_slice());
        self.v[6..].copy_from_slice(&meas.joint_velocity);
        self.a[..6].copy_from_slice(&[0.0; 6]);
        self.a[6..].copy_from_slice(&qdd_des);
        let ok = dy::rnea(&self.model, &mut self.data, q, &self.v, &self.a).is_ok()
            && dy::compute_joint_jacobians(&self.model, &mut self.data, q).is_ok();
        if ok {
            let b = SVector::<f64, 18>::from_column_slice(self.data.tau.as_slice());
            let mut jc = [SMatrix::<f64, 3, 18>::zeros(); 4];
            let mut jl = [SMatrix::<f64, 3, 18>::zeros(); 4];
            let mut n = 0;
            for i in 0..4 {
                let _ = dy::frame_jacobian(
                    &self.model,
                    &self.data,
                    self.foot_frames[i],
                    ReferenceFrame::LocalWorldAligned,
                    &mut self.jac,
                );
                for r in 0..3 {
                    for col in 0..18 {
                        jl[i][(r, col)] = self.jac[(r, col)];
                    }
                }
            }
            // Touchdown detection: the vertical foot force estimated from the joint torques.
            for i in 0..4 {
                let fz = foot_force_from_torques(&jl[i], &b, &meas.joint_torque, i).z;
                // The contact set of the inverse dynamics: the planned-stance legs (optionally only
                // those whose foot is loaded, docs/paper-map.md).
                let loaded = fz > self.params.touchdown.force_threshold;
                if self.state.stance[i] && (!self.params.id_loaded_legs_only || loaded) {
                    jc[n] = jl[i];
                    n += 1;
                }
                self.state.foot_force_z[i] = fz;
                let f = &self.state.filters[i];
                self.state.touchdown[i] =
                    walking && swing_leg[i] && f.vel.z < 0.0 && fz > self.params.touchdown.force_threshold;
            }
            if self.params.inverse_dynamics {
                let (tau, _) = contact_consistent_torques(&b, &jc, n);
                for k in 0..NJ {
                    ff[k] = tau[k];
                }
            }
        }

        // Joint PD (Sec. III-C), separate swing and stance gains, plus feed-forward; saturate.
        for i in 0..4 {
            let (kp, kd) = if self.state.stance[i] {
                (self.params.kp_stance, self.params.kd_stance)
            } else {
                (self.params.kp_swing, self.params.kd_swing)
            };
            for c in 0..3 {
                let k = 3 * i + c;
                let pd = kp * (out.q_des[k] - meas.joint_position[k]) + kd * (out.qd_des[k] - meas.joint_velocity[k]);
                let t = ff[k] + tau_tc[k] + pd;
                self.state.torque_parts.feed_forward[k] = ff[k];
                self.state.torque_parts.trunk[k] = tau_tc[k];
                self.state.torque_parts.pd[k] = pd;
                out.tau[k] = t.clamp(-self.effort[k], self.effort[k]);
            }
        }
        if out.tau.iter().any(|t| !t.is_finite()) {
            return self.damp_only(Fault::NonFiniteTorque);
        }
        if let Some(f) = fault {
            self.state.status = Status::Fault(f);
        }
        out.status = self.state.status;
        out
    }

    fn set_status(&mut self, s: Status, t: f64) {
        self.state.status = s;
        self.state.status_since = t;
    }

    /// Damping only (a safe reaction to a fault with no valid measurement to hold).
    fn damp_only(&mut self, f: Fault) -> Output {
        self.state.status = Status::Fault(f);
        let mut out = Output::idle(self.state.status);
        if let Some(m) = self.state.last_measurement {
            for k in 0..NJ {
                out.q_des[k] = m.joint_position[k];
                out.tau[k] = (-self.params.kd_stance * m.joint_velocity[k]).clamp(-self.effort[k], self.effort[k]);
            }
        }
        out
    }
}

fn leg_q(q: &[f64; NJ], i: usize) -> [f64; 3] {
    [q[3 * i], q[3 * i + 1], q[3 * i + 2]]
}

/// The oscillator parameters of a command. The network runs in normalised coordinates; the
/// controller scales x̄ per leg by its own step length |V_i| D_f / f, so `step_length` keeps its
/// default here.
fn cpg_params(c: &Command) -> CpgParams {
    CpgParams {
        gait: c.gait,
        step_height: [c.step_height; 4],
        duty_factor: c.duty_factor,
        step_frequency_hz: c.step_frequency_hz,
        ..CpgParams::default()
    }
}
