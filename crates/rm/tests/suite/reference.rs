//! The reference's OfficeWorld machines (tests/data/t1..t4.txt, copied from
//! RodrigoToroIcarte/reward_machines) parse and behave as the facts document (domains.md §2.3).

use srdqn_rm::{Labels, RewardMachine, Transition};

use crate::{l, machine, run, show, state};

pub fn reference(n: usize) -> RewardMachine {
    let text = match n {
        1 => include_str!("../data/t1.txt"),
        2 => include_str!("../data/t2.txt"),
        3 => include_str!("../data/t3.txt"),
        4 => include_str!("../data/t4.txt"),
        _ => unreachable!(),
    };
    machine(&format!("t{n}.txt"), text)
}

#[test]
fn states_terminals_and_transition_counts() {
    // (file, live state numbers, terminal numbers, transitions): the table of §2.3. The one-hot
    // widths 2 + 2 + 4 + 4 = 12 are the reference's Office-v0 slots.
    let expected: [(usize, &[u32], &[u32], usize); 4] = [
        (1, &[0, 1], &[2], 4),
        (2, &[0, 1], &[2], 4),
        (3, &[0, 2, 3, 4], &[1], 9),
        (4, &[0, 1, 2, 3], &[4], 8),
    ];
    for (n, live, terminal, transitions) in expected {
        let rm = reference(n);
        let numbers: Vec<u32> = rm.states().map(|u| rm.state_number(u)).collect();
        assert_eq!(&numbers[..live.len()], live, "t{n}");
        assert_eq!(&numbers[live.len()..], terminal, "t{n}");
        assert_eq!(rm.num_live_states(), live.len(), "t{n}");
        assert_eq!(rm.rules().count(), transitions, "t{n}");
        assert_eq!(rm.state_number(rm.initial()), 0);
        assert!(terminal.iter().all(|&t| rm.is_terminal(state(&rm, t))));
    }
}

#[test]
fn t1_deliver_coffee() {
    let rm = reference(1);
    assert_eq!(run(&rm, "- a f - f g"), ["0", "0", "1", "1", "1", "T2 r1"]);
    assert_eq!(run(&rm, "g f e g"), ["0", "1", "1", "T2 r1"]);
    // A decoration ends it everywhere with 0 (the reference pays 1 from state 1: not here).
    assert_eq!(run(&rm, "n"), ["fell"]);
    assert_eq!(run(&rm, "f n"), ["1", "fell"]);
    assert_eq!(rm.propositions(), l("fgn"));
}

#[test]
fn t2_deliver_mail() {
    let rm = reference(2);
    assert_eq!(run(&rm, "f g e a g"), ["0", "0", "1", "1", "T2 r1"]);
    assert_eq!(run(&rm, "e n"), ["1", "fell"]);
}

#[test]
fn t3_coffee_and_mail_in_either_order() {
    let rm = reference(3);
    assert_eq!(run(&rm, "g f f g e g"), ["0", "3", "3", "3", "4", "T1 r1"]);
    assert_eq!(run(&rm, "e e g f a g"), ["2", "2", "2", "4", "4", "T1 r1"]);
    assert_eq!(run(&rm, "f e n"), ["3", "4", "fell"]);
    // Coffee and mail on one cell: `e&!n` is tried first (file order) and wins, to 2.
    assert_eq!(run(&rm, "ef"), ["2"]);
}

#[test]
fn t4_patrol_in_order() {
    let rm = reference(4);
    assert_eq!(
        run(&rm, "b a c b d c a d"),
        ["0", "1", "1", "2", "2", "3", "3", "T4 r1"]
    );
    assert_eq!(run(&rm, "a b c n"), ["1", "2", "3", "fell"]);
}

#[test]
fn every_label_of_the_office_map_is_matched_or_falls_off_on_a_decoration() {
    // The OfficeWorld cells carry one letter each (or none); only `n` leaves the machines.
    for n in 1..=4 {
        let rm = reference(n);
        for u in rm.states().filter(|&u| !rm.is_terminal(u)) {
            for letters in ["", "a", "b", "c", "d", "e", "f", "g"] {
                let t = rm.step(u, l(letters));
                assert!(!matches!(t, Transition::FellOff), "t{n} {u:?} {letters}");
            }
            assert_eq!(rm.step(u, l("n")), Transition::FellOff, "t{n}");
            assert_eq!(
                show(&rm, rm.step(u, Labels::EMPTY)),
                rm.state_number(u).to_string()
            );
        }
    }
}

