//! A blocks-world state (a [`Scene`]): colored blocks in stacks on a table and a hand holding at most
//! one block, with the grasp and place operations of paper Section 2.3 / Figure 3 ("the action
//! works if the robot's hand is empty and the marked object has a clear top", "place ... if the
//! robot is holding a block and the target object has a clear top").

use serde::{Deserialize, Serialize};
use std::fmt;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

/// A block's color. The paper's blocks are red, green or blue.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Color {
    /// Red.
    Red,
    /// Green: the block the agent must pick up.
    Green,
    /// Blue.
    Blue,
}

impl Color {
    /// All colors, in the order red, green, blue.
    pub const ALL: [Color; 3] = [Color::Red, Color::Green, Color::Blue];

    /// The letter used in pile notation: `r`, `g` or `b`.
    pub fn letter(self) -> char {
        match self {
            Color::Red => 'r',
            Color::Green => 'g',
            Color::Blue => 'b',
        }
    }

    /// The color written by `letter`, if any.
    pub fn from_letter(letter: char) -> Option<Color> {
        match letter {
            'r' => Some(Color::Red),
            'g' => Some(Color::Green),
            'b' => Some(Color::Blue),
            _ => None,
        }
    }
}

/// The identity of a block within one scene: an index into its color list.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BlockId(pub u16);

/// Something a marker can be bound to: a block, or the table (always clear, never moved).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Object {
    /// The table.
    Table,
    /// A block.
    Block(BlockId),
}

/// Difficulty class of a world state: how many blocks are above the green block (paper Section 5:
/// easy, intermediate, difficult, very/most difficult).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum DifficultyClass {
    /// The green block is clear.
    Easy,
    /// One block on the green block.
    Intermediate,
    /// Two blocks on the green block.
    Difficult,
    /// Three or more blocks on the green block.
    MostDifficult,
}

impl DifficultyClass {
    /// All classes, easiest first.
    pub const ALL: [DifficultyClass; 4] = [
        DifficultyClass::Easy,
        DifficultyClass::Intermediate,
        DifficultyClass::Difficult,
        DifficultyClass::MostDifficult,
    ];

    /// The class of a green block with `blocks_above` blocks on it.
    pub fn from_blocks_above(blocks_above: usize) -> Self {
        match blocks_above {
            0 => DifficultyClass::Easy,
            1 => DifficultyClass::Intermediate,
            2 => DifficultyClass::Difficult,
            _ => DifficultyClass::MostDifficult,
        }
    }

    /// 0 (easy) to 3 (most difficult).
    pub fn index(self) -> usize {
        self as usize
    }

    /// The class of index `index` (the inverse of [`DifficultyClass::index`]); `None` above 3.
    pub fn from_index(index: usize) -> Option<Self> {
        Self::ALL.get(index).copied()
    }

    /// A short lowercase name: `easy`, `intermediate`, `difficult`, `most_difficult`.
    pub const fn name(self) -> &'static str {
        match self {
            DifficultyClass::Easy => "easy",
            DifficultyClass::Intermediate => "intermediate",
            DifficultyClass::Difficult => "difficult",
            DifficultyClass::MostDifficult => "most_difficult",
        }
    }
}

