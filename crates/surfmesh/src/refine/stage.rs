//! What a refinement stage is: a source of violations, in the driver's terms.

use del3d::{TetId, VertexId};
use glam::DVec3;

use crate::report::Report;
use crate::MeshingError;

/// A point a stage asks to insert.
#[derive(Copy, Clone, Debug)]
pub(crate) struct Insertion {
    /// Where.
    pub point: DVec3,
    /// The surface normal there, for stages that keep one per vertex (zero
    /// when unknown or unused).
    pub normal: DVec3,
    /// A tet near the point, to start the kernel's walk from.
    pub hint: Option<TetId>,
    /// The restricted facet the point refines: marked stuck when the point
    /// (and the stage's fallback) already is a vertex, so no stage retries it.
    pub slot: Option<u32>,
}

/// What a stage asks the driver to do to the triangulation.
#[derive(Copy, Clone, Debug)]
pub(crate) enum Operation {
    /// Insert a point.
    Insert(Insertion),
    /// Remove a vertex.
    Remove(VertexId),
}

/// How a stage's next step runs, decided when its turn comes.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum StepPlan {
    /// Nothing to do: the driver asks the next stage.
    Idle,
    /// The stage cannot go on and the run must stop, for this reason.
    Stop(String),
    /// One operation (duplicate or not), then the driver starts again from
    /// the first stage.
    Single,
    /// Insertions until this many changed the triangulation (duplicates do
    /// not count) or the stage has no more, tested against the surface
    /// together: one change report for the whole batch.
    Batch(usize),
    /// Operations one at a time, each with its own change report, until the
    /// stage has no more.
    Sequence,
}

/// The state a driver refines: a restricted Delaunay triangulation and
/// whatever an algorithm keeps beside it.
pub(crate) trait Refinement {
    /// Vertices counted against the vertex budget.
    fn num_vertices(&self) -> usize;
    /// Current restricted facets (for progress).
    fn num_restricted_facets(&self) -> usize;
    /// Start a batch (see [`crate::restricted::RestrictedDelaunay::begin_batch`]).
    fn begin_batch(&mut self);
    /// Insert inside a batch; `Ok(false)` when the point already is a vertex.
    fn insert_deferred(&mut self, insertion: &Insertion) -> Result<bool, MeshingError>;
    /// Remove a vertex inside a batch.
    fn remove_deferred(&mut self, v: VertexId) -> Result<(), MeshingError>;
    /// End a batch: its new restricted facets become known.
    fn finish_batch(&mut self);
    /// Never refine the restricted facet in `slot` again.
    fn mark_stuck(&mut self, slot: u32);
}

/// One refinement stage (CGAL's `Mesher_level`): it keeps its own work
/// (queues of candidates), finds its next violation, proposes the operation
/// that repairs it, and reacts to what every operation changed.
///
/// The driver serves the stages in priority order: after each step it starts
/// again from the first stage, so a stage only runs when all those before it
/// have nothing to do. Every stage of a run sees every change report.
pub(crate) trait Stage<M: ?Sized> {
    /// The stage's name: its insertion count's key in [`Report::insertions`].
    fn name(&self) -> &'static str;

    /// Fill the stage's queues from the whole triangulation (when its phase
    /// starts).
    fn rescan(&mut self, _mesh: &M) {}

    /// How the next step runs. Called when the stage's turn comes; may do
    /// the search itself (and keep its result for [`Self::next_violation`]).
    fn plan(&mut self, mesh: &M) -> StepPlan;

    /// The next violation and the operation that repairs it; `None` when the
    /// stage has none left (stale queue entries are dropped here).
    fn next_violation(&mut self, mesh: &M) -> Option<Operation>;

    /// Another point to try when `insertion` turned out to be a vertex
    /// already.
    fn fallback(&mut self, _mesh: &M, _insertion: &Insertion) -> Option<DVec3> {
        None
    }

    /// The last proposed operation changed the triangulation.
    fn applied(&mut self, op: &Operation);

    /// React to the change report of the last operation or batch (the
    /// restricted facets it created, the vertices whose facets changed, and
    /// what `M` records of it).
    fn react(&mut self, _mesh: &M) {}

    /// Candidates waiting (for progress and stop messages).
    fn queued(&self) -> usize {
        0
    }

    /// The stop reason when the vertex budget is reached with this stage's
    /// `op` waiting (`queued` candidates of all stages left); `None` ends the
    /// step quietly, leaving the reason to the stage that runs next.
    fn budget_stop(&self, max_vertices: usize, queued: usize, op: &Operation) -> Option<String>;

    /// Candidates dropped because their ball or point was below the minimum
    /// size.
    fn below_min_size(&self) -> usize {
        0
    }

    /// Operations of this stage that changed the triangulation.
    fn changes(&self) -> usize;

    /// Add the stage's insertion counts to the report (by default its
    /// changes under its name).
    fn report(&self, report: &mut Report) {
        count_insertions(report, self.name(), self.changes());
    }
}

/// Add `n` insertions for `name`, leaving the report without an entry when
/// there were none.
pub(crate) fn count_insertions(report: &mut Report, name: &str, n: usize) {
    if n > 0 {
        *report.insertions.entry(name.into()).or_default() += n;
    }
}
