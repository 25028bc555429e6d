//! The runner takes only checked configs (`Experiment`), so bad input stops at
//! `ExperimentConfig::check` with an error naming the field; and every public runner function
//! given an experiment of the other task kind returns `WrongTask` instead of panicking.

mod support;

use deictic_experiments::config::{named, ExperimentConfig, LearnerConfig, TaskConfig};
use deictic_experiments::run::{run_and_write_with, RunOptions};
use deictic_experiments::runner::{
    run_blocks, run_blocks_run, run_blocks_run_until, run_blocks_run_with, run_blocks_with,
    run_chain, run_chain_run, run_chain_run_until, BlocksRun, WrongTask,
};
use deictic_learners::RandomAgent;
use std::sync::atomic::{AtomicBool, AtomicU64};

/// One way to spoil a good config.
type Spoil = Box<dyn Fn(&mut ExperimentConfig)>;

#[test]
fn bad_configs_are_refused_by_check_naming_the_field() {
    let cases: Vec<(&str, Spoil)> = vec![
        ("runs = 0", Box::new(|c| c.runs = 0)),
        ("trials = 0", Box::new(|c| c.trials = 0)),
        ("n_quit = 0", Box::new(|c| c.n_quit = 0)),
        (
            "learner.alpha = -1",
            Box::new(|c| {
                if let LearnerConfig::Lion(p) = &mut c.learner {
                    p.alpha = -1.0;
                }
            }),
        ),
        (
            "task.goal_reward",
            Box::new(|c| {
                if let TaskConfig::Blocks { goal_reward, .. } = &mut c.task {
                    *goal_reward = f64::NAN;
                }
            }),
        ),
    ];
    for (field, spoil) in cases {
        let mut c = named("lion").unwrap();
        spoil(&mut c);
        let e = c.check().expect_err(field).to_string();
        assert!(e.starts_with(field), "{field}: {e}");
    }
}

#[test]
fn runner_functions_given_the_other_task_kind_return_an_error() {
    let progress = AtomicU64::new(0);
    let stop = AtomicBool::new(false);
    let shrink = |name: &str| {
        let mut c = named(name).unwrap();
        c.runs = 1;
        c.trials = 2;
        c.check().unwrap()
    };
    let (chain, blocks) = (shrink("chain-free"), shrink("lion"));
    let blocks_wanted = |e: WrongTask| {
        assert_eq!((e.wanted, e.got), ("blocks", "chain"), "{e}");
        assert!(e.to_string().starts_with("task.kind: "), "{e}");
    };
    blocks_wanted(BlocksRun::new(&chain, 0).err().unwrap());
    blocks_wanted(run_blocks(&chain, 0..1, 1, &progress).unwrap_err());
    blocks_wanted(run_blocks_run(&chain, 0, None, &progress).unwrap_err());
    blocks_wanted(run_blocks_run_until(&chain, 0, None, &progress, &stop).unwrap_err());
    let random = |_| RandomAgent;
    blocks_wanted(run_blocks_with(&chain, 0..1, 1, random, &progress).unwrap_err());
    blocks_wanted(run_blocks_run_with(&chain, 0, None, RandomAgent, &progress, &stop).unwrap_err());
    let chain_wanted = |e: WrongTask| assert_eq!((e.wanted, e.got), ("chain", "blocks"), "{e}");
    chain_wanted(run_chain(&blocks, 0..1, 1, &progress).unwrap_err());
    chain_wanted(run_chain_run(&blocks, 0, &progress).unwrap_err());
    chain_wanted(run_chain_run_until(&blocks, 0, &progress, &stop).unwrap_err());
    // Each kind through its own functions, and both through the result-folder runner.
    assert_eq!(run_blocks(&blocks, 0..1, 1, &progress).unwrap().len(), 2);
    assert_eq!(run_chain(&chain, 0..1, 1, &progress).unwrap().len(), 2);
    for exp in [&blocks, &chain] {
        let out = support::temp_dir("checked", &exp.name);
        let manifest = run_and_write_with(exp, &out, RunOptions::default())
            .unwrap()
            .unwrap();
        assert_eq!(manifest.config, *exp.config());
        std::fs::remove_dir_all(&out).unwrap();
    }
}

