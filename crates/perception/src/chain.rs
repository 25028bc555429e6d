//! Fixed perception for the chain task (paper Section 3, Figure 5b): one-to-one except that
//! chosen pairs of world states share one internal state. The paper's is `AliasedChain::paper()`,
//! which shows s2 and s5 as the one internal state s'2,5. There are no perceptual actions and a
//! single configuration.

use crate::internal::{InternalAction, InternalState, SensoryMotor};
use deictic_mdp::{ChainAction, ChainState};

/// A fixed perception of the chain: world state s_k is seen as internal state `alias[k]`. A state
/// beyond the perception's length (a perception of a shorter chain given a longer one) is seen as
/// itself, as by [`AliasedChain::identity`]: the analysis of a longer chain through a shorter
/// chain's perception is that of the longer chain with only the shorter one's pairs merged.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AliasedChain {
    alias: Vec<u8>,
}

impl AliasedChain {
    /// The paper's perception of the 7-state chain: s2 and s5 merged into s'2,5 (internal state 2).
    pub fn paper() -> Self {
        Self::merging(7, &[(2, 5)])
    }

    /// The transparent perception of a chain of `length` non-goal states: every state is its own.
    pub fn identity(length: u8) -> Self {
        Self::merging(length, &[])
    }

    /// A perception of a chain of `length` non-goal states (the goal is state `length`) in which
    /// each pair `(a, b)` is seen as internal state `a`. States outside `0..=length` are ignored.
    pub fn merging(length: u8, pairs: &[(u8, u8)]) -> Self {
        let mut alias: Vec<u8> = (0..=length).collect();
        for &(a, b) in pairs {
            if (b as usize) < alias.len() && (a as usize) < alias.len() {
                alias[b as usize] = alias[a as usize];
            }
        }
        Self { alias }
    }

    /// The world states seen as internal state `s`.
    pub fn preimage(&self, s: InternalState) -> Vec<ChainState> {
        self.alias
            .iter()
            .enumerate()
            .filter(|&(_, &a)| a as u32 == s.0)
            .map(|(k, _)| ChainState(k as u8))
            .collect()
    }
}

impl SensoryMotor<ChainState> for AliasedChain {
    type Config = ();
    type External = ChainAction;

    fn n_overt(&self) -> usize {
        2
    }

    fn n_perceptual(&self) -> usize {
        0
    }

    fn action_name(&self, action: InternalAction) -> &'static str {
        match action.0 {
            0 => "a_l",
            1 => "a_r",
            _ => "unknown",
        }
    }

    fn initial_config(&self, _state: &ChainState) {}

    fn perceive(&self, state: &ChainState, _config: &()) -> InternalState {
        InternalState(self.alias.get(state.0 as usize).copied().unwrap_or(state.0) as u32)
    }

    fn configure(&self, _state: &ChainState, _action: InternalAction, _config: &()) {}

    fn motor(&self, action: InternalAction, _config: &()) -> ChainAction {
        if action.0 == 0 {
            ChainAction::Left
        } else {
            ChainAction::Right
        }
    }

    fn configurations(&self, _state: &ChainState) -> Vec<()> {
        vec![()]
    }
}

/// The bit a revealed view sets: [`RevealingChain`] sees world state s_k in its revealed
/// configuration as internal state `REVEALED | k`, which no aliased view (`0..=255`) takes.
pub const REVEALED: u32 = 1 << 8;

/// A configuration of [`RevealingChain`]: which view of the chain state the agent has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ChainView {
    /// The aliased view of Figure 5b (the view on entering a state).
    Aliased,
    /// After "look": the world state's own internal state ([`REVEALED`] | k).
    Revealed,
}

/// The chain seen through an [`AliasedChain`], optionally with one perceptual action, "look",
/// that reveals the hidden state (docs/model.md section 8b). Beyond the paper: Section 3's chain
/// has no perceptual actions (Figure 5b), so the lion's perceptual cycle (Figure 7) would have
/// nothing to choose from; with `reveal` it has two views of each state, as the attention marker
/// gives the lion several views of a pile.
///
/// - Internal actions: 0 = a_l, 1 = a_r (overt), and with `reveal` 2 = look (perceptual).
/// - Configurations: [`ChainView::Aliased`] and, with `reveal`, [`ChainView::Revealed`].
/// - `P(s_k, Aliased)` is the aliased chain's internal state of s_k; `P(s_k, Revealed)` is
///   [`REVEALED`] | k, distinct for every world state and from every aliased view.
/// - `I`: look sets `Revealed` (from either view; looking again changes nothing); every overt
///   action sets `Aliased` (the new state is first seen through the aliased view); a trial
///   starts in `Aliased`.
/// - `M`: a_l and a_r are the world's; look is [`ChainAction::Stay`].
///
/// Without `reveal` it is the [`AliasedChain`] it wraps: the same internal states, actions and
/// draws, with the one configuration `Aliased`.
///
/// # Example
///
/// The paper's aliasing with a look: s5 is first seen as s'2,5 (internal state 2), and looking
/// shows it as its own state.
///
/// ```
/// use deictic_mdp::{Chain, ChainState};
/// use deictic_perception::chain::{RevealingChain, REVEALED};
/// use deictic_perception::{AliasedChain, Embodied, Environment, InternalAction};
/// use rand::SeedableRng;
///
/// let sm = RevealingChain::new(AliasedChain::paper(), true);
/// let mut env = Embodied::new(Chain::paper(), sm, ChainState(5));
/// let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(0);
/// assert_eq!(env.observe().0, 2);
/// let look = env.act(InternalAction(2), &mut rng);
/// assert_eq!((look.reward, look.goal), (0.0, false));
/// assert_eq!(env.observe().0, REVEALED | 5);
/// env.act(InternalAction(1), &mut rng); // a_r: s6, seen through the aliased view again
/// assert_eq!(env.observe().0, 6);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RevealingChain {
    aliased: AliasedChain,
    reveal: bool,
}

