//! Pieces shared by the learners with the overt/perceptual architecture of Figure 7 (the lion and
//! variance subtraction): the perceptual cycle, the policy decision over `S_t × A_O`, and the best
//! view for a given overt action (the lion of Equation 18).

use crate::params::{TieBreak, Truncation};
use crate::report::{TraceEvent, TrialLimits, TrialReport};
use crate::table::{argmax_row, QTable};
use deictic_perception::{Environment, InternalAction, InternalState};
use rand::Rng;

/// A view collected by the perceptual cycle, with the configuration that produced it.
pub(crate) struct View<S> {
    pub state: InternalState,
    pub snapshot: Option<S>,
}

/// The fixed settings of a perceptual cycle.
#[derive(Clone, Copy)]
pub(crate) struct CycleSettings {
    pub n_overt: usize,
    pub n_perceptual_actions: usize,
    pub length: u32,
    pub p_prime: f64,
    pub alpha: f64,
    pub ties: TieBreak,
    pub keep_snapshots: bool,
    /// Whether the perceptual actions' values are updated (false in a greedy evaluation trial,
    /// which also leaves the table without new rows).
    pub learn: bool,
}

/// The perceptual cycle (Figure 7): `length` perceptual actions from the current view, each chosen
/// greedily on `table` with probability p' (else at random) and updated by
/// `Q(s_c, pa) += α(V_I(s') − Q(s_c, pa))`, where `value(table, s', row)` gives `V_I(s')` (`row` is
/// `s'`'s row of `table`, if it has one). Fills `views` with the distinct views `S_t`, first the
/// one seen on entry.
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
    V: Fn(&QTable, InternalState, Option<&[f64]>) -> f64,
{
    views.clear();
    let keep = settings.keep_snapshots;
    let mut current = env.observe();
    views.push(View {
        state: current,
        snapshot: keep.then(|| env.snapshot()),
    });
    if settings.n_perceptual_actions == 0 {
        return;
    }
    let range = settings.n_overt..settings.n_overt + settings.n_perceptual_actions;
    // The current view's row, looked up once per perceptual action (the value lookup of `next`
    // is reused as the next action's choice and update).
    let mut current_row = table.row_index(current);
    for _ in 0..settings.length {
        let action = if rng.random::<f64>() < settings.p_prime {
            argmax_row(
                current_row.map(|r| table.row_at(r)),
                range.clone(),
                settings.ties,
                rng,
            )
        } else {
            InternalAction(rng.random_range(range.clone()) as u8)
        };
        env.act(action, rng);
        report.perceptual_actions += 1;
        let next = env.observe();
        let next_row = table.row_index(next);
        if settings.learn {
            let target = value(table, next, next_row.map(|r| table.row_at(r)));
            let row = match current_row {
                Some(r) => r,
                None => table.row_index_mut(current),
            };
            let q = &mut table.row_at_mut(row)[action.index()];
            *q += settings.alpha * (target - *q);
            if next == current {
                current_row = Some(row);
            }
        }
        if report.record_trace {
            report.trace.push(TraceEvent::Perceptual {
                from: current,
                action,
                to: next,
            });
        }
        if !views.iter().any(|v| v.state == next) {
            views.push(View {
                state: next,
                snapshot: keep.then(|| env.snapshot()),
            });
        }
        if next != current {
            current_row = next_row;
        }
        current = next;
    }
}

/// Overt actions scored in a stack buffer by [`policy_decision`]; more go to the heap.
const SMALL_OVERT: usize = 16;

