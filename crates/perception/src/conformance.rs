//! A conformance checker for embodied tasks, in the manner of Gymnasium's `check_env`: given any
//! world joined to any sensory-motor system ([`Embodied`]), [`check_embodied`] verifies the
//! contracts the learners and the exact analyses rely on (docs/model.md sections 1 and 2.1): seeded
//! resets and steps are deterministic, `P`, `I` and `M` are pure, perceptual actions never change
//! the world, the action indices are well formed, and every configuration reached is one that
//! `configurations` lists.
//!
//! It reports the first violation as a [`ConformanceError`] instead of panicking. It samples
//! states by seeded random walks, so a pass is evidence, not proof; it checks nothing about
//! rewards beyond purity and finiteness, and nothing about learning or the consistency analysis.

use crate::env::{Embodied, Environment};
use crate::internal::{InternalAction, SensoryMotor};
use deictic_mdp::World;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::collections::HashSet;

/// How much [`check_embodied`] exercises the task.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CheckOptions {
    /// Seed of the first reset: reset `k` draws its start from a generator seeded with
    /// `seed + k`. The random walks and the step generators derive from it too, so a check is
    /// itself reproducible.
    pub seed: u64,
    /// Number of seeded resets (trials) to check, after the trial the task is in when given.
    pub n_resets: usize,
    /// Internal actions executed by the random walk of each trial (fewer if a goal is entered).
    pub n_steps: usize,
}

impl Default for CheckOptions {
    /// Seed 0, 16 resets, 64 internal actions per trial.
    fn default() -> Self {
        Self {
            seed: 0,
            n_resets: 16,
            n_steps: 64,
        }
    }
}

/// What a passing check covered, so a caller can tell that it did real work.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ConformanceReport {
    /// Trials walked: the given one plus each seeded reset.
    pub trials: usize,
    /// (world state, configuration) pairs at which every internal action was checked.
    pub states_checked: usize,
    /// Internal actions executed through [`Embodied`] by the random walks.
    pub actions_executed: usize,
    /// Of those, overt actions.
    pub overt_executed: usize,
    /// Of those, perceptual actions.
    pub perceptual_executed: usize,
    /// Trials that ended by entering a goal state.
    pub goals_reached: usize,
}

