//! The layout of `solver/src/transition/` (docs/solver.md, "Layout"), checked on its sources:
//!
//! 1. every import is explicit: no glob (`use super::*`, `use crate::transition::x::*`), also
//!    not in a test module;
//! 2. no file imports through the root `transition/mod.rs` (the public re-exports): each names
//!    the file that defines what it uses;
//! 3. the imports between files (`use` trees and paths written out in code, through `super::`,
//!    `self::`, `crate::transition::` or a child module's name) form no cycle;
//! 4. they follow the phases: a file imports only from its own phase, from earlier phases and
//!    from the shared leaves, never from a later phase (grid → refine → polish → finish; the
//!    legacy strategies beside the grid; the drivers after all of them).
//!
//! It reads the files as text, with a small tokenizer (comments, strings and character
//! literals skipped), so a future loop or glob fails here and not in review.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A module path below `transition` (`[]` is `transition/mod.rs`).
type ModPath = Vec<String>;

fn transition_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src/transition")
}

/// Every `.rs` file below `dir`, by module path.
fn modules(dir: &Path, prefix: &[String], out: &mut BTreeMap<ModPath, PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        let name = p.file_name().and_then(|n| n.to_str()).expect("a file name");
        if p.is_dir() {
            let mut sub = prefix.to_vec();
            sub.push(name.to_string());
            modules(&p, &sub, out);
        } else if let Some(stem) = name.strip_suffix(".rs") {
            let mut m = prefix.to_vec();
            if stem != "mod" {
                m.push(stem.to_string());
            }
            out.insert(m, p);
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Sep,
    Open,
    Close,
    Comma,
    Star,
    Semi,
    Other,
}

/// The tokens of Rust source, without comments, strings and character literals.
fn tokens(src: &str) -> Vec<Tok> {
    let c: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if ch == 'r' && matches!(c.get(i + 1), Some('"' | '#')) {
            // a raw string r"…" or r#"…"#
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(Tok::Ident("r".into()));
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= c.len() {
                    break;
                }
                if c[j] == '"' && (1..=hashes).all(|h| c.get(j + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            i = j;
        } else if ch == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
        } else if ch == '\'' {
            if c.get(i + 1) == Some(&'\\') {
                // an escaped character literal
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                // a lifetime
                i += 1;
            }
        } else if ch.is_alphanumeric() || ch == '_' {
            let s = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push(Tok::Ident(c[s..i].iter().collect()));
        } else if ch == ':' && c.get(i + 1) == Some(&':') {
            out.push(Tok::Sep);
            i += 2;
        } else {
            out.push(match ch {
                '{' => Tok::Open,
                '}' => Tok::Close,
                ',' => Tok::Comma,
                '*' => Tok::Star,
                ';' => Tok::Semi,
                _ => Tok::Other,
            });
            i += 1;
        }
    }
    out
}

/// Parse one use tree at `toks[*i..]` below `prefix`, adding its paths to `out` (a glob as the
/// segment `*`).
fn use_tree(toks: &[Tok], i: &mut usize, prefix: &[String], out: &mut Vec<Vec<String>>) {
    let mut path = prefix.to_vec();
    loop {
        match toks.get(*i) {
            Some(Tok::Ident(s)) => {
                path.push(s.clone());
                *i += 1;
                if toks.get(*i) == Some(&Tok::Sep) {
                    *i += 1;
                    continue;
                }
                // `as name`
                if toks.get(*i) == Some(&Tok::Ident("as".into())) {
                    *i += 2;
                }
                out.push(path);
                return;
            }
            Some(Tok::Star) => {
                *i += 1;
                path.push("*".into());
                out.push(path);
                return;
            }
            Some(Tok::Open) => {
                *i += 1;
                while !matches!(toks.get(*i), Some(Tok::Close) | None) {
                    use_tree(toks, i, &path, out);
                    if toks.get(*i) == Some(&Tok::Comma) {
                        *i += 1;
                    }
                }
                *i += 1;
                return;
            }
            _ => {
                out.push(path);
                return;
            }
        }
    }
}

/// A path written in a file: its segments, whether it is a `use` path, and whether it is
/// inside a `mod tests` block.
struct Written {
    segments: Vec<String>,
    is_use: bool,
    in_tests: bool,
}

/// Every path of a file that may name a module of `transition`.
fn written_paths(src: &str) -> Vec<Written> {
    let toks = tokens(src);
    let mut out = Vec::new();
    let mut depth = 0_i32;
    let mut tests_depth: Option<i32> = None;
    let mut i = 0;
    while i < toks.len() {
        let in_tests = tests_depth.is_some();
        match &toks[i] {
            Tok::Open => {
                depth += 1;
                i += 1;
            }
            Tok::Close => {
                depth -= 1;
                if tests_depth.is_some_and(|d| depth < d) {
                    tests_depth = None;
                }
                i += 1;
            }
            Tok::Ident(k)
                if k == "mod"
                    && toks.get(i + 1) == Some(&Tok::Ident("tests".into()))
                    && toks.get(i + 2) == Some(&Tok::Open) =>
            {
                tests_depth.get_or_insert(depth + 1);
                i += 2;
            }
            Tok::Ident(k) if k == "use" => {
                i += 1;
                let mut paths = Vec::new();
                use_tree(&toks, &mut i, &[], &mut paths);
                for segments in paths {
                    out.push(Written {
                        segments,
                        is_use: true,
                        in_tests,
                    });
                }
            }
            Tok::Ident(first) if toks.get(i + 1) == Some(&Tok::Sep) => {
                // a path in code: its identifier segments (up to a turbofish or a brace)
                let preceded = i > 0 && toks[i - 1] == Tok::Sep;
                let mut segments = vec![first.clone()];
                let mut j = i + 1;
                while toks.get(j) == Some(&Tok::Sep) {
                    match toks.get(j + 1) {
                        Some(Tok::Ident(s)) => {
                            segments.push(s.clone());
                            j += 2;
                        }
                        _ => break,
                    }
                }
                if !preceded {
                    out.push(Written {
                        segments,
                        is_use: false,
                        in_tests,
                    });
                }
                i = j;
            }
            _ => i += 1,
        }
    }
    out
}

/// The module of `transition` a path written in module `here` refers to, if any (the longest
/// prefix that is a module), and whether it is a glob.
fn resolve(
    here: &ModPath,
    w: &Written,
    mods: &BTreeMap<ModPath, PathBuf>,
) -> Option<(ModPath, bool)> {
    let segs = &w.segments;
    let glob = segs.last().is_some_and(|s| s == "*");
    let mut base: ModPath = here.clone();
    if w.in_tests {
        base.push("tests".into());
    }
    let rest: Vec<String> = match segs.first().map(String::as_str) {
        Some("crate") => {
            if segs.get(1).map(String::as_str) != Some("transition") {
                return None;
            }
            base.clear();
            segs[2..].to_vec()
        }
        Some("super") => {
            let mut k = 0;
            while segs.get(k).map(String::as_str) == Some("super") {
                // `None` above `transition`
                base.pop()?;
                k += 1;
            }
            segs[k..].to_vec()
        }
        Some("self") => segs[1..].to_vec(),
        Some(child) => {
            let mut m = base.clone();
            m.push(child.to_string());
            if !mods.contains_key(&m) {
                return None;
            }
            segs.clone()
        }
        None => return None,
    };
    let mut target = base;
    let mut best = mods.contains_key(&target).then(|| target.clone());
    for s in rest.iter().filter(|s| *s != "*") {
        target.push(s.clone());
        if mods.contains_key(&target) {
            best = Some(target.clone());
        }
    }
    // a path inside this file's own test module is this file
    let own = if w.in_tests {
        let mut t = here.clone();
        t.push("tests".into());
        best.as_ref().is_some_and(|b| b.starts_with(&t))
    } else {
        false
    };
    match best {
        Some(_) if own => Some((here.clone(), glob)),
        Some(b) => Some((b, glob)),
        None => None,
    }
}

/// The phase group of a module: what it may import is fixed by [`may_import`].
fn group(m: &ModPath) -> &'static str {
    match m.first().map(String::as_str) {
        None => "root",
        Some("grid") => "grid",
        Some("refine") => "refine",
        Some("polish") => "polish",
        Some("finish") => "finish",
        Some("legacy") => "legacy",
        Some("spline" | "geodesic" | "paper") if m.len() == 1 => "driver",
        Some(_) => "shared",
    }
}

