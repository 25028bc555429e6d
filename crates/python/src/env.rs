//! The environments behind `deictic.BlocksEnv`, `deictic.ChainEnv` and `deictic.VectorEnv`: one
//! trial of the blocks task seen through Figure 3 (Section 2.3, Section 5) or of the chain of
//! Figure 5 (Section 3), with the paper's trial rules: a trial ends when the goal is entered
//! (terminated) or after `n_quit` overt actions (truncated); perceptual actions do not count toward
//! `n_quit` (Section 5: "after n_quit overt actions"), only toward the cap `max_actions` on all
//! internal actions, as in the learners (`deictic_learners`, docs/model.md sections 1.3, 1.4).
//!
//! Piles come from the runner's own code: `BlocksRun::new(config, run)` gives the generator
//! `run_rng(seed, run)` with the run's first pile already drawn, and each reset draws the next pile
//! as `BlocksRun::next_trial` does, so a seeded reset gives the piles of run `run` of the runner.

use deictic_blocks::{Object, Scene};
use deictic_experiments::config::{ExperimentConfig, TaskConfig};
use deictic_experiments::runner::{run_rng, BlocksRun};
use deictic_mdp::{Chain, ChainState};
use deictic_perception::{
    AliasedChain, Bindings, Embodied, Environment, Figure3, InternalAction, SensoryMotor,
};
use rand_pcg::Pcg64Mcg;

/// Number of Figure 3 internal actions (8 overt, 6 perceptual; Section 2.3).
pub const BLOCKS_ACTIONS: usize = 14;
/// Number of overt Figure 3 actions (indices 0..8).
pub const BLOCKS_OVERT: usize = 8;
/// Number of input bits of Figure 3 (Section 2.3).
pub const BITS: usize = 20;

/// What one internal action brought, with the trial's rules applied.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Step {
    /// The internal state after the action (`P(s, c)`).
    pub state: u32,
    /// The reward of the state entered (0 for a perceptual action).
    pub reward: f64,
    /// The goal was entered.
    pub terminated: bool,
    /// The trial was given up: `n_quit` overt actions, or `max_actions` actions in all, without
    /// the goal.
    pub truncated: bool,
    /// The action was overt.
    pub overt: bool,
}

/// The blocks task of one run, with the trial counters.
pub struct BlocksCore {
    config: ExperimentConfig,
    run: BlocksRun<()>,
    /// The block count of the largest pile the generator draws (the "full" observation's size).
    pub max_blocks: usize,
    overt_steps: u32,
    actions: u32,
}

/// The chain task, with the trial counters.
pub struct ChainCore {
    env: Embodied<Chain, AliasedChain>,
    rng: Pcg64Mcg,
    n_quit: u32,
    max_actions: u32,
    /// Non-goal states.
    pub length: u8,
    overt_steps: u32,
    actions: u32,
}

/// Either task.
pub enum Core {
    /// The blocks task.
    Blocks(Box<BlocksCore>),
    /// The chain.
    Chain(ChainCore),
}

impl BlocksCore {
    /// The environment of a checked blocks config, at the start of run 0 (before any reset).
    pub fn new(config: ExperimentConfig) -> Option<Self> {
        let run = BlocksRun::new(&config.clone().check().ok()?, 0)
            .ok()?
            .with_learner(());
        let TaskConfig::Blocks { generator, .. } = config.task else {
            return None;
        };
        Some(Self {
            config,
            run,
            max_blocks: generator.max_blocks(),
            overt_steps: 0,
            actions: 0,
        })
    }

    /// Starts a new trial. With a seed, the generator restarts as run `run` of master seed `seed`
    /// (`BlocksRun::new`), so the piles that follow are those of that run; without one, the next
    /// pile of the current generator. Returns the internal state.
    pub fn reset(&mut self, seed: Option<(u64, u32)>) -> u32 {
        if let Some((seed, run)) = seed {
            let mut config = self.config.clone();
            config.seed = seed;
            let config = config
                .check()
                .expect("a checked config with a seed of at most MAX_SEED (checked by the caller)");
            self.run = BlocksRun::new(&config, run)
                .expect("a blocks config")
                .with_learner(());
        }
        // The pile part of `BlocksRun::next_trial` (which also searches the optimal steps).
        self.run.env.reset(&mut self.run.rng);
        self.overt_steps = 0;
        self.actions = 0;
        self.run.env.observe().0
    }

    /// Executes internal action `action` (checked: `< 14`).
    pub fn step(&mut self, action: u8) -> Step {
        let mut fb = self.run.env.act(InternalAction(action), &mut self.run.rng);
        let overt = (action as usize) < BLOCKS_OVERT;
        if overt && fb.goal {
            // The payoff jitter of `[task.noise]` (Section 6.1), drawn after the world's slip and
            // tip as the runner draws it; nothing is drawn without jitter.
            fb.reward = self.run.rewards.jittered(fb.reward, &mut self.run.rng);
        }
        self.overt_steps += overt as u32;
        self.actions += 1;
        let terminated = overt && fb.goal;
        Step {
            state: self.run.env.observe().0,
            reward: fb.reward,
            terminated,
            truncated: !terminated
                && (self.overt_steps >= self.config.n_quit
                    || self.actions >= self.config.max_actions),
            overt,
        }
    }

    /// The world state.
    pub fn scene(&self) -> &Scene {
        self.run.env.state()
    }

    /// The marker bindings.
    pub fn bindings(&self) -> &Bindings {
        self.run.env.config()
    }

    /// The sensory-motor system.
    pub fn system(&self) -> &Figure3 {
        &self.run.sm
    }

