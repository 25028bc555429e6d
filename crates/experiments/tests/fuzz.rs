//! Property tests (proptest) of what reads user input and what runs a config: the config parser
//! and the pile parsers never panic on any text (random strings, random bytes read as lossy
//! UTF-8, arbitrary Unicode, and mutations of valid dumped configs), and whatever they accept is
//! valid and prints back to itself; any config within the documented ranges runs at a tiny scale
//! without a panic and with no non-finite value in the CSV outputs; the pile generators at the
//! edges of their checked ranges never panic.
//!
//! Deterministic: every property runs from one fixed seed with no failure file
//! (`support::deterministic`), so a failure repeats on every run and every machine, and proptest prints
//! the input it shrank it to. Tests of the learners themselves are in `crates/learners/tests/`.

use deictic_blocks::{parse_green_task_pile, parse_pile, Color, Goal, PileGenerator};
use deictic_experiments::config::{
    named, named_experiments, ExperimentConfig, LearnerConfig, TaskConfig, TaskNoise,
    TeacherConfig, MAX_ABS_INITIAL_VALUE, MAX_GOAL_REWARD, MAX_SEED,
};
use deictic_experiments::output::{chain_csv, summary_csv, trials_csv};
use deictic_experiments::records::summarize;
use deictic_experiments::runner::{run_blocks, run_chain};
use deictic_learners::{
    Cycle, Exploration, LionParams, NonLionError, NonLionsWhenSuppressed, OracleMode,
    OvertSarsaParams, PlainQParams, RestoreView, SarsaLambdaParams, Spread, Suppression, TieBreak,
    Truncation, UsmParams, ValueOver, VarianceParams, WindowedQParams, MAX_FRINGE_DEPTH,
    MAX_WINDOW,
};
use deictic_perception::{
    Ablation, ColorChoice, Figure3Config, HeightAspect, RelationalRule, ScanOrder, StackReference,
    StartBindings, TableAspects,
};
mod support;

use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::{select, Index};
use proptest::test_runner::{TestCaseError, TestRunner};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::cell::Cell;
use std::sync::atomic::AtomicU64;
use support::deterministic;

/// Runs `test` on `cases` inputs of `strategy` (for properties that also count their inputs),
/// failing with proptest's report of the shrunk input.
fn check<S: Strategy>(
    cases: u32,
    strategy: S,
    test: impl Fn(S::Value) -> Result<(), TestCaseError>,
) {
    if let Err(e) = TestRunner::new(deterministic(cases)).run(&strategy, test) {
        panic!("{e}");
    }
}

/// [`check`] with a test that says which of two outcomes each case had (`true` or `false`);
/// returns how many cases had each, `(true, false)`, so a test can assert that both happen.
fn check_counting<S: Strategy>(
    cases: u32,
    strategy: S,
    test: impl Fn(S::Value) -> Result<bool, TestCaseError>,
) -> (u32, u32) {
    let (yes, no) = (Cell::new(0), Cell::new(0));
    check(cases, strategy, |value| {
        let counter = if test(value)? { &yes } else { &no };
        counter.set(counter.get() + 1);
        Ok(())
    });
    (yes.get(), no.get())
}

/// Characters that matter to TOML and to pile notation, beside arbitrary ones.
const SIGNIFICANT: &[char] = &[
    '[', ']', '{', '}', '=', '"', '\'', '.', ',', '#', '\n', '\r', '\t', ' ', '-', '+', '_', ':',
    '0', '1', '9', 'e', 'E', 'r', 'g', 'b', 'h', 'a', 'n', 'd', 'i', 'f', '\\', '\u{0}', '\u{7f}',
    '\u{feff}', 'é', '𝄞',
];

/// A significant character, a printable ASCII one, any `char`, or any ASCII one.
fn any_char() -> impl Strategy<Value = char> {
    prop_oneof![
        select(SIGNIFICANT),
        proptest::char::range(' ', '~'),
        any::<char>(),
        (0u32..0x80).prop_map(|c| char::from_u32(c).unwrap()),
    ]
}

