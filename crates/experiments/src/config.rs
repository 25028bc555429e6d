//! Experiment configurations: the named experiments of SPEC §9 and TOML files with the same
//! fields. A config is checked once, at the boundary ([`ExperimentConfig::check`]); each bad value
//! gets a [`ConfigError`] naming the field, the value and the allowed range.

use deictic_blocks::PileGenerator;
use deictic_learners::{
    LionParams, NonLionError, ParamError, PlainQParams, Suppression, VarianceParams,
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

fn field(field: &str, value: impl ToString, allowed: &str) -> ConfigError {
    ConfigError::Field {
        field: field.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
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
}

/// The task an experiment runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TaskConfig {
    /// The green-block task with the Figure 3 sensory-motor system.
    Blocks {
        /// How piles are drawn.
        generator: PileGenerator,
        /// The Figure 3 system's open choices.
        #[serde(default)]
        perception: Figure3Config,
        /// Reward for holding green.
        goal_reward: f64,
    },
    /// The chain of Figure 5, seen through the aliased (or transparent) perception.
    Chain {
        /// Non-goal states (the paper's 7).
        length: u8,
        /// Whether s2 and s5 are seen as one internal state.
        aliased: bool,
        /// Reward on entering the goal.
        goal_reward: f64,
        /// Whether the policy is held at a_r (Figure 6b) or free to adapt (§3 instability).
        fixed_policy: bool,
    },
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
}

/// The calibrated lion parameters shared by the lion experiments: the outcome of the calibration
/// study (`cargo xtask calibrate`, docs/reproduction.md). Two readings of Figure 7 differ from the
/// literal one: non-lion views move by their own error, and the view the lion saw is restored
/// before the overt action.
pub fn calibrated_lion() -> LionParams {
    LionParams {
        alpha: 0.1,
        alpha_prime: 0.05,
        gamma: 0.95,
        non_lion_error: NonLionError::Own,
        restore_view: true,
        ..LionParams::default()
    }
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
        perception: Figure3Config::default(),
        goal_reward: 5000.0,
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
    }
}

/// Every named experiment of SPEC §9, in report order.
pub fn named_experiments() -> Vec<ExperimentConfig> {
    let four = PileGenerator::ClassUniform { n_blocks: 4 };
    let chain = |fixed| TaskConfig::Chain {
        length: 7,
        aliased: true,
        goal_reward: 5000.0,
        fixed_policy: fixed,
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
                "chain-fixed",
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
                "chain-free",
                "Section 3: the aliased chain with the policy free to adapt; s'3 turns toward s'2,5",
                chain(false),
                LearnerConfig::PlainQ(chain_q),
            )
        },
        base(
            "lion",
            "Figures 10-14: the lion algorithm on 4-block piles",
            blocks(four),
            LearnerConfig::Lion(calibrated_lion()),
        ),
        ExperimentConfig {
            trials: 5000,
            ..base(
                "lion-long",
                "The lion experiment with 5000 trials per run: where learning ends up",
                blocks(four),
                LearnerConfig::Lion(calibrated_lion()),
            )
        },
        base(
            "lion-literal",
            "Figure 7 read literally (before calibration), for comparison with `lion`",
            blocks(four),
            LearnerConfig::Lion(literal_lion()),
        ),
        base(
            "lion-outliers",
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
                "lion-nquit40",
                "Note 12: the lion algorithm with n_quit = 40",
                blocks(four),
                LearnerConfig::Lion(calibrated_lion()),
            )
        },
        base(
            "plain-q",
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
            "variance-subtraction",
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
            "lion-no-suppression",
            "Ablation: the lion architecture without suppression",
            blocks(four),
            LearnerConfig::Lion(LionParams {
                suppression: Suppression::Off,
                ..calibrated_lion()
            }),
        ),
        base(
            "random",
            "Figure 11 baseline: uniform random overt actions",
            blocks(four),
            LearnerConfig::Random,
        ),
    ];
    for c in &mut out {
        debug_assert!(c.check().is_ok(), "{} is valid", c.name);
    }
    out.shrink_to_fit();
    out
}

/// The named experiment `name`.
pub fn named(name: &str) -> Result<ExperimentConfig, ConfigError> {
    let all = named_experiments();
    let names: Vec<String> = all.iter().map(|c| c.name.clone()).collect();
    all.into_iter()
        .find(|c| c.name == name)
        .ok_or_else(|| ConfigError::UnknownName(name.to_string(), names.join(", ")))
}

fn learner_error(e: ParamError) -> ConfigError {
    // ParamError messages start with the field name; prefix the path.
    let text = e.to_string();
    let (name, rest) = text.split_once(" = ").unwrap_or(("learner", &text));
    let (value, allowed) = rest.split_once(": ").unwrap_or((rest, ""));
    let name = name.replace("suppression ", "suppression.");
    field(&format!("learner.{name}"), value, allowed)
}

