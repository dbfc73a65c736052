//! DelSmSurf1's criteria stage: restricted facets whose surface Delaunay
//! balls are too large, too skinny or too far from the surface (and, with
//! the dual-edge check, facets whose dual Voronoi edge meets the surface more
//! than once), worst first, inserted in batches whose new facets are tested
//! in parallel.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::Arc;

use glam::DVec3;
use oracle::Surface;
use rayon::prelude::*;

use crate::criteria::{FacetCriterion, FacetView};
use crate::geometry::triangle_circumcenter;
use crate::params::{ResolvedDelSmSurf1, SizeBound};
use crate::refine::{Insertion, Operation, Stage, StepPlan};
use crate::report::Report;
use crate::restricted::RestrictedDelaunay;

/// Largest number of insertions whose new facets are tested together.
const MAX_BATCH: usize = 64;

/// Below this many new facets, criteria are evaluated sequentially.
const PARALLEL_EVALUATION: usize = 256;

/// A refinement candidate: a restricted facet, the ball center to insert and
/// why. Ordered by badness so the heap pops the worst facet first.
#[derive(Copy, Clone, Debug)]
struct Candidate {
    badness: f64,
    slot: u32,
    stamp: u32,
    center: DVec3,
    reason: usize,
}

impl PartialEq for Candidate {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Candidate {}
impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Candidate {
    fn cmp(&self, other: &Self) -> Ordering {
        self.badness
            .total_cmp(&other.badness)
            .then(self.slot.cmp(&other.slot))
    }
}

/// The criteria of a run, built from its parameters.
pub(crate) struct CriteriaSet {
    pub criteria: Vec<Arc<dyn FacetCriterion>>,
    /// The size bound in force (the parameters', or the default one).
    pub size: Option<SizeBound>,
    pub min_size: f64,
    /// Refine facets whose dual edge meets the surface more than once.
    pub check_dual_edges: bool,
}

impl CriteriaSet {
    /// The criteria, size bound and guards of a run, from its resolved
    /// parameters (defaults and checks are applied in [`crate::params`]).
    pub fn new(params: &ResolvedDelSmSurf1) -> Self {
        CriteriaSet {
            criteria: params.criteria(),
            size: params.size.clone(),
            min_size: params.min_size,
            check_dual_edges: params.check_dual_edges,
        }
    }

    /// Reason index of VorEdge insertions (after the criteria's own).
    fn vor_edge_reason(&self) -> usize {
        self.criteria.len()
    }

    /// Names of the insertion reasons, indexed like `Candidate::reason`.
    fn reason_names(&self) -> Vec<&'static str> {
        let mut names: Vec<&'static str> = self.criteria.iter().map(|c| c.name()).collect();
        names.push("vor_edge");
        names
    }

    /// The worst violation of any criterion by the facet in `slot`, and the
    /// ball center to insert for it (the largest bad ball).
    fn evaluate<S: Surface + ?Sized>(
        &self,
        rd: &RestrictedDelaunay<'_, S>,
        slot: u32,
        skipped: &mut usize,
    ) -> Option<Candidate> {
        let f = rd.facet(slot)?;
        if f.stuck {
            return None;
        }
        let dt = rd.triangulation();
        // A ball of non-positive power radius lies inside the protecting balls of the
        // facet's vertices: its center is no place for a point (it would be hidden, or eat
        // into a ball). Such facets sit between protecting balls and are left as they are.
        if f.balls.iter().any(|b| b.squared_radius <= 0.0) {
            return None;
        }
        let corners = f.vertices.map(|v| dt.point(v));
        let weights = f.vertices.map(|v| dt.weight(v));
        let mut best: Option<(f64, usize)> = None;
        let mut center = None;
        let mut center_r2 = -1.0;
        for ball in &f.balls {
            let view = FacetView {
                corners,
                weights,
                ball,
            };
            for (ci, c) in self.criteria.iter().enumerate() {
                if c.ball_independent() && !std::ptr::eq(ball, f.largest_ball()) {
                    continue;
                }
                if let Some(b) = c.badness(&view) {
                    if best.is_none_or(|(bb, _)| b > bb) {
                        best = Some((b, ci));
                    }
                    let target = if c.ball_independent() {
                        f.largest_ball()
                    } else {
                        ball
                    };
                    if target.squared_radius > center_r2 {
                        center_r2 = target.squared_radius;
                        center = Some(target.center);
                    }
                }
            }
        }
        // VorEdge (the topological ball property for Voronoi edges): a dual
        // edge that meets the surface twice or tangentially means the sample
        // misses local topology. Queued behind every criterion violation.
        if self.check_dual_edges && (f.balls.len() > 1 || f.balls.iter().any(|b| b.tangential)) {
            let b = f.largest_ball();
            if b.squared_radius > center_r2 {
                center_r2 = b.squared_radius;
                center = Some(b.center);
            }
            let other = best.map_or(1.0, |(bb, _)| bb);
            best = Some((other.max(1.0 + 1e-9), self.vor_edge_reason()));
        }
        let (badness, reason) = best?;
        if center_r2.sqrt() < self.min_size {
            *skipped += 1;
            return None;
        }
        Some(Candidate {
            badness,
            slot,
            stamp: f.stamp,
            center: center?,
            reason,
        })
    }
}

/// The criteria stage: a heap of candidates, refilled from every change
/// report.
pub(super) struct CriteriaStage {
    criteria: CriteriaSet,
    heap: BinaryHeap<Candidate>,
    /// Candidates dropped below the minimum size.
    skipped: usize,
    /// Insertions per reason (indexed like `Candidate::reason`), folded into
    /// the report at the end rather than looked up by name per insertion.
    by_reason: Vec<usize>,
    /// The reason of the candidate last proposed.
    last_reason: usize,
}

