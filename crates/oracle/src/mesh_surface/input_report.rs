//! [`MeshInputReport`]: what [`super::MeshSurface::new`] found and did, the typed
//! [`InputDefect`]s of the cleaned mesh, and the policy which of them refuse meshing
//! ([`MeshInputReport::check_meshable`]).

use std::fmt;

use mesh::TopologyReport;

use super::SelfIntersectionReport;

/// What [`MeshSurface::new`](super::MeshSurface::new) found and did, as data a caller (the CLI) can show.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshInputReport {
    /// Positions in the input.
    pub input_vertices: usize,
    /// Triangles in the input.
    pub input_faces: usize,
    /// Vertices welded into another vertex at the same position.
    pub merged_vertices: usize,
    /// Input positions no triangle used (dropped).
    pub unused_vertices: usize,
    /// Degenerate faces dropped (repeated index or zero area).
    pub degenerate_faces: usize,
    /// Duplicate faces dropped (same vertex set as an earlier face).
    pub duplicate_faces: usize,
    /// Whether a closed shell was turned inside out (its signed volume was
    /// negative, or positive for a cavity).
    pub flipped: bool,
    /// Zero-area faces removed by flipping their longest edge (instead of
    /// deleting them, which would open the mesh).
    pub caps_flipped: usize,
    /// Faces reversed to agree with the rest of their shell.
    pub faces_reoriented: usize,
    /// Shells that cannot be oriented consistently (left as they were).
    pub non_orientable_shells: usize,
    /// Topology of the cleaned (welded, de-duplicated, outward) mesh.
    pub topology: TopologyReport,
    /// Self-intersecting face pairs of the cleaned mesh.
    pub self_intersections: SelfIntersectionReport,
}

/// A defect of the cleaned input mesh, with its count and an example.
///
/// [`fmt::Display`] gives the line the CLI prints (and the `defects` strings of its
/// JSON reports).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum InputDefect {
    /// The mesh has boundary edges (edges of one face only).
    Open {
        /// Boundary edges.
        boundary_edges: usize,
        /// Closed loops they form.
        boundary_loops: usize,
    },
    /// Edges shared by more than two faces.
    NonManifoldEdges {
        /// How many.
        count: usize,
        /// One of them (vertex indices of the cleaned mesh, smaller first).
        example: [u32; 2],
    },
    /// Vertices whose faces form several fans (bow-ties).
    NonManifoldVertices {
        /// How many.
        count: usize,
        /// One of them (a vertex of the cleaned mesh).
        example: u32,
    },
    /// Interior edges whose two faces disagree on orientation.
    MisorientedEdges {
        /// How many.
        count: usize,
    },
    /// Intersecting face pairs.
    SelfIntersections {
        /// Pairs found.
        pairs: usize,
        /// Whether the check stopped at its work cap (then `pairs` is a lower bound).
        lower_bound: bool,
        /// One pair (faces of the cleaned mesh, smaller first).
        example: [u32; 2],
    },
}

impl InputDefect {
    /// Whether this defect refuses meshing: an open mesh is refused unless boundary
    /// is allowed; every other defect leaves the inside (or the surface) undefined.
    pub fn blocks_meshing(&self, allow_open: bool) -> bool {
        !matches!(self, InputDefect::Open { .. }) || !allow_open
    }
}

impl fmt::Display for InputDefect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InputDefect::Open {
                boundary_edges,
                boundary_loops,
            } => write!(
                f,
                "open: {boundary_edges} boundary edges in {boundary_loops} boundary loops"
            ),
            InputDefect::NonManifoldEdges { count, example } => write!(
                f,
                "{count} non-manifold edges (shared by more than two faces), e.g. {example:?}"
            ),
            InputDefect::NonManifoldVertices { count, example } => write!(
                f,
                "{count} non-manifold vertices (several fans of faces), e.g. vertex {example}"
            ),
            InputDefect::MisorientedEdges { count } => write!(
                f,
                "{count} edges where neighbouring faces disagree on orientation"
            ),
            InputDefect::SelfIntersections {
                pairs,
                lower_bound,
                example,
            } => write!(
                f,
                "{}{pairs} self-intersecting face pairs, e.g. faces {example:?}",
                if *lower_bound { "at least " } else { "" }
            ),
        }
    }
}

/// Why a mesh input is refused for meshing ([`MeshInputReport::check_meshable`]).
///
/// Displays as one sentence naming every defect of the input, blocking or not.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputRefusal {
    /// Every defect of the cleaned input (at least one of them blocks).
    pub defects: Vec<InputDefect>,
    /// Whether boundary was allowed (an open input alone was then acceptable).
    pub allow_open: bool,
}

