//! The propositional view: a sensory-motor system that sees the whole world state of the
//! consistency analysis ([`MarkedScene`]: pile, hand and action marker), with no markers to
//! move, over Figure 3's 8 overt actions. It is the "conventional representation" Section 2.3
//! contrasts deictic ones with ("the state space that could result if every object in the domain
//! were represented"), and the transparent case of Section 3 ("S_I = S_E"): no perceptual
//! aliasing. docs/model.md, section 3.8, defines the code.

use crate::figure3::{color_code, Figure3Action};
use crate::internal::{InternalAction, InternalState, SensoryMotor};
use crate::marked::MarkedScene;
use deictic_blocks::{BlockId, Color, Object, Scene};

/// Most blocks the 31-bit code holds: 9 colors (18 bits), 8 stack cuts, the held flag and the
/// action marker's slot (4 bits: the table or one of 9 blocks).
pub const MAX_BLOCKS: usize = 9;

const COLOR_BITS: u32 = 0;
const CUT_BITS: u32 = 2 * MAX_BLOCKS as u32;
const HELD_BIT: u32 = CUT_BITS + MAX_BLOCKS as u32 - 1;
const MARKER_BITS: u32 = HELD_BIT + 1;
/// Number of bits the code uses.
pub const BITS: u32 = MARKER_BITS + 4;
const _: () = assert!(BITS <= 32);

/// The code of a world state, or `None` if it has more than [`MAX_BLOCKS`] blocks.
///
/// Blocks are read in reading order (stack by stack left to right, each bottom to top, the held
/// block last: the order of [`Scene::canonical`]), block k being the k-th read:
///
/// | bits | content |
/// |---|---|
/// | 2k, 2k + 1 (k = 0…8) | color of block k (Figure 3's code: 1 red, 2 green, 3 blue), 0 if there is no block k |
/// | 18 + k − 1 (k = 1…8) | 1 iff block k is placed and starts a new stack (block k − 1 is in another stack) |
/// | 26 | the hand holds a block (then the last block read is the held one) |
/// | 27–30 | the action marker: 0 on the table, k + 1 on block k |
///
/// The code depends on the scene only up to renaming blocks (it reads positions, not ids), and it
/// is injective on world states up to that renaming: [`decode`] recovers the canonical state.
pub fn encode(state: &MarkedScene) -> Option<InternalState> {
    let scene = &state.scene;
    let n = scene.n_blocks();
    if n > MAX_BLOCKS {
        return None;
    }
    let mut code = 0u32;
    let mut k = 0usize;
    let mut slot_of_marker = 0u32;
    let mut read = |b: BlockId, starts_stack: bool, code: &mut u32| {
        *code |= color_code(Some(scene.color(b))) << (COLOR_BITS + 2 * k as u32);
        if starts_stack && k > 0 {
            *code |= 1 << (CUT_BITS + k as u32 - 1);
        }
        if state.action == Object::Block(b) {
            slot_of_marker = k as u32 + 1;
        }
        k += 1;
    };
    for stack in scene.stacks() {
        for (h, &b) in stack.iter().enumerate() {
            read(b, h == 0, &mut code);
        }
    }
    if let Some(h) = scene.held() {
        read(h, false, &mut code);
        code |= 1 << HELD_BIT;
    }
    Some(InternalState(code | slot_of_marker << MARKER_BITS))
}

/// The canonical world state (block ids in reading order) whose [`encode`] is `code`, or `None`
/// if no world state has this code.
pub fn decode(code: InternalState) -> Option<MarkedScene> {
    let c = code.0;
    let colors: Vec<Color> = (0..MAX_BLOCKS)
        .map(|k| c >> (COLOR_BITS + 2 * k as u32) & 3)
        .take_while(|&x| x != 0)
        .map(|x| match x {
            1 => Color::Red,
            2 => Color::Green,
            _ => Color::Blue,
        })
        .collect();
    let n = colors.len();
    let held = (c >> HELD_BIT & 1 == 1).then(|| n.checked_sub(1)).flatten();
    if c >> HELD_BIT & 1 == 1 && held.is_none() {
        return None;
    }
    let placed = held.unwrap_or(n);
    let mut stacks: Vec<Vec<BlockId>> = Vec::new();
    for k in 0..placed {
        if k == 0 || c >> (CUT_BITS + k as u32 - 1) & 1 == 1 {
            stacks.push(Vec::new());
        }
        stacks.last_mut()?.push(BlockId(k as u16));
    }
    let scene = Scene::new(colors, stacks, held.map(|h| BlockId(h as u16))).ok()?;
    let action = match c >> MARKER_BITS & 0xf {
        0 => Object::Table,
        slot => Object::Block(BlockId(slot as u16 - 1)),
    };
    let state = MarkedScene { scene, action };
    // Only codes that some state produces: this rejects stray bits (colors after a gap, cuts past
    // the placed blocks, a marker past the last block).
    (encode(&state) == Some(code)).then_some(state)
}

