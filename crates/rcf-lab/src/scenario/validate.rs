//! Range and combination checks of a deserialised [`Scenario`] (serde has already checked names
//! and types); each error names the dotted key and its line.

use super::error::fmt_num;
use super::schema::{DisturbanceSpec, SensorFaultKind, TerrainKind};
use super::{Scenario, ScenarioError};
use rcf_control::controller::{DUTY_FACTOR_RANGE, STEP_FREQUENCY_RANGE_HZ};
use rcf_sim::terrain::{RoughConfig, TerrainError};
use rcf_sim::SimConfig;

/// Most entries of `gait.schedule` (one a second over the longest run is 3600).
pub const MAX_SCHEDULE_ENTRIES: usize = 10_000;
/// Largest |`terrain.height`| \[m\].
pub const MAX_TERRAIN_HEIGHT_M: f64 = 100.0;
/// Tallest box of a `boxes` terrain \[m\] (the robot starts on the highest ground under its feet;
/// a box far taller than the robot is a wall, not terrain to walk on).
pub const MAX_BOX_HEIGHT_M: f64 = 2.0;

impl Scenario {
    /// Checks every value's range and the combinations of keys (done by [`Scenario::parse`] and
    /// [`Scenario::build`]; call it again after changing fields in code).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if let Some(n) = &self.name {
            let ok = !n.is_empty() && n.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c));
            if !ok || n.starts_with('.') {
                return Err(self.err("name", "a file-name-safe name (letters, digits, _ - .)", format!("{n:?}")));
            }
        }
        let d = self.duration;
        self.check("duration", d, d > 0.0 && d <= 3600.0, "a duration in (0, 3600] s")?;
        self.validate_robot()?;
        self.validate_terrain()?;
        self.validate_gait()?;
        for (i, dist) in self.disturbances.iter().enumerate() {
            self.validate_disturbance(i, dist)?;
        }
        self.validate_controller()?;
        self.validate_sensors()?;
        let iv = self.log.interval;
        let dt = SimConfig::default().dt;
        self.check("log.interval", iv, iv >= dt - 1e-12, &format!("an interval ≥ the time step ({dt} s)"))?;
        Ok(())
    }

    /// Every push and sensor fault the file defines starts before the end of its run (checked by
    /// [`Scenario::parse`] on the file as written, not after a shorter `--duration` is set in
    /// code): one that starts later would never act, and the run would look like it held it.
    pub(super) fn check_starts_within_duration(&self) -> Result<(), ScenarioError> {
        let d = self.duration;
        let expected = format!("a time before the end of the run (duration = {} s)", fmt_num(d));
        for (i, dist) in self.disturbances.iter().enumerate() {
            let (key, t) = match (dist.at, dist.after) {
                (Some(t), _) => ("at", t),
                (None, Some(t)) => ("after", t),
                (None, None) => continue,
            };
            self.check(&format!("disturbance[{i}].{key}"), t, t < d, &expected)?;
        }
        for (i, f) in self.sensors.fault.iter().enumerate() {
            self.check(&format!("sensors.fault[{i}].at"), f.at, f.at < d, &expected)?;
        }
        Ok(())
    }

    fn validate_robot(&self) -> Result<(), ScenarioError> {
        let r = &self.robot;
        if [r.model.is_some(), r.urdf.is_some(), r.name.is_some()].iter().filter(|&&x| x).count() > 1 {
            let key = if r.name.is_some() { "robot.name" } else { "robot.urdf" };
            return Err(self.err(key, "one of `model`, `urdf` or `name`", "more than one"));
        }
        Ok(())
    }

    fn validate_terrain(&self) -> Result<(), ScenarioError> {
        let t = &self.terrain;
        let kind = t.kind;
        let allowed: &[&str] = match kind {
            TerrainKind::Flat => &[],
            TerrainKind::Incline => &["roll", "pitch"],
            TerrainKind::Boxes => &["boxes"],
            TerrainKind::Rough => &[
                "seed",
                "x_min",
                "x_max",
                "y_min",
                "y_max",
                "width_min",
                "width_max",
                "height_min",
                "height_max",
                "coverage",
            ],
        };
        let given = [
            ("roll", t.roll.is_some()),
            ("pitch", t.pitch.is_some()),
            ("boxes", t.boxes.is_some()),
            ("seed", t.seed.is_some()),
            ("x_min", t.x_min.is_some()),
            ("x_max", t.x_max.is_some()),
            ("y_min", t.y_min.is_some()),
            ("y_max", t.y_max.is_some()),
            ("width_min", t.width_min.is_some()),
            ("width_max", t.width_max.is_some()),
            ("height_min", t.height_min.is_some()),
            ("height_max", t.height_max.is_some()),
            ("coverage", t.coverage.is_some()),
        ];
        for (k, g) in given {
            if g && !allowed.contains(&k) {
                let mut keys = vec!["kind", "height"];
                keys.extend_from_slice(allowed);
                return Err(self.err(
                    &format!("terrain.{k}"),
                    format!("a key of a `kind = \"{}\"` terrain ({})", kind.name(), keys.join(", ")),
                    format!("`{k}`"),
                ));
            }
        }
        let fin = |k: &str, v: Option<f64>| match v {
            Some(x) => self.check(&format!("terrain.{k}"), x, true, "a finite number"),
            None => Ok(()),
        };
        fin("height", t.height)?;
        if let Some(h) = t.height {
            let m = MAX_TERRAIN_HEIGHT_M;
            self.check("terrain.height", h, h.abs() <= m, &format!("a height in [-{m}, {m}] m"))?;
        }
        let half_pi = std::f64::consts::FRAC_PI_2;
        for (k, v) in [("roll", t.roll), ("pitch", t.pitch)] {
            if let Some(a) = v {
                self.check(&format!("terrain.{k}"), a, a.abs() < half_pi, "an angle with |angle| < π/2 rad")?;
            }
        }
        if kind == TerrainKind::Boxes && t.boxes.is_none() {
            return Err(self.err("terrain", "a `boxes` list for `kind = \"boxes\"`", "no `boxes`"));
        }
        for (i, b) in t.boxes.iter().flatten().enumerate() {
            for (k, r) in [("x", b.x), ("y", b.y)] {
                let key = format!("terrain.boxes[{i}].{k}");
                for v in r {
                    self.check(&key, v, true, "finite numbers")?;
                }
                if r[0] >= r[1] {
                    return Err(self.err(&key, "[min, max] with min < max", format!("[{}, {}]", r[0], r[1])));
                }
            }
            let key = format!("terrain.boxes[{i}].height");
            let m = MAX_BOX_HEIGHT_M;
            self.check(&key, b.height, b.height > 0.0 && b.height <= m, &format!("a height in (0, {m}] m"))?;
        }
        if kind == TerrainKind::Rough {
            self.rough_config().validate().map_err(|e| self.terrain_err(e))?;
        }
        Ok(())
    }

    /// The rough terrain's parameters: [`RoughConfig::default`] where the file says nothing.
    pub(super) fn rough_config(&self) -> RoughConfig {
        let t = &self.terrain;
        let d = RoughConfig::default();
        RoughConfig {
            x_min: t.x_min.unwrap_or(d.x_min),
            x_max: t.x_max.unwrap_or(d.x_max),
            y_min: t.y_min.unwrap_or(d.y_min),
            y_max: t.y_max.unwrap_or(d.y_max),
            base: t.height.unwrap_or(d.base),
            width_min: t.width_min.unwrap_or(d.width_min),
            width_max: t.width_max.unwrap_or(d.width_max),
            height_min: t.height_min.unwrap_or(d.height_min),
            height_max: t.height_max.unwrap_or(d.height_max),
            coverage: t.coverage.unwrap_or(d.coverage),
        }
    }

    /// A terrain error of the simulator as an error at the terrain key it is about.
    pub(super) fn terrain_err(&self, e: TerrainError) -> ScenarioError {
        let TerrainError::InvalidParameter { field, expected, found } = &e else {
            return self.err("terrain", "a valid terrain", e.to_string());
        };
        let field = match field.as_str() {
            "base" => "height",
            // Too many obstacles: blame the coverage only if the file sets it, else the region.
            "coverage" if self.terrain.coverage.is_none() && expected.starts_with("at most") => {
                let c = self.rough_config();
                let region = format!(
                    "the region x [{:e}, {:e}] m × y [{:e}, {:e}] m at the default coverage {}",
                    c.x_min, c.x_max, c.y_min, c.y_max, c.coverage
                );
                return self.err("terrain", format!("a region of {expected}"), region);
            }
            f => f,
        };
        self.err(&format!("terrain.{field}"), expected.clone(), found.clone())
    }

    fn validate_gait(&self) -> Result<(), ScenarioError> {
        let g = &self.gait;
        // The robot's upper bounds of the frequency and the step height are checked when the
        // scenario is built (the controller's command check, scaled to the robot).
        if let Some(f) = g.step_frequency_hz {
            let f0 = STEP_FREQUENCY_RANGE_HZ[0];
            self.check("gait.step_frequency_hz", f, f >= f0, &format!("a frequency ≥ {f0} Hz"))?;
        }
        let df = g.duty_factor;
        let [d0, d1] = DUTY_FACTOR_RANGE;
        self.check("gait.duty_factor", df, df >= d0 && df <= d1, &format!("a number in [{d0}, {d1}]"))?;
        if g.schedule.len() > MAX_SCHEDULE_ENTRIES {
            return Err(self.err(
                "gait.schedule",
                format!("at most {MAX_SCHEDULE_ENTRIES} entries"),
                format!("{} entries", g.schedule.len()),
            ));
        }
        if let Some(h) = g.step_height {
            self.check("gait.step_height", h, h > 0.0, "a height > 0 m")?;
        }
        let mut last = 0.0;
        for (i, c) in g.schedule.iter().enumerate() {
            let key = format!("gait.schedule[{i}].at");
            self.check(&key, c.at, c.at >= 0.0, "a time ≥ 0 s")?;
            if c.at < last {
                return Err(self.err(&key, format!("a time ≥ the previous entry's ({last} s)"), fmt_num(c.at)));
            }
            last = c.at;
            for (k, v) in [("vx", c.vx), ("vy", c.vy), ("yaw_rate", c.yaw_rate)] {
                self.check(&format!("gait.schedule[{i}].{k}"), v, true, "a finite number")?;
            }
        }
        Ok(())
    }

    fn validate_disturbance(&self, i: usize, d: &DisturbanceSpec) -> Result<(), ScenarioError> {
        let k = |s: &str| format!("disturbance[{i}].{s}");
        match (d.force, d.torque) {
            (Some(_), Some(_)) => return Err(self.err(&k("torque"), "either `force` or `torque`, not both", "both")),
            (None, None) => {
                return Err(self.err(&format!("disturbance[{i}]"), "a `force` or a `torque`", "neither"));
            }
            _ => {}
        }
        if d.torque.is_some() && d.point.is_some() {
            return Err(self.err(&k("point"), "no `point` with a pure `torque`", "a point"));
        }
        for (name, v) in [("force", d.force), ("torque", d.torque), ("point", d.point)] {
            for x in v.into_iter().flatten() {
                self.check(&k(name), x, true, "finite numbers")?;
            }
        }
        match (d.at, d.at_swing_start) {
            (Some(_), Some(_)) => {
                return Err(self.err(&k("at_swing_start"), "either `at` or `at_swing_start`, not both", "both"));
            }
            (None, None) => {
                return Err(self.err(&format!("disturbance[{i}]"), "a start: `at` or `at_swing_start`", "neither"));
            }
            (Some(t), None) => {
                self.check(&k("at"), t, t >= 0.0, "a time ≥ 0 s")?;
                if d.after.is_some() {
                    return Err(self.err(&k("after"), "`after` only with `at_swing_start`", "`after` with `at`"));
                }
            }
            (None, Some(_)) => {
                if let Some(a) = d.after {
                    self.check(&k("after"), a, a >= 0.0, "a time ≥ 0 s")?;
                }
            }
        }
        self.check(&k("duration"), d.duration, d.duration > 0.0, "a duration > 0 s")
    }

    fn validate_sensors(&self) -> Result<(), ScenarioError> {
        let s = &self.sensors;
        if let Some(k) = s.noise_scale {
            self.check("sensors.noise_scale", k, (0.0..=1000.0).contains(&k), "a scale in [0, 1000]")?;
        }
        if let Some(b) = s.encoder_bias {
            self.check("sensors.encoder_bias", b, b.abs() <= 1.0, "a bias in [-1, 1] rad")?;
        }
        for (key, d) in [("sensors.encoder_delay", s.encoder_delay), ("sensors.imu_delay", s.imu_delay)] {
            if let Some(n) = d.filter(|&n| n > 100) {
                return Err(self.err(key, "a delay of at most 100 steps", n.to_string()));
            }
        }
        if s.fault.len() > 1000 {
            return Err(self.err("sensors.fault", "at most 1000 faults", format!("{} faults", s.fault.len())));
        }
        for (i, f) in s.fault.iter().enumerate() {
            let k = |n: &str| format!("sensors.fault[{i}].{n}");
            self.check(&k("at"), f.at, f.at >= 0.0, "a time ≥ 0 s")?;
            self.check(&k("duration"), f.duration, f.duration > 0.0, "a duration > 0 s")?;
            let needs_value =
                matches!(f.kind, SensorFaultKind::Offset | SensorFaultKind::Noise | SensorFaultKind::ImuRate);
            match (needs_value, f.value) {
                (true, None) => {
                    return Err(self.err(&format!("sensors.fault[{i}]"), "a `value` for this kind", "none"))
                }
                (false, Some(_)) => return Err(self.err(&k("value"), "no `value` for this kind", "a value")),
                (true, Some(v)) => self.check(&k("value"), v, true, "a finite number")?,
                (false, None) => {}
            }
        }
        Ok(())
    }

    fn validate_controller(&self) -> Result<(), ScenarioError> {
        let c = &self.controller;
        if let Some(w) = c.stance_width {
            self.check("controller.stance_width", w, w > 0.0 && w <= 0.5, "a width in (0, 0.5] m")?;
        }
        if let Some(x) = c.push_recovery_sagittal_offset {
            self.check("controller.push_recovery_sagittal_offset", x, x > 0.0 && x <= 0.5, "an offset in (0, 0.5] m")?;
        }
        if let Some(m) = c.push_recovery_workspace_margin {
            self.check(
                "controller.push_recovery_workspace_margin",
                m,
                (0.0..=0.5).contains(&m),
                "a margin in [0, 0.5] rad",
            )?;
        }
        let non_negative = [
            ("controller.push_recovery_gain", c.push_recovery_gain),
            ("controller.push_recovery_yaw_lever", c.push_recovery_yaw_lever),
            ("controller.kinematic_adjustment_gain", c.kinematic_adjustment_gain),
            ("controller.kp_stance", c.kp_stance),
            ("controller.kd_stance", c.kd_stance),
            ("controller.kp_swing", c.kp_swing),
            ("controller.kd_swing", c.kd_swing),
            ("controller.trunk_kp_roll", c.trunk_kp_roll),
            ("controller.trunk_kd_roll", c.trunk_kd_roll),
            ("controller.trunk_kp_pitch", c.trunk_kp_pitch),
            ("controller.trunk_kd_pitch", c.trunk_kd_pitch),
            ("controller.trunk_kp_height", c.trunk_kp_height),
            ("controller.trunk_kd_height", c.trunk_kd_height),
        ];
        for (key, v) in non_negative {
            if let Some(x) = v {
                self.check(key, x, x >= 0.0, "a finite number ≥ 0")?;
            }
        }
        Ok(())
    }
}
