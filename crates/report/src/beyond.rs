//! The "Beyond the paper" section of `report.md`: each prediction of the paper's Section 6 (and of
//! note 11 and §5's remark on exploration) as a row with its experiments, what they measured and
//! whether the prediction held by a decision rule fixed before the runs (docs/beyond.md), with the
//! figures that show it. It reads the experiments of `cargo xtask beyond` where they are in the
//! folder; rows whose experiments are missing say so.

use crate::aggregate::Window;
use crate::plots::{line_chart, multi_panel, smoothed, Panel, Series};
use crate::report::{est, pct, Loaded, ReportError};
use deictic_experiments::config::{names, ExperimentConfig, TaskConfig};
use deictic_experiments::output::{fold_trials, read_evaluation};
use deictic_experiments::records::{Estimate, EvaluationRecord, SummaryRow, TrialRecord};
use std::collections::{BTreeMap, VecDeque};
use std::fmt::Write;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Trials in a window of the budget comparison and of the teacher's before/after windows.
pub const WINDOW: u32 = 100;

/// Whether a Section 6 prediction held. Three of the outcomes of [`crate::claims::Verdict`]
/// (which also has `Insufficient`), kept apart on purpose: a result the paper reports is
/// *reproduced*, a prediction it only makes is *confirmed*, and each table says which (the
/// words, and the absent-experiment wording, differ).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The measurement meets the prediction's decision rule.
    Confirmed,
    /// It does not.
    NotConfirmed,
    /// An experiment it needs is not in the folder.
    Missing,
    /// An estimate it compares rests on fewer than 2 runs, so its 95 % CI is unknown and no
    /// difference can be said to exceed it.
    Insufficient,
}

impl Verdict {
    fn of(ok: bool) -> Self {
        if ok {
            Verdict::Confirmed
        } else {
            Verdict::NotConfirmed
        }
    }

    /// [`Verdict::of`] `ok`, a rule that compares `estimates`; [`Verdict::Insufficient`] if any
    /// of them rests on fewer than 2 runs.
    fn comparing(estimates: &[&Estimate], ok: bool) -> Self {
        if estimates.iter().any(|e| e.n < 2) {
            Verdict::Insufficient
        } else {
            Verdict::of(ok)
        }
    }

    /// The wording in the table.
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Confirmed => "**confirmed**",
            Verdict::NotConfirmed => "**not confirmed**",
            Verdict::Missing => "not run",
            Verdict::Insufficient => "insufficient data (a CI needs 2 runs)",
        }
    }
}

/// One row of the table: a prediction, its experiments, the measurement and the verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct BeyondRow {
    /// B1, B2, …
    pub id: &'static str,
    /// Where the paper says it, and the prediction (quoted).
    pub prediction: &'static str,
    /// The decision rule applied.
    pub rule: &'static str,
    /// The experiments compared.
    pub experiments: Vec<&'static str>,
    /// What was measured (mean ± 95 % CI over runs).
    pub measured: String,
    /// The verdict.
    pub verdict: Verdict,
}

/// `a` is larger than `b`: their difference exceeds the 95 % CI of the difference,
/// √(h_a² + h_b²) with h the CI half-widths (independent runs).
pub fn larger(a: &Estimate, b: &Estimate) -> bool {
    a.mean - b.mean > (a.ci95 * a.ci95 + b.ci95 * b.ci95).sqrt()
}

/// The mean over runs of a per-run difference `a(run) − b(run)`, of the runs that have both, and
/// its 95 % CI: what compares two measurements of the same runs (paired samples), where
/// [`larger`]'s interval, which takes them as independent, would not fit.
pub fn paired_difference(a: &BTreeMap<u32, f64>, b: &BTreeMap<u32, f64>) -> Estimate {
    Estimate::of(a.iter().filter_map(|(run, x)| b.get(run).map(|y| x - y)))
}

/// A paired difference ([`paired_difference`]) is larger than 0: its mean exceeds its 95 % CI.
pub fn positive(difference: &Estimate) -> bool {
    difference.mean > difference.ci95
}

/// A ratio with its CI, e.g. `1.31 ± 0.02` (the report's [`est`], with its text for fewer than
/// two runs).
fn ratio(e: &Estimate) -> String {
    est(e)
}

/// One run's sums over one window: trials, failures, overt steps, optimal steps.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Sums {
    trials: u64,
    failures: u64,
    steps: u64,
    optimal: u64,
}

impl Sums {
    fn add(&mut self, r: &TrialRecord) {
        self.count(r.solved, r.steps, r.optimal_steps);
    }

    fn count(&mut self, solved: bool, steps: u32, optimal: u32) {
        self.trials += 1;
        self.failures += (!solved) as u64;
        self.steps += steps as u64;
        self.optimal += optimal as u64;
    }
}

