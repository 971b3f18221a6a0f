//! Fourier gaits: exact derivatives, bundled gaits, the reference gaits, gaits-file errors.

#![allow(clippy::needless_range_loop)] // tensor index arithmetic reads best with indices

use gaitspline_solver::gait::{DynGait, Gait, GaitError, GaitLibrary};
use gaitspline_solver::{Dual, Scalar};
use std::f64::consts::TAU;
use std::path::Path;

fn test_gait() -> Gait<4> {
    Gait {
        name: "test".into(),
        period: 1.7,
        offset: [0.1, -0.2, 0.3, 0.0],
        cos: vec![
            [0.5, 0.1, -0.3, 0.2],
            [0.0, 0.2, 0.1, -0.1],
            [0.05, 0.0, 0.0, 0.02],
        ],
        sin: vec![[0.4, -0.6, 0.1, 0.0], [0.1, 0.0, -0.2, 0.3]],
    }
}

#[test]
fn derivatives_match_finite_differences() {
    let g = test_gait();
    let h = 1e-5;
    for &t in &[0.0, 0.31, 1.2, -2.5] {
        for d in 1..=5 {
            let exact = g.eval(t, d);
            let (p, m) = (g.eval(t + h, d - 1), g.eval(t - h, d - 1));
            for j in 0..4 {
                let fd = (p[j] - m[j]) / (2.0 * h);
                let scale = 1.0 + exact[j].abs();
                assert!(
                    (exact[j] - fd).abs() < 1e-7 * scale * (d as f64).powi(2),
                    "t={t} d={d} j={j}: {} vs {fd}",
                    exact[j]
                );
            }
        }
    }
}

#[test]
fn dual_time_gives_the_velocity() {
    let g = test_gait();
    let t = 0.77;
    let x = g.eval(Dual::<1>::variable(t, 0), 0);
    let v = g.eval(t, 1);
    for j in 0..4 {
        assert_eq!(x[j].re(), g.eval(t, 0)[j]);
        assert!((x[j].du[0] - v[j]).abs() < 1e-13);
    }
    let a = g.eval(Dual::<1>::variable(t, 0), 2);
    let jerk = g.eval(t, 3);
    assert!((0..4).all(|j| (a[j].du[0] - jerk[j]).abs() < 1e-12));
}

#[test]
fn periodic_and_offset_only_in_position() {
    let g = test_gait();
    for d in 0..4 {
        let (a, b) = (g.eval(0.4, d), g.eval(0.4 + g.period, d));
        assert!((0..4).all(|j| (a[j] - b[j]).abs() < 1e-12));
    }
    let constant = Gait::<2> {
        name: "c".into(),
        period: 1.0,
        offset: [0.5, -1.0],
        cos: vec![],
        sin: vec![],
    };
    assert_eq!(constant.eval(0.3, 0), [0.5, -1.0]);
    assert_eq!(constant.eval(0.3, 1), [0.0, 0.0]);
}

#[test]
fn bundled_three_link_gaits() {
    let lib = GaitLibrary::bundled_three_link();
    assert_eq!(lib.names(), ["forward", "turning"]);
    let fw: Gait<2> = lib.get("forward").unwrap();
    let tu: Gait<2> = lib.get("turning").unwrap();
    assert_eq!((fw.period, tu.period), (1.0, 1.0));
    let close =
        |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12;
    assert!(close(fw.eval(0.0, 0), [1.04680, 1.04680]));
    assert!(close(fw.eval(0.25, 0), [0.89477, -0.89477]));
    assert!(close(fw.eval(0.0, 1), [TAU * 0.89477, -TAU * 0.89477]));
    assert!(close(tu.eval(0.0, 0), [1.44 + 0.53033, 1.44 + 0.53033]));
    assert!(close(tu.eval(0.5, 0), [1.44 - 0.53033, 1.44 - 0.53033]));
    assert!(close(tu.eval(0.25, 0), [1.44 + 0.62933, 1.44 - 0.62933]));
    // The file on disk is the bundled one.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/gaits/three_link.toml");
    assert_eq!(GaitLibrary::load(&path).unwrap(), lib);
    // Forward runs clockwise in (α₁, α₂): the signed area ∮ α₁ dα₂ = −2π a b is negative.
    let n = 1000;
    let area: f64 = (0..n)
        .map(|i| {
            let t = i as f64 / n as f64;
            fw.eval(t, 0)[0] * fw.eval(t, 1)[1] / n as f64
        })
        .sum();
    assert!((area + TAU * 1.04680 * 0.89477).abs() < 1e-9, "area {area}");
}

