//! Shared set-up of the deictic-learners benchmarks: the experiment parameters, the pile
//! generators with 0, 20 and 100 outlying blocks, and pre-generated piles from fixed seeds.
//!
//! `deictic-learners` cannot depend on `deictic-experiments`, so the parameters of the named
//! experiments are copied here; each says where it comes from.

#![allow(dead_code)] // each bench binary uses part of this module

use deictic_blocks::{PileGenerator, Scene};
use deictic_learners::{LionParams, PlainQParams, TrialLimits, VarianceParams};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// Outlying blocks added to the 4-block pile: 4, 24 and 104 blocks in all.
pub const OUTLIERS: [u16; 3] = [0, 20, 100];

/// The trial limits of every named blocks experiment (`base()` in
/// crates/experiments/src/config.rs: `n_quit: 30, max_actions: 300`).
pub const LIMITS: TrialLimits = TrialLimits {
    n_quit: 30,
    max_actions: 300,
};

/// [`LionParams::calibrated`], the learner of the `lion` and `lion-outliers` experiments.
pub fn calibrated_lion() -> LionParams {
    LionParams::calibrated()
}

/// The `plain-q` experiment of crates/experiments/src/config.rs (α = 0.5, γ = 0.9, p = 0.9).
pub fn plain_q() -> PlainQParams {
    PlainQParams {
        alpha: 0.5,
        gamma: 0.9,
        p: 0.9,
        ..PlainQParams::default()
    }
}

/// The `variance-subtraction` experiment of crates/experiments/src/config.rs: α, α', γ of the
/// calibrated lion, the rest default.
pub fn variance() -> VarianceParams {
    let lion = calibrated_lion();
    VarianceParams {
        alpha: lion.alpha,
        alpha_prime: lion.alpha_prime,
        gamma: lion.gamma,
        ..VarianceParams::default()
    }
}

/// The class-uniform 4-block generator of the `lion` experiment, with exactly `outliers` single
/// blocks added on the table (the `lion-outliers` generator with min = max).
pub fn generator(outliers: u16) -> PileGenerator {
    if outliers == 0 {
        PileGenerator::ClassUniform { n_blocks: 4 }
    } else {
        PileGenerator::Outliers {
            n_blocks: 4,
            min_outliers: outliers,
            max_outliers: outliers,
        }
    }
}

/// Total blocks of a pile with `outliers` outlying blocks.
pub fn n_blocks(outliers: u16) -> usize {
    4 + outliers as usize
}

/// `n` piles from [`generator`]`(outliers)`, drawn from a generator seeded with `seed`.
pub fn piles(outliers: u16, n: usize, seed: u64) -> Vec<Scene> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let generator = generator(outliers);
    (0..n).map(|_| generator.generate(&mut rng)).collect()
}
