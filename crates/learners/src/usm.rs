//! Utile Suffix Memory (McCallum, ICML 1995), beyond the paper: a learner that grows the memory
//! it needs. It keeps the chain of its past instances (internal state seen, internal action taken,
//! reward), and a suffix tree over their histories, read backwards from the current internal state
//! `o_t`: the root branches on `o_t`, a node at depth 1 on the action before it `a_{t−1}`, at
//! depth 2 on `o_{t−1}`, and so on. The leaves are the learner's states; an instance belongs to the
//! leaf its history's suffix leads to. Below each leaf lies a fringe of `fringe_depth` further
//! history elements; when a fringe node's instances have a distribution of values
//! `Q(i) = r_i + γ·U(leaf of the next instance)` that a two-sample Kolmogorov–Smirnov test tells
//! apart from the rest of the leaf's (for one action), the distinctions down to that fringe node
//! are made permanent: the leaf splits. Action values are estimated from the instances of each
//! leaf: `Q(s, a) = R(s, a) + γ·Σ_{s'} Pr(s' | s, a)·U(s')`, `U(s) = max_a Q(s, a)`.
//!
//! Like plain Q ([`crate::QLearner`]) it runs over all internal actions in one cycle: every overt
//! or perceptual action is a step with its own decision (the same exploring rule and the same
//! draws), perceptual actions have reward 0, `n_quit` counts overt actions and
//! `TrialLimits::max_actions` caps all of them. Histories do not reach into an earlier trial: the
//! elements older than a trial's start are padding ([`PAD`]). docs/model.md section 9.22 gives
//! every choice and says which are ours.
//!
//! Determinism: the only random numbers are the run generator's decision draws, in plain Q's
//! order; the tree's children are found through a hash map that is only looked up, never iterated,
//! and every loop that makes a decision runs in the order of node ids or of stored instances.

use crate::cycle::Target;
use crate::flat::{run_flat_trial, FlatCycle, Outcome};
use crate::params::{ParamError, Truncation, UsmParams};
use crate::report::{explore, TrialLimits, TrialReport};
use crate::table::{argmax_row, max_of, QTable, StateHasher};
use crate::{Learner, TrialMode};
use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;
use std::collections::{HashMap, VecDeque};
use std::hash::BuildHasherDefault;

/// What a history element older than the trial's start reads as (no internal state or action is
/// `u32::MAX`).
pub const PAD: u32 = u32::MAX;

/// Deepest node of the tree, in history elements below the root (16 observations and the 16
/// actions between them, the reach of windowed Q's longest window).
pub const MAX_DEPTH: u32 = 32;

/// The id of a node of the tree (the root is 0). Ids are given in order of creation.
pub type NodeId = u32;

/// Where a step has no leaf: a greedy trial's step in a part of the tree never seen, or the last
/// step of a trial whose last instance does not bootstrap from it.
const NO_LEAF: NodeId = u32::MAX;

/// How the target of a trial's last instance is formed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Last {
    /// The trial goes on: its last instance bootstraps from the next step.
    #[default]
    Open,
    /// `r` alone (a goal, or a truncation under `Truncation::Zero`).
    Reward,
    /// `r + γ·U(next)` (a truncation under `Truncation::Bootstrap`).
    Bootstrap,
    /// No instance (a greedy trial's last step, or a truncation under `Truncation::Skip`).
    Skip,
}

/// The steps of one trial: `obs[j]` is the internal state seen at step j, `acts[j]` the action
/// taken there, `rewards[j]` its reward, `leaves[j]` the leaf of step j's history (one more
/// observation and leaf than actions: the state after the last action).
#[derive(Clone, Debug, Default)]
struct TrialLog {
    obs: Vec<u32>,
    acts: Vec<u8>,
    rewards: Vec<f64>,
    leaves: Vec<NodeId>,
    last: Last,
}

impl TrialLog {
    fn clear(&mut self) {
        self.obs.clear();
        self.acts.clear();
        self.rewards.clear();
        self.leaves.clear();
        self.last = Last::Open;
    }

    /// History element `k` back from step `j`: `o_j` (k = 0), `a_{j−1}` (1), `o_{j−1}` (2), …;
    /// [`PAD`] before the trial's start.
    #[inline]
    fn element(&self, j: usize, k: u32) -> u32 {
        let m = (k as usize).div_ceil(2);
        if m > j {
            PAD
        } else if k.is_multiple_of(2) {
            self.obs[j - m]
        } else {
            self.acts[j - m] as u32
        }
    }

    /// Whether step j's action is an instance (has a target).
    #[inline]
    fn counted(&self, j: usize) -> bool {
        j + 1 < self.acts.len() || self.last != Last::Skip
    }

    /// Whether step j's instance bootstraps from step j + 1.
    #[inline]
    fn bootstraps(&self, j: usize) -> bool {
        j + 1 < self.acts.len() || matches!(self.last, Last::Open | Last::Bootstrap)
    }
}

/// The instances of one (leaf, action): how many, their reward sum, and how many went on to each
/// next leaf (in order of first sight).
#[derive(Clone, Debug, Default)]
struct ActionStats {
    n: u32,
    reward_sum: f64,
    next: Vec<(NodeId, u32)>,
}

impl ActionStats {
    fn add_next(&mut self, leaf: NodeId) {
        match self.next.iter_mut().find(|(l, _)| *l == leaf) {
            Some((_, c)) => *c += 1,
            None => self.next.push((leaf, 1)),
        }
    }

    fn remove_next(&mut self, leaf: NodeId) {
        let i = self
            .next
            .iter()
            .position(|(l, _)| *l == leaf)
            .expect("a counted successor");
        self.next[i].1 -= 1;
        if self.next[i].1 == 0 {
            self.next.remove(i);
        }
    }
}

