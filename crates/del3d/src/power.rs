//! Predicates and constructions of weighted points (re-exported by [`crate::predicates`]).
//!
//! A weighted point `(p, w)` is the ball of center `p` and squared radius `w`; the power of `x`
//! with respect to it is `|x − p|² − w`. Lifting `(p, w)` to `(p, |p|² − w)` turns the regular
//! (power) triangulation into the projection of a lower convex hull, so every predicate is the
//! unweighted one with the lifted coordinate shifted by the weight.
//!
//! # Perturbation
//!
//! Degenerate power tests are decided by the scheme of Devillers & Teillaud (2011) with the
//! same ordering as the unweighted predicates: the lifted coordinate of the point with index
//! `i` is raised by `ε^(N − i)` (equivalently its weight is lowered), so the point with the
//! largest index is perturbed the most. The cofactors of the lifted column do not involve the
//! weights, so the degenerate branch is *exactly* the unweighted one (`insphere_degenerate`,
//! `coplanar_degenerate`): the weighted predicates with all weights zero are the unweighted
//! predicates, decisions included, and the two families describe one perturbed configuration.

use glam::DVec3;

use crate::bigint::{decompose, BigInt};
use crate::predicates::{
    circumcenter, coplanar_degenerate, coplanar_incircle_sos, insphere, insphere_degenerate,
    insphere_sos, orient3d,
};

/// Plain maximum (see `predicates::fmax`: NaN makes the determinant NaN and fails the filter).
#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Exact power test: **positive** when the weighted point `(q, wq)` is in conflict with the
/// positively oriented (`orient3d(p0, p1, p2, p3) > 0`) weighted tetrahedron `(p, w)` — the
/// power of `q` with respect to the tetrahedron's orthosphere is below `wq`, i.e. the lifted
/// `q` lies below the hyperplane through the lifted vertices — negative when it is not, zero
/// when `(q, wq)` is orthogonal to the orthosphere. Only the sign is meaningful.
///
/// The value is the determinant of the rows `[x, y, z, x² + y² + z² − w, 1]` of the five
/// points, in the sign convention of [`insphere`] (to which it reduces, bit for bit, when all
/// five weights are zero). A floating-point filter with a forward error bound decides almost
/// every call; otherwise the determinant is evaluated exactly in big integers (every double is
/// an integer multiple of a common power of two), so the sign is exact for all finite inputs
/// whose filter arithmetic does not overflow or underflow (see the crate's *Range*).
pub fn power_test(p: [DVec3; 4], w: [f64; 4], q: DVec3, wq: f64) -> f64 {
    if w == [0.0; 4] && wq == 0.0 {
        return insphere(p[0], p[1], p[2], p[3], q);
    }
    let (det, errbound) = power_filter(p, w, q, wq);
    if det > errbound || -det > errbound {
        return det;
    }
    power_exact_sign(p, w, q, wq) as f64
}

/// Floating-point power determinant and its error bound.
///
/// Shewchuk's stage-A in-sphere evaluation with the lifted entries `|d|² − (w − wq)`. The
/// longest chain of roundings is still 9 operations (the lifted entry gains one subtraction,
/// but stays shallower than the 3×3 minors), so Shewchuk's constant still bounds the error
/// relative to the permanent, provided the permanent uses `|d|² + |w − wq|` for the lifted
/// entries; `25 mx my mz ml` bounds that permanent as in `predicates::insphere_filter`.
#[inline]
fn power_filter(p: [DVec3; 4], w: [f64; 4], q: DVec3, wq: f64) -> (f64, f64) {
    const EPSILON: f64 = f64::EPSILON * 0.5;
    const ISPERRBOUND_A: f64 = (16.0 + 224.0 * EPSILON) * EPSILON;
    let d = p.map(|x| x - q);
    let ab = d[0].x * d[1].y - d[1].x * d[0].y;
    let bc = d[1].x * d[2].y - d[2].x * d[1].y;
    let cd = d[2].x * d[3].y - d[3].x * d[2].y;
    let da = d[3].x * d[0].y - d[0].x * d[3].y;
    let ac = d[0].x * d[2].y - d[2].x * d[0].y;
    let bd = d[1].x * d[3].y - d[3].x * d[1].y;
    let abc = d[0].z * bc - d[1].z * ac + d[2].z * ab;
    let bcd = d[1].z * cd - d[2].z * bd + d[3].z * bc;
    let cda = d[2].z * da + d[3].z * ac + d[0].z * cd;
    let dab = d[3].z * ab + d[0].z * bd + d[1].z * da;
    let sq = d.map(|x| x.x * x.x + x.y * x.y + x.z * x.z);
    let dw = w.map(|wi| wi - wq);
    let lift = [0, 1, 2, 3].map(|i| sq[i] - dw[i]);
    let det = (lift[3] * abc - lift[2] * dab) + (lift[1] * cda - lift[0] * bcd);
    let mut mx = 0.0f64;
    let mut my = 0.0f64;
    let mut mz = 0.0f64;
    let mut ml = 0.0f64;
    for i in 0..4 {
        mx = fmax(mx, d[i].x.abs());
        my = fmax(my, d[i].y.abs());
        mz = fmax(mz, d[i].z.abs());
        ml = fmax(ml, sq[i] + dw[i].abs());
    }
    let permanent = 25.0 * (mx * my) * (mz * ml);
    (det, ISPERRBOUND_A * permanent)
}

