//! A uniform replay buffer that stores every `u8` observation once.
//!
//! # Layout
//!
//! Observations live in a ring of *frames* (one observation each); transitions live in a ring
//! of `capacity` entries holding the frame of their observation, the action, the reward and the
//! `terminated` flag. The next observation of a transition is always the *following* frame:
//!
//! * [`ReplayBuffer::start_episode`] writes the episode's first observation into a new frame;
//! * [`ReplayBuffer::push`] writes the next observation into the frame after the current one
//!   and records the transition. Within an episode that frame is then the current observation
//!   of the next transition, so it is stored once;
//! * when the episode ends (`terminated` or `truncated`), its final observation stays in its own
//!   frame, which starts no transition, and the next episode starts in a fresh frame. Sampling
//!   a truncated last step therefore returns the real final observation with
//!   `terminated = false` (SB3's `handle_timeout_termination`), and a terminated one returns
//!   the terminal observation with `terminated = true`.
//!
//! Every episode thus takes one frame more than it has transitions. The frame ring has
//! `capacity + capacity / 16 + 2` frames by default ([`ReplayBuffer::with_frames`] chooses
//! another count), so the buffer holds exactly the last `capacity` transitions whenever the
//! episodes in it average at least 16 steps; with shorter episodes the oldest transitions are
//! evicted earlier, when their frame is overwritten. Sampling is uniform over the transitions
//! held ([`ReplayBuffer::len`]), which always form a contiguous range of the push sequence.
//!
//! A 1M-transition buffer of 147-byte DoorKey observations takes
//! 1,062,502 × 147 + 1,000,000 × 11 bytes ≈ 167.2 MB ([`ReplayBuffer::footprint_bytes`]).
//!
//! # Machine-state slots (reward machines, CRM)
//!
//! [`ReplayBuffer::with_state_slots`] makes a buffer for observations whose last `slots` bytes
//! one-hot encode a small state (RM-DQN's machine state; all zeros: none, e.g. a terminal
//! machine state). Frames then hold only the observation before the slots, and every
//! transition records its state and next state as one byte each ([`NO_STATE`] for all zeros);
//! [`ReplayBuffer::sample`] and [`ReplayBuffer::get`] rebuild the one-hot. That lets one real
//! step carry several transitions on the same pair of frames
//! ([`ReplayBuffer::push_extra`]: CRM's counterfactual experiences, one per machine state)
//! without storing the observation once per experience. The next observation of every
//! transition is still the frame after its own, so nothing else changes; a frame may start
//! several transitions, all evicted together when it is overwritten.
//!
//! # Tags
//!
//! [`ReplayBuffer::enable_tags`] gives every transition one more byte, set by
//! [`ReplayBuffer::tag_last`] and returned in [`ReplayBatch::tags`]: SR-DQN's advice margin
//! stores there which actions the rules advised in the transition's state (bit `a` for
//! action `a`). A CRM experience carries the tag of the real step it shares frames with.

use rand::{Rng, RngExt};

use crate::loss::check_len;

mod io;

/// Errors of the replay buffer.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ReplayError {
    /// Construction with an unusable size.
    #[error("invalid replay buffer size: {0}")]
    InvalidSize(String),
    /// An observation or batch buffer has the wrong length.
    #[error("length mismatch for `{what}`: expected {expected}, got {got}")]
    Length {
        /// Which slice.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// `push` without a current observation (call `start_episode` first, and again after an
    /// episode ended).
    #[error("push without an open episode: call start_episode first")]
    NoEpisode,
    /// The action does not fit the stored `u16`.
    #[error("action {0} does not fit in u16")]
    ActionTooLarge(usize),
    /// Sampling from a buffer that holds no transition.
    #[error("cannot sample from an empty replay buffer")]
    Empty,
    /// `push_extra` on a buffer without state slots, with a state out of range, or before
    /// any `push`.
    #[error("push_extra: {0}")]
    Extra(String),
}

/// The state byte of "no state": its one-hot slots are all zero.
pub const NO_STATE: u8 = u8::MAX;

impl From<crate::NnError> for ReplayError {
    fn from(e: crate::NnError) -> Self {
        match e {
            crate::NnError::Length {
                what,
                expected,
                got,
            } => ReplayError::Length {
                what,
                expected,
                got,
            },
            other => ReplayError::InvalidSize(other.to_string()),
        }
    }
}

