//! Known-answer tests of the optimal steps of hand-built piles (docs/model.md §7: the shortest
//! sequence of overt actions, by search over pile, hand and action-marker binding), each derived by hand
//! beside the case, and a property that brackets the optimum of generated piles.
//!
//! The hand derivations use the Figure 3 semantics: to-color binds the first block of that color
//! scanning stacks left to right, each top to bottom (a held block is not found); stack-top and
//! stack-bottom move along the marker's own stack and fail on the table; grasp needs an empty
//! hand and a clear block, and the marker stays on the block it grasped; place needs a clear
//! target other than the held block, and on the table makes a new stack at the right end; place
//! does not move the marker. In the hand-built cases and the bracketing property the action
//! marker starts on the table (`start = "table"`, the reconstruction's choice before the
//! identification study); the goal is holding green. The default start, both markers on the
//! leftmost stack's top block, has its own known answers and the exact relation
//! `optimum(leftmost top) ≤ optimum(table) ≤ optimum(leftmost top) + 1` (last tests).
//!
//! Two facts bound every plan from an empty hand with k blocks on green. Removing one covering
//! block X costs at least 4 steps: a move onto X, grasp, a move off X (place on the held block
//! fails), place. Getting green then costs 2: a move onto green (the marker is on the last
//! place target, never green) and grasp. So optimum ≥ 4k + 2. And "to-green, to-top" always
//! reaches the top of green's stack, so each removal costs at most 5: optimum ≤ 5k + 2. A
//! removal costs exactly 4 when to-color of X's color finds X itself, that is when no block of
//! that color sits in a stack left of green's (placing on the table never puts one there).

mod support;

use deictic_blocks::{BlocksTask, DifficultyClass, PileGenerator, Scene};
use deictic_mdp::World;
use deictic_perception::{
    optimal_plan, Embodied, Environment, Figure3, Figure3Action, Figure3Config, ScanOrder,
    SensoryMotor, StartBindings,
};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// The Figure 3 system with its default choices except that both markers start on the table.
fn table_start() -> Figure3 {
    Figure3::new(Figure3Config {
        start: StartBindings::Table,
        ..Figure3Config::default()
    })
}

/// Search limit: far more than a pile of six blocks needs.
const LIMIT: usize = 2_000_000;

/// Whether every optimal plan uses action-to-top (a to-color move cannot reach some block that
/// has to be removed) or none does (the bound 4k + 2 is met, so every move is a forced
/// to-color, to-table or place, and none is to-top).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum StackTop {
    Needed,
    NotNeeded,
}

struct Case {
    pile: &'static str,
    class: Option<DifficultyClass>,
    steps: usize,
    stack_top: StackTop,
    /// The hand derivation, for the failure message (also written beside each case).
    why: &'static str,
}

