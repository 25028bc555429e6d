//! The identification study (`cargo xtask identify`; docs/reproduction.md, "Identifying the
//! unreported choices"): which unreported choices of the Figure 3 system, the start bindings and
//! the pile generator move the lion's learning, and does an admissible variant reproduce C4/C5?
//!
//! Question and decision rule, fixed before the runs:
//! - *Screen.* Every admissible combination of the Figure 3 choices goes through the exact
//!   consistency analysis (internal states, consistent share, world states without a consistent
//!   representation by class, mean optimum of the start piles by class).
//! - *Learning.* The calibrated lion (the `lion` experiment) with every single-choice variant,
//!   the generator alternative, the aspect ablations (diagnostics, never candidates) and the most
//!   promising combinations (the admissible single choices that lowered the pooled failure,
//!   combined; and the three admissible screen configurations with the fewest unrepresentable
//!   world states), at master seeds 1991, 777 and 4242: failure over trials 900–999, steps,
//!   onsets by class, and C4's failure test and C5's timing test. Two start diagnostics (one
//!   marker each), added after the first complete run, are reported and are never candidates.
//! - *Re-calibration.* α × α' × γ around the calibrated values for the best admissible variant
//!   (lowest pooled failure), at seed 1991.
//! - *Oracle bound.* The lion with exact-label suppression, with the oracle view, and with both
//!   (docs/model.md §9.16), on the baseline and on the best admissible variant, at the three
//!   seeds: if even the oracles learn much more slowly than the paper, the gap lies in the world
//!   or the representation, not in how the lion detects inconsistency.
//! - *Baseline.* The reconstruction's choices before this study, with both markers starting on
//!   the table ([`baseline`]); fixed here, so the study gives the same tables whatever the
//!   library default is (the study's outcome changed it, docs/model.md §2.3).
//! - *Full-state comparison.* Plain Q-learning on the true world state (no aliasing, no
//!   perceptual actions) with the lion's α, γ and p, on the same piles: how fast a tabular learner
//!   with a perfect but ungeneralised representation learns from the same experience.
//! - *Rule.* A variant becomes the default only if it contradicts no statement of the paper or
//!   the 1997 tables and, at two fresh seeds (31337, 271828), its failure is below the baseline's
//!   with the 95 % interval of the difference excluding 0, at both seeds. Otherwise it is a
//!   sensitivity result. The rule never looks at the paper's numbers.
//!
//! Writes `identify.md`, `identify-screen.csv` and `identify-learning.csv` to `--out` (default
//! `results/identify`; `results-quick/identify` with `--quick`). `--quick` is a smoke test whose
//! numbers mean nothing, and it differs in kind, not only in size: it screens only the
//! single-choice variants (so no screen-based combinations), runs 8 runs × 300 trials at one seed,
//! re-calibrates on one grid cell and decides at one fresh seed.

use deictic_blocks::PileGenerator;
use deictic_blocks::{DifficultyClass, Object};
use deictic_experiments::config::{named, ExperimentConfig, LearnerConfig, TaskConfig};
use deictic_experiments::consistency::{blocks_analysis, choices_changed, screen, BlocksScreen};
use deictic_experiments::output::write_atomic;
use deictic_experiments::records::{summarize, Estimate, TrialRecord, CLASS_NAMES};
use deictic_experiments::runner::{run_blocks, thread_pool, BlocksEnv, BlocksRun};
use deictic_learners::{
    Learner, LionParams, OracleMode, PlainQParams, QLearner, TrialMode, TrialReport,
};
use deictic_perception::{
    Ablation, ColorChoice, Environment, Feedback, Figure3Config, HeightAspect, InternalAction,
    InternalState, RelationalRule, ScanOrder, StackReference, StartBindings, TableAspects,
};
use deictic_report::analysis::{
    final_window, first_window, onset, per_run_means, ratio_to_optimal,
};
use deictic_report::claims::{c5_onsets_on_time, C5_ONSET_DROP};
use rayon::prelude::*;
use std::fmt::Write;
use std::path::PathBuf;
use std::sync::atomic::AtomicU64;
use std::time::Instant;

/// The master seeds every learning row is run at.
const SEEDS: [u64; 3] = [1991, 777, 4242];
/// The fresh seeds of the decision rule (never used before the decision).
const FRESH: [u64; 2] = [31337, 271828];

/// One configuration of the study.
#[derive(Clone)]
struct Variant {
    label: String,
    stage: &'static str,
    perception: Figure3Config,
    generator: PileGenerator,
    /// Whether it contradicts no statement of the paper or the 1997 tables.
    admissible: bool,
}

