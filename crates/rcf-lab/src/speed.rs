//! The speed table (`rcf speed`): HyQ on flat ground commanded one forward velocity with the
//! cadence following the speed ([`rcf_control::cadence`]), and what ground truth measured once the
//! ramped velocity command has reached it: the speed and its tracking error, the largest roll and
//! pitch, the velocity estimate's error, the stance feet's slip, and the cost of transport.

use crate::closed_loop::{hyq_on_flat_ground, is_down, ClosedLoop};
use anyhow::{Context, Result};
use rcf_control::cadence::CadenceMode;
use rcf_control::controller::{Command, ControllerParams};

/// Seconds after the velocity command has reached its target before measuring (the gait settles).
pub const SETTLE_S: f64 = 2.0;

/// What one walk at a commanded speed measured (ground truth; means over the measured window).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedRun {
    /// Commanded forward velocity \[m/s\].
    pub commanded: f64,
    /// The cadence walked: step frequency \[Hz\], duty factor, step height \[m\], step length \[m\].
    pub cadence: [f64; 4],
    /// The trunk fell.
    pub fell: bool,
    /// Seconds measured.
    pub measured: f64,
    /// Mean true forward velocity in the horizontal frame (along the trunk's heading, which the
    /// command is given in) \[m/s\].
    pub speed: f64,
    /// Heading change over the measured window \[deg\] (there is no heading control).
    pub yaw_drift: f64,
    /// Largest |roll| and |pitch| over the whole walk \[deg\].
    pub max_roll_pitch: [f64; 2],
    /// Mean pitch \[deg\] (nose down positive, the trunk's own sign).
    pub mean_pitch: f64,
    /// RMS of the estimated forward velocity less the true one (horizontal frame) \[m/s\].
    pub estimate_rms: f64,
    /// Mean of the estimated forward velocity less the true one \[m/s\].
    pub estimate_bias: f64,
    /// Of the feet's ground-contact time, the fraction they slid (on the friction cone).
    pub slip_fraction: f64,
    /// Cost of transport `∫ Σ|τ q̇| dt / (m g d)`, `d` the distance travelled along x.
    pub cost_of_transport: f64,
}

impl SpeedRun {
    /// The tracking error `(speed − commanded) / commanded`.
    pub fn tracking_error(&self) -> f64 {
        (self.speed - self.commanded) / self.commanded
    }
}

/// The command of a speed run: a trot at `v` forward with the cadence following the speed.
pub fn speed_command(v: f64) -> Command {
    Command { walk: true, forward_velocity: v, cadence: CadenceMode::FromSpeed, ..Command::default() }
}

/// Sums over the measured window of [`speed_run`].
#[derive(Default)]
struct Window {
    n: usize,
    start: Option<(f64, f64, f64)>,
    forward: f64,
    pitch: f64,
    est_err: f64,
    est_err_sq: f64,
    touching: usize,
    slipping: usize,
    energy: f64,
}

/// The heading hold's gain of the speed runs \[1/s\] ([`ControllerParams::heading_gain`]): a
/// heading error is halved in about 0.7 s, slower than a stride (0.33–0.6 s).
pub const HEADING_GAIN: f64 = 1.0;

/// HyQ stands 2 s, then walks `walk_time` seconds commanded `v` forward ([`speed_command`]);
/// measured from [`SETTLE_S`] after the ramped velocity command reached `v` to the end.
pub fn speed_run(v: f64, walk_time: f64) -> Result<SpeedRun> {
    anyhow::ensure!(v.is_finite() && v > 0.0, "speed: expected a commanded velocity > 0, found {v}");
    let mut cl =
        hyq_on_flat_ground(ControllerParams { heading_gain: Some(HEADING_GAIN), ..ControllerParams::default() })?;
    cl.run_and_measure(2.0, 2.0)?;
    cl.controller.set_command(speed_command(v)).context("speed command")?;
    let (t_end, feet, dt) = (cl.world.time() + walk_time, cl.foot_contacts(), cl.world.dt());
    let weight = cl.world.model().total_mass() * cl.world.model().gravity.norm();
    let (mut w, mut fell, mut max_rp, mut reached) = (Window::default(), false, [0.0f64; 2], None);
    while cl.world.time() < t_end - 1e-12 {
        cl.step()?;
        let t = cl.world.truth();
        let (roll, pitch, yaw) = t.base_orientation.euler_angles();
        max_rp = [max_rp[0].max(roll.abs()), max_rp[1].max(pitch.abs())];
        if is_down(t, t.base_position.z, cl.fall_height) {
            fell = true;
            break;
        }
        let time = cl.world.time();
        if reached.is_none() && cl.controller.state.velocity_command.x >= v - 1e-9 {
            reached = Some(time);
        }
        if reached.map_or(true, |r| time < r + SETTLE_S) {
            continue;
        }
        let true_forward = yaw.cos() * t.base_linear_velocity.x + yaw.sin() * t.base_linear_velocity.y;
        w.start.get_or_insert((t.base_position.x, time, yaw));
        w.n += 1;
        w.pitch += pitch;
        w.forward += true_forward;
        let e = cl.controller.state.base_velocity_h.x - true_forward;
        (w.est_err, w.est_err_sq) = (w.est_err + e, w.est_err_sq + e * e);
        for &c in &feet {
            let s = &t.contacts[c];
            w.touching += s.touching as usize;
            w.slipping += (s.touching && s.slipping) as usize;
        }
        w.energy += joint_power(&cl) * dt;
    }
    Ok(summarise(&cl, v, fell, max_rp, &w, weight))
}