/// Up to `max_len` characters of [`any_char`].
fn text(max_len: usize) -> impl Strategy<Value = String> {
    vec(any_char(), 0..=max_len).prop_map(String::from_iter)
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

/// A number as TOML might hold one, or not quite: any i64 or u64, a count near the u16 limit,
/// floats over the whole exponent range, the special floats, long runs of 9, hexadecimal.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|n| n.to_string()),
        (-3i64..70_000).prop_map(|n| n.to_string()),
        (0.0..1.0f64, -320..310i32).prop_map(|(m, e)| format!("{:e}", m * 10f64.powi(e))),
        (-2.0..2.0f64).prop_map(|x| format!("{x}")),
        select(&["nan", "inf", "-inf", "+nan", "-0.0", "0.0", "1.0"][..]).prop_map(String::from),
        any::<u64>().prop_map(|n| n.to_string()),
        (1usize..40).prop_map(|n| "9".repeat(n)),
        any::<u32>().prop_map(|n| format!("0x{n:x}")),
        (0u32..10).prop_map(|n| n.to_string()),
    ]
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

/// One edit of a text; each `Index` picks a byte position (0..=len, moved back to a char
/// boundary), a number or a line.
#[derive(Clone, Debug)]
enum Edit {
    /// The character at the position replaced.
    Replace(Index, char),
    /// Up to 11 bytes from the position deleted.
    Delete(Index, usize),
    /// A character inserted.
    Insert(Index, char),
    /// A snippet inserted.
    Snippet(Index, &'static str),
    /// One of the numbers replaced by another.
    Number(Index, String),
    /// One of the lines repeated at the position.
    RepeatLine(Index, Index),
    /// Up to 39 characters from the position replaced by up to 12 printable ones or newlines.
    Splice(Index, usize, String),
}

fn splice() -> impl Strategy<Value = Edit> {
    (any::<Index>(), 0usize..40, "[ -~\\n]{0,12}").prop_map(|(at, n, s)| Edit::Splice(at, n, s))
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<Index>(), any_char()).prop_map(|(at, c)| Edit::Replace(at, c)),
        (any::<Index>(), 0usize..12).prop_map(|(at, n)| Edit::Delete(at, n)),
        (any::<Index>(), any_char()).prop_map(|(at, c)| Edit::Insert(at, c)),
        (any::<Index>(), select(SNIPPETS)).prop_map(|(at, s)| Edit::Snippet(at, s)),
        (any::<Index>(), number()).prop_map(|(which, n)| Edit::Number(which, n)),
        (any::<Index>(), any::<Index>()).prop_map(|(line, at)| Edit::RepeatLine(line, at)),
        splice(),
    ]
}

/// One to four edits, or one splice alone.
fn edits() -> impl Strategy<Value = Vec<Edit>> {
    prop_oneof![
        10 => vec(edit(), 1..=4),
        1 => splice().prop_map(|e| vec![e]),
    ]
}

/// `text` with `edits` applied in order.
fn apply(text: &str, edits: &[Edit]) -> String {
    let mut s = text.to_string();
    for edit in edits {
        let at = |i: &Index, s: &str| boundary(s, i.index(s.len() + 1));
        match edit {
            Edit::Replace(i, c) => {
                let at = at(i, &s);
                if let Some(old) = s[at..].chars().next() {
                    s.replace_range(at..at + old.len_utf8(), &c.to_string());
                }
            }
            Edit::Delete(i, n) => {
                let at = at(i, &s);
                let end = boundary(&s, at + n);
                s.replace_range(at..end.max(at), "");
            }
            Edit::Insert(i, c) => s.insert(at(i, &s), *c),
            Edit::Snippet(i, snippet) => s.insert_str(at(i, &s), snippet),
            Edit::Number(which, n) => {
                let spans = number_spans(&s);
                if !spans.is_empty() {
                    let (a, b) = spans[which.index(spans.len())];
                    s.replace_range(a..b, n);
                }
            }
            Edit::RepeatLine(line, i) => {
                let lines: Vec<&str> = s.lines().collect();
                if !lines.is_empty() {
                    let line = format!("{}\n", lines[line.index(lines.len())]);
                    s.insert_str(at(i, &s), &line);
                }
            }
            Edit::Splice(i, n, insert) => {
                let mut chars: Vec<char> = s.chars().collect();
                let i = i.index(chars.len() + 1);
                let j = (i + n).min(chars.len());
                chars.splice(i..j, insert.chars());
                s = chars.into_iter().collect();
            }
        }
    }
    s
}

