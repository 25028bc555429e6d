//! The exact consistency analysis (Section 3, `deictic_perception::consistency`) of an
//! experiment's blocks task: [`blocks_analysis`] for a pile size and Figure 3 system (the source of
//! the runner's decision labels, the `labelled`/`inconsistent` columns), [`config_analysis`] for
//! any experiment config, and the numbers of the identification screen ([`BlocksScreen`]); and
//! of a chain experiment's task, [`chain_config_analysis`] (docs/model.md section 8b).

use crate::config::{ConfigError, ExperimentConfig, TaskConfig};
use deictic_blocks::{Goal, PileGenerator};
use deictic_mdp::{solve_bfs, Chain, ChainState};
use deictic_perception::consistency::{analyze, ConsistencyAnalysis};
use deictic_perception::marked::{AttentionView, MarkedBlocks, MarkedScene};
use deictic_perception::propositional::{self, PropositionalView};
use deictic_perception::third_marker::{ThirdMarker, TwoAttentionView};
use deictic_perception::{Figure3, Figure3Config, InternalAction, RevealingChain, SensoryMotor};
use std::fmt::Write;

/// Largest pile the exact analysis enumerates (the state count grows quickly beyond it).
pub const MAX_BLOCKS: u16 = 6;

// Every pile the analysis enumerates has a propositional code.
const _: () = assert!(MAX_BLOCKS as usize <= propositional::MAX_BLOCKS);

/// A sensory-motor system the exact analysis of the blocks task can look through (docs/model.md
/// sections 3.7 and 3.8): each sees the same world states ([`MarkedBlocks`]: pile, hand, action
/// marker) and acts through the same 8 overt actions of Figure 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum System {
    /// The paper's Figure 3 system (Section 2.3); configuration = the attention marker.
    #[default]
    Figure3,
    /// Figure 3 plus a second attention marker ([`ThirdMarker`]); configuration = both attention
    /// markers.
    ThirdMarker,
    /// The whole world state ([`PropositionalView`]); one configuration.
    Propositional,
}

impl System {
    /// Every system, in the order of docs/compare.md's table.
    pub const ALL: [System; 3] = [System::Figure3, System::ThirdMarker, System::Propositional];

    /// The system's name on the command line (`--system NAME`).
    pub fn name(self) -> &'static str {
        match self {
            System::Figure3 => "figure3",
            System::ThirdMarker => "third-marker",
            System::Propositional => "propositional",
        }
    }
}

/// The exact analysis of the blocks task with `n_blocks` blocks, the Figure 3 choices `config`
/// (the overt actions' choices for every system; the bit-level choices for `figure3` and
/// `third-marker`) and the goal `goal`, seen through `system`; for [`System::Figure3`] exactly
/// [`blocks_analysis`]. Refuses piles of 0 or more than [`MAX_BLOCKS`] blocks.
pub fn analysis_for(
    system: System,
    n_blocks: u16,
    config: Figure3Config,
    goal: Goal,
) -> Result<(MarkedBlocks, ConsistencyAnalysis<MarkedScene>), AnalysisError> {
    if !(1..=MAX_BLOCKS).contains(&n_blocks) {
        return Err(AnalysisError::TooManyBlocks(n_blocks.into()));
    }
    let mdp = || MarkedBlocks::for_goal(n_blocks, config, goal, 5000.0);
    Ok(match system {
        System::Figure3 => blocks_analysis(n_blocks, config, goal),
        System::ThirdMarker => through(
            mdp(),
            &TwoAttentionView {
                system: ThirdMarker::new(config),
            },
        ),
        System::Propositional => through(mdp(), &PropositionalView),
    })
}

/// The analysis of `mdp` through `view` (γ = 0.9, as [`blocks_analysis`]).
fn through<SM>(mdp: MarkedBlocks, view: &SM) -> (MarkedBlocks, ConsistencyAnalysis<MarkedScene>)
where
    SM: SensoryMotor<MarkedScene, External = InternalAction>,
{
    let a = analyze(&mdp, view, 0.9).expect("the blocks task solves");
    (mdp, a)
}

