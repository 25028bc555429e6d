//! The paper's claims C1–C10 as data (docs/reproduction.md, "Claims"): one [`Claim`] per claim
//! in [`CLAIMS`], with the experiments its test needs (by the config's [`names`]), the paper's
//! statement and the test as printed in the claims table, and one function per claim applying
//! that test. The thresholds are the named constants below; the printed test text interpolates
//! them, so the table cannot state one test and apply another. A claim whose experiments are not
//! all in the folder is reported missing, naming them.

use crate::aggregate::Window;
use crate::analysis::onset;
use crate::report::{
    by_class, decimals_beside, describe_config, describe_loaded, est, est_beside, pct, pct_beside,
    v_star_chain, Loaded, PAPER_CHAIN_GAMMA,
};
use deictic_blocks::DifficultyClass;
use deictic_experiments::config::names;
use deictic_experiments::records::Estimate;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::ops::RangeInclusive;

/// Whether a claim was reproduced. Kept apart from [`crate::beyond::Verdict`] (a Section 6
/// prediction *confirmed* or not): the two tables word their verdicts differently.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The measurement meets the claim's stated test.
    Reproduced,
    /// It does not.
    NotReproduced,
    /// The experiment it needs is not in the folder.
    Missing,
    /// The experiments are there but hold too little to test: fewer than 2 runs (no
    /// confidence interval), or no trials at all of a class the test reads.
    Insufficient,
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
            Verdict::Insufficient => "n/a",
        }
    }

    /// The table's wording.
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::NotReproduced => "**not reproduced**",
            Verdict::Missing => "missing (experiment not run)",
            Verdict::Insufficient => "**insufficient data** (see measured)",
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

/// What a claim's test found on the experiments it needs.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// What was measured (with 95 % CIs): [`ClaimRow::measured`].
    pub measured: String,
    /// Whether the measurement meets the test.
    pub passed: bool,
    /// The experiment(s) and key parameters used: [`ClaimRow::config`].
    pub config: String,
    /// The tested quantities in a few words: [`ClaimRow::headline`].
    pub headline: String,
    /// Why the data cannot decide the test (a class the test reads has no trials), if so: the
    /// verdict is then [`Verdict::Insufficient`] whatever `passed` says.
    pub insufficient: Option<String>,
}

/// One claim of the paper: the row of [`CLAIMS`] that states it, says what it needs and tests it.
pub struct Claim {
    /// C1 … C10.
    pub id: &'static str,
    /// The experiments its test reads (names of [`names`]), in the order [`Claim::test`]
    /// receives them; empty for a claim on the exact solution alone (C1).
    pub needs: &'static [&'static str],
    /// Whether it is evaluated on the runs of every master seed pooled, with each seed's own
    /// result beside ([`with_per_seed`]); C1–C3 (the chain and its exact solution) are not.
    pub pooled: bool,
    /// The paper's claim and the test applied, as printed in the table's "claim and test".
    pub statement: fn() -> String,
    /// The test, applied to the experiments of [`Claim::needs`] in that order.
    pub test: fn(&[&Loaded]) -> Outcome,
}

impl Claim {
    /// The claim's row on the experiments found (by name): its test's outcome, or a missing
    /// row naming the experiments it needs if one of them is not there.
    pub fn evaluate(&self, exps: &BTreeMap<String, &Loaded>) -> ClaimRow {
        let found: Option<Vec<&Loaded>> = self
            .needs
            .iter()
            .map(|name| exps.get(*name).copied())
            .collect();
        let claim = (self.statement)();
        match found {
            Some(found) => {
                let o = (self.test)(&found);
                // A test over runs (every claim but C1) needs two runs for a confidence interval.
                let too_few = found.iter().find(|e| e.manifest.config.runs < 2).map(|e| {
                    format!(
                        "`{}` has {} run: fewer than 2, so no confidence interval",
                        e.manifest.name, e.manifest.config.runs
                    )
                });
                let (measured, verdict) = match o.insufficient.or(too_few) {
                    Some(why) => (format!("{}; {why}", o.measured), Verdict::Insufficient),
                    None => (o.measured, Verdict::of(o.passed)),
                };
                ClaimRow {
                    id: self.id,
                    claim,
                    measured,
                    verdict,
                    config: o.config,
                    headline: o.headline,
                    per_seed: Vec::new(),
                }
            }
            None => {
                let needs = format!("needs `{}`", self.needs.join(" and "));
                ClaimRow {
                    id: self.id,
                    claim,
                    measured: needs.clone(),
                    verdict: Verdict::Missing,
                    config: String::new(),
                    headline: needs,
                    per_seed: Vec::new(),
                }
            }
        }
    }
}

