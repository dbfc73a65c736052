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

/// The features of `src` in the box [-b, b]³ at `angle`.
fn features_in(src: &str, b: f64, angle: f64) -> Features {
    let bbox = Aabb {
        min: DVec3::splat(-b),
        max: DVec3::splat(b),
    };
    Expr::parse(src).unwrap().features(&bbox, angle)
}

/// Asserts that `f` is exactly the corners `expected` (each within 1e-6), without curves.
fn only_corners_at(f: &Features, expected: &[DVec3], what: &str) {
    assert!(f.curves.is_empty(), "{what}: {} curves", f.curves.len());
    assert_eq!(f.corners.len(), expected.len(), "{what}: {:?}", f.corners);
    for e in expected {
        let d = f
            .corners
            .iter()
            .map(|c| c.distance(*e))
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-6, "{what}: no corner at {e} ({d}): {:?}", f.corners);
    }
}

#[test]
fn cone_points_that_no_kink_makes_are_corners() {
    let tips = [DVec3::new(0.0, 0.0, 1.0), DVec3::new(0.0, 0.0, -1.0)];
    // A lemon with two tips of half-angle 26.6° (r = (1 - z²) / 4): no kink at all.
    let f = features_in("4 * sqrt(x^2 + y^2) + z^2 - 1", 1.3, 60.0);
    only_corners_at(&f, &tips, "lemon");
    // The same tips from a hypot, off the grid's nodes (the box is not symmetric).
    let bbox = Aabb {
        min: DVec3::new(-0.37, -0.41, -1.23),
        max: DVec3::new(0.43, 0.39, 1.31),
    };
    let f = Expr::parse("4 * hypot(x, y) + z^2 - 1")
        .unwrap()
        .features(&bbox, 60.0);
    only_corners_at(&f, &tips, "lemon by hypot");
    // A spindle of two cones capped by planes that touch them only at their tips: the max
    // switches exactly at each tip, and its crease at z = 0 is 33°, no feature.
    let f = features_in(
        "max(sqrt(x^2+y^2) - 0.3*(1 - abs(z)), abs(z) - 1)",
        1.2,
        60.0,
    );
    only_corners_at(&f, &tips, "spindle");
    // A cone on a disc: the rim is a crease, the apex a corner of no curve.
    let f = features_in("max(sqrt(x^2 + y^2) - 0.5*(1 - z), -z)", 1.2, 60.0);
    assert_eq!(f.curves.len(), 1, "{:?}", f.corners);
    assert!(
        f.corners.iter().any(|c| c.distance(tips[0]) < 1e-6),
        "{:?}",
        f.corners
    );
    assert_eq!(f.corners.len(), 1, "{:?}", f.corners);
    // A needle of half-angle 5° and a cone of 30° whose axis is (1, 1, 1) and whose apex is
    // off every grid plane.
    let f = features_in("max(sqrt(x^2 + y^2) - 0.0875*(1 - z), -z)", 1.2, 60.0);
    assert!(
        f.corners.iter().any(|c| c.distance(tips[0]) < 1e-6),
        "{:?}",
        f.corners
    );
    let apex = DVec3::new(0.3137, 0.2718, 0.2915);
    let oblique = format!(
        "max(sqrt((x-{a})^2 + (y-{b})^2 + (z-{c})^2 - ((x-{a}) + (y-{b}) + (z-{c}))^2/3) \
         + 0.57735*((x-{a}) + (y-{b}) + (z-{c}))/sqrt(3), -(x + y + z)/sqrt(3) - 0.6)",
        a = apex.x,
        b = apex.y,
        c = apex.z
    );
    let f = features_in(&oblique, 1.3, 60.0);
    assert_eq!(f.curves.len(), 1, "{:?}", f.corners);
    assert!(
        f.corners.iter().any(|c| c.distance(apex) < 1e-6),
        "{:?}",
        f.corners
    );
}

#[test]
fn a_cone_point_must_be_sharper_than_the_feature_angle() {
    // Tips of half-angle 63.4° (r = 2 (1/4 - z²)): normals 53° apart around them.
    let flat = "0.5 * sqrt(x^2 + y^2) + z^2 - 0.25";
    only_corners_at(&features_in(flat, 0.7, 60.0), &[], "60°");
    let tips = [DVec3::new(0.0, 0.0, 0.5), DVec3::new(0.0, 0.0, -0.5)];
    only_corners_at(&features_in(flat, 0.7, 45.0), &tips, "45°");
}

#[test]
fn smooth_surfaces_have_no_cone_points() {
    for (src, b) in [
        // sqrt at zero on a smooth surface: the poles of a sphere written with a root.
        ("sqrt(x^2 + y^2)^2 + z^2 - 0.5", 1.0),
        ("sqrt(x^2 + y^2 + z^2) - 1", 1.3),
        ("sqrt((sqrt(x^2 + y^2) - 0.7)^2 + z^2) - 0.25", 1.1),
        // Bumps 20 times smaller than the sphere, a few seed cells wide.
        (
            "sqrt(x^2+y^2+z^2) - 1 - 0.02*sin(40*x)*sin(40*y)*sin(40*z)",
            1.2,
        ),
        // A sphere NaN beyond r = 1.2.
        ("sqrt(1.44 - x^2 - y^2 - z^2)*0 + x^2 + y^2 + z^2 - 1", 1.5),
    ] {
        only_corners_at(&features_in(src, b, 60.0), &[], src);
    }
}

#[test]
fn a_crease_that_no_kink_makes_is_no_cone_point() {
    // sqrt(x^2) = |x|: a crease circle at x = 0 that the search follows cell by cell until
    // it gives up; no point of it is a corner.
    only_corners_at(
        &features_in("sqrt(x^2) + y^2 + z^2 - 0.5", 1.0, 60.0),
        &[],
        "|x|",
    );
}

#[test]
fn singular_functions_are_known() {
    for (src, singular) in [
        ("x^2 + y^2 - 1", false),
        (
            "max(abs(x), abs(y), abs(z)) - 1 + sin(x) * exp(y) / 2",
            false,
        ),
        ("sqrt(x^2 + y^2) - 1", true),
        ("x^0.5 - y", true),
        ("x^-2 - y", true),
        ("1 / x - y", true),
        ("hypot(x, y) - 1", true),
        ("floor(x) - y", true),
        ("x - sqrt(2)", false),
    ] {
        assert_eq!(
            Expr::parse(src).unwrap().has_singular_functions(),
            singular,
            "{src}"
        );
    }
}

#[test]
fn two_cones_meeting_at_their_tips_are_no_cone_point() {
    // The surface is two sheets at the origin: no manifold follows it there, and a corner
    // would pin both cones to one vertex. Their rims at z = ±1 are creases.
    let f = features_in("max(sqrt(x^2 + y^2) - abs(z), abs(z) - 1)", 1.2, 60.0);
    assert_eq!(f.curves.len(), 2, "{:?}", f.corners);
    assert!(f.corners.is_empty(), "{:?}", f.corners);
    // Two spheres touching at a point, likewise.
    let f = features_in(
        "min(sqrt((x-0.5)^2 + y^2 + z^2), sqrt((x+0.5)^2 + y^2 + z^2)) - 0.5",
        1.2,
        60.0,
    );
    assert!(f.corners.is_empty(), "{:?}", f.corners);
}
