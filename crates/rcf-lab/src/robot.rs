//! Robots from robot files (`robots/<name>.toml`, documented in `robots/README.md`): the URDF,
//! the names of the base, of each leg's joints and foot, the foot radius and the standing pose.
//! Everything else — the controller's stance, gains and thresholds, the contact's stiffness — follows
//! from the robot by the scaling rule of [`Scale`], with HyQ (the paper's robot, whose values
//! the defaults are) as the reference.
//!
//! Shipped robots (their files and URDFs compiled in): `hyq`, `anymal_c`, `a1`, `solo12`.

use crate::closed_loop::{ClosedLoop, LoopError, START_PENETRATION};
use crate::scenario::spans::{display_key, line_col, split_message, SourceMap};
use crate::scenario::{read_bounded, MAX_SCENARIO_BYTES};
use rcf_control::controller::{Command, ControllerParams};
use rcf_control::robot::LegNames;
use rcf_dynamics::{self as dy, Model, RootJoint};
use rcf_sim::{SimConfig, Terrain, World};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The shipped robots: name, robot file, URDF.
const SHIPPED: [(&str, &str, &str); 4] = [
    ("hyq", include_str!("../../../robots/hyq.toml"), dy::hyq::HYQ_URDF),
    ("anymal_c", include_str!("../../../robots/anymal_c.toml"), include_str!("../../../models/anymal_c/anymal_c.urdf")),
    ("a1", include_str!("../../../robots/a1.toml"), include_str!("../../../models/a1/a1.urdf")),
    ("solo12", include_str!("../../../robots/solo12.toml"), include_str!("../../../models/solo12/solo12.urdf")),
];

/// The names of the shipped robots.
pub fn shipped_names() -> Vec<&'static str> {
    SHIPPED.iter().map(|s| s.0).collect()
}

