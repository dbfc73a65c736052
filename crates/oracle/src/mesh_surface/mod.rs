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
//!   `orient3d` signs (`del3d::predicates::orient3d`, exact).
//! * A segment through a shared edge or vertex yields ONE crossing. Whether it is
//!   [`CrossingKind::Transversal`](crate::CrossingKind::Transversal) or
//!   [`CrossingKind::Tangential`](crate::CrossingKind::Tangential) is decided by
//!   symbolic perturbation: the query line is translated by an infinitesimal generic
//!   vector, which makes it miss every edge and vertex; the contact is transversal when
//!   the perturbed line crosses an odd number of the faces around the contact, tangential
//!   when it crosses an even number (0 or 2). On a closed manifold mesh this is exactly
//!   "passes from one side to the other". The perturbation coefficients are computed in
//!   f64 (exact signs would only matter for lines nearly parallel to the edge they meet).
//! * Coplanar grazing: a face whose plane contains the whole query segment is skipped
//!   (it reports nothing); contacts with the faces around it are reported as usual.
//! * Orientation: each shell's faces are made consistent with the majority of
//!   its faces, then a closed shell whose signed volume is negative is turned
//!   inside out so normals point outward (inward for a cavity, a shell inside an
//!   odd number of others); [`mesh::repair::orient_shells`] does it and
//!   [`MeshInputReport`] counts what changed.
//!
//! # Layout
//!
//! * this module: construction, accessors, sampling and seeds, the [`Surface`] impl;
//! * [`input_report`]: what construction found ([`MeshInputReport`], typed
//!   [`InputDefect`]s) and which defects refuse meshing ([`InputRefusal`]);
//! * `bvh`: the BVH build and its traversals (segment, box);
//! * `crossings`: exact segment–face tests and the merging of edge and vertex contacts;
//! * `closest_point`: nearest point on the mesh by branch and bound;
//! * `self_intersection`: the BVH-pruned check for intersecting face pairs.

use std::collections::HashMap;
use std::fmt;
use std::sync::OnceLock;

use glam::DVec3;
use mesh::{Aabb, MeshDefect, TriMesh, UnionFind};
use obvhs::bvh2::Bvh2;
use rayon::prelude::*;
use thiserror::Error;

use del3d::predicates::orient3d as orient;
use del3d::rng::SplitMix64;

use crate::clearance_grid::ClearanceGrid;
use crate::surface::{Crossing, Surface};

pub(crate) mod bvh;
mod closest_point;
mod crossings;
pub mod input_report;
mod self_intersection;

pub use input_report::{InputDefect, InputRefusal, MeshInputReport};
pub use self_intersection::SelfIntersectionReport;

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

