//! Parallel insertion of one BRIO round (optimistic, lock-per-tet, after Marot, Pellerin &
//! Remacle, *One machine, one minute, three billion tetrahedra*, 2019).
//!
//! Each thread inserts a contiguous stretch of the round's Hilbert order. A thread owns a tet
//! while it holds its lock byte (`flags[t] = tid << 2 | state`); it locks every tet of its
//! cavity and every outer tet whose neighbour link it rewrites, and gives up (the point is
//! retried sequentially afterwards) as soon as a tet is owned by another thread, the walk meets
//! an inconsistent tet, or a predicate needs data outside its locks (the coplanar hull case).
//! All tet fields are read and written with relaxed atomics during the phase; lock acquisition
//! and release use acquire/release ordering, so a thread that locks a tet sees every write made
//! by its previous owner. Free slots stay locked by the thread whose free list holds them.
//!
//! The result is the same unique perturbed Delaunay triangulation as the sequential build
//! (the perturbation orders points by vertex id, not by insertion time).

use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU8, AtomicUsize, Ordering};

use glam::DVec3;

use crate::cavity::{Boundary, EdgeHash, IN, OUT};
use crate::predicates::{self, orient3d};
use crate::rng::XorShift;
use crate::storage::{Tet, DEAD, FACET, INF, NONE, OTHER2};
use crate::Triangulation;

/// Raw views of the triangulation's arrays, shared by the workers of one phase.
///
/// Invariants during the phase: `tets` and `flags` have `cap` elements, `points` and `vtet`
/// have `npoints`; every live tet record reachable from a locked tet names vertices `< npoints`
/// (or `INF`) and neighbours `4 * t + f` with `t < cap`.
struct Shared {
    tets: *mut Tet,
    cap: usize,
    bump: AtomicUsize,
    flags: *mut u8,
    points: *const DVec3,
    npoints: usize,
    vtet: *mut u32,
    stop: AtomicBool,
}

// SAFETY: every access to the shared arrays during the phase goes through atomics (tets, flags,
// vtet) or is read-only (points); the arrays outlive the scoped threads.
unsafe impl Sync for Shared {}

impl Shared {
    /// Word `k` of tet record `t` (0..4: vertices, 4..8: neighbours).
    ///
    /// # Safety
    /// `t < self.cap` and `k < 8`.
    #[inline(always)]
    unsafe fn word(&self, t: u32, k: usize) -> &AtomicU32 {
        debug_assert!((t as usize) < self.cap && k < 8);
        // SAFETY: t < cap and k < 8 (the caller's contract); Tet is repr(C) [u32; 8] and 4-byte
        // aligned, and during the phase all accesses to tets are atomic.
        unsafe { AtomicU32::from_ptr((self.tets.add(t as usize) as *mut u32).add(k)) }
    }
    /// The vertices of tet `t`.
    ///
    /// # Safety
    /// `t < self.cap`.
    #[inline(always)]
    unsafe fn tv(&self, t: u32) -> [u32; 4] {
        // SAFETY: t < cap (the caller's contract), k < 8.
        [0, 1, 2, 3].map(|k| unsafe { self.word(t, k) }.load(Ordering::Relaxed))
    }
    /// The neighbour codes of tet `t`.
    ///
    /// # Safety
    /// `t < self.cap`.
    #[inline(always)]
    unsafe fn tn(&self, t: u32) -> [u32; 4] {
        // SAFETY: t < cap (the caller's contract), k < 8.
        [4, 5, 6, 7].map(|k| unsafe { self.word(t, k) }.load(Ordering::Relaxed))
    }
    /// Sets the vertices of tet `t`.
    ///
    /// # Safety
    /// `t < self.cap`.
    #[inline(always)]
    unsafe fn set_v(&self, t: u32, v: [u32; 4]) {
        for (k, x) in v.into_iter().enumerate() {
            // SAFETY: t < cap (the caller's contract), k < 4.
            unsafe { self.word(t, k) }.store(x, Ordering::Relaxed);
        }
    }
    /// Sets neighbour code `k` (0..4) of tet `t`.
    ///
    /// # Safety
    /// `t < self.cap` and `k < 4`.
    #[inline(always)]
    unsafe fn set_n(&self, t: u32, k: usize, x: u32) {
        // SAFETY: t < cap and 4 + k < 8 (the caller's contract).
        unsafe { self.word(t, 4 + k) }.store(x, Ordering::Relaxed);
    }
    /// The lock byte of tet `t`.
    ///
    /// # Safety
    /// `t < self.cap`.
    #[inline(always)]
    unsafe fn flag(&self, t: u32) -> &AtomicU8 {
        debug_assert!((t as usize) < self.cap);
        // SAFETY: t < cap (the caller's contract); the flags array is only accessed atomically
        // during the phase.
        unsafe { AtomicU8::from_ptr(self.flags.add(t as usize)) }
    }
    /// The coordinates of vertex `v`.
    ///
    /// # Safety
    /// `v < self.npoints` (a finite vertex id).
    #[inline(always)]
    unsafe fn point(&self, v: u32) -> DVec3 {
        debug_assert!((v as usize) < self.npoints);
        // SAFETY: v < npoints (the caller's contract) and points are read-only in the phase.
        unsafe { *self.points.add(v as usize) }
    }
    /// Records `t` as a tet incident to vertex `v`.
    ///
    /// # Safety
    /// `v < self.npoints` (a finite vertex id).
    #[inline(always)]
    unsafe fn set_vtet(&self, v: u32, t: u32) {
        debug_assert!((v as usize) < self.npoints);
        // SAFETY: v < npoints (the caller's contract); vtet is only accessed atomically during
        // the phase.
        unsafe { AtomicU32::from_ptr(self.vtet.add(v as usize)) }.store(t, Ordering::Relaxed);
    }
    /// A tet record that may be read: index in range and not a free slot.
    #[inline(always)]
    fn valid_vertices(&self, tv: &[u32; 4]) -> bool {
        tv.iter().all(|&v| v == INF || (v as usize) < self.npoints)
    }
}

