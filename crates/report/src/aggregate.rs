//! What the report reads from an experiment's records, kept as sums that one streaming pass over
//! `trials.csv` or `chain.csv` fills ([`BlocksAggregates`], [`ChainAggregates`], and the
//! comparison's per-run [`RunOutcomes`]): O(runs + trials)
//! numbers instead of O(runs × trials) records, so the report's memory does not grow with the
//! runs or the trials. Each estimate is the one the record-based functions of
//! [`crate::analysis`] (and [`summarize`]) compute from the records, with the same arithmetic in
//! the same order, so the numbers are bit for bit the same (tested below).
//!
//! [`summarize`]: deictic_experiments::records::summarize

use crate::analysis::{count_optimum, final_window, first_window};
use crate::compare::{RunStats, SUCCESS, SUCCESS_WINDOW};
use deictic_blocks::DifficultyClass;
use deictic_experiments::records::{Estimate, SummaryRow, TrialRecord, UpdateCounts};
use deictic_experiments::runner::ChainRecord;
use std::collections::BTreeMap;
use std::ops::Range;

/// The trial windows over which the report averages within each run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Window {
    /// The first trials ([`first_window`]).
    First,
    /// The end of training ([`final_window`]).
    Final,
    /// Every trial of the run.
    All,
}

impl Window {
    /// Every window, in the order of the per-run sums (`RunSums`).
    pub const EVERY: [Window; 3] = [Window::First, Window::Final, Window::All];

    /// The trials of the window in a run of `n_trials` trials (none if there are none).
    pub fn range(self, n_trials: u32) -> Range<u32> {
        if n_trials == 0 {
            return 0..0;
        }
        match self {
            Window::First => first_window(n_trials),
            Window::Final => final_window(n_trials),
            Window::All => 0..n_trials,
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// One run's sums over the trials of one [`Window`]. Groups are `all`, then the four classes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct RunSums {
    /// Trials, by group.
    trials: [u64; 5],
    /// Overt steps, by group.
    steps: [u64; 5],
    /// Trials not solved, by group.
    failures: [u64; 5],
    /// Optimal steps (search optimum) of every trial.
    optimal_steps: u64,
    /// [`count_optimum`] of every trial's class.
    count_optimum: u64,
    /// Overt updates, by class of the world state updated.
    updates: [u64; 4],
    /// Of those, the overestimations.
    overestimates: [u64; 4],
}

impl RunSums {
    fn add(&mut self, r: &TrialRecord) {
        let failed = (!r.solved) as u64;
        for g in [0, 1 + r.class.index()] {
            self.trials[g] += 1;
            self.steps[g] += r.steps as u64;
            self.failures[g] += failed;
        }
        self.optimal_steps += r.optimal_steps as u64;
        self.count_optimum += count_optimum(r.class) as u64;
        for c in 0..4 {
            self.updates[c] += r.updates[c] as u64;
            self.overestimates[c] += r.overestimates[c] as u64;
        }
    }

    fn merge(&mut self, o: &RunSums) {
        for g in 0..5 {
            self.trials[g] += o.trials[g];
            self.steps[g] += o.steps[g];
            self.failures[g] += o.failures[g];
        }
        self.optimal_steps += o.optimal_steps;
        self.count_optimum += o.count_optimum;
        for c in 0..4 {
            self.updates[c] += o.updates[c];
            self.overestimates[c] += o.overestimates[c];
        }
    }
}

/// The sums at one trial index over every run: one summary row per group.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct TrialSums {
    /// Runs whose instance is in the group (`all`, then the classes).
    n: [u64; 5],
    steps: [u64; 5],
    steps_sq: [u64; 5],
    solved: [u64; 5],
    optimal_steps: [u64; 5],
    perceptual_actions: [u64; 5],
    /// By class of the world state updated, over every run at this trial.
    updates: [u64; 4],
    overestimates: [u64; 4],
    suppressions: [u64; 4],
    labelled: [u64; 4],
    inconsistent: [u64; 4],
}

impl TrialSums {
    fn add(&mut self, r: &TrialRecord) {
        for g in [0, 1 + r.class.index()] {
            self.n[g] += 1;
            self.steps[g] += r.steps as u64;
            self.steps_sq[g] += r.steps as u64 * r.steps as u64;
            self.solved[g] += r.solved as u64;
            self.optimal_steps[g] += r.optimal_steps as u64;
            self.perceptual_actions[g] += r.perceptual_actions as u64;
        }
        for c in 0..4 {
            self.updates[c] += r.updates[c] as u64;
            self.overestimates[c] += r.overestimates[c] as u64;
            self.suppressions[c] += r.suppressions[c] as u64;
            self.labelled[c] += r.labelled[c] as u64;
            self.inconsistent[c] += r.inconsistent[c] as u64;
        }
    }

