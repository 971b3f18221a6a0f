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

/// The torques of a bounded effort spline (docs/splines.md §7): the unbounded optimal torque
/// `f = g⁻¹E` and `f_c`, each component clamped to `[−b, b]`. Valid for the identity actuator
/// cometric only (`h = g g`), which the caller checks; a component exactly on the bound is
/// clamped (its derivative is then 0, one of the two one-sided derivatives).
#[inline]
pub fn bounded_torques<S: Scalar, const N: usize>(
    jet: &GeometryJet<S, N>,
    e: &[S; N],
    b: f64,
) -> ([S; N], [S; N]) {
    let f = mat_vec(&jet.g_inv, e);
    let mut fc = f;
    for x in fc.iter_mut() {
        let r = x.re();
        if r > b {
            *x = S::from_f64(b);
        } else if r < -b {
            *x = S::from_f64(-b);
        }
    }
    (f, fc)
}

/// `dy/dτ = T f(y)`; `flags` selects a deliberately wrong equation (tests only).
///
/// With `bound = Some(b)` each joint torque is bounded, `|Fᵢ| ≤ b` (identity actuator cometric,
/// docs/splines.md §7): the control is the clamped torque `f_c` of [`bounded_torques`], so
/// `a = g⁻¹ f_c`, `J̇ = |f_c|²`, and `Ṗ` gains `−Γᵐₖc f^c (f_c − f)ₘ`, the envelope term of the
/// clamped control (zero where no component is clamped, so the unbounded equations are
/// recovered exactly). `None` is the unbounded spline, on today's code path.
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
    let [x, v, e, p, _] = y;
    geom.eval(x, LEVEL, jet)?;
    let gvv = christoffel_contract(&jet.christoffel, v, v);
    let (a, envelope, rate) = match bound {
        None => {
            let a = mat_vec(&jet.h_inv, e);
            (a, None, pair(e, &a))
        }
        Some(b) => {
            let (f, fc) = bounded_torques(jet, e, b);
            let mut delta = fc;
            for (d, fi) in delta.iter_mut().zip(&f) {
                *d -= *fi;
            }
            let rate = fc.iter().fold(S::zero(), |s, x| s + *x * *x);
            (
                mat_vec(&jet.g_inv, &fc),
                Some(christoffel_covector(&jet.christoffel, &f, &delta)),
                rate,
            )
        }
    };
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
        let env = match &envelope {
            Some(g) if !flags.drop_envelope => g[k],
            _ => S::zero(),
        };
        dy[3][k] = t_scale * (rho.scale(sign) + dh.scale(nabla) + gp[k] - env);
        dy[4][k] = S::zero();
    }
    if N > 0 {
        dy[4][0] = t_scale * rate;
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

/// The conserved quantity of the bounded effort spline ([`rhs`] with `bound = Some(b)`):
/// `H = ⟨P, v⟩ + ½ |f_c|² − f·f_c`, which is [`hamiltonian`] where nothing is clamped
/// (`f_c = f`, identity cometric).
pub fn bounded_hamiltonian<S: Scalar, const N: usize>(
    jet: &GeometryJet<S, N>,
    v: &[S; N],
    e: &[S; N],
    p: &[S; N],
    b: f64,
) -> S {
    let (f, fc) = bounded_torques(jet, e, b);
    let mut s = pair(p, v);
    for (fi, ci) in f.iter().zip(&fc) {
        s += (*ci * *ci).scale(0.5) - *fi * *ci;
    }
    s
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testgeom::ClosedForm;

    /// One classical RK4 step of the effort spline in physical time (t_scale 1), independent
    /// of the solver's integrator.
    fn rk4(y: &State<f64, 2>, h: f64, bound: Option<f64>, flags: RhsFlags) -> State<f64, 2> {
        let mut jet = GeometryJet::<f64, 2>::default();
        super::super::rk4::step(y, h, |y| {
            let mut dy = [[0.0; 2]; BLOCKS];
            rhs(&ClosedForm, 1.0, flags, bound, y, &mut dy, &mut jet).unwrap();
            dy
        })
    }

    fn start() -> State<f64, 2> {
        [[0.3, -0.4], [0.8, 0.5], [1.9, -1.3], [0.7, 0.9], [0.0; 2]]
    }

    /// H of the bounded spline at `y`, and the largest |f| of the unbounded torque there.
    fn h_and_torque(y: &State<f64, 2>, b: f64) -> (f64, f64) {
        let mut jet = GeometryJet::<f64, 2>::default();
        ClosedForm.eval(&y[0], LEVEL, &mut jet).unwrap();
        let (f, _) = bounded_torques(&jet, &y[2], b);
        (
            bounded_hamiltonian(&jet, &y[1], &y[2], &y[3], b),
            f[0].abs().max(f[1].abs()),
        )
    }

    #[test]
    fn a_slack_bound_is_the_unbounded_spline() {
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
        for (a, b) in free.iter().flatten().zip(slack.iter().flatten()) {
            assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "{a} vs {b}");
        }
        let h_slack = bounded_hamiltonian(&jet, &y[1], &y[2], &y[3], 1e6);
        assert!((h_free - h_slack).abs() < 1e-12 * h_free.abs().max(1.0));
    }

    /// The clamped flow conserves its own H while the clamp switches on and off, and only with
    /// the envelope term: the unbounded H, or the flow without that term, drift.
    #[test]
    fn the_bounded_flow_conserves_its_hamiltonian() {
        let b = 0.86;
        let run = |flags: RhsFlags| {
            super::super::rk4::drift_and_bound(
                start(),
                1e-4,
                10_000,
                b,
                |y, h| rk4(y, h, Some(b), flags),
                |y| h_and_torque(y, b),
            )
        };
        let (drift, clamped, free) = run(RhsFlags::default());
        assert!(
            clamped > 500 && free > 500,
            "clamped {clamped}, free {free} steps"
        );
        assert!(drift < 1e-8, "H drifts by {drift:e}");
        let wrong = RhsFlags {
            drop_envelope: true,
            ..RhsFlags::default()
        };
        let (bad, _, _) = run(wrong);
        assert!(
            bad > 1e3 * drift.max(1e-10),
            "without the envelope term H drifts only {bad:e}"
        );
    }
}
