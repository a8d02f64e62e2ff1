//! The terrain suite (`rcf terrain-suite`): HyQ walks blind (no terrain map) with Fig. 8's gait
//! and one parameter set for every terrain — the defaults with the ground plane estimated from
//! the stance feet switched on ([`rcf_control::ground_plane`]) — over rough fields, single steps, inclines, stairs and a random
//! heightfield, with the adaptive and with the fixed step depth, over seeded variants of each
//! terrain; per cell the success rate, the distance in the walk time, the mean speed, the peak
//! foot force, and how often a swing foot struck an obstacle's side or a shank or the trunk
//! touched the ground (the ways a fixed step depth gets stuck).
//!
//! A run succeeds when the trunk origin passes [`GOAL_X`] within the walk time without falling
//! ([`crate::closed_loop::is_down`], with the trunk's clearance over the ground under it).

use crate::closed_loop::{hyq_on, is_down, FALL_HEIGHT};
use crate::reproduce::terrain::rough_walk_command;
use anyhow::{Context, Result};
use rayon::prelude::*;
use rcf_control::controller::ControllerParams;
use rcf_control::output_filter::StepDepthMode;
use rcf_sim::terrain::{Aabb, RoughConfig};
use rcf_sim::{SimConfig, Terrain};

/// The trunk origin's x that counts as crossing a terrain \[m\].
pub const GOAL_X: f64 = 4.0;

/// Where a terrain's feature (step edge, ramp, first stair) starts at the earliest \[m\]; the
/// seed moves it up to [`FEATURE_JITTER`] further, so that the feet meet it at other phases.
pub const FEATURE_X: f64 = 0.8;

/// The seeded shift of a feature's start \[m\].
pub const FEATURE_JITTER: f64 = 0.3;

/// A foot contact whose terrain normal has a vertical component below this is on an obstacle's
/// side (a stub), not on its top.
pub const SIDE_NORMAL_Z: f64 = 0.5;

/// The terrains of the suite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SuiteTerrain {
    /// Fig. 8's rough field (boxes 2–10 cm, 5–40 cm wide), seeded.
    Rough10,
    /// The rough field with boxes up to 15 cm.
    Rough15,
    /// One step up of 10 cm.
    StepUp10,
    /// One step up of 15 cm.
    StepUp15,
    /// One step down of 10 cm.
    StepDown10,
    /// One step down of 15 cm.
    StepDown15,
    /// A 10° ramp up, then flat.
    InclineUp10,
    /// A 20° ramp up, then flat.
    InclineUp20,
    /// A 10° ramp down, then flat.
    InclineDown10,
    /// A 20° ramp down, then flat.
    InclineDown20,
    /// Five stairs up, 15 cm rise, 30 cm run.
    Stairs,
    /// A seeded smooth random heightfield, up to ±8 cm.
    Heightfield,
}

impl SuiteTerrain {
    /// Every terrain, in the table's order.
    pub const ALL: [SuiteTerrain; 12] = [
        SuiteTerrain::Rough10,
        SuiteTerrain::Rough15,
        SuiteTerrain::StepUp10,
        SuiteTerrain::StepUp15,
        SuiteTerrain::StepDown10,
        SuiteTerrain::StepDown15,
        SuiteTerrain::InclineUp10,
        SuiteTerrain::InclineUp20,
        SuiteTerrain::InclineDown10,
        SuiteTerrain::InclineDown20,
        SuiteTerrain::Stairs,
        SuiteTerrain::Heightfield,
    ];