    fn merge(&mut self, o: &TrialSums) {
        for g in 0..5 {
            self.n[g] += o.n[g];
            self.steps[g] += o.steps[g];
            self.steps_sq[g] += o.steps_sq[g];
            self.solved[g] += o.solved[g];
            self.optimal_steps[g] += o.optimal_steps[g];
            self.perceptual_actions[g] += o.perceptual_actions[g];
        }
        for c in 0..4 {
            self.updates[c] += o.updates[c];
            self.overestimates[c] += o.overestimates[c];
            self.suppressions[c] += o.suppressions[c];
            self.labelled[c] += o.labelled[c];
            self.inconsistent[c] += o.inconsistent[c];
        }
    }

    /// The summary row of group `group` (0 = `all`, then the classes) at `trial`: the row of
    /// [`summarize`](deictic_experiments::records::summarize). Its sums are of whole numbers,
    /// which `f64` holds exactly, so they equal the record-by-record `f64` sums.
    fn row(&self, trial: u32, group: usize) -> SummaryRow {
        let n = self.n[group] as u32;
        let steps = Estimate::from_sums(n, self.steps[group] as f64, self.steps_sq[group] as f64);
        let solved = self.solved[group] as f64;
        let success = Estimate::from_sums(n, solved, solved);
        let mean = |sum: u64| Estimate::from_sums(n, sum as f64, 0.0).mean;
        let in_group = |v: &[u64; 4]| -> u64 {
            if group == 0 {
                v.iter().sum()
            } else {
                v[group - 1]
            }
        };
        let counts = UpdateCounts {
            updates: in_group(&self.updates),
            overestimates: in_group(&self.overestimates),
            suppressions: in_group(&self.suppressions),
            labelled: in_group(&self.labelled),
            inconsistent: in_group(&self.inconsistent),
        };
        SummaryRow::from_parts(
            trial,
            group,
            steps,
            success,
            mean(self.optimal_steps[group]),
            mean(self.perceptual_actions[group]),
            counts,
        )
    }
}

/// What the report reads from a blocks experiment's trial records, filled one record at a time
/// ([`BlocksAggregates::add`], in any order): per trial index the sums of its summary rows, per
/// run its sums over each [`Window`], the steps of run 0 (Figure 10) and whether any update was
/// labelled by the consistency analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct BlocksAggregates {
    n_trials: u32,
    windows: [Range<u32>; 3],
    records: u64,
    by_trial: Vec<TrialSums>,
    /// Per run (in run order, as the record-based estimates take them), per [`Window`].
    runs: BTreeMap<u32, [RunSums; 3]>,
    run0_steps: Vec<u32>,
    labelled: bool,
}

impl BlocksAggregates {
    /// No records yet, of runs of `n_trials` trials (a record of a later trial is in no window
    /// and no summary row, as with [`summarize`](deictic_experiments::records::summarize)).
    pub fn new(n_trials: u32) -> Self {
        Self {
            n_trials,
            windows: Window::EVERY.map(|w| w.range(n_trials)),
            records: 0,
            by_trial: vec![TrialSums::default(); n_trials as usize],
            runs: BTreeMap::new(),
            run0_steps: Vec::new(),
            labelled: false,
        }
    }

    /// The aggregates of `records` (any order), of runs of `n_trials` trials.
    pub fn of(records: &[TrialRecord], n_trials: u32) -> Self {
        let mut a = Self::new(n_trials);
        for r in records {
            a.add(r);
        }
        a
    }

