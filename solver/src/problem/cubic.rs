//! (P2) Riemannian cubics (acceleration-optimal transitions), `docs/splines.md` §2:
//!
//! ```text
//! ẋᵏ = vᵏ,  v̇ᵏ = aᵏ − Γᵏᵢⱼ vⁱ vʲ,  ȧᵏ = jᵏ − Γᵏᵢⱼ vⁱ aʲ,
//! j̇ᵏ = −R_ijlᵏ aⁱ vʲ vˡ − Γᵏᵢⱼ vⁱ jʲ,   J̇ = g(a, a)
//! ```
//!
//! State `[x, v, a, j, q]` with `q[0] = J`, in rescaled time τ (see the [module docs](super)).

use super::{christoffel_contract, inner, RhsFlags};
use crate::dual::Dual;
use crate::geometry::{Geometry, GeometryError, GeometryJet, Level};
use crate::scalar::Scalar;

/// Number of state blocks.
pub const BLOCKS: usize = 5;
/// The cubic's state `[x, v, a, j, q]`.
pub type State<S, const N: usize> = [[S; N]; BLOCKS];
/// The geometry level the right-hand side needs.
pub const LEVEL: Level = Level::Curvature;

/// The control of a bounded cubic (docs/splines.md §6.2): the state's `a` (the unbounded
/// optimal covariant acceleration) projected onto the metric ball `g(u, u) ≤ A²`,
/// `u = a · min(1, A/|a|_g)`.
#[inline]
pub fn bounded_acceleration<S: Scalar, const N: usize>(
    jet: &GeometryJet<S, N>,
    a: &[S; N],
    limit: f64,
) -> [S; N] {
    let n2 = inner(&jet.g, a, a);
    if n2.re() <= limit * limit {
        return *a;
    }
    // A / |a|_g
    let shrink = n2.sqrt().f64_div(limit);
    a.map(|x| x * shrink)
}

/// `dy/dτ = T f(y)`; `flags` selects a deliberately wrong equation (tests only).
///
/// With `bound = Some(A)` the covariant acceleration is bounded in the metric's norm,
/// `g(u, u) ≤ A²` (docs/splines.md §6.2): the control is `u` of [`bounded_acceleration`], so
/// `v̇ = u − Γ(v, v)` and `J̇ = g(u, u)`, while `a` and `j` follow the unbounded equations (the
/// constraint's multiplier cancels the envelope term of the radial projection). `None` is the
/// unbounded cubic, on today's code path.
///
/// # Errors
/// Whatever the geometry reports at the current shape.
#[inline]
pub fn rhs<G: Geometry<N>, S: Scalar, const N: usize>(
    geom: &G,
    t_scale: S,
    flags: RhsFlags,
    bound: Option<f64>,
    y: &State<S, N>,
    dy: &mut State<S, N>,
    jet: &mut GeometryJet<S, N>,
) -> Result<(), GeometryError> {
    let [x, v, a, j, _] = y;
    geom.eval(x, LEVEL, jet)?;
    let gvv = christoffel_contract(&jet.christoffel, v, v);
    let gva = christoffel_contract(&jet.christoffel, v, a);
    let gvj = christoffel_contract(&jet.christoffel, v, j);
    let sign = if flags.flip_curvature { 1.0 } else { -1.0 };
    for k in 0..N {
        // R_ijl^k a^i v^j v^l
        let mut rav = S::zero();
        for (i, ri) in jet.riemann[k].iter().enumerate() {
            let mut s = S::zero();
            for (jj, rij) in ri.iter().enumerate() {
                let mut t = S::zero();
                for (l, r) in rij.iter().enumerate() {
                    t += *r * v[l];
                }
                s += t * v[jj];
            }
            rav += s * a[i];
        }
        dy[0][k] = t_scale * v[k];
        dy[1][k] = t_scale * (a[k] - gvv[k]);
        dy[2][k] = t_scale * (j[k] - gva[k]);
        dy[3][k] = t_scale * (rav.scale(sign) - gvj[k]);
        dy[4][k] = S::zero();
    }
    let Some(limit) = bound else {
        if N > 0 {
            dy[4][0] = t_scale * inner(&jet.g, a, a);
        }
        return Ok(());
    };
    // the state's a is the unbounded optimal acceleration; only the shape's acceleration and
    // the cost see the projected control u (the costate equations are unchanged: docs/splines.md
    // §6.2, the constraint's multiplier cancels the envelope term of the radial projection)
    let u = bounded_acceleration(jet, a, limit);
    for k in 0..N {
        dy[1][k] += t_scale * (u[k] - a[k]);
    }
    if N > 0 {
        dy[4][0] = t_scale * inner(&jet.g, &u, &u);
    }
    Ok(())
}

