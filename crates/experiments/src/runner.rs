//! The experiment runner: runs × trials, one seeded generator per run derived from the master seed
//! and the run index, runs in parallel (rayon) with results collected in run order, so the output
//! is the same bits for any thread count.
//!
//! The learner sees only `Environment`; the runner wraps it in [`ClassLog`] to label each overt
//! step with the difficulty class of the world state, which the learner never sees, and to add
//! the task's payoff jitter and teacher ([`crate::shaping`]) to the rewards.

use crate::compiled::CompiledEnv;
use crate::config::{Experiment, ExperimentConfig, LearnerConfig, TaskConfig};
use crate::full_state::{FullState, FullStateIds, SeesWorld};
pub use crate::labels::{has_labels, DecisionLabels, MAX_LABELLED_BLOCKS};
use crate::records::{EvaluationRecord, TrialRecord};
use crate::shaping::RewardRule;
use deictic_blocks::generate::PileDraw;
use deictic_blocks::{BlocksTask, DifficultyClass, Goal, Scene};
use deictic_learners::table::{max_of, StateHasher};
use deictic_learners::{
    Learner, Lion, OvertSarsa, ParamError, QLearner, QTable, RandomAgent, SarsaLambda, TrialLimits,
    TrialMode, TrialReport, UtileSuffixMemory, VarianceSubtraction, WindowedQ,
};
use deictic_mdp::{Chain, ChainState};
use deictic_perception::plan::inert_outlier_stacks;
use deictic_perception::{
    green_task_plan, optimal_plan, AliasedChain, Embodied, Environment, Feedback, Figure3,
    Figure3Config, InternalAction, RevealingChain, SensoryMotor,
};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;
use std::collections::HashMap;
use std::hash::BuildHasherDefault;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, OnceLock, RwLock};

/// A runner function for one task kind was given an experiment of the other kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("task.kind: {function} runs a {wanted} task, but this experiment's task is a {got} task")]
pub struct WrongTask {
    /// The function called.
    pub function: &'static str,
    /// The task kind it runs (`blocks` or `chain`).
    pub wanted: &'static str,
    /// The experiment's task kind.
    pub got: &'static str,
}

impl WrongTask {
    fn new(function: &'static str, wanted: &'static str, task: &TaskConfig) -> Self {
        let got = match task {
            TaskConfig::Blocks { .. } => "blocks",
            TaskConfig::Chain { .. } => "chain",
        };
        Self {
            function,
            wanted,
            got,
        }
    }
}

/// The generator of run `run` under master seed `seed` (SplitMix64 of both, then PCG).
pub fn run_rng(seed: u64, run: u32) -> Pcg64Mcg {
    let mut z = seed ^ (run as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    Pcg64Mcg::seed_from_u64(z)
}

/// The generator of run `run`'s greedy evaluation trials (`[evaluation]`): [`run_rng`] of the
/// master seed XOR [`EVALUATION_SALT`], so evaluation draws nothing from the run's own generator
/// and the learning trials are the same bits with or without evaluation.
pub fn evaluation_rng(seed: u64, run: u32) -> Pcg64Mcg {
    run_rng(seed ^ EVALUATION_SALT, run)
}

/// What [`evaluation_rng`] XORs into the master seed: the ASCII bytes of "evaluate".
pub const EVALUATION_SALT: u64 = u64::from_be_bytes(*b"evaluate");

/// The records of one blocks run: its learning trials (`trials.csv`) and its greedy evaluation
/// trials (`evaluation.csv`, empty without `[evaluation]`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BlocksRecords {
    /// One record per learning trial, in trial order.
    pub trials: Vec<TrialRecord>,
    /// One record per evaluation trial, in order of `after`, then `trial`.
    pub evaluation: Vec<EvaluationRecord>,
}

/// Any of the learners, dispatched statically.
#[derive(Clone, Debug)]
pub enum AnyLearner {
    /// The lion algorithm.
    Lion(Lion),
    /// Plain Q-learning.
    PlainQ(QLearner),
    /// Variance subtraction (boxed: it holds two tables).
    Variance(Box<VarianceSubtraction>),
    /// The random agent.
    Random(RandomAgent),
    /// Sarsa(λ) with replacing traces (beyond the paper).
    SarsaLambda(SarsaLambda),
    /// Sarsa(λ) in the overt/perceptual architecture (beyond the paper).
    SarsaLambdaOvert(OvertSarsa),
    /// Windowed Q (beyond the paper; boxed: it holds a table and the window ids).
    WindowedQ(Box<WindowedQ>),
    /// Plain Q on the full state: the runner hands it a [`FullState`] view of the environment
    /// (beyond the paper).
    FullStateQ(QLearner),
    /// Utile Suffix Memory (beyond the paper; boxed: it holds its tree and instances).
    Usm(Box<UtileSuffixMemory>),
}

