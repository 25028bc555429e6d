//! Sarsa(λ) with replacing traces in the overt/perceptual architecture of Figure 7 (beyond the
//! paper; docs/model.md section 9.19a): the lion's perceptual cycle and policy decision, with
//! Loch & Singh's (ICML 1998) traced Sarsa(λ) update of the chosen (view, overt action) pairs in
//! place of Update-Overt-Q-Estimates, and no suppression.
//!
//! Per overt step t of a trial:
//!
//! 1. the Perceptual Cycle of Figure 7 collects `S_t`: n perceptual actions, each chosen greedily
//!    with probability p' (else at random) and updated, `Q(s_c, pact) += α(V_I(s') − Q(s_c, pact))`
//!    with `V_I(s') = max_{a ∈ A_O} Q(s', a)`, exactly as the lion's;
//! 2. the decision `(s_t, a_t)`: with probability p the policy decision over `S_t × A_O`
//!    (Equation 17), otherwise a random overt action `a_t` and the view of `S_t` with the largest
//!    `Q(s, a_t)` (Equation 18's lion); `a_t` is executed (from `s_t`'s configuration with
//!    `restore_view`);
//! 3. the next perceptual cycle and the next decision `(s_{t+1}, a_{t+1})`, made before the update;
//! 4. `δ = r + γ·Q(s_{t+1}, a_{t+1}) − Q(s_t, a_t)` (`δ = r − Q(s_t, a_t)` at a goal; a truncation
//!    as [`crate::Truncation`] says, bootstrapping from the decision the policy would take);
//!    `e(s_t, a_t) ← 1`, `e(s_t, b) ← 0` for the other actions `b`; `Q += α·δ·e` for every traced
//!    pair; every trace `← γλ·e` (the flat Sarsa(λ)'s traces, [`crate::sarsa`]).
//!
//! The other views of `S_t` are not updated at that step (they have no trace unless they were
//! chosen at an earlier step). Traces are cleared at the start of every trial; λ = 0 is 1-step
//! Sarsa on the chosen views.

use crate::cycle::{
    execute_decision, max_value, overt_decision, trace_decision, CycleSettings, OvertArchitecture,
    OvertSettings, Scores, Target, View,
};
use crate::params::{OvertSarsaParams, ParamError, RestoreView};
use crate::report::{TrialLimits, TrialReport, UpdateEvent};
use crate::sarsa::{Trace, TraceRule, Traces};
use crate::table::{Located, QTable};
use crate::{Learner, TrialMode};
use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;

/// Sarsa(λ) with replacing traces over the chosen (view, overt action) pairs of the overt cycle,
/// with the lion's perceptual cycle.
///
/// # Example
///
/// On the transparent chain (Figure 5a, no aliasing, no perceptual actions, so `S_t` is the one
/// view), 300 trials find the 7-step path.
///
/// ```
/// use deictic_learners::{OvertSarsa, OvertSarsaParams};
/// use deictic_learners::{Learner, TrialLimits, TrialMode, TrialReport};
/// use deictic_mdp::{Chain, ChainState};
/// use deictic_perception::{AliasedChain, Embodied, Environment};
/// use rand::SeedableRng;
///
/// let mut env = Embodied::new(Chain::paper(), AliasedChain::identity(7), ChainState(0));
/// let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
/// let limits = TrialLimits { n_quit: 100, max_actions: 100 };
/// let mut report = TrialReport::default();
/// let params = OvertSarsaParams::default();
/// let mut sarsa = OvertSarsa::new(params, env.n_overt(), env.n_perceptual()).unwrap();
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
pub struct OvertSarsa {
    params: OvertSarsaParams,
    table: QTable,
    n_overt: usize,
    n_perceptual: usize,
    traces: Traces,
}

