//! Triangle mesh file reading and writing for surfmesh.
//!
//! [`read_mesh`] and [`write_mesh`] choose the format by the file extension
//! (case-insensitive):
//!
//! | extension | read | write |
//! |---|---|---|
//! | `.obj` | positions and faces (tobj); polygons, convex or not, are ear-clipped; several objects are concatenated; a missing material library is ignored | `v`, `vn`, `f` |
//! | `.gltf` / `.glb` | every triangle primitive of every node of the default scene (or of all scenes), node transforms applied (gltf) | one mesh with positions, normals and indices; `.gltf` embeds its buffer as base64 |
//! | `.ply` | ASCII and binary little/big endian (ply-rs-bw) | binary little endian, `double` coordinates |
//! | `.off` | ASCII OFF (and COFF/NOFF/STOFF variants) | ASCII OFF |
//! | `.stl` | ASCII and binary | binary |
//!
//! Only positions matter to a remesher, so the reader never splits a vertex at a
//! texture or normal seam, and it welds vertices that share exactly the same
//! position (an STL file or a glTF file with seams thus becomes one connected
//! surface). Unreferenced vertices are dropped. Vertex order is otherwise kept.
//!
//! Writes are atomic: the file is written to a temporary file in the same
//! directory and then renamed over the target, so a failed or interrupted write
//! never leaves a truncated file behind.
//!
//! ```
//! use glam::DVec3;
//! use mesh::TriMesh;
//! let dir = tempfile::tempdir().unwrap();
//! let tet = TriMesh::new(
//!     vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
//!     vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
//! );
//! let path = dir.path().join("tet.off");
//! meshio::write_mesh(&path, &tet).unwrap();
//! assert_eq!(meshio::read_mesh(&path).unwrap(), tet);
//! ```

#![warn(missing_docs)]

use std::fmt;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use glam::DVec3;
use mesh::TriMesh;

mod base64;
mod gltf_io;
mod obj;
mod off;
mod ply;
mod polygon;
mod stl;
mod weld;

pub use weld::DEFAULT_WELD_TOLERANCE;

/// The mesh file formats meshio knows.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// glTF 2.0 with JSON (`.gltf`).
    Gltf,
    /// Binary glTF 2.0 (`.glb`).
    Glb,
    /// Stanford PLY (`.ply`).
    Ply,
    /// Object File Format (`.off`).
    Off,
    /// Stereolithography (`.stl`).
    Stl,
}

/// The extensions [`Format::from_path`] accepts, for messages.
pub const SUPPORTED_EXTENSIONS: &str = ".obj, .gltf, .glb, .ply, .off, .stl";

impl Format {
    /// Every format, in the order of [`SUPPORTED_EXTENSIONS`].
    pub const ALL: [Format; 6] = [
        Format::Obj,
        Format::Gltf,
        Format::Glb,
        Format::Ply,
        Format::Off,
        Format::Stl,
    ];

    /// The format named by a file extension (without the dot, case-insensitive).
    pub fn from_extension(ext: &str) -> Option<Format> {
        match ext.to_ascii_lowercase().as_str() {
            "obj" => Some(Format::Obj),
            "gltf" => Some(Format::Gltf),
            "glb" => Some(Format::Glb),
            "ply" => Some(Format::Ply),
            "off" => Some(Format::Off),
            "stl" => Some(Format::Stl),
            _ => None,
        }
    }

    /// The format of a path, by its extension.
    ///
    /// # Errors
    /// [`MeshIoError::UnknownExtension`] when the path has no extension or an unsupported one.
    pub fn from_path(path: &Path) -> Result<Format, MeshIoError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default();
        Format::from_extension(&ext).ok_or_else(|| MeshIoError::UnknownExtension {
            path: path.to_path_buf(),
            ext,
        })
    }

    /// The usual extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Obj => "obj",
            Format::Gltf => "gltf",
            Format::Glb => "glb",
            Format::Ply => "ply",
            Format::Off => "off",
            Format::Stl => "stl",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Obj => "OBJ",
            Format::Gltf => "glTF",
            Format::Glb => "GLB",
            Format::Ply => "PLY",
            Format::Off => "OFF",
            Format::Stl => "STL",
        })
    }
}

