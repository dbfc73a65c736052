//! The self-intersection check of [`MeshSurface::new`]: face pairs whose boxes overlap
//! (BVH-pruned, with a work cap) tested with exact orientation signs.

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use super::bvh::node_box;
use super::{orient, MeshSurface};

/// Node pairs per thread that the self-traversal of the BVH is split into before it runs in
/// parallel (enough to even out their different sizes).
const TASKS_PER_THREAD: usize = 64;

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
/// (segments lying in the triangle's plane are not tested), given the orientation signs
/// `sp` and `sq` of `p` and `q` against `t`'s plane.
fn segment_meets_triangle(p: DVec3, q: DVec3, [sp, sq]: [f64; 2], t: [DVec3; 3]) -> bool {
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

/// Whether two triangles with no shared vertex intersect (non-coplanar contact): an edge
/// of one meets the other. Each vertex's side of the other's plane is computed once; a
/// triangle strictly on one side of the other's plane meets it nowhere (most candidate
/// pairs, neighbours in a mesh, end there).
fn triangles_intersect(t: [DVec3; 3], u: [DVec3; 3]) -> bool {
    let one_side = |s: [f64; 3]| s.iter().all(|&x| x > 0.0) || s.iter().all(|&x| x < 0.0);
    let su = u.map(|p| orient(t[0], t[1], t[2], p));
    if one_side(su) {
        return false;
    }
    let st = t.map(|p| orient(u[0], u[1], u[2], p));
    if one_side(st) {
        return false;
    }
    let edge = |k: usize| (k, (k + 1) % 3);
    (0..3)
        .map(edge)
        .any(|(a, b)| segment_meets_triangle(t[a], t[b], [st[a], st[b]], u))
        || (0..3)
            .map(edge)
            .any(|(a, b)| segment_meets_triangle(u[a], u[b], [su[a], su[b]], t))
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
    ///
    /// The BVH is traversed against itself: a pair of nodes whose boxes overlap is split
    /// into its children's pairs down to pairs of leaves, so every pair of faces in
    /// overlapping leaves is met exactly once. (One box query per face, as before, walked
    /// from the root 1.5M times on a 1.5M-face scan and met every pair twice.) The pairs
    /// a few levels down are shared out among the threads.
    pub fn intersecting_pairs(&self, budget: usize) -> (Vec<[u32; 2]>, usize) {
        if budget == 0 || self.bvh.nodes.is_empty() {
            return (Vec::new(), 0);
        }
        let tested = AtomicUsize::new(0);
        let mut tasks = vec![(0u32, 0u32)];
        let wanted = TASKS_PER_THREAD * rayon::current_num_threads();
        while tasks.len() < wanted {
            let mut next = Vec::with_capacity(4 * tasks.len());
            let mut split_any = false;
            for &(a, b) in &tasks {
                match self.node_pair_children(a, b) {
                    Some(children) => {
                        split_any = true;
                        next.extend(children.into_iter().flatten());
                    }
                    None => next.push((a, b)),
                }
            }
            tasks = next;
            if !split_any {
                break;
            }
        }
        let mut found: Vec<[u32; 2]> = tasks
            .par_iter()
            .flat_map_iter(|&(a, b)| {
                let mut local = Vec::new();
                let mut stack = vec![(a, b)];
                while let Some((a, b)) = stack.pop() {
                    if tested.load(Ordering::Relaxed) >= budget {
                        break;
                    }
                    match self.node_pair_children(a, b) {
                        Some(children) => stack.extend(children.into_iter().flatten()),
                        None => {
                            let count = self.test_leaf_pair(a, b, &mut local);
                            tested.fetch_add(count, Ordering::Relaxed);
                        }
                    }
                }
                local.into_iter()
            })
            .collect();
        found.sort_unstable();
        (found, tested.load(Ordering::Relaxed))
    }

    /// The node pairs that `(a, b)` splits into, those whose boxes overlap (`None` when
    /// both are leaves, or `a == b` is a leaf). A node against itself splits into its two
    /// children against themselves and against each other; two different nodes split the
    /// larger one (an inner one when the other is a leaf).
    fn node_pair_children(&self, a: u32, b: u32) -> Option<[Option<(u32, u32)>; 3]> {
        let nodes = &self.bvh.nodes;
        let (na, nb) = (&nodes[a as usize], &nodes[b as usize]);
        let overlap = |x: u32, y: u32| {
            let (bx, by) = (node_box(&nodes[x as usize]), node_box(&nodes[y as usize]));
            (!(bx.min.cmpgt(by.max).any() || bx.max.cmplt(by.min).any())).then_some((x, y))
        };
        if a == b {
            if na.is_leaf() {
                return None;
            }
            let (l, r) = (na.first_index, na.first_index + 1);
            return Some([Some((l, l)), Some((r, r)), overlap(l, r)]);
        }
        let split_a = match (na.is_leaf(), nb.is_leaf()) {
            (true, true) => return None,
            (false, true) => true,
            (true, false) => false,
            (false, false) => na.aabb.half_area() >= nb.aabb.half_area(),
        };
        Some(if split_a {
            let l = na.first_index;
            [overlap(l, b), overlap(l + 1, b), None]
        } else {
            let l = nb.first_index;
            [overlap(a, l), overlap(a, l + 1), None]
        })
    }

    /// Tests the face pairs of leaves `a` and `b` (each pair once; within the leaf when
    /// `a == b`) whose boxes overlap and that share no vertex, pushing the intersecting ones
    /// (smaller face first) onto `found`; returns how many were tested.
    fn test_leaf_pair(&self, a: u32, b: u32, found: &mut Vec<[u32; 2]>) -> usize {
        let faces = |n: u32| {
            let node = &self.bvh.nodes[n as usize];
            let start = node.first_index as usize;
            &self.bvh.primitive_indices[start..start + node.prim_count as usize]
        };
        let (fa, fb) = (faces(a), faces(b));
        let mut count = 0;
        for (i, &f) in fa.iter().enumerate() {
            let others = if a == b { &fb[i + 1..] } else { fb };
            let tf = self.mesh.triangles[f as usize];
            let pf = self.tri(f as usize);
            let lo = pf[0].min(pf[1]).min(pf[2]);
            let hi = pf[0].max(pf[1]).max(pf[2]);
            for &g in others {
                let tg = self.mesh.triangles[g as usize];
                if tg.iter().any(|v| tf.contains(v)) {
                    continue;
                }
                let pg = self.tri(g as usize);
                let glo = pg[0].min(pg[1]).min(pg[2]);
                let ghi = pg[0].max(pg[1]).max(pg[2]);
                if glo.cmpgt(hi).any() || ghi.cmplt(lo).any() {
                    continue;
                }
                count += 1;
                if triangles_intersect(pf, pg) {
                    found.push([f.min(g), f.max(g)]);
                }
            }
        }
        count
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh::TriMesh;
    use rand::{Rng, SeedableRng};

    /// The triangle test with its shared signs and early outs answers as the plain test of
    /// six segments, on random pairs, pairs in one plane and pairs touching at a vertex.
    #[test]
    fn the_triangle_test_answers_as_testing_six_segments() {
        let plain_segment = |p: DVec3, q: DVec3, t: [DVec3; 3]| {
            let sp = orient(t[0], t[1], t[2], p);
            let sq = orient(t[0], t[1], t[2], q);
            segment_meets_triangle(p, q, [sp, sq], t)
        };
        let plain = |t: [DVec3; 3], u: [DVec3; 3]| {
            (0..3).any(|k| plain_segment(t[k], t[(k + 1) % 3], u))
                || (0..3).any(|k| plain_segment(u[k], u[(k + 1) % 3], t))
        };
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let mut point = |flat: bool| {
            let z = if flat { 0.0 } else { rng.gen::<f64>() };
            DVec3::new(rng.gen(), rng.gen(), z)
        };
        let mut hits = 0;
        for k in 0..20000 {
            let flat = k % 4 == 0;
            let t = [point(flat), point(flat), point(flat)];
            let mut u = [point(flat), point(flat), point(flat)];
            if k % 4 == 1 {
                u[0] = t[1] + 0.5 * (t[2] - t[1]);
            }
            let got = triangles_intersect(t, u);
            assert_eq!(got, plain(t, u), "{t:?} {u:?}");
            hits += got as usize;
        }
        assert!(hits > 1000, "{hits}");
    }

    /// The self-traversal finds exactly the pairs, and tests exactly the candidates, of a
    /// test of every face pair, on a soup of small random triangles (many overlaps, shared
    /// vertices among neighbours) large enough to split the BVH into many tasks.
    #[test]
    fn the_self_traversal_finds_what_testing_every_pair_finds() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for _ in 0..1500 {
            let c = DVec3::new(rng.gen(), rng.gen(), rng.gen());
            let base = positions.len() as u32;
            for _ in 0..3 {
                let d = DVec3::new(rng.gen(), rng.gen(), rng.gen()) - 0.5;
                positions.push(c + 0.08 * d);
            }
            triangles.push([base, base + 1, base + 2]);
            // Every tenth triangle also gets a neighbour sharing its first edge.
            if triangles.len() % 10 == 0 {
                positions.push(c + DVec3::splat(0.03));
                triangles.push([base + 1, base, base + 3]);
            }
        }
        let surface = MeshSurface::new(TriMesh::new(positions, triangles)).unwrap();
        let (found, tested) = surface.intersecting_pairs(usize::MAX);
        let mesh = surface.mesh();
        let mut expected = Vec::new();
        let mut candidates = 0;
        for f in 0..mesh.triangles.len() {
            for g in f + 1..mesh.triangles.len() {
                let (tf, tg) = (mesh.triangles[f], mesh.triangles[g]);
                if tg.iter().any(|v| tf.contains(v)) {
                    continue;
                }
                let (pf, pg) = (surface.tri(f), surface.tri(g));
                let (lo, hi) = (pf[0].min(pf[1]).min(pf[2]), pf[0].max(pf[1]).max(pf[2]));
                let (glo, ghi) = (pg[0].min(pg[1]).min(pg[2]), pg[0].max(pg[1]).max(pg[2]));
                if glo.cmpgt(hi).any() || ghi.cmplt(lo).any() {
                    continue;
                }
                candidates += 1;
                if triangles_intersect(pf, pg) {
                    expected.push([f as u32, g as u32]);
                }
            }
        }
        assert!(expected.len() > 50, "{}", expected.len());
        assert_eq!(found, expected);
        assert_eq!(tested, candidates);
        // A budget stops the search early and says so.
        let (_, capped) = surface.intersecting_pairs(candidates / 10);
        assert!(capped >= candidates / 10 && capped < candidates, "{capped}");
    }
}
