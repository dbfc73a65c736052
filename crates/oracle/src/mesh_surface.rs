//! [`MeshSurface`]: a triangle mesh as a [`Surface`], on an `obvhs` BVH.
//!
//! Construction cleans the input (welds vertices sharing a position, drops degenerate
//! and duplicate faces, orients it outward) and keeps a [`MeshInputReport`] of what it
//! found: boundary loops, non-manifold edges and vertices, components, genus, and
//! self-intersecting face pairs (BVH-pruned, with a work cap).
//!
//! ```
//! use glam::DVec3;
//! use oracle::{MeshSurface, Surface, TriMesh};
//!
//! // A tetrahedron, outward oriented.
//! let mesh = TriMesh::new(
//!     vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
//!     vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
//! );
//! let surface = MeshSurface::new(mesh).unwrap();
//! assert!(surface.is_closed());
//! assert!(surface.is_inside(DVec3::splat(0.1)));
//! let mut hits = Vec::new();
//! surface.segment_crossings(DVec3::splat(0.1), DVec3::splat(2.0), &mut hits);
//! assert_eq!(hits.len(), 1);
//! ```
//!
//! # Guarantees
//!
//! * BVH boxes are f32 (obvhs) rounded outward from the f64 triangle boxes, so box
//!   culling never drops a triangle; every triangle test is redone in f64 with exact
//!   `orient3d` signs (`robust`).
//! * A segment through a shared edge or vertex yields ONE crossing. Whether it is
//!   [`CrossingKind::Transversal`] or [`CrossingKind::Tangential`] is decided by
//!   symbolic perturbation: the query line is translated by an infinitesimal generic
//!   vector, which makes it miss every edge and vertex; the contact is transversal when
//!   the perturbed line crosses an odd number of the faces around the contact, tangential
//!   when it crosses an even number (0 or 2). On a closed manifold mesh this is exactly
//!   "passes from one side to the other". The perturbation coefficients are computed in
//!   f64 (exact signs would only matter for lines nearly parallel to the edge they meet).
//! * Coplanar grazing: a face whose plane contains the whole query segment is skipped
//!   (it reports nothing); contacts with the faces around it are reported as usual.
//! * Orientation: the input is assumed consistently oriented. If its signed volume is
//!   negative every triangle is flipped, so normals point outward
//!   ([`MeshInputReport::flipped`] says so).

use std::collections::HashMap;
use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

use glam::DVec3;
use obvhs::bvh2::Bvh2;
use rayon::prelude::*;
use robust::Coord3D;
use thiserror::Error;

use crate::clearance_grid::ClearanceGrid;
use crate::surface::{Aabb, Crossing, CrossingKind, Surface};
use crate::trimesh::{MeshDefect, TopologyReport, TriMesh, UnionFind};

/// Why a [`MeshSurface`] could not be built.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum MeshSurfaceError {
    /// The input mesh is unusable (out-of-range indices, non-finite coordinates, empty).
    #[error("invalid input mesh: {0}")]
    Defect(#[from] MeshDefect),
    /// Every triangle was degenerate or a duplicate.
    #[error("no usable triangle left after clean-up ({degenerate} degenerate and {duplicate} duplicate faces dropped)")]
    NoTriangles {
        /// Degenerate faces dropped.
        degenerate: usize,
        /// Duplicate faces dropped.
        duplicate: usize,
    },
}

/// Construction parameters of a [`MeshSurface`].
#[derive(Clone, Debug)]
pub struct MeshSurfaceParams {
    /// Maximum number of candidate face pairs (BVH box overlaps) tested for
    /// self-intersection; `0` skips the check. Default 4 000 000.
    pub self_intersection_budget: usize,
}

impl Default for MeshSurfaceParams {
    fn default() -> Self {
        MeshSurfaceParams {
            self_intersection_budget: 4_000_000,
        }
    }
}

impl MeshSurfaceParams {
    /// Sets [`MeshSurfaceParams::self_intersection_budget`].
    pub fn with_self_intersection_budget(mut self, budget: usize) -> Self {
        self.self_intersection_budget = budget;
        self
    }
}

/// Result of the self-intersection check of [`MeshSurface::new`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SelfIntersectionReport {
    /// Intersecting face pairs found. Pairs sharing a vertex and coplanar overlaps are not
    /// tested (mesh adjacency makes them touch by construction).
    pub pairs: usize,
    /// Up to 100 intersecting pairs (face indices of the cleaned mesh, smaller first).
    pub examples: Vec<[u32; 2]>,
    /// Candidate pairs (overlapping boxes, no shared vertex) that were tested.
    pub tested_pairs: usize,
    /// `false` when the work cap stopped the check early (then `pairs` is a lower bound).
    pub complete: bool,
}

/// What [`MeshSurface::new`] found and did, as data a caller (the CLI) can show.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshInputReport {
    /// Positions in the input.
    pub input_vertices: usize,
    /// Triangles in the input.
    pub input_faces: usize,
    /// Vertices welded into another vertex at the same position.
    pub merged_vertices: usize,
    /// Input positions no triangle used (dropped).
    pub unused_vertices: usize,
    /// Degenerate faces dropped (repeated index or zero area).
    pub degenerate_faces: usize,
    /// Duplicate faces dropped (same vertex set as an earlier face).
    pub duplicate_faces: usize,
    /// Whether every triangle was flipped because the signed volume was negative.
    pub flipped: bool,
    /// Topology of the cleaned (welded, de-duplicated, outward) mesh.
    pub topology: TopologyReport,
    /// Self-intersecting face pairs of the cleaned mesh.
    pub self_intersections: SelfIntersectionReport,
}

