//! The code fingerprint of saved runs: which source files decide the records, and a hash of their
//! tokens with comments and formatting left out. The build script compiles this same file (`build.rs`
//! declares it with `#[path]`) and passes the result to the library as `DEICTIC_CODE_FINGERPRINT`,
//! which [`crate::output::code_fingerprint`] returns; the tests below check the code that computes
//! it, and that it covers every source file that feeds the records.
//!
//! In the workspace the fingerprint covers `Cargo.lock` (the versions of `rand` and `rand_pcg`),
//! every `.rs` file under `src/` of the crates in [`RECORD_CRATES`], and every `.rs` file under
//! `src/` of deictic-experiments (all of it configures, runs, labels, records or saves runs: the
//! report and the command line live in deictic-report and deictic-cli, which cannot change a
//! record). Built from a packaged crate (the
//! sibling crates absent), it covers this package's own sources only and says so: its value ends
//! in [`PACKAGE_ONLY_SUFFIX`].

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// The workspace crates (folders under `crates/`) other than deictic-experiments whose every
/// source file is in the fingerprint: all of them decide what a run does.
pub const RECORD_CRATES: &[&str] = &["mdp", "blocks", "perception", "learners"];

/// What the fingerprint of a packaged build (no sibling crates next to this one) ends with.
pub const PACKAGE_ONLY_SUFFIX: &str = "-package-only";

/// The files [`fingerprint`] hashes, found by [`record_sources`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordSources {
    /// Each file's name in the hash (its path from the workspace root, or from the package root
    /// if [`Self::package_only`], with `/` separators) and its path on disk, sorted by name.
    pub files: Vec<(String, PathBuf)>,
    /// The sibling crates were not found (a packaged crate), so only this package's own sources
    /// are hashed.
    pub package_only: bool,
    /// The files and folders whose change must run the build script again
    /// (`cargo:rerun-if-changed`; a folder is scanned recursively).
    pub watch: Vec<PathBuf>,
}

/// The files that decide the records, for the package whose manifest folder is `manifest_dir`
/// (`CARGO_MANIFEST_DIR` of deictic-experiments). In the workspace (`manifest_dir/../..` holds
/// `Cargo.lock` and the [`RECORD_CRATES`], and its `crates/experiments` is `manifest_dir`):
/// `Cargo.lock`, all `.rs` files under `src/` of those crates, and those of this crate. Otherwise the latter alone (and this package's `Cargo.lock`, if any).
pub fn record_sources(manifest_dir: &Path) -> io::Result<RecordSources> {
    let root = manifest_dir.join("../..");
    let in_workspace = root.join("Cargo.lock").is_file()
        && RECORD_CRATES
            .iter()
            .all(|c| root.join("crates").join(c).join("src").is_dir())
        && same_folder(&root.join("crates/experiments"), manifest_dir);
    let own_src = manifest_dir.join("src");
    let mut files = Vec::new();
    let mut watch = Vec::new();
    let own_prefix = if in_workspace {
        files.push(("Cargo.lock".to_string(), root.join("Cargo.lock")));
        watch.push(root.join("Cargo.lock"));
        for krate in RECORD_CRATES {
            let src = root.join("crates").join(krate).join("src");
            for (rel, path) in rs_files(&src)? {
                files.push((format!("crates/{krate}/src/{rel}"), path));
            }
            watch.push(src);
        }
        "crates/experiments/src"
    } else {
        let lock = manifest_dir.join("Cargo.lock");
        if lock.is_file() {
            files.push(("Cargo.lock".to_string(), lock.clone()));
            watch.push(lock);
        }
        "src"
    };
    for (rel, path) in rs_files(&own_src)? {
        files.push((format!("{own_prefix}/{rel}"), path));
    }
    watch.push(own_src);
    files.sort();
    Ok(RecordSources {
        files,
        package_only: !in_workspace,
        watch,
    })
}