/// The conserved quantity `H = g(j, v) − ½ g(a, a)` (`docs/splines.md` §1.3); `jet` at the shape.
pub fn hamiltonian<S: Scalar, const N: usize>(
    jet: &GeometryJet<S, N>,
    v: &[S; N],
    a: &[S; N],
    j: &[S; N],
) -> S {
    inner(&jet.g, j, v) - inner(&jet.g, a, a).scale(0.5)
}

/// The conserved quantity of the bounded cubic ([`rhs`] with `bound = Some(A)`):
/// `H = g(j, v) + ½ g(u, u) − g(a, u)`, which is [`hamiltonian`] where the bound is slack.
pub fn bounded_hamiltonian<S: Scalar, const N: usize>(
    jet: &GeometryJet<S, N>,
    v: &[S; N],
    a: &[S; N],
    j: &[S; N],
    limit: f64,
) -> S {
    let u = bounded_acceleration(jet, a, limit);
    inner(&jet.g, j, v) + inner(&jet.g, &u, &u).scale(0.5) - inner(&jet.g, a, &u)
}

/// The target gait's covariant acceleration `a_d = φ̈_d + Γ(φ̇_d, φ̇_d)` with Γ from `jet`.
pub fn covariant_acceleration<S: Scalar, const N: usize>(
    jet: &GeometryJet<S, N>,
    phi_dot: &[S; N],
    phi_ddot: &[S; N],
) -> [S; N] {
    let c = christoffel_contract(&jet.christoffel, phi_dot, phi_dot);
    let mut out = *phi_ddot;
    for (o, ck) in out.iter_mut().zip(c) {
        *o += ck;
    }
    out
}

/// The t_f transversality quantity `g(a(T), a_d) − g(j(T), v(T))` (`docs/splines.md` §4.2).
pub fn tf_transversality<S: Scalar, const N: usize>(
    jet: &GeometryJet<S, N>,
    v: &[S; N],
    a: &[S; N],
    j: &[S; N],
    a_d: &[S; N],
) -> S {
    inner(&jet.g, a, a_d) - inner(&jet.g, j, v)
}

