//! Exact rationals over checked `i128`, and the numeric constants (`Num`) stored in the arena.
//!
//! [`Rational`]'s own operations are checked and return [`CasError::RationalOverflow`]; they never
//! wrap. [`Num`] is what constant folding works with: exact while it can be, and on overflow it
//! falls back to an inexact `f64` (documented, deliberate: a constant that no longer fits in
//! `i128/i128` is emitted as a float anyway).

use super::error::CasError;
use std::cmp::Ordering;
use std::fmt;

/// An exact rational `num/den` in lowest terms with `den > 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rational {
    num: i128,
    den: i128,
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    // Works on non-negative values; callers pass absolute values that cannot be i128::MIN.
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

fn overflow(op: &'static str) -> CasError {
    CasError::RationalOverflow { op }
}

impl Rational {
    /// Zero.
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    /// One.
    pub const ONE: Rational = Rational { num: 1, den: 1 };
    /// Minus one.
    pub const MINUS_ONE: Rational = Rational { num: -1, den: 1 };

    /// `num/den` reduced. `den == 0` gives `DivisionByZero`; `i128::MIN` operands that cannot be
    /// normalized give `RationalOverflow`.
    pub fn new(num: i128, den: i128) -> Result<Self, CasError> {
        if den == 0 {
            return Err(CasError::DivisionByZero {
                numerator: num.to_string(),
            });
        }
        if num == 0 {
            return Ok(Self::ZERO);
        }
        let (mut n, mut d) = (num, den);
        if d < 0 {
            n = n.checked_neg().ok_or(overflow("normalize"))?;
            d = d.checked_neg().ok_or(overflow("normalize"))?;
        }
        let g = gcd(n.checked_abs().ok_or(overflow("normalize"))?, d);
        Ok(Rational {
            num: n / g,
            den: d / g,
        })
    }

    /// An integer.
    pub fn int(v: i128) -> Self {
        Rational { num: v, den: 1 }
    }

    /// Numerator (carries the sign).
    pub fn numer(self) -> i128 {
        self.num
    }

    /// Denominator (always positive).
    pub fn denom(self) -> i128 {
        self.den
    }

    /// Whether this is zero.
    pub fn is_zero(self) -> bool {
        self.num == 0
    }

    /// Whether this is one.
    pub fn is_one(self) -> bool {
        self.num == 1 && self.den == 1
    }

    /// Whether this is an integer.
    pub fn is_integer(self) -> bool {
        self.den == 1
    }

    /// Whether this is negative.
    pub fn is_negative(self) -> bool {
        self.num < 0
    }

    /// The nearest `f64`, correctly rounded (so `decimal(x)` gives back exactly `x`).
    pub fn to_f64(self) -> f64 {
        const EXACT: u128 = 1 << 53;
        let (n, d) = (self.num.unsigned_abs(), self.den.unsigned_abs());
        let v = if n <= EXACT && d <= EXACT {
            // Both exact in f64: IEEE division rounds correctly.
            n as f64 / d as f64
        } else {
            correctly_rounded(n, d)
        };
        if self.num < 0 {
            -v
        } else {
            v
        }
    }

    /// Checked sum.
    pub fn checked_add(self, o: Self) -> Result<Self, CasError> {
        let g = gcd(self.den, o.den);
        let a = self.num.checked_mul(o.den / g).ok_or(overflow("add"))?;
        let b = o.num.checked_mul(self.den / g).ok_or(overflow("add"))?;
        let n = a.checked_add(b).ok_or(overflow("add"))?;
        let d = (self.den / g).checked_mul(o.den).ok_or(overflow("add"))?;
        Self::new(n, d)
    }

    /// Checked difference.
    pub fn checked_sub(self, o: Self) -> Result<Self, CasError> {
        self.checked_add(o.checked_neg()?)
    }

    /// Checked negation.
    pub fn checked_neg(self) -> Result<Self, CasError> {
        Ok(Rational {
            num: self.num.checked_neg().ok_or(overflow("neg"))?,
            den: self.den,
        })
    }

