//! Fixed perception for the chain task (paper Section 3, Figure 5b): one-to-one except that
//! chosen pairs of world states share one internal state. The paper's is `AliasedChain::paper()`,
//! which shows s2 and s5 as the one internal state s'2,5. There are no perceptual actions and a
//! single configuration.

use crate::internal::{InternalAction, InternalState, SensoryMotor};
use deictic_mdp::{ChainAction, ChainState};

/// A fixed perception of the chain: world state s_k is seen as internal state `alias[k]`.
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
}
