//! The random agent of Figure 11: uniform overt actions, no perception, no learning.

use crate::report::{TrialLimits, TrialReport};
use crate::table::QTable;
use crate::{Learner, TrialMode};
use deictic_perception::{Environment, InternalAction};
use rand::Rng;

/// Picks overt actions uniformly at random until the goal or `n_quit`.
#[derive(Clone, Copy, Debug, Default)]
pub struct RandomAgent;

impl Learner for RandomAgent {
    /// The random agent has no policy to follow: a greedy trial is its ordinary trial.
    fn run_trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: TrialLimits,
        rng: &mut R,
        report: &mut TrialReport,
        _mode: TrialMode,
    ) {
        report.clear();
        let n = env.n_overt();
        while report.steps < limits.n_quit {
            let feedback = env.act(InternalAction(rng.random_range(0..n) as u8), rng);
            report.steps += 1;
            if feedback.goal {
                report.solved = true;
                return;
            }
        }
    }

    fn table(&self) -> Option<&QTable> {
        None
    }
}
