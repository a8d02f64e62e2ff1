//! The physical limit of push recovery, computed (issue #12, item 3): the largest 1 s lateral
//! push and the largest 1 s yaw torque that *any* foot placement of the paper's trot can
//! recover, from an independent, optimistic model of the robot — an upper bound on what any
//! controller that keeps this trot can hold, against which the measured margins of
//! `rcf reproduce` read as ratios.
//!
//! [`physical_limits`] takes everything from the model and from the other crates' own
//! parameters ([`LimitSetup::hyq`]): mass, centre of mass and its height `z_0`, and the composite
//! inertia from the dynamics (total mass, CRBA) in the standing pose; each foot's workspace at
//! stance height from the URDF joint limits ([`reach`]); the trot's timing from the controller's
//! default command and its diagonal pairs from the trot coupling matrix ([`trot`]); the stance
//! before the push from the controller's nominal footholds; μ from the simulator's default
//! contact; the push (1 s at the trunk's side centre) from [`crate::experiments::PushSpec`].
//!
//! # Scope: what the bound is about
//!
//! The robot trots with the paper's timing (step frequency `f`, duty factor `D_f`, the diagonal
//! pairs alternating; footholds are chosen only at the touchdowns, every half period) at
//! constant height, the centre of mass `z_0` above the ground — the paper's own assumption behind
//! its Eq. (22) (`ż_b = 0`), so the feet carry `Σ f_n = m g` — with the trunk level. The push
//! starts at the start of swing of a diagonal pair, as in the simulated trials, with the robot at
//! rest on the trot's nominal footholds; the lateral push points along the base's +y axis, as in
//! the simulated trials (for a robot that is not left–right symmetric the other side differs). A
//! controller that leaves this gait (runs with flight phases, jumps, crouches, takes extra or
//! early steps) is outside the bound.
//!
//! # Lateral push
//!
//! A linear inverted pendulum along the push ([`lateral`]): with the push `F` at height `h` above
//! the centre of mass and the centre of pressure at `p`, moment balance about the centre of mass
//! gives the ground's lateral force `f_y = m ω² (c − p) + h F / z_0` and `m c̈ = F + f_y`, with
//! `ω² = g / z_0` and the friction cone `|f_y| ≤ μ m g`.
//!
//! **Recovered** means: after the push ends the lateral velocity comes back to zero (within
//! [`lateral::CAPTURE_HORIZON`]), and at every instant some stance foot is within reach — at
//! constant height the weight needs a foot, so an instant without one is a fall. A state this
//! model cannot recover has its capture point beyond every support the legs can reach, and
//! leaves them with the pendulum's time constant `1/ω` (0.24 s for HyQ): in the simulator (held =
//! not fallen within 4 s of the push start) such a trial falls.
//!
//! The best policy is known exactly, so no search over policies is needed (the argument is in
//! [`lateral`]): every landing foot as far along the push as it reaches, the centre of pressure
//! at the furthest usable foot, cut by friction. The limit is found by bisection on `F` (to
//! 0.01 N) over that policy's run.
//!
//! Every relaxation that makes it optimistic:
//! 1. **Lateral only.** The centre of pressure may be anywhere between the stance feet along the
//!    push, whatever that does to pitch and forward motion: on a diagonal pair, all the load on
//!    one foot. Friction is spent on the lateral force alone, and the feet's cones are merged
//!    into one (`|Σ f_y| ≤ μ Σ f_n`). This is the largest relaxation: see the diagonal estimate
//!    below.
//! 2. **Reach.** A foot may land anywhere on the ground its leg reaches with the trunk level at
//!    standing height and every joint within its URDF limits, measured from the standing centre
//!    of mass (moving a leg outward shifts the centre of mass toward it: ignored); no collisions;
//!    no joint torque or velocity limits; massless legs that swing instantly, so the foot lands
//!    where chosen whatever the distance.
//! 3. **Feet are lost only behind.** A stance foot is lost only when the centre of mass has
//!    passed it by more than its reach, never because the centre of mass moved back away from it;
//!    feet may lift early. This is what makes the greedy policy optimal; for pushes above `μ m g`
//!    the centre of mass never moves back during the run, so it costs nothing there.
//! 4. **Angular momentum as a flywheel.** The whole robot may store roll angular momentum: its
//!    composite roll inertia (joints locked) turned through the fall criterion's roll,
//!    [`FALL_ROLL`], is credited at once at the push start as a capture-point shift
//!    `I_roll θ_fall / (m z_0)` (the centre of mass starts that far back), free of friction and
//!    never paid back. It is reported separately (`lateral_push_without_flywheel_n`).
//! 5. **Tipping is not modelled.** Where even the furthest foot would need more than `μ m g`
//!    (the centre of mass far past it), the cone's edge is credited: the real feet would slide,
//!    or the robot tip over.
//! 6. **Slow recoveries count.** The velocity may take up to ten seconds to reach zero (the
//!    simulator watches for four).
//!
//! The **clamped variants** (`lateral_push_clamped_n`, `lateral_push_clamped_diagonal_n`) keep
//! every foothold inside the controller's capture-step box ([`StepWorkspace`]): they bound what
//! the push-recovery block's own clamps leave, not what the robot can do.
//!
//! The **diagonal estimate** (`lateral_push_diagonal_n`) is the same model (credit included)
//! with each pair's centre of pressure held on its diagonal at the centre of mass's forward
//! coordinate — no pitching and no forward motion, as in a trot in place — at the furthest point
//! the two feet's workspaces allow. It is not a bound (a controller may pitch or drift forward
//! for a while), but it shows what relaxation 1 gives away; a real trot's margin is likely
//! nearer to it.
//!
//! # Yaw torque
//!
//! A pure yaw torque does not enter the centre of mass's equations nor the roll and pitch
//! balance: in centroidal dynamics, no yaw torque can by itself make the robot fall — the feet
//! may slide on their friction cones while still carrying the weight, and the robot turns. The
//! honest optimistic *fall* bound is therefore infinite, and the simulator's yaw falls (legs
//! twisted by the turning trunk, a foot crossing the midline) are not physics the bound can
//! claim. What the feet do bound is the yaw momentum: about the vertical through the centre of
//! mass, `L̇_z = τ + Σ (r_i × f_i)_z ≥ τ − μ m g max_i |r_i|` ([`yaw`]).
//!
//! `yaw_torque_1s_nm` is therefore a **heading-hold limit**: the largest 1 s torque whose yaw
//! rotation any foot placement can have stopped (`L_z = 0`) by the end of the push, with the
//! footholds as far from the centre of mass as the legs reach from the first touchdown on (the
//! stance before the push until then). Its relaxations: the load is distributed freely over the
//! stance feet (all of it on the furthest one, regardless of balance), the tangential forces are
//! all perpendicular to their lever arms (ignoring the net horizontal force this leaves), and
//! turning moves neither the centre of mass nor the footholds' reach. A simulated trial above it
//! ends the push still turning (`L_z > 0`); one below it may still turn — Table I's
//! displacements (tens of degrees at 100–300 N·m) are far below what friction forbids.
//!
//! # HyQ
//!
//! `cargo run --release -p rcf-lab --example physical_limits` prints every quantity (computed in
//! about 35 ms). For the embedded HyQ, μ = 0.8, the paper's trot and push:
//!
//! | quantity | value |
//! |---|---|
//! | lateral push, 1 s (either pair's swing start) | **797 N** |
//! | — without the flywheel credit | 752 N |
//! | — diagonal estimate (not a bound) | 516 N |
//! | — footholds inside the push-recovery clamps (±0.25 m lateral, ±0.2 m sagittal, ≥ 0.03 m from the centre line) | 728 N |
//! | — the same, diagonal estimate | 377 N |
//! | yaw torque, 1 s, rotation stopped within the push | **557 N·m** |
//! | m, z_0, ω | 86.8 kg, 0.554 m, 4.21 rad/s |
//! | period, first touchdown after the push start | 0.623 s, 0.281 s |
//! | μ m g, μ z_0 (largest pressure offset friction allows) | 681 N, 0.443 m |
//! | furthest foothold along the push (LF, LH), from the centre of mass | 0.694 m |
//! | furthest foothold from the centre of mass (RH) | 0.949 m |
//! | diagonal pairs' furthest on-diagonal pressure point (LF/RH, RF/LH) | 0.565 m, 0.515 m |
//! | stance before the push (lateral, radius) | 0.33 m, 0.498 m |
//! | push height above the centre of mass | 0.045 m |
//! | composite roll, yaw inertia about the centre of mass; flywheel credit | 4.08, 12.6 kg·m²; 0.067 m |
//! | at the limit: travel, peak speed, longest step (a foot's successive footholds) | 2.16 m, 2.83 m/s, 1.39 m |
//! | kinematic limit (friction not binding, μ ≥ 1.2) | 847 N |
//!
//! The paper's 400, 500 and 600 N are 0.50, 0.63 and 0.75 of the bound: none is beyond what
//! foot placement could recover in this model, but 500 N is just below the diagonal estimate and
//! 600 N well above it, and at the bound the robot would run 2 m sideways at nearly 3 m/s, a foot
//! landing 1.4 m from its previous foothold — so 600 N held by a trot that keeps its timing
//! would leave little to spare.