#[test]
fn reference_test_gaits_from_struct_fields() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/reference/test_metric_transitions.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let row =
        |v: &serde_json::Value| -> [f64; 2] { [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()] };
    let gait = |key: &str| {
        let j = &json[key];
        Gait::<2> {
            name: key.into(),
            period: TAU / j["omega"].as_f64().unwrap(),
            offset: row(&j["offset"]),
            cos: j["cos"].as_array().unwrap().iter().map(row).collect(),
            sin: j["sin"].as_array().unwrap().iter().map(row).collect(),
        }
    };
    let fw = gait("forward_gait");
    assert_eq!(fw.cos.len(), 3);
    assert!((fw.omega() - 1.0).abs() < 1e-15);
    // At t = 0 only the cosines count; at t = π/2: sin(π/2) = 1, sin(3π/2) = −1.
    let c = &fw.cos;
    let s = &fw.sin;
    let x0 = fw.eval(0.0, 0);
    let x1 = fw.eval(std::f64::consts::FRAC_PI_2, 0);
    for j in 0..2 {
        assert!((x0[j] - (fw.offset[j] + c[0][j] + c[1][j] + c[2][j])).abs() < 1e-15);
        assert!((x1[j] - (fw.offset[j] + s[0][j] - c[1][j] - s[2][j])).abs() < 1e-15);
    }
    // A round trip through the run-time representation.
    assert_eq!(fw.to_dyn().to_gait::<2>().unwrap(), fw);
    let tu = gait("turning_gait");
    assert_eq!(tu.offset, [0.85, 0.85]);
}

fn parse(src: &str) -> Result<GaitLibrary, GaitError> {
    GaitLibrary::from_toml_str(src, "my_gaits.toml")
}

const GOOD: &str = r#"
[[gait]]
name = "a"
period = 2
offset = [0.0, 1.0, 2.0]
cos = [[1, 2, 3], [0.5, 0.5, 0.5]]

[[gait]]
name = "b"
period = 0.5
offset = [0.0, 0.0, 0.0]
sin = [[1, 0, 0]]
"#;

#[test]
fn parses_integers_optional_series_and_dimensions() {
    let lib = parse(GOOD).unwrap();
    assert_eq!(lib.gaits.len(), 2);
    assert_eq!(
        lib.gaits[0],
        DynGait {
            name: "a".into(),
            period: 2.0,
            offset: vec![0.0, 1.0, 2.0],
            cos: vec![vec![1.0, 2.0, 3.0], vec![0.5, 0.5, 0.5]],
            sin: vec![]
        }
    );
    assert_eq!(lib.gaits[1].dim(), 3);
    assert!(lib.get::<3>("b").is_ok());
    assert_eq!(
        lib.get::<2>("a"),
        Err(GaitError::Dimension {
            gait: "a".into(),
            expected: 2,
            found: 3
        })
    );
    assert_eq!(
        lib.get::<3>("c"),
        Err(GaitError::UnknownGait {
            name: "c".into(),
            available: vec!["a".into(), "b".into()]
        })
    );
}

fn origin() -> String {
    "my_gaits.toml".to_owned()
}

