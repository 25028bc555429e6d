//! The overt/perceptual architecture of Figure 7, shared by the lion, variance subtraction and the
//! overt Sarsa(λ): the overt cycle ([`run_overt_cycle`]), the perceptual cycle
//! ([`perceptual_cycle`]), the policy decision over `S_t × A_O` (Equation 17) and the lion for a
//! given overt action (Equation 18), with the overt decision and its execution
//! ([`overt_decision`], [`execute_decision`]). What differs between the learners (how a decision is
//! scored, `V_I`) is the [`OvertArchitecture`] trait; Update-Overt-Q-Estimates, which the lion and
//! variance subtraction have and the overt Sarsa(λ) replaces by its traced update
//! (`sarsa_overt.rs`), is the [`OvertCycle`] trait over it.

use crate::params::{RestoreView, TieBreak, Truncation};
use crate::report::{TraceEvent, TrialLimits, TrialReport};
use crate::table::{argmax_row, drawn_once, max_of_iter, Argmax, Located, QTable, TiedMax};
use crate::TrialMode;
use deictic_mdp::TrialEnd;
use deictic_perception::{Environment, Feedback, InternalAction, InternalState};
use rand::Rng;

/// A view collected by the perceptual cycle, with the configuration that produced it.
pub(crate) struct View<S> {
    pub state: InternalState,
    /// Its row in the cycle's table when collected (`None`: it had none then), so that the
    /// overt decision and its update need not look it up again.
    pub row: Option<u32>,
    pub snapshot: Option<S>,
}

impl<S> View<S> {
    /// A view without a snapshot or a known row (the tests' views).
    #[cfg(test)]
    pub(crate) fn of(state: InternalState) -> Self {
        Self {
            state,
            row: None,
            snapshot: None,
        }
    }

    /// The view of the located state `at`, with the row it was located with and `snapshot`: how
    /// a perceptual cycle adds a view to `S_t` (steps 1 and iv of Figure 7's Perceptual Cycle).
    #[inline(always)]
    pub(crate) fn seen(at: Located, snapshot: Option<S>) -> Self {
        Self {
            state: at.state,
            row: at.row_index(),
            snapshot,
        }
    }

    /// The view's state with the row it was collected with ([`QTable::row_at`] reads it).
    #[inline(always)]
    pub(crate) fn at(&self) -> Located {
        Located::with_row(self.state, self.row)
    }
}

/// The fixed settings of a perceptual cycle.
#[derive(Clone, Copy)]
pub(crate) struct CycleSettings {
    pub n_overt: usize,
    pub n_perceptual_actions: usize,
    /// Perceptual actions per cycle (the paper's n).
    pub length: u32,
    pub p_prime: f64,
    pub alpha: f64,
    pub ties: TieBreak,
    pub keep_snapshots: bool,
    /// Whether the perceptual actions' values are updated (false in a greedy evaluation trial,
    /// which also leaves the table without new rows).
    pub learn: bool,
}

/// The Perceptual Cycle of Figure 7: from the current view, `length` perceptual actions, each
/// chosen greedily on `table` with probability p' (else at random) and updated toward
/// `value(table, s')` = `V_I(s')`. Fills `views` with the distinct views `S_t`, first the one seen
/// on entry.
#[inline(always)]
pub(crate) fn perceptual_cycle<E, R, V>(
    table: &mut QTable,
    value: V,
    settings: CycleSettings,
    env: &mut E,
    rng: &mut R,
    report: &mut TrialReport,
    views: &mut Vec<View<E::Snapshot>>,
) where
    E: Environment,
    R: Rng + ?Sized,
    V: Fn(&QTable, Located) -> f64,
{
    let keep = settings.keep_snapshots;
    // 1) Initialize S_t ← {s_c}, where s_c is the current internal state.
    let Some(mut s_c) = start_views(table, settings, env, views) else {
        return;
    };
    // 2) Do n times:
    for _ in 0..settings.length {
        // i)–iii) The next perceptual action, executed and updated.
        let s_next = perceptual_action(table, &value, settings, env, rng, report, &mut s_c);
        // iv) S_t ← S_t ∪ {s'}; v) s_c ← s'.
        collect_view(views, &mut s_c, s_next, || keep.then(|| env.snapshot()));
    }
}

