//! DelSmSurf1's manifold stage: one repair at a time around the vertices
//! whose restricted facets are not a disk (or, with boundary allowed, not a
//! half-disk): insert the largest surface Delaunay ball center among their
//! facets.

use del3d::VertexId;
use glam::DVec3;
use oracle::Surface;

use crate::refine::{Insertion, Operation, Stage, StepPlan};
use crate::restricted::RestrictedDelaunay;

/// The vertices to check (those whose restricted facets changed since their
/// last check) and the repair found by the last check.
pub(super) struct ManifoldStage {
    min_size: f64,
    allow_boundary: bool,
    dirty: Vec<VertexId>,
    is_dirty: Vec<bool>,
    /// The repair found by [`Stage::plan`], proposed next.
    repair: Option<Insertion>,
    /// Non-manifold vertices found by the last check.
    still_bad: usize,
    inserted: usize,
}

impl ManifoldStage {
    pub fn new(min_size: f64, allow_boundary: bool) -> Self {
        ManifoldStage {
            min_size,
            allow_boundary,
            dirty: Vec::new(),
            is_dirty: Vec::new(),
            repair: None,
            still_bad: 0,
            inserted: 0,
        }
    }

    fn mark_dirty(&mut self, vs: &[VertexId]) {
        for &v in vs {
            if v.index() >= self.is_dirty.len() {
                self.is_dirty.resize(v.index() + 1, false);
            }
            if !self.is_dirty[v.index()] {
                self.is_dirty[v.index()] = true;
                self.dirty.push(v);
            }
        }
    }
}

impl<S: Surface + ?Sized> Stage<RestrictedDelaunay<'_, S>> for ManifoldStage {
    fn name(&self) -> &'static str {
        "manifold"
    }

    fn rescan(&mut self, rd: &RestrictedDelaunay<'_, S>) {
        let all: Vec<u32> = rd.facets().map(|(s, _)| s).collect();
        for s in all {
            if let Some(f) = rd.facet(s) {
                let vs = f.vertices;
                self.mark_dirty(&vs);
            }
        }
    }

    fn plan(&mut self, rd: &RestrictedDelaunay<'_, S>) -> StepPlan {
        let min_size_sq = self.min_size * self.min_size;
        let mut worst: Option<(f64, u32, DVec3)> = None;
        let mut still_bad = Vec::new();
        for v in std::mem::take(&mut self.dirty) {
            self.is_dirty[v.index()] = false;
            if rd.vertex_link_ok(v, self.allow_boundary) {
                continue;
            }
            still_bad.push(v);
            for &s in rd.vertex_facets(v) {
                let f = rd.facet(s).expect("vertex lists hold alive facets");
                let b = f.largest_ball();
                // The minimum size bounds manifold repair too: a singular
                // point (a cone apex) can never become a disk.
                if f.stuck || b.squared_radius < min_size_sq {
                    continue;
                }
                if worst.is_none_or(|(r2, _, _)| b.squared_radius > r2) {
                    worst = Some((b.squared_radius, s, b.center));
                }
            }
        }
        let Some((_, slot, center)) = worst else {
            if !still_bad.is_empty() {
                return StepPlan::Stop(format!(
                    "{} vertices are not manifold and their facets are at the minimum size {:.3e} \
                     (a singular point or a feature below the minimum size?)",
                    still_bad.len(),
                    self.min_size
                ));
            }
            return StepPlan::Idle;
        };
        // Checked again after the repair, which may not be enough.
        self.mark_dirty(&still_bad);
        self.still_bad = still_bad.len();
        self.repair = Some(Insertion {
            point: center,
            normal: DVec3::ZERO,
            hint: rd.facet(slot).map(|f| f.facet.tet),
            slot: Some(slot),
        });
        StepPlan::Single
    }

    fn next_violation(&mut self, _rd: &RestrictedDelaunay<'_, S>) -> Option<Operation> {
        self.repair.take().map(Operation::Insert)
    }

    fn applied(&mut self, _op: &Operation) {
        self.inserted += 1;
    }

    fn react(&mut self, rd: &RestrictedDelaunay<'_, S>) {
        self.mark_dirty(rd.touched_vertices());
    }

    fn queued(&self) -> usize {
        self.dirty.len()
    }

    fn budget_stop(&self, max_vertices: usize, _queued: usize, _op: &Operation) -> Option<String> {
        Some(format!(
            "vertex budget of {max_vertices} reached with {} non-manifold vertices",
            self.still_bad
        ))
    }

    fn changes(&self) -> usize {
        self.inserted
    }
}
