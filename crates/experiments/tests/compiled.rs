//! The compiled world is an implementation detail: every named blocks experiment gives the same
//! records with it on and off (`deictic_experiments::compiled`), and the tasks it does not model
//! (more than a few blocks, the Section 6 noise and teacher) are simulated directly.

use deictic_experiments::compiled::{compilable, for_experiment, with_direct};
use deictic_experiments::config::named_experiments;
use deictic_experiments::config::TaskConfig;
use deictic_experiments::runner::{run_blocks_run_records, DecisionLabels};
use std::sync::atomic::{AtomicBool, AtomicU64};

#[test]
fn every_named_blocks_experiment_gives_the_same_records_compiled_or_direct() {
    let progress = AtomicU64::new(0);
    let never = AtomicBool::new(false);
    let mut compiled = Vec::new();
    let mut direct_only = Vec::new();
    for mut config in named_experiments() {
        if !matches!(config.task, TaskConfig::Blocks { .. }) {
            continue;
        }
        config.trials = 150;
        let config = config.check().expect("a named experiment is valid");
        let labels = DecisionLabels::for_task(&config.task);
        if compilable(&config).is_some() {
            assert!(
                for_experiment(&config).is_some(),
                "{} compiles",
                config.name
            );
            compiled.push(config.name.clone());
        } else {
            direct_only.push(config.name.clone());
        }
        for run in [0, 1, 7] {
            let records = || {
                run_blocks_run_records(&config, run, labels.as_ref(), &progress, &never)
                    .expect("a blocks task")
                    .expect("never stopped")
            };
            let fast = records();
            let direct = with_direct(records);
            assert_eq!(fast.trials.len(), 150);
            assert!(
                fast.trials == direct.trials,
                "{} run {run}: the trial records differ",
                config.name
            );
            assert!(
                fast.evaluation == direct.evaluation,
                "{} run {run}: the evaluation records differ",
                config.name
            );
        }
    }
    // Not compiled: lion-outliers (4 + 0–20 blocks), every task with slips, tips, jitter or a
    // teacher, and the full-state baseline (it sees the world state itself).
    for name in [
        "lion-outliers",
        "lion-slip-1",
        "lion-tip-5",
        "lion-jitter",
        "lion-teacher",
        "full-state-q",
    ] {
        assert!(
            direct_only.iter().any(|n| n == name),
            "{name} is not compiled"
        );
    }
    assert!(
        direct_only.iter().all(|n| n == "lion-outliers"
            || n.starts_with("full-state-q")
            || n.contains("slip")
            || n.contains("tip")
            || n.contains("jitter")
            || n.contains("teacher")),
        "only the outliers and the noisy or taught tasks are simulated directly: {direct_only:?}"
    );
    for name in [
        "lion",
        "lion-long",
        "lion-literal",
        "lion-nquit40",
        "plain-q",
        "variance-subtraction",
        "lion-no-suppression",
        "random",
        "lion-evaluated",
        "lion-threshold",
        "lion-partial",
        "lion-variable-cycle",
        "lion-single-cycle",
        "lion-decaying",
        "sarsa-lambda",
        "sarsa-lambda-overt",
        "windowed-q-2",
        "usm",
    ] {
        assert!(compiled.iter().any(|n| n == name), "{name} is compiled");
    }
}

/// A random agent that notes whether the runner gave it the compiled world.
#[derive(Clone, Copy)]
struct Noting<'a>(&'a AtomicBool);

impl deictic_learners::Learner for Noting<'_> {
    fn run_trial<E: deictic_perception::Environment, R: rand::Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: deictic_learners::TrialLimits,
        rng: &mut R,
        report: &mut deictic_learners::TrialReport,
        mode: deictic_learners::TrialMode,
    ) {
        if std::any::type_name::<E>().contains("CompiledEnv") {
            self.0.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        deictic_learners::RandomAgent.run_trial(env, limits, rng, report, mode);
    }

    fn table(&self) -> Option<&deictic_learners::QTable> {
        None
    }
}

#[test]
fn with_direct_holds_on_the_runners_own_worker_threads() {
    use deictic_experiments::runner::run_blocks_with;
    let mut c = deictic_experiments::config::named("random").unwrap();
    (c.runs, c.trials) = (4, 3);
    let c = c.check().unwrap();
    let progress = AtomicU64::new(0);
    let compiled = AtomicBool::new(false);
    let records = run_blocks_with(&c, 0..4, 2, |_| Noting(&compiled), &progress).unwrap();
    assert!(
        compiled.load(std::sync::atomic::Ordering::Relaxed),
        "random's task is compiled"
    );
    let direct = AtomicBool::new(false);
    let again =
        with_direct(|| run_blocks_with(&c, 0..4, 2, |_| Noting(&direct), &progress)).unwrap();
    assert!(
        !direct.load(std::sync::atomic::Ordering::Relaxed),
        "with_direct reaches the pool's threads"
    );
    assert_eq!(records, again, "and the records are the same");
}
