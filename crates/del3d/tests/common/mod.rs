//! Inputs shared by the del3d integration tests.

use glam::DVec3;

/// Every integer point with x² + y² + z² = r² exactly: a cospherical set whose
/// in-sphere tests are all exactly degenerate, so only the symbolic perturbation
/// decides them.
pub fn integer_sphere(r: i64) -> Vec<DVec3> {
    let mut v = Vec::new();
    for x in -r..=r {
        for y in -r..=r {
            let z2 = r * r - x * x - y * y;
            if z2 < 0 {
                continue;
            }
            let z = (z2 as f64).sqrt() as i64;
            if z * z == z2 {
                v.push(DVec3::new(x as f64, y as f64, z as f64));
                if z != 0 {
                    v.push(DVec3::new(x as f64, y as f64, -z as f64));
                }
            }
        }
    }
    v
}

/// One tetrahedron by the exact coordinates of its vertices (`None` for the infinite
/// vertex), sorted: independent of vertex ids, tet ids and the order within a tet.
pub type TetKey = [Option<[u64; 3]>; 4];

/// The tetrahedra of `dt`, infinite ones included, as a sorted list of [`TetKey`]s: two
/// triangulations of the same points are the same triangulation exactly when these agree.
pub fn tet_set(dt: &del3d::Triangulation) -> Vec<TetKey> {
    let mut v: Vec<TetKey> = dt
        .tets()
        .map(|t| {
            let mut k = dt.tet_vertices(t).map(|u| {
                (!u.is_infinite()).then(|| {
                    let p = dt.point(u);
                    [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
                })
            });
            k.sort_unstable();
            k
        })
        .collect();
    v.sort_unstable();
    v
}

/// Proptest settings of the del3d property tests: `PROPTEST_CASES` cases (default 12),
/// shrinking bounded by `max_shrink_iters`.
pub fn proptest_config(max_shrink_iters: u32) -> proptest::prelude::ProptestConfig {
    proptest::prelude::ProptestConfig {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(12),
        max_shrink_iters,
        ..proptest::prelude::ProptestConfig::default()
    }
}