/// What can go wrong reading or writing a mesh file. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum MeshIoError {
    /// The input file does not exist.
    #[error("{}: no such file", path.display())]
    NotFound {
        /// The file.
        path: PathBuf,
    },
    /// The input file exists but could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
    /// The output file could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
    /// The extension names no supported format.
    #[error("{}: unknown mesh file extension {} (supported: {SUPPORTED_EXTENSIONS})",
        path.display(), if ext.is_empty() { "(none)".to_string() } else { format!("\".{ext}\"") })]
    UnknownExtension {
        /// The file.
        path: PathBuf,
        /// The extension found (empty when none).
        ext: String,
    },
    /// The file is not a valid file of its format.
    #[error("{}: malformed {format} file: {detail}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// The format expected from the extension.
        format: Format,
        /// What is wrong and where (line or byte offset where known).
        detail: String,
    },
    /// The file ends before the data its header announces.
    #[error("{}: truncated {format} file: {detail}", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// The format.
        format: Format,
        /// What was expected and what was found.
        detail: String,
    },
    /// Valid file content that meshio cannot turn into triangles (e.g. a glTF line primitive).
    #[error("{}: unsupported {format} content: {detail}", path.display())]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// The format.
        format: Format,
        /// What is unsupported.
        detail: String,
    },
    /// A face refers to a vertex that does not exist.
    #[error("{}: face {face}{} refers to vertex {index}, but the file has only {num_vertices} vertices",
        path.display(), location.as_deref().map(|l| format!(" ({l})")).unwrap_or_default())]
    IndexOutOfRange {
        /// The file.
        path: PathBuf,
        /// 0-based face number in the file.
        face: usize,
        /// The offending index as written in the file (0-based; OBJ indices are shown 1-based).
        index: i64,
        /// Number of vertices.
        num_vertices: usize,
        /// Line or offset, where known.
        location: Option<String>,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("{}: vertex {vertex}{} has a non-finite coordinate ({}, {}, {})",
        path.display(), location.as_deref().map(|l| format!(" ({l})")).unwrap_or_default(),
        coords[0], coords[1], coords[2])]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// 0-based vertex number.
        vertex: usize,
        /// Its coordinates.
        coords: [f64; 3],
        /// Line or offset, where known.
        location: Option<String>,
    },
    /// The file holds no triangle.
    #[error("{}: the file contains no triangles{}", path.display(),
        if *vertices > 0 { format!(" (only {vertices} vert{}; a point cloud is not a surface)", if *vertices == 1 { "ex" } else { "ices" }) } else { String::new() })]
    Empty {
        /// The file.
        path: PathBuf,
        /// Number of vertices found.
        vertices: usize,
    },
}

impl MeshIoError {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            MeshIoError::NotFound { path }
            | MeshIoError::Read { path, .. }
            | MeshIoError::Write { path, .. }
            | MeshIoError::UnknownExtension { path, .. }
            | MeshIoError::Malformed { path, .. }
            | MeshIoError::Truncated { path, .. }
            | MeshIoError::Unsupported { path, .. }
            | MeshIoError::IndexOutOfRange { path, .. }
            | MeshIoError::NonFinite { path, .. }
            | MeshIoError::Empty { path, .. } => path,
        }
    }

    /// Whether the error is a problem of the input data (as opposed to a failed write).
    pub fn is_input_problem(&self) -> bool {
        !matches!(self, MeshIoError::Write { .. })
    }
}

/// A mesh as a reader produced it: indices already range-checked.
pub(crate) struct RawMesh {
    pub positions: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
    /// Where vertex i was defined (line/offset), for messages; may be empty.
    pub vertex_locations: Option<Box<dyn Fn(usize) -> Option<String>>>,
}

impl RawMesh {
    pub(crate) fn new(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Self {
        RawMesh {
            positions,
            triangles,
            vertex_locations: None,
        }
    }
}

/// Error construction helpers shared by the readers.
#[derive(Clone)]
pub(crate) struct Ctx<'a> {
    pub path: &'a Path,
    pub format: Format,
}

