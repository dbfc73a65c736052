//! DelSmSurf1's coverage stage: once the criteria and the manifold repair
//! hold, every part of the surface must be near a sample of the output. A
//! witness (an even spread of surface points, sampled once per run) far
//! from all samples lies on a piece the restricted triangulation never saw — a
//! thin tube crossing a big Voronoi facet — and is inserted. So is a witness
//! whose nearest sample is on no restricted facet (a *lonely* sample: a point
//! of a tube thinner than the spacing around it, whose Voronoi edges miss the
//! tube): the piece is seen but not yet meshed, and the sample must get denser
//! there until it is.

use del3d::VertexId;
use glam::DVec3;
use oracle::Surface;

use crate::params::SizeBound;
use crate::refine::{Insertion, Operation, Stage, StepPlan};
use crate::restricted::RestrictedDelaunay;

/// Surface points that every correct sample must come near: an even spread
/// over the whole surface, every component included (oracle's octree sampler).
pub(super) struct Coverage {
    witnesses: Vec<DVec3>,
    hint: Option<del3d::TetId>,
    scratch: Vec<del3d::TetId>,
}

impl Coverage {
    /// A witness is uncovered when its nearest sample is farther than this
    /// many size bounds (a restricted Voronoi cell whose balls all meet the
    /// size bound stays within about one bound of its site).
    const SLACK: f64 = 2.0;

    /// Coverage of `witnesses` (an even spread over the whole surface, every component
    /// included: oracle's octree sampler).
    pub(super) fn new(witnesses: Vec<DVec3>) -> Self {
        Coverage {
            witnesses,
            hint: None,
            scratch: Vec::new(),
        }
    }

    /// Witnesses farther than `SLACK` size bounds from every sample, farthest
    /// first, none of them within the size bound of an earlier one (so one
    /// missed piece gets one new point per pass, not dozens); then witnesses
    /// whose nearest sample is lonely (on no restricted facet, unweighted) and
    /// at least `min_size` away, each at least half that distance from an
    /// earlier one, so the spacing there halves pass by pass. A witness is
    /// proposed at most once: the chosen ones leave the list, so the passes end
    /// even where an insertion is refused (a witness inside a protecting ball is
    /// hidden by it, and would otherwise be found uncovered again forever).
    fn uncovered<S: Surface + ?Sized>(
        &mut self,
        rd: &RestrictedDelaunay<'_, S>,
        size_at: &dyn Fn(DVec3) -> Option<f64>,
        min_size: f64,
    ) -> Vec<DVec3> {
        let dt = rd.triangulation();
        let lonely = |v: VertexId| rd.vertex_facets(v).is_empty() && dt.weight(v) == 0.0;
        // (distance, witness index, exclusion radius)
        let mut far: Vec<(f64, usize, f64)> = Vec::new();
        let mut unmeshed: Vec<(f64, usize, f64)> = Vec::new();
        for (i, &w) in self.witnesses.iter().enumerate() {
            let Some(h) = size_at(w) else { continue };
            // Most witnesses have a meshed vertex of their own tet close enough,
            // and nearest among the tet's; only the others need the walk to their
            // true nearest sample.
            let t = dt.locate(w, self.hint);
            self.hint = Some(t);
            let closest_of_tet = dt
                .tet_vertices(t)
                .into_iter()
                .filter(|v| !v.is_infinite())
                .map(|v| (v, (dt.point(v) - w).length()))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if closest_of_tet.is_some_and(|(v, d)| d <= Self::SLACK * h && !lonely(v)) {
                continue;
            }
            let (v, d) = nearest_vertex(dt, w, Some(t), &mut self.scratch);
            if d > Self::SLACK * h {
                far.push((d, i, Self::SLACK * h));
            } else if lonely(v) && d >= min_size {
                unmeshed.push((d, i, 0.5 * d));
            }
        }
        far.sort_by(|a, b| b.0.total_cmp(&a.0));
        unmeshed.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut chosen: Vec<(DVec3, f64)> = Vec::new();
        let mut proposed = vec![false; self.witnesses.len()];
        for (_, i, r) in far.into_iter().chain(unmeshed) {
            let w = self.witnesses[i];
            if chosen.iter().all(|&(c, rc)| (c - w).length() > r.max(rc)) {
                chosen.push((w, r));
                proposed[i] = true;
            }
        }
        let mut keep = proposed.iter().map(|p| !p);
        self.witnesses.retain(|_| keep.next().unwrap_or(true));
        chosen.into_iter().map(|(w, _)| w).collect()
    }
}

