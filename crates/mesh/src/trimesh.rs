//! [`TriMesh`] and its clean-up operations (welding, degenerate and duplicate face
//! removal), normals, volume and box. Its diagnostics live beside it:
//! [`crate::topology`], [`crate::quality`], [`crate::defect`].

use rayon::prelude::*;

use glam::DVec3;

use crate::aabb::Aabb;
use crate::defect::MeshDefect;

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

impl TriMesh {
    /// A mesh from positions and triangles (no checks; see [`TriMesh::check_indices`]).
    pub fn new(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Self {
        TriMesh {
            positions,
            triangles,
        }
    }

    /// The axis-aligned box `[lo, hi]` as 12 outward triangles: vertex `i` has the `hi`
    /// coordinate on axis `k` where bit `k` of `i` is set.
    pub fn cuboid(lo: DVec3, hi: DVec3) -> Self {
        let positions = (0..8)
            .map(|i| {
                DVec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                )
            })
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        TriMesh::new(positions, triangles)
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

    /// The key under which [`TriMesh::merge_duplicate_positions`] welds a position: its
    /// coordinates' bits, with -0.0 taken as +0.0 (adding 0.0 maps one to the other).
    pub fn position_key(p: DVec3) -> [u64; 3] {
        [
            (p.x + 0.0).to_bits(),
            (p.y + 0.0).to_bits(),
            (p.z + 0.0).to_bits(),
        ]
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
        // The used vertices sorted by (key, index) in parallel: each run of one key starts
        // with its first occurrence, the representative of the others.
        let mut keyed: Vec<([u64; 3], u32)> = (0..n)
            .into_par_iter()
            .filter(|&i| used[i])
            .map(|i| (Self::position_key(self.positions[i]), i as u32))
            .collect();
        keyed.par_sort_unstable();
        let mut first = vec![u32::MAX; n];
        for (k, &(key, i)) in keyed.iter().enumerate() {
            first[i as usize] = if k > 0 && keyed[k - 1].0 == key {
                first[keyed[k - 1].1 as usize]
            } else {
                i
            };
        }
        drop(keyed);
        // New indices in the order of first occurrence.
        let mut map = vec![None; n];
        let mut positions = Vec::new();
        for i in 0..n {
            if !used[i] {
                continue;
            }
            let rep = first[i] as usize;
            if rep == i {
                map[i] = Some(positions.len() as u32);
                positions.push(self.positions[i]);
            } else {
                map[i] = map[rep];
            }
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
        let positions = &self.positions;
        let is_degenerate = |&[a, b, c]: &[u32; 3]| {
            if a == b || b == c || a == c || [a, b, c].iter().any(|&i| i as usize >= n) {
                return true;
            }
            let [pa, pb, pc] = [a, b, c].map(|i| positions[i as usize]);
            (pb - pa).cross(pc - pa) == DVec3::ZERO
        };
        // Duplicates by sorting (vertex set, face): each set's first face is kept. A sort
        // of a million keys is several times faster than as many hash insertions.
        // (The keys hold the face, so the parallel sort's order is unique.)
        let mut keep: Vec<bool> = self
            .triangles
            .par_iter()
            .map(|t| !is_degenerate(t))
            .collect();
        let degenerate = keep.iter().filter(|&&k| !k).count();
        let mut keys: Vec<([u32; 3], u32)> = (0..self.triangles.len())
            .into_par_iter()
            .filter(|&f| keep[f])
            .map(|f| {
                let mut key = self.triangles[f];
                key.sort_unstable();
                (key, f as u32)
            })
            .collect();
        keys.par_sort_unstable();
        let mut duplicate = 0;
        for w in keys.windows(2) {
            if w[0].0 == w[1].0 {
                keep[w[1].1 as usize] = false;
                duplicate += 1;
            }
        }
        let mut f = 0;
        self.triangles.retain(|_| {
            f += 1;
            keep[f - 1]
        });
        (degenerate, duplicate)
    }

    /// Unit normal of each triangle (right-hand rule); zero for degenerate triangles
    /// and triangles with out-of-range indices.
    pub fn face_normals(&self) -> Vec<DVec3> {
        let n = self.positions.len();
        self.triangles
            .par_iter()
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
        self.vertex_normals_with(&self.face_normals())
    }

    /// [`TriMesh::vertex_normals`] from the mesh's [`TriMesh::face_normals`], computed
    /// already. The corners' angles are found in parallel and the weighted normals summed per
    /// vertex in face order, so the result does not depend on the threads.
    pub fn vertex_normals_with(&self, face_normals: &[DVec3]) -> Vec<DVec3> {
        let angles: Vec<[f64; 3]> = self
            .triangles
            .par_iter()
            .zip(face_normals)
            .map(|(tri, &fnrm)| {
                if fnrm == DVec3::ZERO {
                    return [0.0; 3];
                }
                let p = tri.map(|i| self.positions[i as usize]);
                std::array::from_fn(|k| {
                    let e1 = p[(k + 1) % 3] - p[k];
                    let e2 = p[(k + 2) % 3] - p[k];
                    e1.cross(e2).length().atan2(e1.dot(e2))
                })
            })
            .collect();
        let mut normals = vec![DVec3::ZERO; self.positions.len()];
        for ((tri, angle), &fnrm) in self.triangles.iter().zip(&angles).zip(face_normals) {
            // Out-of-range and degenerate faces have no normal, and add nothing.
            if fnrm == DVec3::ZERO {
                continue;
            }
            for k in 0..3 {
                normals[tri[k] as usize] += angle[k] * fnrm;
            }
        }
        normals
            .par_iter_mut()
            .for_each(|nrm| *nrm = nrm.normalize_or_zero());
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