impl AnyLearner {
    /// Builds the learner of a config for the given action counts; a parameter out of its
    /// range is a [`ParamError`] naming it (an [`Experiment`]'s learner never is).
    pub fn new(
        config: &LearnerConfig,
        n_overt: usize,
        n_perceptual: usize,
    ) -> Result<Self, ParamError> {
        Ok(match *config {
            LearnerConfig::Lion(p) => AnyLearner::Lion(Lion::new(p, n_overt, n_perceptual)?),
            LearnerConfig::PlainQ(p) => {
                AnyLearner::PlainQ(QLearner::new(p, n_overt, n_perceptual)?)
            }
            LearnerConfig::VarianceSubtraction(p) => AnyLearner::Variance(Box::new(
                VarianceSubtraction::new(p, n_overt, n_perceptual)?,
            )),
            LearnerConfig::Random => AnyLearner::Random(RandomAgent),
            LearnerConfig::SarsaLambda(p) => {
                AnyLearner::SarsaLambda(SarsaLambda::new(p, n_overt, n_perceptual)?)
            }
            LearnerConfig::SarsaLambdaOvert(p) => {
                AnyLearner::SarsaLambdaOvert(OvertSarsa::new(p, n_overt, n_perceptual)?)
            }
            LearnerConfig::WindowedQ(p) => {
                AnyLearner::WindowedQ(Box::new(WindowedQ::new(p, n_overt, n_perceptual)?))
            }
            LearnerConfig::FullStateQ(p) => {
                AnyLearner::FullStateQ(QLearner::new(p, n_overt, n_perceptual)?)
            }
            LearnerConfig::Usm(p) => {
                AnyLearner::Usm(Box::new(UtileSuffixMemory::new(p, n_overt, n_perceptual)?))
            }
        })
    }
}

impl Learner for AnyLearner {
    fn run_trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: TrialLimits,
        rng: &mut R,
        report: &mut TrialReport,
        mode: TrialMode,
    ) {
        match self {
            AnyLearner::Lion(l) => l.run_trial(env, limits, rng, report, mode),
            AnyLearner::PlainQ(l) => l.run_trial(env, limits, rng, report, mode),
            AnyLearner::Variance(l) => l.run_trial(env, limits, rng, report, mode),
            AnyLearner::Random(l) => l.run_trial(env, limits, rng, report, mode),
            AnyLearner::SarsaLambda(l) => l.run_trial(env, limits, rng, report, mode),
            AnyLearner::SarsaLambdaOvert(l) => l.run_trial(env, limits, rng, report, mode),
            AnyLearner::WindowedQ(l) => l.run_trial(env, limits, rng, report, mode),
            AnyLearner::FullStateQ(l) => l.run_trial(env, limits, rng, report, mode),
            AnyLearner::Usm(l) => l.run_trial(env, limits, rng, report, mode),
        }
    }

    fn table(&self) -> Option<&QTable> {
        match self {
            AnyLearner::Lion(l) => l.table(),
            AnyLearner::PlainQ(l) => l.table(),
            AnyLearner::Variance(l) => l.table(),
            AnyLearner::Random(l) => l.table(),
            AnyLearner::SarsaLambda(l) => l.table(),
            AnyLearner::SarsaLambdaOvert(l) => l.table(),
            AnyLearner::WindowedQ(l) => l.table(),
            AnyLearner::FullStateQ(l) => l.table(),
            AnyLearner::Usm(l) => l.table(),
        }
    }

    fn values_after(&self, history: &[u32]) -> Option<Vec<f64>> {
        match self {
            AnyLearner::Lion(l) => l.values_after(history),
            AnyLearner::PlainQ(l) => l.values_after(history),
            AnyLearner::Variance(l) => l.values_after(history),
            AnyLearner::Random(l) => l.values_after(history),
            AnyLearner::SarsaLambda(l) => l.values_after(history),
            AnyLearner::SarsaLambdaOvert(l) => l.values_after(history),
            AnyLearner::WindowedQ(l) => l.values_after(history),
            AnyLearner::FullStateQ(l) => l.values_after(history),
            AnyLearner::Usm(l) => l.values_after(history),
        }
    }
}

/// The blocks environment of the experiments.
pub type BlocksEnv = Embodied<BlocksTask, Figure3>;

/// Wraps the blocks environment and records, before each overt action, the difficulty class of the
/// world state (and, optionally, the state itself), so updates can be labelled after the trial.
/// With a [`RewardRule`] ([`ClassLog::with_rewards`]) it also jitters the goal's payoff and adds
/// the teacher's shaping to the reward of each overt step.
pub struct ClassLog<'a> {
    env: &'a mut BlocksEnv,
    /// Difficulty class of the world state before each overt action of the trial, in order.
    pub classes: Vec<DifficultyClass>,
    /// World states before each overt action, when `keep_states` is set.
    pub states: Vec<Scene>,
    keep_states: bool,
    rewards: Option<(&'a RewardRule, u32)>,
}

impl<'a> ClassLog<'a> {
    /// Starts a log for one trial.
    pub fn new(env: &'a mut BlocksEnv, keep_states: bool) -> Self {
        Self {
            env,
            classes: Vec::with_capacity(64),
            states: Vec::new(),
            keep_states,
            rewards: None,
        }
    }

