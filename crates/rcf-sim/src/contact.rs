//! Contact points of the robot and their observable state.
//!
//! The model's collision shapes become a fixed list of contact points at construction (see
//! [`crate::CollisionOptions`]): spheres first (HyQ's feet are contacts 0–3, in the model's
//! collision order LF, RF, LH, RH), then cylinder samples (shanks), then box samples (trunk).
//! Each point is a sphere of some radius (zero for box samples) fixed on a body; it touches the
//! terrain when its centre is closer to the surface than its radius. The force law is
//! [`crate::ContactParams`]; it is integrated implicitly by [`crate::World::step`].

use crate::config::CollisionOptions;
use nalgebra::Vector3;
use rcf_dynamics::{JointId, Model, Shape};

/// Which kind of collision shape a contact point samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactShape {
    /// A sphere shape of the model (HyQ: a foot).
    Sphere,
    /// One of the spheres along a cylinder or capsule (HyQ: a shank).
    CylinderSample,
    /// A corner, edge or face-centre point of a box (HyQ: the trunk).
    BoxSample,
}

/// A contact point: a sphere fixed on a body (static description, built once).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactPoint {
    /// Name of the link whose collision shape it samples (e.g. `lf_foot`, `trunk`).
    pub link: String,
    /// Joint whose body carries the point.
    pub body: JointId,
    /// Centre of the sphere in the joint frame \[m\].
    pub position: Vector3<f64>,
    /// Radius \[m\] (0 for a box sample).
    pub radius: f64,
    /// What it samples.
    pub shape: ContactShape,
}

/// The state of one contact point after a step, for metrics and plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactState {
    /// The point carried a force during the last step.
    pub touching: bool,
    /// The tangential force sat on the friction cone (sliding).
    pub slipping: bool,
    /// Force of the ground on the robot applied during the last step, world frame \[N\].
    pub force: Vector3<f64>,
    /// Its normal component `f_n ≥ 0` \[N\].
    pub normal_force: f64,
    /// Contact point on the terrain surface, world frame \[m\] (after the step).
    pub point: Vector3<f64>,
    /// Outward terrain normal at the point, world frame (after the step).
    pub normal: Vector3<f64>,
    /// Penetration `δ = radius − distance` \[m\] after the step (negative when apart).
    pub penetration: f64,
    /// Anchor of the tangential spring, world frame \[m\] (equal to `point` when not touching).
    pub anchor: Vector3<f64>,
}

impl Default for ContactState {
    fn default() -> Self {
        Self {
            touching: false,
            slipping: false,
            force: Vector3::zeros(),
            normal_force: 0.0,
            point: Vector3::zeros(),
            normal: Vector3::z(),
            penetration: f64::NEG_INFINITY,
            anchor: Vector3::zeros(),
        }
    }
}

/// What carries over between steps for one contact (part of the snapshot).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ContactMemory {
    /// Touching at the end of the last step.
    pub active: bool,
    /// Slipping at the end of the last step.
    pub slipping: bool,
    /// Tangential stretch of the stick spring, world frame \[m\] (`point − anchor`).
    pub stretch: Vector3<f64>,
    /// Normal force of the last step \[N\] (warm start of the slip force).
    pub normal_force: f64,
}

impl Default for ContactMemory {
    fn default() -> Self {
        Self { active: false, slipping: false, stretch: Vector3::zeros(), normal_force: 0.0 }
    }
}

/// Builds the contact points of `model` (see the module docs for the order).
pub(crate) fn contact_points(model: &Model, opts: &CollisionOptions) -> Vec<ContactPoint> {
    let mut spheres = Vec::new();
    let mut cylinders = Vec::new();
    let mut boxes = Vec::new();
    for c in &model.collisions {
        let Some(body) = c.parent else { continue };
        if let Shape::Sphere { radius } = c.shape {
            if opts.spheres {
                spheres.push(ContactPoint {
                    link: c.link.clone(),
                    body,
                    position: c.placement.trans,
                    radius,
                    shape: ContactShape::Sphere,
                });
            }
        }
    }
    for c in &model.collisions {
        let Some(body) = c.parent else { continue };
        match &c.shape {
            Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } if opts.cylinders => {
                let n = ((length / opts.cylinder_spacing).ceil() as usize).max(1);
                for i in 0..=n {
                    let z = -0.5 * length + length * i as f64 / n as f64;
                    let p = c.placement.act_point(&Vector3::new(0.0, 0.0, z));
                    let inside_sphere = spheres.iter().any(|s| s.body == body && (s.position - p).norm() < s.radius);
                    if !inside_sphere {
                        cylinders.push(ContactPoint {
                            link: c.link.clone(),
                            body,
                            position: p,
                            radius: *radius,
                            shape: ContactShape::CylinderSample,
                        });
                    }
                }
            }
            Shape::Box { size } if opts.boxes => {
                let h = size * 0.5;
                let mut local = Vec::new();
                // Corners.
                for sx in [-1.0, 1.0] {
                    for sy in [-1.0, 1.0] {
                        for sz in [-1.0, 1.0] {
                            local.push(Vector3::new(sx * h.x, sy * h.y, sz * h.z));
                        }
                    }
                }
                // Interior points of the 12 edges, spacing at most `box_spacing`.
                for axis in 0..3 {
                    let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
                    let n = ((size[axis] / opts.box_spacing).ceil() as usize).max(1);
                    for s1 in [-1.0, 1.0] {
                        for s2 in [-1.0, 1.0] {
                            for i in 1..n {
                                let mut p = Vector3::zeros();
                                p[axis] = -h[axis] + size[axis] * i as f64 / n as f64;
                                p[a1] = s1 * h[a1];
                                p[a2] = s2 * h[a2];
                                local.push(p);
                            }
                        }
                    }
                }
                // Face centres.
                for axis in 0..3 {
                    for s in [-1.0, 1.0] {
                        let mut p = Vector3::zeros();
                        p[axis] = s * h[axis];
                        local.push(p);
                    }
                }
                for p in local {
                    boxes.push(ContactPoint {
                        link: c.link.clone(),
                        body,
                        position: c.placement.act_point(&p),
                        radius: 0.0,
                        shape: ContactShape::BoxSample,
                    });
                }
            }
            _ => {}
        }
    }
    spheres.extend(cylinders);
    spheres.extend(boxes);
    spheres
}
