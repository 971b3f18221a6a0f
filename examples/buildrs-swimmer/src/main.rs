//! Example of the `build.rs` way in: `build.rs` runs `gaitspline_codegen::Builder` on
//! `specs/four_link_tapered.toml`, and the generated type is `include!`d here.
//!
//! `cargo run -p buildrs-swimmer -- 0.3 -0.2 0.5` prints the drag metric at that shape (three
//! joint angles in radians; default `0.3 -0.2 0.5`).

use gaitspline_solver::{Geometry, GeometryJet, Level};

include!(concat!(env!("OUT_DIR"), "/four_link_tapered.rs"));

/// Shape dimension of the example swimmer (four links, three joints).
const N: usize = 3;

/// Why the command line was rejected.
#[derive(Debug)]
enum ArgError {
    Count(usize),
    NotANumber(String),
}

impl std::fmt::Display for ArgError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ArgError::Count(n) => write!(f, "expected {N} joint angles, got {n}"),
            ArgError::NotANumber(s) => write!(f, "joint angle `{s}` is not a finite number"),
        }
    }
}

/// The shape from the command line (none: the default shape).
fn parse_shape(args: &[String]) -> Result<[f64; N], ArgError> {
    if args.is_empty() {
        return Ok([0.3, -0.2, 0.5]);
    }
    if args.len() != N {
        return Err(ArgError::Count(args.len()));
    }
    let mut r = [0.0; N];
    for (x, a) in r.iter_mut().zip(args) {
        *x = a
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| ArgError::NotANumber(a.clone()))?;
    }
    Ok(r)
}

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let r = match parse_shape(&args) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return std::process::ExitCode::FAILURE;
        }
    };
    let swimmer = FourLinkTapered;
    let mut jet = GeometryJet::<f64, N>::default();
    if let Err(e) = swimmer.eval(&r, Level::Metric, &mut jet) {
        eprintln!("error: {e}");
        return std::process::ExitCode::FAILURE;
    }
    let info = swimmer.info();
    println!(
        "{} ({} links, {:?}) at r = {r:?}",
        info.name, info.links, info.fluid
    );
    println!("metric g:");
    for row in &jet.g {
        let cells: Vec<String> = row.iter().map(|x| format!("{x:>12.6}")).collect();
        println!("  [{}]", cells.join(" "));
    }
    std::process::ExitCode::SUCCESS
}

#[cfg(test)]
mod tests;