    /// Adds one record.
    pub fn add(&mut self, r: &TrialRecord) {
        self.records += 1;
        if let Some(t) = self.by_trial.get_mut(r.trial as usize) {
            t.add(r);
        }
        // Records come sorted by run: the run is nearly always the last one seen.
        let sums = match self.runs.last_entry() {
            Some(e) if *e.key() == r.run => e.into_mut(),
            _ => self.runs.entry(r.run).or_default(),
        };
        for (w, s) in self.windows.iter().zip(sums.iter_mut()) {
            if w.contains(&r.trial) {
                s.add(r);
            }
        }
        if r.run == 0 {
            self.run0_steps.push(r.steps);
        }
        self.labelled |= r.labelled.iter().any(|&n| n > 0);
    }

    /// Adds the aggregates of `other` (records of runs of as many trials), its runs renumbered
    /// by `offset`: the aggregates of both sets of records, `other`'s with `offset` added to
    /// their run numbers (pooling seeds, [`crate::seeds::pool`]).
    pub fn pool(&mut self, other: &BlocksAggregates, offset: u32) {
        assert_eq!(
            self.n_trials, other.n_trials,
            "pooled runs have as many trials"
        );
        self.records += other.records;
        for (t, o) in self.by_trial.iter_mut().zip(&other.by_trial) {
            t.merge(o);
        }
        for (run, sums) in &other.runs {
            let own = self.runs.entry(run + offset).or_default();
            for (s, o) in own.iter_mut().zip(sums) {
                s.merge(o);
            }
        }
        if offset == 0 {
            self.run0_steps.extend_from_slice(&other.run0_steps);
        }
        self.labelled |= other.labelled;
    }

    /// The number of records added.
    pub fn records(&self) -> u64 {
        self.records
    }

    /// The run numbers seen, in order.
    pub fn runs(&self) -> impl Iterator<Item = u32> + '_ {
        self.runs.keys().copied()
    }

    /// The steps of run 0's trials, in the order added (Figure 10).
    pub fn run0_steps(&self) -> &[u32] {
        &self.run0_steps
    }

    /// Whether any record has an update labelled by the consistency analysis.
    pub fn any_labelled(&self) -> bool {
        self.labelled
    }

    /// The summary rows: those of [`summarize`](deictic_experiments::records::summarize) on the
    /// records added.
    pub fn summary(&self) -> Vec<SummaryRow> {
        let mut rows = Vec::with_capacity(self.by_trial.len() * 5);
        for (trial, t) in self.by_trial.iter().enumerate() {
            rows.extend((0..5).map(|g| t.row(trial as u32, g)));
        }
        rows
    }

    /// The estimate across runs of a per-run value over `window`, in run order; `value` gives it
    /// from the run's sums, `None` for a run left out.
    fn across_runs(&self, window: Window, value: impl Fn(&RunSums) -> Option<f64>) -> Estimate {
        Estimate::of(
            self.runs
                .values()
                .filter_map(|sums| value(&sums[window.index()])),
        )
    }

    /// Per run, the mean of `total` over its trials in `window` (of class `class`, if given);
    /// across runs, leaving out runs without such a trial.
    fn mean_per_run(
        &self,
        window: Window,
        class: Option<DifficultyClass>,
        total: impl Fn(&RunSums) -> &[u64; 5],
    ) -> Estimate {
        let g = class.map_or(0, |c| 1 + c.index());
        self.across_runs(window, |s| {
            (s.trials[g] > 0).then(|| total(s)[g] as f64 / s.trials[g] as f64)
        })
    }

    /// Per run, `numerator / denominator` of its sums (runs whose denominator is 0 left out).
    fn ratio_per_run(&self, window: Window, ratio: impl Fn(&RunSums) -> (u64, u64)) -> Estimate {
        self.across_runs(window, |s| {
            let (num, den) = ratio(s);
            (den > 0).then(|| num as f64 / den as f64)
        })
    }

    /// Mean steps per trial over `window` (of class `class`, if given), per run, across runs:
    /// [`window_estimate`](crate::analysis::window_estimate) of the steps.
    pub fn steps(&self, window: Window, class: Option<DifficultyClass>) -> Estimate {
        self.mean_per_run(window, class, |s| &s.steps)
    }

    /// The fraction of trials not solved over `window` (of class `class`, if given), per run,
    /// across runs: [`window_estimate`](crate::analysis::window_estimate) of the failures.
    pub fn failure(&self, window: Window, class: Option<DifficultyClass>) -> Estimate {
        self.mean_per_run(window, class, |s| &s.failures)
    }

    /// [`ratio_to_optimal`](crate::analysis::ratio_to_optimal) over `window`.
    pub fn ratio_to_optimal(&self, window: Window) -> Estimate {
        self.ratio_per_run(window, |s| (s.steps[0], s.optimal_steps))
    }

    /// [`ratio_to_count_optimum`](crate::analysis::ratio_to_count_optimum) over `window`.
    pub fn ratio_to_count_optimum(&self, window: Window) -> Estimate {
        self.ratio_per_run(window, |s| (s.steps[0], s.count_optimum))
    }

    /// [`overestimation_estimate`](crate::analysis::overestimation_estimate) of `class` over
    /// `window`.
    pub fn overestimation(&self, window: Window, class: DifficultyClass) -> Estimate {
        let k = class.index();
        self.ratio_per_run(window, |s| (s.overestimates[k], s.updates[k]))
    }
}

