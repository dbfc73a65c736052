//! Refinement as stages and one driver.
//!
//! A [`Stage`] keeps its own candidates (a queue of facets, vertices or
//! Voronoi facets), finds its next violation and proposes an [`Operation`]
//! (a point to insert or a vertex to remove). The [`Driver`] owns the order
//! between stages — after every step it starts again from the first, so a
//! stage runs only when those before it have nothing to do — and everything
//! that is not a stage's business: the vertex budget, cancellation, progress,
//! applying the operations, handing every change report to every stage, the
//! stop reasons, and the end of the run ([`Driver::finish`]).
//!
//! A new stage is a new type implementing [`Stage`], put into an algorithm's
//! list at its priority.

mod driver;
mod finish;
mod queue;
mod stage;

#[cfg(test)]
mod tests;

pub(crate) use driver::Driver;
pub(crate) use driver::CANCELLED;
pub(crate) use finish::RunEnd;
pub(crate) use queue::DedupQueue;
pub(crate) use stage::{count_insertions, Insertion, Operation, Refinement, Stage, StepPlan};

use del3d::{InsertOutcome, VertexId};
use oracle::Surface;

use crate::restricted::RestrictedDelaunay;
use crate::MeshingError;

/// DelSmSurf1 refines the restricted Delaunay triangulation itself.
impl<S: Surface + ?Sized> Refinement for RestrictedDelaunay<'_, S> {
    fn num_vertices(&self) -> usize {
        self.triangulation().num_vertices()
    }
    fn num_restricted_facets(&self) -> usize {
        RestrictedDelaunay::num_restricted_facets(self)
    }
    fn begin_batch(&mut self) {
        RestrictedDelaunay::begin_batch(self)
    }
    fn insert_deferred(&mut self, ins: &Insertion) -> Result<bool, MeshingError> {
        let out = RestrictedDelaunay::insert_deferred(self, ins.point, ins.hint)?;
        Ok(matches!(out, InsertOutcome::Inserted(_)))
    }
    fn remove_deferred(&mut self, v: VertexId) -> Result<(), MeshingError> {
        RestrictedDelaunay::remove_deferred(self, v)
    }
    fn finish_batch(&mut self) {
        RestrictedDelaunay::finish_batch(self)
    }
    fn mark_stuck(&mut self, slot: u32) {
        RestrictedDelaunay::mark_stuck(self, slot)
    }
}
