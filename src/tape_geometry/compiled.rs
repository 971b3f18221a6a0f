//! The run-time geometry as the command line passes its systems: behind the trait object
//! [`CompiledGeometry`] (see `gaitspline_solver::erased`).

use super::TapeGeometry;
use gaitspline_solver::{
    CompiledGeometry, Dual, Geometry, GeometryError, GeometryJet, Level, SystemInfo,
};

/// A [`TapeGeometry`] seen as a [`CompiledGeometry`]: the interpreter runs any scalar, so the
/// shape Jacobian that serves the wide shooting duals is one interpretation in `Dual<N>`
/// ([`CompiledGeometry::full_width`]), not `⌈N / J⌉` in the width `J` the emitted swimmers of
/// the same dimension are compiled for (which would repeat the interpreter's dispatch per
/// chunk).
#[derive(Clone, Copy, Debug)]
pub struct Interpreted<'a, const N: usize>(pub &'a TapeGeometry<N>);

impl<const N: usize, const J: usize> CompiledGeometry<N, J> for Interpreted<'_, N> {
    fn info(&self) -> SystemInfo<N> {
        Geometry::info(self.0)
    }
    fn eval_f64(
        &self,
        r: &[f64; N],
        level: Level,
        jet: &mut GeometryJet<f64, N>,
    ) -> Result<(), GeometryError> {
        self.0.eval(r, level, jet)
    }
    fn eval_dual(
        &self,
        r: &[Dual<J>; N],
        level: Level,
        jet: &mut GeometryJet<Dual<J>, N>,
    ) -> Result<(), GeometryError> {
        self.0.eval(r, level, jet)
    }
    fn connection_f64(&self, r: &[f64; N]) -> [[f64; N]; 3] {
        self.0.connection(r)
    }
    fn connection_dual(&self, r: &[Dual<J>; N]) -> [[Dual<J>; N]; 3] {
        self.0.connection(r)
    }
    fn full_width(&self) -> bool {
        true
    }
    fn eval_full(
        &self,
        r: &[Dual<N>; N],
        level: Level,
        jet: &mut GeometryJet<Dual<N>, N>,
    ) -> Result<(), GeometryError> {
        self.0.eval(r, level, jet)
    }
}
