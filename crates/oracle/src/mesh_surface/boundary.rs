//! The open edges of a mesh surface, bucketed for "is the boundary near here" queries
//! ([`crate::Surface::near_boundary`]).

use std::collections::HashMap;

use glam::DVec3;
use mesh::geometry::segment_distance;

/// The boundary edges (faces with no neighbour across them) in a uniform grid.
#[derive(Clone)]
pub(crate) struct BoundaryGrid {
    segments: Vec<[DVec3; 2]>,
    /// Cube side; about the mean boundary edge length.
    cell: f64,
    /// Segment indices per cell their bounding box touches.
    cells: HashMap<[i64; 3], Vec<u32>>,
}

impl BoundaryGrid {
    /// The grid of `segments` (none for a closed surface).
    pub fn new(segments: Vec<[DVec3; 2]>) -> Self {
        let total: f64 = segments.iter().map(|[a, b]| a.distance(*b)).sum();
        let cell = if segments.is_empty() {
            1.0
        } else {
            (total / segments.len() as f64).max(f64::MIN_POSITIVE)
        };
        let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
        for (i, [a, b]) in segments.iter().enumerate() {
            let (lo, hi) = (key(a.min(*b), cell), key(a.max(*b), cell));
            for x in lo[0]..=hi[0] {
                for y in lo[1]..=hi[1] {
                    for z in lo[2]..=hi[2] {
                        cells.entry([x, y, z]).or_default().push(i as u32);
                    }
                }
            }
        }
        BoundaryGrid {
            segments,
            cell,
            cells,
        }
    }

    /// Whether a boundary edge comes within `reach` of `p`.
    pub fn near(&self, p: DVec3, reach: f64) -> bool {
        if self.segments.is_empty() || reach.is_nan() || reach < 0.0 {
            return false;
        }
        let (lo, hi) = (
            key(p - DVec3::splat(reach), self.cell),
            key(p + DVec3::splat(reach), self.cell),
        );
        let span = |k: usize| (hi[k] - lo[k] + 1) as f64;
        let close = |&[a, b]: &[DVec3; 2]| segment_distance(a, b, p) <= reach;
        // A reach of many cells: scanning every edge is cheaper than visiting the cells.
        if span(0) * span(1) * span(2) > self.segments.len() as f64 {
            return self.segments.iter().any(close);
        }
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    if let Some(list) = self.cells.get(&[x, y, z]) {
                        if list.iter().any(|&i| close(&self.segments[i as usize])) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

fn key(p: DVec3, cell: f64) -> [i64; 3] {
    let q = (p / cell).floor();
    [q.x as i64, q.y as i64, q.z as i64]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_edges_of_a_square_are_near_its_rim_and_not_its_middle() {
        let c = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
        // The rim cut into 40 edges, so the grid's cells are small against the square.
        let mut segments = Vec::new();
        for k in 0..4 {
            for i in 0..10 {
                let (a, b) = (c[k], c[(k + 1) % 4]);
                segments.push([a.lerp(b, i as f64 / 10.0), a.lerp(b, (i + 1) as f64 / 10.0)]);
            }
        }
        let grid = BoundaryGrid::new(segments);
        let middle = DVec3::new(0.5, 0.5, 0.0);
        assert!(!grid.near(middle, 0.45));
        assert!(grid.near(middle, 0.5));
        assert!(grid.near(DVec3::new(0.5, 0.02, 0.1), 0.11));
        assert!(!grid.near(DVec3::new(0.5, 0.02, 0.3), 0.11));
        // Reaches of many cells scan every edge, with the same answers.
        assert!(grid.near(DVec3::new(5.0, 0.5, 0.0), 4.01));
        assert!(!grid.near(DVec3::new(5.0, 0.5, 0.0), 3.99));
        assert!(!BoundaryGrid::new(Vec::new()).near(middle, 10.0));
    }
}
