//! The robot's sensors, exactly what a real HyQ gives the controller and nothing more: joint
//! encoders (position, velocity), joint torques, and a trunk IMU (orientation, angular velocity,
//! linear acceleration as specific force). Each channel has white noise, a constant bias and a
//! delay of whole steps (see [`crate::SensorConfig`]); the noise comes from a seeded
//! `ChaCha8Rng`, so runs repeat bit for bit.
//!
//! Ground truth (base pose and velocity, contacts, centre of mass) is not here: it lives in
//! [`crate::GroundTruth`], for metrics only.

use crate::config::{Noise, Noise3, SensorConfig};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The trunk IMU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuReading {
    /// Orientation of the IMU (base) frame in the world frame.
    pub orientation: UnitQuaternion<f64>,
    /// Angular velocity of the trunk, IMU (base) axes \[rad/s\].
    pub angular_velocity: Vector3<f64>,
    /// Specific force at the IMU, IMU axes \[m/s²\]: proper acceleration minus gravity,
    /// `Rᵀ (p̈ − g)`; `[0, 0, 9.81]` at rest on level ground.
    pub linear_acceleration: Vector3<f64>,
}

impl Default for ImuReading {
    fn default() -> Self {
        Self {
            orientation: UnitQuaternion::identity(),
            angular_velocity: Vector3::zeros(),
            linear_acceleration: Vector3::zeros(),
        }
    }
}

/// What the robot measures, as delivered to the controller after a step. Joint vectors are in
/// the model's joint order (HyQ: LF, RF, LH, RH × HAA, HFE, KFE), i.e. `v\[6..\]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SensorReadings {
    /// The robot's clock at delivery \[s\] (simulated time after the step).
    pub time: f64,
    /// Joint positions \[rad\].
    pub joint_position: Vec<f64>,
    /// Joint velocities \[rad/s\].
    pub joint_velocity: Vec<f64>,
    /// Joint torques applied by the actuators (the command after saturation) \[N·m\].
    pub joint_torque: Vec<f64>,
    /// The trunk IMU.
    pub imu: ImuReading,
}

/// Standard-normal samples by the Box–Muller transform (two per pair of uniforms; the spare is
/// kept, and is part of the snapshot).
#[derive(Debug, Clone)]
pub(crate) struct Gaussian {
    pub rng: ChaCha8Rng,
    pub spare: Option<f64>,
}

impl Gaussian {
    #[inline]
    pub fn sample(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        // u1 in (0, 1] so that ln(u1) is finite.
        let u1: f64 = 1.0 - self.rng.gen::<f64>();
        let u2: f64 = self.rng.gen::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
    #[inline]
    fn noisy(&mut self, x: f64, n: &Noise) -> f64 {
        let w = if n.std > 0.0 { n.std * self.sample() } else { 0.0 };
        x + n.bias + w
    }
    #[inline]
    fn noisy3(&mut self, x: &Vector3<f64>, n: &Noise3) -> Vector3<f64> {
        let mut out = x + n.bias;
        for k in 0..3 {
            if n.std[k] > 0.0 {
                out[k] += n.std[k] * self.sample();
            }
        }
        out
    }
}

/// A ring buffer of `delay + 1` frames of `width` numbers each.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DelayLine {
    width: usize,
    slots: usize,
    head: usize,
    buf: Vec<f64>,
}

impl DelayLine {
    fn new(width: usize, delay: usize) -> Self {
        Self { width, slots: delay + 1, head: 0, buf: vec![0.0; width * (delay + 1)] }
    }
    /// The slot the next push writes.
    fn next_slot(&mut self) -> &mut [f64] {
        let i = (self.head + 1) % self.slots;
        &mut self.buf[i * self.width..(i + 1) * self.width]
    }
    fn commit(&mut self) {
        self.head = (self.head + 1) % self.slots;
    }
    /// The frame pushed `delay` pushes ago.
    fn delayed(&self) -> &[f64] {
        let i = (self.head + 1) % self.slots;
        &self.buf[i * self.width..(i + 1) * self.width]
    }
    /// Copies the newest frame into every slot.
    fn fill_with_newest(&mut self) {
        let (w, h) = (self.width, self.head);
        for i in 0..self.slots {
            if i != h {
                self.buf.copy_within(h * w..(h + 1) * w, i * w);
            }
        }
    }
}

/// The true quantities the sensors measure at one instant.
#[derive(Debug, Clone, Copy)]
pub struct TrueSignals<'a> {
    /// Joint positions \[rad\].
    pub q_joints: &'a [f64],
    /// Joint velocities \[rad/s\].
    pub v_joints: &'a [f64],
    /// Applied joint torques \[N·m\].
    pub tau: &'a [f64],
    /// The trunk's orientation in the world.
    pub orientation: UnitQuaternion<f64>,
    /// The trunk's angular velocity, trunk axes \[rad/s\].
    pub angular_velocity: Vector3<f64>,
    /// The specific force at the IMU, trunk axes \[m/s²\].
    pub specific_force: Vector3<f64>,
}

