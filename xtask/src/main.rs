//! `cargo xtask`: project tasks run through the `.cargo/config.toml` alias. With no arguments it
//! lists its tasks. It calls cargo through `$CARGO` and the `deictic` program through `cargo run`,
//! so it needs nothing but the Rust toolchain. A program it runs that fails makes it fail with
//! that program's exit code (2 for bad input), so scripts can tell bad input from a failure.
//! `slurm-test` is the exception: it runs a bash script that needs root and apt-get.

mod calibrate;

use anyhow::{Context, Result};
use std::path::PathBuf;
use std::process::{Command, ExitCode};

const TASKS: &[(&str, &str)] = &[
    (
        "reproduce-figures [--quick] [--out DIR] [--threads T] [--force]",
        "every experiment of the paper (those of claims C4–C10 also at two more master seeds), \
         then figures and report.md (default DIR: results, results-quick with --quick); resumes an interrupted reproduction, \
         --force starts over",
    ),
    (
        "beyond [--quick] [--out DIR] [--threads T] [--force]",
        "the experiments of the paper's Section 6 proposals (noise, tolerant suppression, other \
         perceptual cycles, greedy evaluation, decaying exploration, a teacher) beside `lion`, \
         then report.md with its \"Beyond the paper\" section (docs/beyond.md)",
    ),
    (
        "compare [--quick] [--out DIR] [--threads T] [--force]",
        "plain Q, variance subtraction and the lion beside Sarsa(lambda), windowed Q, the \
         full-state baseline and USM on the three blocks tasks, and the chain-long experiments, \
         at three master seeds (the others into DIR/seed-S/NAME), then report.md with its \
         \"Comparison of learners\" section (docs/compare.md)",
    ),
    (
        "chain-long [--quick] [--out DIR] [--threads T] [--force]",
        "beyond the paper: every learner on a 12-state chain with two aliased pairs, with and \
         without a look that reveals the state, at three master seeds (the others into \
         DIR/seed-S/NAME), then the table of docs/beyond.md (\"The long chain\")",
    ),
    (
        "calibrate [--runs N] [--trials N] [--out DIR]",
        "the calibration study of the lion's open readings (docs/reproduction.md)",
    ),
    (
        "calibrate-figure3 [--runs N] [--trials N] [--seed S] [--out DIR] [--threads T] [--force]",
        "the Figure 3 choice points (docs/model.md sections 4.2, 4.4) with the calibrated lion \
         (docs/reproduction.md)",
    ),
    (
        "identify [--quick] [--out DIR] [--threads T]",
        "the identification study of the unreported Figure 3 choices: exact screen, learning at \
         three seeds, re-calibration, decision at fresh seeds (docs/reproduction.md)",
    ),
    (
        "check",
        "cargo fmt --check, cargo clippy -D warnings, cargo test --workspace",
    ),
    (
        "slurm-test [--runs N] [--trials N] [--shards K]",
        "the cluster path on a one-node Slurm started in a temporary folder (as root; installs \
         slurm and munge with apt-get when missing): docs/cluster.md's sbatch lines, a requeue \
         mid-run, merged files byte-identical to an unsharded run (docs/cluster/slurm-test.sh)",
    ),
];

/// The experiments of the paper, in report order: `deictic_experiments::config::names::PAPER`,
/// named here too because xtask calls the binary and does not link the crates (the test
/// `crates/report/tests/xtask_lists.rs` compares this list and the others below with theirs).
const EXPERIMENTS: &[&str] = &[
    "chain-fixed",
    "chain-free",
    "lion",
    "lion-long",
    "lion-literal",
    "lion-outliers",
    "lion-nquit40",
    "plain-q",
    "variance-subtraction",
    "lion-no-suppression",
    "random",
];

/// The master seeds besides each config's own (1991) at which [`SEEDED_EXPERIMENTS`] are run,
/// into `DIR/seed-S/NAME/`, so that the report's claims C4–C10 pool three seeds.
const EXTRA_SEEDS: &[u64] = &[777, 4242];

