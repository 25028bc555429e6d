//! Known-answer tests that pin each update rule of the learners on hand-computed cases, using the
//! tiny scripted environment of `support`, whose views and rewards are known exactly.

mod support;

use deictic_learners::variance::update_stats;
use deictic_learners::{
    Learner, Lion, LionParams, NonLionError, OracleMode, ParamError, PlainQParams, QLearner,
    Spread, Suppression, TrialMode, TrialReport, VarianceParams, VarianceSubtraction,
};
use deictic_perception::{InternalAction, InternalState};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use support::{s, Script, LIMITS, LOOK, OVERT};

/// Runs one lion trial on the script with p = p' = 1 (greedy) and n = 1 perceptual action, so
/// S_t = {view 10, view 11} in each world state, from a table preset by `preset`.
fn lion_trial(
    params: LionParams,
    preset: &[(InternalState, InternalAction, f64)],
) -> (Lion, TrialReport) {
    let mut lion = Lion::new(params, 1, 1).unwrap();
    for &(st, a, q) in preset {
        lion.table_mut().set(st, a, q);
    }
    let mut env = Script::new();
    let mut rng = Pcg64Mcg::seed_from_u64(0);
    let mut report = TrialReport::default();
    lion.run_trial(&mut env, LIMITS, &mut rng, &mut report, TrialMode::Learn);
    (lion, report)
}

fn greedy_lion() -> LionParams {
    support::greedy_lion(OracleMode::Off)
}

#[test]
fn lion_is_suppressed_to_zero_on_a_negative_error_and_non_lions_move_by_alpha_prime_times_its_error(
) {
    // World 0: views (0,10) Q=80 and (0,11) Q=20; world 1: views (1,10) Q=60, (1,11) Q=0.
    // The lion at world 0 is (0,10) (largest Q). Target = 0 + 0.5·V_E(world 1) where V_E is taken
    // after world 1's perceptual cycle; the perceptual update does not touch overt values, so
    // V_E = max(60, 0) = 60 and target = 30; error = 30 − 80 = −50 < 0: suppress (0,10) to 0;
    // the non-lion (0,11) moves by α'·error = 0.1·(−50): 20 → 15.
    let preset = [
        (s(0, 10), OVERT, 80.0),
        (s(0, 11), OVERT, 20.0),
        (s(1, 10), OVERT, 60.0),
    ];
    let (lion, report) = lion_trial(greedy_lion(), &preset);
    let t = lion.table().unwrap();
    assert_eq!(t.get(s(0, 10), OVERT), 0.0);
    assert!((t.get(s(0, 11), OVERT) - 15.0).abs() < 1e-12);
    let first = report.updates[0];
    assert_eq!(first.state, s(0, 10));
    assert!(first.suppressed);
    assert!((first.error + 50.0).abs() < 1e-12);
    // World 1: lion (1,10) with Q 60, goal reward 100: error 40 ≥ 0: 60 + 0.5·40 = 80; the non-lion
    // (1,11) moves 0 + 0.1·40 = 4.
    assert!(report.solved);
    assert_eq!(report.steps, 2);
    assert!((t.get(s(1, 10), OVERT) - 80.0).abs() < 1e-12);
    assert!((t.get(s(1, 11), OVERT) - 4.0).abs() < 1e-12);
    assert!(!report.updates[1].suppressed);
}

#[test]
fn non_lions_can_move_by_their_own_error() {
    // As above but non-lions use their own error: at world 1, (1,11) moves 0.1·(100 − 0) = 10;
    // at world 0 (suppressed lion) (0,11) moves 0.1·(30 − 20) = 1.
    let params = LionParams {
        non_lion_error: NonLionError::Own,
        ..greedy_lion()
    };
    let preset = [
        (s(0, 10), OVERT, 80.0),
        (s(0, 11), OVERT, 20.0),
        (s(1, 10), OVERT, 60.0),
    ];
    let (lion, _) = lion_trial(params, &preset);
    let t = lion.table().unwrap();
    assert!((t.get(s(0, 11), OVERT) - 21.0).abs() < 1e-12);
    assert!((t.get(s(1, 11), OVERT) - 10.0).abs() < 1e-12);
}

