//! Running an experiment end to end, resumably and in shards.
//!
//! Each finished run is saved at once to `DIR/runs/run-NNNNNN.csv` (atomically: a temporary file,
//! then a rename; its evaluation trials, with `[evaluation]`, first to `DIR/runs/eval-NNNNNN.csv`), so an interrupted experiment (Ctrl-C, SIGKILL, a lost node) started again with
//! the same command skips the runs already saved and ends with the same bytes as an uninterrupted
//! one. When every run is saved, the result folder is assembled (see [`crate::output`]) and the
//! chunks are removed. With a shard `I/N` only the runs `r` with `r % N == I` are run and their
//! chunks kept, with a `shard.json`; `deictic merge` assembles the shards.
//!
//! Beside the chunks, `runs/config.toml` holds the config and `runs/code.json` the code that saved
//! them ([`CodeStamp`]: crate version and [`code_fingerprint`]); a resume with another config or
//! other code is refused, so records of two programs are never mixed.

use crate::config::{Experiment, ExperimentConfig, TaskConfig};
use crate::output::{
    chain_csv, checksum, code_fingerprint, evaluation_csv, read_chain_bytes, read_evaluation_bytes,
    read_manifest, read_trials_bytes, trials_csv, write_atomic, write_atomic_with, write_folder,
    FolderData, Manifest, OutputError, RunData, Sink,
};
use crate::records::{EvaluationRecord, SummarySums};
use crate::runner::{run_blocks_run_records, run_chain_run_until, thread_pool, DecisionLabels};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// A shard `index/count` of an experiment's runs: the runs `r` with `r % count == index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard's index, `0..count`.
    pub index: u32,
    /// Number of shards (≥ 1).
    pub count: u32,
}

impl Shard {
    /// Parses `I/N` with `0 ≤ I < N`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = || format!("invalid --shard {text:?}: write I/N with 0 <= I < N, e.g. 0/4");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (u32, u32) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// The runs of this shard among `0..runs`.
    ///
    /// # Panics
    ///
    /// If `count` is 0, which [`Shard::parse`] refuses (the fields are public, so a `Shard` built
    /// by hand is not checked).
    pub fn runs(&self, runs: u32) -> Vec<u32> {
        assert!(
            self.count > 0,
            "a shard of 0 shards (Shard::count must be >= 1)"
        );
        (self.index..runs).step_by(self.count as usize).collect()
    }
}

impl std::fmt::Display for Shard {
    /// `I/N`, as `--shard` takes it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What a shard folder records beside its chunks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardManifest {
    /// The experiment's full config.
    pub config: ExperimentConfig,
    /// Which shard this is.
    pub shard: Shard,
    /// The runs it holds.
    pub runs: Vec<u32>,
    /// Wall time of the shard's run in seconds, for the merged manifest: of the invocation that
    /// finished it, plus those that ran it again once finished (an invocation interrupted before
    /// the shard finished is not counted); 0 in shard folders written before it was recorded.
    #[serde(default)]
    pub wall_time_s: f64,
    /// Worker threads the shard used; 0 if not recorded.
    #[serde(default)]
    pub threads: usize,
    /// Peak resident memory of the shard's process in KiB (Linux `VmHWM`); 0 if unknown.
    #[serde(default)]
    pub peak_rss_kib: u64,
}

/// The code that saved a folder's runs or wrote its results: stored as `runs/code.json`, and in
/// `manifest.json` (`crate_version`, `code_fingerprint`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CodeStamp {
    /// deictic-experiments version (`CARGO_PKG_VERSION`).
    pub crate_version: String,
    /// [`code_fingerprint`] of the build.
    pub code_fingerprint: String,
}

impl CodeStamp {
    /// The stamp of this build.
    pub fn current() -> Self {
        Self {
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            code_fingerprint: code_fingerprint().to_string(),
        }
    }

    /// The stamp recorded in a result folder's manifest.
    pub fn of_manifest(manifest: &Manifest) -> Self {
        Self {
            crate_version: manifest.crate_version.clone(),
            code_fingerprint: manifest.code_fingerprint.clone(),
        }
    }

    /// What differs between `self` (saved) and `now`, e.g. `crate version 0.1.0 saved them, this
    /// is 0.2.0`, or `None` if they are the same code. An empty fingerprint (not recorded) differs.
    pub fn difference(&self, now: &CodeStamp) -> Option<String> {
        let mut parts = Vec::new();
        if self.crate_version != now.crate_version {
            parts.push(format!(
                "crate version {} saved them, this is {}",
                self.crate_version, now.crate_version
            ));
        }
        if self.code_fingerprint != now.code_fingerprint {
            let saved = if self.code_fingerprint.is_empty() {
                "none recorded"
            } else {
                &self.code_fingerprint
            };
            parts.push(format!(
                "code fingerprint {saved} saved them, this build's is {}",
                now.code_fingerprint
            ));
        }
        (!parts.is_empty()).then(|| parts.join("; "))
    }
}

