//! # del3d — robust 3D Delaunay triangulation
//!
//! An incremental (Bowyer–Watson) 3D Delaunay triangulation with exact predicates
//! ([`robust`]'s `orient3d` / `insphere`) and symbolic perturbation, so that every input —
//! regular grids, cospherical and coplanar points, near-duplicates — gets one valid
//! triangulation. Supports vertex removal and reports, for every insertion or removal, the
//! tetrahedra it removed and created.
//!
//! ```
//! use del3d::{Changes, Triangulation, Dual, Facet};
//! use glam::DVec3;
//! let pts = [
//!     DVec3::new(0.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0),
//!     DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, 0.0, 1.0),
//!     DVec3::new(1.0, 1.0, 1.0),
//! ];
//! let (mut dt, ids) = Triangulation::from_points(&pts).unwrap();
//! assert_eq!(ids.len(), 5);
//! assert_eq!(dt.dimension(), 3);
//! let mut changes = Changes::default();
//! dt.insert(DVec3::new(0.3, 0.3, 0.3), None, &mut changes).unwrap();
//! assert!(!changes.created.is_empty());
//! dt.validate().unwrap();
//! let t = dt.tets().find(|&t| !dt.is_infinite_tet(t)).unwrap();
//! match dt.facet_dual(Facet { tet: t, lf: 0 }) {
//!     Dual::Segment(a, b) => assert!(a.is_finite() && b.is_finite()),
//!     Dual::Ray { origin, direction } => assert!(origin.is_finite() && direction.is_finite()),
//! }
//! ```
//!
//! # Conventions
//!
//! * **Infinite vertex.** [`VertexId::INFINITE`] is `VertexId(u32::MAX)`. It closes the convex
//!   hull: every hull facet `abc` has an *infinite tetrahedron* `(a, b, c, ∞)` on its outer
//!   side, so every facet has exactly two tetrahedra.
//! * **Orientation.** Every finite tetrahedron `(v0, v1, v2, v3)` satisfies
//!   `robust::orient3d(p0, p1, p2, p3) > 0` (Shewchuk's sign: positive when `p3` lies *below*
//!   the plane of `p0, p1, p2` that appears counter-clockwise from *above*). Infinite
//!   tetrahedra are oriented as if `∞` were a point far outside their hull facet.
//! * **Facets.** [`Facet`] `{tet, lf}` is the face of `tet` opposite its local vertex `lf`.
//!   [`Triangulation::facet_vertices`] lists it as `(a, b, c)` with
//!   `orient3d(a, b, c, opposite) > 0`, i.e. counter-clockwise seen from outside `tet`: the normal
//!   `(b − a) × (c − a)` points away from the opposite vertex.
//! * **Neighbours** are stored as `4 * tet + face` so the mirror facet is known in O(1).
//! * **Lower dimensions.** Until four affinely independent points exist the vertices are kept
//!   pending (`dimension() < 3`), with no tetrahedra; the first non-coplanar point builds the
//!   first tetrahedron and inserts the pending points.
//! * **Vertex ids** are assigned in insertion order and never reused (the perturbation orders
//!   points by id, so a new point always has the largest index).
//! * **Construction.** [`Triangulation::from_points`] inserts BRIO rounds in Hilbert order;
//!   from 200 000 points on a multi-core machine the large rounds are inserted by several
//!   threads with per-tet locks ([`Triangulation::from_points_with_threads`] chooses the
//!   count). The triangulation is the same either way (only tet ids differ).
//!
//! # Range
//!
//! Predicates are exact as long as their floating-point intermediates neither overflow nor
//! underflow in the last-resort expansion arithmetic: keep coordinates within about
//! `1e-60..1e60` in magnitude (the integer paths cover far more, but not every mix).
//!
//! # References
//!
//! Bowyer (1981), Watson (1981); Devillers & Teillaud, *Perturbations for Delaunay and weighted
//! Delaunay 3D triangulations* (2011); Amenta, Choi & Rote, *Incremental constructions con
//! BRIO* (2003); Devillers, Pion & Teillaud, *Walking in a triangulation* (2002).

#![warn(missing_docs)]
// Index loops over the 4 local vertices / faces mirror the math; iterator forms obscure it.
#![allow(clippy::needless_range_loop)]

mod exact;
mod hilbert;
mod parallel;
pub mod predicates;
mod remove;
mod validate;

use glam::DVec3;
use hilbert::XorShift;
use predicates::{coplanar_incircle_sos, insphere_sos, orient3d};

pub use validate::ValidationError;

/// Index of a vertex. [`VertexId::INFINITE`] is the vertex at infinity.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VertexId(pub u32);

/// Index of a tetrahedron (finite or infinite).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TetId(pub u32);

impl VertexId {
    /// The vertex at infinity (`u32::MAX`).
    pub const INFINITE: VertexId = VertexId(u32::MAX);
    /// True for the vertex at infinity.
    #[inline]
    pub fn is_infinite(self) -> bool {
        self.0 == INF
    }
    /// The index as `usize`.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl TetId {
    /// "No tetrahedron" (returned by [`Triangulation::locate`] while `dimension() < 3`).
    pub const NONE: TetId = TetId(u32::MAX);
    /// The index as `usize`.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A facet = the face of tet `tet` opposite its local vertex `lf` (0..4).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Facet {
    /// The tetrahedron.
    pub tet: TetId,
    /// Local index (0..4) of the vertex opposite the facet.
    pub lf: u8,
}

