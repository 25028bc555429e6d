//! What the decision subsystem sees (paper Figure 1): the [`Environment`] trait, internal states
//! in and internal actions out, and [`Embodied`], which builds one from a world and a sensory-motor
//! system.
//!
//! **API boundary.** Learners are written against [`Environment`] only. It gives no access to
//! world states: a learner can neither see block positions nor tell aliased states apart.

use crate::internal::{InternalAction, InternalState, SensoryMotor};
use deictic_mdp::World;
use rand::Rng;

/// What an internal action brought.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Feedback {
    /// The reward for the state entered (0 for perceptual actions).
    pub reward: f64,
    /// Whether a goal state was entered (the trial is then over).
    pub goal: bool,
}

/// The decision subsystem's view of an embodied task.
pub trait Environment {
    /// A saved sensory-motor configuration, opaque to the learner.
    type Snapshot: Clone;

    /// Number of overt actions (indices `0..n_overt`).
    fn n_overt(&self) -> usize;

    /// Number of perceptual actions (indices `n_overt..n_overt + n_perceptual`).
    fn n_perceptual(&self) -> usize;

    /// The current internal state `P(s, c)`.
    fn observe(&self) -> InternalState;

    /// The current internal state with the number this environment gives it, if it numbers its
    /// internal states (`None` by default): a small number, the same on every observation of
    /// that state, and never the same for two states. A learner may keep what it knows of a
    /// state at its number, to find it again without a lookup by state; the number says nothing
    /// about the world. An environment that writes its own [`Environment::observe`] and not this
    /// method numbers nothing.
    #[inline(always)]
    fn observe_numbered(&self) -> (InternalState, Option<u32>) {
        (self.observe(), None)
    }

    /// Executes an internal action, one of `0..n_overt + n_perceptual`. Overt actions may change
    /// the world; perceptual ones change only the configuration. Once an action has entered a goal
    /// (`Feedback::goal`) the trial is over, and the caller acts no more until the next trial
    /// starts; an environment may panic on an action out of range or after a goal ([`Embodied`]
    /// takes both as no-ops or as moves of the world as it is, the runner's compiled world
    /// panics).
    fn act<R: Rng + ?Sized>(&mut self, action: InternalAction, rng: &mut R) -> Feedback;

    /// Saves the current configuration.
    fn snapshot(&self) -> Self::Snapshot;

    /// Restores a configuration saved in the *same* world state (between overt actions). Used by
    /// the option that puts the attention marker back where the chosen view saw the world.
    fn restore(&mut self, snapshot: &Self::Snapshot);

    /// For oracle diagnostics only (a learner of the paper never calls it): the first view of the
    /// current world state, reachable by perceptual actions alone, whose internal state satisfies
    /// `is_consistent`, with the snapshot that restores it; `None` if there is none or the
    /// environment cannot enumerate its views (the default). The configuration is not changed.
    fn consistent_view(
        &self,
        is_consistent: &dyn Fn(InternalState) -> bool,
    ) -> Option<(InternalState, Self::Snapshot)> {
        let _ = is_consistent;
        None
    }
}