/// One run's part of [`Windows`]: sums per window, and the last [`WINDOW`] outcomes before its
/// internal actions reached the budget.
#[derive(Clone, Debug, Default)]
struct RunPart {
    sums: Vec<Sums>,
    next_trial: u32,
    internal_actions: u64,
    reached: bool,
    last: VecDeque<bool>,
}

/// What the Section 6 rows read from a `trials.csv` in one streaming pass, with memory
/// O(runs × windows) whatever the trials: per run, sums over given trial windows, and the failure
/// over the last [`WINDOW`] trials started before the run's internal actions (overt plus
/// perceptual) reached a budget.
#[derive(Clone, Debug)]
pub struct Windows {
    windows: Vec<Range<u32>>,
    budget: u64,
    runs: BTreeMap<u32, RunPart>,
    /// Whether every run's records came in trial order (the budget needs it).
    ordered: bool,
}

impl Windows {
    /// Sums over `windows`, and the failure before `budget` internal actions.
    pub fn new(windows: Vec<Range<u32>>, budget: u64) -> Self {
        Self {
            windows,
            budget,
            runs: BTreeMap::new(),
            ordered: true,
        }
    }

    /// Adds one record.
    pub fn add(&mut self, r: &TrialRecord) {
        let n = self.windows.len();
        let part = self.runs.entry(r.run).or_insert_with(|| RunPart {
            sums: vec![Sums::default(); n],
            ..RunPart::default()
        });
        for (w, s) in self.windows.iter().zip(part.sums.iter_mut()) {
            if w.contains(&r.trial) {
                s.add(r);
            }
        }
        self.ordered &= r.trial == part.next_trial;
        part.next_trial = r.trial + 1;
        if !part.reached {
            if part.last.len() == WINDOW as usize {
                part.last.pop_front();
            }
            part.last.push_back(r.solved);
            part.internal_actions += (r.steps + r.perceptual_actions) as u64;
            part.reached = part.internal_actions >= self.budget;
        }
    }

    /// The failure over window `i`, per run, across runs.
    pub fn failure(&self, i: usize) -> Estimate {
        Estimate::of(self.failure_per_run(i).into_values())
    }

    /// The failure over window `i` of each run with a trial in it.
    pub fn failure_per_run(&self, i: usize) -> BTreeMap<u32, f64> {
        self.per_run(i, |s| {
            (s.trials > 0).then(|| s.failures as f64 / s.trials as f64)
        })
    }

    /// The steps over optimal steps in window `i`, per run, across runs.
    pub fn ratio_to_optimal(&self, i: usize) -> Estimate {
        Estimate::of(self.ratio_per_run(i).into_values())
    }

    /// The steps over optimal steps in window `i` of each run with a trial in it.
    pub fn ratio_per_run(&self, i: usize) -> BTreeMap<u32, f64> {
        self.per_run(i, ratio_of)
    }

    /// `value` of each run's sums over window `i`, where it has one.
    fn per_run(&self, i: usize, value: impl Fn(&Sums) -> Option<f64>) -> BTreeMap<u32, f64> {
        self.runs
            .iter()
            .filter_map(|(&run, p)| value(&p.sums[i]).map(|v| (run, v)))
            .collect()
    }

    /// The failure over the last [`WINDOW`] trials before the budget, per run, across runs, and
    /// how many runs never reached it (their last trials count); `None` if the records were not
    /// in trial order.
    pub fn failure_at_budget(&self) -> Option<(Estimate, usize)> {
        if !self.ordered {
            return None;
        }
        let failure =
            Estimate::of(self.runs.values().map(|p| {
                p.last.iter().filter(|&&s| !s).count() as f64 / p.last.len().max(1) as f64
            }));
        Some((failure, self.runs.values().filter(|p| !p.reached).count()))
    }
}

/// An experiment's [`Windows`], read from its folder.
fn windows_of(exp: &Loaded, windows: Vec<Range<u32>>, budget: u64) -> Result<Windows, ReportError> {
    Ok(fold_trials(
        &exp.dir,
        &exp.manifest,
        || Windows::new(windows.clone(), budget),
        |w, r| w.add(r),
    )?)
}

/// Mean internal actions per run of an experiment (its manifest's total over its runs).
fn internal_actions_per_run(exp: &Loaded) -> u64 {
    exp.manifest.internal_actions / exp.manifest.config.runs.max(1) as u64
}

/// One point of a greedy evaluation curve, each estimate per run over its evaluation trials at
/// that point, across runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvaluationPoint {
    /// Learning trials before the evaluation.
    pub after: u32,
    /// Fraction of the evaluation trials not solved.
    pub failure: Estimate,
    /// Steps over optimal steps, every trial counted (a failed one with its `n_quit` steps), as
    /// the learning trials' ratio is.
    pub ratio: Estimate,
    /// Steps over optimal steps of the solved trials only.
    pub solved_ratio: Estimate,
}

