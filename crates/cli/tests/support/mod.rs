//! Helpers shared by the tests of the `deictic` binary: the binary itself (built by cargo for this
//! package's tests, `CARGO_BIN_EXE_deictic`), a fresh folder per test, and a run that must succeed.
//! Each test file uses only some of them.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// A command for the `deictic` binary under test.
pub fn deictic() -> Command {
    Command::new(env!("CARGO_BIN_EXE_deictic"))
}

/// A fresh, empty folder `deictic-{suite}-{name}-{pid}` under the system's temporary folder.
pub fn temp_dir(suite: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("deictic-{suite}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `deictic args`, asserts that it succeeded, and returns its stdout.
pub fn ok(args: &[&str]) -> String {
    let out = deictic().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "deictic {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}