/// What `from_toml` must do with any text: return, never panic (proptest fails a case that
/// panics); an accepted config is valid, prints, and reads back the same; a refusal says why.
/// Whether it was accepted.
fn from_toml_holds(text: &str) -> Result<bool, TestCaseError> {
    match ExperimentConfig::from_toml(text) {
        Ok(config) => {
            prop_assert_eq!(config.validate(), Ok(()), "accepted {:?}", text);
            let back = ExperimentConfig::from_toml(&config.to_toml().unwrap());
            prop_assert_eq!(
                back.as_ref(),
                Ok(&config),
                "the accepted config reads back the same: {:?}",
                text
            );
            prop_assert!(config.check().is_ok(), "accepted {:?}", text);
            Ok(true)
        }
        Err(e) => {
            prop_assert!(!e.to_string().is_empty(), "an empty error for {:?}", text);
            Ok(false)
        }
    }
}

proptest! {
    #![proptest_config(deterministic(3000))]

    #[test]
    fn from_toml_never_panics_on_random_text_or_bytes(
        text in text(200),
        bytes in vec(any::<u8>(), 0..200),
    ) {
        from_toml_holds(&text)?;
        from_toml_holds(&String::from_utf8_lossy(&bytes))?;
    }
}

proptest! {
    #![proptest_config(deterministic(400))]

    /// Long lines of any characters but a line break.
    #[test]
    fn from_toml_never_panics_on_lines_of_any_characters(line in ".{0,400}") {
        from_toml_holds(&line)?;
    }
}

#[test]
fn from_toml_never_panics_on_mutated_configs_and_accepts_only_valid_ones() {
    let names: Vec<String> = named_experiments().into_iter().map(|c| c.name).collect();
    let (accepted, refused) = check_counting(4400, (select(names), edits()), |(name, edits)| {
        from_toml_holds(&apply(&named(&name).unwrap().to_toml().unwrap(), &edits))
    });
    // Both outcomes happen, so the mutations reach past the TOML syntax into the checks.
    assert!(
        accepted > 100 && refused > 1000,
        "{accepted} accepted, {refused} refused"
    );
}

/// Text for the pile parsers: any text, pile letters with an optional hand, or the letters of
/// pile notation in any order.
fn pile_text() -> impl Strategy<Value = String> {
    const PILE_CHARS: &[char] = &['r', 'g', 'b', ' ', ' ', 'h', 'a', 'n', 'd', ':', '\t', 'x'];
    const HANDS: &[&str] = &[" hand:r", " hand:g", " hand:", "hand:bb"];
    let letters = (
        vec(select(PILE_CHARS), 0..30),
        proptest::option::weighted(0.3, select(HANDS)),
    )
        .prop_map(|(chars, hand)| String::from_iter(chars) + hand.unwrap_or(""));
    prop_oneof![
        25 => text(40),
        25 => letters,
        4 => "[rgbx :hand\\t]{0,40}",
    ]
}

/// What the pile parsers must do with any text: return, never panic; an accepted pile has
/// blocks, only the letters of pile notation, and prints back to itself; a green-task pile is a
/// pile with one green block, not in the hand; a refusal says why.
fn piles_hold(text: &str) -> Result<(), TestCaseError> {
    let any = parse_pile(text);
    match &any {
        Ok(scene) => {
            let again = parse_pile(&scene.to_string());
            prop_assert_eq!(again.as_ref(), Ok(scene), "{:?}", text);
            prop_assert!(scene.n_blocks() > 0, "{:?}", text);
            prop_assert!(text.chars().all(|c| "rgb hand:".contains(c)), "{:?}", text);
        }
        Err(e) => prop_assert!(!e.to_string().is_empty(), "{:?}", text),
    }
    match parse_green_task_pile(text) {
        Ok(scene) => {
            prop_assert_eq!(
                any.as_ref(),
                Ok(&scene),
                "a green-task pile is a pile: {:?}",
                text
            );
            prop_assert!(scene.green_block().is_some(), "{:?}", text);
            prop_assert!(!scene.holds_green(), "{:?}", text);
        }
        Err(e) => prop_assert!(!e.to_string().is_empty(), "{:?}", text),
    }
    Ok(())
}