/// Steps over optimal steps of sums that have an optimum.
fn ratio_of(s: &Sums) -> Option<f64> {
    (s.optimal > 0).then(|| s.steps as f64 / s.optimal as f64)
}

/// The steps over optimal steps of each run's evaluation trials after `after` learning trials
/// (every trial counted, as [`EvaluationPoint::ratio`]).
pub fn evaluation_ratio_per_run(records: &[EvaluationRecord], after: u32) -> BTreeMap<u32, f64> {
    let mut runs: BTreeMap<u32, Sums> = BTreeMap::new();
    for r in records.iter().filter(|r| r.after == after) {
        runs.entry(r.run)
            .or_default()
            .count(r.solved, r.steps, r.optimal_steps);
    }
    runs.iter()
        .filter_map(|(&run, s)| ratio_of(s).map(|v| (run, v)))
        .collect()
}

/// The greedy evaluation curve: one [`EvaluationPoint`] per evaluation (`after`), in order.
pub fn evaluation_curve(records: &[EvaluationRecord]) -> Vec<EvaluationPoint> {
    let mut by_point: BTreeMap<u32, BTreeMap<u32, (Sums, Sums)>> = BTreeMap::new();
    for r in records {
        let (all, solved) = by_point
            .entry(r.after)
            .or_default()
            .entry(r.run)
            .or_default();
        all.count(r.solved, r.steps, r.optimal_steps);
        if r.solved {
            solved.count(true, r.steps, r.optimal_steps);
        }
    }
    by_point
        .into_iter()
        .map(|(after, runs)| EvaluationPoint {
            after,
            failure: Estimate::of(
                runs.values()
                    .map(|(s, _)| s.failures as f64 / s.trials.max(1) as f64),
            ),
            ratio: Estimate::of(runs.values().filter_map(|(s, _)| ratio_of(s))),
            solved_ratio: Estimate::of(runs.values().filter_map(|(_, s)| ratio_of(s))),
        })
        .collect()
}

/// The experiments of `cargo xtask beyond`, in report order (besides `lion`, their reference).
pub const EXPERIMENTS: &[&str] = &[
    names::LION_SLIP_1,
    names::LION_SLIP_5,
    names::LION_TIP_5,
    names::LION_THRESHOLD_SLIP_1,
    names::LION_THRESHOLD_SLIP_5,
    names::LION_PARTIAL_SLIP_1,
    names::LION_PARTIAL_SLIP_5,
    names::LION_JITTER,
    names::LION_THRESHOLD_JITTER,
    names::LION_PARTIAL_JITTER,
    names::LION_THRESHOLD,
    names::LION_PARTIAL,
    names::LION_VARIABLE_CYCLE,
    names::LION_SINGLE_CYCLE,
    names::LION_EVALUATED,
    names::LION_DECAYING,
    names::LION_TEACHER,
    names::LION_TEACHER_PARTIAL,
];

/// The trials during which an experiment's teacher speaks (none without one).
fn teacher_trials(c: &ExperimentConfig) -> Option<u32> {
    match c.task {
        TaskConfig::Blocks { teacher, .. } => teacher.is_active().then_some(teacher.trials),
        TaskConfig::Chain { .. } => None,
    }
}

