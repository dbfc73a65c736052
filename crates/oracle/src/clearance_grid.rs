//! A conservative lower bound of the distance to a triangle set, on a grid of cubes:
//! [`crate::Surface::clearance`] for mesh surfaces.
//!
//! Every cell that a triangle's bounding box overlaps is marked; a breadth-first pass
//! over the 26-neighbourhood then gives each cell its Chebyshev distance `k` (in cells)
//! to the nearest marked cell. A point in a cell at distance `k` is at least `(k − 1)`
//! cell sizes from every triangle (the cells between them are empty along one axis);
//! one more cell is given up so that a point rounded into the neighbouring cell is
//! still bounded correctly. Cheap to build (the triangles' boxes, one pass over the
//! cells) and one array read per query, against a BVH nearest-point search.

use std::collections::VecDeque;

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
        let mut queue = VecDeque::new();
        for t in triangles {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let lo = grid.cell_of(a.min(b).min(c));
            let hi = grid.cell_of(a.max(b).max(c));
            for k in lo[2]..=hi[2] {
                for j in lo[1]..=hi[1] {
                    for i in lo[0]..=hi[0] {
                        let idx = grid.index([i, j, k]);
                        if grid.steps[idx] != 0 {
                            grid.steps[idx] = 0;
                            queue.push_back(idx as u32);
                        }
                    }
                }
            }
        }
        // Multi-source breadth-first search: Chebyshev distance in cells.
        while let Some(ci) = queue.pop_front() {
            let ci = ci as usize;
            let c = [
                ci % dims[0],
                (ci / dims[0]) % dims[1],
                ci / (dims[0] * dims[1]),
            ];
            let next = grid.steps[ci].saturating_add(1);
            if next == FAR {
                continue;
            }
            for dk in -1i64..=1 {
                for dj in -1i64..=1 {
                    for di in -1i64..=1 {
                        let n = [c[0] as i64 + di, c[1] as i64 + dj, c[2] as i64 + dk];
                        if n.iter().zip(&dims).any(|(&x, &d)| x < 0 || x >= d as i64) {
                            continue;
                        }
                        let n = n.map(|x| x as usize);
                        let idx = grid.index(n);
                        if grid.steps[idx] > next {
                            grid.steps[idx] = next;
                            queue.push_back(idx as u32);
                        }
                    }
                }
            }
        }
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
}
