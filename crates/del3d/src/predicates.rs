//! Exact geometric predicates and their symbolically perturbed (`_sos`) versions.
//!
//! # Sign conventions
//!
//! [`orient3d`] is Shewchuk's `orient3d` (through the `robust` crate): it is **positive** when `d`
//! lies *below* the plane through `a, b, c`, where "below" means that `a, b, c` appear
//! counter-clockwise when seen from *above*. Equivalently `orient3d(a,b,c,d) = det[a-d; b-d; c-d]`,
//! which is positive when the normal `(b-a)×(c-a)` points away from `d`.
//!
//! The triangulation keeps every finite tetrahedron `(v0,v1,v2,v3)` with `orient3d > 0`.
//! [`insphere`] is positive when `e` lies strictly inside the sphere through a positively
//! oriented `a, b, c, d`.
//!
//! # Perturbation
//!
//! Degenerate (zero) answers are resolved by the symbolic perturbation of Devillers & Teillaud
//! (as implemented by CGAL's `Delaunay_triangulation_3`), ordered by vertex index: the point with
//! the largest index is perturbed the most. The resulting triangulation is the unique Delaunay
//! triangulation of the perturbed point set, whatever the insertion order.
//!
//! The weighted predicates ([`power_test`], [`power_test_sos`], [`coplanar_power_sos`]) and
//! constructions ([`power_center`], [`power_center_facet`], [`power_center_edge`]) share that
//! perturbation; with zero weights they are the unweighted ones.

use glam::DVec3;
use robust::Coord3D;

pub use crate::power::{
    coplanar_power_sos, power_center, power_center_edge, power_center_facet, power_test,
    power_test_sos,
};

