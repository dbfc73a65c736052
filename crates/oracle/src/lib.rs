//! Surface oracles for restricted Delaunay meshing.
//!
//! Every meshing algorithm in surfmesh asks the same questions of a surface:
//! where does this Voronoi edge cross you, what is your normal there, how
//! large may a triangle be here. This crate answers them behind one trait,
//! [`Surface`], for implicit surfaces and for triangle meshes, plus the
//! capability traits [`FeatureSize`] and [`TopologyOracle`].

#![warn(missing_docs)]

mod clearance_grid;
pub mod implicit;
pub mod lfs;
pub mod mesh_surface;
pub mod solid_creases;
pub mod surface;
pub mod topology;
pub mod trimesh;
pub mod winding;
mod winding_films;
pub mod winding_solid;

pub use implicit::{ImplicitParams, ImplicitSurface};
pub use lfs::{
    sample_surface, ConstantFeatureSize, ExactFeatureSize, LfsError, LfsParams, PoleFeatureSize,
};
pub use mesh_surface::{
    InputDefect, InputRefusal, MeshInputReport, MeshSurface, MeshSurfaceError, MeshSurfaceParams,
    SelfIntersectionReport,
};
pub use solid_creases::{crease_features, CreaseOptions, CreaseReport};
pub use surface::{
    Aabb, Crossing, CrossingKind, FeatureSize, KnownTopology, Surface, TopologyOracle,
};
pub use trimesh::{MeshDefect, QualityReport, TopologyReport, TriMesh};
pub use winding_solid::WindingSolid;
