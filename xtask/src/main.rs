//! `cargo xtask`: project tasks run through the `.cargo/config.toml` alias. With no arguments it
//! lists its tasks. It calls cargo through `$CARGO`.

use anyhow::{bail, Context, Result};
use std::process::Command;

const TASKS: &[(&str, &str)] = &[(
    "check",
    "cargo fmt --check, cargo clippy -D warnings, cargo test --workspace",
)];

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string()))
}

fn run(mut cmd: Command) -> Result<()> {
    let status = cmd.status().with_context(|| format!("could not start {cmd:?}"))?;
    if !status.success() {
        bail!("{cmd:?} failed with {status}");
    }
    Ok(())
}

fn check() -> Result<()> {
    let mut fmt = cargo();
    fmt.args(["fmt", "--all", "--check"]);
    run(fmt)?;
    let mut clippy = cargo();
    clippy.args(["clippy", "--workspace", "--all-targets", "--", "-D", "warnings"]);
    run(clippy)?;
    let mut test = cargo();
    test.args(["test", "--workspace"]);
    run(test)
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None => {
            println!("cargo xtask TASK\n\ntasks:");
            for (name, about) in TASKS {
                println!("  {name:<20} {about}");
            }
            Ok(())
        }
        Some("check") => check(),
        Some(other) => {
            eprintln!("error: unknown task {other:?}; run `cargo xtask` to list the tasks");
            std::process::exit(2);
        }
    }
}