impl MeshInputReport {
    /// Whether the cleaned mesh is closed, manifold, consistently oriented and free of
    /// (detected) self-intersections.
    pub fn is_clean(&self) -> bool {
        self.defects().is_empty()
    }

    /// One human-readable line per defect of the cleaned mesh (empty for a clean mesh).
    /// Clean-up actions (welding, dropped faces) are listed by [`fmt::Display`].
    pub fn defects(&self) -> Vec<String> {
        let t = &self.topology;
        let mut out = Vec::new();
        if t.boundary_edges > 0 {
            out.push(format!(
                "open: {} boundary edges in {} boundary loops",
                t.boundary_edges, t.boundary_loops
            ));
        }
        if t.non_manifold_edges > 0 {
            out.push(format!(
                "{} non-manifold edges (shared by more than two faces), e.g. {:?}",
                t.non_manifold_edges,
                t.non_manifold_edge_list
                    .first()
                    .copied()
                    .unwrap_or_default()
            ));
        }
        if t.non_manifold_vertices > 0 {
            out.push(format!(
                "{} non-manifold vertices (several fans of faces), e.g. vertex {}",
                t.non_manifold_vertices,
                t.non_manifold_vertex_list
                    .first()
                    .copied()
                    .unwrap_or_default()
            ));
        }
        if t.misoriented_edges > 0 {
            out.push(format!(
                "{} edges where neighbouring faces disagree on orientation",
                t.misoriented_edges
            ));
        }
        let si = &self.self_intersections;
        if si.pairs > 0 {
            out.push(format!(
                "{}{} self-intersecting face pairs, e.g. faces {:?}",
                if si.complete { "" } else { "at least " },
                si.pairs,
                si.examples.first().copied().unwrap_or_default()
            ));
        }
        out
    }
}

impl fmt::Display for MeshInputReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = &self.topology;
        write!(
            f,
            "{} vertices, {} faces (input {} / {}; {} vertices welded, {} unused dropped, {} degenerate and {} duplicate faces dropped{})",
            t.vertices,
            t.faces,
            self.input_vertices,
            self.input_faces,
            self.merged_vertices,
            self.unused_vertices,
            self.degenerate_faces,
            self.duplicate_faces,
            if self.flipped { ", orientation flipped" } else { "" }
        )?;
        write!(
            f,
            "; {} components, {}",
            t.components,
            if t.closed { "closed" } else { "open" }
        )?;
        if let Some(g) = t.genus {
            write!(f, ", genus {g}")?;
        }
        if !self.self_intersections.complete {
            write!(f, "; self-intersection check stopped at its work cap")?;
        }
        for d in self.defects() {
            write!(f, "; {d}")?;
        }
        Ok(())
    }
}

/// The mesh feature a query line meets: a face interior, an edge, or a vertex.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Feature {
    Face,
    Edge(u32, u32),
    Vertex(u32),
}

/// One face hit of a query line, before edge/vertex hits are merged.
#[derive(Copy, Clone, Debug)]
struct FeatureHit {
    t: f64,
    face: u32,
    feature: Feature,
    /// Whether the perturbed line crosses the face interior.
    perturbed: bool,
}

/// Where on a triangle the closest point lies.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Region {
    Interior,
    /// Edge `k` runs from corner `k` to corner `k + 1`.
    Edge(usize),
    Vertex(usize),
}

/// Two generic directions for the symbolic perturbation of query lines. Any directions
/// not parallel to mesh edges work; these avoid the axes and simple diagonals that
/// CAD-like meshes are made of.
const PERTURB_1: DVec3 = DVec3::new(
    0.866_025_403_784_438_6,
    0.412_310_562_561_766,
    0.282_842_712_474_619,
);
const PERTURB_2: DVec3 = DVec3::new(
    -0.301_511_344_577_763_6,
    0.904_534_033_733_290_9,
    0.301_511_344_577_763_6,
);

/// Directions of the inside-test rays (generic, not axis aligned).
const INSIDE_RAYS: [DVec3; 3] = [
    DVec3::new(
        0.573_576_436_351_046,
        0.664_463_024_388_477,
        0.479_425_538_604_203,
    ),
    DVec3::new(
        -0.707_106_781_186_547_5,
        0.311_804_782_231_162,
        -0.634_889_715_925_462,
    ),
    DVec3::new(
        0.214_674_178_767_327,
        -0.822_902_018_697_089,
        0.525_961_305_587_617,
    ),
];

/// A small stack for BVH traversal that lives on the call stack unless it grows deep.
struct TraversalStack {
    inline: [u32; 64],
    len: usize,
    spill: Vec<u32>,
}

impl TraversalStack {
    fn new(root: u32) -> Self {
        let mut s = TraversalStack {
            inline: [0; 64],
            len: 0,
            spill: Vec::new(),
        };
        s.push(root);
        s
    }

