//! DelSmSurf1 (Boissonnat–Oudot): refine restricted facets whose surface
//! Delaunay balls are too large, too skinny or too far from the surface,
//! then refine around non-manifold vertices until the output is a closed
//! 2-manifold.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use del3d::{InsertOutcome, VertexId};
use glam::DVec3;
use oracle::{Surface, TriMesh};
use rayon::prelude::*;

use crate::criteria::{FacetCriterion, FacetView};
use crate::geometry::triangle_circumcenter;
use crate::initial::{initial_sample, spanning_points};
use crate::output::{describe_mesh, extract_mesh};
use crate::params::{ResolvedDelSmSurf1, SizeBound};
use crate::report::{Progress, Report};
use crate::restricted::{link_shape, LinkShape, RestrictedDelaunay};
use crate::MeshingError;

/// How often (in insertions) the progress callback is called.
const PROGRESS_EVERY: usize = 512;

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
        let corners = f.vertices.map(|v| dt.point(v));
        let mut best: Option<(f64, usize)> = None;
        let mut center = None;
        let mut center_r2 = -1.0;
        for ball in &f.balls {
            let view = FacetView { corners, ball };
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

/// Run DelSmSurf1 on `surface`.
pub(crate) fn run<S: Surface + ?Sized>(
    surface: &S,
    params: &ResolvedDelSmSurf1,
    progress: &mut dyn FnMut(Progress),
) -> Result<(TriMesh, Report), MeshingError> {
    let start = Instant::now();
    let criteria = CriteriaSet::new(params);
    // The coverage witnesses are only needed once the criteria hold: sample
    // them in a background task while refinement runs — unless the caller
    // asked for one thread (a rayon pool of one), then at the point of use.
    let sample = move || {
        oracle::lfs::sample_surface(surface, Coverage::WITNESSES, params.seed)
            .into_iter()
            .map(|(p, _)| p)
            .collect::<Vec<DVec3>>()
    };
    let wanted = params.check_coverage && criteria.size.is_some();
    if rayon::current_num_threads() <= 1 {
        let coverage = wanted.then(|| Coverage::lazy(Box::new(sample)));
        return refine(surface, params, progress, criteria, coverage, start);
    }
    // The sampler is a task of rayon's pool, not a thread of its own: it uses
    // the pool itself, and a pool worker blocked on a thread that waits for
    // the pool deadlocks once every worker runs a mesher (concurrent callers).
    let slot: SamplerSlot = Mutex::new(None);
    rayon::in_place_scope(|scope| {
        let coverage = wanted.then(|| {
            scope.spawn(|_| {
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(sample));
                *slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(result);
            });
            Coverage::background(&slot)
        });
        refine(surface, params, progress, criteria, coverage, start)
    })
}