proptest! {
    #![proptest_config(deterministic(5400))]

    #[test]
    fn the_pile_parsers_never_panic_and_what_they_accept_prints_back(text in pile_text()) {
        piles_hold(&text)?;
    }
}

proptest! {
    #![proptest_config(deterministic(400))]

    #[test]
    fn arbitrary_unicode_piles_are_refused_with_a_message_or_accepted_as_valid(
        text in "\\PC{0,30}",
    ) {
        piles_hold(&text)?;
    }
}

#[test]
fn the_pile_parsers_refuse_more_than_65_535_blocks() {
    // 65535 blocks are a pile, 65536 are refused, with or without a hand.
    let most = format!("g{}", "r".repeat(65_534));
    assert_eq!(parse_green_task_pile(&most).unwrap().n_blocks(), 65_535);
    assert!(parse_pile(&format!("{most}b")).is_err());
    assert!(parse_pile(&format!("{most} hand:b")).is_err());
}

/// A number in `lo..=hi`, often one of the ends.
fn in_range(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(lo), 1 => Just(hi), 4 => lo..=hi]
}

/// A positive number up to `hi`, spread over many orders of magnitude, often `hi`.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(hi), 4 => (lo.ln()..=hi.ln()).prop_map(move |x| x.exp().min(hi))]
}

fn ties() -> impl Strategy<Value = TieBreak> {
    select(&[TieBreak::Random, TieBreak::First][..])
}

fn truncation() -> impl Strategy<Value = Truncation> {
    select(&[Truncation::Bootstrap, Truncation::Skip, Truncation::Zero][..])
}

/// Learning rate α in (0, 1] and a discount γ in [0, 1), with the ends and near-ends.
fn alpha_gamma() -> impl Strategy<Value = (f64, f64)> {
    (
        prop_oneof![1 => Just(1e-9), 4 => in_range(1e-3, 1.0)],
        select(&[0.0, 0.5, 0.9, 0.95, 0.999_999, 1.0 - f64::EPSILON][..]),
    )
}

fn initial_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(MAX_ABS_INITIAL_VALUE),
        Just(-MAX_ABS_INITIAL_VALUE),
        -1e4..1e4,
    ]
}

fn plain_q() -> impl Strategy<Value = PlainQParams> {
    (
        alpha_gamma(),
        in_range(0.0, 1.0),
        initial_value(),
        ties(),
        truncation(),
    )
        .prop_map(
            |((alpha, gamma), p, initial_value, ties, truncation)| PlainQParams {
                alpha,
                gamma,
                p,
                initial_value,
                ties,
                truncation,
            },
        )
}

/// α and γ, α′ as a fraction of α (so α′ ∈ [0, α], the ends included), p, p′ and the length of
/// the perceptual cycle: what the lion and variance subtraction share.
fn shared() -> impl Strategy<Value = ((f64, f64), f64, f64, f64, u32)> {
    (
        alpha_gamma(),
        in_range(0.0, 1.0),
        in_range(0.0, 1.0),
        in_range(0.0, 1.0),
        0..=6u32,
    )
}

/// Any cycle of the lion: fixed, variable (its `min` and `cap` fitted to the cycle length by
/// [`fit_cycle`]) or single.
fn cycle() -> impl Strategy<Value = Cycle> {
    prop_oneof![
        2 => Just(Cycle::Fixed),
        1 => (0..=6u32, 0..=12u32, 1..=5u32).prop_map(|(min, cap, window)| Cycle::Variable {
            min,
            cap,
            window,
        }),
        1 => (0..=10u32).prop_map(|cap| Cycle::Single { cap }),
    ]
}