fn cases() -> Vec<Case> {
    use DifficultyClass::*;
    use StackTop::*;
    vec![
        // g0. to-green (g0), grasp = 2. Nothing shorter: grasp at the table fails.
        Case {
            pile: "g",
            class: Some(Easy),
            steps: 2,
            stack_top: NotNeeded,
            why: "to-green, grasp",
        },
        // g0 | r1 | b2. Green is clear: to-green, grasp = 2.
        Case {
            pile: "g r b",
            class: Some(Easy),
            steps: 2,
            stack_top: NotNeeded,
            why: "to-green, grasp",
        },
        // r0 g1 b2. k = 1. to-blue finds b2 (the only blue), grasp, to-table, place ("rg b",
        // marker on the table), to-green, grasp = 6 = 4k + 2.
        Case {
            pile: "rgb",
            class: Some(Intermediate),
            steps: 6,
            stack_top: NotNeeded,
            why: "to-blue, grasp, to-table, place, to-green, grasp",
        },
        // g0 r1 | b2. k = 1. to-red finds r1 (green's stack is leftmost), grasp, to-table,
        // place ("g b r"), to-green, grasp = 6. The CLI's `solve "gr b"` prints this number.
        Case {
            pile: "gr b",
            class: Some(Intermediate),
            steps: 6,
            stack_top: NotNeeded,
            why: "to-red, grasp, to-table, place, to-green, grasp",
        },
        // g0 r1 | r2. k = 1. Scanning stack 0 top-down reaches r1 before the red of stack 1:
        // to-red finds r1 directly. 6.
        Case {
            pile: "gr r",
            class: Some(Intermediate),
            steps: 6,
            stack_top: NotNeeded,
            why: "to-red finds r1 (stack 0 first): 6",
        },
        // r0 | g1 r2. k = 1. to-red finds r0 (stack 0 comes first), not r2; from the table
        // to-top fails, so reaching r2 takes to-green (g1), to-top (r2). Then grasp, to-table,
        // place, to-green, grasp = 7 = 5k + 2.
        Case {
            pile: "r gr",
            class: Some(Intermediate),
            steps: 7,
            stack_top: Needed,
            why: "to-green, to-top, grasp, to-table, place, to-green, grasp",
        },
        // r0 b1 | g2 r3. k = 1. The scan of stack 0 top-down meets b1 then r0: the buried r0
        // is the first red, so again to-green, to-top reach r3. 7.
        Case {
            pile: "rb gr",
            class: Some(Intermediate),
            steps: 7,
            stack_top: Needed,
            why: "buried r0 shadows r3: to-green, to-top, grasp, to-table, place, to-green, grasp",
        },
        // b0 g1 b2. k = 1. Top-down, the scan meets b2 before b0: to-blue reaches the top
        // block directly. 6.
        Case {
            pile: "bgb",
            class: Some(Intermediate),
            steps: 6,
            stack_top: NotNeeded,
            why: "to-blue finds b2 (top-down scan): 6",
        },
        // g0 r1 b2. k = 2. to-blue (b2), grasp, to-table, place -> "gr b"; to-red (r1), grasp,
        // to-table, place -> "g b r"; to-green, grasp = 10 = 4k + 2.
        Case {
            pile: "grb",
            class: Some(Difficult),
            steps: 10,
            stack_top: NotNeeded,
            why: "4 + 4 + 2",
        },
        // b0 | g1 r2 b3. k = 2. to-blue finds b0, so: to-green, to-top (b3), grasp, to-table,
        // place -> "b gr b" (5); to-red finds r2 (no red left of green's stack), grasp,
        // to-table, place -> "b g b r" (4); to-green, grasp (2) = 11.
        Case {
            pile: "b grb",
            class: Some(Difficult),
            steps: 11,
            stack_top: Needed,
            why: "5 + 4 + 2",
        },
        // g0 r1 b2 r3. k = 3. to-red (r3: top-down), grasp, to-table, place -> "grb r";
        // to-blue (b2), ... -> "gr r b"; to-red (r1: stack 0 before stack 1), ... -> "g r b r";
        // to-green, grasp = 14 = 4k + 2.
        Case {
            pile: "grbr",
            class: Some(MostDifficult),
            steps: 14,
            stack_top: NotNeeded,
            why: "4 + 4 + 4 + 2",
        },
        // b0 | g1 r2 b3 r4. k = 3. r4: to-red finds it (stack 0 has no red), 4 -> "b grb r";
        // b3: to-blue finds b0, so to-green, to-top, 5 -> "b gr r b"; r2: to-red finds it, 4
        // -> "b g r b r"; to-green, grasp, 2. 4 + 5 + 4 + 2 = 15. Putting a removed block on b0
        // instead does not help: b0 is still the first blue, scanned below it.
        Case {
            pile: "b grbr",
            class: Some(MostDifficult),
            steps: 15,
            stack_top: Needed,
            why: "4 + 5 + 4 + 2",
        },
        // g0 r1 r2 r3 b4. k = 4 (class "3 or more"). to-blue (b4), then to-red finds the top
        // red each time (top-down): 4 removals of 4, then 2: 18 = 4k + 2.
        Case {
            pile: "grrrb",
            class: Some(MostDifficult),
            steps: 18,
            stack_top: NotNeeded,
            why: "4 x 4 + 2",
        },
        // g0 | hand r1. The action marker starts on the table, which is always clear: place
        // (r becomes a new stack) works at once, then to-green, grasp = 3.
        Case {
            pile: "g hand:r",
            class: Some(Easy),
            steps: 3,
            stack_top: NotNeeded,
            why: "place (on the table), to-green, grasp",
        },
        // g0 r1 | hand b2. place b on the table (marker stays on the table) -> "gr b", then the
        // 6 steps of "gr b": 7.
        Case {
            pile: "gr hand:b",
            class: Some(Intermediate),
            steps: 7,
            stack_top: NotNeeded,
            why: "place, then to-red, grasp, to-table, place, to-green, grasp",
        },
        // Green already in hand: the start is a goal, the plan is empty.
        Case {
            pile: "r hand:g",
            class: None,
            steps: 0,
            stack_top: NotNeeded,
            why: "already holding green",
        },
    ]
}

