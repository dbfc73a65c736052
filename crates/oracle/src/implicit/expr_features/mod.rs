//! Sharp features of an expression's zero set, as [`mesh::Features`] for protection.
//!
//! An expression is smooth except at its *kinks* — `abs`, `min`, `max` and `clamp` — so its
//! surface is made of smooth *sheets*: the zero sets of the expression with every kink's
//! branch fixed ([`Expr::eval_forced`]). `max(abs(x), abs(y), abs(z)) - 0.5` has six sheets
//! (`x - 0.5`, `-x - 0.5`, ...), the faces of a cube. A crease is where two sheets meet on
//! the surface at an angle: there the surface passes from one to the other.
//!
//! # Method
//!
//! * **Seeds.** On a grid of [`SEED_CELLS`] cells along the bbox's longest side, the cells
//!   the expression changes sign in whose corners lie on different sheets (a crease lies where
//!   a kink switches) are searched: where the surface crosses their edges (by linear
//!   interpolation) the branches that hold there say which sheets it is on. For each pair of
//!   different sheets, the cell's center is projected onto both by Gauss–Newton (sheets that
//!   are the same function, as when only a kink that does not decide the value differs, fail
//!   here at once); the point is a seed where it is a crease.
//! * **Traces.** A seed is traced on the two sheets' extensions (the shared tracer of
//!   [`super::crease_curves`]), unless an earlier trace passed it. Seeds are found in chunks
//!   of cells in parallel, traces made in order between chunks.
//! * **Cuts.** A traced curve is kept where it is on the surface (the expression is zero
//!   there, not just the two sheets), where each sheet is the surface on exactly one side
//!   (probed a hair away, the surface being where the expression is zero with the outside
//!   just beyond the sheet: a sheet on both sides is a seam of coplanar pieces, on neither a
//!   crossing inside the solid or a face shared by two operands), and where the sheets' normals differ by more than a quarter
//!   of the feature angle; a kept piece must be sharper than the feature angle somewhere, as
//!   for SDF trees. It is cut where that changes, by bisection: three sheets meeting at a
//!   corner end their three creases there exactly.
//!
//! Values are divided by the gradient's norm (finite differences), so an expression that is
//! not a distance (`x^2 + y^2 - 1`) has the same tolerances as one that is.
//!
//! # Limits
//!
//! A crease loop that fits in one seed cell may be missed, and a crease whose two sheets meet
//! tangentially is not traced. A cell that a traced crease crosses is not seeded again, so a
//! crease that only runs through cells other creases cross (shorter than a cell or two, next to
//! them) may be missed too. Non-smooth functions other than the kinks (`floor`, `sign`,
//! `%`, ...) are not split into sheets: their creases and jumps are not found.

mod cone_points;

use std::hash::{Hash, Hasher};

use glam::DVec3;
use mesh::Features;
use rayon::prelude::*;

use super::crease_curves::{
    assemble, cut_to, near_polyline, newton2, trace, Grid, Keep, Piece, TwoSheets,
};
use super::expr::Expr;
use crate::surface::Aabb;

/// Grid cells along the bbox's longest side, for seeding creases.
pub const SEED_CELLS: usize = 64;

/// Spacing of the points where traced curves are tested, as a fraction of the bbox diagonal.
const SAMPLING: f64 = 1e-3;

/// Bisection steps for a cut: a segment of at most [`SAMPLING`] × the diagonal halved to
/// 2^-36 of that, below the tolerances.
const BISECTIONS: usize = 36;

/// Seed cells handled at once (in parallel) between rounds of tracing.
const SEED_CHUNK: usize = 2048;

/// How far beyond a sheet, as a fraction of the probe's step along it, the outside is looked
/// for (see `Pair::one_side`).
const OUTWARD_PROBE: f64 = 0.05;

/// Distinct sheet pairs tried per seed cell at most (a cell at a corner of n sheets has
/// n(n-1)/2 pairs; more are the same creases again).
const PAIRS_PER_CELL: usize = 6;

