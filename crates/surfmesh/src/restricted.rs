//! The restricted Delaunay triangulation: the Delaunay facets whose dual
//! Voronoi edge meets the surface, with their surface Delaunay balls,
//! maintained incrementally from del3d's change reports.

use del3d::{Changes, Dual, Facet, InsertOutcome, TetId, Triangulation, VertexId};
use glam::DVec3;
use oracle::{Aabb, Crossing, CrossingKind, Surface};
use rayon::prelude::*;
use smallvec::SmallVec;

use crate::criteria::SurfaceBall;
use crate::geometry::triangle_circumcenter;
use crate::MeshingError;

/// Marker for "no restricted facet here".
const NONE: u32 = u32::MAX;

/// Below this many new tets in a batch, their facets are tested sequentially:
/// a rayon fork costs more than a handful of oracle calls.
const PARALLEL_TETS: usize = 256;

/// A new restricted facet found by a batch: facet, mirror, crossings of its dual.
type Hit = (Facet, Facet, SmallVec<[Crossing; 2]>);

/// Per-tet data, in one record so that testing a facet against an old tet
/// across the cavity boundary touches one cache line instead of three arrays.
#[derive(Clone, Copy, Debug)]
struct TetRecord {
    /// Circumcenter, computed once when the tet is created (each tet serves up
    /// to four dual edges); NaN for infinite tets.
    circumcenter: DVec3,
    /// For every local face: the restricted-facet slot, or NONE.
    facet: [u32; 4],
    /// The round (batch) that created the tet.
    round: u32,
    /// Whether the tet has the infinite vertex.
    infinite: bool,
    /// A radius around the circumcenter that the surface does not enter
    /// ([`Surface::clearance`]; 0 when unknown or for infinite tets).
    clearance: f64,
}

impl TetRecord {
    const EMPTY: TetRecord = TetRecord {
        circumcenter: DVec3::NAN,
        facet: [NONE; 4],
        round: 0,
        infinite: false,
        clearance: 0.0,
    };
}

/// One restricted facet and its surface Delaunay balls.
#[derive(Clone, Debug)]
pub(crate) struct RestrictedFacet {
    /// The three vertices, in the order del3d gives for `facet`.
    pub vertices: [VertexId; 3],
    /// The Delaunay facet, seen from one of its two tets.
    pub facet: Facet,
    /// The same facet seen from the other tet.
    pub mirror: Facet,
    /// One ball per crossing of the dual edge, in order along the edge.
    /// (Inline storage: almost every dual edge crosses once, and a heap
    /// allocation per restricted facet showed in profiles.)
    pub balls: SmallVec<[SurfaceBall; 1]>,
    /// Changes whenever the slot is reused; queue entries compare it.
    pub stamp: u32,
    /// Set when refining this facet failed (its ball center duplicates a
    /// vertex), so the driver never retries it.
    pub stuck: bool,
}

impl RestrictedFacet {
    /// Index of the largest surface Delaunay ball (cmax in the survey).
    pub fn largest_ball(&self) -> &SurfaceBall {
        self.balls
            .iter()
            .max_by(|a, b| a.squared_radius.total_cmp(&b.squared_radius))
            .expect("a restricted facet has at least one ball")
    }
}

/// Restricted Delaunay triangulation of a point sample of a surface.
///
/// Only the facets of tets created by the last insertion or removal are
/// re-tested against the surface; the facets of removed tets leave.
pub(crate) struct RestrictedDelaunay<'s, S: Surface + ?Sized> {
    surface: &'s S,
    /// The surface's box, slightly enlarged: dual edges are clipped to it.
    clip_box: Aabb,
    dt: Triangulation,
    /// What the restricted triangulation keeps per del3d tet slot.
    tets: Vec<TetRecord>,
    slots: Vec<Option<RestrictedFacet>>,
    free_slots: Vec<u32>,
    num_restricted: usize,
    /// Restricted facets incident to each vertex (slot indices).
    vertex_facets: Vec<Vec<u32>>,
    next_stamp: u32,
    /// Round counter marking tets created by the current operation.
    round: u32,
    /// Tets created during the current batch (each once).
    batch_created: Vec<TetId>,
    changes: Changes,
    /// Per tet of `batch_created`: infinite flag, circumcenter, clearance
    /// (None for tets already destroyed again).
    described: Vec<Option<(bool, DVec3, f64)>>,
    /// The batch's new restricted facets, before they get slots.
    hits: Vec<Hit>,
    /// Crossings of one query (sequential path).
    scratch: Vec<Crossing>,
    created_facets: Vec<u32>,
    touched_vertices: Vec<VertexId>,
    /// An unweighted point this close to a vertex is that vertex ([`Self::insert_deferred`]).
    merge_distance: f64,
}

impl<'s, S: Surface + ?Sized> RestrictedDelaunay<'s, S> {
    /// An empty restricted triangulation of `surface`.
    pub fn new(surface: &'s S) -> Self {
        let bbox = surface.bbox();
        let margin = 1e-9 * bbox.diagonal().max(f64::MIN_POSITIVE);
        RestrictedDelaunay {
            surface,
            clip_box: bbox.expanded(margin),
            dt: Triangulation::new(),
            tets: Vec::new(),
            slots: Vec::new(),
            free_slots: Vec::new(),
            num_restricted: 0,
            vertex_facets: Vec::new(),
            next_stamp: 1,
            round: 0,
            batch_created: Vec::new(),
            changes: Changes::default(),
            described: Vec::new(),
            hits: Vec::new(),
            scratch: Vec::new(),
            created_facets: Vec::new(),
            touched_vertices: Vec::new(),
            merge_distance: margin,
        }
    }

