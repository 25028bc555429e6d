//! Pile generators (docs/model.md section 5): the class-uniform default, the unbiased generator,
//! and outliers (Figure 15). Each draws a [`Scene`] with exactly one green block, from a seeded
//! generator.
//!
//! The paper says only "a randomly configured pile of 4 blocks, with the pile always containing
//! exactly one green block" (Section 5). The class-uniform default is inferred in docs/model.md.

use crate::scene::{BlockId, Color, Scene};
use rand::seq::SliceRandom;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// How problem instances are drawn. Every kind has exactly one green block, the others red or
/// blue with probability 1/2 each, and the hand empty.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PileGenerator {
    /// The default. The number of blocks above green is uniform over `0..n_blocks`; those blocks
    /// go on green; each remaining block in turn goes, uniformly at random, under the green stack,
    /// on the table as a new stack, or on top of another (non-green) stack; then the stacks are
    /// shuffled left to right.
    ClassUniform {
        /// Blocks in the pile (at least 1).
        n_blocks: u16,
    },
    /// Each block, in random order, goes on the table as a new stack or on top of one of the
    /// existing stacks, uniformly over those choices.
    Unbiased {
        /// Blocks in the pile (at least 1).
        n_blocks: u16,
    },
    /// A class-uniform pile of `n_blocks` plus a uniform number in `min_outliers..=max_outliers`
    /// of extra single blocks on the table; the stacks are then shuffled (Figure 15: 0–20).
    Outliers {
        /// Blocks in the core pile (at least 1).
        n_blocks: u16,
        /// Fewest outlying blocks.
        min_outliers: u16,
        /// Most outlying blocks.
        max_outliers: u16,
    },
}

impl Default for PileGenerator {
    fn default() -> Self {
        PileGenerator::ClassUniform { n_blocks: 4 }
    }
}

impl PileGenerator {
    /// Draws one pile. An `n_blocks` of 0 is taken as 1 (every pile has its green block).
    /// `deictic-experiments` checks its configurations so that neither panic below can happen.
    ///
    /// # Panics
    /// For [`PileGenerator::Outliers`]: if `min_outliers > max_outliers` (no count to draw), and
    /// if the pile drawn would have more than 65535 blocks in all (`n_blocks` plus the outliers
    /// drawn; a [`Scene`] numbers its blocks with `u16`). The same holds for
    /// [`PileGenerator::generate_in_place`] and [`PileGenerator::generate_into`].
    pub fn generate<R: Rng + ?Sized>(&self, rng: &mut R) -> Scene {
        let mut draw = PileDraw::default();
        self.generate_into(rng, &mut draw);
        draw.into_scene()
    }

    /// [`PileGenerator::generate`] into `scene`, whatever it held: the same draws from `rng` and
    /// the same pile, built in the scene's own stacks and caches (`World::reset_in_place` of a
    /// blocks task, so that a trial's start allocates little).
    pub fn generate_in_place<R: Rng + ?Sized>(&self, rng: &mut R, scene: &mut Scene) {
        let mut draw = PileDraw {
            colors: Vec::with_capacity(self.max_blocks()),
            stacks: scene.take_stacks(),
            ..PileDraw::default()
        };
        self.generate_into(rng, &mut draw);
        scene.refill(&draw.colors, draw.stacks, draw.n_stacks);
    }

    /// [`PileGenerator::generate`] into `draw`, a buffer kept between draws: the same draws from
    /// `rng` and the same pile, without building a [`Scene`] (the compiled world of
    /// `deictic-experiments` reads the pile's colors stack by stack) and, once `draw` has grown to
    /// the pile's size, without allocating.
    pub fn generate_into<R: Rng + ?Sized>(&self, rng: &mut R, draw: &mut PileDraw) {
        match *self {
            PileGenerator::ClassUniform { n_blocks } => class_uniform(n_blocks, 0, rng, draw),
            PileGenerator::Unbiased { n_blocks } => unbiased(n_blocks, rng, draw),
            PileGenerator::Outliers {
                n_blocks,
                min_outliers,
                max_outliers,
            } => {
                assert!(
                    min_outliers <= max_outliers,
                    "an outliers generator needs min_outliers <= max_outliers, got {min_outliers} > {max_outliers}"
                );
                let extra = rng.random_range(min_outliers..=max_outliers);
                let total = n_blocks.max(1) as usize + extra as usize;
                assert!(
                    total <= u16::MAX as usize,
                    "a pile has at most 65535 blocks, this one would have {total} ({} + {extra} outliers)",
                    n_blocks.max(1)
                );
                class_uniform(n_blocks, extra, rng, draw)
            }
        }
    }

