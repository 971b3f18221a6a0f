//! Helpers shared by integration tests (not a test target of its own).

// Each test crate that declares `mod support;` uses its own part of it.
#![allow(dead_code)]

pub mod schema;

use gaitspline_solver::shoot::newton::max_abs;

/// The largest `|a[k] − b[k]|`, NaN when any difference is NaN (a NaN must fail a tolerance,
/// not be skipped by `f64::max`).
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    max_abs(a.iter().zip(b).map(|(x, y)| x - y))
}

#[test]
fn max_abs_diff_propagates_nan() {
    assert_eq!(max_abs_diff(&[1.0, -2.0], &[0.5, 1.0]), 3.0);
    assert!(max_abs_diff(&[1.0, f64::NAN, 0.0], &[1.0, 0.0, 0.0]).is_nan());
    assert!(max_abs_diff(&[0.0], &[f64::NAN]).is_nan());
}