/// A leaf: its action values, the statistics of its instances per action, its steps (as
/// `trial id << 32 | step`, oldest first) and how many instances it got since its last test.
#[derive(Clone, Debug)]
struct Leaf {
    q: Vec<f64>,
    stats: Vec<ActionStats>,
    steps: VecDeque<u64>,
    fresh: u32,
}

#[derive(Clone, Debug)]
struct Node {
    /// The history element this node branches on (if internal); its distance from the root.
    depth: u32,
    /// The parent and the history element's value that leads here (the root has none).
    parent: NodeId,
    key: u32,
    leaf: Option<Box<Leaf>>,
}

/// The suffix tree: nodes, the children map (looked up, never iterated) and the leaf count.
#[derive(Clone, Debug)]
struct Tree {
    nodes: Vec<Node>,
    children: HashMap<u64, NodeId, BuildHasherDefault<StateHasher>>,
    n_leaves: usize,
    n_actions: usize,
}

#[inline]
fn child_key(node: NodeId, key: u32) -> u64 {
    (node as u64) << 32 | key as u64
}

#[inline]
fn step_ref(trial: u32, j: usize) -> u64 {
    (trial as u64) << 32 | j as u64
}

#[inline]
fn unpack(r: u64) -> (u32, usize) {
    ((r >> 32) as u32, (r & 0xFFFF_FFFF) as usize)
}

impl Tree {
    fn new(n_actions: usize) -> Self {
        Self {
            nodes: vec![Node {
                depth: 0,
                parent: NO_LEAF,
                key: PAD,
                leaf: None,
            }],
            children: HashMap::default(),
            n_leaves: 0,
            n_actions,
        }
    }

    fn leaf(&self, id: NodeId) -> &Leaf {
        self.nodes[id as usize].leaf.as_deref().expect("a leaf")
    }

    fn leaf_mut(&mut self, id: NodeId) -> &mut Leaf {
        self.nodes[id as usize].leaf.as_deref_mut().expect("a leaf")
    }

    /// A new leaf under `parent` for `key`, starting from the action values `q`.
    fn new_leaf(&mut self, parent: NodeId, key: u32, q: Vec<f64>) -> NodeId {
        let id = NodeId::try_from(self.nodes.len()).expect("fewer than 2^32 nodes");
        assert!(id != NO_LEAF, "fewer than 2^32 − 1 nodes");
        let depth = self.nodes[parent as usize].depth + 1;
        self.nodes.push(Node {
            depth,
            parent,
            key,
            leaf: Some(Box::new(Leaf {
                q,
                stats: vec![ActionStats::default(); self.n_actions],
                steps: VecDeque::new(),
                fresh: 0,
            })),
        });
        self.children.insert(child_key(parent, key), id);
        self.n_leaves += 1;
        id
    }

    /// The leaf of step `j`'s history in `log`; under an internal node without a child for the
    /// history's element, a new leaf with the initial values `initial` when `create`, else
    /// [`NO_LEAF`].
    fn locate(&mut self, log: &TrialLog, j: usize, create: Option<&[f64]>) -> NodeId {
        let mut node: NodeId = 0;
        loop {
            let n = &self.nodes[node as usize];
            if n.leaf.is_some() {
                return node;
            }
            let key = log.element(j, n.depth);
            match self.children.get(&child_key(node, key)) {
                Some(&c) => node = c,
                None => {
                    return match create {
                        Some(initial) => self.new_leaf(node, key, initial.to_vec()),
                        None => NO_LEAF,
                    }
                }
            }
        }
    }

    /// `U(s) = max_a Q(s, a)`.
    #[inline]
    fn utility(&self, leaf: NodeId) -> f64 {
        max_of(&self.leaf(leaf).q)
    }

    /// `Q(s, a) ← R(s, a) + γ·Σ_{s'} Pr(s' | s, a)·U(s')` from the instances of (s, a); no change if
    /// it has none.
    fn backup(&mut self, leaf: NodeId, action: usize, gamma: f64) {
        let st = &self.leaf(leaf).stats[action];
        if st.n == 0 {
            return;
        }
        let n = st.n as f64;
        let mut future = 0.0;
        for &(next, count) in &st.next {
            future += count as f64 * self.utility(next);
        }
        let q = st.reward_sum / n + gamma * (future / n);
        self.leaf_mut(leaf).q[action] = q;
    }

    /// Adds an instance of `action` to `leaf`'s statistics.
    fn add_instance(&mut self, leaf: NodeId, action: usize, reward: f64, next: Option<NodeId>) {
        let l = self.leaf_mut(leaf);
        l.fresh += 1;
        let st = &mut l.stats[action];
        st.n += 1;
        st.reward_sum += reward;
        if let Some(next) = next {
            st.add_next(next);
        }
    }
}

/// One instance of a leaf under test: its action, the history elements of its fringe, its value.
struct Item {
    action: u8,
    keys: [u32; crate::params::MAX_FRINGE_DEPTH as usize],
    value: f64,
}

/// The two-sample Kolmogorov–Smirnov statistic `sup_x |F_G(x) − F_R(x)|` between a group `g` of the
/// sorted sample `all` and the rest `R = all ∖ g` (both sorted). The supremum is reached at a
/// value of `g` or just below one, so only those are evaluated: O(|g|·log|all|).
pub fn ks_statistic_against_rest(all: &[f64], g: &[f64]) -> f64 {
    let n_g = g.len() as f64;
    let n_r = (all.len() - g.len()) as f64;
    let mut d: f64 = 0.0;
    let mut i = 0;
    while i < g.len() {
        let x = g[i];
        let g_lt = i;
        while i < g.len() && g[i] <= x {
            i += 1;
        }
        let g_le = i;
        let a_lt = all.partition_point(|&v| v < x);
        let a_le = all.partition_point(|&v| v <= x);
        let below = (g_lt as f64 / n_g - (a_lt - g_lt) as f64 / n_r).abs();
        let at = (g_le as f64 / n_g - (a_le - g_le) as f64 / n_r).abs();
        d = d.max(below).max(at);
    }
    d
}

