//! Shared set-up of the deictic-learners integration tests: a tiny scripted environment whose
//! views and rewards are known exactly, its states and actions, and a lion that follows its
//! policies (p = p' = 1) with a one-action perceptual cycle.

#![allow(dead_code)] // each test binary uses part of this module

use deictic_learners::{LionParams, OracleMode, TrialLimits};
use deictic_perception::{Environment, Feedback, InternalAction, InternalState};
use rand::Rng;

/// Two world states before the goal, each seen as view 10 or 11 (the one perceptual action
/// toggles them) or as view 12, which no perceptual action reaches but which the environment
/// offers to an oracle (its views in order: 10, 11, 12). The one overt action moves world 0 to 1
/// and 1 to the goal (reward 100). Records the view the configuration had at each overt action.
pub struct Script {
    pub world: u32,
    pub view: u32,
    pub overt_views: Vec<u32>,
}

impl Script {
    /// World 0, view 10.
    pub fn new() -> Self {
        Self::at(0)
    }

    /// World `world`, view 10.
    pub fn at(world: u32) -> Self {
        Self {
            world,
            view: 10,
            overt_views: Vec::new(),
        }
    }
}

impl Environment for Script {
    type Snapshot = u32;
    fn n_overt(&self) -> usize {
        1
    }
    fn n_perceptual(&self) -> usize {
        1
    }
    fn observe(&self) -> InternalState {
        s(self.world, self.view)
    }
    fn act<R: Rng + ?Sized>(&mut self, action: InternalAction, _rng: &mut R) -> Feedback {
        if action == LOOK {
            self.view = if self.view == 10 { 11 } else { 10 };
            return Feedback {
                reward: 0.0,
                goal: false,
            };
        }
        self.overt_views.push(self.view);
        self.world += 1;
        self.view = 10;
        Feedback {
            reward: if self.world == 2 { 100.0 } else { 0.0 },
            goal: self.world == 2,
        }
    }
    fn snapshot(&self) -> u32 {
        self.view
    }
    fn restore(&mut self, v: &u32) {
        self.view = *v;
    }
    fn consistent_view(
        &self,
        is_consistent: &dyn Fn(InternalState) -> bool,
    ) -> Option<(InternalState, u32)> {
        [10, 11, 12]
            .into_iter()
            .map(|v| (s(self.world, v), v))
            .find(|&(st, _)| is_consistent(st))
    }
}

/// Limits that never cut a trial on the script short.
pub const LIMITS: TrialLimits = TrialLimits {
    n_quit: 30,
    max_actions: 1000,
};
/// The script's overt action.
pub const OVERT: InternalAction = InternalAction(0);
/// The script's perceptual action.
pub const LOOK: InternalAction = InternalAction(1);

/// The internal state of `view` in world state `world`.
pub fn s(world: u32, view: u32) -> InternalState {
    InternalState(world * 100 + view)
}

/// p = p' = 1 and a perceptual cycle of one action, so that S_t = {view 10, view 11} in each world
/// state; α = 0.5, α' = 0.1, γ = 0.5; `oracle` as given.
pub fn greedy_lion(oracle: OracleMode) -> LionParams {
    LionParams {
        alpha: 0.5,
        alpha_prime: 0.1,
        gamma: 0.5,
        p: 1.0,
        p_prime: 1.0,
        cycle_length: 1,
        oracle,
        ..LionParams::default()
    }
}

/// `cases` proptest cases drawn from one fixed seed, and no failure file: the same cases on every
/// run and machine (as in the deictic-experiments tests' `support::deterministic`).
pub fn deterministic(cases: u32) -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        cases,
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x00de_1c71c),
        failure_persistence: None,
        ..proptest::test_runner::Config::default()
    }
}
