//! Helpers shared by the deictic-experiments integration tests: a fresh folder per test and the
//! deterministic proptest config. Each test file uses only some of them.
#![allow(dead_code)]

use proptest::test_runner::{Config as ProptestConfig, RngAlgorithm, RngSeed};
use std::path::PathBuf;

/// A fresh, empty folder `deictic-{suite}-{name}-{pid}` under the system's temporary folder.
pub fn temp_dir(suite: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("deictic-{suite}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `cases` cases drawn from one fixed seed, and no failure file: the same cases on every run and
/// machine, so a failure found once is found again without a saved seed (a regressions file would
/// only repeat what the seed repeats, and the tests would write into the source tree). Editing a
/// strategy changes the cases: a failure worth keeping for good becomes a plain `#[test]`.
pub fn deterministic(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x00de_1c71c),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}
