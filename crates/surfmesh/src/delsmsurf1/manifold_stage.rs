//! DelSmSurf1's manifold stage: one repair at a time around the vertices
//! whose restricted facets are not a disk (or, with boundary allowed, not a
//! half-disk near the surface's boundary): insert the largest surface Delaunay
//! ball center among their facets.
//!
//! The candidates wait in a heap by ball radius, checked when they come out (still alive,
//! still at a bad vertex): a repair costs the link checks of the vertices it touched, not a
//! scan of every bad vertex (thousands along a plate thinner than the minimum size made that
//! quadratic).

use std::collections::BinaryHeap;

use del3d::VertexId;
use glam::DVec3;
use oracle::Surface;

use crate::refine::{Insertion, Operation, Stage, StepPlan};
use crate::restricted::{LinkShape, RestrictedDelaunay};

/// Surface Delaunay ball radii, around an output boundary vertex, within which the surface's
/// boundary must be: its facets end there because the surface does.
const BOUNDARY_REACH: f64 = 3.0;

/// Whether `v`, at the end of its restricted facets (a half-disk), is where the surface
/// ends: within [`BOUNDARY_REACH`] of its facets' largest balls of the surface's boundary.
/// Elsewhere the half-disk is a hole the restricted Delaunay triangulation left (a facet
/// whose dual edge misses the surface between coplanar-ish samples), to be refined away as a
/// closed surface's would be. A surface that does not know its boundary accepts every one.
fn at_boundary<S: Surface + ?Sized>(rd: &RestrictedDelaunay<'_, S>, v: VertexId) -> bool {
    let radius = rd
        .vertex_facets(v)
        .iter()
        .filter_map(|&s| rd.facet(s))
        .map(|f| f.largest_ball().squared_radius)
        .fold(0.0, f64::max)
        .sqrt();
    let p = rd.triangulation().point(v);
    rd.surface().near_boundary(p, BOUNDARY_REACH * radius)
}

/// The vertices to check (those whose restricted facets changed since their
/// last check) and the repair found by the last check.
pub(super) struct ManifoldStage {
    min_size: f64,
    allow_boundary: bool,
    dirty: Vec<VertexId>,
    is_dirty: Vec<bool>,
    /// Whether each vertex failed its last check.
    bad: Vec<bool>,
    /// Vertices that failed their last check.
    still_bad: usize,
    /// Facets at bad vertices: (squared radius of the largest ball as bits, slot, stamp).
    /// Positive floats order as their bits.
    candidates: BinaryHeap<(u64, u32, u32)>,
    /// The repair found by [`Stage::plan`], proposed next.
    repair: Option<Insertion>,
    inserted: usize,
}

impl ManifoldStage {
    pub fn new(min_size: f64, allow_boundary: bool) -> Self {
        ManifoldStage {
            min_size,
            allow_boundary,
            dirty: Vec::new(),
            is_dirty: Vec::new(),
            bad: Vec::new(),
            still_bad: 0,
            candidates: BinaryHeap::new(),
            repair: None,
            inserted: 0,
        }
    }

    fn mark_dirty(&mut self, vs: &[VertexId]) {
        for &v in vs {
            if v.index() >= self.is_dirty.len() {
                self.is_dirty.resize(v.index() + 1, false);
                self.bad.resize(v.index() + 1, false);
            }
            if !self.is_dirty[v.index()] {
                self.is_dirty[v.index()] = true;
                self.dirty.push(v);
            }
        }
    }

    /// Check the dirty vertices; the facets of the bad ones above the minimum size become
    /// candidates.
    fn check_dirty<S: Surface + ?Sized>(&mut self, rd: &RestrictedDelaunay<'_, S>) {
        let min_size_sq = self.min_size * self.min_size;
        for v in std::mem::take(&mut self.dirty) {
            self.is_dirty[v.index()] = false;
            let bad = match rd.vertex_link_shape(v) {
                None | Some(LinkShape::Disk) => false,
                Some(LinkShape::HalfDisk) => !(self.allow_boundary && at_boundary(rd, v)),
                Some(LinkShape::NonManifold) => true,
            };
            if bad != self.bad[v.index()] {
                self.bad[v.index()] = bad;
                if bad {
                    self.still_bad += 1;
                } else {
                    self.still_bad -= 1;
                }
            }
            if !bad {
                continue;
            }
            for &s in rd.vertex_facets(v) {
                let f = rd.facet(s).expect("vertex lists hold alive facets");
                let r2 = f.largest_ball().squared_radius;
                // The minimum size bounds manifold repair too: a singular
                // point (a cone apex) can never become a disk.
                if !f.stuck && r2 >= min_size_sq {
                    self.candidates.push((r2.to_bits(), s, f.stamp));
                }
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
        self.check_dirty(rd);
        while let Some((_, slot, stamp)) = self.candidates.pop() {
            let Some(f) = rd.facet(slot) else { continue };
            if f.stamp != stamp || f.stuck || !f.vertices.iter().any(|v| self.bad[v.index()]) {
                continue;
            }
            self.repair = Some(Insertion {
                point: f.largest_ball().center,
                normal: DVec3::ZERO,
                hint: Some(f.facet.tet),
                slot: Some(slot),
            });
            return StepPlan::Single;
        }
        if self.still_bad > 0 {
            return StepPlan::Stop(format!(
                "{} vertices are not manifold and their facets are at the minimum size {:.3e} \
                 (a singular point, a feature below the minimum size, or parts of the surface \
                 or protected features a few minimum sizes apart?)",
                self.still_bad, self.min_size
            ));
        }
        StepPlan::Idle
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