/// A variable cycle's bounds made valid for `cycle_length` and `max_actions`:
/// `min` ≤ `cycle_length` ≤ `cap` ≤ `max_actions` (`cycle_length` ≤ `max_actions` already).
fn fit_cycle(cycle: Cycle, cycle_length: u32, max_actions: u32) -> Cycle {
    match cycle {
        Cycle::Variable { min, cap, window } => Cycle::Variable {
            min: min.min(cycle_length),
            cap: cap.clamp(cycle_length, max_actions.max(cycle_length)),
            window,
        },
        other => other,
    }
}

/// Any exploration schedule: constant, linear or exponential, toward any p (and maybe p').
fn exploration() -> impl Strategy<Value = Exploration> {
    let p_prime_end = || proptest::option::of(in_range(0.0, 1.0));
    prop_oneof![
        2 => Just(Exploration::Constant),
        1 => (1..=30u32, in_range(0.0, 1.0), p_prime_end()).prop_map(
            |(trials, p_end, p_prime_end)| Exploration::Linear {
                trials,
                p_end,
                p_prime_end,
            }
        ),
        1 => (log_uniform(1e-3, 1e3), in_range(0.0, 1.0), p_prime_end()).prop_map(
            |(half_life, p_end, p_prime_end)| Exploration::Exponential {
                half_life,
                p_end,
                p_prime_end,
            }
        ),
    ]
}

/// Any learner of a blocks task, with a perceptual cycle of up to 6 actions (cut to
/// `max_actions` by [`valid_config`]).
fn learner() -> impl Strategy<Value = LearnerConfig> {
    let suppression = prop_oneof![
        Just(Suppression::Full),
        in_range(0.0, 1e3).prop_map(|threshold| Suppression::Threshold { threshold }),
        in_range(0.0, 1.0).prop_map(|fraction| Suppression::Partial { fraction }),
        in_range(0.0, 1.0).prop_map(|fraction| Suppression::RelativeThreshold { fraction }),
        Just(Suppression::Off),
    ];
    let lion = (
        shared(),
        initial_value(),
        ties(),
        suppression,
        select(&[NonLionError::Lions, NonLionError::Own][..]),
        select(&[NonLionsWhenSuppressed::Move, NonLionsWhenSuppressed::Stay][..]),
        select(&[ValueOver::Overt, ValueOver::All][..]),
        select(&[RestoreView::Off, RestoreView::LionsView][..]),
        truncation(),
        cycle(),
        exploration(),
    )
        .prop_map(
            |(
                ((alpha, gamma), prime, p, p_prime, cycle_length),
                initial_value,
                ties,
                suppression,
                non_lion_error,
                non_lions_when_suppressed,
                value_over,
                restore_view,
                truncation,
                cycle,
                exploration,
            )| {
                LearnerConfig::Lion(LionParams {
                    alpha,
                    alpha_prime: alpha * prime,
                    gamma,
                    p,
                    p_prime,
                    cycle_length,
                    initial_value,
                    ties,
                    suppression,
                    non_lion_error,
                    non_lions_when_suppressed,
                    value_over,
                    restore_view,
                    truncation,
                    // An oracle needs labels, which only some tasks have (tests/oracle.rs,
                    // bad_input.rs of deictic-cli).
                    oracle: OracleMode::Off,
                    cycle: fit_cycle(cycle, cycle_length, u32::MAX),
                    exploration,
                })
            },
        );
    let variance = (
        shared(),
        select(&[0.0, 0.5, 1.0, 1e3, 1e300][..]),
        select(&[Spread::Std, Spread::Variance][..]),
        ties(),
        truncation(),
    )
        .prop_map(
            |(((alpha, gamma), prime, p, p_prime, cycle_length), k, spread, ties, truncation)| {
                LearnerConfig::VarianceSubtraction(VarianceParams {
                    alpha,
                    alpha_prime: alpha * prime,
                    gamma,
                    p,
                    p_prime,
                    cycle_length,
                    k,
                    spread,
                    ties,
                    truncation,
                })
            },
        );
    // The later learners: plain Q's fields with λ and the trace cutoff, or the window.
    let sarsa = (plain_q(), in_range(0.0, 1.0), select(&[0.0, 1e-6, 0.5][..])).prop_map(
        |(q, lambda, min_trace)| {
            LearnerConfig::SarsaLambda(SarsaLambdaParams {
                alpha: q.alpha,
                gamma: q.gamma,
                lambda,
                p: q.p,
                initial_value: q.initial_value,
                ties: q.ties,
                truncation: q.truncation,
                min_trace,
            })
        },
    );
    // Sarsa(λ) in the overt/perceptual architecture: the lion's shared fields (no α'), λ, the
    // trace cutoff and the restored view.
    let sarsa_overt = (
        shared(),
        initial_value(),
        ties(),
        truncation(),
        in_range(0.0, 1.0),
        select(&[0.0, 1e-6, 0.5][..]),
        select(&[RestoreView::Off, RestoreView::LionsView][..]),
    )
        .prop_map(
            |(
                ((alpha, gamma), _, p, p_prime, cycle_length),
                initial_value,
                ties,
                truncation,
                lambda,
                min_trace,
                restore_view,
            )| {
                LearnerConfig::SarsaLambdaOvert(OvertSarsaParams {
                    alpha,
                    gamma,
                    lambda,
                    p,
                    p_prime,
                    cycle_length,
                    initial_value,
                    ties,
                    truncation,
                    restore_view,
                    min_trace,
                })
            },
        );
    let windowed = (plain_q(), 1u32..=MAX_WINDOW).prop_map(|(q, window)| {
        LearnerConfig::WindowedQ(WindowedQParams {
            alpha: q.alpha,
            gamma: q.gamma,
            p: q.p,
            window,
            initial_value: q.initial_value,
            ties: q.ties,
            truncation: q.truncation,
        })
    });
    let usm = (
        plain_q(),
        1u32..=MAX_FRINGE_DEPTH,
        select(&[1e-6, 0.001, 0.05, 0.5][..]),
        1u32..=50,
        1u32..=20,
        select(&[1u32, 50, 100_000][..]),
        select(&[1u32, 10, 20_000][..]),
    )
        .prop_map(
            |(
                q,
                fringe_depth,
                significance,
                min_instances,
                split_every,
                max_instances,
                max_leaves,
            )| {
                LearnerConfig::Usm(UsmParams {
                    gamma: q.gamma,
                    p: q.p,
                    initial_value: q.initial_value,
                    ties: q.ties,
                    truncation: q.truncation,
                    fringe_depth,
                    significance,
                    min_instances,
                    split_every,
                    max_instances,
                    max_leaves,
                })
            },
        );
    prop_oneof![
        lion,
        plain_q().prop_map(LearnerConfig::PlainQ),
        variance,
        Just(LearnerConfig::Random),
        sarsa,
        sarsa_overt,
        windowed,
        plain_q().prop_map(LearnerConfig::FullStateQ),
        usm,
    ]
}

