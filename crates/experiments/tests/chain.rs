//! The generalised chain through the runner (docs/model.md section 8b): every learner kind runs on
//! the long chain with and without the look, seeded, the same bits on one thread or two and in a
//! shard; the trajectory the records read is the one documented, by hand; and the records of the
//! paper's chain keep plain Q's values.

use deictic_experiments::config::{named, ExperimentConfig, LearnerConfig, TaskConfig};
use deictic_experiments::runner::{chain_perception, run_chain, ChainTrajectory};
use deictic_learners::{Learner, QTable, TrialLimits, TrialMode, TrialReport};
use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;
use std::sync::atomic::AtomicU64;

/// A small version of a named experiment: `runs` runs of `trials` trials.
fn small(name: &str, runs: u32, trials: u32) -> ExperimentConfig {
    ExperimentConfig {
        runs,
        trials,
        ..named(name).unwrap()
    }
}

#[test]
fn every_learner_runs_on_the_long_chain_seeded_and_the_same_on_any_thread_count_and_shard() {
    let progress = AtomicU64::new(0);
    for name in deictic_experiments::config::names::CHAIN_LONG {
        let config = small(name, 6, 60).check().unwrap();
        let one = run_chain(&config, 0..6, 1, &progress).unwrap();
        let two = run_chain(&config, 0..6, 2, &progress).unwrap();
        assert_eq!(one.len(), 6 * 60, "{name}");
        // Bit for bit (NaN would make == fail, and no learner here has none).
        assert_eq!(one, two, "{name}");
        // Runs 1..3 alone (a shard) are the same as in the whole.
        let shard = run_chain(&config, 1..3, 2, &progress).unwrap();
        assert_eq!(&one[60..180], &shard[..], "{name}: a shard");
        for r in &one {
            assert_eq!((r.values.len(), r.greedy.len()), (12, 12), "{name}");
            assert!(
                r.values.iter().all(|v| v.is_finite()),
                "{name}: {:?}",
                r.values
            );
            assert!(r.greedy.iter().all(|&g| g <= 1), "{name}");
            assert!(r.steps >= 12 && r.steps <= 100, "{name}: {} steps", r.steps);
        }
        // The same master seed gives the same records; another gives others.
        let again = run_chain(&config, 0..6, 1, &progress).unwrap();
        assert_eq!(one, again, "{name}");
        let other = ExperimentConfig {
            seed: 7,
            ..config.config().clone()
        }
        .check()
        .unwrap();
        assert_ne!(
            run_chain(&other, 0..6, 1, &progress).unwrap(),
            one,
            "{name}"
        );
        // Learning happens: after 60 trials some state's value is above 0.
        assert!(
            one.iter().any(|r| r.values.iter().any(|&v| v > 0.0)),
            "{name}"
        );
    }
}

#[test]
fn the_lions_perceptual_cycle_on_the_long_chain_is_one_look_per_overt_step() {
    // cycle_length 1: one look per perceptual cycle, which the records do not count as steps.
    let config = small("chain-long-lion", 2, 30).check().unwrap();
    let perception = chain_perception(&config).unwrap();
    assert!(perception.reveals());
    let mut env = deictic_perception::Embodied::new(
        deictic_mdp::Chain::new(12, 5000.0),
        perception,
        deictic_mdp::ChainState(0),
    );
    let LearnerConfig::Lion(p) = config.learner else {
        panic!("chain-long-lion is a lion");
    };
    let mut lion = deictic_learners::Lion::new(p, env.n_overt(), env.n_perceptual()).unwrap();
    let mut rng = deictic_experiments::runner::run_rng(config.seed, 0);
    let mut report = TrialReport::default();
    let limits = TrialLimits {
        n_quit: config.n_quit,
        max_actions: config.max_actions,
    };
    // Perceptual cycles: one on the start state and one after each overt step, except after
    // the step that enters the goal (a truncated trial bootstraps from the views after its
    // last step, so it has one more).
    let (mut solved, mut truncated) = (0, 0);
    for _ in 0..30 {
        env.reset(&mut rng);
        lion.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
        if report.solved {
            solved += 1;
            assert_eq!(report.perceptual_actions, report.steps);
        } else {
            truncated += 1;
            assert_eq!(report.steps, config.n_quit);
            assert_eq!(report.perceptual_actions, report.steps + 1);
        }
    }
    assert!(
        solved > 0 && truncated > 0,
        "{solved} solved, {truncated} truncated"
    );
}

