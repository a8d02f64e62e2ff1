//! The trace of a scenario run (`rcf trace`): what a developer debugging a push looks at, tick by
//! tick, as text.
//!
//! Every printed tick is one line (fixed-width columns, legend in the header):
//!
//! - `t`: simulated time \[s\];
//! - `base`: trunk position, world \[m\]; `rpy`: roll, pitch, yaw \[deg\] (ground truth);
//! - `v_h`: the trunk's true horizontal velocity in the horizontal (yaw-aligned) frame, then
//!   `est`, the controller's leg-odometry estimate of it \[m/s\];
//! - the controller's status, `trunk` (1: the trunk controller produced torques) and `clamp`
//!   (1: a leg target was out of reach and clamped);
//! - per leg LF RF LH RH: `stance` (the controller's stance flags), `contact` (the simulated foot
//!   touches), `fz` (the simulated vertical foot force \[N\]), `est` (the controller's estimate of
//!   it from the joint torques \[N\]) and `dyc` (the capture-point offsets fed to the CPG \[m\]),
//!   then the estimated sustained push (`ControllerState::disturbance`).
//!
//! Optional groups add indented lines under each tick ([`TraceOptions`]): `legs` (the estimated
//! ground plane's slopes and the trunk attitude it asks for; per leg, foot position and velocity
//! against their targets in the base frame, the filter's `z_td` and height, the foot force and
//! slip), `contacts` (the simulated contact points in world: the four feet, and any
//! other point touching), `joints` (positions, tracking errors, torques) and `torques` (per
//! stance leg, the foot force each torque source asks for). Push starts and the first fall are
//! printed as `#` lines when they happen, the run's summary at the end.

use super::{RunSummary, ScenarioError, ScenarioRun};
use crate::run_log::{horizontal_velocity, status_name};
use nalgebra::Vector3;
use rcf_control::coords;
use rcf_control::leg_ik::LegGeometry;
use std::io::{self, Write};
use thiserror::Error;

/// Leg names in the paper's order, as the trace prints them.
const LEG_NAMES: [&str; 4] = ["LF", "RF", "LH", "RH"];

/// What [`trace`] prints and when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceOptions {
    /// Print every `every` simulation steps (≥ 1; default 10: every 10 ms at the 1 ms step).
    pub every: u64,
    /// Print from this time on \[s\] (default 0).
    pub from: f64,
    /// Stop the run (and the trace) at this time \[s\] (default: the scenario's duration; a
    /// later time is the duration).
    pub to: Option<f64>,
    /// The ground plane's slopes and trunk attitude target; per leg: foot position and velocity
    /// against their targets, filter, foot force, slip.
    pub legs: bool,
    /// The simulated contact points in world (the feet, and every other point touching).
    pub contacts: bool,
    /// Joint positions, tracking errors (target − actual) and torques.
    pub joints: bool,
    /// Per stance leg, the foot force asked for by each torque source (feed-forward, trunk
    /// controller, joint PD).
    pub torques: bool,
}

impl Default for TraceOptions {
    fn default() -> Self {
        Self { every: 10, from: 0.0, to: None, legs: false, contacts: false, joints: false, torques: false }
    }
}