/// Replays a plan through the embodied task and checks it is a real solution: only overt
/// actions, the goal entered on the last step and not before.
fn replay(scene: &Scene, sm: Figure3, plan: &[deictic_perception::InternalAction]) {
    let mut env = Embodied::new(BlocksTask::default(), sm, scene.clone());
    let mut rng = Pcg64Mcg::seed_from_u64(0);
    for (i, &a) in plan.iter().enumerate() {
        assert!(sm.is_overt(a), "{scene}: plan uses perceptual action {a:?}");
        let feedback = env.act(a, &mut rng);
        assert_eq!(
            feedback.goal,
            i + 1 == plan.len(),
            "{scene}: goal after step {} of {}",
            i + 1,
            plan.len()
        );
    }
    assert!(
        env.state().holds_green(),
        "{scene}: plan ends holding green"
    );
}

#[test]
fn optimal_steps_of_hand_built_piles() {
    let task = BlocksTask::default();
    let sm = table_start();
    let mut classes_seen = [false; 4];
    for case in cases() {
        let scene: Scene = case.pile.parse().unwrap();
        assert_eq!(scene.difficulty_class(), case.class, "{}", case.pile);
        if let Some(c) = case.class {
            classes_seen[c.index()] = true;
        }
        let plan = optimal_plan(&task, &sm, &scene, LIMIT).unwrap();
        assert_eq!(
            plan.steps(),
            case.steps,
            "{}: by hand {} ({}), the solver says {:?}",
            case.pile,
            case.steps,
            case.why,
            plan.actions
                .iter()
                .map(|&a| sm.action_name(a))
                .collect::<Vec<_>>()
        );
        replay(&scene, sm, &plan.actions);
        let uses_top = plan
            .actions
            .contains(&Figure3Action::ActionToTop.internal());
        match case.stack_top {
            StackTop::Needed => assert!(uses_top, "{}: needs stack-top", case.pile),
            StackTop::NotNeeded => assert!(!uses_top, "{}: no stack-top", case.pile),
        }
    }
    assert_eq!(classes_seen, [true; 4], "every difficulty class is covered");
}

#[test]
fn the_scan_order_choice_changes_the_optimum() {
    // b0 g1 b2 scanned bottom-up: to-blue finds b0, so reaching b2 takes to-green, to-top
    // (or to-blue, to-top): 2 + grasp, to-table, place, to-green, grasp = 7, one more than
    // the default top-down scan's 6.
    let bottom_up = Figure3::new(Figure3Config {
        scan_order: ScanOrder::LeftToRightBottomUp,
        start: StartBindings::Table,
        ..Figure3Config::default()
    });
    let scene: Scene = "bgb".parse().unwrap();
    let plan = optimal_plan(&BlocksTask::default(), &bottom_up, &scene, LIMIT).unwrap();
    assert_eq!(plan.steps(), 7);
    replay(&scene, bottom_up, &plan.actions);
    // g0 r1 | b2 has one block of each color, so the scan order cannot matter: 6 both ways.
    let scene: Scene = "gr b".parse().unwrap();
    let plan = optimal_plan(&BlocksTask::default(), &bottom_up, &scene, LIMIT).unwrap();
    assert_eq!(plan.steps(), 6);
}

#[test]
fn the_solver_is_deterministic() {
    let task = BlocksTask::default();
    let sm = table_start();
    let scene: Scene = "b grbr".parse().unwrap();
    let first = optimal_plan(&task, &sm, &scene, LIMIT).unwrap();
    let second = optimal_plan(&task, &sm, &scene, LIMIT).unwrap();
    assert_eq!(first, second);
}

#[test]
fn a_tiny_search_limit_is_reported_not_panicked() {
    let task = BlocksTask::default();
    let scene: Scene = "grbr".parse().unwrap();
    let err = optimal_plan(&task, &table_start(), &scene, 10).unwrap_err();
    assert_eq!(err, deictic_perception::PlanError::TooLarge(10));
}

