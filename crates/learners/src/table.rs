//! Tabular action values over (internal state, internal action), rows created on first visit with
//! the initial value (0 by default, our choice: docs/model.md section 9.4), and the greedy choices
//! over a range of actions with ties broken at random or by order.

use crate::params::TieBreak;
use deictic_perception::{InternalAction, InternalState};
use rand::Rng;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::hint::select_unpredictable;

/// A fast hasher for 32-bit internal-state keys (multiplicative, Fibonacci hashing). Not
/// collision-resistant against adversaries, which internal states are not.
#[derive(Default, Clone, Copy)]
pub struct StateHasher(u64);

impl Hasher for StateHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(5) ^ b as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
    fn write_u32(&mut self, n: u32) {
        self.0 = (n as u64 ^ 0x2545_F491).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}

/// Internal states below this value (the Figure 3 system's 20 bits) are indexed directly: two
/// array reads per lookup (a page directory, then a page) instead of a hash. Larger states go to a
/// hash map.
pub const DENSE_STATES: u32 = 1 << 20;

/// Numbers of internal states (`deictic_perception::Environment::observe_numbered`) below this
/// are kept beside the table, to find a state's row in one read; larger ones (an environment with
/// very many numbered states) are looked up by state.
pub const MAX_NUMBERED: u32 = 1 << 16;

/// log2 of the states per page of the direct index. Pages are allocated on first use, so a run
/// that sees a few hundred states zeroes tens of KiB, not the 4 MiB of one flat index. With 64
/// states per page, the 960 internal states of the 4-block task fill 173 pages (43 KiB) and the
/// directory takes 64 KiB: small enough for the allocator to reuse between runs instead of
/// mapping fresh pages (with 1024 per page, page faults were 10 % of a `deictic run lion`).
const PAGE_BITS: u32 = 6;
const PAGE_MASK: usize = (1 << PAGE_BITS) - 1;
/// Pages in the directory.
const DIRECTORY: usize = (DENSE_STATES >> PAGE_BITS) as usize;

/// Action values `Q(s, a)` for every internal state seen, `n_actions` per state.
///
/// # Panics
///
/// The accessors take actions (and ranges, and the length of `first_values`' `out`) below
/// `n_actions`: they are not checked for a state without a row, which reads as the initial value
/// whatever the action (and `max_over` of an empty range as the initial value too), but beyond
/// `n_actions` they panic on a state that has one (`max_over` of an empty range is then −∞).
///
/// # Example
///
/// ```
/// use deictic_learners::QTable;
/// use deictic_perception::{InternalAction, InternalState};
///
/// let mut q = QTable::new(3, 0.0);
/// let s = InternalState(5);
/// assert_eq!(q.row(s), None, "a state not seen has no row");
/// assert_eq!(q.get(s, InternalAction(1)), 0.0, "and reads as the initial value");
/// q.set(s, InternalAction(1), 4.5);
/// assert_eq!(q.row(s), Some(&[0.0, 4.5, 0.0][..]));
/// assert_eq!(q.max_over(s, 0..3), 4.5);
/// let mut first_two = [9.0; 2];
/// q.first_values(s, &mut first_two);
/// assert_eq!(first_two, [0.0, 4.5]);
/// q.first_values(InternalState(6), &mut first_two);
/// assert_eq!(first_two, [0.0, 0.0], "an unseen state reads as the initial value");
/// assert_eq!(q.n_states(), 1);
/// ```
#[derive(Clone, Debug)]
pub struct QTable {
    n_actions: usize,
    initial: f64,
    /// For states below [`DENSE_STATES`]: per page of `1 << PAGE_BITS` states, page + 1 in
    /// `pages`, or 0 if no state of the page has been seen (allocated on first use).
    directory: Box<[u32; DIRECTORY]>,
    /// Pages of the direct index: row + 1, or 0 if unseen.
    pages: Vec<u32>,
    rows: HashMap<u32, u32, BuildHasherDefault<StateHasher>>,
    values: Vec<f64>,
    n_rows: u32,
    /// Rows found by the environment's numbers ([`QTable::locate_numbered`]): per number, the
    /// state (high 32 bits) and its row + 1 (low 32 bits), or 0 if not yet known.
    numbered: Vec<u64>,
}

