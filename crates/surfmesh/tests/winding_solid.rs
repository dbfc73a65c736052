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

/// The distances from the input's vertices to `out`: (max, root mean square). (The output's
/// vertices lie on the input, so this side carries the approximation error.)
fn distances_to(out: &TriMesh, input: &TriMesh) -> (f64, f64) {
    let to = MeshSurface::new(out.clone()).unwrap();
    let d: Vec<f64> = input
        .positions
        .iter()
        .map(|&p| p.distance(to.closest_point(p).0))
        .collect();
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    (d.iter().copied().fold(0.0, f64::max), rms)
}

/// The largest distance from `out`'s vertices to `input`.
fn off_input(out: &TriMesh, input: &TriMesh) -> f64 {
    let to = MeshSurface::new(input.clone()).unwrap();
    out.positions
        .iter()
        .map(|&p| p.distance(to.closest_point(p).0))
        .fold(0.0, f64::max)
}

#[test]
fn on_clean_inputs_the_solid_and_the_surface_give_the_same_mesh_up_to_the_bounds() {
    // Property: where the input is a clean closed manifold, its winding-number solid's
    // boundary is the input itself. Both paths give the same topology, their vertices lie
    // on the input, and their distances to it agree: RMS within 10%, and Hausdorff within
    // 20% (a maximum over one sample; the two paths seed differently, so the samples
    // differ: measured 2.6% on tanglecube and 13.5% on genus2).
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_uniform_size(Length::Relative(0.04))
            .with_distance(Length::Relative(0.002)),
    );
    let inputs: Vec<(TriMesh, i64)> = vec![
        (whole(&builtin::sphere()), 0),
        (whole(&builtin::torus()), 1),
        (whole(&builtin::genus2()), 2),
        (whole(&builtin::tanglecube()), 5),
    ];
    for (input, genus) in inputs {
        let exact = MeshSurface::new(input.clone()).unwrap();
        assert!(exact.report().check_meshable(false).is_ok());
        let diag = exact.bbox().diagonal();
        let solid = WindingSolid::new(input.clone(), WindingParams::default()).unwrap();
        let (a, ra) = mesh_surface(&exact, &params, &mut |_| {}).expect("the surface meshes");
        let (b, rb) = mesh_surface(&solid, &params, &mut |_| {}).expect("the solid meshes");
        assert_clean(&a, &ra, genus);
        assert_clean(&b, &rb, genus);
        assert_eq!(ra.components, rb.components);
        for out in [&a, &b] {
            assert!(off_input(out, &input) < 1e-9 * diag);
        }
        let ((ha, rms_a), (hb, rms_b)) = (distances_to(&a, &input), distances_to(&b, &input));
        assert!(
            (rms_a - rms_b).abs() <= 0.1 * rms_a.max(rms_b),
            "genus {genus}: RMS {rms_a:.3e} (surface) against {rms_b:.3e} (solid)"
        );
        assert!(
            (ha - hb).abs() <= 0.2 * ha.max(hb),
            "genus {genus}: Hausdorff {ha:.3e} (surface) against {hb:.3e} (solid)"
        );
    }
}

/// A coarse remesh of a built-in surface, kept whole: a clean closed input.
fn whole(surface: &dyn Surface) -> TriMesh {
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_uniform_size(Length::Relative(0.03))
            .with_distance(Length::Relative(0.002)),
    );
    mesh_surface(surface, &params, &mut |_| {})
        .expect("meshing the input")
        .0
}
