//! The command line's side of a long run: a progress bar drawn from the runner's counters
//! (`deictic_experiments::run::Progress`), and Ctrl-C turned into the runner's interrupt flag.

use deictic_experiments::config::Experiment;
use deictic_experiments::output::Manifest;
use deictic_experiments::run::{self, Progress, RunError, RunOptions};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Set by Ctrl-C (SIGINT) or SIGTERM once [`install_interrupt_handler`] has run.
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Makes Ctrl-C (SIGINT) stop the run, and SIGTERM too (what `scancel` and a preempting scheduler
/// send): the runs in progress are abandoned, the saved ones kept, and the program says how many
/// are saved and exits with code 1. SIGHUP is left as it is, so that `nohup` still keeps a run
/// going when its terminal closes.
pub fn install_interrupt_handler() {
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
    #[cfg(unix)]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            // A thread that waits for SIGTERM (signal-hook's safe iterator; the handler itself
            // only records the signal).
            if let Ok(mut signals) =
                signal_hook::iterator::Signals::new([signal_hook::consts::SIGTERM])
            {
                std::thread::spawn(move || {
                    for _ in signals.forever() {
                        INTERRUPTED.store(true, Ordering::SeqCst);
                    }
                });
            }
        });
    }
}

/// [`run::run_and_write_with`] with Ctrl-C wired to [`INTERRUPTED`] and, if `bar`, a progress bar
/// on stderr redrawn every 100 ms from the runner's counters (from the moment the runner has
/// counted the trials to do, so a refusal before that draws none). The drawing thread is woken
/// when the run returns, so the program does not wait out its last 100 ms.
pub fn run_with_bar(
    config: &Experiment,
    out: &Path,
    options: RunOptions<'_>,
    bar: bool,
) -> Result<Option<Manifest>, RunError> {
    install_interrupt_handler();
    let progress = Progress::default();
    let options = RunOptions {
        progress: Some(&progress),
        interrupt: Some(&INTERRUPTED),
        ..options
    };
    std::thread::scope(|scope| {
        let drawer = bar.then(|| {
            let (progress, name) = (&progress, config.name.clone());
            scope.spawn(move || draw(progress, name))
        });
        // The runner sets `finished` on every way out, which ends the drawing thread once it
        // wakes: at its next tick, or at once when unparked here.
        let result = run::run_and_write_with(config, out, options);
        if let Some(drawer) = &drawer {
            drawer.thread().unpark();
        }
        result
    })
}

/// Draws the bar until `progress.finished`, waking every 100 ms (10 ms before the total is
/// known) or when [`run_with_bar`] unparks it.
fn draw(progress: &Progress, name: String) {
    while progress.total.load(Ordering::Relaxed) == 0 {
        if progress.finished.load(Ordering::Relaxed) {
            return;
        }
        std::thread::park_timeout(Duration::from_millis(10));
    }
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{prefix:>20} [{bar:40}] {pos}/{len} trials ({eta} left)")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(name);
    let update = |bar: &ProgressBar| {
        bar.set_length(progress.total.load(Ordering::Relaxed));
        bar.set_position(progress.done.load(Ordering::Relaxed));
    };
    while !progress.finished.load(Ordering::Relaxed) {
        update(&bar);
        std::thread::park_timeout(Duration::from_millis(100));
    }
    update(&bar);
    bar.finish();
}
