//! Cone points of an expression's surface: isolated points where the surface is not smooth
//! and no crease passes, such as the apex of `sqrt(x^2 + y^2) - (1 - z)`, where `sqrt`'s
//! argument is zero. No kink makes them, so the sheets of [`super`] do not see them; they are
//! corners for protection (a ball there makes the apex an output vertex instead of a blunt cap
//! at the minimum size).
//!
//! # Method
//!
//! Near a regular point the field is smooth, so its gradient's direction varies by about
//! s × curvature over a cell of side s and the variation vanishes as cells shrink. At a cone
//! point `a` the field is homogeneous to first order (`f(a + t d) ≈ t φ(d)`), so the
//! gradient at the corners of a cell around `a` depends only on their directions from `a`:
//! its spread stays what it is at every scale.
//!
//! * **Seeds.** The seed grid's cells that the surface may pass through (their corners'
//!   values change sign, or the smallest is within a diagonal at the steepest slope along their
//!   edges and the expression's interval range over the cell holds 0: a thin tip pokes
//!   through cells without putting a corner inside the solid) whose
//!   corner normals, by differences of the grid's values, spread by more than half the feature
//!   angle, unless a traced crease crosses it or a neighbour (the crease would be followed
//!   here cell by cell for nothing), and where a function of the expression may be evaluated
//!   where it is not smooth ([`Expr::may_be_singular`]: `sqrt`'s argument may be 0 or less in
//!   the cell). Elsewhere the field is smooth off its kinks and a spread of normals is
//!   curvature: on a sphere with bumps at the grid's scale every surface cell spread by more
//!   than 30° and was followed down for nothing.
//! * **Descent.** From each seed, cells are halved level by level, keeping the children that
//!   may hold the surface and may be singular (as above) whose corner normals spread by more
//!   than half the feature angle and by at least [`KEPT_SPREAD`] of their parent's, down to
//!   [`FINEST`] of the diagonal.
//!   A smooth patch dies out within a few levels; a cone point keeps a bounded cluster of cells
//!   around it, whose extent shrinks with the cells; along a curve where the field is not
//!   smooth (`sqrt(x^2)`: a crease no kink makes) the kept cells keep the curve's length and
//!   are dropped once they are more than [`MAX_EXTENT`] cells across (or more than
//!   [`MAX_CELLS`]).
//! * **Test.** A cluster's center is searched again from a box of two seed cells centred on
//!   it: a seed cell that a crease only touches at a corner keeps a cluster there as a cone
//!   point does, but from the centred box the crease is followed across and the search gives
//!   up. What remains is a cone point when, on a small sphere around it ([`PROBE`]), the
//!   inside and the outside are one region each (not where two cones meet at their tips, or
//!   two solids touch) and the surface's normals differ by more than the feature angle, as a
//!   crease's sides must.
//!
//! # Limits
//!
//! A cone point on a traced crease, or within [`PROBE`] of a corner, is not added (the curve's
//! or corner's balls cover it), nor is one within a seed cell of a traced crease. Only
//! expressions with functions that are not smooth everywhere are searched
//! ([`Expr::has_singular_functions`]); the critical points of a smooth field on its zero set
//! (the double cone `x^2 + y^2 - z^2`) are not cone points here: no manifold follows them. The
//! point is found to within about ten times [`FINEST`] of the diagonal.

use glam::DVec3;
use mesh::geometry::fibonacci_sphere;
use rayon::prelude::*;

use super::super::crease_curves::{near_polyline, Grid};
use super::{cells_total, central_gradient, Ctx};
#[cfg(doc)]
use crate::implicit::expr::Expr;
use crate::surface::Aabb;

/// Cells a search from one seed cell keeps per level at most; beyond, it follows a curve or
/// a surface, not a point (a cone point keeps a few dozen).
const MAX_CELLS: usize = 512;

/// The share of its parent's spread of normals a kept cell must keep: on a smooth patch the
/// spread halves with the cell; a child that has a cone point at a corner sees it from one
/// side only and keeps about 0.6 of it.
const KEPT_SPREAD: f64 = 0.55;

