//! The outlier reduction of the optimal-steps search (docs/model.md section 7.1) against the full
//! search: on every pile of large seeded samples of the `outliers` generator, for the Figure 3
//! configurations the experiments use and every scan order and start binding, and on the edge
//! cases (no outliers, the most outliers, outliers of one color only).

use deictic_blocks::{BlocksTask, Color, PileGenerator, Scene};
use deictic_perception::figure3::{ColorChoice, Figure3Config, ScanOrder, StartBindings};
use deictic_perception::plan::{
    green_task_steps, inert_outlier_stacks, outlier_protectors, without_inert_outliers,
};
use deictic_perception::{green_task_plan, Figure3};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// The search limit of the comparisons: far above what any pile here needs.
const LIMIT: usize = 20_000_000;

/// The generator of `lion-outliers` (crates/experiments/src/config.rs).
const LION_OUTLIERS: PileGenerator = PileGenerator::Outliers {
    n_blocks: 4,
    min_outliers: 0,
    max_outliers: 20,
};

/// The full search's optimal steps.
fn full(sm: &Figure3, scene: &Scene) -> usize {
    green_task_plan(&BlocksTask::default(), sm, scene, LIMIT)
        .expect("every generated pile is solvable within the limit")
        .steps()
}

/// Compares the reduced with the full search on `n` piles of `generator` from `seed`; returns
/// how many piles the reduction made smaller.
fn compare(config: Figure3Config, generator: PileGenerator, n: usize, seed: u64) -> usize {
    let sm = Figure3::new(config);
    let task = BlocksTask::default();
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut reduced = 0;
    for _ in 0..n {
        let scene = generator.generate(&mut rng);
        let removed = inert_outlier_stacks(&config, &scene);
        if let Some(r) = without_inert_outliers(&config, &scene) {
            assert!(r.n_blocks() < scene.n_blocks());
            // The optimal-steps memo keys the reduced pile before building it.
            let removed = removed.as_ref().expect("the stacks of a reduction");
            assert_eq!(r.pile_key(), scene.pile_key_without(|s| removed[s]));
            reduced += 1;
        } else {
            assert_eq!(removed, None, "{scene}");
        }
        let fast = green_task_steps(&task, &sm, &scene, LIMIT).expect("solvable");
        assert_eq!(fast, full(&sm, &scene), "{config:?} on {scene}");
    }
    reduced
}

/// The Figure 3 configurations of the comparison: the default (every named blocks experiment,
/// `lion-outliers` included), every other scan order, the other start bindings, and the held
/// block findable.
fn configs() -> Vec<Figure3Config> {
    let mut out = vec![Figure3Config::default()];
    for scan_order in ScanOrder::ALL.into_iter().skip(1) {
        out.push(Figure3Config {
            scan_order,
            ..Figure3Config::default()
        });
    }
    for start in [
        StartBindings::Table,
        StartBindings::ActionLeftmostTop,
        StartBindings::AttentionLeftmostTop,
    ] {
        out.push(Figure3Config {
            start,
            ..Figure3Config::default()
        });
    }
    out.push(Figure3Config {
        held_block_findable: true,
        ..Figure3Config::default()
    });
    out.push(Figure3Config {
        scan_order: ScanOrder::RightToLeftBottomUp,
        start: StartBindings::Table,
        held_block_findable: true,
        ..Figure3Config::default()
    });
    out
}

#[test]
fn the_reduction_agrees_with_the_full_search_on_lion_outliers_piles() {
    // The default configuration, as `lion-outliers` runs it: a large sample.
    let reduced = compare(Figure3Config::default(), LION_OUTLIERS, 20_000, 1991);
    assert!(reduced > 15_000, "only {reduced} piles reduced");
}

#[test]
fn the_reduction_agrees_with_the_full_search_under_every_scan_order_and_start() {
    for (i, config) in configs().into_iter().enumerate() {
        let a = compare(config, LION_OUTLIERS, 2000, 100 + i as u64);
        // Exactly 20 outliers, the most of `lion-outliers`.
        let b = compare(
            config,
            PileGenerator::Outliers {
                n_blocks: 4,
                min_outliers: 20,
                max_outliers: 20,
            },
            500,
            200 + i as u64,
        );
        // The reduction must have fired, or both sides ran the full search: it removes an
        // outlier from most piles of 0–20 outliers and from nearly every pile of 20.
        assert!(
            a > 1000 && b > 450,
            "{config:?}: {a} of 2000, {b} of 500 reduced"
        );
    }
}

