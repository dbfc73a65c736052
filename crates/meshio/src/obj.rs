//! Wavefront OBJ via tobj, positions only.

use std::fs::File;
use std::io::{self, BufRead, BufReader, Read, Write};

use glam::DVec3;
use mesh::TriMesh;

use crate::{open_error, Ctx, MeshIoError, RawMesh};

/// Counts the lines a `BufRead` consumer has consumed, so tobj's errors get a line number.
struct LineCounter<R> {
    inner: R,
    newlines: usize,
    last_was_newline: bool,
}

impl<R: BufRead> LineCounter<R> {
    /// The 1-based number of the line being (or last) read.
    fn current_line(&self) -> usize {
        if self.last_was_newline {
            self.newlines.max(1)
        } else {
            self.newlines + 1
        }
    }
}

impl<R: BufRead> Read for LineCounter<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        if n > 0 {
            self.newlines += buf[..n].iter().filter(|&&b| b == b'\n').count();
            self.last_was_newline = buf[n - 1] == b'\n';
        }
        Ok(n)
    }
}

impl<R: BufRead> BufRead for LineCounter<R> {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        self.inner.fill_buf()
    }
    fn consume(&mut self, amt: usize) {
        if amt > 0 {
            if let Ok(buf) = self.inner.fill_buf() {
                let seen = &buf[..amt.min(buf.len())];
                self.newlines += seen.iter().filter(|&&b| b == b'\n').count();
                if let Some(&last) = seen.last() {
                    self.last_was_newline = last == b'\n';
                }
            }
        }
        self.inner.consume(amt);
    }
}

pub(crate) fn read(ctx: &Ctx) -> Result<RawMesh, MeshIoError> {
    let path = ctx.path;
    if path.is_dir() {
        return Err(ctx.read_error(io::Error::other("is a directory")));
    }
    let file = File::open(path).map_err(|e| open_error(path, e))?;
    let mut inner = BufReader::new(file);
    if inner
        .fill_buf()
        .map_err(|e| ctx.read_error(e))?
        .starts_with(crate::UTF8_BOM)
    {
        // tobj would read the mark as part of the first keyword and drop that line.
        inner.consume(crate::UTF8_BOM.len());
    }
    let mut reader = LineCounter {
        inner,
        newlines: 0,
        last_was_newline: true,
    };
    let options = tobj::LoadOptions {
        // Positions keep their own index: a vertex is never split at a UV/normal seam.
        single_index: false,
        // Polygons come as they are (`face_arities`): tobj's fan is wrong for
        // non-convex ones; crate::polygon ear-clips them.
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // Materials are irrelevant to a remesher: never open .mtl files.
    let loaded = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    });
    let models = match loaded {
        Ok((models, _materials)) => models,
        Err(e) => return Err(explain_error(ctx, e, reader.current_line())),
    };
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let mesh = &model.mesh;
        let base = positions.len();
        if mesh.positions.len() % 3 != 0
            || (mesh.face_arities.is_empty() && mesh.indices.len() % 3 != 0)
        {
            return Err(ctx.malformed(format!(
                "object {:?}: inconsistent vertex or face data",
                model.name
            )));
        }
        positions.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|c| DVec3::new(c[0], c[1], c[2])),
        );
        let n = positions.len();
        let mut corners: Vec<u32> = Vec::new();
        let mut start = 0usize;
        // Without polygons tobj leaves `face_arities` empty: all faces are triangles.
        let arities = mesh.face_arities.iter().copied();
        let arities: Box<dyn Iterator<Item = u32>> = if mesh.face_arities.is_empty() {
            Box::new(std::iter::repeat_n(3, mesh.indices.len() / 3))
        } else {
            Box::new(arities)
        };
        for arity in arities {
            let end = start + arity as usize;
            let Some(face) = mesh.indices.get(start..end) else {
                return Err(
                    ctx.malformed(format!("object {:?}: inconsistent face data", model.name))
                );
            };
            start = end;
            corners.clear();
            for &i in face {
                let i = (base + i as usize) as u64;
                if i >= n as u64 {
                    return Err(
                        ctx.malformed(format!("object {:?}: face index out of range", model.name))
                    );
                }
                corners.push(i as u32);
            }
            crate::polygon::triangulate(&positions, &corners, &mut triangles);
        }
    }
    if triangles.is_empty() {
        // tobj drops objects without faces: count the `v` lines for the message.
        let vertices = std::fs::read(ctx.path)
            .map(|b| {
                b.split(|&c| c == b'\n')
                    .filter(|l| l.starts_with(b"v ") || l.starts_with(b"v\t"))
                    .count()
            })
            .unwrap_or(0);
        return Err(MeshIoError::Empty {
            path: ctx.path.to_path_buf(),
            vertices,
        });
    }
    if positions.iter().any(|p| !p.is_finite()) {
        // tobj renumbers vertices per object: find the offending `v` line in the file.
        if let Some(e) = scan_for_problem(ctx) {
            return Err(e);
        }
    }
    Ok(RawMesh::new(positions, triangles))
}

