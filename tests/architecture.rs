//! The repository's layout rules, checked from the source text.
//!
//! ARCHITECTURE.md states them; this test keeps them true:
//! - no import circle between sibling modules of a crate (module `a` naming
//!   `crate::b::…` while `b` names `crate::a::…`, directly or through a
//!   longer loop, `super::` paths included);
//! - no command module of the binary names another command module;
//! - no Rust file over [`MAX_LINES`] lines unless its module doc says why it
//!   reads best whole;
//! - no reference to notes outside the repository, and every crate has a
//!   description and a README.
//!
//! It reads the sources as text, so it sees `use` trees and inline
//! `crate::`/`super::`/`self::` paths outside comments and `#[cfg(test)]`
//! modules; tests may reach anywhere.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The size above which a file must justify itself ("about 600 lines").
const MAX_LINES: usize = 650;

/// The phrase a long file's `//!` doc uses to say it is one algorithm.
const WHOLE: &str = "reads best whole";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One crate's source tree: its name and its `src/` directory.
fn crates() -> Vec<(String, PathBuf)> {
    let mut out = vec![("maglev (binary)".to_string(), root().join("src"))];
    let mut dirs: Vec<_> = fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("Cargo.toml").is_file())
        .collect();
    dirs.sort();
    for d in dirs {
        let name = d.file_name().unwrap().to_string_lossy().into_owned();
        out.push((name, d.join("src")));
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            if p.file_name().is_some_and(|n| n != "target") {
                rust_files(&p, out);
            }
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file under `src/`: `lmi/expr.rs` is `[lmi, expr]`,
/// `lmi/mod.rs` is `[lmi]`, `lib.rs` and `main.rs` are `[]`.
fn module_path(src: &Path, file: &Path) -> Option<Vec<String>> {
    let rel = file.strip_prefix(src).ok()?;
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let last = parts.pop()?.strip_suffix(".rs")?.to_string();
    if parts.is_empty() && (last == "lib" || last == "main") {
        return Some(parts);
    }
    if last != "mod" {
        parts.push(last);
    }
    // A `bin/` or `bench`-style extra root is not part of the library tree.
    if parts.first().is_some_and(|p| p == "bin") {
        return None;
    }
    Some(parts)
}

/// The source with comments removed and `#[cfg(test)]` items skipped, so
/// that doc links and unit tests do not count as dependencies.
fn code_of(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if b[i] == b'"' {
            // A string literal: its contents are not code.
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    skip_test_modules(&out)
}

/// Removes every `#[cfg(test)]`-gated item (a `mod tests { … }` or a
/// single `fn`/`use`), matching braces.
fn skip_test_modules(code: &str) -> String {
    let mut out = String::new();
    let mut rest = code;
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let after = &rest[at..];
        let (brace, semi) = (after.find('{'), after.find(';'));
        let end = match (brace, semi) {
            (Some(o), Some(s)) if s < o => s + 1,
            (Some(o), _) => {
                let mut depth = 0usize;
                let mut end = after.len();
                for (k, ch) in after[o..].char_indices() {
                    match ch {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                end = o + k + 1;
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                end
            }
            (None, Some(s)) => s + 1,
            (None, None) => after.len(),
        };
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Expands a `use` tree (`crate::{a::X, b::{c, d}}`) into its paths.
fn expand_use(tree: &str) -> Vec<Vec<String>> {
    fn go(prefix: &[String], tree: &str, out: &mut Vec<Vec<String>>) {
        let tree = tree.trim();
        if let Some(open) = tree.find('{') {
            let head: Vec<String> = tree[..open]
                .split("::")
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect();
            let mut base = prefix.to_vec();
            base.extend(head);
            let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
            let mut depth = 0;
            let mut start = 0;
            for (k, ch) in inner.char_indices() {
                match ch {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        go(&base, &inner[start..k], out);
                        start = k + 1;
                    }
                    _ => {}
                }
            }
            go(&base, &inner[start..], out);
        } else {
            let mut path = prefix.to_vec();
            let tree = tree.split(" as ").next().unwrap_or("");
            path.extend(
                tree.split("::")
                    .map(str::trim)
                    .filter(|s| !s.is_empty() && *s != "*")
                    .map(String::from),
            );
            if !path.is_empty() {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    go(&[], tree, &mut out);
    out
}

/// Every path a file's code names that starts at `crate`, `super` or
/// `self`, plus `use` paths into its own child modules.
fn named_paths(code: &str) -> Vec<Vec<String>> {
    let mut paths = Vec::new();
    // `use` trees.
    let mut rest = code;
    while let Some(at) = rest.find("use ") {
        let before = rest[..at].chars().last();
        let tail = &rest[at + 4..];
        rest = tail;
        if before.is_some_and(is_ident) {
            continue;
        }
        if let Some(end) = tail.find(';') {
            paths.extend(expand_use(&tail[..end]));
        }
    }
    // Inline paths such as `crate::lmi::Problem::new` or `super::X`.
    for start in ["crate::", "super::", "self::"] {
        let mut from = 0;
        while let Some(k) = code[from..].find(start) {
            let at = from + k;
            from = at + start.len();
            if code[..at].chars().last().is_some_and(is_ident) {
                continue;
            }
            let end = code[at..]
                .find(|c: char| !(is_ident(c) || c == ':'))
                .map_or(code.len(), |e| at + e);
            let path: Vec<String> = code[at..end]
                .split("::")
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect();
            paths.push(path);
        }
    }
    paths
}

/// Resolves a named path against the module `here` to an absolute path.
fn absolute(here: &[String], path: &[String], modules: &BTreeSet<Vec<String>>) -> Vec<String> {
    let mut base: Vec<String> = here.to_vec();
    let mut segs = path;
    match segs.first().map(String::as_str) {
        Some("crate") => {
            base.clear();
            segs = &segs[1..];
        }
        Some("self") => segs = &segs[1..],
        Some("super") => {
            while segs.first().is_some_and(|s| s == "super") {
                base.pop();
                segs = &segs[1..];
            }
        }
        Some(first) => {
            let mut child = here.to_vec();
            child.push(first.to_string());
            if !modules.contains(&child) {
                return Vec::new(); // an external crate or a local item
            }
        }
        None => return Vec::new(),
    }
    base.extend(segs.iter().cloned());
    base
}

/// The deepest module (file) that holds an absolute path.
fn owner(abs: &[String], modules: &BTreeSet<Vec<String>>) -> Vec<String> {
    (0..=abs.len())
        .rev()
        .map(|n| abs[..n].to_vec())
        .find(|p| modules.contains(p))
        .unwrap_or_default()
}

/// A dependency between two sibling modules of `parent`, with the file and
/// the path that make it.
#[derive(Debug, Clone)]
struct Edge {
    parent: Vec<String>,
    from: String,
    to: String,
    file: PathBuf,
    path: String,
}

fn sibling_edges(src: &Path) -> Vec<Edge> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mods: BTreeMap<Vec<String>, PathBuf> = files
        .iter()
        .filter_map(|f| module_path(src, f).map(|m| (m, f.clone())))
        .collect();
    let modules: BTreeSet<Vec<String>> = mods.keys().cloned().collect();
    let mut edges = Vec::new();
    for (here, file) in &mods {
        let code = code_of(&fs::read_to_string(file).unwrap());
        for path in named_paths(&code) {
            let target = owner(&absolute(here, &path, &modules), &modules);
            let common = here.iter().zip(&target).take_while(|(a, b)| a == b).count();
            if common == here.len() || common == target.len() {
                continue; // a module and its own ancestor or descendant
            }
            edges.push(Edge {
                parent: here[..common].to_vec(),
                from: here[common].clone(),
                to: target[common].clone(),
                file: file.strip_prefix(root()).unwrap_or(file).to_path_buf(),
                path: path.join("::"),
            });
        }
    }
    edges
}

/// The sibling modules that lie on a circle, per parent module.
fn circles(edges: &[Edge]) -> Vec<(Vec<String>, BTreeSet<String>)> {
    let mut by_parent: BTreeMap<&Vec<String>, BTreeMap<&str, BTreeSet<&str>>> = BTreeMap::new();
    for e in edges {
        by_parent
            .entry(&e.parent)
            .or_default()
            .entry(&e.from)
            .or_default()
            .insert(&e.to);
    }
    let mut out = Vec::new();
    for (parent, graph) in by_parent {
        let reaches = |a: &str, b: &str| {
            let mut seen = BTreeSet::new();
            let mut stack = vec![a];
            while let Some(n) = stack.pop() {
                for &m in graph.get(n).into_iter().flatten() {
                    if m == b {
                        return true;
                    }
                    if seen.insert(m) {
                        stack.push(m);
                    }
                }
            }
            false
        };
        let on_circle: BTreeSet<String> = graph
            .keys()
            .filter(|&&n| reaches(n, n))
            .map(|n| n.to_string())
            .collect();
        if !on_circle.is_empty() {
            out.push((parent.clone(), on_circle));
        }
    }
    out
}

#[test]
fn no_import_circle_inside_a_crate() {
    let mut report = String::new();
    for (name, src) in crates() {
        let edges = sibling_edges(&src);
        for (parent, members) in circles(&edges) {
            let at = if parent.is_empty() {
                "crate root".to_string()
            } else {
                parent.join("::")
            };
            report += &format!("{name}, under {at}: {members:?}\n");
            for e in edges.iter().filter(|e| {
                e.parent == parent && members.contains(&e.from) && members.contains(&e.to)
            }) {
                report += &format!(
                    "    {} -> {}  ({}: {})\n",
                    e.from,
                    e.to,
                    e.file.display(),
                    e.path
                );
            }
        }
    }
    assert!(report.is_empty(), "import circles:\n{report}");
}

#[test]
fn no_command_names_another_command() {
    let edges = sibling_edges(&root().join("src"));
    let bad: Vec<String> = edges
        .iter()
        .filter(|e| e.parent == ["cmd"])
        .map(|e| format!("{} -> {} ({}: {})", e.from, e.to, e.file.display(), e.path))
        .collect();
    assert!(
        bad.is_empty(),
        "commands importing commands:\n{}",
        bad.join("\n")
    );
}

#[test]
fn long_files_say_why_they_read_best_whole() {
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    rust_files(&root().join("tests"), &mut files);
    rust_files(&root().join("crates"), &mut files);
    let mut bad = Vec::new();
    for f in files {
        let text = fs::read_to_string(&f).unwrap();
        let lines = text.lines().count();
        let doc: String = text
            .lines()
            .take_while(|l| l.starts_with("//!") || l.trim().is_empty())
            .collect::<Vec<_>>()
            .join(" ");
        if lines > MAX_LINES && !doc.contains(WHOLE) {
            bad.push(format!(
                "{} ({lines} lines)",
                f.strip_prefix(root()).unwrap().display()
            ));
        }
    }
    assert!(
        bad.is_empty(),
        "files over {MAX_LINES} lines whose //! doc does not say it {WHOLE}:\n{}",
        bad.join("\n")
    );
}

#[test]
fn nothing_points_to_notes_outside_the_repository() {
    let mut files = Vec::new();
    for dir in [
        "src",
        "tests",
        "crates",
        "assets",
        "scenarios",
        "docs",
        "bench",
    ] {
        collect_text(&root().join(dir), &mut files);
    }
    files.push(root().join("README.md"));
    files.push(root().join("ARCHITECTURE.md"));
    let me = root().join("tests").join("architecture.rs");
    let needle = ["DESIGN", ".md"].concat();
    let bad: Vec<String> = files
        .iter()
        .filter(|f| **f != me)
        .filter(|f| fs::read_to_string(f).is_ok_and(|t| t.contains(&needle)))
        .map(|f| f.strip_prefix(root()).unwrap().display().to_string())
        .collect();
    assert!(bad.is_empty(), "files citing {needle}:\n{}", bad.join("\n"));
}

fn collect_text(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for p in entries.map(|e| e.unwrap().path()) {
        if p.is_dir() {
            if p.file_name().is_some_and(|n| n != "target") {
                collect_text(&p, out);
            }
        } else if p
            .extension()
            .is_some_and(|e| ["rs", "toml", "md", "py", "sh"].iter().any(|x| e == *x))
        {
            out.push(p);
        }
    }
}

#[test]
fn every_crate_describes_itself() {
    for (name, src) in crates().into_iter().skip(1) {
        let dir = src.parent().unwrap();
        let manifest = fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        assert!(
            manifest.lines().any(|l| l.starts_with("description")),
            "{name}: Cargo.toml has no description"
        );
        assert!(dir.join("README.md").is_file(), "{name}: no README.md");
        let lib = fs::read_to_string(src.join("lib.rs")).unwrap();
        assert!(lib.starts_with("//!"), "{name}: lib.rs has no crate doc");
    }
    assert!(root().join("ARCHITECTURE.md").is_file());
}

/// The checker itself: a known circle is found, a parent/child pair and a
/// doc link are not circles.
#[test]
fn the_circle_finder_finds_a_circle() {
    let dir = std::env::temp_dir().join(format!("maglev-arch-{}", std::process::id()));
    let src = dir.join("src");
    fs::create_dir_all(src.join("lmi")).unwrap();
    fs::write(src.join("lib.rs"), "mod lmi; mod sdp; mod plain;").unwrap();
    fs::write(src.join("lmi/mod.rs"), "mod expr; pub use expr::E;").unwrap();
    fs::write(src.join("lmi/expr.rs"), "use super::super::sdp::Solve;").unwrap();
    fs::write(
        src.join("sdp.rs"),
        "use crate::{lmi::expr::E, plain};\n/// [`crate::plain::X`]\nfn f() {}",
    )
    .unwrap();
    fs::write(
        src.join("plain.rs"),
        "// crate::sdp::Solve\n#[cfg(test)]\nmod tests { use crate::sdp::Solve; }",
    )
    .unwrap();
    let found = circles(&sibling_edges(&src));
    fs::remove_dir_all(&dir).unwrap();
    assert_eq!(found.len(), 1, "{found:?}");
    let (parent, members) = &found[0];
    assert!(parent.is_empty());
    assert_eq!(
        members.iter().map(String::as_str).collect::<Vec<_>>(),
        ["lmi", "sdp"]
    );
}
