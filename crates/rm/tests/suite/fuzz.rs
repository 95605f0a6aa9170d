//! Bad input never panics: random text over the format's alphabet, and random edits of the
//! reference files. Whatever parses prints back to a file that parses to the same machine.

use proptest::prelude::*;
use srdqn_rm::{Labels, RewardMachine};

const T3: &str = include_str!("../data/t3.txt");

fn check_no_panic(text: &str) {
    if let Ok(rm) = RewardMachine::parse("fuzz.txt", text) {
        let printed = rm.to_string();
        let again = RewardMachine::parse("printed.txt", &printed)
            .unwrap_or_else(|e| panic!("printed machine does not parse: {e}\n{printed}"));
        assert_eq!(again.to_string(), printed);
        for bits in [0u32, 1, 0b101, u32::MAX] {
            for u in rm.states() {
                assert_eq!(
                    rm.step(u, Labels::from_bits(bits)),
                    again.step(u, Labels::from_bits(bits))
                );
            }
            assert_eq!(
                rm.counterfactuals(Labels::from_bits(bits)).count(),
                rm.num_live_states()
            );
        }
        let _ = rm.potentials(0.9);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_text_never_panics(text in "[0-9a-gnTFrue\\[\\]\\(\\),'\"!&| \n#.+-]{0,120}") {
        check_no_panic(&text);
    }

    #[test]
    fn random_unicode_never_panics(text in "\\PC{0,80}") {
        check_no_panic(&text);
    }

    #[test]
    fn edited_reference_files_never_panic(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), 0u8..3, any::<char>()), 1..6),
    ) {
        let mut chars: Vec<char> = T3.chars().collect();
        for (at, op, c) in edits {
            let i = at.index(chars.len() + 1);
            match op {
                0 => chars.insert(i, c),
                1 if i < chars.len() => { chars.remove(i); }
                _ if i < chars.len() => chars[i] = c,
                _ => {}
            }
        }
        check_no_panic(&chars.into_iter().collect::<String>());
    }

    #[test]
    fn edits_with_format_characters_never_panic(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), 0u8..3, prop::sample::select(vec!['(', ')', '[', ']', ',', '\'', '!', '&', '|', '#', '\n', '-', '1', 'x', ' '])), 1..6),
    ) {
        let mut chars: Vec<char> = T3.chars().collect();
        for (at, op, c) in edits {
            let i = at.index(chars.len() + 1);
            match op {
                0 => chars.insert(i, c),
                1 if i < chars.len() => { chars.remove(i); }
                _ if i < chars.len() => chars[i] = c,
                _ => {}
            }
        }
        check_no_panic(&chars.into_iter().collect::<String>());
    }
}