/// A world state: blocks (by identity, with colors), stacks on the table, and the hand.
///
/// **Invariants** (checked in [`Scene::new`], kept by every operation): every block is in exactly
/// one place (one stack position or the hand); no stack is empty. Stacks are listed left to right,
/// each bottom to top. The colors never change, so they are shared between clones; each block's
/// position is cached so that [`Scene::position`] is O(1).
///
/// # Example
///
/// Scenes are usually written in the pile notation ([`crate::parse_pile`]): `"gr b"` is a green
/// block with a red one on it, and a blue block alone.
///
/// ```
/// use deictic_blocks::{BlockId, Color, DifficultyClass, Object, Scene};
///
/// let mut scene: Scene = "gr b".parse().unwrap();
/// assert_eq!(scene.n_blocks(), 3);
/// assert_eq!(scene.color(BlockId(1)), Color::Red);
/// let green = scene.green_block().unwrap();
/// assert_eq!(scene.blocks_above(green), 1);
/// assert_eq!(scene.difficulty_class(), Some(DifficultyClass::from_blocks_above(1)));
/// assert!(!scene.grasp(Object::Block(green)), "the red block is on it");
/// assert!(scene.grasp(Object::Block(BlockId(1))));
/// assert_eq!(scene.to_string(), "g b hand:r");
/// ```
#[derive(Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Scene {
    colors: Arc<[Color]>,
    stacks: Vec<Vec<BlockId>>,
    held: Option<BlockId>,
    /// Per block: (stack, height), or `HELD` for the held block. Derived from `stacks`.
    positions: Vec<(u16, u16)>,
    /// Bit `c` set if a block of color `c` exists (colors never change).
    present: u8,
    /// The green block if there is exactly one, else `NO_GREEN` (colors never change).
    green: u16,
}

/// The derived color caches of a scene with blocks of `colors`: the bit set of the colors present,
/// and the green block if there is exactly one (else `NO_GREEN`).
fn color_summary(colors: &[Color]) -> (u8, u16) {
    let present = colors.iter().fold(0u8, |m, &c| m | 1 << c as u8);
    let mut greens = colors
        .iter()
        .enumerate()
        .filter(|(_, &c)| c == Color::Green)
        .map(|(i, _)| i);
    let green = match (greens.next(), greens.next()) {
        (Some(i), None) => i as u16,
        _ => NO_GREEN,
    };
    (present, green)
}

/// `clone_from` copies into the scene's own stacks and position cache, reusing their allocations
/// (a search that steps many successors in one scratch scene allocates only for the new ones).
impl Clone for Scene {
    fn clone(&self) -> Self {
        Self {
            colors: Arc::clone(&self.colors),
            stacks: self.stacks.clone(),
            held: self.held,
            positions: self.positions.clone(),
            present: self.present,
            green: self.green,
        }
    }

    fn clone_from(&mut self, source: &Self) {
        if !Arc::ptr_eq(&self.colors, &source.colors) {
            self.colors = Arc::clone(&source.colors);
        }
        self.stacks.clone_from(&source.stacks);
        self.held = source.held;
        self.positions.clone_from(&source.positions);
        self.present = source.present;
        self.green = source.green;
    }
}

/// Hashes what makes the scene (its colors, stacks and held block) and not the caches derived from
/// them (`positions`, `present`, `green`): equal scenes hash alike, at a fraction of the derived
/// hash's cost (the search and analysis maps hash a scene per lookup).
impl Hash for Scene {
    fn hash<H: Hasher>(&self, state: &mut H) {
        state.write_usize(self.colors.len());
        for &c in self.colors.iter() {
            state.write_u8(c as u8);
        }
        state.write_usize(self.stacks.len());
        for stack in &self.stacks {
            state.write_usize(stack.len());
            for b in stack {
                state.write_u16(b.0);
            }
        }
        state.write_u16(self.held.map_or(u16::MAX, |b| b.0));
    }
}

/// The cached green block of a scene without exactly one green block.
const NO_GREEN: u16 = u16::MAX;

/// The cached position of the held block.
const HELD: (u16, u16) = (u16::MAX, u16::MAX);

/// Why a list of stacks is not a valid scene.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SceneError {
    /// A stack has no blocks.
    #[error("stack {0} is empty")]
    EmptyStack(usize),
    /// A block id is out of range or appears twice.
    #[error("block {0} is missing, out of range or placed twice")]
    BadBlock(u16),
    /// More blocks than a scene can index.
    #[error("too many blocks: {0} (at most 65535)")]
    TooManyBlocks(usize),
}

