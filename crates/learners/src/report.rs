//! What a learner tells the experiment about one trial: its length, its perceptual effort, and one
//! event per overt update (the lion, its error, whether it was suppressed). Events are labelled by
//! overt-step index, so the experiment can attach the world state's difficulty class without the
//! learner ever seeing it. An optional trace records every view and decision for `deictic trace`.

use crate::params::TieBreak;
use crate::table::QTable;
use deictic_mdp::TrialEnd;
use deictic_perception::{Environment, Feedback, InternalAction, InternalState};
use rand::Rng;

/// Limits of one trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrialLimits {
    /// Overt actions before the trial is truncated (the paper's n_quit = 30). At least 1: the
    /// learners check the limits after each action, so a trial takes one action whatever they are
    /// (the random agent, which checks before, none at 0); configs refuse 0.
    pub n_quit: u32,
    /// Cap on all internal actions (overt plus perceptual) of a trial, for learners that mix them
    /// in one cycle (plain Q), which stop as soon as it is reached. The overt-cycle learners (lion,
    /// variance subtraction, the overt Sarsa(λ)) check it after each overt action only, so a trial
    /// can exceed it by one perceptual cycle (n + 1 actions); at the named experiments' values it
    /// never binds.
    pub max_actions: u32,
}

impl TrialLimits {
    /// How the trial ends after an action (paper Section 2.1.3), given whether it `entered_goal`
    /// and the actions `report` has counted so far: terminated at a goal, also one entered on the
    /// last allowed step; truncated when `steps ≥ n_quit` or `steps + perceptual_actions ≥
    /// max_actions`; `None` while it goes on.
    #[inline]
    pub fn end(&self, entered_goal: bool, report: &TrialReport) -> Option<TrialEnd> {
        if entered_goal {
            Some(TrialEnd::Terminated)
        } else if report.steps >= self.n_quit
            || report.steps + report.perceptual_actions >= self.max_actions
        {
            Some(TrialEnd::Truncated)
        } else {
            None
        }
    }
}

/// One update of an overt decision: the lion of Figure 7 (or the decision itself in plain Q).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpdateEvent {
    /// Overt-step index (0-based) of the decision being updated: it was chosen in the world state
    /// seen before the trial's `step`-th overt action.
    pub step: u32,
    /// The internal state of the updated decision.
    pub state: InternalState,
    /// The overt action of the updated decision.
    pub action: InternalAction,
    /// The 1-step error `target − Q` before the update.
    pub error: f64,
    /// Whether the decision was suppressed (its error was negative and suppression applied).
    pub suppressed: bool,
}

/// One step of a trial, for `deictic trace`.
#[derive(Clone, Debug, PartialEq)]
pub enum TraceEvent {
    /// A perceptual action and the view it led to.
    Perceptual {
        /// The view before.
        from: InternalState,
        /// The perceptual action.
        action: InternalAction,
        /// The view after.
        to: InternalState,
    },
    /// An overt decision.
    Overt {
        /// The views `S_t` collected by the perceptual cycle.
        views: Vec<InternalState>,
        /// `V_I(s)` of each view, in the order of `views`, when the decision was made.
        view_values: Vec<f64>,
        /// `V_E = max_{s ∈ S_t} V_I(s)`.
        value_estimate: f64,
        /// The policy decision `(s_π, a_π)`.
        policy: (InternalState, InternalAction),
        /// Whether the action was drawn at random instead of following the policy.
        random: bool,
        /// The lion `(s_L, a_L)` (equal to the policy decision when following it).
        lion: (InternalState, InternalAction),
        /// The lion's action value.
        lion_value: f64,
    },
    /// An update of the previous overt decision.
    Update(UpdateEvent),
}

/// What happened in one trial.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrialReport {
    /// Overt actions taken.
    pub steps: u32,
    /// Whether a goal was entered.
    pub solved: bool,
    /// Perceptual actions taken.
    pub perceptual_actions: u32,
    /// One event per overt-decision update, in order.
    pub updates: Vec<UpdateEvent>,
    /// Whether to fill [`TrialReport::trace`].
    pub record_trace: bool,
    /// Every view and decision, when `record_trace` is set.
    pub trace: Vec<TraceEvent>,
}

impl TrialReport {
    /// Empties the report for a new trial (keeps `record_trace` and the allocations).
    pub fn clear(&mut self) {
        self.steps = 0;
        self.solved = false;
        self.perceptual_actions = 0;
        self.updates.clear();
        self.trace.clear();
    }

