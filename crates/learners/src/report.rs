//! What a learner tells the experiment about one trial: its length, its perceptual effort, and one
//! event per overt update (the lion, its error, whether it was suppressed). Events are labelled by
//! overt-step index, so the experiment can attach the world state's difficulty class without the
//! learner ever seeing it. An optional trace records every view and decision for `deictic trace`.

use deictic_perception::{InternalAction, InternalState};

/// Limits of one trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrialLimits {
    /// Overt actions before the trial is truncated (the paper's n_quit = 30).
    pub n_quit: u32,
    /// Cap on all internal actions (overt plus perceptual) of a trial, for learners that mix them
    /// in one cycle (plain Q), which stop as soon as it is reached. The overt-cycle learners (lion,
    /// variance subtraction) check it after each overt action only, so a trial can exceed it by
    /// one perceptual cycle (n + 1 actions); at the named experiments' values it never binds.
    pub max_actions: u32,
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
}
