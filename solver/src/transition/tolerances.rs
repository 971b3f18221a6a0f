//! The one tolerance factory: the integration and residual tolerances of every stage of a
//! transition search, derived from the options' own.
//!
//! | stage | integration (from the options' `rtol`, `atol`, `max_steps`) | residual |
//! |---|---|---|
//! | [`Stage::Node`] (a node of the shot landscape) | `rtol ≥ 1e-6`, `atol ≥ 1e-8`, at most [`LOOSE_MAX_STEPS`] steps | [`NODE_RESIDUAL`] |
//! | [`Stage::Loose`] (the first phase of every shot) | `rtol ≥ 1e-8`, `atol ≥ 1e-10`, at most [`LOOSE_MAX_STEPS`] steps | [`LOOSE_RESIDUAL`] |
//! | full (the polish and every verification) | the options' own | the options' |
//! | [`Stage::Fine`] (a polish that stalled at full) | `1e-2 ×` the options', `rtol ≥ 1e-14`, `atol ≥ 1e-16` | the options' |
//!
//! Why the fine stage exists: the single shot at full tolerance integrates the whole arc from
//! the initial costates, and a long costate arc amplifies the integrator's error at its end. On
//! the six-link perfect-fluid torque transition from t₀ = P/3 (T ≈ 0.61 P) the polish at
//! `rtol = 1e-11` stalls with boundary residuals of 2·10⁻⁸, and at `1e-13` it converges to
//! 6·10⁻¹⁰. A polish that stalls is therefore repeated at [`Stage::Fine`]
//! (`SplineSetup::run_with`), and the finish describes each solution on the integration that
//! verifies it (`finish::verify::verifying`).

use crate::ode::Tolerances;

/// Step limit of the loose stages (a converging shot takes tens of steps; run-away shots are
/// abandoned early).
pub(crate) const LOOSE_MAX_STEPS: usize = 5_000;

/// The residual tolerance of the loose first phase of every solve.
pub(crate) const LOOSE_RESIDUAL: f64 = 1e-6;

/// Residual tolerance of a node of the shot landscape: well above the integration error of
/// [`Stage::Node`], so that Newton never stalls on integrator noise.
pub(crate) const NODE_RESIDUAL: f64 = 1e-5;

/// How much tighter than the options' tolerances a stalled polish integrates.
const FINE_FACTOR: f64 = 1e-2;

/// The tightest relative tolerance used: below it DOPRI5's extra steps add more rounding than
/// they remove.
const FINEST_RTOL: f64 = 1e-14;

/// A stage of the search whose integration tolerances differ from the options' own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Stage {
    /// A node of the shot landscape (legacy): the landscape only has to rank basins.
    Node,
    /// The loose first phase of every shot of the square system, and the multiple shot.
    Loose,
    /// The repeat of a polish that stalled at the options' tolerances.
    Fine,
}

/// `rtol = max(factor · rtol, rtol_floor)`, the same for `atol`, and at most `max_steps`.
struct Scaling {
    factor: f64,
    rtol_floor: f64,
    atol_floor: f64,
    max_steps: usize,
}

impl Stage {
    fn scaling(self) -> Scaling {
        match self {
            Self::Node => Scaling {
                factor: 1.0,
                rtol_floor: 1e-6,
                atol_floor: 1e-8,
                max_steps: LOOSE_MAX_STEPS,
            },
            Self::Loose => Scaling {
                factor: 1.0,
                rtol_floor: 1e-8,
                atol_floor: 1e-10,
                max_steps: LOOSE_MAX_STEPS,
            },
            Self::Fine => Scaling {
                factor: FINE_FACTOR,
                rtol_floor: FINEST_RTOL,
                atol_floor: FINEST_RTOL * 1e-2,
                max_steps: usize::MAX,
            },
        }
    }

    /// The integration tolerances of this stage for the options' tolerances `tight`.
    pub(crate) fn integration(self, tight: &Tolerances) -> Tolerances {
        let s = self.scaling();
        Tolerances {
            rtol: (tight.rtol * s.factor).max(s.rtol_floor),
            atol: (tight.atol * s.factor).max(s.atol_floor),
            max_steps: tight.max_steps.min(s.max_steps),
            ..*tight
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Stage, LOOSE_MAX_STEPS};
    use crate::ode::Tolerances;

    /// The three factories this one replaced, verbatim.
    fn node_tolerances(tight: &Tolerances) -> Tolerances {
        Tolerances {
            rtol: tight.rtol.max(1e-6),
            atol: tight.atol.max(1e-8),
            max_steps: tight.max_steps.min(LOOSE_MAX_STEPS),
            ..*tight
        }
    }
    fn loose_tolerances(tight: &Tolerances) -> Tolerances {
        Tolerances {
            rtol: tight.rtol.max(1e-8),
            atol: tight.atol.max(1e-10),
            max_steps: tight.max_steps.min(LOOSE_MAX_STEPS),
            ..*tight
        }
    }
    fn fine_tolerances(tight: &Tolerances) -> Tolerances {
        Tolerances {
            rtol: (tight.rtol * 1e-2).max(1e-14),
            atol: (tight.atol * 1e-2).max(1e-14 * 1e-2),
            ..*tight
        }
    }

    #[test]
    fn each_stage_is_the_factory_it_replaced() {
        let cases = [
            Tolerances::default(),
            Tolerances::default().with_tolerances(1e-13, 1e-15),
            Tolerances::default().with_tolerances(1e-5, 1e-7),
            Tolerances {
                max_steps: 1_000,
                h_init: Some(1e-3),
                h_min: 1e-9,
                ..Tolerances::default().with_tolerances(3e-9, 7e-11)
            },
        ];
        for t in &cases {
            assert_eq!(Stage::Node.integration(t), node_tolerances(t), "{t:?}");
            assert_eq!(Stage::Loose.integration(t), loose_tolerances(t), "{t:?}");
            assert_eq!(Stage::Fine.integration(t), fine_tolerances(t), "{t:?}");
        }
    }

    #[test]
    fn fine_tolerances_are_a_hundred_times_tighter_down_to_the_floor() {
        let t = Stage::Fine.integration(&Tolerances::default());
        assert_eq!((t.rtol, t.atol), (1e-11 * 1e-2, 1e-12 * 1e-2));
        assert_eq!(t.max_steps, Tolerances::default().max_steps);
        let t = Stage::Fine.integration(&Tolerances::default().with_tolerances(1e-13, 1e-15));
        assert_eq!((t.rtol, t.atol), (1e-14, 1e-16));
    }
}
