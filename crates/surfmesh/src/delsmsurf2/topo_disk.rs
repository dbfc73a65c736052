//! TopoDisk: a site whose restricted triangles do not form one disk; insert
//! the centre of the largest surface Delaunay ball among them.

use del3d::VertexId;

use super::sample::{ball_violation, budget_message, Sample};
use crate::refine::{DedupQueue, Operation, Stage, StepPlan};

/// TopoDisk's name in reports.
pub(super) const TOPO_DISK: &str = "topo_disk";

/// Vertices whose restricted facets changed.
pub(super) struct TopoDisk {
    min_size: f64,
    queue: DedupQueue<VertexId>,
    skipped: usize,
    inserted: usize,
}

impl TopoDisk {
    pub fn new(min_size: f64) -> Self {
        TopoDisk {
            min_size,
            queue: DedupQueue::default(),
            skipped: 0,
            inserted: 0,
        }
    }

    fn check(&mut self, m: &Sample<'_>, v: VertexId) -> Option<Operation> {
        if !m.is_site(v) || m.rd.vertex_is_manifold(v) {
            return None;
        }
        let mut best: Option<(f64, u32)> = None;
        for &s in m.rd.vertex_facets(v) {
            let f = m.rd.facet(s)?;
            if f.stuck {
                continue;
            }
            let r2 = f.largest_ball().squared_radius;
            if best.is_none_or(|(b, _)| r2 > b) {
                best = Some((r2, s));
            }
        }
        let (_, s) = best?;
        let f = m.rd.facet(s)?;
        ball_violation(
            f.largest_ball(),
            self.min_size,
            &mut self.skipped,
            f.facet.tet,
            s,
        )
    }
}

impl<'a> Stage<Sample<'a>> for TopoDisk {
    fn name(&self) -> &'static str {
        TOPO_DISK
    }
    /// Every site, then (as a rescan's change report) the vertices the last
    /// operation touched.
    fn rescan(&mut self, m: &Sample<'a>) {
        for &v in m.changed_cells() {
            self.queue.push(v, ());
        }
        self.react(m);
    }
    fn plan(&mut self, _m: &Sample<'a>) -> StepPlan {
        StepPlan::Single
    }
    fn next_violation(&mut self, m: &Sample<'a>) -> Option<Operation> {
        while let Some((v, ())) = self.queue.pop() {
            if let Some(x) = self.check(m, v) {
                // Still not a disk after the insertion? Check it again then.
                self.queue.push(v, ());
                return Some(x);
            }
        }
        None
    }
    fn applied(&mut self, _op: &Operation) {
        self.inserted += 1;
    }
    fn react(&mut self, m: &Sample<'a>) {
        for &w in m.rd.touched_vertices() {
            self.queue.push(w, ());
        }
    }
    fn queued(&self) -> usize {
        self.queue.len()
    }
    fn budget_stop(&self, max: usize, queued: usize, _op: &Operation) -> Option<String> {
        Some(budget_message(max, queued, TOPO_DISK))
    }
    fn below_min_size(&self) -> usize {
        self.skipped
    }
    fn changes(&self) -> usize {
        self.inserted
    }
}
