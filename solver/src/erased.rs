//! A geometry behind a trait object: one instantiation of the solver per shape dimension,
//! whatever the number of systems.
//!
//! [`Geometry`] has generic methods, so a command line that runs several swimmers of the same
//! shape dimension would compile the whole solver once per swimmer type. An emitted geometry,
//! though, is already compiled for `f64` and one dual width `J`, and serves every other width
//! from those by the chain rule ([`crate::eval_by_jacobian`]). [`CompiledGeometry`] is that
//! pair of entry points as an object-safe trait, and [`Erased`] turns a `&dyn` of it back
//! into a [`Geometry`] with the same branches the emitted code takes. So the solver is
//! instantiated once per `(N, J)`, for every swimmer of that dimension (emitted or interpreted),
//! and the geometry still runs its specialized code: one indirect call per evaluation.

use crate::chain_rule::{connection_by_jacobian, eval_by_jacobian};
use crate::dual::Dual;
use crate::geometry::{eval_precompiled, Geometry, GeometryError, GeometryJet, Level, SystemInfo};
use crate::scalar::Scalar;
use core::any::Any;

/// A geometry's evaluations in `f64` and in `Dual<J>`: the object-safe part of [`Geometry`].
///
/// Every [`Geometry`] implements it, for every `J`.
pub trait CompiledGeometry<const N: usize, const J: usize>: Sync {
    /// [`Geometry::info`].
    fn info(&self) -> SystemInfo<N>;
    /// [`Geometry::eval`] in `f64`.
    fn eval_f64(
        &self,
        r: &[f64; N],
        level: Level,
        jet: &mut GeometryJet<f64, N>,
    ) -> Result<(), GeometryError>;
    /// [`Geometry::eval`] in `Dual<J>`.
    fn eval_dual(
        &self,
        r: &[Dual<J>; N],
        level: Level,
        jet: &mut GeometryJet<Dual<J>, N>,
    ) -> Result<(), GeometryError>;
    /// [`Geometry::connection`] in `f64`.
    fn connection_f64(&self, r: &[f64; N]) -> [[f64; N]; 3];
    /// [`Geometry::connection`] in `Dual<J>`.
    fn connection_dual(&self, r: &[Dual<J>; N]) -> [[Dual<J>; N]; 3];
    /// Whether [`Self::eval_full`] is cheaper than `⌈N / J⌉` evaluations in `Dual<J>`: then
    /// [`Erased`] takes the shape Jacobian from it in one pass. `false` by default (an emitted
    /// geometry, whose `Dual<N>` is itself that chain rule).
    fn full_width(&self) -> bool {
        false
    }
    /// [`Geometry::eval`] in `Dual<N>`, one lane per shape coordinate; by default from `Dual<J>`
    /// and the chain rule.
    fn eval_full(
        &self,
        r: &[Dual<N>; N],
        level: Level,
        jet: &mut GeometryJet<Dual<N>, N>,
    ) -> Result<(), GeometryError> {
        eval_by_jacobian::<_, J, N>(r, level, jet, |x, l, o| self.eval_dual(x, l, o))
    }
}

impl<G: Geometry<N>, const N: usize, const J: usize> CompiledGeometry<N, J> for G {
    fn info(&self) -> SystemInfo<N> {
        Geometry::info(self)
    }
    fn eval_f64(
        &self,
        r: &[f64; N],
        level: Level,
        jet: &mut GeometryJet<f64, N>,
    ) -> Result<(), GeometryError> {
        self.eval(r, level, jet)
    }
    fn eval_dual(
        &self,
        r: &[Dual<J>; N],
        level: Level,
        jet: &mut GeometryJet<Dual<J>, N>,
    ) -> Result<(), GeometryError> {
        self.eval(r, level, jet)
    }
    fn connection_f64(&self, r: &[f64; N]) -> [[f64; N]; 3] {
        self.connection(r)
    }
    fn connection_dual(&self, r: &[Dual<J>; N]) -> [[Dual<J>; N]; 3] {
        self.connection(r)
    }
}

