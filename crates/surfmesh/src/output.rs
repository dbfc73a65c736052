//! Turning the restricted facets into an oriented output mesh and its report.

use glam::DVec3;
use mesh::{EdgeTable, TriMesh};
use oracle::Surface;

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
    // An edge-manifold closed mesh has every edge exactly twice.
    let edges = EdgeTable::new(positions.len(), triangles);
    let paired = (0..edges.len() as u32).all(|e| edges.uses(e).len() == 2)
        && (0..triangles.len()).all(|f| !edges.face_edges(f).contains(&mesh::edges::NONE));
    if !paired {
        // Not an edge-manifold closed mesh: per-triangle normals are all we have.
        return;
    }
    // The face across each (face, local edge k).
    let mut across = edges.face_neighbors();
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

/// Fill the mesh-derived fields of a report (counts, quality, topology), computed once
/// ([`TriMesh::summary`]): the flat fields and [`Report::output`] agree.
pub fn describe_mesh(mesh: &TriMesh, report: &mut Report) {
    let summary = mesh.summary();
    report.vertices = summary.vertices;
    report.faces = summary.faces;
    report.min_angle_deg = summary.quality.min_angle_deg;
    report.max_radius_edge = summary.quality.max_radius_edge_ratio;
    report.closed = summary.topology.closed;
    report.manifold = summary.manifold();
    report.components = summary.topology.components;
    report.genus = summary.topology.genus;
    report.output = summary;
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

    #[test]
    fn the_report_describes_the_mesh_once_and_consistently() {
        let (mut p, mut t) = octahedron();
        t = subdivide(&mut p, &t);
        let mesh = TriMesh::new(p, t);
        let mut report = Report::default();
        describe_mesh(&mesh, &mut report);
        assert_eq!(report.output, mesh.summary());
        assert_eq!((report.vertices, report.faces), (18, 32));
        assert!(report.closed && report.manifold);
        assert_eq!((report.genus, report.components), (Some(0), 1));
        assert_eq!(report.min_angle_deg, report.output.quality.min_angle_deg);
        assert_eq!(
            report.max_radius_edge,
            report.output.quality.max_radius_edge_ratio
        );
        assert!(report.min_angle_deg > 0.0 && report.min_angle_deg <= 60.0);
    }
}
