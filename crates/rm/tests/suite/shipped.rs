//! The machine files shipped in `machines/` parse and behave as `machines/README.md` says, on
//! hand-written label sequences.

use srdqn_rm::{RewardMachine, Transition};

use crate::reference::reference;
use crate::{l, machine, run};

fn shipped(path: &str) -> RewardMachine {
    let text = match path {
        "officeworld/deliver_coffee" => {
            include_str!("../../../../machines/officeworld/deliver_coffee.txt")
        }
        "officeworld/deliver_mail" => {
            include_str!("../../../../machines/officeworld/deliver_mail.txt")
        }
        "officeworld/deliver_coffee_and_mail" => {
            include_str!("../../../../machines/officeworld/deliver_coffee_and_mail.txt")
        }
        "officeworld/patrol_ab" => include_str!("../../../../machines/officeworld/patrol_ab.txt"),
        "officeworld/patrol_abc" => include_str!("../../../../machines/officeworld/patrol_abc.txt"),
        "officeworld/patrol_abcd" => {
            include_str!("../../../../machines/officeworld/patrol_abcd.txt")
        }
        "doorkey/key_door_goal" => include_str!("../../../../machines/doorkey/key_door_goal.txt"),
        _ => panic!("no shipped machine {path}"),
    };
    machine(path, text)
}

const OFFICE: [&str; 6] = [
    "officeworld/deliver_coffee",
    "officeworld/deliver_mail",
    "officeworld/deliver_coffee_and_mail",
    "officeworld/patrol_ab",
    "officeworld/patrol_abc",
    "officeworld/patrol_abcd",
];

#[test]
fn every_shipped_file_parses_from_disk() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../machines");
    let mut files = 0;
    for dir in ["officeworld", "doorkey"] {
        for entry in std::fs::read_dir(format!("{root}/{dir}")).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "txt") {
                let rm = RewardMachine::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
                let name = format!("{dir}/{}", path.file_stem().unwrap().to_string_lossy());
                assert_eq!(rm.to_string(), shipped(&name).to_string(), "{name}");
                files += 1;
            }
        }
    }
    assert_eq!(
        files, 7,
        "one machine per OfficeWorld task and one for DoorKey"
    );
}

#[test]
fn office_tasks_on_label_sequences() {
    let cases: [(&str, &str, &[&str]); 12] = [
        (
            "officeworld/deliver_coffee",
            "g a f e g",
            &["0", "0", "1", "1", "T2 r1"],
        ),
        ("officeworld/deliver_coffee", "fg", &["T2 r1"]),
        (
            "officeworld/deliver_mail",
            "f g e g",
            &["0", "0", "1", "T2 r1"],
        ),
        ("officeworld/deliver_mail", "e n", &["1", "fell"]),
        (
            "officeworld/deliver_coffee_and_mail",
            "g f g e g",
            &["0", "1", "1", "3", "T4 r1"],
        ),
        (
            "officeworld/deliver_coffee_and_mail",
            "e e f g",
            &["2", "2", "3", "T4 r1"],
        ),
        (
            "officeworld/deliver_coffee_and_mail",
            "ef g",
            &["3", "T4 r1"],
        ),
        (
            "officeworld/deliver_coffee_and_mail",
            "f efg",
            &["1", "T4 r1"],
        ),
        (
            "officeworld/patrol_ab",
            "b c a c b",
            &["0", "0", "1", "1", "T2 r1"],
        ),
        (
            "officeworld/patrol_abc",
            "a c b a c",
            &["1", "1", "2", "2", "T3 r1"],
        ),
        (
            "officeworld/patrol_abcd",
            "a b d c d",
            &["1", "2", "2", "3", "T4 r1"],
        ),
        (
            "officeworld/patrol_abcd",
            "a b c n",
            &["1", "2", "3", "fell"],
        ),
    ];
    for (path, labels, expected) in cases {
        assert_eq!(run(&shipped(path), labels), expected, "{path} on {labels}");
    }
    // A decoration fails every task from every state, and is the only label that does.
    for path in OFFICE {
        let rm = shipped(path);
        for u in rm.states().filter(|&u| !rm.is_terminal(u)) {
            assert_eq!(rm.step(u, l("n")), Transition::FellOff, "{path}");
            for bits in 0..1u32 << 7 {
                let t = rm.step(u, srdqn_rm::Labels::from_bits(bits));
                assert_ne!(t, Transition::FellOff, "{path} from {u:?} on {bits:b}");
            }
        }
    }
}

