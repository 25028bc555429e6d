//! The "Comparison of learners" section of `report.md` (beyond the paper;
//! docs/compare.md): plain Q, variance subtraction and the lion beside the later learners —
//! Sarsa(λ), windowed Q, the full-state baseline and Utile Suffix Memory — on the same task, seed and scale, with the
//! statistics Agarwal et al. (NeurIPS 2021, "Deep RL at the edge of the statistical precipice")
//! recommend beside the usual means.
//!
//! Per learner, each over runs:
//!
//! - final steps and final failure: per run over the final window (the last 100 trials, or the
//!   last tenth of a shorter run, as in the claims), mean ± 95 % CI;
//! - trials to 90 % success: per run, the first number of trials `t ≥ 100` after which the
//!   success rate of trials `t − 100 … t − 1` is at least 90 % (the window is the whole run if it
//!   has fewer than 100 trials); a run that never gets there counts as its number of trials, so
//!   the mean is then a lower bound, and the table says how many runs got there;
//! - the interquartile mean (IQM) of the final failure — the mean of the runs between the 25th
//!   and 75th percentiles, `⌊n/4⌋` runs dropped at each end — with a 95 % stratified-bootstrap
//!   percentile interval: [`BOOTSTRAP_RESAMPLES`] resamples, runs drawn with replacement within
//!   each stratum (one task: one stratum), from a generator seeded with [`BOOTSTRAP_SEED`] afresh
//!   for each learner, so the interval does not depend on which other experiments are present.
//!
//! When the folder's seed folders (`DIR/seed-S/NAME/`, [`crate::seeds`]) hold some of the
//! learners, a second table sets each learner's final failure and its IQM at each master seed
//! side by side, with the spread of the seeds' means (min–max) and the runs of every seed pooled
//! (the IQM's bootstrap then has one stratum per seed). The performance profiles
//! ([`PROFILE_FIGURE`]; Agarwal et al.'s run-score distributions) show, per learner, the fraction
//! of its runs, pooled over the seeds present, whose final success rate exceeds τ, with a
//! stratified-bootstrap band from the same resamples as the IQM's interval.
//!
//! The same tables and figure follow for each other blocks task ([`OTHER_GOALS`]) and for the
//! long chain ([`CHAIN_LEARNERS`], the `chain-long-*` experiments), the chain's runs read from
//! `chain.csv`, where a trial fails if it takes its `n_quit` overt steps
//! ([`chain_trial_reached`]).

use crate::analysis::final_window;
use crate::plots::{line_chart, Series};
use crate::report::{pct, Loaded, ReportError};
use deictic_experiments::config::{goal_experiment_name, names, TaskConfig, OTHER_GOALS};
use deictic_experiments::output::{fold_chain, fold_trials};
use deictic_experiments::records::{Estimate, TrialRecord};
use deictic_experiments::runner::ChainRecord;
use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The learners of the comparison, in table order: (experiment, what it is).
pub const LEARNERS: &[(&str, &str)] = &[
    (names::PLAIN_Q, "plain Q (Figure 2)"),
    (names::VARIANCE_SUBTRACTION, "variance subtraction (§4.3)"),
    (names::LION, "lion (Figure 7, calibrated)"),
    (
        names::LION_VARIABLE_CYCLE,
        "lion, variable cycle (§4.3, note 11)",
    ),
    (names::SARSA_LAMBDA, "Sarsa(λ), λ = 0.9"),
    (names::WINDOWED_Q_2, "windowed Q, k = 2"),
    (names::FULL_STATE_Q, "Q on the full state"),
    (names::USM, "Utile Suffix Memory"),
];

/// The long chain's experiments of the comparison (docs/beyond.md, "The long chain"), in table
/// order: (experiment, what it is) — every `chain-long-*` experiment.
pub const CHAIN_LEARNERS: &[(&str, &str)] = &[
    (names::CHAIN_LONG_Q, "plain Q, no look"),
    (names::CHAIN_LONG_Q_REVEAL, "plain Q, with the look"),
    (names::CHAIN_LONG_LION_NO_REVEAL, "lion, no look"),
    (names::CHAIN_LONG_LION, "lion, with the look"),
    (
        names::CHAIN_LONG_VARIANCE,
        "variance subtraction, with the look",
    ),
    (names::CHAIN_LONG_SARSA, "Sarsa(λ), λ = 0.9, with the look"),
    (
        names::CHAIN_LONG_WINDOWED,
        "windowed Q, k = 2, with the look",
    ),
    (names::CHAIN_LONG_USM, "Utile Suffix Memory, with the look"),
    (
        names::CHAIN_LONG_FULL_STATE,
        "Q on the full state, with the look",
    ),
];

/// The long chain's task name in [`Section::rows`] and its profile figure's suffix
/// ([`profile_figure_name`]: `compare-profiles-chain.svg`).
pub const CHAIN_TASK: &str = "chain";

/// The long chain's experiments, as [`learners_on`] gives a blocks task's.
pub fn chain_learners() -> Vec<(String, &'static str)> {
    CHAIN_LEARNERS
        .iter()
        .map(|&(name, learner)| (name.to_string(), learner))
        .collect()
}