impl ExperimentConfig {
    /// Parses a TOML config; unknown fields are refused by name. The result is checked.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let config: Self = toml::from_str(text).map_err(|e| ConfigError::Toml(e.to_string()))?;
        config.check()?;
        Ok(config)
    }

    /// The config as TOML (what `--dump-config` prints).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("configs serialize")
    }

    /// Checks every field against its documented range.
    pub fn check(&self) -> Result<(), ConfigError> {
        if self.name.is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(field(
                "name",
                format!("{:?}", self.name),
                "must be non-empty and use only letters, digits, '-' and '_'",
            ));
        }
        if self.runs == 0 || self.runs > 1_000_000 {
            return Err(field("runs", self.runs, "must be in 1..=1000000"));
        }
        if self.trials == 0 || self.trials > 10_000_000 {
            return Err(field("trials", self.trials, "must be in 1..=10000000"));
        }
        if self.n_quit == 0 || self.n_quit > 1_000_000 {
            return Err(field("n_quit", self.n_quit, "must be in 1..=1000000"));
        }
        if self.max_actions < self.n_quit || self.max_actions > 100_000_000 {
            return Err(field(
                "max_actions",
                self.max_actions,
                &format!(
                    "must be in n_quit..=100000000 = {}..=100000000",
                    self.n_quit
                ),
            ));
        }
        match self.task {
            TaskConfig::Blocks {
                generator,
                goal_reward,
                ..
            } => {
                if !(goal_reward.is_finite() && goal_reward > 0.0) {
                    return Err(field(
                        "task.goal_reward",
                        goal_reward,
                        "must be finite and > 0",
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
                        if n_blocks as u32 + max_outliers as u32 > 10_000 {
                            return Err(field(
                                "task.generator.max_outliers",
                                max_outliers,
                                "n_blocks + max_outliers must be <= 10000",
                            ));
                        }
                        n_blocks
                    }
                };
                if n == 0 || n > 10_000 {
                    return Err(field("task.generator.n_blocks", n, "must be in 1..=10000"));
                }
            }
            TaskConfig::Chain {
                length,
                goal_reward,
                ..
            } => {
                if length < 6 {
                    return Err(field(
                        "task.length",
                        length,
                        "must be in 6..=255 (the aliasing merges s2 and s5)",
                    ));
                }
                if !(goal_reward.is_finite() && goal_reward > 0.0) {
                    return Err(field(
                        "task.goal_reward",
                        goal_reward,
                        "must be finite and > 0",
                    ));
                }
                if !matches!(self.learner, LearnerConfig::PlainQ(_)) {
                    return Err(field(
                        "learner.kind",
                        "not plain-q",
                        "the chain experiments use kind = \"plain-q\"",
                    ));
                }
            }
        }
        match self.learner {
            LearnerConfig::Lion(p) => p.check().map_err(learner_error),
            LearnerConfig::PlainQ(p) => p.check().map_err(learner_error),
            LearnerConfig::VarianceSubtraction(p) => p.check().map_err(learner_error),
            LearnerConfig::Random => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_named_experiment_is_valid_and_round_trips_through_toml() {
        let all = named_experiments();
        assert_eq!(all.len(), 11);
        for c in all {
            c.check().unwrap();
            let back = ExperimentConfig::from_toml(&c.to_toml()).unwrap();
            assert_eq!(back, c);
        }
    }

    #[test]
    fn bad_values_name_their_field() {
        let mut c = named("lion").unwrap();
        c.runs = 0;
        assert!(c.check().unwrap_err().to_string().starts_with("runs = 0"));
        let mut c = named("lion").unwrap();
        if let LearnerConfig::Lion(p) = &mut c.learner {
            p.alpha_prime = 0.9;
        }
        let e = c.check().unwrap_err().to_string();
        assert!(e.starts_with("learner.alpha_prime = 0.9"), "{e}");
        let text = named("lion")
            .unwrap()
            .to_toml()
            .replace("n_quit = 30", "n_quit = 30\nbogus = 1");
        let e = ExperimentConfig::from_toml(&text).unwrap_err().to_string();
        assert!(e.contains("bogus"), "{e}");
        let text = named("lion")
            .unwrap()
            .to_toml()
            .replace("[learner]\n", "[learner]\nalfa = 1\n");
        let e = ExperimentConfig::from_toml(&text).unwrap_err().to_string();
        assert!(e.contains("alfa"), "{e}");
        assert!(named("lions")
            .unwrap_err()
            .to_string()
            .contains("lion-outliers"));
    }
}
