//! [`EdgeTable`]: the undirected edges of a triangle set and the faces using each.
//!
//! Topology reports, a surface's face neighbours, a mesh's edge queries and the
//! output orientation walk all need the same table, so it is built one way, here.

use rayon::prelude::*;

/// Marks "no edge" in [`EdgeTable::face_edges`] and "no face" in
/// [`EdgeTable::face_neighbors`].
pub const NONE: u32 = u32::MAX;

/// One use of an undirected edge by a triangle.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct EdgeUse {
    /// The triangle.
    pub face: u32,
    /// The triangle's local edge: it runs from corner `corner` to corner `corner + 1`.
    pub corner: u8,
    /// Whether the triangle traverses the edge from its smaller to its larger vertex.
    pub forward: bool,
}

/// The undirected edges of a triangle set, each with the triangles that use it.
///
/// Edges are numbered in lexicographic order of their (smaller, larger) vertex
/// pair; the uses of an edge are ordered by face, then corner. Triangles with an
/// out-of-range index and corners whose two vertices coincide are left out.
#[derive(Clone, Debug, Default)]
pub struct EdgeTable {
    /// Edge endpoints, smaller index first.
    edges: Vec<[u32; 2]>,
    /// `uses[starts[e]..starts[e + 1]]` are the uses of edge `e`.
    starts: Vec<u32>,
    uses: Vec<EdgeUse>,
    /// Edge id of each face's local edges (edge k joins corners k and k + 1).
    face_edges: Vec<[u32; 3]>,
}

impl EdgeTable {
    /// The table of `triangles` over `num_vertices` vertices, in `O(V + F)` plus the
    /// sorting of each vertex's few edges.
    pub fn new(num_vertices: usize, triangles: &[[u32; 3]]) -> Self {
        // A counting sort by the smaller vertex, then each vertex's bucket sorted by
        // (larger vertex, face, corner): the lexicographic order a sort of all uses would
        // give, without sorting millions of them at once.
        let corners = || {
            triangles
                .iter()
                .enumerate()
                .filter(|(_, t)| t.iter().all(|&i| (i as usize) < num_vertices))
                .flat_map(|(f, t)| {
                    (0..3).filter_map(move |k| {
                        let (a, b) = (t[k], t[(k + 1) % 3]);
                        (a != b).then_some((a.min(b), a.max(b), f as u32, k as u8))
                    })
                })
        };
        let mut bucket_start = vec![0u32; num_vertices + 1];
        for (lo, ..) in corners() {
            bucket_start[lo as usize + 1] += 1;
        }
        for v in 0..num_vertices {
            bucket_start[v + 1] += bucket_start[v];
        }
        let mut fill = bucket_start.clone();
        let mut keyed = vec![(0u32, 0u32, 0u32, 0u8); bucket_start[num_vertices] as usize];
        for use_ in corners() {
            let slot = &mut fill[use_.0 as usize];
            keyed[*slot as usize] = use_;
            *slot += 1;
        }
        // The buckets (runs of one smaller vertex) are sorted in parallel.
        keyed
            .par_chunk_by_mut(|a, b| a.0 == b.0)
            .for_each(|bucket| bucket.sort_unstable());
        let mut table = EdgeTable {
            edges: Vec::new(),
            starts: Vec::new(),
            uses: Vec::with_capacity(keyed.len()),
            face_edges: vec![[NONE; 3]; triangles.len()],
        };
        for (i, &(lo, hi, f, k)) in keyed.iter().enumerate() {
            if i == 0 || (keyed[i - 1].0, keyed[i - 1].1) != (lo, hi) {
                table.edges.push([lo, hi]);
                table.starts.push(i as u32);
            }
            let e = (table.edges.len() - 1) as u32;
            table.face_edges[f as usize][k as usize] = e;
            table.uses.push(EdgeUse {
                face: f,
                corner: k,
                forward: triangles[f as usize][k as usize] == lo,
            });
        }
        table.starts.push(keyed.len() as u32);
        table
    }

