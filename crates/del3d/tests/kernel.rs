//! Deterministic kernel tests: construction on hard inputs, navigation, duals, removal.

use del3d::predicates::{insphere, orient3d};
use del3d::{Changes, Del3dError, Dual, Facet, InsertOutcome, TetId, Triangulation, VertexId};
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

// Shared with the other test binaries; this one uses only part of it (not the proptest
// settings).
#[allow(dead_code)]
mod common;
use common::{integer_sphere, tet_set};

fn random_points(n: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..n)
        .map(|_| DVec3::new(rng.gen(), rng.gen(), rng.gen()))
        .collect()
}

fn grid(k: usize) -> Vec<DVec3> {
    let mut v = Vec::new();
    for x in 0..k {
        for y in 0..k {
            for z in 0..k {
                v.push(DVec3::new(x as f64, y as f64, z as f64));
            }
        }
    }
    v
}

/// Brute force: no vertex strictly inside any finite tet's circumsphere (exact).
fn assert_empty_spheres(dt: &Triangulation) {
    let mut all = Vec::new();
    for t in dt.tets() {
        for v in dt.tet_vertices(t) {
            if !v.is_infinite() {
                all.push(v);
            }
        }
    }
    all.sort();
    all.dedup();
    for t in dt.tets() {
        if dt.is_infinite_tet(t) {
            continue;
        }
        let tv = dt.tet_vertices(t);
        let p = tv.map(|v| dt.point(v));
        assert!(orient3d(p[0], p[1], p[2], p[3]) > 0.0);
        for &v in &all {
            if tv.contains(&v) {
                continue;
            }
            assert!(
                insphere(p[0], p[1], p[2], p[3], dt.point(v)) <= 0.0,
                "vertex {v:?} inside sphere of {t:?}"
            );
        }
    }
}

fn build_incremental(pts: &[DVec3]) -> Triangulation {
    let mut dt = Triangulation::new();
    let mut ch = Changes::default();
    for &p in pts {
        dt.insert(p, None, &mut ch).unwrap();
    }
    dt
}

#[test]
fn random_points_from_points_and_incremental() {
    let pts = random_points(3000, 1);
    let (dt, ids) = Triangulation::from_points(&pts).unwrap();
    dt.validate().unwrap();
    assert_eq!(dt.num_vertices(), 3000);
    assert_eq!(ids.len(), 3000);
    for (i, id) in ids.iter().enumerate() {
        assert_eq!(dt.point(*id), pts[i]);
    }
    let dt2 = build_incremental(&pts);
    dt2.validate().unwrap();
    // Generic points: the Delaunay triangulation is unique.
    assert_eq!(dt.num_finite_tets(), dt2.num_finite_tets());
    assert!(tet_set(&dt) == tet_set(&dt2));
}

#[test]
fn brute_force_empty_spheres_small_sets() {
    for seed in 0..20 {
        let pts = random_points(10 + seed as usize * 5, seed);
        let (dt, _) = Triangulation::from_points(&pts).unwrap();
        dt.validate().unwrap();
        assert_empty_spheres(&dt);
    }
    let (dt, _) = Triangulation::from_points(&grid(4)).unwrap();
    dt.validate().unwrap();
    assert_empty_spheres(&dt);
}

#[test]
fn grids() {
    for k in [2, 3, 5, 8, 12] {
        let pts = grid(k);
        let (dt, _) = Triangulation::from_points(&pts).unwrap();
        dt.validate().unwrap();
        assert_eq!(dt.num_vertices(), k * k * k);
        // Volume of the tets = volume of the cube.
        let vol: f64 = dt
            .tets()
            .filter(|&t| !dt.is_infinite_tet(t))
            .map(|t| {
                let p = dt.tet_vertices(t).map(|v| dt.point(v));
                (p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0])).abs() / 6.0
            })
            .sum();
        let side = (k - 1) as f64;
        assert!((vol - side * side * side).abs() < 1e-9, "k={k} vol={vol}");
    }
    // Incremental in lexicographic order (pending coplanar points first).
    let dt = build_incremental(&grid(5));
    dt.validate().unwrap();
}

#[test]
fn points_exactly_on_a_sphere() {
    let pts = integer_sphere(25);
    assert!(pts.len() > 100);
    let (dt, _) = Triangulation::from_points(&pts).unwrap();
    dt.validate().unwrap();
    assert_eq!(dt.num_vertices(), pts.len());
    assert_empty_spheres(&dt);
    let dt = build_incremental(&pts);
    dt.validate().unwrap();
}

