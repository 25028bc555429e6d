//! Known-answer tests of pile notation (README, "Examples") beyond the round-trip properties in
//! `crates/perception/tests/invariants.rs`: the block ids a pile string gives (reading order:
//! stack by stack, bottom to top, the held block last), and that oversized piles are refused with
//! an error, not a panic.
use deictic_blocks::{parse_pile, BlockId, Color, PileParseError, Scene};

#[test]
fn block_ids_follow_reading_order() {
    // "rb gr hand:b": r0 b1 | g2 r3 | hand b4.
    let scene = parse_pile("rb gr hand:b").unwrap();
    assert_eq!(
        scene.stacks(),
        &[vec![BlockId(0), BlockId(1)], vec![BlockId(2), BlockId(3)]]
    );
    assert_eq!(scene.held(), Some(BlockId(4)));
    assert_eq!(
        scene.colors(),
        &[
            Color::Red,
            Color::Blue,
            Color::Green,
            Color::Red,
            Color::Blue
        ]
    );
    assert_eq!(scene.position(BlockId(3)), Some((1, 1)));
    assert_eq!(scene.position(BlockId(4)), None);
    // The same scene from color stacks, and from `FromStr`.
    let from_colors =
        Scene::from_color_stacks(&[vec![Color::Green, Color::Red], vec![Color::Blue]]).unwrap();
    assert_eq!(from_colors, "gr b".parse::<Scene>().unwrap());
}

#[test]
fn oversized_piles_are_refused_not_panicked() {
    // 65535 blocks is the most a scene can index.
    let most = "r".repeat(65535);
    assert_eq!(parse_pile(&most).unwrap().n_blocks(), 65535);
    assert_eq!(
        parse_pile(&"r".repeat(65536)),
        Err(PileParseError::TooManyBlocks(65536))
    );
    // A held block beyond the limit is refused the same way (this used to panic).
    assert_eq!(
        parse_pile(&format!("{most} hand:g")),
        Err(PileParseError::TooManyBlocks(65536))
    );
    assert_eq!(
        parse_pile(&format!("{} hand:g", "r".repeat(65534)))
            .unwrap()
            .held(),
        Some(BlockId(65534))
    );
}
