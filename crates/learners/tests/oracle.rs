//! Known-answer tests of the oracle lions on a tiny scripted environment: the oracle suppression
//! follows the labels whatever the error's sign, the oracle view is added exactly when no collected
//! view is consistent (and is restored like any other view), and with the oracle off a lion is the
//! same as before, oracle attached or not. The environment is the script of `support`.

mod support;

use deictic_learners::{
    Learner, Lion, LionParams, Oracle, OracleMode, RestoreView, TraceEvent, TrialMode, TrialReport,
};
use deictic_perception::{InternalAction, InternalState};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::sync::Arc;
use support::{greedy_lion, s, Script, LIMITS, OVERT};

/// Hand-written labels.
#[derive(Debug, Default)]
struct Labels {
    decisions: Vec<(InternalState, bool)>,
    states: Vec<InternalState>,
}

impl Oracle for Labels {
    fn decision_consistent(&self, state: InternalState, action: InternalAction) -> Option<bool> {
        assert_eq!(action, OVERT, "only overt decisions are asked about");
        self.decisions
            .iter()
            .find(|(st, _)| *st == state)
            .map(|&(_, ok)| ok)
    }
    fn state_consistent(&self, state: InternalState) -> bool {
        self.states.contains(&state)
    }
}

/// One traced trial from a preset table; the lion, its report and the environment after it.
fn trial(
    params: LionParams,
    labels: Labels,
    preset: &[(InternalState, f64)],
) -> (Lion, TrialReport, Script) {
    let mut lion = Lion::new(params, 1, 1)
        .unwrap()
        .with_oracle(Arc::new(labels));
    for &(st, q) in preset {
        lion.table_mut().set(st, OVERT, q);
    }
    let mut env = Script::new();
    let mut rng = Pcg64Mcg::seed_from_u64(0);
    let mut report = TrialReport {
        record_trace: true,
        ..TrialReport::default()
    };
    lion.run_trial(&mut env, LIMITS, &mut rng, &mut report, TrialMode::Learn);
    (lion, report, env)
}

/// The views `S_t` offered at each overt action of a traced trial.
fn overt_views(report: &TrialReport) -> Vec<Vec<InternalState>> {
    report
        .trace
        .iter()
        .filter_map(|e| match e {
            TraceEvent::Overt { views, .. } => Some(views.clone()),
            _ => None,
        })
        .collect()
}

const PRESET: [(InternalState, f64); 3] = [
    (InternalState(10), 80.0),
    (InternalState(11), 20.0),
    (InternalState(110), 60.0),
];

#[test]
fn the_oracle_suppresses_exactly_the_inconsistent_lions_whatever_the_errors_sign() {
    // World 0: lion (0,10) Q = 80, target = 0.5·V_E(world 1) = 0.5·60 = 30, error −50 (negative)
    // but consistent: 80 + 0.5·(−50) = 55, not suppressed; the non-lion (0,11) moves by
    // α'·error: 20 − 5 = 15. World 1: lion (1,10) Q = 60, target 100, error +40 (positive) but
    // inconsistent: suppressed to 0; the non-lion (1,11) moves by 0.1·40 = 4.
    let labels = || Labels {
        decisions: vec![(s(0, 10), true), (s(1, 10), false)],
        states: vec![],
    };
    let (lion, report, _) = trial(greedy_lion(OracleMode::Suppression), labels(), &PRESET);
    let t = lion.table().unwrap();
    assert_eq!(t.get(s(0, 10), OVERT), 55.0);
    assert_eq!(t.get(s(0, 11), OVERT), 15.0);
    assert_eq!(t.get(s(1, 10), OVERT), 0.0);
    assert_eq!(t.get(s(1, 11), OVERT), 4.0);
    let flags: Vec<(f64, bool)> = report
        .updates
        .iter()
        .map(|u| (u.error, u.suppressed))
        .collect();
    assert_eq!(flags, vec![(-50.0, false), (40.0, true)]);

    // The same trial without the oracle (labels attached but unused): the paper's rule.
    let (lion, report, _) = trial(greedy_lion(OracleMode::Off), labels(), &PRESET);
    let t = lion.table().unwrap();
    assert_eq!(t.get(s(0, 10), OVERT), 0.0);
    assert_eq!(t.get(s(1, 10), OVERT), 80.0);
    let flags: Vec<bool> = report.updates.iter().map(|u| u.suppressed).collect();
    assert_eq!(flags, vec![true, false]);

    // A decision the labels do not know falls back to the configured rule.
    let (lion, _, _) = trial(greedy_lion(OracleMode::Both), Labels::default(), &PRESET);
    assert_eq!(lion.table().unwrap().get(s(0, 10), OVERT), 0.0);
}