#[test]
fn t1_potentials_are_the_references() {
    // domains.md §2.3, run on the reference: Φ(0) = −0.9, Φ(1) = −1, Φ(T) = 0 with
    // rs_gamma = 0.9; shaping: self-loop at 0 → +0.09, 0→1 → 0.0, 1→T → 2.0 (with the reward).
    let rm = reference(1);
    let phi = rm.potentials(0.9).unwrap();
    let (u0, u1, t) = (state(&rm, 0), state(&rm, 1), state(&rm, 2));
    assert_eq!(phi.phi(u0), -0.9);
    assert_eq!(phi.phi(u1), -1.0);
    assert_eq!(phi.phi(t), 0.0);
    assert!((phi.shaping(u0, Some(u0), 0.9) - 0.09).abs() < 1e-12);
    assert!(phi.shaping(u0, Some(u1), 0.9).abs() < 1e-12);
    assert_eq!(1.0 + phi.shaping(u1, Some(t), 0.9), 2.0);
    // Terminal (fell off, or the env terminated): the terminal potential, 0.
    assert_eq!(phi.shaping(u1, None, 0.9), 1.0);
    // The learner's γ multiplies Φ(u′); rs_gamma only made Φ: with γ = 0.5 the self-loop at
    // 0 is 0.5·(−0.9) + 0.9.
    assert!((phi.shaping(u0, Some(u0), 0.5) - 0.45).abs() < 1e-12);
}

#[test]
fn potentials_of_t3_and_t4_follow_the_chain() {
    // V(u) = γ^(steps to the goal − 1): t4 from 0 needs 4 transitions.
    let rm = reference(4);
    let phi = rm.potentials(0.9).unwrap();
    for (n, v) in [(0, 0.729), (1, 0.81), (2, 0.9), (3, 1.0), (4, 0.0)] {
        assert!((phi.phi(state(&rm, n)) + v).abs() < 1e-9, "t4 state {n}");
    }
    let rm = reference(3);
    let phi = rm.potentials(0.5).unwrap();
    for (n, v) in [(0, 0.25), (2, 0.5), (3, 0.5), (4, 1.0), (1, 0.0)] {
        assert!((phi.phi(state(&rm, n)) + v).abs() < 1e-9, "t3 state {n}");
    }
}

#[test]
fn traces_of_the_reference_replay_with_the_same_states_and_shaped_rewards() {
    // 400 episodes of random labels stepped through the reference's own RewardMachine with
    // shaping (γ 0.95, rs_gamma 0.9), recorded by tools/reference_rm_traces.py. Every step
    // here reaches the same state (−1: ended) and the same shaped reward, but for the
    // reference's one quirk, kept apart on purpose: falling off (a plant) from a state whose
    // transition into the terminal state pays r pays r there too; here it pays nothing.
    let mut phi = Vec::new();
    for n in 1..=4 {
        let rm = reference(n);
        let p = rm.potentials(0.9).unwrap();
        phi.push((rm, p));
    }
    let (mut steps, mut quirks, mut ends) = (0, 0, 0);
    let mut current: Option<(usize, u32, srdqn_rm::StateId)> = None;
    for line in include_str!("../data/reference_traces.txt").lines() {
        if line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        let n: usize = f[0].trim_start_matches('t').parse().unwrap();
        let episode: u32 = f[1].parse().unwrap();
        let (rm, p) = &phi[n - 1];
        let u = match current {
            Some((cn, ce, u)) if cn == n && ce == episode => u,
            _ => rm.initial(),
        };
        assert_eq!(rm.state_number(u).to_string(), f[4], "{line}");
        let labels = l(f[3].trim_matches('-'));
        let t = rm.step(u, labels);
        let reward = t.reward() + p.shaping(u, t.next(u), 0.95);
        let (to, expected, done): (i64, f64, bool) =
            (f[5].parse().unwrap(), f[6].parse().unwrap(), f[7] == "1");
        assert_eq!(t.is_done(), done, "{line}");
        if done {
            assert_eq!(to, -1, "{line}");
            ends += 1;
        } else {
            assert_eq!(i64::from(rm.state_number(t.next(u).unwrap())), to, "{line}");
        }
        let quirk = match t {
            Transition::FellOff => rm
                .rules_from(u)
                .find(|r| rm.is_terminal(r.to))
                .map_or(0.0, |r| r.reward),
            _ => 0.0,
        };
        quirks += (quirk != 0.0) as usize;
        assert!(
            (reward + quirk - expected).abs() < 1e-12,
            "{line}: {reward} (+ {quirk}) against {expected}"
        );
        current = t.next(u).filter(|_| !done).map(|next| (n, episode, next));
        steps += 1;
    }
    assert_eq!(steps, 7801);
    assert!(ends > 300, "{ends} episodes end on the machine");
    assert!(quirks > 0, "the traces hold the reference's plant quirk");
}
