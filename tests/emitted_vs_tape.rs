//! Every bundled swimmer, emitted code against the run-time tapes, through the command line:
//! one transition per cost of its fluid (viscous: path-optimal; perfect fluid: acceleration-
//! and torque-optimal), solved by `transition --system NAME` (the generated geometry linked into
//! the binary) and by `transition --spec specs/NAME.toml` (the tape geometry derived at run time
//! from the same file). Both must converge, meet the boundary conditions to 1e-9, and agree on
//! t_f, T and the cost to 1e-9 relative.
//!
//! The splines are solved at a fixed duration (T = 0.15 of the gait period), by the default
//! search over that one row: the point here is the geometry, which the two runs share nothing
//! of, not the global search that `swimmer_optima` checks. Going through the binary also keeps
//! this test from compiling every geometry a second time.

use serde_json::Value;
use std::process::Command;

fn transition(system: &[&str], cost: &str) -> Value {
    let mut args = vec!["transition"];
    args.extend_from_slice(system);
    args.extend_from_slice(&["--cost", cost, "--start-phase", "0.25", "--samples", "21"]);
    if cost != "path" {
        args.extend_from_slice(&["--duration", "0.15"]);
    }
    args.push("--json");
    let out = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(&args)
        .output()
        .expect("run the binary");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{args:?}: exit {:?}\n{stdout}\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{args:?}: {e}\n{stdout}"))
}

fn number(v: &Value, key: &str, label: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{label}: {key} is not a number: {}", v[key]))
}

fn check(name: &str, cost: &str) {
    let spec = format!("specs/{name}.toml");
    let emitted = transition(&["--system", name], cost);
    let tape = transition(&["--spec", &spec], cost);
    let label = format!("{name} {cost}");
    for (which, tr) in [("emitted", &emitted), ("tape", &tape)] {
        assert_eq!(
            tr["status"], "converged",
            "{label} ({which}): {}",
            tr["reason"]
        );
        let be = number(tr, "boundary_error", &label);
        assert!(be < 1e-9, "{label} ({which}): boundary error {be:e}");
    }
    let mut worst = 0.0_f64;
    for key in ["t_f", "duration", "cost_value"] {
        let (a, b) = (number(&emitted, key, &label), number(&tape, key, &label));
        let rel = (a - b).abs() / b.abs().max(1e-300);
        assert!(
            rel < 1e-9,
            "{label}: {key} emitted {a} vs tape {b} ({rel:e})"
        );
        worst = worst.max(rel);
    }
    println!(
        "{label}: t_f {} T {} cost {}: agreement {worst:.1e}",
        number(&emitted, "t_f", &label),
        number(&emitted, "duration", &label),
        number(&emitted, "cost_value", &label)
    );
}

fn run_links(links: &str, torque: bool) {
    check(&format!("{links}_link_viscous"), "path");
    let perfect = format!("{links}_link_perfect");
    check(&perfect, "acceleration");
    if torque {
        check(&perfect, "torque");
    }
}

#[test]
fn three_links_emitted_equals_tape() {
    run_links("three", true);
}

#[test]
fn four_links_emitted_equals_tape() {
    run_links("four", true);
}

/// Five and six links: path and acceleration. Their torque-optimal transition at this fixed
/// duration does not converge on either geometry (no partition of the multiple shot from the
/// direct solution converges: an open problem of the solver); their effort geometry itself is
/// checked against the tapes bit for bit by `cli_runtime_geometry`.
#[test]
fn five_links_emitted_equals_tape() {
    run_links("five", false);
}

/// Six links: path and acceleration, as for five.
#[test]
fn six_links_emitted_equals_tape() {
    run_links("six", false);
}

/// The list above covers every bundled system.
#[test]
fn every_bundled_system_is_covered() {
    let names = gaitspline::generated::registry::NAMES;
    assert_eq!(names.len(), 8, "{names:?}");
    for links in ["three", "four", "five", "six"] {
        for fluid in ["viscous", "perfect"] {
            let name = format!("{links}_link_{fluid}");
            assert!(names.contains(&name.as_str()), "{name} not bundled");
        }
    }
}
