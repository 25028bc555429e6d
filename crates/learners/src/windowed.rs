//! Windowed Q-learning (Lin & Mitchell 1992, the oldest memory baseline against perceptual
//! aliasing), beyond the paper: plain 1-step Q ([`crate::QLearner`]) whose state is the window of
//! the last k internal states and the k − 1 internal actions between them,
//! `w_t = (x_{t−k+1}, a_{t−k+1}, …, x_{t−1}, a_{t−1}, x_t)`, in the same single cycle over all
//! internal actions (every overt or perceptual action is a step). At a trial's start the window
//! holds only the first internal state, the older slots padded with a value no state or action
//! takes: nothing of the previous trial is carried over. k = 1 is plain Q.
//!
//! A window is turned into a table key by interning: the first window seen gets id 0, the next new
//! one id 1, and so on (a hash map inside the learner), and [`QTable`] is keyed by that id. A
//! greedy evaluation trial interns nothing: a window never seen reads as the initial value.

use crate::flat::{run_flat_trial, FlatCycle, Outcome};
use crate::params::{ParamError, Truncation, WindowedQParams};
use crate::report::{explore_row, TrialLimits, TrialReport};
use crate::table::{QTable, StateHasher};
use crate::{Learner, TrialMode};
use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;
use std::collections::HashMap;
use std::hash::BuildHasherDefault;

/// What fills the slots of a window older than the trial's start (no internal state or action is
/// `u32::MAX`: actions are `u8`, and no sensory-motor system here has 2³² states).
pub const PAD: u32 = u32::MAX;

/// The key of a window never interned, in a greedy trial: above every interned id, so it has no
/// row and reads as the initial value.
const UNSEEN: InternalState = InternalState(u32::MAX);

/// The last k internal states and the k − 1 actions between them, oldest first:
/// `[x_{t−k+1}, a_{t−k+1}, …, a_{t−1}, x_t]`, 2k − 1 slots.
///
/// # Example
///
/// ```
/// use deictic_learners::windowed::{Window, PAD};
/// use deictic_perception::{InternalAction, InternalState};
///
/// let mut w = Window::new(2);
/// w.start(InternalState(7));
/// assert_eq!(w.key(), [PAD, PAD, 7]);
/// w.push(InternalAction(3), InternalState(8));
/// assert_eq!(w.key(), [7, 3, 8]);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Window {
    slots: Vec<u32>,
}

impl Window {
    /// A window of `k ≥ 1` internal states, empty (all padding).
    pub fn new(k: u32) -> Self {
        assert!(k >= 1, "a window holds at least the current state");
        Self {
            slots: vec![PAD; 2 * k as usize - 1],
        }
    }

    /// Starts a trial at `state`: every older slot is padding.
    pub fn start(&mut self, state: InternalState) {
        self.slots.fill(PAD);
        *self.slots.last_mut().expect("2k − 1 ≥ 1 slots") = state.0;
    }

    /// Shifts in the action taken and the internal state it led to; the oldest state and action
    /// fall out.
    pub fn push(&mut self, action: InternalAction, state: InternalState) {
        let n = self.slots.len();
        if n >= 3 {
            self.slots.copy_within(2.., 0);
            self.slots[n - 2] = action.0 as u32;
        }
        self.slots[n - 1] = state.0;
    }

    /// The window as a table key, oldest first.
    pub fn key(&self) -> &[u32] {
        &self.slots
    }

    /// The current (newest) internal state.
    pub fn current(&self) -> InternalState {
        InternalState(*self.slots.last().expect("2k − 1 ≥ 1 slots"))
    }
}

