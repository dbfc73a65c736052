//! Crossing curves of two patches: seeded on a grid, traced by predictor–corrector.
//!
//! Seeds: for each pair of leaves whose boxes overlap, a grid of [`SEED_CELLS`] cells along
//! the longest side of the overlap; a cell
//! where both patches' (extended) functions change sign at its corners may hold their
//! crossing, and its center is projected onto both zero sets by Gauss–Newton. Each seed is
//! traced by [`crate::implicit::crease_curves`]' tracer unless an earlier trace passed it.

use glam::DVec3;

use super::clip::{Candidate, On};
use super::{Ctx, SEED_CELLS};
use crate::implicit::crease_curves::{near_polyline, newton2, trace, Grid, TwoSheets};
use crate::surface::Aabb;

/// The crossing curves of every pair of patches of different leaves (unclipped). Each pair
/// of leaves whose boxes overlap is seeded on a grid over the overlap, so a small primitive
/// gets cells of its own size.
pub(super) fn crossings(ctx: &Ctx<'_>) -> Vec<Candidate> {
    let boxes: Vec<Aabb> = (0..ctx.leaves.len()).map(|i| ctx.leaf_box(i)).collect();
    let mut out = Vec::new();
    for i in 0..ctx.leaves.len() {
        for j in i + 1..ctx.leaves.len() {
            let (a, b) = (&boxes[i], &boxes[j]);
            let (lo, hi) = (a.min.max(b.min), a.max.min(b.max));
            if !lo.cmple(hi).all() {
                continue;
            }
            let grid = Grid::new(
                &Aabb { min: lo, max: hi }.expanded(0.02 * ctx.diag),
                SEED_CELLS,
            );
            let of = |leaf: usize| -> Vec<(usize, Vec<u32>)> {
                (0..ctx.patches.len())
                    .filter(|&p| ctx.patches[p].leaf == leaf)
                    .map(|p| (p, grid.sign_change_cells(|x| ctx.value(p, x))))
                    .collect()
            };
            let (ps, qs) = (of(i), of(j));
            for (p, cells_p) in &ps {
                for (q, cells_q) in &qs {
                    trace_pair(ctx, &grid, (*p, *q), &common(cells_p, cells_q), &mut out);
                }
            }
        }
    }
    out
}

/// Traces the crossings of patches `p` and `q` from the seed cells `cells` of `grid`.
fn trace_pair(
    ctx: &Ctx<'_>,
    grid: &Grid,
    (p, q): (usize, usize),
    cells: &[u32],
    out: &mut Vec<Candidate>,
) {
    let mut traced: Vec<Vec<DVec3>> = Vec::new();
    for &cell in cells {
        let pair = ctx.pair(p, q);
        let Some(seed) = newton2(&pair, grid.center(cell), ctx.diag) else {
            continue;
        };
        // A seed far from its cell belongs to another cell's search.
        if seed.distance(grid.center(cell)) > 2.0 * grid.cell.max_element() {
            continue;
        }
        let near = 1e-4 * ctx.diag;
        if traced.iter().any(|t| near_polyline(t, seed, near)) {
            continue;
        }
        let bounds = ctx.bbox.expanded(0.05 * ctx.diag);
        let (points, closed) = trace(&pair, seed, &bounds, ctx.diag);
        if points.len() < 2 {
            continue;
        }
        traced.push(points.clone());
        out.push(Candidate {
            points,
            closed,
            on: On::Crossing { p, q },
        });
    }
}

/// Two patches as the sheets of a crossing.
pub(super) struct PatchPair<'a, 'b> {
    ctx: &'a Ctx<'b>,
    p: usize,
    q: usize,
}

impl TwoSheets for PatchPair<'_, '_> {
    fn values(&self, x: DVec3) -> [f64; 2] {
        [self.ctx.value(self.p, x), self.ctx.value(self.q, x)]
    }
    fn gradients(&self, x: DVec3) -> [DVec3; 2] {
        [self.ctx.gradient(self.p, x), self.ctx.gradient(self.q, x)]
    }
}

impl<'b> Ctx<'b> {
    /// Patches `p` and `q` as two sheets.
    pub(super) fn pair(&self, p: usize, q: usize) -> PatchPair<'_, 'b> {
        PatchPair { ctx: self, p, q }
    }
}

/// The common entries of two sorted lists.
fn common(a: &[u32], b: &[u32]) -> Vec<u32> {
    let (mut i, mut j, mut out) = (0, 0, Vec::new());
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                out.push(a[i]);
                i += 1;
                j += 1;
            }
        }
    }
    out
}
