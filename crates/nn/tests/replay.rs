//! Replay buffer: episode boundaries, final observations, wrap-around, eviction, sampling
//! distribution and memory footprint.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use srdqn_nn::{ReplayBatch, ReplayBuffer, ReplayError};

/// An observation that names its episode and step.
fn ob(len: usize, episode: usize, t: usize) -> Vec<u8> {
    let mut v = vec![0u8; len];
    v[0] = episode as u8;
    v[1] = t as u8;
    for (i, x) in v.iter_mut().enumerate().skip(2) {
        *x = (episode * 7 + t * 3 + i) as u8;
    }
    v
}

#[derive(Debug, Clone, PartialEq)]
struct Tr {
    obs: Vec<u8>,
    action: usize,
    reward: f32,
    next: Vec<u8>,
    terminated: bool,
}

#[test]
fn episode_boundaries_and_final_observations() {
    let len = 5;
    let mut buf = ReplayBuffer::new(len, 100).unwrap();
    assert!(matches!(
        buf.push(0, 0.0, &ob(len, 0, 1), false, false),
        Err(ReplayError::NoEpisode)
    ));
    // Episode 0: 3 steps, terminated. Episode 1: 2 steps, truncated. Episode 2: 1 step, open.
    buf.start_episode(&ob(len, 0, 0)).unwrap();
    buf.push(1, 0.1, &ob(len, 0, 1), false, false).unwrap();
    buf.push(2, 0.2, &ob(len, 0, 2), false, false).unwrap();
    buf.push(3, 1.0, &ob(len, 0, 3), true, false).unwrap();
    assert!(!buf.episode_open());
    assert_eq!(
        buf.push(0, 0.0, &ob(len, 9, 9), false, false),
        Err(ReplayError::NoEpisode)
    );
    buf.start_episode(&ob(len, 1, 0)).unwrap();
    buf.push(4, 0.4, &ob(len, 1, 1), false, false).unwrap();
    buf.push(5, 0.5, &ob(len, 1, 2), false, true).unwrap();
    buf.start_episode(&ob(len, 2, 0)).unwrap();
    buf.push(6, 0.6, &ob(len, 2, 1), false, false).unwrap();
    assert!(buf.episode_open());
    assert_eq!(buf.len(), 6);

    let want = [
        (0, 0, 1, 0.1, false),
        (0, 1, 2, 0.2, false),
        (0, 2, 3, 1.0, true), // terminal observation kept as next_obs
        (1, 0, 4, 0.4, false),
        (1, 1, 5, 0.5, false), // truncated: real final observation, not terminated
        (2, 0, 6, 0.6, false),
    ];
    for (seq, &(e, t, a, r, term)) in want.iter().enumerate() {
        let got = buf.get(seq as u64).unwrap();
        assert_eq!(got.obs, &ob(len, e, t)[..], "seq {seq} obs");
        assert_eq!(got.next_obs, &ob(len, e, t + 1)[..], "seq {seq} next_obs");
        assert_eq!(
            (got.action, got.reward, got.terminated),
            (a, r, term),
            "seq {seq}"
        );
    }
    assert!(buf.get(6).is_none());
    // 3 + 1 + 2 + 1 + 1 + 1 frames: each observation once, final ones included.
    let mut frames = std::collections::HashSet::new();
    for seq in 0..6 {
        let t = buf.get(seq).unwrap();
        frames.insert(t.obs.to_vec());
        frames.insert(t.next_obs.to_vec());
    }
    assert_eq!(frames.len(), 9);
}

#[test]
fn abandoning_an_open_episode_keeps_earlier_transitions() {
    let mut buf = ReplayBuffer::new(3, 10).unwrap();
    buf.start_episode(&ob(3, 0, 0)).unwrap();
    buf.push(1, 1.0, &ob(3, 0, 1), false, false).unwrap();
    buf.start_episode(&ob(3, 1, 0)).unwrap(); // e.g. the run was interrupted
    buf.push(2, 2.0, &ob(3, 1, 1), false, false).unwrap();
    assert_eq!(buf.len(), 2);
    assert_eq!(buf.get(0).unwrap().next_obs, &ob(3, 0, 1)[..]);
    assert_eq!(buf.get(1).unwrap().obs, &ob(3, 1, 0)[..]);
}

