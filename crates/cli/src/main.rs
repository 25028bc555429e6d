//! The `deictic` command-line program: glue over the library crates (README, "The CLI"). Exit
//! codes: 0 success, 2 bad input (with a message naming the argument and what is allowed), 1
//! otherwise.
//!
//! "Bad input" is what the user fixes by changing the command line or the config file: a value out
//! of range, an unknown name, a pile that is not a pile, a folder of the wrong kind (not a result
//! folder, not a shard, holding results of another config, a path that cannot be a folder). Exit
//! code 1 is for what the command did not cause: an I/O failure during the work, a result or
//! shard folder whose files were altered or truncated after they were written (checksums), an
//! interrupt. Every bad value is refused before anything is written. docs/reliability.md has the
//! list. This program holds no experiment logic.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use deictic_blocks::{parse_green_task_pile, BlockId, BlocksTask, Goal, Object, Scene};
use deictic_experiments::config::{MAX_RUNS, MAX_SEED, MAX_TRIALS};
use deictic_experiments::consistency::System;
use deictic_experiments::{config, output, run, runner};
use deictic_perception::{
    green_task_plan, view, Bindings, Embodied, Environment, Figure3, Figure3Config, SensoryMotor,
};
use deictic_report::report;

mod consistency;
mod progress;
mod trace;
use std::path::PathBuf;
use std::process::ExitCode;

/// Learning to perceive and act: the deictic blocks world of Whitehead & Ballard (1991).
#[derive(Parser)]
#[command(name = "deictic", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Draw a pile with its markers and decode the 20 input bits of Figure 3.
    Show {
        /// The pile: stacks separated by spaces, each bottom to top in r, g, b (e.g. "gr b").
        pile: String,
        /// Bind the action marker (+): `table`, or STACK:HEIGHT (0-based, left to right, bottom up).
        #[arg(long, default_value = "table", allow_hyphen_values = true)]
        action: String,
        /// Bind the attention marker (*): `table`, or STACK:HEIGHT.
        #[arg(long, default_value = "table", allow_hyphen_values = true)]
        attention: String,
    },
    /// Print a shortest overt-action plan that gets the green block in hand; the last line is
    /// optimal_steps=N.
    Solve {
        /// The pile: stacks separated by spaces, each bottom to top in r, g, b (e.g. "gr b").
        pile: String,
        /// Most (pile, marker bindings) states the search may keep, 1 to 50000000; each takes
        /// up to about 1.3 KB on a pile of 20 blocks, so the default needs up to 6.5 GB.
        #[arg(long, default_value_t = 5_000_000, allow_negative_numbers = true, value_parser = parse_max_states)]
        max_states: usize,
    },
    /// List the named experiments, one a line, with a one-line description.
    List,
    /// Run an experiment (a name from `deictic list`, or a TOML config file).
    Run(RunArgs),
    /// Join the shard folders of one experiment into one result folder, identical to an unsharded run.
    Merge {
        /// Shard folders written by `deictic run --shard I/N`.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Result folder (default: results/NAME).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Overwrite a result folder that holds results or saved runs of a different config.
        #[arg(long)]
        force: bool,
    },
    /// Write figures (SVG) and report.md for a result folder, or for a folder of result folders
    /// (claims C4–C10 then pooled with the same experiments at other seeds in its `seed-S/NAME/`).
    Report {
        /// A result folder (with manifest.json), or a folder holding several.
        dir: PathBuf,
        /// Worker threads (default: all cores). The report does not depend on it.
        #[arg(long, allow_negative_numbers = true, value_parser = parse_threads)]
        threads: Option<usize>,
    },
    /// The exact consistency analysis of Section 3 for a task: `chain` or `blocks`.
    Consistency {
        /// The task to analyse.
        #[arg(value_enum)]
        task: AnalysedTask,
        /// Blocks in the pile (blocks task only), 1 to 6 [default: 4].
        #[arg(long, allow_negative_numbers = true, value_parser = parse_blocks)]
        blocks: Option<u16>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = consistency::Format::Text)]
        format: consistency::Format,
        /// Analyse the task of this experiment (a named experiment or a TOML config): for `blocks`
        /// a blocks task of 1 to 6 blocks, no outliers, with its Figure 3 choices, instead of
        /// `--blocks` with the default choices (values, such as the CSV's `ideal_value`, at
        /// gamma 0.9 whatever its learner's: which decisions are consistent does not depend on
        /// it); for `chain` a chain task, with its length, aliased
        /// pairs and look, at its learner's gamma, instead of the paper's chain.
        #[arg(long, conflicts_with = "blocks")]
        config: Option<String>,
        /// With `--config` and an `outliers` generator: analyse piles of n_blocks + K blocks (every
        /// pile of that size, a superset of the generator's piles with K outliers).
        #[arg(long, requires = "config", allow_negative_numbers = true, value_parser = parse_outliers)]
        outliers: Option<u32>,
        /// The sensory-motor system to analyse (blocks task only; default `figure3`): the paper's
        /// Figure 3 system, Figure 3 plus a second attention marker, or the propositional view of
        /// the whole world state.
        #[arg(long, value_enum)]
        system: Option<consistency::SystemChoice>,
    },
    /// Run one trial step by step and print the views, decisions, lions and suppressions.
    Trace {
        /// A named experiment or a TOML config with a blocks task.
        experiment: String,
        /// Master seed (default: the config's, 1991 for the named experiments).
        #[arg(long, allow_negative_numbers = true, value_parser = parse_seed)]
        seed: Option<u64>,
        /// Trials to train before the traced one (the traced trial is number K, 0-based; below
        /// the config's trials).
        #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = parse_trial)]
        trial: u32,
        /// Write the trace as one self-contained HTML page that steps through the trial (the
        /// pile with both markers, the 20 bits, views, lions, updates) instead of printing it.
        #[arg(long, value_name = "FILE")]
        html: Option<PathBuf>,
    },
}

