//! Benchmarks of the optimal-steps solver used for every start pile of an experiment:
//! `green_task_plan` (A* with the green-task lower bound) on piles of 4, 24 and 104 blocks, and
//! the breadth-first `optimal_plan` on 4 blocks for comparison; and `green_task_plan` on the
//! piles of the `lion-outliers` experiment (4 blocks plus 0–20 outliers), where the runner's
//! per-run memo rarely hits; the same piles with the outlier reduction (`green_task_steps`,
//! docs/model.md section 7.1); and the optimal steps of a whole run's 1000 `lion-outliers` piles
//! memoized by pile notation as the runner does, with the full search and with the reduction;
//! and the memo keys of that run's piles, with the reduced pile built or keyed without building
//! it (a memo hit in the runner's `optimal_steps`).

mod common;

use common::{n_blocks, piles, OUTLIERS};
use criterion::{criterion_main, BenchmarkId, Criterion, Throughput};
use deictic_blocks::{BlocksTask, PileGenerator, Scene};
use deictic_perception::plan::{green_task_steps, inert_outlier_stacks, without_inert_outliers};
use deictic_perception::{
    green_task_lower_bound, green_task_plan, optimal_plan, Bindings, Figure3,
};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::collections::{HashMap, HashSet};
use std::hint::black_box;
use std::time::Duration;

/// A search limit far above what these piles need (the experiments use `plan_limit(n_blocks)`
/// of crates/experiments/src/runner.rs, about 154 000 nodes at 24 blocks).
const PLAN_LIMIT: usize = 20_000_000;
/// Piles solved per benchmark iteration (a mix of difficulty classes, from a fixed seed).
const PILES: usize = 16;