    /// The largest number of blocks a drawn pile can have.
    pub fn max_blocks(&self) -> usize {
        match *self {
            PileGenerator::ClassUniform { n_blocks } | PileGenerator::Unbiased { n_blocks } => {
                n_blocks as usize
            }
            PileGenerator::Outliers {
                n_blocks,
                max_outliers,
                ..
            } => n_blocks as usize + max_outliers as usize,
        }
    }
}

fn random_other<R: Rng + ?Sized>(rng: &mut R) -> Color {
    if rng.random_bool(0.5) {
        Color::Red
    } else {
        Color::Blue
    }
}

/// A pile as a generator draws it: the blocks' colors by id and the stacks, left to right,
/// bottom to top, with the hand empty. Kept between draws ([`PileGenerator::generate_into`]), its
/// vectors keep their capacity.
#[derive(Clone, Debug, Default)]
pub struct PileDraw {
    /// Color per block id.
    colors: Vec<Color>,
    /// The stacks; only the first `n_stacks` are the pile's (the others are spare buffers).
    stacks: Vec<Vec<BlockId>>,
    /// Stacks of the pile.
    n_stacks: usize,
    /// The green stack while a class-uniform pile is drawn.
    green: Vec<BlockId>,
}

impl PileDraw {
    /// Color per block id.
    pub fn colors(&self) -> &[Color] {
        &self.colors
    }

    /// The stacks, left to right, each bottom to top.
    pub fn stacks(&self) -> &[Vec<BlockId>] {
        &self.stacks[..self.n_stacks]
    }

    /// The pile as a scene.
    pub fn scene(&self) -> Scene {
        Scene::new(self.colors.clone(), self.stacks().to_vec(), None)
            .expect("generated piles are valid")
    }

    /// The pile as a scene, without copying.
    fn into_scene(mut self) -> Scene {
        self.stacks.truncate(self.n_stacks);
        Scene::new(self.colors, self.stacks, None).expect("generated piles are valid")
    }

    /// Empties the pile (the buffers are kept).
    fn clear(&mut self) {
        self.colors.clear();
        self.n_stacks = 0;
    }

    /// A new block of `color` (its id the next one).
    fn new_block(&mut self, color: Color) -> BlockId {
        self.colors.push(color);
        BlockId(self.colors.len() as u16 - 1)
    }

    /// A new stack holding `b`, right of the others.
    fn push_stack(&mut self, b: BlockId) {
        match self.stacks.get_mut(self.n_stacks) {
            Some(spare) => {
                spare.clear();
                spare.push(b);
            }
            None => self.stacks.push(vec![b]),
        }
        self.n_stacks += 1;
    }
}

fn class_uniform<R: Rng + ?Sized>(n_blocks: u16, outliers: u16, rng: &mut R, d: &mut PileDraw) {
    let n = n_blocks.max(1);
    let above = rng.random_range(0..n);
    d.clear();
    let green = d.new_block(Color::Green);
    let mut green_stack = std::mem::take(&mut d.green);
    green_stack.clear();
    green_stack.push(green);
    for _ in 0..above {
        green_stack.push(d.new_block(random_other(rng)));
    }
    for _ in 0..(n - 1 - above) {
        let b = d.new_block(random_other(rng));
        // Choices: 0 = under the green stack, 1 = new stack, 2.. = on top of another stack.
        let choice = rng.random_range(0..2 + d.n_stacks);
        match choice {
            0 => green_stack.insert(0, b),
            1 => d.push_stack(b),
            k => d.stacks[k - 2].push(b),
        }
    }
    for _ in 0..outliers {
        let b = d.new_block(random_other(rng));
        d.push_stack(b);
    }
    // The green stack goes right of the others, then the stacks are shuffled.
    d.push_stack(green);
    std::mem::swap(&mut d.stacks[d.n_stacks - 1], &mut green_stack);
    d.green = green_stack;
    d.stacks[..d.n_stacks].shuffle(rng);
}

fn unbiased<R: Rng + ?Sized>(n_blocks: u16, rng: &mut R, d: &mut PileDraw) {
    let n = n_blocks.max(1) as usize;
    let green_at = rng.random_range(0..n);
    d.clear();
    for i in 0..n {
        let color = if i == green_at {
            Color::Green
        } else {
            random_other(rng)
        };
        d.new_block(color);
    }
    for i in 0..n {
        let b = BlockId(i as u16);
        let choice = rng.random_range(0..=d.n_stacks);
        if choice == d.n_stacks {
            d.push_stack(b);
        } else {
            d.stacks[choice].push(b);
        }
    }
}

/// Largest pile size [`every_pile`] enumerates (its count, n·4ⁿ⁻¹ sequences of colors and
/// cuts, is already 2.7·10⁹ at 16 blocks).
pub const MAX_ENUMERATED_BLOCKS: u16 = 16;

