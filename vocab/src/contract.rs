//! The evaluation contract: how a geometry is evaluated at one shape, written once for the three
//! evaluators — the emitted `Geometry::eval` (codegen's `emit`), codegen's tape interpreter
//! (`DerivedGeometry::interpret`, the emitted code's oracle) and the command line's run-time
//! `TapeGeometry`.
//!
//! An evaluation to a [`Level`] runs the [`EvalStage`]s of [`Level::stages`], in that order:
//!
//! 1. one shape stage — the metric g, with its first derivatives ∂g ([`EvalStage::MetricD1`]) or
//!    also its second ∂²g ([`EvalStage::MetricD2`]) when the level needs them;
//! 2. [`EvalStage::Inverse`]: g⁻¹ through a pivoted factorization whose pivots must be positive;
//! 3. [`EvalStage::Christoffel`] (Γ), [`EvalStage::Curvature`] (R) and [`EvalStage::Effort`]
//!    (h*, ∇h*), as far as the level asks.
//!
//! After every stage its results must be finite ([`check_finite`]); after the inverse, its
//! pivots are checked first ([`check_pivots`]). The first failing check ends the evaluation with
//! a [`CheckError`] naming the stage's [`EvalStage::quantity`] (or, for a pivot, the
//! [`METRIC`]), which the solver reports as its `GeometryError` with the same fields.

/// How much of the geometry an evaluation must fill in.
///
/// Every level has `g`, `g_inv`; all but [`Level::Metric`] have Γ. Above that they branch:
/// the curvature needs the metric's second derivatives, the induced metric only its first, so
/// [`Level::Induced`] (h*, ∇h* without R) costs about as little as [`Level::Christoffel`].
/// Ask with [`Level::has_christoffel`], [`Level::has_curvature`] and [`Level::has_induced`]
/// (or for the whole list, [`Level::stages`]); levels are deliberately not ordered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Level {
    /// `g`, `g_inv`.
    Metric,
    /// … and Γ (geodesics; the direct cost of the Riemannian cubic).
    Christoffel,
    /// … and h*, ∇h*, but not R (the direct cost of the effort spline).
    Induced,
    /// … and R (the Riemannian cubic).
    Curvature,
    /// … and R, h*, ∇h* (the torque / effort spline).
    Effort,
}

impl Level {
    /// Every level, in declaration order.
    pub const ALL: [Level; 5] = [
        Level::Metric,
        Level::Christoffel,
        Level::Induced,
        Level::Curvature,
        Level::Effort,
    ];

    /// Γ is filled in (every level but [`Level::Metric`]).
    #[inline]
    pub const fn has_christoffel(self) -> bool {
        !matches!(self, Level::Metric)
    }
    /// R is filled in ([`Level::Curvature`], [`Level::Effort`]): the metric's second
    /// derivatives are needed.
    #[inline]
    pub const fn has_curvature(self) -> bool {
        matches!(self, Level::Curvature | Level::Effort)
    }
    /// h* and ∇h* are filled in ([`Level::Induced`], [`Level::Effort`]).
    #[inline]
    pub const fn has_induced(self) -> bool {
        matches!(self, Level::Induced | Level::Effort)
    }

    /// The stages an evaluation to this level runs, in order (see the [module](self) docs): one
    /// shape stage, the inverse, then Γ, R and h*/∇h* as far as the level needs them. Every list
    /// is in the order of [`EvalStage::ALL`], and the `has_*` methods say whether the last three
    /// are in it.
    pub const fn stages(self) -> &'static [EvalStage] {
        use EvalStage::*;
        match self {
            Level::Metric => &[Metric, Inverse],
            Level::Christoffel => &[MetricD1, Inverse, Christoffel],
            Level::Induced => &[MetricD1, Inverse, Christoffel, Effort],
            Level::Curvature => &[MetricD2, Inverse, Christoffel, Curvature],
            Level::Effort => &[MetricD2, Inverse, Christoffel, Curvature, Effort],
        }
    }

    /// The shape stage this level starts with (the first of [`Level::stages`]).
    pub const fn shape_stage(self) -> EvalStage {
        self.stages()[0]
    }

    /// Whether an evaluation to this level runs `stage`.
    pub fn runs(self, stage: EvalStage) -> bool {
        self.stages().contains(&stage)
    }
}