/// Why a robot could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// No shipped robot has this name.
    #[error("no shipped robot '{name}' (shipped: {})", shipped_names().join(", "))]
    Unknown {
        /// The name asked for.
        name: String,
    },
    /// The robot file could not be read.
    #[error("cannot read robot file {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The URDF a robot file names could not be read.
    #[error("cannot read the URDF {} (robot file {}'s `urdf`): {error}", path.display(), file.display())]
    UrdfIo {
        /// The URDF's path.
        path: PathBuf,
        /// The robot file.
        file: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// A key of the robot file is missing, misspelt or of the wrong type.
    #[error("{file}:{line}: `{}`: expected {expected}, found {found}", display_key(key))]
    Invalid {
        /// The file.
        file: String,
        /// The line of the key, from 1.
        line: usize,
        /// Dotted path of the key.
        key: String,
        /// What a valid value is.
        expected: String,
        /// What was found.
        found: String,
    },
    /// The URDF could not be loaded, or the names do not match it.
    #[error("robot '{robot}': {message}")]
    Model {
        /// The robot.
        robot: String,
        /// What is wrong.
        message: String,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LegSpec {
    haa: String,
    hfe: String,
    kfe: String,
    foot: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Legs {
    lf: LegSpec,
    rf: LegSpec,
    lh: LegSpec,
    rh: LegSpec,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Standing {
    lf: [f64; 3],
    rf: [f64; 3],
    lh: [f64; 3],
    rh: [f64; 3],
    /// The base's height above the foot-sphere centres \[m\] (default: from the pose's feet).
    base_height: Option<f64>,
}

/// A robot file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    name: String,
    urdf: String,
    base_link: String,
    foot_radius: f64,
    legs: Legs,
    standing: Standing,
}

/// A robot ready to simulate and control.
#[derive(Debug, Clone)]
pub struct Robot {
    /// Its name.
    pub name: String,
    /// The model (free-flyer base).
    pub model: Model,
    /// The legs' joint and foot names, paper order LF, RF, LH, RH.
    pub legs: [LegNames; 4],
    /// The base link (pushes are applied to it).
    pub base_link: String,
    /// The foot spheres' radius \[m\].
    pub foot_radius: f64,
    /// The feet whose contact sphere (of `foot_radius`) comes from the robot file: their URDF
    /// links carry no collision sphere (a mesh, or nothing).
    pub added_foot_spheres: Vec<String>,
    /// The standing configuration with the foot-sphere centres on z = 0.
    pub standing: Vec<f64>,
    /// The robot's size relative to HyQ's.
    pub scale: Scale,
}

/// The ratios of a robot's size to HyQ's that scale the defaults (dynamic similarity: the same
/// Froude number `v²/(g h)`, so times scale by `√λ`; forces by `μ`; torques by `μ λ`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// Mass over HyQ's (`μ`).
    pub mass: f64,
    /// Standing height (the base above the feet) over HyQ's (`λ`).
    pub height: f64,
    /// Mean lateral foot distance from the centre line in the standing pose over HyQ's.
    pub width: f64,
    /// Mean longitudinal foot distance from the base origin in the standing pose over HyQ's.
    pub length: f64,
}

/// The height, half width and half length of the standing feet (base frame, foot centres) \[m\].
fn stance_measures(model: &Model, q: &[f64], feet: &[usize; 4]) -> Result<[f64; 3], String> {
    let mut data = dy::Data::new(model);
    let mut q0 = q.to_vec();
    q0[..7].copy_from_slice(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    dy::forward_kinematics(model, &mut data, &q0).map_err(|e| e.to_string())?;
    let mut m = [0.0; 3];
    for &f in feet {
        let p = dy::frame_position(model, &data, f).map_err(|e| e.to_string())?;
        m[0] -= p.z / 4.0;
        m[1] += p.y.abs() / 4.0;
        m[2] += p.x.abs() / 4.0;
    }
    Ok(m)
}

/// Gives the foot link `foot` its contact sphere of `radius` (the robot file's `foot_radius`):
/// when the URDF puts a collision sphere on the link, its radius must be `radius`; when it puts
/// none there (a mesh, as in many vendors' URDFs, or nothing), a sphere of `radius` is added
/// centred at the link's origin — the simulator samples primitives only, and a foot without one
/// would not touch the ground. `Ok(true)` when a sphere was added.
fn foot_sphere(model: &mut Model, foot: &str, radius: f64) -> Result<bool, String> {
    let frame = model.frame_id(foot).map_err(|e| e.to_string())?;
    let (parent, placement) = (model.frames[frame].parent, model.frames[frame].placement);
    let urdf_radius = model.collisions.iter().find_map(|c| match c.shape {
        dy::Shape::Sphere { radius } if c.link == foot && c.parent == parent => Some(radius),
        _ => None,
    });
    match urdf_radius {
        Some(r) if (r - radius).abs() > 1e-9 => Err(format!(
            "foot_radius = {radius} m, but the URDF's collision sphere of '{foot}' has radius {r} m: \
             expected the two to agree"
        )),
        Some(_) => Ok(false),
        None => {
            let shape = dy::Shape::Sphere { radius };
            model.collisions.push(dy::Collision { link: foot.to_string(), frame, parent, placement, shape });
            Ok(true)
        }
    }
}

/// The foot frame for the foot named `foot`: `foot` itself when its origin is the centre of its
/// link's collision sphere (or it has none), else a frame `{foot}_sphere_centre` added there (a
/// URDF whose foot frame is the sole, e.g. ANYmal's `*_FOOT`).
fn centre_foot(model: &mut Model, foot: &str) -> Result<String, dy::DynamicsError> {
    let id = model.frame_id(foot)?;
    let frame = &model.frames[id];
    let sphere = model
        .collisions
        .iter()
        .find(|c| c.link == foot && c.parent == frame.parent && matches!(c.shape, dy::Shape::Sphere { .. }));
    match sphere {
        Some(c) if (c.placement.trans - frame.placement.trans).norm() > 1e-9 => {
            let (parent, centre) = (frame.parent, dy::Se3::from_translation(c.placement.trans));
            let name = format!("{foot}_sphere_centre");
            model.add_frame(&name, parent, centre)?;
            Ok(name)
        }
        _ => Ok(foot.to_string()),
    }
}

/// The standing pose's angles are finite and within their joints' position limits (a pose the
/// robot cannot take would start it in the joint-limit springs, or with NaN feet).
fn check_standing(model: &Model, legs: &[LegNames; 4], st: &Standing) -> Result<(), String> {
    let poses = [("lf", st.lf), ("rf", st.rf), ("lh", st.lh), ("rh", st.rh)];
    for ((key, angles), leg) in poses.iter().zip(legs) {
        for (k, (joint, &a)) in [&leg.haa, &leg.hfe, &leg.kfe].into_iter().zip(angles).enumerate() {
            let l = model.joints[model.joint_id(joint).map_err(|e| e.to_string())?].limits;
            if !(a.is_finite() && a >= l.lower && a <= l.upper) {
                return Err(format!(
                    "standing.{key}[{k}] ('{joint}'): expected a finite angle within the joint's limits [{}, {}] rad, found {a}",
                    l.lower, l.upper
                ));
            }
        }
    }
    Ok(())
}

/// The standing base height: the file's `standing.base_height` if given, else the pose's own `h`
/// \[m\]. A given height must keep the feet resting on the ground: at most a foot radius `r` into
/// it (the sphere centres on the ground) and at most `h` above it (higher is a drop, not a stand).
fn base_height(given: Option<f64>, h: f64, r: f64) -> Result<f64, String> {
    match given {
        None => Ok(h),
        Some(b) if b.is_finite() && b >= h - r && b <= 2.0 * h => Ok(b),
        Some(b) => Err(format!(
            "standing.base_height: expected a height in [{:.4}, {:.4}] m (the pose's own {h:.4} m, less at most \
             the foot radius {r} m, plus at most itself: the feet start on the ground), found {b} m",
            h - r,
            2.0 * h
        )),
    }
}

/// The base link is a link of the free-flyer's body (the URDF's root link or one fixed to it):
/// pushes are applied to it and the controller's IMU is on it.
fn check_base_link(model: &Model, base_link: &str) -> Result<(), String> {
    let frame = model.frame_id(base_link).map_err(|_| format!("no link named '{base_link}' (base_link)"))?;
    match model.frames[frame].parent {
        Some(0) => Ok(()),
        Some(j) => Err(format!(
            "base_link = '{base_link}': expected a link of the free-flyer base (the URDF's root link or a link \
             fixed to it), found a link moved by joint '{}'",
            model.joints[j].name
        )),
        None => Err(format!(
            "base_link = '{base_link}': expected a link of the free-flyer base, found a link fixed to the world"
        )),
    }
}

/// HyQ's stance measures ([`stance_measures`]) in its SRDF standing pose: the reference of [`Scale`].
fn hyq_measures() -> Result<[f64; 3], String> {
    let model = dy::hyq::model();
    let b = rcf_control::robot::RobotBinding::hyq(&model).map_err(|e| e.to_string())?;
    stance_measures(&model, &dy::hyq::standing(&model), &b.foot_frames)
}

impl Robot {
    /// A shipped robot by name.
    pub fn shipped(name: &str) -> Result<Self, RobotError> {
        let (_, text, urdf) =
            SHIPPED.iter().find(|s| s.0 == name).ok_or_else(|| RobotError::Unknown { name: name.to_string() })?;
        let file = parse(text, &format!("robots/{name}.toml"))?;
        Self::build(file, urdf)
    }

    /// A robot from a robot file (its `urdf` a shipped name or a path relative to the file).
    pub fn from_file(path: &Path) -> Result<Self, RobotError> {
        let text = read_bounded(path, MAX_SCENARIO_BYTES)
            .map_err(|error| RobotError::Io { path: path.to_path_buf(), error })?;
        let file = parse(&text, &path.display().to_string())?;
        let shipped = SHIPPED.iter().find(|s| s.0 == file.urdf);
        let urdf = match shipped {
            Some(s) => s.2.to_string(),
            None => {
                let p = path.parent().unwrap_or(Path::new("")).join(&file.urdf);
                read_bounded(&p, dy::urdf::MAX_URDF_BYTES).map_err(|error| RobotError::UrdfIo {
                    path: p,
                    file: path.to_path_buf(),
                    error,
                })?
            }
        };
        Self::build(file, &urdf)
    }

    /// A shipped robot's name, or else a robot file's path.
    pub fn named_or_file(name_or_path: &str) -> Result<Self, RobotError> {
        if SHIPPED.iter().any(|s| s.0 == name_or_path) {
            Self::shipped(name_or_path)
        } else if name_or_path.ends_with(".toml") {
            Self::from_file(Path::new(name_or_path))
        } else {
            Err(RobotError::Unknown { name: name_or_path.to_string() })
        }
    }

    fn build(f: RobotFile, urdf: &str) -> Result<Self, RobotError> {
        let err = |message: String| RobotError::Model { robot: f.name.clone(), message };
        if f.name.trim().is_empty() {
            return Err(err(format!("name: expected a non-empty name, found {:?}", f.name)));
        }
        let mut model = dy::model_from_urdf_str(urdf, RootJoint::FreeFlyer).map_err(|e| err(e.to_string()))?;
        let l = &f.legs;
        let mut legs = [&l.lf, &l.rf, &l.lh, &l.rh].map(|s| LegNames {
            haa: s.haa.clone(),
            hfe: s.hfe.clone(),
            kfe: s.kfe.clone(),
            foot: s.foot.clone(),
        });
        let mut added_foot_spheres = Vec::new();
        for leg in &mut legs {
            if foot_sphere(&mut model, &leg.foot, f.foot_radius).map_err(|e| err(format!("leg '{}': {e}", leg.foot)))? {
                added_foot_spheres.push(leg.foot.clone());
            }
            leg.foot = centre_foot(&mut model, &leg.foot).map_err(|e| err(e.to_string()))?;
        }
        let binding = rcf_control::robot::RobotBinding::new(&model, &legs).map_err(|e| err(e.to_string()))?;
        let mut q = dy::neutral(&model);
        let st = &f.standing;
        for (leg, angles) in binding.legs.iter().zip([st.lf, st.rf, st.lh, st.rh]) {
            q[leg.idx_q..leg.idx_q + 3].copy_from_slice(&angles);
        }
        check_standing(&model, &legs, st).map_err(err)?;
        let [h, w, len] = stance_measures(&model, &q, &binding.foot_frames).map_err(err)?;
        if !(f.foot_radius > 0.0 && f.foot_radius < h) {
            return Err(err(format!("foot_radius = {}: expected in (0, the standing height {h:.3}) m", f.foot_radius)));
        }
        q[2] = base_height(st.base_height, h, f.foot_radius).map_err(err)?;
        check_base_link(&model, &f.base_link).map_err(err)?;
        let [h0, w0, l0] = hyq_measures().map_err(err)?;
        let mass = model.total_mass() / dy::hyq::model().total_mass();
        // HyQ's own file gives exactly 1 for every ratio (the same numbers divided by themselves).
        let scale = Scale { mass, height: h / h0, width: w / w0, length: len / l0 };
        Ok(Self {
            name: f.name,
            model,
            legs,
            base_link: f.base_link,
            foot_radius: f.foot_radius,
            added_foot_spheres,
            standing: q,
            scale,
        })
    }

    /// A shipped robot's file text (empty for an unknown name).
    pub fn shipped_text(name: &str) -> &'static str {
        SHIPPED.iter().find(|s| s.0 == name).map_or("", |s| s.1)
    }

    /// The standing height above the ground: the base over the foot centres \[m\].
    pub fn standing_height(&self) -> f64 {
        self.standing[2]
    }

    /// The controller's parameters for this robot: HyQ's defaults scaled by [`Scale`] (identical
    /// for HyQ).
    pub fn controller_params(&self) -> ControllerParams {
        let Scale { mass: mu, height: lambda, width, length } = self.scale;
        let t = lambda.sqrt(); // the time scale of dynamic similarity
        let d = ControllerParams::default();
        let mut p = ControllerParams {
            stance_height: d.stance_height * lambda,
            stance_width: d.stance_width * width,
            stance_length: d.stance_length * length,
            // Torque per radian ∝ m g h; damping ∝ that times the time scale.
            kp_swing: d.kp_swing * mu * lambda,
            kd_swing: d.kd_swing * mu * lambda * t,
            kp_stance: d.kp_stance * mu * lambda,
            kd_stance: d.kd_stance * mu * lambda * t,
            stand_up_time: d.stand_up_time * t,
            ..d
        };
        p.trunk.kp_roll *= mu * lambda;
        p.trunk.kd_roll *= mu * lambda * t;
        p.trunk.kp_pitch *= mu * lambda;
        p.trunk.kd_pitch *= mu * lambda * t;
        // A force per metre ∝ m g / h.
        p.trunk.kp_height *= mu / lambda;
        p.trunk.kd_height *= mu / t;
        p.touchdown.force_threshold *= mu;
        // A speed ∝ √λ.
        p.stumble.max_recoil *= t;
        p.careful_gait.hold_time *= t;
        p.careful_gait.blend_time *= t;
        p.careful_gait.step_length *= lambda;
        p.push_recovery.max_offset *= lambda;
        p.push_recovery.sagittal_max_offset = d.push_recovery.sagittal_max_offset.map(|x| x * lambda);
        p.push_recovery.min_midline_distance *= width;
        // The command checks: lengths with the legs, the step frequency with 1/√λ.
        let l = &mut p.command_limits;
        l.max_step_height *= lambda;
        l.max_step_length *= lambda;
        l.yaw_lever_arm *= lambda;
        l.max_step_frequency_hz /= t;
        p
    }

    /// The default gait command scaled by Froude number: step height ∝ `λ`, frequency ∝ `1/√λ`.
    pub fn command(&self) -> Command {
        let d = Command::default();
        let lambda = self.scale.height;
        Command { step_height: d.step_height * lambda, step_frequency_hz: d.step_frequency_hz / lambda.sqrt(), ..d }
    }

    /// The speed matched by Froude number to HyQ's `v` \[m/s\]: `v √λ`.
    pub fn froude_speed(&self, v: f64) -> f64 {
        v * self.scale.height.sqrt()
    }

    /// The simulator's configuration: the contact stiffness per point scaled with the weight over
    /// the height (`μ/λ`, so that the static penetration scales with the robot) and the damping
    /// keeping HyQ's damping ratio (`μ/√λ`).
    pub fn sim_config(&self) -> SimConfig {
        let Scale { mass: mu, height: lambda, .. } = self.scale;
        let mut c = SimConfig::default();
        c.contact.stiffness *= mu / lambda;
        c.contact.damping *= mu / lambda.sqrt();
        c.contact.tangential_stiffness *= mu / lambda;
        c.contact.tangential_damping *= mu / lambda.sqrt();
        c
    }

    /// The robot standing at the origin of `terrain` (flat under its feet) with a controller.
    pub fn on(&self, terrain: Terrain, params: ControllerParams, config: SimConfig) -> Result<ClosedLoop, LoopError> {
        let mut q = self.standing.clone();
        q[2] += self.foot_radius - START_PENETRATION * self.scale.height;
        let v = vec![0.0; self.model.nv];
        let mut world = World::new(self.model.clone(), terrain, config)?;
        world.set_state(&q, &v)?;
        let mut cl = ClosedLoop::with_legs(world, &self.legs, params)?;
        cl.fall_height = crate::closed_loop::FALL_HEIGHT * self.scale.height;
        Ok(cl)
    }

    /// [`Self::on`] flat ground with the robot's own parameters and simulator configuration.
    pub fn on_flat_ground(&self) -> Result<ClosedLoop, LoopError> {
        self.on(Terrain::default(), self.controller_params(), self.sim_config())
    }
}

/// Parses a robot file's text (`file` names it in errors).
fn parse(text: &str, file: &str) -> Result<RobotFile, RobotError> {
    let invalid = |key: String, line: usize, (expected, found): (String, String)| RobotError::Invalid {
        file: file.to_string(),
        line,
        key,
        expected,
        found,
    };
    let map = SourceMap::new(text).map_err(|e| {
        let (line, _) = e.span().map(|s| line_col(text, s.start)).unwrap_or((1, 1));
        invalid(String::new(), line, ("valid TOML".into(), e.message().trim().replace('\n', "; ")))
    })?;
    toml::from_str(text).map_err(|e| {
        let (key, line) = match e.span() {
            Some(sp) => (map.path_at(sp.start), map.line_col(sp.start).0),
            None => (String::new(), 1),
        };
        invalid(key, line, split_message(e.message()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_robot_loads_and_hyq_scales_to_the_defaults() {
        for name in shipped_names() {
            let r = Robot::shipped(name).unwrap();
            assert!(r.standing_height() > 0.1, "{name}: {}", r.standing_height());
        }
        let hyq = Robot::shipped("hyq").unwrap();
        assert_eq!(hyq.controller_params(), ControllerParams::default());
        assert_eq!(hyq.sim_config(), SimConfig::default());
        assert_eq!(hyq.command(), Command::default());
        assert_eq!(hyq.standing, dy::hyq::standing(&hyq.model));
    }

    #[test]
    fn a_foot_frame_off_its_sphere_gets_a_frame_at_the_centre() {
        let urdf = SHIPPED[2].2;
        let at = urdf.find("<link name=\"FL_foot\">").unwrap();
        let (head, tail) = urdf.split_at(at);
        let moved =
            tail.replacen("<origin xyz=\"0 0 0\" rpy=\"0 0 0\" />", "<origin xyz=\"0 0 0.01\" rpy=\"0 0 0\" />", 1);
        let r = Robot::build(parse(Robot::shipped_text("a1"), "a1.toml").unwrap(), &format!("{head}{moved}")).unwrap();
        assert_eq!((r.legs[0].foot.as_str(), r.legs[1].foot.as_str()), ("FL_foot_sphere_centre", "FR_foot"));
        let f = &r.model.frames[r.model.frame_id("FL_foot_sphere_centre").unwrap()];
        let sole = r.model.frames[r.model.frame_id("FL_foot").unwrap()].placement.trans;
        assert!((f.placement.trans - sole - nalgebra::Vector3::new(0.0, 0.0, 0.01)).norm() < 1e-15);
        let mut cl = r.on_flat_ground().unwrap();
        assert_eq!(cl.foot_contacts().len(), 4);
        assert!(!cl.run_and_measure(2.0, 3.0).unwrap().fell);
    }

    #[test]
    fn a_bad_key_names_the_key_and_its_line() {
        let text = Robot::shipped_text("a1").replace("foot_radius = 0.02", "foot_radius = \"big\"");
        let e = parse(&text, "a1.toml").unwrap_err().to_string();
        assert!(e.starts_with("a1.toml:5: `foot_radius`: expected"), "{e}");
        let text = Robot::shipped_text("a1").replace("kfe = \"FL_calf_joint\"", "knee = \"FL_calf_joint\"");
        let e = parse(&text, "a1.toml").unwrap_err().to_string();
        assert!(e.contains("legs.lf.knee") || e.contains("knee"), "{e}");
        let e = Robot::shipped("go2").unwrap_err().to_string();
        assert!(e.contains("shipped: hyq, anymal_c, a1, solo12"), "{e}");
    }
}
