//! Experiment configurations: the named experiments (README, "The CLI") and TOML files with the
//! same fields. A config is checked once, at the boundary ([`ExperimentConfig::check`]); each bad
//! value gets a [`ConfigError`] naming the field, the value and the allowed range. TOML that does
//! not deserialize (wrong type, out-of-range integer, unknown field or variant) is also reported by
//! the field's full path, e.g. `task.generator.n_blocks`, and a field the config would silently
//! ignore (a parameter under `kind = "random"`) is refused. docs/reliability.md tabulates every
//! range.
//!
//! This module does not run anything and does no file IO.

use deictic_blocks::{FailureModel, Goal, PileGenerator};
use deictic_learners::{
    Cycle, Exploration, LionParams, OvertSarsaParams, ParamError, PlainQParams, SarsaLambdaParams,
    Suppression, UsmParams, VarianceParams, WindowedQParams,
};
use deictic_perception::Figure3Config;
use serde::{Deserialize, Serialize};

/// A bad configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A field outside its range.
    #[error("{field} = {value}: {allowed}")]
    Field {
        /// The field's path, e.g. `learner.alpha`.
        field: String,
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The TOML text could not be read as a config (syntax, unknown field, wrong type).
    #[error("{0}")]
    Toml(String),
    /// No experiment has this name.
    #[error("unknown experiment {0:?}; known experiments: {1}")]
    UnknownName(String, String),
}

/// Most runs of one experiment.
pub const MAX_RUNS: u32 = 1_000_000;
/// Most trials per run.
pub const MAX_TRIALS: u32 = 10_000_000;
/// Most trials of one experiment in all (runs × trials). The runner holds one run's records at a
/// time, not the experiment's, but the data file holds them all (about 62 bytes a blocks trial in
/// `trials.csv`: 0.6 GB at this bound), and so do the evaluation records while the folder is
/// assembled and the arrays Python's `deictic.run` returns; this keeps those to a few GB. The
/// paper's experiments have 200 000 (lion-long 1 000 000).
pub const MAX_TOTAL_TRIALS: u64 = 10_000_000;
/// Largest master seed: TOML integers are signed 64-bit, and `config.toml` must hold the seed.
pub const MAX_SEED: u64 = i64::MAX as u64;
/// Largest `n_quit`.
pub const MAX_N_QUIT: u32 = 1_000_000;
/// Largest `max_actions`.
pub const MAX_ACTIONS: u32 = 100_000_000;
/// Most blocks in a drawn pile (core pile plus outliers).
pub const MAX_PILE_BLOCKS: u32 = 10_000;
/// Largest goal reward. With |initial value| bounded too, every action value stays below
/// `max(|initial|, reward / (1 − γ)) < 1e29` for any γ < 1, so no value or error overflows.
pub const MAX_GOAL_REWARD: f64 = 1e12;
/// Largest |initial action value| (see [`MAX_GOAL_REWARD`]).
pub const MAX_ABS_INITIAL_VALUE: f64 = 1e12;
/// Most greedy trials per evaluation ([`EvaluationConfig::trials`]).
pub const MAX_EVALUATION_TRIALS: u32 = 100_000;
/// Longest experiment name (it names the result folder).
pub const MAX_NAME_LEN: usize = 100;
/// Shortest chain: the aliasing merges s2 and s5.
pub const MIN_CHAIN_LENGTH: u8 = 6;

fn field(field: &str, value: impl ToString, allowed: &str) -> ConfigError {
    ConfigError::Field {
        field: field.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// Checks that the count `value` of field `name` is in `1..=max` (the error says "must be in
/// 1..=max").
fn count_in(name: &str, value: u32, max: u32) -> Result<(), ConfigError> {
    if value == 0 || value > max {
        return Err(field(name, value, &format!("must be in 1..={max}")));
    }
    Ok(())
}

/// The learner of an experiment, with its parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum LearnerConfig {
    /// The lion algorithm (Figure 7).
    Lion(LionParams),
    /// Plain 1-step Q-learning over all internal actions (Figure 2).
    PlainQ(PlainQParams),
    /// Variance subtraction (Section 4.3).
    VarianceSubtraction(VarianceParams),
    /// Uniform overt actions.
    Random,
    /// Beyond the paper: Sarsa(λ) with replacing traces over all internal actions (Loch & Singh
    /// 1998).
    SarsaLambda(SarsaLambdaParams),
    /// Beyond the paper: Sarsa(λ) with replacing traces in the overt/perceptual architecture of
    /// Figure 7 (the lion's perceptual cycle and policy decision, no suppression).
    SarsaLambdaOvert(OvertSarsaParams),
    /// Beyond the paper: Q-learning over the last k internal states and actions (Lin & Mitchell
    /// 1992).
    WindowedQ(WindowedQParams),
    /// Beyond the paper: plain Q-learning on the full state (world state and marker bindings,
    /// fully observed), the baseline without aliasing (crate::full_state).
    FullStateQ(PlainQParams),
    /// Beyond the paper: Utile Suffix Memory over all internal actions (McCallum 1995).
    Usm(UsmParams),
}

impl LearnerConfig {
    /// The `kind` written in TOML: `lion`, `plain-q`, `variance-subtraction`, `random`,
    /// `sarsa-lambda`, `sarsa-lambda-overt`, `windowed-q`, `full-state-q` or `usm`.
    pub fn kind(&self) -> &'static str {
        match self {
            LearnerConfig::Lion(_) => "lion",
            LearnerConfig::PlainQ(_) => "plain-q",
            LearnerConfig::VarianceSubtraction(_) => "variance-subtraction",
            LearnerConfig::Random => "random",
            LearnerConfig::SarsaLambda(_) => "sarsa-lambda",
            LearnerConfig::SarsaLambdaOvert(_) => "sarsa-lambda-overt",
            LearnerConfig::WindowedQ(_) => "windowed-q",
            LearnerConfig::FullStateQ(_) => "full-state-q",
            LearnerConfig::Usm(_) => "usm",
        }
    }

    /// The discount γ of the learner; `None` for the random agent, which has none.
    pub fn gamma(&self) -> Option<f64> {
        match self {
            LearnerConfig::Lion(p) => Some(p.gamma),
            LearnerConfig::PlainQ(p) | LearnerConfig::FullStateQ(p) => Some(p.gamma),
            LearnerConfig::VarianceSubtraction(p) => Some(p.gamma),
            LearnerConfig::Random => None,
            LearnerConfig::SarsaLambda(p) => Some(p.gamma),
            LearnerConfig::SarsaLambdaOvert(p) => Some(p.gamma),
            LearnerConfig::WindowedQ(p) => Some(p.gamma),
            LearnerConfig::Usm(p) => Some(p.gamma),
        }
    }
}

/// Whether a number is +0.0 exactly: the default of a noise or teacher field, left out of written
/// configs (a −0.0 is written, so that reading the config back gives the same bits).
fn is_zero(v: &f64) -> bool {
    v.to_bits() == 0
}

/// Whether a goal is the paper's (left out of a written config).
fn is_paper_goal(goal: &Goal) -> bool {
    *goal == Goal::HoldGreen
}

/// The Section 6.1 noise of the blocks task (`[task.noise]`, docs/model.md, "Quasi-deterministic
/// worlds" and "Minor payoff variation"). Every field defaults to 0 (off) and is left out of a
/// written config at 0; with all three 0 no random number is drawn for noise, so the records are
/// those of the deterministic task.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskNoise {
    /// ε, in [0, 1]: the probability that a grasp or a place slips (leaves the world unchanged;
    /// the step still counts).
    #[serde(skip_serializing_if = "is_zero")]
    pub slip: f64,
    /// ε', in [0, 1]: the probability that the stack a block was just placed on tips over, its
    /// blocks going to the table as single stacks to its right.
    #[serde(skip_serializing_if = "is_zero")]
    pub tip: f64,
    /// j, in [0, 1]: the goal pays `goal_reward × (1 + u)`, u uniform in [−j, j).
    #[serde(skip_serializing_if = "is_zero")]
    pub jitter: f64,
}

impl TaskNoise {
    /// Whether every field is +0.0 (the deterministic task; not written to a config).
    pub fn is_off(&self) -> bool {
        is_zero(&self.slip) && is_zero(&self.tip) && is_zero(&self.jitter)
    }

    /// The slips and tips, as the blocks world's failure model (the jitter is the runner's: a
    /// reward drawn from the run's generator, which `World::reward` does not take).
    pub fn failures(&self) -> FailureModel {
        FailureModel {
            slip: self.slip,
            tip: self.tip,
        }
    }
}

/// The external critic of Section 6.4, "Supervision" (`[task.teacher]`, docs/model.md,
/// "Supervision"): for the first `trials` trials of each run, every overt step earns `+reward`
/// if it shortens the optimal distance to the goal and `−reward` if it lengthens it; then it is
/// silent. Off (left out of a written config) when both fields are 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TeacherConfig {
    /// K: the teacher speaks in trials 0..K of each run (0: never).
    pub trials: u32,
    /// h, finite, ≥ 0 and at most the largest goal reward: the shaping reward per step.
    pub reward: f64,
}

impl TeacherConfig {
    /// Whether both fields are 0 (no teacher; not written to a config).
    pub fn is_off(&self) -> bool {
        self.trials == 0 && is_zero(&self.reward)
    }

    /// Whether the teacher ever speaks (K ≥ 1).
    pub fn is_active(&self) -> bool {
        self.trials > 0
    }
}

/// The task an experiment runs.
// The chain's `aliased_pairs` is a fixed array (about 256 bytes), so that the config stays `Copy`;
// a task is copied once per run, never per step, so the size costs nothing measurable.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TaskConfig {
    /// A blocks task (the paper's green-block task by default) with the Figure 3 sensory-motor
    /// system.
    Blocks {
        /// How piles are drawn.
        generator: PileGenerator,
        /// What is rewarded: `hold-green` (the paper's, the default; not written to a config),
        /// `green-on-blue` or `clear-green-and-red` (docs/model.md, "Other blocks tasks").
        #[serde(default, skip_serializing_if = "is_paper_goal")]
        goal: Goal,
        /// The Figure 3 system's open choices.
        #[serde(default)]
        perception: Figure3Config,
        /// Reward for holding green.
        goal_reward: f64,
        /// Slips, tips and payoff jitter (Section 6.1); off by default.
        #[serde(default, skip_serializing_if = "TaskNoise::is_off")]
        noise: TaskNoise,
        /// The hot/cold teacher (Section 6.4); off by default.
        #[serde(default, skip_serializing_if = "TeacherConfig::is_off")]
        teacher: TeacherConfig,
    },
    /// The chain of Figure 5, seen through the aliased (or transparent) perception, optionally
    /// with a perceptual action that reveals the hidden state (docs/model.md section 8b). Which
    /// states are aliased is given by exactly one of `aliased` (the paper's pair or none) and
    /// `aliased_pairs` (any pairs); [`TaskConfig::chain_pairs`] reads either.
    Chain {
        /// Non-goal states (the paper's 7).
        length: u8,
        /// Whether s2 and s5 are seen as one internal state (`true` is `aliased_pairs = [[2, 5]]`,
        /// `false` is `aliased_pairs = []`). Give this or `aliased_pairs`, not both.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        aliased: Option<bool>,
        /// Reward on entering the goal.
        goal_reward: f64,
        /// Whether the policy is held at a_r (Figure 6b) or free to adapt (§3 instability).
        fixed_policy: bool,
        /// Beyond the paper: the pairs of world states seen as one internal state, e.g.
        /// `[[2, 5], [7, 10]]` (in each pair `[a, b]`, a < b < length, and s_b is seen as s_a's
        /// internal state a; no state in two pairs). Give this or `aliased`, not both.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        aliased_pairs: Option<AliasedPairs>,
        /// Beyond the paper: the perceptual action "look" that reveals the hidden state
        /// (`deictic_perception::RevealingChain`); off by default and then not written.
        #[serde(default, skip_serializing_if = "is_false")]
        reveal: bool,
    },
}

/// Whether a flag is off (its default, left out of written configs).
fn is_false(v: &bool) -> bool {
    !*v
}

/// Most pairs in `task.aliased_pairs`: a chain has at most 255 non-goal states, and no state may
/// be in two pairs.
pub const MAX_ALIASED_PAIRS: usize = 127;

/// The pairs of chain states seen as one internal state (`task.aliased_pairs`), in the order
/// given: a fixed-capacity list, so that [`TaskConfig`] stays `Copy`. Written and read in TOML as
/// an array of two-element arrays. Its ranges are checked by [`ExperimentConfig::validate`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "Vec<(u8, u8)>", into = "Vec<(u8, u8)>")]
pub struct AliasedPairs {
    len: u8,
    pairs: [(u8, u8); MAX_ALIASED_PAIRS],
}

impl AliasedPairs {
    /// The pairs as a list (at most [`MAX_ALIASED_PAIRS`]; more is an error naming the count).
    pub fn new(pairs: &[(u8, u8)]) -> Result<Self, String> {
        if pairs.len() > MAX_ALIASED_PAIRS {
            return Err(format!(
                "task.aliased_pairs has {} pairs; at most {MAX_ALIASED_PAIRS} (no state may be in \
                 two pairs of a chain of at most 255 non-goal states)",
                pairs.len()
            ));
        }
        let mut out = Self {
            len: pairs.len() as u8,
            pairs: [(0, 0); MAX_ALIASED_PAIRS],
        };
        out.pairs[..pairs.len()].copy_from_slice(pairs);
        Ok(out)
    }

    /// The pairs, in the order given.
    pub fn as_slice(&self) -> &[(u8, u8)] {
        &self.pairs[..self.len as usize]
    }
}

impl std::fmt::Debug for AliasedPairs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.as_slice()).finish()
    }
}

