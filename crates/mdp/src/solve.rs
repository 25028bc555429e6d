//! Exact solvers for finite MDPs: breadth-first search for deterministic problem-solving tasks
//! (paper Section 3: `V*_E(s) = R(g)·γ^(d(s)−1)`) and value iteration for the general case
//! (Bellman's equation, paper Equations 5–7). Both give V* and Q* for every enumerated state.
//!
//! The value of a terminal (goal) state is 0: the trial ends there and the reward is counted on entry.

use crate::hash::FastMap;
use crate::world::FiniteMdp;
use std::collections::VecDeque;

/// Why a task could not be solved.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum SolveError {
    /// The discount factor is outside `[0, 1)`.
    #[error("gamma must be in [0, 1), got {0}")]
    Gamma(f64),
    /// `solve_bfs` was given a transition with more than one outcome.
    #[error(
        "solve_bfs needs a deterministic task; state {state} action {action} has {n} outcomes"
    )]
    NotDeterministic {
        /// The state, as `Debug` text.
        state: String,
        /// The action, as `Debug` text.
        action: String,
        /// How many outcomes it has.
        n: usize,
    },
    /// `solve_bfs` found a reward it cannot take: a nonzero reward on a non-goal (non-terminal)
    /// state, or on a goal (terminal) state a reward other than an earlier goal state's (every
    /// goal must pay the same reward).
    #[error("solve_bfs needs zero reward outside goals and one goal reward; state {state} has reward {reward}")]
    NotProblemSolving {
        /// The state, as `Debug` text.
        state: String,
        /// Its reward.
        reward: f64,
    },
    /// A transition leads to a state missing from `states()`.
    #[error("a transition leads to a state not listed by states(): {0}")]
    UnknownState(String),
    /// Value iteration did not converge in the allowed sweeps.
    #[error("value iteration did not converge within {0} sweeps")]
    NoConvergence(usize),
}

/// V* and Q* of a finite MDP, indexed by state.
#[derive(Clone, Debug)]
pub struct Solution<S, A> {
    states: Vec<S>,
    index: FastMap<S, usize>,
    values: Vec<f64>,
    action_values: Vec<Vec<(A, f64)>>,
    distances: Option<Vec<Option<u32>>>,
}

impl<S: Clone + Eq + std::hash::Hash, A: Copy + Eq> Solution<S, A> {
    /// The states, in the order `FiniteMdp::states` gave them.
    pub fn states(&self) -> &[S] {
        &self.states
    }

    /// V*(s), or `None` if `s` is not a state of the task.
    pub fn value(&self, state: &S) -> Option<f64> {
        self.index.get(state).map(|&i| self.values[i])
    }

    /// Q*(s, a), or `None` if `s` is unknown or `a` is not available in it.
    pub fn action_value(&self, state: &S, action: A) -> Option<f64> {
        let i = *self.index.get(state)?;
        self.action_values[i]
            .iter()
            .find(|(a, _)| *a == action)
            .map(|&(_, q)| q)
    }

    /// All (action, Q*) pairs of a state.
    pub fn action_values(&self, state: &S) -> Option<&[(A, f64)]> {
        self.index
            .get(state)
            .map(|&i| self.action_values[i].as_slice())
    }

    /// The optimal actions in `state`: those whose Q* is within `tolerance` of the best.
    pub fn optimal_actions(&self, state: &S, tolerance: f64) -> Vec<A> {
        let Some(qs) = self.action_values(state) else {
            return Vec::new();
        };
        let best = qs.iter().map(|&(_, q)| q).fold(f64::NEG_INFINITY, f64::max);
        qs.iter()
            .filter(|&&(_, q)| q >= best - tolerance)
            .map(|&(a, _)| a)
            .collect()
    }

    /// Whether the values are exact: a BFS solution, whose values are `R(g)·γ^(d−1)` computed
    /// alike for equal distances, so that equal values are equal to the last bit and unequal
    /// ones differ by a factor γ or more. Value iteration's values are converged to an absolute
    /// tolerance instead.
    pub fn is_exact(&self) -> bool {
        self.distances.is_some()
    }

