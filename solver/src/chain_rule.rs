//! A geometry evaluation in any dual width from one compiled width: the shape Jacobian, then
//! the chain rule; or, for a scalar with fewer lanes than the shape has coordinates, its own
//! directions seeded directly.
//!
//! Every entry of a [`GeometryJet`] is a function of the shape `r` alone, so its derivative
//! lanes in any seeding are `Σᵢ ∂entry/∂rᵢ · ∂rᵢ`. The `N` columns `∂entry/∂rᵢ` come from
//! `⌈N / M⌉` evaluations in `Dual<M>` seeded with the shape's coordinate directions; the lanes
//! of the caller's scalar are then one small contraction per entry ([`Scalar::compose`]). An
//! emitted geometry is thus compiled for `f64` and one dual type, and serves a shooting
//! Jacobian of any width in a single pass: the lanes beyond the shape's `N` cost a contraction,
//! not a wider evaluation of the whole straight-line code.
//!
//! A scalar with `K < N` lanes needs only `K` directional derivatives, not the whole Jacobian:
//! when its lanes are plain numbers ([`Scalar::lanes`]) and `⌈K / M⌉ < ⌈N / M⌉`, each chunk of
//! `M` of its lanes is seeded as the `Dual<M>` lanes themselves (forward mode along the
//! caller's directions), and the results are its lanes. A `Dual<1>` on a five-link swimmer
//! (`N = 4`, `M = 2`) is then one evaluation instead of two.

use crate::dual::Dual;
use crate::geometry::{GeometryError, GeometryJet, Level};
use crate::scalar::Scalar;

/// `Geometry::eval` in the scalar `S` through `f`, the evaluation in `Dual<M>`:
/// `⌈N / M⌉` shape-seeded evaluations, then [`Scalar::compose`] per filled entry. Entries above
/// `level` are left untouched, as by `Geometry::eval`. What an emitted geometry's
/// `Geometry::eval` calls for a dual width it was not compiled for.
///
/// The values are those of `f` (bit for bit the `f64` values); the lanes equal a direct
/// `Dual<K>` evaluation's up to rounding.
///
/// # Errors
/// The first error of `f`.
pub fn eval_by_jacobian<S: Scalar, const M: usize, const N: usize>(
    r: &[S; N],
    level: Level,
    jet: &mut GeometryJet<S, N>,
    mut f: impl FnMut(&[Dual<M>; N], Level, &mut GeometryJet<Dual<M>, N>) -> Result<(), GeometryError>,
) -> Result<(), GeometryError> {
    let mut part = GeometryJet::<Dual<M>, N>::default();
    if by_directions::<S, M, N>(r) {
        return by_lane_chunks(r, |seeded, lanes| {
            f(seeded, level, &mut part)?;
            zip_filled(level, &part, jet, |p, q| lanes.scatter(p, q));
            Ok(())
        });
    }
    by_chunks(r, |seeded, chunk| {
        f(seeded, level, &mut part)?;
        zip_filled(level, &part, jet, |p, q| chunk.contract(p, q));
        Ok(())
    })
}

/// [`crate::Geometry::connection`] in the scalar `S` through `f`, the connection in `Dual<M>`,
/// the same way as [`eval_by_jacobian`] does the jet.
pub fn connection_by_jacobian<S: Scalar, const M: usize, const N: usize>(
    r: &[S; N],
    mut f: impl FnMut(&[Dual<M>; N]) -> [[Dual<M>; N]; 3],
) -> [[S; N]; 3] {
    let mut out = [[S::zero(); N]; 3];
    if by_directions::<S, M, N>(r) {
        let done: Result<(), GeometryError> = by_lane_chunks(r, |seeded, lanes| {
            let part = f(seeded);
            for (p, q) in part.as_flattened().iter().zip(out.as_flattened_mut()) {
                lanes.scatter(p, q);
            }
            Ok(())
        });
        debug_assert!(done.is_ok());
        return out;
    }
    let done: Result<(), GeometryError> = by_chunks(r, |seeded, chunk| {
        let part = f(seeded);
        for (p, q) in part.as_flattened().iter().zip(out.as_flattened_mut()) {
            chunk.contract(p, q);
        }
        Ok(())
    });
    debug_assert!(done.is_ok());
    out
}