    /// The same log applying `rule` to the rewards of trial `trial` (counted from 0, which decides
    /// whether the teacher speaks). A plain rule is not kept: the steps are then exactly those
    /// without one.
    pub fn with_rewards(mut self, rule: &'a RewardRule, trial: u32) -> Self {
        self.rewards = (!rule.is_plain()).then_some((rule, trial));
        self
    }

    /// The wrapped environment.
    pub fn inner(&self) -> &BlocksEnv {
        self.env
    }
}

impl Environment for ClassLog<'_> {
    type Snapshot = <BlocksEnv as Environment>::Snapshot;
    deictic_perception::delegate_environment!(env: all);
    fn act<R: Rng + ?Sized>(&mut self, action: InternalAction, rng: &mut R) -> Feedback {
        if action.index() < self.env.n_overt() {
            let class = class_of(self.env.world(), self.env.state());
            self.classes.push(class);
            if self.keep_states {
                self.states.push(self.env.state().clone());
            }
            if let Some((rule, trial)) = self.rewards {
                // Order of draws: the world's (slip, tip), then the jitter of a goal's payoff.
                let teacher = rule.teacher_in(trial);
                let before = teacher.map(|t| {
                    t.distances
                        .distance(self.env.state(), self.env.config().action)
                });
                let mut feedback = self.env.act(action, rng);
                if feedback.goal {
                    feedback.reward = rule.jittered(feedback.reward, rng);
                }
                if let (Some(t), Some(before)) = (teacher, before) {
                    let after = t
                        .distances
                        .distance(self.env.state(), self.env.config().action);
                    feedback.reward += t.shaping(before, after);
                }
                return feedback;
            }
        }
        self.env.act(action, rng)
    }
}

/// Memory budget of one optimal-steps search, in bytes.
pub const PLAN_MEMORY: usize = 256 << 20;

/// Largest number of (scene, bindings) nodes one optimal-steps search may keep for a pile of
/// `n_blocks` blocks: about [`PLAN_MEMORY`] at an estimated 200 + 64·n bytes per node (two copies
/// of a scene), between 1000 and 20 million. Beyond it the instance is recorded with optimal steps
/// 0, meaning "not computed" (docs/model.md).
pub fn plan_limit(n_blocks: usize) -> usize {
    (PLAN_MEMORY / (200 + 64 * n_blocks)).clamp(1000, 20_000_000)
}

/// Most piles kept in the optimal-steps memo (beyond it, new piles are solved but not kept).
pub const MEMO_CAPACITY: usize = 2_000_000;

type MemoKey = (Figure3Config, Goal, Vec<u8>);

/// Optimal steps of piles, memoized by (Figure 3 choices, goal, pile notation) and shared by every run
/// and thread of the process: the value is a pure function of the key, so sharing changes no
/// result, only how often the search runs.
static MEMO: OnceLock<RwLock<HashMap<MemoKey, u32, BuildHasherDefault<StateHasher>>>> =
    OnceLock::new();

/// The optimal steps of a start scene (0 if the search limit is hit), memoized process-wide.
///
/// Outlying blocks that cannot change the optimum are removed first
/// ([`deictic_perception::plan::without_inert_outliers`], docs/model.md section 7.1): the search
/// and the memo key are the reduced pile's, which gives the same number as the search on the
/// whole pile and lets the piles of `lion-outliers` share memo entries. The key is taken from the
/// whole pile ([`Scene::pile_key_without`]); the reduced pile is built only on a memo miss.
///
/// The search runs on the deterministic task ([`BlocksTask::deterministic`]): under slips and
/// tips the column stays the deterministic optimum (docs/model.md, "Quasi-deterministic worlds").
///
/// The paper's goal is searched by A* with the green task's lower bound
/// ([`green_task_plan`]); the other goals by breadth-first search ([`optimal_plan`]), which is
/// meant for the small piles those tasks run on.
pub fn optimal_steps(task: &BlocksTask, sm: &Figure3, scene: &Scene) -> u32 {
    let task = &task.deterministic();
    let paper = task.goal == Goal::HoldGreen;
    // The memo key is the reduced pile's; the reduced pile itself is built only to search it.
    let removed = paper
        .then(|| inert_outlier_stacks(&sm.config, scene))
        .flatten();
    let pile = match &removed {
        Some(removed) => scene.pile_key_without(|s| removed[s]),
        None => scene.pile_key(),
    };
    let memo = MEMO.get_or_init(|| RwLock::new(HashMap::default()));
    let key = (sm.config, task.goal, pile);
    if let Some(&s) = memo.read().expect("the memo is never poisoned").get(&key) {
        return s;
    }
    let reduced = removed.map(|removed| scene.without_stacks(|s| removed[s]));
    let scene = reduced.as_ref().unwrap_or(scene);
    let limit = plan_limit(scene.n_blocks());
    let plan = if paper {
        green_task_plan(task, sm, scene, limit)
    } else {
        optimal_plan(task, sm, scene, limit)
    };
    let s = plan.map_or(0, |p| p.steps() as u32);
    let mut m = memo.write().expect("the memo is never poisoned");
    if m.len() < MEMO_CAPACITY {
        m.insert(key, s);
    }
    s
}