fn variant(label: &str, stage: &'static str, perception: Figure3Config, ok: bool) -> Variant {
    Variant {
        label: label.to_string(),
        stage,
        perception,
        generator: PileGenerator::ClassUniform { n_blocks: 4 },
        admissible: ok,
    }
}

/// The reconstruction's choices before this study (both markers start on the table): the
/// baseline every variant changes one field of, fixed here so that the study reproduces whatever
/// the library default is.
fn baseline() -> Figure3Config {
    Figure3Config {
        start: StartBindings::Table,
        ..Figure3Config::default()
    }
}

/// The baseline and every single-choice variant, each with its admissibility.
fn single_choices() -> Vec<Variant> {
    let d = baseline();
    let mut v = vec![variant(
        "baseline (markers start on the table)",
        "default",
        d,
        true,
    )];
    let mut add = |label: &str, c: Figure3Config, ok: bool| v.push(variant(label, "single", c, ok));
    for (label, scan_order) in [
        (
            "scan left-to-right, bottom-up",
            ScanOrder::LeftToRightBottomUp,
        ),
        (
            "scan right-to-left, top-down",
            ScanOrder::RightToLeftTopDown,
        ),
        (
            "scan right-to-left, bottom-up",
            ScanOrder::RightToLeftBottomUp,
        ),
    ] {
        add(label, Figure3Config { scan_order, ..d }, true);
    }
    for (label, color_choice) in [
        ("to-color: clear blocks first", ColorChoice::ClearFirst),
        ("to-color: nearest to the marker", ColorChoice::Nearest),
    ] {
        add(label, Figure3Config { color_choice, ..d }, true);
    }
    let findable = Figure3Config {
        held_block_findable: true,
        ..d
    };
    add("to-color finds the held block", findable, true);
    let att = Figure3Config {
        attention_stack: StackReference::ActionMarkerStack,
        ..d
    };
    add(
        "attention top/bottom on the action marker's stack",
        att,
        true,
    );
    let held = Figure3Config {
        held_in_scene: false,
        ..d
    };
    add("peripheral colors leave the held block out", held, true);
    // §2.3 says "the number of blocks stacked above the marked object": the 1997 table's
    // "stack-height" readings contradict it, so they are sensitivity results only.
    for (label, height) in [
        (
            "height: blocks below (1997 stack-height)",
            HeightAspect::BlocksBelow,
        ),
        (
            "height: stack size (1997 stack-height)",
            HeightAspect::StackSize,
        ),
    ] {
        add(label, Figure3Config { height, ..d }, false);
    }
    for (label, table_aspects) in [
        ("table reports the stacks on it", TableAspects::StacksOnIt),
        ("table reports the blocks on it", TableAspects::BlocksOnIt),
    ] {
        add(label, Figure3Config { table_aspects, ..d }, true);
    }
    let rel = Figure3Config {
        relational: RelationalRule::SameObject,
        ..d
    };
    add("relational: same object aligned", rel, true);
    let start = Figure3Config {
        start: StartBindings::LeftmostTop,
        ..d
    };
    add("markers start on the leftmost top block", start, true);
    // Diagnostics, added after the study's first complete run to find which marker's start
    // matters: reported, never candidates for the default.
    for (label, start) in [
        (
            "diagnostic: only the attention marker starts on the leftmost top block",
            StartBindings::AttentionLeftmostTop,
        ),
        (
            "diagnostic: only the action marker starts on the leftmost top block",
            StartBindings::ActionLeftmostTop,
        ),
    ] {
        v.push(variant(
            label,
            "diagnostic",
            Figure3Config { start, ..d },
            true,
        ));
    }
    v
}

/// The pile generator alternative and the aspect ablations (diagnostics).
fn other_variants() -> Vec<Variant> {
    let d = baseline();
    let mut v = vec![Variant {
        generator: PileGenerator::Unbiased { n_blocks: 4 },
        ..variant("generator: unbiased piles", "generator", d, true)
    }];
    for (label, ablate) in [
        ("ablation: no peripheral bits", Ablation::Peripheral),
        (
            "ablation: no action-marker local bits",
            Ablation::ActionLocal,
        ),
        (
            "ablation: no attention-marker local bits",
            Ablation::AttentionLocal,
        ),
        ("ablation: no relational bits", Ablation::Relational),
    ] {
        v.push(variant(
            label,
            "ablation",
            Figure3Config { ablate, ..d },
            false,
        ));
    }
    v
}