/// Exact sign of the power determinant of [`power_test`], in big integers.
#[cold]
#[inline(never)]
pub(crate) fn power_exact_sign(p: [DVec3; 4], w: [f64; 4], q: DVec3, wq: f64) -> i32 {
    let pts = [p[0], p[1], p[2], p[3], q];
    let ws = [w[0], w[1], w[2], w[3], wq];
    // Common scale: coordinates become integers at 2^s, weights (squared lengths) at 2^(2s).
    // The determinant is homogeneous (x, y, z of degree 1, the lifted entry of degree 2), so
    // scaling by a power of two only multiplies it by a positive factor.
    let mut s = i32::MAX;
    for x in pts.iter().flat_map(|p| p.to_array()) {
        if let Some((_, e)) = decompose(x) {
            s = s.min(e);
        }
    }
    for &x in &ws {
        if let Some((_, e)) = decompose(x) {
            s = s.min(e.div_euclid(2));
        }
    }
    if s == i32::MAX {
        return 0; // everything is zero
    }
    let coord = |x: f64| BigInt::from_f64_scaled(x, s);
    let qi = [coord(q.x), coord(q.y), coord(q.z)];
    let wqi = BigInt::from_f64_scaled(wq, 2 * s);
    let d: Vec<[BigInt; 3]> = p
        .iter()
        .map(|pi| {
            [
                coord(pi.x).sub(&qi[0]),
                coord(pi.y).sub(&qi[1]),
                coord(pi.z).sub(&qi[2]),
            ]
        })
        .collect();
    let lift: Vec<BigInt> = (0..4)
        .map(|i| {
            let sq = d[i][0]
                .mul(&d[i][0])
                .add(&d[i][1].mul(&d[i][1]))
                .add(&d[i][2].mul(&d[i][2]));
            sq.sub(&BigInt::from_f64_scaled(w[i], 2 * s).sub(&wqi))
        })
        .collect();
    let m2 = |i: usize, j: usize| d[i][0].mul(&d[j][1]).sub(&d[j][0].mul(&d[i][1]));
    let (ab, bc, cd, da, ac, bd) = (m2(0, 1), m2(1, 2), m2(2, 3), m2(3, 0), m2(0, 2), m2(1, 3));
    let z = |i: usize| &d[i][2];
    let abc = z(0).mul(&bc).sub(&z(1).mul(&ac)).add(&z(2).mul(&ab));
    let bcd = z(1).mul(&cd).sub(&z(2).mul(&bd)).add(&z(3).mul(&bc));
    let cda = z(2).mul(&da).add(&z(3).mul(&ac)).add(&z(0).mul(&cd));
    let dab = z(3).mul(&ab).add(&z(0).mul(&bd)).add(&z(1).mul(&da));
    let det = lift[3]
        .mul(&abc)
        .sub(&lift[2].mul(&dab))
        .add(&lift[1].mul(&cda).sub(&lift[0].mul(&bcd)));
    det.signum()
}