    /// Checked product.
    pub fn checked_mul(self, o: Self) -> Result<Self, CasError> {
        if self.num == 0 || o.num == 0 {
            return Ok(Self::ZERO);
        }
        let g1 = gcd(self.num.checked_abs().ok_or(overflow("mul"))?, o.den);
        let g2 = gcd(o.num.checked_abs().ok_or(overflow("mul"))?, self.den);
        let n = (self.num / g1)
            .checked_mul(o.num / g2)
            .ok_or(overflow("mul"))?;
        let d = (self.den / g2)
            .checked_mul(o.den / g1)
            .ok_or(overflow("mul"))?;
        Self::new(n, d)
    }

    /// Checked reciprocal; zero gives `DivisionByZero`.
    pub fn checked_recip(self) -> Result<Self, CasError> {
        if self.num == 0 {
            return Err(CasError::DivisionByZero {
                numerator: "1".into(),
            });
        }
        Self::new(self.den, self.num)
    }

    /// Checked quotient; division by zero gives `DivisionByZero`.
    pub fn checked_div(self, o: Self) -> Result<Self, CasError> {
        if o.num == 0 {
            return Err(CasError::DivisionByZero {
                numerator: self.to_string(),
            });
        }
        self.checked_mul(o.checked_recip()?)
    }

    /// Checked integer power; `0^negative` gives `DivisionByZero`.
    pub fn checked_pow(self, n: i64) -> Result<Self, CasError> {
        let mut base = if n < 0 { self.checked_recip()? } else { self };
        let mut e = n.unsigned_abs();
        let mut acc = Self::ONE;
        while e > 0 {
            if e & 1 == 1 {
                acc = acc.checked_mul(base).map_err(|_| overflow("pow"))?;
            }
            e >>= 1;
            if e > 0 {
                base = base.checked_mul(base).map_err(|_| overflow("pow"))?;
            }
        }
        Ok(acc)
    }

    /// Exact square root if both parts are perfect squares.
    pub fn exact_sqrt(self) -> Option<Self> {
        if self.num < 0 {
            return None;
        }
        let n = isqrt(self.num)?;
        let d = isqrt(self.den)?;
        Some(Rational { num: n, den: d })
    }
}

/// `n/d` correctly rounded: exact decimal digits by long division (enough to decide the
/// rounding for any `i128` ratio), parsed by Rust's correctly rounding float parser.
fn correctly_rounded(n: u128, d: u128) -> f64 {
    if d > (1 << 120) {
        // r·10 could overflow below; such denominators only arise from float-fallback-free
        // pathological folding. Two roundings (≤ 1 ulp).
        return n as f64 / d as f64;
    }
    let mut s = format!("{}.", n / d);
    let mut r = n % d;
    // 17 significant digits after up to 39 leading zeros, plus margin; an exact decimal (d of
    // the form 2^a·5^b, as from `decimal`) terminates earlier and is then exact.
    let mut digits = 0;
    while r != 0 && digits < 120 {
        r *= 10;
        s.push(char::from(b'0' + (r / d) as u8));
        r %= d;
        digits += 1;
    }
    if r != 0 {
        // Sticky digit: the true value lies strictly above the truncated decimal.
        s.push('1');
    }
    s.parse().unwrap_or(n as f64 / d as f64)
}

