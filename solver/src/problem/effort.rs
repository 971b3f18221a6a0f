//! (P3) Effort (torque) splines (`docs/splines.md` §2), with covectors `E = h(a, ·)` and
//! `P = D_t E`:
//!
//! ```text
//! ẋᵏ = vᵏ,  v̇ᵏ = hᵏˡ Eₗ − Γᵏᵢⱼ vⁱ vʲ,  Ėₖ = Pₖ + Γᵐᵢₖ vⁱ Eₘ,
//! Ṗₖ = −Eₗ R_kjmˡ vʲ vᵐ + ½ (∇ₖh*)ᵃᵇ Eₐ E_b + Γᵐᵢₖ vⁱ Pₘ,   J̇ = hⁱʲ Eᵢ Eⱼ
//! ```
//!
//! State `[x, v, E, P, q]` with `q[0] = J`, in rescaled time τ (see the [module docs](super)).

use super::{
    christoffel_contract, christoffel_covector, inner, mat_vec, pair, spd_solve, RhsFlags,
};
use crate::dual::Dual;
use crate::geometry::{Geometry, GeometryError, GeometryJet, Level};
use crate::scalar::Scalar;

/// Number of state blocks.
pub const BLOCKS: usize = 5;
/// The effort spline's state `[x, v, E, P, q]`.
pub type State<S, const N: usize> = [[S; N]; BLOCKS];
/// The geometry level the right-hand side needs.
pub const LEVEL: Level = Level::Effort;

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
    let [x, v, e, p, _] = y;
    geom.eval(x, LEVEL, jet)?;
    let gvv = christoffel_contract(&jet.christoffel, v, v);
    let a = mat_vec(&jet.h_inv, e);
    let ge = christoffel_covector(&jet.christoffel, v, e);
    let gp = christoffel_covector(&jet.christoffel, v, p);
    let sign = if flags.flip_curvature { 1.0 } else { -1.0 };
    let nabla = if flags.drop_nabla_h { 0.0 } else { 0.5 };
    for k in 0..N {
        // E_l R_kjm^l v^j v^m
        let mut rho = S::zero();
        for (l, rl) in jet.riemann.iter().enumerate() {
            let mut s = S::zero();
            for (jj, rkj) in rl[k].iter().enumerate() {
                let mut t = S::zero();
                for (m, r) in rkj.iter().enumerate() {
                    t += *r * v[m];
                }
                s += t * v[jj];
            }
            rho += s * e[l];
        }
        let dh = inner(&jet.nabla_h_inv[k], e, e);
        dy[0][k] = t_scale * v[k];
        dy[1][k] = t_scale * (a[k] - gvv[k]);
        dy[2][k] = t_scale * (p[k] + ge[k]);
        dy[3][k] = t_scale * (rho.scale(sign) + dh.scale(nabla) + gp[k]);
        dy[4][k] = S::zero();
    }
    if N > 0 {
        dy[4][0] = t_scale * pair(e, &a);
    }
    Ok(())
}

/// The conserved quantity `H = ⟨P, v⟩ − ½ ⟨E, a⟩` with `a = h* E`; `jet` at the shape
/// (level [`Level::Effort`]).
pub fn hamiltonian<S: Scalar, const N: usize>(
    jet: &GeometryJet<S, N>,
    v: &[S; N],
    e: &[S; N],
    p: &[S; N],
) -> S {
    let a = mat_vec(&jet.h_inv, e);
    pair(p, v) - pair(e, &a).scale(0.5)
}

/// The t_f transversality quantity `⟨E(T), a_d⟩ − ⟨P(T), v(T)⟩` (`docs/splines.md` §4.2).
pub fn tf_transversality<S: Scalar, const N: usize>(
    v: &[S; N],
    e: &[S; N],
    p: &[S; N],
    a_d: &[S; N],
) -> S {
    pair(e, a_d) - pair(p, v)
}

/// Covariant initial data `(E, P)` of a coordinate curve with derivatives `x, ẋ, ẍ, x⃛` at a
/// point: `E = h a`, `P = Ė − Γᵐᵢₖ vⁱ Eₘ` with `Ė = (∂_v h) a + h ȧ` (`docs/splines.md` §2).
///
/// # Errors
/// Whatever the geometry reports at `x`, or an indefinite `h*`.
pub fn initial_data<G: Geometry<N>, const N: usize, const M: usize>(
    geom: &G,
    x: &[f64; N],
    xd: &[f64; N],
    xdd: &[f64; N],
    xddd: &[f64; N],
) -> Result<([f64; N], [f64; N]), GeometryError> {
    let xt = super::along_lane0::<N, M>(x, xd)?;
    let vt = super::along_lane0::<N, M>(xd, xdd)?;
    let at_coord = super::along_lane0::<N, M>(xdd, xddd)?;
    let mut jet = GeometryJet::<Dual<M>, N>::default();
    geom.eval(&xt, Level::Effort, &mut jet)?;
    let acov = super::cubic::covariant_acceleration(&jet, &vt, &at_coord);
    // E = h a = (h*)^{-1} a, differentiated along the curve by the dual solve.
    let e_t = spd_solve(&jet.h_inv, &acov, "induced metric")?;
    let e = e_t.map(|d| d.re);
    let edot = e_t.map(|d| d.du[0]);
    let gam: [[[f64; N]; N]; N] = jet.christoffel.map(|m| m.map(|r| r.map(|d| d.re)));
    let ge = christoffel_covector(&gam, xd, &e);
    let mut p = edot;
    for (pk, gk) in p.iter_mut().zip(ge) {
        *pk -= gk;
    }
    Ok((e, p))
}