/// One run's part of [`ChainAggregates`].
#[derive(Clone, Debug, PartialEq)]
struct ChainRun {
    /// The trial of the last record (the records of a run come in trial order).
    trial: u32,
    /// V_I along the trajectory after the run's first record of its last trial.
    values: Vec<f64>,
    /// Per trajectory step: trials, trials with the greedy action a_l (0), switches of it, and the
    /// greedy action after the last trial.
    greedy: Vec<(u64, u64, u64, u8)>,
}

/// What the report reads from a chain experiment's records, filled one record at a time
/// ([`ChainAggregates::add`]) in the order written (each run's records in trial order): per run,
/// V_I after its last trial and, per trajectory step, how often the greedy action was a_l and
/// how often it switched.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChainAggregates {
    /// Trajectory steps, from the first record.
    len: Option<usize>,
    runs: BTreeMap<u32, ChainRun>,
    /// A record came before an earlier trial of its run: these sums are not the records'.
    unordered: bool,
}

impl ChainAggregates {
    /// The aggregates of `records` in any order (sorted by run and trial first, ties kept in order).
    pub fn of(records: &[ChainRecord]) -> Self {
        let mut sorted: Vec<&ChainRecord> = records.iter().collect();
        sorted.sort_by_key(|r| (r.run, r.trial));
        let mut a = Self::default();
        for r in sorted {
            a.add(r);
        }
        a
    }

    /// Adds one record; a record of an earlier trial than its run's last one makes the aggregates
    /// [unordered](ChainAggregates::is_ordered).
    pub fn add(&mut self, r: &ChainRecord) {
        let len = *self.len.get_or_insert(r.values.len());
        let greedy_at = |t: usize| r.greedy.get(t).copied().unwrap_or(1);
        match self.runs.get_mut(&r.run) {
            None => {
                self.runs.insert(
                    r.run,
                    ChainRun {
                        trial: r.trial,
                        values: r.values.clone(),
                        greedy: (0..len)
                            .map(|t| {
                                let g = greedy_at(t);
                                (1, (g == 0) as u64, 0, g)
                            })
                            .collect(),
                    },
                );
            }
            Some(run) => {
                if r.trial < run.trial {
                    self.unordered = true;
                } else if r.trial > run.trial {
                    run.trial = r.trial;
                    run.values.clone_from(&r.values);
                }
                for (t, (trials, left, switches, last)) in run.greedy.iter_mut().enumerate() {
                    let g = greedy_at(t);
                    *trials += 1;
                    *left += (g == 0) as u64;
                    *switches += (g != *last) as u64;
                    *last = g;
                }
            }
        }
    }