    #[inline]
    fn push(&mut self, v: u32) {
        if self.len < self.inline.len() {
            self.inline[self.len] = v;
            self.len += 1;
        } else {
            self.spill.push(v);
        }
    }

    #[inline]
    fn pop(&mut self) -> Option<u32> {
        if let Some(v) = self.spill.pop() {
            return Some(v);
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        Some(self.inline[self.len])
    }
}

/// A triangle mesh as a [`Surface`]: crossings, closest points, inside tests and seeds on
/// an `obvhs` BVH, with exact orientation predicates.
///
/// Built by [`MeshSurface::new`] from any [`TriMesh`]; an open or non-manifold mesh is
/// accepted (its [`MeshInputReport`] says what is wrong) but only closed meshes have a
/// well-defined inside ([`MeshSurface::is_inside`] then votes over three rays).
#[derive(Clone)]
pub struct MeshSurface {
    mesh: TriMesh,
    face_normals: Vec<DVec3>,
    vertex_normals: Vec<DVec3>,
    /// For face `f` and edge `k` (corner `k` → `k + 1`), the face across it
    /// (`u32::MAX` on boundary edges; one arbitrary face on non-manifold edges).
    neighbors: Vec<[u32; 3]>,
    bvh: Bvh2,
    /// Lower bounds of the distance to the triangles ([`Surface::clearance`]), built
    /// on the first query: only meshing asks, not `check` or the other queries.
    clearance: OnceLock<ClearanceGrid>,
    bbox: Aabb,
    /// A box slightly larger than `bbox`, for clipping rays.
    clip_box: Aabb,
    seeds: Vec<DVec3>,
    report: MeshInputReport,
    /// Closed, edge- and vertex-manifold: one inside-ray suffices.
    watertight: bool,
}

impl fmt::Debug for MeshSurface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("MeshSurface")
            .field("vertices", &self.mesh.positions.len())
            .field("faces", &self.mesh.triangles.len())
            .field("bbox", &self.bbox)
            .field("report", &self.report)
            .finish()
    }
}

#[inline]
fn c3(p: DVec3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// Exact sign of orient3d (robust crate convention: det[a−d, b−d, c−d]).
#[inline]
fn orient(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> f64 {
    robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// The largest f32 that is ≤ x.
fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 > x {
        next_down_f32(f)
    } else {
        f
    }
}

/// The smallest f32 that is ≥ x.
fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x {
        next_up_f32(f)
    } else {
        f
    }
}

fn next_up_f32(f: f32) -> f32 {
    if f.is_nan() || f == f32::INFINITY {
        return f;
    }
    if f == 0.0 {
        return f32::from_bits(1);
    }
    let bits = f.to_bits();
    f32::from_bits(if f > 0.0 { bits + 1 } else { bits - 1 })
}

fn next_down_f32(f: f32) -> f32 {
    -next_up_f32(-f)
}

/// The f32 box of a triangle, rounded outward and then grown by one more f32 step, so the
/// f64 triangle lies strictly inside it.
fn outward_box(p: [DVec3; 3]) -> obvhs::aabb::Aabb {
    let lo = p[0].min(p[1]).min(p[2]);
    let hi = p[0].max(p[1]).max(p[2]);
    let down = |x: f64| next_down_f32(f32_down(x));
    let up = |x: f64| next_up_f32(f32_up(x));
    obvhs::aabb::Aabb::new(
        glam::Vec3A::new(down(lo.x), down(lo.y), down(lo.z)),
        glam::Vec3A::new(up(hi.x), up(hi.y), up(hi.z)),
    )
}

#[inline]
fn node_box(node: &obvhs::bvh2::Bvh2Node) -> (DVec3, DVec3) {
    (node.aabb.min.as_dvec3(), node.aabb.max.as_dvec3())
}

/// Whether the segment `a + t d`, `t ∈ [0, 1]`, meets the box (slightly generous: a false
/// positive costs a triangle test, a false negative would lose a crossing).
#[inline]
fn segment_hits_box(a: DVec3, d: DVec3, inv: DVec3, lo: DVec3, hi: DVec3) -> bool {
    let mut t0 = -1e-12f64;
    let mut t1 = 1.0f64 + 1e-12;
    for k in 0..3 {
        if d[k] == 0.0 {
            if a[k] < lo[k] || a[k] > hi[k] {
                return false;
            }
            continue;
        }
        let (mut ta, mut tb) = ((lo[k] - a[k]) * inv[k], (hi[k] - a[k]) * inv[k]);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        t0 = t0.max(ta);
        t1 = t1.min(tb);
        if t0 > t1 + 1e-12 {
            return false;
        }
    }
    true
}

#[inline]
fn squared_box_distance(p: DVec3, lo: DVec3, hi: DVec3) -> f64 {
    let q = p.clamp(lo, hi);
    (p - q).length_squared()
}

/// Closest point on triangle `abc` to `p` (Ericson, Real-Time Collision Detection 5.1.5)
/// and the region it lies in.
fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> (DVec3, Region) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Region::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Region::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + v * ab, Region::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Region::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + w * ac, Region::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + w * (c - b), Region::Edge(1));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, Region::Interior)
}

