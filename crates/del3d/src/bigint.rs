//! A small arbitrary-precision signed integer, only for the exact last resort of the power test.
//!
//! Doubles are dyadic rationals, so a common power of two turns every coordinate and weight of
//! one predicate into an integer; the power determinant is then evaluated exactly. The integers
//! can span the whole double exponent range (~2100 bits, ~10 000 bits for the degree-5
//! determinant), which rules out the fixed-width integers of `exact`. Speed is secondary: the
//! floating-point filter decides almost every call, so schoolbook products are enough.

use std::cmp::Ordering;

/// Sign and magnitude; the magnitude has no trailing zero limbs, and zero is never negative.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct BigInt {
    neg: bool,
    /// Little-endian 64-bit limbs.
    mag: Vec<u64>,
}

/// `x = m * 2^e` with an odd integer `m` (`|m| < 2^53`); `None` for zero.
pub(crate) fn decompose(x: f64) -> Option<(i64, i32)> {
    if x == 0.0 {
        return None;
    }
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = (bits & ((1u64 << 52) - 1)) as i64;
    let (m, e) = if exp == 0 {
        (frac, -1074) // subnormal
    } else {
        (frac | (1i64 << 52), exp - 1075)
    };
    // Strip trailing zero bits: `e` becomes the exponent of the last set bit, so that scales
    // chosen from it keep the integers as small as possible.
    let tz = m.trailing_zeros() as i32;
    Some((if x < 0.0 { -(m >> tz) } else { m >> tz }, e + tz))
}

impl BigInt {
    pub(crate) fn zero() -> Self {
        BigInt {
            neg: false,
            mag: Vec::new(),
        }
    }

    /// `x * 2^-s` exactly; the caller guarantees that it is an integer (`s` at most the binary
    /// exponent of `x`'s last mantissa bit).
    pub(crate) fn from_f64_scaled(x: f64, s: i32) -> Self {
        let Some((m, e)) = decompose(x) else {
            return Self::zero();
        };
        let shift = e - s;
        debug_assert!(shift >= 0, "not an integer at this scale");
        let limbs = (shift / 64) as usize;
        let bits = (shift % 64) as u32;
        let mut mag = vec![0u64; limbs];
        let u = m.unsigned_abs() as u128;
        let wide = u << bits; // < 2^117
        mag.push(wide as u64);
        mag.push((wide >> 64) as u64);
        let mut r = BigInt { neg: m < 0, mag };
        r.trim();
        r
    }

    fn trim(&mut self) {
        while self.mag.last() == Some(&0) {
            self.mag.pop();
        }
        if self.mag.is_empty() {
            self.neg = false;
        }
    }

    /// Sign: -1, 0 or 1.
    pub(crate) fn signum(&self) -> i32 {
        if self.mag.is_empty() {
            0
        } else if self.neg {
            -1
        } else {
            1
        }
    }

    fn cmp_mag(a: &[u64], b: &[u64]) -> Ordering {
        if a.len() != b.len() {
            return a.len().cmp(&b.len());
        }
        for i in (0..a.len()).rev() {
            if a[i] != b[i] {
                return a[i].cmp(&b[i]);
            }
        }
        Ordering::Equal
    }

    fn add_mag(a: &[u64], b: &[u64]) -> Vec<u64> {
        let (long, short) = if a.len() >= b.len() { (a, b) } else { (b, a) };
        let mut out = Vec::with_capacity(long.len() + 1);
        let mut carry = false;
        for i in 0..long.len() {
            let (s1, c1) = long[i].overflowing_add(short.get(i).copied().unwrap_or(0));
            let (s2, c2) = s1.overflowing_add(carry as u64);
            out.push(s2);
            carry = c1 | c2;
        }
        if carry {
            out.push(1);
        }
        out
    }

