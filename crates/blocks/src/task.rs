//! The paper's blocks task as a [`World`]: "rewards the agent whenever it picks up a green block"
//! (Section 5). Reward 5000 on entering a state where the hand holds green (or another [`Goal`]);
//! new piles come from a [`PileGenerator`]. Optionally quasi-deterministic (Section 6.1): a [`FailureModel`] makes grasps
//! and places slip and placed-on stacks tip over, drawing from the step's generator.

use crate::generate::PileGenerator;
use crate::goal::Goal;
use crate::scene::{Object, Scene};
use deictic_mdp::World;
use rand::Rng;

/// A physical action `a ∈ A_E` of the blocks world.
///
/// Moving the action marker is an overt internal action (paper Section 2.3) but does not move any
/// block: the motor function maps it to [`PhysicalAction::NoOp`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PhysicalAction {
    /// Pick up the object (works on a clear block with an empty hand).
    Grasp(Object),
    /// Put the held block on the object (works on a clear object while holding).
    Place(Object),
    /// Leave the blocks as they are.
    NoOp,
}

/// The failures of a quasi-deterministic blocks world (paper Section 6.1, "Quasi-Deterministic
/// Transitions": "occasionally, due to unperceivable circumstances, a random perturbation occurs
/// ... (e.g., the stack of blocks tips over)"); docs/model.md, "Quasi-deterministic worlds".
///
/// Both probabilities 0 (the default) is the paper's deterministic task, and then no random number
/// is drawn at all, so the generator's stream is the deterministic task's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FailureModel {
    /// ε: the probability that a grasp or a place slips. Every grasp and every place draws one
    /// number when ε > 0 (whether or not the action could have worked); on a slip the action does
    /// nothing, the world is left as it was, and the step still counts.
    pub slip: f64,
    /// ε': the probability that the stack a block was just placed on tips over
    /// ([`Scene::tip_over`]). Drawn once after each place onto a block that worked and did not
    /// slip, when ε' > 0; a place on the table never tips.
    pub tip: f64,
}

impl FailureModel {
    /// Whether both probabilities are 0: the deterministic task.
    pub fn is_off(&self) -> bool {
        self.slip == 0.0 && self.tip == 0.0
    }
}

/// A blocks task: a pile generator, the goal (the paper's green-block goal by default), the goal
/// reward and the failure model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlocksTask {
    /// How new piles are drawn.
    pub generator: PileGenerator,
    /// What is rewarded (the paper's: holding green).
    pub goal: Goal,
    /// Reward on entering a goal state (the paper's 5000). It must be finite: the learners'
    /// values are sums of rewards, and a NaN or infinite one spreads through every row it reaches
    /// (`deictic-experiments` checks its configs; a `BlocksTask` built by hand is not checked).
    pub goal_reward: f64,
    /// Slips and tips (Section 6.1); off by default.
    pub failures: FailureModel,
}

impl Default for BlocksTask {
    fn default() -> Self {
        Self {
            generator: PileGenerator::default(),
            goal: Goal::default(),
            goal_reward: 5000.0,
            failures: FailureModel::default(),
        }
    }
}

impl BlocksTask {
    /// Draws a start pile: piles from the generator until the goal admits one
    /// ([`Goal::admits`]: not met yet, with the blue or red block the goal needs). The paper's
    /// goal admits every pile, so for it this is one draw, [`PileGenerator::generate`]. The
    /// caller makes sure that some pile the generator draws is admitted (a green-on-blue task
    /// needs 2 blocks at least), or this does not return.
    ///
    /// # Panics
    /// Where [`PileGenerator::generate`] does.
    pub fn draw_start<R: Rng + ?Sized>(&self, rng: &mut R) -> Scene {
        loop {
            let pile = self.generator.generate(rng);
            if self.goal.admits(&pile) {
                return pile;
            }
        }
    }

    /// The same task without failures: the deterministic task that optimal steps, the planners,
    /// the consistency labels and the teacher's distances are computed on.
    pub fn deterministic(&self) -> Self {
        Self {
            failures: FailureModel::default(),
            ..*self
        }
    }