/// Whether the closed segment `[p, q]` meets the closed triangle `t` in a single point
/// (segments lying in the triangle's plane are not tested).
fn segment_meets_triangle(p: DVec3, q: DVec3, t: [DVec3; 3]) -> bool {
    let sp = orient(t[0], t[1], t[2], p);
    let sq = orient(t[0], t[1], t[2], q);
    if (sp > 0.0 && sq > 0.0) || (sp < 0.0 && sq < 0.0) || (sp == 0.0 && sq == 0.0) {
        return false;
    }
    let e0 = orient(t[1], t[2], p, q);
    let e1 = orient(t[2], t[0], p, q);
    let e2 = orient(t[0], t[1], p, q);
    let pos = e0 > 0.0 || e1 > 0.0 || e2 > 0.0;
    let neg = e0 < 0.0 || e1 < 0.0 || e2 < 0.0;
    !(pos && neg) && (pos || neg)
}

/// Whether two triangles with no shared vertex intersect (non-coplanar contact).
fn triangles_intersect(t: [DVec3; 3], u: [DVec3; 3]) -> bool {
    (0..3).any(|k| segment_meets_triangle(t[k], t[(k + 1) % 3], u))
        || (0..3).any(|k| segment_meets_triangle(u[k], u[(k + 1) % 3], t))
}

/// A tiny deterministic generator (SplitMix64) for sampling; no dependency needed.
#[derive(Clone, Debug)]
pub(crate) struct SplitMix64(u64);

impl SplitMix64 {
    pub(crate) fn new(seed: u64) -> Self {
        SplitMix64(seed ^ 0x5851_f42d_4c95_7f2d)
    }

    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub(crate) fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

impl MeshSurface {
    /// Builds a mesh surface with default [`MeshSurfaceParams`].
    ///
    /// # Errors
    /// [`MeshSurfaceError::Defect`] for out-of-range indices, non-finite coordinates or an
    /// empty mesh; [`MeshSurfaceError::NoTriangles`] when clean-up leaves no triangle.
    pub fn new(mesh: TriMesh) -> Result<MeshSurface, MeshSurfaceError> {
        Self::with_params(mesh, &MeshSurfaceParams::default())
    }

    /// Builds a mesh surface: checks the input, welds vertices sharing a position, drops
    /// degenerate and duplicate faces, flips the orientation if the signed volume is
    /// negative, builds the BVH and the [`MeshInputReport`].
    ///
    /// # Errors
    /// As [`MeshSurface::new`].
    pub fn with_params(
        mesh: TriMesh,
        params: &MeshSurfaceParams,
    ) -> Result<MeshSurface, MeshSurfaceError> {
        if mesh.triangles.is_empty() {
            return Err(MeshDefect::Empty.into());
        }
        mesh.check_indices()?;
        let input_vertices = mesh.positions.len();
        let input_faces = mesh.triangles.len();
        let (mut clean, map) = mesh.merge_duplicate_positions_with_map();
        drop(mesh);
        let used = map.iter().filter(|m| m.is_some()).count();
        let (degenerate, duplicate) = clean.remove_degenerate_and_duplicate_faces();
        if clean.triangles.is_empty() {
            return Err(MeshSurfaceError::NoTriangles {
                degenerate,
                duplicate,
            });
        }
        // Dropped faces may leave vertices unused; drop them so the counts stay honest.
        let before = clean.positions.len();
        clean = clean.merge_duplicate_positions();
        let unused_after_cleanup = before - clean.positions.len();

        let flipped = clean.signed_volume() < 0.0;
        if flipped {
            for t in &mut clean.triangles {
                t.swap(1, 2);
            }
        }
        let topology = clean.topology();
        let face_normals = clean.face_normals();
        let vertex_normals = clean.vertex_normals();
        let neighbors = face_neighbors(&clean);
        let bvh = build_bvh(&clean);
        let bbox = clean.bbox();
        let margin = 1e-9 * bbox.diagonal().max(f64::MIN_POSITIVE) + 1e-300;
        let clip_box = bbox.expanded(margin);
        let watertight = topology.closed && topology.edge_manifold && topology.vertex_manifold;

        let mut surface = MeshSurface {
            mesh: clean,
            face_normals,
            vertex_normals,
            neighbors,
            bvh,
            clearance: OnceLock::new(),
            bbox,
            clip_box,
            seeds: Vec::new(),
            report: MeshInputReport {
                input_vertices,
                input_faces,
                merged_vertices: used - before,
                unused_vertices: input_vertices - used + unused_after_cleanup,
                degenerate_faces: degenerate,
                duplicate_faces: duplicate,
                flipped,
                topology,
                self_intersections: SelfIntersectionReport::default(),
            },
            watertight,
        };
        surface.seeds = surface.compute_seeds();
        surface.report.self_intersections =
            surface.find_self_intersections(params.self_intersection_budget);
        Ok(surface)
    }

    /// The cleaned mesh the surface answers for (welded, de-duplicated, outward).
    pub fn mesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// What construction found and did.
    pub fn report(&self) -> &MeshInputReport {
        &self.report
    }

    /// Whether the cleaned mesh has no boundary edges.
    pub fn is_closed(&self) -> bool {
        self.report.topology.closed
    }

    /// Unit face normals (outward), indexed like `mesh().triangles`.
    pub fn face_normals(&self) -> &[DVec3] {
        &self.face_normals
    }

