//! MeshSurface: construction reports on the shared test meshes, crossings through edges
//! and vertices, inside tests, closest points and seeds.

mod common;

use std::path::Path;

use glam::DVec3;
use oracle::{CrossingKind, InputDefect, MeshSurface, MeshSurfaceError, Surface, TriMesh};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use common::{icosphere, octahedron, random_unit};

/// Positions-only OBJ reader (polygons fan-triangulated, negative indices, no splitting
/// at texture seams).
/// A uniformly random point of the box `bb`.
fn random_point(rng: &mut Pcg64, bb: &oracle::Aabb) -> DVec3 {
    DVec3::new(
        rng.gen_range(bb.min.x..bb.max.x),
        rng.gen_range(bb.min.y..bb.max.y),
        rng.gen_range(bb.min.z..bb.max.z),
    )
}

fn read_obj(name: &str) -> TriMesh {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/meshes")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it.take(3).map(|s| s.parse().unwrap()).collect();
                positions.push(DVec3::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                let idx: Vec<u32> = it
                    .map(|s| {
                        let i: i64 = s.split('/').next().unwrap().parse().unwrap();
                        if i < 0 {
                            (positions.len() as i64 + i) as u32
                        } else {
                            (i - 1) as u32
                        }
                    })
                    .collect();
                for k in 1..idx.len() - 1 {
                    triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    TriMesh::new(positions, triangles)
}

/// Unit cube [0,1]^3, two triangles per face, outward.
fn cube() -> TriMesh {
    let p: Vec<DVec3> = (0..8)
        .map(|i| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
        .collect();
    let quads = [
        [0, 2, 3, 1], // z = 0
        [4, 5, 7, 6], // z = 1
        [0, 1, 5, 4], // y = 0
        [2, 6, 7, 3], // y = 1
        [0, 4, 6, 2], // x = 0
        [1, 3, 7, 5], // x = 1
    ];
    let mut t = Vec::new();
    for q in quads {
        t.push([q[0], q[1], q[2]]);
        t.push([q[0], q[2], q[3]]);
    }
    TriMesh::new(p, t)
}

fn merge(meshes: &[TriMesh]) -> TriMesh {
    let mut out = TriMesh::default();
    for m in meshes {
        let off = out.positions.len() as u32;
        out.positions.extend_from_slice(&m.positions);
        out.triangles
            .extend(m.triangles.iter().map(|t| t.map(|i| i + off)));
    }
    out
}

/// Generalized winding number by the exact sum of solid angles (Van Oosterom–Strackee).
fn winding_number(m: &TriMesh, p: DVec3) -> f64 {
    let mut w = 0.0;
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| m.positions[i as usize] - p);
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let num = a.dot(b.cross(c));
        let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
        w += 2.0 * num.atan2(den);
    }
    w / (4.0 * std::f64::consts::PI)
}

#[test]
fn spot_welds_to_closed_genus_0() {
    let raw = read_obj("spot.obj");
    let s = MeshSurface::new(raw).unwrap();
    let r = s.report();
    assert!(s.is_closed(), "{r}");
    assert_eq!(r.topology.genus, Some(0), "{r}");
    assert_eq!(r.topology.vertices, 2930);
    assert_eq!(r.topology.faces, 5856);
    assert_eq!(r.topology.components, 1);
    assert!(r.topology.outward);
    assert_eq!(s.seed_points().len(), 1);
    assert!(r.self_intersections.complete);
    assert_eq!(r.self_intersections.pairs, 0, "{r}");
    assert!(r.is_clean(), "{r}");
}

#[test]
fn rocker_arm_has_genus_1() {
    let s = MeshSurface::new(read_obj("rocker-arm.obj")).unwrap();
    let r = s.report();
    assert!(s.is_closed(), "{r}");
    assert_eq!(r.topology.genus, Some(1), "{r}");
}

#[test]
fn bunny_reports_five_boundary_loops() {
    let s = MeshSurface::new(read_obj("stanford-bunny.obj")).unwrap();
    let r = s.report();
    assert!(!s.is_closed());
    assert_eq!(r.topology.boundary_loops, 5, "{r}");
    assert!(
        r.defects()
            .iter()
            .any(|d| d.to_string().contains("5 boundary loops")),
        "{r}"
    );
    assert!(matches!(
        r.defects()[..],
        [InputDefect::Open {
            boundary_loops: 5,
            ..
        }]
    ));
}

#[test]
fn suzanne_report_names_its_defects() {
    let s = MeshSurface::new(read_obj("suzanne.obj")).unwrap();
    let r = s.report();
    assert!(r.duplicate_faces >= 1, "{r}");
    assert!(r.topology.non_manifold_edges > 0, "{r}");
    assert!(!s.is_closed(), "{r}");
    assert!(r.topology.boundary_loops > 0, "{r}");
    assert!(r.topology.non_manifold_vertices > 0, "{r}");
    let defects = r.defects();
    assert!(
        defects
            .iter()
            .any(|d| d.to_string().contains("non-manifold edges")),
        "{r}"
    );
    assert!(r.to_string().contains("duplicate faces dropped"), "{r}");
}

#[test]
fn cow_report_names_its_defects() {
    let s = MeshSurface::new(read_obj("cow.obj")).unwrap();
    let r = s.report();
    assert!(s.is_closed(), "{r}");
    assert!(r.topology.non_manifold_vertices >= 1, "{r}");
    assert!(r.self_intersections.complete, "{r}");
    assert!(r.self_intersections.pairs > 0, "{r}");
    let defects = r.defects();
    assert!(
        defects
            .iter()
            .any(|d| d.to_string().contains("non-manifold vertices")),
        "{r}"
    );
    assert!(
        defects
            .iter()
            .any(|d| d.to_string().contains("self-intersecting")),
        "{r}"
    );
}

/// The input policy of meshing: an open mesh passes only when boundary is allowed;
/// non-manifold and self-intersecting meshes never pass; a clean mesh always does.
#[test]
fn meshing_refuses_the_inputs_whose_inside_is_undefined() {
    let spot = MeshSurface::new(read_obj("spot.obj")).unwrap();
    assert_eq!(spot.report().check_meshable(false), Ok(()));

    let bunny = MeshSurface::new(read_obj("stanford-bunny.obj")).unwrap();
    let r = bunny.report();
    assert_eq!(r.check_meshable(true), Ok(()));
    let refusal = r.check_meshable(false).unwrap_err();
    assert!(!refusal.allow_open);
    assert!(matches!(
        refusal.blocking().collect::<Vec<_>>()[..],
        [InputDefect::Open { .. }]
    ));
    assert!(
        refusal.to_string().starts_with(
            "the input is not a closed, manifold surface, so its inside is undefined: open: "
        ),
        "{refusal}"
    );

    // Suzanne is open and non-manifold: allowing boundary does not save it, and the
    // refusal still names the boundary (which no longer blocks).
    let suzanne = MeshSurface::new(read_obj("suzanne.obj")).unwrap();
    let refusal = suzanne.report().check_meshable(true).unwrap_err();
    let blocking: Vec<_> = refusal.blocking().collect();
    assert!(blocking
        .iter()
        .all(|d| !matches!(d, InputDefect::Open { .. })));
    assert!(blocking
        .iter()
        .any(|d| matches!(d, InputDefect::NonManifoldEdges { .. })));
    assert!(matches!(refusal.defects[0], InputDefect::Open { .. }));
    assert!(
        refusal
            .to_string()
            .starts_with("the input is not a manifold surface, even allowing boundary: open: "),
        "{refusal}"
    );

    let cow = MeshSurface::new(read_obj("cow.obj")).unwrap();
    let refusal = cow.report().check_meshable(true).unwrap_err();
    assert!(refusal.blocking().any(|d| matches!(
        d,
        InputDefect::SelfIntersections {
            lower_bound: false,
            ..
        }
    )));
    assert!(refusal
        .blocking()
        .any(|d| matches!(d, InputDefect::NonManifoldVertices { .. })));
}

#[test]
fn empty_and_broken_meshes_are_errors() {
    assert!(matches!(
        MeshSurface::new(TriMesh::default()),
        Err(MeshSurfaceError::Defect(_))
    ));
    let mut m = cube();
    m.positions[3].x = f64::NAN;
    assert!(MeshSurface::new(m).is_err());
    let mut m = cube();
    m.triangles[0][1] = 99;
    assert!(MeshSurface::new(m).is_err());
    let m = TriMesh::new(vec![DVec3::ZERO, DVec3::X, 2.0 * DVec3::X], vec![[0, 1, 2]]);
    assert!(matches!(
        MeshSurface::new(m),
        Err(MeshSurfaceError::NoTriangles { .. })
    ));
}

#[test]
fn inward_mesh_is_flipped() {
    let mut m = cube();
    for t in &mut m.triangles {
        t.swap(0, 1);
    }
    let s = MeshSurface::new(m).unwrap();
    assert!(s.report().flipped);
    let (_, n) = s.closest_point(DVec3::new(0.5, 0.5, 2.0));
    assert!((n - DVec3::Z).length() < 1e-12, "{n}");
}

#[test]
fn cube_crossings_through_edges_and_vertices() {
    let s = MeshSurface::new(cube()).unwrap();
    let mut out = Vec::new();
    let cases = [
        // Through the corner (0,0,0), entering.
        (DVec3::splat(-1.0), DVec3::splat(0.5), DVec3::ZERO),
        // Through the face diagonal of z = 0 (an edge between two triangles).
        (
            DVec3::new(0.3, 0.3, -1.0),
            DVec3::new(0.3, 0.3, 0.5),
            DVec3::new(0.3, 0.3, 0.0),
        ),
        // Through the cube edge y = 0, z = 0.
        (
            DVec3::new(0.5, -1.0, -1.0),
            DVec3::new(0.5, 0.5, 0.5),
            DVec3::new(0.5, 0.0, 0.0),
        ),
        // Through the centre of face x = 1, whose diagonal passes there.
        (
            DVec3::new(0.5, 0.5, 0.5),
            DVec3::new(3.0, 0.5, 0.5),
            DVec3::new(1.0, 0.5, 0.5),
        ),
    ];
    for (a, b, expect) in cases {
        s.segment_crossings(a, b, &mut out);
        assert_eq!(out.len(), 1, "{a} -> {b}: {out:?}");
        assert_eq!(out[0].kind, CrossingKind::Transversal, "{out:?}");
        assert!((out[0].point - expect).length() < 1e-12, "{out:?}");
        // And the reverse direction.
        s.segment_crossings(b, a, &mut out);
        assert_eq!(out.len(), 1, "{b} -> {a}: {out:?}");
    }
    // A diagonal through two opposite corners: two crossings, sorted.
    s.segment_crossings(DVec3::splat(-1.0), DVec3::splat(2.0), &mut out);
    assert_eq!(out.len(), 2, "{out:?}");
    assert!(out[0].t < out[1].t);
    assert!(out.iter().all(|c| c.kind == CrossingKind::Transversal));
    assert!((out[0].point - DVec3::ZERO).length() < 1e-12);
    assert!((out[1].point - DVec3::ONE).length() < 1e-12);
    // Grazing the corner (1,1,1) from outside: a tangential contact, counted once.
    s.segment_crossings(
        DVec3::new(2.0, 0.0, 1.0),
        DVec3::new(0.0, 2.0, 1.0),
        &mut out,
    );
    // (The top face is coplanar with the segment and skipped; the side faces meet it
    // at their shared corner only.)
    assert_eq!(out.len(), 1, "{out:?}");
    assert_eq!(out[0].kind, CrossingKind::Tangential, "{out:?}");
    assert_eq!(out[0].point, DVec3::ONE);
}

#[test]
fn octahedron_vertex_and_edge_crossings() {
    let s = MeshSurface::new(octahedron(DVec3::ZERO, 1.0)).unwrap();
    let m = s.mesh().clone();
    let mut out = Vec::new();
    // Through every vertex from the centre: one transversal crossing at the vertex,
    // with the vertex normal.
    for (i, &p) in m.positions.iter().enumerate() {
        s.segment_crossings(DVec3::ZERO, 2.0 * p, &mut out);
        assert_eq!(out.len(), 1, "vertex {i}: {out:?}");
        assert_eq!(out[0].kind, CrossingKind::Transversal);
        assert_eq!(out[0].point, p);
        assert!((out[0].normal - p).length() < 1e-12);
        assert!((out[0].t - 0.5).abs() < 1e-12);
    }
    // Through every edge midpoint from the centre.
    for t in &m.triangles {
        for k in 0..3 {
            let mid = 0.5 * (m.positions[t[k] as usize] + m.positions[t[(k + 1) % 3] as usize]);
            s.segment_crossings(DVec3::ZERO, 3.0 * mid, &mut out);
            assert_eq!(out.len(), 1, "edge midpoint {mid}: {out:?}");
            assert_eq!(out[0].kind, CrossingKind::Transversal);
            assert!((out[0].point - mid).length() < 1e-12);
        }
    }
    // A horizontal line through the apex touches it: one tangential contact.
    s.segment_crossings(
        DVec3::new(-1.0, 0.3, 1.0),
        DVec3::new(1.0, -0.3, 1.0),
        &mut out,
    );
    assert_eq!(out.len(), 1, "{out:?}");
    assert_eq!(out[0].kind, CrossingKind::Tangential);
    assert_eq!(out[0].point, DVec3::Z);
    // A line through the equatorial vertex +X, in the tangent plane x = 1.
    s.segment_crossings(
        DVec3::new(1.0, -1.0, -1.0),
        DVec3::new(1.0, 1.0, 1.0),
        &mut out,
    );
    assert_eq!(out.len(), 1, "{out:?}");
    assert_eq!(out[0].kind, CrossingKind::Tangential);
    // A segment ending exactly on a vertex reports it once, at t = 1.
    s.segment_crossings(DVec3::new(0.0, 0.0, 3.0), DVec3::Z, &mut out);
    assert_eq!(out.len(), 1, "{out:?}");
    assert_eq!(out[0].t, 1.0);
}

#[test]
fn icosphere_crossings_through_all_vertices_and_edges() {
    let s = MeshSurface::new(icosphere(3)).unwrap();
    let m = s.mesh().clone();
    let mut out = Vec::new();
    for &p in &m.positions {
        s.segment_crossings(-0.3 * p, 1.5 * p, &mut out);
        assert_eq!(out.len(), 1, "{p}: {out:?}");
        assert_eq!(out[0].kind, CrossingKind::Transversal);
        // Diametral line through two vertices: two crossings.
        s.segment_crossings(-1.5 * p, 1.5 * p, &mut out);
        assert_eq!(out.len(), 2, "{p}: {out:?}");
        // Tangent segment starting exactly at the vertex (so the line passes through it
        // exactly): one tangential contact, at t = 0.
        let tangent = p.any_orthonormal_vector();
        s.segment_crossings(p, p + tangent, &mut out);
        assert_eq!(out.len(), 1, "{p}: {out:?}");
        assert_eq!(out[0].kind, CrossingKind::Tangential, "{p}: {out:?}");
        assert_eq!((out[0].t, out[0].point), (0.0, p));
    }
    for t in &m.triangles {
        for k in 0..3 {
            let (u, v) = (
                m.positions[t[k] as usize],
                m.positions[t[(k + 1) % 3] as usize],
            );
            let mid = 0.5 * (u + v);
            s.segment_crossings(DVec3::ZERO, 2.0 * mid, &mut out);
            assert_eq!(out.len(), 1, "{mid}: {out:?}");
            assert_eq!(out[0].kind, CrossingKind::Transversal);
            // Through a point of the edge from a skew direction.
            let q = u + 0.3 * (v - u);
            let dir = (q + 0.4 * (v - u).cross(q)).normalize();
            s.segment_crossings(q - 0.5 * dir, q + 0.5 * dir, &mut out);
            let at_q = out.iter().filter(|c| (c.point - q).length() < 1e-9).count();
            assert_eq!(at_q, 1, "{u} {v} {q} {dir}: {out:?}");
        }
    }
}

#[test]
fn closest_point_within_a_radius_is_the_closest_point_or_none() {
    let s = MeshSurface::new(read_obj("spot.obj")).unwrap();
    let bb = s.bbox();
    let diag = bb.diagonal();
    let mut rng = Pcg64::seed_from_u64(3);
    let (mut found, mut none) = (0, 0);
    for _ in 0..2000 {
        let p = random_point(&mut rng, &bb);
        let (q, n) = s.closest_point(p);
        let d = (p - q).length();
        // Radii around the distance, and exactly at it.
        for radius in [
            0.5 * d,
            d,
            d * (1.0 + 1e-12),
            2.0 * d,
            rng.gen_range(0.0..0.2) * diag,
        ] {
            let within = s.closest_point_within(p, radius);
            if d <= radius {
                assert_eq!(
                    within,
                    Some((q, n)),
                    "{p} at {radius}: the closest point is within"
                );
                found += 1;
            } else {
                assert_eq!(within, None, "{p}: nothing within {radius} < {d}");
                none += 1;
            }
        }
    }
    assert!(found > 1000 && none > 1000, "{found} {none}");
}

#[test]
fn crossings_match_brute_force_on_spot() {
    let s = MeshSurface::new(read_obj("spot.obj")).unwrap();
    let m = s.mesh().clone();
    let bb = s.bbox();
    let mut rng = Pcg64::seed_from_u64(7);
    let mut out = Vec::new();
    let mut total = 0;
    for _ in 0..300 {
        let (a, b) = (random_point(&mut rng, &bb), random_point(&mut rng, &bb));
        s.segment_crossings(a, b, &mut out);
        // Brute force in f64 (random segments meet no edge or vertex).
        let mut brute = Vec::new();
        for t in &m.triangles {
            let [p0, p1, p2] = t.map(|i| m.positions[i as usize]);
            let n = (p1 - p0).cross(p2 - p0);
            let (da, db) = (n.dot(a - p0), n.dot(b - p0));
            if da * db > 0.0 {
                continue;
            }
            let tt = da / (da - db);
            let x = a + tt * (b - a);
            let inside = [(p0, p1), (p1, p2), (p2, p0)]
                .iter()
                .all(|&(u, v)| (v - u).cross(x - u).dot(n) >= 0.0);
            if inside {
                brute.push(tt);
            }
        }
        brute.sort_by(f64::total_cmp);
        assert_eq!(out.len(), brute.len(), "{a} -> {b}");
        for (c, t) in out.iter().zip(&brute) {
            assert!((c.t - t).abs() < 1e-9);
            assert!((c.point - (a + c.t * (b - a))).length() < 1e-9);
        }
        total += out.len();
        // Closed mesh: endpoints on different sides iff an odd number of crossings.
        assert_eq!(
            s.is_inside(a) != s.is_inside(b),
            out.len() % 2 == 1,
            "{a} -> {b}"
        );
    }
    assert!(total > 50, "the test should see crossings: {total}");
}

#[test]
fn inside_agrees_with_winding_number_and_rays_from_inside_are_odd() {
    for name in ["spot.obj", "rocker-arm.obj"] {
        let s = MeshSurface::new(read_obj(name)).unwrap();
        let m = s.mesh().clone();
        let bb = s.bbox().expanded(0.05 * s.bbox().diagonal());
        let mut rng = Pcg64::seed_from_u64(11);
        let mut inside = 0;
        let mut out = Vec::new();
        for _ in 0..150 {
            let p = random_point(&mut rng, &bb);
            let w = winding_number(&m, p);
            assert!((w - w.round()).abs() < 1e-6, "{w}");
            let expect = w.round() as i64 == 1;
            assert_eq!(s.is_inside(p), expect, "{name} {p} winding {w}");
            if expect {
                inside += 1;
                for _ in 0..5 {
                    let dir = random_unit(&mut rng);
                    s.ray_crossings(p, dir, &mut out);
                    let n = out
                        .iter()
                        .filter(|c| c.kind == CrossingKind::Transversal)
                        .count();
                    assert_eq!(n % 2, 1, "{name}: ray from inside {p} along {dir}");
                    assert!(out.windows(2).all(|w| w[0].t <= w[1].t));
                    // The first crossing exits: its normal points along the ray.
                    assert!(
                        out[0].normal.dot(dir) > 0.0 || out[0].kind == CrossingKind::Tangential
                    );
                }
            }
        }
        assert!(inside > 5, "{name}: {inside} points inside");
    }
}

#[test]
fn rays_through_the_octahedron_vertices_from_inside_are_odd() {
    let s = MeshSurface::new(octahedron(DVec3::ZERO, 1.0)).unwrap();
    let mut out = Vec::new();
    for p in [
        DVec3::X,
        DVec3::Y,
        DVec3::Z,
        -DVec3::X,
        -DVec3::Y,
        -DVec3::Z,
    ] {
        s.ray_crossings(DVec3::ZERO, p, &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!((out[0].t - 1.0).abs() < 1e-12);
        assert!(s.is_inside(0.3 * p));
        assert!(!s.is_inside(p));
        assert!(!s.is_inside(1.01 * p));
    }
    assert!(s.is_inside(DVec3::ZERO));
}

#[test]
fn closest_point_matches_brute_force() {
    let s = MeshSurface::new(read_obj("rocker-arm.obj")).unwrap();
    let m = s.mesh().clone();
    let bb = s.bbox().expanded(0.2 * s.bbox().diagonal());
    let mut rng = Pcg64::seed_from_u64(3);
    for _ in 0..40 {
        let p = random_point(&mut rng, &bb);
        let (q, n) = s.closest_point(p);
        assert!((n.length() - 1.0).abs() < 1e-9);
        let mut best = f64::INFINITY;
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            // Dense barycentric search is too slow; use the vertex/edge/face decomposition:
            // project onto the plane, clamp to the triangle by testing edges.
            best = best.min(point_triangle_distance(p, a, b, c));
        }
        assert!(((p - q).length() - best).abs() < 1e-9, "{p}");
        // The normal points away from the inside.
        if (p - q).length() > 1e-6 {
            let outside = !s.is_inside(p);
            assert_eq!(n.dot(p - q) > 0.0, outside, "{p}");
        }
    }
}

fn point_triangle_distance(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let n = (b - a).cross(c - a).normalize();
    let proj = p - n.dot(p - a) * n;
    let inside = [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(u, v)| (v - u).cross(proj - u).dot(n) >= 0.0);
    if inside {
        return n.dot(p - a).abs();
    }
    let seg = |u: DVec3, v: DVec3| {
        let t = ((p - u).dot(v - u) / (v - u).length_squared()).clamp(0.0, 1.0);
        (p - (u + t * (v - u))).length()
    };
    seg(a, b).min(seg(b, c)).min(seg(c, a))
}

#[test]
fn seeds_hit_every_component() {
    let centers = [
        DVec3::ZERO,
        DVec3::new(5.0, 0.0, 0.0),
        DVec3::new(0.0, 7.0, 1.0),
    ];
    let parts: Vec<TriMesh> = centers
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            let mut m = icosphere(i);
            for p in &mut m.positions {
                *p = c + (1.0 + i as f64) * 0.5 * *p;
            }
            m
        })
        .collect();
    let s = MeshSurface::new(merge(&parts)).unwrap();
    assert_eq!(s.report().topology.components, 3);
    let seeds = s.seed_points();
    assert_eq!(seeds.len(), 3);
    let mut hit = [false; 3];
    for q in seeds {
        let (c, _) = s.closest_point(q);
        assert!((c - q).length() < 1e-12, "seed on the surface");
        let i = (0..3)
            .min_by(|&i, &j| {
                (q - centers[i])
                    .length()
                    .total_cmp(&(q - centers[j]).length())
            })
            .unwrap();
        hit[i] = true;
    }
    assert_eq!(hit, [true; 3]);
    // Inside tests per component.
    for (i, &c) in centers.iter().enumerate() {
        assert!(s.is_inside(c), "centre of component {i}");
    }
    assert!(!s.is_inside(DVec3::new(2.5, 0.0, 0.0)));
}

