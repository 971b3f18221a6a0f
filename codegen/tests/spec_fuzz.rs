//! No input makes spec loading panic: random text and mangled versions of the bundled specs
//! are either accepted or rejected with a typed error that names the origin.

use gaitspline_codegen::spec::Spec;
use proptest::prelude::*;

const VALID: &str = include_str!("../../specs/three_link_perfect.toml");
const VALID_FIVE: &str = include_str!("../../specs/five_link_viscous.toml");

/// Fragments that make mutations likely to stay (almost) valid TOML.
const FRAGMENTS: &[&str] = &[
    "=",
    "[",
    "]",
    "\"",
    "'",
    ",",
    ".",
    "\n",
    "[body]",
    "[fluid]",
    "[actuation]",
    "links = ",
    "-",
    "0",
    "1",
    "2.5",
    "1e308",
    "-inf",
    "nan",
    "\"com-mean\"",
    "true",
    "[[1, 0], [0, 1]]",
    "{ a = 1 }",
    "#",
    "é",
    "\u{0}",
    "base_frame = ",
    "cometric = ",
    "joint_limits = ",
];

#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, usize),
    SwapLines(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1..8usize).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), 0..FRAGMENTS.len()).prop_map(|(a, f)| Edit::Insert(a, f)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapLines(a, b)),
    ]
}

fn apply(src: &str, edits: &[Edit]) -> String {
    let mut s: Vec<char> = src.chars().collect();
    for e in edits {
        match *e {
            Edit::Delete(a, n) if !s.is_empty() => {
                let a = a % s.len();
                let b = (a + n).min(s.len());
                s.drain(a..b);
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
            Edit::Delete(..) => {}
        }
    }
    s.into_iter().collect()
}

fn check(src: &str) {
    match Spec::from_toml_str(src, "fuzz.toml") {
        Ok(spec) => {
            assert!(spec.body.links >= 2);
            assert_eq!(spec.actuation.cometric.len(), spec.shape_dim());
        }
        Err(e) => {
            assert_eq!(e.origin(), "fuzz.toml");
            assert!(e.to_string().starts_with("fuzz.toml"), "{e}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_text_never_panics(src in "\\PC{0,200}") {
        check(&src);
    }

    #[test]
    fn mangled_specs_never_panic(edits in prop::collection::vec(edit(), 1..6), five in any::<bool>()) {
        let base = if five { VALID_FIVE } else { VALID };
        check(&apply(base, &edits));
    }
}
