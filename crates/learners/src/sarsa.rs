//! Sarsa(λ) with replacing traces (Loch & Singh, ICML 1998, who found that it learns good
//! memoryless policies in aliased tasks; the replacing traces of Singh & Sutton 1996), beyond the
//! paper. Like plain Q ([`crate::QLearner`]) it runs over all internal actions in one cycle: every
//! overt or perceptual action is a step with its own decision, perceptual actions have reward 0,
//! `n_quit` counts overt actions and `TrialLimits::max_actions` caps all of them.
//!
//! Per internal action, from the decision `(x, a)` to the next `(x', a')` chosen by the same
//! exploring policy (with probability p the greedy action, otherwise one drawn uniformly from all
//! internal actions):
//!
//! 1. `δ = r + γ·Q(x', a') − Q(x, a)` (`δ = r − Q(x, a)` at a goal, whose value is 0; a
//!    truncation as [`crate::Truncation`] says, bootstrapping from the `a'` the policy would take);
//! 2. replacing trace: `e(x, a) ← 1` and `e(x, b) ← 0` for every other action `b` of `x`;
//! 3. `Q(s, b) += α·δ·e(s, b)` for every traced pair;
//! 4. every trace decays, `e ← γλ·e`; traces below `min_trace` are dropped.
//!
//! Traces are cleared at the start of every trial. λ = 0 is 1-step Sarsa.

use crate::flat::{run_flat_trial, FlatCycle, Outcome};
use crate::params::{ParamError, SarsaLambdaParams, Truncation};
use crate::report::{explore_row, TrialLimits, TrialReport};
use crate::table::QTable;
use crate::{Learner, TrialMode};
use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;

/// One eligibility trace: a decision and its eligibility.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trace {
    /// The internal state of the decision.
    pub state: InternalState,
    /// Its action.
    pub action: InternalAction,
    /// Its eligibility `e(s, a)`, in (0, 1].
    pub eligibility: f64,
}

/// The Sarsa(λ) learner with replacing traces.
///
/// # Example
///
/// On the transparent chain (Figure 5a), 300 trials of Sarsa(λ) find the 7-step path.
///
/// ```
/// use deictic_learners::{SarsaLambda, SarsaLambdaParams};
/// use deictic_learners::{Learner, TrialLimits, TrialMode, TrialReport};
/// use deictic_mdp::{Chain, ChainState};
/// use deictic_perception::{AliasedChain, Embodied, Environment};
/// use rand::SeedableRng;
///
/// let mut env = Embodied::new(Chain::paper(), AliasedChain::identity(7), ChainState(0));
/// let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
/// let limits = TrialLimits { n_quit: 100, max_actions: 100 };
/// let mut report = TrialReport::default();
/// let params = SarsaLambdaParams::default();
/// let mut sarsa = SarsaLambda::new(params, env.n_overt(), env.n_perceptual()).unwrap();
/// for _ in 0..300 {
///     env.reset(&mut rng);
///     sarsa.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
/// }
/// env.reset(&mut rng);
/// sarsa.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Greedy);
/// assert!(report.solved);
/// assert_eq!(report.steps, 7);
/// ```
#[derive(Clone, Debug)]
pub struct SarsaLambda {
    params: SarsaLambdaParams,
    table: QTable,
    n_overt: usize,
    n_actions: usize,
    traces: Traces,
}

impl SarsaLambda {
    /// A learner for `n_overt` overt and `n_perceptual` perceptual actions; parameters checked here.
    pub fn new(
        params: SarsaLambdaParams,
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
            traces: Traces::with_capacity(64),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &SarsaLambdaParams {
        &self.params
    }

    /// The eligibility traces left after the last update (cleared when a trial starts).
    pub fn traces(&self) -> &[Trace] {
        self.traces.as_slice()
    }

    /// The exploring policy: with probability p (always, in a greedy trial, which draws no
    /// exploration number) the greedy action, otherwise one drawn uniformly from all actions;
    /// the rule and the order of draws of plain Q.
    fn choose<R: Rng + ?Sized>(
        &self,
        state: InternalState,
        learn: bool,
        rng: &mut R,
    ) -> InternalAction {
        let p = &self.params;
        explore_row(&self.table, state, self.n_actions, p.ties, p.p, learn, rng)
    }

    /// Steps 2–4 of the update for the decision `(state, action)` and the error `delta`: replace
    /// its trace, move every traced value by `α·δ·e`, then decay the traces by γλ and drop those
    /// below `min_trace` (and those that reach 0).
    pub fn update(&mut self, state: InternalState, action: InternalAction, delta: f64) {
        let rule = self.rule();
        self.traces
            .update(&mut self.table, state, action, delta, rule);
    }

    fn rule(&self) -> TraceRule {
        let p = &self.params;
        TraceRule::new(p.alpha, p.gamma, p.lambda, p.min_trace)
    }
}

/// The constants of a traced update: the step size α, the decay γλ and the smallest trace kept.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TraceRule {
    alpha: f64,
    decay: f64,
    min_trace: f64,
}

