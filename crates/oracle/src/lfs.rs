//! Local feature size: [`PoleFeatureSize`] (Voronoi poles, Amenta–Bern), plus the
//! test helpers [`ExactFeatureSize`] and [`ConstantFeatureSize`].
//!
//! ```
//! use oracle::{FeatureSize, LfsParams, PoleFeatureSize, Surface};
//!
//! let sphere = oracle::implicit::builtin::sphere();
//! let params = LfsParams::default().with_num_samples(2000).with_min_size(1e-3);
//! let lfs = PoleFeatureSize::build(&sphere, &params).unwrap();
//! // The unit sphere's medial axis is its centre: lfs = 1 on the surface.
//! let size_here = lfs.lfs(sphere.seed_points()[0]);
//! assert!((size_here - 1.0).abs() < 0.15);
//! ```
//!
//! # How the estimate is made
//!
//! 1. Sample the surface densely. Meshes ([`PoleFeatureSize::for_mesh`]): every vertex,
//!    plus `⌊area / h²⌋` random points in each face, `h² = total area / num_samples`.
//!    Faces smaller than the target spacing get no interior points, so a fine
//!    tessellation of a smooth surface is sampled at its vertices and its poles follow
//!    the smooth surface's medial axis, not the medial axis of the polyhedron (which
//!    reaches every edge, lfs → 0 there); large flat faces still get interior samples.
//!    Other surfaces: [`sample_surface`] (an adaptive octree of cells near the surface,
//!    cell centres projected with [`Surface::closest_point`], thinned to a minimum
//!    spacing).
//! 2. Delaunay-triangulate the samples with `del3d` and compute the circumcentres (the
//!    Voronoi vertices) with an exact-sign determinant, rejecting the few sliver
//!    circumcentres whose four radii disagree (see `accurate_circumcenter`).
//! 3. Poles (Amenta–Bern), split by the surface normal `n` at the sample `s`: the
//!    inner pole is the Voronoi vertex `v` of the cell of `s` farthest from `s` with
//!    `(v − s)·n < 0`, the outer pole the farthest with `(v − s)·n > 0`; a cell on the
//!    convex hull (unbounded) has its outer pole at infinity (not stored). Amenta–Bern
//!    choose the second pole opposite the first *pole vector*; the known normal is used
//!    instead because near a medial *curve* (the torus core, the z-axis of its hole)
//!    the farthest vertex can lie far along the curve, tilting the pole vector so much
//!    that the opposite half-space misses the other pole.
//! 4. Noise filter: a pole closer to its sample than `pole_filter × spacing` (spacing =
//!    median nearest-neighbour distance of the samples) is dropped: it comes from a
//!    flat cell whose far vertex is still next to the surface, a feature the sampling
//!    cannot resolve anyway.
//! 5. `L(s)` = distance from `s` to the nearest kept pole (a static kd-tree). With
//!    `λ = lipschitz < 1` the values are then made λ-Lipschitz along the Delaunay edges
//!    (Dijkstra), which only lowers them.
//! 6. A query `x` answers, for `λ = 1` (default), the distance from `x` to the nearest
//!    pole — a distance function, hence 1-Lipschitz everywhere; for `λ < 1`,
//!    `min over the k nearest samples s of (L(s) + λ |x − s|)`. The result is clamped to
//!    `[min_size, max_size]`.
//!
//! # Guarantees
//!
//! Poles lie near the medial axis, so the distance to the nearest pole approximates
//! lfs; it is not a bound either way in theory. Measured (tests, 1000 random surface
//! points each): unit sphere — exact to 1e-9 (the Voronoi vertices of cospherical
//! samples are the centre); torus `R = 1, r = 0.35` — relative error below 1%, with
//! values on both sides of 0.35 (mean ratio ≈ 1). So the estimate is *not*
//! conservative by itself. Conservative by design are: the λ < 1 regularisation (never
//! above the pole distance at the samples), and `max_size`; the `min_size` floor is a
//! deliberate over-estimate where the true lfs is smaller (sharp mesh edges), so that
//! refinement terminates.
//!
//! # References
//!
//! N. Amenta, M. Bern, *Surface reconstruction by Voronoi filtering*, 1999 (poles);
//! J.-D. Boissonnat, S. Oudot, *Provably good sampling and meshing of surfaces*, 2005
//! (the Lipschitz lfs estimate DelSmSurf1 refines against).

