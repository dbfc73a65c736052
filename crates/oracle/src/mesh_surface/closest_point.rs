//! The nearest point of the mesh to a query point: BVH branch and bound over the
//! closest points on triangles.

use glam::DVec3;

use super::bvh::{node_box, TraversalStack};
use super::MeshSurface;

/// Where on a triangle the closest point lies.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(super) enum Region {
    Interior,
    /// Edge `k` runs from corner `k` to corner `k + 1`.
    Edge(usize),
    Vertex(usize),
}

/// Closest point on triangle `abc` to `p` (Ericson, Real-Time Collision Detection 5.1.5)
/// and the region it lies in.
fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> (DVec3, Region) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Region::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Region::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + v * ab, Region::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Region::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + w * ac, Region::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + w * (c - b), Region::Edge(1));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, Region::Interior)
}

impl MeshSurface {
    /// Nearest face to `p`: (squared distance, point, region, face).
    pub(super) fn nearest(&self, p: DVec3) -> (f64, DVec3, Region, usize) {
        self.nearest_below(p, f64::INFINITY)
    }

    /// [`MeshSurface::nearest`] among the faces closer than `bound2` (a squared distance):
    /// subtrees farther than that are never opened. Without such a face the squared
    /// distance returned is `bound2`, and the point is `p` itself.
    pub(super) fn nearest_below(&self, p: DVec3, bound2: f64) -> (f64, DVec3, Region, usize) {
        let mut best = (bound2, p, Region::Interior, 0usize);
        if self.bvh.nodes.is_empty() {
            return best;
        }
        let mut stack = TraversalStack::new(0);
        while let Some(ni) = stack.pop() {
            let node = &self.bvh.nodes[ni as usize];
            if node_box(node).squared_distance(p) >= best.0 {
                continue;
            }
            if node.is_leaf() {
                let start = node.first_index as usize;
                for i in start..start + node.prim_count as usize {
                    let f = self.bvh.primitive_indices[i] as usize;
                    let [a, b, c] = self.tri(f);
                    let (q, region) = closest_on_triangle(p, a, b, c);
                    let d2 = (p - q).length_squared();
                    if d2 < best.0 {
                        best = (d2, q, region, f);
                    }
                }
            } else {
                let (l, r) = (node.first_index, node.first_index + 1);
                let dl = node_box(&self.bvh.nodes[l as usize]).squared_distance(p);
                let dr = node_box(&self.bvh.nodes[r as usize]).squared_distance(p);
                // Nearer child on top of the stack: it is searched first.
                if dl < dr {
                    stack.push(r);
                    stack.push(l);
                } else {
                    stack.push(l);
                    stack.push(r);
                }
            }
        }
        best
    }

    /// The normal of the surface at a closest point in `region` of face `f`: the face
    /// normal inside it, the mean of the two face normals on an edge, the angle-weighted
    /// vertex normal at a vertex.
    pub(super) fn normal_at(&self, region: Region, f: usize) -> DVec3 {
        let tri = self.mesh.triangles[f];
        match region {
            Region::Interior => self.face_normals[f],
            Region::Vertex(k) => self.vertex_normals[tri[k] as usize],
            Region::Edge(k) => {
                let g = self.neighbors[f][k];
                if g == u32::MAX {
                    self.face_normals[f]
                } else {
                    (self.face_normals[f] + self.face_normals[g as usize])
                        .try_normalize()
                        .unwrap_or(self.face_normals[f])
                }
            }
        }
    }
}