    /// Angle-weighted unit vertex normals (outward), indexed like `mesh().positions`.
    pub fn vertex_normals(&self) -> &[DVec3] {
        &self.vertex_normals
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        (0..self.mesh.triangles.len())
            .map(|f| self.face_area(f))
            .sum()
    }

    fn face_area(&self, f: usize) -> f64 {
        let [a, b, c] = self.tri(f);
        0.5 * (b - a).cross(c - a).length()
    }

    #[inline]
    fn tri(&self, f: usize) -> [DVec3; 3] {
        let t = self.mesh.triangles[f];
        [
            self.mesh.positions[t[0] as usize],
            self.mesh.positions[t[1] as usize],
            self.mesh.positions[t[2] as usize],
        ]
    }

    /// `n` points on the surface, area-weighted (stratified: each face gets
    /// ⌊n·area/total⌋ points plus one more with the remaining probability), followed by
    /// every mesh vertex. Deterministic for a given `seed`.
    pub fn sample_points(&self, n: usize, seed: u64) -> Vec<DVec3> {
        let total = self.area();
        let mut rng = SplitMix64::new(seed);
        let mut out = Vec::with_capacity(n + self.mesh.positions.len() + 16);
        if total > 0.0 && n > 0 {
            for f in 0..self.mesh.triangles.len() {
                let expected = n as f64 * self.face_area(f) / total;
                let mut k = expected.floor() as usize;
                if rng.next_f64() < expected - k as f64 {
                    k += 1;
                }
                let [a, b, c] = self.tri(f);
                for _ in 0..k {
                    let (mut u, mut v) = (rng.next_f64(), rng.next_f64());
                    if u + v > 1.0 {
                        u = 1.0 - u;
                        v = 1.0 - v;
                    }
                    out.push(a + u * (b - a) + v * (c - a));
                }
            }
        }
        out.extend_from_slice(&self.mesh.positions);
        out
    }

    /// One face centroid (of the largest face) per edge-connected component. Components
    /// joined only at a vertex count separately here, so this is never fewer than
    /// [`TopologyReport::components`].
    fn compute_seeds(&self) -> Vec<DVec3> {
        let nf = self.mesh.triangles.len();
        let mut uf = UnionFind::new(nf);
        for (f, nb) in self.neighbors.iter().enumerate() {
            for &g in nb {
                if g != u32::MAX {
                    uf.union(f as u32, g);
                }
            }
        }
        let mut best: HashMap<u32, (f64, usize)> = HashMap::new();
        for f in 0..nf {
            let r = uf.find(f as u32);
            let area = self.face_area(f);
            let e = best.entry(r).or_insert((area, f));
            if area > e.0 {
                *e = (area, f);
            }
        }
        let mut faces: Vec<usize> = best.values().map(|&(_, f)| f).collect();
        faces.sort_unstable();
        faces
            .into_iter()
            .map(|f| {
                let [a, b, c] = self.tri(f);
                (a + b + c) / 3.0
            })
            .collect()
    }

    /// Visits every face whose BVH leaf box meets the segment `a + t d`, `t ∈ [0, 1]`.
    #[inline]
    fn for_each_candidate_on_segment(&self, a: DVec3, d: DVec3, mut visit: impl FnMut(usize)) {
        if self.bvh.nodes.is_empty() {
            return;
        }
        let inv = DVec3::ONE / d;
        let mut stack = TraversalStack::new(0);
        while let Some(ni) = stack.pop() {
            let node = &self.bvh.nodes[ni as usize];
            let (lo, hi) = node_box(node);
            if !segment_hits_box(a, d, inv, lo, hi) {
                continue;
            }
            if node.is_leaf() {
                let start = node.first_index as usize;
                for i in start..start + node.prim_count as usize {
                    visit(self.bvh.primitive_indices[i] as usize);
                }
            } else {
                stack.push(node.first_index);
                stack.push(node.first_index + 1);
            }
        }
    }

    /// Visits every face whose BVH leaf box overlaps the box `[lo, hi]`.
    fn for_each_candidate_in_box(&self, lo: DVec3, hi: DVec3, mut visit: impl FnMut(usize)) {
        if self.bvh.nodes.is_empty() {
            return;
        }
        let mut stack = TraversalStack::new(0);
        while let Some(ni) = stack.pop() {
            let node = &self.bvh.nodes[ni as usize];
            let (nlo, nhi) = node_box(node);
            if nlo.cmpgt(hi).any() || nhi.cmplt(lo).any() {
                continue;
            }
            if node.is_leaf() {
                let start = node.first_index as usize;
                for i in start..start + node.prim_count as usize {
                    visit(self.bvh.primitive_indices[i] as usize);
                }
            } else {
                stack.push(node.first_index);
                stack.push(node.first_index + 1);
            }
        }
    }