/// DelSmSurf1's refinement loop (see [`run`]).
fn refine<S: Surface + ?Sized>(
    surface: &S,
    params: &ResolvedDelSmSurf1,
    progress: &mut dyn FnMut(Progress),
    criteria: CriteriaSet,
    mut coverage: Option<Coverage<'_>>,
    start: Instant,
) -> Result<(TriMesh, Report), MeshingError> {
    let mut report = Report::default();
    let names = criteria.reason_names();

    let mut rd = RestrictedDelaunay::new(surface);
    let spacing = initial_spacing(surface, params);
    let initial = initial_sample(surface, &spacing, params.seed);
    if initial.is_empty() {
        return Err(MeshingError::NoSurface);
    }
    // Keep initial points at least the minimum size apart: a ring wider than
    // a small component projects several points onto nearly the same spot,
    // and near-duplicates would give needle triangles no refinement removes.
    let mut kept: Vec<DVec3> = Vec::with_capacity(initial.len());
    let keep = |p: DVec3, kept: &mut Vec<DVec3>| {
        let far = kept.iter().all(|q| (*q - p).length() >= criteria.min_size);
        if far {
            kept.push(p);
        }
        far
    };
    let mut inserted = 0usize;
    let mut insert_initial = |points: Vec<DVec3>, rd: &mut RestrictedDelaunay<'_, S>| {
        for p in points {
            if keep(p, &mut kept) {
                if let InsertOutcome::Inserted(_) = rd.insert(p, None)? {
                    inserted += 1;
                }
            }
        }
        Ok::<(), MeshingError>(())
    };
    insert_initial(initial, &mut rd)?;
    if rd.triangulation().dimension() < 3 {
        insert_initial(spanning_points(surface), &mut rd)?;
    }
    if rd.triangulation().dimension() < 3 {
        return Err(MeshingError::InvalidParameter(format!(
            "the surface is smaller than the minimum size {:.3e}: its samples do not span three \
             dimensions; lower the minimum size (--min-size) or the bounding box",
            criteria.min_size
        )));
    }
    *report.insertions.entry("initial".into()).or_default() += inserted;
    progress(Progress {
        phase: "initial",
        vertices: rd.triangulation().num_vertices(),
        restricted_facets: rd.num_restricted_facets(),
        queued: 0,
        max_vertices: params.max_vertices,
    });

    let mut heap: BinaryHeap<Candidate> = BinaryHeap::new();
    let mut skipped = 0usize;
    let mut dirty: Vec<VertexId> = Vec::new();
    let mut is_dirty: Vec<bool> = Vec::new();
    let mark_dirty = |vs: &[VertexId], dirty: &mut Vec<VertexId>, is_dirty: &mut Vec<bool>| {
        for &v in vs {
            if v.index() >= is_dirty.len() {
                is_dirty.resize(v.index() + 1, false);
            }
            if !is_dirty[v.index()] {
                is_dirty[v.index()] = true;
                dirty.push(v);
            }
        }
    };
    let all: Vec<u32> = rd.facets().map(|(s, _)| s).collect();
    for s in all {
        if let Some(c) = criteria.evaluate(&rd, s, &mut skipped) {
            heap.push(c);
        }
        if let Some(f) = rd.facet(s) {
            mark_dirty(&f.vertices, &mut dirty, &mut is_dirty);
        }
    }

    let mut stop_reason: Option<String> = None;
    let mut since_progress = 0usize;
    // Insertions per criterion (by index in `names`), folded into the report
    // at the end rather than looked up by name at every insertion.
    let mut by_reason = vec![0usize; names.len()];
    let size_at = size_bound(criteria.size.as_ref());
    'outer: loop {
        // Phase 1: the criteria, worst facet first. Candidates are inserted in
        // batches whose new facets are tested against the surface in parallel;
        // a candidate whose facet an earlier insertion of the batch destroyed
        // is dropped, exactly as in one-at-a-time refinement.
        while !heap.is_empty() {
            let batch = (heap.len() / 8).clamp(1, MAX_BATCH);
            rd.begin_batch();
            let mut done = 0;
            while done < batch {
                let Some(c) = heap.pop() else { break };
                let Some(f) = rd.facet(c.slot) else { continue };
                if f.stamp != c.stamp {
                    continue;
                }
                if rd.triangulation().num_vertices() >= params.max_vertices {
                    stop_reason = Some(format!(
                        "vertex budget of {} reached with facets still violating the criteria",
                        params.max_vertices,
                    ));
                    break;
                }
                let hint = Some(f.facet.tet);
                let corners = f.vertices.map(|v| rd.triangulation().point(v));
                let mut outcome = rd.insert_deferred(c.center, hint)?;
                if let InsertOutcome::Duplicate(_) = outcome {
                    // At a sharp feature the dual edge can leave the facet and
                    // meet the surface at an existing vertex. Fall back on the
                    // surface point nearest the triangle's circumcenter, when
                    // it is clear of the vertices around it.
                    if let Some(p) = fallback_point(&rd, corners, criteria.min_size) {
                        outcome = rd.insert_deferred(p, hint)?;
                    }
                }
                match outcome {
                    InsertOutcome::Inserted(_) => {
                        by_reason[c.reason] += 1;
                        done += 1;
                    }
                    InsertOutcome::Duplicate(_) => rd.mark_stuck(c.slot),
                }
            }
            rd.finish_batch();
            mark_dirty(rd.touched_vertices(), &mut dirty, &mut is_dirty);
            evaluate_created(&criteria, &rd, &mut heap, &mut skipped);
            if stop_reason.is_some() {
                break 'outer;
            }
            since_progress += done;
            if since_progress >= PROGRESS_EVERY {
                since_progress = 0;
                progress(Progress {
                    phase: "refine",
                    vertices: rd.triangulation().num_vertices(),
                    restricted_facets: rd.num_restricted_facets(),
                    queued: heap.len(),
                    max_vertices: params.max_vertices,
                });
            }
        }
        // Phase 2: one manifold repair, then back to the criteria.
        let min_size_sq = criteria.min_size * criteria.min_size;
        let mut worst: Option<(f64, u32, DVec3)> = None;
        let mut still_bad = Vec::new();
        for v in dirty.drain(..) {
            is_dirty[v.index()] = false;
            if vertex_link_ok(&rd, v, params.allow_boundary) {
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
                stop_reason = Some(format!(
                    "{} vertices are not manifold and their facets are at the minimum size {:.3e} \
                     (a singular point or a feature below the minimum size?)",
                    still_bad.len(),
                    criteria.min_size
                ));
                break;
            }
            // Phase 3: coverage. Every part of the surface must be near a sample;
            // a witness far from all of them lies on a piece the restricted
            // triangulation never saw (a thin tube crossing a big Voronoi facet).
            let Some(cov) = coverage.as_mut() else { break };
            let missed = cov.uncovered(&rd, &size_at);
            if missed.is_empty() {
                break;
            }
            if rd.triangulation().num_vertices() >= params.max_vertices {
                // Without this the loop would find the same witnesses forever.
                stop_reason = Some(format!(
                    "vertex budget of {} reached with {} parts of the surface not yet sampled",
                    params.max_vertices,
                    missed.len()
                ));
                break;
            }
            for p in missed {
                if rd.triangulation().num_vertices() >= params.max_vertices {
                    break;
                }
                if let InsertOutcome::Inserted(_) = rd.insert(p, None)? {
                    *report.insertions.entry("coverage".into()).or_default() += 1;
                }
                mark_dirty(rd.touched_vertices(), &mut dirty, &mut is_dirty);
                evaluate_created(&criteria, &rd, &mut heap, &mut skipped);
            }
            continue;
        };
        mark_dirty(&still_bad, &mut dirty, &mut is_dirty);
        if rd.triangulation().num_vertices() >= params.max_vertices {
            stop_reason = Some(format!(
                "vertex budget of {} reached with {} non-manifold vertices",
                params.max_vertices,
                still_bad.len()
            ));
            break;
        }
        let hint = rd.facet(slot).map(|f| f.facet.tet);
        match rd.insert(center, hint)? {
            InsertOutcome::Inserted(_) => {
                *report.insertions.entry("manifold".into()).or_default() += 1;
            }
            InsertOutcome::Duplicate(_) => rd.mark_stuck(slot),
        }
        mark_dirty(rd.touched_vertices(), &mut dirty, &mut is_dirty);
        evaluate_created(&criteria, &rd, &mut heap, &mut skipped);
    }

    for (name, &k) in names.iter().zip(&by_reason) {
        if k > 0 {
            *report.insertions.entry((*name).into()).or_default() += k;
        }
    }
    let mesh = extract_mesh(&rd);
    describe_mesh(&mesh, &mut report);
    report.skipped_below_min_size = skipped;
    if mesh.triangles.is_empty() && stop_reason.is_none() {
        stop_reason = Some("no restricted facets: the sample never saw the surface".into());
    }
    if stop_reason.is_none() && !report.manifold {
        stop_reason = Some("output is not a 2-manifold".into());
    }
    if stop_reason.is_none() && !report.closed && !params.allow_boundary {
        stop_reason = Some("output is not closed".into());
    }
    // Facets below the minimum size are left as they are; when that leaves
    // the output under the angle bound, the run did not deliver what was asked.
    if stop_reason.is_none()
        && skipped > 0
        && params.angle_deg > 0.0
        && report.min_angle_deg < params.angle_deg - 1e-9
    {
        stop_reason = Some(format!(
            "{skipped} facets were below the minimum size {:.3e} and left unrefined; the smallest \
             angle is {:.2}° (a sharp feature or a detail below the minimum size: lower --min-size)",
            criteria.min_size, report.min_angle_deg
        ));
    }
    // A facet whose refinement point already is a vertex stays as it is:
    // say so if it still violates a criterion.
    let stuck_bad = rd.facets().filter(|(_, f)| f.stuck).count();
    if stop_reason.is_none() && stuck_bad > 0 {
        stop_reason = Some(format!(
            "{stuck_bad} facets violate a criterion but cannot be refined (their refinement point \
             is already a vertex; a sharp feature?)"
        ));
    }
    report.complete = stop_reason.is_none();
    report.stop_reason = stop_reason;
    report.seconds = start.elapsed().as_secs_f64();
    progress(Progress {
        phase: "done",
        vertices: rd.triangulation().num_vertices(),
        restricted_facets: rd.num_restricted_facets(),
        queued: 0,
        max_vertices: params.max_vertices,
    });
    Ok((mesh, report))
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
    let clear = dt
        .tet_vertices(t)
        .into_iter()
        .filter(|v| !v.is_infinite())
        .all(|v| (dt.point(v) - p).length() >= min_separation);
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