/// The ring buffer. See the module documentation.
#[derive(Debug, Clone)]
pub struct ReplayBuffer {
    obs_len: usize,
    /// Trailing one-hot state bytes of each observation, not stored in frames (0: none).
    slots: usize,
    n_frames: usize,
    capacity: usize,
    frames: Vec<u8>,
    /// Frame index of each transition, by `seq % capacity`.
    tr_frame: Vec<u32>,
    tr_reward: Vec<f32>,
    tr_action: Vec<u16>,
    tr_terminated: Vec<bool>,
    /// With state slots: each transition's state and next state (else empty).
    tr_state: Vec<[u8; 2]>,
    /// With state slots: the state of the current observation.
    current_state: u8,
    /// With tags: each transition's tag (else empty).
    tr_tag: Vec<u8>,
    /// Next frame to write.
    write: usize,
    /// Frames written so far (saturates at n_frames).
    filled: usize,
    /// Frame of the current observation of the open episode.
    current: Option<usize>,
    /// Sequence number of the next transition.
    next_seq: u64,
    /// Sequence number of the oldest transition still held.
    lo: u64,
}

/// One stored transition, borrowed from the buffer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition<'a> {
    /// Observation (with state slots: the part before them).
    pub obs: &'a [u8],
    /// Action taken.
    pub action: usize,
    /// Reward received.
    pub reward: f32,
    /// Next observation (the final one if the episode ended here).
    pub next_obs: &'a [u8],
    /// True if the episode terminated here (false on truncation).
    pub terminated: bool,
    /// With state slots: the state and next state ([`NO_STATE`]: none); else `None`.
    pub states: Option<[u8; 2]>,
    /// With tags: the transition's tag; else `None`.
    pub tag: Option<u8>,
}

/// Preallocated buffers that [`ReplayBuffer::sample`] fills.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayBatch {
    /// `[batch × obs_len]` observations.
    pub obs: Vec<u8>,
    /// `[batch × obs_len]` next observations.
    pub next_obs: Vec<u8>,
    /// Actions.
    pub actions: Vec<usize>,
    /// Rewards.
    pub rewards: Vec<f32>,
    /// True where the transition ended the episode by termination (not by truncation).
    pub terminated: Vec<bool>,
    /// Push sequence numbers of the sampled transitions (0 = the first transition ever pushed).
    pub seq: Vec<u64>,
    /// The transitions' tags (all 0 from a buffer without tags).
    pub tags: Vec<u8>,
    /// The discount of each transition's bootstrap: γ^m for an m-step return from
    /// [`ReplayBuffer::sample_n_step`]; 1 from [`ReplayBuffer::sample`] (which leaves γ to
    /// the caller).
    pub discounts: Vec<f32>,
}

impl ReplayBatch {
    /// Buffers for `batch` transitions of `obs_len`-byte observations.
    pub fn new(batch: usize, obs_len: usize) -> Self {
        ReplayBatch {
            obs: vec![0; batch * obs_len],
            next_obs: vec![0; batch * obs_len],
            actions: vec![0; batch],
            rewards: vec![0.0; batch],
            terminated: vec![false; batch],
            seq: vec![0; batch],
            tags: vec![0; batch],
            discounts: vec![1.0; batch],
        }
    }

    /// Number of transitions the batch holds.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// True for a zero-sized batch.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }
}

/// Bytes stored per transition besides observations: frame `u32`, reward `f32`, action `u16`,
/// terminated `bool`.
const PER_TRANSITION: usize = 4 + 4 + 2 + 1;

impl ReplayBuffer {
    /// The default number of frames for `capacity` transitions.
    pub fn default_frames(capacity: usize) -> usize {
        capacity + capacity / 16 + 2
    }

    /// A buffer for the last `capacity` transitions of `obs_len`-byte observations with the
    /// default frame count. Everything is allocated here.
    pub fn new(obs_len: usize, capacity: usize) -> Result<Self, ReplayError> {
        Self::with_frames(obs_len, capacity, Self::default_frames(capacity))
    }

    /// As [`ReplayBuffer::new`] with `n_frames` observation frames (at least 2).
    pub fn with_frames(
        obs_len: usize,
        capacity: usize,
        n_frames: usize,
    ) -> Result<Self, ReplayError> {
        Self::with_state_slots(obs_len, 0, capacity, n_frames)
    }