    /// The exact test of one face against the line through `a`, `b`, restricted to the
    /// closed segment. `None` when they do not meet (or the face's plane holds the segment).
    #[inline]
    fn face_hit(&self, f: usize, a: DVec3, b: DVec3) -> Option<FeatureHit> {
        let p = self.tri(f);
        let sa = orient(p[0], p[1], p[2], a);
        let sb = orient(p[0], p[1], p[2], b);
        if (sa > 0.0 && sb > 0.0) || (sa < 0.0 && sb < 0.0) || (sa == 0.0 && sb == 0.0) {
            return None;
        }
        // e[k]: orientation of the edge opposite corner k against the line.
        let e = [
            orient(p[1], p[2], a, b),
            orient(p[2], p[0], a, b),
            orient(p[0], p[1], a, b),
        ];
        let pos = e.iter().any(|&x| x > 0.0);
        let neg = e.iter().any(|&x| x < 0.0);
        if (pos && neg) || !(pos || neg) {
            return None;
        }
        let tri = self.mesh.triangles[f];
        let zeros = e.iter().filter(|&&x| x == 0.0).count();
        let feature = match zeros {
            0 => Feature::Face,
            1 => {
                let k = e.iter().position(|&x| x == 0.0).unwrap_or(0);
                let (u, v) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
                Feature::Edge(u.min(v), u.max(v))
            }
            _ => {
                // Two zero edges meet at the corner that is not opposite either of them.
                let k = e.iter().position(|&x| x != 0.0).unwrap_or(0);
                Feature::Vertex(tri[k])
            }
        };
        let perturbed = if zeros == 0 {
            true
        } else {
            let ab = a - b;
            let sign = |k: usize| -> f64 {
                if e[k] != 0.0 {
                    return e[k];
                }
                // d/dε orient3d(pi, pj, a + εw, b + εw) = w · ((pi − pj) × (a − b)).
                let (pi, pj) = (p[(k + 1) % 3], p[(k + 2) % 3]);
                let c = (pi - pj).cross(ab);
                let c1 = PERTURB_1.dot(c);
                if c1 != 0.0 {
                    return c1;
                }
                PERTURB_2.dot(c)
            };
            let s = [sign(0), sign(1), sign(2)];
            (s[0] > 0.0 && s[1] > 0.0 && s[2] > 0.0) || (s[0] < 0.0 && s[1] < 0.0 && s[2] < 0.0)
        };
        let t = if sa == 0.0 {
            0.0
        } else if sb == 0.0 {
            1.0
        } else {
            (sa / (sa - sb)).clamp(0.0, 1.0)
        };
        Some(FeatureHit {
            t,
            face: f as u32,
            feature,
            perturbed,
        })
    }

    /// Crossings of the closed segment `[a, b]` with `t ∈ [0, 1]`, appended to `out`
    /// (unsorted), edge and vertex contacts merged.
    fn collect_crossings(&self, a: DVec3, b: DVec3, out: &mut Vec<Crossing>) {
        let d = b - a;
        let mut shared: Vec<FeatureHit> = Vec::new();
        self.for_each_candidate_on_segment(a, d, |f| {
            if let Some(h) = self.face_hit(f, a, b) {
                if h.feature == Feature::Face {
                    out.push(Crossing {
                        t: h.t,
                        point: a + h.t * d,
                        normal: self.face_normals[f],
                        kind: CrossingKind::Transversal,
                    });
                } else {
                    shared.push(h);
                }
            }
        });
        if shared.is_empty() {
            return;
        }
        // Group the hits on the same edge or vertex (each meets the line in one point).
        shared.sort_by_key(|h| match h.feature {
            Feature::Face => (0u8, 0u32, 0u32),
            Feature::Edge(u, v) => (1, u, v),
            Feature::Vertex(v) => (2, v, 0),
        });
        let mut i = 0;
        while i < shared.len() {
            let mut j = i + 1;
            while j < shared.len() && shared[j].feature == shared[i].feature {
                j += 1;
            }
            let group = &shared[i..j];
            let crossed = group.iter().filter(|h| h.perturbed).count();
            let t = group.iter().map(|h| h.t).sum::<f64>() / group.len() as f64;
            let (point, normal) = match group[0].feature {
                Feature::Vertex(v) => (
                    self.mesh.positions[v as usize],
                    self.vertex_normals[v as usize],
                ),
                _ => {
                    let n = group
                        .iter()
                        .map(|h| self.face_normals[h.face as usize])
                        .sum::<DVec3>();
                    (
                        a + t * d,
                        n.try_normalize()
                            .unwrap_or(self.face_normals[group[0].face as usize]),
                    )
                }
            };
            out.push(Crossing {
                t,
                point,
                normal,
                kind: if crossed % 2 == 1 {
                    CrossingKind::Transversal
                } else {
                    CrossingKind::Tangential
                },
            });
            i = j;
        }
    }

    /// Nearest face to `p`: (squared distance, point, region, face).
    fn nearest(&self, p: DVec3) -> (f64, DVec3, Region, usize) {
        let mut best = (f64::INFINITY, p, Region::Interior, 0usize);
        if self.bvh.nodes.is_empty() {
            return best;
        }
        let mut stack = TraversalStack::new(0);
        while let Some(ni) = stack.pop() {
            let node = &self.bvh.nodes[ni as usize];
            let (lo, hi) = node_box(node);
            if squared_box_distance(p, lo, hi) >= best.0 {
                continue;
            }
            if node.is_leaf() {
                let start = node.first_index as usize;
                for i in start..start + node.prim_count as usize {
                    let f = self.bvh.primitive_indices[i] as usize;
                    let [a, b, c] = self.tri(f);
                    let (q, region) = closest_on_triangle(p, a, b, c);
                    let d2 = (p - q).length_squared();
                    if d2 < best.0 {
                        best = (d2, q, region, f);
                    }
                }
            } else {
                let (l, r) = (node.first_index, node.first_index + 1);
                let (llo, lhi) = node_box(&self.bvh.nodes[l as usize]);
                let (rlo, rhi) = node_box(&self.bvh.nodes[r as usize]);
                let dl = squared_box_distance(p, llo, lhi);
                let dr = squared_box_distance(p, rlo, rhi);
                // Nearer child on top of the stack: it is searched first.
                if dl < dr {
                    stack.push(r);
                    stack.push(l);
                } else {
                    stack.push(l);
                    stack.push(r);
                }
            }
        }
        best
    }

