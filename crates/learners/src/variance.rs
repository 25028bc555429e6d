//! Variance subtraction (paper Section 4.3, after Grefenstette's SAMUEL): the overt/perceptual
//! architecture of Figure 7 without the lion's suppression. Each overt decision keeps running
//! (exponentially weighted) estimates of the mean and variance of its 1-step return
//! `r + γ·V_E(x')`, and decisions are ranked by `mean − k·spread`, spread the standard deviation
//! or the variance.
//!
//! Updates: a decision's first sample sets `mean = y`, `var = 0` (so an untried decision is not
//! mistaken for a wildly varying one); later ones, with `d = y − mean`, set `mean += α·d` and
//! `var = (1 − α)·(var + α·d²)` (the exponentially weighted variance). The best view for the
//! executed action is updated at α, the other views at α'; perceptual decisions are updated as in
//! the lion algorithm, toward `V_I(s') = max_a strength`. Untried decisions have strength 0.

use crate::cycle::{
    perceptual_cycle, run_overt_cycle, CycleSettings, OvertCycle, OvertSettings, View,
};
use crate::params::{ParamError, RestoreView, Spread, VarianceParams};
use crate::report::{TrialLimits, TrialReport, UpdateEvent};
use crate::table::QTable;
use crate::{Learner, TrialMode};
use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;

/// The variance-subtraction learner.
#[derive(Clone, Debug)]
pub struct VarianceSubtraction {
    params: VarianceParams,
    mean: QTable,
    variance: QTable,
    samples: QTable,
    n_overt: usize,
    n_perceptual: usize,
}

/// `mean − k·spread` for one decision.
fn strength(params: &VarianceParams, mean: f64, variance: f64) -> f64 {
    let spread = match params.spread {
        Spread::Std => variance.max(0.0).sqrt(),
        Spread::Variance => variance,
    };
    mean - params.k * spread
}

/// `V_I(s)`: the largest strength over the `n_overt` overt actions, from `s`'s rows of the mean
/// and variance tables (`None`: no row, so every statistic is the tables' initial 0).
fn best_strength(
    params: &VarianceParams,
    n_overt: usize,
    means: Option<&[f64]>,
    variances: Option<&[f64]>,
) -> f64 {
    (0..n_overt)
        .map(|a| {
            let (m, v) = (means.map_or(0.0, |r| r[a]), variances.map_or(0.0, |r| r[a]));
            strength(params, m, v)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// One running-statistics update toward the return sample `y`; returns `y − mean` before it.
pub fn update_stats(mean: &mut f64, variance: &mut f64, y: f64, alpha: f64) -> f64 {
    let d = y - *mean;
    *mean += alpha * d;
    *variance = (1.0 - alpha) * (*variance + alpha * d * d);
    d
}

impl VarianceSubtraction {
    /// A learner for `n_overt` overt and `n_perceptual` perceptual actions; parameters checked here.
    pub fn new(
        params: VarianceParams,
        n_overt: usize,
        n_perceptual: usize,
    ) -> Result<Self, ParamError> {
        params.check()?;
        Ok(Self {
            params,
            mean: QTable::new(n_overt + n_perceptual, 0.0),
            variance: QTable::new(n_overt + n_perceptual, 0.0),
            samples: QTable::new(n_overt + n_perceptual, 0.0),
            n_overt,
            n_perceptual,
        })
    }

    /// The ranking value `mean − k·spread` of a decision.
    pub fn strength(&self, state: InternalState, action: InternalAction) -> f64 {
        strength(
            &self.params,
            self.mean.get(state, action),
            self.variance.get(state, action),
        )
    }

    /// `V_I(s) = max` over overt actions of the strength.
    pub fn state_value(&self, state: InternalState) -> f64 {
        best_strength(
            &self.params,
            self.n_overt,
            self.mean.row(state),
            self.variance.row(state),
        )
    }

    /// Sets the running mean and variance of a decision (tests, warm starts).
    pub fn preset(
        &mut self,
        state: InternalState,
        action: InternalAction,
        mean: f64,
        variance: f64,
    ) {
        self.mean.set(state, action, mean);
        self.variance.set(state, action, variance);
    }

    /// The running variance table (for inspection).
    pub fn variance_table(&self) -> &QTable {
        &self.variance
    }
}

impl OvertCycle for VarianceSubtraction {
    fn overt_settings(&self) -> OvertSettings {
        let p = &self.params;
        OvertSettings {
            n_overt: self.n_overt,
            gamma: p.gamma,
            p: p.p,
            ties: p.ties,
            truncation: p.truncation,
            restore_view: RestoreView::Off,
            cycle: CycleSettings {
                n_overt: self.n_overt,
                n_perceptual_actions: self.n_perceptual,
                length: p.cycle_length,
                p_prime: p.p_prime,
                alpha: p.alpha,
                ties: p.ties,
                keep_snapshots: false,
                learn: true,
            },
        }
    }

    /// The Perceptual Cycle of Figure 7, ranking views by `V_I = max_a strength`.
    fn perceive<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        rng: &mut R,
        report: &mut TrialReport,
        views: &mut Vec<View<E::Snapshot>>,
        settings: CycleSettings,
    ) {
        let (params, variance, n_overt) = (self.params, &self.variance, self.n_overt);
        perceptual_cycle(
            &mut self.mean,
            |mean: &QTable, at| {
                best_strength(
                    &params,
                    n_overt,
                    mean.located_row(at),
                    variance.row(at.state),
                )
            },
            settings,
            env,
            rng,
            report,
            views,
        );
    }

    fn scores(&self, state: InternalState, out: &mut [f64]) {
        for (a, q) in out.iter_mut().enumerate() {
            *q = self.strength(state, InternalAction(a as u8));
        }
    }

    fn score(&self, state: InternalState, action: InternalAction) -> f64 {
        self.strength(state, action)
    }

    fn value(&self, state: InternalState) -> f64 {
        self.state_value(state)
    }

    /// The chosen view's statistics move at α, the other views' at α', toward `target`.
    fn update<S>(
        &mut self,
        step: u32,
        chosen: InternalState,
        action: InternalAction,
        views: &[View<S>],
        target: f64,
        report: &mut TrialReport,
    ) {
        let mut error = 0.0;
        for v in views {
            let alpha = if v.state == chosen {
                self.params.alpha
            } else {
                self.params.alpha_prime
            };
            let mut m = self.mean.get(v.state, action);
            let mut var = self.variance.get(v.state, action);
            let n = self.samples.get(v.state, action);
            let d = if n == 0.0 {
                let d = target - m;
                m = target;
                var = 0.0;
                d
            } else {
                update_stats(&mut m, &mut var, target, alpha)
            };
            self.samples.set(v.state, action, n + 1.0);
            if v.state == chosen {
                error = d;
            }
            self.mean.set(v.state, action, m);
            self.variance.set(v.state, action, var);
        }
        report.updates.push(UpdateEvent {
            step,
            state: chosen,
            action,
            error,
            suppressed: false,
        });
    }
}

impl Learner for VarianceSubtraction {
    fn run_trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: TrialLimits,
        rng: &mut R,
        report: &mut TrialReport,
        mode: TrialMode,
    ) {
        run_overt_cycle(self, env, limits, rng, report, mode)
    }

    fn table(&self) -> Option<&QTable> {
        Some(&self.mean)
    }
}