/// A blocks task of up to 5 blocks (4 and up to 7 outliers), under any Figure 3 reading.
fn blocks_task() -> impl Strategy<Value = TaskConfig> {
    let generator = prop_oneof![
        (1u16..=5).prop_map(|n_blocks| PileGenerator::ClassUniform { n_blocks }),
        (1u16..=5).prop_map(|n_blocks| PileGenerator::Unbiased { n_blocks }),
        (1u16..=5, 0u16..=3, 0u16..=4).prop_map(|(n_blocks, min_outliers, extra)| {
            PileGenerator::Outliers {
                n_blocks: n_blocks.min(4),
                min_outliers,
                max_outliers: min_outliers + extra,
            }
        }),
    ];
    let perception = (
        select(&ScanOrder::ALL[..]),
        any::<bool>(),
        select(&[StackReference::OwnStack, StackReference::ActionMarkerStack][..]),
        select(
            &[
                ColorChoice::First,
                ColorChoice::ClearFirst,
                ColorChoice::Nearest,
            ][..],
        ),
        any::<bool>(),
        select(
            &[
                HeightAspect::BlocksAbove,
                HeightAspect::BlocksBelow,
                HeightAspect::StackSize,
            ][..],
        ),
        select(
            &[
                TableAspects::Blank,
                TableAspects::StacksOnIt,
                TableAspects::BlocksOnIt,
            ][..],
        ),
        select(&[RelationalRule::PlacedOnly, RelationalRule::SameObject][..]),
        select(&[StartBindings::Table, StartBindings::LeftmostTop][..]),
        select(
            &[
                Ablation::None,
                Ablation::Peripheral,
                Ablation::ActionLocal,
                Ablation::AttentionLocal,
                Ablation::Relational,
            ][..],
        ),
    )
        .prop_map(
            |(
                scan_order,
                held_block_findable,
                attention_stack,
                color_choice,
                held_in_scene,
                height,
                table_aspects,
                relational,
                start,
                ablate,
            )| Figure3Config {
                scan_order,
                held_block_findable,
                attention_stack,
                color_choice,
                held_in_scene,
                height,
                table_aspects,
                relational,
                start,
                ablate,
            },
        );
    // Section 6.1 noise: each probability off (most often) or anywhere in [0, 1].
    let p = || prop_oneof![3 => Just(0.0), 1 => in_range(0.0, 1.0)];
    let noise = (p(), p(), p()).prop_map(|(slip, tip, jitter)| TaskNoise { slip, tip, jitter });
    (
        generator,
        select(&Goal::ALL[..]),
        perception,
        log_uniform(1e-6, MAX_GOAL_REWARD),
        noise,
    )
        .prop_map(|(generator, goal, perception, goal_reward, noise)| {
            // The goals beyond the paper's take piles of 2 to 5 blocks without outliers.
            let goal = match generator {
                PileGenerator::ClassUniform { n_blocks } | PileGenerator::Unbiased { n_blocks }
                    if n_blocks >= 2 =>
                {
                    goal
                }
                _ => Goal::HoldGreen,
            };
            TaskConfig::Blocks {
                generator,
                goal,
                perception,
                goal_reward,
                noise,
                teacher: TeacherConfig::default(),
            }
        })
}