/// Implements, inside an `impl Environment for Wrapper`, the [`Environment`] methods that a
/// wrapper passes on unchanged to the environment in its field `inner`: any of `n_overt`,
/// `n_perceptual`, `observe` (with `observe_numbered`), `snapshot`, `restore` and
/// `consistent_view`, named in the call, or all of them (`delegate_environment!(inner: all)`). The
/// wrapper writes `type Snapshot` and the methods it changes (`act`, say) itself; the wrapped
/// environment's `Snapshot` must be the wrapper's.
///
/// ```
/// use deictic_perception::{delegate_environment, Environment, Feedback, InternalAction};
/// use rand::Rng;
///
/// /// Counts the internal actions of the environment it wraps.
/// struct Counted<E> {
///     inner: E,
///     actions: usize,
/// }
///
/// impl<E: Environment> Environment for Counted<E> {
///     type Snapshot = E::Snapshot;
///     delegate_environment!(inner: n_overt, n_perceptual, observe, snapshot, restore);
///     fn act<R: Rng + ?Sized>(&mut self, action: InternalAction, rng: &mut R) -> Feedback {
///         self.actions += 1;
///         self.inner.act(action, rng)
///     }
/// }
/// ```
#[macro_export]
macro_rules! delegate_environment {
    ($inner:ident: all) => {
        $crate::delegate_environment!(
            $inner: n_overt,
            n_perceptual,
            observe,
            snapshot,
            restore,
            consistent_view
        );
    };
    ($inner:ident: $($method:ident),+ $(,)?) => {
        $( $crate::delegate_environment!(@one $inner $method); )+
    };
    (@one $inner:ident n_overt) => {
        fn n_overt(&self) -> usize {
            self.$inner.n_overt()
        }
    };
    (@one $inner:ident n_perceptual) => {
        fn n_perceptual(&self) -> usize {
            self.$inner.n_perceptual()
        }
    };
    // The numbering goes with the observation: a wrapper that passes `observe` on passes the
    // inner environment's numbers on with it, and one that writes its own `observe` has none.
    (@one $inner:ident observe) => {
        fn observe(&self) -> $crate::InternalState {
            self.$inner.observe()
        }
        #[inline(always)]
        fn observe_numbered(&self) -> ($crate::InternalState, Option<u32>) {
            self.$inner.observe_numbered()
        }
    };
    (@one $inner:ident snapshot) => {
        fn snapshot(&self) -> Self::Snapshot {
            self.$inner.snapshot()
        }
    };
    (@one $inner:ident restore) => {
        fn restore(&mut self, snapshot: &Self::Snapshot) {
            self.$inner.restore(snapshot)
        }
    };
    (@one $inner:ident consistent_view) => {
        fn consistent_view(
            &self,
            is_consistent: &dyn Fn($crate::InternalState) -> bool,
        ) -> Option<($crate::InternalState, Self::Snapshot)> {
            self.$inner.consistent_view(is_consistent)
        }
    };
}

/// A world and a sensory-motor system joined: the world state and configuration live here.
///
/// # Example
///
/// The blocks task seen through Figure 3: on the pile `"g"`, moving the action marker to green
/// (perceptual) and grasping (overt) enters the goal.
///
/// ```
/// use deictic_blocks::BlocksTask;
/// use deictic_perception::{Embodied, Environment, Figure3, Figure3Action};
/// use rand::SeedableRng;
///
/// let mut env = Embodied::new(BlocksTask::default(), Figure3::default(), "g".parse().unwrap());
/// let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
/// let to_green = env.act(Figure3Action::ActionToGreen.internal(), &mut rng);
/// assert_eq!((to_green.reward, to_green.goal), (0.0, false));
/// let grasp = env.act(Figure3Action::Grasp.internal(), &mut rng);
/// assert_eq!((grasp.reward, grasp.goal), (5000.0, true));
/// ```
#[derive(Clone, Debug)]
pub struct Embodied<W: World, SM: SensoryMotor<W::State>> {
    world: W,
    sensory_motor: SM,
    state: W::State,
    config: SM::Config,
}

impl<W, SM> Embodied<W, SM>
where
    W: World,
    SM: SensoryMotor<W::State, External = W::Action>,
{
    /// Joins a world and a sensory-motor system, starting from `state`.
    pub fn new(world: W, sensory_motor: SM, state: W::State) -> Self {
        let config = sensory_motor.initial_config(&state);
        Self {
            world,
            sensory_motor,
            state,
            config,
        }
    }

    /// Starts a new trial: draws a start state and resets the configuration.
    pub fn reset<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        self.world.reset_in_place(&mut self.state, rng);
        self.config = self.sensory_motor.initial_config(&self.state);
    }

    /// Starts a new trial from a given world state.
    pub fn reset_to(&mut self, state: W::State) {
        self.config = self.sensory_motor.initial_config(&state);
        self.state = state;
    }

    /// The world state (for experiments and traces; not part of [`Environment`]).
    pub fn state(&self) -> &W::State {
        &self.state
    }

    /// The configuration (marker bindings).
    pub fn config(&self) -> &SM::Config {
        &self.config
    }

    /// The world.
    pub fn world(&self) -> &W {
        &self.world
    }

    /// The sensory-motor system.
    pub fn sensory_motor(&self) -> &SM {
        &self.sensory_motor
    }
}

