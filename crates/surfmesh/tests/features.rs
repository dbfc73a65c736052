//! Sharp-feature protection end to end: every protected curve comes out as a chain of output
//! edges, every corner as an output vertex, and the output stays a closed manifold of the
//! input's genus with the angle bound everywhere away from the protecting balls.

use std::path::Path;

use mesh::{detect_features, FeatureOptions, Features, TriMesh};
use oracle::MeshSurface;
use surfmesh::{mesh_surface, DelSmSurf1Params, Length, MeshingParams};

fn shared(name: &str) -> TriMesh {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/meshes")
        .join(name);
    meshio::read_mesh(&path)
        .expect("mesh reads")
        .merge_duplicate_positions()
}

fn remesh_protected(mesh: TriMesh, features: Features, size: f64) -> (TriMesh, surfmesh::Report) {
    let surface = MeshSurface::new(mesh).expect("mesh surface");
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_uniform_size(Length::Relative(size))
            .with_distance(Length::Relative(size / 10.0))
            .with_features(features),
    );
    mesh_surface(&surface, &params, &mut |_| {}).expect("meshes")
}

fn assert_protected(out: &TriMesh, report: &surfmesh::Report, genus: i64) {
    assert!(out.validate().is_ok());
    assert!(report.closed && report.manifold, "{report:?}");
    assert_eq!(report.genus, Some(genus));
    let p = report.protection.as_ref().expect("protection report");
    assert_eq!(p.links_missing, 0, "{p:?}");
    assert_eq!(p.corners_missing, 0, "{p:?}");
    assert!(p.min_angle_away_from_balls_deg >= 30.0 - 1e-6, "{p:?}");
    assert!(report.complete, "{:?}", report.stop_reason);
}

#[test]
fn fandisk_features_are_found_and_kept() {
    let mesh = shared("fandisk.obj");
    let features = detect_features(&mesh, &FeatureOptions::default());
    // The counts of this detection at 60° (a regression check; every corner ends a curve).
    assert_eq!((features.curves.len(), features.corners.len()), (35, 25));
    let (out, report) = remesh_protected(mesh, features, 0.015);
    assert_protected(&out, &report, 0);
    let p = report.protection.unwrap();
    assert_eq!((p.curves, p.corners), (35, 25));
}

#[test]
fn a_box_keeps_its_twelve_edges_and_eight_corners() {
    let mesh = TriMesh::cuboid(glam::DVec3::ZERO, glam::DVec3::new(2.0, 1.0, 0.7));
    let features = detect_features(&mesh, &FeatureOptions::default());
    assert_eq!((features.curves.len(), features.corners.len()), (12, 8));
    let (out, report) = remesh_protected(mesh, features, 0.05);
    assert_protected(&out, &report, 0);
    // Every corner is an output vertex, exactly.
    for c in [glam::DVec3::ZERO, glam::DVec3::new(2.0, 1.0, 0.7)] {
        assert!(out.positions.contains(&c), "{c:?}");
    }
    // Every output vertex lies on the box.
    for p in &out.positions {
        let d = [p.x, 2.0 - p.x, p.y, 1.0 - p.y, p.z, 0.7 - p.z]
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        assert!(d.abs() < 1e-9, "{p:?}");
    }
}

/// A regular `n`-gon prism of circumradius 1 and height 1, its sides cut into a grid: the
/// rims are 90° creases; the sides meet at `360/n`° creases, below the 60° threshold for
/// n = 8, so only the two rims are features.
fn prism(n: usize) -> TriMesh {
    let per_side = 6;
    let mut ring = Vec::new();
    for i in 0..n {
        let corner = |k: usize| {
            let t = k as f64 * std::f64::consts::TAU / n as f64;
            glam::DVec3::new(t.cos(), t.sin(), 0.0)
        };
        for j in 0..per_side {
            ring.push(corner(i).lerp(corner(i + 1), j as f64 / per_side as f64));
        }
    }
    let (m, layers) = (ring.len() as u32, 6u32);
    let mut positions = Vec::new();
    for l in 0..=layers {
        let z = l as f64 / layers as f64 - 0.5;
        positions.extend(ring.iter().map(|p| glam::DVec3::new(p.x, p.y, z)));
    }
    let mut triangles = Vec::new();
    for l in 0..layers {
        for i in 0..m {
            let (a, b) = (l * m + i, l * m + (i + 1) % m);
            let (c, d) = (b + m, a + m);
            triangles.extend([[a, b, c], [a, c, d]]);
        }
    }
    let bottom = positions.len() as u32;
    positions.push(glam::DVec3::new(0.0, 0.0, -0.5));
    positions.push(glam::DVec3::new(0.0, 0.0, 0.5));
    for i in 0..m {
        let j = (i + 1) % m;
        triangles.push([bottom, j, i]);
        triangles.push([bottom + 1, layers * m + i, layers * m + j]);
    }
    TriMesh::new(positions, triangles)
}

#[test]
fn protecting_the_rims_of_a_prism_costs_no_vertices_and_few_angles() {
    let mesh = prism(8);
    let features = detect_features(&mesh, &FeatureOptions::default());
    assert_eq!(features.curves.len(), 2);
    assert!(features.curves.iter().all(|c| c.closed));
    let surface = MeshSurface::new(mesh.clone()).expect("mesh surface");
    let plain = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_uniform_size(Length::Relative(0.02))
            .with_distance(Length::Relative(0.001)),
    );
    let (unprotected, _) = mesh_surface(&surface, &plain, &mut |_| {}).expect("meshes");
    let (out, report) = remesh_protected(mesh, features, 0.02);
    assert_protected(&out, &report, 0);
    // The rims need no refinement once protected: the balls must not cost vertices (facets
    // against a ball are not shape-refined, which would crowd points against it).
    assert!(
        out.num_vertices() <= unprotected.num_vertices(),
        "{} protected against {} unprotected",
        out.num_vertices(),
        unprotected.num_vertices()
    );
    let p = report.protection.unwrap();
    let share = p.triangles_below_angle as f64 / out.triangles.len() as f64;
    assert!(share < 0.02, "{p:?}");
}

#[test]
fn two_overlapping_boxes_as_an_sdf_tree_keep_every_corner() {
    use glam::DVec3;
    use oracle::implicit::Sdf;
    let tree = Sdf::cuboid(DVec3::splat(0.5))
        .union(Sdf::cuboid(DVec3::splat(0.5)).translate(DVec3::new(0.5, 0.3, 0.2)));
    let features = tree.features(60.0);
    assert!(!features.corners.is_empty());
    let corners = features.corners.clone();
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_uniform_size(Length::Relative(0.03))
            .with_features(features),
    );
    let (out, report) = mesh_surface(&tree.into_surface(), &params, &mut |_| {}).expect("meshes");
    assert_protected(&out, &report, 0);
    // Every corner (box corners, where edges enter the other box, where the crossings of
    // the faces meet them) is an output vertex, exactly.
    for c in &corners {
        assert!(out.positions.contains(c), "{c:?}");
    }
}