/// A chain of 6 to 12 states, aliased or not, with the look action or not, under plain Q.
fn chain_task() -> impl Strategy<Value = (TaskConfig, LearnerConfig)> {
    (
        6u8..=12,
        any::<bool>(),
        log_uniform(1e-6, MAX_GOAL_REWARD),
        any::<bool>(),
        plain_q(),
        any::<bool>(),
    )
        .prop_map(|(length, aliased, goal_reward, fixed_policy, q, reveal)| {
            let task = TaskConfig::Chain {
                length,
                aliased: Some(aliased),
                goal_reward,
                fixed_policy,
                aliased_pairs: None,
                reveal,
            };
            (task, LearnerConfig::PlainQ(q))
        })
}

/// A config with every field in its documented range, small enough to run in milliseconds; a
/// quarter of them chains.
fn valid_config() -> impl Strategy<Value = ExperimentConfig> {
    (
        (1u32..=40).prop_flat_map(|n_quit| (Just(n_quit), n_quit..=n_quit * 11)),
        prop_oneof![3 => (blocks_task(), learner()), 1 => chain_task()],
        0..1000u32,
        text(30),
        1u32..=3,
        1u32..=20,
        prop_oneof![1 => Just(MAX_SEED), 9 => 0..=MAX_SEED],
    )
        .prop_map(
            |((n_quit, max_actions), (task, mut learner), n, description, runs, trials, seed)| {
                if let LearnerConfig::Lion(LionParams { cycle_length, .. })
                | LearnerConfig::VarianceSubtraction(VarianceParams { cycle_length, .. })
                | LearnerConfig::SarsaLambdaOvert(OvertSarsaParams { cycle_length, .. }) =
                    &mut learner
                {
                    *cycle_length = (*cycle_length).min(max_actions);
                }
                if let LearnerConfig::Lion(p) = &mut learner {
                    p.cycle = fit_cycle(p.cycle, p.cycle_length, max_actions);
                }
                ExperimentConfig {
                    name: format!("fuzz-{n}"),
                    description,
                    runs,
                    trials,
                    seed,
                    n_quit,
                    max_actions,
                    task,
                    learner,
                    evaluation: None,
                }
            },
        )
}

