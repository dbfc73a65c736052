//! glTF 2.0 (`.gltf` and `.glb`): reading through the gltf crate (the document, accessors
//! and node transforms; the buffers are loaded here, so that the crate's image decoding is
//! not built), writing by hand (one mesh, one node; positions, normals, `u32` indices).

use std::io::{self, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};

use glam::{DMat4, DVec3};
use gltf::mesh::Mode;
use mesh::TriMesh;
use serde_json::json;

use crate::{Ctx, MeshIoError, RawMesh};

/// Deepest node hierarchy followed (guards against cyclic files).
const MAX_DEPTH: usize = 512;

fn gltf_error(ctx: &Ctx, e: gltf::Error) -> MeshIoError {
    match e {
        gltf::Error::Io(io) if io.kind() == io::ErrorKind::NotFound => MeshIoError::NotFound {
            path: ctx.path.to_path_buf(),
        },
        gltf::Error::Io(io) if io.kind() == io::ErrorKind::UnexpectedEof => {
            ctx.truncated(io.to_string())
        }
        gltf::Error::Io(io) => ctx.read_error(io),
        gltf::Error::Binary(b) => ctx.malformed(format!("GLB container: {b}")),
        gltf::Error::Deserialize(j) => ctx.malformed(format!("JSON: {j}")),
        gltf::Error::Validation(errs) => ctx.malformed(format!(
            "invalid glTF: {}",
            errs.iter()
                .take(3)
                .map(|(path, err)| format!("{}: {err}", path))
                .collect::<Vec<_>>()
                .join("; ")
        )),
    }
}

/// The data of every buffer of `document`: the GLB's binary chunk, a base64 data URI, or a
/// file beside the document (its URI relative to `base`, percent-decoded), each at least as
/// long as the buffer says.
fn load_buffers(
    ctx: &Ctx,
    document: &gltf::Document,
    base: &std::path::Path,
    mut blob: Option<Vec<u8>>,
) -> Result<Vec<Vec<u8>>, MeshIoError> {
    let mut out = Vec::new();
    for buffer in document.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                ctx.malformed(format!(
                    "buffer {i} is the GLB's binary chunk, which is missing"
                ))
            })?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let (_, payload) = uri.split_once(";base64,").ok_or_else(|| {
                    ctx.malformed(format!("buffer {i}: a data URI that is not base64"))
                })?;
                crate::base64::decode(payload).ok_or_else(|| {
                    ctx.malformed(format!("buffer {i}: invalid base64 in its data URI"))
                })?
            }
            gltf::buffer::Source::Uri(uri) if uri.contains("://") => {
                return Err(ctx.malformed(format!(
                    "buffer {i} refers to {uri}: only files beside the document are read"
                )));
            }
            gltf::buffer::Source::Uri(uri) => {
                let path = base.join(percent_decode(uri));
                std::fs::read(&path).map_err(|e| {
                    ctx.malformed(format!(
                        "cannot read the buffer file it refers to ({}): {e}",
                        path.display()
                    ))
                })?
            }
        };
        if data.len() < buffer.length() {
            return Err(ctx.truncated(format!(
                "buffer {i} should hold {} bytes but only {} are present",
                buffer.length(),
                data.len()
            )));
        }
        out.push(data);
    }
    Ok(out)
}

/// A URI path with its `%XX` escapes decoded (a malformed escape is kept as it is).
fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

pub(crate) fn read(ctx: &Ctx) -> Result<RawMesh, MeshIoError> {
    let bytes = crate::read_bytes(ctx.path)?;
    let (json, blob) = if bytes.starts_with(b"glTF") {
        let glb = gltf::Glb::from_slice(&bytes).map_err(|e| gltf_error(ctx, e))?;
        (glb.json.into_owned(), glb.bin.map(|b| b.into_owned()))
    } else {
        (bytes, None)
    };
    let json = accept_extensions(ctx, json)?;
    let gltf = gltf::Gltf::from_slice(&json).map_err(|e| gltf_error(ctx, e))?;
    let base = ctx.path.parent().filter(|p| !p.as_os_str().is_empty());
    let base = base.unwrap_or(std::path::Path::new("."));
    let buffers = load_buffers(ctx, &gltf.document, base, blob)?;
    // The gltf crate validates indices and ranges, but a reader bug must never
    // crash the CLI on a hostile file: turn any panic into a "malformed" error.
    let result = catch_unwind(AssertUnwindSafe(|| collect(ctx, &gltf.document, &buffers)));
    match result {
        Ok(r) => r,
        Err(_) => Err(ctx.malformed("inconsistent accessor or buffer data")),
    }
}

