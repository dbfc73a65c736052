//! [`TriMesh`], the indexed triangle mesh every surfmesh crate shares, with its
//! clean-up operations (welding, degenerate/duplicate face removal) and its
//! diagnostics (topology, quality, validation).
//!
//! ```
//! use glam::DVec3;
//! use oracle::trimesh::TriMesh;
//!
//! // A tetrahedron, outward oriented.
//! let mesh = TriMesh::new(
//!     vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
//!     vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
//! );
//! let topo = mesh.topology();
//! assert!(topo.closed && topo.edge_manifold && topo.vertex_manifold);
//! assert_eq!(topo.genus, Some(0));
//! assert!(mesh.validate().is_ok());
//! ```

use std::collections::HashMap;

use glam::DVec3;
use thiserror::Error;

use crate::surface::Aabb;

/// An indexed triangle mesh: positions and triangles as index triples into them.
///
/// Triangles are counter-clockwise seen from outside (right-hand rule gives the
/// outward normal) in a valid output mesh; input meshes may violate anything, which
/// [`TriMesh::check_indices`], [`TriMesh::topology`] and [`TriMesh::validate`] report.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

/// A defect that makes a mesh unusable or not a valid closed, oriented 2-manifold.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum MeshDefect {
    /// A triangle refers to a vertex that does not exist.
    #[error("face {face} corner {corner} refers to vertex {index}, but the mesh has {num_vertices} vertices")]
    IndexOutOfRange {
        /// Index of the triangle.
        face: usize,
        /// Corner (0..3) of the triangle.
        corner: usize,
        /// The offending vertex index.
        index: u32,
        /// Number of vertices of the mesh.
        num_vertices: usize,
    },
    /// A vertex position has a NaN or infinite coordinate.
    #[error("vertex {vertex} has a non-finite position {position:?}")]
    NonFinitePosition {
        /// Index of the vertex.
        vertex: usize,
        /// Its position.
        position: DVec3,
    },
    /// The mesh has no triangles.
    #[error("the mesh has no triangles")]
    Empty,
    /// The mesh has boundary edges (edges used by one triangle only).
    #[error("the mesh is open: {boundary_edges} boundary edges in {boundary_loops} loops, e.g. edge {example:?}")]
    Open {
        /// Number of boundary edges.
        boundary_edges: usize,
        /// Number of boundary loops.
        boundary_loops: usize,
        /// One boundary edge (vertex indices).
        example: [u32; 2],
    },
    /// An edge is shared by more than two triangles.
    #[error("edge {edge:?} is shared by {faces} faces ({count} non-manifold edges in total)")]
    NonManifoldEdge {
        /// The edge (vertex indices, smaller first).
        edge: [u32; 2],
        /// Number of triangles using it.
        faces: usize,
        /// Number of non-manifold edges in the mesh.
        count: usize,
    },
    /// The triangles around a vertex form more than one fan (a bow-tie / pinch vertex).
    #[error("vertex {vertex} is non-manifold: its faces form {fans} fans ({count} such vertices in total)")]
    NonManifoldVertex {
        /// The vertex.
        vertex: u32,
        /// Number of separate fans around it.
        fans: usize,
        /// Number of non-manifold vertices in the mesh.
        count: usize,
    },
    /// An interior edge is used twice in the same direction (neighbouring faces disagree on orientation).
    #[error("faces disagree on orientation across edge {edge:?} ({count} such edges in total)")]
    InconsistentOrientation {
        /// The edge (vertex indices, smaller first).
        edge: [u32; 2],
        /// Number of inconsistently oriented edges.
        count: usize,
    },
    /// The mesh is consistently oriented but its normals point inward (negative signed volume).
    #[error("the mesh is oriented inward (signed volume {signed_volume})")]
    InwardOriented {
        /// The signed volume, which is not positive.
        signed_volume: f64,
    },
}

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