/// Fails if a field of a CSV is a non-finite number.
fn assert_finite_csv(
    what: &str,
    bytes: &[u8],
    config: &ExperimentConfig,
) -> Result<(), TestCaseError> {
    let text = std::str::from_utf8(bytes).expect("CSV is UTF-8");
    for (i, line) in text.lines().enumerate() {
        for field in line.split(',') {
            let lower = field.to_ascii_lowercase();
            prop_assert!(
                !(lower.contains("nan") || lower.contains("inf")),
                "{}, line {}: non-finite field {:?}\nconfig:\n{}",
                what,
                i + 1,
                field,
                config.to_toml().unwrap()
            );
        }
    }
    Ok(())
}

/// Runs `config` (valid by construction) and checks its records and CSVs. Whether it is a
/// blocks task.
fn runs_cleanly(config: ExperimentConfig) -> Result<bool, TestCaseError> {
    let toml = config.to_toml().unwrap();
    prop_assert_eq!(
        config.validate(),
        Ok(()),
        "the generator stays in range:\n{}",
        toml
    );
    let back = ExperimentConfig::from_toml(&toml);
    prop_assert_eq!(back.as_ref(), Ok(&config), "TOML round trip");
    let progress = AtomicU64::new(0);
    let config = config.check().expect("validated above");
    let n_records = (config.runs * config.trials) as usize;
    match config.task {
        TaskConfig::Blocks { .. } => {
            let records = run_blocks(&config, 0..config.runs, 1, &progress).expect("a blocks task");
            prop_assert_eq!(records.len(), n_records);
            for r in &records {
                prop_assert!(r.steps <= config.n_quit, "{:?}", r);
                prop_assert!(
                    r.steps + r.perceptual_actions <= config.max_actions + 2 * 6,
                    "{:?}",
                    r
                );
            }
            assert_finite_csv("trials.csv", &trials_csv(&records), &config)?;
            let summary = summary_csv(&summarize(&records, config.trials));
            assert_finite_csv("summary.csv", &summary, &config)?;
            Ok(true)
        }
        TaskConfig::Chain { .. } => {
            let records = run_chain(&config, 0..config.runs, 1, &progress).expect("a chain task");
            prop_assert_eq!(records.len(), n_records);
            assert_finite_csv("chain.csv", &chain_csv(&records), &config)?;
            Ok(false)
        }
    }
}

#[test]
fn any_valid_config_runs_without_panics_or_non_finite_csv_values() {
    let (blocks, chains) = check_counting(200, valid_config(), runs_cleanly);
    assert!(
        blocks > 100 && chains > 25,
        "{blocks} blocks, {chains} chains"
    );
}

/// The pile generators at the ends of the ranges `check` allows.
const EDGES: [PileGenerator; 7] = [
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

/// `lion-outliers` with its generator replaced.
fn with_generator(generator: PileGenerator) -> ExperimentConfig {
    let mut config = named("lion-outliers").unwrap();
    if let TaskConfig::Blocks { generator: g, .. } = &mut config.task {
        *g = generator;
    }
    config
}

#[test]
fn the_edges_of_the_generators_checked_ranges_are_in_range_and_one_past_is_not() {
    for generator in EDGES {
        assert_eq!(
            with_generator(generator).validate(),
            Ok(()),
            "{generator:?} is in range"
        );
    }
    // One block past the limit is refused by the check, before any generator runs.
    let past = with_generator(PileGenerator::Outliers {
        n_blocks: 5_000,
        min_outliers: 0,
        max_outliers: 5_001,
    });
    assert!(past.validate().is_err());
}

proptest! {
    #![proptest_config(deterministic(20))]

    #[test]
    fn pile_generators_at_the_edges_of_their_checked_ranges_never_panic(seed in any::<u64>()) {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        for generator in EDGES {
            let scene = generator.generate(&mut rng);
            prop_assert!(scene.n_blocks() <= generator.max_blocks(), "{:?}", generator);
            let greens = scene.colors().iter().filter(|&&c| c == Color::Green).count();
            prop_assert_eq!(greens, 1, "{:?}: exactly one green block", generator);
        }
    }
}
