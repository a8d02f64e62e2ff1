//! Terrains: the ground the robot walks on, as a signed-distance query.
//!
//! Every terrain answers one question for a point `p` (world frame): how far is it from the
//! surface, along which outward normal, and which surface point is closest. A contact of a sphere
//! of radius `r` centred at `p` penetrates by `r - distance` when that is positive.
//!
//! For every terrain and every answer, `point == p - distance * normal` and `normal` is a unit
//! vector. [`Terrain::query`] never allocates and never panics; for finite input it never
//! returns NaN.
//!
//! # Terrains
//!
//! * [`Terrain::Flat`]: the plane z = `height`.
//! * [`Terrain::Incline`]: a tilted plane ([`Terrain::incline`], [`Incline::from_normal`]); exact.
//! * [`Terrain::Boxes`]: a flat floor plus axis-aligned boxes ([`Terrain::boxes`],
//!   [`Terrain::rough`]). The solid is the union of the floor half-space z ≤ `base` and the
//!   boxes; see [`BoxField`] for what is exact and where.
//! * [`Terrain::Heightfield`]: a bilinear height map ([`Terrain::heightfield`]); the distance is a
//!   first-order approximation, see [`Heightfield`].
//!
//! # Concave corners
//!
//! A query returns one closest surface point. At a concave corner (the foot of a box's side face,
//! where it meets the floor, or a step against a higher step) a sphere may touch two faces at
//! once; the query then reports the nearer one, and the normal switches from one face to the
//! other on the bisector. This is the exact signed distance of the union; a contact model that
//! needs both contacts must query several points.

use std::fmt::Display;

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

/// Answer of [`Terrain::query`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceQuery {
    /// Signed distance from the point to the surface \[m\]: positive outside (above), negative inside.
    pub distance: f64,
    /// Unit outward normal of the surface at `point` (for a point inside, the direction of least
    /// penetration).
    pub normal: Vector3<f64>,
    /// Closest point on the surface, world frame \[m\].
    pub point: Vector3<f64>,
}

/// Default range \[m\] within which a [`BoxField`] query is exact: `|distance| ≤ 0.1` m.
pub const DEFAULT_EXACT_RANGE: f64 = 0.1;

/// Gaps narrower than this \[m\] between two solids (box/box or box/floor) count as closed, so that
/// boxes which touch up to rounding error form one solid without a fake internal face.
pub const GAP_TOLERANCE: f64 = 1e-9;

/// Largest number of obstacles [`Terrain::rough`] will generate.
pub const MAX_ROUGH_OBSTACLES: usize = 100_000;

/// A bad terrain parameter.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum TerrainError {
    /// A parameter is out of its domain.
    #[error("invalid terrain parameter `{field}`: expected {expected}, found {found}")]
    InvalidParameter {
        /// Name of the parameter (e.g. `heights\[12\]`, `boxes\[3\].min.x`, `height_max`).
        field: String,
        /// What was expected.
        expected: String,
        /// What was found.
        found: String,
    },
}

impl TerrainError {
    /// Name of the offending parameter.
    pub fn field(&self) -> &str {
        match self {
            TerrainError::InvalidParameter { field, .. } => field,
        }
    }
}

fn invalid(field: impl Into<String>, expected: impl Into<String>, found: impl Display) -> TerrainError {
    TerrainError::InvalidParameter { field: field.into(), expected: expected.into(), found: found.to_string() }
}

fn check_finite(field: &str, v: f64) -> Result<(), TerrainError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, "a finite number", v))
    }
}

fn check_positive(field: &str, v: f64) -> Result<(), TerrainError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, "a finite number > 0", v))
    }
}

/// The ground.
#[derive(Debug, Clone, PartialEq)]
pub enum Terrain {
    /// The plane z = `height`.
    Flat {
        /// Height of the plane \[m\].
        height: f64,
    },
    /// A tilted plane.
    Incline(Incline),
    /// A flat floor with axis-aligned boxes standing on it (steps, battens, stones).
    Boxes(BoxField),
    /// A height map with bilinear interpolation.
    Heightfield(Heightfield),
}

impl Default for Terrain {
    fn default() -> Self {
        Terrain::Flat { height: 0.0 }
    }
}

impl Terrain {
    /// An incline through `(0, 0, height)`: the plane z = `height` rotated by
    /// `R = R_y(pitch) · R_x(roll)` \[rad\], i.e. the orientation of a body lying flat on the slope
    /// (REP-103: x forward, z up). Positive `roll` rises along +y; positive `pitch` *descends*
    /// along +x (nose down), so a ramp going up along +x has a negative pitch.
    /// The outward normal is `(cos roll · sin pitch, −sin roll, cos roll · cos pitch)`.
    ///
    /// Errors unless both angles are finite with |angle| < π/2 and `height` is finite.
    pub fn incline(roll: f64, pitch: f64, height: f64) -> Result<Terrain, TerrainError> {
        Incline::new(roll, pitch, height).map(Terrain::Incline)
    }

    /// A flat floor z = `base` plus `boxes` (see [`BoxField::new`]).
    pub fn boxes(base: f64, boxes: Vec<Aabb>) -> Result<Terrain, TerrainError> {
        BoxField::new(base, boxes).map(Terrain::Boxes)
    }