#[inline(always)]
fn c3(p: DVec3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// Exact orientation of `d` relative to the plane `a, b, c`: the workspace's one `orient3d`.
///
/// The value is `det[a − d; b − d; c − d] = (a − d) · ((b − a) × (c − a))`: **positive** when `d`
/// lies on the side of the plane that the normal `(b − a) × (c − a)` points away from (so
/// `a, b, c` appear clockwise seen from `d`), negative on the other side, zero when the four
/// points are coplanar. Swapping any two arguments flips the sign. This is Shewchuk's
/// convention ("positive when `d` is below the plane of a counter-clockwise `a, b, c`").
///
/// The sign is exact. The returned value is bit for bit `robust::orient3d(a, b, c, d)`:
/// Shewchuk's stage-A filter inline (the same formula and bound as `robust::orient3d`), then
/// `robust::orient3d` itself when the filter cannot decide.
#[inline(always)]
pub fn orient3d(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> f64 {
    const EPSILON: f64 = f64::EPSILON * 0.5;
    const O3DERRBOUND_A: f64 = (7.0 + 56.0 * EPSILON) * EPSILON;
    let adx = a.x - d.x;
    let bdx = b.x - d.x;
    let cdx = c.x - d.x;
    let ady = a.y - d.y;
    let bdy = b.y - d.y;
    let cdy = c.y - d.y;
    let adz = a.z - d.z;
    let bdz = b.z - d.z;
    let cdz = c.z - d.z;
    let bdxcdy = bdx * cdy;
    let cdxbdy = cdx * bdy;
    let cdxady = cdx * ady;
    let adxcdy = adx * cdy;
    let adxbdy = adx * bdy;
    let bdxady = bdx * ady;
    let det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * adz.abs()
        + (cdxady.abs() + adxcdy.abs()) * bdz.abs()
        + (adxbdy.abs() + bdxady.abs()) * cdz.abs();
    let errbound = O3DERRBOUND_A * permanent;
    if det > errbound || -det > errbound {
        return det;
    }
    orient3d_robust(a, b, c, d)
}

#[cold]
#[inline(never)]
fn orient3d_robust(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> f64 {
    robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Exact in-sphere test: positive when `e` is strictly inside the sphere through the
/// positively oriented (`orient3d(a,b,c,d) > 0`) tetrahedron `a, b, c, d`, negative outside, zero
/// on it. Only the sign is meaningful.
///
/// Shewchuk's floating-point filter first; when it cannot decide, an exact fixed-width integer
/// evaluation (module `exact`), and `robust::insphere`'s adaptive arithmetic as the last resort.
#[inline]
pub fn insphere(a: DVec3, b: DVec3, c: DVec3, d: DVec3, e: DVec3) -> f64 {
    let (det, errbound) = insphere_filter(a, b, c, d, e);
    if det > errbound || -det > errbound {
        return det;
    }
    insphere_exact(a, b, c, d, e)
}

/// Exact in-sphere sign without the floating-point filter (for callers whose filter failed).
#[cold]
#[inline(never)]
pub(crate) fn insphere_exact(a: DVec3, b: DVec3, c: DVec3, d: DVec3, e: DVec3) -> f64 {
    match crate::exact::insphere_sign([a, b, c, d, e]) {
        Some(s) => s as f64,
        None => insphere_robust(a, b, c, d, e),
    }
}

/// `robust::insphere` unchanged (the reference implementation). Never inlined: its large
/// stack frame would slow down its callers.
#[inline(never)]
pub(crate) fn insphere_robust(a: DVec3, b: DVec3, c: DVec3, d: DVec3, e: DVec3) -> f64 {
    robust::insphere(c3(a), c3(b), c3(c), c3(d), c3(e))
}

/// Plain maximum (one instruction; `f64::max`'s NaN rules cost several). A NaN anywhere makes
/// the determinant NaN, which fails both filter comparisons, so the bound may ignore it.
#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Shewchuk's stage-A in-sphere filter (the same formula and bound as `robust::insphere`):
/// returns the floating-point determinant and its error bound.
#[inline(always)]
pub(crate) fn insphere_filter(pa: DVec3, pb: DVec3, pc: DVec3, pd: DVec3, pe: DVec3) -> (f64, f64) {
    const EPSILON: f64 = f64::EPSILON * 0.5;
    const ISPERRBOUND_A: f64 = (16.0 + 224.0 * EPSILON) * EPSILON;
    let aex = pa.x - pe.x;
    let bex = pb.x - pe.x;
    let cex = pc.x - pe.x;
    let dex = pd.x - pe.x;
    let aey = pa.y - pe.y;
    let bey = pb.y - pe.y;
    let cey = pc.y - pe.y;
    let dey = pd.y - pe.y;
    let aez = pa.z - pe.z;
    let bez = pb.z - pe.z;
    let cez = pc.z - pe.z;
    let dez = pd.z - pe.z;

    let aexbey = aex * bey;
    let bexaey = bex * aey;
    let ab = aexbey - bexaey;
    let bexcey = bex * cey;
    let cexbey = cex * bey;
    let bc = bexcey - cexbey;
    let cexdey = cex * dey;
    let dexcey = dex * cey;
    let cd = cexdey - dexcey;
    let dexaey = dex * aey;
    let aexdey = aex * dey;
    let da = dexaey - aexdey;
    let aexcey = aex * cey;
    let cexaey = cex * aey;
    let ac = aexcey - cexaey;
    let bexdey = bex * dey;
    let dexbey = dex * bey;
    let bd = bexdey - dexbey;

    let abc = aez * bc - bez * ac + cez * ab;
    let bcd = bez * cd - cez * bd + dez * bc;
    let cda = cez * da + dez * ac + aez * cd;
    let dab = dez * ab + aez * bd + bez * da;

    let alift = aex * aex + aey * aey + aez * aez;
    let blift = bex * bex + bey * bey + bez * bez;
    let clift = cex * cex + cey * cey + cez * cez;
    let dlift = dex * dex + dey * dey + dez * dez;

    let det = (dlift * abc - clift * dab) + (blift * cda - alift * bcd);

    // An upper bound of Shewchuk's permanent that is cheaper to evaluate: every bracket
    // (|x_i y_j| + |x_j y_i|)|z_k| summed three times is <= 6 mx my mz, and every lift <= max
    // lift; 25 instead of 24 absorbs the rounding of this bound itself.
    let mx = fmax(fmax(aex.abs(), bex.abs()), fmax(cex.abs(), dex.abs()));
    let my = fmax(fmax(aey.abs(), bey.abs()), fmax(cey.abs(), dey.abs()));
    let mz = fmax(fmax(aez.abs(), bez.abs()), fmax(cez.abs(), dez.abs()));
    let ml = fmax(fmax(alift, blift), fmax(clift, dlift));
    let permanent = 25.0 * (mx * my) * (mz * ml);
    (det, ISPERRBOUND_A * permanent)
}

/// Exact 2D orientation of `(a.0,a.1), (b.0,b.1), (c.0,c.1)`: positive when counter-clockwise.
#[inline]
fn orient2d(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> f64 {
    robust::orient2d(
        robust::Coord { x: a.0, y: a.1 },
        robust::Coord { x: b.0, y: b.1 },
        robust::Coord { x: c.0, y: c.1 },
    )
}

/// Orientation of three coplanar points inside their common plane: a sign that is coherent for
/// all triples of one plane (CGAL's `coplanar_orientation`). Zero iff the points are collinear.
pub fn coplanar_orientation(a: DVec3, b: DVec3, c: DVec3) -> i32 {
    let o = orient2d((a.x, a.y), (b.x, b.y), (c.x, c.y));
    if o != 0.0 {
        return sign(o);
    }
    let o = orient2d((a.y, a.z), (b.y, b.z), (c.y, c.z));
    if o != 0.0 {
        return sign(o);
    }
    sign(orient2d((a.x, a.z), (b.x, b.z), (c.x, c.z)))
}

/// True when the three points are exactly collinear (or coincide).
pub fn collinear(a: DVec3, b: DVec3, c: DVec3) -> bool {
    orient2d((a.x, a.y), (b.x, b.y), (c.x, c.y)) == 0.0
        && orient2d((a.y, a.z), (b.y, b.z), (c.y, c.z)) == 0.0
        && orient2d((a.x, a.z), (b.x, b.z), (c.x, c.z)) == 0.0
}

#[inline(always)]
fn sign(x: f64) -> i32 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// Perturbed in-sphere test ("is `q` in conflict with the tetrahedron?").
///
/// `p` are the points of a positively oriented tetrahedron with vertex indices `idx`; `q` is the
/// query point with index `qi` (all five indices distinct). Returns `true` when `q` is inside the
/// perturbed circumsphere. Never ambiguous: exactly cospherical inputs are decided by the
/// perturbation ordered by index.
#[inline]
pub fn insphere_sos(p: [DVec3; 4], idx: [u32; 4], q: DVec3, qi: u32) -> bool {
    let s = insphere(p[0], p[1], p[2], p[3], q);
    if s > 0.0 {
        return true;
    }
    if s < 0.0 {
        return false;
    }
    insphere_degenerate(p, idx, q, qi)
}

/// The perturbed decision of a zero in-sphere (or power) test: the cofactors of the lifted
/// column, from the largest index down. They do not involve the lifted coordinates, so the
/// weighted predicates share this branch (see `power`).
#[cold]
#[inline(never)]
pub(crate) fn insphere_degenerate(p: [DVec3; 4], idx: [u32; 4], q: DVec3, qi: u32) -> bool {
    // Positions 0..4 = tet vertices, 4 = query; visit from the largest index down.
    let mut order = [0usize, 1, 2, 3, 4];
    let key = |k: usize| if k == 4 { qi } else { idx[k] };
    order.sort_unstable_by_key(|&k| std::cmp::Reverse(key(k)));
    for &k in &order {
        if k == 4 {
            // Leading coefficient is orient3d(p0..p3) > 0: the query is outside.
            return false;
        }
        let mut r = p;
        r[k] = q;
        let o = orient3d(r[0], r[1], r[2], r[3]);
        if o != 0.0 {
            return o > 0.0;
        }
    }
    false
}

/// Perturbed "strictly inside the circumcircle" test for a query `q` coplanar with the
/// non-degenerate triangle `a, b, c` (indices `idx`, query index `qi`).
///
/// `off` is any point not coplanar with `a, b, c`: the sphere through `a, b, c, off` cuts the plane
/// in the circumcircle of `a, b, c`, which makes the in-circle test an exact in-sphere test.
pub fn coplanar_incircle_sos(p: [DVec3; 3], idx: [u32; 3], q: DVec3, qi: u32, off: DVec3) -> bool {
    let o = orient3d(p[0], p[1], p[2], off);
    let s = if o > 0.0 {
        insphere(p[0], p[1], p[2], off, q)
    } else {
        insphere(p[1], p[0], p[2], off, q)
    };
    if s > 0.0 {
        return true;
    }
    if s < 0.0 {
        return false;
    }
    coplanar_degenerate(p, idx, q, qi)
}

/// The perturbed decision of a zero coplanar in-circle (or power-circle) test: the in-plane
/// cofactors of the lifted column, from the largest index down (weight-independent, shared
/// with `power::coplanar_power_sos`).
#[cold]
#[inline(never)]
pub(crate) fn coplanar_degenerate(p: [DVec3; 3], idx: [u32; 3], q: DVec3, qi: u32) -> bool {
    let local = coplanar_orientation(p[0], p[1], p[2]);
    let mut order = [0usize, 1, 2, 3];
    let key = |k: usize| if k == 3 { qi } else { idx[k] };
    order.sort_unstable_by_key(|&k| std::cmp::Reverse(key(k)));
    for &k in &order {
        if k == 3 {
            return false;
        }
        let mut r = p;
        r[k] = q;
        let o = coplanar_orientation(r[0], r[1], r[2]);
        if o != 0 {
            return o == local;
        }
    }
    false
}

/// Circumcenter of the tetrahedron `a, b, c, d`, computed relative to `a` for accuracy.
///
/// Returns non-finite coordinates for a flat tetrahedron.
pub fn circumcenter(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> DVec3 {
    let u = b - a;
    let v = c - a;
    let w = d - a;
    let vw = v.cross(w);
    let wu = w.cross(u);
    let uv = u.cross(v);
    // The denominator det[u, v, w] = −orient3d(a, b, c, d), taken from the
    // adaptive predicate: for a near-flat tet the plain triple product loses
    // most of its digits, and the center (and so every Voronoi edge through
    // it) moves far off the true one (Shewchuk's tetcircumcenter does the same).
    let det = -orient3d(a, b, c, d);
    let num = u.length_squared() * vw + v.length_squared() * wu + w.length_squared() * uv;
    a + num / (2.0 * det)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    const PERM_EVEN: [[usize; 4]; 12] = [
        [0, 1, 2, 3],
        [0, 2, 3, 1],
        [0, 3, 1, 2],
        [1, 0, 3, 2],
        [1, 2, 0, 3],
        [1, 3, 2, 0],
        [2, 0, 1, 3],
        [2, 1, 3, 0],
        [2, 3, 0, 1],
        [3, 0, 2, 1],
        [3, 1, 0, 2],
        [3, 2, 1, 0],
    ];

    #[test]
    fn orient_convention() {
        let a = DVec3::new(0.0, 0.0, 0.0);
        let b = DVec3::new(1.0, 0.0, 0.0);
        let c = DVec3::new(0.0, 1.0, 0.0);
        // Below the CCW triangle (normal +z) => positive.
        assert!(orient3d(a, b, c, DVec3::new(0.0, 0.0, -1.0)) > 0.0);
        assert!(orient3d(a, b, c, DVec3::new(0.0, 0.0, 1.0)) < 0.0);
        assert_eq!(orient3d(a, b, c, DVec3::new(0.3, 0.3, 0.0)), 0.0);
    }

    #[test]
    fn orient_sign_under_permutation() {
        let p = [
            DVec3::new(0.1, 0.2, 0.3),
            DVec3::new(1.3, 0.1, 0.2),
            DVec3::new(0.2, 1.7, 0.1),
            DVec3::new(0.3, 0.4, -1.1),
        ];
        let s0 = orient3d(p[0], p[1], p[2], p[3]).signum();
        for perm in PERM_EVEN {
            let s = orient3d(p[perm[0]], p[perm[1]], p[perm[2]], p[perm[3]]).signum();
            assert_eq!(s, s0);
            // An odd permutation flips the sign.
            let s = orient3d(p[perm[1]], p[perm[0]], p[perm[2]], p[perm[3]]).signum();
            assert_eq!(s, -s0);
        }
    }

    /// Four corners of the unit cube, positively oriented, with their indices: a tet whose
    /// in-sphere test with the fifth corner (1, 1, 1) is exactly degenerate.
    pub(crate) fn cube_corner_tet() -> ([DVec3; 4], [u32; 4]) {
        let mut p = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
        ];
        let mut idx = [0u32, 1, 2, 3];
        if orient3d(p[0], p[1], p[2], p[3]) < 0.0 {
            p.swap(0, 1);
            idx.swap(0, 1);
        }
        (p, idx)
    }

    #[test]
    fn insphere_sos_is_permutation_invariant() {
        // q is exactly on the circumsphere of the unit-cube corner tet (another cube corner).
        let (p, idx) = cube_corner_tet();
        let q = DVec3::new(1.0, 1.0, 1.0);
        assert_eq!(insphere(p[0], p[1], p[2], p[3], q), 0.0);
        for qi in [4u32, 0, 100] {
            let idx2 = if qi == 0 { idx.map(|i| i + 1) } else { idx };
            let r0 = insphere_sos(p, idx2, q, qi);
            for perm in PERM_EVEN {
                let pp = perm.map(|k| p[k]);
                let ii = perm.map(|k| idx2[k]);
                assert_eq!(insphere_sos(pp, ii, q, qi), r0);
            }
        }
        // The newest point (largest index) is never in conflict when cospherical.
        assert!(!insphere_sos(p, idx, q, 4));
    }

    #[test]
    fn sos_makes_cospherical_sets_consistent() {
        // Five cospherical points: exactly one of the two ways of splitting the 5-point
        // configuration is Delaunay; check that the test with q against tet and the test of
        // each vertex against the "swapped" tets are coherent: if q conflicts with T, then
        // for the tet formed by replacing the largest-index vertex ... (consistency via symmetry):
        let (p, idx) = cube_corner_tet();
        let q = DVec3::new(1.0, 1.0, 1.0);
        let qi = 4;
        let a = insphere_sos(p, idx, q, qi);
        // Swap roles: take vertex k out, put q in, and ask whether p[k] conflicts; the answers for
        // a cospherical 5-set must be "opposite" exactly when the tets are on opposite sides.
        for k in 0..4 {
            let mut r = p;
            let mut ri = idx;
            r[k] = q;
            ri[k] = qi;
            let o = orient3d(r[0], r[1], r[2], r[3]);
            if o == 0.0 {
                continue;
            }
            if o < 0.0 {
                r.swap(0, 1);
                ri.swap(0, 1);
            }
            let b = insphere_sos(r, ri, p[k], idx[k]);
            // Tets sharing the facet opposite k with the two "4th" points on opposite sides
            // (o > 0 means q is on the same side as p[k]... ) -- regular-triangulation duality:
            // the 5 points are in convex position, so for opposite sides (o<0) exactly one
            // of the two tets can be Delaunay: conflicts must agree.
            if o < 0.0 {
                assert_eq!(a, b, "k={k}");
            }
        }
    }

    #[test]
    fn coplanar_incircle() {
        let p = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let off = DVec3::new(0.2, 0.2, 5.0);
        assert!(coplanar_incircle_sos(
            p,
            [0, 1, 2],
            DVec3::new(0.5, 0.5, 0.0) * 0.9,
            3,
            off
        ));
        assert!(!coplanar_incircle_sos(
            p,
            [0, 1, 2],
            DVec3::new(2.0, 2.0, 0.0),
            3,
            off
        ));
        // Cocircular: newest is outside; independent of the side of `off`.
        let q = DVec3::new(1.0, 1.0, 0.0);
        assert!(!coplanar_incircle_sos(p, [0, 1, 2], q, 3, off));
        assert!(!coplanar_incircle_sos(p, [0, 1, 2], q, 3, -off));
        let r1 = coplanar_incircle_sos(p, [1, 2, 3], q, 0, off);
        let r2 = coplanar_incircle_sos([p[1], p[2], p[0]], [2, 3, 1], q, 0, -off);
        assert_eq!(r1, r2);
    }

    #[test]
    fn circumcenter_is_equidistant() {
        let a = DVec3::new(1e6 + 0.1, 1e6 + 0.2, 1e6 + 0.3);
        let b = a + DVec3::new(1.0, 0.1, 0.0);
        let c = a + DVec3::new(0.0, 1.0, 0.2);
        let d = a + DVec3::new(0.1, 0.0, 1.0);
        let o = circumcenter(a, b, c, d);
        let r = (o - a).length();
        for p in [b, c, d] {
            assert!(((o - p).length() - r).abs() < 1e-8 * r);
        }
    }
}
