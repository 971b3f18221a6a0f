//! The geodesics' grid: the direct scan of `L(t_f)`, the length of the shortest geodesic from
//! the start shape to `φ_d(t_f)`, over a periodic row of target phases.
//!
//! It minimizes the energy of a curve between the two fixed shapes directly
//! ([`crate::ritz::GeodesicEnds`]), which keeps to the shortest branch; shooting the initial
//! velocity instead (the legacy shot scan, `legacy::geodesic_scan`) stalls where a branch
//! folds. The scan's local minima are the candidates of the same polish as the splines'
//! (`polish::geodesic`), from the direct curves' initial velocities; the geodesics have no
//! refine phase (one row: t_f alone is free, and the polish starts from the column itself).

use crate::geometry::Geometry;
use crate::ritz::{GeodesicBasis, GeodesicEnds, Workspace};
use crate::transition::candidate::Candidate;
use crate::transition::landscape::{local_minima, Landscape};
use crate::transition::setup::geodesic::GeodesicSetup;
use core::cell::Cell;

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
pub(crate) fn direct_scan<G: Geometry<N>, const N: usize, const M: usize>(
    setup: &GeodesicSetup<'_, G, N>,
    tf_points: usize,
    lambda: f64,
    evals: &Cell<usize>,
) -> (Landscape, Vec<Candidate>) {
    let sys = &setup.sys;
    let period = sys.target.period;
    let n = 2 * tf_points.max(1);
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
    let candidates = local_minima(&rows)
        .into_iter()
        .filter_map(|(_, i)| {
            let c = coeffs[i].as_ref()?;
            let mut z = vec![tf[i]];
            z.extend(problem(i).start_velocity(c));
            Some(Candidate::single(z))
        })
        .collect();
    (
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
    )
}