/// What a worker hands back when the phase ends.
struct WorkerResult {
    free: Vec<u32>,
    failed: Vec<u32>,
    dups: Vec<(u32, u32)>,
    finite_delta: isize,
    inf_tet: u32,
    last: u32,
}

enum Outcome {
    Inserted,
    Duplicate(u32),
    Retry,
}

/// Per-thread state of a phase.
///
/// Invariant: `cavity`, `outs`, `new_tets`, `free` and `last` hold tet indices `< sh.cap`, and
/// the tets in `cavity`, `outs`, `new_tets` and `free` are locked by this worker.
struct Worker<'a> {
    sh: &'a Shared,
    me: u8,
    cavity: Vec<u32>,
    outs: Vec<u32>,
    bnd: Vec<Boundary>,
    new_tets: Vec<u32>,
    hash: EdgeHash,
    free: Vec<u32>,
    last: u32,
    rng: XorShift,
    finite_delta: isize,
    inf_tet: u32,
    failed: Vec<u32>,
    dups: Vec<(u32, u32)>,
}

impl Worker<'_> {
    fn release(&mut self) {
        for &t in self.cavity.iter().chain(self.outs.iter()) {
            // SAFETY: the tets of cavity and outs are < cap (the Worker invariant).
            unsafe { self.sh.flag(t) }.store(0, Ordering::Release);
        }
        self.cavity.clear();
        self.outs.clear();
    }

    /// Walk towards `q`; `None` when the walk meets an inconsistent tet or takes too long.
    /// A returned tet is `< sh.cap`.
    #[inline(always)]
    fn walk(&mut self, q: DVec3) -> Option<u32> {
        let sh = self.sh;
        let mut t = self.last;
        let mut prev = NONE;
        for _ in 0..20_000 {
            if t as usize >= sh.cap {
                return None;
            }
            // SAFETY: t < cap (checked above).
            let tv = unsafe { sh.tv(t) };
            if tv[0] == DEAD || !sh.valid_vertices(&tv) {
                return None;
            }
            // SAFETY: t < cap (checked above).
            let tn = unsafe { sh.tn(t) };
            if let Some(i) = tv.iter().position(|&v| v == INF) {
                let fa = FACET[i];
                // The record is read without its lock: a concurrent rewrite can show a mix of
                // two records, with a second `INF` among the facet's vertices.
                if tv[fa[0]] == INF || tv[fa[1]] == INF || tv[fa[2]] == INF {
                    return None;
                }
                // SAFETY: the three facet vertices are not INF (checked above) and pass
                // `valid_vertices`, so they are < npoints.
                let o = unsafe {
                    orient3d(
                        sh.point(tv[fa[0]]),
                        sh.point(tv[fa[1]]),
                        sh.point(tv[fa[2]]),
                        q,
                    )
                };
                if o > 0.0 {
                    return Some(t);
                }
                prev = t;
                t = tn[i] >> 2;
                continue;
            }
            let r = (self.rng.next_u64() >> 40) as usize;
            let mut moved = false;
            for ii in 0..4 {
                let f = (r + ii) & 3;
                let n = tn[f] >> 2;
                if n == prev {
                    continue;
                }
                let fa = FACET[f];
                // SAFETY: no vertex of tv is INF (none was found above) and all pass
                // `valid_vertices`, so they are < npoints.
                let o = unsafe {
                    orient3d(
                        sh.point(tv[fa[0]]),
                        sh.point(tv[fa[1]]),
                        sh.point(tv[fa[2]]),
                        q,
                    )
                };
                if o < 0.0 {
                    prev = t;
                    t = n;
                    moved = true;
                    break;
                }
            }
            if !moved {
                return Some(t);
            }
        }
        None
    }

    /// Tries to lock `t` for this thread (state unknown). False when another thread owns it.
    ///
    /// # Safety
    /// `t < self.sh.cap`.
    #[inline(always)]
    unsafe fn try_lock(&self, t: u32, state: u8) -> bool {
        // SAFETY: t < cap (the caller's contract).
        unsafe { self.sh.flag(t) }
            .compare_exchange(
                0,
                (self.me << 2) | state,
                Ordering::Acquire,
                Ordering::Relaxed,
            )
            .is_ok()
    }

    /// Perturbed conflict test for a locked tet; `None` when it would need unlocked data.
    ///
    /// # Safety
    /// `tv` is the record of a live tet locked by this worker: at most one vertex is `INF`, the
    /// others are `< sh.npoints`.
    #[inline(always)]
    unsafe fn in_conflict(&self, tv: [u32; 4], q: DVec3, qi: u32) -> Option<bool> {
        let sh = self.sh;
        if let Some(i) = tv.iter().position(|&v| v == INF) {
            let fa = FACET[i];
            // SAFETY: the facet opposite the only INF has finite vertices < npoints (the
            // caller's contract).
            let o = unsafe {
                orient3d(
                    sh.point(tv[fa[0]]),
                    sh.point(tv[fa[1]]),
                    sh.point(tv[fa[2]]),
                    q,
                )
            };
            if o == 0.0 {
                return None;
            }
            return Some(o > 0.0);
        }
        // Points straight from memory (no temporary array on the hot path).
        // SAFETY: no vertex is INF, so all are < npoints (the caller's contract).
        let (det, eb) = unsafe {
            predicates::insphere_filter(
                sh.point(tv[0]),
                sh.point(tv[1]),
                sh.point(tv[2]),
                sh.point(tv[3]),
                q,
            )
        };
        if det > eb {
            return Some(true);
        }
        if -det > eb {
            return Some(false);
        }
        // SAFETY: as above, the four vertices are < npoints.
        unsafe { self.in_conflict_slow(tv, q, qi) }
    }

    /// # Safety
    /// The four vertices of `tv` are `< sh.npoints`.
    #[inline(never)]
    unsafe fn in_conflict_slow(&self, tv: [u32; 4], q: DVec3, qi: u32) -> Option<bool> {
        // SAFETY: the four vertices are < npoints (the caller's contract).
        let p = tv.map(|v| unsafe { self.sh.point(v) });
        let s = predicates::insphere_exact(p[0], p[1], p[2], p[3], q);
        if s != 0.0 {
            return Some(s > 0.0);
        }
        Some(predicates::insphere_sos(p, tv, q, qi))
    }

    /// [`Worker::insert`], compiled for AVX2 when the CPU has it.
    ///
    /// # Safety
    /// As [`Worker::insert`].
    unsafe fn insert_dispatch(&mut self, v: u32) -> Outcome {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU supports AVX2 and FMA (checked at run time); v < npoints (the
                // caller's contract).
                return unsafe { self.insert_avx2(v) };
            }
        }
        // SAFETY: v < npoints (the caller's contract).
        unsafe { self.insert(v) }
    }

    /// The same code compiled for AVX2 (no FMA contraction: the arithmetic is unchanged).
    ///
    /// # Safety
    /// The CPU supports AVX2 and FMA, and the contract of [`Worker::insert`] holds.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn insert_avx2(&mut self, v: u32) -> Outcome {
        // SAFETY: v < npoints (the caller's contract).
        unsafe { self.insert(v) }
    }

    /// Inserts vertex `v` under locks, or gives up ([`Outcome::Retry`]).
    ///
    /// # Safety
    /// `v < sh.npoints`.
    #[inline(always)]
    unsafe fn insert(&mut self, v: u32) -> Outcome {
        let sh = self.sh;
        // SAFETY: v < npoints (the caller's contract).
        let q = unsafe { sh.point(v) };
        let Some(t0) = self.walk(q) else {
            return Outcome::Retry;
        };
        self.cavity.clear();
        self.outs.clear();
        self.bnd.clear();
        // SAFETY: the walk returns tets < cap.
        if !unsafe { self.try_lock(t0, IN) } {
            return Outcome::Retry;
        }
        self.cavity.push(t0);
        // Verify the location now that t0 cannot change.
        // SAFETY: t0 < cap.
        let tv = unsafe { sh.tv(t0) };
        if tv[0] == DEAD || !sh.valid_vertices(&tv) {
            self.release();
            return Outcome::Retry;
        }
        if let Some(i) = tv.iter().position(|&u| u == INF) {
            let fa = FACET[i];
            // SAFETY: t0 is locked, so its record is consistent: one INF, the other vertices
            // pass `valid_vertices` and are < npoints.
            let o = unsafe {
                orient3d(
                    sh.point(tv[fa[0]]),
                    sh.point(tv[fa[1]]),
                    sh.point(tv[fa[2]]),
                    q,
                )
            };
            if o <= 0.0 {
                self.release();
                return Outcome::Retry;
            }
        } else {
            for fa in FACET {
                // SAFETY: no vertex of tv is INF and all pass `valid_vertices`: < npoints.
                let o = unsafe {
                    orient3d(
                        sh.point(tv[fa[0]]),
                        sh.point(tv[fa[1]]),
                        sh.point(tv[fa[2]]),
                        q,
                    )
                };
                if o < 0.0 {
                    self.release();
                    return Outcome::Retry;
                }
            }
            for &u in &tv {
                // SAFETY: as above, u < npoints.
                if unsafe { sh.point(u) } == q {
                    self.release();
                    return Outcome::Duplicate(u);
                }
            }
        }
        // Cavity search under locks.
        let mut head = 0;
        while head < self.cavity.len() {
            let t = self.cavity[head];
            head += 1;
            // SAFETY: cavity tets are < cap (the Worker invariant).
            let (tvt, tnt) = unsafe { (sh.tv(t), sh.tn(t)) };
            for f in 0..4 {
                let nc = tnt[f];
                let n = nc >> 2;
                // SAFETY: t is a live tet locked by this worker, so its neighbours are < cap
                // (the Shared invariant).
                let fl = unsafe { sh.flag(n) }.load(Ordering::Relaxed);
                if fl >> 2 == self.me {
                    if fl & 3 == IN {
                        continue;
                    }
                } else {
                    // SAFETY: n < cap, as above.
                    if fl != 0 || !unsafe { self.try_lock(n, 0) } {
                        self.release();
                        return Outcome::Retry;
                    }
                    // SAFETY: n < cap and is now locked by this worker, so its record is that
                    // of a live tet (the Shared invariant).
                    match unsafe { self.in_conflict(sh.tv(n), q, v) } {
                        None => {
                            // SAFETY: n < cap.
                            unsafe { sh.flag(n) }.store(0, Ordering::Release);
                            self.release();
                            return Outcome::Retry;
                        }
                        Some(true) => {
                            // SAFETY: n < cap.
                            unsafe { sh.flag(n) }.store((self.me << 2) | IN, Ordering::Relaxed);
                            self.cavity.push(n);
                            continue;
                        }
                        Some(false) => {
                            // SAFETY: n < cap.
                            unsafe { sh.flag(n) }.store((self.me << 2) | OUT, Ordering::Relaxed);
                            self.outs.push(n);
                        }
                    }
                }
                self.bnd.push(Boundary {
                    verts: tvt,
                    outer: nc,
                    f: f as u8,
                });
            }
        }
        // Slots: the cavity's, then this thread's free list, then fresh ones.
        let need = self.bnd.len().saturating_sub(self.cavity.len());
        if need > self.free.len() {
            let k = (need - self.free.len()).max(256);
            let start = sh.bump.fetch_add(k, Ordering::Relaxed);
            let end = (start + k).min(sh.cap);
            for t in start..end {
                // Fresh slots were never linked, so nobody else can reach them.
                // SAFETY: t < end <= cap.
                unsafe { sh.flag(t as u32) }.store((self.me << 2) | IN, Ordering::Relaxed);
                self.free.push(t as u32);
            }
            if need > self.free.len() {
                sh.stop.store(true, Ordering::Relaxed);
                self.release();
                return Outcome::Retry;
            }
        }
        // SAFETY: v < npoints, the cavity search succeeded and `free` holds enough slots.
        unsafe { self.fill(v) };
        Outcome::Inserted
    }

    /// Creates and links the new tets (all locked by this thread), then unlocks.
    ///
    /// # Safety
    /// Called by [`Worker::insert`] after a successful cavity search: `apex < sh.npoints`,
    /// `bnd` lists the cavity's boundary (records of locked live tets), and `free` holds at
    /// least `bnd.len() - cavity.len()` slots.
    unsafe fn fill(&mut self, apex: u32) {
        let sh = self.sh;
        let nb = self.bnd.len();
        self.new_tets.clear();
        self.hash.begin(nb);
        let ncav = self.cavity.len();
        for &t in &self.cavity {
            // SAFETY: cavity tets are < cap (the Worker invariant).
            if !unsafe { sh.tv(t) }.contains(&INF) {
                self.finite_delta -= 1;
            }
        }
        for i in 0..nb {
            let b = self.bnd[i];
            let t = if i < ncav {
                self.cavity[i]
            } else {
                self.free.pop().unwrap_or(NONE)
            };
            self.new_tets.push(t);
            let f = b.f as usize;
            let mut verts = b.verts;
            verts[f] = apex;
            // SAFETY: t comes from the cavity or the free list (enough slots: the caller's
            // contract), so t < cap; b.outer names a neighbour of a live tet, < 4 * cap.
            unsafe {
                sh.set_v(t, verts);
                sh.set_n(t, f, b.outer);
                sh.set_n(b.outer >> 2, (b.outer & 3) as usize, 4 * t + f as u32);
            }
            let mut finite = true;
            for (k, &u) in verts.iter().enumerate() {
                if u == INF {
                    finite = false;
                    self.inf_tet = t;
                } else if k != f {
                    // SAFETY: u is a finite vertex of a live tet record, < npoints.
                    unsafe { sh.set_vtet(u, t) };
                }
            }
            if finite {
                self.finite_delta += 1;
            }
            for j in 0..4 {
                if j == f {
                    continue;
                }
                let (e0, e1) = OTHER2[f][j];
                let (a, c) = (verts[e0], verts[e1]);
                let val = 4 * t + j as u32;
                if let Some(o) = self.hash.pair(a, c, val) {
                    // SAFETY: t < cap, j < 4; o is the code of a new tet of this star, < 4 * cap.
                    unsafe {
                        sh.set_n(t, j, o);
                        sh.set_n(o >> 2, (o & 3) as usize, val);
                    }
                }
            }
        }
        // SAFETY: apex < npoints (the caller's contract).
        unsafe { sh.set_vtet(apex, self.new_tets[0]) };
        // Unused cavity slots become free (and stay locked by this thread).
        for k in nb..ncav {
            let t = self.cavity[k];
            // SAFETY: cavity tets are < cap.
            unsafe { sh.set_v(t, [DEAD; 4]) };
            self.free.push(t);
        }
        for k in 0..nb {
            // SAFETY: new tets are < cap.
            unsafe { sh.flag(self.new_tets[k]) }.store(0, Ordering::Release);
        }
        for &t in &self.outs {
            // SAFETY: outer tets are < cap (the Worker invariant).
            unsafe { sh.flag(t) }.store(0, Ordering::Release);
        }
        self.cavity.clear();
        self.outs.clear();
        self.last = self.new_tets[0];
    }
}