    /// Whether every run's records came in trial order, so that these are the records'
    /// aggregates (a file as the toolkit writes it is).
    pub fn is_ordered(&self) -> bool {
        !self.unordered
    }

    /// [`chain_final_values`](crate::analysis::chain_final_values) of the records.
    pub fn final_values(&self) -> Vec<Estimate> {
        (0..self.len.unwrap_or(0))
            .map(|t| Estimate::of(self.runs.values().map(|r| r.values[t])))
            .collect()
    }

    /// [`chain_policy_instability`](crate::analysis::chain_policy_instability) of the records
    /// at trajectory step `t`.
    pub fn policy_instability(&self, t: usize) -> (Estimate, Estimate, Estimate) {
        // Past the trajectory the greedy action counts as a_r (1) throughout.
        let at = |r: &ChainRun| r.greedy.get(t).copied().unwrap_or((1, 0, 0, 1));
        let left = self.runs.values().map(|r| {
            let (trials, left, _, _) = at(r);
            left as f64 / trials.max(1) as f64
        });
        let switches = self.runs.values().map(|r| at(r).2 as f64);
        let ever = self.runs.values().map(|r| (at(r).1 > 0) as u8 as f64);
        (
            Estimate::of(left),
            Estimate::of(switches),
            Estimate::of(ever),
        )
    }
}

/// One run's part of [`RunOutcomes`]: its final-window sums and its trailing success window.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct RunOutcome {
    /// Records of the run seen.
    trials: u32,
    /// The trial of the last record.
    last_trial: u32,
    /// Overt steps of the trials in the final window.
    final_steps: u64,
    /// Of those trials, the ones not solved (not reached, on the chain).
    final_failures: u32,
    /// Trials in the final window.
    final_count: u32,
    /// The outcomes of the run's last [`SUCCESS_WINDOW`] trials, the latest in the lowest bit
    /// (1 = solved).
    recent: u128,
    /// The first trial count at which the trailing window reached [`SUCCESS`].
    first: Option<u32>,
}

/// The low [`SUCCESS_WINDOW`] bits of [`RunOutcome::recent`].
const RECENT_MASK: u128 = u128::MAX >> (128 - SUCCESS_WINDOW);
const _: () = assert!(SUCCESS_WINDOW >= 1 && SUCCESS_WINDOW <= 128);

/// What the comparison of learners ([`crate::compare`]) reads from an experiment's records,
/// filled one trial at a time in the order written ([`RunOutcomes::add`]) in the same pass as
/// [`BlocksAggregates`] or [`ChainAggregates`]: per run, the final window's steps and failures and
/// the trailing window of "trials to 90 % success" (the outcomes of its last
/// [`SUCCESS_WINDOW`] trials as bits), a few dozen bytes a run whatever its trials. The
/// statistics are those of [`run_stats`](crate::compare::run_stats) on the run's trials, provided
/// each run's records came in increasing trial order (a file as the toolkit writes it);
/// otherwise [`RunOutcomes::stats`] gives `None` and the comparison reads the records again.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunOutcomes {
    /// Trials per run (the config's).
    n_trials: u32,
    /// The final window of a run of `n_trials` trials.
    window: Range<u32>,
    runs: BTreeMap<u32, RunOutcome>,
    /// A run's record came after one of a later or the same trial.
    unordered: bool,
}

impl RunOutcomes {
    /// No trials yet, of runs of `n_trials` trials.
    pub fn new(n_trials: u32) -> Self {
        Self {
            n_trials,
            window: Window::Final.range(n_trials),
            ..Self::default()
        }
    }