/// Why the results in a complete result folder must not be kept as this build's: they were
/// written by other code (crate version or [`code_fingerprint`] differs, or none was recorded).
/// `None` if the manifest's code is this build's. For the caller's "nothing to do" check.
pub fn results_code_mismatch(manifest: &Manifest) -> Option<String> {
    other_code_results(manifest).map(|what| format!("holds {what}"))
}

/// [`results_code_mismatch`]'s phrase after "holds": `results of other code (...)`.
fn other_code_results(manifest: &Manifest) -> Option<String> {
    CodeStamp::of_manifest(manifest)
        .difference(&CodeStamp::current())
        .map(|why| format!("results of other code ({why})"))
}

/// A folder that a command must not resume or write into: saved runs of another config or of
/// other code ([`RunError::OtherConfig`]), or something a run would overwrite or delete
/// ([`RunError::Occupied`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mismatch {
    /// The result folder.
    pub dir: PathBuf,
    /// What differs or is in the way, as a phrase after "holds saved runs" (`of a different
    /// config`, or `of other code (...)` naming the versions or fingerprints) or after "holds"
    /// (a file named `runs` where the saved runs go, ...).
    pub what: String,
}

/// Why a run did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Writing or reading result files failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The user interrupted; finished runs are saved.
    #[error("interrupted: {done} of {total} runs are saved in {dir}; run the same command again to resume")]
    Interrupted {
        /// Runs saved.
        done: usize,
        /// Runs wanted.
        total: usize,
        /// Where they are.
        dir: PathBuf,
    },
    /// The folder holds saved runs of a different config or of other code; nothing was changed.
    #[error("{}: holds saved runs {}; choose another folder or pass --force to discard them and start over", .0.dir.display(), .0.what)]
    OtherConfig(Mismatch),
    /// The folder holds something else a run would overwrite or delete (a file named `runs`, a
    /// `runs/` folder that is not saved runs, or for a shard another shard or assembled
    /// results); nothing was changed. `what` is a phrase after "holds".
    #[error("{}: holds {}; choose another folder or pass --force to discard it and start over", .0.dir.display(), .0.what)]
    Occupied(Mismatch),
    /// Shards to merge do not fit together.
    #[error("{0}")]
    Merge(String),
    /// Another process (a `deictic run` or `merge`) is writing into the folder now
    /// ([`FolderLock`]); nothing was changed.
    #[error("{}: another deictic process is writing into it (a run or merge in progress); wait for it to finish or choose another folder", .0.display())]
    Busy(PathBuf),
}

/// An exclusive lock on a result folder while a run or a merge writes into it: an advisory
/// `flock` on the folder itself, released when the lock is dropped or the process dies (a
/// killed run leaves no stale lock). Two runs into one folder would otherwise mix their saved
/// runs and leave debris. Best effort: where the folder cannot be opened or locked (a file
/// system without locks, a platform that cannot open folders), nothing is locked; and a lock
/// on a folder is seen by the processes of one machine only (NFS, for one, keeps directory
/// locks on the client), so two nodes writing into one shared folder are not stopped.
#[derive(Debug)]
pub struct FolderLock {
    /// The open folder holding the lock (`None`: nothing could be locked).
    _held: Option<std::fs::File>,
}

impl FolderLock {
    /// Creates `dir` if needed and locks it, or [`RunError::Busy`] if another process holds it.
    pub fn acquire(dir: &Path) -> Result<Self, RunError> {
        std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let Ok(file) = std::fs::File::open(dir) else {
            return Ok(Self { _held: None });
        };
        // A few tries: another process's `is_held` holds the lock shared for an instant.
        for attempt in 0..10 {
            match file.try_lock() {
                Ok(()) => return Ok(Self { _held: Some(file) }),
                Err(std::fs::TryLockError::WouldBlock) if attempt < 9 => {
                    std::thread::sleep(std::time::Duration::from_millis(20));
                }
                Err(std::fs::TryLockError::WouldBlock) => break,
                Err(std::fs::TryLockError::Error(_)) => return Ok(Self { _held: None }),
            }
        }
        Err(RunError::Busy(dir.to_path_buf()))
    }

    /// Whether another process holds `dir`'s lock now (a folder that does not exist is not
    /// locked); a shared lock taken and dropped at once, and nothing is created.
    pub fn is_held(dir: &Path) -> bool {
        std::fs::File::open(dir)
            .is_ok_and(|f| matches!(f.try_lock_shared(), Err(std::fs::TryLockError::WouldBlock)))
    }
}

/// Removes a shard's saved runs and its `shard.json` from `out` (what `--force` discards).
fn discard_shard(out: &Path) {
    let _ = std::fs::remove_dir_all(out.join("runs"));
    let _ = std::fs::remove_file(out.join("shard.json"));
}

