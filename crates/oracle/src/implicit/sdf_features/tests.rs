use glam::DVec3;
use mesh::Features;

use super::Sdf;

/// Every curve point is on the tree's surface; open curves end at corners (bitwise), and
/// every corner ends some curve.
fn assert_valid(tree: &Sdf, f: &Features) {
    let diag = tree.bbox().diagonal();
    for c in &f.curves {
        for &p in &c.points {
            assert!(tree.eval(p).abs() < 1e-7 * diag, "{p:?}: {}", tree.eval(p));
        }
        if c.closed {
            assert!(!f.corners.contains(&c.points[0]));
        } else {
            assert!(f.corners.contains(&c.points[0]), "{:?}", c.points[0]);
            assert!(f.corners.contains(c.points.last().unwrap()));
        }
    }
    for &k in &f.corners {
        let ends = degree(f, k);
        assert!(ends >= 1, "{k:?}");
        // No corner inside a curve.
        for c in &f.curves {
            let n = c.points.len();
            let inner = if c.closed {
                &c.points[..]
            } else {
                &c.points[1..n - 1]
            };
            assert!(inner.iter().all(|&p| p.distance(k) > 1e-7 * diag), "{k:?}");
        }
    }
}

/// How many curve ends are at corner `k`.
fn degree(f: &Features, k: DVec3) -> usize {
    f.curves
        .iter()
        .filter(|c| !c.closed)
        .map(|c| (c.points[0] == k) as usize + (*c.points.last().unwrap() == k) as usize)
        .sum()
}

/// Distance of `p` from the nearest edge of the box of half extents `h` at the origin.
fn box_edge_distance(p: DVec3, h: DVec3) -> f64 {
    let q = (p.abs() - h).abs();
    // On an edge two coordinates are at their half extent.
    let mut d = [q.x, q.y, q.z];
    d.sort_by(f64::total_cmp);
    d[1]
}

#[test]
fn a_cube_has_its_twelve_edges_and_eight_corners() {
    let h = DVec3::new(0.8, 0.6, 0.4);
    let tree = Sdf::cuboid(h);
    let f = tree.features(60.0);
    assert_valid(&tree, &f);
    assert_eq!((f.curves.len(), f.corners.len()), (12, 8));
    for c in &f.curves {
        assert!(!c.closed);
        for &p in &c.points {
            assert!(box_edge_distance(p, h) < 1e-12, "{p:?}");
        }
    }
    for &k in &f.corners {
        assert!((k.abs() - h).abs().max_element() < 1e-12, "{k:?}");
        assert_eq!(degree(&f, k), 3);
    }
    // Above 90° a box has no creases.
    assert!(tree.features(91.0).is_empty());
}

#[test]
fn transforms_move_the_features() {
    let tree = Sdf::cuboid(DVec3::splat(0.5))
        .rotate_axis_angle(DVec3::new(1.0, 2.0, 3.0), 0.7)
        .scale(1.5)
        .translate(DVec3::new(3.0, -1.0, 2.0));
    let f = tree.features(60.0);
    assert_valid(&tree, &f);
    assert_eq!((f.curves.len(), f.corners.len()), (12, 8));
    for c in &f.curves {
        assert!((c.length() - 1.5).abs() < 1e-9, "{}", c.length());
    }
}

#[test]
fn a_cylinder_has_two_rims() {
    let tree = Sdf::cylinder(0.5, 0.8).translate(DVec3::X);
    let f = tree.features(60.0);
    assert_valid(&tree, &f);
    assert_eq!(f.curves.len(), 2);
    assert!(f.corners.is_empty());
    for c in &f.curves {
        assert!(c.closed);
        assert!((c.length() - std::f64::consts::TAU * 0.5).abs() < 1e-4);
    }
    assert!(Sdf::sphere(1.0).features(60.0).is_empty());
    assert!(Sdf::torus(1.0, 0.3).features(60.0).is_empty());
}

/// Whether `p` is on the sphere of radius `r` at the origin.
fn on_sphere(p: DVec3, r: f64) -> bool {
    (p.length() - r).abs() < 1e-9
}