/// Exact errors (variant, key, line and data) for faults put into `GOOD`, whose second gait's
/// `[[gait]]` header is on line 8.
#[test]
fn gaits_file_errors_carry_file_line_key_and_data() {
    let cases: Vec<(String, GaitError)> = vec![
        (
            format!("bar = 3\n{GOOD}"),
            GaitError::UnknownKey {
                origin: origin(),
                line: Some(1),
                key: "bar".into(),
                expected: "`gait`".into(),
            },
        ),
        (
            GOOD.replace("period = 2", "period = 2\nphase = 0.1"),
            GaitError::UnknownKey {
                origin: origin(),
                line: Some(5),
                key: "gait[0].phase".into(),
                expected: "one of `name`, `period`, `offset`, `cos`, `sin`".into(),
            },
        ),
        (
            GOOD.replace("[0.5, 0.5, 0.5]", "[0.5, 0.5]"),
            GaitError::WrongLength {
                origin: origin(),
                line: Some(6),
                key: "gait[0].cos[1]".into(),
                expected: 3,
                found: 2,
            },
        ),
        (
            GOOD.replace("period = 0.5", "period = -0.5"),
            GaitError::BadPeriod {
                origin: origin(),
                line: Some(10),
                key: "gait[1].period".into(),
                period: -0.5,
            },
        ),
        (
            GOOD.replace("period = 0.5", "period = 0"),
            GaitError::BadPeriod {
                origin: origin(),
                line: Some(10),
                key: "gait[1].period".into(),
                period: 0.0,
            },
        ),
        (
            GOOD.replace("period = 0.5\n", ""),
            GaitError::MissingKey {
                origin: origin(),
                line: Some(8),
                key: "gait[1].period".into(),
                expected: "a positive finite number: the gait's period".into(),
            },
        ),
        (
            GOOD.replace("name = \"b\"\n", ""),
            GaitError::MissingKey {
                origin: origin(),
                line: Some(8),
                key: "gait[1].name".into(),
                expected: "a string: the gait's name, not used by another gait".into(),
            },
        ),
        (
            GOOD.replace("period = 2", "period = \"2\""),
            GaitError::WrongType {
                origin: origin(),
                line: Some(4),
                key: "gait[0].period".into(),
                expected: "a positive finite number: the gait's period".into(),
                got: "string \"2\"".into(),
            },
        ),
        (
            GOOD.replace("[1, 2, 3]", "[1, true, 3]"),
            GaitError::WrongType {
                origin: origin(),
                line: Some(6),
                key: "gait[0].cos[0][1]".into(),
                expected: "a finite number".into(),
                got: "boolean `true`".into(),
            },
        ),
        (
            GOOD.replace("[1, 2, 3]", "[1, nan, 3]"),
            GaitError::NonFinite {
                origin: origin(),
                line: Some(6),
                key: "gait[0].cos[0][1]".into(),
                value: f64::NAN,
            },
        ),
        (
            GOOD.replace("name = \"b\"", "name = \"a\""),
            GaitError::DuplicateName {
                origin: origin(),
                line: Some(9),
                key: "gait[1].name".into(),
                name: "a".into(),
                first: "gait[0]".into(),
            },
        ),
    ];
    for (src, expected) in cases {
        let got = parse(&src).expect_err(&src);
        // NaN != NaN: compare the NaN case through its rendering and variant.
        if let GaitError::NonFinite { value, .. } = &expected {
            assert!(value.is_nan());
            assert!(matches!(&got, GaitError::NonFinite { value, .. } if value.is_nan()));
            assert_eq!(got.to_string(), expected.to_string());
        } else {
            assert_eq!(got, expected, "source:\n{src}");
        }
        let msg = got.to_string();
        let line = got.line().expect("a line");
        assert!(msg.starts_with(&format!("my_gaits.toml:{line}: ")), "{msg}");
        assert!(
            msg.contains(&format!("`{}`", got.key().expect("a key"))),
            "{msg}"
        );
    }
    match parse("[[gait]\nname = 1") {
        Err(GaitError::Syntax {
            origin,
            line,
            column,
            message,
        }) => {
            assert_eq!((origin.as_str(), line, column), ("my_gaits.toml", 1, 7));
            assert!(!message.is_empty());
        }
        other => panic!("expected a syntax error, got {other:?}"),
    }
    match GaitLibrary::load(Path::new("/nonexistent/gaits.toml")) {
        Err(GaitError::Io { origin, .. }) => assert_eq!(origin, "/nonexistent/gaits.toml"),
        other => panic!("expected an I/O error, got {other:?}"),
    }
}

/// Every bundled gaits file, three to twelve links, parses with `forward` and `turning` of
/// `links − 1` joints (and of no other dimension); thirteen links have none.
#[test]
fn bundled_gaits_cover_three_to_twelve_links() {
    fn check<const N: usize>() {
        let lib = GaitLibrary::bundled(N + 1).unwrap_or_else(|| panic!("{} links", N + 1));
        for name in ["forward", "turning"] {
            let g = lib.get::<N>(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!((g.period, g.offset.len()), (1.0, N), "{name}");
            assert!(lib.get::<1>(name).is_err(), "{name} read as one joint");
        }
    }
    check::<2>();
    check::<3>();
    check::<4>();
    check::<5>();
    check::<6>();
    check::<7>();
    check::<8>();
    check::<9>();
    check::<10>();
    check::<11>();
    assert!(GaitLibrary::bundled(13).is_none());
}
