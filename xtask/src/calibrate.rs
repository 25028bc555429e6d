//! `cargo xtask calibrate-figure3`: the calibration study of the Figure 3 choice points
//! (docs/model.md sections 4.2 and 4.4; docs/reproduction.md "The Figure 3 choice points").
//!
//! The Figure 3 image is missing from the paper, so three of its readings are open
//! (`Figure3Config` in `crates/perception/src/figure3.rs`, the `[task.perception]` table of an
//! experiment config): the scan order of the to-color actions, whether a to-color action can find
//! the held block, and which stack the attention marker's top/bottom actions move along. This
//! study runs the calibrated lion (`calibrated_lion()`, the `lion` experiment) with every
//! combination of the three (2 × 2 × 2 = 8 variants, the default first), all with the same master
//! seed, and tabulates each variant's final steps, failure and most-difficult failure with 95 %
//! confidence intervals over runs. The criterion is the one of the parameter study (`cargo xtask
//! calibrate`): the task's own performance at the paper's budget, never closeness to the paper.
//!
//! It drives the `deictic` program (like `reproduce-figures`): `deictic run lion --dump-config`
//! gives the base config, each variant is that TOML with its `[task.perception]` lines changed,
//! and the variant's `trials.csv` is read back. It writes `figure3.md`, `figure3.csv`, the
//! variant configs and their result folders to `--out` (default `results/calibration-figure3`).

use anyhow::{bail, Context, Result};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// One open choice of the Figure 3 system (docs/model.md sections 4.2 and 4.4): its key under
/// `[task.perception]`, the default value (as TOML), the alternative (as TOML) and a label for the
/// alternative.
struct Choice {
    key: &'static str,
    default: &'static str,
    alternative: &'static str,
    label: &'static str,
}

/// The three Figure 3 choice points, in the order of `Figure3Config`'s fields.
const CHOICES: [Choice; 3] = [
    Choice {
        key: "scan_order",
        default: "\"left-to-right-top-down\"",
        alternative: "\"left-to-right-bottom-up\"",
        label: "scan each stack bottom-up",
    },
    Choice {
        key: "held_block_findable",
        default: "false",
        alternative: "true",
        label: "held block findable",
    },
    Choice {
        key: "attention_stack",
        default: "\"own-stack\"",
        alternative: "\"action-marker-stack\"",
        label: "attention top/bottom on the action marker's stack",
    },
];

/// A mean with its 95 % confidence interval (1.96 standard errors) over `n` runs, computed like
/// `Estimate::of` in `crates/experiments/src/records.rs`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Estimate {
    mean: f64,
    ci95: f64,
    n: usize,
}