/// Perturbed power test ("is `(q, wq)` in conflict with the weighted tetrahedron?").
///
/// `p`, `w` are the points and weights of a positively oriented tetrahedron with vertex indices
/// `idx`; `(q, wq)` is the query with index `qi` (all five indices distinct). Never ambiguous:
/// a zero power test is decided by the perturbation ordered by index (see the module docs).
/// With all weights zero this is [`insphere_sos`].
#[inline]
pub fn power_test_sos(
    p: [DVec3; 4],
    w: [f64; 4],
    idx: [u32; 4],
    q: DVec3,
    wq: f64,
    qi: u32,
) -> bool {
    if w == [0.0; 4] && wq == 0.0 {
        return insphere_sos(p, idx, q, qi);
    }
    let s = power_test(p, w, q, wq);
    if s != 0.0 {
        return s > 0.0;
    }
    insphere_degenerate(p, idx, q, qi)
}

/// Perturbed power test of `(q, wq)`, coplanar with the non-degenerate weighted triangle
/// `(p, w)` (indices `idx`, query index `qi`), against the triangle's orthocircle in their
/// common plane: true when the power of `q` with respect to that circle is below `wq`.
///
/// `off` is any point not coplanar with `p`: the orthosphere of `p` and `(off, 0)` cuts the
/// plane in the orthocircle of `p` (its power restricted to the plane is a circle's power,
/// orthogonal to the three weighted points), which makes the in-plane test an exact 3D power
/// test. With all weights zero this is [`coplanar_incircle_sos`].
pub fn coplanar_power_sos(
    p: [DVec3; 3],
    w: [f64; 3],
    idx: [u32; 3],
    q: DVec3,
    wq: f64,
    qi: u32,
    off: DVec3,
) -> bool {
    if w == [0.0; 3] && wq == 0.0 {
        return coplanar_incircle_sos(p, idx, q, qi, off);
    }
    let s = if orient3d(p[0], p[1], p[2], off) > 0.0 {
        power_test([p[0], p[1], p[2], off], [w[0], w[1], w[2], 0.0], q, wq)
    } else {
        power_test([p[1], p[0], p[2], off], [w[1], w[0], w[2], 0.0], q, wq)
    };
    if s != 0.0 {
        return s > 0.0;
    }
    coplanar_degenerate(p, idx, q, qi)
}

/// Power center (orthocenter) of the weighted tetrahedron: the point whose power
/// `|x − p|² − w` is the same for all four weighted points, computed relative to `a`.
///
/// With all weights zero this is [`circumcenter`] (bit for bit). Non-finite for a flat
/// tetrahedron.
#[allow(clippy::too_many_arguments)]
pub fn power_center(
    a: DVec3,
    wa: f64,
    b: DVec3,
    wb: f64,
    c: DVec3,
    wc: f64,
    d: DVec3,
    wd: f64,
) -> DVec3 {
    if wa == 0.0 && wb == 0.0 && wc == 0.0 && wd == 0.0 {
        return circumcenter(a, b, c, d);
    }
    let u = b - a;
    let v = c - a;
    let w = d - a;
    // Equal powers: 2 (p_i − a) · (x − a) = |p_i − a|² − (w_i − wa), a 3×3 system solved by
    // Cramer's rule as in `circumcenter`, with the same exact denominator.
    let lu = u.length_squared() - (wb - wa);
    let lv = v.length_squared() - (wc - wa);
    let lw = w.length_squared() - (wd - wa);
    let det = -orient3d(a, b, c, d);
    let num = lu * v.cross(w) + lv * w.cross(u) + lw * u.cross(v);
    a + num / (2.0 * det)
}

/// Weighted circumcenter of a weighted triangle within its plane: the point of the plane with
/// equal power to the three weighted points (the foot of the triangle's power line). With zero
/// weights, the circumcenter. Non-finite for a degenerate triangle.
pub fn power_center_facet(a: DVec3, wa: f64, b: DVec3, wb: f64, c: DVec3, wc: f64) -> DVec3 {
    let u = b - a;
    let v = c - a;
    let n = u.cross(v);
    let lu = u.length_squared() - (wb - wa);
    let lv = v.length_squared() - (wc - wa);
    // x − a = (lu (v × n) + lv (n × u)) / (2 |n|²) satisfies 2u·(x − a) = lu, 2v·(x − a) = lv
    // and lies in the plane.
    a + (lu * v.cross(n) + lv * n.cross(u)) / (2.0 * n.length_squared())
}

/// Point of the segment's line with equal power to the two weighted endpoints (the midpoint
/// for equal weights).
pub fn power_center_edge(a: DVec3, wa: f64, b: DVec3, wb: f64) -> DVec3 {
    let u = b - a;
    a + u * (0.5 + (wa - wb) / (2.0 * u.length_squared()))
}

#[cfg(test)]
mod tests;