use std::collections::HashMap;

use del3d::predicates::orient3d;
use del3d::rng::SplitMix64;
use del3d::{Del3dError, TetId, Triangulation, VertexId};
use glam::DVec3;
use rayon::prelude::*;
use thiserror::Error;

use crate::mesh_surface::MeshSurface;
use crate::surface::{Aabb, FeatureSize, Surface};

/// Why a [`PoleFeatureSize`] could not be built.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum LfsError {
    /// Fewer than 5 distinct samples, or all of them coplanar: no Voronoi poles exist.
    #[error("too few or degenerate surface samples ({samples}) for Voronoi poles")]
    TooFewSamples {
        /// Number of distinct samples.
        samples: usize,
    },
    /// The Delaunay triangulation of the samples failed.
    #[error("Delaunay triangulation of the samples failed: {0}")]
    Triangulation(#[from] Del3dError),
}

/// Parameters of [`PoleFeatureSize`].
#[derive(Clone, Debug, PartialEq)]
pub struct LfsParams {
    /// Target number of surface samples (approximate for [`sample_surface`]). Default 20 000.
    pub num_samples: usize,
    /// Floor of the estimate. Default 0 (no floor).
    pub min_size: f64,
    /// Cap of the estimate; `None` = the diagonal of the surface's bounding box.
    pub max_size: Option<f64>,
    /// Poles closer to their sample than this many sample spacings are dropped. Default 1.
    pub pole_filter: f64,
    /// Lipschitz constant `λ ∈ (0, 1]` of the regularised estimate. Default 1.
    pub lipschitz: f64,
    /// Number of nearest samples a query looks at. Default 8.
    pub k_nearest: usize,
    /// Seed of the sampling. Default 1.
    pub seed: u64,
}

impl Default for LfsParams {
    fn default() -> Self {
        LfsParams {
            num_samples: 20_000,
            min_size: 0.0,
            max_size: None,
            pole_filter: 1.0,
            lipschitz: 1.0,
            k_nearest: 8,
            seed: 1,
        }
    }
}

impl LfsParams {
    /// Sets [`LfsParams::num_samples`].
    pub fn with_num_samples(mut self, n: usize) -> Self {
        self.num_samples = n;
        self
    }
    /// Sets [`LfsParams::min_size`].
    pub fn with_min_size(mut self, s: f64) -> Self {
        self.min_size = s;
        self
    }
    /// Sets [`LfsParams::max_size`].
    pub fn with_max_size(mut self, s: f64) -> Self {
        self.max_size = Some(s);
        self
    }
    /// Sets [`LfsParams::pole_filter`].
    pub fn with_pole_filter(mut self, f: f64) -> Self {
        self.pole_filter = f;
        self
    }
    /// Sets [`LfsParams::lipschitz`] (clamped to `(0, 1]` when used).
    pub fn with_lipschitz(mut self, l: f64) -> Self {
        self.lipschitz = l;
        self
    }
    /// Sets [`LfsParams::k_nearest`].
    pub fn with_k_nearest(mut self, k: usize) -> Self {
        self.k_nearest = k;
        self
    }
    /// Sets [`LfsParams::seed`].
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
}

/// The lfs estimate from Voronoi poles of dense surface samples (see the module docs).
pub struct PoleFeatureSize {
    samples: Vec<DVec3>,
    /// `L(s)` per sample.
    values: Vec<f64>,
    sample_tree: PointTree,
    poles: Vec<DVec3>,
    pole_tree: Option<PointTree>,
    spacing: f64,
    lipschitz: f64,
    k_nearest: usize,
    min_size: f64,
    max_size: f64,
}

impl std::fmt::Debug for PoleFeatureSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PoleFeatureSize")
            .field("samples", &self.samples.len())
            .field("poles", &self.poles.len())
            .field("spacing", &self.spacing)
            .field("min_size", &self.min_size)
            .field("max_size", &self.max_size)
            .finish()
    }
}