impl TraceRule {
    /// The rule for α, γ, λ and `min_trace`.
    pub(crate) fn new(alpha: f64, gamma: f64, lambda: f64, min_trace: f64) -> Self {
        Self {
            alpha,
            decay: gamma * lambda,
            min_trace,
        }
    }
}

/// Replacing eligibility traces over the decisions of a [`QTable`], shared by the flat Sarsa(λ)
/// ([`SarsaLambda`]) and the overt one ([`crate::OvertSarsa`]), whose decisions are (view, overt
/// action) pairs.
#[derive(Clone, Debug, Default)]
pub(crate) struct Traces(Vec<Trace>);

impl Traces {
    /// No trace, room for `n`.
    pub(crate) fn with_capacity(n: usize) -> Self {
        Self(Vec::with_capacity(n))
    }

    /// Drops every trace (a trial's start).
    pub(crate) fn clear(&mut self) {
        self.0.clear();
    }

    /// The traces, oldest first.
    pub(crate) fn as_slice(&self) -> &[Trace] {
        &self.0
    }

    /// Steps 1–4 of the update for the decision `(state, action)` toward `target`: the error
    /// `δ = target − Q(state, action)`, then [`Traces::update`] with it. Returns δ.
    #[inline]
    pub(crate) fn learn(
        &mut self,
        table: &mut QTable,
        state: InternalState,
        action: InternalAction,
        target: f64,
        rule: TraceRule,
    ) -> f64 {
        let delta = target - table.get(state, action);
        self.update(table, state, action, delta, rule);
        delta
    }

    /// Steps 2–4 of the update for the decision `(state, action)` and the error `delta`: replace
    /// its trace (`e(state, action) ← 1`, the other actions of `state` cleared), move every traced
    /// value of `table` by `α·δ·e`, then multiply every trace by the decay γλ and drop those
    /// below `min_trace` (and those that reach 0).
    #[inline]
    pub(crate) fn update(
        &mut self,
        table: &mut QTable,
        state: InternalState,
        action: InternalAction,
        delta: f64,
        rule: TraceRule,
    ) {
        let (step, decay, min_trace) = (rule.alpha * delta, rule.decay, rule.min_trace);
        // 2) Replacing trace: e(x, a) = 1, the other actions of x cleared.
        self.0.retain(|t| t.state != state);
        self.0.push(Trace {
            state,
            action,
            eligibility: 1.0,
        });
        // 3) Q(s, b) += α·δ·e(s, b).
        for t in &self.0 {
            table.row_mut(t.state)[t.action.index()] += step * t.eligibility;
        }
        // 4) e ← γλ·e.
        self.0.retain_mut(|t| {
            t.eligibility *= decay;
            t.eligibility > 0.0 && t.eligibility >= min_trace
        });
    }
}

impl FlatCycle for SarsaLambda {
    /// The current decision: its internal state and (while the trial goes on) its action.
    type Cursor = (InternalState, Option<InternalAction>);

    #[inline(always)]
    fn n_overt(&self) -> usize {
        self.n_overt
    }

    #[inline(always)]
    fn truncation(&self) -> Truncation {
        self.params.truncation
    }

    /// Clears the traces and takes the first decision.
    #[inline(always)]
    fn start<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &E,
        learn: bool,
        rng: &mut R,
    ) -> Self::Cursor {
        self.traces.clear();
        let x = env.observe();
        (x, Some(self.choose(x, learn, rng)))
    }

    /// The decision taken in the previous step (or at the start).
    #[inline(always)]
    fn decide<R: Rng + ?Sized>(
        &mut self,
        &(x, action): &Self::Cursor,
        _learn: bool,
        _rng: &mut R,
    ) -> (InternalAction, InternalState) {
        let action = action.expect("a trial that goes on has its next decision");
        (action, x)
    }

    /// The next decision, then steps 1–4 for the current one.
    #[inline(always)]
    fn learn<E: Environment, R: Rng + ?Sized>(
        &mut self,
        cursor: &mut Self::Cursor,
        env: &E,
        action: InternalAction,
        outcome: Outcome,
        rng: &mut R,
    ) -> Option<f64> {
        let x = cursor.0;
        let next = env.observe();
        // The next decision: taken if the trial goes on, and the one a truncation bootstraps
        // from.
        let next_action = outcome
            .target
            .needs_next(outcome.end)
            .then(|| self.choose(next, outcome.learn, rng));
        let next_value = || next_action.map_or(0.0, |b| self.table.get(next, b));
        let rule = self.rule();
        let error = outcome
            .target
            .value(outcome.reward, self.params.gamma, next_value)
            .map(|target| self.traces.learn(&mut self.table, x, action, target, rule));
        *cursor = (next, next_action);
        error
    }
}