impl Scene {
    /// A scene from block colors (indexed by [`BlockId`]), stacks (left to right, bottom to top) and
    /// the held block. Every block must appear exactly once.
    pub fn new(
        colors: Vec<Color>,
        stacks: Vec<Vec<BlockId>>,
        held: Option<BlockId>,
    ) -> Result<Self, SceneError> {
        if colors.len() > u16::MAX as usize {
            return Err(SceneError::TooManyBlocks(colors.len()));
        }
        let mut seen = vec![false; colors.len()];
        for (i, stack) in stacks.iter().enumerate() {
            if stack.is_empty() {
                return Err(SceneError::EmptyStack(i));
            }
        }
        for &BlockId(b) in stacks.iter().flatten().chain(held.iter()) {
            match seen.get_mut(b as usize) {
                Some(s) if !*s => *s = true,
                _ => return Err(SceneError::BadBlock(b)),
            }
        }
        if let Some(missing) = seen.iter().position(|s| !s) {
            return Err(SceneError::BadBlock(missing as u16));
        }
        let (present, green) = color_summary(&colors);
        let mut scene = Self {
            colors: colors.into(),
            stacks,
            held,
            positions: Vec::new(),
            present,
            green,
        };
        scene.positions = vec![HELD; scene.colors.len()];
        scene.reindex_from(0);
        Ok(scene)
    }

    /// The scene's stacks, taken out for a generator to fill ([`Scene::refill`] puts a pile back);
    /// the scene has no stacks until then.
    pub(crate) fn take_stacks(&mut self) -> Vec<Vec<BlockId>> {
        std::mem::take(&mut self.stacks)
    }

    /// Makes this scene the pile of `colors` with the first `n_stacks` of `stacks`, the hand
    /// empty: what `Scene::new(colors, stacks[..n_stacks], None)` gives for a valid pile, in this
    /// scene's own buffers (its colors too, if no other scene shares them and the count is the
    /// same). For generated piles, which are valid by construction (checked in debug builds).
    pub(crate) fn refill(
        &mut self,
        colors: &[Color],
        mut stacks: Vec<Vec<BlockId>>,
        n_stacks: usize,
    ) {
        stacks.truncate(n_stacks);
        self.stacks = stacks;
        self.held = None;
        match Arc::get_mut(&mut self.colors) {
            Some(own) if own.len() == colors.len() => own.copy_from_slice(colors),
            _ => self.colors = colors.into(),
        }
        (self.present, self.green) = color_summary(colors);
        self.positions.clear();
        self.positions.resize(colors.len(), HELD);
        self.reindex_from(0);
        debug_assert_eq!(
            Scene::new(colors.to_vec(), self.stacks.clone(), None).as_ref(),
            Ok(&*self),
            "a refilled scene is the valid pile of its parts"
        );
    }

    /// Recomputes the cached positions of the blocks in stacks `first..`.
    fn reindex_from(&mut self, first: usize) {
        for (i, stack) in self.stacks.iter().enumerate().skip(first) {
            for (h, b) in stack.iter().enumerate() {
                self.positions[b.0 as usize] = (i as u16, h as u16);
            }
        }
    }

    /// The same scene with block ids in reading order (stack by stack, bottom to top, the held
    /// block last), and the new id of each old id (`new_id[old]`). Two scenes that differ only in
    /// which same-colored block is which have the same canonical scene; the exact analyses use it
    /// as the world state.
    ///
    /// ```
    /// use deictic_blocks::{BlockId, Color, Scene};
    /// // Block 0 (red) on block 1 (green): reading order puts green first.
    /// let scene = Scene::new(vec![Color::Red, Color::Green], vec![vec![BlockId(1), BlockId(0)]], None)
    ///     .unwrap();
    /// let (canonical, new_id) = scene.canonical();
    /// assert_eq!(new_id, [1, 0]);
    /// assert_eq!(canonical.color(BlockId(0)), Color::Green);
    /// ```
    pub fn canonical(&self) -> (Scene, Vec<u16>) {
        let mut order: Vec<BlockId> = self.stacks().iter().flatten().copied().collect();
        order.extend(self.held());
        let mut new_id = vec![0u16; self.n_blocks()];
        for (k, b) in order.iter().enumerate() {
            new_id[b.0 as usize] = k as u16;
        }
        let colors = order.iter().map(|&b| self.color(b)).collect();
        let stacks = self
            .stacks()
            .iter()
            .map(|s| s.iter().map(|b| BlockId(new_id[b.0 as usize])).collect())
            .collect();
        let held = self.held().map(|b| BlockId(new_id[b.0 as usize]));
        let scene = Scene::new(colors, stacks, held).expect("relabelling keeps a scene valid");
        (scene, new_id)
    }

