//! Result folders: `config.toml`, `trials.csv` (blocks) or `chain.csv` (chain),
//! `summary.csv`, `evaluation.csv` (blocks experiments with `[evaluation]`), `manifest.json`. Every file is written to a temporary name and renamed into
//! place, so no reader sees a half-written file. The manifest records the full config, the seed
//! derivation, crate version, code fingerprint, git revision, wall time, thread count, peak memory
//! and a checksum of each data file.

use crate::checksum::FileHash;
pub use crate::checksum::Fnv1a;
use crate::config::{Experiment, ExperimentConfig};
use crate::records::{
    push_decimal, push_f64_display, EvaluationRecord, SummaryRow, SummarySums, TrialRecord,
    EVALUATION_HEADER, TRIAL_HEADER,
};
use crate::runner::ChainRecord;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// An error reading or writing a result folder.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file could not be written or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// A file's content is not what the toolkit writes.
    #[error("{path}: {message}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl OutputError {
    /// The error of a file whose content is not what the toolkit writes.
    pub fn malformed(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::Malformed {
            path: path.into(),
            message: message.into(),
        }
    }
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` to `path` atomically (a temporary file beside it, then a rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomic_with(path, bytes, true)
}

/// [`write_atomic`] for a file the user names (`deictic trace --html FILE`): a symbolic link is
/// written through, the file it names replaced and the link kept (a dangling link's target is
/// created); a link to something that is not a regular file is refused as [`write_atomic`]
/// refuses it.
pub fn write_atomic_through(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let mut target = path.to_path_buf();
    // Links to links are followed a few times; a loop of them ends in the refusal below.
    for _ in 0..16 {
        match fs::symlink_metadata(&target) {
            Ok(m) if m.file_type().is_symlink() => {
                let next = fs::read_link(&target).map_err(io_err(&target))?;
                target = match target.parent() {
                    Some(folder) if next.is_relative() => folder.join(next),
                    _ => next,
                };
            }
            _ => break,
        }
    }
    if fs::symlink_metadata(&target).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(io_err(path)(std::io::Error::other(
            "is a chain of symbolic links that does not end",
        )));
    }
    write_atomic(&target, bytes)
}

/// [`write_atomic`], flushing the data to disk before the rename only if `durable`. Without the
/// flush a reader still never sees a half-written file, and a killed process loses nothing;
/// only an operating-system crash can leave the file empty or short. The per-run files of a
/// running experiment use this (a damaged one is detected and run again on resume); result files
/// are durable.
pub fn write_atomic_with(path: &Path, bytes: &[u8], durable: bool) -> Result<(), OutputError> {
    write_atomic_streamed(path, durable, |sink| sink(bytes)).map(|_| ())
}

/// [`write_atomic_with`] for a file written in pieces: `fill` hands each piece, in order, to the
/// sink it is given, so that the whole file never has to be in memory. Returns the file's
/// [`checksum`], computed as the pieces go.
pub fn write_atomic_streamed(
    path: &Path,
    durable: bool,
    fill: impl FnOnce(&mut dyn FnMut(&[u8]) -> std::io::Result<()>) -> std::io::Result<()>,
) -> Result<String, OutputError> {
    // A path that is neither missing, a file nor a symbolic link (a device, a FIFO, a folder) is
    // refused: renaming over it would replace it. A link is replaced by the file, as a result
    // folder's files must be its own (a folder of links into another must not write into that
    // one); [`write_atomic_through`] writes through it instead.
    if let Ok(m) = fs::symlink_metadata(path) {
        if !m.is_file() && !m.file_type().is_symlink() {
            return Err(io_err(path)(std::io::Error::other(
                "is not a regular file (a folder, device or pipe); write to a file path",
            )));
        }
    }
    let tmp = temporary_beside(path);
    let mut f = fs::File::create(&tmp).map_err(io_err(&tmp))?;
    let mut hash = FileHash::default();
    fill(&mut |piece: &[u8]| {
        hash.update(piece);
        f.write_all(piece)
    })
    .map_err(io_err(&tmp))?;
    if durable {
        f.sync_all().map_err(io_err(&tmp))?;
    }
    drop(f);
    fs::rename(&tmp, path).map_err(io_err(path))?;
    Ok(hash.hex())
}

/// The temporary file an atomic write of `path` fills before renaming it into place: beside it,
/// hidden, and named so that no file of the user's is mistaken for it (`trace.html` is written
/// as `.trace.html.deictic-tmp`). A killed write leaves it behind; the next write of the same
/// path overwrites it.
pub fn temporary_beside(path: &Path) -> PathBuf {
    let mut name = std::ffi::OsString::from(".");
    name.push(path.file_name().unwrap_or_default());
    name.push(".deictic-tmp");
    path.with_file_name(name)
}

/// The checksum a manifest records for a file's bytes: `xxh64:` and the 16 hex digits of their
/// XXH64 ([`crate::checksum`]).
pub fn checksum(bytes: &[u8]) -> String {
    let mut h = FileHash::default();
    h.update(bytes);
    h.hex()
}

/// Whether `recorded`, a manifest's checksum of either form ([`FileHash::like`]), is the checksum
/// of `bytes`.
fn checksum_matches(recorded: &str, bytes: &[u8]) -> bool {
    let mut h = FileHash::like(recorded);
    h.update(bytes);
    h.hex() == recorded
}

/// A reader that hashes every byte read through it.
struct Hashing<R> {
    inner: R,
    hash: FileHash,
}

impl<R: io::Read> io::Read for Hashing<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.hash.update(&buf[..n]);
        Ok(n)
    }
}

impl<R: io::Read> Hashing<R> {
    /// Reads the rest of the input and returns the checksum of all of it.
    fn finish(mut self) -> io::Result<String> {
        io::copy(&mut self, &mut io::sink())?;
        Ok(self.hash.hex())
    }
}

/// The manifest of a result folder.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    /// Experiment name.
    pub name: String,
    /// The full config.
    pub config: ExperimentConfig,
    /// How run seeds derive from the master seed.
    pub seed_derivation: String,
    /// deictic-experiments version.
    pub crate_version: String,
    /// [`code_fingerprint`] of the build that wrote the folder; empty in manifests written before
    /// the fingerprint was recorded.
    #[serde(default)]
    pub code_fingerprint: String,
    /// `git rev-parse HEAD` of the working directory, or `unknown`.
    pub git_revision: String,
    /// Wall time of the run in seconds (of its last invocation, if it was resumed). For a folder
    /// `deictic merge` assembled: the sum of the shards' wall times and the merge's, i.e. the
    /// time the experiment took one shard after another, not the elapsed time when the shards ran
    /// side by side (shards written before their `shard.json` recorded it count 0).
    pub wall_time_s: f64,
    /// Worker threads used; for a merged folder, the most any shard used.
    pub threads: usize,
    /// Peak resident memory of the process in KiB (Linux `VmHWM`), 0 if unknown; for a merged
    /// folder, the largest of the shards' and the merge's.
    pub peak_rss_kib: u64,
    /// Internal actions (overt plus perceptual) simulated.
    pub internal_actions: u64,
    /// Files and their checksums ([`checksum`]: `xxh64:` and 16 hex digits; 16 bare hex digits,
    /// FNV-1a 64, in manifests written before XXH64).
    pub files: BTreeMap<String, String>,
}

/// Writes `bytes` to `path` through [`write_atomic`], creating the parent folder first; errors as
/// [`io::Error`] (the figures of `plots` and `report` use this).
pub fn write_atomic_creating(path: &Path, bytes: &[u8]) -> io::Result<()> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        fs::create_dir_all(parent)?;
    }
    write_atomic(path, bytes).map_err(|e| match e {
        OutputError::Io { ref source, .. } => io::Error::new(source.kind(), e.to_string()),
        OutputError::Malformed { .. } => io::Error::other(e.to_string()),
    })
}

/// A fingerprint of the code that produces a run's records, computed at build time by the build
/// script with [`crate::fingerprint`] (so it is the code this program was built from, not the
/// working directory's): 16 hex digits of FNV-1a 64 over `Cargo.lock` and the comment-free,
/// whitespace-normalized tokens of every source file of deictic-mdp, -blocks, -perception and
/// -learners and of this crate (which configures, runs, labels, records and saves runs). An
/// edit of a token in those files changes it; a comment-only or formatting-only edit does not,
/// and nor do edits of the report, the figures or the command line (deictic-report and
/// deictic-cli, outside the fingerprint). Built from a packaged crate, it covers that
/// package's sources only and ends in [`crate::fingerprint::PACKAGE_ONLY_SUFFIX`].
pub fn code_fingerprint() -> &'static str {
    env!("DEICTIC_CODE_FINGERPRINT")
}

/// The names (paths from the workspace root) of the files [`code_fingerprint`] hashed, in order.
pub fn code_fingerprint_files() -> impl Iterator<Item = &'static str> {
    env!("DEICTIC_CODE_FINGERPRINT_FILES")
        .split(',')
        .filter(|n| !n.is_empty())
}

/// The git revision of the current directory, or `unknown`.
pub fn git_revision() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "unknown".to_string())
}

/// Peak resident set size of this process in KiB (Linux), 0 elsewhere.
pub fn peak_rss_kib() -> u64 {
    fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse().ok())
        })
        .unwrap_or(0)
}

/// `trials.csv` as bytes.
pub fn trials_csv(records: &[TrialRecord]) -> Vec<u8> {
    collect(|sink| trials_csv_into(records, sink))
}

/// [`trials_csv`] in pieces, in order, to `sink` (the rows in groups formatted in parallel).
pub fn trials_csv_into(records: &[TrialRecord], sink: &mut Sink<'_>) -> std::io::Result<()> {
    // Every field is a number or a plain column name, so no field needs quoting and the rows can
    // be written directly (the same bytes as the csv crate writes; tested in records.rs).
    let mut header = TRIAL_HEADER.join(",").into_bytes();
    header.push(b'\n');
    sink(&header)?;
    write_rows(sink, records, 80, TrialRecord::write_csv_row)
}

/// Where the `*_into` writers put their pieces: a file being written ([`write_atomic_streamed`])
/// or a buffer.
pub type Sink<'a> = dyn FnMut(&[u8]) -> std::io::Result<()> + 'a;

/// The pieces `fill` writes, joined.
fn collect(fill: impl FnOnce(&mut Sink<'_>) -> std::io::Result<()>) -> Vec<u8> {
    let mut out = Vec::new();
    fill(&mut |piece: &[u8]| {
        out.extend_from_slice(piece);
        Ok(())
    })
    .expect("writing to memory cannot fail");
    out
}

/// Hands `write_row` of every record to `sink`, in order: [`ROWS_PER_TASK`] rows are formatted
/// per parallel task (on the caller's pool), [`TASKS_PER_GROUP`] tasks at a time, so the bytes do
/// not depend on the number of threads and at most one group's rows are held formatted at once.
/// `row_bytes` is a capacity hint.
fn write_rows<T: Sync>(
    sink: &mut Sink<'_>,
    records: &[T],
    row_bytes: usize,
    write_row: impl Fn(&T, &mut Vec<u8>) + Sync,
) -> std::io::Result<()> {
    for group in records.chunks(ROWS_PER_TASK * TASKS_PER_GROUP) {
        let parts: Vec<Vec<u8>> = group
            .par_chunks(ROWS_PER_TASK)
            .map(|chunk| {
                let mut part = Vec::with_capacity(row_bytes * chunk.len());
                for r in chunk {
                    write_row(r, &mut part);
                }
                part
            })
            .collect();
        for part in &parts {
            sink(part)?;
        }
    }
    Ok(())
}

/// Parallel formatting tasks per group of [`write_rows`] (a group of `trials.csv` is about
/// 16 × 8192 rows of 60–80 bytes, 8–10 MB).
const TASKS_PER_GROUP: usize = 16;

/// Rows formatted per parallel task by [`write_rows`].
const ROWS_PER_TASK: usize = 8192;

/// `evaluation.csv` as bytes: the header, then one row per greedy evaluation trial.
pub fn evaluation_csv(records: &[EvaluationRecord]) -> Vec<u8> {
    collect(|sink| evaluation_csv_into(records, sink))
}

/// [`evaluation_csv`] in pieces, in order, to `sink`.
pub fn evaluation_csv_into(
    records: &[EvaluationRecord],
    sink: &mut Sink<'_>,
) -> std::io::Result<()> {
    let mut header = EVALUATION_HEADER.join(",").into_bytes();
    header.push(b'\n');
    sink(&header)?;
    write_rows(sink, records, 24, EvaluationRecord::write_csv_row)
}

/// Parses evaluation records in `evaluation.csv` format (`path` names the source in errors).
pub fn read_evaluation_bytes(
    bytes: &[u8],
    path: &Path,
) -> Result<Vec<EvaluationRecord>, OutputError> {
    let malformed = |message: String| OutputError::malformed(path, message);
    let mut r = csv::Reader::from_reader(bytes);
    let header_ok = r
        .headers()
        .map(|h| h.iter().eq(EVALUATION_HEADER.iter().copied()))
        .unwrap_or(false);
    if !header_ok {
        return Err(malformed(
            "the header is not the evaluation.csv header".to_string(),
        ));
    }
    let mut out = Vec::new();
    for (i, row) in r.records().enumerate() {
        let row = row.map_err(|e| malformed(e.to_string()))?;
        let fields: Vec<&str> = row.iter().collect();
        out.push(
            EvaluationRecord::from_fields(&fields)
                .map_err(|m| malformed(format!("row {}: {m}", i + 2)))?,
        );
    }
    Ok(out)
}

/// Reads `evaluation.csv` of a result folder (checked against the manifest); an empty list if
/// the experiment has no `[evaluation]`.
pub fn read_evaluation(
    dir: &Path,
    manifest: &Manifest,
) -> Result<Vec<EvaluationRecord>, OutputError> {
    if manifest.config.evaluation.is_none() {
        return Ok(Vec::new());
    }
    let bytes = read_checked(dir, manifest, "evaluation.csv")?;
    read_evaluation_bytes(&bytes, &dir.join("evaluation.csv"))
}

/// `summary.csv` as bytes.
pub fn summary_csv(rows: &[SummaryRow]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).expect("in-memory write");
    }
    w.into_inner().expect("in-memory write")
}

/// `chain.csv` as bytes: run, trial, steps, then v_t and greedy_t for each trajectory step t.
pub fn chain_csv(records: &[ChainRecord]) -> Vec<u8> {
    collect(|sink| chain_csv_into(records, sink))
}

/// The header of `chain.csv` for a chain of `len` states (without its newline):
/// `run,trial,steps,v_0,…,v_{len−1},greedy_0,…,greedy_{len−1}`.
fn chain_header(len: usize) -> Vec<u8> {
    let mut header = b"run,trial,steps".to_vec();
    let names = (0..len)
        .map(|t| format!(",v_{t}"))
        .chain((0..len).map(|t| format!(",greedy_{t}")));
    for name in names {
        header.extend_from_slice(name.as_bytes());
    }
    header
}

/// [`chain_csv`] in pieces, in order, to `sink`.
pub fn chain_csv_into(records: &[ChainRecord], sink: &mut Sink<'_>) -> std::io::Result<()> {
    // Numbers need no quoting, so rows are formatted straight into the buffer: the bytes of the
    // csv crate's writer given each number's `Display` text (tested below), without a String per
    // field or the formatting machinery (criterion `chain-csv`, docs/performance.md).
    let len = records.first().map_or(0, |r| r.values.len());
    let row_bytes = 16 * (3 + 2 * len);
    let mut header = chain_header(len);
    header.push(b'\n');
    sink(&header)?;
    write_rows(sink, records, row_bytes, |r, row| {
        push_decimal(row, r.run);
        row.push(b',');
        push_decimal(row, r.trial);
        row.push(b',');
        push_decimal(row, r.steps);
        for &v in &r.values {
            row.push(b',');
            push_f64_display(row, v);
        }
        for &g in &r.greedy {
            row.push(b',');
            push_decimal(row, u32::from(g));
        }
        row.push(b'\n');
    })
}

/// What a finished run produced.
pub enum RunData {
    /// Blocks trials.
    Blocks {
        /// The learning trials (`trials.csv`).
        trials: Vec<TrialRecord>,
        /// The greedy evaluation trials (`evaluation.csv`; empty without `[evaluation]`).
        evaluation: Vec<EvaluationRecord>,
    },
    /// Chain records.
    Chain(Vec<ChainRecord>),
}

impl RunData {
    /// The internal actions the run simulated, for the manifest: overt plus perceptual actions
    /// of every learning trial (a chain step is one action).
    pub fn internal_actions(&self) -> u64 {
        match self {
            RunData::Blocks { trials, .. } => trials
                .iter()
                .map(|r| (r.steps + r.perceptual_actions) as u64)
                .sum(),
            RunData::Chain(records) => records.iter().map(|r| r.steps as u64).sum(),
        }
    }
}

/// Writes a whole result folder (creating it). Data files first, the manifest last.
pub fn write_results(
    dir: &Path,
    config: &Experiment,
    data: &RunData,
    wall_time_s: f64,
    threads: usize,
) -> Result<Manifest, OutputError> {
    match data {
        RunData::Blocks {
            trials: records,
            evaluation,
        } => {
            let mut sums = SummarySums::new(config.trials);
            sums.add(records);
            let folder = FolderData {
                data_file: "trials.csv",
                write_data: &|sink| trials_csv_into(records, sink),
                blocks: Some((&sums, evaluation)),
                internal_actions: data.internal_actions(),
            };
            write_folder(dir, config, folder, wall_time_s, threads, 0)
        }
        RunData::Chain(records) => {
            let folder = FolderData {
                data_file: "chain.csv",
                write_data: &|sink| chain_csv_into(records, sink),
                blocks: None,
                internal_actions: data.internal_actions(),
            };
            write_folder(dir, config, folder, wall_time_s, threads, 0)
        }
    }
}

/// What [`write_folder`] writes a result folder from, without holding the records: the data
/// file's name (`trials.csv` or `chain.csv`) and a writer of its bytes in pieces; for a blocks
/// experiment the summary's sums and the evaluation records; the internal actions simulated.
pub(crate) struct FolderData<'a> {
    /// `trials.csv` or `chain.csv`.
    pub data_file: &'static str,
    /// Hands the data file's bytes, in order, to the sink.
    pub write_data: &'a (dyn Fn(&mut Sink<'_>) -> std::io::Result<()> + Sync),
    /// For a blocks experiment: the sums behind `summary.csv` and the evaluation trials.
    pub blocks: Option<(&'a SummarySums, &'a [EvaluationRecord])>,
    /// Internal actions (overt plus perceptual) simulated, for the manifest.
    pub internal_actions: u64,
}

/// Writes a whole result folder (creating it) from `data`: [`write_results`] without the records
/// (the runner streams the data file from the saved runs, `crate::run`).
pub(crate) fn write_folder(
    dir: &Path,
    config: &Experiment,
    data: FolderData<'_>,
    wall_time_s: f64,
    threads: usize,
    other_peak_kib: u64,
) -> Result<Manifest, OutputError> {
    fs::create_dir_all(dir).map_err(io_err(dir))?;
    // A folder is complete when its manifest is there, so an old manifest goes first: a write
    // that fails or is killed halfway (over a folder of another config, `--force`) must not
    // leave new files beside a manifest that vouches for the old ones.
    remove_if_present(&dir.join("manifest.json"))?;
    let mut files = BTreeMap::new();
    // Each file is written as it is formatted, in bounded pieces (`write_atomic_streamed`), and
    // checksummed on the way, so that a large data file is never held whole.
    let put = |files: &mut BTreeMap<String, String>,
               name: &str,
               fill: &dyn Fn(&mut Sink<'_>) -> std::io::Result<()>|
     -> Result<(), OutputError> {
        let sum = write_atomic_streamed(&dir.join(name), true, |sink| fill(sink))?;
        files.insert(name.to_string(), sum);
        Ok(())
    };
    let config_toml = config.to_toml();
    put(&mut files, "config.toml", &|sink| {
        sink(config_toml.as_bytes())
    })?;
    let write_data = |sink: &mut Sink<'_>| (data.write_data)(sink);
    let path = dir.join(data.data_file);
    match data.blocks {
        Some((sums, evaluation)) => {
            // The data file is written (its rows formatted in parallel on the caller's pool,
            // `--threads`) while the summary is formatted, so that writing is no serial tail.
            let (written, summary) = rayon::join(
                || write_atomic_streamed(&path, true, write_data),
                || summary_csv(&sums.rows()),
            );
            files.insert(data.data_file.to_string(), written?);
            put(&mut files, "summary.csv", &|sink| sink(&summary))?;
            if config.evaluation.is_some() {
                put(&mut files, "evaluation.csv", &|sink| {
                    evaluation_csv_into(evaluation, sink)
                })?;
            }
        }
        None => {
            let written = write_atomic_streamed(&path, true, write_data)?;
            files.insert(data.data_file.to_string(), written);
        }
    }
    let manifest = Manifest {
        name: config.name.clone(),
        config: config.config().clone(),
        seed_derivation:
            "run i uses Pcg64Mcg::seed_from_u64(splitmix64(seed ^ i·0x9E3779B97F4A7C15))"
                .to_string(),
        crate_version: env!("CARGO_PKG_VERSION").to_string(),
        code_fingerprint: code_fingerprint().to_string(),
        git_revision: git_revision(),
        wall_time_s,
        threads,
        peak_rss_kib: peak_rss_kib().max(other_peak_kib),
        internal_actions: data.internal_actions,
        files,
    };
    // Result files of an earlier config that this one does not write (the other data file,
    // an evaluation.csv) would be read as this folder's; and a report.md of the folder's earlier
    // results would describe them (`deictic report` writes it again, and its figures).
    for stale in DATA_FILES {
        if !manifest.files.contains_key(stale) {
            remove_if_present(&dir.join(stale))?;
        }
    }
    remove_if_present(&dir.join("report.md"))?;
    let json = serde_json::to_string_pretty(&manifest).expect("manifests serialize");
    write_atomic(&dir.join("manifest.json"), json.as_bytes())?;
    Ok(manifest)
}

/// The data files a result folder may hold, beside `config.toml` and `manifest.json`: each
/// experiment writes some of them (a blocks experiment `trials.csv` and `summary.csv`, and
/// `evaluation.csv` with `[evaluation]`; a chain experiment `chain.csv`).
pub const DATA_FILES: [&str; 4] = ["trials.csv", "chain.csv", "summary.csv", "evaluation.csv"];

/// Removes the file at `path`; a file that is not there is no error.
fn remove_if_present(path: &Path) -> Result<(), OutputError> {
    match fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io_err(path)(e)),
        _ => Ok(()),
    }
}

/// Reads a result folder's manifest.
pub fn read_manifest(dir: &Path) -> Result<Manifest, OutputError> {
    let path = dir.join("manifest.json");
    let text = fs::read_to_string(&path).map_err(io_err(&path))?;
    serde_json::from_str(&text).map_err(|e| OutputError::malformed(path, e.to_string()))
}

/// The error of a data file whose bytes do not match the manifest's checksum.
fn checksum_differs(path: PathBuf) -> OutputError {
    OutputError::malformed(
        path,
        "checksum differs from manifest.json: the file was changed or truncated",
    )
}

/// The error of a data file that the manifest does not list.
fn not_listed(path: PathBuf) -> OutputError {
    OutputError::malformed(path, "not listed in manifest.json")
}

/// Opens the data file `name` of a result folder for a streaming read: its path, its checksum in
/// the manifest and a reader hashing what is read (the errors of [`read_checked`]).
fn open_checked(
    dir: &Path,
    manifest: &Manifest,
    name: &str,
) -> Result<(PathBuf, String, Hashing<fs::File>), OutputError> {
    let path = dir.join(name);
    let file = fs::File::open(&path).map_err(io_err(&path))?;
    let Some(sum) = manifest.files.get(name) else {
        return Err(not_listed(path));
    };
    let reader = Hashing {
        inner: file,
        hash: FileHash::like(sum),
    };
    Ok((path, sum.clone(), reader))
}

/// Reads `parse` over the data file `name` in one streaming pass, hashing while reading: the
/// file is read to its end, and a checksum that differs from the manifest's is the error even if
/// `parse` failed first (as with [`read_checked`], which checks before parsing).
fn stream_checked<T>(
    dir: &Path,
    manifest: &Manifest,
    name: &str,
    parse: impl FnOnce(&mut io::BufReader<&mut Hashing<fs::File>>, &Path) -> Result<T, OutputError>,
) -> Result<T, OutputError> {
    let (path, sum, mut hashing) = open_checked(dir, manifest, name)?;
    let parsed = parse(
        &mut io::BufReader::with_capacity(1 << 16, &mut hashing),
        &path,
    );
    if hashing.finish().map_err(io_err(&path))? != sum {
        return Err(checksum_differs(path));
    }
    parsed
}

/// Checks a data file against the manifest's checksum, reading it in chunks (without holding it
/// in memory); the errors of [`read_checked`].
pub fn check_streaming(dir: &Path, manifest: &Manifest, name: &str) -> Result<(), OutputError> {
    stream_checked(dir, manifest, name, |_, _| Ok(()))
}

/// Reads `trials.csv` of a result folder in one streaming pass, checked against the manifest's
/// checksum while it is read, folding each record into an accumulator made by `init`: what
/// [`read_trials`] reads, without holding the records (a reader can keep aggregates of a file of
/// any length). A file not exactly as [`trials_csv`] writes it is read a second time through the
/// csv reader (with its error messages), from a fresh `init()`.
pub fn fold_trials<A>(
    dir: &Path,
    manifest: &Manifest,
    init: impl Fn() -> A,
    mut step: impl FnMut(&mut A, &TrialRecord),
) -> Result<A, OutputError> {
    fold_as_written_or_csv(
        dir,
        manifest,
        "trials.csv",
        init,
        &mut step,
        |r, acc, step| fold_trials_as_written(r, acc, step),
        |r, path, acc, step| for_each_trial_csv(r, path, |rec| step(acc, &rec)),
    )
}

/// A data file as the reader of [`stream_checked`] gives it.
type CheckedReader<'a> = io::BufReader<&'a mut Hashing<fs::File>>;

/// The two passes of [`fold_trials`] and [`fold_chain`] over the data file `name`: `fast` folds
/// the file as written into a fresh `init()` and says whether it was (each pass checks the
/// manifest's checksum); if it was not, `slow` folds it through the csv reader into another
/// fresh `init()`.
fn fold_as_written_or_csv<A, S>(
    dir: &Path,
    manifest: &Manifest,
    name: &str,
    init: impl Fn() -> A,
    step: &mut S,
    fast: impl FnOnce(&mut CheckedReader<'_>, &mut A, &mut S) -> io::Result<bool>,
    slow: impl FnOnce(
        csv::Reader<&mut CheckedReader<'_>>,
        &Path,
        &mut A,
        &mut S,
    ) -> Result<(), OutputError>,
) -> Result<A, OutputError> {
    let as_written = stream_checked(dir, manifest, name, |r, path| {
        let mut acc = init();
        let as_written = fast(r, &mut acc, step).map_err(io_err(path))?;
        Ok(as_written.then_some(acc))
    })?;
    if let Some(acc) = as_written {
        return Ok(acc);
    }
    stream_checked(dir, manifest, name, |r, path| {
        let mut acc = init();
        slow(csv::Reader::from_reader(r), path, &mut acc, step)?;
        Ok(acc)
    })
}

/// The streaming counterpart of [`read_trials_as_written`]: folds the rows of a file exactly as
/// [`trials_csv`] writes it into `acc`; `false` (with `acc` partly folded) at the first sign of
/// anything else.
fn fold_trials_as_written<A>(
    r: &mut impl io::BufRead,
    acc: &mut A,
    step: &mut impl FnMut(&mut A, &TrialRecord),
) -> io::Result<bool> {
    let header = TRIAL_HEADER.join(",");
    let mut line = Vec::with_capacity(256);
    r.read_until(b'\n', &mut line)?;
    if line.strip_suffix(b"\n") != Some(header.as_bytes()) {
        return Ok(false);
    }
    fold_rows_as_written(r, &mut line, |row| {
        let rec = trial_row_as_written(row)?;
        step(acc, &rec);
        Some(())
    })
}

/// The rows after the header of a file as written: each, without its newline, to `row`, which
/// folds it (`None` if it is not as written); `false` at the first row that is not, or a last row
/// without its newline (a cut-off row could still parse, as smaller numbers); `true` at the end.
/// Rows are handed over from the reader's own buffer; only a row that straddles two fills of the
/// buffer is copied, into `carry` (the report reads millions of rows; docs/performance.md).
fn fold_rows_as_written(
    r: &mut impl io::BufRead,
    carry: &mut Vec<u8>,
    mut row: impl FnMut(&[u8]) -> Option<()>,
) -> io::Result<bool> {
    carry.clear();
    loop {
        let buf = r.fill_buf()?;
        if buf.is_empty() {
            return Ok(carry.is_empty());
        }
        let mut rest = buf;
        if !carry.is_empty() {
            let Some(end) = memchr::memchr(b'\n', rest) else {
                carry.extend_from_slice(rest);
                let n = buf.len();
                r.consume(n);
                continue;
            };
            carry.extend_from_slice(&rest[..end]);
            if row(carry).is_none() {
                return Ok(false);
            }
            carry.clear();
            rest = &rest[end + 1..];
        }
        while let Some(end) = memchr::memchr(b'\n', rest) {
            if row(&rest[..end]).is_none() {
                return Ok(false);
            }
            rest = &rest[end + 1..];
        }
        carry.extend_from_slice(rest);
        let n = buf.len();
        r.consume(n);
    }
}

/// One row of `trials.csv` as [`trials_csv`] writes it (without its newline): exactly
/// [`TRIAL_HEADER`]`.len()` fields of ASCII digits (at most 10, a `u32`), separated by commas;
/// `None` for anything else (a sign, a space, an empty field, an overflow, a class or `solved`
/// out of range), which the caller then reads with the csv reader. Parsed byte by byte: the
/// report reads millions of rows, and splitting them into `&str` fields first took most of its
/// time (docs/performance.md).
fn trial_row_as_written(line: &[u8]) -> Option<TrialRecord> {
    let mut numbers = [0u32; TRIAL_HEADER.len()];
    let mut k = 0;
    let mut value: u64 = 0;
    let mut digits = 0u32;
    for &b in line {
        if b == b',' {
            if digits == 0 {
                return None;
            }
            *numbers.get_mut(k)? = u32::try_from(value).ok()?;
            k += 1;
            (value, digits) = (0, 0);
        } else {
            let d = b.wrapping_sub(b'0');
            if d > 9 || digits == 10 {
                return None;
            }
            value = value * 10 + u64::from(d);
            digits += 1;
        }
    }
    if digits == 0 || k + 1 != numbers.len() {
        return None;
    }
    numbers[k] = u32::try_from(value).ok()?;
    TrialRecord::from_numbers(numbers).ok()
}

/// Reads `chain.csv` of a result folder in one streaming pass, checked against the manifest's
/// checksum while it is read, passing each record to `each`: what [`read_chain`] reads, without
/// holding the records.
pub fn for_each_chain(
    dir: &Path,
    manifest: &Manifest,
    each: impl FnMut(ChainRecord),
) -> Result<(), OutputError> {
    stream_checked(dir, manifest, "chain.csv", |r, path| {
        for_each_chain_csv(csv::Reader::from_reader(r), path, each)
    })
}

/// [`for_each_chain`] as a fold into an accumulator made by `init`, with the fast path of
/// [`fold_trials`]: a file exactly as [`chain_csv`] writes it is parsed row by row without the csv
/// reader (the same records: the values through the same `f64` parse, the counts as integers);
/// anything else is read a second time through the csv reader, from a fresh `init()`.
pub fn fold_chain<A>(
    dir: &Path,
    manifest: &Manifest,
    init: impl Fn() -> A,
    mut step: impl FnMut(&mut A, &ChainRecord),
) -> Result<A, OutputError> {
    fold_as_written_or_csv(
        dir,
        manifest,
        "chain.csv",
        init,
        &mut step,
        |r, acc, step| fold_chain_as_written(r, acc, step),
        |r, path, acc, step| for_each_chain_csv(r, path, |rec| step(acc, &rec)),
    )
}

/// Folds the rows of a `chain.csv` exactly as [`chain_csv`] writes it into `acc`; `false` (with
/// `acc` partly folded) at the first sign of anything else.
fn fold_chain_as_written<A>(
    r: &mut impl io::BufRead,
    acc: &mut A,
    step: &mut impl FnMut(&mut A, &ChainRecord),
) -> io::Result<bool> {
    let mut line = Vec::with_capacity(256);
    r.read_until(b'\n', &mut line)?;
    let Some(header) = line.strip_suffix(b"\n") else {
        return Ok(false);
    };
    let n_fields = header.split(|&b| b == b',').count();
    let len = n_fields.saturating_sub(3) / 2;
    if header != chain_header(len).as_slice() {
        return Ok(false);
    }
    // One record, refilled row by row: no allocation per row.
    let mut record = ChainRecord {
        run: 0,
        trial: 0,
        steps: 0,
        values: Vec::with_capacity(len),
        greedy: Vec::with_capacity(len),
    };
    fold_rows_as_written(r, &mut line, |row| {
        chain_row_as_written_into(row, len, &mut record)?;
        step(acc, &record);
        Some(())
    })
}

/// A field of ASCII digits (at most 9, so that it is exact as an `f64` and fits a `u32`), or
/// `None`.
fn digits(field: &[u8]) -> Option<u32> {
    if field.is_empty() || field.len() > 9 {
        return None;
    }
    field.iter().try_fold(0u32, |v, &b| {
        let d = b.wrapping_sub(b'0');
        (d <= 9).then(|| v * 10 + u32::from(d))
    })
}

/// One row of `chain.csv` as [`chain_csv`] writes it, for a chain of `len` states, read into
/// `record`: run, trial and steps as digits, `len` values as `f64` text, `len` greedy actions as
/// digits; `None` for anything else (with `record` partly overwritten). The record is the one
/// [`for_each_chain_csv`] makes of the same row: the values through the same `str::parse::<f64>`,
/// and each count `c` as `c as f64` cast back, as there.
fn chain_row_as_written_into(row: &[u8], len: usize, record: &mut ChainRecord) -> Option<()> {
    let mut fields = row.split(|&b| b == b',');
    let mut count = || digits(fields.next()?);
    (record.run, record.trial, record.steps) = (count()?, count()?, count()?);
    record.values.clear();
    for _ in 0..len {
        let text = std::str::from_utf8(fields.next()?).ok()?;
        record.values.push(text.parse::<f64>().ok()?);
    }
    record.greedy.clear();
    for _ in 0..len {
        record.greedy.push(f64::from(digits(fields.next()?)?) as u8);
    }
    fields.next().is_none().then_some(())
}

/// [`chain_row_as_written_into`] into a new record.
#[cfg(test)]
fn chain_row_as_written(row: &[u8], len: usize) -> Option<ChainRecord> {
    let mut record = ChainRecord {
        run: 0,
        trial: 0,
        steps: 0,
        values: Vec::new(),
        greedy: Vec::new(),
    };
    chain_row_as_written_into(row, len, &mut record).map(|()| record)
}

/// Reads and checks a data file against the manifest's checksum.
pub fn read_checked(dir: &Path, manifest: &Manifest, name: &str) -> Result<Vec<u8>, OutputError> {
    let path = dir.join(name);
    let bytes = fs::read(&path).map_err(io_err(&path))?;
    match manifest.files.get(name) {
        Some(sum) if checksum_matches(sum, &bytes) => Ok(bytes),
        Some(_) => Err(checksum_differs(path)),
        None => Err(not_listed(path)),
    }
}

/// Reads `trials.csv` of a result folder.
pub fn read_trials(dir: &Path, manifest: &Manifest) -> Result<Vec<TrialRecord>, OutputError> {
    let bytes = read_checked(dir, manifest, "trials.csv")?;
    read_trials_bytes(&bytes, &dir.join("trials.csv"))
}

/// Parses trial records in `trials.csv` format (`path` names the source in errors).
pub fn read_trials_bytes(bytes: &[u8], path: &Path) -> Result<Vec<TrialRecord>, OutputError> {
    if let Some(records) = read_trials_as_written(bytes) {
        return Ok(records);
    }
    let mut out = Vec::new();
    for_each_trial_csv(csv::Reader::from_reader(bytes), path, |r| out.push(r))?;
    Ok(out)
}

/// Parses trial records in `trials.csv` format through the csv reader, passing each to `each`
/// (`path` names the source in errors).
fn for_each_trial_csv<R: io::Read>(
    mut r: csv::Reader<R>,
    path: &Path,
    mut each: impl FnMut(TrialRecord),
) -> Result<(), OutputError> {
    let path = path.to_path_buf();
    let header_ok = r
        .headers()
        .map(|h| h.iter().eq(TRIAL_HEADER.iter().copied()))
        .unwrap_or(false);
    if !header_ok {
        return Err(OutputError::malformed(
            path,
            "the header is not the trials.csv header",
        ));
    }
    for (i, row) in r.records().enumerate() {
        let row = row.map_err(|e| OutputError::malformed(&path, e.to_string()))?;
        let fields: Vec<&str> = row.iter().collect();
        each(TrialRecord::from_fields(&fields).map_err(|message| {
            OutputError::malformed(&path, format!("row {}: {message}", i + 2))
        })?);
    }
    Ok(())
}

/// The fast path of [`read_trials_bytes`]: a file exactly as [`trials_csv`] writes it (the header,
/// then rows of plain numbers, each ending in a newline). `None` for anything else, which then
/// goes through the csv reader (and its error messages). A report reads a million rows for
/// `lion-long`; the csv reader took a quarter of its time.
fn read_trials_as_written(bytes: &[u8]) -> Option<Vec<TrialRecord>> {
    // The streaming fold over the bytes themselves (a `&[u8]` is its own buffer: no row is
    // copied, and reading it cannot fail).
    let mut out = Vec::with_capacity(bytes.len() / 64);
    let mut r = bytes;
    fold_trials_as_written(&mut r, &mut out, &mut |v, rec| v.push(rec.clone()))
        .ok()?
        .then_some(out)
}

/// Reads `chain.csv` of a result folder.
pub fn read_chain(dir: &Path, manifest: &Manifest) -> Result<Vec<ChainRecord>, OutputError> {
    let bytes = read_checked(dir, manifest, "chain.csv")?;
    read_chain_bytes(&bytes, &dir.join("chain.csv"))
}

/// Parses chain records in `chain.csv` format (`path` names the source in errors).
pub fn read_chain_bytes(bytes: &[u8], path: &Path) -> Result<Vec<ChainRecord>, OutputError> {
    let mut out = Vec::new();
    for_each_chain_csv(csv::Reader::from_reader(bytes), path, |r| out.push(r))?;
    Ok(out)
}

/// Parses chain records in `chain.csv` format through the csv reader, passing each to `each`
/// (`path` names the source in errors).
fn for_each_chain_csv<R: io::Read>(
    mut r: csv::Reader<R>,
    path: &Path,
    mut each: impl FnMut(ChainRecord),
) -> Result<(), OutputError> {
    let path = path.to_path_buf();
    let n_fields = r
        .headers()
        .map_err(|e| OutputError::malformed(&path, e.to_string()))?
        .len();
    let len = n_fields.saturating_sub(3) / 2;
    for (i, row) in r.records().enumerate() {
        let bad = |m: String| OutputError::malformed(&path, format!("row {}: {m}", i + 2));
        let row = row.map_err(|e| bad(e.to_string()))?;
        let num = |k: usize| -> Result<f64, OutputError> {
            row.get(k)
                .and_then(|s| s.parse::<f64>().ok())
                .ok_or_else(|| bad(format!("field {k} is not a number")))
        };
        each(ChainRecord {
            run: num(0)? as u32,
            trial: num(1)? as u32,
            steps: num(2)? as u32,
            values: (0..len).map(|t| num(3 + t)).collect::<Result<_, _>>()?,
            greedy: (0..len)
                .map(|t| num(3 + len + t).map(|v| v as u8))
                .collect::<Result<_, _>>()?,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn an_atomic_write_goes_through_a_link_and_refuses_what_is_not_a_file() {
        let dir = std::env::temp_dir().join(format!("deictic-output-{}-link", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let (target, link) = (dir.join("target.html"), dir.join("link.html"));
        fs::write(&target, b"old").unwrap();
        std::os::unix::fs::symlink("target.html", &link).unwrap();
        write_atomic_through(&link, b"new").unwrap();
        let is_link = |p: &Path| fs::symlink_metadata(p).unwrap().file_type().is_symlink();
        assert!(is_link(&link), "the link stays");
        assert_eq!(
            fs::read(&target).unwrap(),
            b"new",
            "what it names is written"
        );
        // A dangling link's target is created.
        let dangling = dir.join("dangling.html");
        std::os::unix::fs::symlink("made.html", &dangling).unwrap();
        write_atomic_through(&dangling, b"made").unwrap();
        assert_eq!(fs::read(dir.join("made.html")).unwrap(), b"made");
        // A result file that is a link is replaced by the file; what it named is left alone.
        write_atomic(&link, b"own").unwrap();
        assert!(!is_link(&link));
        assert_eq!(fs::read(&target).unwrap(), b"new");
        // A folder where the file would go is refused, and left as it was.
        let e = write_atomic(&dir, b"x").unwrap_err().to_string();
        assert!(e.contains("is not a regular file"), "{e}");
        assert!(dir.is_dir());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_atomic_write_leaves_a_users_tmp_file_alone_and_nothing_behind() {
        let dir = std::env::temp_dir().join(format!("deictic-output-{}-tmp", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("trace.html");
        // The name the temporary file had before: a file of the user's may have it.
        fs::write(dir.join("trace.html.tmp"), b"mine").unwrap();
        write_atomic(&path, b"page").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"page");
        assert_eq!(fs::read(dir.join("trace.html.tmp")).unwrap(), b"mine");
        assert_eq!(temporary_beside(&path), dir.join(".trace.html.deictic-tmp"));
        assert!(!temporary_beside(&path).exists(), "no temporary file left");
        // A file without an extension gets the same kind of name.
        assert_eq!(
            temporary_beside(Path::new("a/README")),
            Path::new("a/.README.deictic-tmp")
        );
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn chain_csv_writes_the_bytes_of_the_csv_crate() {
        let records: Vec<ChainRecord> = (0..4u32)
            .map(|i| ChainRecord {
                run: i,
                trial: 7 * i,
                steps: 6 + i,
                values: vec![0.0, -1.5, 1310.72 * i as f64, 1e-7, 2048.0 / 3.0, 4e21],
                greedy: vec![0, 1, 1, 0, 1, i as u8],
            })
            .collect();
        let mut w = csv::Writer::from_writer(Vec::new());
        let mut header = vec!["run".to_string(), "trial".to_string(), "steps".to_string()];
        header.extend((0..6).map(|t| format!("v_{t}")));
        header.extend((0..6).map(|t| format!("greedy_{t}")));
        w.write_record(&header).unwrap();
        for r in &records {
            let mut row = vec![r.run.to_string(), r.trial.to_string(), r.steps.to_string()];
            row.extend(r.values.iter().map(|v| format!("{v}")));
            row.extend(r.greedy.iter().map(|g| g.to_string()));
            w.write_record(&row).unwrap();
        }
        let bytes = w.into_inner().unwrap();
        assert_eq!(chain_csv(&records), bytes);
        assert_eq!(chain_csv(&[]), csv_of_empty_chain());
    }

    fn csv_of_empty_chain() -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(["run", "trial", "steps"]).unwrap();
        w.into_inner().unwrap()
    }

    #[test]
    fn the_checksum_written_while_streaming_is_the_checksum_of_the_whole() {
        let bytes: Vec<u8> = (0..1000u32).map(|i| (i * 7 % 251) as u8).collect();
        let dir = std::env::temp_dir().join(format!("deictic-output-{}-sum", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let written = write_atomic_streamed(&dir.join("f.csv"), false, |sink| {
            bytes.chunks(33).try_for_each(sink)
        })
        .unwrap();
        assert_eq!(written, checksum(&bytes));
        assert!(
            written.starts_with("xxh64:") && written.len() == 6 + 16,
            "{written}"
        );
        assert_ne!(checksum(&[]), checksum(&bytes[..1]));
        fs::remove_dir_all(&dir).unwrap();
    }

    /// A folder whose manifest records FNV-1a checksums (16 bare hex digits, as written before
    /// XXH64) is still read and checked, by FNV-1a.
    #[test]
    fn a_manifest_of_fnv1a_checksums_is_still_checked() {
        let records = trial_records(40);
        let bytes = trials_csv(&records);
        let (dir, mut m) = folder_with("fnv", "trials.csv", &bytes);
        let mut fnv = Fnv1a::new();
        fnv.update(&bytes);
        m.files.insert("trials.csv".to_string(), fnv.hex());
        assert_eq!(fold_all(&dir, &m).unwrap(), records);
        assert_eq!(read_trials(&dir, &m).unwrap(), records);
        check_streaming(&dir, &m, "trials.csv").unwrap();
        fs::write(dir.join("trials.csv"), &bytes[..bytes.len() - 1]).unwrap();
        let e = fold_all(&dir, &m).unwrap_err().to_string();
        assert!(e.contains("checksum differs"), "{e}");
        assert_eq!(e, read_trials(&dir, &m).unwrap_err().to_string());
        assert!(check_streaming(&dir, &m, "trials.csv").is_err());
    }

    /// A result folder in the temporary directory holding `name` with `bytes`, listed in a
    /// manifest with its checksum.
    fn folder_with(tag: &str, name: &str, bytes: &[u8]) -> (PathBuf, Manifest) {
        let dir = std::env::temp_dir().join(format!("deictic-output-{}-{tag}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        fs::write(dir.join(name), bytes).unwrap();
        let manifest = Manifest {
            name: "lion".to_string(),
            config: crate::config::named("lion").unwrap(),
            seed_derivation: String::new(),
            crate_version: String::new(),
            code_fingerprint: String::new(),
            git_revision: String::new(),
            wall_time_s: 0.0,
            threads: 1,
            peak_rss_kib: 0,
            internal_actions: 0,
            files: [(name.to_string(), checksum(bytes))].into_iter().collect(),
        };
        (dir, manifest)
    }

    fn trial_records(n: u32) -> Vec<TrialRecord> {
        (0..n)
            .map(|i| TrialRecord {
                run: i / 10,
                trial: i % 10,
                class: deictic_blocks::DifficultyClass::ALL[i as usize % 4],
                steps: 3 + i % 27,
                solved: i % 3 != 0,
                optimal_steps: 8,
                perceptual_actions: 17 * i,
                updates: [i, 1, 2, 3],
                overestimates: [0, 1, 0, i % 2],
                suppressions: [0; 4],
                labelled: [i % 5, 0, 0, 1],
                inconsistent: [0, 0, 0, 1],
            })
            .collect()
    }

    fn fold_all(dir: &Path, m: &Manifest) -> Result<Vec<TrialRecord>, OutputError> {
        fold_trials(dir, m, Vec::new, |v, r| v.push(r.clone()))
    }

    #[test]
    fn rows_are_handed_over_whole_whatever_the_reader_buffer_size() {
        let rows: Vec<&[u8]> = vec![b"1,2,3", b"", b"45,6", b"7890123,4", b"5"];
        let text: Vec<u8> = rows
            .iter()
            .flat_map(|r| r.iter().chain(b"\n"))
            .copied()
            .collect();
        // Every buffer size from one byte (every row straddles fills) to more than the text.
        for capacity in 1..=text.len() + 1 {
            let mut seen = Vec::new();
            let mut r = io::BufReader::with_capacity(capacity, &text[..]);
            let mut carry = Vec::new();
            let whole = fold_rows_as_written(&mut r, &mut carry, |row| {
                seen.push(row.to_vec());
                Some(())
            })
            .unwrap();
            assert!(whole, "capacity {capacity}");
            assert_eq!(seen, rows, "capacity {capacity}");
            // Cut off inside the last row: the rows before it, then `false`.
            let cut = &text[..text.len() - 1];
            let mut seen = 0;
            let mut r = io::BufReader::with_capacity(capacity, cut);
            let whole = fold_rows_as_written(&mut r, &mut carry, |_| {
                seen += 1;
                Some(())
            })
            .unwrap();
            assert!(!whole, "capacity {capacity}");
            assert_eq!(seen, rows.len() - 1, "capacity {capacity}");
            // A row refused: `false` at once, no row after it seen.
            let mut seen = 0;
            let mut r = io::BufReader::with_capacity(capacity, &text[..]);
            let whole = fold_rows_as_written(&mut r, &mut carry, |row| {
                seen += 1;
                (row != b"45,6").then_some(())
            })
            .unwrap();
            assert!(!whole, "capacity {capacity}");
            assert_eq!(seen, 3, "capacity {capacity}");
        }
    }

    #[test]
    fn trials_are_folded_in_one_checked_pass_as_read_trials_reads_them() {
        let records = trial_records(95);
        let bytes = trials_csv(&records);
        let (dir, m) = folder_with("fold", "trials.csv", &bytes);
        assert_eq!(fold_all(&dir, &m).unwrap(), records);
        assert_eq!(read_trials(&dir, &m).unwrap(), records);
        check_streaming(&dir, &m, "trials.csv").unwrap();
        // Another layout of the same records (CRLF): through the csv reader, the same records.
        let crlf = String::from_utf8(bytes.clone())
            .unwrap()
            .replace('\n', "\r\n");
        let (dir, m) = folder_with("crlf", "trials.csv", crlf.as_bytes());
        assert_eq!(fold_all(&dir, &m).unwrap(), records);
        // A changed file: the checksum error, as read_trials gives it.
        let (dir, mut m) = folder_with("changed", "trials.csv", &bytes);
        fs::write(dir.join("trials.csv"), &bytes[..bytes.len() - 3]).unwrap();
        let e = fold_all(&dir, &m).unwrap_err().to_string();
        assert!(e.contains("checksum differs"), "{e}");
        assert_eq!(e, read_trials(&dir, &m).unwrap_err().to_string());
        assert!(check_streaming(&dir, &m, "trials.csv").is_err());
        // A malformed file whose checksum matches: the csv reader's error, as read_trials's.
        let bad = String::from_utf8(bytes.clone())
            .unwrap()
            .replacen(",8,", ",x,", 1);
        fs::write(dir.join("trials.csv"), &bad).unwrap();
        m.files
            .insert("trials.csv".to_string(), checksum(bad.as_bytes()));
        let e = fold_all(&dir, &m).unwrap_err().to_string();
        assert!(e.contains("row 2: column optimal_steps"), "{e}");
        assert_eq!(e, read_trials(&dir, &m).unwrap_err().to_string());
        // Not listed in the manifest.
        m.files.clear();
        let e = fold_all(&dir, &m).unwrap_err().to_string();
        assert!(e.contains("not listed"), "{e}");
        assert!(check_streaming(&dir, &m, "trials.csv").is_err());
    }

    #[test]
    fn chain_records_are_streamed_as_read_chain_reads_them() {
        let records: Vec<ChainRecord> = (0..30u32)
            .map(|i| ChainRecord {
                run: i / 10,
                trial: i % 10,
                steps: 7,
                values: vec![0.5 * i as f64, 1310.72, 2048.0 / 3.0],
                greedy: vec![1, (i % 2) as u8, 1],
            })
            .collect();
        let (dir, m) = folder_with("chain", "chain.csv", &chain_csv(&records));
        let mut streamed = Vec::new();
        for_each_chain(&dir, &m, |r| streamed.push(r)).unwrap();
        assert_eq!(streamed, records);
        assert_eq!(read_chain(&dir, &m).unwrap(), records);
        let folded = |dir: &Path, m: &Manifest| {
            fold_chain(dir, m, Vec::new, |v: &mut Vec<ChainRecord>, r| {
                v.push(r.clone())
            })
        };
        assert_eq!(folded(&dir, &m).unwrap(), records);
        // Not as written (CRLF, a signed count, a fractional count): the csv reader's records,
        // whatever the fast path made of the rows before it gave up.
        let text = String::from_utf8(chain_csv(&records)).unwrap();
        for other in [
            text.replace('\n', "\r\n"),
            text.replacen("\n2,", "\n+2,", 1),
            text.replacen(",7,", ",7.0,", 3),
        ] {
            let (dir, m) = folder_with("chain-other", "chain.csv", other.as_bytes());
            assert_eq!(folded(&dir, &m).unwrap(), read_chain(&dir, &m).unwrap());
            assert_eq!(folded(&dir, &m).unwrap(), records);
        }
        // The row parser itself: the written form only.
        assert_eq!(
            chain_row_as_written(b"1,2,3,0.5,-1e-7,1,0", 2).map(|r| (r.values, r.greedy)),
            Some((vec![0.5, -1e-7], vec![1, 0]))
        );
        for bad in [
            &b"1,2,3,0.5,x,1,0"[..],
            b"1,2,3,0.5,1,1",
            b"1,2,3,0.5,1,1,0,9",
            b"1,,3,0.5,1,1,0",
        ] {
            assert!(
                chain_row_as_written(bad, 2).is_none(),
                "{:?}",
                std::str::from_utf8(bad)
            );
        }
    }

    #[test]
    fn trials_csv_writes_the_bytes_of_the_csv_crate() {
        let records: Vec<TrialRecord> = (0..5u32)
            .map(|i| TrialRecord {
                run: i,
                trial: 1000 * i,
                class: deictic_blocks::DifficultyClass::ALL[i as usize % 4],
                steps: 30 - i,
                solved: i % 2 == 0,
                optimal_steps: 9,
                perceptual_actions: 123_456 * i,
                updates: [i, 0, 10, 99],
                overestimates: [1, 2, 3, 4],
                suppressions: [0; 4],
                labelled: [7, 70, 700, 7000],
                inconsistent: [u32::MAX, 0, 1, 2],
            })
            .collect();
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(TRIAL_HEADER).unwrap();
        for r in &records {
            w.write_record(r.fields()).unwrap();
        }
        let bytes = w.into_inner().unwrap();
        assert_eq!(trials_csv(&records), bytes);
        // Read back by the fast path and by the csv reader alike.
        assert_eq!(read_trials_as_written(&bytes).unwrap(), records);
        let crlf = String::from_utf8(bytes.clone())
            .unwrap()
            .replace('\n', "\r\n");
        assert!(read_trials_as_written(crlf.as_bytes()).is_none());
        let path = Path::new("trials.csv");
        assert_eq!(read_trials_bytes(crlf.as_bytes(), path).unwrap(), records);
        let truncated = &bytes[..bytes.len() - 5];
        assert!(read_trials_as_written(truncated).is_none());
        assert!(read_trials_bytes(truncated, path).is_err());
        let header_only = format!("{}\n", TRIAL_HEADER.join(","));
        assert_eq!(
            read_trials_as_written(header_only.as_bytes()),
            Some(Vec::new())
        );
    }

    /// The byte-level row parser agrees with the field parser on every row it accepts, and
    /// refuses (leaving it to the csv reader) every row not in the written form.
    #[test]
    fn the_row_parser_reads_written_rows_as_the_field_parser_does_and_refuses_the_rest() {
        let row = |fields: &[&str]| fields.join(",");
        let mut good: Vec<String> = vec![
            "0,0,3,30,0,13,124,0,0,0,30,0,0,0,0,0,0,0,0,0,0,0,30,0,0,0,13".to_string(),
            format!("4294967295,1,0,1,1,1,0{}", ",4294967295".repeat(20)),
        ];
        good.push(good[0].replacen("0,0,3", "00,000,3", 1)); // leading zeros: the same numbers
        for line in &good {
            let fields: Vec<&str> = line.split(',').collect();
            let slow = TrialRecord::from_fields(&fields).unwrap();
            assert_eq!(trial_row_as_written(line.as_bytes()), Some(slow), "{line}");
        }
        let base: Vec<&str> = good[0].split(',').collect();
        let with = |i: usize, v: &str| {
            let mut f = base.clone();
            f[i] = v;
            row(&f)
        };
        for bad in [
            with(0, "+1"),
            with(3, " 3"),
            with(3, ""),
            with(5, "4294967296"),
            with(5, "00000000001"),
            with(5, "18446744073709551626"), // wraps a u64 to 10
            with(6, &"9".repeat(40)),
            format!("{},", good[0]),
            with(2, "4"),
            with(4, "2"),
            format!("{},7", good[0]),
            row(&base[..26]),
            String::new(),
            format!("{}\r", good[0]),
        ] {
            assert_eq!(trial_row_as_written(bad.as_bytes()), None, "{bad:?}");
        }
        // What the csv reader makes of a signed count is what it made before: the same record.
        let signed = with(0, "+0");
        let fields: Vec<&str> = signed.split(',').collect();
        assert_eq!(
            TrialRecord::from_fields(&fields).unwrap(),
            trial_row_as_written(good[0].as_bytes()).unwrap()
        );
    }
}