/// The first contract violation [`check_embodied`] found. States, configurations and actions
/// are given as their `Debug` text.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConformanceError {
    /// The action counts are inconsistent or unusable.
    #[error(
        "bad action space: n_overt={n_overt}, n_perceptual={n_perceptual}, n_actions={n_actions}: {reason}"
    )]
    ActionSpace {
        /// `n_overt()`.
        n_overt: usize,
        /// `n_perceptual()`.
        n_perceptual: usize,
        /// `n_actions()`.
        n_actions: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// `is_overt` disagrees with the index convention (overt below `n_overt`, perceptual above).
    #[error(
        "is_overt(action {index}) is {got}, but actions below n_overt={n_overt} are overt and the others perceptual"
    )]
    OvertFlag {
        /// The action index.
        index: usize,
        /// `n_overt()`.
        n_overt: usize,
        /// What `is_overt` said.
        got: bool,
    },
    /// An action in `0..n_actions` has an empty name, or the same name as an earlier one.
    #[error("action {index} has name {name:?}: every action needs a non-empty name of its own")]
    ActionName {
        /// The action index.
        index: usize,
        /// Its name.
        name: String,
    },
    /// The [`Environment`] view reports other action counts than the sensory-motor system.
    #[error(
        "the Environment reports {env_overt} overt and {env_perceptual} perceptual actions, the sensory-motor system {sm_overt} and {sm_perceptual}"
    )]
    EnvironmentCounts {
        /// `Environment::n_overt`.
        env_overt: usize,
        /// `Environment::n_perceptual`.
        env_perceptual: usize,
        /// `SensoryMotor::n_overt`.
        sm_overt: usize,
        /// `SensoryMotor::n_perceptual`.
        sm_perceptual: usize,
    },
    /// Two resets from generators seeded alike drew different start states.
    #[error("reset is not deterministic: seed {seed} gave {first} and then {second}")]
    ResetNotDeterministic {
        /// The seed.
        seed: u64,
        /// The first start state.
        first: String,
        /// The second start state.
        second: String,
    },
    /// `Embodied::reset` does not start where `World::reset` does, or not in `initial_config`.
    #[error("Embodied::reset with seed {seed} gave state {state} and config {config}; expected {expected_state} and {expected_config}")]
    EmbodiedReset {
        /// The seed.
        seed: u64,
        /// The state `Embodied::reset` gave.
        state: String,
        /// The configuration it gave.
        config: String,
        /// `World::reset` from the same seed.
        expected_state: String,
        /// `initial_config` of that state.
        expected_config: String,
    },
    /// `initial_config` gave two different configurations for one state.
    #[error("initial_config is not pure: state {state} gave {first} and then {second}")]
    InitialConfigNotPure {
        /// The state.
        state: String,
        /// The first configuration.
        first: String,
        /// The second configuration.
        second: String,
    },
    /// Two steps from one state and action with generators seeded alike gave different states.
    #[error("step is not deterministic: state {state}, action {action}, generator seed {seed} gave {first} and then {second}")]
    StepNotDeterministic {
        /// The state.
        state: String,
        /// The physical action.
        action: String,
        /// The generator seed.
        seed: u64,
        /// The first next state.
        first: String,
        /// The second next state.
        second: String,
    },
    /// `step_in_place` and `step` disagree under generators seeded alike.
    #[error("step_in_place disagrees with step: state {state}, action {action}, generator seed {seed}: step gave {step}, step_in_place {in_place}")]
    StepInPlaceDiffers {
        /// The state.
        state: String,
        /// The physical action.
        action: String,
        /// The generator seed.
        seed: u64,
        /// What `step` gave.
        step: String,
        /// What `step_in_place` gave.
        in_place: String,
    },
    /// `reward` or `is_goal` gave two answers for one state.
    #[error("reward or is_goal is not pure in state {state}: {first} then {second}")]
    RewardNotPure {
        /// The state.
        state: String,
        /// The first (reward, is_goal).
        first: String,
        /// The second (reward, is_goal).
        second: String,
    },
    /// A reward is NaN or infinite.
    #[error("reward {reward} in state {state} is not finite")]
    RewardNotFinite {
        /// The state.
        state: String,
        /// The reward.
        reward: f64,
    },
    /// `perceive` gave two internal states for one (state, configuration).
    #[error("perceive is not pure: state {state}, config {config} gave {first} and then {second}")]
    PerceiveNotPure {
        /// The state.
        state: String,
        /// The configuration.
        config: String,
        /// The first internal state.
        first: u32,
        /// The second internal state.
        second: u32,
    },
    /// `Environment::observe` disagrees with `perceive` on the embodied state.
    #[error("Environment::observe gave {observed} but perceive gives {perceived} for state {state}, config {config}")]
    ObserveDisagrees {
        /// The state.
        state: String,
        /// The configuration.
        config: String,
        /// What `observe` gave.
        observed: u32,
        /// What `perceive` gives.
        perceived: u32,
    },
    /// `configure` gave two configurations for one (state, action, configuration).
    #[error("configure is not pure: state {state}, action {action}, config {config} gave {first} and then {second}")]
    ConfigureNotPure {
        /// The state.
        state: String,
        /// The internal action index.
        action: usize,
        /// The configuration.
        config: String,
        /// The first result.
        first: String,
        /// The second result.
        second: String,
    },
    /// `motor` gave two physical actions for one (action, configuration).
    #[error("motor is not pure: action {action}, config {config} gave {first} and then {second}")]
    MotorNotPure {
        /// The internal action index.
        action: usize,
        /// The configuration.
        config: String,
        /// The first physical action.
        first: String,
        /// The second physical action.
        second: String,
    },
    /// A perceptual action's physical action changed the world.
    #[error("perceptual action {index} ({name}) changed the world: motor gave {physical}, and state {before} became {after}")]
    PerceptualActionChangedWorld {
        /// The internal action index.
        index: usize,
        /// Its name.
        name: String,
        /// The physical action `motor` mapped it to.
        physical: String,
        /// The state before.
        before: String,
        /// The state after.
        after: String,
    },
    /// A configuration reached is not among `configurations` of the state it is in.
    #[error(
        "configuration {config} ({origin}) is not listed by configurations() of state {state}"
    )]
    ConfigNotEnumerated {
        /// The state.
        state: String,
        /// The configuration.
        config: String,
        /// How it was reached, e.g. `initial_config` or `after action 3 (grasp)`.
        origin: String,
    },
    /// Executing an action through [`Embodied`] disagrees with `configure`, `motor` and `step`
    /// applied by hand, or a perceptual action brought reward.
    #[error("Embodied::act({action}) from state {state}, config {config}: {problem}")]
    EmbodiedAct {
        /// The internal action index.
        action: usize,
        /// The state before.
        state: String,
        /// The configuration before.
        config: String,
        /// What went wrong.
        problem: String,
    },
}