    /// `a - b` for `|a| >= |b|`.
    fn sub_mag(a: &[u64], b: &[u64]) -> Vec<u64> {
        let mut out = Vec::with_capacity(a.len());
        let mut borrow = false;
        for i in 0..a.len() {
            let (d1, b1) = a[i].overflowing_sub(b.get(i).copied().unwrap_or(0));
            let (d2, b2) = d1.overflowing_sub(borrow as u64);
            out.push(d2);
            borrow = b1 | b2;
        }
        debug_assert!(!borrow);
        out
    }

    /// `self + o` (with `o` negated when `minus`).
    fn add_signed(&self, o: &BigInt, minus: bool) -> BigInt {
        let oneg = o.neg ^ minus;
        let mut r = if self.neg == oneg {
            BigInt {
                neg: self.neg,
                mag: Self::add_mag(&self.mag, &o.mag),
            }
        } else {
            match Self::cmp_mag(&self.mag, &o.mag) {
                Ordering::Less => BigInt {
                    neg: oneg,
                    mag: Self::sub_mag(&o.mag, &self.mag),
                },
                _ => BigInt {
                    neg: self.neg,
                    mag: Self::sub_mag(&self.mag, &o.mag),
                },
            }
        };
        r.trim();
        r
    }

    pub(crate) fn add(&self, o: &BigInt) -> BigInt {
        self.add_signed(o, false)
    }

    pub(crate) fn sub(&self, o: &BigInt) -> BigInt {
        self.add_signed(o, true)
    }

    pub(crate) fn mul(&self, o: &BigInt) -> BigInt {
        if self.mag.is_empty() || o.mag.is_empty() {
            return Self::zero();
        }
        let mut mag = vec![0u64; self.mag.len() + o.mag.len()];
        for (i, &a) in self.mag.iter().enumerate() {
            let mut carry = 0u128;
            for (j, &b) in o.mag.iter().enumerate() {
                let t = a as u128 * b as u128 + mag[i + j] as u128 + carry;
                mag[i + j] = t as u64;
                carry = t >> 64;
            }
            // The row's top limb is still untouched: the carry fits in it.
            mag[i + o.mag.len()] = carry as u64;
        }
        let mut r = BigInt {
            neg: self.neg != o.neg,
            mag,
        };
        r.trim();
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn int(x: i128) -> BigInt {
        let mut r = BigInt {
            neg: x < 0,
            mag: vec![x.unsigned_abs() as u64, (x.unsigned_abs() >> 64) as u64],
        };
        r.trim();
        r
    }

    #[test]
    fn arithmetic_matches_i128() {
        let vals: [i128; 9] = [
            0,
            1,
            -1,
            7,
            -123456789,
            1 << 62,
            -(1 << 63),
            (1 << 64) + 3,
            -(1 << 90),
        ];
        for &a in &vals {
            for &b in &vals {
                assert_eq!(int(a).add(&int(b)), int(a + b), "{a} + {b}");
                assert_eq!(int(a).sub(&int(b)), int(a - b), "{a} - {b}");
                if (a.unsigned_abs().leading_zeros() + b.unsigned_abs().leading_zeros()) > 130 {
                    assert_eq!(int(a).mul(&int(b)), int(a * b), "{a} * {b}");
                }
            }
        }
    }

    #[test]
    fn scaling_is_exact() {
        assert_eq!(BigInt::from_f64_scaled(3.0, 0), int(3));
        assert_eq!(BigInt::from_f64_scaled(-0.75, -2), int(-3));
        assert_eq!(BigInt::from_f64_scaled(1.0, -100), int(1 << 100));
        assert_eq!(BigInt::from_f64_scaled(0.0, 5), BigInt::zero());
        let tiny = f64::from_bits(1); // 2^-1074
        assert_eq!(BigInt::from_f64_scaled(tiny, -1074), int(1));
        assert_eq!(decompose(1.5), Some((3, -1)));
        assert_eq!(decompose(-8.0), Some((-1, 3)));
    }
}