/// Whether a module of group `from` may import from one of group `to`: its own phase, the
/// earlier phases and the shared leaves. The legacy strategies stand beside the grid (a
/// landscape of their own) and are run by the drivers only.
fn may_import(from: &str, to: &str) -> bool {
    let allowed: &[&str] = match from {
        "shared" => &["shared"],
        "grid" => &["shared", "grid"],
        "legacy" => &["shared", "legacy"],
        "refine" => &["shared", "grid", "refine"],
        "polish" => &["shared", "grid", "refine", "polish"],
        "finish" => &["shared", "grid", "refine", "polish", "finish"],
        "driver" => &["shared", "grid", "refine", "polish", "finish", "legacy"],
        "root" => &[
            "shared", "driver", "grid", "refine", "polish", "finish", "legacy",
        ],
        _ => &[],
    };
    allowed.contains(&to)
}

fn show(m: &ModPath) -> String {
    if m.is_empty() {
        "transition".into()
    } else {
        format!("transition::{}", m.join("::"))
    }
}

/// The violations of rules 1, 2 and 4, and the import graph between modules.
fn check(mods: &BTreeMap<ModPath, PathBuf>) -> (Vec<String>, BTreeMap<ModPath, Vec<ModPath>>) {
    let mut problems = Vec::new();
    let mut edges: BTreeMap<ModPath, Vec<ModPath>> = BTreeMap::new();
    for (here, file) in mods {
        let src =
            std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let node = edges.entry(here.clone()).or_default();
        for w in written_paths(&src) {
            if w.is_use && w.segments.last().is_some_and(|s| s == "*") {
                problems.push(format!(
                    "{}: glob import `use {}` (name the items)",
                    show(here),
                    w.segments.join("::")
                ));
            }
            let Some((target, _)) = resolve(here, &w, mods) else {
                continue;
            };
            if &target == here {
                continue;
            }
            if target.is_empty() {
                problems.push(format!(
                    "{}: `{}` goes through the root `transition/mod.rs`; import it from the file \
                     that defines it",
                    show(here),
                    w.segments.join("::")
                ));
                continue;
            }
            let (from, to) = (group(here), group(&target));
            if !may_import(from, to) {
                problems.push(format!(
                    "{} ({from}) imports {} ({to}): against the phases",
                    show(here),
                    show(&target)
                ));
            }
            if !node.contains(&target) {
                node.push(target);
            }
        }
    }
    (problems, edges)
}

