//! Welding vertices that should be one but differ by rounding.
//!
//! CAD exporters write a vertex once per face that uses it, each copy computed
//! and rounded on its own, so copies differ in the last digits (about 1e-12 of
//! the part's size for doubles, one f32 step for binary STL). An exact weld
//! leaves those copies apart and the mesh reads as hundreds of open edges.

use std::collections::hash_map::Entry;

use glam::DVec3;
use mesh::TriMesh;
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
    // Cells four tolerances wide: a ball of the tolerance reaches into a neighbouring cell
    // only across a face it lies within the tolerance of, so most searches read one cell.
    let cell_size = 4.0 * tolerance;
    let cell_of = |p: DVec3| {
        let c = (p / cell_size).floor();
        [c.x as i64, c.y as i64, c.z as i64]
    };
    // The cell offsets along one axis the ball around coordinate `x` (in cell `c`) reaches.
    // The rounding of the cell bounds is below a quarter tolerance (the guard above), so a
    // reach of 1.25 tolerances never misses a cell the ball meets.
    let r = 1.25 * tolerance;
    let reach = |x: f64, c: i64| {
        let lo = c as f64 * cell_size;
        let below = x - r < lo;
        let above = x + r >= lo + cell_size;
        (if below { -1 } else { 0 })..=(if above { 1 } else { 0 })
    };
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
                let c = cell_of(p);
                let mut rep: Option<u32> = None;
                for dx in reach(p.x, c[0]) {
                    for dy in reach(p.y, c[1]) {
                        for dz in reach(p.z, c[2]) {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn used(n: usize, t: &[[u32; 3]]) -> Vec<bool> {
        let mut u = vec![false; n];
        t.iter().flatten().for_each(|&i| u[i as usize] = true);
        u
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