/// The size bound of the run at a point, when it has one.
fn size_bound(size: Option<&SizeBound>) -> impl Fn(DVec3) -> Option<f64> + '_ {
    move |p: DVec3| size.map(|s| s.at(p))
}

/// Where the background sampler leaves its witnesses (or its panic).
type SamplerSlot = Mutex<Option<std::thread::Result<Vec<DVec3>>>>;

/// Witnesses still being sampled: by a task of rayon's pool, or on first use.
enum Pending<'scope> {
    Task(&'scope SamplerSlot),
    Lazy(Box<dyn FnOnce() -> Vec<DVec3> + 'scope>),
}

/// The witnesses of the sampler task, once it has finished. While waiting,
/// run other tasks of the pool — the sampler itself when nobody took it.
fn wait_for_sampler(slot: &SamplerSlot) -> Vec<DVec3> {
    loop {
        if let Some(result) = slot.lock().unwrap_or_else(|e| e.into_inner()).take() {
            // A panic in the sampler is a bug; surface it rather than hide it.
            return result.unwrap_or_else(|e| std::panic::resume_unwind(e));
        }
        match rayon::yield_now() {
            Some(rayon::Yield::Executed) => {}
            _ => std::thread::yield_now(),
        }
    }
}

/// Surface points that every correct sample must come near: an even spread
/// over the whole surface, every component included (oracle's octree sampler).
struct Coverage<'scope> {
    pending: Option<Pending<'scope>>,
    witnesses: Vec<DVec3>,
    hint: Option<del3d::TetId>,
    scratch: Vec<del3d::TetId>,
}

