//! The self-intersection check of [`MeshSurface::new`]: face pairs whose boxes overlap
//! (BVH-pruned, with a work cap) tested with exact orientation signs.

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use super::{orient, MeshSurface};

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

impl MeshSurface {
    /// Intersecting face pairs (no shared vertex), BVH-pruned, at most `budget` candidate
    /// pairs tested.
    pub(super) fn find_self_intersections(&self, budget: usize) -> SelfIntersectionReport {
        let (found, tested_pairs) = self.intersecting_pairs(budget);
        SelfIntersectionReport {
            pairs: found.len(),
            examples: found.iter().take(100).copied().collect(),
            tested_pairs,
            complete: tested_pairs < budget,
        }
    }

    /// Every intersecting face pair (no shared vertex, not coplanar; smaller face first, in
    /// face order) and the number of candidate pairs tested; the search stops once `budget`
    /// candidates were tested (then the list is incomplete: `tested >= budget`).
    pub fn intersecting_pairs(&self, budget: usize) -> (Vec<[u32; 2]>, usize) {
        if budget == 0 {
            return (Vec::new(), 0);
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
        (found, tested.load(Ordering::Relaxed))
    }
}
