//! Push outcomes over size × diagonal pair, push recovery off and on, while trotting in place
//! (each push from its own warm-up, `rcf_lab::experiments::push_once_with`):
//!
//! `cargo run --release -p rcf-lab --example push_table -- [lateral|yaw|impulse] [OPTIONS]`
//!
//! - `lateral`: 1 s forces (default 100–500 N) at the trunk's side centre; `ok` held, `F` fell;
//! - `yaw`: 1 s torques (default 50–300 N·m); the yaw displacement (`F` before it: fell);
//! - `impulse`: 0.1 s lateral forces giving (default) 10–80 N·s.
//!
//! The options change the controller (`--stiff-stance`, `--no-kinematic-adjustment`, `--pr-gain`,
//! `--kp-stance`, `--no-inverse-dynamics`, `--id-loaded-legs-only`, `--no-yaw-pr`, `--ka-gain`,
//! `--stance-width`, `--rigid-stance`, `--touchdown-confirm`, `--bounce-time`, `--search-depth`,
//! `--sagittal`, `--max-offset`, `--disturbance-tau`),
//! the ground and sensors (`--friction`, `--noise-seed`) or the pushes (`--levels`, `--direction`,
//! `--phase`);
//! `--help` lists them.
use anyhow::Result;
use clap::{Parser, ValueEnum};
use rcf_control::controller::{ControllerParams, StanceModel};
use rcf_control::push_recovery::CaptureModel;
use rcf_lab::experiments::{push_once_with, PushSpec};
use rcf_sim::{SensorConfig, SimConfig};

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Mode {
    Lateral,
    Yaw,
    Impulse,
}

#[derive(Parser)]
#[command(about = "Held or fell over push size × diagonal pair, push recovery off and on")]
struct Args {
    /// The pushes.
    #[arg(value_enum, default_value = "lateral")]
    mode: Mode,
    /// Push sizes: forces [N], torques [N·m] or impulses [N·s] (default per mode).
    #[arg(long, value_delimiter = ',')]
    levels: Option<Vec<f64>>,
    /// Lateral mode: push along this direction [deg] (0 forward, 90 left) at the sweep's point of
    /// the trunk instead of the paper's lateral push.
    #[arg(long, allow_negative_numbers = true)]
    direction: Option<f64>,
    /// The push starts this fraction of the gait cycle after its pair's swing start, in \[0, 1)
    /// (`PushSpec::phase`; default 0, the paper's swing start).
    #[arg(long, default_value_t = 0.0)]
    phase: f64,
    /// The stiff-stance capture point instead of the paper's.
    #[arg(long)]
    stiff_stance: bool,
    /// Kinematic adjustment off.
    #[arg(long)]
    no_kinematic_adjustment: bool,
    /// Kinematic adjustment gain.
    #[arg(long)]
    ka_gain: Option<f64>,
    /// Scale of the push-recovery offsets.
    #[arg(long, default_value_t = 1.0)]
    pr_gain: f64,
    /// The capture offsets' clamp [m] (`PushRecoveryParams::max_offset`; default 0.25).
    #[arg(long)]
    max_offset: Option<f64>,
    /// The time constant of the sustained-push estimate [s]
    /// (`PushRecoveryParams::disturbance_tau`; default 0.2; 0: the paper's velocity-only capture
    /// point).
    #[arg(long)]
    disturbance_tau: Option<f64>,
    /// Push recovery without its yaw term.
    #[arg(long)]
    no_yaw_pr: bool,
    /// Push recovery without the stance's balance of the sustained yaw torque
    /// (`PushRecoveryParams::stance_yaw_balance`; the yaw capture point keeps its sustained-push
    /// term instead).
    #[arg(long)]
    no_stance_yaw_balance: bool,
    /// Stance joint P gain [N·m/rad].
    #[arg(long)]
    kp_stance: Option<f64>,
    /// No inverse dynamics (joint PD only).
    #[arg(long)]
    no_inverse_dynamics: bool,
    /// The inverse dynamics' contact set: only the planned-stance legs whose foot is loaded
    /// (`ControllerParams::id_loaded_legs_only`).
    #[arg(long)]
    id_loaded_legs_only: bool,
    /// Ground friction coefficient.
    #[arg(long)]
    friction: Option<f64>,
    /// Typical sensor noise with this seed.
    #[arg(long)]
    noise_seed: Option<u64>,
    /// Lateral distance of the ellipse origins from the trunk's centre line [m]
    /// (`ControllerParams::stance_width`; default 0.33, the SRDF's splayed stance; 0.207 puts the
    /// feet under the hips, the narrow stance).
    #[arg(long)]
    stance_width: Option<f64>,
    /// The rigid stance model in the inverse dynamics (`StanceModel::Rigid`: zero trunk
    /// acceleration) instead of the paper's pendulum.
    #[arg(long)]
    rigid_stance: bool,
    /// Touchdown confirmation window [s] (`TouchdownParams::confirm_time`).
    #[arg(long)]
    touchdown_confirm: Option<f64>,
    /// False-touchdown window [s] (`TouchdownParams::bounce_time`).
    #[arg(long)]
    bounce_time: Option<f64>,
    /// Keep going down below −0.4 H_s this far under the primitive [m]
    /// (`FilterParams::search_depth`; the notes' lab rule is 0.005).
    #[arg(long)]
    search_depth: Option<f64>,
    /// The sagittal capture point for the swing legs, clamped to ±this [m]
    /// (`PushRecoveryParams::sagittal_max_offset`; default: the workspace alone; the lab's ±0.2 m
    /// in x).
    #[arg(long)]
    sagittal: Option<f64>,
    /// Keep the capture steps inside the legs' workspace with every joint this far inside its
    /// limits [rad] (`PushRecoveryParams::workspace_margin`; negative: off, which needs
    /// `--sagittal`).
    #[arg(long, allow_negative_numbers = true)]
    workspace_margin: Option<f64>,
}

