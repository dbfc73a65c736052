//! DelSmSurf2 (Cheng, Dey, Ramos & Ray): refinement driven by violations of the
//! topological ball property, with no local feature size.
//!
//! SampleTopology seeds the sample with the critical points of a height function (plus
//! one point per component), runs Topology — VorEdge, TopoDisk, VorFacet and Silhouette,
//! in that order, inserting the point the first firing subroutine returns — until none
//! fires, then deletes the seeds one by one, running Topology after each. Quality(λ) and
//! Smooth(λ) follow, Topology running again after every insertion they make.
//!
//! Work is kept in one queue per subroutine. After an insertion of `v` only what it
//! changed is queued again: the new restricted facets (VorEdge, Quality, Smooth), the
//! vertices whose restricted facets changed (TopoDisk), the Delaunay edges of the new
//! tets — the Voronoi facets that changed — (VorFacet) and the vertices of the new tets —
//! the Voronoi cells that changed — (Silhouette). A removal queues the same around the
//! removed vertex's former neighbours. Each queue is filled by one full scan when its
//! phase starts.
//!
//! Eight far points (the corners of a box 2 bbox diagonals out) are inserted first, so
//! every Voronoi cell of a surface sample is bounded and no surface point lies in a
//! corner's cell; they never appear in the output.

use std::collections::{HashSet, VecDeque};
use std::time::Instant;

use del3d::{InsertOutcome, TetId, VertexId};
use glam::DVec3;
use oracle::topology::{line_in_polygon, ConvexCell, SurfacePoint, TopologyQueries};
use oracle::{Crossing, TopologyOracle, TriMesh};

use crate::criteria::SurfaceBall;
use crate::geometry::radius_edge_ratio;
use crate::output::{describe_mesh, extract_mesh};
use crate::params::MeshingParams;
use crate::report::{Progress, Report};
use crate::restricted::RestrictedDelaunay;
use crate::MeshingError;

/// How often (in insertions) the progress callback is called.
const PROGRESS_EVERY: usize = 256;

/// The insertion reasons, as reported in [`Report::insertions`].
const SEED: &str = "seed";
const SEED_REMOVED: &str = "seed_removed";
const VOR_EDGE: &str = "vor_edge";
const TOPO_DISK: &str = "topo_disk";
const VOR_FACET: &str = "vor_facet";
const SILHOUETTE: &str = "silhouette";
const QUALITY: &str = "quality";
const SMOOTH: &str = "smooth";
/// Not an insertion: sites removed where Topology could not finish (see
/// `Driver::coarsen_unresolved`).
const COARSENED: &str = "coarsened";

#[derive(Copy, Clone, Debug, Default)]
struct VertexInfo {
    seed: bool,
    corner: bool,
    normal: DVec3,
    /// The cell scale at which Silhouette last found `J_normal ∩ V_p` empty; 0 when it
    /// has not (or the cell has grown since). See [`Driver::silhouette`].
    silhouette_clean: f64,
}

/// Silhouette re-checks a certified cell once its scale (and so the oracle's
/// resolution) has become this much finer than when it was certified.
const SILHOUETTE_RECHECK: f64 = 0.5;

/// A point one subroutine asks to insert.
struct Violation {
    point: DVec3,
    normal: DVec3,
    reason: &'static str,
    hint: Option<TetId>,
    /// The restricted facet it refines, marked stuck if the point is a duplicate.
    slot: Option<u32>,
}

/// The violation inserting the centre of `ball`, a surface ball of the restricted facet
/// in `slot` (a facet of tet `tet`); `None`, counted in `skipped`, when the ball's radius
/// is below `min_size`.
fn ball_violation(
    ball: &SurfaceBall,
    min_size: f64,
    skipped: &mut usize,
    reason: &'static str,
    tet: TetId,
    slot: u32,
) -> Option<Violation> {
    if ball.squared_radius.sqrt() < min_size {
        *skipped += 1;
        return None;
    }
    Some(Violation {
        point: ball.center,
        normal: ball.normal,
        reason,
        hint: Some(tet),
        slot: Some(slot),
    })
}

/// The subroutines that can fire, for tests (which subroutine found what).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Subroutine {
    /// A Voronoi edge meets the surface tangentially or more than once.
    VorEdge,
    /// A vertex's restricted triangles are not one disk.
    TopoDisk,
    /// A Voronoi facet meets the surface tangentially or in a closed curve.
    VorFacet,
    /// A Voronoi cell meets the silhouette in its site's normal direction.
    Silhouette,
}

