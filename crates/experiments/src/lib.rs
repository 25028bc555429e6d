//! deictic-experiments: the top library layer. Text views of scenes for the command line
//! ([`view`]), and (as the toolkit grows) experiment configs, the runner, metrics and reports.
//! This is the only library crate that may do file IO.

pub mod analysis;
pub mod config;
pub mod consistency;
pub mod fingerprint;
pub mod output;
pub mod plots;
pub mod records;
pub mod report;
pub mod run;
pub mod runner;
pub mod seeds;
pub mod trace;
pub mod view;
