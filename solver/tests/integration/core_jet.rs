//! Jet assembly: Γ, R, h*, ∇h* against finite differences, closed forms and identities.

#![allow(clippy::needless_range_loop)] // tensor index arithmetic reads best with indices

use gaitspline_solver::geometry::{Geometry, GeometryError, GeometryJet, Level, SystemInfo};
use gaitspline_solver::jet::{jet_from_metric_derivatives, sym_inverse};
use gaitspline_solver::shoot::newton::max_abs;
use gaitspline_solver::testgeom::{ClosedForm, FlatCartesian, FlatPolar, Sphere};
use gaitspline_solver::{Dual, Fluid, Scalar};

fn jet<G: Geometry<N>, const N: usize>(geom: &G, r: [f64; N], level: Level) -> GeometryJet<f64, N> {
    let mut out = GeometryJet::default();
    geom.eval(&r, level, &mut out).unwrap();
    out
}

fn shifted<const N: usize>(r: [f64; N], k: usize, h: f64) -> [f64; N] {
    let mut s = r;
    s[k] += h;
    s
}

/// Christoffel symbols from central differences of g (an independent oracle for Γ).
fn fd_christoffel<G: Geometry<N>, const N: usize>(geom: &G, r: [f64; N]) -> [[[f64; N]; N]; N] {
    let h = 1e-5;
    let mut dg = [[[0.0; N]; N]; N];
    for (k, dgk) in dg.iter_mut().enumerate() {
        let gp = jet(geom, shifted(r, k, h), Level::Metric).g;
        let gm = jet(geom, shifted(r, k, -h), Level::Metric).g;
        for i in 0..N {
            for j in 0..N {
                dgk[i][j] = (gp[i][j] - gm[i][j]) / (2.0 * h);
            }
        }
    }
    let gi = jet(geom, r, Level::Metric).g_inv;
    let mut gam = [[[0.0; N]; N]; N];
    for k in 0..N {
        for i in 0..N {
            for j in 0..N {
                for l in 0..N {
                    gam[k][i][j] += 0.5 * gi[k][l] * (dg[i][j][l] + dg[j][i][l] - dg[l][i][j]);
                }
            }
        }
    }
    gam
}

/// R_ijkˡ from central differences of the jet's Γ.
fn fd_riemann<G: Geometry<N>, const N: usize>(geom: &G, r: [f64; N]) -> [[[[f64; N]; N]; N]; N] {
    let h = 1e-5;
    let gam = jet(geom, r, Level::Christoffel).christoffel;
    let mut dgam = [[[[0.0; N]; N]; N]; N]; // dgam[m][l][j][k] = ∂ₘΓˡⱼₖ
    for (m, d) in dgam.iter_mut().enumerate() {
        let p = jet(geom, shifted(r, m, h), Level::Christoffel).christoffel;
        let q = jet(geom, shifted(r, m, -h), Level::Christoffel).christoffel;
        for l in 0..N {
            for j in 0..N {
                for k in 0..N {
                    d[l][j][k] = (p[l][j][k] - q[l][j][k]) / (2.0 * h);
                }
            }
        }
    }
    let mut rm = [[[[0.0; N]; N]; N]; N];
    for l in 0..N {
        for i in 0..N {
            for j in 0..N {
                for k in 0..N {
                    let mut s = dgam[i][l][j][k] - dgam[j][l][i][k];
                    for m in 0..N {
                        s += gam[m][j][k] * gam[l][i][m] - gam[m][i][k] * gam[l][j][m];
                    }
                    rm[l][i][j][k] = s;
                }
            }
        }
    }
    rm
}

fn max_diff<'a>(a: impl IntoIterator<Item = &'a f64>, b: impl IntoIterator<Item = &'a f64>) -> f64 {
    max_abs(a.into_iter().zip(b).map(|(x, y)| x - y))
}

fn flat3<const N: usize>(t: &[[[f64; N]; N]; N]) -> Vec<f64> {
    t.iter().flatten().flatten().copied().collect()
}
fn flat4<const N: usize>(t: &[[[[f64; N]; N]; N]; N]) -> Vec<f64> {
    t.iter().flatten().flatten().flatten().copied().collect()
}

