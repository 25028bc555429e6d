//! A property test of the consistency definitions for a user's own system, written as a user
//! would write it: against the public API only, for the corridor of `examples/own_task.rs`
//! (included here as a module), with the agent's view of its cell blurred by a random bit mask.
//!
//! The property (paper Section 3, Equation 16 and the definition after it): an internal decision
//! `(s', a')` is consistent iff every world state `s` seen as `s'` gives the same optimal action
//! value `Q*(s, M(a'))`; an internal state is consistent iff one of its decisions is consistent and
//! optimal in every world state it stands for. The test computes both from the exact solution
//! (`solve_bfs`) by its own enumeration and checks that `consistency::analyze` agrees, for random
//! discounts, masks and sign readability.

#[allow(dead_code)]
#[path = "../examples/own_task.rs"]
mod own_task;
mod support;

use deictic_mdp::{solve_bfs, FiniteMdp};
use deictic_perception::consistency::{analyze, same_value, TOLERANCE};
use deictic_perception::{InternalAction, InternalState, SensoryMotor};
use own_task::{Corridor, Eyes, Hall};
use proptest::prelude::*;
use std::collections::BTreeMap;

/// Per internal state, every (world state, configuration) pair seen as it: `SRep` and `Con` by
/// the user's own enumeration.
fn views(eyes: &Eyes) -> BTreeMap<u32, Vec<(Hall, own_task::Gaze)>> {
    let mut out: BTreeMap<u32, Vec<_>> = BTreeMap::new();
    for s in Corridor.states() {
        if Corridor.is_terminal(&s) {
            continue;
        }
        for c in eyes.configurations(&s) {
            out.entry(eyes.perceive(&s, &c).0).or_default().push((s, c));
        }
    }
    out
}

proptest! {
    #![proptest_config(support::deterministic(64))]

    #[test]
    fn the_analysis_matches_the_definitions(
        gamma in 0.3f64..0.99,
        cell_mask in 0u8..8,
        readable in any::<bool>(),
    ) {
        let eyes = Eyes { readable, cell_mask };
        let solution = solve_bfs(&Corridor, gamma).expect("the corridor solves");
        let analysis = analyze(&Corridor, &eyes, gamma).expect("the corridor solves");
        let views = views(&eyes);
        prop_assert_eq!(analysis.internal.len(), views.len());
        for (state, pairs) in &views {
            let info = analysis
                .internal_state(InternalState(*state))
                .expect("the analysis sees every view");
            let mut state_consistent = false;
            for a in 0..eyes.n_overt() {
                let a = InternalAction(a as u8);
                let q: Vec<f64> = pairs
                    .iter()
                    .map(|(s, c)| solution.action_value(s, eyes.motor(a, c)).expect("solved"))
                    .collect();
                let (lo, hi) = q.iter().fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
                let consistent = same_value(lo, hi);
                let always_optimal = pairs.iter().all(|(s, c)| {
                    solution.optimal_actions(s, TOLERANCE).contains(&eyes.motor(a, c))
                });
                state_consistent |= consistent && always_optimal;
                let d = info.decisions.iter().find(|d| d.action == a).expect("every overt action");
                prop_assert_eq!(d.consistent, consistent, "decision ({}, {})", state, a.0);
            }
            prop_assert_eq!(info.consistent, state_consistent, "{}", eyes.describe(InternalState(*state)));
        }
        // Known answers: with every cell bit seen, the readable sign gives each world state a
        // consistent view, and the blank sign leaves the junction without one.
        if cell_mask == 7 {
            prop_assert_eq!(analysis.unrepresentable().is_empty(), readable);
        }
    }
}