/// Reusable change report of one insertion/removal.
///
/// Consumers process `removed` first, then `created`; an id reused within one operation appears
/// in both lists.
#[derive(Default, Clone, Debug)]
pub struct Changes {
    /// Tetrahedra that no longer exist (dead after the operation unless reused in `created`).
    pub removed: Vec<TetId>,
    /// Tetrahedra created by the operation.
    pub created: Vec<TetId>,
}

impl Changes {
    fn clear(&mut self) {
        self.removed.clear();
        self.created.clear();
    }
}

/// Result of an insertion.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum InsertOutcome {
    /// A new vertex was created.
    Inserted(VertexId),
    /// An existing vertex sits at exactly that point; nothing changed.
    Duplicate(VertexId),
}

/// The Voronoi dual of a facet.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Dual {
    /// Segment between the circumcenters of the two finite tetrahedra.
    Segment(DVec3, DVec3),
    /// Ray from the circumcenter of the finite tetrahedron along the unit outward normal of the
    /// hull facet.
    Ray {
        /// Circumcenter of the finite tetrahedron.
        origin: DVec3,
        /// Unit direction.
        direction: DVec3,
    },
}

/// Errors of the triangulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Del3dError {
    /// A point with NaN or infinite coordinates.
    #[error("point {index:?} has non-finite coordinates ({}, {}, {})", point.x, point.y, point.z)]
    NonFinitePoint {
        /// Index in the input slice (`None` for a single [`Triangulation::insert`]).
        index: Option<usize>,
        /// The offending coordinates.
        point: DVec3,
    },
    /// The vertex does not exist, was removed, or is the infinite vertex.
    #[error("invalid vertex {0:?} (not a live finite vertex)")]
    InvalidVertex(VertexId),
    /// An internal invariant failed (a bug); the triangulation was left unchanged.
    #[error("internal error: {0}")]
    Internal(&'static str),
    /// Too many points or tetrahedra for 32-bit indices.
    #[error("capacity exceeded (32-bit indices)")]
    CapacityExceeded,
}

/// `from_points` goes parallel from this many points on (when the machine has several cores).
const PARALLEL_MIN_POINTS: usize = 200_000;
/// Smallest BRIO round worth a parallel phase.
const PARALLEL_MIN_ROUND: usize = 8192;

pub(crate) const INF: u32 = u32::MAX;
pub(crate) const NONE: u32 = u32::MAX;
/// Marker in `tv[t][0]` for dead tetrahedra.
pub(crate) const DEAD: u32 = u32::MAX - 1;

/// Vertices of the face opposite local vertex `i`, ordered so that `orient3d(face, v_i) > 0`.
pub(crate) const FACET: [[usize; 3]; 4] = [[1, 3, 2], [0, 2, 3], [0, 3, 1], [0, 1, 2]];

/// Scratch flags for tetrahedra during cavity search.
const IN: u8 = 1;
const OUT: u8 = 2;

/// Entry of the edge hash used to link the new tetrahedra of a cavity.
#[derive(Copy, Clone, Debug, Default)]
struct HashEntry {
    key: u64,
    val: u32,
    stamp: u32,
}

/// Open-addressing hash that pairs up the new tets of a cavity star around
/// each of their edges. Entries of older stamps are free, so it is never
/// cleared between insertions.
#[derive(Clone, Debug, Default)]
pub(crate) struct EdgeHash {
    entries: Vec<HashEntry>,
    stamp: u32,
    shift: u32,
}

impl EdgeHash {
    /// Make room for a star of `faces` boundary facets and start a new round.
    pub(crate) fn begin(&mut self, faces: usize) {
        let need = (faces * 4).next_power_of_two().max(64);
        if self.entries.len() < need {
            self.entries = vec![HashEntry::default(); need];
            self.stamp = 0;
        }
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.entries.iter_mut().for_each(|e| e.stamp = 0);
            self.stamp = 1;
        }
        self.shift = 64 - (self.entries.len() - 1).count_ones();
    }

    /// Pair up the new tets around edge `(a, c)`: the first face to arrive
    /// stores its neighbour code `val` and gets `None`; the second gets the
    /// first one's code (and the slot is retired).
    #[inline(always)]
    pub(crate) fn pair(&mut self, a: u32, c: u32, val: u32) -> Option<u32> {
        let mask = self.entries.len() - 1;
        let stamp = self.stamp;
        let key = if a < c {
            ((a as u64) << 32) | c as u64
        } else {
            ((c as u64) << 32) | a as u64
        };
        let mut h = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> self.shift) as usize;
        loop {
            let e = &mut self.entries[h];
            if e.stamp != stamp {
                *e = HashEntry { key, val, stamp };
                return None;
            }
            if e.key == key {
                // Leave the slot occupied with an impossible key.
                e.key = u64::MAX;
                return Some(e.val);
            }
            h = (h + 1) & mask;
        }
    }
}

/// A tetrahedron record: 32 bytes, half a cache line.
#[derive(Copy, Clone, Debug, Default)]
#[repr(C, align(32))]
pub(crate) struct Tet {
    /// Vertices (`INF` for the infinite vertex, `DEAD` in `v[0]` for a free slot).
    pub v: [u32; 4],
    /// Neighbours encoded `4 * tet + face of the neighbour`.
    pub n: [u32; 4],
}

/// One boundary facet of a cavity: the new tetrahedron's vertices and the outer neighbour.
#[derive(Copy, Clone, Debug, Default)]
struct Boundary {
    verts: [u32; 4],
    outer: u32,
    f: u8,
}

