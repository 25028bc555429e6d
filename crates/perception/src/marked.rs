//! The blocks task as an actual decision problem for the consistency analysis. Moving the action
//! marker is an overt action ("they affect the robot's ability to perform other overt actions",
//! Section 2.3), so the world state of the analysis is the pile, the hand and the action-marker
//! binding ([`MarkedScene`]), its actions are the 8 overt internal actions of Figure 3, and the
//! only configuration left to the sensory-motor system is the attention marker ([`AttentionView`]).
//!
//! States are canonical: block ids follow reading order (stack by stack, bottom to top, the held
//! block last), so two scenes that differ only in which same-colored block is which are one state.

use crate::figure3::{Bindings, Figure3, Figure3Config};
use crate::internal::{InternalAction, InternalState, SensoryMotor};
use deictic_blocks::generate::every_pile;
use deictic_blocks::{apply, BlockId, Goal, Object, PhysicalAction, Scene};
use deictic_mdp::hash::FastSet;
use deictic_mdp::FiniteMdp;
use std::collections::{BTreeSet, VecDeque};

/// A world state of the analysis: a canonical scene and the action marker's binding.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MarkedScene {
    /// The scene, ids in reading order.
    pub scene: Scene,
    /// The action marker's binding.
    pub action: Object,
}

impl MarkedScene {
    /// The canonical state of `scene` with the action marker on `marker`: block ids renumbered in
    /// reading order (stack by stack, bottom to top, the held block last), the marker following
    /// its block. Two scenes that differ only in which same-colored block is which give one state.
    pub fn new(scene: &Scene, marker: Object) -> Self {
        canonical(scene, marker)
    }

    /// The actions of the task's MDP in this state: the 8 overt internal actions of Figure 3,
    /// none in a goal state of `goal` (for the paper's task, green held), which is terminal.
    pub fn overt_actions(&self, goal: Goal) -> Vec<InternalAction> {
        if goal.is_met(&self.scene) {
            Vec::new()
        } else {
            (0..8).map(InternalAction).collect()
        }
    }

    /// The task's reward of this state: `goal_reward` in a goal state of `goal`, else 0.
    pub fn reward(&self, goal: Goal, goal_reward: f64) -> f64 {
        if goal.is_met(&self.scene) {
            goal_reward
        } else {
            0.0
        }
    }
}

fn canonical(scene: &Scene, marker: Object) -> MarkedScene {
    let (scene, new_id) = scene.canonical();
    let action = match marker {
        Object::Table => Object::Table,
        Object::Block(b) => Object::Block(BlockId(new_id[b.0 as usize])),
    };
    MarkedScene { scene, action }
}

/// A blocks task (by default the paper's green task) with the Figure 3 system's overt actions, as
/// a finite MDP over every reachable (pile, hand, action marker) of `n_blocks` blocks with one
/// green block.
#[derive(Clone, Debug)]
pub struct MarkedBlocks {
    system: Figure3,
    goal: Goal,
    goal_reward: f64,
    states: Vec<MarkedScene>,
    starts: Vec<MarkedScene>,
}

impl MarkedBlocks {
    /// Enumerates every state reachable by overt actions from any pile of `n_blocks` blocks
    /// (one green, the others red or blue, hand empty) with the action marker where the system's
    /// `initial_config` puts it at the start of a trial (by default the leftmost stack's top block).
    /// `n_blocks` should be small (the count grows quickly: see `deictic consistency`); 0 is taken
    /// as 1.
    ///
    /// # Panics
    ///
    /// If `n_blocks` is above [`deictic_blocks::generate::MAX_ENUMERATED_BLOCKS`] (16), the most
    /// the enumeration of piles covers (long before that the states would not fit in memory).
    pub fn new(n_blocks: u16, config: Figure3Config, goal_reward: f64) -> Self {
        Self::for_goal(n_blocks, config, Goal::HoldGreen, goal_reward)
    }

    /// [`MarkedBlocks::new`] for another goal: the starts are the piles the goal admits
    /// ([`Goal::admits`]), its goal states are terminal and pay `goal_reward`.
    ///
    /// # Panics
    ///
    /// As [`MarkedBlocks::new`], above 16 blocks.
    pub fn for_goal(n_blocks: u16, config: Figure3Config, goal: Goal, goal_reward: f64) -> Self {
        let system = Figure3::new(config);
        let mut this = Self {
            system,
            goal,
            goal_reward,
            states: Vec::new(),
            starts: Vec::new(),
        };
        let n = n_blocks.max(1) as usize;
        let mut seen: FastSet<MarkedScene> = FastSet::default();
        let mut queue = VecDeque::new();
        // Seeds: every pile of n blocks (hand empty, marker at its start binding), as a trial can start in
        // any of them: each color sequence with one green, cut into consecutive stacks every way.
        for scene in every_pile(n as u16).expect("a pile size the enumeration covers") {
            if !goal.admits(&scene) {
                continue;
            }
            let start = this.system.initial_config(&scene).action;
            let s = canonical(&scene, start);
            if seen.insert(s.clone()) {
                this.starts.push(s.clone());
                queue.push_back(s);
            }
        }
        this.starts.sort();
        while let Some(s) = queue.pop_front() {
            if goal.is_met(&s.scene) {
                continue;
            }
            for a in 0..8u8 {
                let t = this.next(&s, InternalAction(a));
                if seen.insert(t.clone()) {
                    queue.push_back(t);
                }
            }
        }
        let mut states: Vec<MarkedScene> = seen.into_iter().collect();
        states.sort();
        this.states = states;
        this
    }