    /// Points inserted by [`Self::insert_deferred`] this close to an existing vertex are
    /// taken for it (default: 1e-9 of the bounding-box diagonal).
    pub fn set_merge_distance(&mut self, distance: f64) {
        self.merge_distance = distance;
    }

    /// The surface being meshed.
    pub fn surface(&self) -> &'s S {
        self.surface
    }

    /// The underlying Delaunay triangulation.
    pub fn triangulation(&self) -> &Triangulation {
        &self.dt
    }

    /// The underlying Delaunay triangulation, and the restricted facets' vertices (each
    /// sorted, and the list sorted), when the restricted triangulation is no longer needed.
    pub fn into_parts(self) -> (Triangulation, Vec<[VertexId; 3]>) {
        let mut facets: Vec<[VertexId; 3]> = self
            .facets()
            .map(|(_, f)| {
                let mut v = f.vertices;
                v.sort_unstable();
                v
            })
            .collect();
        facets.sort_unstable();
        (self.dt, facets)
    }

    /// Number of restricted facets.
    pub fn num_restricted_facets(&self) -> usize {
        self.num_restricted
    }

    /// The restricted facet in `slot`, if alive.
    pub fn facet(&self, slot: u32) -> Option<&RestrictedFacet> {
        self.slots.get(slot as usize).and_then(|s| s.as_ref())
    }

    /// Mark a facet as impossible to refine.
    pub fn mark_stuck(&mut self, slot: u32) {
        if let Some(Some(f)) = self.slots.get_mut(slot as usize) {
            f.stuck = true;
        }
    }

    /// All alive restricted facets with their slots.
    pub fn facets(&self) -> impl Iterator<Item = (u32, &RestrictedFacet)> + '_ {
        self.slots
            .iter()
            .enumerate()
            .filter_map(|(i, s)| s.as_ref().map(|f| (i as u32, f)))
    }

    /// Slots of the restricted facets incident to `v`.
    pub fn vertex_facets(&self, v: VertexId) -> &[u32] {
        self.vertex_facets
            .get(v.index())
            .map(|v| v.as_slice())
            .unwrap_or(&[])
    }

    /// Restricted facets created by the last operation.
    pub fn created_facets(&self) -> &[u32] {
        &self.created_facets
    }

    /// Vertices of restricted facets created or destroyed by the last operation.
    pub fn touched_vertices(&self) -> &[VertexId] {
        &self.touched_vertices
    }

    /// Insert a point and update the restricted facets from the change report.
    ///
    /// # Errors
    /// Fails when del3d rejects the point (non-finite coordinates).
    pub fn insert(&mut self, p: DVec3, hint: Option<TetId>) -> Result<InsertOutcome, MeshingError> {
        self.begin_batch();
        let out = self.insert_deferred(p, hint);
        self.finish_batch();
        out
    }

    /// Remove a vertex and update the restricted facets.
    ///
    /// # Errors
    /// Fails when del3d cannot remove the vertex.
    pub fn remove(&mut self, v: VertexId) -> Result<(), MeshingError> {
        self.begin_batch();
        let out = self.remove_deferred(v);
        self.finish_batch();
        out
    }

    /// Insert a weighted point (a protecting ball of squared radius `w`) inside a batch.
    ///
    /// # Errors
    /// Fails when del3d rejects the point (non-finite coordinates or weight).
    pub fn insert_weighted_deferred(
        &mut self,
        p: DVec3,
        w: f64,
        hint: Option<TetId>,
    ) -> Result<InsertOutcome, MeshingError> {
        let out = self.dt.insert_weighted(p, w, hint, &mut self.changes)?;
        self.record_changes();
        Ok(out)
    }

    /// Remove a vertex inside a batch.
    ///
    /// # Errors
    /// Fails when del3d cannot remove the vertex.
    pub fn remove_deferred(&mut self, v: VertexId) -> Result<(), MeshingError> {
        self.dt.remove(v, &mut self.changes)?;
        self.record_changes();
        Ok(())
    }

    /// Start a batch of insertions whose new facets are tested against the
    /// surface together (in parallel) by [`Self::finish_batch`].
    ///
    /// Between the two calls the Delaunay triangulation is current, facets
    /// destroyed by the batch's insertions are gone, and facets it creates are
    /// not yet known.
    pub fn begin_batch(&mut self) {
        self.created_facets.clear();
        self.touched_vertices.clear();
        self.batch_created.clear();
        self.round = self.round.wrapping_add(1);
    }

    /// Insert a point inside a batch.
    ///
    /// A point within the merge distance ([`Self::set_merge_distance`]) of a vertex is that
    /// vertex ([`InsertOutcome::Duplicate`]): points computed apart for the same place (the
    /// surface crossings of several Voronoi edges through one Voronoi vertex on the surface,
    /// where symmetric samples make it degenerate) differ in their last bits, and as separate
    /// vertices they make facets no refinement can shape, and an output two vertices of
    /// which a reader welds into one.
    ///
    /// # Errors
    /// Fails when del3d rejects the point (non-finite coordinates), or cannot take a merged
    /// point out again.
    pub fn insert_deferred(
        &mut self,
        p: DVec3,
        hint: Option<TetId>,
    ) -> Result<InsertOutcome, MeshingError> {
        let out = self.dt.insert(p, hint, &mut self.changes)?;
        // The new vertex's nearest neighbour is one of its Delaunay neighbours, all of them
        // vertices of the tets it created. (Not the tet the point falls in: where samples
        // are coplanar, a vertex's star can be flatter than the bits in which two copies
        // differ, and the copy falls outside it.)
        let copy_of = match out {
            InsertOutcome::Inserted(v) => self.changes.created.iter().find_map(|&t| {
                self.dt.tet_vertices(t).into_iter().find(|&u| {
                    u != v
                        && !u.is_infinite()
                        && (self.dt.point(u) - p).length() <= self.merge_distance
                })
            }),
            _ => None,
        };
        self.record_changes();
        match (copy_of, out) {
            (Some(u), InsertOutcome::Inserted(v)) => {
                self.remove_deferred(v)?;
                Ok(InsertOutcome::Duplicate(u))
            }
            _ => Ok(out),
        }
    }

    /// Take in one change report: facets of removed tets leave (their dual
    /// edge changed), created tets wait for the end of the batch.
    fn record_changes(&mut self) {
        let changes = std::mem::take(&mut self.changes);
        for &t in &changes.removed {
            let Some(rec) = self.tets.get(t.index()) else {
                continue;
            };
            for slot in rec.facet {
                if slot != NONE {
                    self.remove_slot(slot);
                }
            }
        }
        let max_tet = changes
            .created
            .iter()
            .map(|t| t.index() + 1)
            .max()
            .unwrap_or(0);
        if self.tets.len() < max_tet {
            self.tets.resize(max_tet, TetRecord::EMPTY);
        }
        for &t in &changes.created {
            let rec = &mut self.tets[t.index()];
            rec.facet = [NONE; 4];
            if rec.round != self.round {
                rec.round = self.round;
                self.batch_created.push(t);
            }
        }
        self.changes = changes;
    }

    /// Test the facets of the batch's surviving new tets against the surface
    /// and add the restricted ones.
    pub fn finish_batch(&mut self) {
        let created = std::mem::take(&mut self.batch_created);
        let parallel = created.len() >= PARALLEL_TETS && rayon::current_num_threads() > 1;
        // Circumcenter and clearance of every new tet (a field evaluation each
        // for an implicit surface: in parallel for large batches).
        let (dt, surface) = (&self.dt, self.surface);
        let describe = |t: TetId| -> Option<(bool, DVec3, f64)> {
            if !dt.is_tet_alive(t) {
                return None;
            }
            if dt.is_infinite_tet(t) {
                return Some((true, DVec3::NAN, 0.0));
            }
            let cc = dt.circumcenter(t);
            Some((false, cc, surface.clearance(cc)))
        };
        if parallel {
            created
                .par_iter()
                .map(|&t| describe(t))
                .collect_into_vec(&mut self.described);
        } else {
            self.described.clear();
            self.described.extend(created.iter().map(|&t| describe(t)));
        }
        for (&t, d) in created.iter().zip(&self.described) {
            if let Some((infinite, circumcenter, clearance)) = *d {
                let rec = &mut self.tets[t.index()];
                rec.infinite = infinite;
                rec.circumcenter = circumcenter;
                rec.clearance = clearance;
            }
        }
        // Then every new facet once (a facet between two new tets from the
        // smaller id), tested end to end where its tet's data was just read:
        // ownership, dual edge, the clearance shortcut, the oracle query.
        let (dt, tets, round, clip_box) = (&self.dt, &self.tets, self.round, &self.clip_box);
        let test_facets_of = |t: TetId, scratch: &mut Vec<Crossing>, hits: &mut Vec<Hit>| {
            if !dt.is_tet_alive(t) {
                return;
            }
            for lf in 0..4u8 {
                let f = Facet { tet: t, lf };
                let m = dt.mirror_facet(f);
                let mirror_is_new = tets.get(m.tet.index()).is_some_and(|r| r.round == round);
                if mirror_is_new && m.tet < t {
                    continue;
                }
                if dt.facet_vertices(f).iter().any(|v| v.is_infinite()) {
                    continue;
                }
                let d = dual(dt, tets, clip_box, f, m);
                if clear_of_surface(tets, f, m, &d) {
                    continue;
                }
                match d {
                    Dual::Segment(a, b) if a == b => continue,
                    Dual::Segment(a, b) => surface.segment_crossings(a, b, scratch),
                    Dual::Ray { origin, direction } => {
                        surface.ray_crossings(origin, direction, scratch)
                    }
                }
                scratch.retain(|c| ball_is_empty(dt, f, c.point));
                if !scratch.is_empty() {
                    hits.push((f, m, SmallVec::from_slice(scratch)));
                }
            }
        };
        let mut hits = std::mem::take(&mut self.hits);
        hits.clear();
        if parallel {
            let parts: Vec<Vec<Hit>> = created
                .par_chunks(64)
                .map_init(Vec::new, |scratch, chunk| {
                    let mut part = Vec::new();
                    for &t in chunk {
                        test_facets_of(t, scratch, &mut part);
                    }
                    part
                })
                .collect();
            hits.extend(parts.into_iter().flatten());
        } else {
            let mut scratch = std::mem::take(&mut self.scratch);
            for &t in &created {
                test_facets_of(t, &mut scratch, &mut hits);
            }
            self.scratch = scratch;
        }
        for (f, m, crossings) in hits.drain(..) {
            self.add_facet(f, m, &crossings);
        }
        self.hits = hits;
        self.batch_created = created;
    }

    /// The shape of the restricted facets around `v`; `None` when there are none.
    pub(crate) fn vertex_link_shape(&self, v: VertexId) -> Option<LinkShape> {
        let slots = self.vertex_facets(v);
        if slots.is_empty() {
            return None;
        }
        let mut link: Vec<[VertexId; 2]> = Vec::with_capacity(slots.len());
        for &s in slots {
            let f = self.facet(s).expect("vertex lists hold alive facets");
            let others: Vec<VertexId> = f.vertices.iter().copied().filter(|&w| w != v).collect();
            link.push([others[0], others[1]]);
        }
        Some(link_shape(&link))
    }

    /// Whether the restricted facets around `v` form one closed disk (TopoDisk's test), or
    /// there are none (then `v` is not part of the output).
    pub fn vertex_is_manifold(&self, v: VertexId) -> bool {
        matches!(self.vertex_link_shape(v), None | Some(LinkShape::Disk))
    }

    fn add_facet(&mut self, f: Facet, m: Facet, crossings: &[Crossing]) {
        let vertices = self.dt.facet_vertices(f);
        let p0 = self.dt.point(vertices[0]);
        // In a weighted triangulation the ball is orthogonal to the vertices' balls: its
        // squared radius is the power distance, which is the same from all three vertices.
        let w0 = self.dt.weight(vertices[0]);
        let balls = crossings
            .iter()
            .map(|c| SurfaceBall {
                center: c.point,
                normal: c.normal,
                squared_radius: (c.point - p0).length_squared() - w0,
                tangential: c.kind == CrossingKind::Tangential,
            })
            .collect();
        let stamp = self.next_stamp;
        self.next_stamp = self.next_stamp.wrapping_add(1).max(1);
        let rec = RestrictedFacet {
            vertices,
            facet: f,
            mirror: m,
            balls,
            stamp,
            stuck: false,
        };
        let slot = match self.free_slots.pop() {
            Some(s) => {
                self.slots[s as usize] = Some(rec);
                s
            }
            None => {
                self.slots.push(Some(rec));
                (self.slots.len() - 1) as u32
            }
        };
        self.num_restricted += 1;
        self.tets[f.tet.index()].facet[f.lf as usize] = slot;
        let mi = m.tet.index();
        if mi >= self.tets.len() {
            self.tets.resize(mi + 1, TetRecord::EMPTY);
        }
        self.tets[mi].facet[m.lf as usize] = slot;
        for v in vertices {
            let vi = v.index();
            if vi >= self.vertex_facets.len() {
                self.vertex_facets.resize_with(vi + 1, Vec::new);
            }
            self.vertex_facets[vi].push(slot);
            self.touched_vertices.push(v);
        }
        self.created_facets.push(slot);
    }

    fn remove_slot(&mut self, slot: u32) {
        let Some(rec) = self.slots[slot as usize].take() else {
            return;
        };
        for h in [rec.facet, rec.mirror] {
            if let Some(e) = self.tets.get_mut(h.tet.index()) {
                if e.facet[h.lf as usize] == slot {
                    e.facet[h.lf as usize] = NONE;
                }
            }
        }
        for v in rec.vertices {
            let list = &mut self.vertex_facets[v.index()];
            if let Some(pos) = list.iter().position(|&s| s == slot) {
                list.swap_remove(pos);
            }
            self.touched_vertices.push(v);
        }
        self.free_slots.push(slot);
        self.num_restricted -= 1;
    }
}

