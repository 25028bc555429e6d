//! deictic-report: finished result folders (written by deictic-experiments) read back into
//! statistics ([`analysis`] on records, [`aggregate`] on the sums one streaming pass keeps), the claims C1–C10 of the paper with their tests as a table
//! ([`claims`]), the SVG figures ([`plots`]), `report.md` and `resources.json` ([`report`]), with
//! claims C4–C10 pooled over the master seeds of `DIR/seed-S/` folders ([`seeds`]), and the
//! long-chain table of the `chain-long-*` experiments ([`chain_long`]), and the exact consistency
//! analysis of every task and sensory-motor system ([`consistency`]). It only reads
//! records; nothing here can change one.

pub mod aggregate;
pub mod analysis;
pub mod beyond;
pub mod chain_long;
pub mod claims;
pub mod compare;
pub mod consistency;
pub mod plots;
pub mod report;
pub mod seeds;

/// The code blocks of this crate's README.md, compiled and run as doctests so that they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
