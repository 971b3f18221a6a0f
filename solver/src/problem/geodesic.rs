//! (P1) Geodesics: `ẋ = v`, `v̇ᵏ = −Γᵏᵢⱼ vⁱ vʲ`, pathlength `L̇ = |v|_g`.
//!
//! State `[x, v, q]` with `q[0] = L`, in rescaled time τ (see the [module docs](super)).

use super::christoffel_contract;
use crate::geometry::{Geometry, GeometryError, GeometryJet, Level};
use crate::scalar::Scalar;

/// Number of state blocks.
pub const BLOCKS: usize = 3;
/// The geodesic state `[x, v, q]`.
pub type State<S, const N: usize> = [[S; N]; BLOCKS];

/// The geometry level the right-hand side needs.
pub const LEVEL: Level = Level::Christoffel;

/// The initial state at position `x0` with velocity `v0` and zero cost.
pub fn initial_state<S: Scalar, const N: usize>(x0: [S; N], v0: [S; N]) -> State<S, N> {
    [x0, v0, [S::zero(); N]]
}

/// `dy/dτ = T f(y)` for the geodesic equations.
///
/// # Errors
/// Whatever the geometry reports at the current shape.
#[inline]
pub fn rhs<G: Geometry<N>, S: Scalar, const N: usize>(
    geom: &G,
    t_scale: S,
    y: &State<S, N>,
    dy: &mut State<S, N>,
    jet: &mut GeometryJet<S, N>,
) -> Result<(), GeometryError> {
    let [x, v, _] = y;
    geom.eval(x, LEVEL, jet)?;
    let acc = christoffel_contract(&jet.christoffel, v, v);
    let speed2 = super::inner(&jet.g, v, v);
    for k in 0..N {
        dy[0][k] = t_scale * v[k];
        dy[1][k] = -(t_scale * acc[k]);
        dy[2][k] = S::zero();
    }
    if N > 0 {
        dy[2][0] = t_scale * speed2.sqrt();
    }
    Ok(())
}