    /// The name in tables, figures and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            SuiteTerrain::Rough10 => "rough 10 cm",
            SuiteTerrain::Rough15 => "rough 15 cm",
            SuiteTerrain::StepUp10 => "step up 10 cm",
            SuiteTerrain::StepUp15 => "step up 15 cm",
            SuiteTerrain::StepDown10 => "step down 10 cm",
            SuiteTerrain::StepDown15 => "step down 15 cm",
            SuiteTerrain::InclineUp10 => "incline up 10°",
            SuiteTerrain::InclineUp20 => "incline up 20°",
            SuiteTerrain::InclineDown10 => "incline down 10°",
            SuiteTerrain::InclineDown20 => "incline down 20°",
            SuiteTerrain::Stairs => "stairs 15/30 cm",
            SuiteTerrain::Heightfield => "random heightfield",
        }
    }

    /// The short name on the command line (`rcf terrain-suite --only`).
    pub fn id(self) -> &'static str {
        match self {
            SuiteTerrain::Rough10 => "rough10",
            SuiteTerrain::Rough15 => "rough15",
            SuiteTerrain::StepUp10 => "step-up10",
            SuiteTerrain::StepUp15 => "step-up15",
            SuiteTerrain::StepDown10 => "step-down10",
            SuiteTerrain::StepDown15 => "step-down15",
            SuiteTerrain::InclineUp10 => "up10",
            SuiteTerrain::InclineUp20 => "up20",
            SuiteTerrain::InclineDown10 => "down10",
            SuiteTerrain::InclineDown20 => "down20",
            SuiteTerrain::Stairs => "stairs",
            SuiteTerrain::Heightfield => "heightfield",
        }
    }

    /// The terrain of short name `id` ([`Self::id`]); an error listing the names otherwise.
    pub fn from_id(id: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|t| t.id() == id).with_context(|| {
            let ids: Vec<&str> = Self::ALL.iter().map(|t| t.id()).collect();
            format!("unknown terrain '{id}': expected one of {}", ids.join(", "))
        })
    }

    /// The terrain of `seed`: the robot stands at the origin on flat ground at height 0.
    pub fn build(self, seed: u64) -> Result<Terrain> {
        let mut rng = SplitMix(seed);
        let x0 = FEATURE_X + FEATURE_JITTER * rng.unit();
        let t = match self {
            SuiteTerrain::Rough10 => Terrain::rough(seed, &RoughConfig::default()),
            SuiteTerrain::Rough15 => Terrain::rough(seed, &RoughConfig { height_max: 0.15, ..RoughConfig::default() }),
            SuiteTerrain::StepUp10 => step(x0, 0.10),
            SuiteTerrain::StepUp15 => step(x0, 0.15),
            SuiteTerrain::StepDown10 => step(x0, -0.10),
            SuiteTerrain::StepDown15 => step(x0, -0.15),
            SuiteTerrain::InclineUp10 => return ramp(x0, 10f64.to_radians()),
            SuiteTerrain::InclineUp20 => return ramp(x0, 20f64.to_radians()),
            SuiteTerrain::InclineDown10 => return ramp(x0, -10f64.to_radians()),
            SuiteTerrain::InclineDown20 => return ramp(x0, -20f64.to_radians()),
            SuiteTerrain::Stairs => Terrain::boxes(
                0.0,
                (0..5)
                    .map(|k| Aabb::on_floor(x0 + 0.3 * k as f64, 20.0, -3.0, 3.0, 0.0, 0.15 * (k + 1) as f64))
                    .collect(),
            ),
            SuiteTerrain::Heightfield => return random_heightfield(&mut rng),
        };
        t.with_context(|| format!("terrain {}", self.name()))
    }
}

/// A small seeded generator (SplitMix64) for the terrains' variations.
struct SplitMix(u64);

impl SplitMix {
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / (u64::MAX as f64 + 1.0)
    }
}

/// A single step at `x0` of `rise` \[m\] (negative: down; the robot starts on a platform at 0).
fn step(x0: f64, rise: f64) -> Result<Terrain, rcf_sim::terrain::TerrainError> {
    if rise >= 0.0 {
        Terrain::boxes(0.0, vec![Aabb::on_floor(x0, 20.0, -3.0, 3.0, 0.0, rise)])
    } else {
        Terrain::boxes(rise, vec![Aabb::on_floor(-5.0, x0, -3.0, 3.0, rise, -rise)])
    }
}

