//! proptest over the input parsers: arbitrary strings and mutated valid configs fed to the config
//! and pile parsers never panic, and whatever they accept is valid (a config passes `check`, a
//! pile prints and parses back to itself). Complements the seeded fuzzing of
//! `crates/experiments/tests/fuzz.rs`.

use deictic_blocks::{parse_green_task_pile, parse_pile};
use deictic_experiments::config::{named, ExperimentConfig};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn config_parser_never_panics_and_accepts_only_valid_configs(text in ".{0,400}") {
        if let Ok(config) = ExperimentConfig::from_toml(&text) {
            prop_assert!(config.check().is_ok());
        }
    }

    #[test]
    fn mutated_valid_configs_are_refused_or_valid(
        name in prop::sample::select(vec!["lion", "chain-fixed", "variance-subtraction", "lion-outliers", "random"]),
        at in any::<prop::sample::Index>(),
        cut in 0usize..40,
        insert in "[ -~\\n]{0,12}",
    ) {
        let text = named(name).unwrap().to_toml();
        let mut chars: Vec<char> = text.chars().collect();
        let i = at.index(chars.len());
        let j = (i + cut).min(chars.len());
        chars.splice(i..j, insert.chars());
        let mutated: String = chars.into_iter().collect();
        match ExperimentConfig::from_toml(&mutated) {
            Ok(config) => prop_assert!(config.check().is_ok()),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn pile_parsers_never_panic_and_round_trip_what_they_accept(text in "[rgbx :hand\\t]{0,40}") {
        if let Ok(scene) = parse_pile(&text) {
            let again = parse_pile(&scene.to_string()).unwrap();
            prop_assert_eq!(again.to_string(), scene.to_string());
        }
        if let Ok(scene) = parse_green_task_pile(&text) {
            prop_assert!(scene.green_block().is_some());
            prop_assert!(!scene.holds_green());
        }
    }

    #[test]
    fn arbitrary_unicode_piles_are_refused_with_a_message_or_accepted_as_valid(text in "\\PC{0,30}") {
        match parse_pile(&text) {
            Ok(scene) => prop_assert!(text.chars().all(|c| "rgb hand:".contains(c)) && scene.n_blocks() > 0),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}
