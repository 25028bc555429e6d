//! `deictic report`: figures (SVG, laid out like the paper's) and `report.md` for one result
//! folder, or for a folder of result folders (a reproduction), whose report has the claims table
//! C1–C10 (docs/reproduction.md, "Claims"): the claim, the measured value with its 95 % CI over
//! runs, reproduced or not, and the configuration used. Each claim's test is stated in the table
//! itself. Claims C4–C10 are pooled over the master seeds found (`DIR/NAME/` and the seed folders
//! `DIR/seed-S/NAME/` of [`crate::seeds`]), with each seed's own value and verdict beside them.

use crate::analysis::{
    chain_final_values, chain_policy_instability, final_window, first_window, onset,
    overestimation_estimate, ratio_to_count_optimum, ratio_to_optimal, window_estimate,
};
use crate::plots;
use crate::seeds::{check_poolable, pool, seed_folders};
use deictic_experiments::config::{ExperimentConfig, LearnerConfig, TaskConfig};
use deictic_experiments::output::{
    read_chain, read_checked, read_manifest, read_trials, write_atomic, Manifest, OutputError,
};
use deictic_experiments::records::{summarize, Estimate, SummaryRow, TrialRecord, CLASS_NAMES};
use deictic_mdp::{solve_bfs, Chain, ChainState};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Why a report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The folder given is not a result folder or a folder of them.
    #[error("{0}")]
    Input(String),
    /// A result file is missing, unreadable or altered.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A figure could not be drawn.
    #[error("drawing a figure: {0}")]
    Plot(#[from] std::io::Error),
}

/// One experiment's data, loaded and checked.
pub struct Loaded {
    /// Its folder.
    pub dir: PathBuf,
    /// Its manifest.
    pub manifest: Manifest,
    /// Trial records (blocks experiments).
    pub trials: Vec<TrialRecord>,
    /// Summary rows (blocks experiments).
    pub summary: Vec<SummaryRow>,
    /// Chain records (chain experiments).
    pub chain: Vec<deictic_experiments::runner::ChainRecord>,
    /// The master seeds whose runs it holds: the config's seed for a result folder; several, in
    /// pooling order, for runs pooled across seeds ([`crate::seeds::pool`]).
    pub seeds: Vec<u64>,
}

/// Loads a result folder, checking every data file against the manifest's checksums.
pub fn load(dir: &Path) -> Result<Loaded, ReportError> {
    let manifest = read_manifest(dir)?;
    let (trials, summary, chain) = match manifest.config.task {
        TaskConfig::Blocks { .. } => {
            let trials = read_trials(dir, &manifest)?;
            read_checked(dir, &manifest, "summary.csv")?;
            let summary = summarize(&trials, manifest.config.trials);
            (trials, summary, Vec::new())
        }
        TaskConfig::Chain { .. } => (Vec::new(), Vec::new(), read_chain(dir, &manifest)?),
    };
    Ok(Loaded {
        dir: dir.to_path_buf(),
        seeds: vec![manifest.config.seed],
        manifest,
        trials,
        summary,
        chain,
    })
}

/// The discount of the paper's chain example (Section 3, Figure 6a): the γ of claim C1.
pub const PAPER_CHAIN_GAMMA: f64 = 0.8;

/// V* of the chain of Figure 5 (states s0 … s(length−1)) for discount `gamma`, by the exact solver.
fn v_star_chain(length: u8, reward: f64, gamma: f64) -> Vec<f64> {
    let chain = Chain::new(length, reward);
    let sol = solve_bfs(&chain, gamma).expect("a checked config's gamma is in [0, 1)");
    (0..length)
        .map(|k| sol.value(&ChainState(k)).expect("a chain state"))
        .collect()
}

/// The discount γ of an experiment's learner; `None` for the random agent, which has none.
fn learner_gamma(learner: &LearnerConfig) -> Option<f64> {
    match learner {
        LearnerConfig::Lion(p) => Some(p.gamma),
        LearnerConfig::PlainQ(p) => Some(p.gamma),
        LearnerConfig::VarianceSubtraction(p) => Some(p.gamma),
        LearnerConfig::Random => None,
    }
}

/// Whether an experiment's learner keeps value estimates: the random agent does not, so it has
/// no overestimation fraction (Figure 14, claim C6) and no lions to label.
fn has_value_estimates(learner: &LearnerConfig) -> bool {
    learner_gamma(learner).is_some()
}

/// Draws the figures of one experiment into its folder; returns the files written.
pub fn figures(exp: &Loaded, random: Option<&Loaded>) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    let dir = &exp.dir;
    let config = &exp.manifest.config;
    let mut put = |name: &str| {
        let p = dir.join(name);
        written.push(p.clone());
        p
    };
    match config.task {
        TaskConfig::Chain {
            length,
            goal_reward,
            fixed_policy,
            ..
        } => {
            // Figure 6a's reference values for this experiment's own discount (config checks
            // hold chain experiments to plain Q, which has one; the paper's γ otherwise).
            let gamma = learner_gamma(&config.learner).unwrap_or(PAPER_CHAIN_GAMMA);
            let v_star = v_star_chain(length, goal_reward, gamma);
            let v_i = chain_final_values(&exp.chain);
            let name = if fixed_policy {
                "fig6.svg"
            } else {
                "fig6-free-policy.svg"
            };
            plots::figure6(&put(name), &v_star, &v_i)?;
        }
        TaskConfig::Blocks { generator, .. } => {
            let run0: Vec<u32> = exp
                .trials
                .iter()
                .filter(|r| r.run == 0)
                .map(|r| r.steps)
                .collect();
            let outliers = matches!(generator, deictic_blocks::PileGenerator::Outliers { .. });
            if outliers {
                plots::figure15(&put("fig15.svg"), &exp.summary)?;
            } else {
                plots::figure10(&put("fig10.svg"), &run0)?;
                let random_rows = random.map_or(&[][..], |r| r.summary.as_slice());
                plots::figure11(&put("fig11.svg"), &exp.summary, random_rows)?;
                plots::figure12(&put("fig12.svg"), &exp.summary)?;
                plots::figure13(&put("fig13.svg"), &exp.summary)?;
                // Figure 14 plots the fraction of value updates that overestimated: a learner
                // without value estimates (the random agent) has none to plot.
                if has_value_estimates(&config.learner) {
                    plots::figure14(&put("fig14.svg"), &exp.summary)?;
                    if exp.trials.iter().any(|r| r.labelled.iter().any(|&n| n > 0)) {
                        plots::figure14_truth(&put("fig14-truth.svg"), &exp.summary)?;
                    }
                }
            }
        }
    }
    Ok(written)
}

/// Whether a claim was reproduced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The measurement meets the claim's stated test.
    Reproduced,
    /// It does not.
    NotReproduced,
    /// The experiment it needs is not in the folder.
    Missing,
}

impl Verdict {
    fn of(ok: bool) -> Self {
        if ok {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        }
    }

    /// The short wording of a single seed's verdict beside a pooled one.
    pub fn short(self) -> &'static str {
        match self {
            Verdict::Reproduced => "pass",
            Verdict::NotReproduced => "fail",
            Verdict::Missing => "missing",
        }
    }

    /// The table's wording.
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::NotReproduced => "**not reproduced**",
            Verdict::Missing => "missing (experiment not run)",
        }
    }
}