/// The policy decision (Equation 17): the maximum over `S_t × A_O`, where `scores(s, out)` writes
/// the scores of view `s`'s overt actions into `out` (one table lookup per view).
/// Returns (view index, action).
pub(crate) fn policy_decision<S, R, Q>(
    views: &[View<S>],
    n_overt: usize,
    ties: TieBreak,
    mut scores: Q,
    rng: &mut R,
) -> (usize, InternalAction)
where
    R: Rng + ?Sized,
    Q: FnMut(InternalState, &mut [f64]),
{
    let mut best = (0usize, InternalAction(0));
    let mut best_q = f64::NEG_INFINITY;
    let mut n_best = 0u32;
    // A stack buffer for the usual few overt actions (a 2 KiB one cost a memset per step).
    let mut small = [0.0f64; SMALL_OVERT];
    let mut large = Vec::new();
    let out = if n_overt <= SMALL_OVERT {
        &mut small[..n_overt]
    } else {
        large.resize(n_overt, 0.0);
        &mut large[..]
    };
    for (i, v) in views.iter().enumerate() {
        scores(v.state, out);
        for (a, &q) in out.iter().enumerate() {
            let action = InternalAction(a as u8);
            if q > best_q {
                best_q = q;
                best = (i, action);
                n_best = 1;
            } else if q == best_q && ties == TieBreak::Random {
                n_best += 1;
                if rng.random_range(0..n_best) == 0 {
                    best = (i, action);
                }
            }
        }
    }
    best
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
    Q: Fn(InternalState, InternalAction) -> f64,
{
    let mut best = 0;
    let mut best_q = f64::NEG_INFINITY;
    let mut n_best = 0u32;
    for (i, v) in views.iter().enumerate() {
        let q = score(v.state, action);
        if q > best_q {
            best_q = q;
            best = i;
            n_best = 1;
        } else if q == best_q && ties == TieBreak::Random {
            n_best += 1;
            if rng.random_range(0..n_best) == 0 {
                best = i;
            }
        }
    }
    best
}

/// The largest `value` over the views: `V_E(x_t) = max_{s ∈ S_t} V_I(s)`.
pub(crate) fn world_value<S, V: Fn(InternalState) -> f64>(views: &[View<S>], value: V) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for v in views {
        let q = value(v.state);
        if q > best {
            best = q;
        }
    }
    best
}

/// The fixed settings of an overt cycle.
#[derive(Clone, Copy)]
pub(crate) struct OvertSettings {
    pub n_overt: usize,
    pub gamma: f64,
    pub p: f64,
    pub ties: TieBreak,
    pub truncation: Truncation,
    pub restore_view: bool,
}

/// Whether a trial of the overt cycle learns (the paper's trials) or is a greedy evaluation trial
/// (our option beside the paper's exploration rule: p = p' = 1, no value changed).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum TrialMode {
    /// Explore with p and p', update every decision.
    Learn,
    /// Follow the policy, change nothing.
    Greedy,
}

/// What the overt cycle of Figure 7 needs from a learner: its perceptual cycle, how it scores
/// decisions, `V_I`, and its Update-Overt-Q-Estimates.
pub(crate) trait OvertCycle {
    /// The cycle's settings.
    fn overt_settings(&self) -> OvertSettings;
    /// The perceptual cycle: fills `views` with `S_t` (greedily and without updates in
    /// [`TrialMode::Greedy`]).
    fn perceive<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        rng: &mut R,
        report: &mut TrialReport,
        views: &mut Vec<View<E::Snapshot>>,
        mode: TrialMode,
    );
    /// The scores of a view's overt actions, written into `out`.
    fn scores(&self, state: InternalState, out: &mut [f64]);
    /// The score of one decision.
    fn score(&self, state: InternalState, action: InternalAction) -> f64;
    /// `V_I(s)`.
    fn value(&self, state: InternalState) -> f64;
    /// Updates the decision `(chosen, action)` taken among `views` toward `target`.
    fn update<S>(
        &mut self,
        step: u32,
        chosen: InternalState,
        action: InternalAction,
        views: &[View<S>],
        target: f64,
        report: &mut TrialReport,
    );
}