pub mod geometry;
pub mod lateral;
pub mod reach;
pub mod trot;
pub mod yaw;

use geometry::StandingGeometry;
use lateral::{Interval, LateralModel};
use nalgebra::Vector3;
use rcf_dynamics::{DynamicsError, Model};
use reach::{FootReach, Workspace};
use thiserror::Error;
use trot::TrotSchedule;
use yaw::YawModel;

/// The simulator's fall criterion on roll \[rad\] ([`crate::closed_loop::has_fallen`]: |roll|
/// above 45°): the largest roll a held trial can have shown, the flywheel's budget.
pub const FALL_ROLL: f64 = 0.785;

/// Why the limits could not be computed.
#[derive(Debug, Error)]
pub enum LimitError {
    /// The model, a frame name or the standing configuration.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The limits are for a free-standing robot.
    #[error("the model has no floating base: the limits are for a free-standing robot")]
    NoFloatingBase,
    /// A setup value out of range.
    #[error("limit setup {field} = {value}: expected {expected}")]
    Setup {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The valid range.
        expected: &'static str,
    },
    /// A foot frame attached to the base or the world.
    #[error("foot frame '{foot}' hangs from no leg joint")]
    NoLeg {
        /// The foot frame.
        foot: String,
    },
    /// A prismatic leg joint without limits: its reach cannot be sampled.
    #[error("joint '{joint}' has no finite limits to sample")]
    UnboundedJoint {
        /// The joint.
        joint: String,
    },
    /// No joint configuration within the limits puts the foot at its standing height.
    #[error("foot '{foot}' reaches no foothold at its standing height within its joint limits")]
    NoFoothold {
        /// The foot frame.
        foot: String,
    },
    /// Even 10⁶ N (or N·m) is recovered: the model bounds nothing (e.g. unlimited reach).
    #[error("the {what} has no upper limit under this model (10⁶ is recovered)")]
    Unbounded {
        /// Which limit.
        what: &'static str,
    },
}

