//! The decision labels of a run (Section 3 computed exactly): which internal decisions and states
//! of a small blocks task are consistent, from [`crate::consistency::blocks_analysis`]. The runner
//! writes them as the `labelled` and `inconsistent` columns of trials.csv, and the oracle lions
//! (`deictic_learners::oracle`) consult them through [`Oracle`].

use crate::config::TaskConfig;
use deictic_blocks::{Goal, PileGenerator};
use deictic_learners::table::StateHasher;
use deictic_learners::Oracle;
use deictic_perception::{Figure3Config, InternalAction, InternalState};
use std::collections::{HashMap, HashSet};
use std::hash::BuildHasherDefault;
use std::sync::Arc;

/// Largest pile for which lion decisions are labelled by the exact consistency analysis.
pub const MAX_LABELLED_BLOCKS: u16 = 5;

/// The pile size, Figure 3 choices and goal of a blocks task whose decisions can be labelled
/// exactly (one green block among at most [`MAX_LABELLED_BLOCKS`], no outliers); `None` otherwise.
fn labelled_task(task: &TaskConfig) -> Option<(u16, Figure3Config, Goal)> {
    let TaskConfig::Blocks {
        generator: PileGenerator::ClassUniform { n_blocks } | PileGenerator::Unbiased { n_blocks },
        goal,
        perception,
        ..
    } = *task
    else {
        return None;
    };
    (n_blocks <= MAX_LABELLED_BLOCKS).then_some((n_blocks, perception, goal))
}

/// Whether [`DecisionLabels::for_task`] labels `task` (without computing the labels).
pub fn has_labels(task: &TaskConfig) -> bool {
    labelled_task(task).is_some()
}

/// Ground truth for learning (Section 3 computed exactly): which internal decisions and states of
/// the blocks task are consistent, from `deictic_perception::consistency`. Cloning shares the
/// tables.
#[derive(Clone, Debug, Default)]
pub struct DecisionLabels {
    /// Per internal state the analysis saw: bit `a` set if decision `(s, a)` is consistent.
    consistent: Arc<HashMap<u32, u64, BuildHasherDefault<StateHasher>>>,
    /// The consistent internal states.
    consistent_states: Arc<HashSet<u32, BuildHasherDefault<StateHasher>>>,
}

impl DecisionLabels {
    /// The labels of a blocks task, if its piles are small enough to analyse exactly.
    pub fn for_task(task: &TaskConfig) -> Option<Self> {
        let (n_blocks, perception, goal) = labelled_task(task)?;
        let (_, analysis) = crate::consistency::blocks_analysis(n_blocks, perception, goal);
        let mut consistent: HashMap<u32, u64, BuildHasherDefault<StateHasher>> = HashMap::default();
        let mut consistent_states: HashSet<u32, BuildHasherDefault<StateHasher>> =
            HashSet::default();
        for info in &analysis.internal {
            let mask = consistent.entry(info.state.0).or_insert(0);
            for d in info.decisions.iter().filter(|d| d.consistent) {
                assert!(d.action.0 < 64, "decision labels hold at most 64 actions");
                *mask |= 1 << d.action.0;
            }
            if info.consistent {
                consistent_states.insert(info.state.0);
            }
        }
        Some(Self {
            consistent: Arc::new(consistent),
            consistent_states: Arc::new(consistent_states),
        })
    }

    /// Whether `state` is a consistent internal state (false if the analysis never saw it).
    pub fn is_consistent_state(&self, state: InternalState) -> bool {
        self.consistent_states.contains(&state.0)
    }

    /// Whether the decision is consistent; `None` if the analysis never saw the state.
    pub fn is_consistent(&self, state: InternalState, action: InternalAction) -> Option<bool> {
        let mask = *self.consistent.get(&state.0)?;
        Some(action.0 < 64 && mask >> action.0 & 1 == 1)
    }
}

impl Oracle for DecisionLabels {
    fn decision_consistent(&self, state: InternalState, action: InternalAction) -> Option<bool> {
        self.is_consistent(state, action)
    }

    fn state_consistent(&self, state: InternalState) -> bool {
        self.is_consistent_state(state)
    }
}