impl OvertSarsa {
    /// A learner for `n_overt` overt and `n_perceptual` perceptual actions; parameters checked here.
    pub fn new(
        params: OvertSarsaParams,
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
            traces: Traces::with_capacity(64),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &OvertSarsaParams {
        &self.params
    }

    /// The eligibility traces left after the last update (cleared when a trial starts).
    pub fn traces(&self) -> &[Trace] {
        self.traces.as_slice()
    }

    /// The action-value table, for presetting values (tests, warm starts).
    pub fn table_mut(&mut self) -> &mut QTable {
        &mut self.table
    }

    /// `V_I(s)`: the largest action value of `s` over the overt actions.
    pub fn state_value(&self, state: InternalState) -> f64 {
        self.table.max_over(state, 0..self.n_overt)
    }
}

impl OvertArchitecture for OvertSarsa {
    fn overt_settings(&self) -> OvertSettings {
        let p = &self.params;
        OvertSettings {
            n_overt: self.n_overt,
            gamma: p.gamma,
            p: p.p,
            ties: p.ties,
            truncation: p.truncation,
            restore_view: p.restore_view,
            cycle: CycleSettings {
                n_overt: self.n_overt,
                n_perceptual_actions: self.n_perceptual,
                length: p.cycle_length,
                p_prime: p.p_prime,
                alpha: p.alpha,
                ties: p.ties,
                keep_snapshots: p.restore_view == RestoreView::LionsView,
                learn: true,
            },
        }
    }

    /// The action values, with `V_I` over the overt actions (the lion's).
    #[inline(always)]
    fn cycle_parts(&mut self) -> (&mut QTable, impl Fn(&QTable, Located) -> f64) {
        let value = max_value(0..self.n_overt);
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
        self.table.max_at(at, 0..self.n_overt)
    }
}

impl Learner for OvertSarsa {
    /// One trial of the overt cycle; a greedy trial follows both policies (p = p' = 1) and
    /// updates nothing.
    fn run_trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: TrialLimits,
        rng: &mut R,
        report: &mut TrialReport,
        mode: TrialMode,
    ) {
        report.clear();
        self.traces.clear();
        let settings = self.overt_settings().in_mode(mode);
        let rule = {
            let p = &self.params;
            TraceRule::new(p.alpha, p.gamma, p.lambda, p.min_trace)
        };
        let mut views: Vec<View<E::Snapshot>> = Vec::with_capacity(8);
        let mut next_views: Vec<View<E::Snapshot>> = Vec::with_capacity(8);
        // The Perceptual Cycle gives S_0, and the first decision is taken among it.
        self.perceive(env, rng, report, &mut views, settings.cycle);
        let mut decision = overt_decision(&*self, &views, &settings, rng);
        trace_decision(&*self, &views, &decision, report);
        loop {
            let step = report.steps;
            let (chosen, action) = (views[decision.view].state, decision.action);
            let feedback = execute_decision(env, &views, &decision, &settings, rng, report);
            let end = limits.end(feedback.goal, report);
            let target = Target::after(end, settings.truncation, mode);
            // The next decision (s', a') among S_{t+1}: taken if the trial goes on, and the one a
            // truncation bootstraps from; made before the update, as in the flat Sarsa(λ).
            let next = if target.needs_next(end) {
                self.perceive(env, rng, report, &mut next_views, settings.cycle);
                let d = overt_decision(&*self, &next_views, &settings, rng);
                trace_decision(&*self, &next_views, &d, report);
                Some(d)
            } else {
                None
            };
            let next_value =
                || next.map_or(0.0, |d| self.table.get(next_views[d.view].state, d.action));
            if let Some(target) = target.value(feedback.reward, settings.gamma, next_value) {
                let error = self
                    .traces
                    .learn(&mut self.table, chosen, action, target, rule);
                report.overt_update(UpdateEvent {
                    step,
                    state: chosen,
                    action,
                    error,
                    suppressed: false,
                });
            }
            if report.finish(end) {
                return;
            }
            std::mem::swap(&mut views, &mut next_views);
            decision = next.expect("a trial that goes on has its next decision");
        }
    }