impl Ctx<'_> {
    pub(crate) fn malformed(&self, detail: impl Into<String>) -> MeshIoError {
        MeshIoError::Malformed {
            path: self.path.to_path_buf(),
            format: self.format,
            detail: one_line(&detail.into()),
        }
    }
    pub(crate) fn truncated(&self, detail: impl Into<String>) -> MeshIoError {
        MeshIoError::Truncated {
            path: self.path.to_path_buf(),
            format: self.format,
            detail: one_line(&detail.into()),
        }
    }
    pub(crate) fn unsupported(&self, detail: impl Into<String>) -> MeshIoError {
        MeshIoError::Unsupported {
            path: self.path.to_path_buf(),
            format: self.format,
            detail: one_line(&detail.into()),
        }
    }
    pub(crate) fn bad_index(
        &self,
        face: usize,
        index: i64,
        num_vertices: usize,
        location: Option<String>,
    ) -> MeshIoError {
        MeshIoError::IndexOutOfRange {
            path: self.path.to_path_buf(),
            face,
            index,
            num_vertices,
            location,
        }
    }
    pub(crate) fn read_error(&self, source: io::Error) -> MeshIoError {
        MeshIoError::Read {
            path: self.path.to_path_buf(),
            source,
        }
    }

    /// Triangulates one polygon of the file (ear clipping, see [`polygon`]),
    /// checking its indices against `positions`.
    pub(crate) fn push_polygon(
        &self,
        triangles: &mut Vec<[u32; 3]>,
        face: usize,
        indices: &[i64],
        positions: &[DVec3],
        location: impl Fn() -> Option<String>,
    ) -> Result<(), MeshIoError> {
        let num_vertices = positions.len();
        if indices.len() < 3 {
            return Err(self.malformed(format!(
                "face {face}{} has {} vertices; a face needs at least 3",
                location().map(|l| format!(" ({l})")).unwrap_or_default(),
                indices.len()
            )));
        }
        for &i in indices {
            if i < 0 || i as u64 >= num_vertices as u64 {
                return Err(self.bad_index(face, i, num_vertices, location()));
            }
        }
        let corners: Vec<u32> = indices.iter().map(|&i| i as u32).collect();
        polygon::triangulate(positions, &corners, triangles);
        Ok(())
    }
}

/// Collapses a multi-line message from a parser crate into one line.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn open_error(path: &Path, e: io::Error) -> MeshIoError {
    if e.kind() == io::ErrorKind::NotFound {
        MeshIoError::NotFound {
            path: path.to_path_buf(),
        }
    } else {
        MeshIoError::Read {
            path: path.to_path_buf(),
            source: e,
        }
    }
}

/// Reads the whole file, mapping errors to [`MeshIoError`].
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, MeshIoError> {
    if path.is_dir() {
        return Err(MeshIoError::Read {
            path: path.to_path_buf(),
            source: io::Error::other("is a directory"),
        });
    }
    let mut bytes = std::fs::read(path).map_err(|e| open_error(path, e))?;
    if bytes.starts_with(UTF8_BOM) {
        // Windows tools write a byte-order mark before text formats; it carries no data.
        bytes.drain(..UTF8_BOM.len());
    }
    Ok(bytes)
}

/// The UTF-8 byte-order mark some editors put at the start of text files.
pub(crate) const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

/// Reads a triangle mesh; the format is chosen by the extension (case-insensitive).
///
/// The result is welded (vertices at exactly the same position are merged; texture
/// and normal seams never split a vertex), has no unreferenced vertex, and has
/// finite coordinates and in-range indices. Degenerate or duplicate faces are kept
/// as they are: reporting them is the caller's business.
///
/// # Errors
/// A [`MeshIoError`] naming the file: missing or unreadable file, unknown extension,
/// malformed or truncated content (with line or byte offset where known), faces
/// indexing missing vertices, NaN/inf coordinates, or no triangle at all.
pub fn read_mesh(path: &Path) -> Result<TriMesh, MeshIoError> {
    read_mesh_with(path, &ReadOptions::default()).map(|(mesh, _)| mesh)
}

/// How [`read_mesh_with`] cleans what it reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReadOptions {
    /// Vertices closer than this fraction of the bounding-box diagonal (of the
    /// used vertices) are welded into one; 0 welds only identical positions.
    /// Default [`DEFAULT_WELD_TOLERANCE`].
    pub weld_tolerance: f64,
    /// Whether boundary vertices left by that weld are also welded to one another within
    /// [`CRACK_WELD_TOLERANCE`] of the diagonal, when that closes at least half of the
    /// boundary edges: a soup whose copies of a vertex differ by more than the weld
    /// tolerance reads as one crack per edge otherwise. Also whether open edges are split
    /// at the boundary vertices that lie on them within that tolerance (T-junctions), when
    /// that leaves fewer open edges. Default true.
    pub close_cracks: bool,
}