    /// A seeded random field of boxes on a flat floor (see [`RoughConfig`]). The same `seed` and
    /// `config` give the identical terrain on every platform (ChaCha8).
    pub fn rough(seed: u64, config: &RoughConfig) -> Result<Terrain, TerrainError> {
        let boxes = config.generate(seed)?;
        BoxField::new(config.base, boxes).map(Terrain::Boxes)
    }

    /// A height map (see [`Heightfield::new`]).
    pub fn heightfield(
        x0: f64,
        y0: f64,
        cell: f64,
        nx: usize,
        ny: usize,
        heights: Vec<f64>,
    ) -> Result<Terrain, TerrainError> {
        Heightfield::new(x0, y0, cell, nx, ny, heights).map(Terrain::Heightfield)
    }

    /// Signed distance, normal and closest point for a world point `p`. Allocation-free.
    pub fn query(&self, p: &Vector3<f64>) -> SurfaceQuery {
        match self {
            Terrain::Flat { height } => {
                SurfaceQuery { distance: p.z - height, normal: Vector3::z(), point: Vector3::new(p.x, p.y, *height) }
            }
            Terrain::Incline(incline) => incline.query(p),
            Terrain::Boxes(field) => field.query(p),
            Terrain::Heightfield(hf) => hf.query(p),
        }
    }

    /// Height of the top surface below/above `(x, y)` \[m\] (for plots and metrics).
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        match self {
            Terrain::Flat { height } => *height,
            Terrain::Incline(incline) => incline.height_at(x, y),
            Terrain::Boxes(field) => field.height_at(x, y),
            Terrain::Heightfield(hf) => hf.height_at(x, y),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Incline
// ---------------------------------------------------------------------------------------------

/// A plane through `(0, 0, height)` with an upward unit normal. Build with [`Terrain::incline`]
/// or [`Incline::from_normal`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Incline {
    normal: Vector3<f64>,
    height: f64,
}

impl Incline {
    /// See [`Terrain::incline`].
    pub fn new(roll: f64, pitch: f64, height: f64) -> Result<Incline, TerrainError> {
        for (field, a) in [("roll", roll), ("pitch", pitch)] {
            if !(a.is_finite() && a.abs() < std::f64::consts::FRAC_PI_2) {
                return Err(invalid(field, "a finite angle with |angle| < π/2 rad", a));
            }
        }
        check_finite("height", height)?;
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        Incline::from_normal(Vector3::new(cr * sp, -sr, cr * cp), height)
    }

    /// The plane through `(0, 0, height)` with normal `normal` (normalised here). Errors unless
    /// the normal is finite, non-zero and points up (`z > 0`) and `height` is finite.
    pub fn from_normal(normal: Vector3<f64>, height: f64) -> Result<Incline, TerrainError> {
        let norm = normal.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(invalid("normal", "a finite non-zero vector", format!("{:?}", normal.as_slice())));
        }
        let n = normal / norm;
        if n.z <= 0.0 {
            return Err(invalid("normal", "an upward normal (z > 0)", format!("{:?}", normal.as_slice())));
        }
        check_finite("height", height)?;
        Ok(Incline { normal: n, height })
    }

    /// Unit outward normal.
    pub fn normal(&self) -> Vector3<f64> {
        self.normal
    }

    /// Height of the plane at the origin \[m\].
    pub fn height(&self) -> f64 {
        self.height
    }

    /// Exact signed distance to the plane.
    pub fn query(&self, p: &Vector3<f64>) -> SurfaceQuery {
        let n = self.normal;
        let distance = n.x * p.x + n.y * p.y + n.z * (p.z - self.height);
        SurfaceQuery { distance, normal: n, point: p - distance * n }
    }

    /// Height of the plane at `(x, y)` \[m\].
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        self.height - (self.normal.x * x + self.normal.y * y) / self.normal.z
    }
}

// ---------------------------------------------------------------------------------------------
// Boxes
// ---------------------------------------------------------------------------------------------

/// An axis-aligned box, world frame \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: Vector3<f64>,
    /// Upper corner.
    pub max: Vector3<f64>,
}

impl Aabb {
    /// The box with corners `min` and `max` (validated when it is put into a [`BoxField`]).
    pub fn new(min: Vector3<f64>, max: Vector3<f64>) -> Aabb {
        Aabb { min, max }
    }

    /// A box standing on the plane z = `base`: footprint `[x_min, x_max] × \[y_min, y_max\]`, top at
    /// `base + height`.
    pub fn on_floor(x_min: f64, x_max: f64, y_min: f64, y_max: f64, base: f64, height: f64) -> Aabb {
        Aabb { min: Vector3::new(x_min, y_min, base), max: Vector3::new(x_max, y_max, base + height) }
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        self.contains_arr([p.x, p.y, p.z], 0.0)
    }

    fn contains_arr(&self, q: [f64; 3], tol: f64) -> bool {
        (0..3).all(|k| q[k] >= self.min[k] - tol && q[k] <= self.max[k] + tol)
    }