/// The experiments claims C4–C10 need (not `lion-long`, whose table stays at one seed, and not
/// the chain, whose claims C1–C3 do not depend on the blocks seeds), run at [`EXTRA_SEEDS`] too:
/// the experiments of the report's claims marked `pooled` (`deictic_report::claims::CLAIMS`).
const SEEDED_EXPERIMENTS: &[&str] = &[
    "lion",
    "random",
    "lion-outliers",
    "lion-nquit40",
    "plain-q",
    "variance-subtraction",
];

/// One `deictic run` of a reproduction: an experiment, at its config's seed or another.
struct Job {
    /// The experiment's name.
    name: String,
    /// `Some(S)` to run it at master seed S (into `seed-S/NAME`), `None` for the config's own.
    seed: Option<u64>,
}

impl Job {
    /// Its result folder under `out`: `out/NAME`, or `out/seed-S/NAME` at another seed (where
    /// `deictic report` looks for the other seeds).
    fn folder(&self, out: &std::path::Path) -> PathBuf {
        match self.seed {
            None => out.join(&self.name),
            Some(s) => out.join(format!("seed-{s}")).join(&self.name),
        }
    }
}

/// Every run of a reproduction, in order: each experiment at its own seed, then the
/// [`SEEDED_EXPERIMENTS`] at each of the [`EXTRA_SEEDS`].
fn jobs() -> Vec<Job> {
    own_then_seeded(EXPERIMENTS, SEEDED_EXPERIMENTS)
}

/// Each experiment of `own` at its config's seed, then each of `seeded` at every one of the
/// [`EXTRA_SEEDS`], in that order.
fn own_then_seeded<S: AsRef<str>>(own: &[S], seeded: &[S]) -> Vec<Job> {
    let job = |name: &S, seed| Job {
        name: name.as_ref().to_string(),
        seed,
    };
    let at_seeds = EXTRA_SEEDS
        .iter()
        .flat_map(|&s| seeded.iter().map(move |name| job(name, Some(s))));
    own.iter()
        .map(|name| job(name, None))
        .chain(at_seeds)
        .collect()
}

/// `cargo run --release -q -p deictic-report --example NAME --`, to which the caller adds the
/// example's arguments.
fn report_example(name: &str) -> Command {
    let mut cmd = cargo();
    cmd.args([
        "run",
        "--release",
        "-q",
        "-p",
        "deictic-report",
        "--example",
        name,
        "--",
    ]);
    cmd
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string()))
}

/// A program run by a task failed; xtask exits with its exit code (1 if it was killed).
#[derive(Debug)]
struct ChildFailed {
    /// The command, for the message.
    command: String,
    /// Its exit code, `None` if a signal ended it.
    code: Option<i32>,
}

impl std::fmt::Display for ChildFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.code {
            Some(c) => write!(f, "{} failed with exit code {c}", self.command),
            None => write!(f, "{} was ended by a signal", self.command),
        }
    }
}

impl std::error::Error for ChildFailed {}

fn run(mut cmd: Command) -> Result<()> {
    let status = cmd
        .status()
        .with_context(|| format!("could not start {cmd:?}"))?;
    if !status.success() {
        return Err(ChildFailed {
            command: format!("{cmd:?}"),
            code: status.code(),
        }
        .into());
    }
    Ok(())
}

/// The exit code for an error: a failed program's own (0 would hide the failure, so 1), else 1.
fn exit_code(e: &anyhow::Error) -> u8 {
    match e.downcast_ref::<ChildFailed>().and_then(|c| c.code) {
        Some(code) => u8::try_from(code).ok().filter(|&c| c != 0).unwrap_or(1),
        None => 1,
    }
}

/// The workspace this xtask was run in: the parent of `CARGO_MANIFEST_DIR` as `cargo xtask` sets
/// it when it runs the tool (so that a build shared between checkouts through `CARGO_TARGET_DIR`
/// still uses the scripts and docs of the checkout it was called from), else the one it was
/// compiled in.
fn workspace_root() -> PathBuf {
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    manifest.join("..")
}

/// Builds the release binary that [`deictic`] runs.
fn build_deictic() -> Result<()> {
    let mut build = cargo();
    build.args([
        "build",
        "--release",
        "-p",
        "deictic-cli",
        "--bin",
        "deictic",
    ]);
    run(build)
}

