//! No text makes gaits-file loading panic: random text, mangled versions of valid gaits files
//! and files assembled from random (often invalid) values are either accepted as gaits that
//! obey every rule of the format, or rejected with a typed error naming the origin, and a line
//! inside the text when it gives one.

use gaitspline_solver::gait::{GaitError, GaitLibrary};
use proptest::prelude::*;

const BUNDLED: &str = include_str!("../../../specs/gaits/three_link.toml");

/// A valid file with several harmonics, three joints and an inline gait table.
const RICH: &str = r#"# three joints
[[gait]]
name = "a"
period = 2
offset = [0.0, 1.0, -2.5]
cos = [[1, 2, 3], [0.5, 0.5, 0.5], [0.0, 0.0, 1e-3]]
sin = [[0.1, -0.2, 0.3]]

[[gait]]
name = "b"
period = 0.5
offset = [0.0, 0.0, 0.0]
"#;

/// Fragments that keep mutations close to (in)valid gaits files.
const FRAGMENTS: &[&str] = &[
    "=",
    "[",
    "]",
    "[[",
    "]]",
    "\"",
    "'",
    ",",
    ".",
    "\n",
    "[[gait]]",
    "[gait]",
    "[gait.x]",
    "name = ",
    "period = ",
    "offset = ",
    "cos = ",
    "sin = ",
    "phase = 1",
    "-",
    "0",
    "1",
    "2.5",
    "1e308",
    "1e-320",
    "-inf",
    "nan",
    "true",
    "[]",
    "[[]]",
    "[[1, 2], [3]]",
    "{ a = 1 }",
    "\"forward\"",
    "#",
    "é",
    "\u{0}",
    "\r",
];

#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, usize),
    SwapLines(usize, usize),
    DuplicateLine(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1..8usize).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), 0..FRAGMENTS.len()).prop_map(|(a, f)| Edit::Insert(a, f)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapLines(a, b)),
        any::<usize>().prop_map(Edit::DuplicateLine),
    ]
}

fn apply(src: &str, edits: &[Edit]) -> String {
    let mut s: Vec<char> = src.chars().collect();
    for e in edits {
        match *e {
            Edit::Delete(a, n) => {
                if !s.is_empty() {
                    let a = a % s.len();
                    let b = (a + n).min(s.len());
                    s.drain(a..b);
                }
            }
            Edit::Insert(a, f) => {
                let a = a % (s.len() + 1);
                for (k, c) in FRAGMENTS[f].chars().enumerate() {
                    s.insert(a + k, c);
                }
            }
            Edit::SwapLines(a, b) => {
                let text: String = s.iter().collect();
                let mut lines: Vec<&str> = text.lines().collect();
                if !lines.is_empty() {
                    let (a, b) = (a % lines.len(), b % lines.len());
                    lines.swap(a, b);
                }
                s = lines.join("\n").chars().collect();
            }
            Edit::DuplicateLine(a) => {
                let text: String = s.iter().collect();
                let mut lines: Vec<&str> = text.lines().collect();
                if !lines.is_empty() {
                    let a = a % lines.len();
                    lines.insert(a, lines[a]);
                }
                s = lines.join("\n").chars().collect();
            }
        }
    }
    s.into_iter().collect()
}

/// Numbers as TOML spells them, valid or not for the format.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (-3.0f64..3.0).prop_map(|x| format!("{x:?}")),
        1 => (-5i64..5).prop_map(|i| i.to_string()),
        1 => prop::sample::select(vec!["nan", "inf", "-inf", "0.0", "-0.0", "1e-320", "1e308"])
            .prop_map(str::to_owned),
        1 => prop::sample::select(vec!["\"1\"", "true", "[1.0]", "{ x = 1 }"]).prop_map(str::to_owned),
    ]
}

fn row(max: usize) -> impl Strategy<Value = String> {
    prop::collection::vec(number(), 0..=max).prop_map(|v| format!("[{}]", v.join(", ")))
}

fn rows() -> impl Strategy<Value = String> {
    prop::collection::vec(row(4), 0..4).prop_map(|v| format!("[{}]", v.join(", ")))
}

/// One `[[gait]]` table whose keys may be missing, misspelt, badly typed or inconsistent.
fn gait_table() -> impl Strategy<Value = String> {
    (
        prop::option::weighted(0.9, prop::sample::select(vec!["a", "b", "c", "", " "])),
        prop::option::weighted(0.9, number()),
        prop::option::weighted(0.9, row(4)),
        prop::option::of(rows()),
        prop::option::of(rows()),
        prop::option::weighted(0.1, Just("phase = 0.5")),
    )
        .prop_map(|(name, period, offset, cos, sin, extra)| {
            let mut t = String::from("[[gait]]\n");
            if let Some(n) = name {
                t += &format!("name = {n:?}\n");
            }
            for (k, v) in [
                ("period", period),
                ("offset", offset),
                ("cos", cos),
                ("sin", sin),
            ] {
                if let Some(v) = v {
                    t += &format!("{k} = {v}\n");
                }
            }
            if let Some(e) = extra {
                t += e;
                t += "\n";
            }
            t
        })
}

/// Every rule of the format holds for what was accepted; rejections are typed and located.
fn check(src: &str) {
    match GaitLibrary::from_toml_str(src, "fuzz.toml") {
        Ok(lib) => {
            assert!(!lib.gaits.is_empty());
            for (i, g) in lib.gaits.iter().enumerate() {
                assert!(!g.name.trim().is_empty());
                assert!(lib.gaits[..i].iter().all(|h| h.name != g.name));
                assert!(
                    g.period.is_finite()
                        && g.period > 0.0
                        && (std::f64::consts::TAU / g.period).is_finite()
                );
                assert!(g.dim() >= 1);
                for r in g.cos.iter().chain(&g.sin) {
                    assert_eq!(r.len(), g.dim());
                }
                let all = g.offset.iter().chain(g.cos.iter().chain(&g.sin).flatten());
                assert!(all.into_iter().all(|x| x.is_finite()));
            }
        }
        Err(e) => {
            assert_eq!(e.origin(), Some("fuzz.toml"), "{e:?}");
            assert!(e.to_string().starts_with("fuzz.toml"), "{e}");
            assert!(!matches!(
                e,
                GaitError::Io { .. } | GaitError::UnknownGait { .. } | GaitError::Dimension { .. }
            ));
            if let Some(line) = e.line() {
                assert!(line >= 1 && line <= src.split('\n').count(), "{e}");
            }
            if let Some(key) = e.key() {
                assert!(e.to_string().contains(&format!("`{key}`")), "{e}");
            }
        }
    }
}

#[test]
fn the_valid_bases_are_accepted() {
    for src in [BUNDLED, RICH] {
        check(src);
        assert!(GaitLibrary::from_toml_str(src, "fuzz.toml").is_ok());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn random_text_never_panics(src in "\\PC{0,200}") {
        check(&src);
    }

    #[test]
    fn mangled_gaits_files_never_panic(
        edits in prop::collection::vec(edit(), 1..6),
        rich in any::<bool>(),
    ) {
        let base = if rich { RICH } else { BUNDLED };
        check(&apply(base, &edits));
    }

    #[test]
    fn assembled_gaits_files_never_panic(
        tables in prop::collection::vec(gait_table(), 0..4),
        top in prop::option::weighted(0.1, Just("gaits = 1\n")),
    ) {
        let src = format!("{}{}", top.unwrap_or(""), tables.join("\n"));
        check(&src);
    }
}
