//! The optimistic yaw model: the feet's friction moment against a yaw torque.
//!
//! About the vertical through the centre of mass, the whole robot's angular momentum obeys
//! `L̇_z = τ + Σ_i (r_i × f_i)_z`, and only the feet's tangential forces enter the sum:
//! `|Σ_i (r_i × f_i)_z| ≤ Σ_i |r_i| μ f_n,i ≤ μ m g max_i |r_i|` (`Σ f_n = m g` at constant
//! height; `r_i` the horizontal distance of stance foot `i` from the centre of mass). With the
//! footholds as far out as the legs reach, `M(t) = μ m g max_{i ∈ stance(t)} R_i` is the largest
//! moment the ground can return. Friction never drives the robot, so `L_z ≥ 0` follows
//! `L̇_z = τ − M(t)` while positive and stays at zero while `τ ≤ M(t)`; its value at the push end
//! is `max(0, max_s ∫_s^D (τ − M))` (Lindley's recursion). It is zero — the yaw rotation stopped
//! within the push — exactly when `τ` is at most the mean of `M` over every final part `[s, D]`
//! of the push, the smallest of which is the limit.

use super::trot::TrotSchedule;

/// Everything the yaw model reads (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct YawModel {
    /// `μ m g` \[N\].
    pub friction_force: f64,
    /// Each foot's horizontal distance from the centre of mass in the standing pose \[m\]: the
    /// footholds of the pair that stands when the push begins.
    pub standing_radius: [f64; 4],
    /// Each foot's largest reachable horizontal distance from the centre of mass \[m\].
    pub max_radius: [f64; 4],
    /// The trot.
    pub schedule: TrotSchedule,
    /// Push duration \[s\].
    pub push_duration: f64,
}

impl YawModel {
    /// The friction moment `M(t)` the stance feet can return, as pieces `(start, end, M)` covering
    /// the push, when pair `first` lifts off at its start.
    pub fn moment_pieces(&self, first: usize) -> Vec<(f64, f64, f64)> {
        let d = self.push_duration;
        let stances = self.schedule.stances(first, d);
        let mut cuts: Vec<f64> =
            stances.iter().flat_map(|s| [s.touchdown, s.liftoff]).filter(|&t| t > 0.0 && t < d).collect();
        cuts.push(0.0);
        cuts.push(d);
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        cuts.windows(2)
            .map(|w| {
                let mid = 0.5 * (w[0] + w[1]);
                let radius = stances
                    .iter()
                    .filter(|s| s.touchdown <= mid && mid < s.liftoff)
                    .flat_map(|s| {
                        self.schedule.pairs[s.pair].map(|j| {
                            if s.touchdown < 0.0 {
                                self.standing_radius[j]
                            } else {
                                self.max_radius[j]
                            }
                        })
                    })
                    .fold(0.0, f64::max);
                (w[0], w[1], self.friction_force * radius)
            })
            .collect()
    }

    /// The largest yaw torque (N·m) whose rotation the feet can have stopped by the end of the
    /// push: the smallest mean of `M` over a final part of the push.
    pub fn heading_hold_limit(&self, first: usize) -> f64 {
        let pieces = self.moment_pieces(first);
        let d = self.push_duration;
        // Within a piece the tail mean is monotone in s, so its smallest value is at a cut, or
        // the last piece's moment itself (the mean over [s, D] as s → D).
        let mut limit = pieces.last().map_or(0.0, |p| p.2);
        let mut tail = 0.0;
        for &(a, b, m) in pieces.iter().rev() {
            tail += m * (b - a);
            limit = limit.min(tail / (d - a));
        }
        limit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hyq_like() -> YawModel {
        YawModel {
            friction_force: 0.8 * 850.0,
            standing_radius: [0.4; 4],
            max_radius: [0.8; 4],
            schedule: TrotSchedule::new(1.6, 0.55).unwrap(),
            push_duration: 1.0,
        }
    }

    #[test]
    fn the_limit_is_the_time_weighted_friction_moment() {
        // Standing footholds (0.4 m) until the first touchdown at (1 − D_f) / f, reachable ones
        // (0.8 m) from then on.
        let m = hyq_like();
        let w = m.schedule.swing_time();
        let expected = m.friction_force * (0.4 * w + 0.8 * (1.0 - w));
        assert!((m.heading_hold_limit(0) - expected).abs() < 1e-9, "{} vs {expected}", m.heading_hold_limit(0));
    }

    #[test]
    fn a_weak_end_of_the_push_sets_the_limit() {
        // If the footholds chosen during the push were worse than the standing ones, the torque
        // at the end decides: the limit is the friction moment of the last stance.
        let m = YawModel { max_radius: [0.2; 4], ..hyq_like() };
        assert!((m.heading_hold_limit(0) - m.friction_force * 0.2).abs() < 1e-9);
    }

    #[test]
    fn pieces_cover_the_push() {
        let p = hyq_like().moment_pieces(1);
        assert_eq!(p[0].0, 0.0);
        assert_eq!(p.last().unwrap().1, 1.0);
        assert!(p.windows(2).all(|w| w[0].1 == w[1].0));
    }
}
