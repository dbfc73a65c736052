//! Crossing curves of two patches: seeded on a grid, traced by predictor–corrector.
//!
//! Seeds: for each pair of leaves whose boxes overlap, a grid of [`SEED_CELLS`] cells along
//! the longest side of the overlap; a cell
//! where both patches' (extended) functions change sign at its corners may hold their
//! crossing, and its center is projected onto both zero sets by Gauss–Newton. Tracing from
//! a seed steps along the tangent `∇p × ∇q`, projects back onto both zero sets, and shortens
//! the step when the projection fails or the tangent turns by more than [`MAX_TURN_DEG`]
//! (the polyline then follows the curve to a small fraction of its radius of curvature:
//! protection places its balls on the polyline). A trace ends when it comes back to its
//! seed (a closed curve), leaves the bbox, or the patches meet tangentially; an open trace
//! is traced from the seed the other way too.

use glam::DVec3;
use mesh::geometry::segment_distance;

use super::clip::{Candidate, On};
use super::{Ctx, SEED_CELLS};
use crate::surface::Aabb;

/// Largest turn of the tangent between consecutive points of a trace.
const MAX_TURN_DEG: f64 = 2.0;
/// Longest step of a trace, as a fraction of the bbox diagonal.
const MAX_STEP: f64 = 1.0 / 300.0;
/// Steps of one trace at most (a safeguard: a trace across the bbox takes ~300 at full step).
const MAX_STEPS: usize = 200_000;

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
            let grid = Grid::new(&Aabb { min: lo, max: hi }.expanded(0.02 * ctx.diag));
            let of = |leaf: usize| -> Vec<(usize, Vec<u32>)> {
                (0..ctx.patches.len())
                    .filter(|&p| ctx.patches[p].leaf == leaf)
                    .map(|p| (p, grid.sign_change_cells(ctx, p)))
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
        let Some(seed) = ctx.newton2(p, q, grid.center(cell)) else {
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
        let (points, closed) = trace(ctx, p, q, seed);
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

/// A seeding grid over a box: [`SEED_CELLS`] cells along its longest side.
struct Grid {
    min: DVec3,
    cell: DVec3,
    n: [usize; 3],
}

impl Grid {
    fn new(b: &Aabb) -> Self {
        let ext = b.max - b.min;
        let h = ext.max_element().max(f64::MIN_POSITIVE) / SEED_CELLS as f64;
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

    fn node(&self, i: usize, j: usize, k: usize) -> DVec3 {
        self.min + DVec3::new(i as f64, j as f64, k as f64) * self.cell
    }

    fn center(&self, cell: u32) -> DVec3 {
        let c = cell as usize;
        let (i, j, k) = (
            c % self.n[0],
            (c / self.n[0]) % self.n[1],
            c / (self.n[0] * self.n[1]),
        );
        self.node(i, j, k) + 0.5 * self.cell
    }

    /// The cells (sorted) where patch `p`'s function changes sign at the corners.
    fn sign_change_cells(&self, ctx: &Ctx<'_>, p: usize) -> Vec<u32> {
        let [nx, ny, nz] = self.n;
        let (mx, my) = (nx + 1, ny + 1);
        let mut values = Vec::with_capacity(mx * my * (nz + 1));
        for k in 0..=nz {
            for j in 0..=ny {
                for i in 0..=nx {
                    values.push(ctx.value(p, self.node(i, j, k)));
                }
            }
        }
        let mut out = Vec::new();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                    for c in 0..8 {
                        let (di, dj, dk) = (c & 1, (c >> 1) & 1, c >> 2);
                        let v = values[(i + di) + mx * ((j + dj) + my * (k + dk))];
                        lo = lo.min(v);
                        hi = hi.max(v);
                    }
                    if lo <= 0.0 && hi >= 0.0 {
                        out.push((i + nx * (j + ny * k)) as u32);
                    }
                }
            }
        }
        out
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

/// Whether `x` is within `d` of the polyline `points` (its segments, open).
fn near_polyline(points: &[DVec3], x: DVec3, d: f64) -> bool {
    points
        .windows(2)
        .any(|w| segment_distance(w[0], w[1], x) < d)
        || points.iter().any(|p| p.distance(x) < d)
}

impl Ctx<'_> {
    /// Gauss–Newton projection of `x` onto both patches' zero sets (the minimum-norm step
    /// `x ← x − Jᵀ(JJᵀ)⁻¹ r` for the residual `r = (p(x), q(x))`); `None` when it does not
    /// converge or the patches are tangent there.
    pub(super) fn newton2(&self, p: usize, q: usize, mut x: DVec3) -> Option<DVec3> {
        let goal = 1e-14 * self.diag;
        for _ in 0..40 {
            let (rp, rq) = (self.value(p, x), self.value(q, x));
            if !(rp.is_finite() && rq.is_finite()) {
                return None;
            }
            if rp.abs().max(rq.abs()) <= goal {
                return Some(x);
            }
            let (gp, gq) = (self.gradient(p, x), self.gradient(q, x));
            let (a, b, d) = (gp.dot(gp), gp.dot(gq), gq.dot(gq));
            let det = a * d - b * b;
            if !(det > 1e-12 * a * d) {
                return None;
            }
            let lp = (d * rp - b * rq) / det;
            let lq = (a * rq - b * rp) / det;
            let step = lp * gp + lq * gq;
            if step.length() > 0.1 * self.diag {
                return None;
            }
            x -= step;
        }
        let (rp, rq) = (self.value(p, x), self.value(q, x));
        (rp.abs().max(rq.abs()) <= 1e3 * goal).then_some(x)
    }

    /// The unit tangent `∇p × ∇q` at `x`, `None` where the patches are (nearly) tangent.
    fn tangent(&self, p: usize, q: usize, x: DVec3) -> Option<DVec3> {
        let gp = self.gradient(p, x).normalize_or_zero();
        let gq = self.gradient(q, x).normalize_or_zero();
        let t = gp.cross(gq);
        (t.length() > 1e-6).then(|| t.normalize())
    }
}

/// The crossing of patches `p` and `q` through `seed`: its points and whether it closes.
fn trace(ctx: &Ctx<'_>, p: usize, q: usize, seed: DVec3) -> (Vec<DVec3>, bool) {
    let Some(t0) = ctx.tangent(p, q, seed) else {
        return (Vec::new(), false);
    };
    let bounds = ctx.bbox.expanded(0.05 * ctx.diag);
    let (forward, closed) = march(ctx, p, q, seed, t0, &bounds);
    if closed {
        return (forward, true);
    }
    let (mut backward, _) = march(ctx, p, q, seed, -t0, &bounds);
    backward.reverse();
    backward.pop();
    backward.extend(forward);
    (backward, false)
}

/// One direction of [`trace`]: from `start` along `dir` first.
fn march(
    ctx: &Ctx<'_>,
    p: usize,
    q: usize,
    start: DVec3,
    dir: DVec3,
    bounds: &Aabb,
) -> (Vec<DVec3>, bool) {
    let h_max = MAX_STEP * ctx.diag;
    let h_min = 1e-7 * ctx.diag;
    let cos_turn = MAX_TURN_DEG.to_radians().cos();
    let mut points = vec![start];
    let (mut x, mut t) = (start, dir);
    let mut h = h_max;
    let mut travelled = 0.0;
    for _ in 0..MAX_STEPS {
        // Predict, correct, and check; halve the step until it passes.
        let next =
            loop {
                let y = ctx.newton2(p, q, x + h * t);
                let ty = y.and_then(|y| ctx.tangent(p, q, y)).map(|ty| {
                    if ty.dot(t) < 0.0 {
                        -ty
                    } else {
                        ty
                    }
                });
                if let (Some(y), Some(ty)) = (y, ty) {
                    let d = y.distance(x);
                    if d > 0.5 * h && d < 1.5 * h && ty.dot(t) >= cos_turn {
                        break Some((y, ty));
                    }
                }
                h *= 0.5;
                if h < h_min {
                    break None;
                }
            };
        let Some((y, ty)) = next else {
            return (points, false);
        };
        if travelled > 4.0 * h && segment_distance(x, y, start) < 0.1 * h {
            return (points, true);
        }
        travelled += y.distance(x);
        points.push(y);
        if !bounds.contains(y) {
            return (points, false);
        }
        if ty.dot(t) > (0.25 * MAX_TURN_DEG).to_radians().cos() {
            h = (1.5 * h).min(h_max);
        }
        (x, t) = (y, ty);
    }
    (points, false)
}
