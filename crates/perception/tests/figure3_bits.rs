//! Known-answer tests of the Figure 3 input vector (docs/model.md section 3.1): on hand-built
//! scenes with hand-set marker bindings, every field of `Observation` (both markers'
//! `MarkerAspects` included) and the packed 20-bit value, worked out by hand from the bit layout:
//!
//! ```text
//! bit  0 red in scene       bit  4-5  action color (0 none, 1 red, 2 green, 3 blue)
//! bit  1 green in scene     bit  6    action shape (1 block, 0 table)
//! bit  2 blue in scene      bit  7-8  action blocks above (0..3, saturating)
//! bit  3 object in hand     bit  9    action on table      bit 10  action held
//! bits 11-17 the attention marker, laid out as bits 4-10
//! bit 18 vertically aligned (same stack)    bit 19 horizontally aligned (same height)
//! ```
//!
//! Block ids follow reading order: stack by stack, bottom to top, the held block last.
//! Also here: a to-color action for an absent color fails and keeps the binding.

use deictic_blocks::{BlockId, BlocksTask, Color, Object, Scene};
use deictic_perception::{
    Bindings, Embodied, Environment, Figure3, Figure3Action, Figure3Config, InternalState,
    MarkerAspects, Observation, SensoryMotor, StartBindings,
};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

fn block(i: u16) -> Object {
    Object::Block(BlockId(i))
}

fn bindings(action: Object, attention: Object) -> Bindings {
    Bindings { action, attention }
}

/// The aspects of a marker on the table: color none, shape table, nothing else.
const TABLE: MarkerAspects = MarkerAspects {
    color: None,
    is_block: false,
    blocks_above: 0,
    on_table: false,
    held: false,
};

/// A pile with all three colors, nothing in the hand, both markers on the table: the cases
/// below write out only the fields where they differ from it.
const THREE_COLORS: Observation = Observation {
    red_in_scene: true,
    green_in_scene: true,
    blue_in_scene: true,
    object_in_hand: false,
    action: TABLE,
    attention: TABLE,
    vertically_aligned: false,
    horizontally_aligned: false,
};

fn on_block(color: Color, blocks_above: u8, on_table: bool, held: bool) -> MarkerAspects {
    MarkerAspects {
        color: Some(color),
        is_block: true,
        blocks_above,
        on_table,
        held,
    }
}

fn assert_aspects(pile: &str, marker: &str, got: &MarkerAspects, want: &MarkerAspects) {
    assert_eq!(got.color, want.color, "{pile}: {marker} color");
    assert_eq!(got.is_block, want.is_block, "{pile}: {marker} shape");
    assert_eq!(
        got.blocks_above, want.blocks_above,
        "{pile}: {marker} blocks_above"
    );
    assert_eq!(got.on_table, want.on_table, "{pile}: {marker} on_table");
    assert_eq!(got.held, want.held, "{pile}: {marker} held");
}

/// Checks every field of the observation, the packed bits, and that the bits reach the agent
/// unchanged through `perceive`, `Embodied::observe` and `Observation::decode`.
fn assert_observation(pile: &str, marks: Bindings, want: Observation, want_bits: u32) {
    let scene: Scene = pile.parse().unwrap();
    let got = Figure3::observe(&scene, &marks);
    assert_eq!(got.red_in_scene, want.red_in_scene, "{pile}: red_in_scene");
    assert_eq!(
        got.green_in_scene, want.green_in_scene,
        "{pile}: green_in_scene"
    );
    assert_eq!(
        got.blue_in_scene, want.blue_in_scene,
        "{pile}: blue_in_scene"
    );
    assert_eq!(
        got.object_in_hand, want.object_in_hand,
        "{pile}: object_in_hand"
    );
    assert_aspects(pile, "action marker", &got.action, &want.action);
    assert_aspects(pile, "attention marker", &got.attention, &want.attention);
    assert_eq!(
        got.vertically_aligned, want.vertically_aligned,
        "{pile}: vertically_aligned"
    );
    assert_eq!(
        got.horizontally_aligned, want.horizontally_aligned,
        "{pile}: horizontally_aligned"
    );
    assert_eq!(got, want, "{pile}");

    assert!(want_bits < 1 << Observation::BITS, "{pile}: 20 bits only");
    assert_eq!(
        got.encode(),
        InternalState(want_bits),
        "{pile}: packed bits {:020b} vs expected {want_bits:020b}",
        got.encode().0
    );
    assert_eq!(
        Observation::decode(InternalState(want_bits)),
        want,
        "{pile}"
    );
    let sm = Figure3::default();
    assert_eq!(
        sm.perceive(&scene, &marks),
        InternalState(want_bits),
        "{pile}"
    );
    let mut env = Embodied::new(BlocksTask::default(), sm, scene);
    env.restore(&marks);
    assert_eq!(env.observe(), InternalState(want_bits), "{pile}");
}

