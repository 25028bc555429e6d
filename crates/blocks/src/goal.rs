//! The goals a blocks task can reward (docs/model.md, "Other blocks tasks"): the paper's "picks up
//! a green block" (Section 5) and two tasks beyond the paper, "put the green block on a blue
//! block" and "clear the green and the red blocks"; which start piles each accepts, and their
//! difficulty classes (the fewest blocks that must be moved before the last move).

use crate::scene::{BlockId, Color, DifficultyClass, Object, Scene};
use deictic_mdp::hash::FastMap;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::sync::{OnceLock, RwLock};

/// What a blocks task rewards: the goal states, entered for `goal_reward`, which end a trial.
///
/// ```
/// use deictic_blocks::{Goal, Scene};
///
/// let pile: Scene = "gr b".parse().unwrap();
/// assert!(!Goal::HoldGreen.is_met(&pile));
/// assert!(Goal::GreenOnBlue.is_met(&"bg r".parse().unwrap()));
/// // red on green: both must be cleared, so one block (the red) has to move
/// assert_eq!(Goal::ClearGreenAndRed.fewest_grasps(&pile), Some(1));
/// ```
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Goal {
    /// The paper's task (Section 5): the hand holds the green block.
    #[default]
    HoldGreen,
    /// The green block sits directly on a blue block (the hand is then empty). Start piles
    /// without a blue block cannot reach it and are redrawn.
    GreenOnBlue,
    /// The hand is empty and neither the green block nor any red block has a block on it. Start
    /// piles without a red block are redrawn (the task would be "clear the green block").
    ClearGreenAndRed,
}

impl Goal {
    /// Every goal, the paper's first.
    pub const ALL: [Goal; 3] = [Goal::HoldGreen, Goal::GreenOnBlue, Goal::ClearGreenAndRed];

    /// The name used in configs: `hold-green`, `green-on-blue`, `clear-green-and-red`.
    pub fn name(self) -> &'static str {
        match self {
            Goal::HoldGreen => "hold-green",
            Goal::GreenOnBlue => "green-on-blue",
            Goal::ClearGreenAndRed => "clear-green-and-red",
        }
    }

    /// What the goal asks, in words (for reports).
    pub fn description(self) -> &'static str {
        match self {
            Goal::HoldGreen => "the hand must hold the green block",
            Goal::GreenOnBlue => "the green block must end up directly on a blue block",
            Goal::ClearGreenAndRed => {
                "the hand must be empty and neither the green block nor any red block covered"
            }
        }
    }

    /// Whether `scene` is a goal state.
    #[inline]
    pub fn is_met(self, scene: &Scene) -> bool {
        match self {
            Goal::HoldGreen => scene.holds_green(),
            Goal::GreenOnBlue => green_on_blue(scene),
            Goal::ClearGreenAndRed => scene.held().is_none() && green_and_reds_clear(scene),
        }
    }

    /// Whether a trial may start in `scene`: the goal is not met yet ([`Goal::is_met`]) and the
    /// scene has a blue block for [`Goal::GreenOnBlue`], a red one for [`Goal::ClearGreenAndRed`]
    /// (nothing more for [`Goal::HoldGreen`]). The green block is not looked at: in a scene with
    /// exactly one green block, as every generated pile has, an admitted start can reach the goal,
    /// but a scene without one can be admitted though the goal is out of reach
    /// ([`Goal::fewest_grasps`] is `None`). Every pile a generator draws is a start of
    /// [`Goal::HoldGreen`].
    ///
    /// ```
    /// use deictic_blocks::{Goal, Scene};
    ///
    /// let no_green: Scene = "rb".parse().unwrap();
    /// assert!(Goal::HoldGreen.admits(&no_green));
    /// assert_eq!(Goal::HoldGreen.fewest_grasps(&no_green), None);
    /// ```
    pub fn admits(self, scene: &Scene) -> bool {
        if self.is_met(scene) {
            return false;
        }
        match self {
            Goal::HoldGreen => true,
            Goal::GreenOnBlue => scene.has_color(Color::Blue),
            Goal::ClearGreenAndRed => scene.has_color(Color::Red),
        }
    }

    /// The fewest grasps of any sequence of grasps and places that reaches the goal from `scene`
    /// (0 in a goal state), or `None` if no sequence does (and, for [`Goal::HoldGreen`] outside a
    /// goal state, whenever the scene has not exactly one green block). Every block that has to
    /// move needs one grasp, so this counts the moves of the physical task, whatever the
    /// markers. For [`Goal::HoldGreen`] it is the blocks above green plus one (a held block is
    /// put down, which costs no grasp); the other goals are searched (0-1 breadth-first search
    /// over canonical scenes, grasps costing 1 and places 0), which is
    /// meant for the small piles those tasks are run on (it is exponential in the blocks).
    pub fn fewest_grasps(self, scene: &Scene) -> Option<usize> {
        if self.is_met(scene) {
            return Some(0);
        }
        if self == Goal::HoldGreen {
            let green = scene.green_block()?;
            return Some(scene.blocks_above(green) + 1);
        }
        fewest_grasps_by_search(self, scene)
    }

    /// The difficulty class of `scene` for this goal, or `None` in a goal state or where the goal
    /// is out of reach. For [`Goal::HoldGreen`] it is the paper's ([`Scene::difficulty_class`]:
    /// the blocks above green, which is [`Goal::fewest_grasps`] − 1 with an empty hand). For the
    /// other goals it is [`Goal::fewest_grasps`] − 1, the blocks that must be moved before the last
    /// move, as the blocks above green are for the paper's task: easy (none), intermediate (1),
    /// difficult (2), most difficult (3 or more). The searched goals' classes are memoized
    /// process-wide by pile (a pure function of the pile, so sharing changes no result).
    pub fn class(self, scene: &Scene) -> Option<DifficultyClass> {
        if self == Goal::HoldGreen {
            return scene.difficulty_class();
        }
        if self.is_met(scene) {
            return None;
        }
        let key = (self, scene.pile_key());
        let memo = CLASS_MEMO.get_or_init(|| RwLock::new(FastMap::default()));
        if let Some(&c) = memo.read().expect("the memo is never poisoned").get(&key) {
            return c;
        }
        let class = self
            .fewest_grasps(scene)
            .map(|g| DifficultyClass::from_blocks_above(g.saturating_sub(1)));
        let mut m = memo.write().expect("the memo is never poisoned");
        if m.len() < CLASS_MEMO_CAPACITY {
            m.insert(key, class);
        }
        class
    }
}