    /// A buffer for `obs_len`-byte observations whose last `slots` bytes one-hot encode a state
    /// (see the module documentation; `slots` below 255, and 0 for none), for `capacity`
    /// transitions over `n_frames` frames of `obs_len - slots` bytes.
    pub fn with_state_slots(
        obs_len: usize,
        slots: usize,
        capacity: usize,
        n_frames: usize,
    ) -> Result<Self, ReplayError> {
        if slots >= NO_STATE as usize || (slots > 0 && slots >= obs_len) {
            return Err(ReplayError::InvalidSize(format!(
                "{slots} state slots for {obs_len}-byte observations: at most 254, and fewer \
                 than the observation's bytes"
            )));
        }
        let frame_len = obs_len - slots;
        if obs_len == 0 || capacity == 0 {
            return Err(ReplayError::InvalidSize(format!(
                "obs_len ({obs_len}) and capacity ({capacity}) must be positive"
            )));
        }
        if n_frames < 2 || n_frames > u32::MAX as usize {
            return Err(ReplayError::InvalidSize(format!(
                "n_frames must be in 2..=2^32-1, got {n_frames}"
            )));
        }
        let bytes = n_frames.checked_mul(frame_len).ok_or_else(|| {
            ReplayError::InvalidSize(format!("{n_frames} frames × {frame_len} bytes overflows"))
        })?;
        Ok(ReplayBuffer {
            obs_len,
            slots,
            n_frames,
            capacity,
            frames: vec![0; bytes],
            tr_frame: vec![0; capacity],
            tr_reward: vec![0.0; capacity],
            tr_action: vec![0; capacity],
            tr_terminated: vec![false; capacity],
            tr_state: vec![[NO_STATE; 2]; if slots > 0 { capacity } else { 0 }],
            current_state: NO_STATE,
            tr_tag: Vec::new(),
            write: 0,
            filled: 0,
            current: None,
            next_seq: 0,
            lo: 0,
        })
    }

    /// Heap bytes a buffer of this shape allocates (default frame count).
    pub fn footprint_bytes(obs_len: usize, capacity: usize) -> usize {
        Self::default_frames(capacity) * obs_len + capacity * PER_TRANSITION
    }

    /// Heap bytes of a buffer made by [`ReplayBuffer::with_state_slots`].
    pub fn footprint_bytes_with(
        obs_len: usize,
        slots: usize,
        capacity: usize,
        n_frames: usize,
    ) -> usize {
        let state = if slots > 0 { 2 } else { 0 };
        n_frames * obs_len.saturating_sub(slots) + capacity * (PER_TRANSITION + state)
    }

    /// Heap bytes this buffer holds allocated (capacities of its vectors).
    pub fn heap_bytes(&self) -> usize {
        self.frames.capacity()
            + self.tr_frame.capacity() * 4
            + self.tr_reward.capacity() * 4
            + self.tr_action.capacity() * 2
            + self.tr_terminated.capacity()
            + self.tr_state.capacity() * 2
            + self.tr_tag.capacity()
    }

    /// Gives every transition a tag byte (see the module documentation), 0 until
    /// [`ReplayBuffer::tag_last`] sets it. Allocates `capacity` bytes; does nothing if the
    /// buffer has tags already.
    pub fn enable_tags(&mut self) {
        if self.tr_tag.is_empty() {
            self.tr_tag = vec![0; self.capacity];
        }
    }

    /// Whether transitions carry tags.
    pub fn has_tags(&self) -> bool {
        !self.tr_tag.is_empty()
    }

    /// Sets the tag of the transition pushed last (nothing without tags or transitions).
    pub fn tag_last(&mut self, tag: u8) {
        if self.has_tags() && self.next_seq > self.lo {
            let slot = ((self.next_seq - 1) % self.capacity as u64) as usize;
            self.tr_tag[slot] = tag;
        }
    }

    /// The trailing one-hot state bytes of each observation (0: none).
    pub fn state_slots(&self) -> usize {
        self.slots
    }

    fn frame_len(&self) -> usize {
        self.obs_len - self.slots
    }

    /// The state a one-hot tail encodes: its first non-zero byte, [`NO_STATE`] if none.
    fn decode_state(&self, obs: &[u8]) -> u8 {
        obs[self.frame_len()..]
            .iter()
            .position(|&b| b != 0)
            .map_or(NO_STATE, |i| i as u8)
    }

