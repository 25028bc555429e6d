//! Helpers shared by the deictic-report integration tests. Each test file uses only some of them.
#![allow(dead_code)]

use std::path::PathBuf;

/// A fresh, empty folder `deictic-{suite}-{name}-{pid}` under the system's temporary folder.
pub fn temp_dir(suite: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("deictic-{suite}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
