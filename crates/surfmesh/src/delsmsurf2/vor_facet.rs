//! VorFacet: a Voronoi facet (the dual of a Delaunay edge) that meets the
//! surface tangentially or in a closed curve; insert the tangential point,
//! else the crossing farthest from the edge's first site along a line of the
//! facet through a section critical point.

use del3d::{TetId, VertexId};
use glam::DVec3;
use oracle::topology::{line_in_polygon, SurfacePoint};
use oracle::Crossing;

use super::sample::{budget_message, Sample};
use super::voronoi::voronoi_polygon;
use crate::refine::{DedupQueue, Insertion, Operation, Stage, StepPlan};

/// VorFacet's name in reports.
pub(super) const VOR_FACET: &str = "vor_facet";

/// Delaunay edges whose Voronoi facets changed, with a tet of each.
pub(super) struct VorFacet {
    min_size: f64,
    queue: DedupQueue<(VertexId, VertexId), TetId>,
    skipped: usize,
    inserted: usize,
    // Scratch.
    tets: Vec<TetId>,
    ring: Vec<TetId>,
    points: Vec<SurfacePoint>,
    crossings: Vec<Crossing>,
}

impl VorFacet {
    pub fn new(min_size: f64) -> Self {
        VorFacet {
            min_size,
            queue: DedupQueue::default(),
            skipped: 0,
            inserted: 0,
            tets: Vec::new(),
            ring: Vec::new(),
            points: Vec::new(),
            crossings: Vec::new(),
        }
    }

    fn check(
        &mut self,
        m: &Sample<'_>,
        a: VertexId,
        b: VertexId,
        start: Option<TetId>,
    ) -> Option<Operation> {
        if !m.is_site(a) || !m.is_site(b) {
            return None;
        }
        let dt = m.rd.triangulation();
        let (poly, start) = voronoi_polygon(dt, a, b, start, &mut self.tets, &mut self.ring)?;
        let (pa, pb) = (dt.point(a), dt.point(b));
        let e = (pb - pa).try_normalize()?;
        let d = e.any_orthonormal_vector();
        let mut pts = std::mem::take(&mut self.points);
        m.q.section_critical_points(&poly, d, &mut pts);
        let mut found = None;
        for x in &pts {
            // A section critical point whose normal is the plane normal: tangential contact.
            if x.normal.dot(e).abs() > 1.0 - 1e-9 {
                found = Some((x.point, x.normal));
                break;
            }
            let Some((s0, s1)) = line_in_polygon(&poly, x.point, d) else {
                continue;
            };
            m.rd.surface()
                .segment_crossings(s0, s1, &mut self.crossings);
            if self.crossings.len() >= 2 {
                let far = self
                    .crossings
                    .iter()
                    .max_by(|u, v| {
                        (u.point - pa)
                            .length_squared()
                            .total_cmp(&(v.point - pa).length_squared())
                    })
                    .expect("two crossings");
                found = Some((far.point, far.normal));
                break;
            }
        }
        self.points = pts;
        let (point, normal): (DVec3, DVec3) = found?;
        if point.distance(pa) < self.min_size {
            self.skipped += 1;
            return None;
        }
        Some(Operation::Insert(Insertion {
            point,
            normal,
            hint: Some(start),
            slot: None,
        }))
    }
}

impl<'a> Stage<Sample<'a>> for VorFacet {
    fn name(&self) -> &'static str {
        VOR_FACET
    }
    /// The Voronoi facets between sites (the rescan's change report).
    fn rescan(&mut self, m: &Sample<'a>) {
        self.react(m);
    }
    fn plan(&mut self, _m: &Sample<'a>) -> StepPlan {
        StepPlan::Single
    }
    fn next_violation(&mut self, m: &Sample<'a>) -> Option<Operation> {
        while let Some(((a, b), t)) = self.queue.pop() {
            let dt = m.rd.triangulation();
            let start = (dt.is_tet_alive(t) && {
                let tv = dt.tet_vertices(t);
                tv.contains(&a) && tv.contains(&b)
            })
            .then_some(t);
            if let Some(x) = self.check(m, a, b, start) {
                return Some(x);
            }
        }
        None
    }
    fn applied(&mut self, _op: &Operation) {
        self.inserted += 1;
    }
    fn react(&mut self, m: &Sample<'a>) {
        for &(a, b, t) in m.changed_edges() {
            self.queue.push((a, b), t);
        }
    }
    fn queued(&self) -> usize {
        self.queue.len()
    }
    fn budget_stop(&self, max: usize, queued: usize, _op: &Operation) -> Option<String> {
        Some(budget_message(max, queued, VOR_FACET))
    }
    fn below_min_size(&self) -> usize {
        self.skipped
    }
    fn changes(&self) -> usize {
        self.inserted
    }
}
