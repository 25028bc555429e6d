//! The report's section "Consistency, computed exactly": the exact analysis of the paper's
//! 4-block task through Figure 3 (Section 3), then the task × sensory-motor-system table — each
//! blocks task of the comparison (docs/compare.md, "Other tasks") through Figure 3, the third
//! marker and the propositional view (`analysis_for` of `deictic_experiments::consistency`), and
//! the chain tasks of the `chain-long-*` experiments in the folder through what their learners
//! see (`chain_config_analysis`) — and, when the comparison's experiments are there, sentences
//! setting each task's share of world states without a consistent representation beside the
//! best learner's final failure ([`crate::compare`]).

use crate::compare::CompareRow;
use crate::report::{by_class, pct, Loaded};
use deictic_blocks::Goal;
use deictic_experiments::config::{goal_experiment_name, named, names, LearnerConfig, OTHER_GOALS};
use deictic_experiments::consistency::{
    analysable, analysis_for, chain_config_analysis, screen, BlocksScreen, System,
};
use deictic_perception::consistency::ConsistencyAnalysis;
use deictic_perception::marked::MarkedScene;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::fmt::Write;

/// The experiment whose config gives each blocks task of the comparison, in table order: `lion`
/// (the paper's task) and `lion-SUFFIX` for each task of [`OTHER_GOALS`].
pub fn blocks_task_experiments() -> Vec<String> {
    std::iter::once(names::LION.to_string())
        .chain(
            OTHER_GOALS
                .iter()
                .map(|(_, suffix)| goal_experiment_name(names::LION, suffix)),
        )
        .collect()
}

/// One row of the task × sensory-motor-system table.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemRow {
    /// The task: a goal's name (`hold-green`, …) or `chain`.
    pub task: String,
    /// The sensory-motor system.
    pub system: String,
    /// Non-terminal world states.
    pub world_states: usize,
    /// Internal states seen.
    pub internal_states: usize,
    /// Consistent internal states.
    pub consistent_states: usize,
    /// World states without a consistent representation.
    pub unrepresentable: usize,
    /// The experiments that see the task through this system (the chain rows; empty for the
    /// blocks rows, whose learners are those of docs/compare.md).
    pub experiments: Vec<String>,
}

impl SystemRow {
    /// Whether every world state has a consistent representation (the paper's assumption 1).
    pub fn assumption_1(&self) -> bool {
        self.unrepresentable == 0
    }

    /// The share of the world states without a consistent representation.
    pub fn unrepresentable_share(&self) -> f64 {
        self.unrepresentable as f64 / self.world_states.max(1) as f64
    }

    /// The share of the internal states that are consistent.
    pub fn consistent_share(&self) -> f64 {
        self.consistent_states as f64 / self.internal_states.max(1) as f64
    }
}

/// The blocks rows of the table, in the order of [`blocks_task_experiments`] and
/// [`System::ALL`], with the screen of the paper's task through Figure 3 and its analysis (the
/// section's first paragraph). The nine analyses run in parallel.
pub fn blocks_rows() -> (
    Vec<SystemRow>,
    (BlocksScreen, ConsistencyAnalysis<MarkedScene>),
) {
    let cases: Vec<(Goal, System, u16, deictic_perception::Figure3Config)> =
        blocks_task_experiments()
            .iter()
            .flat_map(|name| {
                let config = named(name).expect("the comparison's experiments are named");
                let (n, perception, goal) =
                    analysable(&config, None).expect("the comparison's tasks are analysable");
                System::ALL.map(|s| (goal, s, n, perception))
            })
            .collect();
    let mut analysed: Vec<(Goal, System, BlocksScreen, ConsistencyAnalysis<MarkedScene>)> = cases
        .into_par_iter()
        .map(|(goal, system, n, perception)| {
            let (mdp, a) = analysis_for(system, n, perception, goal).expect("at most 6 blocks");
            (goal, system, screen(&mdp, &a), a)
        })
        .collect();
    let rows = analysed
        .iter()
        .map(|(goal, system, sc, _)| SystemRow {
            task: goal.name().to_string(),
            system: system.name().to_string(),
            world_states: sc.world_states,
            internal_states: sc.internal_states,
            consistent_states: sc.consistent_states,
            unrepresentable: sc.unrepresentable(),
            experiments: Vec::new(),
        })
        .collect();
    let at = analysed
        .iter()
        .position(|(g, s, _, _)| *g == Goal::HoldGreen && *s == System::Figure3)
        .expect("the paper's task through Figure 3 is analysed");
    let (_, _, sc, a) = analysed.swap_remove(at);
    (rows, (sc, a))
}