impl Learner for SarsaLambda {
    /// One trial over all internal actions; a greedy trial neither explores nor updates.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{TieBreak, Truncation};
    use crate::test_env::{close, Scripted};
    use rand::SeedableRng;

    const A: InternalState = InternalState(10);
    const B: InternalState = InternalState(11);
    const C: InternalState = InternalState(12);
    const ONLY: InternalAction = InternalAction(0);

    fn learner(lambda: f64) -> SarsaLambda {
        let params = SarsaLambdaParams {
            alpha: 0.5,
            gamma: 0.9,
            lambda,
            p: 1.0,
            initial_value: 0.0,
            ties: TieBreak::First,
            truncation: Truncation::Bootstrap,
            min_trace: 0.0,
        };
        SarsaLambda::new(params, 1, 0).unwrap()
    }

    /// Room for every scripted trial here: 100 actions ([`crate::test_env::limits`]).
    fn limits() -> TrialLimits {
        crate::test_env::limits(100)
    }

    /// A → B → A → goal (reward 10), one action, α = 0.5, γ = 0.9, λ = 0.5 (γλ = 0.45), values 0.
    /// The first two errors are 0; at the goal δ = 10 − Q(A) = 10 (no bootstrap). By then e(B)
    /// has decayed once (0.45) and e(A), visited again, is replaced by 1, not incremented to
    /// 1 + 0.45² = 1.2025: Q(A) = 0.5·10·1 = 5, Q(B) = 0.5·10·0.45 = 2.25.
    #[test]
    fn a_trace_decays_by_gamma_lambda_and_is_replaced_on_revisit() {
        let mut sarsa = learner(0.5);
        let mut env = Scripted::new(&[A, B, A], 10.0);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let mut report = TrialReport::default();
        sarsa.run_trial(&mut env, limits(), &mut rng, &mut report, TrialMode::Learn);
        assert!(report.solved);
        assert_eq!(report.steps, 3);
        let t = sarsa.table().unwrap();
        assert!(close(t.get(A, ONLY), 5.0));
        assert!(close(t.get(B, ONLY), 2.25));
        // After the last update the traces have decayed once more: e(A) = 0.45, e(B) = 0.2025.
        let e: Vec<(InternalState, f64)> = sarsa
            .traces()
            .iter()
            .map(|t| (t.state, t.eligibility))
            .collect();
        assert_eq!(e.len(), 2);
        assert!(e.iter().any(|&(s, v)| s == B && close(v, 0.2025)));
        assert!(e.iter().any(|&(s, v)| s == A && close(v, 0.45)));
        assert_eq!(
            report.updates.iter().map(|u| u.error).collect::<Vec<_>>(),
            [0.0, 0.0, 10.0],
            "one event per overt update, its δ"
        );
    }

    /// A → B → C → goal (reward 10), λ = 0.5: at the goal the traces are 0.45² = 0.2025 (A), 0.45
    /// (B) and 1 (C), so Q = 1.0125, 2.25 and 5. A second trial B → goal starts with no trace
    /// left: δ = 10 − 2.25 = 7.75 moves only Q(B), to 2.25 + 3.875 = 6.125.
    #[test]
    fn the_update_at_a_goal_moves_every_traced_decision_and_a_trial_starts_without_traces() {
        let mut sarsa = learner(0.5);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let mut report = TrialReport::default();
        let mut env = Scripted::new(&[A, B, C], 10.0);
        sarsa.run_trial(&mut env, limits(), &mut rng, &mut report, TrialMode::Learn);
        let q = |s: &SarsaLambda, x| s.table().unwrap().get(x, ONLY);
        assert!(close(q(&sarsa, A), 1.0125));
        assert!(close(q(&sarsa, B), 2.25));
        assert!(close(q(&sarsa, C), 5.0));
        let mut env = Scripted::new(&[B], 10.0);
        sarsa.run_trial(&mut env, limits(), &mut rng, &mut report, TrialMode::Learn);
        assert!(close(q(&sarsa, B), 6.125));
        assert!(close(q(&sarsa, A), 1.0125), "A had no trace");
        assert!(close(q(&sarsa, C), 5.0));
    }

