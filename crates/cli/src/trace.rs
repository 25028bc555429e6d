//! `deictic trace`: one trial step by step. Trains the learner of run 0 for K trials, then records
//! trial K as a [`Trace`]: every perceptual action and the view it led to, each overt decision with
//! its views `S_t` and their values, the policy decision and the lion, each update with its error
//! and whether it was suppressed, the consistency label of each decision (the exact analysis of
//! Section 3, when the task is small enough), and the world with both markers at every event (for
//! the reader: the learner never saw it). [`render_text`] prints it; [`render_html`] writes the
//! self-contained viewer page (`trace.html`, in the manner of the paper's Figures 8–9).

use deictic_blocks::{BlockId, Color, Object, Scene};
use deictic_experiments::config::{Experiment, LearnerConfig};
use deictic_experiments::output;
use deictic_experiments::runner::{BlocksEnv, BlocksRun, ClassLog, DecisionLabels};
use deictic_learners::{Learner, OracleMode, Suppression, TraceEvent, TrialMode, TrialReport};
use deictic_perception::{
    Bindings, Environment, Feedback, InternalAction, InternalState, MarkerAspects, Observation,
    SensoryMotor,
};
use rand::Rng;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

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

/// A traced trial: what the text trace prints and the HTML viewer shows, from one replay.
#[derive(Clone, Debug, Serialize)]
pub struct Trace {
    /// The experiment's name.
    pub experiment: String,
    /// The learner's kind (`lion`, `plain-q`, ...).
    pub learner: String,
    /// Master seed (in the page's JSON a string: JavaScript's numbers round above 2^53).
    #[serde(serialize_with = "as_string")]
    pub seed: u64,
    /// What a suppressed update does to the lion's value under this learner's rule (the
    /// viewer's note under such an update).
    pub suppression: String,
    /// The traced trial (0-based; the learner was trained on the trials before it).
    pub trial: u32,
    /// The start pile in pile notation.
    pub start: String,
    /// The start pile's difficulty class, if it has one.
    pub class: Option<String>,
    /// The name of each internal action, by index (overt first).
    pub actions: Vec<String>,
    /// Number of overt internal actions (the first `n_overt` of `actions`).
    pub n_overt: usize,
    /// Whether the exact consistency analysis labels this task's decisions
    /// (`DecisionLabels::for_task`); without it every label is `null`.
    pub labelled: bool,
    /// Every internal state the trace mentions, decoded (keyed by its number).
    pub states: BTreeMap<u32, StateInfo>,
    /// The world with both markers: the start, and after every internal action.
    pub frames: Vec<Frame>,
    /// The trial's events, in order.
    pub events: Vec<Event>,
    /// Whether the learner records a trace at all (plain Q and the random agent do not).
    pub records_trace: bool,
    /// Overt actions taken.
    pub steps: u32,
    /// Perceptual actions taken.
    pub perceptual_actions: u32,
    /// Whether the green block was picked up.
    pub solved: bool,
}

/// `value` written as a JSON string.
fn as_string<S: serde::Serializer>(value: &u64, serializer: S) -> Result<S::Ok, S::Error> {
    serializer.serialize_str(&value.to_string())
}

/// The sentence under a suppressed update in the viewer: why the lion was suppressed and what its
/// value became, under the suppression rule and oracle of `learner` (docs/model.md section 9.10).
fn suppression_note(learner: &LearnerConfig) -> String {
    let LearnerConfig::Lion(p) = learner else {
        return "This learner does not suppress.".to_string();
    };
    if matches!(p.oracle, OracleMode::Suppression | OracleMode::Both) {
        return "The oracle labels this decision inconsistent (the exact analysis of Section 3), so \
                it is suppressed whatever the error's sign: its action value is reset to 0 (a \
                decision the labels do not know follows the configured rule)."
            .to_string();
    }
    let suspected = "the lion overestimated its 1-step return, so it is suspected of being \
                     inconsistent and suppressed";
    match p.suppression {
        Suppression::Full => format!(
            "A negative error: {suspected} (Figure 7: its action value is reset to 0; Section 4.2)."
        ),
        Suppression::Threshold { threshold } => format!(
            "An error below \u{2212}{threshold}: {suspected} (its action value is reset to 0; the \
             threshold variant of Section 6.1)."
        ),
        Suppression::Partial { fraction } => format!(
            "A negative error: {suspected}; its action value is set to {fraction} of the 1-step \
             target, not to 0 (the partial variant of Section 6.1)."
        ),
        Suppression::RelativeThreshold { fraction } => format!(
            "An error below \u{2212}{fraction}\u{b7}|Q|: {suspected} (its action value is reset to \
             0; the relative threshold, docs/model.md section 9.10)."
        ),
        Suppression::Off => "This lion does not suppress (the ablation).".to_string(),
    }
}