impl QTable {
    /// An empty table; unseen entries read as `initial`.
    pub fn new(n_actions: usize, initial: f64) -> Self {
        Self {
            n_actions,
            initial,
            directory: vec![0; DIRECTORY]
                .into_boxed_slice()
                .try_into()
                .expect("DIRECTORY entries"),
            pages: Vec::new(),
            rows: HashMap::default(),
            values: Vec::new(),
            n_rows: 0,
            numbered: Vec::new(),
        }
    }

    /// Number of actions per state.
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// Number of internal states with a row.
    pub fn n_states(&self) -> usize {
        self.n_rows as usize
    }

    #[inline(always)]
    fn find(&self, state: InternalState) -> Option<u32> {
        if state.0 < DENSE_STATES {
            let page = self.directory[(state.0 >> PAGE_BITS) as usize];
            if page == 0 {
                return None;
            }
            let slot = (page as usize - 1) << PAGE_BITS | (state.0 as usize & PAGE_MASK);
            match self.pages.get(slot) {
                Some(&r) if r > 0 => Some(r - 1),
                _ => None,
            }
        } else {
            self.rows.get(&state.0).copied()
        }
    }

    /// The row of `state`, created with the initial value if new.
    #[inline]
    pub fn row_mut(&mut self, state: InternalState) -> &mut [f64] {
        let row = match self.find(state) {
            Some(r) => r,
            None => self.insert(state),
        };
        self.slice_mut(row)
    }

    /// Adds a row for an unseen `state`, with the initial value; returns its index.
    fn insert(&mut self, state: InternalState) -> u32 {
        let r = self.n_rows;
        self.n_rows += 1;
        self.values
            .resize(self.values.len() + self.n_actions, self.initial);
        if state.0 < DENSE_STATES {
            let d = &mut self.directory[(state.0 >> PAGE_BITS) as usize];
            if *d == 0 {
                self.pages.resize(self.pages.len() + PAGE_MASK + 1, 0);
                *d = (self.pages.len() >> PAGE_BITS) as u32;
            }
            let slot = (*d as usize - 1) << PAGE_BITS | (state.0 as usize & PAGE_MASK);
            self.pages[slot] = r + 1;
        } else {
            self.rows.insert(state.0, r);
        }
        r
    }

    /// The values of row `row`.
    #[inline]
    fn slice(&self, row: u32) -> &[f64] {
        let start = row as usize * self.n_actions;
        &self.values[start..start + self.n_actions]
    }

    /// The values of row `row`, to change.
    #[inline]
    fn slice_mut(&mut self, row: u32) -> &mut [f64] {
        let start = row as usize * self.n_actions;
        &mut self.values[start..start + self.n_actions]
    }

    /// The row of `state`, if it has been seen. Always inlined (every decision reads rows).
    #[inline(always)]
    pub fn row(&self, state: InternalState) -> Option<&[f64]> {
        self.find(state).map(|r| self.slice(r))
    }

    /// The index of `state`'s row, if it has one: row indices count rows in the order they were
    /// created and never change, so a learner can keep statistics of its own beside the table's
    /// (variance subtraction's variances) at the same index.
    #[inline]
    pub(crate) fn row_index(&self, state: InternalState) -> Option<u32> {
        self.find(state)
    }

    /// The index of `state`'s row, created with the initial value if new.
    #[inline]
    pub(crate) fn row_index_mut(&mut self, state: InternalState) -> u32 {
        match self.find(state) {
            Some(r) => r,
            None => self.insert(state),
        }
    }

    /// The values of the row with index `row` ([`QTable::row_index`]), to change.
    #[inline]
    pub(crate) fn values_mut(&mut self, row: u32) -> &mut [f64] {
        self.slice_mut(row)
    }

    /// `state` with its row looked up once, for reading and updating it without a second lookup
    /// (the perceptual cycle's `s_c` and `s'`).
    #[inline]
    pub(crate) fn locate(&self, state: InternalState) -> Located {
        Located {
            state,
            row: self.find(state),
        }
    }