/// rcf-sim's sensors (noise, bias and delay of [`SensorConfig`], the noise seeded) for another
/// engine: it measures the true signals the engine gives after each step into the readings a
/// controller gets, as rcf-sim's [`crate::World`] does with its own.
#[derive(Debug, Clone)]
pub struct SensorModel {
    config: SensorConfig,
    gauss: Gaussian,
    pipeline: SensorPipeline,
}

impl SensorModel {
    /// The sensors of `config` for `nj` joints, the noise generator at `seed`.
    pub fn new(nj: usize, config: SensorConfig, seed: u64) -> Self {
        let gauss = Gaussian { rng: ChaCha8Rng::seed_from_u64(seed), spare: None };
        Self { pipeline: SensorPipeline::new(nj, &config), gauss, config }
    }

    /// The configuration.
    pub fn config(&self) -> &SensorConfig {
        &self.config
    }

    /// Measures `s` at `time` into the delay lines and writes the delayed readings into `out`;
    /// `prefill` (a reset) fills the delay lines with this measurement.
    pub fn measure(&mut self, s: &TrueSignals, time: f64, prefill: bool, out: &mut SensorReadings) {
        self.pipeline.measure(&self.config, &mut self.gauss, s, time, prefill, out);
    }
}

/// Noise, bias and delay of every channel.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SensorPipeline {
    encoders: DelayLine,
    torques: DelayLine,
    imu: DelayLine,
}

impl SensorPipeline {
    pub fn new(nj: usize, cfg: &SensorConfig) -> Self {
        Self {
            encoders: DelayLine::new(2 * nj, cfg.encoder_delay),
            torques: DelayLine::new(nj, cfg.torque_delay),
            imu: DelayLine::new(10, cfg.imu_delay),
        }
    }

    /// Measures `s` (noise and bias) into the delay lines and writes the delayed readings into
    /// `out`. When `prefill`, every slot of the delay lines gets this measurement (start-up).
    pub fn measure(
        &mut self,
        cfg: &SensorConfig,
        g: &mut Gaussian,
        s: &TrueSignals,
        time: f64,
        prefill: bool,
        out: &mut SensorReadings,
    ) {
        let nj = s.q_joints.len();
        {
            let e = self.encoders.next_slot();
            for j in 0..nj {
                e[j] = g.noisy(s.q_joints[j], &cfg.joint_position);
            }
            for j in 0..nj {
                e[nj + j] = g.noisy(s.v_joints[j], &cfg.joint_velocity);
            }
        }
        self.encoders.commit();
        {
            let t = self.torques.next_slot();
            for j in 0..nj {
                t[j] = g.noisy(s.tau[j], &cfg.joint_torque);
            }
        }
        self.torques.commit();
        {
            let o = &cfg.imu_orientation;
            let quat = if o.std == Vector3::zeros() && o.bias == Vector3::zeros() {
                s.orientation
            } else {
                s.orientation * UnitQuaternion::from_scaled_axis(g.noisy3(&Vector3::zeros(), o))
            };
            let w = g.noisy3(&s.angular_velocity, &cfg.imu_angular_velocity);
            let a = g.noisy3(&s.specific_force, &cfg.imu_linear_acceleration);
            let c = quat.coords;
            let m = self.imu.next_slot();
            m[..4].copy_from_slice(&[c[0], c[1], c[2], c[3]]);
            m[4..7].copy_from_slice(w.as_slice());
            m[7..10].copy_from_slice(a.as_slice());
        }
        self.imu.commit();
        if prefill {
            self.encoders.fill_with_newest();
            self.torques.fill_with_newest();
            self.imu.fill_with_newest();
        }
        // Delayed readings.
        out.time = time;
        let e = self.encoders.delayed();
        out.joint_position.copy_from_slice(&e[..nj]);
        out.joint_velocity.copy_from_slice(&e[nj..2 * nj]);
        out.joint_torque.copy_from_slice(self.torques.delayed());
        let m = self.imu.delayed();
        out.imu.orientation = UnitQuaternion::new_unchecked(Quaternion::new(m[3], m[0], m[1], m[2]));
        out.imu.angular_velocity = Vector3::new(m[4], m[5], m[6]);
        out.imu.linear_acceleration = Vector3::new(m[7], m[8], m[9]);
    }

    /// Copies another pipeline's buffers into this one without allocating (same sizes).
    pub fn copy_from(&mut self, o: &SensorPipeline) {
        for (a, b) in [(&mut self.encoders, &o.encoders), (&mut self.torques, &o.torques), (&mut self.imu, &o.imu)] {
            a.head = b.head;
            a.buf.copy_from_slice(&b.buf);
        }
    }

    /// True when `o` has the same buffer sizes.
    pub fn same_shape(&self, o: &SensorPipeline) -> bool {
        [(&self.encoders, &o.encoders), (&self.torques, &o.torques), (&self.imu, &o.imu)]
            .iter()
            .all(|(a, b)| a.width == b.width && a.slots == b.slots)
    }
}
