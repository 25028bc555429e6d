//! Greedy evaluation trials (`[evaluation]`): they leave the learning trials bit-identical, come
//! where `every` says, are greedy, and survive threads, shards, merges and resumes byte for byte.

mod support;

use deictic_experiments::config::{named, EvaluationConfig, Experiment};
use deictic_experiments::output::{read_evaluation, read_manifest};
use deictic_experiments::run::{merge, run_and_write, run_and_write_with, RunOptions, Shard};
use deictic_experiments::runner::run_blocks_run_records;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64};

fn experiment(name: &str, runs: u32, trials: u32, evaluation: Option<(u32, u32)>) -> Experiment {
    let mut c = named(name).unwrap();
    c.runs = runs;
    c.trials = trials;
    c.evaluation = evaluation.map(|(every, trials)| EvaluationConfig { every, trials });
    c.check().unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    support::temp_dir("evaluation", name)
}

fn bytes(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}/{file}: {e}", dir.display()))
}

#[test]
fn evaluation_leaves_the_learning_trials_bit_identical() {
    let never = AtomicBool::new(false);
    let progress = AtomicU64::new(0);
    for name in [
        "lion",
        "variance-subtraction",
        "plain-q",
        "random",
        "lion-outliers",
    ] {
        let plain = experiment(name, 2, 60, None);
        let evaluated = experiment(name, 2, 60, Some((25, 7)));
        for run in 0..2 {
            let a = run_blocks_run_records(&plain, run, None, &progress, &never)
                .unwrap()
                .unwrap();
            let b = run_blocks_run_records(&evaluated, run, None, &progress, &never)
                .unwrap()
                .unwrap();
            assert_eq!(
                a.trials, b.trials,
                "{name} run {run}: learning trials changed"
            );
            assert!(a.evaluation.is_empty());
            // After trials 25 and 50 (60 is not a multiple of 25): 2 evaluations of 7 trials.
            assert_eq!(b.evaluation.len(), 14, "{name}");
            for (i, r) in b.evaluation.iter().enumerate() {
                assert_eq!(r.run, run);
                assert_eq!(r.after, [25, 50][i / 7]);
                assert_eq!(r.trial, (i % 7) as u32);
                assert!(r.steps <= plain.n_quit);
                assert!(r.steps + r.perceptual_actions <= plain.max_actions);
                // An unsolved trial ran into one of the limits.
                let limited =
                    r.steps == plain.n_quit || r.steps + r.perceptual_actions >= plain.max_actions;
                assert!(r.solved || limited, "{name}: {r:?}");
            }
        }
    }
}

#[test]
fn evaluation_trials_are_greedy_and_show_what_the_lion_learned() {
    // Greedy trials of a random agent are still random walks; a lion trained for 400 trials
    // solves most of its greedy trials. Only the direction is asserted, not a number tuned to it.
    let never = AtomicBool::new(false);
    let progress = AtomicU64::new(0);
    let solved_share = |name: &str| {
        let e = experiment(name, 4, 400, Some((400, 50)));
        let mut solved = 0;
        let mut all = 0;
        for run in 0..4 {
            let r = run_blocks_run_records(&e, run, None, &progress, &never)
                .unwrap()
                .unwrap();
            solved += r.evaluation.iter().filter(|r| r.solved).count();
            all += r.evaluation.len();
        }
        solved as f64 / all as f64
    };
    let (lion, random) = (solved_share("lion"), solved_share("random"));
    assert!(lion > random + 0.2, "lion {lion}, random {random}");
}

#[test]
fn evaluation_csv_is_the_same_bytes_for_threads_shards_merges_and_resumes() {
    let e = experiment("lion", 5, 80, Some((20, 3)));
    let one = temp_dir("one");
    run_and_write(&e, &one, 1).unwrap();
    let two = temp_dir("two");
    run_and_write(&e, &two, 2).unwrap();
    let manifest = read_manifest(&one).unwrap();
    assert!(manifest.files.contains_key("evaluation.csv"));
    let records = read_evaluation(&one, &manifest).unwrap();
    assert_eq!(records.len(), 5 * 4 * 3);
    // Shards, merged.
    let shards: Vec<PathBuf> = (0..2)
        .map(|i| {
            let d = temp_dir(&format!("shard{i}"));
            let options = RunOptions {
                threads: 1,
                shard: Some(Shard { index: i, count: 2 }),
                ..RunOptions::default()
            };
            assert!(run_and_write_with(&e, &d, options).unwrap().is_none());
            d
        })
        .collect();
    // A chunk of shard 1 written otherwise but reading the same (a leading zero in its first
    // row's trial number): the merge writes this build's bytes of it and leaves the shard as it
    // was.
    let chunk = shards[1].join("runs").join("run-000001.csv");
    let canonical = std::fs::read_to_string(&chunk).unwrap();
    let mut lines: Vec<String> = canonical.lines().map(str::to_string).collect();
    let mut fields: Vec<&str> = lines[1].split(',').collect();
    assert_eq!((fields[0], fields[1]), ("1", "0"), "{}", lines[1]);
    fields[1] = "00";
    lines[1] = fields.join(",");
    let edited = lines.join("\n") + "\n";
    std::fs::write(&chunk, &edited).unwrap();
    let merged = temp_dir("merged");
    merge(&shards, &merged).unwrap();
    assert_eq!(std::fs::read_to_string(&chunk).unwrap(), edited);
    // A resume: shard 0's saved runs are kept, the others run; one saved run lost its
    // evaluation chunk and is run again.
    let resumed = shards[0].clone();
    std::fs::remove_file(resumed.join("runs").join("eval-000002.csv")).unwrap();
    std::fs::remove_file(resumed.join("shard.json")).unwrap();
    run_and_write(&e, &resumed, 2).unwrap();
    for file in ["evaluation.csv", "trials.csv", "summary.csv", "config.toml"] {
        let want = bytes(&one, file);
        for other in [&two, &merged, &resumed] {
            assert!(want == bytes(other, file), "{file}: {}", other.display());
        }
    }
    // Without [evaluation] there is no evaluation.csv.
    let plain = temp_dir("plain");
    run_and_write(&experiment("lion", 5, 80, None), &plain, 2).unwrap();
    assert!(!plain.join("evaluation.csv").exists());
    assert_eq!(bytes(&plain, "trials.csv"), bytes(&one, "trials.csv"));
    for d in [one, two, merged, plain].into_iter().chain(shards) {
        let _ = std::fs::remove_dir_all(d);
    }
}