/// The release `deictic` binary built by [`build_deictic`] (in `$CARGO_TARGET_DIR` or the
/// workspace's `target/`), called directly to spare a cargo freshness check per experiment.
fn deictic(args: &[String]) -> Command {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"));
    let exe = target
        .join("release")
        .join(format!("deictic{}", std::env::consts::EXE_SUFFIX));
    let mut cmd = Command::new(exe);
    cmd.args(args);
    cmd
}

fn check() -> Result<()> {
    let mut fmt = cargo();
    fmt.args(["fmt", "--all", "--check"]);
    run(fmt)?;
    let mut clippy = cargo();
    clippy.args([
        "clippy",
        "--workspace",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ]);
    run(clippy)?;
    let mut test = cargo();
    test.args(["test", "--workspace"]);
    run(test)
}

/// Parses `--flag VALUE` options; refuses unknown ones with exit code 2.
fn options(
    args: &[String],
    allowed: &[&str],
    flags: &[&str],
) -> Result<Vec<(String, Option<String>)>> {
    parse_options(args, allowed, flags).or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    })
}

/// The `--flag VALUE` options (`allowed`) and bare flags (`flags`) of `args`, in order; `Err`
/// names an unknown option or one without its value.
fn parse_options(
    args: &[String],
    allowed: &[&str],
    flags: &[&str],
) -> std::result::Result<Vec<(String, Option<String>)>, String> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < args.len() {
        let a = &args[i];
        if flags.contains(&a.as_str()) {
            out.push((a.clone(), None));
            i += 1;
        } else if allowed.contains(&a.as_str()) {
            let v = args
                .get(i + 1)
                .ok_or_else(|| format!("{a} needs a value"))?;
            out.push((a.clone(), Some(v.clone())));
            i += 2;
        } else {
            let all: Vec<&str> = allowed.iter().chain(flags).copied().collect();
            return Err(format!("unknown option {a:?}; allowed: {}", all.join(", ")));
        }
    }
    Ok(out)
}

/// `slurm-test`: runs `docs/cluster/slurm-test.sh` with the given options (checked here first, so
/// a typo is refused with exit code 2 before anything is installed or started).
fn slurm_test(args: &[String]) -> Result<()> {
    options(args, &["--runs", "--trials", "--shards"], &[])?;
    let script = workspace_root()
        .join("docs")
        .join("cluster")
        .join("slurm-test.sh");
    let mut cmd = Command::new("bash");
    cmd.arg(script).args(args);
    run(cmd)
}

/// The options shared by `reproduce-figures` and `beyond`, and how they run their jobs.
struct Runs {
    /// The task's name, for messages.
    task: &'static str,
    /// `--out` (default [`default_out`]: `results`, `results-quick` with `--quick`).
    out: PathBuf,
    /// `--threads`, passed on.
    threads: Option<String>,
    /// `--quick`: a small scale, for CI.
    quick: bool,
    /// `--force`: start over where a folder holds other results.
    force: bool,
    /// How long building (or checking) the release binary took, in seconds.
    build_s: f64,
    /// When the build was done: the start of the work whose time the closing line gives.
    built: std::time::Instant,
}

/// The folder the tasks write into without `--out`: `results`, or `results-quick` at the quick
/// scale.
fn default_out(quick: bool) -> &'static str {
    if quick {
        "results-quick"
    } else {
        "results"
    }
}

impl Runs {
    /// Parses `[--quick] [--out DIR] [--threads T] [--force]` and builds the release `deictic`
    /// (saying so first: on a fresh clone the build takes a minute or more, and cargo's progress
    /// is shown).
    fn parse(args: &[String], task: &'static str) -> Result<Self> {
        let opts = options(args, &["--out", "--threads"], &["--quick", "--force"])?;
        let value = |key: &str| {
            opts.iter()
                .find(|(k, _)| k == key)
                .and_then(|(_, v)| v.clone())
        };
        let (out, threads) = (value("--out"), value("--threads"));
        eprintln!("{task}: building the release `deictic` (cargo build --release)");
        let start = std::time::Instant::now();
        build_deictic()?;
        let built = std::time::Instant::now();
        let quick = opts.iter().any(|(k, _)| k == "--quick");
        Ok(Runs {
            task,
            // The quick scale has a folder of its own, so that a smoke test never blocks or
            // mixes with the full run's results (or reads as them).
            out: out.map_or_else(|| PathBuf::from(default_out(quick)), PathBuf::from),
            threads,
            quick,
            force: opts.iter().any(|(k, _)| k == "--force"),
            build_s: (built - start).as_secs_f64(),
            built,
        })
    }

