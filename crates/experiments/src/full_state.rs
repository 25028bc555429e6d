//! The full-state baseline's view of the blocks task (beyond the paper): an
//! [`Environment`] wrapper whose internal state identifies the world state and the marker
//! configuration exactly, so that Q-learning on it (`kind = "full-state-q"`) learns on the
//! fully observed, unaliased Markov problem. Comparing it with plain Q over the Figure 3 system
//! separates what perceptual aliasing costs from what a larger, ungeneralised state space costs.
//!
//! **What the state is.** The canonical form of (scene, bindings): the pile stack by stack
//! (bottom to top, by color: two scenes that differ only in the labels of the blocks are the same
//! world state for the task), the held block's color, and each marker's place as (stack, height),
//! "held" or "table". The wrapper interns each new canonical form into the next id (0, 1, 2, …),
//! in the order of first sight; the learner sees that id as its internal state. The ids live in a
//! [`FullStateIds`] owned by the run (one per run, so runs stay independent and the ids the same
//! for any thread count). The actions are the Figure 3 system's 8 overt and 6 perceptual ones,
//! unchanged: a perceptual action moves a marker and so changes the full state too.
//!
//! The learner still sees only [`Environment`]: it is handed ids, never a scene.

use crate::runner::{BlocksEnv, ClassLog};
use deictic_blocks::{Object, Scene};
use deictic_learners::table::StateHasher;
use deictic_perception::{Bindings, Environment, Feedback, InternalAction, InternalState};
use rand::Rng;
use std::cell::RefCell;
use std::collections::HashMap;
use std::hash::BuildHasherDefault;

/// An environment that can show the full state it is in (the runner's, not a learner's, view).
pub trait SeesWorld {
    /// The world state.
    fn scene(&self) -> &Scene;
    /// The marker bindings.
    fn bindings(&self) -> &Bindings;
}

impl SeesWorld for BlocksEnv {
    fn scene(&self) -> &Scene {
        self.state()
    }
    fn bindings(&self) -> &Bindings {
        self.config()
    }
}

impl SeesWorld for ClassLog<'_> {
    fn scene(&self) -> &Scene {
        self.inner().state()
    }
    fn bindings(&self) -> &Bindings {
        self.inner().config()
    }
}

/// Place code of a marker on the table.
const TABLE: u32 = u32::MAX;
/// Place code of a marker on the held block.
const HELD: u32 = u32::MAX - 1;
/// Separates stacks (and the parts of the key).
const END: u32 = u32::MAX - 2;

/// The canonical form of a full state: stacks by color (1 + color index, each stack closed by
/// `END`), then `END` and the held block's color (0 for none), then each marker's place:
/// `stack · 2¹⁶ + height`, `HELD` or `TABLE` (piles have at most 10 000 blocks, so stack and
/// height fit 16 bits each).
pub fn full_state_key(scene: &Scene, bindings: &Bindings) -> Vec<u32> {
    let mut key = Vec::with_capacity(scene.n_blocks() + scene.stacks().len() + 4);
    for stack in scene.stacks() {
        key.extend(stack.iter().map(|&b| 1 + scene.color(b) as u32));
        key.push(END);
    }
    key.push(END);
    key.push(scene.held().map_or(0, |h| 1 + scene.color(h) as u32));
    for marker in [bindings.action, bindings.attention] {
        key.push(match marker {
            Object::Table => TABLE,
            Object::Block(b) => match scene.position(b) {
                Some((stack, height)) => ((stack as u32) << 16) | height as u32,
                None => HELD,
            },
        });
    }
    key
}

/// The ids of the full states one run has seen, in order of first sight.
#[derive(Debug, Default)]
pub struct FullStateIds {
    ids: RefCell<HashMap<Vec<u32>, u32, BuildHasherDefault<StateHasher>>>,
}

impl FullStateIds {
    /// No state seen yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The id of a full state, a new one if it is new.
    pub fn id(&self, scene: &Scene, bindings: &Bindings) -> InternalState {
        let key = full_state_key(scene, bindings);
        let mut ids = self.ids.borrow_mut();
        let next = u32::try_from(ids.len()).expect("fewer than 2^32 full states");
        InternalState(*ids.entry(key).or_insert(next))
    }