/// A 3D Delaunay triangulation (see the crate docs for the conventions).
#[derive(Clone, Debug)]
pub struct Triangulation {
    pub(crate) points: Vec<DVec3>,
    /// Vertex → incident tetrahedron (NONE for removed / pending vertices).
    pub(crate) vtet: Vec<u32>,
    pub(crate) alive_v: Vec<bool>,
    /// Tetrahedra: vertices and neighbours (`4 * tet + face`) side by side (one cache access).
    pub(crate) tets: Vec<Tet>,
    pub(crate) flags: Vec<u8>,
    pub(crate) free: Vec<u32>,
    pub(crate) inf_tet: u32,
    pub(crate) n_finite_tets: usize,
    pub(crate) n_vertices: usize,
    pub(crate) last_tet: u32,
    pub(crate) dim: i32,
    /// Vertices waiting for the first tetrahedron (dim < 3), and the affine basis found so far.
    pub(crate) pending: Vec<u32>,
    /// Exact coordinates → pending vertex (duplicate detection without a scan).
    pub(crate) pending_index: std::collections::HashMap<[u64; 3], u32>,
    pub(crate) basis: Vec<u32>,
    rng: u64,
    // Scratch (reused; never shrinks).
    cavity: Vec<u32>,
    outs: Vec<u32>,
    bnd: Vec<Boundary>,
    new_tets: Vec<u32>,
    hash: EdgeHash,
    /// Number of points `from_points` will insert (0 otherwise): guides array growth.
    expected_vertices: usize,
}

impl Triangulation {
    /// An empty triangulation (`dimension() == -1`).
    pub fn new() -> Self {
        Triangulation {
            points: Vec::new(),
            vtet: Vec::new(),
            alive_v: Vec::new(),
            tets: Vec::new(),
            flags: Vec::new(),
            free: Vec::new(),
            inf_tet: NONE,
            n_finite_tets: 0,
            n_vertices: 0,
            last_tet: NONE,
            dim: -1,
            pending: Vec::new(),
            pending_index: Default::default(),
            basis: Vec::new(),
            rng: 0x2545_F491_4F6C_DD1D,
            cavity: Vec::new(),
            outs: Vec::new(),
            bnd: Vec::new(),
            new_tets: Vec::new(),
            hash: EdgeHash::default(),
            expected_vertices: 0,
        }
    }

    /// Builds the triangulation of `points` with BRIO rounds over a Hilbert order.
    ///
    /// Returns the [`VertexId`] of each input point; exact duplicates map to the same id.
    ///
    /// # Errors
    /// [`Del3dError::NonFinitePoint`] naming the first point with NaN or infinite coordinates.
    ///
    /// # Guarantees
    /// The result is the Delaunay triangulation of the symbolically perturbed points (valid
    /// for any input, degenerate ones included); fewer than four affinely independent points
    /// give the documented lower-dimensional state.
    pub fn from_points(points: &[DVec3]) -> Result<(Self, Vec<VertexId>), Del3dError> {
        let threads = if points.len() >= PARALLEL_MIN_POINTS {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
                .min(8)
        } else {
            1
        };
        Self::from_points_with_threads(points, threads)
    }

    /// [`Triangulation::from_points`] with an explicit number of threads (1 = sequential).
    ///
    /// Large BRIO rounds are inserted by `threads` threads, each along its own stretch of the
    /// Hilbert order, with per-tet locks; points whose cavity meets another thread's are
    /// inserted sequentially afterwards. The result is the same triangulation as the sequential
    /// build (the perturbed Delaunay triangulation is unique); only tet ids differ.
    ///
    /// # Errors
    /// As [`Triangulation::from_points`].
    pub fn from_points_with_threads(
        points: &[DVec3],
        threads: usize,
    ) -> Result<(Self, Vec<VertexId>), Del3dError> {
        for (i, p) in points.iter().enumerate() {
            if !p.is_finite() {
                return Err(Del3dError::NonFinitePoint {
                    index: Some(i),
                    point: *p,
                });
            }
        }
        if points.len() >= (u32::MAX / 16) as usize {
            return Err(Del3dError::CapacityExceeded);
        }
        let threads = threads.clamp(1, 63);
        let mut dt = Triangulation::new();
        let n = points.len();
        dt.points.reserve_exact(n);
        dt.vtet.reserve_exact(n);
        dt.alive_v.reserve_exact(n);
        // Points on a sphere need about 5 tets per point, uniform points 6.8: start low and
        // let `alloc_tet` extrapolate from the ratio seen so far when it runs out.
        let est = n * 11 / 2 + 64;
        dt.tets.reserve_exact(est);
        dt.flags.reserve_exact(est);
        dt.expected_vertices = n;
        let (order, rounds) = hilbert::brio_hilbert_order(points, 1);
        // Gather in insertion order first: the random reads overlap in a tight loop.
        let sorted: Vec<DVec3> = order.iter().map(|&i| points[i as usize]).collect();
        let mut ids = vec![VertexId::INFINITE; n];
        for (s, e) in rounds {
            if threads > 1
                && dt.dim == 3
                && e - s >= PARALLEL_MIN_ROUND
                && dt.n_vertices >= PARALLEL_MIN_ROUND / 4
            {
                let base = dt.points.len() as u32;
                for k in s..e {
                    let v = dt.push_vertex(sorted[k]);
                    ids[order[k] as usize] = VertexId(v);
                }
                let round: Vec<u32> = (base..base + (e - s) as u32).collect();
                for (v, u) in dt.insert_parallel(&round, threads) {
                    let k = s + (v - base) as usize;
                    ids[order[k] as usize] = VertexId(u);
                }
                continue;
            }
            for k in s..e {
                let out = dt.insert_impl(sorted[k], None, None)?;
                ids[order[k] as usize] = match out {
                    InsertOutcome::Inserted(v) | InsertOutcome::Duplicate(v) => v,
                };
            }
        }
        dt.expected_vertices = 0;
        Ok((dt, ids))
    }

