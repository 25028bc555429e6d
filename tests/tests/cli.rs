//! Tests of the `deictic` command line (README, "The CLI") that spawn the real binary: `show` and
//! `solve` on a good pile, and exit code 2 with a message naming the problem for bad piles and bad
//! marker arguments.
//!
//! **How the binary is found.** `env!("CARGO_BIN_EXE_deictic")` is set only for tests of the
//! package that owns the binary (`deictic-experiments`), not for this crate. So, once per test
//! process, these tests ask the cargo that runs them (`$CARGO`) to build it:
//! `cargo build -p deictic-experiments --bin deictic --message-format=json`, with the profile
//! the tests themselves were built with (read from the test executable's folder: `debug` means
//! `--profile test`, which shares the artifacts already built for the tests; `release` means
//! `--release`), and take the binary's path from cargo's `compiler-artifact` message. That
//! follows `CARGO_TARGET_DIR`, `build.target-dir` and target triples without guessing paths.
//! Cargo releases the build-directory lock before it runs tests, so the nested build does not
//! wait on the outer one. To test a prebuilt binary instead, set `DEICTIC_BIN` to its path.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The profile arguments matching the build of this test executable.
fn profile_args() -> Vec<String> {
    let exe = std::env::current_exe().expect("the test executable has a path");
    // <target dir>/<profile dir>/deps/<test executable>
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .and_then(Path::file_name)
        .and_then(|n| n.to_str())
        .unwrap_or("debug");
    match profile_dir {
        "debug" => vec!["--profile".into(), "test".into()],
        "release" => vec!["--release".into()],
        other => vec!["--profile".into(), other.into()],
    }
}

/// The value of the first `"key":"..."` string field in one line of cargo's JSON output.
fn json_string_field(line: &str, key: &str) -> Option<String> {
    let start = line.find(&format!("\"{key}\":\""))? + key.len() + 4;
    let mut out = String::new();
    let mut chars = line[start..].chars();
    while let Some(c) = chars.next() {
        match c {
            '"' => return Some(out),
            '\\' => match chars.next()? {
                'n' => out.push('\n'),
                't' => out.push('\t'),
                other => out.push(other),
            },
            c => out.push(c),
        }
    }
    None
}

fn build_binary() -> PathBuf {
    if let Some(path) = std::env::var_os("DEICTIC_BIN") {
        return PathBuf::from(path);
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| env!("CARGO").into());
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the tests crate sits in the workspace root");
    let output = Command::new(cargo)
        .current_dir(workspace)
        .args([
            "build",
            "--quiet",
            "--package",
            "deictic-experiments",
            "--bin",
            "deictic",
            "--message-format=json",
        ])
        .args(profile_args())
        .arg("--manifest-path")
        .arg(workspace.join("Cargo.toml"))
        .output()
        .expect("cargo runs");
    assert!(
        output.status.success(),
        "building the deictic binary failed:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    let path = stdout
        .lines()
        .filter(|l| l.contains("\"reason\":\"compiler-artifact\""))
        .filter(|l| l.contains("\"kind\":[\"bin\"]") && l.contains("\"name\":\"deictic\""))
        .find_map(|l| json_string_field(l, "executable"))
        .unwrap_or_else(|| panic!("cargo named no deictic executable:\n{stdout}"));
    PathBuf::from(path)
}

fn binary() -> &'static Path {
    static BINARY: OnceLock<PathBuf> = OnceLock::new();
    BINARY.get_or_init(build_binary)
}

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
    } = Command::new(binary())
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
