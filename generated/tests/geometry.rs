//! The emitted geometry against independent numerical oracles: central finite differences of
//! the emitted metric and Christoffel symbols, Brioschi's formula in 2-D, the algebraic
//! identities of the curvature tensor, and ∇h* = −h*(∇h)h*.
//!
//! Hand-written (not generated): it checks the `@generated` code in `../src`, which only
//! `cargo run -p gaitspline-codegen --bin regen` writes.

#![allow(clippy::needless_range_loop)] // tensor index arithmetic reads best with indices

mod support;
use gaitspline_generated::*;
use gaitspline_solver::{Geometry, GeometryJet, Level};
use support::*;

const SHAPES: usize = 8;

fn jet<G: Geometry<N>, const N: usize>(sys: &G, r: &[f64; N]) -> GeometryJet<f64, N> {
    let mut j = GeometryJet::default();
    sys.eval(r, Level::Effort, &mut j).expect("eval");
    j
}

fn shifted<const N: usize>(r: &[f64; N], k: usize, h: f64) -> [f64; N] {
    let mut s = *r;
    s[k] += h;
    s
}

/// Central difference of the whole jet along coordinate k (4th order).
fn d_jet<G: Geometry<N>, const N: usize>(
    sys: &G,
    r: &[f64; N],
    k: usize,
    h: f64,
) -> GeometryJet<f64, N> {
    let e = |s: f64| jet(sys, &shifted(r, k, s * h));
    let (p1, m1, p2, m2) = (e(1.0), e(-1.0), e(2.0), e(-2.0));
    let mut out = GeometryJet::<f64, N>::default();
    let d = |a: f64, b: f64, c: f64, dd: f64| (8.0 * (a - b) - (c - dd)) / (12.0 * h);
    for i in 0..N {
        for j in 0..N {
            out.g[i][j] = d(p1.g[i][j], m1.g[i][j], p2.g[i][j], m2.g[i][j]);
            for l in 0..N {
                out.christoffel[i][j][l] = d(
                    p1.christoffel[i][j][l],
                    m1.christoffel[i][j][l],
                    p2.christoffel[i][j][l],
                    m2.christoffel[i][j][l],
                );
            }
        }
    }
    out
}

fn christoffel_vs_fd<G: Geometry<N>, const N: usize>(sys: G, seed: u64) {
    let mut rng = Lcg(seed);
    for _ in 0..SHAPES {
        let r: [f64; N] = rng.shape(-1.5, 1.5);
        let j = jet(&sys, &r);
        for a in 0..N {
            for b in 0..N {
                let s: f64 = (0..N).map(|m| j.g[a][m] * j.g_inv[m][b]).sum();
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((s - want).abs() < 1e-11, "(g g⁻¹)[{a}][{b}] = {s} at {r:?}");
            }
        }
        let dg: Vec<GeometryJet<f64, N>> = (0..N).map(|k| d_jet(&sys, &r, k, 1e-3)).collect();
        let mut fd = Vec::new();
        let mut ours = Vec::new();
        for k in 0..N {
            for a in 0..N {
                for b in 0..N {
                    let mut s = 0.0;
                    for l in 0..N {
                        s += 0.5 * j.g_inv[k][l] * (dg[a].g[b][l] + dg[b].g[a][l] - dg[l].g[a][b]);
                    }
                    fd.push(s);
                    ours.push(j.christoffel[k][a][b]);
                }
            }
        }
        let e = rel_err(&ours, &fd);
        assert!(e < 1e-8, "Γ vs finite differences of g at {r:?}: {e:e}");
    }
}

fn riemann_vs_fd<G: Geometry<N>, const N: usize>(sys: G, seed: u64) {
    let mut rng = Lcg(seed);
    for _ in 0..SHAPES {
        let r: [f64; N] = rng.shape(-1.5, 1.5);
        let j = jet(&sys, &r);
        let dgam: Vec<GeometryJet<f64, N>> = (0..N).map(|k| d_jet(&sys, &r, k, 1e-3)).collect();
        let gam = &j.christoffel;
        let mut fd = Vec::new();
        let mut ours = Vec::new();
        for l in 0..N {
            for i in 0..N {
                for a in 0..N {
                    for k in 0..N {
                        // R_iak^l = ∂ᵢΓˡₐₖ − ∂ₐΓˡᵢₖ + Γᵐₐₖ Γˡᵢₘ − Γᵐᵢₖ Γˡₐₘ
                        let mut s = dgam[i].christoffel[l][a][k] - dgam[a].christoffel[l][i][k];
                        for m in 0..N {
                            s += gam[m][a][k] * gam[l][i][m] - gam[m][i][k] * gam[l][a][m];
                        }
                        fd.push(s);
                        ours.push(j.riemann[l][i][a][k]);
                    }
                }
            }
        }
        let e = rel_err(&ours, &fd);
        assert!(e < 1e-7, "R vs finite differences of Γ at {r:?}: {e:e}");
    }
}