/// Most piles kept in the class memo of the searched goals.
const CLASS_MEMO_CAPACITY: usize = 1 << 20;

type ClassMemo = RwLock<FastMap<(Goal, Vec<u8>), Option<DifficultyClass>>>;

/// Difficulty classes of the searched goals, by (goal, pile notation).
static CLASS_MEMO: OnceLock<ClassMemo> = OnceLock::new();

fn green_on_blue(scene: &Scene) -> bool {
    let Some((stack, height)) = scene.green_block().and_then(|g| scene.position(g)) else {
        return false;
    };
    height > 0 && scene.color(scene.stacks()[stack][height - 1]) == Color::Blue
}

fn green_and_reds_clear(scene: &Scene) -> bool {
    scene.stacks().iter().all(|stack| {
        stack[..stack.len() - 1]
            .iter()
            .all(|&b| !matches!(scene.color(b), Color::Green | Color::Red))
    })
}

fn fewest_grasps_by_search(goal: Goal, start: &Scene) -> Option<usize> {
    let root = start.canonical().0;
    let mut cost: FastMap<Scene, usize> = FastMap::default();
    cost.insert(root.clone(), 0);
    let mut deque = VecDeque::from([(root, 0usize)]);
    while let Some((scene, c)) = deque.pop_front() {
        if cost.get(&scene).is_some_and(|&best| best < c) {
            continue; // a stale entry: reached more cheaply since it was queued
        }
        if goal.is_met(&scene) {
            return Some(c);
        }
        let mut moves = Vec::new();
        if scene.held().is_some() {
            moves.push((Object::Table, false, 0));
            moves.extend(
                (0..scene.n_blocks()).map(|b| (Object::Block(BlockId(b as u16)), false, 0)),
            );
        } else {
            moves
                .extend((0..scene.n_blocks()).map(|b| (Object::Block(BlockId(b as u16)), true, 1)));
        }
        for (object, grasp, step) in moves {
            let mut next = scene.clone();
            let worked = if grasp {
                next.grasp(object)
            } else {
                next.place(object)
            };
            if !worked {
                continue;
            }
            let next = next.canonical().0;
            let c_next = c + step;
            if cost.get(&next).is_some_and(|&best| best <= c_next) {
                continue;
            }
            cost.insert(next.clone(), c_next);
            if step == 0 {
                deque.push_front((next, c_next));
            } else {
                deque.push_back((next, c_next));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::every_pile;

    fn scene(s: &str) -> Scene {
        s.parse().unwrap()
    }

    #[test]
    fn goal_states_by_hand() {
        assert!(Goal::HoldGreen.is_met(&scene("r b hand:g")));
        assert!(!Goal::HoldGreen.is_met(&scene("rg b")));
        assert!(Goal::GreenOnBlue.is_met(&scene("rbg")));
        assert!(
            Goal::GreenOnBlue.is_met(&scene("rbgr")),
            "covered green still sits on blue"
        );
        assert!(!Goal::GreenOnBlue.is_met(&scene("rg b")), "on red");
        assert!(!Goal::GreenOnBlue.is_met(&scene("g b")), "on the table");
        assert!(!Goal::GreenOnBlue.is_met(&scene("b r hand:g")), "held");
        assert!(Goal::ClearGreenAndRed.is_met(&scene("g r bb")));
        assert!(Goal::ClearGreenAndRed.is_met(&scene("bg br")));
        assert!(
            !Goal::ClearGreenAndRed.is_met(&scene("gb r")),
            "blue on green"
        );
        assert!(
            !Goal::ClearGreenAndRed.is_met(&scene("g rb")),
            "blue on red"
        );
        assert!(
            !Goal::ClearGreenAndRed.is_met(&scene("g r hand:b")),
            "hand not empty"
        );
    }

    #[test]
    fn starts_are_unmet_and_reachable() {
        assert!(Goal::HoldGreen.admits(&scene("gr")));
        assert!(!Goal::GreenOnBlue.admits(&scene("bg r")), "already met");
        assert!(!Goal::GreenOnBlue.admits(&scene("gr r")), "no blue block");
        assert!(Goal::GreenOnBlue.admits(&scene("gb")));
        assert!(
            !Goal::ClearGreenAndRed.admits(&scene("gb b")),
            "no red block"
        );
        assert!(!Goal::ClearGreenAndRed.admits(&scene("g r")), "already met");
        assert!(Goal::ClearGreenAndRed.admits(&scene("gr")));
    }

    #[test]
    fn fewest_grasps_by_hand() {
        // Green on blue: move the red off green (1), then green onto the blue (1).
        assert_eq!(Goal::GreenOnBlue.fewest_grasps(&scene("gr b")), Some(2));
        // Green under the blue: move the blue to the table (1), green onto it (1).
        assert_eq!(Goal::GreenOnBlue.fewest_grasps(&scene("gb")), Some(2));
        // A red on the blue and one on green: both off (2), then green (1).
        assert_eq!(Goal::GreenOnBlue.fewest_grasps(&scene("g br r")), Some(2));
        assert_eq!(Goal::GreenOnBlue.fewest_grasps(&scene("gr br")), Some(3));
        // Blue under green with a red between: green off (1), red off (1), green back (1).
        assert_eq!(Goal::GreenOnBlue.fewest_grasps(&scene("brg")), Some(3));
        assert_eq!(Goal::GreenOnBlue.fewest_grasps(&scene("gr r")), None);
        // Clear green and red: each covering block moves once; a red on green is itself moved.
        assert_eq!(
            Goal::ClearGreenAndRed.fewest_grasps(&scene("gb rb")),
            Some(2)
        );
        assert_eq!(Goal::ClearGreenAndRed.fewest_grasps(&scene("grb")), Some(2));
        // Holding a blue over a cleared pile: put it down, no grasp needed.
        assert_eq!(
            Goal::ClearGreenAndRed.fewest_grasps(&scene("g r hand:b")),
            Some(0)
        );
        assert_eq!(
            Goal::ClearGreenAndRed.class(&scene("g r hand:b")),
            Some(DifficultyClass::Easy)
        );
    }

    #[test]
    fn the_paper_goal_counts_the_blocks_above_green_plus_one_as_the_search_does() {
        for n in 1..=5u16 {
            for pile in every_pile(n).unwrap() {
                let formula = Goal::HoldGreen.fewest_grasps(&pile);
                assert_eq!(
                    formula,
                    fewest_grasps_by_search(Goal::HoldGreen, &pile),
                    "{pile}"
                );
                assert_eq!(
                    Goal::HoldGreen.class(&pile),
                    formula.map(|g| DifficultyClass::from_blocks_above(g - 1)),
                    "{pile}"
                );
            }
        }
    }

    #[test]
    fn every_admitted_start_reaches_its_goal_and_classes_cover_every_start() {
        for goal in [Goal::GreenOnBlue, Goal::ClearGreenAndRed] {
            let mut seen = [0usize; 4];
            for pile in every_pile(4).unwrap() {
                let grasps = goal.fewest_grasps(&pile);
                if goal.admits(&pile) {
                    let g = grasps.expect("an admitted start can reach the goal");
                    assert!(g >= 1, "{pile}");
                    seen[goal.class(&pile).unwrap().index()] += 1;
                } else if goal.is_met(&pile) {
                    assert_eq!(grasps, Some(0));
                    assert_eq!(goal.class(&pile), None);
                } else if goal == Goal::GreenOnBlue {
                    assert_eq!(grasps, None, "{pile}: no blue block, so out of reach");
                } else {
                    assert!(
                        !pile.has_color(Color::Red),
                        "{pile}: redrawn only without red"
                    );
                }
            }
            assert!(seen[..3].iter().all(|&k| k > 0), "{goal:?}: {seen:?}");
        }
    }
}
