//! Property tests (few cases, small n — the fast profile must stay fast). Each ends in validate().

use del3d::{Changes, Triangulation, VertexId};
use glam::DVec3;
use proptest::prelude::*;

mod common;
use common::{integer_sphere, tet_set};
use del3d::rng::SplitMix64;

fn cfg() -> ProptestConfig {
    common::proptest_config(200)
}

fn build_both(pts: &[DVec3]) -> (Triangulation, Triangulation) {
    let (a, ids) = Triangulation::from_points(pts).unwrap();
    a.validate().unwrap();
    for (i, id) in ids.iter().enumerate() {
        assert_eq!(a.point(*id), pts[i]);
    }
    let mut b = Triangulation::new();
    let mut ch = Changes::default();
    for &p in pts {
        b.insert(p, None, &mut ch).unwrap();
    }
    b.validate().unwrap();
    assert_eq!(a.num_vertices(), b.num_vertices());
    (a, b)
}

fn vec3(r: std::ops::Range<f64>) -> impl Strategy<Value = DVec3> {
    (r.clone(), r.clone(), r).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

proptest! {
    #![proptest_config(cfg())]

    #[test]
    fn random_points(pts in prop::collection::vec(vec3(-1.0..1.0), 0..300)) {
        // Generic points: one Delaunay triangulation, whatever the insertion order.
        let (a, b) = build_both(&pts);
        prop_assert!(tet_set(&a) == tet_set(&b));
    }

    #[test]
    fn small_integer_lattice_points(pts in prop::collection::vec((0i32..4, 0i32..4, 0i32..4), 0..120)) {
        // Heavy degeneracy: duplicates, coplanar, cospherical.
        let pts: Vec<DVec3> = pts.iter().map(|&(x, y, z)| DVec3::new(x as f64, y as f64, z as f64)).collect();
        build_both(&pts);
    }

    #[test]
    fn integer_grids(nx in 1usize..=12, ny in 1usize..=12, nz in 1usize..=12, shuffle in any::<u64>()) {
        let mut pts = Vec::new();
        for x in 0..nx { for y in 0..ny { for z in 0..nz {
            pts.push(DVec3::new(x as f64, y as f64, z as f64));
        }}}
        // Deterministic shuffle for the incremental build.
        let mut rng = SplitMix64::new(shuffle);
        for i in (1..pts.len()).rev() {
            pts.swap(i, rng.below(i + 1));
        }
        let (a, _) = Triangulation::from_points(&pts).unwrap();
        a.validate().unwrap();
        let dim = [nx, ny, nz].iter().filter(|&&k| k > 1).count() as i32;
        prop_assert_eq!(a.dimension(), if nx * ny * nz == 1 { 0 } else { dim });
    }

    #[test]
    fn points_on_a_sphere(dirs in prop::collection::vec(vec3(-1.0..1.0), 4..300), exact in any::<bool>()) {
        let pts: Vec<DVec3> = if exact {
            // Integer points exactly on the sphere x²+y²+z² = 45², picked by the directions.
            let all = integer_sphere(45);
            let mut v: Vec<DVec3> = dirs.iter().map(|d| {
                let k = ((d.x + 1.0) * 0.5 * all.len() as f64) as usize;
                all[k.min(all.len() - 1)]
            }).collect();
            v.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
            v.dedup();
            v
        } else {
            dirs.iter().filter(|d| d.length() > 1e-3).map(|d| d.normalize()).collect()
        };
        build_both(&pts);
    }

    #[test]
    fn many_coplanar_points(pts in prop::collection::vec((0i32..30, 0i32..30, 0usize..3), 4..300), off in vec3(-5.0..5.0)) {
        let planes = [0.0, 3.0, 10.0];
        let mut pts: Vec<DVec3> = pts.iter().map(|&(x, y, k)| DVec3::new(x as f64 * 0.5, y as f64 * 0.25, planes[k])).collect();
        pts.push(off);
        build_both(&pts);
    }

    #[test]
    fn clusters_far_away(raw in prop::collection::vec((0usize..4, vec3(-1.0..1.0)), 4..300)) {
        let centers = [DVec3::splat(1e6), DVec3::new(1e6 + 1.0, 1e6, 1e6), DVec3::new(1e6, 1e6 + 1e-3, 1e6), DVec3::new(-1e6, 1e6, 0.0)];
        let pts: Vec<DVec3> = raw.iter().map(|&(c, d)| centers[c] + d * 1e-9).collect();
        build_both(&pts);
    }

    #[test]
    fn insert_then_remove_subsets(pts in prop::collection::vec((0i32..6, 0i32..6, 0i32..6), 4..150), mask in prop::collection::vec(any::<bool>(), 150), jitter in any::<bool>()) {
        let pts: Vec<DVec3> = pts.iter().enumerate().map(|(i, &(x, y, z))| {
            let p = DVec3::new(x as f64, y as f64, z as f64);
            if jitter { p + DVec3::new(i as f64 * 1e-3, (i * i % 7) as f64 * 1e-3, 0.0) } else { p }
        }).collect();
        let (mut dt, ids) = Triangulation::from_points(&pts).unwrap();
        let mut ch = Changes::default();
        let mut gone: Vec<VertexId> = Vec::new();
        for (i, &v) in ids.iter().enumerate() {
            if mask[i] && !gone.contains(&v) {
                dt.remove(v, &mut ch).unwrap();
                gone.push(v);
            }
        }
        dt.validate().unwrap();
        for (i, &p) in pts.iter().enumerate() {
            if mask[i] {
                dt.insert(p, None, &mut ch).unwrap();
            }
        }
        dt.validate().unwrap();
        let (fresh, _) = Triangulation::from_points(&pts).unwrap();
        prop_assert_eq!(fresh.num_vertices(), dt.num_vertices());
    }
}