/// The rows, each evaluated on the experiments of `exps` it needs.
pub fn rows(exps: &BTreeMap<String, Loaded>) -> Result<Vec<BeyondRow>, ReportError> {
    let get = |name: &str| exps.get(name);
    let final_failure = |e: &Loaded| e.blocks.failure(Window::Final, None);
    // "`name` final failure" of each experiment of `which` in the folder, in order (the others
    // left out).
    let final_failures_of = |which: &[&str]| -> Vec<String> {
        which
            .iter()
            .filter_map(|c| get(c).map(|e| format!("`{c}` {}", pct(&final_failure(e)))))
            .collect()
    };
    let mut rows = Vec::new();
    let missing = |id, prediction, rule, experiments: Vec<&'static str>| BeyondRow {
        id,
        prediction,
        rule,
        measured: format!(
            "not run: {}",
            experiments
                .iter()
                .filter(|n| !exps.contains_key(**n))
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        experiments,
        verdict: Verdict::Missing,
    };

    // B1–B2: noisy transitions make the plain lion fail.
    for (id, noisy, what) in [
        (
            "B1",
            names::LION_SLIP_5,
            "a grasp or place slips with ε = 0.05",
        ),
        (
            "B2",
            names::LION_TIP_5,
            "the stack placed on tips over with ε' = 0.05",
        ),
    ] {
        let prediction = "§6.1, quasi-deterministic transitions: \"The current lion algorithm is extremely sensitive to such 'failures' and would suppress even consistent lions … one untimely failure can completely destroy an otherwise perfect policy.\"";
        let rule = "the noisy lion's final failure is larger than the deterministic lion's (difference beyond its 95 % CI)";
        let experiments = vec![names::LION, noisy];
        let (Some(lion), Some(n)) = (get(names::LION), get(noisy)) else {
            rows.push(missing(id, prediction, rule, experiments));
            continue;
        };
        let (fl, fnz) = (final_failure(lion), final_failure(n));
        let mut measured = format!(
            "final failure: `lion` {}, `{noisy}` ({what}) {}",
            pct(&fl),
            pct(&fnz)
        );
        if noisy == names::LION_SLIP_5 {
            if let Some(s1) = get(names::LION_SLIP_1) {
                let _ = write!(
                    measured,
                    ", `{}` (ε = 0.01) {}",
                    names::LION_SLIP_1,
                    pct(&final_failure(s1))
                );
            }
        }
        rows.push(BeyondRow {
            id,
            prediction,
            rule,
            experiments,
            measured,
            verdict: Verdict::comparing(&[&fnz, &fl], larger(&fnz, &fl)),
        });
    }

    // B3, B5: tolerant suppression under each kind of noise.
    for (id, noisy, threshold, partial, prediction) in [
        (
            "B3",
            names::LION_SLIP_5,
            names::LION_THRESHOLD_SLIP_5,
            names::LION_PARTIAL_SLIP_5,
            "§6.1: \"One way to overcome this limitation is to allow lions to occasionally overestimate, thereby allowing occasional failures without severely impacting the stability of the optimal policy.\"",
        ),
        (
            "B5",
            names::LION_JITTER,
            names::LION_THRESHOLD_JITTER,
            names::LION_PARTIAL_JITTER,
            "§6.1, minor payoff variation: \"permit a certain amount of overestimation … we suppress it only if it overestimates by too much\"; or \"suppress the lion only partially\" (to 95 % of the lower estimate).",
        ),
    ] {
        let rule = "each tolerant variant's final failure is smaller than the plain lion's under the same noise (beyond the 95 % CI of the difference); confirmed if both are";
        let experiments = vec![noisy, threshold, partial];
        let (Some(n), Some(t), Some(p)) = (get(noisy), get(threshold), get(partial)) else {
            rows.push(missing(id, prediction, rule, experiments));
            continue;
        };
        let (fnz, ft, fp) = (final_failure(n), final_failure(t), final_failure(p));
        let mut measured = format!(
            "final failure: `{noisy}` {}, `{threshold}` {}, `{partial}` {}",
            pct(&fnz),
            pct(&ft),
            pct(&fp)
        );
        // The same suppression rules without noise: whether a variant fails for reasons of its own.
        let controls = final_failures_of(&[names::LION_THRESHOLD, names::LION_PARTIAL]);
        if !controls.is_empty() {
            let _ = write!(measured, "; without noise: {}", controls.join(", "));
        }
        // B3 at the smaller slip too (shown; the verdict is the rule's, at ε = 0.05).
        if id == "B3" {
            let small = final_failures_of(&[
                names::LION_SLIP_1,
                names::LION_THRESHOLD_SLIP_1,
                names::LION_PARTIAL_SLIP_1,
            ]);
            if !small.is_empty() {
                let _ = write!(measured, "; at ε = 0.01: {}", small.join(", "));
            }
        }
        rows.push(BeyondRow {
            id,
            prediction,
            rule,
            experiments,
            measured,
            verdict: Verdict::comparing(
                &[&fnz, &ft, &fp],
                larger(&fnz, &ft) && larger(&fnz, &fp),
            ),
        });
    }

    // B4: jittered rewards make the plain lion fail.
    {
        let prediction = "§6.1, minor payoff variation: \"The current lion algorithm is sensitive to this noise and would have trouble learning the task.\"";
        let rule = "with the goal reward jittered by ±5 %, the lion's final failure is larger than without (beyond the 95 % CI of the difference)";
        let experiments = vec![names::LION, names::LION_JITTER];
        match (get(names::LION), get(names::LION_JITTER)) {
            (Some(l), Some(j)) => {
                let (fl, fj) = (final_failure(l), final_failure(j));
                rows.push(BeyondRow {
                    id: "B4",
                    prediction,
                    rule,
                    experiments,
                    measured: format!(
                        "final failure: `lion` {}, `{}` {}",
                        pct(&fl),
                        names::LION_JITTER,
                        pct(&fj)
                    ),
                    verdict: Verdict::comparing(&[&fj, &fl], larger(&fj, &fl)),
                });
            }
            _ => rows.push(missing("B4", prediction, rule, experiments)),
        }
    }
    rows.sort_by_key(|r| r.id);

    // B6–B7: other perceptual cycles at equal internal-action budgets.
    for (id, variant, prediction) in [
        (
            "B6",
            names::LION_VARIABLE_CYCLE,
            "§4.3 and note 11: \"variable length perceptual cycles in which the cycle either terminates as soon as a consistent internal state is found or increases when inconsistent states are encountered\" (proposed, not tested).",
        ),
        (
            "B7",
            names::LION_SINGLE_CYCLE,
            "Note 11: \"it may be possible to eliminate the distinction between the overt cycle and the perceptual cycle and integrate them into a single cycle in which the action (either overt or perceptual) with the highest utility is chosen\".",
        ),
    ] {
        let rule = "the variant learns at least as well for its internal actions: its failure over the last 100 trials before B internal actions is not larger than the fixed n = 4 cycle's (difference not beyond its 95 % CI; B = the smaller of the two experiments' mean internal actions per run)";
        let experiments = vec![names::LION, variant];
        let (Some(l), Some(v)) = (get(names::LION), get(variant)) else {
            rows.push(missing(id, prediction, rule, experiments));
            continue;
        };
        let budget = internal_actions_per_run(l).min(internal_actions_per_run(v));
        let at = |e: &Loaded| -> Result<Option<(Estimate, usize)>, ReportError> {
            Ok(windows_of(e, Vec::new(), budget)?.failure_at_budget())
        };
        let (Some((fl, nl)), Some((fv, nv))) = (at(l)?, at(v)?) else {
            rows.push(BeyondRow {
                measured: "the trials of a run are not in trial order; no budget comparison".into(),
                ..missing(id, prediction, rule, experiments)
            });
            continue;
        };
        let per_trial = |e: &Loaded| internal_actions_per_run(e) as f64 / e.manifest.config.trials.max(1) as f64;
        let short = |n: usize| if n > 0 { format!(" ({n} runs never reached B)") } else { String::new() };
        rows.push(BeyondRow {
            id,
            prediction,
            rule,
            experiments,
            measured: format!(
                "B = {budget} internal actions; failure before B: `lion` {}{}, `{variant}` {}{}. Internal actions per trial: {:.0} and {:.0}; final failure {} and {}",
                pct(&fl),
                short(nl),
                pct(&fv),
                short(nv),
                per_trial(l),
                per_trial(v),
                pct(&final_failure(l)),
                pct(&final_failure(v)),
            ),
            verdict: Verdict::comparing(&[&fv, &fl], !larger(&fv, &fl)),
        });
    }

    // B8: the cost of exploration.
    {
        let prediction = "§5: the lion's solutions are about 125 % of optimal, a figure that includes the random actions of exploration (\"with probability 1-p (p = 0.9), the decision subsystem chooses its overt action randomly\").";
        let rule = "greedy evaluation trials after the last learning trial take fewer steps relative to optimal than the learning trials of the final window (the per-run difference beyond its 95 % CI: both are measured on the same runs)";
        let experiments = vec![names::LION_EVALUATED];
        match get(names::LION_EVALUATED) {
            Some(e) => {
                let evaluation = read_evaluation(&e.dir, &e.manifest)?;
                let curve = evaluation_curve(&evaluation);
                match curve.last() {
                    Some(g) => {
                        let (lf, lr) = (final_failure(e), e.blocks.ratio_to_optimal(Window::Final));
                        let final_trials = Window::Final.range(e.manifest.config.trials);
                        let learning = windows_of(e, vec![final_trials], u64::MAX)?;
                        let gain = paired_difference(
                            &learning.ratio_per_run(0),
                            &evaluation_ratio_per_run(&evaluation, g.after),
                        );
                        rows.push(BeyondRow {
                            id: "B8",
                            prediction,
                            rule,
                            experiments,
                            measured: format!(
                                "steps / optimal: learning (final window) {}, greedy (after {} trials) {} (solved greedy trials only: {}; learning − greedy per run {}); failure: learning {}, greedy {}",
                                ratio(&lr),
                                g.after,
                                ratio(&g.ratio),
                                ratio(&g.solved_ratio),
                                ratio(&gain),
                                pct(&lf),
                                pct(&g.failure)
                            ),
                            verdict: Verdict::comparing(&[&gain], positive(&gain)),
                        });
                    }
                    None => rows.push(BeyondRow {
                        measured: "no evaluation trials recorded".into(),
                        ..missing("B8", prediction, rule, experiments)
                    }),
                }
            }
            None => rows.push(missing("B8", prediction, rule, experiments)),
        }
    }

    // B9: decaying exploration.
    {
        let prediction = "Exploration need not cost 25 % (our question; the paper explores at a constant p = 0.9): p rising toward 1 over the trials.";
        let rule = "with decaying exploration, the final window's steps relative to optimal are smaller than the constant-p lion's, and its failure is not larger (each difference beyond, or not beyond, its 95 % CI)";
        let experiments = vec![names::LION, names::LION_DECAYING];
        match (get(names::LION), get(names::LION_DECAYING)) {
            (Some(l), Some(d)) => {
                let (lr, dr) = (
                    l.blocks.ratio_to_optimal(Window::Final),
                    d.blocks.ratio_to_optimal(Window::Final),
                );
                let (lf, df) = (final_failure(l), final_failure(d));
                rows.push(BeyondRow {
                    id: "B9",
                    prediction,
                    rule,
                    experiments,
                    measured: format!(
                        "final steps / optimal: `lion` {}, `{}` {}; final failure {} and {}",
                        ratio(&lr),
                        names::LION_DECAYING,
                        ratio(&dr),
                        pct(&lf),
                        pct(&df)
                    ),
                    verdict: Verdict::comparing(
                        &[&lr, &dr, &df, &lf],
                        larger(&lr, &dr) && !larger(&df, &lf),
                    ),
                });
            }
            _ => rows.push(missing("B9", prediction, rule, experiments)),
        }
    }

    // B10–B11: the teacher.
    for (id, exp, unlearns, prediction) in [
        (
            "B10",
            names::LION_TEACHER,
            true,
            "§6.4, supervision: \"the current lion algorithm would unlearn (via suppression) everything it gained by the teacher.\"",
        ),
        (
            "B11",
            names::LION_TEACHER_PARTIAL,
            false,
            "§6.4: \"The modified lion algorithm that resets overestimating lions to 95% of the lower value should overcome this problem and be amenable to instruction.\"",
        ),
    ] {
        let rule = if unlearns {
            "failure over the 100 trials after the teacher goes silent (trial K) is larger than over the 100 trials before it (the per-run difference beyond its 95 % CI: both windows are of the same runs)"
        } else {
            "failure over the 100 trials after the teacher goes silent is not larger than over the 100 trials before it (the per-run difference not beyond its 95 % CI: both windows are of the same runs)"
        };
        let experiments = vec![exp];
        let Some(e) = get(exp) else {
            rows.push(missing(id, prediction, rule, experiments));
            continue;
        };
        let Some(k) = teacher_trials(&e.manifest.config) else {
            rows.push(BeyondRow {
                measured: format!("`{exp}` has no teacher"),
                ..missing(id, prediction, rule, experiments)
            });
            continue;
        };
        let before = k.saturating_sub(WINDOW)..k;
        let after = k..k + WINDOW;
        let w = windows_of(e, vec![before.clone(), after.clone()], u64::MAX)?;
        let (fb, fa) = (w.failure(0), w.failure(1));
        let rise = paired_difference(&w.failure_per_run(1), &w.failure_per_run(0));
        let mut measured = format!(
            "K = {k}; failure over trials {}–{}: {}; over trials {}–{}: {} (after − before per run: {}); final: {}",
            before.start,
            before.end - 1,
            pct(&fb),
            after.start,
            after.end - 1,
            pct(&fa),
            pct(&rise),
            pct(&final_failure(e))
        );
        if let Some(l) = get(names::LION) {
            let lw = windows_of(l, vec![before.clone(), after.clone()], u64::MAX)?;
            let _ = write!(
                measured,
                " (`lion` without a teacher: {}, {}, {})",
                pct(&lw.failure(0)),
                pct(&lw.failure(1)),
                pct(&final_failure(l))
            );
        }
        let rose = positive(&rise);
        rows.push(BeyondRow {
            id,
            prediction,
            rule,
            experiments,
            measured,
            verdict: Verdict::comparing(&[&rise], if unlearns { rose } else { !rose }),
        });
    }
    Ok(rows)
}