/// The windowed Q-learner.
///
/// # Example
///
/// On the aliased chain (Figure 5b), a window of 2 tells s2 and s5 apart by the state and action
/// before them; after 300 trials the greedy policy takes the 7-step path.
///
/// ```
/// use deictic_learners::{WindowedQ, WindowedQParams};
/// use deictic_learners::{Learner, TrialLimits, TrialMode, TrialReport};
/// use deictic_mdp::{Chain, ChainState};
/// use deictic_perception::{AliasedChain, Embodied, Environment};
/// use rand::SeedableRng;
///
/// let aliased = AliasedChain::merging(7, &[(2, 5)]);
/// let mut env = Embodied::new(Chain::paper(), aliased, ChainState(0));
/// let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
/// let limits = TrialLimits { n_quit: 100, max_actions: 100 };
/// let mut report = TrialReport::default();
/// let params = WindowedQParams { window: 2, ..WindowedQParams::default() };
/// let mut q = WindowedQ::new(params, env.n_overt(), env.n_perceptual()).unwrap();
/// for _ in 0..300 {
///     env.reset(&mut rng);
///     q.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
/// }
/// env.reset(&mut rng);
/// q.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Greedy);
/// assert!(report.solved);
/// assert_eq!(report.steps, 7);
/// ```
#[derive(Clone, Debug)]
pub struct WindowedQ {
    params: WindowedQParams,
    table: QTable,
    ids: HashMap<Box<[u32]>, u32, BuildHasherDefault<StateHasher>>,
    window: Window,
    n_overt: usize,
    n_actions: usize,
}

