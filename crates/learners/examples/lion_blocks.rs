//! The lion algorithm (paper Section 4, Figure 7) on the paper's 4-block green-block task
//! (Section 5) with the Figure 3 sensory-motor system, through the library crates alone: prints
//! a learning curve (mean overt steps and failure rate per block of 100 trials).
//!
//! Run with `cargo run --release -p deictic-learners --example lion_blocks`.

use deictic_blocks::BlocksTask;
use deictic_learners::{Learner, Lion, LionParams, TrialLimits, TrialMode, TrialReport};
use deictic_perception::{Embodied, Environment, Figure3};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

const RUNS: usize = 20;
const TRIALS: usize = 1000;
const BLOCK: usize = 100;

fn main() {
    // Section 5: piles of 4 blocks, reward 5000 on picking up a green block; Figure 3 perception.
    let task = BlocksTask::default();
    let mut rng = Pcg64Mcg::seed_from_u64(1991);
    // The toolkit's calibrated lion (`LionParams::calibrated`, docs/reproduction.md): α = 0.1,
    // α' = 0.05, γ = 0.95, non-lions moved by their own error, the lion's view restored before the
    // overt action. Everything else (p = p' = 0.9, n = 4, full suppression) is Figure 7's.
    let params = LionParams::calibrated();
    // Section 5: a pile is abandoned after n_quit = 30 overt actions; max_actions is the
    // toolkit's cap on all internal actions, which never binds for the lion at these values.
    let limits = TrialLimits {
        n_quit: 30,
        max_actions: 300,
    };
    let (mut steps, mut failures) = (vec![0u64; TRIALS], vec![0u64; TRIALS]);
    let mut report = TrialReport::default();
    for _ in 0..RUNS {
        let first = task.generator.generate(&mut rng);
        let mut env = Embodied::new(task, Figure3::default(), first);
        let mut lion = Lion::new(params, env.n_overt(), env.n_perceptual()).expect("valid params");
        for trial in 0..TRIALS {
            env.reset(&mut rng); // a new pile, markers back to their start bindings
            lion.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
            steps[trial] += u64::from(report.steps);
            failures[trial] += u64::from(!report.solved);
        }
    }
    println!("lion on the 4-block task: {RUNS} runs x {TRIALS} trials, n_quit = 30");
    println!("trials      mean steps  failure");
    for b in 0..TRIALS / BLOCK {
        let range = b * BLOCK..(b + 1) * BLOCK;
        let n = (RUNS * BLOCK) as f64;
        let mean = steps[range.clone()].iter().sum::<u64>() as f64 / n;
        let fail = failures[range].iter().sum::<u64>() as f64 / n;
        println!(
            "{:>4}-{:<4}  {mean:>10.2}  {fail:>7.3}",
            b * BLOCK + 1,
            (b + 1) * BLOCK
        );
    }
}
