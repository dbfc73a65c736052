//! Round trips through every format, glTF scene handling, and the error cases.

use std::path::{Path, PathBuf};

use glam::DVec3;
use mesh::TriMesh;
use meshio::{read_mesh, write_mesh, Format, MeshIoError};

fn shared_meshes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/meshes")
}

/// A closed, outward-oriented octahedron with coordinates that are not round in binary.
fn octahedron() -> TriMesh {
    let s = 0.1;
    let c = DVec3::new(1.0 / 3.0, -2.0 / 7.0, 0.3);
    let p = [
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
    ]
    .map(|d| c + s * d * DVec3::new(1.0, 1.1, 1.3));
    let t = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    TriMesh::new(p.to_vec(), t)
}

fn assert_closed_outward(m: &TriMesh) {
    let topo = m.topology();
    assert!(topo.closed, "{topo:?}");
    assert!(topo.edge_manifold && topo.vertex_manifold, "{topo:?}");
    assert!(topo.consistently_oriented, "{topo:?}");
    assert!(m.signed_volume() > 0.0, "volume {}", m.signed_volume());
}

#[test]
fn round_trip_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = octahedron();
    assert_closed_outward(&mesh);
    for format in Format::ALL {
        for ext in [
            format.extension().to_string(),
            format.extension().to_uppercase(),
        ] {
            let path = dir.path().join(format!("oct.{ext}"));
            write_mesh(&path, &mesh).unwrap();
            let back = read_mesh(&path).unwrap_or_else(|e| panic!("{format}: {e}"));
            // Same triangles in the same order with the same corners in the same
            // cyclic order (the vertex numbering may differ: tobj numbers by first use).
            assert_eq!(back.triangles.len(), mesh.triangles.len(), "{format}");
            assert_eq!(back.positions.len(), mesh.positions.len(), "{format}");
            let exact = matches!(format, Format::Obj | Format::Ply | Format::Off);
            for f in 0..mesh.triangles.len() {
                let (a, b) = (back.triangle_positions(f), mesh.triangle_positions(f));
                for k in 0..3 {
                    if exact {
                        assert_eq!(a[k], b[k], "{format} must round-trip f64 exactly");
                    } else {
                        assert!(
                            (a[k] - b[k]).length() < 1e-7,
                            "{format}: {} vs {}",
                            a[k],
                            b[k]
                        );
                    }
                }
            }
            assert_closed_outward(&back);
        }
    }
    // No temporary file is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn glb_round_trip_keeps_normals_and_layout() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.glb");
    let mesh = octahedron();
    write_mesh(&path, &mesh).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    assert_eq!(
        u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize,
        bytes.len()
    );
    // The gltf crate itself validates our file and finds the normals we wrote (in the GLB's
    // binary chunk, the only buffer).
    let glb = gltf::Gltf::from_slice(&bytes).unwrap();
    let blob = glb.blob.clone().unwrap();
    let prim = glb.meshes().next().unwrap().primitives().next().unwrap();
    let reader = prim.reader(|b| (b.index() == 0).then_some(&blob[..]));
    let normals: Vec<[f32; 3]> = reader.read_normals().unwrap().collect();
    assert_eq!(normals.len(), 6);
    let c = DVec3::new(1.0 / 3.0, -2.0 / 7.0, 0.3);
    for (n, p) in normals.iter().zip(&mesh.positions) {
        let n = DVec3::new(n[0].into(), n[1].into(), n[2].into());
        assert!((n.length() - 1.0).abs() < 1e-5);
        assert!(n.dot(*p - c) > 0.0, "normal {n} must point outward");
    }
    let back = read_mesh(&path).unwrap();
    assert_eq!(back.triangles, mesh.triangles);
}

/// A glTF file written by hand: one tetrahedron mesh used by two nodes, the second a
/// child of a translated parent, with a mirroring scale (which must flip the winding).
#[test]
fn gltf_nodes_with_transforms() {
    let pos: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let idx: [u16; 12] = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
    let mut bin = Vec::new();
    for p in pos {
        for c in p {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in idx {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let uri = format!("data:application/octet-stream;base64,{}", b64(&bin));
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"mesh": 0, "translation": [10.0, 0.0, 0.0]},
            {"translation": [0.0, 5.0, 0.0], "children": [2]},
            {"mesh": 0, "scale": [-2.0, 2.0, 2.0]}
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": bin.len(), "uri": uri}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 24}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 1.0]},
            {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}
        ]
    });
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("two.gltf");
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    let m = read_mesh(&path).unwrap();
    assert_eq!(m.positions.len(), 8);
    assert_eq!(m.triangles.len(), 8);
    let has = |p: DVec3| m.positions.iter().any(|q| (*q - p).length() < 1e-12);
    // First instance: translated by (10, 0, 0).
    assert!(has(DVec3::new(10.0, 0.0, 0.0)) && has(DVec3::new(11.0, 0.0, 0.0)));
    // Second: scaled by (-2, 2, 2), then moved by the parent's (0, 5, 0).
    assert!(has(DVec3::new(0.0, 5.0, 0.0)) && has(DVec3::new(-2.0, 5.0, 0.0)));
    assert!(has(DVec3::new(0.0, 7.0, 0.0)) && has(DVec3::new(0.0, 5.0, 2.0)));
    let topo = m.topology();
    assert_eq!(topo.components, 2);
    assert!(topo.closed && topo.consistently_oriented, "{topo:?}");
    // Both tetrahedra stay outward despite the mirror: 1/6 + 8/6.
    assert!(
        (m.signed_volume() - 9.0 / 6.0).abs() < 1e-9,
        "{}",
        m.signed_volume()
    );
}

