//! The lion algorithm (paper Section 4, Figure 7): an overt cycle with an embedded perceptual
//! cycle, the lion (Equation 18), suppression of overestimating lions, the non-lion update at α',
//! and the perceptual update `Q(s, pa) += α(V_I(s') − Q(s, pa))`.
//!
//! With `Suppression::Off` this is the ablation "lion architecture without suppression". With an
//! [`OracleMode`] other than off and an [`Oracle`] attached it is an oracle lion (a diagnostic that
//! reads the task's consistency labels; see [`crate::oracle`]).
//!
//! [`Cycle`] chooses Figure 7's fixed perceptual cycle (the default), the variable-length cycle of
//! §4.3 and note 11, or note 11's single integrated cycle (`single.rs`); [`crate::Exploration`]
//! lets p and p' change over the learning trials.

use crate::cycle::{
    max_value, perceptual_cycle, run_overt_cycle, variable_perceptual_cycle, CycleSettings,
    OvertArchitecture, OvertCycle, OvertSettings, Scores, VariableLength, View,
};
use crate::oracle::Oracle;
use crate::params::{
    Cycle, LionParams, NonLionError, NonLionsWhenSuppressed, OracleMode, ParamError, RestoreView,
    Suppression, ValueOver,
};
use crate::report::{TrialLimits, TrialReport, UpdateEvent};
use crate::table::{Located, QTable};
use crate::{Learner, TrialMode};
use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;
use std::sync::Arc;

/// The lion learner.
///
/// # Example
///
/// On the transparent chain (Figure 5a, no aliasing, no perceptual actions), 200 trials teach
/// the lion the 7-step path.
///
/// ```
/// use deictic_learners::{Lion, LionParams};
/// use deictic_learners::{Learner, TrialLimits, TrialMode, TrialReport};
/// use deictic_mdp::{Chain, ChainState};
/// use deictic_perception::{AliasedChain, Embodied, Environment};
/// use rand::SeedableRng;
///
/// let mut env = Embodied::new(Chain::paper(), AliasedChain::identity(7), ChainState(0));
/// let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
/// let limits = TrialLimits { n_quit: 100, max_actions: 100 };
/// let mut report = TrialReport::default();
/// let mut lion = Lion::new(LionParams::default(), env.n_overt(), env.n_perceptual()).unwrap();
/// for _ in 0..200 {
///     env.reset(&mut rng);
///     lion.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
/// }
/// env.reset(&mut rng);
/// lion.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Greedy);
/// assert!(report.solved);
/// assert_eq!(report.steps, 7);
/// ```
#[derive(Clone, Debug)]
pub struct Lion {
    pub(crate) params: LionParams,
    pub(crate) table: QTable,
    pub(crate) n_overt: usize,
    pub(crate) n_perceptual: usize,
    /// The labels an oracle lion reads (`params.oracle` says which use it makes of them).
    oracle: Option<Arc<dyn Oracle>>,
    /// For the variable-length cycle only: per overt decision, the lion updates since its last
    /// suppression (or since it was first the lion), the count that makes it trusted.
    trust: Option<Box<QTable>>,
    /// Learning trials finished, the `k` of the exploration schedule.
    learning_trials: u64,
}

impl Lion {
    /// A lion learner for an environment with `n_overt` overt and `n_perceptual` perceptual
    /// actions; the parameters are checked here.
    pub fn new(
        params: LionParams,
        n_overt: usize,
        n_perceptual: usize,
    ) -> Result<Self, ParamError> {
        params.check()?;
        crate::params::check_actions(n_overt, n_perceptual)?;
        Ok(Self {
            params,
            table: QTable::new(n_overt + n_perceptual, params.initial_value),
            n_overt,
            n_perceptual,
            oracle: None,
            trust: matches!(params.cycle, Cycle::Variable { .. })
                .then(|| Box::new(QTable::new(n_overt, 0.0))),
            learning_trials: 0,
        })
    }

    /// Learning trials ([`TrialMode::Learn`]) this learner has run: the `k` that the exploration
    /// schedule ([`crate::Exploration`]) reads. Greedy trials do not count.
    pub fn learning_trials(&self) -> u64 {
        self.learning_trials
    }

    /// (p, p') of the next learning trial, by the exploration schedule (`params.p` and
    /// `params.p_prime` when it is constant).
    pub fn exploration(&self) -> (f64, f64) {
        let p = &self.params;
        p.exploration.at(self.learning_trials, p.p, p.p_prime)
    }