    /// The pile as bytes, the same for every labelling of its blocks (like the pile notation):
    /// colors stack by stack (bottom to top, `1 + color`), stacks separated by 0, the held
    /// block's color after a 255. A key for memos of values that depend on the pile alone.
    ///
    /// ```
    /// use deictic_blocks::Scene;
    /// let a: Scene = "gr b".parse().unwrap();
    /// assert_eq!(a.pile_key(), a.canonical().0.pile_key());
    /// assert_ne!(a.pile_key(), "g rb".parse::<Scene>().unwrap().pile_key());
    /// ```
    pub fn pile_key(&self) -> Vec<u8> {
        self.pile_key_without(|_| false)
    }

    /// The [`Scene::pile_key`] of this pile with the stacks `s` for which `removed(s)` holds
    /// taken away (stacks counted from the left, from 0), without building that pile.
    ///
    /// ```
    /// use deictic_blocks::Scene;
    /// let a: Scene = "gr b r".parse().unwrap();
    /// assert_eq!(a.pile_key_without(|s| s == 1), "gr r".parse::<Scene>().unwrap().pile_key());
    /// ```
    pub fn pile_key_without(&self, removed: impl Fn(usize) -> bool) -> Vec<u8> {
        let mut key = Vec::with_capacity(self.n_blocks() + self.stacks.len() + 2);
        for (s, stack) in self.stacks.iter().enumerate() {
            if removed(s) {
                continue;
            }
            key.extend(stack.iter().map(|&b| 1 + self.color(b) as u8));
            key.push(0);
        }
        if let Some(h) = self.held {
            key.push(255);
            key.push(1 + self.color(h) as u8);
        }
        key
    }

    /// The stacks of this pile (not its held block) without the stacks `s` for which `removed(s)`
    /// holds (counted from the left, from 0), block ids in reading order
    /// ([`Scene::from_color_stacks`]). With the hand empty, its [`Scene::pile_key`] is
    /// [`Scene::pile_key_without`]`(removed)`.
    ///
    /// ```
    /// use deictic_blocks::Scene;
    /// let a: Scene = "gr b r".parse().unwrap();
    /// assert_eq!(a.without_stacks(|s| s == 1), "gr r".parse().unwrap());
    /// ```
    pub fn without_stacks(&self, removed: impl Fn(usize) -> bool) -> Scene {
        let color_stacks: Vec<Vec<Color>> = self
            .stacks
            .iter()
            .enumerate()
            .filter(|&(s, _)| !removed(s))
            .map(|(_, stack)| stack.iter().map(|&b| self.color(b)).collect())
            .collect();
        Scene::from_color_stacks(&color_stacks).expect("a sub-pile of a valid pile is valid")
    }

    /// A scene built from stacks of colors (left to right, bottom to top), hand empty. Block ids are
    /// given in reading order: stack by stack, bottom to top.
    pub fn from_color_stacks(stacks: &[Vec<Color>]) -> Result<Self, SceneError> {
        let mut colors = Vec::new();
        let mut id_stacks = Vec::new();
        for stack in stacks {
            let mut ids = Vec::with_capacity(stack.len());
            for &c in stack {
                ids.push(BlockId(colors.len() as u16));
                colors.push(c);
            }
            id_stacks.push(ids);
        }
        Self::new(colors, id_stacks, None)
    }

    /// Number of blocks, held block included.
    #[inline]
    pub fn n_blocks(&self) -> usize {
        self.colors.len()
    }