/// A learner whose values are a function of the history it is asked about: the sum of the
/// history's elements for a_l, its length for a_r (so each history the trajectory reads is seen in
/// the record).
struct Echo;

impl Learner for Echo {
    fn run_trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        _env: &mut E,
        _limits: TrialLimits,
        _rng: &mut R,
        report: &mut TrialReport,
        _mode: TrialMode,
    ) {
        report.clear();
    }

    fn table(&self) -> Option<&QTable> {
        None
    }

    fn values_after(&self, history: &[u32]) -> Option<Vec<f64>> {
        let sum: u32 = history.iter().sum();
        Some(vec![sum as f64, history.len() as f64, -1.0])
    }
}

#[test]
fn the_trajectory_is_the_documented_one_by_hand() {
    // Length 12, s2~s5 and s7~s10, with the look: at step t the aliased view x_t ends
    // [x_0, look, y_0, a_r, x_1, look, y_1, a_r, …, x_t] and the revealed one adds [look, y_t].
    let config = named("chain-long-lion").unwrap();
    let perception = chain_perception(&config).unwrap();
    let trajectory = ChainTrajectory::new(&perception, 12);
    let (look, right) = (2, 1);
    assert_eq!(trajectory.views(0), [vec![0], vec![0, look, 256]]);
    assert_eq!(
        trajectory.views(1),
        [
            vec![0, look, 256, right, 1],
            vec![0, look, 256, right, 1, look, 257]
        ]
    );
    // s5 is first seen as s'2,5 (internal state 2), then as itself, 256 + 5.
    let five = &trajectory.views(5)[1];
    assert_eq!(&five[five.len() - 3..], [2, look, 261]);
    // Without the look: one history per step, [x_0, a_r, x_1, …, x_t].
    let blind = chain_perception(&named("chain-long-q").unwrap()).unwrap();
    let trajectory_blind = ChainTrajectory::new(&blind, 12);
    assert_eq!(
        trajectory_blind.views(6),
        [vec![
            0, right, 1, right, 2, right, 3, right, 4, right, 2, right, 6
        ]]
    );
    // What the record reads: the best view's value (the longer history: its length), and a_r
    // iff the best Q(·, a_r) is at least the best Q(·, a_l) (here the sum is larger: a_l).
    let (values, greedy) = trajectory.read(&Echo, false);
    assert_eq!(values[0], 258.0); // a_l of [0, 2, 256] sums to 258, above every a_r
    assert_eq!(greedy[0], 0);
    let (values, greedy) = trajectory_blind.read(&Echo, true);
    // Held at a_r: the value is Q(x, a_r) = the history's length, 2t + 1.
    assert_eq!(values[3], 7.0);
    assert_eq!(greedy[0], 1); // [0]: a_l = 0, a_r = 1
}

#[test]
fn the_full_state_baseline_sees_the_chain_unaliased_and_the_others_see_its_pairs() {
    let full = named("chain-long-full-state").unwrap();
    let p = chain_perception(&full).unwrap();
    for k in 0..12 {
        assert_eq!(
            p.views(&deictic_mdp::ChainState(k))[0],
            InternalState(k as u32)
        );
    }
    let q = chain_perception(&named("chain-long-q").unwrap()).unwrap();
    assert_eq!(q.views(&deictic_mdp::ChainState(10)), [InternalState(7)]);
    assert!(!q.reveals());
    assert_eq!(q.look(), None::<InternalAction>);
    let TaskConfig::Chain { reveal, .. } = full.task else {
        panic!("a chain task");
    };
    assert!(reveal);
}