#[test]
fn the_oracle_view_is_added_exactly_when_no_collected_view_is_consistent() {
    let run = |mode: OracleMode, states: Vec<InternalState>| {
        let labels = Labels {
            decisions: vec![],
            states,
        };
        let (_, report, _) = trial(greedy_lion(mode), labels, &PRESET);
        (overt_views(&report), report.perceptual_actions)
    };
    let collected = |w| vec![s(w, 10), s(w, 11)];
    let with_12 = |w| vec![s(w, 10), s(w, 11), s(w, 12)];
    // Only view 12 is consistent, in both world states: it is added to both S_t.
    assert_eq!(
        run(OracleMode::View, vec![s(0, 12), s(1, 12)]),
        (vec![with_12(0), with_12(1)], 2)
    );
    // World 0 has a consistent collected view (11): nothing is added there; world 1 gets view 12.
    assert_eq!(
        run(OracleMode::Both, vec![s(0, 11), s(0, 12), s(1, 12)]),
        (vec![collected(0), with_12(1)], 2)
    );
    // No consistent view exists: nothing is added.
    assert_eq!(
        run(OracleMode::View, vec![]),
        (vec![collected(0), collected(1)], 2)
    );
    // The oracle suppression alone never adds a view.
    assert_eq!(
        run(OracleMode::Suppression, vec![s(0, 12), s(1, 12)]),
        (vec![collected(0), collected(1)], 2)
    );
}

#[test]
fn an_oracle_view_that_becomes_the_lion_is_restored_before_the_overt_action() {
    // View (0,12) has the largest value, so it is the policy decision in world 0; with
    // restore_view the overt action is taken with view 12 (the perceptual cycle ended on 11); in
    // world 1 the lion is the collected view (1,10), restored too.
    let preset = [(s(0, 12), 90.0), (s(0, 10), 80.0), (s(1, 10), 60.0)];
    let labels = || Labels {
        decisions: vec![],
        states: vec![s(0, 12)],
    };
    let restoring = LionParams {
        restore_view: RestoreView::LionsView,
        ..greedy_lion(OracleMode::View)
    };
    let (_, report, env) = trial(restoring, labels(), &preset);
    assert_eq!(env.overt_views, vec![12, 10]);
    assert_eq!(report.updates[0].state, s(0, 12));
    // Without restore_view the configuration stays where the perceptual cycle left it.
    let (_, _, env) = trial(greedy_lion(OracleMode::View), labels(), &preset);
    assert_eq!(env.overt_views, vec![11, 11]);
}

#[test]
fn with_the_oracle_off_a_seeded_run_is_the_same_with_or_without_labels_attached() {
    // Exploring lion (p = p' = 0.9, random ties) over 50 trials; labels that would change every
    // update and add a view everywhere must have no effect when the oracle is off.
    let params = LionParams {
        cycle_length: 2,
        ..LionParams::default()
    };
    assert_eq!(params.oracle, OracleMode::Off, "the default is off");
    let everything = Labels {
        decisions: [0, 1]
            .iter()
            .flat_map(|&w| [10, 11, 12].map(|v| (s(w, v), false)))
            .collect(),
        states: vec![s(0, 12), s(1, 12)],
    };
    let run = |lion: Lion| {
        let mut lion = lion;
        let mut rng = Pcg64Mcg::seed_from_u64(1991);
        let mut reports = Vec::new();
        for _ in 0..50 {
            let mut env = Script::new();
            let mut report = TrialReport::default();
            lion.run_trial(&mut env, LIMITS, &mut rng, &mut report, TrialMode::Learn);
            reports.push(format!("{report:?}"));
        }
        (reports, rng.random::<u64>(), format!("{:?}", lion.table()))
    };
    let plain = run(Lion::new(params, 1, 1).unwrap());
    let attached = run(Lion::new(params, 1, 1)
        .unwrap()
        .with_oracle(Arc::new(everything)));
    assert_eq!(plain, attached);
    // And the oracle on does change this run (the test can see a difference).
    let on = run(Lion::new(
        LionParams {
            oracle: OracleMode::Both,
            ..params
        },
        1,
        1,
    )
    .unwrap()
    .with_oracle(Arc::new(Labels {
        decisions: vec![(s(0, 10), false)],
        states: vec![s(0, 12), s(1, 12)],
    })));
    assert_ne!(plain.0, on.0);
}