    /// Every block's color, indexed by block id.
    #[inline]
    pub fn colors(&self) -> &[Color] {
        &self.colors
    }

    /// Whether some block of the scene (held or not) has color `color`.
    #[inline]
    pub fn has_color(&self, color: Color) -> bool {
        self.present >> color as u8 & 1 == 1
    }

    /// The color of a block.
    ///
    /// # Panics
    /// If `block` is not a block of this scene (`block.0 >= n_blocks()`), unlike
    /// [`Scene::position`], [`Scene::is_clear`], [`Scene::blocks_above`] and [`Scene::grasp`],
    /// which answer `None`, `false`, 0 and `false` for it. `colors().get(block.0 as usize)` is the
    /// checked form.
    #[inline]
    pub fn color(&self, block: BlockId) -> Color {
        self.colors[block.0 as usize]
    }

    /// The stacks, left to right, each bottom to top.
    #[inline]
    pub fn stacks(&self) -> &[Vec<BlockId>] {
        &self.stacks
    }

    /// The block in the hand, if any.
    #[inline]
    pub fn held(&self) -> Option<BlockId> {
        self.held
    }

    /// Where a block is: `Some((stack index, height))` with height 0 on the table, or `None` if held
    /// (or not a block of this scene).
    #[inline]
    pub fn position(&self, block: BlockId) -> Option<(usize, usize)> {
        match self.positions.get(block.0 as usize) {
            Some(&p) if p != HELD => Some((p.0 as usize, p.1 as usize)),
            _ => None,
        }
    }

    /// Whether `object` can take a block on top of it: the table always; a block if it is on top of
    /// its stack. The held block is not clear (nothing can be put on it).
    #[inline]
    pub fn is_clear(&self, object: Object) -> bool {
        match object {
            Object::Table => true,
            Object::Block(b) => self
                .position(b)
                .is_some_and(|(i, h)| h + 1 == self.stacks[i].len()),
        }
    }

    /// The index of the stack whose top block is `block`, if it is a clear block on the table.
    #[inline]
    fn clear_stack(&self, block: BlockId) -> Option<usize> {
        self.position(block)
            .filter(|&(i, h)| h + 1 == self.stacks[i].len())
            .map(|(i, _)| i)
    }

    /// How many blocks are stacked on `block` (0 for the held block).
    #[inline]
    pub fn blocks_above(&self, block: BlockId) -> usize {
        match self.position(block) {
            Some((i, h)) => self.stacks[i].len() - h - 1,
            None => 0,
        }
    }

    /// The green block, if the scene has exactly one.
    #[inline]
    pub fn green_block(&self) -> Option<BlockId> {
        (self.green != NO_GREEN).then_some(BlockId(self.green))
    }

    /// Whether the hand holds a green block: the goal of the paper's task.
    #[inline]
    pub fn holds_green(&self) -> bool {
        self.held.is_some_and(|b| self.color(b) == Color::Green)
    }

    /// The difficulty class (blocks above the green block), or `None` if the scene has no single
    /// green block or the green block is held.
    #[inline]
    pub fn difficulty_class(&self) -> Option<DifficultyClass> {
        let green = self.green_block()?;
        self.position(green)?;
        Some(DifficultyClass::from_blocks_above(self.blocks_above(green)))
    }

    /// Picks up `object` if the hand is empty and it is a clear block. Returns whether it worked;
    /// on failure the scene is unchanged.
    pub fn grasp(&mut self, object: Object) -> bool {
        let Object::Block(b) = object else {
            return false;
        };
        if self.held.is_some() {
            return false;
        }
        let Some(i) = self.clear_stack(b) else {
            return false;
        };
        self.stacks[i].pop();
        if self.stacks[i].is_empty() {
            self.stacks.remove(i);
            self.reindex_from(i);
        }
        self.held = Some(b);
        self.positions[b.0 as usize] = HELD;
        true
    }

