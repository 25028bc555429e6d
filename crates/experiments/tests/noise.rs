//! The Section 6 task variants through the runner (docs/model.md section 10a): with everything
//! off the records are the base config's; a certain slip leaves the world unchanged and still
//! counts a step; a teacher that says nothing, or speaks with h = 0, draws nothing and changes
//! nothing; the noise and teacher fields are refused out of range, by name.

use deictic_blocks::{BlockId, Object};
use deictic_experiments::config::{
    named, names, ExperimentConfig, TaskConfig, TaskNoise, TeacherConfig,
};
use deictic_experiments::records::TrialRecord;
use deictic_experiments::runner::{run_blocks, BlocksRun, ClassLog};
use deictic_perception::{Environment, Figure3Action};
use std::sync::atomic::AtomicU64;

fn small(name: &str) -> ExperimentConfig {
    let mut c = named(name).unwrap();
    c.runs = 3;
    c.trials = 120;
    c
}

fn records(c: &ExperimentConfig) -> Vec<TrialRecord> {
    run_blocks(
        &c.clone().check().unwrap(),
        0..c.runs,
        2,
        &AtomicU64::new(0),
    )
    .unwrap()
}

fn set_task(c: &mut ExperimentConfig, noise: TaskNoise, teacher: TeacherConfig) {
    let TaskConfig::Blocks {
        noise: n,
        teacher: t,
        ..
    } = &mut c.task
    else {
        panic!("a blocks task")
    };
    *n = noise;
    *t = teacher;
}

/// The base config, the same with the fields written out at zero, and with a teacher that
/// speaks in every trial but with h = 0 (so the distance lookups run on every overt step and add
/// nothing): identical records, so none of them draws a number or changes a reward.
#[test]
fn with_everything_off_the_records_are_the_base_configs() {
    let base = small(names::LION);
    let expected = records(&base);
    let mut zeros = base.clone();
    set_task(&mut zeros, TaskNoise::default(), TeacherConfig::default());
    assert_eq!(records(&zeros), expected);
    let mut mute = base.clone();
    set_task(
        &mut mute,
        TaskNoise::default(),
        TeacherConfig {
            trials: base.trials,
            reward: 0.0,
        },
    );
    assert!(!mute.task.is_plain());
    assert_eq!(records(&mute), expected);
    // The written config of the base is unchanged by the new fields: none of them appears.
    let text = base.to_toml().unwrap();
    assert!(
        !text.contains("noise") && !text.contains("teacher"),
        "{text}"
    );
    // Each variant does change the records (it is wired in).
    for name in [
        names::LION_SLIP_5,
        names::LION_TIP_5,
        names::LION_JITTER,
        names::LION_TEACHER,
    ] {
        assert_ne!(records(&small(name)), expected, "{name}");
    }
}

/// ε = 1: every grasp and place slips, so green is never picked up. Every trial runs its 30 overt
/// steps and fails, and the pile the learner leaves is the pile it got.
#[test]
fn a_certain_slip_leaves_every_pile_unsolved_and_every_step_counted() {
    let mut c = small(names::LION);
    set_task(
        &mut c,
        TaskNoise {
            slip: 1.0,
            ..TaskNoise::default()
        },
        TeacherConfig::default(),
    );
    let recs = records(&c);
    assert!(recs.iter().all(|r| !r.solved && r.steps == c.n_quit));
    // One step by hand on the run's environment: grasp the block under the action marker.
    let mut run = BlocksRun::new(&c.clone().check().unwrap(), 0).unwrap();
    run.next_trial();
    let (before, seen) = (run.env.state().clone(), run.env.observe());
    let bindings = *run.env.config();
    let mut log = ClassLog::new(&mut run.env, false).with_rewards(&run.rewards, 0);
    let feedback = log.act(Figure3Action::Grasp.internal(), &mut run.rng);
    assert_eq!((feedback.reward, feedback.goal), (0.0, false));
    assert_eq!(log.classes.len(), 1, "the slipped step is logged as a step");
    assert_eq!(log.observe(), seen);
    assert_eq!(*log.inner().state(), before);
    assert_eq!(*log.inner().config(), bindings);
}

/// The teacher by hand on pile "gr b r" (green under red), action marker on the red: grasping it
/// is hot (+h on a step the world pays 0 for); in trial K the same step gets nothing.
#[test]
fn the_teacher_rewards_a_hot_step_before_trial_k_only() {
    let c = small(names::LION_TEACHER);
    let TaskConfig::Blocks { teacher, .. } = c.task else {
        unreachable!()
    };
    let experiment = c.check().unwrap();
    let mut run = BlocksRun::new(&experiment, 0).unwrap();
    let grasp = Figure3Action::Grasp.internal();
    for (trial, expected) in [(0, teacher.reward), (teacher.trials, 0.0)] {
        run.env.reset_to("gr b r".parse().unwrap());
        run.env.restore(&deictic_perception::Bindings {
            action: Object::Block(BlockId(1)),
            attention: Object::Table,
        });
        let mut log = ClassLog::new(&mut run.env, false).with_rewards(&run.rewards, trial);
        let feedback = log.act(grasp, &mut run.rng);
        assert_eq!(feedback.reward, expected, "trial {trial}");
        assert_eq!(log.inner().state().to_string(), "g b r hand:r");
    }
}

#[test]
fn noise_and_teacher_fields_out_of_range_are_refused_by_name() {
    let noise = |f: fn(&mut TaskNoise)| {
        let mut c = named(names::LION).unwrap();
        let mut n = TaskNoise::default();
        f(&mut n);
        set_task(&mut c, n, TeacherConfig::default());
        c.check().unwrap_err().to_string()
    };
    let e = noise(|n| n.slip = 1.5);
    assert!(
        e.starts_with("task.noise.slip = 1.5: must be in [0, 1]"),
        "{e}"
    );
    let e = noise(|n| n.tip = -0.1);
    assert!(
        e.starts_with("task.noise.tip = -0.1: must be in [0, 1]"),
        "{e}"
    );
    let e = noise(|n| n.jitter = f64::NAN);
    assert!(e.starts_with("task.noise.jitter = NaN"), "{e}");
    let teacher = |t: TeacherConfig, name: &str| {
        let mut c = named(name).unwrap();
        set_task(&mut c, TaskNoise::default(), t);
        c.check().unwrap_err().to_string()
    };
    let e = teacher(
        TeacherConfig {
            trials: 10,
            reward: -1.0,
        },
        names::LION,
    );
    assert!(
        e.starts_with("task.teacher.reward = -1: must be finite, >= 0"),
        "{e}"
    );
    let e = teacher(
        TeacherConfig {
            trials: 10,
            reward: 1.0,
        },
        names::LION_OUTLIERS,
    );
    assert!(
        e.starts_with("task.teacher.trials = 10: must be 0 for this task"),
        "{e}"
    );
    // In TOML: an unknown field of [task.noise] and a wrong type are named.
    let slip = named(names::LION_SLIP_1).unwrap().to_toml().unwrap();
    let e = ExperimentConfig::from_toml(&slip.replace("slip = 0.01", "slip = 0.01\nslipp = 1"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("slipp"), "{e}");
    let e = ExperimentConfig::from_toml(&slip.replace("slip = 0.01", "slip = \"often\""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("task.noise.slip"), "{e}");
}