/// `V_I` read from the table itself: `max_{a ∈ range} Q(s, a)` of a located view, the value the
/// lion and the overt Sarsa(λ) give their perceptual cycles (with `range` the overt actions, or
/// all of them).
#[inline(always)]
pub(crate) fn max_value(range: std::ops::Range<usize>) -> impl Fn(&QTable, Located) -> f64 {
    move |table: &QTable, s| table.located_max(s, range.clone())
}

/// Steps iv) and v) of a Perceptual Cycle: `S_t ← S_t ∪ {s'}` (with the snapshot `snapshot`
/// gives, taken only if `s'` is new), then `s_c ← s'`. Returns whether `s'` was new to `S_t`.
#[inline(always)]
pub(crate) fn collect_view<S>(
    views: &mut Vec<View<S>>,
    s_c: &mut Located,
    s_next: Located,
    snapshot: impl FnOnce() -> Option<S>,
) -> bool {
    let new = !views.iter().any(|v| v.state == s_next.state);
    if new {
        views.push(View::seen(s_next, snapshot()));
    }
    *s_c = s_c.moved_to(s_next);
    new
}

/// Step 1) of a Perceptual Cycle: `S_t ← {s_c}`, with `s_c` the current internal state, located.
/// Returns `s_c`, or `None` if the system has no perceptual action (the cycle is then over).
#[inline(always)]
fn start_views<E: Environment>(
    table: &mut QTable,
    settings: CycleSettings,
    env: &E,
    views: &mut Vec<View<E::Snapshot>>,
) -> Option<Located> {
    let s_c = table.locate_numbered(env.observe_numbered());
    views.clear();
    views.push(View::seen(
        s_c,
        settings.keep_snapshots.then(|| env.snapshot()),
    ));
    (settings.n_perceptual_actions > 0).then_some(s_c)
}

/// Steps i)–iii) of a Perceptual Cycle: i) select the next perceptual action, with probability p'
/// the greedy one of `s_c`, otherwise one at random; ii) execute pact to obtain a new internal
/// state s'; iii) `Q_I(s_c, pact) ← Q_I(s_c, pact) + α(V_I(s') − Q_I(s_c, pact))`
/// ([`perceptual_step`]). Returns `s'`, located. Used by the fixed and variable-length cycles.
#[inline(always)]
fn perceptual_action<E, R, V>(
    table: &mut QTable,
    value: &V,
    settings: CycleSettings,
    env: &mut E,
    rng: &mut R,
    report: &mut TrialReport,
    s_c: &mut Located,
) -> Located
where
    E: Environment,
    R: Rng + ?Sized,
    V: Fn(&QTable, Located) -> f64,
{
    let pact = choose_perceptual(table, *s_c, settings, rng);
    perceptual_step(table, value, settings, env, rng, report, s_c, pact)
}

/// Step i) of a Perceptual Cycle: with probability p' the greedy perceptual action of `s_c`,
/// otherwise one drawn uniformly.
#[inline(always)]
fn choose_perceptual<R: Rng + ?Sized>(
    table: &QTable,
    s_c: Located,
    settings: CycleSettings,
    rng: &mut R,
) -> InternalAction {
    let a_p = settings.n_overt..settings.n_overt + settings.n_perceptual_actions;
    if rng.random::<f64>() < settings.p_prime {
        argmax_row(table.located_row(s_c), a_p, settings.ties, rng)
    } else {
        InternalAction(rng.random_range(a_p) as u8)
    }
}