    /// The closing line's time: the work since the build, and the build's own time (a check
    /// of a tenth of a second when nothing changed), e.g. `8.6 s after a 52.3 s build`, the work
    /// to a tenth of a second if `tenths`, else to a second.
    fn took(&self, tenths: bool) -> String {
        let work = self.built.elapsed().as_secs_f64();
        let precision = usize::from(tenths);
        format!("{work:.precision$} s after a {:.1} s build", self.build_s)
    }

    /// Runs every job with `deictic run`: with `--threads T` (all the cores without it), up to
    /// T jobs at a time, each on one thread and without a progress bar, the longest first; with
    /// one thread, one after the other. A job's results do not depend on its thread count, and
    /// running whole experiments side by side keeps both cores busy through each one's serial
    /// parts (process start, the decision labels, the compiled world, writing the result folder),
    /// which the runs of one experiment on two threads do not (docs/performance.md, "2026-12-15,
    /// late"). After a failure no new job starts; the first failure is returned.
    fn all(&self, jobs: &[Job]) -> Result<()> {
        let at_once = match &self.threads {
            Some(t) => t.parse::<usize>().unwrap_or(1),
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
        .min(jobs.len());
        if at_once <= 1 {
            for job in jobs {
                self.one(job, self.threads.as_deref(), false)?;
            }
            return Ok(());
        }
        // The longest jobs first and the shortest last, so that no long one ends alone while the
        // other threads idle: lion-long (5000 trials a run, the others 1000), then lion-outliers
        // (its optimal-steps searches), the rest in list order, and last the random agent and the
        // chain's experiments (about a second or less each; docs/performance.md). Only the order
        // of the jobs changes, not what any of them computes.
        let rank = |name: &str| match name {
            "lion-long" => 0,
            "lion-outliers" => 1,
            "random" | "chain-fixed" | "chain-free" => 3,
            _ => 2,
        };
        let mut order: Vec<&Job> = jobs.iter().collect();
        order.sort_by_key(|j| rank(&j.name));
        let next = std::sync::atomic::AtomicUsize::new(0);
        let failed = std::sync::Mutex::new(None);
        std::thread::scope(|scope| {
            for _ in 0..at_once {
                scope.spawn(|| loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    let Some(job) = order.get(i) else { break };
                    if failed.lock().expect("not poisoned").is_some() {
                        break;
                    }
                    if let Err(e) = self.one(job, Some("1"), true) {
                        failed.lock().expect("not poisoned").get_or_insert(e);
                        break;
                    }
                });
            }
        });
        match failed.into_inner().expect("not poisoned") {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// `deictic run` of one job with `--threads threads` (deictic's default without it), without
    /// a progress bar if `quiet`.
    fn one(&self, job: &Job, threads: Option<&str>, quiet: bool) -> Result<()> {
        let (name, folder) = (job.name.as_str(), job.folder(&self.out));
        let mut a = vec![
            "run".to_string(),
            name.to_string(),
            "--out".to_string(),
            folder.display().to_string(),
        ];
        if let Some(s) = job.seed {
            a.extend(["--seed".to_string(), s.to_string()]);
        }
        if self.force {
            a.push("--force".to_string());
        }
        if self.quick {
            // The same experiments at a small scale, for CI: enough runs for CIs, few trials.
            let (runs, trials) = if name.starts_with("chain") {
                ("20", "500")
            } else {
                ("8", "300")
            };
            a.extend([
                "--runs".into(),
                runs.into(),
                "--trials".into(),
                trials.into(),
            ]);
        }
        if let Some(t) = threads {
            a.extend(["--threads".to_string(), t.to_string()]);
        }
        if quiet {
            a.push("--quiet".to_string());
        }
        if let Err(e) = run(deictic(&a)) {
            if exit_code(&e) == 2 && !self.force && folder.exists() {
                eprintln!(
                    "xtask: deictic refused {} (see its message above). If another deictic \
                     process is writing into it, wait for that one. If it holds results or \
                     saved runs of another scale (with or without --quick), config or build, \
                     add --force to this `cargo xtask {}` command to start over \
                     (discarding them), or choose another --out.",
                    folder.display(),
                    self.task
                );
            }
            return Err(e);
        }
        Ok(())
    }

    /// `deictic report DIR`.
    fn report(&self) -> Result<()> {
        let mut report = vec!["report".to_string(), self.out.display().to_string()];
        if let Some(t) = &self.threads {
            report.extend(["--threads".to_string(), t.clone()]);
        }
        run(deictic(&report))
    }
}

/// The experiments of `cargo xtask beyond` (docs/beyond.md), besides `lion`, their reference: the
/// report's `deictic_report::beyond::EXPERIMENTS` list, named here too because xtask calls the
/// binary and does not link the crates.
const BEYOND: &[&str] = &[
    "lion-slip-1",
    "lion-slip-5",
    "lion-tip-5",
    "lion-threshold-slip-1",
    "lion-threshold-slip-5",
    "lion-partial-slip-1",
    "lion-partial-slip-5",
    "lion-jitter",
    "lion-threshold-jitter",
    "lion-partial-jitter",
    "lion-threshold",
    "lion-partial",
    "lion-variable-cycle",
    "lion-single-cycle",
    "lion-evaluated",
    "lion-decaying",
    "lion-teacher",
    "lion-teacher-partial",
];

/// `beyond`: `lion` (if not there yet) and every [`BEYOND`] experiment into `DIR/NAME`, then
/// `deictic report DIR`, whose "Beyond the paper" section reads them. The same folder as
/// `reproduce-figures` by default, so the report has both.
fn beyond(args: &[String]) -> Result<()> {
    let runs = Runs::parse(args, "beyond")?;
    let jobs: Vec<Job> = std::iter::once("lion")
        .chain(BEYOND.iter().copied())
        .map(|name| Job {
            name: name.to_string(),
            seed: None,
        })
        .collect();
    runs.all(&jobs)?;
    runs.report()?;
    println!(
        "beyond the paper: {} experiments in {}: open {} (section \"Beyond the paper\")",
        jobs.len(),
        runs.took(false),
        runs.out.join("report.md").display()
    );
    Ok(())
}

/// The experiments of `cargo xtask compare` (docs/compare.md), in table order: the report's
/// `deictic_report::compare::LEARNERS`, named here too because xtask calls the binary and does
/// not link the crates.
const COMPARE: &[&str] = &[
    "plain-q",
    "variance-subtraction",
    "lion",
    "lion-variable-cycle",
    "sarsa-lambda",
    "windowed-q-2",
    "full-state-q",
    "usm",
];

/// The suffixes of the comparison's experiments on the blocks tasks beyond the paper's
/// (`deictic_experiments::config::OTHER_GOALS`): `lion-green-on-blue` is `lion` with the goal
/// "green-on-blue".
const COMPARE_GOALS: &[&str] = &["green-on-blue", "clear-green-red"];

/// The experiments of `cargo xtask compare`, in order: the [`COMPARE`] experiments on the paper's
/// task, then on each task of [`COMPARE_GOALS`].
fn compare_names() -> Vec<String> {
    let paper = COMPARE.iter().map(|name| name.to_string());
    let others = COMPARE_GOALS
        .iter()
        .flat_map(|goal| COMPARE.iter().map(move |name| format!("{name}-{goal}")));
    paper.chain(others).collect()
}

/// Every run of `cargo xtask compare`, in order: each experiment of [`compare_names`] at its own
/// seed, then each at every one of the [`EXTRA_SEEDS`] (into `DIR/seed-S/NAME`, the folders
/// `reproduce-figures` writes, so the experiments both run are run once), then the long chain's
/// runs ([`chain_long_jobs`], the folders `chain-long` writes).
fn compare_jobs() -> Vec<Job> {
    let names = compare_names();
    let mut jobs = own_then_seeded(&names, &names);
    jobs.extend(chain_long_jobs());
    jobs
}

/// `compare`: every [`COMPARE`] experiment on every blocks task and every [`CHAIN_LONG`]
/// experiment into `DIR/NAME` and, at the other master seeds, into `DIR/seed-S/NAME` (see
/// [`compare_jobs`]; those already there are left alone), then `deictic report DIR`, whose
/// "Comparison of learners" section reads them. The same folder as `reproduce-figures` by
/// default, so the report has both.
fn compare(args: &[String]) -> Result<()> {
    let runs = Runs::parse(args, "compare")?;
    let jobs = compare_jobs();
    runs.all(&jobs)?;
    runs.report()?;
    println!(
        "comparison of learners: {} experiments on {} blocks tasks and {} on the long chain, at {} \
         master seeds, in {}: open {} (section \"Comparison of learners\")",
        COMPARE.len(),
        COMPARE_GOALS.len() + 1,
        CHAIN_LONG.len(),
        EXTRA_SEEDS.len() + 1,
        runs.took(false),
        runs.out.join("report.md").display()
    );
    Ok(())
}

/// The experiments of `cargo xtask chain-long` (docs/beyond.md, "The long chain"), in table
/// order: `deictic_experiments::config::names::CHAIN_LONG`, named here too because xtask calls
/// the binary and does not link the crates.
const CHAIN_LONG: &[&str] = &[
    "chain-long-q",
    "chain-long-q-reveal",
    "chain-long-lion-no-reveal",
    "chain-long-lion",
    "chain-long-variance",
    "chain-long-sarsa",
    "chain-long-windowed",
    "chain-long-usm",
    "chain-long-full-state",
];

/// Every run of `cargo xtask chain-long`: each [`CHAIN_LONG`] experiment at its own seed, then at
/// each of the [`EXTRA_SEEDS`] (into `DIR/seed-S/NAME`).
fn chain_long_jobs() -> Vec<Job> {
    own_then_seeded(CHAIN_LONG, CHAIN_LONG)
}

/// `chain-long`: every [`CHAIN_LONG`] experiment at three master seeds (see
/// [`chain_long_jobs`]), then the table of `deictic-report`'s example `chain_long` on DIR.
fn chain_long(args: &[String]) -> Result<()> {
    let runs = Runs::parse(args, "chain-long")?;
    let jobs = chain_long_jobs();
    runs.all(&jobs)?;
    let mut table = report_example("chain_long");
    table.arg(&runs.out);
    run(table)?;
    println!(
        "the long chain: {} experiments at {} master seeds in {} (docs/beyond.md, \"The long \
         chain\")",
        CHAIN_LONG.len(),
        EXTRA_SEEDS.len() + 1,
        runs.took(false)
    );
    Ok(())
}

/// `reproduce-figures`: each experiment into `DIR/NAME`, then those of claims C4–C10 at the
/// other master seeds into `DIR/seed-S/NAME` (see [`jobs`]), then `deictic report DIR`. Without `--force`, `deictic run` resumes
/// an experiment whose runs are partly saved and leaves a complete one alone, so an interrupted
/// reproduction started again runs only what is missing; a folder of another scale or config (or
/// of other code) is refused by `deictic` with exit code 2, which is passed on with a hint.
fn reproduce(args: &[String]) -> Result<()> {
    let run = Runs::parse(args, "reproduce-figures")?;
    let jobs = jobs();
    run.all(&jobs)?;
    let out = &run.out;
    run.report()?;
    let resources = out.join("resources.json");
    let peak = std::fs::read_to_string(&resources)
        .ok()
        .and_then(|json| top_level_number(&json, "peak_rss_kib"));
    println!(
        "reproduction finished in {} ({} experiment runs: {} at their own seed, {} at each of seeds {}){}: open {}",
        run.took(true),
        jobs.len(),
        EXPERIMENTS.len(),
        SEEDED_EXPERIMENTS.len(),
        EXTRA_SEEDS
            .iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(", "),
        peak.map_or(String::new(), |kib| format!(
            ", peak memory {:.0} MiB ({})",
            kib / 1024.0,
            resources.display()
        )),
        out.join("report.md").display()
    );
    Ok(())
}

/// The number after the last `"key":` in a JSON text (xtask has no JSON parser; the top-level
/// `peak_rss_kib` of `resources.json` is its last field).
fn top_level_number(json: &str, key: &str) -> Option<f64> {
    let at = json.rfind(&format!("\"{key}\":"))? + key.len() + 3;
    let rest = json[at..].trim_start();
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(rest.len());
    rest[..end].parse().ok()
}

fn main() -> ExitCode {
    match task() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit_code(&e))
        }
    }
}

