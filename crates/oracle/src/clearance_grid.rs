//! A conservative lower bound of the distance to a triangle set, on a grid of cubes:
//! [`crate::Surface::clearance`] for mesh surfaces.
//!
//! Every cell that a triangle's bounding box overlaps is marked; a distance transform
//! over the 26-neighbourhood then gives each cell its Chebyshev distance `k` (in cells)
//! to the nearest marked cell. A point in a cell at distance `k` is at least `(k − 1)`
//! cell sizes from every triangle (the cells between them are empty along one axis);
//! one more cell is given up so that a point rounded into the neighbouring cell is
//! still bounded correctly. Cheap to build (the triangles' boxes, one pass over the
//! cells) and one array read per query, against a BVH nearest-point search.

use glam::DVec3;

use mesh::Aabb;

/// Cells along the longest side of the grid.
const CELLS_LONGEST_SIDE: f64 = 96.0;

/// Distance (in cells) recorded as "this far or farther".
const FAR: u8 = u8::MAX;

/// Chebyshev cell distances to the nearest cell a triangle's box overlaps.
#[derive(Clone, Debug)]
pub(crate) struct ClearanceGrid {
    /// Corner of cell (0, 0, 0).
    min: DVec3,
    /// Side of the (cubic) cells.
    cell: f64,
    dims: [usize; 3],
    steps: Vec<u8>,
    /// The triangles' bounding box: outside it the distance to it is a bound too.
    bbox: Aabb,
}

impl ClearanceGrid {
    /// The grid over `bbox` (which holds every triangle), with one empty layer of cells
    /// around it.
    pub(crate) fn build(positions: &[DVec3], triangles: &[[u32; 3]], bbox: Aabb) -> Self {
        let ext = bbox.max - bbox.min;
        let longest = ext.max_element();
        let cell = if longest > 0.0 && longest.is_finite() {
            longest / CELLS_LONGEST_SIDE
        } else {
            1.0
        };
        let min = bbox.expanded(cell).min;
        let dims = [ext.x, ext.y, ext.z].map(|e| ((e / cell).ceil() as usize).max(1) + 2);
        let mut grid = ClearanceGrid {
            min,
            cell,
            dims,
            steps: vec![FAR; dims[0] * dims[1] * dims[2]],
            bbox,
        };
        for t in triangles {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let lo = grid.cell_of(a.min(b).min(c));
            let hi = grid.cell_of(a.max(b).max(c));
            for k in lo[2]..=hi[2] {
                for j in lo[1]..=hi[1] {
                    let row = grid.index([0, j, k]);
                    grid.steps[row + lo[0]..=row + hi[0]].fill(0);
                }
            }
        }
        chessboard_transform(&mut grid.steps, dims);
        grid
    }

    /// A radius around `p` that no triangle enters (0 when nothing is known).
    pub(crate) fn clearance(&self, p: DVec3) -> f64 {
        if !p.is_finite() {
            return 0.0;
        }
        let gap = self.bbox.distance(p);
        let r = (p - self.min) / self.cell;
        let inside_grid = [r.x, r.y, r.z]
            .iter()
            .zip(&self.dims)
            .all(|(&x, &d)| x >= 0.0 && x < d as f64);
        if !inside_grid {
            return gap;
        }
        let k = self.steps[self.index([r.x as usize, r.y as usize, r.z as usize])];
        // (k − 1) cells of empty space, less one cell for rounding at cell borders.
        let cells = k.saturating_sub(2) as f64;
        gap.max(cells * self.cell)
    }

    /// The cell holding `p`, clamped to the grid.
    fn cell_of(&self, p: DVec3) -> [usize; 3] {
        let r = (p - self.min) / self.cell;
        let clamp = |x: f64, d: usize| (x.max(0.0) as usize).min(d - 1);
        [
            clamp(r.x, self.dims[0]),
            clamp(r.y, self.dims[1]),
            clamp(r.z, self.dims[2]),
        ]
    }

    fn index(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }
}