    /// For the variable-length cycle: the counts of lion updates since the last suppression, per
    /// overt decision (`None` for another cycle), for presetting them (tests, warm starts).
    pub fn trust_mut(&mut self) -> Option<&mut QTable> {
        self.trust.as_deref_mut()
    }

    /// For the variable-length cycle: the lion updates of `(state, action)` since its last
    /// suppression (0 if it was never the lion, or for another cycle).
    pub fn unsuppressed_updates(&self, state: InternalState, action: InternalAction) -> u32 {
        self.trust
            .as_ref()
            .map_or(0, |t| t.get(state, action) as u32)
    }

    /// Whether a view is trusted (docs/model.md section 9.17): one of its best overt decisions
    /// (maximal Q over the overt actions, ties included) has had at least `window` lion updates
    /// since its last suppression. A view never seen has no such decision.
    fn trusted(
        table: &QTable,
        trust: &QTable,
        n_overt: usize,
        window: u32,
        s: InternalState,
    ) -> bool {
        let (Some(row), Some(counts)) = (table.row(s), trust.row(s)) else {
            return false;
        };
        let overt = &row[..n_overt];
        let best = crate::table::max_of(overt);
        overt
            .iter()
            .zip(counts)
            .any(|(&q, &n)| q == best && n >= window as f64)
    }

    /// Attaches the labels an oracle lion reads; without them a lion whose `params.oracle` is on
    /// panics at its first oracle step. Has no effect with the oracle off.
    pub fn with_oracle(mut self, oracle: Arc<dyn Oracle>) -> Self {
        self.oracle = Some(oracle);
        self
    }

    /// The oracle view: if no view of `views` is a consistent internal state and the current world
    /// state has one, adds it. Out of line, so that the perceptual cycle stays inlined in the
    /// normal lion's `perceive`.
    #[inline(never)]
    pub(crate) fn offer_consistent_view<E: Environment>(
        &self,
        env: &E,
        views: &mut Vec<View<E::Snapshot>>,
        keep_snapshots: bool,
    ) {
        let oracle = self.oracle();
        if !views.iter().any(|v| oracle.state_consistent(v.state)) {
            // No random number is drawn here, and no perceptual action is counted.
            if let Some((state, snapshot)) = env.consistent_view(&|s| oracle.state_consistent(s)) {
                views.push(View {
                    state,
                    row: None,
                    snapshot: keep_snapshots.then_some(snapshot),
                });
            }
        }
    }

    fn oracle(&self) -> &dyn Oracle {
        self.oracle
            .as_deref()
            .expect("an oracle lion needs labels: attach them with Lion::with_oracle")
    }

    /// The action-value table, for presetting values (tests, warm starts).
    pub fn table_mut(&mut self) -> &mut QTable {
        &mut self.table
    }

    /// The parameters.
    pub fn params(&self) -> &LionParams {
        &self.params
    }

    /// `V_I(s)`: the largest action value of `s` over overt (or all) actions.
    pub fn state_value(&self, state: InternalState) -> f64 {
        self.table.max_over(state, self.value_range())
    }

    pub(crate) fn value_range(&self) -> std::ops::Range<usize> {
        match self.params.value_over {
            ValueOver::Overt => 0..self.n_overt,
            ValueOver::All => 0..self.n_overt + self.n_perceptual,
        }
    }
}

impl OvertArchitecture for Lion {
    fn overt_settings(&self) -> OvertSettings {
        let p = &self.params;
        let (p_now, p_prime_now) = self.exploration();
        OvertSettings {
            n_overt: self.n_overt,
            gamma: p.gamma,
            p: p_now,
            ties: p.ties,
            truncation: p.truncation,
            restore_view: p.restore_view,
            cycle: CycleSettings {
                n_overt: self.n_overt,
                n_perceptual_actions: self.n_perceptual,
                length: p.cycle_length,
                p_prime: p_prime_now,
                alpha: p.alpha,
                ties: p.ties,
                keep_snapshots: p.restore_view == RestoreView::LionsView
                    && !matches!(p.cycle, Cycle::Single { .. }),
                learn: true,
            },
        }
    }

