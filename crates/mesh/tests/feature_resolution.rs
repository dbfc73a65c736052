//! Features at the output's resolution: noise below it goes, what stays is kept point for
//! point, clean features come back exactly as detected.

use glam::DVec3;
use mesh::feature_resolution::at_resolution;
use mesh::features::chain_edges;
use mesh::{detect_features, FeatureOptions, Features, TriMesh};

/// Features of the polylines `paths` as edge-by-edge detection chains them (corners at
/// junctions, ends and turns sharper than 60°).
fn chained(paths: &[Vec<DVec3>]) -> Features {
    let mut points: Vec<DVec3> = Vec::new();
    let mut edges = Vec::new();
    let id = |p: DVec3, points: &mut Vec<DVec3>| -> u32 {
        match points.iter().position(|&q| q == p) {
            Some(i) => i as u32,
            None => {
                points.push(p);
                (points.len() - 1) as u32
            }
        }
    };
    for path in paths {
        for w in path.windows(2) {
            let (a, b) = (id(w[0], &mut points), id(w[1], &mut points));
            edges.push([a, b]);
        }
    }
    chain_edges(&points, &edges, 60.0)
}

/// A zigzag along x from `x0` to `x1`: points every `step`, alternately `amp` off the axis
/// in y (turning by about 90° at every point).
fn zigzag(x0: f64, x1: f64, step: f64, amp: f64) -> Vec<DVec3> {
    let n = ((x1 - x0) / step).round() as usize;
    (0..=n)
        .map(|i| {
            let y = if i % 2 == 1 { amp } else { 0.0 };
            let y = if i == 0 || i == n { 0.0 } else { y };
            DVec3::new(x0 + step * i as f64, y, 0.0)
        })
        .collect()
}

fn line(a: DVec3, b: DVec3, n: usize) -> Vec<DVec3> {
    (0..=n).map(|i| a.lerp(b, i as f64 / n as f64)).collect()
}

#[test]
fn clean_features_are_kept_exactly() {
    let cube = detect_features(
        &TriMesh::cuboid(DVec3::ZERO, DVec3::ONE),
        &FeatureOptions::default(),
    );
    let (kept, report) = at_resolution(&cube, 0.3, 60.0, None);
    assert_eq!(kept.curves.len(), 12);
    assert_eq!(kept.corners.len(), 8);
    assert_eq!(
        (
            report.components_dropped,
            report.spurs_dropped,
            report.cycles_broken
        ),
        (0, 0, 0)
    );
    assert_eq!(report.corners_dropped, 0);
    // Point for point, in the same order (the mesher's output depends on it).
    assert_eq!(kept, cube);
    // Resolution 0: unchanged.
    let (same, _) = at_resolution(&cube, 0.0, 60.0, None);
    assert_eq!(same, cube);
}

#[test]
fn a_zigzag_crease_is_kept_point_for_point() {
    // A zigzag along x (a crease its triangles cut across), then a clean 90° turn into y:
    // nothing in it is smaller than the resolution, so it stays as detected, every turn a
    // corner.
    let mut path = zigzag(0.0, 1.0, 0.01, 0.01);
    path.extend(
        line(DVec3::X, DVec3::new(1.0, 1.0, 0.0), 50)
            .into_iter()
            .skip(1),
    );
    let raw = chained(&[path]);
    assert!(raw.corners.len() > 50, "{} corners", raw.corners.len());
    let (kept, report) = at_resolution(&raw, 0.1, 60.0, None);
    assert_eq!(kept, raw, "{report:?}");
}

#[test]
fn spurs_specks_and_small_loops_go_and_gaps_stay() {
    let a = DVec3::ZERO;
    let b = DVec3::new(1.0, 0.0, 0.0);
    let mid = DVec3::new(0.5, 0.0, 0.0);
    let main = line(a, b, 100);
    // A spur 0.02 long at x = 0.5.
    let spur = vec![mid, DVec3::new(0.5, 0.02, 0.0)];
    // A little detour between x = 0.2 and 0.22 beside the main line.
    let detour = vec![
        DVec3::new(0.2, 0.0, 0.0),
        DVec3::new(0.21, 0.01, 0.0),
        DVec3::new(0.22, 0.0, 0.0),
    ];
    // A speck far away, 0.01 across.
    let speck = line(DVec3::new(3.0, 3.0, 0.0), DVec3::new(3.01, 3.0, 0.0), 2);
    // The line continues after a gap of 0.02.
    let after = line(DVec3::new(1.02, 0.0, 0.0), DVec3::new(2.0, 0.0, 0.0), 98);
    let raw = chained(&[main, spur, detour, speck, after]);
    let (kept, report) = at_resolution(&raw, 0.1, 60.0, None);
    assert_eq!(report.components_dropped, 1, "{report:?}");
    assert_eq!(report.spurs_dropped, 1, "{report:?}");
    assert_eq!(report.cycles_broken, 1, "{report:?}");
    // Left: the line from 0 to 1 and, after the gap, on to 2, each point as it was.
    assert_eq!(kept.curves.len(), 2, "{:?}", kept.curves);
    assert_eq!(kept.corners.len(), 4);
    let mut lengths: Vec<f64> = kept.curves.iter().map(|c| c.length()).collect();
    lengths.sort_by(f64::total_cmp);
    assert!(
        (lengths[0] - 0.98).abs() < 1e-9 && (lengths[1] - 1.0).abs() < 1e-9,
        "{lengths:?}"
    );
}

