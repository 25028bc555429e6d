//! The real `deictic` binary, spawned: 1 thread, 2 threads and 3 merged shards give byte-identical
//! CSVs; a run killed with SIGKILL or interrupted with SIGINT part-way and started again with the
//! same command ends with the same bytes as an uninterrupted run.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod support;
use support::{deictic, ok};

fn temp_dir(name: &str) -> PathBuf {
    support::temp_dir("shards", name)
}

fn run_ok(args: &[&str]) {
    ok(args);
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn threads_and_merged_shards_give_identical_bytes() {
    let d = temp_dir("shards");
    let s = |p: &str| d.join(p).display().to_string();
    let common = ["--runs", "9", "--trials", "120", "--quiet"];
    run_ok(
        &[
            &["run", "lion", "--threads", "1", "--out", &s("one")][..],
            &common,
        ]
        .concat(),
    );
    run_ok(
        &[
            &["run", "lion", "--threads", "2", "--out", &s("two")][..],
            &common,
        ]
        .concat(),
    );
    for i in 0..3 {
        let shard = format!("{i}/3");
        run_ok(
            &[
                &[
                    "run",
                    "lion",
                    "--shard",
                    &shard,
                    "--out",
                    &s(&format!("s{i}")),
                ][..],
                &common,
            ]
            .concat(),
        );
    }
    run_ok(&["merge", &s("s0"), &s("s1"), &s("s2"), "--out", &s("merged")]);
    for file in ["trials.csv", "summary.csv", "config.toml"] {
        let one = read(&d.join("one").join(file));
        assert_eq!(
            one,
            read(&d.join("two").join(file)),
            "{file}: 1 vs 2 threads"
        );
        assert_eq!(
            one,
            read(&d.join("merged").join(file)),
            "{file}: merged shards"
        );
    }
    // The merged manifest records what the shards took (their shard.json), not the merge alone:
    // the sum of their wall times, the most threads, the largest peak memory.
    let json = |p: PathBuf| -> serde_json::Value {
        serde_json::from_slice(&read(&p)).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
    };
    let merged = json(d.join("merged/manifest.json"));
    let (mut wall, mut threads, mut peak) = (0.0, 0, 0);
    for i in 0..3 {
        let shard = json(d.join(format!("s{i}/shard.json")));
        let w = shard["wall_time_s"].as_f64().unwrap();
        assert!(w > 0.0, "shard {i} records its wall time: {shard}");
        let t = shard["threads"].as_u64().unwrap();
        assert!(t >= 1, "shard {i} records its threads: {shard}");
        wall += w;
        threads = threads.max(t);
        peak = peak.max(shard["peak_rss_kib"].as_u64().unwrap());
    }
    assert!(merged["wall_time_s"].as_f64().unwrap() >= wall, "{merged}");
    assert_eq!(merged["threads"].as_u64().unwrap(), threads, "{merged}");
    assert!(merged["peak_rss_kib"].as_u64().unwrap() >= peak, "{merged}");
    assert!(peak > 0, "the shards' peak memory is known on Linux");
    // A finished shard run again (a retried job) keeps what its first run took.
    let first = json(d.join("s0/shard.json"))["wall_time_s"]
        .as_f64()
        .unwrap();
    run_ok(
        &[
            &["run", "lion", "--shard", "0/3", "--out", &s("s0")][..],
            &common,
        ]
        .concat(),
    );
    let again = json(d.join("s0/shard.json"))["wall_time_s"]
        .as_f64()
        .unwrap();
    assert!(again > first, "{again} after {first}");
    // A shard set with a run missing is refused with exit code 2.
    let out = deictic()
        .args(["merge", &s("s0"), &s("s2"), "--out", &s("bad")])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing"));
    assert!(!d.join("bad").join("trials.csv").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// A shard beyond the runs (9 of 16 for 8 runs) is run, saving nothing, and says so; a shard with
/// runs says nothing of the kind.
#[test]
fn a_shard_that_holds_no_runs_says_so() {
    let d = temp_dir("empty-shard");
    let shard = |i: &str, out: &str| {
        deictic()
            .args([
                "run", "lion", "--runs", "8", "--trials", "3", "--quiet", "--shard", i,
            ])
            .arg("--out")
            .arg(d.join(out))
            .output()
            .unwrap()
    };
    let empty = shard("9/16", "s9");
    let stderr = String::from_utf8_lossy(&empty.stderr);
    assert!(empty.status.success(), "{stderr}");
    assert!(
        stderr.contains("shard 9/16 holds none of the 8 runs"),
        "{stderr}"
    );
    assert_eq!(saved_runs(&d.join("s9")), 0);
    let full = shard("3/16", "s3");
    assert!(full.status.success());
    assert!(!String::from_utf8_lossy(&full.stderr).contains("holds none"));
    let _ = std::fs::remove_dir_all(&d);
}

fn saved_runs(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("runs"))
        .map(|r| {
            r.filter_map(Result::ok)
                .filter(|e| e.file_name().to_string_lossy().ends_with(".csv"))
                .count()
        })
        .unwrap_or(0)
}

/// How long a stopped run may take to exit. A liveness bound, not a speed assertion: a SIGINT
/// lets the runs in progress finish (at most one run of 1500 trials per thread here, well under a
/// second in the test profile), so only a hung process passes it.
const EXIT_BOUND: Duration = Duration::from_secs(10);

/// How a stopped run ended.
struct Stopped {
    /// Its exit status.
    status: std::process::ExitStatus,
    /// What it printed on stderr.
    stderr: String,
    /// From the stop to the exit.
    took: Duration,
}

/// The run the interruption tests stop and resume (long enough to be stopped midway), up to its
/// result folder.
const LION_RUN: [&str; 10] = [
    "run",
    "lion",
    "--runs",
    "40",
    "--trials",
    "1500",
    "--threads",
    "1",
    "--quiet",
    "--out",
];

/// Starts a run, waits until `after` runs are saved, stops it with `stop`, and waits (at most
/// [`EXIT_BOUND`], else it is killed and the test fails) for it to exit.
fn interrupted_run(
    dir: &Path,
    after: usize,
    stop: impl FnOnce(&mut std::process::Child),
) -> Stopped {
    let mut child = deictic()
        .args(LION_RUN)
        .arg(dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while saved_runs(dir) < after {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the run made no progress"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be stopped"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    stop(&mut child);
    wait_after_stop(child)
}

/// Waits (at most [`EXIT_BOUND`], else it is killed and the test fails) for a child that was just
/// stopped to exit, and collects its stderr.
fn wait_after_stop(mut child: std::process::Child) -> Stopped {
    let stopped = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if stopped.elapsed() > EXIT_BOUND {
            let _ = child.kill();
            let _ = child.wait();
            panic!("the run did not exit within {EXIT_BOUND:?} of being stopped");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let took = stopped.elapsed();
    // --quiet: stderr holds a few lines at most, so the pipe cannot fill and block the child.
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .expect("stderr is piped")
        .read_to_string(&mut stderr)
        .unwrap();
    Stopped {
        status,
        stderr,
        took,
    }
}

fn resume_matches_uninterrupted(
    name: &str,
    after: usize,
    stop: impl FnOnce(&mut std::process::Child),
) -> Stopped {
    let d = temp_dir(name);
    let stopped = interrupted_run(&d.join("cut"), after, stop);
    let saved = saved_runs(&d.join("cut"));
    assert!(
        saved >= after && saved < 40,
        "{saved} runs saved when stopped"
    );
    assert!(
        !d.join("cut").join("trials.csv").exists(),
        "no result before every run is done"
    );
    run_ok(&[&LION_RUN[..], &[d.join("cut").to_str().unwrap()]].concat());
    run_ok(&[&LION_RUN[..], &[d.join("whole").to_str().unwrap()]].concat());
    for file in ["trials.csv", "summary.csv"] {
        assert_eq!(
            read(&d.join("cut").join(file)),
            read(&d.join("whole").join(file)),
            "{file}"
        );
    }
    assert!(
        !d.join("cut").join("runs").exists(),
        "chunks are removed once assembled"
    );
    let _ = std::fs::remove_dir_all(&d);
    stopped
}

/// A run index in 1..=12 drawn from the test's process id, so repeated test runs stop at
/// different places.
fn some_run_index() -> usize {
    1 + (std::process::id() as usize * 7919) % 12
}

#[test]
fn a_run_killed_with_sigkill_resumes_to_the_same_bytes() {
    let stopped = resume_matches_uninterrupted("sigkill", some_run_index(), |c| c.kill().unwrap());
    assert!(!stopped.status.success());
}

/// Sends the signal `name` (`INT`, `TERM`, `HUP`) to the child with `kill`.
fn send(child: &std::process::Child, name: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success(), "kill -{name} failed");
}

/// Sends SIGINT (what Ctrl-C sends) to the child.
fn sigint(child: &mut std::process::Child) {
    send(child, "INT");
}

/// Sends SIGTERM (what `scancel` and a preempting scheduler send) to the child.
fn sigterm(child: &mut std::process::Child) {
    send(child, "TERM");
}

#[test]
fn a_run_interrupted_with_sigint_stops_says_how_to_resume_and_resumes() {
    interrupted_with("sigint", sigint);
}

#[test]
fn a_run_stopped_with_sigterm_stops_as_with_ctrl_c_and_resumes() {
    interrupted_with("sigterm", sigterm);
}

/// A run started with SIGHUP ignored (as `nohup` starts it) keeps SIGHUP ignored: a closed
/// terminal does not stop it, and it finishes.
#[cfg(unix)]
#[test]
fn a_run_started_under_nohup_is_not_stopped_by_sighup() {
    let d = temp_dir("nohup");
    let out = d.join("run");
    // `trap '' HUP` ignores SIGHUP, and exec keeps it ignored, as nohup does.
    let mut child = Command::new("sh")
        .arg("-c")
        .arg("trap '' HUP; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_deictic"))
        .args(LION_RUN)
        .arg(&out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while saved_runs(&out) < 2 {
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        assert!(child.try_wait().unwrap().is_none(), "ended too soon");
        std::thread::sleep(Duration::from_millis(2));
    }
    send(&child, "HUP");
    let status = child.wait().unwrap();
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    assert!(status.success(), "{status:?}: {stderr}");
    assert!(out.join("trials.csv").is_file(), "{stderr}");
    let _ = std::fs::remove_dir_all(&d);
}

/// A run stopped by `signal` (SIGINT or SIGTERM) part-way exits with code 1, says how many runs
/// are saved and how to resume, and resumes to the bytes of an uninterrupted run.
fn interrupted_with(name: &str, signal: fn(&mut std::process::Child)) {
    let stopped = resume_matches_uninterrupted(name, some_run_index(), signal);
    assert_eq!(
        stopped.status.code(),
        Some(1),
        "{name} is not success; stderr: {}",
        stopped.stderr
    );
    for needle in [
        "interrupted:",
        "of 40 runs are saved in",
        "cut",
        "run the same command again to resume",
    ] {
        assert!(
            stopped.stderr.contains(needle),
            "stderr should contain {needle:?}:\n{}",
            stopped.stderr
        );
    }
    assert!(
        stopped.took < EXIT_BOUND,
        "exited {:?} after {name}",
        stopped.took
    );
}

/// Ctrl-C stops a long run part-way (the stop flag is checked before every trial): one run of
/// two million trials would take minutes, but the program exits within [`EXIT_BOUND`] of the
/// signal, saving nothing and saying how to resume.
#[test]
fn sigint_stops_a_long_run_part_way_through_its_trials() {
    let dir = temp_dir("sigint-long");
    let mut child = deictic()
        .args([
            "run",
            "lion",
            "--runs",
            "1",
            "--trials",
            "2000000",
            "--threads",
            "1",
            "--quiet",
            "--out",
        ])
        .arg(&dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "two million trials ended within 1.5 s"
    );
    sigint(&mut child);
    let stopped = wait_after_stop(child);
    assert_eq!(stopped.status.code(), Some(1), "{}", stopped.stderr);
    assert!(
        stopped
            .stderr
            .contains("interrupted: 0 of 1 runs are saved"),
        "{}",
        stopped.stderr
    );
    assert!(
        stopped.took < EXIT_BOUND,
        "exited {:?} after SIGINT",
        stopped.took
    );
    assert_eq!(saved_runs(&dir), 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_one_machine_script_merges_its_shards_and_stops_when_one_fails() {
    // docs/cluster/parallel.sh with its plain loop (PARALLEL=none, whether or not GNU parallel
    // is installed): background jobs, then merge and report. Its results are the bytes of a
    // whole run.
    let d = temp_dir("parallel-sh");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/cluster/parallel.sh");
    let script_run = |runs: &str| {
        Command::new("bash")
            .arg(&script)
            .current_dir(&d)
            .env("PARALLEL", "none")
            .env("DEICTIC", env!("CARGO_BIN_EXE_deictic"))
            .env("EXPERIMENT", "lion")
            .env("SHARDS", "3")
            .env("JOBS", "2")
            .env("EXTRA_ARGS", format!("--runs {runs} --trials 40"))
            .output()
            .unwrap()
    };
    // Shard 1's folder holds a shard of another config: only that shard fails, and the script
    // stops before the merge.
    let other = d.join("shards/lion/1").display().to_string();
    run_ok(&[
        "run", "random", "--runs", "5", "--trials", "40", "--shard", "1/3", "--quiet", "--out",
        &other,
    ]);
    let out = script_run("5");
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("not merging"));
    assert!(!d.join("results").exists(), "nothing merged");
    std::fs::remove_dir_all(d.join("shards/lion/1")).unwrap();
    let out = script_run("5");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let whole = d.join("whole");
    let whole_s = whole.display().to_string();
    run_ok(&[
        "run", "lion", "--runs", "5", "--trials", "40", "--quiet", "--out", &whole_s,
    ]);
    for f in ["trials.csv", "summary.csv", "config.toml"] {
        assert!(
            read(&d.join("results/lion").join(f)) == read(&whole.join(f)),
            "{f}"
        );
    }
    assert!(d.join("results/lion/report.md").is_file());
    // Another run count: every shard refuses its folder (saved runs of another config), so the
    // script must stop before merging the old shards.
    let out = script_run("7");
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let config = String::from_utf8(read(&d.join("results/lion/config.toml"))).unwrap();
    assert!(
        config.contains("\nruns = 5\n"),
        "the results stay those of 5 runs"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_report_names_the_shards_and_unfinished_runs_it_leaves_out() {
    let d = temp_dir("report-unfinished");
    let s = |p: &str| d.join(p).display().to_string();
    let small = ["--runs", "2", "--trials", "20", "--quiet"];
    run_ok(&[&["run", "lion", "--out", &s("lion")][..], &small].concat());
    run_ok(
        &[
            &["run", "plain-q", "--shard", "0/2", "--out", &s("plain-q")][..],
            &small,
        ]
        .concat(),
    );
    // An interrupted run: saved runs, no results (its shard.json-less folder, made by hand).
    run_ok(
        &[
            &["run", "random", "--shard", "0/2", "--out", &s("random")][..],
            &small,
        ]
        .concat(),
    );
    std::fs::remove_file(d.join("random/shard.json")).unwrap();
    // A seed folder's shard is named too: its results would be pooled. Alone in its seed
    // folder, it is the error.
    let seed = |name: &str| s(&format!("seed-777/{name}"));
    run_ok(
        &[
            &[
                "run",
                "lion",
                "--seed",
                "777",
                "--shard",
                "1/2",
                "--out",
                &seed("lion"),
            ][..],
            &small,
        ]
        .concat(),
    );
    let out = deictic().args(["report", &s("")]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("seed-777: a seed folder with no results yet"),
        "{err}"
    );
    assert!(
        err.contains("seed-777/lion (a shard: join the shards"),
        "{err}"
    );
    std::fs::remove_dir_all(d.join("seed-777/lion")).unwrap();
    run_ok(
        &[
            &["run", "lion", "--seed", "777", "--out", &seed("lion")][..],
            &small,
        ]
        .concat(),
    );
    run_ok(
        &[
            &[
                "run",
                "random",
                "--seed",
                "777",
                "--shard",
                "1/2",
                "--out",
                &seed("random"),
            ][..],
            &small,
        ]
        .concat(),
    );
    run_ok(&["report", &s("")]);
    let md = String::from_utf8(read(&d.join("report.md"))).unwrap();
    let note = md
        .lines()
        .find(|l| l.starts_with("Not in this report"))
        .unwrap_or_else(|| panic!("no note in:\n{md}"));
    assert!(note.contains("`plain-q` (a shard"), "{note}");
    assert!(
        note.contains("`random` (saved runs of a run not finished"),
        "{note}"
    );
    assert!(note.contains("`seed-777/random` (a shard"), "{note}");
    assert!(!note.contains("`lion`"), "{note}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn results_replaced_with_force_keep_no_figure_of_the_old_ones() {
    let d = temp_dir("stale-figures");
    let x = d.join("x").display().to_string();
    let small = ["--runs", "2", "--trials", "20", "--quiet", "--out", &x];
    run_ok(&[&["run", "lion"][..], &small].concat());
    run_ok(&["report", &x]);
    assert!(d.join("x/fig14.svg").is_file() && d.join("x/report.md").is_file());
    // The random agent has no value estimates, so no Figure 14.
    run_ok(&[&["run", "random", "--force"][..], &small].concat());
    assert!(
        !d.join("x/report.md").exists(),
        "lion's report of results that are gone"
    );
    run_ok(&["report", &x]);
    assert!(!d.join("x/fig14.svg").exists() && d.join("x/fig10.svg").is_file());
    let md = String::from_utf8(read(&d.join("x/report.md"))).unwrap();
    assert!(md.starts_with("# random\n"), "{md}");
    let _ = std::fs::remove_dir_all(&d);
}
