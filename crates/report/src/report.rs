//! `deictic report`: figures (SVG, laid out like the paper's) and `report.md` for one result
//! folder, or for a folder of result folders (a reproduction), whose report has the claims table
//! C1–C10 (docs/reproduction.md, "Claims"): the claim, the measured value with its 95 % CI over
//! runs, reproduced or not, and the configuration used. The claims and their tests are the table
//! of [`crate::claims`]; each claim's test is stated in the table itself. Claims C4–C10 are
//! pooled over the master seeds found (`DIR/NAME/` and the seed folders `DIR/seed-S/NAME/` of
//! [`crate::seeds`]), with each seed's own value and verdict beside them.

use crate::aggregate::{BlocksAggregates, ChainAggregates, RunOutcomes, Window};
use crate::analysis::final_window;
use crate::claims::{claims, claims_table, with_per_seed, ClaimRow};
use crate::plots;
use crate::seeds::{check_poolable, pool, seed_folders};
use deictic_blocks::DifficultyClass;
use deictic_experiments::config::{names, ExperimentConfig, LearnerConfig, TaskConfig};
use deictic_experiments::output::{
    check_streaming, fold_chain, fold_trials, read_chain, read_manifest, write_atomic, Manifest,
    OutputError,
};
use deictic_experiments::records::{Estimate, SummaryRow, CLASS_NAMES};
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

/// One experiment's data, loaded and checked: the aggregates of its records that the claims,
/// tables and figures read ([`crate::aggregate`]), not the records.
pub struct Loaded {
    /// Its folder.
    pub dir: PathBuf,
    /// Its manifest.
    pub manifest: Manifest,
    /// The aggregates of its trial records (blocks experiments; none for a chain experiment).
    pub blocks: BlocksAggregates,
    /// Summary rows (blocks experiments): [`BlocksAggregates::summary`].
    pub summary: Vec<SummaryRow>,
    /// The aggregates of its chain records (chain experiments; none for a blocks experiment).
    pub chain: ChainAggregates,
    /// Per run, what the comparison of learners reads ([`crate::compare`]), from the same pass.
    pub outcomes: RunOutcomes,
    /// The master seeds whose runs it holds: the config's seed for a result folder; several, in
    /// pooling order, for runs pooled across seeds ([`crate::seeds::pool`]).
    pub seeds: Vec<u64>,
}

/// Loads a result folder, checking every data file against the manifest's checksums. Each data
/// file is read in one streaming pass (checksummed as it is read) into the aggregates of its
/// records and the runs' [`RunOutcomes`], so memory does not grow with its runs or trials.
pub fn load(dir: &Path) -> Result<Loaded, ReportError> {
    let manifest = read_manifest(dir)?;
    let n_trials = manifest.config.trials;
    let (blocks, summary, chain, outcomes) = match manifest.config.task {
        TaskConfig::Blocks { .. } => {
            let (blocks, outcomes) = fold_trials(
                dir,
                &manifest,
                || (BlocksAggregates::new(n_trials), RunOutcomes::new(n_trials)),
                |(a, o), r| {
                    a.add(r);
                    o.add(r.run, r.trial, r.steps, r.solved);
                },
            )?;
            check_streaming(dir, &manifest, "summary.csv")?;
            // The checksums vouch for the data files, not for the manifest's own config: a
            // trials.csv of another size than the config says is a folder changed afterwards.
            let expected = manifest.config.runs as u64 * n_trials as u64;
            if blocks.records() != expected {
                return Err(OutputError::malformed(
                    dir.join("trials.csv"),
                    format!(
                        "{} records, but manifest.json's config has {} runs × {n_trials} trials = \
                         {expected}: the folder was changed after it was written; run the \
                         experiment again",
                        blocks.records(),
                        manifest.config.runs
                    ),
                )
                .into());
            }
            let summary = blocks.summary();
            (blocks, summary, ChainAggregates::default(), outcomes)
        }
        TaskConfig::Chain { .. } => {
            let n_quit = manifest.config.n_quit;
            let (mut chain, outcomes) = fold_chain(
                dir,
                &manifest,
                || (ChainAggregates::default(), RunOutcomes::new(n_trials)),
                |(c, o), r| {
                    o.add(
                        r.run,
                        r.trial,
                        r.steps,
                        crate::compare::chain_trial_reached(r.steps, n_quit),
                    );
                    c.add(r);
                },
            )?;
            if !chain.is_ordered() {
                // Not as the toolkit writes it (each run's records in trial order): from all the
                // records at once.
                chain = ChainAggregates::of(&read_chain(dir, &manifest)?);
            }
            (BlocksAggregates::new(0), Vec::new(), chain, outcomes)
        }
    };
    Ok(Loaded {
        dir: dir.to_path_buf(),
        seeds: vec![manifest.config.seed],
        manifest,
        blocks,
        summary,
        chain,
        outcomes,
    })
}

/// The discount of the paper's chain example (Section 3, Figure 6a): the γ of claim C1.
pub const PAPER_CHAIN_GAMMA: f64 = 0.8;

/// V* of the chain of Figure 5 (states s0 … s(length−1)) for discount `gamma`, by the exact solver.
pub(crate) fn v_star_chain(length: u8, reward: f64, gamma: f64) -> Vec<f64> {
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
        other => other.gamma(),
    }
}