#[test]
fn coplanar_points_then_one_off_plane() {
    let mut rng = Pcg64::seed_from_u64(5);
    let mut pts: Vec<DVec3> = (0..300)
        .map(|_| {
            DVec3::new(
                rng.gen_range(0..20) as f64,
                rng.gen_range(0..20) as f64,
                0.0,
            )
        })
        .collect();
    let mut dt = Triangulation::new();
    let mut ch = Changes::default();
    for &p in &pts {
        dt.insert(p, None, &mut ch).unwrap();
    }
    assert_eq!(dt.dimension(), 2);
    assert_eq!(dt.num_finite_tets(), 0);
    dt.validate().unwrap();
    dt.insert(DVec3::new(3.0, 4.0, 1.0), None, &mut ch).unwrap();
    assert_eq!(dt.dimension(), 3);
    assert!(!ch.created.is_empty());
    dt.validate().unwrap();
    // Many more coplanar points in two planes.
    for _ in 0..300 {
        let p = DVec3::new(
            rng.gen_range(0..20) as f64,
            rng.gen_range(0..20) as f64,
            7.0,
        );
        pts.push(p);
        dt.insert(p, None, &mut ch).unwrap();
    }
    dt.validate().unwrap();
    assert_empty_spheres(&dt);
}

#[test]
fn clusters_far_from_origin() {
    let mut rng = Pcg64::seed_from_u64(9);
    let mut pts = Vec::new();
    for c in 0..5 {
        let center = DVec3::splat(1e6) + DVec3::new(c as f64, (c * c) as f64, 0.5 * c as f64);
        for _ in 0..200 {
            pts.push(
                center
                    + DVec3::new(
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                    ) * 1e-9,
            );
        }
    }
    let (dt, _) = Triangulation::from_points(&pts).unwrap();
    dt.validate().unwrap();
}

#[test]
fn duplicates_nan_and_low_dimensions() {
    let mut dt = Triangulation::new();
    let mut ch = Changes::default();
    assert_eq!(dt.dimension(), -1);
    let a = dt.insert(DVec3::ZERO, None, &mut ch).unwrap();
    assert_eq!(a, InsertOutcome::Inserted(VertexId(0)));
    assert_eq!(dt.dimension(), 0);
    assert_eq!(
        dt.insert(DVec3::ZERO, None, &mut ch).unwrap(),
        InsertOutcome::Duplicate(VertexId(0))
    );
    dt.insert(DVec3::X, None, &mut ch).unwrap();
    assert_eq!(dt.dimension(), 1);
    dt.insert(DVec3::X * 2.0, None, &mut ch).unwrap();
    assert_eq!(dt.dimension(), 1);
    dt.insert(DVec3::Y, None, &mut ch).unwrap();
    assert_eq!(dt.dimension(), 2);
    assert_eq!(dt.locate(DVec3::ZERO, None), TetId::NONE);
    dt.validate().unwrap();
    dt.insert(DVec3::Z, None, &mut ch).unwrap();
    assert_eq!(dt.dimension(), 3);
    dt.validate().unwrap();
    assert_eq!(dt.num_vertices(), 5);
    assert_eq!(
        dt.insert(DVec3::X * 2.0, None, &mut ch).unwrap(),
        InsertOutcome::Duplicate(VertexId(2))
    );
    let e = dt.insert(DVec3::new(f64::NAN, 0.0, 0.0), None, &mut ch);
    assert!(matches!(e, Err(Del3dError::NonFinitePoint { .. })));
    let e = Triangulation::from_points(&[DVec3::ZERO, DVec3::new(0.0, f64::INFINITY, 1.0)]);
    assert!(matches!(
        e,
        Err(Del3dError::NonFinitePoint { index: Some(1), .. })
    ));
    // from_points with duplicates.
    let mut pts = random_points(200, 3);
    pts.extend_from_within(0..50);
    let (dt, ids) = Triangulation::from_points(&pts).unwrap();
    dt.validate().unwrap();
    assert_eq!(dt.num_vertices(), 200);
    for i in 0..50 {
        assert_eq!(ids[i], ids[200 + i]);
    }
    // Fewer than 4 points through from_points.
    let (dt, ids) = Triangulation::from_points(&[DVec3::ZERO, DVec3::X]).unwrap();
    assert_eq!(dt.dimension(), 1);
    assert_eq!(ids.len(), 2);
}