proptest! {
    #![proptest_config(support::proptest_config(64, "proptest-regressions/optimal_steps.txt"))]

    /// For a generated pile (hand empty) with k blocks on green, 4k + 2 ≤ optimum ≤ 5k + 2
    /// (module docs), and the optimum is exactly 4k + 2 when, for every block on green, no
    /// block of its color sits in a stack left of green's.
    #[test]
    fn generated_optima_are_bracketed_by_the_hand_bounds(
        seed in any::<u64>(),
        unbiased in any::<bool>(),
        n_blocks in 1u16..=5,
    ) {
        let generator = if unbiased {
            PileGenerator::Unbiased { n_blocks }
        } else {
            PileGenerator::ClassUniform { n_blocks }
        };
        let task = BlocksTask { generator, ..BlocksTask::default() };
        let scene = task.reset(&mut Pcg64Mcg::seed_from_u64(seed));
        let green = scene.green_block().unwrap();
        let (green_stack, height) = scene.position(green).unwrap();
        let k = scene.blocks_above(green);
        let plan = optimal_plan(&task, &table_start(), &scene, LIMIT).unwrap();
        prop_assert!(plan.steps() >= 4 * k + 2, "{scene}: {} < 4k+2", plan.steps());
        prop_assert!(plan.steps() <= 5 * k + 2, "{scene}: {} > 5k+2", plan.steps());
        let left_colors: Vec<_> = scene.stacks()[..green_stack]
            .iter()
            .flatten()
            .map(|&b| scene.color(b))
            .collect();
        let unshadowed = scene.stacks()[green_stack][height + 1..]
            .iter()
            .all(|&b| !left_colors.contains(&scene.color(b)));
        if unshadowed {
            prop_assert_eq!(plan.steps(), 4 * k + 2, "{}", scene);
        }
    }
}

#[test]
fn optimal_steps_with_the_default_start_on_the_leftmost_top_block() {
    let task = BlocksTask::default();
    let sm = Figure3::default();
    assert_eq!(sm.config.start, StartBindings::LeftmostTop);
    for (pile, steps, why) in [
        // The markers start on g0, which is clear: grasp.
        ("g r", 1, "grasp"),
        // They start on r0: to-green, grasp.
        ("r g", 2, "to-green, grasp"),
        // g0 r1 | b2: they start on r1, the block on green: grasp, to-table, place, to-green,
        // grasp (one step less than from the table, which needs to-red first).
        ("gr b", 5, "grasp, to-table, place, to-green, grasp"),
        // b0 | g1 r2: they start on b0; to-red finds r2 (top-down): to-red, grasp, to-table,
        // place, to-green, grasp, as from the table.
        ("b gr", 6, "to-red, grasp, to-table, place, to-green, grasp"),
        // g0 b1 r2: they start on r2: grasp, to-table, place, to-blue (b1, now clear), grasp,
        // to-table, place, to-green, grasp.
        ("gbr", 9, "r2 then b1 removed from the start on r2"),
    ] {
        let scene: Scene = pile.parse().unwrap();
        let plan = optimal_plan(&task, &sm, &scene, LIMIT).unwrap();
        assert_eq!(plan.steps(), steps, "{pile}: by hand {steps} ({why})");
        replay(&scene, sm, &plan.actions);
    }
}

proptest! {
    #![proptest_config(support::proptest_config(64, "proptest-regressions/optimal_steps.txt"))]

    /// With the default scan, starting on the leftmost top block never costs a step and saves at
    /// most one: every optimal plan from the table starts with a to-color move, which lands where
    /// it would from anywhere; and from the table, to-color of the leftmost top block's color
    /// lands on it (it is the first block of the scan).
    #[test]
    fn the_leftmost_top_start_saves_at_most_one_step(
        seed in any::<u64>(),
        n_blocks in 1u16..=5,
    ) {
        let task = BlocksTask {
            generator: PileGenerator::ClassUniform { n_blocks },
            ..BlocksTask::default()
        };
        let scene = task.reset(&mut Pcg64Mcg::seed_from_u64(seed));
        let from_top = optimal_plan(&task, &Figure3::default(), &scene, LIMIT).unwrap().steps();
        let from_table = optimal_plan(&task, &table_start(), &scene, LIMIT).unwrap().steps();
        prop_assert!(from_top <= from_table, "{scene}: {from_top} > {from_table}");
        prop_assert!(from_table <= from_top + 1, "{scene}: {from_table} > {from_top} + 1");
    }
}