/// Whether an experiment's learner keeps value estimates: the random agent does not, so it has
/// no overestimation fraction (Figure 14, claim C6) and no lions to label.
fn has_value_estimates(learner: &LearnerConfig) -> bool {
    learner_gamma(learner).is_some()
}

/// Every figure [`figures`] may draw into an experiment's folder.
pub const EXPERIMENT_FIGURES: [&str; 9] = [
    "fig6.svg",
    "fig6-free-policy.svg",
    "fig10.svg",
    "fig11.svg",
    "fig12.svg",
    "fig13.svg",
    "fig14.svg",
    "fig14-truth.svg",
    "fig15.svg",
];

/// Draws the figures of one experiment into its folder; returns the files written. A figure of
/// [`EXPERIMENT_FIGURES`] that this experiment does not get is removed if it is there: it was
/// drawn for results the folder held before (`deictic run --force` with another config).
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
            // Figure 6a's reference values for this experiment's own discount (every learner a
            // chain config accepts has one; the paper's γ otherwise).
            let gamma = learner_gamma(&config.learner).unwrap_or(PAPER_CHAIN_GAMMA);
            let v_star = v_star_chain(length, goal_reward, gamma);
            let v_i = exp.chain.final_values();
            let (name, policy) = if fixed_policy {
                ("fig6.svg", "policy held at a_r")
            } else {
                ("fig6-free-policy.svg", "policy free to adapt")
            };
            plots::figure6(&put(name), &v_star, &v_i, policy)?;
        }
        TaskConfig::Blocks { generator, .. } => {
            let run0 = exp.blocks.run0_steps();
            let outliers = matches!(generator, deictic_blocks::PileGenerator::Outliers { .. });
            if outliers {
                plots::figure15(&put("fig15.svg"), &exp.summary)?;
            } else {
                plots::figure10(&put("fig10.svg"), run0)?;
                // The random agent's own figure has no baseline beside it.
                let random_rows = match (&config.learner, random) {
                    (LearnerConfig::Random, _) | (_, None) => &[][..],
                    (_, Some(r)) => r.summary.as_slice(),
                };
                let agent = config.learner.kind();
                plots::figure11(&put("fig11.svg"), agent, &exp.summary, random_rows)?;
                plots::figure12(&put("fig12.svg"), &exp.summary)?;
                plots::figure13(&put("fig13.svg"), &exp.summary)?;
                // Figure 14 plots the fraction of value updates that overestimated: a learner
                // without value estimates (the random agent) has none to plot.
                if has_value_estimates(&config.learner) {
                    plots::figure14(&put("fig14.svg"), &exp.summary)?;
                    if exp.blocks.any_labelled() {
                        plots::figure14_truth(&put("fig14-truth.svg"), &exp.summary)?;
                    }
                }
            }
        }
    }
    for stale in EXPERIMENT_FIGURES {
        let path = dir.join(stale);
        if !written.contains(&path) && path.is_file() {
            std::fs::remove_file(&path).map_err(|source| OutputError::Io {
                path: path.clone(),
                source,
            })?;
        }
    }
    Ok(written)
}

/// What the figures under "Experiments" show, said once above them.
const FIGURES_NOTE: &str = "How to read the figures: a line is the mean over runs at each trial; \
a class's steps or success (Figures 12, 13, 15a-b) is the mean over the runs whose pile at that \
trial is of that class, about a quarter of them; a band is the 95 % CI of each trial's mean \
(normal, so it collapses at a share of 0 or 1). Overestimation (Figures 14, 15c) is, for each \
class of world state updated, the overestimations over the updates of such states, summed over \
all runs at that trial, with no band. Series of more than 300 trials are drawn as 10-trial \
centred moving averages, line and band alike (\"10-trial avg.\"), so a band there is the average \
of the per-trial intervals, wider than the interval of a 10-trial mean. Figure 10 is run 0, not \
a chosen run. `fig14-truth` puts beside Figure 14's overestimations the share of lion updates \
whose decision the exact analysis (Section 3) labels inconsistent, both always as 10-trial \
averages.";

/// `mean ± CI` with two decimals; `n/a (nothing measured)` for an estimate of nothing, and the mean
/// alone (`(n = 1: no CI)`) for an estimate of one value, whose CI is unknown, not 0.
pub(crate) fn est(e: &Estimate) -> String {
    shown(e, 1.0, "", 2, &[])
}

/// [`est`] beside a test against the thresholds `bounds`: the mean gets more decimals (up to 5)
/// where two would print it as a threshold it is not, e.g. 12.503 beside "in [10.5, 12.5]".
pub(crate) fn est_beside(e: &Estimate, bounds: &[f64]) -> String {
    shown(e, 1.0, "", 2, bounds)
}

/// The decimals to print `value` with beside a test against the thresholds `bounds`: `decimals`,
/// or up to 3 more where fewer would print it as a threshold it is not (4.957 beside 5 takes 2).
pub(crate) fn decimals_beside(value: f64, bounds: &[f64], decimals: usize) -> usize {
    let on_a_bound = |d: usize| {
        let printed: f64 = format!("{value:.d$}")
            .parse()
            .expect("a formatted number parses");
        bounds
            .iter()
            .any(|&b| b != value && (printed - b).abs() <= 1e-9 * b.abs().max(1.0))
    };
    (decimals..decimals + 3)
        .find(|&d| !on_a_bound(d))
        .unwrap_or(decimals + 3)
}