/// The rows as a markdown table.
pub fn table(rows: &[BeyondRow]) -> String {
    let mut s = String::from("| id | prediction | decision rule | experiments | measured (mean ± 95 % CI over runs) | verdict |\n|---|---|---|---|---|---|\n");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            r.id,
            r.prediction.replace('|', "\\|"),
            r.rule.replace('|', "\\|"),
            r.experiments
                .iter()
                .map(|e| format!("`{e}`"))
                .collect::<Vec<_>>()
                .join(", "),
            r.measured.replace('|', "\\|"),
            r.verdict.text()
        );
    }
    s
}

/// Failure per trial (1 − success) of the `all` rows, smoothed as the paper's figures are.
fn failure_series(rows: &[SummaryRow], name: &str) -> Series {
    smoothed(Series {
        name: name.to_string(),
        points: rows
            .iter()
            .filter(|r| r.group == "all" && r.n > 0)
            .map(|r| (r.trial as f64, 1.0 - r.success_mean))
            .collect(),
        band: None,
    })
}

/// The failure-per-trial lines of the experiments of `names` present in `exps`.
fn failure_lines(exps: &BTreeMap<String, Loaded>, names: &[&str]) -> Vec<Series> {
    names
        .iter()
        .filter_map(|n| exps.get(*n).map(|e| failure_series(&e.summary, n)))
        .collect()
}

