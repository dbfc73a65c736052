//! Object File Format (ASCII OFF and its C/N/ST variants), read and written by hand.
//!
//! Layout: a header line `OFF` (optionally prefixed by `ST`, `C`, `N`), a counts line
//! `nv nf ne` (which may follow the keyword on the same line), `nv` vertex lines whose
//! first three numbers are x y z (colours, normals, texture coordinates after them are
//! ignored), and `nf` face lines `n i1 ... in [colour]`. `#` starts a comment.

use std::io::{self, Write};

use glam::DVec3;
use mesh::TriMesh;

use crate::{Ctx, MeshIoError, RawMesh};

pub(crate) fn read(ctx: &Ctx, bytes: &[u8]) -> Result<RawMesh, MeshIoError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        ctx.malformed(format!(
            "not a text file (invalid UTF-8 at byte {}); binary OFF is not supported",
            e.valid_up_to()
        ))
    })?;
    // Non-empty lines with comments removed, with their 1-based numbers.
    let mut lines = text.lines().enumerate().filter_map(|(i, l)| {
        let l = l.split('#').next().unwrap_or("").trim();
        (!l.is_empty()).then_some((i + 1, l))
    });
    let (hline, header) = lines
        .next()
        .ok_or_else(|| ctx.malformed("empty file (expected an \"OFF\" header)"))?;
    let mut words = header.split_whitespace();
    let keyword = words.next().unwrap_or("");
    let upper = keyword.to_ascii_uppercase();
    let variant = upper.strip_prefix("ST").unwrap_or(&upper);
    let variant = variant.strip_prefix('C').unwrap_or(variant);
    let variant = variant.strip_prefix('N').unwrap_or(variant);
    if variant != "OFF" {
        if upper.ends_with("OFF") {
            return Err(ctx.unsupported(format!(
                "line {hline}: the {keyword} variant is not supported (only 3D OFF, COFF, NOFF, STOFF)"
            )));
        }
        return Err(ctx.malformed(format!(
            "line {hline}: expected the \"OFF\" keyword, found {keyword:?}"
        )));
    }
    let rest: Vec<&str> = words.collect();
    if rest.first() == Some(&"BINARY") {
        return Err(ctx.unsupported("binary OFF is not supported"));
    }
    let (cline, counts): (usize, Vec<&str>) = if rest.is_empty() {
        let (n, l) = lines
            .next()
            .ok_or_else(|| ctx.truncated("the file ends before the vertex and face counts"))?;
        (n, l.split_whitespace().collect())
    } else {
        (hline, rest)
    };
    let count = |k: usize, what: &str| -> Result<usize, MeshIoError> {
        counts
            .get(k)
            .and_then(|w| w.parse::<usize>().ok())
            .ok_or_else(|| {
                ctx.malformed(format!(
                    "line {cline}: expected \"vertices faces edges\" counts, no valid {what} count"
                ))
            })
    };
    let nv = count(0, "vertex")?;
    let nf = count(1, "face")?;
    // Cap pre-allocation: the counts are untrusted.
    let mut positions = Vec::with_capacity(nv.min(1 << 20));
    let mut vertex_lines = Vec::with_capacity(nv.min(1 << 20));
    for i in 0..nv {
        let (ln, l) = lines.next().ok_or_else(|| {
            ctx.truncated(format!(
                "the header announces {nv} vertices but the file ends after {i}"
            ))
        })?;
        let c: Vec<f64> = l
            .split_whitespace()
            .take(3)
            .map(|w| w.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| ctx.malformed(format!("line {ln}: vertex {i}: not a number in {l:?}")))?;
        if c.len() < 3 {
            return Err(ctx.malformed(format!(
                "line {ln}: vertex {i} has {} coordinates, expected 3",
                c.len()
            )));
        }
        positions.push(DVec3::new(c[0], c[1], c[2]));
        vertex_lines.push(ln);
    }
    let mut triangles = Vec::with_capacity(nf.min(1 << 20));
    for f in 0..nf {
        let (ln, l) = lines.next().ok_or_else(|| {
            ctx.truncated(format!(
                "the header announces {nf} faces but the file ends after {f}"
            ))
        })?;
        let mut words = l.split_whitespace();
        let k: usize = words.next().and_then(|w| w.parse().ok()).ok_or_else(|| {
            ctx.malformed(format!("line {ln}: face {f}: expected a vertex count"))
        })?;
        let idx: Vec<i64> = words
            .take(k)
            .map(|w| w.parse::<i64>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                ctx.malformed(format!("line {ln}: face {f}: bad vertex index in {l:?}"))
            })?;
        if idx.len() < k {
            return Err(ctx.malformed(format!(
                "line {ln}: face {f} announces {k} vertices but lists {}",
                idx.len()
            )));
        }
        ctx.push_polygon(&mut triangles, f, &idx, &positions, || {
            Some(format!("line {ln}"))
        })?;
    }
    let mut raw = RawMesh::new(positions, triangles);
    raw.vertex_locations = Some(Box::new(move |i| {
        vertex_lines.get(i).map(|l| format!("line {l}"))
    }));
    Ok(raw)
}

pub(crate) fn write(w: &mut dyn Write, mesh: &TriMesh) -> io::Result<()> {
    writeln!(w, "OFF")?;
    writeln!(w, "# written by surfmesh")?;
    writeln!(w, "{} {} 0", mesh.positions.len(), mesh.triangles.len())?;
    for p in &mesh.positions {
        writeln!(w, "{} {} {}", p.x, p.y, p.z)?;
    }
    for [a, b, c] in &mesh.triangles {
        writeln!(w, "3 {a} {b} {c}")?;
    }
    Ok(())
}
