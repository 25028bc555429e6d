//! The conformance checker (`deictic_perception::check_embodied`, Gymnasium's `check_env` for
//! this toolkit) run on every shipped world and sensory-motor system: the blocks world with the
//! Figure 3 system under each choice of `Figure3Config` and each pile generator, and the chain
//! with its aliased perception, with and without the look action of `RevealingChain`.
//! Deliberately broken systems show that each check can fail, and fails with the error that
//! names the problem rather than a panic.

use deictic_blocks::{BlockId, BlocksTask, Object, PhysicalAction, PileGenerator, Scene};
use deictic_mdp::{Chain, ChainAction, ChainState, World};
use deictic_perception::{
    check_embodied, Ablation, AliasedChain, Bindings, CheckOptions, ColorChoice, ConformanceError,
    ConformanceReport, Embodied, Environment, Figure3, Figure3Action, Figure3Config, HeightAspect,
    InternalAction, InternalState, RelationalRule, RevealingChain, ScanOrder, SensoryMotor,
    StackReference, StartBindings, TableAspects,
};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::cell::Cell;

fn figure3_configs() -> Vec<(&'static str, Figure3Config)> {
    let default = Figure3Config::default();
    vec![
        ("default", default),
        (
            "scan bottom-up",
            Figure3Config {
                scan_order: ScanOrder::LeftToRightBottomUp,
                ..default
            },
        ),
        (
            "held block findable",
            Figure3Config {
                held_block_findable: true,
                ..default
            },
        ),
        (
            "attention top/bottom on the action marker's stack",
            Figure3Config {
                attention_stack: StackReference::ActionMarkerStack,
                ..default
            },
        ),
        (
            "every non-default choice",
            Figure3Config {
                scan_order: ScanOrder::RightToLeftBottomUp,
                held_block_findable: true,
                attention_stack: StackReference::ActionMarkerStack,
                color_choice: ColorChoice::Nearest,
                held_in_scene: false,
                height: HeightAspect::StackSize,
                table_aspects: TableAspects::BlocksOnIt,
                relational: RelationalRule::SameObject,
                start: StartBindings::LeftmostTop,
                ablate: Ablation::Relational,
            },
        ),
        (
            "clear blocks first, blocks below, stacks on the table",
            Figure3Config {
                color_choice: ColorChoice::ClearFirst,
                height: HeightAspect::BlocksBelow,
                table_aspects: TableAspects::StacksOnIt,
                ..default
            },
        ),
    ]
}

fn generators() -> Vec<PileGenerator> {
    vec![
        PileGenerator::default(),
        PileGenerator::Unbiased { n_blocks: 4 },
        PileGenerator::Outliers {
            n_blocks: 4,
            min_outliers: 0,
            max_outliers: 20,
        },
    ]
}

fn blocks_env(generator: PileGenerator, config: Figure3Config) -> Embodied<BlocksTask, Figure3> {
    let task = BlocksTask {
        generator,
        ..BlocksTask::default()
    };
    let start = task.reset(&mut Pcg64Mcg::seed_from_u64(99));
    Embodied::new(task, Figure3::new(config), start)
}

fn assert_did_real_work(report: &ConformanceReport, options: &CheckOptions, what: &str) {
    assert_eq!(report.trials, options.n_resets + 1, "{what}");
    assert!(report.states_checked >= report.trials, "{what}: {report:?}");
    assert_eq!(
        report.actions_executed,
        report.overt_executed + report.perceptual_executed,
        "{what}"
    );
    assert!(report.overt_executed > 0, "{what}: {report:?}");
}

#[test]
fn blocks_world_with_figure3_conforms_under_every_config_and_generator() {
    let options = CheckOptions {
        seed: 2024,
        n_resets: 12,
        n_steps: 48,
    };
    for generator in generators() {
        for (name, config) in figure3_configs() {
            let what = format!("{generator:?} / {name}");
            let env = blocks_env(generator, config);
            let report = check_embodied(&env, &options)
                .unwrap_or_else(|e| panic!("{what} does not conform: {e}"));
            assert_did_real_work(&report, &options, &what);
            assert!(report.perceptual_executed > 0, "{what}: {report:?}");
        }
    }
}

#[test]
fn blocks_world_conforms_from_hand_built_scenes_with_bound_markers() {
    // Start the check from scenes a generator never draws: a held block, markers on blocks.
    for (pile, action, attention) in [
        ("rb gr hand:b", 4, 2),
        ("grrrrb", 0, 5),
        ("g", 0, 0),
        ("r b g hand:r", 3, 1),
    ] {
        for (name, config) in figure3_configs() {
            let scene: Scene = pile.parse().unwrap();
            let mut env = Embodied::new(BlocksTask::default(), Figure3::new(config), scene);
            env.restore(&Bindings {
                action: Object::Block(BlockId(action)),
                attention: Object::Block(BlockId(attention)),
            });
            let options = CheckOptions {
                seed: 5,
                n_resets: 2,
                n_steps: 40,
            };
            let report = check_embodied(&env, &options)
                .unwrap_or_else(|e| panic!("{pile} / {name} does not conform: {e}"));
            assert_did_real_work(&report, &options, pile);
        }
    }
}