/// Random episodes against a model that keeps every transition in full: the buffer must hold
/// exactly the newest transitions that fit (by capacity and by frames) and return them intact.
fn wrap_around_against_model(capacity: usize, n_frames: usize, max_len: usize, seed: u64) {
    let len = 4;
    let mut buf = ReplayBuffer::with_frames(len, capacity, n_frames).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut model: Vec<Tr> = Vec::new();
    // Global index of the frame holding each transition's observation.
    let mut obs_frame: Vec<u64> = Vec::new();
    let mut frames_written = 0u64;
    let mut episode = 0;
    while model.len() < capacity * 7 + 13 {
        let ep_len = rng.random_range(1..=max_len);
        let mut cur = ob(len, episode, 0);
        buf.start_episode(&cur).unwrap();
        let mut cur_frame = frames_written;
        frames_written += 1;
        for t in 0..ep_len {
            let next = ob(len, episode, t + 1);
            let last = t + 1 == ep_len;
            let terminated = last && rng.random_bool(0.5);
            let truncated = last && !terminated;
            let action = rng.random_range(0..7);
            let reward = rng.random_range(-1.0f32..1.0);
            buf.push(action, reward, &next, terminated, truncated)
                .unwrap();
            model.push(Tr {
                obs: cur.clone(),
                action,
                reward,
                next: next.clone(),
                terminated,
            });
            obs_frame.push(cur_frame);
            cur_frame = frames_written;
            frames_written += 1;
            cur = next;

            // Expected held range: newest `capacity`, and observation frame still alive.
            let total = model.len() as u64;
            let oldest_frame = frames_written.saturating_sub(n_frames as u64);
            let lo = (0..total)
                .find(|&s| s + capacity as u64 >= total && obs_frame[s as usize] >= oldest_frame)
                .unwrap();
            assert_eq!(buf.len() as u64, total - lo, "after {total} pushes");
            assert!(buf.get(lo.wrapping_sub(1)).is_none() || lo == 0);
        }
        episode += 1;
    }
    let total = model.len() as u64;
    let lo = total - buf.len() as u64;
    for s in lo..total {
        let got = buf.get(s).unwrap();
        let want = &model[s as usize];
        assert_eq!(got.obs, &want.obs[..], "seq {s}");
        assert_eq!(got.next_obs, &want.next[..], "seq {s}");
        assert_eq!(
            (got.action, got.reward, got.terminated),
            (want.action, want.reward, want.terminated)
        );
    }
    if lo > 0 {
        assert!(buf.get(lo - 1).is_none());
    }
}

#[test]
fn wrap_around_long_episodes_hold_exactly_capacity() {
    // Episodes of 20–40 steps: the default frame slack (1/16) suffices.
    let cap = 64;
    wrap_around_against_model(cap, ReplayBuffer::default_frames(cap), 40, 1);
    let mut buf = ReplayBuffer::new(2, cap).unwrap();
    buf.start_episode(&[0, 0]).unwrap();
    for t in 0..1000 {
        buf.push(0, 0.0, &[(t % 200) as u8, 1], false, t % 25 == 24)
            .unwrap();
        if t % 25 == 24 {
            buf.start_episode(&[0, 0]).unwrap();
        }
    }
    assert_eq!(buf.len(), cap);
}

#[test]
fn wrap_around_short_episodes_evict_by_frames() {
    wrap_around_against_model(50, ReplayBuffer::default_frames(50), 3, 2);
    wrap_around_against_model(17, 18, 5, 3);
    wrap_around_against_model(5, 2, 1, 4); // smallest frame ring
    wrap_around_against_model(8, 40, 4, 5); // many spare frames
}

