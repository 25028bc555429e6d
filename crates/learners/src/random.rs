//! The random agent of Figure 11: uniform overt actions, no perception, no learning.

use crate::report::{TrialLimits, TrialReport};
use crate::table::QTable;
use crate::{Learner, TrialMode};
use deictic_perception::{Environment, InternalAction};
use rand::Rng;

/// Picks overt actions uniformly at random until the goal or a limit of [`TrialLimits`] (`n_quit`,
/// or `max_actions` should it be the smaller).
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
        // Every action is overt, so both limits count its steps; with no overt action there is
        // nothing to do.
        while n > 0 && limits.end(false, report).is_none() {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_env::Scripted;
    use deictic_perception::InternalState;
    use rand::SeedableRng;

    #[test]
    fn the_random_agent_stops_at_either_limit_and_does_nothing_without_actions() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let script: Vec<InternalState> = (0..50).map(InternalState).collect();
        let mut report = TrialReport::default();
        let mut run = |n_quit, max_actions, n_actions| {
            let mut env = Scripted::with_actions(&script, 1.0, n_actions);
            let limits = TrialLimits {
                n_quit,
                max_actions,
            };
            RandomAgent.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
            (report.steps, report.solved)
        };
        assert_eq!(run(30, 300, 2), (30, false), "n_quit");
        assert_eq!(
            run(30, 3, 2),
            (3, false),
            "max_actions counts its overt actions"
        );
        assert_eq!(run(60, 300, 2), (50, true), "the goal, on the 50th move");
        assert_eq!(run(30, 300, 0), (0, false), "no overt action to take");
    }
}