    /// Puts the held block on `object` if it is clear: on a block, on top of its stack; on the
    /// table, as a new stack at the right end. Returns whether it worked; on failure the scene is
    /// unchanged (it fails with an empty hand, on a covered block, and on the held block itself).
    pub fn place(&mut self, object: Object) -> bool {
        let Some(h) = self.held else {
            return false;
        };
        match object {
            Object::Table => {
                self.positions[h.0 as usize] = (self.stacks.len() as u16, 0);
                self.stacks.push(vec![h]);
            }
            Object::Block(b) => {
                let Some(i) = self.clear_stack(b) else {
                    return false;
                };
                self.positions[h.0 as usize] = (i as u16, self.stacks[i].len() as u16);
                self.stacks[i].push(h);
            }
        }
        self.held = None;
        true
    }
}

impl Scene {
    /// The stack `stack` tips over to the right (the Section 6.1 failure "the stack of blocks tips
    /// over"; docs/model.md, "Quasi-deterministic worlds"): its bottom block stays where it is and
    /// the block at height h lands h places to its right, as a stack of its own. Stacks are listed
    /// left to right, so stack `stack` = `[b0, b1, …, bk]` (bottom to top) becomes the `k + 1`
    /// stacks `[b0] [b1] … [bk]` at indices `stack..=stack + k`, and every stack that was right of
    /// it moves k places further right. The hand is untouched. Returns whether anything moved
    /// (false for a single-block stack or an index past the last stack).
    ///
    /// ```
    /// use deictic_blocks::Scene;
    ///
    /// let mut scene: Scene = "r gbr b".parse().unwrap();
    /// assert!(scene.tip_over(1));
    /// assert_eq!(scene.to_string(), "r g b r b");
    /// ```
    pub fn tip_over(&mut self, stack: usize) -> bool {
        let Some(blocks) = self.stacks.get(stack).filter(|s| s.len() > 1) else {
            return false;
        };
        let singles: Vec<Vec<BlockId>> = blocks.iter().map(|&b| vec![b]).collect();
        self.stacks.splice(stack..=stack, singles);
        self.reindex_from(stack);
        true
    }
}