/// Whether the dual segment `d` of facet `f` (mirror `m`) certainly misses the
/// surface: it lies in the union of the two surface-free balls around its tets'
/// circumcenters (each shrunk by the circumcenter's distance to the facet's
/// axis, where the segment's ends are). One field evaluation per tet instead
/// of a segment query per facet.
fn clear_of_surface(tets: &[TetRecord], f: Facet, m: Facet, d: &Dual) -> bool {
    let Dual::Segment(a, b) = *d else {
        return false;
    };
    let (rf, rm) = (&tets[f.tet.index()], &tets[m.tet.index()]);
    if !(rf.clearance > 0.0 && rm.clearance > 0.0) {
        return false;
    }
    // The segment's ends are the two circumcenters projected on the axis, in
    // either order; a circumcenter is nearest to its own projection.
    let (da, db) = (
        (rf.circumcenter - a)
            .length()
            .min((rf.circumcenter - b).length()),
        (rm.circumcenter - a)
            .length()
            .min((rm.circumcenter - b).length()),
    );
    let reach = (rf.clearance - da) + (rm.clearance - db);
    // Slack for rounding, relative to the operands, not to their difference: a near-flat tet
    // on a flat face of the hull (a vertex 4e-15 above the plane of the others) has its
    // circumcenter 4e16 away, where clearance and distance agree to the last bits only, so
    // their difference is rounding noise of a few units, and a margin relative to that
    // noise declared facets across the face clear of it: holes in the face's interior that
    // no refinement could close.
    let slack = 1e-9 * (rf.clearance + da + rm.clearance + db);
    reach - slack > (b - a).length()
}

