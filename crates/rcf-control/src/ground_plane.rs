//! The ground plane under the robot, estimated from the stance feet (issue #17, slopes).
//!
//! DEVIATION (beyond the paper, docs/paper-map.md): the paper's horizontal frame keeps the feet
//! trajectories level and assumes level ground: on an incline the stance legs would be too long
//! uphill and too short downhill, and a trunk held level would need legs of very different
//! lengths (at 20° the front and hind footholds differ by 27 cm in height). The controller
//! estimates the ground's slope from the feet it stands on — leg kinematics, the IMU's roll and
//! pitch and the leg-odometry velocity only, no map and no ground truth — and uses it in three
//! places ([`crate::controller`]): the ellipse origins' heights follow the plane (the swing
//! ellipses stay level in the horizontal frame), the stance feet move along the plane, and the
//! trunk controller holds the trunk's roll and pitch parallel to the plane and its height above it.
//!
//! Each foot's position (horizontal frame, relative to the trunk origin) is measured while it
//! carries load in stance; while it swings, its last stance position is carried along with the
//! trunk's estimated motion (the foot stayed where it was in the world). A least-squares plane
//! `z = a + s_x x + s_y y` through the four positions gives the slopes `(s_x, s_y)`, low-passed
//! and clamped.

use nalgebra::{Matrix3, Vector2, Vector3};

/// Ground-plane estimate parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundPlaneParams {
    /// On/off (default off: the paper's level-ground assumption; the terrain suite and the
    /// incline scenario switch it on).
    pub enabled: bool,
    /// Time constant of the slopes' low-pass filter \[s\] (default 0.3, about half a step period
    /// of Fig. 8's trot: the plane follows a ramp within a step, and one foothold on a stone moves
    /// it only a little).
    pub filter_tau: f64,
    /// Largest slope magnitude the estimate reports, as an angle \[rad\] (default 30°: HyQ's legs
    /// cannot stand across more).
    pub max_slope: f64,
    /// The share of the plane's pitch the trunk is held at ([`GroundPlane::trunk_attitude`];
    /// default 0.75; 1 is a trunk parallel to the plane, 0 a level one). Measured on the terrain
    /// suite's stairs (15 cm rise, 30 cm run, docs/terrain-suite.md): HyQ's hind knees point
    /// forward, and with the trunk parallel to a 26° climb the hind legs keep their nominal
    /// length, the shank leaning 35–45° forward of the foot: a hind foot within 10–17 cm of a
    /// riser puts its shank on the nose and the trunk cannot pass it. Pitched by a share `s` of the
    /// slope, the hind legs are longer by 0.37 m × (sin 26° − sin 26° s) at the hips' 0.37 m from
    /// the trunk origin (s = 0.5: 8 cm; 0.75: 4 cm), the shanks more upright, and the front legs
    /// as much shorter. Without the careful gait and with the swing's clearance
    /// ([`GroundPlane::swing_clearance`]) shares 0.3–0.5 gave 20–25 of 60 stairs walks (seeds
    /// 1–60; 0.5: 6/20 and 14/40), 0.2–0.25 and 0.7 fewer, 1.0 2/20; 0.5 without the clearance
    /// 0/20 (docs/terrain-suite.md). With the careful gait
    /// ([`crate::cadence::CarefulGaitParams`]), which raises every swing to 0.2 m, the stairs
    /// crossed by seeds 1–80 were 41 (share 0.5), 47 (0.6), 53 (0.7), 60 (0.75), 48 (0.8), 47
    /// (0.9) and 50 (1.0); 0.75 on the held-out seeds 81–160: 57/80.
    pub pitch_share: f64,
}

impl Default for GroundPlaneParams {
    fn default() -> Self {
        Self { enabled: false, filter_tau: 0.3, max_slope: 30f64.to_radians(), pitch_share: 0.75 }
    }
}

/// The estimate's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundPlane {
    /// Each foot's last stance position, horizontal frame, relative to the trunk origin \[m\].
    pub feet: [Vector3<f64>; 4],
    /// Each foot has been measured in a loaded stance at least once.
    pub known: [bool; 4],
    /// The filtered slopes `(∂z/∂x, ∂z/∂y)` of the ground in the horizontal frame.
    pub slope: Vector2<f64>,
    /// The slopes have been fitted once (the first fit is taken unfiltered: standing up on an
    /// incline starts from it).
    pub fitted: bool,
}