/// Rm_ijkl = g_lm R_ijkᵐ.
fn lowered<const N: usize>(j: &GeometryJet<f64, N>) -> [[[[f64; N]; N]; N]; N] {
    let mut out = [[[[0.0; N]; N]; N]; N];
    for (i, oi) in out.iter_mut().enumerate() {
        for (jj, oj) in oi.iter_mut().enumerate() {
            for (k, ok) in oj.iter_mut().enumerate() {
                for (l, o) in ok.iter_mut().enumerate() {
                    *o = (0..N).map(|m| j.g[l][m] * j.riemann[m][i][jj][k]).sum();
                }
            }
        }
    }
    out
}

/// A 4-D polynomial perturbation of the flat metric: g = I + ε P(r), P symmetric with
/// pseudo-random linear and quadratic coefficients.
struct Perturbed4 {
    c: [[[f64; 4]; 4]; 4],      // linear: c[k][i][j]
    b: [[[[f64; 4]; 4]; 4]; 4], // quadratic: b[k][l][i][j], symmetric in (k,l) and (i,j)
}

impl Perturbed4 {
    fn new(seed: u64) -> Self {
        let mut state = seed;
        let mut rnd = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.4
        };
        let mut c = [[[0.0; 4]; 4]; 4];
        let mut b = [[[[0.0; 4]; 4]; 4]; 4];
        for i in 0..4 {
            for j in i..4 {
                for k in 0..4 {
                    let v = rnd();
                    c[k][i][j] = v;
                    c[k][j][i] = v;
                    for l in k..4 {
                        let w = rnd();
                        for (p, q) in [(k, l), (l, k)] {
                            b[p][q][i][j] = w;
                            b[p][q][j][i] = w;
                        }
                    }
                }
            }
        }
        Self { c, b }
    }
}

