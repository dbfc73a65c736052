//! Storage of the triangulation: the tetrahedron records, the [`Triangulation`] struct with its
//! slot allocator, and the tables over the four local indices of a tetrahedron.

use glam::DVec3;

use crate::cavity::{Boundary, EdgeHash};

/// The infinite vertex in a tetrahedron record.
pub(crate) const INF: u32 = u32::MAX;
/// "No tetrahedron" / "no vertex" in the index arrays.
pub(crate) const NONE: u32 = u32::MAX;
/// Marker in `tv[t][0]` for dead tetrahedra.
pub(crate) const DEAD: u32 = u32::MAX - 1;

/// Vertices of the face opposite local vertex `i`, ordered so that `orient3d(face, v_i) > 0`.
pub(crate) const FACET: [[usize; 3]; 4] = [[1, 3, 2], [0, 2, 3], [0, 3, 1], [0, 1, 2]];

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

/// A tetrahedron record: 32 bytes, half a cache line.
#[derive(Copy, Clone, Debug, Default)]
#[repr(C, align(32))]
pub(crate) struct Tet {
    /// Vertices (`INF` for the infinite vertex, `DEAD` in `v[0]` for a free slot).
    pub v: [u32; 4],
    /// Neighbours encoded `4 * tet + face of the neighbour`.
    pub n: [u32; 4],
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
    /// Randomises the walks of `insert`.
    pub(crate) rng: u64,
    // Scratch (reused; never shrinks).
    pub(crate) cavity: Vec<u32>,
    pub(crate) outs: Vec<u32>,
    pub(crate) bnd: Vec<Boundary>,
    pub(crate) new_tets: Vec<u32>,
    pub(crate) hash: EdgeHash,
    /// Number of points `from_points` will insert (0 otherwise): guides array growth.
    pub(crate) expected_vertices: usize,
    /// True once a nonzero weight was inserted; from then on every insertion takes the weighted
    /// path and `weights` has one entry per point. Unweighted triangulations keep `weights`
    /// empty, so they pay neither memory nor time for it.
    pub(crate) weighted: bool,
    /// Weight (squared radius) of each point when `weighted`.
    pub(crate) weights: Vec<f64>,
    /// Hidden vertices: alive, but not vertices of any tetrahedron (their power is above the
    /// lower hull of the lifted points). Ordered, so that iteration is deterministic.
    pub(crate) hidden: std::collections::BTreeSet<u32>,
    /// Exact coordinates → hidden vertex (a point at the place of a hidden one is a duplicate).
    pub(crate) hidden_index: std::collections::HashMap<[u64; 3], u32>,
    /// Scratch: the vertices hidden by the last weighted insertion.
    pub(crate) hid: Vec<u32>,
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
            weighted: false,
            weights: Vec::new(),
            hidden: Default::default(),
            hidden_index: Default::default(),
            hid: Vec::new(),
        }
    }

    pub(crate) fn push_vertex(&mut self, p: DVec3) -> u32 {
        let v = self.points.len() as u32;
        self.points.push(p);
        self.vtet.push(NONE);
        self.alive_v.push(true);
        self.n_vertices += 1;
        v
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

    pub(crate) fn inf_pos(&self, t: u32) -> Option<usize> {
        self.tets[t as usize].v.iter().position(|&v| v == INF)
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
            + self.weights.capacity() * size_of::<f64>()
    }
}

impl Default for Triangulation {
    /// Same as [`Triangulation::new`].
    fn default() -> Self {
        Self::new()
    }
}
