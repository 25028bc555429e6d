//! The compiled world: for a small blocks task, every reachable (world state, configuration) pair
//! of the Figure 3 system (paper Sections 2.1 and 2.3) enumerated once per process and stepped
//! through dense integer tables — the next pair per internal action (with the number of its
//! internal state), the internal state `P(s, c)` per pair, goal and difficulty class per world
//! state — instead of simulating the scene and the markers. It is an implementation detail of the
//! runner: the same config gives the same records, byte for byte, with the table on or off
//! (tested on every named blocks experiment), because the learner sees only internal states and
//! feedback, which the tables give exactly, and the tables draw no random number (the pile of
//! each trial is still drawn by the run's own generator).
//!
//! World states are canonical, as in the consistency analysis (`deictic_perception::marked`):
//! block ids in reading order, since the Figure 3 system and the blocks world depend only on
//! positions and colors, never on which block carries which id. A pair is a world state (scene,
//! hand, action marker) and the attention marker's binding (the table or one of the blocks), laid
//! out densely: pair = world × (n + 1) + binding.
//!
//! Tasks whose pairs exceed [`MAX_PAIRS`], or that [`compilable`] refuses, use the direct
//! simulation. The environment variable `DEICTIC_COMPILED_WORLD=off` turns the table off for a
//! whole process (to compare both paths, or to rule the table out); [`with_direct`] does it for
//! one thread.

use crate::config::{Experiment, LearnerConfig, TaskConfig};
use deictic_blocks::generate::{every_pile, PileDraw};
use deictic_blocks::{
    apply, BlockId, Color, DifficultyClass, Goal, Object, PhysicalAction, PileGenerator, Scene,
};
use deictic_learners::table::StateHasher;
use deictic_perception::{
    Bindings, Environment, Feedback, Figure3, Figure3Config, InternalAction, InternalState,
    SensoryMotor,
};
use rand::Rng;
use std::cell::Cell;
use std::collections::HashMap;
use std::hash::BuildHasherDefault;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

/// Most (world state, attention binding) pairs a compiled world may have; a task with more is
/// simulated directly. About 60 bytes per pair (the 4-block task has 1 610 world states, 8 050
/// pairs in the dense layout: under 0.5 MiB).
pub const MAX_PAIRS: usize = 200_000;

/// Largest pile the compiled world enumerates (the count of pairs grows quickly beyond it, and
/// the packed world-state key holds at most 12 blocks).
pub const MAX_BLOCKS: u16 = 6;

/// An overt transition from a goal state: a trial ends at a goal, so it is never taken.
const NONE: u32 = u32::MAX;

type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<StateHasher>>;