/// One trial of the overt cycle (Figure 7): perceive; then, until the goal or the step limit,
/// choose the policy decision over `S_t × A_O` (with probability p, else a random overt action),
/// select the lion (Equation 18), execute, perceive again, and update the lion toward
/// `r + γ·V_E(x_{t+1})` (`r` at a goal; at a truncation as `Truncation` says).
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
    let mut settings = learner.overt_settings();
    let learn = mode == TrialMode::Learn;
    if !learn {
        settings.p = 1.0;
    }
    let mut views: Vec<View<E::Snapshot>> = Vec::with_capacity(8);
    let mut next_views: Vec<View<E::Snapshot>> = Vec::with_capacity(8);
    learner.perceive(env, rng, report, &mut views, mode);
    loop {
        let step = report.steps;
        let (policy_view, policy_action) = policy_decision(
            &views,
            settings.n_overt,
            settings.ties,
            |s, out| learner.scores(s, out),
            rng,
        );
        let random = rng.random::<f64>() >= settings.p;
        let action = if random {
            InternalAction(rng.random_range(0..settings.n_overt) as u8)
        } else {
            policy_action
        };
        let lion_index = if random {
            best_view(
                &views,
                action,
                settings.ties,
                |s, a| learner.score(s, a),
                rng,
            )
        } else {
            policy_view
        };
        let lion = views[lion_index].state;
        if report.record_trace {
            report.trace.push(TraceEvent::Overt {
                views: views.iter().map(|v| v.state).collect(),
                view_values: views.iter().map(|v| learner.value(v.state)).collect(),
                value_estimate: world_value(&views, |s| learner.value(s)),
                policy: (views[policy_view].state, policy_action),
                random,
                lion: (lion, action),
                lion_value: learner.score(lion, action),
            });
        }
        if settings.restore_view {
            if let Some(s) = &views[lion_index].snapshot {
                env.restore(s);
            }
        }
        let feedback = env.act(action, rng);
        report.steps += 1;
        if feedback.goal {
            report.solved = true;
            if learn {
                learner.update(step, lion, action, &views, feedback.reward, report);
            }
            return;
        }
        if !learn {
            if out_of_time(report, limits) {
                return;
            }
            learner.perceive(env, rng, report, &mut next_views, mode);
            std::mem::swap(&mut views, &mut next_views);
            continue;
        }
        if out_of_time(report, limits) {
            match settings.truncation {
                Truncation::Bootstrap => {
                    learner.perceive(env, rng, report, &mut next_views, mode);
                    let target = feedback.reward
                        + settings.gamma * world_value(&next_views, |s| learner.value(s));
                    learner.update(step, lion, action, &views, target, report);
                }
                Truncation::Zero => {
                    learner.update(step, lion, action, &views, feedback.reward, report)
                }
                Truncation::Skip => {}
            }
            return;
        }
        learner.perceive(env, rng, report, &mut next_views, mode);
        let target =
            feedback.reward + settings.gamma * world_value(&next_views, |s| learner.value(s));
        learner.update(step, lion, action, &views, target, report);
        std::mem::swap(&mut views, &mut next_views);
    }
}

/// Whether a trial has used its overt steps (`n_quit`) or its internal actions (`max_actions`).
fn out_of_time(report: &TrialReport, limits: TrialLimits) -> bool {
    report.steps >= limits.n_quit || report.steps + report.perceptual_actions >= limits.max_actions
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn views(states: &[u32]) -> Vec<View<()>> {
        states
            .iter()
            .map(|&s| View {
                state: InternalState(s),
                snapshot: None,
            })
            .collect()
    }

    #[test]
    fn the_policy_decision_breaks_ties_uniformly_over_view_action_pairs() {
        // Views 1 and 2; scores: view 1 [5, 9, 9], view 2 [9, 0, 1]: three tied pairs.
        let v = views(&[1, 2]);
        let scores = |s: InternalState, out: &mut [f64]| {
            out.copy_from_slice(if s.0 == 1 {
                &[5.0, 9.0, 9.0]
            } else {
                &[9.0, 0.0, 1.0]
            })
        };
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        let mut counts = std::collections::BTreeMap::new();
        for _ in 0..3000 {
            let d = policy_decision(&v, 3, TieBreak::Random, scores, &mut rng);
            *counts.entry((d.0, d.1 .0)).or_insert(0) += 1;
        }
        assert_eq!(
            counts.keys().copied().collect::<Vec<_>>(),
            vec![(0, 1), (0, 2), (1, 0)]
        );
        for (&k, &n) in &counts {
            assert!((850..1150).contains(&n), "{k:?}: {n} of 3000");
        }
        let first = policy_decision(&v, 3, TieBreak::First, scores, &mut rng);
        assert_eq!((first.0, first.1 .0), (0, 1));
    }

    #[test]
    fn the_lion_for_an_action_is_the_best_view_with_uniform_ties() {
        let v = views(&[1, 2, 3]);
        // Q(s, a) = 4 for views 1 and 3, 2 for view 2.
        let score = |s: InternalState, _a: InternalAction| if s.0 == 2 { 2.0 } else { 4.0 };
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(12);
        let mut counts = [0; 3];
        for _ in 0..2000 {
            counts[best_view(&v, InternalAction(0), TieBreak::Random, score, &mut rng)] += 1;
        }
        assert_eq!(counts[1], 0);
        assert!(
            (850..1150).contains(&counts[0]) && (850..1150).contains(&counts[2]),
            "{counts:?}"
        );
        assert_eq!(
            best_view(&v, InternalAction(0), TieBreak::First, score, &mut rng),
            0
        );
    }
}
