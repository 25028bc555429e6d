//! Optimal overt-action plans (SPEC §5, "optimal steps of an instance"): breadth-first search over
//! (world state, configuration) using overt internal actions only, from a trial's start. For the
//! Figure 3 system this is a search over (pile, hand, action-marker binding), since overt actions
//! never move the attention marker.
//!
//! Planning assumes a deterministic world (the paper's problem-solving tasks).

use crate::internal::{InternalAction, SensoryMotor};
use deictic_mdp::World;
use rand::SeedableRng;
use std::collections::{HashMap, VecDeque};

/// A shortest sequence of overt internal actions from a start to a goal.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Plan {
    /// The overt actions, in order.
    pub actions: Vec<InternalAction>,
}

impl Plan {
    /// The number of overt steps: the instance's optimal steps.
    pub fn steps(&self) -> usize {
        self.actions.len()
    }
}

/// Why no plan was found.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PlanError {
    /// Every reachable state was searched and none is a goal.
    #[error("no goal is reachable from this start")]
    Unreachable,
    /// The search reached its limit on visited states.
    #[error("search stopped after visiting {0} states without reaching a goal")]
    TooLarge(usize),
}

/// The shortest overt plan from `start` (with the system's initial configuration) to a goal,
/// visiting at most `max_states` (world state, configuration) pairs.
pub fn optimal_plan<W, SM>(
    world: &W,
    sensory_motor: &SM,
    start: &W::State,
    max_states: usize,
) -> Result<Plan, PlanError>
where
    W: World,
    SM: SensoryMotor<W::State, External = W::Action>,
{
    if world.is_goal(start) {
        return Ok(Plan {
            actions: Vec::new(),
        });
    }
    // Deterministic worlds ignore the generator; a fixed one keeps the search pure.
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(0);
    let root = (start.clone(), sensory_motor.initial_config(start));
    // parent[node] = (parent node index, action)
    let mut index: HashMap<(W::State, SM::Config), usize> = HashMap::new();
    let mut nodes: Vec<(W::State, SM::Config)> = vec![root.clone()];
    let mut parent: Vec<Option<(usize, InternalAction)>> = vec![None];
    index.insert(root, 0);
    let mut queue = VecDeque::from([0usize]);
    while let Some(i) = queue.pop_front() {
        let (state, config) = nodes[i].clone();
        for a in 0..sensory_motor.n_overt() {
            let action = InternalAction(a as u8);
            let external = sensory_motor.motor(action, &config);
            let next_config = sensory_motor.configure(&state, action, &config);
            let next_state = world.step(&state, external, &mut rng);
            if world.is_goal(&next_state) {
                let mut actions = vec![action];
                let mut at = i;
                while let Some((p, a)) = parent[at] {
                    actions.push(a);
                    at = p;
                }
                actions.reverse();
                return Ok(Plan { actions });
            }
            let key = (next_state, next_config);
            if index.contains_key(&key) {
                continue;
            }
            if nodes.len() >= max_states {
                return Err(PlanError::TooLarge(nodes.len()));
            }
            index.insert(key.clone(), nodes.len());
            nodes.push(key);
            parent.push(Some((i, action)));
            queue.push_back(nodes.len() - 1);
        }
    }
    Err(PlanError::Unreachable)
}