/// Extensions of mesh compression, which this reader cannot decode.
const COMPRESSION: [&str; 3] = [
    "KHR_draco_mesh_compression",
    "EXT_meshopt_compression",
    "KHR_meshopt_compression",
];

/// The glTF JSON `json`, with `KHR_mesh_quantization` taken off its required extensions
/// (the gltf crate refuses a file that requires an extension it does not know, and this
/// reader decodes quantized positions itself, see [`quantized_positions`]); a file that
/// requires mesh compression is refused, naming it. JSON that does not parse is returned as
/// it is, for the gltf crate to report.
fn accept_extensions(ctx: &Ctx, json: Vec<u8>) -> Result<Vec<u8>, MeshIoError> {
    let Ok(mut doc) = serde_json::from_slice::<serde_json::Value>(&json) else {
        return Ok(json);
    };
    let Some(required) = doc
        .get_mut("extensionsRequired")
        .and_then(|r| r.as_array_mut())
    else {
        return Ok(json);
    };
    if let Some(ext) = required
        .iter()
        .filter_map(|e| e.as_str())
        .find(|e| COMPRESSION.contains(e))
    {
        return Err(ctx.unsupported(format!(
            "its meshes are compressed with {ext}, which surfmesh cannot decode: export them \
             without mesh compression"
        )));
    }
    let before = required.len();
    required.retain(|e| e.as_str() != Some("KHR_mesh_quantization"));
    if required.len() == before {
        return Ok(json);
    }
    serde_json::to_vec(&doc).map_err(|e| ctx.malformed(format!("JSON: {e}")))
}

/// The positions of an accessor of integer components (`KHR_mesh_quantization`): signed or
/// unsigned 8- or 16-bit, normalized or not, at the view's stride, as the glTF 2.0
/// specification maps them (3.11: a normalized signed value is `max(c / (2^(b-1) - 1), -1)`).
fn quantized_positions(
    ctx: &Ctx,
    accessor: &gltf::Accessor,
    buffers: &[Vec<u8>],
    what: &str,
) -> Result<Vec<[f64; 3]>, MeshIoError> {
    use gltf::accessor::{DataType, Dimensions};
    if accessor.dimensions() != Dimensions::Vec3 || accessor.sparse().is_some() {
        return Err(ctx.unsupported(format!(
            "{what}: POSITION is not a plain VEC3 accessor (sparse or another type)"
        )));
    }
    let Some(view) = accessor.view() else {
        return Err(ctx.unsupported(format!("{what}: POSITION has no buffer view")));
    };
    let (size, decode): (usize, fn(&[u8]) -> f64) =
        match (accessor.data_type(), accessor.normalized()) {
            (DataType::I8, true) => (1, |b| (f64::from(b[0] as i8) / 127.0).max(-1.0)),
            (DataType::I8, false) => (1, |b| f64::from(b[0] as i8)),
            (DataType::U8, true) => (1, |b| f64::from(b[0]) / 255.0),
            (DataType::U8, false) => (1, |b| f64::from(b[0])),
            (DataType::I16, true) => (2, |b| {
                (f64::from(i16::from_le_bytes([b[0], b[1]])) / 32767.0).max(-1.0)
            }),
            (DataType::I16, false) => (2, |b| f64::from(i16::from_le_bytes([b[0], b[1]]))),
            (DataType::U16, true) => (2, |b| f64::from(u16::from_le_bytes([b[0], b[1]])) / 65535.0),
            (DataType::U16, false) => (2, |b| f64::from(u16::from_le_bytes([b[0], b[1]]))),
            (t, _) => {
                return Err(ctx.unsupported(format!("{what}: POSITION components of type {t:?}")));
            }
        };
    let data = buffers
        .get(view.buffer().index())
        .map(|d| &d[..])
        .unwrap_or(&[]);
    let stride = view.stride().unwrap_or(3 * size);
    let start = view.offset() + accessor.offset();
    let end = (view.offset() + view.length()).min(data.len());
    let mut out = Vec::with_capacity(accessor.count());
    for i in 0..accessor.count() {
        let at = start + i * stride;
        if at + 3 * size > end {
            return Err(ctx.truncated(format!(
                "{what}: POSITION element {i} lies past the end of its buffer view"
            )));
        }
        out.push([0, 1, 2].map(|k| decode(&data[at + k * size..])));
    }
    Ok(out)
}