fn failure_panel(title: &str, series: Vec<Series>) -> Panel {
    Panel {
        title: title.to_string(),
        x_label: "trial".to_string(),
        y_label: "failure rate".to_string(),
        series,
        y_range: Some((0.0, 1.0)),
    }
}

/// Draws the section's figures into `dir`; returns the files written.
pub fn figures(dir: &Path, exps: &BTreeMap<String, Loaded>) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    let slip = failure_lines(
        exps,
        &[
            names::LION,
            names::LION_SLIP_1,
            names::LION_SLIP_5,
            names::LION_TIP_5,
            names::LION_THRESHOLD_SLIP_5,
            names::LION_PARTIAL_SLIP_5,
        ],
    );
    let jitter = failure_lines(
        exps,
        &[
            names::LION,
            names::LION_JITTER,
            names::LION_THRESHOLD_JITTER,
            names::LION_PARTIAL_JITTER,
        ],
    );
    let controls = failure_lines(
        exps,
        &[names::LION, names::LION_THRESHOLD, names::LION_PARTIAL],
    );
    if slip.len() > 1 || jitter.len() > 1 || controls.len() > 1 {
        let path = dir.join("beyond-noise.svg");
        multi_panel(
            &path,
            "Section 6.1: the lion under noise, and tolerant suppression",
            &[
                failure_panel("a) failed transitions", slip),
                failure_panel("b) jittered reward", jitter),
                failure_panel("c) the same suppression rules, no noise", controls),
            ],
        )?;
        written.push(path);
    }
    // The cycles against cumulative internal actions: x = mean internal actions used so far.
    let cycles: Vec<Series> = [
        names::LION,
        names::LION_VARIABLE_CYCLE,
        names::LION_SINGLE_CYCLE,
    ]
    .iter()
    .filter_map(|n| exps.get(*n).map(|e| (n, e)))
    .map(|(n, e)| {
        let mut used = 0.0;
        let points = e
            .summary
            .iter()
            .filter(|r| r.group == "all" && r.n > 0)
            .map(|r| {
                used += r.steps_mean + r.perceptual_mean;
                (used, 1.0 - r.success_mean)
            })
            .collect();
        smoothed(Series {
            name: n.to_string(),
            points,
            band: None,
        })
    })
    .collect();
    if cycles.len() > 1 {
        let path = dir.join("beyond-cycles.svg");
        line_chart(
            &path,
            "Perceptual cycles at equal internal-action budgets",
            "internal actions per run so far (mean over runs)",
            "failure rate",
            &cycles,
            Some((0.0, 1.0)),
        )?;
        written.push(path);
    }
    // Greedy evaluation beside learning.
    let mut greedy_panels = Vec::new();
    for n in [names::LION_EVALUATED, names::LION_DECAYING] {
        let Some(e) = exps.get(n) else { continue };
        let curve = evaluation_curve(&read_evaluation(&e.dir, &e.manifest)?);
        let mut series = vec![failure_series(&e.summary, &format!("{n}: learning trials"))];
        if !curve.is_empty() {
            series.push(Series {
                name: format!("{n}: greedy evaluation"),
                points: curve
                    .iter()
                    .map(|c| (c.after as f64, c.failure.mean))
                    .collect(),
                band: Some(
                    curve
                        .iter()
                        .map(|c| (c.after as f64, c.failure.low(), c.failure.high()))
                        .collect(),
                ),
            });
        }
        greedy_panels.push(failure_panel(n, series));
    }
    if !greedy_panels.is_empty() {
        let path = dir.join("beyond-greedy.svg");
        multi_panel(&path, "Greedy trials beside learning", &greedy_panels)?;
        written.push(path);
    }
    let teacher = failure_lines(
        exps,
        &[
            names::LION,
            names::LION_TEACHER,
            names::LION_TEACHER_PARTIAL,
        ],
    );
    if teacher.len() > 1 {
        let k = exps
            .get(names::LION_TEACHER)
            .and_then(|e| teacher_trials(&e.manifest.config))
            .map_or(String::new(), |k| {
                format!(" (the teacher is silent after trial {k})")
            });
        let path = dir.join("beyond-teacher.svg");
        line_chart(
            &path,
            &format!("Section 6.4: supervision{k}"),
            "trial",
            "failure rate",
            &teacher,
            Some((0.0, 1.0)),
        )?;
        written.push(path);
    }
    Ok(written)
}