    /// Inserts `p`, walking from `hint` (default: a tet of the last inserted vertex).
    /// `changes` is cleared first, then lists the removed and created tetrahedra.
    ///
    /// # Errors
    /// [`Del3dError::NonFinitePoint`] for NaN / infinite coordinates.
    ///
    /// # Guarantees
    /// After the call the triangulation is the perturbed Delaunay triangulation of its vertices.
    /// An exact duplicate of an existing vertex changes nothing and returns
    /// [`InsertOutcome::Duplicate`].
    pub fn insert(
        &mut self,
        p: DVec3,
        hint: Option<TetId>,
        changes: &mut Changes,
    ) -> Result<InsertOutcome, Del3dError> {
        changes.clear();
        self.insert_impl(p, hint, Some(changes))
    }

    fn insert_impl(
        &mut self,
        p: DVec3,
        hint: Option<TetId>,
        changes: Option<&mut Changes>,
    ) -> Result<InsertOutcome, Del3dError> {
        if !p.is_finite() {
            return Err(Del3dError::NonFinitePoint {
                index: None,
                point: p,
            });
        }
        if self.points.len() >= (u32::MAX - 2) as usize {
            return Err(Del3dError::CapacityExceeded);
        }
        if self.dim < 3 {
            return Ok(self.insert_low_dim(p, changes));
        }
        let mut start = match hint {
            Some(t) if self.is_tet_alive(t) => t.0,
            _ => self.last_tet,
        };
        if start == NONE || !self.is_tet_alive(TetId(start)) {
            start = self.inf_tet;
        }
        let mut rng = XorShift(self.rng);
        let t0 = self.walk(p, start, &mut rng);
        self.rng = rng.0;
        if !self.is_infinite_tet(TetId(t0)) {
            for &v in &self.tets[t0 as usize].v {
                if self.points[v as usize] == p {
                    return Ok(InsertOutcome::Duplicate(VertexId(v)));
                }
            }
        }
        let v = self.push_vertex(p);
        self.insert_vertex_at(v, t0);
        if let Some(ch) = changes {
            ch.removed.extend(self.cavity.iter().map(|&t| TetId(t)));
            ch.created.extend(self.new_tets.iter().map(|&t| TetId(t)));
        }
        Ok(InsertOutcome::Inserted(VertexId(v)))
    }

    pub(crate) fn push_vertex(&mut self, p: DVec3) -> u32 {
        let v = self.points.len() as u32;
        self.points.push(p);
        self.vtet.push(NONE);
        self.alive_v.push(true);
        self.n_vertices += 1;
        v
    }

    /// Lower-dimensional state: keep the point pending until 4 affinely independent points exist.
    fn insert_low_dim(&mut self, p: DVec3, changes: Option<&mut Changes>) -> InsertOutcome {
        if let Some(&u) = self.pending_index.get(&point_key(p)) {
            return InsertOutcome::Duplicate(VertexId(u));
        }
        let v = self.push_vertex(p);
        self.pending.push(v);
        self.pending_index.insert(point_key(p), v);
        if self.extend_basis(v) {
            self.build_from_pending();
            if let Some(ch) = changes {
                ch.created.extend(self.tets());
            }
        }
        InsertOutcome::Inserted(VertexId(v))
    }

    /// Adds `v` to the affine basis if it raises the dimension; returns true at dimension 3.
    fn extend_basis(&mut self, v: u32) -> bool {
        let p = self.points[v as usize];
        let b: Vec<DVec3> = self
            .basis
            .iter()
            .map(|&u| self.points[u as usize])
            .collect();
        let raises = match b.len() {
            0 => true,
            1 => b[0] != p,
            2 => !predicates::collinear(b[0], b[1], p),
            _ => orient3d(b[0], b[1], b[2], p) != 0.0,
        };
        if raises {
            self.basis.push(v);
            self.dim = self.basis.len() as i32 - 1;
        }
        self.dim == 3
    }

    /// Builds the first tetrahedron from the basis and inserts the other pending vertices.
    fn build_from_pending(&mut self) {
        let mut b = [self.basis[0], self.basis[1], self.basis[2], self.basis[3]];
        let pb = b.map(|v| self.points[v as usize]);
        if orient3d(pb[0], pb[1], pb[2], pb[3]) < 0.0 {
            b.swap(0, 1);
        }
        let t0 = self.alloc_tet();
        self.tets[t0 as usize].v = b;
        let mut ids = [t0; 5];
        for f in 0..4 {
            let fv = FACET[f].map(|k| b[k]);
            let t = self.alloc_tet();
            // Swap two vertices so that the infinite tet is oriented outward.
            self.tets[t as usize].v = [fv[1], fv[0], fv[2], INF];
            ids[f + 1] = t;
        }
        self.link_by_matching(&ids);
        self.n_finite_tets = 1;
        self.inf_tet = ids[1];
        for &v in &b {
            self.vtet[v as usize] = t0;
        }
        self.last_tet = t0;
        let basis = std::mem::take(&mut self.basis);
        self.pending_index = Default::default();
        let mut rest: Vec<u32> = std::mem::take(&mut self.pending)
            .into_iter()
            .filter(|v| !basis.contains(v))
            .collect();
        rest.sort_unstable();
        // Spatial order keeps the walks short (the perturbation does not depend on the order).
        let rest_pts: Vec<DVec3> = rest.iter().map(|&v| self.points[v as usize]).collect();
        let (order, _) = hilbert::brio_hilbert_order(&rest_pts, 7);
        let rest: Vec<u32> = order.iter().map(|&k| rest[k as usize]).collect();
        let mut rng = XorShift(self.rng);
        for v in rest {
            let p = self.points[v as usize];
            let t = self.walk(p, self.last_tet, &mut rng);
            self.insert_vertex_at(v, t);
        }
        self.rng = rng.0;
    }