/// The inputs: a standing robot, its trot, its ground and its push.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitSetup {
    /// The standing configuration (free-flyer base, trunk level, feet on flat ground).
    pub standing: Vec<f64>,
    /// Foot frames in the paper's leg order (LF, RF, LH, RH).
    pub foot_frames: [String; 4],
    /// Radius of the foot spheres \[m\] (the ground touches the lowest one).
    pub foot_radius: f64,
    /// The trot's footholds before the push, `[forward, lateral]` from the centre of mass \[m\]
    /// (paper leg order): the pair that stands when the push begins stands there. For a robot
    /// trotting on its standing pose's feet, [`StandingGeometry::stance`].
    pub stance: [[f64; 2]; 4],
    /// Trot step frequency \[Hz\].
    pub step_frequency_hz: f64,
    /// Trot duty factor.
    pub duty_factor: f64,
    /// Coulomb friction coefficient of the ground.
    pub friction: f64,
    /// Where the lateral push acts, base frame \[m\].
    pub push_point: Vector3<f64>,
    /// Push duration \[s\].
    pub push_duration: f64,
    /// The controller's capture-step workspace, for the clamped variants of the lateral limit
    /// (`None`: they are not computed).
    pub step_workspace: Option<StepWorkspace>,
}

/// The box a capture step may land in, as the controller clamps it
/// ([`rcf_control::push_recovery::PushRecoveryParams`]): around each nominal foothold, at most
/// `lateral` \[m\] sideways and `sagittal` \[m\] forward or back, and at least
/// `min_midline_distance` \[m\] from the centre line on the foot's own side (measured here from
/// the centre of mass's line, which is the centre line for a left–right symmetric robot).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepWorkspace {
    /// Largest lateral offset from the nominal foothold \[m\] (`max_offset`).
    pub lateral: f64,
    /// Largest forward or backward offset \[m\] (`sagittal_max_offset`; infinite without a fixed
    /// clamp: the joint limits bound it).
    pub sagittal: f64,
    /// Smallest distance from the centre line \[m\] (`min_midline_distance`).
    pub min_midline_distance: f64,
}

