//! The replay of a run: [`ReplayRecorder`] samples a closed loop every 20 ms (simulated) while a
//! scenario runs, and [`write_replay`] writes the self-contained page.

use super::{page, FrameCapture, Scene};
use crate::closed_loop::ClosedLoop;
use anyhow::{Context, Result};
use rcf_dynamics::hyq::FOOT_FRAMES;
use rcf_sim::Engine;
use std::path::Path;

/// Simulated time between two samples of a replay \[s\].
pub const REPLAY_INTERVAL: f64 = 0.02;

/// Records the samples of a replay. Reads the closed loop only: recording does not change a run.
#[derive(Debug, Clone)]
pub struct ReplayRecorder {
    scene: Scene,
    capture: FrameCapture,
    every: u64,
    samples: Vec<f32>,
}

impl ReplayRecorder {
    /// A recorder for a run of `cl` (from now) lasting about `duration` \[s\], with room for its
    /// samples; records the first sample.
    pub fn new<E: Engine>(cl: &ClosedLoop<E>, duration: f64) -> Result<Self> {
        let world = &cl.world;
        let scene = Scene::new("", world.model(), &FOOT_FRAMES, world.terrain());
        let capture = FrameCapture::new(cl, &FOOT_FRAMES);
        let every = ((REPLAY_INTERVAL / world.dt()).round() as u64).max(1);
        let expected = (duration / REPLAY_INTERVAL).ceil() as usize + 2;
        let samples = Vec::with_capacity(expected * capture_stride(&capture));
        let mut r = Self { scene, capture, every, samples };
        r.record(cl)?;
        Ok(r)
    }

    /// Records a sample if the world's step count is a multiple of the interval.
    pub fn record_if_due<E: Engine>(&mut self, cl: &ClosedLoop<E>) -> Result<()> {
        if cl.world.step_count() % self.every == 0 {
            self.record(cl)?;
        }
        Ok(())
    }

    /// Records a sample now.
    pub fn record<E: Engine>(&mut self, cl: &ClosedLoop<E>) -> Result<()> {
        self.capture.capture(cl, &mut self.samples).context("computing the replay's body poses")
    }

    /// Number of samples recorded.
    pub fn samples(&self) -> usize {
        self.samples.len() / capture_stride(&self.capture)
    }

    /// The replay so far, named `name` (the page's title).
    pub fn finish(self, name: &str) -> Replay {
        Replay { scene: self.scene, samples: self.samples }.named(name)
    }
}

fn capture_stride(c: &FrameCapture) -> usize {
    c.layout().stride
}

/// A recorded replay: the scene and the samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    /// The scene (its name is the replay's).
    pub scene: Scene,
    /// The samples, [`super::FrameLayout::stride`] numbers each.
    pub samples: Vec<f32>,
}

impl Replay {
    /// The same replay named `name`.
    pub fn named(self, name: &str) -> Replay {
        Replay { scene: Scene { name: name.to_string(), ..self.scene }, samples: self.samples }
    }

    /// The replay page.
    pub fn html(&self) -> String {
        page::replay_html(&format!("{}: replay", self.scene.name), &self.scene.to_json(), &self.samples)
    }
}

/// Writes the replay page of `replay` to `path`.
pub fn write_replay(path: &Path, replay: &Replay) -> Result<()> {
    std::fs::write(path, replay.html()).with_context(|| format!("writing {}", path.display()))
}