/// `scale · e` with `decimals` decimals (the mean more, where it would otherwise print as one of
/// `bounds`, scaled alike) and `unit` after the mean: what [`est`] and [`pct`] print.
fn shown(e: &Estimate, scale: f64, unit: &str, decimals: usize, bounds: &[f64]) -> String {
    let mean = scale * e.mean;
    let scaled: Vec<f64> = bounds.iter().map(|b| scale * b).collect();
    let d = decimals_beside(mean, &scaled, decimals);
    match e.n {
        0 => "n/a (nothing measured)".to_string(),
        1 => format!("{mean:.d$}{unit} (n = 1: no CI)"),
        _ => format!("{mean:.d$}{unit} ± {:.decimals$}", scale * e.ci95),
    }
}

/// `easy X, intermediate Y, …`: one value per class, each written by `show`.
pub(crate) fn by_class<T>(values: &[T], show: impl Fn(&T) -> String) -> String {
    values
        .iter()
        .zip(CLASS_NAMES)
        .map(|(v, name)| format!("{name} {}", show(v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// [`est`] as a percentage with one decimal.
pub(crate) fn pct(e: &Estimate) -> String {
    shown(e, 100.0, " %", 1, &[])
}

/// [`pct`] beside a test against the thresholds `bounds` (fractions): 4.957 % beside "in [5 %,
/// 15 %]: no" prints `4.96 %`, not `5.0 %` (see [`est_beside`]).
pub(crate) fn pct_beside(e: &Estimate, bounds: &[f64]) -> String {
    shown(e, 100.0, " %", 1, bounds)
}

/// A short description of an experiment's config for the table.
pub fn describe_config(c: &ExperimentConfig) -> String {
    describe_config_runs(
        c,
        &format!("{} run{}", c.runs, if c.runs == 1 { "" } else { "s" }),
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
        LearnerConfig::SarsaLambda(p) => format!(
            "Sarsa(λ) α={} γ={} λ={} p={}",
            p.alpha, p.gamma, p.lambda, p.p
        ),
        LearnerConfig::SarsaLambdaOvert(p) => format!(
            "Sarsa(λ) in the overt/perceptual architecture α={} γ={} λ={} p={} p'={} n={} restore view={}",
            p.alpha,
            p.gamma,
            p.lambda,
            p.p,
            p.p_prime,
            p.cycle_length,
            p.restore_view.as_bool()
        ),
        LearnerConfig::WindowedQ(p) => format!(
            "windowed Q k={} α={} γ={} p={}",
            p.window, p.alpha, p.gamma, p.p
        ),
        LearnerConfig::FullStateQ(p) => {
            format!("full-state Q α={} γ={} p={}", p.alpha, p.gamma, p.p)
        }
        LearnerConfig::Usm(p) => format!(
            "Utile Suffix Memory γ={} p={} fringe={} K-S level={} min={} test every {} trials, \
             at most {} instances and {} leaves",
            p.gamma,
            p.p,
            p.fringe_depth,
            p.significance,
            p.min_instances,
            p.split_every,
            p.max_instances,
            p.max_leaves
        ),
    };
    format!(
        "`{}`: {runs} × {} trials, n_quit={}{seed}; {}",
        c.name, c.trials, c.n_quit, learner
    )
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
    let b = &exp.blocks;
    let all_steps = b.steps(Window::Final, None);
    let all_fail = b.failure(Window::Final, None);
    let _ = writeln!(s, "| all | {} | {} | |", est(&all_steps), pct(&all_fail));
    for class in DifficultyClass::ALL {
        let name = class.name();
        let steps = b.steps(Window::Final, Some(class));
        let fail = b.failure(Window::Final, Some(class));
        if steps.n == 0 {
            // No run has a trial of this class in the window (a task without the class, such as
            // clear-green-and-red's "most difficult" on 4 blocks): nothing to estimate.
            let _ = writeln!(s, "| {name} | n/a (no trials) | n/a (no trials) | |");
            continue;
        }
        // A learner without value estimates has no overestimation fraction, and a class with
        // no overt update in the window has none either: both are n/a, not 0 %.
        let over = if has_value_estimates(&c.learner) {
            let e = b.overestimation(Window::Final, class);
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

fn relative(from: &Path, to: &Path) -> String {
    to.strip_prefix(from).unwrap_or(to).display().to_string()
}

/// A note, when experiments here ran fewer runs or trials than their named configs (the paper's
/// scale): their verdicts test a small sample (a smoke test such as `--quick`), not the paper's
/// claims; empty when every experiment has at least its named scale.
fn smaller_scale_note(exps: &BTreeMap<String, Loaded>) -> String {
    let smaller: Vec<String> = exps
        .values()
        .filter_map(|e| {
            let c = &e.manifest.config;
            let full = deictic_experiments::config::named(&e.manifest.name).ok()?;
            (c.runs < full.runs || c.trials < full.trials).then(|| {
                format!(
                    "`{}` {} × {} (named: {} × {})",
                    e.manifest.name, c.runs, c.trials, full.runs, full.trials
                )
            })
        })
        .collect();
    if smaller.is_empty() {
        return String::new();
    }
    let shown = smaller
        .iter()
        .take(3)
        .cloned()
        .collect::<Vec<_>>()
        .join(", ");
    let more = match smaller.len() {
        n if n > 3 => format!(", and {} more", n - 3),
        _ => String::new(),
    };
    format!(
        "**Note: {} of the {} experiments here ran at a smaller scale than their named configs (runs × trials: {shown}{more}), so the verdicts below test that small sample — a smoke test such as `cargo xtask reproduce-figures --quick` — not the paper's claims at its scale.**\n\n",
        smaller.len(),
        exps.len()
    )
}

/// The folders directly under `dir` (the report's folder or one of its seed folders) that hold
/// the work of `deictic run` but no results yet (no
/// `manifest.json`), each with what it holds: a folder another process is writing now, a finished
/// shard (to merge) or the saved runs of a run not finished (to resume). The report leaves them
/// out and says so.
fn unfinished_folders(dir: &Path) -> Vec<(PathBuf, &'static str)> {
    let mut found: Vec<(PathBuf, &'static str)> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| !p.join("manifest.json").is_file())
        .filter_map(|p| {
            let why = if deictic_experiments::run::FolderLock::is_held(&p) {
                "being written by another deictic process now"
            } else if p.join("shard.json").is_file() {
                "a shard: join the shards with `deictic merge`"
            } else if p.join("runs").join("config.toml").is_file() {
                "saved runs of a run not finished: run the same command again"
            } else {
                return None;
            };
            Some((p, why))
        })
        .collect();
    found.sort();
    found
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
    let unfinished = unfinished_folders(folder);
    if exps.is_empty() && !unfinished.is_empty() {
        return Err(ReportError::Input(format!(
            "{}: a seed folder with no results yet: {}",
            folder.display(),
            unfinished
                .iter()
                .map(|(p, why)| format!("{} ({why})", p.display()))
                .collect::<Vec<_>>()
                .join("; ")
        )));
    }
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
        if exp.blocks.records() > 0 {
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
    if exps.is_empty() && dir.join("shard.json").is_file() {
        return Err(ReportError::Input(format!(
            "{}: a shard folder, not results; join the shards first (`deictic merge SHARD_DIR... \
             --out DIR`), then report DIR",
            dir.display()
        )));
    }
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
        .get(names::LION)
        .or_else(|| exps.values().next())
        .map_or(0, |e| e.manifest.config.seed);
    // The comparison reads each seed's runs on their own, before pooling moves them.
    let compare = if crate::compare::any(&exps) {
        let groups: Vec<crate::compare::SeedGroup<'_>> = std::iter::once((own_seed, &exps))
            .chain(seed_groups.iter().map(|(s, g)| (*s, g)))
            .collect();
        Some(crate::compare::section(dir, &exps, &groups)?)
    } else {
        None
    };
    let compared = compare.as_ref().map(|c| c.rows.clone()).unwrap_or_default();
    let all_figures: Vec<Result<Vec<PathBuf>, ReportError>> = exps
        .values()
        .collect::<Vec<_>>()
        .par_iter()
        .map(|exp| figures(exp, exps.get(names::RANDOM)))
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

    let consistency_md = crate::consistency::section(&exps, &compared, own_seed);
    let mut md = String::from("# Reproduction of Whitehead & Ballard (1991)\n\nGenerated by `deictic report`. Each claim of the paper beside what this toolkit measures (the tests are docs/reproduction.md's). Confidence intervals are 1.96 standard errors over runs (a CI of ± 0 to the digits shown means the runs hardly differ, often that every run gave the same value, such as no failure in any run: the normal interval collapses there, and does not say how sure the value is); \"final\" means the last 100 trials (or the last tenth of a shorter run)");
    if let Some(l) = exps.get(names::LION) {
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
    md.push_str(&smaller_scale_note(&exps));
    if per_seed.len() > 1 {
        let _ = write!(
            md,
            "Claims C4–C10 are evaluated on the runs of master seeds {seeds_list} pooled (the folders `NAME/` and `{prefix}S/NAME/`): the measured value and the verdict are the pooled ones, and each seed's own value and verdict follow them (\"per seed\"), so that no headline rests on one seed. C1–C3 (the chain) use seed {own_seed} only.\n\n",
            prefix = crate::seeds::SEED_FOLDER_PREFIX
        );
    } else {
        // The seeds of the blocks experiments (C4–C10's): one, as the reproduction writes
        // them, or each experiment's.
        let blocks: Vec<&Loaded> = exps
            .values()
            .filter(|e| matches!(e.manifest.config.task, TaskConfig::Blocks { .. }))
            .collect();
        let seeds: std::collections::BTreeSet<u64> =
            blocks.iter().map(|e| e.manifest.config.seed).collect();
        let which = if seeds.len() <= 1 {
            format!("the one master seed {own_seed} of these folders")
        } else {
            let each: Vec<String> = blocks
                .iter()
                .map(|e| format!("`{}` {}", e.manifest.name, e.manifest.config.seed))
                .collect();
            format!("one master seed per experiment ({})", each.join(", "))
        };
        let _ = write!(
            md,
            "Note: no seed folders (`{prefix}S/NAME/`) here, so claims C4–C10 rest on {which}. `cargo xtask reproduce-figures` also runs the experiments of C4–C10 at two more master seeds into such folders, and the report then pools them.\n\n",
            prefix = crate::seeds::SEED_FOLDER_PREFIX
        );
    }
    // Those of the seed folders too: their results are pooled into C4–C10 like `dir`'s.
    let mut unfinished = unfinished_folders(dir);
    for (_, seed_dir) in crate::seeds::seed_folders(dir).unwrap_or_default() {
        unfinished.extend(unfinished_folders(&seed_dir));
    }
    if !unfinished.is_empty() {
        let _ = write!(
            md,
            "Not in this report (no results yet): {}.\n\n",
            unfinished
                .iter()
                .map(|(p, why)| format!("`{}` ({why})", relative(dir, p)))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    md.push_str("## Claims\n\n");
    md.push_str(&claims_table(&rows));
    if let Some(long) = exps.get(names::LION_LONG) {
        // The same tests on the lion trained longer than the paper's 1000 trials. When lion-long
        // was run with no more trials than lion (e.g. at the quick scale), its rows would only
        // repeat C4–C6 on a second sample of the same budget, so they are left out.
        let long_trials = long.manifest.config.trials;
        let lion_trials = exps.get(names::LION).map(|l| l.manifest.config.trials);
        let w = final_window(long_trials);
        if lion_trials.is_some_and(|n| long_trials <= n) {
            let _ = write!(
                md,
                "\n`lion-long` was run with {long_trials} trials per run, no more than `lion`, so the tests of C4–C6 after a longer training are not repeated for it here (its results are under Experiments below).\n"
            );
        } else {
            let mut longer = view.clone();
            longer.insert(names::LION.to_string(), long);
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
    if crate::beyond::any(&exps) {
        let rows = crate::beyond::rows(&exps)?;
        let figs = crate::beyond::figures(dir, &exps)?;
        md.push_str("\n## Beyond the paper (Section 6)\n\nSection 6 of the paper lists proposals that \"have not been implemented or tested\", each with a prediction; note 11 and §4.3 add two perceptual cycles. Each row is one prediction, the experiments of `cargo xtask beyond` that test it (each against `lion` at the same seed and scale), what they measured, and the verdict by the decision rule written down before the runs (docs/beyond.md explains each result). \"Final\" is the last 100 trials, as in the claims.\n\n");
        md.push_str(&crate::beyond::table(&rows));
        for f in &figs {
            let _ = writeln!(md, "\n![{}]({})", relative(dir, f), relative(dir, f));
        }
        written.extend(figs);
    }
    if let Some(c) = compare {
        md.push_str(&c.markdown);
        written.extend(c.figures);
    }
    md.push_str(&format!("\n## Experiments\n\n{FIGURES_NOTE}\n"));
    for exp in exps.values() {
        let figs = figures_of.remove(&exp.manifest.name).unwrap_or_default();
        let _ = writeln!(
            md,
            "\n### {}\n\n{}\n\n{}  \nwall time {:.1} s, {} thread{}, peak memory {} MiB, git {}\n",
            exp.manifest.name,
            exp.manifest.config.description,
            describe_config(&exp.manifest.config),
            exp.manifest.wall_time_s,
            exp.manifest.threads,
            if exp.manifest.threads == 1 { "" } else { "s" },
            exp.manifest.peak_rss_kib / 1024,
            exp.manifest.git_revision
        );
        if exp.blocks.records() > 0 {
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
    use crate::claims::{final_of, Verdict};
    use deictic_experiments::records::TrialRecord;

    #[test]
    fn a_value_beside_a_threshold_never_prints_as_the_threshold() {
        let e = |mean: f64, ci95: f64| Estimate { mean, ci95, n: 200 };
        // lion-long's final most-difficult failure, tested against [5 %, 15 %].
        assert_eq!(pct(&e(0.04957, 0.0098)), "5.0 % ± 1.0");
        assert_eq!(
            pct_beside(&e(0.04957, 0.0098), &[0.05, 0.15]),
            "4.96 % ± 1.0"
        );
        assert_eq!(
            pct_beside(&e(0.150004, 0.01), &[0.05, 0.15]),
            "15.0004 % ± 1.0"
        );
        // On the bound, or clear of it: the usual decimals.
        assert_eq!(pct_beside(&e(0.05, 0.01), &[0.05]), "5.0 % ± 1.0");
        assert_eq!(pct_beside(&e(0.0612, 0.01), &[0.05]), "6.1 % ± 1.0");
        assert_eq!(est_beside(&e(12.503, 0.2), &[10.5, 12.5]), "12.503 ± 0.20");
        assert_eq!(
            est_beside(&e(13.15, 0.17), &[10.5, 12.5]),
            est(&e(13.15, 0.17))
        );
        // Bare numbers (the headlines, C7's differences): 3.004 above a range ending at 3, and a
        // difference just below 0, which would print as -0.00.
        assert_eq!(decimals_beside(3.004, &[0.0, 3.0], 2), 3);
        assert_eq!(decimals_beside(-0.001, &[0.0, 3.0], 2), 3);
        assert_eq!(decimals_beside(2.5, &[0.0, 3.0], 2), 2);
        assert_eq!(
            decimals_beside(3.0, &[0.0, 3.0], 2),
            2,
            "on the bound itself"
        );
        let one = Estimate {
            mean: 0.04957,
            ci95: 0.0,
            n: 1,
        };
        assert_eq!(pct_beside(&one, &[0.05]), "4.96 % (n = 1: no CI)");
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
        fake_records(name, seed, runs, trials, |run, trial| {
            let (steps, solved) = steps_solved(run, trial);
            TrialRecord {
                steps,
                solved,
                ..plain_record(run, trial)
            }
        })
    }

    /// Trial `trial` of run `run` as [`fake`] makes it with 10 steps, solved: class t % 4,
    /// search optimum 8, one update per class and no overestimate.
    fn plain_record(run: u32, trial: u32) -> TrialRecord {
        TrialRecord {
            run,
            trial,
            class: DifficultyClass::ALL[trial as usize % 4],
            steps: 10,
            solved: true,
            optimal_steps: 8,
            perceptual_actions: 0,
            updates: [1; 4],
            overestimates: [0; 4],
            suppressions: [0; 4],
            labelled: [0; 4],
            inconsistent: [0; 4],
        }
    }

    /// [`fake`] with every record given by `record(run, trial)` (whose `run` and `trial` fields
    /// must be those two).
    fn fake_records(
        name: &str,
        seed: u64,
        runs: u32,
        trials: u32,
        record: impl Fn(u32, u32) -> TrialRecord,
    ) -> Loaded {
        let mut config = deictic_experiments::config::named(name).unwrap();
        config.seed = seed;
        config.runs = runs;
        config.trials = trials;
        let trials_v: Vec<TrialRecord> = (0..runs)
            .flat_map(|run| (0..trials).map(move |trial| (run, trial)))
            .map(|(run, trial)| record(run, trial))
            .collect();
        let blocks = BlocksAggregates::of(&trials_v, trials);
        let mut outcomes = RunOutcomes::new(trials);
        for r in &trials_v {
            outcomes.add(r.run, r.trial, r.steps, r.solved);
        }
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
            summary: blocks.summary(),
            blocks,
            chain: ChainAggregates::default(),
            outcomes,
            seeds: vec![seed],
        }
    }

    fn row<'a>(rows: &'a [ClaimRow], id: &str) -> &'a ClaimRow {
        rows.iter().find(|r| r.id == id).unwrap()
    }

    /// The trials per run of the claim tests' experiments ([`shaped`]): the first window is
    /// trials 0–9, the final window trials 36–39, one of each class in class order.
    const TRIALS: u32 = 40;
    /// The first trial of the final window of [`TRIALS`] trials (an easy one).
    const FINAL_START: u32 = 36;

    /// An experiment `name` at seed 1 of `runs` runs of [`TRIALS`] trials: [`plain_record`]s
    /// changed by `edit(run, trial, record)`.
    fn shaped(name: &str, runs: u32, edit: impl Fn(u32, u32, &mut TrialRecord)) -> Loaded {
        fake_records(name, 1, runs, TRIALS, |run, trial| {
            let mut r = plain_record(run, trial);
            edit(run, trial, &mut r);
            r
        })
    }

    /// The verdict of claim `id` on `exps` (the experiments it needs).
    fn verdict(id: &str, exps: &[Loaded]) -> Verdict {
        let view: BTreeMap<String, &Loaded> =
            exps.iter().map(|e| (e.manifest.name.clone(), e)).collect();
        crate::claims::claim(id).unwrap().evaluate(&view).verdict
    }

    /// An experiment `name` of 10 runs whose final trials take `steps` each, with the first
    /// final trial of runs `0..failed` not solved: a final failure of 2.5 % per failed run.
    fn final_steps_failing(name: &str, steps: u32, failed: u32) -> Loaded {
        shaped(name, 10, move |run, t, r| {
            if t >= FINAL_START {
                r.steps = steps;
                r.solved = !(t == FINAL_START && run < failed);
            }
        })
    }

    // The pass/fail tests of claims C4 and C6–C10 (crate::claims), each met at the edge of its
    // thresholds and missed just beyond each, one at a time (C5 has its own in claims.rs). The
    // values are exact in binary (quarters and tenths of sums), so the edges are the constants.
    use Verdict::{NotReproduced as Fail, Reproduced as Pass};

    #[test]
    fn c4_passes_at_the_edges_of_its_tests_and_fails_just_beyond_each() {
        // The lion: `first` steps in each of the first 10 trials, the final trials `last` steps
        // out of an optimum of `optimum` each, and runs 0..failed failing one final trial.
        let lion = |first: u32, last: [u32; 4], optimum: u32, failed: u32| {
            shaped(names::LION, 10, move |run, t, r| {
                r.optimal_steps = optimum;
                if t < 10 {
                    r.steps = first;
                }
                if t >= FINAL_START {
                    r.steps = last[(t - FINAL_START) as usize];
                    r.solved = !(t == FINAL_START && run < failed);
                }
            })
        };
        let random = |steps| {
            shaped(names::RANDOM, 10, move |_, _, r| {
                r.steps = steps;
                r.solved = false;
            })
        };
        let c4 = |l, r| verdict("C4", &[l, r]);
        // First 10 trials 25 steps, final 12.5 at ×1.25 of an optimum of 10, 2.5 % failure,
        // random 27: every edge at once.
        assert_eq!(c4(lion(25, [12, 13, 12, 13], 10, 1), random(27)), Pass);
        // Final steps 10.5, the lower end, at ×1.17 of an optimum of 9.
        assert_eq!(c4(lion(30, [10, 11, 10, 11], 9, 0), random(30)), Pass);
        let missed = [
            (
                lion(24, [12; 4], 10, 0),
                random(30),
                "first 10 trials 24 steps",
            ),
            (
                lion(30, [13; 4], 10, 0),
                random(30),
                "final 13 steps (×1.3)",
            ),
            (
                lion(30, [10; 4], 8, 0),
                random(30),
                "final 10 steps (×1.25)",
            ),
            (lion(30, [11; 4], 10, 0), random(30), "×1.1 of the optimum"),
            (lion(30, [12; 4], 8, 0), random(30), "×1.5 of the optimum"),
            (lion(30, [12; 4], 10, 2), random(30), "final failure 5 %"),
            (lion(30, [12; 4], 10, 0), random(26), "random 26 steps"),
        ];
        for (l, r, what) in missed {
            assert_eq!(c4(l, r), Fail, "{what}");
        }
    }

    #[test]
    fn c6_passes_at_the_edges_of_its_tests_and_fails_just_beyond_each() {
        // Ten updates of each class in every final trial (40 a run), and `over[k]` of class
        // k's overestimated in the first: a final overestimation of over[k] / 40.
        let c6 = |over: [u32; 4]| {
            let lion = shaped(names::LION, 2, move |_, t, r| {
                if t >= FINAL_START {
                    r.updates = [10; 4];
                }
                if t == FINAL_START {
                    r.overestimates = over;
                }
            });
            verdict("C6", &[lion])
        };
        assert_eq!(c6([4, 8, 12, 16]), Pass, "10 %, 20 %, 30 %, 40 %");
        assert_eq!(
            c6([4, 4, 4, 14]),
            Pass,
            "most difficult 35 %, easy tied lowest"
        );
        assert_eq!(c6([0, 8, 12, 22]), Pass, "most difficult 55 %");
        assert_eq!(c6([5, 8, 12, 16]), Fail, "easy 12.5 %");
        assert_eq!(c6([4, 3, 12, 16]), Fail, "intermediate below easy");
        assert_eq!(c6([4, 8, 12, 13]), Fail, "most difficult 32.5 %");
        assert_eq!(c6([4, 8, 12, 23]), Fail, "most difficult 57.5 %");
    }

    #[test]
    fn c7_passes_at_the_edges_of_its_tests_and_fails_just_beyond_each() {
        let outliers = |steps, failed| final_steps_failing(names::LION_OUTLIERS, steps, failed);
        let lion = |failed| final_steps_failing(names::LION, 12, failed);
        let c7 = |o, l| verdict("C7", &[o, l]);
        assert_eq!(c7(outliers(12, 0), lion(0)), Pass, "as good as the lion");
        assert_eq!(
            c7(outliers(15, 4), lion(0)),
            Pass,
            "3 steps, 10 points worse"
        );
        assert_eq!(c7(outliers(11, 0), lion(0)), Fail, "a step better");
        assert_eq!(c7(outliers(16, 0), lion(0)), Fail, "4 steps worse");
        assert_eq!(c7(outliers(12, 5), lion(0)), Fail, "12.5 points worse");
        assert_eq!(c7(outliers(12, 0), lion(1)), Fail, "2.5 points better");
    }

    #[test]
    fn c8_passes_at_the_edge_of_its_test_and_fails_just_below() {
        let variance = |failed| final_steps_failing(names::VARIANCE_SUBTRACTION, 12, failed);
        let lion = |failed| final_steps_failing(names::LION, 12, failed);
        let c8 = |v, l| verdict("C8", &[v, l]);
        assert_eq!(c8(variance(8), lion(0)), Pass, "20 points above");
        assert_eq!(c8(variance(10), lion(2)), Pass, "25 %, 20 points above 5 %");
        assert_eq!(c8(variance(7), lion(0)), Fail, "17.5 points above");
        assert_eq!(c8(variance(8), lion(1)), Fail, "17.5 points above 2.5 %");
    }

    #[test]
    fn c9_passes_at_the_edge_of_its_test_and_fails_just_below() {
        // Plain Q failing the first `first_run` final trials of run 0 and `others` of the
        // other nine runs' (a quarter per trial).
        let c9 = |first_run: u32, others: u32| {
            let plain = shaped(names::PLAIN_Q, 10, move |run, t, r| {
                if t >= FINAL_START {
                    let failing = if run == 0 { first_run } else { others };
                    r.solved = t - FINAL_START >= failing;
                }
            });
            verdict("C9", &[plain])
        };
        assert_eq!(c9(2, 2), Pass, "50 %");
        assert_eq!(c9(4, 4), Pass, "all");
        assert_eq!(c9(1, 2), Fail, "47.5 %");
    }

    #[test]
    fn c10_reads_the_most_difficult_class_alone_at_the_edge_of_its_test() {
        // 20 runs: the most difficult final trial (39) of runs 0..failed not solved, and the
        // easy one (36) of every run not solved, which C10 does not read.
        let c10 = |failed: u32| {
            let nquit = shaped(names::LION_NQUIT40, 20, move |run, t, r| {
                if t == FINAL_START {
                    r.solved = false;
                }
                if t == FINAL_START + 3 {
                    assert_eq!(r.class, DifficultyClass::MostDifficult);
                    r.solved = run >= failed;
                }
            });
            verdict("C10", &[nquit])
        };
        assert_eq!(c10(0), Pass, "none");
        assert_eq!(c10(1), Pass, "5 %");
        assert_eq!(c10(2), Fail, "10 %");
    }

    #[test]
    fn a_claim_without_the_data_its_test_reads_is_insufficient_not_passed() {
        // No most-difficult trial in the final window: a failure rate of nothing is no 0 %.
        let no_hard = shaped(names::LION_NQUIT40, 20, |_, t, r| {
            if t >= FINAL_START {
                r.class = DifficultyClass::Easy;
            }
        });
        assert_eq!(verdict("C10", &[no_hard]), Verdict::Insufficient);
        // C6: no value update of the most difficult class in the final window.
        let no_hard_c6 = shaped(names::LION, 10, |_, t, r| {
            if t >= FINAL_START {
                r.updates[DifficultyClass::MostDifficult.index()] = 0;
                r.overestimates[DifficultyClass::MostDifficult.index()] = 0;
            }
        });
        assert_eq!(verdict("C6", &[no_hard_c6]), Verdict::Insufficient);
        let with_updates = shaped(names::LION, 10, |_, _, _| {});
        assert_ne!(verdict("C6", &[with_updates]), Verdict::Insufficient);
        // One run: no confidence interval, whatever the means say (with 20 runs these pass).
        let one = shaped(names::LION_NQUIT40, 1, |_, _, _| {});
        assert_eq!(verdict("C10", &[one]), Verdict::Insufficient);
        assert_eq!(
            verdict("C10", &[shaped(names::LION_NQUIT40, 20, |_, _, _| {})]),
            Pass
        );
        let row = crate::claims::claim("C10")
            .unwrap()
            .evaluate(&BTreeMap::from([(
                names::LION_NQUIT40.to_string(),
                &shaped(names::LION_NQUIT40, 1, |_, _, _| {}),
            )]));
        assert!(row.measured.contains("fewer than 2"), "{}", row.measured);
        assert!(row.measured.contains("(n = 1: no CI)"), "{}", row.measured);
    }

    #[test]
    fn claims_pool_the_runs_of_two_seeds_and_show_each_seeds_own_result() {
        // Seed 1: runs of 10 and 12 steps, all solved; seed 2: 14 and 16 steps. Plain Q fails
        // every trial at seed 1 and none at seed 2: pooled, half of them (C9 needs ≥ 50 %).
        let lion = |seed, base| fake(names::LION, seed, 2, 20, move |r, _| (base + 2 * r, true));
        let random = |seed| fake(names::RANDOM, seed, 2, 20, |_, _| (29, false));
        let plain = |seed, solved| fake(names::PLAIN_Q, seed, 2, 20, move |_, _| (20, solved));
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
        assert_eq!(l.blocks.records(), 80);
        assert_eq!(
            l.blocks.runs().collect::<Vec<_>>(),
            [0, 1, 2, 3],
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
    fn every_blocks_claim_is_evaluated_when_its_experiments_are_there() {
        let blocks = [
            names::LION,
            names::RANDOM,
            names::LION_OUTLIERS,
            names::LION_NQUIT40,
            names::PLAIN_Q,
            names::VARIANCE_SUBTRACTION,
        ];
        let exps: Vec<Loaded> = blocks
            .iter()
            .map(|name| fake(name, 1, 2, 20, |_, _| (10, true)))
            .collect();
        let view: BTreeMap<String, &Loaded> =
            exps.iter().map(|e| (e.manifest.name.clone(), e)).collect();
        for r in claims(&view) {
            // Only the chain claims (C2, C3) lack their experiments here.
            let missing = r.verdict == Verdict::Missing;
            assert_eq!(
                missing,
                matches!(r.id, "C2" | "C3"),
                "{}: {}",
                r.id,
                r.measured
            );
        }
    }

    #[test]
    fn runs_of_another_config_or_the_same_seed_are_not_pooled() {
        let a = fake(names::LION, 1, 2, 20, |_, _| (10, true));
        let more_trials = fake(names::LION, 2, 2, 30, |_, _| (10, true));
        let e = check_poolable(&a, &more_trials).unwrap_err().to_string();
        assert!(
            e.contains("seed-2/lion") && e.contains("trials (20 vs 30)"),
            "{e}"
        );
        let same_seed = fake(names::LION, 1, 2, 20, |_, _| (10, true));
        let e = check_poolable(&a, &same_seed).unwrap_err().to_string();
        assert!(e.contains("twice"), "{e}");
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
