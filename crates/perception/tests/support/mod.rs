//! Helpers shared by the integration tests of deictic-perception; each test file that needs them
//! has `mod support;`.
#![allow(dead_code)]

use proptest::test_runner::{Config, FileFailurePersistence};

/// proptest's config for a file of property tests: `cases` cases from a fresh random seed each
/// run, and failures saved to `regressions` (a path under `proptest-regressions/`, committed),
/// whose cases run first every time. The path is relative to the package root, where cargo runs
/// integration tests; proptest's default looks for a `lib.rs` beside the test file and finds
/// none under `tests/`.
pub fn proptest_config(cases: u32, regressions: &'static str) -> Config {
    Config {
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(regressions))),
        ..Config::with_cases(cases)
    }
}
