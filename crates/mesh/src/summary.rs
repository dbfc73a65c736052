//! [`MeshSummary`]: everything a report says about a mesh, computed in one pass.

use crate::aabb::Aabb;
use crate::quality::QualityReport;
use crate::topology::TopologyReport;
use crate::trimesh::TriMesh;

/// Counts, topology, quality and box of a mesh, as [`TriMesh::summary`] computes
/// them: a mesher describes its output once and every report reads this.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshSummary {
    /// Stored positions (used or not).
    pub vertices: usize,
    /// Triangles.
    pub faces: usize,
    /// [`TriMesh::topology`].
    pub topology: TopologyReport,
    /// [`TriMesh::quality`].
    pub quality: QualityReport,
    /// [`TriMesh::bbox`].
    pub bbox: Aabb,
}

impl MeshSummary {
    /// Edge- and vertex-manifold.
    pub fn manifold(&self) -> bool {
        self.topology.edge_manifold && self.topology.vertex_manifold
    }
}

impl TriMesh {
    /// [`MeshSummary`] of this mesh.
    pub fn summary(&self) -> MeshSummary {
        MeshSummary {
            vertices: self.positions.len(),
            faces: self.triangles.len(),
            topology: self.topology(),
            quality: self.quality(),
            bbox: self.bbox(),
        }
    }
}
