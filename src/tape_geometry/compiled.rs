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

/// A bundled system's emitted code for `f64` and its run-time tape for the dual numbers.
///
/// At five and six links the emitted straight-line code evaluates the `f64` jet about three
/// times faster than the interpreter, while the tape's one `Dual<N>` pass gives the shape
/// Jacobian faster than the emitted code's `⌈N / J⌉` passes in `Dual<J>`: each takes what it
/// does best. The two are derived from the same spec, so their values agree to rounding.
#[derive(Clone, Copy, Debug)]
pub struct EmittedF64<'a, E, const N: usize> {
    /// The emitted geometry (its `f64` evaluation and connection).
    pub emitted: &'a E,
    /// The run-time tape of the same spec (every dual evaluation).
    pub tape: &'a TapeGeometry<N>,
}

impl<E: Geometry<N> + Sync, const N: usize, const J: usize> CompiledGeometry<N, J>
    for EmittedF64<'_, E, N>
{
    fn info(&self) -> SystemInfo<N> {
        Geometry::info(self.tape)
    }
    fn eval_f64(
        &self,
        r: &[f64; N],
        level: Level,
        jet: &mut GeometryJet<f64, N>,
    ) -> Result<(), GeometryError> {
        self.emitted.eval(r, level, jet)
    }
    fn connection_f64(&self, r: &[f64; N]) -> [[f64; N]; 3] {
        self.emitted.connection(r)
    }
    // every dual evaluation exactly as the tape alone serves it ([`Interpreted`])
    fn eval_dual(
        &self,
        r: &[Dual<J>; N],
        level: Level,
        jet: &mut GeometryJet<Dual<J>, N>,
    ) -> Result<(), GeometryError> {
        CompiledGeometry::<N, J>::eval_dual(&Interpreted(self.tape), r, level, jet)
    }
    fn connection_dual(&self, r: &[Dual<J>; N]) -> [[Dual<J>; N]; 3] {
        CompiledGeometry::<N, J>::connection_dual(&Interpreted(self.tape), r)
    }
    fn full_width(&self) -> bool {
        CompiledGeometry::<N, J>::full_width(&Interpreted(self.tape))
    }
    fn eval_full(
        &self,
        r: &[Dual<N>; N],
        level: Level,
        jet: &mut GeometryJet<Dual<N>, N>,
    ) -> Result<(), GeometryError> {
        CompiledGeometry::<N, J>::eval_full(&Interpreted(self.tape), r, level, jet)
    }
}