/// The tasks `deictic consistency` analyses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum AnalysedTask {
    /// The chain of Figure 5 through the aliased perception (s2 and s5 seen alike).
    Chain,
    /// The same chain, every state seen as itself.
    ChainTransparent,
    /// The blocks task of Section 5 with the Figure 3 system.
    Blocks,
}

#[derive(clap::Args)]
struct RunArgs {
    /// A named experiment or a TOML config file.
    experiment: String,
    /// Number of runs (overrides the config).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_runs)]
    runs: Option<u32>,
    /// Trials per run (overrides the config).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_trials)]
    trials: Option<u32>,
    /// Master seed (overrides the config).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_seed)]
    seed: Option<u64>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, allow_negative_numbers = true, value_parser = parse_threads)]
    threads: Option<usize>,
    /// Result folder (default: results/NAME).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the config as TOML and exit, without running.
    #[arg(long)]
    dump_config: bool,
    /// Run again over a result folder that is complete, or overwrite one that holds results or
    /// saved runs of a different config (or anything else in the way). A finished shard of this
    /// config keeps its saved runs (remove its folder to run it again).
    #[arg(long)]
    force: bool,
    /// No progress bar, and no `next:` hint after the run (for scripts, such as `cargo xtask`).
    #[arg(long)]
    quiet: bool,
    /// Run only shard I of N (the runs r with r % N == I); join shards with `deictic merge`.
    #[arg(long, value_name = "I/N", allow_hyphen_values = true)]
    shard: Option<String>,
}

/// Most worker threads accepted by `--threads`.
const MAX_THREADS: u64 = 1024;

/// An integer in `lo..=hi`, for clap: a bad value is refused with clap's message naming the
/// argument and the value, followed by this range (exit code 2).
fn parse_in(text: &str, lo: u64, hi: u64) -> Result<u64, String> {
    match text.trim().parse::<u64>() {
        Ok(n) if (lo..=hi).contains(&n) => Ok(n),
        _ => Err(format!("must be an integer in {lo}..={hi}")),
    }
}