    /// `state` located as [`QTable::locate`] does, by `number`, the number the environment
    /// gives it ([`deictic_perception::Environment::observe_numbered`]), if it has one: the row
    /// kept at that number if it is `state`'s, else a lookup by state, whose row is then kept
    /// there. The number only shortens the lookup (one read instead of the direct index's two):
    /// the row found is always `state`'s own. Numbers from [`MAX_NUMBERED`] up are not kept.
    #[inline(always)]
    pub(crate) fn locate_numbered(
        &mut self,
        (state, number): (InternalState, Option<u32>),
    ) -> Located {
        let Some(n) = number.filter(|&n| n < MAX_NUMBERED) else {
            return self.locate(state);
        };
        if let Some(&kept) = self.numbered.get(n as usize) {
            if kept as u32 != 0 && (kept >> 32) as u32 == state.0 {
                return Located {
                    state,
                    row: Some(kept as u32 - 1),
                };
            }
        }
        let row = self.find(state);
        if let Some(r) = row {
            self.keep_numbered(n, state, r);
        }
        Located { state, row }
    }

    /// Keeps `row` as the row of `state` at number `n` ([`QTable::locate_numbered`]).
    #[cold]
    fn keep_numbered(&mut self, n: u32, state: InternalState, row: u32) {
        let n = n as usize;
        if self.numbered.len() <= n {
            self.numbered.resize(n + 1, 0);
        }
        self.numbered[n] = (state.0 as u64) << 32 | (row as u64 + 1);
    }

    /// The row of a located state, if it had one when located (or got one by
    /// [`QTable::update_located`] since).
    #[inline]
    pub(crate) fn located_row(&self, at: Located) -> Option<&[f64]> {
        at.row.map(|r| self.slice(r))
    }

    /// The row of a located state: the one it was located with or, if it had none then, a fresh
    /// lookup (a row may have been created since). For states kept beside the table a while, as
    /// the views of `S_t` are.
    #[inline(always)]
    pub(crate) fn row_at(&self, at: Located) -> Option<&[f64]> {
        self.row_index_at(at).map(|r| self.slice(r))
    }

    /// The index of a located state's row, as [`QTable::row_at`] finds it.
    #[inline(always)]
    pub(crate) fn row_index_at(&self, at: Located) -> Option<u32> {
        match at.row {
            Some(r) => Some(r),
            None => self.find(at.state),
        }
    }

    /// The index of a located state's row, as [`QTable::row_at`] finds it, created with the
    /// initial value if it has none.
    #[inline(always)]
    pub(crate) fn row_index_mut_at(&mut self, at: Located) -> u32 {
        match self.row_index_at(at) {
            Some(r) => r,
            None => self.insert(at.state),
        }
    }

    /// `Q(s, a)` of a located state ([`QTable::row_at`]); the initial value if unseen.
    #[inline(always)]
    pub(crate) fn get_at(&self, at: Located, action: InternalAction) -> f64 {
        self.row_at(at).map_or(self.initial, |r| r[action.index()])
    }

    /// `max_{a ∈ range} Q(s, a)` of a located state ([`QTable::row_at`]).
    #[inline(always)]
    pub(crate) fn max_at(&self, at: Located, range: std::ops::Range<usize>) -> f64 {
        self.row_at(at).map_or(self.initial, |r| max_of(&r[range]))
    }

    /// The value an unseen entry reads as.
    #[inline(always)]
    pub fn initial(&self) -> f64 {
        self.initial
    }

    /// `max_{a ∈ range} Q(s, a)` of a located state ([`QTable::max_over`] without the lookup).
    #[inline]
    pub(crate) fn located_max(&self, at: Located, range: std::ops::Range<usize>) -> f64 {
        self.located_row(at)
            .map_or(self.initial, |r| max_of(&r[range]))
    }

    /// The 1-step rule at a located state, `Q(s, a) += alpha·(target − Q(s, a))`, creating `s`'s
    /// row if it has none (and noting it in `at`). Always inlined into the perceptual cycle, which
    /// it otherwise stays a call from (docs/performance.md).
    #[inline(always)]
    pub(crate) fn update_located(
        &mut self,
        at: &mut Located,
        action: InternalAction,
        alpha: f64,
        target: f64,
    ) {
        let row = match at.row {
            Some(r) => r,
            None => {
                let r = match self.find(at.state) {
                    Some(r) => r,
                    None => self.insert(at.state),
                };
                at.row = Some(r);
                r
            }
        };
        let q = &mut self.slice_mut(row)[action.index()];
        *q += alpha * (target - *q);
    }

