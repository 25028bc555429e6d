//! The calibration study (docs/reproduction.md): the lion's open readings of Figure 7
//! (docs/model.md section 9) and its unpublished parameters (α, α', γ), each varied from the
//! literal reading, on the 4-block task. The criterion is the task's own performance (final
//! failure, then steps), never closeness to the paper's numbers. Writes `calibration.csv` and
//! `calibration.md` to `--out` (default `results/calibration`). Run it with `cargo xtask
//! calibrate`.

use deictic_blocks::DifficultyClass;
use deictic_experiments::config::{literal_lion, named, LearnerConfig, TaskConfig};
use deictic_experiments::output::write_atomic;
use deictic_experiments::records::Estimate;
use deictic_experiments::runner::run_blocks;
use deictic_learners::{
    LionParams, NonLionError, NonLionsWhenSuppressed, RestoreView, Suppression, TieBreak,
    Truncation, ValueOver,
};
use deictic_perception::StartBindings;
use deictic_report::analysis::{final_window, ratio_to_optimal, window_estimate};
use std::fmt::Write;
use std::path::PathBuf;
use std::sync::atomic::AtomicU64;

struct Row {
    stage: &'static str,
    label: String,
    failure: Estimate,
    steps: Estimate,
    ratio: Estimate,
    most_difficult_failure: Estimate,
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let get = |flag: &str, default: &str| -> String {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
            .unwrap_or_else(|| default.to_string())
    };
    let runs: u32 = get("--runs", "50").parse()?;
    let trials: u32 = get("--trials", "1000").parse()?;
    let out = PathBuf::from(get("--out", "results/calibration"));
    std::fs::create_dir_all(&out)?;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());

    let mut rows: Vec<Row> = Vec::new();
    let mut eval =
        |stage: &'static str, label: String, p: LionParams, confirm: bool| -> (f64, f64) {
            let mut c = named("lion").expect("lion is a named experiment");
            // The study was run with both markers starting on the table; the `lion` experiment
            // has since started them on the leftmost top block (the identification study), so
            // the start is set here, to keep this study's table what it was.
            if let TaskConfig::Blocks { perception, .. } = &mut c.task {
                perception.start = StartBindings::Table;
            }
            // Confirmation runs use 4× the runs and an independent master seed.
            let runs = if confirm { 4 * runs } else { runs };
            if confirm {
                c.seed = c.seed.wrapping_add(1);
            }
            c.runs = runs;
            c.trials = trials;
            c.learner = LearnerConfig::Lion(p);
            let exp = c.clone().check().expect("calibration configs are valid");
            let recs =
                run_blocks(&exp, 0..runs, threads, &AtomicU64::new(0)).expect("a blocks task");
            let w = final_window(trials);
            let row = Row {
                stage,
                label,
                failure: window_estimate(&recs, w.clone(), None, |r| (!r.solved) as u8 as f64),
                steps: window_estimate(&recs, w.clone(), None, |r| r.steps as f64),
                ratio: ratio_to_optimal(&recs, w.clone()),
                most_difficult_failure: window_estimate(
                    &recs,
                    w,
                    Some(DifficultyClass::MostDifficult),
                    |r| (!r.solved) as u8 as f64,
                ),
            };
            eprintln!(
                "{:<10} {:<48} failure {:.3} steps {:.2}",
                row.stage, row.label, row.failure.mean, row.steps.mean
            );
            let key = (row.failure.mean, row.steps.mean);
            rows.push(row);
            key
        };

    // Stage 1: each open reading alone, from the literal one.
    let base = literal_lion();
    eval(
        "reading",
        "literal (Figure 7 as written)".into(),
        base,
        false,
    );
    let readings: Vec<(&str, LionParams)> = vec![
        (
            "non-lions move by their own error",
            LionParams {
                non_lion_error: NonLionError::Own,
                ..base
            },
        ),
        (
            "non-lions frozen when the lion is suppressed",
            LionParams {
                non_lions_when_suppressed: NonLionsWhenSuppressed::Stay,
                ..base
            },
        ),
        (
            "V_I over all actions",
            LionParams {
                value_over: ValueOver::All,
                ..base
            },
        ),
        (
            "ties broken by order",
            LionParams {
                ties: TieBreak::First,
                ..base
            },
        ),
        (
            "view restored before the overt action",
            LionParams {
                restore_view: RestoreView::LionsView,
                ..base
            },
        ),
        (
            "truncation: no update",
            LionParams {
                truncation: Truncation::Skip,
                ..base
            },
        ),
        (
            "truncation: value 0",
            LionParams {
                truncation: Truncation::Zero,
                ..base
            },
        ),
    ];
    for (label, p) in &readings {
        eval("reading", label.to_string(), *p, false);
    }
    // Stage 2: the two readings that help, together.
    let both = LionParams {
        non_lion_error: NonLionError::Own,
        restore_view: RestoreView::LionsView,
        ..base
    };
    eval("combined", "own error + view restored".into(), both, false);
    eval(
        "combined",
        "own error + view restored + frozen when suppressed".into(),
        LionParams {
            non_lions_when_suppressed: NonLionsWhenSuppressed::Stay,
            ..both
        },
        false,
    );
    // Stage 3: parameters around the combined reading.
    let mut grid: Vec<(f64, f64, LionParams)> = Vec::new();
    for alpha in [0.1, 0.2, 0.5, 1.0] {
        for alpha_prime in [0.01, 0.02, 0.05, 0.1, 0.2] {
            if alpha_prime > alpha {
                continue;
            }
            for gamma in [0.8, 0.9, 0.95] {
                let p = LionParams {
                    alpha,
                    alpha_prime,
                    gamma,
                    ..both
                };
                let label = format!("α={alpha} α'={alpha_prime} γ={gamma}");
                let (f, s) = eval("parameters", label, p, false);
                grid.push((f, s, p));
            }
        }
    }
    // Stage 3b: the grid's differences are near its CIs, so its minimum is partly noise (the
    // winner's curse). The five best settings are run again with 4× the runs and a fresh seed,
    // and the best of those replications is chosen.
    grid.sort_by(|a, b| (a.0, a.1).partial_cmp(&(b.0, b.1)).expect("finite"));
    let mut best = (f64::INFINITY, f64::INFINITY, both);
    for &(_, _, p) in grid.iter().take(5) {
        let label = format!(
            "α={} α'={} γ={} (4× runs, new seed)",
            p.alpha, p.alpha_prime, p.gamma
        );
        let (f, s) = eval("confirm", label, p, true);
        if (f, s) < (best.0, best.1) {
            best = (f, s, p);
        }
    }
    let b = best.2;
    // Stage 4: suppression variants and the perceptual-cycle length at the chosen parameters.
    for (label, s) in [
        (
            "suppression: threshold 100",
            Suppression::Threshold { threshold: 100.0 },
        ),
        (
            "suppression: partial 95 %",
            Suppression::Partial { fraction: 0.95 },
        ),
        ("suppression: off (ablation)", Suppression::Off),
    ] {
        eval(
            "variants",
            label.into(),
            LionParams {
                suppression: s,
                ..b
            },
            false,
        );
    }
    for n in [2, 8] {
        eval(
            "variants",
            format!("perceptual cycle n = {n}"),
            LionParams {
                cycle_length: n,
                ..b
            },
            false,
        );
    }

    let mut csv = String::from("stage,label,failure,failure_ci95,steps,steps_ci95,ratio,ratio_ci95,most_difficult_failure,most_difficult_failure_ci95\n");
    let mut md = format!(
        "Calibration of the lion on the 4-block task, both markers starting on the table (`start = \"table\"`, as when the study was run; the `lion` experiment now starts them on the leftmost top block): {runs} runs × {trials} trials each (confirmation rows: {} runs, seed + 1), final window = last {} trials; mean ± 95 % CI over runs. Chosen: α={} α'={} γ={} with non-lions moved by their own error and the view restored.\n\n| stage | variant | failure | steps | steps / optimal | most-difficult failure |\n|---|---|---|---|---|---|\n",
        4 * runs,
        final_window(trials).len(),
        b.alpha,
        b.alpha_prime,
        b.gamma
    );
    for r in &rows {
        let _ = writeln!(
            csv,
            "{},\"{}\",{},{},{},{},{},{},{},{}",
            r.stage,
            r.label,
            r.failure.mean,
            r.failure.ci95,
            r.steps.mean,
            r.steps.ci95,
            r.ratio.mean,
            r.ratio.ci95,
            r.most_difficult_failure.mean,
            r.most_difficult_failure.ci95
        );
        let _ = writeln!(
            md,
            "| {} | {} | {:.1} % ± {:.1} | {:.2} ± {:.2} | {:.2} ± {:.2} | {:.1} % ± {:.1} |",
            r.stage,
            r.label,
            100.0 * r.failure.mean,
            100.0 * r.failure.ci95,
            r.steps.mean,
            r.steps.ci95,
            r.ratio.mean,
            r.ratio.ci95,
            100.0 * r.most_difficult_failure.mean,
            100.0 * r.most_difficult_failure.ci95
        );
    }
    write_atomic(&out.join("calibration.csv"), csv.as_bytes())?;
    write_atomic(&out.join("calibration.md"), md.as_bytes())?;
    println!("{md}");
    println!("wrote {}", out.display());
    Ok(())
}