fn dbg<T: std::fmt::Debug>(value: &T) -> String {
    format!("{value:?}")
}

/// Checks the contracts of an embodied task (see the module docs): first the action space, then
/// the trial the task is in (its current state and configuration), then `options.n_resets`
/// seeded resets, each followed by a seeded random walk of `options.n_steps` internal actions
/// drawn uniformly from `0..n_actions`. At every (state, configuration) visited, every internal
/// action is checked: `configure` and `motor` are pure, overt steps are deterministic under a
/// seeded generator and `step_in_place` agrees with `step`, perceptual actions leave the world
/// as it was, and each configuration reached is listed by `configurations`.
///
/// The task given is not changed: the walks run on clones.
pub fn check_embodied<W, SM>(
    env: &Embodied<W, SM>,
    options: &CheckOptions,
) -> Result<ConformanceReport, ConformanceError>
where
    W: World + Clone,
    SM: SensoryMotor<W::State, External = W::Action> + Clone,
{
    check_action_space(env)?;
    let world = env.world();
    let sm = env.sensory_motor();
    let mut report = ConformanceReport::default();
    let mut walk_rng = Pcg64Mcg::seed_from_u64(options.seed ^ 0x9e37_79b9_7f4a_7c15);

    walk(env.clone(), options.n_steps, &mut walk_rng, &mut report)?;
    for k in 0..options.n_resets {
        let seed = options.seed.wrapping_add(k as u64);
        let first = world.reset(&mut Pcg64Mcg::seed_from_u64(seed));
        let second = world.reset(&mut Pcg64Mcg::seed_from_u64(seed));
        if first != second {
            return Err(ConformanceError::ResetNotDeterministic {
                seed,
                first: dbg(&first),
                second: dbg(&second),
            });
        }
        let config = sm.initial_config(&first);
        let again = sm.initial_config(&first);
        if config != again {
            return Err(ConformanceError::InitialConfigNotPure {
                state: dbg(&first),
                first: dbg(&config),
                second: dbg(&again),
            });
        }
        let mut trial = env.clone();
        trial.reset(&mut Pcg64Mcg::seed_from_u64(seed));
        if *trial.state() != first || *trial.config() != config {
            return Err(ConformanceError::EmbodiedReset {
                seed,
                state: dbg(trial.state()),
                config: dbg(trial.config()),
                expected_state: dbg(&first),
                expected_config: dbg(&config),
            });
        }
        if !sm.configurations(&first).contains(&config) {
            return Err(ConformanceError::ConfigNotEnumerated {
                state: dbg(&first),
                config: dbg(&config),
                origin: "initial_config".to_string(),
            });
        }
        walk(trial, options.n_steps, &mut walk_rng, &mut report)?;
    }
    Ok(report)
}

fn check_action_space<W, SM>(env: &Embodied<W, SM>) -> Result<(), ConformanceError>
where
    W: World,
    SM: SensoryMotor<W::State, External = W::Action>,
{
    let sm = env.sensory_motor();
    let (n_overt, n_perceptual, n_actions) = (sm.n_overt(), sm.n_perceptual(), sm.n_actions());
    let bad = |reason| {
        Err(ConformanceError::ActionSpace {
            n_overt,
            n_perceptual,
            n_actions,
            reason,
        })
    };
    if n_actions != n_overt + n_perceptual {
        return bad("n_actions must be n_overt + n_perceptual");
    }
    if n_overt == 0 {
        return bad("at least one overt action is needed to act on the world");
    }
    if n_actions > usize::from(u8::MAX) + 1 {
        return bad("internal actions are u8 indices: at most 256 actions");
    }
    if env.n_overt() != n_overt || env.n_perceptual() != n_perceptual {
        return Err(ConformanceError::EnvironmentCounts {
            env_overt: env.n_overt(),
            env_perceptual: env.n_perceptual(),
            sm_overt: n_overt,
            sm_perceptual: n_perceptual,
        });
    }
    let mut names = HashSet::new();
    for index in 0..n_actions {
        let action = InternalAction(index as u8);
        let got = sm.is_overt(action);
        if got != (index < n_overt) {
            return Err(ConformanceError::OvertFlag {
                index,
                n_overt,
                got,
            });
        }
        let name = sm.action_name(action);
        if name.is_empty() || !names.insert(name) {
            return Err(ConformanceError::ActionName {
                index,
                name: name.to_string(),
            });
        }
    }
    Ok(())
}