fn det3(m: [[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Gaussian curvature from Brioschi's formula, with the metric's derivatives by 4th-order
/// finite differences of the emitted g only.
fn brioschi<G: Geometry<2>>(sys: &G, r: &[f64; 2]) -> f64 {
    let h = 5e-3;
    let g = |du: f64, dv: f64| jet(sys, &[r[0] + du * h, r[1] + dv * h]).g;
    const W1: [(f64, f64); 4] = [(-2.0, 1.0), (-1.0, -8.0), (1.0, 8.0), (2.0, -1.0)];
    const W2: [(f64, f64); 5] = [
        (-2.0, -1.0),
        (-1.0, 16.0),
        (0.0, -30.0),
        (1.0, 16.0),
        (2.0, -1.0),
    ];
    let d1 = |k: usize, a: usize, b: usize| -> f64 {
        W1.iter()
            .map(|&(s, w)| {
                w * if k == 0 {
                    g(s, 0.0)[a][b]
                } else {
                    g(0.0, s)[a][b]
                }
            })
            .sum::<f64>()
            / (12.0 * h)
    };
    let d2 = |k: usize, a: usize, b: usize| -> f64 {
        W2.iter()
            .map(|&(s, w)| {
                w * if k == 0 {
                    g(s, 0.0)[a][b]
                } else {
                    g(0.0, s)[a][b]
                }
            })
            .sum::<f64>()
            / (12.0 * h * h)
    };
    let mixed = |a: usize, b: usize| -> f64 {
        let mut acc = 0.0;
        for &(s, w) in &W1 {
            for &(t, v) in &W1 {
                acc += w * v * g(s, t)[a][b];
            }
        }
        acc / (144.0 * h * h)
    };
    let m0 = g(0.0, 0.0);
    let (ee, ff, ggv) = (m0[0][0], m0[0][1], m0[1][1]);
    let (e_u, e_v) = (d1(0, 0, 0), d1(1, 0, 0));
    let (f_u, f_v) = (d1(0, 0, 1), d1(1, 0, 1));
    let (g_u, g_v) = (d1(0, 1, 1), d1(1, 1, 1));
    let e_vv = d2(1, 0, 0);
    let g_uu = d2(0, 1, 1);
    let f_uv = mixed(0, 1);
    let a = [
        [-0.5 * e_vv + f_uv - 0.5 * g_uu, 0.5 * e_u, f_u - 0.5 * e_v],
        [f_v - 0.5 * g_u, ee, ff],
        [0.5 * g_v, ff, ggv],
    ];
    let b = [
        [0.0, 0.5 * e_v, 0.5 * g_u],
        [0.5 * e_v, ee, ff],
        [0.5 * g_u, ff, ggv],
    ];
    (det3(a) - det3(b)) / (ee * ggv - ff * ff).powi(2)
}

fn rm<const N: usize>(j: &GeometryJet<f64, N>) -> Vec<f64> {
    let mut out = vec![0.0; N * N * N * N];
    for i in 0..N {
        for a in 0..N {
            for k in 0..N {
                for l in 0..N {
                    out[((i * N + a) * N + k) * N + l] =
                        (0..N).map(|m| j.g[l][m] * j.riemann[m][i][a][k]).sum();
                }
            }
        }
    }
    out
}

fn identities<G: Geometry<N>, const N: usize>(sys: G, seed: u64) {
    let mut rng = Lcg(seed);
    let ix = |i: usize, j: usize, k: usize, l: usize| ((i * N + j) * N + k) * N + l;
    for _ in 0..SHAPES {
        let r: [f64; N] = rng.shape(-2.0, 2.0);
        let j = jet(&sys, &r);
        let t = rm(&j);
        let scale = max_abs(&t);
        assert!(scale > 0.0, "the curvature vanishes identically at {r:?}");
        let mut worst = [0.0f64; 4];
        for i in 0..N {
            for a in 0..N {
                for k in 0..N {
                    for l in 0..N {
                        let v = t[ix(i, a, k, l)];
                        worst[0] = worst[0].max((v + t[ix(a, i, k, l)]).abs());
                        worst[1] = worst[1].max((v + t[ix(i, a, l, k)]).abs());
                        worst[2] = worst[2].max((v - t[ix(k, l, i, a)]).abs());
                        worst[3] = worst[3].max((v + t[ix(a, k, i, l)] + t[ix(k, i, a, l)]).abs());
                    }
                }
            }
        }
        for (w, what) in worst.iter().zip([
            "Rm_ijkl = −Rm_jikl",
            "Rm_ijkl = −Rm_ijlk",
            "Rm_ijkl = Rm_klij",
            "first Bianchi",
        ]) {
            assert!(
                w / scale < 1e-12,
                "{what} violated by {:e} (relative) at {r:?}",
                w / scale
            );
        }
    }
}

/// ∇h* = −h*(∇h)h* with ∂h by finite differences of h = g g̃ g (g̃ = the identity cometric of
/// the bundled specs) and (∇ₖh)_ab = ∂ₖh_ab − Γᵐₖₐ h_mb − Γᵐₖᵦ h_am.
fn nabla_h_inv<G: Geometry<N>, const N: usize>(sys: G, seed: u64) {
    let mut rng = Lcg(seed);
    let hmat = |g: &[[f64; N]; N]| {
        let mut h = [[0.0; N]; N];
        for a in 0..N {
            for b in 0..N {
                h[a][b] = (0..N).map(|m| g[a][m] * g[m][b]).sum();
            }
        }
        h
    };
    for _ in 0..SHAPES {
        let r: [f64; N] = rng.shape(-1.5, 1.5);
        let j = jet(&sys, &r);
        let h = hmat(&j.g);
        let mut fd = Vec::new();
        let mut ours = Vec::new();
        for k in 0..N {
            let step = 1e-3;
            let hp = hmat(&jet(&sys, &shifted(&r, k, step)).g);
            let hm = hmat(&jet(&sys, &shifted(&r, k, -step)).g);
            let hp2 = hmat(&jet(&sys, &shifted(&r, k, 2.0 * step)).g);
            let hm2 = hmat(&jet(&sys, &shifted(&r, k, -2.0 * step)).g);
            let mut nh = [[0.0; N]; N];
            for a in 0..N {
                for b in 0..N {
                    let dh =
                        (8.0 * (hp[a][b] - hm[a][b]) - (hp2[a][b] - hm2[a][b])) / (12.0 * step);
                    let mut s = dh;
                    for m in 0..N {
                        s -= j.christoffel[m][k][a] * h[m][b] + j.christoffel[m][k][b] * h[a][m];
                    }
                    nh[a][b] = s;
                }
            }
            for a in 0..N {
                for b in 0..N {
                    let mut s = 0.0;
                    for p in 0..N {
                        for q in 0..N {
                            s -= j.h_inv[a][p] * nh[p][q] * j.h_inv[q][b];
                        }
                    }
                    fd.push(s);
                    ours.push(j.nabla_h_inv[k][a][b]);
                }
            }
        }
        let e = rel_err(&ours, &fd);
        assert!(e < 1e-7, "∇h* vs −h*(∇h)h* at {r:?}: {e:e}");
        // and h* is the inverse of h
        let mut worst = 0.0f64;
        for a in 0..N {
            for b in 0..N {
                let s: f64 = (0..N).map(|m| j.h_inv[a][m] * h[m][b]).sum();
                worst = worst.max((s - if a == b { 1.0 } else { 0.0 }).abs());
            }
        }
        assert!(worst < 1e-10, "h* h − I = {worst:e} at {r:?}");
    }
}

/// `Level::Induced` fills g, g⁻¹, Γ, h*, ∇h* exactly as `Level::Effort` does (the same
/// stages, bit for bit) and leaves R untouched: it is Effort without the second derivatives.
fn induced_is_effort_without_curvature<G: Geometry<N>, const N: usize>(sys: G, seed: u64) {
    let mut rng = Lcg(seed);
    for _ in 0..4 {
        let r: [f64; N] = rng.shape(-1.5, 1.5);
        let full = jet(&sys, &r);
        let mut ind = GeometryJet::<f64, N> {
            riemann: [[[[7.0; N]; N]; N]; N],
            ..Default::default()
        };
        sys.eval(&r, Level::Induced, &mut ind)
            .expect("induced eval");
        assert_eq!(ind.g, full.g);
        assert_eq!(ind.g_inv, full.g_inv);
        assert_eq!(ind.christoffel, full.christoffel);
        assert_eq!(ind.h_inv, full.h_inv);
        assert_eq!(ind.nabla_h_inv, full.nabla_h_inv);
        assert!(ind
            .riemann
            .as_flattened()
            .as_flattened()
            .as_flattened()
            .iter()
            .all(|&x| x == 7.0));
    }
}

macro_rules! geometry_tests {
    ($ty:ident, $spec:literal, $n:literal) => {
        #[allow(non_snake_case)]
        mod $ty {
            #[test]
            fn christoffel_symbols_match_finite_differences_of_the_metric() {
                super::christoffel_vs_fd(super::$ty, 11);
            }
            #[test]
            fn riemann_tensor_matches_finite_differences_of_christoffel_symbols() {
                super::riemann_vs_fd(super::$ty, 12);
            }
            #[test]
            fn nabla_h_inv_is_minus_h_inv_nabla_h_h_inv() {
                super::nabla_h_inv(super::$ty, 13);
            }
            #[test]
            fn induced_level_is_effort_without_curvature() {
                super::induced_is_effort_without_curvature(super::$ty, 14);
            }
        }
    };
}
for_each_system!(geometry_tests);

#[test]
fn two_dimensional_curvature_matches_brioschi() {
    fn check<G: Geometry<2>>(sys: G) {
        let mut rng = Lcg(21);
        for _ in 0..SHAPES {
            let r: [f64; 2] = rng.shape(-1.5, 1.5);
            let j = jet(&sys, &r);
            let t = rm(&j);
            let det = j.g[0][0] * j.g[1][1] - j.g[0][1] * j.g[1][0];
            let ix = |i: usize, j: usize, k: usize, l: usize| ((i * 2 + j) * 2 + k) * 2 + l;
            let k_ours = t[ix(0, 1, 1, 0)] / det; // Rm_1221 (1-based)
            let k_b = brioschi(&sys, &r);
            assert!(
                (k_ours - k_b).abs() <= 1e-7 * k_b.abs().max(1e-3),
                "{}: Rm_1221/det g = {k_ours}, Brioschi {k_b} at {r:?}",
                sys.info().name
            );
        }
    }
    // every bundled system with two joints
    macro_rules! two_joints {
        ($ty:ident, $spec:literal, 2) => {
            check($ty);
        };
        ($ty:ident, $spec:literal, $n:literal) => {};
    }
    for_each_system!(two_joints);
}

#[test]
fn curvature_identities_hold_for_every_system() {
    let mut seed = 30;
    macro_rules! check_identities {
        ($ty:ident, $spec:literal, $n:literal) => {
            seed += 1;
            identities($ty, seed);
        };
    }
    for_each_system!(check_identities);
}

#[test]
fn registry_and_info_reflect_the_specs() {
    use gaitspline_generated::registry;
    let mut names = Vec::new();
    macro_rules! check_meta {
        ($ty:ident, $spec:literal, $n:literal) => {
            let meta = registry::meta($spec).expect("every system is in the registry");
            let s =
                gaitspline_codegen::spec::Spec::load(&root().join(format!("specs/{}.toml", $spec)))
                    .expect("spec");
            assert!(
                meta.describes(&$ty.info()),
                "{}: {:?} vs {:?}",
                $spec,
                meta,
                $ty.info()
            );
            assert_eq!(meta.dim(), $n);
            assert_eq!(meta.links, s.body.links);
            assert_eq!(meta.link_lengths, s.body.link_lengths);
            assert_eq!(meta.aspect_ratio, s.body.aspect_ratio);
            assert_eq!(meta.base_frame.to_string(), s.body.base_frame.to_string());
            assert_eq!(meta.joint_limits, s.actuation.joint_limits);
            names.push($spec);
        };
    }
    for_each_system!(check_meta);
    assert_eq!(names, registry::NAMES);
    for (name, path, text) in registry::SPECS {
        let on_disk = std::fs::read_to_string(root().join(path)).expect("spec file");
        assert_eq!(text, on_disk, "{name}");
    }
    assert!(registry::meta("no_such_system").is_none());
}

#[test]
fn info_reflects_the_specs() {
    use gaitspline_solver::Fluid;
    let i = ThreeLinkPerfect.info();
    assert_eq!(
        (i.name, i.links, i.fluid),
        ("three_link_perfect", 3, Fluid::Perfect)
    );
    let i = FiveLinkViscous.info();
    assert_eq!(
        (i.name, i.links, i.fluid),
        ("five_link_viscous", 5, Fluid::Viscous)
    );
    let s = gaitspline_codegen::spec::Spec::load(&root().join("specs/three_link_perfect.toml"))
        .expect("spec");
    let limits = ThreeLinkPerfect.info().joint_limits.map(|l| l.to_vec());
    assert_eq!(limits, s.actuation.joint_limits);
}

#[test]
fn non_finite_shapes_are_typed_errors_not_panics() {
    use gaitspline_solver::GeometryError;
    let mut j = GeometryJet::<f64, 2>::default();
    for level in [
        Level::Metric,
        Level::Christoffel,
        Level::Induced,
        Level::Curvature,
        Level::Effort,
    ] {
        for bad in [f64::NAN, f64::INFINITY] {
            let e = ThreeLinkPerfect
                .eval(&[0.1, bad], level, &mut j)
                .unwrap_err();
            assert_eq!(
                e,
                GeometryError::NonFinite { quantity: "metric" },
                "{level:?} {bad}"
            );
        }
    }
    let mut j = GeometryJet::<f64, 5>::default();
    let e = SixLinkViscous
        .eval(&[0.1, 0.2, f64::NAN, 0.0, 0.0], Level::Effort, &mut j)
        .unwrap_err();
    assert_eq!(e, GeometryError::NonFinite { quantity: "metric" });
}

/// Dual numbers through the emitted code give the derivatives of every quantity (what the
/// shooting solver's sensitivities rely on): compared with central differences in `f64`.
fn duals_match_finite_differences<G: Geometry<N>, const N: usize, const M: usize>(
    sys: G,
    seed: u64,
) {
    use gaitspline_solver::{Dual, Scalar};
    let mut rng = Lcg(seed);
    for _ in 0..4 {
        let r: [f64; N] = rng.shape(-1.2, 1.2);
        for k in 0..N {
            // direction k in lane k mod M, the other lanes zero
            let lane = k % M;
            let rd: [Dual<M>; N] = core::array::from_fn(|i| {
                if i == k {
                    Dual::variable(r[i], lane)
                } else {
                    Dual::from_f64(r[i])
                }
            });
            let mut jd = GeometryJet::<Dual<M>, N>::default();
            sys.eval(&rd, Level::Effort, &mut jd).expect("dual eval");
            let ad = sys.connection(&rd);
            let h = 1e-4;
            let (p, m) = (
                jet(&sys, &shifted(&r, k, h)),
                jet(&sys, &shifted(&r, k, -h)),
            );
            let (p2, m2) = (
                jet(&sys, &shifted(&r, k, 2.0 * h)),
                jet(&sys, &shifted(&r, k, -2.0 * h)),
            );
            let (fp, fm, fp2, fm2) = (flat(&p), flat(&m), flat(&p2), flat(&m2));
            let du: [Vec<f64>; 6] = [
                jd.g.iter().flatten().map(|x| x.du[lane]).collect(),
                jd.g_inv.iter().flatten().map(|x| x.du[lane]).collect(),
                jd.christoffel
                    .iter()
                    .flatten()
                    .flatten()
                    .map(|x| x.du[lane])
                    .collect(),
                jd.riemann
                    .iter()
                    .flatten()
                    .flatten()
                    .flatten()
                    .map(|x| x.du[lane])
                    .collect(),
                jd.h_inv.iter().flatten().map(|x| x.du[lane]).collect(),
                jd.nabla_h_inv
                    .iter()
                    .flatten()
                    .flatten()
                    .map(|x| x.du[lane])
                    .collect(),
            ];
            for f in 0..6 {
                let fd: Vec<f64> = (0..du[f].len())
                    .map(|i| (8.0 * (fp[f][i] - fm[f][i]) - (fp2[f][i] - fm2[f][i])) / (12.0 * h))
                    .collect();
                let e = rel_err(&du[f], &fd);
                assert!(
                    e < 1e-7,
                    "d{}/dr{k} by duals vs FD: {e:e} at {r:?}",
                    FIELDS[f]
                );
            }
            let a = |s: f64| sys.connection(&shifted(&r, k, s * h));
            let (ap, am, ap2, am2) = (a(1.0), a(-1.0), a(2.0), a(-2.0));
            for row in 0..3 {
                for c in 0..N {
                    let fd = (8.0 * (ap[row][c] - am[row][c]) - (ap2[row][c] - am2[row][c]))
                        / (12.0 * h);
                    assert!(
                        (ad[row][c].du[lane] - fd).abs() < 1e-7 * fd.abs().max(1.0),
                        "dA/dr{k}"
                    );
                }
            }
        }
    }
}

#[test]
fn dual_numbers_differentiate_the_emitted_code() {
    // every bundled system in every dual width it is precompiled for (what the solver runs) ...
    let mut seed = 50;
    macro_rules! check_duals {
        ($ty:ident, $n:literal, $m:literal) => {
            seed += 1;
            duals_match_finite_differences::<_, $n, $m>(gaitspline_generated::$ty, seed);
        };
    }
    for_each_precompiled!(check_duals);
    // ... and the splines' full shooting width, which reaches the code through the shape
    // Jacobian and the chain rule (in ⌈N / width⌉ chunks from five links on)
    macro_rules! check_chained {
        ($ty:ident, $spec:literal, $n:literal) => {
            seed += 1;
            duals_match_finite_differences::<_, $n, { 2 * $n + 2 }>(
                gaitspline_generated::$ty,
                seed,
            );
        };
    }
    for_each_system!(check_chained);
    // ... and `Dual<1>`, which from five links on is one evaluation along its own direction
    // rather than the Jacobian's ⌈N / width⌉ chunks
    macro_rules! check_narrow {
        ($ty:ident, $spec:literal, $n:literal) => {
            seed += 1;
            duals_match_finite_differences::<_, $n, 1>(gaitspline_generated::$ty, seed);
        };
    }
    for_each_system!(check_narrow);
}

#[test]
fn each_type_lists_the_widths_the_registry_precompiles() {
    let mut listed: Vec<(&str, usize)> = Vec::new();
    macro_rules! collect {
        ($ty:ident, $n:literal, $m:literal) => {
            listed.push((gaitspline_generated::$ty.info().name, $m));
        };
    }
    for_each_precompiled!(collect);
    let mut declared: Vec<(&str, usize)> = Vec::new();
    macro_rules! declared {
        ($ty:ident, $spec:literal, $n:literal) => {
            declared.extend(
                <gaitspline_generated::$ty>::PRECOMPILED_LANES
                    .iter()
                    .map(|&m| ($spec, m)),
            );
        };
    }
    for_each_system!(declared);
    assert_eq!(listed, declared);
}

/// A scalar that claims to be `f64` (`LANES = 0`) without being it: the precompiled dispatch
/// reports it as a typed error rather than misreading its memory or panicking.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Impostor(f64);

macro_rules! impostor_ops {
    ($($tr:ident $f:ident $op:tt $tra:ident $fa:ident),*) => {$(
        impl core::ops::$tr for Impostor {
            type Output = Self;
            fn $f(self, o: Self) -> Self {
                Impostor(self.0 $op o.0)
            }
        }
        impl core::ops::$tra for Impostor {
            fn $fa(&mut self, o: Self) {
                *self = Impostor(self.0 $op o.0);
            }
        }
    )*};
}
impostor_ops!(Add add + AddAssign add_assign, Sub sub - SubAssign sub_assign, Mul mul * MulAssign mul_assign);
impl core::ops::Div for Impostor {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        Impostor(self.0 / o.0)
    }
}
impl core::ops::Neg for Impostor {
    type Output = Self;
    fn neg(self) -> Self {
        Impostor(-self.0)
    }
}
impl gaitspline_solver::Scalar for Impostor {
    const LANES: usize = 0;
    const ZERO: Self = Impostor(0.0);
    fn from_f64(x: f64) -> Self {
        Impostor(x)
    }
    fn re(self) -> f64 {
        self.0
    }
    fn sin(self) -> Self {
        Impostor(self.0.sin())
    }
    fn cos(self) -> Self {
        Impostor(self.0.cos())
    }
    fn sqrt(self) -> Self {
        Impostor(self.0.sqrt())
    }
    fn powi(self, n: i32) -> Self {
        Impostor(self.0.powi(n))
    }
    fn scale(self, c: f64) -> Self {
        Impostor(self.0 * c)
    }
}

#[test]
fn a_scalar_claiming_a_precompiled_width_it_lacks_is_a_typed_error() {
    let r = [Impostor(0.3), Impostor(-0.2)];
    let mut jet = GeometryJet::<Impostor, 2>::default();
    let e = ThreeLinkPerfect
        .eval(&r, Level::Effort, &mut jet)
        .unwrap_err();
    assert_eq!(e, gaitspline_solver::GeometryError::ScalarType { lanes: 0 });
    assert!(e.to_string().contains("0 derivative lanes"), "{e}");
}

/// The command line reaches every system behind a trait object (`gaitspline_solver::Erased`,
/// one solver instantiation per shape dimension): it must evaluate bit for bit what the type
/// itself does, in `f64`, in the precompiled width and at the full shooting widths (the chain
/// rule), at every level; and the same connection (bit for bit in `f64` and the precompiled
/// width; the emitted connection is generic code in every scalar, which the erased view reaches
/// by the chain rule in the other widths, so there up to rounding; checked at the splines' width,
/// which the finite-difference test instantiates anyway).
#[test]
fn the_erased_view_evaluates_bit_for_bit_what_the_system_does() {
    use gaitspline_solver::{Dual, Erased, Scalar};
    fn same_jets<S: Scalar, G: Geometry<N>, E: Geometry<N>, const N: usize>(
        sys: &G,
        erased: &E,
        r: [S; N],
    ) {
        for level in [
            Level::Metric,
            Level::Christoffel,
            Level::Curvature,
            Level::Induced,
            Level::Effort,
        ] {
            let (mut a, mut b) = (GeometryJet::default(), GeometryJet::default());
            let (x, y) = (sys.eval(&r, level, &mut a), erased.eval(&r, level, &mut b));
            assert_eq!(x, y, "{} at {level:?}", sys.info().name);
            assert_eq!(
                format!("{a:?}"),
                format!("{b:?}"),
                "{} at {level:?}",
                sys.info().name
            );
        }
    }
    fn connections<const N: usize, const K: usize>(
        name: &str,
        a: [[Dual<K>; N]; 3],
        b: [[Dual<K>; N]; 3],
        exact: bool,
    ) {
        for (x, y) in a.as_flattened().iter().zip(b.as_flattened()) {
            assert_eq!(x.re, y.re, "{name}: connection");
            for (p, q) in x.du.iter().zip(y.du) {
                let tol = if exact { 0.0 } else { 1e-14 * (1.0 + q.abs()) };
                assert!((p - q).abs() <= tol, "{name}: connection lanes {p} vs {q}");
            }
        }
    }
    fn seeded<const N: usize, const K: usize>(r: [f64; N]) -> [Dual<K>; N] {
        core::array::from_fn(|i| Dual {
            re: r[i],
            du: core::array::from_fn(|k| {
                if (i + k) % 3 == 0 {
                    1.0
                } else {
                    0.25 * k as f64 - 0.5
                }
            }),
        })
    }
    macro_rules! check {
        ($ty:ident, $n:literal, $m:literal) => {
            let sys = gaitspline_generated::$ty;
            let erased = Erased::<$n, $m>(&sys);
            let name = sys.info().name;
            assert_eq!(erased.info(), sys.info());
            let r: [f64; $n] = core::array::from_fn(|k| 0.45 - 0.3 * k as f64);
            same_jets(&sys, &erased, r);
            assert_eq!(sys.connection(&r), erased.connection(&r), "{name}");
            let (r1, r2, r3) = (
                seeded::<$n, $m>(r),
                seeded::<$n, { $n + 1 }>(r),
                seeded::<$n, { 2 * $n + 2 }>(r),
            );
            same_jets(&sys, &erased, r1);
            same_jets(&sys, &erased, r2);
            same_jets(&sys, &erased, r3);
            connections(name, sys.connection(&r1), erased.connection(&r1), true);
            connections(name, sys.connection(&r3), erased.connection(&r3), false);
        };
    }
    for_each_precompiled!(check);
}