#[test]
fn sampling_is_uniform_chi_square() {
    let cap = 40;
    let mut buf = ReplayBuffer::new(3, cap).unwrap();
    buf.start_episode(&[0, 0, 0]).unwrap();
    // 130 transitions in episodes of 20: the buffer wraps and holds seqs 90..130.
    for t in 0..130usize {
        let done = t % 20 == 19;
        buf.push(t % 4, t as f32, &[(t + 1) as u8, 0, 0], done, false)
            .unwrap();
        if done {
            buf.start_episode(&[(t + 1) as u8, 1, 0]).unwrap();
        }
    }
    assert_eq!(buf.len(), cap);
    let mut rng = Pcg64Mcg::seed_from_u64(7);
    let mut batch = ReplayBatch::new(32, 3);
    let mut counts = vec![0u64; cap];
    let draws = 5000;
    for _ in 0..draws {
        buf.sample(&mut rng, &mut batch).unwrap();
        for b in 0..32 {
            let s = batch.seq[b];
            assert!((90..130).contains(&s), "sampled evicted seq {s}");
            // The batch row is that transition.
            assert_eq!(batch.rewards[b], s as f32);
            assert_eq!(batch.actions[b], s as usize % 4);
            assert_eq!(batch.terminated[b], s % 20 == 19);
            assert_eq!(batch.next_obs[b * 3], (s + 1) as u8);
            counts[(s - 90) as usize] += 1;
        }
    }
    let n = (draws * 32) as f64;
    let e = n / cap as f64;
    let chi2: f64 = counts.iter().map(|&c| (c as f64 - e).powi(2) / e).sum();
    // 39 degrees of freedom: P(χ² > 72.05) = 0.001.
    assert!(chi2 < 72.05, "chi-square {chi2} for counts {counts:?}");
    // And not suspiciously perfect (P(χ² < 17.8) ≈ 0.001).
    assert!(
        chi2 > 17.8,
        "chi-square {chi2} is too small for random sampling"
    );
}

#[test]
fn sampling_is_deterministic_per_seed() {
    let mut buf = ReplayBuffer::new(2, 100).unwrap();
    buf.start_episode(&[0, 0]).unwrap();
    for t in 0..100u8 {
        buf.push(0, t as f32, &[t, 1], false, false).unwrap();
    }
    let draw = |seed| {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let mut b = ReplayBatch::new(16, 2);
        buf.sample(&mut rng, &mut b).unwrap();
        b
    };
    assert_eq!(draw(3), draw(3));
    assert_ne!(draw(3).seq, draw(4).seq);
}

#[test]
fn errors_not_panics() {
    assert!(ReplayBuffer::new(0, 10).is_err());
    assert!(ReplayBuffer::new(10, 0).is_err());
    assert!(ReplayBuffer::with_frames(10, 10, 1).is_err());
    let mut buf = ReplayBuffer::new(4, 10).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(0);
    let mut batch = ReplayBatch::new(2, 4);
    assert_eq!(buf.sample(&mut rng, &mut batch), Err(ReplayError::Empty));
    assert!(matches!(
        buf.start_episode(&[0; 3]),
        Err(ReplayError::Length { .. })
    ));
    buf.start_episode(&[0; 4]).unwrap();
    assert!(matches!(
        buf.push(0, 0.0, &[0; 5], false, false),
        Err(ReplayError::Length { .. })
    ));
    assert_eq!(
        buf.push(70000, 0.0, &[0; 4], false, false),
        Err(ReplayError::ActionTooLarge(70000))
    );
    buf.push(1, 0.0, &[1; 4], false, false).unwrap();
    let mut wrong = ReplayBatch::new(2, 3);
    assert!(matches!(
        buf.sample(&mut rng, &mut wrong),
        Err(ReplayError::Length { .. })
    ));
    buf.sample(&mut rng, &mut batch).unwrap();
    assert_eq!(batch.actions, [1, 1]);
}

#[test]
fn one_million_doorkey_transitions_fit_in_170_mb() {
    let computed = ReplayBuffer::footprint_bytes(147, 1_000_000);
    assert!(computed <= 170_000_000, "{computed} bytes");
    // Observations dominate: at most 147 bytes per frame plus 11 per transition.
    assert_eq!(
        computed,
        ReplayBuffer::default_frames(1_000_000) * 147 + 11 * 1_000_000
    );
    // The real allocation is what was computed.
    let buf = ReplayBuffer::new(147, 1_000_000).unwrap();
    assert_eq!(buf.heap_bytes(), computed);
    assert_eq!(buf.capacity(), 1_000_000);
}

/// `obs` followed by the one-hot of `state` over `slots` bytes (`NO_STATE`: zeros).
fn with_state(obs: &[u8], slots: usize, state: u8) -> Vec<u8> {
    let mut v = obs.to_vec();
    v.extend((0..slots).map(|i| (i == state as usize) as u8));
    v
}

