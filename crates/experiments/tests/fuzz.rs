//! Property tests with random inputs: the config parser and the pile parsers never panic on any
//! text (random strings, random bytes read as lossy UTF-8, and mutations of valid dumped configs),
//! and any config within the documented ranges runs at a tiny scale without a panic and with no
//! non-finite value in the CSV outputs.
//!
//! The cases are drawn from seeded generators (a fixed seed per property and case number), so a
//! failure names the case and its input and is reproduced by running the test again. proptest is
//! not a dev-dependency of this crate (see docs/reliability.md), so there is no shrinking: the
//! inputs are kept small instead. Properties of the learners themselves are in tests/tests/.

use deictic_blocks::{parse_green_task_pile, parse_pile, PileGenerator};
use deictic_experiments::config::{
    named_experiments, ExperimentConfig, LearnerConfig, TaskConfig, MAX_ABS_INITIAL_VALUE,
    MAX_GOAL_REWARD, MAX_SEED,
};
use deictic_experiments::output::{chain_csv, summary_csv, trials_csv};
use deictic_experiments::records::summarize;
use deictic_experiments::runner::{run_blocks, run_chain};
use deictic_learners::{
    LionParams, NonLionError, NonLionsWhenSuppressed, OracleMode, PlainQParams, RestoreView,
    Spread, Suppression, TieBreak, Truncation, ValueOver, VarianceParams,
};
use deictic_perception::{
    Ablation, ColorChoice, Figure3Config, HeightAspect, RelationalRule, ScanOrder, StackReference,
    StartBindings, TableAspects,
};
use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::AtomicU64;

/// The generator of case `case` of property `property`.
fn case_rng(property: &str, case: u64) -> Pcg64Mcg {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in property.bytes() {
        h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    Pcg64Mcg::seed_from_u64(h ^ case.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// Runs `f`, turning a panic into a test failure that names the case and its input.
fn no_panic<T>(what: &str, case: u64, input: &str, f: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => v,
        Err(_) => panic!("{what} panicked on case {case}, input {input:?}"),
    }
}

/// Characters that matter to TOML and to pile notation, beside arbitrary ones.
const SIGNIFICANT: &[char] = &[
    '[', ']', '{', '}', '=', '"', '\'', '.', ',', '#', '\n', '\r', '\t', ' ', '-', '+', '_', ':',
    '0', '1', '9', 'e', 'E', 'r', 'g', 'b', 'h', 'a', 'n', 'd', 'i', 'f', '\\', '\u{0}', '\u{7f}',
    '\u{feff}', 'é', '𝄞',
];

fn random_char<R: Rng>(rng: &mut R) -> char {
    match rng.random_range(0..4) {
        0 => *SIGNIFICANT.choose(rng).unwrap(),
        1 => rng.random_range(' '..='~'),
        2 => rng.random::<char>(),
        _ => char::from_u32(rng.random_range(0..0x80)).unwrap(),
    }
}

fn random_string<R: Rng>(rng: &mut R, max_len: usize) -> String {
    let len = rng.random_range(0..=max_len);
    (0..len).map(|_| random_char(rng)).collect()
}

/// Snippets that make a mutated config reach deeper into the deserializer.
const SNIPPETS: &[&str] = &[
    "\n[learner]\n",
    "\n[task]\n",
    "\n[task.generator]\n",
    "\n[learner.suppression]\n",
    "kind = \"lion\"",
    "kind = \"plain-q\"",
    "kind = \"variance-subtraction\"",
    "kind = \"random\"",
    "kind = \"chain\"",
    "kind = \"outliers\"",
    "kind = \"threshold\"",
    "kind = \"partial\"",
    "\nthreshold = 0.5\n",
    "\nfraction = 0.95\n",
    "\nlength = 7\n",
    "\nmin_outliers = 3\n",
    "\nmax_outliers = 2\n",
    " = ",
    "nan",
    "-inf",
    "1e309",
    "-1",
    "18446744073709551616",
    "\"",
    "[[x]]",
    "{ a = 1 }",
    "\n",
];

fn random_number<R: Rng>(rng: &mut R) -> String {
    match rng.random_range(0..9) {
        0 => rng.random::<i64>().to_string(),
        1 => rng.random_range(-3i64..70_000).to_string(),
        2 => format!(
            "{:e}",
            rng.random::<f64>() * 10f64.powi(rng.random_range(-320..310))
        ),
        3 => format!("{}", rng.random_range(-2.0..2.0)),
        4 => ["nan", "inf", "-inf", "+nan", "-0.0", "0.0", "1.0"]
            .choose(rng)
            .unwrap()
            .to_string(),
        5 => rng.random::<u64>().to_string(),
        6 => "9".repeat(rng.random_range(1..40)),
        7 => format!("0x{:x}", rng.random::<u32>()),
        _ => rng.random_range(0u32..10).to_string(),
    }
}

/// The byte ranges of the numbers in `text` (runs of digits, with a sign, a point and an exponent).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i].is_ascii_digit() {
            let start = if i > 0 && bytes[i - 1] == b'-' {
                i - 1
            } else {
                i
            };
            let mut end = i;
            while end < bytes.len()
                && (bytes[end].is_ascii_digit() || matches!(bytes[end], b'.' | b'e' | b'_'))
            {
                end += 1;
            }
            spans.push((start, end));
            i = end;
        } else {
            i += 1;
        }
    }
    spans
}

