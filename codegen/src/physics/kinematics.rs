//! Symbolic SE(2) kinematics of the chain: link poses relative to the base frame and the full
//! link Jacobians 𝒥ᵢ = [Ad_{gᵢ⁻¹} | Jᵢ] (`docs/physics.md` §1).
//!
//! Everything is written in the *local* form that keeps expressions small:
//!
//! - every link orientation relative to the base is a linear form φᵢ = Σⱼ Φᵢⱼ αⱼ with rational
//!   coefficients, so each link contributes the two atoms cos φᵢ, sin φᵢ;
//! - every link centre in base coordinates is qᵢ = Σₖ Wᵢₖ (cos φₖ, sin φₖ) with rational Wᵢₖ
//!   (the chain is a sum of half-link vectors, shifted so that the base origin is at 0);
//! - rotating into link i's frame turns cos φᵢ cos φₖ + sin φᵢ sin φₖ into cos(θₖ − θᵢ), where
//!   θₖ − θᵢ is a contiguous partial sum of joint angles — independent of the base frame.
//!
//! With those, for column j of the joint block (the derivative of the base-relative pose of
//! link i, rotated into link i's frame) and the third column of Ad_{gᵢ⁻¹}:
//!
//! ```text
//! Jᵢ[:, j]        = ( Σₖ Wᵢₖ Φₖⱼ sin(θᵢ − θₖ),  Σₖ Wᵢₖ Φₖⱼ cos(θₖ − θᵢ),  Φᵢⱼ )
//! Ad_{gᵢ⁻¹}[:, 2] = ( Σₖ Wᵢₖ sin(θᵢ − θₖ),      Σₖ Wᵢₖ cos(θₖ − θᵢ),      1 )
//! Ad_{gᵢ⁻¹}[:2, :2] = R(φᵢ)ᵀ
//! ```
//!
//! which is gᵢ⁻¹∂gᵢ and the adjoint of gᵢ⁻¹ for gᵢ = (R(φᵢ), qᵢ), written out.

use crate::cas::{CasError, Ctx, Expr};
use crate::spec::BaseFrame;

/// The full Jacobian of one link: a 3 × (3 + m) matrix, row-major.
pub(crate) struct LinkJacobian {
    /// `rows[r][c]`, r ∈ {x, y, θ}, c ∈ {ξ_x, ξ_y, ξ_θ, α₁, …, α_m}.
    pub rows: [Vec<Expr>; 3],
}

/// Coefficients (constant expressions) of the base-relative angle φᵢ in the joint angles, and
/// of the base-relative centre qᵢ in the unit vectors (cos φₖ, sin φₖ).
struct Coefficients {
    /// phi[i][j]: coefficient of αⱼ in φᵢ.
    phi: Vec<Vec<Expr>>,
    /// w[i][k]: coefficient of (cos φₖ, sin φₖ) in qᵢ.
    w: Vec<Vec<Expr>>,
}

/// Linear-algebra helpers on rows of constant expressions.
fn axpy(ctx: &mut Ctx, y: &mut [Expr], a: Expr, x: &[Expr]) {
    for (yi, &xi) in y.iter_mut().zip(x) {
        let t = ctx.mul(a, xi);
        *yi = ctx.add(*yi, t);
    }
}

fn coefficients(
    ctx: &mut Ctx,
    lengths: &[Expr],
    frame: BaseFrame,
) -> Result<Coefficients, CasError> {
    let n = lengths.len();
    let m = n - 1;
    let zero = ctx.zero();
    let one = ctx.one();
    let half = ctx.rational(1, 2)?;
    // θᵢ relative to link 1: Σ_{j<i} αⱼ.
    let theta: Vec<Vec<Expr>> = (0..n)
        .map(|i| (0..m).map(|j| if j < i { one } else { zero }).collect())
        .collect();
    // Link centres relative to link 1's centre, in the unit vectors of their links:
    // d_{i+1} = d_i + (ℓᵢ/2) uᵢ + (ℓ_{i+1}/2) u_{i+1}.
    let half_len: Vec<Expr> = lengths.iter().map(|&l| ctx.mul(half, l)).collect();
    let mut d: Vec<Vec<Expr>> = vec![vec![zero; n]; n];
    for i in 1..n {
        let mut row = d[i - 1].clone();
        row[i - 1] = ctx.add(row[i - 1], half_len[i - 1]);
        row[i] = ctx.add(row[i], half_len[i]);
        d[i] = row;
    }
    // Base frame: its angle (coefficients in α) and origin (coefficients in u).
    let (theta_b, origin): (Vec<Expr>, Vec<Expr>) = match frame {
        BaseFrame::Tail => (theta[0].clone(), d[0].clone()),
        BaseFrame::Head => (theta[n - 1].clone(), d[n - 1].clone()),
        BaseFrame::Link(k) => (theta[k - 1].clone(), d[k - 1].clone()),
        BaseFrame::Center if n % 2 == 1 => (theta[n / 2].clone(), d[n / 2].clone()),
        BaseFrame::Center => {
            // Middle joint j = N/2 (1-based) joins links j and j+1; 0-based link index j-1.
            let jl = n / 2 - 1;
            let mut tb = theta[jl].clone();
            tb[jl] = ctx.add(tb[jl], half);
            let mut o = d[jl].clone();
            o[jl] = ctx.add(o[jl], half_len[jl]);
            (tb, o)
        }
        BaseFrame::ComMean => {
            let total = ctx.sum(lengths);
            let mut tb = vec![zero; m];
            let mut o = vec![zero; n];
            for i in 0..n {
                let wi = ctx.div(lengths[i], total)?;
                axpy(ctx, &mut tb, wi, &theta[i]);
                axpy(ctx, &mut o, wi, &d[i]);
            }
            (tb, o)
        }
    };
    let minus_one = ctx.int(-1);
    let phi = theta
        .iter()
        .map(|t| {
            let mut row = t.clone();
            axpy(ctx, &mut row, minus_one, &theta_b);
            row
        })
        .collect();
    let w = d
        .iter()
        .map(|di| {
            let mut row = di.clone();
            axpy(ctx, &mut row, minus_one, &origin);
            row
        })
        .collect();
    Ok(Coefficients { phi, w })
}

