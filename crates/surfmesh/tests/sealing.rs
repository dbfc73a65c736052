//! Solids whose parts come closer than the minimum size: the restricted facets there cannot be
//! a manifold at any size the run may use, and the output is sealed from the tetrahedra
//! instead. It must still be closed, manifold, outward and free of self-intersections, and the
//! report must say that it was sealed.

use glam::DVec3;
use oracle::implicit::builtin;
use oracle::winding::WindingParams;
use oracle::{MeshSurface, TriMesh, WindingSolid};
use surfmesh::{mesh_surface, DelSmSurf1Params, Length, MeshingParams};

/// The unit sphere as a closed triangle mesh.
fn sphere_mesh() -> TriMesh {
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_uniform_size(Length::Relative(0.03))
            .with_distance(Length::Relative(0.002)),
    );
    let (m, r) = mesh_surface(&builtin::sphere(), &params, &mut |_| {}).expect("meshing");
    assert!(r.complete);
    m
}

/// Two copies of `m` in one soup, the second moved by `offset`.
fn two_copies(m: &TriMesh, offset: DVec3) -> TriMesh {
    let n = m.positions.len() as u32;
    let mut positions = m.positions.clone();
    positions.extend(m.positions.iter().map(|p| *p + offset));
    let mut triangles = m.triangles.clone();
    triangles.extend(m.triangles.iter().map(|t| t.map(|i| i + n)));
    TriMesh::new(positions, triangles)
}

/// Remesh the winding-number solid of `input` at the default size bounds.
fn remesh_solid(input: TriMesh) -> (TriMesh, surfmesh::Report) {
    let solid = WindingSolid::new(input, WindingParams::default()).expect("a solid");
    let params = MeshingParams::new(DelSmSurf1Params::default());
    mesh_surface(&solid, &params, &mut |_| {}).expect("meshing the solid")
}

fn assert_sealed_and_clean(mesh: &TriMesh, report: &surfmesh::Report) {
    let sealed = report.sealed.as_ref().expect("the output was sealed");
    // The restricted facets failed as a manifold (that is why the run sealed), and sealing
    // changed something.
    assert!(
        sealed.reason.contains("manifold") || sealed.reason.contains("closed"),
        "{sealed:?}"
    );
    assert!(sealed.triangles_changed > 0, "{sealed:?}");
    assert!(report.complete, "{:?}", report.stop_reason);
    assert!(report.closed && report.manifold, "{report:?}");
    assert!(mesh.validate().is_ok());
    let check = MeshSurface::new(mesh.clone()).expect("a mesh surface");
    let r = check.report();
    assert_eq!(r.self_intersections.pairs, 0, "{r:?}");
    assert!(r.check_meshable(false).is_ok(), "{r:?}");
    // Outward: the enclosed volume is positive.
    let volume: f64 = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum();
    assert!(volume > 0.0, "{volume}");
}

#[test]
fn two_spheres_a_hair_apart_come_out_closed_and_manifold() {
    // Diagonal about 5.4: the gap of 2e-4 is far below the default minimum size (1e-3 of
    // the diagonal), so the sheets on both sides of it cannot be told apart.
    let input = two_copies(&sphere_mesh(), DVec3::new(2.0002, 0.0, 0.0));
    let (mesh, report) = remesh_solid(input);
    assert_sealed_and_clean(&mesh, &report);
    assert!(report.components <= 2, "{report:?}");
}

#[test]
fn two_spheres_touching_at_a_point_come_out_closed_and_manifold() {
    // Tangent at one point (up to the facets of the input): the solid itself is not a
    // manifold there.
    let m = sphere_mesh();
    let extent = m.positions.iter().map(|p| p.x).fold(f64::MIN, f64::max);
    let input = two_copies(&m, DVec3::new(2.0 * extent, 0.0, 0.0));
    let (mesh, report) = remesh_solid(input);
    assert_sealed_and_clean(&mesh, &report);
}
