//! [`TopologyQueries`] for triangle meshes: the discrete versions of the smooth queries.
//!
//! * Height critical points: mesh vertices whose one-ring has 0 (extremum) or ≥ 4
//!   (saddle) sign changes of `h(w) − h(v)`; ties broken by vertex index (simulation of
//!   simplicity), so every vertex is classified.
//! * Section curves `Π ∩ mesh` are polylines with one vertex on every mesh edge the plane
//!   crosses (edge endpoints on the plane count as above it). A polyline vertex is a
//!   critical point in direction `d` when both of its polyline neighbours (across the two
//!   faces of its edge) lie on the same side in `d`.
//! * The silhouette `J_d` is the set of mesh edges whose two faces have normals on
//!   opposite sides of `d` (`n · d = 0` counts as positive). SilhouettePlane reports
//!   where such edges cross the polygon; SilhouetteCritical reports the silhouette's mesh
//!   vertices that are local extrema in `d2` among their silhouette neighbours.
//!
//! Queries touch only the triangles whose boxes meet the query box (the mesh's BVH,
//! [`MeshSurface::triangles_in_box`]).
//! Non-manifold edges use two of their faces; boundary edges have one and are never
//! silhouette or section-turning edges.

use glam::DVec3;
use mesh::edges::{EdgeTable, NONE};
use mesh::Aabb;

use super::{push_unique, ConvexCell, PolygonFrame, SurfacePoint, TopologyQueries};
use crate::mesh_surface::MeshSurface;
use crate::surface::{Surface, TopologyOracle};

impl TopologyOracle for MeshSurface {
    fn topology_queries(&self) -> Box<dyn TopologyQueries + '_> {
        Box::new(MeshTopology::new(self))
    }
}

/// The topology queries of a [`MeshSurface`]: the mesh's edge table and vertex fans
/// (triangles near a query come from the surface's BVH).
pub struct MeshTopology<'a> {
    s: &'a MeshSurface,
    /// Edges with their faces (non-manifold edges: the first two faces by index).
    edges: EdgeTable,
    /// Faces around each vertex.
    vertex_faces: Vec<Vec<u32>>,
    diag: f64,
}

impl<'a> MeshTopology<'a> {
    /// Build the tables for `surface` (`O(F log F)` in the number of faces).
    pub fn new(surface: &'a MeshSurface) -> Self {
        let mesh = surface.mesh();
        let edges = EdgeTable::new(mesh.positions.len(), &mesh.triangles);
        let mut vertex_faces = vec![Vec::new(); mesh.positions.len()];
        for (fi, t) in mesh.triangles.iter().enumerate() {
            for &v in t {
                vertex_faces[v as usize].push(fi as u32);
            }
        }
        let diag = surface.bbox().diagonal().max(f64::MIN_POSITIVE);
        MeshTopology {
            s: surface,
            edges,
            vertex_faces,
            diag,
        }
    }

    fn tri(&self, f: usize) -> [DVec3; 3] {
        let m = self.s.mesh();
        m.triangles[f].map(|i| m.positions[i as usize])
    }

    fn pos(&self, v: u32) -> DVec3 {
        self.s.mesh().positions[v as usize]
    }

    /// Faces whose bounding boxes meet `b`, each once (the mesh's BVH).
    fn faces_in(&self, b: &Aabb, out: &mut Vec<u32>) {
        self.s.triangles_in_box(b, out);
    }

    /// Whether face `f` is among [`Self::faces_in`]`(b)` (the same exact box test).
    fn face_in(&self, f: u32, b: &Aabb) -> bool {
        let [p, q, r] = self.tri(f as usize);
        let lo = p.min(q).min(r);
        let hi = p.max(q).max(r);
        !(lo.cmpgt(b.max).any() || hi.cmplt(b.min).any())
    }