/// One perceptual action `pact` from the located view `s_c`, as in steps ii)–iii) of Figure 7's
/// Perceptual Cycle: execute it, count it, update `Q(s_c, pact)` at `settings.alpha` toward
/// `value(table, s')` when `settings.learn`, and trace it. Returns `s'`, located (the caller moves
/// `s_c` with [`Located::moved_to`]). Used by every cycle: the fixed and variable-length ones
/// (through [`perceptual_action`]) and the single cycle.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn perceptual_step<E, R, V>(
    table: &mut QTable,
    value: &V,
    settings: CycleSettings,
    env: &mut E,
    rng: &mut R,
    report: &mut TrialReport,
    s_c: &mut Located,
    pact: InternalAction,
) -> Located
where
    E: Environment,
    R: Rng + ?Sized,
    V: Fn(&QTable, Located) -> f64,
{
    env.act(pact, rng);
    report.perceptual_actions += 1;
    let s_next = table.locate_numbered(env.observe_numbered());
    if settings.learn {
        let target = value(table, s_next);
        table.update_located(s_c, pact, settings.alpha, target);
    }
    if report.record_trace {
        report.trace.push(TraceEvent::Perceptual {
            from: s_c.state,
            action: pact,
            to: s_next.state,
        });
    }
    s_next
}

/// The bounds of a variable-length perceptual cycle ([`variable_perceptual_cycle`]); the nominal
/// length n is [`CycleSettings::length`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct VariableLength {
    /// Fewest perceptual actions.
    pub min: u32,
    /// Most perceptual actions.
    pub cap: u32,
}

/// Whether the views agree: some overt action is a best overt action (maximal `Q(s, a)` over
/// `A_O`, ties included) of every view of `views`. A view without a row has all its overt
/// actions tied at the initial value, so it agrees with any.
pub(crate) fn views_agree<S>(table: &QTable, views: &[View<S>], n_overt: usize) -> bool {
    let best = |row: &[f64], a: usize| {
        let q = row[a];
        row[..n_overt].iter().all(|&b| b <= q)
    };
    (0..n_overt).any(|a| {
        views
            .iter()
            .all(|v| table.row_at(v.at()).is_none_or(|row| best(row, a)))
    })
}

/// The variable-length Perceptual Cycle (§4.3 and note 11; docs/model.md section 9.17). Each
/// perceptual action is chosen, executed and updated as in [`perceptual_cycle`], and `S_t`
/// collected likewise. Before each action, once at least `bounds.min` have been taken, the cycle
/// stops if a view of `S_t` is `trusted`, or if at least `settings.length` (the nominal n) have
/// been taken and the views agree ([`views_agree`]), or if `bounds.cap` have been taken. Trust and
/// agreement read overt values only, which perceptual updates do not change, so each view's trust
/// is read once, when it joins `S_t`.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
pub(crate) fn variable_perceptual_cycle<E, R, V, T>(
    table: &mut QTable,
    value: V,
    trusted: T,
    bounds: VariableLength,
    settings: CycleSettings,
    env: &mut E,
    rng: &mut R,
    report: &mut TrialReport,
    views: &mut Vec<View<E::Snapshot>>,
) where
    E: Environment,
    R: Rng + ?Sized,
    V: Fn(&QTable, Located) -> f64,
    T: Fn(&QTable, InternalState) -> bool,
{
    let keep = settings.keep_snapshots;
    let Some(mut s_c) = start_views(table, settings, env, views) else {
        return;
    };
    let mut found = trusted(table, s_c.state);
    let mut taken = 0u32;
    loop {
        if taken >= bounds.min
            && (found
                || taken >= bounds.cap
                || (taken >= settings.length && views_agree(table, views, settings.n_overt)))
        {
            return;
        }
        let s_next = perceptual_action(table, &value, settings, env, rng, report, &mut s_c);
        taken += 1;
        let state = s_next.state;
        if collect_view(views, &mut s_c, s_next, || keep.then(|| env.snapshot())) {
            found = found || trusted(table, state);
        }
    }
}

/// The scores of one view's overt actions, as [`OvertArchitecture::scores`] gives them: a row of
/// the learner's own (its first `n_overt` values) or, for a view without one, the same value for
/// every action.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Scores<'a> {
    /// The view's row; the overt actions' scores are its first `n_overt` values.
    Row(&'a [f64]),
    /// A view without a row: every overt action scores this.
    Uniform(f64),
}

