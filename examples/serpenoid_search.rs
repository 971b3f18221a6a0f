//! Grid search behind the bundled serpenoid gaits of the 4- to 12-link swimmers
//! (`specs/gaits/{four,five,six,seven,eight,nine,ten,eleven,twelve}_link.toml`; the method is
//! described in `docs/gaits.md`).
//!
//! ```text
//! cargo run --release --features gait-search --example serpenoid_search [-- four_link five_link … ten_link]
//! cargo run --release --features gait-search --example serpenoid_search -- eleven_link twelve_link
//! ```
//!
//! The program is behind the feature `gait-search`, so that the test command (it builds the
//! examples) does not compile it.
//!
//! For each swimmer the perfect-fluid spec (`specs/<n>_link_perfect.toml` for four to six links,
//! `specs/large/<n>_link_perfect.toml` for seven to twelve) is derived at run time into the
//! command line's tape geometry. The forward gait is the travelling wave
//! `αⱼ(t) = A sin(ωt + φ − j·lag)`, `j = 0 … N−2` from the tail joint, period 1. Each candidate
//! `(A, lag)` is played for one period from phase 0 (φ = 0), the body pose is integrated with
//! [`reconstruct`], and the score is the length of the net displacement (signed by its x
//! component) divided by the length of the shape path in the mass metric,
//! `L = ∫ √(ṙᵀ M ṙ) dt`; candidates whose non-adjacent links touch are skipped. A coarse grid
//! is followed by a finer one around the coarse winner. The start phase φ is then set so that
//! one cycle moves the body along +x of its start frame. The turning gait adds one bias `b` to
//! every joint of that wave; `b` is chosen on a grid for the largest left turn per unit path
//! length, `θ / L`, with `|b| + A` inside the joint limits less the margin and no contact.
//!
//! The program prints the grids, both winners, their displacements in both fluids and the
//! gaits-file coefficients, so the bundled files can be checked against a fresh run.

use gaitspline::codegen::frontend;
use gaitspline::codegen::spec::Spec;
use gaitspline::solver::{reconstruct, Gait, Geometry, GeometryJet, Level, Pose};
use gaitspline::tape_geometry::TapeGeometry;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Margin kept from every joint limit, in radians.
const MARGIN: f64 = 0.25;
/// Samples per period when scoring a gait (the pose reconstruction with rates is fourth order
/// in the step; the periodic trapezoid rule for `L` converges spectrally).
const SAMPLES: usize = 400;
/// Shapes per period checked for self-contact.
const CONTACT_SAMPLES: usize = 200;

/// One period of a gait played from phase 0 on a geometry.
#[derive(Clone, Copy, Debug)]
struct Cycle {
    /// Net pose after one period, from the identity.
    net: Pose,
    /// Path length in the metric, `∫ √(ṙᵀ g ṙ) dt`.
    length: f64,
    /// Energy-type cost `∫ ṙᵀ g ṙ dt`.
    energy: f64,
    /// Largest `|αⱼ|` at the samples.
    max_abs: f64,
}

/// A serpenoid wave `αⱼ(t) = bias + A sin(ωt + phase − j·lag)`, `j = 0 …` from the tail joint.
#[derive(Clone, Copy, Debug)]
struct Wave {
    amplitude: f64,
    lag: f64,
    phase: f64,
    bias: f64,
}

impl Wave {
    /// As a gait of period 1 with first-harmonic coefficients:
    /// `A sin(ωt + ψⱼ) = A sin ψⱼ cos ωt + A cos ψⱼ sin ωt`, `ψⱼ = phase − j·lag`.
    fn gait<const N: usize>(&self, name: &str) -> Gait<N> {
        let psi = |j: usize| self.phase - j as f64 * self.lag;
        Gait {
            name: name.to_owned(),
            period: 1.0,
            offset: [self.bias; N],
            cos: vec![core::array::from_fn(|j| self.amplitude * psi(j).sin())],
            sin: vec![core::array::from_fn(|j| self.amplitude * psi(j).cos())],
        }
    }
}