/// Every admissible combination of the Figure 3 choices (height as §2.3 says, no ablation).
fn admissible_product() -> Vec<Figure3Config> {
    let mut out = Vec::new();
    for scan_order in ScanOrder::ALL {
        for color_choice in [
            ColorChoice::First,
            ColorChoice::ClearFirst,
            ColorChoice::Nearest,
        ] {
            for held_block_findable in [false, true] {
                for attention_stack in [StackReference::OwnStack, StackReference::ActionMarkerStack]
                {
                    for held_in_scene in [true, false] {
                        for table_aspects in [
                            TableAspects::Blank,
                            TableAspects::StacksOnIt,
                            TableAspects::BlocksOnIt,
                        ] {
                            for relational in
                                [RelationalRule::PlacedOnly, RelationalRule::SameObject]
                            {
                                for start in StartBindings::ALL {
                                    out.push(Figure3Config {
                                        scan_order,
                                        color_choice,
                                        held_block_findable,
                                        attention_stack,
                                        held_in_scene,
                                        table_aspects,
                                        relational,
                                        start,
                                        ..baseline()
                                    });
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    out
}

/// What one learning run set gave.
#[derive(Clone)]
struct Learned {
    failure: Vec<f64>,
    steps: Vec<f64>,
    md_failure: Vec<f64>,
    ratio: Estimate,
    first_steps: Estimate,
    onsets: [Option<u32>; 4],
    optimum: f64,
}

fn learn(
    base: &ExperimentConfig,
    v: &Variant,
    params: LionParams,
    seed: u64,
    threads: usize,
) -> Learned {
    let mut c = base.clone();
    c.seed = seed;
    c.learner = LearnerConfig::Lion(params);
    c.task = TaskConfig::Blocks {
        generator: v.generator,
        goal: Default::default(),
        perception: v.perception,
        goal_reward: 5000.0,
        noise: Default::default(),
        teacher: Default::default(),
    };
    let c = c.check().expect("study configs are valid");
    let recs = run_blocks(&c, 0..c.runs, threads, &AtomicU64::new(0)).expect("a blocks task");
    measure(&recs, c.trials)
}

/// The study's measures of a run set's records.
fn measure(recs: &[TrialRecord], trials: u32) -> Learned {
    let w = final_window(trials);
    let rows = summarize(recs, trials);
    let failure = |r: &TrialRecord| (!r.solved) as u8 as f64;
    Learned {
        failure: per_run_means(recs, w.clone(), None, failure),
        steps: per_run_means(recs, w.clone(), None, |r| r.steps as f64),
        md_failure: per_run_means(
            recs,
            w.clone(),
            Some(DifficultyClass::MostDifficult),
            failure,
        ),
        ratio: ratio_to_optimal(recs, w.clone()),
        first_steps: Estimate::of(per_run_means(recs, first_window(trials), None, |r| {
            r.steps as f64
        })),
        onsets: std::array::from_fn(|k| onset(&rows, CLASS_NAMES[k], C5_ONSET_DROP)),
        optimum: recs.iter().map(|r| r.optimal_steps as f64).sum::<f64>() / recs.len() as f64,
    }
}

/// The blocks task seen through its true state: the internal state is a number for (pile, hand,
/// action-marker position), so no two world states look alike, and only the 8 overt actions
/// exist. A comparison, not a bound: a tabular learner here has a perfect representation but no
/// generalisation across piles. Not the runner's `full-state-q` view
/// (`deictic_experiments::full_state`, 14 actions, both markers in the state): this study's
/// comparison, fixed before its runs, has no perceptual actions and keys on the action marker
/// only, so its tables stay those of docs/reproduction.md.
struct FullState<'a> {
    env: &'a mut BlocksEnv,
    ids: &'a std::cell::RefCell<std::collections::HashMap<u64, u32>>,
}

/// A key for (pile, hand, action-marker position) of a scene of at most 8 blocks: each stack's
/// colors bottom to top (2 bits each, 0 between stacks), the held block's color, the marker.
fn state_key(env: &BlocksEnv) -> u64 {
    let scene = env.state();
    assert!(
        scene.n_blocks() <= 8,
        "the full-state key holds at most 8 blocks"
    );
    let code = |b| 1 + scene.color(b) as u64;
    let mut key = 0u64;
    for stack in scene.stacks() {
        for &b in stack {
            key = key << 2 | code(b);
        }
        key <<= 2;
    }
    key = key << 2 | scene.held().map_or(0, code);
    let marker = match env.config().action {
        Object::Table => 0xff,
        Object::Block(b) => match scene.position(b) {
            Some((stack, height)) => (stack as u64) << 4 | height as u64,
            None => 0xfe,
        },
    };
    key << 8 | marker
}

impl Environment for FullState<'_> {
    type Snapshot = ();

    fn n_overt(&self) -> usize {
        8
    }

    fn n_perceptual(&self) -> usize {
        0
    }

    fn observe(&self) -> InternalState {
        let key = state_key(self.env);
        let mut ids = self.ids.borrow_mut();
        let next = ids.len() as u32;
        InternalState(*ids.entry(key).or_insert(next))
    }

    fn act<R: rand::Rng + ?Sized>(&mut self, action: InternalAction, rng: &mut R) -> Feedback {
        self.env.act(action, rng)
    }

    fn snapshot(&self) {}

    fn restore(&mut self, _: &()) {}
}

/// Plain 1-step Q-learning on the true state ([`FullState`]) with the lion's α, γ and p, on the
/// piles of `base` (with `perception`) at master seed `seed`.
fn learn_full_state(
    base: &ExperimentConfig,
    perception: Figure3Config,
    seed: u64,
    threads: usize,
) -> Learned {
    let mut c = base.clone();
    c.seed = seed;
    c.task = TaskConfig::Blocks {
        generator: PileGenerator::ClassUniform { n_blocks: 4 },
        goal: Default::default(),
        perception,
        goal_reward: 5000.0,
        noise: Default::default(),
        teacher: Default::default(),
    };
    let c = c.check().expect("study configs are valid");
    let LearnerConfig::Lion(lion) = base.learner else {
        unreachable!("the lion experiment runs the lion")
    };
    let params = PlainQParams {
        alpha: lion.alpha,
        gamma: lion.gamma,
        p: lion.p,
        ..PlainQParams::default()
    };
    let pool = thread_pool(threads).expect("a thread pool");
    let per_run: Vec<Vec<TrialRecord>> = pool.install(|| {
        (0..c.runs)
            .into_par_iter()
            .map(|run| {
                let mut start = BlocksRun::new(&c, run)
                    .expect("a blocks task")
                    .with_learner(QLearner::new(params, 8, 0).expect("valid parameters"));
                let ids = std::cell::RefCell::new(std::collections::HashMap::new());
                let mut report = TrialReport::default();
                (0..c.trials)
                    .map(|trial| {
                        let (class, optimal_steps) = start.next_trial();
                        let mut full = FullState {
                            env: &mut start.env,
                            ids: &ids,
                        };
                        start.learner.run_trial(
                            &mut full,
                            start.limits,
                            &mut start.rng,
                            &mut report,
                            TrialMode::Learn,
                        );
                        // No perceptual actions (the 8 overt ones only), so the report's
                        // count is 0; no lions and no labels, so no update counts.
                        TrialRecord::of_trial(run, trial, class, optimal_steps, &report)
                    })
                    .collect()
            })
            .collect()
    });
    let recs: Vec<TrialRecord> = per_run.into_iter().flatten().collect();
    measure(&recs, c.trials)
}

fn pct(e: &Estimate) -> String {
    format!("{:.1} % ± {:.1}", 100.0 * e.mean, 100.0 * e.ci95)
}

fn onsets_text(o: &[Option<u32>; 4]) -> String {
    o.iter()
        .map(|x| x.map_or("never".to_string(), |t| t.to_string()))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// Pools several seeds' per-run values into one estimate.
fn pooled(values: &[&Vec<f64>]) -> Estimate {
    Estimate::of(values.iter().flat_map(|v| v.iter().copied()))
}

/// Whether `a`'s failure is below `b`'s with the 95 % interval of the difference excluding 0.
fn clearly_lower(a: &Estimate, b: &Estimate) -> bool {
    let half = (a.ci95.powi(2) + b.ci95.powi(2)).sqrt();
    b.mean - a.mean > half
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let get = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let quick = args.iter().any(|a| a == "--quick");
    // The smoke test has a folder of its own, as `cargo xtask … --quick` does.
    let default_out = if quick {
        "results-quick/identify"
    } else {
        "results/identify"
    };
    let out = PathBuf::from(get("--out").unwrap_or_else(|| default_out.into()));
    let threads = match get("--threads") {
        Some(t) => t.parse()?,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    std::fs::create_dir_all(&out)?;
    let started = Instant::now();
    let mut base = named("lion").expect("lion is a named experiment");
    let seeds: &[u64] = if quick { &SEEDS[..1] } else { &SEEDS };
    if quick {
        base.runs = 8;
        base.trials = 300;
    }
    let calibrated = match base.learner {
        LearnerConfig::Lion(p) => p,
        _ => unreachable!("the lion experiment runs the lion"),
    };

    // Stage 1: the screen.
    let singles = single_choices();
    let mut screened: Vec<(String, bool, Figure3Config)> = singles
        .iter()
        .chain(other_variants().iter().filter(|v| v.stage == "ablation"))
        .map(|v| (v.label.clone(), v.admissible, v.perception))
        .collect();
    if !quick {
        for c in admissible_product() {
            screened.push((format!("combination {}", short(&c)), true, c));
        }
    }
    let pool = thread_pool(threads)?;
    let screens: Vec<BlocksScreen> = pool.install(|| {
        screened
            .par_iter()
            .map(|(_, _, c)| {
                let (mdp, a) = blocks_analysis(4, *c, deictic_blocks::Goal::HoldGreen);
                screen(&mdp, &a)
            })
            .collect()
    });
    let screen_secs = started.elapsed().as_secs_f64();
    eprintln!(
        "screened {} configurations in {screen_secs:.1} s",
        screened.len()
    );
    let mut csv = format!("label,admissible,{}\n", BlocksScreen::CSV_HEADER);
    for ((label, ok, _), s) in screened.iter().zip(&screens) {
        let _ = writeln!(csv, "\"{label}\",{ok},{}", s.csv_row());
    }
    write_atomic(&out.join("identify-screen.csv"), csv.as_bytes())?;

    // Stage 2: learning.
    let mut variants: Vec<Variant> = singles.clone();
    variants.extend(other_variants());
    let mut results: Vec<(Variant, Vec<Learned>)> = Vec::new();
    let run_set = |v: &Variant, p: LionParams, seeds: &[u64]| -> Vec<Learned> {
        seeds
            .iter()
            .map(|&s| {
                eprintln!("  {} (seed {s})", v.label);
                learn(&base, v, p, s, threads)
            })
            .collect()
    };
    for v in &variants {
        results.push((v.clone(), run_set(v, calibrated, seeds)));
    }
    let pooled_failure =
        |ls: &[Learned]| pooled(&ls.iter().map(|l| &l.failure).collect::<Vec<_>>());
    let default_failure = pooled_failure(&results[0].1);
    // Combination A: the admissible single choices (Figure 3 only) that lowered the pooled
    // failure, the best one per field.
    let mut combined = baseline();
    let mut improving: Vec<(f64, &Variant)> = results
        .iter()
        .filter(|(v, _)| {
            v.stage == "single" && v.admissible && v.generator == variants[0].generator
        })
        .map(|(v, ls)| (pooled_failure(ls).mean, v))
        .filter(|(f, _)| *f < default_failure.mean)
        .collect();
    improving.sort_by(|a, b| b.0.total_cmp(&a.0));
    // Worst first, so the best improvement of each field is applied last and wins.
    for (_, v) in &improving {
        combined = merge(combined, v.perception);
    }
    let mut combos = Vec::new();
    if improving.len() >= 2 {
        combos.push(variant(
            &format!("improving singles combined: {}", short(&combined)),
            "combination",
            combined,
            true,
        ));
    }
    // Combination B: the three admissible screen configurations with the fewest unrepresentable
    // world states (then the largest consistent share).
    if !quick {
        let mut ranked: Vec<(usize, &BlocksScreen, Figure3Config)> = screens
            .iter()
            .zip(&screened)
            .filter(|(_, (_, ok, _))| *ok)
            .map(|(s, (_, _, c))| (s.unrepresentable(), s, *c))
            .collect();
        ranked.sort_by(|a, b| {
            a.0.cmp(&b.0)
                .then(b.1.consistent_share().total_cmp(&a.1.consistent_share()))
        });
        // Configurations with the same screen numbers (e.g. differing only in the relational
        // rule, which cannot change what the agent tells apart) count once.
        let mut seen = std::collections::HashSet::new();
        let distinct = ranked
            .iter()
            .filter(|r| r.2 != baseline() && seen.insert(r.1.csv_row()));
        for (n, _, c) in distinct.take(3) {
            combos.push(variant(
                &format!("screen: {n} unrepresentable, {}", short(c)),
                "combination",
                *c,
                true,
            ));
        }
    }
    for v in &combos {
        results.push((v.clone(), run_set(v, calibrated, seeds)));
    }

    // The best admissible variant by pooled failure (the first of equals in the variants' order:
    // there is no tie-break on steps).
    let best = results
        .iter()
        .skip(1)
        // Candidates only: a generator variant draws an easier mix of piles (its failure is not
        // comparable), and diagnostics and ablations are never candidates.
        .filter(|(v, _)| v.admissible && matches!(v.stage, "single" | "combination"))
        .min_by(|a, b| {
            let (fa, fb) = (pooled_failure(&a.1).mean, pooled_failure(&b.1).mean);
            fa.total_cmp(&fb)
        })
        .map(|(v, _)| v.clone())
        .expect("admissible variants exist");

    // Stage 3: re-calibration of the best variant at seed 1991.
    let mut grid: Vec<(LionParams, Learned)> = Vec::new();
    let alphas: &[f64] = if quick { &[0.1] } else { &[0.05, 0.1, 0.2] };
    let alpha_primes: &[f64] = if quick { &[0.05] } else { &[0.02, 0.05] };
    let gammas: &[f64] = if quick { &[0.95] } else { &[0.9, 0.95] };
    for &alpha in alphas {
        for &alpha_prime in alpha_primes {
            for &gamma in gammas {
                let p = LionParams {
                    alpha,
                    alpha_prime,
                    gamma,
                    ..calibrated
                };
                eprintln!("  re-calibration α={alpha} α'={alpha_prime} γ={gamma}");
                grid.push((p, learn(&base, &best, p, SEEDS[0], threads)));
            }
        }
    }
    let (recal, _) = grid
        .iter()
        .min_by(|a, b| {
            Estimate::of(a.1.failure.clone())
                .mean
                .total_cmp(&Estimate::of(b.1.failure.clone()).mean)
        })
        .cloned()
        .expect("a grid cell");

    // Stage 4: the decision at fresh seeds.
    let fresh: &[u64] = if quick { &FRESH[..1] } else { &FRESH };
    let default_fresh = run_set(&variants[0], calibrated, fresh);
    let best_fresh = run_set(&best, calibrated, fresh);
    let recal_fresh = run_set(&best, recal, fresh);
    let better_at_all = |ls: &[Learned]| {
        ls.iter().zip(&default_fresh).all(|(a, d)| {
            clearly_lower(
                &Estimate::of(a.failure.clone()),
                &Estimate::of(d.failure.clone()),
            )
        })
    };
    let adopt = best.admissible && (better_at_all(&best_fresh) || better_at_all(&recal_fresh));

    // Stage 5: the oracle bound, on the baseline and on the best admissible variant.
    let mut oracles: Vec<(String, Vec<Learned>)> = Vec::new();
    for v in [&variants[0], &best] {
        for mode in [OracleMode::Suppression, OracleMode::View, OracleMode::Both] {
            let p = LionParams {
                oracle: mode,
                ..calibrated
            };
            let label = format!("{} + oracle {}", v.label, mode.name());
            oracles.push((label, run_set(v, p, seeds)));
        }
    }

    // Stage 6: the full-state comparison (no aliasing at all), with the baseline's and the best
    // candidate's dynamics.
    let mut full_state: Vec<(String, Vec<Learned>)> = Vec::new();
    for v in [&variants[0], &best] {
        eprintln!("  full state: {}", v.label);
        let ls = seeds
            .iter()
            .map(|&s| learn_full_state(&base, v.perception, s, threads))
            .collect();
        full_state.push((format!("true state, Q-learning ({})", v.label), ls));
    }

    // Write the tables.
    let total = started.elapsed().as_secs_f64();
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Identification study{}\n\n{} runs × {} trials per row, seeds {:?}; {} threads; \
         screen {:.1} s, whole study {:.0} s.\n",
        if quick {
            " (quick: numbers mean nothing)"
        } else {
            ""
        },
        base.runs,
        base.trials,
        seeds,
        threads,
        screen_secs,
        total
    );
    let _ = writeln!(
        md,
        "## Screen (exact analysis, 4 blocks)\n\n{} configurations; the single-choice rows, then \
         the admissible combinations with the fewest unrepresentable world states \
         (all rows in identify-screen.csv).\n",
        screened.len()
    );
    md.push_str("| configuration | admissible | internal states | consistent | world states without a consistent view (easy / int. / diff. / most) | mean optimum (easy / int. / diff. / most; all) |\n|---|---|---|---|---|---|\n");
    let mut order: Vec<usize> = (0..screened.len()).collect();
    let n_single = singles.len() + 4;
    order[n_single..].sort_by_key(|&i| (screens[i].unrepresentable(), screens[i].internal_states));
    for &i in order.iter().take(n_single + 20) {
        let (label, ok, _) = &screened[i];
        let s = &screens[i];
        let u = s.unrepresentable_by_class;
        let o = s.start_optimum_by_class;
        let _ = writeln!(
            md,
            "| {label} | {} | {} | {} ({:.1} %) | {} ({} / {} / {} / {}) | {:.2} / {:.2} / {:.2} / {:.2}; {:.2} |",
            if *ok { "yes" } else { "no" },
            s.internal_states,
            s.consistent_states,
            100.0 * s.consistent_share(),
            s.unrepresentable(),
            u[0], u[1], u[2], u[3],
            o[0], o[1], o[2], o[3], s.start_optimum
        );
    }
    let best_screen = order[n_single..].first().map(|&i| &screens[i]);
    if let Some(b) = best_screen {
        let _ = writeln!(
            md,
            "\nFewest unrepresentable world states among the {} admissible combinations: {}.\n",
            screened.len() - n_single,
            b.unrepresentable()
        );
    }

    let window = final_window(base.trials);
    let _ = write!(
        md,
        "\n## Learning (the calibrated lion; failure over trials {}–{}, mean ± 95 % CI over runs)\n\n",
        window.start,
        window.end - 1
    );
    md.push_str("| variant | admissible | seed | failure | steps | steps / search optimum | most-difficult failure | onsets easy / int. / diff. / most | C4 failure < 5 % | C5 onsets on time |\n|---|---|---|---|---|---|---|---|---|---|\n");
    let mut lcsv = String::from("variant,stage,admissible,seed,runs,trials,failure,failure_ci95,steps,steps_ci95,ratio,ratio_ci95,most_difficult_failure,most_difficult_failure_ci95,first10_steps,onset_easy,onset_intermediate,onset_difficult,onset_most_difficult,mean_optimum\n");
    let mut row = |md: &mut String,
                   label: &str,
                   stage: &str,
                   ok: bool,
                   seed: String,
                   l: &Learned| {
        let (f, s, m) = (
            Estimate::of(l.failure.clone()),
            Estimate::of(l.steps.clone()),
            Estimate::of(l.md_failure.clone()),
        );
        let _ =
            writeln!(
            md,
            "| {label} | {} | {seed} | {} | {:.2} ± {:.2} | {:.2} ± {:.2} | {} | {} | {} | {} |",
            if ok { "yes" } else { "no" },
            pct(&f),
            s.mean,
            s.ci95,
            l.ratio.mean,
            l.ratio.ci95,
            pct(&m),
            onsets_text(&l.onsets),
            if f.mean < 0.05 { "pass" } else { "fail" },
            if c5_onsets_on_time(&l.onsets) { "pass" } else { "fail" }
        );
        let on = |k: usize| l.onsets[k].map_or(String::new(), |t| t.to_string());
        let _ = writeln!(
            lcsv,
            "\"{label}\",{stage},{ok},{seed},{},{},{:.6},{:.6},{:.4},{:.4},{:.4},{:.4},{:.6},{:.6},{:.4},{},{},{},{},{:.4}",
            base.runs, base.trials, f.mean, f.ci95, s.mean, s.ci95, l.ratio.mean, l.ratio.ci95,
            m.mean, m.ci95, l.first_steps.mean, on(0), on(1), on(2), on(3), l.optimum
        );
    };
    for (v, ls) in &results {
        for (l, seed) in ls.iter().zip(seeds) {
            row(
                &mut md,
                &v.label,
                v.stage,
                v.admissible,
                seed.to_string(),
                l,
            );
        }
    }
    md.push_str("\n### Pooled over the seeds\n\n| variant | admissible | failure (pooled) | per seed | steps (pooled) | most-difficult failure (pooled) |\n|---|---|---|---|---|---|\n");
    for (v, ls) in &results {
        let f = pooled_failure(ls);
        let s = pooled(&ls.iter().map(|l| &l.steps).collect::<Vec<_>>());
        let m = pooled(&ls.iter().map(|l| &l.md_failure).collect::<Vec<_>>());
        let per: Vec<String> = ls
            .iter()
            .map(|l| format!("{:.1}", 100.0 * Estimate::of(l.failure.clone()).mean))
            .collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.2} ± {:.2} | {} |",
            v.label,
            if v.admissible { "yes" } else { "no" },
            pct(&f),
            per.join(" / "),
            s.mean,
            s.ci95,
            pct(&m)
        );
    }
    md.push_str("\n## Oracle bound (exact consistency labels; diagnostics that read the world)\n\n| variant | admissible | seed | failure | steps | steps / search optimum | most-difficult failure | onsets easy / int. / diff. / most | C4 failure < 5 % | C5 onsets on time |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (label, ls) in &oracles {
        for (l, seed) in ls.iter().zip(seeds) {
            row(&mut md, label, "oracle", false, seed.to_string(), l);
        }
    }
    md.push_str("\n## Full-state comparison (plain Q-learning on the true state, the lion's α, γ and p; no aliasing, no generalisation)\n\n| variant | admissible | seed | failure | steps | steps / search optimum | most-difficult failure | onsets easy / int. / diff. / most | C4 failure < 5 % | C5 onsets on time |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (label, ls) in &full_state {
        for (l, seed) in ls.iter().zip(seeds) {
            row(&mut md, label, "full-state", false, seed.to_string(), l);
        }
    }
    let _ = writeln!(
        md,
        "\n## Re-calibration of the best admissible variant ({}), seed {}\n\n| α | α' | γ | failure | steps |\n|---|---|---|---|---|",
        best.label, SEEDS[0]
    );
    for (p, l) in &grid {
        let s = Estimate::of(l.steps.clone());
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.2} ± {:.2} |",
            p.alpha,
            p.alpha_prime,
            p.gamma,
            pct(&Estimate::of(l.failure.clone())),
            s.mean,
            s.ci95
        );
    }
    let _ = writeln!(md, "\n## Decision at fresh seeds {fresh:?}\n");
    md.push_str("| variant | admissible | seed | failure | steps | steps / search optimum | most-difficult failure | onsets easy / int. / diff. / most | C4 failure < 5 % | C5 onsets on time |\n|---|---|---|---|---|---|---|---|---|---|\n");
    let recal_label = format!(
        "{} (re-calibrated α={} α'={} γ={})",
        best.label, recal.alpha, recal.alpha_prime, recal.gamma
    );
    for (label, ls) in [
        (variants[0].label.clone(), &default_fresh),
        (best.label.clone(), &best_fresh),
        (recal_label, &recal_fresh),
    ] {
        for (l, seed) in ls.iter().zip(fresh) {
            row(&mut md, &label, "fresh", true, seed.to_string(), l);
        }
    }
    // "both" at the study's two fresh seeds; the quick smoke test has one.
    let at_fresh = if fresh.len() == 2 {
        "at both fresh seeds".to_string()
    } else {
        format!(
            "at the fresh seed{} {fresh:?}",
            if fresh.len() == 1 { "" } else { "s" }
        )
    };
    let _ = writeln!(
        md,
        "\n**Rule outcome:** {}.",
        if adopt {
            format!("`{}` learns clearly better {at_fresh} and contradicts no text: it qualifies as the new default", best.label)
        } else {
            format!("no variant qualifies: the best admissible variant (`{}`) does not learn clearly better than the baseline {at_fresh}; every variant is a sensitivity result", best.label)
        }
    );
    write_atomic(&out.join("identify.md"), md.as_bytes())?;
    write_atomic(&out.join("identify-learning.csv"), lcsv.as_bytes())?;
    eprintln!(
        "wrote {} (whole study {total:.0} s)",
        out.join("identify.md").display()
    );
    Ok(())
}

/// `a` with every field in which `b` differs from the baseline taken from `b`.
fn merge(a: Figure3Config, b: Figure3Config) -> Figure3Config {
    let d = baseline();
    Figure3Config {
        scan_order: if b.scan_order != d.scan_order {
            b.scan_order
        } else {
            a.scan_order
        },
        held_block_findable: a.held_block_findable || b.held_block_findable,
        attention_stack: if b.attention_stack != d.attention_stack {
            b.attention_stack
        } else {
            a.attention_stack
        },
        color_choice: if b.color_choice != d.color_choice {
            b.color_choice
        } else {
            a.color_choice
        },
        held_in_scene: a.held_in_scene && b.held_in_scene,
        height: if b.height != d.height {
            b.height
        } else {
            a.height
        },
        table_aspects: if b.table_aspects != d.table_aspects {
            b.table_aspects
        } else {
            a.table_aspects
        },
        relational: if b.relational != d.relational {
            b.relational
        } else {
            a.relational
        },
        start: if b.start != d.start { b.start } else { a.start },
        ablate: if b.ablate != d.ablate {
            b.ablate
        } else {
            a.ablate
        },
    }
}

/// The choices of a configuration that differ from the baseline, compactly.
fn short(c: &Figure3Config) -> String {
    let changed = choices_changed(c, &baseline());
    if changed.is_empty() {
        "baseline".to_string()
    } else {
        changed.join(", ").replace('"', "")
    }
}