/// Covariant initial data `(a, j)` of a coordinate curve with derivatives `x, ẋ, ẍ, x⃛` at a
/// point: `a = ẍ + Γ(v, v)`, `j = ȧ + Γ(v, a)` (`docs/splines.md` §2). `∂Γ` comes from a dual
/// evaluation of the geometry along the curve.
///
/// # Errors
/// Whatever the geometry reports at `x`.
pub fn initial_data<G: Geometry<N>, const N: usize, const M: usize>(
    geom: &G,
    x: &[f64; N],
    xd: &[f64; N],
    xdd: &[f64; N],
    xddd: &[f64; N],
) -> Result<([f64; N], [f64; N]), GeometryError> {
    // Time derivative along the curve as a single dual direction.
    let xt = super::along_lane0::<N, M>(x, xd)?;
    let vt = super::along_lane0::<N, M>(xd, xdd)?;
    let at_coord = super::along_lane0::<N, M>(xdd, xddd)?;
    let mut jet = GeometryJet::<Dual<M>, N>::default();
    geom.eval(&xt, Level::Christoffel, &mut jet)?;
    let acov = covariant_acceleration(&jet, &vt, &at_coord);
    let a = acov.map(|d| d.re);
    let adot = acov.map(|d| d.du[0]);
    let v = *xd;
    let gam: [[[f64; N]; N]; N] = jet.christoffel.map(|m| m.map(|r| r.map(|d| d.re)));
    let gva = christoffel_contract(&gam, &v, &a);
    let mut j = adot;
    for (jk, gk) in j.iter_mut().zip(gva) {
        *jk += gk;
    }
    Ok((a, j))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testgeom::ClosedForm;

    /// One classical RK4 step of the cubic in physical time, independent of the solver's
    /// integrator.
    fn rk4(y: &State<f64, 2>, h: f64, bound: Option<f64>, flags: RhsFlags) -> State<f64, 2> {
        let mut jet = GeometryJet::<f64, 2>::default();
        super::super::rk4::step(y, h, |y| {
            let mut dy = [[0.0; 2]; BLOCKS];
            rhs(&ClosedForm, 1.0, flags, bound, y, &mut dy, &mut jet).unwrap();
            dy
        })
    }

    fn start() -> State<f64, 2> {
        [[0.3, -0.4], [0.8, 0.5], [0.9, -0.6], [0.7, 0.9], [0.0; 2]]
    }

    /// H of the bounded cubic at `y`, and |a|_g there.
    fn h_and_norm(y: &State<f64, 2>, b: f64) -> (f64, f64) {
        let mut jet = GeometryJet::<f64, 2>::default();
        ClosedForm.eval(&y[0], LEVEL, &mut jet).unwrap();
        (
            bounded_hamiltonian(&jet, &y[1], &y[2], &y[3], b),
            inner(&jet.g, &y[2], &y[2]).sqrt(),
        )
    }

    #[test]
    fn a_slack_bound_is_the_unbounded_cubic() {
        let y = start();
        let mut jet = GeometryJet::<f64, 2>::default();
        let (mut free, mut slack) = ([[0.0; 2]; BLOCKS], [[0.0; 2]; BLOCKS]);
        rhs(
            &ClosedForm,
            1.0,
            RhsFlags::default(),
            None,
            &y,
            &mut free,
            &mut jet,
        )
        .unwrap();
        let h_free = hamiltonian(&jet, &y[1], &y[2], &y[3]);
        rhs(
            &ClosedForm,
            1.0,
            RhsFlags::default(),
            Some(1e6),
            &y,
            &mut slack,
            &mut jet,
        )
        .unwrap();
        assert_eq!(free, slack);
        let h_slack = bounded_hamiltonian(&jet, &y[1], &y[2], &y[3], 1e6);
        assert!((h_free - h_slack).abs() < 1e-14 * h_free.abs().max(1.0));
    }

    /// The projected flow conserves its own H while the bound switches on and off, and only
    /// with the envelope term.
    #[test]
    fn the_bounded_flow_conserves_its_hamiltonian() {
        let b = BOUND;
        let run = |flags: RhsFlags| {
            super::super::rk4::drift_and_bound(
                start(),
                1e-4,
                10_000,
                b,
                |y, h| rk4(y, h, Some(b), flags),
                |y| h_and_norm(y, b),
            )
        };
        let (drift, on, off) = run(RhsFlags::default());
        assert!(on > 500 && off > 500, "bound on {on}, off {off} steps");
        assert!(drift < 1e-8, "H drifts by {drift:e}");
        // the unbounded H is not conserved by this flow: the check can tell them apart
        let mut y = start();
        let mut jet = GeometryJet::<f64, 2>::default();
        ClosedForm.eval(&y[0], LEVEL, &mut jet).unwrap();
        let h0 = hamiltonian(&jet, &y[1], &y[2], &y[3]);
        let mut bad = 0.0_f64;
        for _ in 0..10_000 {
            y = rk4(&y, 1e-4, Some(b), RhsFlags::default());
            ClosedForm.eval(&y[0], LEVEL, &mut jet).unwrap();
            bad = bad.max((hamiltonian(&jet, &y[1], &y[2], &y[3]) - h0).abs() / h0.abs().max(1.0));
        }
        assert!(
            bad > 1e3 * drift.max(1e-10),
            "the unbounded H drifts only {bad:e}"
        );
    }

    const BOUND: f64 = 2.0;
}
