//! The geodesic problem (path-optimal transitions) as set up for one transition: the scaled
//! shooting system in `z = (t_f, v₀)` with the weight of its orthogonality row, and the
//! Newton options of its polish.

use crate::gait::Gait;
use crate::geometry::Geometry;
use crate::ode::Step;
use crate::problem::geodesic as ode;
use crate::problem::wrap::Scaled;
use crate::shoot::newton::{Method, NewtonOptions};
use crate::shoot::systems::{cost_rate, GeodesicSystem};
use crate::transition::options::TransitionOptions;
use crate::transition::report::TransitionError;
use crate::transition::setup::search_box;
use core::cell::Cell;

/// The geodesic shooting problem, scaled, with the weights of its rows.
pub(crate) struct GeodesicSetup<'a, G, const N: usize> {
    pub(crate) sys: GeodesicSystem<'a, Scaled<'a, G>, N>,
    pub(crate) nopts: NewtonOptions,
}

impl<'a, G: Geometry<N>, const N: usize> GeodesicSetup<'a, G, N> {
    /// The set-up on the scaled geometry `sg` from the start shape `x0` (on `from`) to `to`.
    ///
    /// # Errors
    /// [`TransitionError::Geometry`] where the target gait's speed cannot be evaluated.
    pub(crate) fn new(
        sg: &'a Scaled<'a, G>,
        x0: [f64; N],
        from: &Gait<N>,
        to: &'a Gait<N>,
        opts: &TransitionOptions,
    ) -> Result<Self, TransitionError> {
        let speed_gait = |t: f64| -> Result<f64, TransitionError> {
            cost_rate(sg, None, &to.eval(t, 0), &to.eval(t, 1), &to.eval(t, 2))
                .map_err(|e| TransitionError::Geometry(e.to_string()))
        };
        // Orthogonality row weight: 1 / (typical |φ̇_d|_g · chord).
        let mut chord = 0.0_f64;
        let mut speed = 0.0_f64;
        for i in 0..8 {
            let t = to.period * i as f64 / 8.0;
            let x1 = to.eval(t, 0);
            chord = chord.max(
                x0.iter()
                    .zip(&x1)
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>()
                    .sqrt(),
            );
            speed = speed.max(speed_gait(t)?);
        }
        let w_o = 1.0 / (speed.max(1e-12) * chord.max(1e-3) * 2.0);
        let mut nopts = NewtonOptions::new(Method::Newton);
        nopts.tol = opts.residual_tol;
        nopts.max_iterations = opts.max_iterations;
        nopts.max_step = vec![to.period / 8.0];
        Ok(Self {
            sys: GeodesicSystem {
                geom: sg,
                x0,
                target: to,
                tol: opts.ode,
                x_box: search_box(from, to),
                w_x: 1.0,
                w_o,
                fixed_phase: None,
                evals: Cell::new(0),
                last_length: Cell::new(f64::NAN),
            },
            nopts,
        })
    }

    /// The (scaled) length of the shot from `z = (t_f, v₀)`.
    pub(crate) fn length(&self, z: &[f64]) -> Option<f64> {
        let v0: [f64; N] = core::array::from_fn(|i| z[1 + i]);
        self.sys
            .shoot(v0, |_: &Step<'_, ode::State<f64, N>>| {})
            .ok()
            .map(|(y, _)| y[2][0])
            .filter(|l| l.is_finite())
    }

    /// The straight-line start for target phase `tf`: `v₀ = φ_d(t_f) − x₀`.
    pub(crate) fn straight(&self, tf: f64) -> Vec<f64> {
        let x1 = self.sys.target.eval(tf, 0);
        let mut z = vec![tf];
        z.extend(x1.iter().zip(&self.sys.x0).map(|(a, b)| a - b));
        z
    }
}
