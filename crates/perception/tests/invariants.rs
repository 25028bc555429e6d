//! Property tests (proptest) of the blocks world seen through the Figure 3 system: over random
//! piles (a random generator kind and seed, or a random pile string) and random sequences of
//! internal actions executed through `Embodied`, blocks are conserved, at most one block is
//! held, markers stay bound to existing objects, only clear blocks are grasped, and the
//! observation decodes back to fields that agree with the scene. Also: pile notation
//! round-trips for generated scenes and random pile strings.
//!
//! The expected observation fields are recomputed here from the stacks directly, not through
//! `Scene::position` or `Figure3::aspects`, so the property does not restate the code it tests.

mod support;

use deictic_blocks::{parse_pile, BlockId, BlocksTask, Color, Object, PileGenerator, Scene};
use deictic_mdp::World;
use deictic_perception::{
    Bindings, Embodied, Environment, Figure3, Figure3Action, Figure3Config, InternalAction,
    InternalState, MarkerAspects, Observation, ScanOrder, SensoryMotor, StackReference,
    StartBindings,
};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::collections::HashMap;

/// Where a start scene comes from.
#[derive(Clone, Debug)]
enum Source {
    /// A pile generator and the seed of its generator.
    Generated(PileGenerator, u64),
    /// Pile notation.
    Written(String),
}

impl Source {
    fn scene(&self) -> Scene {
        match self {
            Source::Generated(generator, seed) => {
                generator.generate(&mut Pcg64Mcg::seed_from_u64(*seed))
            }
            Source::Written(text) => parse_pile(text).unwrap(),
        }
    }
}

fn generator() -> impl Strategy<Value = PileGenerator> {
    prop_oneof![
        (1u16..=6).prop_map(|n_blocks| PileGenerator::ClassUniform { n_blocks }),
        (1u16..=6).prop_map(|n_blocks| PileGenerator::Unbiased { n_blocks }),
        (1u16..=5, 0u16..=3, 0u16..=4).prop_map(|(n_blocks, min_outliers, extra)| {
            PileGenerator::Outliers {
                n_blocks,
                min_outliers,
                max_outliers: min_outliers + extra,
            }
        }),
    ]
}

/// Canonical pile strings (single spaces): up to four stacks of up to four blocks, maybe a held
/// block; or a held block alone. Any number of greens, including none.
fn pile_text() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => "[rgb]{1,4}( [rgb]{1,4}){0,3}( hand:[rgb])?",
        1 => "hand:[rgb]",
    ]
}

fn source() -> impl Strategy<Value = Source> {
    prop_oneof![
        (generator(), any::<u64>()).prop_map(|(g, seed)| Source::Generated(g, seed)),
        pile_text().prop_map(Source::Written),
    ]
}

fn figure3_config() -> impl Strategy<Value = Figure3Config> {
    (any::<bool>(), any::<bool>(), any::<bool>(), 0..4usize).prop_map(
        |(bottom_up, held, action_stack, start)| {
            Figure3Config {
                scan_order: if bottom_up {
                    ScanOrder::LeftToRightBottomUp
                } else {
                    ScanOrder::LeftToRightTopDown
                },
                held_block_findable: held,
                attention_stack: if action_stack {
                    StackReference::ActionMarkerStack
                } else {
                    StackReference::OwnStack
                },
                start: StartBindings::ALL[start],
                // The bit-level readings stay at their defaults here: these properties compare with
                // `Figure3::observe`, the default reading (the others are tested in figure3.rs).
                ..Figure3Config::default()
            }
        },
    )
}

/// The blocks where they are, in reading order: stack by stack, bottom to top, the held one last.
fn reading_order(scene: &Scene) -> impl Iterator<Item = BlockId> + '_ {
    scene.stacks().iter().flatten().copied().chain(scene.held())
}

/// The colors of the blocks where they are (stacks and hand), sorted: the multiset of colors.
fn placed_colors(scene: &Scene) -> Vec<Color> {
    let mut colors: Vec<Color> = reading_order(scene).map(|b| scene.color(b)).collect();
    colors.sort();
    colors
}