impl Geometry<4> for Perturbed4 {
    fn info(&self) -> SystemInfo<4> {
        SystemInfo {
            name: "perturbed4",
            links: 0,
            fluid: Fluid::Synthetic,
            joint_limits: None,
        }
    }
    fn eval<S: Scalar>(
        &self,
        r: &[S; 4],
        level: Level,
        out: &mut GeometryJet<S, 4>,
    ) -> Result<(), GeometryError> {
        let z = S::zero();
        let mut g = [[z; 4]; 4];
        let mut dg = [[[z; 4]; 4]; 4];
        let mut d2g = [[[[z; 4]; 4]; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                let mut v = S::from_f64(if i == j { 1.0 } else { 0.0 });
                for k in 0..4 {
                    v += r[k].scale(self.c[k][i][j]);
                    let mut dk = S::from_f64(self.c[k][i][j]);
                    for l in 0..4 {
                        v += (r[k] * r[l]).scale(0.5 * self.b[k][l][i][j]);
                        dk += r[l].scale(self.b[k][l][i][j]);
                        d2g[k][l][i][j] = S::from_f64(self.b[k][l][i][j]);
                    }
                    dg[k][i][j] = dk;
                }
                g[i][j] = v;
            }
        }
        jet_from_metric_derivatives(
            &g,
            &dg,
            &d2g,
            &[
                [1.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
            ],
            level,
            out,
        )
    }
    fn connection<S: Scalar>(&self, _r: &[S; 4]) -> [[S; 4]; 3] {
        [[S::zero(); 4]; 3]
    }
}

const CLOSED_FORM_SHAPES: [[f64; 2]; 4] = [[0.0, 0.0], [0.3, -1.1], [1.44, 2.0], [-2.5, 0.7]];
const P4_SHAPE: [f64; 4] = [0.2, -0.3, 0.1, 0.25];

#[test]
fn christoffel_matches_finite_differences_of_g() {
    for r in CLOSED_FORM_SHAPES {
        let j = jet(&ClosedForm, r, Level::Christoffel);
        let e = max_diff(
            &flat3(&j.christoffel),
            &flat3(&fd_christoffel(&ClosedForm, r)),
        );
        assert!(e < 1e-9, "closed form at {r:?}: {e:e}");
    }
    for r in [[0.7, 0.3], [2.0, -1.0]] {
        let e = max_diff(
            &flat3(&jet(&Sphere, r, Level::Christoffel).christoffel),
            &flat3(&fd_christoffel(&Sphere, r)),
        );
        assert!(e < 1e-9, "sphere at {r:?}: {e:e}");
    }
    let p = Perturbed4::new(7);
    let e = max_diff(
        &flat3(&jet(&p, P4_SHAPE, Level::Christoffel).christoffel),
        &flat3(&fd_christoffel(&p, P4_SHAPE)),
    );
    assert!(e < 1e-9, "perturbed 4-D: {e:e}");
}

#[test]
fn riemann_matches_finite_differences_of_christoffel() {
    for r in CLOSED_FORM_SHAPES {
        let j = jet(&ClosedForm, r, Level::Curvature);
        let e = max_diff(&flat4(&j.riemann), &flat4(&fd_riemann(&ClosedForm, r)));
        assert!(e < 1e-8, "closed form at {r:?}: {e:e}");
    }
    let p = Perturbed4::new(7);
    let e = max_diff(
        &flat4(&jet(&p, P4_SHAPE, Level::Curvature).riemann),
        &flat4(&fd_riemann(&p, P4_SHAPE)),
    );
    assert!(e < 1e-8, "perturbed 4-D: {e:e}");
}

#[test]
fn sphere_has_sectional_curvature_one() {
    for theta in [0.3, 1.0, std::f64::consts::FRAC_PI_2, 2.7] {
        let j = jet(&Sphere, [theta, 0.4], Level::Curvature);
        let rm = lowered(&j);
        let det = j.g[0][0] * j.g[1][1] - j.g[0][1] * j.g[1][0];
        let k = rm[0][1][1][0] / det;
        assert!((k - 1.0).abs() < 1e-12, "θ = {theta}: K = {k}");
    }
}

#[test]
fn flat_polar_has_christoffels_but_no_curvature() {
    let (rho, phi) = (1.7, 0.4);
    let j = jet(&FlatPolar, [rho, phi], Level::Curvature);
    // Γ^ρ_φφ = −ρ, Γ^φ_ρφ = Γ^φ_φρ = 1/ρ.
    assert!((j.christoffel[0][1][1] + rho).abs() < 1e-14);
    assert!((j.christoffel[1][0][1] - 1.0 / rho).abs() < 1e-14);
    assert!((j.christoffel[1][1][0] - 1.0 / rho).abs() < 1e-14);
    let rmax = max_abs(flat4(&j.riemann));
    assert!(rmax < 1e-14, "R = {rmax:e}");
    let flat = jet(
        &FlatCartesian::<5>,
        [0.1, 0.2, 0.3, 0.4, 0.5],
        Level::Effort,
    );
    assert!(flat3(&flat.christoffel)
        .iter()
        .chain(&flat4(&flat.riemann))
        .all(|x| *x == 0.0));
}

/// Brioschi's formula for the Gaussian curvature from E, F, G and their derivatives, all by
/// finite differences of g (u = α₁, v = α₂).
fn brioschi(r: [f64; 2]) -> f64 {
    let h = 1e-3;
    let efg = |u: f64, v: f64| {
        let g = jet(&ClosedForm, [u, v], Level::Metric).g;
        [g[0][0], g[0][1], g[1][1]]
    };
    let (u, v) = (r[0], r[1]);
    let d = |f: &dyn Fn(f64, f64) -> [f64; 3], du: f64, dv: f64| {
        let p = f(u + du, v + dv);
        let m = f(u - du, v - dv);
        [0, 1, 2].map(|i| (p[i] - m[i]) / (2.0 * h))
    };
    let c = efg(u, v);
    let du = d(&efg, h, 0.0);
    let dv = d(&efg, 0.0, h);
    let second = |a: usize, b: usize| {
        // ∂_a∂_b of each component (a, b ∈ {0 = u, 1 = v}).
        let e = |x: f64, y: f64| efg(x, y);
        let s = |da: f64, db: f64| {
            let (x, y) = (
                u + if a == 0 { da } else { 0.0 } + if b == 0 { db } else { 0.0 },
                v + if a == 1 { da } else { 0.0 } + if b == 1 { db } else { 0.0 },
            );
            e(x, y)
        };
        let (pp, pm, mp, mm) = (s(h, h), s(h, -h), s(-h, h), s(-h, -h));
        [0, 1, 2].map(|i| (pp[i] - pm[i] - mp[i] + mm[i]) / (4.0 * h * h))
    };
    let [e, f, g] = c;
    let (eu, fu, gu) = (du[0], du[1], du[2]);
    let (ev, fv, gv) = (dv[0], dv[1], dv[2]);
    let evv = second(1, 1)[0];
    let fuv = second(0, 1)[1];
    let guu = second(0, 0)[2];
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let a = [
        [-0.5 * evv + fuv - 0.5 * guu, 0.5 * eu, fu - 0.5 * ev],
        [fv - 0.5 * gu, e, f],
        [0.5 * gv, f, g],
    ];
    let b = [
        [0.0, 0.5 * ev, 0.5 * gu],
        [0.5 * ev, e, f],
        [0.5 * gu, f, g],
    ];
    (det3(a) - det3(b)) / (e * g - f * f).powi(2)
}

#[test]
fn two_d_curvature_matches_brioschi() {
    for r in CLOSED_FORM_SHAPES {
        let j = jet(&ClosedForm, r, Level::Curvature);
        let det = j.g[0][0] * j.g[1][1] - j.g[0][1] * j.g[1][0];
        let k = lowered(&j)[0][1][1][0] / det;
        let kb = brioschi(r);
        assert!(
            (k - kb).abs() < 1e-5 * (1.0 + kb.abs()),
            "at {r:?}: R₁₂₂₁/det g = {k}, Brioschi {kb}"
        );
        assert!(k.abs() > 1e-3, "the test metric is curved at {r:?}");
    }
}

/// Check h* = (g g)⁻¹ and ∇ₖh* = −h* (∇ₖh) h* with (∇ₖh)_ab = ∂ₖh_ab − Γᵐₖₐh_mb − Γᵐₖᵦh_am
/// and ∂ₖh by central differences of g g.
fn check_effort<G: Geometry<N>, const N: usize>(geom: &G, r: [f64; N]) {
    let hh = |r: [f64; N]| {
        let g = jet(geom, r, Level::Metric).g;
        let mut m = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                m[i][j] = (0..N).map(|k| g[i][k] * g[k][j]).sum();
            }
        }
        m
    };
    let j = jet(geom, r, Level::Effort);
    let h = hh(r);
    // h* h = I.
    for i in 0..N {
        for k in 0..N {
            let p: f64 = (0..N).map(|m| j.h_inv[i][m] * h[m][k]).sum();
            assert!(
                (p - if i == k { 1.0 } else { 0.0 }).abs() < 1e-12,
                "h* h ≠ I"
            );
        }
    }
    let eps = 1e-5;
    for k in 0..N {
        let (p, q) = (hh(shifted(r, k, eps)), hh(shifted(r, k, -eps)));
        let mut nh = [[0.0; N]; N];
        for a in 0..N {
            for b in 0..N {
                let mut s = (p[a][b] - q[a][b]) / (2.0 * eps);
                for m in 0..N {
                    s -= j.christoffel[m][k][a] * h[m][b] + j.christoffel[m][k][b] * h[a][m];
                }
                nh[a][b] = s;
            }
        }
        for i in 0..N {
            for jj in 0..N {
                let mut s = 0.0;
                for a in 0..N {
                    for b in 0..N {
                        s -= j.h_inv[i][a] * nh[a][b] * j.h_inv[b][jj];
                    }
                }
                let got = j.nabla_h_inv[k][i][jj];
                assert!(
                    (got - s).abs() < 1e-8 * (1.0 + s.abs()),
                    "∇_{k} h*[{i}][{jj}]: {got} vs {s}"
                );
            }
        }
    }
}