fn parse_runs(text: &str) -> Result<u32, String> {
    parse_in(text, 1, MAX_RUNS as u64).map(|n| n as u32)
}

fn parse_trials(text: &str) -> Result<u32, String> {
    parse_in(text, 1, MAX_TRIALS as u64).map(|n| n as u32)
}

fn parse_trial(text: &str) -> Result<u32, String> {
    parse_in(text, 0, MAX_TRIALS as u64 - 1).map(|n| n as u32)
}

fn parse_seed(text: &str) -> Result<u64, String> {
    parse_in(text, 0, MAX_SEED)
}

fn parse_threads(text: &str) -> Result<usize, String> {
    parse_in(text, 1, MAX_THREADS).map(|n| n as usize)
}

fn parse_blocks(text: &str) -> Result<u16, String> {
    parse_in(text, 1, consistency::MAX_BLOCKS as u64).map(|n| n as u16)
}

/// Most states `solve --max-states` allows.
const MAX_SEARCH_STATES: u64 = 50_000_000;

fn parse_max_states(text: &str) -> Result<usize, String> {
    parse_in(text, 1, MAX_SEARCH_STATES).map(|n| n as usize)
}

fn parse_outliers(text: &str) -> Result<u32, String> {
    parse_in(text, 0, consistency::MAX_BLOCKS as u64).map(|n| n as u32)
}

/// Writes to stdout; a closed pipe (e.g. `deictic ... | head`) ends the program quietly.
fn write_stdout(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: writing to stdout: {e}");
        std::process::exit(1);
    }
}

/// `println!` to stdout through [`write_stdout`].
macro_rules! say {
    ($($arg:tt)*) => { write_stdout(&format!("{}\n", format!($($arg)*))) };
}

/// `print!` to stdout through [`write_stdout`].
macro_rules! say_raw {
    ($($arg:tt)*) => { write_stdout(&format!($($arg)*)) };
}

/// A user error: printed with its message, exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct BadInput(String);

/// `text` quoted for a message, cut to its first 60 characters (a pile can be 65535 letters).
fn quote_short(text: &str) -> String {
    if text.chars().count() > 60 {
        let head: String = text.chars().take(60).collect();
        format!("{head:?}... ({} characters)", text.chars().count())
    } else {
        format!("{text:?}")
    }
}

fn parse_pile_arg(text: &str) -> Result<Scene> {
    parse_green_task_pile(text)
        .map_err(|e| BadInput(format!("invalid PILE {}: {e}", quote_short(text))).into())
}

