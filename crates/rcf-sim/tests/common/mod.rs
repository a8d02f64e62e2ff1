//! Shared helpers of the rcf-sim tests and benches: HyQ worlds and a standing controller.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use rcf_dynamics::{self as rd, hyq, Model, ReferenceFrame};
use rcf_sim::{SensorReadings, SimConfig, Terrain, World};

/// HyQ's standing pose with the foot spheres resting on z = 0 (centres at z = r) plus `lift` [m].
pub fn standing_q(model: &Model, lift: f64) -> Vec<f64> {
    let mut q = hyq::standing(model);
    let mut data = rd::Data::new(model);
    rd::forward_kinematics(model, &mut data, &q).unwrap();
    // Lowest foot-sphere centre on z = r.
    let zmin = hyq::FOOT_FRAMES
        .iter()
        .map(|f| rd::frame_position(model, &data, model.frame_id(f).unwrap()).unwrap().z)
        .fold(f64::INFINITY, f64::min);
    q[2] += hyq::FOOT_RADIUS - zmin + lift;
    q
}

/// A HyQ world on flat ground at z = 0, standing with the feet just touching (+ `lift`).
pub fn hyq_world(config: SimConfig, lift: f64) -> World {
    let model = hyq::model();
    let q = standing_q(&model, lift);
    let mut w = World::new(model, Terrain::Flat { height: 0.0 }, config).unwrap();
    w.set_state(&q, &[0.0; 18]).unwrap();
    w
}

/// Joint torques that hold `q` statically on the four feet (contact points at the bottom of the
/// foot spheres): the minimum-norm foot forces λ with `J_c,baseᵀ λ = g_base`, then
/// `τ = g_joints − J_c,jointsᵀ λ`. Returns (τ, λ stacked LF, RF, LH, RH).
pub fn static_balance(model: &Model, q: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut data = rd::Data::new(model);
    let g = rd::generalized_gravity(model, &mut data, q).unwrap().clone();
    rd::compute_joint_jacobians(model, &mut data, q).unwrap();
    let nv = model.nv;
    let mut jc = DMatrix::zeros(12, nv);
    let mut jf = DMatrix::zeros(6, nv);
    for (i, f) in hyq::FOOT_FRAMES.iter().enumerate() {
        rd::frame_jacobian(model, &data, model.frame_id(f).unwrap(), ReferenceFrame::LocalWorldAligned, &mut jf)
            .unwrap();
        // Bottom of the sphere: v_b = v_c + ω × (−r ẑ) = v_c + r ẑ × ω.
        let r = hyq::FOOT_RADIUS;
        for c in 0..nv {
            let (wx, wy) = (jf[(3, c)], jf[(4, c)]);
            jc[(3 * i, c)] = jf[(0, c)] - r * wy;
            jc[(3 * i + 1, c)] = jf[(1, c)] + r * wx;
            jc[(3 * i + 2, c)] = jf[(2, c)];
        }
    }
    let jb = jc.columns(0, 6).into_owned(); // 12 × 6
    let gb = DVector::from_column_slice(&g.as_slice()[..6]);
    let lambda = &jb * (jb.transpose() * &jb).try_inverse().unwrap() * gb;
    let tau = DVector::from_column_slice(&g.as_slice()[6..]) - jc.columns(6, nv - 6).transpose() * &lambda;
    (tau.as_slice().to_vec(), lambda.as_slice().to_vec())
}

/// Joint PD around a posture plus a constant feed-forward, from the sensor readings only.
#[derive(Debug, Clone)]
pub struct StandController {
    pub q_des: Vec<f64>,
    pub tau_ff: Vec<f64>,
    pub kp: f64,
    pub kd: f64,
}

impl StandController {
    /// PD on HyQ's standing joint angles with the static-balance feed-forward of that posture.
    pub fn hyq(model: &Model, kp: f64, kd: f64) -> Self {
        let q = standing_q(model, 0.0);
        let (tau_ff, _) = static_balance(model, &q);
        Self { q_des: q[7..].to_vec(), tau_ff, kp, kd }
    }
    /// τ = Kp (q_des − q) − Kd q̇ + τ_ff, written into `out`.
    pub fn torques(&self, s: &SensorReadings, out: &mut [f64]) {
        for j in 0..out.len() {
            out[j] = self.kp * (self.q_des[j] - s.joint_position[j]) - self.kd * s.joint_velocity[j] + self.tau_ff[j];
        }
    }
}

/// A one-body floating model (`body` link) of `mass` [kg] and uniform-box-like inertia
/// `inertia_diag` [kg·m²] with one collision `shape` at its origin.
pub fn single_body(mass: f64, inertia_diag: [f64; 3], shape: rd::Shape) -> Model {
    use nalgebra::{Matrix3, Vector3};
    let mut b = rd::ModelBuilder::new("single");
    let inertia = rd::Inertia::new(mass, Vector3::zeros(), Matrix3::from_diagonal(&Vector3::from(inertia_diag)));
    let j = b
        .add_joint("root", None, rd::JointType::FreeFlyer, rd::Se3::identity(), rd::JointLimits::unbounded(), inertia)
        .unwrap();
    let f = b.add_frame("body", Some(j), rd::Se3::identity(), rd::FrameKind::Link);
    b.add_collision(rd::Collision {
        link: "body".into(),
        frame: f,
        parent: Some(j),
        placement: rd::Se3::identity(),
        shape,
    });
    b.build().unwrap()
}

/// Runs `world` for `seconds` with the stand controller on the sensor readings, calling `each`
/// after every step.
pub fn run_stand(world: &mut World, ctl: &StandController, seconds: f64, mut each: impl FnMut(&World)) {
    let mut tau = vec![0.0; world.num_joints()];
    let n = (seconds / world.dt()).round() as usize;
    for _ in 0..n {
        ctl.torques(world.sensors(), &mut tau);
        world.step(&tau).unwrap();
        each(world);
    }
}
