//! The "Comparison of learners" section: absent from a report without the later learners'
//! experiments (so the reproduction's report is as before), present with a row per learner in the
//! folder once one of them is there, its statistics computed from the records; its table across
//! master seeds only when seed folders hold the learners; its performance-profile figure.

mod support;

use deictic_experiments::config::{named, names};
use deictic_experiments::run::run_and_write;
use deictic_report::compare::{
    profile, profile_figure_name, profile_taus, rows, seed_rows, SeedGroup, LEARNERS,
    PROFILE_FIGURE,
};
use deictic_report::report::{load, report_dir};
use std::collections::BTreeMap;
use std::path::Path;

/// Runs the named experiment small (6 runs × 120 trials) into `dir/NAME`, or with `seed` into
/// `dir/seed-SEED/NAME` at that master seed, where the report looks for seed folders.
fn small_run(dir: &Path, name: &str, seed: Option<u64>) {
    let mut c = named(name).unwrap();
    c.runs = 6;
    c.trials = 120;
    let folder = match seed {
        Some(s) => {
            c.seed = s;
            dir.join(format!("seed-{s}")).join(name)
        }
        None => dir.join(name),
    };
    run_and_write(&c.check().unwrap(), &folder, 2).unwrap();
}

#[test]
fn the_section_appears_with_the_later_learners_and_rows_follow_the_records() {
    let dir = support::temp_dir("test", "compare");
    let run = |name: &str| small_run(&dir, name, None);
    run(names::PLAIN_Q);
    run(names::LION);
    report_dir(&dir).unwrap();
    let before = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(!before.contains("## Comparison of learners"));
    // The consistency section's table of every blocks task and system is there regardless, its
    // rows those of docs/compare.md ("Other sensory-motor systems"); no comparison yet, so no
    // sentence relating it to the learners.
    for row in [
        "| `hold-green` | figure3 | 1582 | 960 | 542 (56.5 %) | 268 (16.9 %) | fails |",
        "| `hold-green` | third-marker | 1582 | 7624 | 5422 (71.1 %) | 166 (10.5 %) | fails |",
        "| `hold-green` | propositional | 1582 | 1582 | 1582 (100.0 %) | 0 (0.0 %) | holds |",
        "| `green-on-blue` | third-marker | 1233 | 5436 | 3140 (57.8 %) | 233 (18.9 %) | fails |",
        "| `clear-green-and-red` | figure3 | 1267 | 767 | 296 (38.6 %) | 615 (48.5 %) | fails |",
    ] {
        assert!(before.contains(row), "{row}");
    }
    assert!(!before.contains("How this relates to which learners succeed"));
    run(names::SARSA_LAMBDA);
    run(names::FULL_STATE_Q);
    report_dir(&dir).unwrap();
    let after = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(after.contains("## Comparison of learners"), "{after}");
    // Now the consistency section names the best learner of the paper's task beside its share
    // of world states without a consistent view (the lowest mean final failure of the rows).
    let present = [
        names::PLAIN_Q,
        names::LION,
        names::SARSA_LAMBDA,
        names::FULL_STATE_Q,
    ];
    let exps: BTreeMap<String, _> = present
        .iter()
        .map(|n| (n.to_string(), load(&dir.join(n)).unwrap()))
        .collect();
    let rows = rows(&exps).unwrap();
    let best = rows
        .iter()
        .min_by(|a, b| a.final_failure.mean.total_cmp(&b.final_failure.mean))
        .unwrap()
        .name
        .clone();
    let relation = "on `hold-green` Figure 3 leaves 16.9 % of the world states without a \
                    consistent representation, and the best learner, ";
    let at = after.find(relation).expect("the relation sentence");
    assert!(
        after[at..].contains(&format!("`{best}`, ends at ")),
        "{best}"
    );
    assert!(at < after.find("## Comparison of learners").unwrap());
    for name in present {
        assert!(after.contains(&format!("| `{name}` | 6 × 120 |")), "{name}");
    }
    assert!(after.contains(
        "Not in this folder (run `cargo xtask compare`): `variance-subtraction`, \
         `lion-variable-cycle`, `windowed-q-2`, `usm`."
    ));
    assert!(
        !after.contains("### On the task"),
        "no other task's experiment yet"
    );
    // The rows: in LEARNERS order, each failure the mean of the runs' final-window failures.
    let order: Vec<&str> = LEARNERS
        .iter()
        .map(|(n, _)| *n)
        .filter(|n| exps.contains_key(*n))
        .collect();
    assert_eq!(
        rows.iter().map(|r| r.name.as_str()).collect::<Vec<_>>(),
        order
    );
    let records = deictic_experiments::output::read_trials(
        &dir.join(names::LION),
        &exps[names::LION].manifest,
    )
    .unwrap();
    let lion = &rows[1];
    let per_run = final_tenth_shares(&records, 6, |r| (r.run, r.trial), |r| !r.solved);
    let mean = per_run.iter().sum::<f64>() / 6.0;
    assert!((lion.final_failure.mean - mean).abs() < 1e-12);
    assert!(lion.iqm_ci.0 <= lion.iqm_failure && lion.iqm_failure <= lion.iqm_ci.1);
    assert!(rows
        .iter()
        .all(|r| r.reached <= r.runs && r.trials_to_success.mean <= 120.0));
    // No seed folders: no table across seeds, but the profiles of the one seed, linked.
    assert!(!after.contains("### Across master seeds"));
    assert!(!before.contains(PROFILE_FIGURE));
    assert!(after.contains(&format!("![{PROFILE_FIGURE}]({PROFILE_FIGURE})")));
    assert!(after.contains("over the runs of the folder's one master seed"));
    let svg = std::fs::read_to_string(dir.join(PROFILE_FIGURE)).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("Sarsa(λ), λ = 0.9 (6 runs)"));
    // One learner on another task: its own table (and the others listed as missing) and figure.
    let on_blue = deictic_experiments::config::goal_experiment_name(names::LION, "green-on-blue");
    run(&on_blue);
    report_dir(&dir).unwrap();
    let with_task = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let heading = "### On the task \"green-on-blue\"";
    let section = &with_task[with_task.find(heading).expect("the task's subsection")..];
    assert!(
        section.contains(&format!("| `{on_blue}` | 6 × 120 |")),
        "{section}"
    );
    assert!(
        section.contains("`plain-q-green-on-blue`"),
        "listed as missing"
    );
    assert!(!with_task.contains("### On the task \"clear-green-and-red\""));
    let figure = profile_figure_name(Some("green-on-blue"));
    assert!(section.contains(&format!("![{figure}]({figure})")));
    assert!(std::fs::read_to_string(dir.join(&figure))
        .unwrap()
        .contains("on green-on-blue"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The final failure of each run of `NAME` in `dir`, from its records: the final tenth of 120
/// trials.
fn failures_of(dir: &std::path::Path) -> Vec<f64> {
    let exp = load(dir).unwrap();
    let records = deictic_experiments::output::read_trials(dir, &exp.manifest).unwrap();
    final_tenth_shares(
        &records,
        exp.manifest.config.runs,
        |r| (r.run, r.trial),
        |r| !r.solved,
    )
}

/// Per run `0..runs` of a small run (120 trials), the share of its final tenth of trials
/// (108..120, asserted to be 12) that `failed`, from records whose (run, trial) is `run_trial`.
fn final_tenth_shares<R>(
    records: &[R],
    runs: u32,
    run_trial: impl Fn(&R) -> (u32, u32),
    failed: impl Fn(&R) -> bool,
) -> Vec<f64> {
    (0..runs)
        .map(|run| {
            let last: Vec<&R> = records
                .iter()
                .filter(|r| {
                    let (r_run, trial) = run_trial(r);
                    r_run == run && trial >= 108
                })
                .collect();
            assert_eq!(last.len(), 12, "the final tenth of 120 trials");
            last.iter().filter(|r| failed(r)).count() as f64 / 12.0
        })
        .collect()
}

#[test]
fn the_table_across_seeds_appears_with_seed_folders_and_follows_each_seeds_records() {
    let dir = support::temp_dir("test", "seeds");
    let run = |name: &str, seed: Option<u64>| small_run(&dir, name, seed);
    run(names::PLAIN_Q, None);
    run(names::SARSA_LAMBDA, None);
    run(names::PLAIN_Q, Some(777));
    run(names::SARSA_LAMBDA, Some(777));
    run(names::SARSA_LAMBDA, Some(4242));
    report_dir(&dir).unwrap();
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("### Across master seeds"), "{md}");
    assert!(md.contains(
        "| learner | experiment | seed 1991: final failure, IQM | seed 777: final failure, IQM | \
         seed 4242: final failure, IQM |"
    ));
    assert!(md.contains("over the runs of every master seed present pooled"));
    assert!(dir.join(PROFILE_FIGURE).is_file());
    // The figures are explained once, and plain Q's Figure 11 names plain Q (no random agent
    // here, so no baseline).
    assert!(
        md.contains("## Experiments\n\nHow to read the figures: a line is the mean over runs"),
        "{md}"
    );
    let fig11 = std::fs::read_to_string(dir.join(names::PLAIN_Q).join("fig11.svg")).unwrap();
    assert!(fig11.contains("\nplain-q"), "{fig11}");
    assert!(
        !fig11.contains("\nlion") && !fig11.contains("\nrandom"),
        "{fig11}"
    );

    // The rows, from the records of each seed's folder.
    let own: BTreeMap<String, _> = [names::PLAIN_Q, names::SARSA_LAMBDA]
        .iter()
        .map(|n| (n.to_string(), load(&dir.join(n)).unwrap()))
        .collect();
    let at = |seed: u64, list: &[&str]| -> BTreeMap<String, _> {
        list.iter()
            .map(|n| {
                let f = dir.join(format!("seed-{seed}")).join(n);
                (n.to_string(), load(&f).unwrap())
            })
            .collect()
    };
    let s777 = at(777, &[names::PLAIN_Q, names::SARSA_LAMBDA]);
    let s4242 = at(4242, &[names::SARSA_LAMBDA]);
    let groups: Vec<SeedGroup<'_>> = vec![(1991, &own), (777, &s777), (4242, &s4242)];
    let rows = seed_rows(&groups).unwrap();
    assert_eq!(
        rows.iter().map(|r| r.name.as_str()).collect::<Vec<_>>(),
        [names::PLAIN_Q, names::SARSA_LAMBDA]
    );
    let sarsa = &rows[1];
    let mut means = Vec::new();
    let mut pooled = Vec::new();
    for (k, (seed, folder)) in [
        (1991, dir.join(names::SARSA_LAMBDA)),
        (777, dir.join("seed-777").join(names::SARSA_LAMBDA)),
        (4242, dir.join("seed-4242").join(names::SARSA_LAMBDA)),
    ]
    .into_iter()
    .enumerate()
    {
        let f = failures_of(&folder);
        let cell = sarsa.cells[k].1.as_ref().unwrap();
        assert_eq!(sarsa.cells[k].0, seed);
        assert_eq!(cell.runs, 6);
        let mean = f.iter().sum::<f64>() / 6.0;
        assert!(
            (cell.final_failure.mean - mean).abs() < 1e-12,
            "seed {seed}"
        );
        assert!((cell.iqm_failure - deictic_report::compare::iqm(&f)).abs() < 1e-12);
        means.push(mean);
        pooled.extend(f);
    }
    let lo = means.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = means.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(sarsa.spread, (lo, hi));
    assert_eq!(sarsa.pooled_failure.n, 18);
    assert!((sarsa.pooled_failure.mean - pooled.iter().sum::<f64>() / 18.0).abs() < 1e-12);
    // Plain Q has no run at 4242: a dash, and the spread of its two seeds.
    assert!(rows[0].cells[2].1.is_none());
    let q_line = md
        .lines()
        .find(|l| l.starts_with("| plain Q (Figure 2) | `plain-q` |") && l.contains(" — |"))
        .unwrap();
    assert!(q_line.contains(&format!(
        "{:.1}–{:.1} %",
        100.0 * rows[0].spread.0,
        100.0 * rows[0].spread.1
    )));
    let sarsa_line = md
        .lines()
        .find(|l| l.starts_with("| Sarsa(λ), λ = 0.9 | `sarsa-lambda` |") && !l.contains("6 × 120"))
        .unwrap();
    assert!(sarsa_line.contains(&format!(
        "{:.1} % ± {:.1}, {:.1} % |",
        100.0 * sarsa.cells[1].1.as_ref().unwrap().final_failure.mean,
        100.0 * sarsa.cells[1].1.as_ref().unwrap().final_failure.ci95,
        100.0 * sarsa.cells[1].1.as_ref().unwrap().iqm_failure
    )));
    // The figure pools every seed's runs: 18 for Sarsa(λ), 12 for plain Q.
    let svg = std::fs::read_to_string(dir.join(PROFILE_FIGURE)).unwrap();
    assert!(
        svg.contains("Sarsa(λ), λ = 0.9 (18 runs)") && svg.contains("plain Q (Figure 2) (12 runs)")
    );
    assert!(svg.contains("master seeds 1991, 777, 4242 pooled"));
    let successes: Vec<f64> = pooled.iter().map(|f| 1.0 - f).collect();
    assert_eq!(
        profile(&successes, &profile_taus())[0],
        successes.iter().filter(|&&s| s > 1e-9).count() as f64 / 18.0
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_long_chain_has_its_table_figure_and_consistency_rows() {
    use deictic_report::compare::{row, CHAIN_LEARNERS, CHAIN_TASK};
    let dir = std::env::temp_dir().join(format!("deictic-test-chain-cmp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = |name: &str, seed: Option<u64>| small_run(&dir, name, seed);
    for name in [
        names::CHAIN_LONG_Q,
        names::CHAIN_LONG_LION,
        names::CHAIN_LONG_FULL_STATE,
    ] {
        run(name, None);
    }
    run(names::CHAIN_LONG_Q, Some(777));
    report_dir(&dir).unwrap();
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let heading = "### On the long chain";
    let section = &md[md.find(heading).expect("the chain's subsection")..];
    for name in [
        names::CHAIN_LONG_Q,
        names::CHAIN_LONG_LION,
        names::CHAIN_LONG_FULL_STATE,
    ] {
        let learner = CHAIN_LEARNERS.iter().find(|(n, _)| *n == name).unwrap().1;
        assert!(
            section.contains(&format!("| {learner} | `{name}` | 6 × 120 |")),
            "{section}"
        );
    }
    assert!(section.contains("`chain-long-usm`"), "listed as missing");
    assert!(section.contains("#### Across master seeds"), "{section}");
    let figure = profile_figure_name(Some(CHAIN_TASK));
    assert_eq!(figure, "compare-profiles-chain.svg");
    assert!(section.contains(&format!("![{figure}]({figure})")));
    assert!(std::fs::read_to_string(dir.join(&figure))
        .unwrap()
        .contains("on the long chain"));
    // The row's failure: per run, the share of the final tenth's trials that took n_quit = 100
    // overt steps, from chain.csv.
    let exp = load(&dir.join(names::CHAIN_LONG_Q)).unwrap();
    let records = deictic_experiments::output::read_chain(&exp.dir, &exp.manifest).unwrap();
    let per_run = final_tenth_shares(&records, 6, |r| (r.run, r.trial), |r| r.steps >= 100);
    let steps: f64 = records
        .iter()
        .filter(|r| r.trial >= 108)
        .map(|r| r.steps as f64)
        .sum::<f64>()
        / 72.0;
    let r = row(&exp, "plain Q, no look").unwrap();
    assert!((r.final_failure.mean - per_run.iter().sum::<f64>() / 6.0).abs() < 1e-12);
    assert!((r.final_steps.mean - steps).abs() < 1e-9);
    // The consistency section: one row per perception of the experiments present, each with its
    // experiments, and a sentence on the chain relating them.
    let consistency = &md[md.find("## Consistency, computed exactly").unwrap()..];
    let consistency = &consistency[..consistency.find("## Comparison of learners").unwrap()];
    for (row, name) in [
        (
            "| `chain, 12 states` | aliased s2~s5, s7~s10, no look | 12 |",
            names::CHAIN_LONG_Q,
        ),
        (
            "| `chain, 12 states` | aliased s2~s5, s7~s10, with the look | 12 |",
            names::CHAIN_LONG_LION,
        ),
        (
            "| `chain, 12 states` | full state, with the look | 12 |",
            names::CHAIN_LONG_FULL_STATE,
        ),
    ] {
        let at = consistency
            .find(row)
            .unwrap_or_else(|| panic!("{row}\n{consistency}"));
        let line = consistency[at..].lines().next().unwrap();
        assert!(line.ends_with(&format!("| `{name}` |")), "{line}");
    }
    assert!(
        consistency.contains(
            "| aliased s2~s5, s7~s10, no look | 12 | 10 | 8 (80.0 %) | 4 (33.3 %) | fails |"
        ),
        "{consistency}"
    );
    assert!(consistency.contains("On the chain (a trial fails if it takes `n_quit` overt steps)"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_streamed_run_statistics_are_those_of_a_second_reading_and_need_no_file() {
    use deictic_report::compare::{experiment_stats, loaded_stats, row};
    let dir = support::temp_dir("test", "compare-once");
    // A blocks and a chain experiment, each with runs longer than the success window (120
    // trials) and shorter (60: the window is then the whole run).
    for (name, trials) in [
        (names::LION, 120),
        (names::PLAIN_Q, 60),
        (names::CHAIN_LONG_LION, 120),
        (names::CHAIN_LONG_Q, 60),
    ] {
        let mut c = named(name).unwrap();
        c.runs = 5;
        c.trials = trials;
        let folder = dir.join(name);
        run_and_write(&c.check().unwrap(), &folder, 2).unwrap();
        let exp = load(&folder).unwrap();
        let streamed = exp
            .outcomes
            .stats()
            .expect("a file as written is in trial order");
        let reread = experiment_stats(&exp).unwrap();
        assert_eq!(streamed, reread, "{name}");
        assert_eq!(streamed.len(), 5);
        // The known answer of the final failure: per run, the share of the final tenth's
        // trials (the last 12 or 6) not solved (on the chain: that took n_quit = 100 overt
        // steps), from the records read here.
        let from = trials - trials / 10;
        let failed: Vec<(u32, u32, bool)> = if name.starts_with("chain") {
            deictic_experiments::output::read_chain(&exp.dir, &exp.manifest)
                .unwrap()
                .iter()
                .map(|r| (r.run, r.trial, r.steps >= 100))
                .collect()
        } else {
            deictic_experiments::output::read_trials(&exp.dir, &exp.manifest)
                .unwrap()
                .iter()
                .map(|r| (r.run, r.trial, !r.solved))
                .collect()
        };
        for (run, s) in streamed.iter().enumerate() {
            let last: Vec<bool> = failed
                .iter()
                .filter(|&&(r, t, _)| r == run as u32 && t >= from)
                .map(|&(_, _, f)| f)
                .collect();
            assert_eq!(last.len() as u32, trials / 10);
            let share = last.iter().filter(|&&f| f).count() as f64 / last.len() as f64;
            assert!((s.final_failure - share).abs() < 1e-12, "{name}");
        }
        // The row needs no second reading: with the data file gone it is the same.
        let before = row(&exp, "x").unwrap();
        let data = if name.starts_with("chain") {
            "chain.csv"
        } else {
            "trials.csv"
        };
        std::fs::remove_file(folder.join(data)).unwrap();
        assert_eq!(row(&exp, "x").unwrap(), before, "{name}");
        assert_eq!(loaded_stats(&exp).unwrap(), reread);
        assert!(experiment_stats(&exp).is_err(), "the file is gone");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