impl Expr {
    /// The sharp features of the surface `self = 0` within `bbox`: the curves where two of
    /// its smooth sheets meet on the surface with normals that differ by more than
    /// `angle_deg` somewhere (0° flat, 180° a knife edge, as [`mesh::detect_features`]),
    /// ends of curves as corners shared bitwise. Empty for an expression without kinks. See
    /// the module docs for the method and its limits.
    ///
    /// ```
    /// use glam::DVec3;
    /// use oracle::implicit::expr::Expr;
    /// use oracle::Aabb;
    ///
    /// let cube = Expr::parse("max(abs(x), abs(y), abs(z)) - 0.5").unwrap();
    /// let bbox = Aabb { min: DVec3::splat(-1.0), max: DVec3::splat(1.0) };
    /// let f = cube.features(&bbox, 60.0);
    /// assert_eq!((f.curves.len(), f.corners.len()), (12, 8));
    /// ```
    pub fn features(&self, bbox: &Aabb, angle_deg: f64) -> Features {
        let ctx = Ctx::new(self, *bbox, angle_deg);
        let grid = Grid::new(&ctx.bbox, SEED_CELLS);
        let (values, sheets) = ctx.at_nodes(&grid);
        let cells = grid.sign_change_cells_of(&values);
        let mut crossed = vec![false; cells_total(&grid)];
        let mut features = if self.kinks() == 0 {
            Features::default()
        } else {
            let pieces: Vec<Piece> = ctx
                .candidates(&grid, &values, &sheets, &cells, &mut crossed)
                .par_iter()
                .flat_map_iter(|c| ctx.clip(c))
                .collect();
            assemble(pieces, ctx.weld, angle_deg)
        };
        if self.has_singular_functions() {
            let near = cone_points::PROBE * ctx.diag;
            for p in ctx.cone_points(&grid, &values, &crossed) {
                if !cone_points::covered(p, &features.curves, &features.corners, near) {
                    features.corners.push(p);
                }
            }
        }
        features
    }
}

/// The gradient of `f` at `x` by central differences of step `h`.
fn central_gradient(f: impl Fn(DVec3) -> f64, x: DVec3, h: f64) -> DVec3 {
    let d = |e: DVec3| (f(x + h * e) - f(x - h * e)) / (2.0 * h);
    DVec3::new(d(DVec3::X), d(DVec3::Y), d(DVec3::Z))
}

/// The number of cells of `grid`.
fn cells_total(grid: &Grid) -> usize {
    grid.n.iter().product()
}

/// A smooth sheet: the branch of every kink.
type Sheet = Vec<bool>;

/// A traced crossing of two sheets.
struct Candidate {
    points: Vec<DVec3>,
    closed: bool,
    sheets: [Sheet; 2],
    /// The points' box.
    bounds: Aabb,
}

/// The expression and the tolerances of one search.
struct Ctx<'a> {
    expr: &'a Expr,
    bbox: Aabb,
    diag: f64,
    /// Finite-difference step of gradients.
    h: f64,
    /// Distance (value over gradient norm) below which a point is on the surface.
    tol: f64,
    /// How far from a crease its sheets are probed.
    probe: f64,
    /// Distance below which curve points are the same.
    weld: f64,
    /// The feature angle, in radians.
    angle: f64,
    cos_angle: f64,
    /// Cosine of a quarter of the feature angle: nearly flat below it.
    cos_floor: f64,
}

impl<'a> Ctx<'a> {
    fn new(expr: &'a Expr, bbox: Aabb, angle_deg: f64) -> Self {
        let diag = bbox.diagonal().max(f64::MIN_POSITIVE);
        Ctx {
            expr,
            bbox,
            diag,
            h: 1e-7 * diag,
            tol: 1e-11 * diag,
            probe: 1e-6 * diag,
            weld: 1e-6 * diag,
            angle: angle_deg.to_radians(),
            cos_angle: mesh::features::cos_limit(angle_deg),
            cos_floor: (0.25 * angle_deg).to_radians().cos(),
        }
    }

    /// The gradient of `f` at `x` by central differences.
    fn gradient(&self, f: impl Fn(DVec3) -> f64, x: DVec3) -> DVec3 {
        central_gradient(f, x, self.h)
    }

    /// Sheet `s` at `x`: its value over its gradient's norm (a length), its unit normal, and
    /// its gradient's norm.
    fn sheet(&self, s: &[bool], x: DVec3) -> (f64, DVec3, f64) {
        let f = |p: DVec3| self.expr.eval_forced(p, s);
        let g = self.gradient(f, x);
        let n = g.length();
        if n > 0.0 && n.is_finite() {
            (f(x) / n, g / n, n)
        } else {
            (f64::NAN, DVec3::ZERO, 0.0)
        }
    }

    /// Whether `x` is on the surface: the expression's value over `norm` (a sheet's gradient
    /// norm there) is within the tolerance.
    fn on_surface(&self, x: DVec3, norm: f64) -> bool {
        self.expr.eval(x).abs() <= self.tol * norm
    }