    /// Observation length in bytes.
    pub fn obs_len(&self) -> usize {
        self.obs_len
    }

    /// Maximum number of transitions held.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Number of observation frames.
    pub fn n_frames(&self) -> usize {
        self.n_frames
    }

    /// Transitions currently held (and sampled from).
    pub fn len(&self) -> usize {
        (self.next_seq - self.lo) as usize
    }

    /// True if no transition is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Transitions pushed since creation.
    pub fn total_pushed(&self) -> u64 {
        self.next_seq
    }

    /// Whether an episode is open (`push` may be called).
    pub fn episode_open(&self) -> bool {
        self.current.is_some()
    }

    fn write_frame(&mut self, obs: &[u8]) -> usize {
        let f = self.write;
        // The frame's old content is lost: drop the oldest transitions that start there (one
        // at most without `push_extra`).
        while self.lo < self.next_seq
            && self.tr_frame[(self.lo % self.capacity as u64) as usize] as usize == f
        {
            self.lo += 1;
        }
        let fl = self.frame_len();
        self.frames[f * fl..(f + 1) * fl].copy_from_slice(&obs[..fl]);
        self.write = (f + 1) % self.n_frames;
        self.filled = (self.filled + 1).min(self.n_frames);
        f
    }

    /// Starts an episode with its first observation. An episode still open is abandoned (its
    /// last observation then starts no transition).
    pub fn start_episode(&mut self, obs: &[u8]) -> Result<(), ReplayError> {
        check_len("obs", self.obs_len, obs.len())?;
        let f = self.write_frame(obs);
        self.current = Some(f);
        if self.slots > 0 {
            self.current_state = self.decode_state(obs);
        }
        Ok(())
    }

    /// Records the transition from the current observation: `action` gave `reward` and
    /// `next_obs`. When `terminated` or `truncated`, the episode ends and the next call must be
    /// [`ReplayBuffer::start_episode`].
    pub fn push(
        &mut self,
        action: usize,
        reward: f32,
        next_obs: &[u8],
        terminated: bool,
        truncated: bool,
    ) -> Result<(), ReplayError> {
        check_len("next_obs", self.obs_len, next_obs.len())?;
        let action16 = u16::try_from(action).map_err(|_| ReplayError::ActionTooLarge(action))?;
        let cur = self.current.ok_or(ReplayError::NoEpisode)?;
        let next = self.write_frame(next_obs);
        debug_assert_eq!(next, (cur + 1) % self.n_frames);
        let slot = (self.next_seq % self.capacity as u64) as usize;
        self.tr_frame[slot] = cur as u32;
        self.tr_reward[slot] = reward;
        self.tr_action[slot] = action16;
        self.tr_terminated[slot] = terminated;
        if self.has_tags() {
            self.tr_tag[slot] = 0;
        }
        if self.slots > 0 {
            let next_state = self.decode_state(next_obs);
            self.tr_state[slot] = [self.current_state, next_state];
            self.current_state = next_state;
        }
        self.advance();
        self.current = if terminated || truncated {
            None
        } else {
            Some(next)
        };
        Ok(())
    }

    fn advance(&mut self) {
        self.next_seq += 1;
        if self.next_seq - self.lo > self.capacity as u64 {
            self.lo = self.next_seq - self.capacity as u64;
        }
    }

    /// Records one more transition on the observation and next observation of the last
    /// [`ReplayBuffer::push`] (CRM's counterfactual experiences), with its own states
    /// (`state`, `next_state` below [`ReplayBuffer::state_slots`], or [`NO_STATE`]), reward and
    /// termination. Only for a buffer with state slots; allocates nothing.
    pub fn push_extra(
        &mut self,
        action: usize,
        reward: f32,
        state: u8,
        next_state: u8,
        terminated: bool,
    ) -> Result<(), ReplayError> {
        if self.slots == 0 {
            return Err(ReplayError::Extra("the buffer has no state slots".into()));
        }
        let in_range = |s: u8| s == NO_STATE || (s as usize) < self.slots;
        if !in_range(state) || !in_range(next_state) {
            return Err(ReplayError::Extra(format!(
                "states {state} -> {next_state} out of range ({} slots)",
                self.slots
            )));
        }
        let action16 = u16::try_from(action).map_err(|_| ReplayError::ActionTooLarge(action))?;
        if self.next_seq == self.lo {
            return Err(ReplayError::Extra("no transition pushed yet".into()));
        }
        let frame = self.tr_frame[((self.next_seq - 1) % self.capacity as u64) as usize];
        let slot = (self.next_seq % self.capacity as u64) as usize;
        self.tr_frame[slot] = frame;
        self.tr_reward[slot] = reward;
        self.tr_action[slot] = action16;
        self.tr_terminated[slot] = terminated;
        self.tr_state[slot] = [state, next_state];
        if self.has_tags() {
            let last = ((self.next_seq - 1) % self.capacity as u64) as usize;
            self.tr_tag[slot] = self.tr_tag[last];
        }
        self.advance();
        Ok(())
    }