struct Driver<'a> {
    rd: RestrictedDelaunay<'a, dyn TopologyOracle + 'a>,
    q: Box<dyn TopologyQueries + 'a>,
    info: Vec<VertexInfo>,
    lambda: f64,
    min_size: f64,
    refine: bool,
    // Work queues.
    vor_edge: VecDeque<(u32, u32)>,
    topo_disk: VecDeque<VertexId>,
    topo_disk_queued: Vec<bool>,
    vor_facet: VecDeque<(VertexId, VertexId, TetId)>,
    vor_facet_queued: HashSet<(VertexId, VertexId)>,
    silhouette: VecDeque<VertexId>,
    silhouette_queued: Vec<bool>,
    quality: VecDeque<(u32, u32)>,
    smooth: VecDeque<(VertexId, VertexId)>,
    smooth_queued: HashSet<(VertexId, VertexId)>,
    skipped: usize,
    /// Topology repairs skipped because their point was closer than `min_size` to the sample.
    topo_skipped: usize,
    // Scratch.
    tets: Vec<TetId>,
    ring: Vec<TetId>,
    points: Vec<SurfacePoint>,
    crossings: Vec<Crossing>,
}

fn edge_key(a: VertexId, b: VertexId) -> (VertexId, VertexId) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

impl<'a> Driver<'a> {
    fn new(surface: &'a dyn TopologyOracle, lambda: f64, min_size: f64) -> Self {
        Driver {
            rd: RestrictedDelaunay::new(surface),
            q: surface.topology_queries(),
            info: Vec::new(),
            lambda,
            min_size,
            refine: false,
            vor_edge: VecDeque::new(),
            topo_disk: VecDeque::new(),
            topo_disk_queued: Vec::new(),
            vor_facet: VecDeque::new(),
            vor_facet_queued: HashSet::new(),
            silhouette: VecDeque::new(),
            silhouette_queued: Vec::new(),
            quality: VecDeque::new(),
            smooth: VecDeque::new(),
            smooth_queued: HashSet::new(),
            skipped: 0,
            topo_skipped: 0,
            tets: Vec::new(),
            ring: Vec::new(),
            points: Vec::new(),
            crossings: Vec::new(),
        }
    }

    fn info(&self, v: VertexId) -> VertexInfo {
        self.info.get(v.index()).copied().unwrap_or_default()
    }

    fn is_site(&self, v: VertexId) -> bool {
        !v.is_infinite() && self.rd.triangulation().is_vertex_alive(v) && !self.info(v).corner
    }

    fn set_info(&mut self, v: VertexId, info: VertexInfo) {
        if self.info.len() <= v.index() {
            self.info.resize(v.index() + 1, VertexInfo::default());
        }
        self.info[v.index()] = info;
    }

    // ---- queueing ------------------------------------------------------------------

    fn queue_topo_disk(&mut self, v: VertexId) {
        if self.topo_disk_queued.len() <= v.index() {
            self.topo_disk_queued.resize(v.index() + 1, false);
        }
        if !self.topo_disk_queued[v.index()] {
            self.topo_disk_queued[v.index()] = true;
            self.topo_disk.push_back(v);
        }
    }

    fn queue_silhouette(&mut self, v: VertexId) {
        if self.silhouette_queued.len() <= v.index() {
            self.silhouette_queued.resize(v.index() + 1, false);
        }
        if !self.silhouette_queued[v.index()] {
            self.silhouette_queued[v.index()] = true;
            self.silhouette.push_back(v);
        }
    }

    fn queue_vor_facet(&mut self, a: VertexId, b: VertexId, t: TetId) {
        let k = edge_key(a, b);
        if self.vor_facet_queued.insert(k) {
            self.vor_facet.push_back((k.0, k.1, t));
        }
    }

    fn queue_smooth(&mut self, a: VertexId, b: VertexId) {
        let k = edge_key(a, b);
        if self.smooth_queued.insert(k) {
            self.smooth.push_back(k);
        }
    }

    fn queue_facet(&mut self, slot: u32) {
        let Some(f) = self.rd.facet(slot) else { return };
        let (stamp, vs) = (f.stamp, f.vertices);
        self.vor_edge.push_back((slot, stamp));
        if self.refine {
            self.quality.push_back((slot, stamp));
            for k in 0..3 {
                self.queue_smooth(vs[k], vs[(k + 1) % 3]);
            }
        }
    }