impl RevealingChain {
    /// The chain seen through `aliased`, with the look action when `reveal`.
    pub fn new(aliased: AliasedChain, reveal: bool) -> Self {
        Self { aliased, reveal }
    }

    /// The aliased view it wraps.
    pub fn aliased(&self) -> &AliasedChain {
        &self.aliased
    }

    /// Whether it has the look action.
    pub fn reveals(&self) -> bool {
        self.reveal
    }

    /// The internal action "look" (`None` without `reveal`).
    pub fn look(&self) -> Option<InternalAction> {
        self.reveal.then_some(InternalAction(2))
    }

    /// Every view of world state `state` the sensory-motor system can give, in configuration
    /// order (`Aliased`, then `Revealed` with `reveal`).
    pub fn views(&self, state: &ChainState) -> Vec<InternalState> {
        self.configurations(state)
            .iter()
            .map(|c| self.perceive(state, c))
            .collect()
    }
}

impl SensoryMotor<ChainState> for RevealingChain {
    type Config = ChainView;
    type External = ChainAction;

    fn n_overt(&self) -> usize {
        2
    }

    fn n_perceptual(&self) -> usize {
        self.reveal as usize
    }

    fn action_name(&self, action: InternalAction) -> &'static str {
        match action.0 {
            0 => "a_l",
            1 => "a_r",
            2 if self.reveal => "look",
            _ => "unknown",
        }
    }

    fn initial_config(&self, _state: &ChainState) -> ChainView {
        ChainView::Aliased
    }

    fn perceive(&self, state: &ChainState, config: &ChainView) -> InternalState {
        match config {
            ChainView::Aliased => self.aliased.perceive(state, &()),
            ChainView::Revealed => InternalState(REVEALED | state.0 as u32),
        }
    }

    fn configure(
        &self,
        _state: &ChainState,
        action: InternalAction,
        _config: &ChainView,
    ) -> ChainView {
        if self.reveal && action.0 == 2 {
            ChainView::Revealed
        } else {
            ChainView::Aliased
        }
    }

    fn motor(&self, action: InternalAction, _config: &ChainView) -> ChainAction {
        match action.0 {
            0 => ChainAction::Left,
            1 => ChainAction::Right,
            _ => ChainAction::Stay,
        }
    }

    fn configurations(&self, _state: &ChainState) -> Vec<ChainView> {
        if self.reveal {
            vec![ChainView::Aliased, ChainView::Revealed]
        } else {
            vec![ChainView::Aliased]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_aliasing_merges_exactly_s2_and_s5() {
        let p = AliasedChain::paper();
        let seen: Vec<u32> = (0..=7).map(|k| p.perceive(&ChainState(k), &()).0).collect();
        assert_eq!(seen, vec![0, 1, 2, 3, 4, 2, 6, 7]);
        for k in 0..=7u8 {
            let pre = p.preimage(p.perceive(&ChainState(k), &()));
            let expected = if k == 2 || k == 5 { 2 } else { 1 };
            assert_eq!(pre.len(), expected, "s{k}");
        }
        assert_eq!(
            p.preimage(InternalState(2)),
            vec![ChainState(2), ChainState(5)]
        );
    }

    #[test]
    fn look_reveals_the_true_state_and_an_overt_action_resets_the_view() {
        // Length 12, s2~s5 and s7~s10: the aliased views 0 1 2 3 4 2 6 7 8 9 7 11.
        let sm = RevealingChain::new(AliasedChain::merging(12, &[(2, 5), (7, 10)]), true);
        let aliased: Vec<u32> = (0..12)
            .map(|k| sm.perceive(&ChainState(k), &ChainView::Aliased).0)
            .collect();
        assert_eq!(aliased, [0, 1, 2, 3, 4, 2, 6, 7, 8, 9, 7, 11]);
        for k in 0..12u8 {
            let s = ChainState(k);
            assert_eq!(sm.initial_config(&s), ChainView::Aliased);
            let look = InternalAction(2);
            for c in [ChainView::Aliased, ChainView::Revealed] {
                assert_eq!(sm.configure(&s, look, &c), ChainView::Revealed);
                for overt in [InternalAction(0), InternalAction(1)] {
                    assert_eq!(sm.configure(&s, overt, &c), ChainView::Aliased);
                }
                assert_eq!(sm.motor(look, &c), ChainAction::Stay);
            }
            assert_eq!(sm.perceive(&s, &ChainView::Revealed).0, 256 + k as u32);
            assert_eq!(
                sm.views(&s),
                [
                    InternalState(aliased[k as usize]),
                    InternalState(256 + k as u32)
                ]
            );
        }
        assert_eq!((sm.n_overt(), sm.n_perceptual()), (2, 1));
        assert_eq!(sm.action_name(InternalAction(2)), "look");
    }

    #[test]
    fn without_reveal_it_is_the_aliased_chain() {
        let inner = AliasedChain::merging(9, &[(1, 8)]);
        let sm = RevealingChain::new(inner.clone(), false);
        assert_eq!((sm.n_overt(), sm.n_perceptual()), (2, 0));
        assert_eq!(sm.look(), None);
        for k in 0..=9u8 {
            let s = ChainState(k);
            assert_eq!(sm.configurations(&s), [ChainView::Aliased]);
            assert_eq!(
                sm.perceive(&s, &ChainView::Aliased),
                inner.perceive(&s, &())
            );
        }
    }
}