/// Walks one trial from the embodied task's current state, checking every state visited.
fn walk<W, SM>(
    mut env: Embodied<W, SM>,
    n_steps: usize,
    walk_rng: &mut Pcg64Mcg,
    report: &mut ConformanceReport,
) -> Result<(), ConformanceError>
where
    W: World + Clone,
    SM: SensoryMotor<W::State, External = W::Action> + Clone,
{
    report.trials += 1;
    for step in 0..=n_steps {
        let state = env.state().clone();
        let config = env.config().clone();
        check_state(&env, &state, &config, walk_rng)?;
        report.states_checked += 1;
        if step == n_steps {
            break;
        }
        let action =
            InternalAction(walk_rng.random_range(0..env.sensory_motor().n_actions()) as u8);
        let seed: u64 = walk_rng.random();
        let goal = act_and_compare(&mut env, &state, &config, action, seed)?;
        report.actions_executed += 1;
        if env.sensory_motor().is_overt(action) {
            report.overt_executed += 1;
        } else {
            report.perceptual_executed += 1;
        }
        if goal {
            report.goals_reached += 1;
            break;
        }
    }
    Ok(())
}

/// Checks one (state, configuration): perception, reward, enumeration, and every action.
fn check_state<W, SM>(
    env: &Embodied<W, SM>,
    state: &W::State,
    config: &SM::Config,
    walk_rng: &mut Pcg64Mcg,
) -> Result<(), ConformanceError>
where
    W: World,
    SM: SensoryMotor<W::State, External = W::Action>,
{
    let world = env.world();
    let sm = env.sensory_motor();

    let first = sm.perceive(state, config);
    let second = sm.perceive(state, config);
    if first != second {
        return Err(ConformanceError::PerceiveNotPure {
            state: dbg(state),
            config: dbg(config),
            first: first.0,
            second: second.0,
        });
    }
    let observed = env.observe();
    if observed != first {
        return Err(ConformanceError::ObserveDisagrees {
            state: dbg(state),
            config: dbg(config),
            observed: observed.0,
            perceived: first.0,
        });
    }
    check_reward(world, state)?;
    let here = sm.configurations(state);
    if !here.contains(config) {
        return Err(ConformanceError::ConfigNotEnumerated {
            state: dbg(state),
            config: dbg(config),
            origin: "reached by the walk".to_string(),
        });
    }

    for index in 0..sm.n_actions() {
        let action = InternalAction(index as u8);
        let next_config = sm.configure(state, action, config);
        let again = sm.configure(state, action, config);
        if next_config != again {
            return Err(ConformanceError::ConfigureNotPure {
                state: dbg(state),
                action: index,
                config: dbg(config),
                first: dbg(&next_config),
                second: dbg(&again),
            });
        }
        let physical = sm.motor(action, config);
        let again = sm.motor(action, config);
        if physical != again {
            return Err(ConformanceError::MotorNotPure {
                action: index,
                config: dbg(config),
                first: dbg(&physical),
                second: dbg(&again),
            });
        }
        let seed: u64 = walk_rng.random();
        let next_state = world.step(state, physical, &mut Pcg64Mcg::seed_from_u64(seed));
        let again = world.step(state, physical, &mut Pcg64Mcg::seed_from_u64(seed));
        if next_state != again {
            return Err(ConformanceError::StepNotDeterministic {
                state: dbg(state),
                action: dbg(&physical),
                seed,
                first: dbg(&next_state),
                second: dbg(&again),
            });
        }
        let mut in_place = state.clone();
        world.step_in_place(&mut in_place, physical, &mut Pcg64Mcg::seed_from_u64(seed));
        if in_place != next_state {
            return Err(ConformanceError::StepInPlaceDiffers {
                state: dbg(state),
                action: dbg(&physical),
                seed,
                step: dbg(&next_state),
                in_place: dbg(&in_place),
            });
        }
        let origin = || format!("after action {index} ({})", sm.action_name(action));
        if sm.is_overt(action) {
            check_reward(world, &next_state)?;
            if !sm.configurations(&next_state).contains(&next_config) {
                return Err(ConformanceError::ConfigNotEnumerated {
                    state: dbg(&next_state),
                    config: dbg(&next_config),
                    origin: origin(),
                });
            }
        } else {
            if next_state != *state {
                return Err(ConformanceError::PerceptualActionChangedWorld {
                    index,
                    name: sm.action_name(action).to_string(),
                    physical: dbg(&physical),
                    before: dbg(state),
                    after: dbg(&next_state),
                });
            }
            if !here.contains(&next_config) {
                return Err(ConformanceError::ConfigNotEnumerated {
                    state: dbg(state),
                    config: dbg(&next_config),
                    origin: origin(),
                });
            }
        }
    }
    Ok(())
}

