//! Closed-form geometries implementing [`Geometry`], for testing the solver before (and
//! independently of) the generated swimmers.
//!
//! Each one writes g, ∂g, ∂²g in closed form and hands them to
//! [`jet_from_metric_derivatives`] with the identity cometric (h = g g). Connections are zero.

use crate::geometry::{Fluid, Geometry, GeometryError, GeometryJet, Level, SystemInfo};
use crate::jet::jet_from_metric_derivatives;
use crate::scalar::Scalar;

fn identity<const N: usize>() -> [[f64; N]; N] {
    let mut m = [[0.0; N]; N];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

fn synthetic<const N: usize>(name: &'static str) -> SystemInfo<N> {
    SystemInfo {
        name,
        links: 0,
        fluid: Fluid::Synthetic,
        joint_limits: None,
    }
}

fn check_finite<S: Scalar, const N: usize>(r: &[S; N]) -> Result<(), GeometryError> {
    if r.iter().all(|x| x.re().is_finite()) {
        Ok(())
    } else {
        Err(GeometryError::NonFinite { quantity: "shape" })
    }
}

/// Euclidean `ℝᴺ` in Cartesian coordinates: g = I, Γ = 0, R = 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlatCartesian<const N: usize>;

impl<const N: usize> Geometry<N> for FlatCartesian<N> {
    fn info(&self) -> SystemInfo<N> {
        synthetic("flat_cartesian")
    }

    fn eval<S: Scalar>(
        &self,
        r: &[S; N],
        level: Level,
        out: &mut GeometryJet<S, N>,
    ) -> Result<(), GeometryError> {
        check_finite(r)?;
        let z = S::zero();
        let mut g = [[z; N]; N];
        for (i, row) in g.iter_mut().enumerate() {
            row[i] = S::one();
        }
        let dg = [[[z; N]; N]; N];
        let d2g = [[[[z; N]; N]; N]; N];
        jet_from_metric_derivatives(&g, &dg, &d2g, &identity(), level, out)
    }

    fn connection<S: Scalar>(&self, _r: &[S; N]) -> [[S; N]; 3] {
        [[S::zero(); N]; 3]
    }
}

/// The Euclidean plane in polar coordinates `(ρ, φ)`: g = diag(1, ρ²); Γ ≠ 0, R = 0.
/// Degenerate (not positive definite) at ρ = 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlatPolar;

impl Geometry<2> for FlatPolar {
    fn info(&self) -> SystemInfo<2> {
        synthetic("flat_polar")
    }

    fn eval<S: Scalar>(
        &self,
        r: &[S; 2],
        level: Level,
        out: &mut GeometryJet<S, 2>,
    ) -> Result<(), GeometryError> {
        check_finite(r)?;
        let (z, one) = (S::zero(), S::one());
        let rho = r[0];
        let g = [[one, z], [z, rho * rho]];
        let mut dg = [[[z; 2]; 2]; 2];
        dg[0][1][1] = rho.scale(2.0);
        let mut d2g = [[[[z; 2]; 2]; 2]; 2];
        d2g[0][0][1][1] = S::from_f64(2.0);
        jet_from_metric_derivatives(&g, &dg, &d2g, &identity(), level, out)
    }

    fn connection<S: Scalar>(&self, _r: &[S; 2]) -> [[S; 2]; 3] {
        [[S::zero(); 2]; 3]
    }
}

/// The unit round sphere in (polar angle θ, azimuth φ): g = diag(1, sin²θ); sectional
/// curvature +1. Degenerate at the poles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sphere;

impl Geometry<2> for Sphere {
    fn info(&self) -> SystemInfo<2> {
        synthetic("sphere")
    }

    fn eval<S: Scalar>(
        &self,
        r: &[S; 2],
        level: Level,
        out: &mut GeometryJet<S, 2>,
    ) -> Result<(), GeometryError> {
        check_finite(r)?;
        let (z, one) = (S::zero(), S::one());
        let (s, c) = (r[0].sin(), r[0].cos());
        let g = [[one, z], [z, s * s]];
        let mut dg = [[[z; 2]; 2]; 2];
        dg[0][1][1] = (s * c).scale(2.0);
        let mut d2g = [[[[z; 2]; 2]; 2]; 2];
        d2g[0][0][1][1] = (c * c - s * s).scale(2.0);
        jet_from_metric_derivatives(&g, &dg, &d2g, &identity(), level, out)
    }

    fn connection<S: Scalar>(&self, _r: &[S; 2]) -> [[S; 2]; 3] {
        [[S::zero(); 2]; 3]
    }
}

/// The reference test metric of `tests/data/reference/test_metric_transitions.json`:
/// g = [[2 + cos α₂, ½ + ¼cos(α₁+α₂)], [·, 2 + cos α₁]], identity cometric (h = g g).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ClosedForm;

impl Geometry<2> for ClosedForm {
    fn info(&self) -> SystemInfo<2> {
        synthetic("closed_form")
    }

    fn eval<S: Scalar>(
        &self,
        r: &[S; 2],
        level: Level,
        out: &mut GeometryJet<S, 2>,
    ) -> Result<(), GeometryError> {
        check_finite(r)?;
        let z = S::zero();
        let two = S::from_f64(2.0);
        let (s1, c1) = (r[0].sin(), r[0].cos());
        let (s2, c2) = (r[1].sin(), r[1].cos());
        let sum = r[0] + r[1];
        let (ss, cs) = (sum.sin(), sum.cos());
        let g01 = S::from_f64(0.5) + cs.scale(0.25);
        let g = [[two + c2, g01], [g01, two + c1]];
        let d01 = -ss.scale(0.25);
        let dg = [[[z, d01], [d01, -s1]], [[-s2, d01], [d01, z]]];
        let e01 = -cs.scale(0.25);
        let d2g = [
            [[[z, e01], [e01, -c1]], [[z, e01], [e01, z]]],
            [[[z, e01], [e01, z]], [[-c2, e01], [e01, z]]],
        ];
        jet_from_metric_derivatives(&g, &dg, &d2g, &identity(), level, out)
    }

    fn connection<S: Scalar>(&self, _r: &[S; 2]) -> [[S; 2]; 3] {
        [[S::zero(); 2]; 3]
    }
}