/// An internal state decoded into the fields of Figure 3.
#[derive(Clone, Debug, Serialize)]
pub struct StateInfo {
    /// The 20 bits, bit 0 first, grouped peripheral | action | attention | relational.
    pub bits: String,
    /// The one-line reading of the text trace.
    pub text: String,
    /// Peripheral: a red block is in the scene.
    pub red_in_scene: bool,
    /// Peripheral: a green block is in the scene.
    pub green_in_scene: bool,
    /// Peripheral: a blue block is in the scene.
    pub blue_in_scene: bool,
    /// Peripheral: the hand holds a block.
    pub object_in_hand: bool,
    /// Local aspects at the action marker.
    pub action: MarkerInfo,
    /// Local aspects at the attention marker.
    pub attention: MarkerInfo,
    /// Relational: the markers are in the same stack.
    pub vertically_aligned: bool,
    /// Relational: the markers are at the same height.
    pub horizontally_aligned: bool,
    /// Whether the state is consistent (Section 3); `None` if the task is not labelled or the
    /// analysis never saw the state.
    pub consistent: Option<bool>,
}

/// The local aspects of one marker, decoded.
#[derive(Clone, Debug, Serialize)]
pub struct MarkerInfo {
    /// `red`, `green`, `blue`, or `none` (the table).
    pub color: &'static str,
    /// `block` or `table`.
    pub shape: &'static str,
    /// Blocks above the marked object: `0`, `1`, `2` or `3+`.
    pub blocks_above: &'static str,
    /// The marked block sits on the table.
    pub on_table: bool,
    /// The marked block is held.
    pub held: bool,
}

/// A block as drawn: its identity and color.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct BlockInfo {
    /// `b` and the block's number: the name markers refer to.
    pub id: u16,
    /// `red`, `green` or `blue`.
    pub color: &'static str,
}

/// The world and the marker bindings at one moment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frame {
    /// The pile in pile notation.
    pub pile: String,
    /// Stacks left to right, each bottom to top.
    pub stacks: Vec<Vec<BlockInfo>>,
    /// The held block.
    pub held: Option<BlockInfo>,
    /// What the action marker is bound to: `table` or `bN` (block N).
    pub action: String,
    /// What the attention marker is bound to: `table` or `bN`.
    pub attention: String,
    /// The internal state the sensory-motor system reports here (`P`).
    pub state: u32,
}

/// A decision `(s, a)` with its consistency label.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Decision {
    /// The internal state.
    pub state: u32,
    /// The internal action's index.
    pub action: u8,
    /// Whether the decision is consistent (Equation 16); `None` if not labelled.
    pub consistent: Option<bool>,
}

/// A view of `S_t` at an overt decision.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ViewInfo {
    /// The internal state.
    pub state: u32,
    /// `V_I(s)` when the decision was made.
    pub value: f64,
}

/// One event of the traced trial; `frame` indexes [`Trace::frames`]: the world as it is at the
/// event (after a perceptual action; before an overt one).
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Event {
    /// A perceptual action and the view it produced.
    Perceptual {
        /// The frame after the action.
        frame: usize,
        /// The view before.
        from: u32,
        /// The perceptual action's index.
        action: u8,
        /// The view after.
        to: u32,
    },
    /// An overt decision.
    Overt {
        /// The frame the overt action is taken in.
        frame: usize,
        /// Overt-step index (0-based).
        step: u32,
        /// The world state in pile notation (`None` if it was not recorded).
        world: Option<String>,
        /// The views `S_t` with their values.
        views: Vec<ViewInfo>,
        /// `V_E = max_{s ∈ S_t} V_I(s)`.
        value_estimate: f64,
        /// The policy decision `(s_π, a_π)`.
        policy: Decision,
        /// Whether the action was drawn at random instead of following the policy.
        random: bool,
        /// The lion `(s_L, a_L)`.
        lion: Decision,
        /// The lion's action value.
        lion_value: f64,
    },
    /// An update of an earlier overt decision (the lion).
    Update {
        /// The frame when the update is made.
        frame: usize,
        /// Overt-step index of the updated decision.
        step: u32,
        /// The updated decision.
        decision: Decision,
        /// The 1-step error `target − Q` before the update.
        error: f64,
        /// Whether the update was suppressed.
        suppressed: bool,
    },
}

