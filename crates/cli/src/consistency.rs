//! `deictic consistency TASK`: the exact analysis of Section 3 run on the chain (the paper's, or
//! the chain task of any experiment config) or on the blocks task (with the default Figure 3
//! system or the task of any experiment config), printed as text,
//! as CSV (one row per internal state) or as one summary row (`BlocksScreen`, what
//! `cargo xtask identify` tabulates).

use deictic_blocks::{DifficultyClass, Goal, Object};
use deictic_experiments::config::ExperimentConfig;
pub use deictic_experiments::consistency::{analysable, MAX_BLOCKS};
use deictic_experiments::consistency::{
    analysis_for, blocks_analysis, chain_config_analysis, describe_choices, screen, AnalysisError,
    BlocksScreen, System,
};
use deictic_mdp::{Chain, ChainState};
use deictic_perception::consistency::{analyze, ConsistencyAnalysis};
use deictic_perception::marked::{MarkedBlocks, MarkedScene};
use deictic_perception::{
    AliasedChain, Figure3, Figure3Config, InternalAction, RevealingChain, SensoryMotor,
};
use std::fmt::Write;

/// The sensory-motor system of `deictic consistency blocks --system` (docs/model.md sections 3.7
/// and 3.8).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SystemChoice {
    /// The paper's Figure 3 system: action and attention marker, 20 bits.
    Figure3,
    /// Figure 3 plus a second attention marker: 31 bits, 12 perceptual actions.
    ThirdMarker,
    /// The whole world state (pile, hand, action marker): no aliasing.
    Propositional,
}

impl SystemChoice {
    /// The library's [`System`].
    pub fn system(self) -> System {
        match self {
            SystemChoice::Figure3 => System::Figure3,
            SystemChoice::ThirdMarker => System::ThirdMarker,
            SystemChoice::Propositional => System::Propositional,
        }
    }
}

/// Output format of `deictic consistency --format`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// A readable summary.
    Text,
    /// One row per internal state.
    Csv,
    /// One row of counts, with a header (blocks task only; a class without start piles has
    /// optimum `NaN`).
    Summary,
}

fn csv_rows<S>(
    a: &ConsistencyAnalysis<S>,
    action_name: impl Fn(InternalAction) -> &'static str,
) -> String {
    let mut out = String::from(
        "internal_state,n_world_states,n_pairs,consistent,n_consistent_decisions,consistent_optimal_actions,ideal_value\n",
    );
    for i in &a.internal {
        let optimal: Vec<&str> = i
            .optimal_consistent_actions()
            .into_iter()
            .map(&action_name)
            .collect();
        let ideal = i.decisions.iter().map(|d| d.ideal).fold(0.0, f64::max);
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{}",
            i.state.0,
            i.world_states.len(),
            i.n_pairs,
            i.consistent,
            i.decisions.iter().filter(|d| d.consistent).count(),
            optimal.join(" "),
            ideal
        );
    }
    out
}

fn summary<S>(a: &ConsistencyAnalysis<S>) -> String {
    let (n_dec, n_dec_ok) = a.n_decisions();
    let n_int = a.internal.len();
    let n_ok = a.n_consistent_states();
    format!(
        "world states (non-terminal): {}\n(world state, configuration) pairs: {}\ninternal states: {n_int}, consistent: {n_ok} ({:.1} %)\novert internal decisions: {n_dec}, consistent: {n_dec_ok} ({:.1} %)\nworld states with no consistent representation: {}\n",
        a.world_states.len(),
        a.n_pairs(),
        100.0 * n_ok as f64 / n_int.max(1) as f64,
        100.0 * n_dec_ok as f64 / n_dec.max(1) as f64,
        a.unrepresentable().len()
    )
}