fn isqrt(v: i128) -> Option<i128> {
    if v < 0 {
        return None;
    }
    let mut r = (v as f64).sqrt() as i128;
    while r > 0 && r.checked_mul(r).is_none_or(|s| s > v) {
        r -= 1;
    }
    while (r + 1).checked_mul(r + 1).is_some_and(|s| s <= v) {
        r += 1;
    }
    (r * r == v).then_some(r)
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

impl PartialOrd for Rational {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Rational {
    fn cmp(&self, o: &Self) -> Ordering {
        // Compare a/b with c/d via i128 products when they fit, else via f64 then parts.
        match (self.num.checked_mul(o.den), o.num.checked_mul(self.den)) {
            (Some(l), Some(r)) => l.cmp(&r),
            _ => self
                .to_f64()
                .total_cmp(&o.to_f64())
                .then(self.num.cmp(&o.num))
                .then(self.den.cmp(&o.den)),
        }
    }
}

/// A numeric constant: exact rational, or an inexact finite-or-not `f64` (stored by bits).
///
/// Floats with an exactly integral value below 2^53 in magnitude are normalized to rationals, so
/// `0.0`, `-0.0` and `1.0` never appear as floats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Num {
    /// Exact.
    Rat(Rational),
    /// Inexact (bits of an `f64`).
    Float(u64),
}

impl Num {
    /// Zero.
    pub const ZERO: Num = Num::Rat(Rational::ZERO);
    /// One.
    pub const ONE: Num = Num::Rat(Rational::ONE);
    /// Minus one.
    pub const MINUS_ONE: Num = Num::Rat(Rational::MINUS_ONE);

    /// A float constant, normalized (integral values become exact).
    pub fn float(x: f64) -> Num {
        if x.is_finite() && x == x.trunc() && x.abs() < 9_007_199_254_740_992.0 {
            Num::Rat(Rational::int(x as i128))
        } else {
            Num::Float(x.to_bits())
        }
    }

    /// The value as `f64`.
    pub fn to_f64(self) -> f64 {
        match self {
            Num::Rat(r) => r.to_f64(),
            Num::Float(b) => f64::from_bits(b),
        }
    }

    /// Exactly zero.
    pub fn is_zero(self) -> bool {
        matches!(self, Num::Rat(r) if r.is_zero())
    }

    /// Exactly one.
    pub fn is_one(self) -> bool {
        matches!(self, Num::Rat(r) if r.is_one())
    }

    /// Exactly minus one.
    pub fn is_minus_one(self) -> bool {
        self == Num::MINUS_ONE
    }

    /// Whether the value is negative (sign of the printed coefficient).
    pub fn is_negative(self) -> bool {
        match self {
            Num::Rat(r) => r.is_negative(),
            Num::Float(b) => f64::from_bits(b) < 0.0,
        }
    }

    /// Integer power; the caller must exclude `0^negative`. Float on overflow.
    pub fn pow(self, n: i64) -> Num {
        if let Num::Rat(a) = self {
            if let Ok(r) = a.checked_pow(n) {
                return Num::Rat(r);
            }
        }
        let e = n.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32;
        Num::float(self.to_f64().powi(e))
    }

    /// A deterministic total order (used for structural tie-breaks only).
    pub(crate) fn total_cmp(self, o: Num) -> Ordering {
        match (self, o) {
            (Num::Rat(a), Num::Rat(b)) => a.cmp(&b),
            (Num::Rat(_), Num::Float(_)) => Ordering::Less,
            (Num::Float(_), Num::Rat(_)) => Ordering::Greater,
            (Num::Float(a), Num::Float(b)) => f64::from_bits(a).total_cmp(&f64::from_bits(b)),
        }
    }

    /// Deterministic hash word.
    pub(crate) fn hash_word(self) -> u64 {
        match self {
            Num::Rat(r) => super::hash::combine(
                super::hash::combine(1, r.numer() as u64 ^ ((r.numer() >> 64) as u64)),
                r.denom() as u64 ^ ((r.denom() >> 64) as u64),
            ),
            Num::Float(b) => super::hash::combine(2, b),
        }
    }
}

impl std::ops::Add for Num {
    type Output = Num;
    /// Sum; exact if possible, float on overflow.
    fn add(self, o: Num) -> Num {
        if let (Num::Rat(a), Num::Rat(b)) = (self, o) {
            if let Ok(r) = a.checked_add(b) {
                return Num::Rat(r);
            }
        }
        Num::float(self.to_f64() + o.to_f64())
    }
}

impl std::ops::Mul for Num {
    type Output = Num;
    /// Product; exact if possible, float on overflow.
    fn mul(self, o: Num) -> Num {
        if self.is_zero() || o.is_zero() {
            return Num::ZERO;
        }
        if let (Num::Rat(a), Num::Rat(b)) = (self, o) {
            if let Ok(r) = a.checked_mul(b) {
                return Num::Rat(r);
            }
        }
        Num::float(self.to_f64() * o.to_f64())
    }
}

impl std::ops::Neg for Num {
    type Output = Num;
    /// Negation (exact unless it overflows).
    fn neg(self) -> Num {
        self * Num::MINUS_ONE
    }
}

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Num::Rat(r) => write!(f, "{r}"),
            Num::Float(b) => write!(f, "{:?}", f64::from_bits(*b)),
        }
    }
}