/// Flat until `x0`, then a ramp of `slope` \[rad\] (positive up) for 3.2 m, then flat: a height map
/// uniform across y.
fn ramp(x0: f64, slope: f64) -> Result<Terrain> {
    let (xs, cell, n) = (-2.0, 0.02, 501);
    let heights: Vec<f64> =
        (0..2).flat_map(|_| (0..n).map(move |i| (xs + cell * i as f64 - x0).clamp(0.0, 3.2) * slope.tan())).collect();
    Terrain::heightfield(xs, -3.0, cell, n, 2, heights).context("ramp heightfield")
}

/// A smooth random height map: six plane waves of wavelengths 0.5–2 m, scaled so that the
/// highest point is 8 cm from the mean, faded in over 0.5 m from [`FEATURE_X`].
fn random_heightfield(rng: &mut SplitMix) -> Result<Terrain> {
    let (x0, y0, cell, nx, ny) = (-2.0, -2.0, 0.05, 241, 81);
    let waves: Vec<[f64; 4]> = (0..6)
        .map(|_| {
            let k = std::f64::consts::TAU / (0.5 + 1.5 * rng.unit());
            let dir = std::f64::consts::TAU * rng.unit();
            [k * dir.cos(), k * dir.sin(), std::f64::consts::TAU * rng.unit(), 0.5 + rng.unit()]
        })
        .collect();
    let raw = |x: f64, y: f64| waves.iter().map(|w| w[3] * (w[0] * x + w[1] * y + w[2]).sin()).sum::<f64>();
    let mut heights = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = (x0 + cell * i as f64, y0 + cell * j as f64);
            let fade = ((x - FEATURE_X) / 0.5).clamp(0.0, 1.0);
            heights.push(fade * raw(x, y));
        }
    }
    let peak = heights.iter().fold(0.0f64, |m, h| m.max(h.abs()));
    let scale = if peak > 0.0 { 0.08 / peak } else { 0.0 };
    heights.iter_mut().for_each(|h| *h *= scale);
    Terrain::heightfield(x0, y0, cell, nx, ny, heights).context("random heightfield")
}

/// What one walk of the suite measured (ground truth).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuiteRun {
    /// The trunk origin passed [`GOAL_X`] before the end, without a fall.
    pub success: bool,
    /// The robot fell.
    pub fell: bool,
    /// The trunk origin's furthest x \[m\].
    pub distance: f64,
    /// Furthest x over the time walked (to the fall or the end) \[m/s\].
    pub mean_speed: f64,
    /// The largest normal force on a foot \[N\].
    pub peak_foot_force: f64,
    /// Swing-foot strikes on an obstacle's side (touchdowns on a face whose normal's z is below
    /// [`SIDE_NORMAL_Z`]).
    pub side_hits: usize,
    /// Touchdowns of contact points other than the feet (shanks, trunk).
    pub body_contacts: usize,
}

/// The suite's one parameter set: the defaults (with the stumble reflex,
/// `rcf_control::stumble`) and the ground-plane estimate on, with the adaptive (`adaptive`) or
/// the fixed step depth.
pub fn suite_params(adaptive: bool) -> ControllerParams {
    let mut p = ControllerParams::default();
    p.filter.mode = if adaptive { StepDepthMode::Adaptive } else { StepDepthMode::Fixed };
    p.ground_plane.enabled = true;
    p
}

/// One blind walk over `terrain`'s variant `seed` with the adaptive (`adaptive`) or the fixed
/// step depth: Fig. 8's gait for `walk_time` seconds after 2 s of standing up, with
/// [`suite_params`].
pub fn suite_walk(terrain: SuiteTerrain, seed: u64, adaptive: bool, walk_time: f64) -> Result<SuiteRun> {
    suite_walk_with(terrain, seed, suite_params(adaptive), walk_time)
}