/// Play `gait` for one period on `geom` with `samples` steps.
fn cycle<G: Geometry<N>, const N: usize>(geom: &G, gait: &Gait<N>, samples: usize) -> Cycle {
    let period = gait.period;
    let t: Vec<f64> = (0..=samples)
        .map(|i| period * i as f64 / samples as f64)
        .collect();
    let r: Vec<[f64; N]> = t.iter().map(|&s| gait.eval(s, 0)).collect();
    let rdot: Vec<[f64; N]> = t.iter().map(|&s| gait.eval(s, 1)).collect();
    let poses = reconstruct(geom, &r, &rdot, &t, Pose::IDENTITY);
    let net = poses.last().copied().unwrap_or(Pose::IDENTITY);
    let mut jet = GeometryJet::<f64, N>::default();
    let (mut length, mut energy, mut max_abs) = (0.0, 0.0, 0.0_f64);
    let dt = period / samples as f64;
    // Periodic trapezoid rule: samples 0 … samples−1 (the last repeats the first).
    for (ri, vi) in r.iter().zip(&rdot).take(samples) {
        geom.eval(ri, Level::Metric, &mut jet)
            .unwrap_or_else(|e| panic!("metric at {ri:?}: {e}"));
        let mut q = 0.0;
        for (a, row) in vi.iter().zip(&jet.g) {
            for (b, gab) in vi.iter().zip(row) {
                q += a * gab * b;
            }
        }
        length += q.max(0.0).sqrt() * dt;
        energy += q * dt;
        max_abs = ri.iter().fold(max_abs, |m, a| m.max(a.abs()));
    }
    Cycle {
        net,
        length,
        energy,
        max_abs,
    }
}

/// The spec's run-time tape geometry (the path of `--spec FILE`).
fn tape_geometry<const N: usize>(spec: &Spec) -> TapeGeometry<N> {
    let derived = frontend::derive(spec)
        .unwrap_or_else(|e| panic!("{}: {e}", spec.name))
        .geometry;
    let fluid = spec.fluid.fluid();
    let limits = spec
        .actuation
        .joint_limits
        .as_ref()
        .and_then(|l| <[[f64; 2]; N]>::try_from(l.as_slice()).ok());
    TapeGeometry::new(
        derived,
        &spec.name,
        spec.body.links,
        fluid,
        limits,
        &spec.actuation.cometric,
    )
    .unwrap_or_else(|e| panic!("{}: {e}", spec.name))
}

/// The body's link centre lines at a shape: `(tail end, head end)` per link, tail first, the
/// tail link along +x from the origin (the frame does not matter for contact).
fn centre_lines<const N: usize>(lengths: &[f64], r: &[f64; N]) -> Vec<([f64; 2], [f64; 2])> {
    let (mut p, mut heading) = ([0.0, 0.0], 0.0);
    let mut out = Vec::with_capacity(lengths.len());
    for (i, &l) in lengths.iter().enumerate() {
        if i > 0 {
            heading += r[i - 1];
        }
        let q = [p[0] + l * heading.cos(), p[1] + l * heading.sin()];
        out.push((p, q));
        p = q;
    }
    out
}

/// Distance from point `p` to segment `ab`.
fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let s = if len2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - s * d[0]).hypot(p[1] - a[1] - s * d[1])
}

/// Distance between segments `ab` and `cd` (0 when they cross).
fn segment_distance(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    let cross = |o: [f64; 2], p: [f64; 2], q: [f64; 2]| {
        (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
    };
    let (d1, d2) = (cross(a, b, c), cross(a, b, d));
    let (d3, d4) = (cross(c, d, a), cross(c, d, b));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0;
    }
    point_segment(a, c, d)
        .min(point_segment(b, c, d))
        .min(point_segment(c, a, b))
        .min(point_segment(d, a, b))
}