#[test]
fn facet_orientation_and_mirrors() {
    let pts = random_points(500, 11);
    let (dt, _) = Triangulation::from_points(&pts).unwrap();
    for t in dt.tets() {
        for lf in 0..4u8 {
            let f = Facet { tet: t, lf };
            let m = dt.mirror_facet(f);
            assert_eq!(dt.mirror_facet(m), f);
            assert_eq!(dt.neighbor(t, lf as usize), m.tet);
            let fv = dt.facet_vertices(f);
            let mut a = fv;
            let mut b = dt.facet_vertices(m);
            a.sort();
            b.sort();
            assert_eq!(a, b);
            let opp = dt.tet_vertices(t)[lf as usize];
            if !opp.is_infinite() && fv.iter().all(|v| !v.is_infinite()) {
                let p = fv.map(|v| dt.point(v));
                let d = dt.point(opp);
                assert!(orient3d(p[0], p[1], p[2], d) > 0.0);
                // Normal points away from the opposite vertex.
                let n = (p[1] - p[0]).cross(p[2] - p[0]);
                assert!(n.dot(d - p[0]) < 0.0);
            }
        }
    }
}

#[test]
fn duals_and_circumcenters() {
    let pts = random_points(400, 12);
    let (dt, _) = Triangulation::from_points(&pts).unwrap();
    let mut rays = 0;
    for t in dt.tets() {
        if dt.is_infinite_tet(t) {
            continue;
        }
        let c = dt.circumcenter(t);
        let tv = dt.tet_vertices(t);
        let r = (dt.point(tv[0]) - c).length();
        for v in tv {
            assert!(((dt.point(v) - c).length() - r).abs() < 1e-9 * (1.0 + r));
        }
        for lf in 0..4u8 {
            let f = Facet { tet: t, lf };
            match dt.facet_dual(f) {
                Dual::Segment(a, b) => {
                    assert_eq!(a, c);
                    let m = dt.mirror_facet(f);
                    assert_eq!(b, dt.circumcenter(m.tet));
                }
                Dual::Ray { origin, direction } => {
                    rays += 1;
                    assert_eq!(origin, c);
                    assert!((direction.length() - 1.0).abs() < 1e-12);
                    // Points away from the interior (opposite vertex).
                    let opp = dt.point(tv[lf as usize]);
                    let fv = dt.facet_vertices(f).map(|v| dt.point(v));
                    assert!(direction.dot(opp - fv[0]) < 0.0);
                    // Every point on the hull is on the inner side.
                    for q in &pts {
                        assert!(direction.dot(*q - fv[0]) <= 1e-12);
                    }
                }
            }
        }
    }
    assert!(rays > 0);
}

#[test]
fn edges_and_vertex_stars() {
    let pts = random_points(400, 13);
    let (dt, ids) = Triangulation::from_points(&pts).unwrap();
    let mut out = Vec::new();
    let mut around = Vec::new();
    for &v in ids.iter().take(50) {
        dt.incident_tets(v, &mut out);
        assert!(!out.is_empty());
        let mut brute: Vec<TetId> = dt
            .tets()
            .filter(|&t| dt.tet_vertices(t).contains(&v))
            .collect();
        let mut got = out.clone();
        brute.sort();
        got.sort();
        assert_eq!(got, brute);
        // Around each edge (v, w): the tets containing both, each consecutive pair adjacent.
        let t0 = out[0];
        for w in dt.tet_vertices(t0) {
            if w == v {
                continue;
            }
            dt.tets_around_edge(t0, v, w, &mut around);
            let mut brute: Vec<TetId> = dt
                .tets()
                .filter(|&t| {
                    let tv = dt.tet_vertices(t);
                    tv.contains(&v) && tv.contains(&w)
                })
                .collect();
            let mut got = around.clone();
            got.sort();
            brute.sort();
            assert_eq!(got, brute);
            for k in 0..around.len() {
                let a = around[k];
                let b = around[(k + 1) % around.len()];
                assert!((0..4).any(|f| dt.neighbor(a, f) == b));
            }
        }
    }
    // Infinite-vertex star = hull tets.
    dt.incident_tets(VertexId::INFINITE, &mut out);
    assert_eq!(
        out.len(),
        dt.tets().filter(|&t| dt.is_infinite_tet(t)).count()
    );
}

