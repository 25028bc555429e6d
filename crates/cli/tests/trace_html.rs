//! `deictic trace NAME --html FILE` on the real binary: it writes one self-contained page (no
//! network reference, the trace as JSON that parses), atomically (no temporary file left), prints
//! only `wrote FILE`, and the page holds exactly the events the text trace prints, from the same
//! replay. The page itself is driven in a browser by tests/browser/run.sh.

use std::path::Path;

mod support;
use support::ok;

/// The JSON embedded in a trace page.
fn embedded(html: &str) -> serde_json::Value {
    let start = html.find("/*TRACE*/").expect("the data marker") + "/*TRACE*/".len();
    let end = start + html[start..].find(";/*END*/").expect("the end marker");
    serde_json::from_str(&html[start..end]).expect("the embedded JSON parses")
}

fn page(args: &[&str], dir: &Path, name: &str) -> (String, serde_json::Value) {
    let path = dir.join(name);
    let p = path.to_str().unwrap();
    let stdout = ok(&[args, &["--html", p]].concat());
    assert_eq!(stdout, format!("wrote {p}\n"));
    let html = std::fs::read_to_string(&path).unwrap();
    let data = embedded(&html);
    (html, data)
}

#[test]
fn the_page_is_self_contained_and_holds_the_events_of_the_text_trace() {
    let d = support::temp_dir("trace-html", "good");
    for (args, name) in [
        (&["trace", "lion"][..], "lion.html"),
        (&["trace", "lion", "--trial", "300"][..], "lion-300.html"),
        (
            &["trace", "lion-outliers", "--trial", "5"][..],
            "outliers.html",
        ),
    ] {
        let (html, data) = page(args, &d, name);
        assert!(!html.contains("http://") && !html.contains("https://"));
        let text = ok(args);
        let kinds: Vec<&str> = text
            .lines()
            .filter_map(|l| {
                if l.starts_with("    look ") {
                    Some("perceptual")
                } else if l.starts_with("step ") {
                    Some("overt")
                } else if l.starts_with("    update ") {
                    Some("update")
                } else {
                    None
                }
            })
            .collect();
        let events = data["events"].as_array().expect("events");
        let shown: Vec<&str> = events.iter().map(|e| e["kind"].as_str().unwrap()).collect();
        assert_eq!(shown, kinds, "{args:?}: the page and the text differ");
        assert!(!kinds.is_empty());
        let first = text.lines().next().unwrap();
        assert!(first.contains(&format!("start pile {} ", data["start"].as_str().unwrap())));
        // lion-outliers piles are too large for the exact analysis: no labels, said so.
        assert_eq!(data["labelled"], !args.contains(&"lion-outliers"));
        for e in events {
            assert!(data["frames"][e["frame"].as_u64().unwrap() as usize].is_object());
        }
    }
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| !n.ends_with(".html"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_learner_without_a_trace_gives_a_page_with_the_start_pile() {
    let d = support::temp_dir("trace-html", "plain");
    let (_, data) = page(&["trace", "plain-q"], &d, "plain.html");
    assert_eq!(data["records_trace"], false);
    assert_eq!(data["events"].as_array().map(Vec::len), Some(0));
    assert_eq!(data["frames"].as_array().map(Vec::len), Some(1));
    let _ = std::fs::remove_dir_all(&d);
}
