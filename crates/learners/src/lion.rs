//! The lion algorithm (paper Section 4, Figure 7): an overt cycle with an embedded perceptual
//! cycle, the lion (Equation 18), suppression of overestimating lions, the non-lion update at α',
//! and the perceptual update `Q(s, pa) += α(V_I(s') − Q(s, pa))`.
//!
//! With `Suppression::Off` this is the ablation "lion architecture without suppression".

use crate::cycle::{
    best_view, perceptual_cycle, policy_decision, world_value, CycleSettings, View,
};
use crate::params::{LionParams, NonLionError, ParamError, Suppression, Truncation, ValueOver};
use crate::report::{TraceEvent, TrialLimits, TrialReport, UpdateEvent};
use crate::table::QTable;
use crate::Learner;
use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;

/// The lion learner.
#[derive(Clone, Debug)]
pub struct Lion {
    params: LionParams,
    table: QTable,
    n_overt: usize,
    n_perceptual: usize,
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
        Ok(Self {
            params,
            table: QTable::new(n_overt + n_perceptual, params.initial_value),
            n_overt,
            n_perceptual,
        })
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

    fn cycle_settings(&self) -> CycleSettings {
        CycleSettings {
            n_overt: self.n_overt,
            n_perceptual_actions: self.n_perceptual,
            length: self.params.n_perceptual,
            p_prime: self.params.p_prime,
            alpha: self.params.alpha,
            ties: self.params.ties,
            keep_snapshots: self.params.restore_view,
        }
    }

    fn value_range(&self) -> std::ops::Range<usize> {
        match self.params.value_over {
            ValueOver::Overt => 0..self.n_overt,
            ValueOver::All => 0..self.n_overt + self.n_perceptual,
        }
    }

    fn perceive<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        rng: &mut R,
        report: &mut TrialReport,
        views: &mut Vec<View<E::Snapshot>>,
    ) {
        let settings = self.cycle_settings();
        let range = self.value_range();
        perceptual_cycle(
            &mut self.table,
            |t: &QTable, s| t.max_over(s, range.clone()),
            settings,
            env,
            rng,
            report,
            views,
        );
    }

    fn world_value<S>(&self, views: &[View<S>]) -> f64 {
        world_value(views, |s| self.state_value(s))
    }

    /// Update-Overt-Q-Estimates (Figure 7) for the lion `(lion, action)` chosen among `views`,
    /// toward `target = r + γ·V_E` (or `r` at a goal).
    fn update<S>(
        &mut self,
        step: u32,
        lion: InternalState,
        action: InternalAction,
        views: &[View<S>],
        target: f64,
        report: &mut TrialReport,
    ) {
        let p = self.params;
        let q = self.table.get(lion, action);
        let error = target - q;
        let (new_q, suppressed) = match p.suppression {
            Suppression::Full if error < 0.0 => (0.0, true),
            Suppression::Threshold { threshold } if error < -threshold => (0.0, true),
            Suppression::Partial { fraction } if error < 0.0 => (fraction * target, true),
            _ => (q + p.alpha * error, false),
        };
        self.table.set(lion, action, new_q);
        if !suppressed || p.non_lions_when_suppressed {
            for v in views.iter().filter(|v| v.state != lion) {
                let cell = &mut self.table.row_mut(v.state)[action.index()];
                let e = match p.non_lion_error {
                    NonLionError::Lions => error,
                    NonLionError::Own => target - *cell,
                };
                *cell += p.alpha_prime * e;
            }
        }
        let event = UpdateEvent {
            step,
            state: lion,
            action,
            error,
            suppressed,
        };
        if report.record_trace {
            report.trace.push(TraceEvent::Update(event));
        }
        report.updates.push(event);
    }
}

impl Learner for Lion {
    fn run_trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: TrialLimits,
        rng: &mut R,
        report: &mut TrialReport,
    ) {
        report.clear();
        let gamma = self.params.gamma;
        let mut views: Vec<View<E::Snapshot>> = Vec::with_capacity(8);
        let mut next_views: Vec<View<E::Snapshot>> = Vec::with_capacity(8);
        self.perceive(env, rng, report, &mut views);
        loop {
            let step = report.steps;
            let table = &self.table;
            let initial = self.params.initial_value;
            let (policy_view, policy_action) = policy_decision(
                &views,
                self.n_overt,
                self.params.ties,
                |s, out| match table.row(s) {
                    Some(row) => out.copy_from_slice(&row[..out.len()]),
                    None => out.fill(initial),
                },
                rng,
            );
            let random = rng.random::<f64>() >= self.params.p;
            let action = if random {
                InternalAction(rng.random_range(0..self.n_overt) as u8)
            } else {
                policy_action
            };
            let lion_index = if random {
                best_view(
                    &views,
                    action,
                    self.params.ties,
                    |s, a| table.get(s, a),
                    rng,
                )
            } else {
                policy_view
            };
            let lion = views[lion_index].state;
            if report.record_trace {
                report.trace.push(TraceEvent::Overt {
                    views: views.iter().map(|v| v.state).collect(),
                    value_estimate: self.world_value(&views),
                    policy: (views[policy_view].state, policy_action),
                    random,
                    lion: (lion, action),
                    lion_value: self.table.get(lion, action),
                });
            }
            if self.params.restore_view {
                if let Some(s) = &views[lion_index].snapshot {
                    env.restore(s);
                }
            }
            let feedback = env.act(action, rng);
            report.steps += 1;
            if feedback.goal {
                report.solved = true;
                self.update(step, lion, action, &views, feedback.reward, report);
                return;
            }
            let out_of_time = report.steps >= limits.n_quit
                || report.steps + report.perceptual_actions >= limits.max_actions;
            if out_of_time {
                match self.params.truncation {
                    Truncation::Bootstrap => {
                        self.perceive(env, rng, report, &mut next_views);
                        let target = feedback.reward + gamma * self.world_value(&next_views);
                        self.update(step, lion, action, &views, target, report);
                    }
                    Truncation::Zero => {
                        self.update(step, lion, action, &views, feedback.reward, report)
                    }
                    Truncation::Skip => {}
                }
                return;
            }
            self.perceive(env, rng, report, &mut next_views);
            let target = feedback.reward + gamma * self.world_value(&next_views);
            self.update(step, lion, action, &views, target, report);
            std::mem::swap(&mut views, &mut next_views);
        }
    }

    fn table(&self) -> Option<&QTable> {
        Some(&self.table)
    }
}
