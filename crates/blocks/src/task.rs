//! The paper's blocks task as a [`World`]: "rewards the agent whenever it picks up a green block"
//! (Section 5). Reward 5000 on entering a state where the hand holds green; new piles come from a
//! [`PileGenerator`].

use crate::generate::PileGenerator;
use crate::scene::{Object, Scene};
use deictic_mdp::World;
use rand::Rng;

/// A physical action `a ∈ A_E` of the blocks world.
///
/// Moving the action marker is an overt internal action (paper Section 2.3) but does not move any
/// block: the motor function maps it to [`PhysicalAction::NoOp`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PhysicalAction {
    /// Pick up the object (works on a clear block with an empty hand).
    Grasp(Object),
    /// Put the held block on the object (works on a clear object while holding).
    Place(Object),
    /// Leave the blocks as they are.
    NoOp,
}

/// The green-block task: a pile generator and the goal reward.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlocksTask {
    /// How new piles are drawn.
    pub generator: PileGenerator,
    /// Reward on entering a goal state (the paper's 5000).
    pub goal_reward: f64,
}

impl Default for BlocksTask {
    fn default() -> Self {
        Self {
            generator: PileGenerator::default(),
            goal_reward: 5000.0,
        }
    }
}

/// Applies a physical action in place; returns whether it changed anything it tried to.
/// A failed action leaves the scene unchanged.
#[inline]
pub fn apply(scene: &mut Scene, action: PhysicalAction) -> bool {
    match action {
        PhysicalAction::Grasp(o) => scene.grasp(o),
        PhysicalAction::Place(o) => scene.place(o),
        PhysicalAction::NoOp => true,
    }
}

impl World for BlocksTask {
    type State = Scene;
    type Action = PhysicalAction;

    fn reset<R: Rng + ?Sized>(&self, rng: &mut R) -> Scene {
        self.generator.generate(rng)
    }

    fn step<R: Rng + ?Sized>(&self, state: &Scene, action: PhysicalAction, _rng: &mut R) -> Scene {
        let mut next = state.clone();
        apply(&mut next, action);
        next
    }

    fn step_in_place<R: Rng + ?Sized>(
        &self,
        state: &mut Scene,
        action: PhysicalAction,
        _rng: &mut R,
    ) {
        apply(state, action);
    }

    #[inline]
    fn reward(&self, state: &Scene) -> f64 {
        if state.holds_green() {
            self.goal_reward
        } else {
            0.0
        }
    }

    #[inline]
    fn is_goal(&self, state: &Scene) -> bool {
        state.holds_green()
    }
}