impl Scores<'_> {
    /// A located row of `table`, or `initial` for every action if the view has none.
    #[inline(always)]
    pub(crate) fn or_uniform(row: Option<&[f64]>, initial: f64) -> Scores<'_> {
        row.map_or(Scores::Uniform(initial), Scores::Row)
    }
}

/// The policy decision (Equation 17): the maximum over `S_t × A_O`, where `scores(s)` gives the
/// scores of view `s`'s overt actions (one table lookup per view, read in place).
/// Returns (view index, action).
pub(crate) fn policy_decision<'a, S, R, Q>(
    views: &[View<S>],
    n_overt: usize,
    ties: TieBreak,
    mut scores: Q,
    rng: &mut R,
) -> (usize, InternalAction)
where
    R: Rng + ?Sized,
    Q: FnMut(Located) -> Scores<'a>,
{
    if ties == TieBreak::RandomOnce {
        return policy_decision_drawn_once(views, n_overt, scores, rng);
    }
    let mut best = Argmax::below_all((0usize, InternalAction(0)));
    for (i, v) in views.iter().enumerate() {
        match scores(v.at()) {
            Scores::Row(row) => {
                for (a, &q) in row[..n_overt].iter().enumerate() {
                    best.offer((i, InternalAction(a as u8)), q, ties, rng);
                }
            }
            Scores::Uniform(q) => {
                for a in 0..n_overt {
                    best.offer((i, InternalAction(a as u8)), q, ties, rng);
                }
            }
        }
    }
    best.best
}

/// [`policy_decision`] under [`TieBreak::RandomOnce`]: the maximum and the number of (view,
/// action) pairs at it in one pass, then, if several, one draw and a second pass to the drawn one.
fn policy_decision_drawn_once<'a, S, R, Q>(
    views: &[View<S>],
    n_overt: usize,
    mut scores: Q,
    rng: &mut R,
) -> (usize, InternalAction)
where
    R: Rng + ?Sized,
    Q: FnMut(Located) -> Scores<'a>,
{
    let mut best = TiedMax::below_all((0usize, InternalAction(0)));
    for (i, v) in views.iter().enumerate() {
        match scores(v.at()) {
            Scores::Row(row) => {
                for (a, &q) in row[..n_overt].iter().enumerate() {
                    best.offer((i, InternalAction(a as u8)), q);
                }
            }
            Scores::Uniform(q) => best.offer_many((i, InternalAction(0)), q, n_overt),
        }
    }
    let Some(mut k) = best.draw(rng) else {
        return best.first;
    };
    for (i, v) in views.iter().enumerate() {
        match scores(v.at()) {
            Scores::Row(row) => {
                for (a, &q) in row[..n_overt].iter().enumerate() {
                    if q == best.value {
                        if k == 0 {
                            return (i, InternalAction(a as u8));
                        }
                        k -= 1;
                    }
                }
            }
            Scores::Uniform(q) if q == best.value => {
                if k < n_overt {
                    return (i, InternalAction(k as u8));
                }
                k -= n_overt;
            }
            Scores::Uniform(_) => {}
        }
    }
    unreachable!("the draw is below the number of maxima");
}

/// The view with the largest `score(s, action)` (Equation 18's lion for `action`).
pub(crate) fn best_view<S, R, Q>(
    views: &[View<S>],
    action: InternalAction,
    ties: TieBreak,
    score: Q,
    rng: &mut R,
) -> usize
where
    R: Rng + ?Sized,
    Q: Fn(Located, InternalAction) -> f64,
{
    if ties == TieBreak::RandomOnce {
        let scan = || views.iter().map(|v| score(v.at(), action)).enumerate();
        return drawn_once(0, scan, rng);
    }
    let mut best = Argmax::below_all(0);
    for (i, v) in views.iter().enumerate() {
        best.offer(i, score(v.at(), action), ties, rng);
    }
    best.best
}