impl TryFrom<Vec<(u8, u8)>> for AliasedPairs {
    type Error = String;
    fn try_from(pairs: Vec<(u8, u8)>) -> Result<Self, String> {
        Self::new(&pairs)
    }
}

impl From<AliasedPairs> for Vec<(u8, u8)> {
    fn from(p: AliasedPairs) -> Self {
        p.as_slice().to_vec()
    }
}

impl TaskConfig {
    /// Whether the task is the paper's deterministic blocks or chain task with its plain goal
    /// reward: no slips, tips, jitter or teacher. Runner code that assumes determinism (a
    /// precompiled world, for instance) should check this.
    pub fn is_plain(&self) -> bool {
        match self {
            TaskConfig::Blocks { noise, teacher, .. } => noise.is_off() && !teacher.is_active(),
            TaskConfig::Chain { .. } => true,
        }
    }

    /// The aliased pairs of a chain task: `aliased_pairs` if given, else `[(2, 5)]` for
    /// `aliased = true` and none for `aliased = false` (or neither, which `validate` refuses);
    /// `None` for a blocks task.
    pub fn chain_pairs(&self) -> Option<Vec<(u8, u8)>> {
        match self {
            TaskConfig::Chain {
                aliased,
                aliased_pairs,
                ..
            } => Some(match (aliased_pairs, aliased) {
                (Some(p), _) => p.as_slice().to_vec(),
                (None, Some(true)) => vec![(2, 5)],
                (None, _) => Vec::new(),
            }),
            TaskConfig::Blocks { .. } => None,
        }
    }
}

/// A whole experiment: what to run, how often, from which seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// The experiment's name (also the result folder's default name).
    pub name: String,
    /// One line saying what it is for.
    pub description: String,
    /// Independent runs (≥ 1); the paper's 200.
    pub runs: u32,
    /// Trials per run (≥ 1); the paper's 1000.
    pub trials: u32,
    /// Master seed; run i uses a generator derived from (seed, i).
    pub seed: u64,
    /// Overt actions before a trial is given up (≥ 1); the paper's 30.
    pub n_quit: u32,
    /// Cap on all internal actions per trial (≥ n_quit).
    pub max_actions: u32,
    /// The task.
    pub task: TaskConfig,
    /// The learner.
    pub learner: LearnerConfig,
    /// Greedy evaluation trials interleaved with learning (absent: none, the paper's protocol).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub evaluation: Option<EvaluationConfig>,
}

/// Greedy evaluation trials interleaved with learning: after every `every` learning trials of a
/// run, `trials` greedy trials (the learner follows its policy, p = p' = 1, and learns nothing) on
/// piles drawn from a generator of their own, so that the learning trials are bit-identical to a
/// run without evaluation. They measure what the agent knows apart from what its exploration
/// costs (the paper's "125 % of optimal", Section 5). Recorded in `evaluation.csv`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluationConfig {
    /// Learning trials between evaluations (1..=trials): the first evaluation follows learning
    /// trial `every`, the last follows the last multiple of `every`.
    pub every: u32,
    /// Greedy trials per evaluation (1..=MAX_EVALUATION_TRIALS).
    pub trials: u32,
}

/// The calibrated lion parameters shared by the lion experiments: the outcome of the calibration
/// study (`cargo xtask calibrate`, docs/reproduction.md). Two readings of Figure 7 differ from the
/// literal one: non-lion views move by their own error, and the view the lion saw is restored
/// before the overt action.
pub fn calibrated_lion() -> LionParams {
    LionParams::calibrated()
}

/// Figure 7 read literally (the lion's error moves the non-lions; no view restored), with
/// α = 0.5, α' = 0.05, γ = 0.9: the starting point of the calibration study.
pub fn literal_lion() -> LionParams {
    LionParams {
        alpha: 0.5,
        alpha_prime: 0.05,
        gamma: 0.9,
        ..LionParams::default()
    }
}

fn blocks(generator: PileGenerator) -> TaskConfig {
    TaskConfig::Blocks {
        generator,
        goal: Goal::HoldGreen,
        perception: Figure3Config::default(),
        goal_reward: 5000.0,
        noise: TaskNoise::default(),
        teacher: TeacherConfig::default(),
    }
}

fn base(
    name: &str,
    description: &str,
    task: TaskConfig,
    learner: LearnerConfig,
) -> ExperimentConfig {
    ExperimentConfig {
        name: name.to_string(),
        description: description.to_string(),
        runs: 200,
        trials: 1000,
        seed: 1991,
        n_quit: 30,
        max_actions: 300,
        task,
        learner,
        evaluation: None,
    }
}

/// The names of the named experiments ([`named_experiments`]), shared with the report's claims
/// and its seed folders so that renaming an experiment here is a compile error there, not a
/// claim silently reported as missing.
pub mod names {
    /// Figure 6b: the aliased chain with the policy held at a_r.
    pub const CHAIN_FIXED: &str = "chain-fixed";
    /// Section 3: the aliased chain with the policy free.
    pub const CHAIN_FREE: &str = "chain-free";
    /// Figures 10–14: the lion algorithm on 4-block piles.
    pub const LION: &str = "lion";
    /// The lion experiment with 5000 trials per run.
    pub const LION_LONG: &str = "lion-long";
    /// Figure 7 read literally (before calibration).
    pub const LION_LITERAL: &str = "lion-literal";
    /// Figure 15: the lion algorithm with 0–20 outlying blocks.
    pub const LION_OUTLIERS: &str = "lion-outliers";
    /// Note 12: the lion algorithm with n_quit = 40.
    pub const LION_NQUIT40: &str = "lion-nquit40";
    /// Sections 1 and 7: plain 1-step Q-learning.
    pub const PLAIN_Q: &str = "plain-q";
    /// Section 4.3: variance subtraction in the lion architecture.
    pub const VARIANCE_SUBTRACTION: &str = "variance-subtraction";
    /// Ablation: the lion architecture without suppression.
    pub const LION_NO_SUPPRESSION: &str = "lion-no-suppression";
    /// Figure 11's baseline: uniform random overt actions.
    pub const RANDOM: &str = "random";
    /// The lion with greedy evaluation trials interleaved (what it knows, apart from exploring).
    pub const LION_EVALUATED: &str = "lion-evaluated";
    /// §4.3 and note 11: the calibrated lion with the variable-length perceptual cycle.
    pub const LION_VARIABLE_CYCLE: &str = "lion-variable-cycle";
    /// Note 11: the calibrated lion with the single integrated cycle.
    pub const LION_SINGLE_CYCLE: &str = "lion-single-cycle";
    /// §5 and §6: the calibrated lion with p and p' rising linearly to 1.
    pub const LION_DECAYING: &str = "lion-decaying";
    /// Section 6.1: the lion on a world whose grasps and places slip with probability 0.01.
    pub const LION_SLIP_1: &str = "lion-slip-1";
    /// Section 6.1: the lion with slips at probability 0.05.
    pub const LION_SLIP_5: &str = "lion-slip-5";
    /// Section 6.1: the lion with placed-on stacks tipping over at probability 0.05.
    pub const LION_TIP_5: &str = "lion-tip-5";
    /// Section 6.1: the lion with the goal's payoff jittered by ±5 %.
    pub const LION_JITTER: &str = "lion-jitter";
    /// Section 6.1: the relative-threshold lion with slips at 0.01.
    pub const LION_THRESHOLD_SLIP_1: &str = "lion-threshold-slip-1";
    /// Section 6.1: the relative-threshold lion with slips at 0.05.
    pub const LION_THRESHOLD_SLIP_5: &str = "lion-threshold-slip-5";
    /// Section 6.1: the relative-threshold lion with ±5 % payoff jitter.
    pub const LION_THRESHOLD_JITTER: &str = "lion-threshold-jitter";
    /// Section 6.1: the 95 % partial-suppression lion with slips at 0.01.
    pub const LION_PARTIAL_SLIP_1: &str = "lion-partial-slip-1";
    /// Section 6.1: the 95 % partial-suppression lion with slips at 0.05.
    pub const LION_PARTIAL_SLIP_5: &str = "lion-partial-slip-5";
    /// Section 6.1: the 95 % partial-suppression lion with ±5 % payoff jitter.
    pub const LION_PARTIAL_JITTER: &str = "lion-partial-jitter";
    /// Section 6.1's control: relative-threshold suppression without noise.
    pub const LION_THRESHOLD: &str = "lion-threshold";
    /// Section 6.1's control: 95 % partial suppression without noise.
    pub const LION_PARTIAL: &str = "lion-partial";
    /// Section 6.4: the lion with a hot/cold teacher for its first 200 trials.
    pub const LION_TEACHER: &str = "lion-teacher";
    /// Section 6.4: the 95 % partial-suppression lion with the same teacher.
    pub const LION_TEACHER_PARTIAL: &str = "lion-teacher-partial";
    /// Beyond the paper: Sarsa(λ) with replacing traces, λ = 0.9.
    pub const SARSA_LAMBDA: &str = "sarsa-lambda";
    /// Beyond the paper: Sarsa(λ), λ = 0.9, in the overt/perceptual architecture of Figure 7, on
    /// the task and with the calibrated lion's α, γ, p, p' and n of `lion`.
    pub const SARSA_LAMBDA_OVERT: &str = "sarsa-lambda-overt";
    /// Beyond the paper: Q-learning over a window of the last 2 internal states.
    pub const WINDOWED_Q_2: &str = "windowed-q-2";
    /// Beyond the paper: Q-learning on the full state, fully observed.
    pub const FULL_STATE_Q: &str = "full-state-q";
    /// Beyond the paper: Utile Suffix Memory (McCallum 1995).
    pub const USM: &str = "usm";
    /// Beyond the paper: plain Q on the 12-state chain with s2~s5 and s7~s10 aliased, no look.
    pub const CHAIN_LONG_Q: &str = "chain-long-q";
    /// Beyond the paper: plain Q on the long chain with the look action that reveals the state.
    pub const CHAIN_LONG_Q_REVEAL: &str = "chain-long-q-reveal";
    /// Beyond the paper: the lion on the long chain with the look action.
    pub const CHAIN_LONG_LION: &str = "chain-long-lion";
    /// Beyond the paper: the lion on the long chain without the look action (one view per state).
    pub const CHAIN_LONG_LION_NO_REVEAL: &str = "chain-long-lion-no-reveal";
    /// Beyond the paper: variance subtraction on the long chain with the look action.
    pub const CHAIN_LONG_VARIANCE: &str = "chain-long-variance";
    /// Beyond the paper: Sarsa(λ) on the long chain with the look action.
    pub const CHAIN_LONG_SARSA: &str = "chain-long-sarsa";
    /// Beyond the paper: windowed Q (k = 2) on the long chain with the look action.
    pub const CHAIN_LONG_WINDOWED: &str = "chain-long-windowed";
    /// Beyond the paper: USM on the long chain with the look action.
    pub const CHAIN_LONG_USM: &str = "chain-long-usm";
    /// Beyond the paper: plain Q on the long chain's world state (no aliasing), with the look.
    pub const CHAIN_LONG_FULL_STATE: &str = "chain-long-full-state";
    /// The experiments of the paper, in report order (the first of [`super::named_experiments`];
    /// `cargo xtask reproduce-figures`).
    pub const PAPER: [&str; 11] = [
        CHAIN_FIXED,
        CHAIN_FREE,
        LION,
        LION_LONG,
        LION_LITERAL,
        LION_OUTLIERS,
        LION_NQUIT40,
        PLAIN_Q,
        VARIANCE_SUBTRACTION,
        LION_NO_SUPPRESSION,
        RANDOM,
    ];
    /// The long-chain experiments, in table order (`cargo xtask chain-long`, docs/beyond.md).
    pub const CHAIN_LONG: [&str; 9] = [
        CHAIN_LONG_Q,
        CHAIN_LONG_Q_REVEAL,
        CHAIN_LONG_LION_NO_REVEAL,
        CHAIN_LONG_LION,
        CHAIN_LONG_VARIANCE,
        CHAIN_LONG_SARSA,
        CHAIN_LONG_WINDOWED,
        CHAIN_LONG_USM,
        CHAIN_LONG_FULL_STATE,
    ];
}

