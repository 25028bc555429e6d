//! Tests of the `deictic` command line (README, "The CLI") that spawn the real binary: `show` and
//! `solve` on a good pile, and exit code 2 with a message naming the problem for bad piles and bad
//! marker arguments.

mod support;
use std::process::Output;

/// What one run of the program gave.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn deictic(args: &[&str]) -> Run {
    let Output {
        status,
        stdout,
        stderr,
    } = support::deictic()
        .args(args)
        .output()
        .expect("the deictic binary runs");
    Run {
        code: status.code(),
        stdout: String::from_utf8(stdout).expect("stdout is UTF-8"),
        stderr: String::from_utf8(stderr).expect("stderr is UTF-8"),
    }
}

/// Asserts exit code 2 and that stderr holds every one of `needles`.
fn assert_bad_input(args: &[&str], needles: &[&str]) {
    let run = deictic(args);
    assert_eq!(
        run.code,
        Some(2),
        "deictic {args:?} should be refused as bad input; stderr: {}",
        run.stderr
    );
    assert!(
        run.stdout.is_empty(),
        "deictic {args:?} printed {}",
        run.stdout
    );
    for needle in needles {
        assert!(
            run.stderr.contains(needle),
            "deictic {args:?}: stderr {:?} should mention {needle:?}",
            run.stderr
        );
    }
}

#[test]
fn show_draws_the_pile_and_decodes_the_start_view() {
    let run = deictic(&["show", "gr b"]);
    assert_eq!(run.code, Some(0), "stderr: {}", run.stderr);
    let out = &run.stdout;
    // Both markers start on the table: only the three color bits are on (1 + 2 + 4).
    assert!(out.contains("table+*"), "{out}");
    assert!(out.contains("hand: (empty)"), "{out}");
    assert!(out.contains("1110 0000000 0000000 00"), "{out}");
    assert!(out.contains("internal_state=7\n"), "{out}");
    assert!(
        out.contains("red_in_scene=1 green_in_scene=1 blue_in_scene=1 object_in_hand=0"),
        "{out}"
    );
    assert!(out.contains("color=none shape=table"), "{out}");
}

#[test]
fn show_binds_markers_by_stack_and_height() {
    // "gr b": + on the red (stack 0, height 1), * on the blue (stack 1, height 0).
    // 7 + action red 16 + block 64 + attention blue 6144 + block 8192 + on table 65536.
    let run = deictic(&["show", "gr b", "--action", "0:1", "--attention", "1:0"]);
    assert_eq!(run.code, Some(0), "stderr: {}", run.stderr);
    assert!(
        run.stdout.contains("internal_state=79959\n"),
        "{}",
        run.stdout
    );
    assert!(run.stdout.contains("r+"), "{}", run.stdout);
    assert!(run.stdout.contains("b*"), "{}", run.stdout);
}

#[test]
fn solve_prints_the_plan_and_ends_with_optimal_steps() {
    // g0 r1 | b2 with both markers starting on r1 (the leftmost stack's top block): grasp,
    // a move off r1, place, to-green, grasp.
    let run = deictic(&["solve", "gr b"]);
    assert_eq!(run.code, Some(0), "stderr: {}", run.stderr);
    let lines: Vec<&str> = run.stdout.lines().collect();
    assert_eq!(lines.last(), Some(&"optimal_steps=5"), "{}", run.stdout);
    let steps = lines.iter().filter(|l| l.starts_with("step ")).count();
    assert_eq!(steps, 5, "{}", run.stdout);
    // The last step picks up green.
    let last_step = lines.iter().rev().find(|l| l.starts_with("step ")).unwrap();
    assert!(last_step.contains("grasp"), "{last_step}");
    assert!(last_step.ends_with("hand:g"), "{last_step}");
}

#[test]
fn solve_of_a_hard_pile_matches_the_hand_derivation() {
    // b0 | g1 r2 b3 r4: 4 + 5 + 4 + 2 = 15 (see optimal_steps.rs).
    let run = deictic(&["solve", "b grbr"]);
    assert_eq!(run.code, Some(0), "stderr: {}", run.stderr);
    assert_eq!(run.stdout.lines().last(), Some("optimal_steps=15"));
}

