//! A uniform grid of tagged points for "nearest sample of another feature" queries.

use std::collections::HashMap;

use glam::DVec3;

/// Points with a curve id and an arc position, bucketed in cubes of one cell size; queries
/// look no farther than one cell, which is all the placement needs (radii are capped).
pub(crate) struct PointGrid {
    cell: f64,
    cells: HashMap<[i64; 3], Vec<(DVec3, u32, f64)>>,
}

impl PointGrid {
    /// An empty grid of cubes of side `cell` (> 0).
    pub fn new(cell: f64) -> Self {
        PointGrid {
            cell: cell.max(f64::MIN_POSITIVE),
            cells: HashMap::new(),
        }
    }

    fn key(&self, p: DVec3) -> [i64; 3] {
        let q = (p / self.cell).floor();
        [q.x as i64, q.y as i64, q.z as i64]
    }

    /// Adds `p` of curve `curve` at arc length `arc`.
    pub fn insert(&mut self, p: DVec3, curve: u32, arc: f64) {
        let k = self.key(p);
        self.cells.entry(k).or_default().push((p, curve, arc));
    }

    /// Distance from `p` to the nearest point within `reach` (≤ the cell size) that `keep`
    /// accepts (called with the point's curve, arc length and distance to `p`).
    pub fn nearest(
        &self,
        p: DVec3,
        reach: f64,
        mut keep: impl FnMut(DVec3, u32, f64, f64) -> bool,
    ) -> Option<f64> {
        let [x, y, z] = self.key(p);
        let mut best: Option<f64> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = self.cells.get(&[x + dx, y + dy, z + dz]) else {
                        continue;
                    };
                    for &(q, curve, arc) in list {
                        let d = p.distance(q);
                        if d <= reach && best.is_none_or(|b| d < b) && keep(q, curve, arc, d) {
                            best = Some(d);
                        }
                    }
                }
            }
        }
        best
    }

    /// Every stored point within `reach` (≤ the cell size) of `p`.
    pub fn within(&self, p: DVec3, reach: f64, out: &mut Vec<(DVec3, u32, f64)>) {
        out.clear();
        let [x, y, z] = self.key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = self.cells.get(&[x + dx, y + dy, z + dz]) {
                        out.extend(list.iter().filter(|e| p.distance(e.0) <= reach));
                    }
                }
            }
        }
    }
}