/// The file in `runs/` that names the shard whose runs are saved there (`I/N`), written when the
/// shard starts, so that another shard is not run into an unfinished one's folder.
const SHARD_STARTED: &str = "shard";

/// What in a result folder a run must not overwrite or delete without `force`, besides saved
/// runs of another config or of other code ([`saved_runs_mismatch`]).
#[derive(Clone, Debug, PartialEq, Eq)]
enum InTheWay {
    /// A file named `runs` where the saved runs go.
    RunsFile,
    /// A `runs/` folder with files in it but neither `runs/config.toml` nor `runs/code.json`
    /// (which a run writes first): not saved runs, and a run deletes `runs/` when it assembles
    /// the folder.
    ForeignRuns,
    /// For a shard: the finished shard `theirs` of another index or count (its `shard.json`
    /// would be overwritten and its chunks mixed with this shard's).
    OtherShard(Shard),
    /// For a shard: the saved runs of the unfinished shard `theirs` of another index or count
    /// (`runs/shard`, written when a shard starts): this shard's `shard.json` would strand them.
    UnfinishedShard(Shard),
    /// For a shard: a `shard.json` that cannot be read.
    UnreadableShard,
    /// For a shard: the assembled results of an experiment (`manifest.json`).
    Assembled,
    /// For the whole experiment: results it must not overwrite, a `manifest.json` of another
    /// config or of other code, or one that cannot be read (checked under the folder's lock, so
    /// that no other process can write them between a caller's check and the run); the phrase
    /// after "holds".
    OtherResults(String),
}

impl InTheWay {
    /// What is in the way in `out` for a run of `shard` (`None`: the whole experiment), if
    /// anything.
    fn of(out: &Path, config: &Experiment, shard: Option<Shard>) -> Option<Self> {
        let runs_dir = out.join("runs");
        if runs_dir.exists() && !runs_dir.is_dir() {
            return Some(Self::RunsFile);
        }
        let has_files = || std::fs::read_dir(&runs_dir).is_ok_and(|mut d| d.next().is_some());
        let ours = |f: &str| runs_dir.join(f).is_file();
        if runs_dir.is_dir() && !ours("config.toml") && !ours("code.json") && has_files() {
            return Some(Self::ForeignRuns);
        }
        if shard.is_none() && out.join("manifest.json").is_file() {
            return match read_manifest(out) {
                Ok(m) if m.config != *config.config() => Some(Self::OtherResults(
                    "the results of a different config".to_string(),
                )),
                Ok(m) => other_code_results(&m).map(Self::OtherResults),
                Err(e) => Some(Self::OtherResults(format!(
                    "a manifest.json that cannot be read ({e})"
                ))),
            };
        }
        let shard = shard?;
        if out.join("manifest.json").is_file() {
            return Some(Self::Assembled);
        }
        let path = out.join("shard.json");
        if !path.exists() {
            // Unfinished: the shard whose runs are saved, if one was started here.
            let started = std::fs::read_to_string(runs_dir.join(SHARD_STARTED)).ok()?;
            return match Shard::parse(started.trim()) {
                Ok(theirs) if theirs == shard => None,
                Ok(theirs) => Some(Self::UnfinishedShard(theirs)),
                Err(_) => Some(Self::UnreadableShard),
            };
        }
        let theirs = std::fs::read_to_string(&path)
            .ok()
            .and_then(|t| serde_json::from_str::<ShardManifest>(&t).ok());
        match theirs {
            Some(m) if m.shard == shard => None,
            Some(m) => Some(Self::OtherShard(m.shard)),
            None => Some(Self::UnreadableShard),
        }
    }

    /// The phrase after "holds" in [`RunError::Occupied`], for a run of `shard`.
    fn what(&self, shard: Option<Shard>) -> String {
        let own = shard.map_or_else(String::new, |s| format!("shard {s}"));
        match self {
            Self::RunsFile => "a file named `runs` where the saved runs go".to_string(),
            Self::ForeignRuns => "a runs/ folder that is not saved runs (no runs/config.toml), \
                                  which the run would delete"
                .to_string(),
            Self::OtherShard(theirs) => {
                format!("the finished shard {theirs}; {own} goes into a folder of its own")
            }
            Self::UnfinishedShard(theirs) => format!(
                "the saved runs of the unfinished shard {theirs} (runs/{SHARD_STARTED}); resume \
                 that shard here, and run {own} in a folder of its own"
            ),
            Self::UnreadableShard => {
                format!("a shard.json or runs/{SHARD_STARTED} that cannot be read")
            }
            Self::Assembled => {
                format!(
                    "the assembled results of an experiment; {own} goes into a folder of its own"
                )
            }
            Self::OtherResults(what) => what.clone(),
        }
    }