/// What a chain experiment's learner sees, as the table names it: its aliased pairs (none for
/// the full-state baseline) and whether it has the look.
fn chain_system(config: &deictic_experiments::config::ExperimentConfig) -> String {
    let reveal = matches!(
        config.task,
        deictic_experiments::config::TaskConfig::Chain { reveal: true, .. }
    );
    let look = if reveal { "with the look" } else { "no look" };
    if matches!(config.learner, LearnerConfig::FullStateQ(_)) {
        return format!("full state, {look}");
    }
    let pairs = config.task.chain_pairs().unwrap_or_default();
    let pairs = pairs
        .iter()
        .map(|(a, b)| format!("s{a}~s{b}"))
        .collect::<Vec<_>>()
        .join(", ");
    format!("aliased {pairs}, {look}")
}

/// The chain rows of the table: one per distinct perception among the `chain-long-*`
/// experiments in the folder ([`chain_config_analysis`] on each one's config), in the order of
/// their first experiment, each with the experiments that see through it.
pub fn chain_rows(exps: &BTreeMap<String, Loaded>) -> Vec<SystemRow> {
    let mut rows: Vec<SystemRow> = Vec::new();
    for name in names::CHAIN_LONG {
        let Some(exp) = exps.get(name) else {
            continue;
        };
        let config = &exp.manifest.config;
        let Ok((_, _, a)) = chain_config_analysis(config) else {
            continue;
        };
        let length = match config.task {
            deictic_experiments::config::TaskConfig::Chain { length, .. } => length,
            _ => continue,
        };
        let task = format!("chain, {length} states");
        let system = chain_system(config);
        if let Some(r) = rows
            .iter_mut()
            .find(|r| r.task == task && r.system == system)
        {
            r.experiments.push(name.to_string());
            continue;
        }
        rows.push(SystemRow {
            task,
            system,
            world_states: a.world_states.len(),
            internal_states: a.internal.len(),
            consistent_states: a.n_consistent_states(),
            unrepresentable: a.unrepresentable().len(),
            experiments: vec![name.to_string()],
        });
    }
    rows
}

/// The rows as a Markdown table (with the experiments column when a row has experiments).
pub fn table(rows: &[SystemRow]) -> String {
    let with_experiments = rows.iter().any(|r| !r.experiments.is_empty());
    let mut md = String::from("| task | system | world states | internal states | consistent | world states with no consistent representation | assumption 1 |");
    md.push_str(if with_experiments {
        " experiments |\n|---|---|---|---|---|---|---|---|\n"
    } else {
        "\n|---|---|---|---|---|---|---|\n"
    });
    for r in rows {
        let _ = write!(
            md,
            "| `{}` | {} | {} | {} | {} ({:.1} %) | {} ({:.1} %) | {} |",
            r.task,
            r.system,
            r.world_states,
            r.internal_states,
            r.consistent_states,
            100.0 * r.consistent_share(),
            r.unrepresentable,
            100.0 * r.unrepresentable_share(),
            if r.assumption_1() { "holds" } else { "fails" }
        );
        if with_experiments {
            let e: Vec<String> = r.experiments.iter().map(|n| format!("`{n}`")).collect();
            let _ = write!(md, " {} |", e.join(", "));
        }
        md.push('\n');
    }
    md
}

/// The best of `rows` (lowest mean final failure; the first on a tie), if any.
fn best(rows: &[CompareRow]) -> Option<&CompareRow> {
    rows.iter()
        .min_by(|a, b| a.final_failure.mean.total_cmp(&b.final_failure.mean))
}