/// How close (a fraction of the bounding-box diagonal) boundary vertices must be to be welded
/// when closing cracks ([`ReadOptions::close_cracks`]): ten times below the mesher's default
/// minimum size, so nothing the mesher could resolve is zipped.
pub const CRACK_WELD_TOLERANCE: f64 = 1e-4;

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            weld_tolerance: DEFAULT_WELD_TOLERANCE,
            close_cracks: true,
        }
    }
}

impl ReadOptions {
    /// Weld within this fraction of the bounding-box diagonal.
    pub fn with_weld_tolerance(mut self, fraction: f64) -> Self {
        self.weld_tolerance = fraction;
        self
    }

    /// Close cracks between boundary vertices or not (see [`ReadOptions::close_cracks`]).
    pub fn with_close_cracks(mut self, close: bool) -> Self {
        self.close_cracks = close;
        self
    }
}

/// What reading did to the file's vertices.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReadReport {
    /// Vertices in the file (after triangulation, before any weld).
    pub file_vertices: usize,
    /// Vertices merged into another at exactly the same position.
    pub merged_identical: usize,
    /// Vertices merged into another within the weld tolerance (but not identical).
    pub merged_within_tolerance: usize,
    /// Vertices no face uses, dropped.
    pub unreferenced: usize,
    /// The weld tolerance in the mesh's units.
    pub weld_distance: f64,
    /// Boundary vertices welded to another boundary vertex within `crack_weld_distance`
    /// (closing cracks; 0 when that was not done or not kept).
    pub merged_in_cracks: usize,
    /// The crack weld tolerance in the mesh's units (0 when not used).
    pub crack_weld_distance: f64,
    /// Vertices that lay on an open edge of another triangle (T-junctions, within the
    /// crack weld tolerance) and now split it ([`mesh::t_junctions::split_t_junctions`];
    /// 0 when none was found or the split was not kept).
    pub t_junction_vertices: usize,
}

/// [`read_mesh`] with explicit options, also reporting what the weld did.
///
/// # Errors
/// As [`read_mesh`]; a negative or non-finite tolerance is refused as an
/// [`MeshIoError::Unsupported`] option.
pub fn read_mesh_with(
    path: &Path,
    options: &ReadOptions,
) -> Result<(TriMesh, ReadReport), MeshIoError> {
    let format = Format::from_path(path)?;
    if !(options.weld_tolerance >= 0.0 && options.weld_tolerance.is_finite()) {
        return Err(MeshIoError::Unsupported {
            path: path.to_path_buf(),
            format,
            detail: format!(
                "weld tolerance {} must be a non-negative fraction of the diagonal",
                options.weld_tolerance
            ),
        });
    }
    let ctx = Ctx { path, format };
    let raw = match format {
        Format::Obj => obj::read(&ctx)?,
        Format::Gltf | Format::Glb => gltf_io::read(&ctx)?,
        Format::Ply => ply::read(&ctx, &read_bytes(path)?)?,
        Format::Off => off::read(&ctx, &read_bytes(path)?)?,
        Format::Stl => stl::read(&ctx, &read_bytes(path)?)?,
    };
    finish(path, raw, options)
}

/// Cleans an in-memory mesh (say, arrays from another program) exactly as
/// [`read_mesh_with`] cleans a file: checks indices and coordinates, welds and
/// compacts. `label` names the mesh in error messages in place of a file.
///
/// # Errors
/// [`MeshIoError::IndexOutOfRange`] for a negative or too large index,
/// [`MeshIoError::NonFinite`] for a NaN/inf coordinate, [`MeshIoError::Empty`]
/// without faces. The weld tolerance is used as given (the caller checks it).
pub fn mesh_from_arrays(
    label: &Path,
    positions: Vec<DVec3>,
    faces: &[[i64; 3]],
    options: &ReadOptions,
) -> Result<(TriMesh, ReadReport), MeshIoError> {
    let n = positions.len();
    let mut triangles = Vec::with_capacity(faces.len());
    for (face, f) in faces.iter().enumerate() {
        let mut t = [0u32; 3];
        for (k, &index) in f.iter().enumerate() {
            if index < 0 || index as u64 >= n as u64 || index > u32::MAX as i64 {
                return Err(MeshIoError::IndexOutOfRange {
                    path: label.to_path_buf(),
                    face,
                    index,
                    num_vertices: n,
                    location: None,
                });
            }
            t[k] = index as u32;
        }
        triangles.push(t);
    }
    finish(label, RawMesh::new(positions, triangles), options)
}

