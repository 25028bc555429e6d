//! Optimal overt-action plans (docs/model.md section 7, "Optimal steps"): breadth-first search over
//! (world state, configuration) using overt internal actions only, from a trial's start. For the
//! Figure 3 system this is a search over (pile, hand, action-marker binding), since overt actions
//! never move the attention marker.
//!
//! Planning assumes a deterministic world (the paper's problem-solving tasks).

use crate::figure3::{Bindings, ColorChoice, Figure3, Figure3Config, ScanOrder};
use crate::internal::{InternalAction, SensoryMotor};
use deictic_blocks::{Color, Object, PhysicalAction, Scene};
use deictic_mdp::World;
use hashbrown::HashTable;
use rand::SeedableRng;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};
use std::hash::{BuildHasher, BuildHasherDefault};

use deictic_mdp::hash::FastMap;
/// The fast hasher of the search maps (FxHash's multiply-rotate), from deictic-mdp.
pub use deictic_mdp::hash::FxHasher;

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
    #[error("search stopped after visiting {0} state{s} without reaching a goal", s = if *.0 == 1 { "" } else { "s" })]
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
    let mut index: FastMap<(W::State, SM::Config), usize> = FastMap::default();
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
                return Ok(traced_back(&parent, i, action));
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

/// The shortest overt plan by A* search with an admissible `heuristic` (a lower bound on the steps
/// still needed from a (state, configuration) pair). Nodes are reopened when a shorter path is
/// found, so the plan is optimal even if the heuristic is not consistent. With `|_, _| 0` this is
/// uniform-cost search and agrees with [`optimal_plan`].
pub fn optimal_plan_astar<W, SM, H>(
    world: &W,
    sensory_motor: &SM,
    start: &W::State,
    max_states: usize,
    heuristic: H,
) -> Result<Plan, PlanError>
where
    W: World,
    SM: SensoryMotor<W::State, External = W::Action>,
    H: Fn(&W::State, &SM::Config) -> u32,
{
    optimal_plan_astar_pruned(
        world,
        sensory_motor,
        start,
        max_states,
        heuristic,
        |_, _, _, _| false,
    )
}

/// [`optimal_plan_astar`] that skips the actions `is_noop(state, config, action, next_config)`
/// says leave the (state, configuration) pair unchanged. Such a step leads back to the node it
/// came from, so skipping it changes no result; it saves copying the state.
pub fn optimal_plan_astar_pruned<W, SM, H, N>(
    world: &W,
    sensory_motor: &SM,
    start: &W::State,
    max_states: usize,
    heuristic: H,
    is_noop: N,
) -> Result<Plan, PlanError>
where
    W: World,
    SM: SensoryMotor<W::State, External = W::Action>,
    H: Fn(&W::State, &SM::Config) -> u32,
    N: Fn(&W::State, &SM::Config, InternalAction, &SM::Config) -> bool,
{
    if world.is_goal(start) {
        return Ok(Plan {
            actions: Vec::new(),
        });
    }
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(0);
    let root = (start.clone(), sensory_motor.initial_config(start));
    // The nodes are kept once, in `nodes`; `index` holds each node's hash and position in it.
    let hasher = BuildHasherDefault::<FxHasher>::default();
    let mut index: HashTable<(u64, usize)> = HashTable::new();
    let mut nodes: Vec<(W::State, SM::Config)> = vec![root.clone()];
    let mut best_g: Vec<u32> = vec![0];
    let mut parent: Vec<Option<(usize, InternalAction)>> = vec![None];
    let mut goal_parent: Option<(usize, InternalAction, u32)> = None;
    let root_hash = hasher.hash_one(&root);
    index.insert_unique(root_hash, (root_hash, 0), |e| e.0);
    // Min-heap on (f, −g, insertion order): among equal f the deepest first, which reaches the goal
    // soon when the bound is tight; the order is deterministic.
    let mut open = BinaryHeap::new();
    let mut counter = 0u64;
    // Each successor is stepped in `scratch`, a copy of the expanded state made with `clone_from`
    // (which reuses the scratch's allocations), and cloned only when it is a new node: most
    // successors are nodes already known.
    let mut scratch = root.0.clone();
    open.push(Reverse((
        heuristic(&root.0, &root.1),
        Reverse(0u32),
        counter,
        0usize,
    )));
    while let Some(Reverse((f, Reverse(g), _, i))) = open.pop() {
        if let Some((_, _, goal_g)) = goal_parent {
            if f >= goal_g {
                break;
            }
        }
        if g > best_g[i] {
            continue; // a stale entry
        }
        let config = nodes[i].1.clone();
        for a in 0..sensory_motor.n_overt() {
            let action = InternalAction(a as u8);
            let external = sensory_motor.motor(action, &config);
            let state = &nodes[i].0;
            let next_config = sensory_motor.configure(state, action, &config);
            if is_noop(state, &config, action, &next_config) {
                continue;
            }
            scratch.clone_from(state);
            world.step_in_place(&mut scratch, external, &mut rng);
            let g2 = g + 1;
            if world.is_goal(&scratch) {
                if goal_parent.is_none_or(|(_, _, gg)| g2 < gg) {
                    goal_parent = Some((i, action, g2));
                }
                continue;
            }
            let key = (scratch, next_config);
            let hash = hasher.hash_one(&key);
            let known = index.find(hash, |e| nodes[e.1] == key).map(|e| e.1);
            let j = match known {
                Some(j) => {
                    scratch = key.0;
                    if g2 >= best_g[j] {
                        continue;
                    }
                    best_g[j] = g2;
                    parent[j] = Some((i, action));
                    j
                }
                None => {
                    if nodes.len() >= max_states {
                        return Err(PlanError::TooLarge(nodes.len()));
                    }
                    scratch = key.0.clone();
                    index.insert_unique(hash, (hash, nodes.len()), |e| e.0);
                    nodes.push(key);
                    best_g.push(g2);
                    parent.push(Some((i, action)));
                    nodes.len() - 1
                }
            };
            counter += 1;
            let h = heuristic(&nodes[j].0, &nodes[j].1);
            open.push(Reverse((g2 + h, Reverse(g2), counter, j)));
        }
    }
    let Some((last, action, _)) = goal_parent else {
        return Err(PlanError::Unreachable);
    };
    Ok(traced_back(&parent, last, action))
}