/// One row of the claims table.
#[derive(Clone, Debug)]
pub struct ClaimRow {
    /// C1 … C10.
    pub id: &'static str,
    /// The paper's claim and the test applied.
    pub claim: String,
    /// What was measured (with 95 % CIs).
    pub measured: String,
    /// The verdict.
    pub verdict: Verdict,
    /// The experiment(s) and key parameters used.
    pub config: String,
    /// The tested quantities in a few words (means only where space is short): what is shown
    /// for each seed beside a pooled value. Empty for C1–C3.
    pub headline: String,
    /// For a row pooled over master seeds (C4–C10 when seed folders are found): each seed's own
    /// result, in seed order. Empty otherwise.
    pub per_seed: Vec<SeedClaim>,
}

/// One master seed's own result for a claim whose row pools several seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedClaim {
    /// The master seed.
    pub seed: u64,
    /// The verdict on that seed's runs alone.
    pub verdict: Verdict,
    /// Its [`ClaimRow::headline`].
    pub headline: String,
}

/// The claims evaluated on the runs of every master seed pooled (C4–C10); C1–C3 (the chain and
/// its exact solution) are evaluated on the folder's own runs only.
pub const POOLED_CLAIMS: [&str; 7] = ["C4", "C5", "C6", "C7", "C8", "C9", "C10"];

/// `rows` (claims evaluated on pooled runs) with each seed's own result attached to the rows of
/// [`POOLED_CLAIMS`]: `per_seed` holds, per master seed in order, the claims evaluated on that
/// seed's runs alone. With fewer than two seeds nothing is attached (the rows are one seed's).
pub fn with_per_seed(mut rows: Vec<ClaimRow>, per_seed: &[(u64, Vec<ClaimRow>)]) -> Vec<ClaimRow> {
    if per_seed.len() < 2 {
        return rows;
    }
    for row in rows.iter_mut().filter(|r| POOLED_CLAIMS.contains(&r.id)) {
        row.per_seed = per_seed
            .iter()
            .map(|(seed, seed_rows)| {
                let own = seed_rows.iter().find(|r| r.id == row.id);
                SeedClaim {
                    seed: *seed,
                    verdict: own.map_or(Verdict::Missing, |r| r.verdict),
                    headline: own
                        .map_or_else(|| "not evaluated".to_string(), |r| r.headline.clone()),
                }
            })
            .collect();
    }
    rows
}

fn est(e: &Estimate) -> String {
    format!("{:.2} ± {:.2}", e.mean, e.ci95)
}

