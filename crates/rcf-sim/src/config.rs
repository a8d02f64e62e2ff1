//! [`SimConfig`]: every parameter of the simulator, with units and defaults, validated once in
//! [`crate::World::new`].
//!
//! The defaults and the measurements behind them are in the crate documentation
//! (`crates/rcf-sim/README.md`).

use crate::error::{check_finite, check_param, Result};
use nalgebra::Vector3;

/// The ground-contact law, shared by every contact point (feet, shank and trunk samples).
///
/// Normal force (linear Kelvin–Voigt spring–damper, the damping cut where the total would pull):
/// `f_n = max(0, k δ + c δ̇)` while the penetration `δ > 0`, zero otherwise.
/// Tangential force (stick–slip): a spring–damper anchored where the contact touched down,
/// `f_t = −k_t s − c_t u_t` (`s` the tangential stretch from the anchor, `u_t` the tangential
/// velocity of the body point), limited by the Coulomb cone `|f_t| ≤ μ f_n`; while slipping the
/// force sits on the cone and the anchor is dragged along (re-anchored so that `k_t |s| = μ f_n`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    /// Normal stiffness `k` per contact point \[N/m\]. Default `1e5`: HyQ (86.8 kg) standing on
    /// four feet sinks `m g / (4 k) = 2.1 mm`, "a few mm" as with SL/Gazebo-style compliant ground.
    pub stiffness: f64,
    /// Normal damping `c` per contact point \[N·s/m\]. Default `600`: critical damping
    /// `2 √(k m)` for the vertical effective mass of a HyQ foot in the standing pose
    /// (`m = (J M⁻¹ Jᵀ)⁻¹_zz` = 0.96 kg, measured in `tests/contact.rs`), so a foot lands without
    /// bouncing; for the whole robot on four feet (21.7 kg per foot) it is ζ = 0.2.
    pub damping: f64,
    /// Tangential (stick) stiffness `k_t` \[N/m\]. Default `1e5` (same as the normal stiffness).
    pub tangential_stiffness: f64,
    /// Tangential damping `c_t` \[N·s/m\]. Default `600` (same as the normal damping).
    pub tangential_damping: f64,
    /// Coulomb friction coefficient `μ` (static = kinetic) \[-\]. Default `0.8`.
    pub friction: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self { stiffness: 1e5, damping: 600.0, tangential_stiffness: 1e5, tangential_damping: 600.0, friction: 0.8 }
    }
}

impl ContactParams {
    fn validate(&self) -> Result<()> {
        check_param("contact.stiffness", self.stiffness, true)?;
        check_param("contact.damping", self.damping, false)?;
        check_param("contact.tangential_stiffness", self.tangential_stiffness, true)?;
        check_param("contact.tangential_damping", self.tangential_damping, false)?;
        check_param("contact.friction", self.friction, false)
    }
}

/// Which collision shapes of the model become contact points, and how shapes other than spheres
/// are sampled.
///
/// - a sphere (HyQ's feet) is one contact of its own radius;
/// - a box (HyQ's trunk) becomes point contacts at its 8 corners, along its 12 edges (spacing at
///   most `box_spacing`) and at its 6 face centres;
/// - a cylinder or capsule (HyQ's shanks) becomes spheres of its radius along its axis (spacing at
///   most `cylinder_spacing`), leaving out those whose centre lies inside a sphere contact of the
///   same body (the foot at the end of the shank);
/// - meshes are ignored. There is no self-collision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionOptions {
    /// Use sphere shapes (feet). Default `true`.
    pub spheres: bool,
    /// Use box shapes (trunk). Default `true`.
    pub boxes: bool,
    /// Use cylinders and capsules (shanks). Default `true`.
    pub cylinders: bool,
    /// Largest spacing of the sample points along a box edge \[m\]. Default `0.25` (HyQ's trunk:
    /// 30 points).
    pub box_spacing: f64,
    /// Largest spacing of the spheres along a cylinder's axis \[m\]. Default `0.04` (twice HyQ's
    /// shank radius: neighbouring spheres touch; 9 per shank).
    pub cylinder_spacing: f64,
}

impl Default for CollisionOptions {
    fn default() -> Self {
        Self { spheres: true, boxes: true, cylinders: true, box_spacing: 0.25, cylinder_spacing: 0.04 }
    }
}