/// Sentences relating the table to the comparison (`compared`: each task's comparison rows at
/// the folder's own seed, by task name as in [`SystemRow::task`], `chain` for the chain): per
/// blocks task whose comparison experiments are there, the share of world states Figure 3
/// leaves without a consistent representation beside the best learner and its final failure,
/// and the full-state learner's; per chain perception, the best of its experiments. Empty if the
/// folder holds none of the comparison's experiments.
pub fn relation(
    blocks: &[SystemRow],
    chain: &[SystemRow],
    compared: &BTreeMap<String, Vec<CompareRow>>,
    seed: u64,
) -> String {
    let mut parts = Vec::new();
    let mut full = Vec::new();
    for r in blocks.iter().filter(|r| r.system == System::Figure3.name()) {
        let Some(rows) = compared.get(&r.task).filter(|rows| !rows.is_empty()) else {
            continue;
        };
        let b = best(rows).expect("not empty");
        parts.push(format!(
            "on `{}` Figure 3 leaves {:.1} % of the world states without a consistent representation, and the best learner, `{}`, ends at {} final failure",
            r.task,
            100.0 * r.unrepresentable_share(),
            b.name,
            pct(&b.final_failure)
        ));
        if let Some(f) = rows
            .iter()
            .find(|row| row.name.starts_with(names::FULL_STATE_Q))
        {
            full.push(format!("{} on `{}`", pct(&f.final_failure), r.task));
        }
    }
    let mut md = String::new();
    if !parts.is_empty() {
        let _ = write!(
            md,
            "\nHow this relates to which learners succeed (the comparison's tables below, master seed {seed}; the best learner is the one with the lowest mean final failure): {}.",
            parts.join("; ")
        );
        if !full.is_empty() {
            let _ = write!(
                md,
                " Through the full state assumption 1 holds on every task, yet the full-state learner ends at {}: a consistent view does not make a tabular learner fast when nothing generalises.",
                full.join(", ")
            );
        }
        md.push('\n');
    }
    let mut chain_parts = Vec::new();
    if let Some(rows) = compared.get("chain").filter(|rows| !rows.is_empty()) {
        for r in chain {
            let mine: Vec<CompareRow> = rows
                .iter()
                .filter(|row| r.experiments.contains(&row.name))
                .cloned()
                .collect();
            let Some(b) = best(&mine) else {
                continue;
            };
            let worst = mine
                .iter()
                .max_by(|a, b| a.final_failure.mean.total_cmp(&b.final_failure.mean))
                .expect("not empty");
            let mut s = format!(
                "{} ({} of {} world states without a consistent representation): best `{}` at {} final failure",
                r.system,
                r.unrepresentable,
                r.world_states,
                b.name,
                pct(&b.final_failure)
            );
            if worst.name != b.name {
                let _ = write!(
                    s,
                    ", worst `{}` at {}",
                    worst.name,
                    pct(&worst.final_failure)
                );
            }
            chain_parts.push(s);
        }
    }
    if !chain_parts.is_empty() {
        let _ = writeln!(
            md,
            "\nOn the chain (a trial fails if it takes `n_quit` overt steps), by what the learner sees: {}.",
            chain_parts.join("; ")
        );
    }
    md
}

/// The section's Markdown: the paper's task through Figure 3, the task × system table (the
/// chain rows for the `chain-long-*` experiments in `exps`), and [`relation`] with `compared`
/// (see there) when the comparison's experiments are there.
pub fn section(
    exps: &BTreeMap<String, Loaded>,
    compared: &BTreeMap<String, Vec<CompareRow>>,
    seed: u64,
) -> String {
    let (blocks, (sc, a)) = blocks_rows();
    let chain = chain_rows(exps);
    let bad = a.unrepresentable();
    let mut s = format!(
        "\n## Consistency, computed exactly (Section 3)\n\nThe 4-block task with the Figure 3 system (default choices), world state = (pile, hand, action-marker binding), configuration = attention-marker binding (`deictic consistency blocks`): {} world states, {} (state, configuration) pairs, {} internal states of which {} are consistent ({:.1} %), {} overt internal decisions of which {} are consistent.\n\n",
        sc.world_states,
        sc.pairs,
        sc.internal_states,
        sc.consistent_states,
        100.0 * sc.consistent_share(),
        sc.decisions,
        sc.consistent_decisions
    );
    if bad.is_empty() {
        s.push_str("Every world state has at least one consistent representation: the paper's assumption 1 (Section 4) holds.\n");
    } else {
        let mut marker_on_table = 0;
        for &i in &bad {
            marker_on_table += (a.world_states[i].action == deictic_blocks::Object::Table) as usize;
        }
        let _ = writeln!(
            s,
            "**The paper's assumption 1 (Section 4) fails**: {} of {} world states have no consistent representation (by class: {}); {} of them have the action marker on the table. In such a state every view is shared with another world state whose best next action differs — typically whether a to-color action reaches the block on green depends on blocks the two markers do not see (scan order) — so no single internal action is optimal for all the world states a view stands for. Example: `r r gr` with the action marker on the table needs to-green, to-top (7 steps), while the same views also stand for `gr r r`, where to-red reaches the top block directly (6 steps).",
            bad.len(),
            sc.world_states,
            by_class(&sc.unrepresentable_by_class, usize::to_string),
            marker_on_table
        );
    }
    let _ = write!(
        s,
        "\n### Every task, every sensory-motor system\n\nThe same analysis for each blocks task of the comparison (4-block piles, default Figure 3 choices; the configs of {}) through three systems: Figure 3, the third marker (Figure 3 plus a second attention marker) and the propositional view (the whole world state; `deictic consistency blocks --config NAME --system figure3|third-marker|propositional`, docs/compare.md, \"Other sensory-motor systems\"). \"Assumption 1\" is the paper's (Section 4): every world state has at least one consistent representation.\n\n",
        blocks_task_experiments()
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s.push_str(&table(&blocks));
    if !chain.is_empty() {
        s.push_str("\nThe chain of the `chain-long-*` experiments in this folder (docs/beyond.md, \"The long chain\"), through what each experiment's learner sees (`deictic consistency chain --config NAME`): the aliased views, with or without the look that reveals the state; the full-state baseline sees the chain unaliased.\n\n");
        s.push_str(&table(&chain));
    }
    s.push_str(&relation(&blocks, &chain, compared, seed));
    s
}
