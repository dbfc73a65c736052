//! Open meshes remeshed as the boundary of their winding-number solid: the
//! output is closed, manifold, of the input's genus and free of
//! self-intersections, where the mesh surface itself has holes.

use glam::DVec3;
use oracle::implicit::builtin;
use oracle::winding::WindingParams;
use oracle::{MeshSurface, Surface, TriMesh, WindingSolid};
use surfmesh::{mesh_surface, DelSmSurf1Params, Length, MeshingParams};

/// A coarse remesh of a built-in surface, with the faces `drop` selects removed.
fn holed(surface: &dyn Surface, drop: impl Fn(DVec3) -> bool) -> TriMesh {
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_uniform_size(Length::Relative(0.03))
            .with_distance(Length::Relative(0.002)),
    );
    let (m, r) = mesh_surface(surface, &params, &mut |_| {}).expect("meshing the input");
    assert!(r.complete);
    let kept: Vec<[u32; 3]> = m
        .triangles
        .iter()
        .copied()
        .filter(|t| {
            let c = t.iter().map(|&i| m.positions[i as usize]).sum::<DVec3>() / 3.0;
            !drop(c)
        })
        .collect();
    assert!(kept.len() < m.triangles.len(), "nothing was cut");
    TriMesh::new(m.positions, kept)
}

fn remesh_solid(input: TriMesh) -> (TriMesh, surfmesh::Report) {
    let open = MeshSurface::new(input.clone()).unwrap();
    assert!(
        open.report().check_meshable(false).is_err(),
        "the input must be open"
    );
    let solid = WindingSolid::new(input, WindingParams::default()).unwrap();
    assert!(!solid.is_empty());
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_uniform_size(Length::Relative(0.03))
            .with_distance(Length::Relative(0.002)),
    );
    mesh_surface(&solid, &params, &mut |_| {}).expect("meshing the solid")
}

fn assert_clean(mesh: &TriMesh, report: &surfmesh::Report, genus: i64) {
    assert!(report.complete, "{:?}", report.stop_reason);
    assert!(report.closed && report.manifold, "{report:?}");
    assert_eq!(report.genus, Some(genus));
    assert!(mesh.validate().is_ok());
    let check = MeshSurface::new(mesh.clone()).unwrap();
    assert_eq!(check.report().self_intersections.pairs, 0);
}

#[test]
fn a_sphere_with_a_hole_comes_out_closed() {
    let input = holed(&builtin::sphere(), |c| c.z > 0.85);
    let (mesh, report) = remesh_solid(input);
    assert_clean(&mesh, &report, 0);
    // The film spans the hole: the output has vertices near the cut plane's
    // centre, where the input has none.
    assert!(mesh
        .positions
        .iter()
        .any(|p| p.truncate().length() < 0.2 && p.z > 0.8));
}

#[test]
fn a_torus_with_faces_deleted_keeps_its_genus() {
    let input = holed(&builtin::torus(), |c| {
        (c - DVec3::new(1.0, 0.0, 0.35)).length() < 0.15
    });
    let (mesh, report) = remesh_solid(input);
    assert_clean(&mesh, &report, 1);
}
