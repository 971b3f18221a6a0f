//! Data-driven table of canonical printed forms (insta snapshot), plus explicit expectations for
//! the rules the kernel promises, plus a value check of every row against direct `f64`
//! evaluation of the input text (canonicalization must preserve the value).

mod cas_support;

use cas_support::{eval_f64, parse, rpn, sample};
use gaitspline_codegen::cas::Ctx;

/// Rules with a fixed expected form (these assertions can fail independently of the snapshot).
const EXPECT: &[(&str, &str)] = &[
    ("x + x", "2*x"),
    ("sin(a)^2 + cos(a)^2", "1"),
    ("x*x", "x^2"),
    ("(x*y)/x", "y"),
    ("x - x", "0"),
    ("2*(3*x)", "6*x"),
    ("x + 0", "x"),
    ("x*1", "x"),
    ("x*0", "0"),
    ("1/2 + 1/3", "5/6"),
    ("0.1 + 0.2", "3/10"),
    ("y + x", "x + y"),
    ("x*y - y*x", "0"),
    ("3*sin(a)^2*b + 3*cos(a)^2*b", "3*b"),
    ("sqrt(x)*sqrt(x)", "x"),
    ("sqrt(4)", "2"),
    ("sin(0)", "0"),
    ("cos(0)", "1"),
    ("sin(pi)", "0"),
    ("cos(pi)", "-1"),
    ("sin(-x)", "-sin(x)"),
    ("cos(-x)", "cos(x)"),
    ("x^2/x^2", "1"),
    ("(x^2)^3", "x^6"),
    ("2*(x + y) - 2*x", "2*y"),
    ("x/2", "x/2"),
];

/// More rows, recorded in the snapshot only (reviewed by eye when they change).
const MORE: &[&str] = &[
    "x*y*x",
    "x - 2*y + 3",
    "-x - y",
    "x/(y*z)",
    "3*x/(2*y)",
    "(x + y)^2",
    "(x + y)*(x + y)",
    "(x + y)*z",
    "1/x + 1/x",
    "x^-1*x^2",
    "sin(x)^2 + cos(x)^2 + x",
    "sin(x)^2 + 2*cos(x)^2",
    "a*sin(t)^2 + a*cos(t)^2 + b",
    "sqrt(x)^3",
    "sqrt(2)*sqrt(2)",
    "sqrt(1/4)",
    "cos(pi/2)",
    "sin(pi/2)",
    "sin(3*pi/2)",
    "2*pi",
    "pi + pi",
    "sin(x - y) + sin(y - x)",
    "cos(x - y) - cos(y - x)",
    "0.5*x",
    "1.5e300*x",
    "x*y + y*x + x*z",
    "-(x - y)",
    "((x + 1) - 1)",
    "(2*x + 2*y)/2",
    "x^3*y^-2*x^-3",
];

#[test]
fn canonical_forms_expected() {
    let mut c = Ctx::new();
    for &(input, want) in EXPECT {
        let e = parse(&mut c, input).unwrap();
        assert_eq!(c.display(e), want, "canonical form of `{input}`");
    }
}

#[test]
fn canonical_forms_snapshot_and_values() {
    let mut table = String::new();
    let inputs: Vec<&str> = EXPECT
        .iter()
        .map(|r| r.0)
        .chain(MORE.iter().copied())
        .collect();
    for input in inputs {
        let mut c = Ctx::new();
        let code = rpn(input);
        let e = cas_support::build(&mut c, &code).unwrap();
        let shown = c.display(e);
        table.push_str(&format!("{input:<32} => {shown}\n"));
        // Value preserved, at three deterministic points.
        for seed in 0..3 {
            let want = eval_f64(&code, |n| sample(n, seed));
            let binds: Vec<_> = ["x", "y", "z", "a", "b", "t"]
                .iter()
                .map(|n| {
                    let s = c.symbol(n);
                    (s, sample(n, seed))
                })
                .collect();
            let got = c.eval(e, &binds).unwrap();
            let tol = 1e-12 * (1.0 + want.abs());
            assert!(
                (got - want).abs() <= tol,
                "`{input}` -> `{shown}`: {got} vs {want}"
            );
        }
        // Re-parsing the printed form gives the same node (printing is faithful and canonical).
        if !shown.contains('…') {
            let again = parse(&mut c, &shown).unwrap();
            assert_eq!(again, e, "reparse of `{shown}` (from `{input}`)");
        }
    }
    insta::assert_snapshot!("canonical_forms", table);
}

/// The printed form does not depend on creation order: build in opposite orders in two contexts.
#[test]
fn display_independent_of_creation_order() {
    let inputs = ["z*y + x*sin(y) + y^2*x", "cos(b)*a - sin(a)*b + a*b/c"];
    for input in inputs {
        let mut c1 = Ctx::new();
        let e1 = parse(&mut c1, input).unwrap();
        let mut c2 = Ctx::new();
        // Pre-create symbols and subterms in a different order.
        for n in ["z", "y", "x", "c", "b", "a"] {
            c2.symbol(n);
        }
        let _ = parse(&mut c2, "sin(a)*b + y^2*x");
        let e2 = parse(&mut c2, input).unwrap();
        assert_eq!(c1.display(e1), c2.display(e2));
    }
}