    /// With `--force`: removes what is in the way (nothing for [`InTheWay::Assembled`]: the
    /// shard is written beside the results).
    fn discard(&self, out: &Path) {
        let runs_dir = out.join("runs");
        match self {
            Self::RunsFile => {
                let _ = std::fs::remove_file(&runs_dir);
            }
            Self::ForeignRuns => {
                let _ = std::fs::remove_dir_all(&runs_dir);
            }
            Self::OtherShard(_) | Self::UnfinishedShard(_) | Self::UnreadableShard => {
                discard_shard(out);
            }
            // The new results replace them: `write_folder` removes the old manifest first.
            Self::Assembled | Self::OtherResults(_) => {}
        }
    }
}

/// Why the saved runs in `runs_dir` must not be resumed by this build for `config`, if so.
fn saved_runs_mismatch(runs_dir: &Path, config: &Experiment) -> Option<String> {
    let text = std::fs::read_to_string(runs_dir.join("config.toml")).ok()?;
    if text != config.to_toml() {
        return Some("of a different config".to_string());
    }
    let code = runs_dir.join("code.json");
    let why = match std::fs::read_to_string(&code) {
        Err(_) => {
            "with no record of the code that saved them (runs/code.json is missing: an older \
             deictic saved them)"
                .to_string()
        }
        Ok(text) => match serde_json::from_str::<CodeStamp>(&text) {
            Err(e) => format!("with an unreadable runs/code.json ({e})"),
            Ok(saved) => saved.difference(&CodeStamp::current())?,
        },
    };
    Some(format!("of other code ({why})"))
}

/// The code stamp of a shard folder's saved runs, if recorded.
fn saved_code(dir: &Path) -> Option<CodeStamp> {
    let text = std::fs::read_to_string(dir.join("runs").join("code.json")).ok()?;
    serde_json::from_str(&text).ok()
}

fn chunk_path(dir: &Path, run: u32) -> PathBuf {
    dir.join("runs").join(format!("run-{run:06}.csv"))
}

/// The chunk of a run's evaluation trials, saved before its [`chunk_path`] so that a saved run
/// always has it.
fn eval_chunk_path(dir: &Path, run: u32) -> PathBuf {
    dir.join("runs").join(format!("eval-{run:06}.csv"))
}

/// A saved run's evaluation records, if its evaluation chunk exists and is complete for `config`
/// (an empty list without `[evaluation]`).
fn read_eval_chunk(
    dir: &Path,
    config: &ExperimentConfig,
    run: u32,
) -> Option<Vec<EvaluationRecord>> {
    let Some(e) = config.evaluation else {
        return Some(Vec::new());
    };
    let path = eval_chunk_path(dir, run);
    let recs = read_evaluation_bytes(&std::fs::read(&path).ok()?, &path).ok()?;
    let points = config.evaluation_points();
    let complete = recs.len() == points.len() * e.trials as usize
        && recs.iter().enumerate().all(|(i, r)| {
            r.run == run
                && r.after == points[i / e.trials as usize]
                && r.trial == (i % e.trials as usize) as u32
        });
    complete.then_some(recs)
}

/// A saved run's records, if its chunk exists and is complete for `config`, with the chunk's
/// bytes as read.
fn read_chunk_bytes(dir: &Path, config: &ExperimentConfig, run: u32) -> Option<(RunData, Vec<u8>)> {
    let bytes = std::fs::read(chunk_path(dir, run)).ok()?;
    // Every trial of the run, in order: record t is trial t of run `run`.
    let complete = |keys: &mut dyn ExactSizeIterator<Item = (u32, u32)>| {
        keys.len() == config.trials as usize
            && keys
                .enumerate()
                .all(|(t, (r, trial))| r == run && trial == t as u32)
    };
    let data = match config.task {
        TaskConfig::Blocks { .. } => {
            let recs = read_trials_bytes(&bytes, &chunk_path(dir, run)).ok()?;
            if !complete(&mut recs.iter().map(|r| (r.run, r.trial))) {
                return None;
            }
            let evaluation = read_eval_chunk(dir, config, run)?;
            RunData::Blocks {
                trials: recs,
                evaluation,
            }
        }
        TaskConfig::Chain { .. } => {
            let recs = read_chain_bytes(&bytes, &chunk_path(dir, run)).ok()?;
            if !complete(&mut recs.iter().map(|r| (r.run, r.trial))) {
                return None;
            }
            RunData::Chain(recs)
        }
    };
    Some((data, bytes))
}

fn chunk_bytes(data: &RunData) -> Vec<u8> {
    match data {
        RunData::Blocks { trials, .. } => trials_csv(trials),
        RunData::Chain(r) => chain_csv(r),
    }
}

/// How far a [`run_and_write_with`] call has got, for a progress display on another thread: the
/// caller polls it (the runner only counts, it draws nothing). Counts are of trials.
#[derive(Debug, Default)]
pub struct Progress {
    /// Trials finished, including those of runs saved before this call.
    pub done: AtomicU64,
    /// Trials wanted (set before the first run starts).
    pub total: AtomicU64,
    /// Set when [`run_and_write_with`] returns, whatever it returns (results, a shard, a refusal,
    /// an interrupt or an error).
    pub finished: AtomicBool,
}