/// The largest `value` over the views: `V_E(x_t) = max_{s ∈ S_t} V_I(s)`.
pub(crate) fn world_value<S, V: Fn(Located) -> f64>(views: &[View<S>], value: V) -> f64 {
    max_of_iter(views.iter().map(|v| value(v.at())))
}

/// The fixed settings of an overt cycle, with those of its perceptual cycles.
#[derive(Clone, Copy)]
pub(crate) struct OvertSettings {
    pub n_overt: usize,
    pub gamma: f64,
    pub p: f64,
    pub ties: TieBreak,
    pub truncation: Truncation,
    pub restore_view: RestoreView,
    pub cycle: CycleSettings,
}

impl OvertSettings {
    /// The settings of a trial in `mode`, the one place greedy mode is set: a greedy evaluation
    /// trial (our option beside the paper's exploration rule) follows both policies (p = p' = 1)
    /// and learns nothing.
    pub(crate) fn in_mode(mut self, mode: TrialMode) -> Self {
        if mode == TrialMode::Greedy {
            self.p = 1.0;
            self.cycle.p_prime = 1.0;
            self.cycle.learn = false;
        }
        self
    }
}

/// What the overt/perceptual architecture of Figure 7 needs from a learner to collect `S_t` and
/// make an overt decision: its settings, its perceptual cycle, and how it scores decisions and
/// views. Shared by [`run_overt_cycle`] (through [`OvertCycle`]) and the overt Sarsa(λ)
/// (`sarsa_overt.rs`), which updates its decisions by its own rule.
pub(crate) trait OvertArchitecture {
    /// The cycle's settings for a learning trial.
    fn overt_settings(&self) -> OvertSettings;
    /// What the perceptual cycle works on: the table whose perceptual actions it updates, and
    /// `V_I` of a located view, read from that table or beside it.
    fn cycle_parts(&mut self) -> (&mut QTable, impl Fn(&QTable, Located) -> f64);
    /// The perceptual cycle with `settings`: fills `views` with `S_t`. By default Figure 7's
    /// fixed-length cycle ([`perceptual_cycle`]) on [`OvertArchitecture::cycle_parts`].
    #[inline(always)]
    fn perceive<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        rng: &mut R,
        report: &mut TrialReport,
        views: &mut Vec<View<E::Snapshot>>,
        settings: CycleSettings,
    ) {
        let (table, value) = self.cycle_parts();
        perceptual_cycle(table, value, settings, env, rng, report, views);
    }
    /// The scores of a view's overt actions, read in place.
    fn scores(&self, at: Located) -> Scores<'_>;
    /// The score of one decision.
    fn score(&self, at: Located, action: InternalAction) -> f64;
    /// `V_I(s)`.
    fn value(&self, at: Located) -> f64;
}

/// What the overt cycle of Figure 7 ([`run_overt_cycle`]) needs beyond the architecture: its
/// Update-Overt-Q-Estimates toward a 1-step target.
pub(crate) trait OvertCycle: OvertArchitecture {
    /// Updates the decision `(chosen, action)` taken among `views` toward `target`.
    fn update<S>(
        &mut self,
        step: u32,
        chosen: Located,
        action: InternalAction,
        views: &[View<S>],
        target: f64,
        report: &mut TrialReport,
    );
}

/// An overt decision of the Overt Cycle (Figure 7, steps 4 and 5), as indices into `S_t`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct OvertDecision {
    /// The policy decision `(s_π, a_π)` (Equation 17): its view's index and its action.
    pub policy: (usize, InternalAction),
    /// Whether the action was drawn at random instead of following the policy.
    pub random: bool,
    /// The index of the view the decision is taken in: the policy decision's, or after a random
    /// action the view with the largest score for it (Equation 18's lion).
    pub view: usize,
    /// The overt action executed.
    pub action: InternalAction,
}