impl StepWorkspace {
    /// The controller's default clamps (HyQ's: ±0.25 m lateral, no fixed sagittal clamp, 0.03 m).
    pub fn controller_default() -> Self {
        let p = rcf_control::push_recovery::PushRecoveryParams::default();
        Self {
            lateral: p.max_offset,
            sagittal: p.sagittal_max_offset.unwrap_or(f64::INFINITY),
            min_midline_distance: p.min_midline_distance,
        }
    }

    /// The lateral interval (from the centre of mass) of the box around `nominal` `[x, y]`.
    fn lateral_interval(&self, nominal: &[f64; 2]) -> Interval {
        let (lo, hi) = (nominal[1] - self.lateral, nominal[1] + self.lateral);
        if nominal[1] >= 0.0 {
            Interval { min: lo.max(self.min_midline_distance), max: hi }
        } else {
            Interval { min: lo, max: hi.min(-self.min_midline_distance) }
        }
    }

    /// Whether the foothold `p` lies in the box around `nominal`.
    fn contains(&self, nominal: &[f64; 2], p: &[f64; 2]) -> bool {
        let i = self.lateral_interval(nominal);
        (p[0] - nominal[0]).abs() <= self.sagittal && i.min <= p[1] && p[1] <= i.max
    }
}

impl LimitSetup {
    /// HyQ as the project simulates it: the SRDF standing pose of `model`, its foot frames and
    /// radius, the controller's default trot (`Command::default()`: 1.604 Hz, D_f 0.55) on its
    /// nominal footholds (`ControllerParams::default()`: ±0.3735 m, ±0.33 m about the centre of
    /// mass), the simulator's default friction (`SimConfig::default()`: μ = 0.8), and the paper's
    /// push (1 s at the trunk's side centre, [`crate::experiments::PushSpec::lateral`]).
    pub fn hyq(model: &Model) -> Self {
        let command = rcf_control::controller::Command::default();
        let params = rcf_control::controller::ControllerParams::default();
        let (x, y) = (params.stance_length, params.stance_width);
        let push = crate::experiments::PushSpec::lateral(0.0);
        Self {
            standing: rcf_dynamics::hyq::standing(model),
            foot_frames: rcf_dynamics::hyq::FOOT_FRAMES.map(String::from),
            foot_radius: rcf_dynamics::hyq::FOOT_RADIUS,
            stance: [[x, y], [x, -y], [-x, y], [-x, -y]],
            step_frequency_hz: command.step_frequency_hz,
            duty_factor: command.duty_factor,
            friction: rcf_sim::SimConfig::default().contact.friction,
            push_point: push.point,
            push_duration: push.duration,
            step_workspace: Some(StepWorkspace::controller_default()),
        }
    }

    fn validate(&self) -> Result<(), LimitError> {
        let check = |field, value: f64, ok: bool, expected| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(LimitError::Setup { field, value, expected })
            }
        };
        check("friction", self.friction, self.friction >= 0.0, "≥ 0")?;
        check("foot_radius", self.foot_radius, self.foot_radius >= 0.0, "≥ 0 m")?;
        for xy in self.stance.iter().flatten() {
            check("stance", *xy, true, "finite")?;
        }
        if let Some(w) = &self.step_workspace {
            check("step_workspace.lateral", w.lateral, w.lateral >= 0.0, "≥ 0 m")?;
            // Infinite: no sagittal clamp.
            let sagittal = if w.sagittal == f64::INFINITY { 0.0 } else { w.sagittal };
            check("step_workspace.sagittal", sagittal, sagittal >= 0.0, "≥ 0 m or infinite")?;
            check(
                "step_workspace.min_midline_distance",
                w.min_midline_distance,
                w.min_midline_distance >= 0.0,
                "≥ 0 m",
            )?;
        }
        check("push_duration", self.push_duration, self.push_duration > 0.0, "> 0 s")
    }
}