    /// Closest point of the closed box to `p` (`p` itself when inside).
    pub fn closest_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            p.x.max(self.min.x).min(self.max.x),
            p.y.max(self.min.y).min(self.max.y),
            p.z.max(self.min.z).min(self.max.z),
        )
    }

    /// Signed distance of this box alone: outside, the Euclidean distance to the closest point;
    /// inside, minus the depth below the nearest face, with that face's outward normal.
    pub fn query(&self, p: &Vector3<f64>) -> SurfaceQuery {
        let c = self.closest_point(p);
        let diff = p - c;
        let d = diff.norm();
        if d > 0.0 {
            SurfaceQuery { distance: d, normal: diff / d, point: c }
        } else {
            let (depth, normal) = self.nearest_face(p);
            SurfaceQuery { distance: -depth, normal, point: p + depth * normal }
        }
    }

    /// Depth below the nearest face and its outward normal, for a point inside.
    fn nearest_face(&self, p: &Vector3<f64>) -> (f64, Vector3<f64>) {
        let mut best = (f64::INFINITY, Vector3::z());
        for k in [2usize, 0, 1] {
            let lo = p[k] - self.min[k];
            let hi = self.max[k] - p[k];
            if hi < best.0 {
                let mut n = Vector3::zeros();
                n[k] = 1.0;
                best = (hi, n);
            }
            if lo < best.0 {
                let mut n = Vector3::zeros();
                n[k] = -1.0;
                best = (lo, n);
            }
        }
        best
    }

    fn validate(&self, index: usize) -> Result<(), TerrainError> {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            check_finite(&format!("boxes[{index}].min.{axis}"), self.min[k])?;
            check_finite(&format!("boxes[{index}].max.{axis}"), self.max[k])?;
            if self.min[k] >= self.max[k] {
                return Err(invalid(
                    format!("boxes[{index}].max.{axis}"),
                    format!("> min.{axis} = {}", self.min[k]),
                    self.max[k],
                ));
            }
        }
        Ok(())
    }
}

/// Which boxes a query looks at.
#[derive(Debug, Clone, Copy)]
enum Candidates {
    /// None at all.
    Empty,
    /// Every box (the brute-force reference).
    All,
    /// The grid cells `i0..=i1` × `j0..=j1`.
    Cells { i0: usize, i1: usize, j0: usize, j1: usize },
}

/// Uniform 2-D grid over x-y listing, per cell, the boxes whose footprint overlaps it
/// (compressed rows: cell `c` holds `items[start\[c\]..start\[c + 1\]]`).
#[derive(Debug, Clone, PartialEq)]
struct BoxGrid {
    x0: f64,
    y0: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

/// Most cells per axis of a [`BoxGrid`].
const MAX_CELLS_PER_AXIS: usize = 1024;
/// Most cell entries of a [`BoxGrid`] (the cell size grows until the grid fits).
const MAX_GRID_ITEMS: usize = 1 << 22;

impl BoxGrid {
    fn build(boxes: &[Aabb], cell_hint: f64) -> BoxGrid {
        if boxes.is_empty() {
            return BoxGrid { x0: 0.0, y0: 0.0, cell: 1.0, nx: 0, ny: 0, start: vec![0], items: Vec::new() };
        }
        let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        for b in boxes {
            x0 = x0.min(b.min.x);
            y0 = y0.min(b.min.y);
            x1 = x1.max(b.max.x);
            y1 = y1.max(b.max.y);
        }
        let per_axis = MAX_CELLS_PER_AXIS as f64;
        let mut cell = cell_hint.max((x1 - x0) / per_axis).max((y1 - y0) / per_axis);
        if !(cell.is_finite() && cell > 0.0) {
            cell = ((x1 - x0).max(y1 - y0) / per_axis).max(1e-3);
        }
        loop {
            let mut g = BoxGrid { x0, y0, cell, nx: 0, ny: 0, start: Vec::new(), items: Vec::new() };
            g.nx = (((x1 - x0) / cell).floor() as usize + 1).clamp(1, MAX_CELLS_PER_AXIS);
            g.ny = (((y1 - y0) / cell).floor() as usize + 1).clamp(1, MAX_CELLS_PER_AXIS);
            let total: usize = boxes
                .iter()
                .map(|b| {
                    let (i0, i1) = g.span_x(b.min.x, b.max.x).unwrap_or((0, 0));
                    let (j0, j1) = g.span_y(b.min.y, b.max.y).unwrap_or((0, 0));
                    (i1 - i0 + 1) * (j1 - j0 + 1)
                })
                .sum();
            if total > MAX_GRID_ITEMS && g.nx * g.ny > 1 {
                cell *= 2.0;
                continue;
            }
            let mut count = vec![0u32; g.nx * g.ny + 1];
            let mut spans = Vec::with_capacity(boxes.len());
            for b in boxes {
                let sx = g.span_x(b.min.x, b.max.x).unwrap_or((0, 0));
                let sy = g.span_y(b.min.y, b.max.y).unwrap_or((0, 0));
                spans.push((sx, sy));
                for j in sy.0..=sy.1 {
                    for i in sx.0..=sx.1 {
                        count[j * g.nx + i + 1] += 1;
                    }
                }
            }
            for c in 1..count.len() {
                count[c] += count[c - 1];
            }
            let mut fill = count.clone();
            let mut items = vec![0u32; total];
            for (k, &((i0, i1), (j0, j1))) in spans.iter().enumerate() {
                for j in j0..=j1 {
                    for i in i0..=i1 {
                        let c = j * g.nx + i;
                        items[fill[c] as usize] = k as u32;
                        fill[c] += 1;
                    }
                }
            }
            g.start = count;
            g.items = items;
            return g;
        }
    }

