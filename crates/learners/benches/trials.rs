//! Benchmarks of whole learning trials on the green-block task with the Figure 3 system: one
//! lion, one plain-Q and one variance-subtraction trial on 4 blocks, and the lion with 20 and 100
//! outlying blocks, each from a learner pre-trained for 200 trials (and the lion on 4 blocks after
//! 1000), with throughput in internal actions (overt plus perceptual) per second.

mod common;

use common::{calibrated_lion, generator, n_blocks, piles, plain_q, variance, LIMITS, OUTLIERS};
use criterion::measurement::WallTime;
use criterion::{criterion_main, BenchmarkGroup, BenchmarkId, Criterion, Throughput};
use deictic_blocks::{BlocksTask, Scene};
use deictic_learners::{Learner, Lion, QLearner, TrialMode, TrialReport, VarianceSubtraction};
use deictic_perception::{Embodied, Figure3, SensoryMotor};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::time::{Duration, Instant};

type BlocksEnv = Embodied<BlocksTask, Figure3>;

/// Trials the learner is trained for before it is timed.
const PRETRAIN_TRIALS: usize = 200;
/// Timed trials run from one restored copy of the pre-trained learner before it is restored
/// again: after pre-training for `n` trials, the timed trials are trials `n + 1 ..= n + SEGMENT`
/// of a run, learning as they go (and growing the table as a run does).
const SEGMENT: usize = 50;
/// Segments of the calibration pass that measures the internal actions per trial.
const CALIBRATION_SEGMENTS: usize = 8;
/// Overt actions of the Figure 3 system (checked against `Figure3::n_overt` in the setup).
const N_OVERT: usize = 8;
/// Perceptual actions of the Figure 3 system.
const N_PERCEPTUAL: usize = 6;
/// Pre-generated start piles, cycled through by the timed trials.
const PILES: usize = 256;

/// A pre-trained learner, its environment, and the piles the timed trials start from.
struct Prepared<L> {
    pretrained: L,
    learner: L,
    env: BlocksEnv,
    piles: Vec<Scene>,
    next: usize,
    left_in_segment: usize,
    rng: Pcg64Mcg,
    report: TrialReport,
}

impl<L: Learner + Clone> Prepared<L> {
    /// Trains `learner` for `pretrain` trials on the 4-block task with `outliers` outlying blocks.
    fn new(mut learner: L, outliers: u16, pretrain: usize, seed: u64) -> Self {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let task = BlocksTask {
            generator: generator(outliers),
            ..BlocksTask::default()
        };
        let mut env = Embodied::new(task, Figure3::default(), task.generator.generate(&mut rng));
        assert_eq!(
            (
                env.sensory_motor().n_overt(),
                env.sensory_motor().n_perceptual()
            ),
            (N_OVERT, N_PERCEPTUAL)
        );
        let mut report = TrialReport::default();
        for _ in 0..pretrain {
            env.reset(&mut rng);
            learner.run_trial(&mut env, LIMITS, &mut rng, &mut report, TrialMode::Learn);
        }
        Self {
            learner: learner.clone(),
            pretrained: learner,
            env,
            piles: piles(outliers, PILES, seed ^ 0xA5A5),
            next: 0,
            left_in_segment: 0,
            rng,
            report,
        }
    }

    /// Runs the next trial: every `SEGMENT` trials the learner is first put back to the
    /// pre-trained one (a fresh clone, as it was right after pre-training). Only `run_trial`
    /// is timed; the restore and the reset to the next pile are not.
    fn trial(&mut self) -> Duration {
        if self.left_in_segment == 0 {
            self.learner = self.pretrained.clone();
            self.left_in_segment = SEGMENT;
        }
        self.left_in_segment -= 1;
        let pile = self.piles[self.next % self.piles.len()].clone();
        self.next += 1;
        self.env.reset_to(pile);
        let start = Instant::now();
        self.learner.run_trial(
            &mut self.env,
            LIMITS,
            &mut self.rng,
            &mut self.report,
            TrialMode::Learn,
        );
        start.elapsed()
    }

    /// The calibration pass: mean internal actions (overt plus perceptual) per trial over
    /// `CALIBRATION_SEGMENTS` segments of the same protocol as the timed trials.
    fn calibrate(&mut self, label: &str) -> u64 {
        let n = CALIBRATION_SEGMENTS * SEGMENT;
        let (mut actions, mut steps, mut solved) = (0u64, 0u64, 0usize);
        let mut time = Duration::ZERO;
        for _ in 0..n {
            time += self.trial();
            actions += (self.report.steps + self.report.perceptual_actions) as u64;
            steps += self.report.steps as u64;
            solved += self.report.solved as usize;
        }
        let per_trial = actions as f64 / n as f64;
        eprintln!(
            "calibration {label}: {per_trial:.1} internal actions/trial ({:.1} overt), {:.0}% solved, \
             {} states in the pre-trained table, {:.2} us/trial",
            steps as f64 / n as f64,
            100.0 * solved as f64 / n as f64,
            self.pretrained.table().map_or(0, |t| t.n_states()),
            time.as_secs_f64() * 1e6 / n as f64,
        );
        self.next = 0;
        self.left_in_segment = 0;
        per_trial.round() as u64
    }
}

/// Times one trial of a pre-trained learner, with its mean internal actions per trial as the
/// throughput.
fn bench_trial<L: Learner + Clone>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    learner: L,
    outliers: u16,
    pretrain: usize,
    seed: u64,
) {
    let param = format!("blocks={}/pretrained={pretrain}", n_blocks(outliers));
    let mut prepared = Prepared::new(learner, outliers, pretrain, seed);
    let actions = prepared.calibrate(&format!("{name}/{param}"));
    let id = BenchmarkId::new(name, param);
    group.throughput(Throughput::Elements(actions));
    group.bench_function(id, |b| {
        b.iter_custom(|iters| (0..iters).map(|_| prepared.trial()).sum())
    });
}

fn configure(group: &mut BenchmarkGroup<'_, WallTime>) {
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
}

fn four_blocks(c: &mut Criterion) {
    let mut group = c.benchmark_group("trial");
    configure(&mut group);
    let lion = || Lion::new(calibrated_lion(), N_OVERT, N_PERCEPTUAL).expect("valid parameters");
    bench_trial(&mut group, "lion", lion(), 0, PRETRAIN_TRIALS, 21);
    // The end of a paper-length (1000-trial) run, where trials are shorter.
    bench_trial(&mut group, "lion", lion(), 0, 1000, 25);
    let q = QLearner::new(plain_q(), N_OVERT, N_PERCEPTUAL).expect("valid parameters");
    bench_trial(&mut group, "plain-q", q, 0, PRETRAIN_TRIALS, 22);
    let vs = VarianceSubtraction::new(variance(), N_OVERT, N_PERCEPTUAL).expect("valid parameters");
    bench_trial(
        &mut group,
        "variance-subtraction",
        vs,
        0,
        PRETRAIN_TRIALS,
        23,
    );
    group.finish();
}

fn lion_outliers(c: &mut Criterion) {
    let mut group = c.benchmark_group("trial");
    configure(&mut group);
    for &outliers in &OUTLIERS[1..] {
        let lion = Lion::new(calibrated_lion(), N_OVERT, N_PERCEPTUAL).expect("valid parameters");
        bench_trial(&mut group, "lion", lion, outliers, PRETRAIN_TRIALS, 24);
    }
    group.finish();
}

/// The group lives in a private module: `criterion_group!` defines an undocumented `pub fn`.
mod group {
    criterion::criterion_group!(benches, super::four_blocks, super::lion_outliers);
}

criterion_main!(group::benches);