/// Everything one run of a blocks experiment starts from: its generator, the task, the Figure 3
/// system, the environment on the run's first pile, a fresh learner (the config's, or one of the
/// caller's own, [`BlocksRun::with_learner`]) and the trial limits.
pub struct BlocksRun<L = AnyLearner> {
    /// The run's generator (`run_rng(seed, run)`), already used for the first pile.
    pub rng: Pcg64Mcg,
    /// The task.
    pub task: BlocksTask,
    /// The sensory-motor system.
    pub sm: Figure3,
    /// The environment.
    pub env: BlocksEnv,
    /// The learner, untrained.
    pub learner: L,
    /// n_quit and max_actions.
    pub limits: TrialLimits,
    /// The payoff jitter and teacher of the task, for [`ClassLog::with_rewards`].
    pub rewards: RewardRule,
    /// The compiled world the trials step through instead of `env`, if any
    /// ([`BlocksRun::compiled`]).
    compiled: Option<CompiledEnv>,
    /// The classes of the last trial's overt steps on the direct path (a buffer kept between
    /// trials).
    classes: Vec<DifficultyClass>,
    /// The pile drawn for the compiled world's trials (a buffer kept between trials).
    draw: PileDraw,
}

impl BlocksRun {
    /// The start of run `run` of a blocks experiment.
    pub fn new(config: &Experiment, run: u32) -> Result<Self, WrongTask> {
        let TaskConfig::Blocks {
            generator,
            goal,
            perception,
            goal_reward,
            noise,
            ..
        } = config.task
        else {
            return Err(WrongTask::new("BlocksRun::new", "blocks", &config.task));
        };
        let mut rng = run_rng(config.seed, run);
        let task = BlocksTask {
            generator,
            goal,
            goal_reward,
            failures: noise.failures(),
        };
        let sm = Figure3::new(perception);
        let first = task.draw_start(&mut rng);
        Ok(Self {
            rng,
            task,
            sm,
            env: Embodied::new(task, sm, first),
            learner: AnyLearner::new(&config.learner, 8, 6)
                .expect("an Experiment's learner parameters are checked"),
            limits: TrialLimits {
                n_quit: config.n_quit,
                max_actions: config.max_actions,
            },
            rewards: RewardRule::for_task(&config.task)
                .expect("an Experiment's teacher is checked to have enumerable piles"),
            compiled: None,
            classes: Vec::new(),
            draw: PileDraw::default(),
        })
    }

    /// Attaches `labels` to an oracle lion (a lion whose `oracle` is not off); any other learner
    /// is left as it is. Without `labels`, an oracle lion gets the labels of `config`'s task,
    /// computed here ([`DecisionLabels::for_task`]; `ExperimentConfig::check` makes sure an oracle
    /// lion's task has them, and a task without them gives the empty labels, which know no state).
    pub fn with_labels(mut self, config: &Experiment, labels: Option<&DecisionLabels>) -> Self {
        if let AnyLearner::Lion(lion) = &self.learner {
            if !lion.params().oracle.is_off() {
                let labels = match labels {
                    Some(l) => l.clone(),
                    None => DecisionLabels::for_task(&config.task).unwrap_or_default(),
                };
                self.learner = AnyLearner::Lion(lion.clone().with_oracle(Arc::new(labels)));
            }
        }
        self
    }
}

impl<L> BlocksRun<L> {
    /// The same run with another (untrained) learner.
    pub fn with_learner<M>(self, learner: M) -> BlocksRun<M> {
        BlocksRun {
            rng: self.rng,
            task: self.task,
            sm: self.sm,
            env: self.env,
            learner,
            limits: self.limits,
            rewards: self.rewards,
            compiled: self.compiled,
            classes: self.classes,
            draw: self.draw,
        }
    }

    /// The same run stepped through the experiment's compiled world
    /// ([`crate::compiled::for_experiment`]) when it has one: the same records, faster. The
    /// trials' world states are then not kept in `env`, which stays on the run's first pile
    /// (each trial's pile is drawn from the run's generator as before, but straight into the
    /// compiled world's start).
    pub fn compiled(mut self, config: &Experiment) -> Self {
        self.compiled = crate::compiled::for_experiment(config).map(|world| {
            let TaskConfig::Blocks { goal_reward, .. } = config.task else {
                unreachable!("a compiled world is a blocks task's");
            };
            CompiledEnv::new(world, goal_reward)
        });
        self
    }

    /// Starts the next trial: a new pile from the run's generator, markers at their start
    /// bindings. Returns the pile's difficulty class (most difficult if it has none, which a start
    /// pile never does) and its optimal steps ([`optimal_steps`]).
    pub fn next_trial(&mut self) -> (DifficultyClass, u32) {
        if let Some(c) = &mut self.compiled {
            let (task, sm) = (&self.task, &self.sm);
            return c.draw_trial(&task.generator, &mut self.rng, &mut self.draw, |pile| {
                optimal_steps(task, sm, pile)
            });
        }
        self.env.reset(&mut self.rng);
        class_and_optimum(&self.env, &self.task, &self.sm)
    }
}