/// Block id -> (stack, height), from the stacks directly.
fn positions(scene: &Scene) -> HashMap<BlockId, (usize, usize)> {
    let mut at = HashMap::new();
    for (i, stack) in scene.stacks().iter().enumerate() {
        for (h, &b) in stack.iter().enumerate() {
            at.insert(b, (i, h));
        }
    }
    at
}

/// Every structural invariant of a scene, given how many blocks and which colors it started with.
fn check_scene(scene: &Scene, n_blocks: usize, colors: &[Color]) -> Result<(), TestCaseError> {
    prop_assert_eq!(scene.n_blocks(), n_blocks, "block count in {}", scene);
    prop_assert_eq!(placed_colors(scene), colors.to_vec(), "colors in {}", scene);
    let mut ids: Vec<u16> = reading_order(scene).map(|b| b.0).collect();
    ids.sort_unstable();
    let all: Vec<u16> = (0..n_blocks as u16).collect();
    prop_assert_eq!(ids, all, "each block in exactly one place in {}", scene);
    prop_assert!(scene.stacks().iter().all(|s| !s.is_empty()), "{}", scene);
    if let Some(h) = scene.held() {
        prop_assert!(
            !scene.stacks().iter().flatten().any(|&b| b == h),
            "held block also in a stack in {}",
            scene
        );
    }
    let in_stacks: usize = scene.stacks().iter().map(Vec::len).sum();
    prop_assert_eq!(in_stacks + usize::from(scene.held().is_some()), n_blocks);
    Ok(())
}

fn check_bound(scene: &Scene, object: Object, marker: &str) -> Result<(), TestCaseError> {
    if let Object::Block(b) = object {
        prop_assert!(
            usize::from(b.0) < scene.n_blocks(),
            "{} marker bound to missing block {:?} in {}",
            marker,
            b,
            scene
        );
    }
    Ok(())
}

/// The aspects of a marker, recomputed from the stacks.
fn expected_aspects(scene: &Scene, object: Object) -> MarkerAspects {
    let Object::Block(b) = object else {
        return MarkerAspects::default();
    };
    let at = positions(scene);
    let (above, on_table) = match at.get(&b) {
        Some(&(i, h)) => (scene.stacks()[i].len() - 1 - h, h == 0),
        None => (0, false),
    };
    MarkerAspects {
        color: Some(scene.color(b)),
        is_block: true,
        blocks_above: above.min(3) as u8,
        on_table,
        held: scene.held() == Some(b),
    }
}

/// The observation agrees with the scene field by field, and decodes back to itself.
fn check_observation(
    scene: &Scene,
    marks: &Bindings,
    seen: InternalState,
) -> Result<(), TestCaseError> {
    let obs = Figure3::observe(scene, marks);
    prop_assert_eq!(obs.encode(), seen, "Embodied::observe is P(s, c)");
    prop_assert_eq!(Observation::decode(obs.encode()), obs);
    prop_assert!(obs.encode().0 < 1 << Observation::BITS);
    let has = |c| scene.colors().contains(&c);
    prop_assert_eq!(obs.red_in_scene, has(Color::Red));
    prop_assert_eq!(obs.green_in_scene, has(Color::Green));
    prop_assert_eq!(obs.blue_in_scene, has(Color::Blue));
    prop_assert_eq!(obs.object_in_hand, scene.held().is_some());
    prop_assert_eq!(obs.action, expected_aspects(scene, marks.action));
    prop_assert_eq!(obs.attention, expected_aspects(scene, marks.attention));
    let at = positions(scene);
    let place = |o: Object| match o {
        Object::Table => None,
        Object::Block(b) => Some(at.get(&b).copied()),
    };
    let (pa, pt) = (place(marks.action), place(marks.attention));
    let vertical = match (pa, pt) {
        (Some(Some((sa, _))), Some(Some((st, _)))) => sa == st,
        (Some(None), Some(None)) => true, // both on the held block
        _ => false,
    };
    let horizontal = matches!((pa, pt), (Some(Some((_, ha))), Some(Some((_, ht)))) if ha == ht);
    prop_assert_eq!(obs.vertically_aligned, vertical);
    prop_assert_eq!(obs.horizontally_aligned, horizontal);
    Ok(())
}