/// A char boundary of `text` at or before `i`.
fn boundary(text: &str, mut i: usize) -> usize {
    i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// `text` with one to four random edits: a character replaced, a range deleted, a character or a
/// snippet inserted, a number replaced by a random number, a line repeated.
fn mutate<R: Rng>(rng: &mut R, text: &str) -> String {
    let mut s = text.to_string();
    for _ in 0..rng.random_range(1..=4) {
        let at = boundary(&s, rng.random_range(0..=s.len()));
        match rng.random_range(0..6) {
            0 if at < s.len() => {
                let next = at + s[at..].chars().next().unwrap().len_utf8();
                s.replace_range(at..next, &random_char(rng).to_string());
            }
            1 => {
                let end = boundary(&s, at + rng.random_range(0..12));
                s.replace_range(at..end.max(at), "");
            }
            2 => s.insert(at, random_char(rng)),
            3 => s.insert_str(at, SNIPPETS.choose(rng).unwrap()),
            4 => {
                let spans = number_spans(&s);
                if let Some(&(a, b)) = spans.choose(rng) {
                    s.replace_range(a..b, &random_number(rng));
                }
            }
            _ => {
                let lines: Vec<&str> = s.lines().collect();
                if let Some(line) = lines.choose(rng) {
                    let line = format!("{line}\n");
                    s.insert_str(at, &line);
                }
            }
        }
    }
    s
}

/// What `from_toml` must do with any text: return, never panic; and an accepted config is valid,
/// prints, and reads back the same.
fn from_toml_holds(what: &str, case: u64, text: &str) -> bool {
    let parsed = no_panic(what, case, text, || ExperimentConfig::from_toml(text));
    match parsed {
        Ok(config) => {
            assert_eq!(config.validate(), Ok(()), "{what} case {case}: {text:?}");
            let back = no_panic(what, case, text, || config.to_toml());
            assert_eq!(
                ExperimentConfig::from_toml(&back).as_ref(),
                Ok(&config),
                "{what} case {case}: the accepted config reads back the same"
            );
            true
        }
        Err(e) => {
            assert!(
                !e.to_string().is_empty(),
                "{what} case {case}: an empty error"
            );
            false
        }
    }
}

#[test]
fn from_toml_never_panics_on_random_text_or_bytes() {
    for case in 0..3000 {
        let mut rng = case_rng("toml-strings", case);
        let text = random_string(&mut rng, 200);
        from_toml_holds("from_toml(random string)", case, &text);
        let bytes: Vec<u8> = (0..rng.random_range(0..200))
            .map(|_| rng.random())
            .collect();
        let text = String::from_utf8_lossy(&bytes);
        from_toml_holds("from_toml(random bytes)", case, &text);
    }
}

#[test]
fn from_toml_never_panics_on_mutated_configs_and_accepts_only_valid_ones() {
    let dumped: Vec<String> = named_experiments().iter().map(|c| c.to_toml()).collect();
    let mut accepted = 0;
    let mut refused = 0;
    for case in 0..4000 {
        let mut rng = case_rng("toml-mutations", case);
        let base = dumped.choose(&mut rng).unwrap();
        let text = mutate(&mut rng, base);
        if from_toml_holds("from_toml(mutated config)", case, &text) {
            accepted += 1;
        } else {
            refused += 1;
        }
    }
    // Both outcomes happen, so the mutations reach past the TOML syntax into the checks.
    assert!(
        accepted > 100 && refused > 1000,
        "{accepted} accepted, {refused} refused"
    );
}

#[test]
fn the_pile_parsers_never_panic_and_what_they_accept_prints_back() {
    const PILE_CHARS: &[char] = &['r', 'g', 'b', ' ', ' ', 'h', 'a', 'n', 'd', ':', '\t', 'x'];
    for case in 0..5000 {
        let mut rng = case_rng("piles", case);
        let text = if rng.random_bool(0.5) {
            random_string(&mut rng, 40)
        } else {
            let len = rng.random_range(0..30);
            let mut t: String = (0..len)
                .map(|_| *PILE_CHARS.choose(&mut rng).unwrap())
                .collect();
            if rng.random_bool(0.3) {
                t.push_str(
                    [" hand:r", " hand:g", " hand:", "hand:bb"]
                        .choose(&mut rng)
                        .unwrap(),
                );
            }
            t
        };
        let any = no_panic("parse_pile", case, &text, || parse_pile(&text));
        let green = no_panic("parse_green_task_pile", case, &text, || {
            parse_green_task_pile(&text)
        });
        if let Ok(scene) = &any {
            let printed = scene.to_string();
            assert_eq!(
                parse_pile(&printed).as_ref(),
                Ok(scene),
                "case {case}: {text:?}"
            );
        }
        if let Ok(scene) = &green {
            assert_eq!(
                any.as_ref(),
                Ok(scene),
                "case {case}: a green-task pile is a pile"
            );
        }
    }
    // The size limit: 65535 blocks are a pile, 65536 are refused, with or without a hand.
    let most = format!("g{}", "r".repeat(65_534));
    assert_eq!(parse_green_task_pile(&most).unwrap().n_blocks(), 65_535);
    assert!(parse_pile(&format!("{most}b")).is_err());
    assert!(parse_pile(&format!("{most} hand:b")).is_err());
}

/// A number in `lo..=hi`, often one of the ends.
fn in_range<R: Rng>(rng: &mut R, lo: f64, hi: f64) -> f64 {
    match rng.random_range(0..6) {
        0 => lo,
        1 => hi,
        _ => rng.random_range(lo..=hi),
    }
}

/// A positive number up to `hi`, spread over many orders of magnitude.
fn log_uniform<R: Rng>(rng: &mut R, lo: f64, hi: f64) -> f64 {
    if rng.random_bool(0.2) {
        return hi;
    }
    (rng.random_range(lo.ln()..=hi.ln())).exp().min(hi)
}

fn random_ties<R: Rng>(rng: &mut R) -> TieBreak {
    *[TieBreak::Random, TieBreak::First].choose(rng).unwrap()
}

fn random_truncation<R: Rng>(rng: &mut R) -> Truncation {
    *[Truncation::Bootstrap, Truncation::Skip, Truncation::Zero]
        .choose(rng)
        .unwrap()
}

/// Learning rate α in (0, 1] and a discount γ in [0, 1), with the ends and near-ends.
fn alpha_gamma<R: Rng>(rng: &mut R) -> (f64, f64) {
    let alpha = if rng.random_bool(0.2) {
        1e-9
    } else {
        in_range(rng, 1e-3, 1.0)
    };
    let gamma = *[0.0, 0.5, 0.9, 0.95, 0.999_999, 1.0 - f64::EPSILON]
        .choose(rng)
        .unwrap();
    (alpha, gamma)
}

fn initial_value<R: Rng>(rng: &mut R) -> f64 {
    match rng.random_range(0..4) {
        0 => 0.0,
        1 => MAX_ABS_INITIAL_VALUE,
        2 => -MAX_ABS_INITIAL_VALUE,
        _ => rng.random_range(-1e4..1e4),
    }
}

fn random_plain_q<R: Rng>(rng: &mut R) -> PlainQParams {
    let (alpha, gamma) = alpha_gamma(rng);
    PlainQParams {
        alpha,
        gamma,
        p: in_range(rng, 0.0, 1.0),
        initial_value: initial_value(rng),
        ties: random_ties(rng),
        truncation: random_truncation(rng),
    }
}

fn random_learner<R: Rng>(rng: &mut R, max_actions: u32) -> LearnerConfig {
    let (alpha, gamma) = alpha_gamma(rng);
    let alpha_prime = in_range(rng, 0.0, alpha);
    let cycle_length = rng.random_range(0..=6u32.min(max_actions));
    match rng.random_range(0..4) {
        0 => LearnerConfig::Lion(LionParams {
            alpha,
            alpha_prime,
            gamma,
            p: in_range(rng, 0.0, 1.0),
            p_prime: in_range(rng, 0.0, 1.0),
            cycle_length,
            initial_value: initial_value(rng),
            ties: random_ties(rng),
            suppression: match rng.random_range(0..4) {
                0 => Suppression::Full,
                1 => Suppression::Threshold {
                    threshold: in_range(rng, 0.0, 1e3),
                },
                2 => Suppression::Partial {
                    fraction: in_range(rng, 0.0, 1.0),
                },
                _ => Suppression::Off,
            },
            non_lion_error: *[NonLionError::Lions, NonLionError::Own]
                .choose(rng)
                .unwrap(),
            non_lions_when_suppressed: if rng.random() {
                NonLionsWhenSuppressed::Move
            } else {
                NonLionsWhenSuppressed::Stay
            },
            value_over: *[ValueOver::Overt, ValueOver::All].choose(rng).unwrap(),
            restore_view: if rng.random() {
                RestoreView::LionsView
            } else {
                RestoreView::Off
            },
            truncation: random_truncation(rng),
            // An oracle needs labels, which only some tasks have (tests/oracle.rs, bad_input.rs).
            oracle: OracleMode::Off,
        }),
        1 => LearnerConfig::PlainQ(random_plain_q(rng)),
        2 => LearnerConfig::VarianceSubtraction(VarianceParams {
            alpha,
            alpha_prime,
            gamma,
            p: in_range(rng, 0.0, 1.0),
            p_prime: in_range(rng, 0.0, 1.0),
            cycle_length,
            k: *[0.0, 0.5, 1.0, 1e3, 1e300].choose(rng).unwrap(),
            spread: if rng.random() {
                Spread::Std
            } else {
                Spread::Variance
            },
            ties: random_ties(rng),
            truncation: random_truncation(rng),
        }),
        _ => LearnerConfig::Random,
    }
}

/// A config with every field in its documented range, small enough to run in milliseconds.
fn random_valid_config<R: Rng>(rng: &mut R) -> ExperimentConfig {
    let n_quit = rng.random_range(1..=40);
    let max_actions = n_quit + rng.random_range(0..=n_quit * 10);
    let goal_reward = log_uniform(rng, 1e-6, MAX_GOAL_REWARD);
    let chain = rng.random_bool(0.25);
    let task = if chain {
        TaskConfig::Chain {
            length: rng.random_range(6..=12),
            aliased: rng.random(),
            goal_reward,
            fixed_policy: rng.random(),
        }
    } else {
        let n_blocks = rng.random_range(1..=5);
        let generator = match rng.random_range(0..3) {
            0 => PileGenerator::ClassUniform { n_blocks },
            1 => PileGenerator::Unbiased { n_blocks },
            _ => {
                let min_outliers = rng.random_range(0..=3);
                PileGenerator::Outliers {
                    n_blocks: n_blocks.min(4),
                    min_outliers,
                    max_outliers: min_outliers + rng.random_range(0..=4),
                }
            }
        };
        TaskConfig::Blocks {
            generator,
            perception: Figure3Config {
                scan_order: *ScanOrder::ALL.choose(rng).unwrap(),
                held_block_findable: rng.random(),
                attention_stack: *[StackReference::OwnStack, StackReference::ActionMarkerStack]
                    .choose(rng)
                    .unwrap(),
                color_choice: *[
                    ColorChoice::First,
                    ColorChoice::ClearFirst,
                    ColorChoice::Nearest,
                ]
                .choose(rng)
                .unwrap(),
                held_in_scene: rng.random(),
                height: *[
                    HeightAspect::BlocksAbove,
                    HeightAspect::BlocksBelow,
                    HeightAspect::StackSize,
                ]
                .choose(rng)
                .unwrap(),
                table_aspects: *[
                    TableAspects::Blank,
                    TableAspects::StacksOnIt,
                    TableAspects::BlocksOnIt,
                ]
                .choose(rng)
                .unwrap(),
                relational: *[RelationalRule::PlacedOnly, RelationalRule::SameObject]
                    .choose(rng)
                    .unwrap(),
                start: *[StartBindings::Table, StartBindings::LeftmostTop]
                    .choose(rng)
                    .unwrap(),
                ablate: *[
                    Ablation::None,
                    Ablation::Peripheral,
                    Ablation::ActionLocal,
                    Ablation::AttentionLocal,
                    Ablation::Relational,
                ]
                .choose(rng)
                .unwrap(),
            },
            goal_reward,
        }
    };
    let learner = if chain {
        LearnerConfig::PlainQ(random_plain_q(rng))
    } else {
        random_learner(rng, max_actions)
    };
    ExperimentConfig {
        name: format!("fuzz-{}", rng.random_range(0..1000)),
        description: random_string(rng, 30),
        runs: rng.random_range(1..=3),
        trials: rng.random_range(1..=20),
        seed: if rng.random_bool(0.1) {
            MAX_SEED
        } else {
            rng.random_range(0..=MAX_SEED)
        },
        n_quit,
        max_actions,
        task,
        learner,
    }
}

/// Asserts no field of a CSV is a non-finite number.
fn assert_finite_csv(what: &str, case: u64, bytes: &[u8], config: &ExperimentConfig) {
    let text = std::str::from_utf8(bytes).expect("CSV is UTF-8");
    for (i, line) in text.lines().enumerate() {
        for field in line.split(',') {
            let lower = field.to_ascii_lowercase();
            assert!(
                !(lower.contains("nan") || lower.contains("inf")),
                "{what}, case {case}, line {}: non-finite field {field:?}\nconfig:\n{}",
                i + 1,
                config.to_toml()
            );
        }
    }
}

#[test]
fn any_valid_config_runs_without_panics_or_non_finite_csv_values() {
    let (mut blocks, mut chains) = (0, 0);
    for case in 0..200 {
        let mut rng = case_rng("valid-configs", case);
        let config = random_valid_config(&mut rng);
        let toml = config.to_toml();
        assert_eq!(
            config.validate(),
            Ok(()),
            "case {case}: the generator stays in range:\n{toml}"
        );
        assert_eq!(
            ExperimentConfig::from_toml(&toml).as_ref(),
            Ok(&config),
            "case {case}: TOML round trip"
        );
        let progress = AtomicU64::new(0);
        let config = config.check().expect("validated above");
        match config.task {
            TaskConfig::Blocks { .. } => {
                blocks += 1;
                let records = no_panic("run_blocks", case, &toml, || {
                    run_blocks(&config, 0..config.runs, 1, &progress)
                })
                .expect("a blocks task");
                assert_eq!(
                    records.len(),
                    (config.runs * config.trials) as usize,
                    "case {case}"
                );
                for r in &records {
                    assert!(r.steps <= config.n_quit, "case {case}: {r:?}");
                    assert!(
                        r.steps + r.perceptual_actions <= config.max_actions + 2 * 6,
                        "case {case}: {r:?}"
                    );
                }
                let trials = no_panic("trials_csv", case, &toml, || trials_csv(&records));
                assert_finite_csv("trials.csv", case, &trials, &config);
                let summary = no_panic("summary_csv", case, &toml, || {
                    summary_csv(&summarize(&records, config.trials))
                });
                assert_finite_csv("summary.csv", case, &summary, &config);
            }
            TaskConfig::Chain { .. } => {
                chains += 1;
                let records = no_panic("run_chain", case, &toml, || {
                    run_chain(&config, 0..config.runs, 1, &progress)
                })
                .expect("a chain task");
                assert_eq!(
                    records.len(),
                    (config.runs * config.trials) as usize,
                    "case {case}"
                );
                let csv = no_panic("chain_csv", case, &toml, || chain_csv(&records));
                assert_finite_csv("chain.csv", case, &csv, &config);
            }
        }
    }
    assert!(
        blocks > 100 && chains > 25,
        "{blocks} blocks, {chains} chains"
    );
}

#[test]
fn pile_generators_at_the_edges_of_their_checked_ranges_never_panic() {
    let mut config = named_experiments()
        .into_iter()
        .find(|c| c.name == "lion-outliers")
        .unwrap();
    let edges = [
        PileGenerator::ClassUniform { n_blocks: 1 },
        PileGenerator::ClassUniform { n_blocks: 10_000 },
        PileGenerator::Unbiased { n_blocks: 1 },
        PileGenerator::Unbiased { n_blocks: 10_000 },
        PileGenerator::Outliers {
            n_blocks: 1,
            min_outliers: 0,
            max_outliers: 9_999,
        },
        PileGenerator::Outliers {
            n_blocks: 9_999,
            min_outliers: 1,
            max_outliers: 1,
        },
        PileGenerator::Outliers {
            n_blocks: 5_000,
            min_outliers: 5_000,
            max_outliers: 5_000,
        },
    ];
    for (case, generator) in edges.into_iter().enumerate() {
        if let TaskConfig::Blocks { generator: g, .. } = &mut config.task {
            *g = generator;
        }
        assert_eq!(config.validate(), Ok(()), "{generator:?} is in range");
        let mut rng = case_rng("generator-edges", case as u64);
        for _ in 0..20 {
            let scene = no_panic("generate", case as u64, &format!("{generator:?}"), || {
                generator.generate(&mut rng)
            });
            assert!(scene.n_blocks() <= generator.max_blocks(), "{generator:?}");
            let greens = scene
                .colors()
                .iter()
                .filter(|&&c| c == deictic_blocks::Color::Green)
                .count();
            assert_eq!(greens, 1, "{generator:?}: exactly one green block");
        }
    }
    // One block past the limit is refused by the check, before any generator runs.
    if let TaskConfig::Blocks { generator: g, .. } = &mut config.task {
        *g = PileGenerator::Outliers {
            n_blocks: 5_000,
            min_outliers: 0,
            max_outliers: 5_001,
        };
    }
    assert!(config.validate().is_err());
}
