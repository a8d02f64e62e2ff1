//! A proprioceptive memory of the front feet's footholds and face strikes, and the hind swings it
//! plans, beyond the paper.
//!
//! DEVIATION (beyond the paper, docs/paper-map.md Sec. III-A): in a trot the hind feet step into
//! nearly the places the front feet on the same side stepped into half a body length earlier.
//! Blind, the front feet have already measured that ground: where each loaded, settled front
//! stance foot stood (leg kinematics and the IMU's roll and pitch, as the ground plane measures
//! it, [`crate::ground_plane`]) and where a front swing foot was struck from the side
//! ([`crate::stumble`]). The memory keeps those points relative to the trunk in the horizontal
//! frame and carries them each tick with the trunk's estimated velocity (Eq. 30) and the IMU's
//! yaw rate, as the ground plane carries a swing foot. No map and no terrain constant: a hind
//! swing reads, among the points on its side ([`FootholdMemoryParams::lateral_band`]) between
//! its lift-off and its landing, whether the ground rises ahead by more than
//! [`FootholdMemoryParams::min_rise`] (a riser, [`FootholdMemory::riser_ahead`]), how high its
//! top is, and where its face is. [`plan_hind_swing`] then chooses, once at lift-off, how the
//! swing meets it:
//! - a landing at least `shank_reach` before the face, or past it: unchanged in length; a
//!   landing past the face is *crossing*: the swing foot is held `clearance` above the top until
//!   it is past the face (the hind knees point forward: a foot that comes down within the
//!   shank's lean of the riser lands its shank on the nose, docs/terrain-suite.md);
//! - a landing in between: the step lengthened so that the foot crosses (by at most
//!   `max_extension`) or else shortened so that it lands `shank_reach` before the face.

use nalgebra::Vector3;

/// How many points the memory holds (the front feet's last footholds and strikes over about a
/// body length: at Fig. 8's trot a front foot stands about every 0.3 s).
pub const MEMORY_SLOTS: usize = 16;

/// Parameters of the foothold memory and the hind swing plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootholdMemoryParams {
    /// Remember the front footholds and plan the hind swings over risers (default on; it acts
    /// only where the remembered ground rises more than `min_rise` ahead of a hind foot).
    pub enabled: bool,
    /// The least rise of the remembered ground over a hind foot's lift-off height that the plan
    /// treats as a riser \[m\] (default 0.05: smaller rises are within the swing's own apex and
    /// the adaptive step depth's reach).
    pub min_rise: f64,
    /// How far above a riser's remembered top a crossing hind foot is held \[m\] (default 0.05).
    pub clearance: f64,
    /// Points count for a hind foot when they lie within this sideways distance of it \[m\]
    /// (default 0.12: about a foot's lateral wander in a trot, well below the 0.6 m track).
    pub lateral_band: f64,
    /// How far before a face a hind foot must land so that its shank stays off the nose \[m\]
    /// (default 0.14: HyQ's hind shank leans 35–45° forward, 9–14 cm ahead of the foot at a
    /// 15 cm nose, docs/terrain-suite.md).
    pub shank_reach: f64,
    /// The largest lengthening of a hind step that crosses a face \[m\] (default 0.10).
    pub max_extension: f64,
    /// Natural frequency of the lift's critically damped filter \[rad/s\] (default 60, as the
    /// stumble reflex's).
    pub omega: f64,
}

impl Default for FootholdMemoryParams {
    fn default() -> Self {
        Self {
            enabled: true,
            min_rise: 0.05,
            clearance: 0.05,
            lateral_band: 0.12,
            shank_reach: 0.14,
            max_extension: 0.10,
            omega: 60.0,
        }
    }
}

/// What a remembered point is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkKind {
    /// A front foot stood there (the ground's top).
    Foothold,
    /// A front swing foot was struck from the side there (a face in front of it).
    Face,
}

/// A remembered point: horizontal frame, relative to the trunk origin \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mark {
    /// Where.
    pub pos: Vector3<f64>,
    /// What.
    pub kind: MarkKind,
}