/// Checks what one internal action did to the scene and the bindings.
fn check_transition(
    before: &Scene,
    marks: &Bindings,
    action: InternalAction,
    after: &Scene,
    next: &Bindings,
) -> Result<(), TestCaseError> {
    let a = Figure3Action::from_internal(action).unwrap();
    let sm = Figure3::default();
    if !sm.is_overt(action) {
        prop_assert_eq!(after, before, "perceptual {:?} changed the world", a);
        prop_assert_eq!(next.action, marks.action, "perceptual {:?} moved +", a);
        return Ok(());
    }
    prop_assert_eq!(next.attention, marks.attention, "overt {:?} moved *", a);
    match a {
        Figure3Action::Grasp => {
            let target = marks.action;
            let clear_block = match target {
                Object::Block(b) => before.stacks().iter().any(|s| s.last() == Some(&b)),
                Object::Table => false,
            };
            let can = before.held().is_none() && clear_block;
            if let (None, Some(b)) = (before.held(), after.held()) {
                // A grasp worked: the block was the marked one, and on top of its stack.
                prop_assert_eq!(Object::Block(b), target);
                prop_assert!(clear_block, "grasped a covered block {:?} in {}", b, before);
                let (i, h) = positions(before)[&b];
                prop_assert_eq!(h + 1, before.stacks()[i].len());
                prop_assert_eq!(next, marks, "markers stay bound to the grasped block");
            } else {
                prop_assert!(!can, "grasp at a clear block with an empty hand failed");
                prop_assert_eq!(after, before, "a failed grasp leaves the world");
            }
        }
        Figure3Action::Place => {
            if let (Some(h), None) = (before.held(), after.held()) {
                match marks.action {
                    Object::Table => {
                        prop_assert_eq!(
                            after.stacks().last(),
                            Some(&vec![h]),
                            "new stack at right"
                        );
                        prop_assert_eq!(after.stacks().len(), before.stacks().len() + 1);
                    }
                    Object::Block(t) => {
                        let (i, height) = positions(after)[&h];
                        prop_assert_eq!(height, positions(before)[&t].1 + 1);
                        prop_assert_eq!(after.stacks()[i][height - 1], t, "on the marked block");
                        prop_assert_eq!(after.stacks()[i].len(), height + 1, "on top");
                    }
                }
                prop_assert_eq!(next, marks);
            } else {
                prop_assert_eq!(after, before, "a failed place leaves the world");
            }
        }
        _ => prop_assert_eq!(after, before, "{:?} moves no block", a),
    }
    Ok(())
}

/// Structure of a scene independent of block ids: colors per stack, and the held color.
fn structure(scene: &Scene) -> (Vec<Vec<Color>>, Option<Color>) {
    (
        scene
            .stacks()
            .iter()
            .map(|s| s.iter().map(|&b| scene.color(b)).collect())
            .collect(),
        scene.held().map(|b| scene.color(b)),
    )
}

fn check_round_trip(scene: &Scene) -> Result<(), TestCaseError> {
    let text = scene.to_string();
    let parsed = parse_pile(&text)
        .map_err(|e| TestCaseError::fail(format!("{text:?} does not parse: {e}")))?;
    prop_assert_eq!(structure(&parsed), structure(scene), "{}", text);
    prop_assert_eq!(parsed.to_string(), text);
    Ok(())
}

