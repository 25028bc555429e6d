//! Running an experiment end to end: the runner on a thread pool with a progress bar, then the
//! result folder written (see [`crate::output`]).

use crate::config::{ExperimentConfig, TaskConfig};
use crate::output::{write_results, Manifest, OutputError, RunData};
use crate::runner::{run_blocks, run_chain};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Runs every run of `config` and returns the data, showing a progress bar on stderr if asked.
pub fn run_data(config: &ExperimentConfig, threads: usize, progress_bar: bool) -> RunData {
    let done = AtomicU64::new(0);
    let finished = AtomicBool::new(false);
    let total = config.runs as u64 * config.trials as u64;
    std::thread::scope(|scope| {
        if progress_bar {
            let (done, finished) = (&done, &finished);
            let name = config.name.clone();
            scope.spawn(move || {
                let bar = ProgressBar::new(total);
                bar.set_style(
                    ProgressStyle::with_template(
                        "{prefix:>20} [{bar:40}] {pos}/{len} trials ({eta} left)",
                    )
                    .expect("a valid template")
                    .progress_chars("=> "),
                );
                bar.set_prefix(name);
                while !finished.load(Ordering::Relaxed) {
                    bar.set_position(done.load(Ordering::Relaxed));
                    std::thread::sleep(Duration::from_millis(100));
                }
                bar.set_position(total);
                bar.finish();
            });
        }
        let data = match config.task {
            TaskConfig::Blocks { .. } => {
                RunData::Blocks(run_blocks(config, 0..config.runs, threads, &done))
            }
            TaskConfig::Chain { .. } => {
                RunData::Chain(run_chain(config, 0..config.runs, threads, &done))
            }
        };
        finished.store(true, Ordering::Relaxed);
        data
    })
}

/// Runs `config` and writes its result folder to `out`.
pub fn run_and_write(
    config: &ExperimentConfig,
    out: &Path,
    threads: usize,
    progress_bar: bool,
) -> Result<Manifest, OutputError> {
    let start = Instant::now();
    let data = run_data(config, threads, progress_bar);
    write_results(out, config, &data, start.elapsed().as_secs_f64(), threads)
}