/// The asymptotic p-value of a two-sample Kolmogorov–Smirnov statistic `d` for samples of `n1`
/// and `n2`: `Q_KS((√nₑ + 0.12 + 0.11/√nₑ)·d)` with `nₑ = n1·n2/(n1 + n2)` and
/// `Q_KS(λ) = 2·Σ_{j≥1} (−1)^{j−1}·e^{−2j²λ²}` (Stephens' approximation, as in Numerical Recipes).
pub fn ks_p_value(d: f64, n1: usize, n2: usize) -> f64 {
    let ne = (n1 * n2) as f64 / (n1 + n2) as f64;
    let s = ne.sqrt();
    let lambda = (s + 0.12 + 0.11 / s) * d;
    if lambda < 0.3 {
        return 1.0;
    }
    let a = -2.0 * lambda * lambda;
    let mut sum = 0.0;
    let mut sign = 2.0;
    for j in 1..=100 {
        let term = sign * (a * (j * j) as f64).exp();
        sum += term;
        if term.abs() < 1e-12 {
            break;
        }
        sign = -sign;
    }
    sum.clamp(0.0, 1.0)
}

/// The Utile Suffix Memory learner.
///
/// # Example
///
/// On the transparent chain (Figure 5a), 300 trials find the 7-step path.
///
/// ```
/// use deictic_learners::{UtileSuffixMemory, UsmParams};
/// use deictic_learners::{Learner, TrialLimits, TrialMode, TrialReport};
/// use deictic_mdp::{Chain, ChainState};
/// use deictic_perception::{AliasedChain, Embodied, Environment};
/// use rand::SeedableRng;
///
/// let mut env = Embodied::new(Chain::paper(), AliasedChain::identity(7), ChainState(0));
/// let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
/// let limits = TrialLimits { n_quit: 100, max_actions: 100 };
/// let mut report = TrialReport::default();
/// let mut usm = UtileSuffixMemory::new(UsmParams::default(), env.n_overt(), env.n_perceptual())
///     .unwrap();
/// for _ in 0..300 {
///     env.reset(&mut rng);
///     usm.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
/// }
/// env.reset(&mut rng);
/// usm.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Greedy);
/// assert!(report.solved);
/// assert_eq!(report.steps, 7);
/// ```
#[derive(Clone, Debug)]
pub struct UtileSuffixMemory {
    params: UsmParams,
    tree: Tree,
    /// The stored trials, oldest first; `trials[0]` has id `first_trial`.
    trials: VecDeque<TrialLog>,
    first_trial: u32,
    /// The log of a greedy trial (never stored).
    scratch: TrialLog,
    initial: Vec<f64>,
    n_instances: usize,
    learning_trials: u64,
    splits: u64,
    n_overt: usize,
    n_actions: usize,
}

