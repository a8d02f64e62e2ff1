//! Ground truth: what the simulator knows and the robot does not. For metrics, plots and tests
//! only; a controller must never read it (it gets [`crate::SensorReadings`]).

use crate::contact::ContactState;
use nalgebra::{UnitQuaternion, Vector3};

/// The true state of the world after the last step (or after `set_state`/`restore`).
///
/// Momentum and energy are of the whole robot; "world" vectors are in world axes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GroundTruth {
    /// Simulated time \[s\].
    pub time: f64,
    /// Base (trunk) origin, world \[m\].
    pub base_position: Vector3<f64>,
    /// Base orientation in the world.
    pub base_orientation: UnitQuaternion<f64>,
    /// Velocity of the base origin, world axes \[m/s\].
    pub base_linear_velocity: Vector3<f64>,
    /// Angular velocity of the base, world axes \[rad/s\].
    pub base_angular_velocity: Vector3<f64>,
    /// Acceleration of the base origin over the last step, world axes \[m/s²\] (finite difference
    /// of the world velocity, the acceleration the integrator applied; zero after `set_state`).
    pub base_linear_acceleration: Vector3<f64>,
    /// Centre of mass, world \[m\].
    pub com: Vector3<f64>,
    /// Velocity of the centre of mass, world \[m/s\].
    pub com_velocity: Vector3<f64>,
    /// Total linear momentum `m ċ`, world \[kg·m/s\].
    pub linear_momentum: Vector3<f64>,
    /// Total angular momentum about the centre of mass, world axes \[kg·m²/s\].
    pub angular_momentum_com: Vector3<f64>,
    /// Total angular momentum about the world origin \[kg·m²/s\].
    pub angular_momentum_origin: Vector3<f64>,
    /// Kinetic energy \[J\].
    pub kinetic_energy: f64,
    /// Gravitational potential energy `−m gᵀ c` \[J\] (zero at the world origin).
    pub potential_energy: f64,
    /// State of every contact point (same order as [`crate::World::contact_points`]).
    pub contacts: Vec<ContactState>,
    /// Number of contact points that carried a force during the last step.
    pub active_contacts: usize,
    /// Sum of the contact forces of the last step, world \[N\].
    pub contact_force: Vector3<f64>,
    /// Moment of the contact forces about the world origin during the last step \[N·m\].
    pub contact_torque_origin: Vector3<f64>,
    /// Sum of the disturbance forces of the last step, world \[N\].
    pub disturbance_force: Vector3<f64>,
    /// Moment of the disturbances (forces and pure torques) about the world origin \[N·m\].
    pub disturbance_torque_origin: Vector3<f64>,
    /// Torques applied by the actuators during the last step (after saturation) \[N·m\].
    pub joint_torque: Vec<f64>,
    /// Torques of the passive joint effects during the last step (damping, friction, position
    /// limits) \[N·m\].
    pub joint_passive_torque: Vec<f64>,
    /// Number of active-set passes (factorisations) the last step's contact solve took; equal to
    /// `SimConfig::max_contact_iterations` when the iteration stopped at the cap, unconverged.
    pub solver_passes: usize,
}