/// How far inside a surface Delaunay ball, relative to its radius, a vertex
/// must be for the ball to count as not empty: scale-free, and above the
/// rounding of a crossing (1e-12 of the bbox diagonal by default, so a vertex
/// on the sphere seems inside by about 4e-12·diagonal/r of the radius: far
/// below 1e-6 for any ball above 1e-5 of the diagonal).
const EMPTY_BALL_SLACK: f64 = 1e-6;

/// Whether the ball centered at `x` (a crossing of facet `f`'s dual edge)
/// through the facet's vertices holds no vertex of the tet containing `x`,
/// as every point of the Voronoi edge must.
///
/// The edge's extent comes from its tets' circumcenters, which can lie
/// anywhere on the axis for a near-flat tet (four samples almost on a circle:
/// any four coplanar samples of a sphere). The segment then reached a crossing
/// on the far side of the surface, a "ball" with a sample at its very center;
/// refining it inserted a vertex a few ulps from that sample (no exact
/// duplicate, so del3d took it), and the needles around it stopped the run
/// non-manifold at the minimum size — for some boxes and sizes, at any scale,
/// depending on rounding. Such a crossing is dropped; the facet is restricted
/// only if another one remains.
fn ball_is_empty(dt: &Triangulation, f: Facet, x: DVec3) -> bool {
    let corners = dt.facet_vertices(f);
    // In power distances (weights are 0 without protection, and then this is the plain
    // distance test): no other vertex may be closer than the facet's own, up to the slack.
    let d0 = (x - dt.point(corners[0])).length_squared();
    let floor = d0 - dt.weight(corners[0]) - d0 * (1.0 - (1.0 - EMPTY_BALL_SLACK).powi(2));
    let t = dt.locate(x, Some(f.tet));
    if t == TetId::NONE {
        return true;
    }
    dt.tet_vertices(t)
        .into_iter()
        .filter(|v| !v.is_infinite() && !corners.contains(v))
        .all(|v| (dt.point(v) - x).length_squared() - dt.weight(v) >= floor)
}

