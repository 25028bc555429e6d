//! The exact consistency analysis (Section 3, `deictic_perception::consistency`) of an
//! experiment's blocks task: [`blocks_analysis`] for a pile size and Figure 3 system (the source of
//! the runner's decision labels, the `labelled`/`inconsistent` columns), [`config_analysis`] for
//! any experiment config, and the numbers of the identification screen ([`BlocksScreen`]); and
//! of a chain experiment's task, [`chain_config_analysis`] (docs/model.md section 8b).

use crate::config::{ExperimentConfig, TaskConfig};
use deictic_blocks::PileGenerator;
use deictic_mdp::{solve_bfs, Chain, ChainState};
use deictic_perception::consistency::{analyze, ConsistencyAnalysis};
use deictic_perception::marked::{AttentionView, MarkedBlocks, MarkedScene};
use deictic_perception::{Figure3, Figure3Config, RevealingChain};
use std::fmt::Write;

/// Largest pile the exact analysis enumerates (the state count grows quickly beyond it).
pub const MAX_BLOCKS: u16 = 6;

/// The analysis of the blocks task with `n_blocks` blocks and the Figure 3 choices `config`
/// (goal reward 5000, γ = 0.9; which decisions are consistent does not depend on either, since
/// `Q*_E = R·γ^(d−1)` orders decisions by their distance d to the goal alone).
pub fn blocks_analysis(
    n_blocks: u16,
    config: Figure3Config,
) -> (MarkedBlocks, ConsistencyAnalysis<MarkedScene>) {
    let mdp = MarkedBlocks::new(n_blocks, config, 5000.0);
    let view = AttentionView {
        system: Figure3::new(config),
    };
    let a = analyze(&mdp, &view, 0.9).expect("the blocks task solves");
    (mdp, a)
}

/// What the exact analysis says about one blocks task and Figure 3 system: the numbers the
/// identification screen compares (docs/reproduction.md, "Identifying the unreported choices").
#[derive(Clone, Debug, PartialEq)]
pub struct BlocksScreen {
    /// Non-terminal world states (pile, hand, action marker).
    pub world_states: usize,
    /// (world state, attention-marker binding) pairs.
    pub pairs: usize,
    /// Internal states seen.
    pub internal_states: usize,
    /// Consistent internal states.
    pub consistent_states: usize,
    /// Overt internal decisions.
    pub decisions: usize,
    /// Consistent overt internal decisions.
    pub consistent_decisions: usize,
    /// World states by difficulty class (blocks above green; the held-green goals excluded).
    pub world_by_class: [usize; 4],
    /// World states without a consistent representation (assumption 1 of Section 4 fails), by class.
    pub unrepresentable_by_class: [usize; 4],
    /// Mean optimal steps of the start piles of each class, each distinct pile counted once.
    pub start_optimum_by_class: [f64; 4],
    /// Mean optimal steps over all start piles, each counted once.
    pub start_optimum: f64,
}

impl BlocksScreen {
    /// The CSV header of [`BlocksScreen::csv_row`].
    pub const CSV_HEADER: &'static str = "world_states,pairs,internal_states,consistent_states,decisions,consistent_decisions,world_easy,world_intermediate,world_difficult,world_most_difficult,unrepresentable_easy,unrepresentable_intermediate,unrepresentable_difficult,unrepresentable_most_difficult,optimum_easy,optimum_intermediate,optimum_difficult,optimum_most_difficult,optimum";

    /// The numbers as one CSV row, in the order of [`BlocksScreen::CSV_HEADER`].
    pub fn csv_row(&self) -> String {
        let mut row = format!(
            "{},{},{},{},{},{}",
            self.world_states,
            self.pairs,
            self.internal_states,
            self.consistent_states,
            self.decisions,
            self.consistent_decisions
        );
        for n in self
            .world_by_class
            .iter()
            .chain(&self.unrepresentable_by_class)
        {
            let _ = write!(row, ",{n}");
        }
        for m in self
            .start_optimum_by_class
            .iter()
            .chain([&self.start_optimum])
        {
            let _ = write!(row, ",{m:.4}");
        }
        row
    }

