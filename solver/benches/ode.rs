//! Our DOPRI5 against the `ode_solvers` crate's DOPRI5 on the same problem: the geodesic
//! equations ẋ = v, v̇ᵏ = −Γᵏᵢⱼvⁱvʲ on the closed-form test metric, t ∈ [0, 3], at two
//! tolerance levels. Also our integrator with `Dual<6>` states (sensitivities to all initial
//! data and two parameters), which `ode_solvers` cannot do. Step counts are printed once.
//!
//! Run: `cargo bench -p gaitspline-solver --bench ode -- --warm-up-time 1 --measurement-time 2`

#![allow(clippy::needless_range_loop)] // tensor index arithmetic reads best with indices

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gaitspline_solver::geometry::{Geometry, GeometryError, GeometryJet, Level};
use gaitspline_solver::ode::{integrate, Tolerances};
use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::{Dual, Scalar};
use ode_solvers::{Dopri5, OutputType, Vector4};

const T_END: f64 = 3.0;
const X0: [f64; 2] = [0.1, -0.4];
const V0: [f64; 2] = [0.8, 0.5];

/// The geodesic right-hand side on a state `[x, v]`.
fn geodesic_rhs<S: Scalar>(
    jet: &mut GeometryJet<S, 2>,
    y: &[[S; 2]; 2],
    dy: &mut [[S; 2]; 2],
) -> Result<(), GeometryError> {
    ClosedForm.eval(&y[0], Level::Christoffel, jet)?;
    let v = y[1];
    for k in 0..2 {
        dy[0][k] = v[k];
        let mut acc = S::zero();
        for i in 0..2 {
            for j in 0..2 {
                acc -= jet.christoffel[k][i][j] * v[i] * v[j];
            }
        }
        dy[1][k] = acc;
    }
    Ok(())
}

fn ours(rtol: f64, atol: f64) -> ([[f64; 2]; 2], usize, usize, usize) {
    let mut jet = GeometryJet::default();
    let tol = Tolerances::default().with_tolerances(rtol, atol);
    let (y, st) = integrate(
        |_t, y, dy| geodesic_rhs(&mut jet, y, dy),
        0.0,
        T_END,
        [X0, V0],
        &tol,
        |_| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    (y, st.steps, st.rejected, st.rhs_evals)
}

fn ours_dual(rtol: f64, atol: f64) -> f64 {
    type D = Dual<6>;
    let mut jet = GeometryJet::<D, 2>::default();
    let tol = Tolerances::default().with_tolerances(rtol, atol);
    let y0 = [
        [D::variable(X0[0], 0), D::variable(X0[1], 1)],
        [D::variable(V0[0], 2), D::variable(V0[1], 3)],
    ];
    let (y, _) = integrate(
        |_t, y, dy| geodesic_rhs(&mut jet, y, dy),
        0.0,
        T_END,
        y0,
        &tol,
        |_| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    y[0][0].du[2]
}

struct Theirs;

impl ode_solvers::System<f64, Vector4<f64>> for Theirs {
    fn system(&self, _t: f64, y: &Vector4<f64>, dy: &mut Vector4<f64>) {
        let mut jet = GeometryJet::default();
        let s = [[y[0], y[1]], [y[2], y[3]]];
        let mut d = [[0.0; 2]; 2];
        if geodesic_rhs(&mut jet, &s, &mut d).is_err() {
            d = [[f64::NAN; 2]; 2];
        }
        *dy = Vector4::new(d[0][0], d[0][1], d[1][0], d[1][1]);
    }
}

fn theirs(rtol: f64, atol: f64) -> (Vector4<f64>, u32, u32, u32) {
    let y0 = Vector4::new(X0[0], X0[1], V0[0], V0[1]);
    let mut s = Dopri5::new(Theirs, 0.0, T_END, T_END, y0, rtol, atol);
    s.set_output(OutputType::Sparse);
    let st = s.integrate().unwrap_or_else(|e| panic!("{e}"));
    let y = *s.y_out().last().unwrap_or(&y0);
    (y, st.accepted_steps, st.rejected_steps, st.num_eval)
}

fn bench(c: &mut Criterion) {
    for (label, rtol, atol) in [("1e-8", 1e-8, 1e-8), ("1e-11", 1e-11, 1e-12)] {
        let (ya, sa, ra, fa) = ours(rtol, atol);
        let (yb, sb, rb, fb) = theirs(rtol, atol);
        let diff = (ya[0][0] - yb[0]).abs().max((ya[0][1] - yb[1]).abs());
        eprintln!(
            "tol {label}: ours {sa} steps / {ra} rejected / {fa} rhs; ode_solvers {sb} steps / {rb} rejected / {fb} rhs; |Δx(T)| = {diff:.1e}"
        );
        let mut g = c.benchmark_group(format!("geodesic_closed_form_tol_{label}"));
        g.bench_function("gaitspline_dopri5", |b| {
            b.iter(|| black_box(ours(black_box(rtol), atol)))
        });
        g.bench_function("ode_solvers_dopri5", |b| {
            b.iter(|| black_box(theirs(black_box(rtol), atol)))
        });
        g.bench_function("gaitspline_dopri5_dual6", |b| {
            b.iter(|| black_box(ours_dual(black_box(rtol), atol)))
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