/// Whether two non-adjacent links come closer than the sum of their half-widths (semi-minor
/// axes `aspect_ratio · l / 2`) at any of `samples` shapes of the gait's period: the
/// centre-line test is conservative for ellipses, which are no wider than that anywhere.
fn self_contact<const N: usize>(spec: &Spec, gait: &Gait<N>, samples: usize) -> bool {
    let rel = &spec.body.link_lengths;
    let sum: f64 = rel.iter().sum();
    let lengths: Vec<f64> = rel
        .iter()
        .map(|l| spec.body.total_length * l / sum)
        .collect();
    let half_width: Vec<f64> = lengths
        .iter()
        .map(|l| spec.body.aspect_ratio * l / 2.0)
        .collect();
    (0..samples).any(|i| {
        let r = gait.eval(gait.period * i as f64 / samples as f64, 0);
        let lines = centre_lines(&lengths, &r);
        (0..lines.len()).any(|i| {
            (i + 2..lines.len()).any(|k| {
                let (a, b) = lines[i];
                let (c, d) = lines[k];
                segment_distance(a, b, c, d) < half_width[i] + half_width[k]
            })
        })
    })
}

/// The tightest `|α|` bound of the spec's joint limits, less [`MARGIN`].
fn amplitude_bound(spec: &Spec) -> f64 {
    let limits = spec.actuation.joint_limits.as_deref().unwrap_or(&[]);
    limits
        .iter()
        .map(|[lo, hi]| (-lo).min(*hi))
        .fold(PI, f64::min)
        - MARGIN
}

/// `n` evenly spaced values from `lo` to `hi` inclusive.
fn grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// The forward score of a cycle: the net displacement's length per unit path length, signed
/// by its x component (headward > 0). With no net rotation (the unbiased wave has none) the
/// length does not depend on the phase the cycle starts at, whereas x alone does.
fn forward_score(c: &Cycle) -> f64 {
    c.net.x.signum() * c.net.x.hypot(c.net.y) / c.length
}

/// Best [`forward_score`] over the (A, lag) grid at phase 0: (score, A, lag, skipped), where
/// `skipped` counts the candidates with self-contact, which are not scored.
fn search_forward<G: Geometry<N>, const N: usize>(
    spec: &Spec,
    geom: &G,
    amplitudes: &[f64],
    lags: &[f64],
) -> (f64, f64, f64, usize) {
    let mut best = (f64::NEG_INFINITY, 0.0, 0.0, 0);
    for &amplitude in amplitudes {
        for &lag in lags {
            let gait = Wave {
                amplitude,
                lag,
                phase: 0.0,
                bias: 0.0,
            }
            .gait::<N>("forward");
            if self_contact(spec, &gait, CONTACT_SAMPLES) {
                best.3 += 1;
                continue;
            }
            let score = forward_score(&cycle(geom, &gait, SAMPLES));
            if score > best.0 {
                best = (score, amplitude, lag, best.3);
            }
        }
    }
    best
}

/// The start phase in (−π, π] at which the cycle's net displacement points along +x of the
/// start frame (y = 0, x > 0): a 1° grid, then bisection on y.
fn align_phase<G: Geometry<N>, const N: usize>(geom: &G, wave: Wave) -> f64 {
    let net = |phase: f64| cycle(geom, &Wave { phase, ..wave }.gait::<N>("forward"), SAMPLES).net;
    let phases: Vec<f64> = (0..=360)
        .map(|i| (-180.0 + i as f64).to_radians())
        .collect();
    let nets: Vec<Pose> = phases.iter().map(|&p| net(p)).collect();
    let mut best: Option<f64> = None;
    for i in 0..360 {
        let (p0, p1) = (phases[i], phases[i + 1]);
        let (n0, n1) = (nets[i], nets[i + 1]);
        if n0.y * n1.y > 0.0 || n0.x <= 0.0 || n1.x <= 0.0 {
            continue;
        }
        let (mut lo, mut hi, mut ylo) = (p0, p1, n0.y);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            let ym = net(mid).y;
            if ym * ylo > 0.0 {
                lo = mid;
                ylo = ym;
            } else {
                hi = mid;
            }
        }
        let p = 0.5 * (lo + hi);
        // Of several roots, the one nearest phase 0.
        if best.is_none_or(|q| p.abs() < q.abs()) {
            best = Some(p);
        }
    }
    best.unwrap_or(0.0)
}

