//! A user's own learner run through deictic's public runner API, from a crate outside the
//! workspace: "overt Q", 1-step Q-learning over the internal state that ignores the perceptual
//! actions (it never moves the attention marker), on the `lion` experiment's task and piles.
//! It prints the failure after 1000 trials beside the lion's, from the same piles and seeds.
//!
//! Run with `cargo run --release --manifest-path examples/consumer/Cargo.toml`.

use deictic_experiments::config::named;
use deictic_experiments::runner::{run_blocks, run_blocks_with};
use deictic_learners::{Learner, QTable, TrialLimits, TrialMode, TrialReport};
use deictic_perception::{Environment, InternalAction, InternalState};
use deictic_report::analysis::{final_window, window_estimate};
use rand::Rng;
use std::collections::HashMap;
use std::sync::atomic::AtomicU64;

/// 1-step Q-learning over the 8 overt actions only, exploring with probability 1 − p.
struct OvertQ {
    q: HashMap<InternalState, [f64; 8]>,
    alpha: f64,
    gamma: f64,
    p: f64,
}

impl OvertQ {
    fn best(&self, s: InternalState) -> (usize, f64) {
        let row = self.q.get(&s).copied().unwrap_or([0.0; 8]);
        let mut best = (0, row[0]);
        for (a, &v) in row.iter().enumerate().skip(1) {
            if v > best.1 {
                best = (a, v);
            }
        }
        best
    }

    fn trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: TrialLimits,
        rng: &mut R,
        report: &mut TrialReport,
        learn: bool,
    ) {
        report.clear();
        let mut s = env.observe();
        while report.steps < limits.n_quit {
            let a = if !learn || rng.random::<f64>() < self.p {
                self.best(s).0
            } else {
                rng.random_range(0..8)
            };
            let feedback = env.act(InternalAction(a as u8), rng);
            report.steps += 1;
            let next = env.observe();
            if learn {
                let target = if feedback.goal {
                    feedback.reward
                } else {
                    feedback.reward + self.gamma * self.best(next).1
                };
                let cell = &mut self.q.entry(s).or_insert([0.0; 8])[a];
                *cell += self.alpha * (target - *cell);
            }
            if feedback.goal {
                report.solved = true;
                return;
            }
            s = next;
        }
    }
}

impl Learner for OvertQ {
    fn run_trial<E: Environment, R: Rng + ?Sized>(
        &mut self,
        env: &mut E,
        limits: TrialLimits,
        rng: &mut R,
        report: &mut TrialReport,
        mode: TrialMode,
    ) {
        self.trial(env, limits, rng, report, mode == TrialMode::Learn);
    }

    fn table(&self) -> Option<&QTable> {
        None
    }
}

fn main() {
    let mut config = named("lion").expect("lion is a named experiment");
    config.runs = 40;
    let config = config.check().expect("a valid config"); // the runner takes checked configs only
    let progress = AtomicU64::new(0);
    let ours = run_blocks_with(
        &config,
        0..config.runs,
        2,
        |_run| OvertQ {
            q: HashMap::new(),
            alpha: 0.1,
            gamma: 0.95,
            p: 0.9,
        },
        &progress,
    )
    .expect("a blocks task");
    let lion = run_blocks(&config, 0..config.runs, 2, &progress).expect("a blocks task");
    let w = final_window(config.trials);
    let failure = |recs: &[_]| window_estimate(recs, w.clone(), None, |r| (!r.solved) as u8 as f64);
    let (a, b) = (failure(&ours), failure(&lion));
    println!(
        "{} runs x {} trials of the lion experiment's piles; failure over trials {}-{}:",
        config.runs,
        config.trials,
        w.start,
        w.end - 1
    );
    println!(
        "  overt Q (this crate):  {:.1} % ± {:.1}",
        100.0 * a.mean,
        100.0 * a.ci95
    );
    println!(
        "  lion (deictic):        {:.1} % ± {:.1}",
        100.0 * b.mean,
        100.0 * b.ci95
    );
}