/// Resets `env` to a new pile drawn with `rng`; returns its difficulty class and optimal steps.
fn start_trial(
    env: &mut BlocksEnv,
    rng: &mut Pcg64Mcg,
    task: &BlocksTask,
    sm: &Figure3,
) -> (DifficultyClass, u32) {
    env.reset(rng);
    class_and_optimum(env, task, sm)
}

/// The difficulty class of `env`'s pile (most difficult if it has none, which a start pile never
/// does) and its optimal steps.
fn class_and_optimum(env: &BlocksEnv, task: &BlocksTask, sm: &Figure3) -> (DifficultyClass, u32) {
    (
        class_of(task, env.state()),
        optimal_steps(task, sm, env.state()),
    )
}

/// The difficulty class of `scene` under the task's goal ([`deictic_blocks::Goal::class`]; for the
/// paper's goal the blocks above green), most difficult where it has none (a goal state, which no
/// overt step starts from).
#[inline]
fn class_of(task: &BlocksTask, scene: &Scene) -> DifficultyClass {
    task.goal
        .class(scene)
        .unwrap_or(DifficultyClass::MostDifficult)
}

impl<L: Learner> BlocksRun<L> {
    /// Plays trial `trial` (counted from 0), which [`BlocksRun::next_trial`] started, in `mode`, on
    /// the compiled world or the direct simulation (with the task's payoff jitter and teacher, and
    /// through the full-state view when `full_state` is given); returns the difficulty class of the
    /// world state before each overt step.
    pub(crate) fn play(
        &mut self,
        trial: u32,
        full_state: Option<&FullStateIds>,
        report: &mut TrialReport,
        mode: TrialMode,
    ) -> &[DifficultyClass] {
        if let (Some(env), None) = (&mut self.compiled, full_state) {
            self.learner
                .run_trial(env, self.limits, &mut self.rng, report, mode);
            return &env.classes;
        }
        let mut log = ClassLog::new(&mut self.env, false).with_rewards(&self.rewards, trial);
        log.classes = std::mem::take(&mut self.classes);
        log.classes.clear();
        play_trial(
            &mut self.learner,
            &mut log,
            full_state,
            self.limits,
            &mut self.rng,
            report,
            mode,
        );
        self.classes = log.classes;
        &self.classes
    }
}

/// Plays one trial of `learner` on `env` (the direct simulation), through the full-state view
/// when `full_state` is given (the full-state baseline, crate::full_state).
fn play_trial<L: Learner, E: Environment + SeesWorld>(
    learner: &mut L,
    env: &mut E,
    full_state: Option<&FullStateIds>,
    limits: TrialLimits,
    rng: &mut Pcg64Mcg,
    report: &mut TrialReport,
    mode: TrialMode,
) {
    match full_state {
        None => learner.run_trial(env, limits, rng, report, mode),
        Some(ids) => learner.run_trial(&mut FullState::new(env, ids), limits, rng, report, mode),
    }
}

/// Runs one blocks run: `config.trials` trials with one learner; lion decisions are labelled with
/// `labels` when given. `progress` is bumped per trial.
pub fn run_blocks_run(
    config: &Experiment,
    run: u32,
    labels: Option<&DecisionLabels>,
    progress: &AtomicU64,
) -> Result<Vec<TrialRecord>, WrongTask> {
    let never = AtomicBool::new(false);
    let records = run_blocks_run_until(config, run, labels, progress, &never)?;
    Ok(records.unwrap_or_default()) // `never` is never set, so the records are all there
}

/// [`run_blocks_run`] that checks `stop` before each trial and gives up (`Ok(None)`) once it is
/// set, so an interrupt does not wait for the rest of a long run.
pub fn run_blocks_run_until(
    config: &Experiment,
    run: u32,
    labels: Option<&DecisionLabels>,
    progress: &AtomicU64,
    stop: &AtomicBool,
) -> Result<Option<Vec<TrialRecord>>, WrongTask> {
    Ok(run_blocks_run_records(config, run, labels, progress, stop)?.map(|r| r.trials))
}

/// [`run_blocks_run_until`] with the run's evaluation trials too (`[evaluation]`): the records of
/// both CSVs. Returns `Ok(None)` if `stop` was set.
pub fn run_blocks_run_records(
    config: &Experiment,
    run: u32,
    labels: Option<&DecisionLabels>,
    progress: &AtomicU64,
    stop: &AtomicBool,
) -> Result<Option<BlocksRecords>, WrongTask> {
    let start = BlocksRun::new(config, run)?
        .with_labels(config, labels)
        .compiled(config);
    Ok(run_trials(config, run, start, labels, progress, stop))
}