/// Whether a chain trial of `steps` overt steps reached the goal within the trial's limit of
/// `n_quit` overt steps. `chain.csv` records the overt steps, not how the trial ended, so a trial
/// that took `n_quit` steps counts as failed (also if its last step entered the goal), and every
/// shorter one as reached (also one cut off by `max_actions`, which at the `chain-long-*`
/// values, 500 actions for 100 overt steps, would take 400 looks).
pub fn chain_trial_reached(steps: u32, n_quit: u32) -> bool {
    steps < n_quit
}

/// The experiments whose presence turns the section on: the later learners (the others are in
/// every reproduction).
const NEW: &[&str] = &[
    names::SARSA_LAMBDA,
    names::WINDOWED_Q_2,
    names::FULL_STATE_Q,
    names::USM,
];

/// The success rate of "trials to 90 % success".
pub const SUCCESS: f64 = 0.9;
/// The trailing window of "trials to 90 % success", in trials.
pub const SUCCESS_WINDOW: u32 = 100;
/// The bootstrap's master seed (the year of Agarwal et al.'s paper).
pub const BOOTSTRAP_SEED: u64 = 2021;
/// Bootstrap resamples per interval.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// Whether the folder holds one of the later learners' experiments, one of the comparison's
/// experiments on another task, or one of the long chain's.
pub fn any(exps: &BTreeMap<String, Loaded>) -> bool {
    NEW.iter().any(|n| exps.contains_key(*n))
        || CHAIN_LEARNERS.iter().any(|(n, _)| exps.contains_key(*n))
        || OTHER_GOALS.iter().any(|&(_, suffix)| {
            learners_on(Some(suffix))
                .iter()
                .any(|(n, _)| exps.contains_key(n))
        })
}

/// The comparison's experiments on one task, in [`LEARNERS`] order: (experiment, what it is).
/// `suffix` names the task ([`OTHER_GOALS`]); `None` is the paper's 4-block task.
pub fn learners_on(suffix: Option<&str>) -> Vec<(String, &'static str)> {
    LEARNERS
        .iter()
        .map(|&(name, learner)| {
            let name = match suffix {
                Some(s) => goal_experiment_name(name, s),
                None => name.to_string(),
            };
            (name, learner)
        })
        .collect()
}

/// The performance-profile figure of a task: [`PROFILE_FIGURE`] for the paper's task,
/// `compare-profiles-SUFFIX.svg` for another.
pub fn profile_figure_name(suffix: Option<&str>) -> String {
    match suffix {
        None => PROFILE_FIGURE.to_string(),
        Some(s) => format!("compare-profiles-{s}.svg"),
    }
}

/// One run's trials, as (trial, steps, solved), in any order.
#[derive(Clone, Debug, Default)]
struct RunTrials(Vec<(u32, u32, bool)>);

/// Per-run statistics of one experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct RunStats {
    /// Mean steps over the final window.
    pub final_steps: f64,
    /// Failure rate over the final window.
    pub final_failure: f64,
    /// Trials to 90 % success (the run's number of trials if never).
    pub trials_to_success: u32,
    /// Whether the run reached 90 % success.
    pub reached: bool,
}

/// The statistics of one run from its trials (sorted here by trial), `n_trials` in all.
pub fn run_stats(trials: &mut [(u32, u32, bool)], n_trials: u32) -> RunStats {
    trials.sort_unstable_by_key(|t| t.0);
    let w = final_window(n_trials);
    let (mut steps, mut failures, mut count) = (0u64, 0u32, 0u32);
    for &(t, s, solved) in trials.iter() {
        if w.contains(&t) {
            steps += s as u64;
            failures += (!solved) as u32;
            count += 1;
        }
    }
    let window = SUCCESS_WINDOW.min(trials.len() as u32).max(1) as usize;
    let mut successes = 0usize;
    let mut first = None;
    for (i, &(_, _, solved)) in trials.iter().enumerate() {
        successes += solved as usize;
        if i >= window {
            successes -= trials[i - window].2 as usize;
        }
        if i + 1 >= window && successes as f64 >= SUCCESS * window as f64 {
            first = Some(i as u32 + 1);
            break;
        }
    }
    let count = count.max(1) as f64;
    RunStats {
        final_steps: steps as f64 / count,
        final_failure: failures as f64 / count,
        trials_to_success: first.unwrap_or(n_trials),
        reached: first.is_some(),
    }
}

/// The interquartile mean: the mean of the values left after dropping `⌊n/4⌋` of the smallest
/// and of the largest (0 for no values).
pub fn iqm(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_unstable_by(f64::total_cmp);
    let cut = v.len() / 4;
    let mid = &v[cut..v.len() - cut];
    if mid.is_empty() {
        0.0
    } else {
        mid.iter().sum::<f64>() / mid.len() as f64
    }
}

/// The 95 % stratified-bootstrap percentile interval of the IQM of `strata` pooled: each
/// resample draws, in every stratum, as many values as it has, with replacement; the interval is
/// the 2.5th and 97.5th percentiles of the resampled IQMs. The generator is seeded with `seed`.
pub fn bootstrap_iqm(strata: &[Vec<f64>], resamples: usize, seed: u64) -> (f64, f64) {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let total: usize = strata.iter().map(Vec::len).sum();
    if total == 0 || resamples == 0 {
        return (0.0, 0.0);
    }
    let mut sample = Vec::with_capacity(total);
    let mut stats: Vec<f64> = (0..resamples)
        .map(|_| {
            sample.clear();
            for s in strata.iter().filter(|s| !s.is_empty()) {
                sample.extend((0..s.len()).map(|_| s[rng.random_range(0..s.len())]));
            }
            iqm(&sample)
        })
        .collect();
    stats.sort_unstable_by(f64::total_cmp);
    (percentile(&stats, 0.025), percentile(&stats, 0.975))
}

