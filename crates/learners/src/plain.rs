//! Plain 1-step Q-learning (paper Section 2.2, Figure 2), run over all internal actions in one
//! cycle: perceptual actions are ordinary actions with reward 0. `n_quit` counts overt actions and
//! `TrialLimits::max_actions` caps all actions of a trial.
//!
//! For the chain's Figure 6b the policy can be held fixed (`with_fixed_action`): the control rule
//! then follows that action with probability p, and `V(x) = Q(x, π(x))` (Equation 11) with π fixed.

use crate::flat::{run_flat_trial, FlatCycle, Outcome};
use crate::params::{ParamError, PlainQParams, Truncation};
use crate::report::{explore, TrialLimits, TrialReport};
use crate::table::QTable;
use crate::{Learner, TrialMode};
use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;

/// The plain Q-learner.
///
/// # Example
///
/// On the transparent chain (Figure 5a), 200 trials of plain Q-learning find the 7-step path.
///
/// ```
/// use deictic_learners::{PlainQParams, QLearner};
/// use deictic_learners::{Learner, TrialLimits, TrialMode, TrialReport};
/// use deictic_mdp::{Chain, ChainState};
/// use deictic_perception::{AliasedChain, Embodied, Environment};
/// use rand::SeedableRng;
///
/// let mut env = Embodied::new(Chain::paper(), AliasedChain::identity(7), ChainState(0));
/// let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
/// let limits = TrialLimits { n_quit: 100, max_actions: 100 };
/// let mut report = TrialReport::default();
/// let mut q = QLearner::new(PlainQParams::default(), env.n_overt(), env.n_perceptual()).unwrap();
/// for _ in 0..200 {
///     env.reset(&mut rng);
///     q.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
/// }
/// env.reset(&mut rng);
/// q.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Greedy);
/// assert!(report.solved);
/// assert_eq!(report.steps, 7);
/// ```
#[derive(Clone, Debug)]
pub struct QLearner {
    params: PlainQParams,
    table: QTable,
    n_overt: usize,
    n_actions: usize,
    fixed_action: Option<InternalAction>,
}

impl QLearner {
    /// A learner for `n_overt` overt and `n_perceptual` perceptual actions; parameters checked here.
    pub fn new(
        params: PlainQParams,
        n_overt: usize,
        n_perceptual: usize,
    ) -> Result<Self, ParamError> {
        params.check()?;
        crate::params::check_actions(n_overt, n_perceptual)?;
        Ok(Self {
            params,
            table: QTable::new(n_overt + n_perceptual, params.initial_value),
            n_overt,
            n_actions: n_overt + n_perceptual,
            fixed_action: None,
        })
    }

    /// Holds the policy fixed at `action` in every state (Figure 6b's "policy held at optimal").
    pub fn with_fixed_action(mut self, action: InternalAction) -> Self {
        self.fixed_action = Some(action);
        self
    }

    /// `V(x)`: `max_b Q(x, b)`, or `Q(x, π(x))` under a fixed policy.
    pub fn state_value(&self, state: InternalState) -> f64 {
        match self.fixed_action {
            Some(a) => self.table.get(state, a),
            None => self.table.max_over(state, 0..self.n_actions),
        }
    }

    /// The greedy action `π(x)` (ties as configured; random ties draw from `rng`).
    pub fn greedy<R: Rng + ?Sized>(&self, state: InternalState, rng: &mut R) -> InternalAction {
        match self.fixed_action {
            Some(a) => a,
            None => self
                .table
                .argmax(state, 0..self.n_actions, self.params.ties, rng),
        }
    }

    /// One 1-step Q update (Figure 2, steps 4–5): `Q(x, a) += α·(target − Q(x, a))`.
    /// Returns the error.
    pub fn update(&mut self, state: InternalState, action: InternalAction, target: f64) -> f64 {
        self.table
            .q_update(state, action, self.params.alpha, target)
    }
}

impl FlatCycle for QLearner {
    type Cursor = InternalState;

    #[inline(always)]
    fn n_overt(&self) -> usize {
        self.n_overt
    }

    #[inline(always)]
    fn truncation(&self) -> Truncation {
        self.params.truncation
    }

    #[inline(always)]
    fn start<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &E,
        _learn: bool,
        _rng: &mut R,
    ) -> InternalState {
        env.observe()
    }

    /// 1)–3) With probability p the greedy action π(x), otherwise one at random.
    #[inline(always)]
    fn decide<R: Rng + ?Sized>(
        &mut self,
        &x: &InternalState,
        learn: bool,
        rng: &mut R,
    ) -> (InternalAction, InternalState) {
        let greedy = self.greedy(x, rng);
        (
            explore(greedy, learn, self.params.p, self.n_actions, rng),
            x,
        )
    }

    /// 4)–5) The 1-step error and the update.
    #[inline(always)]
    fn learn<E: Environment, R: Rng + ?Sized>(
        &mut self,
        x: &mut InternalState,
        env: &E,
        action: InternalAction,
        outcome: Outcome,
        _rng: &mut R,
    ) -> Option<f64> {
        let next = env.observe();
        let gamma = self.params.gamma;
        let error = outcome
            .target
            .value(outcome.reward, gamma, || self.state_value(next))
            .map(|target| self.update(*x, action, target));
        *x = next;
        error
    }
}

impl Learner for QLearner {
    /// One trial of Figure 2 over all internal actions; a greedy trial neither explores (it draws
    /// no exploration number) nor updates.
    fn run_trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: TrialLimits,
        rng: &mut R,
        report: &mut TrialReport,
        mode: TrialMode,
    ) {
        run_flat_trial(self, env, limits, rng, report, mode);
    }

    fn table(&self) -> Option<&QTable> {
        Some(&self.table)
    }
}