/// Directions of the inside-test rays (generic, not axis aligned).
pub(crate) const INSIDE_RAYS: [DVec3; 3] = [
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
    /// The open edges, bucketed on the first [`Surface::near_boundary`] query.
    boundary: OnceLock<mesh::SegmentGrid>,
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
        // Zero-area caps go by an edge flip where deleting them would open the
        // mesh; what no flip removes is dropped with the other degenerate faces.
        let (caps_flipped, _) = mesh::repair::flip_zero_area_faces(&mut clean);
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

        // The BVH needs only the faces' boxes, which orienting the shells does not change:
        // it is built while the rest of the set-up runs (most of the set-up time of a
        // million-face input).
        let boxes = bvh::triangle_boxes(&clean);
        let (bvh, (orientation, topology, face_normals, vertex_normals, neighbors)) = rayon::join(
            || bvh::build_bvh_of_boxes(boxes),
            || {
                // Each shell consistently oriented, closed ones outward (cavities inward).
                let orientation = mesh::repair::orient_shells(&mut clean);
                let (topology, edges) = clean.topology_and_edges();
                let face_normals = clean.face_normals();
                let vertex_normals = clean.vertex_normals_with(&face_normals);
                let neighbors = edges.face_neighbors();
                (
                    orientation,
                    topology,
                    face_normals,
                    vertex_normals,
                    neighbors,
                )
            },
        );
        let flipped = orientation.shells_inverted > 0;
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
            boundary: OnceLock::new(),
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
                caps_flipped,
                faces_reoriented: orientation.faces_reoriented,
                non_orientable_shells: orientation.non_orientable_shells,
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

    /// Area of face `f`.
    pub(crate) fn face_area(&self, f: usize) -> f64 {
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
        self.largest_face_per_component(|_| true)
            .into_iter()
            .map(|f| {
                let [a, b, c] = self.tri(f);
                (a + b + c) / 3.0
            })
            .collect()
    }

    /// Per edge-connected component, its largest face among those `keep`
    /// accepts (components without one give none), in face order.
    ///
    /// `keep` is asked largest face first and only until it accepts one (for the winding
    /// solid it costs winding-number evaluations, and the largest face nearly always passes);
    /// ties in area go to the lower face index.
    pub(crate) fn largest_face_per_component(
        &self,
        keep: impl Fn(usize) -> bool + Sync,
    ) -> Vec<usize> {
        let nf = self.mesh.triangles.len();
        let mut uf = UnionFind::new(nf);
        for (f, nb) in self.neighbors.iter().enumerate() {
            for &g in nb {
                if g != u32::MAX {
                    uf.union(f as u32, g);
                }
            }
        }
        let areas: Vec<f64> = (0..nf).into_par_iter().map(|f| self.face_area(f)).collect();
        // Larger area first, then lower index.
        let order = |f: &usize, g: &usize| areas[*g].total_cmp(&areas[*f]).then(f.cmp(g));
        let mut largest: HashMap<u32, usize> = HashMap::new();
        for f in 0..nf {
            let best = largest.entry(uf.find(f as u32)).or_insert(f);
            if order(&f, best).is_lt() {
                *best = f;
            }
        }
        let mut faces = Vec::with_capacity(largest.len());
        let mut rejected = Vec::new();
        for (&root, &f) in &largest {
            if keep(f) {
                faces.push(f);
            } else {
                rejected.push(root);
            }
        }
        if !rejected.is_empty() {
            // Components whose largest face is not kept (for the solid: shells inside or
            // outside it) are searched further, in the same order.
            let mut members: HashMap<u32, Vec<usize>> =
                rejected.into_iter().map(|r| (r, Vec::new())).collect();
            for f in 0..nf {
                if let Some(m) = members.get_mut(&uf.find(f as u32)) {
                    m.push(f);
                }
            }
            for mut component in members.into_values() {
                component.sort_unstable_by(order);
                faces.extend(component.into_par_iter().skip(1).find_first(|&f| keep(f)));
            }
        }
        faces.sort_unstable();
        faces
    }

    /// The BVH over `mesh().triangles` (primitive `k` is triangle `k`).
    pub(crate) fn bvh(&self) -> &Bvh2 {
        &self.bvh
    }
}

impl Surface for MeshSurface {
    fn bbox(&self) -> Aabb {
        self.bbox
    }

    fn as_topology_oracle(&self) -> Option<&dyn crate::TopologyOracle> {
        Some(self)
    }

    /// Only a closed, manifold mesh without self-intersections bounds a solid.
    fn bounds_a_solid(&self) -> bool {
        self.report.check_meshable(false).is_ok()
    }

    fn near_boundary(&self, p: DVec3, reach: f64) -> bool {
        // The build uses no rayon (see `clearance`).
        let grid = self.boundary.get_or_init(|| {
            let mut segments = Vec::new();
            for (f, across) in self.neighbors.iter().enumerate() {
                let t = self.mesh.triangles[f];
                for k in 0..3 {
                    if across[k] == u32::MAX {
                        let (a, b) = (t[k], t[(k + 1) % 3]);
                        segments.push([
                            self.mesh.positions[a as usize],
                            self.mesh.positions[b as usize],
                        ]);
                    }
                }
            }
            mesh::SegmentGrid::with_mean_cell(segments)
        });
        grid.any_within(p, reach)
    }

    /// The input's genus and components, when it bounds a solid.
    fn known_topology(&self) -> Option<crate::KnownTopology> {
        let t = &self.report.topology;
        match t.genus {
            Some(genus) if self.bounds_a_solid() => Some(crate::KnownTopology {
                genus,
                components: t.components,
            }),
            _ => None,
        }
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
        // A segment with a NaN or infinite end meets no triangle at a definite
        // point, and would pass every box test: refuse it before the BVH.
        if a == b || !(a.is_finite() && b.is_finite()) {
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
        self.segment_meets_some_face(a, b)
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
        (q, self.normal_at(region, f))
    }

    /// The BVH search starts with the radius as its bound, so far points are answered
    /// after a few boxes.
    fn closest_point_within(&self, p: DVec3, radius: f64) -> Option<(DVec3, DVec3)> {
        // A bound a little above the radius: the nearest face is found whenever it is
        // within the radius, and the test below is the default's, to the last bit.
        let bound = radius * (1.0 + 1e-9);
        let (d2, q, region, f) = self.nearest_below(p, bound * bound);
        (d2 < bound * bound && (p - q).length() <= radius).then(|| (q, self.normal_at(region, f)))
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