fn report<G: Geometry<N>, const N: usize>(label: &str, geom: &G, gait: &Gait<N>) {
    let c = cycle(geom, gait, 4 * SAMPLES);
    println!(
        "    {label:<9} {:<8} x {:+.6}  y {:+.6}  θ {:+.6}  L {:.6}  E {:.6}  x/L {:+.6}  θ/L {:+.6}  max|α| {:.4}",
        gait.name,
        c.net.x,
        c.net.y,
        c.net.theta,
        c.length,
        c.energy,
        c.net.x / c.length,
        c.net.theta / c.length,
        c.max_abs
    );
}

/// The gait with its coefficients rounded to the 5 decimals the gaits files carry, so that
/// what is reported is what is bundled.
fn rounded<const N: usize>(mut g: Gait<N>) -> Gait<N> {
    // `+ 0.0` turns −0.0 into 0.0.
    let r = |x: &mut f64| *x = (*x * 1e5).round() / 1e5 + 0.0;
    g.offset.iter_mut().for_each(r);
    g.cos
        .iter_mut()
        .chain(g.sin.iter_mut())
        .flatten()
        .for_each(r);
    g
}

fn print_gait<const N: usize>(g: &Gait<N>) {
    let row = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.5}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!("    [[gait]]");
    println!("    name = \"{}\"", g.name);
    println!("    period = {:.1}", g.period);
    println!("    offset = [{}]", row(&g.offset));
    println!("    cos = [[{}]]", row(&g.cos[0]));
    println!("    sin = [[{}]]", row(&g.sin[0]));
}