/// Turns a tobj error into a message with a line number.
fn explain_error(ctx: &Ctx, e: tobj::LoadError, line: usize) -> MeshIoError {
    use tobj::LoadError as L;
    match e {
        L::OpenFileFailed => ctx.read_error(io::Error::other("open failed")),
        // tobj checks index ranges only when an object ends: locate the face ourselves.
        L::FaceVertexOutOfBounds | L::FaceTexCoordOutOfBounds | L::FaceNormalOutOfBounds => {
            scan_for_problem(ctx).unwrap_or_else(|| ctx.malformed(e.to_string()))
        }
        L::ReadError => ctx.malformed(format!(
            "line {line}: cannot read the line (not a text file, or invalid UTF-8)"
        )),
        other => ctx.malformed(format!("line {line}: {other}")),
    }
}

/// Scans the file for the first face with an out-of-range position index, or the
/// first vertex with a non-finite coordinate.
fn scan_for_problem(ctx: &Ctx) -> Option<MeshIoError> {
    let text = std::fs::read(ctx.path).ok()?;
    let text = String::from_utf8_lossy(&text);
    let mut num_v: usize = 0;
    let mut face = 0usize;
    for (lineno, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let c: Vec<f64> = words.take(3).filter_map(|w| w.parse().ok()).collect();
                if c.len() == 3 && c.iter().any(|x| !x.is_finite()) {
                    return Some(MeshIoError::NonFinite {
                        path: ctx.path.to_path_buf(),
                        vertex: num_v,
                        coords: [c[0], c[1], c[2]],
                        location: Some(format!("line {}", lineno + 1)),
                    });
                }
                num_v += 1;
            }
            Some("f") => {
                for w in words {
                    let first = w.split('/').next().unwrap_or("");
                    let Ok(i) = first.parse::<i64>() else {
                        continue;
                    };
                    // OBJ indices are 1-based; negative ones count back from the end.
                    let resolved = if i < 0 { num_v as i64 + i + 1 } else { i };
                    if resolved < 1 || resolved > num_v as i64 {
                        return Some(ctx.bad_index(
                            face,
                            i,
                            num_v,
                            Some(format!("line {}, OBJ indices are 1-based", lineno + 1)),
                        ));
                    }
                }
                face += 1;
            }
            _ => {}
        }
    }
    None
}

pub(crate) fn write(w: &mut dyn Write, mesh: &TriMesh) -> io::Result<()> {
    let normals = crate::unit_normals(mesh);
    writeln!(
        w,
        "# surfmesh: {} vertices, {} triangles",
        mesh.positions.len(),
        mesh.triangles.len()
    )?;
    writeln!(w, "o surfmesh")?;
    // `{}` on f64 prints the shortest text that parses back to the same value.
    for p in &mesh.positions {
        writeln!(w, "v {} {} {}", p.x, p.y, p.z)?;
    }
    for n in &normals {
        writeln!(w, "vn {} {} {}", n.x as f32, n.y as f32, n.z as f32)?;
    }
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|v| v + 1);
        writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
    }
    Ok(())
}
