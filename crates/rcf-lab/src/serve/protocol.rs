//! The live page's messages. The page sends JSON text messages ([`Request`]); the server answers
//! each with an [`Reply`] (`ack` or `error`) and streams samples as binary messages (the
//! [`crate::view::FrameLayout`] of the scene, little-endian `f32`s).

use serde::{Deserialize, Serialize};

/// Largest push force or torque the page may ask for \[N or N·m\].
pub const MAX_PUSH: f64 = 2000.0;
/// Longest push \[s\].
pub const MAX_PUSH_DURATION: f64 = 5.0;
/// Largest commanded speed, forward or sideways \[m/s\], and yaw rate \[rad/s\] the page may ask for
/// (the controller refuses commands whose step would not fit the legs).
pub const MAX_DRIVE: f64 = 2.0;

/// The controller switches the page can flip.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Switch {
    /// Capture-point step adjustment (Sec. IV-B).
    PushRecovery,
    /// Kinematic adjustment of the feet (Sec. IV-A).
    KinematicAdjustment,
    /// Adaptive step depth (Sec. III-B; off: the fixed depth).
    AdaptiveStepDepth,
}

/// Which way a push button pushes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PushKind {
    /// A force at the trunk origin along the trunk's heading-frame y axis (positive: to the
    /// left) \[N\].
    Lateral,
    /// A torque about the world z axis (positive: counter-clockwise seen from above) \[N·m\].
    Yaw,
}

/// A message from the page.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Request {
    /// The commanded velocities (horizontal frame): forward and lateral \[m/s\], yaw rate \[rad/s\].
    /// Starts walking if any is non-zero.
    Drive {
        /// Forward \[m/s\].
        vx: f64,
        /// Lateral, to the left \[m/s\].
        vy: f64,
        /// Yaw rate \[rad/s\].
        yaw_rate: f64,
    },
    /// Walk (`true`) or stand (`false`).
    Walk {
        /// Walking.
        on: bool,
    },
    /// The gait: `trot`, `walk`, `pace` or `bound`.
    Gait {
        /// Gait name.
        name: String,
    },
    /// A controller switch on or off.
    Switch {
        /// Which switch.
        name: Switch,
        /// On.
        on: bool,
    },
    /// Push the trunk: `magnitude` \[N or N·m\] for `duration` \[s\], starting at the next step.
    Push {
        /// Lateral force or yaw torque.
        kind: PushKind,
        /// Signed force \[N\] or torque \[N·m\], |magnitude| ≤ [`MAX_PUSH`].
        magnitude: f64,
        /// In (0, [`MAX_PUSH_DURATION`]] \[s\].
        duration: f64,
    },
    /// Start again: the robot standing at the origin (switches and gait kept).
    Reset {},
}

impl Request {
    /// Parses and range-checks a message; the error says what was wrong.
    pub fn parse(text: &str) -> Result<Request, String> {
        let r: Request = serde_json::from_str(text).map_err(|e| format!("bad message: {e}"))?;
        r.check()?;
        Ok(r)
    }

    /// The range checks that the types do not make.
    fn check(&self) -> Result<(), String> {
        let within = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(format!("bad message: `{name}` must be in [{lo}, {hi}], found {v}"))
            }
        };
        match self {
            Request::Drive { vx, vy, yaw_rate } => {
                within("vx", *vx, -MAX_DRIVE, MAX_DRIVE)?;
                within("vy", *vy, -MAX_DRIVE, MAX_DRIVE)?;
                within("yaw_rate", *yaw_rate, -MAX_DRIVE, MAX_DRIVE)
            }
            Request::Push { magnitude, duration, .. } => {
                within("magnitude", *magnitude, -MAX_PUSH, MAX_PUSH)?;
                if !(duration.is_finite() && *duration > 0.0 && *duration <= MAX_PUSH_DURATION) {
                    return Err(format!(
                        "bad message: `duration` must be in (0, {MAX_PUSH_DURATION}] s, found {duration}"
                    ));
                }
                Ok(())
            }
            Request::Gait { name } => rcf_control::cpg::Gait::from_name(name)
                .map(|_| ())
                .map_err(|_| format!("bad message: unknown gait `{name}` (trot, walk, pace or bound)")),
            Request::Walk { .. } | Request::Switch { .. } | Request::Reset {} => Ok(()),
        }
    }
}

/// A text message to the page.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Reply {
    /// The scene (sent once on connecting), see [`crate::view::Scene`].
    Scene {
        /// The scene.
        scene: serde_json::Value,
        /// The state of the switches and the command.
        settings: Settings,
    },
    /// A request was carried out.
    Ack {
        /// What was done.
        message: String,
        /// The settings now.
        settings: Settings,
    },
    /// A request was refused (nothing changed), or the simulation reset itself.
    Error {
        /// Why.
        message: String,
    },
}

/// What the page can set, as it stands.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Settings {
    /// Walking (or standing).
    pub walk: bool,
    /// Gait name.
    pub gait: &'static str,
    /// Commanded forward, lateral \[m/s\] and yaw rate \[rad/s\].
    pub drive: [f64; 3],
    /// Push recovery on.
    pub push_recovery: bool,
    /// Kinematic adjustment on.
    pub kinematic_adjustment: bool,
    /// Adaptive step depth on.
    pub adaptive_step_depth: bool,
    /// Pushes applied since the start (or the last reset).
    pub pushes: usize,
}

impl Reply {
    /// The message as JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_else(|e| format!("{{\"type\":\"error\",\"message\":\"{e}\"}}"))
    }
}
