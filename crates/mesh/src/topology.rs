//! [`TopologyReport`]: counts, manifoldness, orientation, components and genus of a
//! [`TriMesh`], and its boundary loops.

use std::collections::HashMap;

use rayon::prelude::*;

use crate::edges::EdgeTable;
use crate::trimesh::TriMesh;
use crate::union_find::UnionFind;

/// Topological summary of a mesh, as returned by [`TriMesh::topology`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TopologyReport {
    /// Number of vertices used by at least one triangle.
    pub vertices: usize,
    /// Number of stored positions no triangle uses.
    pub unused_vertices: usize,
    /// Number of triangles.
    pub faces: usize,
    /// Number of distinct undirected edges.
    pub edges: usize,
    /// Edges used by exactly one triangle.
    pub boundary_edges: usize,
    /// Number of closed loops the boundary edges form.
    pub boundary_loops: usize,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Vertices whose incident triangles form more than one fan (bow-ties).
    pub non_manifold_vertices: usize,
    /// The non-manifold edges (vertex indices, smaller first), at most 100 listed.
    pub non_manifold_edge_list: Vec<[u32; 2]>,
    /// The non-manifold vertices, at most 100 listed.
    pub non_manifold_vertex_list: Vec<u32>,
    /// Interior edges whose two triangles use it in the same direction.
    pub misoriented_edges: usize,
    /// Connected components (triangles connected through shared vertices).
    pub components: usize,
    /// V − E + F over the used vertices.
    pub euler_characteristic: i64,
    /// Total genus (sum over components of (2 − χ_c)/2); `None` unless the mesh is
    /// closed, edge- and vertex-manifold and every component has even Euler characteristic.
    pub genus: Option<i64>,
    /// No boundary edges (and at least one triangle).
    pub closed: bool,
    /// Every edge is used by at most two triangles.
    pub edge_manifold: bool,
    /// Every vertex has one fan of triangles around it.
    pub vertex_manifold: bool,
    /// Every interior edge is used once in each direction (and the mesh is edge-manifold).
    pub consistently_oriented: bool,
    /// Signed enclosed volume (positive for outward-oriented closed meshes).
    pub signed_volume: f64,
    /// `signed_volume > 0`.
    pub outward: bool,
}

const LIST_LIMIT: usize = 100;