fn planner(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan");
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    group.throughput(Throughput::Elements(PILES as u64));
    let task = BlocksTask::default();
    let sm = Figure3::default();
    for outliers in OUTLIERS {
        let piles: Vec<Scene> = piles(outliers, PILES, 41);
        let steps: Vec<usize> = piles
            .iter()
            .map(|p| {
                green_task_plan(&task, &sm, p, PLAN_LIMIT)
                    .expect("solvable")
                    .steps()
            })
            .collect();
        let bound_exact = piles
            .iter()
            .zip(&steps)
            .filter(|(p, &s)| green_task_lower_bound(p, &Bindings::default()) as usize == s)
            .count();
        eprintln!(
            "{} blocks: {:.2} optimal steps per pile; the A* lower bound is exact on {bound_exact} of {PILES}",
            n_blocks(outliers),
            steps.iter().sum::<usize>() as f64 / PILES as f64
        );
        let param = format!("blocks={}", n_blocks(outliers));
        group.bench_with_input(
            BenchmarkId::new("green_task_plan", &param),
            &piles,
            |b, piles| {
                b.iter(|| {
                    for p in piles {
                        black_box(green_task_plan(&task, &sm, black_box(p), PLAN_LIMIT).ok());
                    }
                })
            },
        );
        if outliers == 0 {
            group.bench_with_input(
                BenchmarkId::new("optimal_plan (BFS)", &param),
                &piles,
                |b, piles| {
                    b.iter(|| {
                        for p in piles {
                            black_box(optimal_plan(&task, &sm, black_box(p), PLAN_LIMIT).ok());
                        }
                    })
                },
            );
        }
    }
    // The `lion-outliers` generator (crates/experiments/src/config.rs). The runner memoizes
    // optimal steps by pile notation per run; count how many of a run's 1000 piles are new.
    let generator = PileGenerator::Outliers {
        n_blocks: 4,
        min_outliers: 0,
        max_outliers: 20,
    };
    let mut rng = Pcg64Mcg::seed_from_u64(42);
    let run: Vec<Scene> = (0..1000).map(|_| generator.generate(&mut rng)).collect();
    let distinct: HashSet<String> = run.iter().map(|p| p.to_string()).collect();
    eprintln!(
        "lion-outliers: {} distinct piles in a run of 1000 trials ({:.1} blocks per pile)",
        distinct.len(),
        run.iter().map(|p| p.n_blocks()).sum::<usize>() as f64 / run.len() as f64
    );
    // More piles than above: their sizes vary from 4 to 24 blocks.
    let piles = &run[..4 * PILES];
    group.throughput(Throughput::Elements(piles.len() as u64));
    group.bench_with_input(
        BenchmarkId::new("green_task_plan", "blocks=4..24/lion-outliers"),
        piles,
        |b, piles| {
            b.iter(|| {
                for p in piles {
                    black_box(green_task_plan(&task, &sm, black_box(p), PLAN_LIMIT).ok());
                }
            })
        },
    );
    group.bench_with_input(
        BenchmarkId::new("green_task_steps (reduced)", "blocks=4..24/lion-outliers"),
        piles,
        |b, piles| {
            b.iter(|| {
                for p in piles {
                    black_box(green_task_steps(&task, &sm, black_box(p), PLAN_LIMIT).ok());
                }
            })
        },
    );
    // A whole run: the optimal steps of its 1000 piles, memoized by pile notation (of the pile
    // searched) in a memo that starts empty, as `optimal_steps` in the runner does for the first
    // run of a process.
    let reduced: Vec<Scene> = run
        .iter()
        .map(|p| without_inert_outliers(&sm.config, p).unwrap_or_else(|| p.clone()))
        .collect();
    let distinct_reduced: HashSet<String> = reduced.iter().map(|p| p.to_string()).collect();
    eprintln!(
        "lion-outliers: {} distinct reduced piles in the same run ({:.1} blocks per reduced pile)",
        distinct_reduced.len(),
        reduced.iter().map(|p| p.n_blocks()).sum::<usize>() as f64 / reduced.len() as f64
    );
    for (p, r) in run.iter().zip(&reduced).take(200) {
        assert_eq!(
            green_task_plan(&task, &sm, p, PLAN_LIMIT).unwrap().steps(),
            green_task_plan(&task, &sm, r, PLAN_LIMIT).unwrap().steps(),
            "{p}"
        );
    }
    let memoized = |piles: &[Scene]| {
        let mut memo: HashMap<String, usize> = HashMap::new();
        let mut total = 0;
        for p in piles {
            total += *memo.entry(p.to_string()).or_insert_with(|| {
                green_task_plan(&task, &sm, p, PLAN_LIMIT)
                    .expect("solvable")
                    .steps()
            });
        }
        total
    };
    group.sample_size(10);
    group.throughput(Throughput::Elements(run.len() as u64));
    group.bench_with_input(
        BenchmarkId::new("run of 1000, memoized/full", "lion-outliers"),
        &run,
        |b, run| b.iter(|| black_box(memoized(run))),
    );
    group.bench_with_input(
        BenchmarkId::new("run of 1000, memoized/reduced", "lion-outliers"),
        &run,
        |b, run| {
            b.iter(|| {
                let reduced: Vec<Scene> = run
                    .iter()
                    .map(|p| without_inert_outliers(&sm.config, p).unwrap_or_else(|| p.clone()))
                    .collect();
                black_box(memoized(&reduced))
            })
        },
    );
    // The memo key of each pile of the run, as on a memo hit (docs/performance.md, 2026-12-23):
    // the reduced pile built and its key taken, against the key of the reduced pile taken from
    // the whole pile without building it, as `optimal_steps` in the runner does now.
    let built = |p: &Scene| {
        without_inert_outliers(&sm.config, p).map_or_else(|| p.pile_key(), |r| r.pile_key())
    };
    let keyed = |p: &Scene| {
        inert_outlier_stacks(&sm.config, p).map_or_else(
            || p.pile_key(),
            |removed| p.pile_key_without(|s| removed[s]),
        )
    };
    for p in &run {
        assert_eq!(built(p), keyed(p), "{p}");
    }
    group.sample_size(20);
    group.bench_with_input(
        BenchmarkId::new("memo keys of a run/reduced pile built", "lion-outliers"),
        &run,
        |b, run| b.iter(|| run.iter().map(|p| built(black_box(p)).len()).sum::<usize>()),
    );
    group.bench_with_input(
        BenchmarkId::new("memo keys of a run/reduced pile keyed", "lion-outliers"),
        &run,
        |b, run| b.iter(|| run.iter().map(|p| keyed(black_box(p)).len()).sum::<usize>()),
    );
    group.finish();
}

/// The group lives in a private module: `criterion_group!` defines an undocumented `pub fn`.
mod group {
    criterion::criterion_group!(benches, super::planner);
}

criterion_main!(group::benches);
