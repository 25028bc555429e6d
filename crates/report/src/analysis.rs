//! Measurements behind the report's claims (docs/reproduction.md, "Claims"): per-run aggregates over trial windows with
//! 95 % CIs across runs, learning onsets by class, and the chain measurements of Figure 6b and §3.
//! Each claim's test (what counts as reproduced) is written next to it in [`crate::claims`] and in
//! docs/reproduction.md.

use deictic_blocks::DifficultyClass;
use deictic_experiments::records::{Estimate, SummaryRow, TrialRecord};
use deictic_experiments::runner::ChainRecord;
use std::collections::BTreeMap;
use std::ops::Range;

/// The "end of training" window: the last 100 trials, or the last tenth if there are fewer than
/// 1000 trials (at least one trial).
pub fn final_window(n_trials: u32) -> Range<u32> {
    let width = if n_trials >= 1000 {
        100
    } else {
        (n_trials / 10).max(1)
    };
    n_trials - width..n_trials
}

/// The first-trials window: the first 10 trials (or all, if fewer).
pub fn first_window(n_trials: u32) -> Range<u32> {
    0..n_trials.min(10)
}

/// Groups records by run, in run order, keeping in each group only the records in `window`
/// (every run has a group, possibly empty). Records as written (sorted by run, then trial) are
/// split by bisection; others go through a map. A report calls this dozens of times on up to a million
/// records (`lion-long`), so filtering first and not building a map matter.
fn by_run<'a>(records: &'a [TrialRecord], window: &Range<u32>) -> Vec<Vec<&'a TrialRecord>> {
    let in_order = records
        .windows(2)
        .all(|w| (w[0].run, w[0].trial) < (w[1].run, w[1].trial));
    if in_order {
        // Each run is a contiguous slice sorted by trial: find it and its window by bisection.
        let mut groups = Vec::new();
        let mut rest = records;
        while let Some(first) = rest.first() {
            let (run, tail) = rest.split_at(rest.partition_point(|r| r.run == first.run));
            let lo = run.partition_point(|r| r.trial < window.start);
            let hi = run.partition_point(|r| r.trial < window.end).max(lo);
            groups.push(run[lo..hi].iter().collect());
            rest = tail;
        }
        groups
    } else {
        let mut m: BTreeMap<u32, Vec<&TrialRecord>> = BTreeMap::new();
        for r in records {
            let group = m.entry(r.run).or_default();
            if window.contains(&r.trial) {
                group.push(r);
            }
        }
        m.into_values().collect()
    }
}

/// Per run, the mean of `f` over the run's trials in `window` (and of class `class`, if given);
/// then the estimate across runs (runs with no such trial are left out).
pub fn window_estimate(
    records: &[TrialRecord],
    window: Range<u32>,
    class: Option<DifficultyClass>,
    f: impl Fn(&TrialRecord) -> f64,
) -> Estimate {
    Estimate::of(per_run_means(records, window, class, f))
}

/// The per-run means behind [`window_estimate`], in run order: per run, the mean of `f` over its
/// trials in `window` (and of class `class`, if given); runs with no such trial are left out.
/// Several seeds' values can be pooled into one estimate.
pub fn per_run_means(
    records: &[TrialRecord],
    window: Range<u32>,
    class: Option<DifficultyClass>,
    f: impl Fn(&TrialRecord) -> f64,
) -> Vec<f64> {
    by_run(records, &window)
        .into_iter()
        .filter_map(|recs| {
            let sel: Vec<f64> = recs
                .iter()
                .filter(|r| class.is_none_or(|c| r.class == c))
                .map(|r| f(r))
                .collect();
            (!sel.is_empty()).then(|| sel.iter().sum::<f64>() / sel.len() as f64)
        })
        .collect()
}

