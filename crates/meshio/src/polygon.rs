//! Triangulating the polygons of mesh files (OBJ, OFF and PLY faces with more
//! than three corners), convex or not.
//!
//! A fan from the first corner is right only for convex polygons: for an L-shaped
//! hexagon or a star it puts triangles outside the polygon and overlaps others.
//! Ear clipping in the polygon's own plane is right for every simple polygon, and
//! for a convex one it gives exactly the fan (the first ear tried is always
//! `(0, 1, 2)`, then `(0, 2, 3)`, …), so triangle and convex-quad files read as
//! they always have.

use glam::{DVec2, DVec3};

/// Polygons with more corners than this are fanned instead of ear-clipped.
const MAX_EAR_CLIPPED: usize = 1024;

/// Appends the triangles of the polygon `corners` (indices into `positions`, in
/// the file's order, which fixes the orientation) to `out`.
///
/// Simple polygons (convex or not) are ear-clipped in the plane of their Newell
/// normal. A polygon with no area, or one that crosses itself so that no ear is
/// left, has the rest of its corners fanned: its surface is undefined anyway and
/// the fan keeps every edge of the file. So has a polygon of more than
/// `MAX_EAR_CLIPPED` corners, which would take quadratic time or worse.
pub(crate) fn triangulate(positions: &[DVec3], corners: &[u32], out: &mut Vec<[u32; 3]>) {
    match corners.len() {
        0..=2 => return,
        3 => {
            out.push([corners[0], corners[1], corners[2]]);
            return;
        }
        _ => {}
    }
    if corners.len() > MAX_EAR_CLIPPED {
        // Ear clipping is quadratic (cubic at worst) in the corners; a polygon this large (a
        // slicer's contour) is fanned so that reading stays fast.
        fan(corners, out);
        return;
    }
    let pts: Vec<DVec3> = corners.iter().map(|&i| positions[i as usize]).collect();
    let Some(flat) = project(&pts) else {
        fan(corners, out);
        return;
    };
    // `left` holds positions in `corners` of the corners still to clip.
    let mut left: Vec<usize> = (0..corners.len()).collect();
    while left.len() > 3 {
        let m = left.len();
        // Try corner 1 first, then onwards: convex polygons become the fan from 0.
        let ear = (1..=m).map(|k| k % m).find(|&k| {
            let (a, b, c) = (left[(k + m - 1) % m], left[k], left[(k + 1) % m]);
            is_ear(&flat, &left, a, b, c)
        });
        let Some(k) = ear else {
            let rest: Vec<u32> = left.iter().map(|&i| corners[i]).collect();
            fan(&rest, out);
            return;
        };
        let (a, b, c) = (left[(k + m - 1) % m], left[k], left[(k + 1) % m]);
        out.push([corners[a], corners[b], corners[c]]);
        left.remove(k);
    }
    out.push([corners[left[0]], corners[left[1]], corners[left[2]]]);
}

fn fan(corners: &[u32], out: &mut Vec<[u32; 3]>) {
    for k in 1..corners.len() - 1 {
        out.push([corners[0], corners[k], corners[k + 1]]);
    }
}

/// The corners in 2D, counter-clockwise: dropped along the dominant axis of the
/// Newell normal. `None` when the polygon has no area.
fn project(pts: &[DVec3]) -> Option<Vec<DVec2>> {
    let mut n = DVec3::ZERO;
    for (k, p) in pts.iter().enumerate() {
        let q = pts[(k + 1) % pts.len()];
        n += p.cross(q);
    }
    let a = n.abs();
    // Zero area, or a NaN coordinate: no plane to project onto.
    if a.is_nan() || a.max_element() <= 0.0 {
        return None;
    }
    // Keep the two other axes, in the order that makes the polygon counter-clockwise.
    let (u, v, s) = if a.z >= a.x && a.z >= a.y {
        (0, 1, n.z)
    } else if a.x >= a.y {
        (1, 2, n.x)
    } else {
        (2, 0, n.y)
    };
    let flip = if s < 0.0 { -1.0 } else { 1.0 };
    Some(pts.iter().map(|p| DVec2::new(p[u], flip * p[v])).collect())
}

