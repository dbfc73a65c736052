//! Stanford PLY: reading via ply-rs-bw (ASCII, binary little and big endian),
//! writing binary little endian by hand (a fixed, simple layout).

use std::io::{self, BufReader, ErrorKind, Write};

use glam::DVec3;
use mesh::TriMesh;
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{Property, PropertyAccess, PropertyAccessResult};

use crate::{Ctx, MeshIoError, RawMesh};

#[derive(Default)]
struct PlyVertex {
    xyz: [Option<f64>; 3],
}

fn scalar(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(v) => v.into(),
        Property::UChar(v) => v.into(),
        Property::Short(v) => v.into(),
        Property::UShort(v) => v.into(),
        Property::Int(v) => v.into(),
        Property::UInt(v) => v.into(),
        Property::Float(v) => v.into(),
        Property::Double(v) => v,
        _ => return None,
    })
}

fn int_list(p: Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListChar(v) => v.into_iter().map(i64::from).collect(),
        Property::ListUChar(v) => v.into_iter().map(i64::from).collect(),
        Property::ListShort(v) => v.into_iter().map(i64::from).collect(),
        Property::ListUShort(v) => v.into_iter().map(i64::from).collect(),
        Property::ListInt(v) => v.into_iter().map(i64::from).collect(),
        Property::ListUInt(v) => v.into_iter().map(i64::from).collect(),
        _ => return None,
    })
}

impl PropertyAccess for PlyVertex {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        let k = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return PropertyAccessResult::Ignored,
        };
        match scalar(&property) {
            Some(v) => {
                self.xyz[k] = Some(v);
                PropertyAccessResult::Set
            }
            None => PropertyAccessResult::UnsupportedType,
        }
    }
}

#[derive(Default)]
struct PlyFace {
    indices: Option<Vec<i64>>,
}

impl PropertyAccess for PlyFace {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        if name != "vertex_indices" && name != "vertex_index" {
            return PropertyAccessResult::Ignored;
        }
        match int_list(property) {
            Some(v) => {
                self.indices = Some(v);
                PropertyAccessResult::Set
            }
            None => PropertyAccessResult::UnsupportedType,
        }
    }
}

/// Elements other than vertex and face are read and dropped.
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

pub(crate) fn read(ctx: &Ctx, bytes: &[u8]) -> Result<RawMesh, MeshIoError> {
    if !bytes.starts_with(b"ply") {
        return Err(ctx.malformed("the file does not start with \"ply\""));
    }
    let map_err = |e: ply_rs_bw::parser::ParseError, what: &str| {
        let msg = format!("{what}: {e}");
        if e.kind() == ErrorKind::UnexpectedEof {
            ctx.truncated(msg)
        } else {
            ctx.malformed(msg)
        }
    };
    let mut reader = Reader::new(BufReader::new(bytes));
    let vparser = Parser::<PlyVertex>::new();
    let header = vparser
        .read_header(&mut reader)
        .map_err(|e| map_err(e, "header"))?;
    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    let mut saw_vertex = false;
    for (name, def) in &header.elements {
        match name.as_str() {
            "vertex" => {
                saw_vertex = true;
                for axis in ["x", "y", "z"] {
                    if !def.properties.contains_key(axis) {
                        return Err(
                            ctx.malformed(format!("the vertex element has no property {axis}"))
                        );
                    }
                }
                vertices = vparser
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(|e| map_err(e, &format!("reading {} vertices", def.count)))?;
            }
            "face" => {
                if !def.properties.contains_key("vertex_indices")
                    && !def.properties.contains_key("vertex_index")
                {
                    return Err(ctx.malformed(
                        "the face element has no vertex_indices (or vertex_index) list",
                    ));
                }
                faces = Parser::<PlyFace>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(|e| map_err(e, &format!("reading {} faces", def.count)))?;
            }
            _ => {
                Parser::<Skip>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(|e| map_err(e, &format!("reading element {name:?}")))?;
            }
        }
    }
    if !saw_vertex {
        return Err(ctx.malformed("no vertex element in the header"));
    }
    let positions: Vec<DVec3> = vertices
        .iter()
        .map(|v| {
            let [x, y, z] = v.xyz.map(|c| c.unwrap_or(f64::NAN));
            DVec3::new(x, y, z)
        })
        .collect();
    let mut triangles = Vec::with_capacity(faces.len());
    for (f, face) in faces.iter().enumerate() {
        let indices = face.indices.as_deref().unwrap_or(&[]);
        ctx.push_polygon(&mut triangles, f, indices, &positions, || None)?;
    }
    Ok(RawMesh::new(positions, triangles))
}

pub(crate) fn write(w: &mut dyn Write, mesh: &TriMesh) -> io::Result<()> {
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment written by surfmesh\n\
         element vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.triangles.len()
    )?;
    let mut buf = Vec::with_capacity(24 * mesh.positions.len());
    for p in &mesh.positions {
        for c in p.to_array() {
            buf.extend_from_slice(&c.to_le_bytes());
        }
    }
    w.write_all(&buf)?;
    buf.clear();
    for t in &mesh.triangles {
        buf.push(3u8);
        for &v in t {
            buf.extend_from_slice(&(v as i32).to_le_bytes());
        }
    }
    w.write_all(&buf)
}
