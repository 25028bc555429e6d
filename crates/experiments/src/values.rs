//! What a trained lion's action values are worth under noise: the measurement behind §6.1's claim
//! that with partial suppression, "in the face of noisy returns, consistent states would tend to
//! take on values near their average (i.e., roughly their true consistent values), while
//! inconsistent states would tend to take on values around a fraction (95%) of their lowest
//! values" (docs/model.md section 10a.3).
//!
//! The reference values are exact: [`NoisyMarked`] is the 4-block task with its slips and tips
//! as a finite MDP (the distribution `BlocksTask::transition` samples from), solved by value
//! iteration at the learner's γ. A jittered payoff has mean R, so jitter leaves them as they are.
//! Which decisions are consistent, and which world states an internal state stands for, come from
//! the deterministic task's analysis (section 8a), as the trials.csv labels do.

use crate::config::{Experiment, LearnerConfig, TaskConfig};
use crate::consistency::blocks_analysis;
use crate::labels::DecisionLabels;
use crate::records::Estimate;
use crate::runner::{thread_pool, BlocksRun, WrongTask};
use deictic_blocks::{apply, FailureModel, Goal, Object, PhysicalAction, PileGenerator};
use deictic_learners::{Learner, TrialMode, TrialReport};
use deictic_mdp::{value_iteration, FiniteMdp, Solution};
use deictic_perception::marked::{MarkedBlocks, MarkedScene};
use deictic_perception::{Bindings, Figure3, Figure3Config, InternalAction, SensoryMotor};
use rayon::prelude::*;
use std::collections::{HashMap, HashSet};

/// The paper's green task with the Figure 3 overt actions (as [`MarkedBlocks`]) under a failure
/// model:
/// a grasp or place leaves the state as it was with probability `slip`; a place onto a block that
/// worked makes its stack tip over with probability `tip` (docs/model.md section 10a.1). The
/// states are every state reachable from [`MarkedBlocks`]'s under these outcomes.
#[derive(Clone, Debug)]
pub struct NoisyMarked {
    system: Figure3,
    failures: FailureModel,
    goal_reward: f64,
    states: Vec<MarkedScene>,
}

impl NoisyMarked {
    /// The task with `n_blocks`-block piles, Figure 3 choices `perception`, the failure model
    /// and the goal reward.
    pub fn new(
        n_blocks: u16,
        perception: Figure3Config,
        failures: FailureModel,
        goal_reward: f64,
    ) -> Self {
        let base = MarkedBlocks::new(n_blocks, perception, goal_reward);
        let mut this = Self {
            system: Figure3::new(perception),
            failures,
            goal_reward,
            states: Vec::new(),
        };
        let mut seen: HashSet<MarkedScene> = base.states().into_iter().collect();
        let mut todo: Vec<MarkedScene> = seen.iter().cloned().collect();
        while let Some(s) = todo.pop() {
            for a in this.actions(&s) {
                for (t, _) in this.outcomes(&s, a) {
                    if seen.insert(t.clone()) {
                        todo.push(t);
                    }
                }
            }
        }
        this.states = seen.into_iter().collect();
        this.states.sort();
        this
    }
}

impl FiniteMdp for NoisyMarked {
    type State = MarkedScene;
    type Action = InternalAction;

    fn states(&self) -> Vec<MarkedScene> {
        self.states.clone()
    }

    fn actions(&self, state: &MarkedScene) -> Vec<InternalAction> {
        state.overt_actions(Goal::HoldGreen)
    }

    fn outcomes(&self, state: &MarkedScene, action: InternalAction) -> Vec<(MarkedScene, f64)> {
        let bindings = Bindings {
            action: state.action,
            attention: Object::Table,
        };
        let physical = self.system.motor(action, &bindings);
        let marker = self
            .system
            .configure(&state.scene, action, &bindings)
            .action;
        let FailureModel { slip, tip } = self.failures;
        let slip = if matches!(
            physical,
            PhysicalAction::Grasp(_) | PhysicalAction::Place(_)
        ) {
            slip
        } else {
            0.0
        };
        let mut out = Vec::with_capacity(3);
        if slip > 0.0 {
            out.push((MarkedScene::new(&state.scene, marker), slip));
        }
        let mut scene = state.scene.clone();
        let worked = apply(&mut scene, physical);
        let rest = 1.0 - slip;
        match physical {
            PhysicalAction::Place(Object::Block(target)) if worked && tip > 0.0 => {
                let mut tipped = scene.clone();
                let (stack, _) = tipped.position(target).expect("placed on a stacked block");
                tipped.tip_over(stack);
                out.push((MarkedScene::new(&tipped, marker), rest * tip));
                out.push((MarkedScene::new(&scene, marker), rest * (1.0 - tip)));
            }
            _ => out.push((MarkedScene::new(&scene, marker), rest)),
        }
        out
    }