/// Sets its flag when dropped: [`Progress::finished`] on every way out of [`run_and_write_with`].
struct SetOnDrop<'a>(&'a AtomicBool);

impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// How to run.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions<'a> {
    /// Worker threads (results do not depend on it; 0 counts as 1).
    pub threads: usize,
    /// Run only this shard.
    pub shard: Option<Shard>,
    /// Discard saved runs of a different config or other code instead of refusing.
    pub force: bool,
    /// Counters for a progress display, if any.
    pub progress: Option<&'a Progress>,
    /// A flag that, once set (e.g. by a Ctrl-C handler), stops the runs: those in progress are
    /// abandoned at their next trial, the saved ones kept, and [`RunError::Interrupted`] returned.
    pub interrupt: Option<&'a AtomicBool>,
}

/// What the assembly of a result folder keeps of each saved run instead of its records: the
/// length of its chunk (which holds this build's bytes of the run, so that the data file is the
/// chunks' rows joined), its evaluation trials and its internal actions; and, for a blocks
/// experiment, the summary's sums over every run added so far (whole numbers, so the order the
/// runs finish in does not matter).
struct Folder {
    /// Per saved run.
    runs: Mutex<BTreeMap<u32, SavedRun>>,
    /// The summary's sums (blocks experiments).
    sums: Option<Mutex<SummarySums>>,
}

/// What [`Folder`] keeps of one saved run.
struct SavedRun {
    /// Where its rows of the data file are.
    chunk: Chunk,
    /// Its evaluation trials.
    evaluation: Vec<EvaluationRecord>,
    /// Its internal actions.
    internal_actions: u64,
}

/// Where the data file's rows of one run come from when a result folder is assembled.
enum Chunk {
    /// A saved chunk holding this build's bytes of the run: its path and [`checksum`], checked
    /// again as it is copied (a shard being merged is not locked, so it could change meanwhile).
    File(PathBuf, String),
    /// The run's bytes, for a chunk that reads the same but is written otherwise in a folder that
    /// is not this one's to rewrite (a shard being merged).
    Held(Vec<u8>),
}

impl Folder {
    fn new(config: &Experiment) -> Self {
        let sums = matches!(config.task, TaskConfig::Blocks { .. })
            .then(|| Mutex::new(SummarySums::new(config.trials)));
        Self {
            runs: Mutex::default(),
            sums,
        }
    }

    /// Adds run `run`, whose rows of the data file, [`chunk_bytes`] of `data`, are in `chunk`.
    fn add(&self, run: u32, data: RunData, chunk: Chunk) {
        let actions = data.internal_actions();
        let evaluation = match data {
            RunData::Blocks { trials, evaluation } => {
                if let Some(sums) = &self.sums {
                    sums.lock()
                        .expect("no worker panics holding it")
                        .add(&trials);
                }
                evaluation
            }
            RunData::Chain(_) => Vec::new(),
        };
        self.runs
            .lock()
            .expect("no worker panics holding it")
            .insert(
                run,
                SavedRun {
                    chunk,
                    evaluation,
                    internal_actions: actions,
                },
            );
    }

    /// Adds run `run`, saved before as `saved` and read back as `data`: its chunk is first
    /// rewritten with this build's bytes if it reads the same but is written otherwise (a
    /// hand-edited chunk with leading zeros, say), so that the result is that of an uninterrupted
    /// run.
    fn add_saved(
        &self,
        out: &Path,
        run: u32,
        data: RunData,
        saved: &[u8],
    ) -> Result<(), OutputError> {
        let bytes = chunk_bytes(&data);
        if saved != &bytes[..] {
            write_atomic_with(&chunk_path(out, run), &bytes, false)?;
        }
        self.add(
            run,
            data,
            Chunk::File(chunk_path(out, run), checksum(&bytes)),
        );
        Ok(())
    }

    /// Adds run `run` of a shard folder `dir` being merged, saved there as `saved` and read back
    /// as `data`: a chunk written otherwise than this build writes it is not rewritten in the
    /// shard, its bytes are held instead.
    fn add_from_shard(&self, dir: &Path, run: u32, data: RunData, saved: &[u8]) {
        let bytes = chunk_bytes(&data);
        let chunk = if saved == &bytes[..] {
            Chunk::File(chunk_path(dir, run), checksum(&bytes))
        } else {
            Chunk::Held(bytes)
        };
        self.add(run, data, chunk);
    }