impl Estimate {
    /// The estimate of a sample (NaN for an empty one).
    fn of(values: &[f64]) -> Self {
        let n = values.len();
        if n == 0 {
            return Self {
                mean: f64::NAN,
                ci95: f64::NAN,
                n,
            };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let ci95 = if n > 1 {
            let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            1.96 * (var / n as f64).sqrt()
        } else {
            0.0
        };
        Self { mean, ci95, n }
    }
}

/// The final window of `crates/report/src/analysis.rs` (`final_window`): the last 100
/// trials, or the last tenth of a run shorter than 1000 trials.
fn final_window(trials: u32) -> std::ops::Range<u32> {
    let width = if trials >= 1000 {
        100
    } else {
        (trials / 10).max(1)
    };
    trials - width..trials
}

/// Final-window results of one variant, per run then across runs.
#[derive(Debug)]
struct Outcome {
    steps: Estimate,
    failure: Estimate,
    most_difficult_failure: Estimate,
}

/// Reads a `trials.csv` (columns by header name) and computes, per run, the mean steps, the
/// failure rate and the most-difficult (class 3) failure rate over the final window; then the
/// estimates across runs. Runs with no most-difficult trial in the window are left out of that
/// estimate only.
fn outcome(csv: &str, trials: u32) -> Result<Outcome> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines
        .next()
        .context("trials.csv is empty")?
        .split(',')
        .collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .with_context(|| format!("trials.csv has no column {name:?}"))
    };
    let (c_run, c_trial, c_class, c_steps, c_solved) = (
        col("run")?,
        col("trial")?,
        col("class")?,
        col("steps")?,
        col("solved")?,
    );
    let window = final_window(trials);
    // Per run: (sum of steps, failures, trials, most-difficult failures, most-difficult trials).
    let mut per_run: std::collections::BTreeMap<u64, [f64; 5]> = Default::default();
    for (i, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let num = |c: usize| -> Result<u64> {
            f.get(c)
                .and_then(|s| s.parse().ok())
                .with_context(|| format!("trials.csv line {}: bad field {c}", i + 2))
        };
        if !window.contains(&(num(c_trial)? as u32)) {
            continue;
        }
        let failed = (num(c_solved)? == 0) as u8 as f64;
        let a = per_run.entry(num(c_run)?).or_default();
        a[0] += num(c_steps)? as f64;
        a[1] += failed;
        a[2] += 1.0;
        if num(c_class)? == 3 {
            a[3] += failed;
            a[4] += 1.0;
        }
    }
    if per_run.is_empty() {
        bail!("trials.csv has no trial in the final window {window:?}");
    }
    let runs: Vec<&[f64; 5]> = per_run.values().collect();
    let of = |f: &dyn Fn(&[f64; 5]) -> Option<f64>| {
        Estimate::of(&runs.iter().filter_map(|a| f(a)).collect::<Vec<_>>())
    };
    Ok(Outcome {
        steps: of(&|a| Some(a[0] / a[2])),
        failure: of(&|a| Some(a[1] / a[2])),
        most_difficult_failure: of(&|a| (a[4] > 0.0).then(|| a[3] / a[4])),
    })
}

/// The base config with the `[task.perception]` lines set for `variant` (bit i set: choice i takes
/// its alternative), both markers starting on the table (`start = "table"`: the study was run so;
/// the `lion` experiment has since started them on the leftmost top block) and a name of its own.
/// Fails if the base config does not hold the defaults this study expects, so a change of the
/// config format cannot go unnoticed.
fn variant_toml(base: &str, variant: usize, name: &str) -> Result<String> {
    let mut out = String::with_capacity(base.len());
    let mut found = [false; 3];
    let mut named = false;
    let mut started = false;
    for line in base.lines() {
        let key = line.split('=').next().unwrap_or("").trim();
        if key == "start" {
            started = true;
            let _ = writeln!(out, "start = \"table\"");
        } else if let Some(i) = CHOICES.iter().position(|c| c.key == key) {
            let c = &CHOICES[i];
            let value = line.split_once('=').map_or("", |(_, v)| v.trim());
            if value != c.default {
                bail!(
                    "the lion config has {key} = {value}, not the default {} this study starts from",
                    c.default
                );
            }
            found[i] = true;
            let v = if variant & (1 << i) != 0 {
                c.alternative
            } else {
                c.default
            };
            let _ = writeln!(out, "{key} = {v}");
        } else if key == "name" && !named {
            named = true;
            let _ = writeln!(out, "name = \"{name}\"");
        } else {
            let _ = writeln!(out, "{line}");
        }
    }
    if !named || !started || found.iter().any(|f| !f) {
        bail!(
            "the lion config lacks a name, start or one of the [task.perception] keys {:?}",
            CHOICES.map(|c| c.key)
        );
    }
    Ok(out)
}

/// The row label of a variant: "default" or the alternatives it takes.
fn variant_label(variant: usize) -> String {
    if variant == 0 {
        return "default (top-down scan, held block not findable, attention's own stack; markers start on the table)".into();
    }
    CHOICES
        .iter()
        .enumerate()
        .filter(|(i, _)| variant & (1 << i) != 0)
        .map(|(_, c)| c.label)
        .collect::<Vec<_>>()
        .join(" + ")
}

/// A fraction as `12.3 % ± 4.5`.
fn pct(e: &Estimate) -> String {
    format!("{:.1} % ± {:.1}", 100.0 * e.mean, 100.0 * e.ci95)
}