#[test]
fn solve_past_its_search_limit_fails_naming_the_option_that_raises_it() {
    let run = deictic(&["solve", "b grbr", "--max-states", "10"]);
    assert_eq!(run.code, Some(1), "stderr: {}", run.stderr);
    assert!(
        run.stderr
            .contains("search stopped after visiting 10 states")
            && run
                .stderr
                .contains("--max-states N raises the limit (10 now)"),
        "{}",
        run.stderr
    );
    assert!(run.stdout.is_empty(), "{}", run.stdout);
    let bad = deictic(&["solve", "b grbr", "--max-states", "0"]);
    assert_eq!(bad.code, Some(2), "stderr: {}", bad.stderr);
    assert!(bad.stderr.contains("--max-states") && bad.stderr.contains("1..=50000000"));
}

#[test]
fn an_unknown_letter_is_bad_input() {
    for command in ["show", "solve"] {
        assert_bad_input(
            &[command, "gx b"],
            &["PILE", "unknown block letter 'x'", "position 1", "r (red)"],
        );
    }
}

#[test]
fn an_empty_pile_is_bad_input() {
    for command in ["show", "solve"] {
        for pile in ["", "   "] {
            assert_bad_input(&[command, pile], &["PILE", "empty pile"]);
        }
    }
}

#[test]
fn a_pile_without_green_is_bad_input() {
    for command in ["show", "solve"] {
        assert_bad_input(&[command, "rb r"], &["PILE", "no green block"]);
    }
}

#[test]
fn a_pile_with_two_greens_is_bad_input() {
    for command in ["show", "solve"] {
        assert_bad_input(&[command, "gg r"], &["PILE", "2 green blocks"]);
    }
}

#[test]
fn a_bad_marker_binding_is_bad_input() {
    // Not a position; a stack that does not exist; a height above the stack.
    for value in ["banana", "5:0", "0:2", "0:-1"] {
        assert_bad_input(
            &["show", "gr b", "--action", value],
            &["--action", value, "table", "STACK:HEIGHT"],
        );
    }
    assert_bad_input(
        &["show", "gr b", "--attention", "1:1"],
        &["--attention", "table", "STACK:HEIGHT"],
    );
}

#[test]
fn usage_errors_are_bad_input() {
    assert_bad_input(&["frobnicate"], &["frobnicate"]);
    assert_bad_input(&["solve"], &["PILE"]);
}

#[test]
fn consistency_of_a_chain_config_counts_the_views_the_look_adds() {
    // The long chain, s2~s5 and s7~s10: without the look four world states have no consistent
    // view; with it none, and the 12 revealed views (256 + k) are all consistent.
    let cases: [(&str, &[&str]); 2] = [
        (
            "chain-long-q",
            &[
                "aliased pairs: s2~s5, s7~s10, no look",
                "internal states: 10, consistent: 8 (80.0 %)",
                "world states with no consistent representation: 4\n  s2\n  s5\n  s7\n  s10\n",
            ],
        ),
        (
            "chain-long-lion",
            &[
                "internal states: 22, consistent: 20 (90.9 %)",
                "world states with no consistent representation: 0\n",
                "internal state 261: represents 1 world state(s): consistent",
                "internal state 7: represents 2 world state(s): INCONSISTENT",
            ],
        ),
    ];
    for (config, needles) in cases {
        let out = deictic(&["consistency", "chain", "--config", config]);
        assert_eq!(out.code, Some(0), "{}", out.stderr);
        for needle in needles {
            assert!(
                out.stdout.contains(needle),
                "{config}: {needle:?} in\n{}",
                out.stdout
            );
        }
    }
    // The paper's chain given as a config is the paper's chain.
    let paper = deictic(&[
        "consistency",
        "chain",
        "--config",
        "chain-free",
        "--format",
        "csv",
    ]);
    let plain = deictic(&["consistency", "chain", "--format", "csv"]);
    assert_eq!(paper.stdout, plain.stdout);
}