fn color_name(c: Color) -> &'static str {
    match c {
        Color::Red => "red",
        Color::Green => "green",
        Color::Blue => "blue",
    }
}

fn object_name(o: Object) -> String {
    match o {
        Object::Table => "table".to_string(),
        Object::Block(BlockId(b)) => format!("b{b}"),
    }
}

fn marker_info(m: &MarkerAspects) -> MarkerInfo {
    MarkerInfo {
        color: m.color.map_or("none", color_name),
        shape: if m.is_block { "block" } else { "table" },
        blocks_above: ["0", "1", "2", "3+"][m.blocks_above.min(3) as usize],
        on_table: m.on_table,
        held: m.held,
    }
}

fn state_info(state: InternalState, labels: Option<&DecisionLabels>) -> StateInfo {
    let o = Observation::decode(state);
    StateInfo {
        bits: o.bit_string(),
        text: describe_state(state),
        red_in_scene: o.red_in_scene,
        green_in_scene: o.green_in_scene,
        blue_in_scene: o.blue_in_scene,
        object_in_hand: o.object_in_hand,
        action: marker_info(&o.action),
        attention: marker_info(&o.attention),
        vertically_aligned: o.vertically_aligned,
        horizontally_aligned: o.horizontally_aligned,
        consistent: labels
            .filter(|l| l.is_consistent(state, InternalAction(0)).is_some())
            .map(|l| l.is_consistent_state(state)),
    }
}

fn frame(env: &BlocksEnv) -> Frame {
    let scene: &Scene = env.state();
    let bindings: &Bindings = env.config();
    let block = |b: BlockId| BlockInfo {
        id: b.0,
        color: color_name(scene.color(b)),
    };
    Frame {
        pile: scene.to_string(),
        stacks: scene
            .stacks()
            .iter()
            .map(|s| s.iter().map(|&b| block(b)).collect())
            .collect(),
        held: scene.held().map(block),
        action: object_name(bindings.action),
        attention: object_name(bindings.attention),
        state: env.observe().0,
    }
}

/// One internal action as the recorder saw it: the world before and after.
struct Act {
    overt: bool,
    before: Frame,
    after: Frame,
}

/// Wraps the environment of the traced trial and records the world before and after every
/// internal action; it changes nothing the learner sees.
struct Recorder<'a, 'b> {
    /// The environment as the runner steps it: with the task's payoff jitter and teacher.
    env: &'a mut ClassLog<'b>,
    acts: Vec<Act>,
}

impl Environment for Recorder<'_, '_> {
    type Snapshot = <BlocksEnv as Environment>::Snapshot;
    deictic_perception::delegate_environment!(env: all);
    fn act<R: Rng + ?Sized>(&mut self, action: InternalAction, rng: &mut R) -> Feedback {
        let before = frame(self.env.inner());
        let feedback = self.env.act(action, rng);
        self.acts.push(Act {
            overt: action.index() < self.env.n_overt(),
            before,
            after: frame(self.env.inner()),
        });
        feedback
    }
}

