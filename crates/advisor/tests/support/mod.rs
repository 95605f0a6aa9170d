//! What the advisor's test binaries share.

use rand::{RngExt, SeedableRng};
use srdqn_dqn::Guidance;
use srdqn_env::Environment;

/// Episodes won (of `episodes`, seeds `seed..`) by an agent that takes a uniformly random
/// suggested action, or a uniformly random action when there is no advice.
pub fn follow<E: Environment, G: Guidance>(
    env: &mut E,
    adv: &mut G,
    episodes: u64,
    seed: u64,
) -> u64 {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let n = env.spec().num_actions();
    let mut obs = vec![0u8; env.spec().obs_len()];
    let mut w = vec![0.0; n];
    let mut wins = 0;
    for e in 0..episodes {
        env.reset(Some(seed + e), &mut obs);
        adv.on_reset(&obs);
        loop {
            adv.advise(&obs);
            let a = if adv.exploration_weights(&mut w) {
                let best: Vec<usize> = (0..n).filter(|&a| w[a] > 0.5).collect();
                best[rng.random_range(0..best.len())]
            } else {
                rng.random_range(0..n)
            };
            let s = env.step(a, &mut obs);
            if s.done() {
                wins += (s.reward > 0.0) as u64;
                break;
            }
        }
    }
    wins
}