/// A static kd-tree over points (implicit layout: the median of every index range is its
/// node), for nearest and k-nearest queries. Robust to duplicate and coincident points.
///
/// (kiddo's `ImmutableKdTree` overflows in its pivot computation for some sizes under
/// overflow checks, and its mutable tree rejects many points sharing a coordinate —
/// which pole clouds do — so this small tree is used instead.)
#[derive(Clone, Debug)]
struct PointTree {
    points: Vec<DVec3>,
    ids: Vec<u32>,
    /// Split axis of the node at each index (the median of its range).
    axes: Vec<u8>,
}

const LEAF: usize = 8;

impl PointTree {
    fn new(points: &[DVec3]) -> Self {
        let mut order: Vec<(DVec3, u32)> = points
            .iter()
            .enumerate()
            .map(|(i, &p)| (p, i as u32))
            .collect();
        let mut axes = vec![0u8; order.len()];
        Self::build(&mut order, &mut axes, 0);
        PointTree {
            points: order.iter().map(|x| x.0).collect(),
            ids: order.iter().map(|x| x.1).collect(),
            axes,
        }
    }

    fn build(items: &mut [(DVec3, u32)], axes: &mut [u8], offset: usize) {
        if items.len() <= LEAF {
            return;
        }
        let (lo, hi) = items.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), x| (lo.min(x.0), hi.max(x.0)),
        );
        let ext = hi - lo;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |a, b| a.0[axis].total_cmp(&b.0[axis]));
        axes[offset + mid] = axis as u8;
        let (left, right) = items.split_at_mut(mid);
        Self::build(left, axes, offset);
        Self::build(&mut right[1..], axes, offset + mid + 1);
    }

    /// Index (into the input) and squared distance of the nearest point.
    fn nearest(&self, q: DVec3) -> Option<(u32, f64)> {
        let mut best = (u32::MAX, f64::INFINITY);
        self.nearest_in(q, 0, self.points.len(), &mut best);
        (best.0 != u32::MAX).then_some(best)
    }

    fn nearest_in(&self, q: DVec3, lo: usize, hi: usize, best: &mut (u32, f64)) {
        if hi - lo <= LEAF {
            for i in lo..hi {
                let d = (self.points[i] - q).length_squared();
                if d < best.1 {
                    *best = (self.ids[i], d);
                }
            }
            return;
        }
        let mid = lo + (hi - lo) / 2;
        let p = self.points[mid];
        let d = (p - q).length_squared();
        if d < best.1 {
            *best = (self.ids[mid], d);
        }
        let axis = self.axes[mid] as usize;
        let diff = q[axis] - p[axis];
        let (near, far) = if diff < 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.nearest_in(q, near.0, near.1, best);
        if diff * diff < best.1 {
            self.nearest_in(q, far.0, far.1, best);
        }
    }

    /// The `k` nearest points as (index, squared distance), nearest first, into `out`.
    fn k_nearest(&self, q: DVec3, k: usize, out: &mut Vec<(u32, f64)>) {
        out.clear();
        if k == 0 {
            return;
        }
        self.k_nearest_in(q, k, 0, self.points.len(), out);
    }

    fn offer(out: &mut Vec<(u32, f64)>, k: usize, id: u32, d: f64) {
        if out.len() == k && d >= out[k - 1].1 {
            return;
        }
        let pos = out.partition_point(|x| x.1 <= d);
        out.insert(pos, (id, d));
        out.truncate(k);
    }

    fn k_nearest_in(&self, q: DVec3, k: usize, lo: usize, hi: usize, out: &mut Vec<(u32, f64)>) {
        if hi - lo <= LEAF {
            for i in lo..hi {
                Self::offer(out, k, self.ids[i], (self.points[i] - q).length_squared());
            }
            return;
        }
        let mid = lo + (hi - lo) / 2;
        let p = self.points[mid];
        Self::offer(out, k, self.ids[mid], (p - q).length_squared());
        let axis = self.axes[mid] as usize;
        let diff = q[axis] - p[axis];
        let (near, far) = if diff < 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.k_nearest_in(q, k, near.0, near.1, out);
        let bound = if out.len() < k {
            f64::INFINITY
        } else {
            out[k - 1].1
        };
        if diff * diff < bound {
            self.k_nearest_in(q, k, far.0, far.1, out);
        }
    }
}