/// The limits and the quantities behind them (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicalLimits {
    /// The largest 1 s lateral push (N) that any foot placement recovers in the optimistic
    /// model: the larger of the two push timings (each pair's swing start).
    pub lateral_push_1s_n: f64,
    /// The same for the push starting at the swing start of pair 0 (LF/RH) and pair 1 (RF/LH).
    pub lateral_push_by_pair_n: [f64; 2],
    /// The best policy's run at the limit push (its timing: the pair of the larger limit).
    pub lateral_at_limit: lateral::Outcome,
    /// An estimate, not a bound: the lateral limit when each diagonal pair's centre of pressure
    /// stays on its diagonal at the centre of mass's forward coordinate (no pitching, no forward
    /// motion) \[N\].
    pub lateral_push_diagonal_n: f64,
    /// The furthest centre of pressure along the push on each pair's diagonal (pair 0, pair 1),
    /// from the centre of mass \[m\].
    pub diagonal_reach_m: [f64; 2],
    /// The lateral limit without the flywheel credit \[N\].
    pub lateral_push_without_flywheel_n: f64,
    /// The lateral limit with every foothold inside the controller's capture-step workspace
    /// ([`LimitSetup::step_workspace`]; `None` without one) \[N\]: not a bound on physics but on
    /// what the push-recovery block's clamps leave, in the same optimistic model.
    pub lateral_push_clamped_n: Option<f64>,
    /// The diagonal estimate with the footholds inside that workspace \[N\].
    pub lateral_push_clamped_diagonal_n: Option<f64>,
    /// The largest push held for ever on the best single foothold, `m g min(μ, b / z_0)` \[N\].
    pub static_push_n: f64,
    /// The largest 1 s yaw torque (N·m) whose rotation any foot placement can stop within the
    /// push (the larger of the two push timings).
    pub yaw_torque_1s_nm: f64,
    /// The same per push timing (pair 0, pair 1) \[N·m\].
    pub yaw_torque_by_pair_nm: [f64; 2],
    /// Total mass \[kg\].
    pub mass_kg: f64,
    /// Centre-of-mass height above the ground `z_0` \[m\].
    pub com_height_m: f64,
    /// `ω = √(g / z_0)` \[rad/s\].
    pub omega_rad_s: f64,
    /// Gait period \[s\].
    pub period_s: f64,
    /// Time from the push start to the first new foothold, `(1 − D_f) / f` \[s\].
    pub first_touchdown_s: f64,
    /// `μ m g` \[N\].
    pub friction_force_n: f64,
    /// `μ z_0`: the largest offset of the centre of pressure from the centre of mass that friction
    /// allows \[m\].
    pub friction_offset_m: f64,
    /// Height of the push point above the centre of mass \[m\].
    pub push_height_m: f64,
    /// Each foot's reach at stance height (paper leg order).
    pub reach: [FootReach; 4],
    /// The furthest foothold along the push, `b = max lateral_max` \[m\].
    pub lateral_reach_m: f64,
    /// The furthest foothold from the centre of mass, `R = max radius_max` \[m\].
    pub max_radius_m: f64,
    /// Each foot's lateral coordinate in the stance before the push, from the centre of mass \[m\].
    pub stance_lateral_m: [f64; 4],
    /// Each foot's horizontal distance from the centre of mass in the stance before the push \[m\].
    pub stance_radius_m: [f64; 4],
    /// Composite roll inertia about the centre of mass \[kg·m²\].
    pub roll_inertia_kgm2: f64,
    /// Composite yaw inertia about the centre of mass \[kg·m²\].
    pub yaw_inertia_kgm2: f64,
    /// Capture-point credit for the angular momentum, `I_roll θ_fall / (m z_0)` \[m\].
    pub flywheel_credit_m: f64,
}