/// The analysis of the blocks task with `n_blocks` blocks, the Figure 3 choices `config` and
/// the goal `goal` (the paper's: [`Goal::HoldGreen`]) (goal reward 5000, γ = 0.9; which
/// decisions are consistent does not depend on either, since `Q*_E = R·γ^(d−1)` orders decisions
/// by their distance d to the goal alone).
pub fn blocks_analysis(
    n_blocks: u16,
    config: Figure3Config,
    goal: Goal,
) -> (MarkedBlocks, ConsistencyAnalysis<MarkedScene>) {
    let mdp = MarkedBlocks::for_goal(n_blocks, config, goal, 5000.0);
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
    /// World states by difficulty class (the goal's [`Goal::class`]: blocks above green for the
    /// paper's task; goal states excluded).
    pub world_by_class: [usize; 4],
    /// World states without a consistent representation (assumption 1 of Section 4 fails), by class.
    pub unrepresentable_by_class: [usize; 4],
    /// Mean optimal steps of the start piles of each class, each distinct pile counted once; NaN
    /// for a class without start piles (written `NaN` in [`BlocksScreen::csv_row`], as with fewer
    /// than 4 blocks, where the difficult classes are empty).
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
        if let Some(c) = mdp.goal().class(&s.scene) {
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
        let c = mdp.goal().class(&s.scene).map_or(3, |c| c.index());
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
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// The config's task is not the blocks task.
    #[error("task.kind: the exact blocks analysis needs a `blocks` task, got a chain task (use `deictic consistency chain`)")]
    NotBlocks,
    /// The config's task is not the chain task.
    #[error("task.kind: the exact chain analysis needs a `chain` task, got a blocks task (use `deictic consistency blocks`)")]
    NotChain,
    /// The generator adds a random number of outlying blocks and no count was chosen.
    #[error("task.generator.kind = \"outliers\": the exact analysis needs piles of one size; {}", outliers_advice(*min, *max, *n_blocks))]
    OutliersNeedCount {
        /// The generator's smallest outlier count.
        min: u32,
        /// The generator's largest outlier count.
        max: u32,
        /// The generator's core blocks.
        n_blocks: u32,
    },
    /// An outlier count that makes the piles too large to enumerate.
    #[error("--outliers {k}: piles of n_blocks + K = {n_blocks} + {k} = {} blocks, but the exact analysis allows at most {MAX_BLOCKS}; {}", n_blocks + k, outliers_advice(*min, *max, *n_blocks))]
    OutliersTooMany {
        /// The count asked for.
        k: u32,
        /// The generator's core blocks.
        n_blocks: u32,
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
    /// The config does not pass [`ExperimentConfig::validate`] (a field out of its range).
    #[error("invalid config: {0}")]
    Config(#[from] ConfigError),
}

/// What `--outliers K` may be for an outliers generator of `n_blocks` core blocks and `min` to
/// `max` outliers, in words: the generator's range cut to `n_blocks + K <= MAX_BLOCKS`, or why no
/// K is possible.
fn outliers_advice(min: u32, max: u32, n_blocks: u32) -> String {
    let fits = (MAX_BLOCKS as u32).saturating_sub(n_blocks);
    let high = max.min(fits);
    if n_blocks > MAX_BLOCKS as u32 || high < min {
        format!(
            "no K fits: the generator adds {min} to {max} outliers to {n_blocks} blocks, and the \
             exact analysis allows at most {MAX_BLOCKS} blocks in a pile"
        )
    } else {
        format!(
            "choose the number of outliers with --outliers K, K from {min} to {high} (the \
             generator draws {min} to {max}; n_blocks + K at most {MAX_BLOCKS})"
        )
    }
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
    config.validate()?;
    let perception = crate::runner::chain_perception(config).ok_or(AnalysisError::NotChain)?;
    let gamma = config.learner.gamma().unwrap_or(CHAIN_GAMMA);
    let analysis = analyze(&Chain::new(length, goal_reward), &perception, gamma)
        .expect("a chain with a checked gamma solves");
    Ok((perception, gamma, analysis))
}

/// The pile size, Figure 3 choices and goal of an experiment config whose task can be analysed
/// exactly:
/// a blocks task whose piles have 1 to [`MAX_BLOCKS`] blocks. For an `outliers` generator,
/// `outliers` = K chooses piles of `n_blocks + K` blocks; the analysis then covers every pile of
/// that size, a superset of the generator's piles with K outlying blocks (those have the outliers
/// as single-block stacks).
pub fn analysable(
    config: &ExperimentConfig,
    outliers: Option<u32>,
) -> Result<(u16, Figure3Config, Goal), AnalysisError> {
    let TaskConfig::Blocks {
        generator,
        goal,
        perception,
        ..
    } = config.task
    else {
        return Err(AnalysisError::NotBlocks);
    };
    config.validate()?;
    let n = match (generator, outliers) {
        (PileGenerator::ClassUniform { n_blocks } | PileGenerator::Unbiased { n_blocks }, None) => {
            u32::from(n_blocks)
        }
        (PileGenerator::ClassUniform { .. } | PileGenerator::Unbiased { .. }, Some(_)) => {
            return Err(AnalysisError::NoOutliers)
        }
        (
            PileGenerator::Outliers {
                n_blocks,
                min_outliers: min,
                max_outliers: max,
            },
            None,
        ) => {
            return Err(AnalysisError::OutliersNeedCount {
                min: min.into(),
                max: max.into(),
                n_blocks: n_blocks.into(),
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
            if u32::from(n_blocks) + k > MAX_BLOCKS as u32 {
                return Err(AnalysisError::OutliersTooMany {
                    k,
                    n_blocks: n_blocks.into(),
                    min,
                    max,
                });
            }
            u32::from(n_blocks) + k
        }
    };
    if !(1..=MAX_BLOCKS as u32).contains(&n) {
        return Err(AnalysisError::TooManyBlocks(n));
    }
    Ok((n as u16, perception, goal))
}

/// The exact analysis of an experiment config's blocks task (the library form of
/// `deictic consistency blocks --config FILE [--outliers K]`).
pub fn config_analysis(
    config: &ExperimentConfig,
    outliers: Option<u32>,
) -> Result<(MarkedBlocks, ConsistencyAnalysis<MarkedScene>), AnalysisError> {
    let (n, perception, goal) = analysable(config, outliers)?;
    Ok(blocks_analysis(n, perception, goal))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_outliers_advice_gives_the_ks_that_fit_or_says_none_does() {
        assert!(outliers_advice(0, 20, 4).contains("K from 0 to 2"));
        assert!(
            outliers_advice(0, 1, 2).contains("K from 0 to 1"),
            "the generator's max"
        );
        assert!(outliers_advice(1, 5, 6).starts_with("no K fits"));
        assert!(outliers_advice(0, 3, 7).starts_with("no K fits"));
        assert!(outliers_advice(2, 9, 4).contains("K from 2 to 2"));
    }
    use deictic_perception::InternalState;
    use std::collections::BTreeSet;

    /// The 2-block task (green and one red or blue block), for each system. World states, by hand:
    /// the 5 non-goal piles of each color ("g x", "x g", "gx", "xg", x held over "g") with the
    /// action marker on the table or either block (the held one included) are all reachable:
    /// 2 × 5 × 3 = 30. Figure 3 sees each through 3 attention bindings, the third marker through
    /// 3 × 3, the propositional view through 1.
    #[test]
    fn the_two_block_task_through_each_system() {
        let config = Figure3Config::default();
        let mut screens = Vec::new();
        for system in System::ALL {
            let (mdp, a) = analysis_for(system, 2, config, Goal::HoldGreen).unwrap();
            let sc = screen(&mdp, &a);
            assert_eq!(sc.world_states, 30, "{system:?}");
            // Easy: green clear (3 placed piles and the held one, 4 × 3 markers × 2 colors = 24);
            // intermediate: "gx" (3 × 2 = 6).
            assert_eq!(sc.world_by_class, [24, 6, 0, 0]);
            assert!(a.unrepresentable().is_empty(), "{system:?}");
            screens.push(sc);
            // The only inconsistent internal states of the deictic systems: every marker on the
            // table, so only the peripheral bits (red and green, 3; green and blue, 6), which see
            // the 4 placed piles of a color alike, and "gx" is 5 steps from the goal where "g x"
            // is 2.
            let inconsistent: BTreeSet<u32> = a
                .internal
                .iter()
                .filter(|i| !i.consistent)
                .map(|i| i.state.0)
                .collect();
            let expected: BTreeSet<u32> = match system {
                System::Propositional => BTreeSet::new(),
                _ => [3, 6].into(),
            };
            assert_eq!(inconsistent, expected, "{system:?}");
            for s in expected {
                let info = a.internal_state(InternalState(s)).unwrap();
                assert_eq!((info.world_states.len(), info.n_pairs), (4, 4));
            }
        }
        assert_eq!(
            screens.iter().map(|s| s.pairs).collect::<Vec<_>>(),
            [90, 270, 30]
        );
        // Internal states: the propositional view one per world state; the counts of the deictic
        // systems are what the analysis finds (not derived by hand).
        assert_eq!(
            screens
                .iter()
                .map(|s| s.internal_states)
                .collect::<Vec<_>>(),
            [68, 212, 30]
        );
        // The mean optimal steps of the starts do not depend on the system: "g x" 1 (grasp),
        // "x g" 2 (to-green, grasp), "xg" 1, "gx" 5 (grasp, to-table, place, to-green, grasp).
        for sc in &screens {
            assert_eq!(sc.start_optimum, 9.0 / 4.0);
        }
    }

    #[test]
    fn figure3_is_the_label_analysis_and_the_others_refine_it() {
        for goal in Goal::ALL {
            let config = Figure3Config::default();
            let (mdp, a) = blocks_analysis(4, config, goal);
            let (mdp3, a3) = analysis_for(System::Figure3, 4, config, goal).unwrap();
            // (Compared as CSV rows: a class without start piles has a NaN mean.)
            assert_eq!(screen(&mdp, &a).csv_row(), screen(&mdp3, &a3).csv_row());
            // The third marker's bits 0–19 are Figure 3's, so it refines Figure 3's view (with the
            // second attention marker anywhere): a world state with a consistent Figure 3 view
            // has a consistent third-marker view.
            let (_, t) = analysis_for(System::ThirdMarker, 4, config, goal).unwrap();
            assert_eq!(t.world_states, a.world_states);
            let lost: BTreeSet<usize> = a.unrepresentable().into_iter().collect();
            let lost3: BTreeSet<usize> = t.unrepresentable().into_iter().collect();
            assert!(lost3.is_subset(&lost), "{goal:?}");
            assert!(t.internal.len() > a.internal.len());
            let (_, p) = analysis_for(System::Propositional, 4, config, goal).unwrap();
            assert_eq!(p.internal.len(), p.world_states.len());
            assert_eq!(p.n_consistent_states(), p.internal.len());
            assert!(p.unrepresentable().is_empty(), "{goal:?}");
        }
    }

    /// The numbers of docs/compare.md's table "Other sensory-motor systems" (4-block piles), so
    /// that the table cannot drift from the code: world states, internal states, consistent ones,
    /// world states without a consistent representation by class.
    #[test]
    fn the_table_of_docs_compare_md() {
        use System::*;
        let table: [(Goal, System, usize, usize, usize, [usize; 4]); 9] = [
            (Goal::HoldGreen, Figure3, 1582, 960, 542, [0, 184, 78, 6]),
            (
                Goal::HoldGreen,
                ThirdMarker,
                1582,
                7624,
                5422,
                [0, 126, 40, 0],
            ),
            (Goal::HoldGreen, Propositional, 1582, 1582, 1582, [0; 4]),
            (
                Goal::GreenOnBlue,
                Figure3,
                1233,
                678,
                276,
                [324, 239, 93, 8],
            ),
            (
                Goal::GreenOnBlue,
                ThirdMarker,
                1233,
                5436,
                3140,
                [70, 121, 42, 0],
            ),
            (Goal::GreenOnBlue, Propositional, 1233, 1233, 1233, [0; 4]),
            (
                Goal::ClearGreenAndRed,
                Figure3,
                1267,
                767,
                296,
                [434, 164, 17, 0],
            ),
            (
                Goal::ClearGreenAndRed,
                ThirdMarker,
                1267,
                6432,
                3654,
                [148, 81, 0, 0],
            ),
            (
                Goal::ClearGreenAndRed,
                Propositional,
                1267,
                1267,
                1267,
                [0; 4],
            ),
        ];
        for (goal, system, world, internal, consistent, lost) in table {
            let (mdp, a) = analysis_for(system, 4, Figure3Config::default(), goal).unwrap();
            let sc = screen(&mdp, &a);
            let got = (
                sc.world_states,
                sc.internal_states,
                sc.consistent_states,
                sc.unrepresentable_by_class,
            );
            assert_eq!(
                got,
                (world, internal, consistent, lost),
                "{goal:?} {system:?}"
            );
        }
    }

    #[test]
    fn piles_outside_the_enumerated_sizes_are_refused() {
        for n in [0, MAX_BLOCKS + 1] {
            for system in System::ALL {
                let got = analysis_for(system, n, Figure3Config::default(), Goal::HoldGreen);
                assert_eq!(got.err(), Some(AnalysisError::TooManyBlocks(n.into())));
            }
        }
        let names: Vec<&str> = System::ALL.iter().map(|s| s.name()).collect();
        assert_eq!(names, ["figure3", "third-marker", "propositional"]);
    }
}