    /// Distinct full states seen.
    pub fn len(&self) -> usize {
        self.ids.borrow().len()
    }

    /// Whether none has been seen.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// `env` seen in full: [`Environment::observe`] is the id of the full state; everything else is
/// `env`'s.
pub struct FullState<'a, E> {
    env: &'a mut E,
    ids: &'a FullStateIds,
}

impl<'a, E: Environment + SeesWorld> FullState<'a, E> {
    /// Wraps `env`, naming its states with `ids`.
    pub fn new(env: &'a mut E, ids: &'a FullStateIds) -> Self {
        Self { env, ids }
    }
}

impl<E: Environment + SeesWorld> Environment for FullState<'_, E> {
    type Snapshot = E::Snapshot;
    deictic_perception::delegate_environment!(env: n_overt, n_perceptual, snapshot, restore);
    fn observe(&self) -> InternalState {
        self.ids.id(self.env.scene(), self.env.bindings())
    }
    fn act<R: Rng + ?Sized>(&mut self, action: InternalAction, rng: &mut R) -> Feedback {
        self.env.act(action, rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use deictic_blocks::{BlockId, BlocksTask};
    use deictic_perception::{Embodied, Figure3, Figure3Action};
    use rand::SeedableRng;

    fn env(pile: &str) -> BlocksEnv {
        Embodied::new(
            BlocksTask::default(),
            Figure3::default(),
            pile.parse().unwrap(),
        )
    }

    #[test]
    fn the_key_is_the_pile_by_color_the_held_color_and_each_markers_place() {
        // "gr b": green (color 1) under red (0), blue (2) alone; markers as given.
        let scene: Scene = "gr b".parse().unwrap();
        let b = Bindings {
            action: Object::Block(BlockId(1)),
            attention: Object::Table,
        };
        let green = 1 + deictic_blocks::Color::Green as u32;
        let red = 1 + deictic_blocks::Color::Red as u32;
        let blue = 1 + deictic_blocks::Color::Blue as u32;
        assert_eq!(
            full_state_key(&scene, &b),
            [green, red, END, blue, END, END, 0, 1, TABLE],
            "the action marker on stack 0 height 1"
        );
    }

    #[test]
    fn ids_tell_apart_what_figure3_aliases_and_only_that() {
        // Both markers on the table in "r b" and in "b r" look the same through Figure 3 (colors
        // present, nothing marked), but are different full states.
        let (e1, e2) = (env("r b g"), env("b r g"));
        let ids = FullStateIds::new();
        let mut e1 = e1;
        let mut e2 = e2;
        let table = Bindings {
            action: Object::Table,
            attention: Object::Table,
        };
        e1.restore(&table);
        e2.restore(&table);
        assert_eq!(e1.observe(), e2.observe(), "aliased through Figure 3");
        let (i1, i2) = (
            FullState::new(&mut e1, &ids).observe(),
            FullState::new(&mut e2, &ids).observe(),
        );
        assert_ne!(i1, i2, "told apart in full");
        assert_eq!((i1, i2), (InternalState(0), InternalState(1)));
        assert_eq!(FullState::new(&mut e1, &ids).observe(), i1, "an id is kept");
        assert_eq!(ids.len(), 2);
    }

    #[test]
    fn a_perceptual_action_changes_the_full_state_and_acting_passes_through() {
        // Both markers start on red, the leftmost stack's top block.
        let mut e = env("r g");
        let ids = FullStateIds::new();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let mut full = FullState::new(&mut e, &ids);
        let start = full.observe();
        let moved = full.act(Figure3Action::ActionToGreen.internal(), &mut rng);
        assert_eq!((moved.reward, moved.goal), (0.0, false));
        let after = full.observe();
        assert_ne!(start, after);
        let grasp = full.act(Figure3Action::Grasp.internal(), &mut rng);
        assert!(grasp.goal);
        assert_eq!((full.n_overt(), full.n_perceptual()), (8, 6));
        assert_eq!(ids.len(), 2, "observe interns; act does not");
    }
}