/// A riser ahead of a foot (horizontal frame, relative to the trunk origin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Riser {
    /// Where its face is along x \[m\].
    pub face_x: f64,
    /// The highest remembered foothold beyond it \[m\].
    pub top: f64,
}

/// The memory (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FootholdMemory {
    marks: [Option<Mark>; MEMORY_SLOTS],
    next: usize,
}

/// A foot's radius for the face's position from a strike \[m\] (HyQ's, about 2 cm; a struck
/// foot's centre is that far before the face).
const FOOT_RADIUS: f64 = 0.02;

/// How far beyond a riser's first high foothold the memory still takes footholds for its top
/// \[m\] (about a front foot's advance per step in Fig. 8's trot, 0.22 m).
pub const TREAD_SPAN: f64 = 0.2;

impl FootholdMemory {
    /// Moves every point by one tick `dt` of the trunk's estimated velocity `v_h` and yaw rate
    /// (a world-fixed point seen from the moving trunk) and forgets those behind `forget_x`.
    pub fn carry(&mut self, v_h: &Vector3<f64>, yaw_rate: f64, dt: f64, forget_x: f64) {
        let (s, c) = (-yaw_rate * dt).sin_cos();
        for slot in self.marks.iter_mut() {
            if let Some(m) = slot {
                let f = m.pos - v_h * dt;
                m.pos = Vector3::new(c * f.x - s * f.y, s * f.x + c * f.y, f.z);
                if m.pos.x < forget_x {
                    *slot = None;
                }
            }
        }
    }

    /// Remembers `mark`; one of the same kind within 3 cm is replaced instead (a foot standing
    /// or pressing for many ticks is one point).
    pub fn record(&mut self, mark: Mark) {
        let near =
            self.marks.iter().position(|m| m.is_some_and(|m| m.kind == mark.kind && (m.pos - mark.pos).norm() < 0.03));
        let slot = near.unwrap_or_else(|| {
            let k = self.next;
            self.next = (self.next + 1) % MEMORY_SLOTS;
            k
        });
        self.marks[slot] = Some(mark);
    }

    /// The remembered points.
    pub fn marks(&self) -> impl Iterator<Item = &Mark> {
        self.marks.iter().flatten()
    }

    /// The riser ahead of a foot standing at `foot` whose face is not beyond `x_to` (module
    /// docs): the footholds within the lateral band and ahead of the foot that are more than
    /// `min_rise` above it; its face at the last strike before the first of them (plus a foot
    /// radius), or, without one, halfway between that foothold and the last lower one before it
    /// (or the foothold itself); its top the highest of them within [`TREAD_SPAN`] of the first.
    /// `None` when no remembered ground ahead rises that much.
    pub fn riser_ahead(&self, p: &FootholdMemoryParams, foot: &Vector3<f64>, x_to: f64) -> Option<Riser> {
        let side = |m: &&Mark| (m.pos.y - foot.y).abs() < p.lateral_band && m.pos.x > foot.x;
        let high = |m: &&Mark| m.kind == MarkKind::Foothold && m.pos.z > foot.z + p.min_rise;
        let first_high = self.marks().filter(side).filter(high).map(|m| m.pos.x).reduce(f64::min)?;
        // The riser's top: the footholds on its first tread (within a foothold spacing of the
        // first one).
        let on_top = |m: &&Mark| m.pos.x <= first_high + TREAD_SPAN;
        let top = self.marks().filter(side).filter(high).filter(on_top).map(|m| m.pos.z).reduce(f64::max)?;
        let before = |kind: MarkKind| {
            self.marks().filter(side).filter(move |m| m.kind == kind && m.pos.x < first_high).map(|m| m.pos.x)
        };
        let face = before(MarkKind::Face).reduce(f64::max).map(|x| x + FOOT_RADIUS);
        let low = self
            .marks()
            .filter(side)
            .filter(|m| m.kind == MarkKind::Foothold && m.pos.x < first_high && m.pos.z <= foot.z + p.min_rise)
            .map(|m| m.pos.x)
            .reduce(f64::max);
        let face_x = face.or(low.map(|x| 0.5 * (x + first_high))).unwrap_or(first_high);
        (face_x <= x_to).then_some(Riser { face_x, top })
    }
}