/// Points on `surface`, roughly uniformly spaced, about `n` of them (between `n/4` and
/// `4n` typically), with their outward normals.
///
/// An octree over the (cubified) bounding box is refined level by level, keeping the
/// cells whose centre lies within 1.5 half-diagonals of the surface (by
/// [`Surface::closest_point`]; the slack tolerates projections that are only locally
/// closest), until at least `n` cells remain. Their centres are projected and thinned so
/// that no two samples are closer than half a cell. Every component of the surface
/// that is larger than a finest cell receives samples.
pub fn sample_surface<S: Surface + ?Sized>(
    surface: &S,
    n: usize,
    seed: u64,
) -> Vec<(DVec3, DVec3)> {
    let bb = surface.bbox();
    let size = (bb.max - bb.min).max_element().max(1e-300);
    let center = bb.center();
    // A slightly enlarged, jittered root cube so that surfaces aligned with the box do not
    // sit exactly on cell faces.
    let mut rng = SplitMix64::new(seed);
    let jitter = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) - 0.5;
    let root_size = size * 1.07;
    let root_min = center - DVec3::splat(0.5 * root_size) + 0.01 * size * jitter;
    let target = n.max(8);
    let mut cells: Vec<[u32; 3]> = vec![[0, 0, 0]];
    let mut level = 0u32;
    let mut projected: Vec<(DVec3, DVec3)>;
    loop {
        let cell = root_size / (1u64 << level) as f64;
        let half_diag = 0.5 * cell * 3f64.sqrt();
        let results: Vec<Option<(DVec3, DVec3)>> = cells
            .par_iter()
            .map(|c| {
                let x = root_min + cell * (DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64) + 0.5);
                surface.closest_point_within(x, 1.5 * half_diag)
            })
            .collect();
        let kept: Vec<usize> = (0..cells.len()).filter(|&i| results[i].is_some()).collect();
        projected = kept.iter().filter_map(|&i| results[i]).collect();
        if kept.len() >= target || level >= 20 {
            // Thin to a minimum spacing of half a cell (hash grid of that size).
            let r = 0.5 * cell;
            let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
            let key = |p: DVec3| {
                let k = ((p - root_min) / r).floor();
                [k.x as i64, k.y as i64, k.z as i64]
            };
            let mut out: Vec<(DVec3, DVec3)> = Vec::with_capacity(projected.len());
            for &(q, nrm) in &projected {
                let k = key(q);
                let mut close = false;
                'search: for dx in -1..=1 {
                    for dy in -1..=1 {
                        for dz in -1..=1 {
                            if let Some(ids) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                                if ids.iter().any(|&j| (out[j].0 - q).length() < r) {
                                    close = true;
                                    break 'search;
                                }
                            }
                        }
                    }
                }
                if !close {
                    grid.entry(k).or_default().push(out.len());
                    out.push((q, nrm));
                }
            }
            return out;
        }
        let mut next = Vec::with_capacity(kept.len() * 8);
        for &i in &kept {
            let c = cells[i];
            for k in 0..8u32 {
                next.push([
                    2 * c[0] + (k & 1),
                    2 * c[1] + ((k >> 1) & 1),
                    2 * c[2] + ((k >> 2) & 1),
                ]);
            }
        }
        cells = next;
        level += 1;
    }
}

impl PoleFeatureSize {
    /// Builds the estimate for any surface, sampling it with [`sample_surface`].
    ///
    /// # Errors
    /// [`LfsError::TooFewSamples`] when sampling finds fewer than 5 points or only
    /// coplanar ones; [`LfsError::Triangulation`] if del3d fails.
    pub fn build(surface: &dyn Surface, params: &LfsParams) -> Result<Self, LfsError> {
        let samples = sample_surface(surface, params.num_samples, params.seed);
        let (points, normals): (Vec<DVec3>, Vec<DVec3>) = samples.into_iter().unzip();
        Self::from_samples_with_normals(&points, &normals, surface.bbox(), params)
    }

