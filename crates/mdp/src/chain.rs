//! The chain task of the paper's Figure 5a (Section 3): states s0…s6 and the goal g, overt actions
//! a_l and a_r. a_r moves s_k to s_{k+1} (s6 to g); a_l moves s_k to s_{k−1} and leaves s0 at s0.
//! Entering g gives 5000 and ends the trial; every other state gives 0.
//!
//! The aliased perception of Figure 5b lives in `deictic-perception`, not here.

use crate::world::{FiniteMdp, World};
use rand::Rng;

/// A state of the chain: `ChainState(k)` is s_k for `k < length`, and `ChainState(length)` is g.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ChainState(pub u8);

/// An overt action on the chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ChainAction {
    /// a_l: one step toward s0 (s0 stays at s0).
    Left,
    /// a_r: one step toward the goal.
    Right,
    /// Leave the world as it is: not an action of the task (`A_E` is {a_l, a_r}: [`ChainAction::ALL`]
    /// and `FiniteMdp::actions` list only those two), but what a perceptual action of a chain
    /// perception maps to (the "look" of `deictic_perception::RevealingChain`), since a perceptual
    /// action must leave the world unchanged.
    Stay,
}

impl ChainAction {
    /// Both actions, in the order a_l, a_r.
    pub const ALL: [ChainAction; 2] = [ChainAction::Left, ChainAction::Right];
}

/// The chain task. The paper's is `Chain::paper()`: 7 non-goal states, reward 5000.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chain {
    length: u8,
    goal_reward: f64,
    start: u8,
}

impl Chain {
    /// The chain of Figure 5a: s0…s6, g; reward 5000; trials start in s0.
    pub fn paper() -> Self {
        Self {
            length: 7,
            goal_reward: 5000.0,
            start: 0,
        }
    }

    /// A chain of `length` non-goal states (at least 1) with the given goal reward; trials start in s0.
    ///
    /// # Panics
    /// If `length` is 0 or `goal_reward` is not finite (NaN or infinite: no value would be).
    pub fn new(length: u8, goal_reward: f64) -> Self {
        assert!(length >= 1, "a chain needs at least one non-goal state");
        assert!(
            goal_reward.is_finite(),
            "the goal reward must be finite, got {goal_reward}"
        );
        Self {
            length,
            goal_reward,
            start: 0,
        }
    }

    /// Number of non-goal states.
    pub fn length(&self) -> u8 {
        self.length
    }

    /// The goal state g.
    pub fn goal(&self) -> ChainState {
        ChainState(self.length)
    }

    /// The deterministic transition: a_r from s_k to s_{k+1} (from the last state to g), a_l from
    /// s_k to s_{k−1} (s0 stays); [`ChainAction::Stay`], and every action in g, leave the state.
    ///
    /// # Panics
    /// If `state` is not a state of this chain: `state.0` above [`Chain::length`] (the goal's).
    pub fn next(&self, state: ChainState, action: ChainAction) -> ChainState {
        assert!(
            state.0 <= self.length,
            "{state:?} is not a state of a chain of length {} (its states are ChainState(0) to ChainState({}), the goal)",
            self.length,
            self.length
        );
        if state == self.goal() {
            return state;
        }
        match action {
            ChainAction::Left => ChainState(state.0.saturating_sub(1)),
            ChainAction::Right => ChainState(state.0 + 1),
            ChainAction::Stay => state,
        }
    }
}

impl World for Chain {
    type State = ChainState;
    type Action = ChainAction;

    fn reset<R: Rng + ?Sized>(&self, _rng: &mut R) -> ChainState {
        ChainState(self.start)
    }

    fn step<R: Rng + ?Sized>(
        &self,
        state: &ChainState,
        action: ChainAction,
        _rng: &mut R,
    ) -> ChainState {
        self.next(*state, action)
    }

    fn reward(&self, state: &ChainState) -> f64 {
        if *state == self.goal() {
            self.goal_reward
        } else {
            0.0
        }
    }

    fn is_goal(&self, state: &ChainState) -> bool {
        *state == self.goal()
    }
}

impl FiniteMdp for Chain {
    type State = ChainState;
    type Action = ChainAction;

    fn states(&self) -> Vec<ChainState> {
        (0..=self.length).map(ChainState).collect()
    }

    fn actions(&self, state: &ChainState) -> Vec<ChainAction> {
        if *state == self.goal() {
            Vec::new()
        } else {
            ChainAction::ALL.to_vec()
        }
    }

    fn outcomes(&self, state: &ChainState, action: ChainAction) -> Vec<(ChainState, f64)> {
        vec![(self.next(*state, action), 1.0)]
    }

    fn reward(&self, state: &ChainState) -> f64 {
        World::reward(self, state)
    }

    fn is_terminal(&self, state: &ChainState) -> bool {
        *state == self.goal()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::{solve_bfs, value_iteration};

    /// Known answer of the paper's Section 3 (Figure 6a): V*(s) = 5000·0.8^(d(s)−1).
    const V_STAR: [f64; 7] = [1310.72, 1638.4, 2048.0, 2560.0, 3200.0, 4000.0, 5000.0];

    #[test]
    fn a_chain_with_a_goal_reward_that_is_not_finite_is_refused() {
        for reward in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let made = std::panic::catch_unwind(|| Chain::new(7, reward));
            assert!(made.is_err(), "goal reward {reward}");
        }
        assert_eq!(
            Chain::new(7, -1.0).goal_reward,
            -1.0,
            "finite rewards of any sign"
        );
    }