/// Steps 4) and 5) of the Overt Cycle: with probability `settings.p` the policy decision over
/// `S_t × A_O` (Equation 17), otherwise a random overt action; and the view of the decision, the
/// policy decision's or after a random action the best view for it (Equation 18).
#[inline(always)]
pub(crate) fn overt_decision<L, S, R>(
    learner: &L,
    views: &[View<S>],
    settings: &OvertSettings,
    rng: &mut R,
) -> OvertDecision
where
    L: OvertArchitecture + ?Sized,
    R: Rng + ?Sized,
{
    // 4) Choose the next overt action: with probability p the policy decision (Equation 17),
    // otherwise one at random.
    let (policy_view, policy_action) = policy_decision(
        views,
        settings.n_overt,
        settings.ties,
        |s| learner.scores(s),
        rng,
    );
    let random = rng.random::<f64>() >= settings.p;
    let action = if random {
        InternalAction(rng.random_range(0..settings.n_overt) as u8)
    } else {
        policy_action
    };
    // 5) Select the lion: the policy decision, or after a random action the view with the
    // largest Q for it (Equation 18).
    let view = if random {
        best_view(
            views,
            action,
            settings.ties,
            |s, a| learner.score(s, a),
            rng,
        )
    } else {
        policy_view
    };
    OvertDecision {
        policy: (policy_view, policy_action),
        random,
        view,
        action,
    }
}

/// Records an overt decision among `views` in the report's trace (if it records one).
#[inline(always)]
pub(crate) fn trace_decision<L, S>(
    learner: &L,
    views: &[View<S>],
    decision: &OvertDecision,
    report: &mut TrialReport,
) where
    L: OvertArchitecture + ?Sized,
{
    if report.record_trace {
        let chosen = views[decision.view].at();
        report.trace.push(TraceEvent::Overt {
            views: views.iter().map(|v| v.state).collect(),
            view_values: views.iter().map(|v| learner.value(v.at())).collect(),
            value_estimate: world_value(views, |s| learner.value(s)),
            policy: (views[decision.policy.0].state, decision.policy.1),
            random: decision.random,
            lion: (chosen.state, decision.action),
            lion_value: learner.score(chosen, decision.action),
        });
    }
}

/// Step 6) of the Overt Cycle: executes the decision's action, from the configuration its view
/// was seen in when `settings.restore_view` says so, and counts one overt step.
#[inline(always)]
pub(crate) fn execute_decision<E, R>(
    env: &mut E,
    views: &[View<E::Snapshot>],
    decision: &OvertDecision,
    settings: &OvertSettings,
    rng: &mut R,
    report: &mut TrialReport,
) -> Feedback
where
    E: Environment,
    R: Rng + ?Sized,
{
    if settings.restore_view == RestoreView::LionsView {
        if let Some(s) = &views[decision.view].snapshot {
            env.restore(s);
        }
    }
    let feedback = env.act(decision.action, rng);
    report.steps += 1;
    feedback
}

/// What the 1-step target of an update needs after an action (Figure 2 step 4; Figure 7,
/// Update-Overt-Q-Estimates step 1), shared by plain Q and the overt cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Target {
    /// No update: a greedy trial, or a truncation under [`Truncation::Skip`].
    None,
    /// `r` alone: at a goal (a terminal state has value 0), or a truncation under
    /// [`Truncation::Zero`].
    Reward,
    /// `r + γ·V(x')`: a step the trial goes on from, or a truncation under
    /// [`Truncation::Bootstrap`].
    Bootstrap,
}

impl Target {
    /// The target after an action that ended the trial as `end` (`None`: it goes on), in a trial
    /// in `mode`.
    #[inline]
    pub(crate) fn after(end: Option<TrialEnd>, truncation: Truncation, mode: TrialMode) -> Self {
        match (mode, end) {
            (TrialMode::Greedy, _) => Target::None,
            (_, None) => Target::Bootstrap,
            (_, Some(TrialEnd::Terminated)) => Target::Reward,
            (_, Some(TrialEnd::Truncated)) => match truncation {
                Truncation::Bootstrap => Target::Bootstrap,
                Truncation::Zero => Target::Reward,
                Truncation::Skip => Target::None,
            },
        }
    }