/// Whether any experiment of the section is in `exps`.
pub fn any(exps: &BTreeMap<String, Loaded>) -> bool {
    EXPERIMENTS.iter().any(|n| exps.contains_key(*n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use deictic_blocks::DifficultyClass;

    fn rec(run: u32, trial: u32, solved: bool, steps: u32, perceptual: u32) -> TrialRecord {
        TrialRecord {
            run,
            trial,
            class: DifficultyClass::Easy,
            steps,
            solved,
            optimal_steps: 2,
            perceptual_actions: perceptual,
            updates: [0; 4],
            overestimates: [0; 4],
            suppressions: [0; 4],
            labelled: [0; 4],
            inconsistent: [0; 4],
        }
    }

    #[test]
    fn every_experiment_of_the_section_is_a_named_experiment() {
        let named: Vec<String> = deictic_experiments::config::named_experiments()
            .into_iter()
            .map(|c| c.name)
            .collect();
        for n in EXPERIMENTS {
            assert!(named.iter().any(|m| m == n), "{n}");
        }
    }

    #[test]
    fn a_difference_counts_only_beyond_the_ci_of_the_difference() {
        let e = |mean, ci95| Estimate { mean, ci95, n: 10 };
        // √(0.3² + 0.4²) = 0.5.
        assert!(larger(&e(1.51, 0.3), &e(1.0, 0.4)));
        assert!(!larger(&e(1.49, 0.3), &e(1.0, 0.4)));
        assert!(!larger(&e(1.0, 0.0), &e(1.0, 0.0)));
    }

    #[test]
    fn paired_samples_are_compared_by_their_per_run_differences() {
        // Four runs whose two measurements vary together: each run rises by 0.1 or 0.12 from a
        // level that differs widely between runs.
        let before: BTreeMap<u32, f64> = [(0, 0.1), (1, 0.5), (2, 0.9), (3, 0.3)].into();
        let after: BTreeMap<u32, f64> = [(0, 0.2), (1, 0.62), (2, 1.0), (3, 0.42), (9, 5.0)].into();
        let d = paired_difference(&after, &before);
        assert_eq!(d.n, 4, "run 9 has no pair");
        assert!((d.mean - 0.11).abs() < 1e-12);
        // sd of (0.1, 0.12, 0.1, 0.12) = 0.011547; 1.96 · sd / 2 = 0.011316.
        assert!((d.ci95 - 0.011316).abs() < 1e-5, "{}", d.ci95);
        assert!(positive(&d));
        // Taken as independent, the same rise is lost in the spread between runs.
        let (a, b) = (
            Estimate::of(after.values().take(4).copied()),
            Estimate::of(before.into_values()),
        );
        assert!(!larger(&a, &b));
        assert!(!positive(&paired_difference(&BTreeMap::new(), &after)));
    }

    #[test]
    fn windows_and_the_budget_are_counted_per_run() {
        // Run 0: 150 trials of 10 internal actions each, the first 120 failed; budget 1000 is
        // reached at trial 99, so the last 100 trials before it are trials 0..=99, all failed.
        // Run 1: 150 trials of 1 internal action, never reaching the budget: its last 100
        // trials (50..=149) count, all solved.
        let mut w = Windows::new(vec![0..50, 100..150], 1000);
        for t in 0..150 {
            w.add(&rec(0, t, t >= 120, 6, 4));
        }
        for t in 0..150 {
            w.add(&rec(1, t, true, 1, 0));
        }
        let (f, never) = w.failure_at_budget().unwrap();
        assert_eq!(never, 1);
        assert_eq!(f.n, 2);
        assert!((f.mean - 0.5).abs() < 1e-12, "{f:?}");
        // Window 100..150: run 0 failed 20 of 50, run 1 none.
        assert!((w.failure(1).mean - 0.2).abs() < 1e-12);
        assert!((w.failure(0).mean - 0.5).abs() < 1e-12);
        // Steps over optimal in window 0: run 0 6/2 = 3, run 1 1/2.
        assert!((w.ratio_to_optimal(0).mean - 1.75).abs() < 1e-12);
        // Records out of trial order: no budget comparison.
        let mut shuffled = Windows::new(Vec::new(), 10);
        shuffled.add(&rec(0, 1, true, 1, 0));
        shuffled.add(&rec(0, 0, true, 1, 0));
        assert!(shuffled.failure_at_budget().is_none());
    }

    #[test]
    fn the_evaluation_curve_averages_per_run_then_across_runs() {
        let e = |run, after, trial, solved, steps| EvaluationRecord {
            run,
            after,
            trial,
            class: DifficultyClass::Easy,
            steps,
            solved,
            optimal_steps: 2,
            perceptual_actions: 0,
        };
        let records = [
            e(0, 50, 0, true, 2),
            e(0, 50, 1, false, 30),
            e(1, 50, 0, true, 4),
            e(1, 50, 1, true, 2),
            e(0, 100, 0, true, 2),
        ];
        let curve = evaluation_curve(&records);
        assert_eq!(curve.len(), 2);
        let p = curve[0];
        assert_eq!(p.after, 50);
        // Failure: run 0 1/2, run 1 0.
        assert!((p.failure.mean - 0.25).abs() < 1e-12);
        // All trials: run 0 32/4 = 8, run 1 6/4 = 1.5; solved only: 1 and 1.5.
        assert!((p.ratio.mean - 4.75).abs() < 1e-12);
        assert!((p.solved_ratio.mean - 1.25).abs() < 1e-12);
        assert_eq!((curve[1].after, curve[1].failure.n), (100, 1));
    }
}