/// The claims C1–C10, in table order.
pub const CLAIMS: &[Claim] = &[
    Claim {
        id: "C1",
        needs: &[],
        pooled: false,
        statement: c1_statement,
        test: c1,
    },
    Claim {
        id: "C2",
        needs: &[names::CHAIN_FIXED],
        pooled: false,
        statement: c2_statement,
        test: c2,
    },
    Claim {
        id: "C3",
        needs: &[names::CHAIN_FREE],
        pooled: false,
        statement: c3_statement,
        test: c3,
    },
    Claim {
        id: "C4",
        needs: &[names::LION, names::RANDOM],
        pooled: true,
        statement: c4_statement,
        test: c4,
    },
    Claim {
        id: "C5",
        needs: &[names::LION],
        pooled: true,
        statement: c5_statement,
        test: c5,
    },
    Claim {
        id: "C6",
        needs: &[names::LION],
        pooled: true,
        statement: c6_statement,
        test: c6,
    },
    Claim {
        id: "C7",
        needs: &[names::LION_OUTLIERS, names::LION],
        pooled: true,
        statement: c7_statement,
        test: c7,
    },
    Claim {
        id: "C8",
        needs: &[names::VARIANCE_SUBTRACTION, names::LION],
        pooled: true,
        statement: c8_statement,
        test: c8,
    },
    Claim {
        id: "C9",
        needs: &[names::PLAIN_Q],
        pooled: true,
        statement: c9_statement,
        test: c9,
    },
    Claim {
        id: "C10",
        needs: &[names::LION_NQUIT40],
        pooled: true,
        statement: c10_statement,
        test: c10,
    },
];

/// The claim `id` of [`CLAIMS`], if there is one.
pub fn claim(id: &str) -> Option<&'static Claim> {
    CLAIMS.iter().find(|c| c.id == id)
}

/// Evaluates the claims C1–C10 on the experiments found (by name), in [`CLAIMS`] order.
pub fn claims(exps: &BTreeMap<String, &Loaded>) -> Vec<ClaimRow> {
    CLAIMS.iter().map(|c| c.evaluate(exps)).collect()
}

