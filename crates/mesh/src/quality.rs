//! [`QualityReport`]: triangle angles and radius–edge ratios of a [`TriMesh`].

use glam::DVec3;

use crate::trimesh::TriMesh;

/// Triangle shape statistics, as returned by [`TriMesh::quality`].
///
/// All values are 0 for a mesh without triangles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QualityReport {
    /// Smallest triangle angle, degrees.
    pub min_angle_deg: f64,
    /// Mean of all triangle angles (always 60 for non-degenerate meshes), degrees.
    pub mean_angle_deg: f64,
    /// Largest triangle angle, degrees.
    pub max_angle_deg: f64,
    /// Largest circumradius / shortest-edge ratio (equilateral: 1/√3; ∞ for degenerate triangles).
    pub max_radius_edge_ratio: f64,
    /// Share of triangles whose smallest angle is below 30 degrees.
    pub share_below_30: f64,
}

impl TriMesh {
    /// Triangle shape statistics (angles and radius–edge ratios).
    /// Triangles with out-of-range indices are ignored.
    pub fn quality(&self) -> QualityReport {
        let n = self.positions.len();
        let mut min_a = f64::INFINITY;
        let mut max_a = 0.0f64;
        let mut sum_a = 0.0;
        let mut count = 0usize;
        let mut below = 0usize;
        let mut max_re = 0.0f64;
        for tri in &self.triangles {
            if tri.iter().any(|&i| i as usize >= n) {
                continue;
            }
            let p = [
                self.positions[tri[0] as usize],
                self.positions[tri[1] as usize],
                self.positions[tri[2] as usize],
            ];
            let angles = triangle_angles(p);
            let tmin = angles.iter().copied().fold(f64::INFINITY, f64::min);
            for a in angles {
                min_a = min_a.min(a);
                max_a = max_a.max(a);
                sum_a += a;
            }
            if tmin < 30.0 {
                below += 1;
            }
            max_re = max_re.max(radius_edge_ratio(p));
            count += 1;
        }
        if count == 0 {
            return QualityReport::default();
        }
        QualityReport {
            min_angle_deg: min_a,
            mean_angle_deg: sum_a / (3 * count) as f64,
            max_angle_deg: max_a,
            max_radius_edge_ratio: max_re,
            share_below_30: below as f64 / count as f64,
        }
    }
}

/// The smallest angle of a triangle, degrees (the same formula as [`TriMesh::quality`]).
pub fn min_angle_deg(p: [DVec3; 3]) -> f64 {
    triangle_angles(p).into_iter().fold(f64::INFINITY, f64::min)
}

/// The three angles of a triangle, degrees (robust `atan2` form; 0/0/180-ish for degenerate ones).
fn triangle_angles(p: [DVec3; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for k in 0..3 {
        let e1 = p[(k + 1) % 3] - p[k];
        let e2 = p[(k + 2) % 3] - p[k];
        out[k] = e1.cross(e2).length().atan2(e1.dot(e2)).to_degrees();
    }
    out
}

/// Circumradius / shortest edge; ∞ for degenerate triangles.
fn radius_edge_ratio(p: [DVec3; 3]) -> f64 {
    let a = (p[1] - p[2]).length();
    let b = (p[2] - p[0]).length();
    let c = (p[0] - p[1]).length();
    let twice_area = (p[1] - p[0]).cross(p[2] - p[0]).length();
    let shortest = a.min(b).min(c);
    if twice_area == 0.0 || shortest == 0.0 {
        return f64::INFINITY;
    }
    // R = abc / (4 area) = abc / (2 * twice_area).
    (a * b * c / (2.0 * twice_area)) / shortest
}
