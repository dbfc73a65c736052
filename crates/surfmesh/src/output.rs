//! Turning the restricted facets into an oriented output mesh and its report.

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
    // Output index of each triangulation vertex (ids are dense and never reused).
    let mut index: Vec<u32> = Vec::new();
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut normals = Vec::new();
    for (_, f) in rd.facets() {
        let mut tri = [0u32; 3];
        for (k, v) in f.vertices.iter().enumerate() {
            if v.index() >= index.len() {
                index.resize(v.index() + 1, u32::MAX);
            }
            if index[v.index()] == u32::MAX {
                index[v.index()] = positions.len() as u32;
                positions.push(dt.point(*v));
            }
            tri[k] = index[v.index()];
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
    // Each undirected edge with its faces: sort (edge, face) pairs, then an
    // edge-manifold closed mesh has every edge exactly twice.
    let mut edges: Vec<((u32, u32), u32)> = Vec::with_capacity(3 * triangles.len());
    for (fi, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push(((a.min(b), a.max(b)), fi as u32));
        }
    }
    edges.sort_unstable();
    let paired = edges.chunks(2).all(|c| c.len() == 2 && c[0].0 == c[1].0)
        && edges.windows(3).all(|w| w[0].0 != w[2].0);
    if !paired {
        // Not an edge-manifold closed mesh: per-triangle normals are all we have.
        return;
    }
    // The face across each (face, local edge k).
    let mut across = vec![[u32::MAX; 3]; triangles.len()];
    for c in edges.chunks(2) {
        let (f, g) = (c[0].1, c[1].1);
        let (a, b) = c[0].0;
        for (x, y) in [(f, g), (g, f)] {
            let t = triangles[x as usize];
            let k = (0..3)
                .find(|&k| {
                    let (p, q) = (t[k], t[(k + 1) % 3]);
                    (p.min(q), p.max(q)) == (a, b)
                })
                .expect("the edge belongs to the face");
            across[x as usize][k] = y;
        }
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
                let g = across[fi][k] as usize;
                if g == fi || component[g] != u32::MAX {
                    continue;
                }
                // Consistent orientation: the neighbour uses the edge as (b, a).
                let u = triangles[g];
                let same_direction = (0..3).any(|j| u[j] == a && u[(j + 1) % 3] == b);
                if same_direction {
                    // [p, q, r] -> [p, r, q]: edges (p,q),(q,r),(r,p) become
                    // (p,r),(r,q),(q,p), so the local edge slots 0 and 2 trade.
                    triangles[g].swap(1, 2);
                    across[g].swap(0, 2);
                }
                component[g] = cid;
                stack.push(g);
                members.push(g);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// An octahedron with outward faces.
    fn octahedron() -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let p = vec![
            DVec3::X,
            -DVec3::X,
            DVec3::Y,
            -DVec3::Y,
            DVec3::Z,
            -DVec3::Z,
        ];
        let t = vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        (p, t)
    }

    /// Split every triangle into four, projecting new vertices to the sphere.
    fn subdivide(p: &mut Vec<DVec3>, t: &[[u32; 3]]) -> Vec<[u32; 3]> {
        let mut mid = std::collections::HashMap::new();
        let mut m = |a: u32, b: u32, p: &mut Vec<DVec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                p.push((0.5 * (p[a as usize] + p[b as usize])).normalize());
                (p.len() - 1) as u32
            })
        };
        let mut out = Vec::new();
        for &[a, b, c] in t {
            let (ab, bc, ca) = (m(a, b, p), m(b, c, p), m(c, a, p));
            out.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        out
    }

    #[test]
    fn orientation_is_made_consistent_and_outward_despite_flips_and_a_wrong_normal() {
        let (mut p, mut t) = octahedron();
        for _ in 0..3 {
            t = subdivide(&mut p, &t);
        }
        // Outward reference normals, some of them wrong (as coarse balls can give).
        let mut normals: Vec<DVec3> = t
            .iter()
            .map(|&f| triangle_normal(&p, f).normalize())
            .collect();
        for f in (0..normals.len()).step_by(17) {
            normals[f] = -normals[f];
        }
        // Flip a scattered third of the faces, so the walk meets flips everywhere.
        for f in (0..t.len()).filter(|f| f % 3 == 1) {
            t[f].swap(1, 2);
        }
        make_orientation_consistent(&p, &mut t, &normals);
        let mesh = TriMesh::new(p, t);
        mesh.validate().expect("consistent and outward");
    }
}