    /// Steps to the nearest goal (BFS solutions only; `None` inside if the goal is unreachable).
    pub fn distance(&self, state: &S) -> Option<Option<u32>> {
        let d = self.distances.as_ref()?;
        self.index.get(state).map(|&i| d[i])
    }
}

fn check_gamma(gamma: f64) -> Result<(), SolveError> {
    if (0.0..1.0).contains(&gamma) {
        Ok(())
    } else {
        Err(SolveError::Gamma(gamma))
    }
}

/// Each state's position in `states`.
fn index_of<S: Clone + Eq + std::hash::Hash>(states: &[S]) -> FastMap<S, usize> {
    states
        .iter()
        .cloned()
        .enumerate()
        .map(|(i, s)| (s, i))
        .collect()
}

/// Q* of every state from its per-action table (per state, each action with what it leads to):
/// each action's value is `q` of what it leads to.
fn action_values_of<A: Copy, T>(
    table: &[Vec<(A, T)>],
    q: impl Fn(&T) -> f64,
) -> Vec<Vec<(A, f64)>> {
    table
        .iter()
        .map(|per_action| per_action.iter().map(|(a, t)| (*a, q(t))).collect())
        .collect()
}

/// Solves a deterministic problem-solving task by backward breadth-first search from the goals.
///
/// Requires every transition to have one outcome, zero reward outside goal states and the same
/// reward `R(g)` on every goal. Then `V*(s) = R(g)·γ^(d(s)−1)` (paper Section 3) where `d(s)` is the
/// distance to the goal, and `Q*(s, a) = R(s')` if `s'` is a goal, else `γ·V*(s')`.
/// States that cannot reach a goal get value 0.
///
/// # Example
///
/// On the chain of Figure 5a, s0 is 7 steps from the goal, so `V*(s0) = 5000·γ⁶`.
///
/// ```
/// use deictic_mdp::{solve_bfs, Chain, ChainAction, ChainState};
///
/// let solution = solve_bfs(&Chain::paper(), 0.9).unwrap();
/// let v0 = solution.value(&ChainState(0)).unwrap();
/// assert!((v0 - 5000.0 * 0.9f64.powi(6)).abs() < 1e-9);
/// assert_eq!(solution.distance(&ChainState(0)), Some(Some(7)));
/// assert_eq!(solution.optimal_actions(&ChainState(3), 1e-9), [ChainAction::Right]);
/// ```
pub fn solve_bfs<M: FiniteMdp>(
    mdp: &M,
    gamma: f64,
) -> Result<Solution<M::State, M::Action>, SolveError> {
    check_gamma(gamma)?;
    let states = mdp.states();
    let index = index_of(&states);
    let n = states.len();
    let mut goal_reward = None;
    for s in &states {
        let r = mdp.reward(s);
        if mdp.is_terminal(s) {
            match goal_reward {
                None => goal_reward = Some(r),
                Some(g) if g == r => {}
                Some(_) => {
                    return Err(SolveError::NotProblemSolving {
                        state: format!("{s:?}"),
                        reward: r,
                    })
                }
            }
        } else if r != 0.0 {
            return Err(SolveError::NotProblemSolving {
                state: format!("{s:?}"),
                reward: r,
            });
        }
    }
    let goal_reward = goal_reward.unwrap_or(0.0);

    // Forward edges, then reverse them for the backward search.
    let mut successors: Vec<Vec<(M::Action, usize)>> = vec![Vec::new(); n];
    let mut predecessors: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, s) in states.iter().enumerate() {
        if mdp.is_terminal(s) {
            continue;
        }
        for a in mdp.actions(s) {
            let out = mdp.outcomes(s, a);
            if out.len() != 1 {
                return Err(SolveError::NotDeterministic {
                    state: format!("{s:?}"),
                    action: format!("{a:?}"),
                    n: out.len(),
                });
            }
            let j = *index
                .get(&out[0].0)
                .ok_or_else(|| SolveError::UnknownState(format!("{:?}", out[0].0)))?;
            successors[i].push((a, j));
            predecessors[j].push(i);
        }
    }

    let mut distances: Vec<Option<u32>> = vec![None; n];
    let mut queue = VecDeque::new();
    for (i, s) in states.iter().enumerate() {
        if mdp.is_terminal(s) {
            distances[i] = Some(0);
            queue.push_back(i);
        }
    }
    while let Some(j) = queue.pop_front() {
        let dj = distances[j].expect("queued states have a distance");
        for &i in &predecessors[j] {
            if distances[i].is_none() {
                distances[i] = Some(dj + 1);
                queue.push_back(i);
            }
        }
    }

    let value_of = |i: usize, terminal: bool| -> f64 {
        match distances[i] {
            _ if terminal => 0.0,
            Some(d) => goal_reward * gamma.powi(d as i32 - 1),
            None => 0.0,
        }
    };
    let terminal: Vec<bool> = states.iter().map(|s| mdp.is_terminal(s)).collect();
    let values: Vec<f64> = (0..n).map(|i| value_of(i, terminal[i])).collect();
    let q = |&j: &usize| {
        if terminal[j] {
            goal_reward
        } else {
            gamma * values[j]
        }
    };
    let action_values = action_values_of(&successors, q);
    Ok(Solution {
        states,
        index,
        values,
        action_values,
        distances: Some(distances),
    })
}