/// The body of worker thread `k` (lock owner id `k + 1`): inserts `part`, starting its walks at
/// `start`, with the free slots `free`.
///
/// # Safety
/// Every vertex of `part` is `< sh.npoints`, `start` is a live tet `< sh.cap`, and the slots in
/// `free` are `< sh.cap` and locked for owner `k + 1`.
unsafe fn run_worker(
    sh: &Shared,
    k: usize,
    part: &[u32],
    start: u32,
    free: Vec<u32>,
) -> WorkerResult {
    let mut w = Worker {
        sh,
        me: k as u8 + 1,
        cavity: Vec::with_capacity(64),
        outs: Vec::with_capacity(64),
        bnd: Vec::with_capacity(128),
        new_tets: Vec::with_capacity(128),
        hash: EdgeHash::default(),
        free,
        last: start,
        rng: XorShift(0x2545_F491_4F6C_DD1D ^ ((k as u64 + 1) * 0x9E37)),
        finite_delta: 0,
        inf_tet: NONE,
        failed: Vec::new(),
        dups: Vec::new(),
    };
    for &v in part {
        if sh.stop.load(Ordering::Relaxed) {
            w.failed.push(v);
            continue;
        }
        // SAFETY: v < npoints (the caller's contract).
        match unsafe { w.insert_dispatch(v) } {
            Outcome::Inserted => {}
            Outcome::Duplicate(u) => w.dups.push((v, u)),
            Outcome::Retry => w.failed.push(v),
        }
    }
    WorkerResult {
        free: w.free,
        failed: w.failed,
        dups: w.dups,
        finite_delta: w.finite_delta,
        inf_tet: w.inf_tet,
        last: w.last,
    }
}