    /// `W(s, a)` with the failure model, in place: the deterministic [`apply`] unless a slip
    /// (probability `failures.slip`, grasp and place only) leaves the scene unchanged; after a
    /// place onto a block that worked, the stack tips over with probability `failures.tip`.
    /// Draws from `rng` only for a nonzero probability, in that order (slip, then tip).
    #[inline]
    pub fn transition<R: Rng + ?Sized>(
        &self,
        scene: &mut Scene,
        action: PhysicalAction,
        rng: &mut R,
    ) {
        let FailureModel { slip, tip } = self.failures;
        let manipulates = matches!(action, PhysicalAction::Grasp(_) | PhysicalAction::Place(_));
        if manipulates && slip > 0.0 && rng.random::<f64>() < slip {
            return; // slipped: nothing happens
        }
        let worked = apply(scene, action);
        if let PhysicalAction::Place(Object::Block(target)) = action {
            if worked && tip > 0.0 && rng.random::<f64>() < tip {
                let (stack, _) = scene
                    .position(target)
                    .expect("a block just placed on is in a stack");
                scene.tip_over(stack);
            }
        }
    }
}

/// Applies a physical action in place; returns whether it changed anything it tried to.
/// A failed action leaves the scene unchanged.
#[inline]
pub fn apply(scene: &mut Scene, action: PhysicalAction) -> bool {
    match action {
        PhysicalAction::Grasp(o) => scene.grasp(o),
        PhysicalAction::Place(o) => scene.place(o),
        PhysicalAction::NoOp => true,
    }
}

impl World for BlocksTask {
    type State = Scene;
    type Action = PhysicalAction;

    fn reset<R: Rng + ?Sized>(&self, rng: &mut R) -> Scene {
        self.draw_start(rng)
    }

    /// [`BlocksTask::draw_start`] into the last trial's scene, reusing its stacks
    /// ([`PileGenerator::generate_in_place`]).
    fn reset_in_place<R: Rng + ?Sized>(&self, state: &mut Scene, rng: &mut R) {
        loop {
            self.generator.generate_in_place(rng, state);
            if self.goal.admits(state) {
                return;
            }
        }
    }

    fn step<R: Rng + ?Sized>(&self, state: &Scene, action: PhysicalAction, rng: &mut R) -> Scene {
        let mut next = state.clone();
        self.transition(&mut next, action, rng);
        next
    }

    fn step_in_place<R: Rng + ?Sized>(
        &self,
        state: &mut Scene,
        action: PhysicalAction,
        rng: &mut R,
    ) {
        self.transition(state, action, rng);
    }

    #[inline]
    fn reward(&self, state: &Scene) -> f64 {
        if self.goal.is_met(state) {
            self.goal_reward
        } else {
            0.0
        }
    }