/// The fingerprint of `sources`: 16 hex digits of FNV-1a 64 over the name, length and content of
/// each file in order, where the content of a `.rs` file is [`normalize_rust`] of it and that of
/// another file (`Cargo.lock`) its text with `\r\n` read as `\n`; followed by
/// [`PACKAGE_ONLY_SUFFIX`] if [`RecordSources::package_only`].
pub fn fingerprint(sources: &RecordSources) -> io::Result<String> {
    let mut h = FNV_OFFSET;
    for (name, path) in &sources.files {
        let text = fs::read_to_string(path)
            .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
        let body = if name.ends_with(".rs") {
            normalize_rust(&text)
        } else {
            text.replace("\r\n", "\n")
        };
        h = fnv1a64(h, name.as_bytes());
        h = fnv1a64(h, &(body.len() as u64).to_le_bytes());
        h = fnv1a64(h, body.as_bytes());
    }
    let suffix = if sources.package_only {
        PACKAGE_ONLY_SUFFIX
    } else {
        ""
    };
    Ok(format!("{h:016x}{suffix}"))
}

/// The FNV-1a 64 offset basis, the start value of [`fnv1a64`].
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a 64 of `bytes`, continuing from `h` ([`FNV_OFFSET`] to start). Also the checksum of
/// the result files of manifests written before XXH64 (`crate::checksum::Fnv1a`).
#[inline]
pub fn fnv1a64(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Rust source text with its comments (`//`, `/* */` nested, doc comments included) removed and
/// its whitespace outside literals normalized, so that a comment-only or formatting-only edit
/// gives the same text and any edit of a token gives another. A run of whitespace and comments
/// becomes one space between two characters of the same class (both identifier-like, i.e.
/// letters, digits, `_`, quotes, or both operator characters, so `a & &b` stays apart from
/// `a && b`), and nothing otherwise (next to a bracket, `,` or `;`, or between an identifier and
/// an operator). String, byte-string, C-string, raw-string and char literals are copied
/// verbatim; a `'` that starts no char literal (a lifetime or label) is an ordinary character.
pub fn normalize_rust(src: &str) -> String {
    let s: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut last: Option<char> = None;
    let mut gap = false;
    let mut i = 0;
    while i < s.len() {
        let c = s[i];
        let next = s.get(i + 1).copied();
        if c.is_whitespace() {
            gap = true;
            i += 1;
            continue;
        }
        if c == '/' && next == Some('/') {
            while i < s.len() && s[i] != '\n' {
                i += 1;
            }
            gap = true;
            continue;
        }
        if c == '/' && next == Some('*') {
            let mut depth = 0usize;
            while i < s.len() {
                if s[i] == '/' && s.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if s[i] == '*' && s.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            gap = true;
            continue;
        }
        let (end, end_char) = match literal_end(&s, i) {
            Some(end) => (end, '"'),
            None => (i + 1, c),
        };
        if gap && last.is_some_and(|l| needs_space(l, c)) {
            out.push(' ');
        }
        gap = false;
        out.extend(&s[i..end]);
        last = Some(end_char);
        i = end;
    }
    out
}

/// Whether `c` can be part of an identifier or a number.
fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The class of a character for [`needs_space`]: 0 identifier-like (letters, digits, `_`, and
/// the quotes of literals), 1 an operator character, 2 a bracket, `,` or `;` (which join with
/// nothing).
fn class(c: char) -> u8 {
    if is_ident(c) || c == '"' || c == '\'' {
        0
    } else if "()[]{},;".contains(c) {
        2
    } else {
        1
    }
}

/// Whether whitespace between `a` and `b` is kept (as one space) by [`normalize_rust`].
fn needs_space(a: char, b: char) -> bool {
    let (x, y) = (class(a), class(b));
    x == y && x != 2
}

/// If a string, byte-string, C-string, raw-string, char or byte literal starts at `i`, the index
/// just past its end (the end of the text if it is not closed).
fn literal_end(s: &[char], i: usize) -> Option<usize> {
    let at = |k: usize| s.get(k).copied();
    let token_start = i == 0 || !is_ident(s[i - 1]);
    let mut j = i;
    if token_start
        && matches!(at(j), Some('b' | 'c'))
        && matches!(at(j + 1), Some('"' | '\'' | 'r'))
    {
        j += 1;
    }
    if token_start && at(j) == Some('r') {
        let mut k = j + 1;
        let mut hashes = 0;
        while at(k) == Some('#') {
            hashes += 1;
            k += 1;
        }
        if at(k) != Some('"') {
            return None;
        }
        k += 1;
        loop {
            match at(k) {
                None => return Some(s.len()),
                Some('"') if (1..=hashes).all(|h| at(k + h) == Some('#')) => {
                    return Some(k + 1 + hashes)
                }
                _ => k += 1,
            }
        }
    }
    match at(j) {
        Some('"') => {
            let mut k = j + 1;
            loop {
                match at(k) {
                    None => return Some(s.len()),
                    Some('\\') => k += 2,
                    Some('"') => return Some(k + 1),
                    _ => k += 1,
                }
            }
        }
        Some('\'') if at(j + 1) == Some('\\') => {
            // An escape: the escaped character (perhaps `'`), then up to the closing quote.
            let mut k = j + 3;
            while let Some(ch) = at(k) {
                if ch == '\'' {
                    return Some(k + 1);
                }
                k += 1;
            }
            Some(s.len())
        }
        Some('\'') if at(j + 1).is_some() && at(j + 2) == Some('\'') => Some(j + 3),
        _ => None,
    }
}

/// The `.rs` files under `dir`, as (path from `dir` with `/` separators, path on disk), sorted.
fn rs_files(dir: &Path) -> io::Result<Vec<(String, PathBuf)>> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in fs::read_dir(&d)? {
            let path = entry?.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path
                    .strip_prefix(dir)
                    .expect("found under dir")
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect::<Vec<_>>()
                    .join("/");
                found.push((rel, path));
            }
        }
    }
    found.sort();
    Ok(found)
}