    /// The crease candidates: traces from the seed cells (see the module docs).
    /// `values` and `sheets` are the expression's and its sheet's hash at the grid's nodes,
    /// `cells` the cells where the values change sign; the cells the traces cross are marked
    /// in `crossed`.
    fn candidates(
        &self,
        grid: &Grid,
        values: &[f64],
        sheets: &[u64],
        cells: &[u32],
        crossed: &mut [bool],
    ) -> Vec<Candidate> {
        // A crease lies where a kink switches, so a cell it crosses (but perhaps a few where
        // it only grazes the switch) has corners on different sheets.
        let cells: Vec<u32> = cells
            .iter()
            .copied()
            .filter(|&c| {
                let [first, rest @ ..] = grid.cell_nodes(c);
                rest.iter().any(|&n| sheets[n] != sheets[first])
            })
            .collect();
        // In chunks: seeds in parallel, then traces in order; a cell that a trace crossed is
        // not seeded again (a crease runs through many cells, and its seeds cost most).
        let mut out: Vec<Candidate> = Vec::new();
        for chunk in cells.chunks(SEED_CHUNK) {
            let todo: Vec<u32> = chunk
                .iter()
                .copied()
                .filter(|&c| !crossed[c as usize])
                .collect();
            let seeds: Vec<(DVec3, [Sheet; 2])> = todo
                .par_iter()
                .flat_map_iter(|&cell| self.seeds(grid, values, cell))
                .collect();
            for (seed, sheets) in seeds {
                if let Some(c) = self.traced(seed, sheets, &out) {
                    grid.mark_crossed(&c.points, crossed);
                    out.push(c);
                }
            }
        }
        out
    }

    /// The crease seeds of `cell`: for each pair of sheets its edges' roots lie on, the
    /// point on both near the cell, where it is a crease.
    fn seeds(&self, grid: &Grid, values: &[f64], cell: u32) -> Vec<(DVec3, [Sheet; 2])> {
        let center = grid.center(cell);
        let reach = 2.0 * grid.cell.max_element();
        self.cell_pairs(grid, values, cell)
            .into_iter()
            .filter_map(|sheets| {
                let pair = Pair {
                    ctx: self,
                    sheets: &sheets,
                };
                // Both sheets must pass near the cell (values are lengths): most pairs are a
                // kink switching off the surface, and fail here cheaply.
                if !pair.values(center).iter().all(|v| v.abs() <= 1.5 * reach) {
                    return None;
                }
                let seed = newton2(&pair, center, self.diag)?;
                (seed.distance(center) <= reach && pair.keep(seed)).then_some((seed, sheets))
            })
            .collect()
    }

    /// The trace from `seed` on `sheets`, unless a trace of `done` passed the seed.
    fn traced(&self, seed: DVec3, sheets: [Sheet; 2], done: &[Candidate]) -> Option<Candidate> {
        let near = 1e-4 * self.diag;
        if done
            .iter()
            .any(|c| c.bounds.expanded(near).contains(seed) && near_polyline(&c.points, seed, near))
        {
            return None;
        }
        let pair = Pair {
            ctx: self,
            sheets: &sheets,
        };
        let bounds = self.bbox.expanded(0.05 * self.diag);
        let (points, closed) = trace(&pair, seed, &bounds, self.diag);
        let bounds = Aabb::from_points(points.iter().copied()).filter(|_| points.len() >= 2)?;
        Some(Candidate {
            points,
            closed,
            sheets,
            bounds,
        })
    }

    /// The expression's value and a hash of its sheet (the kinks' branches) at every node of
    /// `grid`, in node order, from one evaluation each.
    fn at_nodes(&self, grid: &Grid) -> (Vec<f64>, Vec<u64>) {
        (0..grid.node_count())
            .into_par_iter()
            .map_init(Vec::new, |sheet, n| {
                let value = self.expr.eval_branches(grid.node_at(n), sheet);
                let mut h = std::collections::hash_map::DefaultHasher::new();
                sheet.hash(&mut h);
                (value, h.finish())
            })
            .unzip()
    }

    /// The distinct pairs of sheets of the surface's crossings of the edges of `cell`.
    /// A crossing is placed by linear interpolation: it only has to be nearer the surface
    /// than any switch of sheet that the surface does not cross there.
    /// `values` are the expression's at the grid's nodes.
    fn cell_pairs(&self, grid: &Grid, values: &[f64], cell: u32) -> Vec<[Sheet; 2]> {
        let nodes = grid.cell_nodes(cell);
        let mut sheets: Vec<Sheet> = Vec::new();
        let mut s = Vec::new();
        for a in 0..8usize {
            for axis in 0..3 {
                let b = a | (1 << axis);
                let (fa, fb) = (values[nodes[a]], values[nodes[b]]);
                if b == a || !(fa.is_finite() && fb.is_finite()) || (fa < 0.0) == (fb < 0.0) {
                    continue;
                }
                let (pa, pb) = (grid.node_at(nodes[a]), grid.node_at(nodes[b]));
                let crossing = pa.lerp(pb, fa / (fa - fb));
                self.expr.eval_branches(crossing, &mut s);
                if !sheets.contains(&s) {
                    sheets.push(s.clone());
                }
            }
        }
        let mut pairs = Vec::new();
        'all: for i in 0..sheets.len() {
            for j in i + 1..sheets.len() {
                if pairs.len() == PAIRS_PER_CELL {
                    break 'all;
                }
                pairs.push([sheets[i].clone(), sheets[j].clone()]);
            }
        }
        pairs
    }

    /// The kept pieces of a candidate, those sharper than the feature angle somewhere (see
    /// the module docs).
    fn clip(&self, c: &Candidate) -> Vec<Piece> {
        let pair = Pair {
            ctx: self,
            sheets: &c.sheets,
        };
        cut_to(&pair, &c.points, c.closed, SAMPLING * self.diag, BISECTIONS)
            .into_iter()
            .filter(|piece| piece.points.iter().any(|&x| pair.sharp(x, self.cos_angle)))
            .collect()
    }
}

