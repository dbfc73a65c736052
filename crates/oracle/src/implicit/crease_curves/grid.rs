//! The seeding grid of the crease finders.

use glam::DVec3;

use crate::surface::Aabb;

/// A grid over a box with `cells` cells along its longest side.
pub(in crate::implicit) struct Grid {
    /// The box's minimum corner (node (0, 0, 0)).
    pub min: DVec3,
    /// A cell's extent.
    pub cell: DVec3,
    /// Cells along each axis.
    pub n: [usize; 3],
}

impl Grid {
    pub(in crate::implicit) fn new(b: &Aabb, cells: usize) -> Self {
        let ext = b.max - b.min;
        let h = ext.max_element().max(f64::MIN_POSITIVE) / cells as f64;
        let n = [ext.x, ext.y, ext.z].map(|e| ((e / h).ceil() as usize).max(1));
        Grid {
            min: b.min,
            cell: DVec3::new(
                ext.x / n[0] as f64,
                ext.y / n[1] as f64,
                ext.z / n[2] as f64,
            ),
            n,
        }
    }

    /// The node `(i, j, k)`.
    pub(in crate::implicit) fn node(&self, i: usize, j: usize, k: usize) -> DVec3 {
        self.min + DVec3::new(i as f64, j as f64, k as f64) * self.cell
    }

    /// The center of cell number `cell` (x fastest).
    pub(in crate::implicit) fn center(&self, cell: u32) -> DVec3 {
        self.node_at(self.cell_nodes(cell)[0]) + 0.5 * self.cell
    }

    /// The indices (x fastest) of the 8 nodes of cell number `cell`.
    pub(in crate::implicit) fn cell_nodes(&self, cell: u32) -> [usize; 8] {
        let [nx, ny, _] = self.n;
        let c = cell as usize;
        let (i, j, k) = (c % nx, (c / nx) % ny, c / (nx * ny));
        std::array::from_fn(|c| {
            let (di, dj, dk) = (c & 1, (c >> 1) & 1, c >> 2);
            (i + di) + (nx + 1) * ((j + dj) + (ny + 1) * (k + dk))
        })
    }

    /// Marks in `crossed` (one flag per cell) the cells the polyline `points` passes through.
    pub(in crate::implicit) fn mark_crossed(&self, points: &[DVec3], crossed: &mut [bool]) {
        let step = 0.5 * self.cell.min_element();
        let mut mark = |p: DVec3| {
            let c = (p - self.min) / self.cell;
            let idx = [c.x, c.y, c.z];
            if idx.iter().all(|v| *v >= 0.0) {
                let [i, j, k] = [0, 1, 2].map(|a| idx[a] as usize);
                if i < self.n[0] && j < self.n[1] && k < self.n[2] {
                    crossed[i + self.n[0] * (j + self.n[1] * k)] = true;
                }
            }
        };
        for w in points.windows(2) {
            let m = (w[0].distance(w[1]) / step).ceil().clamp(1.0, 1e6) as usize;
            for s in 0..=m {
                mark(w[0].lerp(w[1], s as f64 / m as f64));
            }
        }
        if let [p] = points {
            mark(*p);
        }
    }

    /// Whether cell number `cell` or one of its 26 neighbours is marked in `crossed` (one
    /// flag per cell, as [`Grid::mark_crossed`] sets them).
    pub(in crate::implicit) fn near_crossed(&self, cell: u32, crossed: &[bool]) -> bool {
        let [nx, ny, nz] = self.n;
        let c = cell as usize;
        let (i, j, k) = (c % nx, (c / nx) % ny, c / (nx * ny));
        let around = |v: usize, n: usize| v.saturating_sub(1)..=(v + 1).min(n - 1);
        around(k, nz).any(|kk| {
            around(j, ny).any(|jj| around(i, nx).any(|ii| crossed[ii + nx * (jj + ny * kk)]))
        })
    }

    /// Number of nodes.
    pub(in crate::implicit) fn node_count(&self) -> usize {
        self.n.iter().map(|n| n + 1).product()
    }

    /// The node of index `n` (x fastest, as [`Grid::cell_nodes`] numbers them).
    pub(in crate::implicit) fn node_at(&self, n: usize) -> DVec3 {
        let [mx, my, _] = self.n.map(|n| n + 1);
        self.node(n % mx, (n / mx) % my, n / (mx * my))
    }

    /// The cells (sorted) where `f` changes sign at the corners.
    pub(in crate::implicit) fn sign_change_cells(&self, f: impl Fn(DVec3) -> f64) -> Vec<u32> {
        let values: Vec<f64> = (0..self.node_count()).map(|n| f(self.node_at(n))).collect();
        self.sign_change_cells_of(&values)
    }

    /// The cells (sorted) whose corners' `values` (one per node, in node order) change sign.
    pub(in crate::implicit) fn sign_change_cells_of(&self, values: &[f64]) -> Vec<u32> {
        let cells = self.n.iter().product::<usize>() as u32;
        (0..cells)
            .filter(|&c| {
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for n in self.cell_nodes(c) {
                    lo = lo.min(values[n]);
                    hi = hi.max(values[n]);
                }
                lo <= 0.0 && hi >= 0.0
            })
            .collect()
    }
}