    /// Number of distinct undirected edges.
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether there is no edge.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// The endpoints of edge `e`, smaller index first.
    #[inline]
    pub fn edge(&self, e: u32) -> [u32; 2] {
        self.edges[e as usize]
    }

    /// The endpoints of every edge, indexed by edge id.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// The edges exactly one triangle uses (boundary edges), in edge order.
    pub fn open_edges(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.len() as u32).filter(|&e| self.uses(e).len() == 1)
    }

    /// The uses of edge `e`, by face then corner.
    #[inline]
    pub fn uses(&self, e: u32) -> &[EdgeUse] {
        &self.uses[self.starts[e as usize] as usize..self.starts[e as usize + 1] as usize]
    }

    /// The edge ids of face `f`'s local edges ([`NONE`] where the face was left out).
    #[inline]
    pub fn face_edges(&self, f: usize) -> [u32; 3] {
        self.face_edges[f]
    }

    /// The first two faces using edge `e` (by face index), [`NONE`] where there are fewer.
    #[inline]
    pub fn two_faces(&self, e: u32) -> [u32; 2] {
        let u = self.uses(e);
        [
            u.first().map_or(NONE, |x| x.face),
            u.get(1).map_or(NONE, |x| x.face),
        ]
    }

    /// How many uses of edge `e` traverse it forward (smaller → larger vertex) and
    /// how many backward.
    pub fn directions(&self, e: u32) -> (usize, usize) {
        let u = self.uses(e);
        let forward = u.iter().filter(|x| x.forward).count();
        (forward, u.len() - forward)
    }

    /// For each face and local edge, a face across that edge ([`NONE`] on boundary
    /// edges). The uses of an edge are linked in a ring, so on a manifold edge the
    /// two faces see each other and on a non-manifold edge every face still gets
    /// one neighbour there (the next use by face index, the last wrapping to the first).
    pub fn face_neighbors(&self) -> Vec<[u32; 3]> {
        let mut nb = vec![[NONE; 3]; self.face_edges.len()];
        for e in 0..self.edges.len() as u32 {
            let u = self.uses(e);
            if u.len() < 2 {
                continue;
            }
            for (m, x) in u.iter().enumerate() {
                nb[x.face as usize][x.corner as usize] = u[(m + 1) % u.len()].face;
            }
        }
        nb
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tetrahedron_edges_have_two_opposite_uses() {
        let t = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        let table = EdgeTable::new(4, &t);
        assert_eq!(table.len(), 6);
        assert_eq!(table.edges()[0], [0, 1]);
        for e in 0..6 {
            assert_eq!(table.directions(e), (1, 1));
        }
        let nb = table.face_neighbors();
        // Face 0's edge 0 is (0, 2), shared with face 2.
        assert_eq!(nb[0][0], 2);
        assert_eq!(table.two_faces(table.face_edges(0)[0]), [0, 2]);
    }

    #[test]
    fn boundary_degenerate_and_invalid_faces() {
        let t = [[0, 1, 2], [0, 0, 3], [0, 1, 9]];
        let table = EdgeTable::new(4, &t);
        // Face 0 gives three edges, face 1 gives (0, 3) twice, face 2 is out of range.
        assert_eq!(table.len(), 4);
        assert_eq!(table.face_edges(2), [NONE; 3]);
        assert_eq!(table.face_edges(1)[0], NONE);
        let e03 = table.face_edges(1)[1];
        assert_eq!(table.edge(e03), [0, 3]);
        assert_eq!(table.uses(e03).len(), 2);
        assert_eq!(table.face_neighbors()[0], [NONE; 3]);
    }

    #[test]
    fn non_manifold_edge_links_a_ring() {
        let t = [[0, 1, 2], [1, 0, 3], [0, 1, 4]];
        let table = EdgeTable::new(5, &t);
        let e = table.face_edges(0)[0];
        assert_eq!(table.uses(e).len(), 3);
        assert_eq!(table.directions(e), (2, 1));
        let nb = table.face_neighbors();
        assert_eq!([nb[0][0], nb[1][0], nb[2][0]], [1, 2, 0]);
    }
}