#[test]
fn nabla_h_star_is_minus_h_star_nabla_h_h_star() {
    for r in CLOSED_FORM_SHAPES {
        check_effort(&ClosedForm, r);
    }
    check_effort(&Sphere, [0.9, 0.1]);
    check_effort(&Perturbed4::new(3), P4_SHAPE);
    // With h = g (the flat metric in polar coordinates, g g ≠ g) ∇h* is nonzero; on the
    // Cartesian plane h = g = I and ∇h* = 0 exactly.
    let flat = jet(&FlatCartesian::<3>, [0.1, 0.2, 0.3], Level::Effort);
    assert!(flat3(&flat.nabla_h_inv).iter().all(|x| *x == 0.0));
}

#[test]
fn riemann_symmetries_and_first_bianchi_in_four_dimensions() {
    for seed in [1, 2, 3] {
        let p = Perturbed4::new(seed);
        let j = jet(&p, P4_SHAPE, Level::Curvature);
        let rm = lowered(&j);
        let scale = max_abs(flat4(&rm));
        assert!(scale > 1e-2, "the perturbed metric is curved");
        let tol = 1e-13 * scale.max(1.0);
        for i in 0..4 {
            for jj in 0..4 {
                for k in 0..4 {
                    for l in 0..4 {
                        let x = rm[i][jj][k][l];
                        assert!((x + rm[jj][i][k][l]).abs() < tol);
                        assert!((x + rm[i][jj][l][k]).abs() < tol);
                        assert!((x - rm[k][l][i][jj]).abs() < tol);
                        let b = j.riemann[l][i][jj][k]
                            + j.riemann[l][jj][k][i]
                            + j.riemann[l][k][i][jj];
                        assert!(b.abs() < tol, "Bianchi {b:e}");
                    }
                }
            }
        }
    }
}