    /// The config the environment was built from.
    pub fn config(&self) -> &ExperimentConfig {
        &self.config
    }

    /// Bit `a` set if internal action `a` would change the world state or a marker binding now
    /// (grasp: hand empty and the action marker on a clear block; place: a block held and the
    /// action marker on a clear object; a marker move: `I` gives other bindings, Section 2.3).
    pub fn effective_mask(&self) -> u16 {
        let scene = self.scene();
        let c = *self.bindings();
        let mut mask = 0u16;
        if scene.held().is_none()
            && matches!(c.action, Object::Block(_))
            && scene.is_clear(c.action)
        {
            mask |= 1;
        }
        if scene.held().is_some() && scene.is_clear(c.action) {
            mask |= 2;
        }
        for a in 2..BLOCKS_ACTIONS as u8 {
            if self.run.sm.configure(scene, InternalAction(a), &c) != c {
                mask |= 1 << a;
            }
        }
        mask
    }

    /// Overt actions and all actions taken in this trial.
    pub fn counts(&self) -> (u32, u32) {
        (self.overt_steps, self.actions)
    }
}

impl ChainCore {
    /// The environment of a checked chain config.
    pub fn new(config: &ExperimentConfig) -> Option<Self> {
        let TaskConfig::Chain {
            length,
            goal_reward,
            ..
        } = config.task
        else {
            return None;
        };
        // The aliasing of `runner::run_chain_run` (its look, `task.reveal`, is refused by
        // `env_config`).
        let perception = AliasedChain::merging(length, &config.task.chain_pairs()?);
        Some(Self {
            env: Embodied::new(Chain::new(length, goal_reward), perception, ChainState(0)),
            rng: run_rng(config.seed, 0),
            n_quit: config.n_quit,
            max_actions: config.max_actions,
            length,
            overt_steps: 0,
            actions: 0,
        })
    }

    /// Starts a new trial in s0 (the chain's start; the seed changes nothing, the world is
    /// deterministic). Returns the internal state.
    pub fn reset(&mut self, seed: Option<(u64, u32)>) -> u32 {
        if let Some((seed, run)) = seed {
            self.rng = run_rng(seed, run);
        }
        self.env.reset(&mut self.rng);
        self.overt_steps = 0;
        self.actions = 0;
        self.env.observe().0
    }

    /// Executes a_l (0) or a_r (1).
    pub fn step(&mut self, action: u8) -> Step {
        let fb = self.env.act(InternalAction(action), &mut self.rng);
        self.overt_steps += 1;
        self.actions += 1;
        Step {
            state: self.env.observe().0,
            reward: fb.reward,
            terminated: fb.goal,
            truncated: !fb.goal
                && (self.overt_steps >= self.n_quit || self.actions >= self.max_actions),
            overt: true,
        }
    }

    /// The world state's index (`length` is the goal g).
    pub fn world_state(&self) -> u8 {
        self.env.state().0
    }

    /// Bit `a` set if action `a` would change the world state (a_l in s0 does not).
    pub fn effective_mask(&self) -> u16 {
        let s = self.world_state();
        if s >= self.length {
            0
        } else if s == 0 {
            0b10
        } else {
            0b11
        }
    }

    /// Overt actions and all actions taken in this trial.
    pub fn counts(&self) -> (u32, u32) {
        (self.overt_steps, self.actions)
    }
}

impl Core {
    /// Number of internal actions.
    pub fn n_actions(&self) -> usize {
        match self {
            Core::Blocks(_) => BLOCKS_ACTIONS,
            Core::Chain(_) => 2,
        }
    }

    /// Starts a new trial (see [`BlocksCore::reset`]).
    pub fn reset(&mut self, seed: Option<(u64, u32)>) -> u32 {
        match self {
            Core::Blocks(b) => b.reset(seed),
            Core::Chain(c) => c.reset(seed),
        }
    }

    /// Executes an internal action (checked by the caller).
    #[inline]
    pub fn step(&mut self, action: u8) -> Step {
        match self {
            Core::Blocks(b) => b.step(action),
            Core::Chain(c) => c.step(action),
        }
    }

    /// See [`BlocksCore::effective_mask`].
    pub fn effective_mask(&self) -> u16 {
        match self {
            Core::Blocks(b) => b.effective_mask(),
            Core::Chain(c) => c.effective_mask(),
        }
    }

    /// Overt actions and all actions taken in this trial.
    pub fn counts(&self) -> (u32, u32) {
        match self {
            Core::Blocks(b) => b.counts(),
            Core::Chain(c) => c.counts(),
        }
    }
}

/// Writes the 20 input bits of internal state `state`, bit 0 first, as 0/1 bytes.
#[inline]
pub fn write_bits(state: u32, out: &mut [u8]) {
    for (i, b) in out.iter_mut().enumerate().take(BITS) {
        *b = (state >> i & 1) as u8;
    }
}

/// The pile notation of a scene (what `deictic show` reads).
pub fn notation(scene: &Scene) -> String {
    scene.to_string()
}

/// A marker's place in the "full" observation: `[0, 0]` the table, `[1, 0]` the held block,
/// `[2 + stack, height]` a block in a stack.
pub fn marker_place(scene: &Scene, object: Object) -> [u16; 2] {
    match object {
        Object::Table => [0, 0],
        Object::Block(b) => match scene.position(b) {
            Some((stack, height)) => [2 + stack as u16, height as u16],
            None => [1, 0],
        },
    }
}

/// The drawing of `deictic show` (the one place that names the view module).
pub fn draw(scene: &Scene, bindings: &Bindings) -> String {
    deictic_perception::view::draw_scene(scene, bindings)
}