impl<W, SM> Environment for Embodied<W, SM>
where
    W: World,
    SM: SensoryMotor<W::State, External = W::Action>,
{
    type Snapshot = SM::Config;

    fn n_overt(&self) -> usize {
        self.sensory_motor.n_overt()
    }

    fn n_perceptual(&self) -> usize {
        self.sensory_motor.n_perceptual()
    }

    fn observe(&self) -> InternalState {
        self.sensory_motor.perceive(&self.state, &self.config)
    }

    fn act<R: Rng + ?Sized>(&mut self, action: InternalAction, rng: &mut R) -> Feedback {
        let next_config = self
            .sensory_motor
            .configure(&self.state, action, &self.config);
        if self.sensory_motor.is_overt(action) {
            let external = self.sensory_motor.motor(action, &self.config);
            self.world.step_in_place(&mut self.state, external, rng);
            self.config = next_config;
            Feedback {
                reward: self.world.reward(&self.state),
                goal: self.world.is_goal(&self.state),
            }
        } else {
            self.config = next_config;
            Feedback {
                reward: 0.0,
                goal: false,
            }
        }
    }

    fn snapshot(&self) -> SM::Config {
        self.config.clone()
    }

    fn restore(&mut self, snapshot: &SM::Config) {
        self.config = snapshot.clone();
    }

    /// Tries [`SensoryMotor::perceptual_configurations`] of the current world state and
    /// configuration in order.
    fn consistent_view(
        &self,
        is_consistent: &dyn Fn(InternalState) -> bool,
    ) -> Option<(InternalState, SM::Config)> {
        self.sensory_motor
            .perceptual_configurations(&self.state, &self.config)
            .into_iter()
            .map(|c| (self.sensory_motor.perceive(&self.state, &c), c))
            .find(|&(s, _)| is_consistent(s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figure3::{Bindings, Figure3};
    use deictic_blocks::{BlockId, BlocksTask, Object};

    #[test]
    fn the_consistent_view_is_the_first_attention_placement_that_passes_and_moves_nothing() {
        // Pile "gr b" (three blocks), the action marker on block 1.
        let mut env = Embodied::new(
            BlocksTask::default(),
            Figure3::default(),
            "gr b".parse().unwrap(),
        );
        let action_on_red = Bindings {
            action: Object::Block(BlockId(1)),
            attention: Object::Table,
        };
        env.restore(&action_on_red);
        let sm = *env.sensory_motor();
        let views = sm.perceptual_configurations(env.state(), &action_on_red);
        assert_eq!(
            views.iter().map(|c| c.attention).collect::<Vec<_>>(),
            [
                Object::Table,
                Object::Block(BlockId(0)),
                Object::Block(BlockId(1)),
                Object::Block(BlockId(2))
            ]
        );
        assert!(views.iter().all(|c| c.action == action_on_red.action));
        assert!(views
            .iter()
            .all(|c| sm.configurations(env.state()).contains(c)));
        let seen = |attention: u16| {
            sm.perceive(
                env.state(),
                &Bindings {
                    attention: Object::Block(BlockId(attention)),
                    ..action_on_red
                },
            )
        };
        // One accepted view: attention on block 2; two: the first in order (block 0) wins.
        let on_2 = seen(2);
        let found = env.consistent_view(&|s| s == on_2).unwrap();
        assert_eq!(found.0, on_2);
        assert_eq!(found.1.attention, Object::Block(BlockId(2)));
        let on_0 = seen(0);
        let found = env.consistent_view(&|s| s == on_0 || s == on_2).unwrap();
        assert_eq!(found.1.attention, Object::Block(BlockId(0)));
        assert_eq!(env.consistent_view(&|_| false), None);
        assert_eq!(
            *env.config(),
            action_on_red,
            "the configuration is not changed"
        );
    }
}
