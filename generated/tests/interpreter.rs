//! The emitted code equals the tape interpreter (the CAS oracle) at random shapes, for every
//! bundled system and every quantity, including the local connection.
//!
//! Hand-written (not generated): it checks the `@generated` code in `../src`, which only
//! `cargo run -p gaitspline-codegen --bin regen` writes.

mod support;
use gaitspline_codegen::geometry::{Field, Level as CasLevel};
use gaitspline_generated::*;
use gaitspline_solver::{Geometry, GeometryJet, Level};
use support::*;

const SHAPES: usize = 24;

fn check<G: Geometry<N>, const N: usize>(sys: G, spec: &str) {
    let d = derive(spec);
    let mut rng = Lcg(0x5eed ^ N as u64);
    let mut worst = [0.0f64; 7];
    for _ in 0..SHAPES {
        let r: [f64; N] = rng.shape(-2.0, 2.0);
        let mut jet = GeometryJet::<f64, N>::default();
        sys.eval(&r, Level::Effort, &mut jet).expect("emitted eval");
        let store = d
            .geometry
            .interpret(&r, CasLevel::Effort)
            .expect("interpreter");
        let ours = flat(&jet);
        let oracle = [
            Field::G,
            Field::GInv,
            Field::Christoffel,
            Field::Riemann,
            Field::HInv,
            Field::NablaHInv,
        ]
        .map(|f| store.field(f).to_vec());
        for k in 0..6 {
            worst[k] = worst[k].max(rel_err(&ours[k], &oracle[k]));
        }
        let a = sys.connection(&r);
        let a: Vec<f64> = a.iter().flatten().copied().collect();
        let a_oracle = d.geometry.interpret_connection(&r).expect("interpreter");
        worst[6] = worst[6].max(rel_err(&a, &a_oracle));
    }
    for (k, w) in worst.iter().enumerate() {
        let name = FIELDS.get(k).copied().unwrap_or("connection");
        assert!(
            *w <= 1e-13,
            "{spec}: {name} differs from the interpreter by {w:e} (relative)"
        );
    }
}

macro_rules! test_system {
    ($ty:ident, $spec:literal, $n:literal) => {
        #[allow(non_snake_case)]
        mod $ty {
            #[test]
            fn emitted_code_equals_the_interpreter() {
                super::check(super::$ty, $spec);
            }
        }
    };
}
for_each_system!(test_system);