/// The plan that ends with `action` from node `last`, read back through `parent` (each node's
/// parent node and the action from it; `None` at the root).
fn traced_back(
    parent: &[Option<(usize, InternalAction)>],
    last: usize,
    action: InternalAction,
) -> Plan {
    let mut actions = vec![action];
    let mut at = last;
    while let Some((p, a)) = parent[at] {
        actions.push(a);
        at = p;
    }
    actions.reverse();
    Plan { actions }
}

/// An admissible lower bound on the overt steps left in the green task with the Figure 3 system
/// (any of its configurations): each block above green needs at least a marker move onto it, a
/// grasp, a marker move off it and a place (4; 3 if the action marker is already on the top one);
/// a held non-green block needs a place (and a marker move first if the marker is on it); the green
/// block needs a grasp (and a marker move first if the marker is not on it).
pub fn green_task_lower_bound(scene: &Scene, bindings: &Bindings) -> u32 {
    if scene.holds_green() {
        return 0;
    }
    let Some(green) = scene.green_block() else {
        return 0;
    };
    let marker = bindings.action;
    let mut h = if marker == Object::Block(green) { 1 } else { 2 };
    if let Some((stack, height)) = scene.position(green) {
        let above = &scene.stacks()[stack][height + 1..];
        h += 4 * above.len() as u32;
        if above
            .last()
            .is_some_and(|&top| marker == Object::Block(top))
        {
            h -= 1;
        }
    }
    if let Some(held) = scene.held() {
        h += 1;
        if marker == Object::Block(held) {
            h += 1;
        }
    }
    h
}

/// The optimal steps of a green-task instance under the Figure 3 system: A* with
/// [`green_task_lower_bound`]. Exact, and fast even with many outlying blocks.
pub fn green_task_plan<W>(
    world: &W,
    sensory_motor: &Figure3,
    start: &Scene,
    max_states: usize,
) -> Result<Plan, PlanError>
where
    W: World<State = Scene, Action = PhysicalAction>,
{
    optimal_plan_astar_pruned(
        world,
        sensory_motor,
        start,
        max_states,
        green_task_lower_bound,
        |scene: &Scene, config: &Bindings, action, next: &Bindings| {
            // Figure 3's overt actions: 0 grasp, 1 place, 2.. marker moves (a failed move keeps
            // the binding). Grasp needs an empty hand and a clear block; place needs a held block
            // and a clear target other than the held block.
            match action.0 {
                0 => {
                    !(scene.held().is_none()
                        && matches!(config.action, Object::Block(_))
                        && scene.is_clear(config.action))
                }
                1 => !(scene.held().is_some() && scene.is_clear(config.action)),
                _ => next == config,
            }
        },
    )
}

/// How many outlying blocks of each color [`without_inert_outliers`] keeps when `blocks_above`
/// blocks lie on the green block: one more than the most extra grasps an optimal plan can make,
/// ⌊(k + 1) / 4⌋ + 1 (docs/model.md section 7.1). 1 for k ≤ 2, 2 for k from 3 to 6.
pub fn outlier_protectors(blocks_above: usize) -> usize {
    (blocks_above + 1) / 4 + 1
}

