//! Prints the long-chain table (docs/beyond.md, "The long chain") of the `chain-long-*` result
//! folders under DIR (default `results`) and every `DIR/seed-S/`: `cargo xtask chain-long` runs
//! the experiments and then this.

use deictic_report::chain_long::{rows, table};
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let dir = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("results"), PathBuf::from);
    let rows = rows(&dir)?;
    if rows.is_empty() {
        anyhow::bail!(
            "no chain-long-* result folder under {} (run `cargo xtask chain-long`)",
            dir.display()
        );
    }
    print!("{}", table(&rows));
    Ok(())
}
