//! The static part of the view: the robot's bodies and their shapes, and the terrain.

use rcf_dynamics::{JointType, Model, Shape};
use rcf_sim::Terrain;
use serde::Serialize;

/// One drawable primitive fixed on a body, in the body's (joint's) coordinates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShapeView {
    /// Index into [`Scene::bodies`].
    pub body: usize,
    /// `box`, `cylinder` (along z), `sphere` or `capsule` (along z).
    pub kind: &'static str,
    /// Box: side lengths; cylinder/capsule: `[radius, length, 0]`; sphere: `[radius, 0, 0]` \[m\].
    pub size: [f64; 3],
    /// Position in the body frame \[m\].
    pub pos: [f64; 3],
    /// Orientation in the body frame, quaternion `[x, y, z, w]`.
    pub quat: [f64; 4],
}

/// A segment from a body's origin to a child joint's origin, drawn as a thin cylinder.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoneView {
    /// Index into [`Scene::bodies`] of the parent body.
    pub body: usize,
    /// The child joint's origin in the parent body's frame \[m\].
    pub to: [f64; 3],
}

/// A foot: a point on a body where the contact force is drawn.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FootView {
    /// Frame name (e.g. `lf_foot`).
    pub name: String,
    /// Index into [`Scene::bodies`].
    pub body: usize,
    /// Position in the body frame \[m\].
    pub pos: [f64; 3],
}

/// The terrain as the page draws it.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum TerrainView {
    /// The plane z = `height`.
    Flat {
        /// \[m\]
        height: f64,
    },
    /// A tilted plane through `(0, 0, height)` with unit `normal`.
    Incline {
        /// Unit normal.
        normal: [f64; 3],
        /// Height at the origin \[m\].
        height: f64,
    },
    /// A floor at `base` with axis-aligned boxes `[min, max]` (boxes and rough fields).
    Boxes {
        /// Floor height \[m\].
        base: f64,
        /// `[[x, y, z] min, [x, y, z] max]` per box \[m\].
        boxes: Vec<[[f64; 3]; 2]>,
    },
    /// A height map: `nx × ny` samples, x fastest, spaced `cell` from `(x0, y0)`.
    Heightfield {
        /// First sample's x \[m\].
        x0: f64,
        /// First sample's y \[m\].
        y0: f64,
        /// Sample spacing \[m\].
        cell: f64,
        /// Samples along x.
        nx: usize,
        /// Samples along y.
        ny: usize,
        /// Heights \[m\], `heights[ix + nx * iy]`.
        heights: Vec<f64>,
    },
}

impl TerrainView {
    /// The view of `terrain`.
    pub fn of(terrain: &Terrain) -> Self {
        match terrain {
            Terrain::Flat { height } => TerrainView::Flat { height: *height },
            Terrain::Incline(i) => TerrainView::Incline { normal: i.normal().into(), height: i.height() },
            Terrain::Boxes(b) => TerrainView::Boxes {
                base: b.base(),
                boxes: b.boxes().iter().map(|a| [a.min.into(), a.max.into()]).collect(),
            },
            Terrain::Heightfield(h) => TerrainView::Heightfield {
                x0: h.x0(),
                y0: h.y0(),
                cell: h.cell(),
                nx: h.nx(),
                ny: h.ny(),
                heights: h.heights().to_vec(),
            },
        }
    }
}

/// What does not change during a run: serialised once into the page.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scene {
    /// Run or robot name (the page's title).
    pub name: String,
    /// Body names; body `i` is the model's joint `i` (its world pose is in every frame).
    pub bodies: Vec<String>,
    /// The trunk's body: the floating base (the first body if there is none).
    pub base: usize,
    /// Collision primitives (meshes are skipped).
    pub shapes: Vec<ShapeView>,
    /// Joint-to-joint segments, except from the floating base (the trunk's box covers those).
    pub bones: Vec<BoneView>,
    /// The feet, in the controller's leg order.
    pub feet: Vec<FootView>,
    /// The ground.
    pub terrain: TerrainView,
    /// The frame layout (offsets of each quantity in a sample).
    pub layout: super::FrameLayout,
    /// The controller status names, indexed by a sample's status number.
    pub statuses: [&'static str; 6],
}

impl Scene {
    /// The scene of `model` (a quadruped with feet `feet`) on `terrain`. Unknown foot frames are
    /// left out of [`Scene::feet`].
    pub fn new(name: &str, model: &Model, feet: &[&str], terrain: &Terrain) -> Self {
        let bodies: Vec<String> = model.joints.iter().map(|j| j.name.clone()).collect();
        Scene {
            name: name.to_string(),
            base: model.joints.iter().position(|j| matches!(j.jtype, JointType::FreeFlyer)).unwrap_or(0),
            bodies,
            shapes: shapes(model),
            bones: bones(model),
            feet: foot_views(model, feet),
            terrain: TerrainView::of(terrain),
            layout: super::FrameLayout::new(model.njoints(), feet.len()),
            statuses: super::frame::status_names(),
        }
    }

    /// The scene as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a scene has only finite numbers and strings")
    }
}

/// The model's collision primitives attached to a body (world-fixed ones and meshes skipped).
fn shapes(model: &Model) -> Vec<ShapeView> {
    model
        .collisions
        .iter()
        .filter_map(|c| {
            let body = c.parent?;
            let (kind, size) = match c.shape {
                Shape::Sphere { radius } => ("sphere", [radius, 0.0, 0.0]),
                Shape::Box { size } => ("box", size.into()),
                Shape::Cylinder { radius, length } => ("cylinder", [radius, length, 0.0]),
                Shape::Capsule { radius, length } => ("capsule", [radius, length, 0.0]),
                Shape::Mesh { .. } => return None,
            };
            let q = c.placement.quaternion();
            Some(ShapeView { body, kind, size, pos: c.placement.trans.into(), quat: [q.i, q.j, q.k, q.w] })
        })
        .collect()
}

/// One segment per joint whose parent is not the floating base (nor the world).
fn bones(model: &Model) -> Vec<BoneView> {
    let floating = |p: usize| matches!(model.joints[p].jtype, JointType::FreeFlyer);
    model
        .joints
        .iter()
        .filter_map(|j| {
            let p = j.parent?;
            (!floating(p)).then(|| BoneView { body: p, to: j.placement.trans.into() })
        })
        .collect()
}

/// The foot frames that exist on the model.
fn foot_views(model: &Model, feet: &[&str]) -> Vec<FootView> {
    feet.iter()
        .filter_map(|&name| {
            let f = &model.frames[model.frame_id(name).ok()?];
            Some(FootView { name: name.to_string(), body: f.parent?, pos: f.placement.trans.into() })
        })
        .collect()
}