fn b64(data: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

#[test]
fn gltf_line_primitive_is_rejected_clearly() {
    let bin: Vec<u8> = [[0f32, 0.0, 0.0], [1.0, 0.0, 0.0]]
        .iter()
        .flat_map(|p| p.iter().flat_map(|c| c.to_le_bytes()))
        .collect();
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 1}]}],
        "buffers": [{"byteLength": 24, "uri": format!("data:application/octet-stream;base64,{}", b64(&bin))}],
        "bufferViews": [{"buffer": 0, "byteLength": 24}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 2, "type": "VEC3",
                       "min": [0.0, 0.0, 0.0], "max": [1.0, 0.0, 0.0]}]
    });
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lines.gltf");
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    let e = read_mesh(&path).unwrap_err();
    assert!(matches!(e, MeshIoError::Unsupported { .. }), "{e}");
    assert!(e.to_string().contains("Lines"), "{e}");
}

#[test]
fn spot_loads_as_one_closed_piece() {
    let m = read_mesh(&shared_meshes().join("spot.obj")).unwrap();
    assert_eq!(m.positions.len(), 2930);
    assert_eq!(m.triangles.len(), 5856);
    let topo = m.topology();
    assert_eq!(topo.components, 1);
    assert!(
        topo.closed && topo.edge_manifold && topo.vertex_manifold,
        "{topo:?}"
    );
    assert_eq!(topo.genus, Some(0));
}

#[test]
fn obj_objects_are_concatenated_and_polygons_triangulated() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("two.obj");
    // A square pyramid: the base is one quad in object "base", the sides are in "sides",
    // with texture coordinates that would split vertices in a single-index loader.
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\nvt 0 0\nvt 1 1\n\
                o base\nf 1/1 4/2 3/1 2/2\n\
                o sides\nf 1/2 2/1 5/1\nf 2/2 3/1 5/2\nf 3/1 4/1 5/1\nf -2/2 -5/1 -1/1\n";
    std::fs::write(&path, text).unwrap();
    let m = read_mesh(&path).unwrap();
    assert_eq!(m.positions.len(), 5);
    assert_eq!(m.triangles.len(), 6);
    assert_closed_outward(&m);
}

fn read_err(name: &str, content: &[u8]) -> (MeshIoError, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, content).unwrap();
    let e = read_mesh(&path).expect_err(name);
    let msg = e.to_string();
    assert!(msg.contains(name), "the message names the file: {msg}");
    assert!(!msg.contains('\n'), "one line: {msg}");
    (e, msg)
}

#[test]
fn truncated_binary_stl_and_ply() {
    let dir = tempfile::tempdir().unwrap();
    for ext in ["stl", "ply", "glb"] {
        let full = dir.path().join(format!("full.{ext}"));
        write_mesh(&full, &octahedron()).unwrap();
        let bytes = std::fs::read(&full).unwrap();
        let cut = &bytes[..bytes.len() - 30];
        let (e, msg) = read_err(&format!("cut.{ext}"), cut);
        assert!(
            matches!(
                e,
                MeshIoError::Truncated { .. } | MeshIoError::Malformed { .. }
            ),
            "{msg}"
        );
        if ext != "glb" {
            assert!(matches!(e, MeshIoError::Truncated { .. }), "{msg}");
        }
    }
    let (_, msg) = read_err("hdr.stl", &[0u8; 40]);
    assert!(msg.contains("truncated"), "{msg}");
}

#[test]
fn binary_stl_with_solid_header_is_binary() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("a.stl");
    write_mesh(&full, &octahedron()).unwrap();
    let mut bytes = std::fs::read(&full).unwrap();
    bytes[..10].copy_from_slice(b"solid part");
    std::fs::write(&full, &bytes).unwrap();
    assert_eq!(read_mesh(&full).unwrap().triangles.len(), 8);
}