fn collect(ctx: &Ctx, doc: &gltf::Document, buffers: &[Vec<u8>]) -> Result<RawMesh, MeshIoError> {
    let mut out = RawMesh::new(Vec::new(), Vec::new());
    let scenes: Vec<gltf::Scene> = match doc.default_scene() {
        Some(s) => vec![s],
        None => doc.scenes().collect(),
    };
    if scenes.is_empty() {
        // No scene at all: take every mesh as it is.
        for mesh in doc.meshes() {
            add_mesh(ctx, &mesh, DMat4::IDENTITY, buffers, &mut out)?;
        }
    } else {
        for scene in &scenes {
            for node in scene.nodes() {
                add_node(ctx, &node, DMat4::IDENTITY, buffers, &mut out, 0)?;
            }
        }
    }
    Ok(out)
}

fn add_node(
    ctx: &Ctx,
    node: &gltf::Node,
    parent: DMat4,
    buffers: &[Vec<u8>],
    out: &mut RawMesh,
    depth: usize,
) -> Result<(), MeshIoError> {
    if depth > MAX_DEPTH {
        return Err(ctx.malformed(format!("node hierarchy deeper than {MAX_DEPTH} (cyclic?)")));
    }
    let local = node.transform().matrix().map(|c| c.map(f64::from));
    let world = parent * DMat4::from_cols_array_2d(&local);
    if let Some(mesh) = node.mesh() {
        add_mesh(ctx, &mesh, world, buffers, out)?;
    }
    for child in node.children() {
        add_node(ctx, &child, world, buffers, out, depth + 1)?;
    }
    Ok(())
}

fn add_mesh(
    ctx: &Ctx,
    mesh: &gltf::Mesh,
    world: DMat4,
    buffers: &[Vec<u8>],
    out: &mut RawMesh,
) -> Result<(), MeshIoError> {
    // A mirroring transform flips the winding (glTF 2.0 spec, 3.7.4).
    let flip = world.determinant() < 0.0;
    let name = mesh
        .name()
        .map(|n| format!("mesh {:?}", n))
        .unwrap_or_else(|| format!("mesh {}", mesh.index()));
    for prim in mesh.primitives() {
        let mode = prim.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            return Err(ctx.unsupported(format!(
                "{name}, primitive {}: mode {mode:?} is not made of triangles \
                 (only TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN primitives can be read)",
                prim.index()
            )));
        }
        let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d[..]));
        let what = format!("{name}, primitive {}", prim.index());
        let positions: Vec<[f64; 3]> = match prim.get(&gltf::Semantic::Positions) {
            None => return Err(ctx.malformed(format!("{what}: no POSITION attribute"))),
            Some(a) if a.data_type() != gltf::accessor::DataType::F32 => {
                quantized_positions(ctx, &a, buffers, &what)?
            }
            Some(_) => match reader.read_positions() {
                Some(p) => p.map(|p| p.map(f64::from)).collect(),
                None => return Err(ctx.malformed(format!("{what}: no POSITION data"))),
            },
        };
        let base = out.positions.len();
        out.positions.extend(
            positions
                .iter()
                .map(|p| world.transform_point3(DVec3::from_array(*p))),
        );
        let n = out.positions.len() - base;
        let indices: Vec<u32> = match reader.read_indices() {
            Some(ix) => ix.into_u32().collect(),
            None => (0..n as u32).collect(),
        };
        let mut tris: Vec<[u32; 3]> = Vec::new();
        match mode {
            Mode::Triangles => {
                tris.extend(indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
            }
            Mode::TriangleStrip => {
                for k in 2..indices.len() {
                    let (a, b, c) = (indices[k - 2], indices[k - 1], indices[k]);
                    tris.push(if k % 2 == 0 { [a, b, c] } else { [b, a, c] });
                }
            }
            _ => {
                for k in 2..indices.len() {
                    tris.push([indices[0], indices[k - 1], indices[k]]);
                }
            }
        }
        let face0 = out.triangles.len();
        for (f, t) in tris.iter().enumerate() {
            if let Some(&bad) = t.iter().find(|&&i| i as usize >= n) {
                return Err(ctx.bad_index(
                    face0 + f,
                    bad.into(),
                    n,
                    Some(format!("{name}, primitive {}", prim.index())),
                ));
            }
            let t = t.map(|i| (base + i as usize) as u32);
            out.triangles
                .push(if flip { [t[0], t[2], t[1]] } else { t });
        }
    }
    Ok(())
}