#[test]
fn a_folder_another_writer_holds_is_refused_and_left_alone() {
    use deictic_experiments::run::{merge, FolderLock, RunError};
    let mut c = named("lion").unwrap();
    (c.runs, c.trials) = (2, 5);
    let c = c.check().unwrap();
    let out = support::temp_dir("checked", "locked");
    assert!(
        !FolderLock::is_held(&out.join("missing")),
        "a folder that does not exist"
    );
    assert!(!FolderLock::is_held(&out), "a folder nobody locked");
    let held = FolderLock::acquire(&out).unwrap();
    assert!(FolderLock::is_held(&out));
    let e = run_and_write_with(&c, &out, RunOptions::default()).unwrap_err();
    assert!(matches!(e, RunError::Busy(_)), "{e}");
    assert!(e.to_string().contains("another deictic process"), "{e}");
    assert_eq!(
        std::fs::read_dir(&out).unwrap().count(),
        0,
        "nothing written"
    );
    // merge takes the same lock before it writes.
    let shard = support::temp_dir("checked", "locked-shard");
    let options = RunOptions {
        shard: Some(deictic_experiments::run::Shard::parse("0/1").unwrap()),
        ..RunOptions::default()
    };
    assert!(run_and_write_with(&c, &shard, options).unwrap().is_none());
    let e = merge(std::slice::from_ref(&shard), &out).unwrap_err();
    assert!(matches!(e, RunError::Busy(_)), "{e}");
    drop(held);
    assert!(!FolderLock::is_held(&out), "released when dropped");
    assert!(merge(std::slice::from_ref(&shard), &out).is_ok());
    for d in [&out, &shard] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn a_learner_built_from_bad_parameters_is_an_error_not_a_panic() {
    let LearnerConfig::Lion(mut p) = named("lion").unwrap().learner else {
        unreachable!("lion runs the lion")
    };
    p.gamma = 1.5;
    let e = deictic_experiments::runner::AnyLearner::new(&LearnerConfig::Lion(p), 8, 6)
        .expect_err("gamma 1.5 is refused");
    assert_eq!((e.field(), e.value()), ("gamma", 1.5));
}

#[test]
fn a_result_folder_rewritten_halfway_has_no_manifest_and_keeps_no_stale_files() {
    use deictic_experiments::output::{write_results, RunData};
    let out = support::temp_dir("checked", "rewrite");
    let empty = RunData::Blocks {
        trials: vec![],
        evaluation: vec![],
    };
    let evaluated = named("lion-evaluated").unwrap().check().unwrap();
    write_results(&out, &evaluated, &empty, 0.0, 1).unwrap();
    assert!(out.join("manifest.json").is_file() && out.join("evaluation.csv").is_file());
    // Another config over it, failing halfway: summary.csv cannot be replaced.
    std::fs::remove_file(out.join("summary.csv")).unwrap();
    std::fs::create_dir_all(out.join("summary.csv").join("in-the-way")).unwrap();
    let mut other = named("lion").unwrap();
    other.seed = 7;
    let other = other.check().unwrap();
    write_results(&out, &other, &empty, 0.0, 1).expect_err("summary.csv is a folder");
    assert!(
        !out.join("manifest.json").exists(),
        "the old manifest would vouch for the new config.toml"
    );
    // Written whole, the folder has the new config's files only (no report of the old ones).
    std::fs::write(out.join("report.md"), "# lion-evaluated").unwrap();
    std::fs::remove_dir_all(out.join("summary.csv")).unwrap();
    write_results(&out, &other, &empty, 0.0, 1).unwrap();
    assert!(out.join("manifest.json").is_file() && out.join("summary.csv").is_file());
    assert!(
        !out.join("evaluation.csv").exists(),
        "lion has no [evaluation]"
    );
    assert!(!out.join("report.md").exists(), "the old results' report");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn public_functions_given_an_unchecked_config_return_an_error_not_a_panic() {
    use deictic_experiments::consistency::{analysable, chain_config_analysis, AnalysisError};
    use deictic_experiments::output::{write_results, RunData};
    // to_toml of an unchecked config checks it first: TOML cannot hold a seed above i64::MAX.
    let mut huge_seed = named("lion").unwrap();
    huge_seed.seed = u64::MAX;
    let e = huge_seed.to_toml().expect_err("seed above i64::MAX");
    assert!(e.to_string().starts_with("seed"), "{e}");
    // write_results takes only a checked config; a checked one writes.
    let out = support::temp_dir("checked", "write");
    let data = RunData::Blocks {
        trials: vec![],
        evaluation: vec![],
    };
    write_results(
        &out,
        &named("lion").unwrap().check().unwrap(),
        &data,
        0.0,
        1,
    )
    .unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    // The chain analysis of a chain with γ = 1.5 or no states, the blocks analysis of a bad
    // config: errors naming the field.
    let spoil_chain: Vec<(&str, Spoil)> = vec![
        (
            "learner.gamma",
            Box::new(|c| match &mut c.learner {
                LearnerConfig::PlainQ(p) => p.gamma = 1.5,
                LearnerConfig::Lion(p) => p.gamma = 1.5,
                other => panic!("chain-free runs {other:?}"),
            }),
        ),
        (
            "task.length",
            Box::new(|c| {
                if let TaskConfig::Chain { length, .. } = &mut c.task {
                    *length = 0;
                }
            }),
        ),
    ];
    for (field, spoil) in spoil_chain {
        let mut c = named("chain-free").unwrap();
        spoil(&mut c);
        let e = chain_config_analysis(&c).map(|_| ()).expect_err(field);
        assert!(matches!(e, AnalysisError::Config(_)), "{field}: {e}");
        assert!(e.to_string().contains(field), "{field}: {e}");
    }
    let mut c = named("lion").unwrap();
    c.n_quit = 0;
    let e = analysable(&c, None).expect_err("n_quit = 0");
    assert!(e.to_string().contains("n_quit"), "{e}");
}

#[test]
fn an_oracle_lion_run_without_labels_computes_them() {
    use deictic_experiments::runner::{run_blocks_run_records, DecisionLabels};
    use deictic_experiments::values::train_run;
    use deictic_learners::OracleMode;
    let mut c = named("lion").unwrap();
    c.runs = 1;
    c.trials = 3;
    if let LearnerConfig::Lion(p) = &mut c.learner {
        p.oracle = OracleMode::Both;
    }
    let exp = c.check().unwrap();
    let progress = AtomicU64::new(0);
    let stop = AtomicBool::new(false);
    let labels = DecisionLabels::for_task(&exp.task).unwrap();
    let given = run_blocks_run(&exp, 0, Some(&labels), &progress).unwrap();
    let own = run_blocks_run(&exp, 0, None, &progress).unwrap();
    // The same decisions; the labelled/inconsistent columns are filled only when labels are given.
    let decisions = |r: &Vec<deictic_experiments::records::TrialRecord>| {
        r.iter()
            .map(|t| (t.steps, t.perceptual_actions, t.updates, t.suppressions))
            .collect::<Vec<_>>()
    };
    assert_eq!(decisions(&given), decisions(&own));
    let labelled = |r: &Vec<deictic_experiments::records::TrialRecord>| {
        r.iter()
            .map(|t| t.labelled.iter().sum::<u32>())
            .sum::<u32>()
    };
    assert!(
        labelled(&given) > 0,
        "labels given, the updates are labelled"
    );
    assert_eq!(labelled(&own), 0, "no labels given, none written");
    assert!(run_blocks_run_until(&exp, 0, None, &progress, &stop)
        .unwrap()
        .is_some());
    assert!(run_blocks_run_records(&exp, 0, None, &progress, &stop)
        .unwrap()
        .is_some());
    // The run is trained without labels too, updating decisions in its three trials.
    let (_, updated) = train_run(&exp, 0, None, 0).unwrap();
    assert!(!updated.is_empty());
}

#[test]
fn a_run_over_another_configs_results_is_refused_under_the_lock_unless_forced() {
    use deictic_experiments::run::RunError;
    let small = |seed: u64| {
        let mut c = named("random").unwrap();
        (c.runs, c.trials, c.seed) = (2, 5, seed);
        c.check().unwrap()
    };
    let (a, b) = (small(1), small(2));
    let out = support::temp_dir("checked", "other-results");
    run_and_write_with(&a, &out, RunOptions::default()).unwrap();
    let before = std::fs::read(out.join("manifest.json")).unwrap();
    // The same config again rewrites the same results.
    run_and_write_with(&a, &out, RunOptions::default()).unwrap();
    // Another config is refused and the folder left as it was: a caller's check before the lock
    // (the CLI's) cannot see what another process wrote in the meantime.
    let e = run_and_write_with(&b, &out, RunOptions::default()).unwrap_err();
    assert!(matches!(e, RunError::Occupied(_)), "{e}");
    assert!(
        e.to_string().contains("the results of a different config"),
        "{e}"
    );
    let m = deictic_experiments::output::read_manifest(&out).unwrap();
    assert_eq!(m.config, *a.config());
    assert!(
        !out.join("runs").exists(),
        "no saved runs of the refused config"
    );
    // A manifest that cannot be read is not overwritten without force either.
    std::fs::write(out.join("manifest.json"), b"{").unwrap();
    let e = run_and_write_with(&b, &out, RunOptions::default()).unwrap_err();
    assert!(e.to_string().contains("cannot be read"), "{e}");
    std::fs::write(out.join("manifest.json"), &before).unwrap();
    // With force the new config's results replace them.
    let forced = RunOptions {
        force: true,
        ..RunOptions::default()
    };
    let m = run_and_write_with(&b, &out, forced).unwrap().unwrap();
    assert_eq!(m.config, *b.config());
    std::fs::remove_dir_all(&out).unwrap();
}
