//! Files as other tools write them: byte-order marks, missing material
//! libraries, non-convex polygons, several STL solids, CRLF, and vertices that
//! should be shared but differ by rounding.

use std::path::Path;

use glam::DVec3;
use meshio::{read_mesh, read_mesh_with, ReadOptions};

/// Closed, and every edge has exactly two faces.
fn closed(mesh: &mesh::TriMesh) -> bool {
    let t = mesh.topology();
    t.closed && t.edge_manifold
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

const TET_OFF: &str =
    "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

#[test]
fn byte_order_marks_are_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let mut off = b"\xEF\xBB\xBF".to_vec();
    off.extend_from_slice(TET_OFF.as_bytes());
    let m = read_mesh(&write(dir.path(), "bom.off", &off)).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (4, 4));
    assert!(closed(&m));

    let obj =
        b"\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    let m = read_mesh(&write(dir.path(), "bom.obj", obj)).unwrap();
    // The first vertex line must not be lost to the mark.
    assert_eq!((m.positions.len(), m.triangles.len()), (4, 4));
    assert_eq!(m.positions[0], DVec3::ZERO);
}

#[test]
fn missing_material_library_reads_the_geometry() {
    let dir = tempfile::tempdir().unwrap();
    let obj = "mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nusemtl red\n\
               f 1 3 2\nf 1 2 4\nusemtl blue\nf 1 4 3\nf 2 3 4\n";
    let m = read_mesh(&write(dir.path(), "mat.obj", obj.as_bytes())).unwrap();
    assert_eq!(m.triangles.len(), 4);
    assert!(closed(&m));
}

#[test]
fn hexagon_and_octagon_faces_become_a_closed_prism() {
    // A prism over an L-shaped hexagon (6-sided caps, quad sides) and one over a
    // non-convex 8-pointed star (8-sided caps), every polygon one face of the file.
    let l = [
        (0.0, 0.0),
        (2.0, 0.0),
        (2.0, 1.0),
        (1.0, 1.0),
        (1.0, 2.0),
        (0.0, 2.0),
    ];
    let star: Vec<(f64, f64)> = (0..8)
        .map(|k| {
            let t = k as f64 * std::f64::consts::TAU / 8.0;
            let r = if k % 2 == 0 { 1.0 } else { 0.4 };
            (5.0 + r * t.cos(), r * t.sin())
        })
        .collect();
    let mut obj = String::from("mtllib missing.mtl\n");
    let mut base = 0;
    for ring in [&l[..], &star[..]] {
        let n = ring.len();
        for z in [0.0, 1.0] {
            for &(x, y) in ring {
                obj += &format!("v {x} {y} {z}\n");
            }
        }
        // Bottom cap clockwise seen from above (outward = -z), top cap counter-clockwise.
        let bottom: Vec<String> = (0..n).rev().map(|k| (base + k + 1).to_string()).collect();
        let top: Vec<String> = (0..n).map(|k| (base + n + k + 1).to_string()).collect();
        obj += &format!("f {}\nf {}\n", bottom.join(" "), top.join(" "));
        for k in 0..n {
            let (a, b) = (base + k + 1, base + (k + 1) % n + 1);
            obj += &format!("f {a} {b} {} {}\n", b + n, a + n);
        }
        base += 2 * n;
    }
    let dir = tempfile::tempdir().unwrap();
    let m = read_mesh(&write(dir.path(), "prisms.obj", obj.as_bytes())).unwrap();
    // (n − 2) triangles per cap, 2 per side quad.
    assert_eq!(m.triangles.len(), 2 * 4 + 12 + 2 * 6 + 16);
    let t = m.topology();
    assert!(t.closed && t.edge_manifold && t.vertex_manifold, "{t:?}");
    assert_eq!(t.components, 2);
    // Every cap triangle faces outward: a fan from a star's tip would flip some
    // (the signed volume alone cannot tell: flipped pieces cancel).
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        if a.z == b.z && b.z == c.z {
            let nz = (b - a).cross(c - a).z;
            assert!(
                if a.z == 0.0 { nz < 0.0 } else { nz > 0.0 },
                "{t:?} faces inward"
            );
        }
    }
    let expect = 3.0 + 8.0 * 0.5 * 0.4 * (std::f64::consts::TAU / 8.0).sin();
    assert!(
        (m.signed_volume() - expect).abs() < 1e-12,
        "{}",
        m.signed_volume()
    );
}

#[test]
fn ascii_stl_with_several_solids_and_crlf() {
    let facet = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
        format!(
            "facet normal 0 0 0\r\n outer loop\r\n  vertex {} {} {}\r\n  vertex {} {} {}\r\n  \
             vertex {} {} {}\r\n endloop\r\nendfacet\r\n",
            a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]
        )
    };
    let (o, x, y, z) = ([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let stl = format!(
        "solid first\r\n{}{}endsolid first\r\nsolid second\r\n{}{}endsolid second\r\n",
        facet(o, y, x),
        facet(o, x, z),
        facet(o, z, y),
        facet(x, y, z)
    );
    let dir = tempfile::tempdir().unwrap();
    let m = read_mesh(&write(dir.path(), "two.stl", stl.as_bytes())).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (4, 4));
    assert!(closed(&m));
}

/// An octahedron whose every face has its own three vertex copies, each copy
/// moved by `jitter` (a fraction of the diagonal) in a different direction.
fn jittered_soup_off(jitter: f64) -> String {
    let v = [
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
    ];
    let faces = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    let diag = 2.0 * 3f64.sqrt();
    let mut s = format!("OFF\n{} {} 0\n", 3 * faces.len(), faces.len());
    for (f, face) in faces.iter().enumerate() {
        for (k, &i) in face.iter().enumerate() {
            let dir = DVec3::new((f + k) as f64 - 4.0, (f * k) as f64 - 3.0, 1.0).normalize();
            let p = v[i] + jitter * diag * dir;
            s += &format!("{:.17e} {:.17e} {:.17e}\n", p.x, p.y, p.z);
        }
    }
    for f in 0..faces.len() {
        s += &format!("3 {} {} {}\n", 3 * f, 3 * f + 1, 3 * f + 2);
    }
    s
}

#[test]
fn copies_that_differ_by_rounding_are_welded_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "soup.off", jittered_soup_off(1e-13).as_bytes());
    let (m, report) = read_mesh_with(&path, &ReadOptions::default()).unwrap();
    assert_eq!(m.positions.len(), 6);
    assert!(closed(&m));
    assert_eq!(report.file_vertices, 24);
    assert_eq!(report.merged_within_tolerance + report.merged_identical, 18);
    assert!(report.merged_within_tolerance > 0);

    // An exact weld (tolerance 0) leaves every copy apart: the soup stays open.
    let (m, report) =
        read_mesh_with(&path, &ReadOptions::default().with_weld_tolerance(0.0)).unwrap();
    assert!(!closed(&m));
    assert_eq!(report.merged_within_tolerance, 0);

    // Copies farther apart than the tolerance stay apart.
    let path = write(dir.path(), "far.off", jittered_soup_off(1e-4).as_bytes());
    assert!(!closed(&read_mesh(&path).unwrap()));
}

#[test]
fn negative_tolerance_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "tet.off", TET_OFF.as_bytes());
    let e = read_mesh_with(&path, &ReadOptions::default().with_weld_tolerance(-1.0)).unwrap_err();
    assert!(e.to_string().contains("weld tolerance"), "{e}");
}
