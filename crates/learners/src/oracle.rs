//! Oracle lions: the ground truth a diagnostic lion may read (which decisions and which internal
//! states are consistent, from the exact analysis of the task), behind a small trait so that this
//! crate does not depend on the experiments that compute it.
//!
//! An oracle lion is not a learner of the paper: it reads the world through the labels. It bounds
//! what a lion with perfect inconsistency detection ([`OracleMode::Suppression`]) or with a
//! perceptual cycle that always finds a consistent view ([`OracleMode::View`]) could do.
//!
//! [`OracleMode::Suppression`]: crate::params::OracleMode::Suppression
//! [`OracleMode::View`]: crate::params::OracleMode::View

use deictic_perception::{InternalAction, InternalState};

/// Exact consistency labels of a task's internal decisions and states.
pub trait Oracle: Send + Sync + std::fmt::Debug {
    /// Whether the overt decision `(state, action)` is consistent (Equation 16); `None` if the
    /// labels do not know the state or the action.
    fn decision_consistent(&self, state: InternalState, action: InternalAction) -> Option<bool>;

    /// Whether `state` is a consistent internal state (false if the labels do not know it).
    fn state_consistent(&self, state: InternalState) -> bool;
}
