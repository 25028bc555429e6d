//! Property tests of the exact consistency analysis (paper Section 3) over random small
//! deterministic problem-solving tasks and random perceptual functions, plus the 4-block task.

mod support;

use deictic_mdp::FiniteMdp;
use deictic_perception::consistency::{analyze, ConsistencyAnalysis};
use deictic_perception::marked::{AttentionView, MarkedBlocks};
use deictic_perception::{Figure3Config, InternalAction, InternalState, SensoryMotor};
use proptest::prelude::*;

/// States 0..n are non-goal, n is the goal. Action 0 moves i to i − 1 (0 to the goal), so every
/// state reaches the goal and every Q* is positive; other actions go anywhere.
#[derive(Clone, Debug)]
struct TableMdp {
    next: Vec<Vec<usize>>,
}

impl FiniteMdp for TableMdp {
    type State = usize;
    type Action = usize;
    fn states(&self) -> Vec<usize> {
        (0..=self.next.len()).collect()
    }
    fn actions(&self, s: &usize) -> Vec<usize> {
        if *s == self.next.len() {
            Vec::new()
        } else {
            (0..self.next[*s].len()).collect()
        }
    }
    fn outcomes(&self, s: &usize, a: usize) -> Vec<(usize, f64)> {
        vec![(self.next[*s][a], 1.0)]
    }
    fn reward(&self, s: &usize) -> f64 {
        if *s == self.next.len() {
            100.0
        } else {
            0.0
        }
    }
    fn is_terminal(&self, s: &usize) -> bool {
        *s == self.next.len()
    }
}

/// A fixed perception: world state s under configuration c is internal state `map[s][c]`;
/// internal action a is external action a.
#[derive(Clone, Debug)]
struct TablePerception {
    map: Vec<Vec<u32>>,
    n_actions: usize,
}

impl SensoryMotor<usize> for TablePerception {
    type Config = usize;
    type External = usize;
    fn n_overt(&self) -> usize {
        self.n_actions
    }
    fn n_perceptual(&self) -> usize {
        0
    }
    fn action_name(&self, _a: InternalAction) -> &'static str {
        "a"
    }
    fn initial_config(&self, _s: &usize) -> usize {
        0
    }
    fn perceive(&self, s: &usize, c: &usize) -> InternalState {
        InternalState(self.map.get(*s).map_or(u32::MAX, |row| row[*c]))
    }
    fn configure(&self, _s: &usize, _a: InternalAction, c: &usize) -> usize {
        *c
    }
    fn motor(&self, a: InternalAction, _c: &usize) -> usize {
        a.index()
    }
    fn configurations(&self, s: &usize) -> Vec<usize> {
        (0..self.map.get(*s).map_or(1, Vec::len)).collect()
    }
}

fn task() -> impl Strategy<Value = TableMdp> {
    (2usize..9, 1usize..4).prop_flat_map(|(n, m)| {
        prop::collection::vec(prop::collection::vec(0..=n, m), n).prop_map(move |rows| {
            let next = rows
                .into_iter()
                .enumerate()
                .map(|(i, mut row)| {
                    row.insert(0, if i == 0 { n } else { i - 1 });
                    row
                })
                .collect();
            TableMdp { next }
        })
    })
}

fn identity(mdp: &TableMdp) -> TablePerception {
    TablePerception {
        map: (0..mdp.next.len()).map(|s| vec![s as u32]).collect(),
        n_actions: mdp.next[0].len(),
    }
}

fn info(
    a: &ConsistencyAnalysis<usize>,
    s: u32,
) -> &deictic_perception::consistency::InternalStateInfo {
    a.internal_state(InternalState(s))
        .expect("a state that occurs")
}

