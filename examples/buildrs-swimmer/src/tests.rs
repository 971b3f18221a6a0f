//! The type generated in `build.rs` against codegen's own evaluation of the same spec.

use super::*;
use gaitspline_codegen::frontend;
use gaitspline_codegen::geometry::{self as cg, Field};
use gaitspline_codegen::physics;
use gaitspline_codegen::spec::Spec;
use gaitspline_solver::Fluid;

fn spec() -> Spec {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/specs/four_link_tapered.toml");
    Spec::load(std::path::Path::new(path)).expect("the example spec is valid")
}

/// Deterministic shapes spread over the joint limits (xorshift64*; no dependency needed).
fn shapes(count: usize) -> Vec<[f64; N]> {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        let bits = state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        bits as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| [(); N].map(|()| -2.0 + 4.0 * next()))
        .collect()
}

/// Cholesky pivots of a symmetric matrix (all positive iff positive definite).
fn cholesky_pivots(g: &[[f64; N]; N]) -> [f64; N] {
    let mut l = [[0.0; N]; N];
    let mut pivots = [0.0; N];
    for j in 0..N {
        let d = g[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        pivots[j] = d;
        let s = d.max(f64::MIN_POSITIVE).sqrt();
        l[j][j] = s;
        for i in j + 1..N {
            l[i][j] = (g[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / s;
        }
    }
    pivots
}

/// The largest magnitude, NaN when any entry is NaN (a NaN must fail the check it feeds).
fn max_abs(xs: impl IntoIterator<Item = f64>) -> f64 {
    gaitspline_solver::shoot::newton::max_abs(xs)
}

#[test]
fn info_comes_from_the_spec() {
    let info = FourLinkTapered.info();
    assert_eq!(info.name, "four_link_tapered");
    assert_eq!(info.links, 4);
    assert_eq!(info.fluid, Fluid::Viscous);
    assert_eq!(info.joint_limits, Some([[-2.0, 2.0]; N]));
}

#[test]
fn metric_is_symmetric_positive_definite_and_inverted() {
    for r in shapes(64) {
        let mut jet = GeometryJet::<f64, N>::default();
        FourLinkTapered
            .eval(&r, Level::Metric, &mut jet)
            .unwrap_or_else(|e| panic!("eval at {r:?}: {e}"));
        for i in 0..N {
            for j in 0..N {
                assert_eq!(jet.g[i][j], jet.g[j][i], "g not symmetric at {r:?}");
            }
        }
        let pivots = cholesky_pivots(&jet.g);
        assert!(
            pivots.iter().all(|&p| p > 0.0),
            "g not SPD at {r:?}: {pivots:?}"
        );
        for i in 0..N {
            for j in 0..N {
                let gg: f64 = (0..N).map(|k| jet.g[i][k] * jet.g_inv[k][j]).sum();
                let id = if i == j { 1.0 } else { 0.0 };
                assert!(
                    (gg - id).abs() < 1e-12,
                    "g g⁻¹ ≠ I at {r:?}: {gg} at ({i},{j})"
                );
            }
        }
    }
}

#[test]
fn metric_and_connection_match_codegen_tape_interpreter() {
    let spec = spec();
    for r in shapes(64) {
        let (a_ref, g_ref) = physics::evaluate(&spec, &r).expect("codegen evaluates the spec");
        let mut jet = GeometryJet::<f64, N>::default();
        FourLinkTapered
            .eval(&r, Level::Effort, &mut jet)
            .unwrap_or_else(|e| panic!("eval at {r:?}: {e}"));
        let scale = max_abs(g_ref.iter().flatten().copied());
        let err = max_abs((0..N * N).map(|k| jet.g[k / N][k % N] - g_ref[k / N][k % N]));
        assert!(
            err <= 1e-13 * scale,
            "metric at {r:?}: error {err:e}, scale {scale:e}"
        );
        let a = FourLinkTapered.connection(&r);
        let scale = max_abs(a_ref.iter().flatten().copied()).max(1.0);
        let err = max_abs((0..3 * N).map(|k| a[k / N][k % N] - a_ref[k / N][k % N]));
        assert!(err <= 1e-13 * scale, "connection at {r:?}: error {err:e}");
    }
}

/// Max-norm relative difference of two equally long slices (relative to the larger max norm,
/// at least 1e-300 so an all-zero pair compares equal).
fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = max_abs(a.iter().chain(b).copied()).max(1e-300);
    max_abs(a.iter().zip(b).map(|(x, y)| x - y)) / scale
}

#[test]
fn every_quantity_matches_the_derived_tapes_in_the_interpreter() {
    let derivation = frontend::derive(&spec()).expect("the example spec derives");
    let geo = &derivation.geometry;
    assert_eq!(geo.n, N);
    for r in shapes(32) {
        let store = geo
            .interpret(&r, cg::Level::Effort)
            .unwrap_or_else(|e| panic!("interpreter at {r:?}: {e}"));
        let mut jet = GeometryJet::<f64, N>::default();
        FourLinkTapered
            .eval(&r, Level::Effort, &mut jet)
            .unwrap_or_else(|e| panic!("eval at {r:?}: {e}"));
        let fields: [(Field, &[f64]); 6] = [
            (Field::G, jet.g.as_flattened()),
            (Field::GInv, jet.g_inv.as_flattened()),
            (
                Field::Christoffel,
                jet.christoffel.as_flattened().as_flattened(),
            ),
            (
                Field::Riemann,
                jet.riemann.as_flattened().as_flattened().as_flattened(),
            ),
            (Field::HInv, jet.h_inv.as_flattened()),
            (
                Field::NablaHInv,
                jet.nabla_h_inv.as_flattened().as_flattened(),
            ),
        ];
        for (field, emitted) in fields {
            let d = rel_diff(emitted, store.field(field));
            assert!(d <= 1e-13, "{field:?} at {r:?}: relative difference {d:e}");
        }
        assert!(
            max_abs(
                jet.riemann
                    .as_flattened()
                    .as_flattened()
                    .as_flattened()
                    .iter()
                    .copied()
            ) > 0.0,
            "a four-link swimmer's shape space is curved"
        );
    }
}

#[test]
fn command_line_shapes_are_validated() {
    let args = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(parse_shape(&args(&[])).ok(), Some([0.3, -0.2, 0.5]));
    assert_eq!(
        parse_shape(&args(&["1", "-0.5", "2e-1"])).ok(),
        Some([1.0, -0.5, 0.2])
    );
    assert!(matches!(
        parse_shape(&args(&["1", "2"])),
        Err(ArgError::Count(2))
    ));
    assert!(matches!(
        parse_shape(&args(&["1", "x", "2"])),
        Err(ArgError::NotANumber(s)) if s == "x"
    ));
    assert!(matches!(
        parse_shape(&args(&["1", "NaN", "2"])),
        Err(ArgError::NotANumber(_))
    ));
}