/// Joint actuation and passive joint effects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointOptions {
    /// Clamp each torque command to `±effort` (the URDF effort limit; HyQ: 150 N·m). Default `true`.
    pub saturate_torques: bool,
    /// Viscous joint damping \[N·m·s/rad\]: `None` uses each joint's URDF value (HyQ: 0.1),
    /// `Some(d)` sets `d` on every joint (`Some(0.0)` turns it off). Default `None`.
    pub damping: Option<f64>,
    /// Coulomb joint friction \[N·m\]: `None` uses each joint's URDF value (HyQ: 0), `Some(f)` sets
    /// `f` on every joint. Regularised as `−f tanh(q̇ / friction_velocity)`. Default `None`.
    pub friction: Option<f64>,
    /// Velocity scale of the regularised Coulomb friction \[rad/s\]. Default `0.01`.
    pub friction_velocity: f64,
    /// Enforce the URDF position limits with one-sided spring–dampers. Default `true`.
    pub position_limits: bool,
    /// Stiffness of the position-limit spring \[N·m/rad\]. Default `2e4`: a saturated 150 N·m
    /// actuator pushing into a limit overshoots it by 7.5 mrad (0.43°).
    pub limit_stiffness: f64,
    /// Damping of the position-limit spring \[N·m·s/rad\] (cut where it would pull the joint into
    /// the limit). Default `50`: about critical for the knee (≈ 0.03 kg·m²) on that spring.
    pub limit_damping: f64,
}

impl Default for JointOptions {
    fn default() -> Self {
        Self {
            saturate_torques: true,
            damping: None,
            friction: None,
            friction_velocity: 0.01,
            position_limits: true,
            limit_stiffness: 2e4,
            limit_damping: 50.0,
        }
    }
}

impl JointOptions {
    fn validate(&self) -> Result<()> {
        if let Some(d) = self.damping {
            check_param("joints.damping", d, false)?;
        }
        if let Some(f) = self.friction {
            check_param("joints.friction", f, false)?;
        }
        check_param("joints.friction_velocity", self.friction_velocity, true)?;
        check_param("joints.limit_stiffness", self.limit_stiffness, false)?;
        check_param("joints.limit_damping", self.limit_damping, false)
    }
}

/// White noise and constant bias of a scalar channel, the same for every joint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Noise {
    /// Standard deviation of the zero-mean Gaussian white noise added at each sample (units of
    /// the channel). Default `0`.
    pub std: f64,
    /// Constant offset added to each sample (units of the channel). Default `0`.
    pub bias: f64,
}

/// White noise and constant bias of a three-axis channel (sensor axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise3 {
    /// Per-axis standard deviation of the Gaussian white noise (units of the channel).
    /// Default zero.
    pub std: Vector3<f64>,
    /// Per-axis constant offset (units of the channel). Default zero.
    pub bias: Vector3<f64>,
}

impl Default for Noise3 {
    fn default() -> Self {
        Self { std: Vector3::zeros(), bias: Vector3::zeros() }
    }
}

/// The robot's sensors: noise, bias and delay of each channel, and where the IMU sits.
///
/// Delays are whole simulation steps: a reading delivered after step `k` is the measurement
/// taken after step `k − delay`. Defaults: ideal sensors (no noise, no bias, no delay).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorConfig {
    /// Joint encoder positions \[rad\].
    pub joint_position: Noise,
    /// Joint velocities \[rad/s\].
    pub joint_velocity: Noise,
    /// Joint torques (the applied, saturated command) \[N·m\].
    pub joint_torque: Noise,
    /// IMU orientation: a rotation vector \[rad\] (noise and bias) composed on the body side of the
    /// true orientation, `R_meas = R_true · exp(bias + noise)`.
    pub imu_orientation: Noise3,
    /// IMU angular velocity, IMU (= base) axes \[rad/s\].
    pub imu_angular_velocity: Noise3,
    /// IMU linear acceleration (specific force), IMU axes \[m/s²\].
    pub imu_linear_acceleration: Noise3,
    /// Delay of the joint position and velocity readings \[steps\]. Default `0`.
    pub encoder_delay: usize,
    /// Delay of the joint torque readings \[steps\]. Default `0`.
    pub torque_delay: usize,
    /// Delay of the IMU readings \[steps\]. Default `0`.
    pub imu_delay: usize,
    /// Position of the IMU in the base (trunk) frame \[m\]; its axes are the base axes. Default the
    /// base origin.
    pub imu_position: Vector3<f64>,
}

