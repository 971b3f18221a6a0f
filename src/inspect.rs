//! `gaitspline inspect SPEC --shape a1,a2,… [--json]`: a swimmer's connection, metric,
//! Christoffel symbols, Riemann tensor and scalar curvature at one shape, evaluated from the
//! symbolically derived expressions (works for any valid spec file).

use crate::cli::InspectArgs;
use crate::error::{parse_number_list, CliError};
use crate::json::{write_json, JsonOut, SCHEMA_VERSION};
use crate::systems::{derive_spec, load_spec};
use gaitspline_codegen::geometry::{Field, Level};
use gaitspline_codegen::physics;
use serde::Serialize;

/// Everything `inspect` reports.
#[derive(Clone, Debug, Serialize)]
pub struct Inspection {
    /// The format's version ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// The spec's name.
    pub system: String,
    /// The shape (joint angles, rad).
    pub shape: Vec<f64>,
    /// A(r), 3 × n, rows (x, y, θ); ξ = −A ṙ.
    pub connection: Vec<Vec<f64>>,
    /// The metric gᵢⱼ (viscous: drag metric D; perfect fluid: mass metric M).
    pub metric: Vec<Vec<f64>>,
    /// `christoffel[k][i][j]` = Γᵏᵢⱼ.
    pub christoffel: Vec<Vec<Vec<f64>>>,
    /// `riemann[l][i][j][k]` = R_ijkˡ (Lee's convention).
    pub riemann: Vec<Vec<Vec<Vec<f64>>>>,
    /// The scalar curvature gʲᵏ R_ijkⁱ (twice the Gaussian curvature in 2-D).
    pub scalar_curvature: f64,
}

/// Scalar curvature S = gʲᵏ Ric_jk with Ric_jk = Σᵢ R_ijkⁱ, from `riemann[l][i][j][k]` (flat,
/// row-major) and `g_inv` (flat n × n).
pub fn scalar_curvature(n: usize, riemann: &[f64], g_inv: &[f64]) -> f64 {
    let at = |l: usize, i: usize, j: usize, k: usize| riemann[((l * n + i) * n + j) * n + k];
    let mut s = 0.0;
    for j in 0..n {
        for k in 0..n {
            let ric: f64 = (0..n).map(|i| at(i, i, j, k)).sum();
            s += g_inv[j * n + k] * ric;
        }
    }
    s
}

fn nest2(v: &[f64], n: usize) -> Vec<Vec<f64>> {
    v.chunks(n).map(<[f64]>::to_vec).collect()
}

/// Compute the inspection of `args`.
pub fn inspect(args: &InspectArgs) -> Result<Inspection, CliError> {
    let spec = load_spec(&args.spec)?;
    let shape = parse_number_list("--shape", &args.shape)?;
    let n = spec.shape_dim();
    if shape.len() != n {
        return Err(CliError::ShapeLength {
            system: spec.name.clone(),
            expected: n,
            links: spec.body.links,
            got: shape.len(),
        });
    }
    let (connection, metric) =
        physics::evaluate(&spec, &shape).map_err(|e| CliError::Geometry {
            message: e.to_string(),
        })?;
    let derived = derive_spec(&spec)?;
    let store = derived
        .interpret(&shape, Level::Curvature)
        .map_err(|e| CliError::Geometry {
            message: format!("{} at {shape:?}: {e}", spec.name),
        })?;
    let gam = store.field(Field::Christoffel);
    let riem = store.field(Field::Riemann);
    let christoffel = gam.chunks(n * n).map(|m| nest2(m, n)).collect();
    let riemann = riem
        .chunks(n * n * n)
        .map(|t| t.chunks(n * n).map(|m| nest2(m, n)).collect())
        .collect();
    Ok(Inspection {
        schema_version: SCHEMA_VERSION,
        system: spec.name.clone(),
        shape: shape.clone(),
        connection,
        metric,
        christoffel,
        riemann,
        scalar_curvature: scalar_curvature(n, riem, store.field(Field::GInv)),
    })
}

fn fmt_row(row: &[f64]) -> String {
    row.iter()
        .map(|v| format!("{v:>14.6e}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Human-readable rendering.
pub fn render_text(i: &Inspection) -> String {
    let mut s = String::new();
    s.push_str(&format!("system: {}\nshape:  {:?}\n", i.system, i.shape));
    s.push_str("connection A (rows x, y, θ; body twist ξ = −A ṙ):\n");
    for (name, row) in ["x", "y", "θ"].iter().zip(&i.connection) {
        s.push_str(&format!("  {name}  {}\n", fmt_row(row)));
    }
    s.push_str("metric g:\n");
    for row in &i.metric {
        s.push_str(&format!("     {}\n", fmt_row(row)));
    }
    s.push_str("Christoffel symbols Γᵏᵢⱼ (block k, row i, column j):\n");
    for (k, block) in i.christoffel.iter().enumerate() {
        for (r, row) in block.iter().enumerate() {
            let label = if r == 0 {
                format!("k={k}")
            } else {
                String::new()
            };
            s.push_str(&format!("  {label:<4}{}\n", fmt_row(row)));
        }
    }
    s.push_str(&format!("scalar curvature: {:.9e}\n", i.scalar_curvature));
    s.push_str("(use --json for the full Riemann tensor R_ijkˡ, indexed [l][i][j][k])\n");
    s
}

/// Run `inspect`: print text or JSON.
pub fn run(args: &InspectArgs) -> Result<(), CliError> {
    let i = inspect(args)?;
    if args.json {
        write_json(JsonOut::Stdout, "inspection", &i)?;
    } else {
        print!("{}", render_text(&i));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use gaitspline_solver::testgeom::Sphere;
    use gaitspline_solver::{Geometry, GeometryJet};

    #[test]
    fn scalar_curvature_of_the_unit_sphere_is_two() {
        let mut jet = GeometryJet::<f64, 2>::default();
        Sphere
            .eval(&[0.9, 0.3], gaitspline_solver::Level::Curvature, &mut jet)
            .unwrap();
        let flat: Vec<f64> = jet
            .riemann
            .as_flattened()
            .as_flattened()
            .as_flattened()
            .to_vec();
        let s = scalar_curvature(2, &flat, jet.g_inv.as_flattened());
        assert!((s - 2.0).abs() < 1e-12, "{s}");
    }
}
