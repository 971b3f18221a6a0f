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
//! Any number of `[[gait]]` tables; names must be unique. Unknown keys, missing keys, wrong
//! types, rows of the wrong length, non-finite numbers and non-positive periods are rejected
//! with a [`GaitError`] naming the file, the gait and the key.

use crate::scalar::Scalar;
use std::path::Path;

/// The bundled three-link scenario gaits (`specs/gaits/three_link.toml`).
const THREE_LINK_TOML: &str = include_str!("../../specs/gaits/three_link.toml");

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

/// Why a gaits file or a gait lookup failed. `origin` is the file name (or a label).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// The file could not be read.
    #[error("cannot read gaits file {path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// Not valid TOML.
    #[error("{origin}: not valid TOML: {message}")]
    Syntax {
        /// The file.
        origin: String,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A key that the format does not know.
    #[error("{origin}: unknown key `{key}` in {table}")]
    UnknownKey {
        /// The file.
        origin: String,
        /// `"the top level"` or `gait "name"` / `gait #i`.
        table: String,
        /// The key.
        key: String,
    },
    /// A required key is absent.
    #[error("{origin}: {table} has no `{key}`")]
    MissingKey {
        /// The file.
        origin: String,
        /// Which table.
        table: String,
        /// The key.
        key: &'static str,
    },
    /// A value of the wrong type.
    #[error("{origin}: `{key}` of {table} must be {expected}")]
    WrongType {
        /// The file.
        origin: String,
        /// Which table.
        table: String,
        /// The key (with an index for nested entries, e.g. `cos[1][0]`).
        key: String,
        /// What was expected.
        expected: &'static str,
    },
    /// A row whose length differs from the gait's dimension (`offset`'s length).
    #[error("{origin}: `{key}` of {table} has {found} entries, expected {expected}")]
    WrongLength {
        /// The file.
        origin: String,
        /// Which table.
        table: String,
        /// The key, e.g. `sin[0]`.
        key: String,
        /// The dimension.
        expected: usize,
        /// The row's length.
        found: usize,
    },
    /// A NaN or infinite coefficient or period.
    #[error("{origin}: `{key}` of {table} is not finite")]
    NonFinite {
        /// The file.
        origin: String,
        /// Which table.
        table: String,
        /// The key.
        key: String,
    },
    /// `period <= 0`.
    #[error("{origin}: `period` of {table} must be positive, got {period}")]
    NonPositivePeriod {
        /// The file.
        origin: String,
        /// Which table.
        table: String,
        /// The value.
        period: f64,
    },
    /// Two gaits of the same name.
    #[error("{origin}: gait name {name:?} is used twice")]
    DuplicateName {
        /// The file.
        origin: String,
        /// The name.
        name: String,
    },
    /// No gait of that name.
    #[error("no gait named {name:?} (available: {available:?})")]
    UnknownGait {
        /// The requested name.
        name: String,
        /// The names present.
        available: Vec<String>,
    },
    /// The gait has a different number of joints than the system.
    #[error("gait {gait:?} has {found} joints, the system has {expected}")]
    Dimension {
        /// The gait.
        gait: String,
        /// The system's dimension.
        expected: usize,
        /// The gait's dimension.
        found: usize,
    },
}

/// A parsed gaits file.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct GaitLibrary {
    /// The gaits, in file order.
    pub gaits: Vec<DynGait>,
}

impl GaitLibrary {
    /// Parse a gaits file's text; `origin` names it in errors.
    pub fn from_toml_str(src: &str, origin: &str) -> Result<Self, GaitError> {
        let table: toml::Table = src
            .parse()
            .map_err(|e: toml::de::Error| GaitError::Syntax {
                origin: origin.to_owned(),
                message: e.to_string(),
            })?;
        let p = Parser { origin };
        let mut gaits = Vec::new();
        for (key, value) in &table {
            if key != "gait" {
                return Err(GaitError::UnknownKey {
                    origin: origin.to_owned(),
                    table: "the top level".to_owned(),
                    key: key.clone(),
                });
            }
            let Some(list) = value.as_array() else {
                return Err(p.wrong_type("the top level", "gait", "an array of tables [[gait]]"));
            };
            for (i, item) in list.iter().enumerate() {
                let label = format!("gait #{}", i + 1);
                let Some(t) = item.as_table() else {
                    return Err(p.wrong_type(&label, "gait", "an array of tables [[gait]]"));
                };
                gaits.push(p.gait(t, label)?);
            }
        }
        for (i, a) in gaits.iter().enumerate() {
            if gaits[..i].iter().any(|b| b.name == a.name) {
                return Err(GaitError::DuplicateName {
                    origin: origin.to_owned(),
                    name: a.name.clone(),
                });
            }
        }
        Ok(Self { gaits })
    }