#[test]
fn state_slots_store_the_frame_once_and_rebuild_the_one_hot() {
    use srdqn_nn::NO_STATE;
    let (env_len, slots) = (4, 3);
    let len = env_len + slots;
    let mut buf = ReplayBuffer::with_state_slots(len, slots, 12, 8).unwrap();
    // Frames hold the env part only: 8 frames × 4 bytes, plus 2 state bytes per transition.
    assert_eq!(
        ReplayBuffer::footprint_bytes_with(len, slots, 12, 8),
        8 * 4 + 12 * (11 + 2)
    );
    assert!(
        buf.push_extra(0, 0.0, 0, 1, false).is_err(),
        "nothing pushed yet"
    );
    buf.start_episode(&with_state(&ob(env_len, 0, 0), slots, 0))
        .unwrap();
    buf.push(
        2,
        0.5,
        &with_state(&ob(env_len, 0, 1), slots, 1),
        false,
        false,
    )
    .unwrap();
    // Two counterfactuals of that step: from state 1 (to the terminal, done) and state 2.
    buf.push_extra(2, 1.5, 1, NO_STATE, true).unwrap();
    buf.push_extra(2, 0.25, 2, 2, false).unwrap();
    assert!(
        buf.push_extra(2, 0.0, 3, 0, false).is_err(),
        "state 3 of 3 slots"
    );
    buf.push(
        4,
        0.0,
        &with_state(&ob(env_len, 0, 2), slots, NO_STATE),
        true,
        false,
    )
    .unwrap();
    assert_eq!(buf.len(), 4);
    let t: Vec<_> = (0..4).map(|s| buf.get(s).unwrap()).collect();
    for x in &t[..3] {
        assert_eq!(
            (x.obs, x.next_obs),
            (&ob(env_len, 0, 0)[..], &ob(env_len, 0, 1)[..])
        );
        assert_eq!(x.action, 2);
    }
    assert_eq!(t[0].states, Some([0, 1]));
    assert_eq!(
        (t[1].states, t[1].reward, t[1].terminated),
        (Some([1, NO_STATE]), 1.5, true)
    );
    assert_eq!(
        (t[2].states, t[2].reward, t[2].terminated),
        (Some([2, 2]), 0.25, false)
    );
    assert_eq!(
        (t[3].obs, t[3].states),
        (&ob(env_len, 0, 1)[..], Some([1, NO_STATE]))
    );
    // Sampling rebuilds the full observations.
    let mut batch = ReplayBatch::new(64, len);
    buf.sample(&mut Pcg64Mcg::seed_from_u64(3), &mut batch)
        .unwrap();
    for b in 0..64 {
        let x = buf.get(batch.seq[b]).unwrap();
        let [u, v] = x.states.unwrap();
        assert_eq!(
            &batch.obs[b * len..(b + 1) * len],
            &with_state(x.obs, slots, u)[..]
        );
        assert_eq!(
            &batch.next_obs[b * len..(b + 1) * len],
            &with_state(x.next_obs, slots, v)[..]
        );
        assert_eq!(
            (batch.rewards[b], batch.terminated[b]),
            (x.reward, x.terminated)
        );
    }
    // Round trip through the checkpoint bytes.
    let mut bytes = Vec::new();
    buf.write_to(&mut bytes).unwrap();
    let back = ReplayBuffer::read_from(&mut bytes.as_slice()).unwrap();
    for s in 0..4 {
        assert_eq!(back.get(s), buf.get(s));
    }
    for cut in [8, 16, 17, bytes.len() - 1] {
        assert!(
            ReplayBuffer::read_from(&mut &bytes[..cut]).is_err(),
            "cut {cut}"
        );
    }
    let mut bad = bytes.clone();
    let last = bad.len() - 1;
    bad[last] = 7; // a state beyond the slots
    assert!(ReplayBuffer::read_from(&mut bad.as_slice()).is_err());
    // A plain buffer refuses extras.
    let mut plain = ReplayBuffer::new(len, 4).unwrap();
    plain.start_episode(&ob(len, 0, 0)).unwrap();
    plain.push(0, 0.0, &ob(len, 0, 1), false, false).unwrap();
    assert!(plain.push_extra(0, 0.0, 0, 0, false).is_err());
}