impl CriteriaStage {
    pub fn new(criteria: CriteriaSet) -> Self {
        let n = criteria.reason_names().len();
        CriteriaStage {
            criteria,
            heap: BinaryHeap::new(),
            skipped: 0,
            by_reason: vec![0; n],
            last_reason: 0,
        }
    }

    /// Candidates dropped below the minimum size.
    pub fn skipped(&self) -> usize {
        self.skipped
    }
}

impl<S: Surface + ?Sized> Stage<RestrictedDelaunay<'_, S>> for CriteriaStage {
    fn name(&self) -> &'static str {
        "criteria"
    }

    fn rescan(&mut self, rd: &RestrictedDelaunay<'_, S>) {
        let all: Vec<u32> = rd.facets().map(|(s, _)| s).collect();
        for s in all {
            if let Some(c) = self.criteria.evaluate(rd, s, &mut self.skipped) {
                self.heap.push(c);
            }
        }
    }

    fn plan(&mut self, _rd: &RestrictedDelaunay<'_, S>) -> StepPlan {
        if self.heap.is_empty() {
            return StepPlan::Idle;
        }
        // A candidate whose facet an earlier insertion of the batch destroyed
        // is dropped when popped, exactly as in one-at-a-time refinement.
        StepPlan::Batch((self.heap.len() / 8).clamp(1, MAX_BATCH))
    }

    fn next_violation(&mut self, rd: &RestrictedDelaunay<'_, S>) -> Option<Operation> {
        loop {
            let c = self.heap.pop()?;
            let Some(f) = rd.facet(c.slot) else { continue };
            if f.stamp != c.stamp {
                continue;
            }
            self.last_reason = c.reason;
            return Some(Operation::Insert(Insertion {
                point: c.center,
                normal: DVec3::ZERO,
                hint: Some(f.facet.tet),
                slot: Some(c.slot),
            }));
        }
    }

    fn fallback(&mut self, rd: &RestrictedDelaunay<'_, S>, ins: &Insertion) -> Option<DVec3> {
        // At a sharp feature the dual edge can leave the facet and meet the
        // surface at an existing vertex. Fall back on the surface point
        // nearest the triangle's circumcenter, when it is clear of the
        // vertices around it.
        let f = rd.facet(ins.slot?)?;
        let corners = f.vertices.map(|v| rd.triangulation().point(v));
        fallback_point(rd, corners, self.criteria.min_size)
    }

    fn applied(&mut self, _op: &Operation) {
        self.by_reason[self.last_reason] += 1;
    }

    fn react(&mut self, rd: &RestrictedDelaunay<'_, S>) {
        evaluate_created(&self.criteria, rd, &mut self.heap, &mut self.skipped);
    }

    fn queued(&self) -> usize {
        self.heap.len()
    }

    fn budget_stop(&self, max_vertices: usize, _queued: usize, _op: &Operation) -> Option<String> {
        Some(format!(
            "vertex budget of {max_vertices} reached with facets still violating the criteria",
        ))
    }

    fn below_min_size(&self) -> usize {
        self.skipped
    }

    fn changes(&self) -> usize {
        self.by_reason.iter().sum()
    }

    /// By criterion, not under the stage's name.
    fn report(&self, report: &mut Report) {
        for (name, &k) in self.criteria.reason_names().iter().zip(&self.by_reason) {
            if k > 0 {
                *report.insertions.entry((*name).into()).or_default() += k;
            }
        }
    }
}

/// The surface point nearest to the circumcenter of triangle `corners`, if
/// no vertex of the tet containing it is closer than `min_separation`.
fn fallback_point<S: Surface + ?Sized>(
    rd: &RestrictedDelaunay<'_, S>,
    corners: [DVec3; 3],
    min_separation: f64,
) -> Option<DVec3> {
    let [a, b, c] = corners;
    let (p, _) = rd.surface().closest_point(triangle_circumcenter(a, b, c));
    if !p.is_finite() {
        return None;
    }
    let dt = rd.triangulation();
    let t = dt.locate(p, None);
    // Clear of the vertices around it, and outside their protecting balls (power distance
    // above zero; weights are zero without protection).
    let clear = dt
        .tet_vertices(t)
        .into_iter()
        .filter(|v| !v.is_infinite())
        .all(|v| {
            let d2 = (dt.point(v) - p).length_squared();
            d2 >= min_separation * min_separation && d2 > dt.weight(v)
        });
    clear.then_some(p)
}

/// Judge the facets the last operation created and queue the bad ones;
/// in parallel when there are many (criteria may query an lfs estimate).
fn evaluate_created<S: Surface + ?Sized>(
    criteria: &CriteriaSet,
    rd: &RestrictedDelaunay<'_, S>,
    heap: &mut BinaryHeap<Candidate>,
    skipped: &mut usize,
) {
    let created = rd.created_facets();
    if created.len() < PARALLEL_EVALUATION || rayon::current_num_threads() <= 1 {
        for &s in created {
            if let Some(c) = criteria.evaluate(rd, s, skipped) {
                heap.push(c);
            }
        }
        return;
    }
    let results: Vec<(Option<Candidate>, usize)> = created
        .par_iter()
        .map(|&s| {
            let mut k = 0;
            (criteria.evaluate(rd, s, &mut k), k)
        })
        .collect();
    for (c, k) in results {
        *skipped += k;
        heap.extend(c);
    }
}