/// `easy X, intermediate Y, …`: one value per class, each written by `show`.
fn by_class<T>(values: &[T], show: impl Fn(&T) -> String) -> String {
    values
        .iter()
        .zip(CLASS_NAMES)
        .map(|(v, name)| format!("{name} {}", show(v)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn pct(e: &Estimate) -> String {
    format!("{:.1} % ± {:.1}", 100.0 * e.mean, 100.0 * e.ci95)
}

/// A short description of an experiment's config for the table.
pub fn describe_config(c: &ExperimentConfig) -> String {
    describe_config_runs(
        c,
        &format!("{} runs", c.runs),
        &format!(", seed {}", c.seed),
    )
}

/// [`describe_config`] of a loaded experiment: for runs pooled over several master seeds, the
/// seeds and the runs per seed in place of the config's seed.
pub fn describe_loaded(exp: &Loaded) -> String {
    let c = &exp.manifest.config;
    match exp.seeds.as_slice() {
        [] | [_] => describe_config(c),
        seeds => describe_config_runs(
            c,
            &format!(
                "{} runs ({} at each of seeds {}, pooled)",
                c.runs,
                c.runs / seeds.len() as u32,
                seeds
                    .iter()
                    .map(u64::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            "",
        ),
    }
}

/// [`describe_config`] with `runs` (e.g. `200 runs`) in place of the runs and `seed` (e.g.
/// `, seed 1991`, or empty) after n_quit.
fn describe_config_runs(c: &ExperimentConfig, runs: &str, seed: &str) -> String {
    let learner = match c.learner {
        LearnerConfig::Lion(p) => {
            let text = format!(
                "lion α={} α'={} γ={} p={} p'={} n={} non-lion error={:?} restore view={} suppression={:?}",
                p.alpha, p.alpha_prime, p.gamma, p.p, p.p_prime, p.cycle_length, p.non_lion_error, p.restore_view.as_bool(), p.suppression
            );
            // An oracle lion says so (nothing is added for the default, so reports stay the same).
            if p.oracle.is_off() {
                text
            } else {
                format!("{text} ORACLE={} (diagnostic)", p.oracle.name())
            }
        }
        LearnerConfig::PlainQ(p) => format!("plain Q α={} γ={} p={}", p.alpha, p.gamma, p.p),
        LearnerConfig::VarianceSubtraction(p) => format!(
            "variance subtraction α={} α'={} γ={} k={} {}",
            p.alpha,
            p.alpha_prime,
            p.gamma,
            p.k,
            p.spread.name()
        ),
        LearnerConfig::Random => "random".to_string(),
    };
    format!(
        "`{}`: {runs} × {} trials, n_quit={}{seed}; {}",
        c.name, c.trials, c.n_quit, learner
    )
}

fn missing(id: &'static str, claim: &str, needs: &str) -> ClaimRow {
    ClaimRow {
        id,
        claim: claim.to_string(),
        measured: format!("needs `{needs}`"),
        verdict: Verdict::Missing,
        config: String::new(),
        headline: format!("needs `{needs}`"),
        per_seed: Vec::new(),
    }
}

/// Steady-state (final window) figures of a blocks experiment.
struct Final {
    steps: Estimate,
    failure: Estimate,
    class_failure: Vec<Estimate>,
}

fn final_of(exp: &Loaded) -> Final {
    let w = final_window(exp.manifest.config.trials);
    Final {
        steps: window_estimate(&exp.trials, w.clone(), None, |r| r.steps as f64),
        failure: window_estimate(&exp.trials, w.clone(), None, |r| (!r.solved) as u8 as f64),
        class_failure: (0..4)
            .map(|c| {
                window_estimate(&exp.trials, w.clone(), Some(c), |r| {
                    (!r.solved) as u8 as f64
                })
            })
            .collect(),
    }
}

/// The paper's learning onsets by difficulty class (Section 5, Figures 12–13; claim C5), as
/// trial windows: easy "at once" (read as within the first 10-trial window, the resolution of
/// the onset measure), intermediate after 10–20 trials, difficult 50–60, most difficult 70–80.
const C5_PAPER_ONSETS: [(u32, u32); 4] = [(0, 10), (10, 20), (50, 60), (70, 80)];

/// C5's timing tolerance: an onset is on time if it lies within this factor of the paper's
/// window `lo–hi`, i.e. in `[lo / F, F · hi]` (docs/reproduction.md, "Claim-by-claim tests").
const C5_ONSET_FACTOR: u32 = 2;

/// The drop in a class's 10-trial mean steps, below its first-10-trial mean, that marks its
/// learning onset ([`onset`]).
pub const C5_ONSET_DROP: f64 = 2.0;

/// The range of onsets C5 accepts for a paper window (see [`C5_ONSET_FACTOR`]).
fn c5_accepted((lo, hi): (u32, u32)) -> String {
    let (a, b) = (lo / C5_ONSET_FACTOR, hi * C5_ONSET_FACTOR);
    if a == 0 {
        format!("≤ {b}")
    } else {
        format!("{a}–{b}")
    }
}

/// Where one class's measured onset falls against the accepted range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Timing {
    /// Within the accepted range.
    OnTime,
    /// Before it.
    Early,
    /// After it.
    Late,
    /// The class never met the onset criterion.
    Never,
}

impl Timing {
    fn of(onset: Option<u32>, (lo, hi): (u32, u32)) -> Self {
        match onset {
            None => Timing::Never,
            Some(t) if t < lo / C5_ONSET_FACTOR => Timing::Early,
            Some(t) if t > hi * C5_ONSET_FACTOR => Timing::Late,
            Some(_) => Timing::OnTime,
        }
    }

    fn text(self) -> &'static str {
        match self {
            Timing::OnTime => "on time",
            Timing::Early => "early",
            Timing::Late => "late",
            Timing::Never => "never",
        }
    }
}

/// The three parts of C5's test: learned in class order, at the paper's times (within
/// [`C5_ONSET_FACTOR`]), and most difficult failing 5–15 % at the end. All three must hold.
struct C5Test {
    /// Every class has an onset and they do not decrease from easy to most difficult.
    ordered: bool,
    /// Per class: its onset, the paper's window and where the onset falls.
    timing: Vec<(Option<u32>, (u32, u32), Timing)>,
    /// Final most-difficult failure in [5 %, 15 %].
    final_ok: bool,
}

impl C5Test {
    /// The test of measured onsets (one per class, easy first) and the final most-difficult
    /// failure rate (a fraction).
    fn of(onsets: &[Option<u32>], most_difficult_failure: f64) -> Self {
        Self {
            ordered: onsets.len() == C5_PAPER_ONSETS.len()
                && onsets.iter().all(Option::is_some)
                && onsets.windows(2).all(|w| w[0] <= w[1]),
            timing: onsets
                .iter()
                .zip(C5_PAPER_ONSETS)
                .map(|(&o, w)| (o, w, Timing::of(o, w)))
                .collect(),
            final_ok: (0.05..=0.15).contains(&most_difficult_failure),
        }
    }

    /// Every class's onset is within the tolerance of the paper's window.
    fn on_time(&self) -> bool {
        self.timing.len() == C5_PAPER_ONSETS.len()
            && self.timing.iter().all(|t| t.2 == Timing::OnTime)
    }

    /// The claim as stated: order, timing and final failure.
    fn passed(&self) -> bool {
        self.ordered && self.on_time() && self.final_ok
    }
}

/// Whether every class's learning onset (one per class, easy first) is within C5's tolerance of
/// the paper's window (the timing part of C5's test).
pub fn c5_onsets_on_time(onsets: &[Option<u32>]) -> bool {
    C5Test::of(onsets, 0.0).on_time()
}

/// Evaluates the claims C1–C10 on the experiments found (by name).
pub fn claims(exps: &BTreeMap<String, &Loaded>) -> Vec<ClaimRow> {
    let mut rows = Vec::new();
    // C1: V* on the chain, by the exact solver.
    let expected = [1310.72, 1638.4, 2048.0, 2560.0, 3200.0, 4000.0, 5000.0];
    let v = v_star_chain(7, 5000.0, PAPER_CHAIN_GAMMA);
    let max_err = v
        .iter()
        .zip(expected)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    rows.push(ClaimRow {
        id: "C1",
        claim: "V*(s0…s6) = 1310.72, 1638.4, 2048, 2560, 3200, 4000, 5000 for γ = 0.8 (Fig. 6a). Test: exact solver within 1e-9.".into(),
        measured: format!(
            "{} (max error {max_err:.1e})",
            v.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(", ")
        ),
        verdict: Verdict::of(max_err < 1e-9),
        config: format!("`solve_bfs` on `Chain::paper()`, γ = {PAPER_CHAIN_GAMMA}"),
        headline: String::new(),
        per_seed: Vec::new(),
    });
    // C2: V_I(s'2,5) between 2048 and 4000, aberrational maximum at t = 2.
    let c2 = "V_I(s'2,5) between 2048 and 4000; aberrational maximum at t = 2 (Fig. 6b). Test: the 95 % CI of V_I(s'2,5) inside [2048, 4000] and V_I(t=2) > V_I(t=1), V_I(t=3).";
    match exps.get("chain-fixed") {
        Some(e) => {
            let vi = chain_final_values(&e.chain);
            let ok = vi.len() >= 4
                && vi[2].low() >= 2048.0
                && vi[2].high() <= 4000.0
                && vi[2].mean > vi[1].mean
                && vi[2].mean > vi[3].mean;
            rows.push(ClaimRow {
                id: "C2",
                claim: c2.into(),
                measured: format!(
                    "V_I along t=0..6: {}",
                    vi.iter()
                        .map(|e| format!("{:.0} ± {:.0}", e.mean, e.ci95))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                verdict: Verdict::of(ok),
                config: describe_config(&e.manifest.config),
                headline: String::new(),
                per_seed: Vec::new(),
            });
        }
        None => rows.push(missing("C2", c2, "chain-fixed")),
    }
    // C3: the free policy is unstable at s'3.
    let c3 = "With the policy free, s'3 turns toward s'2,5 and the policy oscillates (§3). Test: in at least half of the runs the greedy action at s'3 turns to a_l at some point, and it switches at least twice per run on average.";
    match exps.get("chain-free") {
        Some(e) => {
            let (left, switches, ever) = chain_policy_instability(&e.chain, 3);
            let ok = ever.mean >= 0.5 && switches.mean >= 2.0;
            rows.push(ClaimRow {
                id: "C3",
                claim: c3.into(),
                measured: format!(
                    "greedy a_l at s'3 at some point in {} of runs; after {} of trials; {} switches per run",
                    pct(&ever),
                    pct(&left),
                    est(&switches)
                ),
                verdict: Verdict::of(ok),
                config: describe_config(&e.manifest.config),
                headline: String::new(),
                per_seed: Vec::new(),
            });
        }
        None => rows.push(missing("C3", c3, "chain-free")),
    }
    // C4: the lion's learning curve.
    let c4 = "Lion: ≈30 steps at first; steady state just under 12 steps/trial, ≈125 % of optimal; < 5 % failure after 1000 trials; a random agent stays near 30 (Figs. 10, 11). Test: first-10-trial steps ≥ 25; final steps in [10.5, 12.5]; final steps / search optimum (`optimal_steps`, the shortest solution of each pile by search) in [1.15, 1.35]; final failure < 5 %; random ≥ 27 steps. Shown beside it, not tested: final steps / the 2 + 5k count (k = blocks above green; the optimum the paper's 125 % implies, docs/reproduction.md).";
    match (exps.get("lion"), exps.get("random")) {
        (Some(l), Some(r)) => {
            let n = l.manifest.config.trials;
            let first = window_estimate(&l.trials, first_window(n), None, |r| r.steps as f64);
            let f = final_of(l);
            let ratio = ratio_to_optimal(&l.trials, final_window(n));
            let count_ratio = ratio_to_count_optimum(&l.trials, final_window(n));
            let random = window_estimate(&r.trials, 0..r.manifest.config.trials, None, |r| {
                r.steps as f64
            });
            let ok = first.mean >= 25.0
                && (10.5..=12.5).contains(&f.steps.mean)
                && (1.15..=1.35).contains(&ratio.mean)
                && f.failure.mean < 0.05
                && random.mean >= 27.0;
            rows.push(ClaimRow {
                id: "C4",
                claim: c4.into(),
                measured: format!(
                    "first 10 trials {} steps; final {} steps, {} of the search optimum (×{}; tested), {} of the 2 + 5k count (×{}; shown); final failure {}; random {} steps",
                    est(&first), est(&f.steps), pct(&ratio), est(&ratio), pct(&count_ratio), est(&count_ratio), pct(&f.failure), est(&random)
                ),
                verdict: Verdict::of(ok),
                config: describe_loaded(l),
                headline: format!(
                    "first 10 {:.1}, final {} steps, ×{:.2} search optimum (×{:.2} 2 + 5k), failure {}, random {:.1}",
                    first.mean, est(&f.steps), ratio.mean, count_ratio.mean, pct(&f.failure), random.mean
                ),
                per_seed: Vec::new(),
            });
        }
        _ => rows.push(missing("C4", c4, "lion and random")),
    }
    // C5: order and timing of learning by class.
    let c5 = format!(
        "Classes learned in order: easy at once, intermediate after 10–20 trials, difficult 50–60, most difficult 70–80; most difficult fails ≈10 % at the end (Figs. 12, 13). Test: onsets (first trial where the class's 10-trial mean steps is {C5_ONSET_DROP} below its first-10 mean) in class order; each onset within a factor {C5_ONSET_FACTOR} of the paper's window ({}); and final most-difficult failure in [5 %, 15 %].",
        by_class(&C5_PAPER_ONSETS, |&w| c5_accepted(w).to_string())
    );
    match exps.get("lion") {
        Some(l) => {
            let onsets: Vec<Option<u32>> = CLASS_NAMES
                .iter()
                .map(|g| onset(&l.summary, g, C5_ONSET_DROP))
                .collect();
            let f = final_of(l);
            let test = C5Test::of(&onsets, f.class_failure[3].mean);
            let yes_no = |b: bool| if b { "yes" } else { "no" };
            rows.push(ClaimRow {
                id: "C5",
                claim: c5,
                measured: format!(
                    "onsets (trial; paper's window, accepted range): {}; in class order: {}; all onsets within {C5_ONSET_FACTOR}× of the paper's: {}; final failure by class: {}; final most-difficult failure in [5 %, 15 %]: {}",
                    by_class(&test.timing, |(o, w, t)| format!(
                        "{} (paper {}–{}, accepted {}: {})",
                        o.map_or("never".into(), |t| t.to_string()),
                        w.0,
                        w.1,
                        c5_accepted(*w),
                        t.text()
                    )),
                    yes_no(test.ordered),
                    yes_no(test.on_time()),
                    by_class(&f.class_failure, pct),
                    yes_no(test.final_ok)
                ),
                verdict: Verdict::of(test.passed()),
                config: describe_loaded(l),
                headline: format!(
                    "onsets {}, most-difficult failure {}",
                    onsets
                        .iter()
                        .map(|o| o.map_or("never".to_string(), |t| t.to_string()))
                        .collect::<Vec<_>>()
                        .join(" / "),
                    pct(&f.class_failure[3])
                ),
                per_seed: Vec::new(),
            });
        }
        None => rows.push(missing("C5", &c5, "lion")),
    }
    // C6: overestimation fractions.
    let c6 = "Overestimation falls first for easy states; after 1000 trials ≈5 % (easy) to ≈45 % (most difficult) (Fig. 14). Test: final easy ≤ 10 % and the lowest class; final most difficult in [35 %, 55 %].";
    match exps.get("lion") {
        Some(l) => {
            let w = final_window(l.manifest.config.trials);
            let over: Vec<Estimate> = (0..4)
                .map(|c| overestimation_estimate(&l.trials, w.clone(), c))
                .collect();
            let ok = over[0].mean <= 0.10
                && over.iter().skip(1).all(|e| e.mean >= over[0].mean)
                && (0.35..=0.55).contains(&over[3].mean);
            rows.push(ClaimRow {
                id: "C6",
                claim: c6.into(),
                measured: format!("final overestimation: {}", by_class(&over, pct)),
                verdict: Verdict::of(ok),
                config: describe_loaded(l),
                headline: format!(
                    "overestimation {}",
                    by_class(&over, |e| format!("{:.1} %", 100.0 * e.mean))
                ),
                per_seed: Vec::new(),
            });
        }
        None => rows.push(missing("C6", c6, "lion")),
    }
    // C7: outliers.
    let c7 = "With 0–20 outlying blocks: comparable, slightly slower, slightly lower success (Fig. 15). Test: final steps between 0 and 3 above the lion's, final failure between 0 and 10 points above.";
    match (exps.get("lion-outliers"), exps.get("lion")) {
        (Some(o), Some(l)) => {
            let (fo, fl) = (final_of(o), final_of(l));
            let ds = fo.steps.mean - fl.steps.mean;
            let df = fo.failure.mean - fl.failure.mean;
            let ok = (0.0..=3.0).contains(&ds) && (0.0..=0.10).contains(&df);
            rows.push(ClaimRow {
                id: "C7",
                claim: c7.into(),
                measured: format!(
                    "final steps {} vs lion {} (Δ {ds:+.2}); failure {} vs {} (Δ {:+.1} points); most-difficult failure {}",
                    est(&fo.steps), est(&fl.steps), pct(&fo.failure), pct(&fl.failure), 100.0 * df, pct(&fo.class_failure[3])
                ),
                verdict: Verdict::of(ok),
                config: describe_loaded(o),
                headline: format!(
                    "Δ steps {ds:+.2}, Δ failure {:+.1} points",
                    100.0 * df
                ),
                per_seed: Vec::new(),
            });
        }
        _ => rows.push(missing("C7", c7, "lion-outliers and lion")),
    }
    // C8: variance subtraction performs poorly.
    let c8 = "Variance subtraction performs poorly on the blocks task (§4.3). Test: its final failure at least 20 points above the lion's.";
    match (exps.get("variance-subtraction"), exps.get("lion")) {
        (Some(v), Some(l)) => {
            let (fv, fl) = (final_of(v), final_of(l));
            let ok = fv.failure.mean >= fl.failure.mean + 0.20;
            rows.push(ClaimRow {
                id: "C8",
                claim: c8.into(),
                measured: format!(
                    "final failure {} (lion {}); final steps {} (lion {})",
                    pct(&fv.failure),
                    pct(&fl.failure),
                    est(&fv.steps),
                    est(&fl.steps)
                ),
                verdict: Verdict::of(ok),
                config: describe_loaded(v),
                headline: format!("failure {} (lion {})", pct(&fv.failure), pct(&fl.failure)),
                per_seed: Vec::new(),
            });
        }
        _ => rows.push(missing("C8", c8, "variance-subtraction and lion")),
    }
    // C9: plain Q does not learn.
    let c9 =
        "Plain Q-learning does not learn the blocks task (§1, §7). Test: final failure ≥ 50 %.";
    match exps.get("plain-q") {
        Some(p) => {
            let f = final_of(p);
            rows.push(ClaimRow {
                id: "C9",
                claim: c9.into(),
                measured: format!(
                    "final failure {}; final steps {}",
                    pct(&f.failure),
                    est(&f.steps)
                ),
                verdict: Verdict::of(f.failure.mean >= 0.5),
                config: describe_loaded(p),
                headline: format!("failure {}", pct(&f.failure)),
                per_seed: Vec::new(),
            });
        }
        None => rows.push(missing("C9", c9, "plain-q")),
    }
    // C10: n_quit = 40.
    let c10 = "n_quit = 40 lets the agent solve even the most difficult instances (note 12). Test: final most-difficult failure ≤ 5 %.";
    match exps.get("lion-nquit40") {
        Some(e) => {
            let f = final_of(e);
            rows.push(ClaimRow {
                id: "C10",
                claim: c10.into(),
                measured: format!(
                    "final most-difficult failure {}; all classes {}",
                    pct(&f.class_failure[3]),
                    pct(&f.failure)
                ),
                verdict: Verdict::of(f.class_failure[3].mean <= 0.05),
                config: describe_loaded(e),
                headline: format!("most-difficult failure {}", pct(&f.class_failure[3])),
                per_seed: Vec::new(),
            });
        }
        None => rows.push(missing("C10", c10, "lion-nquit40")),
    }
    rows
}

/// The claims table as Markdown.
pub fn claims_table(rows: &[ClaimRow]) -> String {
    let mut s = String::from("| id | claim and test | measured (mean ± 95 % CI over runs) | verdict | configuration |\n|---|---|---|---|---|\n");
    for r in rows {
        let (mut measured, mut verdict) = (r.measured.clone(), r.verdict.text().to_string());
        if !r.per_seed.is_empty() {
            let _ = write!(
                measured,
                ". **Per seed** (its own runs): {}",
                r.per_seed
                    .iter()
                    .map(|p| format!("{}: {}", p.seed, p.headline))
                    .collect::<Vec<_>>()
                    .join("; ")
            );
            let _ = write!(
                verdict,
                " (pooled); per seed: {}",
                r.per_seed
                    .iter()
                    .map(|p| format!("{} {}", p.seed, p.verdict.short()))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            r.id,
            r.claim.replace('|', "\\|"),
            measured.replace('|', "\\|"),
            verdict,
            r.config.replace('|', "\\|")
        );
    }
    s
}

/// Final-window table of one blocks experiment, by class.
fn experiment_table(exp: &Loaded) -> String {
    let c = &exp.manifest.config;
    let w = final_window(c.trials);
    let mut s = format!(
        "Trials {}–{} (final window), mean ± 95 % CI over runs:\n\n| group | steps | failure | overestimation |\n|---|---|---|---|\n",
        w.start,
        w.end - 1
    );
    let all_steps = window_estimate(&exp.trials, w.clone(), None, |r| r.steps as f64);
    let all_fail = window_estimate(&exp.trials, w.clone(), None, |r| (!r.solved) as u8 as f64);
    let _ = writeln!(s, "| all | {} | {} | |", est(&all_steps), pct(&all_fail));
    for (k, name) in CLASS_NAMES.iter().enumerate() {
        let steps = window_estimate(&exp.trials, w.clone(), Some(k as u8), |r| r.steps as f64);
        let fail = window_estimate(&exp.trials, w.clone(), Some(k as u8), |r| {
            (!r.solved) as u8 as f64
        });
        // A learner without value estimates has no overestimation fraction, and a class with
        // no overt update in the window has none either: both are n/a, not 0 %.
        let over = if has_value_estimates(&c.learner) {
            let e = overestimation_estimate(&exp.trials, w.clone(), k);
            if e.n > 0 {
                pct(&e)
            } else {
                "n/a (no updates)".to_string()
            }
        } else {
            "n/a (no value estimates)".to_string()
        };
        let _ = writeln!(s, "| {name} | {} | {} | {over} |", est(&steps), pct(&fail),);
    }
    s
}

/// The report's section on the exact consistency analysis of the 4-block task (Section 3).
fn consistency_section() -> String {
    let (_, a) = deictic_experiments::consistency::blocks_analysis(
        4,
        deictic_perception::Figure3Config::default(),
    );
    let (n_dec, n_dec_ok) = a.n_decisions();
    let bad = a.unrepresentable();
    let mut s = format!(
        "\n## Consistency, computed exactly (Section 3)\n\nThe 4-block task with the Figure 3 system (default choices), world state = (pile, hand, action-marker binding), configuration = attention-marker binding (`deictic consistency blocks`): {} world states, {} (state, configuration) pairs, {} internal states of which {} are consistent ({:.1} %), {} overt internal decisions of which {} are consistent.\n\n",
        a.world_states.len(),
        a.n_pairs(),
        a.internal.len(),
        a.n_consistent_states(),
        100.0 * a.n_consistent_states() as f64 / a.internal.len().max(1) as f64,
        n_dec,
        n_dec_ok
    );
    if bad.is_empty() {
        s.push_str("Every world state has at least one consistent representation: the paper's assumption 1 (Section 4) holds.\n");
    } else {
        let mut unrepresentable_by_class = [0usize; 4];
        let mut marker_on_table = 0;
        for &i in &bad {
            let w = &a.world_states[i];
            if let Some(c) = w.scene.difficulty_class() {
                unrepresentable_by_class[c.index()] += 1;
            }
            marker_on_table += (w.action == deictic_blocks::Object::Table) as usize;
        }
        let _ = writeln!(
            s,
            "**The paper's assumption 1 (Section 4) fails**: {} of {} world states have no consistent representation (by class: {}); {} of them have the action marker on the table. In such a state every view is shared with another world state whose best next action differs — typically whether a to-color action reaches the block on green depends on blocks the two markers do not see (scan order) — so no single internal action is optimal for all the world states a view stands for. Example: `r r gr` with the action marker on the table needs to-green, to-top (7 steps), while the same views also stand for `gr r r`, where to-red reaches the top block directly (6 steps).",
            bad.len(),
            a.world_states.len(),
            by_class(&unrepresentable_by_class, usize::to_string),
            marker_on_table
        );
    }
    s
}

fn relative(from: &Path, to: &Path) -> String {
    to.strip_prefix(from).unwrap_or(to).display().to_string()
}

/// Loads the complete result folders (those holding `manifest.json`) directly under `dir`, in
/// parallel, by experiment name; an empty map if there are none.
fn load_folders(dir: &Path) -> Result<BTreeMap<String, Loaded>, ReportError> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| ReportError::Input(format!("{}: {e}", dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("manifest.json").is_file())
        .collect();
    entries.sort();
    // Loading (CSV parsing and checksums) is independent per experiment: in parallel.
    let loaded: Vec<Result<Loaded, ReportError>> = entries.par_iter().map(|p| load(p)).collect();
    let mut exps = BTreeMap::new();
    for exp in loaded {
        let exp = exp?;
        if let Some(other) = exps.get(&exp.manifest.name) {
            let other: &Loaded = other;
            return Err(ReportError::Input(format!(
                "{} and {} both hold experiment {:?}; keep one",
                other.dir.display(),
                exp.dir.display(),
                exp.manifest.name
            )));
        }
        exps.insert(exp.manifest.name.clone(), exp);
    }
    Ok(exps)
}

/// The experiments of one seed folder `DIR/seed-S/`, loaded and checked against the folder's own
/// experiments `base`: each has a counterpart in `base`, its config differs from it in the seed
/// alone ([`check_poolable`]), and that seed is `S`.
fn load_seed_folder(
    seed: u64,
    folder: &Path,
    base: &BTreeMap<String, Loaded>,
) -> Result<BTreeMap<String, Loaded>, ReportError> {
    let exps = load_folders(folder)?;
    if exps.is_empty() {
        return Err(ReportError::Input(format!(
            "{}: a seed folder with no result folders (each holds manifest.json; `deictic run NAME --seed {seed} --out {}/NAME`)",
            folder.display(),
            folder.display()
        )));
    }
    for exp in exps.values() {
        let Some(own) = base.get(&exp.manifest.name) else {
            return Err(ReportError::Input(format!(
                "{}: experiment {:?} has no counterpart at the folder's own seed (the seed folders hold the same experiments as the folder at other seeds)",
                exp.dir.display(),
                exp.manifest.name
            )));
        };
        if exp.manifest.config.seed != seed {
            return Err(ReportError::Input(format!(
                "{}: its config's seed is {}, not the seed {seed} of the folder it is in",
                exp.dir.display(),
                exp.manifest.config.seed
            )));
        }
        check_poolable(own, exp)?;
    }
    Ok(exps)
}

/// Writes figures and `report.md` for `dir`; returns the files written.
///
/// For a folder of result folders, claims C4–C10 are evaluated on the runs of every master seed
/// pooled: the folder's own `DIR/NAME/` and the seed folders `DIR/seed-S/NAME/` (the same
/// experiment and config at master seed S; see [`crate::seeds`]), with each seed's own value and
/// verdict beside the pooled ones. Without seed folders the claims rest on the folder's own seed,
/// and `report.md` says so. Every folder is loaded and checked before anything is written.
pub fn report_dir(dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    if !dir.is_dir() {
        return Err(ReportError::Input(format!(
            "{}: not a folder",
            dir.display()
        )));
    }
    let mut written = Vec::new();
    if dir.join("manifest.json").is_file() {
        let exp = load(dir)?;
        let figs = figures(&exp, None)?;
        let mut md = format!(
            "# {}\n\n{}\n\n{}\n\n",
            exp.manifest.name,
            exp.manifest.config.description,
            describe_config(&exp.manifest.config)
        );
        if !exp.trials.is_empty() {
            md.push_str(&experiment_table(&exp));
        }
        for f in &figs {
            let _ = writeln!(md, "\n![{}]({})", relative(dir, f), relative(dir, f));
        }
        let path = dir.join("report.md");
        write_atomic(&path, md.as_bytes())?;
        written.extend(figs);
        written.push(path);
        return Ok(written);
    }
    let exps = load_folders(dir)?;
    if exps.is_empty() {
        return Err(ReportError::Input(format!(
            "{}: no result folders here (a result folder holds manifest.json; run `deictic run NAME` first)",
            dir.display()
        )));
    }
    let mut seed_groups: Vec<(u64, BTreeMap<String, Loaded>)> = Vec::new();
    for (seed, folder) in seed_folders(dir)? {
        seed_groups.push((seed, load_seed_folder(seed, &folder, &exps)?));
    }
    // The folder's own seed: that of `lion`, else of any experiment (they share one by default;
    // a seed folder at the same seed as one of them is refused by `check_poolable`).
    let own_seed = exps
        .get("lion")
        .or_else(|| exps.values().next())
        .map_or(0, |e| e.manifest.config.seed);
    let all_figures: Vec<Result<Vec<PathBuf>, ReportError>> = exps
        .values()
        .collect::<Vec<_>>()
        .par_iter()
        .map(|exp| figures(exp, exps.get("random")))
        .collect();
    let mut figures_of: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for (name, figs) in exps.keys().zip(all_figures) {
        figures_of.insert(name.clone(), figs?);
    }
    let view: BTreeMap<String, &Loaded> = exps.iter().map(|(k, v)| (k.clone(), v)).collect();
    // Each seed's own claims first (the folder's own seed, then the seed folders by seed), then
    // the pooled ones: pooling moves the seed folders' runs.
    let mut per_seed = vec![(own_seed, claims(&view))];
    for (seed, group) in &seed_groups {
        let group_view: BTreeMap<String, &Loaded> =
            group.iter().map(|(k, v)| (k.clone(), v)).collect();
        per_seed.push((*seed, claims(&group_view)));
    }
    let extra: Vec<(String, Manifest)> = seed_groups
        .iter()
        .flat_map(|(_, group)| group.values())
        .map(|e| (relative(dir, &e.dir), e.manifest.clone()))
        .collect();
    let mut pooled: BTreeMap<String, Loaded> = BTreeMap::new();
    for (name, own) in &exps {
        let others: Vec<Loaded> = seed_groups
            .iter_mut()
            .filter_map(|(_, group)| group.remove(name))
            .collect();
        if !others.is_empty() && matches!(own.manifest.config.task, TaskConfig::Blocks { .. }) {
            pooled.insert(name.clone(), pool(own, others)?);
        }
    }
    drop(seed_groups);
    let mut pooled_view = view.clone();
    for (name, p) in &pooled {
        pooled_view.insert(name.clone(), p);
    }
    let rows = with_per_seed(claims(&pooled_view), &per_seed);
    let seeds_list = per_seed
        .iter()
        .map(|(s, _)| s.to_string())
        .collect::<Vec<_>>()
        .join(", ");

    let consistency_md = consistency_section();
    let mut md = String::from("# Reproduction of Whitehead & Ballard (1991)\n\nGenerated by `deictic report`. Each claim of the paper beside what this toolkit measures (the tests are docs/reproduction.md's). Confidence intervals are 1.96 standard errors over runs; \"final\" means the last 100 trials (or the last tenth of a shorter run)");
    if let Some(l) = exps.get("lion") {
        let w = final_window(l.manifest.config.trials);
        let _ = write!(
            md,
            ": for `lion`, {} trials per run, trials {}–{}",
            l.manifest.config.trials,
            w.start,
            w.end - 1
        );
    }
    md.push_str(".\n\n");
    if per_seed.len() > 1 {
        let _ = write!(
            md,
            "Claims C4–C10 are evaluated on the runs of master seeds {seeds_list} pooled (the folders `NAME/` and `{prefix}S/NAME/`): the measured value and the verdict are the pooled ones, and each seed's own value and verdict follow them (\"per seed\"), so that no headline rests on one seed. C1–C3 (the chain) use seed {own_seed} only.\n\n",
            prefix = crate::seeds::SEED_FOLDER_PREFIX
        );
    } else {
        let _ = write!(
            md,
            "Note: no seed folders (`{prefix}S/NAME/`) here, so claims C4–C10 rest on the one master seed {own_seed} of these folders. `cargo xtask reproduce-figures` also runs the experiments of C4–C10 at two more master seeds into such folders, and the report then pools them.\n\n",
            prefix = crate::seeds::SEED_FOLDER_PREFIX
        );
    }
    md.push_str("## Claims\n\n");
    md.push_str(&claims_table(&rows));
    if let Some(long) = exps.get("lion-long") {
        // The same tests on the lion trained longer than the paper's 1000 trials. When lion-long
        // was run with no more trials than lion (e.g. at the quick scale), its rows would only
        // repeat C4–C6 on a second sample of the same budget, so they are left out.
        let long_trials = long.manifest.config.trials;
        let lion_trials = exps.get("lion").map(|l| l.manifest.config.trials);
        let w = final_window(long_trials);
        if lion_trials.is_some_and(|n| long_trials <= n) {
            let _ = write!(
                md,
                "\n`lion-long` was run with {long_trials} trials per run, no more than `lion`, so the tests of C4–C6 after a longer training are not repeated for it here (its results are under Experiments below).\n"
            );
        } else {
            let mut longer = view.clone();
            longer.insert("lion".to_string(), long);
            let rows: Vec<ClaimRow> = claims(&longer)
                .into_iter()
                .filter(|r| matches!(r.id, "C4" | "C5" | "C6"))
                .collect();
            let _ = write!(
                md,
                "\n### Beyond the paper's budget: the same tests after {long_trials} trials (seed {} only)\n\nThe rows below apply the tests of C4–C6 to `lion-long`, the `lion` experiment with more trials per run; \"final\" is its trials {}–{} ({} trials). The paper's numbers are for 1000 trials, so these rows show where our learner ends up, not a reproduction. They rest on the one master seed {} (with `random` at that seed for C4): `lion-long` is not run at other seeds.\n\n",
                long.manifest.config.seed,
                w.start,
                w.end - 1,
                w.len(),
                long.manifest.config.seed
            );
            md.push_str(&claims_table(&rows));
        }
    }
    md.push_str(&consistency_md);
    md.push_str("\n## Experiments\n");
    for exp in exps.values() {
        let figs = figures_of.remove(&exp.manifest.name).unwrap_or_default();
        let _ = writeln!(
            md,
            "\n### {}\n\n{}\n\n{}  \nwall time {:.1} s, {} threads, peak memory {} MiB, git {}\n",
            exp.manifest.name,
            exp.manifest.config.description,
            describe_config(&exp.manifest.config),
            exp.manifest.wall_time_s,
            exp.manifest.threads,
            exp.manifest.peak_rss_kib / 1024,
            exp.manifest.git_revision
        );
        if !exp.trials.is_empty() {
            md.push_str(&experiment_table(exp));
        }
        for f in &figs {
            let _ = writeln!(md, "\n![{}]({})", relative(dir, f), relative(dir, f));
        }
        written.extend(figs);
    }
    if !extra.is_empty() {
        let _ = write!(
            md,
            "\n### At the other master seeds\n\nThe same experiments and configs as above but the seed, pooled into claims C4–C10 (no figures of their own):\n\n| folder | configuration | wall time | threads | peak memory |\n|---|---|---|---|---|\n"
        );
        for (folder, m) in &extra {
            let _ = writeln!(
                md,
                "| `{folder}` | {} | {:.1} s | {} | {} MiB |",
                describe_config(&m.config).replace('|', "\\|"),
                m.wall_time_s,
                m.threads,
                m.peak_rss_kib / 1024
            );
        }
    }
    let path = dir.join("report.md");
    write_atomic(&path, md.as_bytes())?;
    written.push(path);
    let path = dir.join(RESOURCES_FILE);
    let resources = Resources::of(
        exps.values()
            .map(|e| (relative(dir, &e.dir), &e.manifest))
            .chain(extra.iter().map(|(folder, m)| (folder.clone(), m))),
    );
    let json = serde_json::to_vec_pretty(&resources).expect("plain data serializes");
    write_atomic(&path, &json)?;
    written.push(path);
    Ok(written)
}

/// The file `deictic report DIR` writes beside `report.md` with the resources of the whole
/// reproduction.
pub const RESOURCES_FILE: &str = "resources.json";

/// What one experiment of a reproduction took, from its manifest.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ExperimentResources {
    /// The experiment.
    pub name: String,
    /// Its result folder, relative to the reproduction's folder (`NAME`, or `seed-S/NAME` for
    /// the runs at another master seed).
    pub folder: String,
    /// Its master seed.
    pub seed: u64,
    /// Wall time of its run in seconds.
    pub wall_time_s: f64,
    /// Worker threads of its run.
    pub threads: usize,
    /// Peak resident memory of its `deictic run` process, in KiB (0 if unknown).
    pub peak_rss_kib: u64,
}

/// The resources of a whole reproduction (every experiment in a folder, then its report): the
/// experiments' own figures from their manifests, and the report process's peak memory measured
/// after the report was written. The processes run one after another, so the peak of the
/// reproduction is the largest of them.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Resources {
    /// Per experiment: the folder's own in folder order, then those of the seed folders.
    pub experiments: Vec<ExperimentResources>,
    /// Sum of the experiments' wall times, in seconds.
    pub experiments_wall_time_s: f64,
    /// Peak resident memory of the `deictic report` process, in KiB (0 if unknown).
    pub report_peak_rss_kib: u64,
    /// The largest peak of any process of the reproduction, in KiB.
    pub peak_rss_kib: u64,
}

impl Resources {
    /// The resources of the experiments with these folders and manifests, and of this (report)
    /// process now.
    fn of<'a>(manifests: impl Iterator<Item = (String, &'a Manifest)>) -> Self {
        let experiments: Vec<ExperimentResources> = manifests
            .map(|(folder, m)| ExperimentResources {
                name: m.name.clone(),
                folder,
                seed: m.config.seed,
                wall_time_s: m.wall_time_s,
                threads: m.threads,
                peak_rss_kib: m.peak_rss_kib,
            })
            .collect();
        let report_peak_rss_kib = deictic_experiments::output::peak_rss_kib();
        Self {
            experiments_wall_time_s: experiments.iter().map(|e| e.wall_time_s).sum(),
            peak_rss_kib: experiments
                .iter()
                .map(|e| e.peak_rss_kib)
                .chain([report_peak_rss_kib])
                .max()
                .unwrap_or(0),
            experiments,
            report_peak_rss_kib,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c5_passes_on_the_papers_onsets_and_fails_on_late_ones() {
        // The paper's own numbers: in order, on time, most difficult failing 10 %.
        let paper = C5Test::of(&[Some(1), Some(15), Some(55), Some(75)], 0.10);
        assert!(paper.ordered && paper.on_time() && paper.final_ok && paper.passed());
        // The edges of the accepted ranges (easy ≤ 20, intermediate 5–40, difficult 25–120,
        // most difficult 35–160) still pass.
        assert!(C5Test::of(&[Some(20), Some(40), Some(120), Some(160)], 0.05).passed());
        assert!(C5Test::of(&[Some(0), Some(5), Some(25), Some(35)], 0.15).passed());
        // Our lion-long: in order and the final failure in range, but the onsets far too late.
        let late = C5Test::of(&[Some(4), Some(170), Some(292), Some(429)], 0.056);
        assert!(late.ordered && late.final_ok);
        assert!(!late.on_time() && !late.passed());
        assert_eq!(
            late.timing.iter().map(|t| t.2).collect::<Vec<_>>(),
            [Timing::OnTime, Timing::Late, Timing::Late, Timing::Late]
        );
        // Just outside a range, too early, out of order, never learned, final failure off.
        assert!(!C5Test::of(&[Some(4), Some(41), Some(55), Some(75)], 0.1).passed());
        let early = C5Test::of(&[Some(4), Some(4), Some(55), Some(75)], 0.1);
        assert_eq!(early.timing[1].2, Timing::Early);
        assert!(!early.passed());
        assert!(!C5Test::of(&[Some(4), Some(60), Some(55), Some(75)], 0.1).ordered);
        let never = C5Test::of(&[Some(4), Some(15), Some(55), None], 0.1);
        assert!(!never.ordered && never.timing[3].2 == Timing::Never && !never.passed());
        assert!(!C5Test::of(&[Some(1), Some(15), Some(55), Some(75)], 0.30).passed());
    }

    /// A blocks experiment `name` at master seed `seed` held in memory: `runs` runs of `trials`
    /// trials, trial t of run r of class t % 4 (search optimum 8) with `steps_solved(r, t)`.
    fn fake(
        name: &str,
        seed: u64,
        runs: u32,
        trials: u32,
        steps_solved: impl Fn(u32, u32) -> (u32, bool),
    ) -> Loaded {
        let mut config = deictic_experiments::config::named(name).unwrap();
        config.seed = seed;
        config.runs = runs;
        config.trials = trials;
        let trials_v: Vec<TrialRecord> = (0..runs)
            .flat_map(|run| (0..trials).map(move |trial| (run, trial)))
            .map(|(run, trial)| {
                let (steps, solved) = steps_solved(run, trial);
                TrialRecord {
                    run,
                    trial,
                    class: (trial % 4) as u8,
                    steps,
                    solved,
                    optimal_steps: 8,
                    perceptual_actions: 0,
                    updates: [1; 4],
                    overestimates: [0; 4],
                    suppressions: [0; 4],
                    labelled: [0; 4],
                    inconsistent: [0; 4],
                }
            })
            .collect();
        let summary = summarize(&trials_v, trials);
        Loaded {
            dir: PathBuf::from(format!("seed-{seed}/{name}")),
            manifest: Manifest {
                name: name.to_string(),
                config,
                seed_derivation: String::new(),
                crate_version: String::new(),
                code_fingerprint: String::new(),
                git_revision: String::new(),
                wall_time_s: 0.0,
                threads: 1,
                peak_rss_kib: 0,
                internal_actions: 0,
                files: BTreeMap::new(),
            },
            trials: trials_v,
            summary,
            chain: Vec::new(),
            seeds: vec![seed],
        }
    }

    fn row<'a>(rows: &'a [ClaimRow], id: &str) -> &'a ClaimRow {
        rows.iter().find(|r| r.id == id).unwrap()
    }

    #[test]
    fn claims_pool_the_runs_of_two_seeds_and_show_each_seeds_own_result() {
        // Seed 1: runs of 10 and 12 steps, all solved; seed 2: 14 and 16 steps. Plain Q fails
        // every trial at seed 1 and none at seed 2: pooled, half of them (C9 needs ≥ 50 %).
        let lion = |seed, base| fake("lion", seed, 2, 20, move |r, _| (base + 2 * r, true));
        let random = |seed| fake("random", seed, 2, 20, |_, _| (29, false));
        let plain = |seed, solved| fake("plain-q", seed, 2, 20, move |_, _| (20, solved));
        let a = [lion(1, 10), random(1), plain(1, false)];
        let b = [lion(2, 14), random(2), plain(2, true)];
        fn view(exps: &[Loaded]) -> BTreeMap<String, &Loaded> {
            exps.iter().map(|e| (e.manifest.name.clone(), e)).collect()
        }
        let per_seed = vec![(1, claims(&view(&a))), (2, claims(&view(&b)))];
        for (i, e) in a.iter().enumerate() {
            check_poolable(e, &b[i]).unwrap();
        }
        let pooled: Vec<Loaded> = a
            .iter()
            .zip(b)
            .map(|(own, other)| pool(own, vec![other]).unwrap())
            .collect();
        // The pooled lion: four runs, numbered 0..4, the second seed's after the first's.
        let l = &pooled[0];
        assert_eq!(l.manifest.config.runs, 4);
        assert_eq!(l.seeds, [1, 2]);
        assert_eq!(l.trials.len(), 80);
        assert_eq!(
            l.trials.iter().map(|r| r.run).max(),
            Some(3),
            "runs 0, 1 of seed 2 became 2, 3"
        );
        assert!(l.summary.iter().all(|s| s.n == 4 || s.group != "all"));
        let f = final_of(l);
        assert_eq!((f.steps.mean, f.steps.n), (13.0, 4));
        assert!(describe_loaded(l).contains("4 runs (2 at each of seeds 1, 2, pooled)"));
        let rows = with_per_seed(claims(&view(&pooled)), &per_seed);
        // C4 on the pooled runs: final 13 steps, 13 / 8 of the search optimum; the 2 + 5k count
        // of the final window's classes (trials 18, 19: classes 2, 3, count 12 and 17) beside it.
        let c4 = row(&rows, "C4");
        assert!(c4.measured.contains("final 13.00 ± "), "{}", c4.measured);
        assert!(c4.measured.contains("162.5 % ± "), "{}", c4.measured);
        let count = 100.0 * 13.0 / 14.5;
        assert!(
            c4.measured.contains(&format!("{count:.1} % ± ")),
            "{}",
            c4.measured
        );
        assert!(c4.claim.contains("search optimum") && c4.claim.contains("not tested"));
        assert_eq!(
            c4.per_seed
                .iter()
                .map(|p| (p.seed, p.verdict))
                .collect::<Vec<_>>(),
            [(1, Verdict::NotReproduced), (2, Verdict::NotReproduced)]
        );
        assert!(c4.per_seed[0].headline.contains("final 11.00 ± 1.96 steps"));
        assert!(c4.per_seed[1].headline.contains("final 15.00 ± 1.96 steps"));
        // C9: seed 1 alone passes, seed 2 alone fails, pooled passes (50 % ≥ 50 %).
        let c9 = row(&rows, "C9");
        assert_eq!(c9.verdict, Verdict::Reproduced);
        assert!(c9.measured.contains("final failure 50.0 %"));
        let table = claims_table(&rows);
        let line = table.lines().find(|l| l.starts_with("| C9 |")).unwrap();
        assert!(
            line.contains("| reproduced (pooled); per seed: 1 pass, 2 fail |"),
            "{line}"
        );
        assert!(
            line.contains(
                "**Per seed** (its own runs): 1: failure 100.0 % ± 0.0; 2: failure 0.0 % ± 0.0"
            ),
            "{line}"
        );
        // C7 and C8 need experiments no seed has: missing, pooled and per seed.
        let c8 = table.lines().find(|l| l.starts_with("| C8 |")).unwrap();
        assert!(c8.contains("per seed: 1 missing, 2 missing"), "{c8}");
        // C1–C3 are not pooled: no per-seed part.
        assert!(row(&rows, "C1").per_seed.is_empty());
        // With one seed nothing is attached: the table is the single seed's.
        let single = with_per_seed(claims(&view(&a)), &per_seed[..1]);
        assert!(single.iter().all(|r| r.per_seed.is_empty()));
        assert!(!claims_table(&single).contains("per seed"));
    }

    #[test]
    fn runs_of_another_config_or_the_same_seed_are_not_pooled() {
        let a = fake("lion", 1, 2, 20, |_, _| (10, true));
        let more_trials = fake("lion", 2, 2, 30, |_, _| (10, true));
        let e = check_poolable(&a, &more_trials).unwrap_err().to_string();
        assert!(
            e.contains("seed-2/lion") && e.contains("trials (20 vs 30)"),
            "{e}"
        );
        let same_seed = fake("lion", 1, 2, 20, |_, _| (10, true));
        let e = check_poolable(&a, &same_seed).unwrap_err().to_string();
        assert!(e.contains("twice"), "{e}");
    }

    #[test]
    fn c5_states_the_accepted_ranges() {
        let ranges: Vec<String> = C5_PAPER_ONSETS.iter().map(|&w| c5_accepted(w)).collect();
        assert_eq!(ranges, ["≤ 20", "5–40", "25–120", "35–160"]);
    }

    #[test]
    fn figure_6a_reference_values_follow_the_configs_gamma() {
        let paper = v_star_chain(7, 5000.0, PAPER_CHAIN_GAMMA);
        assert!((paper[0] - 1310.72).abs() < 1e-9);
        // V*(s_k) = 5000 · γ^(6 − k) for another γ.
        let other = v_star_chain(7, 5000.0, 0.9);
        for (k, v) in other.iter().enumerate() {
            assert!(
                (v - 5000.0 * 0.9f64.powi(6 - k as i32)).abs() < 1e-9,
                "s{k}: {v}"
            );
        }
        assert_eq!(learner_gamma(&LearnerConfig::Random), None);
        assert!(!has_value_estimates(&LearnerConfig::Random));
    }
}
