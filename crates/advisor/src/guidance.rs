//! The advisor as [`Guidance`]: Eq. 3's weights and rescaling, per-episode statistics.

use srdqn_dqn::{Guidance, GuidanceStats};

use crate::{Advisor, FeatureMap, Mode};

impl<F: FeatureMap> Guidance for Advisor<F> {
    fn active(&self) -> bool {
        self.mode != Mode::None
    }

    fn on_reset(&mut self, _obs: &[u8]) {
        self.features.reset();
        self.last_valid = false;
    }

    fn advise(&mut self, obs: &[u8]) {
        let timer = self.clock.start();
        if !self.unchanged(obs) {
            let answer = self.answer(obs);
            self.remember(obs, answer);
        }
        self.clock.stop(timer);
        self.stats.advised_steps += (self.suggested != 0) as u64;
    }

    fn advised_mask(&self) -> u64 {
        self.suggested
    }

    fn exploration_weights(&mut self, weights: &mut [f64]) -> bool {
        if !self.mode.explores() || self.suggested == 0 {
            return false;
        }
        for (a, w) in weights.iter_mut().enumerate() {
            *w = self.weight(a);
        }
        true
    }

    fn rescale_q(&mut self, epsilon: f64, q: &mut [f32]) {
        // With A_π empty every factor is the same: the argmax cannot change.
        if !self.mode.exploits() || self.suggested == 0 {
            return;
        }
        match self.rescale {
            crate::Rescale::Paper => {
                for (a, v) in q.iter_mut().enumerate() {
                    *v *= (1.0 + epsilon * self.weight(a)) as f32;
                }
            }
            crate::Rescale::Shifted => {
                let m = q.iter().copied().fold(f32::INFINITY, f32::min);
                for (a, v) in q.iter_mut().enumerate() {
                    *v = m + (*v - m) * (1.0 + epsilon * self.weight(a)) as f32;
                }
            }
        }
    }

    fn on_action(&mut self, action: usize, _explored: bool) {
        self.stats.followed_steps += (self.suggested & (1 << action) != 0) as u64;
    }

    fn take_stats(&mut self) -> GuidanceStats {
        GuidanceStats {
            nanos: self.clock.take(),
            ..std::mem::take(&mut self.stats)
        }
    }
}