/// The `q` quantile of sorted, non-empty `values`: the value at the rounded position
/// `q · (n − 1)`.
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let last = sorted.len() - 1;
    sorted[((q * last as f64).round() as usize).min(last)]
}

/// How far above τ a score must be to count as exceeding it: final success rates are fractions
/// of a window of trials (multiples of 0.01 for 100 trials), so they meet the τ grid's points
/// exactly, and rounding must not decide those ties.
pub const PROFILE_TIE: f64 = 1e-9;

/// Points of the performance profiles' τ grid: τ = 0, 0.01, …, 1.
pub const PROFILE_POINTS: usize = 101;

/// The file of the performance-profile figure, in the report's folder.
pub const PROFILE_FIGURE: &str = "compare-profiles.svg";

/// The τ grid of the performance profiles: [`PROFILE_POINTS`] evenly spaced values from 0 to 1.
pub fn profile_taus() -> Vec<f64> {
    (0..PROFILE_POINTS)
        .map(|i| i as f64 / (PROFILE_POINTS - 1) as f64)
        .collect()
}

/// The fraction of `sorted` (ascending) above `tau` by more than [`PROFILE_TIE`]; 0 if empty.
fn fraction_above(sorted: &[f64], tau: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let at_most = sorted.partition_point(|&x| x <= tau + PROFILE_TIE);
    (sorted.len() - at_most) as f64 / sorted.len() as f64
}

/// The performance profile (Agarwal et al. 2021) of a sample of run scores: for each τ of `taus`,
/// the fraction of the runs whose score exceeds τ (by more than [`PROFILE_TIE`]). 0 everywhere
/// for no runs.
pub fn profile(scores: &[f64], taus: &[f64]) -> Vec<f64> {
    let mut sorted = scores.to_vec();
    sorted.sort_unstable_by(f64::total_cmp);
    taus.iter().map(|&t| fraction_above(&sorted, t)).collect()
}

/// The 95 % stratified-bootstrap percentile band of the performance profile of `strata` pooled,
/// one `(low, high)` per τ of `taus`: the resamples of [`bootstrap_iqm`] (the same draws, from
/// the same generator seeded with `seed`), each resample's profile computed, and at each τ the
/// 2.5th and 97.5th percentiles of the resampled fractions.
pub fn profile_band(
    strata: &[Vec<f64>],
    taus: &[f64],
    resamples: usize,
    seed: u64,
) -> Vec<(f64, f64)> {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let total: usize = strata.iter().map(Vec::len).sum();
    if total == 0 || resamples == 0 {
        return vec![(0.0, 0.0); taus.len()];
    }
    let mut at_tau: Vec<Vec<f64>> = vec![Vec::with_capacity(resamples); taus.len()];
    let mut sample = Vec::with_capacity(total);
    for _ in 0..resamples {
        sample.clear();
        for s in strata.iter().filter(|s| !s.is_empty()) {
            sample.extend((0..s.len()).map(|_| s[rng.random_range(0..s.len())]));
        }
        sample.sort_unstable_by(f64::total_cmp);
        for (values, &t) in at_tau.iter_mut().zip(taus) {
            values.push(fraction_above(&sample, t));
        }
    }
    at_tau
        .into_iter()
        .map(|mut v| {
            v.sort_unstable_by(f64::total_cmp);
            (percentile(&v, 0.025), percentile(&v, 0.975))
        })
        .collect()
}

/// One learner's row of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareRow {
    /// The experiment.
    pub name: String,
    /// What the learner is.
    pub learner: String,
    /// Runs.
    pub runs: usize,
    /// Trials per run.
    pub trials: u32,
    /// Final steps, mean ± CI over runs.
    pub final_steps: Estimate,
    /// Final failure, mean ± CI over runs.
    pub final_failure: Estimate,
    /// Trials to 90 % success, mean ± CI over runs (runs that never got there count as `trials`).
    pub trials_to_success: Estimate,
    /// Runs that reached 90 % success.
    pub reached: usize,
    /// IQM of the final failure over runs.
    pub iqm_failure: f64,
    /// Its 95 % stratified-bootstrap interval.
    pub iqm_ci: (f64, f64),
}

