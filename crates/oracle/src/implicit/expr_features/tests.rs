use glam::DVec3;
use mesh::Features;

use crate::implicit::expr::Expr;
use crate::surface::Aabb;

fn features(src: &str, angle: f64) -> Features {
    let bbox = Aabb {
        min: DVec3::splat(-1.0),
        max: DVec3::splat(1.0),
    };
    Expr::parse(src).unwrap().features(&bbox, angle)
}

fn points(f: &Features) -> impl Iterator<Item = DVec3> + '_ {
    f.curves.iter().flat_map(|c| c.points.iter().copied())
}

/// Every open curve ends at corners, bitwise.
fn ends_are_corners(f: &Features) {
    for c in f.curves.iter().filter(|c| !c.closed) {
        for end in [c.points[0], *c.points.last().unwrap()] {
            assert!(f.corners.contains(&end), "{end} is no corner");
        }
    }
}

#[test]
fn a_cube_written_with_max_and_abs_has_its_12_edges_and_8_corners() {
    let f = features("max(abs(x), abs(y), abs(z)) - 0.5", 60.0);
    assert_eq!((f.curves.len(), f.corners.len()), (12, 8));
    ends_are_corners(&f);
    for p in points(&f) {
        let on_faces = p
            .abs()
            .to_array()
            .iter()
            .filter(|v| (**v - 0.5).abs() < 1e-9)
            .count();
        assert!(on_faces >= 2, "{p} is not on a cube edge");
    }
    for c in &f.corners {
        assert!(
            (c.abs() - DVec3::splat(0.5)).abs().max_element() < 1e-9,
            "{c}"
        );
    }
}

#[test]
fn an_octahedron_from_a_sum_of_abs_has_12_edges_meeting_4_at_each_of_6_corners() {
    let f = features("abs(x) + abs(y) + abs(z) - 0.6", 60.0);
    assert_eq!((f.curves.len(), f.corners.len()), (12, 6));
    ends_are_corners(&f);
    for p in points(&f) {
        let zeros = p.to_array().iter().filter(|v| v.abs() < 1e-9).count();
        assert!(
            zeros >= 1 && (p.abs().element_sum() - 0.6).abs() < 1e-9,
            "{p}"
        );
    }
}

#[test]
fn a_cylinder_has_its_two_rims_as_closed_curves() {
    let f = features("max(sqrt(x^2 + y^2) - 0.5, abs(z) - 0.5)", 60.0);
    assert_eq!(f.curves.len(), 2);
    assert!(f.corners.is_empty() && f.curves.iter().all(|c| c.closed));
    for p in points(&f) {
        assert!((p.truncate().length() - 0.5).abs() < 1e-9 && (p.z.abs() - 0.5).abs() < 1e-9);
    }
}

#[test]
fn a_crease_is_kept_only_above_the_feature_angle() {
    // A sphere capped at z = 0.95: the cap meets it at acos(0.95) = 18.2°.
    let cap = "max(x^2 + y^2 + z^2 - 1, z - 0.95)";
    assert!(features(cap, 60.0).is_empty());
    let f = features(cap, 10.0);
    assert_eq!(f.curves.len(), 1);
    let r = (1.0f64 - 0.95 * 0.95).sqrt();
    for p in points(&f) {
        assert!((p.truncate().length() - r).abs() < 1e-9 && (p.z - 0.95).abs() < 1e-9);
    }
    // Smooth expressions and a kink the surface does not feel (|x|³ is C²).
    assert!(features("x^2 + y^2 + z^2 - 0.8", 10.0).is_empty());
    assert!(features("abs(x)^3 + y^2 + z^2 - 0.5", 10.0).is_empty());
}

#[test]
fn a_cavity_makes_a_concave_crease_and_a_seam_between_coplanar_boxes_none() {
    let f = features(
        "max(x^2 + y^2 + z^2 - 0.49, 0.16 - (x^2 + y^2 + (z - 0.5)^2))",
        60.0,
    );
    assert_eq!(f.curves.len(), 1);
    assert!(f.curves[0].closed);
    // Two boxes side by side make one 1 × 0.5 × 0.5 box: its edges only, none across the
    // faces where the boxes touch (x = 0).
    let f = features(
        "min(max(abs(x + 0.25), abs(y), abs(z)) - 0.25, max(abs(x - 0.25), abs(y), abs(z)) - 0.25)",
        60.0,
    );
    ends_are_corners(&f);
    assert!(!f.curves.is_empty());
    let length: f64 = f
        .curves
        .iter()
        .map(|c| {
            c.points
                .windows(2)
                .map(|w| w[0].distance(w[1]))
                .sum::<f64>()
        })
        .sum();
    assert!(
        (length - (4.0 * 1.0 + 8.0 * 0.5)).abs() < 1e-6,
        "length {length}"
    );
    for p in points(&f) {
        let q = p.abs();
        let on = [(q.x - 0.5).abs(), (q.y - 0.25).abs(), (q.z - 0.25).abs()]
            .iter()
            .filter(|d| **d < 1e-9)
            .count();
        assert!(on >= 2, "{p} is not on an edge of the box");
    }
}

#[test]
fn a_cylinder_stacked_on_another_keeps_the_concave_rim_where_they_meet() {
    // The small cylinder's bottom face lies on the big one's top face: the expression is zero
    // on the shared disk too (inside on both sides), and its rim, where the small cylinder's
    // side meets the big one's top, was taken for a seam of coplanar pieces and dropped.
    let f = features(
        "min(max(sqrt(x^2 + y^2) - 0.8, abs(z + 0.5) - 0.3), \
         max(sqrt(x^2 + y^2) - 0.4, abs(z - 0.1) - 0.3))",
        60.0,
    );
    assert_eq!((f.curves.len(), f.corners.len()), (4, 0), "{f:?}");
    let mut circles: Vec<(f64, f64)> = f
        .curves
        .iter()
        .map(|c| {
            assert!(c.closed);
            let p = c.points[0];
            (
                ((p.x * p.x + p.y * p.y).sqrt() * 1e6).round() / 1e6,
                (p.z * 1e6).round() / 1e6,
            )
        })
        .collect();
    circles.sort_by(|a, b| a.partial_cmp(b).unwrap());
    // Big bottom and top rims, the concave rim at the big top, the small top rim.
    assert_eq!(circles, [(0.4, -0.2), (0.4, 0.4), (0.8, -0.8), (0.8, -0.2)]);
}