    /// Cell index of coordinate `v`, clamped to `-1..=n` (NaN gives 0).
    fn index(v: f64, origin: f64, cell: f64, n: usize) -> isize {
        ((v - origin) / cell).floor().max(-1.0).min(n as f64) as isize
    }

    fn span(lo: f64, hi: f64, origin: f64, cell: f64, n: usize) -> Option<(usize, usize)> {
        let i0 = BoxGrid::index(lo, origin, cell, n);
        let i1 = BoxGrid::index(hi, origin, cell, n);
        let last = n as isize - 1;
        if n == 0 || i1 < 0 || i0 > last || i0 > i1 {
            return None;
        }
        Some((i0.max(0) as usize, i1.min(last) as usize))
    }

    fn span_x(&self, lo: f64, hi: f64) -> Option<(usize, usize)> {
        BoxGrid::span(lo, hi, self.x0, self.cell, self.nx)
    }

    fn span_y(&self, lo: f64, hi: f64) -> Option<(usize, usize)> {
        BoxGrid::span(lo, hi, self.y0, self.cell, self.ny)
    }

    /// The cells overlapping the square of half-width `r` around `(x, y)`.
    fn candidates(&self, x: f64, y: f64, r: f64) -> Candidates {
        match (self.span_x(x - r, x + r), self.span_y(y - r, y + r)) {
            (Some((i0, i1)), Some((j0, j1))) => Candidates::Cells { i0, i1, j0, j1 },
            _ => Candidates::Empty,
        }
    }
}

/// An open axis-aligned region `lo < x < hi` (bounds may be infinite): the complement of the
/// solid restricted to one choice of face per box.
#[derive(Debug, Clone, Copy)]
struct Region {
    lo: [f64; 3],
    hi: [f64; 3],
}

impl Region {
    /// Outside the floor: z > `base`.
    fn above(base: f64) -> Region {
        Region { lo: [f64::NEG_INFINITY, f64::NEG_INFINITY, base], hi: [f64::INFINITY; 3] }
    }

    /// Intersection with the open half-space outside face `face` of `b` (`2k`: the −axis-k face,
    /// `2k + 1`: the +axis-k face).
    fn outside_face(&self, b: &Aabb, face: usize) -> Region {
        let mut r = *self;
        let k = face / 2;
        if face % 2 == 0 {
            r.hi[k] = r.hi[k].min(b.min[k]);
        } else {
            r.lo[k] = r.lo[k].max(b.max[k]);
        }
        r
    }

    /// Empty, or thinner than [`GAP_TOLERANCE`] along some axis.
    fn is_empty(&self) -> bool {
        (0..3).any(|k| self.hi[k] - self.lo[k] <= GAP_TOLERANCE)
    }

