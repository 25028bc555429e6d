//! The same experiments at more master seeds, for the report's claims C4–C10: where a folder of
//! result folders keeps them (`DIR/seed-S/NAME/`), the checks that they may be pooled with the
//! folder's own `DIR/NAME/` (same config but the seed), and the pooling itself (the runs of every
//! seed in one sample, run numbers offset per seed).

use crate::report::{Loaded, ReportError};
use deictic_experiments::config::ExperimentConfig;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The prefix of a seed folder's name: the runs of `DIR/NAME/` at master seed S are kept in
/// `DIR/seed-S/NAME/` (`cargo xtask reproduce-figures` writes them there).
pub const SEED_FOLDER_PREFIX: &str = "seed-";

/// The name of the folder holding the result folders of master seed `seed` (`seed-S`).
pub fn seed_folder_name(seed: u64) -> String {
    format!("{SEED_FOLDER_PREFIX}{seed}")
}

/// The master seed a folder name stands for: `Some(S)` for `seed-S` (S a decimal number),
/// `None` for a name without the prefix. A name with the prefix but no number is an error.
pub fn seed_of_folder_name(name: &str) -> Result<Option<u64>, String> {
    let Some(digits) = name.strip_prefix(SEED_FOLDER_PREFIX) else {
        return Ok(None);
    };
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return Err(format!(
            "{name}: a seed folder is named {SEED_FOLDER_PREFIX}S with S the master seed in decimal digits"
        ));
    }
    digits
        .parse()
        .map(Some)
        .map_err(|e| format!("{name}: seed {digits}: {e}"))
}

/// The seed folders directly under `dir` (`seed-S` folders), sorted by seed. A `seed-…` name
/// that is not a seed, and two names for the same seed (`seed-7`, `seed-07`), are refused.
pub fn seed_folders(dir: &Path) -> Result<Vec<(u64, PathBuf)>, ReportError> {
    let mut found: BTreeMap<u64, PathBuf> = BTreeMap::new();
    let entries = std::fs::read_dir(dir)
        .map_err(|e| ReportError::Input(format!("{}: {e}", dir.display())))?;
    for entry in entries.filter_map(Result::ok) {
        let path = entry.path();
        if !path.is_dir() {
            continue;
        }
        let name = entry.file_name().to_string_lossy().into_owned();
        let seed = seed_of_folder_name(&name)
            .map_err(|m| ReportError::Input(format!("{}: {m}", dir.display())))?;
        if let Some(seed) = seed {
            if let Some(other) = found.insert(seed, path.clone()) {
                return Err(ReportError::Input(format!(
                    "{} and {} both name master seed {seed}; keep one",
                    other.display(),
                    path.display()
                )));
            }
        }
    }
    Ok(found.into_iter().collect())
}

/// The first field (by name) in which two configs differ, other than the seed, with both values;
/// `None` if they differ at most in the seed. Every field of the config is named below, so that a
/// field added to [`ExperimentConfig`] fails to compile here until it is compared.
pub fn difference_but_seed(a: &ExperimentConfig, b: &ExperimentConfig) -> Option<String> {
    let ExperimentConfig {
        name,
        description,
        runs,
        trials,
        seed: _,
        n_quit,
        max_actions,
        task,
        learner,
        evaluation,
    } = a;
    let show = |field: &str, x: &dyn std::fmt::Debug, y: &dyn std::fmt::Debug| {
        Some(format!("{field} ({x:?} vs {y:?})"))
    };
    if *name != b.name {
        show("name", name, &b.name)
    } else if *runs != b.runs {
        show("runs", runs, &b.runs)
    } else if *trials != b.trials {
        show("trials", trials, &b.trials)
    } else if *n_quit != b.n_quit {
        show("n_quit", n_quit, &b.n_quit)
    } else if *max_actions != b.max_actions {
        show("max_actions", max_actions, &b.max_actions)
    } else if *task != b.task {
        show("task", task, &b.task)
    } else if *learner != b.learner {
        show("learner", learner, &b.learner)
    } else if *evaluation != b.evaluation {
        show("evaluation", evaluation, &b.evaluation)
    } else if *description != b.description {
        show("description", description, &b.description)
    } else {
        None
    }
}

