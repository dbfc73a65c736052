//! Welding vertices that should be one but differ by rounding.
//!
//! CAD exporters write a vertex once per face that uses it, each copy computed
//! and rounded on its own, so copies differ in the last digits (about 1e-12 of
//! the part's size for doubles, one f32 step for binary STL). An exact weld
//! leaves those copies apart and the mesh reads as hundreds of open edges.

use std::collections::hash_map::Entry;

use glam::DVec3;
use mesh::TriMesh;
use rayon::prelude::*;
use rustc_hash::FxHashMap;

/// Default weld tolerance, as a fraction of the bounding-box diagonal.
///
/// One f32 step is 1.2e-7 of a coordinate, so copies of a vertex rounded to f32
/// apart are within about 1e-7 of the diagonal for parts that lie within a few
/// diagonals of the origin; 1e-6 welds those. It stays far below real detail: the
/// closest distinct vertices of the seven test meshes (a 35k-vertex scan among
/// them) are 2.5e-5 of the diagonal apart, and the mesher's default minimum size
/// is 1e-3.
pub const DEFAULT_WELD_TOLERANCE: f64 = 1e-6;

/// Moves every used vertex that lies within `tolerance` (absolute) of an earlier
/// used vertex onto that vertex's position, so that the exact weld merges them.
/// Returns how many vertices moved.
///
/// The representative of a vertex is the earliest representative (in file order)
/// within the tolerance, so welds do not chain: no vertex moves farther than
/// `tolerance`, and the result does not depend on hash order. Copies of one position
/// all go where its first copy went (an STL repeats each vertex per face: the grid
/// search runs once per distinct position, not once per copy).
/// Only vertices marked in `used` take part (an unused vertex is dropped later
/// and must not attract used ones).
pub(crate) fn snap_near_duplicates(
    positions: &mut [DVec3],
    used: &[bool],
    tolerance: f64,
) -> usize {
    if !(tolerance > 0.0 && tolerance.is_finite()) {
        return 0;
    }
    let n = positions.len();
    // Below the f64 spacing of the coordinates a tolerance welds nothing the
    // exact weld does not, and the cell indices below would overflow into one
    // cell (a quadratic search): leave it to the exact weld.
    let max_abs = (0..n)
        .filter(|&i| used[i])
        .map(|i| positions[i].abs().max_element())
        .fold(0.0f64, f64::max);
    if tolerance < max_abs * f64::EPSILON * 4.0 {
        return 0;
    }
    let grid = Grid::new(tolerance);
    // Most meshes have no near copies at all: then nothing moves (exact copies stay where
    // they are), which a parallel search shows without the sequential one below.
    if !any_near_pair(positions, used, &grid, tolerance) {
        return 0;
    }
    // Copies are found under the exact weld's key, so both agree on what a copy is.
    let mut first_copy: FxHashMap<[u64; 3], u32> = FxHashMap::default();
    let mut cells: FxHashMap<[i64; 3], Vec<u32>> = FxHashMap::default();
    let mut moved = 0;
    for i in 0..n {
        if !used[i] {
            continue;
        }
        let p = positions[i];
        let target = match first_copy.entry(TriMesh::position_key(p)) {
            Entry::Occupied(first) => positions[*first.get() as usize],
            Entry::Vacant(slot) => {
                slot.insert(i as u32);
                let c = grid.cell_of(p);
                let mut rep: Option<u32> = None;
                for dx in grid.reach(p.x, c[0]) {
                    for dy in grid.reach(p.y, c[1]) {
                        for dz in grid.reach(p.z, c[2]) {
                            let key = [c[0] + dx, c[1] + dy, c[2] + dz];
                            for &j in cells.get(&key).map(Vec::as_slice).unwrap_or(&[]) {
                                if rep.is_none_or(|r| j < r)
                                    && (positions[j as usize] - p).length() <= tolerance
                                {
                                    rep = Some(j);
                                }
                            }
                        }
                    }
                }
                match rep {
                    Some(j) => positions[j as usize],
                    None => {
                        cells.entry(c).or_default().push(i as u32);
                        p
                    }
                }
            }
        };
        if target != p {
            positions[i] = target;
            moved += 1;
        }
    }
    moved
}