/// Replays run 0 of `config` for `trial` trials and records the next one; an error message if the
/// config cannot be traced (a chain task).
pub fn record(config: &Experiment, trial: u32) -> Result<Trace, String> {
    if matches!(config.learner, LearnerConfig::FullStateQ(_)) {
        return Err(format!(
            "experiment {:?} has a full-state learner, whose states are not Figure 3's internal \
             states; trace works on learners over the Figure 3 system",
            config.name
        ));
    }
    let labels = DecisionLabels::for_task(&config.task);
    let oracle = matches!(config.learner, LearnerConfig::Lion(p) if !p.oracle.is_off());
    let Some(BlocksRun {
        mut rng,
        task,
        sm,
        mut env,
        mut learner,
        limits,
        rewards,
        ..
    }) = BlocksRun::new(config, 0)
        .ok()
        .map(|r| r.with_labels(config, labels.as_ref().filter(|_| oracle)))
    else {
        return Err(format!(
            "experiment {:?} has a chain task; trace works on blocks tasks",
            config.name
        ));
    };
    let mut report = TrialReport::default();
    // Every trial goes through the runner's reward rule (the payoff jitter and the teacher of
    // Section 6), as `BlocksRun` plays it, so that trial K is the row of trials.csv.
    for t in 0..trial {
        env.reset(&mut rng);
        let mut log = ClassLog::new(&mut env, false).with_rewards(&rewards, t);
        learner.run_trial(&mut log, limits, &mut rng, &mut report, TrialMode::Learn);
    }
    env.reset(&mut rng);
    let start = env.state().clone();
    let first = frame(&env);
    report.record_trace = true;
    let mut log = ClassLog::new(&mut env, false).with_rewards(&rewards, trial);
    let mut recorder = Recorder {
        env: &mut log,
        acts: Vec::new(),
    };
    learner.run_trial(
        &mut recorder,
        limits,
        &mut rng,
        &mut report,
        TrialMode::Learn,
    );
    let acts = recorder.acts;

    let labels = labels.as_ref();
    let decision = |state: InternalState, action: InternalAction| Decision {
        state: state.0,
        action: action.0,
        consistent: labels.and_then(|l| l.is_consistent(state, action)),
    };
    let mut frames = vec![first];
    let mut current = 0usize;
    let mut perceptual = acts.iter().filter(|a| !a.overt);
    let mut overt_acts = acts.iter().filter(|a| a.overt);
    let push = |f: &Frame, frames: &mut Vec<Frame>| {
        if frames.last() != Some(f) {
            frames.push(f.clone());
        }
        frames.len() - 1
    };
    let mut events = Vec::with_capacity(report.trace.len());
    let mut mentioned = vec![InternalState(frames[0].state)];
    let mut overt = 0u32;
    for event in &report.trace {
        events.push(match event {
            TraceEvent::Perceptual { from, action, to } => {
                if let Some(a) = perceptual.next() {
                    current = push(&a.after, &mut frames);
                }
                mentioned.extend([*from, *to]);
                Event::Perceptual {
                    frame: current,
                    from: from.0,
                    action: action.0,
                    to: to.0,
                }
            }
            TraceEvent::Overt {
                views,
                view_values,
                value_estimate,
                policy,
                random,
                lion,
                lion_value,
            } => {
                let (at, world) = match overt_acts.next() {
                    Some(a) => {
                        let at = push(&a.before, &mut frames);
                        current = push(&a.after, &mut frames);
                        (at, Some(a.before.pile.clone()))
                    }
                    None => (current, None),
                };
                mentioned.extend(views.iter().copied());
                let step = overt;
                overt += 1;
                Event::Overt {
                    frame: at,
                    step,
                    world,
                    views: views
                        .iter()
                        .zip(view_values)
                        .map(|(s, &value)| ViewInfo { state: s.0, value })
                        .collect(),
                    value_estimate: *value_estimate,
                    policy: decision(policy.0, policy.1),
                    random: *random,
                    lion: decision(lion.0, lion.1),
                    lion_value: *lion_value,
                }
            }
            TraceEvent::Update(u) => {
                mentioned.push(u.state);
                Event::Update {
                    frame: current,
                    step: u.step,
                    decision: decision(u.state, u.action),
                    error: u.error,
                    suppressed: u.suppressed,
                }
            }
        });
    }
    for a in &acts {
        mentioned.extend([InternalState(a.before.state), InternalState(a.after.state)]);
    }
    let states = mentioned
        .into_iter()
        .map(|s| (s.0, state_info(s, labels)))
        .collect();
    Ok(Trace {
        experiment: config.name.clone(),
        learner: config.learner.kind().to_string(),
        seed: config.seed,
        suppression: suppression_note(&config.learner),
        trial,
        start: start.to_string(),
        class: task.goal.class(&start).map(|c| c.name().to_string()),
        actions: (0..sm.n_overt() + sm.n_perceptual())
            .map(|a| sm.action_name(InternalAction(a as u8)).to_string())
            .collect(),
        n_overt: sm.n_overt(),
        labelled: labels.is_some(),
        states,
        frames,
        events,
        records_trace: !report.trace.is_empty(),
        steps: report.steps,
        perceptual_actions: report.perceptual_actions,
        solved: report.solved,
    })
}