impl Args {
    fn params(&self, push_recovery: bool) -> ControllerParams {
        let mut p = ControllerParams::default();
        p.push_recovery.enabled = push_recovery;
        p.kinematic_adjustment = !self.no_kinematic_adjustment;
        if self.stiff_stance {
            p.push_recovery.model = CaptureModel::StiffStance;
        }
        p.push_recovery.gain = self.pr_gain;
        if let Some(k) = self.kp_stance {
            p.kp_stance = k;
        }
        p.inverse_dynamics = !self.no_inverse_dynamics;
        p.id_loaded_legs_only = self.id_loaded_legs_only;
        if self.no_yaw_pr {
            p.push_recovery.yaw_lever = Some(0.0);
        }
        p.push_recovery.stance_yaw_balance = !self.no_stance_yaw_balance;
        if let Some(k) = self.ka_gain {
            p.kinematic_adjustment_gain = k;
        }
        if let Some(w) = self.stance_width {
            p.stance_width = w;
        }
        if self.rigid_stance {
            p.stance_model = StanceModel::Rigid;
        }
        if let Some(t) = self.touchdown_confirm {
            p.touchdown.confirm_time = t;
        }
        if let Some(t) = self.bounce_time {
            p.touchdown.bounce_time = t;
        }
        if let Some(d) = self.search_depth {
            p.filter.search_depth = Some(d);
        }
        if let Some(t) = self.disturbance_tau {
            p.push_recovery.disturbance_tau = (t > 0.0).then_some(t);
        }
        if let Some(m) = self.max_offset {
            p.push_recovery.max_offset = m;
        }
        if let Some(x) = self.sagittal {
            p.push_recovery.sagittal_max_offset = Some(x);
        }
        if let Some(m) = self.workspace_margin {
            p.push_recovery.workspace_margin = (m >= 0.0).then_some(m);
        }
        p
    }

    fn sim_config(&self) -> SimConfig {
        let mut cfg = SimConfig::default();
        if let Some(mu) = self.friction {
            cfg.contact.friction = mu;
        }
        if let Some(seed) = self.noise_seed {
            cfg.sensors = SensorConfig::typical();
            cfg.seed = seed;
        }
        cfg
    }

    fn push(&self, size: f64) -> PushSpec {
        let spec = match (self.mode, self.direction) {
            (Mode::Yaw, _) => PushSpec::yaw(size),
            (Mode::Impulse, _) => PushSpec { duration: 0.1, ..PushSpec::lateral(size / 0.1) },
            (Mode::Lateral, Some(d)) => PushSpec::along(size, d),
            (Mode::Lateral, None) => PushSpec::lateral(size),
        };
        PushSpec { phase: self.phase, ..spec }
    }

    fn levels(&self) -> Vec<f64> {
        match (&self.levels, self.mode) {
            (Some(l), _) => l.clone(),
            (None, Mode::Yaw) => vec![50.0, 100.0, 150.0, 200.0, 300.0],
            (None, Mode::Impulse) => (1..=8).map(|k| 10.0 * k as f64).collect(),
            (None, Mode::Lateral) => (2..=10).map(|k| 50.0 * k as f64).collect(),
        }
    }
}

fn main() -> Result<()> {
    let a = Args::parse();
    for pr in [false, true] {
        for pair in [0usize, 1] {
            let mut row = format!("PR {pr:5} pair {pair}:");
            for f in a.levels() {
                let o = push_once_with(a.params(pr), a.sim_config(), &PushSpec { pair_leg: pair, ..a.push(f) }, false)?;
                let mark = if o.fell { "F" } else { "ok" };
                row += &match a.mode {
                    Mode::Yaw => {
                        format!(" {f}:{}{:.0}°", if o.fell { "F" } else { "" }, o.yaw_displacement.to_degrees())
                    }
                    Mode::Impulse => format!(" {f}N·s:{mark}"),
                    Mode::Lateral => format!(" {f}:{mark}"),
                };
            }
            println!("{row}");
        }
    }
    Ok(())
}