impl fmt::Display for Scene {
    /// Pile notation: stacks separated by spaces, each bottom to top; a held block is shown after
    /// `hand:`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, stack) in self.stacks.iter().enumerate() {
            if i > 0 {
                f.write_str(" ")?;
            }
            for &b in stack {
                write!(f, "{}", self.color(b).letter())?;
            }
        }
        if let Some(h) = self.held {
            if !self.stacks.is_empty() {
                f.write_str(" ")?;
            }
            write!(f, "hand:{}", self.color(h).letter())?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hash reads the colors, stacks and held block only, so a scene reached by moves (ids in
    /// reading order again) hashes as the same scene parsed; scenes that differ in any of the three hash apart here.
    #[test]
    fn equal_scenes_hash_alike_and_these_different_ones_apart() {
        use std::hash::BuildHasher;
        let hash = |s: &Scene| {
            let fx = std::hash::BuildHasherDefault::<deictic_mdp::hash::FxHasher>::default();
            fx.hash_one(s)
        };
        let mut moved: Scene = "gr b".parse().unwrap();
        assert!(moved.grasp(Object::Block(BlockId(1))));
        assert!(moved.place(Object::Block(BlockId(2))));
        let moved = moved.canonical().0;
        let parsed: Scene = "g br".parse().unwrap();
        assert_eq!(moved, parsed);
        assert_eq!(hash(&moved), hash(&parsed));
        let others: Vec<Scene> = ["g rb", "gr b", "b g hand:r", "g b hand:r", "gbr"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        for (i, a) in others.iter().enumerate() {
            assert_ne!(hash(a), hash(&parsed), "{a}");
            for b in &others[i + 1..] {
                assert_ne!(hash(a), hash(b), "{a} and {b}");
            }
        }
    }

    fn scene(s: &str) -> Scene {
        s.parse().unwrap()
    }

    #[test]
    fn grasp_and_place_follow_the_clear_top_rules() {
        let mut s = scene("gr b");
        // Covered green cannot be grasped; the table cannot be grasped.
        assert!(!s.grasp(Object::Block(BlockId(0))));
        assert!(!s.grasp(Object::Table));
        assert!(!s.place(Object::Table), "nothing held");
        assert!(s.grasp(Object::Block(BlockId(1))));
        assert_eq!(s.held(), Some(BlockId(1)));
        assert!(!s.grasp(Object::Block(BlockId(0))), "hand is full");
        assert!(
            !s.place(Object::Block(BlockId(1))),
            "cannot place on itself"
        );
        assert!(s.place(Object::Table));
        assert_eq!(s.to_string(), "g b r");
        assert!(s.grasp(Object::Block(BlockId(2))));
        assert_eq!(s.to_string(), "g r hand:b");
        assert!(s.place(Object::Block(BlockId(0))));
        assert_eq!(s.to_string(), "gb r");
        assert_eq!(s.difficulty_class(), Some(DifficultyClass::Intermediate));
    }

    #[test]
    fn classes_count_blocks_above_green() {
        assert_eq!(
            scene("g r b").difficulty_class(),
            Some(DifficultyClass::Easy)
        );
        assert_eq!(
            scene("rgbb").difficulty_class(),
            Some(DifficultyClass::Difficult)
        );
        assert_eq!(
            scene("grrrrb").difficulty_class(),
            Some(DifficultyClass::MostDifficult)
        );
        let mut s = scene("g");
        assert!(s.grasp(Object::Block(BlockId(0))));
        assert!(s.holds_green());
        assert_eq!(s.difficulty_class(), None);
    }

    #[test]
    fn a_tipped_stack_lands_to_its_right_block_by_block() {
        // Stack 1 is g (bottom), b, r (top); stack 2 is one blue block.
        let mut s = scene("r gbr b");
        assert!(s.tip_over(1));
        assert_eq!(s.to_string(), "r g b r b");
        // Every block's cached position follows: green at (1, 0), the old top at (3, 0), the
        // stack that was right of it at (4, 0).
        assert_eq!(s.position(BlockId(1)), Some((1, 0)));
        assert_eq!(s.position(BlockId(2)), Some((2, 0)));
        assert_eq!(s.position(BlockId(3)), Some((3, 0)));
        assert_eq!(s.position(BlockId(4)), Some((4, 0)));
        assert_eq!(s.difficulty_class(), Some(DifficultyClass::Easy));
        // Nothing to tip: a single block, a stack index past the end; the hand is kept.
        let mut s = scene("rg b hand:r");
        let before = s.clone();
        assert!(!s.tip_over(1));
        assert!(!s.tip_over(2));
        assert_eq!(s, before);
        assert!(s.tip_over(0));
        assert_eq!(s.to_string(), "r g b hand:r");
        assert_eq!(s.held(), Some(BlockId(3)));
        // The result is a valid scene: rebuilding it from its parts gives the same scene.
        let rebuilt = Scene::new(s.colors().to_vec(), s.stacks().to_vec(), s.held()).unwrap();
        assert_eq!(rebuilt, s);
    }

    #[test]
    #[should_panic(expected = "index out of bounds")]
    fn the_color_of_a_block_not_in_the_scene_panics() {
        let s = scene("gr b");
        assert_eq!(s.position(BlockId(3)), None);
        assert_eq!(s.colors().get(3), None);
        s.color(BlockId(3));
    }

    #[test]
    fn bad_scenes_are_refused() {
        assert_eq!(
            Scene::new(vec![Color::Red], vec![vec![]], None),
            Err(SceneError::EmptyStack(0))
        );
        assert_eq!(
            Scene::new(vec![Color::Red], vec![vec![BlockId(0)]], Some(BlockId(0))),
            Err(SceneError::BadBlock(0))
        );
        assert_eq!(
            Scene::new(vec![Color::Red, Color::Red], vec![vec![BlockId(0)]], None),
            Err(SceneError::BadBlock(1))
        );
    }
}