#[test]
fn ascii_stl_ply_and_big_endian_ply() {
    let dir = tempfile::tempdir().unwrap();
    let stl = "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\n\
               facet normal 0 0 1\n outer loop\n vertex 1 0 0\n vertex 1 1 0\n vertex 0 1 0\n endloop\n endfacet\nendsolid t\n";
    let p = dir.path().join("a.stl");
    std::fs::write(&p, stl).unwrap();
    let m = read_mesh(&p).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (4, 2));

    let ply = "ply\nformat ascii 1.0\ncomment x\nelement vertex 4\nproperty float x\nproperty float y\n\
               property float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\n\
               end_header\n0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0 4\n4 0 1 2 3\n";
    let p = dir.path().join("a.ply");
    std::fs::write(&p, ply).unwrap();
    let m = read_mesh(&p).unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);

    let mut be = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\n\
                   property double y\nproperty double z\nelement face 1\n\
                   property list uchar uint vertex_index\nend_header\n"
        .to_vec();
    for c in [0.0f64, 0.0, 0.0, 2.5, 0.0, 0.0, 0.0, 1.0, 0.0] {
        be.extend_from_slice(&c.to_be_bytes());
    }
    be.push(3);
    for i in [0u32, 1, 2] {
        be.extend_from_slice(&i.to_be_bytes());
    }
    let p = dir.path().join("be.ply");
    std::fs::write(&p, &be).unwrap();
    let m = read_mesh(&p).unwrap();
    assert_eq!(m.positions[1], DVec3::new(2.5, 0.0, 0.0));
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
}

#[test]
fn bad_inputs_get_clear_errors() {
    // Missing file.
    let e = read_mesh(Path::new("/nonexistent/dir/x.obj")).unwrap_err();
    assert!(matches!(e, MeshIoError::NotFound { .. }), "{e}");
    // Unknown extension.
    let (e, msg) = read_err("m.fbx", b"whatever");
    assert!(matches!(e, MeshIoError::UnknownExtension { .. }));
    assert!(msg.contains(".obj") && msg.contains(".glb"), "{msg}");
    // Face indexing a missing vertex, with its line.
    let (e, msg) = read_err("idx.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
    assert!(matches!(e, MeshIoError::IndexOutOfRange { .. }), "{msg}");
    assert!(msg.contains("line 5"), "{msg}");
    let (e, msg) = read_err("idx.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
    assert!(matches!(e, MeshIoError::IndexOutOfRange { .. }), "{msg}");
    assert!(msg.contains("line 6"), "{msg}");
    // NaN / inf coordinates.
    let (e, msg) = read_err("nan.obj", b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    assert!(matches!(e, MeshIoError::NonFinite { .. }), "{msg}");
    assert!(msg.contains("line 2"), "{msg}");
    let (e, msg) = read_err("inf.off", b"OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n");
    assert!(matches!(e, MeshIoError::NonFinite { .. }), "{msg}");
    assert!(msg.contains("line 4"), "{msg}");
    // Empty meshes.
    let (e, _) = read_err("empty.obj", b"");
    assert!(matches!(e, MeshIoError::Empty { .. }));
    let (e, msg) = read_err("points.obj", b"v 0 0 0\nv 1 0 0\n");
    assert!(matches!(e, MeshIoError::Empty { vertices: 2, .. }), "{msg}");
    // Malformed text.
    let (e, msg) = read_err("bad.obj", b"v 0 0 0\nv 1 x 0\n");
    assert!(matches!(e, MeshIoError::Malformed { .. }), "{msg}");
    assert!(msg.contains("line 2"), "{msg}");
    let (e, msg) = read_err("bad.off", b"OFF\n3 1 0\n0 0 0\n1 0\n");
    assert!(matches!(e, MeshIoError::Malformed { .. }), "{msg}");
    let (e, _) = read_err("short.off", b"OFF\n3 1 0\n0 0 0\n");
    assert!(matches!(e, MeshIoError::Truncated { .. }));
    let (e, _) = read_err("bad.ply", b"not a ply");
    assert!(matches!(e, MeshIoError::Malformed { .. }));
    let (e, msg) = read_err("bad.gltf", b"{\"asset\": ");
    assert!(matches!(e, MeshIoError::Malformed { .. }), "{msg}");
    let (e, msg) = read_err("bad.glb", b"glTF\x02\x00\x00\x00");
    assert!(
        matches!(
            e,
            MeshIoError::Malformed { .. } | MeshIoError::Truncated { .. }
        ),
        "{msg}"
    );
    let (e, msg) = read_err(
        "cut.stl",
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n",
    );
    assert!(matches!(e, MeshIoError::Truncated { .. }), "{msg}");
    // A binary file with an .obj name.
    let (e, msg) = read_err("binary.obj", &[0xff, 0xfe, 0x00, 0x81, 0x0a, 0xc3]);
    assert!(matches!(e, MeshIoError::Malformed { .. }), "{msg}");
}

#[test]
fn failed_writes_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let e = write_mesh(&dir.path().join("x.fbx"), &octahedron()).unwrap_err();
    assert!(matches!(e, MeshIoError::UnknownExtension { .. }));
    let e = write_mesh(&dir.path().join("no/such/dir/x.obj"), &octahedron()).unwrap_err();
    assert!(matches!(e, MeshIoError::Write { .. }), "{e}");
    let e = write_mesh(&dir.path().join("e.obj"), &TriMesh::default()).unwrap_err();
    assert!(matches!(e, MeshIoError::Write { .. }), "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    // An existing file is replaced whole.
    let p = dir.path().join("m.off");
    std::fs::write(&p, "old content").unwrap();
    write_mesh(&p, &octahedron()).unwrap();
    assert_eq!(
        read_mesh(&p).unwrap(),
        octahedron(),
        "OFF keeps the vertex order"
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn gltf_with_external_bin() {
    let dir = tempfile::tempdir().unwrap();
    let pos: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let idx: [u32; 12] = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
    let mut bin: Vec<u8> = pos.iter().flatten().flat_map(|c| c.to_le_bytes()).collect();
    bin.extend(idx.iter().flat_map(|i| i.to_le_bytes()));
    // A file name with a space, percent-encoded in the URI as glTF requires.
    let bin_path = dir.path().join("tet one.bin");
    std::fs::write(&bin_path, &bin).unwrap();
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": bin.len(), "uri": "tet%20one.bin"}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 1.0]},
            {"bufferView": 1, "componentType": 5125, "count": 12, "type": "SCALAR"}
        ]
    });
    let path = dir.path().join("tet.gltf");
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    let m = read_mesh(&path).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (4, 4));
    assert_closed_outward(&m);
    // A buffer file shorter than its byteLength is a truncated input.
    std::fs::write(&bin_path, &bin[..40]).unwrap();
    let e = read_mesh(&path).unwrap_err();
    assert!(matches!(e, MeshIoError::Truncated { .. }), "{e}");
    std::fs::remove_file(&bin_path).unwrap();
    let e = read_mesh(&path).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, MeshIoError::Malformed { .. }), "{msg}");
    assert!(
        msg.contains("tet one.bin") && msg.contains("tet.gltf"),
        "{msg}"
    );
}