    /// Closest point of the closure to `p`.
    fn clamp(&self, p: [f64; 3]) -> [f64; 3] {
        let mut q = p;
        for k in 0..3 {
            if q[k] < self.lo[k] {
                q[k] = self.lo[k];
            } else if q[k] > self.hi[k] {
                q[k] = self.hi[k];
            }
        }
        q
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Longest chain of nested box choices the inside search follows.
const MAX_SEARCH_DEPTH: usize = 24;
/// Capacity of the stack buffer of boxes near the query point.
const NEAR_CAPACITY: usize = 48;
/// Node budget of a grid query's inside search (bounds the worst-case time).
const GRID_NODE_BUDGET: usize = 4096;
/// Node budget of the brute-force reference.
const EXHAUSTIVE_NODE_BUDGET: usize = 1 << 22;

/// Branch-and-bound search for the point of the complement of the solid nearest to `p`.
///
/// The complement is `{z > base} ∩ ⋂_i ⋃_faces (outside face of box i)`, a union of open
/// axis-aligned regions, one per choice of face for every box. Starting from `{z > base}`, the
/// search takes the point `q` of the current region nearest to `p`; if no box not yet chosen
/// contains `q`, then `q` is on the closure of the complement and is optimal for this branch;
/// otherwise it branches over the six faces of one box containing `q`.
struct Search<'a> {
    field: &'a BoxField,
    cand: Candidates,
    /// The distinct boxes within the search range of `p`, when they fit in the buffer (then they
    /// replace `cand`).
    near: Option<&'a [u32]>,
    p: [f64; 3],
    best: f64,
    best_q: [f64; 3],
    best_region: Region,
    found: bool,
    nodes: usize,
    budget: usize,
    path: [usize; MAX_SEARCH_DEPTH],
    depth: usize,
}

impl Search<'_> {
    fn explore(&mut self, region: Region) {
        self.nodes += 1;
        if self.nodes > self.budget {
            return;
        }
        let q = region.clamp(self.p);
        let d = dist(self.p, q);
        if d.is_nan() || d >= self.best {
            return;
        }
        let field = self.field;
        let path = &self.path[..self.depth];
        let test = |i: usize, b: &Aabb| b.contains_arr(q, GAP_TOLERANCE) && !path.contains(&i);
        let hit = match self.near {
            Some(near) => near.iter().map(|&k| k as usize).find(|&k| field.boxes.get(k).is_some_and(|b| test(k, b))),
            None => field.visit(self.cand, test),
        };
        let Some(j) = hit else {
            self.best = d;
            self.best_q = q;
            self.best_region = region;
            self.found = true;
            return;
        };
        if self.depth == MAX_SEARCH_DEPTH {
            return;
        }
        let b = field.boxes[j];
        let mut kids = [(0.0f64, region); 6];
        let mut n = 0;
        for face in 0..6 {
            let child = region.outside_face(&b, face);
            if child.is_empty() {
                continue;
            }
            let dk = dist(self.p, child.clamp(self.p));
            if dk < self.best {
                kids[n] = (dk, child);
                n += 1;
            }
        }
        kids[..n].sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        self.path[self.depth] = j;
        self.depth += 1;
        for &(dk, child) in &kids[..n] {
            if dk < self.best {
                self.explore(child);
            }
        }
        self.depth -= 1;
    }
}

/// A flat floor z = `base` plus axis-aligned boxes: the solid is the union of the half-space
/// z ≤ `base` and the (closed) boxes. Boxes normally stand on the floor (`min.z = base`), but
/// floating, sunk, touching and overlapping boxes are all handled.
///
/// # The query
///
/// * Outside the solid: the exact Euclidean distance to the nearest box or floor point `c`, with
///   normal `(p − c)/|p − c|` (so the normal blends around convex edges and corners).
/// * Inside: minus the exact distance to the nearest point of the complement of the *union*
///   (a branch-and-bound over box faces, see the source), with the normal pointing from `p` to
///   that point. Deep inside a single box this is the nearest face and its outward normal; faces
///   covered by the floor or by another box (the bottom face of a box standing on the floor, the
///   shared face of two touching boxes) are never reported, and below the foot of a box the
///   normal points to the concave edge. Gaps narrower than [`GAP_TOLERANCE`] count as closed.
/// * On the surface: distance 0 and the face normal.
///
/// # Acceleration and exactness range
///
/// At construction the boxes are binned in a uniform x-y grid (cell ≈ 2 × exact range), and a
/// query only tests the boxes in the cells overlapping the square of half-width `exact_range`
/// (default [`DEFAULT_EXACT_RANGE`] = 0.1 m) around `p`. Therefore the answer is exact whenever
/// the true `|distance| < exact_range`; farther away the query returns a distance with
/// `|distance| ≥ exact_range` (outside: the distance to the nearest box tested or the floor;
/// inside: `−max(exact_range, depth below the nearest face of the deepest containing solid)`)
/// and a unit normal. [`BoxField::query_exhaustive`] tests all boxes (for checking).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxField {
    base: f64,
    boxes: Vec<Aabb>,
    range: f64,
    grid: BoxGrid,
}

impl BoxField {
    /// A field with the default exact range ([`DEFAULT_EXACT_RANGE`]). Errors if `base` or a box
    /// coordinate is not finite, or a box has `min ≥ max` on some axis.
    pub fn new(base: f64, boxes: Vec<Aabb>) -> Result<BoxField, TerrainError> {
        BoxField::with_exact_range(base, boxes, DEFAULT_EXACT_RANGE)
    }

    /// A field whose query is exact for `|distance| < exact_range` \[m\] (`exact_range > 0`,
    /// finite). Larger ranges make queries slower.
    pub fn with_exact_range(base: f64, boxes: Vec<Aabb>, exact_range: f64) -> Result<BoxField, TerrainError> {
        check_finite("base", base)?;
        check_positive("exact_range", exact_range)?;
        if boxes.len() > u32::MAX as usize {
            return Err(invalid("boxes.len()", format!("at most {}", u32::MAX), boxes.len()));
        }
        for (i, b) in boxes.iter().enumerate() {
            b.validate(i)?;
        }
        let grid = BoxGrid::build(&boxes, 2.0 * exact_range);
        Ok(BoxField { base, boxes, range: exact_range, grid })
    }

    /// Height of the floor \[m\].
    pub fn base(&self) -> f64 {
        self.base
    }

    /// The boxes.
    pub fn boxes(&self) -> &[Aabb] {
        &self.boxes
    }

    /// Range \[m\] within which [`BoxField::query`] is exact.
    pub fn exact_range(&self) -> f64 {
        self.range
    }

    /// Grid-accelerated signed distance (see the type docs). Allocation-free.
    pub fn query(&self, p: &Vector3<f64>) -> SurfaceQuery {
        let cand = self.grid.candidates(p.x, p.y, self.range + GAP_TOLERANCE);
        self.query_with(p, cand, self.range, GRID_NODE_BUDGET)
    }

