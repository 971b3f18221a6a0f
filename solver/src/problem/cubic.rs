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

/// `dy/dτ = T f(y)`; `flags` selects a deliberately wrong equation (tests only).
///
/// # Errors
/// Whatever the geometry reports at the current shape.
#[inline]
pub fn rhs<G: Geometry<N>, S: Scalar, const N: usize>(
    geom: &G,
    t_scale: S,
    flags: RhsFlags,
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
    if N > 0 {
        dy[4][0] = t_scale * inner(&jet.g, a, a);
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
