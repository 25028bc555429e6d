//! `deictic consistency blocks --system NAME` on the real binary: the default system's output is
//! the output without the flag, byte for byte, in every format and with `--config`; the other
//! systems (docs/model.md sections 3.7 and 3.8) say which system they analysed and give their own
//! numbers. The refused values are tested in bad_input.rs.

mod support;
use support::ok;

/// The summary row of an analysis (the line after the header).
fn row(summary: &str) -> Vec<String> {
    let mut lines = summary.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("world_states,pairs,internal_states"),
        "{summary}"
    );
    lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect()
}

#[test]
fn figure3_is_the_default_byte_for_byte() {
    for format in ["text", "csv", "summary"] {
        let plain = ok(&["consistency", "blocks", "--blocks", "3", "--format", format]);
        let named = ok(&[
            "consistency",
            "blocks",
            "--blocks",
            "3",
            "--format",
            format,
            "--system",
            "figure3",
        ]);
        assert_eq!(plain, named, "{format}");
    }
    let plain = ok(&["consistency", "blocks", "--config", "lion-green-on-blue"]);
    let named = ok(&[
        "consistency",
        "blocks",
        "--config",
        "lion-green-on-blue",
        "--system",
        "figure3",
    ]);
    assert_eq!(plain, named);
    assert!(
        plain.contains("Figure 3 system with default choices"),
        "{plain}"
    );
}

#[test]
fn each_system_analyses_the_two_block_task() {
    // 30 non-terminal world states (docs/model.md section 8a; derived in
    // crates/experiments/src/consistency.rs); pairs 30 × 3, 30 × 9, 30 × 1; assumption 1 holds.
    let expected = [
        ("figure3", "90", "68"),
        ("third-marker", "270", "212"),
        ("propositional", "30", "30"),
    ];
    for (system, pairs, internal) in expected {
        let r = row(&ok(&[
            "consistency",
            "blocks",
            "--blocks",
            "2",
            "--format",
            "summary",
            "--system",
            system,
        ]));
        assert_eq!(r[0], "30", "{system}");
        assert_eq!(
            (r[1].as_str(), r[2].as_str()),
            (pairs, internal),
            "{system}"
        );
        // No world state without a consistent representation, in any class.
        assert_eq!(r[10..14], ["0", "0", "0", "0"], "{system}");
    }
    let text = ok(&[
        "consistency",
        "blocks",
        "--blocks",
        "2",
        "--system",
        "propositional",
    ]);
    assert!(text.contains("propositional view"), "{text}");
    assert!(
        text.contains("internal states: 30, consistent: 30 (100.0 %)"),
        "{text}"
    );
    assert!(text.contains("assumption 1, Section 4, holds"), "{text}");
    // Two blocks have no difficult piles: their optimum reads "none", not NaN (the summary row
    // keeps NaN, as its help says).
    assert!(
        text.contains(
            "by class: easy 1.33, intermediate 5.00, difficult none, most_difficult none"
        ),
        "{text}"
    );
    assert!(!text.contains("NaN"), "{text}");
}

/// `deictic consistency blocks --config lion-clear-green-red` with `extra` arguments; its stdout.
fn clear_green_and_red(extra: &[&str]) -> String {
    ok(&[
        &["consistency", "blocks", "--config", "lion-clear-green-red"][..],
        extra,
    ]
    .concat())
}

#[test]
fn the_other_systems_take_a_config_and_every_format() {
    let text = clear_green_and_red(&["--system", "third-marker"]);
    assert!(
        text.starts_with(
            "task: blocks, 4 blocks (one green), goal clear-green-and-red, third-marker system"
        ),
        "{text}"
    );
    assert!(text.contains("configuration = the bindings of both attention markers"));
    let csv = clear_green_and_red(&["--system", "propositional", "--format", "csv"]);
    // One row per internal state, each representing one world state and consistent.
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 1267);
    assert!(rows
        .iter()
        .all(|r| r.split(',').nth(1) == Some("1") && r.split(',').nth(3) == Some("true")));
    // The same world states as Figure 3's analysis of the task.
    let f3 = row(&clear_green_and_red(&["--format", "summary"]));
    let t3 = row(&clear_green_and_red(&[
        "--format",
        "summary",
        "--system",
        "third-marker",
    ]));
    assert_eq!(f3[0], t3[0]);
    assert_eq!(f3[0], "1267");
    let pairs: usize = t3[1].parse().unwrap();
    assert_eq!(pairs, 1267 * 25, "5 × 5 attention bindings per world state");
}