/// The text trace of `deictic trace`.
pub fn render_text(t: &Trace) -> String {
    let name = |a: u8| t.actions.get(a as usize).map_or("unknown", String::as_str);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "experiment {} seed {} trial {}: start pile {} (class {})",
        t.experiment,
        t.seed,
        t.trial,
        t.start,
        t.class.as_deref().unwrap_or("-")
    );
    for event in &t.events {
        match event {
            Event::Perceptual {
                from, action, to, ..
            } => {
                let _ = writeln!(
                    out,
                    "    look {:<20} {} -> {}",
                    name(*action),
                    from,
                    describe_state(InternalState(*to))
                );
            }
            Event::Overt {
                step,
                world,
                views,
                value_estimate,
                policy,
                random,
                lion,
                lion_value,
                ..
            } => {
                let world = world.as_deref().unwrap_or("?");
                let _ = writeln!(out, "step {step}: world {world}");
                for v in views {
                    let _ = writeln!(out, "    view {}", describe_state(InternalState(v.state)));
                }
                let _ = writeln!(
                    out,
                    "    V_E={value_estimate:.1} policy=({}, {}) {} lion=({}, {}) Q={lion_value:.1}",
                    policy.state,
                    name(policy.action),
                    if *random { "random action" } else { "follows policy" },
                    lion.state,
                    name(lion.action)
                );
            }
            Event::Update {
                decision,
                error,
                suppressed,
                ..
            } => {
                let _ = writeln!(
                    out,
                    "    update lion ({}, {}) error={:.1}{}",
                    decision.state,
                    name(decision.action),
                    error,
                    if *suppressed { " SUPPRESSED" } else { "" }
                );
            }
        }
    }
    if !t.records_trace {
        let _ = writeln!(
            out,
            "(this learner records no trace; {} overt steps, solved={})",
            t.steps, t.solved
        );
    }
    let _ = writeln!(
        out,
        "end: {} overt steps, {} perceptual actions, solved={}",
        t.steps, t.perceptual_actions, t.solved
    );
    out
}

/// The viewer page: `trace.html` with the trace embedded as JSON.
const TEMPLATE: &str = include_str!("trace.html");

/// Where the template takes the trace's JSON.
const DATA_SLOT: &str = "/*TRACE_JSON*/null";

/// The self-contained HTML viewer of a trace: one file, no network (inline CSS, JS and SVG).
pub fn render_html(t: &Trace) -> String {
    let json = serde_json::to_string(t).expect("a trace serializes");
    // Inside <script>, "</" could end the element early; JSON allows "<\/" for "</".
    let json = json.replace("</", "<\\/");
    TEMPLATE.replacen(DATA_SLOT, &json, 1)
}