impl SensorConfig {
    /// Illustrative noise levels of the order of HyQ's sensors (not a calibration): encoders
    /// 1e-4 rad, velocities 0.02 rad/s, torques 0.5 N·m, IMU orientation 2e-3 rad, gyro
    /// 0.01 rad/s, accelerometer 0.02 m/s²; no bias, no delay.
    pub fn typical() -> Self {
        let n3 = |s: f64| Noise3 { std: Vector3::repeat(s), bias: Vector3::zeros() };
        Self {
            joint_position: Noise { std: 1e-4, bias: 0.0 },
            joint_velocity: Noise { std: 0.02, bias: 0.0 },
            joint_torque: Noise { std: 0.5, bias: 0.0 },
            imu_orientation: n3(2e-3),
            imu_angular_velocity: n3(0.01),
            imu_linear_acceleration: n3(0.02),
            ..Self::default()
        }
    }

    fn validate(&self) -> Result<()> {
        for (name, n) in [
            ("sensors.joint_position", &self.joint_position),
            ("sensors.joint_velocity", &self.joint_velocity),
            ("sensors.joint_torque", &self.joint_torque),
        ] {
            check_param(&format!("{name}.std"), n.std, false)?;
            check_finite(&format!("{name}.bias"), n.bias)?;
        }
        for (name, n) in [
            ("sensors.imu_orientation", &self.imu_orientation),
            ("sensors.imu_angular_velocity", &self.imu_angular_velocity),
            ("sensors.imu_linear_acceleration", &self.imu_linear_acceleration),
        ] {
            for k in 0..3 {
                check_param(&format!("{name}.std[{k}]"), n.std[k], false)?;
                check_finite(&format!("{name}.bias[{k}]"), n.bias[k])?;
            }
        }
        for k in 0..3 {
            check_finite(&format!("sensors.imu_position[{k}]"), self.imu_position[k])?;
        }
        for (name, d) in [
            ("sensors.encoder_delay", self.encoder_delay),
            ("sensors.torque_delay", self.torque_delay),
            ("sensors.imu_delay", self.imu_delay),
        ] {
            if d > 100_000 {
                return Err(crate::SimError::InvalidParameter {
                    name: name.to_string(),
                    expected: "a delay of at most 100000 steps",
                    value: d as f64,
                });
            }
        }
        Ok(())
    }
}

/// Everything [`crate::World::new`] needs besides the model and the terrain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Time step \[s\]. Default `1e-3` (1 kHz, the rate of HyQ's joint loops, so a controller can
    /// run once per step). With the default contact parameters a PD stand (Kp 400, Kd 15) is
    /// stable up to 2 ms and the passive robot up to 3 ms (README, `examples/dt_sweep.rs`).
    pub dt: f64,
    /// Ground-contact law.
    pub contact: ContactParams,
    /// Which collision shapes make contacts.
    pub collision: CollisionOptions,
    /// Actuation and passive joint effects.
    pub joints: JointOptions,
    /// Sensor noise, bias and delay.
    pub sensors: SensorConfig,
    /// Seed of the sensor-noise generator (`ChaCha8Rng::seed_from_u64`). Default `0`.
    pub seed: u64,
    /// Largest number of active-set passes of the implicit contact solve per step (each pass is
    /// one factorisation). Default `8`; typically one or two are used.
    pub max_contact_iterations: usize,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            contact: ContactParams::default(),
            collision: CollisionOptions::default(),
            joints: JointOptions::default(),
            sensors: SensorConfig::default(),
            seed: 0,
            max_contact_iterations: 8,
        }
    }
}

impl SimConfig {
    /// Checks every parameter (done by [`crate::World::new`]).
    pub fn validate(&self) -> Result<()> {
        check_param("dt", self.dt, true)?;
        if self.dt > 0.1 {
            return Err(crate::SimError::InvalidParameter {
                name: "dt".into(),
                expected: "a time step of at most 0.1 s",
                value: self.dt,
            });
        }
        self.contact.validate()?;
        check_param("collision.box_spacing", self.collision.box_spacing, true)?;
        check_param("collision.cylinder_spacing", self.collision.cylinder_spacing, true)?;
        self.joints.validate()?;
        self.sensors.validate()?;
        if self.max_contact_iterations == 0 {
            return Err(crate::SimError::InvalidParameter {
                name: "max_contact_iterations".into(),
                expected: "at least 1",
                value: 0.0,
            });
        }
        Ok(())
    }
}