/// The dual Voronoi edge of facet `f` (mirror `m`), built on the facet's own
/// axis: the line through the triangle's circumcenter along its normal. The
/// tets' cached circumcenters only bound the edge along that line.
///
/// Why not the segment between the two circumcenters: a near-flat tet (four
/// sample points almost on one circle, common once every point lies on a
/// smooth surface) has an ill-conditioned circumcenter — off by a few percent
/// of its radius even with an exact orientation in the denominator — and a
/// crossing on such a segment is not equidistant from the facet's vertices, so
/// its "surface Delaunay ball" is not empty and refinement puts points next to
/// existing vertices. (Checking that a circumcenter is equidistant from its
/// four vertices does not detect this: near four almost cocircular points the
/// whole axis of their circle is almost equidistant.) On the axis every point is equidistant from the three
/// vertices; a wrong extent only matters for the flat tet's fourth vertex,
/// which lies almost on the facet's circle, so the ball is still nearly empty.
fn dual(dt: &Triangulation, tets: &[TetRecord], clip_box: &Aabb, f: Facet, m: Facet) -> Dual {
    let (f_inf, m_inf) = (tets[f.tet.index()].infinite, tets[m.tet.index()].infinite);
    if f_inf && m_inf {
        // Both sides infinite only happens for a flat triangulation.
        return dt.facet_dual(f);
    }
    // Orient the axis from the finite side `fin` towards its mirror.
    let (fin, other, other_inf) = if f_inf { (m, f, f_inf) } else { (f, m, m_inf) };
    let corners = dt.facet_vertices(fin);
    let [p, q, r] = corners.map(|v| dt.point(v));
    let n = (q - p).cross(r - p).normalize_or_zero();
    if n == DVec3::ZERO {
        // Three collinear vertices (allowed by the symbolic perturbation): the
        // facet has no plane, hence no axis. The axis used to come out as NaN,
        // which found no crossing after sending every triangle of a mesh
        // surface through the exact predicates (a 5× slower run); an empty
        // dual gives the same answer at once. Such a facet has no area, so it
        // cannot belong to a valid output anyway; its vertices' other facets
        // decide the manifold test.
        return Dual::Segment(p, p);
    }
    let center = if dt.is_weighted() {
        // The dual edge lies on the facet's power line, through its weighted circumcenter.
        let [wp, wq, wr] = corners.map(|v| dt.weight(v));
        del3d::predicates::power_center_facet(p, wp, q, wq, r, wr)
    } else {
        triangle_circumcenter(p, q, r)
    };
    let t_in = (tets[fin.tet.index()].circumcenter - center).dot(n);
    let t_out = if other_inf {
        f64::INFINITY
    } else {
        (tets[other.tet.index()].circumcenter - center).dot(n)
    };
    // A circumcenter that is not a number (an exactly flat tet) bounds
    // nothing: test the whole axis.
    let (lo, hi) = if t_in.is_nan() || t_out.is_nan() {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        (t_in.min(t_out), t_in.max(t_out))
    };
    // Clip to the surface's box in the facet's own frame. Near-flat tets have
    // circumcenters 1e12 away; a segment to such a point, handed over as is,
    // leaves the oracle a parameter t whose last bit is 1e-4 in space, and its
    // "crossings" fall off the surface by that much. Here the ends are
    // computed from the facet's circumcenter, which lies near the surface.
    match clip_box.clip_line(center, n, lo, hi) {
        Some((a, b)) => Dual::Segment(center + a * n, center + b * n),
        None => Dual::Segment(center, center),
    }
}