/// The JSON document and the binary buffer of a one-mesh glTF.
fn build(mesh: &TriMesh) -> (serde_json::Value, Vec<u8>) {
    let normals = crate::unit_normals(mesh);
    let nv = mesh.positions.len();
    let nf = mesh.triangles.len();
    let mut bin = Vec::with_capacity(24 * nv + 12 * nf);
    let mut min = [f32::INFINITY; 3];
    let mut max = [f32::NEG_INFINITY; 3];
    for p in &mesh.positions {
        for k in 0..3 {
            let c = p[k] as f32;
            min[k] = min[k].min(c);
            max[k] = max[k].max(c);
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for n in &normals {
        for c in n.to_array() {
            bin.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
    for t in &mesh.triangles {
        for &v in t {
            bin.extend_from_slice(&v.to_le_bytes());
        }
    }
    let buffer = json!({ "byteLength": bin.len() });
    let doc = json!({
        "asset": { "version": "2.0", "generator": "surfmesh" },
        "scene": 0,
        "scenes": [ { "nodes": [0] } ],
        "nodes": [ { "mesh": 0, "name": "surfmesh" } ],
        "meshes": [ { "name": "surfmesh", "primitives": [ {
            "attributes": { "POSITION": 0, "NORMAL": 1 },
            "indices": 2,
            "mode": 4
        } ] } ],
        "buffers": [ buffer ],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 12 * nv, "target": 34962 },
            { "buffer": 0, "byteOffset": 12 * nv, "byteLength": 12 * nv, "target": 34962 },
            { "buffer": 0, "byteOffset": 24 * nv, "byteLength": 12 * nf, "target": 34963 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": nv, "type": "VEC3",
              "min": min, "max": max },
            { "bufferView": 1, "componentType": 5126, "count": nv, "type": "VEC3" },
            { "bufferView": 2, "componentType": 5125, "count": 3 * nf, "type": "SCALAR" }
        ]
    });
    (doc, bin)
}

/// `.gltf`: JSON with the buffer embedded as a base64 data URI (one self-contained file).
pub(crate) fn write_gltf(w: &mut dyn Write, mesh: &TriMesh) -> io::Result<()> {
    let (mut doc, bin) = build(mesh);
    doc["buffers"][0]["uri"] = json!(format!(
        "data:application/octet-stream;base64,{}",
        crate::base64::encode(&bin)
    ));
    serde_json::to_writer(&mut *w, &doc).map_err(io::Error::other)?;
    w.write_all(b"\n")
}

/// `.glb`: binary container with a JSON chunk and a BIN chunk.
pub(crate) fn write_glb(w: &mut dyn Write, mesh: &TriMesh) -> io::Result<()> {
    let (doc, mut bin) = build(mesh);
    let mut json = serde_json::to_vec(&doc).map_err(io::Error::other)?;
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let total = u32::try_from(total).map_err(|_| io::Error::other("mesh too large for GLB"))?;
    w.write_all(b"glTF")?;
    w.write_all(&2u32.to_le_bytes())?;
    w.write_all(&total.to_le_bytes())?;
    w.write_all(&(json.len() as u32).to_le_bytes())?;
    w.write_all(b"JSON")?;
    w.write_all(&json)?;
    w.write_all(&(bin.len() as u32).to_le_bytes())?;
    w.write_all(b"BIN\0")?;
    w.write_all(&bin)
}
