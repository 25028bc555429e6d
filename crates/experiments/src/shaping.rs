//! The rewards the runner adds to the blocks world's own, on overt steps: the payoff jitter of
//! Section 6.1 ("Minor Payoff Variation") and the hot/cold teacher of Section 6.4
//! ("Supervision"). [`crate::runner::ClassLog`] applies a [`RewardRule`]; docs/model.md,
//! "Minor payoff variation" and "Supervision", define both.
//!
//! Both live here rather than in the world because `World::reward` is a function of the state
//! entered (note 3) and takes no generator, while the jitter is drawn from the run's generator
//! and the teacher depends on the step taken (the distance before and after it).

use crate::config::TaskConfig;
use deictic_blocks::{apply, Goal, Object, PileGenerator, Scene};
use deictic_learners::table::StateHasher;
use deictic_mdp::{solve_bfs, FiniteMdp};
use deictic_perception::marked::MarkedBlocks;
use deictic_perception::{Bindings, Figure3, Figure3Config, InternalAction, SensoryMotor};
use rand::Rng;
use std::collections::{HashMap, HashSet, VecDeque};
use std::hash::BuildHasherDefault;
use std::sync::{Arc, Mutex, OnceLock};

type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<StateHasher>>;

/// The key of a (pile, hand, action-marker binding): each stack's colors bottom to top followed by
/// a 0, then `255` and the held block's color if any, then the marker's place in reading order
/// (stack by stack, bottom to top, the held block last) as two bytes, `0xFFFF` for the table.
/// The same for every labelling of same-colored blocks, as the analysis's canonical states are.
fn key(scene: &Scene, marker: Object) -> Vec<u8> {
    let mut key = Vec::with_capacity(scene.n_blocks() + scene.stacks().len() + 4);
    let mut place = None;
    let mut k = 0u16;
    for stack in scene.stacks() {
        for &b in stack {
            if marker == Object::Block(b) {
                place = Some(k);
            }
            key.push(1 + scene.color(b) as u8);
            k += 1;
        }
        key.push(0);
    }
    if let Some(h) = scene.held() {
        if marker == Object::Block(h) {
            place = Some(k);
        }
        key.push(255);
        key.push(1 + scene.color(h) as u8);
    }
    key.extend(place.unwrap_or(u16::MAX).to_le_bytes());
    key
}

/// The deterministic optimum in overt steps from every (pile, hand, action-marker binding) of a
/// small blocks task to the goal (holding green): the teacher's "optimal distance"
/// (docs/model.md, "Supervision"). Enumerated once over [`MarkedBlocks`] (every state reachable
/// by overt actions from any pile of `n_blocks` blocks) and solved backwards by breadth-first
/// search; a state outside the enumeration (a tipped pile can leave it) is searched forward on
/// the spot. The failure model plays no part: these are the deterministic task's distances.
#[derive(Debug)]
pub struct Distances {
    system: Figure3,
    goal: Goal,
    map: FastMap<Vec<u8>, u32>,
}

impl Distances {
    /// The distances of the task with `n_blocks`-block piles under the Figure 3 choices
    /// `perception` (a few milliseconds for 4 blocks); `None` unless 1 ≤ `n_blocks` ≤
    /// [`crate::labels::MAX_LABELLED_BLOCKS`], the piles the enumeration is meant for.
    pub fn new(n_blocks: u16, perception: Figure3Config) -> Option<Self> {
        Self::for_goal(n_blocks, perception, Goal::HoldGreen)
    }

    /// [`Distances::new`] for the task with another goal: the fewest overt steps to a goal
    /// state of `goal`.
    pub fn for_goal(n_blocks: u16, perception: Figure3Config, goal: Goal) -> Option<Self> {
        if !(1..=crate::labels::MAX_LABELLED_BLOCKS).contains(&n_blocks) {
            return None;
        }
        let mdp = MarkedBlocks::for_goal(n_blocks, perception, goal, 1.0);
        let solution = solve_bfs(&mdp, 0.9).expect("the blocks task is deterministic");
        let mut map = FastMap::default();
        for s in mdp.states() {
            if let Some(Some(d)) = solution.distance(&s) {
                map.insert(key(&s.scene, s.action), d);
            }
        }
        Some(Self {
            system: Figure3::new(perception),
            goal,
            map,
        })
    }