fn cross(o: DVec2, a: DVec2, b: DVec2) -> f64 {
    (a - o).perp_dot(b - o)
}

/// Whether `(a, b, c)` (positions in the corner list) is an ear: convex at `b`
/// and no other remaining corner inside or on it.
fn is_ear(flat: &[DVec2], left: &[usize], a: usize, b: usize, c: usize) -> bool {
    let (pa, pb, pc) = (flat[a], flat[b], flat[c]);
    if cross(pa, pb, pc) <= 0.0 {
        return false;
    }
    left.iter().all(|&i| {
        if i == a || i == b || i == c {
            return true;
        }
        let p = flat[i];
        // A repeated corner position (a pinched polygon) does not block the ear.
        if p == pa || p == pb || p == pc {
            return true;
        }
        !(cross(pa, pb, p) >= 0.0 && cross(pb, pc, p) >= 0.0 && cross(pc, pa, p) >= 0.0)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(positions: &[DVec3], tris: &[[u32; 3]]) -> DVec3 {
        tris.iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| positions[i as usize]);
                0.5 * (b - a).cross(c - a)
            })
            .sum()
    }

    #[test]
    fn convex_polygons_give_the_fan() {
        let p: Vec<DVec3> = (0..6)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / 6.0;
                DVec3::new(t.cos(), t.sin(), 0.3)
            })
            .collect();
        let mut out = Vec::new();
        triangulate(&p, &[0, 1, 2, 3, 4, 5], &mut out);
        assert_eq!(out, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]]);
    }

    #[test]
    fn non_convex_polygon_stays_inside_and_keeps_its_area() {
        // An L-shaped hexagon in the plane x = 2, counter-clockwise in (y, z), so
        // its normal is +x.
        let l = [
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ];
        let p: Vec<DVec3> = l.iter().map(|&(y, z)| DVec3::new(2.0, y, z)).collect();
        let mut out = Vec::new();
        // Start at corner (2, 1), whose fan would put (2,1)-(1,1)-(1,2) outside.
        let corners = [2, 3, 4, 5, 0, 1];
        let mut wrong = Vec::new();
        fan(&corners, &mut wrong);
        assert!(wrong.iter().any(|t| {
            let [a, b, c] = t.map(|i| p[i as usize]);
            (b - a).cross(c - a).x < 0.0
        }));
        triangulate(&p, &corners, &mut out);
        assert_eq!(out.len(), 4);
        let n = area(&p, &out);
        assert!((n.x - 3.0).abs() < 1e-12 && n.y == 0.0 && n.z == 0.0, "{n}");
        // Every triangle keeps the polygon's orientation (no flipped piece).
        for t in &out {
            let [a, b, c] = t.map(|i| p[i as usize]);
            assert!((b - a).cross(c - a).x > 0.0, "flipped {t:?}");
        }
    }

    #[test]
    fn star_octagon_is_ear_clipped() {
        let p: Vec<DVec3> = (0..8)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / 8.0;
                let r = if k % 2 == 0 { 1.0 } else { 0.4 };
                DVec3::new(r * t.cos(), r * t.sin(), 0.0)
            })
            .collect();
        let corners: Vec<u32> = (0..8).collect();
        let mut out = Vec::new();
        triangulate(&p, &corners, &mut out);
        assert_eq!(out.len(), 6);
        let expect = 8.0 * 0.5 * 1.0 * 0.4 * (std::f64::consts::TAU / 8.0).sin();
        let n = area(&p, &out);
        assert!((n.z - expect).abs() < 1e-12, "{n} vs {expect}");
        for t in &out {
            let [a, b, c] = t.map(|i| p[i as usize]);
            assert!((b - a).cross(c - a).z > 0.0, "flipped {t:?}");
        }
    }

    #[test]
    fn degenerate_polygon_is_fanned() {
        let p = vec![DVec3::ZERO, DVec3::X, 2.0 * DVec3::X, 3.0 * DVec3::X];
        let mut out = Vec::new();
        triangulate(&p, &[0, 1, 2, 3], &mut out);
        assert_eq!(out, vec![[0, 1, 2], [0, 2, 3]]);
    }
}