/// Cells across a kept group at most (see [`compact_groups`]): a needle of half-angle α keeps
/// up to about 1.5 / tan α + 1 along its axis (17 at 5°). A curve spans its seed cell, 2^L
/// cells at level L, so it is dropped at level 5 all the same.
const MAX_EXTENT: f64 = 24.0;

/// Side of the cells where the search stops, as a fraction of the bbox diagonal.
const FINEST: f64 = 1e-8;

/// Radius of the sphere on which a candidate's normals are sampled, as a fraction of the
/// bbox diagonal: far above [`FINEST`] (where the candidate is known to), far below any
/// meshing size.
pub(super) const PROBE: f64 = 1e-4;

/// Directions in which normals are sampled on that sphere.
const PROBE_DIRECTIONS: usize = 96;

/// Directions in which the inside and outside are sampled on that sphere (a tip of
/// half-angle 5° still holds one or two).
const SHEET_DIRECTIONS: usize = 800;

/// Normals on the seed grid, from its node values alone.
struct NodeNormals<'a> {
    grid: &'a Grid,
    values: &'a [f64],
}

impl NodeNormals<'_> {
    /// The normal at node `n` by differences of its neighbours' values (one-sided at the
    /// grid's boundary), if they are numbers and not all equal.
    fn at(&self, n: usize) -> Option<DVec3> {
        let g = self.grid;
        let m = g.n.map(|c| c + 1);
        let ijk = [n % m[0], (n / m[0]) % m[1], n / (m[0] * m[1])];
        let stride = [1, m[0], m[0] * m[1]];
        let mut grad = [0.0; 3];
        for a in 0..3 {
            let lo = if ijk[a] > 0 { n - stride[a] } else { n };
            let hi = if ijk[a] + 1 < m[a] { n + stride[a] } else { n };
            let steps = (hi - lo) / stride[a];
            grad[a] = (self.values[hi] - self.values[lo]) / (steps as f64 * g.cell[a]);
        }
        unit(DVec3::from_array(grad))
    }
}

/// What the values `v` at the corners (bits x, y, z) of a box of side `size` say of the
/// surface in it.
#[derive(PartialEq)]
enum Corners {
    /// They change sign: it passes through.
    Cross,
    /// The smallest is within a diagonal at the steepest slope along the box's edges: it may
    /// pass (a thin tip pokes through boxes without putting a corner inside the solid).
    Near,
    /// Neither.
    Far,
}

/// See [`Corners`]. Values that are not numbers are left out (`sqrt` of a sum that rounds
/// below zero on a cone's axis).
fn corners_say(v: &[f64; 8], size: DVec3) -> Corners {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.iter().filter(|x| x.is_finite()) {
        lo = lo.min(*x);
        hi = hi.max(*x);
    }
    if lo <= 0.0 && hi >= 0.0 {
        return Corners::Cross;
    }
    let mut slope = 0.0f64;
    for k in 0..8 {
        for a in 0..3 {
            if k & (1 << a) == 0 {
                let d = (v[k | (1 << a)] - v[k]).abs() / size[a];
                if d.is_finite() {
                    slope = slope.max(d);
                }
            }
        }
    }
    if lo.abs().min(hi.abs()) <= slope * size.length() {
        Corners::Near
    } else {
        Corners::Far
    }
}

/// `g` scaled to unit length, if it is a nonzero finite vector.
fn unit(g: DVec3) -> Option<DVec3> {
    let l = g.length();
    (l > 0.0 && l.is_finite()).then(|| g / l)
}

/// The corner `k` (bits x, y, z) of the unit cube.
fn corner(k: usize) -> DVec3 {
    DVec3::new((k & 1) as f64, ((k >> 1) & 1) as f64, (k >> 2) as f64)
}

/// Whether two of `normals` differ by more than the angle of cosine `cos`.
fn spread_beyond(normals: &[Option<DVec3>], cos: f64) -> bool {
    spread(normals) > cos.clamp(-1.0, 1.0).acos()
}