/// The cube [0,1]^3 as an `n` × `n` grid of quads per face, every vertex not on a cube edge
/// pushed along its face normal by up to `amp` (deterministic pseudo-random noise).
fn noisy_cube(n: usize, amp: f64) -> TriMesh {
    let mut positions: Vec<DVec3> = Vec::new();
    let mut triangles = Vec::new();
    let mut index = std::collections::HashMap::new();
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut noise = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for axis in 0..3 {
        for side in [0.0, 1.0] {
            let normal = DVec3::AXES[axis] * if side == 0.0 { -1.0 } else { 1.0 };
            let (u, v) = (DVec3::AXES[(axis + 1) % 3], DVec3::AXES[(axis + 2) % 3]);
            let mut id = |i: usize, j: usize, positions: &mut Vec<DVec3>| -> u32 {
                let p = DVec3::AXES[axis] * side
                    + u * (i as f64 / n as f64)
                    + v * (j as f64 / n as f64);
                let key = p.to_array().map(|c| (c * n as f64).round() as i64);
                *index.entry(key).or_insert_with(|| {
                    let inner = i > 0 && i < n && j > 0 && j < n;
                    positions.push(if inner { p + normal * amp * noise() } else { p });
                    (positions.len() - 1) as u32
                })
            };
            for i in 0..n {
                for j in 0..n {
                    let q = [
                        id(i, j, &mut positions),
                        id(i + 1, j, &mut positions),
                        id(i + 1, j + 1, &mut positions),
                        id(i, j + 1, &mut positions),
                    ];
                    // (u, v, normal) is right-handed: counter-clockwise seen from outside on
                    // the far sides, clockwise on the near ones.
                    if side == 1.0 {
                        triangles.push([q[0], q[1], q[2]]);
                        triangles.push([q[0], q[2], q[3]]);
                    } else {
                        triangles.push([q[0], q[2], q[1]]);
                        triangles.push([q[0], q[3], q[2]]);
                    }
                }
            }
        }
    }
    TriMesh::new(positions, triangles)
}

#[test]
fn noise_that_makes_edges_sharp_averages_out_and_the_cube_edges_stay() {
    // Vertices 1/40 apart, pushed up to 0.4 of that along the normal: many single edges
    // turn by more than 60°.
    let mesh = noisy_cube(40, 0.3 / 40.0);
    assert!(mesh.topology().closed);
    let raw = detect_features(&mesh, &FeatureOptions::default());
    assert!(
        raw.curves.len() > 12 + 20,
        "{} raw curves",
        raw.curves.len()
    );
    let (kept, report) = at_resolution(&raw, 0.15, 60.0, Some(&mesh));
    assert!(
        report.unsharp_dropped + report.components_dropped > 0,
        "{report:?}"
    );
    // What is left lies on the cube's edges, and is nearly all of them (the noise flattens
    // a few edge pieces below the feature angle: those stay gaps).
    let on_an_edge = |p: &DVec3| {
        let at_face = |c: f64| c.abs() < 1e-12 || (c - 1.0).abs() < 1e-12;
        [p.x, p.y, p.z].iter().filter(|&&c| at_face(c)).count() >= 2
    };
    assert!(
        kept.curves.iter().all(|c| c.points.iter().all(on_an_edge)),
        "{report:?}"
    );
    let total: f64 = kept.curves.iter().map(|c| c.length()).sum();
    assert!(total > 11.5 && total <= 12.0 + 1e-9, "{total}");
    assert!(kept.curves.len() <= 16, "{}", kept.curves.len());
    // A long clean curve across the middle of the top face is not a crease at any scale:
    // only the sharpness test can tell, and it drops it.
    let mut with_fake = raw.clone();
    let fake = line(DVec3::new(0.5, 0.2, 1.0), DVec3::new(0.5, 0.8, 1.0), 24);
    with_fake.corners.extend([fake[0], fake[24]]);
    with_fake.curves.push(mesh::FeatureCurve {
        points: fake,
        closed: false,
    });
    let (blind, _) = at_resolution(&with_fake, 0.15, 60.0, None);
    assert_eq!(blind.curves.len(), kept.curves.len() + 1);
    let (seeing, report) = at_resolution(&with_fake, 0.15, 60.0, Some(&mesh));
    assert_eq!(report.unsharp_dropped, 1, "{report:?}");
    assert_eq!(seeing, kept);
}
