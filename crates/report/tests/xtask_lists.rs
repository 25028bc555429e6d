//! xtask calls the `deictic` binary and does not link the crates, so it names the experiments of
//! its commands in lists of its own (`xtask/src/main.rs`). This test reads those lists from the
//! source and compares each with the list it copies, so that renaming or adding an experiment
//! here fails until xtask follows.

use deictic_experiments::config::{named_experiments, names};
use deictic_report::{beyond, claims, compare};
use std::collections::BTreeSet;

/// The string items of `const NAME: &[&str] = &[ ... ];` in `source`.
fn xtask_list(source: &str, name: &str) -> Vec<String> {
    let start = format!("const {name}: &[&str] = &[");
    let at = source
        .find(&start)
        .unwrap_or_else(|| panic!("xtask/src/main.rs has no `{start}`"))
        + start.len();
    let body = &source[at..at + source[at..].find("];").expect("the list ends")];
    body.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.strip_prefix('"')
                .and_then(|s| s.strip_suffix('"'))
                .unwrap_or_else(|| panic!("{name}: not a string literal: {s}"))
                .to_string()
        })
        .collect()
}

#[test]
fn xtask_experiment_lists_match_the_crates_that_own_the_names() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../xtask/src/main.rs");
    let source = std::fs::read_to_string(path).expect("xtask/src/main.rs");
    let owned = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(xtask_list(&source, "EXPERIMENTS"), owned(&names::PAPER));
    assert_eq!(xtask_list(&source, "BEYOND"), owned(beyond::EXPERIMENTS));
    let learners: Vec<&str> = compare::LEARNERS.iter().map(|(n, _)| *n).collect();
    assert_eq!(xtask_list(&source, "COMPARE"), owned(&learners));
    assert_eq!(xtask_list(&source, "CHAIN_LONG"), owned(&names::CHAIN_LONG));
    // The seeded experiments are those of the claims pooled over seeds.
    let seeded: BTreeSet<String> = xtask_list(&source, "SEEDED_EXPERIMENTS")
        .into_iter()
        .collect();
    let pooled: BTreeSet<String> = claims::CLAIMS
        .iter()
        .filter(|c| c.pooled)
        .flat_map(|c| c.needs.iter().map(|n| n.to_string()))
        .collect();
    assert_eq!(seeded, pooled);
}

#[test]
fn the_paper_experiments_come_first_among_the_named_ones() {
    let named: Vec<String> = named_experiments().into_iter().map(|c| c.name).collect();
    assert_eq!(named[..names::PAPER.len()], names::PAPER.map(String::from));
}
