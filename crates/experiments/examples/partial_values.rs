//! §6.1's claim for partial suppression, measured: after training, are the values of consistent
//! internal states "near their average" under noisy returns, and those of inconsistent ones "around a
//! fraction (95%) of their lowest values"? For each experiment named on the command line (default:
//! the Section 6.1 lions and `lion`), trains its runs and compares the lion's values with the
//! exact values of the noisy task (`deictic_experiments::values`).
//!
//! ```sh
//! cargo run --release -p deictic-experiments --example partial_values -- [--runs N] [--seed S] [NAME ...]
//! ```

use deictic_experiments::config::{named, names};
use deictic_experiments::records::Estimate;
use deictic_experiments::values::compare_values;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut runs = None;
    if let Some(i) = args.iter().position(|a| a == "--runs") {
        runs = Some(args[i + 1].parse::<u32>().expect("--runs N"));
        args.drain(i..=i + 1);
    }
    let mut seed = None;
    if let Some(i) = args.iter().position(|a| a == "--seed") {
        seed = Some(args[i + 1].parse::<u64>().expect("--seed S"));
        args.drain(i..=i + 1);
    }
    if args.is_empty() {
        args = [
            names::LION,
            names::LION_SLIP_5,
            names::LION_JITTER,
            names::LION_THRESHOLD_SLIP_5,
            names::LION_THRESHOLD_JITTER,
            names::LION_PARTIAL_SLIP_5,
            names::LION_PARTIAL_JITTER,
        ]
        .map(String::from)
        .to_vec();
    }
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let show = |e: &Estimate, scale: f64| format!("{:.3} ± {:.3}", e.mean * scale, e.ci95 * scale);
    println!(
        "| experiment | consistent states | V / exact mean | within ±10 % | below half | inconsistent states | V / lowest exact |"
    );
    println!("|---|---|---|---|---|---|---|");
    for name in &args {
        let mut c = named(name).unwrap_or_else(|e| panic!("{e}"));
        if let Some(r) = runs {
            c.runs = r;
        }
        if let Some(s) = seed {
            c.seed = s;
        }
        let c = c.check().expect("a named experiment is valid");
        let v = compare_values(&c, 0..c.runs, 100, threads).unwrap_or_else(|e| panic!("{e}"));
        println!(
            "| `{name}` | {:.1} | {} | {} | {} | {:.1} | {} |",
            v.consistent.mean,
            show(&v.consistent_ratio, 1.0),
            show(&v.consistent_within_10, 1.0),
            show(&v.consistent_below_half, 1.0),
            v.inconsistent.mean,
            show(&v.inconsistent_ratio_to_lowest, 1.0),
        );
    }
}
