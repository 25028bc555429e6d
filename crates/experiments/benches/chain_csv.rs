//! `chain.csv` formatting on one core: the writer of `deictic_experiments::output::chain_csv`
//! (digits from `ryu`, written without the formatting machinery) against the same rows written
//! with `write!` and `Display`, as the writer did before, over 100 000 rows of values like a chain
//! run's (a chain experiment writes 1 000 000 such rows).

use criterion::{criterion_main, Criterion, Throughput};
use deictic_experiments::output::chain_csv;
use deictic_experiments::runner::ChainRecord;
use std::hint::black_box;
use std::io::Write as _;

/// `runs` × `trials` records of a 7-state chain whose values move toward a discounted reward of
/// 500 by a TD-like rule, so that they have the long expansions of real runs (`196.204`,
/// `2.8800000000000003`).
fn chain_like(runs: u32, trials: u32) -> Vec<ChainRecord> {
    let mut out = Vec::with_capacity((runs * trials) as usize);
    for run in 0..runs {
        let mut values = [0.0f64; 7];
        let alpha = 0.1 + 0.05 * f64::from(run % 8);
        for trial in 0..trials {
            for t in (0..7).rev() {
                let target = if t == 6 { 500.0 } else { 0.8 * values[t + 1] };
                values[t] += alpha * (target - values[t]);
            }
            out.push(ChainRecord {
                run,
                trial,
                steps: 7 + trial % 5,
                values: values.to_vec(),
                greedy: (0..7).map(|t| u8::from((trial + t) % 3 != 0)).collect(),
            });
        }
    }
    out
}

/// The rows as written with `write!` and `Display` (the bytes `chain_csv` must give).
fn with_display(records: &[ChainRecord]) -> Vec<u8> {
    let mut out = Vec::new();
    for r in records {
        write!(out, "{},{},{}", r.run, r.trial, r.steps).unwrap();
        for v in &r.values {
            write!(out, ",{v}").unwrap();
        }
        for g in &r.greedy {
            write!(out, ",{g}").unwrap();
        }
        out.push(b'\n');
    }
    out
}

fn formatting(c: &mut Criterion) {
    let records = chain_like(100, 1000);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let written = pool.install(|| chain_csv(&records));
    let body = &written[written.iter().position(|&b| b == b'\n').unwrap() + 1..];
    assert_eq!(body, with_display(&records), "the same bytes as Display");
    let mut group = c.benchmark_group("chain-csv");
    group.throughput(Throughput::Elements(records.len() as u64));
    group.sample_size(20);
    group.bench_function("display", |b| b.iter(|| with_display(black_box(&records))));
    group.bench_function("chain_csv", |b| {
        b.iter(|| pool.install(|| chain_csv(black_box(&records))))
    });
    group.finish();
}

mod group {
    criterion::criterion_group!(benches, super::formatting);
}

criterion_main!(group::benches);