    /// Links the given tets by brute-force facet matching (tiny sets only).
    fn link_by_matching(&mut self, ids: &[u32]) {
        for (i, &a) in ids.iter().enumerate() {
            for fa in 0..4 {
                let mut ka = FACET[fa].map(|k| self.tets[a as usize].v[k]);
                ka.sort_unstable();
                for &b in &ids[i + 1..] {
                    for fb in 0..4 {
                        let mut kb = FACET[fb].map(|k| self.tets[b as usize].v[k]);
                        kb.sort_unstable();
                        if ka == kb {
                            self.tets[a as usize].n[fa] = 4 * b + fb as u32;
                            self.tets[b as usize].n[fb] = 4 * a + fa as u32;
                        }
                    }
                }
            }
        }
    }

    pub(crate) fn alloc_tet(&mut self) -> u32 {
        if let Some(t) = self.free.pop() {
            return t;
        }
        let t = self.tets.len() as u32;
        if self.tets.len() == self.tets.capacity() {
            // Grow by 1/4 instead of doubling: the arrays dominate memory. While building from
            // a known number of points, extrapolate the final count instead.
            let len = self.tets.len();
            let mut extra = len / 4 + 64;
            if self.expected_vertices > self.n_vertices && self.n_vertices > 1000 {
                let predicted =
                    (len as f64 * self.expected_vertices as f64 / self.n_vertices as f64) * 1.02;
                extra = (predicted as usize).saturating_sub(len).max(len / 32 + 64);
            }
            self.tets.reserve_exact(extra);
            self.flags.reserve_exact(extra);
        }
        self.tets.push(Tet {
            v: [NONE; 4],
            n: [NONE; 4],
        });
        self.flags.push(0);
        t
    }

    pub(crate) fn free_tet(&mut self, t: u32) {
        self.tets[t as usize].v = [DEAD; 4];
        self.free.push(t);
    }

    /// Remembering stochastic visibility walk. Returns a finite tet whose closure contains `p`,
    /// or an infinite tet whose hull facet has `p` strictly on its outer side.
    pub(crate) fn walk(&self, p: DVec3, start: u32, rng: &mut XorShift) -> u32 {
        #[cfg(target_arch = "x86_64")]
        {
            if has_avx2() {
                // SAFETY: the CPU supports AVX2 and FMA (checked at run time).
                return unsafe { self.walk_avx2(p, start, rng) };
            }
        }
        self.walk_body(p, start, rng)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn walk_avx2(&self, p: DVec3, start: u32, rng: &mut XorShift) -> u32 {
        self.walk_body(p, start, rng)
    }

    #[inline(always)]
    fn walk_body(&self, p: DVec3, start: u32, rng: &mut XorShift) -> u32 {
        let mut t = start;
        if let Some(i) = self.inf_pos(t) {
            let fv = FACET[i].map(|k| self.points[self.tets[t as usize].v[k] as usize]);
            if orient3d(fv[0], fv[1], fv[2], p) > 0.0 {
                return t;
            }
            t = self.tets[t as usize].n[i] >> 2;
        }
        let mut prev = NONE;
        let mut steps = 0usize;
        let pts = &self.points;
        'outer: loop {
            steps += 1;
            if steps > 1_000_000 + 4 * self.tets.len() {
                return self.locate_brute_force(p);
            }
            let tet = self.tets[t as usize];
            let r = (rng.next_u64() >> 40) as usize;
            for ii in 0..4 {
                let f = (r + ii) & 3;
                let n = tet.n[f] >> 2;
                if n == prev {
                    continue;
                }
                let fa = FACET[f];
                let o = orient3d(
                    pts[tet.v[fa[0]] as usize],
                    pts[tet.v[fa[1]] as usize],
                    pts[tet.v[fa[2]] as usize],
                    p,
                );
                // The facet is listed with the tet on its positive side: negative = beyond it.
                if o < 0.0 {
                    prev = t;
                    t = n;
                    let nv = self.tets[t as usize].v;
                    if nv[0] == INF || nv[1] == INF || nv[2] == INF || nv[3] == INF {
                        return t;
                    }
                    continue 'outer;
                }
            }
            return t;
        }
    }

    #[cold]
    fn locate_brute_force(&self, p: DVec3) -> u32 {
        for t in 0..self.tets.len() as u32 {
            let tv = self.tets[t as usize].v;
            if tv[0] == DEAD {
                continue;
            }
            if let Some(i) = self.inf_pos(t) {
                let fv = FACET[i].map(|k| self.points[tv[k] as usize]);
                if orient3d(fv[0], fv[1], fv[2], p) > 0.0 {
                    return t;
                }
                continue;
            }
            let pts = tv.map(|v| self.points[v as usize]);
            if (0..4).all(|f| {
                let mut q = pts;
                q[f] = p;
                orient3d(q[0], q[1], q[2], q[3]) >= 0.0
            }) {
                return t;
            }
        }
        self.inf_tet
    }

    #[inline(always)]
    pub(crate) fn inf_pos(&self, t: u32) -> Option<usize> {
        self.tets[t as usize].v.iter().position(|&v| v == INF)
    }