    /// World states without a consistent representation, all classes.
    pub fn unrepresentable(&self) -> usize {
        self.unrepresentable_by_class.iter().sum()
    }

    /// The share of internal states that are consistent.
    pub fn consistent_share(&self) -> f64 {
        self.consistent_states as f64 / self.internal_states.max(1) as f64
    }
}

/// The screen numbers of an analysis (`mdp` is the task it analysed).
pub fn screen(mdp: &MarkedBlocks, a: &ConsistencyAnalysis<MarkedScene>) -> BlocksScreen {
    let (decisions, consistent_decisions) = a.n_decisions();
    let mut world_by_class = [0; 4];
    let mut unrepresentable_by_class = [0; 4];
    for (i, s) in a.world_states.iter().enumerate() {
        if let Some(c) = s.scene.difficulty_class() {
            world_by_class[c.index()] += 1;
            if a.world[i].n_consistent_views == 0 {
                unrepresentable_by_class[c.index()] += 1;
            }
        }
    }
    let solution = solve_bfs(mdp, 0.9).expect("the blocks task is deterministic");
    let (mut sum, mut count) = ([0.0; 4], [0usize; 4]);
    for s in mdp.starts() {
        let d = solution
            .distance(s)
            .flatten()
            .expect("every start pile can reach the goal") as f64;
        let c = s.scene.difficulty_class().map_or(3, |c| c.index());
        sum[c] += d;
        count[c] += 1;
    }
    let mean = |s: f64, n: usize| if n == 0 { f64::NAN } else { s / n as f64 };
    BlocksScreen {
        world_states: a.world_states.len(),
        pairs: a.n_pairs(),
        internal_states: a.internal.len(),
        consistent_states: a.n_consistent_states(),
        decisions,
        consistent_decisions,
        world_by_class,
        unrepresentable_by_class,
        start_optimum_by_class: std::array::from_fn(|c| mean(sum[c], count[c])),
        start_optimum: mean(sum.iter().sum(), count.iter().sum()),
    }
}

/// Why an experiment config cannot be analysed exactly.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AnalysisError {
    /// The config's task is not the blocks task.
    #[error("task.kind: the exact blocks analysis needs a `blocks` task, got a chain task (use `deictic consistency chain`)")]
    NotBlocks,
    /// The config's task is not the chain task.
    #[error("task.kind: the exact chain analysis needs a `chain` task, got a blocks task (use `deictic consistency blocks`)")]
    NotChain,
    /// The generator adds a random number of outlying blocks and no count was chosen.
    #[error("task.generator.kind = \"outliers\": the exact analysis needs piles of one size; choose the number of outliers with --outliers K ({min} to {max}, with n_blocks + K at most {MAX_BLOCKS})")]
    OutliersNeedCount {
        /// The generator's smallest outlier count.
        min: u32,
        /// The generator's largest outlier count.
        max: u32,
    },
    /// An outlier count outside the generator's range.
    #[error("--outliers {got}: allowed are {min} to {max} (the generator's min_outliers to max_outliers)")]
    OutliersOutOfRange {
        /// The count asked for.
        got: u32,
        /// The generator's smallest outlier count.
        min: u32,
        /// The generator's largest outlier count.
        max: u32,
    },
    /// An outlier count for a generator without outliers.
    #[error(
        "--outliers applies to an `outliers` generator only; this config's generator has none"
    )]
    NoOutliers,
    /// Too many blocks to enumerate.
    #[error(
        "task.generator.n_blocks: the exact analysis allows 1 to {MAX_BLOCKS} blocks in a pile, got {0}"
    )]
    TooManyBlocks(u32),
}

/// The paper's discount for the chain (Figure 6a's V*), used for a chain analysis when the
/// learner has none.
pub const CHAIN_GAMMA: f64 = 0.8;