/// A [`CompiledGeometry`] seen as a [`Geometry`]: `f64` and `Dual<J>` call the compiled entry
/// points, every other dual width goes through the chain rule from `Dual<J>` (or from
/// `Dual<N>`, when [`CompiledGeometry::full_width`] says that is cheaper).
///
/// A scalar that is neither `f64` nor a dual number (its [`Scalar::LANES`] is
/// [`usize::MAX`]) has no compiled code behind the trait object and gets
/// [`GeometryError::ScalarType`]; so does a type that claims the lanes of `f64` or `Dual<J>`
/// without being it.
pub struct Erased<'a, const N: usize, const J: usize>(pub &'a dyn CompiledGeometry<N, J>);

impl<const N: usize, const J: usize> Clone for Erased<'_, N, J> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<const N: usize, const J: usize> Copy for Erased<'_, N, J> {}

impl<const N: usize, const J: usize> core::fmt::Debug for Erased<'_, N, J> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "Erased<{N}, {J}>({})", self.0.info().name)
    }
}

/// `x` as the concrete type `T` when `S` is `T` (`None` otherwise).
fn concrete<S: 'static, T: 'static>(x: &S) -> Option<&T> {
    (x as &dyn Any).downcast_ref::<T>()
}

impl<const N: usize, const J: usize> Geometry<N> for Erased<'_, N, J> {
    fn info(&self) -> SystemInfo<N> {
        self.0.info()
    }

    fn eval<S: Scalar>(
        &self,
        r: &[S; N],
        level: Level,
        jet: &mut GeometryJet<S, N>,
    ) -> Result<(), GeometryError> {
        // `None`: a scalar of the compiled width that is not the compiled type
        let done = if S::LANES == f64::LANES {
            eval_precompiled(r, level, jet, |x, l, o| self.0.eval_f64(x, l, o))
        } else if S::LANES == J {
            eval_precompiled(r, level, jet, |x, l, o| self.0.eval_dual(x, l, o))
        } else if S::LANES == usize::MAX {
            None
        } else if !self.0.full_width() {
            Some(eval_by_jacobian::<S, J, N>(r, level, jet, |x, l, o| {
                self.0.eval_dual(x, l, o)
            }))
        } else if S::LANES == N {
            eval_precompiled(r, level, jet, |x, l, o| self.0.eval_full(x, l, o))
        } else {
            Some(eval_by_jacobian::<S, N, N>(r, level, jet, |x, l, o| {
                self.0.eval_full(x, l, o)
            }))
        };
        done.unwrap_or(Err(GeometryError::ScalarType { lanes: S::LANES }))
    }

    /// The connection in `f64` or `Dual<J>` from the compiled code, in another dual width by
    /// the chain rule, and in any other scalar type from its real parts (such a type has no
    /// compiled code here, and the trait gives no way to report it).
    fn connection<S: Scalar>(&self, r: &[S; N]) -> [[S; N]; 3] {
        if S::LANES == f64::LANES {
            if let Some(x) = concrete::<_, [f64; N]>(r) {
                let a = self.0.connection_f64(x);
                return a.map(|row| row.map(S::from_f64));
            }
        } else if S::LANES == J {
            if let Some(x) = concrete::<_, [Dual<J>; N]>(r) {
                let a = self.0.connection_dual(x);
                if let Some(a) = concrete::<_, [[S; N]; 3]>(&a) {
                    return *a;
                }
            }
        } else if S::LANES != usize::MAX {
            return connection_by_jacobian::<S, J, N>(r, |x| self.0.connection_dual(x));
        }
        let x = r.map(|v| v.re());
        self.0.connection_f64(&x).map(|row| row.map(S::from_f64))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testgeom::{ClosedForm, Sphere};

    fn seeded<const K: usize>(r: [f64; 2]) -> [Dual<K>; 2] {
        core::array::from_fn(|i| Dual {
            re: r[i],
            du: core::array::from_fn(|k| ((i + 1) * (k + 2)) as f64 * 0.1 - 0.3),
        })
    }

    /// The erased view evaluates exactly what the geometry itself does, in `f64`, in its
    /// compiled width and in wider and narrower ones, at every level.
    fn same_as_direct<G: Geometry<2>>(geom: &G) {
        let erased = Erased::<2, 2>(geom);
        let r = [0.35, -0.8];
        for level in [
            Level::Metric,
            Level::Christoffel,
            Level::Curvature,
            Level::Effort,
        ] {
            let (mut a, mut b) = (GeometryJet::default(), GeometryJet::default());
            geom.eval(&r, level, &mut a).unwrap();
            erased.eval(&r, level, &mut b).unwrap();
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "f64 at {level:?}");
            check_width::<_, 1>(geom, &erased, r, level);
            check_width::<_, 2>(geom, &erased, r, level);
            check_width::<_, 6>(geom, &erased, r, level);
        }
        assert_eq!(erased.connection(&r), geom.connection(&r));
        let rd = seeded::<5>(r);
        let (a, b) = (erased.connection(&rd), geom.connection(&rd));
        for (x, y) in a.as_flattened().iter().zip(b.as_flattened()) {
            assert!((x.re - y.re).abs() < 1e-15);
            for (p, q) in x.du.iter().zip(y.du) {
                assert!((p - q).abs() < 1e-13 * (1.0 + q.abs()), "{p} vs {q}");
            }
        }
    }

    fn check_width<G: Geometry<2>, const K: usize>(
        geom: &G,
        erased: &Erased<'_, 2, 2>,
        r: [f64; 2],
        level: Level,
    ) {
        let x = seeded::<K>(r);
        let (mut a, mut b) = (GeometryJet::default(), GeometryJet::default());
        geom.eval(&x, level, &mut a).unwrap();
        erased.eval(&x, level, &mut b).unwrap();
        let flat = |j: &GeometryJet<Dual<K>, 2>| {
            let mut v: Vec<Dual<K>> = j.g.as_flattened().to_vec();
            v.extend(j.christoffel.as_flattened().as_flattened());
            if level.has_curvature() {
                v.extend(j.riemann.as_flattened().as_flattened().as_flattened());
            }
            v
        };
        for (p, q) in flat(&a).iter().zip(flat(&b)) {
            assert!((p.re - q.re).abs() <= 1e-14 * (1.0 + q.re.abs()));
            for (u, w) in p.du.iter().zip(q.du) {
                assert!(
                    (u - w).abs() <= 1e-12 * (1.0 + w.abs()),
                    "Dual<{K}> at {level:?}: {u} vs {w}"
                );
            }
        }
    }

    #[test]
    fn the_erased_view_evaluates_what_the_geometry_does() {
        same_as_direct(&Sphere);
        same_as_direct(&ClosedForm);
    }

    /// A geometry whose full-width evaluation is its own (as the run-time tapes'): [`Erased`]
    /// takes the shape Jacobian from it in one pass (counted), where its compiled width `J = 1`
    /// would take two, and gives what the geometry itself does up to rounding.
    struct Full<'a, G> {
        geom: &'a G,
        full_passes: core::sync::atomic::AtomicUsize,
    }

    impl<G: Geometry<2>> CompiledGeometry<2, 1> for Full<'_, G> {
        fn info(&self) -> SystemInfo<2> {
            self.geom.info()
        }
        fn eval_f64(
            &self,
            r: &[f64; 2],
            level: Level,
            jet: &mut GeometryJet<f64, 2>,
        ) -> Result<(), GeometryError> {
            self.geom.eval(r, level, jet)
        }
        fn eval_dual(
            &self,
            _: &[Dual<1>; 2],
            _: Level,
            _: &mut GeometryJet<Dual<1>, 2>,
        ) -> Result<(), GeometryError> {
            Err(GeometryError::ScalarType { lanes: 1 })
        }
        fn connection_f64(&self, r: &[f64; 2]) -> [[f64; 2]; 3] {
            self.geom.connection(r)
        }
        fn connection_dual(&self, r: &[Dual<1>; 2]) -> [[Dual<1>; 2]; 3] {
            self.geom.connection(r)
        }
        fn full_width(&self) -> bool {
            true
        }
        fn eval_full(
            &self,
            r: &[Dual<2>; 2],
            level: Level,
            jet: &mut GeometryJet<Dual<2>, 2>,
        ) -> Result<(), GeometryError> {
            self.full_passes
                .fetch_add(1, core::sync::atomic::Ordering::Relaxed);
            self.geom.eval(r, level, jet)
        }
    }

    #[test]
    fn a_full_width_evaluation_serves_the_other_widths_in_one_pass() {
        use core::sync::atomic::Ordering::Relaxed;
        let full = Full {
            geom: &ClosedForm,
            full_passes: 0.into(),
        };
        let erased = Erased::<2, 1>(&full);
        let r = seeded::<6>([0.35, -0.8]);
        let (mut a, mut b) = (GeometryJet::default(), GeometryJet::default());
        ClosedForm.eval(&r, Level::Curvature, &mut a).unwrap();
        erased.eval(&r, Level::Curvature, &mut b).unwrap();
        assert_eq!(full.full_passes.load(Relaxed), 1, "one pass in Dual<N>");
        for (p, q) in a
            .riemann
            .as_flattened()
            .as_flattened()
            .as_flattened()
            .iter()
            .zip(b.riemann.as_flattened().as_flattened().as_flattened())
        {
            assert_eq!(p.re, q.re);
            for (u, w) in p.du.iter().zip(q.du) {
                assert!((u - w).abs() <= 1e-12 * (1.0 + w.abs()), "{u} vs {w}");
            }
        }
        // Dual<N> itself is the full evaluation, not a chain rule from it
        let rn = seeded::<2>([0.35, -0.8]);
        let (mut c, mut d) = (GeometryJet::default(), GeometryJet::default());
        ClosedForm.eval(&rn, Level::Curvature, &mut c).unwrap();
        erased.eval(&rn, Level::Curvature, &mut d).unwrap();
        assert_eq!(full.full_passes.load(Relaxed), 2);
        assert_eq!(format!("{c:?}"), format!("{d:?}"));
    }

    /// A scalar that is neither `f64` nor a dual has no compiled code behind the trait object.
    #[test]
    fn other_scalars_are_refused() {
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        struct Plain(f64);
        macro_rules! op {
            ($tr:ident, $f:ident, $o:tt, $tra:ident, $fa:ident) => {
                impl core::ops::$tr for Plain {
                    type Output = Plain;
                    fn $f(self, o: Plain) -> Plain {
                        Plain(self.0 $o o.0)
                    }
                }
                impl core::ops::$tra for Plain {
                    fn $fa(&mut self, o: Plain) {
                        self.0 = self.0 $o o.0;
                    }
                }
            };
        }
        op!(Add, add, +, AddAssign, add_assign);
        op!(Sub, sub, -, SubAssign, sub_assign);
        op!(Mul, mul, *, MulAssign, mul_assign);
        impl core::ops::Div for Plain {
            type Output = Plain;
            fn div(self, o: Plain) -> Plain {
                Plain(self.0 / o.0)
            }
        }
        impl core::ops::Neg for Plain {
            type Output = Plain;
            fn neg(self) -> Plain {
                Plain(-self.0)
            }
        }
        impl Scalar for Plain {
            const ZERO: Self = Plain(0.0);
            fn from_f64(x: f64) -> Self {
                Plain(x)
            }
            fn re(self) -> f64 {
                self.0
            }
            fn sin(self) -> Self {
                Plain(self.0.sin())
            }
            fn cos(self) -> Self {
                Plain(self.0.cos())
            }
            fn sqrt(self) -> Self {
                Plain(self.0.sqrt())
            }
            fn powi(self, n: i32) -> Self {
                Plain(self.0.powi(n))
            }
            fn scale(self, c: f64) -> Self {
                Plain(self.0 * c)
            }
        }
        let erased = Erased::<2, 2>(&Sphere);
        let mut jet = GeometryJet::<Plain, 2>::default();
        let err = erased
            .eval(&[Plain(0.3), Plain(0.2)], Level::Metric, &mut jet)
            .unwrap_err();
        assert!(
            matches!(err, GeometryError::ScalarType { lanes: usize::MAX }),
            "{err}"
        );
    }
}