/// The shape coordinates `first..end` of `xs`, seeded as lanes `0..end - first` of `Dual<M>`.
struct Chunk<'a, S> {
    first: usize,
    xs: &'a [S],
}

impl<S: Scalar> Chunk<'_, S> {
    /// Add this chunk's part of the chain rule for one entry `p` to `q` (the value too, in the
    /// first chunk).
    #[inline]
    fn contract<const M: usize>(&self, p: &Dual<M>, q: &mut S) {
        let grad = &p.du[..self.xs.len()];
        if self.first == 0 {
            *q = S::compose(p.re, grad, self.xs);
        } else {
            *q += S::compose(0.0, grad, self.xs);
        }
    }
}

/// Call `body` once per chunk of `M` shape coordinates, with the shape seeded in that chunk's
/// coordinate directions.
fn by_chunks<S: Scalar, const M: usize, const N: usize>(
    r: &[S; N],
    mut body: impl FnMut(&[Dual<M>; N], Chunk<'_, S>) -> Result<(), GeometryError>,
) -> Result<(), GeometryError> {
    let width = M.max(1);
    let mut first = 0;
    while first < N {
        // shape coordinate j is lane j − first of this chunk (a constant outside 0..M)
        let seeded: [Dual<M>; N] = core::array::from_fn(|j| {
            Dual::variable(r[j].re(), j.checked_sub(first).unwrap_or(usize::MAX))
        });
        let end = (first + width).min(N);
        body(
            &seeded,
            Chunk {
                first,
                xs: &r[first..end],
            },
        )?;
        first = end;
    }
    Ok(())
}

/// Whether `S`'s own `K` lanes take fewer `Dual<M>` evaluations than the shape's `N`
/// coordinate directions, and can be read as plain numbers.
fn by_directions<S: Scalar, const M: usize, const N: usize>(r: &[S; N]) -> bool {
    let width = M.max(1);
    let k = S::LANES;
    k < N
        && k.div_ceil(width) < N.div_ceil(width)
        && r.iter().all(|x| x.lanes().is_some_and(|l| l.len() == k))
}

/// The caller's lanes `first..end`, seeded as lanes `0..end - first` of `Dual<M>`.
struct LaneChunk {
    first: usize,
    end: usize,
}

impl LaneChunk {
    /// Write this chunk's lanes of `p` into `q` (and the value, in the first chunk).
    #[inline]
    fn scatter<S: Scalar, const M: usize>(&self, p: &Dual<M>, q: &mut S) {
        if self.first == 0 {
            *q = S::from_f64(p.re);
        }
        if let Some(lanes) = q.lanes_mut() {
            for (dst, &src) in lanes
                .iter_mut()
                .skip(self.first)
                .take(self.end - self.first)
                .zip(&p.du)
            {
                *dst = src;
            }
        }
    }
}

/// Call `body` once per chunk of `M` of `S`'s lanes, with the shape seeded along them (only
/// when [`by_directions`] holds, so every coordinate has its lanes).
fn by_lane_chunks<S: Scalar, const M: usize, const N: usize>(
    r: &[S; N],
    mut body: impl FnMut(&[Dual<M>; N], LaneChunk) -> Result<(), GeometryError>,
) -> Result<(), GeometryError> {
    let width = M.max(1);
    let k = S::LANES;
    let mut first = 0;
    loop {
        let end = (first + width).min(k);
        let seeded: [Dual<M>; N] = core::array::from_fn(|j| {
            let lanes = r[j].lanes().unwrap_or(&[]);
            Dual {
                re: r[j].re(),
                du: core::array::from_fn(|l| {
                    lanes
                        .get(first + l)
                        .filter(|_| first + l < end)
                        .copied()
                        .unwrap_or(0.0)
                }),
            }
        });
        body(&seeded, LaneChunk { first, end })?;
        first = end;
        if first >= k {
            return Ok(());
        }
    }
}

/// Apply `f` to the pairs of entries that `level` fills, in `a` and `b`.
fn zip_filled<A, B, const N: usize>(
    level: Level,
    a: &GeometryJet<A, N>,
    b: &mut GeometryJet<B, N>,
    mut f: impl FnMut(&A, &mut B),
) {
    let mut pair = |x: &[A], y: &mut [B]| {
        for (p, q) in x.iter().zip(y) {
            f(p, q);
        }
    };
    pair(a.g.as_flattened(), b.g.as_flattened_mut());
    pair(a.g_inv.as_flattened(), b.g_inv.as_flattened_mut());
    if level.has_christoffel() {
        pair(
            a.christoffel.as_flattened().as_flattened(),
            b.christoffel.as_flattened_mut().as_flattened_mut(),
        );
    }
    if level.has_curvature() {
        pair(
            a.riemann.as_flattened().as_flattened().as_flattened(),
            b.riemann
                .as_flattened_mut()
                .as_flattened_mut()
                .as_flattened_mut(),
        );
    }
    if level.has_induced() {
        pair(a.h_inv.as_flattened(), b.h_inv.as_flattened_mut());
        pair(
            a.nabla_h_inv.as_flattened().as_flattened(),
            b.nabla_h_inv.as_flattened_mut().as_flattened_mut(),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Geometry;
    use crate::testgeom::{ClosedForm, Sphere};

    /// Every level.
    const LEVELS: [Level; 5] = [
        Level::Metric,
        Level::Christoffel,
        Level::Curvature,
        Level::Induced,
        Level::Effort,
    ];

    fn close(a: &GeometryJet<Dual<5>, 2>, b: &GeometryJet<Dual<5>, 2>, level: Level) -> f64 {
        let mut worst = 0.0_f64;
        zip_filled(level, a, &mut b.clone(), |p, q| {
            assert_eq!(p.re, q.re, "values differ");
            for (x, y) in p.du.iter().zip(q.du) {
                worst = worst.max((x - y).abs() / (1.0 + y.abs()));
            }
        });
        worst
    }

    /// Every width's chunks give the lanes of a direct evaluation, at every level, with
    /// seeds that mix the shape directions.
    #[test]
    fn matches_a_direct_evaluation_at_every_level() {
        matches_direct(&Sphere);
        matches_direct(&ClosedForm);
    }

    fn matches_direct<G: Geometry<2>>(geom: &G) {
        let r: [Dual<5>; 2] = [
            Dual {
                re: 0.4,
                du: [1.0, -0.5, 0.0, 2.0, 0.3],
            },
            Dual {
                re: -0.9,
                du: [0.25, 1.0, -3.0, 0.0, 0.7],
            },
        ];
        for level in LEVELS {
            let mut direct = GeometryJet::default();
            geom.eval(&r, level, &mut direct).unwrap();
            for (label, got) in [
                ("Dual<1>", {
                    let mut j = GeometryJet::default();
                    eval_by_jacobian::<_, 1, 2>(&r, level, &mut j, |x, l, o| geom.eval(x, l, o))
                        .unwrap();
                    j
                }),
                ("Dual<2>", {
                    let mut j = GeometryJet::default();
                    eval_by_jacobian::<_, 2, 2>(&r, level, &mut j, |x, l, o| geom.eval(x, l, o))
                        .unwrap();
                    j
                }),
                ("Dual<3>", {
                    let mut j = GeometryJet::default();
                    eval_by_jacobian::<_, 3, 2>(&r, level, &mut j, |x, l, o| geom.eval(x, l, o))
                        .unwrap();
                    j
                }),
            ] {
                let err = close(&got, &direct, level);
                assert!(
                    err < 1e-14,
                    "{} {label} at {level:?}: {err:e}",
                    geom.info().name
                );
            }
        }
    }

    /// A scalar with fewer lanes than the shape has coordinates is seeded along its own
    /// directions: one `Dual<1>` evaluation for a `Dual<1>` on a 2-D shape, not two, with the
    /// lanes of a direct evaluation; a width that covers the shape still takes the Jacobian.
    #[test]
    fn narrow_scalars_are_seeded_along_their_own_directions() {
        narrow_matches_direct(&Sphere);
        narrow_matches_direct(&ClosedForm);
        // Dual<2> on a 2-D shape in Dual<1> chunks: the Jacobian's two columns, as before.
        let r = [
            Dual {
                re: 0.4,
                du: [1.0, 0.5],
            },
            Dual {
                re: -0.9,
                du: [0.0, 2.0],
            },
        ];
        let mut calls = 0;
        let mut jet = GeometryJet::default();
        eval_by_jacobian::<_, 1, 2>(&r, Level::Curvature, &mut jet, |x, l, o| {
            calls += 1;
            Sphere.eval(x, l, o)
        })
        .unwrap();
        assert_eq!(calls, 2);
    }

    fn narrow_matches_direct<G: Geometry<2>>(geom: &G) {
        let r = [
            Dual { re: 0.4, du: [0.7] },
            Dual {
                re: -0.9,
                du: [-1.3],
            },
        ];
        for level in LEVELS {
            let mut direct = GeometryJet::default();
            geom.eval(&r, level, &mut direct).unwrap();
            let mut calls = 0;
            let mut got = GeometryJet::default();
            eval_by_jacobian::<_, 1, 2>(&r, level, &mut got, |x, l, o| {
                calls += 1;
                geom.eval(x, l, o)
            })
            .unwrap();
            assert_eq!(calls, 1, "{level:?}");
            // seeded along the caller's own direction, the evaluation is the direct one
            zip_filled(level, &got, &mut direct.clone(), |p, q| {
                assert_eq!(p, q, "{} at {level:?}", geom.info().name);
            });
        }
    }

    /// A connection with every entry a function of both coordinates.
    fn connection<S: Scalar>(x: &[S; 2]) -> [[S; 2]; 3] {
        let [a, b] = *x;
        [
            [a * b, a.sin()],
            [b * b, a.scale(3.0)],
            [b.cos(), a * a * b],
        ]
    }

    /// The connection takes the same route: one evaluation along the caller's direction.
    #[test]
    fn narrow_connection_is_seeded_along_its_own_direction() {
        let r = [
            Dual { re: 0.4, du: [0.7] },
            Dual {
                re: -0.9,
                du: [-1.3],
            },
        ];
        let mut calls = 0;
        let got = connection_by_jacobian::<_, 1, 2>(&r, |x| {
            calls += 1;
            connection(x)
        });
        assert_eq!(calls, 1);
        assert_eq!(got, connection(&r));
        // a wider scalar still composes from the Jacobian's two columns, to rounding
        let w = [
            Dual {
                re: 0.4,
                du: [1.0, 0.5, -2.0],
            },
            Dual {
                re: -0.9,
                du: [0.0, 2.0, 0.25],
            },
        ];
        let mut calls = 0;
        let got = connection_by_jacobian::<_, 1, 2>(&w, |x| {
            calls += 1;
            connection(x)
        });
        assert_eq!(calls, 2);
        for (p, q) in got.as_flattened().iter().zip(connection(&w).as_flattened()) {
            assert_eq!(p.re, q.re);
            for (x, y) in p.du.iter().zip(q.du) {
                assert!((x - y).abs() < 1e-14 * (1.0 + y.abs()), "{x} vs {y}");
            }
        }
    }

    /// Entries above the level are left as they were.
    #[test]
    fn leaves_entries_above_the_level() {
        let r = [Dual::<3>::variable(0.4, 0), Dual::variable(0.2, 2)];
        let mut jet = GeometryJet::default();
        jet.riemann[0][1][0][1] = Dual::constant(7.0);
        eval_by_jacobian::<_, 2, 2>(&r, Level::Christoffel, &mut jet, |x, l, o| {
            Sphere.eval(x, l, o)
        })
        .unwrap();
        assert_eq!(jet.riemann[0][1][0][1], Dual::constant(7.0));
        assert!(jet
            .christoffel
            .as_flattened()
            .as_flattened()
            .iter()
            .any(|c| c.re != 0.0));
    }

    /// The evaluation's error is passed on.
    #[test]
    fn passes_errors_on() {
        let r = [Dual::<4>::variable(f64::NAN, 0), Dual::variable(0.2, 1)];
        let mut jet = GeometryJet::default();
        let direct = Sphere.eval(&r, Level::Metric, &mut jet);
        let chunked = eval_by_jacobian::<_, 2, 2>(&r, Level::Metric, &mut jet, |x, l, o| {
            Sphere.eval(x, l, o)
        });
        assert!(direct.is_err());
        assert_eq!(chunked, direct);
    }
}
