//! Frame stacking: an environment whose observation is the last `k` observations of another,
//! newest first, so that a memoryless policy sees where it has just been.

use crate::{EnvSpec, Environment, Step};

/// The most frames a stack holds.
pub const MAX_FRAMES: usize = 16;

/// Why a frame stack was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FrameStackError {
    /// The frame count is outside `1..=MAX_FRAMES`.
    #[error("frame_stack must be in 1..={MAX_FRAMES}, got {0}")]
    Frames(usize),
}

/// The last `k` observations of `E` side by side: shape `[k, ...]` of the inner shape, frame 0
/// the newest. Newest first (Gymnasium's `FrameStackObservation` puts it last) so that the
/// first `obs_len` bytes are the current observation, which is what a feature map reads. A
/// reset fills every frame with the first observation (Gymnasium's `padding_type="reset"`).
/// Stepping copies the stack once and allocates nothing.
#[derive(Clone, Debug)]
pub struct FrameStack<E> {
    inner: E,
    spec: EnvSpec,
    frame_len: usize,
    /// The stack, newest frame first (the caller's buffers may be swapped between steps).
    frames: Vec<u8>,
}

impl<E: Environment> FrameStack<E> {
    /// Stacks the last `frames` observations of `inner`.
    pub fn new(inner: E, frames: usize) -> Result<Self, FrameStackError> {
        if !(1..=MAX_FRAMES).contains(&frames) {
            return Err(FrameStackError::Frames(frames));
        }
        let s = inner.spec();
        let frame_len = s.obs_len();
        let mut obs_shape = vec![frames];
        obs_shape.extend_from_slice(&s.obs_shape);
        let spec = EnvSpec {
            name: format!("{}-stack{frames}", s.name),
            obs_shape,
            obs_high: s.obs_high,
            obs_highs: s.highs().repeat(frames),
            action_names: s.action_names.clone(),
        };
        Ok(FrameStack {
            inner,
            spec,
            frame_len,
            frames: vec![0; frame_len * frames],
        })
    }

    /// The environment inside.
    pub fn inner(&self) -> &E {
        &self.inner
    }

    /// Frames in the stack.
    pub fn frames(&self) -> usize {
        self.frames.len() / self.frame_len
    }
}

impl<E: Environment> crate::PlainEnvironment for FrameStack<E> {}

impl<E: Environment> Environment for FrameStack<E> {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [u8]) {
        let n = self.frame_len;
        self.inner.reset(seed, &mut self.frames[..n]);
        for k in 1..self.frames() {
            self.frames.copy_within(..n, k * n);
        }
        obs.copy_from_slice(&self.frames);
    }

    fn step(&mut self, action: usize, obs: &mut [u8]) -> Step {
        let n = self.frame_len;
        let len = self.frames.len();
        self.frames.copy_within(..len - n, n);
        let step = self.inner.step(action, &mut self.frames[..n]);
        obs.copy_from_slice(&self.frames);
        step
    }
}