#[test]
fn locate_finds_containing_tet() {
    let pts = random_points(1000, 14);
    let (dt, _) = Triangulation::from_points(&pts).unwrap();
    let qs: Vec<DVec3> = random_points(200, 15)
        .into_iter()
        .map(|q| q * 1.1 - DVec3::splat(0.05))
        .collect();
    for q in qs {
        let t = dt.locate(q, None);
        if dt.is_infinite_tet(t) {
            // Outside the hull: strictly beyond the hull facet.
            let tv = dt.tet_vertices(t);
            let i = tv.iter().position(|v| v.is_infinite()).unwrap();
            let fv = dt
                .facet_vertices(Facet {
                    tet: t,
                    lf: i as u8,
                })
                .map(|v| dt.point(v));
            assert!(orient3d(fv[0], fv[1], fv[2], q) > 0.0);
            continue;
        }
        let p = dt.tet_vertices(t).map(|v| dt.point(v));
        for f in 0..4 {
            let mut r = p;
            r[f] = q;
            assert!(orient3d(r[0], r[1], r[2], r[3]) >= 0.0);
        }
    }
    let t = dt.locate(DVec3::splat(5.0), None);
    assert!(dt.is_infinite_tet(t));
}

#[test]
fn change_reports_are_exact() {
    let pts = random_points(300, 16);
    let mut dt = Triangulation::new();
    let mut ch = Changes::default();
    for &p in &pts {
        let before: std::collections::BTreeSet<TetId> = dt.tets().collect();
        dt.insert(p, None, &mut ch).unwrap();
        let after: std::collections::BTreeSet<TetId> = dt.tets().collect();
        let removed: std::collections::BTreeSet<TetId> = ch.removed.iter().copied().collect();
        let created: std::collections::BTreeSet<TetId> = ch.created.iter().copied().collect();
        // before - removed + created = after
        let mut expect: std::collections::BTreeSet<TetId> =
            before.difference(&removed).copied().collect();
        expect.extend(created.iter().copied());
        assert_eq!(expect, after);
        for t in &ch.removed {
            assert!(before.contains(t));
            assert!(created.contains(t) || !dt.is_tet_alive(*t));
        }
    }
}

#[test]
fn remove_random_subsets_and_reinsert() {
    let pts = random_points(400, 21);
    let (mut dt, ids) = Triangulation::from_points(&pts).unwrap();
    let mut ch = Changes::default();
    let mut rng = Pcg64::seed_from_u64(22);
    let mut removed = Vec::new();
    for (i, &v) in ids.iter().enumerate() {
        if rng.gen_bool(0.4) {
            dt.remove(v, &mut ch).unwrap();
            assert!(!ch.removed.is_empty());
            for t in &ch.removed {
                assert!(ch.created.contains(t) || !dt.is_tet_alive(*t));
            }
            for t in &ch.created {
                assert!(dt.is_tet_alive(*t));
                assert!(!dt.tet_vertices(*t).contains(&v));
            }
            removed.push(i);
        }
    }
    dt.validate().unwrap();
    assert_eq!(dt.num_vertices(), 400 - removed.len());
    assert_eq!(
        dt.remove(ids[removed[0]], &mut ch),
        Err(Del3dError::InvalidVertex(ids[removed[0]]))
    );
    for &i in &removed {
        dt.insert(pts[i], None, &mut ch).unwrap();
    }
    dt.validate().unwrap();
    let (fresh, _) = Triangulation::from_points(&pts).unwrap();
    // Generic points: removing and re-inserting gives back the unique triangulation.
    assert_eq!(fresh.num_finite_tets(), dt.num_finite_tets());
    assert!(tet_set(&fresh) == tet_set(&dt));
}

#[test]
fn remove_on_degenerate_inputs() {
    for pts in [grid(5), integer_sphere(25)] {
        let (mut dt, ids) = Triangulation::from_points(&pts).unwrap();
        let mut ch = Changes::default();
        for (k, &v) in ids.iter().enumerate() {
            if k % 3 == 0 {
                dt.remove(v, &mut ch).unwrap();
            }
        }
        dt.validate().unwrap();
        assert_empty_spheres(&dt);
        for (k, &p) in pts.iter().enumerate() {
            if k % 3 == 0 {
                dt.insert(p, None, &mut ch).unwrap();
            }
        }
        dt.validate().unwrap();
    }
}

#[test]
fn remove_everything() {
    let pts = random_points(60, 30);
    let (mut dt, ids) = Triangulation::from_points(&pts).unwrap();
    let mut ch = Changes::default();
    for &v in &ids {
        dt.remove(v, &mut ch).unwrap();
        dt.validate().unwrap();
    }
    assert_eq!(dt.num_vertices(), 0);
    assert_eq!(dt.dimension(), -1);
    assert_eq!(
        dt.remove(VertexId::INFINITE, &mut ch),
        Err(Del3dError::InvalidVertex(VertexId::INFINITE))
    );
}