    /// Adds one trial of run `run`: its index, overt steps and whether it was solved (for the
    /// chain, [`chain_trial_reached`](crate::compare::chain_trial_reached)).
    pub fn add(&mut self, run: u32, trial: u32, steps: u32, solved: bool) {
        // Records come sorted by run: the run is nearly always the last one seen.
        let o = match self.runs.last_entry() {
            Some(e) if *e.key() == run => e.into_mut(),
            _ => self.runs.entry(run).or_default(),
        };
        if o.trials > 0 && trial <= o.last_trial {
            self.unordered = true;
        }
        o.last_trial = trial;
        o.trials += 1;
        if self.window.contains(&trial) {
            o.final_steps += steps as u64;
            o.final_failures += (!solved) as u32;
            o.final_count += 1;
        }
        o.recent = ((o.recent << 1) | solved as u128) & RECENT_MASK;
        // A run of at least SUCCESS_WINDOW trials is scanned with the full window; a shorter
        // one's window is the whole run, checked once at its end (`stats`).
        if o.first.is_none() && o.trials >= SUCCESS_WINDOW && reaches(o.recent, SUCCESS_WINDOW) {
            o.first = Some(o.trials);
        }
    }

    /// Adds the outcomes of `other` (runs of as many trials), its runs renumbered by `offset`
    /// (as [`BlocksAggregates::pool`]).
    pub fn pool(&mut self, other: &RunOutcomes, offset: u32) {
        assert_eq!(
            self.n_trials, other.n_trials,
            "pooled runs have as many trials"
        );
        for (run, o) in &other.runs {
            if self.runs.insert(run + offset, *o).is_some() {
                // The same run twice: its trials came from two places, not in one order.
                self.unordered = true;
            }
        }
        self.unordered |= other.unordered;
    }

    /// Per run in run order, [`run_stats`](crate::compare::run_stats) of its trials; `None` if a
    /// run's records were not in increasing trial order.
    pub fn stats(&self) -> Option<Vec<RunStats>> {
        if self.unordered {
            return None;
        }
        Some(
            self.runs
                .values()
                .map(|o| {
                    let first = o.first.or_else(|| {
                        // Fewer trials than the window: the window is the whole run.
                        (o.trials < SUCCESS_WINDOW && reaches(o.recent, o.trials.max(1)))
                            .then_some(o.trials)
                    });
                    let count = o.final_count.max(1) as f64;
                    RunStats {
                        final_steps: o.final_steps as f64 / count,
                        final_failure: o.final_failures as f64 / count,
                        trials_to_success: first.unwrap_or(self.n_trials),
                        reached: first.is_some(),
                    }
                })
                .collect(),
        )
    }
}

