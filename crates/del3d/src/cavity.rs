//! Bowyer–Watson insertion of one vertex: the perturbed conflict test, the breadth-first
//! cavity search and the star of new tetrahedra that fills it.

use glam::DVec3;

#[cfg(target_arch = "x86_64")]
use crate::cpu::has_avx2;
use crate::cpu::prefetch;
use crate::predicates::{self, coplanar_incircle_sos, insphere_sos, orient3d};
use crate::storage::{FACET, INF, OTHER2};
use crate::Triangulation;

/// Scratch flags for tetrahedra during cavity search.
pub(crate) const IN: u8 = 1;
pub(crate) const OUT: u8 = 2;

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

/// One boundary facet of a cavity: the new tetrahedron's vertices and the outer neighbour.
#[derive(Copy, Clone, Debug, Default)]
pub(crate) struct Boundary {
    pub(crate) verts: [u32; 4],
    pub(crate) outer: u32,
    pub(crate) f: u8,
}

impl Triangulation {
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
        let (i, fi, fp) = self.hull_facet(t);
        let o = orient3d(fp[0], fp[1], fp[2], q);
        if o != 0.0 {
            return o > 0.0;
        }
        coplanar_incircle_sos(fp, fi, q, qi, self.behind_hull_facet(t, i))
    }

    /// The finite facet of infinite tet `t`: the infinite vertex's slot, the facet's vertex
    /// ids and their points, ordered so that `orient3d` of the facet and a point beyond the
    /// hull there is positive.
    #[inline]
    pub(crate) fn hull_facet(&self, t: u32) -> (usize, [u32; 3], [DVec3; 3]) {
        let tv = self.tets[t as usize].v;
        let i = tv.iter().position(|&v| v == INF).unwrap_or(3);
        let fi = FACET[i].map(|k| tv[k]);
        (i, fi, fi.map(|v| self.points[v as usize]))
    }

    /// The vertex of the finite tet across the hull facet of infinite tet `t` (slot `i`):
    /// a point off that facet's plane, for the coplanar tests.
    #[inline]
    pub(crate) fn behind_hull_facet(&self, t: u32, i: usize) -> DVec3 {
        let n = self.tets[t as usize].n[i];
        let off = self.tets[(n >> 2) as usize].v[(n & 3) as usize];
        self.points[off as usize]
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
        self.collect_cavity(t0, |dt, n| dt.in_conflict(n, q, v));
        self.fill_boundary(v);
    }

    /// Breadth-first conflict region from `t0` (in conflict) under the test `conflict`
    /// (the in-sphere or the power test): `self.cavity`, its boundary facets in `self.bnd`,
    /// the finite tet count lowered, and the flags cleared again.
    #[inline(always)]
    pub(crate) fn collect_cavity(&mut self, t0: u32, conflict: impl Fn(&Self, u32) -> bool) {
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
                    if conflict(self, n) {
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
    }

    /// Creates one tet per boundary facet in `self.bnd` (vertex `apex` at position `f`), links
    /// them to the outer tets and among themselves, and frees unused cavity slots.
    pub(crate) fn fill_boundary(&mut self, apex: u32) {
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
}