/// The propositional view of [`MarkedBlocks`](crate::marked::MarkedBlocks): `P(s, ·)` is
/// [`encode`], one configuration `()`, no perceptual actions, and `M` the identity on Figure 3's
/// 8 overt actions (docs/model.md section 3.8).
#[derive(Clone, Copy, Debug, Default)]
pub struct PropositionalView;

impl SensoryMotor<MarkedScene> for PropositionalView {
    type Config = ();
    type External = InternalAction;

    fn n_overt(&self) -> usize {
        8
    }

    fn n_perceptual(&self) -> usize {
        0
    }

    fn action_name(&self, action: InternalAction) -> &'static str {
        Figure3Action::from_internal(action)
            .filter(|a| (*a as usize) < 8)
            .map_or("unknown", Figure3Action::name)
    }

    fn initial_config(&self, _state: &MarkedScene) {}

    /// [`encode`].
    ///
    /// # Panics
    ///
    /// If the world state has more than [`MAX_BLOCKS`] blocks (the code would not be injective).
    fn perceive(&self, state: &MarkedScene, _config: &()) -> InternalState {
        encode(state).unwrap_or_else(|| {
            panic!(
                "the propositional view codes at most {MAX_BLOCKS} blocks, got {}",
                state.scene.n_blocks()
            )
        })
    }

    fn configure(&self, _state: &MarkedScene, _action: InternalAction, _config: &()) {}

    fn motor(&self, action: InternalAction, _config: &()) -> InternalAction {
        action
    }

    fn configurations(&self, _state: &MarkedScene) -> Vec<()> {
        vec![()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::consistency::analyze;
    use crate::figure3::Figure3Config;
    use crate::marked::MarkedBlocks;
    use deictic_blocks::Goal;
    use deictic_mdp::FiniteMdp;
    use std::collections::HashMap;

    #[test]
    fn the_code_of_a_small_state_worked_out_by_hand() {
        // "rg b" with the action marker on b: blocks r, g, b in reading order; b starts stack 1.
        let scene: Scene = "rg b".parse().unwrap();
        let s = MarkedScene::new(&scene, Object::Block(BlockId(2)));
        let code = 1 | 2 << 2 | 3 << 4 | 1 << (18 + 1) | 3 << 27;
        assert_eq!(encode(&s), Some(InternalState(code)));
        // The same with g held ("r b"): r, b, then the held g; b starts a stack, g does not.
        let mut held = scene.clone();
        assert!(held.grasp(Object::Block(BlockId(1))));
        let s = MarkedScene::new(&held, Object::Table);
        let code = 1 | 3 << 2 | 2 << 4 | 1 << (18) | 1 << 26;
        assert_eq!(encode(&s), Some(InternalState(code)));
        assert_eq!(decode(InternalState(code)), Some(s));
    }

    #[test]
    fn the_code_is_injective_on_every_state_of_four_and_five_blocks() {
        for n in [4, 5] {
            for goal in Goal::ALL {
                let mdp = MarkedBlocks::for_goal(n, Figure3Config::default(), goal, 5000.0);
                let mut seen: HashMap<InternalState, MarkedScene> = HashMap::new();
                for s in mdp.states() {
                    let code = encode(&s).expect("at most 9 blocks");
                    assert!(code.0 >> BITS == 0);
                    if let Some(other) = seen.insert(code, s.clone()) {
                        panic!("{other:?} and {s:?} share code {}", code.0);
                    }
                    assert_eq!(decode(code).as_ref(), Some(&s), "round trip");
                }
                assert_eq!(seen.len(), mdp.n_states());
            }
        }
    }

    #[test]
    fn too_many_blocks_are_refused_and_stray_codes_decode_to_nothing() {
        let nine: Scene = "rrrrg bbbb".parse().unwrap();
        assert!(encode(&MarkedScene::new(&nine, Object::Table)).is_some());
        let ten: Scene = "rrrrg bbbbb".parse().unwrap();
        assert_eq!(encode(&MarkedScene::new(&ten, Object::Table)), None);
        // A color after a gap, a cut past the last block, the marker past the last block.
        for bad in [1 << 2, 1 | 1 << 21, 1 | 5 << 27, 1 << 26] {
            assert_eq!(decode(InternalState(bad)), None, "{bad:#x}");
        }
    }

    #[test]
    fn every_internal_state_is_consistent_and_assumption_1_holds() {
        for goal in Goal::ALL {
            let mdp = MarkedBlocks::for_goal(4, Figure3Config::default(), goal, 5000.0);
            let a = analyze(&mdp, &PropositionalView, 0.9).unwrap();
            let non_terminal = mdp.states().iter().filter(|s| !mdp.is_terminal(s)).count();
            assert_eq!(
                a.internal.len(),
                non_terminal,
                "one internal state per world state"
            );
            assert_eq!(a.n_consistent_states(), a.internal.len());
            let (decisions, consistent) = a.n_decisions();
            assert_eq!(
                (decisions, consistent),
                (8 * non_terminal, 8 * non_terminal)
            );
            assert!(a.unrepresentable().is_empty());
        }
    }
}