    /// The distances of a config's task, shared by every run and thread of the process (a pure
    /// function of the pile size, goal and Figure 3 choices, so sharing changes no result); `None` if
    /// the task is not a blocks task with a class-uniform or unbiased generator of at most
    /// [`crate::labels::MAX_LABELLED_BLOCKS`] blocks.
    pub fn for_task(task: &TaskConfig) -> Option<Arc<Self>> {
        type Memo = Mutex<HashMap<(u16, Figure3Config, Goal), Arc<Distances>>>;
        static MEMO: OnceLock<Memo> = OnceLock::new();
        let TaskConfig::Blocks {
            generator:
                PileGenerator::ClassUniform { n_blocks } | PileGenerator::Unbiased { n_blocks },
            goal,
            perception,
            ..
        } = *task
        else {
            return None;
        };
        let mut memo = MEMO
            .get_or_init(Default::default)
            .lock()
            .expect("the memo is never poisoned");
        if let Some(d) = memo.get(&(n_blocks, perception, goal)) {
            return Some(d.clone());
        }
        let d = Arc::new(Self::for_goal(n_blocks, perception, goal)?);
        memo.insert((n_blocks, perception, goal), d.clone());
        Some(d)
    }

    /// The fewest overt steps from `scene` with the action marker on `marker` to a goal state
    /// (holding green for the paper's task; 0 in a goal state; `u32::MAX` if no goal is
    /// reachable, which no pile with a green block has for the paper's goal).
    pub fn distance(&self, scene: &Scene, marker: Object) -> u32 {
        if self.goal.is_met(scene) {
            return 0;
        }
        match self.map.get(&key(scene, marker)) {
            Some(&d) => d,
            None => self.search(scene, marker),
        }
    }

    /// Breadth-first search over the overt actions from a state the enumeration does not hold.
    fn search(&self, scene: &Scene, marker: Object) -> u32 {
        let mut seen = HashSet::from([key(scene, marker)]);
        let mut queue = VecDeque::from([(scene.clone(), marker, 0u32)]);
        while let Some((scene, marker, d)) = queue.pop_front() {
            let bindings = Bindings {
                action: marker,
                attention: Object::Table,
            };
            for a in 0..self.system.n_overt() {
                let action = InternalAction(a as u8);
                let mut next = scene.clone();
                apply(&mut next, self.system.motor(action, &bindings));
                if self.goal.is_met(&next) {
                    return d + 1;
                }
                let m = self.system.configure(&scene, action, &bindings).action;
                if seen.insert(key(&next, m)) {
                    queue.push_back((next, m, d + 1));
                }
            }
        }
        u32::MAX
    }

    /// Number of states enumerated.
    pub fn len(&self) -> usize {
        self.map.len()
    }

    /// Whether no state was enumerated.
    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }
}

/// The hot/cold teacher of a run (Section 6.4): active in trials `0..trials`.
#[derive(Clone, Debug)]
pub struct Teacher {
    /// K: the teacher speaks in the trials before this one.
    pub trials: u32,
    /// h: the shaping reward per step.
    pub reward: f64,
    /// The optimal distances it judges by.
    pub distances: Arc<Distances>,
}

impl Teacher {
    /// The shaping of an overt step that took the optimal distance from `before` to `after`:
    /// `+h` if it shortened it ("hot"), `−h` if it lengthened it ("cold"), 0 if it stayed.
    pub fn shaping(&self, before: u32, after: u32) -> f64 {
        match after.cmp(&before) {
            std::cmp::Ordering::Less => self.reward,
            std::cmp::Ordering::Greater => -self.reward,
            std::cmp::Ordering::Equal => 0.0,
        }
    }
}

/// What the runner does to the world's reward on overt steps: the payoff jitter and the teacher
/// of a blocks task. The default (and the rule of every task without them) changes nothing and
/// draws nothing.
#[derive(Clone, Debug, Default)]
pub struct RewardRule {
    /// j: the goal pays `R·(1 + u)`, u uniform in [−j, j); 0 is off.
    pub jitter: f64,
    /// The teacher, if the task has an active one.
    pub teacher: Option<Teacher>,
}