/// The largest angle between two of `normals` (0 for fewer than two).
fn spread(normals: &[Option<DVec3>]) -> f64 {
    let n: Vec<DVec3> = normals.iter().flatten().copied().collect();
    let mut min_dot = 1.0f64;
    for i in 0..n.len() {
        for j in i + 1..n.len() {
            min_dot = min_dot.min(n[i].dot(n[j]));
        }
    }
    min_dot.clamp(-1.0, 1.0).acos()
}

impl Ctx<'_> {
    /// The cone points of the surface (see the module docs), from the seed grid's node
    /// `values` and the cells `crossed` by traced creases.
    pub(super) fn cone_points(&self, grid: &Grid, values: &[f64], crossed: &[bool]) -> Vec<DVec3> {
        let cos_half = (0.5 * self.angle).cos();
        let node_normals = NodeNormals { grid, values };
        let found: Vec<DVec3> = (0..cells_total(grid) as u32)
            .into_par_iter()
            .filter_map(|c| {
                let nodes = grid.cell_nodes(c);
                let min = grid.node_at(nodes[0]);
                (self.may_hold_surface(&nodes.map(|n| values[n]), min, grid.cell)
                    && !grid.near_crossed(c, crossed)
                    && spread_beyond(&nodes.map(|n| node_normals.at(n)), cos_half)
                    && self.may_be_singular(min, grid.cell))
                .then_some(min)
            })
            .flat_map_iter(|min| self.descend(min, grid.cell, cos_half))
            .collect();
        let mut distinct: Vec<DVec3> = Vec::new();
        for p in found {
            if distinct.iter().all(|q| q.distance(p) > PROBE * self.diag) {
                distinct.push(p);
            }
        }
        // A seed cell that a crease only touches at a corner keeps a cluster at that point as
        // a cone point does; searched again from a box centred on it, the crease is followed
        // across the box until the search gives up.
        distinct
            .into_par_iter()
            .filter_map(|p| {
                let again = self.descend(p - grid.cell, 2.0 * grid.cell, cos_half);
                let nearest = again
                    .into_iter()
                    .min_by(|a, b| a.distance(p).total_cmp(&b.distance(p)))?;
                (nearest.distance(p) < PROBE * self.diag
                    && self.one_sheet_around(nearest)
                    && self.normals_around_spread(nearest))
                .then_some(nearest)
            })
            .collect()
    }

    /// Whether the surface may pass through the box at `min` of side `size` whose corners
    /// (bits x, y, z) have the values `v`: they change sign, or they are near it and the
    /// expression's range over the box holds 0 (a slope that is infinite somewhere, as
    /// `sqrt(abs(x))`'s, makes every corner near).
    fn may_hold_surface(&self, v: &[f64; 8], min: DVec3, size: DVec3) -> bool {
        match corners_say(v, size) {
            Corners::Cross => true,
            Corners::Far => false,
            Corners::Near => {
                let r = self.expr.range(&Aabb {
                    min,
                    max: min + size,
                });
                r.lo <= 0.0 && r.hi >= 0.0
            }
        }
    }

    /// Whether a function of the expression may be evaluated where it is not smooth in the box
    /// at `min` of side `size` ([`Expr::may_be_singular`]): elsewhere the field is smooth off
    /// its kinks, and a spread of normals there is curvature, not a cone point.
    fn may_be_singular(&self, min: DVec3, size: DVec3) -> bool {
        self.expr.may_be_singular(&Aabb {
            min,
            max: min + size,
        })
    }

    /// The normal at `x` (where the value is `v`) by forward differences of step `h`.
    fn forward_normal(&self, x: DVec3, v: f64, h: f64) -> Option<DVec3> {
        let d = |e: DVec3| (self.expr.eval(x + h * e) - v) / h;
        unit(DVec3::new(d(DVec3::X), d(DVec3::Y), d(DVec3::Z)))
    }

    /// The expression's gradient at `x` by central differences of step `h`.
    fn gradient_with(&self, x: DVec3, h: f64) -> DVec3 {
        central_gradient(|p| self.expr.eval(p), x, h)
    }

    /// The centers of the clusters of cells that the search from the cell at `min` of side
    /// `size` keeps at the finest level (none when it dies out or follows a curve).
    fn descend(&self, min: DVec3, mut size: DVec3, cos_half: f64) -> Vec<DVec3> {
        let half = cos_half.acos();
        let finest = FINEST * self.diag;
        let mut cells = vec![min];
        while size.max_element() > finest {
            size *= 0.5;
            let h = 1e-3 * size.min_element();
            let mut next = Vec::new();
            for &c in &cells {
                // The values on the 3 × 3 × 3 lattice of the children's corners; normals
                // only where a child may hold the surface.
                let at_lattice = |k: usize| {
                    c + DVec3::new((k % 3) as f64, ((k / 3) % 3) as f64, (k / 9) as f64) * size
                };
                let values: [f64; 27] = std::array::from_fn(|k| self.expr.eval(at_lattice(k)));
                let mut normals: [Option<Option<DVec3>>; 27] = [None; 27];
                let mut normal = |i: usize| {
                    *normals[i]
                        .get_or_insert_with(|| self.forward_normal(at_lattice(i), values[i], h))
                };
                // On a smooth patch the spread halves with the cell; around a cone point it
                // stays (less where the point is at a child's corner and the child sees it
                // from one side only: about 0.6 of it around a cone's tip).
                let outer = [0, 2, 6, 8, 18, 20, 24, 26].map(&mut normal);
                let floor = half.max(KEPT_SPREAD * spread(&outer));
                for child in 0..8 {
                    let at = corner(child);
                    let index: [usize; 8] = std::array::from_fn(|k| {
                        let ijk = at + corner(k);
                        ijk.x as usize + 3 * ijk.y as usize + 9 * ijk.z as usize
                    });
                    let child = c + at * size;
                    if !self.may_hold_surface(&index.map(|i| values[i]), child, size)
                        || !self.may_be_singular(child, size)
                    {
                        continue;
                    }
                    let of_child = index.map(&mut normal);
                    if spread(&of_child) > floor {
                        next.push(child);
                    }
                }
                if next.len() > MAX_CELLS {
                    return Vec::new();
                }
            }
            // Around a cone point the kept cells shrink with the level; along a curve they
            // keep its length.
            let next = compact_groups(next, size);
            if next.is_empty() {
                return Vec::new();
            }
            cells = next;
        }
        groups(&cells, size)
            .into_iter()
            .map(|g| g.iter().map(|&i| cells[i] + 0.5 * size).sum::<DVec3>() / g.len() as f64)
            .collect()
    }

    /// Whether the surface is one sheet around `a`: on a small sphere around it, the points
    /// inside the solid are one region and the points outside another, as around a cone's
    /// tip. Where two cones meet at their tips (`sqrt(x^2 + y^2) - abs(z)`), or two solids
    /// touch at a point, the inside or the outside is two regions: no manifold follows the
    /// surface there, and a corner would only pin both sheets to one vertex.
    fn one_sheet_around(&self, a: DVec3) -> bool {
        let rho = PROBE * self.diag;
        let directions: Vec<DVec3> = fibonacci_sphere(SHEET_DIRECTIONS).collect();
        let inside: Vec<Option<bool>> = directions
            .iter()
            .map(|&d| {
                let v = self.expr.eval(a + rho * d);
                v.is_finite().then_some(v < 0.0)
            })
            .collect();
        // Neighbours on the sphere: within 1.6 times the samples' mean spacing.
        let reach = 1.6 * (4.0 * std::f64::consts::PI / SHEET_DIRECTIONS as f64).sqrt();
        let mut group: Vec<usize> = (0..directions.len()).collect();
        for i in 0..directions.len() {
            for j in i + 1..directions.len() {
                if inside[i].is_some()
                    && inside[i] == inside[j]
                    && directions[i].distance(directions[j]) < reach
                {
                    let (a, b) = (root(&mut group, i), root(&mut group, j));
                    group[a.max(b)] = a.min(b);
                }
            }
        }
        [true, false].iter().all(|&side| {
            let mut roots: Vec<usize> = (0..directions.len())
                .filter(|&i| inside[i] == Some(side))
                .map(|i| root(&mut group, i))
                .collect();
            roots.sort_unstable();
            roots.dedup();
            roots.len() <= 1
        })
    }

    /// Whether the surface's normals on a small sphere around `a` differ by more than the
    /// feature angle: points in [`PROBE_DIRECTIONS`] directions at [`PROBE`] × the diagonal,
    /// projected onto the surface by Newton steps along the gradient.
    fn normals_around_spread(&self, a: DVec3) -> bool {
        let rho = PROBE * self.diag;
        let h = 1e-3 * rho;
        let normals: Vec<Option<DVec3>> = fibonacci_sphere(PROBE_DIRECTIONS)
            .map(|d| {
                let mut p = a + rho * d;
                for _ in 0..16 {
                    let g = self.gradient_with(p, h);
                    let (v, gg) = (self.expr.eval(p), g.length_squared());
                    if !(gg > 0.0 && gg.is_finite() && v.is_finite()) {
                        return None;
                    }
                    if v.abs() <= 1e-6 * rho * gg.sqrt() {
                        let d = p.distance(a);
                        return (d > 0.2 * rho && d < 5.0 * rho)
                            .then(|| unit(self.gradient_with(p, h)))
                            .flatten();
                    }
                    p -= (v / gg) * g;
                }
                None
            })
            .collect();
        spread_beyond(&normals, self.cos_angle)
    }
}

