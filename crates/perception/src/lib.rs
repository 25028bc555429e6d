//! deictic-perception: the agent's sensory-motor subsystem (paper Sections 2.1.4 and 2.3).
//!
//! A [`SensoryMotor`] system has a configuration `C` (marker bindings), a perceptual function
//! `P: S_E × C → S_I`, a configuration function `I: A_I × C → C` and a motor function
//! `M: A_I × C → A_E`, all pure, so that the consistency analysis can enumerate them.
//! [`Figure3`] is the paper's two-marker system for the blocks world; [`ThirdMarker`] adds a second
//! attention marker, and [`propositional::PropositionalView`] sees the whole world state of the
//! consistency analysis; [`AliasedChain`] is the fixed perception of Figure 5b, and
//! [`RevealingChain`] adds to it a perceptual action that reveals the hidden state (beyond the
//! paper). [`Embodied`] joins a world and a sensory-motor system into the [`Environment`] a
//! decision subsystem sees: internal states and internal actions only.
//!
//! This crate does not learn and does no file IO.

pub mod chain;
pub mod conformance;
pub mod consistency;
pub mod env;
pub mod figure3;
pub mod internal;
pub mod marked;
pub mod plan;
pub mod propositional;
pub mod third_marker;
pub mod view;

pub use chain::{AliasedChain, ChainView, RevealingChain};
pub use conformance::{check_embodied, CheckOptions, ConformanceError, ConformanceReport};
pub use env::{Embodied, Environment, Feedback};
pub use figure3::{
    Ablation, Bindings, ColorChoice, Figure3, Figure3Action, Figure3Config, HeightAspect,
    MarkerAspects, Observation, RelationalRule, ScanOrder, StackReference, StartBindings,
    TableAspects,
};
pub use internal::{InternalAction, InternalState, SensoryMotor};
pub use plan::{
    green_task_lower_bound, green_task_plan, optimal_plan, optimal_plan_astar, Plan, PlanError,
};
pub use third_marker::{ThirdMarker, ThirdMarkerObservation, ThreeBindings};

/// The code blocks of this crate's README.md, compiled and run as doctests so that they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