/// Outcomes of running a machine over a sequence, without state numbers: reward and ending.
fn trace(rm: &RewardMachine, seq: &[&str]) -> Vec<(f64, bool, bool)> {
    let mut u = rm.initial();
    let mut out = Vec::new();
    for letters in seq {
        let t = rm.step(u, l(letters));
        out.push((t.reward(), t.is_done(), t == Transition::FellOff));
        match t.next(u) {
            Some(next) if !t.is_done() => u = next,
            _ => break,
        }
    }
    out
}

#[test]
fn office_machines_equal_the_references_on_the_paper_maps_labels() {
    // Every sequence of up to 5 cell labels of the paper map (one letter or none per cell).
    let alphabet = ["", "a", "b", "c", "d", "e", "f", "g", "n"];
    let pairs = [
        ("officeworld/deliver_coffee", 1),
        ("officeworld/deliver_mail", 2),
        ("officeworld/deliver_coffee_and_mail", 3),
        ("officeworld/patrol_abcd", 4),
    ];
    for (path, n) in pairs {
        let (ours, theirs) = (shipped(path), reference(n));
        let mut sequences = 0;
        for code in 0..alphabet.len().pow(5) {
            let seq: Vec<&str> = (0..5)
                .map(|i| alphabet[code / alphabet.len().pow(i) % alphabet.len()])
                .collect();
            assert_eq!(
                trace(&ours, &seq),
                trace(&theirs, &seq),
                "{path} vs t{n} on {seq:?}"
            );
            sequences += 1;
        }
        assert_eq!(sequences, 59_049);
    }
}

#[test]
fn doorkey_key_door_goal() {
    let rm = shipped("doorkey/key_door_goal");
    assert_eq!(rm.propositions(), l("gko"));
    // Pick up the door's key, open, walk (still carrying), reach the goal.
    assert_eq!(
        run(&rm, "- k k ko ko kog"),
        ["0", "1", "1", "2", "2", "T3 r1"]
    );
    // Dropping the key before opening goes back; after opening nothing goes back, not even
    // dropping the key or closing the door again.
    assert_eq!(
        run(&rm, "k - k ko o - g"),
        ["1", "0", "1", "2", "2", "2", "T3 r1"]
    );
    // A wrong key is no `k`: the machine stays in 0; so do labels that skip a stage.
    assert_eq!(run(&rm, "- o g"), ["0", "0", "0"]);
    assert_eq!(run(&rm, "k kg ko"), ["1", "1", "2"]);
    // Total: every label set matches exactly one transition of every live state.
    for u in rm.states().filter(|&u| !rm.is_terminal(u)) {
        for subset in 0..8 {
            let letters: String = ['g', 'k', 'o']
                .iter()
                .enumerate()
                .filter(|(i, _)| subset & (1 << i) != 0)
                .map(|(_, c)| *c)
                .collect();
            let labels = l(&letters);
            let matching = rm
                .rules_from(u)
                .filter(|r| {
                    let one = machine(
                        "one",
                        &format!("0\n[1]\n(0,1,'{}',ConstantRewardFunction(0))\n", r.formula),
                    );
                    matches!(one.step(one.initial(), labels), Transition::Terminal { .. })
                })
                .count();
            assert_eq!(matching, 1, "state {u:?} on {labels}");
        }
    }
    // Potentials: V = γ^(transitions to the goal − 1).
    let phi = rm.potentials(0.9).unwrap();
    assert_eq!(
        phi.as_slice()
            .iter()
            .map(|p| (p * 1e6).round() / 1e6)
            .collect::<Vec<_>>(),
        [-0.81, -0.9, -1.0, 0.0]
    );
}

/// The label sets the paper's OfficeWorld map can produce: one letter per cell, or none
/// (`srdqn-env`'s `OfficeWorld::label_sets` on that map, checked there).
const PAPER_MAP_LABEL_SETS: [&str; 9] = ["", "a", "b", "c", "d", "e", "f", "g", "n"];