    /// Builds the estimate for a mesh: its vertices plus `⌊area / h²⌋` random points in
    /// each face, `h² = total area / params.num_samples` (see the module docs for why
    /// small faces get none).
    ///
    /// # Errors
    /// As [`PoleFeatureSize::build`].
    pub fn for_mesh(mesh: &MeshSurface, params: &LfsParams) -> Result<Self, LfsError> {
        let m = mesh.mesh();
        let total = mesh.area();
        let h2 = total / params.num_samples.max(1) as f64;
        let mut rng = SplitMix64::new(params.seed);
        let mut samples = m.positions.clone();
        if h2 > 0.0 {
            for t in &m.triangles {
                let [a, b, c] = t.map(|i| m.positions[i as usize]);
                let k = (0.5 * (b - a).cross(c - a).length() / h2).floor() as usize;
                for _ in 0..k {
                    let (mut u, mut v) = (rng.next_f64(), rng.next_f64());
                    if u + v > 1.0 {
                        u = 1.0 - u;
                        v = 1.0 - v;
                    }
                    samples.push(a + u * (b - a) + v * (c - a));
                }
            }
        }
        Self::from_samples(mesh, &samples, params)
    }

    /// Builds the estimate from given samples on `surface` (normals by
    /// [`Surface::closest_point`]).
    ///
    /// # Errors
    /// As [`PoleFeatureSize::build`].
    pub fn from_samples(
        surface: &dyn Surface,
        samples: &[DVec3],
        params: &LfsParams,
    ) -> Result<Self, LfsError> {
        let normals: Vec<DVec3> = samples
            .par_iter()
            .map(|&p| surface.closest_point(p).1)
            .collect();
        Self::from_samples_with_normals(samples, &normals, surface.bbox(), params)
    }

    /// Builds the estimate from samples and their outward unit normals; `bbox` sets the
    /// default cap (its diagonal).
    ///
    /// # Errors
    /// As [`PoleFeatureSize::build`].
    pub fn from_samples_with_normals(
        samples: &[DVec3],
        normals: &[DVec3],
        bbox: Aabb,
        params: &LfsParams,
    ) -> Result<Self, LfsError> {
        let max_size = params
            .max_size
            .unwrap_or(bbox.diagonal())
            .max(params.min_size);
        let (tri, ids) = Triangulation::from_points(samples)?;
        if tri.dimension() < 3 {
            return Err(LfsError::TooFewSamples {
                samples: tri.num_vertices(),
            });
        }
        // Distinct samples: the first input index of every vertex id.
        let mut first_of: HashMap<VertexId, usize> = HashMap::with_capacity(ids.len());
        for (i, &v) in ids.iter().enumerate() {
            first_of.entry(v).or_insert(i);
        }
        let mut distinct: Vec<(VertexId, usize)> = first_of.into_iter().collect();
        distinct.sort_unstable();
        let pts: Vec<DVec3> = distinct.iter().map(|&(_, i)| samples[i]).collect();
        let nrm: Vec<DVec3> = distinct.iter().map(|&(_, i)| normals[i]).collect();
        let sample_tree = PointTree::new(&pts);

        // Sampling spacing: median nearest-neighbour distance.
        let mut nn: Vec<f64> = pts
            .par_iter()
            .map_init(Vec::new, |buf, &p| {
                sample_tree.k_nearest(p, 2, buf);
                buf.get(1).map_or(0.0, |x| x.1.sqrt())
            })
            .collect();
        let mid = nn.len() / 2;
        nn.select_nth_unstable_by(mid, f64::total_cmp);
        let spacing = nn[mid];

        // Circumcentres of the finite tets, by tet index.
        let tets: Vec<TetId> = tri.tets().collect();
        let max_index = tets.iter().map(|t| t.index()).max().unwrap_or(0);
        let mut cc = vec![DVec3::NAN; max_index + 1];
        let centers: Vec<(usize, DVec3)> = tets
            .par_iter()
            .filter(|&&t| !tri.is_infinite_tet(t))
            .map(|&t| {
                let v = tri.tet_vertices(t).map(|w| tri.point(w));
                (t.index(), accurate_circumcenter(v))
            })
            .collect();
        for (i, c) in centers {
            cc[i] = c;
        }

        let min_pole_dist = params.pole_filter * spacing;
        let poles: Vec<DVec3> = distinct
            .par_iter()
            .enumerate()
            .map_init(Vec::new, |buf, (k, &(v, _))| {
                let s = pts[k];
                tri.incident_tets(v, buf);
                let unbounded = buf.iter().any(|&t| tri.is_infinite_tet(t));
                // Poles on both sides of the surface, split by the known outward normal
                // (see the module docs for why not by the first pole's direction).
                let n = nrm[k];
                let (mut inner, mut outer) = ((f64::NEG_INFINITY, s), (f64::NEG_INFINITY, s));
                for &t in buf.iter() {
                    if tri.is_infinite_tet(t) {
                        continue;
                    }
                    let c = cc[t.index()];
                    if !c.is_finite() {
                        continue;
                    }
                    let d = (c - s).length_squared();
                    let side = (c - s).dot(n);
                    if side < 0.0 && d > inner.0 {
                        inner = (d, c);
                    } else if side > 0.0 && d > outer.0 {
                        outer = (d, c);
                    }
                }
                let mut out = [None, None];
                if inner.0.is_finite() {
                    out[0] = Some(inner.1);
                }
                // An unbounded cell has its outer pole at infinity.
                if !unbounded && outer.0.is_finite() {
                    out[1] = Some(outer.1);
                }
                out.into_iter()
                    .flatten()
                    .filter(|p| (*p - s).length() >= min_pole_dist)
                    .collect::<Vec<_>>()
            })
            .flatten()
            .collect();

        let pole_tree = (!poles.is_empty()).then(|| PointTree::new(&poles));
        let mut values: Vec<f64> = pts
            .par_iter()
            .map(|&p| match pole_tree.as_ref().and_then(|t| t.nearest(p)) {
                Some((_, d2)) => d2.sqrt().min(max_size),
                None => max_size,
            })
            .collect();
        let lipschitz = params.lipschitz.clamp(1e-6, 1.0);
        if lipschitz < 1.0 {
            regularise_on_graph(&tri, &distinct, &pts, &mut values, lipschitz);
        }
        Ok(PoleFeatureSize {
            samples: pts,
            values,
            sample_tree,
            poles,
            pole_tree,
            spacing,
            lipschitz,
            k_nearest: params.k_nearest.max(1),
            min_size: params.min_size,
            max_size,
        })
    }

