//! Segments bucketed in a uniform hash grid, for "is a segment within `reach` of `p`?" queries:
//! the open edges of a surface, or the contact lines sealing joins tets along.

use std::collections::HashMap;

use glam::DVec3;

use crate::geometry::segment_distance;

/// Segments listed in the cubes of a uniform grid that they pass through.
#[derive(Clone, Debug)]
pub struct SegmentGrid {
    segments: Vec<[DVec3; 2]>,
    /// Cube side.
    cell: f64,
    /// Segment indices per cube.
    cells: HashMap<[i64; 3], Vec<u32>>,
}

impl SegmentGrid {
    /// The grid of `segments` in cubes of side `cell` (positive; best about the reach of the
    /// queries, or the segments' length when that is longer).
    ///
    /// A segment is listed in every cube it passes through: it is sampled half a cube apart, and
    /// a point of it is within a quarter cube of a sample, so in the sample's cube or one of its
    /// 26 neighbours; those are the cubes it is listed in.
    pub fn new(segments: Vec<[DVec3; 2]>, cell: f64) -> Self {
        let cell = if cell.is_finite() && cell > 0.0 {
            cell
        } else {
            1.0
        };
        let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
        let mut listed = Vec::new();
        for (k, &[a, b]) in segments.iter().enumerate() {
            // Capped so that a segment across a huge box against its cubes stays affordable;
            // past the cap its cubes are still the ones its samples' neighbourhoods cover.
            let steps = ((a.distance(b) / (0.5 * cell)).ceil() as usize).clamp(1, 1 << 20);
            listed.clear();
            for i in 0..=steps {
                let [x, y, z] = key(a.lerp(b, i as f64 / steps as f64), cell);
                for dx in -1..=1 {
                    for dy in -1..=1 {
                        for dz in -1..=1 {
                            listed.push([x + dx, y + dy, z + dz]);
                        }
                    }
                }
            }
            listed.sort_unstable();
            listed.dedup();
            for &c in &listed {
                cells.entry(c).or_default().push(k as u32);
            }
        }
        SegmentGrid {
            segments,
            cell,
            cells,
        }
    }

    /// The grid of `segments` in cubes of their mean length: for segments that chain into
    /// curves, such as the open edges of a mesh.
    pub fn with_mean_cell(segments: Vec<[DVec3; 2]>) -> Self {
        let total: f64 = segments.iter().map(|[a, b]| a.distance(*b)).sum();
        let cell = total / segments.len().max(1) as f64;
        Self::new(segments, cell.max(f64::MIN_POSITIVE))
    }

    /// Whether a segment comes within `reach` of `p` (none does for a negative or NaN reach).
    pub fn any_within(&self, p: DVec3, reach: f64) -> bool {
        if self.segments.is_empty() || reach.is_nan() || reach < 0.0 {
            return false;
        }
        let close = |&[a, b]: &[DVec3; 2]| segment_distance(a, b, p) <= reach;
        // The nearest point of a segment within `reach` lies in the box of half side `reach`
        // around `p`, and the segment is listed in that point's cube.
        let (lo, hi) = (
            key(p - DVec3::splat(reach), self.cell),
            key(p + DVec3::splat(reach), self.cell),
        );
        let span = |k: usize| (hi[k] - lo[k] + 1) as f64;
        // A reach of many cubes: scanning every segment is cheaper than visiting the cubes.
        if span(0) * span(1) * span(2) > self.segments.len() as f64 {
            return self.segments.iter().any(close);
        }
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    if let Some(list) = self.cells.get(&[x, y, z]) {
                        if list.iter().any(|&k| close(&self.segments[k as usize])) {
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

    /// The rim of the unit square, cut into 40 edges.
    fn square_rim() -> Vec<[DVec3; 2]> {
        let c = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
        let mut segments = Vec::new();
        for k in 0..4 {
            for i in 0..10 {
                let (a, b) = (c[k], c[(k + 1) % 4]);
                segments.push([a.lerp(b, i as f64 / 10.0), a.lerp(b, (i + 1) as f64 / 10.0)]);
            }
        }
        segments
    }

    #[test]
    fn the_edges_of_a_square_are_near_its_rim_and_not_its_middle() {
        let grid = SegmentGrid::with_mean_cell(square_rim());
        let middle = DVec3::new(0.5, 0.5, 0.0);
        assert!(!grid.any_within(middle, 0.45));
        assert!(grid.any_within(middle, 0.5));
        assert!(grid.any_within(DVec3::new(0.5, 0.02, 0.1), 0.11));
        assert!(!grid.any_within(DVec3::new(0.5, 0.02, 0.3), 0.11));
        // Reaches of many cells scan every edge, with the same answers.
        assert!(grid.any_within(DVec3::new(5.0, 0.5, 0.0), 4.01));
        assert!(!grid.any_within(DVec3::new(5.0, 0.5, 0.0), 3.99));
        assert!(!grid.any_within(middle, -1.0));
        assert!(!SegmentGrid::with_mean_cell(Vec::new()).any_within(middle, 10.0));
    }

    #[test]
    fn answers_match_a_scan_of_every_segment_for_long_and_short_cells() {
        // Long oblique segments against small cubes, and short ones against large cubes.
        let mut segments = square_rim();
        segments.push([DVec3::new(-0.3, 0.2, -0.7), DVec3::new(1.4, 0.9, 0.8)]);
        segments.push([DVec3::new(0.3, 1.3, 0.2), DVec3::new(0.31, 1.3, 0.21)]);
        for cell in [0.013, 0.07, 0.4, 3.0] {
            let grid = SegmentGrid::new(segments.clone(), cell);
            // A fixed scatter (xorshift) of points and reaches over the square's neighbourhood.
            let mut state = 0x9e37_79b9_7f4a_7c15_u64;
            let mut unit = || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64
            };
            for _ in 0..2000 {
                let p = DVec3::new(2.0 * unit() - 0.5, 2.0 * unit() - 0.5, 2.0 * unit() - 1.0);
                let reach = 0.2 * unit();
                let scan = segments
                    .iter()
                    .any(|&[a, b]| segment_distance(a, b, p) <= reach);
                assert_eq!(
                    grid.any_within(p, reach),
                    scan,
                    "cell {cell}, p {p}, reach {reach}"
                );
            }
        }
    }
}
