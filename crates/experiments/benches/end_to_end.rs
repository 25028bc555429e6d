//! End-to-end benchmarks of the `lion` and `variance-subtraction` experiments on one core: whole
//! runs of `run_blocks_run`
//! (pile generation, world, perception, learner, class labels, consistency labels, optimal steps
//! and the per-trial records; on the compiled world, as `deictic run` steps these tasks), with
//! throughput in internal actions (overt plus perceptual).
//!
//! This is the figure behind issue 5's "10 million internal actions per second per core, end to
//! end". The consistency labels (a fixed cost per experiment) are computed outside the timing. The
//! optimal-steps memo is process-wide, as in `deictic run`: after the first iteration every
//! 4-block pile of these runs is memoized, as it is after the first few runs of a reproduction,
//! and the compiled world (`deictic_experiments::compiled`), built once per process, is built.

use criterion::{criterion_main, BenchmarkId, Criterion, Throughput};
use deictic_experiments::config::{named, ExperimentConfig, LearnerConfig};
use deictic_experiments::runner::{run_blocks_run, DecisionLabels};
use deictic_learners::TieBreak;
use std::sync::atomic::AtomicU64;
use std::time::Duration;

/// Trials per timed run (a run of the paper's scale).
const TRIALS: u32 = 1000;

fn lion_runs(c: &mut Criterion) {
    runs_of(c, "lion", "lion-run", |_| {});
}

/// The same for variance subtraction (the `variance-subtraction` experiment).
fn variance_runs(c: &mut Criterion) {
    runs_of(c, "variance-subtraction", "variance-run", |_| {});
}

/// The `lion` experiment with `ties = "random-once"` (one draw per decision, only at a tied
/// maximum; other records than `lion`'s, so other runs), beside `lion-run`.
fn lion_random_once_runs(c: &mut Criterion) {
    runs_of(c, "lion", "lion-run-random-once", |config| {
        if let LearnerConfig::Lion(p) = &mut config.learner {
            p.ties = TieBreak::RandomOnce;
        }
    });
}

/// Runs 0 and 1 of the named experiment `name`, changed by `tweak`, timed whole, as
/// `end-to-end/ID`.
fn runs_of(c: &mut Criterion, name: &str, id: &str, tweak: impl Fn(&mut ExperimentConfig)) {
    let mut config = named(name).expect("the experiment exists");
    config.trials = TRIALS;
    tweak(&mut config);
    let config = config.check().expect("a valid config");
    let labels = DecisionLabels::for_task(&config.task);
    let progress = AtomicU64::new(0);
    let mut group = c.benchmark_group("end-to-end");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(8));
    for run in [0u32, 1] {
        // The same run gives the same records every time, so its internal actions are counted once.
        let records =
            run_blocks_run(&config, run, labels.as_ref(), &progress).expect("a blocks task");
        let actions: u64 = records
            .iter()
            .map(|r| (r.steps + r.perceptual_actions) as u64)
            .sum();
        eprintln!(
            "end-to-end/{name} run {run}: {TRIALS} trials, {actions} internal actions ({:.1} per trial)",
            actions as f64 / TRIALS as f64
        );
        group.throughput(Throughput::Elements(actions));
        group.bench_with_input(
            BenchmarkId::new(id, format!("run={run}/trials={TRIALS}")),
            &run,
            |b, &run| b.iter(|| run_blocks_run(&config, run, labels.as_ref(), &progress)),
        );
    }
    group.finish();
}

mod group {
    criterion::criterion_group!(
        benches,
        super::lion_runs,
        super::variance_runs,
        super::lion_random_once_runs
    );
}

criterion_main!(group::benches);