fn run<const N: usize>(root: &Path, dir: &str, stem: &str) {
    let load = |fluid: &str| {
        let path: PathBuf = root.join(format!("{dir}/{stem}_{fluid}.toml"));
        frontend::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    };
    let perfect_spec = load("perfect");
    let viscous_spec = load("viscous");
    let perfect = tape_geometry::<N>(&perfect_spec);
    let viscous = tape_geometry::<N>(&viscous_spec);
    let bound = amplitude_bound(&perfect_spec);
    println!("{stem} ({N} joints), |α| ≤ {bound:.2} rad (limits less {MARGIN} rad)");

    // Coarse grid: A ∈ [0.05, bound] in steps of 0.05; lag ∈ [−180°, 175°] in steps of 5°.
    let steps = ((bound - 0.05) / 0.05 + 1e-9).floor() as usize + 1;
    let amplitudes: Vec<f64> = (0..steps).map(|i| 0.05 * (i + 1) as f64).collect();
    let lags: Vec<f64> = (0..72)
        .map(|i| (-180.0 + 5.0 * i as f64).to_radians())
        .collect();
    let (s0, a0, l0, skipped) = search_forward(&perfect_spec, &perfect, &amplitudes, &lags);
    println!(
        "  coarse: A 0.05..{:.2} step 0.05 ({}) × lag −180°..175° step 5° (72), {skipped} with self-contact skipped: best |Δp|/L {s0:.6} at A {a0:.3}, lag {:.1}°",
        amplitudes.last().copied().unwrap_or(0.0),
        amplitudes.len(),
        l0.to_degrees()
    );
    // Fine grid: ±0.05 in A (step 0.005) and ±5° in lag (step 0.5°) around the coarse winner.
    let fine_a: Vec<f64> = grid(a0 - 0.05, a0 + 0.05, 21)
        .into_iter()
        .filter(|a| *a > 0.0 && *a <= bound + 1e-12)
        .collect();
    let fine_l: Vec<f64> = grid(l0.to_degrees() - 5.0, l0.to_degrees() + 5.0, 21)
        .into_iter()
        .map(f64::to_radians)
        .collect();
    let (s1, a1, l1, skipped) = search_forward(&perfect_spec, &perfect, &fine_a, &fine_l);
    println!(
        "  fine:   A {:.3}..{:.3} step 0.005 × lag {:.1}°..{:.1}° step 0.5°, {skipped} skipped: best |Δp|/L {s1:.6} at A {a1:.3}, lag {:.1}°",
        fine_a.first().copied().unwrap_or(0.0),
        fine_a.last().copied().unwrap_or(0.0),
        l0.to_degrees() - 5.0,
        l0.to_degrees() + 5.0,
        l1.to_degrees()
    );
    let wave = Wave {
        amplitude: a1,
        lag: l1,
        phase: 0.0,
        bias: 0.0,
    };
    // Start phase rounded to 0.01°, as documented.
    let phase = (align_phase(&perfect, wave).to_degrees() * 100.0).round() / 100.0;
    println!("  start phase with the net displacement along +x: {phase:.2}°");
    let wave = Wave {
        phase: phase.to_radians(),
        ..wave
    };
    let forward = rounded(wave.gait::<N>("forward"));

    // Turning: one bias on every joint, |b| ≤ bound − A in steps of 0.01.
    let b_max = bound - a1;
    let k_max = (b_max / 0.01 + 1e-9).floor() as i32;
    let biases: Vec<f64> = (-k_max..=k_max).map(|k| 0.01 * f64::from(k)).collect();
    let mut best = (f64::NEG_INFINITY, 0.0);
    let mut skipped = 0;
    for &bias in &biases {
        let gait = Wave { bias, ..wave }.gait::<N>("turning");
        if self_contact(&perfect_spec, &gait, CONTACT_SAMPLES) {
            skipped += 1;
            continue;
        }
        let c = cycle(&perfect, &gait, SAMPLES);
        let score = c.net.theta / c.length;
        if score > best.0 {
            best = (score, bias);
        }
    }
    println!(
        "  turning: bias −{0:.2}..{0:.2} step 0.01, {skipped} with self-contact skipped: best θ/L {1:.6} at b {2:.2}",
        0.01 * f64::from(k_max),
        best.0,
        best.1
    );
    let turning = rounded(
        Wave {
            bias: best.1,
            ..wave
        }
        .gait::<N>("turning"),
    );
    for g in [&forward, &turning] {
        report("perfect", &perfect, g);
        report("viscous", &viscous, g);
    }
    print_gait(&forward);
    print_gait(&turning);
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let args: Vec<String> = std::env::args().skip(1).collect();
    let all = [
        "four_link",
        "five_link",
        "six_link",
        "seven_link",
        "eight_link",
        "nine_link",
        // eleven and twelve links on request only (their searches take longest)
        "ten_link",
    ];
    let chosen: Vec<&str> = if args.is_empty() {
        all.to_vec()
    } else {
        args.iter().map(String::as_str).collect()
    };
    for stem in chosen {
        let start = Instant::now();
        match stem {
            // The bundled specs (emitted into `generated/`) …
            "four_link" => run::<3>(root, "specs", stem),
            "five_link" => run::<4>(root, "specs", stem),
            "six_link" => run::<5>(root, "specs", stem),
            // … and the larger ones, read at run time only.
            "seven_link" => run::<6>(root, "specs/large", stem),
            "eight_link" => run::<7>(root, "specs/large", stem),
            "nine_link" => run::<8>(root, "specs/large", stem),
            "ten_link" => run::<9>(root, "specs/large", stem),
            "eleven_link" => run::<10>(root, "specs/large", stem),
            "twelve_link" => run::<11>(root, "specs/large", stem),
            other => {
                eprintln!("unknown swimmer {other:?}: expected one of {all:?}");
                continue;
            }
        }
        println!("  ({stem}: {:.1} s)", start.elapsed().as_secs_f64());
    }
}