    fn reward(&self, state: &MarkedScene) -> f64 {
        state.reward(Goal::HoldGreen, self.goal_reward)
    }

    fn is_terminal(&self, state: &MarkedScene) -> bool {
        Goal::HoldGreen.is_met(&state.scene)
    }
}

/// How a trained lion's state values compare with the exact values of the noisy task, over the
/// internal states whose decisions it updated in its last `window` trials; each an [`Estimate`]
/// across runs of the per-run mean. A state's learned value is the lion's `V_I(s')`, the largest
/// overt action value of its row (section 9.5); its exact value under the noise is `V*` of the
/// world states it stands for (`SRep(s')`, the deterministic task's).
#[derive(Clone, Debug, PartialEq)]
pub struct ValueComparison {
    /// Consistent internal states (in the deterministic task's labels) updated in the window,
    /// per run.
    pub consistent: Estimate,
    /// Their learned value over the mean exact value of the world states they stand for: 1 is
    /// "their average (i.e., roughly their true consistent values)".
    pub consistent_ratio: Estimate,
    /// The share of them within ±10 % of that value.
    pub consistent_within_10: Estimate,
    /// The share of them below half of it (collapsed, typically by suppression).
    pub consistent_below_half: Estimate,
    /// Inconsistent internal states updated in the window, per run.
    pub inconsistent: Estimate,
    /// Their learned value over the lowest exact value of the world states they stand for
    /// (states whose lowest value is 0 are left out): the paper expects about 0.95 under 95 %
    /// partial suppression.
    pub inconsistent_ratio_to_lowest: Estimate,
}

/// Trains run `run` of a blocks experiment exactly as the runner does (the same generator,
/// piles, reward rule and learner calls, trial after trial), and returns the trained run with
/// the decisions the learner updated in trials `from..` (as `(state, action)` pairs).
pub fn train_run(
    config: &Experiment,
    run: u32,
    labels: Option<&DecisionLabels>,
    from: u32,
) -> Result<(BlocksRun, HashSet<(u32, u8)>), WrongTask> {
    let mut start = BlocksRun::new(config, run)?.with_labels(config, labels);
    let mut report = TrialReport::default();
    let mut updated = HashSet::new();
    for trial in 0..config.trials {
        start.next_trial();
        start.play(trial, None, &mut report, TrialMode::Learn);
        if trial >= from {
            updated.extend(report.updates.iter().map(|u| (u.state.0, u.action.0)));
        }
    }
    Ok((start, updated))
}

/// Why [`compare_values`] cannot run on an experiment.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ValueError {
    /// Not the paper's blocks task (goal `hold-green`) with a class-uniform or unbiased generator
    /// of at most 5 blocks.
    #[error("the value comparison needs the paper's blocks task (goal hold-green) with a class-uniform or unbiased generator of at most 5 blocks")]
    NotEnumerable,
    /// The learner is not a lion.
    #[error("the value comparison reads a lion's table; this experiment's learner is {0:?}")]
    NotLion(&'static str),
}