/// The statistics of each run of one experiment, read again from its folder, by run number: a
/// blocks experiment's trials from `trials.csv`, a chain experiment's from `chain.csv`, a trial
/// counted as solved by [`chain_trial_reached`]. The report takes them from [`Loaded::outcomes`]
/// instead, from the pass that loaded the folder ([`loaded_stats`]); this second reading is for a
/// file whose runs' records are not in trial order, and the reference the streamed ones are
/// tested against.
pub fn experiment_stats(exp: &Loaded) -> Result<Vec<RunStats>, ReportError> {
    let config = &exp.manifest.config;
    let n_trials = config.trials;
    let runs: BTreeMap<u32, RunTrials> = match config.task {
        TaskConfig::Blocks { .. } => fold_trials(
            &exp.dir,
            &exp.manifest,
            BTreeMap::new,
            |m: &mut BTreeMap<u32, RunTrials>, r: &TrialRecord| {
                m.entry(r.run)
                    .or_default()
                    .0
                    .push((r.trial, r.steps, r.solved))
            },
        )?,
        TaskConfig::Chain { .. } => {
            let n_quit = config.n_quit;
            fold_chain(
                &exp.dir,
                &exp.manifest,
                BTreeMap::new,
                |m: &mut BTreeMap<u32, RunTrials>, r: &ChainRecord| {
                    m.entry(r.run).or_default().0.push((
                        r.trial,
                        r.steps,
                        chain_trial_reached(r.steps, n_quit),
                    ))
                },
            )?
        }
    };
    Ok(runs
        .into_values()
        .map(|mut t| run_stats(&mut t.0, n_trials))
        .collect())
}

/// The statistics of each run of one experiment, by run number: those [`load`](crate::report::load)
/// streamed into [`Loaded::outcomes`], without reading the folder again; [`experiment_stats`]
/// only if a run's records were not in trial order.
pub fn loaded_stats(exp: &Loaded) -> Result<Vec<RunStats>, ReportError> {
    match exp.outcomes.stats() {
        Some(stats) => Ok(stats),
        None => experiment_stats(exp),
    }
}

/// The row of one experiment, from the statistics of its runs ([`loaded_stats`]).
pub fn row(exp: &Loaded, learner: &str) -> Result<CompareRow, ReportError> {
    Ok(row_of(exp, learner, &loaded_stats(exp)?))
}

/// The row of one experiment from its runs' statistics ([`experiment_stats`]).
fn row_of(exp: &Loaded, learner: &str, stats: &[RunStats]) -> CompareRow {
    let n_trials = exp.manifest.config.trials;
    let failures: Vec<f64> = stats.iter().map(|s| s.final_failure).collect();
    CompareRow {
        name: exp.manifest.name.clone(),
        learner: learner.to_string(),
        runs: stats.len(),
        trials: n_trials,
        final_steps: Estimate::of(stats.iter().map(|s| s.final_steps)),
        final_failure: Estimate::of(failures.iter().copied()),
        trials_to_success: Estimate::of(stats.iter().map(|s| s.trials_to_success as f64)),
        reached: stats.iter().filter(|s| s.reached).count(),
        iqm_failure: iqm(&failures),
        iqm_ci: bootstrap_iqm(&[failures], BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED),
    }
}

/// The rows of the learners present in the folder, in [`LEARNERS`] order, on the paper's task.
pub fn rows(exps: &BTreeMap<String, Loaded>) -> Result<Vec<CompareRow>, ReportError> {
    rows_of(exps, &learners_on(None))
}

/// The rows of `learners` present in the folder, in their order.
fn rows_of(
    exps: &BTreeMap<String, Loaded>,
    learners: &[(String, &'static str)],
) -> Result<Vec<CompareRow>, ReportError> {
    learners
        .iter()
        .filter_map(|(name, learner)| exps.get(name).map(|e| row(e, learner)))
        .collect()
}

/// The experiments of one master seed: the seed and the experiments run at it, by name.
pub type SeedGroup<'a> = (u64, &'a BTreeMap<String, Loaded>);

/// One learner at one master seed.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedCell {
    /// Runs at this seed.
    pub runs: usize,
    /// Final failure, mean ± CI over this seed's runs.
    pub final_failure: Estimate,
    /// IQM of the final failure over this seed's runs.
    pub iqm_failure: f64,
}

/// One learner's row of the table across master seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedRow {
    /// The experiment.
    pub name: String,
    /// What the learner is.
    pub learner: String,
    /// Per master seed, in the order of the groups given, `None` where the learner was not run.
    pub cells: Vec<(u64, Option<SeedCell>)>,
    /// The lowest and highest of the seeds' mean final failures.
    pub spread: (f64, f64),
    /// Final failure, mean ± CI over the runs of every seed present, pooled.
    pub pooled_failure: Estimate,
    /// IQM of the final failure over those runs.
    pub pooled_iqm: f64,
    /// Its 95 % stratified-bootstrap interval, one stratum per seed.
    pub pooled_ci: (f64, f64),
}