    /// The transition with push sequence number `seq`, if still held.
    pub fn get(&self, seq: u64) -> Option<Transition<'_>> {
        if seq < self.lo || seq >= self.next_seq {
            return None;
        }
        Some(self.at_slot((seq % self.capacity as u64) as usize))
    }

    /// The transition stored in `slot`.
    #[inline]
    fn at_slot(&self, slot: usize) -> Transition<'_> {
        let f = self.tr_frame[slot] as usize;
        let nf = if f + 1 == self.n_frames { 0 } else { f + 1 };
        let fl = self.frame_len();
        Transition {
            obs: &self.frames[f * fl..(f + 1) * fl],
            action: self.tr_action[slot] as usize,
            reward: self.tr_reward[slot],
            next_obs: &self.frames[nf * fl..(nf + 1) * fl],
            terminated: self.tr_terminated[slot],
            states: (self.slots > 0).then(|| self.tr_state[slot]),
            tag: self.tr_tag.get(slot).copied(),
        }
    }

    /// Fills `batch` with transitions drawn uniformly with replacement from those held
    /// (SB3's `ReplayBuffer.sample`), using `rng`. Allocates nothing.
    pub fn sample<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        batch: &mut ReplayBatch,
    ) -> Result<(), ReplayError> {
        let n = batch.len();
        check_len("batch.obs", n * self.obs_len, batch.obs.len())?;
        check_len("batch.next_obs", n * self.obs_len, batch.next_obs.len())?;
        check_len("batch.rewards", n, batch.rewards.len())?;
        check_len("batch.terminated", n, batch.terminated.len())?;
        check_len("batch.seq", n, batch.seq.len())?;
        check_len("batch.tags", n, batch.tags.len())?;
        let len = self.len() as u64;
        if len == 0 {
            return Err(ReplayError::Empty);
        }
        let (ol, fl) = (self.obs_len, self.frame_len());
        let one_hot = |out: &mut [u8], state: u8| {
            out.fill(0);
            if let Some(b) = out.get_mut(state as usize) {
                *b = 1;
            }
        };
        // Draw the whole batch first and ask for its transitions' entries, then for their
        // frames, so that the cache misses of the n random entries and then of the 2·n random
        // frames overlap instead of coming one copy at a time. A held transition's slot is the
        // oldest one's plus its distance from it, modulo the capacity (no division per draw).
        let cap = self.capacity;
        let lo_slot = (self.lo % cap as u64) as usize;
        let slot_of = |seq: u64| {
            let s = lo_slot + (seq - self.lo) as usize;
            if s >= cap { s - cap } else { s }
        };
        for b in 0..n {
            let seq = self.lo + rng.random_range(0..len);
            batch.seq[b] = seq;
            self.prefetch_entry(slot_of(seq));
        }
        for &seq in &batch.seq[..n] {
            self.prefetch_frames(slot_of(seq));
        }
        for b in 0..n {
            let t = self.at_slot(slot_of(batch.seq[b]));
            let (obs, next) = (
                &mut batch.obs[b * ol..(b + 1) * ol],
                &mut batch.next_obs[b * ol..(b + 1) * ol],
            );
            obs[..fl].copy_from_slice(t.obs);
            next[..fl].copy_from_slice(t.next_obs);
            if let Some([u, v]) = t.states {
                one_hot(&mut obs[fl..], u);
                one_hot(&mut next[fl..], v);
            }
            batch.actions[b] = t.action;
            batch.rewards[b] = t.reward;
            batch.terminated[b] = t.terminated;
            batch.tags[b] = t.tag.unwrap_or(0);
            batch.discounts[b] = 1.0;
        }
        Ok(())
    }

    /// Hints the CPU to bring the entries of the transition in `slot` into the cache: its
    /// frame index, action, reward, termination, tag and states (a no-op off x86_64).
    #[inline]
    fn prefetch_entry(&self, slot: usize) {
        prefetch(&self.tr_frame[slot]);
        prefetch(&self.tr_action[slot]);
        prefetch(&self.tr_reward[slot]);
        prefetch(&self.tr_terminated[slot]);
        if let Some(tag) = self.tr_tag.get(slot) {
            prefetch(tag);
        }
        if let Some(states) = self.tr_state.get(slot) {
            prefetch(states);
        }
    }

    /// Hints the CPU to bring the frame and next frame of the transition in `slot` into the
    /// cache: every cache line they touch, also the last one of a frame that does not start
    /// on a line (a no-op off x86_64).
    #[inline]
    fn prefetch_frames(&self, slot: usize) {
        let f = self.tr_frame[slot] as usize;
        let fl = self.frame_len();
        let nf = if f + 1 == self.n_frames { 0 } else { f + 1 };
        for frame in [f, nf] {
            let bytes = &self.frames[frame * fl..(frame + 1) * fl];
            for line in bytes.chunks(64) {
                prefetch(&line[0]);
            }
            if let Some(last) = bytes.last() {
                prefetch(last);
            }
        }
    }

    /// Whether transition `seq + 1` is the next step of the same episode as `seq`: both held,
    /// `seq` did not end the episode, and the next starts on the frame `seq` ended on (a CRM
    /// experience shares its step's frame, a new episode starts on a fresh one).
    fn continues(&self, seq: u64) -> bool {
        if seq + 1 >= self.next_seq || seq < self.lo {
            return false;
        }
        let (a, b) = (
            (seq % self.capacity as u64) as usize,
            ((seq + 1) % self.capacity as u64) as usize,
        );
        !self.tr_terminated[a]
            && self.tr_frame[b] as usize == (self.tr_frame[a] as usize + 1) % self.n_frames
    }

    /// As [`ReplayBuffer::sample`], with `n`-step returns: from each drawn transition, the
    /// rewards of up to `n` steps of its episode, discounted by `gamma`, with the next
    /// observation and `terminated` of the last of them and `discounts` = γ^m for the m steps
    /// taken (fewer than `n` where the episode ended, or its later steps are not stored yet).
    /// `n = 1` draws what [`ReplayBuffer::sample`] draws, with `discounts` = γ. Allocates
    /// nothing.
    pub fn sample_n_step<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        batch: &mut ReplayBatch,
        n: usize,
        gamma: f32,
    ) -> Result<(), ReplayError> {
        self.sample(rng, batch)?;
        check_len("batch.discounts", batch.len(), batch.discounts.len())?;
        let (ol, fl) = (self.obs_len, self.frame_len());
        for b in 0..batch.len() {
            let first = batch.seq[b];
            let (mut last, mut reward, mut discount) = (first, batch.rewards[b], gamma);
            while ((last - first) as usize) + 1 < n.max(1) && self.continues(last) {
                last += 1;
                let t = self.get(last).expect("a continuing transition is held");
                reward += discount * t.reward;
                discount *= gamma;
            }
            batch.rewards[b] = reward;
            batch.discounts[b] = discount;
            if last != first {
                let t = self.get(last).expect("held");
                let next = &mut batch.next_obs[b * ol..(b + 1) * ol];
                next[..fl].copy_from_slice(t.next_obs);
                if let Some([_, v]) = t.states {
                    next[fl..].fill(0);
                    if let Some(x) = next[fl..].get_mut(v as usize) {
                        *x = 1;
                    }
                }
                batch.terminated[b] = t.terminated;
            }
        }
        Ok(())
    }
}

/// Hints the CPU to bring the cache line holding `value` into all levels of the cache (a no-op
/// off x86_64).
#[inline(always)]
fn prefetch<T>(value: &T) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        // SAFETY: SSE, which `_mm_prefetch` needs, is part of every x86_64 CPU; a prefetch
        // only hints the cache and never faults, and the pointer comes from a live reference
        // anyway.
        unsafe { _mm_prefetch::<_MM_HINT_T0>((value as *const T).cast()) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = value;
}