    /// Read and parse a gaits file.
    pub fn load(path: &Path) -> Result<Self, GaitError> {
        let src = std::fs::read_to_string(path).map_err(|e| GaitError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&src, &path.display().to_string())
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
        // The bundled file is fixed at compile time and parsed by the tests.
        Self::from_toml_str(THREE_LINK_TOML, "specs/gaits/three_link.toml")
            .unwrap_or_else(|e| unreachable!("bundled gaits file is invalid: {e}"))
    }
}

struct Parser<'a> {
    origin: &'a str,
}

impl Parser<'_> {
    fn wrong_type(&self, table: &str, key: &str, expected: &'static str) -> GaitError {
        GaitError::WrongType {
            origin: self.origin.to_owned(),
            table: table.to_owned(),
            key: key.to_owned(),
            expected,
        }
    }

    fn number(&self, table: &str, key: &str, v: &toml::Value) -> Result<f64, GaitError> {
        let x = match v {
            toml::Value::Float(x) => *x,
            #[allow(clippy::cast_precision_loss)]
            toml::Value::Integer(i) => *i as f64,
            _ => return Err(self.wrong_type(table, key, "a number")),
        };
        if !x.is_finite() {
            return Err(GaitError::NonFinite {
                origin: self.origin.to_owned(),
                table: table.to_owned(),
                key: key.to_owned(),
            });
        }
        Ok(x)
    }

    fn row(
        &self,
        table: &str,
        key: &str,
        v: &toml::Value,
        len: Option<usize>,
    ) -> Result<Vec<f64>, GaitError> {
        let Some(items) = v.as_array() else {
            return Err(self.wrong_type(table, key, "an array of numbers"));
        };
        if let Some(n) = len {
            if items.len() != n {
                return Err(GaitError::WrongLength {
                    origin: self.origin.to_owned(),
                    table: table.to_owned(),
                    key: key.to_owned(),
                    expected: n,
                    found: items.len(),
                });
            }
        }
        items
            .iter()
            .enumerate()
            .map(|(j, x)| self.number(table, &format!("{key}[{j}]"), x))
            .collect()
    }

    fn rows(
        &self,
        table: &str,
        key: &str,
        v: Option<&toml::Value>,
        len: usize,
    ) -> Result<Vec<Vec<f64>>, GaitError> {
        let Some(v) = v else {
            return Ok(Vec::new());
        };
        let Some(items) = v.as_array() else {
            return Err(self.wrong_type(table, key, "an array of rows (one row per harmonic)"));
        };
        items
            .iter()
            .enumerate()
            .map(|(k, r)| self.row(table, &format!("{key}[{k}]"), r, Some(len)))
            .collect()
    }

    fn gait(&self, t: &toml::Table, label: String) -> Result<DynGait, GaitError> {
        let name = match t.get("name") {
            None => {
                return Err(GaitError::MissingKey {
                    origin: self.origin.to_owned(),
                    table: label,
                    key: "name",
                })
            }
            Some(v) => v
                .as_str()
                .ok_or_else(|| self.wrong_type(&label, "name", "a string"))?
                .to_owned(),
        };
        let table = format!("gait {name:?}");
        for key in t.keys() {
            if !matches!(key.as_str(), "name" | "period" | "offset" | "cos" | "sin") {
                return Err(GaitError::UnknownKey {
                    origin: self.origin.to_owned(),
                    table,
                    key: key.clone(),
                });
            }
        }
        let require = |key: &'static str| {
            t.get(key).ok_or_else(|| GaitError::MissingKey {
                origin: self.origin.to_owned(),
                table: table.clone(),
                key,
            })
        };
        let period = self.number(&table, "period", require("period")?)?;
        if period <= 0.0 {
            return Err(GaitError::NonPositivePeriod {
                origin: self.origin.to_owned(),
                table,
                period,
            });
        }
        let offset = self.row(&table, "offset", require("offset")?, None)?;
        let n = offset.len();
        let cos = self.rows(&table, "cos", t.get("cos"), n)?;
        let sin = self.rows(&table, "sin", t.get("sin"), n)?;
        Ok(DynGait {
            name,
            period,
            offset,
            cos,
            sin,
        })
    }
}