/// Every named experiment (README, "The CLI"), in report order.
pub fn named_experiments() -> Vec<ExperimentConfig> {
    let four = PileGenerator::ClassUniform { n_blocks: 4 };
    let chain = |fixed| TaskConfig::Chain {
        length: 7,
        aliased: Some(true),
        goal_reward: 5000.0,
        fixed_policy: fixed,
        aliased_pairs: None,
        reveal: false,
    };
    let chain_q = PlainQParams {
        alpha: 0.1,
        gamma: 0.8,
        p: 0.99,
        ..PlainQParams::default()
    };
    let mut out = vec![
        ExperimentConfig {
            trials: 2000,
            n_quit: 100,
            max_actions: 100,
            ..base(
                names::CHAIN_FIXED,
                "Figure 6b: V_I on the aliased chain, 1-step Q with the policy held at a_r (p = 0.99)",
                chain(true),
                LearnerConfig::PlainQ(chain_q),
            )
        },
        ExperimentConfig {
            trials: 2000,
            n_quit: 100,
            max_actions: 100,
            ..base(
                names::CHAIN_FREE,
                "Section 3: the aliased chain with the policy free to adapt; s'3 turns toward s'2,5",
                chain(false),
                LearnerConfig::PlainQ(chain_q),
            )
        },
        base(
            names::LION,
            "Figures 10-14: the lion algorithm on 4-block piles",
            blocks(four),
            LearnerConfig::Lion(calibrated_lion()),
        ),
        ExperimentConfig {
            trials: 5000,
            ..base(
                names::LION_LONG,
                "The lion experiment with 5000 trials per run: where learning ends up",
                blocks(four),
                LearnerConfig::Lion(calibrated_lion()),
            )
        },
        base(
            names::LION_LITERAL,
            "Figure 7 read literally (before calibration), for comparison with `lion`",
            blocks(four),
            LearnerConfig::Lion(literal_lion()),
        ),
        base(
            names::LION_OUTLIERS,
            "Figure 15: the lion algorithm with 0-20 outlying blocks",
            blocks(PileGenerator::Outliers {
                n_blocks: 4,
                min_outliers: 0,
                max_outliers: 20,
            }),
            LearnerConfig::Lion(calibrated_lion()),
        ),
        ExperimentConfig {
            n_quit: 40,
            max_actions: 400,
            ..base(
                names::LION_NQUIT40,
                "Note 12: the lion algorithm with n_quit = 40",
                blocks(four),
                LearnerConfig::Lion(calibrated_lion()),
            )
        },
        base(
            names::PLAIN_Q,
            "Sections 1 and 7: plain 1-step Q-learning over all 14 actions",
            blocks(four),
            LearnerConfig::PlainQ(PlainQParams {
                alpha: 0.5,
                gamma: 0.9,
                p: 0.9,
                ..PlainQParams::default()
            }),
        ),
        base(
            names::VARIANCE_SUBTRACTION,
            "Section 4.3: variance subtraction in the lion architecture",
            blocks(four),
            LearnerConfig::VarianceSubtraction(VarianceParams {
                alpha: calibrated_lion().alpha,
                alpha_prime: calibrated_lion().alpha_prime,
                gamma: calibrated_lion().gamma,
                ..VarianceParams::default()
            }),
        ),
        base(
            names::LION_NO_SUPPRESSION,
            "Ablation: the lion architecture without suppression",
            blocks(four),
            LearnerConfig::Lion(LionParams {
                suppression: Suppression::Off,
                ..calibrated_lion()
            }),
        ),
        base(
            names::RANDOM,
            "Figure 11 baseline: uniform random overt actions",
            blocks(four),
            LearnerConfig::Random,
        ),
    ];
    out.extend(evaluation_experiments());
    out.extend(noise_experiments());
    out.extend(cycle_experiments());
    out.extend(learner_experiments());
    out.push(sarsa_lambda_overt());
    let on_other_goals = goal_experiments(&out);
    out.extend(on_other_goals);
    out.extend(chain_long_experiments());
    for c in &mut out {
        debug_assert!(c.validate().is_ok(), "{} is valid", c.name);
    }
    out.shrink_to_fit();
    out
}

/// The named experiments with greedy evaluation trials (`[evaluation]`; docs/model.md section
/// 10.8), beyond the paper.
fn evaluation_experiments() -> Vec<ExperimentConfig> {
    vec![ExperimentConfig {
        evaluation: every_50(),
        ..base(
            names::LION_EVALUATED,
            "Beyond the paper: the lion with 20 greedy evaluation trials after every 50 learning trials (its learning trials are those of `lion`)",
            blocks(PileGenerator::ClassUniform { n_blocks: 4 }),
            LearnerConfig::Lion(calibrated_lion()),
        )
    }]
}

/// The experiments of the later learners (beyond the paper; docs/compare.md), on the
/// 4-block task of `plain-q` at 200 runs × 1000 trials, seed 1991, each with plain Q's α = 0.5,
/// γ = 0.9 and p = 0.9, so that only the learner differs:
///
/// - `sarsa-lambda`: Sarsa(λ) with replacing traces, λ = 0.9 (traces below 1e-6 dropped);
/// - `windowed-q-2`: Q-learning over the last 2 internal states and the action between them;
/// - `full-state-q`: Q-learning on the full state (world state and markers, fully observed);
/// - `usm`: Utile Suffix Memory with its defaults (it has no α; γ and p as plain Q's).
fn learner_experiments() -> Vec<ExperimentConfig> {
    let four = blocks(PileGenerator::ClassUniform { n_blocks: 4 });
    let plain = PlainQParams {
        alpha: 0.5,
        gamma: 0.9,
        p: 0.9,
        ..PlainQParams::default()
    };
    vec![
        base(
            names::SARSA_LAMBDA,
            "Beyond the paper: Sarsa(lambda) with replacing traces (Loch & Singh 1998), lambda \
             0.9, over all 14 actions",
            four,
            LearnerConfig::SarsaLambda(SarsaLambdaParams {
                alpha: plain.alpha,
                gamma: plain.gamma,
                p: plain.p,
                lambda: 0.9,
                ..SarsaLambdaParams::default()
            }),
        ),
        base(
            names::WINDOWED_Q_2,
            "Beyond the paper: Q-learning over the last 2 internal states and the action between \
             them (Lin & Mitchell 1992), over all 14 actions",
            four,
            LearnerConfig::WindowedQ(WindowedQParams {
                alpha: plain.alpha,
                gamma: plain.gamma,
                p: plain.p,
                window: 2,
                ..WindowedQParams::default()
            }),
        ),
        base(
            names::FULL_STATE_Q,
            "Beyond the paper: Q-learning on the full state (world state and marker bindings, \
             fully observed), over all 14 actions",
            four,
            LearnerConfig::FullStateQ(plain),
        ),
        base(
            names::USM,
            "Beyond the paper: Utile Suffix Memory (McCallum 1995), a suffix tree over past \
             internal states and actions split by Kolmogorov-Smirnov tests, over all 14 actions",
            four,
            LearnerConfig::Usm(UsmParams {
                gamma: plain.gamma,
                p: plain.p,
                ..UsmParams::default()
            }),
        ),
    ]
}

/// `sarsa-lambda-overt` (beyond the paper; docs/model.md section 9.19a, docs/compare.md): Sarsa(λ)
/// in the overt/perceptual architecture on the task of `lion`, with the calibrated lion's α = 0.1,
/// γ = 0.95, p = p' = 0.9, n = 4 and restored view, and the λ = 0.9 of `sarsa-lambda` (traces
/// below 1e-6 dropped); 200 runs × 1000 trials at seed 1991. None of these was tuned for it. Not
/// one of [`COMPARED_LEARNERS`], so the comparison's tables do not change.
fn sarsa_lambda_overt() -> ExperimentConfig {
    let lion = calibrated_lion();
    base(
        names::SARSA_LAMBDA_OVERT,
        "Beyond the paper: Sarsa(lambda), lambda 0.9, with replacing traces over the chosen (view, \
         overt action) pairs of Figure 7's overt cycle, with the lion's perceptual cycle (the \
         calibrated lion's alpha, gamma, p, p' and n; no suppression)",
        blocks(PileGenerator::ClassUniform { n_blocks: 4 }),
        LearnerConfig::SarsaLambdaOvert(OvertSarsaParams {
            alpha: lion.alpha,
            gamma: lion.gamma,
            lambda: 0.9,
            p: lion.p,
            p_prime: lion.p_prime,
            cycle_length: lion.cycle_length,
            initial_value: lion.initial_value,
            ties: lion.ties,
            truncation: lion.truncation,
            restore_view: lion.restore_view,
            min_trace: 1e-6,
        }),
    )
}

/// The experiments that the comparison of learners runs on the blocks tasks beyond the paper's
/// (docs/compare.md, "Other tasks"): the learners of the comparison on the 4-block task.
pub const COMPARED_LEARNERS: [&str; 8] = [
    names::PLAIN_Q,
    names::VARIANCE_SUBTRACTION,
    names::LION,
    names::LION_VARIABLE_CYCLE,
    names::SARSA_LAMBDA,
    names::WINDOWED_Q_2,
    names::FULL_STATE_Q,
    names::USM,
];

/// The goals beyond the paper's, each with the suffix its experiments' names carry.
pub const OTHER_GOALS: [(Goal, &str); 2] = [
    (Goal::GreenOnBlue, "green-on-blue"),
    (Goal::ClearGreenAndRed, "clear-green-red"),
];

/// The name of the experiment that runs `base` (one of [`COMPARED_LEARNERS`]) on the task with
/// goal suffix `suffix` (one of [`OTHER_GOALS`]): `"{base}-{suffix}"`, e.g. `lion-green-on-blue`.
pub fn goal_experiment_name(base: &str, suffix: &str) -> String {
    format!("{base}-{suffix}")
}

/// For each goal of [`OTHER_GOALS`] and each experiment of [`COMPARED_LEARNERS`] (taken from
/// `named`): the same experiment (learner, parameters, 4-block class-uniform piles, Figure 3
/// defaults, runs, trials, seed) with only the goal changed.
fn goal_experiments(named: &[ExperimentConfig]) -> Vec<ExperimentConfig> {
    let mut out = Vec::new();
    for (goal, suffix) in OTHER_GOALS {
        for base in COMPARED_LEARNERS {
            let mut c = named
                .iter()
                .find(|c| c.name == base)
                .expect("a compared learner is a named experiment")
                .clone();
            let TaskConfig::Blocks { goal: g, .. } = &mut c.task else {
                unreachable!("the compared learners run the blocks task");
            };
            *g = goal;
            c.name = goal_experiment_name(base, suffix);
            c.description = format!(
                "Beyond the paper: {base} on the task \"{}\" (4-block piles)",
                goal.name()
            );
            out.push(c);
        }
    }
    out
}

/// The long chain of the `chain-long-*` experiments (docs/model.md section 8b): 12 non-goal
/// states, s2~s5 and s7~s10 aliased, reward 5000, the policy free; with or without the look.
pub fn long_chain(reveal: bool) -> TaskConfig {
    TaskConfig::Chain {
        length: 12,
        aliased: None,
        goal_reward: 5000.0,
        fixed_policy: false,
        aliased_pairs: Some(AliasedPairs::new(&[(2, 5), (7, 10)]).expect("two pairs fit")),
        reveal,
    }
}

/// The `chain-long-*` experiments (beyond the paper; docs/beyond.md, "The long chain"): every
/// learner on [`long_chain`], 200 runs × 2000 trials at seed 1991, `n_quit` = 100 overt actions,
/// `max_actions` = 500 (room for the looks). The chain's plain Q values (α = 0.1, γ = 0.8,
/// p = 0.99) are every learner's; the lion and variance subtraction add α' = 0.05, p' = 0.99
/// and a perceptual cycle of one action (one look shows all there is to see), and the lion is
/// otherwise the calibrated one.
fn chain_long_experiments() -> Vec<ExperimentConfig> {
    let q = PlainQParams {
        alpha: 0.1,
        gamma: 0.8,
        p: 0.99,
        ..PlainQParams::default()
    };
    let lion = LionParams {
        alpha: q.alpha,
        gamma: q.gamma,
        p: q.p,
        p_prime: 0.99,
        cycle_length: 1,
        ..calibrated_lion()
    };
    let experiment = |name: &str, description: &str, reveal: bool, learner| ExperimentConfig {
        trials: 2000,
        n_quit: 100,
        max_actions: 500,
        ..base(name, description, long_chain(reveal), learner)
    };
    vec![
        experiment(
            names::CHAIN_LONG_Q,
            "Beyond the paper: plain Q on a 12-state chain with s2~s5 and s7~s10 aliased, no look",
            false,
            LearnerConfig::PlainQ(q),
        ),
        experiment(
            names::CHAIN_LONG_Q_REVEAL,
            "Beyond the paper: plain Q on the long chain with a look that reveals the state",
            true,
            LearnerConfig::PlainQ(q),
        ),
        experiment(
            names::CHAIN_LONG_LION_NO_REVEAL,
            "Beyond the paper: the lion on the long chain without the look (one view per state)",
            false,
            LearnerConfig::Lion(lion),
        ),
        experiment(
            names::CHAIN_LONG_LION,
            "Beyond the paper: the lion on the long chain with a look that reveals the state",
            true,
            LearnerConfig::Lion(lion),
        ),
        experiment(
            names::CHAIN_LONG_VARIANCE,
            "Beyond the paper: variance subtraction on the long chain with the look",
            true,
            LearnerConfig::VarianceSubtraction(VarianceParams {
                alpha: q.alpha,
                alpha_prime: lion.alpha_prime,
                gamma: q.gamma,
                p: q.p,
                p_prime: lion.p_prime,
                cycle_length: 1,
                ..VarianceParams::default()
            }),
        ),
        experiment(
            names::CHAIN_LONG_SARSA,
            "Beyond the paper: Sarsa(lambda), lambda 0.9, on the long chain with the look",
            true,
            LearnerConfig::SarsaLambda(SarsaLambdaParams {
                alpha: q.alpha,
                gamma: q.gamma,
                p: q.p,
                lambda: 0.9,
                ..SarsaLambdaParams::default()
            }),
        ),
        experiment(
            names::CHAIN_LONG_WINDOWED,
            "Beyond the paper: windowed Q (k = 2) on the long chain with the look",
            true,
            LearnerConfig::WindowedQ(WindowedQParams {
                alpha: q.alpha,
                gamma: q.gamma,
                p: q.p,
                window: 2,
                ..WindowedQParams::default()
            }),
        ),
        experiment(
            names::CHAIN_LONG_USM,
            "Beyond the paper: Utile Suffix Memory on the long chain with the look",
            true,
            LearnerConfig::Usm(UsmParams {
                gamma: q.gamma,
                p: q.p,
                ..UsmParams::default()
            }),
        ),
        experiment(
            names::CHAIN_LONG_FULL_STATE,
            "Beyond the paper: plain Q on the long chain's world state (no aliasing), with the look",
            true,
            LearnerConfig::FullStateQ(q),
        ),
    ]
}

/// Greedy evaluation trials as `lion-evaluated` has them: 20 after every 50 learning trials.
fn every_50() -> Option<EvaluationConfig> {
    Some(EvaluationConfig {
        every: 50,
        trials: 20,
    })
}

