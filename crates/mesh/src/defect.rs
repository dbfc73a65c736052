//! [`MeshDefect`]: why a mesh is unusable or not a valid closed, oriented 2-manifold,
//! and [`TriMesh::validate`], which finds the first one.

use glam::DVec3;
use thiserror::Error;

use crate::edges::EdgeTable;
use crate::trimesh::TriMesh;

/// A defect that makes a mesh unusable or not a valid closed, oriented 2-manifold.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum MeshDefect {
    /// A triangle refers to a vertex that does not exist.
    #[error("face {face} corner {corner} refers to vertex {index}, but the mesh has {num_vertices} vertices")]
    IndexOutOfRange {
        /// Index of the triangle.
        face: usize,
        /// Corner (0..3) of the triangle.
        corner: usize,
        /// The offending vertex index.
        index: u32,
        /// Number of vertices of the mesh.
        num_vertices: usize,
    },
    /// A vertex position has a NaN or infinite coordinate.
    #[error("vertex {vertex} has a non-finite position {position:?}")]
    NonFinitePosition {
        /// Index of the vertex.
        vertex: usize,
        /// Its position.
        position: DVec3,
    },
    /// The mesh has no triangles.
    #[error("the mesh has no triangles")]
    Empty,
    /// The mesh has boundary edges (edges used by one triangle only).
    #[error("the mesh is open: {boundary_edges} boundary edges in {boundary_loops} loops, e.g. edge {example:?}")]
    Open {
        /// Number of boundary edges.
        boundary_edges: usize,
        /// Number of boundary loops.
        boundary_loops: usize,
        /// One boundary edge (vertex indices).
        example: [u32; 2],
    },
    /// An edge is shared by more than two triangles.
    #[error("edge {edge:?} is shared by {faces} faces ({count} non-manifold edges in total)")]
    NonManifoldEdge {
        /// The edge (vertex indices, smaller first).
        edge: [u32; 2],
        /// Number of triangles using it.
        faces: usize,
        /// Number of non-manifold edges in the mesh.
        count: usize,
    },
    /// The triangles around a vertex form more than one fan (a bow-tie / pinch vertex).
    #[error("vertex {vertex} is non-manifold: its faces form {fans} fans ({count} such vertices in total)")]
    NonManifoldVertex {
        /// The vertex.
        vertex: u32,
        /// Number of separate fans around it.
        fans: usize,
        /// Number of non-manifold vertices in the mesh.
        count: usize,
    },
    /// An interior edge is used twice in the same direction (neighbouring faces disagree on orientation).
    #[error("faces disagree on orientation across edge {edge:?} ({count} such edges in total)")]
    InconsistentOrientation {
        /// The edge (vertex indices, smaller first).
        edge: [u32; 2],
        /// Number of inconsistently oriented edges.
        count: usize,
    },
    /// The mesh is consistently oriented but its normals point inward (negative signed volume).
    #[error("the mesh is oriented inward (signed volume {signed_volume})")]
    InwardOriented {
        /// The signed volume, which is not positive.
        signed_volume: f64,
    },
}

impl TriMesh {
    /// Checks that the mesh is a closed, edge- and vertex-manifold, consistently and
    /// outward oriented surface with valid indices and finite positions.
    ///
    /// # Errors
    /// The first defect found, in the order: indices/positions, empty, open,
    /// non-manifold edge, non-manifold vertex, inconsistent orientation, inward orientation.
    pub fn validate(&self) -> Result<(), MeshDefect> {
        self.check_indices()?;
        if self.triangles.is_empty() {
            return Err(MeshDefect::Empty);
        }
        let topo = self.topology();
        let table = EdgeTable::new(self.positions.len(), &self.triangles);
        if !topo.closed {
            let example = table.open_edges().next().map_or([0, 0], |e| table.edge(e));
            return Err(MeshDefect::Open {
                boundary_edges: topo.boundary_edges,
                boundary_loops: topo.boundary_loops,
                example,
            });
        }
        if !topo.edge_manifold {
            let (edge, faces) = (0..table.len() as u32)
                .find(|&e| table.uses(e).len() > 2)
                .map_or(([0, 0], 0), |e| (table.edge(e), table.uses(e).len()));
            return Err(MeshDefect::NonManifoldEdge {
                edge,
                faces,
                count: topo.non_manifold_edges,
            });
        }
        if !topo.vertex_manifold {
            let vertex = topo.non_manifold_vertex_list[0];
            let fans = self.fans_per_vertex()[vertex as usize] as usize;
            return Err(MeshDefect::NonManifoldVertex {
                vertex,
                fans,
                count: topo.non_manifold_vertices,
            });
        }
        if !topo.consistently_oriented {
            let edge = (0..table.len() as u32)
                .find(|&e| {
                    let (f, b) = table.directions(e);
                    f + b == 2 && f != 1
                })
                .map_or([0, 0], |e| table.edge(e));
            return Err(MeshDefect::InconsistentOrientation {
                edge,
                count: topo.misoriented_edges,
            });
        }
        if !topo.outward {
            return Err(MeshDefect::InwardOriented {
                signed_volume: topo.signed_volume,
            });
        }
        Ok(())
    }
}
