//! Turning the restricted facets into an oriented output mesh and its report.

use std::collections::HashMap;

use glam::DVec3;
use oracle::{Surface, TriMesh};

use crate::geometry::{min_angle_deg, radius_edge_ratio};
use crate::report::Report;
use crate::restricted::RestrictedDelaunay;

/// The restricted facets as a triangle mesh with outward normals and no
/// unused vertices.
///
/// Each triangle is first oriented by the surface normal at the center of its
/// largest surface Delaunay ball. Where the mesh is edge-manifold, the
/// orientation is then made consistent across every component (a breadth-first
/// walk over shared edges), and each component keeps the orientation that
/// agrees with the surface normals over most of its area — so a coarse
/// triangle whose ball normal disagrees locally cannot flip its neighbours.
pub fn extract_mesh<S: Surface + ?Sized>(rd: &RestrictedDelaunay<'_, S>) -> TriMesh {
    let dt = rd.triangulation();
    let mut index: HashMap<u32, u32> = HashMap::new();
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut normals = Vec::new();
    for (_, f) in rd.facets() {
        let mut tri = [0u32; 3];
        for (k, v) in f.vertices.iter().enumerate() {
            tri[k] = *index.entry(v.0).or_insert_with(|| {
                positions.push(dt.point(*v));
                (positions.len() - 1) as u32
            });
        }
        triangles.push(tri);
        normals.push(f.largest_ball().normal);
    }
    for (tri, n) in triangles.iter_mut().zip(&normals) {
        if triangle_normal(&positions, *tri).dot(*n) < 0.0 {
            tri.swap(1, 2);
        }
    }
    make_orientation_consistent(&positions, &mut triangles, &normals);
    TriMesh::new(positions, triangles)
}

fn triangle_normal(positions: &[DVec3], t: [u32; 3]) -> DVec3 {
    let [a, b, c] = t.map(|i| positions[i as usize]);
    (b - a).cross(c - a)
}

/// Propagate one orientation over each edge-connected component, then keep
/// the majority (area-weighted) agreement with the surface normals.
fn make_orientation_consistent(positions: &[DVec3], triangles: &mut [[u32; 3]], normals: &[DVec3]) {
    let mut edge_faces: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    for (fi, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edge_faces
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push(fi as u32);
        }
    }
    if edge_faces.values().any(|f| f.len() != 2) {
        // Not an edge-manifold closed mesh: per-triangle normals are all we have.
        return;
    }
    let n = triangles.len();
    let mut component = vec![u32::MAX; n];
    let mut stack = Vec::new();
    let mut num_components = 0u32;
    for start in 0..n {
        if component[start] != u32::MAX {
            continue;
        }
        let cid = num_components;
        num_components += 1;
        component[start] = cid;
        stack.push(start);
        let mut members = vec![start];
        while let Some(fi) = stack.pop() {
            let t = triangles[fi];
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                for &g in &edge_faces[&(a.min(b), a.max(b))] {
                    let g = g as usize;
                    if g == fi || component[g] != u32::MAX {
                        continue;
                    }
                    // Consistent orientation: the neighbour uses the edge as (b, a).
                    let u = triangles[g];
                    let same_direction = (0..3).any(|j| u[j] == a && u[(j + 1) % 3] == b);
                    if same_direction {
                        triangles[g].swap(1, 2);
                    }
                    component[g] = cid;
                    stack.push(g);
                    members.push(g);
                }
            }
        }
        let vote: f64 = members
            .iter()
            .map(|&fi| {
                triangle_normal(positions, triangles[fi])
                    .dot(normals[fi])
                    .signum()
                    * triangle_normal(positions, triangles[fi]).length()
            })
            .sum();
        if vote < 0.0 {
            for &fi in &members {
                triangles[fi].swap(1, 2);
            }
        }
    }
}

/// Fill the mesh-derived fields of a report (counts, quality, topology).
pub fn describe_mesh(mesh: &TriMesh, report: &mut Report) {
    report.vertices = mesh.positions.len();
    report.faces = mesh.triangles.len();
    let mut min_angle = f64::INFINITY;
    let mut max_ratio: f64 = 0.0;
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        min_angle = min_angle.min(min_angle_deg(a, b, c));
        max_ratio = max_ratio.max(radius_edge_ratio(a, b, c));
    }
    report.min_angle_deg = if mesh.triangles.is_empty() {
        0.0
    } else {
        min_angle
    };
    report.max_radius_edge = max_ratio;
    let topo = mesh.topology();
    report.closed = topo.closed;
    report.manifold = topo.edge_manifold && topo.vertex_manifold;
    report.components = topo.components;
    report.genus = topo.genus;
}