fn parse_object(scene: &Scene, flag: &str, text: &str) -> Result<Object> {
    if text == "table" {
        return Ok(Object::Table);
    }
    let bad = || {
        BadInput(format!(
            "invalid --{flag} {}: allowed are `table` or STACK:HEIGHT naming a block of the pile \
             (0-based; this pile has {} stack{})",
            quote_short(text),
            scene.stacks().len(),
            if scene.stacks().len() == 1 { "" } else { "s" }
        ))
    };
    let (s, h) = text.split_once(':').ok_or_else(bad)?;
    let (s, h): (usize, usize) = (s.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    let block: BlockId = *scene
        .stacks()
        .get(s)
        .and_then(|stack| stack.get(h))
        .ok_or_else(bad)?;
    Ok(Object::Block(block))
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Show {
            pile,
            action,
            attention,
        } => {
            let scene = parse_pile_arg(&pile)?;
            let bindings = Bindings {
                action: parse_object(&scene, "action", &action)?,
                attention: parse_object(&scene, "attention", &attention)?,
            };
            say_raw!("{}", view::show(&scene, &bindings));
        }
        Command::Solve { pile, max_states } => {
            let scene = parse_pile_arg(&pile)?;
            let task = BlocksTask::default();
            let sm = Figure3::default();
            let plan = green_task_plan(&task, &sm, &scene, max_states).map_err(|e| match e {
                deictic_perception::PlanError::TooLarge(_) => {
                    anyhow::anyhow!("{e}; --max-states N raises the limit ({max_states} now)")
                }
                other => other.into(),
            })?;
            let mut env = Embodied::new(task, sm, scene);
            let mut rng = <rand_pcg::Pcg64Mcg as rand::SeedableRng>::seed_from_u64(0);
            say!("start: {}", env.state());
            say_raw!("{}", view::draw_scene(env.state(), env.config()));
            for (i, &a) in plan.actions.iter().enumerate() {
                env.act(a, &mut rng);
                say!(
                    "step {}: {:<18} -> {}",
                    i + 1,
                    env.sensory_motor().action_name(a),
                    env.state()
                );
            }
            say!("optimal_steps={}", plan.steps());
        }
        Command::List => {
            for c in config::named_experiments() {
                say!("{:<22} {}", c.name, c.description);
            }
        }
        Command::Run(args) => run_experiment(args)?,
        Command::Merge { dirs, out, force } => {
            for d in &dirs {
                if !d.join("shard.json").is_file() {
                    return Err(BadInput(format!(
                        "{}: not a finished shard folder (no shard.json); write shards with `deictic run NAME --shard I/N --out DIR`",
                        d.display()
                    ))
                    .into());
                }
            }
            let first_path = dirs[0].join("shard.json");
            // shard.json exists (checked above): failing to read it is damage, not bad input.
            let first: run::ShardManifest = serde_json::from_str(
                &std::fs::read_to_string(&first_path)
                    .map_err(|e| anyhow::anyhow!("{}: {e}", first_path.display()))?,
            )
            .map_err(|e| {
                anyhow::anyhow!(
                    "{}: not a shard manifest ({e}); the shard folder is damaged: run that shard again",
                    first_path.display()
                )
            })?;
            let defaulted = out.is_none();
            let out = out.unwrap_or_else(|| PathBuf::from("results").join(&first.config.name));
            check_out_folder(&out, &first.config, force, defaulted)?;
            let manifest = run::merge_with(&dirs, &out, force).map_err(|e| match e {
                run::RunError::Merge(m) => anyhow::Error::from(BadInput(m)),
                e @ run::RunError::Busy(_) => busy(e),
                other => anyhow::Error::from(other),
            })?;
            eprintln!(
                "{}: merged {} shards ({} runs) into {}",
                manifest.name,
                dirs.len(),
                manifest.config.runs,
                out.display()
            );
            eprintln!("next: deictic report {}", out.display());
        }
        Command::Report { dir, threads } => {
            let pool = runner::thread_pool(threads_or_all_cores(threads))
                .context("starting the report's threads")?;
            let written = pool
                .install(|| report::report_dir(&dir))
                .map_err(|e| match e {
                    report::ReportError::Input(m) => anyhow::Error::from(BadInput(m)),
                    other => anyhow::Error::from(other),
                })?;
            for path in written {
                say!("wrote {}", path.display());
            }
        }
        Command::Consistency {
            task,
            blocks,
            format,
            config,
            outliers,
            system,
        } => {
            if format == consistency::Format::Summary && task != AnalysedTask::Blocks {
                return Err(BadInput(
                    "invalid --format \"summary\": one row of counts, blocks only; \
                     allowed here are `text` and `csv`"
                        .to_string(),
                )
                .into());
            }
            let task_name = task
                .to_possible_value()
                .expect("no skipped variants")
                .get_name()
                .to_string();
            if config.is_some() && task == AnalysedTask::ChainTransparent {
                return Err(BadInput(format!(
                    "--config applies to the tasks \"blocks\" and \"chain\", not to \"{task_name}\""
                ))
                .into());
            }
            if outliers.is_some() && task != AnalysedTask::Blocks {
                return Err(
                    BadInput("--outliers applies to the blocks task only".to_string()).into(),
                );
            }
            for (flag, given) in [
                ("--blocks", blocks.is_some()),
                ("--system", system.is_some()),
            ] {
                if given && task != AnalysedTask::Blocks {
                    return Err(BadInput(format!(
                        "{flag} applies to the blocks task only, not to \"{task_name}\""
                    ))
                    .into());
                }
            }
            let blocks = blocks.unwrap_or(4);
            let system = system.map_or(System::Figure3, consistency::SystemChoice::system);
            let text = match (task, config) {
                (AnalysedTask::Chain, Some(name)) => {
                    let c = load_config(&name)?;
                    consistency::chain_config(format, &c)
                        .map_err(|e| BadInput(format!("cannot analyse {name:?}: {e}")))?
                }
                (AnalysedTask::Chain, None) => consistency::chain(format, true),
                (AnalysedTask::ChainTransparent, _) => consistency::chain(format, false),
                (AnalysedTask::Blocks, Some(name)) => {
                    let c = load_config(&name)?;
                    let (n, perception, goal) = consistency::analysable(&c, outliers)
                        .map_err(|e| BadInput(format!("cannot analyse {name:?}: {e}")))?;
                    consistency::blocks_for(system, format, n, perception, goal)
                }
                (AnalysedTask::Blocks, None) if system == System::Figure3 => {
                    consistency::blocks(format, blocks)
                }
                (AnalysedTask::Blocks, None) => consistency::blocks_for(
                    system,
                    format,
                    blocks,
                    Figure3Config::default(),
                    Goal::HoldGreen,
                ),
            };
            say_raw!("{text}");
        }
        Command::Trace {
            experiment,
            seed,
            trial,
            html,
        } => {
            let mut config = load_config(&experiment)?;
            if let Some(seed) = seed {
                config.seed = seed;
            }
            let config = config
                .check()
                .map_err(|e| BadInput(format!("invalid option: {e}")))?;
            if trial >= config.trials {
                return Err(BadInput(format!(
                    "invalid --trial {trial}: must be in 0..{} (below the trials per run of {})",
                    config.trials, config.name
                ))
                .into());
            }
            let traced = trace::record(&config, trial).map_err(BadInput)?;
            match html {
                Some(path) => {
                    trace::write_html(&traced, &path).map_err(BadInput)?;
                    say!("wrote {}", path.display());
                }
                None => say_raw!("{}", trace::render_text(&traced)),
            }
        }
    }
    Ok(())
}