/// The experiments of the lion's cycle and exploration variants (docs/model.md sections
/// 9.2, 9.17 and 9.18): the calibrated lion of `lion` with one change each, 200 runs × 1000 trials
/// at seed 1991.
///
/// - `lion-variable-cycle`: the variable-length perceptual cycle with `min` = 0, nominal n = 4
///   (`cycle_length`), `cap` = 8 and a trust window of 3 lion updates.
/// - `lion-single-cycle`: the single integrated cycle with at most 8 perceptual actions between
///   two overt ones.
/// - `lion-decaying`: p and p' rising linearly from 0.9 to 1 over the first 500 learning trials,
///   with the greedy evaluation trials of `lion-evaluated`.
fn cycle_experiments() -> Vec<ExperimentConfig> {
    let four = PileGenerator::ClassUniform { n_blocks: 4 };
    let lion = |cycle, exploration| {
        LearnerConfig::Lion(LionParams {
            cycle,
            exploration,
            ..calibrated_lion()
        })
    };
    vec![
        base(
            names::LION_VARIABLE_CYCLE,
            "Section 4.3, note 11: the lion with a variable-length perceptual cycle (min 0, n 4, \
             cap 8, trust window 3)",
            blocks(four),
            lion(
                Cycle::Variable {
                    min: 0,
                    cap: 8,
                    window: 3,
                },
                Exploration::Constant,
            ),
        ),
        base(
            names::LION_SINGLE_CYCLE,
            "Note 11: the lion with one integrated cycle of overt and perceptual actions (at most \
             8 perceptual actions per overt step)",
            blocks(four),
            lion(Cycle::Single { cap: 8 }, Exploration::Constant),
        ),
        ExperimentConfig {
            evaluation: every_50(),
            ..base(
                names::LION_DECAYING,
                "Decaying exploration: the lion with p and p' rising linearly from 0.9 to 1 over \
                 the first 500 learning trials (and greedy evaluation trials as in \
                 `lion-evaluated`)",
                blocks(four),
                lion(
                    Cycle::Fixed,
                    Exploration::Linear {
                        trials: 500,
                        p_end: 1.0,
                        p_prime_end: Some(1.0),
                    },
                ),
            )
        },
    ]
}

/// The relative-threshold fraction of the Section 6.1 experiments: halfway between the share of
/// its value a decision loses to one lost step, 1 − γ, and to two, 1 − γ², i.e.
/// `(2 − γ − γ²) / 2` = 0.07375 at the calibrated γ = 0.95 (written as that literal, so that
/// config.toml shows it so). A single slip (or any one extra step) is tolerated, an overestimate
/// worth two lost steps or more is suppressed; ±5 % payoff jitter stays inside it as long as the
/// lion's estimate is within 2.4 % of the mean payoff (docs/model.md, "Tolerant suppression";
/// chosen before any noisy run was made).
pub const NOISE_THRESHOLD: f64 = 0.07375;

/// The teacher's shaping reward of the Section 6.4 experiments: the value one step costs next to
/// the goal, `(1 − γ)·goal_reward` = 250 at γ = 0.95 and 5000 (docs/model.md, "Supervision").
pub const TEACHER_REWARD: f64 = 250.0;

/// The trials the teacher of the Section 6.4 experiments speaks in: the first 200 of 1000.
pub const TEACHER_TRIALS: u32 = 200;

/// The experiments of Section 6 ("Beyond the paper"): the lion on quasi-deterministic worlds and
/// with payoff jitter (§6.1), with full, relative-threshold and 95 % partial suppression, and with
/// a hot/cold teacher for its first 200 of 1000 trials (§6.4). Everything else is `lion`'s.
fn noise_experiments() -> Vec<ExperimentConfig> {
    let lion = calibrated_lion();
    let threshold = LionParams {
        suppression: Suppression::RelativeThreshold {
            fraction: NOISE_THRESHOLD,
        },
        ..lion
    };
    let partial = LionParams {
        suppression: Suppression::Partial { fraction: 0.95 },
        ..lion
    };
    let task = |noise: TaskNoise, teacher: TeacherConfig| TaskConfig::Blocks {
        generator: PileGenerator::ClassUniform { n_blocks: 4 },
        goal: Goal::HoldGreen,
        perception: Figure3Config::default(),
        goal_reward: 5000.0,
        noise,
        teacher,
    };
    let slip = |slip| TaskNoise {
        slip,
        ..TaskNoise::default()
    };
    let tip = TaskNoise {
        tip: 0.05,
        ..TaskNoise::default()
    };
    let jitter = TaskNoise {
        jitter: 0.05,
        ..TaskNoise::default()
    };
    let teacher = TeacherConfig {
        trials: TEACHER_TRIALS,
        reward: TEACHER_REWARD,
    };
    let none = TeacherConfig::default();
    let noisy = |name, description, noise, params| {
        base(
            name,
            description,
            task(noise, none),
            LearnerConfig::Lion(params),
        )
    };
    vec![
        noisy(
            names::LION_SLIP_1,
            "Section 6.1: the lion when grasps and places slip with probability 0.01",
            slip(0.01),
            lion,
        ),
        noisy(
            names::LION_SLIP_5,
            "Section 6.1: the lion when grasps and places slip with probability 0.05",
            slip(0.05),
            lion,
        ),
        noisy(
            names::LION_TIP_5,
            "Section 6.1: the lion when a placed-on stack tips over with probability 0.05",
            tip,
            lion,
        ),
        noisy(
            names::LION_JITTER,
            "Section 6.1: the lion when the goal pays 5000 x (1 + u), u uniform in +-0.05",
            jitter,
            lion,
        ),
        noisy(
            names::LION_THRESHOLD_SLIP_1,
            "Section 6.1: relative-threshold suppression, slips at 0.01",
            slip(0.01),
            threshold,
        ),
        noisy(
            names::LION_THRESHOLD_SLIP_5,
            "Section 6.1: relative-threshold suppression, slips at 0.05",
            slip(0.05),
            threshold,
        ),
        noisy(
            names::LION_THRESHOLD_JITTER,
            "Section 6.1: relative-threshold suppression, payoff jitter +-0.05",
            jitter,
            threshold,
        ),
        noisy(
            names::LION_PARTIAL_SLIP_1,
            "Section 6.1: 95 % partial suppression, slips at 0.01",
            slip(0.01),
            partial,
        ),
        noisy(
            names::LION_PARTIAL_SLIP_5,
            "Section 6.1: 95 % partial suppression, slips at 0.05",
            slip(0.05),
            partial,
        ),
        noisy(
            names::LION_PARTIAL_JITTER,
            "Section 6.1: 95 % partial suppression, payoff jitter +-0.05",
            jitter,
            partial,
        ),
        noisy(
            names::LION_THRESHOLD,
            "Section 6.1's control: relative-threshold suppression on the deterministic task",
            TaskNoise::default(),
            threshold,
        ),
        noisy(
            names::LION_PARTIAL,
            "Section 6.1's control: 95 % partial suppression on the deterministic task",
            TaskNoise::default(),
            partial,
        ),
        base(
            names::LION_TEACHER,
            "Section 6.4: the lion with a hot/cold teacher (+-250 per step) for its first 200 trials",
            task(TaskNoise::default(), teacher),
            LearnerConfig::Lion(lion),
        ),
        base(
            names::LION_TEACHER_PARTIAL,
            "Section 6.4: 95 % partial suppression with the hot/cold teacher for the first 200 trials",
            task(TaskNoise::default(), teacher),
            LearnerConfig::Lion(partial),
        ),
    ]
}

/// The named experiment `name`.
pub fn named(name: &str) -> Result<ExperimentConfig, ConfigError> {
    let all = named_experiments();
    let names: Vec<String> = all.iter().map(|c| c.name.clone()).collect();
    all.into_iter()
        .find(|c| c.name == name)
        .ok_or_else(|| ConfigError::UnknownName(name.to_string(), names.join(", ")))
}

/// A number for a message: plain when short, in exponent form when huge or tiny (`1e300`, not
/// three hundred digits).
fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

fn learner_error(e: ParamError) -> ConfigError {
    field(
        &format!("learner.{}", e.field()),
        num(e.value()),
        &e.allowed(),
    )
}

/// The paths of a TOML table's values (tables listed, then descended into), each with its value, in
/// the table's key order: the order serde visits them.
fn leaves<'a>(
    table: &'a toml::Table,
    prefix: &mut Vec<String>,
    out: &mut Vec<(Vec<String>, &'a toml::Value)>,
) {
    for (key, value) in table {
        prefix.push(key.clone());
        match value {
            toml::Value::Table(t) => {
                out.push((prefix.clone(), value));
                leaves(t, prefix, out);
            }
            _ => out.push((prefix.clone(), value)),
        }
        prefix.pop();
    }
}

/// The value at `path`, if every step is a table holding the next key.
fn lookup<'a>(table: &'a toml::Table, path: &[String]) -> Option<&'a toml::Value> {
    let (last, parents) = path.split_last()?;
    let mut t = table;
    for key in parents {
        t = t.get(key)?.as_table()?;
    }
    t.get(last)
}

/// The table that holds the value at `path`, and the value's key, if every step before the last
/// is a table.
fn parent_mut<'a>(
    table: &'a mut toml::Table,
    path: &'a [String],
) -> Option<(&'a mut toml::Table, &'a str)> {
    let (last, parents) = path.split_last()?;
    let mut t = table;
    for key in parents {
        t = t.get_mut(key)?.as_table_mut()?;
    }
    Some((t, last))
}

/// Removes the value at `path`, if it is there.
fn remove_path(table: &mut toml::Table, path: &[String]) {
    if let Some((t, last)) = parent_mut(table, path) {
        t.remove(last);
    }
}

/// Sets the value at `path`, if every step before the last is a table.
fn set_path(table: &mut toml::Table, path: &[String], value: toml::Value) {
    if let Some((t, last)) = parent_mut(table, path) {
        t.insert(last.to_string(), value);
    }
}

/// For a number of the wrong type or beyond its type's range at `located` (`path = value`, from
/// [`locate_error`]), the field's own range, which is narrower than its type's (`runs` is a u32
/// in 1..=1000000): the check's message for the same document with the value set to 0, if that
/// message is about this field. `None` when 0 is allowed, or another field is wrong too.
fn field_range(doc: &toml::Table, located: &str, message: &str) -> Option<String> {
    // The integer types are those `type_hint` knows.
    let zero = if message.ends_with("expected f64") {
        toml::Value::Float(0.0)
    } else if type_hint(message).starts_with(" (an integer") {
        toml::Value::Integer(0)
    } else {
        return None;
    };
    let (path, _) = located.split_once(" = ")?;
    let path: Vec<String> = path.split('.').map(str::to_string).collect();
    let mut d = doc.clone();
    set_path(&mut d, &path, zero);
    let config: ExperimentConfig = toml::Value::Table(d).try_into().ok()?;
    let e = config.validate().err()?.to_string();
    // "path = 0: must be in ..." (the value as the check prints it).
    let (_, allowed) = e
        .strip_prefix(&format!("{} = ", path.join(".")))?
        .split_once(": ")?;
    Some(format!(" ({allowed})"))
}

/// For serde's "expected variant identifier" (a `kind` that is not a name but a table or a
/// number), the `kind` field as `path = value` and the names it takes. serde names neither, and
/// [`locate_error`] passes over `kind` fields; the names are those of the error the document
/// gives with that `kind` set to a name that is none.
fn locate_bad_kind(doc: &toml::Table, message: &str) -> Option<(String, String)> {
    if !message.ends_with("expected variant identifier") {
        return None;
    }
    let mut all = Vec::new();
    leaves(doc, &mut Vec::new(), &mut all);
    all.iter()
        .rev()
        .filter(|(p, v)| p.last().is_some_and(|k| k == "kind") && !v.is_str())
        .find_map(|(path, value)| {
            let mut d = doc.clone();
            set_path(&mut d, path, toml::Value::String("?".to_string()));
            let error = toml::Value::Table(d).try_into::<ExperimentConfig>().err()?;
            let names = error
                .message()
                .split_once("expected one of ")?
                .1
                .to_string();
            Some((
                format!("{} = {}", path.join("."), show_value(value)),
                format!(" (a kind is a name, one of {names})"),
            ))
        })
}

/// A value as written in TOML, shortened to one line for a message.
fn show_value(value: &toml::Value) -> String {
    let text = match value {
        toml::Value::Table(_) => return "(a table)".to_string(),
        other => other.to_string(),
    };
    let one_line = text.replace('\n', " ");
    if one_line.chars().count() > 60 {
        format!("{}...", one_line.chars().take(60).collect::<String>())
    } else {
        one_line
    }
}

/// What an `expected <type>` of serde means for a TOML value.
fn type_hint(message: &str) -> &'static str {
    const HINTS: [(&str, &str); 6] = [
        ("expected u8", " (an integer in 0..=255)"),
        ("expected u16", " (an integer in 0..=65535)"),
        ("expected u32", " (an integer in 0..=4294967295)"),
        ("expected u64", " (an integer in 0..=9223372036854775807)"),
        ("expected f64", " (a number, e.g. 0.5)"),
        ("expected a boolean", " (true or false)"),
    ];
    HINTS
        .iter()
        .find(|(needle, _)| message.ends_with(needle))
        .map_or("", |(_, hint)| hint)
}

/// The text between `before` and the next backquote in `message`.
fn quoted<'a>(message: &'a str, before: &str) -> Option<&'a str> {
    let start = message.find(before)? + before.len();
    let len = message[start..].find('`')?;
    Some(&message[start..start + len])
}