#[test]
fn dual_numbers_give_the_derivative_of_the_jet() {
    // ∂/∂α₁ of every Christoffel symbol and curvature component, vs central differences.
    let r = [0.4, -0.8];
    let mut out = GeometryJet::<Dual<2>, 2>::default();
    ClosedForm
        .eval(
            &[Dual::variable(r[0], 0), Dual::variable(r[1], 1)],
            Level::Effort,
            &mut out,
        )
        .unwrap();
    let h = 1e-6;
    for dir in 0..2 {
        let p = jet(&ClosedForm, shifted(r, dir, h), Level::Effort);
        let q = jet(&ClosedForm, shifted(r, dir, -h), Level::Effort);
        let fd = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y) / (2.0 * h))
                .collect::<Vec<_>>()
        };
        let dr = fd(&flat4(&p.riemann), &flat4(&q.riemann));
        let got: Vec<f64> = out
            .riemann
            .iter()
            .flatten()
            .flatten()
            .flatten()
            .map(|d| d.du[dir])
            .collect();
        assert!(max_diff(&got, &dr) < 1e-7, "∂R");
        let dn = fd(&flat3(&p.nabla_h_inv), &flat3(&q.nabla_h_inv));
        let got: Vec<f64> = out
            .nabla_h_inv
            .iter()
            .flatten()
            .flatten()
            .map(|d| d.du[dir])
            .collect();
        assert!(max_diff(&got, &dn) < 1e-7, "∂∇h*");
    }
}

#[test]
fn sym_inverse_inverts_and_checks_pivots() {
    let mut state = 11u64;
    let mut rnd = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut a = [[0.0; 5]; 5];
    for row in &mut a {
        for x in row.iter_mut() {
            *x = rnd();
        }
    }
    let mut m = [[0.0; 5]; 5];
    for i in 0..5 {
        for j in 0..5 {
            m[i][j] =
                (0..5).map(|k| a[i][k] * a[j][k]).sum::<f64>() + if i == j { 0.1 } else { 0.0 };
        }
    }
    let inv = sym_inverse(&m).unwrap();
    for i in 0..5 {
        for j in 0..5 {
            let p: f64 = (0..5).map(|k| m[i][k] * inv[k][j]).sum();
            assert!((p - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
        }
    }
    let indefinite = [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    assert_eq!(
        sym_inverse(&indefinite),
        Err(GeometryError::NotPositiveDefinite {
            which: "metric",
            pivot: 1,
            value: -3.0
        })
    );
    assert_eq!(
        sym_inverse(&[[f64::NAN]]),
        Err(GeometryError::NonFinite { quantity: "metric" })
    );
    // At the sphere's pole the metric degenerates.
    let mut out = GeometryJet::default();
    assert!(matches!(
        Sphere.eval(&[0.0, 0.3], Level::Metric, &mut out),
        Err(GeometryError::NotPositiveDefinite { pivot: 1, .. })
    ));
    assert!(matches!(
        ClosedForm.eval(&[f64::NAN, 0.3], Level::Metric, &mut out),
        Err(GeometryError::NonFinite { .. })
    ));
}

/// The numeric jet at `Level::Induced` (the closed-form geometries go through it) equals the
/// `Level::Effort` jet except that R is left untouched.
#[test]
fn induced_level_is_effort_without_curvature() {
    for r in [[0.3, -1.2], [1.1, 0.4]] {
        let full = jet(&ClosedForm, r, Level::Effort);
        let mut ind = GeometryJet::<f64, 2> {
            riemann: [[[[7.0; 2]; 2]; 2]; 2],
            ..Default::default()
        };
        ClosedForm.eval(&r, Level::Induced, &mut ind).unwrap();
        assert_eq!(ind.g, full.g);
        assert_eq!(ind.christoffel, full.christoffel);
        assert_eq!(ind.h_inv, full.h_inv);
        assert_eq!(ind.nabla_h_inv, full.nabla_h_inv);
        assert_eq!(ind.riemann, [[[[7.0; 2]; 2]; 2]; 2]);
    }
}