/// A cycle of the graph, if there is one (as the modules along it, the first repeated last).
fn cycle(edges: &BTreeMap<ModPath, Vec<ModPath>>) -> Option<Vec<ModPath>> {
    fn visit(
        m: &ModPath,
        edges: &BTreeMap<ModPath, Vec<ModPath>>,
        state: &mut BTreeMap<ModPath, u8>,
        stack: &mut Vec<ModPath>,
    ) -> Option<Vec<ModPath>> {
        state.insert(m.clone(), 1);
        stack.push(m.clone());
        for t in edges.get(m).into_iter().flatten() {
            match state.get(t).copied().unwrap_or(0) {
                1 => {
                    let start = stack.iter().position(|s| s == t).unwrap_or(0);
                    let mut c = stack[start..].to_vec();
                    c.push(t.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(t, edges, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(m.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for m in edges.keys() {
        if state.get(m).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(m, edges, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn transition_imports_are_explicit_acyclic_and_follow_the_phases() {
    let mut mods = BTreeMap::new();
    modules(&transition_dir(), &[], &mut mods);
    for phase in ["grid", "refine", "polish", "finish", "legacy"] {
        assert!(
            mods.contains_key(&vec![phase.to_string()]),
            "transition/{phase}/ is missing"
        );
    }
    let (mut problems, edges) = check(&mods);
    if let Some(c) = cycle(&edges) {
        problems.push(format!(
            "import cycle: {}",
            c.iter().map(show).collect::<Vec<_>>().join(" → ")
        ));
    }
    assert!(
        problems.is_empty(),
        "transition/ layout:\n  {}",
        problems.join("\n  ")
    );
}

#[test]
fn the_checks_see_globs_roots_and_cycles() {
    let mut mods: BTreeMap<ModPath, PathBuf> = BTreeMap::new();
    for m in [&[][..], &["a"][..], &["grid"][..], &["grid", "x"][..]] {
        mods.insert(m.iter().map(|s| s.to_string()).collect(), PathBuf::new());
    }
    let here: ModPath = vec!["grid".into(), "x".into()];
    let paths = written_paths(
        "use super::*;\nuse crate::transition::{a::{B, c as d}, Root};\n\
         fn f() { let s = \"super::a::{\"; super::super::a::g(); }\n\
         #[cfg(test)]\nmod tests { use super::{h, i}; }\n",
    );
    let got: Vec<_> = paths
        .iter()
        .map(|w| (w.segments.join("::"), resolve(&here, w, &mods)))
        .collect();
    let m = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<ModPath>();
    assert_eq!(
        got,
        vec![
            ("super::*".to_string(), Some((m(&["grid"]), true))),
            ("crate::transition::a::B".into(), Some((m(&["a"]), false))),
            ("crate::transition::a::c".into(), Some((m(&["a"]), false))),
            ("crate::transition::Root".into(), Some((m(&[]), false))),
            ("super::super::a::g".into(), Some((m(&["a"]), false))),
            ("super::h".into(), Some((here.clone(), false))),
            ("super::i".into(), Some((here.clone(), false))),
        ]
    );
    let mut edges: BTreeMap<ModPath, Vec<ModPath>> = BTreeMap::new();
    edges.insert(m(&["a"]), vec![m(&["grid", "x"])]);
    edges.insert(m(&["grid", "x"]), vec![m(&["a"])]);
    assert!(cycle(&edges).is_some());
    edges.insert(m(&["a"]), vec![]);
    assert!(cycle(&edges).is_none());
    assert!(!may_import("grid", "refine") && may_import("refine", "grid"));
    assert!(!may_import("shared", "finish") && !may_import("legacy", "polish"));
}
