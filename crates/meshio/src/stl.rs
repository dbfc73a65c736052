//! STL, ASCII and binary, read and written by hand.
//!
//! Binary detection does not trust the `solid` keyword (many binary exporters put
//! "solid" in the 80-byte header): a file whose size is exactly `84 + 50 n` for the
//! `n` in its header is binary; otherwise a file starting with `solid` is ASCII.

use std::io::{self, Write};

use glam::DVec3;
use mesh::TriMesh;

use crate::{Ctx, MeshIoError, RawMesh};

pub(crate) fn read(ctx: &Ctx, bytes: &[u8]) -> Result<RawMesh, MeshIoError> {
    let len = bytes.len() as u64;
    let count = (len >= 84).then(|| {
        u64::from(u32::from_le_bytes([
            bytes[80], bytes[81], bytes[82], bytes[83],
        ]))
    });
    let exact_binary = count.is_some_and(|n| 84 + 50 * n == len);
    let looks_ascii = {
        let head = &bytes[..bytes.len().min(512)];
        let start = head
            .iter()
            .position(|b| !b.is_ascii_whitespace())
            .unwrap_or(head.len());
        head[start..].starts_with(b"solid")
            && !head.iter().any(|&b| b < 0x20 && !b.is_ascii_whitespace())
    };
    if exact_binary || !looks_ascii {
        read_binary(ctx, bytes)
    } else {
        read_ascii(ctx, bytes)
    }
}

fn read_binary(ctx: &Ctx, bytes: &[u8]) -> Result<RawMesh, MeshIoError> {
    if bytes.len() < 84 {
        return Err(ctx.truncated(format!(
            "{} bytes; a binary STL file has an 84-byte header (and an ASCII one starts with \"solid\")",
            bytes.len()
        )));
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    let need = 84 + 50 * n as u64;
    if (bytes.len() as u64) < need {
        let complete = (bytes.len() - 84) / 50;
        return Err(ctx.truncated(format!(
            "the header announces {n} triangles ({need} bytes) but the file has {} bytes \
             (triangle {complete} is cut at byte offset {})",
            bytes.len(),
            84 + 50 * complete
        )));
    }
    let f = |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    let mut positions = Vec::with_capacity(3 * n);
    let mut triangles = Vec::with_capacity(n);
    for t in 0..n {
        let base = 84 + 50 * t;
        for k in 0..3 {
            let o = base + 12 + 12 * k;
            positions.push(DVec3::new(f(o).into(), f(o + 4).into(), f(o + 8).into()));
        }
        let v = (3 * t) as u32;
        triangles.push([v, v + 1, v + 2]);
    }
    let mut raw = RawMesh::new(positions, triangles);
    raw.vertex_locations = Some(Box::new(|i| {
        Some(format!(
            "triangle {}, byte offset {}",
            i / 3,
            84 + 50 * (i / 3) + 12 + 12 * (i % 3)
        ))
    }));
    Ok(raw)
}

fn read_ascii(ctx: &Ctx, bytes: &[u8]) -> Result<RawMesh, MeshIoError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| ctx.malformed(format!("invalid UTF-8 at byte {}", e.valid_up_to())))?;
    let mut positions: Vec<DVec3> = Vec::new();
    let mut vertex_lines: Vec<usize> = Vec::new();
    let mut triangles = Vec::new();
    // Parser state: inside a solid? inside a loop (and its vertices so far)?
    let mut in_solid = false;
    let mut in_facet = false;
    let mut loop_vertices: Option<Vec<u32>> = None;
    let mut saw_endsolid = false;
    let mut facet_no = 0usize;
    let mut last_line = 0;
    for (i, line) in text.lines().enumerate() {
        let ln = i + 1;
        last_line = ln;
        let mut words = line.split_whitespace();
        let Some(kw) = words.next() else { continue };
        let bad = |what: &str| ctx.malformed(format!("line {ln}: {what}"));
        match kw.to_ascii_lowercase().as_str() {
            "solid" if !in_solid => {
                in_solid = true;
                saw_endsolid = false;
            }
            "endsolid" if in_solid && !in_facet => {
                in_solid = false;
                saw_endsolid = true;
            }
            "facet" if in_solid && !in_facet => in_facet = true,
            "outer" if in_facet && loop_vertices.is_none() => loop_vertices = Some(Vec::new()),
            "vertex" => {
                let Some(lv) = loop_vertices.as_mut() else {
                    return Err(bad("\"vertex\" outside an \"outer loop\""));
                };
                let c: Vec<f64> = words
                    .take(3)
                    .map(|w| w.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| bad(&format!("not a number in {:?}", line.trim())))?;
                if c.len() != 3 {
                    return Err(bad("a vertex needs 3 coordinates"));
                }
                lv.push(positions.len() as u32);
                positions.push(DVec3::new(c[0], c[1], c[2]));
                vertex_lines.push(ln);
            }
            "endloop" if loop_vertices.is_some() => {
                let lv = loop_vertices.take().unwrap_or_default();
                if lv.len() < 3 {
                    return Err(bad(&format!(
                        "facet {facet_no} has {} vertices, expected 3",
                        lv.len()
                    )));
                }
                for k in 1..lv.len() - 1 {
                    triangles.push([lv[0], lv[k], lv[k + 1]]);
                }
            }
            "endfacet" if in_facet && loop_vertices.is_none() => {
                in_facet = false;
                facet_no += 1;
            }
            other => {
                return Err(bad(&format!("unexpected {other:?}")));
            }
        }
    }
    if in_solid || !saw_endsolid {
        return Err(ctx.truncated(format!(
            "the file ends at line {last_line} inside a solid (no \"endsolid\")"
        )));
    }
    let mut raw = RawMesh::new(positions, triangles);
    raw.vertex_locations = Some(Box::new(move |i| {
        vertex_lines.get(i).map(|l| format!("line {l}"))
    }));
    Ok(raw)
}

pub(crate) fn write(w: &mut dyn Write, mesh: &TriMesh) -> io::Result<()> {
    let n = u32::try_from(mesh.triangles.len())
        .map_err(|_| io::Error::other("too many triangles for STL"))?;
    // The header must not start with "solid", or readers may take it for ASCII.
    let mut header = [b' '; 80];
    let text = b"binary STL written by surfmesh";
    header[..text.len()].copy_from_slice(text);
    w.write_all(&header)?;
    w.write_all(&n.to_le_bytes())?;
    let normals = crate::unit_face_normals(mesh);
    let mut buf = Vec::with_capacity(50 * mesh.triangles.len());
    for (t, nrm) in mesh.triangles.iter().zip(&normals) {
        for c in nrm.to_array() {
            buf.extend_from_slice(&(c as f32).to_le_bytes());
        }
        for &v in t {
            for c in mesh.positions[v as usize].to_array() {
                buf.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        buf.extend_from_slice(&0u16.to_le_bytes());
    }
    w.write_all(&buf)
}