    /// Queue what the last operation of `rd` changed. `around` are the vertices whose
    /// Voronoi cells changed (the inserted vertex and its neighbours, or the removed
    /// vertex's former neighbours).
    fn queue_changes(&mut self, around: &[VertexId]) {
        for i in 0..self.rd.created_facets().len() {
            let s = self.rd.created_facets()[i];
            self.queue_facet(s);
        }
        for i in 0..self.rd.touched_vertices().len() {
            let v = self.rd.touched_vertices()[i];
            self.queue_topo_disk(v);
        }
        let set: HashSet<VertexId> = around.iter().copied().collect();
        let mut edges = Vec::new();
        for &v in around {
            if !self.is_site(v) {
                continue;
            }
            self.queue_silhouette(v);
            self.rd.triangulation().incident_tets(v, &mut self.tets);
            for &t in &self.tets {
                for w in self.rd.triangulation().tet_vertices(t) {
                    if w != v && set.contains(&w) {
                        let (a, b) = edge_key(v, w);
                        edges.push((a, b, t));
                    }
                }
            }
        }
        edges.sort_unstable_by_key(|e| (e.0, e.1));
        edges.dedup_by_key(|e| (e.0, e.1));
        for (a, b, t) in edges {
            self.queue_vor_facet(a, b, t);
        }
    }

    /// Queue what the insertion of `v` changed (cheaper than [`Self::queue_changes`]:
    /// the created tets are the tets of `v`). The Voronoi facets that changed are those
    /// of the edges of the created tets — the new edges `vw` and the edges of the
    /// cavity's boundary, whose ring of tets changed; the cells that changed are `v`'s
    /// and its neighbours' (Silhouette skips the neighbours still certified, see
    /// [`Self::silhouette`]).
    fn queue_insertion(&mut self, v: VertexId) {
        for i in 0..self.rd.created_facets().len() {
            let s = self.rd.created_facets()[i];
            self.queue_facet(s);
        }
        for i in 0..self.rd.touched_vertices().len() {
            let w = self.rd.touched_vertices()[i];
            self.queue_topo_disk(w);
        }
        let mut tets = std::mem::take(&mut self.tets);
        self.rd.triangulation().incident_tets(v, &mut tets);
        let mut edges: Vec<(VertexId, VertexId, TetId)> = Vec::with_capacity(6 * tets.len());
        let mut nb: Vec<VertexId> = Vec::with_capacity(tets.len());
        for &t in &tets {
            let tv = self.rd.triangulation().tet_vertices(t);
            for i in 0..4 {
                if !self.is_site(tv[i]) {
                    continue;
                }
                if tv[i] != v {
                    nb.push(tv[i]);
                }
                for j in i + 1..4 {
                    if self.is_site(tv[j]) {
                        let (a, b) = edge_key(tv[i], tv[j]);
                        edges.push((a, b, t));
                    }
                }
            }
        }
        self.tets = tets;
        edges.sort_unstable_by_key(|e| (e.0, e.1));
        edges.dedup_by_key(|e| (e.0, e.1));
        for (a, b, t) in edges {
            self.queue_vor_facet(a, b, t);
        }
        if self.is_site(v) {
            self.queue_silhouette(v);
        }
        nb.sort_unstable();
        nb.dedup();
        let pv = self.rd.triangulation().point(v);
        for w in nb {
            // A certified neighbour stays certified (its cell only shrank) unless the
            // new site is close enough to make its scale, and the oracle's resolution,
            // much finer.
            let clean = self.info(w).silhouette_clean;
            if clean > 0.0
                && self.rd.triangulation().point(w).distance(pv) >= SILHOUETTE_RECHECK * clean
            {
                continue;
            }
            self.queue_silhouette(w);
        }
    }