/// [`run_blocks_run_until`] with a learner of the caller's own instead of `config.learner`: the
/// public entry point for learners written outside this toolkit (any [`Learner`]). The run's
/// generator, piles, limits and records are those `config` gives; `learner` should be untrained.
/// Returns `Ok(None)` if `stop` was set.
///
/// # Panics
///
/// If the learner breaks [`Learner::run_trial`]'s contract, which the records rest on: a
/// [`TrialReport`] whose `steps` differs from the overt actions it
/// took, or an update at an overt step the trial did not have; or acts after a goal (on a task the
/// compiled world runs, `crate::compiled`).
pub fn run_blocks_run_with<L: Learner>(
    config: &Experiment,
    run: u32,
    labels: Option<&DecisionLabels>,
    learner: L,
    progress: &AtomicU64,
    stop: &AtomicBool,
) -> Result<Option<Vec<TrialRecord>>, WrongTask> {
    let start = BlocksRun::new(config, run)?
        .with_learner(learner)
        .compiled(config);
    Ok(run_trials(config, run, start, labels, progress, stop).map(|r| r.trials))
}

/// The trials of one blocks run, with its evaluation trials (`[evaluation]`) after every
/// `every` learning trials.
fn run_trials<L: Learner>(
    config: &Experiment,
    run: u32,
    mut start: BlocksRun<L>,
    labels: Option<&DecisionLabels>,
    progress: &AtomicU64,
    stop: &AtomicBool,
) -> Option<BlocksRecords> {
    let mut report = TrialReport::default();
    // The full-state baseline sees the run's full-state ids instead of Figure 3's internal
    // states (crate::full_state); its decisions are not Figure 3 decisions, so they get no
    // consistency labels.
    let full_state = full_state_ids(config);
    let labels = labels.filter(|_| full_state.is_none());
    let mut records = Vec::with_capacity(config.trials as usize);
    let mut evaluation = Vec::new();
    // The evaluation trials' own generator and environment: nothing of the learning trials' is
    // touched (a greedy trial leaves the learner as it was), so those are the same bits.
    let mut eval = config.evaluation.map(|e| {
        let env = Embodied::new(start.task, start.sm, start.env.state().clone());
        (e, env, evaluation_rng(config.seed, run))
    });
    for trial in 0..config.trials {
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        let (class, optimal_steps) = start.next_trial();
        let classes = start.play(trial, full_state.as_ref(), &mut report, TrialMode::Learn);
        let mut rec = TrialRecord::of_trial(run, trial, class, optimal_steps, &report);
        // A learner's report must describe the trial it played (`Learner::run_trial`): the
        // records are built from it.
        assert_eq!(
            report.steps as usize,
            classes.len(),
            "the learner's TrialReport::steps is not the overt actions it took in the trial"
        );
        for u in &report.updates {
            let c = classes
                .get(u.step as usize)
                .unwrap_or_else(|| {
                    panic!(
                        "the learner reported an update at overt step {} of a trial of {} overt \
                         steps (UpdateEvent::step counts from 0)",
                        u.step,
                        classes.len()
                    )
                })
                .index();
            rec.updates[c] += 1;
            rec.overestimates[c] += (u.error < 0.0) as u32;
            rec.suppressions[c] += u.suppressed as u32;
            if let Some(ok) = labels.and_then(|l| l.is_consistent(u.state, u.action)) {
                rec.labelled[c] += 1;
                rec.inconsistent[c] += (!ok) as u32;
            }
        }
        records.push(rec);
        progress.fetch_add(1, Ordering::Relaxed);
        if let Some((e, env, rng)) = &mut eval {
            let after = trial + 1;
            if after % e.every == 0 {
                for t in 0..e.trials {
                    let (class, optimal_steps) = start_trial(env, rng, &start.task, &start.sm);
                    play_trial(
                        &mut start.learner,
                        env,
                        full_state.as_ref(),
                        start.limits,
                        rng,
                        &mut report,
                        TrialMode::Greedy,
                    );
                    evaluation.push(EvaluationRecord {
                        run,
                        after,
                        trial: t,
                        class,
                        steps: report.steps,
                        solved: report.solved,
                        optimal_steps,
                        perceptual_actions: report.perceptual_actions,
                    });
                }
            }
        }
    }
    Some(BlocksRecords {
        trials: records,
        evaluation,
    })
}

/// The full-state ids of one run when `config`'s learner sees the full state
/// (`kind = "full-state-q"`), else `None`.
pub fn full_state_ids(config: &Experiment) -> Option<FullStateIds> {
    matches!(config.learner, LearnerConfig::FullStateQ(_)).then(FullStateIds::new)
}

/// Runs the given runs of a blocks experiment on a pool of `threads` threads; records in run order.
///
/// # Example
///
/// Two short runs of the paper's lion (the `lion` experiment), one record per trial:
///
/// ```
/// use deictic_experiments::config::named;
/// use deictic_experiments::runner::run_blocks;
/// use std::sync::atomic::AtomicU64;
///
/// let mut config = named("lion").unwrap();
/// config.trials = 50;
/// let experiment = config.check().unwrap();
/// let records = run_blocks(&experiment, 0..2, 1, &AtomicU64::new(0)).unwrap();
/// assert_eq!(records.len(), 2 * 50);
/// assert!(records.iter().all(|r| r.steps <= 30), "n_quit = 30 overt steps a trial");
/// ```
pub fn run_blocks(
    config: &Experiment,
    runs: std::ops::Range<u32>,
    threads: usize,
    progress: &AtomicU64,
) -> Result<Vec<TrialRecord>, WrongTask> {
    if !matches!(config.task, TaskConfig::Blocks { .. }) {
        return Err(WrongTask::new("run_blocks", "blocks", &config.task));
    }
    let labels = DecisionLabels::for_task(&config.task);
    runs_in_parallel(runs, threads, |run| {
        run_blocks_run(config, run, labels.as_ref(), progress)
    })
}

