//! The later learners through the runner: windowed Q with a window of one gives the
//! records of plain Q, every new learner's records are the same bits for any thread count, the
//! full-state baseline sees more states than the Figure 3 system shows, Utile Suffix Memory grows
//! its tree on the blocks task within its caps, and each new parameter
//! out of its range is refused naming its field.

use deictic_experiments::config::{named, names, Experiment, ExperimentConfig, LearnerConfig};
use deictic_experiments::full_state::{FullState, FullStateIds};
use deictic_experiments::records::TrialRecord;
use deictic_experiments::runner::{run_blocks, BlocksRun};
use deictic_learners::{
    Learner, OvertSarsa, QLearner, TrialMode, TrialReport, UtileSuffixMemory, WindowedQParams,
};
use std::sync::atomic::AtomicU64;

fn small(name: &str, runs: u32, trials: u32) -> ExperimentConfig {
    let mut c = named(name).unwrap();
    c.runs = runs;
    c.trials = trials;
    c
}

/// Run 0 of `c` through the runner, then its trials again by hand: for each record, the run's
/// next pile (asserted to be the recorded class), `trial` running the learner on it into the
/// report, and the steps and outcome asserted to be those recorded. Returns the records.
fn replayed(
    c: &Experiment,
    mut trial: impl FnMut(&mut BlocksRun, &mut TrialReport, &TrialRecord),
) -> Vec<TrialRecord> {
    let progress = AtomicU64::new(0);
    let records = run_blocks(c, 0..1, 1, &progress).unwrap();
    let mut run = BlocksRun::new(c, 0).unwrap();
    let mut report = TrialReport::default();
    for r in &records {
        let (class, _) = run.next_trial();
        assert_eq!(class, r.class);
        trial(&mut run, &mut report, r);
        assert_eq!((report.steps, report.solved), (r.steps, r.solved));
    }
    records
}

#[test]
fn a_window_of_one_gives_the_records_of_plain_q() {
    let plain = small(names::PLAIN_Q, 3, 150);
    let LearnerConfig::PlainQ(p) = plain.learner else {
        panic!("plain-q is plain Q")
    };
    let mut windowed = plain.clone();
    windowed.learner = LearnerConfig::WindowedQ(WindowedQParams {
        window: 1,
        alpha: p.alpha,
        gamma: p.gamma,
        p: p.p,
        initial_value: p.initial_value,
        ties: p.ties,
        truncation: p.truncation,
    });
    let progress = AtomicU64::new(0);
    let a = run_blocks(&plain.check().unwrap(), 0..3, 2, &progress).unwrap();
    let b = run_blocks(&windowed.check().unwrap(), 0..3, 2, &progress).unwrap();
    assert_eq!(a.len(), 450);
    assert_eq!(a, b);
    assert!(
        a.iter().any(|r| r.labelled.iter().sum::<u32>() > 0),
        "the consistency labels apply to both (events name the internal state)"
    );
}

#[test]
fn the_new_learners_give_the_same_records_for_any_thread_count_and_differ_from_plain_q() {
    let progress = AtomicU64::new(0);
    let plain = run_blocks(
        &small(names::PLAIN_Q, 4, 60).check().unwrap(),
        0..4,
        1,
        &progress,
    )
    .unwrap();
    for name in [
        names::SARSA_LAMBDA,
        names::SARSA_LAMBDA_OVERT,
        names::WINDOWED_Q_2,
        names::FULL_STATE_Q,
        names::USM,
    ] {
        let c = small(name, 4, 60).check().unwrap();
        let one = run_blocks(&c, 0..4, 1, &progress).unwrap();
        let two = run_blocks(&c, 0..4, 2, &progress).unwrap();
        assert_eq!(one, two, "{name}");
        // Runs 2..4 alone (a shard) are the same as in the whole.
        let shard = run_blocks(&c, 2..4, 2, &progress).unwrap();
        assert_eq!(&one[120..], &shard[..], "{name}");
        assert_ne!(one, plain, "{name} is not plain Q");
        // The piles are the run's (the learner draws from the run's generator only after
        // them): each run's first pile is plain Q's.
        for run in 0..4 {
            let (a, b) = (&one[run * 60], &plain[run * 60]);
            assert_eq!((a.run, a.trial), (run as u32, 0));
            assert_eq!(
                (a.class, a.optimal_steps),
                (b.class, b.optimal_steps),
                "{name} run {run}"
            );
        }
    }
}

