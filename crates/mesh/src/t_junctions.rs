//! Splitting the edges that T-junctions leave open.
//!
//! CAD exporters and mesh editors often tessellate neighbouring faces on their own: one
//! side of a shared edge is split at a vertex (a subdivided face, an edge tessellated more
//! finely) while the other side keeps the whole edge. The vertex touches the edge without
//! being one of its ends, so both sides read as open boundary, though the surface has no
//! gap. Splitting the whole edge's triangle at such vertices makes the two sides share
//! edges again: the mesh is closed, and is meshed as the surface it is rather than as a
//! dirty soup.

use glam::DVec3;
use rustc_hash::FxHashMap;

use crate::{EdgeTable, TriMesh};

/// How many times a triangle's edges are split in turn (one edge per pass): a triangle
/// can have T-junctions on all three of its edges.
const PASSES: usize = 3;

/// A boundary edge is walked in steps this many grid cells long when looking for the
/// vertices near it; longer edges than this many cells are left alone.
const MAX_STEPS_PER_EDGE: f64 = 1e4;

/// The mesh with every open edge split at the boundary vertices that lie on it (within
/// `tolerance` of the segment, and farther than `tolerance` from both of its ends), and
/// how many vertices were put into edges; `None` when there is no such vertex or when
/// the result would not have fewer open edges or would have more edges with three or more
/// triangles (then what looked like T-junctions was not).
///
/// A split triangle becomes a fan from its corner opposite the split edge. Positions are
/// unchanged and no vertex is added.
pub fn split_t_junctions(mesh: &TriMesh, tolerance: f64) -> Option<(TriMesh, usize)> {
    if !(tolerance > 0.0 && tolerance.is_finite()) {
        return None;
    }
    let (open_before, branching_before) = open_and_branching_edges(mesh);
    if open_before == 0 {
        return None;
    }
    let mut triangles = mesh.triangles.clone();
    let mut inserted = 0;
    for _ in 0..PASSES {
        let splits = edge_splits(&mesh.positions, &triangles, tolerance);
        if splits.is_empty() {
            break;
        }
        let mut split_faces = vec![false; triangles.len()];
        let mut fans = Vec::new();
        for (face, corner, vertices) in splits {
            if std::mem::replace(&mut split_faces[face], true) {
                continue;
            }
            let t = triangles[face];
            let (a, b, c) = (t[corner], t[(corner + 1) % 3], t[(corner + 2) % 3]);
            let chain: Vec<u32> = std::iter::once(a)
                .chain(vertices.iter().copied())
                .chain(std::iter::once(b))
                .collect();
            inserted += vertices.len();
            fans.extend(chain.windows(2).map(|w| [w[0], w[1], c]));
        }
        let mut kept: Vec<[u32; 3]> = triangles
            .iter()
            .zip(&split_faces)
            .filter(|(_, &split)| !split)
            .map(|(t, _)| *t)
            .collect();
        kept.extend(fans);
        triangles = kept;
    }
    if inserted == 0 {
        return None;
    }
    let split = TriMesh::new(mesh.positions.clone(), triangles);
    let (open_after, branching_after) = open_and_branching_edges(&split);
    (open_after < open_before && branching_after <= branching_before).then_some((split, inserted))
}

/// Numbers of edges with one triangle and with three or more.
fn open_and_branching_edges(mesh: &TriMesh) -> (usize, usize) {
    let edges = EdgeTable::new(mesh.positions.len(), &mesh.triangles);
    (0..edges.len() as u32).fold((0, 0), |(open, branching), e| {
        let n = edges.uses(e).len();
        (open + (n == 1) as usize, branching + (n >= 3) as usize)
    })
}