#[test]
fn a_marker_on_the_held_block() {
    // "rb gr hand:b": r0 b1 | g2 r3 | hand b4. Action marker on the held blue block, attention
    // on green (on the table, red on it).
    let want = Observation {
        object_in_hand: true,
        action: on_block(Color::Blue, 0, false, true),
        attention: on_block(Color::Green, 1, true, false),
        ..THREE_COLORS
    };
    // peripheral 1+2+4+8 = 15; action blue 3<<4 = 48, block 64, held 1024 -> 1136;
    // attention green 2<<11 = 4096, block 8192, 1 above 1<<14 = 16384, on table 65536 -> 94208.
    assert_observation("rb gr hand:b", bindings(block(4), block(2)), want, 95359);
}

#[test]
fn both_markers_on_the_held_block_are_vertically_but_not_horizontally_aligned() {
    let want = Observation {
        object_in_hand: true,
        action: on_block(Color::Blue, 0, false, true),
        attention: on_block(Color::Blue, 0, false, true),
        vertically_aligned: true,
        ..THREE_COLORS
    };
    // 15 + 1136 + attention (blue 3<<11 = 6144, block 8192, held 1<<17 = 131072 -> 145408)
    // + vertical 1<<18 = 262144.
    assert_observation("rb gr hand:b", bindings(block(4), block(4)), want, 408703);
}

#[test]
fn a_marker_on_the_table() {
    // "gr b": g0 r1 | b2. Action marker on the table, attention on the lone blue block.
    let want = Observation {
        attention: on_block(Color::Blue, 0, true, false),
        ..THREE_COLORS
    };
    // peripheral 7; action 0; attention blue 6144 + block 8192 + on table 65536 = 79872.
    assert_observation("gr b", bindings(Object::Table, block(2)), want, 79879);
    let scene: Scene = "gr b".parse().unwrap();
    assert_eq!(
        Figure3::observe(&scene, &bindings(Object::Table, block(2))).bit_string(),
        "1110 0000000 1110010 00"
    );
}

#[test]
fn both_markers_on_the_table_at_the_start_of_a_trial() {
    // Both on the table: only the peripheral bits; the table is in no stack, so no alignment.
    let want = Observation {
        blue_in_scene: false,
        ..THREE_COLORS
    };
    assert_observation("gr r", Bindings::default(), want, 3);
    let scene: Scene = "gr r".parse().unwrap();
    let table = Figure3::new(Figure3Config {
        start: StartBindings::Table,
        ..Figure3Config::default()
    });
    assert_eq!(table.initial_config(&scene), Bindings::default());
    // The default start: both markers on the leftmost stack's top block (r1 of "gr").
    assert_eq!(
        Figure3::default().initial_config(&scene),
        Bindings {
            action: Object::Block(BlockId(1)),
            attention: Object::Block(BlockId(1)),
        }
    );
}

#[test]
fn both_markers_in_one_stack_are_vertically_aligned() {
    // "bgr r": b0 g1 r2 | r3. Action on the top red (height 2), attention on the bottom blue.
    let want = Observation {
        action: on_block(Color::Red, 0, false, false),
        attention: on_block(Color::Blue, 2, true, false),
        vertically_aligned: true,
        ..THREE_COLORS
    };
    // 7; action red 16 + block 64 = 80; attention blue 6144 + block 8192 + 2 above 2<<14 = 32768
    // + on table 65536 = 112640; vertical 262144.
    assert_observation("bgr r", bindings(block(2), block(0)), want, 374871);
}

#[test]
fn same_height_in_different_stacks_is_horizontally_aligned() {
    // "rg bb r": r0 g1 | b2 b3 | r4. Both markers at height 1: green atop stack 0, blue atop 1.
    let want = Observation {
        action: on_block(Color::Green, 0, false, false),
        attention: on_block(Color::Blue, 0, false, false),
        horizontally_aligned: true,
        ..THREE_COLORS
    };
    // 7; action green 2<<4 = 32 + block 64 = 96; attention blue 6144 + block 8192 = 14336;
    // horizontal 1<<19 = 524288.
    assert_observation("rg bb r", bindings(block(1), block(3)), want, 538727);

    // Height 0 in stacks 0 and 2: both on the table, and aligned.
    let want = Observation {
        action: on_block(Color::Red, 1, true, false),
        attention: on_block(Color::Red, 0, true, false),
        ..want
    };
    // action red 16 + block 64 + 1 above 1<<7 = 128 + on table 512 = 720;
    // attention red 2048 + block 8192 + on table 65536 = 75776; 7 + 720 + 75776 + 524288.
    assert_observation("rg bb r", bindings(block(0), block(4)), want, 600791);
}

