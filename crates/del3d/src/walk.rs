//! Point location: the remembering stochastic visibility walk.

use glam::DVec3;

#[cfg(target_arch = "x86_64")]
use crate::cpu::has_avx2;
use crate::predicates::orient3d;
use crate::rng::XorShift;
use crate::storage::{DEAD, FACET, INF, NONE};
use crate::{TetId, Triangulation};

impl Triangulation {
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
}