/// Triangle shape statistics, as returned by [`TriMesh::quality`].
///
/// All values are 0 for a mesh without triangles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QualityReport {
    /// Smallest triangle angle, degrees.
    pub min_angle_deg: f64,
    /// Mean of all triangle angles (always 60 for non-degenerate meshes), degrees.
    pub mean_angle_deg: f64,
    /// Largest triangle angle, degrees.
    pub max_angle_deg: f64,
    /// Largest circumradius / shortest-edge ratio (equilateral: 1/√3; ∞ for degenerate triangles).
    pub max_radius_edge_ratio: f64,
    /// Share of triangles whose smallest angle is below 30 degrees.
    pub share_below_30: f64,
}

/// A minimal union–find (path halving, union by size).
#[derive(Clone, Debug)]
pub(crate) struct UnionFind {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl UnionFind {
    pub(crate) fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
            size: vec![1; n],
        }
    }

    pub(crate) fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let p = self.parent[x as usize];
            self.parent[x as usize] = self.parent[p as usize];
            x = self.parent[x as usize];
        }
        x
    }

    pub(crate) fn union(&mut self, a: u32, b: u32) {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return;
        }
        if self.size[a as usize] < self.size[b as usize] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b as usize] = a;
        self.size[a as usize] += self.size[b as usize];
    }
}

/// One directed use of an undirected edge, for sorting.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct EdgeUse {
    lo: u32,
    hi: u32,
    /// true when the face traverses the edge lo → hi.
    forward: bool,
    face: u32,
}

/// An undirected edge with its uses.
struct EdgeGroup {
    edge: [u32; 2],
    forward: u32,
    backward: u32,
}

const LIST_LIMIT: usize = 100;

