//! The greedy evaluation mode of every learner (our option beside the paper's exploration rule,
//! docs/model.md section 9.2): a greedy trial follows the policy (no random overt action, p = p' =
//! 1), changes no action value and adds no row, on the 4-block task with the Figure 3 system.

use deictic_blocks::{BlocksTask, PileGenerator};
use deictic_learners::{
    Learner, Lion, LionParams, PlainQParams, QLearner, QTable, TraceEvent, TrialLimits, TrialMode,
    TrialReport, VarianceParams, VarianceSubtraction,
};
use deictic_perception::{Embodied, Figure3};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

const LIMITS: TrialLimits = TrialLimits {
    n_quit: 30,
    max_actions: 300,
};

fn env(rng: &mut Pcg64Mcg) -> Embodied<BlocksTask, Figure3> {
    let task = BlocksTask {
        generator: PileGenerator::ClassUniform { n_blocks: 4 },
        ..BlocksTask::default()
    };
    Embodied::new(task, Figure3::default(), task.generator.generate(rng))
}

/// Every (state, row) of a table, for comparison.
fn snapshot(table: Option<&QTable>) -> Vec<(u32, Vec<f64>)> {
    table
        .map(|t| {
            t.entries()
                .into_iter()
                .map(|(s, r)| (s.0, r.to_vec()))
                .collect()
        })
        .unwrap_or_default()
}

/// Trains `learner` for 150 trials, then runs 40 greedy trials and 40 learning ones, tracing the
/// overt decisions. Returns (random overt decisions in greedy trials, in learning trials, greedy
/// trials solved).
fn check<L: Learner>(mut learner: L, name: &str) -> (usize, usize, usize) {
    let mut rng = Pcg64Mcg::seed_from_u64(41);
    let mut env = env(&mut rng);
    let mut report = TrialReport::default();
    for _ in 0..150 {
        env.reset(&mut rng);
        learner.run_trial(&mut env, LIMITS, &mut rng, &mut report, TrialMode::Learn);
    }
    let before = snapshot(learner.table());
    assert!(!before.is_empty(), "{name}: training filled the table");
    let random_decisions = |report: &TrialReport| {
        report
            .trace
            .iter()
            .filter(|e| matches!(e, TraceEvent::Overt { random: true, .. }))
            .count()
    };
    report.record_trace = true;
    let (mut greedy_random, mut solved) = (0, 0);
    for _ in 0..40 {
        env.reset(&mut rng);
        learner.run_trial(&mut env, LIMITS, &mut rng, &mut report, TrialMode::Greedy);
        assert!(
            report.updates.is_empty(),
            "{name}: a greedy trial updates nothing"
        );
        assert!(
            !report
                .trace
                .iter()
                .any(|e| matches!(e, TraceEvent::Update(_))),
            "{name}"
        );
        // Plain Q mixes perceptual actions into its one cycle, so a greedy trial can spend its
        // whole max_actions on them and take no overt step; it still ran.
        assert!(
            report.steps + report.perceptual_actions >= 1 && report.steps <= LIMITS.n_quit,
            "{name}"
        );
        greedy_random += random_decisions(&report);
        solved += report.solved as usize;
    }
    assert_eq!(
        snapshot(learner.table()),
        before,
        "{name}: greedy trials leave every value and row as they were"
    );
    let mut learning_random = 0;
    for _ in 0..40 {
        env.reset(&mut rng);
        learner.run_trial(&mut env, LIMITS, &mut rng, &mut report, TrialMode::Learn);
        learning_random += random_decisions(&report);
    }
    assert_ne!(
        snapshot(learner.table()),
        before,
        "{name}: learning trials do change the table"
    );
    (greedy_random, learning_random, solved)
}

#[test]
fn greedy_trials_follow_the_policy_and_change_nothing() {
    let lion = Lion::new(LionParams::default(), 8, 6).unwrap();
    let variance = VarianceSubtraction::new(VarianceParams::default(), 8, 6).unwrap();
    let plain = QLearner::new(PlainQParams::default(), 8, 6).unwrap();
    let (g, l, _) = check(lion, "lion");
    assert_eq!(g, 0, "the lion took random overt actions in greedy trials");
    assert!(l > 0, "with p = 0.9 some overt decisions are random");
    let (g, l, _) = check(variance, "variance subtraction");
    assert_eq!(g, 0);
    assert!(l > 0);
    // Plain Q records no trace; the checks on its table and updates still apply.
    check(plain, "plain Q");
}

#[test]
fn greedy_trials_are_deterministic_for_a_seed() {
    let run = || {
        let mut rng = Pcg64Mcg::seed_from_u64(7);
        let mut env = env(&mut rng);
        let mut lion = Lion::new(LionParams::default(), 8, 6).unwrap();
        let mut report = TrialReport::default();
        let mut out = Vec::new();
        for t in 0..120 {
            env.reset(&mut rng);
            if t % 10 == 9 {
                lion.run_trial(&mut env, LIMITS, &mut rng, &mut report, TrialMode::Greedy);
            } else {
                lion.run_trial(&mut env, LIMITS, &mut rng, &mut report, TrialMode::Learn);
            }
            out.push((report.steps, report.perceptual_actions, report.solved));
        }
        out
    };
    assert_eq!(run(), run());
}
