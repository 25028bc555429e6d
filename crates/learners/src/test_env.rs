//! Fixtures for the learners' known-answer tests: [`Scripted`] shows a fixed sequence of internal
//! states, one per action whatever the action, and enters the goal (with a given reward) on the
//! action after the last one; [`Looking`] does the same with two views of each world and a
//! perceptual action between them; [`close`] and [`limits`] are the tests' comparison and limits.

use crate::report::TrialLimits;
use deictic_perception::{Environment, Feedback, InternalAction, InternalState};
use rand::Rng;

/// The internal state shown once the goal is entered.
pub(crate) const AFTER_GOAL: InternalState = InternalState(999);

/// Whether two values are equal up to rounding (1e-12), for the known answers.
pub(crate) fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

/// Limits of `n` overt actions and `n` actions in all.
pub(crate) fn limits(n: u32) -> TrialLimits {
    TrialLimits {
        n_quit: n,
        max_actions: n,
    }
}

/// An overt action of a script of `len` states: from position `*at` to the next, entering the
/// goal (which pays `reward`; every other move pays 0) on the move past the last state. The
/// overt move of both [`Scripted`] and [`Looking`].
fn step_along(at: &mut usize, len: usize, reward: f64) -> Feedback {
    *at += 1;
    let goal = *at == len;
    Feedback {
        reward: if goal { reward } else { 0.0 },
        goal,
    }
}

/// States `script[0]`, `script[1]`, …, then the goal.
pub(crate) struct Scripted {
    script: Vec<InternalState>,
    at: usize,
    reward: f64,
    n_actions: usize,
}

impl Scripted {
    /// One overt action; the goal pays `reward`.
    pub(crate) fn new(script: &[InternalState], reward: f64) -> Self {
        Self::with_actions(script, reward, 1)
    }

    /// `n_actions` overt actions, all moving along the script.
    pub(crate) fn with_actions(script: &[InternalState], reward: f64, n_actions: usize) -> Self {
        Self {
            script: script.to_vec(),
            at: 0,
            reward,
            n_actions,
        }
    }
}

impl Environment for Scripted {
    type Snapshot = usize;
    fn n_overt(&self) -> usize {
        self.n_actions
    }
    fn n_perceptual(&self) -> usize {
        0
    }
    fn observe(&self) -> InternalState {
        self.script.get(self.at).copied().unwrap_or(AFTER_GOAL)
    }
    fn act<R: Rng + ?Sized>(&mut self, _: InternalAction, _: &mut R) -> Feedback {
        step_along(&mut self.at, self.script.len(), self.reward)
    }
    fn snapshot(&self) -> usize {
        self.at
    }
    fn restore(&mut self, s: &usize) {
        self.at = *s;
    }
}

/// Worlds `script[0]`, `script[1]`, …, then the goal (with a given reward), each seen as view 10 or
/// view 11 of it: internal state `100·world + view` ([`seen`]). The one perceptual action (index
/// `n_overt`) toggles the view; every overt action moves to the next world, seen as view 10. A
/// snapshot is the view.
pub(crate) struct Looking {
    script: Vec<u32>,
    at: usize,
    view: u32,
    reward: f64,
    n_overt: usize,
}

/// The internal state of `view` in world `world` of a [`Looking`] script.
pub(crate) fn seen(world: u32, view: u32) -> InternalState {
    InternalState(100 * world + view)
}

impl Looking {
    /// `n_overt` overt actions, all moving along the script; the goal pays `reward`.
    pub(crate) fn new(script: &[u32], reward: f64, n_overt: usize) -> Self {
        Self {
            script: script.to_vec(),
            at: 0,
            view: 10,
            reward,
            n_overt,
        }
    }

    /// Back to the script's start (a new trial).
    pub(crate) fn reset(&mut self) {
        self.at = 0;
        self.view = 10;
    }
}

impl Environment for Looking {
    type Snapshot = u32;
    fn n_overt(&self) -> usize {
        self.n_overt
    }
    fn n_perceptual(&self) -> usize {
        1
    }
    fn observe(&self) -> InternalState {
        match self.script.get(self.at) {
            Some(&w) => seen(w, self.view),
            None => AFTER_GOAL,
        }
    }
    fn act<R: Rng + ?Sized>(&mut self, action: InternalAction, _: &mut R) -> Feedback {
        if action.index() == self.n_overt {
            self.view = if self.view == 10 { 11 } else { 10 };
            return Feedback {
                reward: 0.0,
                goal: false,
            };
        }
        self.view = 10;
        step_along(&mut self.at, self.script.len(), self.reward)
    }
    fn snapshot(&self) -> u32 {
        self.view
    }
    fn restore(&mut self, v: &u32) {
        self.view = *v;
    }
}
