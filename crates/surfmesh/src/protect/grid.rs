//! A uniform grid of tagged points for "nearest sample of another feature" queries.

use glam::DVec3;
use rustc_hash::FxHashMap;

/// Points with a curve id and an arc position, bucketed in cubes of one cell size; queries
/// look as many cells around as their reach needs.
pub(crate) struct PointGrid {
    cell: f64,
    cells: FxHashMap<[i64; 3], Vec<(DVec3, u32, f64)>>,
}

impl PointGrid {
    /// An empty grid of cubes of side `cell` (> 0).
    pub fn new(cell: f64) -> Self {
        PointGrid {
            cell: cell.max(f64::MIN_POSITIVE),
            cells: FxHashMap::default(),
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

    /// Distance from `p` to the nearest point within `reach` that `keep` accepts (called
    /// with the point, its curve, arc length and distance to `p`). The cells are searched in
    /// rings of growing distance, and the search stops once the ring beyond is farther than
    /// the nearest accepted point: where samples are dense (small balls along creases close
    /// together) most of them are never looked at.
    pub fn nearest(
        &self,
        p: DVec3,
        reach: f64,
        mut keep: impl FnMut(DVec3, u32, f64, f64) -> bool,
    ) -> Option<f64> {
        let c = self.key(p);
        let mut best: Option<f64> = None;
        for ring in 0..=self.rings(reach) {
            self.for_each_in_ring(c, ring, |list| {
                for &(q, curve, arc) in list {
                    let d = p.distance(q);
                    if d <= reach && best.is_none_or(|b| d < b) && keep(q, curve, arc, d) {
                        best = Some(d);
                    }
                }
            });
            // Every point of the rings beyond lies at least `ring` cells away from `p`.
            if best.is_some_and(|b| b <= ring as f64 * self.cell) {
                break;
            }
        }
        best
    }

    /// How many rings of cells around a point's cell hold every point within `reach` (the
    /// callers' reaches are one or two cells).
    fn rings(&self, reach: f64) -> i64 {
        (reach / self.cell).ceil().max(1.0) as i64
    }

    /// Calls `visit` with the points of each non-empty cell whose index differs from `c`'s by
    /// exactly `ring` along some axis (and by at most `ring` along every axis).
    fn for_each_in_ring(
        &self,
        c: [i64; 3],
        ring: i64,
        mut visit: impl FnMut(&[(DVec3, u32, f64)]),
    ) {
        for dx in -ring..=ring {
            for dy in -ring..=ring {
                let inner = dx.abs().max(dy.abs()) < ring;
                // On the ring's sides only dz = ±ring is new; elsewhere the whole column is.
                let step = if inner { (2 * ring).max(1) } else { 1 };
                let mut dz = -ring;
                while dz <= ring {
                    if let Some(list) = self.cells.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        visit(list);
                    }
                    dz += step;
                }
            }
        }
    }

    /// Every stored point within `reach` of `p`.
    pub fn within(&self, p: DVec3, reach: f64, out: &mut Vec<(DVec3, u32, f64)>) {
        out.clear();
        let c = self.key(p);
        for ring in 0..=self.rings(reach) {
            self.for_each_in_ring(c, ring, |list| {
                out.extend(list.iter().filter(|e| p.distance(e.0) <= reach));
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The ring search with its early stop finds what a scan of every point finds: the
    /// nearest accepted point within the reach, and every point within it, for reaches
    /// below, at and above the cell size, clusters of dense points among sparse ones, and
    /// a filter that rejects the points of the query's own curve.
    #[test]
    fn ring_searches_find_what_scanning_every_point_finds() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let mut points = Vec::new();
        for k in 0..3000 {
            let dense = k % 3 == 0;
            let scale = if dense { 0.05 } else { 1.0 };
            let p = DVec3::new(rng.gen(), rng.gen(), rng.gen()) * scale;
            points.push((p, (k % 7) as u32, k as f64));
        }
        for cell in [0.02, 0.05, 0.2] {
            let mut grid = PointGrid::new(cell);
            for &(p, curve, arc) in &points {
                grid.insert(p, curve, arc);
            }
            let mut near = Vec::new();
            for q in 0..300 {
                let p = DVec3::new(rng.gen(), rng.gen(), rng.gen())
                    * if q % 2 == 0 { 0.06 } else { 1.0 };
                let own = (q % 7) as u32;
                let reach = [0.5, 1.0, 2.5][q % 3] * cell;
                let keep = |_: DVec3, curve: u32, _: f64, _: f64| curve != own;
                let brute = points
                    .iter()
                    .filter(|&&(x, curve, _)| curve != own && p.distance(x) <= reach)
                    .map(|&(x, ..)| p.distance(x))
                    .fold(None, |b: Option<f64>, d| Some(b.map_or(d, |b| b.min(d))));
                assert_eq!(grid.nearest(p, reach, keep), brute, "cell {cell} query {q}");
                grid.within(p, reach, &mut near);
                let mut got: Vec<f64> = near.iter().map(|e| e.2).collect();
                let mut want: Vec<f64> = points
                    .iter()
                    .filter(|e| p.distance(e.0) <= reach)
                    .map(|e| e.2)
                    .collect();
                got.sort_by(f64::total_cmp);
                want.sort_by(f64::total_cmp);
                assert_eq!(got, want, "cell {cell} query {q}");
            }
        }
    }
}