#[test]
fn suppression_variants_and_the_ablation() {
    let preset = [(s(0, 10), OVERT, 80.0), (s(1, 10), OVERT, 60.0)];
    // Off: the 1-step rule on the negative error: 80 + 0.5·(30 − 80) = 55.
    let off = LionParams {
        suppression: Suppression::Off,
        ..greedy_lion()
    };
    let (lion, report) = lion_trial(off, &preset);
    assert!((lion.table().unwrap().get(s(0, 10), OVERT) - 55.0).abs() < 1e-12);
    assert!(!report.updates[0].suppressed);
    // Partial: reset to 95 % of the lower estimate (the target 30): 28.5.
    let partial = LionParams {
        suppression: Suppression::Partial { fraction: 0.95 },
        ..greedy_lion()
    };
    let (lion, _) = lion_trial(partial, &preset);
    assert!((lion.table().unwrap().get(s(0, 10), OVERT) - 28.5).abs() < 1e-12);
    // Threshold 60: error −50 is tolerated: 55; threshold 40: suppressed to 0.
    let tolerant = LionParams {
        suppression: Suppression::Threshold { threshold: 60.0 },
        ..greedy_lion()
    };
    assert!(
        (lion_trial(tolerant, &preset)
            .0
            .table()
            .unwrap()
            .get(s(0, 10), OVERT)
            - 55.0)
            .abs()
            < 1e-12
    );
    let strict = LionParams {
        suppression: Suppression::Threshold { threshold: 40.0 },
        ..greedy_lion()
    };
    assert_eq!(
        lion_trial(strict, &preset)
            .0
            .table()
            .unwrap()
            .get(s(0, 10), OVERT),
        0.0
    );
    // Relative threshold: the error −50 against |Q| = 80. A fraction 0.7 allows −56: tolerated,
    // the 1-step rule gives 55; a fraction 0.5 allows −40: suppressed to 0.
    let relative = |fraction| LionParams {
        suppression: Suppression::RelativeThreshold { fraction },
        ..greedy_lion()
    };
    let (lion, report) = lion_trial(relative(0.7), &preset);
    assert!((lion.table().unwrap().get(s(0, 10), OVERT) - 55.0).abs() < 1e-12);
    assert!(!report.updates[0].suppressed);
    let (lion, report) = lion_trial(relative(0.5), &preset);
    assert_eq!(lion.table().unwrap().get(s(0, 10), OVERT), 0.0);
    assert!(report.updates[0].suppressed);
}

#[test]
fn perceptual_update_moves_toward_the_value_of_the_view_reached() {
    // In world 0 the one perceptual action goes from view 10 to view 11, whose V_I = Q((0,11), overt) = 40:
    // Q((0,10), look) = 0 + 0.5·(40 − 0) = 20. In world 1 from (1,10) to (1,11) with V_I = 0 (unseen): stays 0.
    let preset = [(s(0, 11), OVERT, 40.0)];
    let (lion, report) = lion_trial(greedy_lion(), &preset);
    let t = lion.table().unwrap();
    assert!((t.get(s(0, 10), LOOK) - 20.0).abs() < 1e-12);
    assert_eq!(t.get(s(1, 10), LOOK), 0.0);
    assert_eq!(report.perceptual_actions, 2);
}