#[test]
fn cube_minus_sphere_keeps_edges_and_six_circles() {
    let h = DVec3::splat(0.8);
    let tree = Sdf::cuboid(h).difference(Sdf::sphere(1.0));
    let f = tree.features(60.0);
    assert_valid(&tree, &f);
    let (closed, open): (Vec<_>, Vec<_>) = f.curves.iter().partition(|c| c.closed);
    assert_eq!((closed.len(), open.len(), f.corners.len()), (6, 12, 8));
    for c in &closed {
        // A circle of radius 0.6 on a face.
        assert!(
            (c.length() - std::f64::consts::TAU * 0.6).abs() < 1e-3,
            "{}",
            c.length()
        );
        for &p in &c.points {
            assert!(on_sphere(p, 1.0) && (p.abs().max_element() - 0.8).abs() < 1e-12);
        }
    }
    for c in &open {
        assert!(c.points.iter().all(|&p| box_edge_distance(p, h) < 1e-12));
    }
}

#[test]
fn a_larger_sphere_cuts_every_edge_into_corners_of_three_curves() {
    let h = DVec3::splat(0.8);
    let tree = Sdf::cuboid(h).difference(Sdf::sphere(1.2));
    let f = tree.features(60.0);
    assert_valid(&tree, &f);
    // Eight corner pieces, each with 3 edge pieces and 3 arcs, 1 box corner and 3 cuts.
    assert_eq!((f.curves.len(), f.corners.len()), (48, 32));
    for &k in &f.corners {
        assert_eq!(degree(&f, k), 3, "{k:?}");
        let box_corner = (k.abs() - h).abs().max_element() < 1e-12;
        assert!(
            box_corner || (on_sphere(k, 1.2) && box_edge_distance(k, h) < 1e-12),
            "{k:?}"
        );
    }
    for c in &f.curves {
        assert!(!c.closed);
        for &p in &c.points {
            let on_face = (p.abs().max_element() - 0.8).abs() < 1e-9;
            assert!(
                on_face && (on_sphere(p, 1.2) || box_edge_distance(p, h) < 1e-9),
                "{p:?}"
            );
        }
    }
}

#[test]
fn box_intersect_sphere_keeps_the_circles_sharper_than_the_angle() {
    // On the sphere's circles the normals differ by acos(0.8) ≈ 37°: creases at 30°, not
    // at 60°.
    let tree = Sdf::cuboid(DVec3::splat(0.8)).intersection(Sdf::sphere(1.0));
    assert!(tree.features(60.0).is_empty());
    let f = tree.features(30.0);
    assert_valid(&tree, &f);
    assert_eq!(f.curves.len(), 6);
    assert!(f.curves.iter().all(|c| c.closed) && f.corners.is_empty());
    // With a larger sphere (acos(2/3) ≈ 48° there), the middles of the edges stay: 12 edge
    // pieces and 24 arcs between 24 corners; at 60° the edge pieces only.
    let tree = Sdf::cuboid(DVec3::splat(0.8)).intersection(Sdf::sphere(1.2));
    let f = tree.features(30.0);
    assert_valid(&tree, &f);
    assert_eq!((f.curves.len(), f.corners.len()), (36, 24));
    let f = tree.features(60.0);
    assert_valid(&tree, &f);
    assert_eq!((f.curves.len(), f.corners.len()), (12, 24));
}

#[test]
fn two_overlapping_boxes_meet_in_shared_corners() {
    let tree = Sdf::cuboid(DVec3::splat(0.5))
        .union(Sdf::cuboid(DVec3::splat(0.5)).translate(DVec3::new(0.5, 0.3, 0.2)));
    let f = tree.features(60.0);
    assert_valid(&tree, &f);
    // Every corner joins three curves: box corners, where an edge enters the other box,
    // and where the crossings of the faces meet.
    for &k in &f.corners {
        assert_eq!(degree(&f, k), 3, "{k:?}");
    }
    // Each box keeps 7 corners and 12 edges (3 cut where they enter the other box); the
    // six crossings of the faces near the boxes' inner corners join the 6 cuts.
    assert!(f.curves.iter().all(|c| !c.closed));
    assert_eq!((f.curves.len(), f.corners.len()), (30, 20));
}

