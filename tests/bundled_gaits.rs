//! The bundled gaits of the 4- to 10-link swimmers (`specs/gaits/<n>_link.toml`) do what
//! their names say on both fluids' swimmers (`specs/<n>_link_{perfect,viscous}.toml` for four to
//! six links, `specs/large/…` for seven to ten): one cycle of `forward` moves the body forward
//! (net x > 0) and one cycle of `turning` turns it left (net θ > 0), each is the same
//! serpenoid wave (turning with one constant bias on every joint), and both stay inside the
//! spec's joint limits with the documented margin. The checks are also run on gaits that must
//! fail them (the reversed wave, the mirrored turn, a bias past the limits).
//!
//! The body motion comes from the command line's run-time tape geometry (`--spec FILE`) and
//! the solver's SE(2) reconstruction.

use gaitspline::codegen::frontend;
use gaitspline::codegen::spec::Spec;
use gaitspline::solver::{reconstruct, Gait, GaitLibrary, Geometry, Pose};
use gaitspline::tape_geometry::TapeGeometry;
use std::path::{Path, PathBuf};

/// Steps per cycle for the pose reconstruction (fourth-order rule with rates: error far below
/// the checks' margins here).
const CYCLE_SAMPLES: usize = 2000;
/// Samples per period for the joint-limit check.
const LIMIT_SAMPLES: usize = 20_000;
/// Margin the gaits keep from the joint limits (docs/gaits.md), in radians.
const MARGIN: f64 = 0.25;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The spec `<dir>/<stem>_<fluid>.toml`, `dir` relative to the workspace root.
fn spec(dir: &str, stem: &str, fluid: &str) -> Spec {
    let path: PathBuf = root().join(format!("{dir}/{stem}_{fluid}.toml"));
    frontend::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn geometry<const N: usize>(spec: &Spec) -> TapeGeometry<N> {
    let fluid = spec.fluid.fluid();
    let limits = spec
        .actuation
        .joint_limits
        .as_ref()
        .and_then(|l| <[[f64; 2]; N]>::try_from(l.as_slice()).ok());
    TapeGeometry::new(
        frontend::derive(spec).expect("derives").geometry,
        &spec.name,
        spec.body.links,
        fluid,
        limits,
        &spec.actuation.cometric,
    )
    .expect("tape geometry")
}

/// The net pose after one period from phase 0 and the identity.
fn net<G: Geometry<N>, const N: usize>(geom: &G, gait: &Gait<N>) -> Pose {
    let t: Vec<f64> = (0..=CYCLE_SAMPLES)
        .map(|i| gait.period * i as f64 / CYCLE_SAMPLES as f64)
        .collect();
    let r: Vec<[f64; N]> = t.iter().map(|&s| gait.eval(s, 0)).collect();
    let rdot: Vec<[f64; N]> = t.iter().map(|&s| gait.eval(s, 1)).collect();
    *reconstruct(geom, &r, &rdot, &t, Pose::IDENTITY)
        .last()
        .expect("poses")
}

/// Forward: net x > 0 and it dominates the sideways drift and the heading change.
fn check_forward<G: Geometry<N>, const N: usize>(geom: &G, gait: &Gait<N>) -> Result<Pose, String> {
    let p = net(geom, gait);
    if p.x > 0.0 && p.y.abs() < p.x && p.theta.abs() < 1e-3 {
        Ok(p)
    } else {
        Err(format!("`{}` is not a forward gait: {p:?}", gait.name))
    }
}

/// Turning left: net θ > 0.
fn check_turning<G: Geometry<N>, const N: usize>(geom: &G, gait: &Gait<N>) -> Result<Pose, String> {
    let p = net(geom, gait);
    if p.theta > 0.0 {
        Ok(p)
    } else {
        Err(format!("`{}` does not turn left: {p:?}", gait.name))
    }
}

/// Every joint at every sample within `[lo + margin, hi − margin]`; returns the smallest
/// distance to a limit seen.
fn check_limits<const N: usize>(
    gait: &Gait<N>,
    limits: &[[f64; 2]],
    margin: f64,
) -> Result<f64, String> {
    if limits.len() != N {
        return Err(format!("{} limits for {N} joints", limits.len()));
    }
    let mut closest = f64::INFINITY;
    for i in 0..=LIMIT_SAMPLES {
        let t = gait.period * i as f64 / LIMIT_SAMPLES as f64;
        for (j, (a, [lo, hi])) in gait.eval(t, 0).iter().zip(limits).enumerate() {
            let d = (a - lo).min(hi - a);
            closest = closest.min(d);
            if d < margin {
                return Err(format!(
                    "`{}`: joint {j} is {a} at t = {t}, within {margin} of [{lo}, {hi}]",
                    gait.name
                ));
            }
        }
    }
    Ok(closest)
}

/// Per joint: (amplitude, phase) of `c cos ωt + s sin ωt = amp · sin(ωt + phase)`.
fn harmonic<const N: usize>(g: &Gait<N>) -> [(f64, f64); N] {
    core::array::from_fn(|j| {
        let (c, s) = (g.cos[0][j], g.sin[0][j]);
        (c.hypot(s), c.atan2(s))
    })
}

/// `forward` is one serpenoid wave (one harmonic, no offset, one amplitude, one phase step
/// from joint to joint) and `turning` is the same wave plus one bias on every joint.
fn check_serpenoid<const N: usize>(forward: &Gait<N>, turning: &Gait<N>) -> Result<(), String> {
    let one_harmonic = |g: &Gait<N>| g.cos.len() == 1 && g.sin.len() == 1 && g.period == 1.0;
    if !(one_harmonic(forward) && one_harmonic(turning)) {
        return Err("not one harmonic of period 1".into());
    }
    if forward.offset.iter().any(|o| *o != 0.0) {
        return Err(format!("forward has an offset {:?}", forward.offset));
    }
    if turning.offset.iter().any(|o| *o != turning.offset[0]) {
        return Err(format!("turning's bias differs: {:?}", turning.offset));
    }
    if forward.cos != turning.cos || forward.sin != turning.sin {
        return Err("turning is not the forward wave".into());
    }
    let h = harmonic(forward);
    let wrap = |x: f64| {
        (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    for j in 1..N {
        // Coefficients carry 5 decimals.
        if (h[j].0 - h[0].0).abs() > 2e-5 {
            return Err(format!("amplitudes differ: {h:?}"));
        }
        if wrap((h[j].1 - h[j - 1].1) - (h[1].1 - h[0].1)).abs() > 1e-4 {
            return Err(format!("phase steps differ: {h:?}"));
        }
    }
    Ok(())
}

/// The time-reversed gait α(−t): the wave travels the other way.
fn reversed<const N: usize>(g: &Gait<N>) -> Gait<N> {
    let mut r = g.clone();
    r.name = format!("reversed {}", g.name);
    r.sin.iter_mut().flatten().for_each(|s| *s = -*s);
    r
}

/// The mirrored gait −α(t) (every joint bent the other way, the bias negated).
fn mirrored<const N: usize>(g: &Gait<N>) -> Gait<N> {
    let mut m = g.clone();
    m.name = format!("mirrored {}", g.name);
    m.offset.iter_mut().for_each(|o| *o = -*o);
    m.cos
        .iter_mut()
        .chain(m.sin.iter_mut())
        .flatten()
        .for_each(|c| *c = -*c);
    m
}

/// Every check on `specs/gaits/<stem>.toml` and the swimmers `<spec_dir>/<stem>_*.toml`.
fn check_swimmer<const N: usize>(spec_dir: &str, stem: &str) {
    let path = root().join(format!("specs/gaits/{stem}.toml"));
    let lib = GaitLibrary::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let perfect_spec = spec(spec_dir, stem, "perfect");
    let viscous_spec = spec(spec_dir, stem, "viscous");
    assert_eq!(perfect_spec.shape_dim(), N, "{stem}");
    assert_eq!(viscous_spec.shape_dim(), N, "{stem}");
    // The command line's default for this link count is this file.
    assert_eq!(
        GaitLibrary::bundled(perfect_spec.body.links).as_ref(),
        Some(&lib),
        "{stem}: GaitLibrary::bundled differs from the file"
    );
    assert_eq!(lib.names(), ["forward", "turning"], "{stem}");
    for g in &lib.gaits {
        assert_eq!(g.dim(), N, "{stem}: `{}` has {} joints", g.name, g.dim());
    }
    let forward = lib.get::<N>("forward").expect("forward");
    let turning = lib.get::<N>("turning").expect("turning");
    check_serpenoid(&forward, &turning).unwrap_or_else(|e| panic!("{stem}: {e}"));

    for s in [&perfect_spec, &viscous_spec] {
        let limits = s.actuation.joint_limits.as_deref().expect("joint limits");
        for g in [&forward, &turning] {
            let d = check_limits(g, limits, MARGIN).unwrap_or_else(|e| panic!("{stem}: {e}"));
            println!("{stem}: {} keeps {d:.4} rad from the limits", g.name);
        }
        // A bias that takes the wave past the limits is caught.
        let mut past = turning.clone();
        let amplitude = harmonic(&turning)[0].0;
        past.offset = [limits[0][1] - amplitude + 0.01; N];
        assert!(check_limits(&past, limits, 0.0).is_err(), "{stem}");

        let geom = geometry::<N>(s);
        let f = check_forward(&geom, &forward).unwrap_or_else(|e| panic!("{}: {e}", s.name));
        let t = check_turning(&geom, &turning).unwrap_or_else(|e| panic!("{}: {e}", s.name));
        println!(
            "{}: forward x {:+.6} y {:+.6} θ {:+.2e}; turning θ {:+.6} (x {:+.6}, y {:+.6})",
            s.name, f.x, f.y, f.theta, t.theta, t.x, t.y
        );
        // The reversed wave swims backward, and mirroring the turn (negating the bias and the
        // wave) turns right: the checks reject both.
        let back = net(&geom, &reversed(&forward));
        assert!(back.x < 0.0, "{}: reversed forward {back:?}", s.name);
        assert!(
            check_forward(&geom, &reversed(&forward)).is_err(),
            "{}",
            s.name
        );
        assert!(
            check_turning(&geom, &mirrored(&turning)).is_err(),
            "{}",
            s.name
        );
        // Only the bias negated (the same wave) turns right too.
        let mut right = turning.clone();
        right.offset.iter_mut().for_each(|o| *o = -*o);
        assert!(check_turning(&geom, &right).is_err(), "{}", s.name);
        // Mirroring the forward gait mirrors the motion: same x, opposite y.
        let m = net(&geom, &mirrored(&forward));
        assert!(
            (m.x - f.x).abs() < 1e-9 && (m.y + f.y).abs() < 1e-9,
            "{}: mirrored forward {m:?} vs {f:?}",
            s.name
        );
    }
    // A wave that is not one serpenoid (one joint's phase shifted) is rejected.
    let mut skew = forward.clone();
    skew.cos[0][0] = -skew.cos[0][0];
    skew.sin[0][0] = -skew.sin[0][0];
    let mut skew_turn = turning.clone();
    skew_turn.cos = skew.cos.clone();
    skew_turn.sin = skew.sin.clone();
    assert!(check_serpenoid(&skew, &skew_turn).is_err(), "{stem}");
}

#[test]
fn four_link_gaits_move_as_named() {
    check_swimmer::<3>("specs", "four_link");
}

#[test]
fn five_link_gaits_move_as_named() {
    check_swimmer::<4>("specs", "five_link");
}

#[test]
fn six_link_gaits_move_as_named() {
    check_swimmer::<5>("specs", "six_link");
}

#[test]
fn seven_link_gaits_move_as_named() {
    check_swimmer::<6>("specs/large", "seven_link");
}

#[test]
fn eight_link_gaits_move_as_named() {
    check_swimmer::<7>("specs/large", "eight_link");
}

#[test]
fn nine_link_gaits_move_as_named() {
    check_swimmer::<8>("specs/large", "nine_link");
}

#[test]
fn ten_link_gaits_move_as_named() {
    check_swimmer::<9>("specs/large", "ten_link");
}