#[test]
fn both_markers_on_one_block_are_aligned_both_ways() {
    let want = Observation {
        red_in_scene: false,
        blue_in_scene: false,
        action: on_block(Color::Green, 0, true, false),
        attention: on_block(Color::Green, 0, true, false),
        vertically_aligned: true,
        horizontally_aligned: true,
        ..THREE_COLORS
    };
    // green 2; action 32 + 64 + 512 = 608; attention 4096 + 8192 + 65536 = 77824;
    // 262144 + 524288.
    assert_observation("g", bindings(block(0), block(0)), want, 864866);
}

#[test]
fn blocks_above_saturate_at_three() {
    // "grbrb": g0 r1 b2 r3 b4, one stack. Green has 4 blocks on it: the field says 3.
    let want = Observation {
        action: on_block(Color::Green, 3, true, false),
        attention: on_block(Color::Blue, 0, false, false),
        vertically_aligned: true,
        ..THREE_COLORS
    };
    // 7; action green 32 + block 64 + 3 above (3<<7 = 384) + on table 512 = 992;
    // attention blue 6144 + block 8192 = 14336; vertical 262144.
    assert_observation("grbrb", bindings(block(0), block(4)), want, 277479);

    // Exactly 3 above (the red at height 1) reads the same as 4.
    let want = Observation {
        attention: on_block(Color::Red, 3, false, false),
        ..want
    };
    // attention red 2048 + block 8192 + 3 above (3<<14 = 49152) = 59392.
    assert_observation("grbrb", bindings(block(0), block(1)), want, 322535);

    // Six on green still reads 3.
    let scene: Scene = "grrrrrr".parse().unwrap();
    assert_eq!(scene.blocks_above(BlockId(0)), 6);
    assert_eq!(
        Figure3::aspects(&scene, block(0)),
        on_block(Color::Green, 3, true, false)
    );
}

#[test]
fn an_absent_color_has_its_peripheral_bit_off_and_to_color_fails_keeping_the_binding() {
    // "gr r": g0 r1 | r2; no blue anywhere.
    let marks = bindings(block(1), block(2));
    let want = Observation {
        blue_in_scene: false,
        action: on_block(Color::Red, 0, false, false),
        attention: on_block(Color::Red, 0, true, false),
        ..THREE_COLORS
    };
    // 1 + 2; action red 16 + block 64 = 80; attention red 2048 + block 8192 + on table 65536.
    assert_observation("gr r", marks, want, 75859);

    let scene: Scene = "gr r".parse().unwrap();
    let sm = Figure3::default();
    for a in [Figure3Action::ActionToBlue, Figure3Action::AttentionToBlue] {
        assert_eq!(sm.configure(&scene, a.internal(), &marks), marks, "{a:?}");
    }
    // Through the embodied task: neither the world, the bindings nor the view change, and the
    // overt one still counts as a (rewardless) step.
    let mut env = Embodied::new(BlocksTask::default(), sm, scene.clone());
    env.restore(&marks);
    let mut rng = Pcg64Mcg::seed_from_u64(0);
    for a in [Figure3Action::ActionToBlue, Figure3Action::AttentionToBlue] {
        let feedback = env.act(a.internal(), &mut rng);
        assert_eq!(feedback.reward, 0.0);
        assert!(!feedback.goal);
        assert_eq!(*env.state(), scene);
        assert_eq!(*env.config(), marks);
        assert_eq!(env.observe(), InternalState(75859));
    }
    // A color that is present does move the marker: to-green binds g0.
    env.act(Figure3Action::ActionToGreen.internal(), &mut rng);
    assert_eq!(env.config().action, block(0));
}

#[test]
fn a_held_block_counts_as_in_the_scene_but_is_found_only_if_configured() {
    // "gr hand:b": g0 r1, hand b2. Blue is only in the hand.
    let scene: Scene = "gr hand:b".parse().unwrap();
    let obs = Figure3::observe(&scene, &Bindings::default());
    assert!(obs.blue_in_scene && obs.object_in_hand);
    // 1 + 2 + 4 + 8, markers on the table.
    assert_eq!(obs.encode(), InternalState(15));

    let marks = Bindings::default();
    let to_blue = Figure3Action::ActionToBlue.internal();
    assert_eq!(
        Figure3::default().configure(&scene, to_blue, &marks),
        marks,
        "by default the held block cannot be found"
    );
    let findable = Figure3::new(Figure3Config {
        held_block_findable: true,
        ..Figure3Config::default()
    });
    assert_eq!(
        findable.configure(&scene, to_blue, &marks).action,
        block(2),
        "held_block_findable: to-blue finds the held block"
    );
}