/// Whether `a` and `b` name the same existing folder.
fn same_folder(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{code_fingerprint, code_fingerprint_files};
    use std::collections::BTreeSet;

    fn workspace_root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    /// The `deictic-*` crates in the `[dependencies]` of `crates/NAME/Cargo.toml`, without the
    /// prefix.
    fn workspace_dependencies(name: &str) -> Vec<String> {
        let toml = fs::read_to_string(
            workspace_root()
                .join("crates")
                .join(name)
                .join("Cargo.toml"),
        )
        .unwrap();
        let mut in_deps = false;
        let mut deps = Vec::new();
        for line in toml.lines().map(str::trim) {
            if line.starts_with('[') {
                in_deps = line == "[dependencies]";
            } else if in_deps {
                if let Some(rest) = line.strip_prefix("deictic-") {
                    let end = rest.find(|c: char| !(c.is_alphanumeric() || c == '-' || c == '_'));
                    deps.push(rest[..end.unwrap_or(rest.len())].to_string());
                }
            }
        }
        deps
    }

    /// Every `.rs` file under `dir`, by a walk of its own (not [`rs_files`]).
    fn walk(dir: &Path, rel: &str, found: &mut Vec<String>) {
        for entry in fs::read_dir(dir).unwrap() {
            let entry = entry.unwrap();
            let name = entry.file_name().into_string().unwrap();
            let rel = format!("{rel}/{name}");
            if entry.file_type().unwrap().is_dir() {
                walk(&entry.path(), &rel, found);
            } else if name.ends_with(".rs") {
                found.push(rel);
            }
        }
    }

    /// The crates that feed the records are this crate's workspace dependencies and theirs, and
    /// every source file under `src/` of each is in the fingerprint (a new file too: the build
    /// script lists the folders, it has no list of files), as is every source file of this crate.
    #[test]
    fn every_source_file_that_feeds_the_records_is_in_the_fingerprint() {
        let mut feeding = BTreeSet::new();
        let mut todo = workspace_dependencies("experiments");
        while let Some(c) = todo.pop() {
            if feeding.insert(c.clone()) {
                todo.extend(workspace_dependencies(&c));
            }
        }
        let listed: BTreeSet<String> = RECORD_CRATES.iter().map(|c| c.to_string()).collect();
        assert_eq!(
            feeding, listed,
            "RECORD_CRATES must be the crates deictic-experiments uses"
        );

        let hashed: Vec<&str> = code_fingerprint_files().collect();
        let root = workspace_root();
        let mut expected = vec!["Cargo.lock".to_string()];
        for krate in RECORD_CRATES {
            let rel = format!("crates/{krate}/src");
            walk(&root.join(&rel), &rel, &mut expected);
        }
        let mut own = Vec::new();
        walk(&root.join("crates/experiments/src"), "", &mut own);
        for rel in own {
            expected.push(format!("crates/experiments/src{rel}"));
        }
        for name in &expected {
            assert!(
                hashed.contains(&name.as_str()),
                "{name} feeds the records but is not in the code fingerprint"
            );
        }
        for name in &hashed {
            assert!(
                expected.iter().any(|e| e == name),
                "{name} is in the code fingerprint but is not a source file that feeds the records"
            );
        }
        for name in [
            "crates/experiments/src/config.rs",
            "crates/experiments/src/consistency.rs",
            "crates/experiments/src/labels.rs",
            "crates/experiments/src/output.rs",
            "crates/experiments/src/records.rs",
            "crates/experiments/src/run.rs",
            "crates/experiments/src/runner.rs",
            "crates/learners/src/oracle.rs",
        ] {
            assert!(
                hashed.contains(&name),
                "{name} is not in the code fingerprint"
            );
        }
        let fp = code_fingerprint();
        assert!(
            fp.len() == 16 && fp.chars().all(|c| c.is_ascii_hexdigit()),
            "a workspace build has a full fingerprint, not {fp}"
        );
    }

    /// The fingerprint the build embedded is the one the same code computes now.
    #[test]
    fn the_embedded_fingerprint_is_that_of_the_sources() {
        let sources = record_sources(Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap();
        assert!(!sources.package_only);
        assert_eq!(fingerprint(&sources).unwrap(), code_fingerprint());
        let names: Vec<&str> = sources.files.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, code_fingerprint_files().collect::<Vec<_>>());
    }

    const CODE: &str = r##"//! A module.
use std::fmt; // a comment

/// Adds.
pub fn add<'a>(a: &'a u8, b: u8) -> u8 {
    let s = "a // not a comment /* nor this */";
    let r = r#"raw " // still a string"#;
    let c = '"'; let q = '\''; let bs = b'\\';
    /* a /* nested */ comment */
    *a + b
}
"##;

    #[test]
    fn the_normalizer_drops_comments_and_formatting() {
        assert_eq!(
            normalize_rust("fn f(a: u8,\n    b: u8) -> u8 { a + b } // sum"),
            "fn f(a:u8,b:u8)->u8{a+b}"
        );
        let reformatted = r##"
use std::fmt;
/* moved */ pub fn add<'a>(
    a: &'a u8,
    b: u8,   // a new comment
) -> u8 {
        let s = "a // not a comment /* nor this */";
        let r = r#"raw " // still a string"#;
        let c = '"';
        let q = '\'';
        let bs = b'\\';
        *a+b
    }
