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
        "minigrid/unlock" => include_str!("../../../../machines/minigrid/unlock.txt"),
        "minigrid/key_door_target" => {
            include_str!("../../../../machines/minigrid/key_door_target.txt")
        }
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
    for dir in ["officeworld", "doorkey", "minigrid"] {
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
        files, 9,
        "one machine per OfficeWorld task, one for DoorKey, two for MiniGrid's family"
    );
}

/// Every label set over `letters` matches exactly one transition of every live state.
fn assert_total(rm: &RewardMachine, letters: &[char]) {
    for u in rm.states().filter(|&u| !rm.is_terminal(u)) {
        for subset in 0..1u32 << letters.len() {
            let set: String = letters
                .iter()
                .enumerate()
                .filter(|(i, _)| subset & (1 << i) != 0)
                .map(|(_, c)| *c)
                .collect();
            let labels = l(&set);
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
}

#[test]
fn minigrid_unlock_and_key_door_target() {
    let unlock = shipped("minigrid/unlock");
    assert_eq!(unlock.propositions(), l("ko"));
    // A key, dropped, picked up again, then the locked door opened with it: reward 1.
    assert_eq!(run(&unlock, "- k - k ko"), ["0", "1", "0", "1", "T2 r1"]);
    assert_total(&unlock, &['k', 'o']);
    let pickup = shipped("minigrid/key_door_target");
    assert_eq!(pickup.propositions(), l("kot"));
    // Key, door, drop the key, the target: reward 1 on the pickup.
    assert_eq!(run(&pickup, "k ko o o ot"), ["1", "2", "2", "2", "T3 r1"]);
    // Dropping the key before the door goes back; after the door nothing does.
    assert_eq!(
        run(&pickup, "k - k ko - ot"),
        ["1", "0", "1", "2", "2", "T3 r1"]
    );
    assert_total(&pickup, &['k', 'o', 't']);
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
    assert_total(&rm, &['g', 'k', 'o']);
}
