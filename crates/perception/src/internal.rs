//! Internal states and internal actions, and the [`SensoryMotor`] trait (paper Section 2.1.4,
//! Figure 1): what stands between the world and the decision subsystem.

use std::fmt::Debug;
use std::hash::Hash;

/// An internal state `s' ∈ S_I`: the agent's input vector as a compact bit set (the Figure 3
/// system uses the low 20 bits; see [`crate::Observation`] for the named fields).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct InternalState(pub u32);

/// An internal action `a ∈ A_I`, as an index. Indices `0..n_overt` are overt actions (`A_O`), the
/// following `n_perceptual` are perceptual actions (`A_P`), in every sensory-motor system.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct InternalAction(pub u8);

impl InternalAction {
    /// The action's index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A sensory-motor system over world states `S`: configuration, P, I and M (paper Figure 1).
///
/// **Contract.** `perceive`, `configure` and `motor` are pure functions of their arguments.
/// A perceptual action (index ≥ `n_overt`) must map to a physical action that leaves the world
/// unchanged; only `configure` gives it an effect. The paper writes `I: A_I × C → C`; here `I` also
/// reads the world state, because moving a marker "to red" must find a red block (Section 2.3).
pub trait SensoryMotor<S> {
    /// A configuration `c ∈ C`: the marker bindings.
    type Config: Clone + Eq + Hash + Debug;
    /// The physical action type `A_E` of the world.
    type External: Copy + Eq + Debug;

    /// Number of overt internal actions `|A_O|`.
    fn n_overt(&self) -> usize;

    /// Number of perceptual internal actions `|A_P|`.
    fn n_perceptual(&self) -> usize;

    /// Number of internal actions `|A_I|`.
    fn n_actions(&self) -> usize {
        self.n_overt() + self.n_perceptual()
    }

    /// Whether an internal action is overt.
    fn is_overt(&self, action: InternalAction) -> bool {
        action.index() < self.n_overt()
    }

    /// A short name of an internal action, for traces and reports.
    fn action_name(&self, action: InternalAction) -> &'static str;

    /// The configuration at the start of a trial.
    fn initial_config(&self, state: &S) -> Self::Config;

    /// The perceptual function `P(s, c)`.
    fn perceive(&self, state: &S, config: &Self::Config) -> InternalState;

    /// The configuration function `I(a, c)`, given the world state `s` the action starts from.
    fn configure(&self, state: &S, action: InternalAction, config: &Self::Config) -> Self::Config;

    /// The motor function `M(a, c)`.
    fn motor(&self, action: InternalAction, config: &Self::Config) -> Self::External;

    /// Every configuration possible in world state `s` (for the exact consistency analysis, which
    /// quantifies over all `c ∈ C`).
    fn configurations(&self, state: &S) -> Vec<Self::Config>;

    /// The configurations of world state `state` that differ from `config` at most in what
    /// perceptual actions set (the views of `state` a perceptual cycle could reach from `config`),
    /// in [`SensoryMotor::configurations`] order. The default is every configuration, right for a
    /// system whose perceptual actions can set every part of a configuration.
    fn perceptual_configurations(&self, state: &S, config: &Self::Config) -> Vec<Self::Config> {
        let _ = config;
        self.configurations(state)
    }
}