    /// Intersecting face pairs (no shared vertex), BVH-pruned, at most `budget` candidate
    /// pairs tested.
    fn find_self_intersections(&self, budget: usize) -> SelfIntersectionReport {
        if budget == 0 {
            return SelfIntersectionReport {
                complete: false,
                ..Default::default()
            };
        }
        let tested = AtomicUsize::new(0);
        let nf = self.mesh.triangles.len();
        let found: Vec<[u32; 2]> = (0..nf)
            .into_par_iter()
            .flat_map_iter(|f| {
                let mut local = Vec::new();
                if tested.load(Ordering::Relaxed) >= budget {
                    return local.into_iter();
                }
                let tf = self.mesh.triangles[f];
                let pf = self.tri(f);
                let lo = pf[0].min(pf[1]).min(pf[2]);
                let hi = pf[0].max(pf[1]).max(pf[2]);
                let mut count = 0usize;
                self.for_each_candidate_in_box(lo, hi, |g| {
                    if g <= f {
                        return;
                    }
                    let tg = self.mesh.triangles[g];
                    if tg.iter().any(|v| tf.contains(v)) {
                        return;
                    }
                    let pg = self.tri(g);
                    let glo = pg[0].min(pg[1]).min(pg[2]);
                    let ghi = pg[0].max(pg[1]).max(pg[2]);
                    if glo.cmpgt(hi).any() || ghi.cmplt(lo).any() {
                        return;
                    }
                    count += 1;
                    if triangles_intersect(pf, pg) {
                        local.push([f as u32, g as u32]);
                    }
                });
                tested.fetch_add(count, Ordering::Relaxed);
                local.into_iter()
            })
            .collect();
        let tested_pairs = tested.load(Ordering::Relaxed);
        SelfIntersectionReport {
            pairs: found.len(),
            examples: found.iter().take(100).copied().collect(),
            tested_pairs,
            complete: tested_pairs < budget,
        }
    }

    /// Parity of the transversal crossings of the ray from `p` along `dir`; `None` when
    /// `p` lies on the surface.
    fn ray_parity(&self, p: DVec3, dir: DVec3, scratch: &mut Vec<Crossing>) -> Option<bool> {
        self.ray_crossings(p, dir, scratch);
        let mut odd = false;
        for c in scratch.iter() {
            if c.t == 0.0 {
                return None;
            }
            if c.kind == CrossingKind::Transversal {
                odd = !odd;
            }
        }
        Some(odd)
    }
}

/// For each face and edge, the face across it (`u32::MAX` if none).
fn face_neighbors(mesh: &TriMesh) -> Vec<[u32; 3]> {
    let nf = mesh.triangles.len();
    let mut uses: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(3 * nf);
    for (f, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (u, v) = (t[k], t[(k + 1) % 3]);
            uses.push((u.min(v), u.max(v), f as u32, k as u8));
        }
    }
    uses.sort_unstable();
    let mut nb = vec![[u32::MAX; 3]; nf];
    let mut i = 0;
    while i < uses.len() {
        let mut j = i + 1;
        while j < uses.len() && uses[j].0 == uses[i].0 && uses[j].1 == uses[i].1 {
            j += 1;
        }
        // Link consecutive uses in a ring: on manifold edges the two faces see each
        // other; on non-manifold edges every face still gets a neighbour on that edge.
        if j - i >= 2 {
            for m in i..j {
                let next = if m + 1 < j { m + 1 } else { i };
                let (_, _, f, k) = uses[m];
                nb[f as usize][k as usize] = uses[next].2;
            }
        }
        i = j;
    }
    nb
}

/// obvhs PLOC BVH over outward-rounded f32 triangle boxes.
fn build_bvh(mesh: &TriMesh) -> Bvh2 {
    let aabbs: Vec<obvhs::aabb::Aabb> = mesh
        .triangles
        .iter()
        .map(|t| outward_box(t.map(|i| mesh.positions[i as usize])))
        .collect();
    let indices: Vec<u32> = (0..aabbs.len() as u32).collect();
    let mut bvh = obvhs::ploc::PlocSearchDistance::Medium.build(
        &aabbs,
        indices,
        obvhs::ploc::SortPrecision::U64,
        3,
    );
    obvhs::bvh2::reinsertion::ReinsertionOptimizer::run(&mut bvh, 0.05, None);
    obvhs::bvh2::leaf_collapser::collapse(&mut bvh, 4, 3.0);
    bvh
}

impl Surface for MeshSurface {
    fn bbox(&self) -> Aabb {
        self.bbox
    }