    /// Writes the result folder of the runs `wanted` (every one added) to `out`: the data file
    /// as the header and then each chunk's rows, in run order, read one chunk at a time; the
    /// manifest's peak memory at least `other_peak_kib` (that of the shards of a merge).
    fn write(
        self,
        out: &Path,
        config: &Experiment,
        wanted: &[u32],
        wall_time_s: f64,
        threads: usize,
        other_peak_kib: u64,
    ) -> Result<Manifest, OutputError> {
        let runs = self.runs.into_inner().expect("the workers are done");
        let sums = self
            .sums
            .map(|s| s.into_inner().expect("the workers are done"));
        let mut evaluation = Vec::new();
        let mut internal_actions = 0;
        for r in wanted {
            let saved = runs.get(r).ok_or_else(|| {
                OutputError::malformed(chunk_path(out, *r), "saved run is incomplete")
            })?;
            evaluation.extend_from_slice(&saved.evaluation);
            internal_actions += saved.internal_actions;
        }
        let blocks = matches!(config.task, TaskConfig::Blocks { .. });
        let write_data = |sink: &mut Sink<'_>| -> std::io::Result<()> {
            if wanted.is_empty() {
                let empty = if blocks {
                    trials_csv(&[])
                } else {
                    chain_csv(&[])
                };
                return sink(&empty);
            }
            for (i, r) in wanted.iter().enumerate() {
                let read;
                let bytes: &[u8] = match &runs[r].chunk {
                    Chunk::Held(bytes) => bytes,
                    Chunk::File(path, sum) => {
                        read = std::fs::read(path)?;
                        if checksum(&read) != *sum {
                            return Err(std::io::Error::other(format!(
                                "{}: changed while the result folder was assembled",
                                path.display()
                            )));
                        }
                        &read
                    }
                };
                // Every chunk opens with the data file's header line; the first one's is kept.
                let rows = bytes.iter().position(|&b| b == b'\n').map_or(0, |n| n + 1);
                sink(if i == 0 { bytes } else { &bytes[rows..] })?;
            }
            Ok(())
        };
        let folder = FolderData {
            data_file: if blocks { "trials.csv" } else { "chain.csv" },
            write_data: &write_data,
            blocks: sums.as_ref().map(|s| (s, &evaluation[..])),
            internal_actions,
        };
        write_folder(out, config, folder, wall_time_s, threads, other_peak_kib)
    }
}