/// The root of `i`'s group in the union-find forest `group` (halving the path).
fn root(group: &mut [usize], mut i: usize) -> usize {
    while group[i] != i {
        group[i] = group[group[i]];
        i = group[i];
    }
    i
}

/// The groups of `cells` (minimum corners, side `size`) that touch one another, transitively,
/// as indices into `cells`.
fn groups(cells: &[DVec3], size: DVec3) -> Vec<Vec<usize>> {
    let reach = 1.01 * size.length();
    let mut group: Vec<usize> = (0..cells.len()).collect();
    for i in 0..cells.len() {
        for j in i + 1..cells.len() {
            if cells[i].distance(cells[j]) <= reach {
                let (a, b) = (root(&mut group, i), root(&mut group, j));
                group[a.max(b)] = a.min(b);
            }
        }
    }
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); cells.len()];
    for i in 0..cells.len() {
        let r = root(&mut group, i);
        members[r].push(i);
    }
    members.retain(|m| !m.is_empty());
    members
}

/// The cells of `cells` (minimum corners, side `size`) in groups at most [`MAX_EXTENT`] cells
/// across: a group that a cone point keeps shrinks with its cells, one along a curve does not.
fn compact_groups(cells: Vec<DVec3>, size: DVec3) -> Vec<DVec3> {
    let across = |members: &mut dyn Iterator<Item = DVec3>| {
        let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for c in members {
            lo = lo.min(c);
            hi = hi.max(c);
        }
        ((hi - lo) / size).max_element() + 1.0
    };
    if across(&mut cells.iter().copied()) <= MAX_EXTENT {
        return cells;
    }
    groups(&cells, size)
        .into_iter()
        .filter(|g| across(&mut g.iter().map(|&i| cells[i])) <= MAX_EXTENT)
        .flatten()
        .map(|i| cells[i])
        .collect()
}

/// Whether `p` lies on one of `curves` or near one of `corners`, within `d`.
pub(super) fn covered(p: DVec3, curves: &[mesh::FeatureCurve], corners: &[DVec3], d: f64) -> bool {
    corners.iter().any(|c| c.distance(p) < d)
        || curves.iter().any(|c| {
            let mut points = c.points.clone();
            if c.closed {
                points.push(points[0]);
            }
            near_polyline(&points, p, d)
        })
}