    /// The edges of the faces in `faces` (= `faces_in(b)`), each once: an edge is taken
    /// from its smaller-index face among those in the set. No sorting.
    fn edges_of(&self, faces: &[u32], b: &Aabb, out: &mut Vec<u32>) {
        out.clear();
        for &f in faces {
            for e in self.edges.face_edges(f as usize) {
                let [f0, f1] = self.edges.two_faces(e);
                let g = if f0 == f { f1 } else { f0 };
                if g == NONE || g > f || (g != f && !self.face_in(g, b)) {
                    out.push(e);
                }
            }
        }
    }

    fn polygon_box(polygon: &[DVec3]) -> Option<Aabb> {
        Aabb::from_points(polygon.iter().copied())
    }

    /// Whether face normal `f` is on the positive side of `d` (zero counts as positive).
    fn face_side(&self, f: u32, d: DVec3) -> bool {
        self.s.face_normals()[f as usize].dot(d) >= 0.0
    }

    fn is_silhouette_edge(&self, e: u32, d: DVec3) -> bool {
        let [f0, f1] = self.edges.two_faces(e);
        f0 != NONE && f1 != NONE && self.face_side(f0, d) != self.face_side(f1, d)
    }

    /// The normal at a point of silhouette edge `e`: the edge's pseudo-normal (the sum of
    /// its two face normals), the normal [`Surface::closest_point`] reports there. It is
    /// deliberately not projected orthogonal to `d`: on a sharp edge that projection is
    /// far from both faces, and a sample whose normal is far from the surface's sees its
    /// own faces as silhouette (DelSmSurf2 uses the normal as the site's direction).
    fn silhouette_normal(&self, e: u32) -> DVec3 {
        let [f0, f1] = self.edges.two_faces(e);
        let n = self.s.face_normals()[f0 as usize] + self.s.face_normals()[f1 as usize];
        n.try_normalize()
            .unwrap_or(self.s.face_normals()[f0 as usize])
    }
}

/// Signed distance of a point to a plane, with exact zeros moved to the positive side.
fn side(p: DVec3, n: DVec3, c: f64) -> f64 {
    let s = n.dot(p) - c;
    if s == 0.0 {
        f64::MIN_POSITIVE
    } else {
        s
    }
}