fn load_config(experiment: &str) -> Result<config::ExperimentConfig> {
    let path = std::path::Path::new(experiment);
    if experiment.ends_with(".toml") || path.is_file() {
        let text = std::fs::read_to_string(path)
            .map_err(|e| BadInput(format!("cannot read config {experiment:?}: {e}")))?;
        config::ExperimentConfig::from_toml(&text)
            .map_err(|e| BadInput(format!("invalid config {experiment:?}: {e}")).into())
    } else {
        config::named(experiment).map_err(|_| {
            let names: Vec<String> = config::named_experiments()
                .into_iter()
                .map(|c| c.name)
                .collect();
            // A path (a folder in it) names a file that is not there; otherwise it is a name,
            // perhaps mistyped, or a file name with a mistyped extension.
            let why = if experiment.contains(['/', '\\']) {
                format!(
                    "no file {experiment:?} and no named experiment of that name; `deictic \
                     list` names the experiments"
                )
            } else {
                let file = if experiment.contains('.') {
                    " and no file of that name"
                } else {
                    ""
                };
                match closest(experiment, &names) {
                    Some(near) => format!(
                        "unknown experiment {experiment:?}{file} (did you mean {near:?}?); known \
                         experiments: {}",
                        names.join(", ")
                    ),
                    None => format!(
                        "unknown experiment {experiment:?}{file}; known experiments: {}",
                        names.join(", ")
                    ),
                }
            };
            BadInput(why).into()
        })
    }
}

