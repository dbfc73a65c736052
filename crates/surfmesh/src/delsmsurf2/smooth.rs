//! Smooth(λ): two restricted triangles on an edge whose normals (oriented by
//! the surface) differ by more than λ; insert the centre of the larger one's
//! largest surface Delaunay ball.

use del3d::VertexId;

use super::sample::{ball_violation, budget_message, edge_key, Sample};
use crate::refine::{DedupQueue, Operation, Stage, StepPlan};
use crate::restricted::RestrictedFacet;

/// Smooth's name in reports.
pub(super) const SMOOTH: &str = "smooth";

/// Edges of restricted facets to check.
pub(super) struct Smooth {
    lambda: f64,
    min_size: f64,
    queue: DedupQueue<(VertexId, VertexId)>,
    skipped: usize,
    inserted: usize,
}

impl Smooth {
    pub fn new(lambda: f64, min_size: f64) -> Self {
        Smooth {
            lambda,
            min_size,
            queue: DedupQueue::default(),
            skipped: 0,
            inserted: 0,
        }
    }

    fn queue_edges(&mut self, f: &RestrictedFacet) {
        let vs = f.vertices;
        for k in 0..3 {
            self.queue.push(edge_key(vs[k], vs[(k + 1) % 3]), ());
        }
    }

    // A NaN roughness is no violation.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn check(&mut self, m: &Sample<'_>, a: VertexId, b: VertexId) -> Option<Operation> {
        let rd = &m.rd;
        let slots: Vec<u32> = rd
            .vertex_facets(a)
            .iter()
            .copied()
            .filter(|&s| rd.facet(s).is_some_and(|f| f.vertices.contains(&b)))
            .collect();
        if slots.len() != 2 {
            return None;
        }
        let dt = rd.triangulation();
        let oriented = |s: u32| {
            let f = rd.facet(s).expect("alive");
            let [p, q, r] = f.vertices.map(|v| dt.point(v));
            let n = (q - p).cross(r - p).normalize_or_zero();
            if n.dot(f.largest_ball().normal) < 0.0 {
                -n
            } else {
                n
            }
        };
        let roughness = oriented(slots[0]).angle_between(oriented(slots[1]));
        if !(roughness > self.lambda) {
            return None;
        }
        let f0 = rd.facet(slots[0])?;
        let f1 = rd.facet(slots[1])?;
        let (s, f) = if f0.largest_ball().squared_radius >= f1.largest_ball().squared_radius {
            (slots[0], f0)
        } else {
            (slots[1], f1)
        };
        if f.stuck {
            return None;
        }
        ball_violation(
            f.largest_ball(),
            self.min_size,
            &mut self.skipped,
            f.facet.tet,
            s,
        )
    }
}

impl<'a> Stage<Sample<'a>> for Smooth {
    fn name(&self) -> &'static str {
        SMOOTH
    }
    fn rescan(&mut self, m: &Sample<'a>) {
        for (_, f) in m.rd.facets() {
            self.queue_edges(f);
        }
        self.react(m);
    }
    fn plan(&mut self, _m: &Sample<'a>) -> StepPlan {
        StepPlan::Single
    }
    fn next_violation(&mut self, m: &Sample<'a>) -> Option<Operation> {
        while let Some(((a, b), ())) = self.queue.pop() {
            if let Some(x) = self.check(m, a, b) {
                return Some(x);
            }
        }
        None
    }
    fn applied(&mut self, _op: &Operation) {
        self.inserted += 1;
    }
    fn react(&mut self, m: &Sample<'a>) {
        for &s in m.rd.created_facets() {
            if let Some(f) = m.rd.facet(s) {
                self.queue_edges(f);
            }
        }
    }
    fn queued(&self) -> usize {
        self.queue.len()
    }
    fn budget_stop(&self, max: usize, queued: usize, _op: &Operation) -> Option<String> {
        Some(budget_message(max, queued, SMOOTH))
    }
    fn below_min_size(&self) -> usize {
        self.skipped
    }
    fn changes(&self) -> usize {
        self.inserted
    }
}