impl TriMesh {
    /// A mesh from positions and triangles (no checks; see [`TriMesh::check_indices`]).
    pub fn new(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Self {
        TriMesh {
            positions,
            triangles,
        }
    }

    /// Number of vertices (stored positions).
    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// The three corner positions of triangle `f` (indices must be valid).
    pub fn triangle_positions(&self, f: usize) -> [DVec3; 3] {
        let [a, b, c] = self.triangles[f];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Checks that every index is in range and every coordinate finite.
    ///
    /// # Errors
    /// The first [`MeshDefect::NonFinitePosition`] or [`MeshDefect::IndexOutOfRange`] found.
    pub fn check_indices(&self) -> Result<(), MeshDefect> {
        for (vertex, &position) in self.positions.iter().enumerate() {
            if !position.is_finite() {
                return Err(MeshDefect::NonFinitePosition { vertex, position });
            }
        }
        let n = self.positions.len();
        for (face, tri) in self.triangles.iter().enumerate() {
            for (corner, &index) in tri.iter().enumerate() {
                if index as usize >= n {
                    return Err(MeshDefect::IndexOutOfRange {
                        face,
                        corner,
                        index,
                        num_vertices: n,
                    });
                }
            }
        }
        Ok(())
    }

    /// Welds vertices with bitwise-identical positions (−0.0 and 0.0 count as equal) and
    /// drops vertices no triangle uses. Triangles with out-of-range indices are dropped.
    /// Vertex order follows the first occurrence in `positions`; triangle order is kept.
    pub fn merge_duplicate_positions(&self) -> TriMesh {
        self.merge_duplicate_positions_with_map().0
    }

    /// [`TriMesh::merge_duplicate_positions`], also returning for each old vertex its new
    /// index (`None` for dropped vertices).
    pub fn merge_duplicate_positions_with_map(&self) -> (TriMesh, Vec<Option<u32>>) {
        let n = self.positions.len();
        let mut used = vec![false; n];
        let mut triangles = Vec::with_capacity(self.triangles.len());
        for tri in &self.triangles {
            if tri.iter().all(|&i| (i as usize) < n) {
                for &i in tri {
                    used[i as usize] = true;
                }
                triangles.push(*tri);
            }
        }
        let key = |p: DVec3| {
            // Adding 0.0 maps -0.0 to +0.0 so both weld.
            [
                (p.x + 0.0).to_bits(),
                (p.y + 0.0).to_bits(),
                (p.z + 0.0).to_bits(),
            ]
        };
        let mut by_pos: HashMap<[u64; 3], u32> = HashMap::with_capacity(n);
        let mut map = vec![None; n];
        let mut positions = Vec::new();
        for (i, &p) in self.positions.iter().enumerate() {
            if !used[i] {
                continue;
            }
            let id = *by_pos.entry(key(p)).or_insert_with(|| {
                positions.push(p);
                (positions.len() - 1) as u32
            });
            map[i] = Some(id);
        }
        for tri in &mut triangles {
            for i in tri.iter_mut() {
                // Every index of a kept triangle is used, hence mapped.
                *i = map[*i as usize].unwrap_or(0);
            }
        }
        (
            TriMesh {
                positions,
                triangles,
            },
            map,
        )
    }

    /// Removes degenerate triangles (a repeated index, an out-of-range index, or a cross
    /// product that is exactly zero in f64) and duplicate triangles (same vertex set,
    /// whatever the rotation or orientation; the first one is kept).
    /// Returns `(degenerate_removed, duplicates_removed)`.
    pub fn remove_degenerate_and_duplicate_faces(&mut self) -> (usize, usize) {
        let n = self.positions.len();
        let mut seen: HashMap<[u32; 3], ()> = HashMap::with_capacity(self.triangles.len());
        let (mut degenerate, mut duplicate) = (0, 0);
        let positions = &self.positions;
        self.triangles.retain(|&[a, b, c]| {
            if a == b || b == c || a == c || [a, b, c].iter().any(|&i| i as usize >= n) {
                degenerate += 1;
                return false;
            }
            let (pa, pb, pc) = (
                positions[a as usize],
                positions[b as usize],
                positions[c as usize],
            );
            if (pb - pa).cross(pc - pa) == DVec3::ZERO {
                degenerate += 1;
                return false;
            }
            let mut key = [a, b, c];
            key.sort_unstable();
            if seen.insert(key, ()).is_some() {
                duplicate += 1;
                return false;
            }
            true
        });
        (degenerate, duplicate)
    }

    /// Sorted edge uses grouped into undirected edges (only triangles with valid indices).
    fn edge_groups(&self) -> (Vec<EdgeUse>, Vec<(EdgeGroup, std::ops::Range<usize>)>) {
        let n = self.positions.len();
        let mut uses = Vec::with_capacity(self.triangles.len() * 3);
        for (f, tri) in self.triangles.iter().enumerate() {
            if tri.iter().any(|&i| i as usize >= n) {
                continue;
            }
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                if a == b {
                    continue;
                }
                uses.push(EdgeUse {
                    lo: a.min(b),
                    hi: a.max(b),
                    forward: a < b,
                    face: f as u32,
                });
            }
        }
        uses.sort_unstable();
        let mut groups = Vec::new();
        let mut i = 0;
        while i < uses.len() {
            let mut j = i;
            let (mut fw, mut bw) = (0, 0);
            while j < uses.len() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi {
                if uses[j].forward {
                    fw += 1;
                } else {
                    bw += 1;
                }
                j += 1;
            }
            groups.push((
                EdgeGroup {
                    edge: [uses[i].lo, uses[i].hi],
                    forward: fw,
                    backward: bw,
                },
                i..j,
            ));
            i = j;
        }
        (uses, groups)
    }

    /// Number of fans of triangles around each vertex (0 for unused vertices).
    fn fans_per_vertex(&self) -> Vec<u32> {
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
        let mut fans = vec![0u32; n];
        let mut local: Vec<(u32, u32)> = Vec::new();
        for v in 0..n {
            let faces = &inc[start[v] as usize..start[v + 1] as usize];
            if faces.is_empty() {
                continue;
            }
            // (other vertex, local face index) pairs; faces sharing an edge (v, u) share u.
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
            let mut count = 0;
            for lf in 0..faces.len() as u32 {
                if uf.find(lf) == lf {
                    count += 1;
                }
            }
            fans[v] = count;
        }
        fans
    }

    /// Topological summary: counts, manifoldness, orientation, components and genus.
    /// Triangles with out-of-range indices are ignored.
    pub fn topology(&self) -> TopologyReport {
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

        let (_, groups) = self.edge_groups();
        let mut boundary_edges = 0;
        let mut non_manifold_edges = 0;
        let mut misoriented_edges = 0;
        let mut non_manifold_edge_list = Vec::new();
        for (g, _) in &groups {
            match g.forward + g.backward {
                1 => boundary_edges += 1,
                2 => {
                    if g.forward != 1 {
                        misoriented_edges += 1;
                    }
                }
                _ => {
                    non_manifold_edges += 1;
                    if non_manifold_edge_list.len() < LIST_LIMIT {
                        non_manifold_edge_list.push(g.edge);
                    }
                }
            }
        }
        let fans = self.fans_per_vertex();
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
        let mut comp_index: HashMap<u32, usize> = HashMap::new();
        let mut comp_vef: Vec<[i64; 3]> = Vec::new();
        let mut comp_of = |uf: &mut UnionFind, v: u32, comp_vef: &mut Vec<[i64; 3]>| {
            let r = uf.find(v);
            *comp_index.entry(r).or_insert_with(|| {
                comp_vef.push([0; 3]);
                comp_vef.len() - 1
            })
        };
        for (v, _) in used.iter().enumerate().filter(|(_, &u)| u) {
            {
                let c = comp_of(&mut uf, v as u32, &mut comp_vef);
                comp_vef[c][0] += 1;
            }
        }
        for (g, _) in &groups {
            let c = comp_of(&mut uf, g.edge[0], &mut comp_vef);
            comp_vef[c][1] += 1;
        }
        for tri in self.triangles.iter().filter(|t| valid(t)) {
            let c = comp_of(&mut uf, tri[0], &mut comp_vef);
            comp_vef[c][2] += 1;
        }
        let components = comp_vef.len();
        let euler_characteristic = vertices as i64 - groups.len() as i64 + faces as i64;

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
            self.boundary_loops().len()
        } else {
            0
        };
        TopologyReport {
            vertices,
            unused_vertices: n - vertices,
            faces,
            edges: groups.len(),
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
        }
    }

