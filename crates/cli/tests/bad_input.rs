//! Bad input to the real `deictic` binary (spawned): every refused value gives exit code 2 (or 1
//! where the fault is not in the command: a result or shard folder damaged after it was written), a
//! message on stderr naming the field or argument, the value and what is allowed, nothing on
//! stdout, and no file created or changed (each test snapshots the files and bytes of its folder
//! before and after). README, "The CLI", states the exit codes; docs/reliability.md lists the rules
//! these tests check.
//!
//! Configs are written from `deictic run NAME --dump-config` with one value changed, so the tests
//! follow the dumped format. The good path (results, resume, shards) is tested in
//! interrupt_and_shards.rs and reproduction.rs, not here.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod support;
use support::{deictic, ok};

/// A fresh, empty folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    support::temp_dir("bad-input", name)
}

/// Every file under `dir` with its bytes (empty when `dir` does not exist); folders are listed
/// with no bytes so that a created empty folder counts as a change.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.map(Result::unwrap) {
            let path = e.path();
            if path.is_dir() {
                out.insert(path.clone(), None);
                stack.push(path);
            } else {
                out.insert(path.clone(), Some(std::fs::read(&path).unwrap()));
            }
        }
    }
    out
}

/// What one refused command printed.
struct Refusal {
    stderr: String,
}

/// Runs `deictic args`, and asserts exit code `code`, nothing on stdout, every one of `needles` in
/// stderr, and no change to the files under `watch`.
fn refused(watch: &Path, args: &[&str], code: i32, needles: &[&str]) -> Refusal {
    let before = snapshot(watch);
    let out = deictic().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(
        out.status.code(),
        Some(code),
        "deictic {args:?}: expected exit code {code}; stderr: {stderr}"
    );
    assert!(
        out.stdout.is_empty(),
        "deictic {args:?} printed on stdout: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    for needle in needles {
        assert!(
            stderr.contains(needle),
            "deictic {args:?}: stderr should contain {needle:?}:\n{stderr}"
        );
    }
    assert!(
        !stderr.contains("panicked"),
        "deictic {args:?} panicked: {stderr}"
    );
    let after = snapshot(watch);
    assert!(
        before == after,
        "deictic {args:?} changed files under {}: before {:?}, after {:?}",
        watch.display(),
        before.keys().collect::<Vec<_>>(),
        after.keys().collect::<Vec<_>>()
    );
    Refusal { stderr }
}

fn dump(name: &str) -> String {
    ok(&["run", name, "--dump-config"])
}

/// `text` with the one occurrence of `from` replaced by `to` (asserted to occur exactly once).
fn with(text: &str, from: &str, to: &str) -> String {
    assert_eq!(
        text.matches(from).count(),
        1,
        "{from:?} should occur once in the dumped config:\n{text}"
    );
    text.replacen(from, to, 1)
}

fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Writes `text` as a config in `dir`, runs it with `--out dir/out`, and asserts a refusal naming
/// every one of `needles`, with no result folder created.
fn config_refused(dir: &Path, case: &str, text: &str, needles: &[&str]) {
    let file = dir.join(format!("{case}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join(format!("out-{case}"));
    let r = refused(
        dir,
        &[
            "run",
            path_str(&file),
            "--out",
            path_str(&out),
            "--quiet",
            "--threads",
            "1",
        ],
        2,
        needles,
    );
    assert!(
        r.stderr.contains(&format!("{case}.toml")),
        "the message names the config file: {}",
        r.stderr
    );
    assert!(!out.exists(), "{case}: no result folder");
}

/// One refused config: its case name (the file's name), its text, and what the message names.
type ConfigCase<'a> = (&'a str, String, Vec<&'a str>);

/// [`config_refused`] for each of `cases`, in a fresh folder `folder` removed afterwards.
fn configs_refused(folder: &str, cases: &[ConfigCase]) {
    let d = temp_dir(folder);
    for (case, text, needles) in cases {
        config_refused(&d, case, text, needles);
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn each_out_of_range_field_of_a_config_is_refused_by_name_value_and_range() {
    let lion = dump("lion");
    let cases: Vec<ConfigCase> = vec![
        (
            "runs-0",
            with(&lion, "\nruns = 200\n", "\nruns = 0\n"),
            vec!["runs = 0", "1..=1000000"],
        ),
        (
            "trials-0",
            with(&lion, "\ntrials = 1000\n", "\ntrials = 0\n"),
            vec!["trials = 0", "1..=10000000"],
        ),
        (
            "n-quit-0",
            with(&lion, "\nn_quit = 30\n", "\nn_quit = 0\n"),
            vec!["n_quit = 0", "1..=1000000"],
        ),
        (
            "max-actions-below-n-quit",
            with(&lion, "\nmax_actions = 300\n", "\nmax_actions = 10\n"),
            vec!["max_actions = 10", "n_quit..=", "30..="],
        ),
        (
            "alpha-0",
            with(&lion, "\nalpha = 0.1\n", "\nalpha = 0.0\n"),
            vec!["learner.alpha = 0", "(0, 1]"],
        ),
        (
            "alpha-above-1",
            with(&lion, "\nalpha = 0.1\n", "\nalpha = 1.5\n"),
            vec!["learner.alpha = 1.5", "(0, 1]"],
        ),
        (
            "alpha-prime-above-alpha",
            with(&lion, "\nalpha_prime = 0.05\n", "\nalpha_prime = 0.5\n"),
            vec!["learner.alpha_prime = 0.5", "[0, alpha] = [0, 0.1]"],
        ),
        (
            "gamma-1",
            with(&lion, "\ngamma = 0.95\n", "\ngamma = 1.0\n"),
            vec!["learner.gamma = 1", "[0, 1)"],
        ),
        (
            "p-1.5",
            with(&lion, "\np = 0.9\n", "\np = 1.5\n"),
            vec!["learner.p = 1.5", "[0, 1]"],
        ),
        (
            "p-prime-negative",
            with(&lion, "\np_prime = 0.9\n", "\np_prime = -0.1\n"),
            vec!["learner.p_prime = -0.1", "[0, 1]"],
        ),
        (
            "initial-value-nan",
            with(&lion, "\ninitial_value = 0.0\n", "\ninitial_value = nan\n"),
            vec!["learner.initial_value = NaN", "finite"],
        ),
        (
            "initial-value-huge",
            with(
                &lion,
                "\ninitial_value = 0.0\n",
                "\ninitial_value = -1e300\n",
            ),
            vec!["learner.initial_value = -1e300", "[-1e12, 1e12]"],
        ),
        (
            "cycle-length-above-max-actions",
            with(&lion, "\ncycle_length = 4\n", "\ncycle_length = 1000\n"),
            vec!["learner.cycle_length = 1000", "0..=300"],
        ),
        (
            "cycle-length-above-max-actions-by-its-old-name",
            with(&lion, "\ncycle_length = 4\n", "\nn_perceptual = 1000\n"),
            vec!["learner.cycle_length = 1000", "0..=300"],
        ),
        (
            "threshold-negative",
            with(
                &lion,
                "kind = \"full\"",
                "kind = \"threshold\"\nthreshold = -1.0",
            ),
            vec!["learner.suppression.threshold = -1", ">= 0"],
        ),
        (
            "fraction-2",
            with(
                &lion,
                "kind = \"full\"",
                "kind = \"partial\"\nfraction = 2.0",
            ),
            vec!["learner.suppression.fraction = 2", "[0, 1]"],
        ),
        (
            "goal-reward-0",
            with(&lion, "\ngoal_reward = 5000.0\n", "\ngoal_reward = 0.0\n"),
            vec!["task.goal_reward = 0", "> 0"],
        ),
        (
            "goal-reward-inf",
            with(&lion, "\ngoal_reward = 5000.0\n", "\ngoal_reward = inf\n"),
            vec!["task.goal_reward = inf", "finite"],
        ),
        (
            "n-blocks-0",
            with(&lion, "\nn_blocks = 4\n", "\nn_blocks = 0\n"),
            vec!["task.generator.n_blocks = 0", "1..=10000"],
        ),
        (
            "n-blocks-above-u16",
            with(&lion, "\nn_blocks = 4\n", "\nn_blocks = 70000\n"),
            vec![
                "task.generator.n_blocks = 70000",
                "expected u16 (must be in 1..=10000)",
            ],
        ),
        (
            "name-with-space",
            with(&lion, "name = \"lion\"", "name = \"my lion\""),
            vec!["name = \"my lion\"", "letters, digits"],
        ),
        (
            "seed-negative",
            with(&lion, "\nseed = 1991\n", "\nseed = -5\n"),
            vec!["seed = -5", "0..=9223372036854775807"],
        ),
        (
            "runs-times-trials",
            with(&lion, "\nruns = 200\n", "\nruns = 1000000\n"),
            vec!["trials = 1000", "runs x trials", "<= 10000000"],
        ),
    ];
    configs_refused("fields", &cases);
}

#[test]
fn out_of_range_fields_of_other_learners_and_tasks_are_refused() {
    let variance = dump("variance-subtraction");
    let outliers = dump("lion-outliers");
    let lion = dump("lion");
    let chain = dump("chain-fixed");
    let random = dump("random");
    // An oracle lion needs the exact consistency labels: not on outlier piles, nor on piles of
    // more than 5 blocks; an unknown oracle is refused by name.
    let oracle = |text: &str, mode: &str| {
        with(
            text,
            "\ntruncation = \"bootstrap\"\n",
            &format!("\ntruncation = \"bootstrap\"\noracle = \"{mode}\"\n"),
        )
    };
    let lion6 = with(&lion, "\nn_blocks = 4\n", "\nn_blocks = 6\n");
    // The chain task with the [learner] table of another experiment.
    let chain_with = |other: &str| {
        format!(
            "{}{}",
            &chain[..chain.find("[learner]").unwrap()],
            &other[other.find("[learner]").unwrap()..]
        )
    };
    // Which states are aliased: exactly one of aliased and aliased_pairs, every pair in range,
    // no state in two pairs.
    let pairs = |list: &str| {
        with(
            &chain,
            "\naliased = true\n",
            &format!("\naliased_pairs = {list}\n"),
        )
    };
    let cases: Vec<ConfigCase> = vec![
        (
            "variance-k-negative",
            with(&variance, "\nk = 1.0\n", "\nk = -1.0\n"),
            vec!["learner.k = -1", ">= 0"],
        ),
        (
            "min-outliers-above-max",
            with(&outliers, "\nmin_outliers = 0\n", "\nmin_outliers = 25\n"),
            vec!["task.generator.min_outliers = 25", "max_outliers = 20"],
        ),
        (
            "too-many-outliers",
            with(
                &outliers,
                "\nmax_outliers = 20\n",
                "\nmax_outliers = 20000\n",
            ),
            vec!["task.generator.max_outliers = 20000", "<= 10000"],
        ),
        (
            "oracle-on-outliers",
            oracle(&outliers, "view"),
            vec![
                "learner.oracle = \"view\"",
                "must be \"off\" for this task",
                "at most 5 blocks",
            ],
        ),
        (
            "oracle-on-six-blocks",
            oracle(&lion6, "both"),
            vec!["learner.oracle = \"both\"", "must be \"off\""],
        ),
        (
            "oracle-unknown",
            oracle(&lion, "always"),
            vec!["always", "suppression"],
        ),
        (
            "chain-too-short",
            with(&chain, "\nlength = 7\n", "\nlength = 5\n"),
            vec!["task.length = 5", "6..=255"],
        ),
        // chain-fixed holds its policy at a_r, which only plain Q can.
        (
            "chain-with-lion",
            chain_with(&lion),
            vec!["task.fixed_policy = true", "plain-q", "\"lion\""],
        ),
        (
            "chain-with-random",
            chain_with(&random),
            vec!["learner.kind = \"random\"", "action values", "chain.csv"],
        ),
        (
            "chain-both-aliasings",
            with(
                &chain,
                "\naliased = true\n",
                "\naliased = true\naliased_pairs = [[2, 5]]\n",
            ),
            vec![
                "task.aliased_pairs",
                "either task.aliased or task.aliased_pairs",
            ],
        ),
        (
            "chain-no-aliasing",
            with(&chain, "\naliased = true\n", "\n"),
            vec!["task.aliased = (missing)", "aliased_pairs"],
        ),
        (
            "chain-pair-out-of-range",
            pairs("[[2, 5], [3, 7]]"),
            vec!["task.aliased_pairs[1] = [3, 7]", "a < b < length = 7"],
        ),
        (
            "chain-pair-reversed",
            pairs("[[5, 2]]"),
            vec!["task.aliased_pairs[0] = [5, 2]", "the smaller first"],
        ),
        (
            "chain-state-in-two-pairs",
            pairs("[[2, 5], [1, 5]]"),
            vec![
                "task.aliased_pairs[1] = [1, 5]",
                "s5 is already in task.aliased_pairs[0]",
            ],
        ),
        (
            "chain-pair-not-a-pair",
            pairs("[[2, 5, 6]]"),
            vec!["task.aliased_pairs"],
        ),
        (
            "chain-reveal-not-a-bool",
            with(
                &chain,
                "\nfixed_policy = true\n",
                "\nfixed_policy = true\nreveal = 1\n",
            ),
            vec!["task.reveal = 1", "true or false"],
        ),
        (
            "random-with-alpha",
            with(
                &random,
                "kind = \"random\"",
                "kind = \"random\"\nalpha = 0.3",
            ),
            vec!["learner.alpha", "kind = \"random\"", "unknown field"],
        ),
    ];
    configs_refused("other-fields", &cases);
}

#[test]
fn out_of_range_noise_and_teacher_fields_are_refused() {
    let slip = dump("lion-slip-1");
    let teacher = dump("lion-teacher");
    let threshold = dump("lion-threshold-jitter");
    let cases: Vec<ConfigCase> = vec![
        (
            "slip-above-1",
            with(&slip, "\nslip = 0.01\n", "\nslip = 1.5\n"),
            vec!["task.noise.slip = 1.5", "[0, 1]"],
        ),
        (
            "tip-negative",
            with(&slip, "\nslip = 0.01\n", "\ntip = -0.5\n"),
            vec!["task.noise.tip = -0.5", "[0, 1]"],
        ),
        (
            "jitter-above-1",
            with(&slip, "\nslip = 0.01\n", "\njitter = 2.0\n"),
            vec!["task.noise.jitter = 2", "[0, 1]"],
        ),
        (
            "noise-unknown-field",
            with(&slip, "\nslip = 0.01\n", "\nslip = 0.01\nwobble = 0.1\n"),
            vec!["wobble", "unknown field"],
        ),
        (
            "teacher-reward-negative",
            with(&teacher, "\nreward = 250.0\n", "\nreward = -250.0\n"),
            vec!["task.teacher.reward = -250", ">= 0"],
        ),
        (
            "teacher-reward-inf",
            with(&teacher, "\nreward = 250.0\n", "\nreward = inf\n"),
            vec!["task.teacher.reward = inf", "finite"],
        ),
        (
            "teacher-trials-negative",
            with(&teacher, "\ntrials = 200\n", "\ntrials = -1\n"),
            vec!["task.teacher.trials = -1", "0..=4294967295"],
        ),
        // A teacher needs the exact distances: not on piles of more than 5 blocks.
        (
            "teacher-on-six-blocks",
            with(&teacher, "\nn_blocks = 4\n", "\nn_blocks = 6\n"),
            vec![
                "task.teacher.trials = 200",
                "must be 0 for this task",
                "at most 5 blocks",
            ],
        ),
        (
            "relative-threshold-fraction",
            with(&threshold, "\nfraction = 0.07375\n", "\nfraction = 1.5\n"),
            vec!["learner.suppression.fraction = 1.5", "[0, 1]"],
        ),
    ];
    configs_refused("noise-fields", &cases);
}

#[test]
fn unknown_fields_wrong_types_and_malformed_toml_are_refused_by_name() {
    let lion = dump("lion");
    let chain = dump("chain-free");
    let cases: Vec<ConfigCase> = vec![
        (
            "unknown-top-level",
            with(&lion, "\nseed = 1991\n", "\nseed = 1991\nbogus = 1\n"),
            vec!["bogus", "unknown field", "expected one of"],
        ),
        (
            "unknown-in-learner",
            with(&lion, "\nalpha = 0.1\n", "\nalpha = 0.1\nalfa = 2\n"),
            vec!["learner.alfa = 2", "unknown field `alfa`", "alpha_prime"],
        ),
        (
            "unknown-in-generator",
            with(&lion, "\nn_blocks = 4\n", "\nn_blocks = 4\nblocks = 3\n"),
            vec![
                "task.generator.blocks = 3",
                "unknown field `blocks`",
                "n_blocks",
            ],
        ),
        (
            "ignored-suppression-field",
            with(&lion, "kind = \"full\"", "kind = \"full\"\nthreshold = 0.5"),
            vec!["learner.suppression.threshold = 0.5", "kind = \"full\""],
        ),
        (
            "unknown-variant",
            with(&lion, "kind = \"full\"", "kind = \"sometimes\""),
            vec![
                "learner.suppression.kind = \"sometimes\"",
                "unknown variant",
                "threshold",
            ],
        ),
        (
            "runs-string",
            with(&lion, "\nruns = 200\n", "\nruns = \"ten\"\n"),
            vec!["runs = \"ten\"", "expected u32", "(must be in 1..=1000000)"],
        ),
        (
            "goal-reward-string",
            with(
                &lion,
                "\ngoal_reward = 5000.0\n",
                "\ngoal_reward = \"big\"\n",
            ),
            vec!["task.goal_reward = \"big\"", "expected f64"],
        ),
        (
            "missing-field",
            with(&lion, "\nn_blocks = 4\n", "\n"),
            vec!["task.generator.n_blocks (missing)"],
        ),
        (
            "malformed",
            with(&lion, "\nruns = 200\n", "\nruns = = 200\n"),
            vec!["TOML parse error", "line 3", "runs = = 200"],
        ),
        // Numbers the TOML parser itself refuses, located by the field they sit in.
        (
            "integer-beyond-toml",
            with(&lion, "\nseed = 1991\n", "\nseed = 9223372036854775808\n"),
            vec![
                "seed = 9223372036854775808: number too large",
                "..=9223372036854775807",
            ],
        ),
        (
            "float-beyond-f64",
            with(&lion, "\nalpha = 0.1\n", "\nalpha = 1e400\n"),
            vec![
                "learner.alpha = 1e400: invalid floating-point number",
                "1.8e308",
            ],
        ),
        (
            "table-for-a-name",
            with(
                &lion,
                "\nscan_order = \"left-to-right-top-down\"\n",
                "\nscan_order = { a = 1 }\n",
            ),
            vec![
                "task.perception.scan_order = (a table): unknown variant `a`",
                "right-to-left-bottom-up",
            ],
        ),
        (
            "table-for-a-learner-reading",
            with(&lion, "\nties = \"random\"\n", "\nties = { bogus = 1 }\n"),
            vec![
                "learner.ties = (a table): unknown variant `bogus`",
                "random-once",
            ],
        ),
        (
            "kind-not-a-name",
            with(&lion, "\nkind = \"class-uniform\"\n", "\nkind = 3\n"),
            vec![
                "task.generator.kind = 3: invalid type: integer `3`",
                "a kind is a name, one of `class-uniform`, `unbiased`, `outliers`",
            ],
        ),
        (
            "pair-element-string",
            with(
                &chain,
                "\naliased = true\n",
                "\naliased_pairs = [[2, \"x\"]]\n",
            ),
            vec![
                "task.aliased_pairs = [[2, \"x\"]]",
                "expected u8",
                "0..=255",
            ],
        ),
        (
            "pair-element-beyond-u8",
            with(
                &chain,
                "\naliased = true\n",
                "\naliased_pairs = [[2, 300]]\n",
            ),
            vec![
                "task.aliased_pairs = [[2, 300]]",
                "integer `300`",
                "0..=255",
            ],
        ),
        (
            "pair-element-beyond-toml",
            with(
                &chain,
                "\naliased = true\n",
                "\naliased_pairs = [[2, 99999999999999999999]]\n",
            ),
            vec!["task.aliased_pairs[0][1] = 99999999999999999999: number too large"],
        ),
    ];
    configs_refused("toml", &cases);
}

#[test]
fn unknown_experiments_and_missing_config_files_are_refused() {
    let d = temp_dir("names");
    let out = d.join("out");
    refused(
        &d,
        &["run", "lions", "--out", path_str(&out)],
        2,
        &[
            "\"lions\"",
            "(did you mean \"lion\"?)",
            "known experiments",
            "lion-outliers",
        ],
    );
    // A path whose file is not there (a misspelt extension) is named as a missing file.
    refused(
        &d,
        &["run", "my.tmol", "--out", path_str(&out)],
        2,
        &[
            "unknown experiment \"my.tmol\" and no file of that name",
            "known experiments",
        ],
    );
    let missing = d.join("nofile.toml");
    refused(
        &d,
        &["run", path_str(&missing), "--out", path_str(&out)],
        2,
        &["nofile.toml", "cannot read config"],
    );
    refused(
        &d,
        &["trace", "chain-fixed"],
        2,
        &["chain-fixed", "blocks tasks"],
    );
    refused(
        &d,
        &[
            "trace",
            "chain-fixed",
            "--html",
            path_str(&d.join("t.html")),
        ],
        2,
        &["chain-fixed", "blocks tasks"],
    );
    refused(&d, &["frobnicate"], 2, &["frobnicate"]);
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_trace_page_that_cannot_be_written_names_html_and_leaves_nothing() {
    let d = temp_dir("trace-html");
    let file = d.join("a-file");
    std::fs::write(&file, b"not a folder").unwrap();
    let cases = [
        (d.join("no-such-folder").join("t.html"), "does not exist"),
        (file.join("t.html"), "is not a folder"),
        (d.clone(), "is a folder"),
    ];
    for (path, why) in &cases {
        refused(
            &d,
            &["trace", "lion", "--html", path_str(path)],
            2,
            &["--html", path_str(path), why],
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_numbers_on_the_command_line_name_the_argument_and_the_range() {
    let d = temp_dir("cli-numbers");
    let out = d.join("out");
    let o = path_str(&out);
    let cases: [(&[&str], &[&str]); 11] = [
        (&["--runs", "0"], &["--runs", "'0'", "1..=1000000"]),
        (&["--runs", "-1"], &["--runs", "'-1'", "1..=1000000"]),
        (&["--runs", "ten"], &["--runs", "'ten'", "1..=1000000"]),
        (&["--trials", "0"], &["--trials", "'0'", "1..=10000000"]),
        (&["--threads", "0"], &["--threads", "'0'", "1..=1024"]),
        (
            &["--seed", "18446744073709551615"],
            &["--seed", "0..=9223372036854775807"],
        ),
        (
            &["--runs", "1000", "--trials", "100000"],
            &["runs x trials", "<= 10000000"],
        ),
        (&["--shard", "3/3"], &["--shard", "\"3/3\"", "0 <= I < N"]),
        (&["--shard", "x"], &["--shard", "\"x\"", "I/N"]),
        (&["--shard", "1/0"], &["--shard", "\"1/0\"", "0 <= I < N"]),
        (&["--shard", "-1/2"], &["--shard", "\"-1/2\"", "0 <= I < N"]),
    ];
    for (extra, needles) in cases {
        let args = [&["run", "lion", "--quiet", "--out", o][..], extra].concat();
        refused(&d, &args, 2, needles);
    }
    refused(
        &d,
        &["trace", "lion", "--trial", "1000"],
        2,
        &["--trial 1000", "0..1000"],
    );
    refused(
        &d,
        &["report", o, "--threads", "0"],
        2,
        &["--threads", "'0'", "1..=1024"],
    );
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_piles_and_marker_bindings_are_refused_for_show_and_solve() {
    let d = temp_dir("piles");
    for command in ["show", "solve"] {
        refused(
            &d,
            &[command, "gx b"],
            2,
            &["PILE", "\"gx b\"", "'x'", "r (red)"],
        );
        refused(&d, &[command, ""], 2, &["PILE", "empty pile"]);
        refused(&d, &[command, "rb r"], 2, &["PILE", "no green block"]);
        refused(&d, &[command, "gg r"], 2, &["PILE", "2 green blocks"]);
        // The green block in the hand has its own message, which does not offer g for the hand.
        for pile in ["r hand:g", "hand:g", "rb r hand:g"] {
            let r = refused(
                &d,
                &[command, pile],
                2,
                &[
                    "PILE",
                    "green block is in the hand (hand:g)",
                    "already the goal",
                ],
            );
            assert!(
                !r.stderr.contains("bad hand token") && !r.stderr.contains("one of r, g, b"),
                "{pile}: {}",
                r.stderr
            );
        }
    }
    let huge = format!("{}g", "r".repeat(70_000));
    let r = refused(&d, &["show", &huge], 2, &["PILE", "at most 65535"]);
    assert!(
        r.stderr.len() < 1000,
        "a huge pile is not echoed whole: {} bytes",
        r.stderr.len()
    );
    refused(
        &d,
        &["show", "gr b", "--action", "5:0"],
        2,
        &["--action", "\"5:0\"", "table", "STACK:HEIGHT"],
    );
    refused(
        &d,
        &["show", "gr b", "--attention", "up"],
        2,
        &["--attention", "\"up\"", "STACK:HEIGHT"],
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_consistency_arguments_are_refused() {
    let d = temp_dir("consistency");
    // Configs the blocks analysis cannot enumerate: 7 blocks; a height rule it does not know.
    let big = d.join("big.toml");
    let text = dump("lion").replace("n_blocks = 4", "n_blocks = 7");
    std::fs::write(&big, text).unwrap();
    let bad = d.join("bad.toml");
    let text = dump("lion").replace(
        "attention_stack = \"own-stack\"",
        "attention_stack = \"own-stack\"\nheight = \"tallest\"",
    );
    std::fs::write(&bad, text).unwrap();
    let cases: [(&[&str], &[&str]); 17] = [
        (
            &["maze"],
            &["'maze'", "chain", "chain-transparent", "blocks"],
        ),
        (&["blocks", "--blocks", "0"], &["--blocks", "'0'", "1..=6"]),
        (&["blocks", "--blocks", "7"], &["--blocks", "'7'", "1..=6"]),
        (
            &["chain", "--blocks", "3"],
            &["--blocks", "blocks task only", "\"chain\""],
        ),
        (
            &["chain", "--format", "xml"],
            &["--format", "'xml'", "text", "csv", "summary"],
        ),
        (
            &["chain", "--format", "summary"],
            &["--format", "\"summary\"", "blocks only"],
        ),
        (
            &["chain", "--config", "lion"],
            &["cannot analyse \"lion\"", "needs a `chain` task"],
        ),
        (
            &["chain-transparent", "--config", "chain-fixed"],
            &["--config", "\"chain-transparent\""],
        ),
        (
            &["blocks", "--system", "four-markers"],
            &[
                "--system",
                "'four-markers'",
                "figure3",
                "third-marker",
                "propositional",
            ],
        ),
        (
            &["chain", "--system", "third-marker"],
            &["--system", "blocks task only", "\"chain\""],
        ),
        (
            &["blocks", "--config", "lion-outliers"],
            &[
                "lion-outliers",
                "task.generator.kind",
                "outliers",
                "--outliers K",
                "K from 0 to 2",
                "draws 0 to 20",
            ],
        ),
        // 4 blocks + 3 outliers = 7 blocks, more than the analysis enumerates.
        (
            &["blocks", "--config", "lion-outliers", "--outliers", "3"],
            &[
                "--outliers 3",
                "4 + 3 = 7 blocks",
                "at most 6",
                "K from 0 to 2",
            ],
        ),
        (
            &["blocks", "--config", "lion", "--outliers", "1"],
            &["--outliers", "outliers", "generator"],
        ),
        (&["blocks", "--outliers", "1"], &["--outliers", "--config"]),
        (
            &["blocks", "--config", "chain-fixed"],
            &["task.kind", "blocks"],
        ),
        (
            &["blocks", "--config", path_str(&big)],
            &["task.generator.n_blocks", "1 to 6", "7"],
        ),
        (
            &["blocks", "--config", path_str(&bad)],
            &["height", "tallest", "blocks-above"],
        ),
    ];
    for (extra, needles) in cases {
        let args = [&["consistency"][..], extra].concat();
        refused(&d, &args, 2, needles);
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn consistency_analyses_every_blocks_experiment_config() {
    let names = ok(&["list"]);
    let default = ok(&["consistency", "blocks", "--format", "summary"]);
    let mut analysed = 0;
    // The summary of each goal beyond the paper's, from the first experiment that has it.
    let mut by_goal: std::collections::BTreeMap<String, String> = Default::default();
    for name in names.lines().filter_map(|l| l.split_whitespace().next()) {
        let text = dump(name);
        if !text.contains("kind = \"blocks\"") || text.contains("kind = \"outliers\"") {
            continue;
        }
        let summary = ok(&[
            "consistency",
            "blocks",
            "--config",
            name,
            "--format",
            "summary",
        ]);
        // Every named blocks experiment uses 4 blocks and the default Figure 3 system; those of
        // another goal share that goal's analysis, which is not the paper task's.
        match text.lines().find(|l| l.starts_with("goal = ")) {
            None => assert_eq!(summary, default, "{name}"),
            Some(goal) => {
                assert_ne!(summary, default, "{name}");
                let first = by_goal.entry(goal.to_string()).or_insert(summary.clone());
                assert_eq!(&summary, first, "{name}");
            }
        }
        analysed += 1;
    }
    assert!(analysed >= 6, "only {analysed} blocks experiments analysed");
    assert_eq!(
        by_goal.len(),
        2,
        "both goals beyond the paper's: {by_goal:?}"
    );
    // The outliers experiment, with a chosen number of outliers: piles of 4 + 1 blocks.
    let text = ok(&[
        "consistency",
        "blocks",
        "--config",
        "lion-outliers",
        "--outliers",
        "1",
    ]);
    assert!(text.starts_with("task: blocks, 5 blocks"), "{text}");
    assert_eq!(text, ok(&["consistency", "blocks", "--blocks", "5"]));
    // A config with other choices gives other numbers: leaving the held block out of the
    // peripheral bits splits internal states (more of them), and the text names the choice.
    let d = temp_dir("consistency-config");
    let path = d.join("held.toml");
    let text = dump("lion").replace(
        "attention_stack = \"own-stack\"",
        "attention_stack = \"own-stack\"\nheld_in_scene = false",
    );
    std::fs::write(&path, text).unwrap();
    let out = ok(&["consistency", "blocks", "--config", path.to_str().unwrap()]);
    assert!(out.contains("held_in_scene = false"), "{out}");
    assert!(out.contains("world states (non-terminal): 1582"), "{out}");
    assert!(!out.contains("internal states: 960,"), "{out}");
    let _ = std::fs::remove_dir_all(&d);
}

/// A small finished result folder of experiment `name` (2 runs × `trials` trials at `seed`).
fn small_run(dir: &Path, name: &str, trials: &str, seed: &str) {
    ok(&[
        "run",
        name,
        "--runs",
        "2",
        "--trials",
        trials,
        "--seed",
        seed,
        "--threads",
        "1",
        "--quiet",
        "--out",
        path_str(dir),
    ]);
    assert!(dir.join("manifest.json").is_file());
}

/// Shard `shard` (`I/N`) of `name` at 2 runs of 3 trials into `dir`.
fn small_shard(dir: &Path, name: &str, shard: &str) {
    ok(&[
        "run",
        name,
        "--runs",
        "2",
        "--trials",
        "3",
        "--shard",
        shard,
        "--quiet",
        "--out",
        path_str(dir),
    ]);
    assert!(dir.join("shard.json").is_file());
}

#[test]
fn report_refuses_folders_without_results_and_damaged_results() {
    let d = temp_dir("report");
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    refused(
        &d,
        &["report", path_str(&empty)],
        2,
        &["empty", "no result folders", "manifest.json"],
    );
    refused(
        &d,
        &["report", path_str(&d.join("nowhere"))],
        2,
        &["nowhere", "not a folder"],
    );
    // A shard folder: merge it first.
    let shard = d.join("shard");
    small_shard(&shard, "lion", "0/2");
    refused(
        &d,
        &["report", path_str(&shard)],
        2,
        &["a shard folder, not results", "deictic merge"],
    );
    refused(
        &d,
        &["show", "rg", "--action", "-1:0"],
        2,
        &["--action", "-1:0"],
    );
    // A result folder whose trials.csv was truncated after it was written: the folder argument is
    // right, its content is damaged, so exit code 1, naming the file and the checksum.
    let res = d.join("res");
    small_run(&res, "lion", "3", "1");
    let trials = res.join("trials.csv");
    let bytes = std::fs::read(&trials).unwrap();
    std::fs::write(&trials, &bytes[..bytes.len() / 2]).unwrap();
    refused(
        &d,
        &["report", path_str(&res)],
        1,
        &["trials.csv", "checksum"],
    );
    assert!(!res.join("report.md").exists());
    // A manifest whose config was edited (more trials than trials.csv holds): damage too.
    std::fs::write(&trials, &bytes).unwrap();
    let manifest = std::fs::read_to_string(res.join("manifest.json")).unwrap();
    assert_eq!(manifest.matches("\"trials\": 3,").count(), 1, "{manifest}");
    let edited = manifest.replacen("\"trials\": 3,", "\"trials\": 5,", 1);
    std::fs::write(res.join("manifest.json"), edited).unwrap();
    refused(
        &d,
        &["report", path_str(&res)],
        1,
        &["trials.csv", "6 records", "2 runs × 5 trials = 10"],
    );
    // A manifest that does not parse is damage too.
    std::fs::write(res.join("manifest.json"), "{").unwrap();
    refused(&d, &["report", path_str(&res)], 1, &["manifest.json"]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn report_refuses_seed_folders_that_cannot_be_pooled() {
    let d = temp_dir("report-seeds");
    let res = d.join("res");
    small_run(&res.join("lion"), "lion", "3", "1991");
    let seed_dir = res.join("seed-777");
    let cases: [(&str, &str, &str, &str, &[&str]); 4] = [
        // The config's seed is not the folder's.
        (
            "seed-777",
            "lion",
            "3",
            "4242",
            &["seed-777", "4242", "not the seed 777"],
        ),
        // Another config than the folder's own (trials).
        (
            "seed-777",
            "lion",
            "4",
            "777",
            &["seed-777", "trials (3 vs 4)", "--seed"],
        ),
        // An experiment the folder does not have at its own seed.
        (
            "seed-777",
            "random",
            "3",
            "777",
            &["seed-777", "random", "no counterpart"],
        ),
        // Runs at the folder's own seed would be counted twice.
        ("seed-1991", "lion", "3", "1991", &["seed-1991", "twice"]),
    ];
    for (folder, name, trials, seed, needles) in cases {
        let folder = res.join(folder);
        small_run(&folder.join(name), name, trials, seed);
        refused(&d, &["report", path_str(&res)], 2, needles);
        assert!(!res.join("report.md").exists() && !res.join("lion/fig10.svg").exists());
        std::fs::remove_dir_all(&folder).unwrap();
    }
    let _ = std::fs::remove_dir_all(&seed_dir);
    std::fs::create_dir_all(&seed_dir).unwrap();
    refused(
        &d,
        &["report", path_str(&res)],
        2,
        &["seed-777", "no result folders"],
    );
    std::fs::remove_dir_all(&seed_dir).unwrap();
    std::fs::create_dir_all(res.join("seed-x7")).unwrap();
    refused(&d, &["report", path_str(&res)], 2, &["seed-x7", "seed-S"]);
    std::fs::remove_dir_all(res.join("seed-x7")).unwrap();
    // The same experiment and config at seed 777: pooled.
    small_run(&seed_dir.join("lion"), "lion", "3", "777");
    ok(&["report", path_str(&res)]);
    let report = std::fs::read_to_string(res.join("report.md")).unwrap();
    assert!(report.contains("per seed: 1991 "), "{report}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn merge_refuses_folders_that_are_not_shards_and_damaged_shards() {
    let d = temp_dir("merge");
    let not_shard = d.join("not-shard");
    std::fs::create_dir_all(&not_shard).unwrap();
    let out = d.join("merged");
    refused(
        &d,
        &["merge", path_str(&not_shard), "--out", path_str(&out)],
        2,
        &["not-shard", "not a finished shard folder", "shard.json"],
    );
    // A result folder is not a shard either.
    let res = d.join("res");
    small_run(&res, "lion", "3", "1");
    refused(
        &d,
        &["merge", path_str(&res), "--out", path_str(&out)],
        2,
        &["not a finished shard folder"],
    );
    // Two shards of 2; the second's shard.json damaged: exit code 1, naming the file.
    let shard_of = |name: &str, i: u32, trials: &str| {
        let dir = d.join(name);
        ok(&[
            "run",
            "lion",
            "--runs",
            "2",
            "--trials",
            trials,
            "--quiet",
            "--threads",
            "1",
            "--shard",
            &format!("{i}/2"),
            "--out",
            path_str(&dir),
        ]);
        dir
    };
    let (s0, s1) = (shard_of("s0", 0, "3"), shard_of("s1", 1, "3"));
    let manifest = s1.join("shard.json");
    let good = std::fs::read(&manifest).unwrap();
    std::fs::write(&manifest, &good[..good.len() / 2]).unwrap();
    let (p0, p1) = (path_str(&s0), path_str(&s1));
    refused(
        &d,
        &["merge", p0, p1, "--out", path_str(&out)],
        1,
        &["shard.json", "not a shard manifest"],
    );
    // A saved run removed from a finished shard: damage, exit code 1, naming the chunk.
    std::fs::write(&manifest, &good).unwrap();
    let chunk = s1.join("runs").join("run-000001.csv");
    let chunk_bytes = std::fs::read(&chunk).unwrap();
    std::fs::remove_file(&chunk).unwrap();
    refused(
        &d,
        &["merge", p0, p1, "--out", path_str(&out)],
        1,
        &["run-000001.csv", "missing or incomplete"],
    );
    std::fs::write(&chunk, &chunk_bytes).unwrap();
    // A shard of another config is refused, naming the field that differs.
    let odd = shard_of("odd", 1, "4");
    refused(
        &d,
        &["merge", p0, path_str(&odd), "--out", path_str(&out)],
        2,
        &[
            "odd",
            "a different config from the first shard",
            "trials: 4 here, 3 there",
        ],
    );
    // Merging into a folder holding results of a different config is refused without --force.
    refused(
        &d,
        &["merge", p0, p1, "--out", path_str(&res)],
        2,
        &["--out", "different config", "--force"],
    );
    assert!(!out.exists());
    ok(&["merge", p0, p1, "--out", path_str(&out)]);
    assert!(
        out.join("manifest.json").is_file(),
        "the repaired shards merge"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn out_folders_that_cannot_be_written_are_refused() {
    let d = temp_dir("out-unwritable");
    let file = d.join("a-file");
    std::fs::write(&file, "not a folder").unwrap();
    // A path under a regular file can never be created (even as root).
    let under = file.join("results");
    refused(
        &d,
        &["run", "lion", "--quiet", "--out", path_str(&under)],
        2,
        &["--out", "a-file", "cannot write there"],
    );
    refused(
        &d,
        &["run", "lion", "--quiet", "--out", path_str(&file)],
        2,
        &["--out", "a-file", "is a file"],
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn out_folders_holding_other_results_are_refused_without_force() {
    let d = temp_dir("out-other");
    let res = d.join("res");
    small_run(&res, "lion", "3", "1");
    let args = |seed: &'static str, out: &Path| -> Vec<String> {
        [
            "run", "lion", "--runs", "2", "--trials", "3", "--seed", seed, "--quiet", "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([path_str(out).to_string()])
        .collect()
    };
    let run_refused = |args: Vec<String>, needles: &[&str]| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&d, &args, 2, needles);
    };
    run_refused(args("2", &res), &["--out", "different config", "--force"]);
    // A folder with a manifest.json that cannot be read.
    let broken = d.join("broken");
    std::fs::create_dir_all(&broken).unwrap();
    std::fs::write(broken.join("manifest.json"), "{").unwrap();
    run_refused(
        args("1", &broken),
        &["--out", "manifest.json", "cannot be read", "--force"],
    );
    // A folder that is not a result folder but holds a file a run would overwrite.
    let foreign = d.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("config.toml"), "mine = true\n").unwrap();
    run_refused(
        args("1", &foreign),
        &["--out", "config.toml", "not a result folder", "--force"],
    );
    // A folder with saved runs (a shard) of a different config.
    let partial = d.join("partial");
    small_shard(&partial, "lion", "0/2");
    run_refused(
        args("2", &partial),
        &["saved runs of a different config", "--force"],
    );
    // With --force the other config's results are replaced.
    let mut forced = args("2", &res);
    forced.push("--force".to_string());
    let forced: Vec<&str> = forced.iter().map(String::as_str).collect();
    ok(&forced);
    let manifest = std::fs::read_to_string(res.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"seed\": 2"), "{manifest}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn out_folders_whose_runs_or_shard_a_run_would_destroy_are_refused_without_force() {
    let d = temp_dir("out-in-the-way");
    let random = |out: &Path, extra: &[&str]| -> Vec<String> {
        [
            "run", "random", "--runs", "4", "--trials", "10", "--quiet", "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([path_str(out).to_string()])
        .chain(extra.iter().map(|s| s.to_string()))
        .collect()
    };
    let run_refused = |args: Vec<String>, needles: &[&str]| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&d, &args, 2, needles);
    };
    let run_ok = |args: Vec<String>| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(&args);
    };
    // A runs/ folder of the user's own, which assembling the results would delete.
    let own = d.join("own");
    std::fs::create_dir_all(own.join("runs/notes")).unwrap();
    std::fs::write(own.join("runs/notes/notes.txt"), "precious").unwrap();
    run_refused(
        random(&own, &[]),
        &["own", "runs/ folder that is not saved runs", "--force"],
    );
    // A file named runs where the saved runs go.
    let file = d.join("file");
    std::fs::create_dir_all(&file).unwrap();
    std::fs::write(file.join("runs"), "mine").unwrap();
    run_refused(random(&file, &[]), &["a file named `runs`", "--force"]);
    // A finished shard, and another shard (of the same or another count) sent to its folder.
    let shard = d.join("shard");
    run_ok(random(&shard, &["--shard", "0/2"]));
    for other in ["1/2", "0/3"] {
        run_refused(
            random(&shard, &["--shard", other]),
            &[
                "the finished shard 0/2",
                other,
                "a folder of its own",
                "--force",
            ],
        );
    }
    // An unfinished shard (its shard.json not written yet), and another shard sent to its
    // folder; the shard itself resumes there.
    let unfinished = d.join("unfinished");
    run_ok(random(&unfinished, &["--shard", "0/2"]));
    std::fs::remove_file(unfinished.join("shard.json")).unwrap();
    run_refused(
        random(&unfinished, &["--shard", "1/2"]),
        &[
            "the unfinished shard 0/2",
            "runs/shard",
            "shard 1/2",
            "--force",
        ],
    );
    run_ok(random(&unfinished, &["--shard", "0/2"]));
    assert!(unfinished.join("shard.json").is_file());
    // A shard sent to the assembled results of the experiment.
    let whole = d.join("whole");
    run_ok(random(&whole, &[]));
    run_refused(
        random(&whole, &["--shard", "1/2"]),
        &["the assembled results", "shard 1/2", "--force"],
    );
    // With --force each is discarded and the run done.
    run_ok(random(&own, &["--force"]));
    assert!(!own.join("runs").exists() && own.join("manifest.json").is_file());
    run_ok(random(&file, &["--force"]));
    assert!(file.join("manifest.json").is_file());
    run_ok(random(&shard, &["--shard", "1/2", "--force"]));
    let json = std::fs::read_to_string(shard.join("shard.json")).unwrap();
    assert!(json.contains("\"index\": 1"), "{json}");
    let chunks = std::fs::read_dir(shard.join("runs")).unwrap().count();
    assert_eq!(
        chunks, 5,
        "runs 1 and 3 with config.toml, code.json and shard: {json}"
    );
    // The whole experiment run in a shard's folder takes over its saved runs and is no longer
    // a shard to merge.
    run_ok(random(&shard, &[]));
    assert!(!shard.join("shard.json").exists() && shard.join("manifest.json").is_file());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn saved_runs_of_other_code_are_refused_without_force() {
    let d = temp_dir("other-code");
    let shard = |i: u32, extra: &[&str]| -> Vec<String> {
        let out = d.join(format!("s{i}"));
        let spec = format!("{i}/2");
        [
            "run",
            "lion",
            "--runs",
            "2",
            "--trials",
            "3",
            "--threads",
            "1",
            "--quiet",
            "--shard",
            &spec,
            "--out",
        ]
        .iter()
        .chain([&path_str(&out)])
        .chain(extra)
        .map(|s| s.to_string())
        .collect()
    };
    fn run(args: &[String]) -> Vec<&str> {
        args.iter().map(String::as_str).collect()
    }
    let s0 = shard(0, &[]);
    ok(&run(&s0));
    ok(&run(&shard(1, &[])));
    let code = d.join("s0").join("runs").join("code.json");
    let good = std::fs::read_to_string(&code).unwrap();
    let version = env!("CARGO_PKG_VERSION");
    assert!(
        good.contains(&format!("\"crate_version\": \"{version}\"")),
        "{good}"
    );
    let stamp =
        |v: &str, f: &str| format!("{{\"crate_version\": \"{v}\", \"code_fingerprint\": \"{f}\"}}");
    let fingerprint = good
        .split("\"code_fingerprint\": \"")
        .nth(1)
        .and_then(|t| t.split('"').next())
        .unwrap()
        .to_string();
    // Saved by another version of the crate: resuming is refused, naming both versions.
    std::fs::write(&code, stamp("0.0.0-old", &fingerprint)).unwrap();
    refused(
        &d,
        &run(&s0),
        2,
        &[
            "s0",
            "saved runs of other code",
            "crate version 0.0.0-old saved them, this is",
            version,
            "--force",
        ],
    );
    // The same version, other code: named by its fingerprints.
    std::fs::write(&code, stamp(version, "0123456789abcdef")).unwrap();
    refused(
        &d,
        &run(&s0),
        2,
        &[
            "saved runs of other code",
            "code fingerprint 0123456789abcdef saved them, this build's is",
            &fingerprint,
            "--force",
        ],
    );
    // A shard of other code is not merged either.
    let merged = d.join("merged");
    refused(
        &d,
        &[
            "merge",
            path_str(&d.join("s0")),
            path_str(&d.join("s1")),
            "--out",
            path_str(&merged),
        ],
        2,
        &["s0", "a shard of other code", "0123456789abcdef"],
    );
    // No record of the code at all: saved by a deictic older than the record.
    std::fs::remove_file(&code).unwrap();
    refused(
        &d,
        &run(&s0),
        2,
        &[
            "saved runs of other code",
            "runs/code.json is missing",
            "--force",
        ],
    );
    std::fs::write(&code, "{").unwrap();
    refused(
        &d,
        &run(&s0),
        2,
        &["runs/code.json", "unreadable", "--force"],
    );
    // --force discards them and runs the shard again with this build's stamp.
    ok(&run(&shard(0, &["--force"])));
    assert_eq!(std::fs::read_to_string(&code).unwrap(), good);
    ok(&[
        "merge",
        path_str(&d.join("s0")),
        path_str(&d.join("s1")),
        "--out",
        path_str(&merged),
    ]);
    let manifest = std::fs::read_to_string(merged.join("manifest.json")).unwrap();
    assert!(
        manifest.contains(&format!("\"code_fingerprint\": \"{fingerprint}\"")),
        "{manifest}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn merge_into_another_experiments_saved_runs_and_a_stray_evaluation_csv_are_refused() {
    let d = temp_dir("merge-foreign");
    let (a0, a1, p0) = (d.join("a0"), d.join("a1"), d.join("p0"));
    small_shard(&a0, "lion", "0/2");
    small_shard(&a1, "lion", "1/2");
    small_shard(&p0, "plain-q", "0/2");
    // plain-q's shard would hold lion's results beside its own saved runs.
    refused(
        &d,
        &[
            "merge",
            path_str(&a0),
            path_str(&a1),
            "--out",
            path_str(&p0),
        ],
        2,
        &["--out", "saved runs of a different config", "--force"],
    );
    // With --force plain-q's saved runs and shard.json are discarded, not kept beside.
    ok(&[
        "merge",
        path_str(&a0),
        path_str(&a1),
        "--out",
        path_str(&p0),
        "--force",
    ]);
    assert!(p0.join("manifest.json").is_file());
    assert!(!p0.join("runs").exists() && !p0.join("shard.json").exists());
    // A lion shard of the same config may receive the merge (the shard stays mergeable).
    ok(&[
        "merge",
        path_str(&a0),
        path_str(&a1),
        "--out",
        path_str(&a1),
    ]);
    assert!(a1.join("manifest.json").is_file() && a1.join("shard.json").is_file());
    // A user's evaluation.csv in a folder that is not a result folder is not overwritten.
    let mine = d.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("evaluation.csv"), b"my notes").unwrap();
    refused(
        &d,
        &[
            "run",
            "lion-evaluated",
            "--runs",
            "2",
            "--trials",
            "50",
            "--quiet",
            "--out",
            path_str(&mine),
        ],
        2,
        &["evaluation.csv", "not a result folder", "--force"],
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_folder_another_process_is_writing_into_is_refused() {
    use deictic_experiments::run::FolderLock;
    let d = temp_dir("busy");
    let (busy, s0) = (d.join("busy"), d.join("s0"));
    small_shard(&s0, "lion", "0/1");
    // This test process stands for the other writer: flock conflicts between open files.
    let held = FolderLock::acquire(&busy).unwrap();
    let needles = ["--out", "another deictic process is writing into it"];
    refused(
        &d,
        &[
            "run",
            "lion",
            "--runs",
            "1",
            "--trials",
            "3",
            "--quiet",
            "--out",
            path_str(&busy),
        ],
        2,
        &needles,
    );
    refused(
        &d,
        &["merge", path_str(&s0), "--out", path_str(&busy)],
        2,
        &needles,
    );
    drop(held);
    ok(&["merge", path_str(&s0), "--out", path_str(&busy)]);
    let _ = std::fs::remove_dir_all(&d);
}