#[test]
fn plain_q_one_step_update() {
    // Q(x,a) = 4, target 10, α = 0.5: error 6, Q = 7.
    let mut q = QLearner::new(PlainQParams::default(), 1, 1).unwrap();
    let x = InternalState(3);
    assert_eq!(q.update(x, OVERT, 4.0 / 0.5), 8.0); // from 0: error 8, Q = 4
    let error = q.update(x, OVERT, 10.0);
    assert_eq!(error, 6.0);
    assert_eq!(q.table().unwrap().get(x, OVERT), 7.0);
    // A whole trial on the script with p = 1: ties broken at random between look and overt, so
    // check the invariant the rule gives: the goal decision's value is α·100 after one visit.
    let params = PlainQParams {
        p: 1.0,
        gamma: 0.5,
        ..PlainQParams::default()
    };
    let mut q = QLearner::new(params, 1, 1).unwrap();
    let mut env = Script::at(1);
    let mut rng = Pcg64Mcg::seed_from_u64(3);
    let mut report = TrialReport::default();
    q.run_trial(&mut env, LIMITS, &mut rng, &mut report, TrialMode::Learn);
    assert!(report.solved);
    let last = report.updates.last().unwrap();
    assert_eq!(last.error, 100.0);
    assert_eq!(q.table().unwrap().get(last.state, OVERT), 50.0);
}

#[test]
fn variance_subtraction_statistics_and_ranking() {
    // mean 0, var 0; y = 10, α = 0.5: d = 10, mean 5, var = 0.5·(0 + 0.5·100) = 25.
    let (mut m, mut v) = (0.0, 0.0);
    assert_eq!(update_stats(&mut m, &mut v, 10.0, 0.5), 10.0);
    assert_eq!((m, v), (5.0, 25.0));
    // y = 0: d = −5, mean 2.5, var = 0.5·(25 + 0.5·25) = 18.75.
    update_stats(&mut m, &mut v, 0.0, 0.5);
    assert_eq!((m, v), (2.5, 18.75));
    // Ranking: strength = mean − k·std. Preset a consistent decision (mean 40, var 0) and a
    // varying one (mean 50, var 400 → std 20): with k = 1, 40 > 30, so the consistent one ranks first.
    let vs = VarianceSubtraction::new(VarianceParams::default(), 2, 0).unwrap();
    let mut vs = vs;
    vs.preset(InternalState(1), InternalAction(0), 40.0, 0.0);
    vs.preset(InternalState(1), InternalAction(1), 50.0, 400.0);
    assert_eq!(vs.strength(InternalState(1), InternalAction(0)), 40.0);
    assert_eq!(vs.strength(InternalState(1), InternalAction(1)), 30.0);
    assert_eq!(vs.state_value(InternalState(1)), 40.0);
    let by_variance = VarianceSubtraction::new(
        VarianceParams {
            spread: Spread::Variance,
            k: 0.01,
            ..VarianceParams::default()
        },
        2,
        0,
    );
    let mut by_variance = by_variance.unwrap();
    by_variance.preset(InternalState(1), InternalAction(1), 50.0, 400.0);
    assert_eq!(
        by_variance.strength(InternalState(1), InternalAction(1)),
        46.0
    );
}

#[test]
fn bad_parameters_are_refused_naming_the_field() {
    let lion = |params: LionParams| Lion::new(params, 1, 1).map(|_| ());
    let cases: [(Result<(), ParamError>, &str); 6] = [
        (
            lion(LionParams {
                alpha: 0.0,
                ..LionParams::default()
            }),
            "alpha = 0",
        ),
        (
            lion(LionParams {
                alpha_prime: 0.6,
                ..LionParams::default()
            }),
            "alpha_prime = 0.6",
        ),
        (
            lion(LionParams {
                gamma: 1.0,
                ..LionParams::default()
            }),
            "gamma = 1",
        ),
        (
            lion(LionParams {
                p_prime: 1.5,
                ..LionParams::default()
            }),
            "p_prime = 1.5",
        ),
        (
            QLearner::new(
                PlainQParams {
                    p: -0.1,
                    ..PlainQParams::default()
                },
                1,
                1,
            )
            .map(|_| ()),
            "p = -0.1",
        ),
        (
            VarianceSubtraction::new(
                VarianceParams {
                    k: f64::NAN,
                    ..VarianceParams::default()
                },
                1,
                1,
            )
            .map(|_| ()),
            "k = NaN",
        ),
    ];
    for (result, message) in cases {
        let e = result.unwrap_err();
        assert!(e.to_string().starts_with(message), "{e}");
    }
}
