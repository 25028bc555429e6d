//! Benchmarks of the blocks world through the Figure 3 sensory-motor system: one observation
//! (`Figure3::observe`, and `SensoryMotor::perceive`, which also packs the 20 bits) with both
//! markers on blocks, and overt steps through `Embodied::act`, on piles of 4, 24 and 104 blocks.

mod common;

use common::{n_blocks, piles, OUTLIERS};
use criterion::{criterion_main, BenchmarkId, Criterion, Throughput};
use deictic_blocks::{BlockId, BlocksTask, Object, Scene};
use deictic_perception::{
    Bindings, Embodied, Environment, Figure3, Figure3Action, InternalAction, SensoryMotor,
};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::hint::black_box;
use std::time::Duration;

/// Scenes per benchmark iteration: timing a mix of piles, not one lucky layout.
const SCENES: usize = 16;

/// The action marker on the green block, the attention marker on the block with the highest id
/// (a non-green block of the core pile with 4 blocks, the last outlier otherwise).
fn markers_on_blocks(scene: &Scene) -> Bindings {
    let green = scene
        .green_block()
        .expect("generated piles have one green block");
    Bindings {
        action: Object::Block(green),
        attention: Object::Block(BlockId(scene.n_blocks() as u16 - 1)),
    }
}

fn observation(c: &mut Criterion) {
    let mut group = c.benchmark_group("observe");
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(2));
    group.throughput(Throughput::Elements(SCENES as u64));
    let sm = Figure3::default();
    for outliers in OUTLIERS {
        let cases: Vec<(Scene, Bindings)> = piles(outliers, SCENES, 11)
            .into_iter()
            .map(|s| {
                let b = markers_on_blocks(&s);
                (s, b)
            })
            .collect();
        let blocks = n_blocks(outliers);
        group.bench_with_input(
            BenchmarkId::new("Figure3::observe", format!("blocks={blocks}")),
            &cases,
            |b, cases| {
                b.iter(|| {
                    for (scene, bindings) in cases {
                        black_box(Figure3::observe(black_box(scene), black_box(bindings)));
                    }
                })
            },
        );
        group.bench_with_input(
            BenchmarkId::new("SensoryMotor::perceive", format!("blocks={blocks}")),
            &cases,
            |b, cases| {
                b.iter(|| {
                    for (scene, bindings) in cases {
                        black_box(sm.perceive(black_box(scene), black_box(bindings)));
                    }
                })
            },
        );
    }
    group.finish();
}

/// Overt action cycles that never grasp green, so the scene never reaches the goal:
/// marker moves only (the world is untouched), and a red block taken to the table.
const CYCLES: [(&str, &[Figure3Action]); 2] = [
    (
        "to-red/to-table",
        &[Figure3Action::ActionToRed, Figure3Action::ActionToTable],
    ),
    (
        "to-red/grasp/to-table/place",
        &[
            Figure3Action::ActionToRed,
            Figure3Action::Grasp,
            Figure3Action::ActionToTable,
            Figure3Action::Place,
        ],
    ),
];

fn overt_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("act");
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(2));
    for (name, cycle) in CYCLES {
        let actions: Vec<InternalAction> = cycle.iter().map(|a| a.internal()).collect();
        group.throughput(Throughput::Elements((SCENES * actions.len()) as u64));
        for outliers in OUTLIERS {
            let mut envs: Vec<Embodied<BlocksTask, Figure3>> = piles(outliers, SCENES, 12)
                .into_iter()
                .map(|s| Embodied::new(BlocksTask::default(), Figure3::default(), s))
                .collect();
            let mut rng = Pcg64Mcg::seed_from_u64(13);
            let id = BenchmarkId::new(name, format!("blocks={}", n_blocks(outliers)));
            group.bench_function(id, |b| {
                b.iter(|| {
                    for env in envs.iter_mut() {
                        for &a in &actions {
                            let feedback = env.act(black_box(a), &mut rng);
                            debug_assert!(!feedback.goal);
                            black_box(feedback);
                        }
                    }
                })
            });
        }
    }
    group.finish();
}

/// The group lives in a private module: `criterion_group!` defines an undocumented `pub fn`.
mod group {
    criterion::criterion_group!(benches, super::observation, super::overt_step);
}

criterion_main!(group::benches);