/// The cells of the weld's search: four tolerances wide, so that a ball of the tolerance
/// reaches into a neighbouring cell only across a face it lies within the tolerance of, and
/// most searches read one cell.
struct Grid {
    cell_size: f64,
    /// How far from a coordinate the search looks: the rounding of the cell bounds is below
    /// a quarter tolerance (the caller's guard), so a reach of 1.25 tolerances never misses
    /// a cell the ball meets.
    reach: f64,
}

impl Grid {
    fn new(tolerance: f64) -> Grid {
        Grid {
            cell_size: 4.0 * tolerance,
            reach: 1.25 * tolerance,
        }
    }

    fn cell_of(&self, p: DVec3) -> [i64; 3] {
        let c = (p / self.cell_size).floor();
        [c.x as i64, c.y as i64, c.z as i64]
    }

    /// The cell offsets along one axis the ball around coordinate `x` (in cell `c`) reaches.
    fn reach(&self, x: f64, c: i64) -> std::ops::RangeInclusive<i64> {
        let lo = c as f64 * self.cell_size;
        let below = x - self.reach < lo;
        let above = x + self.reach >= lo + self.cell_size;
        (if below { -1 } else { 0 })..=(if above { 1 } else { 0 })
    }
}

/// Whether two used vertices at different positions lie within `tolerance` of each other,
/// in parallel: the distinct positions sorted by cell, and each cell's positions tested
/// against one another and against the cells after it (in the sort's order) that their
/// balls reach, found by hashing (a pair in two cells is within reach of both, so each
/// pair is met once). A cell holds a bounded number of positions more than `tolerance`
/// apart, so the search is linear even when it finds no pair.
fn any_near_pair(positions: &[DVec3], used: &[bool], grid: &Grid, tolerance: f64) -> bool {
    let mut keyed: Vec<([i64; 3], [u64; 3])> = (0..positions.len())
        .into_par_iter()
        .filter(|&i| used[i])
        .map(|i| {
            let p = positions[i];
            (grid.cell_of(p), TriMesh::position_key(p))
        })
        .collect();
    keyed.par_sort_unstable();
    keyed.dedup();
    let mut starts: Vec<u32> = (0..keyed.len() as u32)
        .filter(|&k| k == 0 || keyed[k as usize - 1].0 != keyed[k as usize].0)
        .collect();
    let cells: FxHashMap<[i64; 3], u32> = starts
        .iter()
        .enumerate()
        .map(|(g, &k)| (keyed[k as usize].0, g as u32))
        .collect();
    starts.push(keyed.len() as u32);
    let group = |g: usize| &keyed[starts[g] as usize..starts[g + 1] as usize];
    let position = |key: &[u64; 3]| DVec3::from_array(key.map(f64::from_bits));
    let near = |p: DVec3, others: &[([i64; 3], [u64; 3])]| {
        others.iter().any(|(_, q)| {
            let d = (position(q) - p).length();
            d > 0.0 && d <= tolerance
        })
    };
    (0..starts.len() - 1).into_par_iter().any(|g| {
        let members = group(g);
        members.iter().enumerate().any(|(k, &(c, key))| {
            let p = position(&key);
            if near(p, &members[k + 1..]) {
                return true;
            }
            for dx in grid.reach(p.x, c[0]) {
                for dy in grid.reach(p.y, c[1]) {
                    for dz in grid.reach(p.z, c[2]) {
                        if [dx, dy, dz] <= [0, 0, 0] {
                            continue;
                        }
                        let other = [c[0] + dx, c[1] + dy, c[2] + dz];
                        if let Some(&h) = cells.get(&other) {
                            if near(p, group(h as usize)) {
                                return true;
                            }
                        }
                    }
                }
            }
            false
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn used(n: usize, t: &[[u32; 3]]) -> Vec<bool> {
        let mut u = vec![false; n];
        t.iter().flatten().for_each(|&i| u[i as usize] = true);
        u
    }

    /// The parallel test for near pairs, which lets the weld skip its sequential search,
    /// agrees with a test of every pair: points on a jittered lattice (spacing far above the
    /// tolerance, with exact copies) and, in half the trials, one near copy of a random
    /// point at a random distance up to the tolerance, often across a cell boundary.
    #[test]
    fn the_near_pair_test_agrees_with_testing_every_pair() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let tolerance = 1e-3;
        let grid = Grid::new(tolerance);
        let mut found = [0, 0];
        for trial in 0..200 {
            let mut p: Vec<DVec3> = (0..400)
                .map(|k| {
                    let lattice = DVec3::new((k % 8) as f64, ((k / 8) % 8) as f64, (k / 64) as f64);
                    let jitter = DVec3::new(rng.gen(), rng.gen(), rng.gen()) - 0.5;
                    0.01 * lattice + 0.004 * jitter
                })
                .collect();
            p.extend_from_within(0..50);
            if trial % 2 == 1 {
                let at = p[rng.gen_range(0..400)];
                let dir = DVec3::new(rng.gen(), rng.gen(), rng.gen()) - 0.5;
                p.push(at + dir.normalize() * tolerance * rng.gen_range(0.01..1.0));
            }
            let used = vec![true; p.len()];
            let brute = (0..p.len()).any(|i| {
                (i + 1..p.len()).any(|j| {
                    let d = (p[i] - p[j]).length();
                    d > 0.0 && d <= tolerance
                })
            });
            assert_eq!(
                any_near_pair(&p, &used, &grid, tolerance),
                brute,
                "trial {trial}"
            );
            found[brute as usize] += 1;
        }
        assert!(found[0] > 50 && found[1] > 50, "{found:?}");
    }

    #[test]
    fn near_copies_snap_to_the_first_and_far_ones_stay() {
        let mut p = vec![
            DVec3::ZERO,
            DVec3::new(1e-9, 0.0, 0.0),
            DVec3::X,
            DVec3::new(1.0, 3e-9, 0.0),
            DVec3::new(0.0, 2e-6, 0.0),
            DVec3::Y,
        ];
        let t = [[0, 2, 5], [1, 3, 4]];
        let moved = snap_near_duplicates(&mut p, &used(6, &t), 1e-6);
        assert_eq!(moved, 2);
        assert_eq!(p[1], DVec3::ZERO);
        assert_eq!(p[3], DVec3::X);
        assert_eq!(p[4], DVec3::new(0.0, 2e-6, 0.0), "beyond the tolerance");
    }

    #[test]
    fn a_tolerance_below_the_float_spacing_welds_nothing() {
        let mut p = vec![
            DVec3::splat(1e6),
            DVec3::splat(1e6) + DVec3::X * 1e-9,
            DVec3::ZERO,
        ];
        assert_eq!(snap_near_duplicates(&mut p, &[true; 3], 1e-20), 0);
    }

    #[test]
    fn welds_do_not_chain() {
        // 0.6 tolerance apart each: 1 snaps to 0, 2 is 1.2 from 0 and stays.
        let mut p = vec![
            DVec3::ZERO,
            DVec3::new(0.6, 0.0, 0.0),
            DVec3::new(1.2, 0.0, 0.0),
        ];
        let moved = snap_near_duplicates(&mut p, &[true; 3], 1.0);
        assert_eq!(moved, 1);
        assert_eq!(p[2].x, 1.2);
    }

    #[test]
    fn unreferenced_vertices_are_not_representatives() {
        let mut p = vec![DVec3::new(5e-7, 0.0, 0.0), DVec3::ZERO, DVec3::X, DVec3::Y];
        snap_near_duplicates(&mut p, &[false, true, true, true], 1e-6);
        assert_eq!(p[1], DVec3::ZERO);
    }

    #[test]
    fn the_earliest_representative_wins_and_copies_follow_their_first() {
        // 1 is within the tolerance of both representatives 0 and 2 (0.9 from each); 0 is
        // earlier in the file, though 2 lies in the grid cell searched first.
        let mut p = vec![
            DVec3::new(1.8, 0.0, 0.0),
            DVec3::new(0.9, 0.0, 0.0),
            DVec3::ZERO,
            DVec3::new(0.9, 0.0, 0.0),
        ];
        let mut q = p.clone();
        q[2] = DVec3::new(0.0, 5.0, 0.0);
        let moved = snap_near_duplicates(&mut p, &[true; 4], 1.0);
        assert_eq!(moved, 2);
        assert_eq!(p[1], DVec3::new(1.8, 0.0, 0.0));
        // The copy 3 of 1 goes where 1 went, so the exact weld makes them one vertex.
        assert_eq!(p[3], p[1]);
        // Without the competing representative the result is the same.
        snap_near_duplicates(&mut q, &[true; 4], 1.0);
        assert_eq!((q[1], q[3]), (p[1], p[3]));
    }
}
