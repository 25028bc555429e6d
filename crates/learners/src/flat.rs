//! The trial loop of the single-cycle learners over all internal actions (plain Q, windowed Q,
//! Utile Suffix Memory, Sarsa(λ)): every overt or perceptual action is a step with its own
//! decision, perceptual actions have reward 0, `n_quit` counts overt actions and
//! `TrialLimits::max_actions` caps all of them. [`run_flat_trial`] is the loop; what differs
//! between the learners (the decision, what a step carries to the next, the update) is the
//! [`FlatCycle`] trait, implemented in each learner's file. Its methods are `#[inline(always)]`
//! there and the driver is generic, so each learner's loop compiles as if written out
//! (docs/performance.md).

use crate::cycle::Target;
use crate::params::Truncation;
use crate::report::{TrialLimits, TrialReport};
use crate::TrialMode;
use deictic_mdp::TrialEnd;
use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;

/// What one step of a single-cycle learner's trial leaves to the learner: the reward, whether
/// and how the trial ends, and the target rule that follows.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Outcome {
    /// The action's reward.
    pub reward: f64,
    /// How the trial ends after the action (`None`: it goes on).
    pub end: Option<TrialEnd>,
    /// The target of the action's update.
    pub target: Target,
    /// Whether the trial learns ([`TrialMode::Learn`]).
    pub learn: bool,
}

/// A single-cycle learner's own part of [`run_flat_trial`].
pub(crate) trait FlatCycle {
    /// What a step carries to the next: the current decision's state (and, for Sarsa(λ), the
    /// decision itself); returned by [`run_flat_trial`] at the trial's end.
    type Cursor;

    /// The overt actions (the internal actions below this index).
    fn n_overt(&self) -> usize;

    /// The truncation rule.
    fn truncation(&self) -> Truncation;

    /// The trial's start, from the first internal state `env` shows.
    fn start<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &E,
        learn: bool,
        rng: &mut R,
    ) -> Self::Cursor;

    /// The action taken at `cursor`, and the internal state an update of it names in the report.
    fn decide<R: Rng + ?Sized>(
        &mut self,
        cursor: &Self::Cursor,
        learn: bool,
        rng: &mut R,
    ) -> (InternalAction, InternalState);

    /// After `action` was executed with `outcome`: reads the new internal state from `env`,
    /// updates the decision at `cursor` if the target says so (returning its error), and moves
    /// `cursor` on.
    fn learn<E: Environment, R: Rng + ?Sized>(
        &mut self,
        cursor: &mut Self::Cursor,
        env: &E,
        action: InternalAction,
        outcome: Outcome,
        rng: &mut R,
    ) -> Option<f64>;
}

/// One trial of a single-cycle learner in `mode`: from [`FlatCycle::start`], until the goal or a
/// time limit, decide, execute and count the action, then let the learner update toward the
/// target [`Target::after`] gives. Returns the last cursor.
#[inline(always)]
pub(crate) fn run_flat_trial<L, E, R>(
    learner: &mut L,
    env: &mut E,
    limits: TrialLimits,
    rng: &mut R,
    report: &mut TrialReport,
    mode: TrialMode,
) -> L::Cursor
where
    L: FlatCycle + ?Sized,
    E: Environment,
    R: Rng + ?Sized,
{
    report.clear();
    let learn = mode == TrialMode::Learn;
    let n_overt = learner.n_overt();
    let truncation = learner.truncation();
    let mut cursor = learner.start(env, learn, rng);
    loop {
        let (action, seen) = learner.decide(&cursor, learn, rng);
        let (feedback, overt, step) = report.single_cycle_act(env, action, n_overt, rng);
        let end = limits.end(feedback.goal, report);
        let outcome = Outcome {
            reward: feedback.reward,
            end,
            target: Target::after(end, truncation, mode),
            learn,
        };
        if let Some(error) = learner.learn(&mut cursor, env, action, outcome, rng) {
            report.single_cycle_update(overt, step, seen, action, error);
        }
        if report.finish(end) {
            return cursor;
        }
    }
}
