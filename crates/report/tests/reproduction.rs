//! End-to-end tests of the experiments layer: the chain claims C1–C3 hold, runs are bit-identical
//! for a seed whatever the thread count, and a quick reproduction's report has all ten claim rows,
//! with C4–C10 pooled over the seed folders when they are there and one seed's when not.

mod support;

use deictic_experiments::config::{named, named_experiments, names, Experiment, ExperimentConfig};
use deictic_experiments::output::{chain_csv, trials_csv};
use deictic_experiments::run::run_and_write;
use deictic_experiments::runner::{run_blocks, run_chain};
use deictic_report::analysis::{chain_final_values, chain_policy_instability};
use deictic_report::claims::CLAIMS;
use deictic_report::report::report_dir;
use std::collections::BTreeSet;
use std::sync::atomic::AtomicU64;

/// `config` checked, for the runner.
fn checked(config: &ExperimentConfig) -> Experiment {
    config.clone().check().unwrap()
}

#[test]
fn c2_aberrational_maximum_on_the_aliased_chain_with_the_policy_held() {
    let mut c = named("chain-fixed").unwrap();
    c.runs = 20;
    let recs = run_chain(&checked(&c), 0..c.runs, 2, &AtomicU64::new(0)).unwrap();
    let v = chain_final_values(&recs);
    // V_I(s'2,5) lies between V*(s2) = 2048 and V*(s5) = 4000 (Equation 13) ...
    assert!(v[2].low() >= 2048.0 && v[2].high() <= 4000.0, "{:?}", v[2]);
    // ... and is a local maximum along the optimal trajectory at t = 2 (Figure 6b).
    assert!(v[2].mean > v[1].mean && v[2].mean > v[3].mean, "{v:?}");
    // The same internal state is seen again at t = 5 with the same value: it underestimates there.
    assert_eq!(v[2].mean, v[5].mean);
    assert!(v[5].mean < 4000.0);
}

#[test]
fn c3_the_free_policy_at_s3_is_unstable() {
    let mut c = named("chain-free").unwrap();
    c.runs = 20;
    let recs = run_chain(&checked(&c), 0..c.runs, 2, &AtomicU64::new(0)).unwrap();
    let (left, switches, ever) = chain_policy_instability(&recs, 3);
    assert!(ever.mean >= 0.5, "a_l greedy at s'3 in {:?} of runs", ever);
    assert!(switches.mean >= 2.0, "{switches:?}");
    assert!(left.mean > 0.0 && left.mean < 1.0);
    // On the transparent chain the same learner never turns away at s3.
    let mut transparent = c.clone();
    if let deictic_experiments::config::TaskConfig::Chain { aliased, .. } = &mut transparent.task {
        *aliased = Some(false);
    }
    let recs = run_chain(
        &checked(&transparent),
        0..transparent.runs,
        2,
        &AtomicU64::new(0),
    )
    .unwrap();
    let (left, _, _) = chain_policy_instability(&recs, 3);
    assert!(left.mean < 0.01, "{left:?}");
}

#[test]
fn the_same_seed_gives_the_same_bytes_for_any_thread_count() {
    for name in ["lion", "variance-subtraction", "plain-q", "lion-outliers"] {
        let mut c = named(name).unwrap();
        c.runs = 6;
        c.trials = 40;
        let one = trials_csv(&run_blocks(&checked(&c), 0..c.runs, 1, &AtomicU64::new(0)).unwrap());
        let two = trials_csv(&run_blocks(&checked(&c), 0..c.runs, 2, &AtomicU64::new(0)).unwrap());
        let again =
            trials_csv(&run_blocks(&checked(&c), 0..c.runs, 3, &AtomicU64::new(0)).unwrap());
        assert_eq!(one, two, "{name}");
        assert_eq!(one, again, "{name}");
        c.seed += 1;
        let other =
            trials_csv(&run_blocks(&checked(&c), 0..c.runs, 2, &AtomicU64::new(0)).unwrap());
        assert_ne!(
            one, other,
            "{name}: a different seed gives different trials"
        );
    }
    let mut c = named("chain-free").unwrap();
    c.runs = 5;
    c.trials = 50;
    assert_eq!(
        chain_csv(&run_chain(&checked(&c), 0..5, 1, &AtomicU64::new(0)).unwrap()),
        chain_csv(&run_chain(&checked(&c), 0..5, 2, &AtomicU64::new(0)).unwrap())
    );
}