    fn as_topology_oracle(&self) -> Option<&dyn crate::TopologyOracle> {
        Some(self)
    }

    /// A lower bound of the distance from `p` to the triangles, from a grid of Chebyshev
    /// cell distances (about 1/96 of the longest bbox side per cell): exact enough to
    /// let a mesher skip segments far from the surface, one array read per query.
    fn clearance(&self, p: DVec3) -> f64 {
        // The build uses no rayon, so workers waiting here on the first call
        // cannot be the ones it needs.
        self.clearance
            .get_or_init(|| {
                ClearanceGrid::build(&self.mesh.positions, &self.mesh.triangles, self.bbox)
            })
            .clearance(p)
    }

    /// All crossings of the closed segment `[a, b]`, sorted by `t`; a contact at a shared
    /// edge or vertex is reported once (see the module docs for the kind and for coplanar
    /// grazing). A degenerate segment (`a == b`) reports nothing.
    fn segment_crossings(&self, a: DVec3, b: DVec3, out: &mut Vec<Crossing>) {
        out.clear();
        if a == b {
            return;
        }
        self.collect_crossings(a, b, out);
        out.sort_by(|x, y| x.t.total_cmp(&y.t));
    }

    /// All crossings of the ray, clipped to (a slightly enlarged) bounding box; `t` is in
    /// units of `|direction|`.
    fn ray_crossings(&self, origin: DVec3, direction: DVec3, out: &mut Vec<Crossing>) {
        out.clear();
        if direction == DVec3::ZERO || !direction.is_finite() {
            return;
        }
        let Some((_, t1)) = self
            .clip_box
            .clip_line(origin, direction, 0.0, f64::INFINITY)
        else {
            return;
        };
        if t1 <= 0.0 {
            return;
        }
        let end = origin + t1 * direction;
        self.collect_crossings(origin, end, out);
        for c in out.iter_mut() {
            c.t *= t1;
        }
        out.sort_by(|x, y| x.t.total_cmp(&y.t));
    }

    fn segment_intersects(&self, a: DVec3, b: DVec3) -> bool {
        if a == b {
            return false;
        }
        let mut hit = false;
        let d = b - a;
        self.for_each_candidate_on_segment(a, d, |f| {
            if !hit && self.face_hit(f, a, b).is_some() {
                hit = true;
            }
        });
        hit
    }

    fn segment_crossings_batch(&self, segments: &[(DVec3, DVec3)], out: &mut Vec<Vec<Crossing>>) {
        out.resize_with(segments.len(), Vec::new);
        out.par_iter_mut()
            .zip(segments.par_iter())
            .for_each(|(o, &(a, b))| self.segment_crossings(a, b, o));
    }

    /// Closest point by BVH branch and bound; the normal is the face normal inside a face,
    /// the mean of the two face normals on an edge, the angle-weighted vertex normal at a
    /// vertex.
    fn closest_point(&self, p: DVec3) -> (DVec3, DVec3) {
        let (_, q, region, f) = self.nearest(p);
        let tri = self.mesh.triangles[f];
        let normal = match region {
            Region::Interior => self.face_normals[f],
            Region::Vertex(k) => self.vertex_normals[tri[k] as usize],
            Region::Edge(k) => {
                let g = self.neighbors[f][k];
                if g == u32::MAX {
                    self.face_normals[f]
                } else {
                    (self.face_normals[f] + self.face_normals[g as usize])
                        .try_normalize()
                        .unwrap_or(self.face_normals[f])
                }
            }
        };
        (q, normal)
    }

    /// Ray parity with exact, perturbation-consistent edge/vertex handling. Watertight
    /// (closed, manifold) meshes use one ray; others take a majority vote of three rays
    /// (a heuristic: an open mesh has no well-defined inside). Points on the surface are
    /// not inside.
    fn is_inside(&self, p: DVec3) -> bool {
        if !self.bbox.contains(p) {
            return false;
        }
        let mut scratch = Vec::new();
        if self.watertight {
            return self
                .ray_parity(p, INSIDE_RAYS[0], &mut scratch)
                .unwrap_or(false);
        }
        let mut votes = 0;
        for dir in INSIDE_RAYS {
            match self.ray_parity(p, dir, &mut scratch) {
                None => return false,
                Some(true) => votes += 1,
                Some(false) => {}
            }
        }
        votes >= 2
    }

    /// The centroid of the largest face of every edge-connected component.
    fn seed_points(&self) -> Vec<DVec3> {
        self.seeds.clone()
    }
}

impl MeshSurface {
    /// The faces of [`MeshSurface::mesh`] whose bounding boxes meet the closed box `b`,
    /// each once (found through the BVH; the f64 box test is exact). Clears `out` first.
    pub fn triangles_in_box(&self, b: &Aabb, out: &mut Vec<u32>) {
        out.clear();
        if !(b.min.cmple(b.max).all()) {
            return;
        }
        self.for_each_candidate_in_box(b.min, b.max, |f| {
            let [p, q, r] = self.tri(f);
            let lo = p.min(q).min(r);
            let hi = p.max(q).max(r);
            if !(lo.cmpgt(b.max).any() || hi.cmplt(b.min).any()) {
                out.push(f as u32);
            }
        });
    }
}