/// [`suite_walk`] with the controller's parameters `p` (for comparisons: a switch changed from
/// [`suite_params`]).
pub fn suite_walk_with(terrain: SuiteTerrain, seed: u64, p: ControllerParams, walk_time: f64) -> Result<SuiteRun> {
    let ground = terrain.build(seed)?;
    let mut cl = hyq_on(ground.clone(), p, SimConfig::default())?;
    cl.run_and_measure(2.0, 2.0)?;
    cl.controller.set_command(rough_walk_command()).context("suite command")?;
    let feet = cl.foot_contacts();
    let n_points = cl.world.contact_points().len();
    let mut was_touching = vec![false; n_points];
    let t0 = cl.world.time();
    let mut r = SuiteRun {
        success: false,
        fell: false,
        distance: 0.0,
        mean_speed: 0.0,
        peak_foot_force: 0.0,
        side_hits: 0,
        body_contacts: 0,
    };
    while cl.world.time() < t0 + walk_time - 1e-12 {
        cl.step()?;
        let t = cl.world.truth();
        let b = t.base_position;
        r.distance = r.distance.max(b.x);
        for (k, c) in t.contacts.iter().enumerate() {
            let new = c.touching && !was_touching[k];
            was_touching[k] = c.touching;
            if feet.contains(&k) {
                r.peak_foot_force = r.peak_foot_force.max(c.normal_force);
                r.side_hits += (new && c.normal.z < SIDE_NORMAL_Z) as usize;
            } else {
                r.body_contacts += new as usize;
            }
        }
        if is_down(t, b.z - ground.height_at(b.x, b.y), FALL_HEIGHT) {
            r.fell = true;
            break;
        }
    }
    r.success = !r.fell && r.distance >= GOAL_X;
    r.mean_speed = r.distance / (cl.world.time() - t0);
    Ok(r)
}

/// One cell of the suite: a terrain and a step-depth mode over the seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteCell {
    /// The terrain.
    pub terrain: SuiteTerrain,
    /// Adaptive (true) or fixed step depth.
    pub adaptive: bool,
    /// The walks, by seed 1, 2, ….
    pub runs: Vec<SuiteRun>,
}

impl SuiteCell {
    /// Successes over runs.
    pub fn success_rate(&self) -> f64 {
        self.runs.iter().filter(|r| r.success).count() as f64 / self.runs.len().max(1) as f64
    }
    fn mean(&self, f: impl Fn(&SuiteRun) -> f64) -> f64 {
        self.runs.iter().map(f).sum::<f64>() / self.runs.len().max(1) as f64
    }
}

/// Every terrain × {adaptive, fixed} × seeds `1..=seeds`, in parallel (rayon).
pub fn run_suite(terrains: &[SuiteTerrain], seeds: u64, walk_time: f64) -> Result<Vec<SuiteCell>> {
    anyhow::ensure!(seeds >= 1, "terrain suite (--seeds): expected at least one seed, found {seeds}");
    let jobs: Vec<(SuiteTerrain, bool, u64)> = terrains
        .iter()
        .flat_map(|&t| [true, false].into_iter().flat_map(move |a| (1..=seeds).map(move |s| (t, a, s))))
        .collect();
    let runs: Vec<SuiteRun> = jobs
        .par_iter()
        .map(|&(t, a, s)| suite_walk(t, s, a, walk_time).with_context(|| format!("{} seed {s}", t.name())))
        .collect::<Result<_>>()?;
    Ok(jobs
        .chunks(seeds as usize)
        .zip(runs.chunks(seeds as usize))
        .map(|(j, r)| SuiteCell { terrain: j[0].0, adaptive: j[0].1, runs: r.to_vec() })
        .collect())
}