#[test]
fn parallel_build_matches_sequential() {
    let mut rng = Pcg64::seed_from_u64(77);
    // Sizes just above the parallel thresholds (a last BRIO round of >= 8192 points).
    let mut sets: Vec<Vec<DVec3>> = vec![random_points(24_000, 40)];
    // Degenerate: a grid (cospherical and coplanar everywhere) with duplicates.
    let mut g = grid(28);
    g.extend_from_within(0..3000);
    sets.push(g);
    // Points on the unit sphere (cospherical up to rounding).
    sets.push(
        (0..24_000)
            .map(|_| {
                DVec3::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                )
                .normalize()
            })
            .collect(),
    );
    for pts in &sets {
        let (seq, ids_s) = Triangulation::from_points_with_threads(pts, 1).unwrap();
        for threads in [2, 4] {
            let (par, ids_p) = Triangulation::from_points_with_threads(pts, threads).unwrap();
            par.validate().unwrap();
            assert_eq!(par.num_vertices(), seq.num_vertices());
            assert_eq!(par.num_finite_tets(), seq.num_finite_tets());
            // The vertices keep their relative order, so even the degenerate sets get the
            // same perturbed triangulation.
            assert!(tet_set(&par) == tet_set(&seq), "{threads} threads");
            for (i, (a, b)) in ids_s.iter().zip(&ids_p).enumerate() {
                assert_eq!(seq.point(*a), pts[i]);
                assert_eq!(par.point(*b), pts[i]);
            }
        }
    }
}

#[test]
fn triangulation_is_send_sync_clone() {
    fn check<T: Send + Sync + Clone>() {}
    check::<Triangulation>();
    let mut dt = Triangulation::default();
    assert_eq!(dt.dimension(), -1);
    let mut ch = Changes::default();
    for p in random_points(50, 60) {
        dt.insert(p, None, &mut ch).unwrap();
    }
    dt.validate().unwrap();
}

#[test]
fn remove_all_cospherical_hull_vertices_one_by_one() {
    // Every vertex is on the hull and every link is cospherical.
    let pts = integer_sphere(25);
    let (mut dt, ids) = Triangulation::from_points(&pts).unwrap();
    let mut ch = Changes::default();
    let mut order: Vec<VertexId> = ids.clone();
    let mut rng = Pcg64::seed_from_u64(5);
    for i in (1..order.len()).rev() {
        order.swap(i, rng.gen_range(0..=i));
    }
    for (k, &v) in order.iter().enumerate() {
        dt.remove(v, &mut ch).unwrap();
        if k % 7 == 0 || dt.num_vertices() < 8 {
            dt.validate().unwrap();
        }
    }
    assert_eq!(dt.num_vertices(), 0);
    // And back.
    for &p in &pts {
        dt.insert(p, None, &mut ch).unwrap();
    }
    dt.validate().unwrap();
    assert_empty_spheres(&dt);
}

#[test]
fn large_coplanar_input_stays_two_dimensional() {
    // 40k points in one plane (with duplicates): the pending state must not be quadratic.
    let mut rng = Pcg64::seed_from_u64(8);
    let mut pts: Vec<DVec3> = (0..40_000)
        .map(|_| DVec3::new(rng.gen(), rng.gen(), 0.25))
        .collect();
    pts.extend_from_within(0..1000);
    pts.push(DVec3::new(0.5, 0.5, -0.0 + 0.25));
    let (mut dt, ids) = Triangulation::from_points(&pts).unwrap();
    assert_eq!(dt.dimension(), 2);
    assert_eq!(dt.num_vertices(), 40_000 + 1);
    assert_eq!(ids[0], ids[40_000]);
    dt.validate().unwrap();
    let mut ch = Changes::default();
    dt.remove(ids[3], &mut ch).unwrap();
    dt.validate().unwrap();
    dt.insert(DVec3::new(0.1, 0.2, 0.9), None, &mut ch).unwrap();
    assert_eq!(dt.dimension(), 3);
    dt.validate().unwrap();
}

#[test]
fn tiny_and_huge_scales() {
    for scale in [1e-30, 1e-12, 1e12, 1e30] {
        let pts: Vec<DVec3> = grid(5)
            .into_iter()
            .chain(random_points(200, 50))
            .map(|p| p * scale)
            .collect();
        let (dt, _) = Triangulation::from_points(&pts).unwrap();
        dt.validate().unwrap();
        assert_empty_spheres(&dt);
    }
}