impl WindowedQ {
    /// A learner for `n_overt` overt and `n_perceptual` perceptual actions; parameters checked here.
    pub fn new(
        params: WindowedQParams,
        n_overt: usize,
        n_perceptual: usize,
    ) -> Result<Self, ParamError> {
        params.check()?;
        crate::params::check_actions(n_overt, n_perceptual)?;
        Ok(Self {
            params,
            table: QTable::new(n_overt + n_perceptual, params.initial_value),
            ids: HashMap::default(),
            window: Window::new(params.window),
            n_overt,
            n_actions: n_overt + n_perceptual,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &WindowedQParams {
        &self.params
    }

    /// The current window (after the last trial, its last window).
    pub fn window(&self) -> &Window {
        &self.window
    }

    /// Distinct windows interned so far (the table's states).
    pub fn n_windows(&self) -> usize {
        self.ids.len()
    }

    /// The table key of a window: its id if interned, `None` if never seen.
    pub fn id_of(&self, key: &[u32]) -> Option<InternalState> {
        self.ids.get(key).map(|&id| InternalState(id))
    }

    /// The current window's key: interned (a new id if new) when `learn`, else looked up.
    fn current_id(&mut self, learn: bool) -> InternalState {
        if let Some(id) = self.id_of(self.window.key()) {
            return id;
        }
        if !learn {
            return UNSEEN;
        }
        let id = u32::try_from(self.ids.len()).expect("fewer than 2^32 windows");
        assert!(id != UNSEEN.0, "fewer than 2^32 − 1 windows");
        self.ids.insert(self.window.key().into(), id);
        InternalState(id)
    }
}

impl FlatCycle for WindowedQ {
    /// The current window's id.
    type Cursor = InternalState;

    #[inline(always)]
    fn n_overt(&self) -> usize {
        self.n_overt
    }

    #[inline(always)]
    fn truncation(&self) -> Truncation {
        self.params.truncation
    }

    #[inline(always)]
    fn start<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &E,
        learn: bool,
        _rng: &mut R,
    ) -> InternalState {
        self.window.start(env.observe());
        self.current_id(learn)
    }

    /// Plain Q's decision over the window's row; the event names the current internal state.
    #[inline(always)]
    fn decide<R: Rng + ?Sized>(
        &mut self,
        &x: &InternalState,
        learn: bool,
        rng: &mut R,
    ) -> (InternalAction, InternalState) {
        let p = &self.params;
        let action = explore_row(&self.table, x, self.n_actions, p.ties, p.p, learn, rng);
        (action, self.window.current())
    }

    /// Shifts the action and the new internal state into the window, then plain Q's update.
    #[inline(always)]
    fn learn<E: Environment, R: Rng + ?Sized>(
        &mut self,
        x: &mut InternalState,
        env: &E,
        action: InternalAction,
        outcome: Outcome,
        _rng: &mut R,
    ) -> Option<f64> {
        self.window.push(action, env.observe());
        let next = self.current_id(outcome.learn);
        let table = &self.table;
        let n = self.n_actions;
        let next_value = || table.max_over(next, 0..n);
        let error = outcome
            .target
            .value(outcome.reward, self.params.gamma, next_value)
            .map(|target| self.table.q_update(*x, action, self.params.alpha, target));
        *x = next;
        error
    }
}

impl Learner for WindowedQ {
    /// One trial of plain Q over windows: the same draws in the same order as
    /// [`crate::QLearner`]'s trial. An update's event names the current internal state `x_t`
    /// (not the window's id), so that the runner's consistency labels still apply.
    fn run_trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: TrialLimits,
        rng: &mut R,
        report: &mut TrialReport,
        mode: TrialMode,
    ) {
        run_flat_trial(self, env, limits, rng, report, mode);
    }

    fn table(&self) -> Option<&QTable> {
        Some(&self.table)
    }

    /// The row of the window the history ends in (its last 2k − 1 elements, padded with [`PAD`]
    /// before the trial's start); a window never interned reads as the initial value.
    fn values_after(&self, history: &[u32]) -> Option<Vec<f64>> {
        if history.is_empty() {
            return None;
        }
        let n = 2 * self.params.window as usize - 1;
        let mut key = vec![PAD; n.saturating_sub(history.len())];
        key.extend_from_slice(&history[history.len().saturating_sub(n)..]);
        let id = self.id_of(&key).unwrap_or(UNSEEN);
        Some(
            (0..self.n_actions)
                .map(|a| self.table.get(id, InternalAction(a as u8)))
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{PlainQParams, TieBreak};
    use crate::test_env::{limits, Scripted, AFTER_GOAL};
    use crate::QLearner;
    use rand::SeedableRng;

    /// `values_after` reads the row of the window a history ends in: its last 2k − 1 elements,
    /// padded before the trial's start; a window never interned reads as the initial value.
    #[test]
    fn values_after_reads_the_window_the_history_ends_in() {
        let params = WindowedQParams {
            window: 2,
            initial_value: 0.5,
            ..WindowedQParams::default()
        };
        let mut q = WindowedQ::new(params, 2, 1).unwrap();
        q.window.start(InternalState(0));
        let first = q.current_id(true);
        q.window.push(InternalAction(1), InternalState(1));
        let second = q.current_id(true);
        q.table.row_mut(first)[0] = 3.0;
        q.table.row_mut(second)[1] = 7.0;
        assert_eq!(q.values_after(&[0]).unwrap(), [3.0, 0.5, 0.5]);
        assert_eq!(q.values_after(&[0, 1, 1]).unwrap(), [0.5, 7.0, 0.5]);
        // Older elements fall out of the window: the same window as [0, 1, 1].
        assert_eq!(q.values_after(&[4, 0, 0, 1, 1]).unwrap(), [0.5, 7.0, 0.5]);
        // Another action between the same states is another window, never seen.
        assert_eq!(q.values_after(&[0, 0, 1]).unwrap(), [0.5; 3]);
        assert_eq!(q.values_after(&[]), None);
    }

    #[test]
    fn a_window_shifts_by_one_state_and_action_and_restarts_empty() {
        let mut w = Window::new(3);
        assert_eq!(w.key(), [PAD; 5]);
        w.start(InternalState(1));
        assert_eq!(w.key(), [PAD, PAD, PAD, PAD, 1]);
        w.push(InternalAction(4), InternalState(2));
        assert_eq!(w.key(), [PAD, PAD, 1, 4, 2]);
        w.push(InternalAction(5), InternalState(3));
        assert_eq!(w.key(), [1, 4, 2, 5, 3]);
        w.push(InternalAction(6), InternalState(9));
        assert_eq!(
            w.key(),
            [2, 5, 3, 6, 9],
            "the oldest state and action fall out"
        );
        assert_eq!(w.current(), InternalState(9));
        // A new trial: nothing of the last one is left.
        w.start(InternalState(2));
        assert_eq!(w.key(), [PAD, PAD, PAD, PAD, 2]);
        let mut one = Window::new(1);
        one.start(InternalState(5));
        one.push(InternalAction(1), InternalState(6));
        assert_eq!(one.key(), [6], "k = 1 holds the current state alone");
    }

    /// Two trials A → B → goal (reward 10) with k = 2, one action, α = 0.5, γ = 0.9: the windows
    /// are (·, ·, A), (A, 0, B) and, after the goal, (B, 0, after-goal); the second trial starts
    /// again from (·, ·, A), not from (after-goal, 0, A). First trial: Q(A, B-window) moves by
    /// 0.5·(0 + 0.9·0 − 0) = 0, Q(B-window) = 5. Second: Q(start) = 0.5·(0.9·5) = 2.25,
    /// Q(B-window) = 5 + 0.5·(10 − 5) = 7.5.
    #[test]
    fn the_window_is_cleared_at_trial_start() {
        let (a, b) = (InternalState(10), InternalState(11));
        let params = WindowedQParams {
            alpha: 0.5,
            gamma: 0.9,
            p: 1.0,
            window: 2,
            ties: TieBreak::First,
            ..WindowedQParams::default()
        };
        let mut q = WindowedQ::new(params, 1, 0).unwrap();
        let limits = limits(10);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let mut report = TrialReport::default();
        let mut run = |q: &mut WindowedQ| {
            let mut env = Scripted::new(&[a, b], 10.0);
            q.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
        };
        run(&mut q);
        assert_eq!(q.window().key(), [b.0, 0, AFTER_GOAL.0]);
        run(&mut q);
        assert_eq!(q.n_windows(), 3, "start, (A, 0, B), (B, 0, after-goal)");
        let start = q.id_of(&[PAD, PAD, a.0]).unwrap();
        let at_b = q.id_of(&[a.0, 0, b.0]).unwrap();
        assert_eq!(q.id_of(&[AFTER_GOAL.0, 0, a.0]), None);
        let t = q.table().unwrap();
        assert!((t.get(start, InternalAction(0)) - 2.25).abs() < 1e-12);
        assert!((t.get(at_b, InternalAction(0)) - 7.5).abs() < 1e-12);
    }

    /// The key tells apart what plain Q merges: two scripts reach A by different states, and with
    /// k = 2 A gets two rows.
    #[test]
    fn a_window_of_two_separates_an_aliased_state_by_its_predecessor() {
        let (a, b, c) = (InternalState(1), InternalState(2), InternalState(3));
        let mut q = WindowedQ::new(WindowedQParams::default(), 1, 0).unwrap();
        let limits = limits(10);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let mut report = TrialReport::default();
        for script in [[b, a], [c, a]] {
            let mut env = Scripted::new(&script, 1.0);
            q.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
        }
        let via_b = q.id_of(&[b.0, 0, a.0]).unwrap();
        let via_c = q.id_of(&[c.0, 0, a.0]).unwrap();
        assert_ne!(via_b, via_c);
        let t = q.table().unwrap();
        assert_eq!(t.get(via_b, InternalAction(0)), 0.5, "0.5·(1 − 0)");
        assert_eq!(t.get(via_c, InternalAction(0)), 0.5);
        // The events name the internal state seen, not the window's id.
        assert_eq!(report.updates.last().unwrap().state, a);
    }

    /// k = 1 is plain Q: on the aliased chain with random ties and exploration, 300 trials give
    /// the same reports, the same generator state and, id by id, the same values.
    #[test]
    fn a_window_of_one_is_plain_q() {
        use deictic_mdp::{Chain, ChainState};
        use deictic_perception::{AliasedChain, Embodied};
        let plain = PlainQParams::default();
        let params = WindowedQParams {
            window: 1,
            ..WindowedQParams::default()
        };
        assert_eq!(params.plain(), plain);
        let mut w = WindowedQ::new(params, 2, 0).unwrap();
        let mut q = QLearner::new(plain, 2, 0).unwrap();
        let env = || {
            Embodied::new(
                Chain::paper(),
                AliasedChain::merging(7, &[(2, 5)]),
                ChainState(0),
            )
        };
        let (mut env_w, mut env_q) = (env(), env());
        let mut rng_w = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        let mut rng_q = rng_w.clone();
        let limits = limits(30);
        let (mut rw, mut rq) = (TrialReport::default(), TrialReport::default());
        for trial in 0..300 {
            env_w.reset(&mut rng_w);
            env_q.reset(&mut rng_q);
            let mode = if trial % 10 == 9 {
                TrialMode::Greedy
            } else {
                TrialMode::Learn
            };
            w.run_trial(&mut env_w, limits, &mut rng_w, &mut rw, mode);
            q.run_trial(&mut env_q, limits, &mut rng_q, &mut rq, mode);
            assert_eq!(
                (rw.steps, rw.solved, &rw.updates),
                (rq.steps, rq.solved, &rq.updates)
            );
        }
        assert_eq!(rng_w.random::<u64>(), rng_q.random::<u64>());
        for (state, row) in q.table().unwrap().entries() {
            let id = w.id_of(&[state.0]).unwrap();
            assert_eq!(w.table().unwrap().row(id).unwrap(), row);
        }
        assert_eq!(w.table().unwrap().n_states(), q.table().unwrap().n_states());
    }
}
