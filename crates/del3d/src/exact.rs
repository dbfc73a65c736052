//! Fast exact in-sphere sign with fixed-width integer arithmetic.
//!
//! Near-cospherical inputs (e.g. points on a sphere) defeat the floating-point filter in almost
//! every in-sphere test, and the general adaptive expansion code is slow there. When the 15
//! coordinates of the five points fit on one binary grid of at most 62 significant bits (the
//! usual case), every coordinate is an exact integer multiple of a common power of two, the
//! differences are exact `i64`s, and the 4×4 lifted determinant is evaluated exactly in 384-bit
//! two's-complement integers. Otherwise `None` is returned and the caller uses `robust`.

use glam::DVec3;

/// Splits a finite nonzero double into (negative, odd mantissa, exponent of its lowest bit).
#[inline(always)]
fn decompose(c: f64) -> (bool, u64, i32) {
    let bits = c.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    let (m, e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), exp - 1075)
    };
    let tz = m.trailing_zeros();
    (bits >> 63 != 0, m >> tz, e + tz as i32)
}

#[inline(always)]
fn mul_mag(a: &[u64], b: &[u64], out: &mut [u64]) {
    for o in out.iter_mut() {
        *o = 0;
    }
    for (i, &x) in a.iter().enumerate() {
        if x == 0 {
            continue;
        }
        let mut carry: u128 = 0;
        for (j, &y) in b.iter().enumerate() {
            let t = x as u128 * y as u128 + out[i + j] as u128 + carry;
            out[i + j] = t as u64;
            carry = t >> 64;
        }
        let mut k = i + b.len();
        while carry != 0 && k < out.len() {
            let t = out[k] as u128 + carry;
            out[k] = t as u64;
            carry = t >> 64;
            k += 1;
        }
    }
}

#[inline(always)]
fn neg_in_place(a: &mut [u64]) {
    let mut carry = 1u64;
    for x in a.iter_mut() {
        let (v, c) = (!*x).overflowing_add(carry);
        *x = v;
        carry = c as u64;
    }
}

#[inline(always)]
fn add_in_place(acc: &mut [u64], x: &[u64]) {
    let mut carry = false;
    for (a, &b) in acc.iter_mut().zip(x) {
        let (s1, c1) = a.overflowing_add(b);
        let (s2, c2) = s1.overflowing_add(carry as u64);
        *a = s2;
        carry = c1 | c2;
    }
}

/// Adds the signed product `sign(a) * |a| * |b|` (magnitudes as limbs) into a two's-complement
/// accumulator of `N` limbs.
#[inline(always)]
fn acc_product<const N: usize>(acc: &mut [u64; N], neg: bool, a: &[u64], b: &[u64]) {
    let mut p = [0u64; N];
    mul_mag(a, b, &mut p[..a.len() + b.len()]);
    if neg {
        neg_in_place(&mut p);
    }
    add_in_place(acc, &p);
}

#[inline(always)]
fn is_neg<const N: usize>(a: &[u64; N]) -> bool {
    a[N - 1] >> 63 != 0
}

/// Two's complement to (negative, magnitude).
#[inline(always)]
fn to_sign_mag<const N: usize>(mut a: [u64; N]) -> (bool, [u64; N]) {
    let n = is_neg(&a);
    if n {
        neg_in_place(&mut a);
    }
    (n, a)
}

/// 256-bit two's-complement integer (little-endian limbs).
#[derive(Copy, Clone)]
struct I256([u64; 4]);

impl I256 {
    const ZERO: I256 = I256([0; 4]);

    /// self += z * m (exact; the caller keeps |result| < 2^255).
    #[inline(always)]
    fn add_mul_64_128(&mut self, z: i64, m: i128) {
        let neg = (z < 0) != (m < 0);
        let a = z.unsigned_abs() as u128;
        let b = m.unsigned_abs();
        let p0 = a * (b as u64 as u128);
        let p1 = a * (b >> 64);
        let lo = p0 as u64;
        let t = (p0 >> 64) + (p1 as u64 as u128);
        let mid = t as u64;
        let hi = ((p1 >> 64) + (t >> 64)) as u64;
        let mut p = [lo, mid, hi, 0];
        if neg {
            neg_in_place(&mut p);
        }
        add_in_place(&mut self.0, &p);
    }

    /// (negative, magnitude in 3 limbs) — the magnitude is < 2^192 by construction.
    #[inline(always)]
    fn sign_mag(self) -> (bool, [u64; 3]) {
        let (n, m) = to_sign_mag(self.0);
        (n, [m[0], m[1], m[2]])
    }
}