#[test]
fn the_reduction_agrees_with_the_full_search_with_more_blocks_on_green() {
    // Up to 5 blocks on green (two protectors kept per color from 3 on), and many outliers.
    for (i, config) in configs().into_iter().take(5).enumerate() {
        let c = compare(
            config,
            PileGenerator::Outliers {
                n_blocks: 6,
                min_outliers: 0,
                max_outliers: 12,
            },
            300,
            300 + i as u64,
        );
        assert!(c > 150, "{config:?}: {c} of 300 reduced");
    }
}

#[test]
fn edge_cases() {
    use Color::{Blue, Green, Red};
    let sm = Figure3::default();
    let task = BlocksTask::default();
    let config = Figure3Config::default();
    // No outliers: nothing to remove.
    let mut rng = Pcg64Mcg::seed_from_u64(7);
    for _ in 0..200 {
        let scene = PileGenerator::default().generate(&mut rng);
        let r = without_inert_outliers(&config, &scene);
        assert!(r.is_none_or(|r| r.n_blocks() < scene.n_blocks()));
        assert_eq!(
            green_task_steps(&task, &sm, &scene, LIMIT).unwrap(),
            full(&sm, &scene)
        );
    }
    // Outliers of one color only, of each color, on either side of the green stack, with 0 to 3
    // blocks on green.
    for color in [Red, Blue] {
        for above in 0..=3usize {
            for left in [0usize, 1, 2, 5, 20] {
                for right in [0usize, 1, 2, 5, 20] {
                    let mut stacks: Vec<Vec<Color>> = vec![vec![color]; left];
                    let mut green_stack = vec![Green];
                    green_stack.extend((0..above).map(|i| if i % 2 == 0 { Red } else { Blue }));
                    stacks.push(green_stack);
                    stacks.extend(std::iter::repeat_n(vec![color], right));
                    let scene = Scene::from_color_stacks(&stacks).unwrap();
                    for config in configs() {
                        let sm = Figure3::new(config);
                        assert_eq!(
                            green_task_steps(&task, &sm, &scene, LIMIT).unwrap(),
                            full(&sm, &scene),
                            "{config:?} on {scene}"
                        );
                    }
                    let reduced = without_inert_outliers(&config, &scene);
                    let searched = reduced.as_ref().unwrap_or(&scene);
                    let outliers = searched
                        .stacks()
                        .iter()
                        .filter(|s| s.len() == 1 && searched.color(s[0]) != Green)
                        .count();
                    assert_eq!(outliers, (left + right).min(outlier_protectors(above)));
                }
            }
        }
    }
    // A held block, or a choice rule other than the first block in scan order: not reduced.
    let scene =
        Scene::from_color_stacks(&[vec![Red], vec![Green, Blue], vec![Red], vec![Red]]).unwrap();
    assert!(without_inert_outliers(&config, &scene).is_some());
    for color_choice in [ColorChoice::ClearFirst, ColorChoice::Nearest] {
        let config = Figure3Config {
            color_choice,
            ..Figure3Config::default()
        };
        assert!(without_inert_outliers(&config, &scene).is_none());
    }
    let mut held = scene.clone();
    assert!(held.grasp(deictic_blocks::Object::Block(held.stacks()[1][1])));
    assert!(without_inert_outliers(&config, &held).is_none());
}

#[test]
fn the_two_protectors_with_three_blocks_on_green_are_kept() {
    // With 3 blocks on green, ⌊4/4⌋ + 1 = 2 outliers of each color are kept.
    assert_eq!(outlier_protectors(0), 1);
    assert_eq!(outlier_protectors(2), 1);
    assert_eq!(outlier_protectors(3), 2);
    assert_eq!(outlier_protectors(6), 2);
    assert_eq!(outlier_protectors(7), 3);
    use Color::{Blue, Green, Red};
    let scene = Scene::from_color_stacks(&[
        vec![Blue],
        vec![Red],
        vec![Red],
        vec![Red],
        vec![Green, Red, Blue, Red],
        vec![Blue],
        vec![Blue],
    ])
    .unwrap();
    let r = without_inert_outliers(&Figure3Config::default(), &scene).unwrap();
    assert_eq!(r.stacks().len(), 5, "{r}");
}