/// The sample vertex nearest to `p` and its distance: locate `p`, then walk
/// the Delaunay graph greedily (it contains the nearest-neighbour graph, so
/// the walk ends at the true nearest vertex).
fn nearest_vertex(
    dt: &del3d::Triangulation,
    p: DVec3,
    hint: Option<del3d::TetId>,
    scratch: &mut Vec<del3d::TetId>,
) -> (VertexId, f64) {
    let t = dt.locate(p, hint);
    let mut best = dt
        .tet_vertices(t)
        .into_iter()
        .filter(|v| !v.is_infinite())
        .map(|v| (v, (dt.point(v) - p).length_squared()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a located tet has a finite vertex");
    loop {
        dt.incident_tets(best.0, scratch);
        let mut improved = false;
        for &t in scratch.iter() {
            for u in dt.tet_vertices(t) {
                if u.is_infinite() {
                    continue;
                }
                let d2 = (dt.point(u) - p).length_squared();
                if d2 < best.1 {
                    best = (u, d2);
                    improved = true;
                }
            }
        }
        if !improved {
            return (best.0, best.1.sqrt());
        }
    }
}

/// The coverage stage: one pass inserts every uncovered witness, each with
/// its own change report.
pub(super) struct CoverageStage {
    coverage: Coverage,
    size: Option<SizeBound>,
    min_size: f64,
    /// The pass's witnesses not yet proposed, farthest first.
    pending: std::vec::IntoIter<DVec3>,
    /// Witnesses found by the pass, and how many were proposed.
    pass_len: usize,
    proposed: usize,
    inserted: usize,
}

impl CoverageStage {
    pub fn new(coverage: Coverage, size: Option<SizeBound>, min_size: f64) -> Self {
        CoverageStage {
            coverage,
            size,
            min_size,
            pending: Vec::new().into_iter(),
            pass_len: 0,
            proposed: 0,
            inserted: 0,
        }
    }
}

impl<S: Surface + ?Sized> Stage<RestrictedDelaunay<'_, S>> for CoverageStage {
    fn name(&self) -> &'static str {
        "coverage"
    }

    fn plan(&mut self, rd: &RestrictedDelaunay<'_, S>) -> StepPlan {
        let size = &self.size;
        let missed =
            self.coverage
                .uncovered(rd, &|p| size.as_ref().map(|s| s.at(p)), self.min_size);
        if missed.is_empty() {
            return StepPlan::Idle;
        }
        self.pass_len = missed.len();
        self.proposed = 0;
        self.pending = missed.into_iter();
        StepPlan::Sequence
    }

    fn next_violation(&mut self, _rd: &RestrictedDelaunay<'_, S>) -> Option<Operation> {
        let point = self.pending.next()?;
        self.proposed += 1;
        Some(Operation::Insert(Insertion {
            point,
            normal: DVec3::ZERO,
            hint: None,
            slot: None,
        }))
    }

    fn applied(&mut self, _op: &Operation) {
        self.inserted += 1;
    }

    fn budget_stop(&self, max_vertices: usize, _queued: usize, _op: &Operation) -> Option<String> {
        // Stop when the budget leaves no room for the pass at all (the pass
        // would find the same witnesses forever); a pass cut short leaves
        // the reason to the stage that runs next.
        (self.proposed == 1).then(|| {
            format!(
                "vertex budget of {max_vertices} reached with {} parts of the surface not yet sampled",
                self.pass_len
            )
        })
    }

    fn changes(&self) -> usize {
        self.inserted
    }
}