fn task() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None => {
            println!("cargo xtask TASK\n\ntasks:");
            for (name, about) in TASKS {
                println!("  {name:<64} {about}");
            }
            Ok(())
        }
        Some("reproduce-figures") => reproduce(&args[1..]),
        Some("beyond") => beyond(&args[1..]),
        Some("compare") => compare(&args[1..]),
        Some("chain-long") => chain_long(&args[1..]),
        Some("calibrate-figure3") => calibrate::figure3(&args[1..]),
        Some("check") => check(),
        Some("slurm-test") => slurm_test(&args[1..]),
        Some(task @ ("calibrate" | "identify")) => {
            if let Err(e) = check_study_args(task, &args[1..]) {
                eprintln!("error: {e}");
                std::process::exit(2);
            }
            let mut cmd = report_example(task);
            cmd.args(&args[1..]);
            run(cmd)
        }
        Some(other) => {
            eprintln!("error: unknown task {other:?}; run `cargo xtask` to list the tasks");
            std::process::exit(2);
        }
    }
}

/// The options of `cargo xtask calibrate` and `identify`, checked before the study starts: the
/// studies read only their own options, so anything else (a typo, `--help`) would be ignored,
/// and a bad number would fail late, without naming the option. `Err` names what is wrong.
fn check_study_args(task: &str, args: &[String]) -> std::result::Result<(), String> {
    let (allowed, flags): (&[&str], &[&str]) = if task == "calibrate" {
        (&["--runs", "--trials", "--out"], &[])
    } else {
        (&["--out", "--threads"], &["--quick"])
    };
    for (key, value) in parse_options(args, allowed, flags)? {
        if let (Some(v), true) = (&value, key != "--out") {
            if !matches!(v.parse::<u32>(), Ok(n) if n >= 1) {
                return Err(format!("{key} {v:?}: must be a whole number, at least 1"));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    #[test]
    fn the_studies_refuse_unknown_options_and_bad_numbers_before_they_start() {
        let check = |task: &str, args: &[&str]| {
            let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
            super::check_study_args(task, &args)
        };
        assert!(check(
            "calibrate",
            &["--runs", "4", "--trials", "100", "--out", "x"]
        )
        .is_ok());
        assert!(check("identify", &["--quick", "--out", "x", "--threads", "2"]).is_ok());
        let e = check("identify", &["--help"]).unwrap_err();
        assert!(
            e.contains("unknown option \"--help\"") && e.contains("--quick"),
            "{e}"
        );
        let e = check("calibrate", &["--quick"]).unwrap_err();
        assert!(e.contains("unknown option \"--quick\""), "{e}");
        for bad in ["0", "-1", "abc", "4294967296"] {
            let e = check("calibrate", &["--runs", bad]).unwrap_err();
            assert!(e.contains("--runs") && e.contains("at least 1"), "{e}");
        }
        assert!(check("identify", &["--threads"])
            .unwrap_err()
            .contains("needs a value"));
    }

    use super::{
        chain_long_jobs, compare_jobs, compare_names, jobs, top_level_number, CHAIN_LONG, COMPARE,
        COMPARE_GOALS, EXPERIMENTS, EXTRA_SEEDS, SEEDED_EXPERIMENTS,
    };

    #[test]
    fn chain_long_runs_its_experiments_at_three_seeds_and_none_is_in_the_reproduction() {
        let jobs = chain_long_jobs();
        assert_eq!(jobs.len(), CHAIN_LONG.len() * (EXTRA_SEEDS.len() + 1));
        let out = std::path::Path::new("results");
        for (job, name) in jobs.iter().zip(CHAIN_LONG) {
            assert_eq!(job.folder(out), out.join(name));
        }
        assert!(CHAIN_LONG
            .iter()
            .all(|n| !EXPERIMENTS.contains(n) && !COMPARE.contains(n)));
    }

    #[test]
    fn compare_runs_every_learner_at_three_seeds_into_the_reproductions_folders() {
        let jobs = compare_jobs();
        let tasks = COMPARE_GOALS.len() + 1;
        let seeds = EXTRA_SEEDS.len() + 1;
        assert_eq!(
            jobs.len(),
            (tasks * COMPARE.len() + CHAIN_LONG.len()) * seeds
        );
        // The long chain's runs come last, the same folders as `cargo xtask chain-long`'s.
        let chain: Vec<PathBuf> = jobs[tasks * COMPARE.len() * seeds..]
            .iter()
            .map(|j| j.folder(std::path::Path::new("results")))
            .collect();
        let own: Vec<PathBuf> = chain_long_jobs()
            .iter()
            .map(|j| j.folder(std::path::Path::new("results")))
            .collect();
        assert_eq!(chain, own);
        let out = std::path::Path::new("results");
        let names = compare_names();
        assert_eq!(&names[..COMPARE.len()], COMPARE);
        assert_eq!(names[COMPARE.len() + 2], "lion-green-on-blue");
        for (job, name) in jobs.iter().zip(&names) {
            assert_eq!(job.folder(out), out.join(name));
        }
        // The reproduction's seeded runs of plain-q, variance-subtraction and lion are the
        // comparison's: the same folders.
        let reproduction: Vec<PathBuf> = super::jobs().iter().map(|j| j.folder(out)).collect();
        for job in &jobs[names.len()..tasks * COMPARE.len() * seeds] {
            let folder = job.folder(out);
            assert_eq!(
                folder,
                out.join(format!("seed-{}", job.seed.unwrap()))
                    .join(&job.name)
            );
            if SEEDED_EXPERIMENTS.contains(&job.name.as_str()) {
                assert!(reproduction.contains(&folder), "{}", folder.display());
            }
        }
    }

    #[test]
    fn the_other_seeds_run_the_experiments_of_c4_to_c10_into_seed_folders() {
        let jobs = jobs();
        assert_eq!(
            jobs.len(),
            EXPERIMENTS.len() + EXTRA_SEEDS.len() * SEEDED_EXPERIMENTS.len()
        );
        // The experiments at their own seed come first, each in its own folder, as before.
        let out = std::path::Path::new("results");
        for (job, name) in jobs.iter().zip(EXPERIMENTS) {
            assert_eq!((job.name.as_str(), job.seed), (*name, None));
            assert_eq!(job.folder(out), out.join(name));
        }
        let seeded = &jobs[EXPERIMENTS.len()..];
        assert!(seeded
            .iter()
            .all(|j| SEEDED_EXPERIMENTS.contains(&j.name.as_str())
                && EXPERIMENTS.contains(&j.name.as_str())));
        assert!(!seeded
            .iter()
            .any(|j| j.name == "lion-long" || j.name.starts_with("chain")));
        assert_eq!(
            seeded[0].folder(out),
            out.join("seed-777").join("lion"),
            "where deictic report looks for other seeds"
        );
        assert_eq!(seeded.last().unwrap().seed, Some(4242));
    }

    #[test]
    fn the_top_level_peak_is_read_not_an_experiments_or_the_reports() {
        let json = r#"{"experiments": [{"name": "lion", "peak_rss_kib": 5}],
            "report_peak_rss_kib": 7, "peak_rss_kib": 496896}"#;
        assert_eq!(top_level_number(json, "peak_rss_kib"), Some(496896.0));
        assert_eq!(top_level_number("{}", "peak_rss_kib"), None);
    }
}