    fn neighbors(&mut self, v: VertexId) -> Vec<VertexId> {
        self.rd.triangulation().incident_tets(v, &mut self.tets);
        let mut out: Vec<VertexId> = self
            .tets
            .iter()
            .flat_map(|&t| self.rd.triangulation().tet_vertices(t))
            .filter(|&w| !w.is_infinite())
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    fn queue_everything(&mut self) {
        let slots: Vec<u32> = self.rd.facets().map(|(s, _)| s).collect();
        for s in slots {
            self.queue_facet(s);
        }
        let n = self.info.len();
        let sites: Vec<VertexId> = (0..n as u32)
            .map(VertexId)
            .filter(|&v| self.is_site(v))
            .collect();
        for &v in &sites {
            self.queue_topo_disk(v);
        }
        self.queue_changes(&sites);
    }

    // ---- insertion and removal -------------------------------------------------------

    /// Insert a point; `Ok(false)` for a duplicate.
    fn insert(
        &mut self,
        p: DVec3,
        normal: DVec3,
        hint: Option<TetId>,
        seed: bool,
        corner: bool,
    ) -> Result<bool, MeshingError> {
        match self.rd.insert(p, hint)? {
            InsertOutcome::Inserted(v) => {
                self.set_info(
                    v,
                    VertexInfo {
                        seed,
                        corner,
                        normal,
                        silhouette_clean: 0.0,
                    },
                );
                if !corner {
                    self.queue_insertion(v);
                }
                Ok(true)
            }
            InsertOutcome::Duplicate(_) => Ok(false),
        }
    }

    fn remove(&mut self, v: VertexId) -> Result<bool, MeshingError> {
        let around: Vec<VertexId> = self.neighbors(v).into_iter().filter(|&w| w != v).collect();
        if self.rd.remove(v).is_err() {
            return Ok(false);
        }
        self.set_info(v, VertexInfo::default());
        // The neighbours' cells grew: their silhouette certificates no longer hold.
        for &w in &around {
            if let Some(i) = self.info.get_mut(w.index()) {
                i.silhouette_clean = 0.0;
            }
        }
        self.queue_changes(&around);
        Ok(true)
    }

    // ---- the subroutines -----------------------------------------------------------

    fn vor_edge(&mut self, slot: u32, stamp: u32) -> Option<Violation> {
        let f = self.rd.facet(slot)?;
        if f.stamp != stamp || f.stuck {
            return None;
        }
        let ball = if let Some(b) = f.balls.iter().find(|b| b.tangential) {
            b
        } else if f.balls.len() >= 2 {
            f.largest_ball()
        } else {
            return None;
        };
        ball_violation(
            ball,
            self.min_size,
            &mut self.topo_skipped,
            VOR_EDGE,
            f.facet.tet,
            slot,
        )
    }

    fn topo_disk(&mut self, v: VertexId) -> Option<Violation> {
        if !self.is_site(v) || self.rd.vertex_is_manifold(v) {
            return None;
        }
        let mut best: Option<(f64, u32)> = None;
        for &s in self.rd.vertex_facets(v) {
            let f = self.rd.facet(s)?;
            if f.stuck {
                continue;
            }
            let r2 = f.largest_ball().squared_radius;
            if best.is_none_or(|(b, _)| r2 > b) {
                best = Some((r2, s));
            }
        }
        let (_, s) = best?;
        let f = self.rd.facet(s)?;
        ball_violation(
            f.largest_ball(),
            self.min_size,
            &mut self.topo_skipped,
            TOPO_DISK,
            f.facet.tet,
            s,
        )
    }

    /// The Voronoi polygon of the Delaunay edge `ab` (circumcenters of the tets around
    /// it, in order); `None` if the edge is gone or the polygon is unbounded.
    fn voronoi_polygon(
        &mut self,
        a: VertexId,
        b: VertexId,
        start: Option<TetId>,
    ) -> Option<(Vec<DVec3>, TetId)> {
        let dt = self.rd.triangulation();
        let start = match start {
            Some(t) => t,
            None => {
                dt.incident_tets(a, &mut self.tets);
                *self
                    .tets
                    .iter()
                    .find(|&&t| dt.tet_vertices(t).contains(&b))?
            }
        };
        dt.tets_around_edge(start, a, b, &mut self.ring);
        if self.ring.iter().any(|&t| dt.is_infinite_tet(t)) {
            return None;
        }
        let mut poly: Vec<DVec3> = self.ring.iter().map(|&t| dt.circumcenter(t)).collect();
        poly.dedup();
        while poly.len() > 1 && poly[0] == poly[poly.len() - 1] {
            poly.pop();
        }
        (poly.len() >= 3).then_some((poly, start))
    }

    fn vor_facet(&mut self, a: VertexId, b: VertexId, start: Option<TetId>) -> Option<Violation> {
        if !self.is_site(a) || !self.is_site(b) {
            return None;
        }
        let (poly, start) = self.voronoi_polygon(a, b, start)?;
        let (pa, pb) = (
            self.rd.triangulation().point(a),
            self.rd.triangulation().point(b),
        );
        let e = (pb - pa).try_normalize()?;
        let d = e.any_orthonormal_vector();
        let mut pts = std::mem::take(&mut self.points);
        self.q.section_critical_points(&poly, d, &mut pts);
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
            self.rd
                .surface()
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
        let (point, normal) = found?;
        if point.distance(pa) < self.min_size {
            self.topo_skipped += 1;
            return None;
        }
        Some(Violation {
            point,
            normal,
            reason: VOR_FACET,
            hint: Some(start),
            slot: None,
        })
    }

    /// The Voronoi cell of `p` as half-spaces, its box and its scale.
    fn voronoi_cell(&mut self, p: VertexId) -> Option<(ConvexCell, Vec<(VertexId, TetId)>)> {
        let dt = self.rd.triangulation();
        let pp = dt.point(p);
        dt.incident_tets(p, &mut self.tets);
        if self.tets.iter().any(|&t| dt.is_infinite_tet(t)) {
            return None;
        }
        let bbox = oracle::Aabb::from_points(self.tets.iter().map(|&t| dt.circumcenter(t)))?;
        let mut nb: Vec<(VertexId, TetId)> = self
            .tets
            .iter()
            .flat_map(|&t| dt.tet_vertices(t).map(|w| (w, t)))
            .filter(|&(w, _)| w != p)
            .collect();
        nb.sort_unstable_by_key(|x| x.0);
        nb.dedup_by_key(|x| x.0);
        let mut planes = Vec::with_capacity(nb.len());
        let mut dists = Vec::new();
        for &(w, _) in &nb {
            let pw = dt.point(w);
            let n = pw - pp;
            planes.push((n, 0.5 * (pw.length_squared() - pp.length_squared())));
            if !self.info(w).corner {
                dists.push(n.length());
            }
        }
        dists.sort_by(f64::total_cmp);
        let scale = dists.get(dists.len() / 2).copied().unwrap_or(0.0);
        Some((
            ConvexCell {
                planes,
                bbox: Some(bbox),
                scale,
            },
            nb,
        ))
    }

    fn silhouette(&mut self, p: VertexId) -> Option<Violation> {
        if !self.is_site(p) {
            return None;
        }
        let d = self.info(p).normal.try_normalize()?;
        let d2 = d.any_orthonormal_vector();
        let pp = self.rd.triangulation().point(p);
        let hint = Some(self.rd.triangulation().vertex_tet(p));
        let (cell, nb) = self.voronoi_cell(p)?;
        // Insertions only shrink V_p, and d = n_p is fixed, so once J_d ∩ V_p was found
        // empty it stays empty until a removal grows the cell (which clears the
        // certificate). Only the oracle's resolution, which follows the cell's scale,
        // can see more in a smaller cell: re-check once that scale has halved.
        let clean = self.info(p).silhouette_clean;
        if clean > 0.0 && cell.scale >= SILHOUETTE_RECHECK * clean {
            return None;
        }
        let mut pts = std::mem::take(&mut self.points);
        self.q.silhouette_critical_points(&cell, d, d2, &mut pts);
        let mut found = pts
            .iter()
            .find(|x| x.point.distance(pp) >= self.min_size)
            .copied();
        let mut any = !pts.is_empty();
        if found.is_none() {
            for &(w, t) in &nb {
                if self.info(w).corner {
                    continue;
                }
                let Some((poly, _)) = self.voronoi_polygon(p, w, Some(t)) else {
                    continue;
                };
                self.q.silhouette_plane_points(&poly, d, &mut pts);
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
            let scale = cell.scale;
            if let Some(i) = self.info.get_mut(p.index()) {
                i.silhouette_clean = scale.max(f64::MIN_POSITIVE);
            }
        }
        self.points = pts;
        if too_close {
            self.topo_skipped += 1;
        }
        let x = found?;
        Some(Violation {
            point: x.point,
            normal: x.normal,
            reason: SILHOUETTE,
            hint,
            slot: None,
        })
    }

    fn quality(&mut self, slot: u32, stamp: u32) -> Option<Violation> {
        let f = self.rd.facet(slot)?;
        if f.stamp != stamp || f.stuck {
            return None;
        }
        let dt = self.rd.triangulation();
        let [a, b, c] = f.vertices.map(|v| dt.point(v));
        if !(radius_edge_ratio(a, b, c) > 1.0 + self.lambda) {
            return None;
        }
        ball_violation(
            f.largest_ball(),
            self.min_size,
            &mut self.skipped,
            QUALITY,
            f.facet.tet,
            slot,
        )
    }

    fn smooth(&mut self, a: VertexId, b: VertexId) -> Option<Violation> {
        let slots: Vec<u32> = self
            .rd
            .vertex_facets(a)
            .iter()
            .copied()
            .filter(|&s| self.rd.facet(s).is_some_and(|f| f.vertices.contains(&b)))
            .collect();
        if slots.len() != 2 {
            return None;
        }
        let dt = self.rd.triangulation();
        let oriented = |s: u32| {
            let f = self.rd.facet(s).expect("alive");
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
        let f0 = self.rd.facet(slots[0])?;
        let f1 = self.rd.facet(slots[1])?;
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
            SMOOTH,
            f.facet.tet,
            s,
        )
    }

    /// The first violation, in the survey's order: Topology's four subroutines, then
    /// (in the refinement phase) Quality, then Smooth.
    fn next_violation(&mut self) -> Option<Violation> {
        while let Some((s, st)) = self.vor_edge.pop_front() {
            if let Some(v) = self.vor_edge(s, st) {
                return Some(v);
            }
        }
        while let Some(v) = self.topo_disk.pop_front() {
            self.topo_disk_queued[v.index()] = false;
            if let Some(x) = self.topo_disk(v) {
                // Still not a disk after the insertion? Check it again then.
                self.queue_topo_disk(v);
                return Some(x);
            }
        }
        while let Some((a, b, t)) = self.vor_facet.pop_front() {
            self.vor_facet_queued.remove(&(a, b));
            let dt = self.rd.triangulation();
            let start = (dt.is_tet_alive(t) && {
                let tv = dt.tet_vertices(t);
                tv.contains(&a) && tv.contains(&b)
            })
            .then_some(t);
            if let Some(x) = self.vor_facet(a, b, start) {
                return Some(x);
            }
        }
        while let Some(p) = self.silhouette.pop_front() {
            self.silhouette_queued[p.index()] = false;
            if let Some(x) = self.silhouette(p) {
                return Some(x);
            }
        }
        if !self.refine {
            return None;
        }
        while let Some((s, st)) = self.quality.pop_front() {
            if let Some(x) = self.quality(s, st) {
                return Some(x);
            }
        }
        while let Some((a, b)) = self.smooth.pop_front() {
            self.smooth_queued.remove(&(a, b));
            if let Some(x) = self.smooth(a, b) {
                return Some(x);
            }
        }
        None
    }

    /// The sites whose restricted facets are not one disk (TopoDisk's test).
    fn non_manifold_sites(&self) -> Vec<VertexId> {
        (0..self.info.len() as u32)
            .map(VertexId)
            .filter(|&v| self.is_site(v) && !self.rd.vertex_is_manifold(v))
            .collect()
    }

    /// Distance from `v` to its nearest Delaunay neighbour among the sites.
    fn spacing(&mut self, v: VertexId) -> f64 {
        let pv = self.rd.triangulation().point(v);
        let nb = self.neighbors(v);
        nb.into_iter()
            .filter(|&w| w != v && self.is_site(w))
            .map(|w| self.rd.triangulation().point(w).distance(pv))
            .fold(f64::INFINITY, f64::min)
    }

    /// Coarsen where Topology could not finish. A topology repair skipped below the
    /// minimum size leaves a part of the surface thinner than the sample can resolve (a
    /// crevice, a sharp fold), and the repairs made around it before the floor was
    /// reached crowd the sample there, which is what makes the restricted Delaunay
    /// triangulation non-manifold: at spacing `min_size` both sides of the thin part are
    /// sampled and their facets and the facets bridging them are all restricted. So
    /// remove, one at a time, the most crowded non-manifold site (smallest distance to a
    /// neighbour; never a seed-free corner) until every site is a disk or `max_removals`
    /// removals were made. Returns the number of removals.
    fn coarsen_unresolved(&mut self, max_removals: usize) -> Result<usize, MeshingError> {
        let mut removed = 0;
        let mut failed: HashSet<VertexId> = HashSet::new();
        // Only the sites whose restricted facets a removal touched can change status.
        let mut bad: HashSet<VertexId> = self.non_manifold_sites().into_iter().collect();
        while removed < max_removals {
            let mut best: Option<(f64, VertexId)> = None;
            let cand: Vec<VertexId> = bad.iter().copied().collect();
            for v in cand {
                if failed.contains(&v) {
                    continue;
                }
                let sp = self.spacing(v);
                if best.is_none_or(|(b, w)| sp < b || (sp == b && v < w)) {
                    best = Some((sp, v));
                }
            }
            let Some((_, v)) = best else { break };
            if self.rd.remove(v).is_err() {
                failed.insert(v);
                continue;
            }
            self.set_info(v, VertexInfo::default());
            removed += 1;
            bad.remove(&v);
            for i in 0..self.rd.touched_vertices().len() {
                let w = self.rd.touched_vertices()[i];
                if self.is_site(w) && !self.rd.vertex_is_manifold(w) {
                    bad.insert(w);
                } else {
                    bad.remove(&w);
                }
            }
        }
        Ok(removed)
    }

    fn queued(&self) -> usize {
        self.vor_edge.len()
            + self.topo_disk.len()
            + self.vor_facet.len()
            + self.silhouette.len()
            + self.quality.len()
            + self.smooth.len()
    }

    fn num_sites(&self) -> usize {
        self.rd.triangulation().num_vertices().saturating_sub(8)
    }
}

/// What [`run_topology`] saw and did.
#[derive(Clone, Debug)]
pub struct TopologyRun {
    /// The first subroutine that fired on the given sample, and the point it returned.
    pub first: Option<(Subroutine, DVec3)>,
    /// Insertions by subroutine during the repair.
    pub insertions: std::collections::BTreeMap<String, usize>,
    /// Whether Topology ran until no subroutine fired (within the insertion limit).
    pub repaired: bool,
    /// The restricted Delaunay triangulation afterwards.
    pub mesh: TriMesh,
}

fn subroutine_of(reason: &str) -> Subroutine {
    match reason {
        VOR_EDGE => Subroutine::VorEdge,
        TOPO_DISK => Subroutine::TopoDisk,
        VOR_FACET => Subroutine::VorFacet,
        _ => Subroutine::Silhouette,
    }
}

/// Topology (the survey's procedure) on a given sample, for tests and diagnostics: the
/// points are inserted (after the eight far corners; their normals from
/// [`oracle::Surface::closest_point`]), the whole diagram is checked, and the points the
/// subroutines return are inserted until none fires or `max_insertions` is reached.
///
/// # Errors
/// A kernel failure.
pub fn run_topology(
    surface: &dyn TopologyOracle,
    points: &[DVec3],
    max_insertions: usize,
) -> Result<TopologyRun, MeshingError> {
    let mut d = Driver::new(surface, f64::INFINITY, 0.0);
    insert_corners(&mut d)?;
    for &p in points {
        let (_, n) = surface.closest_point(p);
        d.insert(p, n, None, false, false)?;
    }
    d.queue_everything();
    let mut first = None;
    let mut insertions = std::collections::BTreeMap::new();
    let mut repaired = false;
    for _ in 0..=max_insertions {
        let Some(x) = d.next_violation() else {
            repaired = true;
            break;
        };
        if first.is_none() {
            first = Some((subroutine_of(x.reason), x.point));
        }
        if insertions.values().sum::<usize>() >= max_insertions {
            break;
        }
        if d.insert(x.point, x.normal, x.hint, false, false)? {
            *insertions.entry(x.reason.to_string()).or_default() += 1;
        } else if let Some(s) = x.slot {
            d.rd.mark_stuck(s);
        }
    }
    Ok(TopologyRun {
        first,
        insertions,
        repaired,
        mesh: extract_mesh(&d.rd),
    })
}

fn insert_corners(d: &mut Driver<'_>) -> Result<(), MeshingError> {
    let b = d.rd.surface().bbox();
    let c = b.center();
    let r = 2.0 * b.diagonal().max(f64::MIN_POSITIVE);
    for k in 0..8 {
        let s = DVec3::new(
            if k & 1 == 0 { -r } else { r },
            if k & 2 == 0 { -r } else { r },
            if k & 4 == 0 { -r } else { r },
        );
        d.insert(c + s, DVec3::ZERO, None, false, true)?;
    }
    Ok(())
}

/// A unit direction from the run's seed, away from the coordinate axes (height functions
/// along an axis are degenerate on surfaces of revolution).
fn seed_direction(seed: u64) -> DVec3 {
    let mut x = seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(0x2545_F491_4F6C_DD1D);
    let mut next = || {
        x ^= x >> 33;
        x = x.wrapping_mul(0xff51_afd7_ed55_8ccd);
        x ^= x >> 33;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let theta = 0.3 + 0.9 * next();
    let phi = std::f64::consts::TAU * next();
    DVec3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    )
}

/// Run DelSmSurf2 on `surface`.
pub(crate) fn run(
    surface: &dyn TopologyOracle,
    params: &MeshingParams,
    progress: &mut dyn FnMut(Progress),
) -> Result<(TriMesh, Report), MeshingError> {
    let start = Instant::now();
    let lambda = params.lambda;
    if !(lambda >= 0.0 && lambda.is_finite()) {
        return Err(MeshingError::InvalidParameter(format!(
            "lambda must be a non-negative number, got {lambda}"
        )));
    }
    let diag = surface.bbox().diagonal();
    let min_size = params.min_size.unwrap_or(1e-3 * diag);
    if !(min_size >= 0.0) {
        return Err(MeshingError::InvalidParameter(format!(
            "min_size must be non-negative, got {min_size}"
        )));
    }
    let mut report = Report::default();
    let mut d = Driver::new(surface, lambda, min_size);
    insert_corners(&mut d)?;

    // SampleTopology's seeds: critical points of a height function, plus one point on
    // every component.
    let mut seeds: Vec<SurfacePoint> = Vec::new();
    d.q.height_critical_points(seed_direction(params.seed), &mut seeds);
    for p in surface.seed_points() {
        let (q, n) = surface.closest_point(p);
        if q.is_finite() {
            seeds.push(SurfacePoint {
                point: q,
                normal: n,
            });
        }
    }
    if seeds.is_empty() {
        return Err(MeshingError::NoSurface);
    }
    let mut seed_ids = Vec::new();
    for s in &seeds {
        if d.insert(s.point, s.normal, None, true, false)? {
            *report.insertions.entry(SEED.into()).or_default() += 1;
        }
    }
    for v in 0..d.info.len() as u32 {
        if d.info(VertexId(v)).seed {
            seed_ids.push(VertexId(v));
        }
    }
    d.queue_everything();
    progress(Progress {
        phase: "seed",
        vertices: d.num_sites(),
        restricted_facets: d.rd.num_restricted_facets(),
        queued: d.queued(),
        max_vertices: params.max_vertices,
    });

    let mut stop_reason: Option<String> = None;
    let mut since_progress = 0usize;
    let mut seed_cursor = 0usize;
    loop {
        if let Some(x) = d.next_violation() {
            if d.num_sites() >= params.max_vertices {
                stop_reason = Some(format!(
                    "vertex budget of {} reached with {} items still to check ({} fired)",
                    params.max_vertices,
                    d.queued() + 1,
                    x.reason
                ));
                break;
            }
            if d.insert(x.point, x.normal, x.hint, false, false)? {
                *report.insertions.entry(x.reason.into()).or_default() += 1;
            } else if let Some(s) = x.slot {
                d.rd.mark_stuck(s);
            }
            since_progress += 1;
            if since_progress >= PROGRESS_EVERY {
                since_progress = 0;
                progress(Progress {
                    phase: if d.refine { "refine" } else { "topology" },
                    vertices: d.num_sites(),
                    restricted_facets: d.rd.num_restricted_facets(),
                    queued: d.queued(),
                    max_vertices: params.max_vertices,
                });
            }
            continue;
        }
        if !d.refine {
            // Topology holds: delete the next seed (SampleTopology step 3).
            let mut removed = false;
            while seed_cursor < seed_ids.len() {
                let v = seed_ids[seed_cursor];
                seed_cursor += 1;
                if d.is_site(v) && d.info(v).seed && d.remove(v)? {
                    *report.insertions.entry(SEED_REMOVED.into()).or_default() += 1;
                    removed = true;
                    break;
                }
            }
            if removed {
                continue;
            }
            d.refine = true;
            d.queue_everything();
            continue;
        }
        break;
    }

    // Topology left parts unresolved (repairs below the minimum size): coarsen them
    // until the output is a 2-manifold again.
    let mut coarsened = 0;
    if stop_reason.is_none() && d.topo_skipped > 0 {
        let budget = d.num_sites();
        coarsened = d.coarsen_unresolved(budget)?;
        if coarsened > 0 {
            report.insertions.insert(COARSENED.into(), coarsened);
        }
    }
    let mesh = extract_mesh(&d.rd);
    describe_mesh(&mesh, &mut report);
    report.skipped_below_min_size = d.skipped;
    if mesh.triangles.is_empty() && stop_reason.is_none() {
        stop_reason = Some("no restricted facets: the sample never saw the surface".into());
    }
    if stop_reason.is_none() && d.topo_skipped > 0 {
        stop_reason = Some(format!(
            "{} topology repairs skipped: their points were closer than min_size = {} to the sample{}",
            d.topo_skipped,
            min_size,
            if coarsened > 0 {
                format!(" ({coarsened} crowded non-manifold sites removed there)")
            } else {
                String::new()
            }
        ));
    }
    if stop_reason.is_none() && !(report.closed && report.manifold) {
        stop_reason = Some(
            "output is not a closed 2-manifold (topology violations below the minimum size)".into(),
        );
    }
    report.complete = stop_reason.is_none();
    report.stop_reason = stop_reason;
    report.seconds = start.elapsed().as_secs_f64();
    progress(Progress {
        phase: "done",
        vertices: d.num_sites(),
        restricted_facets: d.rd.num_restricted_facets(),
        queued: 0,
        max_vertices: params.max_vertices,
    });
    Ok((mesh, report))
}