/// Validates coordinates, then welds and compacts.
fn finish(
    path: &Path,
    mut raw: RawMesh,
    options: &ReadOptions,
) -> Result<(TriMesh, ReadReport), MeshIoError> {
    for (i, p) in raw.positions.iter().enumerate() {
        if !p.is_finite() {
            return Err(MeshIoError::NonFinite {
                path: path.to_path_buf(),
                vertex: i,
                coords: p.to_array(),
                location: raw.vertex_locations.as_ref().and_then(|f| f(i)),
            });
        }
    }
    if raw.triangles.is_empty() {
        return Err(MeshIoError::Empty {
            path: path.to_path_buf(),
            vertices: raw.positions.len(),
        });
    }
    let mut report = ReadReport {
        file_vertices: raw.positions.len(),
        ..ReadReport::default()
    };
    let used = used_vertices(&raw.positions, &raw.triangles);
    report.unreferenced = used.iter().filter(|&&u| !u).count();
    let diagonal = bbox_diagonal(&raw.positions, &used);
    report.weld_distance = options.weld_tolerance * diagonal;
    report.merged_within_tolerance =
        weld::snap_near_duplicates(&mut raw.positions, &used, report.weld_distance);
    // Welding (TriMesh::merge_duplicate_positions) keeps first-occurrence order,
    // treats -0.0 == 0.0 and drops unreferenced vertices; snapped copies now
    // share their representative's position exactly.
    let mut mesh = TriMesh::new(raw.positions, raw.triangles).merge_duplicate_positions();
    report.merged_identical = report.file_vertices
        - report.unreferenced
        - report.merged_within_tolerance
        - mesh.positions.len();
    if options.close_cracks && options.weld_tolerance > 0.0 {
        let open = boundary_edges(&mesh);
        // A closed mesh (the common case) has no crack or T-junction to look for.
        if !open.is_empty() {
            let tolerance = CRACK_WELD_TOLERANCE * diagonal;
            if let Some((closed, merged)) = close_cracks(&mesh, &open, tolerance) {
                mesh = closed;
                report.merged_in_cracks = merged;
                report.crack_weld_distance = tolerance;
            }
            if let Some((split, inserted)) = mesh::t_junctions::split_t_junctions(&mesh, tolerance)
            {
                mesh = split;
                report.t_junction_vertices = inserted;
                report.crack_weld_distance = tolerance;
            }
        }
    }
    Ok((mesh, report))
}

/// The mesh with its boundary vertices (the ends of `before`, its boundary edges) welded to
/// one another within `tolerance`, and how many moved, when that closes at least half of
/// its boundary edges and leaves no triangle with a repeated vertex; `None` otherwise
/// (nothing to close, or zipping would change more than cracks).
fn close_cracks(mesh: &TriMesh, before: &[[u32; 2]], tolerance: f64) -> Option<(TriMesh, usize)> {
    let mut on_boundary = vec![false; mesh.positions.len()];
    for [a, b] in before {
        on_boundary[*a as usize] = true;
        on_boundary[*b as usize] = true;
    }
    let mut positions = mesh.positions.clone();
    let moved = weld::snap_near_duplicates(&mut positions, &on_boundary, tolerance);
    if moved == 0 {
        return None;
    }
    let zipped = TriMesh::new(positions, mesh.triangles.clone()).merge_duplicate_positions();
    let collapsed = zipped
        .triangles
        .iter()
        .any(|t| t[0] == t[1] || t[1] == t[2] || t[0] == t[2]);
    let after = boundary_edges(&zipped).len();
    (!collapsed && 2 * after <= before.len()).then_some((zipped, moved))
}

/// The edges of `m` that only one triangle uses.
fn boundary_edges(m: &TriMesh) -> Vec<[u32; 2]> {
    let edges = mesh::EdgeTable::new(m.positions.len(), &m.triangles);
    edges.open_edges().map(|e| edges.edge(e)).collect()
}