/// The reference's own potentials, recorded by `tools/reference_potentials.py` from
/// RodrigoToroIcarte/reward_machines: (task number, rs_gamma, state number, Φ).
fn reference_potentials() -> Vec<(usize, f64, u32, f64)> {
    include_str!("../data/reference_potentials.txt")
        .lines()
        .filter(|line| !line.starts_with('#') && !line.is_empty())
        .map(|line| {
            let f: Vec<&str> = line.split_whitespace().collect();
            (
                f[0].trim_start_matches('t').parse().unwrap(),
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
            )
        })
        .collect()
}

/// The state reached from the initial one by a word of label sets ("e f": mail, then coffee).
fn reached(rm: &RewardMachine, word: &str) -> srdqn_rm::StateId {
    word.split_whitespace().fold(rm.initial(), |u, w| {
        rm.step(u, l(w))
            .next(u)
            .expect("the word stays on the machine")
    })
}

/// A reference machine's number, the shipped file that encodes it, and a word reaching each of
/// its states (by number).
type ReferenceWords = (usize, &'static str, &'static [(u32, &'static str)]);

#[test]
fn office_potentials_on_the_paper_map_equal_the_references() {
    // Each reference state by a word that reaches it in both machines; every shipped machine's
    // Φ over the paper map's label sets equals the reference's value iteration on its own file
    // (its printed numbers, recorded from its code), for three rs_gamma.
    let label_sets: Vec<_> = PAPER_MAP_LABEL_SETS.iter().map(|w| l(w)).collect();
    let words: [ReferenceWords; 4] = [
        (1, "officeworld/deliver_coffee", &[(0, ""), (1, "f")]),
        (2, "officeworld/deliver_mail", &[(0, ""), (1, "e")]),
        (
            3,
            "officeworld/deliver_coffee_and_mail",
            &[(0, ""), (2, "e"), (3, "f"), (4, "e f")],
        ),
        (
            4,
            "officeworld/patrol_abcd",
            &[(0, ""), (1, "a"), (2, "a b"), (3, "a b c")],
        ),
    ];
    let recorded = reference_potentials();
    assert_eq!(recorded.len(), 3 * (2 + 2 + 4 + 4));
    for (n, rs_gamma, number, expected) in recorded {
        let (_, path, states) = words.iter().find(|w| w.0 == n).unwrap();
        let (ours, theirs) = (shipped(path), reference(n));
        let word = states.iter().find(|s| s.0 == number).unwrap().1;
        let phi = ours.potentials_on(rs_gamma, &label_sets).unwrap();
        let got = phi.phi(reached(&ours, word));
        assert!(
            (got - expected).abs() < 1e-9,
            "{path} state {number} (t{n}), rs_gamma {rs_gamma}: {got} against the reference's {expected}"
        );
        // Our reading of the reference's algorithm on its own file gives the same.
        let phi = theirs.potentials(rs_gamma).unwrap();
        assert!((phi.phi(reached(&theirs, word)) - expected).abs() < 1e-9);
    }
    // The shortcut guards (f&g, e&g, e&f&g) are why the file's edges alone are not enough:
    // counted as moves they give Φ(0) = −1 where the reference has −0.9.
    let coffee = shipped("officeworld/deliver_coffee");
    assert_eq!(coffee.potentials(0.9).unwrap().phi(coffee.initial()), -1.0);
}

#[test]
fn potentials_of_machines_without_shortcuts_are_the_files_value_iteration() {
    // PatrolAB, PatrolABC and DoorKey's key → door → goal have no reference file; every guard
    // is satisfiable, so the reference's value iteration over the file's edges is theirs.
    let office: Vec<_> = PAPER_MAP_LABEL_SETS.iter().map(|w| l(w)).collect();
    let doorkey: Vec<_> = ["", "k", "o", "g", "ko", "kg", "og", "kog"]
        .iter()
        .map(|w| l(w))
        .collect();
    for (path, sets) in [
        ("officeworld/patrol_ab", &office),
        ("officeworld/patrol_abc", &office),
        ("doorkey/key_door_goal", &doorkey),
    ] {
        let rm = shipped(path);
        for rs_gamma in [0.5, 0.9, 0.99] {
            let a = rm.potentials_on(rs_gamma, sets).unwrap();
            let b = rm.potentials(rs_gamma).unwrap();
            for (x, y) in a.as_slice().iter().zip(b.as_slice()) {
                assert!(
                    (x - y).abs() < 1e-9,
                    "{path} rs_gamma {rs_gamma}: {a:?} {b:?}"
                );
            }
        }
    }
}