/// The start pile without the outlying blocks that cannot change its optimal steps under the
/// Figure 3 system `config` (docs/model.md section 7.1, "Outlying blocks"), or `None` when the
/// argument does not apply or nothing can be removed.
///
/// An outlier here is a stack of one non-green block. Scanning the stacks in the scan order's
/// stack order, the first [`outlier_protectors`]`(k)` outliers of each color are kept (k blocks
/// on green), and so is the leftmost stack, where the markers start; every later outlier is
/// removed. Such an outlier has at least that many outliers of its color before it in scan order,
/// an optimal plan grasps fewer than that many blocks besides the ones it must, so one of them
/// stays in place, every to-color action finds it (or an earlier block) first, and no optimal plan
/// of either pile ever puts the action marker on the removed block. The argument needs the choice
/// rule [`ColorChoice::First`], an empty hand and exactly one
/// green block; otherwise the result is `None`. Any scan order, start binding and findable-held
/// setting. Block ids of the result are renumbered in reading order, which changes no plan length.
pub fn without_inert_outliers(config: &Figure3Config, scene: &Scene) -> Option<Scene> {
    let removed = inert_outlier_stacks(config, scene)?;
    Some(scene.without_stacks(|s| removed[s]))
}

/// The stacks [`without_inert_outliers`] removes from `scene` (`removed[s]` for stack `s`,
/// counted from the left), or `None` when it returns `None`: what a memo keyed by the reduced
/// pile needs ([`Scene::pile_key_without`]) before the reduced pile is built.
pub fn inert_outlier_stacks(config: &Figure3Config, scene: &Scene) -> Option<Vec<bool>> {
    if config.color_choice != ColorChoice::First || scene.held().is_some() {
        return None;
    }
    let green = scene.green_block()?;
    let keep = outlier_protectors(scene.blocks_above(green));
    let stacks = scene.stacks();
    let n = stacks.len();
    let left_to_right = matches!(
        config.scan_order,
        ScanOrder::LeftToRightTopDown | ScanOrder::LeftToRightBottomUp
    );
    let mut kept_of_color = [0usize; 3];
    let mut removed = vec![false; n];
    let mut any = false;
    for i in 0..n {
        let s = if left_to_right { i } else { n - 1 - i };
        let &[block] = stacks[s].as_slice() else {
            continue;
        };
        let color = scene.color(block);
        if color == Color::Green {
            continue;
        }
        if s != 0 && kept_of_color[color as usize] >= keep {
            removed[s] = true;
            any = true;
        } else {
            kept_of_color[color as usize] += 1;
        }
    }
    any.then_some(removed)
}

/// The optimal steps of a green-task start pile, computed on the pile
/// [`without_inert_outliers`] (the same number, docs/model.md section 7.1) when the reduction
/// applies, else on the pile itself: [`green_task_plan`]'s length, or its error (the limit
/// `max_states` applies to the pile searched).
pub fn green_task_steps<W>(
    world: &W,
    sensory_motor: &Figure3,
    start: &Scene,
    max_states: usize,
) -> Result<usize, PlanError>
where
    W: World<State = Scene, Action = PhysicalAction>,
{
    let reduced = without_inert_outliers(&sensory_motor.config, start);
    green_task_plan(
        world,
        sensory_motor,
        reduced.as_ref().unwrap_or(start),
        max_states,
    )
    .map(|p| p.steps())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figure3::{ColorChoice, Figure3Config, ScanOrder, StartBindings};
    use deictic_blocks::{BlocksTask, PileGenerator};
    use rand::SeedableRng;

    #[test]
    fn astar_with_the_lower_bound_agrees_with_breadth_first_search() {
        let task = BlocksTask::default();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
        for sm in [
            Figure3::default(),
            Figure3::new(Figure3Config {
                scan_order: ScanOrder::LeftToRightBottomUp,
                ..Figure3Config::default()
            }),
            Figure3::new(Figure3Config {
                scan_order: ScanOrder::RightToLeftTopDown,
                color_choice: ColorChoice::Nearest,
                ..Figure3Config::default()
            }),
            Figure3::new(Figure3Config {
                color_choice: ColorChoice::ClearFirst,
                start: StartBindings::LeftmostTop,
                ..Figure3Config::default()
            }),
        ] {
            for generator in [
                PileGenerator::ClassUniform { n_blocks: 4 },
                PileGenerator::Unbiased { n_blocks: 5 },
                PileGenerator::ClassUniform { n_blocks: 6 },
                PileGenerator::Outliers {
                    n_blocks: 4,
                    min_outliers: 0,
                    max_outliers: 2,
                },
            ] {
                for _ in 0..40 {
                    let scene = generator.generate(&mut rng);
                    let bfs = optimal_plan(&task, &sm, &scene, 10_000_000).unwrap();
                    let astar = green_task_plan(&task, &sm, &scene, 10_000_000).unwrap();
                    assert_eq!(bfs.steps(), astar.steps(), "{scene}");
                    let h = green_task_lower_bound(&scene, &sm.initial_config(&scene));
                    assert!(
                        h as usize <= bfs.steps(),
                        "bound {h} above optimum on {scene}"
                    );
                }
            }
        }
    }
}