    /// The 1-step Q update of Figure 2, steps 4–5 (paper Section 2.2): the error
    /// `target − Q(x, a)`, then `Q(x, a) += alpha·error`, creating `x`'s row if it has none.
    /// Returns the error. Plain Q's update, and windowed Q's on a window's row.
    #[inline(always)]
    pub(crate) fn q_update(
        &mut self,
        state: InternalState,
        action: InternalAction,
        alpha: f64,
        target: f64,
    ) -> f64 {
        let q = &mut self.row_mut(state)[action.index()];
        let error = target - *q;
        *q += alpha * error;
        error
    }

    /// Writes the first `out.len()` values of `state`'s row into `out` (the overt actions' values,
    /// when the overt actions come first), or the initial value if `state` is unseen.
    #[inline]
    pub fn first_values(&self, state: InternalState, out: &mut [f64]) {
        match self.row(state) {
            Some(row) => out.copy_from_slice(&row[..out.len()]),
            None => out.fill(self.initial),
        }
    }

    /// `Q(s, a)`; the initial value if unseen.
    #[inline]
    pub fn get(&self, state: InternalState, action: InternalAction) -> f64 {
        self.row(state).map_or(self.initial, |r| r[action.index()])
    }

    /// Sets `Q(s, a)`.
    #[inline]
    pub fn set(&mut self, state: InternalState, action: InternalAction, value: f64) {
        self.row_mut(state)[action.index()] = value;
    }

    /// `max_{a ∈ range} Q(s, a)`.
    #[inline]
    pub fn max_over(&self, state: InternalState, range: std::ops::Range<usize>) -> f64 {
        match self.row(state) {
            Some(r) => max_of(&r[range]),
            None => self.initial,
        }
    }

    /// An action in `range` with maximal `Q(s, a)`, ties broken as `ties` says.
    #[inline]
    pub fn argmax<R: Rng + ?Sized>(
        &self,
        state: InternalState,
        range: std::ops::Range<usize>,
        ties: TieBreak,
        rng: &mut R,
    ) -> InternalAction {
        argmax_row(self.row(state), range, ties, rng)
    }

    /// Every (state, row) pair, sorted by state, for inspection and output.
    pub fn entries(&self) -> Vec<(InternalState, &[f64])> {
        let mut keys: Vec<(u32, u32)> = self.rows.iter().map(|(&k, &v)| (k, v)).collect();
        for (d, &page) in self.directory.iter().enumerate().filter(|(_, &p)| p > 0) {
            let slots = &self.pages[(page as usize - 1) << PAGE_BITS..][..PAGE_MASK + 1];
            keys.extend(
                slots
                    .iter()
                    .enumerate()
                    .filter(|(_, &r)| r > 0)
                    .map(|(k, &r)| ((d << PAGE_BITS | k) as u32, r - 1)),
            );
        }
        keys.sort_unstable();
        keys.into_iter()
            .map(|(k, row)| {
                let start = row as usize * self.n_actions;
                (
                    InternalState(k),
                    &self.values[start..start + self.n_actions],
                )
            })
            .collect()
    }
}

/// An action in `range` with maximal value in `row` (a row of a table, or `None` for an unseen
/// state, whose actions all have the initial value and tie), ties broken as `ties` says. Always
/// inlined: the perceptual cycle calls it once per perceptual action.
#[inline(always)]
pub fn argmax_row<R: Rng + ?Sized>(
    row: Option<&[f64]>,
    range: std::ops::Range<usize>,
    ties: TieBreak,
    rng: &mut R,
) -> InternalAction {
    let start = range.start;
    match row {
        Some(r) => InternalAction((start + argmax_slice(&r[range], ties, rng)) as u8),
        None => {
            let n = range.len();
            let k = match ties {
                TieBreak::Random | TieBreak::RandomOnce if n > 1 => rng.random_range(0..n),
                _ => 0,
            };
            InternalAction((start + k) as u8)
        }
    }
}

/// An internal state and its row in a [`QTable`], looked up once ([`QTable::locate`]). Row
/// indices stay valid for the table's life: rows are only ever added.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Located {
    /// The internal state.
    pub state: InternalState,
    /// Its row, if it had one when located or was given one by [`QTable::update_located`].
    row: Option<u32>,
}

impl Located {
    /// `state` with the row it was last seen with (`None`: it had none then).
    #[inline(always)]
    pub(crate) fn with_row(state: InternalState, row: Option<u32>) -> Self {
        Self { state, row }
    }

    /// The index of the located state's row ([`QTable::row_index`]), if it had one.
    #[inline]
    pub(crate) fn row_index(self) -> Option<u32> {
        self.row
    }