    /// The closed loops formed by boundary edges (edges of exactly one triangle), each as
    /// its vertex sequence (first vertex not repeated at the end), in the direction the
    /// triangles traverse their first edge. At a vertex where several loops touch, the
    /// split into loops is arbitrary but every boundary edge lies in exactly one loop.
    pub fn boundary_loops(&self) -> Vec<Vec<u32>> {
        let (uses, groups) = self.edge_groups();
        // Directed boundary edges, as their triangle traverses them.
        let mut bedges: Vec<[u32; 2]> = Vec::new();
        for (g, range) in &groups {
            if g.forward + g.backward == 1 {
                let u = uses[range.start];
                bedges.push(if u.forward {
                    [u.lo, u.hi]
                } else {
                    [u.hi, u.lo]
                });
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

    /// Triangle shape statistics (angles and radius–edge ratios).
    /// Triangles with out-of-range indices are ignored.
    pub fn quality(&self) -> QualityReport {
        let n = self.positions.len();
        let mut min_a = f64::INFINITY;
        let mut max_a = 0.0f64;
        let mut sum_a = 0.0;
        let mut count = 0usize;
        let mut below = 0usize;
        let mut max_re = 0.0f64;
        for tri in &self.triangles {
            if tri.iter().any(|&i| i as usize >= n) {
                continue;
            }
            let p = [
                self.positions[tri[0] as usize],
                self.positions[tri[1] as usize],
                self.positions[tri[2] as usize],
            ];
            let angles = triangle_angles(p);
            let tmin = angles.iter().copied().fold(f64::INFINITY, f64::min);
            for a in angles {
                min_a = min_a.min(a);
                max_a = max_a.max(a);
                sum_a += a;
            }
            if tmin < 30.0 {
                below += 1;
            }
            max_re = max_re.max(radius_edge_ratio(p));
            count += 1;
        }
        if count == 0 {
            return QualityReport::default();
        }
        QualityReport {
            min_angle_deg: min_a,
            mean_angle_deg: sum_a / (3 * count) as f64,
            max_angle_deg: max_a,
            max_radius_edge_ratio: max_re,
            share_below_30: below as f64 / count as f64,
        }
    }

    /// Checks that the mesh is a closed, edge- and vertex-manifold, consistently and
    /// outward oriented surface with valid indices and finite positions.
    ///
    /// # Errors
    /// The first defect found, in the order: indices/positions, empty, open,
    /// non-manifold edge, non-manifold vertex, inconsistent orientation, inward orientation.
    pub fn validate(&self) -> Result<(), MeshDefect> {
        self.check_indices()?;
        if self.triangles.is_empty() {
            return Err(MeshDefect::Empty);
        }
        let topo = self.topology();
        if !topo.closed {
            let (_, groups) = self.edge_groups();
            let example = groups
                .iter()
                .find(|(g, _)| g.forward + g.backward == 1)
                .map(|(g, _)| g.edge)
                .unwrap_or([0, 0]);
            return Err(MeshDefect::Open {
                boundary_edges: topo.boundary_edges,
                boundary_loops: topo.boundary_loops,
                example,
            });
        }
        if !topo.edge_manifold {
            let (_, groups) = self.edge_groups();
            let (edge, faces) = groups
                .iter()
                .find(|(g, _)| g.forward + g.backward > 2)
                .map(|(g, _)| (g.edge, (g.forward + g.backward) as usize))
                .unwrap_or(([0, 0], 0));
            return Err(MeshDefect::NonManifoldEdge {
                edge,
                faces,
                count: topo.non_manifold_edges,
            });
        }
        if !topo.vertex_manifold {
            let vertex = topo.non_manifold_vertex_list[0];
            let fans = self.fans_per_vertex()[vertex as usize] as usize;
            return Err(MeshDefect::NonManifoldVertex {
                vertex,
                fans,
                count: topo.non_manifold_vertices,
            });
        }
        if !topo.consistently_oriented {
            let (_, groups) = self.edge_groups();
            let edge = groups
                .iter()
                .find(|(g, _)| g.forward + g.backward == 2 && g.forward != 1)
                .map(|(g, _)| g.edge)
                .unwrap_or([0, 0]);
            return Err(MeshDefect::InconsistentOrientation {
                edge,
                count: topo.misoriented_edges,
            });
        }
        if !topo.outward {
            return Err(MeshDefect::InwardOriented {
                signed_volume: topo.signed_volume,
            });
        }
        Ok(())
    }

    /// Unit normal of each triangle (right-hand rule); zero for degenerate triangles
    /// and triangles with out-of-range indices.
    pub fn face_normals(&self) -> Vec<DVec3> {
        let n = self.positions.len();
        self.triangles
            .iter()
            .map(|tri| {
                if tri.iter().any(|&i| i as usize >= n) {
                    return DVec3::ZERO;
                }
                let [a, b, c] = tri.map(|i| self.positions[i as usize]);
                (b - a).cross(c - a).normalize_or_zero()
            })
            .collect()
    }

    /// Angle-weighted vertex normals (each face normal weighted by the face's angle at the
    /// vertex), normalised; zero for vertices no non-degenerate triangle uses.
    pub fn vertex_normals(&self) -> Vec<DVec3> {
        let n = self.positions.len();
        let mut normals = vec![DVec3::ZERO; n];
        let face_normals = self.face_normals();
        for (tri, &fnrm) in self.triangles.iter().zip(&face_normals) {
            if fnrm == DVec3::ZERO {
                continue;
            }
            let p = tri.map(|i| self.positions[i as usize]);
            for k in 0..3 {
                let e1 = p[(k + 1) % 3] - p[k];
                let e2 = p[(k + 2) % 3] - p[k];
                let angle = e1.cross(e2).length().atan2(e1.dot(e2));
                normals[tri[k] as usize] += angle * fnrm;
            }
        }
        for nrm in &mut normals {
            *nrm = nrm.normalize_or_zero();
        }
        normals
    }

    /// Signed enclosed volume: Σ a·(b×c)/6 over triangles (positive when a closed mesh is
    /// outward oriented). Triangles with out-of-range indices are ignored.
    pub fn signed_volume(&self) -> f64 {
        let n = self.positions.len();
        // Relative to a point near the mesh, so that far-away meshes keep their precision.
        let origin = self.positions.first().copied().unwrap_or(DVec3::ZERO);
        let mut vol = 0.0;
        for tri in &self.triangles {
            if tri.iter().any(|&i| i as usize >= n) {
                continue;
            }
            let [a, b, c] = tri.map(|i| self.positions[i as usize] - origin);
            vol += a.dot(b.cross(c));
        }
        vol / 6.0
    }

    /// Bounding box of all positions (a degenerate box at the origin for an empty mesh).
    pub fn bbox(&self) -> Aabb {
        Aabb::from_points(self.positions.iter().copied())
            .unwrap_or_else(|| Aabb::new(DVec3::ZERO, DVec3::ZERO))
    }
}

/// The three angles of a triangle, degrees (robust `atan2` form; 0/0/180-ish for degenerate ones).
fn triangle_angles(p: [DVec3; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for k in 0..3 {
        let e1 = p[(k + 1) % 3] - p[k];
        let e2 = p[(k + 2) % 3] - p[k];
        out[k] = e1.cross(e2).length().atan2(e1.dot(e2)).to_degrees();
    }
    out
}

/// Circumradius / shortest edge; ∞ for degenerate triangles.
fn radius_edge_ratio(p: [DVec3; 3]) -> f64 {
    let a = (p[1] - p[2]).length();
    let b = (p[2] - p[0]).length();
    let c = (p[0] - p[1]).length();
    let twice_area = (p[1] - p[0]).cross(p[2] - p[0]).length();
    let shortest = a.min(b).min(c);
    if twice_area == 0.0 || shortest == 0.0 {
        return f64::INFINITY;
    }
    // R = abc / (4 area) = abc / (2 * twice_area).
    (a * b * c / (2.0 * twice_area)) / shortest
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Orients every triangle of a convex mesh away from the centroid.
    fn orient_convex(positions: &[DVec3], tris: &mut [[u32; 3]]) {
        let c = positions.iter().copied().sum::<DVec3>() / positions.len() as f64;
        for t in tris {
            let [a, b, d] = t.map(|i| positions[i as usize]);
            if (b - a).cross(d - a).dot(a - c) < 0.0 {
                t.swap(1, 2);
            }
        }
    }

    fn cube_at(offset: DVec3) -> TriMesh {
        let positions: Vec<DVec3> = (0..8)
            .map(|i| offset + DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64))
            .collect();
        let mut tris = vec![
            [0, 1, 3],
            [0, 3, 2],
            [4, 5, 7],
            [4, 7, 6],
            [0, 1, 5],
            [0, 5, 4],
            [2, 3, 7],
            [2, 7, 6],
            [0, 2, 6],
            [0, 6, 4],
            [1, 3, 7],
            [1, 7, 5],
        ];
        orient_convex(&positions, &mut tris);
        TriMesh::new(positions, tris)
    }

    fn cube() -> TriMesh {
        cube_at(DVec3::ZERO)
    }

    fn torus_grid(nu: u32, nv: u32) -> TriMesh {
        let (r_big, r_small) = (1.0, 0.35);
        let mut positions = Vec::new();
        for i in 0..nu {
            for j in 0..nv {
                let u = i as f64 / nu as f64 * std::f64::consts::TAU;
                let v = j as f64 / nv as f64 * std::f64::consts::TAU;
                let rho = r_big + r_small * v.cos();
                positions.push(DVec3::new(rho * u.cos(), rho * u.sin(), r_small * v.sin()));
            }
        }
        let id = |i: u32, j: u32| (i % nu) * nv + (j % nv);
        let mut tris = Vec::new();
        for i in 0..nu {
            for j in 0..nv {
                tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        TriMesh::new(positions, tris)
    }

    fn concat(a: &TriMesh, b: &TriMesh) -> TriMesh {
        let off = a.positions.len() as u32;
        let mut m = a.clone();
        m.positions.extend_from_slice(&b.positions);
        m.triangles
            .extend(b.triangles.iter().map(|t| t.map(|i| i + off)));
        m
    }

    #[test]
    fn cube_is_valid_genus0() {
        let m = cube();
        let t = m.topology();
        assert_eq!((t.vertices, t.edges, t.faces), (8, 18, 12));
        assert_eq!(t.euler_characteristic, 2);
        assert_eq!(t.genus, Some(0));
        assert_eq!(t.components, 1);
        assert!(t.closed && t.edge_manifold && t.vertex_manifold && t.consistently_oriented);
        assert!((t.signed_volume - 1.0).abs() < 1e-12);
        assert!(t.outward);
        assert_eq!(m.validate(), Ok(()));
        let b = m.bbox();
        assert_eq!((b.min, b.max), (DVec3::ZERO, DVec3::ONE));
        // Vertex normal at the corner (1,1,1) points along the diagonal.
        let vn = m.vertex_normals()[7];
        assert!((vn - DVec3::ONE.normalize()).length() < 1e-12, "{vn}");
    }

    #[test]
    fn inward_cube_is_rejected() {
        let mut m = cube();
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
        assert!(m.topology().consistently_oriented);
        assert!(matches!(
            m.validate(),
            Err(MeshDefect::InwardOriented { .. })
        ));
    }

    #[test]
    fn torus_grid_has_genus1() {
        let m = torus_grid(24, 12);
        let t = m.topology();
        assert_eq!(t.euler_characteristic, 0);
        assert_eq!(t.genus, Some(1));
        assert!(t.consistently_oriented && t.outward, "{t:?}");
        assert_eq!(m.validate(), Ok(()));
        let q = m.quality();
        assert!(q.min_angle_deg > 0.0 && q.max_angle_deg < 180.0);
        assert!((q.mean_angle_deg - 60.0).abs() < 1e-9);
    }

    #[test]
    fn open_mesh_has_one_loop() {
        let mut m = cube();
        // Drop the two triangles of the z = 1 face (vertices 4..8).
        m.triangles.retain(|t| !t.iter().all(|&i| i >= 4));
        assert_eq!(m.triangles.len(), 10);
        let t = m.topology();
        assert!(!t.closed);
        assert_eq!(t.boundary_edges, 4);
        assert_eq!(t.boundary_loops, 1);
        assert_eq!(t.genus, None);
        let loops = m.boundary_loops();
        assert_eq!(loops.len(), 1);
        let mut l = loops[0].clone();
        l.sort_unstable();
        assert_eq!(l, vec![4, 5, 6, 7]);
        assert!(matches!(
            m.validate(),
            Err(MeshDefect::Open {
                boundary_edges: 4,
                boundary_loops: 1,
                ..
            })
        ));
    }

    #[test]
    fn three_faces_on_one_edge() {
        let positions = vec![
            DVec3::ZERO,
            DVec3::Z,
            DVec3::X,
            DVec3::Y,
            DVec3::new(-1.0, -1.0, 0.0),
        ];
        let m = TriMesh::new(positions, vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]]);
        let t = m.topology();
        assert_eq!(t.non_manifold_edges, 1);
        assert_eq!(t.non_manifold_edge_list, vec![[0, 1]]);
        assert!(!t.edge_manifold && !t.consistently_oriented);
        // The mesh is also open, and validate reports that first.
        assert!(matches!(m.validate(), Err(MeshDefect::Open { .. })));
    }

    #[test]
    fn bow_tie_vertex() {
        // Two tetrahedra touching at one vertex.
        let tet = |o: DVec3| {
            let p = vec![o, o + DVec3::X, o + DVec3::Y, o + DVec3::Z];
            let mut t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
            orient_convex(&p, &mut t);
            TriMesh::new(p, t)
        };
        let a = tet(DVec3::ZERO);
        // The point reflection of `a` through its vertex X meets `a` only at X.
        let mut b = a.clone();
        for p in &mut b.positions {
            *p = 2.0 * DVec3::X - *p;
        }
        for t in &mut b.triangles {
            t.swap(1, 2); // a point reflection flips orientation
        }
        let m = concat(&a, &b);
        let m = m.merge_duplicate_positions();
        assert_eq!(m.positions.len(), 7);
        let t = m.topology();
        assert!(t.closed && t.edge_manifold);
        assert_eq!(t.non_manifold_vertices, 1);
        assert!(!t.vertex_manifold);
        assert_eq!(t.components, 1);
        assert_eq!(t.genus, None);
        assert!(matches!(
            m.validate(),
            Err(MeshDefect::NonManifoldVertex { fans: 2, .. })
        ));
    }

    #[test]
    fn flipped_face_is_detected() {
        let mut m = cube();
        m.triangles[5].swap(0, 1);
        let t = m.topology();
        assert!(t.closed && t.edge_manifold && t.vertex_manifold);
        assert!(!t.consistently_oriented);
        assert_eq!(t.misoriented_edges, 3);
        assert!(matches!(
            m.validate(),
            Err(MeshDefect::InconsistentOrientation { count: 3, .. })
        ));
    }

    #[test]
    fn two_components_sum_genus() {
        let m = concat(&cube(), &cube_at(DVec3::splat(3.0)));
        let t = m.topology();
        assert_eq!(t.components, 2);
        assert_eq!(t.genus, Some(0));
        assert_eq!(t.euler_characteristic, 4);
        let m = concat(&torus_grid(16, 8), &cube_at(DVec3::splat(3.0)));
        let t = m.topology();
        assert_eq!(t.components, 2);
        assert_eq!(t.genus, Some(1));
        assert_eq!(m.validate(), Ok(()));
    }

    #[test]
    fn check_indices_names_the_problem() {
        let mut m = cube();
        m.triangles[3][2] = 8;
        assert_eq!(
            m.check_indices(),
            Err(MeshDefect::IndexOutOfRange {
                face: 3,
                corner: 2,
                index: 8,
                num_vertices: 8
            })
        );
        let mut m = cube();
        m.positions[6].y = f64::NAN;
        assert!(matches!(
            m.check_indices(),
            Err(MeshDefect::NonFinitePosition { vertex: 6, .. })
        ));
        assert!(cube().check_indices().is_ok());
    }

    #[test]
    fn welding_a_soup() {
        let c = cube();
        let mut soup = TriMesh::default();
        for t in &c.triangles {
            let base = soup.positions.len() as u32;
            for &i in t {
                soup.positions.push(c.positions[i as usize]);
            }
            soup.triangles.push([base, base + 1, base + 2]);
        }
        // An unused vertex and a -0.0 coordinate must not survive as separate vertices.
        soup.positions.push(DVec3::splat(9.0));
        soup.positions[0] = DVec3::new(-0.0, soup.positions[0].y, soup.positions[0].z);
        assert!(!soup.topology().closed);
        let m = soup.merge_duplicate_positions();
        assert_eq!(m.positions.len(), 8);
        assert_eq!(m.triangles.len(), 12);
        assert_eq!(m.validate(), Ok(()));
    }

    #[test]
    fn degenerate_and_duplicate_faces() {
        let mut m = cube();
        m.positions.push(DVec3::new(0.5, 0.0, 0.0)); // on edge 0-1
        let t0 = m.triangles[0];
        m.triangles.push([t0[1], t0[2], t0[0]]); // rotation
        m.triangles.push([t0[0], t0[2], t0[1]]); // flipped
        m.triangles.push([0, 0, 3]); // repeated index
        m.triangles.push([0, 1, 8]); // collinear
        assert_eq!(m.remove_degenerate_and_duplicate_faces(), (2, 2));
        assert_eq!(m.triangles, cube().triangles);
    }

    #[test]
    fn quality_of_equilateral_and_right_triangles() {
        let h = 3f64.sqrt() / 2.0;
        let m = TriMesh::new(
            vec![DVec3::ZERO, DVec3::X, DVec3::new(0.5, h, 0.0)],
            vec![[0, 1, 2]],
        );
        let q = m.quality();
        assert!((q.min_angle_deg - 60.0).abs() < 1e-9);
        assert!((q.max_angle_deg - 60.0).abs() < 1e-9);
        assert!((q.max_radius_edge_ratio - 1.0 / 3f64.sqrt()).abs() < 1e-12);
        assert_eq!(q.share_below_30, 0.0);
        let m = TriMesh::new(
            vec![
                DVec3::ZERO,
                DVec3::new(4.0, 0.0, 0.0),
                DVec3::new(0.0, 1.0, 0.0),
            ],
            vec![[0, 1, 2]],
        );
        let q = m.quality();
        assert!((q.max_angle_deg - 90.0).abs() < 1e-9);
        assert!((q.min_angle_deg - 0.25f64.atan().to_degrees()).abs() < 1e-9);
        // Right triangle: R = hypotenuse / 2.
        assert!((q.max_radius_edge_ratio - 17f64.sqrt() / 2.0).abs() < 1e-12);
        assert_eq!(q.share_below_30, 1.0);
        let n = m.face_normals();
        assert!((n[0] - DVec3::Z).length() < 1e-15);
    }
}