    /// The same query testing every box, exact at any distance (slow; a reference for tests).
    pub fn query_exhaustive(&self, p: &Vector3<f64>) -> SurfaceQuery {
        self.query_with(p, Candidates::All, f64::INFINITY, EXHAUSTIVE_NODE_BUDGET)
    }

    /// Whether `p` lies in the solid (floor half-space or a closed box).
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        p.z <= self.base || self.boxes.iter().any(|b| b.contains(p))
    }

    /// Highest solid top at `(x, y)`: the floor or the highest box whose closed footprint holds
    /// `(x, y)` \[m\].
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        let mut h = self.base;
        let cand = self.grid.candidates(x, y, 0.0);
        self.visit(cand, |_, b| {
            if x >= b.min.x && x <= b.max.x && y >= b.min.y && y <= b.max.y {
                h = h.max(b.max.z);
            }
            false
        });
        h
    }

    /// Calls `f(index, box)` for the candidate boxes (a box may come several times) until it
    /// returns true; returns that index.
    fn visit(&self, cand: Candidates, mut f: impl FnMut(usize, &Aabb) -> bool) -> Option<usize> {
        match cand {
            Candidates::Empty => None,
            Candidates::All => self.boxes.iter().enumerate().find(|(i, b)| f(*i, b)).map(|(i, _)| i),
            Candidates::Cells { i0, i1, j0, j1 } => {
                let g = &self.grid;
                for j in j0..=j1 {
                    let row = j * g.nx;
                    let (Some(&a), Some(&b)) = (g.start.get(row + i0), g.start.get(row + i1 + 1)) else {
                        continue;
                    };
                    for &k in g.items.get(a as usize..b as usize).unwrap_or(&[]) {
                        let k = k as usize;
                        if let Some(bx) = self.boxes.get(k) {
                            if f(k, bx) {
                                return Some(k);
                            }
                        }
                    }
                }
                None
            }
        }
    }

    fn query_with(&self, p: &Vector3<f64>, cand: Candidates, range: f64, budget: usize) -> SurfaceQuery {
        let base = self.base;
        // Outside pass: nearest solid, or detect that p is inside (or on) one.
        // Boxes within the search range also go into `near` (deduplicated) for the inside search.
        let mut inside = p.z.is_nan() || p.z <= base;
        let mut best_d2 = if inside { f64::INFINITY } else { (p.z - base).powi(2) };
        let mut best_c = Vector3::new(p.x, p.y, base);
        let near_r2 = (range + 2.0 * GAP_TOLERANCE).powi(2);
        let mut near = [0u32; NEAR_CAPACITY];
        let mut n_near = 0usize;
        let mut overflow = false;
        self.visit(cand, |k, b| {
            let c = b.closest_point(p);
            let d2 = (p - c).norm_squared();
            if d2 < best_d2 {
                best_d2 = d2;
                best_c = c;
            }
            if d2 == 0.0 {
                inside = true;
            }
            if d2 < near_r2 && !overflow && !near[..n_near].contains(&(k as u32)) {
                if n_near < NEAR_CAPACITY {
                    near[n_near] = k as u32;
                    n_near += 1;
                } else {
                    overflow = true;
                }
            }
            false
        });
        if !inside {
            let d = best_d2.sqrt();
            let diff = p - best_c;
            let normal = if d > 0.0 && diff.iter().all(|v| v.is_finite()) { diff / d } else { Vector3::z() };
            return SurfaceQuery { distance: d, normal, point: best_c };
        }

        // Inside (or on the surface): nearest point of the complement of the union.
        let pa = [p.x, p.y, p.z];
        let mut s = Search {
            field: self,
            cand,
            near: if overflow { None } else { Some(&near[..n_near]) },
            p: pa,
            best: range,
            best_q: pa,
            best_region: Region::above(base),
            found: false,
            nodes: 0,
            budget,
            path: [0; MAX_SEARCH_DEPTH],
            depth: 0,
        };
        s.explore(Region::above(base));
        if s.found {
            let q = Vector3::new(s.best_q[0], s.best_q[1], s.best_q[2]);
            let depth = s.best;
            let diff = q - p;
            let normal = if depth > 1e-12 {
                diff / depth
            } else {
                // On the surface: the face of the region that p lies on.
                let r = s.best_region;
                let mut n = Vector3::z();
                for k in [2usize, 0, 1] {
                    if pa[k] <= r.lo[k] {
                        n = Vector3::zeros();
                        n[k] = 1.0;
                        break;
                    }
                    if pa[k] >= r.hi[k] {
                        n = Vector3::zeros();
                        n[k] = -1.0;
                        break;
                    }
                }
                n
            };
            return SurfaceQuery { distance: -depth, normal, point: q };
        }

        // Deeper than the exact range: the deepest single solid, at least `range` deep.
        let mut deepest = if p.z <= base { (base - p.z, Vector3::z()) } else { (f64::NEG_INFINITY, Vector3::z()) };
        self.visit(cand, |_, b| {
            if b.contains(p) {
                let (d, n) = b.nearest_face(p);
                if d > deepest.0 {
                    deepest = (d, n);
                }
            }
            false
        });
        let depth = if range.is_finite() { deepest.0.max(range) } else { deepest.0.max(0.0) };
        let normal = deepest.1;
        SurfaceQuery { distance: -depth, normal, point: p + depth * normal }
    }
}

