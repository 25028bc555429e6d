//! deictic-mdp: the bottom layer of deictic. Worlds as Markov decision processes
//! (Whitehead & Ballard 1991, Section 2.1.1), trial bookkeeping for problem-solving tasks
//! (Section 2.1.3), an exact solver for finite MDPs giving V* and Q*, and the chain task of Figure 5.
//!
//! This crate knows nothing about markers, perception or learning: it is the *external* world only.

pub mod chain;
pub mod hash;
pub mod solve;
pub mod trial;
pub mod world;

pub use chain::{Chain, ChainAction, ChainState};
pub use solve::{solve_bfs, value_iteration, Solution, SolveError};
pub use trial::TrialEnd;
pub use world::{FiniteMdp, World};

/// The code blocks of this crate's README.md, compiled and run as doctests so that they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