impl RewardRule {
    /// The rule of a config's task; `None` if it asks for a teacher on piles whose distances
    /// cannot be enumerated ([`Distances::for_task`]), which `ExperimentConfig::check` refuses, so
    /// an `Experiment` always has its rule.
    pub fn for_task(task: &TaskConfig) -> Option<Self> {
        let TaskConfig::Blocks { noise, teacher, .. } = *task else {
            return Some(Self::default());
        };
        let teacher = match teacher.is_active() {
            false => None,
            true => Some(Teacher {
                trials: teacher.trials,
                reward: teacher.reward,
                distances: Distances::for_task(task)?,
            }),
        };
        Some(Self {
            jitter: noise.jitter,
            teacher,
        })
    }

    /// Whether the rule changes nothing: no jitter, no teacher.
    pub fn is_plain(&self) -> bool {
        self.jitter == 0.0 && self.teacher.is_none()
    }

    /// The teacher, if it speaks in trial `trial` (trials count from 0).
    pub fn teacher_in(&self, trial: u32) -> Option<&Teacher> {
        self.teacher.as_ref().filter(|t| trial < t.trials)
    }

    /// The goal's payoff `reward·(1 + u)`, `u = j·(2U − 1)` with `U` the generator's next
    /// uniform number in [0, 1); `reward` unchanged, nothing drawn, when j = 0.
    pub fn jittered<R: Rng + ?Sized>(&self, reward: f64, rng: &mut R) -> f64 {
        if self.jitter > 0.0 {
            let u = self.jitter * (2.0 * rng.random::<f64>() - 1.0);
            reward * (1.0 + u)
        } else {
            reward
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{TaskNoise, TeacherConfig};
    use deictic_blocks::BlockId;
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    fn scene(s: &str) -> Scene {
        s.parse().unwrap()
    }

    /// The paper's task (hold green, goal reward 5000) on class-uniform piles of `n_blocks`, with
    /// the hot/cold teacher of `lion-teacher` (±250 a step for the first 200 trials).
    fn teacher_task(n_blocks: u16) -> TaskConfig {
        TaskConfig::Blocks {
            goal: Goal::HoldGreen,
            generator: PileGenerator::ClassUniform { n_blocks },
            perception: Figure3Config::default(),
            goal_reward: 5000.0,
            noise: TaskNoise::default(),
            teacher: TeacherConfig {
                trials: 200,
                reward: 250.0,
            },
        }
    }

    fn four() -> Distances {
        Distances::new(4, Figure3Config::default()).expect("4 blocks")
    }

    /// Distances by hand (Figure 3: grasp, place, action marker to red, green, blue, table, top,
    /// bottom). Green clear with the marker on it: 1 (grasp). Green clear, marker elsewhere: 2.
    /// One red on green, marker on the red: grasp, marker to table, place, marker to green, grasp
    /// = 5.
    #[test]
    fn distances_match_hand_counted_plans() {
        let d = four();
        assert!(d.len() > 1000);
        let s = scene("g r b r");
        assert_eq!(d.distance(&s, Object::Block(BlockId(0))), 1);
        assert_eq!(d.distance(&s, Object::Block(BlockId(1))), 2);
        assert_eq!(d.distance(&s, Object::Table), 2);
        let s = scene("gr b r");
        assert_eq!(d.distance(&s, Object::Block(BlockId(1))), 5);
        // Marker on green under red: to top (the red), then the same 5.
        assert_eq!(d.distance(&s, Object::Block(BlockId(0))), 6);
        // Holding red over a clear green with the marker on green: place on green would bury it;
        // marker to table, place, marker to green, grasp = 4.
        let s = scene("g b r hand:r");
        assert_eq!(d.distance(&s, Object::Block(BlockId(0))), 4);
        let goal = scene("b r r hand:g");
        assert_eq!(d.distance(&goal, Object::Block(BlockId(3))), 0);
    }

    /// The forward search for a state outside the enumeration agrees with the enumeration.
    #[test]
    fn the_forward_search_agrees_with_the_table() {
        let d = four();
        for (text, marker) in [
            ("gr b r", Object::Block(BlockId(1))),
            ("rgbb", Object::Table),
            ("b rg hand:r", Object::Block(BlockId(3))),
        ] {
            let s = scene(text);
            assert_eq!(d.search(&s, marker), d.distance(&s, marker), "{text}");
        }
    }

    #[test]
    fn hot_cold_has_the_sign_of_the_distance_change() {
        let t = Teacher {
            trials: 1,
            reward: 250.0,
            distances: Arc::new(four()),
        };
        let d = &t.distances;
        // "gr b r", marker on the red on green (5 to go); grasping it leaves "g b r hand:r" with
        // the marker on the held red: marker to table, place, marker to green, grasp = 4. Hot.
        let before = scene("gr b r");
        let d0 = d.distance(&before, Object::Block(BlockId(1)));
        let after = scene("g b r hand:r");
        let d1 = d.distance(&after, Object::Block(BlockId(3)));
        assert_eq!((d0, d1), (5, 4));
        assert_eq!(t.shaping(d0, d1), 250.0);
        // Placing the red back on green (marker on green, holding red): cold.
        let held = scene("g b r hand:r");
        let d_held = d.distance(&held, Object::Block(BlockId(0)));
        let buried = scene("gr b r");
        let d_buried = d.distance(&buried, Object::Block(BlockId(0)));
        assert_eq!((d_held, d_buried), (4, 6));
        assert_eq!(t.shaping(d_held, d_buried), -250.0);
        // A step that changes nothing (a slip, a failed grasp): silent.
        assert_eq!(t.shaping(5, 5), 0.0);
    }

    #[test]
    fn the_teacher_speaks_in_the_first_k_trials_only() {
        let task = teacher_task(4);
        let rule = RewardRule::for_task(&task).expect("4 blocks are enumerable");
        assert!(!rule.is_plain());
        assert!(rule.teacher_in(0).is_some());
        assert!(rule.teacher_in(199).is_some());
        assert!(rule.teacher_in(200).is_none());
        assert!(rule.teacher_in(999).is_none());
        let off = RewardRule::for_task(&TaskConfig::Blocks {
            goal: Goal::HoldGreen,
            teacher: TeacherConfig::default(),
            generator: PileGenerator::ClassUniform { n_blocks: 4 },
            perception: Figure3Config::default(),
            goal_reward: 5000.0,
            noise: TaskNoise::default(),
        })
        .expect("no teacher");
        assert!(off.is_plain() && off.teacher_in(0).is_none());
    }

    #[test]
    fn jittered_payoffs_stay_in_range_with_mean_the_goal_reward() {
        let rule = RewardRule {
            jitter: 0.05,
            teacher: None,
        };
        let mut rng = Pcg64Mcg::seed_from_u64(7);
        let n = 100_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let r = rule.jittered(5000.0, &mut rng);
            assert!((4750.0..5250.0).contains(&r), "{r}");
            sum += r;
        }
        // u has standard deviation 0.05/√3 ≈ 0.029, so the mean of 100 000 payoffs has a standard
        // error of 5000·0.029/√100000 ≈ 0.46; allow ten of them.
        let mean = sum / n as f64;
        assert!((mean - 5000.0).abs() < 4.6, "{mean}");
        // Off: unchanged and nothing drawn.
        let plain = RewardRule::default();
        let before = rng.clone();
        assert_eq!(plain.jittered(5000.0, &mut rng), 5000.0);
        assert_eq!(rng, before);
    }

    #[test]
    fn a_teacher_on_piles_too_large_to_enumerate_is_refused_not_a_panic() {
        for n_blocks in [0, 6, 40, u16::MAX] {
            assert!(Distances::new(n_blocks, Figure3Config::default()).is_none());
            let task = teacher_task(n_blocks);
            assert!(Distances::for_task(&task).is_none(), "{n_blocks} blocks");
            assert!(RewardRule::for_task(&task).is_none(), "{n_blocks} blocks");
            // Without the teacher the same task has its (plain) rule.
            let TaskConfig::Blocks {
                generator,
                perception,
                goal_reward,
                noise,
                ..
            } = task
            else {
                unreachable!()
            };
            let plain = TaskConfig::Blocks {
                goal: Goal::HoldGreen,
                generator,
                perception,
                goal_reward,
                noise,
                teacher: TeacherConfig::default(),
            };
            assert!(RewardRule::for_task(&plain).expect("no teacher").is_plain());
        }
    }
}
