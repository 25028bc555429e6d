//! `deictic trace`: one trial step by step. Trains the learner of run 0 for K trials, then records
//! trial K: every perceptual action and the view it led to, each overt decision with its views
//! `S_t`, the policy decision and the lion, and each update with its error and whether it was
//! suppressed. World states are shown beside the decisions for the reader (the learner never saw them).

use deictic_blocks::Color;
use deictic_experiments::config::{Experiment, LearnerConfig};
use deictic_experiments::runner::{BlocksRun, ClassLog, DecisionLabels};
use deictic_learners::{Learner, TraceEvent, TrialMode, TrialReport};
use deictic_perception::{InternalState, MarkerAspects, Observation, SensoryMotor};
use std::fmt::Write;

fn marker(m: &MarkerAspects) -> String {
    let color = match m.color {
        None => "table",
        Some(Color::Red) => "red",
        Some(Color::Green) => "green",
        Some(Color::Blue) => "blue",
    };
    let mut s = color.to_string();
    if m.is_block {
        let _ = write!(
            s,
            " above={}",
            if m.blocks_above >= 3 {
                "3+".to_string()
            } else {
                m.blocks_above.to_string()
            }
        );
        if m.on_table {
            s.push_str(" on-table");
        }
        if m.held {
            s.push_str(" held");
        }
    }
    s
}

/// A one-line reading of a Figure 3 internal state.
pub fn describe_state(state: InternalState) -> String {
    let o = Observation::decode(state);
    format!(
        "#{:<7} +[{}] *[{}]{}{}{}",
        state.0,
        marker(&o.action),
        marker(&o.attention),
        if o.vertically_aligned {
            " same-stack"
        } else {
            ""
        },
        if o.horizontally_aligned {
            " same-height"
        } else {
            ""
        },
        if o.object_in_hand { " hand-full" } else { "" }
    )
}

/// Runs the trace; an error message if the config cannot be traced.
pub fn trace(config: &Experiment, trial: u32) -> Result<String, String> {
    let Some(BlocksRun {
        mut rng,
        sm,
        mut env,
        mut learner,
        limits,
        ..
    }) = BlocksRun::new(config, 0).ok().map(|r| {
        let oracle = matches!(config.learner, LearnerConfig::Lion(p) if !p.oracle.is_off());
        r.with_labels(
            oracle
                .then(|| DecisionLabels::for_task(&config.task))
                .flatten()
                .as_ref(),
        )
    })
    else {
        return Err(format!(
            "experiment {:?} has a chain task; trace works on blocks tasks",
            config.name
        ));
    };
    let mut report = TrialReport::default();
    for _ in 0..trial {
        env.reset(&mut rng);
        learner.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
    }
    env.reset(&mut rng);
    let start = env.state().clone();
    report.record_trace = true;
    let mut log = ClassLog::new(&mut env, true);
    learner.run_trial(&mut log, limits, &mut rng, &mut report, TrialMode::Learn);
    let states = std::mem::take(&mut log.states);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "experiment {} seed {} trial {}: start pile {} (class {})",
        config.name,
        config.seed,
        trial,
        start,
        start.difficulty_class().map_or("-", |c| c.name())
    );
    let mut overt = 0usize;
    for event in &report.trace {
        match event {
            TraceEvent::Perceptual { from, action, to } => {
                let _ = writeln!(
                    out,
                    "    look {:<20} {} -> {}",
                    sm.action_name(*action),
                    from.0,
                    describe_state(*to)
                );
            }
            TraceEvent::Overt {
                views,
                value_estimate,
                policy,
                random,
                lion,
                lion_value,
            } => {
                let world = states.get(overt).map_or("?".to_string(), |s| s.to_string());
                let _ = writeln!(out, "step {overt}: world {world}");
                for v in views {
                    let _ = writeln!(out, "    view {}", describe_state(*v));
                }
                let _ = writeln!(
                    out,
                    "    V_E={value_estimate:.1} policy=({}, {}) {} lion=({}, {}) Q={lion_value:.1}",
                    policy.0 .0,
                    sm.action_name(policy.1),
                    if *random { "random action" } else { "follows policy" },
                    lion.0 .0,
                    sm.action_name(lion.1)
                );
                overt += 1;
            }
            TraceEvent::Update(u) => {
                let _ = writeln!(
                    out,
                    "    update lion ({}, {}) error={:.1}{}",
                    u.state.0,
                    sm.action_name(u.action),
                    u.error,
                    if u.suppressed { " SUPPRESSED" } else { "" }
                );
            }
        }
    }
    if report.trace.is_empty() {
        let _ = writeln!(
            out,
            "(this learner records no trace; {} overt steps, solved={})",
            report.steps, report.solved
        );
    }
    let _ = writeln!(
        out,
        "end: {} overt steps, {} perceptual actions, solved={}",
        report.steps, report.perceptual_actions, report.solved
    );
    Ok(out)
}