/// `cargo xtask calibrate-figure3 [--runs N] [--trials N] [--seed S] [--out DIR] [--threads T]
/// [--force]`: runs the study (defaults: 200 runs × 1000 trials, seed 1991,
/// `results/calibration-figure3`, or `results/calibration-figure3-seed-S` at another seed). A
/// variant already run there with the same config is kept; one of another config is refused
/// unless `--force` replaces it.
pub fn figure3(args: &[String]) -> Result<()> {
    let opts = super::options(
        args,
        &["--runs", "--trials", "--seed", "--out", "--threads"],
        &["--force"],
    )?;
    // Passed on to every variant's run: a variant folder of another config (another --runs, say)
    // is refused without it, and replaced with it.
    let force = opts.iter().any(|(key, _)| key == "--force");
    let get = |k: &str, d: &str| {
        opts.iter()
            .find(|(key, _)| key == k)
            .and_then(|(_, v)| v.clone())
            .unwrap_or_else(|| d.to_string())
    };
    // Numbers are checked here, before anything is built or written (exit code 2).
    let number = |key: &str, default: &str, least: u64| -> u64 {
        let v = get(key, default);
        match v.parse::<u64>() {
            Ok(n) if n >= least => n,
            _ => {
                eprintln!("error: {key} {v:?}: must be a whole number, at least {least}");
                std::process::exit(2);
            }
        }
    };
    let runs = number("--runs", "200", 1).to_string();
    let trials = u32::try_from(number("--trials", "1000", 1)).unwrap_or_else(|_| {
        eprintln!("error: --trials: at most {}", u32::MAX);
        std::process::exit(2);
    });
    let seed = number("--seed", "1991", 0).to_string();
    let threads = get("--threads", "");
    // Each seed has a folder of its own, so that the replication (`--seed 1992`) does not land on
    // the first run's results; a variant already run there is kept (deictic resumes it).
    let default_out = if seed == "1991" {
        "results/calibration-figure3".to_string()
    } else {
        format!("results/calibration-figure3-seed-{seed}")
    };
    let out = PathBuf::from(get("--out", &default_out));
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;

    super::build_deictic()?;
    let dump = super::deictic(&["run".into(), "lion".into(), "--dump-config".into()])
        .output()
        .context("running deictic run lion --dump-config")?;
    if !dump.status.success() {
        bail!("deictic run lion --dump-config failed with {}", dump.status);
    }
    let base = String::from_utf8(dump.stdout).context("the dumped config is not UTF-8")?;

    let start = std::time::Instant::now();
    let mut md = format!(
        "Figure 3 choice points (docs/model.md sections 4.2 and 4.4) with the calibrated lion (the `lion` experiment's learner) on the 4-block task: {runs} runs × {trials} trials per variant, seed {seed} for every variant; final window = trials {}–{}; mean ± 95 % CI over runs.\n\n| variant | steps (final) | failure (final) | most-difficult failure (final) |\n|---|---|---|---|\n",
        final_window(trials).start,
        final_window(trials).end - 1
    );
    let mut csv = String::from("variant,scan_order,held_block_findable,attention_stack,steps,steps_ci95,failure,failure_ci95,most_difficult_failure,most_difficult_failure_ci95,runs\n");
    // The default first, then each alternative alone, then the combinations.
    let mut order: Vec<usize> = (0..1 << CHOICES.len()).collect();
    order.sort_by_key(|v| (v.count_ones(), *v));
    for variant in order {
        let name = format!("lion-figure3-{variant}");
        let toml = variant_toml(&base, variant, &name)?;
        let file = out.join(format!("{name}.toml"));
        std::fs::write(&file, &toml).with_context(|| format!("writing {}", file.display()))?;
        let dir = out.join(&name);
        let mut a: Vec<String> = vec![
            "run".into(),
            file.display().to_string(),
            "--runs".into(),
            runs.clone(),
            "--trials".into(),
            trials.to_string(),
            "--seed".into(),
            seed.clone(),
            "--out".into(),
            dir.display().to_string(),
            "--quiet".into(),
        ];
        if force {
            a.push("--force".into());
        }
        if !threads.is_empty() {
            a.extend(["--threads".into(), threads.clone()]);
        }
        super::run(super::deictic(&a))?;
        let trials_csv = dir.join("trials.csv");
        let text = std::fs::read_to_string(&trials_csv)
            .with_context(|| format!("reading {}", trials_csv.display()))?;
        let o = outcome(&text, trials)?;
        let label = variant_label(variant);
        eprintln!(
            "{label:<70} steps {:.2} failure {:.3}",
            o.steps.mean, o.failure.mean
        );
        let _ = writeln!(
            md,
            "| {label} | {:.2} ± {:.2} | {} | {} |",
            o.steps.mean,
            o.steps.ci95,
            pct(&o.failure),
            pct(&o.most_difficult_failure)
        );
        let value = |i: usize| {
            let c = &CHOICES[i];
            let v = if variant & (1 << i) != 0 {
                c.alternative
            } else {
                c.default
            };
            v.trim_matches('"')
        };
        let _ = writeln!(
            csv,
            "\"{label}\",{},{},{},{},{},{},{},{},{},{}",
            value(0),
            value(1),
            value(2),
            o.steps.mean,
            o.steps.ci95,
            o.failure.mean,
            o.failure.ci95,
            o.most_difficult_failure.mean,
            o.most_difficult_failure.ci95,
            o.steps.n
        );
    }
    write(&out.join("figure3.md"), &md)?;
    write(&out.join("figure3.csv"), &csv)?;
    println!("{md}");
    println!(
        "wrote {} in {:.0} s",
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Writes `text` to `path`, naming the path on failure.
fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = "name = \"lion\"\nruns = 200\n\n[task.perception]\nscan_order = \"left-to-right-top-down\"\nheld_block_findable = false\nattention_stack = \"own-stack\"\nstart = \"leftmost-top\"\n\n[learner]\nkind = \"lion\"\n";

    #[test]
    fn variants_change_only_their_perception_lines_and_name() {
        let v0 = variant_toml(BASE, 0, "x").unwrap();
        // The study's markers start on the table, as when it was run, whatever the lion's start.
        assert_eq!(
            v0,
            BASE.replace("\"lion\"\nruns", "\"x\"\nruns")
                .replace("start = \"leftmost-top\"", "start = \"table\"")
        );
        let v5 = variant_toml(BASE, 5, "y").unwrap();
        assert!(v5.contains("scan_order = \"left-to-right-bottom-up\""));
        assert!(v5.contains("held_block_findable = false"));
        assert!(v5.contains("attention_stack = \"action-marker-stack\""));
        assert!(v5.contains("kind = \"lion\""));
        assert_eq!(
            variant_label(5),
            "scan each stack bottom-up + attention top/bottom on the action marker's stack"
        );
        // A base config not at the defaults, or without the keys, is refused.
        assert!(variant_toml(&BASE.replace("false", "true"), 0, "z").is_err());
        assert!(variant_toml("name = \"lion\"\n", 0, "z").is_err());
        assert!(variant_toml(&BASE.replace("start = \"leftmost-top\"\n", ""), 0, "z").is_err());
    }

    #[test]
    fn outcomes_average_within_runs_over_the_final_window() {
        // 10 trials: the final window is trial 9. Run 0 fails a most-difficult trial with 30
        // steps; run 1 solves an easy one in 2 steps and has no most-difficult trial.
        let csv = "run,trial,class,steps,solved\n0,8,0,5,1\n0,9,3,30,0\n1,9,0,2,1\n";
        let o = outcome(csv, 10).unwrap();
        assert_eq!(o.steps.mean, 16.0);
        assert_eq!(o.failure.mean, 0.5);
        assert_eq!(o.most_difficult_failure.mean, 1.0);
        assert_eq!(o.most_difficult_failure.n, 1);
        assert!(outcome("run,trial\n", 10).is_err());
    }
}