/// `rows` (claims evaluated on pooled runs) with each seed's own result attached to the rows of
/// the [`Claim::pooled`] claims: `per_seed` holds, per master seed in order, the claims evaluated
/// on that seed's runs alone. With fewer than two seeds nothing is attached (the rows are one
/// seed's).
pub fn with_per_seed(mut rows: Vec<ClaimRow>, per_seed: &[(u64, Vec<ClaimRow>)]) -> Vec<ClaimRow> {
    if per_seed.len() < 2 {
        return rows;
    }
    for row in rows
        .iter_mut()
        .filter(|r| claim(r.id).is_some_and(|c| c.pooled))
    {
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

/// Why a test cannot use `e`, an estimate over the final window's `what` (a class's trials or
/// value updates): there are none (its mean would read 0).
fn nothing_in_final(e: &Estimate, what: &str) -> Option<String> {
    (e.n == 0).then(|| format!("no {what} in the final window"))
}

// ----- How thresholds are printed -----

/// A fraction as a percentage for the printed tests: `0.05` → `5`, `0.125` → `12.5`.
fn percent(fraction: f64) -> String {
    format!("{}", (1000.0 * fraction).round() / 10.0)
}

/// A range of fractions as printed percentages: `[5 %, 15 %]`.
fn percent_range(r: &RangeInclusive<f64>) -> String {
    format!("[{} %, {} %]", percent(*r.start()), percent(*r.end()))
}

/// A range of numbers as printed: `[10.5, 12.5]`.
fn range(r: &RangeInclusive<f64>) -> String {
    format!("[{}, {}]", r.start(), r.end())
}

/// A share of the runs in words for the printed tests: `half`, else a percentage (`60 %`).
fn share_in_words(fraction: f64) -> String {
    if fraction == 0.5 {
        "half".to_string()
    } else {
        format!("{} %", percent(fraction))
    }
}

/// A number of times in words for the printed tests: `once`, `twice`, else `N times`.
fn times_in_words(n: f64) -> String {
    if n == 1.0 {
        "once".to_string()
    } else if n == 2.0 {
        "twice".to_string()
    } else {
        format!("{n} times")
    }
}

// ----- Steady-state figures shared by the blocks claims -----

/// Steady-state (final window) figures of a blocks experiment.
pub(crate) struct Final {
    pub(crate) steps: Estimate,
    pub(crate) failure: Estimate,
    /// By class, easiest first ([`DifficultyClass::ALL`]).
    pub(crate) class_failure: Vec<Estimate>,
}

impl Final {
    /// The failure fraction of the most difficult class.
    pub(crate) fn most_difficult_failure(&self) -> &Estimate {
        &self.class_failure[DifficultyClass::MostDifficult.index()]
    }
}

pub(crate) fn final_of(exp: &Loaded) -> Final {
    let b = &exp.blocks;
    Final {
        steps: b.steps(Window::Final, None),
        failure: b.failure(Window::Final, None),
        class_failure: DifficultyClass::ALL
            .into_iter()
            .map(|c| b.failure(Window::Final, Some(c)))
            .collect(),
    }
}

// ----- C1 -----

/// C1: the optimal values V*(s0) … V*(s6) of the chain of Figure 5 for γ = 0.8, as the paper
/// gives them (Section 3, Figure 6a): 5000 · 0.8^(6 − k).
pub const C1_V_STAR: [f64; 7] = [1310.72, 1638.4, 2048.0, 2560.0, 3200.0, 4000.0, 5000.0];

/// C1: the largest difference from [`C1_V_STAR`] the exact solver may show.
pub const C1_TOLERANCE: f64 = 1e-9;

fn c1_statement() -> String {
    format!(
        "V*(s0…s{}) = {} for γ = {PAPER_CHAIN_GAMMA} (Fig. 6a). Test: exact solver within {C1_TOLERANCE:e}.",
        C1_V_STAR.len() - 1,
        C1_V_STAR
            .iter()
            .map(f64::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    )
}

fn c1(_: &[&Loaded]) -> Outcome {
    let v = v_star_chain(7, 5000.0, PAPER_CHAIN_GAMMA);
    let max_err = v
        .iter()
        .zip(C1_V_STAR)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    Outcome {
        measured: format!(
            "{} (max error {max_err:.1e})",
            v.iter()
                .map(|x| format!("{x:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        passed: max_err < C1_TOLERANCE,
        insufficient: None,
        config: format!("`solve_bfs` on `Chain::paper()`, γ = {PAPER_CHAIN_GAMMA}"),
        headline: String::new(),
    }
}

// ----- C2 -----

/// C2: the range the 95 % CI of V_I(s'2,5) must lie in: between the optimal values of the two
/// states s'2,5 aliases, V*(s2) = 2048 and V*(s5) = 4000 (Section 3, Figure 6b).
pub const C2_V_I_RANGE: RangeInclusive<f64> = 2048.0..=4000.0;

/// C2: the trajectory step t of the aliased state s'2,5, where V_I has its aberrational maximum
/// (Figure 6b).
pub const C2_ABERRATION_STEP: usize = 2;

fn c2_statement() -> String {
    let (lo, hi) = (C2_V_I_RANGE.start(), C2_V_I_RANGE.end());
    let t = C2_ABERRATION_STEP;
    format!(
        "V_I(s'2,5) between {lo} and {hi}; aberrational maximum at t = {t} (Fig. 6b). Test: the 95 % CI of V_I(s'2,5) inside {} and V_I(t={t}) > V_I(t={}), V_I(t={}).",
        range(&C2_V_I_RANGE),
        t - 1,
        t + 1
    )
}

fn c2(exps: &[&Loaded]) -> Outcome {
    let &[e] = exps else {
        unreachable!("C2 needs one experiment")
    };
    let vi = e.chain.final_values();
    let t = C2_ABERRATION_STEP;
    let ok = vi.len() > t + 1
        && vi[t].low() >= *C2_V_I_RANGE.start()
        && vi[t].high() <= *C2_V_I_RANGE.end()
        && vi[t].mean > vi[t - 1].mean
        && vi[t].mean > vi[t + 1].mean;
    Outcome {
        measured: format!(
            "V_I along t=0..6: {}",
            vi.iter()
                .map(|e| format!("{:.0} ± {:.0}", e.mean, e.ci95))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        passed: ok,
        insufficient: None,
        config: describe_config(&e.manifest.config),
        headline: String::new(),
    }
}

// ----- C3 -----

/// C3: the trajectory step of s'3, the state whose greedy action turns toward s'2,5 when the
/// policy is free (Section 3).
pub const C3_STEP: usize = 3;

/// C3: the least share of runs in which the greedy action at s'3 must turn to a_l at some
/// point. The paper's claim is qualitative (Section 3: the policy "is unstable ... oscillates");
/// docs/reproduction.md says how this threshold was chosen.
pub const C3_MIN_RUNS_TURNING: f64 = 0.5;

/// C3: the least mean number of switches of the greedy action at s'3 per run (see
/// [`C3_MIN_RUNS_TURNING`]).
pub const C3_MIN_SWITCHES: f64 = 2.0;

fn c3_statement() -> String {
    format!(
        "With the policy free, s'{C3_STEP} turns toward s'2,5 and the policy oscillates (§3). Test: in at least {} of the runs the greedy action at s'{C3_STEP} turns to a_l at some point, and it switches at least {} per run on average.",
        share_in_words(C3_MIN_RUNS_TURNING),
        times_in_words(C3_MIN_SWITCHES)
    )
}

fn c3(exps: &[&Loaded]) -> Outcome {
    let &[e] = exps else {
        unreachable!("C3 needs one experiment")
    };
    let (left, switches, ever) = e.chain.policy_instability(C3_STEP);
    Outcome {
        measured: format!(
            "greedy a_l at s'{C3_STEP} at some point in {} of runs, and at the end of {} of all trials; {} switches per run",
            pct(&ever),
            pct(&left),
            est(&switches)
        ),
        passed: ever.mean >= C3_MIN_RUNS_TURNING && switches.mean >= C3_MIN_SWITCHES,
        insufficient: None,
        config: describe_config(&e.manifest.config),
        headline: String::new(),
    }
}

// ----- C4 -----

/// C4: the least mean steps over the first 10 trials (the paper's lion takes about 30 steps at
/// first, Figure 10).
pub const C4_FIRST_STEPS_MIN: f64 = 25.0;

/// C4: the range of the final mean steps per trial (the paper's steady state: just under 12,
/// Figure 11).
pub const C4_FINAL_STEPS: RangeInclusive<f64> = 10.5..=12.5;

/// C4: the range of the final steps over the search optimum (the paper: about 125 % of optimal,
/// Figure 11; docs/reproduction.md on which optimum that is).
pub const C4_RATIO_TO_OPTIMUM: RangeInclusive<f64> = 1.15..=1.35;

/// C4: the final failure rate must be below this (the paper: under 5 % after 1000 trials,
/// Figures 10–11).
pub const C4_FINAL_FAILURE_BELOW: f64 = 0.05;

/// C4: the least mean steps of the random agent (in the paper it stays near 30 steps, Figure 11).
pub const C4_RANDOM_STEPS_MIN: f64 = 27.0;

fn c4_statement() -> String {
    format!(
        "Lion: ≈30 steps at first; steady state just under 12 steps/trial, ≈125 % of optimal; < 5 % failure after 1000 trials; a random agent stays near 30 (Figs. 10, 11). Test: first-10-trial steps ≥ {C4_FIRST_STEPS_MIN}; final steps in {}; final steps / search optimum (`optimal_steps`, the shortest solution of each pile by search) in {}; final failure < {} %; random ≥ {C4_RANDOM_STEPS_MIN} steps. Shown beside it, not tested: final steps / the 2 + 5k count (k = blocks above green; the optimum the paper's 125 % implies, docs/reproduction.md).",
        range(&C4_FINAL_STEPS),
        range(&C4_RATIO_TO_OPTIMUM),
        percent(C4_FINAL_FAILURE_BELOW)
    )
}

fn c4(exps: &[&Loaded]) -> Outcome {
    let &[l, r] = exps else {
        unreachable!("C4 needs two experiments")
    };
    let first = l.blocks.steps(Window::First, None);
    let f = final_of(l);
    let ratio = l.blocks.ratio_to_optimal(Window::Final);
    let count_ratio = l.blocks.ratio_to_count_optimum(Window::Final);
    let random = r.blocks.steps(Window::All, None);
    let ok = first.mean >= C4_FIRST_STEPS_MIN
        && C4_FINAL_STEPS.contains(&f.steps.mean)
        && C4_RATIO_TO_OPTIMUM.contains(&ratio.mean)
        && f.failure.mean < C4_FINAL_FAILURE_BELOW
        && random.mean >= C4_RANDOM_STEPS_MIN;
    Outcome {
        measured: format!(
            "first 10 trials {} steps; final {} steps, {} of the search optimum (×{}; tested), {} of the 2 + 5k count (×{}; shown); final failure {}; random {} steps",
            est_beside(&first, &[C4_FIRST_STEPS_MIN]),
            est_beside(&f.steps, &[*C4_FINAL_STEPS.start(), *C4_FINAL_STEPS.end()]),
            pct_beside(&ratio, &[*C4_RATIO_TO_OPTIMUM.start(), *C4_RATIO_TO_OPTIMUM.end()]),
            est_beside(&ratio, &[*C4_RATIO_TO_OPTIMUM.start(), *C4_RATIO_TO_OPTIMUM.end()]),
            pct(&count_ratio),
            est(&count_ratio),
            pct_beside(&f.failure, &[C4_FINAL_FAILURE_BELOW]),
            est_beside(&random, &[C4_RANDOM_STEPS_MIN])
        ),
        passed: ok,
        insufficient: None,
        config: describe_loaded(l),
        headline: format!(
            "first 10 {:.d1$}, final {} steps, ×{:.d2$} search optimum (×{:.2} 2 + 5k), failure {}, random {:.d3$}",
            first.mean,
            est_beside(&f.steps, &[*C4_FINAL_STEPS.start(), *C4_FINAL_STEPS.end()]),
            ratio.mean,
            count_ratio.mean,
            pct_beside(&f.failure, &[C4_FINAL_FAILURE_BELOW]),
            random.mean,
            d1 = decimals_beside(first.mean, &[C4_FIRST_STEPS_MIN], 1),
            d2 = decimals_beside(ratio.mean, &[*C4_RATIO_TO_OPTIMUM.start(), *C4_RATIO_TO_OPTIMUM.end()], 2),
            d3 = decimals_beside(random.mean, &[C4_RANDOM_STEPS_MIN], 1),
        ),
    }
}

// ----- C5 -----

/// C5: the paper's learning onsets by difficulty class (Figures 12–13), as trial
/// windows: easy "at once" (read as within the first 10-trial window, the resolution of the
/// onset measure), intermediate after 10–20 trials, difficult 50–60, most difficult 70–80.
pub const C5_PAPER_ONSETS: [(u32, u32); 4] = [(0, 10), (10, 20), (50, 60), (70, 80)];

/// C5's timing tolerance: an onset is on time if it lies within this factor of the paper's
/// window `lo–hi`, i.e. in `[lo / F, F · hi]` (docs/reproduction.md, "Claim-by-claim tests").
pub const C5_ONSET_FACTOR: u32 = 2;

/// The drop in a class's 10-trial mean steps, below its first-10-trial mean, that marks its
/// learning onset ([`onset`]; C5).
pub const C5_ONSET_DROP: f64 = 2.0;

/// C5: the range of the final most-difficult failure rate (the paper's most difficult class fails
/// about 10 % at the end, Figure 13).
pub const C5_FINAL_FAILURE: RangeInclusive<f64> = 0.05..=0.15;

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
/// [`C5_ONSET_FACTOR`]), and the final most-difficult failure in [`C5_FINAL_FAILURE`]. All three
/// must hold.
struct C5Test {
    /// Every class has an onset and they do not decrease from easy to most difficult.
    ordered: bool,
    /// Per class: its onset, the paper's window and where the onset falls.
    timing: Vec<(Option<u32>, (u32, u32), Timing)>,
    /// Final most-difficult failure in [`C5_FINAL_FAILURE`].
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
            final_ok: C5_FINAL_FAILURE.contains(&most_difficult_failure),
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

fn c5_statement() -> String {
    let [_, intermediate, difficult, most_difficult] = C5_PAPER_ONSETS;
    format!(
        "Classes learned in order: easy at once, intermediate after {}–{} trials, difficult {}–{}, most difficult {}–{}; most difficult fails ≈10 % at the end (Figs. 12, 13). Test: onsets (first trial where the class's 10-trial mean steps is {C5_ONSET_DROP} below its first-10 mean) in class order; each onset within a factor {C5_ONSET_FACTOR} of the paper's window ({}); and final most-difficult failure in {}.",
        intermediate.0,
        intermediate.1,
        difficult.0,
        difficult.1,
        most_difficult.0,
        most_difficult.1,
        by_class(&C5_PAPER_ONSETS, |&w| c5_accepted(w)),
        percent_range(&C5_FINAL_FAILURE)
    )
}

fn c5(exps: &[&Loaded]) -> Outcome {
    let &[l] = exps else {
        unreachable!("C5 needs one experiment")
    };
    let onsets: Vec<Option<u32>> = DifficultyClass::ALL
        .iter()
        .map(|c| onset(&l.summary, c.name(), C5_ONSET_DROP))
        .collect();
    let f = final_of(l);
    let test = C5Test::of(&onsets, f.most_difficult_failure().mean);
    let yes_no = |b: bool| if b { "yes" } else { "no" };
    Outcome {
        measured: format!(
            "onsets (trial; paper's window, accepted range): {}; in class order: {}; all onsets within {C5_ONSET_FACTOR}× of the paper's: {}; final failure by class: {}; final most-difficult failure in {}: {}",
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
            by_class(
                &f.class_failure.iter().enumerate().collect::<Vec<_>>(),
                |&(class, e)| if class == DifficultyClass::MostDifficult.index() {
                    // The tested one, printed never on the wrong side of the bounds.
                    pct_beside(e, &[*C5_FINAL_FAILURE.start(), *C5_FINAL_FAILURE.end()])
                } else {
                    pct(e)
                }
            ),
            percent_range(&C5_FINAL_FAILURE),
            yes_no(test.final_ok)
        ),
        passed: test.passed(),
        insufficient: nothing_in_final(f.most_difficult_failure(), "most-difficult trials"),
        config: describe_loaded(l),
        headline: format!(
            "onsets {}, most-difficult failure {}",
            onsets
                .iter()
                .map(|o| o.map_or("never".to_string(), |t| t.to_string()))
                .collect::<Vec<_>>()
                .join(" / "),
            pct_beside(
                f.most_difficult_failure(),
                &[*C5_FINAL_FAILURE.start(), *C5_FINAL_FAILURE.end()]
            )
        ),
    }
}

// ----- C6 -----

/// C6: the largest final overestimation fraction of the easy class, which must also be the
/// lowest class (the paper: ≈5 % for easy states after 1000 trials, Figure 14).
pub const C6_EASY_MAX: f64 = 0.10;

/// C6: the range of the final overestimation fraction of the most difficult class (the paper:
/// ≈45 %, Figure 14).
pub const C6_MOST_DIFFICULT: RangeInclusive<f64> = 0.35..=0.55;

fn c6_statement() -> String {
    format!(
        "Overestimation falls first for easy states; after 1000 trials ≈5 % (easy) to ≈45 % (most difficult) (Fig. 14). Test: final easy ≤ {} % and the lowest class; final most difficult in {}.",
        percent(C6_EASY_MAX),
        percent_range(&C6_MOST_DIFFICULT)
    )
}

fn c6(exps: &[&Loaded]) -> Outcome {
    let &[l] = exps else {
        unreachable!("C6 needs one experiment")
    };
    let over: Vec<Estimate> = DifficultyClass::ALL
        .iter()
        .map(|&c| l.blocks.overestimation(Window::Final, c))
        .collect();
    let (easy, most_difficult) = (
        &over[DifficultyClass::Easy.index()],
        &over[DifficultyClass::MostDifficult.index()],
    );
    // What the classes' rates are tested against: easy's bound, most difficult's range.
    let c6_bounds = [
        C6_EASY_MAX,
        *C6_MOST_DIFFICULT.start(),
        *C6_MOST_DIFFICULT.end(),
    ];
    let ok = easy.mean <= C6_EASY_MAX
        && over.iter().all(|e| e.mean >= easy.mean)
        && C6_MOST_DIFFICULT.contains(&most_difficult.mean);
    // A class without value updates in the final window has no overestimation rate (its mean
    // would read 0).
    let no_updates = DifficultyClass::ALL
        .iter()
        .zip(&over)
        .find_map(|(c, e)| nothing_in_final(e, &format!("{} value updates", c.name())));
    Outcome {
        measured: format!(
            "final overestimation: {}",
            by_class(&over, |e| pct_beside(e, &c6_bounds))
        ),
        passed: ok,
        insufficient: no_updates,
        config: describe_loaded(l),
        headline: format!(
            "overestimation {}",
            by_class(&over, |e| {
                let pct_bounds = c6_bounds.map(|b| 100.0 * b);
                let d = decimals_beside(100.0 * e.mean, &pct_bounds, 1);
                format!("{:.d$} %", 100.0 * e.mean)
            })
        ),
    }
}

// ----- C7 -----

/// C7: the range of the outlier experiment's final mean steps above the lion's (the paper's
/// learner with outliers is comparable, slightly slower, Figure 15).
pub const C7_STEPS_ABOVE: RangeInclusive<f64> = 0.0..=3.0;

/// C7: the range of its final failure rate above the lion's, as a fraction (the paper: slightly
/// lower success, Figure 15).
pub const C7_FAILURE_ABOVE: RangeInclusive<f64> = 0.0..=0.10;

fn c7_statement() -> String {
    format!(
        "With 0–20 outlying blocks: comparable, slightly slower, slightly lower success (Fig. 15). Test: final steps between {} and {} above the lion's, final failure between {} and {} points above.",
        C7_STEPS_ABOVE.start(),
        C7_STEPS_ABOVE.end(),
        percent(*C7_FAILURE_ABOVE.start()),
        percent(*C7_FAILURE_ABOVE.end())
    )
}

fn c7(exps: &[&Loaded]) -> Outcome {
    let &[o, l] = exps else {
        unreachable!("C7 needs two experiments")
    };
    let (fo, fl) = (final_of(o), final_of(l));
    let ds = fo.steps.mean - fl.steps.mean;
    let df = fo.failure.mean - fl.failure.mean;
    // The differences as tested, never printed on the wrong side of their ranges' ends.
    let dd = decimals_beside(ds, &[*C7_STEPS_ABOVE.start(), *C7_STEPS_ABOVE.end()], 2);
    let fd = decimals_beside(
        100.0 * df,
        &[
            100.0 * C7_FAILURE_ABOVE.start(),
            100.0 * C7_FAILURE_ABOVE.end(),
        ],
        1,
    );
    Outcome {
        measured: format!(
            "final steps {} vs lion {} (Δ {ds:+.dd$}); failure {} vs {} (Δ {:+.fd$} points); most-difficult failure {}",
            est(&fo.steps), est(&fl.steps), pct(&fo.failure), pct(&fl.failure), 100.0 * df, pct(fo.most_difficult_failure())
        ),
        passed: C7_STEPS_ABOVE.contains(&ds) && C7_FAILURE_ABOVE.contains(&df),
        insufficient: None,
        config: describe_loaded(o),
        headline: format!(
            "Δ steps {ds:+.dd$}, Δ failure {:+.fd$} points",
            100.0 * df
        ),
    }
}

// ----- C8 -----

/// C8: the least amount by which variance subtraction's final failure rate exceeds the lion's,
/// as a fraction (the paper: it performs poorly on the blocks task, Section 4.3).
pub const C8_FAILURE_ABOVE_MIN: f64 = 0.20;

fn c8_statement() -> String {
    format!(
        "Variance subtraction performs poorly on the blocks task (§4.3). Test: its final failure at least {} points above the lion's.",
        percent(C8_FAILURE_ABOVE_MIN)
    )
}

fn c8(exps: &[&Loaded]) -> Outcome {
    let &[v, l] = exps else {
        unreachable!("C8 needs two experiments")
    };
    let (fv, fl) = (final_of(v), final_of(l));
    Outcome {
        measured: format!(
            "final failure {} (lion {}); final steps {} (lion {})",
            pct(&fv.failure),
            pct(&fl.failure),
            est(&fv.steps),
            est(&fl.steps)
        ),
        passed: fv.failure.mean >= fl.failure.mean + C8_FAILURE_ABOVE_MIN,
        insufficient: None,
        config: describe_loaded(v),
        headline: format!("failure {} (lion {})", pct(&fv.failure), pct(&fl.failure)),
    }
}

// ----- C9 -----

/// C9: the least final failure rate of plain Q-learning (the paper argues that it does not learn
/// the blocks task, Sections 1 and 7, without running it).
pub const C9_FAILURE_MIN: f64 = 0.5;

fn c9_statement() -> String {
    format!(
        "Plain Q-learning does not learn the blocks task (§1, §7 argue it; the paper runs no plain Q on this task). Test: final failure ≥ {} %.",
        percent(C9_FAILURE_MIN)
    )
}

fn c9(exps: &[&Loaded]) -> Outcome {
    let &[p] = exps else {
        unreachable!("C9 needs one experiment")
    };
    let f = final_of(p);
    Outcome {
        measured: format!(
            "final failure {}; final steps {}",
            pct_beside(&f.failure, &[C9_FAILURE_MIN]),
            est(&f.steps)
        ),
        passed: f.failure.mean >= C9_FAILURE_MIN,
        insufficient: None,
        config: describe_loaded(p),
        headline: format!("failure {}", pct_beside(&f.failure, &[C9_FAILURE_MIN])),
    }
}

// ----- C10 -----

/// C10: the largest final most-difficult failure rate with n_quit = 40 (the paper: that lets the
/// agent solve even the most difficult instances, note 12).
pub const C10_MOST_DIFFICULT_MAX: f64 = 0.05;

fn c10_statement() -> String {
    format!(
        "n_quit = 40 lets the agent solve even the most difficult instances (note 12). Test: final most-difficult failure ≤ {} %.",
        percent(C10_MOST_DIFFICULT_MAX)
    )
}

fn c10(exps: &[&Loaded]) -> Outcome {
    let &[e] = exps else {
        unreachable!("C10 needs one experiment")
    };
    let f = final_of(e);
    Outcome {
        measured: format!(
            "final most-difficult failure {}; all classes {}",
            pct_beside(f.most_difficult_failure(), &[C10_MOST_DIFFICULT_MAX]),
            pct(&f.failure)
        ),
        passed: f.most_difficult_failure().mean <= C10_MOST_DIFFICULT_MAX,
        insufficient: nothing_in_final(f.most_difficult_failure(), "most-difficult trials"),
        config: describe_loaded(e),
        headline: format!(
            "most-difficult failure {}",
            pct_beside(f.most_difficult_failure(), &[C10_MOST_DIFFICULT_MAX])
        ),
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

    #[test]
    fn c5_states_the_accepted_ranges() {
        let ranges: Vec<String> = C5_PAPER_ONSETS.iter().map(|&w| c5_accepted(w)).collect();
        assert_eq!(ranges, ["≤ 20", "5–40", "25–120", "35–160"]);
    }

    #[test]
    fn the_table_lists_each_claim_once_in_order() {
        let ids: Vec<&str> = CLAIMS.iter().map(|c| c.id).collect();
        let expected: Vec<String> = (1..=10).map(|k| format!("C{k}")).collect();
        assert_eq!(ids, expected);
        // C1–C3 rest on the chain and its exact solution, at the folder's own seed only.
        let pooled: Vec<&str> = CLAIMS.iter().filter(|c| c.pooled).map(|c| c.id).collect();
        assert_eq!(pooled, ["C4", "C5", "C6", "C7", "C8", "C9", "C10"]);
        // Every experiment a claim needs is a named one.
        let known: Vec<String> = deictic_experiments::config::named_experiments()
            .into_iter()
            .map(|c| c.name)
            .collect();
        for c in CLAIMS {
            for name in c.needs {
                assert!(known.iter().any(|k| k == name), "{}: {name}", c.id);
            }
        }
    }

    #[test]
    fn printed_tests_state_the_thresholds_applied() {
        assert_eq!(percent(0.05), "5");
        assert_eq!(percent(0.125), "12.5");
        assert_eq!(percent_range(&C5_FINAL_FAILURE), "[5 %, 15 %]");
        assert_eq!(share_in_words(0.5), "half");
        assert_eq!(share_in_words(0.6), "60 %");
        assert_eq!(times_in_words(2.0), "twice");
        assert_eq!(times_in_words(3.0), "3 times");
        let statement = |id| (claim(id).unwrap().statement)();
        assert!(statement("C1").starts_with(
            "V*(s0…s6) = 1310.72, 1638.4, 2048, 2560, 3200, 4000, 5000 for γ = 0.8 (Fig. 6a)"
        ));
        assert!(statement("C1").ends_with("within 1e-9."));
        assert!(statement("C2").contains("inside [2048, 4000] and V_I(t=2) > V_I(t=1), V_I(t=3)."));
        assert!(statement("C3").contains("in at least half of the runs"));
        assert!(statement("C3").contains("at least twice per run"));
        let c4 = statement("C4");
        for part in [
            "steps ≥ 25;",
            "final steps in [10.5, 12.5];",
            "in [1.15, 1.35];",
            "final failure < 5 %;",
            "random ≥ 27 steps.",
        ] {
            assert!(c4.contains(part), "{part}: {c4}");
        }
        let c5 = statement("C5");
        assert!(
            c5.contains("intermediate after 10–20 trials, difficult 50–60, most difficult 70–80;")
        );
        assert!(
            c5.contains("is 2 below") && c5.contains("within a factor 2 "),
            "{c5}"
        );
        assert!(
            c5.ends_with("final most-difficult failure in [5 %, 15 %]."),
            "{c5}"
        );
        assert!(statement("C6").ends_with(
            "final easy ≤ 10 % and the lowest class; final most difficult in [35 %, 55 %]."
        ));
        assert!(statement("C7").ends_with(
            "between 0 and 3 above the lion's, final failure between 0 and 10 points above."
        ));
        assert!(statement("C8").ends_with("at least 20 points above the lion's."));
        assert!(statement("C9").ends_with("final failure ≥ 50 %."));
        assert!(statement("C10").ends_with("final most-difficult failure ≤ 5 %."));
    }

    #[test]
    fn a_claim_missing_an_experiment_names_all_it_needs() {
        let row = claim("C7").unwrap().evaluate(&BTreeMap::new());
        assert_eq!(row.verdict, Verdict::Missing);
        assert_eq!(row.measured, "needs `lion-outliers and lion`");
        assert_eq!(row.headline, row.measured);
        assert!(row.config.is_empty());
        // C1 needs no experiment: evaluated on an empty folder.
        let c1 = claim("C1").unwrap().evaluate(&BTreeMap::new());
        assert_eq!(c1.verdict, Verdict::Reproduced);
    }
}
