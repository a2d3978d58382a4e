//! Error-free transformations and double-double accumulation.
//!
//! Discrepancies are differences of O(1) sums whose result is O(1/n²); plain
//! `f64` accumulation loses every digit at large n (PITFALLS: "Discrepancies
//! at large n cancel catastrophically"). Sums here are kept as unevaluated
//! pairs `hi + lo` (Dekker 1971; Knuth's TwoSum; Ogita, Rump, Oishi 2005).

use std::ops::{Add, AddAssign, Mul, Sub};

/// A double-double number `hi + lo` with `|lo| ≤ ulp(hi)/2`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Dd {
    /// Leading part.
    pub hi: f64,
    /// Trailing part.
    pub lo: f64,
}

/// Knuth's TwoSum: `a + b = s + e` exactly.
#[inline(always)]
pub fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

/// TwoProd: `a · b = p + e` exactly (one fused multiply–add).
#[inline(always)]
pub fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    /// Zero.
    pub const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };

    /// An exact `f64`.
    #[inline(always)]
    pub fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    /// The exact product of two `f64`.
    #[inline(always)]
    pub fn prod(a: f64, b: f64) -> Dd {
        let (hi, lo) = two_prod(a, b);
        Dd { hi, lo }
    }

    /// Adds an `f64` (Ogita–Rump–Oishi Sum2 step).
    #[inline(always)]
    pub fn add_f64(&mut self, x: f64) {
        let (s, e) = two_sum(self.hi, x);
        self.hi = s;
        self.lo += e;
    }

    /// The rational `p / q` to double-double accuracy (`|p|, |q| < 2^53`).
    pub fn ratio(p: f64, q: f64) -> Dd {
        let hi = p / q;
        let lo = (-hi).mul_add(q, p) / q;
        Dd { hi, lo }.norm()
    }

    /// Rounded value.
    #[inline(always)]
    pub fn value(self) -> f64 {
        self.hi + self.lo
    }

    /// Renormalises so that `hi` is the rounded value.
    #[inline(always)]
    pub fn norm(self) -> Dd {
        let (hi, lo) = two_sum(self.hi, self.lo);
        Dd { hi, lo }
    }

    /// Product by an `f64`.
    #[inline(always)]
    pub fn mul_f64(self, x: f64) -> Dd {
        let (p, e) = two_prod(self.hi, x);
        let (hi, lo) = two_sum(p, e + self.lo * x);
        Dd { hi, lo }
    }
}

impl Add for Dd {
    type Output = Dd;
    #[inline(always)]
    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (hi, lo) = two_sum(s, e + self.lo + o.lo);
        Dd { hi, lo }
    }
}

impl AddAssign for Dd {
    #[inline(always)]
    fn add_assign(&mut self, o: Dd) {
        *self = *self + o;
    }
}

impl Sub for Dd {
    type Output = Dd;
    #[inline(always)]
    fn sub(self, o: Dd) -> Dd {
        self + Dd {
            hi: -o.hi,
            lo: -o.lo,
        }
    }
}

impl Mul for Dd {
    type Output = Dd;
    #[inline(always)]
    fn mul(self, o: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, o.hi);
        let (hi, lo) = two_sum(p, e + self.hi * o.lo + self.lo * o.hi);
        Dd { hi, lo }
    }
}

impl std::iter::Sum for Dd {
    fn sum<I: Iterator<Item = Dd>>(iter: I) -> Dd {
        iter.fold(Dd::ZERO, |a, b| a + b)
    }
}

/// The compensated sum of many `f64` (Ogita–Rump–Oishi Sum2).
#[inline]
pub fn sum(xs: &[f64]) -> Dd {
    let mut s = Dd::ZERO;
    for &x in xs {
        s.add_f64(x);
    }
    s.norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dd_keeps_what_f64_loses() {
        let mut d = Dd::from(1.0);
        d.add_f64(1e-20);
        d.add_f64(-1.0);
        assert_eq!(d.value(), 1e-20);
        let p = Dd::prod(1.0 + f64::EPSILON, 1.0 + f64::EPSILON);
        assert_eq!(p.lo, f64::EPSILON * f64::EPSILON);
    }
}