/// `Σ |τ_j q̇_j|` over the actuated joints at the last tick \[W\] (the applied torques, true rates).
fn joint_power(cl: &ClosedLoop) -> f64 {
    let t = cl.world.truth();
    let v = cl.world.v();
    let n = t.joint_torque.len();
    t.joint_torque.iter().zip(&v[v.len() - n..]).map(|(tau, qd)| (tau * qd).abs()).sum()
}

fn summarise(cl: &ClosedLoop, v: f64, fell: bool, max_rp: [f64; 2], w: &Window, weight: f64) -> SpeedRun {
    let c = cl.controller.command();
    let step_length = v * c.duty_factor / c.step_frequency_hz;
    let n = w.n.max(1) as f64;
    let (x0, t0, yaw0) = w.start.unwrap_or((0.0, cl.world.time(), 0.0));
    let (distance, measured) = (cl.world.truth().base_position.x - x0, cl.world.time() - t0);
    let yaw_drift = crate::closed_loop::wrap_angle(cl.world.truth().base_orientation.euler_angles().2 - yaw0);
    SpeedRun {
        commanded: v,
        cadence: [c.step_frequency_hz, c.duty_factor, c.step_height, step_length],
        fell,
        measured,
        speed: w.forward / n,
        yaw_drift: yaw_drift.to_degrees(),
        max_roll_pitch: max_rp.map(f64::to_degrees),
        mean_pitch: (w.pitch / n).to_degrees(),
        estimate_rms: (w.est_err_sq / n).sqrt(),
        estimate_bias: w.est_err / n,
        slip_fraction: w.slipping as f64 / w.touching.max(1) as f64,
        cost_of_transport: if distance > 0.0 { w.energy / (weight * distance) } else { f64::NAN },
    }
}

/// The speed table in Markdown, one row per run.
pub fn speed_table(runs: &[SpeedRun]) -> String {
    let mut s = String::from(
        "| V cmd (m/s) | f (Hz) | D_f | H_s (m) | L_s (m) | fell | measured (s) | speed (m/s) | error | yaw drift (deg) | max roll / pitch (deg) | mean pitch (deg) | estimate error RMS / bias (m/s) | slip | CoT |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in runs {
        let [f, d, h, l] = r.cadence;
        s.push_str(&format!(
            "| {:.2} | {f:.3} | {d:.3} | {h:.3} | {l:.3} | {} | {:.1} | {:.3} | {:+.1} % | {:+.1} | {:.1} / {:.1} | {:+.2} | {:.3} / {:+.3} | {:.1} % | {:.2} |\n",
            r.commanded,
            if r.fell { "yes" } else { "no" },
            r.measured,
            r.speed,
            100.0 * r.tracking_error(),
            r.yaw_drift,
            r.max_roll_pitch[0],
            r.max_roll_pitch[1],
            r.mean_pitch,
            r.estimate_rms,
            r.estimate_bias,
            100.0 * r.slip_fraction,
            r.cost_of_transport,
        ));
    }
    s
}

/// The runs of [`speed_run`] at each of `speeds`, in parallel (rayon), in their order.
pub fn speed_runs(speeds: &[f64], walk_time: f64) -> Result<Vec<SpeedRun>> {
    use rayon::prelude::*;
    // Every speed is checked before any runs: a refused one would otherwise end the table after
    // the others' runs, and lose them.
    let controller = rcf_control::controller::Controller::new(rcf_dynamics::hyq::model(), ControllerParams::default())?;
    for &v in speeds {
        anyhow::ensure!(v.is_finite() && v > 0.0, "--speeds: expected commanded velocities > 0, found {v}");
        controller.clone().set_command(speed_command(v)).with_context(|| format!("--speeds: {v} m/s"))?;
    }
    speeds.par_iter().map(|&v| speed_run(v, walk_time).with_context(|| format!("speed run at {v} m/s"))).collect()
}

/// Writes `DIR/speed.md` (the table) and `DIR/speed.svg` (measured against commanded speed, and
/// the cost of transport ×1 m/s on the same axis); returns their paths.
pub fn write_speed_outputs(
    out: &std::path::Path,
    runs: &[SpeedRun],
    walk_time: f64,
) -> Result<Vec<std::path::PathBuf>> {
    crate::output::create_dir(out)?;
    let md = out.join("speed.md");
    let text = format!(
        "# Speed table\n\nHyQ, flat ground, trot, cadence from the speed (rcf_control::cadence); {walk_time} s of walking \
         per speed, measured from {SETTLE_S} s after the ramped command reached its target.\n\n{}",
        speed_table(runs)
    );
    crate::output::write(&md, text.as_bytes())?;
    let ideal: Vec<(f64, f64)> = runs.iter().map(|r| (r.commanded, r.commanded)).collect();
    let measured: Vec<(f64, f64)> = runs.iter().map(|r| (r.commanded, r.speed)).collect();
    let cot: Vec<(f64, f64)> = runs.iter().map(|r| (r.commanded, r.cost_of_transport)).collect();
    let est: Vec<(f64, f64)> = runs.iter().map(|r| (r.commanded, r.estimate_rms)).collect();
    let svg = out.join("speed.svg");
    crate::plot::line_plot(
        &svg,
        "Speed tracking, cost of transport, estimate error",
        "commanded forward velocity [m/s]",
        "[m/s] or [-]",
        &[
            crate::plot::Series { label: "commanded", points: &ideal },
            crate::plot::Series { label: "measured speed [m/s]", points: &measured },
            crate::plot::Series { label: "cost of transport [-]", points: &cot },
            crate::plot::Series { label: "estimate error RMS [m/s]", points: &est },
        ],
    )?;
    Ok(vec![md, svg])
}