/// Whether `value` is the value serde's "invalid type/value: <unexpected>, expected ..." names;
/// `None` when the message names no value.
fn is_unexpected(message: &str, value: &toml::Value) -> Option<bool> {
    let rest = message
        .strip_prefix("invalid type: ")
        .or_else(|| message.strip_prefix("invalid value: "))?;
    let shown = |prefix: &str| rest.strip_prefix(prefix).and_then(|r| r.split('`').next());
    Some(if let Some(n) = shown("integer `") {
        value.is_integer() && n.parse::<i64>().ok() == value.as_integer()
    } else if let Some(f) = shown("floating point `") {
        let (given, f) = (value.as_float(), f.parse::<f64>().ok());
        given.is_some() && (given == f || given.is_some_and(f64::is_nan))
    } else if let Some(b) = shown("boolean `") {
        value.is_bool() && b.parse::<bool>().ok() == value.as_bool()
    } else if rest.starts_with("string ") {
        value
            .as_str()
            .is_some_and(|s| rest.starts_with(&format!("string {s:?}")))
    } else if rest.starts_with("map") {
        value.is_table()
    } else if rest.starts_with("sequence") {
        value.is_array()
    } else {
        return None;
    })
}

/// Where a number the TOML parser refuses sits, and why it is refused: `path = number: message
/// (why)` for an integer beyond TOML's 64-bit range or a float beyond a 64-bit float's. The parser
/// points at the number but names no field, so the number is replaced by a marker string and the
/// document parsed again to find the marker's path. `None` for any other parse error.
fn locate_bad_number(text: &str, e: &toml::de::Error) -> Option<String> {
    const MARKER: &str = "deictic: the number the parser refused";
    let message = e.message().trim();
    let start = e.span()?.start;
    let rest = text.get(start..)?;
    let len = rest
        .find(|c: char| !(c.is_ascii_alphanumeric() || "+-._".contains(c)))
        .unwrap_or(rest.len());
    let number = &rest[..len];
    let why = match message {
        "number too large to fit in target type" | "number too small to fit in target type" => {
            "TOML integers are in -9223372036854775808..=9223372036854775807"
        }
        "invalid floating-point number"
            if number
                .replace('_', "")
                .parse::<f64>()
                .is_ok_and(f64::is_infinite) =>
        {
            "beyond a 64-bit float's range, about ±1.8e308"
        }
        _ => return None,
    };
    let marked = format!("{}{MARKER:?}{}", &text[..start], &rest[len..]);
    let doc: toml::Table = toml::from_str(&marked).ok()?;
    fn find(value: &toml::Value, path: String) -> Option<String> {
        match value {
            toml::Value::String(s) if s == MARKER => Some(path),
            toml::Value::Table(t) => t.iter().find_map(|(k, v)| {
                find(
                    v,
                    if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    },
                )
            }),
            toml::Value::Array(a) => a
                .iter()
                .enumerate()
                .find_map(|(i, v)| find(v, format!("{path}[{i}]"))),
            _ => None,
        }
    }
    let path = find(&toml::Value::Table(doc), String::new())?;
    Some(format!("{path} = {number}: {message} ({why})"))
}

/// Whether `value`, or a value anywhere inside it if it is an array (the elements of
/// `task.aliased_pairs`), may be the one the message names: [`is_unexpected`], with a message
/// that names no value matching every value.
fn holds_unexpected(message: &str, value: &toml::Value) -> bool {
    is_unexpected(message, value).unwrap_or(true)
        || value
            .as_array()
            .is_some_and(|a| a.iter().any(|v| holds_unexpected(message, v)))
}

/// The field a deserialization error is about, as `path = value` or `path (missing)`. serde names
/// the bad value but not its field, and inside `kind`-tagged tables toml cannot point at the key
/// either. serde visits a document depth first, in key order, and stops at the first bad field, so
/// among the fields holding the value the message names, the culprit is the last one whose removal
/// changes the error (removing a required field visited earlier changes it too, but only a field
/// before the culprit). A missing field is located by adding it: only in its own table does that
/// make the error stop naming it.
fn locate_error(doc: &toml::Table) -> Option<String> {
    locate_error_in(doc)
}

/// Where in `text` the field `located` (`path = value`, as [`locate_error`] gives it) is: the
/// line that sets it (`at line N: alpah = 0.1`), or, if no line names it (an inline table, say),
/// the TOML reader's own snippet; without the reader's repetition of the message, which the
/// located line above it already gives. The reader points at the table's header, not the key,
/// for a field that does not fit the table's type, so its snippet is the fallback only.
fn where_in(text: &str, located: &str, e: &toml::de::Error) -> String {
    let path = located.split(" = ").next().unwrap_or(located);
    let wanted: Vec<&str> = path
        .split('.')
        .map(|s| s.split('[').next().unwrap_or(s))
        .collect();
    let mut table: Vec<String> = Vec::new();
    // Lines inside a multi-line string or a multi-line array are values, neither keys nor
    // headers: skipped (roughly: brackets inside strings on those lines are counted too).
    let (mut in_string, mut depth) = (None::<&str>, 0i64);
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if let Some(quote) = in_string {
            if t.matches(quote).count() % 2 == 1 {
                in_string = None;
            }
            continue;
        }
        if depth > 0 {
            depth += t.matches('[').count() as i64 - t.matches(']').count() as i64;
            continue;
        }
        if let Some((_, value)) = t.split_once('=').filter(|_| !t.starts_with('[')) {
            for quote in ["\"\"\"", "'''"] {
                if value.matches(quote).count() % 2 == 1 {
                    in_string = Some(quote);
                }
            }
            if in_string.is_none() {
                depth = value.matches('[').count() as i64 - value.matches(']').count() as i64;
            }
        }
        if let Some(header) = t.strip_prefix('[') {
            let header = header.trim_start_matches('[');
            let name = header.split(']').next().unwrap_or("");
            table = name
                .split('.')
                .map(|s| s.trim().trim_matches('"').to_string())
                .collect();
            continue;
        }
        let Some((key, _)) = t.split_once('=') else {
            continue;
        };
        let full: Vec<String> = table
            .iter()
            .cloned()
            .chain(
                key.split('.')
                    .map(|s| s.trim().trim_matches('"').to_string()),
            )
            .collect();
        if !t.starts_with('#') && full == wanted {
            return format!("at line {}: {t}", i + 1);
        }
    }
    let full = e.to_string();
    let full = full.trim_end();
    full.strip_suffix(e.message().trim())
        .unwrap_or(full)
        .trim_end()
        .to_string()
}

/// [`locate_error`]'s search.
fn locate_error_in(doc: &toml::Table) -> Option<String> {
    let error_of = |d: toml::Table| {
        toml::Value::Table(d)
            .try_into::<ExperimentConfig>()
            .err()
            .map(|e| e.message().to_string())
    };
    let mut all = Vec::new();
    leaves(doc, &mut Vec::new(), &mut all);
    if all.len() > 1000 {
        return None; // each candidate costs a copy of the document; a config has ~40 values
    }
    let baseline = error_of(doc.clone())?;
    if let Some(name) = quoted(&baseline, "missing field `") {
        let needle = format!("`{name}`");
        let tables = std::iter::once(Vec::new()).chain(
            all.iter()
                .filter(|(_, v)| v.is_table())
                .map(|(p, _)| p.clone()),
        );
        return tables
            .filter(|p| {
                let table = if p.is_empty() {
                    Some(doc)
                } else {
                    lookup(doc, p).and_then(toml::Value::as_table)
                };
                table.is_some_and(|t| !t.contains_key(name))
            })
            .find(|p| {
                let mut d = doc.clone();
                let mut t = &mut d;
                for key in p {
                    match t.get_mut(key).and_then(toml::Value::as_table_mut) {
                        Some(next) => t = next,
                        None => return false,
                    }
                }
                t.insert(name.to_string(), toml::Value::Integer(0));
                error_of(d).is_none_or(|m| !m.contains(&needle))
            })
            .map(|p| {
                format!(
                    "{} (missing)",
                    [p, vec![name.to_string()]].concat().join(".")
                )
            });
    }
    let is_kind = |p: &[String]| p.last().is_some_and(|k| k == "kind");
    let candidates: Vec<&(Vec<String>, &toml::Value)> = if let Some(name) =
        quoted(&baseline, "unknown field `")
    {
        all.iter()
            .filter(|(p, _)| p.last().is_some_and(|k| k == name))
            .collect()
    } else if let Some(variant) = quoted(&baseline, "unknown variant `") {
        // A table `{ name = ... }` where a name belongs reads as the variant `name`.
        all.iter()
            .filter(|(_, v)| {
                v.as_str() == Some(variant) || v.as_table().is_some_and(|t| t.contains_key(variant))
            })
            .collect()
    } else {
        all.iter()
            .filter(|(p, v)| !is_kind(p) && holds_unexpected(&baseline, v))
            .collect()
    };
    // The last one in visiting order whose removal changes the error.
    candidates
        .into_iter()
        .rev()
        .find(|(path, _)| {
            let mut d = doc.clone();
            remove_path(&mut d, path);
            error_of(d).as_deref() != Some(baseline.as_str())
        })
        .map(|(path, value)| format!("{} = {}", path.join("."), show_value(value)))
}

/// Old names of fields that configs may still use (serde aliases), with the names they are
/// written back under: `(table, old, new)`.
const ALIASES: [(&str, &str, &str); 1] = [("learner", "n_perceptual", "cycle_length")];

/// The path under which the field at `path` is written back: an old name replaced by its new one.
fn written_name(path: &[String]) -> Vec<String> {
    let mut path = path.to_vec();
    if let [table, key] = &mut path[..] {
        if let Some(&(_, _, new)) = ALIASES.iter().find(|(t, old, _)| t == table && old == key) {
            *key = new.to_string();
        }
    }
    path
}

/// The task's fields that a written config leaves out at their default: the blocks task's
/// `[task.noise]` (every field 0), `[task.teacher]` (K = 0 and h = 0) and `goal = "hold-green"`
/// (the paper's), and the chain task's `reveal = false`.
const TASK_FIELDS_SKIPPED_AT_DEFAULT: [&str; 4] = ["noise", "teacher", "goal", "reveal"];

/// Whether `path` of `doc` is in one of [`TASK_FIELDS_SKIPPED_AT_DEFAULT`] given explicitly at
/// its default: the config written back (`back`) with that field of `doc` put in reads as the
/// same `config`. Each is a field of one task kind (the other refuses it as unknown), so a
/// field that changes nothing is one at its default, not one that is ignored.
fn explicit_task_default(
    doc: &toml::Table,
    back: &toml::Table,
    config: &ExperimentConfig,
    path: &[String],
) -> bool {
    let [task, name, ..] = path else {
        return false;
    };
    if task != "task" || !TASK_FIELDS_SKIPPED_AT_DEFAULT.contains(&name.as_str()) {
        return false;
    }
    let Some(given) = lookup(doc, &path[..2]) else {
        return false;
    };
    let mut with = back.clone();
    match with.get_mut("task").and_then(toml::Value::as_table_mut) {
        Some(t) => {
            t.insert(name.clone(), given.clone());
        }
        None => return false,
    }
    toml::Value::Table(with)
        .try_into::<ExperimentConfig>()
        .is_ok_and(|c| c == *config)
}

/// The first field of `doc` that deserializing `config` did not read (it is absent when `config`
/// is written back), e.g. a parameter under `kind = "random"` or `kind = "full"`.
fn ignored_field(doc: &toml::Table, config: &ExperimentConfig) -> Option<ConfigError> {
    let back: toml::Table = toml::from_str(&toml::to_string(config).ok()?).ok()?;
    let mut all = Vec::new();
    leaves(doc, &mut Vec::new(), &mut all);
    let (path, value) = all.iter().find(|(p, _)| {
        lookup(&back, &written_name(p)).is_none()
            && !explicit_skipped_default(doc, p)
            && !explicit_task_default(doc, &back, config, p)
    })?;
    let parent = &path[..path.len() - 1];
    let kind = lookup(doc, &[parent, &["kind".to_string()]].concat())
        .and_then(toml::Value::as_str)
        .map_or(String::new(), |k| format!(" of kind = {k:?}"));
    let table = if parent.is_empty() {
        "the top level".to_string()
    } else {
        format!("[{}]{kind}", parent.join("."))
    };
    Some(field(
        &path.join("."),
        show_value(value),
        &format!("unknown field: {table} has no such field (it would be ignored); remove it"),
    ))
}

/// The lion's fields that a written config leaves out at their default (`skip_serializing_if`),
/// with that default: `oracle = "off"`, and the tables `[learner.cycle]` of `kind = "fixed"` and
/// `[learner.exploration]` of `kind = "constant"`.
const SKIPPED_DEFAULTS: &[(&str, &str)] = &[
    ("oracle", "off"),
    ("cycle", "fixed"),
    ("exploration", "constant"),
];

/// Whether `path` of `doc` is a lion field of [`SKIPPED_DEFAULTS`] given explicitly at its
/// default (for a table: the table or its `kind`, not any other field of it): read, not ignored,
/// though the config written back leaves it out.
fn explicit_skipped_default(doc: &toml::Table, path: &[String]) -> bool {
    let [learner, name, rest @ ..] = path else {
        return false;
    };
    let lion = lookup(doc, &["learner".to_string(), "kind".to_string()])
        .and_then(toml::Value::as_str)
        == Some("lion");
    lion && learner == "learner"
        && SKIPPED_DEFAULTS.iter().any(|&(field, default)| {
            name == field
                && match lookup(doc, &path[..2]) {
                    Some(toml::Value::String(v)) => rest.is_empty() && v == default,
                    Some(toml::Value::Table(t)) => {
                        t.get("kind").and_then(toml::Value::as_str) == Some(default)
                            && (rest.is_empty() || rest == ["kind"])
                    }
                    _ => false,
                }
        })
}