/// Replaces every value of the `dims` grid `steps` (0 at marked cells, [`FAR`] elsewhere)
/// by the Chebyshev (26-neighbour) distance in cells to the nearest marked cell, capped at
/// [`FAR`].
///
/// Two raster passes of the 26-neighbourhood, forward then backward (Rosenfeld and
/// Pfaltz's sequential transform). Exact: the steps of a shortest path to a cell can be
/// reordered so that those going forward in raster order come first, and the grid is a
/// box, so the reordered path stays in it; the forward pass finds the best such prefix and
/// the backward pass the rest.
fn chessboard_transform(steps: &mut [u8], dims: [usize; 3]) {
    let [nx, ny, nz] = dims;
    let row_start = |y: usize, z: usize| nx * (y + ny * z);
    // Row by row: the 12 neighbours in other rows are the 3-wide minimum of four rows'
    // element-wise minimum (vectorised), and the one in the same row is a running value.
    let mut other = vec![FAR; nx];
    let mut widened = vec![FAR; nx];
    for backward in [false, true] {
        let s: i64 = if backward { -1 } else { 1 };
        for zi in 0..nz {
            for yi in 0..ny {
                let (y, z) = if backward {
                    (ny - 1 - yi, nz - 1 - zi)
                } else {
                    (yi, zi)
                };
                other.fill(FAR);
                // The rows earlier in this pass's order: the plane before (three rows) and
                // the row before in this plane.
                for (dy, dz) in [(-s, -s), (0, -s), (s, -s), (-s, 0)] {
                    let (v, w) = (y as i64 + dy, z as i64 + dz);
                    if v < 0 || w < 0 || v >= ny as i64 || w >= nz as i64 {
                        continue;
                    }
                    let start = row_start(v as usize, w as usize);
                    for (o, &n) in other.iter_mut().zip(&steps[start..start + nx]) {
                        *o = (*o).min(n);
                    }
                }
                for x in 0..nx {
                    let lo = x.saturating_sub(1);
                    let hi = (x + 1).min(nx - 1);
                    widened[x] = other[lo].min(other[x]).min(other[hi]);
                }
                let row = &mut steps[row_start(y, z)..row_start(y, z) + nx];
                let mut run = FAR;
                let mut relax = |x: usize| {
                    let v = row[x]
                        .min(widened[x].saturating_add(1))
                        .min(run.saturating_add(1));
                    row[x] = v;
                    run = v;
                };
                if backward {
                    (0..nx).rev().for_each(&mut relax);
                } else {
                    (0..nx).for_each(&mut relax);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force distance from `p` to triangle `abc` (dense barycentric samples give an
    /// upper bound of the true distance, enough to catch a bound that is too large).
    fn sampled_distance(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
        let n = 40;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            for j in 0..=(n - i) {
                let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                let q = a + u * (b - a) + v * (c - a);
                best = best.min((q - p).length());
            }
        }
        best
    }

    #[test]
    fn clearance_never_exceeds_the_distance_to_the_triangles() {
        // Two triangles far apart, one slanted, in a flat box.
        let positions = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.2),
            DVec3::new(3.0, 1.0, 0.0),
            DVec3::new(4.0, 1.5, 0.5),
            DVec3::new(3.5, 2.0, -0.3),
        ];
        let triangles = vec![[0, 1, 2], [3, 4, 5]];
        let bbox = Aabb::from_points(positions.iter().copied()).expect("points");
        let grid = ClearanceGrid::build(&positions, &triangles, bbox);
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut positive, mut n) = (0, 0);
        for _ in 0..3000 {
            let p = DVec3::new(
                -1.0 + 6.0 * next(),
                -1.0 + 4.0 * next(),
                -1.5 + 3.0 * next(),
            );
            let d = triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| positions[i as usize]);
                    sampled_distance(p, a, b, c)
                })
                .fold(f64::INFINITY, f64::min);
            let c = grid.clearance(p);
            assert!(c >= 0.0 && c <= d, "{p}: clearance {c} > distance {d}");
            n += 1;
            positive += (c > 0.0) as usize;
        }
        // Not trivially zero: most of the box is far from both triangles.
        assert!(positive * 2 > n, "{positive} of {n}");
    }

    #[test]
    fn the_transform_gives_the_chebyshev_distance_to_the_nearest_marked_cell() {
        // Corners and scattered cells of an uneven box, so paths of every direction meet.
        let dims = [23, 11, 17];
        let marked = [
            [0, 0, 0],
            [22, 10, 16],
            [3, 1, 14],
            [21, 0, 1],
            [11, 9, 3],
            [7, 5, 8],
        ];
        let mut steps = vec![FAR; dims[0] * dims[1] * dims[2]];
        for &[x, y, z] in &marked {
            steps[x + dims[0] * (y + dims[1] * z)] = 0;
        }
        chessboard_transform(&mut steps, dims);
        for z in 0..dims[2] {
            for y in 0..dims[1] {
                for x in 0..dims[0] {
                    let want = marked
                        .iter()
                        .map(|m| {
                            [x, y, z]
                                .iter()
                                .zip(m)
                                .map(|(&a, &b)| a.abs_diff(b))
                                .max()
                                .unwrap_or(0)
                        })
                        .min()
                        .unwrap_or(0);
                    assert_eq!(steps[x + dims[0] * (y + dims[1] * z)] as usize, want);
                }
            }
        }
    }
}