    /// Perturbed conflict test of vertex `qi` at `q` with tet `t`.
    #[inline(always)]
    pub(crate) fn in_conflict(&self, t: u32, q: DVec3, qi: u32) -> bool {
        let tv = self.tets[t as usize].v;
        if tv[0] == INF || tv[1] == INF || tv[2] == INF || tv[3] == INF {
            return self.in_conflict_infinite(t, q, qi);
        }
        // Points read straight from the array (no temporary arrays: they cost
        // store-forwarding stalls on this hot path).
        let pts = &self.points;
        let (det, eb) = predicates::insphere_filter(
            pts[tv[0] as usize],
            pts[tv[1] as usize],
            pts[tv[2] as usize],
            pts[tv[3] as usize],
            q,
        );
        if det > eb {
            return true;
        }
        if -det > eb {
            return false;
        }
        self.in_conflict_slow(tv, q, qi)
    }

    /// The filter failed: exact sign, then the perturbation when it is zero.
    #[inline(never)]
    fn in_conflict_slow(&self, tv: [u32; 4], q: DVec3, qi: u32) -> bool {
        let pts = tv.map(|v| self.points[v as usize]);
        let s = predicates::insphere_exact(pts[0], pts[1], pts[2], pts[3], q);
        if s != 0.0 {
            return s > 0.0;
        }
        insphere_sos(pts, tv, q, qi)
    }

    #[inline(never)]
    fn in_conflict_infinite(&self, t: u32, q: DVec3, qi: u32) -> bool {
        let tv = self.tets[t as usize].v;
        let i = tv.iter().position(|&v| v == INF).unwrap_or(3);
        let fi = FACET[i].map(|k| tv[k]);
        let fp = fi.map(|v| self.points[v as usize]);
        let o = orient3d(fp[0], fp[1], fp[2], q);
        if o != 0.0 {
            return o > 0.0;
        }
        let n = self.tets[t as usize].n[i];
        let off = self.tets[(n >> 2) as usize].v[(n & 3) as usize];
        coplanar_incircle_sos(fp, fi, q, qi, self.points[off as usize])
    }

    /// Bowyer–Watson insertion of the existing vertex `v` whose location tet is `t0`
    /// (in conflict with `v`). Fills `self.cavity` (removed) and `self.new_tets` (created).
    pub(crate) fn insert_vertex_at(&mut self, v: u32, t0: u32) {
        #[cfg(target_arch = "x86_64")]
        {
            if has_avx2() {
                // SAFETY: the CPU supports AVX2 and FMA (checked at run time).
                unsafe { self.insert_vertex_at_avx2(v, t0) };
                return;
            }
        }
        self.insert_vertex_at_body(v, t0);
    }