impl<'scope> Coverage<'scope> {
    /// Number of witnesses: enough to see any piece of surface that is not
    /// tiny against the bounding box, cheap against the refinement itself.
    const WITNESSES: usize = 2000;
    /// A witness is uncovered when its nearest sample is farther than this
    /// many size bounds (a restricted Voronoi cell whose balls all meet the
    /// size bound stays within about one bound of its site).
    const SLACK: f64 = 2.0;

    fn background(slot: &'scope SamplerSlot) -> Self {
        Self::with(Pending::Task(slot))
    }

    fn lazy(sample: Box<dyn FnOnce() -> Vec<DVec3> + 'scope>) -> Self {
        Self::with(Pending::Lazy(sample))
    }

    fn with(pending: Pending<'scope>) -> Self {
        Coverage {
            pending: Some(pending),
            witnesses: Vec::new(),
            hint: None,
            scratch: Vec::new(),
        }
    }

    /// Witnesses farther than `SLACK` size bounds from every sample, farthest
    /// first, none of them within the size bound of an earlier one (so one
    /// missed piece gets one new point per pass, not dozens).
    fn uncovered<S: Surface + ?Sized>(
        &mut self,
        rd: &RestrictedDelaunay<'_, S>,
        size_at: &dyn Fn(DVec3) -> Option<f64>,
    ) -> Vec<DVec3> {
        match self.pending.take() {
            Some(Pending::Task(slot)) => self.witnesses = wait_for_sampler(slot),
            Some(Pending::Lazy(f)) => self.witnesses = f(),
            None => {}
        }
        let dt = rd.triangulation();
        let mut far: Vec<(f64, DVec3, f64)> = Vec::new();
        for &w in &self.witnesses {
            let Some(h) = size_at(w) else { continue };
            // Most witnesses have a vertex of their own tet close enough; only
            // the others need the walk to their true nearest sample.
            let t = dt.locate(w, self.hint);
            self.hint = Some(t);
            let near_enough = dt
                .tet_vertices(t)
                .into_iter()
                .any(|v| !v.is_infinite() && (dt.point(v) - w).length() <= Self::SLACK * h);
            if near_enough {
                continue;
            }
            let (_, d) = nearest_vertex(dt, w, Some(t), &mut self.scratch);
            if d > Self::SLACK * h {
                far.push((d, w, h));
            }
        }
        far.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut chosen: Vec<DVec3> = Vec::new();
        for (_, w, h) in far {
            if chosen.iter().all(|c| (*c - w).length() > Self::SLACK * h) {
                chosen.push(w);
            }
        }
        chosen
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

/// Spacing of the initial ring around each seed: the size bound there,
/// capped at a twentieth of the bounding-box diagonal.
fn initial_spacing<'a, S: Surface + ?Sized>(
    surface: &S,
    params: &'a ResolvedDelSmSurf1,
) -> impl Fn(DVec3) -> f64 + 'a {
    let cap = surface.bbox().diagonal() / 20.0;
    let size_at = size_bound(params.size.as_ref());
    move |p: DVec3| match size_at(p) {
        Some(h) if h.is_finite() && h > 0.0 => h.min(cap),
        _ => cap,
    }
}

/// TopoDisk's test: the restricted facets around `v` form one disk, or there
/// are none (then `v` is not part of the output).
pub(crate) fn vertex_is_manifold<S: Surface + ?Sized>(
    rd: &RestrictedDelaunay<'_, S>,
    v: VertexId,
) -> bool {
    vertex_link_ok(rd, v, false)
}

/// TopoDisk's test, also accepting one open fan when `allow_boundary`.
pub(crate) fn vertex_link_ok<S: Surface + ?Sized>(
    rd: &RestrictedDelaunay<'_, S>,
    v: VertexId,
    allow_boundary: bool,
) -> bool {
    let slots = rd.vertex_facets(v);
    if slots.is_empty() {
        return true;
    }
    let mut link: Vec<[VertexId; 2]> = Vec::with_capacity(slots.len());
    for &s in slots {
        let f = rd.facet(s).expect("vertex lists hold alive facets");
        let others: Vec<VertexId> = f.vertices.iter().copied().filter(|&w| w != v).collect();
        link.push([others[0], others[1]]);
    }
    match link_shape(&link) {
        LinkShape::Disk => true,
        LinkShape::HalfDisk => allow_boundary,
        LinkShape::NonManifold => false,
    }
}
