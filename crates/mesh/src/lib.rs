//! The indexed triangle mesh every surfmesh crate shares: [`TriMesh`], its clean-up
//! operations (welding, degenerate and duplicate face removal), its one edge
//! adjacency table ([`EdgeTable`]) and its diagnostics ([`TopologyReport`],
//! [`QualityReport`], [`MeshDefect`], [`MeshSummary`]).
//!
//! It depends on `glam` and `thiserror` only, so that reading and writing mesh files
//! (`meshio`) does not pull in the geometry oracles, their BVH and rayon.
//!
//! ```
//! use glam::DVec3;
//! use mesh::{EdgeTable, TriMesh};
//!
//! // A tetrahedron, outward oriented.
//! let mesh = TriMesh::new(
//!     vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
//!     vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
//! );
//! let topo = mesh.topology();
//! assert!(topo.closed && topo.edge_manifold && topo.vertex_manifold);
//! assert_eq!(topo.genus, Some(0));
//! assert!(mesh.validate().is_ok());
//! // Every edge has two faces, traversed in opposite directions.
//! let edges = EdgeTable::new(mesh.num_vertices(), &mesh.triangles);
//! assert_eq!(edges.len(), 6);
//! assert!((0..6).all(|e| edges.directions(e) == (1, 1)));
//! let summary = mesh.summary();
//! assert!((summary.quality.mean_angle_deg - 60.0).abs() < 1e-9);
//! ```

#![warn(missing_docs)]

pub mod aabb;
pub mod cone_points;
pub mod defect;
pub mod edges;
pub mod feature_resolution;
pub mod features;
pub mod geometry;
pub mod quality;
pub mod repair;
pub mod segment_grid;
pub mod summary;
pub mod t_junctions;
pub mod topology;
pub mod trimesh;
pub mod union_find;
pub mod winding;

pub use aabb::Aabb;
pub use defect::MeshDefect;
pub use edges::{EdgeTable, EdgeUse};
pub use features::{detect_features, FeatureCurve, FeatureOptions, Features};
pub use quality::QualityReport;
pub use segment_grid::SegmentGrid;
pub use summary::MeshSummary;
pub use topology::TopologyReport;
pub use trimesh::TriMesh;
pub use union_find::UnionFind;
