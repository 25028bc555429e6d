//! How a trial of a problem-solving task ends (paper Section 2.1.3): a goal is entered
//! (terminated) or the time limit `n_quit` runs out (truncated). The two are kept apart, as in
//! Gymnasium, because a learner must not treat giving up as reaching a state of zero value. The
//! learners decide which it is with `deictic_learners::TrialLimits::end`.

/// How a trial ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TrialEnd {
    /// A goal state was entered (also on the last allowed step).
    Terminated,
    /// The time limit was reached without reaching a goal.
    Truncated,
}
