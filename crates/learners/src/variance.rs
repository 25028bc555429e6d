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
    run_overt_cycle, CycleSettings, OvertArchitecture, OvertCycle, OvertSettings, Scores, View,
};
use crate::params::{ParamError, RestoreView, Spread, VarianceParams};
use crate::report::{TrialLimits, TrialReport, UpdateEvent};
use crate::table::{max_of, Located, QTable};
use crate::{Learner, TrialMode};
use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;

/// The variance-subtraction learner.
///
/// The means live in a [`QTable`] (overt and perceptual actions); the other statistics of the
/// overt decisions live beside it, in rows with the mean table's row indices, so that one row
/// lookup gives a state's means, variances, sample counts and strengths. Strengths are kept, not
/// recomputed at every read: the statistics of an overt decision change only in its update.
#[derive(Clone, Debug)]
pub struct VarianceSubtraction {
    params: VarianceParams,
    mean: QTable,
    /// Per row of `mean`: the strength, the running variance and the sample count of each overt
    /// action, `n_overt` of each ([`Stats`]); rows past its end hold zeros (no sample yet).
    stats: Vec<f64>,
    n_overt: usize,
    n_perceptual: usize,
}

/// Where the statistics of row `row` start in [`VarianceSubtraction::stats`], and their kinds.
#[derive(Clone, Copy)]
struct Stats {
    n_overt: usize,
}

impl Stats {
    /// Values per row: strength, variance and count of each overt action.
    #[inline]
    fn width(self) -> usize {
        3 * self.n_overt
    }
    /// The strengths of a row's overt actions (zeros if the row has no statistics).
    #[inline]
    fn strengths(self, stats: &[f64], row: Option<u32>) -> Option<&[f64]> {
        let start = row? as usize * self.width();
        stats.get(start..start + self.n_overt)
    }
}

/// `mean − k·spread` for one decision.
fn strength(params: &VarianceParams, mean: f64, variance: f64) -> f64 {
    let spread = match params.spread {
        Spread::Std => variance.max(0.0).sqrt(),
        Spread::Variance => variance,
    };
    mean - params.k * spread
}

/// `V_I(s)`: the largest strength over the overt actions, from `s`'s strengths (`None`: no
/// statistics yet, so every strength is that of mean 0 and variance 0, which is 0).
#[inline]
fn best_strength(strengths: Option<&[f64]>) -> f64 {
    // Strengths are finite and never −0 (means start at a first sample r + γ·V, which is not
    // −0), so a plain comparison gives what `f64::max` gave.
    strengths.map_or(0.0, max_of)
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
        crate::params::check_actions(n_overt, n_perceptual)?;
        Ok(Self {
            params,
            mean: QTable::new(n_overt + n_perceptual, 0.0),
            stats: Vec::new(),
            n_overt,
            n_perceptual,
        })
    }

    fn layout(&self) -> Stats {
        Stats {
            n_overt: self.n_overt,
        }
    }

    /// The statistics row of mean-table row `row`, grown with zeros if new.
    #[inline]
    fn stats_mut(&mut self, row: u32) -> &mut [f64] {
        let width = self.layout().width();
        let start = row as usize * width;
        if self.stats.len() < start + width {
            self.stats.resize(start + width, 0.0);
        }
        &mut self.stats[start..start + width]
    }

    /// The running variance of a decision (0 if it has no sample, or is perceptual).
    pub fn variance(&self, state: InternalState, action: InternalAction) -> f64 {
        let width = self.layout().width();
        match self.mean.row_index(state) {
            Some(r) if action.index() < self.n_overt => self
                .stats
                .get(r as usize * width + self.n_overt + action.index())
                .copied()
                .unwrap_or(0.0),
            _ => 0.0,
        }
    }

    /// The ranking value `mean − k·spread` of a decision.
    pub fn strength(&self, state: InternalState, action: InternalAction) -> f64 {
        strength(
            &self.params,
            self.mean.get(state, action),
            self.variance(state, action),
        )
    }

    /// `V_I(s) = max` over overt actions of the strength.
    pub fn state_value(&self, state: InternalState) -> f64 {
        best_strength(
            self.layout()
                .strengths(&self.stats, self.mean.row_index(state)),
        )
    }

    /// Sets the running mean and variance of an overt decision (tests, warm starts).
    ///
    /// # Panics
    /// For a perceptual action (variance subtraction keeps no variance for those).
    pub fn preset(
        &mut self,
        state: InternalState,
        action: InternalAction,
        mean: f64,
        variance: f64,
    ) {
        let a = action.index();
        assert!(
            a < self.n_overt,
            "statistics are kept for overt actions only"
        );
        let n_overt = self.n_overt;
        let row = self.mean.row_index_mut(state);
        self.mean.values_mut(row)[a] = mean;
        let s = strength(&self.params, mean, variance);
        let stats = self.stats_mut(row);
        stats[n_overt + a] = variance;
        stats[a] = s;
    }
}

