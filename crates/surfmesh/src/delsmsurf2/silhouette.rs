//! Silhouette: a Voronoi cell that meets the silhouette of the surface in
//! its site's normal direction (a handle or a fold inside one cell, where no
//! Voronoi edge or facet sees it); insert a silhouette point of the cell.

use del3d::{TetId, VertexId};
use oracle::topology::SurfacePoint;

use super::sample::{budget_message, Change, Sample};
use super::voronoi::{voronoi_cell, voronoi_polygon};
use crate::refine::{DedupQueue, Insertion, Operation, Stage, StepPlan};

/// Silhouette's name in reports.
pub(super) const SILHOUETTE: &str = "silhouette";

/// Silhouette re-checks a certified cell once its scale (and so the oracle's
/// resolution) has become this much finer than when it was certified.
const SILHOUETTE_RECHECK: f64 = 0.5;

/// Sites whose Voronoi cells changed, and the cells certified clean.
pub(super) struct Silhouette {
    min_size: f64,
    queue: DedupQueue<VertexId>,
    /// Per vertex: the cell scale at which `J_normal ∩ V_p` was last found
    /// empty; 0 when it was not (or the cell has grown since).
    clean: Vec<f64>,
    skipped: usize,
    inserted: usize,
    // Scratch.
    tets: Vec<TetId>,
    ring: Vec<TetId>,
    points: Vec<SurfacePoint>,
}

impl Silhouette {
    pub fn new(min_size: f64) -> Self {
        Silhouette {
            min_size,
            queue: DedupQueue::default(),
            clean: Vec::new(),
            skipped: 0,
            inserted: 0,
            tets: Vec::new(),
            ring: Vec::new(),
            points: Vec::new(),
        }
    }

    fn clean(&self, v: VertexId) -> f64 {
        self.clean.get(v.index()).copied().unwrap_or(0.0)
    }

    fn set_clean(&mut self, v: VertexId, scale: f64) {
        if self.clean.len() <= v.index() {
            self.clean.resize(v.index() + 1, 0.0);
        }
        self.clean[v.index()] = scale;
    }

    fn check(&mut self, m: &Sample<'_>, p: VertexId) -> Option<Operation> {
        if !m.is_site(p) {
            return None;
        }
        let d = m.info(p).normal.try_normalize()?;
        let d2 = d.any_orthonormal_vector();
        let dt = m.rd.triangulation();
        let pp = dt.point(p);
        let hint = Some(dt.vertex_tet(p));
        let (cell, nb) = voronoi_cell(m, p, &mut self.tets)?;
        // Insertions only shrink V_p, and d = n_p is fixed, so once J_d ∩ V_p was found
        // empty it stays empty until a removal grows the cell (which clears the
        // certificate). Only the oracle's resolution, which follows the cell's scale,
        // can see more in a smaller cell: re-check once that scale has halved.
        let clean = self.clean(p);
        if clean > 0.0 && cell.scale >= SILHOUETTE_RECHECK * clean {
            return None;
        }
        let mut pts = std::mem::take(&mut self.points);
        m.q.silhouette_critical_points(&cell, d, d2, &mut pts);
        let mut found = pts
            .iter()
            .find(|x| x.point.distance(pp) >= self.min_size)
            .copied();
        let mut any = !pts.is_empty();
        if found.is_none() {
            for &(w, t) in &nb {
                if m.info(w).corner {
                    continue;
                }
                let Some((poly, _)) =
                    voronoi_polygon(dt, p, w, Some(t), &mut self.tets, &mut self.ring)
                else {
                    continue;
                };
                m.q.silhouette_plane_points(&poly, d, &mut pts);
                any |= !pts.is_empty();
                found = pts
                    .iter()
                    .find(|x| x.point.distance(pp) >= self.min_size)
                    .copied();
                if found.is_some() {
                    break;
                }
            }
        }
        let too_close = found.is_none() && any;
        if !any {
            // The cell and every facet were searched and nothing found.
            self.set_clean(p, cell.scale.max(f64::MIN_POSITIVE));
        }
        self.points = pts;
        if too_close {
            self.skipped += 1;
        }
        let x = found?;
        Some(Operation::Insert(Insertion {
            point: x.point,
            normal: x.normal,
            hint,
            slot: None,
        }))
    }
}

impl<'a> Stage<Sample<'a>> for Silhouette {
    fn name(&self) -> &'static str {
        SILHOUETTE
    }
    /// Every site (the rescan's change report).
    fn rescan(&mut self, m: &Sample<'a>) {
        self.react(m);
    }
    fn plan(&mut self, _m: &Sample<'a>) -> StepPlan {
        StepPlan::Single
    }
    fn next_violation(&mut self, m: &Sample<'a>) -> Option<Operation> {
        while let Some((p, ())) = self.queue.pop() {
            if let Some(x) = self.check(m, p) {
                return Some(x);
            }
        }
        None
    }
    fn applied(&mut self, _op: &Operation) {
        self.inserted += 1;
    }
    fn react(&mut self, m: &Sample<'a>) {
        match m.change() {
            Change::Inserted(v) => {
                self.set_clean(v, 0.0);
                if m.is_site(v) {
                    self.queue.push(v, ());
                }
                let dt = m.rd.triangulation();
                let pv = dt.point(v);
                for &w in m.changed_cells() {
                    // A certified neighbour stays certified (its cell only shrank) unless
                    // the new site is close enough to make its scale, and the oracle's
                    // resolution, much finer.
                    let clean = self.clean(w);
                    if clean > 0.0 && dt.point(w).distance(pv) >= SILHOUETTE_RECHECK * clean {
                        continue;
                    }
                    self.queue.push(w, ());
                }
            }
            change => {
                if let Change::Removed(v) = change {
                    // The neighbours' cells grew: their certificates no longer hold.
                    self.set_clean(v, 0.0);
                    for &w in m.changed_cells() {
                        if let Some(c) = self.clean.get_mut(w.index()) {
                            *c = 0.0;
                        }
                    }
                }
                for &w in m.changed_cells() {
                    if m.is_site(w) {
                        self.queue.push(w, ());
                    }
                }
            }
        }
    }
    fn queued(&self) -> usize {
        self.queue.len()
    }
    fn budget_stop(&self, max: usize, queued: usize, _op: &Operation) -> Option<String> {
        Some(budget_message(max, queued, SILHOUETTE))
    }
    fn below_min_size(&self) -> usize {
        self.skipped
    }
    fn changes(&self) -> usize {
        self.inserted
    }
}