/// Why a trace failed.
#[derive(Debug, Error)]
pub enum TraceError {
    /// The scenario failed while running.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// An option out of range.
    #[error("trace option `{option}`: expected {expected}, found {found}")]
    Option {
        /// The option (`every`, `from`, `to`).
        option: &'static str,
        /// What a valid value is.
        expected: String,
        /// What was found.
        found: String,
    },
    /// Writing the trace failed.
    #[error("writing the trace: {0}")]
    Io(#[from] io::Error),
}

impl TraceOptions {
    /// Checks the options against a run of `duration` seconds; returns the time the trace ends.
    pub fn end_time(&self, duration: f64) -> Result<f64, TraceError> {
        let bad =
            |option, expected: String, found: f64| TraceError::Option { option, expected, found: found.to_string() };
        if self.every == 0 {
            return Err(TraceError::Option { option: "every", expected: "at least 1 step".into(), found: "0".into() });
        }
        if !(self.from.is_finite() && self.from >= 0.0 && self.from < duration) {
            return Err(bad("from", format!("a time in [0, {duration}) s (the scenario's duration)"), self.from));
        }
        match self.to {
            Some(to) if !(to.is_finite() && to > self.from) => {
                Err(bad("to", format!("a time after `from` ({} s)", self.from), to))
            }
            Some(to) => Ok(to.min(duration)),
            None => Ok(duration),
        }
    }
}

/// Runs `run` (just built, or anywhere before its end) up to the trace's end time and writes the
/// trace to `out` (see the module documentation); returns the run's summary.
pub fn trace<W: Write>(run: &mut ScenarioRun, options: &TraceOptions, out: &mut W) -> Result<RunSummary, TraceError> {
    let end = options.end_time(run.duration())?;
    let legs = run.closed_loop.controller.binding().legs;
    let feet = foot_contacts(run);
    write_header(out, run, options, end)?;
    let mut started = vec![false; run.push_count()];
    let mut fell = false;
    while run.time() < end - 1e-9 && !run.finished() {
        run.step()?;
        write_events(out, run, &mut started, &mut fell)?;
        let t = run.time();
        if t >= options.from - 1e-9 && run.closed_loop.world.step_count() % options.every == 0 {
            write_tick(out, run, &feet)?;
            if options.legs {
                write_legs(out, run, &legs, &feet)?;
            }
            if options.contacts {
                write_contacts(out, run, &feet)?;
            }
            if options.joints {
                write_joints(out, run)?;
            }
            if options.torques {
                write_torque_sources(out, run, &legs)?;
            }
        }
    }
    let summary = run.summary();
    writeln!(out, "# {summary}")?;
    Ok(summary)
}

/// The contact points of the four feet (paper order), `None` for a foot without one.
fn foot_contacts(run: &ScenarioRun) -> [Option<usize>; 4] {
    let bind = run.closed_loop.controller.binding();
    bind.foot_frames.map(|f| run.closed_loop.world.foot_contact(f))
}

/// The header: what is traced and the legend of the tick line.
fn write_header<W: Write>(out: &mut W, run: &ScenarioRun, o: &TraceOptions, end: f64) -> io::Result<()> {
    let dt = run.closed_loop.world.dt();
    writeln!(
        out,
        "# rcf trace {}: every {} steps ({} s) from t = {} s to {end} s",
        run.name(),
        o.every,
        o.every as f64 * dt,
        o.from
    )?;
    writeln!(
        out,
        "# t [s] | base x y z [m] | rpy roll pitch yaw [deg] | v_h true x y, est x y [m/s] | status, trunk, clamp | \
         per leg LF RF LH RH: stance (controller), contact (sim), fz sim / est [N], dyc capture offsets [m] | \
         the sustained push the capture point balances (external acceleration)"
    )
}

/// `#` lines for the pushes that started and the fall, at the tick they happen.
fn write_events<W: Write>(out: &mut W, run: &ScenarioRun, started: &mut [bool], fell: &mut bool) -> io::Result<()> {
    for (i, s) in started.iter_mut().enumerate() {
        if let (false, Some(t)) = (*s, run.push_time(i)) {
            *s = true;
            writeln!(out, "# push {i} starts at t = {t:.3} s")?;
        }
    }
    if let (false, Some(t)) = (*fell, run.fell_at()) {
        *fell = true;
        writeln!(out, "# the robot fell at t = {t:.3} s")?;
    }
    Ok(())
}

/// The tick line.
fn write_tick<W: Write>(out: &mut W, run: &ScenarioRun, feet: &[Option<usize>; 4]) -> io::Result<()> {
    let cl = &run.closed_loop;
    let truth = cl.world.truth();
    let st = &cl.controller.state;
    let (roll, pitch, yaw) = truth.base_orientation.euler_angles();
    let p = truth.base_position;
    let v_h = horizontal_velocity(&truth.base_linear_velocity, yaw);
    let est = st.base_velocity_h;
    let contact = |i: usize| feet[i].map(|k| truth.contacts[k]);
    let flag = |b: bool| if b { '1' } else { '0' };
    let stance: String = st.stance.iter().map(|&b| flag(b)).collect();
    let touching: String = (0..4).map(|i| flag(contact(i).is_some_and(|c| c.touching))).collect();
    let clamped = cl.last.is_some_and(|o| o.ik_clamped);
    write!(
        out,
        "t {:8.3} | base {:+7.3} {:+7.3} {:+7.3} | rpy {:+6.1} {:+6.1} {:+6.1} | v_h {:+6.3} {:+6.3} est {:+6.3} {:+6.3} \
         | {:<11} trunk {} clamp {} | stance {stance} contact {touching} | fz",
        run.time(),
        p.x,
        p.y,
        p.z,
        roll.to_degrees(),
        pitch.to_degrees(),
        yaw.to_degrees(),
        v_h[0],
        v_h[1],
        est.x,
        est.y,
        status_name(st.reported_status()),
        flag(st.trunk_active),
        flag(clamped),
    )?;
    for i in 0..4 {
        write!(out, " {:4.0}", contact(i).map_or(0.0, |c| c.force.z))?;
    }
    write!(out, " est")?;
    for f in st.foot_force_z {
        write!(out, " {f:4.0}")?;
    }
    write!(out, " | dyc")?;
    for d in st.capture_offsets {
        write!(out, " {d:+6.3}")?;
    }
    let d = st.disturbance;
    write!(out, " | push est ax {:+5.2} ay {:+5.2} [m/s²] α {:+5.2} [rad/s²]", d.x, d.y, d.z)?;
    writeln!(out)
}

/// `(x, y, z)` with `decimals` decimals and a sign.
fn vec3(v: &Vector3<f64>, decimals: usize) -> String {
    format!("({:+.*} {:+.*} {:+.*})", decimals, v.x, decimals, v.y, decimals, v.z)
}

/// Leg `i`'s three entries of a vector of the twelve joints.
/// Leg `i`'s (paper order) values from 12 joint values in the model's order.
fn leg_of(run: &ScenarioRun, v: &[f64], i: usize) -> [f64; 3] {
    run.closed_loop.controller.binding().leg_values(v, i)
}

/// The true joint positions and velocities (the twelve actuated joints).
fn true_joints(run: &ScenarioRun) -> (&[f64], &[f64]) {
    let w = &run.closed_loop.world;
    (&w.q()[coords::config::JOINTS], &w.v()[coords::dynamics::JOINTS])
}

/// `legs`: the estimated ground plane's slopes and the trunk attitude it asks for
/// ([`rcf_control::ground_plane`]); per leg, foot position and velocity (base frame, from the true
/// joints) against the targets (from the controller's desired joints), the filter's `z_td` and
/// height, the stumble reflex's offset (and `STRIKE` on a side strike), the estimated foot force
/// (world), the simulated foot force (world) and slip.
fn write_legs<W: Write>(
    out: &mut W,
    run: &ScenarioRun,
    legs: &[LegGeometry; 4],
    feet: &[Option<usize>; 4],
) -> io::Result<()> {
    let Some(o) = run.closed_loop.last else { return Ok(()) };
    let (q, qd) = true_joints(run);
    let truth = run.closed_loop.world.truth();
    let st = &run.closed_loop.controller.state;
    let (g, (roll, pitch)) = (st.ground.slope, st.ground.attitude());
    // `+ 0.0` turns a −0 (the pitch of a level plane is −atan 0) into +0.
    let deg = |a: f64| a.to_degrees() + 0.0;
    writeln!(
        out,
        "    ground plane slope x {:+.1}° y {:+.1}° | trunk attitude target roll {:+.1}° pitch {:+.1}°",
        deg(g.x.atan()),
        deg(g.y.atan()),
        deg(roll),
        deg(pitch)
    )?;
    for (i, leg) in legs.iter().enumerate() {
        let (qi, qdi) = (leg_of(run, q, i), leg_of(run, qd, i));
        let (qt, qdt) = (leg_of(run, &o.q_des, i), leg_of(run, &o.qd_des, i));
        let vel = leg.jacobian(&qi) * Vector3::from(qdi);
        let vel_target = leg.jacobian(&qt) * Vector3::from(qdt);
        let f = &st.filters[i];
        write!(
            out,
            "    {} foot {} target {} m | vel {} target {} m/s | z_td {:+.3} filter z {:+.3} m | reflex {} m{} est {} N",
            LEG_NAMES[i],
            vec3(&leg.forward(&qi), 3),
            vec3(&leg.forward(&qt), 3),
            vec3(&vel, 2),
            vec3(&vel_target, 2),
            f.z_td,
            f.pos.z,
            vec3(&st.stumble[i].offset, 3),
            if st.strike[i] { " STRIKE" } else { "" },
            vec3(&st.foot_force[i], 0)
        )?;
        match feet[i].map(|k| truth.contacts[k]) {
            Some(c) => writeln!(out, " | force {} N slip {}", vec3(&c.force, 0), u8::from(c.slipping))?,
            None => writeln!(out)?,
        }
    }
    Ok(())
}

/// The ground's moment about the vertical through the centre of mass `com` \[N·m\] from the
/// simulated contacts, and the largest one friction `mu` allows them with their normal forces,
/// `μ Σ f_n r` (`r` each point's horizontal distance from `com`): how much of its yaw grip the
/// robot uses (ground truth, for a trace only).
pub fn ground_yaw_moment(contacts: &[rcf_sim::ContactState], com: &Vector3<f64>, mu: f64) -> (f64, f64) {
    contacts.iter().filter(|c| c.touching).fold((0.0, 0.0), |(m, cap), c| {
        let r = c.point - com;
        (m + r.x * c.force.y - r.y * c.force.x, cap + mu * c.normal_force * r.x.hypot(r.y))
    })
}

/// `contacts`: the simulated contact points in world — the four feet always (a negative
/// penetration is the clearance), every other point while it touches.
fn write_contacts<W: Write>(out: &mut W, run: &ScenarioRun, feet: &[Option<usize>; 4]) -> io::Result<()> {
    let w = &run.closed_loop.world;
    let contacts = &w.truth().contacts;
    for (k, (point, c)) in w.contact_points().iter().zip(contacts).enumerate() {
        if !(c.touching || feet.contains(&Some(k))) {
            continue;
        }
        writeln!(
            out,
            "    contact {} at {} m pen {:+.4} m normal force {:.0} N force {} N slip {}",
            point.link,
            vec3(&c.point, 3),
            c.penetration,
            c.normal_force,
            vec3(&c.force, 0),
            u8::from(c.slipping)
        )?;
    }
    let (moment, capacity) = ground_yaw_moment(contacts, &w.truth().com, w.config().contact.friction);
    writeln!(
        out,
        "    ground yaw moment about the CoM {moment:+.0} N·m; friction allows at most μ Σ f_n r = {capacity:.0} N·m"
    )?;
    Ok(())
}

/// `joints`: true positions, tracking errors (target − true) \[rad\] and the torques \[N·m\] of
/// the twelve joints, legs LF RF LH RH × HAA HFE KFE.
fn write_joints<W: Write>(out: &mut W, run: &ScenarioRun) -> io::Result<()> {
    let Some(o) = run.closed_loop.last else { return Ok(()) };
    let (q, _) = true_joints(run);
    let row = |out: &mut W, label: &str, values: &mut dyn Iterator<Item = f64>, decimals: usize| {
        write!(out, "    {label:<6}")?;
        for v in values {
            write!(out, " {v:+7.*}", decimals)?;
        }
        writeln!(out)
    };
    row(out, "q", &mut q.iter().copied(), 3)?;
    row(out, "q_err", &mut o.q_des.iter().zip(q).map(|(d, a)| d - a), 3)?;
    row(out, "tau", &mut o.tau.iter().copied(), 1)
}

/// `torques`: per stance leg, the foot force (base frame) each torque source asks for,
/// `f = (Jᵀ)⁻¹ τ` with the leg Jacobian at the true joints: the inverse-dynamics feed-forward,
/// the trunk controller, the joint PD.
fn write_torque_sources<W: Write>(out: &mut W, run: &ScenarioRun, legs: &[LegGeometry; 4]) -> io::Result<()> {
    let st = &run.closed_loop.controller.state;
    let (q, _) = true_joints(run);
    let parts = &st.torque_parts;
    for (i, leg) in legs.iter().enumerate() {
        if !st.stance[i] {
            continue;
        }
        let Some(inv) = leg.jacobian(&leg_of(run, q, i)).transpose().try_inverse() else {
            writeln!(out, "    {} singular leg Jacobian", LEG_NAMES[i])?;
            continue;
        };
        write!(out, "    {} force on the ground asked for by", LEG_NAMES[i])?;
        for (name, tau) in [("feed-forward", &parts.feed_forward), ("trunk", &parts.trunk), ("pd", &parts.pd)] {
            write!(out, " {name} {}", vec3(&(inv * Vector3::from(coords::leg_values(tau, i))), 0))?;
        }
        writeln!(out, " N")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rcf_sim::ContactState;

    #[test]
    fn the_ground_yaw_moment_is_taken_about_the_com_and_counts_touching_points_only() {
        let com = Vector3::new(1.0, 2.0, 0.5);
        let at = |x: f64, y: f64, f: Vector3<f64>, touching: bool| ContactState {
            touching,
            force: f,
            normal_force: f.z,
            point: com + Vector3::new(x, y, -0.5),
            ..ContactState::default()
        };
        let contacts = [
            // 0.5 m ahead pushing left: +50 N·m; 0.4 m to the left pushing forward: −40 N·m.
            at(0.5, 0.0, Vector3::new(0.0, 100.0, 300.0), true),
            at(0.0, 0.4, Vector3::new(100.0, 0.0, 200.0), true),
            at(3.0, 0.0, Vector3::new(0.0, 1000.0, 1000.0), false),
        ];
        let (m, cap) = ground_yaw_moment(&contacts, &com, 0.8);
        assert!((m - 10.0).abs() < 1e-12, "{m}");
        assert!((cap - 0.8 * (300.0 * 0.5 + 200.0 * 0.4)).abs() < 1e-12, "{cap}");
    }
}