impl TopologyQueries for MeshTopology<'_> {
    fn height_critical_points(&self, d: DVec3, out: &mut Vec<SurfacePoint>) {
        out.clear();
        let mesh = self.s.mesh();
        let above = |w: u32, v: u32| {
            let (hw, hv) = (self.pos(w).dot(d), self.pos(v).dot(d));
            hw > hv || (hw == hv && w > v)
        };
        for (v, faces) in self.vertex_faces.iter().enumerate() {
            if faces.is_empty() {
                continue;
            }
            let v = v as u32;
            let mut changes = 0;
            for &f in faces {
                let t = mesh.triangles[f as usize];
                let k = t.iter().position(|&x| x == v).unwrap_or(0);
                let (a, b) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                if above(a, v) != above(b, v) {
                    changes += 1;
                }
            }
            if changes == 0 || changes >= 4 {
                out.push(SurfacePoint {
                    point: self.pos(v),
                    normal: self.s.vertex_normals()[v as usize],
                });
            }
        }
    }

    fn section_critical_points(&self, polygon: &[DVec3], d: DVec3, out: &mut Vec<SurfacePoint>) {
        out.clear();
        let (Some(frame), Some(pb)) = (PolygonFrame::new(polygon), Self::polygon_box(polygon))
        else {
            return;
        };
        let n = frame.normal;
        let c = n.dot(frame.origin);
        let d = d - d.dot(n) * n;
        if d.length_squared() == 0.0 {
            return;
        }
        let tol = 1e-9 * self.diag;
        let qb = pb.expanded(tol);
        let mut faces = Vec::new();
        self.faces_in(&qb, &mut faces);
        let crossing = |e: u32| -> Option<DVec3> {
            let [a, b] = self.edges.edge(e);
            let (pa, pb) = (self.pos(a), self.pos(b));
            let (sa, sb) = (side(pa, n, c), side(pb, n, c));
            if (sa > 0.0) == (sb > 0.0) {
                return None;
            }
            let t = sa / (sa - sb);
            Some(pa + t * (pb - pa))
        };
        // The other crossed edge of face f, besides e.
        let other = |f: u32, e: u32| -> Option<DVec3> {
            self.edges
                .face_edges(f as usize)
                .iter()
                .filter(|&&x| x != e)
                .find_map(|&x| crossing(x))
        };
        let mut seen = Vec::new();
        self.edges_of(&faces, &qb, &mut seen);
        for e in seen {
            let Some(x) = crossing(e) else { continue };
            let q = frame.to2(x);
            if frame.violation(q[0], q[1]) > tol {
                continue;
            }
            let [f0, f1] = self.edges.two_faces(e);
            if f0 == NONE || f1 == NONE {
                continue;
            }
            let (Some(y0), Some(y1)) = (other(f0, e), other(f1, e)) else {
                continue;
            };
            let h = x.dot(d);
            let (h0, h1) = (y0.dot(d) - h, y1.dot(d) - h);
            if (h0 > 0.0) == (h1 > 0.0) {
                let nn = self.s.face_normals()[f0 as usize] + self.s.face_normals()[f1 as usize];
                push_unique(
                    out,
                    SurfacePoint {
                        point: x,
                        normal: nn.try_normalize().unwrap_or(n),
                    },
                    tol,
                );
            }
        }
    }

    fn silhouette_plane_points(&self, polygon: &[DVec3], d: DVec3, out: &mut Vec<SurfacePoint>) {
        out.clear();
        let (Some(frame), Some(pb)) = (PolygonFrame::new(polygon), Self::polygon_box(polygon))
        else {
            return;
        };
        let Some(d) = d.try_normalize() else { return };
        let n = frame.normal;
        let c = n.dot(frame.origin);
        let tol = 1e-9 * self.diag;
        let qb = pb.expanded(tol);
        let mut faces = Vec::new();
        self.faces_in(&qb, &mut faces);
        let mut seen = Vec::new();
        self.edges_of(&faces, &qb, &mut seen);
        for e in seen {
            if !self.is_silhouette_edge(e, d) {
                continue;
            }
            let [a, b] = self.edges.edge(e);
            let (pa, pb) = (self.pos(a), self.pos(b));
            let (sa, sb) = (side(pa, n, c), side(pb, n, c));
            if (sa > 0.0) == (sb > 0.0) {
                continue;
            }
            let x = pa + (sa / (sa - sb)) * (pb - pa);
            let q = frame.to2(x);
            if frame.violation(q[0], q[1]) <= tol {
                push_unique(
                    out,
                    SurfacePoint {
                        point: x,
                        normal: self.silhouette_normal(e),
                    },
                    tol,
                );
            }
        }
    }

    fn silhouette_critical_points(
        &self,
        cell: &ConvexCell,
        d: DVec3,
        d2: DVec3,
        out: &mut Vec<SurfacePoint>,
    ) {
        out.clear();
        let Some(d) = d.try_normalize() else { return };
        let tol = 1e-9 * self.diag;
        let b = cell.bbox.unwrap_or_else(|| self.s.bbox());
        let mut faces = Vec::new();
        self.faces_in(&b.expanded(tol), &mut faces);
        let mesh = self.s.mesh();
        let mut verts: Vec<u32> = faces
            .iter()
            .flat_map(|&f| mesh.triangles[f as usize])
            .collect();
        verts.sort_unstable();
        verts.dedup();
        let h = |v: u32| self.pos(v).dot(d2);
        for v in verts {
            let p = self.pos(v);
            if !cell.contains(p, tol) {
                continue;
            }
            let (mut up, mut down) = (0, 0);
            let mut on_silhouette = false;
            for &f in &self.vertex_faces[v as usize] {
                for e in self.edges.face_edges(f as usize) {
                    let [a, b] = self.edges.edge(e);
                    if a != v && b != v {
                        continue;
                    }
                    if !self.is_silhouette_edge(e, d) {
                        continue;
                    }
                    let w = if a == v { b } else { a };
                    on_silhouette = true;
                    if h(w) > h(v) || (h(w) == h(v) && w > v) {
                        up += 1;
                    } else {
                        down += 1;
                    }
                }
            }
            // Each silhouette edge was seen from both of its faces.
            if on_silhouette && (up == 0 || down == 0) {
                // A mesh vertex: its (angle-weighted) vertex normal, as for the seeds.
                push_unique(
                    out,
                    SurfacePoint {
                        point: p,
                        normal: self.s.vertex_normals()[v as usize],
                    },
                    tol,
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh::TriMesh;

    /// An axis-aligned cube [-1, 1]³ split into triangles (2 per face).
    fn cube() -> MeshSurface {
        MeshSurface::new(TriMesh::cuboid(DVec3::splat(-1.0), DVec3::ONE)).unwrap()
    }

    #[test]
    fn triangles_in_box_matches_brute_force() {
        let s = cube();
        let mut out = Vec::new();
        for b in [
            Aabb::new(DVec3::new(0.9, -2.0, -2.0), DVec3::new(1.1, 2.0, 2.0)),
            Aabb::new(DVec3::splat(-0.5), DVec3::splat(0.5)),
            Aabb::new(DVec3::splat(0.99), DVec3::splat(1.5)),
            Aabb::new(DVec3::splat(1.01), DVec3::splat(1.5)),
        ] {
            s.triangles_in_box(&b, &mut out);
            let mut got = out.clone();
            got.sort_unstable();
            let want: Vec<u32> = (0..s.mesh().triangles.len() as u32)
                .filter(|&f| {
                    let t = s.mesh().triangles[f as usize].map(|i| s.mesh().positions[i as usize]);
                    let lo = t[0].min(t[1]).min(t[2]);
                    let hi = t[0].max(t[1]).max(t[2]);
                    lo.cmple(b.max).all() && hi.cmpge(b.min).all()
                })
                .collect();
            assert_eq!(got, want, "{b:?}");
        }
        // A box beyond the cube's corner meets no face box.
        s.triangles_in_box(&Aabb::new(DVec3::splat(1.01), DVec3::splat(1.5)), &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn cube_queries() {
        let s = cube();
        let q = s.topology_queries();
        let mut out = Vec::new();
        // Generic height: one max and one min vertex.
        let d = DVec3::new(0.3, 0.2, 1.0);
        q.height_critical_points(d, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        // A horizontal section is a square; in a generic direction it turns at 2 corners.
        let poly = [
            DVec3::new(-2.0, -2.0, 0.1),
            DVec3::new(2.0, -2.0, 0.1),
            DVec3::new(2.0, 2.0, 0.1),
            DVec3::new(-2.0, 2.0, 0.1),
        ];
        q.section_critical_points(&poly, DVec3::new(1.0, 0.3, 0.0), &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        // Silhouette in a tilted direction: a closed loop of cube edges, crossed twice by
        // a plane through the middle.
        let dz = DVec3::new(0.2, 0.1, 1.0);
        let side = [
            DVec3::new(-2.0, 0.05, -2.0),
            DVec3::new(2.0, 0.05, -2.0),
            DVec3::new(2.0, 0.05, 2.0),
            DVec3::new(-2.0, 0.05, 2.0),
        ];
        q.silhouette_plane_points(&side, dz, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        let all = ConvexCell {
            planes: vec![],
            bbox: None,
            scale: 0.0,
        };
        let d2 = DVec3::new(1.0, 0.4, 0.0);
        q.silhouette_critical_points(&all, dz, d2, &mut out);
        // A closed loop has its maximum and minimum among its turning points.
        assert!(out.len() >= 2 && out.len() % 2 == 0, "{out:?}");
        let hs: Vec<f64> = out.iter().map(|p| p.point.dot(d2)).collect();
        assert!(hs.iter().any(|&h| (h - 1.4).abs() < 1e-12), "{hs:?}");
        assert!(hs.iter().any(|&h| (h + 1.4).abs() < 1e-12), "{hs:?}");
        // A cell away from the mesh sees none.
        let away = ConvexCell {
            planes: vec![(-DVec3::X, -1.5)],
            bbox: None,
            scale: 0.0,
        };
        q.silhouette_critical_points(&away, dz, d2, &mut out);
        assert!(out.is_empty());
    }
}