    #[test]
    fn v_star_of_the_chain_is_the_papers() {
        let chain = Chain::paper();
        let bfs = solve_bfs(&chain, 0.8).unwrap();
        let vi = value_iteration(&chain, 0.8, 1e-9, 10_000).unwrap();
        for (k, &v) in V_STAR.iter().enumerate() {
            let s = ChainState(k as u8);
            assert!((bfs.value(&s).unwrap() - v).abs() < 1e-9, "bfs V*(s{k})");
            assert!((vi.value(&s).unwrap() - v).abs() < 1e-6, "vi V*(s{k})");
            assert_eq!(bfs.distance(&s), Some(Some(7 - k as u32)));
        }
        assert_eq!(bfs.value(&chain.goal()), Some(0.0));
    }

    #[test]
    fn q_star_at_the_aliased_states() {
        let chain = Chain::paper();
        let sol = solve_bfs(&chain, 0.8).unwrap();
        let q = |k: u8, a| sol.action_value(&ChainState(k), a).unwrap();
        assert!((q(2, ChainAction::Right) - 2048.0).abs() < 1e-9);
        assert!((q(5, ChainAction::Right) - 4000.0).abs() < 1e-9);
        assert!((q(2, ChainAction::Left) - 0.8 * 1638.4).abs() < 1e-9);
        assert!((q(5, ChainAction::Left) - 0.8 * 3200.0).abs() < 1e-9);
        // a_l at s0 stays at s0.
        assert!((q(0, ChainAction::Left) - 0.8 * 1310.72).abs() < 1e-9);
        assert_eq!(
            sol.optimal_actions(&ChainState(3), 1e-9),
            vec![ChainAction::Right]
        );
    }

    #[test]
    fn bad_gamma_is_refused() {
        assert_eq!(
            solve_bfs(&Chain::paper(), 1.0).unwrap_err(),
            SolveError::Gamma(1.0)
        );
        assert!(value_iteration(&Chain::paper(), -0.1, 1e-9, 10).is_err());
    }

    #[test]
    fn stay_leaves_every_state_and_is_not_an_action_of_the_task() {
        let chain = Chain::new(12, 5000.0);
        for k in 0..=12 {
            assert_eq!(chain.next(ChainState(k), ChainAction::Stay), ChainState(k));
        }
        assert_eq!(
            chain.actions(&ChainState(3)),
            [ChainAction::Left, ChainAction::Right]
        );
    }

    #[test]
    #[should_panic(expected = "ChainState(255) is not a state of a chain of length 7")]
    fn a_state_past_the_goal_panics() {
        Chain::paper().next(ChainState(255), ChainAction::Right);
    }

    #[test]
    #[should_panic(expected = "ChainState(100) is not a state of a chain of length 3")]
    fn a_state_past_a_short_chain_panics() {
        Chain::new(3, 1.0).next(ChainState(100), ChainAction::Left);
    }

    #[test]
    fn every_state_of_the_chain_steps_inside_it() {
        let chain = Chain::new(3, 1.0);
        let right: Vec<u8> = (0..=3)
            .map(|k| chain.next(ChainState(k), ChainAction::Right).0)
            .collect();
        let left: Vec<u8> = (0..=3)
            .map(|k| chain.next(ChainState(k), ChainAction::Left).0)
            .collect();
        assert_eq!(right, [1, 2, 3, 3]);
        assert_eq!(left, [0, 0, 1, 3]);
        let long = Chain::new(255, 1.0);
        assert_eq!(long.next(ChainState(254), ChainAction::Right), long.goal());
        assert_eq!(long.next(long.goal(), ChainAction::Right), long.goal());
    }

    /// A nonzero reward on a non-goal state is refused as not problem solving (not only a goal
    /// reward that differs from another goal's).
    #[test]
    fn a_reward_outside_the_goal_is_not_problem_solving() {
        struct Paying(Chain);
        impl FiniteMdp for Paying {
            type State = ChainState;
            type Action = ChainAction;
            fn states(&self) -> Vec<ChainState> {
                self.0.states()
            }
            fn actions(&self, state: &ChainState) -> Vec<ChainAction> {
                self.0.actions(state)
            }
            fn outcomes(&self, state: &ChainState, action: ChainAction) -> Vec<(ChainState, f64)> {
                self.0.outcomes(state, action)
            }
            fn reward(&self, state: &ChainState) -> f64 {
                if *state == ChainState(3) {
                    1.0
                } else {
                    FiniteMdp::reward(&self.0, state)
                }
            }
            fn is_terminal(&self, state: &ChainState) -> bool {
                self.0.is_terminal(state)
            }
        }
        assert_eq!(
            solve_bfs(&Paying(Chain::paper()), 0.8).unwrap_err(),
            SolveError::NotProblemSolving {
                state: "ChainState(3)".into(),
                reward: 1.0
            }
        );
    }

    use crate::solve::SolveError;
}