/// [`run_blocks`] with learners of the caller's own: `make(run)` builds run `run`'s untrained
/// learner; everything else (piles, limits, labels, records, run order) is as in [`run_blocks`].
///
/// # Panics
///
/// As [`run_blocks_run_with`], if a learner breaks [`Learner::run_trial`]'s contract.
pub fn run_blocks_with<L, F>(
    config: &Experiment,
    runs: std::ops::Range<u32>,
    threads: usize,
    make: F,
    progress: &AtomicU64,
) -> Result<Vec<TrialRecord>, WrongTask>
where
    L: Learner,
    F: Fn(u32) -> L + Sync,
{
    if !matches!(config.task, TaskConfig::Blocks { .. }) {
        return Err(WrongTask::new("run_blocks_with", "blocks", &config.task));
    }
    let labels = DecisionLabels::for_task(&config.task);
    let never = AtomicBool::new(false);
    runs_in_parallel(runs, threads, |run| {
        let records =
            run_blocks_run_with(config, run, labels.as_ref(), make(run), progress, &never)?;
        Ok(records.unwrap_or_default()) // `never` is never set
    })
}

/// A pool of `threads` worker threads (at least one): the pool every parallel step of an
/// experiment runs on, so `--threads` bounds all of it.
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, rayon::ThreadPoolBuildError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
}

/// `run(r)` for every run on a pool of `threads` threads, concatenated in run order.
fn runs_in_parallel<T: Send>(
    runs: std::ops::Range<u32>,
    threads: usize,
    run: impl Fn(u32) -> Result<Vec<T>, WrongTask> + Sync,
) -> Result<Vec<T>, WrongTask> {
    // The caller's `compiled::with_direct` holds on the pool's threads too.
    let direct = crate::compiled::direct_here();
    thread_pool(threads).expect("a thread pool").install(|| {
        let per_run: Vec<Vec<T>> = runs
            .into_par_iter()
            .map(|r| crate::compiled::direct_if(direct, || run(r)))
            .collect::<Result<_, _>>()?;
        Ok(per_run.into_iter().flatten().collect())
    })
}

/// One row of `chain.csv`: a learner's estimates at the end of a run, or after a trial.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainRecord {
    /// Run index.
    pub run: u32,
    /// Trial index after which the values were read.
    pub trial: u32,
    /// Overt steps of that trial.
    pub steps: u32,
    /// V_I of each internal state along the optimal trajectory t = 0..length−1.
    pub values: Vec<f64>,
    /// Greedy action at each internal state along the trajectory (0 = a_l, 1 = a_r).
    pub greedy: Vec<u8>,
}

/// Runs one run of a chain experiment: one record per trial.
pub fn run_chain_run(
    config: &Experiment,
    run: u32,
    progress: &AtomicU64,
) -> Result<Vec<ChainRecord>, WrongTask> {
    let never = AtomicBool::new(false);
    Ok(run_chain_run_until(config, run, progress, &never)?.unwrap_or_default())
}

/// [`run_chain_run`] that checks `stop` before each trial and gives up (`Ok(None)`) once it is
/// set.
///
/// Every learner kind but the random agent runs (the config refuses it): on the chain seen
/// through [`RevealingChain`] (the config's aliased pairs, and the look action with `reveal`),
/// with 2 overt actions and 0 or 1 perceptual ones. The full-state baseline sees the chain with
/// no pair merged. After each trial the record reads the learner's values along the optimal
/// trajectory ([`ChainTrajectory`], docs/model.md section 8b).
pub fn run_chain_run_until(
    config: &Experiment,
    run: u32,
    progress: &AtomicU64,
    stop: &AtomicBool,
) -> Result<Option<Vec<ChainRecord>>, WrongTask> {
    let TaskConfig::Chain {
        length,
        goal_reward,
        fixed_policy,
        ..
    } = config.task
    else {
        return Err(WrongTask::new("run_chain_run", "chain", &config.task));
    };
    let limits = TrialLimits {
        n_quit: config.n_quit,
        max_actions: config.max_actions,
    };
    let mut rng = run_rng(config.seed, run);
    let perception = chain_perception(config).expect("a chain task");
    let mut env = Embodied::new(
        Chain::new(length, goal_reward),
        perception.clone(),
        ChainState(0),
    );
    let n_perceptual = perception.n_perceptual();
    let mut learner = AnyLearner::new(&config.learner, 2, n_perceptual)
        .expect("an Experiment's learner parameters are checked");
    if fixed_policy {
        let AnyLearner::PlainQ(q) = learner else {
            unreachable!("ExperimentConfig::check holds only plain Q's policy fixed");
        };
        learner = AnyLearner::PlainQ(q.with_fixed_action(InternalAction(1)));
    }
    let trajectory = ChainTrajectory::new(&perception, length);
    let mut report = TrialReport::default();
    let mut out = Vec::with_capacity(config.trials as usize);
    for trial in 0..config.trials {
        if stop.load(Ordering::Relaxed) {
            return Ok(None);
        }
        env.reset(&mut rng);
        learner.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
        let (values, greedy) = trajectory.read(&learner, fixed_policy);
        out.push(ChainRecord {
            run,
            trial,
            steps: report.steps,
            values,
            greedy,
        });
        progress.fetch_add(1, Ordering::Relaxed);
    }
    Ok(Some(out))
}