/// The name of `names` nearest to `typed` (at most 2 edits: a letter left out, added, changed or
/// two swapped), for a "did you mean" hint; `None` if none is that near.
fn closest<'a>(typed: &str, names: &'a [String]) -> Option<&'a str> {
    let distance = |a: &str, b: &str| -> usize {
        // Optimal string alignment distance (Levenshtein with adjacent swaps).
        let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
        let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
        for (i, row) in d.iter_mut().enumerate() {
            row[0] = i;
        }
        for (j, cell) in d[0].iter_mut().enumerate() {
            *cell = j;
        }
        for i in 1..=a.len() {
            for j in 1..=b.len() {
                let cost = usize::from(a[i - 1] != b[j - 1]);
                d[i][j] = (d[i - 1][j] + 1)
                    .min(d[i][j - 1] + 1)
                    .min(d[i - 1][j - 1] + cost);
                if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                    d[i][j] = d[i][j].min(d[i - 2][j - 2] + 1);
                }
            }
        }
        d[a.len()][b.len()]
    };
    names
        .iter()
        .map(|n| (distance(typed, n), n.as_str()))
        .filter(|&(d, _)| d <= 2)
        .min_by_key(|&(d, _)| d)
        .map(|(_, n)| n)
}

/// The `--out` error of a folder another process is writing into ([`run::RunError::Busy`]).
fn busy(e: run::RunError) -> anyhow::Error {
    BadInput(format!("--out {e}")).into()
}

/// Refuses (exit code 2) an `--out` folder that results of `config` must not be written to without
/// `--force`: a path that is not a folder, a folder whose manifest.json cannot be read or holds
/// another config, or a folder that holds result-named files but is no result folder (no
/// manifest.json, no saved runs). Returns whether it already holds the complete results of
/// `config`.
fn check_out_folder(
    out: &std::path::Path,
    config: &config::ExperimentConfig,
    force: bool,
    defaulted: bool,
) -> Result<bool> {
    // A user who gave no --out is told which folder it was.
    let label = if defaulted {
        format!("{} (the default, results/NAME)", out.display())
    } else {
        out.display().to_string()
    };
    let refuse = |why: String| -> Result<bool> {
        Err(BadInput(format!(
            "--out {label}: {why}; choose another folder or pass --force (which replaces them)"
        ))
        .into())
    };
    if out.exists() && !out.is_dir() {
        return Err(BadInput(format!(
            "--out {}: is a file, not a folder; choose another path",
            out.display()
        ))
        .into());
    }
    // What the folder holds now says nothing while another process writes into it.
    if run::FolderLock::is_held(out) {
        return Err(busy(run::RunError::Busy(out.to_path_buf())));
    }
    if out.join("manifest.json").exists() {
        return match output::read_manifest(out) {
            Ok(existing) if existing.config == *config => {
                match run::results_code_mismatch(&existing) {
                    None => Ok(true),
                    Some(_) if force => Ok(false),
                    Some(why) => refuse(why),
                }
            }
            Ok(_) if force => Ok(false),
            Ok(existing) => refuse(format!(
                "holds results of a different config ({})",
                config_difference(&existing.config, config)
            )),
            Err(_) if force => Ok(false),
            Err(e) => refuse(format!("holds a manifest.json that cannot be read ({e})")),
        };
    }
    let saved_config = out.join("runs").join("config.toml");
    let saved_runs = saved_config.is_file();
    // Saved runs (a shard, an interrupted run) of another config: `run` would refuse to resume
    // them, and `merge` must not write its results beside them either.
    if saved_runs && !force && std::fs::read_to_string(&saved_config).ok() != config.to_toml().ok()
    {
        return refuse("holds saved runs of a different config (runs/config.toml)".to_string());
    }
    // Files a result folder holds, besides `manifest.json` and `runs/`.
    let mut result_files = std::iter::once("config.toml").chain(output::DATA_FILES);
    if let Some(name) = result_files.find(|f| out.join(f).exists()) {
        if !saved_runs && !force {
            return refuse(format!(
                "holds {name} but is not a result folder (no manifest.json, no saved runs), \
                 and it would be overwritten"
            ));
        }
    }
    Ok(false)
}