#[test]
fn sample_points_lie_on_the_surface() {
    let s = MeshSurface::new(icosphere(2)).unwrap();
    let pts = s.sample_points(500, 1);
    assert!(pts.len() >= 500 - 50 + s.mesh().positions.len());
    for p in pts {
        let (q, _) = s.closest_point(p);
        assert!((p - q).length() < 1e-12);
    }
}

#[test]
fn inconsistent_faces_and_zero_area_caps_are_repaired_not_refused() {
    // An icosphere with a third of its faces reversed: repaired, outward.
    let mut m = icosphere(2);
    for t in m.triangles.iter_mut().step_by(3) {
        t.swap(1, 2);
    }
    let reversed = m.triangles.len().div_ceil(3);
    let s = MeshSurface::new(m).unwrap();
    let r = s.report();
    assert_eq!(r.check_meshable(false), Ok(()), "{r}");
    assert_eq!(r.faces_reoriented, reversed, "{r}");
    assert!(
        r.topology.closed && r.topology.misoriented_edges == 0,
        "{r}"
    );
    assert_eq!(r.topology.genus, Some(0));
    let (_, n) = s.closest_point(DVec3::new(0.0, 0.0, 3.0));
    assert!(n.z > 0.9, "outward normal at the top: {n}");

    // A cube whose edge 0–2 is split at its midpoint on one side only, closed
    // by the zero-area cap a CAD tessellator leaves there (exactly collinear:
    // the midpoint of 0 and 1 coordinates). Deleting the cap opens the mesh;
    // flipping it away keeps it closed.
    let mut m = cube();
    let mid = m.positions.len() as u32;
    m.positions.push(0.5 * (m.positions[0] + m.positions[2]));
    let k = m.triangles.iter().position(|t| *t == [0, 2, 3]).unwrap();
    m.triangles[k] = [0, mid, 3];
    m.triangles.extend([[mid, 2, 3], [0, 2, mid]]);
    let s = MeshSurface::new(m).unwrap();
    let r = s.report();
    assert_eq!((r.caps_flipped, r.degenerate_faces), (1, 0), "{r}");
    assert_eq!(r.check_meshable(false), Ok(()), "{r}");
    assert!(r.topology.closed && r.topology.genus == Some(0), "{r}");
}