/// A tetrahedron as glTF whose positions are `component_type` components (normalized or
/// not) at `scale` of the unit tetrahedron, with a stride of 8 bytes, requiring `required`.
fn quantized_tet(
    component_type: u32,
    normalized: bool,
    scale: f64,
    required: &str,
) -> serde_json::Value {
    let size = if component_type <= 5121 { 1 } else { 2 };
    let mut bin = Vec::new();
    for p in [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ] {
        let mut elem = vec![0u8; 8];
        for (k, c) in p.iter().enumerate() {
            let v = (c * scale) as i64;
            elem[k * size..(k + 1) * size].copy_from_slice(&v.to_le_bytes()[..size]);
        }
        bin.extend(elem);
    }
    let idx: [u16; 12] = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
    bin.extend(idx.iter().flat_map(|i| i.to_le_bytes()));
    serde_json::json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": [required],
        "extensionsRequired": [required],
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": bin.len(),
                     "uri": format!("data:application/octet-stream;base64,{}", b64(&bin))}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 32, "byteStride": 8},
            {"buffer": 0, "byteOffset": 32, "byteLength": 24}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": component_type, "normalized": normalized,
             "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [scale, scale, scale]},
            {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}
        ]
    })
}

#[test]
fn gltf_with_quantized_positions() {
    // KHR_mesh_quantization, as gltfpack writes game assets: normalized shorts and bytes
    // map to [-1, 1] and [0, 1], integers are taken as they are.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tet.gltf");
    for (ty, normalized, scale, unit) in [
        (5122, true, 32767.0, 1.0),
        (5123, true, 65535.0, 1.0),
        (5121, true, 255.0, 1.0),
        (5120, false, 100.0, 100.0),
    ] {
        let json = quantized_tet(ty, normalized, scale, "KHR_mesh_quantization");
        std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
        let m = read_mesh(&path).unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (4, 4), "type {ty}");
        assert_eq!(m.positions[3], DVec3::new(0.0, 0.0, unit), "type {ty}");
        assert_closed_outward(&m);
    }
    // Compressed meshes are refused by name.
    let json = quantized_tet(5122, true, 32767.0, "KHR_draco_mesh_compression");
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    let e = read_mesh(&path).unwrap_err();
    assert!(matches!(e, MeshIoError::Unsupported { .. }), "{e}");
    assert!(e.to_string().contains("KHR_draco_mesh_compression"), "{e}");
}