impl Default for GroundPlane {
    fn default() -> Self {
        Self { feet: [Vector3::zeros(); 4], known: [false; 4], slope: Vector2::zeros(), fitted: false }
    }
}

impl GroundPlane {
    /// One tick of `dt`: the feet measured this tick (`measured[i]`, horizontal frame, relative to
    /// the trunk origin) replace their stored positions; the others move by the trunk's
    /// estimated velocity `v_h` and yaw rate `yaw_rate` (a world-fixed point seen from the moving
    /// trunk); then the plane through the four feet, once all are known, pulls the slopes (the
    /// first fit sets them).
    pub fn update(
        &mut self,
        p: &GroundPlaneParams,
        measured: &[Option<Vector3<f64>>; 4],
        v_h: &Vector3<f64>,
        yaw_rate: f64,
        dt: f64,
    ) {
        let (s, c) = (-yaw_rate * dt).sin_cos();
        for i in 0..4 {
            match measured[i] {
                Some(x) => {
                    self.feet[i] = x;
                    self.known[i] = true;
                }
                None => {
                    let f = self.feet[i] - v_h * dt;
                    self.feet[i] = Vector3::new(c * f.x - s * f.y, s * f.x + c * f.y, f.z);
                }
            }
        }
        if !self.known.iter().all(|&k| k) {
            return;
        }
        let Some(raw) = plane_slopes(&self.feet) else { return };
        let max = p.max_slope.tan();
        let raw = if raw.norm() > max { raw * (max / raw.norm()) } else { raw };
        if self.fitted {
            self.slope += (raw - self.slope) * (dt / (p.filter_tau + dt));
        } else {
            self.slope = raw;
            self.fitted = true;
        }
    }

    /// The ground's height change from the trunk origin's point to the horizontal position
    /// `(x, y)`: `s_x x + s_y y` \[m\].
    pub fn rise(&self, x: f64, y: f64) -> f64 {
        self.slope.x * x + self.slope.y * y
    }

    /// The roll and pitch of a trunk parallel to the plane \[rad\] (the conventions of
    /// `R_b^h = R_y(θ) R_x(φ)`: a ground rising ahead is a negative pitch, rising to the left a
    /// positive roll).
    pub fn attitude(&self) -> (f64, f64) {
        let pitch = -self.slope.x.atan();
        let roll = (self.slope.y * pitch.cos()).atan();
        (roll, pitch)
    }

    /// The roll and pitch the trunk is held at: the plane's roll and `pitch_share` of its pitch
    /// ([`GroundPlaneParams::pitch_share`]; conventions of [`Self::attitude`]).
    pub fn trunk_attitude(&self, p: &GroundPlaneParams) -> (f64, f64) {
        let (roll, pitch) = self.attitude();
        (roll, p.pitch_share * pitch)
    }

    /// How far a swing's apex is raised above its ellipse origin's \[m\]: the plane's rise
    /// over one `stride` \[m\] along the unit step direction `dir` (horizontal frame), none
    /// downhill. The ellipse origin is on the plane under the hip, but a swing foot lands a stride
    /// (|V_i| / f: the trunk's travel over a step cycle, so the foot's over the ground between
    /// its lift-off and its touchdown) ahead of where it lifted off, where the ground is higher by
    /// the stride's rise: a swing of height H_s above the origin clears only H_s less that rise
    /// at the landing point.
    /// Measured on the terrain suite's stairs (docs/terrain-suite.md): the swing apex raised by
    /// the rise over 1.5, 1/D_f (the stride), 2 and 2.5 step lengths gave 5, 6, 9, 8 of seeds
    /// 1–20 and 12, 15, 9, 12 of seeds 21–60 (with the trunk at half the plane's pitch; the
    /// stride with the trunk parallel to the plane, 2/20).
    pub fn swing_clearance(&self, dir: &Vector3<f64>, stride: f64) -> f64 {
        self.rise(dir.x * stride, dir.y * stride).max(0.0)
    }
}

