//! Per-link body-frame resistance / inertia matrices Kᵢ (diagonal), `docs/physics.md` §3–§4.

use crate::cas::{CasError, Ctx, Expr};
use crate::spec::{FluidSpec, Spec};

/// The diagonal of Kᵢ for a link of exact length `l`: `[K_xx, K_yy, K_θθ]`.
///
/// - viscous: c·(ℓ, kℓ, kℓ³/12) (resistive force theory);
/// - perfect fluid: body mass m = ρ_b π a b and inertia m(a² + b²)/4 of the ellipse with semi-axes
///   a = ℓ/2, b = ε a, plus the Kirchhoff added mass ρ_f·(π b², π a², (π/8)(a² − b²)²).
pub(crate) fn link_matrix(ctx: &mut Ctx, spec: &Spec, l: Expr) -> Result<[Expr; 3], CasError> {
    match spec.fluid {
        FluidSpec::Viscous {
            drag_coefficient,
            drag_ratio,
        } => {
            let c = ctx.decimal(drag_coefficient)?;
            let k = ctx.decimal(drag_ratio)?;
            let twelfth = ctx.rational(1, 12)?;
            let l3 = ctx.pow(l, 3)?;
            let xx = ctx.mul(c, l);
            let yy = ctx.product(&[c, k, l]);
            let tt = ctx.product(&[c, k, l3, twelfth]);
            Ok([xx, yy, tt])
        }
        FluidSpec::Perfect {
            fluid_density,
            body_density,
        } => {
            let rho_f = ctx.decimal(fluid_density)?;
            let rho_b = ctx.decimal(body_density)?;
            let eps = ctx.decimal(spec.body.aspect_ratio)?;
            let pi = ctx.pi();
            let half = ctx.rational(1, 2)?;
            let quarter = ctx.rational(1, 4)?;
            let eighth = ctx.rational(1, 8)?;
            let a = ctx.mul(half, l);
            let b = ctx.mul(eps, a);
            let a2 = ctx.pow(a, 2)?;
            let b2 = ctx.pow(b, 2)?;
            let mass = ctx.product(&[rho_b, pi, a, b]);
            let a2_plus_b2 = ctx.add(a2, b2);
            let inertia = ctx.product(&[mass, a2_plus_b2, quarter]);
            let added_x = ctx.product(&[rho_f, pi, b2]);
            let added_y = ctx.product(&[rho_f, pi, a2]);
            let a2_minus_b2 = ctx.sub(a2, b2);
            let diff2 = ctx.pow(a2_minus_b2, 2)?;
            let added_t = ctx.product(&[rho_f, pi, eighth, diff2]);
            Ok([
                ctx.add(mass, added_x),
                ctx.add(mass, added_y),
                ctx.add(inertia, added_t),
            ])
        }
    }
}
