//! The two gaits of the closed-form test metric, `forward` and `turning`, read from the bundled
//! oracle file `tests/data/reference/test_metric_transitions.json` at the workspace root, so
//! that tests and benches solve with exactly its coefficients (every harmonic, every digit)
//! rather than a pasted, rounded copy. Shared by `#[path]` inclusion.

use gaitspline_solver::Gait;
use serde_json::Value;
use std::path::Path;

/// `(forward, turning)` as stored in the reference file (ω = 1, so period 2π).
pub fn reference_gaits() -> (Gait<2>, Gait<2>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/reference/test_metric_transitions.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let json: Value =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let number = |v: &Value, what: &str| -> f64 {
        v.as_f64()
            .unwrap_or_else(|| panic!("{}: {what} is not a number", path.display()))
    };
    let gait = |key: &str, name: &str| -> Gait<2> {
        let g = &json[key];
        let row = |r: &Value, what: &str| -> [f64; 2] {
            match r.as_array().map(Vec::as_slice) {
                Some([a, b]) => [number(a, what), number(b, what)],
                _ => panic!("{}: {key}.{what} is not a pair", path.display()),
            }
        };
        let rows = |k: &str| -> Vec<[f64; 2]> {
            g[k].as_array()
                .unwrap_or_else(|| panic!("{}: {key}.{k} is not an array", path.display()))
                .iter()
                .map(|r| row(r, k))
                .collect()
        };
        Gait {
            name: name.into(),
            period: std::f64::consts::TAU / number(&g["omega"], "omega"),
            offset: row(&g["offset"], "offset"),
            cos: rows("cos"),
            sin: rows("sin"),
        }
    };
    (
        gait("forward_gait", "forward"),
        gait("turning_gait", "turning"),
    )
}