proptest! {
    #![proptest_config(support::proptest_config(256, "proptest-regressions/consistency.txt"))]

    #[test]
    fn the_identity_perception_makes_everything_consistent(mdp in task()) {
        let a = analyze(&mdp, &identity(&mdp), 0.9).unwrap();
        prop_assert_eq!(a.n_consistent_states(), mdp.next.len());
        let (n, ok) = a.n_decisions();
        prop_assert_eq!(n, ok);
        prop_assert!(a.unrepresentable().is_empty());
    }

    #[test]
    fn merging_two_states_of_different_value_makes_the_merged_state_inconsistent(
        mdp in task(), pick in any::<(prop::sample::Index, prop::sample::Index)>()
    ) {
        let n = mdp.next.len();
        let (s1, s2) = (pick.0.index(n), pick.1.index(n));
        let sol = deictic_mdp::solve_bfs(&mdp, 0.9).unwrap();
        let (v1, v2) = (sol.value(&s1).unwrap(), sol.value(&s2).unwrap());
        prop_assume!(s1 != s2 && (v1 - v2).abs() > 1e-6);
        let mut p = identity(&mdp);
        p.map[s2] = vec![s1 as u32];
        let a = analyze(&mdp, &p, 0.9).unwrap();
        prop_assert!(!info(&a, s1 as u32).consistent);
    }

    #[test]
    fn refining_a_perception_never_makes_a_consistent_state_inconsistent(
        mdp in task(),
        coarse in prop::collection::vec(0u32..3, 8),
        split in prop::collection::vec(any::<bool>(), 8),
        configs in prop::collection::vec(1usize..3, 8),
    ) {
        let n = mdp.next.len();
        let m = mdp.next[0].len();
        // Coarse: state s under config c is group coarse[s] (configs alias each other).
        let coarse_p = TablePerception {
            map: (0..n).map(|s| vec![coarse[s]; configs[s]]).collect(),
            n_actions: m,
        };
        // Fine: each group may be split in two by a per-state bit, and configs may be told apart.
        let fine_p = TablePerception {
            map: (0..n)
                .map(|s| (0..configs[s]).map(|c| coarse[s] * 4 + 2 * split[s] as u32 + (c as u32 & 1)).collect())
                .collect(),
            n_actions: m,
        };
        let ca = analyze(&mdp, &coarse_p, 0.9).unwrap();
        let fa = analyze(&mdp, &fine_p, 0.9).unwrap();
        for fine in &fa.internal {
            let parent = info(&ca, fine.state.0 / 4);
            if parent.consistent {
                prop_assert!(fine.consistent, "{:?} split from a consistent {:?}", fine.state, parent.state);
            }
            for (d, pd) in fine.decisions.iter().zip(&parent.decisions) {
                prop_assert!(!pd.consistent || d.consistent);
            }
        }
    }

    #[test]
    fn ideal_values_are_zero_exactly_on_inconsistent_decisions(
        mdp in task(), coarse in prop::collection::vec(0u32..4, 8)
    ) {
        let n = mdp.next.len();
        let p = TablePerception {
            map: (0..n).map(|s| vec![coarse[s]]).collect(),
            n_actions: mdp.next[0].len(),
        };
        let a = analyze(&mdp, &p, 0.9).unwrap();
        for i in &a.internal {
            for d in &i.decisions {
                // Every Q* of this task is positive, so zero marks exactly the inconsistent decisions.
                prop_assert_eq!(d.ideal == 0.0, !d.consistent);
                if d.consistent {
                    prop_assert_eq!(d.ideal, d.q_max);
                }
            }
        }
    }
}

#[test]
fn the_four_block_task_has_states_without_a_consistent_representation() {
    let mdp = MarkedBlocks::new(4, Figure3Config::default(), 5000.0);
    let view = AttentionView::default();
    let a = analyze(&mdp, &view, 0.9).unwrap();
    assert_eq!(a.world_states.len(), 1582);
    assert_eq!(a.n_pairs(), 1582 * 5);
    assert!(a.n_consistent_states() > 0 && a.n_consistent_states() < a.internal.len());
    // Every easy state (green clear) has a consistent view: attention on green, action-to-green
    // or grasp.
    let mut easy = 0;
    for (i, w) in a.world_states.iter().enumerate() {
        if w.scene.difficulty_class() == Some(deictic_blocks::DifficultyClass::Easy) {
            assert!(a.world[i].n_consistent_views > 0, "{}", w.scene);
            easy += 1;
        }
    }
    assert!(easy > 0, "the loop saw easy states");
    // `r r gr` with the action marker on the table has none: its best move (to-green, to-top)
    // differs from that of `gr r r` (to-red reaches the top block), and every view of one is also
    // a view of the other (attention on green, on a red on the table, or on the red on green all
    // look alike) — so neither has a consistent representation.
    let bad: Vec<String> = a
        .unrepresentable()
        .into_iter()
        .filter(|&i| a.world_states[i].action == deictic_blocks::Object::Table)
        .map(|i| a.world_states[i].scene.to_string())
        .collect();
    assert!(bad.contains(&"r r gr".to_string()), "{bad:?}");
    assert!(bad.contains(&"gr r r".to_string()), "{bad:?}");
    // With the action marker already on the red block on green, grasp is optimal whatever else.
    let grasp_ready = a.world_states.iter().position(|w| {
        w.scene.to_string() == "gr r r"
            && w.action == deictic_blocks::Object::Block(deictic_blocks::BlockId(1))
    });
    let i = grasp_ready.expect("the state is reachable");
    assert!(a.world[i].n_consistent_views > 0);
}