// ---------------------------------------------------------------------------------------------
// Rough terrain
// ---------------------------------------------------------------------------------------------

/// Parameters of [`Terrain::rough`]: a floor with random boxes standing on it (the paper's rough
/// terrain of battens, foam blocks and stones up to 10 cm). All lengths in metres.
///
/// Each obstacle independently draws its footprint side lengths along x and along y uniformly in
/// `[width_min, width_max]` (so both square blocks and long thin battens occur), its height
/// uniformly in `[height_min, height_max]`, and its position uniformly such that the footprint
/// lies inside `[x_min, x_max] × \[y_min, y_max\]`. It stands on the floor: z from `base` to
/// `base + height`. Obstacles may overlap.
#[derive(Debug, Clone, PartialEq)]
pub struct RoughConfig {
    /// Start of the obstacle region along x \[m\] (default 0.5).
    pub x_min: f64,
    /// End of the obstacle region along x \[m\] (default 6.0).
    pub x_max: f64,
    /// Start of the obstacle region along y \[m\] (default −1.5).
    pub y_min: f64,
    /// End of the obstacle region along y \[m\] (default 1.5).
    pub y_max: f64,
    /// Height of the floor \[m\] (default 0).
    pub base: f64,
    /// Smallest footprint side \[m\] (default 0.05).
    pub width_min: f64,
    /// Largest footprint side \[m\] (default 0.40).
    pub width_max: f64,
    /// Smallest obstacle height above the floor \[m\] (default 0.02).
    pub height_min: f64,
    /// Largest obstacle height above the floor \[m\] (default 0.10).
    pub height_max: f64,
    /// Density: expected total footprint area of the obstacles divided by the region's area
    /// (default 0.3). Since obstacles may overlap, the covered fraction is about
    /// `1 − exp(−coverage)`. The number of obstacles is [`RoughConfig::obstacle_count`].
    pub coverage: f64,
}

impl Default for RoughConfig {
    fn default() -> Self {
        RoughConfig {
            x_min: 0.5,
            x_max: 6.0,
            y_min: -1.5,
            y_max: 1.5,
            base: 0.0,
            width_min: 0.05,
            width_max: 0.40,
            height_min: 0.02,
            height_max: 0.10,
            coverage: 0.3,
        }
    }
}

impl RoughConfig {
    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), TerrainError> {
        for (name, v) in [("x_min", self.x_min), ("x_max", self.x_max), ("y_min", self.y_min), ("y_max", self.y_max)] {
            check_finite(name, v)?;
        }
        check_finite("base", self.base)?;
        check_positive("width_min", self.width_min)?;
        check_positive("width_max", self.width_max)?;
        if self.width_min > self.width_max {
            return Err(invalid("width_max", format!("≥ width_min = {}", self.width_min), self.width_max));
        }
        check_positive("height_min", self.height_min)?;
        check_positive("height_max", self.height_max)?;
        if self.height_min > self.height_max {
            return Err(invalid("height_max", format!("≥ height_min = {}", self.height_min), self.height_max));
        }
        if self.x_max - self.x_min < self.width_max {
            return Err(invalid("x_max", format!("≥ x_min + width_max = {}", self.x_min + self.width_max), self.x_max));
        }
        if self.y_max - self.y_min < self.width_max {
            return Err(invalid("y_max", format!("≥ y_min + width_max = {}", self.y_min + self.width_max), self.y_max));
        }
        if !self.coverage.is_finite() || self.coverage < 0.0 {
            return Err(invalid("coverage", "a finite number ≥ 0", self.coverage));
        }
        let n = self.count_unchecked();
        if n > MAX_ROUGH_OBSTACLES as f64 {
            return Err(invalid(
                "coverage",
                format!("at most {MAX_ROUGH_OBSTACLES} obstacles"),
                format!("{} ({n:.0} obstacles)", self.coverage),
            ));
        }
        Ok(())
    }

    fn count_unchecked(&self) -> f64 {
        let mean_w = 0.5 * (self.width_min + self.width_max);
        let area = (self.x_max - self.x_min) * (self.y_max - self.y_min);
        (self.coverage * area / (mean_w * mean_w)).round()
    }

    /// Number of obstacles: `round(coverage · region area / mean footprint area)`, where the mean
    /// footprint area is `((width_min + width_max)/2)²`.
    pub fn obstacle_count(&self) -> Result<usize, TerrainError> {
        self.validate()?;
        Ok(self.count_unchecked() as usize)
    }

    /// The boxes for `seed`.
    fn generate(&self, seed: u64) -> Result<Vec<Aabb>, TerrainError> {
        let n = self.obstacle_count()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut u = move |a: f64, b: f64| (a + (b - a) * rng.gen::<f64>()).max(a).min(b);
        let mut boxes = Vec::with_capacity(n);
        for _ in 0..n {
            let wx = u(self.width_min, self.width_max);
            let wy = u(self.width_min, self.width_max);
            let h = u(self.height_min, self.height_max);
            let x = u(self.x_min, self.x_max - wx);
            let y = u(self.y_min, self.y_max - wy);
            boxes.push(Aabb::on_floor(x, x + wx, y, y + wy, self.base, h));
        }
        Ok(boxes)
    }
}

