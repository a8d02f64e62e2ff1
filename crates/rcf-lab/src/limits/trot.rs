//! The trot's timing as the optimistic models use it: which feet stand when, and when footholds
//! are chosen (at the touchdowns only).

use super::LimitError;
use rcf_control::cpg::Gait;

/// A trot with fixed timing, the push starting at the start of swing of one diagonal pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrotSchedule {
    /// Gait period `1 / f` \[s\].
    pub period: f64,
    /// Duty factor `D_f` ∈ (0, 1): the share of the period each foot stands.
    pub duty_factor: f64,
    /// The two diagonal pairs (paper leg order 0 = LF, 1 = RF, 2 = LH, 3 = RH).
    pub pairs: [[usize; 2]; 2],
}

/// One stance phase of a diagonal pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stance {
    /// Index of the pair in [`TrotSchedule::pairs`].
    pub pair: usize,
    /// Touchdown time from the push start \[s\]; negative: the pair already stood when the push
    /// began, on the footholds of the standing pose.
    pub touchdown: f64,
    /// Lift-off time \[s\].
    pub liftoff: f64,
}

impl TrotSchedule {
    /// The trot of `step_frequency_hz` and `duty_factor`, with the diagonal pairs read from the
    /// controller's trot coupling matrix ([`Gait::coupling`]: legs `i`, `j` in phase when
    /// `ℂ_ij = +1`).
    pub fn new(step_frequency_hz: f64, duty_factor: f64) -> Result<Self, LimitError> {
        if !(step_frequency_hz.is_finite() && step_frequency_hz > 0.0) {
            return Err(LimitError::Setup { field: "step_frequency_hz", value: step_frequency_hz, expected: "> 0 Hz" });
        }
        if !(duty_factor > 0.0 && duty_factor < 1.0) {
            return Err(LimitError::Setup { field: "duty_factor", value: duty_factor, expected: "in (0, 1)" });
        }
        Ok(Self { period: 1.0 / step_frequency_hz, duty_factor, pairs: diagonal_pairs(&Gait::Trot.coupling()) })
    }

    /// Swing time `(1 − D_f) / f` \[s\]: from the push start to the first touchdown.
    pub fn swing_time(&self) -> f64 {
        (1.0 - self.duty_factor) * self.period
    }

    /// Every stance phase that ends after the push start and begins before `until`, in the order
    /// of their touchdowns, when pair `first` lifts off at t = 0. Pair `first` lifts off at
    /// `k T` and lands at `k T + (1 − D_f) T`; the other pair half a period later.
    pub fn stances(&self, first: usize, until: f64) -> Vec<Stance> {
        let (t, w) = (self.period, self.swing_time());
        let mut out = Vec::new();
        for (pair, offset) in [(first, 0.0), (1 - first, 0.5 * t)] {
            let mut k = 0.0;
            loop {
                let (touchdown, liftoff) = (offset + w + (k - 1.0) * t, offset + k * t);
                if touchdown >= until {
                    break;
                }
                if liftoff > 0.0 {
                    out.push(Stance { pair, touchdown, liftoff });
                }
                k += 1.0;
            }
        }
        out.sort_by(|a, b| a.touchdown.total_cmp(&b.touchdown));
        out
    }
}

/// The two pairs of legs that move in phase under `coupling` (leg 0's pair first).
fn diagonal_pairs(coupling: &[[f64; 4]; 4]) -> [[usize; 2]; 2] {
    let partner = (1..4).find(|&j| coupling[0][j] > 0.0).unwrap_or(3);
    let rest: Vec<usize> = (1..4).filter(|&j| j != partner).collect();
    [[0, partner], [rest[0], rest[1]]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trot_pairs_are_the_diagonals() {
        let s = TrotSchedule::new(1.6, 0.55).unwrap();
        assert_eq!(s.pairs, [[0, 3], [1, 2]]);
    }

    #[test]
    fn stances_follow_the_trot_timing() {
        let s = TrotSchedule::new(1.0, 0.6).unwrap();
        let st = s.stances(0, 2.0);
        // Pair 1 stood from −0.1 s (touchdown 0.4 − 0.5) to 0.5 s; pair 0 lands at 0.4 s.
        let (w, t) = (0.4, 1.0);
        assert!((st[0].touchdown - (w - 0.5 * t)).abs() < 1e-12 && st[0].pair == 1);
        assert!((st[0].liftoff - 0.5).abs() < 1e-12);
        assert!((st[1].touchdown - w).abs() < 1e-12 && st[1].pair == 0);
        assert!((st[1].liftoff - 1.0).abs() < 1e-12);
        assert!((st[2].touchdown - (w + 0.5)).abs() < 1e-12 && st[2].pair == 1);
        // Every stance lasts D_f T.
        assert!(st.iter().all(|x| (x.liftoff - x.touchdown - 0.6).abs() < 1e-12));
        assert!(st.windows(2).all(|p| p[0].touchdown <= p[1].touchdown));
    }

    #[test]
    fn bad_timing_is_an_error() {
        assert!(TrotSchedule::new(0.0, 0.5).is_err());
        assert!(TrotSchedule::new(1.0, 1.0).is_err());
    }
}