/// The first field in which the config of results `there` differs from the config asked for,
/// e.g. `runs: 200 there, 3 asked`.
fn config_difference(there: &config::ExperimentConfig, asked: &config::ExperimentConfig) -> String {
    match there.first_difference(asked) {
        Some((field, x, y)) => format!("{field}: {x} there, {y} asked"),
        None => "no field differs".to_string(),
    }
}

/// `--threads`, or every core when it is not given.
fn threads_or_all_cores(threads: Option<usize>) -> usize {
    threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

fn run_experiment(args: RunArgs) -> Result<()> {
    let mut config = load_config(&args.experiment)?;
    if let Some(r) = args.runs {
        config.runs = r;
    }
    if let Some(t) = args.trials {
        config.trials = t;
    }
    if let Some(s) = args.seed {
        config.seed = s;
    }
    let config = config
        .check()
        .map_err(|e| BadInput(format!("invalid option: {e}")))?;
    if args.dump_config {
        say_raw!("{}", config.to_toml());
        return Ok(());
    }
    let threads = threads_or_all_cores(args.threads);
    let defaulted = args.out.is_none();
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("results").join(&config.name));
    let shard = args
        .shard
        .as_deref()
        .map(run::Shard::parse)
        .transpose()
        .map_err(BadInput)?;
    if let Some(s) = shard.filter(|s| s.runs(config.runs).is_empty()) {
        // Not an error: an array of more tasks than runs is a valid way to split an experiment,
        // and merge accepts the empty shards; but a mistyped I/N should not pass unnoticed.
        eprintln!(
            "{}: shard {s} holds none of the {} run{} (run r goes to shard r % {}); it saves no runs",
            config.name,
            config.runs,
            if config.runs == 1 { "" } else { "s" },
            s.count
        );
    }
    let complete = check_out_folder(&out, &config, args.force, defaulted)?;
    if complete && !args.force && shard.is_none() {
        eprintln!(
            "{}: results in {} are complete for this config; nothing to do (pass --force to run again)",
            config.name,
            out.display()
        );
        return Ok(());
    }
    std::fs::create_dir_all(&out)
        .and_then(|_| {
            let probe = out.join(".write-test");
            std::fs::write(&probe, b"")?;
            std::fs::remove_file(&probe)
        })
        .map_err(|e| BadInput(format!("--out {}: cannot write there: {e}", out.display())))?;
    let options = run::RunOptions {
        threads,
        shard,
        force: args.force,
        ..run::RunOptions::default()
    };
    let result =
        progress::run_with_bar(&config, &out, options, !args.quiet).map_err(|e| match e {
            run::RunError::OtherConfig(_) | run::RunError::Occupied(_) => {
                anyhow::Error::from(BadInput(e.to_string()))
            }
            e @ run::RunError::Busy(_) => busy(e),
            other => anyhow::Error::from(other),
        })?;
    match result {
        Some(manifest) => {
            eprintln!(
                "{}: {} run{} x {} trial{} in {:.1} s ({} thread{}); results in {}",
                config.name,
                config.runs,
                if config.runs == 1 { "" } else { "s" },
                config.trials,
                if config.trials == 1 { "" } else { "s" },
                manifest.wall_time_s,
                threads,
                if threads == 1 { "" } else { "s" },
                out.display()
            );
            if !args.quiet {
                eprintln!("next: deictic report {}", out.display());
            }
        }
        None => {
            let s = shard.expect("only shards skip assembly");
            eprintln!(
                "{}: shard {}/{} saved in {}; when every shard is done: deictic merge SHARD_DIR...",
                config.name,
                s.index,
                s.count,
                out.display()
            );
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            if e.downcast_ref::<BadInput>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
