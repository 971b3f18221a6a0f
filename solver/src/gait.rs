//! Gaits as Fourier series in the joint angles, with exact time derivatives, and the TOML
//! gaits-file format.
//!
//! A gait is `αⱼ(t) = offsetⱼ + Σₖ (cos[k−1][j] cos kωt + sin[k−1][j] sin kωt)`, `k = 1, 2, …`,
//! with `ω = 2π / period`.
//!
//! # Gaits files
//!
//! ```toml
//! [[gait]]
//! name = "forward"
//! period = 1.0                    # > 0
//! offset = [0.0, 0.0]             # one entry per joint; fixes the dimension
//! cos = [[1.04680, 1.04680]]      # row k-1 = harmonic k (optional, default none)
//! sin = [[0.89477, -0.89477]]     # (optional, default none)
//! ```
//!
//! The file holds one or more `[[gait]]` tables and nothing else. Each has exactly the keys
//! above: `name` (a non-blank string no other gait of the file uses), `period` (finite, > 0,
//! and not so small that 2π/period overflows), `offset` (at least one finite number; its length
//! is the gait's number of joints) and optionally `cos`, `sin` (any number of rows, each with
//! one finite number per joint; the two may have different numbers of rows). Integers are
//! accepted where numbers are expected.
//!
//! The file is read in two steps: serde deserializes it into a private image of the format
//! that rejects unknown keys, missing keys and wrong types; then the rules above are checked.
//! Every rejection is a [`GaitError`] that names the file, the line and the dotted key
//! (`gait[1].cos[0][2]`, indices from 0) and says what was expected. No input text makes
//! loading panic.

mod error;
mod raw;
mod validate;

pub use error::GaitError;

use crate::scalar::Scalar;
use std::path::Path;

/// The bundled scenario gaits per number of links: (links, file name, text).
const BUNDLED: [(usize, &str, &str); 10] = [
    (
        3,
        "specs/gaits/three_link.toml",
        include_str!("../../specs/gaits/three_link.toml"),
    ),
    (
        4,
        "specs/gaits/four_link.toml",
        include_str!("../../specs/gaits/four_link.toml"),
    ),
    (
        5,
        "specs/gaits/five_link.toml",
        include_str!("../../specs/gaits/five_link.toml"),
    ),
    (
        6,
        "specs/gaits/six_link.toml",
        include_str!("../../specs/gaits/six_link.toml"),
    ),
    (
        7,
        "specs/gaits/seven_link.toml",
        include_str!("../../specs/gaits/seven_link.toml"),
    ),
    (
        8,
        "specs/gaits/eight_link.toml",
        include_str!("../../specs/gaits/eight_link.toml"),
    ),
    (
        9,
        "specs/gaits/nine_link.toml",
        include_str!("../../specs/gaits/nine_link.toml"),
    ),
    (
        10,
        "specs/gaits/ten_link.toml",
        include_str!("../../specs/gaits/ten_link.toml"),
    ),
    (
        11,
        "specs/gaits/eleven_link.toml",
        include_str!("../../specs/gaits/eleven_link.toml"),
    ),
    (
        12,
        "specs/gaits/twelve_link.toml",
        include_str!("../../specs/gaits/twelve_link.toml"),
    ),
];

/// A Fourier-series gait of `N` joints.
#[derive(Clone, Debug, PartialEq)]
pub struct Gait<const N: usize> {
    /// The gait's name.
    pub name: String,
    /// The period (> 0).
    pub period: f64,
    /// The constant term per joint.
    pub offset: [f64; N],
    /// `cos[k-1][j]`: the cosine coefficient of harmonic `k` for joint `j`.
    pub cos: Vec<[f64; N]>,
    /// `sin[k-1][j]`: the sine coefficient of harmonic `k` for joint `j`.
    pub sin: Vec<[f64; N]>,
}

impl<const N: usize> Gait<N> {
    /// The angular frequency `ω = 2π / period`.
    pub fn omega(&self) -> f64 {
        core::f64::consts::TAU / self.period
    }