/// Computes the physical limits of `model` under `setup` (see the module documentation), in
/// five steps: the standing geometry ([`StandingGeometry`]), each foot's workspace at stance
/// height ([`reach`]), the trot's schedule ([`trot`]), the lateral model and its limits
/// ([`lateral`]), the yaw model and its limit ([`yaw`]).
pub fn physical_limits(model: &Model, setup: &LimitSetup) -> Result<PhysicalLimits, LimitError> {
    setup.validate()?;
    let geometry =
        StandingGeometry::new(model, &setup.standing, &setup.foot_frames, setup.foot_radius, &setup.push_point)?;
    let workspaces = foot_workspaces(model, setup, &geometry)?;
    let reach = [0, 1, 2, 3].map(|j| workspaces[j].reach);
    let schedule = TrotSchedule::new(setup.step_frequency_hz, setup.duty_factor)?;
    let lateral = lateral_model(&geometry, &reach, schedule, setup);
    let lat = lateral_limits(&lateral, &workspaces, &setup.stance, setup.step_workspace.as_ref())?;
    let yaw = yaw_model(&geometry, &reach, schedule, setup);
    let yaw_torque_by_pair_nm = [yaw.heading_hold_limit(0), yaw.heading_hold_limit(1)];
    let lateral_reach_m = reach.iter().map(|r| r.lateral_max).fold(f64::NEG_INFINITY, f64::max);
    let (m, g, z0) = (geometry.mass, geometry.gravity, geometry.com_height);
    Ok(PhysicalLimits {
        lateral_push_1s_n: lat.by_pair[0].max(lat.by_pair[1]),
        lateral_push_by_pair_n: lat.by_pair,
        lateral_at_limit: lat.at_limit,
        lateral_push_diagonal_n: lat.diagonal,
        diagonal_reach_m: lat.diagonal_reach,
        lateral_push_without_flywheel_n: lat.without_flywheel,
        lateral_push_clamped_n: lat.clamped.map(|c| c[0]),
        lateral_push_clamped_diagonal_n: lat.clamped.map(|c| c[1]),
        static_push_n: m * g * setup.friction.min(lateral_reach_m / z0),
        yaw_torque_1s_nm: yaw_torque_by_pair_nm[0].max(yaw_torque_by_pair_nm[1]),
        yaw_torque_by_pair_nm,
        mass_kg: m,
        com_height_m: z0,
        omega_rad_s: lateral.omega(),
        period_s: schedule.period,
        first_touchdown_s: schedule.swing_time(),
        friction_force_n: setup.friction * m * g,
        friction_offset_m: setup.friction * z0,
        push_height_m: geometry.push_height,
        reach,
        lateral_reach_m,
        max_radius_m: reach.iter().map(|r| r.radius_max).fold(0.0, f64::max),
        stance_lateral_m: lateral.standing,
        stance_radius_m: yaw.standing_radius,
        roll_inertia_kgm2: geometry.roll_inertia,
        yaw_inertia_kgm2: geometry.yaw_inertia,
        flywheel_credit_m: lateral.flywheel_credit,
    })
}

/// What step 4 finds (fields as in [`PhysicalLimits`]).
struct LateralLimits {
    by_pair: [f64; 2],
    at_limit: lateral::Outcome,
    diagonal: f64,
    diagonal_reach: [f64; 2],
    without_flywheel: f64,
    /// With the step workspace: the limit and its diagonal estimate.
    clamped: Option<[f64; 2]>,
}

/// Step 4: the lateral limit per push timing, the run at the limit, and the variants (the
/// diagonal estimate, the bound without the flywheel credit, and with a step workspace both of
/// the first two with the footholds inside it).
fn lateral_limits(
    lateral: &LateralModel,
    workspaces: &[Workspace],
    stance: &[[f64; 2]; 4],
    step_workspace: Option<&StepWorkspace>,
) -> Result<LateralLimits, LimitError> {
    let larger = |m: &LateralModel| -> Result<f64, LimitError> { Ok(m.largest_push(0)?.max(m.largest_push(1)?)) };
    let by_pair = [lateral.largest_push(0)?, lateral.largest_push(1)?];
    let first = if by_pair[0] >= by_pair[1] { 0 } else { 1 };
    let (diagonal, diagonal_reach) = diagonal_model(lateral, workspaces, stance);
    let clamped = match step_workspace {
        Some(w) => {
            let (model, inside) = clamped_model(lateral, workspaces, stance, w);
            Some([larger(&model)?, larger(&diagonal_model(&model, &inside, stance).0)?])
        }
        None => None,
    };
    Ok(LateralLimits {
        by_pair,
        at_limit: lateral.simulate(by_pair[first], first),
        diagonal: larger(&diagonal)?,
        diagonal_reach,
        without_flywheel: larger(&LateralModel { flywheel_credit: 0.0, ..lateral.clone() })?,
        clamped,
    })
}

