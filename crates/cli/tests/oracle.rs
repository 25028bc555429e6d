//! The oracle lions end to end through the real `deictic` binary: a config with `learner.oracle`
//! on runs, writes it to the result's config.toml, and learns differently from the oracle off
//! (whose config.toml has no `oracle` key, as before the field existed).

use std::path::{Path, PathBuf};

mod support;
use support::ok as deictic;

fn temp_dir(name: &str) -> PathBuf {
    support::temp_dir("oracle", name)
}

/// Runs `lion` with 4 runs × 100 trials from `config` into `out`; its trials.csv.
fn run(config: &Path, out: &Path) -> Vec<u8> {
    deictic(&[
        "run",
        config.to_str().unwrap(),
        "--runs",
        "4",
        "--trials",
        "100",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    std::fs::read(out.join("trials.csv")).unwrap()
}

#[test]
fn an_oracle_lion_runs_and_learns_differently_from_the_lion() {
    let d = temp_dir("run");
    let base = deictic(&["run", "lion", "--dump-config"]);
    assert!(!base.contains("oracle"), "the default is not written");
    let off_file = d.join("off.toml");
    std::fs::write(&off_file, &base).unwrap();
    let off = run(&off_file, &d.join("off"));
    let off_config = std::fs::read_to_string(d.join("off").join("config.toml")).unwrap();
    assert!(!off_config.contains("oracle"), "{off_config}");
    for mode in ["suppression", "view", "both"] {
        let text = base.replacen(
            "\ntruncation = \"bootstrap\"\n",
            &format!("\ntruncation = \"bootstrap\"\noracle = \"{mode}\"\n"),
            1,
        );
        assert_ne!(text, base);
        let file = d.join(format!("{mode}.toml"));
        std::fs::write(&file, &text).unwrap();
        let on = run(&file, &d.join(mode));
        assert!(!on.is_empty());
        assert_ne!(on, off, "oracle = {mode} learns like the lion");
        let written = std::fs::read_to_string(d.join(mode).join("config.toml")).unwrap();
        assert!(
            written.contains(&format!("oracle = \"{mode}\"")),
            "{written}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}