/// Trains `runs` of a lion experiment on `threads` threads and compares, per run, the values of
/// the internal states updated in the last `window` trials with the exact values of the task
/// under its noise ([`ValueComparison`]).
pub fn compare_values(
    config: &Experiment,
    runs: std::ops::Range<u32>,
    window: u32,
    threads: usize,
) -> Result<ValueComparison, ValueError> {
    let TaskConfig::Blocks {
        generator: PileGenerator::ClassUniform { n_blocks } | PileGenerator::Unbiased { n_blocks },
        goal: Goal::HoldGreen,
        perception,
        goal_reward,
        noise,
        ..
    } = config.task
    else {
        return Err(ValueError::NotEnumerable);
    };
    if n_blocks > crate::labels::MAX_LABELLED_BLOCKS {
        return Err(ValueError::NotEnumerable);
    }
    let LearnerConfig::Lion(params) = config.learner else {
        return Err(ValueError::NotLion(config.learner.kind()));
    };
    let (_, analysis) = blocks_analysis(n_blocks, perception, Goal::HoldGreen);
    let mdp = NoisyMarked::new(n_blocks, perception, noise.failures(), goal_reward);
    let exact: Solution<MarkedScene, InternalAction> =
        value_iteration(&mdp, params.gamma, 1e-9, 100_000).expect("the noisy task solves");
    // Per internal state: (consistent, mean V* over the world states it stands for, lowest).
    let mut reference: HashMap<u32, (bool, f64, f64)> = HashMap::new();
    for info in &analysis.internal {
        let vs: Vec<f64> = info
            .world_states
            .iter()
            .map(|&w| {
                exact
                    .value(&analysis.world_states[w])
                    .expect("every analysed state is a state of the noisy task")
            })
            .collect();
        let mean = vs.iter().sum::<f64>() / vs.len() as f64;
        let lowest = vs.iter().copied().fold(f64::INFINITY, f64::min);
        reference.insert(info.state.0, (info.consistent, mean, lowest));
    }
    let labels = DecisionLabels::for_task(&config.task);
    let from = config.trials.saturating_sub(window);
    let per_run: Vec<[f64; 6]> = thread_pool(threads).expect("a thread pool").install(|| {
        runs.into_par_iter()
            .map(|run| {
                let (trained, updated) =
                    train_run(config, run, labels.as_ref(), from).expect("a blocks task");
                let table = trained.learner.table().expect("a lion has a table");
                let (mut n_c, mut ratio_c, mut within, mut below) = (0.0, 0.0, 0.0, 0.0);
                let (mut n_i, mut ratio_i) = (0.0, 0.0);
                let states: std::collections::BTreeSet<u32> =
                    updated.iter().map(|&(s, _)| s).collect();
                for s in states {
                    let Some(&(consistent, mean, lowest)) = reference.get(&s) else {
                        continue; // a state the analysis never saw
                    };
                    let q = table.max_over(deictic_perception::InternalState(s), 0..8);
                    if consistent && mean > 0.0 {
                        let r = q / mean;
                        n_c += 1.0;
                        ratio_c += r;
                        within += ((r - 1.0).abs() <= 0.1) as u8 as f64;
                        below += (r < 0.5) as u8 as f64;
                    } else if !consistent && lowest > 0.0 {
                        n_i += 1.0;
                        ratio_i += q / lowest;
                    }
                }
                let share = |x: f64, n: f64| if n > 0.0 { x / n } else { f64::NAN };
                [
                    n_c,
                    share(ratio_c, n_c),
                    share(within, n_c),
                    share(below, n_c),
                    n_i,
                    share(ratio_i, n_i),
                ]
            })
            .collect()
    });
    let column = |k: usize| Estimate::of(per_run.iter().map(|r| r[k]).filter(|v| v.is_finite()));
    Ok(ValueComparison {
        consistent: column(0),
        consistent_ratio: column(1),
        consistent_within_10: column(2),
        consistent_below_half: column(3),
        inconsistent: column(4),
        inconsistent_ratio_to_lowest: column(5),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use deictic_blocks::{BlockId, Scene};

    fn state(text: &str, marker: Object) -> MarkedScene {
        MarkedScene::new(&text.parse::<Scene>().unwrap(), marker)
    }

    /// Outcomes by hand: a grasp slips with probability ε; a place onto a block tips with ε' of
    /// the rest; a marker move is certain.
    #[test]
    fn noisy_outcomes_follow_the_failure_model() {
        let mdp = NoisyMarked::new(
            2,
            Figure3Config::default(),
            FailureModel {
                slip: 0.1,
                tip: 0.5,
            },
            5000.0,
        );
        let grasp = InternalAction(0);
        let place = InternalAction(1);
        // "g r", marker on green: grasp slips (stay) or takes green.
        let s = state("g r", Object::Block(BlockId(0)));
        let out = mdp.outcomes(&s, grasp);
        assert_eq!(out.len(), 2);
        assert_eq!((&out[0].0, out[0].1), (&s, 0.1));
        assert!(out[1].0.scene.holds_green() && (out[1].1 - 0.9).abs() < 1e-12);
        // Holding red over "g", marker on green: place slips 0.1, buries green 0.45, or the new
        // stack "gr" tips 0.45 back to "g r".
        let held = state("g hand:r", Object::Block(BlockId(0)));
        let out = mdp.outcomes(&held, place);
        let p = |text: &str| {
            let t = state(text, Object::Block(BlockId(0)));
            out.iter()
                .filter(|(s, _)| *s == t)
                .map(|(_, p)| p)
                .sum::<f64>()
        };
        assert!((p("g hand:r") - 0.1).abs() < 1e-12);
        assert!((p("gr") - 0.45).abs() < 1e-12);
        assert!((p("g r") - 0.45).abs() < 1e-12);
        // A marker move (to red) never slips.
        let out = mdp.outcomes(&s, InternalAction(2));
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].1, 1.0);
    }

    /// With slips at ε the value of grasping a clear green block with the marker on it solves
    /// Q = ε·γ·Q + (1 − ε)·R, i.e. Q = (1 − ε)·R / (1 − ε·γ).
    #[test]
    fn the_exact_noisy_value_of_a_one_step_decision() {
        let (eps, gamma) = (0.05, 0.95);
        let mdp = NoisyMarked::new(
            2,
            Figure3Config::default(),
            FailureModel {
                slip: eps,
                tip: 0.0,
            },
            5000.0,
        );
        let exact = value_iteration(&mdp, gamma, 1e-10, 100_000).unwrap();
        let s = state("g r", Object::Block(BlockId(0)));
        let q = exact.action_value(&s, InternalAction(0)).unwrap();
        let expected = (1.0 - eps) * 5000.0 / (1.0 - eps * gamma);
        assert!((q - expected).abs() < 1e-6, "{q} vs {expected}");
    }
}
