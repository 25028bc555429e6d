//! The world traits: `World` for simulation (sampled transitions, Section 2.1.1 of the paper) and
//! `FiniteMdp` for exact analysis (enumerated states and transition distributions).
//!
//! Rewards are a function of the state entered (the paper's `R: S_E -> R`, note 3). A goal state
//! ends the trial (terminated); a time limit is not the world's business, see [`crate::trial`].

use rand::Rng;
use std::fmt::Debug;
use std::hash::Hash;

/// A world that can be simulated: the paper's `(S_E, A_E, W, R)`.
///
/// Deterministic worlds ignore the generator in [`World::step`]; stochastic ones (the Section 6.1
/// variants) draw from it. Either way, the same state, action and generator state give the same result.
///
/// # Example
///
/// The chain of Figure 5a: seven steps right from s0 enter the goal, which pays 5000.
///
/// ```
/// use deictic_mdp::{Chain, ChainAction, World};
/// use rand::SeedableRng;
///
/// let chain = Chain::paper();
/// let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
/// let mut s = chain.reset(&mut rng);
/// for _ in 0..7 {
///     assert!(!chain.is_goal(&s));
///     s = chain.step(&s, ChainAction::Right, &mut rng);
/// }
/// assert!(chain.is_goal(&s));
/// assert_eq!(chain.reward(&s), 5000.0);
/// ```
pub trait World {
    /// A world state `s ∈ S_E`.
    type State: Clone + Eq + Hash + Debug;
    /// A physical action `a ∈ A_E`.
    type Action: Copy + Eq + Hash + Debug;

    /// Draws the start state of a new trial (a new problem instance).
    fn reset<R: Rng + ?Sized>(&self, rng: &mut R) -> Self::State;

    /// [`World::reset`] into `state`, the last trial's state: the same draws from `rng` and the
    /// same start state. Worlds whose states own heap memory override it to reuse that memory.
    fn reset_in_place<R: Rng + ?Sized>(&self, state: &mut Self::State, rng: &mut R) {
        *state = self.reset(rng);
    }

    /// The transition function `W(s, a)`: samples the next state.
    fn step<R: Rng + ?Sized>(
        &self,
        state: &Self::State,
        action: Self::Action,
        rng: &mut R,
    ) -> Self::State;

    /// `W(s, a)` applied in place; the same distribution as [`World::step`]. Worlds whose states
    /// own heap memory override it to avoid a copy per step.
    fn step_in_place<R: Rng + ?Sized>(
        &self,
        state: &mut Self::State,
        action: Self::Action,
        rng: &mut R,
    ) {
        *state = self.step(state, action, rng);
    }

    /// The reward `R(s)` received on entering `state`.
    fn reward(&self, state: &Self::State) -> f64;

    /// Whether `state` is a goal state: entering it ends the trial (terminated).
    fn is_goal(&self, state: &Self::State) -> bool;
}

/// A world whose states and transition distributions can be enumerated, for exact solving
/// (V*, Q*) and for the consistency analysis of Section 3.
pub trait FiniteMdp {
    /// A world state.
    type State: Clone + Eq + Hash + Debug;
    /// A physical action.
    type Action: Copy + Eq + Hash + Debug;

    /// Every state of the task, goal states included, in a fixed order.
    fn states(&self) -> Vec<Self::State>;

    /// The actions available in `state` (empty for goal states).
    fn actions(&self, state: &Self::State) -> Vec<Self::Action>;

    /// The distribution of `W(state, action)`: next states with probabilities that sum to 1.
    fn outcomes(&self, state: &Self::State, action: Self::Action) -> Vec<(Self::State, f64)>;

    /// The reward received on entering `state`.
    fn reward(&self, state: &Self::State) -> f64;

    /// Whether `state` ends the trial.
    fn is_terminal(&self, state: &Self::State) -> bool;
}
