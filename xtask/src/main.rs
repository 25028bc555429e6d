//! `cargo xtask`: project tasks run through the `.cargo/config.toml` alias. With no arguments it
//! lists its tasks. It calls cargo through `$CARGO` and the `deictic` program through `cargo run`,
//! so it needs nothing but the Rust toolchain.

use anyhow::{bail, Context, Result};
use std::path::PathBuf;
use std::process::Command;

const TASKS: &[(&str, &str)] = &[
    (
        "reproduce-figures [--quick] [--out DIR] [--threads T]",
        "every experiment of the paper, then figures and report.md (default DIR: results)",
    ),
    (
        "calibrate [--runs N] [--trials N] [--out DIR]",
        "the calibration study of the lion's open readings (docs/reproduction.md)",
    ),
    (
        "check",
        "cargo fmt --check, cargo clippy -D warnings, cargo test --workspace",
    ),
];

/// The experiments of the paper, in report order.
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

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string()))
}

fn run(mut cmd: Command) -> Result<()> {
    let status = cmd
        .status()
        .with_context(|| format!("could not start {cmd:?}"))?;
    if !status.success() {
        bail!("{cmd:?} failed with {status}");
    }
    Ok(())
}

/// The release `deictic` binary built by `reproduce` (in `$CARGO_TARGET_DIR` or the workspace's
/// `target/`), called directly to spare a cargo freshness check per experiment.
fn deictic(args: &[String]) -> Command {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("..")
                .join("target")
        });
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
    let mut out = Vec::new();
    let mut i = 0;
    while i < args.len() {
        let a = &args[i];
        if flags.contains(&a.as_str()) {
            out.push((a.clone(), None));
            i += 1;
        } else if allowed.contains(&a.as_str()) {
            let Some(v) = args.get(i + 1) else {
                eprintln!("error: {a} needs a value");
                std::process::exit(2);
            };
            out.push((a.clone(), Some(v.clone())));
            i += 2;
        } else {
            eprintln!(
                "error: unknown option {a:?}; allowed: {}",
                allowed
                    .iter()
                    .chain(flags)
                    .copied()
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            std::process::exit(2);
        }
    }
    Ok(out)
}

fn reproduce(args: &[String]) -> Result<()> {
    let opts = options(args, &["--out", "--threads"], &["--quick"])?;
    let quick = opts.iter().any(|(k, _)| k == "--quick");
    let out = opts
        .iter()
        .find(|(k, _)| k == "--out")
        .and_then(|(_, v)| v.clone())
        .map_or_else(|| PathBuf::from("results"), PathBuf::from);
    let threads = opts
        .iter()
        .find(|(k, _)| k == "--threads")
        .and_then(|(_, v)| v.clone());
    let start = std::time::Instant::now();
    let mut build = cargo();
    build.args([
        "build",
        "--release",
        "-q",
        "-p",
        "deictic-experiments",
        "--bin",
        "deictic",
    ]);
    run(build)?;
    for name in EXPERIMENTS {
        let mut a = vec![
            "run".to_string(),
            name.to_string(),
            "--out".to_string(),
            out.join(name).display().to_string(),
            "--force".to_string(),
        ];
        if quick {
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
        if let Some(t) = &threads {
            a.extend(["--threads".to_string(), t.clone()]);
        }
        run(deictic(&a))?;
    }
    run(deictic(&["report".to_string(), out.display().to_string()]))?;
    println!(
        "reproduction finished in {:.0} s: open {}",
        start.elapsed().as_secs_f64(),
        out.join("report.md").display()
    );
    Ok(())
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None => {
            println!("cargo xtask TASK\n\ntasks:");
            for (name, about) in TASKS {
                println!("  {name:<55} {about}");
            }
            Ok(())
        }
        Some("reproduce-figures") => reproduce(&args[1..]),
        Some("check") => check(),
        Some("calibrate") => {
            let mut cmd = cargo();
            cmd.args([
                "run",
                "--release",
                "-q",
                "-p",
                "deictic-experiments",
                "--example",
                "calibrate",
                "--",
            ]);
            cmd.args(&args[1..]);
            run(cmd)
        }
        Some(other) => {
            eprintln!("error: unknown task {other:?}; run `cargo xtask` to list the tasks");
            std::process::exit(2);
        }
    }
}