    /// The deterministic transition of an overt internal action.
    pub fn next(&self, state: &MarkedScene, action: InternalAction) -> MarkedScene {
        let bindings = Bindings {
            action: state.action,
            attention: Object::Table,
        };
        let physical = self.system.motor(action, &bindings);
        let config = self.system.configure(&state.scene, action, &bindings);
        let mut scene = state.scene.clone();
        if physical == PhysicalAction::NoOp || !apply(&mut scene, physical) {
            // The pile is unchanged (a marker move, or a grasp or place that failed), so its ids
            // are still in reading order: no relabelling.
            return MarkedScene {
                scene,
                action: config.action,
            };
        }
        canonical(&scene, config.action)
    }

    /// The start states: every pile of `n_blocks` blocks (hand empty) with the action marker at
    /// its start binding, each once, sorted.
    pub fn starts(&self) -> &[MarkedScene] {
        &self.starts
    }

    /// Number of states, goal states included.
    pub fn n_states(&self) -> usize {
        self.states.len()
    }

    /// The task's goal.
    pub fn goal(&self) -> Goal {
        self.goal
    }

    /// Distinct piles (pile and hand, ignoring the marker) among the states.
    pub fn n_piles(&self) -> usize {
        self.states
            .iter()
            .map(|s| &s.scene)
            .collect::<BTreeSet<_>>()
            .len()
    }
}

impl FiniteMdp for MarkedBlocks {
    type State = MarkedScene;
    type Action = InternalAction;

    fn states(&self) -> Vec<MarkedScene> {
        self.states.clone()
    }

    fn actions(&self, state: &MarkedScene) -> Vec<InternalAction> {
        state.overt_actions(self.goal)
    }

    fn outcomes(&self, state: &MarkedScene, action: InternalAction) -> Vec<(MarkedScene, f64)> {
        vec![(self.next(state, action), 1.0)]
    }

    fn reward(&self, state: &MarkedScene) -> f64 {
        state.reward(self.goal, self.goal_reward)
    }

    fn is_terminal(&self, state: &MarkedScene) -> bool {
        self.goal.is_met(&state.scene)
    }
}

/// The Figure 3 system seen from [`MarkedBlocks`]: the configuration is the attention marker,
/// `P` is the 20-bit input with the action marker taken from the world state, and `M` is the
/// identity on the 8 overt actions.
#[derive(Clone, Copy, Debug, Default)]
pub struct AttentionView {
    /// The Figure 3 system.
    pub system: Figure3,
}

impl SensoryMotor<MarkedScene> for AttentionView {
    type Config = Object;
    type External = InternalAction;

    fn n_overt(&self) -> usize {
        8
    }

    fn n_perceptual(&self) -> usize {
        6
    }

    fn action_name(&self, action: InternalAction) -> &'static str {
        self.system.action_name(action)
    }

    fn initial_config(&self, _state: &MarkedScene) -> Object {
        Object::Table
    }

    fn perceive(&self, state: &MarkedScene, config: &Object) -> InternalState {
        self.system.perceive(
            &state.scene,
            &Bindings {
                action: state.action,
                attention: *config,
            },
        )
    }

    fn configure(&self, state: &MarkedScene, action: InternalAction, config: &Object) -> Object {
        let b = Bindings {
            action: state.action,
            attention: *config,
        };
        self.system.configure(&state.scene, action, &b).attention
    }

    fn motor(&self, action: InternalAction, _config: &Object) -> InternalAction {
        action
    }

    fn configurations(&self, state: &MarkedScene) -> Vec<Object> {
        std::iter::once(Object::Table)
            .chain((0..state.scene.n_blocks()).map(|b| Object::Block(BlockId(b as u16))))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::consistency::analyze;

    #[test]
    fn the_two_block_task_is_small_and_fully_analysed() {
        let mdp = MarkedBlocks::new(2, Figure3Config::default(), 5000.0);
        // Piles of g and one x (red or blue): "g x", "x g", "gx", "xg", and x held over "g":
        // 5 per color, 10 in all, besides the goal piles (green held).
        let goal_piles = mdp
            .states()
            .iter()
            .filter(|s| s.scene.holds_green())
            .map(|s| s.scene.clone())
            .collect::<BTreeSet<_>>()
            .len();
        assert_eq!(mdp.n_piles() - goal_piles, 10);
        let a = analyze(&mdp, &AttentionView::default(), 0.9).unwrap();
        assert!(a.n_consistent_states() > 0);
        assert!(
            a.unrepresentable().is_empty(),
            "every 2-block state has a consistent view"
        );
    }
}