/// How a hind swing meets the ground ahead, chosen at its lift-off (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HindSwingPlan {
    /// The step's change of length along its direction \[m\] (positive: longer).
    pub extension: f64,
    /// A crossing: the riser's face along x \[m\] (horizontal frame, relative to the trunk
    /// origin; carried with the trunk's motion) and the height the foot is held at until it is
    /// past it \[m\].
    pub cross: Option<(f64, f64)>,
}

/// The plan of a hind swing that lifts off at `foot` (horizontal frame, relative to the trunk
/// origin) and would land, unchanged, at `x_land` (the same frame, at lift-off time), given the
/// memory (module docs). `None` when no riser is ahead within the shank's reach of the landing.
pub fn plan_hind_swing(
    p: &FootholdMemoryParams,
    memory: &FootholdMemory,
    foot: &Vector3<f64>,
    x_land: f64,
) -> Option<HindSwingPlan> {
    let r = memory.riser_ahead(p, foot, x_land + p.shank_reach)?;
    let hold = r.top + p.clearance;
    let past = r.face_x + FOOT_RADIUS + 0.01;
    if x_land >= past {
        return Some(HindSwingPlan { extension: 0.0, cross: Some((r.face_x, hold)) });
    }
    let short = r.face_x - p.shank_reach;
    if x_land <= short {
        return None;
    }
    let lengthen = past - x_land;
    Some(if lengthen <= p.max_extension {
        HindSwingPlan { extension: lengthen, cross: Some((r.face_x, hold)) }
    } else {
        HindSwingPlan { extension: short - x_land, cross: None }
    })
}

/// One hind leg's lift: the height offset added to its swing primitive (horizontal frame), a
/// critically damped second-order filter toward its target, so the foot target's height and
/// rate stay continuous.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SwingLift {
    /// Offset \[m\].
    pub offset: f64,
    /// Its rate \[m/s\].
    pub rate: f64,
}

impl SwingLift {
    /// At rest at zero.
    pub fn is_idle(&self) -> bool {
        self.offset == 0.0 && self.rate == 0.0
    }

    /// One tick `dt` toward `target` \[m\]; returns the offset's change over the tick.
    pub fn update(&mut self, omega: f64, dt: f64, target: f64) -> f64 {
        let acc = (target - self.offset) * omega * omega - 2.0 * omega * self.rate;
        self.rate += acc * dt;
        let dz = self.rate * dt;
        self.offset += dz;
        dz
    }
}

