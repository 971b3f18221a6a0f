//! Path-optimal transitions: the shortest geodesic from the start shape to the target gait,
//! meeting it g-orthogonally.
//!
//! The default search scans `L(t_f)` — the length of the shortest geodesic from the start shape
//! to `φ_d(t_f)` — over a periodic grid of target phases, marching around the period with each
//! node warm-started from its neighbour. It minimizes the energy of a curve between the two
//! fixed shapes directly ([`crate::ritz::GeodesicEnds`]), which keeps to the shortest branch;
//! shooting the initial velocity instead (the shot scan, under [`Search::Landscape`]) stalls
//! where a branch folds. The scan's local minima are then polished on the square shooting
//! system with the orthogonality condition, from the direct curves' initial velocities.

use super::*;
use crate::problem::geodesic as ode;

/// The geodesic shooting problem, scaled, with the weights of its rows.
struct GeodesicSetup<'a, G, const N: usize> {
    sys: GeodesicSystem<'a, Scaled<'a, G>, N>,
    nopts: NewtonOptions,
}

pub(super) fn solve_geodesic<G: Geometry<N>, const N: usize, const M: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    let x0 = from.eval(t0, 0);
    let lambda = metric_scale(geom, &x0, opts)?;
    let sg = Scaled {
        inner: geom,
        lambda,
    };
    let speed_gait = |t: f64| -> Result<f64, TransitionError> {
        cost_rate(&sg, None, &to.eval(t, 0), &to.eval(t, 1), &to.eval(t, 2))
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
    let setup = GeodesicSetup {
        sys: GeodesicSystem {
            geom: &sg,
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
    };
    let mut att = Attempts::new(to.period);
    let extra_evals = Cell::new(0);
    let geometry_evals = Cell::new(0);
    // the shot scan of L(t_f) under the shot landscape, the direct scan under the direct search
    let scan_opts = match &opts.search {
        Search::Landscape(lo) => Some((lo.clone(), false)),
        Search::Ritz(_) => Some((LandscapeOptions::default(), true)),
        Search::Multistart => None,
    };
    let landscape = match &scan_opts {
        Some((lo, direct)) => {
            let (land, candidates) = if *direct {
                // the direct Jacobians seed the N shape lanes only
                direct_scan::<_, N, N>(&setup, lo, lambda, &geometry_evals)?
            } else {
                scan::<_, N, M>(&setup, lo, lambda, &extra_evals)?
            };
            // with `within_limits` every minimum: the best admissible one may lie behind any
            // number of better ones that leave the limits
            let polish = if opts.within_limits {
                candidates.len()
            } else {
                lo.polish
            };
            for (k, z) in candidates.iter().take(polish).enumerate() {
                att.tried += 1;
                let (rep, method) = newton_then_lm::<_, M>(&setup.sys, z, &setup.nopts)?;
                let obj = setup.length(&rep.z);
                att.record(
                    rep,
                    obj,
                    SolveMethod {
                        strategy: Strategy::Landscape,
                        iteration: method,
                        start: k,
                    },
                );
            }
            if att.optima.is_empty() {
                multistart::<_, N, M>(&setup, opts.tf_starts, &mut att)?;
            }
            Some(land)
        }
        None => {
            multistart::<_, N, M>(&setup, opts.tf_starts, &mut att)?;
            None
        }
    };
    finish(
        geom,
        from,
        t0,
        &setup,
        att,
        lambda,
        landscape,
        (extra_evals.get(), geometry_evals.get()),
        opts,
    )
}

impl<G: Geometry<N>, const N: usize> GeodesicSetup<'_, G, N> {
    /// The (scaled) length of the shot from `z = (t_f, v₀)`.
    fn length(&self, z: &[f64]) -> Option<f64> {
        let v0: [f64; N] = core::array::from_fn(|i| z[1 + i]);
        self.sys
            .shoot(v0, |_: &Step<'_, ode::State<f64, N>>| {})
            .ok()
            .map(|(y, _)| y[2][0])
            .filter(|l| l.is_finite())
    }

    /// The straight-line start for target phase `tf`: `v₀ = φ_d(t_f) − x₀`.
    fn straight(&self, tf: f64) -> Vec<f64> {
        let x1 = self.sys.target.eval(tf, 0);
        let mut z = vec![tf];
        z.extend(x1.iter().zip(&self.sys.x0).map(|(a, b)| a - b));
        z
    }
}

/// The scan of `L(t_f)` over the landscape's columns (twice as many as the spline grid's: a
/// geodesic node is cheap). Returns the landscape (one row, physical lengths) and the unknowns
/// of its local minima, best first.
fn scan<G: Geometry<N>, const N: usize, const M: usize>(
    setup: &GeodesicSetup<'_, G, N>,
    lo: &LandscapeOptions,
    lambda: f64,
    evals: &Cell<usize>,
) -> Result<(Landscape, Vec<Vec<f64>>), TransitionError> {
    let period = setup.sys.target.period;
    let n = 2 * lo.tf_points.max(1);
    let tf: Vec<f64> = (0..n).map(|i| period * i as f64 / n as f64).collect();
    let mut value = vec![f64::NAN; n];
    let mut zs: Vec<Option<Vec<f64>>> = vec![None; n];
    let mut solver = node::NodeSolver::new(
        node::NODE_RESIDUAL.max(setup.nopts.tol),
        node::NODE_ITERATIONS,
    );
    let mut node = GeodesicSystem {
        tol: node::node_tolerances(&setup.sys.tol),
        evals: Cell::new(0),
        last_length: Cell::new(f64::NAN),
        ..setup.sys
    };
    // Sweep forward, then backward, around the period: each node is warm-started from the
    // previous one in the sweep (secant predictor, then the node itself) or, on first visit,
    // from the straight line; a node failed once is retried only from a newly solved neighbour.
    let mut tried = vec![false; n];
    for dir in [1_isize, -1] {
        for k in 0..2 * n {
            let i = (k as isize * dir).rem_euclid(n as isize) as usize;
            if zs[i].is_some() {
                continue;
            }
            let prev = zs[(i as isize - dir).rem_euclid(n as isize) as usize].clone();
            let prev2 = zs[(i as isize - 2 * dir).rem_euclid(n as isize) as usize].clone();
            if tried[i] && prev.is_none() {
                continue;
            }
            let tfi = tf[i];
            node.fixed_phase = Some(tfi);
            let mut guesses = Vec::with_capacity(3);
            if let (Some(p), Some(p2)) = (&prev, &prev2) {
                let mut z: Vec<f64> = p.iter().zip(p2).map(|(a, b)| 2.0 * a - b).collect();
                z[0] = tfi;
                guesses.push(z);
            }
            if let Some(p) = &prev {
                let mut z = p.clone();
                z[0] = tfi;
                guesses.push(z);
            }
            if !tried[i] {
                guesses.push(setup.straight(tfi));
            }
            tried[i] = true;
            let mut got = None;
            for z0 in guesses {
                if let Some(z) = solver.solve::<_, M>(&node, &z0)? {
                    got = Some(z);
                    break;
                }
            }
            let l = got
                .as_ref()
                .map(|_| node.last_length.get())
                .filter(|l| l.is_finite());
            if let (Some(z), Some(l)) = (got, l) {
                value[i] = l * lambda.sqrt();
                zs[i] = Some(z);
            }
        }
    }
    let solved = zs.iter().filter(|z| z.is_some()).count();
    let failed = n - solved;
    let grid_evals = node.rhs_evals();
    evals.set(evals.get() + grid_evals);
    let rows = vec![value];
    let candidates = landscape::local_minima(&rows)
        .into_iter()
        .filter_map(|(_, i)| zs[i].clone())
        .collect();
    Ok((
        Landscape {
            t_f: tf,
            duration: Vec::new(),
            value: rows,
            nodes_solved: solved,
            nodes_failed: failed,
            rhs_evals: grid_evals,
            resolution: None,
        },
        candidates,
    ))
}

/// Modes and quadrature nodes of the direct scan's curve family.
/// Six modes on twelve nodes: on the bundled viscous swimmer the scan's lengths are within
/// 1e-5 relative of the shot geodesics' on the same branch (the polish is exact; eight modes
/// found the same optima at 1.3× the cost).
const DIRECT_MODES: usize = 6;
/// See [`DIRECT_MODES`].
const DIRECT_NODES: usize = 12;
/// A column's energy minimization stops once a step lowers the energy by less than this,
/// relatively (the landscape ranks basins; the polish is exact).
const DIRECT_DECREASE: f64 = 1e-9;

/// The direct scan of `L(t_f)`: at each column the energy of a curve from the start shape to
/// `φ_d(t_f)` is minimized over [`crate::ritz::GeodesicEnds`]'s family, marching round the
/// period forward and then backward, each column started from its neighbour's minimizer (the
/// straight segment at the first) and keeping the lower of its two passes. Descent on the energy cannot stall where a shot geodesic branch folds, so
/// the column keeps the shortest geodesic it reaches. Returns the landscape (one row, physical
/// lengths of the direct curves) and the shooting unknowns `(t_f, ẋ(0))` of its local minima,
/// best first.
fn direct_scan<G: Geometry<N>, const N: usize, const M: usize>(
    setup: &GeodesicSetup<'_, G, N>,
    lo: &LandscapeOptions,
    lambda: f64,
    evals: &Cell<usize>,
) -> Result<(Landscape, Vec<Vec<f64>>), TransitionError> {
    use crate::ritz::{GeodesicBasis, GeodesicEnds, Workspace};
    let sys = &setup.sys;
    let period = sys.target.period;
    let n = 2 * lo.tf_points.max(1);
    let tf: Vec<f64> = (0..n).map(|i| period * i as f64 / n as f64).collect();
    let basis = GeodesicBasis::new(DIRECT_MODES, DIRECT_NODES);
    let mut ws = Workspace::default();
    let mut energy = vec![f64::INFINITY; n];
    let mut coeffs: Vec<Option<Vec<f64>>> = vec![None; n];
    let problem = |i: usize| GeodesicEnds {
        geom: sys.geom,
        basis: &basis,
        x0: sys.x0,
        x1: sys.target.eval(tf[i], 0),
    };
    let p = problem(0).unknowns();
    for dir in [1_isize, -1] {
        for k in 0..n {
            let i = (k as isize * dir).rem_euclid(n as isize) as usize;
            let prob = problem(i);
            let prev = coeffs[(i as isize - dir).rem_euclid(n as isize) as usize].clone();
            // the neighbour's minimizer, or the straight segment where there is none yet
            let mut c = prev.unwrap_or_else(|| vec![0.0; p]);
            if let Ok(e) = prob.minimize_to::<M>(&mut c, &mut ws, DIRECT_DECREASE) {
                if e < energy[i] {
                    energy[i] = e;
                    coeffs[i] = Some(c);
                }
            }
        }
    }
    let mut value = vec![f64::NAN; n];
    for (i, c) in coeffs.iter().enumerate() {
        if let Some(c) = c {
            if let Ok(l) = problem(i).length(c, &mut ws) {
                value[i] = l * lambda.sqrt();
            }
        }
    }
    evals.set(evals.get() + ws.evals);
    let solved = value.iter().filter(|v| v.is_finite()).count();
    let rows = vec![value];
    let candidates = landscape::local_minima(&rows)
        .into_iter()
        .filter_map(|(_, i)| {
            let c = coeffs[i].as_ref()?;
            let mut z = vec![tf[i]];
            z.extend(problem(i).start_velocity(c));
            Some(z)
        })
        .collect();
    Ok((
        Landscape {
            t_f: tf,
            duration: Vec::new(),
            value: rows,
            nodes_solved: solved,
            nodes_failed: n - solved,
            rhs_evals: 0,
            resolution: None,
        },
        candidates,
    ))
}

/// The legacy search: Newton (then LM) from straight-line starts at `starts` target phases.
fn multistart<G: Geometry<N>, const N: usize, const M: usize>(
    setup: &GeodesicSetup<'_, G, N>,
    starts: usize,
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    let period = setup.sys.target.period;
    for i in 0..starts {
        let z0 = setup.straight(period * i as f64 / starts as f64);
        att.tried += 1;
        let (rep, method) = newton_then_lm::<_, M>(&setup.sys, &z0, &setup.nopts)?;
        let obj = setup.length(&rep.z);
        att.record(
            rep,
            obj,
            SolveMethod {
                strategy: Strategy::Direct,
                iteration: method,
                start: i,
            },
        );
    }
    Ok(())
}

/// Samples `(τ, state)` of a shot and its end state (if it could be integrated).
type Sampled<const N: usize> = (Vec<(f64, ode::State<f64, N>)>, Option<ode::State<f64, N>>);

/// Sample the geodesic from `z` at `samples` points of τ.
fn sampled<G: Geometry<N>, const N: usize>(
    sys: &GeodesicSystem<'_, G, N>,
    z: &[f64],
    samples: usize,
) -> Sampled<N> {
    let v0: [f64; N] = core::array::from_fn(|i| z[1 + i]);
    let taus: Vec<f64> = (0..samples)
        .map(|i| i as f64 / (samples - 1) as f64)
        .collect();
    let mut states = Vec::new();
    let end = sys
        .shoot(v0, |st: &Step<'_, ode::State<f64, N>>| {
            collect_samples(&taus, st, &mut states);
        })
        .ok()
        .map(|(y, _)| y);
    (states, end)
}

