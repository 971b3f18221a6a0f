//! `gaitspline::swimmer!` and the committed `gaitspline-generated` crate run the same front end
//! on the same spec, so their types must agree bit for bit: on every field of the jet, at every
//! level, for `f64` and for dual numbers, and on the local connection.

use gaitspline::solver::{Dual, Geometry, GeometryJet, Level, Scalar};
use proptest::prelude::*;

gaitspline::swimmer!("specs/three_link_perfect.toml");

const N: usize = 2;

/// Every number of a jet, as bits (value and, for duals, derivatives).
fn bits<S: Scalar + Copy>(jet: &GeometryJet<S, N>, parts: impl Fn(S) -> Vec<f64>) -> Vec<u64> {
    let mut v = Vec::new();
    let mut push = |x: &S| v.extend(parts(*x).into_iter().map(f64::to_bits));
    jet.g.as_flattened().iter().for_each(&mut push);
    jet.g_inv.as_flattened().iter().for_each(&mut push);
    jet.christoffel
        .as_flattened()
        .as_flattened()
        .iter()
        .for_each(&mut push);
    jet.riemann
        .as_flattened()
        .as_flattened()
        .as_flattened()
        .iter()
        .for_each(&mut push);
    jet.h_inv.as_flattened().iter().for_each(&mut push);
    jet.nabla_h_inv
        .as_flattened()
        .as_flattened()
        .iter()
        .for_each(&mut push);
    v
}

fn dual_parts(x: Dual<N>) -> Vec<f64> {
    let mut v = vec![x.re];
    v.extend(x.du);
    v
}

const LEVELS: [Level; 4] = [
    Level::Metric,
    Level::Christoffel,
    Level::Curvature,
    Level::Effort,
];

#[test]
fn info_is_identical() {
    assert_eq!(
        ThreeLinkPerfect.info(),
        gaitspline::generated::ThreeLinkPerfect.info()
    );
    assert_eq!(ThreeLinkPerfect.info().name, "three_link_perfect");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn macro_and_generated_agree_bit_for_bit(a in -2.5f64..2.5, b in -2.5f64..2.5) {
        let r = [a, b];
        for level in LEVELS {
            let mut m = GeometryJet::<f64, N>::default();
            let mut g = GeometryJet::<f64, N>::default();
            let rm = ThreeLinkPerfect.eval(&r, level, &mut m);
            let rg = gaitspline::generated::ThreeLinkPerfect.eval(&r, level, &mut g);
            prop_assert_eq!(rm, rg);
            prop_assert_eq!(bits(&m, |x| vec![x]), bits(&g, |x| vec![x]), "level {:?}", level);
        }
        let rd = [Dual::<N>::variable(a, 0), Dual::<N>::variable(b, 1)];
        let mut m = GeometryJet::<Dual<N>, N>::default();
        let mut g = GeometryJet::<Dual<N>, N>::default();
        let rm = ThreeLinkPerfect.eval(&rd, Level::Effort, &mut m);
        let rg = gaitspline::generated::ThreeLinkPerfect.eval(&rd, Level::Effort, &mut g);
        prop_assert_eq!(rm, rg);
        prop_assert_eq!(bits(&m, dual_parts), bits(&g, dual_parts));

        let am = ThreeLinkPerfect.connection(&r);
        let ag = gaitspline::generated::ThreeLinkPerfect.connection(&r);
        let flat = |a: [[f64; N]; 3]| a.as_flattened().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        prop_assert_eq!(flat(am), flat(ag));
    }
}

#[test]
fn the_metric_is_not_trivially_equal() {
    // Guard against a comparison of two all-zero jets: the metric must vary with the shape.
    let mut a = GeometryJet::<f64, N>::default();
    let mut b = GeometryJet::<f64, N>::default();
    ThreeLinkPerfect
        .eval(&[0.0, 0.0], Level::Effort, &mut a)
        .expect("evaluates at the straight shape");
    ThreeLinkPerfect
        .eval(&[1.0, -0.5], Level::Effort, &mut b)
        .expect("evaluates at a bent shape");
    assert!(a.g[0][0] > 0.0 && a.g[1][1] > 0.0);
    assert_ne!(a.g[0][1].to_bits(), b.g[0][1].to_bits());
    assert!(b
        .christoffel
        .as_flattened()
        .as_flattened()
        .iter()
        .any(|x| *x != 0.0));
}