/// Σ cₖ·eₖ over the non-zero coefficients.
fn combination(ctx: &mut Ctx, terms: impl IntoIterator<Item = (Expr, Expr)>) -> Expr {
    let mut parts = Vec::new();
    for (c, e) in terms {
        if !ctx.is_zero(c) && !ctx.is_zero(e) {
            parts.push(ctx.mul(c, e));
        }
    }
    ctx.sum(&parts)
}

/// The full Jacobians 𝒥ᵢ of all links for the given (exact) link lengths, joint-angle symbols
/// and base frame.
pub(crate) fn link_jacobians(
    ctx: &mut Ctx,
    lengths: &[Expr],
    shape: &[Expr],
    frame: BaseFrame,
) -> Result<Vec<LinkJacobian>, CasError> {
    let n = lengths.len();
    let m = shape.len();
    let co = coefficients(ctx, lengths, frame)?;
    // Atoms cos φᵢ, sin φᵢ.
    let mut cphi = Vec::with_capacity(n);
    let mut sphi = Vec::with_capacity(n);
    for row in &co.phi {
        let angle = combination(ctx, row.iter().copied().zip(shape.iter().copied()));
        cphi.push(ctx.cos(angle));
        sphi.push(ctx.sin(angle));
    }
    // Relative-angle atoms: rel_cos[i][k] = cos(θₖ − θᵢ), rel_sin[i][k] = sin(θᵢ − θₖ).
    let zero = ctx.zero();
    let one = ctx.one();
    let mut rel_cos = vec![vec![one; n]; n];
    let mut rel_sin = vec![vec![zero; n]; n];
    for lo in 0..n {
        for hi in lo + 1..n {
            // θ_hi − θ_lo = α_lo + … + α_{hi−1}
            let angle = ctx.sum(&shape[lo..hi]);
            let c = ctx.cos(angle);
            let s = ctx.sin(angle);
            rel_cos[lo][hi] = c;
            rel_cos[hi][lo] = c;
            rel_sin[hi][lo] = s;
            rel_sin[lo][hi] = ctx.neg(s);
        }
    }
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut rows = [
            Vec::with_capacity(3 + m),
            Vec::with_capacity(3 + m),
            Vec::with_capacity(3 + m),
        ];
        // Ad_{gᵢ⁻¹}: [R(φᵢ)ᵀ, (qᵢ-terms); 0 0 1].
        let neg_s = ctx.neg(sphi[i]);
        let ad_x = combination(ctx, (0..n).map(|k| (co.w[i][k], rel_sin[i][k])));
        let ad_y = combination(ctx, (0..n).map(|k| (co.w[i][k], rel_cos[i][k])));
        rows[0].extend([cphi[i], sphi[i], ad_x]);
        rows[1].extend([neg_s, cphi[i], ad_y]);
        rows[2].extend([zero, zero, one]);
        for j in 0..m {
            let coefs: Vec<Expr> = (0..n).map(|k| ctx.mul(co.w[i][k], co.phi[k][j])).collect();
            let jx = combination(ctx, (0..n).map(|k| (coefs[k], rel_sin[i][k])));
            let jy = combination(ctx, (0..n).map(|k| (coefs[k], rel_cos[i][k])));
            rows[0].push(jx);
            rows[1].push(jy);
            rows[2].push(co.phi[i][j]);
        }
        out.push(LinkJacobian { rows });
    }
    Ok(out)
}
