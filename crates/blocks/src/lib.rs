//! deictic-blocks: the blocks world of the paper's Section 5. A pile of stacks of colored blocks on
//! a table and a hand that holds at most one block; grasp and place; the pile notation
//! (`"gr b"`: green with red on it, and a blue block alone); the pile generators; the goals
//! (the paper's "hold green" and two more); difficulty classes.
//!
//! This crate knows nothing about markers or perception: objects are named by identity here
//! ([`Object`]), and only `deictic-perception` turns them into what an agent sees.

pub mod generate;
pub mod goal;
pub mod notation;
pub mod scene;
pub mod task;

pub use generate::PileGenerator;
pub use goal::Goal;
pub use notation::{parse_green_task_pile, parse_pile, PileParseError};
pub use scene::{BlockId, Color, DifficultyClass, Object, Scene, SceneError};
pub use task::{apply, BlocksTask, FailureModel, PhysicalAction};

/// The code blocks of this crate's README.md, compiled and run as doctests so that they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
