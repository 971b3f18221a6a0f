//! Typed errors carry data: division by exact zero, rational overflow, unknown symbols, non-finite
//! values, differentiation by a non-symbol.

use gaitspline_codegen::cas::{CasError, Ctx, Rational, SymMatrix, Tape};

#[test]
fn division_by_exact_zero() {
    let mut c = Ctx::new();
    let x = c.symbol("x");
    let y = c.symbol("y");
    let e = c.sub(y, y); // canonically exactly zero
    let err = c.div(x, e).unwrap_err();
    assert_eq!(
        err,
        CasError::DivisionByZero {
            numerator: "x".into()
        }
    );
    let z = c.zero();
    assert!(matches!(c.pow(z, -2), Err(CasError::DivisionByZero { .. })));
    assert!(
        matches!(c.rational(3, 0), Err(CasError::DivisionByZero { numerator }) if numerator == "3")
    );
    // A substitution that zeroes a denominator: strict form reports it.
    let inv = c.div(x, y).unwrap();
    let r = c.try_substitute(inv, &[(y, z)]);
    assert!(matches!(r, Err(CasError::DivisionByZero { .. })), "{r:?}");
    // The lenient form keeps a non-finite node that evaluation reports.
    let s = c.substitute(inv, &[(y, z)]);
    assert!(matches!(
        c.eval(s, &[(x, 1.0)]),
        Err(CasError::NonFinite { .. })
    ));
    // Inverting a singular matrix.
    let m = SymMatrix::from_fn(2, 2, |_, _| x);
    assert!(matches!(
        m.inverse(&mut c),
        Err(CasError::DivisionByZero { .. })
    ));
}

#[test]
fn rational_overflow_is_detected_not_wrapped() {
    let big = Rational::int(i128::MAX);
    assert_eq!(
        big.checked_add(Rational::ONE),
        Err(CasError::RationalOverflow { op: "add" })
    );
    assert_eq!(
        big.checked_mul(Rational::int(2)),
        Err(CasError::RationalOverflow { op: "mul" })
    );
    assert_eq!(
        Rational::int(10).checked_pow(40),
        Err(CasError::RationalOverflow { op: "pow" })
    );
    assert!(matches!(
        Rational::new(i128::MIN, -1),
        Err(CasError::RationalOverflow { .. })
    ));
    // In constant folding the overflow falls back to an inexact float (documented) with the
    // correct value rather than wrapping.
    let mut c = Ctx::new();
    let a = c.rational(i128::MAX, 1).unwrap();
    let s = c.add(a, a);
    let v = c.constant_value(s).unwrap();
    assert!((v - 2.0 * i128::MAX as f64).abs() / v < 1e-15);
}

#[test]
fn unknown_symbol_at_evaluation_and_lowering() {
    let mut c = Ctx::new();
    let x = c.symbol("x");
    let th = c.symbol("theta_2");
    let e = c.mul(x, th);
    assert_eq!(
        c.eval(e, &[(x, 1.0)]),
        Err(CasError::UnknownSymbol {
            name: "theta_2".into()
        })
    );
    assert_eq!(
        Tape::lower(&c, &[x], &[e]).unwrap_err(),
        CasError::UnknownSymbol {
            name: "theta_2".into()
        }
    );
}

#[test]
fn other_typed_errors() {
    let mut c = Ctx::new();
    let x = c.symbol("x");
    let two_x = c.add(x, x);
    assert_eq!(
        c.diff(x, two_x),
        Err(CasError::NotASymbol { expr: "2*x".into() })
    );
    assert!(matches!(
        c.decimal(f64::NAN),
        Err(CasError::NonFinite { .. })
    ));
    assert!(matches!(
        c.decimal(f64::INFINITY),
        Err(CasError::NonFinite { .. })
    ));
    let m1 = c.int(-1);
    let r = c.sqrt(m1);
    assert!(matches!(c.eval(r, &[]), Err(CasError::NonFinite { .. })));
    assert!(matches!(
        Tape::lower(&c, &[], &[r]),
        Err(CasError::NonFinite { .. })
    ));
    // The messages name the problem.
    let msg = CasError::UnknownSymbol { name: "q".into() }.to_string();
    assert!(msg.contains('q'));
}
