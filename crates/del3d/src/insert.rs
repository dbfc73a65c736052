//! Insertion of a single point: [`Triangulation::insert`] and its change report.

use glam::DVec3;

use crate::rng::XorShift;
use crate::storage::NONE;
use crate::{Del3dError, TetId, Triangulation, VertexId};

/// Reusable change report of one insertion/removal.
///
/// Consumers process `removed` first, then `created`; an id reused within one operation appears
/// in both lists.
#[derive(Default, Clone, Debug)]
pub struct Changes {
    /// Tetrahedra that no longer exist (dead after the operation unless reused in `created`).
    pub removed: Vec<TetId>,
    /// Tetrahedra created by the operation.
    pub created: Vec<TetId>,
    /// Vertices that were vertices of the triangulation before the operation and are hidden
    /// after it (weighted triangulations only: a heavier neighbour's power cell swallowed
    /// theirs). A new point that is hidden at once is not listed: the insertion returns
    /// [`InsertOutcome::Hidden`] for it.
    pub hidden: Vec<VertexId>,
    /// Hidden vertices that are vertices of the triangulation again after the operation (a
    /// removal freed their place).
    pub revealed: Vec<VertexId>,
}

impl Changes {
    pub(crate) fn clear(&mut self) {
        self.removed.clear();
        self.created.clear();
        self.hidden.clear();
        self.revealed.clear();
    }
}

/// Result of an insertion.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum InsertOutcome {
    /// A new vertex was created.
    Inserted(VertexId),
    /// An existing vertex (possibly a hidden one) sits at exactly that point; nothing changed,
    /// whatever the weights.
    Duplicate(VertexId),
    /// The weighted point was stored as a new vertex id but is hidden: no power cell (it is in
    /// conflict with no tetrahedron), so no tetrahedron changed. A later removal may reveal it.
    Hidden(VertexId),
}

impl Triangulation {
    /// Inserts `p`, walking from `hint` (default: a tet of the last inserted vertex).
    /// `changes` is cleared first, then lists the removed and created tetrahedra.
    ///
    /// # Errors
    /// [`Del3dError::NonFinitePoint`] for NaN / infinite coordinates.
    ///
    /// # Guarantees
    /// After the call the triangulation is the perturbed Delaunay triangulation of its vertices.
    /// An exact duplicate of an existing vertex changes nothing and returns
    /// [`InsertOutcome::Duplicate`]. In a weighted triangulation ([`Triangulation::is_weighted`])
    /// this is [`Triangulation::insert_weighted`] with weight 0: the point may be hidden.
    pub fn insert(
        &mut self,
        p: DVec3,
        hint: Option<TetId>,
        changes: &mut Changes,
    ) -> Result<InsertOutcome, Del3dError> {
        changes.clear();
        if self.weighted {
            return self.insert_weighted_impl(p, 0.0, hint, Some(changes));
        }
        self.insert_impl(p, hint, Some(changes))
    }

    pub(crate) fn insert_impl(
        &mut self,
        p: DVec3,
        hint: Option<TetId>,
        changes: Option<&mut Changes>,
    ) -> Result<InsertOutcome, Del3dError> {
        self.check_new_point(p)?;
        if self.dim < 3 {
            return Ok(self.insert_low_dim(p, 0.0, changes));
        }
        let t0 = match self.locate_new_point(p, hint) {
            Ok(t0) => t0,
            Err(v) => return Ok(InsertOutcome::Duplicate(v)),
        };
        let v = self.push_vertex(p);
        self.insert_vertex_at(v, t0);
        if let Some(ch) = changes {
            ch.removed.extend(self.cavity.iter().map(|&t| TetId(t)));
            ch.created.extend(self.new_tets.iter().map(|&t| TetId(t)));
        }
        Ok(InsertOutcome::Inserted(VertexId(v)))
    }

    /// The checks every insertion makes first: finite coordinates, room for one more id.
    #[inline]
    pub(crate) fn check_new_point(&self, p: DVec3) -> Result<(), Del3dError> {
        if !p.is_finite() {
            return Err(Del3dError::NonFinitePoint {
                index: None,
                point: p,
            });
        }
        if self.points.len() >= (u32::MAX - 2) as usize {
            return Err(Del3dError::CapacityExceeded);
        }
        Ok(())
    }

    /// The tet containing `p`, walking from `hint` (else the last tet, else the infinite
    /// one); `Err(v)` when a vertex of that tet is exactly at `p`.
    #[inline]
    pub(crate) fn locate_new_point(
        &mut self,
        p: DVec3,
        hint: Option<TetId>,
    ) -> Result<u32, VertexId> {
        let mut start = match hint {
            Some(t) if self.is_tet_alive(t) => t.0,
            _ => self.last_tet,
        };
        if start == NONE || !self.is_tet_alive(TetId(start)) {
            start = self.inf_tet;
        }
        let mut rng = XorShift(self.rng);
        let t0 = self.walk(p, start, &mut rng);
        self.rng = rng.0;
        if !self.is_infinite_tet(TetId(t0)) {
            for &v in &self.tets[t0 as usize].v {
                if self.points[v as usize] == p {
                    return Err(VertexId(v));
                }
            }
        }
        Ok(t0)
    }
}
