//! deictic-learners: decision subsystems (paper Sections 2.2 and 4). Each learner sees only
//! internal states and internal actions through `deictic_perception::Environment`: it never sees a
//! world state, a block or a difficulty class.
//!
//! - [`QLearner`]: plain 1-step Q-learning over all internal actions in one cycle (Figure 2).
//! - [`Lion`]: the overt cycle with its perceptual subcycle, the lion and suppression (Figure 7);
//!   with suppression turned off it is our ablation (docs/model.md section 9.10).
//! - [`VarianceSubtraction`]: the same architecture ranking decisions by mean − k·std (Section 4.3).
//! - [`RandomAgent`]: uniform overt actions, the baseline of Figure 11.
//! - Beyond the paper, both in plain Q's single cycle over all internal actions:
//!   [`SarsaLambda`], Sarsa(λ) with replacing traces (Loch & Singh 1998), and [`WindowedQ`],
//!   Q-learning over the last k internal states and actions (Lin & Mitchell 1992), and
//!   [`UtileSuffixMemory`], McCallum's (1995) suffix tree of past instances, split where a
//!   Kolmogorov–Smirnov test says a distinction of history matters.
//! - Beyond the paper, in the lion's overt/perceptual architecture: [`OvertSarsa`], Sarsa(λ) with
//!   replacing traces over the chosen (view, overt action) pairs, with the lion's perceptual cycle
//!   and policy decision and no suppression.
//!
//! An oracle lion ([`OracleMode`], [`Oracle`]) is the one exception to "never sees the world": a
//! diagnostic given the task's exact consistency labels, not a learner of the paper.
//!
//! Learners report what they did in a [`TrialReport`] (steps, perceptual actions, one
//! [`UpdateEvent`] per overt update); experiments attach world-side labels to those events.

mod cycle;
mod flat;
pub mod lion;
pub mod oracle;
pub mod params;
pub mod plain;
pub mod random;
pub mod report;
pub mod sarsa;
pub mod sarsa_overt;
mod single;
pub mod table;
#[cfg(test)]
mod test_env;
pub mod usm;
pub mod variance;
pub mod windowed;

pub use lion::Lion;
pub use oracle::Oracle;
pub use params::{
    Allowed, Cycle, Exploration, LionParams, NonLionError, NonLionsWhenSuppressed, OracleMode,
    OvertSarsaParams, ParamError, PlainQParams, RestoreView, SarsaLambdaParams, Spread,
    Suppression, TieBreak, Truncation, UsmParams, ValueOver, VarianceParams, WindowedQParams,
    MAX_ACTIONS, MAX_FRINGE_DEPTH, MAX_USM_INSTANCES, MAX_WINDOW,
};
pub use plain::QLearner;
pub use random::RandomAgent;
pub use report::{TraceEvent, TrialLimits, TrialReport, UpdateEvent};
pub use sarsa::SarsaLambda;
pub use sarsa_overt::OvertSarsa;
pub use table::QTable;
pub use usm::UtileSuffixMemory;
pub use variance::VarianceSubtraction;
pub use windowed::WindowedQ;

use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;

/// Whether a trial learns (the paper's trials) or is a greedy evaluation trial (our option beside
/// the paper's exploration rule, docs/model.md section 9.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrialMode {
    /// Explore with p (and p' in a perceptual cycle) and update every decision.
    Learn,
    /// Follow the policy with p = 1 (and p' = 1), ties still broken as configured, and change no
    /// action value (no row is added either): the learner after the trial is the one before it,
    /// and the report's `updates` stay empty.
    Greedy,
}

/// A decision subsystem that runs whole trials on an [`Environment`].
pub trait Learner {
    /// Runs one trial in `mode` from the environment's current state until a goal is entered or
    /// a time limit of `limits` is reached ([`TrialLimits::end`]). `report` is cleared and filled
    /// with the steps, the outcome and (learning) the updates: `report.steps` is the number of
    /// overt actions taken, and every update's `step` is below it. The trial ends with the action
    /// that enters a goal: no action follows it ([`Environment::act`]).
    fn run_trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: TrialLimits,
        rng: &mut R,
        report: &mut TrialReport,
        mode: TrialMode,
    );

    /// The learner's action-value table, if it has one.
    fn table(&self) -> Option<&QTable>;

    /// The learner's action values, one per internal action, after a history played from a
    /// trial's start, read without learning: what the chain records report along the optimal
    /// trajectory (docs/model.md section 8b). `history` is `[x_0, a_0, x_1, …, a_{t−1}, x_t]`,
    /// oldest first: internal states and the internal actions between them, as their indices.
    /// `None` if the learner has no action values (the random agent) or `history` is empty.
    ///
    /// The default reads the row of `x_t` in [`Learner::table`] (a state never updated reads as
    /// the initial value), right for every learner whose table is keyed by internal state. The
    /// learners with memory override it: windowed Q reads the window the history ends in, USM the
    /// leaf its suffix reaches.
    fn values_after(&self, history: &[u32]) -> Option<Vec<f64>> {
        let table = self.table()?;
        let x = InternalState(*history.last()?);
        Some(
            (0..table.n_actions())
                .map(|a| table.get(x, InternalAction(a as u8)))
                .collect(),
        )
    }
}

/// The code blocks of this crate's README.md, compiled and run as doctests so that they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