fn check_reward<W: World>(world: &W, state: &W::State) -> Result<(), ConformanceError> {
    let first = (world.reward(state), world.is_goal(state));
    let second = (world.reward(state), world.is_goal(state));
    // Compare bit patterns so that a NaN reward is reported as not finite, not as impure.
    if first.0.to_bits() != second.0.to_bits() || first.1 != second.1 {
        return Err(ConformanceError::RewardNotPure {
            state: dbg(state),
            first: dbg(&first),
            second: dbg(&second),
        });
    }
    if !first.0.is_finite() {
        return Err(ConformanceError::RewardNotFinite {
            state: dbg(state),
            reward: first.0,
        });
    }
    Ok(())
}

/// Executes `action` through [`Embodied::act`] with a generator seeded by `seed` and compares the
/// result with `configure`, `motor` and `step` applied by hand. Returns whether a goal was entered.
fn act_and_compare<W, SM>(
    env: &mut Embodied<W, SM>,
    state: &W::State,
    config: &SM::Config,
    action: InternalAction,
    seed: u64,
) -> Result<bool, ConformanceError>
where
    W: World,
    SM: SensoryMotor<W::State, External = W::Action>,
{
    let feedback = env.act(action, &mut Pcg64Mcg::seed_from_u64(seed));
    let sm = env.sensory_motor();
    let world = env.world();
    let expected_config = sm.configure(state, action, config);
    let expected_state = if sm.is_overt(action) {
        world.step(
            state,
            sm.motor(action, config),
            &mut Pcg64Mcg::seed_from_u64(seed),
        )
    } else {
        state.clone()
    };
    let fail = |problem: String| {
        Err(ConformanceError::EmbodiedAct {
            action: action.index(),
            state: dbg(state),
            config: dbg(config),
            problem,
        })
    };
    if *env.state() != expected_state {
        return fail(format!(
            "the world went to {}, but step gives {}",
            dbg(env.state()),
            dbg(&expected_state)
        ));
    }
    if *env.config() != expected_config {
        return fail(format!(
            "the configuration became {}, but configure gives {}",
            dbg(env.config()),
            dbg(&expected_config)
        ));
    }
    let (reward, goal) = if sm.is_overt(action) {
        (world.reward(env.state()), world.is_goal(env.state()))
    } else {
        (0.0, false)
    };
    if feedback.reward.to_bits() != reward.to_bits() || feedback.goal != goal {
        return fail(format!(
            "the feedback was {feedback:?}, expected reward {reward} and goal {goal}"
        ));
    }
    Ok(feedback.goal)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{AliasedChain, Figure3};
    use deictic_blocks::BlocksTask;
    use deictic_mdp::{Chain, ChainState};

    #[test]
    fn the_shipped_systems_conform() {
        let blocks = Embodied::new(
            BlocksTask::default(),
            Figure3::default(),
            "gr b".parse().unwrap(),
        );
        let report = check_embodied(&blocks, &CheckOptions::default()).unwrap();
        assert_eq!(report.trials, 17);
        assert!(report.overt_executed > 0 && report.perceptual_executed > 0);

        let chain = Embodied::new(Chain::paper(), AliasedChain::paper(), ChainState(0));
        let report = check_embodied(&chain, &CheckOptions::default()).unwrap();
        assert_eq!(report.perceptual_executed, 0);
        assert_eq!(report.actions_executed, report.overt_executed);
    }
}