/// Sign of Shewchuk's `insphere(a, b, c, d, e)` computed exactly, or `None` when the
/// coordinates do not fit the integer grid.
#[inline(always)]
pub(crate) fn insphere_sign(p: [DVec3; 5]) -> Option<i32> {
    let coords: [f64; 15] = [
        p[0].x, p[0].y, p[0].z, p[1].x, p[1].y, p[1].z, p[2].x, p[2].y, p[2].z, p[3].x, p[3].y,
        p[3].z, p[4].x, p[4].y, p[4].z,
    ];
    let mut dec = [(false, 0u64, 0i32); 15];
    let mut lo = i32::MAX;
    let mut hi = i32::MIN;
    for (k, &c) in coords.iter().enumerate() {
        if c == 0.0 {
            continue;
        }
        let d = decompose(c);
        lo = lo.min(d.2);
        hi = hi.max(d.2 + 63 - d.1.leading_zeros() as i32);
        dec[k] = d;
    }
    if lo == i32::MAX {
        return Some(0);
    }
    // Every value must be < 2^62 on the grid 2^lo so that differences fit in i64.
    if hi - lo > 61 {
        return None;
    }
    let mut v = [0i64; 15];
    for k in 0..15 {
        let (neg, m, e) = dec[k];
        if m == 0 {
            continue;
        }
        let x = (m << (e - lo)) as i64;
        v[k] = if neg { -x } else { x };
    }
    // Differences to e (exact).
    let mut d = [[0i64; 3]; 4];
    for i in 0..4 {
        for j in 0..3 {
            d[i][j] = v[3 * i + j] - v[12 + j];
        }
    }
    let m2 = |i: usize, j: usize| -> i128 {
        d[i][0] as i128 * d[j][1] as i128 - d[j][0] as i128 * d[i][1] as i128
    };
    let ab = m2(0, 1);
    let bc = m2(1, 2);
    let cd = m2(2, 3);
    let da = m2(3, 0);
    let ac = m2(0, 2);
    let bd = m2(1, 3);
    // 3x3 minors: sums of three i64 * i128 products (< 2^192), as I256.
    #[inline(always)]
    fn minor3(terms: [(i64, i128); 3]) -> I256 {
        let mut acc = I256::ZERO;
        for (z, m) in terms {
            acc.add_mul_64_128(z, m);
        }
        acc
    }
    let (az, bz, cz, dz) = (d[0][2], d[1][2], d[2][2], d[3][2]);
    // abc = az*bc - bz*ac + cz*ab
    let abc = minor3([(az, bc), (-bz, ac), (cz, ab)]);
    // bcd = bz*cd - cz*bd + dz*bc
    let bcd = minor3([(bz, cd), (-cz, bd), (dz, bc)]);
    // cda = cz*da + dz*ac + az*cd
    let cda = minor3([(cz, da), (dz, ac), (az, cd)]);
    // dab = dz*ab + az*bd + bz*da
    let dab = minor3([(dz, ab), (az, bd), (bz, da)]);
    let lift = |i: usize| -> u128 {
        (d[i][0] as i128 * d[i][0] as i128) as u128
            + (d[i][1] as i128 * d[i][1] as i128) as u128
            + (d[i][2] as i128 * d[i][2] as i128) as u128
    };
    // det = (dlift*abc - clift*dab) + (blift*cda - alift*bcd)
    let mut acc = [0u64; 6];
    let terms = [
        (lift(3), abc, false),
        (lift(2), dab, true),
        (lift(1), cda, false),
        (lift(0), bcd, true),
    ];
    for (l, m, flip) in terms {
        let (mn, mm) = m.sign_mag();
        let lm = [l as u64, (l >> 64) as u64];
        acc_product(&mut acc, mn ^ flip, &lm, &mm);
    }
    if acc.iter().all(|&x| x == 0) {
        Some(0)
    } else if is_neg(&acc) {
        Some(-1)
    } else {
        Some(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robust_sign(p: [DVec3; 5]) -> i32 {
        let s = crate::predicates::insphere_robust(p[0], p[1], p[2], p[3], p[4]);
        if s > 0.0 {
            1
        } else if s < 0.0 {
            -1
        } else {
            0
        }
    }

    #[test]
    fn matches_robust_on_near_degenerate_inputs() {
        let mut s = 99u64;
        let mut r = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut checked = 0;
        for _ in 0..20000 {
            // Points on the unit sphere (rounded), close together, plus exact integer cases.
            let c = DVec3::new(r(), r(), r()).normalize();
            let mut p = [DVec3::ZERO; 5];
            for q in &mut p {
                *q = (c + DVec3::new(r(), r(), r()) * 0.05).normalize();
            }
            if let Some(sg) = insphere_sign(p) {
                assert_eq!(sg, robust_sign(p));
                checked += 1;
            }
            let g = |x: f64| (x * 4.0).round();
            let p2 = [0, 1, 2, 3, 4].map(|_| DVec3::new(g(r()), g(r()), g(r())));
            assert_eq!(insphere_sign(p2), Some(robust_sign(p2)));
        }
        assert!(checked > 15000);
        // Cube corners: exactly cospherical.
        let p = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(1.0, 1.0, 1.0),
        ];
        assert_eq!(insphere_sign(p), Some(0));
        // Huge exponent spread: not representable.
        let mut q = p;
        q[1].y = 1e-30;
        assert_eq!(insphere_sign(q), None);
    }
}