impl TriMesh {
    /// Number of fans of triangles around each vertex (0 for unused vertices).
    pub(crate) fn fans_per_vertex(&self) -> Vec<u32> {
        let n = self.positions.len();
        // Vertex → incident faces, in CSR form.
        let mut start = vec![0u32; n + 1];
        let valid = |tri: &[u32; 3]| tri.iter().all(|&i| (i as usize) < n);
        for tri in self.triangles.iter().filter(|t| valid(t)) {
            for &v in tri {
                start[v as usize + 1] += 1;
            }
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut inc = vec![0u32; start[n] as usize];
        for (f, tri) in self.triangles.iter().enumerate() {
            if !valid(tri) {
                continue;
            }
            for &v in tri {
                inc[fill[v as usize] as usize] = f as u32;
                fill[v as usize] += 1;
            }
        }
        // Each vertex on its own (in parallel), with a reused buffer of
        // (other vertex, local face index) pairs: faces sharing an edge (v, u) share u.
        (0..n)
            .into_par_iter()
            .map_init(Vec::new, |local: &mut Vec<(u32, u32)>, v| {
                let faces = &inc[start[v] as usize..start[v + 1] as usize];
                if faces.is_empty() {
                    return 0;
                }
                local.clear();
                for (lf, &f) in faces.iter().enumerate() {
                    for &u in &self.triangles[f as usize] {
                        if u as usize != v {
                            local.push((u, lf as u32));
                        }
                    }
                }
                local.sort_unstable();
                local.dedup();
                let mut uf = UnionFind::new(faces.len());
                for w in local.windows(2) {
                    if w[0].0 == w[1].0 {
                        uf.union(w[0].1, w[1].1);
                    }
                }
                (0..faces.len() as u32)
                    .filter(|&lf| uf.find(lf) == lf)
                    .count() as u32
            })
            .collect()
    }

    /// Topological summary: counts, manifoldness, orientation, components and genus.
    /// Triangles with out-of-range indices are ignored.
    pub fn topology(&self) -> TopologyReport {
        self.topology_and_edges().0
    }

    /// [`TriMesh::topology`] and the mesh's [`EdgeTable`], which it builds (for a caller
    /// that needs both: building it again costs as much).
    pub fn topology_and_edges(&self) -> (TopologyReport, EdgeTable) {
        let n = self.positions.len();
        let valid = |tri: &[u32; 3]| tri.iter().all(|&i| (i as usize) < n);
        let faces = self.triangles.iter().filter(|t| valid(t)).count();
        let mut used = vec![false; n];
        let mut uf = UnionFind::new(n);
        for tri in self.triangles.iter().filter(|t| valid(t)) {
            for &v in tri {
                used[v as usize] = true;
            }
            uf.union(tri[0], tri[1]);
            uf.union(tri[0], tri[2]);
        }
        let vertices = used.iter().filter(|&&u| u).count();

        // The edge table and the fans are independent passes over the faces.
        let (table, fans) = rayon::join(
            || EdgeTable::new(n, &self.triangles),
            || self.fans_per_vertex(),
        );
        let mut boundary_edges = 0;
        let mut non_manifold_edges = 0;
        let mut misoriented_edges = 0;
        let mut non_manifold_edge_list = Vec::new();
        for e in 0..table.len() as u32 {
            match table.directions(e) {
                (f, b) if f + b == 1 => boundary_edges += 1,
                (f, b) if f + b == 2 => {
                    if f != 1 {
                        misoriented_edges += 1;
                    }
                }
                _ => {
                    non_manifold_edges += 1;
                    if non_manifold_edge_list.len() < LIST_LIMIT {
                        non_manifold_edge_list.push(table.edge(e));
                    }
                }
            }
        }
        let mut non_manifold_vertices = 0;
        let mut non_manifold_vertex_list = Vec::new();
        for (v, &c) in fans.iter().enumerate() {
            if c > 1 {
                non_manifold_vertices += 1;
                if non_manifold_vertex_list.len() < LIST_LIMIT {
                    non_manifold_vertex_list.push(v as u32);
                }
            }
        }

        // Per-component V, E, F (component = root of the vertex union–find).
        let mut comp_index: Vec<u32> = vec![u32::MAX; n];
        let mut comp_vef: Vec<[i64; 3]> = Vec::new();
        let mut comp_of = |uf: &mut UnionFind, v: u32, comp_vef: &mut Vec<[i64; 3]>| {
            let r = uf.find(v) as usize;
            if comp_index[r] == u32::MAX {
                comp_index[r] = comp_vef.len() as u32;
                comp_vef.push([0; 3]);
            }
            comp_index[r] as usize
        };
        for (v, _) in used.iter().enumerate().filter(|(_, &u)| u) {
            {
                let c = comp_of(&mut uf, v as u32, &mut comp_vef);
                comp_vef[c][0] += 1;
            }
        }
        for &[v, _] in table.edges() {
            let c = comp_of(&mut uf, v, &mut comp_vef);
            comp_vef[c][1] += 1;
        }
        for tri in self.triangles.iter().filter(|t| valid(t)) {
            let c = comp_of(&mut uf, tri[0], &mut comp_vef);
            comp_vef[c][2] += 1;
        }
        let components = comp_vef.len();
        let euler_characteristic = vertices as i64 - table.len() as i64 + faces as i64;

        let closed = faces > 0 && boundary_edges == 0;
        let edge_manifold = non_manifold_edges == 0;
        let vertex_manifold = non_manifold_vertices == 0;
        let genus = if closed && edge_manifold && vertex_manifold {
            let mut total = 0i64;
            let mut ok = true;
            for &[v, e, f] in &comp_vef {
                let twice = 2 - (v - e + f);
                if twice < 0 || twice % 2 != 0 {
                    ok = false;
                }
                total += twice / 2;
            }
            ok.then_some(total)
        } else {
            None
        };
        let signed_volume = self.signed_volume();
        let boundary_loops = if boundary_edges > 0 {
            boundary_loops_of(&table).len()
        } else {
            0
        };
        let report = TopologyReport {
            vertices,
            unused_vertices: n - vertices,
            faces,
            edges: table.len(),
            boundary_edges,
            boundary_loops,
            non_manifold_edges,
            non_manifold_vertices,
            non_manifold_edge_list,
            non_manifold_vertex_list,
            misoriented_edges,
            components,
            euler_characteristic,
            genus,
            closed,
            edge_manifold,
            vertex_manifold,
            consistently_oriented: edge_manifold && misoriented_edges == 0,
            signed_volume,
            outward: signed_volume > 0.0,
        };
        (report, table)
    }

    /// The closed loops formed by boundary edges (edges of exactly one triangle), each as
    /// its vertex sequence (first vertex not repeated at the end), in the direction the
    /// triangles traverse their first edge. At a vertex where several loops touch, the
    /// split into loops is arbitrary but every boundary edge lies in exactly one loop.
    pub fn boundary_loops(&self) -> Vec<Vec<u32>> {
        boundary_loops_of(&EdgeTable::new(self.positions.len(), &self.triangles))
    }
}

/// [`TriMesh::boundary_loops`] from the mesh's edge table.
fn boundary_loops_of(table: &EdgeTable) -> Vec<Vec<u32>> {
    // Directed boundary edges, as their triangle traverses them.
    let mut bedges: Vec<[u32; 2]> = Vec::new();
    for e in 0..table.len() as u32 {
        if let [u] = table.uses(e) {
            let [lo, hi] = table.edge(e);
            bedges.push(if u.forward { [lo, hi] } else { [hi, lo] });
        }
    }
    // Vertex → incident boundary edges (undirected tracing so that misoriented
    // meshes still get their loops).
    let mut incident: HashMap<u32, Vec<usize>> = HashMap::new();
    for (i, e) in bedges.iter().enumerate() {
        incident.entry(e[0]).or_default().push(i);
        incident.entry(e[1]).or_default().push(i);
    }
    let mut done = vec![false; bedges.len()];
    let mut loops = Vec::new();
    for start in 0..bedges.len() {
        if done[start] {
            continue;
        }
        done[start] = true;
        let first = bedges[start][0];
        let mut lp = vec![first];
        let mut cur = bedges[start][1];
        while cur != first {
            lp.push(cur);
            // Prefer an edge leaving `cur` in its own direction, else any unused one.
            let cand = &incident[&cur];
            let next = cand
                .iter()
                .copied()
                .find(|&e| !done[e] && bedges[e][0] == cur)
                .or_else(|| cand.iter().copied().find(|&e| !done[e]));
            match next {
                Some(e) => {
                    done[e] = true;
                    cur = if bedges[e][0] == cur {
                        bedges[e][1]
                    } else {
                        bedges[e][0]
                    };
                }
                // Cannot happen for a set of edges where every vertex has even degree;
                // a dangling chain (odd degree after a non-manifold edge) ends here.
                None => break,
            }
        }
        loops.push(lp);
    }
    loops
}