/// Per run, `Σ numerator / Σ denominator` over the run's trials in `window` (runs whose
/// denominator is 0 are left out); then the estimate across runs.
fn per_run_ratio(
    records: &[TrialRecord],
    window: Range<u32>,
    numerator: impl Fn(&TrialRecord) -> u32,
    denominator: impl Fn(&TrialRecord) -> u32,
) -> Estimate {
    let per_run = by_run(records, &window).into_iter().filter_map(|recs| {
        let (mut num, mut den) = (0u64, 0u64);
        for r in &recs {
            num += numerator(r) as u64;
            den += denominator(r) as u64;
        }
        (den > 0).then(|| num as f64 / den as f64)
    });
    Estimate::of(per_run.collect::<Vec<_>>())
}

/// Per run, the fraction of overt updates of world states of class `class` in `window` that
/// overestimated; then the estimate across runs.
pub fn overestimation_estimate(
    records: &[TrialRecord],
    window: Range<u32>,
    class: DifficultyClass,
) -> Estimate {
    let k = class.index();
    per_run_ratio(records, window, |r| r.overestimates[k], |r| r.updates[k])
}

/// Per run, the fraction of labelled lion updates of world states of class `class` in `window`
/// whose decision is inconsistent by the exact analysis; then the estimate across runs.
pub fn inconsistency_estimate(
    records: &[TrialRecord],
    window: Range<u32>,
    class: DifficultyClass,
) -> Estimate {
    let k = class.index();
    per_run_ratio(records, window, |r| r.inconsistent[k], |r| r.labelled[k])
}

/// Per run, the ratio of total steps to total optimal steps over `window`; across runs.
pub fn ratio_to_optimal(records: &[TrialRecord], window: Range<u32>) -> Estimate {
    per_run_ratio(records, window, |r| r.steps, |r| r.optimal_steps)
}

/// The optimum of a 4-block pile of difficulty class `class` (k blocks above green, k = 0…3) by
/// the count the paper's "just under 12 steps ≈ 125 % of optimal" implies: 2 + 5k overt steps
/// (fixate green and pick it up, plus five per block unstacked above it: fixate its top, pick up,
/// fixate the table, put down, fixate green again; no to-color shortcut). Averaged over k = 0…3
/// it is 9.5, the mean optimum that "just under 12 steps" at 125 % implies (Section 5,
/// Figure 11: 11.9 / 1.25 ≈ 9.5); the search optimum of our task (`optimal_steps`) averages about
/// 7.4 with the default start (docs/reproduction.md, "Steps relative to optimal").
pub fn count_optimum(class: DifficultyClass) -> u32 {
    2 + 5 * class.index() as u32
}

/// Per run, the ratio of total steps to the total [`count_optimum`] of the trials' classes over
/// `window`; across runs. The counterpart of [`ratio_to_optimal`] for the paper's 2 + 5k count.
pub fn ratio_to_count_optimum(records: &[TrialRecord], window: Range<u32>) -> Estimate {
    per_run_ratio(records, window, |r| r.steps, |r| count_optimum(r.class))
}

/// The learning onset of a class: the first trial `t` at which the class's mean steps over trials
/// `t..t+10` (summary rows, all runs) is at least `drop` steps below its mean over the first
/// 10 trials. `None` if that never happens.
pub fn onset(rows: &[SummaryRow], group: &str, drop: f64) -> Option<u32> {
    let series: Vec<(u32, f64, u32)> = rows
        .iter()
        .filter(|r| r.group == group)
        .map(|r| (r.trial, r.steps_mean, r.n))
        .collect();
    let window_mean = |s: &[(u32, f64, u32)]| -> Option<f64> {
        let n: u32 = s.iter().map(|x| x.2).sum();
        (n > 0).then(|| s.iter().map(|x| x.1 * x.2 as f64).sum::<f64>() / n as f64)
    };
    if series.len() < 20 {
        return None;
    }
    let initial = window_mean(&series[..10])?;
    // Every full window, the last (trials len−10..len) included.
    (0..=series.len() - 10).find_map(|t| {
        window_mean(&series[t..t + 10])
            .filter(|&m| m <= initial - drop)
            .map(|_| series[t].0)
    })
}

