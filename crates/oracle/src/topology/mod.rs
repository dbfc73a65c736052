//! Topological queries for DelSmSurf2 (Cheng, Dey, Ramos & Ray, *Sampling and meshing a
//! surface with guaranteed topology and geometry*, 2004; the survey's §3.2).
//!
//! DelSmSurf2 checks the topological ball property of the Voronoi diagram of its sample
//! with four kinds of question, all answered here:
//!
//! * **height critical points** — points of Σ where the normal is ±d (SampleTopology's seeds);
//! * **section critical points** — for a convex polygon F in a plane Π and a direction d in
//!   Π, the points of the curves Π ∩ Σ inside F whose tangent is orthogonal to d (VorFacet);
//! * **silhouette points on a polygon** — points of the silhouette
//!   J_d = {x ∈ Σ : n(x)·d = 0} on a convex polygon (SilhouettePlane);
//! * **silhouette critical points** — points of J_d inside a convex cell where the tangent
//!   of J_d is orthogonal to a second direction d' (SilhouetteCritical).
//!
//! The crossings of a line with Σ (VorFacet's second step) are [`Surface::segment_crossings`].
//!
//! Implementations: [`ImplicitSurface`](crate::ImplicitSurface) (Lipschitz-culled
//! subdivision, sign-change bracketing at a stated resolution, then Newton; see
//! [`implicit`]) and [`MeshSurface`](crate::MeshSurface) (the discrete versions on the
//! triangles; see [`mesh`]).
//!
//! [`Surface::segment_crossings`]: crate::Surface::segment_crossings

pub mod implicit;
pub mod mesh;

use glam::DVec3;

use crate::surface::Aabb;

/// A point of the surface with its unit outward normal.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The point (on the surface to the oracle's tolerance).
    pub point: DVec3,
    /// Unit outward normal there.
    pub normal: DVec3,
}

/// A convex polytope `{x : n_i · x ≤ c_i}` with a box around it (a Voronoi cell).
#[derive(Clone, Debug, Default)]
pub struct ConvexCell {
    /// Half-spaces `(n, c)`: the cell is where `n · x ≤ c` for all of them.
    pub planes: Vec<(DVec3, f64)>,
    /// A box containing the cell (queries look only inside it).
    pub bbox: Option<Aabb>,
    /// Typical size of the features the query must resolve inside the cell (for a
    /// Voronoi cell: the distance from its site to its nearest neighbours). Resolutions
    /// are set relative to it; 0 means "use the box".
    pub scale: f64,
}

impl ConvexCell {
    /// Signed violation of the worst half-space at `p` (≤ 0 inside, in units of length
    /// when the normals are unit).
    pub fn violation(&self, p: DVec3) -> f64 {
        self.planes
            .iter()
            .map(|(n, c)| (n.dot(p) - c) / n.length().max(f64::MIN_POSITIVE))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Whether `p` is inside the cell up to `tol`.
    pub fn contains(&self, p: DVec3, tol: f64) -> bool {
        self.violation(p) <= tol && self.bbox.is_none_or(|b| b.expanded(tol).contains(p))
    }
}

/// The queries of a [`TopologyOracle`](crate::TopologyOracle), on a prepared object.
///
/// All results are points of the surface; every method clears `out` first. Polygons are
/// convex and planar, given by their vertices in order (either orientation); directions
/// need not be unit. Each implementation states its resolution: features (closed section
/// curves, silhouette loops) much smaller than it may be missed.
pub trait TopologyQueries: Send + Sync {
    /// Critical points of the height function `x ↦ d · x` on the surface: the points
    /// where the normal is parallel to `d` (maxima, minima and saddles).
    fn height_critical_points(&self, d: DVec3, out: &mut Vec<SurfacePoint>);

    /// Critical points in direction `d` (a direction in the plane of `polygon`) of the
    /// curves (plane ∩ Σ) inside `polygon`: the points where the curve's tangent is
    /// orthogonal to `d`. A tangential contact of the polygon with Σ is reported too
    /// (its normal is then parallel to the plane normal).
    fn section_critical_points(&self, polygon: &[DVec3], d: DVec3, out: &mut Vec<SurfacePoint>);

    /// Points of the silhouette `J_d = {x ∈ Σ : n(x) · d = 0}` on `polygon`
    /// (SilhouettePlane), at least one on every arc of `J_d ∩ polygon` the resolution sees.
    fn silhouette_plane_points(&self, polygon: &[DVec3], d: DVec3, out: &mut Vec<SurfacePoint>);

