//! Small triangle formulas shared by the criteria and the reports.

use glam::DVec3;

/// Circumcenter of triangle `abc` (in its plane), computed relative to `a`.
pub(crate) fn triangle_circumcenter(a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let ab = b - a;
    let ac = c - a;
    let n = ab.cross(ac);
    let denom = 2.0 * n.length_squared();
    if denom == 0.0 {
        return (a + b + c) / 3.0;
    }
    a + (ab.length_squared() * ac.cross(n) + ac.length_squared() * n.cross(ab)) / denom
}

/// Circumradius over shortest edge; `1/√3` for an equilateral triangle,
/// infinite for a degenerate one.
pub(crate) fn radius_edge_ratio(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let l2 = [
        (b - a).length_squared(),
        (c - b).length_squared(),
        (a - c).length_squared(),
    ];
    let twice_area = (b - a).cross(c - a).length();
    if twice_area == 0.0 {
        return f64::INFINITY;
    }
    // R = abc / (4 area)
    let r = (l2[0] * l2[1] * l2[2]).sqrt() / (2.0 * twice_area);
    r / l2.iter().cloned().fold(f64::INFINITY, f64::min).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circumcenter_is_equidistant() {
        let (a, b, c) = (
            DVec3::new(0.3, 0.1, 2.0),
            DVec3::new(1.7, -0.4, 2.2),
            DVec3::new(0.9, 1.3, 1.5),
        );
        let o = triangle_circumcenter(a, b, c);
        let (ra, rb, rc) = ((o - a).length(), (o - b).length(), (o - c).length());
        assert!((ra - rb).abs() < 1e-12 && (ra - rc).abs() < 1e-12);
        assert!((o - a).dot((b - a).cross(c - a)).abs() < 1e-12);
    }

    #[test]
    fn equilateral_ratio() {
        let s3 = 3f64.sqrt();
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::new(0.5, s3 / 2.0, 0.0));
        assert!((radius_edge_ratio(a, b, c) - 1.0 / s3).abs() < 1e-12);
    }
}