/// For the open edges that boundary vertices lie on: (face, corner of the edge's start,
/// the vertices in order from the start), the face's edge with the most vertices first
/// for every face.
fn edge_splits(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    tolerance: f64,
) -> Vec<(usize, usize, Vec<u32>)> {
    let edges = EdgeTable::new(positions.len(), triangles);
    let open: Vec<u32> = edges.open_edges().collect();
    if open.is_empty() {
        return Vec::new();
    }
    let mut boundary_vertices: Vec<u32> = open.iter().flat_map(|&e| edges.edge(e)).collect();
    boundary_vertices.sort_unstable();
    boundary_vertices.dedup();
    // Grid cells about as long as the median open edge, and never shorter than the
    // tolerance (so a vertex within it of the segment is in a cell next to one the walk
    // visits).
    let mut lengths: Vec<f64> = open
        .iter()
        .map(|&e| {
            let [a, b] = edges.edge(e);
            (positions[b as usize] - positions[a as usize]).length()
        })
        .collect();
    let mid = lengths.len() / 2;
    let median = *lengths.select_nth_unstable_by(mid, f64::total_cmp).1;
    let cell = median.max(4.0 * tolerance);
    let cell_of = |p: DVec3| {
        let c = (p / cell).floor();
        [c.x as i64, c.y as i64, c.z as i64]
    };
    let mut grid: FxHashMap<[i64; 3], Vec<u32>> = FxHashMap::default();
    for &v in &boundary_vertices {
        grid.entry(cell_of(positions[v as usize]))
            .or_default()
            .push(v);
    }
    let mut splits = Vec::new();
    let mut near = Vec::new();
    for &e in &open {
        let use_ = edges.uses(e)[0];
        let t = triangles[use_.face as usize];
        let corner = use_.corner as usize;
        let (a, b) = (t[corner], t[(corner + 1) % 3]);
        let (pa, pb) = (positions[a as usize], positions[b as usize]);
        let length = (pb - pa).length();
        if length <= 2.0 * tolerance || length / cell > MAX_STEPS_PER_EDGE {
            continue;
        }
        near.clear();
        let steps = (length / cell).ceil() as usize;
        for s in 0..=steps {
            let c = cell_of(pa + (pb - pa) * (s as f64 / steps as f64));
            for dz in -1..=1 {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        if let Some(vs) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                            near.extend_from_slice(vs);
                        }
                    }
                }
            }
        }
        near.sort_unstable();
        near.dedup();
        let dir = (pb - pa) / length;
        let mut on: Vec<(f64, u32)> = near
            .iter()
            .filter(|&&v| v != a && v != b)
            .filter_map(|&v| {
                let d = positions[v as usize] - pa;
                let along = d.dot(dir);
                let off = (d - along * dir).length();
                (along > tolerance && along < length - tolerance && off <= tolerance)
                    .then_some((along, v))
            })
            .collect();
        if on.is_empty() {
            continue;
        }
        on.sort_by(|x, y| x.0.total_cmp(&y.0));
        splits.push((
            use_.face as usize,
            corner,
            on.into_iter().map(|(_, v)| v).collect::<Vec<u32>>(),
        ));
    }
    // Per face, its edge with the most vertices is split in this pass.
    splits.sort_by(|x, y| x.0.cmp(&y.0).then(y.2.len().cmp(&x.2.len())));
    splits
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square `z = 0` made of two triangles, under a cube's other faces, with the
    /// top face's edge `y = 0` split at its midpoint on one side only.
    fn cube_with_a_t_junction() -> TriMesh {
        let p = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
        let positions = vec![
            p(0.0, 0.0, 0.0),
            p(1.0, 0.0, 0.0),
            p(1.0, 1.0, 0.0),
            p(0.0, 1.0, 0.0),
            p(0.0, 0.0, 1.0),
            p(1.0, 0.0, 1.0),
            p(1.0, 1.0, 1.0),
            p(0.0, 1.0, 1.0),
            // 8: the midpoint of the top front edge 4-5.
            p(0.5, 0.0, 1.0),
        ];
        let triangles = vec![
            [0, 2, 1],
            [0, 3, 2],
            // Front face y = 0 (outward -y), its top edge 5-4 whole.
            [0, 1, 5],
            [0, 5, 4],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 0, 4],
            [3, 4, 7],
            // Top face z = 1, its front edge split at 8: 4-8-5.
            [4, 8, 7],
            [8, 5, 6],
            [8, 6, 7],
        ];
        TriMesh::new(positions, triangles)
    }

    #[test]
    fn a_t_junction_is_split_and_the_cube_closes() {
        let mesh = cube_with_a_t_junction();
        assert_eq!(open_and_branching_edges(&mesh), (3, 0));
        let (split, inserted) = split_t_junctions(&mesh, 1e-6).expect("split");
        assert_eq!(inserted, 1);
        let topology = split.topology();
        assert!(topology.closed && topology.edge_manifold, "{topology:?}");
        assert_eq!(split.triangles.len(), mesh.triangles.len() + 1);
        // Same surface: the areas add up, and the orientation is kept (volume 1).
        let volume = split.signed_volume();
        assert!((volume - 1.0).abs() < 1e-12, "{volume}");
    }

    #[test]
    fn vertices_off_the_edge_or_a_closed_mesh_are_left_alone() {
        let mut mesh = cube_with_a_t_junction();
        // The would-be T-vertex 1e-3 above its edge: a gap, not a T-junction.
        mesh.positions[8].z += 1e-3;
        assert!(split_t_junctions(&mesh, 1e-6).is_none());
        assert!(split_t_junctions(&mesh, 2e-3).is_some());
        let closed = split_t_junctions(&cube_with_a_t_junction(), 1e-6)
            .expect("split")
            .0;
        assert!(split_t_junctions(&closed, 1e-6).is_none());
    }
}