#[test]
fn smooth_unions_and_flat_meetings_have_no_crossing() {
    let blended = Sdf::sphere(0.6).smooth_union(Sdf::sphere(0.6).translate(DVec3::X * 0.8), 0.2);
    assert!(blended.features(60.0).is_empty());
    // Two spheres meeting at a shallow angle: their normals differ by about 40° there.
    let shallow = Sdf::sphere(1.0).union(Sdf::sphere(1.0).translate(DVec3::X * 0.7));
    assert!(shallow.features(60.0).is_empty());
    assert_eq!(shallow.features(30.0).curves.len(), 1);
}

#[test]
fn a_hole_through_a_box_has_two_circles() {
    let tree = Sdf::cuboid(DVec3::splat(0.8)).difference(Sdf::cylinder(0.3, 1.0));
    let f = tree.features(60.0);
    assert_valid(&tree, &f);
    // The rims at z = ±1 are outside the box; the side meets the faces z = ±0.8 in circles.
    let closed: Vec<_> = f.curves.iter().filter(|c| c.closed).collect();
    assert_eq!((f.curves.len(), closed.len(), f.corners.len()), (14, 2, 8));
    for c in closed {
        assert!((c.length() - std::f64::consts::TAU * 0.3).abs() < 1e-3);
    }
}

#[test]
fn coplanar_faces_make_no_creases_and_no_duplicates() {
    // Two boxes side by side sharing their bottom, back and top planes, overlapping in x:
    // one box [−0.5, 1] × [−0.5, 0.5]², 12 edges, 8 corners (plus the corners where the
    // boxes' edges join along the shared edges, which do not turn).
    let tree = Sdf::cuboid(DVec3::splat(0.5))
        .union(Sdf::cuboid(DVec3::splat(0.5)).translate(DVec3::X * 0.5));
    let f = tree.features(60.0);
    assert_valid(&tree, &f);
    let length: f64 = f.curves.iter().map(|c| c.length()).sum();
    assert!((length - (4.0 * 1.5 + 8.0 * 1.0)).abs() < 1e-6, "{length}");
    for c in &f.curves {
        for &p in &c.points {
            let on_edge = [p.y.abs(), p.z.abs()]
                .iter()
                .all(|&v| (v - 0.5).abs() < 1e-9)
                || ((p.x + 0.5).abs() < 1e-9 || (p.x - 1.0).abs() < 1e-9)
                    && [p.y.abs(), p.z.abs()]
                        .iter()
                        .any(|&v| (v - 0.5).abs() < 1e-9);
            assert!(on_edge, "{p:?}");
        }
    }
    // A 3D cross of three bars through one cube [−0.3, 0.3]³: each of the 6 arms has 4
    // convex edges of 0.7 along it and 4 of 0.6 around its end; the 12 edges of the
    // central cube are concave creases between neighbouring arms, found once each (a bar's
    // edge there is also the crossing of the other two bars' faces).
    let bar = |h: DVec3| Sdf::cuboid(h);
    let cross = bar(DVec3::new(1.0, 0.3, 0.3))
        .union(bar(DVec3::new(0.3, 1.0, 0.3)))
        .union(bar(DVec3::new(0.3, 0.3, 1.0)));
    let f = cross.features(60.0);
    assert_valid(&cross, &f);
    let length: f64 = f.curves.iter().map(|c| c.length()).sum();
    assert!(
        (length - (6.0 * (4.0 * 0.7 + 4.0 * 0.6) + 12.0 * 0.6)).abs() < 1e-6,
        "{length}"
    );
    // Corners: 4 at each arm's end, and the 8 corners of the central cube.
    assert_eq!(f.corners.len(), 6 * 4 + 8);
}

#[test]
fn a_small_dimple_is_seeded_at_its_own_size() {
    // A sphere of radius 0.02 carved into a face of a box of side 2: far below the cells of
    // a grid over the whole tree, but the seeding grid covers the two primitives' overlap.
    let tree =
        Sdf::cuboid(DVec3::ONE).difference(Sdf::sphere(0.02).translate(DVec3::new(1.0, 0.3, 0.2)));
    let f = tree.features(60.0);
    assert_valid(&tree, &f);
    let closed: Vec<_> = f.curves.iter().filter(|c| c.closed).collect();
    assert_eq!((f.curves.len(), closed.len()), (13, 1));
    assert!((closed[0].length() - std::f64::consts::TAU * 0.02).abs() < 1e-4);
}