/// Every pile of `n_blocks` blocks a generator can draw (one green, the others red or blue,
/// hand empty), the way the exact analyses enumerate them: for each position of green in the
/// left-to-right, bottom-to-top color sequence, each coloring of the other blocks (bit k of a
/// counter blue for the k-th non-green block), each way of cutting the sequence into consecutive
/// stacks (bit i a cut before block i + 1). A pile can appear more than once (a cut sequence
/// reads the same under other cuts only if its colors repeat); callers deduplicate. `None` for
/// 0 blocks or more than [`MAX_ENUMERATED_BLOCKS`].
///
/// ```
/// let piles: Vec<_> = deictic_blocks::generate::every_pile(2).unwrap().collect();
/// // green first or second, the other red or blue, one stack or two
/// assert_eq!(piles.len(), 8);
/// assert!(piles.iter().all(|p| p.n_blocks() == 2 && !p.holds_green()));
/// ```
pub fn every_pile(n_blocks: u16) -> Option<impl Iterator<Item = Scene>> {
    if n_blocks == 0 || n_blocks > MAX_ENUMERATED_BLOCKS {
        return None;
    }
    let n = n_blocks as usize;
    let half = 1u64 << (n - 1);
    Some((0..n).flat_map(move |green_at| {
        (0..half).flat_map(move |others| {
            let mut k = 0;
            let colors: Vec<Color> = (0..n)
                .map(|i| {
                    if i == green_at {
                        Color::Green
                    } else {
                        k += 1;
                        if others >> (k - 1) & 1 == 1 {
                            Color::Blue
                        } else {
                            Color::Red
                        }
                    }
                })
                .collect();
            (0..half).map(move |cuts| {
                let mut stacks = vec![vec![colors[0]]];
                for (i, &c) in colors.iter().enumerate().skip(1) {
                    if cuts >> (i - 1) & 1 == 1 {
                        stacks.push(vec![c]);
                    } else {
                        stacks.last_mut().expect("one stack at least").push(c);
                    }
                }
                Scene::from_color_stacks(&stacks).expect("a valid pile")
            })
        })
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::DifficultyClass;
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    /// The generators as they were written before [`PileDraw`] (a new scene per draw): the
    /// reference the buffered draws must match, pile for pile and draw for draw.
    fn class_uniform_reference<R: Rng + ?Sized>(
        n_blocks: u16,
        outliers: u16,
        rng: &mut R,
    ) -> Scene {
        let n = n_blocks.max(1);
        let above = rng.random_range(0..n);
        let mut colors = vec![Color::Green];
        let new_block = |colors: &mut Vec<Color>, rng: &mut R| {
            colors.push(random_other(rng));
            BlockId(colors.len() as u16 - 1)
        };
        let mut green_stack = vec![BlockId(0)];
        for _ in 0..above {
            green_stack.push(new_block(&mut colors, rng));
        }
        let mut others: Vec<Vec<BlockId>> = Vec::new();
        for _ in 0..(n - 1 - above) {
            let b = new_block(&mut colors, rng);
            let choice = rng.random_range(0..2 + others.len());
            match choice {
                0 => green_stack.insert(0, b),
                1 => others.push(vec![b]),
                k => others[k - 2].push(b),
            }
        }
        for _ in 0..outliers {
            let b = new_block(&mut colors, rng);
            others.push(vec![b]);
        }
        let mut stacks = others;
        stacks.push(green_stack);
        stacks.shuffle(rng);
        Scene::new(colors, stacks, None).unwrap()
    }

    fn unbiased_reference<R: Rng + ?Sized>(n_blocks: u16, rng: &mut R) -> Scene {
        let n = n_blocks.max(1) as usize;
        let green_at = rng.random_range(0..n);
        let colors: Vec<Color> = (0..n)
            .map(|i| {
                if i == green_at {
                    Color::Green
                } else {
                    random_other(rng)
                }
            })
            .collect();
        let mut stacks: Vec<Vec<BlockId>> = Vec::new();
        for i in 0..n {
            let b = BlockId(i as u16);
            let choice = rng.random_range(0..=stacks.len());
            if choice == stacks.len() {
                stacks.push(vec![b]);
            } else {
                stacks[choice].push(b);
            }
        }
        Scene::new(colors, stacks, None).unwrap()
    }

    #[test]
    fn a_buffered_draw_is_the_reference_draw() {
        let generators = [
            PileGenerator::ClassUniform { n_blocks: 1 },
            PileGenerator::ClassUniform { n_blocks: 4 },
            PileGenerator::ClassUniform { n_blocks: 7 },
            PileGenerator::Unbiased { n_blocks: 4 },
            PileGenerator::Unbiased { n_blocks: 6 },
            PileGenerator::Outliers {
                n_blocks: 4,
                min_outliers: 0,
                max_outliers: 20,
            },
        ];
        for (i, g) in generators.into_iter().enumerate() {
            let mut rng = Pcg64Mcg::seed_from_u64(i as u64);
            let mut reference = rng.clone();
            let mut draw = PileDraw::default();
            for _ in 0..2000 {
                let expected = class_or_unbiased(g, &mut reference);
                g.generate_into(&mut rng, &mut draw);
                assert_eq!(draw.scene(), expected, "{g:?}");
                assert_eq!(draw.colors(), expected.colors());
                assert_eq!(rng, reference, "{g:?}: the same draws");
                assert_eq!(g.generate(&mut rng), class_or_unbiased(g, &mut reference));
            }
        }
    }

    /// One reference draw of `g`.
    fn class_or_unbiased(g: PileGenerator, rng: &mut Pcg64Mcg) -> Scene {
        match g {
            PileGenerator::ClassUniform { n_blocks } => class_uniform_reference(n_blocks, 0, rng),
            PileGenerator::Unbiased { n_blocks } => unbiased_reference(n_blocks, rng),
            PileGenerator::Outliers {
                n_blocks,
                min_outliers,
                max_outliers,
            } => {
                let extra = rng.random_range(min_outliers..=max_outliers);
                class_uniform_reference(n_blocks, extra, rng)
            }
        }
    }

    #[test]
    fn class_uniform_draws_each_class_about_equally() {
        let mut rng = Pcg64Mcg::seed_from_u64(7);
        let gen = PileGenerator::default();
        let mut counts = [0usize; 4];
        for _ in 0..8000 {
            let s = gen.generate(&mut rng);
            assert_eq!(s.n_blocks(), 4);
            assert_eq!(s.colors().iter().filter(|&&c| c == Color::Green).count(), 1);
            counts[s.difficulty_class().unwrap().index()] += 1;
        }
        for c in counts {
            // Each class has probability 1/4: 2000 expected, sd ≈ 39.
            assert!((1800..2200).contains(&c), "{counts:?}");
        }
    }

    #[test]
    fn unbiased_favours_easy_piles() {
        let mut rng = Pcg64Mcg::seed_from_u64(8);
        let gen = PileGenerator::Unbiased { n_blocks: 4 };
        let mut counts = [0usize; 4];
        for _ in 0..4000 {
            let s = gen.generate(&mut rng);
            assert_eq!(s.n_blocks(), 4);
            counts[s.difficulty_class().unwrap().index()] += 1;
        }
        assert!(counts[0] > counts[3] * 3, "{counts:?}");
    }

    #[test]
    fn outliers_add_single_blocks_within_range() {
        let mut rng = Pcg64Mcg::seed_from_u64(9);
        let gen = PileGenerator::Outliers {
            n_blocks: 4,
            min_outliers: 0,
            max_outliers: 20,
        };
        let mut seen_max = 0;
        for _ in 0..500 {
            let s = gen.generate(&mut rng);
            assert!((4..=24).contains(&s.n_blocks()));
            assert_ne!(s.difficulty_class(), None);
            seen_max = seen_max.max(s.n_blocks());
            assert!(s.difficulty_class().unwrap() <= DifficultyClass::MostDifficult);
        }
        assert_eq!(seen_max, 24);
    }

    #[test]
    #[should_panic(expected = "min_outliers <= max_outliers, got 5 > 1")]
    fn outliers_with_an_empty_range_panic() {
        let gen = PileGenerator::Outliers {
            n_blocks: 4,
            min_outliers: 5,
            max_outliers: 1,
        };
        gen.generate(&mut Pcg64Mcg::seed_from_u64(1));
    }

    #[test]
    #[should_panic(expected = "at most 65535 blocks, this one would have 65536")]
    fn a_pile_of_more_than_65535_blocks_panics() {
        let gen = PileGenerator::Outliers {
            n_blocks: 1,
            min_outliers: u16::MAX,
            max_outliers: u16::MAX,
        };
        gen.generate_into(&mut Pcg64Mcg::seed_from_u64(1), &mut PileDraw::default());
    }

    #[test]
    fn a_pile_of_65535_blocks_is_drawn() {
        let gen = PileGenerator::Outliers {
            n_blocks: 2,
            min_outliers: u16::MAX - 2,
            max_outliers: u16::MAX - 2,
        };
        assert_eq!(
            gen.generate(&mut Pcg64Mcg::seed_from_u64(1)).n_blocks(),
            65535
        );
    }
}