#[test]
fn the_check_is_itself_reproducible() {
    let env = blocks_env(PileGenerator::default(), Figure3Config::default());
    let options = CheckOptions::default();
    let first = check_embodied(&env, &options).unwrap();
    let second = check_embodied(&env, &options).unwrap();
    assert_eq!(first, second);
    let other = check_embodied(&env, &CheckOptions { seed: 1, ..options }).unwrap();
    assert_eq!(other.trials, first.trials);
}

#[test]
fn chain_with_the_papers_aliasing_conforms() {
    let options = CheckOptions {
        seed: 7,
        n_resets: 16,
        n_steps: 200,
    };
    for perception in [AliasedChain::paper(), AliasedChain::identity(7)] {
        for start in 0..7 {
            let env = Embodied::new(Chain::paper(), perception.clone(), ChainState(start));
            let report = check_embodied(&env, &options)
                .unwrap_or_else(|e| panic!("chain from s{start} does not conform: {e}"));
            assert_did_real_work(&report, &options, "chain");
            assert_eq!(
                report.perceptual_executed, 0,
                "the chain has no perceptual actions"
            );
            // A reflecting random walk of 200 steps reaches g = s7 in most trials.
            assert!(report.goals_reached > 0, "{report:?}");
        }
    }
}

#[test]
fn chain_with_the_look_action_conforms() {
    let options = CheckOptions {
        seed: 11,
        n_resets: 16,
        n_steps: 300,
    };
    let sm = RevealingChain::new(AliasedChain::merging(12, &[(2, 5), (7, 10)]), true);
    for start in [0, 5, 10] {
        let env = Embodied::new(Chain::new(12, 5000.0), sm.clone(), ChainState(start));
        let report = check_embodied(&env, &options)
            .unwrap_or_else(|e| panic!("revealing chain from s{start} does not conform: {e}"));
        assert_did_real_work(&report, &options, "revealing chain");
        assert!(report.perceptual_executed > 0, "{report:?}");
        assert!(report.overt_executed > 0, "{report:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// A stochastic world that is seeded properly conforms: determinism is per generator state.

/// `world`, a variant of the chain, seen through the paper's aliasing (Figure 5), from state 0.
fn on_the_aliased_chain<W>(world: W) -> Embodied<W, AliasedChain>
where
    W: World<State = ChainState, Action = ChainAction>,
{
    Embodied::new(world, AliasedChain::paper(), ChainState(0))
}

/// The chain, but each action slips (the state stays) with probability 0.25, drawn from the
/// generator: a Section 6.1-style stochastic variant.
#[derive(Clone, Copy, Debug)]
struct SlipperyChain(Chain);

impl World for SlipperyChain {
    type State = ChainState;
    type Action = ChainAction;
    fn reset<R: Rng + ?Sized>(&self, rng: &mut R) -> ChainState {
        ChainState(rng.random_range(0..self.0.length()))
    }
    fn step<R: Rng + ?Sized>(&self, s: &ChainState, a: ChainAction, rng: &mut R) -> ChainState {
        if rng.random_bool(0.25) {
            *s
        } else {
            self.0.next(*s, a)
        }
    }
    fn reward(&self, s: &ChainState) -> f64 {
        World::reward(&self.0, s)
    }
    fn is_goal(&self, s: &ChainState) -> bool {
        World::is_goal(&self.0, s)
    }
}

#[test]
fn a_seeded_stochastic_world_conforms() {
    let env = on_the_aliased_chain(SlipperyChain(Chain::paper()));
    let report = check_embodied(&env, &CheckOptions::default()).unwrap();
    assert_eq!(report.trials, 17);
}

// ---------------------------------------------------------------------------------------------
// Broken worlds: each is caught with the error that names its fault.

/// Draws its start from a hidden counter instead of the generator.
#[derive(Clone, Debug, Default)]
struct CountingResets {
    resets: Cell<u64>,
}

impl World for CountingResets {
    type State = ChainState;
    type Action = ChainAction;
    fn reset<R: Rng + ?Sized>(&self, _rng: &mut R) -> ChainState {
        self.resets.set(self.resets.get() + 1);
        ChainState((self.resets.get() % 7) as u8)
    }
    fn step<R: Rng + ?Sized>(&self, s: &ChainState, a: ChainAction, _rng: &mut R) -> ChainState {
        Chain::paper().next(*s, a)
    }
    fn reward(&self, s: &ChainState) -> f64 {
        World::reward(&Chain::paper(), s)
    }
    fn is_goal(&self, s: &ChainState) -> bool {
        World::is_goal(&Chain::paper(), s)
    }
}

#[test]
fn a_reset_that_ignores_the_seed_is_caught() {
    let env = on_the_aliased_chain(CountingResets::default());
    let err = check_embodied(&env, &CheckOptions::default()).unwrap_err();
    assert!(
        matches!(err, ConformanceError::ResetNotDeterministic { seed: 0, .. }),
        "{err}"
    );
    assert!(
        err.to_string().contains("reset is not deterministic"),
        "{err}"
    );
}

/// Every other step ignores the action: hidden state outside the generator.
#[derive(Clone, Debug, Default)]
struct StutteringSteps {
    steps: Cell<u64>,
}

impl World for StutteringSteps {
    type State = ChainState;
    type Action = ChainAction;
    fn reset<R: Rng + ?Sized>(&self, _rng: &mut R) -> ChainState {
        ChainState(0)
    }
    fn step<R: Rng + ?Sized>(&self, s: &ChainState, a: ChainAction, _rng: &mut R) -> ChainState {
        self.steps.set(self.steps.get() + 1);
        if self.steps.get() & 1 == 0 {
            *s
        } else {
            Chain::paper().next(*s, a)
        }
    }
    fn reward(&self, s: &ChainState) -> f64 {
        World::reward(&Chain::paper(), s)
    }
    fn is_goal(&self, s: &ChainState) -> bool {
        World::is_goal(&Chain::paper(), s)
    }
}

#[test]
fn a_step_that_depends_on_hidden_state_is_caught() {
    let env = on_the_aliased_chain(StutteringSteps::default());
    let err = check_embodied(&env, &CheckOptions::default()).unwrap_err();
    assert!(
        matches!(err, ConformanceError::StepNotDeterministic { .. }),
        "{err}"
    );
}

/// The blocks task with a reward that is not a number on goals.
#[derive(Clone, Copy, Debug, Default)]
struct NanReward(BlocksTask);

impl World for NanReward {
    type State = Scene;
    type Action = PhysicalAction;
    fn reset<R: Rng + ?Sized>(&self, rng: &mut R) -> Scene {
        self.0.reset(rng)
    }
    fn step<R: Rng + ?Sized>(&self, s: &Scene, a: PhysicalAction, rng: &mut R) -> Scene {
        self.0.step(s, a, rng)
    }
    fn reward(&self, s: &Scene) -> f64 {
        if s.holds_green() {
            f64::NAN
        } else {
            0.0
        }
    }
    fn is_goal(&self, s: &Scene) -> bool {
        self.0.is_goal(s)
    }
}

#[test]
fn a_non_finite_reward_is_caught() {
    // Green is clear and the action marker is on it: grasp enters the goal.
    let mut env = Embodied::new(
        NanReward::default(),
        Figure3::default(),
        "g r".parse().unwrap(),
    );
    env.restore(&Bindings {
        action: Object::Block(BlockId(0)),
        attention: Object::Table,
    });
    let err = check_embodied(&env, &CheckOptions::default()).unwrap_err();
    assert!(
        matches!(err, ConformanceError::RewardNotFinite { ref reward, .. } if reward.is_nan()),
        "{err}"
    );
}

// ---------------------------------------------------------------------------------------------
// Broken sensory-motor systems, each a Figure 3 system with one fault.

/// Which fault a [`Faulty`] system has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Fault {
    /// attention-to-red also grasps at the attention marker.
    PerceptualGrasp,
    /// perceive flips a bit on every other call.
    FlickeringPerception,
    /// attention-to-table binds the attention marker to a block that does not exist.
    DanglingBinding,
    /// n_actions claims one action more than n_overt + n_perceptual.
    MiscountedActions,
    /// Two actions share a name.
    DuplicateName,
    /// motor alternates between grasp and place for the grasp action.
    RestlessMotor,
}

#[derive(Clone, Debug)]
struct Faulty {
    inner: Figure3,
    fault: Fault,
    calls: Cell<u32>,
}

impl Faulty {
    fn new(fault: Fault) -> Self {
        Self {
            inner: Figure3::default(),
            fault,
            calls: Cell::new(0),
        }
    }

    fn tick(&self) -> u32 {
        self.calls.set(self.calls.get() + 1);
        self.calls.get()
    }
}

impl SensoryMotor<Scene> for Faulty {
    type Config = Bindings;
    type External = PhysicalAction;

    fn n_overt(&self) -> usize {
        self.inner.n_overt()
    }
    fn n_perceptual(&self) -> usize {
        self.inner.n_perceptual()
    }
    fn n_actions(&self) -> usize {
        self.inner.n_actions() + usize::from(self.fault == Fault::MiscountedActions)
    }
    fn action_name(&self, action: InternalAction) -> &'static str {
        if self.fault == Fault::DuplicateName && action == Figure3Action::Place.internal() {
            return "grasp";
        }
        self.inner.action_name(action)
    }
    fn initial_config(&self, state: &Scene) -> Bindings {
        self.inner.initial_config(state)
    }
    fn perceive(&self, state: &Scene, config: &Bindings) -> InternalState {
        let s = self.inner.perceive(state, config);
        if self.fault == Fault::FlickeringPerception {
            InternalState(s.0 ^ (self.tick() & 1))
        } else {
            s
        }
    }
    fn configure(&self, state: &Scene, action: InternalAction, config: &Bindings) -> Bindings {
        if self.fault == Fault::DanglingBinding
            && action == Figure3Action::AttentionToTable.internal()
        {
            return Bindings {
                attention: Object::Block(BlockId(999)),
                ..*config
            };
        }
        self.inner.configure(state, action, config)
    }
    fn motor(&self, action: InternalAction, config: &Bindings) -> PhysicalAction {
        match self.fault {
            Fault::PerceptualGrasp if action == Figure3Action::AttentionToRed.internal() => {
                PhysicalAction::Grasp(config.attention)
            }
            Fault::RestlessMotor if action == Figure3Action::Grasp.internal() => {
                if self.tick() & 1 == 0 {
                    PhysicalAction::Place(config.action)
                } else {
                    PhysicalAction::Grasp(config.action)
                }
            }
            _ => self.inner.motor(action, config),
        }
    }
    fn configurations(&self, state: &Scene) -> Vec<Bindings> {
        self.inner.configurations(state)
    }
}

fn check_faulty(fault: Fault) -> ConformanceError {
    // "gr b": the red block (id 1) is clear; put the attention marker on it so a perceptual
    // grasp there would move it.
    let mut env = Embodied::new(
        BlocksTask::default(),
        Faulty::new(fault),
        "gr b".parse().unwrap(),
    );
    env.restore(&Bindings {
        action: Object::Table,
        attention: Object::Block(BlockId(1)),
    });
    match check_embodied(&env, &CheckOptions::default()) {
        Ok(report) => panic!("{fault:?} passed the check: {report:?}"),
        Err(e) => e,
    }
}

#[test]
fn a_perceptual_action_that_moves_a_block_is_caught() {
    let err = check_faulty(Fault::PerceptualGrasp);
    match &err {
        ConformanceError::PerceptualActionChangedWorld {
            index,
            name,
            before,
            after,
            ..
        } => {
            assert_eq!(*index, Figure3Action::AttentionToRed as usize);
            assert_eq!(name, "attention-to-red");
            assert_ne!(before, after);
        }
        other => panic!("wrong error: {other}"),
    }
    assert!(err.to_string().contains("changed the world"), "{err}");
}

#[test]
fn an_impure_perception_is_caught() {
    let err = check_faulty(Fault::FlickeringPerception);
    match err {
        ConformanceError::PerceiveNotPure { first, second, .. } => {
            assert_eq!(first ^ second, 1);
        }
        other => panic!("wrong error: {other}"),
    }
}

#[test]
fn a_binding_to_a_missing_block_is_caught() {
    let err = check_faulty(Fault::DanglingBinding);
    match &err {
        ConformanceError::ConfigNotEnumerated { config, origin, .. } => {
            assert!(config.contains("999"), "{err}");
            assert!(origin.contains("attention-to-table"), "{err}");
        }
        other => panic!("wrong error: {other}"),
    }
}

#[test]
fn a_miscounted_action_space_is_caught() {
    let err = check_faulty(Fault::MiscountedActions);
    assert_eq!(
        err,
        ConformanceError::ActionSpace {
            n_overt: 8,
            n_perceptual: 6,
            n_actions: 15,
            reason: "n_actions must be n_overt + n_perceptual",
        }
    );
}

#[test]
fn a_duplicate_action_name_is_caught() {
    let err = check_faulty(Fault::DuplicateName);
    assert_eq!(
        err,
        ConformanceError::ActionName {
            index: 1,
            name: "grasp".to_string(),
        }
    );
}

#[test]
fn an_impure_motor_function_is_caught() {
    let err = check_faulty(Fault::RestlessMotor);
    match err {
        ConformanceError::MotorNotPure { action, .. } => assert_eq!(action, 0),
        other => panic!("wrong error: {other}"),
    }
}
