//! Fast exact in-sphere sign with fixed-width integer arithmetic.
//!
//! Near-cospherical inputs (e.g. points on a sphere) defeat the floating-point filter in almost
//! every in-sphere test, and the general adaptive expansion code is slow there. When the 15
//! coordinates of the five points fit on one binary grid of at most 61 significant bits (the
//! usual case: all magnitudes within a factor 2^8 of the largest, or exact zeros), every
//! coordinate is an exact integer multiple of a common power of two, the differences are exact
//! `i64`s, and the 4×4 lifted determinant is evaluated exactly in 384-bit two's-complement
//! integers. Otherwise `None` is returned and the caller uses `robust`.

use glam::DVec3;

/// Sign of Shewchuk's `insphere(a, b, c, d, e)` computed exactly, or `None` when the
/// coordinates do not fit the integer grid.
#[inline(always)]
pub(crate) fn insphere_sign(p: [DVec3; 5]) -> Option<i32> {
    let coords: [f64; 15] = [
        p[0].x, p[0].y, p[0].z, p[1].x, p[1].y, p[1].z, p[2].x, p[2].y, p[2].z, p[3].x, p[3].y,
        p[3].z, p[4].x, p[4].y, p[4].z,
    ];
    // Scale by a power of two so that the largest magnitude is below 2^61, then require every
    // scaled coordinate to be an integer (exact: scaling by 2^k only changes the exponent).
    let mut m = 0.0f64;
    for &c in &coords {
        let a = c.abs();
        m = if a > m { a } else { m };
    }
    if m == 0.0 {
        return Some(0);
    }
    let e = ((m.to_bits() >> 52) & 0x7ff) as i32 - 1023; // m in [2^e, 2^(e+1))
    if !(-900..=900).contains(&e) {
        return None;
    }
    let k = 60 - e;
    let scale = f64::from_bits(((k + 1023) as u64) << 52);
    let mut v = [0i64; 15];
    let mut exact = true;
    for i in 0..15 {
        let x = coords[i] * scale;
        debug_assert!(x.is_finite() && x.abs() < (1u64 << 61) as f64);
        // SAFETY: x is finite (coordinates are checked at insertion) and |x| < 2^61 (scaled
        // by the largest magnitude), so it is in range; the conversion is exact iff x is an
        // integer, which the round trip checks.
        let xi = unsafe { x.to_int_unchecked::<i64>() };
        exact &= xi as f64 == x;
        v[i] = xi;
    }
    if !exact {
        return insphere_sign_wide(&coords, e);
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
    // 3x3 minors: sums of three i64 * i128 products (|.| < 2^190 each), as sign + magnitude.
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
    // det = (dlift*abc - clift*dab) + (blift*cda - alift*bcd); lifts are >= 0.
    //
    // The minors are exact, so the remaining sum of four products is usually decided in
    // floating point: each term below is within 6u of its true value (u = 2^-53: one rounding
    // for the lift, at most four for the minor's conversion, one for the product) and the
    // three additions add at most 3u of the sum of magnitudes, so 16u * sum|t| bounds the error.
    let to_f = |(n, m): (bool, [u64; 3])| -> f64 {
        let x = (m[2] as f64 * 18446744073709551616.0 + m[1] as f64) * 18446744073709551616.0
            + m[0] as f64;
        if n {
            -x
        } else {
            x
        }
    };
    let t = [
        lift(3) as f64 * to_f(abc),
        -(lift(2) as f64 * to_f(dab)),
        lift(1) as f64 * to_f(cda),
        -(lift(0) as f64 * to_f(bcd)),
    ];
    let approx = (t[0] + t[1]) + (t[2] + t[3]);
    let bound = 16.0 * f64::EPSILON * 0.5 * ((t[0].abs() + t[1].abs()) + (t[2].abs() + t[3].abs()));
    if approx > bound {
        return Some(1);
    }
    if -approx > bound {
        return Some(-1);
    }
    let mut pos = [0u64; 6];
    let mut neg = [0u64; 6];
    for (l, (mneg, mm), flip) in [
        (lift(3), abc, false),
        (lift(2), dab, true),
        (lift(1), cda, false),
        (lift(0), bcd, true),
    ] {
        let prod = mul_128_192(l, mm);
        if mneg ^ flip {
            add6(&mut neg, &prod);
        } else {
            add6(&mut pos, &prod);
        }
    }
    Some(cmp_mag(&pos, &neg))
}

/// Sign and magnitude (3 limbs, < 2^192) of a sum of three `i64 * i128` products.
#[inline(always)]
fn minor3(terms: [(i64, i128); 3]) -> (bool, [u64; 3]) {
    let mut pos = [0u64; 4];
    let mut neg = [0u64; 4];
    for (z, m) in terms {
        let p = mul_64_128(z.unsigned_abs(), m.unsigned_abs());
        if (z < 0) != (m < 0) {
            add4(&mut neg, &p);
        } else {
            add4(&mut pos, &p);
        }
    }
    // |pos - neg| with its sign.
    let (n, big, small) = if cmp_mag(&pos, &neg) < 0 {
        (true, neg, pos)
    } else {
        (false, pos, neg)
    };
    let mut r = [0u64; 3];
    let mut borrow = false;
    for i in 0..3 {
        let (d1, b1) = big[i].overflowing_sub(small[i]);
        let (d2, b2) = d1.overflowing_sub(borrow as u64);
        r[i] = d2;
        borrow = b1 | b2;
    }
    (n, r)
}

/// `a * b` for a < 2^64, b < 2^128, as 3 limbs.
#[inline(always)]
fn mul_64_128(a: u64, b: u128) -> [u64; 3] {
    let a = a as u128;
    let p0 = a * (b as u64 as u128);
    let p1 = a * (b >> 64);
    let t = (p0 >> 64) + (p1 as u64 as u128);
    [p0 as u64, t as u64, ((p1 >> 64) + (t >> 64)) as u64]
}

/// `a * b` for a < 2^128, b < 2^192, as 5 limbs.
#[inline(always)]
fn mul_128_192(a: u128, b: [u64; 3]) -> [u64; 5] {
    let lo = mul_64_192(a as u64, b);
    let hi = mul_64_192((a >> 64) as u64, b);
    let mut r = [lo[0], lo[1], lo[2], lo[3], 0];
    let mut carry = false;
    for i in 0..4 {
        let (s1, c1) = r[i + 1].overflowing_add(hi[i]);
        let (s2, c2) = s1.overflowing_add(carry as u64);
        r[i + 1] = s2;
        carry = c1 | c2;
    }
    r
}

#[inline(always)]
fn mul_64_192(a: u64, b: [u64; 3]) -> [u64; 4] {
    let a = a as u128;
    let p0 = a * b[0] as u128;
    let p1 = a * b[1] as u128 + (p0 >> 64);
    let p2 = a * b[2] as u128 + (p1 >> 64);
    [p0 as u64, p1 as u64, p2 as u64, (p2 >> 64) as u64]
}

#[inline(always)]
fn add4(acc: &mut [u64; 4], x: &[u64; 3]) {
    let mut carry = false;
    for i in 0..4 {
        let xi = if i < 3 { x[i] } else { 0 };
        let (s1, c1) = acc[i].overflowing_add(xi);
        let (s2, c2) = s1.overflowing_add(carry as u64);
        acc[i] = s2;
        carry = c1 | c2;
    }
}

#[inline(always)]
fn add6(acc: &mut [u64; 6], x: &[u64; 5]) {
    let mut carry = false;
    for i in 0..6 {
        let xi = if i < 5 { x[i] } else { 0 };
        let (s1, c1) = acc[i].overflowing_add(xi);
        let (s2, c2) = s1.overflowing_add(carry as u64);
        acc[i] = s2;
        carry = c1 | c2;
    }
}

/// Sign of `a - b` for unsigned little-endian magnitudes.
#[inline(always)]
fn cmp_mag<const N: usize>(a: &[u64; N], b: &[u64; N]) -> i32 {
    for i in (0..N).rev() {
        if a[i] != b[i] {
            return if a[i] > b[i] { 1 } else { -1 };
        }
    }
    0
}

/// Sign-magnitude integer with `N` little-endian limbs (for the wide, rare case).
#[derive(Copy, Clone)]
struct Big<const N: usize> {
    neg: bool,
    mag: [u64; N],
}

impl<const N: usize> Big<N> {
    fn from_i128(x: i128) -> Self {
        let m = x.unsigned_abs();
        let mut mag = [0u64; N];
        mag[0] = m as u64;
        mag[1] = (m >> 64) as u64;
        Big { neg: x < 0, mag }
    }

    fn is_zero(&self) -> bool {
        self.mag.iter().all(|&x| x == 0)
    }

    /// Exact product into `M >= N + K` limbs.
    fn mul<const K: usize, const M: usize>(&self, o: &Big<K>) -> Big<M> {
        let mut mag = [0u64; M];
        for i in 0..N {
            let mut carry = 0u128;
            for j in 0..K {
                let t = self.mag[i] as u128 * o.mag[j] as u128 + mag[i + j] as u128 + carry;
                mag[i + j] = t as u64;
                carry = t >> 64;
            }
            let mut k = i + K;
            while carry != 0 && k < M {
                let t = mag[k] as u128 + carry;
                mag[k] = t as u64;
                carry = t >> 64;
                k += 1;
            }
        }
        Big {
            neg: self.neg != o.neg,
            mag,
        }
    }

    /// Exact sum (the caller keeps the result below 2^(64 N)).
    fn add(&self, o: &Big<N>) -> Big<N> {
        if self.neg == o.neg {
            let mut mag = [0u64; N];
            let mut carry = false;
            for i in 0..N {
                let (s1, c1) = self.mag[i].overflowing_add(o.mag[i]);
                let (s2, c2) = s1.overflowing_add(carry as u64);
                mag[i] = s2;
                carry = c1 | c2;
            }
            return Big { neg: self.neg, mag };
        }
        let (big, small) = if cmp_mag(&self.mag, &o.mag) >= 0 {
            (self, o)
        } else {
            (o, self)
        };
        let mut mag = [0u64; N];
        let mut borrow = false;
        for i in 0..N {
            let (d1, b1) = big.mag[i].overflowing_sub(small.mag[i]);
            let (d2, b2) = d1.overflowing_sub(borrow as u64);
            mag[i] = d2;
            borrow = b1 | b2;
        }
        Big { neg: big.neg, mag }
    }

    fn negated(&self) -> Big<N> {
        Big {
            neg: !self.neg,
            mag: self.mag,
        }
    }

    fn sign(&self) -> i32 {
        if self.is_zero() {
            0
        } else if self.neg {
            -1
        } else {
            1
        }
    }
}

/// The same determinant on a grid of up to 125 bits (coordinates within 2^72 of the largest):
/// `i128` coordinates, 640-bit result. Slower, and needed only for widely spread magnitudes.
#[cold]
#[inline(never)]
fn insphere_sign_wide(coords: &[f64; 15], e: i32) -> Option<i32> {
    let k = 124 - e;
    if !(-1000..=1000).contains(&k) {
        return None;
    }
    let scale = f64::from_bits(((k + 1023) as u64) << 52);
    let mut v = [0i128; 15];
    for i in 0..15 {
        let x = coords[i] * scale;
        let xi = x as i128; // |x| < 2^125
        if xi as f64 != x {
            return None;
        }
        v[i] = xi;
    }
    let mut d = [[Big::<2>::from_i128(0); 3]; 4];
    for i in 0..4 {
        for j in 0..3 {
            d[i][j] = Big::from_i128(v[3 * i + j] - v[12 + j]);
        }
    }
    let m2 = |i: usize, j: usize| -> Big<4> {
        let p: Big<4> = d[i][0].mul(&d[j][1]);
        let q: Big<4> = d[j][0].mul(&d[i][1]);
        p.add(&q.negated())
    };
    let (ab, bc, cd, da, ac, bd) = (m2(0, 1), m2(1, 2), m2(2, 3), m2(3, 0), m2(0, 2), m2(1, 3));
    let m3 = |t: [(Big<2>, Big<4>, bool); 3]| -> Big<6> {
        let mut acc = Big::<6> {
            neg: false,
            mag: [0; 6],
        };
        for (z, m, minus) in t {
            let p: Big<6> = z.mul(&m);
            acc = acc.add(&if minus { p.negated() } else { p });
        }
        acc
    };
    let (az, bz, cz, dz) = (d[0][2], d[1][2], d[2][2], d[3][2]);
    let abc = m3([(az, bc, false), (bz, ac, true), (cz, ab, false)]);
    let bcd = m3([(bz, cd, false), (cz, bd, true), (dz, bc, false)]);
    let cda = m3([(cz, da, false), (dz, ac, false), (az, cd, false)]);
    let dab = m3([(dz, ab, false), (az, bd, false), (bz, da, false)]);
    let lift = |i: usize| -> Big<4> {
        let mut acc = Big::<4> {
            neg: false,
            mag: [0; 4],
        };
        for j in 0..3 {
            let sq: Big<4> = d[i][j].mul(&d[i][j]);
            acc = acc.add(&sq);
        }
        acc
    };
    let t1: Big<10> = lift(3).mul(&abc);
    let t2: Big<10> = lift(2).mul(&dab);
    let t3: Big<10> = lift(1).mul(&cda);
    let t4: Big<10> = lift(0).mul(&bcd);
    let det = t1.add(&t2.negated()).add(&t3.add(&t4.negated()));
    Some(det.sign())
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
        // Wide exponent spread: the 125-bit grid; beyond that, not representable.
        for _ in 0..2000 {
            let c = DVec3::new(r(), r(), r()).normalize();
            let mut p = [DVec3::ZERO; 5];
            for q in &mut p {
                *q = (c + DVec3::new(r(), r(), r()) * 0.05).normalize();
            }
            p[1].y = r() * 1e-6;
            p[3].z = r() * 1e-12;
            assert_eq!(insphere_sign(p), Some(robust_sign(p)));
        }
        let mut q = p;
        q[1].y = 1e-30;
        assert_eq!(insphere_sign(q), None);
    }
}