/// The lift a crossing swing asks for this tick: enough to hold the foot target at `hold` \[m\]
/// while the foot, at `foot_x`, is not past the face at `face_x` (horizontal frame, relative to
/// the trunk origin), given the target's height without the lift `z_no_lift`; zero once past.
pub fn crossing_lift(hold: f64, face_x: f64, foot_x: f64, z_no_lift: f64) -> f64 {
    if foot_x > face_x + FOOT_RADIUS + 0.01 {
        0.0
    } else {
        (hold - z_no_lift).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn foothold(x: f64, y: f64, z: f64) -> Mark {
        Mark { pos: Vector3::new(x, y, z), kind: MarkKind::Foothold }
    }

    /// Stairs of 15 cm ahead of a hind foot at (−0.4, 0.3, −0.6): footholds at −0.2 (same
    /// tread), 0.05 and 0.25 (a tread up), a strike at −0.06 (the face at −0.04).
    fn stairs() -> FootholdMemory {
        let mut m = FootholdMemory::default();
        for x in [-0.2, 0.05, 0.25] {
            let z = if x < 0.0 { -0.6 } else { -0.45 };
            m.record(foothold(x, 0.3, z));
        }
        m.record(Mark { pos: Vector3::new(-0.06, 0.31, -0.52), kind: MarkKind::Face });
        m
    }

    #[test]
    fn a_riser_is_found_from_the_front_footholds_and_its_face_from_the_strike() {
        let (p, foot) = (FootholdMemoryParams::default(), Vector3::new(-0.4, 0.3, -0.6));
        let r = stairs().riser_ahead(&p, &foot, 0.3).expect("a riser");
        assert!((r.face_x - -0.04).abs() < 1e-9 && (r.top - -0.45).abs() < 1e-9, "{r:?}");
        // Not within reach, nor on the other side, nor on level ground.
        assert!(stairs().riser_ahead(&p, &foot, -0.1).is_none(), "the face beyond reach");
        assert!(stairs().riser_ahead(&p, &Vector3::new(-0.4, -0.3, -0.6), 0.3).is_none());
        let mut flat = FootholdMemory::default();
        flat.record(foothold(0.0, 0.3, -0.58));
        assert!(flat.riser_ahead(&p, &foot, 0.3).is_none());
        // Without a strike the face is halfway between the lower and the higher foothold.
        let mut m = FootholdMemory::default();
        m.record(foothold(-0.2, 0.3, -0.6));
        m.record(foothold(0.0, 0.3, -0.45));
        let r = m.riser_ahead(&p, &foot, 0.3).expect("a riser");
        assert!((r.face_x - -0.1).abs() < 1e-9, "{r:?}");
    }

    #[test]
    fn the_plan_crosses_lengthens_shortens_or_leaves_the_swing_alone() {
        let (p, m, foot) = (FootholdMemoryParams::default(), stairs(), Vector3::new(-0.4, 0.3, -0.6));
        let hold = -0.45 + p.clearance;
        // Landing well past the face: crossing, unchanged in length.
        let plan = plan_hind_swing(&p, &m, &foot, 0.05).expect("a plan");
        let (face, held) = plan.cross.expect("crossing");
        assert!(plan.extension == 0.0 && (face - -0.04).abs() < 1e-9 && (held - hold).abs() < 1e-9, "{plan:?}");
        // Just before the face: lengthened to cross.
        let plan = plan_hind_swing(&p, &m, &foot, -0.08).expect("a plan");
        assert!((plan.extension - 0.07).abs() < 1e-9 && plan.cross.is_some(), "{plan:?}");
        // Within the shank's reach but too far to cross: shortened to land before it.
        let plan = plan_hind_swing(&p, &m, &foot, -0.16).expect("a plan");
        assert!((plan.extension - -0.02).abs() < 1e-9 && plan.cross.is_none(), "{plan:?}");
        // Well before the face: nothing to do.
        assert!(plan_hind_swing(&p, &m, &foot, -0.25).is_none());
    }

    #[test]
    fn points_move_with_the_trunk_merge_when_close_and_are_forgotten_behind() {
        let mut m = FootholdMemory::default();
        m.record(foothold(0.3, 0.0, -0.5));
        m.record(foothold(0.31, 0.0, -0.5));
        assert_eq!(m.marks().count(), 1, "merged");
        for _ in 0..1000 {
            m.carry(&Vector3::new(0.5, 0.0, 0.0), 0.0, 0.001, -1.0);
        }
        let x = m.marks().next().expect("kept").pos.x;
        assert!((x - -0.19).abs() < 1e-9, "{x}");
        m.carry(&Vector3::new(0.5, 0.0, 0.0), 0.0, 2.0, -1.0);
        assert_eq!(m.marks().count(), 0, "forgotten behind");
    }

    #[test]
    fn the_lift_holds_the_foot_until_past_the_face_and_moves_smoothly() {
        assert!((crossing_lift(-0.4, 0.0, -0.1, -0.5) - 0.1).abs() < 1e-12);
        assert_eq!(crossing_lift(-0.4, 0.0, -0.1, -0.3), 0.0, "already above");
        assert_eq!(crossing_lift(-0.4, 0.0, 0.05, -0.5), 0.0, "past the face");
        let mut l = SwingLift::default();
        assert!(l.is_idle());
        let mut last = l;
        for _ in 0..300 {
            l.update(60.0, 0.001, 0.2);
            assert!((l.offset - last.offset).abs() < 0.005, "continuous");
            last = l;
        }
        assert!((l.offset - 0.2).abs() < 1e-3);
    }
}