    #[inline]
    fn is_goal(&self, state: &Scene) -> bool {
        self.goal.is_met(state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::BlockId;
    use rand::{RngCore, SeedableRng};
    use rand_pcg::Pcg64Mcg;

    /// A trial's start drawn into the last trial's scene is the pile `reset` draws, with the same
    /// draws (the generator's state after each is the same): for every generator, with piles
    /// that grow and shrink from one trial to the next (outliers), with a goal that refuses some
    /// piles (green on blue draws again), and from a scene that shares its colors with a clone.
    #[test]
    fn a_start_drawn_in_place_is_the_start_reset_draws() {
        let generators = [
            PileGenerator::ClassUniform { n_blocks: 4 },
            PileGenerator::ClassUniform { n_blocks: 1 },
            PileGenerator::Unbiased { n_blocks: 6 },
            PileGenerator::Outliers {
                n_blocks: 4,
                min_outliers: 0,
                max_outliers: 20,
            },
        ];
        for generator in generators {
            for goal in Goal::ALL {
                let t = BlocksTask {
                    generator,
                    goal,
                    ..BlocksTask::default()
                };
                if goal != Goal::HoldGreen && generator.max_blocks() < 2 {
                    continue; // no pile of one block is admitted: reset would not return
                }
                let (mut fresh, mut reused) =
                    (Pcg64Mcg::seed_from_u64(11), Pcg64Mcg::seed_from_u64(11));
                let mut scene: Scene = "r g b".parse().unwrap();
                let mut kept = Vec::new();
                for trial in 0..300 {
                    let want = t.reset(&mut fresh);
                    t.reset_in_place(&mut scene, &mut reused);
                    assert_eq!(scene, want, "{generator:?} {goal:?} trial {trial}");
                    assert_eq!(scene.to_string(), want.to_string());
                    assert_eq!(scene.green_block(), want.green_block());
                    for b in 0..want.n_blocks() {
                        let b = BlockId(b as u16);
                        assert_eq!(scene.position(b), want.position(b));
                    }
                    assert_eq!(fresh.next_u64(), reused.next_u64(), "the same draws");
                    if trial % 7 == 0 {
                        // A clone shares its colors with `scene`: refilling `scene` must leave it.
                        kept.push((scene.clone(), want.to_string()));
                    }
                }
                for (clone, pile) in &kept {
                    assert_eq!(
                        &clone.to_string(),
                        pile,
                        "a clone is not changed by a refill"
                    );
                }
            }
        }
    }

    fn task(slip: f64, tip: f64) -> BlocksTask {
        BlocksTask {
            failures: FailureModel { slip, tip },
            ..BlocksTask::default()
        }
    }

    fn scene(s: &str) -> Scene {
        s.parse().unwrap()
    }

    #[test]
    fn a_certain_slip_leaves_the_world_unchanged_for_grasp_and_place_only() {
        let t = task(1.0, 0.0);
        let mut rng = Pcg64Mcg::seed_from_u64(3);
        let s = scene("gr b");
        // Grasping the clear red block (block 1) would work; it slips.
        assert_eq!(
            t.step(
                &s,
                PhysicalAction::Grasp(Object::Block(BlockId(1))),
                &mut rng
            ),
            s
        );
        let held = scene("g b hand:r");
        assert_eq!(
            t.step(&held, PhysicalAction::Place(Object::Table), &mut rng),
            held
        );
        // A marker move is no manipulation: it never slips and draws nothing.
        let mut a = rng.clone();
        assert_eq!(t.step(&s, PhysicalAction::NoOp, &mut a), s);
        assert_eq!(a.next_u64(), rng.next_u64());
    }

    #[test]
    fn failures_off_draw_nothing_and_apply_the_deterministic_rule() {
        let t = BlocksTask::default();
        assert!(t.failures.is_off());
        let mut a = Pcg64Mcg::seed_from_u64(9);
        let b = a.clone();
        let next = t.step(
            &scene("gr b"),
            PhysicalAction::Grasp(Object::Block(BlockId(1))),
            &mut a,
        );
        assert_eq!(next.to_string(), "g b hand:r");
        let next = t.step(
            &next,
            PhysicalAction::Place(Object::Block(BlockId(2))),
            &mut a,
        );
        assert_eq!(next.to_string(), "g br");
        assert_eq!(a, b, "no number drawn");
    }

    #[test]
    fn a_certain_tip_spreads_the_stack_placed_on_to_its_right() {
        let t = task(0.0, 1.0);
        let mut rng = Pcg64Mcg::seed_from_u64(4);
        // Red (block 3) held; placing it on blue (block 1, top of "gb") makes "gbr", which tips:
        // g stays, b and r land to its right, before the red block that was stack 1.
        let s = scene("gb r hand:r");
        let next = t.step(
            &s,
            PhysicalAction::Place(Object::Block(BlockId(1))),
            &mut rng,
        );
        assert_eq!(next.to_string(), "g b r r");
        assert_eq!(next.position(BlockId(3)), Some((2, 0)));
        // A place on the table never tips; a failed place (on a covered block) changes nothing.
        let on_table = t.step(&s, PhysicalAction::Place(Object::Table), &mut rng);
        assert_eq!(on_table.to_string(), "gb r r");
        let covered = t.step(
            &s,
            PhysicalAction::Place(Object::Block(BlockId(0))),
            &mut rng,
        );
        assert_eq!(covered, s);
    }

    #[test]
    fn slips_and_tips_happen_at_their_rates() {
        let (slip, tip) = (0.2, 0.3);
        let t = task(slip, tip);
        let mut rng = Pcg64Mcg::seed_from_u64(11);
        let s = scene("gb r hand:r");
        let (n, mut slipped, mut tipped) = (20_000, 0, 0);
        for _ in 0..n {
            let next = t.step(
                &s,
                PhysicalAction::Place(Object::Block(BlockId(1))),
                &mut rng,
            );
            match next.to_string().as_str() {
                "gb r hand:r" => slipped += 1,
                "g b r r" => tipped += 1,
                other => assert_eq!(other, "gbr r"),
            }
        }
        // Binomial standard errors at n = 20 000 are below 0.004; allow about four of them.
        let rate = |k: i32| k as f64 / n as f64;
        assert!((rate(slipped) - slip).abs() < 0.015, "{slipped}");
        assert!(
            (rate(tipped) - (1.0 - slip) * tip).abs() < 0.015,
            "{tipped}"
        );
    }
}