    /// The kept poles.
    pub fn poles(&self) -> &[DVec3] {
        &self.poles
    }

    /// The distinct surface samples.
    pub fn samples(&self) -> &[DVec3] {
        &self.samples
    }

    /// Median nearest-neighbour distance of the samples.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Distance from `p` to the nearest kept pole (unregularised, unclamped;
    /// `f64::INFINITY` without poles).
    pub fn pole_distance(&self, p: DVec3) -> f64 {
        self.pole_tree
            .as_ref()
            .and_then(|t| t.nearest(p))
            .map_or(f64::INFINITY, |(_, d2)| d2.sqrt())
    }
}

/// The circumcentre of a tetrahedron, or NaN when it cannot be trusted.
///
/// Near-flat tetrahedra (slivers, common among surface samples) make the textbook
/// formula cancel catastrophically in its determinant; the determinant here comes from
/// the adaptive exact `orient3d`, the rest is f64 relative to the vertex nearest the
/// centroid, and the result is verified: if the four radii disagree by more than 1e-6
/// (relative) the centre is rejected (NaN) rather than producing a spurious pole.
fn accurate_circumcenter(p: [DVec3; 4]) -> DVec3 {
    let (a, b, c, d) = (p[0], p[1], p[2], p[3]);
    // orient3d(p, q, r, s) = det[p − s, q − s, r − s], so this is det[b − a, c − a, d − a]; the
    // value (not only its sign) is robust's, bit for bit.
    let det = orient3d(b, c, d, a);
    if det == 0.0 {
        return DVec3::NAN;
    }
    let (u, v, w) = (b - a, c - a, d - a);
    let num = u.length_squared() * v.cross(w)
        + v.length_squared() * w.cross(u)
        + w.length_squared() * u.cross(v);
    let center = a + num / (2.0 * det);
    let r = p.map(|q| (q - center).length());
    let (lo, hi) = r.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &x| {
        (lo.min(x), hi.max(x))
    });
    // (NaN radii fail the comparison and are rejected too.)
    let consistent = hi - lo <= 1e-6 * hi;
    if !consistent {
        return DVec3::NAN;
    }
    center
}