/// Step 4's clamped variant: `lateral` with each foot's reach cut to the step workspace around
/// its nominal foothold, and the workspaces' footholds inside it (for the diagonal estimate). A
/// foot whose workspace and box do not meet keeps its nominal foothold only.
fn clamped_model(
    lateral: &LateralModel,
    workspaces: &[Workspace],
    stance: &[[f64; 2]; 4],
    w: &StepWorkspace,
) -> (LateralModel, Vec<Workspace>) {
    let mut m = lateral.clone();
    let inside: Vec<Workspace> = workspaces
        .iter()
        .zip(stance)
        .enumerate()
        .map(|(j, (ws, nominal))| {
            let b = w.lateral_interval(nominal);
            let r = lateral.reach[j];
            m.reach[j] = if r.max < b.min || b.max < r.min {
                Interval { min: nominal[1], max: nominal[1] }
            } else {
                Interval { min: r.min.max(b.min), max: r.max.min(b.max) }
            };
            let mut footholds: Vec<[f64; 2]> =
                ws.footholds.iter().copied().filter(|p| w.contains(nominal, p)).collect();
            if footholds.is_empty() {
                footholds.push(*nominal);
            }
            Workspace { reach: ws.reach, footholds }
        })
        .collect();
    (m, inside)
}

/// Step 2: each foot's workspace at its standing height.
fn foot_workspaces(
    model: &Model,
    setup: &LimitSetup,
    geometry: &StandingGeometry,
) -> Result<Vec<Workspace>, LimitError> {
    setup.foot_frames.iter().map(|f| reach::foot_reach(model, &setup.standing, geometry, f)).collect()
}

/// Step 4's diagonal estimate: `lateral` with the centre of pressure of each pair held on its
/// diagonal at the centre of mass's forward coordinate, both for the pair's landing footholds
/// (the furthest crossing over the two feet's workspaces) and for the standing ones. Returns the
/// model and the landing crossings per pair \[m\].
fn diagonal_model(
    lateral: &LateralModel,
    workspaces: &[Workspace],
    stance: &[[f64; 2]; 4],
) -> (LateralModel, [f64; 2]) {
    let mut m = lateral.clone();
    let mut crossings = [0.0; 2];
    for (k, [a, b]) in lateral.schedule.pairs.into_iter().enumerate() {
        let landing = reach::diagonal_crossing(&workspaces[a].footholds, &workspaces[b].footholds)
            .unwrap_or(lateral.reach[a].max.max(lateral.reach[b].max));
        let standing = reach::diagonal_crossing(&[stance[a]], &[stance[b]])
            .unwrap_or(lateral.standing[a].max(lateral.standing[b]));
        for j in [a, b] {
            m.reach[j].max = landing;
            m.standing[j] = standing;
        }
        crossings[k] = landing;
    }
    (m, crossings)
}

/// Step 4's model: the lateral pendulum of the standing robot, with the flywheel credit
/// `I_roll θ_fall / (m z_0)`.
fn lateral_model(
    geometry: &StandingGeometry,
    reach: &[FootReach; 4],
    schedule: TrotSchedule,
    setup: &LimitSetup,
) -> LateralModel {
    LateralModel {
        mass: geometry.mass,
        gravity: geometry.gravity,
        com_height: geometry.com_height,
        friction: setup.friction,
        push_height: geometry.push_height,
        flywheel_credit: geometry.roll_inertia * FALL_ROLL / (geometry.mass * geometry.com_height),
        reach: reach.map(|r| Interval { min: r.lateral_min, max: r.lateral_max }),
        standing: setup.stance.map(|p| p[1]),
        schedule,
        push_duration: setup.push_duration,
    }
}

/// Step 5: the yaw model of the standing robot.
fn yaw_model(
    geometry: &StandingGeometry,
    reach: &[FootReach; 4],
    schedule: TrotSchedule,
    setup: &LimitSetup,
) -> YawModel {
    YawModel {
        friction_force: setup.friction * geometry.mass * geometry.gravity,
        standing_radius: setup.stance.map(|p| p[0].hypot(p[1])),
        max_radius: reach.map(|r| r.radius_max),
        schedule,
        push_duration: setup.push_duration,
    }
}