    /// The same code compiled for AVX2 (wider vectors for the predicate filters; no FMA
    /// contraction happens, so the arithmetic and its error bounds are unchanged).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn insert_vertex_at_avx2(&mut self, v: u32, t0: u32) {
        self.insert_vertex_at_body(v, t0);
    }

    #[inline(always)]
    fn insert_vertex_at_body(&mut self, v: u32, t0: u32) {
        let q = self.points[v as usize];
        self.cavity.clear();
        self.outs.clear();
        self.bnd.clear();
        self.flags[t0 as usize] = IN;
        self.cavity.push(t0);
        // Breadth-first over the cavity list itself.
        let mut head = 0;
        while head < self.cavity.len() {
            let t = self.cavity[head];
            head += 1;
            let tet = self.tets[t as usize];
            // Start the memory loads of the four neighbours' points before testing any of them.

            for f in 0..4 {
                let nc = tet.n[f];
                let n = nc >> 2;
                let fl = self.flags[n as usize];
                if fl == IN {
                    continue;
                }
                if fl == 0 {
                    if self.in_conflict(n, q, v) {
                        self.flags[n as usize] = IN;
                        self.cavity.push(n);
                        for &m in &self.tets[n as usize].n {
                            prefetch(self.tets.as_ptr().wrapping_add((m >> 2) as usize));
                        }
                        continue;
                    }
                    self.flags[n as usize] = OUT;
                    self.outs.push(n);
                }
                self.bnd.push(Boundary {
                    verts: tet.v,
                    outer: nc,
                    f: f as u8,
                });
            }
        }
        for &t in &self.cavity {
            self.flags[t as usize] = 0;
            if !self.tets[t as usize].v.contains(&INF) {
                self.n_finite_tets -= 1;
            }
        }
        for &t in &self.outs {
            self.flags[t as usize] = 0;
        }
        self.fill_boundary(v);
    }

    /// Creates one tet per boundary facet in `self.bnd` (vertex `apex` at position `f`), links
    /// them to the outer tets and among themselves, and frees unused cavity slots.
    fn fill_boundary(&mut self, apex: u32) {
        let nb = self.bnd.len();
        self.new_tets.clear();
        // Hash table keyed by the edge opposite (apex, face) — every edge is shared by two.
        self.hash.begin(nb);
        let ncav = self.cavity.len();
        for i in 0..nb {
            let b = self.bnd[i];
            let t = if i < ncav {
                self.cavity[i]
            } else {
                self.alloc_tet()
            };
            self.new_tets.push(t);
            let tu = t as usize;
            let f = b.f as usize;
            {
                let tet = &mut self.tets[tu];
                tet.v = b.verts;
                tet.v[f] = apex;
                tet.n[f] = b.outer;
            }
            self.tets[(b.outer >> 2) as usize].n[(b.outer & 3) as usize] = 4 * t + f as u32;
            let mut finite = apex != INF;
            for k in 0..4 {
                let u = b.verts[k];
                if k == f {
                    continue;
                }
                if u == INF {
                    finite = false;
                    self.inf_tet = t;
                } else {
                    self.vtet[u as usize] = t;
                }
            }
            if finite {
                self.n_finite_tets += 1;
            }
            for j in 0..4 {
                if j == f {
                    continue;
                }
                // The two vertices other than positions f and j.
                let (e0, e1) = OTHER2[f][j];
                let (a, c) = (b.verts[e0], b.verts[e1]);
                let val = 4 * t + j as u32;
                if let Some(o) = self.hash.pair(a, c, val) {
                    self.tets[tu].n[j] = o;
                    self.tets[(o >> 2) as usize].n[(o & 3) as usize] = val;
                }
            }
        }
        if apex != INF {
            self.vtet[apex as usize] = self.new_tets[0];
        }
        for k in nb..ncav {
            let t = self.cavity[k];
            self.free_tet(t);
        }
        self.last_tet = self.new_tets[0];
    }

    // ----------------------------------------------------------------------------------
    // Queries
    // ----------------------------------------------------------------------------------

    /// Number of live finite vertices.
    pub fn num_vertices(&self) -> usize {
        self.n_vertices
    }

    /// Number of live finite tetrahedra.
    pub fn num_finite_tets(&self) -> usize {
        self.n_finite_tets
    }

    /// -1 when empty; 0, 1, 2 while fewer than 4 affinely independent points exist (no
    /// tetrahedra yet); 3 otherwise.
    pub fn dimension(&self) -> i32 {
        self.dim
    }

    /// Coordinates of a vertex. Panics on [`VertexId::INFINITE`] (internal misuse).
    pub fn point(&self, v: VertexId) -> DVec3 {
        self.points[v.index()]
    }

    /// True when `v` is a live finite vertex.
    pub fn is_vertex_alive(&self, v: VertexId) -> bool {
        !v.is_infinite() && self.alive_v.get(v.index()).copied().unwrap_or(false)
    }

    /// True when `t` is a live tetrahedron.
    pub fn is_tet_alive(&self, t: TetId) -> bool {
        self.tets.get(t.index()).is_some_and(|t| t.v[0] != DEAD)
    }

    /// The four vertices of `t`.
    pub fn tet_vertices(&self, t: TetId) -> [VertexId; 4] {
        self.tets[t.index()].v.map(VertexId)
    }

    /// True when `t` has the infinite vertex.
    pub fn is_infinite_tet(&self, t: TetId) -> bool {
        self.tets[t.index()].v.contains(&INF)
    }

    /// Live tetrahedra, infinite ones included.
    pub fn tets(&self) -> impl Iterator<Item = TetId> + '_ {
        self.tets
            .iter()
            .enumerate()
            .filter(|(_, t)| t.v[0] != DEAD)
            .map(|(i, _)| TetId(i as u32))
    }

    /// The tetrahedron across the face of `t` opposite local vertex `lf`.
    pub fn neighbor(&self, t: TetId, lf: usize) -> TetId {
        TetId(self.tets[t.index()].n[lf] >> 2)
    }

    /// The same facet seen from the other tetrahedron.
    pub fn mirror_facet(&self, f: Facet) -> Facet {
        let n = self.tets[f.tet.index()].n[f.lf as usize];
        Facet {
            tet: TetId(n >> 2),
            lf: (n & 3) as u8,
        }
    }

    /// The 3 vertices of facet `f`, counter-clockwise seen from outside `f.tet`: with
    /// `(a, b, c)` returned and `d` the opposite vertex, `orient3d(a, b, c, d) > 0` and the
    /// normal `(b − a) × (c − a)` points away from `d`. May contain [`VertexId::INFINITE`].
    pub fn facet_vertices(&self, f: Facet) -> [VertexId; 3] {
        let tv = self.tets[f.tet.index()].v;
        FACET[f.lf as usize].map(|k| VertexId(tv[k]))
    }

    /// Circumcenter of a finite tetrahedron (computed relative to its first vertex).
    pub fn circumcenter(&self, t: TetId) -> DVec3 {
        let p = self.tets[t.index()].v.map(|v| self.points[v as usize]);
        predicates::circumcenter(p[0], p[1], p[2], p[3])
    }

    /// The Voronoi dual of facet `f`: the segment between the circumcenters of its two
    /// tetrahedra, or a ray from the finite one along the hull facet's unit outward normal.
    ///
    /// For a facet that contains the infinite vertex (not a real triangle) the result is a ray
    /// from the midpoint of its finite edge along the mean outward normal of the two hull
    /// facets at that edge.
    pub fn facet_dual(&self, f: Facet) -> Dual {
        let m = self.mirror_facet(f);
        let a_inf = self.is_infinite_tet(f.tet);
        let b_inf = self.is_infinite_tet(m.tet);
        match (a_inf, b_inf) {
            (false, false) => Dual::Segment(self.circumcenter(f.tet), self.circumcenter(m.tet)),
            (false, true) | (true, false) => {
                let fin = if a_inf { m } else { f };
                let v = self.facet_vertices(fin).map(|v| self.points[v.index()]);
                let n = (v[1] - v[0]).cross(v[2] - v[0]);
                Dual::Ray {
                    origin: self.circumcenter(fin.tet),
                    direction: n.normalize_or_zero(),
                }
            }
            (true, true) => {
                let normal = |t: TetId| {
                    let i = self.inf_pos(t.0).unwrap_or(3);
                    let fv = self.facet_vertices(Facet {
                        tet: t,
                        lf: i as u8,
                    });
                    let p = fv.map(|v| self.points[v.index()]);
                    // Listed so that the normal points into the hull: flip it.
                    -(p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero()
                };
                let fv: Vec<DVec3> = self
                    .facet_vertices(f)
                    .iter()
                    .filter(|v| !v.is_infinite())
                    .map(|v| self.points[v.index()])
                    .collect();
                let origin = if fv.len() == 2 {
                    (fv[0] + fv[1]) * 0.5
                } else {
                    DVec3::ZERO
                };
                Dual::Ray {
                    origin,
                    direction: (normal(f.tet) + normal(m.tet)).normalize_or_zero(),
                }
            }
        }
    }

    /// Tets around edge `(a, b)` in rotational order, starting with `start` (any tet containing
    /// both); infinite tets are included. `out` is cleared first.
    pub fn tets_around_edge(&self, start: TetId, a: VertexId, b: VertexId, out: &mut Vec<TetId>) {
        out.clear();
        let mut t = start.0;
        loop {
            out.push(TetId(t));
            let tv = self.tets[t as usize].v;
            let (Some(ia), Some(ib)) = (
                tv.iter().position(|&v| v == a.0),
                tv.iter().position(|&v| v == b.0),
            ) else {
                return;
            };
            let (i, j) = OTHER2[ia][ib];
            // Cross the face opposite the third vertex of the even permutation (a, b, c, d).
            let c = if is_even([ia, ib, i, j]) { i } else { j };
            t = self.tets[t as usize].n[c] >> 2;
            if t == start.0 || out.len() > self.tets.len() {
                return;
            }
        }
    }

    /// All live tets incident to `v` (infinite ones included). `out` is cleared first.
    /// `VertexId::INFINITE` gives the infinite tets.
    pub fn incident_tets(&self, v: VertexId, out: &mut Vec<TetId>) {
        out.clear();
        if self.dim < 3 {
            return;
        }
        let start = self.vertex_tet(v);
        if start == TetId::NONE || !self.is_tet_alive(start) {
            return;
        }
        let mut seen = std::collections::HashSet::new();
        let mut use_set = false;
        out.push(start);
        let mut i = 0;
        while i < out.len() {
            let t = out[i].0;
            i += 1;
            let tv = self.tets[t as usize].v;
            for f in 0..4 {
                if tv[f] == v.0 {
                    continue;
                }
                let n = TetId(self.tets[t as usize].n[f] >> 2);
                if !use_set && out.len() > 48 {
                    use_set = true;
                    seen.extend(out.iter().copied());
                }
                let known = if use_set {
                    !seen.insert(n)
                } else {
                    out.contains(&n)
                };
                if !known {
                    out.push(n);
                }
            }
        }
    }

    /// Some tet incident to `v` ([`TetId::NONE`] while `dimension() < 3` or for dead vertices).
    pub fn vertex_tet(&self, v: VertexId) -> TetId {
        if v.is_infinite() {
            return TetId(self.inf_tet);
        }
        TetId(self.vtet.get(v.index()).copied().unwrap_or(NONE))
    }

    /// A tet containing `p`: a finite tet whose closure contains it, or an infinite tet whose
    /// hull facet has `p` strictly outside. [`TetId::NONE`] while `dimension() < 3`.
    pub fn locate(&self, p: DVec3, hint: Option<TetId>) -> TetId {
        if self.dim < 3 || !p.is_finite() {
            return TetId::NONE;
        }
        let start = match hint {
            Some(t) if self.is_tet_alive(t) => t.0,
            _ if self.last_tet != NONE && self.is_tet_alive(TetId(self.last_tet)) => self.last_tet,
            _ => self.inf_tet,
        };
        let mut rng = XorShift(p.x.to_bits() ^ p.y.to_bits().rotate_left(21) | 1);
        TetId(self.walk(p, start, &mut rng))
    }

    /// Heap memory held by the triangulation's arrays (capacity, scratch excluded), in bytes.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        self.points.capacity() * size_of::<DVec3>()
            + self.vtet.capacity() * 4
            + self.alive_v.capacity()
            + self.tets.capacity() * size_of::<Tet>()
            + self.flags.capacity()
            + self.free.capacity() * 4
    }
}