#[test]
fn the_full_state_baseline_gets_no_consistency_labels_and_sees_more_states() {
    let c = small(names::FULL_STATE_Q, 1, 100).check().unwrap();
    // The trials by hand: the full-state ids outnumber the Figure 3 states seen.
    let ids = FullStateIds::new();
    let LearnerConfig::FullStateQ(p) = c.learner else {
        panic!("full-state-q")
    };
    let mut q = QLearner::new(p, 8, 6).unwrap();
    let mut figure3 = std::collections::HashSet::new();
    let records = replayed(&c, |run, report, _| {
        figure3.insert(deictic_perception::Environment::observe(&run.env));
        q.run_trial(
            &mut FullState::new(&mut run.env, &ids),
            run.limits,
            &mut run.rng,
            report,
            TrialMode::Learn,
        );
    });
    assert!(records.iter().all(|r| r.labelled == [0; 4]));
    assert!(records.iter().any(|r| r.updates.iter().sum::<u32>() > 0));
    assert!(
        q.table().unwrap().n_states() <= ids.len(),
        "rows only for states seen"
    );
    assert!(ids.len() > figure3.len());
}

#[test]
fn each_new_parameter_out_of_range_is_refused_naming_its_field() {
    let cases = [
        (names::SARSA_LAMBDA, "lambda = 1.5", "learner.lambda"),
        (names::SARSA_LAMBDA, "lambda = -0.5", "learner.lambda"),
        (names::SARSA_LAMBDA, "min_trace = 1.0", "learner.min_trace"),
        (names::SARSA_LAMBDA, "alpha = 0.0", "learner.alpha"),
        (names::SARSA_LAMBDA_OVERT, "lambda = 1.5", "learner.lambda"),
        (
            names::SARSA_LAMBDA_OVERT,
            "min_trace = -0.1",
            "learner.min_trace",
        ),
        (
            names::SARSA_LAMBDA_OVERT,
            "p_prime = 1.5",
            "learner.p_prime",
        ),
        (names::SARSA_LAMBDA_OVERT, "alpha = 2.0", "learner.alpha"),
        (names::SARSA_LAMBDA_OVERT, "gamma = 1.0", "learner.gamma"),
        (
            names::SARSA_LAMBDA_OVERT,
            "cycle_length = 301",
            "learner.cycle_length",
        ),
        (
            names::SARSA_LAMBDA_OVERT,
            "initial_value = 1e13",
            "learner.initial_value",
        ),
        (names::WINDOWED_Q_2, "window = 0", "learner.window"),
        (names::WINDOWED_Q_2, "window = 17", "learner.window"),
        (names::WINDOWED_Q_2, "gamma = 1.0", "learner.gamma"),
        (names::FULL_STATE_Q, "p = 2.0", "learner.p"),
        (
            names::FULL_STATE_Q,
            "initial_value = 1e13",
            "learner.initial_value",
        ),
        (names::USM, "fringe_depth = 0", "learner.fringe_depth"),
        (names::USM, "fringe_depth = 9", "learner.fringe_depth"),
        (names::USM, "significance = 0.0", "learner.significance"),
        (names::USM, "significance = 1.0", "learner.significance"),
        (names::USM, "min_instances = 0", "learner.min_instances"),
        (names::USM, "split_every = 0", "learner.split_every"),
        (names::USM, "max_instances = 0", "learner.max_instances"),
        (
            names::USM,
            "max_instances = 10000001",
            "learner.max_instances",
        ),
        (names::USM, "max_leaves = 0", "learner.max_leaves"),
        (names::USM, "gamma = 1.0", "learner.gamma"),
        (names::USM, "p = -0.5", "learner.p"),
        (names::USM, "initial_value = -1e13", "learner.initial_value"),
    ];
    for (name, line, field) in cases {
        let text = named(name).unwrap().to_toml().unwrap();
        let key = line.split(' ').next().unwrap();
        // Replace the learner's line for `key`, or add it under [learner].
        let mut replaced = false;
        let mut out = String::new();
        let mut in_learner = false;
        for l in text.lines() {
            if l.starts_with('[') {
                in_learner = l == "[learner]";
            }
            if in_learner && l.starts_with(&format!("{key} =")) {
                out.push_str(line);
                replaced = true;
            } else {
                out.push_str(l);
            }
            out.push('\n');
            if l == "[learner]" && !text.contains(&format!("\n{key} =")) {
                out.push_str(line);
                out.push('\n');
                replaced = true;
            }
        }
        assert!(replaced, "{name}: {key} in\n{text}");
        let e = ExperimentConfig::from_toml(&out)
            .and_then(|c| c.check().map(|_| ()))
            .expect_err(line)
            .to_string();
        assert!(e.starts_with(&format!("{field} = ")), "{line}: {e}");
        assert!(e.contains("must"), "{line}: {e}");
    }
}