/// One stage of an evaluation (see the [module](self) docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum EvalStage {
    /// `r ↦ g`.
    Metric,
    /// `r ↦ (g, ∂g)`.
    MetricD1,
    /// `r ↦ (g, ∂g, ∂²g)`.
    MetricD2,
    /// `g ↦ (pivots, g⁻¹)`: a pivoted factorization; every pivot must be positive.
    Inverse,
    /// `(g⁻¹, ∂g) ↦ Γ`.
    Christoffel,
    /// `(g⁻¹, ∂g, ∂²g, Γ) ↦ R`.
    Curvature,
    /// `(g⁻¹, ∂g, Γ) ↦ (h*, ∇h*)`.
    Effort,
}

impl EvalStage {
    /// Every stage, in evaluation order.
    pub const ALL: [EvalStage; 7] = [
        EvalStage::Metric,
        EvalStage::MetricD1,
        EvalStage::MetricD2,
        EvalStage::Inverse,
        EvalStage::Christoffel,
        EvalStage::Curvature,
        EvalStage::Effort,
    ];

    /// The derivation's name of the stage's tape (`"metric_d1"`, `"christoffel"`, …): the
    /// emitted function's name and the key of its instruction statistics.
    pub const fn name(self) -> &'static str {
        match self {
            EvalStage::Metric => "metric",
            EvalStage::MetricD1 => "metric_d1",
            EvalStage::MetricD2 => "metric_d2",
            EvalStage::Inverse => "inverse",
            EvalStage::Christoffel => "christoffel",
            EvalStage::Curvature => "curvature",
            EvalStage::Effort => "effort",
        }
    }

    /// What a non-finite result of this stage is reported as ([`CheckError::NonFinite`]'s
    /// `quantity`): `"metric"` for the three shape stages, `"metric inverse"`,
    /// `"Christoffel symbols"`, `"Riemann tensor"`, `"effort metric"`.
    pub const fn quantity(self) -> &'static str {
        match self {
            EvalStage::Metric | EvalStage::MetricD1 | EvalStage::MetricD2 => "metric",
            EvalStage::Inverse => "metric inverse",
            EvalStage::Christoffel => "Christoffel symbols",
            EvalStage::Curvature => "Riemann tensor",
            EvalStage::Effort => "effort metric",
        }
    }

    /// Whether the stage's pivots are checked ([`check_pivots`]) before its results: only the
    /// inverse's.
    pub const fn checks_pivots(self) -> bool {
        matches!(self, EvalStage::Inverse)
    }

    /// The name of the [`Level`] method that says whether a level runs this stage, for code
    /// that branches on the level at run time (the emitted `Geometry::eval`): `has_christoffel`,
    /// `has_curvature`, `has_induced`; `None` for the shape stages (one per level, chosen by a
    /// `match`) and the inverse (every level runs it).
    pub const fn level_predicate(self) -> Option<&'static str> {
        match self {
            EvalStage::Christoffel => Some("has_christoffel"),
            EvalStage::Curvature => Some("has_curvature"),
            EvalStage::Effort => Some("has_induced"),
            EvalStage::Metric | EvalStage::MetricD1 | EvalStage::MetricD2 | EvalStage::Inverse => {
                None
            }
        }
    }

    /// Whether this is a shape stage (`r ↦ g, …`), the first of every evaluation.
    pub const fn is_shape_stage(self) -> bool {
        matches!(
            self,
            EvalStage::Metric | EvalStage::MetricD1 | EvalStage::MetricD2
        )
    }
}

/// The `which` of a failing pivot of the metric's factorization
/// ([`CheckError::NotPositiveDefinite`]), and the `quantity` of a NaN pivot.
pub const METRIC: &str = "metric";

/// Why a check of the evaluation contract failed; the solver's `GeometryError` has the same
/// two variants with the same fields.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum CheckError {
    /// The `pivot`-th pivot of the factorization of `which` (a [`METRIC`]) is `value`, not
    /// positive.
    #[error("{which} is not positive definite: pivot {pivot} is {value:e}")]
    NotPositiveDefinite {
        /// What was factorized.
        which: &'static str,
        /// Index of the failing pivot.
        pivot: usize,
        /// The pivot's value.
        value: f64,
    },
    /// A NaN or infinity in `quantity` (an [`EvalStage::quantity`]).
    #[error("non-finite value in {quantity}")]
    NonFinite {
        /// Which quantity.
        quantity: &'static str,
    },
}