/// Whether the outcomes in `recent` (bits) reach [`SUCCESS`] over a window of `window` trials,
/// compared as [`run_stats`](crate::compare::run_stats) compares them.
fn reaches(recent: u128, window: u32) -> bool {
    recent.count_ones() as f64 >= SUCCESS * window as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{
        chain_final_values, chain_policy_instability, overestimation_estimate,
        ratio_to_count_optimum, ratio_to_optimal, window_estimate,
    };
    use deictic_experiments::records::summarize;
    use rand::{Rng, SeedableRng};

    /// Records of `runs` runs of `trials` trials with random counts, sorted by run and trial.
    fn records(seed: u64, runs: u32, trials: u32) -> Vec<TrialRecord> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let mut out = Vec::new();
        for run in 0..runs {
            for trial in 0..trials {
                let mut counts = || std::array::from_fn(|_| rng.random_range(0..4u32));
                let (updates, overestimates, suppressions, labelled, inconsistent) =
                    (counts(), counts(), counts(), counts(), counts());
                out.push(TrialRecord {
                    run,
                    trial,
                    class: DifficultyClass::ALL[rng.random_range(0..4)],
                    steps: rng.random_range(1..40),
                    solved: rng.random_bool(0.7),
                    optimal_steps: rng.random_range(0..12),
                    perceptual_actions: rng.random_range(0..300),
                    updates,
                    overestimates,
                    suppressions,
                    labelled,
                    inconsistent,
                });
            }
        }
        out
    }

    /// Every estimate of `a` is bit for bit the record-based one on `recs`.
    fn assert_same(a: &BlocksAggregates, recs: &[TrialRecord], n_trials: u32) {
        assert_eq!(a.summary(), summarize(recs, n_trials));
        for w in Window::EVERY {
            let range = w.range(n_trials);
            for class in [None].into_iter().chain(DifficultyClass::ALL.map(Some)) {
                let steps = window_estimate(recs, range.clone(), class, |r| r.steps as f64);
                assert_eq!(a.steps(w, class), steps, "{w:?} {class:?}");
                let fail =
                    window_estimate(recs, range.clone(), class, |r| (!r.solved) as u8 as f64);
                assert_eq!(a.failure(w, class), fail, "{w:?} {class:?}");
            }
            assert_eq!(a.ratio_to_optimal(w), ratio_to_optimal(recs, range.clone()));
            assert_eq!(
                a.ratio_to_count_optimum(w),
                ratio_to_count_optimum(recs, range.clone())
            );
            for c in DifficultyClass::ALL {
                assert_eq!(
                    a.overestimation(w, c),
                    overestimation_estimate(recs, range.clone(), c)
                );
            }
        }
        let run0: Vec<u32> = recs
            .iter()
            .filter(|r| r.run == 0)
            .map(|r| r.steps)
            .collect();
        assert_eq!(a.run0_steps(), run0);
        assert_eq!(a.records(), recs.len() as u64);
        assert_eq!(
            a.any_labelled(),
            recs.iter().any(|r| r.labelled.iter().any(|&n| n > 0))
        );
    }

    #[test]
    fn the_aggregates_give_the_record_based_estimates_bit_for_bit() {
        for (runs, trials) in [(7, 40), (3, 1200), (1, 5), (0, 10)] {
            let recs = records(runs as u64 * 31 + trials as u64, runs, trials);
            assert_same(&BlocksAggregates::of(&recs, trials), &recs, trials);
            // In another order (runs interleaved, some trials left out).
            let mut shuffled = recs.clone();
            shuffled.reverse();
            shuffled.retain(|r| r.trial % 7 != 3);
            assert_same(&BlocksAggregates::of(&shuffled, trials), &shuffled, trials);
        }
        // The empty aggregates of a chain experiment (no trials of its own).
        let none = BlocksAggregates::new(0);
        assert!(none.summary().is_empty() && none.records() == 0);
        assert_eq!(none.steps(Window::Final, None), Estimate::default());
    }

    #[test]
    fn pooled_aggregates_are_those_of_the_pooled_records() {
        let (runs, trials) = (5, 60);
        let parts: Vec<Vec<TrialRecord>> = (0..3).map(|s| records(s, runs, trials)).collect();
        let mut pooled = BlocksAggregates::of(&parts[0], trials);
        let mut all = parts[0].clone();
        for (k, part) in parts.iter().enumerate().skip(1) {
            let offset = runs * k as u32;
            pooled.pool(&BlocksAggregates::of(part, trials), offset);
            all.extend(part.iter().cloned().map(|mut r| {
                r.run += offset;
                r
            }));
        }
        assert_same(&pooled, &all, trials);
        assert_eq!(
            pooled.runs().collect::<Vec<_>>(),
            (0..15).collect::<Vec<_>>()
        );
    }

    #[test]
    fn chain_aggregates_give_the_record_based_estimates_bit_for_bit() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let mut recs = Vec::new();
        for run in 0..6 {
            for trial in 0..50 {
                recs.push(ChainRecord {
                    run,
                    trial,
                    steps: 7,
                    values: (0..7).map(|_| rng.random_range(0.0..5000.0)).collect(),
                    greedy: (0..7).map(|_| rng.random_bool(0.3) as u8).collect(),
                });
            }
        }
        let check = |a: &ChainAggregates, recs: &[ChainRecord]| {
            assert_eq!(a.final_values(), chain_final_values(recs));
            for t in 0..9 {
                assert_eq!(a.policy_instability(t), chain_policy_instability(recs, t));
            }
        };
        let mut streamed = ChainAggregates::default();
        for r in &recs {
            streamed.add(r);
        }
        assert!(streamed.is_ordered());
        check(&streamed, &recs);
        // Out of trial order: noticed when streamed, right when built from all records.
        let mut shuffled = recs.clone();
        shuffled.swap(3, 40);
        shuffled.reverse();
        let mut streamed = ChainAggregates::default();
        for r in &shuffled {
            streamed.add(r);
        }
        assert!(!streamed.is_ordered());
        check(&ChainAggregates::of(&shuffled), &shuffled);
        check(&ChainAggregates::default(), &[]);
    }

    /// `RunOutcomes` filled with `trials` (run, trial, steps, solved) in the order given.
    fn outcomes_of(trials: &[(u32, u32, u32, bool)], n_trials: u32) -> RunOutcomes {
        let mut o = RunOutcomes::new(n_trials);
        for &(run, trial, steps, solved) in trials {
            o.add(run, trial, steps, solved);
        }
        o
    }

    /// `run_stats` of each run of `trials`, in run order: what the comparison read from a file.
    fn reread(trials: &[(u32, u32, u32, bool)], n_trials: u32) -> Vec<RunStats> {
        let mut runs: BTreeMap<u32, Vec<(u32, u32, bool)>> = BTreeMap::new();
        for &(run, trial, steps, solved) in trials {
            runs.entry(run).or_default().push((trial, steps, solved));
        }
        runs.into_values()
            .map(|mut t| crate::compare::run_stats(&mut t, n_trials))
            .collect()
    }

    #[test]
    fn streamed_run_outcomes_are_the_run_stats_of_the_records() {
        // A known answer: run 0 fails its first 150 of 300 trials, then solves all in 5 steps
        // (the window of trials t − 100 … t − 1 first holds 90 successes at t = 240); run 1
        // solves 85 % throughout (never 90 %); run 2 has 40 trials (fewer than the window, which
        // is then the whole run), 37 solved (92.5 %).
        let mut trials = Vec::new();
        trials.extend((0..300).map(|t| (0, t, if t >= 150 { 5 } else { 30 }, t >= 150)));
        trials.extend((0..300).map(|t| (1, t, 30, t % 20 >= 3)));
        trials.extend((0..40).map(|t| (2, t, 9, t >= 3)));
        let stats = outcomes_of(&trials, 300).stats().unwrap();
        assert_eq!(stats, reread(&trials, 300));
        assert_eq!((stats[0].trials_to_success, stats[0].reached), (240, true));
        // The final window of 300 trials is its last 30.
        assert_eq!((stats[0].final_steps, stats[0].final_failure), (5.0, 0.0));
        assert_eq!((stats[1].trials_to_success, stats[1].reached), (300, false));
        assert_eq!((stats[2].trials_to_success, stats[2].reached), (40, true));
        // Run 2 has no trial in the final window: 0 steps and failure, as the re-read gives.
        assert_eq!((stats[2].final_steps, stats[2].final_failure), (0.0, 0.0));

        // Random outcomes, runs interleaved (each in trial order), of sizes around the window,
        // and of 1200 trials (the final window is then the last 100).
        let mut rng = rand::rngs::StdRng::seed_from_u64(9);
        for (n_trials, p) in [
            (1200, 0.93),
            (300, 0.9),
            (99, 0.95),
            (100, 0.9),
            (101, 0.92),
        ] {
            let mut trials = Vec::new();
            for t in 0..n_trials {
                for run in 0..5 {
                    // Run 4 stops early, run 3 leaves trials out.
                    if (run == 4 && t >= n_trials / 3) || (run == 3 && t % 11 == 4) {
                        continue;
                    }
                    let solved = rng.random_bool(p);
                    trials.push((run, t, rng.random_range(1..100), solved));
                }
            }
            let o = outcomes_of(&trials, n_trials);
            assert_eq!(o.stats().unwrap(), reread(&trials, n_trials), "{n_trials}");
            // Pooled with itself, renumbered: the runs of both, in run order.
            let mut pooled = o.clone();
            pooled.pool(&o, 5);
            let twice = [reread(&trials, n_trials), reread(&trials, n_trials)].concat();
            assert_eq!(pooled.stats().unwrap(), twice);
            // Out of trial order within a run: no streamed statistic (the comparison re-reads).
            let mut shuffled = trials.clone();
            shuffled.swap(0, 7 * 5);
            assert_eq!(outcomes_of(&shuffled, n_trials).stats(), None);
        }
        assert_eq!(RunOutcomes::new(10).stats(), Some(Vec::new()));
    }
}