#[test]
fn a_quick_reproduction_reports_all_ten_claims() {
    let dir = support::temp_dir("test", "quick");
    for mut c in named_experiments() {
        c.runs = 4;
        c.trials = if c.name.starts_with("chain") { 300 } else { 60 };
        run_and_write(&checked(&c), &dir.join(&c.name), 2).unwrap();
    }
    // Without seed folders: the claims rest on the one seed, and the report says so.
    report_dir(&dir).unwrap();
    let single = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(single.contains("Note: no seed folders"), "{single}");
    assert!(!single.contains("per seed"));
    // The experiments of C4–C10 at two more seeds, where `cargo xtask reproduce-figures` puts them.
    let seeded = [
        names::LION,
        names::RANDOM,
        names::LION_OUTLIERS,
        names::LION_NQUIT40,
        names::PLAIN_Q,
        names::VARIANCE_SUBTRACTION,
    ];
    // They are exactly the experiments the pooled claims need.
    let needed: BTreeSet<&str> = CLAIMS
        .iter()
        .filter(|c| c.pooled)
        .flat_map(|c| c.needs.iter().copied())
        .collect();
    assert_eq!(needed, seeded.into_iter().collect());
    for seed in [777, 4242] {
        for name in seeded {
            let mut c = named(name).unwrap();
            c.runs = 4;
            c.trials = 60;
            c.seed = seed;
            let out = dir.join(format!("seed-{seed}")).join(name);
            run_and_write(&checked(&c), &out, 2).unwrap();
        }
    }
    let written = report_dir(&dir).unwrap();
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(!report.contains("Note: no seed folders"));
    assert!(report.contains("master seeds 1991, 777, 4242 pooled"));
    // The seed-1991 rows of the single-seed report are the per-seed 1991 values of the pooled one.
    let c9_single = single.lines().find(|l| l.starts_with("| C9 |")).unwrap();
    let own_failure = c9_single
        .split("| final failure ")
        .nth(1)
        .and_then(|t| t.split(';').next())
        .unwrap();
    for id in 1..=10 {
        let row = report
            .lines()
            .find(|l| l.starts_with(&format!("| C{id} |")))
            .unwrap_or_else(|| panic!("row C{id} missing"));
        assert!(row.contains("reproduced"), "C{id} has no verdict: {row}");
        assert!(!row.contains("missing"), "C{id}: {row}");
        if id >= 4 {
            assert!(
                row.contains("(pooled); per seed: 1991 ")
                    && row.contains(", 777 ")
                    && row.contains(", 4242 "),
                "C{id}: {row}"
            );
            assert!(
                row.contains("12 runs (4 at each of seeds 1991, 777, 4242, pooled)"),
                "C{id}: {row}"
            );
        } else {
            assert!(!row.contains("per seed"), "C{id}: {row}");
        }
    }
    let c9 = report.lines().find(|l| l.starts_with("| C9 |")).unwrap();
    assert!(
        c9.contains(&format!("1991: failure {own_failure}")),
        "{c9} vs {own_failure}"
    );
    // The Beyond the paper section reads the named experiments beyond the paper that are there.
    assert!(report.contains("\n## Beyond the paper (Section 6)\n"));
    let b8 = report.lines().find(|l| l.starts_with("| B8 |")).unwrap();
    assert!(
        b8.contains("greedy (after 50 trials)") && !b8.contains("not run"),
        "{b8}"
    );
    assert!(written.contains(&dir.join("beyond-greedy.svg")));
    let c4 = report.lines().find(|l| l.starts_with("| C4 |")).unwrap();
    assert!(c4.contains("of the search optimum") && c4.contains("of the 2 + 5k count"));
    for fig in [
        "chain-fixed/fig6.svg",
        "lion/fig10.svg",
        "lion/fig11.svg",
        "lion/fig12.svg",
        "lion/fig13.svg",
        "lion/fig14.svg",
        "lion-outliers/fig15.svg",
    ] {
        let p = dir.join(fig);
        assert!(written.contains(&p), "{fig} not written");
        assert!(std::fs::read_to_string(&p).unwrap().starts_with("<svg"));
    }
    // The resources of the whole reproduction, one entry per experiment, peak memory measured.
    let resources: deictic_report::report::Resources =
        serde_json::from_slice(&std::fs::read(dir.join("resources.json")).unwrap()).unwrap();
    assert_eq!(
        resources.experiments.len(),
        named_experiments().len() + 2 * seeded.len()
    );
    assert!(resources
        .experiments
        .iter()
        .any(|e| e.folder == "seed-4242/lion" && e.seed == 4242 && e.name == "lion"));
    assert!(
        resources.peak_rss_kib > 0,
        "peak memory is measured on Linux"
    );
    assert!(resources.peak_rss_kib >= resources.report_peak_rss_kib);
    assert!(resources
        .experiments
        .iter()
        .all(|e| e.peak_rss_kib <= resources.peak_rss_kib && e.wall_time_s > 0.0));
    // The exact consistency analysis of the 4-block task is reported, with assumption 1's outcome.
    assert!(report.contains("## Consistency, computed exactly (Section 3)"));
    assert!(report.contains("1582 world states"));
    assert!(report.contains("assumption 1"));
    // The run results pass their checksums; a tampered file is refused.
    let csv = dir.join("lion/trials.csv");
    let mut bytes = std::fs::read(&csv).unwrap();
    bytes.truncate(bytes.len() / 2);
    std::fs::write(&csv, &bytes).unwrap();
    let err = report_dir(&dir).unwrap_err().to_string();
    assert!(err.contains("checksum"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