/// The pivot check after [`EvalStage::Inverse`]: each pivot of the metric's factorization, in
/// order, must be positive. A NaN pivot is [`CheckError::NonFinite`] of the [`METRIC`], a pivot
/// `<= 0` (or −∞) [`CheckError::NotPositiveDefinite`] with its index and value.
#[inline]
pub fn check_pivots(pivots: impl IntoIterator<Item = f64>) -> Result<(), CheckError> {
    for (pivot, value) in pivots.into_iter().enumerate() {
        if value.is_nan() {
            return Err(CheckError::NonFinite { quantity: METRIC });
        }
        if value <= 0.0 {
            return Err(CheckError::NotPositiveDefinite {
                which: METRIC,
                pivot,
                value,
            });
        }
    }
    Ok(())
}

/// The finiteness check after `stage`: every value of its results must be finite, else
/// [`CheckError::NonFinite`] naming the stage's [`EvalStage::quantity`].
#[inline]
pub fn check_finite(
    stage: EvalStage,
    values: impl IntoIterator<Item = f64>,
) -> Result<(), CheckError> {
    if values.into_iter().all(f64::is_finite) {
        Ok(())
    } else {
        Err(CheckError::NonFinite {
            quantity: stage.quantity(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stages_follow_the_global_order_and_the_predicates() {
        for level in Level::ALL {
            let s = level.stages();
            assert!(s.windows(2).all(|w| w[0] < w[1]), "{level:?}: {s:?}");
            assert!(s[0].is_shape_stage() && s[1..].iter().all(|s| !s.is_shape_stage()));
            assert_eq!(s[1], EvalStage::Inverse);
            assert_eq!(level.runs(EvalStage::Christoffel), level.has_christoffel());
            assert_eq!(level.runs(EvalStage::Curvature), level.has_curvature());
            assert_eq!(level.runs(EvalStage::Effort), level.has_induced());
            // the curvature needs ∂²g, everything else above the metric ∂g
            let shape = if level.has_curvature() {
                EvalStage::MetricD2
            } else if level.has_christoffel() {
                EvalStage::MetricD1
            } else {
                EvalStage::Metric
            };
            assert_eq!(level.shape_stage(), shape);
        }
        for stage in EvalStage::ALL {
            let predicate: Option<fn(Level) -> bool> = match stage.level_predicate() {
                None => None,
                Some("has_christoffel") => Some(Level::has_christoffel),
                Some("has_curvature") => Some(Level::has_curvature),
                Some("has_induced") => Some(Level::has_induced),
                Some(other) => panic!("{stage:?}: no method {other}"),
            };
            let runs: Vec<bool> = Level::ALL.iter().map(|l| l.runs(stage)).collect();
            match predicate {
                Some(p) => assert_eq!(runs, Level::ALL.map(p), "{stage:?}"),
                // a shape stage is chosen per level; the inverse runs at every level
                None if stage.is_shape_stage() => assert_eq!(
                    Level::ALL
                        .iter()
                        .filter(|l| l.shape_stage() == stage)
                        .count(),
                    runs.iter().filter(|&&r| r).count()
                ),
                None => assert!(runs.iter().all(|&r| r), "{stage:?}"),
            }
            assert_eq!(stage.checks_pivots(), stage == EvalStage::Inverse);
        }
    }

    #[test]
    fn checks_report_the_contract_names() {
        assert_eq!(check_pivots([1.0, 2.0]), Ok(()));
        assert_eq!(
            check_pivots([1.0, -0.5, f64::NAN]),
            Err(CheckError::NotPositiveDefinite {
                which: "metric",
                pivot: 1,
                value: -0.5
            })
        );
        assert_eq!(
            check_pivots([1.0, f64::NAN]),
            Err(CheckError::NonFinite { quantity: "metric" })
        );
        assert!(matches!(
            check_pivots([0.0]),
            Err(CheckError::NotPositiveDefinite { pivot: 0, .. })
        ));
        assert_eq!(check_finite(EvalStage::Curvature, [0.0, 1.0]), Ok(()));
        assert_eq!(
            check_finite(EvalStage::Curvature, [0.0, f64::INFINITY]),
            Err(CheckError::NonFinite {
                quantity: "Riemann tensor"
            })
        );
        let names: Vec<_> = EvalStage::ALL.iter().map(|s| s.quantity()).collect();
        assert_eq!(
            names,
            [
                "metric",
                "metric",
                "metric",
                "metric inverse",
                "Christoffel symbols",
                "Riemann tensor",
                "effort metric"
            ]
        );
    }
}