/// Two sheets of a candidate crease.
struct Pair<'a, 'b> {
    ctx: &'a Ctx<'b>,
    sheets: &'a [Sheet; 2],
}

impl Pair<'_, '_> {
    /// The sheets' normals at `x` when [`Keep::keep_point`] holds there: `x` is on the
    /// surface and the normals differ by more than the floor (the cheaper test first, most
    /// points of a candidate traced on the sheets' extensions fail it).
    fn normals_if_kept(&self, x: DVec3) -> Option<(DVec3, DVec3)> {
        let (_, na, norm) = self.ctx.sheet(&self.sheets[0], x);
        if !self.ctx.on_surface(x, norm) {
            return None;
        }
        let (_, nb, _) = self.ctx.sheet(&self.sheets[1], x);
        (na.dot(nb) < self.ctx.cos_floor).then_some((na, nb))
    }

    /// Both sheets at `x` (see [`Ctx::sheet`]).
    fn at(&self, x: DVec3) -> [(f64, DVec3, f64); 2] {
        self.sheets.each_ref().map(|s| self.ctx.sheet(s, x))
    }

    /// Whether the sheets' normals `na`, `nb` differ by more than the angle whose cosine is
    /// `cos`. A sheet's normal is outward: the expression is negative inside and equals the
    /// sheet's function on the sheet's side.
    fn sharp(&self, x: DVec3, cos: f64) -> bool {
        let [(_, na, _), (_, nb, _)] = self.at(x);
        na.dot(nb) < cos
    }

    /// Whether sheet `k` (normal `n`; the other's `m`) is the surface on exactly one side of
    /// the crossing at `x`. The surface there is where the expression is zero with the
    /// outside just beyond the sheet: where the faces of two operands coincide (a cylinder
    /// stacked on another's top face) the expression is zero on the shared disk too, but both
    /// sides of it are inside, and the rim of the disk, a concave crease, is a crease.
    fn one_side(&self, k: usize, x: DVec3, n: DVec3, m: DVec3) -> bool {
        let s = &self.sheets[k];
        let along = n.cross(m).cross(n).normalize_or_zero();
        let kept = [1.0, -1.0]
            .into_iter()
            .filter(|side| {
                let y = x + side * self.ctx.probe * along;
                // Back onto the sheet (a curved sheet leaves its tangent plane by ~κ·probe²).
                let (v, g, norm) = self.ctx.sheet(s, y);
                let y = y - v * g;
                // Outward by a twentieth of the probe: a groove whose other side rises at
                // more than 3° from this one is not reached.
                let beyond = y + OUTWARD_PROBE * self.ctx.probe * g;
                y.is_finite()
                    && self.ctx.on_surface(y, norm)
                    && self.ctx.expr.eval(beyond) > self.ctx.tol * norm
            })
            .count();
        kept == 1
    }
}

impl TwoSheets for Pair<'_, '_> {
    fn values(&self, x: DVec3) -> [f64; 2] {
        self.sheets.each_ref().map(|s| self.ctx.sheet(s, x).0)
    }
    fn gradients(&self, x: DVec3) -> [DVec3; 2] {
        self.sheets.each_ref().map(|s| self.ctx.sheet(s, x).1)
    }
    fn values_and_gradients(&self, x: DVec3) -> ([f64; 2], [DVec3; 2]) {
        let [(va, na, _), (vb, nb, _)] = self.at(x);
        ([va, vb], [na, nb])
    }
}

impl Keep for Pair<'_, '_> {
    fn keep(&self, x: DVec3) -> bool {
        self.normals_if_kept(x)
            .is_some_and(|(na, nb)| self.one_side(0, x, na, nb) && self.one_side(1, x, nb, na))
    }
    fn keep_point(&self, x: DVec3) -> bool {
        self.normals_if_kept(x).is_some()
    }
    fn project(&self, x: DVec3) -> DVec3 {
        newton2(self, x, self.ctx.diag).unwrap_or(x)
    }
}

#[cfg(test)]
mod tests;