impl InputRefusal {
    /// The defects that refuse meshing.
    pub fn blocking(&self) -> impl Iterator<Item = &InputDefect> {
        self.defects
            .iter()
            .filter(|d| d.blocks_meshing(self.allow_open))
    }
}

impl fmt::Display for InputRefusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = self
            .defects
            .iter()
            .any(|d| matches!(d, InputDefect::Open { .. }));
        let what = if open && self.allow_open {
            "the input is not a manifold surface, even allowing boundary"
        } else {
            "the input is not a closed, manifold surface, so its inside is undefined"
        };
        write!(f, "{what}: ")?;
        for (i, d) in self.defects.iter().enumerate() {
            if i > 0 {
                write!(f, "; ")?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

impl std::error::Error for InputRefusal {}

impl MeshInputReport {
    /// Whether the cleaned mesh is closed, manifold, consistently oriented and free of
    /// (detected) self-intersections.
    pub fn is_clean(&self) -> bool {
        self.defects().is_empty()
    }

    /// The defects of the cleaned mesh, in a fixed order (open, non-manifold edges,
    /// non-manifold vertices, misoriented edges, self-intersections); empty for a clean
    /// mesh. Clean-up actions (welding, dropped faces) are listed by [`fmt::Display`].
    pub fn defects(&self) -> Vec<InputDefect> {
        let t = &self.topology;
        let mut out = Vec::new();
        if t.boundary_edges > 0 {
            out.push(InputDefect::Open {
                boundary_edges: t.boundary_edges,
                boundary_loops: t.boundary_loops,
            });
        }
        if t.non_manifold_edges > 0 {
            out.push(InputDefect::NonManifoldEdges {
                count: t.non_manifold_edges,
                example: t
                    .non_manifold_edge_list
                    .first()
                    .copied()
                    .unwrap_or_default(),
            });
        }
        if t.non_manifold_vertices > 0 {
            out.push(InputDefect::NonManifoldVertices {
                count: t.non_manifold_vertices,
                example: t
                    .non_manifold_vertex_list
                    .first()
                    .copied()
                    .unwrap_or_default(),
            });
        }
        if t.misoriented_edges > 0 {
            out.push(InputDefect::MisorientedEdges {
                count: t.misoriented_edges,
            });
        }
        let si = &self.self_intersections;
        if si.pairs > 0 {
            out.push(InputDefect::SelfIntersections {
                pairs: si.pairs,
                lower_bound: !si.complete,
                example: si.examples.first().copied().unwrap_or_default(),
            });
        }
        out
    }

    /// The input policy of meshing: `Ok` when the cleaned mesh may be meshed, else the
    /// refusal naming its defects. An open mesh is accepted when `allow_open` (the
    /// output then has boundary); non-manifold edges or vertices, misoriented edges and
    /// self-intersections are always refused.
    ///
    /// # Errors
    /// [`InputRefusal`] when a defect blocks meshing.
    pub fn check_meshable(&self, allow_open: bool) -> Result<(), InputRefusal> {
        let defects = self.defects();
        if defects.iter().any(|d| d.blocks_meshing(allow_open)) {
            return Err(InputRefusal {
                defects,
                allow_open,
            });
        }
        Ok(())
    }
}

impl fmt::Display for MeshInputReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = &self.topology;
        write!(
            f,
            "{} vertices, {} faces (input {} / {}; {} vertices welded, {} unused dropped, {} degenerate and {} duplicate faces dropped{}{}{})",
            t.vertices,
            t.faces,
            self.input_vertices,
            self.input_faces,
            self.merged_vertices,
            self.unused_vertices,
            self.degenerate_faces,
            self.duplicate_faces,
            if self.caps_flipped > 0 { format!(", {} zero-area faces flipped away", self.caps_flipped) } else { String::new() },
            if self.faces_reoriented > 0 { format!(", {} faces reoriented", self.faces_reoriented) } else { String::new() },
            if self.flipped { ", orientation flipped" } else { "" }
        )?;
        write!(
            f,
            "; {} components, {}",
            t.components,
            if t.closed { "closed" } else { "open" }
        )?;
        if let Some(g) = t.genus {
            write!(f, ", genus {g}")?;
        }
        if !self.self_intersections.complete {
            write!(f, "; self-intersection check stopped at its work cap")?;
        }
        for d in self.defects() {
            write!(f, "; {d}")?;
        }
        Ok(())
    }
}