    /// Critical points in direction `d2` (orthogonal to `d`) of the silhouette curves
    /// `J_d` inside `cell` (SilhouetteCritical): a component of `J_d` lying wholly inside
    /// the cell has at least two.
    fn silhouette_critical_points(
        &self,
        cell: &ConvexCell,
        d: DVec3,
        d2: DVec3,
        out: &mut Vec<SurfacePoint>,
    );
}

/// A planar convex polygon in a 2D frame: `origin + s u + t v`.
#[derive(Clone, Debug)]
pub(crate) struct PolygonFrame {
    pub origin: DVec3,
    pub u: DVec3,
    pub v: DVec3,
    pub normal: DVec3,
    /// Half-planes `a s + b t ≤ c` with unit `(a, b)`.
    pub edges: Vec<[f64; 3]>,
    pub min: [f64; 2],
    pub max: [f64; 2],
}

impl PolygonFrame {
    /// `None` for fewer than three distinct vertices or a degenerate polygon.
    pub fn new(polygon: &[DVec3]) -> Option<PolygonFrame> {
        if polygon.len() < 3 || polygon.iter().any(|p| !p.is_finite()) {
            return None;
        }
        let c = polygon.iter().copied().sum::<DVec3>() / polygon.len() as f64;
        // Newell normal.
        let mut n = DVec3::ZERO;
        for i in 0..polygon.len() {
            let a = polygon[i] - c;
            let b = polygon[(i + 1) % polygon.len()] - c;
            n += a.cross(b);
        }
        let normal = n.try_normalize()?;
        let (u, v) = normal.any_orthonormal_pair();
        let mut verts: Vec<[f64; 2]> = polygon
            .iter()
            .map(|p| {
                let q = *p - c;
                [q.dot(u), q.dot(v)]
            })
            .collect();
        verts.dedup_by(|a, b| (a[0] - b[0]).abs() + (a[1] - b[1]).abs() == 0.0);
        if verts.len() >= 2 && verts[0] == verts[verts.len() - 1] {
            verts.pop();
        }
        if verts.len() < 3 {
            return None;
        }
        let area: f64 = (0..verts.len())
            .map(|i| {
                let a = verts[i];
                let b = verts[(i + 1) % verts.len()];
                a[0] * b[1] - a[1] * b[0]
            })
            .sum();
        if area < 0.0 {
            verts.reverse();
        }
        let mut edges = Vec::with_capacity(verts.len());
        for i in 0..verts.len() {
            let a = verts[i];
            let b = verts[(i + 1) % verts.len()];
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let len = (ex * ex + ey * ey).sqrt();
            if len == 0.0 {
                continue;
            }
            // Outward normal of a CCW edge is (ey, -ex).
            let (na, nb) = (ey / len, -ex / len);
            edges.push([na, nb, na * a[0] + nb * a[1]]);
        }
        let mut min = [f64::INFINITY; 2];
        let mut max = [f64::NEG_INFINITY; 2];
        for p in &verts {
            for k in 0..2 {
                min[k] = min[k].min(p[k]);
                max[k] = max[k].max(p[k]);
            }
        }
        Some(PolygonFrame {
            origin: c,
            u,
            v,
            normal,
            edges,
            min,
            max,
        })
    }

    pub fn to3(&self, s: f64, t: f64) -> DVec3 {
        self.origin + s * self.u + t * self.v
    }

    pub fn to2(&self, p: DVec3) -> [f64; 2] {
        let q = p - self.origin;
        [q.dot(self.u), q.dot(self.v)]
    }

    /// Largest signed distance outside an edge (≤ 0 inside).
    pub fn violation(&self, s: f64, t: f64) -> f64 {
        self.edges
            .iter()
            .map(|e| e[0] * s + e[1] * t - e[2])
            .fold(f64::NEG_INFINITY, f64::max)
    }

    pub fn diameter(&self) -> f64 {
        ((self.max[0] - self.min[0]).powi(2) + (self.max[1] - self.min[1]).powi(2)).sqrt()
    }

    /// The parameter interval of the line `p + λ d` (in the plane) inside the polygon.
    pub fn clip_line(&self, p: [f64; 2], d: [f64; 2]) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for e in &self.edges {
            let num = e[2] - (e[0] * p[0] + e[1] * p[1]);
            let den = e[0] * d[0] + e[1] * d[1];
            if den == 0.0 {
                if num < 0.0 {
                    return None;
                }
                continue;
            }
            let l = num / den;
            if den > 0.0 {
                hi = hi.min(l);
            } else {
                lo = lo.max(l);
            }
        }
        (lo <= hi && lo.is_finite() && hi.is_finite()).then_some((lo, hi))
    }
}