#[test]
fn the_new_kinds_round_trip_through_toml_and_a_stray_field_is_refused() {
    for name in [
        names::SARSA_LAMBDA,
        names::SARSA_LAMBDA_OVERT,
        names::WINDOWED_Q_2,
        names::FULL_STATE_Q,
        names::USM,
    ] {
        let c = named(name).unwrap();
        let text = c.to_toml().unwrap();
        assert!(text.contains(&format!("kind = \"{}\"", c.learner.kind())));
        assert_eq!(ExperimentConfig::from_toml(&text).unwrap(), c);
    }
    let text = named(names::FULL_STATE_Q)
        .unwrap()
        .to_toml()
        .unwrap()
        .replace("[learner]\n", "[learner]\nlambda = 0.5\n");
    let e = ExperimentConfig::from_toml(&text).unwrap_err().to_string();
    assert!(e.contains("lambda"), "{e}");
}

#[test]
fn usm_has_no_learning_rate_and_refuses_one() {
    let text = named(names::USM)
        .unwrap()
        .to_toml()
        .unwrap()
        .replace("[learner]\n", "[learner]\nalpha = 0.5\n");
    let e = ExperimentConfig::from_toml(&text).unwrap_err().to_string();
    assert!(e.contains("alpha"), "{e}");
}

#[test]
fn usm_on_the_blocks_task_splits_within_its_caps_and_its_events_get_labels() {
    let mut c = small(names::USM, 1, 100);
    let LearnerConfig::Usm(ref mut p) = c.learner else {
        panic!("usm")
    };
    p.max_instances = 5_000;
    let checked = c.check().unwrap();
    // The trials by hand: the learner's tree and store.
    let LearnerConfig::Usm(p) = checked.learner else {
        panic!("usm")
    };
    let mut usm = UtileSuffixMemory::new(p, 8, 6).unwrap();
    let mut seen = std::collections::BTreeSet::new();
    let records = replayed(&checked, |run, report, _| {
        seen.insert(deictic_perception::Environment::observe(&run.env).0);
        usm.run_trial(
            &mut run.env,
            run.limits,
            &mut run.rng,
            report,
            TrialMode::Learn,
        );
        assert!(
            usm.n_instances() <= 5_000 + 300,
            "the cap, give or take a trial"
        );
    });
    assert!(records.iter().any(|r| r.labelled.iter().sum::<u32>() > 0));
    assert!(
        usm.splits() > 0,
        "history matters somewhere in the blocks task"
    );
    assert!(usm.n_leaves() > seen.len());
}

#[test]
fn the_overt_sarsa_through_the_runner_is_the_learner_by_hand_and_its_updates_get_labels() {
    let c = small(names::SARSA_LAMBDA_OVERT, 1, 100).check().unwrap();
    let LearnerConfig::SarsaLambdaOvert(p) = c.learner else {
        panic!("sarsa-lambda-overt")
    };
    let mut sarsa = OvertSarsa::new(p, 8, 6).unwrap();
    let records = replayed(&c, |run, report, r| {
        sarsa.run_trial(
            &mut run.env,
            run.limits,
            &mut run.rng,
            report,
            TrialMode::Learn,
        );
        assert_eq!(report.perceptual_actions, r.perceptual_actions);
        // n = 4 per cycle: S_0, then one cycle after each overt step but a goal.
        let cycles = report.steps + 1 - u32::from(r.solved);
        assert_eq!(report.perceptual_actions, 4 * cycles);
        assert!(
            report.updates.iter().all(|u| !u.suppressed),
            "no suppression"
        );
    });
    assert!(records.iter().any(|r| r.labelled.iter().sum::<u32>() > 0));
}
