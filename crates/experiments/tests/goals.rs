//! The blocks tasks beyond the paper's goal (docs/model.md section 10b) through the runner: every
//! trial starts on a pile the goal admits, its class and optimal steps are the goal's, a solved
//! trial ends in a goal state, the records are the same bits for any thread count and shard, and
//! the oracle lion and the teacher run on them; a goal with piles it cannot take is refused naming
//! the field.

use deictic_blocks::{Goal, PileGenerator};
use deictic_experiments::config::{
    goal_experiment_name, named, names, ExperimentConfig, LearnerConfig, TaskConfig, TeacherConfig,
    COMPARED_LEARNERS, OTHER_GOALS,
};
use deictic_experiments::runner::{optimal_steps, run_blocks, BlocksRun};
use deictic_learners::{Learner, OracleMode, TrialMode, TrialReport};
use std::sync::atomic::AtomicU64;

fn small(name: &str, runs: u32, trials: u32) -> ExperimentConfig {
    let mut c = named(name).unwrap();
    c.runs = runs;
    c.trials = trials;
    c
}

fn with_goal(mut c: ExperimentConfig, goal: Goal) -> ExperimentConfig {
    let TaskConfig::Blocks { goal: g, .. } = &mut c.task else {
        panic!("a blocks task")
    };
    *g = goal;
    c
}

#[test]
fn every_trial_starts_on_an_admitted_pile_with_the_goals_class_and_optimum() {
    for (goal, suffix) in OTHER_GOALS {
        let config = small(&goal_experiment_name(names::LION, suffix), 1, 200)
            .check()
            .unwrap();
        let mut run = BlocksRun::new(&config, 0).unwrap();
        let mut solved = 0;
        for trial in 0..200 {
            let (class, optimum) = run.next_trial();
            let pile = run.env.state().clone();
            assert!(goal.admits(&pile), "{goal:?} trial {trial}: {pile}");
            assert_eq!(Some(class), goal.class(&pile), "{pile}");
            assert_eq!(optimum, optimal_steps(&run.task, &run.sm, &pile));
            // The optimum is at least one overt action per grasp and place a move needs.
            let moves = goal.fewest_grasps(&pile).unwrap() as u32;
            assert!(optimum >= 2 * moves, "{pile}: {optimum} < 2 x {moves}");
            let mut report = TrialReport::default();
            let mut rng = run.rng.clone();
            run.learner.run_trial(
                &mut run.env,
                run.limits,
                &mut rng,
                &mut report,
                TrialMode::Learn,
            );
            run.rng = rng;
            if report.solved {
                solved += 1;
                assert!(goal.is_met(run.env.state()), "{}", run.env.state());
                assert!(report.steps >= optimum);
            }
        }
        assert!(solved > 0, "{goal:?}: some trial of 200 is solved");
    }
}

#[test]
fn the_goals_experiments_give_the_same_records_for_any_thread_count_and_shard() {
    let progress = AtomicU64::new(0);
    for (_, suffix) in OTHER_GOALS {
        for base in COMPARED_LEARNERS {
            let c = small(&goal_experiment_name(base, suffix), 3, 40)
                .check()
                .unwrap();
            let one = run_blocks(&c, 0..3, 1, &progress).unwrap();
            let two = run_blocks(&c, 0..3, 2, &progress).unwrap();
            assert_eq!(one, two, "{}", c.name);
            assert_eq!(one.len(), 120);
            // Runs 1..3 alone (a shard) are the same as in the whole.
            let shard = run_blocks(&c, 1..3, 2, &progress).unwrap();
            assert_eq!(&one[40..], &shard[..], "{}: a shard", c.name);
            let paper =
                run_blocks(&small(base, 3, 40).check().unwrap(), 0..3, 1, &progress).unwrap();
            assert_ne!(one, paper, "{}: another task, other records", c.name);
        }
    }
}

#[test]
fn the_oracle_lion_and_the_teacher_run_on_the_other_goals() {
    let progress = AtomicU64::new(0);
    for (goal, _) in OTHER_GOALS {
        let mut oracle = with_goal(small(names::LION, 2, 60), goal);
        let LearnerConfig::Lion(p) = &mut oracle.learner else {
            panic!("lion")
        };
        p.oracle = OracleMode::Both;
        let records = run_blocks(&oracle.check().unwrap(), 0..2, 2, &progress).unwrap();
        assert!(records.iter().any(|r| r.labelled.iter().sum::<u32>() > 0));
        let mut taught = with_goal(small(names::LION, 2, 60), goal);
        let TaskConfig::Blocks { teacher, .. } = &mut taught.task else {
            unreachable!()
        };
        *teacher = TeacherConfig {
            trials: 30,
            reward: 250.0,
        };
        let quiet = with_goal(small(names::LION, 2, 60), goal);
        let a = run_blocks(&taught.check().unwrap(), 0..2, 1, &progress).unwrap();
        let b = run_blocks(&quiet.check().unwrap(), 0..2, 1, &progress).unwrap();
        assert_ne!(a, b, "{goal:?}: the teacher changes what is learned");
    }
}

#[test]
fn a_goal_beyond_the_papers_refuses_piles_it_cannot_take() {
    let lion = named(names::LION).unwrap();
    for generator in [
        PileGenerator::ClassUniform { n_blocks: 1 },
        PileGenerator::Unbiased { n_blocks: 6 },
        PileGenerator::Outliers {
            n_blocks: 4,
            min_outliers: 0,
            max_outliers: 2,
        },
    ] {
        let mut c = with_goal(lion.clone(), Goal::GreenOnBlue);
        let TaskConfig::Blocks { generator: g, .. } = &mut c.task else {
            unreachable!()
        };
        *g = generator;
        let e = c.check().unwrap_err().to_string();
        assert!(
            e.contains("task.goal") && e.contains("2 to 5 blocks"),
            "{generator:?}: {e}"
        );
    }
    let text = lion
        .to_toml()
        .unwrap()
        .replace("[task]\n", "[task]\ngoal = \"stack-everything\"\n");
    let e = ExperimentConfig::from_toml(&text).unwrap_err().to_string();
    assert!(e.contains("goal") && e.contains("green-on-blue"), "{e}");
}