    /// The Perceptual Cycle of Figure 7, with `V_I` over the configured actions; then, for an
    /// oracle lion, the oracle view.
    fn perceive<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        rng: &mut R,
        report: &mut TrialReport,
        views: &mut Vec<View<E::Snapshot>>,
        settings: CycleSettings,
    ) {
        let range = self.value_range();
        if let (Cycle::Variable { min, cap, window }, Some(trust)) =
            (self.params.cycle, &self.trust)
        {
            let n_overt = self.n_overt;
            variable_perceptual_cycle(
                &mut self.table,
                max_value(range),
                |table: &QTable, s| Self::trusted(table, trust, n_overt, window, s),
                VariableLength { min, cap },
                settings,
                env,
                rng,
                report,
                views,
            );
        } else {
            let (table, value) = self.cycle_parts();
            perceptual_cycle(table, value, settings, env, rng, report, views);
        }
        if self.params.oracle.view() {
            self.offer_consistent_view(env, views, settings.keep_snapshots);
        }
    }

    /// The action values, with `V_I` over the configured actions.
    #[inline(always)]
    fn cycle_parts(&mut self) -> (&mut QTable, impl Fn(&QTable, Located) -> f64) {
        let value = max_value(self.value_range());
        (&mut self.table, value)
    }

    #[inline(always)]
    fn scores(&self, at: Located) -> Scores<'_> {
        Scores::or_uniform(self.table.row_at(at), self.table.initial())
    }

    #[inline(always)]
    fn score(&self, at: Located, action: InternalAction) -> f64 {
        self.table.get_at(at, action)
    }

    #[inline(always)]
    fn value(&self, at: Located) -> f64 {
        self.table.max_at(at, self.value_range())
    }
}

impl OvertCycle for Lion {
    /// Update-Overt-Q-Estimates (Figure 7) for the lion `(lion, action)` chosen among `views`,
    /// toward `target = r + γ·V_E` (or `r` at a goal).
    fn update<S>(
        &mut self,
        step: u32,
        at: Located,
        action: InternalAction,
        views: &[View<S>],
        target: f64,
        report: &mut TrialReport,
    ) {
        let p = self.params;
        let lion = at.state;
        // Step 1, the lion's error.
        let q = self.table.get_at(at, action);
        let error = target - q;
        let label = match p.oracle {
            OracleMode::Off | OracleMode::View => None,
            OracleMode::Suppression | OracleMode::Both => {
                self.oracle().decision_consistent(lion, action)
            }
        };
        // Step 2, suppress the lion or update it by the 1-step rule.
        let (new_q, suppressed) = match p.suppression {
            // The oracle: exactly the inconsistent lions are suppressed. A decision the labels do
            // not know falls back to the configured rule.
            _ if label == Some(false) => (0.0, true),
            _ if label == Some(true) => (q + p.alpha * error, false),
            Suppression::Full if error < 0.0 => (0.0, true),
            Suppression::Threshold { threshold } if error < -threshold => (0.0, true),
            Suppression::Partial { fraction } if error < 0.0 => (fraction * target, true),
            Suppression::RelativeThreshold { fraction } if error < -fraction * q.abs() => {
                (0.0, true)
            }
            _ => (q + p.alpha * error, false),
        };
        let row = self.table.row_index_mut_at(at);
        self.table.values_mut(row)[action.index()] = new_q;
        // The variable cycle's trust: a suppression starts the count again, any other lion update
        // adds one (docs/model.md section 9.17).
        if let Some(trust) = &mut self.trust {
            let n = &mut trust.row_mut(lion)[action.index()];
            *n = if suppressed { 0.0 } else { *n + 1.0 };
        }
        // Step 3, the non-lion views of S_{t-1}.
        if !suppressed || p.non_lions_when_suppressed == NonLionsWhenSuppressed::Move {
            for v in views.iter().filter(|v| v.state != lion) {
                let row = self.table.row_index_mut_at(v.at());
                let cell = &mut self.table.values_mut(row)[action.index()];
                let e = match p.non_lion_error {
                    NonLionError::Lions => error,
                    NonLionError::Own => target - *cell,
                };
                *cell += p.alpha_prime * e;
            }
        }
        report.overt_update(UpdateEvent {
            step,
            state: lion,
            action,
            error,
            suppressed,
        });
    }
}

impl Learner for Lion {
    fn run_trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: TrialLimits,
        rng: &mut R,
        report: &mut TrialReport,
        mode: TrialMode,
    ) {
        match self.params.cycle {
            Cycle::Single { cap } => {
                crate::single::run_single_cycle(self, cap, env, limits, rng, report, mode)
            }
            Cycle::Fixed | Cycle::Variable { .. } => {
                run_overt_cycle(self, env, limits, rng, report, mode)
            }
        }
        if mode == TrialMode::Learn {
            self.learning_trials += 1;
        }
    }

    fn table(&self) -> Option<&QTable> {
        Some(&self.table)
    }
}