/// The slopes of the least-squares plane `z = a + s_x x + s_y y` through `feet`; `None` when the
/// feet do not span a plane (collinear in the horizontal projection).
pub fn plane_slopes(feet: &[Vector3<f64>; 4]) -> Option<Vector2<f64>> {
    let (mut a, mut b) = (Matrix3::zeros(), Vector3::zeros());
    for f in feet {
        let row = Vector3::new(1.0, f.x, f.y);
        a += row * row.transpose();
        b += row * f.z;
    }
    let sol = a.try_inverse()? * b;
    sol.iter().all(|v| v.is_finite()).then(|| Vector2::new(sol.y, sol.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stance(sx: f64, sy: f64) -> [Vector3<f64>; 4] {
        [(0.41, 0.33), (0.41, -0.33), (-0.34, 0.33), (-0.34, -0.33)]
            .map(|(x, y)| Vector3::new(x, y, -0.58 + sx * x + sy * y))
    }

    #[test]
    fn the_plane_through_four_feet_gives_their_slopes() {
        let s = plane_slopes(&stance(0.364, -0.176)).unwrap();
        assert!((s.x - 0.364).abs() < 1e-12 && (s.y + 0.176).abs() < 1e-12, "{s}");
        let line =
            [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.1), Vector3::new(2.0, 0.0, 0.2), Vector3::zeros()];
        assert!(plane_slopes(&line).is_none());
    }

    #[test]
    fn a_swing_foot_is_carried_with_the_trunk_and_the_slope_converges() {
        let p = GroundPlaneParams { enabled: true, pitch_share: 0.5, ..GroundPlaneParams::default() };
        let mut g = GroundPlane::default();
        let feet = stance(0.2, 0.0);
        // Nothing until every foot has been seen.
        g.update(&p, &[Some(feet[0]), None, None, Some(feet[3])], &Vector3::zeros(), 0.0, 1e-3);
        assert_eq!(g.slope, Vector2::zeros());
        // The trunk moves forward at 0.5 m/s: a swing foot's stored position moves back.
        let v = Vector3::new(0.5, 0.0, 0.0);
        g.update(&p, &feet.map(Some), &v, 0.0, 1e-3);
        assert!(g.fitted && (g.slope.x - 0.2).abs() < 1e-12, "the first fit is taken as it is");
        g.update(&p, &[Some(feet[0]), None, None, Some(feet[3])], &v, 0.0, 1e-3);
        assert!((g.feet[1].x - (feet[1].x - 0.5e-3)).abs() < 1e-12);
        for _ in 0..3000 {
            g.update(&p, &stance(0.1, 0.0).map(Some), &Vector3::zeros(), 0.0, 1e-3);
        }
        assert!((g.slope.x - 0.1).abs() < 1e-4, "{}", g.slope);
        let (roll, pitch) = g.attitude();
        assert!(roll.abs() < 1e-9 && (pitch + 0.1f64.atan()).abs() < 1e-4);
        // A slope beyond the limit is clamped.
        for _ in 0..3000 {
            g.update(&p, &stance(2.0, 0.0).map(Some), &Vector3::zeros(), 0.0, 1e-3);
        }
        assert!((g.slope.norm() - p.max_slope.tan()).abs() < 1e-4);
    }

    #[test]
    fn the_trunk_takes_a_share_of_the_pitch_and_the_swing_clears_the_rise_uphill_only() {
        let g = GroundPlane { slope: Vector2::new(0.5, 0.0), fitted: true, ..GroundPlane::default() };
        let p = GroundPlaneParams { enabled: true, pitch_share: 0.5, ..GroundPlaneParams::default() };
        let (_, pitch) = g.attitude();
        let (roll, half) = g.trunk_attitude(&p);
        assert!(roll.abs() < 1e-12 && (half - 0.5 * pitch).abs() < 1e-12, "{half} vs {pitch}");
        let full = GroundPlaneParams { pitch_share: 1.0, ..p };
        assert_eq!(g.trunk_attitude(&full), g.attitude());
        // Uphill along the step: the rise over the stride; downhill: nothing.
        let ahead = Vector3::x();
        assert!((g.swing_clearance(&ahead, 0.22) - 0.11).abs() < 1e-12);
        assert_eq!(g.swing_clearance(&-ahead, 0.22), 0.0);
    }
}