/// The shape of the restricted facets around one vertex.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum LinkShape {
    /// One closed fan: the vertex is interior to a 2-manifold.
    Disk,
    /// One open fan: the vertex is on the boundary of a 2-manifold with boundary.
    HalfDisk,
    /// Anything else (several fans, an edge with three or more triangles, ...).
    NonManifold,
}

/// Classify the link of a vertex. `facets` holds the other two vertices of
/// each restricted facet around it; the link is the graph of those edges.
pub(crate) fn link_shape(facets: &[[VertexId; 2]]) -> LinkShape {
    let n = facets.len();
    if n == 0 {
        return LinkShape::NonManifold;
    }
    let mut ends: Vec<VertexId> = facets.iter().flat_map(|e| e.iter().copied()).collect();
    ends.sort_unstable();
    // Link vertices used once are the ends of an open fan; more than twice is a fin.
    let mut open_ends = Vec::new();
    let mut i = 0;
    while i < ends.len() {
        let mut j = i + 1;
        while j < ends.len() && ends[j] == ends[i] {
            j += 1;
        }
        match j - i {
            1 => open_ends.push(ends[i]),
            2 => {}
            _ => return LinkShape::NonManifold,
        }
        i = j;
    }
    let (start, expected) = match open_ends.len() {
        0 if n >= 3 => (facets[0][0], LinkShape::Disk),
        2 => (open_ends[0], LinkShape::HalfDisk),
        _ => return LinkShape::NonManifold,
    };
    // Walk the fan from `start`; it must use every edge exactly once.
    let mut used = vec![false; n];
    let mut cur = start;
    for _ in 0..n {
        let Some(next) = (0..n).find(|&k| !used[k] && (facets[k][0] == cur || facets[k][1] == cur))
        else {
            return LinkShape::NonManifold;
        };
        used[next] = true;
        cur = if facets[next][0] == cur {
            facets[next][1]
        } else {
            facets[next][0]
        };
    }
    let closed_where_expected = match expected {
        LinkShape::Disk => cur == start,
        _ => cur == open_ends[1],
    };
    if closed_where_expected {
        expected
    } else {
        LinkShape::NonManifold
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_far_circumcenter_does_not_clear_a_dual_segment_by_rounding() {
        // Measured on two boxes a quarter unit apart: a facet of the flat face z = 20, one
        // tet below (circumcenter 2.09 under the face, 0.84 from the rest of the surface),
        // the other a sliver up to a vertex 4e-15 above the face, whose circumcenter is
        // 3.8e16 above it. The dual segment, clipped to the box, crosses the face.
        let (x, y) = (37.60788986284205, 2.0729432105135794);
        let below = DVec3::new(x, y, 17.910594211885186);
        let far = DVec3::new(x, y, 3.846011603923654e16);
        let record = |circumcenter: DVec3, clearance: f64| TetRecord {
            circumcenter,
            clearance,
            ..TetRecord::EMPTY
        };
        // The far tet's clearance as a distance to the face computes it: its last bit (8
        // units at 4e16) rounds differently from the distance to the segment's end.
        let tets = [record(below, 0.8385), record(far, far.z - 20.0)];
        let f = Facet {
            tet: TetId(0),
            lf: 0,
        };
        let m = Facet {
            tet: TetId(1),
            lf: 0,
        };
        let d = Dual::Segment(below, DVec3::new(x, y, 20.00000004919413));
        assert!(!clear_of_surface(&tets, f, m, &d));
        // Near circumcenters whose balls do cover the segment still clear it.
        let near = DVec3::new(x, y, 21.0);
        let tets = [record(below, 1.5), record(near, 1.7)];
        let d = Dual::Segment(below, DVec3::new(x, y, 20.5));
        assert!(clear_of_surface(&tets, f, m, &d));
    }

    /// Whether the restricted facets around a vertex form one topological
    /// disk. `facets` holds the other two vertices of each facet around it.
    fn link_is_disk(facets: &[[VertexId; 2]]) -> bool {
        link_shape(facets) == LinkShape::Disk
    }

    fn v(i: u32) -> VertexId {
        VertexId(i)
    }

    #[test]
    fn a_closed_fan_is_a_disk() {
        let fan = [[v(1), v(2)], [v(2), v(3)], [v(3), v(4)], [v(4), v(1)]];
        assert!(link_is_disk(&fan));
    }

    #[test]
    fn two_fans_an_open_fan_and_a_fin_are_not_disks() {
        let two = [
            [v(1), v(2)],
            [v(2), v(3)],
            [v(3), v(1)],
            [v(4), v(5)],
            [v(5), v(6)],
            [v(6), v(4)],
        ];
        assert!(!link_is_disk(&two));
        let open = [[v(1), v(2)], [v(2), v(3)], [v(3), v(4)]];
        assert!(!link_is_disk(&open));
        let fin = [
            [v(1), v(2)],
            [v(2), v(3)],
            [v(3), v(1)],
            [v(1), v(4)],
            [v(4), v(1)],
        ];
        assert!(!link_is_disk(&fin));
    }

    // Properties of the restricted Delaunay triangulation itself: every surface
    // Delaunay ball is centered on the surface, passes through its facet's three
    // vertices and holds no sample point — also where many tets are near-flat
    // (all samples on spheres, mirrored so that many are nearly cocircular).

    use glam::DVec3;
    use oracle::implicit::ImplicitSurface;
    use oracle::Aabb;
    use rand::{Rng, SeedableRng};
    use rand_pcg::Pcg64;

    /// A surface that answers only the required [`Surface`] methods, by delegation, and
    /// keeps the trait's defaults for the optional ones: no clearance shortcut, no
    /// topology oracle.
    struct DefaultsOnly<'a, S: Surface>(pub &'a S);

    impl<S: Surface> Surface for DefaultsOnly<'_, S> {
        fn bbox(&self) -> Aabb {
            self.0.bbox()
        }
        fn segment_crossings(&self, a: DVec3, b: DVec3, out: &mut Vec<Crossing>) {
            self.0.segment_crossings(a, b, out)
        }
        fn ray_crossings(&self, o: DVec3, d: DVec3, out: &mut Vec<Crossing>) {
            self.0.ray_crossings(o, d, out)
        }
        fn closest_point(&self, p: DVec3) -> (DVec3, DVec3) {
            self.0.closest_point(p)
        }
        fn is_inside(&self, p: DVec3) -> bool {
            self.0.is_inside(p)
        }
        fn seed_points(&self) -> Vec<DVec3> {
            self.0.seed_points()
        }
    }

    fn two_spheres() -> ImplicitSurface {
        let f = |p: DVec3| (p.length() - 1.0).min((p - DVec3::new(3.0, 0.0, 0.0)).length() - 1.0);
        ImplicitSurface::new(
            f,
            Aabb::new(DVec3::new(-1.5, -1.5, -1.5), DVec3::new(4.5, 1.5, 1.5)),
        )
        .with_lipschitz(1.0)
    }

    #[test]
    fn surface_delaunay_balls_are_empty_and_circumscribe_their_facet() {
        let s = two_spheres();
        let mut rng = Pcg64::seed_from_u64(7);
        let mut rd = RestrictedDelaunay::new(&s);
        let mut points = Vec::new();
        // Latitude rings (many exactly cocircular points: near-flat tets with
        // ill-conditioned circumcenters) plus random directions.
        let mut dirs = Vec::new();
        for i in 1..12 {
            let theta = std::f64::consts::PI * i as f64 / 12.0;
            for j in 0..24 {
                let phi = std::f64::consts::TAU * j as f64 / 24.0;
                dirs.push(DVec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                ));
            }
        }
        for _ in 0..200 {
            dirs.push(
                DVec3::new(
                    rng.gen::<f64>() - 0.5,
                    rng.gen::<f64>() - 0.5,
                    rng.gen::<f64>() - 0.5,
                )
                .normalize(),
            );
        }
        for d in dirs {
            // The same direction on both spheres: mirrored, nearly cocircular sets.
            for c in [DVec3::ZERO, DVec3::new(3.0, 0.0, 0.0)] {
                let p = c + d;
                rd.insert(p, None).expect("finite point");
                points.push(p);
            }
        }
        assert!(rd.num_restricted_facets() > 500);
        rd.triangulation()
            .validate()
            .expect("valid Delaunay triangulation");
        let dt = rd.triangulation();
        for (_, f) in rd.facets() {
            let corners = f.vertices.map(|v| dt.point(v));
            for ball in &f.balls {
                let r = ball.radius();
                let (q, _) = s.closest_point(ball.center);
                assert!(
                    (q - ball.center).length() < 1e-9,
                    "ball center off the surface"
                );
                for c in corners {
                    let d = (c - ball.center).length();
                    assert!(
                        (d - r).abs() <= 1e-9 * r.max(1.0),
                        "facet vertex at {d}, radius {r}"
                    );
                }
                for p in &points {
                    let d = (*p - ball.center).length();
                    assert!(
                        d >= r * (1.0 - 1e-6),
                        "sample {p} inside a surface Delaunay ball: {d} < {r}"
                    );
                }
            }
        }
    }

    /// Skipping facets whose dual edge lies in two surface-free balls (one
    /// clearance query per tet) must give exactly the restricted facets that
    /// testing every dual edge gives, on a sample that puts many tets near the
    /// surface: surface points and, one in ten, points off the surface.
    fn check_clearance_culling<S: Surface>(surface: &S) {
        // The same surface without the clearance shortcut (the trait's default).
        let without = DefaultsOnly(surface);
        let mut rng = Pcg64::seed_from_u64(11);
        let mut a = RestrictedDelaunay::new(surface);
        let mut b = RestrictedDelaunay::new(&without);
        let bb = surface.bbox();
        let mut clear = 0;
        for i in 0..3000 {
            let x = DVec3::new(
                rng.gen_range(bb.min.x..bb.max.x),
                rng.gen_range(bb.min.y..bb.max.y),
                rng.gen_range(bb.min.z..bb.max.z),
            );
            let p = if i % 10 == 0 {
                x
            } else {
                surface.closest_point(x).0
            };
            a.insert(p, None).expect("finite point");
            b.insert(p, None).expect("finite point");
            clear += (surface.clearance(x) > 0.0) as usize;
        }
        assert!(
            clear > 300,
            "the surface hardly reports clearances: {clear}"
        );
        let (ka, kb) = (facet_keys(&a), facet_keys(&b));
        assert!(ka.len() > 1000, "{}", ka.len());
        assert_eq!(ka, kb);
    }

    #[test]
    fn a_point_within_the_merge_distance_of_a_vertex_is_that_vertex() {
        let s = two_spheres();
        let mut rd = RestrictedDelaunay::new(&s);
        let mut rng = Pcg64::seed_from_u64(3);
        for _ in 0..60 {
            let d = DVec3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            );
            if d.length() > 0.1 {
                rd.insert(d.normalize(), None).unwrap();
            }
        }
        let p = DVec3::new(0.6, 0.0, 0.8);
        let InsertOutcome::Inserted(v) = rd.insert(p, None).unwrap() else {
            panic!("a new point is a vertex");
        };
        let n = rd.triangulation().num_vertices();
        // The default merge distance (1e-9 of the diagonal): the last bits differ, no more.
        let copy = p + DVec3::new(3e-16, -2e-16, 1e-16);
        assert!(matches!(rd.insert(copy, None).unwrap(), InsertOutcome::Duplicate(u) if u == v));
        let apart = p + DVec3::new(1e-6, 0.0, 0.0);
        assert!(matches!(
            rd.insert(apart, None).unwrap(),
            InsertOutcome::Inserted(_)
        ));
        rd.set_merge_distance(1e-3);
        let near = p + DVec3::new(0.0, 5e-4, 0.0);
        assert!(matches!(
            rd.insert(near, None).unwrap(),
            InsertOutcome::Duplicate(_)
        ));
        assert_eq!(rd.triangulation().num_vertices(), n + 1);
    }

    #[test]
    fn a_copy_outside_the_flat_star_of_a_coplanar_vertex_is_still_merged() {
        // Samples of a flat face: a vertex's star among coplanar points is as thin as the
        // bits in which they leave the plane, and a copy of the vertex a few units in the
        // last place below it falls in a tet that is not in that star.
        let s = two_spheres();
        let mut rd = RestrictedDelaunay::new(&s);
        let mut rng = Pcg64::seed_from_u64(5);
        let mut originals = Vec::new();
        for i in 0..12 {
            for j in 0..12 {
                let jitter = rng.gen_range(-1.0..1.0) * 1e-17;
                let p = DVec3::new(0.1 * i as f64, 0.1 * j as f64, jitter);
                if let InsertOutcome::Inserted(v) = rd.insert(p, None).unwrap() {
                    originals.push((v, p));
                }
            }
        }
        for _ in 0..40 {
            let p = DVec3::new(
                rng.gen_range(0.0..1.1),
                rng.gen_range(0.0..1.1),
                rng.gen_range(0.05..0.5),
            );
            rd.insert(p, None).unwrap();
            rd.insert(p * DVec3::new(1.0, 1.0, -1.0), None).unwrap();
        }
        assert_eq!(originals.len(), 144);
        let mut outside_star = 0;
        let mut merged = 0;
        for (v, p) in originals {
            for dz in [-6e-18, 6e-18, -3e-17] {
                let copy = DVec3::new(p.x, p.y, p.z + dz);
                let t = rd.triangulation().locate(copy, None);
                if !rd.triangulation().tet_vertices(t).contains(&v) {
                    outside_star += 1;
                }
                if matches!(rd.insert(copy, None).unwrap(), InsertOutcome::Duplicate(u) if u == v) {
                    merged += 1;
                }
            }
        }
        assert_eq!(merged, 3 * 144);
        assert!(
            outside_star > 0,
            "no copy fell outside its vertex's star: the test tests nothing"
        );
    }

    #[test]
    fn clearance_culling_keeps_every_restricted_facet() {
        let torus = oracle::implicit::builtin::torus();
        check_clearance_culling(&torus);
        // The same torus as a triangle mesh (its own remesh): the grid clearance.
        let params =
            crate::MeshingParams::new(crate::DelSmSurf1Params::default().with_uniform_size(0.05));
        let (mesh, _) = crate::mesh_surface(&torus, &params, &mut |_| {}).expect("meshing");
        let mesh_torus = oracle::MeshSurface::new(mesh).expect("a clean mesh");
        check_clearance_culling(&mesh_torus);
    }

    /// The restricted facets as sorted vertex triples with their ball counts.
    fn facet_keys<S: Surface + ?Sized>(rd: &RestrictedDelaunay<'_, S>) -> Vec<([u32; 3], usize)> {
        let mut v: Vec<([u32; 3], usize)> = rd
            .facets()
            .map(|(_, f)| {
                let mut k = f.vertices.map(|v| v.0);
                k.sort_unstable();
                (k, f.balls.len())
            })
            .collect();
        v.sort_unstable();
        v
    }
}