    /// The `d`-th time derivative φ⁽ᵈ⁾(t) (any `d`; 0..=3 are position, velocity, acceleration,
    /// jerk), exact, generic so `t` may be a dual number.
    ///
    /// Uses dᵈ/dtᵈ cos(kωt) = (kω)ᵈ cos(kωt + dπ/2) and the same for sin.
    pub fn eval<S: Scalar>(&self, t: S, d: usize) -> [S; N] {
        let mut out = [S::zero(); N];
        if d == 0 {
            for (o, &c) in out.iter_mut().zip(&self.offset) {
                *o = S::from_f64(c);
            }
        }
        let omega = self.omega();
        let harmonics = self.cos.len().max(self.sin.len());
        let zero = [0.0; N];
        for k in 0..harmonics {
            let kw = (k + 1) as f64 * omega;
            let (s, c) = {
                let arg = t.scale(kw);
                (arg.sin(), arg.cos())
            };
            let a = self.cos.get(k).unwrap_or(&zero);
            let b = self.sin.get(k).unwrap_or(&zero);
            let amp = kw.powi(i32::try_from(d).unwrap_or(i32::MAX));
            // (cos, sin) factors of a·cos + b·sin after d derivatives.
            let (fc, fs): (S, S) = match d % 4 {
                0 => (c, s),
                1 => (-s, c),
                2 => (-c, -s),
                _ => (s, -c),
            };
            for ((o, &aj), &bj) in out.iter_mut().zip(a).zip(b) {
                *o += (fc.scale(aj) + fs.scale(bj)).scale(amp);
            }
        }
        out
    }

    /// The same gait with run-time-sized rows.
    pub fn to_dyn(&self) -> DynGait {
        DynGait {
            name: self.name.clone(),
            period: self.period,
            offset: self.offset.to_vec(),
            cos: self.cos.iter().map(|r| r.to_vec()).collect(),
            sin: self.sin.iter().map(|r| r.to_vec()).collect(),
        }
    }
}

/// A gait whose dimension is known only at run time (as parsed from a file).
#[derive(Clone, Debug, PartialEq)]
pub struct DynGait {
    /// The gait's name.
    pub name: String,
    /// The period (> 0).
    pub period: f64,
    /// The constant term per joint (its length is the dimension).
    pub offset: Vec<f64>,
    /// `cos[k-1][j]`, every row of length `offset.len()`.
    pub cos: Vec<Vec<f64>>,
    /// `sin[k-1][j]`, every row of length `offset.len()`.
    pub sin: Vec<Vec<f64>>,
}

impl DynGait {
    /// The number of joints.
    pub fn dim(&self) -> usize {
        self.offset.len()
    }

    /// The fixed-size gait, if the dimension is `N`.
    pub fn to_gait<const N: usize>(&self) -> Result<Gait<N>, GaitError> {
        let wrong = |found: usize| GaitError::Dimension {
            gait: self.name.clone(),
            expected: N,
            found,
        };
        let row = |r: &Vec<f64>| -> Result<[f64; N], GaitError> {
            <[f64; N]>::try_from(r.as_slice()).map_err(|_| wrong(r.len()))
        };
        Ok(Gait {
            name: self.name.clone(),
            period: self.period,
            offset: row(&self.offset)?,
            cos: self.cos.iter().map(row).collect::<Result<_, _>>()?,
            sin: self.sin.iter().map(row).collect::<Result<_, _>>()?,
        })
    }
}

/// A parsed gaits file.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct GaitLibrary {
    /// The gaits, in file order.
    pub gaits: Vec<DynGait>,
}

impl GaitLibrary {
    /// Parse and check a gaits file's text; `origin` names it in errors.
    pub fn from_toml_str(src: &str, origin: &str) -> Result<Self, GaitError> {
        let raw = raw::parse(src, origin)?;
        let gaits = validate::validate(raw, src, origin)?;
        Ok(Self { gaits })
    }

    /// Read, parse and check a gaits file.
    pub fn load(path: &Path) -> Result<Self, GaitError> {
        let origin = path.display().to_string();
        let src = std::fs::read_to_string(path).map_err(|e| GaitError::Io {
            origin: origin.clone(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&src, &origin)
    }

    /// The gait called `name` as a fixed-size gait of `N` joints.
    pub fn get<const N: usize>(&self, name: &str) -> Result<Gait<N>, GaitError> {
        self.gaits
            .iter()
            .find(|g| g.name == name)
            .ok_or_else(|| GaitError::UnknownGait {
                name: name.to_owned(),
                available: self.names(),
            })?
            .to_gait()
    }

    /// The gaits' names, in file order.
    pub fn names(&self) -> Vec<String> {
        self.gaits.iter().map(|g| g.name.clone()).collect()
    }

    /// The scenario's three-link gaits `forward` and `turning` (period 1), from the bundled
    /// `specs/gaits/three_link.toml`.
    pub fn bundled_three_link() -> Self {
        Self::bundled(3).unwrap_or_default()
    }

    /// The bundled gaits `forward` and `turning` (period 1) of a swimmer with `links` links,
    /// from `specs/gaits/{three,four,…,twelve}_link.toml` (3 to 12 links); `None` for other
    /// link counts.
    pub fn bundled(links: usize) -> Option<Self> {
        let (_, origin, text) = BUNDLED.iter().find(|(n, _, _)| *n == links)?;
        // The bundled files are fixed at compile time and parsed by the tests.
        Some(
            Self::from_toml_str(text, origin)
                .unwrap_or_else(|e| unreachable!("bundled gaits file is invalid: {e}")),
        )
    }
}