// ---------------------------------------------------------------------------------------------
// Heightfield
// ---------------------------------------------------------------------------------------------

/// A height map: samples `heights\[j * nx + i\]` at `(x0 + i·cell, y0 + j·cell)` for
/// `i < nx`, `j < ny` (x varies fastest), bilinear in between; outside the grid the height of the
/// nearest edge point (clamped coordinates, so the surface is flat in the clamped direction).
///
/// # Distance approximation
///
/// With `h = h(x, y)` and `n = normalise(−∂h/∂x, −∂h/∂y, 1)` at the point's own `(x, y)`, the
/// query returns `distance = (p.z − h)·n_z`, `normal = n`, `point = p − distance·n`: the distance
/// to the tangent plane at `(x, y, h)`. This is exact for a planar heightfield and a first-order
/// approximation otherwise (it ignores curvature and the kinks between cells); `point` need not
/// lie exactly on the surface. The normal jumps across cell edges where the slope changes.
#[derive(Debug, Clone, PartialEq)]
pub struct Heightfield {
    x0: f64,
    y0: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    heights: Vec<f64>,
}

impl Heightfield {
    /// Validates `x0`, `y0` finite, `cell > 0` finite, `nx ≥ 2`, `ny ≥ 2`,
    /// `heights.len() == nx·ny` and all heights finite.
    pub fn new(x0: f64, y0: f64, cell: f64, nx: usize, ny: usize, heights: Vec<f64>) -> Result<Self, TerrainError> {
        check_finite("x0", x0)?;
        check_finite("y0", y0)?;
        check_positive("cell", cell)?;
        if nx < 2 {
            return Err(invalid("nx", "at least 2 samples", nx));
        }
        if ny < 2 {
            return Err(invalid("ny", "at least 2 samples", ny));
        }
        match nx.checked_mul(ny) {
            Some(n) if n == heights.len() => {}
            Some(n) => return Err(invalid("heights.len()", format!("nx·ny = {nx}·{ny} = {n}"), heights.len())),
            None => return Err(invalid("nx·ny", "a representable sample count", format!("{nx}·{ny}"))),
        }
        if let Some((i, h)) = heights.iter().enumerate().find(|(_, h)| !h.is_finite()) {
            return Err(invalid(format!("heights[{i}]"), "a finite number", h));
        }
        Ok(Heightfield { x0, y0, cell, nx, ny, heights })
    }

    /// Origin x of the grid (sample `i = 0`) \[m\].
    pub fn x0(&self) -> f64 {
        self.x0
    }

    /// Origin y of the grid (sample `j = 0`) \[m\].
    pub fn y0(&self) -> f64 {
        self.y0
    }

    /// Sample spacing \[m\].
    pub fn cell(&self) -> f64 {
        self.cell
    }

    /// Samples along x.
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Samples along y.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// The samples, `heights\[j * nx + i\]`.
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }

    /// Interpolated height and gradient `(h, ∂h/∂x, ∂h/∂y)` at `(x, y)`.
    pub fn sample(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let (i, u, gx) = Heightfield::locate(x, self.x0, self.cell, self.nx);
        let (j, v, gy) = Heightfield::locate(y, self.y0, self.cell, self.ny);
        let at = |i: usize, j: usize| self.heights[j * self.nx + i];
        let (h00, h10, h01, h11) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
        let h = h00 * (1.0 - u) * (1.0 - v) + h10 * u * (1.0 - v) + h01 * (1.0 - u) * v + h11 * u * v;
        let dx = if gx { ((h10 - h00) * (1.0 - v) + (h11 - h01) * v) / self.cell } else { 0.0 };
        let dy = if gy { ((h01 - h00) * (1.0 - u) + (h11 - h10) * u) / self.cell } else { 0.0 };
        (h, dx, dy)
    }

    /// Cell index, local coordinate in \[0, 1\], and whether the coordinate is inside the grid.
    fn locate(v: f64, origin: f64, cell: f64, n: usize) -> (usize, f64, bool) {
        let last = (n - 1) as f64;
        let f = (v - origin) / cell;
        let (f, inside) = if f < 0.0 {
            (0.0, false)
        } else if f > last {
            (last, false)
        } else if f.is_nan() {
            return (0, f, true);
        } else {
            (f, true)
        };
        let i = (f.floor() as usize).min(n - 2);
        (i, f - i as f64, inside)
    }

    /// Interpolated height at `(x, y)` \[m\].
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        self.sample(x, y).0
    }

    /// Approximate signed distance (see the type docs).
    pub fn query(&self, p: &Vector3<f64>) -> SurfaceQuery {
        let (h, dx, dy) = self.sample(p.x, p.y);
        let mut normal = Vector3::new(-dx, -dy, 1.0);
        let norm = normal.norm();
        if norm.is_finite() {
            normal /= norm;
        } else {
            normal = Vector3::z();
        }
        let distance = (p.z - h) * normal.z;
        SurfaceQuery { distance, normal, point: p - distance * normal }
    }
}
