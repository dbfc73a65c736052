//! The BVH over the triangles (obvhs, f32 boxes rounded outward) and its traversals:
//! the faces a segment may cross, the faces whose boxes meet a box.

use glam::DVec3;
use mesh::TriMesh;
use obvhs::bvh2::Bvh2;
use rayon::prelude::*;

use super::MeshSurface;
use mesh::Aabb;

/// A small stack for BVH traversal that lives on the call stack unless it grows deep.
pub(super) struct TraversalStack {
    inline: [u32; 64],
    len: usize,
    spill: Vec<u32>,
}

impl TraversalStack {
    pub(super) fn new(root: u32) -> Self {
        let mut s = TraversalStack {
            inline: [0; 64],
            len: 0,
            spill: Vec::new(),
        };
        s.push(root);
        s
    }

    #[inline]
    pub(super) fn push(&mut self, v: u32) {
        if self.len < self.inline.len() {
            self.inline[self.len] = v;
            self.len += 1;
        } else {
            self.spill.push(v);
        }
    }

    #[inline]
    pub(super) fn pop(&mut self) -> Option<u32> {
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
pub(super) fn node_box(node: &obvhs::bvh2::Bvh2Node) -> Aabb {
    Aabb {
        min: node.aabb.min.as_dvec3(),
        max: node.aabb.max.as_dvec3(),
    }
}

/// obvhs PLOC BVH over outward-rounded f32 triangle boxes (also the
/// hierarchy of [`crate::winding::FastWinding`]).
pub(crate) fn build_bvh(mesh: &TriMesh) -> Bvh2 {
    build_bvh_of_boxes(triangle_boxes(mesh))
}

/// The boxes of `mesh`'s triangles, rounded outward to f32, in face order.
pub(crate) fn triangle_boxes(mesh: &TriMesh) -> Vec<obvhs::aabb::Aabb> {
    mesh.triangles
        .par_iter()
        .map(|t| outward_box(t.map(|i| mesh.positions[i as usize])))
        .collect()
}

/// [`build_bvh`] from the triangles' boxes (primitive `k` is box `k`).
pub(crate) fn build_bvh_of_boxes(aabbs: Vec<obvhs::aabb::Aabb>) -> Bvh2 {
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

impl MeshSurface {
    /// Visits every face whose BVH leaf box meets the segment `a + t d`, `t ∈ [0, 1]`.
    #[inline]
    pub(super) fn for_each_candidate_on_segment(
        &self,
        a: DVec3,
        d: DVec3,
        mut visit: impl FnMut(usize),
    ) {
        if self.bvh.nodes.is_empty() {
            return;
        }
        let inv = DVec3::ONE / d;
        let mut stack = TraversalStack::new(0);
        while let Some(ni) = stack.pop() {
            let node = &self.bvh.nodes[ni as usize];
            if !node_box(node).meets_segment(a, d, inv) {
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
    pub(super) fn for_each_candidate_in_box(
        &self,
        lo: DVec3,
        hi: DVec3,
        mut visit: impl FnMut(usize),
    ) {
        if self.bvh.nodes.is_empty() {
            return;
        }
        let mut stack = TraversalStack::new(0);
        while let Some(ni) = stack.pop() {
            let node = &self.bvh.nodes[ni as usize];
            let nb = node_box(node);
            if nb.min.cmpgt(hi).any() || nb.max.cmplt(lo).any() {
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