    /// One internal action of a single-cycle learner (plain Q, Sarsa(λ), windowed Q: every
    /// internal action is a step with its own decision): executes `action` on `env` and counts it
    /// as overt (its index below `n_overt`) or perceptual. Returns the feedback, whether the action was overt, and the index
    /// of the overt step it was (the overt steps taken before it).
    #[inline(always)]
    pub(crate) fn single_cycle_act<E, R>(
        &mut self,
        env: &mut E,
        action: InternalAction,
        n_overt: usize,
        rng: &mut R,
    ) -> (Feedback, bool, u32)
    where
        E: Environment,
        R: Rng + ?Sized,
    {
        let overt = action.index() < n_overt;
        let step = self.steps;
        let feedback = env.act(action, rng);
        if overt {
            self.steps += 1;
        } else {
            self.perceptual_actions += 1;
        }
        (feedback, overt, step)
    }

    /// Reports the update of a single-cycle learner's decision `(state, action)` at overt step
    /// `step` with `error`, if the action was overt (perceptual decisions are not reported, as in
    /// the lion).
    #[inline(always)]
    pub(crate) fn single_cycle_update(
        &mut self,
        overt: bool,
        step: u32,
        state: InternalState,
        action: InternalAction,
        error: f64,
    ) {
        if overt {
            self.updates.push(UpdateEvent {
                step,
                state,
                action,
                error,
                suppressed: false,
            });
        }
    }

    /// Reports an overt update of the overt/perceptual architecture (the lion, variance
    /// subtraction, the overt Sarsa(λ)): into `updates`, and into the trace when it records one.
    #[inline(always)]
    pub(crate) fn overt_update(&mut self, event: UpdateEvent) {
        if self.record_trace {
            self.trace.push(TraceEvent::Update(event));
        }
        self.updates.push(event);
    }

    /// Ends the trial if `end` says so: records whether a goal was entered and returns true.
    #[inline(always)]
    pub(crate) fn finish(&mut self, end: Option<TrialEnd>) -> bool {
        match end {
            Some(end) => {
                self.solved = end == TrialEnd::Terminated;
                true
            }
            None => false,
        }
    }
}

/// The exploring decision of a single-cycle learner (steps 1–3 of Figure 2): `greedy`, or
/// in a learning trial with probability 1 − p an action drawn uniformly from all
/// `n_actions` (a greedy trial draws nothing).
#[inline(always)]
pub(crate) fn explore<R: Rng + ?Sized>(
    greedy: InternalAction,
    learn: bool,
    p: f64,
    n_actions: usize,
    rng: &mut R,
) -> InternalAction {
    if !learn || rng.random::<f64>() < p {
        greedy
    } else {
        InternalAction(rng.random_range(0..n_actions) as u8)
    }
}

/// [`explore`] from the greedy action of `state`'s row of `table` over all `n_actions` (ties by
/// `ties`, random ties drawn first): the exploring decision of a single-cycle learner whose policy
/// is its table's argmax (Figure 2, steps 1–3), the one windowed Q and Sarsa(λ) take.
#[inline(always)]
pub(crate) fn explore_row<R: Rng + ?Sized>(
    table: &QTable,
    state: InternalState,
    n_actions: usize,
    ties: TieBreak,
    p: f64,
    learn: bool,
    rng: &mut R,
) -> InternalAction {
    let greedy = table.argmax(state, 0..n_actions, ties, rng);
    explore(greedy, learn, p, n_actions, rng)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trial_terminates_at_a_goal_and_is_truncated_by_either_limit() {
        let limits = TrialLimits {
            n_quit: 3,
            max_actions: 10,
        };
        let report = |steps, perceptual_actions| TrialReport {
            steps,
            perceptual_actions,
            ..TrialReport::default()
        };
        assert_eq!(limits.end(false, &report(2, 7)), None);
        assert_eq!(limits.end(false, &report(3, 0)), Some(TrialEnd::Truncated));
        assert_eq!(limits.end(false, &report(2, 8)), Some(TrialEnd::Truncated));
        // A goal on the last allowed step is a goal.
        assert_eq!(limits.end(true, &report(3, 7)), Some(TrialEnd::Terminated));
        assert_eq!(limits.end(true, &report(1, 0)), Some(TrialEnd::Terminated));
    }
}