thread_local! {
    static DIRECT: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f` with the compiled world turned off on this thread: the runner then simulates every
/// task directly (for tests that compare both paths). The runner's functions that run on a pool
/// of their own (`runner::run_blocks`, `run_blocks_with`, `run::run_and_write_with`) pass it on
/// to their worker threads.
pub fn with_direct<T>(f: impl FnOnce() -> T) -> T {
    let before = DIRECT.with(|d| d.replace(true));
    let out = f();
    DIRECT.with(|d| d.set(before));
    out
}

/// `f`, under [`with_direct`] if `direct`: how a worker thread takes on the setting of the thread
/// that started the work ([`direct_here`]).
pub(crate) fn direct_if<T>(direct: bool, f: impl FnOnce() -> T) -> T {
    if direct {
        with_direct(f)
    } else {
        f()
    }
}

/// Whether [`with_direct`] is in force on this thread.
pub(crate) fn direct_here() -> bool {
    DIRECT.with(Cell::get)
}

/// Whether the compiled world is turned off, on this thread ([`with_direct`]) or for the process
/// (`DEICTIC_COMPILED_WORLD=off`).
fn turned_off() -> bool {
    static OFF: OnceLock<bool> = OnceLock::new();
    DIRECT.with(Cell::get)
        || *OFF.get_or_init(|| {
            std::env::var("DEICTIC_COMPILED_WORLD").is_ok_and(|v| v.eq_ignore_ascii_case("off"))
        })
}

/// Whether an experiment may be run on a compiled world, and on which: the pile size and
/// Figure 3 choices of a blocks task whose piles all have the same small number of blocks (the
/// class-uniform or unbiased generator, at most [`MAX_BLOCKS`]), for a learner that needs
/// nothing beyond internal states (not an oracle lion, which asks the world for its views, nor
/// the full-state baseline, which sees the world state).
/// The one place that decides it: a task feature the tables do not model must be refused here,
/// and the Section 6 noise and teacher ([`TaskConfig::is_plain`]: slips, tips, payoff jitter,
/// hot/cold rewards) are.
pub fn compilable(config: &Experiment) -> Option<(u16, Figure3Config, Goal)> {
    if !config.task.is_plain() {
        return None;
    }
    let TaskConfig::Blocks {
        generator: PileGenerator::ClassUniform { n_blocks } | PileGenerator::Unbiased { n_blocks },
        goal,
        perception,
        ..
    } = config.task
    else {
        return None;
    };
    match &config.learner {
        LearnerConfig::Lion(p) if !p.oracle.is_off() => return None,
        // It sees the world state itself (crate::full_state), which the tables do not keep.
        LearnerConfig::FullStateQ(_) => return None,
        _ => {}
    }
    (1..=MAX_BLOCKS)
        .contains(&n_blocks)
        .then_some((n_blocks, perception, goal))
}

/// The compiled world of an experiment, if it can be compiled ([`compilable`]), has at most
/// [`MAX_PAIRS`] pairs and is not turned off; built once per process and shared.
pub fn for_experiment(config: &Experiment) -> Option<Arc<CompiledWorld>> {
    if turned_off() {
        return None;
    }
    let key = compilable(config)?;
    type Cache = Mutex<HashMap<(u16, Figure3Config, Goal), Option<Arc<CompiledWorld>>>>;
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let mut cache = CACHE
        .get_or_init(Default::default)
        .lock()
        .expect("the compiled-world cache is never poisoned");
    cache
        .entry(key)
        .or_insert_with(|| {
            CompiledWorld::build(key.0, Figure3::new(key.1), key.2, MAX_PAIRS).map(Arc::new)
        })
        .clone()
}

/// Slot of a marker binding in a pair: 0 the table, 1 + id a block.
#[inline]
fn slot(o: Object) -> usize {
    match o {
        Object::Table => 0,
        Object::Block(b) => 1 + b.0 as usize,
    }
}

/// The binding of a slot.
#[inline]
fn object(slot: usize) -> Object {
    match slot {
        0 => Object::Table,
        s => Object::Block(BlockId(s as u16 - 1)),
    }
}

/// A scene's colors stack by stack, packed two bits a block (red 1, green 2, blue 3) with a 0
/// after each stack, then the held block's color: the same for every labelling of the blocks.
fn pile_code(scene: &Scene) -> u64 {
    code_of(
        scene.stacks(),
        scene.colors(),
        scene.held().map(|h| scene.color(h)),
    )
}

/// The [`pile_code`] of the pile with these stacks (left to right, bottom to top), block colors
/// and held block's color.
#[inline]
fn code_of(stacks: &[Vec<BlockId>], colors: &[Color], held: Option<Color>) -> u64 {
    let code = |c: Color| match c {
        Color::Red => 1u64,
        Color::Green => 2,
        Color::Blue => 3,
    };
    let mut key = 1u64; // a leading 1 keeps leading empty fields apart
    for stack in stacks {
        for &b in stack {
            key = key << 2 | code(colors[b.0 as usize]);
        }
        key <<= 2;
    }
    key << 2 | held.map_or(0, code)
}

/// The scene of a [`pile_code`], ids in reading order (stack by stack, bottom to top, the held
/// block last): the canonical scene of every pile with that code.
fn decode_pile(code: u64) -> Scene {
    let color = |c: u64| match c {
        1 => Color::Red,
        2 => Color::Green,
        _ => Color::Blue,
    };
    let top = 63 - code.leading_zeros(); // the leading 1
    let fields: Vec<u64> = (0..top / 2).rev().map(|k| code >> (2 * k) & 3).collect();
    let (&held, piles) = fields.split_last().expect("a code has a held field");
    let mut colors = Vec::new();
    let mut stacks = Vec::new();
    let mut stack = Vec::new();
    for &f in piles {
        if f == 0 {
            stacks.push(std::mem::take(&mut stack));
        } else {
            stack.push(BlockId(colors.len() as u16));
            colors.push(color(f));
        }
    }
    let held = (held != 0).then(|| {
        colors.push(color(held));
        BlockId(colors.len() as u16 - 1)
    });
    Scene::new(colors, stacks, held).expect("a pile code describes a valid scene")
}

/// A binding under a relabelling.
fn relabel(o: Object, new_id: &[u16]) -> Object {
    match o {
        Object::Table => Object::Table,
        Object::Block(b) => Object::Block(BlockId(new_id[b.0 as usize])),
    }
}

/// Every reachable (world state, attention binding) pair of a small blocks task, with its
/// transitions, internal states, goals and classes (see the module documentation).
#[derive(Debug)]
pub struct CompiledWorld {
    /// Binding slots per world state (n + 1).
    slots: usize,
    /// Internal actions (overt then perceptual).
    n_actions: usize,
    /// Overt internal actions.
    n_overt: usize,
    /// Perceptual internal actions.
    n_perceptual: usize,
    /// Next pair per pair and internal action ([`NONE`] for an overt action at a goal), with the
    /// number of the next pair's internal state (0 after [`NONE`]): read in the same load as the
    /// pair, so that a learner's row lookup by number need not wait for the `internal` read.
    next: Vec<(u32, u32)>,
    /// Internal state per pair, with its number (what [`Environment::observe_numbered`] gives a
    /// learner): the order in which the build first met the state.
    internal: Vec<(InternalState, u32)>,
    /// Whether each world state is a goal (for the paper's task, the hand holds green).
    goal: Vec<bool>,
    /// Difficulty class per world state (most difficult if none, as the direct runner logs it).
    class: Vec<DifficultyClass>,
    /// Start pair and start index per pile (its [`pile_code`]), for every pile of n blocks.
    starts: FastMap<u64, (u32, u32)>,
    /// Optimal steps per start index, shared by every run of the process and filled on first use
    /// ([`UNKNOWN`] until then): a pure function of the start pile, so who fills it first changes
    /// nothing.
    optimal: Vec<AtomicU32>,
}

/// An optimal-steps entry not yet computed.
const UNKNOWN: u32 = u32::MAX;

impl CompiledWorld {
    /// Enumerates the task with `goal` of piles of `n_blocks` blocks (one green, the others red
    /// or blue, hand empty, markers where `sm` starts them; the piles the goal admits) seen
    /// through `sm`; `None` if it has more than `max_pairs` pairs.
    pub fn build(n_blocks: u16, sm: Figure3, goal: Goal, max_pairs: usize) -> Option<Self> {
        let n = n_blocks.max(1) as usize;
        if n > 12 {
            return None;
        }
        let slots = n + 1;
        let (n_overt, n_perceptual) = (sm.n_overt(), sm.n_perceptual());
        let n_actions = n_overt + n_perceptual;
        // World states: a canonical scene and the action marker's slot, keyed by pile code.
        let mut ids: FastMap<(u64, u8), u32> = FastMap::default();
        // Each world's canonical scene is kept as its pile code (decoded when needed), so that
        // the build keeps no large temporary block (see below).
        let mut worlds: Vec<(u64, Object)> = Vec::new();
        let mut add = |scene: &Scene, marker: Object, worlds: &mut Vec<(u64, Object)>| {
            let code = pile_code(scene);
            *ids.entry((code, slot(marker) as u8)).or_insert_with(|| {
                worlds.push((code, marker));
                worlds.len() as u32 - 1
            })
        };
        // Seeds: every pile of n blocks, as MarkedBlocks enumerates them.
        let mut starts: FastMap<u64, (u32, u32)> = FastMap::default();
        for pile in every_pile(n as u16).expect("a pile size the enumeration covers") {
            if !goal.admits(&pile) {
                continue;
            }
            let start = sm.initial_config(&pile);
            let (scene, new_id) = pile.canonical();
            let code = pile_code(&scene);
            let w = add(&scene, relabel(start.action, &new_id), &mut worlds);
            let pair = w * slots as u32 + slot(relabel(start.attention, &new_id)) as u32;
            let index = starts.len() as u32;
            starts.entry(code).or_insert((pair, index));
        }
        // Overt transitions per world state, breadth first in the order the worlds were numbered,
        // n_overt entries per world: the next world state and where each binding slot goes under
        // its relabelling (the attention marker stays on its block).
        // Flat vectors, small enough to stay below the allocator's mmap threshold: freeing a
        // large temporary block raises glibc's threshold, and a run's records then land in the
        // fragmenting heap (not a vector of (u32, Vec<u8>) pairs; the worlds are kept as pile
        // codes for the same reason; docs/performance.md, "Why the code is shaped so").
        let mut overt_to: Vec<u32> = Vec::new();
        let mut overt_perm: Vec<u8> = Vec::new();
        let mut w = 0;
        while w < worlds.len() {
            if worlds.len() * slots > max_pairs {
                return None;
            }
            let (code, marker) = worlds[w];
            let scene = decode_pile(code);
            w += 1;
            if goal.is_met(&scene) {
                overt_to.extend((0..n_overt).map(|_| NONE));
                overt_perm.extend((0..n_overt * slots).map(|_| 0));
                continue;
            }
            let bindings = Bindings {
                action: marker,
                attention: Object::Table,
            };
            for a in 0..n_overt {
                let action = InternalAction(a as u8);
                let config = sm.configure(&scene, action, &bindings);
                let motor = sm.motor(action, &bindings);
                let mut moved = scene.clone();
                if motor == PhysicalAction::NoOp || !apply(&mut moved, motor) {
                    // The pile is unchanged (a marker move, or a grasp or place that failed):
                    // already canonical, every binding stays.
                    overt_to.push(add(&scene, config.action, &mut worlds));
                    overt_perm.extend(0..slots as u8);
                    continue;
                }
                let (moved, new_id) = moved.canonical();
                overt_to.push(add(&moved, relabel(config.action, &new_id), &mut worlds));
                overt_perm.extend((0..slots).map(|s| slot(relabel(object(s), &new_id)) as u8));
            }
        }
        let n_worlds = worlds.len();
        let n_pairs = n_worlds * slots;
        if n_pairs > max_pairs {
            return None;
        }
        let mut next = vec![NONE; n_pairs * n_actions];
        let mut internal = vec![(InternalState(0), 0); n_pairs];
        let mut numbers: FastMap<InternalState, u32> = FastMap::default();
        let mut is_goal = Vec::with_capacity(n_worlds);
        let mut class = Vec::with_capacity(n_worlds);
        for (w, &(code, marker)) in worlds.iter().enumerate() {
            let scene = &decode_pile(code);
            is_goal.push(goal.is_met(scene));
            class.push(goal.class(scene).unwrap_or(DifficultyClass::MostDifficult));
            for s in 0..slots.min(scene.n_blocks() + 1) {
                let pair = w * slots + s;
                let bindings = Bindings {
                    action: marker,
                    attention: object(s),
                };
                let state = sm.perceive(scene, &bindings);
                let next_number = numbers.len() as u32;
                internal[pair] = (state, *numbers.entry(state).or_insert(next_number));
                let row = &mut next[pair * n_actions..(pair + 1) * n_actions];
                if !goal.is_met(scene) {
                    for (a, cell) in row[..n_overt].iter_mut().enumerate() {
                        let i = w * n_overt + a;
                        *cell = overt_to[i] * slots as u32 + overt_perm[i * slots + s] as u32;
                    }
                }
                for (a, cell) in row[n_overt..].iter_mut().enumerate() {
                    let action = InternalAction((n_overt + a) as u8);
                    let config = sm.configure(scene, action, &bindings);
                    *cell = (w * slots + slot(config.attention)) as u32;
                }
            }
        }
        let next = next
            .iter()
            .map(|&p| (p, if p == NONE { 0 } else { internal[p as usize].1 }))
            .collect();
        Some(Self {
            slots,
            n_actions,
            n_overt,
            n_perceptual,
            next,
            internal,
            goal: is_goal,
            class,
            optimal: (0..starts.len()).map(|_| AtomicU32::new(UNKNOWN)).collect(),
            starts,
        })
    }

    /// Number of (world state, attention binding) pairs.
    pub fn n_pairs(&self) -> usize {
        self.internal.len()
    }

    /// Number of world states (scene, hand, action marker).
    pub fn n_world_states(&self) -> usize {
        self.goal.len()
    }

    /// Number of distinct start piles.
    pub fn n_starts(&self) -> usize {
        self.starts.len()
    }

    /// The start pair and start index of a pile drawn by the generator.
    ///
    /// # Panics
    /// If the pile is not one of the task's (a pile of another size, or with the hand full).
    fn start(&self, scene: &Scene) -> (u32, u32) {
        *self
            .starts
            .get(&pile_code(scene))
            .expect("every pile the generator draws is a start of its compiled world")
    }
}

/// One run's environment on a compiled world: the current pair, and the difficulty class of the
/// world state before each overt action of the trial (what [`crate::runner::ClassLog`] records
/// on the direct path).
#[derive(Debug)]
pub struct CompiledEnv {
    world: Arc<CompiledWorld>,
    pair: u32,
    /// The number of `pair`'s internal state (`CompiledWorld::internal`), kept beside it.
    number: u32,
    goal_reward: f64,
    /// Difficulty class of the world state before each overt action of the trial, in order.
    pub classes: Vec<DifficultyClass>,
}

impl CompiledEnv {
    /// A run's environment on `world`, with the task's goal reward; place it with
    /// [`CompiledEnv::start_trial`].
    pub fn new(world: Arc<CompiledWorld>, goal_reward: f64) -> Self {
        Self {
            world,
            pair: 0,
            number: 0,
            goal_reward,
            classes: Vec::with_capacity(64),
        }
    }

    /// Starts a trial on `pile` (drawn by the run's generator, as the direct path draws it):
    /// returns its difficulty class and optimal steps, `optimal(pile)` computed once per start
    /// for the whole process.
    ///
    /// # Panics
    ///
    /// If `pile` is not a start of the world's task: a pile of another size, with the hand full,
    /// or one its goal does not admit.
    pub fn start_trial(
        &mut self,
        pile: &Scene,
        optimal: impl FnOnce(&Scene) -> u32,
    ) -> (DifficultyClass, u32) {
        let (pair, index) = self.world.start(pile);
        self.start_at(pair, index, || optimal(pile))
    }

    /// Draws the next trial's pile with `generator` from `rng` into `draw` and starts the trial
    /// on it ([`CompiledEnv::start_trial`]): the draws of `BlocksTask::draw_start` (again until
    /// the goal admits the pile, which is exactly when it is a start of the compiled world), but
    /// the pile is looked up by its colors without building a scene.
    ///
    /// # Panics
    ///
    /// If `generator` draws a pile of another size than the world's (none of which would ever be
    /// a start).
    pub fn draw_trial<R: Rng + ?Sized>(
        &mut self,
        generator: &PileGenerator,
        rng: &mut R,
        draw: &mut PileDraw,
        optimal: impl FnOnce(&Scene) -> u32,
    ) -> (DifficultyClass, u32) {
        let (pair, index) = loop {
            generator.generate_into(rng, draw);
            let code = code_of(draw.stacks(), draw.colors(), None);
            if let Some(&start) = self.world.starts.get(&code) {
                break start;
            }
            assert_eq!(
                draw.colors().len() + 1,
                self.world.slots,
                "the generator draws piles of another size than the compiled world's"
            );
        };
        self.start_at(pair, index, || optimal(&draw.scene()))
    }

    /// Starts a trial at start pair `pair` of start index `index`.
    #[inline]
    fn start_at(
        &mut self,
        pair: u32,
        index: u32,
        optimal: impl FnOnce() -> u32,
    ) -> (DifficultyClass, u32) {
        self.pair = pair;
        self.number = self.world.internal[pair as usize].1;
        self.classes.clear();
        let known = &self.world.optimal[index as usize];
        let mut steps = known.load(Ordering::Relaxed);
        if steps == UNKNOWN {
            steps = optimal();
            known.store(steps, Ordering::Relaxed);
        }
        (self.world.class[pair as usize / self.world.slots], steps)
    }
}

impl Environment for CompiledEnv {
    type Snapshot = u32;

    fn n_overt(&self) -> usize {
        self.world.n_overt
    }

    fn n_perceptual(&self) -> usize {
        self.world.n_perceptual
    }

    #[inline]
    fn observe(&self) -> InternalState {
        self.world.internal[self.pair as usize].0
    }

    /// The internal state with its number in the compiled world (the number kept since the
    /// last move, the state read).
    #[inline(always)]
    fn observe_numbered(&self) -> (InternalState, Option<u32>) {
        (self.world.internal[self.pair as usize].0, Some(self.number))
    }

    #[inline(always)]
    fn act<R: Rng + ?Sized>(&mut self, action: InternalAction, _rng: &mut R) -> Feedback {
        let w = &*self.world;
        // Out of range, the index would read another pair's entries and move the world wrongly.
        assert!(
            action.index() < w.n_actions,
            "internal action {} out of range: this environment has {} (Environment::act)",
            action.index(),
            w.n_actions
        );
        let (next, number) = w.next[self.pair as usize * w.n_actions + action.index()];
        if action.index() < w.n_overt {
            self.classes.push(w.class[self.pair as usize / w.slots]);
            assert_ne!(
                next, NONE,
                "no overt action after a goal: the trial has ended"
            );
            self.pair = next;
            self.number = number;
            let goal = w.goal[next as usize / w.slots];
            Feedback {
                reward: if goal { self.goal_reward } else { 0.0 },
                goal,
            }
        } else {
            self.pair = next;
            self.number = number;
            Feedback {
                reward: 0.0,
                goal: false,
            }
        }
    }

    /// The pair: between overt actions only the attention binding changes, so restoring the pair
    /// restores the configuration in the same world state.
    fn snapshot(&self) -> u32 {
        self.pair
    }

    fn restore(&mut self, snapshot: &u32) {
        self.pair = *snapshot;
        self.number = self.world.internal[self.pair as usize].1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::BlocksEnv;
    use deictic_blocks::BlocksTask;
    use deictic_perception::{Embodied, ScanOrder, StartBindings};
    use rand::SeedableRng;

    /// Steps a compiled and a direct environment side by side with random actions from random
    /// piles: every internal state and feedback agrees.
    fn agrees(n_blocks: u16, config: Figure3Config, goal: Goal, seed: u64) -> usize {
        let sm = Figure3::new(config);
        let world = Arc::new(CompiledWorld::build(n_blocks, sm, goal, MAX_PAIRS).expect("small"));
        let task = BlocksTask {
            generator: PileGenerator::ClassUniform { n_blocks },
            goal,
            goal_reward: 5000.0,
            failures: Default::default(),
        };
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        let mut compiled = CompiledEnv::new(world.clone(), 5000.0);
        let mut direct: BlocksEnv = Embodied::new(task, sm, "g".parse().expect("a pile"));
        let mut steps = 0;
        // The numbers of the states seen: one per state, never shared.
        let mut numbers: HashMap<InternalState, u32> = HashMap::new();
        let mut states: HashMap<u32, InternalState> = HashMap::new();
        for _ in 0..300 {
            direct.reset(&mut rng);
            let (class, optimal) = compiled.start_trial(direct.state(), |_| 7);
            assert_eq!(Some(class), goal.class(direct.state()));
            assert_eq!(optimal, 7);
            for _ in 0..60 {
                assert_eq!(compiled.observe(), direct.observe());
                let (state, number) = compiled.observe_numbered();
                let number = number.expect("the compiled world numbers its states");
                assert_eq!(state, compiled.observe());
                assert_eq!(*numbers.entry(state).or_insert(number), number);
                assert_eq!(*states.entry(number).or_insert(state), state);
                let a = InternalAction(rng.random_range(0..14));
                let before = goal
                    .class(direct.state())
                    .or(Some(DifficultyClass::MostDifficult));
                let (compiled_view, direct_view) = (compiled.snapshot(), direct.snapshot());
                let f = direct.act(a, &mut rng);
                assert_eq!(compiled.act(a, &mut rng), f, "action {a:?}");
                if a.index() < 8 {
                    assert_eq!(compiled.classes.last().copied(), before);
                } else if rng.random_range(0..4) == 0 {
                    // Restoring the view before a perceptual action restores its state and
                    // number (the lion's restored view).
                    compiled.restore(&compiled_view);
                    direct.restore(&direct_view);
                    assert_eq!(compiled.observe_numbered(), (state, Some(number)));
                    assert_eq!(compiled.observe(), direct.observe());
                }
                steps += 1;
                if f.goal {
                    break;
                }
            }
        }
        steps
    }

    /// A 3-block world of the paper's task, and an environment on it started on `"gr b"`.
    fn small_env() -> CompiledEnv {
        let sm = Figure3::new(Figure3Config::default());
        let world = CompiledWorld::build(3, sm, Goal::HoldGreen, MAX_PAIRS).expect("small");
        let mut env = CompiledEnv::new(Arc::new(world), 5000.0);
        env.start_trial(&"gr b".parse().expect("a pile"), |_| 3);
        env
    }

    #[test]
    #[should_panic(expected = "internal action 14 out of range: this environment has 14")]
    fn an_action_out_of_range_is_refused_not_read_from_another_pairs_row() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        small_env().act(InternalAction(14), &mut rng);
    }

    #[test]
    #[should_panic(expected = "the generator draws piles of another size")]
    fn a_generator_of_another_size_is_refused_instead_of_drawing_for_ever() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let four = PileGenerator::ClassUniform { n_blocks: 4 };
        let mut draw = PileDraw::default();
        small_env().draw_trial(&four, &mut rng, &mut draw, |_| 0);
    }

    #[test]
    fn the_compiled_world_steps_exactly_as_the_direct_simulation() {
        let paper = Goal::HoldGreen;
        assert!(agrees(4, Figure3Config::default(), paper, 1) > 10_000);
        assert!(agrees(3, Figure3Config::default(), paper, 2) > 10_000);
        let other = Figure3Config {
            scan_order: ScanOrder::RightToLeftBottomUp,
            start: StartBindings::Table,
            ..Figure3Config::default()
        };
        assert!(agrees(4, other, paper, 3) > 10_000);
        for goal in [Goal::GreenOnBlue, Goal::ClearGreenAndRed] {
            assert!(agrees(4, Figure3Config::default(), goal, 4) > 10_000);
        }
    }

    #[test]
    fn a_pile_code_decodes_to_its_canonical_scene() {
        for text in ["g", "rg b", "b r gr", "rgbr"] {
            let pile: Scene = text.parse().expect("a pile");
            let (canon, _) = pile.canonical();
            assert_eq!(decode_pile(pile_code(&pile)), canon, "{text}");
        }
        let mut held: Scene = "rg b".parse().expect("a pile");
        assert!(held.grasp(Object::Block(BlockId(2))), "blue is clear");
        let (canon, _) = held.canonical();
        assert_eq!(decode_pile(pile_code(&held)), canon);
        assert_eq!(decode_pile(pile_code(&held)).held(), Some(BlockId(2)));
    }

    #[test]
    fn the_four_block_task_has_the_analysis_pair_count() {
        // The world states are those of the consistency analysis's MDP (pile, hand, action
        // marker), each with the table and the 4 blocks as attention bindings.
        for goal in Goal::ALL {
            let w = CompiledWorld::build(4, Figure3::default(), goal, MAX_PAIRS).expect("small");
            let mdp = deictic_perception::marked::MarkedBlocks::for_goal(
                4,
                Figure3Config::default(),
                goal,
                5000.0,
            );
            assert_eq!(w.n_world_states(), mdp.n_states(), "{goal:?}");
            assert_eq!(w.n_pairs(), w.n_world_states() * 5);
            assert_eq!(w.n_starts(), mdp.starts().len());
        }
        let paper = CompiledWorld::build(4, Figure3::default(), Goal::HoldGreen, MAX_PAIRS);
        assert_eq!(paper.expect("small").n_starts(), 4 * 8 * 8);
        assert!(CompiledWorld::build(4, Figure3::default(), Goal::HoldGreen, 100).is_none());
    }

    #[test]
    fn only_small_fixed_size_piles_without_an_oracle_are_compiled() {
        let lion = crate::config::named("lion")
            .expect("named")
            .check()
            .expect("valid");
        assert_eq!(
            compilable(&lion),
            Some((4, Figure3Config::default(), Goal::HoldGreen))
        );
        let outliers = crate::config::named("lion-outliers")
            .expect("named")
            .check()
            .expect("valid");
        assert_eq!(compilable(&outliers), None);
        let chain = crate::config::named("chain-free")
            .expect("named")
            .check()
            .expect("valid");
        assert_eq!(compilable(&chain), None);
        assert!(with_direct(|| for_experiment(&lion)).is_none());
    }
}