/// Makes `values` λ-Lipschitz along the Delaunay edges (Dijkstra from every sample).
fn regularise_on_graph(
    tri: &Triangulation,
    distinct: &[(VertexId, usize)],
    pts: &[DVec3],
    values: &mut [f64],
    lipschitz: f64,
) {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let index: HashMap<VertexId, usize> = distinct
        .iter()
        .enumerate()
        .map(|(k, &(v, _))| (v, k))
        .collect();
    // Adjacency from the finite tets' edges.
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); pts.len()];
    for t in tri.tets() {
        if tri.is_infinite_tet(t) {
            continue;
        }
        let vs = tri.tet_vertices(t);
        for i in 0..4 {
            for j in i + 1..4 {
                if let (Some(&a), Some(&b)) = (index.get(&vs[i]), index.get(&vs[j])) {
                    adj[a].push(b as u32);
                    adj[b].push(a as u32);
                }
            }
        }
    }
    for a in &mut adj {
        a.sort_unstable();
        a.dedup();
    }
    // Values are non-negative, so their bit patterns order like the values.
    let mut heap: BinaryHeap<Reverse<(u64, u32)>> = values
        .iter()
        .enumerate()
        .map(|(i, &v)| Reverse((v.to_bits(), i as u32)))
        .collect();
    while let Some(Reverse((bits, i))) = heap.pop() {
        let v = f64::from_bits(bits);
        if v > values[i as usize] {
            continue;
        }
        for &j in &adj[i as usize] {
            let cand = v + lipschitz * (pts[i as usize] - pts[j as usize]).length();
            if cand < values[j as usize] {
                values[j as usize] = cand;
                heap.push(Reverse((cand.to_bits(), j)));
            }
        }
    }
}

impl FeatureSize for PoleFeatureSize {
    /// With `λ = 1`: the distance to the nearest pole (already 1-Lipschitz). With `λ < 1`:
    /// `min over the k nearest samples s of (L(s) + λ |p − s|)`. Clamped to
    /// `[min_size, max_size]`.
    fn lfs(&self, p: DVec3) -> f64 {
        let v = if self.lipschitz >= 1.0 {
            self.pole_distance(p).min(self.max_size)
        } else {
            let mut near = Vec::with_capacity(self.k_nearest + 1);
            self.sample_tree.k_nearest(p, self.k_nearest, &mut near);
            let mut best = self.max_size;
            for (i, d2) in near {
                best = best.min(self.values[i as usize] + self.lipschitz * d2.sqrt());
            }
            best
        };
        v.max(self.min_size)
    }
}

/// A constant feature size (uniform sizing; tests).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ConstantFeatureSize(pub f64);

impl FeatureSize for ConstantFeatureSize {
    fn lfs(&self, _p: DVec3) -> f64 {
        self.0
    }
}

/// An exact (analytic) feature size given as a closure — for surfaces whose medial axis
/// is known, and as the reference in tests.
pub struct ExactFeatureSize {
    f: Box<dyn Fn(DVec3) -> f64 + Send + Sync>,
}

impl std::fmt::Debug for ExactFeatureSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ExactFeatureSize")
    }
}

impl ExactFeatureSize {
    /// The feature size `f(p)`.
    pub fn new(f: impl Fn(DVec3) -> f64 + Send + Sync + 'static) -> Self {
        ExactFeatureSize { f: Box::new(f) }
    }

    /// A sphere: its medial axis is the centre, so lfs(p) = |p − centre|.
    pub fn sphere(center: DVec3) -> Self {
        Self::new(move |p| (p - center).length())
    }

    /// A torus around the z axis with major radius `major` (the minor radius does not
    /// enter): its medial axis is the core circle and the z axis, so
    /// lfs(p) = min(distance to the core circle, distance to the z axis).
    pub fn torus(major: f64) -> Self {
        Self::new(move |p| {
            let rho = (p.x * p.x + p.y * p.y).sqrt();
            let to_circle = ((rho - major).powi(2) + p.z * p.z).sqrt();
            to_circle.min(rho)
        })
    }
}

impl FeatureSize for ExactFeatureSize {
    fn lfs(&self, p: DVec3) -> f64 {
        (self.f)(p)
    }
}
