//! Sensor faults injected between the simulator's readings and the controller (issue #16): the
//! controller's plausibility checks (`rcf_control::plausibility`) are tested against them, and
//! scenarios name them under `[sensors]` (`[[sensors.fault]]`).
//!
//! Every fault acts during its window `[at, at + duration)` of the robot's clock and leaves the
//! readings alone outside it; [`SensorFaults::apply`] allocates nothing.

use rcf_control::controller::{Measurement, NJ};

/// What a fault does to the readings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// Every encoder reads zero (position and velocity): a dropped bus.
    Dropout,
    /// Every encoder repeats the reading of the window's first tick.
    Stuck,
    /// Every encoder position is off by this much \[rad\].
    Offset(f64),
    /// Every encoder position gets uniform noise of this amplitude \[rad\] (deterministic).
    Noise(f64),
    /// The IMU's angular rate reads this much on every axis \[rad/s\].
    ImuRate(f64),
}

/// One fault and its window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultWindow {
    /// The fault.
    pub kind: FaultKind,
    /// Start \[s\] (robot clock).
    pub at: f64,
    /// Length \[s\].
    pub duration: f64,
}

impl FaultWindow {
    fn active(&self, t: f64) -> bool {
        t >= self.at && t < self.at + self.duration
    }
}

/// The faults of a run and their state (the stuck readings, the noise generator).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SensorFaults {
    /// The windows, in any order (overlapping ones apply in this order).
    pub windows: Vec<FaultWindow>,
    stuck: Option<Measurement>,
    rng: u64,
}

impl SensorFaults {
    /// Faults in `windows`.
    pub fn new(windows: Vec<FaultWindow>) -> Self {
        Self { windows, stuck: None, rng: 0x9E37_79B9_7F4A_7C15 }
    }

    /// Applies the faults active at `m.time` to `m`.
    pub fn apply(&mut self, m: &mut Measurement) {
        if self.windows.is_empty() {
            return;
        }
        let mut stuck_now = false;
        for w in self.windows.iter().filter(|w| w.active(m.time)) {
            match w.kind {
                FaultKind::Dropout => {
                    m.joint_position = [0.0; NJ];
                    m.joint_velocity = [0.0; NJ];
                }
                FaultKind::Stuck => {
                    stuck_now = true;
                    let s = *self.stuck.get_or_insert(*m);
                    m.joint_position = s.joint_position;
                    m.joint_velocity = s.joint_velocity;
                }
                FaultKind::Offset(d) => m.joint_position.iter_mut().for_each(|q| *q += d),
                FaultKind::Noise(a) => {
                    for q in &mut m.joint_position {
                        // xorshift64*: a uniform number in [-1, 1).
                        self.rng ^= self.rng >> 12;
                        self.rng ^= self.rng << 25;
                        self.rng ^= self.rng >> 27;
                        let u = (self.rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
                        *q += a * (2.0 * u - 1.0);
                    }
                }
                FaultKind::ImuRate(w) => m.imu.angular_velocity = nalgebra::Vector3::repeat(w),
            }
        }
        if !stuck_now {
            self.stuck = None;
        }
    }
}