/// The exact analysis of a chain experiment's task (docs/model.md section 8b): its chain (length,
/// goal reward) seen through what its learner sees ([`crate::runner::chain_perception`]: the
/// aliased pairs, and the look with `reveal`), at the learner's γ ([`CHAIN_GAMMA`] if it has
/// none). Returns the perception, γ and the analysis.
pub fn chain_config_analysis(
    config: &ExperimentConfig,
) -> Result<(RevealingChain, f64, ConsistencyAnalysis<ChainState>), AnalysisError> {
    let TaskConfig::Chain {
        length,
        goal_reward,
        ..
    } = config.task
    else {
        return Err(AnalysisError::NotChain);
    };
    let perception = crate::runner::chain_perception(config).ok_or(AnalysisError::NotChain)?;
    let gamma = config.learner.gamma().unwrap_or(CHAIN_GAMMA);
    let analysis = analyze(&Chain::new(length, goal_reward), &perception, gamma)
        .expect("a chain with a checked gamma solves");
    Ok((perception, gamma, analysis))
}

/// The pile size and Figure 3 choices of an experiment config whose task can be analysed exactly:
/// a blocks task whose piles have 1 to [`MAX_BLOCKS`] blocks. For an `outliers` generator,
/// `outliers` = K chooses piles of `n_blocks + K` blocks; the analysis then covers every pile of
/// that size, a superset of the generator's piles with K outlying blocks (those have the outliers
/// as single-block stacks).
pub fn analysable(
    config: &ExperimentConfig,
    outliers: Option<u32>,
) -> Result<(u16, Figure3Config), AnalysisError> {
    let TaskConfig::Blocks {
        generator,
        perception,
        ..
    } = config.task
    else {
        return Err(AnalysisError::NotBlocks);
    };
    let n = match (generator, outliers) {
        (PileGenerator::ClassUniform { n_blocks } | PileGenerator::Unbiased { n_blocks }, None) => {
            u32::from(n_blocks)
        }
        (PileGenerator::ClassUniform { .. } | PileGenerator::Unbiased { .. }, Some(_)) => {
            return Err(AnalysisError::NoOutliers)
        }
        (
            PileGenerator::Outliers {
                min_outliers: min,
                max_outliers: max,
                ..
            },
            None,
        ) => {
            return Err(AnalysisError::OutliersNeedCount {
                min: min.into(),
                max: max.into(),
            })
        }
        (
            PileGenerator::Outliers {
                n_blocks,
                min_outliers: min,
                max_outliers: max,
            },
            Some(k),
        ) => {
            let (min, max) = (u32::from(min), u32::from(max));
            if !(min..=max).contains(&k) {
                return Err(AnalysisError::OutliersOutOfRange { got: k, min, max });
            }
            u32::from(n_blocks) + k
        }
    };
    if !(1..=MAX_BLOCKS as u32).contains(&n) {
        return Err(AnalysisError::TooManyBlocks(n));
    }
    Ok((n as u16, perception))
}

/// The exact analysis of an experiment config's blocks task (the library form of
/// `deictic consistency blocks --config FILE [--outliers K]`).
pub fn config_analysis(
    config: &ExperimentConfig,
    outliers: Option<u32>,
) -> Result<(MarkedBlocks, ConsistencyAnalysis<MarkedScene>), AnalysisError> {
    let (n, perception) = analysable(config, outliers)?;
    Ok(blocks_analysis(n, perception))
}

/// The non-default Figure 3 choices, as `key = value` TOML pairs ("default choices" if none).
pub fn describe_choices(config: &Figure3Config) -> String {
    let changed = choices_changed(config, &Figure3Config::default());
    if changed.is_empty() {
        "default choices".to_string()
    } else {
        changed.join(", ")
    }
}

/// The choices of `config` that differ from `base`, as `key = value` TOML pairs, in field order.
pub fn choices_changed(config: &Figure3Config, base: &Figure3Config) -> Vec<String> {
    let all = toml::Table::try_from(config).expect("a Figure 3 config serializes");
    let base = toml::Table::try_from(base).expect("a Figure 3 config serializes");
    all.iter()
        .filter(|(k, v)| base.get(*k) != Some(v))
        .map(|(k, v)| format!("{k} = {v}"))
        .collect()
}