/// The chain's V_I along the trajectory at the end of each run: per trajectory step, the estimate
/// across runs.
pub fn chain_final_values(records: &[ChainRecord]) -> Vec<Estimate> {
    let mut last: BTreeMap<u32, &ChainRecord> = BTreeMap::new();
    for r in records {
        let e = last.entry(r.run).or_insert(r);
        if r.trial > e.trial {
            *e = r;
        }
    }
    let len = records.first().map_or(0, |r| r.values.len());
    (0..len)
        .map(|t| Estimate::of(last.values().map(|r| r.values[t]).collect::<Vec<_>>()))
        .collect()
}

/// The policy at trajectory step `t` on the free chain: per run, the fraction of trials after which
/// the greedy action there was a_l, the number of times it switched, and whether it was ever a_l;
/// estimates across runs.
pub fn chain_policy_instability(
    records: &[ChainRecord],
    t: usize,
) -> (Estimate, Estimate, Estimate) {
    let mut runs: BTreeMap<u32, Vec<&ChainRecord>> = BTreeMap::new();
    for r in records {
        runs.entry(r.run).or_default().push(r);
    }
    let mut left = Vec::new();
    let mut switches = Vec::new();
    let mut ever = Vec::new();
    for recs in runs.values_mut() {
        recs.sort_by_key(|r| r.trial);
        let g: Vec<u8> = recs
            .iter()
            .map(|r| r.greedy.get(t).copied().unwrap_or(1))
            .collect();
        left.push(g.iter().filter(|&&a| a == 0).count() as f64 / g.len().max(1) as f64);
        switches.push(g.windows(2).filter(|w| w[0] != w[1]).count() as f64);
        ever.push(g.contains(&0) as u8 as f64);
    }
    (
        Estimate::of(left),
        Estimate::of(switches),
        Estimate::of(ever),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_onset_in_the_last_full_window_is_found() {
        let row = |trial: u32, steps_mean: f64| SummaryRow {
            trial,
            group: "easy".into(),
            n: 1,
            steps_mean,
            steps_ci95: 0.0,
            success_mean: 0.0,
            success_ci95: 0.0,
            optimal_mean: 0.0,
            perceptual_mean: 0.0,
            updates: 0,
            overestimation: 0.0,
            suppression: 0.0,
            inconsistency: 0.0,
        };
        // 30 trials at 30 steps but the last at 0: only the last full window, 20..30, has a mean
        // (27) at least 2 below the first 10's; the onset is named by its first trial.
        let rows: Vec<SummaryRow> = (0..30)
            .map(|t| row(t, if t == 29 { 0.0 } else { 30.0 }))
            .collect();
        assert_eq!(onset(&rows, "easy", 2.0), Some(20));
        assert_eq!(onset(&rows, "easy", 4.0), None, "never 4 below");
    }

    #[test]
    fn runs_are_grouped_the_same_in_file_order_and_shuffled() {
        let mut records: Vec<TrialRecord> = (0..4)
            .flat_map(|run| (0..50).map(move |t| rec(run, t, (t % 4) as usize, 3 + (run * t) % 29)))
            .collect();
        records.retain(|r| !(r.run == 2 && r.trial >= 40)); // a run with a short tail
        let windows = [0..10, 40..50, 45..200, 60..70, 0..50];
        let estimate = |recs: &[TrialRecord], w: Range<u32>| {
            let e = window_estimate(recs, w.clone(), None, |r| r.steps as f64);
            (
                e.mean,
                e.n,
                per_run_ratio(recs, w, |r| r.steps, |r| r.trial).n,
            )
        };
        let in_order: Vec<_> = windows
            .iter()
            .map(|w| estimate(&records, w.clone()))
            .collect();
        let mut shuffled = records.clone();
        shuffled.reverse();
        shuffled.swap(3, 77);
        let reordered: Vec<_> = windows
            .iter()
            .map(|w| estimate(&shuffled, w.clone()))
            .collect();
        assert_eq!(in_order, reordered);
        assert_eq!(in_order[1].1, 3, "run 2 has no trial in 40..50");
        assert_eq!(in_order[3].1, 0);
        assert_eq!(by_run(&records, &(0..50)).len(), 4);
    }

    fn rec(run: u32, trial: u32, class: usize, steps: u32) -> TrialRecord {
        TrialRecord {
            run,
            trial,
            class: DifficultyClass::ALL[class],
            steps,
            solved: steps < 30,
            optimal_steps: 2,
            perceptual_actions: 0,
            updates: [4, 0, 0, 0],
            overestimates: [1, 0, 0, 0],
            suppressions: [1, 0, 0, 0],
            labelled: [4, 0, 0, 0],
            inconsistent: [1, 0, 0, 0],
        }
    }

    #[test]
    fn window_estimates_average_within_runs_first() {
        // Run 0: steps 2 and 4 in the window (mean 3); run 1: 10 (mean 10). Across runs: 6.5.
        let r = vec![
            rec(0, 0, 0, 2),
            rec(0, 1, 0, 4),
            rec(1, 0, 0, 10),
            rec(1, 5, 0, 99),
        ];
        let e = window_estimate(&r, 0..2, None, |r| r.steps as f64);
        assert_eq!(e.n, 2);
        assert_eq!(e.mean, 6.5);
        assert_eq!(
            window_estimate(&r, 0..2, Some(DifficultyClass::Intermediate), |r| r.steps
                as f64)
            .n,
            0
        );
        let o = overestimation_estimate(&r, 0..2, DifficultyClass::Easy);
        assert_eq!(o.mean, 0.25);
        let q = ratio_to_optimal(&r, 0..2);
        // Run 0: 6/4 = 1.5; run 1: 10/2 = 5.
        assert_eq!(q.mean, 3.25);
        // Labelled 4, inconsistent 1 per trial: 1/4 in each run.
        assert_eq!(
            inconsistency_estimate(&r, 0..2, DifficultyClass::Easy).mean,
            0.25
        );
    }

    #[test]
    fn the_count_optimum_is_two_plus_five_per_block_above_green() {
        assert_eq!(DifficultyClass::ALL.map(count_optimum), [2, 7, 12, 17]);
        // Averaged over the four classes: 9.5, the paper's "just under 12" steps / 1.25.
        let sum: u32 = DifficultyClass::ALL.into_iter().map(count_optimum).sum();
        assert_eq!(sum as f64 / 4.0, 9.5);
        // Run 0: 9 steps on classes 0 and 1 (count 2 + 7 = 9): ratio 1; run 1: 24 steps on
        // class 2 (count 12): ratio 2. The search optimum (2 per trial here) is not used.
        let mut r = vec![rec(0, 0, 0, 4), rec(0, 1, 1, 5), rec(1, 0, 2, 24)];
        r.push(rec(1, 9, 3, 99)); // outside the window
        let q = ratio_to_count_optimum(&r, 0..2);
        assert_eq!((q.mean, q.n), (1.5, 2));
        assert_eq!(
            ratio_to_optimal(&r, 0..2).mean,
            (9.0 / 4.0 + 24.0 / 2.0) / 2.0
        );
    }

    #[test]
    fn windows_scale_with_the_number_of_trials() {
        assert_eq!(final_window(1000), 900..1000);
        assert_eq!(final_window(50), 45..50);
        assert_eq!(final_window(3), 2..3);
        assert_eq!(first_window(5), 0..5);
    }

    #[test]
    fn chain_instability_counts_switches() {
        let mk = |trial, g3| ChainRecord {
            run: 0,
            trial,
            steps: 7,
            values: vec![0.0; 7],
            greedy: vec![1, 1, 1, g3, 1, 1, 1],
        };
        let recs = vec![mk(0, 1), mk(1, 0), mk(2, 0), mk(3, 1)];
        let (left, switches, ever) = chain_policy_instability(&recs, 3);
        assert_eq!(left.mean, 0.5);
        assert_eq!(switches.mean, 2.0);
        assert_eq!(ever.mean, 1.0);
    }
}