    fn table(&self) -> Option<&QTable> {
        Some(&self.table)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{TieBreak, Truncation};
    use crate::report::TraceEvent;
    use crate::test_env::{close, seen, Looking};
    use crate::{Lion, LionParams};
    use rand::SeedableRng;

    const OVERT: InternalAction = InternalAction(0);
    const LOOK: InternalAction = InternalAction(1);

    /// p = p' = 1, one perceptual action per cycle (so `S_t` = {view 10, view 11}), ties to the
    /// first, values 0, no trace dropped.
    fn greedy(alpha: f64, gamma: f64, lambda: f64) -> OvertSarsaParams {
        OvertSarsaParams {
            alpha,
            gamma,
            lambda,
            p: 1.0,
            p_prime: 1.0,
            cycle_length: 1,
            initial_value: 0.0,
            ties: TieBreak::First,
            truncation: Truncation::Bootstrap,
            restore_view: RestoreView::LionsView,
            min_trace: 0.0,
        }
    }

    fn limits() -> TrialLimits {
        TrialLimits {
            n_quit: 100,
            max_actions: 1000,
        }
    }

    fn trial(sarsa: &mut OvertSarsa, env: &mut Looking, seed: u64) -> TrialReport {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        let mut report = TrialReport::default();
        env.reset();
        sarsa.run_trial(env, limits(), &mut rng, &mut report, TrialMode::Learn);
        report
    }

    /// Worlds 0 → 1 → 0 → goal (reward 10), α = 0.5, γ = 0.9, λ = 0.5 (γλ = 0.45), values 0: every
    /// decision is the first pair, (view 10, overt), A = (0,10) and B = (1,10). The first two
    /// errors are 0; at the goal δ = 10. By then e(B) has decayed once (0.45) and e(A), chosen
    /// again, is replaced by 1, not incremented to 1 + 0.45² = 1.2025: Q(A) = 0.5·10·1 = 5,
    /// Q(B) = 0.5·10·0.45 = 2.25. The views 11, never chosen, keep their overt values.
    #[test]
    fn a_trace_decays_by_gamma_lambda_and_is_replaced_on_revisit() {
        let mut sarsa = OvertSarsa::new(greedy(0.5, 0.9, 0.5), 1, 1).unwrap();
        let mut env = Looking::new(&[0, 1, 0], 10.0, 1);
        let report = trial(&mut sarsa, &mut env, 1);
        assert!(report.solved);
        assert_eq!((report.steps, report.perceptual_actions), (3, 3));
        let (a, b) = (seen(0, 10), seen(1, 10));
        let t = sarsa.table().unwrap();
        assert!(close(t.get(a, OVERT), 5.0));
        assert!(close(t.get(b, OVERT), 2.25));
        assert_eq!(t.get(seen(0, 11), OVERT), 0.0);
        assert_eq!(t.get(seen(1, 11), OVERT), 0.0);
        let e: Vec<(InternalState, f64)> = sarsa
            .traces()
            .iter()
            .map(|t| (t.state, t.eligibility))
            .collect();
        assert_eq!(e.len(), 2);
        assert!(e.iter().any(|&(s, v)| s == b && close(v, 0.2025)));
        assert!(e.iter().any(|&(s, v)| s == a && close(v, 0.45)));
        let updates: Vec<_> = report.updates.iter().map(|u| (u.step, u.state)).collect();
        assert_eq!(updates, [(0, a), (1, b), (2, a)]);
        assert_eq!(
            report.updates.iter().map(|u| u.error).collect::<Vec<_>>(),
            [0.0, 0.0, 10.0]
        );
        assert!(report.updates.iter().all(|u| !u.suppressed));
    }

    /// λ = 0, α = 0.5, γ = 0.5, worlds 0 → 1 → goal (reward 100). Preset overt values: (0,10) 20,
    /// (0,11) 40, (1,10) 0, (1,11) 30. World 0's perceptual cycle (the lion's): Q((0,10), look)
    /// = 0 + 0.5·(V_I(0,11) − 0) = 20; the decision is (0,11), the larger. World 1's: Q((1,10),
    /// look) = 0.5·30 = 15, next decision (1,11). δ₀ = 0 + 0.5·30 − 40 = −25 moves only (0,11),
    /// to 27.5 (no suppression; the lion would reset it to 0 and move (0,10) by α'); at the goal
    /// δ₁ = 100 − 30 = 70 moves only (1,11), to 65 (λ = 0: no trace of (0,11) is left).
    #[test]
    fn lambda_zero_is_one_step_sarsa_on_the_chosen_view_and_perception_is_the_lions() {
        let preset = [
            (seen(0, 10), 20.0),
            (seen(0, 11), 40.0),
            (seen(1, 10), 0.0),
            (seen(1, 11), 30.0),
        ];
        let mut sarsa = OvertSarsa::new(greedy(0.5, 0.5, 0.0), 1, 1).unwrap();
        for (s, q) in preset {
            sarsa.table_mut().set(s, OVERT, q);
        }
        let mut env = Looking::new(&[0, 1], 100.0, 1);
        let report = trial(&mut sarsa, &mut env, 1);
        let t = sarsa.table().unwrap();
        assert!(close(t.get(seen(0, 11), OVERT), 27.5));
        assert!(close(t.get(seen(1, 11), OVERT), 65.0));
        assert_eq!(t.get(seen(0, 10), OVERT), 20.0, "not chosen: not updated");
        assert_eq!(t.get(seen(1, 10), OVERT), 0.0);
        assert!(close(t.get(seen(0, 10), LOOK), 20.0));
        assert!(close(t.get(seen(1, 10), LOOK), 15.0));
        assert!(sarsa.traces().is_empty(), "γλ = 0 drops every trace");
        let errors: Vec<_> = report.updates.iter().map(|u| (u.state, u.error)).collect();
        assert_eq!(errors, [(seen(0, 11), -25.0), (seen(1, 11), 70.0)]);

        // The lion with the same α, γ, p, p', n and preset: the same perceptual values after the
        // same trial (its overt update differs: (0,11) suppressed to 0).
        let mut lion = Lion::new(
            LionParams {
                alpha: 0.5,
                gamma: 0.5,
                p: 1.0,
                p_prime: 1.0,
                cycle_length: 1,
                ties: TieBreak::First,
                restore_view: RestoreView::LionsView,
                ..LionParams::default()
            },
            1,
            1,
        )
        .unwrap();
        for (s, q) in preset {
            lion.table_mut().set(s, OVERT, q);
        }
        env.reset();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let mut lion_report = TrialReport::default();
        lion.run_trial(
            &mut env,
            limits(),
            &mut rng,
            &mut lion_report,
            TrialMode::Learn,
        );
        let l = lion.table().unwrap();
        for w in [0, 1] {
            assert_eq!(l.get(seen(w, 10), LOOK), t.get(seen(w, 10), LOOK));
        }
        assert_eq!(l.get(seen(0, 11), OVERT), 0.0);
    }

    /// A shadow learner written out from the definition (the lion's perceptual update for every
    /// perceptual action of the trace, the traced Sarsa(λ) update of each chosen pair toward the
    /// next chosen pair), replayed on the trace of 40 exploring trials with random ties, two overt
    /// actions and revisited worlds, gives the same errors and the same table, for λ = 0 and 0.7.
    #[test]
    fn an_exploring_run_is_the_definition_written_out() {
        for lambda in [0.0, 0.7] {
            let params = OvertSarsaParams {
                alpha: 0.3,
                gamma: 0.8,
                lambda,
                p: 0.6,
                p_prime: 0.6,
                cycle_length: 2,
                min_trace: 0.0,
                ..OvertSarsaParams::default()
            };
            let mut sarsa = OvertSarsa::new(params, 2, 1).unwrap();
            let mut shadow = QTable::new(3, 0.0);
            let mut env = Looking::new(&[0, 1, 2, 1, 0, 3], 10.0, 2);
            let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
            let mut report = TrialReport {
                record_trace: true,
                ..TrialReport::default()
            };
            let mut states = std::collections::BTreeSet::new();
            let mut n_updates = 0;
            for _ in 0..40 {
                env.reset();
                sarsa.run_trial(&mut env, limits(), &mut rng, &mut report, TrialMode::Learn);
                assert!(report.solved);
                let mut decisions = Vec::new();
                let mut traces: Vec<(InternalState, InternalAction, f64)> = Vec::new();
                for event in &report.trace {
                    match *event {
                        TraceEvent::Perceptual { from, action, to } => {
                            let v = (0..2)
                                .map(|a| shadow.get(to, InternalAction(a)))
                                .fold(f64::NEG_INFINITY, f64::max);
                            let q = shadow.get(from, action);
                            shadow.set(from, action, q + params.alpha * (v - q));
                            states.extend([from, to]);
                        }
                        TraceEvent::Overt { lion, .. } => decisions.push(lion),
                        TraceEvent::Update(u) => {
                            let (x, a) = decisions[u.step as usize];
                            assert_eq!((u.state, u.action), (x, a));
                            let target = match decisions.get(u.step as usize + 1) {
                                Some(&(x2, a2)) => params.gamma * shadow.get(x2, a2),
                                None => 10.0,
                            };
                            let delta = target - shadow.get(x, a);
                            assert!((delta - u.error).abs() < 1e-9, "{delta} {}", u.error);
                            traces.retain(|t| t.0 != x);
                            traces.push((x, a, 1.0));
                            for &(s, b, e) in &traces {
                                let q = shadow.get(s, b);
                                shadow.set(s, b, q + params.alpha * delta * e);
                            }
                            for t in &mut traces {
                                t.2 *= params.gamma * lambda;
                            }
                            traces.retain(|t| t.2 > 0.0);
                            n_updates += 1;
                        }
                    }
                }
                assert_eq!(decisions.len(), report.steps as usize);
            }
            assert!(n_updates >= 240);
            let t = sarsa.table().unwrap();
            for &s in &states {
                for a in 0..3 {
                    let a = InternalAction(a);
                    assert!((t.get(s, a) - shadow.get(s, a)).abs() < 1e-9, "{s:?} {a:?}");
                }
            }
            assert!(states.len() >= 8, "both views of every world were seen");
        }
    }

    /// A greedy trial follows the policy decision and changes nothing; a truncation under `skip`
    /// updates nothing and under `zero` moves the last decision toward r alone.
    #[test]
    fn a_greedy_trial_learns_nothing_and_truncations_follow_the_rule() {
        let mut sarsa = OvertSarsa::new(greedy(0.5, 0.9, 0.5), 1, 1).unwrap();
        sarsa.table_mut().set(seen(0, 11), OVERT, 8.0);
        let mut env = Looking::new(&[0, 1], 10.0, 1);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(2);
        let mut report = TrialReport::default();
        let before = sarsa.table().unwrap().entries().len();
        sarsa.run_trial(&mut env, limits(), &mut rng, &mut report, TrialMode::Greedy);
        assert!(report.solved && report.updates.is_empty());
        assert_eq!(sarsa.table().unwrap().entries().len(), before);
        assert_eq!(sarsa.table().unwrap().get(seen(0, 10), LOOK), 0.0);
        let one_step = TrialLimits {
            n_quit: 1,
            max_actions: 1000,
        };
        for (truncation, expected) in [(Truncation::Skip, 8.0), (Truncation::Zero, 4.0)] {
            let mut sarsa = OvertSarsa::new(
                OvertSarsaParams {
                    truncation,
                    ..greedy(0.5, 0.9, 0.5)
                },
                1,
                1,
            )
            .unwrap();
            sarsa.table_mut().set(seen(0, 11), OVERT, 8.0);
            env.reset();
            sarsa.run_trial(&mut env, one_step, &mut rng, &mut report, TrialMode::Learn);
            assert!(!report.solved && report.steps == 1);
            let q = sarsa.table().unwrap().get(seen(0, 11), OVERT);
            assert!(close(q, expected), "{truncation:?}: {q}");
        }
    }
}