/// True when the CPU has AVX2 and FMA (cached by the standard library's detection).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// Hint the CPU to start loading `p` (no effect on other architectures). Never dereferences.
#[inline(always)]
fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: prefetch instructions never fault, whatever the address.
    unsafe {
        core::arch::x86_64::_mm_prefetch(p as *const i8, core::arch::x86_64::_MM_HINT_T0);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// Hash key of exact coordinates (`-0.0` and `0.0` are the same point).
#[inline]
pub(crate) fn point_key(p: DVec3) -> [u64; 3] {
    [
        (p.x + 0.0).to_bits(),
        (p.y + 0.0).to_bits(),
        (p.z + 0.0).to_bits(),
    ]
}

impl Default for Triangulation {
    /// Same as [`Triangulation::new`].
    fn default() -> Self {
        Self::new()
    }
}

/// For local indices `(i, j)`, `i != j`: the other two local indices (in increasing order).
pub(crate) const OTHER2: [[(usize, usize); 4]; 4] = {
    let mut t = [[(0usize, 0usize); 4]; 4];
    let mut i = 0;
    while i < 4 {
        let mut j = 0;
        while j < 4 {
            if i != j {
                let mut a = 4;
                let mut b = 4;
                let mut k = 0;
                while k < 4 {
                    if k != i && k != j {
                        if a == 4 {
                            a = k;
                        } else {
                            b = k;
                        }
                    }
                    k += 1;
                }
                t[i][j] = (a, b);
            }
            j += 1;
        }
        i += 1;
    }
    t
};

/// Parity of a permutation of 0..4.
#[inline]
pub(crate) fn is_even(p: [usize; 4]) -> bool {
    let mut inv = 0;
    for i in 0..4 {
        for j in i + 1..4 {
            if p[i] > p[j] {
                inv += 1;
            }
        }
    }
    inv % 2 == 0
}
