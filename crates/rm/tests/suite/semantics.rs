//! Stepping semantics beyond the reference files: counterfactual experiences, unmatched labels,
//! terminal states, shaping edge cases, printing.

use srdqn_rm::{Counterfactual, ShapingError, Transition, Unmatched};

use crate::reference::reference;
use crate::{l, machine, show, state};

/// The counterfactual experiences of one step, as `from→outcome` with file state numbers.
fn crm(n: usize, letters: &str) -> Vec<String> {
    let rm = reference(n);
    let out: Vec<String> = rm
        .counterfactuals(l(letters))
        .map(|c| format!("{}→{}", rm.state_number(c.from), show(&rm, c.transition)))
        .collect();
    assert_eq!(out.len(), rm.num_live_states());
    assert_eq!(rm.counterfactuals(l(letters)).len(), rm.num_live_states());
    out
}

#[test]
fn counterfactuals_of_t1_and_t2() {
    assert_eq!(crm(1, ""), ["0→0", "1→1"]);
    assert_eq!(crm(1, "f"), ["0→1", "1→1"]);
    assert_eq!(crm(1, "g"), ["0→0", "1→T2 r1"]);
    assert_eq!(crm(1, "n"), ["0→fell", "1→fell"]);
    assert_eq!(crm(2, "e"), ["0→1", "1→1"]);
    assert_eq!(crm(2, "g"), ["0→0", "1→T2 r1"]);
}

#[test]
fn counterfactuals_of_t3_and_t4() {
    assert_eq!(crm(3, "e"), ["0→2", "2→2", "3→4", "4→4"]);
    assert_eq!(crm(3, "f"), ["0→3", "2→4", "3→3", "4→4"]);
    assert_eq!(crm(3, "g"), ["0→0", "2→2", "3→3", "4→T1 r1"]);
    assert_eq!(crm(3, "n"), ["0→fell", "2→fell", "3→fell", "4→fell"]);
    assert_eq!(crm(4, "a"), ["0→1", "1→1", "2→2", "3→3"]);
    assert_eq!(crm(4, "c"), ["0→0", "1→1", "2→3", "3→3"]);
    assert_eq!(crm(4, "d"), ["0→0", "1→1", "2→2", "3→T4 r1"]);
}

#[test]
fn counterfactual_accessors_give_next_state_reward_and_done() {
    let rm = reference(1);
    let all: Vec<Counterfactual> = rm.counterfactuals(l("g")).collect();
    let (u0, u1, t) = (state(&rm, 0), state(&rm, 1), state(&rm, 2));
    assert_eq!(
        (all[0].from, all[0].next(), all[0].reward(), all[0].done()),
        (u0, Some(u0), 0.0, false)
    );
    assert_eq!(
        (all[1].from, all[1].next(), all[1].reward(), all[1].done()),
        (u1, Some(t), 1.0, true)
    );
    let fell: Vec<Counterfactual> = rm.counterfactuals(l("n")).collect();
    assert!(
        fell.iter()
            .all(|c| c.next().is_none() && c.done() && c.reward() == 0.0)
    );
    // Into a caller's slice, no allocation on the way (see tests/alloc.rs).
    let mut slots = [Counterfactual {
        from: u0,
        transition: Transition::FellOff,
    }; 8];
    let n = slots
        .iter_mut()
        .zip(rm.counterfactuals(l("f")))
        .map(|(s, c)| *s = c)
        .count();
    assert_eq!(n, 2);
    assert_eq!(slots[0].next(), Some(u1));
}

#[test]
fn unmatched_labels_fall_off_by_default_or_stay_on_request() {
    let strict = machine(
        "chain",
        "0\n[2]\n(0,1,'a',ConstantRewardFunction(0))\n(1,2,'b',ConstantRewardFunction(1))\n",
    );
    assert_eq!(strict.unmatched(), Unmatched::FallOff);
    let u0 = strict.initial();
    assert_eq!(strict.step(u0, l("b")), Transition::FellOff);
    assert!(Transition::FellOff.is_done());
    let lenient = strict.clone().with_unmatched(Unmatched::Stay);
    let t = lenient.step(u0, l("b"));
    assert_eq!(t, Transition::Stayed);
    assert_eq!(
        (t.next(u0), t.reward(), t.is_done()),
        (Some(u0), 0.0, false)
    );
    // Matching transitions are the same under both.
    assert_eq!(strict.step(u0, l("a")), lenient.step(u0, l("a")));
}