impl Triangulation {
    /// Inserts the already-pushed vertices `ids` (in spatial order) with `threads` threads.
    /// Returns the (vertex, existing vertex) pairs of exact duplicates, whose vertex was
    /// dropped. Requires `dimension() == 3`.
    pub(crate) fn insert_parallel(&mut self, ids: &[u32], threads: usize) -> Vec<(u32, u32)> {
        debug_assert_eq!(self.dim, 3);
        // The workers read the points of `ids` without bounds checks.
        assert!(ids.iter().all(|&v| (v as usize) < self.points.len()));
        // Tets per vertex so far (the round's vertices are already counted in n_vertices).
        let before = self.n_vertices.saturating_sub(ids.len()).max(1);
        let per_vertex = self.tets.len() as f64 / before as f64;
        let extra = (ids.len() as f64 * per_vertex.max(4.0) * 1.08) as usize + 4096 * threads;
        let old_len = self.tets.len();
        let cap = old_len + extra;
        let dead = Tet {
            v: [DEAD; 4],
            n: [0; 4],
        };
        self.tets.reserve_exact(extra);
        self.tets.resize(cap, dead);
        self.flags.resize(cap, 0);
        // Free slots of the sequential part are handed to worker 0 (locked by it).
        let seq_free = std::mem::take(&mut self.free);
        let chunk = ids.len().div_ceil(threads);
        let last_tet = self.last_tet;
        let start_tets: Vec<u32> = (0..threads)
            .map(|k| {
                // Start each worker next to the first point of its stretch.
                let v = ids.get(k * chunk).copied();
                match v {
                    Some(v) => {
                        let mut rng = XorShift(0x9E37 + k as u64);
                        self.walk(self.points[v as usize], last_tet, &mut rng)
                    }
                    None => last_tet,
                }
            })
            .collect();
        let sh = Shared {
            tets: self.tets.as_mut_ptr(),
            cap,
            bump: AtomicUsize::new(old_len),
            flags: self.flags.as_mut_ptr(),
            points: self.points.as_ptr(),
            npoints: self.points.len(),
            vtet: self.vtet.as_mut_ptr(),
            stop: AtomicBool::new(false),
        };
        for &t in &seq_free {
            // SAFETY: free slots of the sequential part are < old_len <= cap.
            unsafe { sh.flag(t) }.store(1 << 2 | IN, Ordering::Relaxed);
        }
        let results: Vec<WorkerResult> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads)
                .map(|k| {
                    let sh = &sh;
                    let part = &ids[(k * chunk).min(ids.len())..((k + 1) * chunk).min(ids.len())];
                    let start = start_tets[k];
                    let free = if k == 0 { seq_free.clone() } else { Vec::new() };
                    // SAFETY: `part` is a stretch of `ids`, all < npoints (asserted above);
                    // `start` is a live tet < cap; the sequential free slots are < cap and were
                    // locked for worker 1 (k = 0) above.
                    s.spawn(move || unsafe { run_worker(sh, k, part, start, free) })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("del3d worker panicked"))
                .collect()
        });
        let used = sh.bump.load(Ordering::Relaxed).min(cap);
        // Back to sequential ownership.
        self.tets.truncate(used);
        self.flags.truncate(used);
        let mut failed = Vec::new();
        let mut dups = Vec::new();
        for w in results {
            self.n_finite_tets = (self.n_finite_tets as isize + w.finite_delta) as usize;
            if w.inf_tet != NONE {
                self.inf_tet = w.inf_tet;
            }
            if w.last != NONE && (w.last as usize) < used {
                self.last_tet = w.last;
            }
            for t in w.free {
                if (t as usize) < used {
                    self.free.push(t);
                }
            }
            failed.extend(w.failed);
            dups.extend(w.dups);
        }
        for &t in &self.free {
            self.flags[t as usize] = 0;
            self.tets[t as usize].v = [DEAD; 4];
        }
        if !self.is_tet_alive(crate::TetId(self.inf_tet))
            || !self.tets[self.inf_tet as usize].v.contains(&INF)
        {
            let found = self
                .tets()
                .find(|&t| self.is_infinite_tet(t))
                .map(|t| t.0)
                .unwrap_or(NONE);
            self.inf_tet = found;
        }
        if !self.is_tet_alive(crate::TetId(self.last_tet)) {
            self.last_tet = self.inf_tet;
        }
        if std::env::var_os("DEL3D_DEBUG").is_some() {
            eprintln!(
                "parallel round: {} points, {} retried, {} dups",
                ids.len(),
                failed.len(),
                dups.len()
            );
        }
        self.insert_retried(failed, &mut dups);
        for &(v, _) in &dups {
            self.alive_v[v as usize] = false;
            self.vtet[v as usize] = NONE;
            self.n_vertices -= 1;
        }
        dups
    }

    /// Inserts the points the workers gave up on, one by one (in order, so the walks stay
    /// short); exact duplicates go to `dups` as (vertex, existing vertex).
    fn insert_retried(&mut self, mut failed: Vec<u32>, dups: &mut Vec<(u32, u32)>) {
        failed.sort_unstable();
        for v in failed {
            let p = self.points[v as usize];
            let mut rng = XorShift(0x9E37_79B9 ^ v as u64 | 1);
            let t = self.walk(p, self.last_tet, &mut rng);
            let dup = if self.is_infinite_tet(crate::TetId(t)) {
                None
            } else {
                self.tets[t as usize]
                    .v
                    .iter()
                    .copied()
                    .find(|&u| self.points[u as usize] == p)
            };
            match dup {
                Some(u) => dups.push((v, u)),
                None => self.insert_vertex_at(v, t),
            }
        }
    }
}
