//! The physics-engine interface of the closed loop: what a controller tick needs from a simulated
//! robot (sensor readings in, joint torques out) and what the metrics read (ground truth). rcf-sim's
//! [`World`] implements it; so does `rcf_mujoco::MujocoWorld` (the `mujoco` feature). Callers are
//! generic over it (static dispatch: the embedded engine's tick is unchanged).

use crate::{Disturbance, DisturbanceId, GroundTruth, SensorReadings, Terrain, World};

/// A simulated robot stepped at a fixed rate with joint torques.
pub trait Engine {
    /// Why a step or a disturbance was refused.
    type Error: std::error::Error + Send + Sync + 'static;

    /// The robot's kinematic model (joint order of every joint vector).
    fn model(&self) -> &rcf_dynamics::Model;
    /// Time step \[s\].
    fn dt(&self) -> f64;
    /// Simulated time \[s\].
    fn time(&self) -> f64;
    /// Generalised position (rcf-dynamics layout: base position, base quaternion x y z w, joints).
    fn q(&self) -> &[f64];
    /// Generalised velocity (rcf-dynamics layout: base twist in the base frame, joints).
    fn v(&self) -> &[f64];
    /// Steps taken since the start.
    fn step_count(&self) -> u64;
    /// Height of the ground under the point (`x`, `y`) \[m\].
    fn ground_height(&self, x: f64, y: f64) -> f64;
    /// The ground the robot stands on (rcf-sim's description; for scenes and replays).
    fn terrain(&self) -> &Terrain;
    /// The first contact point (index into [`GroundTruth::contacts`]) of `link`.
    fn contact_index(&self, link: &str) -> Option<usize>;
    /// The contact points on the base's boxes (a touch is a fall).
    fn base_box_contacts(&self) -> Vec<usize>;
    /// The sensor readings after the last step: the only thing a controller may read.
    fn sensors(&self) -> &SensorReadings;
    /// Ground truth after the last step (metrics only).
    fn truth(&self) -> &GroundTruth;
    /// The contact point (index into [`GroundTruth::contacts`]) of the foot frame `frame`.
    fn foot_contact(&self, frame: usize) -> Option<usize>;
    /// Advances one step with the commanded joint torques `tau` \[N·m\] (model joint order).
    fn step(&mut self, tau: &[f64]) -> Result<(), Self::Error>;
    /// Registers a push (a force or torque on a body); started by its [`crate::Start`] or by
    /// [`Self::trigger_disturbance`].
    fn add_disturbance(&mut self, d: Disturbance) -> Result<DisturbanceId, Self::Error>;
    /// Starts a disturbance registered with a manual start.
    fn trigger_disturbance(&mut self, id: DisturbanceId) -> Result<(), Self::Error>;
}

impl Engine for World {
    type Error = crate::SimError;

    fn model(&self) -> &rcf_dynamics::Model {
        World::model(self)
    }
    fn dt(&self) -> f64 {
        World::dt(self)
    }
    fn time(&self) -> f64 {
        World::time(self)
    }
    fn q(&self) -> &[f64] {
        World::q(self)
    }
    fn v(&self) -> &[f64] {
        World::v(self)
    }
    fn step_count(&self) -> u64 {
        World::step_count(self)
    }
    fn ground_height(&self, x: f64, y: f64) -> f64 {
        self.terrain().height_at(x, y)
    }
    fn terrain(&self) -> &Terrain {
        World::terrain(self)
    }
    fn contact_index(&self, link: &str) -> Option<usize> {
        World::contact_index(self, link)
    }
    fn base_box_contacts(&self) -> Vec<usize> {
        // The base: the body of the free-flyer joint.
        let model = World::model(self);
        let base = model.joints.iter().position(|j| j.jtype == rcf_dynamics::JointType::FreeFlyer);
        let base = base.unwrap_or(1);
        let points = self.contact_points().iter().enumerate();
        points.filter(|(_, p)| p.shape == crate::ContactShape::BoxSample && p.body == base).map(|(i, _)| i).collect()
    }
    fn sensors(&self) -> &SensorReadings {
        World::sensors(self)
    }
    fn truth(&self) -> &GroundTruth {
        World::truth(self)
    }
    fn foot_contact(&self, frame: usize) -> Option<usize> {
        World::foot_contact(self, frame)
    }
    fn step(&mut self, tau: &[f64]) -> Result<(), Self::Error> {
        World::step(self, tau)
    }
    fn add_disturbance(&mut self, d: Disturbance) -> Result<DisturbanceId, Self::Error> {
        World::add_disturbance(self, d)
    }
    fn trigger_disturbance(&mut self, id: DisturbanceId) -> Result<(), Self::Error> {
        World::trigger_disturbance(self, id)
    }
}
