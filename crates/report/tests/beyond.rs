//! The "Beyond the paper" rows decide nothing on experiments of one run: every comparison needs the
//! 95 % CI of its estimates, which one run does not give, so each row reads "insufficient data";
//! with more runs the same rows decide.

mod support;

use deictic_experiments::config::{named, names};
use deictic_experiments::run::run_and_write;
use deictic_report::beyond::{rows, Verdict, EXPERIMENTS};
use deictic_report::report::load;
use std::collections::BTreeMap;
use std::path::Path;

/// The verdicts of the Section 6 rows with `lion` and every experiment of the section run at
/// `runs` runs × 300 trials into `dir` (300 trials reach past the teachers' K = 200).
fn verdicts(dir: &Path, runs: u32) -> Vec<(&'static str, Verdict)> {
    let all: Vec<&str> = std::iter::once(names::LION)
        .chain(EXPERIMENTS.iter().copied())
        .collect();
    let mut exps = BTreeMap::new();
    for name in all {
        let mut c = named(name).unwrap();
        (c.runs, c.trials) = (runs, 300);
        let folder = dir.join(name);
        run_and_write(&c.check().unwrap(), &folder, 2).unwrap();
        exps.insert(name.to_string(), load(&folder).unwrap());
    }
    rows(&exps)
        .unwrap()
        .into_iter()
        .map(|r| (r.id, r.verdict))
        .collect()
}

#[test]
fn one_run_gives_insufficient_data_and_two_runs_decide() {
    let dir = support::temp_dir("test", "beyond-one-run");
    let one = verdicts(&dir, 1);
    assert_eq!(one.len(), 11, "B1–B11: {one:?}");
    for (id, v) in &one {
        assert_eq!(*v, Verdict::Insufficient, "{id}");
    }
    let two = verdicts(&dir.join("two"), 2);
    for (id, v) in &two {
        assert!(
            matches!(v, Verdict::Confirmed | Verdict::NotConfirmed),
            "{id}: {v:?}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
