//! Identifiers of vertices, tetrahedra and facets.

use crate::storage::INF;

/// Index of a vertex. [`VertexId::INFINITE`] is the vertex at infinity.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VertexId(pub u32);

/// Index of a tetrahedron (finite or infinite).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TetId(pub u32);

impl VertexId {
    /// The vertex at infinity (`u32::MAX`).
    pub const INFINITE: VertexId = VertexId(u32::MAX);
    /// True for the vertex at infinity.
    #[inline]
    pub fn is_infinite(self) -> bool {
        self.0 == INF
    }
    /// The index as `usize`.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl TetId {
    /// "No tetrahedron" (returned by [`Triangulation::locate`](crate::Triangulation::locate) while `dimension() < 3`).
    pub const NONE: TetId = TetId(u32::MAX);
    /// The index as `usize`.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A facet = the face of tet `tet` opposite its local vertex `lf` (0..4).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Facet {
    /// The tetrahedron.
    pub tet: TetId,
    /// Local index (0..4) of the vertex opposite the facet.
    pub lf: u8,
}