impl ExperimentConfig {
    /// Parses a TOML config; unknown or ignored fields are refused by name, a value of the wrong
    /// type or out of its integer type's range is reported with its field's path. The result is
    /// checked.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let doc: toml::Table = toml::from_str(text).map_err(|e: toml::de::Error| {
            ConfigError::Toml(match locate_bad_number(text, &e) {
                Some(located) => format!("{located}\n{}", e.to_string().trim_end()),
                None => e.to_string(),
            })
        })?;
        let config: Self = toml::from_str(text).map_err(|e: toml::de::Error| {
            let message = e.message().trim();
            let located = locate_bad_kind(&doc, message).or_else(|| {
                let located = locate_error(&doc)?;
                let hint = field_range(&doc, &located, message)
                    .unwrap_or_else(|| type_hint(message).to_string());
                Some((located, hint))
            });
            ConfigError::Toml(match located {
                Some((located, hint)) => {
                    format!(
                        "{located}: {message}{hint}\n{}",
                        where_in(text, &located, &e)
                    )
                }
                None => e.to_string(),
            })
        })?;
        if let Some(e) = ignored_field(&doc, &config) {
            return Err(e);
        }
        config.validate()?;
        Ok(config)
    }

    /// The config as TOML (what `--dump-config` prints), after checking it
    /// ([`ExperimentConfig::validate`]): an unchecked config may not serialize (TOML integers
    /// stop at `i64::MAX`), so a bad field is an error here. [`Experiment::to_toml`] is the
    /// infallible form for a checked config.
    pub fn to_toml(&self) -> Result<String, ConfigError> {
        self.validate()?;
        Ok(serialize_checked(self))
    }

    /// The first field, as its TOML path (`learner.alpha`, `runs`), in which `self` and `other`
    /// differ, with both values as TOML writes them (`self`'s first); `None` if they are equal. A
    /// field one of them has and the other not (another learner's) reads `(none)` there.
    pub fn first_difference(&self, other: &ExperimentConfig) -> Option<(String, String, String)> {
        fn walk(
            path: &str,
            a: Option<&toml::Value>,
            b: Option<&toml::Value>,
        ) -> Option<(String, String, String)> {
            match (a, b) {
                (Some(toml::Value::Table(x)), Some(toml::Value::Table(y))) => {
                    // The name first and the description last: the fields that say most.
                    let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
                    keys.sort_by_key(|k| {
                        (
                            usize::from(k.as_str() != "name")
                                + usize::from(k.as_str() == "description"),
                            k.as_str(),
                        )
                    });
                    keys.dedup();
                    keys.into_iter().find_map(|k| {
                        let p = if path.is_empty() {
                            k.clone()
                        } else {
                            format!("{path}.{k}")
                        };
                        walk(&p, x.get(k), y.get(k))
                    })
                }
                (x, y) if x == y => None,
                (x, y) => {
                    let show =
                        |v: Option<&toml::Value>| v.map_or("(none)".to_string(), |v| v.to_string());
                    Some((path.to_string(), show(x), show(y)))
                }
            }
        }
        let tree = |c: &ExperimentConfig| toml::Value::try_from(c).ok();
        walk("", tree(self).as_ref(), tree(other).as_ref())
    }

    /// Checks the config and, if every field is in range, makes it an [`Experiment`], the only
    /// thing the runner runs. The error names the first bad field, its value and what is allowed
    /// ([`ExperimentConfig::validate`]).
    pub fn check(self) -> Result<Experiment, ConfigError> {
        self.validate()?;
        Ok(Experiment(self))
    }

    /// Checks every field against its documented range (docs/reliability.md has the table),
    /// without making an [`Experiment`].
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.name.is_empty()
            || self.name.chars().count() > MAX_NAME_LEN
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            let shown: String = self.name.chars().take(MAX_NAME_LEN + 1).collect();
            return Err(field(
                "name",
                format!("{shown:?}"),
                &format!(
                    "must be 1 to {MAX_NAME_LEN} characters, only letters, digits, '-' and '_'"
                ),
            ));
        }
        count_in("runs", self.runs, MAX_RUNS)?;
        count_in("trials", self.trials, MAX_TRIALS)?;
        let total = self.runs as u64 * self.trials as u64;
        if total > MAX_TOTAL_TRIALS {
            return Err(field(
                "trials",
                self.trials,
                &format!(
                    "runs x trials = {} x {} = {total} must be <= {MAX_TOTAL_TRIALS} \
                     (the data file holds every record)",
                    self.runs, self.trials
                ),
            ));
        }
        if let Some(e) = self.evaluation {
            self.check_evaluation(e)?;
        }
        if self.seed > MAX_SEED {
            return Err(field(
                "seed",
                self.seed,
                &format!("must be in 0..={MAX_SEED} (TOML integers are signed 64-bit)"),
            ));
        }
        count_in("n_quit", self.n_quit, MAX_N_QUIT)?;
        if self.max_actions < self.n_quit || self.max_actions > MAX_ACTIONS {
            return Err(field(
                "max_actions",
                self.max_actions,
                &format!(
                    "must be in n_quit..={MAX_ACTIONS} = {}..={MAX_ACTIONS}",
                    self.n_quit
                ),
            ));
        }
        let reward_range = format!("must be finite, > 0 and <= {MAX_GOAL_REWARD:e}");
        let reward_ok = |r: f64| r.is_finite() && r > 0.0 && r <= MAX_GOAL_REWARD;
        match self.task {
            TaskConfig::Blocks {
                generator,
                goal,
                goal_reward,
                noise,
                teacher,
                ..
            } => {
                if !reward_ok(goal_reward) {
                    return Err(field("task.goal_reward", num(goal_reward), &reward_range));
                }
                for (name, p) in [
                    ("task.noise.slip", noise.slip),
                    ("task.noise.tip", noise.tip),
                    ("task.noise.jitter", noise.jitter),
                ] {
                    if !(0.0..=1.0).contains(&p) {
                        return Err(field(name, num(p), "must be in [0, 1]"));
                    }
                }
                if !(teacher.reward.is_finite()
                    && teacher.reward >= 0.0
                    && teacher.reward <= MAX_GOAL_REWARD)
                {
                    return Err(field(
                        "task.teacher.reward",
                        num(teacher.reward),
                        &format!("must be finite, >= 0 and <= {MAX_GOAL_REWARD:e}"),
                    ));
                }
                if teacher.is_active() && !crate::runner::has_labels(&self.task) {
                    return Err(field(
                        "task.teacher.trials",
                        teacher.trials,
                        &format!(
                            "must be 0 for this task: the teacher's optimal distances are \
                             enumerated exactly, which is done only for blocks tasks with a \
                             class-uniform or unbiased generator of at most {} blocks",
                            crate::runner::MAX_LABELLED_BLOCKS
                        ),
                    ));
                }
                let n = match generator {
                    PileGenerator::ClassUniform { n_blocks }
                    | PileGenerator::Unbiased { n_blocks } => n_blocks,
                    PileGenerator::Outliers {
                        n_blocks,
                        min_outliers,
                        max_outliers,
                    } => {
                        if min_outliers > max_outliers {
                            return Err(field(
                                "task.generator.min_outliers",
                                min_outliers,
                                &format!("must be <= max_outliers = {max_outliers}"),
                            ));
                        }
                        if n_blocks as u32 + max_outliers as u32 > MAX_PILE_BLOCKS {
                            return Err(field(
                                "task.generator.max_outliers",
                                max_outliers,
                                &format!(
                                    "n_blocks + max_outliers = {n_blocks} + {max_outliers} \
                                     must be <= {MAX_PILE_BLOCKS}"
                                ),
                            ));
                        }
                        n_blocks
                    }
                };
                count_in("task.generator.n_blocks", n.into(), MAX_PILE_BLOCKS)?;
                if goal != Goal::HoldGreen {
                    let max = crate::runner::MAX_LABELLED_BLOCKS;
                    let small = match generator {
                        PileGenerator::ClassUniform { n_blocks }
                        | PileGenerator::Unbiased { n_blocks } => (2..=max).contains(&n_blocks),
                        PileGenerator::Outliers { .. } => false,
                    };
                    if !small {
                        return Err(field(
                            "task.goal",
                            goal.name(),
                            &format!(
                                "needs a class-uniform or unbiased generator of 2 to {max} blocks \
                                 (its classes and optimal steps are found by exhaustive search); \
                                 only \"hold-green\" takes any generator"
                            ),
                        ));
                    }
                }
            }
            TaskConfig::Chain {
                length,
                aliased,
                goal_reward,
                fixed_policy,
                aliased_pairs,
                ..
            } => {
                check_chain_aliasing(length, aliased, aliased_pairs)?;
                if !reward_ok(goal_reward) {
                    return Err(field("task.goal_reward", num(goal_reward), &reward_range));
                }
                if matches!(self.learner, LearnerConfig::Random) {
                    return Err(field(
                        "learner.kind",
                        format!("{:?}", self.learner.kind()),
                        "a chain experiment records action values (chain.csv), which the random \
                         agent has none of; use \"plain-q\", \"lion\", \
                         \"variance-subtraction\", \"sarsa-lambda\", \"sarsa-lambda-overt\", \
                         \"windowed-q\", \
                         \"full-state-q\" or \"usm\"",
                    ));
                }
                if fixed_policy && !matches!(self.learner, LearnerConfig::PlainQ(_)) {
                    return Err(field(
                        "task.fixed_policy",
                        fixed_policy,
                        &format!(
                            "only kind = \"plain-q\" can hold its policy at a_r (Figure 6b); \
                             with kind = {:?} set fixed_policy = false",
                            self.learner.kind()
                        ),
                    ));
                }
            }
        }
        let (initial_value, cycle_length) = match self.learner {
            LearnerConfig::Lion(p) => {
                p.check().map_err(learner_error)?;
                (Some(p.initial_value), Some(p.cycle_length))
            }
            LearnerConfig::PlainQ(p) => {
                p.check().map_err(learner_error)?;
                (Some(p.initial_value), None)
            }
            LearnerConfig::VarianceSubtraction(p) => {
                p.check().map_err(learner_error)?;
                (None, Some(p.cycle_length))
            }
            LearnerConfig::Random => (None, None),
            LearnerConfig::SarsaLambda(p) => {
                p.check().map_err(learner_error)?;
                (Some(p.initial_value), None)
            }
            LearnerConfig::SarsaLambdaOvert(p) => {
                p.check().map_err(learner_error)?;
                (Some(p.initial_value), Some(p.cycle_length))
            }
            LearnerConfig::WindowedQ(p) => {
                p.check().map_err(learner_error)?;
                (Some(p.initial_value), None)
            }
            LearnerConfig::FullStateQ(p) => {
                p.check().map_err(learner_error)?;
                (Some(p.initial_value), None)
            }
            LearnerConfig::Usm(p) => {
                p.check().map_err(learner_error)?;
                (Some(p.initial_value), None)
            }
        };
        if let Some(v) = initial_value.filter(|v| v.abs() > MAX_ABS_INITIAL_VALUE) {
            return Err(field(
                "learner.initial_value",
                num(v),
                &format!("must be in [-{MAX_ABS_INITIAL_VALUE:e}, {MAX_ABS_INITIAL_VALUE:e}]"),
            ));
        }
        if let Some(n) = cycle_length.filter(|&n| n > self.max_actions) {
            return Err(field(
                "learner.cycle_length",
                n,
                &format!(
                    "must be in 0..=max_actions = 0..={} (a perceptual cycle runs whole)",
                    self.max_actions
                ),
            ));
        }
        if let LearnerConfig::Lion(LionParams {
            cycle: Cycle::Variable { cap, .. },
            cycle_length,
            ..
        }) = self.learner
        {
            if cap > self.max_actions {
                return Err(field(
                    "learner.cycle.cap",
                    cap,
                    &format!(
                        "must be in cycle_length..=max_actions = {cycle_length}..={}",
                        self.max_actions
                    ),
                ));
            }
        }
        if let LearnerConfig::Lion(p) = self.learner {
            if !p.oracle.is_off() && !crate::runner::has_labels(&self.task) {
                return Err(field(
                    "learner.oracle",
                    format!("{:?}", p.oracle.name()),
                    &format!(
                        "must be \"off\" for this task: an oracle lion (\"suppression\", \"view\", \
                         \"both\") reads the exact consistency labels, which exist only for blocks \
                         tasks with a class-uniform or unbiased generator of at most {} blocks",
                        crate::runner::MAX_LABELLED_BLOCKS
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Checks which chain states are aliased: exactly one of `task.aliased` and
/// `task.aliased_pairs`; with `aliased`, the length the paper's pair needs; with `aliased_pairs`,
/// every pair `[a, b]` with a < b < length and no state in two pairs.
fn check_chain_aliasing(
    length: u8,
    aliased: Option<bool>,
    pairs: Option<AliasedPairs>,
) -> Result<(), ConfigError> {
    let pairs = match (aliased, pairs) {
        (Some(_), Some(p)) => {
            let shown: Vec<String> = p
                .as_slice()
                .iter()
                .map(|(a, b)| format!("[{a}, {b}]"))
                .collect();
            return Err(field(
                "task.aliased_pairs",
                format!("[{}]", shown.join(", ")),
                "give either task.aliased or task.aliased_pairs, not both (aliased = true is \
                 aliased_pairs = [[2, 5]], aliased = false is aliased_pairs = [])",
            ));
        }
        (None, None) => {
            return Err(field(
                "task.aliased",
                "(missing)",
                "a chain task needs task.aliased = true or false, or task.aliased_pairs = \
                 [[a, b], ...]",
            ))
        }
        (Some(true), None) => {
            if length < MIN_CHAIN_LENGTH {
                return Err(field(
                    "task.length",
                    length,
                    &format!(
                        "must be in {MIN_CHAIN_LENGTH}..=255 with task.aliased = true (the \
                         paper's chain, whose aliased pair is s2 and s5); with nothing aliased \
                         (task.aliased = false) any length in 1..=255"
                    ),
                ));
            }
            return Ok(());
        }
        // `aliased = false` is `aliased_pairs = []`: nothing aliased, any length.
        (Some(false), None) => {
            if length == 0 {
                return Err(field("task.length", length, "must be in 1..=255"));
            }
            return Ok(());
        }
        (None, Some(p)) => p,
    };
    if length == 0 {
        return Err(field("task.length", length, "must be in 1..=255"));
    }
    let mut first_pair: Vec<Option<usize>> = vec![None; length as usize];
    for (i, &(a, b)) in pairs.as_slice().iter().enumerate() {
        let name = format!("task.aliased_pairs[{i}]");
        let shown = format!("[{a}, {b}]");
        if a >= b || b >= length {
            return Err(field(
                &name,
                shown,
                &format!(
                    "must be [a, b] with a < b < length = {length}: two non-goal states \
                     s0..s{}, the smaller first (s_b is seen as s_a)",
                    length - 1
                ),
            ));
        }
        for state in [a, b] {
            if let Some(j) = first_pair[state as usize] {
                return Err(field(
                    &name,
                    shown,
                    &format!(
                        "s{state} is already in task.aliased_pairs[{j}]; a state may be in one \
                         pair only"
                    ),
                ));
            }
            first_pair[state as usize] = Some(i);
        }
    }
    Ok(())
}

impl ExperimentConfig {
    /// The ranges of [`EvaluationConfig`]'s fields, given the rest of the config.
    fn check_evaluation(&self, e: EvaluationConfig) -> Result<(), ConfigError> {
        if !matches!(self.task, TaskConfig::Blocks { .. }) {
            return Err(field(
                "evaluation",
                "(a table)",
                "greedy evaluation trials are for blocks tasks; remove [evaluation] from a chain \
                 experiment",
            ));
        }
        if e.every == 0 || e.every > self.trials {
            return Err(field(
                "evaluation.every",
                e.every,
                &format!("must be in 1..=trials = 1..={}", self.trials),
            ));
        }
        count_in("evaluation.trials", e.trials, MAX_EVALUATION_TRIALS)?;
        let total = self.runs as u64 * (self.trials / e.every) as u64 * e.trials as u64;
        if total > MAX_TOTAL_TRIALS {
            return Err(field(
                "evaluation.trials",
                e.trials,
                &format!(
                    "runs x (trials / every) x evaluation trials = {} x {} x {} = {total} must \
                     be <= {MAX_TOTAL_TRIALS} (every evaluation record is held in memory while the \
                     result is assembled)",
                    self.runs,
                    self.trials / e.every,
                    e.trials
                ),
            ));
        }
        Ok(())
    }

    /// The evaluations of a run: after how many learning trials each one comes (empty without
    /// [`ExperimentConfig::evaluation`]).
    pub fn evaluation_points(&self) -> Vec<u32> {
        match self.evaluation {
            None => Vec::new(),
            Some(e) => (1..=self.trials / e.every).map(|k| k * e.every).collect(),
        }
    }
}

/// An experiment config that passed [`ExperimentConfig::check`]: every field in its range, the
/// learner fitting the task. The runner (`crate::runner`, `crate::run`) takes only this type, so
/// an unchecked config cannot reach it. It reads as its config (`Deref`); to change a field, take
/// the config back ([`Experiment::into_config`]), change it and check it again.
#[derive(Clone, Debug, PartialEq)]
pub struct Experiment(ExperimentConfig);

impl Experiment {
    /// The checked config.
    pub fn config(&self) -> &ExperimentConfig {
        &self.0
    }

    /// The config, to change and check again.
    pub fn into_config(self) -> ExperimentConfig {
        self.0
    }

    /// The checked config as TOML (what `--dump-config` prints and `config.toml` holds).
    pub fn to_toml(&self) -> String {
        serialize_checked(&self.0)
    }
}

/// The TOML of a config that passed [`ExperimentConfig::validate`]: every checked field fits TOML
/// (the seed is at most `i64::MAX`).
fn serialize_checked(config: &ExperimentConfig) -> String {
    toml::to_string(config).expect("checked configs serialize (seed <= i64::MAX)")
}

impl std::ops::Deref for Experiment {
    type Target = ExperimentConfig;

    fn deref(&self) -> &ExperimentConfig {
        &self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_named_experiment_is_valid_and_round_trips_through_toml() {
        let all = named_experiments();
        assert_eq!(
            all.len(),
            12 + noise_experiments().len()
                + cycle_experiments().len()
                + learner_experiments().len()
                + 1 // sarsa-lambda-overt
                + OTHER_GOALS.len() * COMPARED_LEARNERS.len()
                + chain_long_experiments().len()
        );
        for c in all {
            c.validate().unwrap();
            let back = ExperimentConfig::from_toml(&c.to_toml().unwrap()).unwrap();
            assert_eq!(back, c);
        }
    }

    /// The literals of the Section 6 experiments are the formulas they are documented by, at the
    /// calibrated γ.
    #[test]
    fn the_noise_threshold_and_teacher_reward_follow_from_gamma() {
        let g = calibrated_lion().gamma;
        assert!((NOISE_THRESHOLD - ((1.0 - g) + (1.0 - g * g)) / 2.0).abs() < 1e-12);
        assert!((TEACHER_REWARD - (1.0 - g) * 5000.0).abs() < 1e-9);
    }

    #[test]
    fn bad_values_name_their_field() {
        let mut c = named("lion").unwrap();
        c.runs = 0;
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("runs = 0"));
        let mut c = named("lion").unwrap();
        if let LearnerConfig::Lion(p) = &mut c.learner {
            p.alpha_prime = 0.9;
        }
        let e = c.clone().check().unwrap_err().to_string();
        assert!(e.starts_with("learner.alpha_prime = 0.9"), "{e}");
        assert_eq!(c.validate().unwrap_err().to_string(), e);
        let text = named("lion")
            .unwrap()
            .to_toml()
            .unwrap()
            .replace("n_quit = 30", "n_quit = 30\nbogus = 1");
        let e = ExperimentConfig::from_toml(&text).unwrap_err().to_string();
        assert!(e.contains("bogus"), "{e}");
        let text = named("lion")
            .unwrap()
            .to_toml()
            .unwrap()
            .replace("[learner]\n", "[learner]\nalfa = 1\n");
        let e = ExperimentConfig::from_toml(&text).unwrap_err().to_string();
        assert!(e.contains("alfa"), "{e}");
        assert!(named("lions")
            .unwrap_err()
            .to_string()
            .contains("lion-outliers"));
    }

    #[test]
    fn numbers_the_toml_parser_refuses_are_located_by_their_path() {
        let first_line = |text: &str| {
            let e = ExperimentConfig::from_toml(text).unwrap_err().to_string();
            e.lines().next().unwrap().to_string()
        };
        // At the end of the text, inside an inline table, in an array, with underscores.
        assert_eq!(
            first_line("seed = 1\nruns = -9_223_372_036_854_775_809"),
            "runs = -9_223_372_036_854_775_809: number too small to fit in target type (TOML \
             integers are in -9223372036854775808..=9223372036854775807)"
        );
        assert!(
            first_line("task = { kind = \"chain\", goal_reward = 1e400 }\n")
                .starts_with("task.goal_reward = 1e400: invalid floating-point number (beyond")
        );
        assert!(first_line("[task]\naliased_pairs = [[1, 2], [3, 1e999]]\n")
            .starts_with("task.aliased_pairs[1][1] = 1e999: "));
        // Other parse errors keep toml's own message; so does a float that is malformed but
        // within range.
        for text in ["runs = = 2\n", "alpha = 1.e5\n", "runs = 0x\n"] {
            assert!(first_line(text).starts_with("TOML parse error"), "{text}");
        }
    }

    #[test]
    fn the_first_difference_of_two_configs_is_named_by_its_path() {
        let lion = named("lion").unwrap();
        assert_eq!(lion.first_difference(&lion), None);
        let mut faster = lion.clone();
        if let LearnerConfig::Lion(p) = &mut faster.learner {
            p.alpha = 0.2;
        }
        assert_eq!(
            lion.first_difference(&faster),
            Some(("learner.alpha".into(), "0.1".into(), "0.2".into()))
        );
        let (d, a, b) = lion.first_difference(&named("plain-q").unwrap()).unwrap();
        assert_eq!(
            (d.as_str(), a.as_str(), b.as_str()),
            ("name", "\"lion\"", "\"plain-q\"")
        );
    }

    #[test]
    fn a_located_error_names_the_line_of_its_key_once() {
        let text = serialize_checked(&named("lion").unwrap()).replacen("alpha = ", "alpah = ", 1);
        let line = text.lines().position(|l| l.starts_with("alpah")).unwrap() + 1;
        let e = ExperimentConfig::from_toml(&text).unwrap_err().to_string();
        assert!(
            e.starts_with("learner.alpah = 0.1: unknown field `alpah`"),
            "{e}"
        );
        assert!(e.contains(&format!("\nat line {line}: alpah = 0.1")), "{e}");
        assert_eq!(e.matches("unknown field").count(), 1, "{e}");
        // Dotted keys and an inline table: the line, or the reader's snippet without its
        // repetition of the message.
        let dotted = "name = \"x\"\n[task]\nkind = \"blocks\"\ngenerator.kind = \"class-uniform\"\ngenerator.n_blocks = \"four\"\n";
        let e = ExperimentConfig::from_toml(dotted).unwrap_err().to_string();
        assert!(
            e.contains("at line 5: generator.n_blocks = \"four\""),
            "{e}"
        );
        // A multi-line string's lines are not keys.
        let text = "name = \"x\"\ndescription = \"\"\"\nruns = 200 in the paper\n\"\"\"\nruns = \"many\"\n";
        let e = ExperimentConfig::from_toml(text).unwrap_err().to_string();
        assert!(e.contains("at line 5: runs = \"many\""), "{e}");
        // Nor are a multi-line array's rows headers.
        let text = "name = \"x\"\n[task]\nkind = \"chain\"\naliased_pairs = [\n  [2, 5],\n]\ngoal_reward = \"a\"\n";
        let e = ExperimentConfig::from_toml(text).unwrap_err().to_string();
        assert!(e.contains("at line 7: goal_reward = \"a\""), "{e}");
        let inline = "name = \"x\"\ntask = { kind = \"chain\", goal_reward = \"a\" }\n";
        let e = ExperimentConfig::from_toml(inline).unwrap_err().to_string();
        assert!(e.contains("TOML parse error at line 2"), "{e}");
        assert_eq!(e.matches("invalid type").count(), 1, "{e}");
    }

    #[test]
    fn a_field_left_out_at_its_default_may_be_written_at_its_default() {
        let lion = named("lion").unwrap();
        let text = lion
            .to_toml()
            .unwrap()
            .replace("[learner]\n", "[learner]\noracle = \"off\"\n");
        assert_eq!(ExperimentConfig::from_toml(&text).unwrap(), lion);
        // Under kind = "random" a non-default oracle is still a field that would be ignored.
        let random = named("random").unwrap().to_toml().unwrap();
        let bad = random.replace("[learner]\n", "[learner]\noracle = \"both\"\n");
        let e = ExperimentConfig::from_toml(&bad).unwrap_err().to_string();
        assert!(
            e.starts_with("learner.oracle = \"both\": unknown field"),
            "{e}"
        );
    }

    #[test]
    fn the_task_noise_and_teacher_may_be_written_off() {
        let lion = named("lion").unwrap();
        let off = format!(
            "{}\n[task.noise]\nslip = 0.0\njitter = 0.0\n\n[task.teacher]\ntrials = 0\nreward = 0.0\n",
            lion.to_toml().unwrap()
        );
        assert_eq!(ExperimentConfig::from_toml(&off).unwrap(), lion);
        let on = format!("{}\n[task.noise]\nslip = 0.5\n", lion.to_toml().unwrap());
        let noisy = ExperimentConfig::from_toml(&on).unwrap();
        assert!(noisy
            .to_toml()
            .unwrap()
            .contains("[task.noise]\nslip = 0.5\n"));
        let typo = format!("{}\n[task.noise]\nslp = 0.0\n", lion.to_toml().unwrap());
        let e = ExperimentConfig::from_toml(&typo).unwrap_err().to_string();
        assert!(e.contains("slp"), "{e}");
    }

    /// The lion's `cycle` and `exploration` are left out of a config at their defaults (so every
    /// existing config.toml is unchanged), written when set, read back, and checked by name.
    #[test]
    fn cycle_and_exploration_are_written_only_when_set_and_checked_by_name() {
        for c in named_experiments() {
            let text = c.to_toml().unwrap();
            let set = [names::LION_VARIABLE_CYCLE, names::LION_SINGLE_CYCLE];
            // The comparison's runs on other goals carry their base experiment's learner.
            let base = OTHER_GOALS
                .iter()
                .find_map(|(_, suffix)| c.name.strip_suffix(&format!("-{suffix}")))
                .unwrap_or(&c.name);
            assert_eq!(
                text.contains("[learner.cycle]"),
                set.contains(&base),
                "{}",
                c.name
            );
            let decaying = c.name == names::LION_DECAYING;
            assert_eq!(
                text.contains("[learner.exploration]"),
                decaying,
                "{}",
                c.name
            );
        }
        let variable = named(names::LION_VARIABLE_CYCLE)
            .unwrap()
            .to_toml()
            .unwrap();
        assert!(
            variable
                .ends_with("[learner.cycle]\nkind = \"variable\"\nmin = 0\ncap = 8\nwindow = 3\n"),
            "{variable}"
        );
        let single = named(names::LION_SINGLE_CYCLE).unwrap().to_toml().unwrap();
        assert!(single.ends_with("[learner.cycle]\nkind = \"single\"\ncap = 8\n"));
        let decaying = named(names::LION_DECAYING).unwrap().to_toml().unwrap();
        assert!(decaying.contains(
            "[learner.exploration]\nkind = \"linear\"\ntrials = 500\np_end = 1.0\np_prime_end = 1.0\n"
        ));
        // Giving the defaults explicitly reads as the default config.
        let lion = named(names::LION).unwrap();
        let explicit = format!(
            "{}\n[learner.cycle]\nkind = \"fixed\"\n\n[learner.exploration]\nkind = \"constant\"\n",
            lion.to_toml()
                .unwrap()
                .replace("[learner]\n", "[learner]\noracle = \"off\"\n")
        );
        assert_eq!(ExperimentConfig::from_toml(&explicit).unwrap(), lion);
        let refused = |text: &str, from: &str, to: &str| {
            let changed = text.replace(from, to);
            assert_ne!(changed, text, "{from} is in the config");
            ExperimentConfig::from_toml(&changed)
                .unwrap_err()
                .to_string()
        };
        let cases = [
            (
                &variable,
                "min = 0",
                "min = 5",
                "learner.cycle.min = 5: must be in 0..=cycle_length = 0..=4",
            ),
            (
                &variable,
                "cap = 8",
                "cap = 3",
                "learner.cycle.cap = 3: must be >= cycle_length = 4",
            ),
            (
                &variable,
                "cap = 8",
                "cap = 301",
                "learner.cycle.cap = 301: must be in cycle_length..=max_actions = 4..=300",
            ),
            (
                &variable,
                "window = 3",
                "window = 0",
                "learner.cycle.window = 0: must be >= 1",
            ),
            (
                &decaying,
                "trials = 500",
                "trials = 0",
                "learner.exploration.trials = 0: must be >= 1",
            ),
            (
                &decaying,
                "p_end = 1.0",
                "p_end = 1.5",
                "learner.exploration.p_end = 1.5: must be in [0, 1]",
            ),
            (
                &decaying,
                "p_prime_end = 1.0",
                "p_prime_end = -1.0",
                "learner.exploration.p_prime_end = -1: must be in [0, 1]",
            ),
            (
                &decaying,
                "kind = \"linear\"\ntrials = 500",
                "kind = \"exponential\"\nhalf_life = 0.0",
                "learner.exploration.half_life = 0: must be finite and > 0",
            ),
        ];
        for (text, from, to, message) in cases {
            assert_eq!(refused(text, from, to), message);
        }
        // Unknown kinds, fields of another kind and unknown fields are refused by their path.
        let e = refused(&single, "kind = \"single\"", "kind = \"sometimes\"");
        assert!(
            e.contains("learner.cycle.kind") && e.contains("sometimes"),
            "{e}"
        );
        let e = refused(&single, "cap = 8", "cap = 8\nwindow = 3");
        assert!(e.contains("learner.cycle.window"), "{e}");
        let e = refused(&variable, "window = 3", "window = 3\nbogus = 1");
        assert!(e.contains("bogus"), "{e}");
        let e = refused(&decaying, "trials = 500", "trials = 500\nhalf_life = 3.0");
        assert!(e.contains("learner.exploration.half_life"), "{e}");
        let e = refused(&variable, "kind = \"variable\"\n", "kind = \"fixed\"\n");
        let ignored = "unknown field: [learner.cycle] of kind = \"fixed\" has no such field";
        assert!(
            e.starts_with("learner.cycle.cap = 8: ") && e.contains(ignored),
            "{e}"
        );
    }

    #[test]
    fn evaluation_is_left_out_when_absent_and_its_ranges_are_checked() {
        let lion = named("lion").unwrap();
        assert!(!lion.to_toml().unwrap().contains("evaluation"));
        let with = |every, trials| ExperimentConfig {
            evaluation: Some(EvaluationConfig { every, trials }),
            ..lion.clone()
        };
        let c = with(250, 20);
        let text = c.to_toml().unwrap();
        assert!(
            text.contains("[evaluation]\nevery = 250\ntrials = 20\n"),
            "{text}"
        );
        assert_eq!(ExperimentConfig::from_toml(&text).unwrap(), c);
        assert_eq!(c.evaluation_points(), vec![250, 500, 750, 1000]);
        assert_eq!(with(300, 1).evaluation_points(), vec![300, 600, 900]);
        assert_eq!(with(1000, 1).evaluation_points(), vec![1000]);
        let err = |c: ExperimentConfig| c.validate().unwrap_err().to_string();
        assert_eq!(
            err(with(0, 5)),
            "evaluation.every = 0: must be in 1..=trials = 1..=1000"
        );
        assert!(err(with(1001, 5)).starts_with("evaluation.every = 1001: "));
        assert!(err(with(10, 0)).starts_with("evaluation.trials = 0: must be in 1..="));
        // 200 runs x 1000 evaluations x 100 trials = 2e7 records: too many.
        assert!(err(with(1, 100)).contains("must be <= 10000000"));
        let chain = ExperimentConfig {
            evaluation: Some(EvaluationConfig {
                every: 1,
                trials: 1,
            }),
            ..named("chain-fixed").unwrap()
        };
        assert!(err(chain)
            .starts_with("evaluation = (a table): greedy evaluation trials are for blocks tasks"));
        let typo = text.replace("every = 250", "evry = 250");
        let e = ExperimentConfig::from_toml(&typo).unwrap_err().to_string();
        assert!(e.contains("evry"), "{e}");
    }

    /// Configs written before `n_perceptual` became `cycle_length` and the two-valued readings
    /// became enums still read, as the same config; the new names read too.
    #[test]
    fn old_field_names_and_bool_readings_still_read() {
        for name in ["lion", "lion-literal", "variance-subtraction"] {
            let c = named(name).unwrap();
            let text = c.to_toml().unwrap();
            assert!(text.contains("\ncycle_length = 4\n"), "{text}");
            let old = text.replace("\ncycle_length = ", "\nn_perceptual = ");
            assert_eq!(ExperimentConfig::from_toml(&old).unwrap(), c, "{name}");
            let named_values = text
                .replace("restore_view = true", "restore_view = \"lions-view\"")
                .replace("restore_view = false", "restore_view = \"off\"")
                .replace(
                    "non_lions_when_suppressed = true",
                    "non_lions_when_suppressed = \"move\"",
                )
                .replace("use_std = true", "use_std = \"std\"");
            assert_ne!(named_values, text);
            assert_eq!(
                ExperimentConfig::from_toml(&named_values).unwrap(),
                c,
                "{name}"
            );
        }
        let lion = named("lion").unwrap().to_toml().unwrap();
        let e = ExperimentConfig::from_toml(
            &lion.replace("restore_view = true", "restore_view = \"yes\""),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("learner.restore_view = \"yes\""), "{e}");
        assert!(e.contains("true, false, \"lions-view\" or \"off\""), "{e}");
        // An unknown field is still refused by name beside the old name of a known one.
        let old = lion.replace("\ncycle_length = ", "\nn_perceptual = ");
        let e = ExperimentConfig::from_toml(&old.replace("[learner]\n", "[learner]\nalfa = 1\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("alfa"), "{e}");
        let e = ExperimentConfig::from_toml(&old.replace("kind = \"lion\"", "kind = \"random\""))
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field") && e.contains("learner."), "{e}");
    }

    /// The error of the config `text` with `from` replaced by `to`.
    fn error_of(text: &str, from: &str, to: &str) -> String {
        let changed = text.replace(from, to);
        assert_ne!(changed, text, "{from:?} is not in the config");
        ExperimentConfig::from_toml(&changed)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn the_papers_goal_given_explicitly_is_read_as_the_default() {
        // `goal = "hold-green"` is left out of a written config; given, it is the default, so
        // that a config of another goal can be set back to the paper's.
        let lion = named("lion").unwrap();
        let text = lion.to_toml().unwrap();
        assert!(!text.contains("goal ="), "{text}");
        let explicit = text.replace(
            "\n[task.generator]",
            "goal = \"hold-green\"\n\n[task.generator]",
        );
        assert_ne!(explicit, text);
        assert_eq!(ExperimentConfig::from_toml(&explicit).unwrap(), lion);
        let other = named("lion-green-on-blue").unwrap();
        let back = other
            .to_toml()
            .unwrap()
            .replace("goal = \"green-on-blue\"", "goal = \"hold-green\"");
        let c = ExperimentConfig::from_toml(&back).unwrap();
        assert_eq!(c.task, lion.task);
        // An unknown goal is still refused, naming the allowed ones.
        let e = error_of(
            &text,
            "\n[task.generator]",
            "goal = \"hold-red\"\n\n[task.generator]",
        );
        assert!(
            e.contains("task.goal") && e.contains("green-on-blue"),
            "{e}"
        );
    }

    #[test]
    fn chain_aliasing_reads_either_field_and_writes_only_what_was_given() {
        // The paper's configs are written as before: `aliased`, no pairs, no reveal.
        let fixed = named("chain-fixed").unwrap();
        let text = fixed.to_toml().unwrap();
        assert!(text.contains("\naliased = true\n"), "{text}");
        assert!(
            !text.contains("aliased_pairs") && !text.contains("reveal"),
            "{text}"
        );
        assert_eq!(fixed.task.chain_pairs(), Some(vec![(2, 5)]));
        // aliased = true is aliased_pairs = [[2, 5]]; aliased = false is [].
        let as_pairs = text.replace("\naliased = true\n", "\naliased_pairs = [[2, 5]]\n");
        let c = ExperimentConfig::from_toml(&as_pairs).unwrap();
        assert_eq!(c.task.chain_pairs(), fixed.task.chain_pairs());
        assert!(c
            .to_toml()
            .unwrap()
            .contains("\naliased_pairs = [[2, 5]]\n"));
        let none = text.replace("\naliased = true\n", "\naliased = false\n");
        let c = ExperimentConfig::from_toml(&none).unwrap();
        assert_eq!(c.task.chain_pairs(), Some(vec![]));
        // reveal = false given explicitly is read (the default), not refused as ignored.
        let explicit = text.replace(
            "\nfixed_policy = true\n",
            "\nfixed_policy = true\nreveal = false\n",
        );
        assert_eq!(ExperimentConfig::from_toml(&explicit).unwrap(), fixed);
        // A chain has no goal to choose: `goal` is refused there as unknown.
        let e = error_of(
            &text,
            "\naliased = true\n",
            "\naliased = true\ngoal = \"hold-green\"\n",
        );
        assert!(
            e.contains("task.goal") && e.contains("unknown field"),
            "{e}"
        );
        // The long chain: pairs and reveal written and read back.
        let long = named("chain-long-lion").unwrap();
        let text = long.to_toml().unwrap();
        assert!(
            text.contains("\naliased_pairs = [[2, 5], [7, 10]]\nreveal = true\n"),
            "{text}"
        );
        assert!(!text.contains("\naliased = "), "{text}");
        assert_eq!(long.task.chain_pairs(), Some(vec![(2, 5), (7, 10)]));
        assert_eq!(ExperimentConfig::from_toml(&text).unwrap(), long);
    }

    #[test]
    fn bad_chain_aliasing_is_refused_by_field() {
        let err = |c: ExperimentConfig| c.validate().unwrap_err().to_string();
        let with = |aliased: Option<bool>, pairs: Option<&[(u8, u8)]>, length: u8| {
            let mut c = named("chain-free").unwrap();
            c.task = TaskConfig::Chain {
                length,
                aliased,
                goal_reward: 5000.0,
                fixed_policy: false,
                aliased_pairs: pairs.map(|p| AliasedPairs::new(p).unwrap()),
                reveal: true,
            };
            c
        };
        let e = err(with(Some(true), Some(&[(2, 5)]), 7));
        assert!(
            e.starts_with("task.aliased_pairs = [[2, 5]]: give either"),
            "{e}"
        );
        let e = err(with(None, None, 7));
        assert!(e.starts_with("task.aliased = (missing)"), "{e}");
        let e = err(with(None, Some(&[(2, 5), (3, 7)]), 7));
        assert!(
            e.starts_with("task.aliased_pairs[1] = [3, 7]: must be [a, b] with a < b < length = 7"),
            "{e}"
        );
        let e = err(with(None, Some(&[(4, 4)]), 7));
        assert!(e.starts_with("task.aliased_pairs[0] = [4, 4]"), "{e}");
        let e = err(with(None, Some(&[(0, 1), (2, 3), (3, 6)]), 7));
        assert!(
            e.starts_with("task.aliased_pairs[2] = [3, 6]: s3 is already in task.aliased_pairs[1]"),
            "{e}"
        );
        let e = err(with(None, Some(&[]), 0));
        assert!(e.starts_with("task.length = 0: must be in 1..=255"), "{e}");
        // With `aliased = true` the paper's pair needs 6 states; with nothing aliased (either
        // spelling) or with pairs any length goes.
        let e = err(with(Some(true), None, 5));
        assert!(e.starts_with("task.length = 5: must be in 6..=255"), "{e}");
        with(Some(false), None, 3).validate().unwrap();
        let e = err(with(Some(false), None, 0));
        assert!(e.starts_with("task.length = 0: must be in 1..=255"), "{e}");
        with(None, Some(&[]), 1).validate().unwrap();
        with(None, Some(&[(0, 1), (2, 3)]), 4).validate().unwrap();
        // More pairs than any chain can hold is refused while reading.
        let many: Vec<(u8, u8)> = (0..128).map(|k| (k, k)).collect();
        assert!(AliasedPairs::new(&many)
            .unwrap_err()
            .contains("at most 127"));
        // Learners: every kind runs on the chain but the random agent; only plain Q holds its
        // policy fixed.
        let mut c = with(None, Some(&[(2, 5)]), 7);
        c.learner = LearnerConfig::Random;
        let e = err(c);
        assert!(e.starts_with("learner.kind = \"random\""), "{e}");
        let mut c = named("chain-fixed").unwrap();
        c.learner = LearnerConfig::Lion(LionParams::default());
        let e = err(c.clone());
        assert!(
            e.starts_with("task.fixed_policy = true: only kind = \"plain-q\""),
            "{e}"
        );
        if let TaskConfig::Chain { fixed_policy, .. } = &mut c.task {
            *fixed_policy = false;
        }
        c.validate().unwrap();
    }
}