/// The suite's table in Markdown: one row per terrain and step depth.
pub fn suite_table(cells: &[SuiteCell]) -> String {
    let mut s = String::from(
        "| terrain | step depth | success | fell | distance (m) | mean speed (m/s) | peak foot force (N) | side hits / run | body contacts / run |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for c in cells {
        let n = c.runs.len();
        s.push_str(&format!(
            "| {} | {} | {}/{n} ({:.0} %) | {} | {:.2} | {:.3} | {:.0} | {:.1} | {:.1} |\n",
            c.terrain.name(),
            if c.adaptive { "adaptive" } else { "fixed" },
            c.runs.iter().filter(|r| r.success).count(),
            100.0 * c.success_rate(),
            c.runs.iter().filter(|r| r.fell).count(),
            c.mean(|r| r.distance),
            c.mean(|r| r.mean_speed),
            c.mean(|r| r.peak_foot_force),
            c.mean(|r| r.side_hits as f64),
            c.mean(|r| r.body_contacts as f64),
        ));
    }
    s
}

/// A grouped bar chart (SVG) of the success rate per terrain, adaptive against fixed.
pub fn suite_svg(cells: &[SuiteCell]) -> String {
    let terrains: Vec<SuiteTerrain> = cells.iter().map(|c| c.terrain).fold(Vec::new(), |mut v, t| {
        if v.contains(&t) {
            v
        } else {
            v.push(t);
            v
        }
    });
    let (w, h, left, top, plot_h, group) = (120 + 70 * terrains.len(), 380.0, 60.0, 40.0, 220.0, 70.0);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"11\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{left}\" y=\"20\" font-size=\"14\">Terrain suite: success rate, adaptive (blue) vs fixed (orange) step depth</text>\n"
    );
    for k in 0..=4 {
        let y = top + plot_h * (1.0 - k as f64 / 4.0);
        s.push_str(&format!(
            "<line x1=\"{left}\" x2=\"{}\" y1=\"{y}\" y2=\"{y}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}%</text>\n",
            left + group * terrains.len() as f64,
            left - 5.0,
            y + 4.0,
            25 * k
        ));
    }
    for (i, t) in terrains.iter().enumerate() {
        let x = left + group * i as f64;
        for (j, adaptive) in [true, false].into_iter().enumerate() {
            let Some(c) = cells.iter().find(|c| c.terrain == *t && c.adaptive == adaptive) else { continue };
            let bh = plot_h * c.success_rate();
            let colour = if adaptive { "#1f77b4" } else { "#ff7f0e" };
            s.push_str(&format!(
                "<rect x=\"{}\" y=\"{}\" width=\"25\" height=\"{bh}\" fill=\"{colour}\"/>\n",
                x + 8.0 + 27.0 * j as f64,
                top + plot_h - bh
            ));
        }
        s.push_str(&format!(
            "<text transform=\"translate({},{}) rotate(40)\">{}</text>\n",
            x + 20.0,
            top + plot_h + 14.0,
            t.name()
        ));
    }
    s.push_str("</svg>\n");
    s
}

/// Writes `DIR/terrain_suite.md` and `DIR/terrain_suite.svg`; returns their paths.
pub fn write_suite(
    out: &std::path::Path,
    cells: &[SuiteCell],
    seeds: u64,
    walk_time: f64,
) -> Result<Vec<std::path::PathBuf>> {
    crate::output::create_dir(out)?;
    let md = out.join("terrain_suite.md");
    let text = format!(
        "# Terrain suite\n\nHyQ blind (no terrain map), Fig. 8's gait (trot 0.35 m/s, L_s = H_s = 0.12 m, D_f 0.55), default \
         parameters with the ground plane from the stance feet; seeds 1–{seeds}, {walk_time} s of walking each; success = the trunk origin passed x = {GOAL_X} m without \
         a fall.\n\n{}",
        suite_table(cells)
    );
    crate::output::write(&md, text.as_bytes())?;
    let svg = out.join("terrain_suite.svg");
    crate::output::write(&svg, suite_svg(cells).as_bytes())?;
    Ok(vec![md, svg])
}