/// Runs the runs of `config` not yet saved in `out/runs/`, saving each as it finishes; then (for a
/// whole experiment) assembles the result folder, or (for a shard) writes `shard.json`.
/// Returns the manifest of the assembled folder, or `None` for a shard.
pub fn run_and_write_with(
    config: &Experiment,
    out: &Path,
    options: RunOptions<'_>,
) -> Result<Option<Manifest>, RunError> {
    let start = Instant::now();
    let own_progress = Progress::default();
    let progress = options.progress.unwrap_or(&own_progress);
    let _finished = SetOnDrop(&progress.finished);
    let wanted: Vec<u32> = match options.shard {
        Some(s) => s.runs(config.runs),
        None => (0..config.runs).collect(),
    };
    // Held until the run returns: what follows reads and writes the folder.
    let _lock = FolderLock::acquire(out)?;
    let runs_dir = out.join("runs");
    let saved_config = runs_dir.join("config.toml");
    if let Some(in_the_way) = InTheWay::of(out, config, options.shard) {
        if !options.force {
            return Err(RunError::Occupied(Mismatch {
                dir: out.to_path_buf(),
                what: in_the_way.what(options.shard),
            }));
        }
        in_the_way.discard(out);
    }
    if let Some(what) = saved_runs_mismatch(&runs_dir, config) {
        if !options.force {
            return Err(RunError::OtherConfig(Mismatch {
                dir: out.to_path_buf(),
                what,
            }));
        }
        let _ = std::fs::remove_dir_all(&runs_dir);
    }
    std::fs::create_dir_all(&runs_dir).map_err(|source| OutputError::Io {
        path: runs_dir.clone(),
        source,
    })?;
    // The code first: saved runs with a config.toml but no code.json are an older program's.
    let stamp = serde_json::to_string_pretty(&CodeStamp::current()).expect("stamps serialize");
    write_atomic(&runs_dir.join("code.json"), stamp.as_bytes())?;
    write_atomic(&saved_config, config.to_toml().as_bytes())?;
    match options.shard {
        Some(shard) => write_atomic(
            &runs_dir.join(SHARD_STARTED),
            format!("{shard}\n").as_bytes(),
        )?,
        // The whole experiment takes over whatever shard's runs are saved here.
        None => {
            let _ = std::fs::remove_file(runs_dir.join(SHARD_STARTED));
        }
    }
    // Runs saved before are folded in now (and their chunks made this build's bytes); the rest
    // are to do.
    let folder = Folder::new(config);
    let mut todo = Vec::new();
    for &r in &wanted {
        match read_chunk_bytes(out, config, r) {
            Some((data, saved)) => folder.add_saved(out, r, data, &saved)?,
            None => todo.push(r),
        }
    }
    let never = AtomicBool::new(false);
    let interrupted = options.interrupt.unwrap_or(&never);
    let done_trials = &progress.done;
    done_trials.store(
        (wanted.len() - todo.len()) as u64 * config.trials as u64,
        Ordering::Relaxed,
    );
    progress.total.store(
        wanted.len() as u64 * config.trials as u64,
        Ordering::Relaxed,
    );
    let labels = match config.task {
        TaskConfig::Blocks { .. } => DecisionLabels::for_task(&config.task),
        TaskConfig::Chain { .. } => None,
    };
    let pool = thread_pool(options.threads).expect("a thread pool");
    // The caller's `compiled::with_direct` holds on the pool's threads too.
    let direct = crate::compiled::direct_here();
    pool.install(|| {
        todo.par_iter()
            .try_for_each(|&run| -> Result<(), OutputError> {
                if interrupted.load(Ordering::SeqCst) {
                    return Ok(());
                }
                // Checked before every trial: Ctrl-C does not wait for the rest of a long run.
                let data = crate::compiled::direct_if(direct, || match config.task {
                    TaskConfig::Blocks { .. } => run_blocks_run_records(
                        config,
                        run,
                        labels.as_ref(),
                        done_trials,
                        interrupted,
                    )
                    .map(|r| {
                        r.map(|r| RunData::Blocks {
                            trials: r.trials,
                            evaluation: r.evaluation,
                        })
                    }),
                    TaskConfig::Chain { .. } => {
                        run_chain_run_until(config, run, done_trials, interrupted)
                            .map(|r| r.map(RunData::Chain))
                    }
                })
                .expect("dispatched on the task kind");
                let Some(data) = data.filter(|_| !interrupted.load(Ordering::SeqCst)) else {
                    return Ok(()); // abandoned (stopped part-way, or just as it ended): rerun it
                };
                if let RunData::Blocks { evaluation, .. } = &data {
                    if config.evaluation.is_some() {
                        let bytes = evaluation_csv(evaluation);
                        write_atomic_with(&eval_chunk_path(out, run), &bytes, false)?;
                    }
                }
                let bytes = chunk_bytes(&data);
                write_atomic_with(&chunk_path(out, run), &bytes, false)?;
                folder.add(
                    run,
                    data,
                    Chunk::File(chunk_path(out, run), checksum(&bytes)),
                );
                Ok(())
            })
    })?;
    let saved: Vec<u32> = wanted
        .iter()
        .copied()
        .filter(|&r| chunk_path(out, r).is_file())
        .collect();
    if interrupted.load(Ordering::SeqCst) || saved.len() < wanted.len() {
        return Err(RunError::Interrupted {
            done: saved.len(),
            total: wanted.len(),
            dir: out.to_path_buf(),
        });
    }
    if let Some(shard) = options.shard {
        let mut manifest = ShardManifest {
            config: config.config().clone(),
            shard,
            runs: wanted,
            wall_time_s: start.elapsed().as_secs_f64(),
            threads: options.threads.max(1),
            peak_rss_kib: crate::output::peak_rss_kib(),
        };
        // The same shard finished here before (a job retried, or run again to check): what the
        // earlier invocation took counts too, so that the merged manifest keeps the compute.
        let earlier = std::fs::read_to_string(out.join("shard.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<ShardManifest>(&t).ok())
            .filter(|m| (m.shard, &m.config, &m.runs) == (shard, &manifest.config, &manifest.runs));
        if let Some(m) = earlier {
            manifest.wall_time_s += m.wall_time_s;
            manifest.threads = manifest.threads.max(m.threads);
            manifest.peak_rss_kib = manifest.peak_rss_kib.max(m.peak_rss_kib);
        }
        let json = serde_json::to_string_pretty(&manifest).expect("shard manifests serialize");
        write_atomic(&out.join("shard.json"), json.as_bytes())?;
        return Ok(None);
    }
    // The records are not held: the data file is streamed from the saved chunks, in run order,
    // and the summary comes from the sums of every run.
    let wall_time_s = start.elapsed().as_secs_f64();
    let manifest =
        pool.install(|| folder.write(out, config, &wanted, wall_time_s, options.threads, 0))?;
    let _ = std::fs::remove_dir_all(&runs_dir);
    // A shard's record, if the whole experiment was run in a shard's folder (its saved runs
    // taken over): the folder is now an assembled one, no longer a shard to merge.
    let _ = std::fs::remove_file(out.join("shard.json"));
    Ok(Some(manifest))
}

/// Runs `config` whole (no shard) and writes its result folder to `out`.
pub fn run_and_write(
    config: &Experiment,
    out: &Path,
    threads: usize,
) -> Result<Manifest, RunError> {
    let options = RunOptions {
        threads,
        ..RunOptions::default()
    };
    Ok(run_and_write_with(config, out, options)?.expect("a whole run assembles its folder"))
}

/// Merges shard folders (each written by `deictic run --shard I/N`) into one result folder `out`,
/// identical in its data files to an unsharded run.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<Manifest, RunError> {
    merge_with(shards, out, false)
}

/// [`merge`]; with `discard`, saved runs of another config in `out` (another experiment's
/// shard: its `runs/` and `shard.json`) are removed once the shards have been read and found to
/// fit, as `deictic merge --force` asks, so that the results do not land beside them.
pub fn merge_with(shards: &[PathBuf], out: &Path, discard: bool) -> Result<Manifest, RunError> {
    // The output folder is locked before anything is read, so that no run writes into it while
    // the shards are read; a refused merge removes the folder again if it made it (empty).
    let existed = out.exists();
    let lock = FolderLock::acquire(out)?;
    let merged = merge_locked(shards, out, discard);
    drop(lock);
    if merged.is_err() && !existed {
        let _ = std::fs::remove_dir(out);
    }
    merged
}

/// [`merge_with`] with the output folder locked.
fn merge_locked(shards: &[PathBuf], out: &Path, discard: bool) -> Result<Manifest, RunError> {
    let start = Instant::now();
    let mut config: Option<ExperimentConfig> = None;
    let mut owner: std::collections::BTreeMap<u32, PathBuf> = std::collections::BTreeMap::new();
    // What the shards took, for the merged manifest: their wall times summed, the most threads
    // and the largest peak memory of any.
    let (mut shards_wall_s, mut shards_threads, mut shards_peak_kib) = (0.0, 1, 0);
    for dir in shards {
        let path = dir.join("shard.json");
        let text = std::fs::read_to_string(&path).map_err(|e| {
            RunError::Merge(format!(
                "{}: {e} (is it a finished shard of `deictic run --shard`?)",
                path.display()
            ))
        })?;
        // A shard.json that exists but does not parse is damage (exit code 1), not bad input.
        let m: ShardManifest = serde_json::from_str(&text).map_err(|e| {
            OutputError::malformed(
                &path,
                format!("not a shard manifest ({e}); run that shard again"),
            )
        })?;
        shards_wall_s += m.wall_time_s;
        shards_threads = shards_threads.max(m.threads);
        shards_peak_kib = shards_peak_kib.max(m.peak_rss_kib);
        match &config {
            None => config = Some(m.config.clone()),
            Some(c) if *c != m.config => {
                let differs = match m.config.first_difference(c) {
                    Some((field, here, first)) => format!(" ({field}: {here} here, {first} there)"),
                    None => String::new(),
                };
                return Err(RunError::Merge(format!(
                    "{}: a different config from the first shard, {}{differs}",
                    dir.display(),
                    shards[0].display()
                )));
            }
            Some(_) => {}
        }
        for r in m.runs {
            if let Some(other) = owner.insert(r, dir.clone()) {
                return Err(RunError::Merge(format!(
                    "run {r} is in both {} and {}",
                    other.display(),
                    dir.display()
                )));
            }
        }
    }
    let config = config
        .ok_or_else(|| RunError::Merge("no shard folders given".into()))?
        .check()
        .map_err(|e| RunError::Merge(format!("the shards' config is invalid: {e}")))?;
    // The merged manifest names this build's code, so every shard must have been run by it.
    let now = CodeStamp::current();
    for dir in shards {
        let why = match saved_code(dir) {
            None => Some("no record of the code that ran it (runs/code.json)".to_string()),
            Some(saved) => saved.difference(&now),
        };
        if let Some(why) = why {
            return Err(RunError::Merge(format!(
                "{}: a shard of other code ({why}); run it again with this build, or merge with \
                 the build that ran the shards",
                dir.display()
            )));
        }
    }
    let missing: Vec<u32> = (0..config.runs)
        .filter(|r| !owner.contains_key(r))
        .collect();
    if !missing.is_empty() {
        return Err(RunError::Merge(format!(
            "runs missing from the shards: {} of {} (first: {})",
            missing.len(),
            config.runs,
            missing[0]
        )));
    }
    // The runs are read one at a time: what is kept of each is its sums, its evaluation trials
    // and where its rows are, and the data file is copied from the shards' chunks, so that a
    // merge's memory does not grow with the trials.
    let folder = Folder::new(&config);
    for (&r, dir) in &owner {
        // shard.json lists the run, so its chunk was saved: a missing or short one is damage.
        let (data, saved) = read_chunk_bytes(dir, &config, r).ok_or_else(|| {
            OutputError::malformed(
                chunk_path(dir, r),
                format!("run {r} is listed in shard.json but missing or incomplete"),
            )
        })?;
        folder.add_from_shard(dir, r, data, &saved);
    }
    let saved = std::fs::read_to_string(out.join("runs").join("config.toml")).ok();
    if discard && saved.is_some_and(|text| text != config.to_toml()) {
        discard_shard(out);
    }
    let wanted: Vec<u32> = (0..config.runs).collect();
    Ok(folder.write(
        out,
        &config,
        &wanted,
        shards_wall_s + start.elapsed().as_secs_f64(),
        shards_threads,
        shards_peak_kib,
    )?)
}