    /// `s_c ← s'` (Figure 7, Perceptual Cycle step 2v): `next`, located before this state's
    /// update, unless it is this same state, whose row the update may just have created.
    #[inline]
    pub(crate) fn moved_to(self, next: Located) -> Located {
        if next.state == self.state {
            self
        } else {
            next
        }
    }
}

/// The largest of `values` (−∞ for none). Action values are never NaN (parameters and rewards are
/// checked finite), so a plain comparison does, without `f64::max`'s NaN handling
/// (docs/performance.md).
#[inline]
pub fn max_of(values: &[f64]) -> f64 {
    max_of_iter(values.iter().copied())
}

/// The running maximum behind [`max_of`], over any sequence of values (−∞ for none), by the same
/// plain comparison: also the overt cycle's `V_E = max_{s ∈ S_t} V_I(s)` over the views.
#[inline(always)]
pub(crate) fn max_of_iter(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for v in values {
        if v > best {
            best = v;
        }
    }
    best
}

/// The running maximum of a scan, with the tie-break of the action choices: a larger value
/// replaces the best; an equal one, under [`TieBreak::Random`], replaces it with probability
/// 1/(number of equal maxima so far) (one draw per tie, so that each of the tied items ends up
/// chosen uniformly). Every argmax of the learners scans through this, so they draw alike.
#[derive(Clone, Copy)]
pub(crate) struct Argmax<T> {
    /// The best item so far.
    pub(crate) best: T,
    /// Its value.
    value: f64,
    /// How many items share that value so far.
    n_best: u32,
}

impl<T> Argmax<T> {
    /// Before any item: `default` with a value below every item (−∞, no tie yet).
    #[inline(always)]
    pub(crate) fn below_all(default: T) -> Self {
        Self {
            best: default,
            value: f64::NEG_INFINITY,
            n_best: 0,
        }
    }

    /// After a first item `item` of value `value`.
    #[inline(always)]
    pub(crate) fn starting_at(item: T, value: f64) -> Self {
        Self {
            best: item,
            value,
            n_best: 1,
        }
    }

    /// Offers the next item of the scan.
    #[inline(always)]
    pub(crate) fn offer<R: Rng + ?Sized>(
        &mut self,
        item: T,
        value: f64,
        ties: TieBreak,
        rng: &mut R,
    ) where
        T: Copy,
    {
        debug_assert_ne!(
            ties,
            TieBreak::RandomOnce,
            "a scan under RandomOnce uses TiedMax"
        );
        let beats = value > self.value;
        if !beats && value == self.value && ties == TieBreak::Random {
            self.n_best += 1;
            if rng.random_range(0..self.n_best) == 0 {
                self.best = item;
            }
            return;
        }
        // A larger value replaces the best without a branch: whether the next value is a new
        // maximum is as good as random in a scan of action values, so a branch on it is
        // mispredicted often (docs/performance.md, 2026-12-23).
        self.value = select_unpredictable(beats, value, self.value);
        self.best = select_unpredictable(beats, item, self.best);
        self.n_best = select_unpredictable(beats, 1, self.n_best);
    }
}

/// The running maximum of a scan under [`TieBreak::RandomOnce`]: the largest value, how many
/// items share it and the first of them, kept without branches. After the scan, [`TiedMax::draw`]
/// draws once if several items share the maximum, and the caller scans again for the drawn one.
#[derive(Clone, Copy)]
pub(crate) struct TiedMax<T> {
    /// The largest value so far.
    pub(crate) value: f64,
    /// How many items have it.
    count: usize,
    /// The first of them.
    pub(crate) first: T,
}

impl<T: Copy> TiedMax<T> {
    /// Before any item: `default` with a value below every item.
    #[inline(always)]
    pub(crate) fn below_all(default: T) -> Self {
        Self {
            value: f64::NEG_INFINITY,
            count: 0,
            first: default,
        }
    }

    /// Offers the next item of the scan.
    #[inline(always)]
    pub(crate) fn offer(&mut self, item: T, value: f64) {
        self.offer_many(item, value, 1);
    }

    /// Offers `n` items of the same value, `item` the first of them.
    #[inline(always)]
    pub(crate) fn offer_many(&mut self, item: T, value: f64, n: usize) {
        let beats = value > self.value;
        let ties = (value == self.value) as usize * n;
        self.count = select_unpredictable(beats, n, self.count + ties);
        self.first = select_unpredictable(beats, item, self.first);
        self.value = select_unpredictable(beats, value, self.value);
    }