    /// Mid-trial errors bootstrap from the next decision: with Q(B) = 4 after one trial B → goal
    /// (reward 8, α = 0.5), the trial A → B → goal has δ₁ = 0 + 0.9·4 − 0 = 3.6 at A, then
    /// δ₂ = 8 − 4 = 4 at the goal with e(A) = γλ = 0.45: Q(A) = 1.8 + 0.5·4·0.45 = 2.7 and
    /// Q(B) = 4 + 2 = 6.
    #[test]
    fn a_step_bootstraps_from_the_next_decision() {
        let mut sarsa = learner(0.5);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let mut report = TrialReport::default();
        sarsa.run_trial(
            &mut Scripted::new(&[B], 8.0),
            limits(),
            &mut rng,
            &mut report,
            TrialMode::Learn,
        );
        sarsa.run_trial(
            &mut Scripted::new(&[A, B], 8.0),
            limits(),
            &mut rng,
            &mut report,
            TrialMode::Learn,
        );
        let t = sarsa.table().unwrap();
        assert!(close(t.get(A, ONLY), 2.7));
        assert!(close(t.get(B, ONLY), 6.0));
        // A greedy trial changes nothing.
        let before = sarsa.table().unwrap().entries().len();
        sarsa.run_trial(
            &mut Scripted::new(&[C, A, B], 8.0),
            limits(),
            &mut rng,
            &mut report,
            TrialMode::Greedy,
        );
        assert_eq!(sarsa.table().unwrap().entries().len(), before);
        assert!(report.updates.is_empty());
    }

    /// λ = 0 is 1-step Sarsa: on the aliased chain with random ties and exploration, the table,
    /// the reports and the generator after 200 trials are those of a 1-step Sarsa written out
    /// here with the same draws.
    #[test]
    fn lambda_zero_is_one_step_sarsa() {
        use deictic_mdp::{Chain, ChainState};
        use deictic_perception::{AliasedChain, Embodied};
        let params = SarsaLambdaParams {
            lambda: 0.0,
            ..SarsaLambdaParams::default()
        };
        let mut sarsa = SarsaLambda::new(params, 2, 0).unwrap();
        let make_env = || {
            Embodied::new(
                Chain::paper(),
                AliasedChain::merging(7, &[(2, 5)]),
                ChainState(0),
            )
        };
        let limits = TrialLimits {
            n_quit: 30,
            max_actions: 30,
        };
        let (mut env, mut env_ref) = (make_env(), make_env());
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
        let mut rng_ref = rng.clone();
        let mut table = QTable::new(2, 0.0);
        let choose = |t: &QTable, x, rng: &mut rand_pcg::Pcg64Mcg| {
            let g = t.argmax(x, 0..2, TieBreak::Random, rng);
            if rng.random::<f64>() < params.p {
                g
            } else {
                InternalAction(rng.random_range(0..2) as u8)
            }
        };
        let mut report = TrialReport::default();
        for _ in 0..200 {
            env.reset(&mut rng);
            sarsa.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
            env_ref.reset(&mut rng_ref);
            let mut steps = 0;
            let mut x = env_ref.observe();
            let mut a = choose(&table, x, &mut rng_ref);
            let solved = loop {
                let f = env_ref.act(a, &mut rng_ref);
                steps += 1;
                let next = env_ref.observe();
                let (target, next_a) = if f.goal {
                    (f.reward, None)
                } else {
                    let b = choose(&table, next, &mut rng_ref);
                    (f.reward + params.gamma * table.get(next, b), Some(b))
                };
                let q = table.get(x, a);
                table.set(x, a, q + params.alpha * (target - q));
                match next_a {
                    Some(b) if steps < 30 => (x, a) = (next, b),
                    _ => break f.goal,
                }
            };
            assert_eq!((report.steps, report.solved), (steps, solved));
        }
        let mine = sarsa.table().unwrap().entries();
        let theirs = table.entries();
        assert_eq!(mine, theirs);
        assert!(mine.len() >= 5, "the chain's states were visited");
        assert_eq!(rng.random::<u64>(), rng_ref.random::<u64>());
    }
}