/// Per action, the (next state index, probability) pairs of one state.
type ActionTable<A> = Vec<(A, Vec<(usize, f64)>)>;

/// Solves any finite MDP by value iteration: `V(s) ← max_a Σ_{s'} P(s'|s,a)·[R(s') + γ·V(s')]`
/// with `V = 0` at terminal states, until the largest change is below `tolerance`.
pub fn value_iteration<M: FiniteMdp>(
    mdp: &M,
    gamma: f64,
    tolerance: f64,
    max_sweeps: usize,
) -> Result<Solution<M::State, M::Action>, SolveError> {
    check_gamma(gamma)?;
    let states = mdp.states();
    let index = index_of(&states);
    let n = states.len();
    let terminal: Vec<bool> = states.iter().map(|s| mdp.is_terminal(s)).collect();
    let rewards: Vec<f64> = states.iter().map(|s| mdp.reward(s)).collect();
    // Transition table: per state, per action, a list of (next index, probability).
    let mut table: Vec<ActionTable<M::Action>> = Vec::with_capacity(n);
    for (i, s) in states.iter().enumerate() {
        let mut per_action = Vec::new();
        if !terminal[i] {
            for a in mdp.actions(s) {
                let mut out = Vec::new();
                for (t, p) in mdp.outcomes(s, a) {
                    let j = *index
                        .get(&t)
                        .ok_or_else(|| SolveError::UnknownState(format!("{t:?}")))?;
                    out.push((j, p));
                }
                per_action.push((a, out));
            }
        }
        table.push(per_action);
    }
    let backup = |values: &[f64], out: &[(usize, f64)]| -> f64 {
        out.iter()
            .map(|&(j, p)| p * (rewards[j] + if terminal[j] { 0.0 } else { gamma * values[j] }))
            .sum()
    };
    let mut values = vec![0.0; n];
    let mut converged = false;
    for _ in 0..max_sweeps {
        let mut delta: f64 = 0.0;
        for i in 0..n {
            if terminal[i] || table[i].is_empty() {
                continue;
            }
            let best = table[i]
                .iter()
                .map(|(_, out)| backup(&values, out))
                .fold(f64::NEG_INFINITY, f64::max);
            delta = delta.max((best - values[i]).abs());
            values[i] = best;
        }
        if delta < tolerance {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(SolveError::NoConvergence(max_sweeps));
    }
    let action_values = action_values_of(&table, |out| backup(&values, out));
    Ok(Solution {
        states,
        index,
        values,
        action_values,
        distances: None,
    })
}