/// Writes [`render_html`] to `path` atomically (a temporary file beside it, then a rename), so a
/// failed write leaves no partial page; the error names `--html` and the path.
pub fn write_html(t: &Trace, path: &Path) -> Result<(), String> {
    let bad = |why: String| format!("--html {}: {why}", path.display());
    if path.is_dir() {
        return Err(bad(
            "is a folder; give a file name such as trace.html".to_string()
        ));
    }
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(p) = parent.filter(|p| !p.is_dir()) {
        let why = if p.exists() {
            "is not a folder"
        } else {
            "does not exist"
        };
        return Err(bad(format!("{} {why}", p.display())));
    }
    output::write_atomic_through(path, render_html(t).as_bytes())
        .map_err(|e| bad(format!("cannot write there: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use deictic_experiments::config;
    use deictic_learners::LionParams;

    fn lion(trial: u32) -> Trace {
        record(&config::named("lion").unwrap().check().unwrap(), trial).expect("lion traces")
    }

    #[test]
    fn the_note_under_a_suppressed_update_follows_the_learners_rule() {
        let note = |name: &str| suppression_note(&config::named(name).unwrap().learner);
        assert!(
            note("lion").contains("reset to 0; Section 4.2"),
            "{}",
            note("lion")
        );
        let partial = note("lion-partial");
        assert!(
            partial.contains("set to 0.95 of the 1-step target, not to 0"),
            "{partial}"
        );
        let relative = note("lion-threshold");
        assert!(
            relative.contains("|Q|: the lion overestimated"),
            "{relative}"
        );
        assert!(note("lion-no-suppression").contains("does not suppress"));
        assert!(note("variance-subtraction").contains("does not suppress"));
        let with = |change: &dyn Fn(&mut LionParams)| {
            let mut learner = config::named("lion").unwrap().learner;
            if let LearnerConfig::Lion(p) = &mut learner {
                change(p);
            }
            suppression_note(&learner)
        };
        let threshold = with(&|p| p.suppression = Suppression::Threshold { threshold: 100.0 });
        assert!(
            threshold.contains("below \u{2212}100:") && threshold.contains("threshold variant"),
            "{threshold}"
        );
        let oracle = with(&|p| p.oracle = OracleMode::Suppression);
        assert!(
            oracle.contains("oracle labels this decision inconsistent"),
            "{oracle}"
        );
        // The seed is a string in the page's JSON, exact above 2^53.
        let mut t = lion(0);
        t.seed = u64::MAX;
        let json = serde_json::to_value(&t).unwrap();
        assert_eq!(json["seed"], serde_json::json!(u64::MAX.to_string()));
    }

    #[test]
    fn the_traced_trial_is_the_runners_trial_for_every_traceable_experiment() {
        // Payoff jitter and the teacher change what the learner learns, so a trace that
        // skipped them drifted from trials.csv (lion-teacher, lion-jitter, ...).
        use deictic_experiments::runner::run_blocks_run;
        use std::sync::atomic::AtomicU64;
        let mut traced = 0;
        for name in config::named_experiments().into_iter().map(|c| c.name) {
            let mut c = config::named(&name).unwrap();
            c.trials = c.trials.min(160);
            let c = c.check().unwrap();
            let Ok(records) = run_blocks_run(&c, 0, None, &AtomicU64::new(0)) else {
                continue; // a chain task
            };
            for k in [3, 37, 159] {
                let Ok(t) = record(&c, k) else {
                    continue; // a learner trace does not follow (full-state)
                };
                let row = &records[k as usize];
                assert_eq!(
                    (t.steps, t.perceptual_actions, t.solved),
                    (row.steps, row.perceptual_actions, row.solved),
                    "{name}, trial {k}"
                );
                traced += 1;
            }
        }
        assert!(traced > 100, "{traced} traces compared");
    }

    #[test]
    fn the_html_is_self_contained_and_holds_every_event() {
        let t = lion(300);
        let html = render_html(&t);
        assert!(!html.contains("http://") && !html.contains("https://"));
        assert!(!html.contains(DATA_SLOT), "the data slot is filled");
        for tag in ["<script src", "<link", "<img", "@import", "url("] {
            assert!(!html.contains(tag), "the page loads nothing ({tag})");
        }
        let start = html.find("/*TRACE*/").expect("the data marker") + "/*TRACE*/".len();
        let end = start + html[start..].find(";/*END*/").expect("the end marker");
        let data: serde_json::Value =
            serde_json::from_str(&html[start..end]).expect("the embedded JSON parses");
        let events = data["events"].as_array().expect("events");
        assert_eq!(events.len(), t.events.len());
        assert!(t.events.len() > 20, "a trial with many events");
        for (e, j) in t.events.iter().zip(events) {
            let (kind, frame) = match e {
                Event::Perceptual { frame, .. } => ("perceptual", frame),
                Event::Overt { frame, .. } => ("overt", frame),
                Event::Update { frame, .. } => ("update", frame),
            };
            assert_eq!(j["kind"], kind);
            assert_eq!(j["frame"], *frame);
        }
        assert_eq!(
            data["frames"].as_array().map(Vec::len),
            Some(t.frames.len())
        );
    }

    #[test]
    fn frames_agree_with_the_views_the_learner_saw() {
        let t = lion(300);
        let mut looks = 0;
        for e in &t.events {
            match e {
                Event::Perceptual { frame, to, .. } => {
                    assert_eq!(t.frames[*frame].state, *to);
                    looks += 1;
                }
                Event::Overt {
                    frame, world, lion, ..
                } => {
                    // The calibrated lion restores the lion's view before acting (section 9.8).
                    assert_eq!(t.frames[*frame].state, lion.state);
                    assert_eq!(world.as_deref(), Some(t.frames[*frame].pile.as_str()));
                }
                Event::Update { .. } => {}
            }
        }
        assert_eq!(looks, t.perceptual_actions);
        assert!(t.labelled, "4-block piles are labelled");
        for f in &t.frames {
            assert!(t.states.contains_key(&f.state));
        }
    }
}