    /// Whether the internal state after the action is still needed (its perceptual cycle, its
    /// next decision): the trial goes on (`end` is `None`), or it was truncated and this target
    /// bootstraps from that state.
    #[inline]
    pub(crate) fn needs_next(self, end: Option<TrialEnd>) -> bool {
        end.is_none() || self == Target::Bootstrap
    }

    /// The target for `reward` and discount `gamma`; `next_value` gives `V(x')` and is called only
    /// for [`Target::Bootstrap`].
    #[inline]
    pub(crate) fn value(
        self,
        reward: f64,
        gamma: f64,
        next_value: impl FnOnce() -> f64,
    ) -> Option<f64> {
        match self {
            Target::None => None,
            Target::Reward => Some(reward),
            Target::Bootstrap => Some(reward + gamma * next_value()),
        }
    }
}

/// One trial of the Overt Cycle of Figure 7, in `mode`. Until the goal or a time limit: choose the
/// policy decision over `S_t × A_O` (with probability p, else a random overt action), select the
/// lion (Equation 18), execute, perceive again, and update the lion toward `r + γ·V_E(x_{t+1})`
/// (`r` at a goal; at a truncation as `Truncation` says). The paper's loop starts each round
/// with the perceptual cycle and the update of the previous lion; here the trial's first
/// perceptual cycle comes before the loop and the others at the end of each round.
pub(crate) fn run_overt_cycle<L, E, R>(
    learner: &mut L,
    env: &mut E,
    limits: TrialLimits,
    rng: &mut R,
    report: &mut TrialReport,
    mode: TrialMode,
) where
    L: OvertCycle,
    E: Environment,
    R: Rng + ?Sized,
{
    report.clear();
    let settings = learner.overt_settings().in_mode(mode);
    let mut views: Vec<View<E::Snapshot>> = Vec::with_capacity(8);
    let mut next_views: Vec<View<E::Snapshot>> = Vec::with_capacity(8);
    // 1) Execute the Perceptual Cycle and generate S_t.
    learner.perceive(env, rng, report, &mut views, settings.cycle);
    loop {
        let step = report.steps;
        // 4)–5) The overt action and the lion.
        let decision = overt_decision(learner, &views, &settings, rng);
        let (lion, oact) = (views[decision.view].at(), decision.action);
        trace_decision(learner, &views, &decision, report);
        // 6) Execute oact (from the lion's view, with `restore_view`) to obtain a new world state.
        let feedback = execute_decision(env, &views, &decision, &settings, rng, report);
        let end = limits.end(feedback.goal, report);
        let target = Target::after(end, settings.truncation, mode);
        // 1) The Perceptual Cycle on the new state gives S_{t+1}: when the trial goes on, and at a
        // truncation whose target bootstraps from it.
        if target.needs_next(end) {
            learner.perceive(env, rng, report, &mut next_views, settings.cycle);
        }
        // 2) V_E(x_{t+1}) = max_{s ∈ S_{t+1}} V_I(s), and 3) Update-Overt-Q-Estimates toward
        // r + γ·V_E (r at a goal).
        let v_e = || world_value(&next_views, |s| learner.value(s));
        if let Some(target) = target.value(feedback.reward, settings.gamma, v_e) {
            learner.update(step, lion, oact, &views, target, report);
        }
        if let Some(end) = end {
            report.solved = end == TrialEnd::Terminated;
            return;
        }
        std::mem::swap(&mut views, &mut next_views);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn views(states: &[u32]) -> Vec<View<()>> {
        states.iter().map(|&s| View::of(InternalState(s))).collect()
    }

    #[test]
    fn the_policy_decision_breaks_ties_uniformly_over_view_action_pairs() {
        // Views 1 and 2; scores: view 1 [5, 9, 9], view 2 [9, 0, 1]: three tied pairs.
        let v = views(&[1, 2]);
        let scores = |s: Located| {
            Scores::Row(if s.state.0 == 1 {
                &[5.0, 9.0, 9.0]
            } else {
                &[9.0, 0.0, 1.0]
            })
        };
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        for ties in [TieBreak::Random, TieBreak::RandomOnce] {
            let mut counts = std::collections::BTreeMap::new();
            for _ in 0..3000 {
                let d = policy_decision(&v, 3, ties, scores, &mut rng);
                *counts.entry((d.0, d.1 .0)).or_insert(0) += 1;
            }
            assert_eq!(
                counts.keys().copied().collect::<Vec<_>>(),
                vec![(0, 1), (0, 2), (1, 0)]
            );
            for (&k, &n) in &counts {
                assert!((850..1150).contains(&n), "{ties:?} {k:?}: {n} of 3000");
            }
        }
        // A view without a row scores every action alike: with the maximum there, its actions
        // tie with the other views' maximal pairs.
        let uniform = |s: Located| {
            if s.state.0 == 1 {
                Scores::Row(&[5.0, 9.0, 9.0])
            } else {
                Scores::Uniform(9.0)
            }
        };
        let mut counts = std::collections::BTreeMap::new();
        for _ in 0..5000 {
            let d = policy_decision(&v, 3, TieBreak::RandomOnce, uniform, &mut rng);
            *counts.entry((d.0, d.1 .0)).or_insert(0) += 1;
        }
        assert_eq!(
            counts.keys().copied().collect::<Vec<_>>(),
            vec![(0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]
        );
        for (&k, &n) in &counts {
            assert!((850..1150).contains(&n), "{k:?}: {n} of 5000");
        }
        let first = policy_decision(&v, 3, TieBreak::First, scores, &mut rng);
        assert_eq!((first.0, first.1 .0), (0, 1));
    }

    #[test]
    fn the_lion_for_an_action_is_the_best_view_with_uniform_ties() {
        let v = views(&[1, 2, 3]);
        // Q(s, a) = 4 for views 1 and 3, 2 for view 2.
        let score = |s: Located, _a: InternalAction| if s.state.0 == 2 { 2.0 } else { 4.0 };
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(12);
        for ties in [TieBreak::Random, TieBreak::RandomOnce] {
            let mut counts = [0; 3];
            for _ in 0..2000 {
                counts[best_view(&v, InternalAction(0), ties, score, &mut rng)] += 1;
            }
            assert_eq!(counts[1], 0);
            assert!(
                (850..1150).contains(&counts[0]) && (850..1150).contains(&counts[2]),
                "{ties:?}: {counts:?}"
            );
        }
        assert_eq!(
            best_view(&v, InternalAction(0), TieBreak::First, score, &mut rng),
            0
        );
    }

    #[test]
    fn the_target_is_the_reward_at_a_goal_and_bootstraps_on_a_step_that_goes_on() {
        use Truncation::*;
        let (terminated, truncated) = (Some(TrialEnd::Terminated), Some(TrialEnd::Truncated));
        let learn = |end, truncation| Target::after(end, truncation, TrialMode::Learn);
        for truncation in [Bootstrap, Skip, Zero] {
            assert_eq!(learn(None, truncation), Target::Bootstrap);
            assert_eq!(learn(terminated, truncation), Target::Reward);
            for end in [None, terminated, truncated] {
                let greedy = Target::after(end, truncation, TrialMode::Greedy);
                assert_eq!(greedy, Target::None, "a greedy trial updates nothing");
            }
        }
        assert_eq!(learn(truncated, Bootstrap), Target::Bootstrap);
        assert_eq!(learn(truncated, Zero), Target::Reward);
        assert_eq!(learn(truncated, Skip), Target::None);
        let never = || -> f64 { panic!("V(x') is read only to bootstrap") };
        assert_eq!(Target::Reward.value(5.0, 0.5, never), Some(5.0));
        assert_eq!(Target::None.value(5.0, 0.5, never), None);
        assert_eq!(Target::Bootstrap.value(5.0, 0.5, || 4.0), Some(7.0));
    }
}
