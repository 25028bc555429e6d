//! Trial bookkeeping for problem-solving tasks (paper Section 2.1.3): a trial ends when a goal is
//! entered (terminated) or after `n_quit` overt actions (truncated). The two are kept apart, as in
//! Gymnasium, because a learner must not treat giving up as reaching a state of zero value.

/// How a trial ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TrialEnd {
    /// A goal state was entered.
    Terminated,
    /// The step limit `n_quit` was reached without reaching a goal.
    Truncated,
}

/// Counts overt actions in one trial and says when the trial is over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrialClock {
    n_quit: u32,
    steps: u32,
}

impl TrialClock {
    /// A clock that truncates after `n_quit` overt actions. `n_quit` must be at least 1.
    ///
    /// # Panics
    /// If `n_quit` is 0: configs are validated before a clock is built, so this is a bug.
    pub fn new(n_quit: u32) -> Self {
        assert!(n_quit >= 1, "n_quit must be at least 1");
        Self { n_quit, steps: 0 }
    }

    /// Records one overt action; `entered_goal` says whether it entered a goal state.
    /// Returns how the trial ended, or `None` if it goes on. A goal reached on the last allowed
    /// step counts as terminated.
    pub fn tick(&mut self, entered_goal: bool) -> Option<TrialEnd> {
        self.steps += 1;
        if entered_goal {
            Some(TrialEnd::Terminated)
        } else if self.steps >= self.n_quit {
            Some(TrialEnd::Truncated)
        } else {
            None
        }
    }

    /// Overt actions taken so far in this trial.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// The step limit.
    pub fn n_quit(&self) -> u32 {
        self.n_quit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truncates_after_n_quit_and_terminates_on_goal() {
        let mut clock = TrialClock::new(3);
        assert_eq!(clock.tick(false), None);
        assert_eq!(clock.tick(false), None);
        assert_eq!(clock.tick(false), Some(TrialEnd::Truncated));
        assert_eq!(clock.steps(), 3);

        let mut clock = TrialClock::new(3);
        assert_eq!(clock.tick(false), None);
        assert_eq!(clock.tick(true), Some(TrialEnd::Terminated));

        let mut clock = TrialClock::new(1);
        assert_eq!(clock.tick(true), Some(TrialEnd::Terminated));
    }
}
