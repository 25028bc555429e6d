//! Build script of deictic-experiments: computes the code fingerprint of the sources that decide
//! the records (see `src/fingerprint.rs`, which this script compiles as a module, and
//! docs/reliability.md) and passes it to the library as `DEICTIC_CODE_FINGERPRINT`, with the
//! names of the hashed files in `DEICTIC_CODE_FINGERPRINT_FILES` (comma-separated) for the
//! coverage test.

#[path = "src/fingerprint.rs"]
#[allow(dead_code)]
mod fingerprint;

use std::path::PathBuf;

fn main() {
    let manifest_dir = PathBuf::from(
        std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"),
    );
    let sources = fingerprint::record_sources(&manifest_dir)
        .unwrap_or_else(|e| panic!("code fingerprint: cannot list the sources: {e}"));
    let value = fingerprint::fingerprint(&sources)
        .unwrap_or_else(|e| panic!("code fingerprint: cannot read a source: {e}"));
    println!("cargo:rerun-if-changed=build.rs");
    for path in &sources.watch {
        println!("cargo:rerun-if-changed={}", path.display());
    }
    let names: Vec<&str> = sources.files.iter().map(|(n, _)| n.as_str()).collect();
    println!("cargo:rustc-env=DEICTIC_CODE_FINGERPRINT={value}");
    println!(
        "cargo:rustc-env=DEICTIC_CODE_FINGERPRINT_FILES={}",
        names.join(",")
    );
}
