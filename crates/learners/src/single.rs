//! The single integrated cycle of note 11 ("eliminate the distinction between the overt cycle and
//! the perceptual cycle and integrate them into a single cycle in which the action (either overt
//! or perceptual) with the highest utility is chosen"), for the lion ([`crate::Cycle::Single`]).
//! docs/model.md section 9.18 defines it; the steps below are numbered as there.

use crate::cycle::{
    collect_view, max_value, perceptual_step, world_value, OvertArchitecture, OvertCycle, Target,
    View,
};
use crate::lion::Lion;
use crate::params::TieBreak;
use crate::report::{TraceEvent, TrialLimits, TrialReport};
use crate::table::{argmax_row, argmax_slice, Located};
use crate::TrialMode;
use deictic_mdp::TrialEnd;
use deictic_perception::{Environment, InternalAction};
use rand::Rng;

/// An overt decision waiting for its update: taken at overt step `step` as the lion
/// `(lion, action)` among `views`, it brought `reward`; its target needs `V_E` of the next
/// world state, known only when the next overt action is chosen (or the trial ends).
struct Pending<S> {
    step: u32,
    lion: Located,
    action: InternalAction,
    reward: f64,
    views: Vec<View<S>>,
}

/// One trial of the single integrated cycle (docs/model.md section 9.18), in `mode`, with at most
/// `cap` perceptual actions between two overt actions.
///
/// 1. `S_t` starts as the view seen after the last overt action (at the trial's start, the first
///    view), the current view `s_c`.
/// 2. The allowed actions are all internal actions, or the overt ones alone once `cap` perceptual
///    actions have been taken since the last overt action (or if there are no perceptual
///    actions). With probability p the action is the best allowed action of `s_c` (ties broken as
///    configured), otherwise a uniform one of them. p' is not used.
/// 3. A perceptual action is executed, counted and updated as in the perceptual cycle,
///    `Q(s_c, pa) += α(V_I(s') − Q(s_c, pa))`; `s'` joins `S_t` if new and becomes `s_c`. The trial
///    is cut off if `max_actions` is reached (the pending decision then gets the truncation rule,
///    bootstrapping from `S_t` as collected).
/// 4. An overt action `oact`: for an oracle lion with the oracle view, `S_t` is completed with a
///    consistent view as after a perceptual cycle; the pending decision of the previous overt step
///    is updated toward `r + γ·max_{s ∈ S_t} V_I(s)` (Update-Overt-Q-Estimates, suppression
///    included, its non-lions the other views it was taken among); the lion is `(s_c, oact)`, the
///    decision taken; `oact` runs in the current configuration (so `restore_view` has no effect).
/// 5. At a goal the lion is updated toward r at once; at a truncation as `truncation` says, a
///    bootstrap reading `V_I` of the one view seen after the overt action. Otherwise the lion
///    becomes the pending decision and the loop goes back to 1.
pub(crate) fn run_single_cycle<E, R>(
    lion: &mut Lion,
    cap: u32,
    env: &mut E,
    limits: TrialLimits,
    rng: &mut R,
    report: &mut TrialReport,
    mode: TrialMode,
) where
    E: Environment,
    R: Rng + ?Sized,
{
    report.clear();
    let settings = lion.overt_settings().in_mode(mode);
    let (n_overt, n_perceptual) = (lion.n_overt, lion.n_perceptual);
    let n_all = n_overt + n_perceptual;
    let range = lion.value_range();
    let value = max_value(range);
    let oracle_view = lion.params.oracle.view();
    let mut views: Vec<View<E::Snapshot>> = Vec::with_capacity(8);
    let mut pending: Option<Pending<E::Snapshot>> = None;
    // 1) S_t ← {s_c}.
    let mut s_c = lion.table.locate(env.observe());
    views.push(View::seen(s_c, None));
    let mut looks = 0u32;
    loop {
        // 2) The next internal action of s_c: the best allowed one with probability p, else a
        // uniform one.
        let allowed = if looks < cap && n_perceptual > 0 {
            0..n_all
        } else {
            0..n_overt
        };
        let random = rng.random::<f64>() >= settings.p;
        let action = if random {
            InternalAction(rng.random_range(allowed) as u8)
        } else {
            argmax_row(lion.table.located_row(s_c), allowed, settings.ties, rng)
        };
        if action.index() >= n_overt {
            // 3) A perceptual action, updated as in the perceptual cycle.
            let s_next = perceptual_step(
                &mut lion.table,
                &value,
                settings.cycle,
                env,
                rng,
                report,
                &mut s_c,
                action,
            );
            looks += 1;
            collect_view(&mut views, &mut s_c, s_next, || None);
            if limits.end(false, report).is_some() {
                // max_actions reached on a perceptual action: the pending decision gets the
                // truncation rule, bootstrapping from S_t as collected.
                let target = Target::after(Some(TrialEnd::Truncated), settings.truncation, mode);
                settle(lion, pending.take(), target, settings.gamma, &views, report);
                report.solved = false;
                return;
            }
            continue;
        }
        // 4) An overt action. S_t is complete: update the pending decision toward
        // r + γ·V_E(x_t), V_E = max over S_t of V_I.
        if oracle_view {
            lion.offer_consistent_view(env, &mut views, false);
        }
        let going_on = Target::after(None, settings.truncation, mode);
        settle(
            lion,
            pending.take(),
            going_on,
            settings.gamma,
            &views,
            report,
        );
        // The lion is the decision taken, (s_c, oact).
        let lion_state = s_c.state;
        let step = report.steps;
        if report.record_trace {
            // The greedy overt action of s_c (the first maximum: no random number is drawn).
            let policy = lion
                .table
                .row(lion_state)
                .map_or(0, |r| argmax_slice(&r[..n_overt], TieBreak::First, rng));
            let policy = InternalAction(policy as u8);
            report.trace.push(TraceEvent::Overt {
                views: views.iter().map(|v| v.state).collect(),
                view_values: views.iter().map(|v| lion.value(v.at())).collect(),
                value_estimate: world_value(&views, |s| lion.value(s)),
                policy: (lion_state, if random { policy } else { action }),
                random,
                lion: (lion_state, action),
                lion_value: lion.score(s_c, action),
            });
        }
        let feedback = env.act(action, rng);
        report.steps += 1;
        let end = limits.end(feedback.goal, report);
        let taken = Pending {
            step,
            lion: s_c,
            action,
            reward: feedback.reward,
            views: std::mem::take(&mut views),
        };
        // 1) The view after the overt action starts S_{t+1}.
        s_c = lion.table.locate(env.observe());
        views.push(View::seen(s_c, None));
        looks = 0;
        if let Some(end) = end {
            // 5) At a goal the target is r; at a truncation as configured, a bootstrap reading the
            // one view seen after the overt action.
            let target = Target::after(Some(end), settings.truncation, mode);
            settle(lion, Some(taken), target, settings.gamma, &views, report);
            report.solved = end == TrialEnd::Terminated;
            return;
        }
        pending = Some(taken);
    }
}

/// Update-Overt-Q-Estimates for a pending decision, if any, with `target` read as
/// `r + γ·max_{s ∈ next} V_I(s)` (or `r`, or no update) by its kind.
fn settle<S>(
    lion: &mut Lion,
    pending: Option<Pending<S>>,
    target: Target,
    gamma: f64,
    next: &[View<S>],
    report: &mut TrialReport,
) {
    let Some(d) = pending else {
        return;
    };
    let v_e = || world_value(next, |s| lion.value(s));
    if let Some(target) = target.value(d.reward, gamma, v_e) {
        lion.update(d.step, d.lion, d.action, &d.views, target, report);
    }
}