#[test]
fn overwriting_a_frame_evicts_every_transition_that_starts_there() {
    let (env_len, slots) = (2, 3);
    let len = env_len + slots;
    // 4 frames, room for 100 transitions: frames decide.
    let mut buf = ReplayBuffer::with_state_slots(len, slots, 100, 4).unwrap();
    buf.start_episode(&with_state(&ob(env_len, 0, 0), slots, 0))
        .unwrap();
    for t in 1..=6 {
        buf.push(
            0,
            t as f32,
            &with_state(&ob(env_len, 0, t), slots, 0),
            false,
            false,
        )
        .unwrap();
        buf.push_extra(0, t as f32, 1, 1, false).unwrap();
        buf.push_extra(0, t as f32, 2, 2, false).unwrap();
        // Held: the steps whose two frames are both still in the ring (the last 3).
        let steps = t.min(3);
        assert_eq!(buf.len(), 3 * steps, "after step {t}");
        let first = buf.get(buf.total_pushed() - buf.len() as u64).unwrap();
        assert_eq!(first.reward, (t + 1 - steps) as f32);
        assert_eq!(first.states, Some([0, 0]));
    }
}

#[test]
fn n_step_returns_stop_at_episode_ends_and_at_the_newest_step() {
    // Episodes: A 3 steps, terminated; B 4 steps, truncated; C 2 steps, still open.
    // Rewards: step t of episode e pays 10·e + t; the observation after it is [e, t + 1].
    let lens = [(3usize, true), (4, false), (2, false)];
    let mut buf = ReplayBuffer::new(2, 64).unwrap();
    let mut model = Vec::new(); // (episode, t, reward, terminated, last of its episode)
    for (e, &(len, terminated)) in lens.iter().enumerate() {
        buf.start_episode(&[e as u8, 0]).unwrap();
        for t in 0..len {
            let end = t + 1 == len && e < 2;
            let r = (10 * e + t) as f32;
            buf.push(
                0,
                r,
                &[e as u8, t as u8 + 1],
                end && terminated,
                end && !terminated,
            )
            .unwrap();
            model.push((e, t, r, end && terminated, t + 1 == len));
        }
    }
    let (n, gamma) = (3usize, 0.5f32);
    let mut batch = ReplayBatch::new(256, 2);
    buf.sample_n_step(&mut Pcg64Mcg::seed_from_u64(3), &mut batch, n, gamma)
        .unwrap();
    let mut seen = std::collections::BTreeSet::new();
    for b in 0..batch.len() {
        let seq = batch.seq[b] as usize;
        seen.insert(seq);
        let (e, t, ..) = model[seq];
        // The steps taken: up to n, within the episode, among those pushed.
        let mut m = 1;
        while m < n && !model[seq + m - 1].4 && seq + m < model.len() {
            m += 1;
        }
        let want: f32 = (0..m)
            .map(|k| gamma.powi(k as i32) * model[seq + k].2)
            .sum();
        assert_eq!(batch.rewards[b], want, "seq {seq}");
        assert_eq!(batch.discounts[b], gamma.powi(m as i32), "seq {seq}");
        assert_eq!(
            batch.next_obs[2 * b..2 * b + 2],
            [e as u8, (t + m) as u8],
            "seq {seq}"
        );
        assert_eq!(batch.terminated[b], model[seq + m - 1].3, "seq {seq}");
        assert_eq!(batch.obs[2 * b..2 * b + 2], [e as u8, t as u8], "seq {seq}");
    }
    assert_eq!(
        seen.len(),
        model.len(),
        "every transition drawn at least once"
    );
    // One step is the plain sample, with γ as the discount.
    let (mut one, mut plain) = (ReplayBatch::new(16, 2), ReplayBatch::new(16, 2));
    buf.sample_n_step(&mut Pcg64Mcg::seed_from_u64(4), &mut one, 1, gamma)
        .unwrap();
    buf.sample(&mut Pcg64Mcg::seed_from_u64(4), &mut plain)
        .unwrap();
    assert_eq!((one.rewards, one.next_obs), (plain.rewards, plain.next_obs));
    assert!(one.discounts.iter().all(|&d| d == gamma));
}
