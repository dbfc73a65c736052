//! The triangle mesh types, which live in the `mesh` crate; re-exported here so that
//! `oracle::trimesh::*` paths keep working.

pub(crate) use mesh::UnionFind;
pub use mesh::{MeshDefect, QualityReport, TopologyReport, TriMesh};
