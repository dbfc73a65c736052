//! The error type of the triangulation.

use glam::DVec3;

use crate::VertexId;

/// Errors of the triangulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Del3dError {
    /// A point with NaN or infinite coordinates.
    #[error("point {index:?} has non-finite coordinates ({}, {}, {})", point.x, point.y, point.z)]
    NonFinitePoint {
        /// Index in the input slice (`None` for a single [`Triangulation::insert`](crate::Triangulation::insert)).
        index: Option<usize>,
        /// The offending coordinates.
        point: DVec3,
    },
    /// A weight that is NaN or infinite.
    #[error("weight {weight} is not finite")]
    NonFiniteWeight {
        /// The offending weight.
        weight: f64,
    },
    /// The vertex does not exist, was removed, or is the infinite vertex.
    #[error("invalid vertex {0:?} (not a live finite vertex)")]
    InvalidVertex(VertexId),
    /// An internal invariant failed (a bug); the triangulation was left unchanged.
    #[error("internal error: {0}")]
    Internal(&'static str),
    /// Too many points or tetrahedra for 32-bit indices.
    #[error("capacity exceeded (32-bit indices)")]
    CapacityExceeded,
}