#[test]
fn terminal_states_stay_distinct_and_absorb() {
    // An accepting state 1 and a rejecting state 2 (the reference would merge both into −1,
    // and the second transition from 0 into a terminal state would overwrite the first).
    let rm = machine(
        "accept-reject",
        "0\n[1, 2]\n(0,1,'g',ConstantRewardFunction(1))\n(0,2,'n',ConstantRewardFunction(-1))\n(0,0,'!g&!n',ConstantRewardFunction(0))\n",
    );
    assert_eq!(show(&rm, rm.step(rm.initial(), l("g"))), "T1 r1");
    assert_eq!(show(&rm, rm.step(rm.initial(), l("n"))), "T2 r-1");
    // First match in file order: g and n together take the `g` line.
    assert_eq!(show(&rm, rm.step(rm.initial(), l("gn"))), "T1 r1");
    let t2 = state(&rm, 2);
    assert_eq!(
        rm.step(t2, l("g")),
        Transition::Terminal {
            to: t2,
            reward: 0.0
        }
    );
    assert_eq!(rm.counterfactuals(l("g")).len(), 1);
}

#[test]
fn first_matching_transition_in_file_order_wins() {
    let rm = machine(
        "order",
        "0\n[9]\n(0,5,'a',ConstantRewardFunction(2))\n(0,9,'a|b',ConstantRewardFunction(3))\n(5,5,'True',ConstantRewardFunction(0))\n",
    );
    assert_eq!(show(&rm, rm.step(rm.initial(), l("ab"))), "5 r2");
    assert_eq!(show(&rm, rm.step(rm.initial(), l("b"))), "T9 r3");
    // Ids: live states ascending by number, then terminal ones.
    assert_eq!(
        rm.states().map(|u| rm.state_number(u)).collect::<Vec<_>>(),
        [0, 5, 9]
    );
}

#[test]
fn shaping_edge_cases() {
    let rm = reference(1);
    for bad in [-0.1, 1.5, f64::NAN] {
        assert!(
            matches!(rm.potentials(bad), Err(ShapingError::Gamma(_))),
            "{bad}"
        );
    }
    // γ = 1 on a machine without positive cycles converges: V is the best total reward.
    let phi = rm.potentials(1.0).unwrap();
    assert_eq!(phi.as_slice(), &[-1.0, -1.0, 0.0]);
    // A positive self-loop with γ = 1 diverges.
    let loop_rm = machine(
        "loop",
        "0\n[1]\n(0,0,'a',ConstantRewardFunction(1))\n(0,1,'b',ConstantRewardFunction(0))\n",
    );
    assert!(matches!(
        loop_rm.potentials(1.0),
        Err(ShapingError::NotConverged(_))
    ));
    // ... and with γ < 1 it converges to r / (1 − γ).
    let phi = loop_rm.potentials(0.5).unwrap();
    assert!((phi.phi(loop_rm.initial()) + 2.0).abs() < 1e-9);
    // Only the file's transitions enter the max: all costly gives a negative V (positive Φ);
    // a dead-end state (no transitions, not terminal) has V = 0.
    let costly = machine(
        "costly",
        "0\n[2]\n(0,0,'a',ConstantRewardFunction(-1))\n(0,1,'b',ConstantRewardFunction(-2))\n(0,2,'c',ConstantRewardFunction(-5))\n",
    );
    let phi = costly.potentials(0.9).unwrap();
    // V(0) = max(−1 + 0.9·V(0), −2 + 0.9·0, −5) = −2.
    assert!((phi.phi(costly.initial()) - 2.0).abs() < 1e-9);
    assert_eq!(phi.phi(state(&costly, 1)), 0.0);
    assert_eq!(costly.step(state(&costly, 1), l("a")), Transition::FellOff);
}

#[test]
fn printing_gives_the_reference_format_back() {
    for n in 1..=4 {
        let rm = reference(n);
        let text = rm.to_string();
        let again = machine("again", &text);
        assert_eq!(again.to_string(), text, "t{n}");
        for letters in ["", "a", "b", "c", "d", "e", "f", "g", "n", "ef"] {
            for u in rm.states() {
                assert_eq!(rm.step(u, l(letters)), again.step(u, l(letters)), "t{n}");
            }
        }
    }
    let rm = machine(
        "r",
        "3\n[]\n(3,3,'(a|b)&!c',ConstantRewardFunction(-0.25))\n",
    );
    assert_eq!(
        rm.to_string(),
        "3 # initial state\n[] # terminal states\n(3,3,'(a|b)&!c',ConstantRewardFunction(-0.25))\n"
    );
}
