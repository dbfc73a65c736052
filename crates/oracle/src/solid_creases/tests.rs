//! Crease features of overlapping boxes: the union's creases are the outer box edges and
//! the curves where the boxes' faces cross, nothing inside.

use glam::DVec3;
use mesh::TriMesh;

use super::*;
use crate::surface::Surface;
use crate::winding::WindingParams;

/// Two meshes as one soup.
fn concat(a: TriMesh, b: TriMesh) -> TriMesh {
    let n = a.positions.len() as u32;
    let mut positions = a.positions;
    positions.extend(b.positions);
    let mut triangles = a.triangles;
    triangles.extend(b.triangles.iter().map(|t| t.map(|v| v + n)));
    TriMesh::new(positions, triangles)
}

fn on_box_surface(p: DVec3, lo: DVec3, hi: DVec3, tol: f64) -> bool {
    let inside = (p - lo).min_element() >= -tol && (hi - p).min_element() >= -tol;
    let on_face = (p - lo).abs().min_element() <= tol || (hi - p).abs().min_element() <= tol;
    inside && on_face
}

fn inside_box(p: DVec3, lo: DVec3, hi: DVec3, tol: f64) -> bool {
    (p - lo).min_element() > tol && (hi - p).min_element() > tol
}

/// Every point of every curve, and the midpoints of its segments.
fn curve_points(f: &Features) -> Vec<DVec3> {
    let mut out = Vec::new();
    for c in &f.curves {
        out.extend(&c.points);
        out.extend(c.points.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    }
    out
}

#[test]
fn overlapping_cubes_have_outer_edges_and_crossing_curves_as_creases() {
    let (lo1, hi1) = (DVec3::ZERO, DVec3::ONE);
    // Offset on all three axes, so the boxes' faces cross in general position.
    let (lo2, hi2) = (DVec3::new(0.5, 0.3, 0.4), DVec3::new(1.5, 1.3, 1.4));
    let soup = concat(TriMesh::cuboid(lo1, hi1), TriMesh::cuboid(lo2, hi2));
    let solid = WindingSolid::new(soup, WindingParams::default()).unwrap();
    let (features, report) = crease_features(&solid, &CreaseOptions::default());
    assert!(report.pairs_complete);
    assert_eq!(report.contact_pieces, 0, "{report:?}");
    assert!(
        report.crossing_pieces > 0 && report.edge_pieces > 0,
        "{report:?}"
    );
    let tol = 1e-9;
    for p in curve_points(&features) {
        // On the union's boundary: on one box's surface, not strictly inside the other.
        let on1 = on_box_surface(p, lo1, hi1, tol);
        let on2 = on_box_surface(p, lo2, hi2, tol);
        assert!(on1 || on2, "{p} is on neither box");
        assert!(
            !inside_box(p, lo1, hi1, tol) && !inside_box(p, lo2, hi2, tol),
            "{p} is inside a box: an inner edge became a feature"
        );
    }
    // The crossing curve: points on both surfaces. The union of two such boxes has one
    // closed crossing loop, made of 6 segments in general position, plus the outer edges.
    let crossing: Vec<DVec3> = curve_points(&features)
        .into_iter()
        .filter(|&p| on_box_surface(p, lo1, hi1, tol) && on_box_surface(p, lo2, hi2, tol))
        .collect();
    assert!(!crossing.is_empty());
    // Total length: 12 unit edges per cube minus the parts inside the other box, plus the
    // crossing loop. Each cube has 3 edges that enter the other box: (0.5, 0.7, 0.6) of
    // them inside for cube 1's far corner edges, likewise for cube 2's near corner.
    let total: f64 = features.curves.iter().map(|c| c.length()).sum();
    let inside_parts = 2.0 * (0.5 + 0.7 + 0.6);
    let loop_len = 2.0 * (0.5 + 0.7 + 0.6);
    let expected = 24.0 - inside_parts + loop_len;
    assert!(
        (total - expected).abs() < 1e-9,
        "total {total}, expected {expected}"
    );
    // Corners: the 7 outer corners of each cube plus the 6 points where a cube's edge
    // enters the other box (where three curves meet).
    assert_eq!(features.corners.len(), 7 + 7 + 6, "{:?}", features.corners);
    // Placement's invariant: every open curve ends at corners, bitwise.
    for c in features.curves.iter().filter(|c| !c.closed) {
        assert!(features.corners.contains(&c.points[0]));
        assert!(features.corners.contains(c.points.last().unwrap()));
    }
}

#[test]
fn a_nested_cube_has_features_only_if_it_bounds_the_solid() {
    let (lo, hi) = (DVec3::splat(0.25), DVec3::splat(0.75));
    let outer = TriMesh::cuboid(DVec3::ZERO, DVec3::ONE);
    let inner = TriMesh::cuboid(lo, hi);
    let solid = WindingSolid::new(concat(outer, inner), WindingParams::default()).unwrap();
    let (features, report) = crease_features(&solid, &CreaseOptions::default());
    assert_eq!(report.crossing_pairs, 0);
    // The mesh surface orients the nested shell as a cavity or as a second layer of
    // material; only a cavity's edges are on the boundary.
    let cavity = !solid.is_inside(DVec3::splat(0.5));
    let shells = if cavity { 2 } else { 1 };
    assert_eq!(features.curves.len(), 12 * shells);
    assert_eq!(features.corners.len(), 8 * shells);
    assert!(curve_points(&features).iter().all(|&p| {
        on_box_surface(p, DVec3::ZERO, DVec3::ONE, 1e-12)
            || (cavity && on_box_surface(p, lo, hi, 1e-12))
    }));
}

#[test]
fn boxes_touching_along_an_edge_are_a_contact() {
    // Two boxes sharing only the edge x = 1, y = 1 (diagonal neighbours).
    let a = TriMesh::cuboid(DVec3::ZERO, DVec3::ONE);
    let b = TriMesh::cuboid(DVec3::new(1.0, 1.0, 0.0), DVec3::new(2.0, 2.0, 1.0));
    let solid = WindingSolid::new(concat(a, b), WindingParams::default()).unwrap();
    let (_, report) = crease_features(&solid, &CreaseOptions::default());
    assert!(report.contact_pieces > 0, "{report:?}");
}

#[test]
fn boxes_sharing_half_an_edge_are_a_contact_along_that_half() {
    // The edges x = y = 1 of the two boxes overlap for z in [½, 1] only, and neither
    // midpoint is inside the overlap's interior away from the other's end.
    let a = TriMesh::cuboid(DVec3::ZERO, DVec3::ONE);
    let b = TriMesh::cuboid(DVec3::new(1.0, 1.0, 0.5), DVec3::new(2.0, 2.0, 1.5));
    let solid = WindingSolid::new(concat(a, b), WindingParams::default()).unwrap();
    let (features, report) = crease_features(&solid, &CreaseOptions::default());
    assert_eq!(report.contact_pieces, 1, "{report:?}");
    let [p, q] = report.contacts[0];
    let (lo, hi) = if p.z < q.z { (p, q) } else { (q, p) };
    assert_eq!(lo, DVec3::new(1.0, 1.0, 0.5));
    assert_eq!(hi, DVec3::new(1.0, 1.0, 1.0));
    // The rest of both edges are creases of the union; the contact is not protected.
    let on_contact = curve_points(&features)
        .into_iter()
        .filter(|p| p.x == 1.0 && p.y == 1.0 && p.z > 0.5 && p.z < 1.0)
        .count();
    assert_eq!(on_contact, 0, "{features:?}");
}

#[test]
fn an_open_box_has_its_rim_as_a_crease_where_the_film_leaves_it() {
    // The unit cube without its top (z = 1) face: the solid's boundary spans the opening
    // with the film w = 1/2, which leaves the rim at about a right angle.
    let cube = TriMesh::cuboid(DVec3::ZERO, DVec3::ONE);
    let top: Vec<[u32; 3]> = cube
        .triangles
        .iter()
        .copied()
        .filter(|t| !t.iter().all(|&v| cube.positions[v as usize].z == 1.0))
        .collect();
    assert_eq!(top.len(), 10);
    let solid =
        WindingSolid::new(TriMesh::new(cube.positions, top), WindingParams::default()).unwrap();
    assert!(solid.is_open());
    let (features, report) = crease_features(&solid, &CreaseOptions::default());
    assert_eq!(report.contact_pieces, 0, "{report:?}");
    assert_eq!(features.corners.len(), 8, "{features:?}");
    assert_eq!(features.curves.len(), 12);
    let rim = features
        .curves
        .iter()
        .filter(|c| c.points.iter().all(|p| p.z == 1.0))
        .count();
    assert_eq!(rim, 4);
    // Above 90° (the box's edges, and about the film's angle at the rim) nothing is a crease.
    let blunt = crease_features(
        &solid,
        &CreaseOptions {
            angle_deg: 120.0,
            ..Default::default()
        },
    );
    assert!(blunt.0.is_empty(), "{:?}", blunt.0);
}

/// The unit cube without its top face, closed by a lid in two halves: `x < ½` at z = 1,
/// `x > ½` at z = 1 + `step`, none of the lid's vertices shared with the walls or each other
/// (a CAD export whose patches do not quite meet).
fn box_with_a_stepped_lid(step: f64) -> TriMesh {
    let cube = TriMesh::cuboid(DVec3::ZERO, DVec3::ONE);
    let walls: Vec<[u32; 3]> = cube
        .triangles
        .iter()
        .copied()
        .filter(|t| !t.iter().all(|&v| cube.positions[v as usize].z == 1.0))
        .collect();
    let mut m = TriMesh::new(cube.positions, walls);
    for (x0, x1, z) in [(0.0, 0.5, 1.0), (0.5, 1.0, 1.0 + step)] {
        let n = m.positions.len() as u32;
        m.positions.extend([
            DVec3::new(x0, 0.0, z),
            DVec3::new(x1, 0.0, z),
            DVec3::new(x1, 1.0, z),
            DVec3::new(x0, 1.0, z),
        ]);
        m.triangles.extend([[n, n + 1, n + 2], [n, n + 2, n + 3]]);
    }
    m
}

#[test]
fn a_step_across_a_crack_is_no_crease_seen_from_the_film_scale() {
    let step = 0.005;
    let solid = WindingSolid::new(box_with_a_stepped_lid(step), WindingParams::default()).unwrap();
    assert!(solid.is_open());
    // Points of curves along the step (x = ½ on the lid, away from the sides).
    let on_step = |f: &Features| {
        curve_points(f)
            .into_iter()
            .filter(|p| (p.x - 0.5).abs() < 1e-9 && p.y > 0.05 && p.y < 0.95)
            .count()
    };
    // The lid's raised edge at x = 1 over the wall's rim at z = 1.
    let on_raised_edge = |f: &Features| {
        curve_points(f)
            .into_iter()
            .filter(|p| (p.x - 1.0).abs() < 1e-9 && (p.z - 1.0 - step).abs() < 1e-9)
            .count()
    };
    // Close up, the boundary turns by a right angle at both edges of the step.
    let (close, report) = crease_features(&solid, &CreaseOptions::default());
    assert_eq!(report.crack_steps, 0);
    assert!(on_step(&close) > 0, "{close:?}");
    assert!(on_raised_edge(&close) > 0, "{close:?}");
    // From 0.1 away the two halves are one flat lid; the box's edge stays a crease.
    let options = CreaseOptions {
        film_scale: 0.1,
        ..Default::default()
    };
    let (far, report) = crease_features(&solid, &options);
    assert!(report.crack_steps > 0, "{report:?}");
    assert_eq!(on_step(&far), 0, "{far:?}");
    assert!(on_raised_edge(&far) > 0, "{far:?}");
    // The wall's four vertical edges and four lid edges at least.
    assert!(far.curves.len() >= 8, "{far:?}");
}