"##;
        // The trailing comma after `b: u8` is a token: rustfmt adds one when it breaks the line.
        let without_comma = reformatted.replace("b: u8,   //", "b: u8   //");
        assert_eq!(normalize_rust(CODE), normalize_rust(&without_comma));
        assert_eq!(
            fnv1a64(FNV_OFFSET, normalize_rust(CODE).as_bytes()),
            fnv1a64(FNV_OFFSET, normalize_rust(&without_comma).as_bytes())
        );
        assert!(normalize_rust(CODE).contains(r#""a // not a comment /* nor this */""#));
        assert!(normalize_rust(CODE).contains(r##"r#"raw " // still a string"#"##));
        assert!(!normalize_rust(CODE).contains("nested"));
        assert!(!normalize_rust(CODE).contains("Adds"));
    }

    #[test]
    fn the_normalizer_keeps_every_token() {
        let n = normalize_rust(CODE);
        for edit in [
            ("*a + b", "*a - b"),
            ("b: u8)", "b: u16)"),
            ("not a comment", "not  a comment"),
            ("still a string", "still a  string"),
            ("'\"'", "'x'"),
            ("let c", "let mut c"),
            ("pub fn", "pub(crate) fn"),
        ] {
            assert!(CODE.contains(edit.0), "{}", edit.0);
            assert_ne!(n, normalize_rust(&CODE.replace(edit.0, edit.1)), "{edit:?}");
        }
        assert_ne!(normalize_rust("a && b"), normalize_rust("a & &b"));
        assert_ne!(normalize_rust("let x"), normalize_rust("letx"));
        assert_ne!(normalize_rust("1 u8"), normalize_rust("1u8"));
        assert_ne!(normalize_rust("b 'x'"), normalize_rust("b'x'"));
        assert_ne!(normalize_rust("a/**/b"), normalize_rust("ab"));
        // A lifetime is not a char literal: the comment after it is still dropped.
        assert_eq!(normalize_rust("&'a str // x'"), "&'a str");
        assert_eq!(normalize_rust("r#type // x"), "r#type");
        assert_eq!(normalize_rust("br\"\\\" // x"), "br\"\\\"");
    }

    /// A copy of the workspace's record sources under a new temporary folder, with
    /// `crates/experiments/src/consistency.rs` edited by `edit`; its fingerprint.
    fn fingerprint_with_label_module(tag: &str, edit: impl Fn(&str) -> String) -> String {
        let root = workspace_root();
        let copy = std::env::temp_dir().join(format!("deictic-fp-{}-{tag}", std::process::id()));
        let _ = fs::remove_dir_all(&copy);
        let sources = record_sources(Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap();
        for (name, path) in &sources.files {
            let to = copy.join(name);
            fs::create_dir_all(to.parent().unwrap()).unwrap();
            let text = fs::read_to_string(path).unwrap();
            let text = if name == "crates/experiments/src/consistency.rs" {
                edit(&text)
            } else {
                text
            };
            fs::write(&to, text).unwrap();
        }
        for krate in RECORD_CRATES {
            fs::create_dir_all(copy.join("crates").join(krate).join("src")).unwrap();
        }
        assert!(root.join("crates/experiments/src/consistency.rs").is_file());
        let copied = record_sources(&copy.join("crates/experiments")).unwrap();
        assert!(!copied.package_only);
        let fp = fingerprint(&copied).unwrap();
        fs::remove_dir_all(&copy).unwrap();
        fp
    }

    /// Editing the label module changes the fingerprint; commenting or reformatting it does not.
    #[test]
    fn an_edit_of_the_label_module_changes_the_fingerprint() {
        let same = fingerprint_with_label_module("same", str::to_string);
        assert_eq!(same, code_fingerprint());
        let commented = fingerprint_with_label_module("comment", |t| {
            let t = t
                .replace(
                    "\npub fn ",
                    "\n/// A new doc line.\n// A new comment.\npub fn ",
                )
                .replace("\n    let ", "\n\n        let /* x */ ");
            format!("// A new comment.\n{t}")
        });
        assert_eq!(commented, code_fingerprint());
        let edited = fingerprint_with_label_module("code", |t| {
            assert!(t.contains("pub fn blocks_analysis("), "the label analysis");
            t.replacen(
                "pub fn blocks_analysis(",
                "pub fn blocks_analysis_renamed(",
                1,
            )
        });
        assert_ne!(edited, code_fingerprint());
    }

    /// Without the sibling crates (a packaged crate), the package's own sources are hashed and
    /// the fingerprint says so.
    #[test]
    fn a_packaged_crate_hashes_its_own_sources_and_says_so() {
        let pkg = std::env::temp_dir().join(format!("deictic-fp-{}-package", std::process::id()));
        let _ = fs::remove_dir_all(&pkg);
        fs::create_dir_all(pkg.join("src/bin")).unwrap();
        fs::write(pkg.join("src/lib.rs"), "//! x\npub mod runner;\n").unwrap();
        fs::write(pkg.join("src/runner.rs"), "//! y\n").unwrap();
        fs::write(pkg.join("src/report.rs"), "//! z\n").unwrap();
        fs::write(pkg.join("src/bin/deictic.rs"), "fn main() {}\n").unwrap();
        let sources = record_sources(&pkg).unwrap();
        assert!(sources.package_only);
        let names: Vec<&str> = sources.files.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "src/bin/deictic.rs",
                "src/lib.rs",
                "src/report.rs",
                "src/runner.rs"
            ]
        );
        let fp = fingerprint(&sources).unwrap();
        assert!(fp.ends_with(PACKAGE_ONLY_SUFFIX) && fp.len() == 16 + PACKAGE_ONLY_SUFFIX.len());
        fs::remove_dir_all(&pkg).unwrap();
    }
}