/// Checks that the experiment `other` (from `other_dir`, a seed folder) may be pooled with
/// `base` (the folder's own `DIR/NAME/`): the same config in every field but the seed, and a
/// different seed. The error names the field.
pub fn check_poolable(base: &Loaded, other: &Loaded) -> Result<(), ReportError> {
    let (a, b) = (&base.manifest.config, &other.manifest.config);
    if let Some(diff) = difference_but_seed(a, b) {
        return Err(ReportError::Input(format!(
            "{}: its config differs from {}'s in {diff}; the runs of other seeds are pooled with the folder's own only if the configs differ in the seed alone (run it with the same config and --seed S)",
            other.dir.display(),
            base.dir.display()
        )));
    }
    if a.seed == b.seed {
        return Err(ReportError::Input(format!(
            "{}: seed {} is the seed of {} already; pooling it would count the same runs twice",
            other.dir.display(),
            b.seed,
            base.dir.display()
        )));
    }
    Ok(())
}

/// Pools the runs of `base` and `others` (the same experiment at other seeds, checked by
/// [`check_poolable`]) into one experiment: the aggregates of the trials of `base` as they are,
/// then of each other seed's with its run numbers offset by a multiple of the runs per seed, so
/// every run keeps its own number (as if their records were pooled,
/// [`crate::aggregate::BlocksAggregates::pool`]); the summary over all of them; the manifest of `base` with the
/// total number of runs; the seeds in the order given.
pub fn pool(base: &Loaded, others: Vec<Loaded>) -> Result<Loaded, ReportError> {
    let config = &base.manifest.config;
    let parts = others.len() as u64 + 1;
    let total_runs = u32::try_from(config.runs as u64 * parts).map_err(|_| {
        ReportError::Input(format!(
            "{}: {parts} seeds × {} runs are too many runs to pool",
            base.dir.display(),
            config.runs
        ))
    })?;
    let mut blocks = base.blocks.clone();
    let mut outcomes = base.outcomes.clone();
    let mut seeds = base.seeds.clone();
    for (k, other) in others.into_iter().enumerate() {
        let offset = config.runs * (k as u32 + 1);
        blocks.pool(&other.blocks, offset);
        outcomes.pool(&other.outcomes, offset);
        seeds.extend(other.seeds);
    }
    let summary = blocks.summary();
    let mut manifest = base.manifest.clone();
    manifest.config.runs = total_runs;
    Ok(Loaded {
        dir: base.dir.clone(),
        manifest,
        blocks,
        summary,
        chain: base.chain.clone(),
        outcomes,
        seeds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use deictic_experiments::config::{named, names, EvaluationConfig};

    #[test]
    fn seed_folder_names_round_trip_and_others_are_not_seed_folders() {
        assert_eq!(seed_folder_name(777), "seed-777");
        assert_eq!(seed_of_folder_name("seed-777"), Ok(Some(777)));
        assert_eq!(seed_of_folder_name("seed-4242"), Ok(Some(4242)));
        assert_eq!(seed_of_folder_name(names::LION), Ok(None));
        for bad in ["seed-", "seed-x1", "seed-+7", "seed-99999999999999999999"] {
            let e = seed_of_folder_name(bad).unwrap_err();
            assert!(e.starts_with(bad), "{e}");
        }
    }

    #[test]
    fn configs_pool_only_if_they_differ_in_the_seed_alone() {
        let a = named(names::LION).unwrap();
        let mut b = a.clone();
        b.seed = 777;
        assert_eq!(difference_but_seed(&a, &b), None);
        b.runs = 8;
        assert_eq!(
            difference_but_seed(&a, &b).as_deref(),
            Some("runs (200 vs 8)")
        );
        let mut c = a.clone();
        c.n_quit = 40;
        assert!(difference_but_seed(&a, &c).unwrap().starts_with("n_quit"));
        let q = named(names::PLAIN_Q).unwrap();
        assert!(difference_but_seed(&a, &q).unwrap().starts_with("name"));
        // Greedy evaluations on in one and not the other (or at another interval): not poolable.
        let mut e = a.clone();
        e.seed = 777;
        e.evaluation = match a.evaluation {
            None => Some(EvaluationConfig {
                every: 50,
                trials: 10,
            }),
            Some(v) => Some(EvaluationConfig {
                every: v.every + 1,
                ..v
            }),
        };
        let diff = difference_but_seed(&a, &e).unwrap();
        assert!(diff.starts_with("evaluation ("), "{diff}");
    }
}