/// The chain of Figure 5 through the aliased perception (`aliased = false`: transparent).
pub fn chain(format: Format, aliased: bool) -> String {
    let perception = RevealingChain::new(
        if aliased {
            AliasedChain::paper()
        } else {
            AliasedChain::identity(7)
        },
        false,
    );
    let a = analyze(&Chain::paper(), &perception, 0.8).expect("the chain solves");
    let description = format!(
        "task: chain of Figure 5, {} perception, gamma 0.8\n",
        if aliased {
            "aliased (s2 and s5 seen as s'2,5)"
        } else {
            "transparent"
        }
    );
    chain_text(format, &perception, &a, description)
}

/// The chain task of an experiment config (`deictic consistency chain --config`): its length,
/// aliased pairs and look, at its learner's γ (docs/model.md section 8b).
pub fn chain_config(format: Format, config: &ExperimentConfig) -> Result<String, AnalysisError> {
    let (perception, gamma, a) = chain_config_analysis(config)?;
    let pairs = config.task.chain_pairs().unwrap_or_default();
    let pairs = if pairs.is_empty() {
        "none".to_string()
    } else {
        pairs
            .iter()
            .map(|(x, y)| format!("s{x}~s{y}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let description = format!(
        "task: chain of {} non-goal states ({}), aliased pairs: {pairs}, {}, gamma {gamma}\n",
        a.world_states.len(),
        config.name,
        if perception.reveals() {
            "with the look (internal state 256 + k is s_k revealed)"
        } else {
            "no look"
        }
    );
    Ok(chain_text(format, &perception, &a, description))
}

fn chain_text(
    format: Format,
    perception: &RevealingChain,
    a: &ConsistencyAnalysis<ChainState>,
    description: String,
) -> String {
    match format {
        Format::Csv => csv_rows(a, |x| perception.action_name(x)),
        Format::Summary => summary(a),
        Format::Text => {
            let mut out = description;
            out.push_str(&summary(a));
            for i in a.unrepresentable() {
                let _ = writeln!(out, "  s{}", a.world_states[i].0);
            }
            for i in &a.internal {
                let _ = writeln!(
                    out,
                    "internal state {}: represents {} world state(s): {}",
                    i.state.0,
                    i.world_states.len(),
                    if i.consistent {
                        "consistent"
                    } else {
                        "INCONSISTENT"
                    }
                );
                for d in &i.decisions {
                    let _ = writeln!(
                        out,
                        "    ({}, {}): Q*_E in [{:.2}, {:.2}] {}",
                        i.state.0,
                        perception.action_name(d.action),
                        d.q_min,
                        d.q_max,
                        if d.consistent {
                            "consistent"
                        } else {
                            "inconsistent"
                        }
                    );
                }
            }
            out
        }
    }
}

fn describe(s: &MarkedScene) -> String {
    let marker = match s.action {
        Object::Table => "table".to_string(),
        Object::Block(b) => match s.scene.position(b) {
            Some((st, h)) => format!("{st}:{h}"),
            None => "held".to_string(),
        },
    };
    format!("{} (action marker {marker})", s.scene)
}

/// The blocks task with `n_blocks` blocks and the default Figure 3 system.
pub fn blocks(format: Format, n_blocks: u16) -> String {
    blocks_with(format, n_blocks, Figure3Config::default(), Goal::HoldGreen)
}

/// The blocks task with `n_blocks` blocks, the Figure 3 choices `config` and the goal `goal`.
pub fn blocks_with(format: Format, n_blocks: u16, config: Figure3Config, goal: Goal) -> String {
    let (mdp, a) = blocks_analysis(n_blocks, config, goal);
    report(format, System::Figure3, n_blocks, config, goal, &mdp, &a)
}

/// [`blocks_with`] through the sensory-motor system `system` (for [`System::Figure3`], exactly
/// [`blocks_with`]). `n_blocks` must be in 1 to [`MAX_BLOCKS`] (the command line's range).
pub fn blocks_for(
    system: System,
    format: Format,
    n_blocks: u16,
    config: Figure3Config,
    goal: Goal,
) -> String {
    if system == System::Figure3 {
        return blocks_with(format, n_blocks, config, goal);
    }
    let (mdp, a) = analysis_for(system, n_blocks, config, goal)
        .expect("the command line allows 1 to MAX_BLOCKS blocks");
    report(format, system, n_blocks, config, goal, &mdp, &a)
}

/// The system's description in the text report's first two lines: the name after the goal, and
/// what the configuration is.
fn system_text(system: System, config: &Figure3Config) -> (String, &'static str) {
    let choices = describe_choices(config);
    match system {
        System::Figure3 => (
            format!("Figure 3 system with {choices}"),
            "configuration = attention-marker binding",
        ),
        System::ThirdMarker => (
            format!("third-marker system (Figure 3 plus a second attention marker) with {choices}"),
            "configuration = the bindings of both attention markers",
        ),
        System::Propositional => (
            format!(
                "propositional view (the whole world state), Figure 3 overt actions with {choices}"
            ),
            "configuration = none (the internal state codes the world state)",
        ),
    }
}

fn report(
    format: Format,
    system: System,
    n_blocks: u16,
    config: Figure3Config,
    goal: Goal,
    mdp: &MarkedBlocks,
    a: &ConsistencyAnalysis<MarkedScene>,
) -> String {
    // Only overt actions make decisions, and every system's overt actions are Figure 3's.
    let sm = Figure3::new(config);
    match format {
        Format::Csv => csv_rows(a, |x| sm.action_name(x)),
        Format::Summary => format!(
            "{}\n{}\n",
            BlocksScreen::CSV_HEADER,
            screen(mdp, a).csv_row()
        ),
        Format::Text => {
            // The paper's goal is not named, so that its text stays as it was.
            let goal_text = match goal {
                Goal::HoldGreen => String::new(),
                other => format!(", goal {}", other.name()),
            };
            let class_text = match goal {
                Goal::HoldGreen => "blocks above green",
                _ => "blocks to move before the last move",
            };
            let (system_name, configuration) = system_text(system, &config);
            let mut out = format!(
                "task: blocks, {n_blocks} blocks (one green){goal_text}, {system_name}, gamma 0.9 \
                 (whatever the learner's: which decisions are consistent does not depend on it, \
                 docs/model.md section 10.7)\n\
                 world state = (pile, hand, action-marker binding); {configuration}\n\
                 piles (pile and hand): {}\n",
                mdp.n_piles()
            );
            out.push_str(&summary(a));
            let _ = writeln!(out, "\nby difficulty class ({class_text}):\n  class            world states  with a consistent view  consistent views / views");
            for class in DifficultyClass::ALL {
                let idx: Vec<usize> = (0..a.world_states.len())
                    .filter(|&i| goal.class(&a.world_states[i].scene) == Some(class))
                    .collect();
                let with = idx
                    .iter()
                    .filter(|&&i| a.world[i].n_consistent_views > 0)
                    .count();
                let views: usize = idx.iter().map(|&i| a.world[i].n_views).sum();
                let ok: usize = idx.iter().map(|&i| a.world[i].n_consistent_views).sum();
                let _ = writeln!(
                    out,
                    "  {:<16} {:>12}  {:>22}  {:>7} / {}",
                    class.name(),
                    idx.len(),
                    with,
                    ok,
                    views
                );
            }
            let sc = screen(mdp, a);
            let _ = writeln!(
                out,
                "\nmean optimal steps of the start piles (each distinct pile once): {:.2}; by class: {}",
                sc.start_optimum,
                sc.start_optimum_by_class
                    .iter()
                    .zip(DifficultyClass::ALL)
                    .map(|(m, c)| if m.is_nan() {
                        format!("{} none", c.name())
                    } else {
                        format!("{} {m:.2}", c.name())
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            let bad = a.unrepresentable();
            if bad.is_empty() {
                out.push_str("\nevery world state has at least one consistent representation (the paper's assumption 1, Section 4, holds)\n");
            } else {
                let _ = writeln!(
                    out,
                    "\n{} world states have no consistent representation (assumption 1 of Section 4 fails for them); the first 20:",
                    bad.len()
                );
                for &i in bad.iter().take(20) {
                    let _ = writeln!(out, "  {}", describe(&a.world_states[i]));
                }
            }
            out
        }
    }
}