fn used_vertices(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<bool> {
    let mut used = vec![false; positions.len()];
    for t in triangles {
        for &i in t {
            if let Some(u) = used.get_mut(i as usize) {
                *u = true;
            }
        }
    }
    used
}

fn bbox_diagonal(positions: &[DVec3], used: &[bool]) -> f64 {
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for (p, _) in positions.iter().zip(used).filter(|(_, &u)| u) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if lo.x <= hi.x {
        (hi - lo).length()
    } else {
        0.0
    }
}

/// Checks a mesh before writing it.
fn check_for_write(path: &Path, mesh: &TriMesh) -> Result<(), MeshIoError> {
    if mesh.triangles.is_empty() {
        return Err(MeshIoError::Write {
            path: path.to_path_buf(),
            source: io::Error::other("refusing to write a mesh without triangles"),
        });
    }
    let n = mesh.positions.len();
    for (f, t) in mesh.triangles.iter().enumerate() {
        if let Some(&v) = t.iter().find(|&&v| v as usize >= n) {
            return Err(MeshIoError::Write {
                path: path.to_path_buf(),
                source: io::Error::other(format!(
                    "face {f} refers to vertex {v}, but the mesh has only {n} vertices"
                )),
            });
        }
    }
    if let Some(i) = mesh.positions.iter().position(|p| !p.is_finite()) {
        return Err(MeshIoError::Write {
            path: path.to_path_buf(),
            source: io::Error::other(format!("vertex {i} has a non-finite coordinate")),
        });
    }
    Ok(())
}

/// Writes a triangle mesh; the format is chosen by the extension (case-insensitive).
///
/// The write is atomic: data goes to a temporary file in the target's directory,
/// which is then renamed over `path`. OBJ, glTF/GLB carry angle-weighted vertex
/// normals; PLY is binary little endian with `double` coordinates; STL is binary
/// (single precision, as the format demands); glTF/GLB store `float` positions.
///
/// # Errors
/// [`MeshIoError::UnknownExtension`] for an unsupported extension (nothing is
/// written), [`MeshIoError::Write`] when the directory is missing or not writable,
/// or when the mesh is empty, has out-of-range indices or non-finite coordinates.
pub fn write_mesh(path: &Path, mesh: &TriMesh) -> Result<(), MeshIoError> {
    let format = Format::from_path(path)?;
    check_for_write(path, mesh)?;
    atomic_write(path, |w| match format {
        Format::Obj => obj::write(w, mesh),
        Format::Gltf => gltf_io::write_gltf(w, mesh),
        Format::Glb => gltf_io::write_glb(w, mesh),
        Format::Ply => ply::write(w, mesh),
        Format::Off => off::write(w, mesh),
        Format::Stl => stl::write(w, mesh),
    })
}

/// Writes through `body` into a temporary file next to `path`, then renames it into place.
fn atomic_write(
    path: &Path,
    body: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), MeshIoError> {
    let werr = |source: io::Error| MeshIoError::Write {
        path: path.to_path_buf(),
        source,
    };
    if path.is_dir() {
        return Err(werr(io::Error::other("is a directory")));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(werr(io::Error::new(
            io::ErrorKind::NotFound,
            format!("directory {} does not exist", dir.display()),
        )));
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "mesh".into());
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(&dir)
        .map_err(werr)?;
    {
        let mut w = BufWriter::new(tmp.as_file());
        body(&mut w).map_err(werr)?;
        w.flush().map_err(werr)?;
    }
    tmp.as_file().sync_all().map_err(werr)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // tempfile creates 0600 files; a mesh is an ordinary document.
        let _ = tmp
            .as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644));
    }
    // On error the temporary file is removed when `tmp` drops.
    tmp.persist(path).map_err(|e| werr(e.error))?;
    Ok(())
}

/// Unit vertex normals for writers (degenerate ones become +Z).
pub(crate) fn unit_normals(mesh: &TriMesh) -> Vec<DVec3> {
    mesh.vertex_normals()
        .into_iter()
        .map(|n| {
            let n = n.normalize_or_zero();
            if n == DVec3::ZERO || !n.is_finite() {
                DVec3::Z
            } else {
                n
            }
        })
        .collect()
}

/// Unit face normals for writers (degenerate ones become +Z).
pub(crate) fn unit_face_normals(mesh: &TriMesh) -> Vec<DVec3> {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
            let n = (b - a).cross(c - a).normalize_or_zero();
            if n == DVec3::ZERO || !n.is_finite() {
                DVec3::Z
            } else {
                n
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_by_extension_is_case_insensitive() {
        assert_eq!(
            Format::from_path(Path::new("a/b.OBJ")).unwrap(),
            Format::Obj
        );
        assert_eq!(Format::from_path(Path::new("x.GlB")).unwrap(), Format::Glb);
        let e = Format::from_path(Path::new("x.fbx")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("\".fbx\"") && msg.contains(".stl"), "{msg}");
        assert!(Format::from_path(Path::new("noext"))
            .unwrap_err()
            .to_string()
            .contains("(none)"));
    }
}