proptest! {
    #![proptest_config(support::proptest_config(256, "proptest-regressions/invariants.txt"))]

    #[test]
    fn random_internal_actions_keep_the_blocks_world_invariants(
        source in source(),
        config in figure3_config(),
        actions in prop::collection::vec(0u8..14, 0..80),
    ) {
        let start = source.scene();
        let n_blocks = start.n_blocks();
        let colors = placed_colors(&start);
        check_scene(&start, n_blocks, &colors)?;
        let sm = Figure3::new(config);
        let task = BlocksTask::default();
        let mut env = Embodied::new(task, sm, start.clone());
        // Both markers start on the table, or (some or both) on the leftmost stack's top block.
        let top = start
            .stacks()
            .first()
            .and_then(|s| s.last())
            .map_or(Object::Table, |&b| Object::Block(b));
        let (action, attention) = match config.start {
            StartBindings::Table => (Object::Table, Object::Table),
            StartBindings::LeftmostTop => (top, top),
            StartBindings::AttentionLeftmostTop => (Object::Table, top),
            StartBindings::ActionLeftmostTop => (top, Object::Table),
        };
        prop_assert_eq!(*env.config(), Bindings { action, attention });
        let mut rng = Pcg64Mcg::seed_from_u64(0);
        for &index in &actions {
            let action = InternalAction(index);
            let before = env.state().clone();
            let marks = *env.config();
            let feedback = env.act(action, &mut rng);
            let after = env.state().clone();
            let next = *env.config();
            check_scene(&after, n_blocks, &colors)?;
            check_bound(&after, next.action, "action")?;
            check_bound(&after, next.attention, "attention")?;
            // Figure 3's own semantics under the default config (grasp/place do not depend on
            // the config; marker moves are checked by the conformance tests and figure3_bits).
            check_transition(&before, &marks, action, &after, &next)?;
            check_observation(&after, &next, env.observe())?;
            if sm.is_overt(action) {
                prop_assert_eq!(feedback.goal, after.holds_green());
                prop_assert_eq!(feedback.reward, task.reward(&after));
            } else {
                prop_assert!(!feedback.goal);
                prop_assert_eq!(feedback.reward, 0.0);
            }
            check_round_trip(&after)?;
        }
    }

    #[test]
    fn every_binding_decodes_back_to_its_observation(source in source()) {
        let scene = source.scene();
        let sm = Figure3::default();
        for marks in sm.configurations(&scene) {
            check_bound(&scene, marks.action, "action")?;
            check_bound(&scene, marks.attention, "attention")?;
            check_observation(&scene, &marks, sm.perceive(&scene, &marks))?;
        }
    }

    #[test]
    fn generated_piles_round_trip_through_pile_notation(
        generator in generator(),
        seed in any::<u64>(),
    ) {
        let scene = generator.generate(&mut Pcg64Mcg::seed_from_u64(seed));
        prop_assert_eq!(scene.held(), None);
        prop_assert_eq!(
            scene.colors().iter().filter(|&&c| c == Color::Green).count(),
            1,
            "every generator draws exactly one green"
        );
        prop_assert!(scene.n_blocks() <= generator.max_blocks());
        check_round_trip(&scene)?;
        // Reading order renumbers the blocks, so a parsed scene is equal to its own reprint.
        let parsed = parse_pile(&scene.to_string()).unwrap();
        prop_assert_eq!(parse_pile(&parsed.to_string()).unwrap(), parsed);
    }

    #[test]
    fn pile_strings_round_trip(text in pile_text()) {
        let scene = parse_pile(&text).unwrap();
        prop_assert_eq!(scene.to_string(), text.clone());
        prop_assert_eq!(parse_pile(&scene.to_string()).unwrap(), scene.clone());
        // Ids are in reading order: stack by stack, bottom to top, the held block last.
        let order: Vec<u16> = reading_order(&scene).map(|b| b.0).collect();
        let expected: Vec<u16> = (0..scene.n_blocks() as u16).collect();
        prop_assert_eq!(order, expected);
        // Extra spaces are not part of the structure.
        let spaced = format!("  {}  ", text.replace(' ', "   "));
        prop_assert_eq!(parse_pile(&spaced).unwrap(), scene);
    }
}