    /// `None` if at most one item has the maximum (take [`TiedMax::first`]); else the one draw of
    /// the decision, `k` uniform over the items at the maximum in scan order.
    #[inline(always)]
    pub(crate) fn draw<R: Rng + ?Sized>(&self, rng: &mut R) -> Option<usize> {
        (self.count > 1).then(|| rng.random_range(0..self.count))
    }
}

/// The choice under [`TieBreak::RandomOnce`] among the `(item, value)` pairs of `scan` (called
/// twice, giving the same pairs each time): the maximum and how many pairs share it in one pass,
/// then, if several, one draw `k` and a second pass to the `k`-th of them. `default` if `scan` is
/// empty.
#[inline(always)]
pub(crate) fn drawn_once<T, I, R>(default: T, scan: impl Fn() -> I, rng: &mut R) -> T
where
    T: Copy,
    I: Iterator<Item = (T, f64)>,
    R: Rng + ?Sized,
{
    let mut best = TiedMax::below_all(default);
    for (item, value) in scan() {
        best.offer(item, value);
    }
    let Some(k) = best.draw(rng) else {
        return best.first;
    };
    scan()
        .filter(|&(_, value)| value == best.value)
        .nth(k)
        .expect("the draw is below the number of maxima")
        .0
}

/// Index of a maximal element; among equal maxima the first, or one uniformly at random (with a
/// draw per tie met in the scan, or with [`TieBreak::RandomOnce`] one draw if the maximum is
/// shared).
#[inline(always)]
pub fn argmax_slice<R: Rng + ?Sized>(values: &[f64], ties: TieBreak, rng: &mut R) -> usize {
    if ties == TieBreak::RandomOnce {
        return drawn_once(0, || values.iter().copied().enumerate(), rng);
    }
    let Some((&first, rest)) = values.split_first() else {
        return 0;
    };
    let mut best = Argmax::starting_at(0, first);
    for (i, &v) in rest.iter().enumerate() {
        best.offer(i + 1, v, ties, rng);
    }
    best.best
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn rows_start_at_the_initial_value_and_keep_writes() {
        let mut t = QTable::new(3, 7.0);
        assert_eq!(t.get(InternalState(5), InternalAction(1)), 7.0);
        t.set(InternalState(5), InternalAction(1), 2.0);
        t.set(InternalState(9), InternalAction(0), 1.0);
        assert_eq!(t.row(InternalState(5)).unwrap(), &[7.0, 2.0, 7.0]);
        assert_eq!(t.get(InternalState(9), InternalAction(0)), 1.0);
        assert_eq!(t.n_states(), 2);
        // States beyond the dense range use the hash map, with the same behaviour.
        let big = InternalState(DENSE_STATES + 7);
        assert_eq!(t.get(big, InternalAction(2)), 7.0);
        t.set(big, InternalAction(2), -1.0);
        assert_eq!(t.row(big).unwrap(), &[7.0, 7.0, -1.0]);
        assert_eq!(t.n_states(), 3);
        let states: Vec<u32> = t.entries().iter().map(|(s, _)| s.0).collect();
        assert_eq!(states, vec![5, 9, DENSE_STATES + 7]);
        assert_eq!(t.max_over(InternalState(5), 1..3), 7.0);
        assert_eq!(t.max_over(InternalState(5), 1..2), 2.0);
    }

    #[test]
    fn a_state_located_by_its_number_has_its_own_row_whatever_the_number() {
        let mut t = QTable::new(2, 0.0);
        let (a, b) = (InternalState(5), InternalState(DENSE_STATES + 9));
        t.set(a, InternalAction(0), 1.0);
        t.set(b, InternalAction(0), 2.0);
        let value = |t: &QTable, at: Located| t.located_row(at).map(|r| r[0]);
        // Unseen states have no row, by number or not, and nothing is kept for them.
        let unseen = t.locate_numbered((InternalState(6), Some(0)));
        assert_eq!(unseen.row_index(), None);
        for _ in 0..2 {
            // First looked up by state and kept at the number, then found there.
            let at = t.locate_numbered((a, Some(0)));
            assert_eq!((at, value(&t, at)), (t.locate(a), Some(1.0)));
        }
        assert_eq!(
            t.numbered[0],
            (a.0 as u64) << 32 | 1,
            "row 0 of state 5, kept"
        );
        // A number the table holds for another state: the lookup is by state, and the number
        // now keeps the new state's row.
        let at = t.locate_numbered((b, Some(0)));
        assert_eq!((at, value(&t, at)), (t.locate(b), Some(2.0)));
        let at = t.locate_numbered((a, Some(0)));
        assert_eq!((at, value(&t, at)), (t.locate(a), Some(1.0)));
        // No number, or one too large to keep: by state.
        for number in [None, Some(MAX_NUMBERED), Some(u32::MAX)] {
            assert_eq!(t.locate_numbered((b, number)), t.locate(b));
        }
        assert_eq!(
            t.numbered.len(),
            1,
            "only the numbers below MAX_NUMBERED are kept"
        );
        assert_eq!(t.n_states(), 2, "locating creates no row");
    }

    #[test]
    fn states_on_many_pages_of_the_direct_index_keep_their_own_rows() {
        let states = [
            DENSE_STATES - 1,
            0,
            1023,
            1024,
            1025,
            1 << 19,
            DENSE_STATES + 1,
            2047,
        ];
        let mut t = QTable::new(2, 0.5);
        for (i, &s) in states.iter().enumerate() {
            t.set(InternalState(s), InternalAction(1), i as f64);
        }
        assert_eq!(t.n_states(), states.len());
        for (i, &s) in states.iter().enumerate() {
            assert_eq!(
                t.row(InternalState(s)).unwrap(),
                &[0.5, i as f64],
                "state {s}"
            );
        }
        for unseen in [1, 1022, 1026, 3000, DENSE_STATES - 2, DENSE_STATES + 2] {
            assert!(t.row(InternalState(unseen)).is_none(), "state {unseen}");
        }
        let mut sorted = states.to_vec();
        sorted.sort_unstable();
        let listed: Vec<u32> = t.entries().iter().map(|(s, _)| s.0).collect();
        assert_eq!(listed, sorted);
    }

    #[test]
    fn argmax_breaks_ties_uniformly_or_by_order() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let v = [1.0, 3.0, 3.0, 0.0, 3.0];
        assert_eq!(argmax_slice(&v, TieBreak::First, &mut rng), 1);
        for ties in [TieBreak::Random, TieBreak::RandomOnce] {
            let mut counts = [0; 5];
            for _ in 0..3000 {
                counts[argmax_slice(&v, ties, &mut rng)] += 1;
            }
            assert_eq!(counts[0] + counts[3], 0, "{ties:?}");
            for i in [1, 2, 4] {
                assert!((850..1150).contains(&counts[i]), "{ties:?}: {counts:?}");
            }
        }
    }

    #[test]
    fn random_once_draws_once_and_only_at_a_tied_maximum() {
        use rand::RngCore;
        let rng = rand_pcg::Pcg64Mcg::seed_from_u64(2);
        // How many 64-bit outputs `pick` takes from the generator.
        let draws = |pick: &dyn Fn(&mut rand_pcg::Pcg64Mcg) -> usize| {
            let mut used = rng.clone();
            let _ = pick(&mut used);
            let mut fresh = rng.clone();
            (0..4)
                .find(|_| {
                    let same = fresh.clone().next_u64() == used.clone().next_u64();
                    fresh.next_u64();
                    same
                })
                .expect("at most a few draws")
        };
        // A unique maximum after ties at the running maximum (1.0, 1.0): no draw at all, where
        // `Random` draws at the running tie.
        let v = [1.0, 1.0, 5.0, 2.0];
        assert_eq!(draws(&|r| argmax_slice(&v, TieBreak::RandomOnce, r)), 0);
        assert_eq!(argmax_slice(&v, TieBreak::RandomOnce, &mut rng.clone()), 2);
        assert_eq!(draws(&|r| argmax_slice(&v, TieBreak::Random, r)), 1);
        // Three maxima: one draw, where `Random` draws at each of the two later ones.
        let w = [4.0, 0.0, 4.0, 4.0];
        assert_eq!(draws(&|r| argmax_slice(&w, TieBreak::RandomOnce, r)), 1);
        assert_eq!(draws(&|r| argmax_slice(&w, TieBreak::Random, r)), 2);
    }
}