/// The sensory-motor system of a chain experiment: the chain seen through its aliased pairs
/// (none for the full-state baseline, which sees the world state), with the look action when
/// `reveal`; `None` for a blocks task.
pub fn chain_perception(config: &ExperimentConfig) -> Option<RevealingChain> {
    let TaskConfig::Chain { length, reveal, .. } = config.task else {
        return None;
    };
    let pairs = config.task.chain_pairs()?;
    let aliased = if matches!(config.learner, LearnerConfig::FullStateQ(_)) {
        AliasedChain::identity(length)
    } else {
        AliasedChain::merging(length, &pairs)
    };
    Some(RevealingChain::new(aliased, reveal))
}

/// The histories a chain record reads the learner at (docs/model.md section 8b): the trial that
/// starts in s0 and takes a_r in every state, looking once in each state before it when the
/// perception has the look action. For each trajectory step t = 0..length−1 it holds one history
/// per view of s_t: the one ending in the aliased view `x_t` and, with look, the one ending in
/// the revealed view `y_t` after it. Histories are `[x_0, a_0, x_1, …]` as in
/// [`Learner::values_after`].
#[derive(Clone, Debug)]
pub struct ChainTrajectory {
    /// Per trajectory step, the histories of its views.
    views: Vec<Vec<Vec<u32>>>,
}

impl ChainTrajectory {
    /// The trajectory of a chain of `length` non-goal states seen through `perception`.
    pub fn new(perception: &RevealingChain, length: u8) -> Self {
        let right = 1;
        let mut prefix: Vec<u32> = Vec::new();
        let mut views = Vec::with_capacity(length as usize);
        for k in 0..length {
            let state = ChainState(k);
            let seen = perception.views(&state);
            prefix.push(seen[0].0);
            let mut of_step = vec![prefix.clone()];
            if let (Some(look), Some(revealed)) = (perception.look(), seen.get(1)) {
                prefix.extend([look.0 as u32, revealed.0]);
                of_step.push(prefix.clone());
            }
            views.push(of_step);
            prefix.push(right);
        }
        Self { views }
    }

    /// The histories of step `t`'s views (aliased first).
    pub fn views(&self, t: usize) -> &[Vec<u32>] {
        &self.views[t]
    }

    /// The record's `values` and `greedy` columns for `learner`: at each step t, the largest
    /// value of a view of s_t, a view's value being the largest action value over the overt
    /// actions (Q(·, a_r) when the policy is held at a_r); and the greedy action, a_r (1) if the
    /// largest Q(·, a_r) over the views is at least the largest Q(·, a_l), else a_l (0). With one
    /// view (no look) these are plain Q's V(x) and greedy action of the paper's chain. A learner
    /// with no action values gets NaN and 0 (the config refuses the one such learner).
    pub fn read<L: Learner>(&self, learner: &L, fixed_policy: bool) -> (Vec<f64>, Vec<u8>) {
        let mut values = Vec::with_capacity(self.views.len());
        let mut greedy = Vec::with_capacity(self.views.len());
        for of_step in &self.views {
            let mut best = f64::NEG_INFINITY;
            let (mut left, mut right) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
            let mut any = false;
            for history in of_step {
                let Some(q) = learner.values_after(history) else {
                    continue;
                };
                any = true;
                let v = if fixed_policy { q[1] } else { max_of(&q[..2]) };
                best = max_of(&[best, v]);
                left = max_of(&[left, q[0]]);
                right = max_of(&[right, q[1]]);
            }
            values.push(if any { best } else { f64::NAN });
            greedy.push((any && right >= left) as u8);
        }
        (values, greedy)
    }
}

/// Runs the given runs of a chain experiment on `threads` threads; records in run order.
pub fn run_chain(
    config: &Experiment,
    runs: std::ops::Range<u32>,
    threads: usize,
    progress: &AtomicU64,
) -> Result<Vec<ChainRecord>, WrongTask> {
    if !matches!(config.task, TaskConfig::Chain { .. }) {
        return Err(WrongTask::new("run_chain", "chain", &config.task));
    }
    runs_in_parallel(runs, threads, |run| run_chain_run(config, run, progress))
}