/// The part of the line `p + λ d` inside the convex planar `polygon`, as a segment;
/// `None` when the line misses it (or the polygon is degenerate). `p` and `d` are
/// projected into the polygon's plane first.
pub fn line_in_polygon(polygon: &[DVec3], p: DVec3, d: DVec3) -> Option<(DVec3, DVec3)> {
    let f = PolygonFrame::new(polygon)?;
    let q = f.to2(p);
    let dd = [d.dot(f.u), d.dot(f.v)];
    let (lo, hi) = f.clip_line(q, dd)?;
    Some((
        f.to3(q[0] + lo * dd[0], q[1] + lo * dd[1]),
        f.to3(q[0] + hi * dd[0], q[1] + hi * dd[1]),
    ))
}

/// The unit normal of a planar polygon (Newell's method); `None` when degenerate.
pub fn polygon_normal(polygon: &[DVec3]) -> Option<DVec3> {
    PolygonFrame::new(polygon).map(|f| f.normal)
}

/// Solve the 2×2 system `m x = r`; `None` when singular.
pub(crate) fn solve2(m: [[f64; 2]; 2], r: [f64; 2]) -> Option<[f64; 2]> {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let scale = m.iter().flatten().map(|x| x.abs()).fold(0.0, f64::max);
    // Not `<=`: a NaN determinant or scale is singular too.
    if det.abs().partial_cmp(&(1e-14 * scale * scale)) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    Some([
        (r[0] * m[1][1] - m[0][1] * r[1]) / det,
        (m[0][0] * r[1] - m[1][0] * r[0]) / det,
    ])
}

/// Solve the 3×3 system whose rows are `rows`: `rows[i] · x = r[i]`; `None` when singular.
pub(crate) fn solve3(rows: [DVec3; 3], r: [f64; 3]) -> Option<DVec3> {
    let det = rows[0].dot(rows[1].cross(rows[2]));
    let scale = rows.iter().map(|x| x.length()).fold(0.0, f64::max);
    // Not `<=`: a NaN determinant or scale is singular too.
    if det.abs().partial_cmp(&(1e-14 * scale * scale * scale)) != Some(std::cmp::Ordering::Greater)
    {
        return None;
    }
    // Cramer via the adjugate: x = (r0 (r1×r2) + r1 (r2×r0) + r2 (r0×r1)) / det.
    let x = (r[0] * rows[1].cross(rows[2])
        + r[1] * rows[2].cross(rows[0])
        + r[2] * rows[0].cross(rows[1]))
        / det;
    x.is_finite().then_some(x)
}

/// Append `p` unless a point within `tol` is already in `out`.
pub(crate) fn push_unique(out: &mut Vec<SurfacePoint>, p: SurfacePoint, tol: f64) {
    if out.iter().all(|q| q.point.distance(p.point) > tol) {
        out.push(p);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygon_frame_clips_and_tests_inside() {
        let sq = [
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(0.0, 1.0, 1.0),
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(1.0, 0.0, 1.0),
        ];
        let f = PolygonFrame::new(&sq).unwrap();
        let c = f.to2(DVec3::new(0.5, 0.5, 1.0));
        assert!(f.violation(c[0], c[1]) < -0.49);
        let out = f.to2(DVec3::new(1.5, 0.5, 1.0));
        assert!(f.violation(out[0], out[1]) > 0.49);
        let dx = f.to2(DVec3::new(1.0, 0.0, 1.0));
        let o = f.to2(DVec3::new(0.0, 0.0, 1.0));
        let (lo, hi) = f
            .clip_line(c, [dx[0] - o[0], dx[1] - o[1]])
            .expect("the line crosses the square");
        assert!((hi - lo - 1.0).abs() < 1e-12);
        assert!((f.to3(c[0], c[1]) - DVec3::new(0.5, 0.5, 1.0)).length() < 1e-12);
    }

    #[test]
    fn small_solvers() {
        let x = solve2([[2.0, 1.0], [1.0, 3.0]], [3.0, 5.0]).unwrap();
        assert!((2.0 * x[0] + x[1] - 3.0).abs() < 1e-12 && (x[0] + 3.0 * x[1] - 5.0).abs() < 1e-12);
        let rows = [
            DVec3::new(1.0, 2.0, 0.0),
            DVec3::new(0.0, 1.0, 4.0),
            DVec3::new(5.0, 0.0, 1.0),
        ];
        let y = solve3(rows, [1.0, 2.0, 3.0]).unwrap();
        for (r, b) in rows.iter().zip([1.0, 2.0, 3.0]) {
            assert!((r.dot(y) - b).abs() < 1e-12);
        }
        assert!(solve3([DVec3::X, DVec3::X, DVec3::Y], [0.0; 3]).is_none());
    }
}