/// Per learner of the first group (in the order given), per group: the final failure of each
/// run, `None` where the group lacks the learner. Each folder's runs are those its load streamed
/// ([`loaded_stats`]).
type Failures = Vec<(String, &'static str, Vec<(u64, Option<Vec<f64>>)>)>;

fn failures_by_seed(
    groups: &[SeedGroup<'_>],
    learners: &[(String, &'static str)],
) -> Result<Failures, ReportError> {
    let Some(&(_, own)) = groups.first() else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for (name, learner) in learners.iter().filter(|(n, _)| own.contains_key(n)) {
        let row = groups
            .iter()
            .map(|&(seed, exps)| {
                let failures = exps
                    .get(name)
                    .map(|e| loaded_stats(e).map(|s| s.iter().map(|s| s.final_failure).collect()))
                    .transpose()?;
                Ok((seed, failures))
            })
            .collect::<Result<Vec<_>, ReportError>>()?;
        out.push((name.clone(), *learner, row));
    }
    Ok(out)
}

fn seed_rows_of(failures: &Failures) -> Vec<SeedRow> {
    failures
        .iter()
        .map(|(name, learner, per_seed)| {
            let cells: Vec<(u64, Option<SeedCell>)> = per_seed
                .iter()
                .map(|(seed, f)| {
                    let cell = f.as_ref().map(|f| SeedCell {
                        runs: f.len(),
                        final_failure: Estimate::of(f.iter().copied()),
                        iqm_failure: iqm(f),
                    });
                    (*seed, cell)
                })
                .collect();
            let means = cells
                .iter()
                .filter_map(|(_, c)| c.as_ref().map(|c| c.final_failure.mean));
            let spread = means.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), m| {
                (lo.min(m), hi.max(m))
            });
            let strata: Vec<Vec<f64>> = per_seed.iter().filter_map(|(_, f)| f.clone()).collect();
            let pooled: Vec<f64> = strata.concat();
            SeedRow {
                name: name.to_string(),
                learner: learner.to_string(),
                cells,
                spread,
                pooled_failure: Estimate::of(pooled.iter().copied()),
                pooled_iqm: iqm(&pooled),
                pooled_ci: bootstrap_iqm(&strata, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED),
            }
        })
        .collect()
}

/// The rows of the table across master seeds on the paper's task: one per learner of the first
/// group (the folder's own seed), in [`LEARNERS`] order, with a cell per group.
pub fn seed_rows(groups: &[SeedGroup<'_>]) -> Result<Vec<SeedRow>, ReportError> {
    Ok(seed_rows_of(&failures_by_seed(groups, &learners_on(None))?))
}

/// The table across master seeds, in Markdown.
fn seed_table(rows: &[SeedRow], seeds: &[u64]) -> String {
    let mut md = String::from("| learner | experiment |");
    for s in seeds {
        let _ = write!(md, " seed {s}: final failure, IQM |");
    }
    md.push_str(" spread of the seed means (min–max) | all seeds pooled: runs, final failure, IQM [95 % CI] |
|---|---|");
    md.push_str(&"---|".repeat(seeds.len() + 2));
    md.push('\n');
    for r in rows {
        let _ = write!(md, "| {} | `{}` |", r.learner, r.name);
        for (_, cell) in &r.cells {
            match cell {
                Some(c) => {
                    let _ = write!(
                        md,
                        " {}, {:.1} % |",
                        pct(&c.final_failure),
                        100.0 * c.iqm_failure
                    );
                }
                None => md.push_str(" — |"),
            }
        }
        let present = r.cells.iter().filter(|(_, c)| c.is_some()).count();
        if present > 1 {
            let _ = write!(
                md,
                " {:.1}–{:.1} % |",
                100.0 * r.spread.0,
                100.0 * r.spread.1
            );
        } else {
            md.push_str(" — (one seed) |");
        }
        let _ = writeln!(
            md,
            " {}, {}, {:.1} % [{:.1}, {:.1}] |",
            r.pooled_failure.n,
            pct(&r.pooled_failure),
            100.0 * r.pooled_iqm,
            100.0 * r.pooled_ci.0,
            100.0 * r.pooled_ci.1
        );
    }
    md
}

/// Writes the performance-profile figure `file` into `dir`: per learner, the profile of its
/// runs' final success rates (1 − final failure), pooled over the seeds present, with its 95 %
/// stratified-bootstrap band (one stratum per seed). `task` names the task in the title
/// (empty for the paper's).
fn profile_figure(
    dir: &Path,
    failures: &Failures,
    seeds: &[u64],
    file: &str,
    task: &str,
) -> Result<PathBuf, ReportError> {
    let taus = profile_taus();
    let series: Vec<Series> = failures
        .iter()
        .map(|(_, learner, per_seed)| {
            let strata: Vec<Vec<f64>> = per_seed
                .iter()
                .filter_map(|(_, f)| f.as_ref().map(|f| f.iter().map(|x| 1.0 - x).collect()))
                .collect();
            let pooled = strata.concat();
            let fractions = profile(&pooled, &taus);
            let band = profile_band(&strata, &taus, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED);
            Series {
                name: format!("{learner} ({} runs)", pooled.len()),
                points: taus.iter().copied().zip(fractions).collect(),
                band: Some(
                    taus.iter()
                        .zip(band)
                        .map(|(&t, (lo, hi))| (t, lo, hi))
                        .collect(),
                ),
            }
        })
        .collect();
    let path = dir.join(file);
    let seeds = seeds
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join(", ");
    line_chart(
        &path,
        &format!("Performance profiles{task}: final success rate, master seeds {seeds} pooled"),
        "τ (final success rate)",
        "fraction of runs with final success > τ",
        &series,
        Some((0.0, 1.0)),
    )?;
    Ok(path)
}

/// What [`section`] makes: its Markdown, the figures it wrote and the rows of each task's table
/// at the folder's own seed (for the consistency section's comparison, [`crate::consistency`]).
#[derive(Clone, Debug)]
pub struct Section {
    /// The section's Markdown.
    pub markdown: String,
    /// The figures it wrote.
    pub figures: Vec<PathBuf>,
    /// The rows of each task's first table, by task: the goal's name (`hold-green`, …), or
    /// `chain` for the long chain; only tasks with a row.
    pub rows: BTreeMap<String, Vec<CompareRow>>,
}

/// The section's Markdown, and the figures it writes into `dir`: its introduction, then for the
/// paper's 4-block task and for each other task ([`OTHER_GOALS`]) whose experiments the folder
/// holds: the table at the folder's own seed, the learners it misses (the paper's task only),
/// the table across master seeds (when the seed folders hold one of its learners), and its
/// performance-profile figure. `groups` are the experiments of each master seed, the folder's
/// own (`exps`) first, then the seed folders'.
pub fn section(
    dir: &Path,
    exps: &BTreeMap<String, Loaded>,
    groups: &[SeedGroup<'_>],
) -> Result<Section, ReportError> {
    let mut md = format!(
        "\n## Comparison of learners\n\nThe paper's learners beside later ones (docs/compare.md explains each result), on the 4-block task at the same seed and scale. Final steps and failure are per run over the final window (the last 100 trials; the last tenth of runs shorter than 1000 trials), mean ± 95 % CI over runs. \"Trials to 90 % success\" is per run the first trial count t ≥ {SUCCESS_WINDOW} after which trials t − {SUCCESS_WINDOW} … t − 1 succeeded at least 90 % of the time; a run that never got there counts as its number of trials (so the mean is then a lower bound), and \"reached\" says how many runs got there. The IQM (interquartile mean, Agarwal et al. 2021) of the final failure drops the best and worst quarter of the runs; its interval is a 95 % stratified-bootstrap percentile interval ({BOOTSTRAP_RESAMPLES} resamples of the runs, one stratum per task, generator seed {BOOTSTRAP_SEED}).\n\n"
    );
    let mut figures = Vec::new();
    let mut by_task = BTreeMap::new();
    let paper = learners_on(None);
    let (tables, figure, rows) = task_tables(dir, exps, groups, &paper, None)?;
    md.push_str(&tables);
    figures.extend(figure);
    if !rows.is_empty() {
        by_task.insert(deictic_blocks::Goal::HoldGreen.name().to_string(), rows);
    }
    for (goal, suffix) in OTHER_GOALS {
        let learners = learners_on(Some(suffix));
        if !learners.iter().any(|(n, _)| exps.contains_key(n)) {
            continue;
        }
        let _ = write!(
            md,
            "\n### On the task \"{}\"\n\nThe same learners with the same parameters on 4-block piles of the same generator, with only the goal changed (docs/model.md, \"Other blocks tasks\"): {}. Piles that already meet the goal, or cannot reach it, are redrawn; the difficulty classes count the blocks that must move before the last move.\n\n",
            goal.name(),
            goal.description(),
        );
        let (tables, figure, rows) = task_tables(dir, exps, groups, &learners, Some(suffix))?;
        md.push_str(&tables);
        figures.extend(figure);
        if !rows.is_empty() {
            by_task.insert(goal.name().to_string(), rows);
        }
    }
    let chain = chain_learners();
    if let Some(first) = chain.iter().find_map(|(n, _)| exps.get(n)) {
        let c = &first.manifest.config;
        let _ = write!(
            md,
            "\n### On the long chain\n\nThe `chain-long-*` experiments (docs/beyond.md, \"The long chain\"; `cargo xtask compare` runs them too): every learner on a 12-state chain with s2~s5 and s7~s10 aliased, with the look that reveals the state or without it, the chain's learning parameters for all, {} trials per run. The same measures as on the blocks tasks, where they apply: final steps are overt steps per trial (the optimum is 12), and a trial fails if it takes its `n_quit` = {} overt steps without reaching the goal (`chain.csv` records a trial's overt steps, not how it ended, so a trial of {} steps counts as failed and every shorter one as reached). The difficulty classes and overestimation of the blocks tables do not apply. docs/beyond.md's long-chain table adds all steps, the greedy-a_r fraction and the verdict of its decision rule.\n\n",
            c.trials,
            c.n_quit,
            c.n_quit,
        );
        let (tables, figure, rows) = task_tables(dir, exps, groups, &chain, Some(CHAIN_TASK))?;
        md.push_str(&tables);
        figures.extend(figure);
        if !rows.is_empty() {
            by_task.insert(CHAIN_TASK.to_string(), rows);
        }
    }
    Ok(Section {
        markdown: md,
        figures,
        rows: by_task,
    })
}

/// The tables, the profile figure and the first table's rows of one task: `learners` are its experiments (with what
/// each is), `suffix` its goal's suffix (`None` for the paper's task). No figure when the
/// folder holds none of the learners.
fn task_tables(
    dir: &Path,
    exps: &BTreeMap<String, Loaded>,
    groups: &[SeedGroup<'_>],
    learners: &[(String, &'static str)],
    suffix: Option<&str>,
) -> Result<(String, Option<PathBuf>, Vec<CompareRow>), ReportError> {
    let failures = failures_by_seed(groups, learners)?;
    let rows = rows_of(exps, learners)?;
    let mut md = String::from("| learner | experiment | runs × trials | final steps | final failure | trials to 90 % success | reached | IQM final failure [95 % CI] |\n|---|---|---|---|---|---|---|---|\n");
    for r in &rows {
        let _ = writeln!(
            md,
            "| {} | `{}` | {} × {} | {:.2} ± {:.2} | {} | {:.0} ± {:.0} | {}/{} | {:.1} % [{:.1}, {:.1}] |",
            r.learner,
            r.name,
            r.runs,
            r.trials,
            r.final_steps.mean,
            r.final_steps.ci95,
            pct(&r.final_failure),
            r.trials_to_success.mean,
            r.trials_to_success.ci95,
            r.reached,
            r.runs,
            100.0 * r.iqm_failure,
            100.0 * r.iqm_ci.0,
            100.0 * r.iqm_ci.1
        );
    }
    let missing: Vec<String> = learners
        .iter()
        .filter(|(n, _)| !exps.contains_key(n))
        .map(|(n, _)| format!("`{n}`"))
        .collect();
    if !missing.is_empty() {
        let _ = writeln!(
            md,
            "\nNot in this folder (run `cargo xtask compare`): {}.",
            missing.join(", ")
        );
    }
    if rows.is_empty() {
        return Ok((md, None, rows));
    }
    let seeds: Vec<u64> = groups.iter().map(|(s, _)| *s).collect();
    let seeded = failures
        .iter()
        .any(|(_, _, cells)| cells.iter().skip(1).any(|(_, f)| f.is_some()));
    if seeded {
        let seed_list = seeds
            .iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(", ");
        let heading = if suffix.is_some() { "####" } else { "###" };
        let _ = write!(
            md,
            "\n{heading} Across master seeds\n\nThe same learners at master seeds {seed_list} (the folders `NAME/` and `{prefix}S/NAME/`, the same configs but the seed). Per seed: the final failure, mean ± 95 % CI over that seed's runs, and its IQM. The spread is the lowest and the highest of the seeds' mean final failures (min–max over the seeds present). Pooled: all runs of every seed present, the IQM's interval a 95 % stratified-bootstrap percentile interval with one stratum per seed ({BOOTSTRAP_RESAMPLES} resamples, generator seed {BOOTSTRAP_SEED}).\n\n",
            prefix = crate::seeds::SEED_FOLDER_PREFIX
        );
        md.push_str(&seed_table(&seed_rows_of(&failures), &seeds));
    }
    let name = profile_figure_name(suffix);
    let task = match suffix {
        None => String::new(),
        Some(CHAIN_TASK) => " on the long chain".to_string(),
        Some(s) => format!(" on {s}"),
    };
    let figure = profile_figure(dir, &failures, &seeds, &name, &task)?;
    let shown = if seeded {
        "every master seed present pooled, one stratum per seed"
    } else {
        "the folder's one master seed"
    };
    let _ = write!(
        md,
        "\nPerformance profiles (Agarwal et al. 2021): per learner, the fraction of its runs whose final success rate (1 − final failure) exceeds τ, for τ from 0 to 1 in steps of {step}, over the runs of {shown}; the band is the 95 % stratified-bootstrap percentile band of that fraction at each τ (the IQM's resamples: {BOOTSTRAP_RESAMPLES}, generator seed {BOOTSTRAP_SEED}). Where one learner's curve lies above another's, more of its runs clear that success rate.\n\n![{name}]({name})\n",
        step = 1.0 / (PROFILE_POINTS - 1) as f64,
    );
    Ok((md, Some(figure), rows))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chain_learners_are_the_long_chain_experiments_in_order() {
        let names: Vec<&str> = CHAIN_LEARNERS.iter().map(|(n, _)| *n).collect();
        assert_eq!(names, names::CHAIN_LONG);
        assert_eq!(
            profile_figure_name(Some(CHAIN_TASK)),
            "compare-profiles-chain.svg"
        );
        // n_quit = 100: a trial of 100 overt steps was given up, one of 99 reached the goal.
        assert!(chain_trial_reached(12, 100) && chain_trial_reached(99, 100));
        assert!(!chain_trial_reached(100, 100));
    }

    #[test]
    fn the_iqm_drops_a_quarter_at_each_end() {
        assert_eq!(iqm(&[1.0, 2.0, 3.0, 4.0]), 2.5);
        // n = 8: drop 2 each end, mean of 3, 4, 5, 6.
        assert_eq!(iqm(&[8.0, 1.0, 7.0, 2.0, 6.0, 3.0, 5.0, 4.0]), 4.5);
        // n = 5: ⌊5/4⌋ = 1 each end: mean of 2, 3, 100 → the outlier at 1000 is dropped.
        assert_eq!(iqm(&[1.0, 2.0, 3.0, 100.0, 1000.0]), 35.0);
        assert_eq!(iqm(&[3.0]), 3.0);
        assert_eq!(iqm(&[]), 0.0);
    }

    #[test]
    fn the_bootstrap_is_seeded_brackets_the_iqm_and_collapses_on_constant_data() {
        let values: Vec<f64> = (0..40).map(|i| (i % 10) as f64 / 10.0).collect();
        let (lo, hi) = bootstrap_iqm(std::slice::from_ref(&values), 500, BOOTSTRAP_SEED);
        let point = iqm(&values);
        assert!(lo <= point && point <= hi, "{lo} ≤ {point} ≤ {hi}");
        assert!(hi - lo > 0.0 && hi - lo < 0.5);
        assert_eq!(
            bootstrap_iqm(std::slice::from_ref(&values), 500, BOOTSTRAP_SEED),
            (lo, hi),
            "the same seed, the same interval"
        );
        assert_ne!(bootstrap_iqm(&[values], 500, 7), (lo, hi));
        assert_eq!(bootstrap_iqm(&[vec![0.25; 30]], 100, 1), (0.25, 0.25));
        // Two strata are each resampled at their own size: a stratum of zeros and one of ones,
        // 10 each, give every resample 10 zeros and 10 ones, so the IQM is always 0.5.
        assert_eq!(
            bootstrap_iqm(&[vec![0.0; 10], vec![1.0; 10]], 200, 3),
            (0.5, 0.5)
        );
    }

    #[test]
    fn the_profile_is_the_fraction_of_runs_above_each_threshold() {
        // Four runs with final failures 80 %, 50 %, 50 % and 10 %: final success rates 0.2,
        // 0.5, 0.5 and 0.9 (as computed, 1 − 0.8 is a little below 0.2).
        let scores: Vec<f64> = [0.8, 0.5, 0.5, 0.1].iter().map(|f| 1.0 - f).collect();
        let taus = [0.0, 0.1, 0.2, 0.3, 0.49, 0.5, 0.6, 0.89, 0.9, 1.0];
        assert_eq!(
            profile(&scores, &taus),
            vec![1.0, 1.0, 0.75, 0.75, 0.75, 0.25, 0.25, 0.25, 0.0, 0.0]
        );
        // On the grid: τ = 0, 0.01, …, 1, so τ = 0.2 is point 20 and τ = 0.5 point 50; a score
        // equal to τ does not exceed it.
        let grid = profile_taus();
        assert_eq!(grid.len(), PROFILE_POINTS);
        assert_eq!(
            (grid[0], grid[20], grid[50], grid[100]),
            (0.0, 0.2, 0.5, 1.0)
        );
        let p = profile(&scores, &grid);
        assert_eq!(
            (p[0], p[19], p[20], p[49], p[50], p[89], p[90]),
            (1.0, 1.0, 0.75, 0.75, 0.25, 0.25, 0.0)
        );
        // A run that never succeeds is below every τ ≥ 0; no runs: 0 everywhere.
        assert_eq!(profile(&[0.0, 1.0], &[0.0, 0.5, 1.0]), vec![0.5, 0.5, 0.0]);
        assert_eq!(profile(&[], &[0.0, 0.5]), vec![0.0, 0.0]);
    }

    #[test]
    fn the_profile_band_is_seeded_brackets_the_profile_and_collapses_on_constant_data() {
        let scores: Vec<f64> = (0..40).map(|i| (i % 10) as f64 / 10.0).collect();
        let taus = profile_taus();
        let point = profile(&scores, &taus);
        let band = profile_band(std::slice::from_ref(&scores), &taus, 500, BOOTSTRAP_SEED);
        assert_eq!(band.len(), taus.len());
        for ((lo, hi), p) in band.iter().zip(&point) {
            assert!(lo <= p && p <= hi, "{lo} ≤ {p} ≤ {hi}");
        }
        // At and above the highest score (0.9) no resample has a run above τ.
        assert!(band[90..].iter().all(|&b| b == (0.0, 0.0)));
        assert!(band[89].1 > 0.0);
        assert!(band[45].1 - band[45].0 > 0.0);
        assert_eq!(
            profile_band(std::slice::from_ref(&scores), &taus, 500, BOOTSTRAP_SEED),
            band
        );
        // Constant runs: every resample is the sample.
        let flat = profile_band(&[vec![0.5; 20]], &[0.4, 0.5], 100, 1);
        assert_eq!(flat, vec![(1.0, 1.0), (0.0, 0.0)]);
        // Strata keep their sizes: 10 zeros and 10 ones give every resample half above 0.5.
        assert_eq!(
            profile_band(&[vec![0.0; 10], vec![1.0; 10]], &[0.5], 200, 3),
            vec![(0.5, 0.5)]
        );
    }

    #[test]
    fn trials_to_success_is_the_first_trailing_window_at_ninety_percent() {
        // 300 trials: the first 150 fail, then all succeed. The window of trials t − 100 … t − 1
        // holds t − 150 successes for 150 ≤ t ≤ 250, so it first reaches 90 at t = 240.
        let mut trials: Vec<(u32, u32, bool)> = (0..300).map(|t| (t, 5, t >= 150)).collect();
        trials.reverse(); // any order
        let s = run_stats(&mut trials, 300);
        assert_eq!(s.trials_to_success, 240);
        assert!(s.reached);
        // Final window of 300 trials: the last 30 (a tenth), all solved in 5 steps.
        assert_eq!((s.final_steps, s.final_failure), (5.0, 0.0));
        // Never at 90 %: 85 % success throughout counts as the run's trials.
        let mut trials: Vec<(u32, u32, bool)> = (0..200).map(|t| (t, 30, t % 20 >= 3)).collect();
        let s = run_stats(&mut trials, 200);
        assert_eq!((s.trials_to_success, s.reached), (200, false));
        assert!((s.final_failure - 0.15).abs() < 1e-12);
    }
}