#[allow(clippy::too_many_arguments)]
fn finish<G: Geometry<N>, const N: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    setup: &GeodesicSetup<'_, G, N>,
    mut att: Attempts,
    lambda: f64,
    landscape: Option<Landscape>,
    (extra_evals, geometry_evals): (usize, usize),
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    let sys = &setup.sys;
    let (x0, to) = (sys.x0, sys.target);
    let mut jet0 = GeometryJet::<f64, N>::default();
    geom.eval(&x0, Level::Metric, &mut jet0)
        .map_err(|e| TransitionError::Geometry(e.to_string()))?;
    // The reported duration: the length at the current gait's metric speed (T = L at rest).
    let s0 = inner(&jet0.g, &from.eval(t0, 1), &from.eval(t0, 1)).sqrt();
    let duration_of = |length: f64| {
        if !length.is_finite() {
            f64::NAN
        } else if s0 > 0.0 {
            length / s0
        } else {
            length
        }
    };
    let found = att.sorted();
    let mut checked = Vec::with_capacity(found.len());
    let mut optima: Vec<LocalOptimum> = found
        .iter()
        .map(|f| {
            let (states, _) = sampled(sys, &f.rep.z, spline::LIMIT_SAMPLES);
            let residual = spline::recomputed_norm(sys, &f.rep.z);
            let length = f.objective * lambda.sqrt();
            let leaves = spline::leaves_limits(geom, states.iter().map(|(_, y)| y[0]));
            // the one rule, on this optimum (a geodesic has no torque or acceleration)
            let c = Checked {
                failure: None,
                check: Recomputed {
                    residual: residual.clone(),
                    tol: opts.residual_tol,
                    duration: duration_of(length),
                    duration_limit: f64::INFINITY,
                    t_f: f.rep.z[0],
                    violated: enforced_violation(opts.enforce_limits, leaves, false, false),
                },
            };
            let converged = c.status() == Status::Converged;
            checked.push(c);
            LocalOptimum {
                value: length,
                cost: length,
                t_f: wrap_phase(f.rep.z[0], to.period),
                duration: duration_of(length),
                leaves_joint_limits: leaves,
                converged,
                residual_norm: residual.unwrap_or(f64::NAN),
                chosen: false,
            }
        })
        .collect();
    let (rep, method, solver_failure) =
        spline::pick(&found, &mut optima, &checked, &mut att, N + 1, opts);
    let z = rep.z.clone();
    let tf = z[0];
    let (states, end) = sampled(sys, &z, opts.samples);
    let (y1, length_scaled) = match end {
        Some(y) => (y, y[2][0]),
        None => ([[f64::NAN; N]; 3], f64::NAN),
    };
    let length = length_scaled * lambda.sqrt();
    let duration = duration_of(length);
    let mut traj = Trajectory::default();
    let mut es = Vec::with_capacity(states.len());
    let mut jet = GeometryJet::<f64, N>::default();
    for (tau, y) in &states {
        if sys.geom.eval(&y[0], Level::Christoffel, &mut jet).is_err() {
            // the speed is unknown there: the drift cannot be bounded
            es.push(f64::NAN);
            continue;
        }
        let e = inner(&jet.g, &y[1], &y[1]);
        es.push(e);
        let rdot: Vec<f64> = y[1].iter().map(|v| v / duration).collect();
        traj.t.push(tau * duration);
        traj.r.push(row(&y[0]));
        traj.rdot.push(rdot);
        traj.acceleration.push(vec![0.0; N]);
        traj.torque.push(vec![0.0; N]);
        traj.cost_rate.push(e.sqrt() * lambda.sqrt() / duration);
    }
    let phi = to.eval(tf, 0);
    let phid = to.eval(tf, 1);
    let mut jet1 = GeometryJet::<f64, N>::default();
    let ortho = if sys.geom.eval(&y1[0], Level::Metric, &mut jet1).is_ok() {
        let nv = inner(&jet1.g, &y1[1], &y1[1]).sqrt();
        let nd = inner(&jet1.g, &phid, &phid).sqrt();
        inner(&jet1.g, &y1[1], &phid) / (nv * nd).max(1e-300)
    } else {
        f64::NAN
    };
    let mut residual: Vec<f64> = (0..N).map(|k| y1[0][k] - phi[k]).collect();
    residual.push(ortho);
    let boundary_error = crate::shoot::newton::max_abs(residual.iter().copied());
    let e0 = es.first().copied().unwrap_or(f64::NAN);
    let drift = super::spline_finish::h_drift(e0, &es);
    let (joints, torque_x, acc_x) = limit_flags(geom, &traj, opts);
    let check = Recomputed {
        residual: spline::recomputed_norm(sys, &z),
        tol: opts.residual_tol,
        duration,
        duration_limit: f64::INFINITY,
        t_f: tf,
        violated: enforced_violation(opts.enforce_limits, joints, torque_x, acc_x),
    };
    let status = decide_status(solver_failure, &check);
    // the reported optimum's flag by the same rule on the reported trajectory
    if let Some(o) = optima.iter_mut().find(|o| o.chosen) {
        o.converged = decide_status(None, &check) == Status::Converged;
    }
    Ok(Transition {
        status,
        cost_kind: CostKind::Path,
        formulation: opts.formulation,
        t0,
        t_f: wrap_phase(tf, to.period),
        t_f_unwrapped: tf,
        duration,
        cost: length,
        time_penalty: 0.0,
        objective: length,
        boundary_residual: residual,
        boundary_error,
        transversality: [0.0, ortho],
        hamiltonian: e0,
        h_drift: drift,
        iterations: att.iterations,
        rhs_evals: sys.rhs_evals() + extra_evals,
        geometry_evals,
        starts_tried: att.tried,
        solutions_found: att.found,
        method,
        metric_scale: lambda,
        integration_rtol: sys.tol.rtol,
        leaves_joint_limits: joints,
        exceeds_torque_limit: torque_x,
        exceeds_acceleration_limit: acc_x,
        max_torque: 0.0,
        max_acceleration: 0.0,
        local_optima: optima,
        landscape,
        unknowns: z,
        trajectory: traj,
    })
}
