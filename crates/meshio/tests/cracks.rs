//! Closing cracks: a soup whose copies of each vertex differ by more than the weld tolerance
//! (but far less than any detail) reads as one closed surface; real gaps stay open.

use std::path::Path;

use glam::DVec3;
use meshio::{mesh_from_arrays, ReadOptions};

/// The cube [0, 1]³ as a soup: every triangle has its own three vertices, each moved by a
/// deterministic offset of size `jitter` (relative to the diagonal √3).
fn cracked_cube(jitter: f64) -> (Vec<DVec3>, Vec<[i64; 3]>) {
    let cube = mesh::TriMesh::cuboid(DVec3::ZERO, DVec3::ONE);
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for (f, t) in cube.triangles.iter().enumerate() {
        let mut face = [0i64; 3];
        for (k, &v) in t.iter().enumerate() {
            let s = (f * 3 + k) as f64;
            let offset = DVec3::new(s.sin(), (1.7 * s).cos(), (2.3 * s).sin()).normalize();
            face[k] = positions.len() as i64;
            positions.push(cube.positions[v as usize] + offset * jitter * 3f64.sqrt());
        }
        faces.push(face);
    }
    (positions, faces)
}

fn boundary_edges(m: &mesh::TriMesh) -> usize {
    let edges = mesh::EdgeTable::new(m.positions.len(), &m.triangles);
    (0..edges.len() as u32)
        .filter(|&e| edges.uses(e).len() == 1)
        .count()
}

#[test]
fn a_soup_jittered_beyond_the_weld_tolerance_reads_closed() {
    // 1e-5 of the diagonal: ten times the weld tolerance, a tenth of the crack tolerance.
    let (p, f) = cracked_cube(1e-5);
    let label = Path::new("cube");
    let (mesh, report) = mesh_from_arrays(label, p.clone(), &f, &ReadOptions::default()).unwrap();
    assert_eq!(mesh.positions.len(), 8, "{report:?}");
    assert_eq!(boundary_edges(&mesh), 0);
    assert!(report.merged_in_cracks > 0 && report.crack_weld_distance > 0.0);
    // Without crack closing the weld alone leaves it a soup of open triangles.
    let plain = ReadOptions::default().with_close_cracks(false);
    let (open, report) = mesh_from_arrays(label, p, &f, &plain).unwrap();
    assert!(boundary_edges(&open) > 0);
    assert_eq!(report.merged_in_cracks, 0);
}

#[test]
fn gaps_wider_than_the_crack_tolerance_stay_open() {
    // 1e-3 of the diagonal: the mesher's minimum size, a detail it can resolve.
    let (p, f) = cracked_cube(1e-3);
    let (mesh, report) =
        mesh_from_arrays(Path::new("cube"), p, &f, &ReadOptions::default()).unwrap();
    assert_eq!(report.merged_in_cracks, 0);
    assert_eq!(boundary_edges(&mesh), 36);
}