impl UtileSuffixMemory {
    /// A learner for `n_overt` overt and `n_perceptual` perceptual actions; parameters checked here.
    pub fn new(params: UsmParams, n_overt: usize, n_perceptual: usize) -> Result<Self, ParamError> {
        params.check()?;
        crate::params::check_actions(n_overt, n_perceptual)?;
        let n_actions = n_overt + n_perceptual;
        Ok(Self {
            params,
            tree: Tree::new(n_actions),
            trials: VecDeque::new(),
            first_trial: 0,
            scratch: TrialLog::default(),
            initial: vec![params.initial_value; n_actions],
            n_instances: 0,
            learning_trials: 0,
            splits: 0,
            n_overt,
            n_actions,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &UsmParams {
        &self.params
    }

    /// Leaves of the tree (the learner's states).
    pub fn n_leaves(&self) -> usize {
        self.tree.n_leaves
    }

    /// Instances stored (at most `max_instances`, or one trial's if that is more).
    pub fn n_instances(&self) -> usize {
        self.n_instances
    }

    /// Trials stored (the oldest are forgotten past `max_instances`).
    pub fn n_stored_trials(&self) -> usize {
        self.trials.len()
    }

    /// Splits made so far (a promotion down a fringe path of length k counts k).
    pub fn splits(&self) -> u64 {
        self.splits
    }

    /// The leaf a history leads to, the history given newest first, `[o_t, a_{t−1}, o_{t−1}, …]`
    /// (actions as their index), elements beyond the slice reading as [`PAD`]; `None` if the tree
    /// has no leaf for it yet.
    pub fn leaf_of(&self, history: &[u32]) -> Option<NodeId> {
        let mut node: NodeId = 0;
        loop {
            let n = &self.tree.nodes[node as usize];
            if n.leaf.is_some() {
                return Some(node);
            }
            let key = history.get(n.depth as usize).copied().unwrap_or(PAD);
            node = *self.tree.children.get(&child_key(node, key))?;
        }
    }

    /// The suffix a node stands for, newest first (`[o_t, a_{t−1}, …]`, as many elements as its
    /// depth).
    pub fn suffix(&self, node: NodeId) -> Vec<u32> {
        let mut out = Vec::new();
        let mut at = node;
        while at != 0 {
            let n = &self.tree.nodes[at as usize];
            out.push(n.key);
            at = n.parent;
        }
        out.reverse();
        out
    }

    /// A leaf's action values (`None` if `node` is not a leaf).
    pub fn values(&self, node: NodeId) -> Option<&[f64]> {
        self.tree
            .nodes
            .get(node as usize)?
            .leaf
            .as_deref()
            .map(|l| &l.q[..])
    }

    /// Instances of `action` in a leaf (0 if `node` is not a leaf).
    pub fn instances(&self, node: NodeId, action: InternalAction) -> u32 {
        self.tree
            .nodes
            .get(node as usize)
            .and_then(|n| n.leaf.as_deref())
            .map_or(0, |l| l.stats[action.index()].n)
    }

    fn log(&self, trial: u32) -> &TrialLog {
        &self.trials[(trial - self.first_trial) as usize]
    }

    /// The value of step j's instance, `r + γ·U(next leaf)` (`r` when it does not bootstrap).
    fn instance_value(&self, log: &TrialLog, j: usize) -> f64 {
        let future = if log.bootstraps(j) {
            self.params.gamma * self.tree.utility(log.leaves[j + 1])
        } else {
            0.0
        };
        log.rewards[j] + future
    }

    /// After a learning trial: one backward pass of backups over its instances, storing it,
    /// forgetting the oldest trials past the cap, and the split test every `split_every` trials.
    fn end_learning_trial(&mut self, log: TrialLog) {
        let gamma = self.params.gamma;
        for j in (0..log.acts.len()).rev() {
            if log.counted(j) {
                self.tree.backup(log.leaves[j], log.acts[j] as usize, gamma);
            }
        }
        self.trials.push_back(log);
        while self.n_instances > self.params.max_instances as usize && self.trials.len() > 1 {
            self.forget_oldest();
        }
        self.learning_trials += 1;
        if self
            .learning_trials
            .is_multiple_of(self.params.split_every as u64)
        {
            self.split_tests();
        }
    }

    /// Forgets the oldest stored trial: its steps leave their leaves, its instances the leaves'
    /// statistics, and the values of the (leaf, action) pairs it touched are backed up again.
    fn forget_oldest(&mut self) {
        let log = self.trials.pop_front().expect("a stored trial");
        let id = self.first_trial;
        self.first_trial += 1;
        let mut touched = Vec::new();
        for j in 0..log.obs.len() {
            let leaf = log.leaves[j];
            if leaf == NO_LEAF {
                continue;
            }
            let l = self.tree.leaf_mut(leaf);
            let front = l.steps.pop_front();
            debug_assert_eq!(front, Some(step_ref(id, j)), "the oldest step is first");
            if j < log.acts.len() && log.counted(j) {
                let a = log.acts[j] as usize;
                let st = &mut l.stats[a];
                st.n -= 1;
                st.reward_sum -= log.rewards[j];
                if st.n == 0 {
                    st.reward_sum = 0.0;
                }
                if log.bootstraps(j) {
                    st.remove_next(log.leaves[j + 1]);
                }
                self.n_instances -= 1;
                touched.push((leaf, a));
            }
        }
        touched.sort_unstable();
        touched.dedup();
        for (leaf, a) in touched {
            self.tree.backup(leaf, a, self.params.gamma);
        }
    }

    /// Tests every leaf (in id order) that got instances since its last test, and promotes the
    /// most significant fringe node of each.
    fn split_tests(&mut self) {
        let n_nodes = self.tree.nodes.len();
        for node in 0..n_nodes as NodeId {
            if self.tree.n_leaves >= self.params.max_leaves as usize {
                return;
            }
            match self.tree.nodes[node as usize].leaf.as_deref_mut() {
                Some(l) if l.fresh > 0 => l.fresh = 0,
                _ => continue,
            }
            if let Some(path) = self.test(node) {
                self.promote(node, &path);
            }
        }
    }

    /// The K-S test of a leaf's fringe: per action with enough instances, each fringe node (the
    /// instances that share the next 1, …, `fringe_depth` history elements) against the rest of
    /// the leaf. Returns the path (history elements below the leaf) of the node with the smallest
    /// p-value below the significance level; the first such in (action, depth, key) order on ties.
    pub(crate) fn test(&self, node: NodeId) -> Option<Vec<u32>> {
        let depth = self.tree.nodes[node as usize].depth;
        let levels = self
            .params
            .fringe_depth
            .min(MAX_DEPTH.saturating_sub(depth)) as usize;
        if levels == 0 {
            return None;
        }
        let min = self.params.min_instances as usize;
        let leaf = self.tree.leaf(node);
        let mut items = Vec::with_capacity(leaf.steps.len());
        for &r in &leaf.steps {
            let (trial, j) = unpack(r);
            let log = self.log(trial);
            if j >= log.acts.len() || !log.counted(j) {
                continue;
            }
            let mut keys = [0u32; crate::params::MAX_FRINGE_DEPTH as usize];
            for (k, key) in keys.iter_mut().enumerate().take(levels) {
                *key = log.element(j, depth + k as u32);
            }
            items.push(Item {
                action: log.acts[j],
                keys,
                value: self.instance_value(log, j),
            });
        }
        items.sort_by_key(|i| (i.action, i.keys));
        let mut best: Option<(f64, Vec<u32>)> = None;
        let mut all = Vec::new();
        let mut group = Vec::new();
        let mut lo = 0;
        while lo < items.len() {
            let action = items[lo].action;
            let hi = lo + items[lo..].partition_point(|i| i.action == action);
            let run = &items[lo..hi];
            lo = hi;
            if run.len() < 2 * min {
                continue;
            }
            all.clear();
            all.extend(run.iter().map(|i| i.value));
            all.sort_by(f64::total_cmp);
            for level in 1..=levels {
                let mut g0 = 0;
                while g0 < run.len() {
                    let prefix = &run[g0].keys[..level];
                    let g1 = g0 + run[g0..].partition_point(|i| &i.keys[..level] == prefix);
                    let (start, n_g) = (g0, g1 - g0);
                    g0 = g1;
                    if n_g < min || run.len() - n_g < min {
                        continue;
                    }
                    group.clear();
                    group.extend(run[start..start + n_g].iter().map(|i| i.value));
                    group.sort_by(f64::total_cmp);
                    let d = ks_statistic_against_rest(&all, &group);
                    let p = ks_p_value(d, n_g, run.len() - n_g);
                    if p < self.params.significance && best.as_ref().is_none_or(|(b, _)| p < *b) {
                        best = Some((p, run[start].keys[..level].to_vec()));
                    }
                }
            }
        }
        best.map(|(_, path)| path)
    }

    /// Splits `node` and then, along `path`, each child down to the fringe node that tested
    /// significant (while the leaf cap allows).
    fn promote(&mut self, node: NodeId, path: &[u32]) {
        let mut at = node;
        for (i, &key) in path.iter().enumerate() {
            if self.tree.n_leaves >= self.params.max_leaves as usize {
                return;
            }
            self.split(at);
            if i + 1 < path.len() {
                at = *self
                    .tree
                    .children
                    .get(&child_key(at, key))
                    .expect("the fringe node's instances make its child");
            }
        }
    }

    /// Splits a leaf on its next history element: one child per value its steps have, each
    /// starting from the leaf's action values; the children's statistics are rebuilt from their
    /// instances, the instances elsewhere that went on to the leaf now go on to the child their
    /// next step is in, and every value involved is backed up.
    fn split(&mut self, leaf: NodeId) {
        let gamma = self.params.gamma;
        let old = self.tree.nodes[leaf as usize]
            .leaf
            .take()
            .expect("a leaf to split");
        self.tree.n_leaves -= 1;
        let depth = self.tree.nodes[leaf as usize].depth;
        let first_new = self.tree.nodes.len() as NodeId;
        for &r in &old.steps {
            let (trial, j) = unpack(r);
            let k = (trial - self.first_trial) as usize;
            let key = self.trials[k].element(j, depth);
            let child = match self.tree.children.get(&child_key(leaf, key)) {
                Some(&c) => c,
                None => self.tree.new_leaf(leaf, key, old.q.clone()),
            };
            self.tree.leaf_mut(child).steps.push_back(r);
            self.trials[k].leaves[j] = child;
        }
        let mut touched = Vec::new();
        for &r in &old.steps {
            let (trial, j) = unpack(r);
            let log = &self.trials[(trial - self.first_trial) as usize];
            if j < log.acts.len() && log.counted(j) {
                let next = log.bootstraps(j).then(|| log.leaves[j + 1]);
                self.tree
                    .add_instance(log.leaves[j], log.acts[j] as usize, log.rewards[j], next);
            }
            if j > 0 {
                // The instance before this step bootstraps from it.
                let pred = log.leaves[j - 1];
                if pred < first_new {
                    let a = log.acts[j - 1] as usize;
                    let st = &mut self.tree.leaf_mut(pred).stats[a];
                    st.remove_next(leaf);
                    st.add_next(log.leaves[j]);
                    touched.push((pred, a));
                }
            }
        }
        for child in first_new..self.tree.nodes.len() as NodeId {
            self.tree.leaf_mut(child).fresh = 0;
            for a in 0..self.n_actions {
                self.tree.backup(child, a, gamma);
            }
        }
        touched.sort_unstable();
        touched.dedup();
        for (pred, a) in touched {
            self.tree.backup(pred, a, gamma);
        }
        self.splits += 1;
    }
}

/// A trial of [`UtileSuffixMemory`] in progress: its log, the step reached, its id, and the
/// initial values, set aside for the trial (new leaves start from them in a learning trial).
pub(crate) struct UsmTrial {
    log: TrialLog,
    j: usize,
    id: u32,
    initial: Vec<f64>,
}

impl FlatCycle for UtileSuffixMemory {
    type Cursor = UsmTrial;

    #[inline(always)]
    fn n_overt(&self) -> usize {
        self.n_overt
    }

    #[inline(always)]
    fn truncation(&self) -> Truncation {
        self.params.truncation
    }

    /// The trial's log (a fresh one when learning, the scratch one otherwise) and its first leaf.
    #[inline(always)]
    fn start<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &E,
        learn: bool,
        _rng: &mut R,
    ) -> UsmTrial {
        let initial = std::mem::take(&mut self.initial);
        let create = learn.then_some(&initial[..]);
        let mut log = if learn {
            TrialLog::default()
        } else {
            let mut l = std::mem::take(&mut self.scratch);
            l.clear();
            l
        };
        let id = self.first_trial + self.trials.len() as u32;
        log.obs.push(env.observe().0);
        let first = self.tree.locate(&log, 0, create);
        log.leaves.push(first);
        if learn {
            self.tree.leaf_mut(first).steps.push_back(step_ref(id, 0));
        }
        UsmTrial {
            log,
            j: 0,
            id,
            initial,
        }
    }

    /// Plain Q's decision over the leaf's values; the event names the internal state seen.
    #[inline(always)]
    fn decide<R: Rng + ?Sized>(
        &mut self,
        trial: &UsmTrial,
        learn: bool,
        rng: &mut R,
    ) -> (InternalAction, InternalState) {
        let x = trial.log.leaves[trial.j];
        let row = (x != NO_LEAF).then(|| &self.tree.leaf(x).q[..]);
        let greedy = argmax_row(row, 0..self.n_actions, self.params.ties, rng);
        let action = explore(greedy, learn, self.params.p, self.n_actions, rng);
        (action, InternalState(trial.log.obs[trial.j]))
    }

    /// Logs the step, locates the next leaf, and adds the instance to its leaf and backs it up.
    #[inline(always)]
    fn learn<E: Environment, R: Rng + ?Sized>(
        &mut self,
        trial: &mut UsmTrial,
        env: &E,
        action: InternalAction,
        outcome: Outcome,
        _rng: &mut R,
    ) -> Option<f64> {
        let gamma = self.params.gamma;
        let (j, id, learn) = (trial.j, trial.id, outcome.learn);
        let (end, target) = (outcome.end, outcome.target);
        let create = learn.then_some(&trial.initial[..]);
        let log = &mut trial.log;
        let x = log.leaves[j];
        log.acts.push(action.0);
        log.rewards.push(outcome.reward);
        log.obs.push(env.observe().0);
        log.last = match (end, target) {
            (None, _) => Last::Open,
            (_, Target::None) => Last::Skip,
            (_, Target::Reward) => Last::Reward,
            (_, Target::Bootstrap) => Last::Bootstrap,
        };
        let next = if end.is_none() || target == Target::Bootstrap {
            self.tree.locate(log, j + 1, create)
        } else {
            NO_LEAF
        };
        log.leaves.push(next);
        if learn && next != NO_LEAF {
            self.tree
                .leaf_mut(next)
                .steps
                .push_back(step_ref(id, j + 1));
        }
        trial.j += 1;
        let tree = &self.tree;
        let next_value = || {
            if next == NO_LEAF {
                self.params.initial_value
            } else {
                tree.utility(next)
            }
        };
        let value = target.value(outcome.reward, gamma, next_value)?;
        let a = action.index();
        let error = value - self.tree.leaf(x).q[a];
        let bootstrap = (target == Target::Bootstrap).then_some(next);
        self.tree.add_instance(x, a, outcome.reward, bootstrap);
        self.n_instances += 1;
        self.tree.backup(x, a, gamma);
        Some(error)
    }
}

impl Learner for UtileSuffixMemory {
    /// One trial over all internal actions, with plain Q's decision rule and draws. Learning, each
    /// action's instance is added to its leaf and the leaf's value for it backed up at once; the
    /// trial's end brings the backward pass, the cap and the split test
    /// ([`UsmParams::split_every`]). A greedy trial neither explores nor stores anything, and a
    /// history whose leaf does not exist reads as the initial value. An update's event names the
    /// internal state seen (not the leaf), so that the runner's consistency labels still apply;
    /// its error is the instance's value minus the leaf's value before the backup.
    fn run_trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: TrialLimits,
        rng: &mut R,
        report: &mut TrialReport,
        mode: TrialMode,
    ) {
        let trial = run_flat_trial(self, env, limits, rng, report, mode);
        self.initial = trial.initial;
        if mode == TrialMode::Learn {
            self.end_learning_trial(trial.log);
        } else {
            self.scratch = trial.log;
        }
    }

    /// Utile Suffix Memory keeps its values in its leaves, not in a table over internal states.
    fn table(&self) -> Option<&QTable> {
        None
    }

    /// The values of the leaf the history's suffix reaches ([`UtileSuffixMemory::leaf_of`] of the
    /// history read newest first); a history with no leaf yet reads as the initial values, as in
    /// a greedy trial.
    fn values_after(&self, history: &[u32]) -> Option<Vec<f64>> {
        if history.is_empty() {
            return None;
        }
        let newest_first: Vec<u32> = history.iter().rev().copied().collect();
        let values = self
            .leaf_of(&newest_first)
            .and_then(|leaf| self.values(leaf))
            .unwrap_or(&self.initial);
        Some(values.to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{TieBreak, Truncation};
    use crate::test_env::{close, limits, Scripted, AFTER_GOAL};
    use deictic_perception::Feedback;
    use rand::SeedableRng;

    const A: u32 = 10;
    const B: u32 = 11;
    const C: u32 = 12;

    impl UtileSuffixMemory {
        /// Every stored step is in the leaf its history leads to, each leaf's steps are in order,
        /// and each leaf's statistics are those of its instances.
        fn check_invariants(&self) {
            let mut total = 0;
            for (id, node) in self.tree.nodes.iter().enumerate() {
                let Some(l) = node.leaf.as_deref() else {
                    continue;
                };
                assert!(l
                    .steps
                    .iter()
                    .zip(l.steps.iter().skip(1))
                    .all(|(a, b)| a < b));
                let mut stats = vec![ActionStats::default(); self.n_actions];
                for &r in &l.steps {
                    let (trial, j) = unpack(r);
                    let log = self.log(trial);
                    assert_eq!(log.leaves[j], id as NodeId);
                    let history: Vec<u32> = (0..=MAX_DEPTH).map(|k| log.element(j, k)).collect();
                    assert_eq!(self.leaf_of(&history), Some(id as NodeId), "the suffix");
                    if j < log.acts.len() && log.counted(j) {
                        let st = &mut stats[log.acts[j] as usize];
                        st.n += 1;
                        st.reward_sum += log.rewards[j];
                        if log.bootstraps(j) {
                            st.add_next(log.leaves[j + 1]);
                        }
                    }
                }
                for (mine, kept) in stats.iter_mut().zip(&l.stats) {
                    assert_eq!(mine.n, kept.n);
                    assert!((mine.reward_sum - kept.reward_sum).abs() < 1e-9);
                    let mut kept_next = kept.next.clone();
                    kept_next.sort_unstable();
                    mine.next.sort_unstable();
                    assert_eq!(mine.next, kept_next);
                    total += mine.n as usize;
                }
            }
            assert_eq!(total, self.n_instances);
        }
    }

    fn params() -> UsmParams {
        UsmParams {
            gamma: 0.9,
            p: 1.0,
            ties: TieBreak::First,
            ..UsmParams::default()
        }
    }

    /// One trial of `usm` on `env` in `mode`, within `limits(10)`.
    fn ten_step_trial<E: Environment>(
        usm: &mut UtileSuffixMemory,
        env: &mut E,
        rng: &mut rand_pcg::Pcg64Mcg,
        report: &mut TrialReport,
        mode: TrialMode,
    ) {
        usm.run_trial(env, limits(10), rng, report, mode);
    }

    /// `values_after` reads the leaf of the history's newest element (the tree has depth one
    /// here): after A → B → goal (10), Q(A) = 9 and Q(B) = 10, whatever came before; an unseen
    /// state reads as the initial values, and an empty history as none.
    #[test]
    fn values_after_reads_the_leaf_of_the_newest_element() {
        let mut usm = UtileSuffixMemory::new(params(), 1, 0).unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let mut report = TrialReport::default();
        let mut env = Scripted::new(&[InternalState(A), InternalState(B)], 10.0);
        ten_step_trial(&mut usm, &mut env, &mut rng, &mut report, TrialMode::Learn);
        let value = |h: &[u32]| usm.values_after(h).unwrap()[0];
        assert!(close(value(&[A]), 9.0));
        assert!(close(value(&[A, 0, B]), 10.0));
        assert!(close(value(&[C, 0, B, 0, A]), 9.0));
        assert_eq!(usm.values_after(&[C]).unwrap(), [params().initial_value]);
        assert_eq!(usm.values_after(&[]), None);
    }

    /// Two trials, one action, γ = 0.9. First A → B → goal (10): the instance of A goes on to B
    /// (reward 0), that of B pays 10. At once Q(A) = 0 + 0.9·U(B) = 0 (B's value is still 0) and
    /// Q(B) = 10; the backward pass at the trial's end gives Q(A) = 0.9·10 = 9. Then A → C → goal
    /// (0): the new instance of A has value 0 + 0.9·U(C) = 0 (C is new), an error of −9, and A's
    /// model is now half to B, half to C: Q(A) = 0.9·(½·10 + ½·0) = 4.5, Q(C) = 0.
    #[test]
    fn q_backups_on_a_hand_computed_case() {
        let mut usm = UtileSuffixMemory::new(params(), 1, 0).unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let mut report = TrialReport::default();
        let (a, b, c) = (InternalState(A), InternalState(B), InternalState(C));
        let mut env = Scripted::new(&[a, b], 10.0);
        ten_step_trial(&mut usm, &mut env, &mut rng, &mut report, TrialMode::Learn);
        let errors: Vec<f64> = report.updates.iter().map(|u| u.error).collect();
        assert_eq!(errors, [0.0, 10.0]);
        assert_eq!(report.updates[1].state, b, "events name the state seen");
        let (la, lb) = (usm.leaf_of(&[A]).unwrap(), usm.leaf_of(&[B]).unwrap());
        assert!(close(usm.values(la).unwrap()[0], 9.0));
        assert!(close(usm.values(lb).unwrap()[0], 10.0));
        assert_eq!(
            usm.leaf_of(&[AFTER_GOAL.0]),
            None,
            "the goal's state is not a leaf"
        );
        let mut env = Scripted::new(&[a, c], 0.0);
        ten_step_trial(&mut usm, &mut env, &mut rng, &mut report, TrialMode::Learn);
        assert!(close(report.updates[0].error, -9.0));
        assert!(close(usm.values(la).unwrap()[0], 4.5));
        let lc = usm.leaf_of(&[C]).unwrap();
        assert_eq!(usm.values(lc).unwrap(), [0.0]);
        assert_eq!(usm.instances(la, InternalAction(0)), 2);
        assert_eq!((usm.n_leaves(), usm.n_instances()), (3, 4));
        usm.check_invariants();
        // A greedy trial stores nothing and changes no value.
        let mut env = Scripted::new(&[c, a], 100.0);
        ten_step_trial(&mut usm, &mut env, &mut rng, &mut report, TrialMode::Greedy);
        assert!(report.updates.is_empty());
        assert_eq!((usm.n_leaves(), usm.n_instances()), (3, 4));
        assert!(close(usm.values(la).unwrap()[0], 4.5));
    }

    /// A trial cut off after one action: `bootstrap` makes Q(A) = 0.9·U(B), `zero` makes it the
    /// reward 0, `skip` stores no instance.
    #[test]
    fn a_truncated_trial_ends_as_the_truncation_rule_says() {
        for (truncation, instances) in [
            (Truncation::Bootstrap, 1),
            (Truncation::Zero, 1),
            (Truncation::Skip, 0),
        ] {
            let p = UsmParams {
                truncation,
                initial_value: 2.0,
                ..params()
            };
            let mut usm = UtileSuffixMemory::new(p, 1, 0).unwrap();
            let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
            let mut report = TrialReport::default();
            let mut env = Scripted::new(&[InternalState(A), InternalState(B)], 10.0);
            usm.run_trial(&mut env, limits(1), &mut rng, &mut report, TrialMode::Learn);
            assert!(!report.solved);
            let la = usm.leaf_of(&[A]).unwrap();
            assert_eq!(usm.instances(la, InternalAction(0)), instances);
            let q = usm.values(la).unwrap()[0];
            let want = match truncation {
                Truncation::Bootstrap => 0.9 * 2.0,
                Truncation::Zero => 0.0,
                Truncation::Skip => 2.0,
            };
            assert!(close(q, want), "{truncation:?}: {q}");
            assert_eq!(
                usm.leaf_of(&[B]).is_some(),
                truncation == Truncation::Bootstrap
            );
            usm.check_invariants();
        }
    }

    /// Trials start at A or B (alternately), any of two actions leads to C, and at C either action
    /// ends the trial. With `matters`, action 0 pays 1 after A and 0 after B, action 1 the
    /// reverse: the previous observation decides the reward, which C alone does not show. Without,
    /// action 0 pays 1 and action 1 pays 0.5 whatever came before.
    struct Remembered {
        matters: bool,
        start: u32,
        at: u32,
    }

    impl Remembered {
        fn new(matters: bool) -> Self {
            Self {
                matters,
                start: A,
                at: A,
            }
        }

        fn reset(&mut self, trial: u32) {
            self.start = if trial.is_multiple_of(2) { A } else { B };
            self.at = self.start;
        }
    }

    impl Environment for Remembered {
        type Snapshot = u32;
        fn n_overt(&self) -> usize {
            2
        }
        fn n_perceptual(&self) -> usize {
            0
        }
        fn observe(&self) -> InternalState {
            InternalState(self.at)
        }
        fn act<R: Rng + ?Sized>(&mut self, action: InternalAction, _: &mut R) -> Feedback {
            if self.at != C {
                self.at = C;
                return Feedback {
                    reward: 0.0,
                    goal: false,
                };
            }
            self.at = AFTER_GOAL.0;
            let reward = match (self.matters, action.0, self.start) {
                (true, 0, A) | (true, 1, B) => 1.0,
                (true, _, _) => 0.0,
                (false, 0, _) => 1.0,
                (false, _, _) => 0.5,
            };
            Feedback { reward, goal: true }
        }
        fn snapshot(&self) -> u32 {
            self.at
        }
        fn restore(&mut self, s: &u32) {
            self.at = *s;
        }
    }

    fn learn_remembered(matters: bool, max_instances: u32) -> UtileSuffixMemory {
        let p = UsmParams {
            p: 0.0,
            min_instances: 5,
            split_every: 1,
            max_instances,
            ..UsmParams::default()
        };
        let mut usm = UtileSuffixMemory::new(p, 2, 0).unwrap();
        let mut env = Remembered::new(matters);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
        let mut report = TrialReport::default();
        for trial in 0..300 {
            env.reset(trial);
            ten_step_trial(&mut usm, &mut env, &mut rng, &mut report, TrialMode::Learn);
            assert!(report.solved);
        }
        usm
    }

    /// Where the previous observation decides the reward, C splits on the action before it and
    /// then on the observation before that (the fringe's second level: the first, the action
    /// alone, says nothing, the actions being uniform). Each new leaf stands for its suffix and
    /// has learned its own rewards.
    #[test]
    fn a_split_happens_where_a_distinction_of_history_matters() {
        let usm = learn_remembered(true, 100_000);
        usm.check_invariants();
        assert!(usm.splits() >= 2, "{} splits", usm.splits());
        for a in [0, 1] {
            let after_a = usm.leaf_of(&[C, a, A]).unwrap();
            let after_b = usm.leaf_of(&[C, a, B]).unwrap();
            assert_ne!(
                after_a, after_b,
                "C after A and after B, action {a} between"
            );
            assert_eq!(usm.suffix(after_a), [C, a, A]);
            assert_eq!(usm.suffix(after_b), [C, a, B]);
            assert_eq!(usm.values(after_a).unwrap(), [1.0, 0.0]);
            assert_eq!(usm.values(after_b).unwrap(), [0.0, 1.0]);
        }
        // A and B themselves are never split: their instances all lead to the same value.
        assert_eq!(usm.suffix(usm.leaf_of(&[A, 0, C]).unwrap()), [A]);
        assert_eq!(usm.n_leaves(), 2 + 4, "A, B and C split four ways");
    }

    /// Where history does not matter, nothing splits: C's instance values of each action are all
    /// equal.
    #[test]
    fn no_split_happens_where_history_does_not_matter() {
        let usm = learn_remembered(false, 100_000);
        usm.check_invariants();
        assert_eq!(usm.splits(), 0);
        assert_eq!(usm.n_leaves(), 3);
        let c = usm.leaf_of(&[C, 0, A]).unwrap();
        assert_eq!(usm.suffix(c), [C]);
        assert_eq!(usm.values(c).unwrap(), [1.0, 0.5]);
    }

    /// With a cap of 200 instances (100 trials) the oldest trials are forgotten whole, the
    /// statistics stay those of the stored instances, and the split is still found.
    #[test]
    fn the_instance_cap_forgets_the_oldest_trials_and_keeps_the_books_right() {
        let usm = learn_remembered(true, 200);
        usm.check_invariants();
        assert!(usm.n_instances() <= 200);
        assert_eq!(usm.n_stored_trials(), 100);
        for a in [0, 1] {
            assert_ne!(usm.leaf_of(&[C, a, A]), usm.leaf_of(&[C, a, B]));
        }
    }

    /// The same seed gives the same learner, draw for draw.
    #[test]
    fn runs_are_deterministic() {
        let (one, two) = (learn_remembered(true, 60), learn_remembered(true, 60));
        assert_eq!(one.splits(), two.splits());
        assert_eq!(one.n_leaves(), two.n_leaves());
        for id in 0..one.tree.nodes.len() as NodeId {
            assert_eq!(one.values(id), two.values(id));
            assert_eq!(one.suffix(id), two.suffix(id));
        }
    }

    /// Known answers of the test itself: disjoint samples are 1 apart; equal ones 0; and a
    /// statistic at the 5 % critical value 1.358/√nₑ (for large samples) has p ≈ 0.05.
    #[test]
    fn the_kolmogorov_smirnov_statistic_and_p_value() {
        // (all samples, the group g, the statistic): disjoint samples are 1 apart, equal ones 0;
        // g = {1, 3} against the rest {2, 4}: at x = 1 the CDFs are ½ and 0; g = {2, 3} against
        // {1, 4}: just below 2 they are 0 and ½.
        let cases: [(&[f64], &[f64], f64); 5] = [
            (&[1.0, 2.0, 3.0, 4.0], &[1.0, 2.0], 1.0),
            (&[1.0, 2.0, 3.0, 4.0], &[3.0, 4.0], 1.0),
            (&[1.0, 1.0, 2.0, 2.0], &[1.0, 2.0], 0.0),
            (&[1.0, 2.0, 3.0, 4.0], &[1.0, 3.0], 0.5),
            (&[1.0, 2.0, 3.0, 4.0], &[2.0, 3.0], 0.5),
        ];
        for (all, group, statistic) in cases {
            assert_eq!(
                ks_statistic_against_rest(all, group),
                statistic,
                "{group:?} of {all:?}"
            );
        }
        let n = 10_000;
        let ne = (n * n) as f64 / (2 * n) as f64;
        let d = 1.358 / (ne.sqrt() + 0.12 + 0.11 / ne.sqrt());
        assert!((ks_p_value(d, n, n) - 0.05).abs() < 1e-3);
        assert_eq!(ks_p_value(0.0, 30, 30), 1.0);
        assert!(ks_p_value(1.0, 30, 30) < 1e-10);
    }
}
