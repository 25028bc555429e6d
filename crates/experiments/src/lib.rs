//! deictic-experiments: experiments as data and their records. An experiment config
//! ([`config`], TOML) names a task, a sensory-motor system and a learner; the [`runner`] plays its
//! runs × trials from seeded generators (the same bytes for any thread count or sharding), small
//! blocks tasks on a [`compiled`] world (dense tables, the same records as the direct simulation),
//! the [`labels`] from the exact analysis ([`consistency`]) mark each lion decision consistent or not,
//! [`records`] are the per-trial rows, and [`run`] and [`output`] save them resumably, in shards,
//! as a result folder (`trials.csv` or `chain.csv`, `summary.csv`, `config.toml`,
//! `manifest.json`). Reading result folders back into claims, figures and `report.md` is
//! deictic-report's job; the command line is deictic-cli's. This crate depends on neither, nor on
//! any argument-parsing, plotting or progress-bar crate.

pub mod checksum;
pub mod compiled;
pub mod config;
pub mod consistency;
pub mod fingerprint;
pub mod full_state;
pub mod labels;
pub mod output;
pub mod records;
pub mod run;
pub mod runner;
pub mod shaping;
pub mod values;

/// The code blocks of this crate's README.md, compiled and run as doctests so that they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