impl OvertArchitecture for VarianceSubtraction {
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

    /// The mean table, with views ranked by `V_I = max_a strength`.
    #[inline(always)]
    fn cycle_parts(&mut self) -> (&mut QTable, impl Fn(&QTable, Located) -> f64) {
        let (layout, stats) = (self.layout(), &self.stats);
        let value =
            move |_: &QTable, at: Located| best_strength(layout.strengths(stats, at.row_index()));
        (&mut self.mean, value)
    }

    #[inline(always)]
    fn scores(&self, at: Located) -> Scores<'_> {
        // A view without statistics: mean 0 and variance 0, strength 0 for every action.
        Scores::or_uniform(
            self.layout()
                .strengths(&self.stats, self.mean.row_index_at(at)),
            0.0,
        )
    }

    #[inline(always)]
    fn score(&self, at: Located, action: InternalAction) -> f64 {
        self.strength(at.state, action)
    }

    #[inline(always)]
    fn value(&self, at: Located) -> f64 {
        best_strength(
            self.layout()
                .strengths(&self.stats, self.mean.row_index_at(at)),
        )
    }
}

impl OvertCycle for VarianceSubtraction {
    /// The chosen view's statistics move at α, the other views' at α', toward `target`.
    fn update<S>(
        &mut self,
        step: u32,
        at: Located,
        action: InternalAction,
        views: &[View<S>],
        target: f64,
        report: &mut TrialReport,
    ) {
        let chosen = at.state;
        let mut error = 0.0;
        let (a, n_overt) = (action.index(), self.n_overt);
        for v in views {
            let alpha = if v.state == chosen {
                self.params.alpha
            } else {
                self.params.alpha_prime
            };
            let row = self.mean.row_index_mut_at(v.at());
            let mut m = self.mean.values_mut(row)[a];
            let params = self.params;
            let stats = self.stats_mut(row);
            let (mut var, n) = (stats[n_overt + a], stats[2 * n_overt + a]);
            let d = if n == 0.0 {
                let d = target - m;
                m = target;
                var = 0.0;
                d
            } else {
                update_stats(&mut m, &mut var, target, alpha)
            };
            stats[2 * n_overt + a] = n + 1.0;
            stats[n_overt + a] = var;
            stats[a] = strength(&params, m, var);
            if v.state == chosen {
                error = d;
            }
            self.mean.values_mut(row)[a] = m;
        }
        report.overt_update(UpdateEvent {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_statistics_beside_the_mean_table_follow_the_update_rule() {
        // α = 0.5, α' = 0.25, k = 1, standard deviation; views 3 (chosen) and 9, overt action 1.
        let params = VarianceParams {
            alpha: 0.5,
            alpha_prime: 0.25,
            k: 1.0,
            spread: Spread::Std,
            ..VarianceParams::default()
        };
        let mut vs = VarianceSubtraction::new(params, 2, 1).unwrap();
        let views = [3, 9].map(|s| View::<()>::of(InternalState(s)));
        let mut report = TrialReport::default();
        let (s3, s9, a) = (InternalState(3), InternalState(9), InternalAction(1));
        // First sample y = 10: mean 10, variance 0 in both views, error 10 − 0.
        vs.update(0, views[0].at(), a, &views, 10.0, &mut report);
        assert_eq!((vs.mean.get(s3, a), vs.variance(s3, a)), (10.0, 0.0));
        assert_eq!((vs.mean.get(s9, a), vs.variance(s9, a)), (10.0, 0.0));
        assert_eq!(report.updates[0].error, 10.0);
        // Second sample y = 2: d = −8. View 3 at α = 0.5: mean 6, var 0.5·(0 + 0.5·64) = 16,
        // strength 6 − 4 = 2. View 9 at α' = 0.25: mean 8, var 0.75·(0.25·64) = 12.
        vs.update(1, views[0].at(), a, &views, 2.0, &mut report);
        assert_eq!((vs.mean.get(s3, a), vs.variance(s3, a)), (6.0, 16.0));
        assert_eq!(vs.strength(s3, a), 2.0);
        assert_eq!((vs.mean.get(s9, a), vs.variance(s9, a)), (8.0, 12.0));
        assert_eq!(report.updates[1].error, -8.0);
        // V_I is the best strength over the overt actions; the untried action 0 has strength 0.
        assert_eq!(vs.state_value(s3), 2.0);
        let Scores::Row(scores) = vs.scores(views[0].at()) else {
            panic!("a view with statistics has its row of strengths")
        };
        assert_eq!(scores, [0.0, 2.0]);
        assert_eq!(vs.state_value(InternalState(4)), 0.0, "an unseen state");
        assert_eq!(
            vs.variance(s3, InternalAction(2)),
            0.0,
            "a perceptual action"
        );
    }
}
