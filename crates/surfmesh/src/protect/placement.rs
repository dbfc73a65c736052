//! Where protecting balls go: on every corner, then along every feature curve, sized by the
//! size bound and by the distance to other features (and, through the radius caps, by the
//! distance to other sheets of the surface: [`super::thickness`]).
//!
//! The ball conditions (Cheng, Dey & Levine 2007; Dey & Levine 2009), which
//! [`Protection::check`] verifies:
//!
//! 1. consecutive balls of a curve overlap, and the curve's arc between their centers lies in
//!    their union, so their centers are joined by a power (weighted) Delaunay edge that is
//!    restricted to the curve;
//! 2. no ball hides another ball's weighted point (a center's power distance to another
//!    ball is above its own ball's, `−r²`), so every protecting ball is a vertex;
//! 3. balls that are not consecutive on one curve are disjoint, except balls that are both
//!    neighbours of one corner ball (the sides of a sharp corner).
//!
//! Radii follow a *radius function* along each curve: at most `max_radius`, at most
//! [`FEATURE_GAP`] times the distance to the other features, and graded (its slope at most
//! [`GRADING`]), so consecutive balls differ by a bounded factor. Centers are placed by
//! marching along the curve (see [`place_on_curve`]).

use glam::DVec3;
use mesh::Features;
use rustc_hash::FxHashMap;

use super::grid::PointGrid;
use super::{Ball, BallKind, BallViolation, Chain, Protection};

/// A radius is at most this fraction of the distance from its center to the other features
/// (so two balls of different curves, each below 0.4 of their distance, never meet).
pub(super) const FEATURE_GAP: f64 = 0.4;
/// Largest slope of the radius function along a curve.
const GRADING: f64 = 0.25;

/// A feature curve resampled for placement: points and their arc lengths.
struct Arc {
    points: Vec<DVec3>,
    arc: Vec<f64>,
    closed: bool,
    /// Corner index at each end of an open curve.
    ends: Option<[usize; 2]>,
}

impl Arc {
    fn length(&self) -> f64 {
        *self.arc.last().unwrap_or(&0.0)
    }
}

/// Builds the resampled curves: every curve subdivided so no step exceeds `step`, closed
/// curves with their closing point repeated at the end.
fn arcs(features: &Features, step: f64) -> Vec<Arc> {
    let corner_of = |p: DVec3| features.corners.iter().position(|&c| c == p);
    features
        .curves
        .iter()
        .filter(|c| c.points.len() >= 2)
        .map(|c| {
            let mut pts = c.points.clone();
            if c.closed {
                pts.push(c.points[0]);
            }
            let mut points = vec![pts[0]];
            for w in pts.windows(2) {
                let n = ((w[1] - w[0]).length() / step).ceil().max(1.0) as usize;
                for k in 1..=n {
                    points.push(w[0].lerp(w[1], k as f64 / n as f64));
                }
            }
            let mut arc = vec![0.0];
            for w in points.windows(2) {
                arc.push(arc.last().unwrap() + (w[1] - w[0]).length());
            }
            let ends = (!c.closed)
                .then(|| corner_of(c.points[0]).zip(corner_of(*c.points.last().unwrap())))
                .flatten()
                .map(|(a, b)| [a, b]);
            Arc {
                points,
                arc,
                closed: c.closed,
                ends,
            }
        })
        .collect()
}

/// Places protecting balls on `features`: radii at most `max_radius`, at most `caps` (center,
/// radius, growing away from the center at the grading slope) and at least `min_radius`
/// (features closer than that cannot all be separated; [`Protection::check`]
/// then reports the balls that meet, and curves whose balls break a condition at the minimum
/// radius are dropped, counted in [`Protection::curves_dropped`]). Consecutive centers are
/// joined by an output edge, so
/// where the curve bends they are close enough that the curve stays within
/// `chord_tolerance` of that edge (`None`: no bound).
pub(crate) fn place_balls(
    features: &Features,
    (max_radius, min_radius): (f64, f64),
    chord_tolerance: Option<f64>,
    caps: &[(DVec3, f64)],
) -> Protection {
    let chord_tolerance = chord_tolerance.unwrap_or(f64::INFINITY);
    // Curves whose balls cannot meet the conditions even at the minimum radius (features
    // closer together than the minimum size allows, e.g. the noise of a scan) are left
    // unprotected, and the others placed again without them: their protection would not
    // hold, and a broken one can keep the whole run from completing.
    let mut kept: Vec<usize> = (0..features.curves.len()).collect();
    let mut current = std::borrow::Cow::Borrowed(features);
    for round in 0..=DROP_ROUNDS {
        let setup = Setup {
            features: &current,
            max_radius,
            min_radius,
            chord_tolerance,
        };
        let (mut protection, violations) = setup.place_and_check(caps);
        let bad = if round < DROP_ROUNDS {
            broken_curves(&protection, &violations, &current)
        } else {
            Vec::new()
        };
        if violations.is_empty() || bad.is_empty() {
            protection.unmet = violations.len();
            protection.curves_dropped = features.curves.len() - kept.len();
            return protection;
        }
        let keep: Vec<usize> = (0..current.curves.len())
            .filter(|k| !bad.contains(k))
            .collect();
        kept = keep.iter().map(|&k| kept[k]).collect();
        current = std::borrow::Cow::Owned(without_curves(&current, &keep));
    }
    unreachable!("the last round returns")
}

/// Rounds of dropping curves whose ball conditions cannot be met.
const DROP_ROUNDS: usize = 2;

/// The indices (into `features.curves`) of the curves that own a ball of a broken condition;
/// for a condition between corner balls only, the curves ending at them.
fn broken_curves(
    protection: &Protection,
    violations: &[BallViolation],
    features: &Features,
) -> Vec<usize> {
    // Chain k protects the k-th curve with two points or more.
    let curve_of_chain: Vec<usize> = (0..features.curves.len())
        .filter(|&k| features.curves[k].points.len() >= 2)
        .collect();
    let mut bad = Vec::new();
    let at_corner = |ball: u32, bad: &mut Vec<usize>| {
        let c = protection.balls[ball as usize].center;
        for (k, curve) in features.curves.iter().enumerate() {
            if curve.ends_at(c) {
                bad.push(k);
            }
        }
    };
    for v in violations {
        let balls = match *v {
            BallViolation::Gap { chain, .. } => {
                bad.push(curve_of_chain[chain]);
                continue;
            }
            BallViolation::Hides { ball, hidden } => [ball, hidden],
            BallViolation::Overlap { a, b } => [a, b],
        };
        let curves: Vec<usize> = balls
            .iter()
            .filter_map(|&b| match protection.balls[b as usize].kind {
                BallKind::Curve(k) => Some(curve_of_chain[k as usize]),
                BallKind::Corner => None,
            })
            .collect();
        if curves.is_empty() {
            for b in balls {
                at_corner(b, &mut bad);
            }
        }
        bad.extend(curves);
    }
    bad.sort_unstable();
    bad.dedup();
    bad
}

/// `features` with only the curves `keep`, and the corners that still end one of them.
fn without_curves(features: &Features, keep: &[usize]) -> Features {
    let curves: Vec<_> = keep.iter().map(|&k| features.curves[k].clone()).collect();
    let corners = features
        .corners
        .iter()
        .copied()
        .filter(|&c| curves.iter().any(|curve| curve.ends_at(c)))
        .collect();
    Features { curves, corners }
}

impl Setup<'_> {
    /// Place, check, and where a condition fails, cap the radius function there and place
    /// again (CGAL refines its protecting balls the same way). Caps only shrink radii, so
    /// the rounds end; what is left at the minimum radius is returned.
    fn place_and_check(&self, initial_caps: &[(DVec3, f64)]) -> (Protection, Vec<BallViolation>) {
        let min_radius = self.min_radius;
        let mut caps: Vec<(DVec3, f64)> = initial_caps.to_vec();
        let mut protection = self.place(&caps);
        let mut violations = protection.check();
        for _ in 0..MAX_ROUNDS {
            if violations.is_empty() {
                break;
            }
            let before = caps.len();
            let mut cap_at = |b: &Ball, other: &Ball| {
                let r = 0.5 * b.radius.min(other.radius);
                if r >= min_radius {
                    caps.push((b.center, r));
                }
            };
            for v in &violations {
                let (a, b) = match *v {
                    BallViolation::Gap { chain, link } => {
                        let c = &protection.chains[chain];
                        let n = c.balls.len();
                        (c.balls[link], c.balls[(link + 1) % n])
                    }
                    BallViolation::Hides { ball, hidden } => (ball, hidden),
                    BallViolation::Overlap { a, b } => (a, b),
                };
                let (ba, bb) = (protection.balls[a as usize], protection.balls[b as usize]);
                cap_at(&ba, &bb);
                cap_at(&bb, &ba);
            }
            if caps.len() == before {
                break;
            }
            protection = self.place(&caps);
            violations = protection.check();
        }
        (protection, violations)
    }
}

/// Rounds of [`place_balls`]' place-check-cap loop.
const MAX_ROUNDS: usize = 6;

/// What placement reads: the features and the radius range.
struct Setup<'f> {
    features: &'f Features,
    max_radius: f64,
    min_radius: f64,
    /// Largest distance of the curve from the chord between consecutive centers.
    chord_tolerance: f64,
}

/// Radius caps (center, radius; each grows away from its center at the grading slope),
/// bucketed so a lookup reads the caps near its point only: placement looks up every sample
/// of every curve, and the thickness caps alone are several per curve (a lattice of 987
/// curves spent 15 of its 20 s scanning all caps for each sample).
struct Caps<'c> {
    all: &'c [(DVec3, f64)],
    /// Radii up to this are looked up in the grid; larger ones scan every cap.
    reach_radius: f64,
    cell: f64,
    cells: FxHashMap<[i64; 3], Vec<(DVec3, f64)>>,
}

impl<'c> Caps<'c> {
    /// The caps, for lookups of radii up to `max_radius`.
    fn new(all: &'c [(DVec3, f64)], max_radius: f64) -> Self {
        // A cap lowers a radius r only within (r − c) / GRADING < r / GRADING of its center.
        let cell = (max_radius / GRADING).max(f64::MIN_POSITIVE);
        let mut cells: FxHashMap<[i64; 3], Vec<(DVec3, f64)>> = FxHashMap::default();
        for &(q, c) in all {
            if c < max_radius {
                cells.entry(Self::key(q, cell)).or_default().push((q, c));
            }
        }
        Caps {
            all,
            reach_radius: max_radius,
            cell,
            cells,
        }
    }

    fn key(p: DVec3, cell: f64) -> [i64; 3] {
        let q = (p / cell).floor();
        [q.x as i64, q.y as i64, q.z as i64]
    }

    /// The smallest radius the caps allow at `p`, at most `r`.
    fn capped(&self, p: DVec3, r: f64) -> f64 {
        let cap = |r: f64, &(q, c): &(DVec3, f64)| r.min(c + GRADING * p.distance(q));
        if r > self.reach_radius || r.is_nan() {
            return self.all.iter().fold(r, cap);
        }
        let [x, y, z] = Self::key(p, self.cell);
        let mut r = r;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = self.cells.get(&[x + dx, y + dy, z + dz]) {
                        r = list.iter().fold(r, cap);
                    }
                }
            }
        }
        r
    }
}

impl Setup<'_> {
    /// The corner balls: away from the features that do not end there, and small enough
    /// that the shortest incident curve has room for a ball between its two corners.
    fn corner_balls(&self, arcs: &[Arc], grid: &PointGrid, caps: &Caps<'_>) -> Protection {
        let reach = self.max_radius / FEATURE_GAP;
        let incident: Vec<Vec<usize>> = (0..self.features.corners.len())
            .map(|c| {
                (0..arcs.len())
                    .filter(|&k| arcs[k].ends.is_some_and(|e| e.contains(&c)))
                    .collect()
            })
            .collect();
        let mut protection = Protection::default();
        for (c, &p) in self.features.corners.iter().enumerate() {
            let mut r = caps.capped(p, self.max_radius);
            if let Some(d) = grid.nearest(p, reach, |_, curve, _, _| {
                !incident[c].contains(&(curve as usize))
            }) {
                r = r.min(FEATURE_GAP * d);
            }
            for &k in &incident[c] {
                let [a, b] = arcs[k].ends.expect("incident curves are open");
                let chord = (arcs[k].points[0] - *arcs[k].points.last().unwrap()).length();
                let span = if a == b {
                    arcs[k].length() / 2.0
                } else {
                    chord
                };
                r = r.min(0.3 * span.max(arcs[k].length() / 4.0));
            }
            protection.balls.push(Ball {
                center: p,
                radius: r.max(self.min_radius),
                kind: BallKind::Corner,
            });
        }
        protection
    }

    /// One placement under the radius caps `caps`.
    fn place(&self, caps: &[(DVec3, f64)]) -> Protection {
        let caps = &Caps::new(caps, self.max_radius);
        // Samples: a few per max radius first; then, where the radius function of that
        // sampling is smaller, a few per local radius, so the march can stop where it must.
        let reach = self.max_radius / FEATURE_GAP;
        let coarse = arcs(self.features, self.max_radius / 4.0);
        let coarse_grid = sample_grid(&coarse, reach);
        let corners = self.corner_balls(&coarse, &coarse_grid, caps);
        let arcs: Vec<Arc> = coarse
            .iter()
            .enumerate()
            .map(|(k, a)| {
                let mut rho = radius_function(k, a, &coarse_grid, reach, self.max_radius, &corners);
                for (r, &p) in rho.iter_mut().zip(&a.points) {
                    *r = caps.capped(p, *r);
                }
                refine_arc(a, &rho, self.min_radius / 4.0)
            })
            .collect();
        let arcs = &arcs;
        let grid = &sample_grid(arcs, reach);
        let mut protection = self.corner_balls(arcs, grid, caps);
        for (k, a) in arcs.iter().enumerate() {
            let mut rho = radius_function(k, a, grid, reach, self.max_radius, &protection);
            for (r, &p) in rho.iter_mut().zip(&a.points) {
                *r = caps.capped(p, *r);
            }
            let limits = (self.min_radius, self.chord_tolerance);
            let chain = place_on_curve(k, a, &rho, limits, &mut protection);
            protection.chains.push(chain);
        }
        protection
    }
}

/// A grid of every sample of `arcs`, tagged with its curve and arc length.
fn sample_grid(arcs: &[Arc], reach: f64) -> PointGrid {
    // Cells of half the reach: the ring search then stops early where samples are dense.
    let mut grid = PointGrid::new(reach / 2.0);
    for (k, a) in arcs.iter().enumerate() {
        for (i, &p) in a.points.iter().enumerate() {
            grid.insert(p, k as u32, a.arc[i]);
        }
    }
    grid
}

/// `a` with every step subdivided to a quarter of the smaller radius at its ends (at least
/// `min_step`).
fn refine_arc(a: &Arc, rho: &[f64], min_step: f64) -> Arc {
    let mut points = vec![a.points[0]];
    let mut arc = vec![0.0];
    for i in 1..a.points.len() {
        let (p, q) = (a.points[i - 1], a.points[i]);
        let step = (0.25 * rho[i - 1].min(rho[i])).max(min_step);
        let n = ((a.arc[i] - a.arc[i - 1]) / step).ceil().clamp(1.0, 1e6) as usize;
        for k in 1..=n {
            let s = k as f64 / n as f64;
            points.push(p.lerp(q, s));
            arc.push(a.arc[i - 1] + s * (a.arc[i] - a.arc[i - 1]));
        }
    }
    Arc {
        points,
        arc,
        closed: a.closed,
        ends: a.ends,
    }
}

/// The radius function at the samples of curve `k`: capped, at most [`FEATURE_GAP`] times the
/// distance to other features, then graded.
fn radius_function(
    k: usize,
    a: &Arc,
    grid: &PointGrid,
    reach: f64,
    max_radius: f64,
    protection: &Protection,
) -> Vec<f64> {
    let corner_radius = a
        .ends
        .map(|[s, e]| [protection.balls[s].radius, protection.balls[e].radius]);
    // The end corners and their balls: samples inside them are the corner's business.
    let ends: Vec<(DVec3, f64)> = match corner_radius {
        Some([r0, r1]) => vec![(a.points[0], r0), (*a.points.last().unwrap(), r1)],
        None => Vec::new(),
    };
    let inside_end = |q: DVec3| ends.iter().find(|(c, r)| q.distance(*c) < *r).map(|e| e.1);
    let length = a.length();
    let mut rho: Vec<f64> = a
        .points
        .iter()
        .zip(&a.arc)
        .map(|(&p, &t)| {
            if inside_end(p).is_some() {
                // Never a center (too close to the corner); no bound of its own.
                return max_radius;
            }
            // Samples of this same curve count only where the curve comes back (far along
            // the arc compared with the distance in space); samples inside this curve's
            // corner balls not at all (the sides of a corner meet there by design).
            let other = |q: DVec3, curve: u32, s: f64, d: f64| {
                let mut along = (s - t).abs();
                if a.closed {
                    along = along.min(length - along);
                }
                (curve as usize != k || along > 3.0 * d + 2.0 * reach) && inside_end(q).is_none()
            };
            let mut r = max_radius;
            if let Some(d) = grid.nearest(p, reach, other) {
                r = r.min(FEATURE_GAP * d);
            }
            r
        })
        .collect();
    // Grade: rho(t) <= rho(t') + GRADING |t - t'|, by one forward and one backward pass.
    for i in 1..rho.len() {
        rho[i] = rho[i].min(rho[i - 1] + GRADING * (a.arc[i] - a.arc[i - 1]));
    }
    for i in (0..rho.len() - 1).rev() {
        rho[i] = rho[i].min(rho[i + 1] + GRADING * (a.arc[i + 1] - a.arc[i]));
    }
    if a.closed {
        // Around the loop once more, so the seam is graded too.
        let n = rho.len();
        rho[0] = rho[0].min(rho[n - 1]);
        for i in 1..n {
            rho[i] = rho[i].min(rho[i - 1] + GRADING * (a.arc[i] - a.arc[i - 1]));
        }
    }
    rho
}

/// Whether balls `(c0, r0)` and `(c1, r1)` are a valid link: they overlap with a margin and
/// neither hides the other (see [`hides`]).
/// Links to a corner ball get tighter margins ([`CORNER_MARGIN`]): at a sharp corner the
/// first balls of the sides must stay small (they may not meet the other sides' second
/// balls), so they can only just reach the corner ball.
fn link_ok(c0: DVec3, r0: f64, c1: DVec3, r1: f64, corner: bool) -> bool {
    let d = c0.distance(c1);
    let (overlap, hide) = if corner {
        (CORNER_MARGIN, CORNER_MARGIN)
    } else {
        (OVERLAP, HIDE_MARGIN)
    };
    r0 + r1 > overlap * d && !hides(d, r0, r1, hide) && !hides(d, r1, r0, hide)
}

/// Whether a ball of radius `r0` would hide the weighted point of a ball of radius `r1` whose
/// center is at distance `d`: the center's power distance to the first ball, `d² − r0²`, is
/// not above its power distance to its own ball, `−r1²` (up to the factor `margin` ≥ 1).
pub(super) fn hides(d: f64, r0: f64, r1: f64, margin: f64) -> bool {
    d * d <= margin * (r0 * r0 - r1 * r1)
}

/// Safety factor of the hiding test for new links.
const HIDE_MARGIN: f64 = 1.1;
/// Overlap and hiding margins of links to corner balls: they hold down to input angles of
/// about 5° (then the first side ball's radius is ~3.5% of its distance to the corner).
const CORNER_MARGIN: f64 = 1.02;

/// A ball that does not close a chain has a radius below this fraction of the gap between
/// its center and the end ball (so the check's disjointness holds with a margin).
const END_CLEARANCE: f64 = 0.98;

/// Consecutive balls overlap by this factor of their centers' distance at least.
const OVERLAP: f64 = 1.1;
/// The radius a new ball gets at most, as a fraction of the distance to its neighbours'
/// centers: balls then do not contain their neighbours' centers (except corner balls at
/// sharp corners, which may, as long as they hide nothing).
const RADIUS_CAP: f64 = 0.75;

/// The start ball of closed curve `a` (also its end ball): as large as `rho` allows there,
/// but no larger than a ball the march would place beside it, [`RADIUS_CAP`] of the distance
/// to the farthest sample that a chord from the start reaches within the tolerance, on either
/// side. (A start ball of the full radius on a small loop, a hole's rim of radius 0.2 with a
/// maximum radius of 0.156, hid its neighbours: 3600 violations on a plate with 100 holes, and
/// the rounds of caps shrank every rim's balls to 0.01 there.)
fn closed_start_radius(a: &Arc, rho: &[f64], min_radius: f64, chord_tolerance: f64) -> f64 {
    let n = a.points.len();
    let start = a.points[0];
    // Farther than this the cap no longer binds.
    let far = 2.0 * rho[0] / RADIUS_CAP;
    let mut forward = 0.0f64;
    for j in 1..n - 1 {
        let d = start.distance(a.points[j]);
        if !chord_ok(a, 0, j, chord_tolerance) {
            break;
        }
        forward = forward.max(d);
        if d > far {
            break;
        }
    }
    let mut backward = 0.0f64;
    for j in (1..n - 1).rev() {
        let d = start.distance(a.points[j]);
        if !chord_ok(a, j, n - 1, chord_tolerance) {
            break;
        }
        backward = backward.max(d);
        if d > far {
            break;
        }
    }
    rho[0]
        .min(RADIUS_CAP * forward.min(backward))
        .max(min_radius)
}

/// Whether the samples of `a` strictly between arc lengths `t0 < t1` lie in the union of
/// the two balls.
fn covered(a: &Arc, (t0, c0, r0): (f64, DVec3, f64), (t1, c1, r1): (f64, DVec3, f64)) -> bool {
    let margin = 0.98;
    a.points
        .iter()
        .zip(&a.arc)
        .filter(|(_, &t)| t > t0 && t < t1)
        .all(|(p, _)| p.distance(c0) < margin * r0 || p.distance(c1) < margin * r1)
}

/// Whether the samples of `a` strictly between indices `i < j` lie within `tolerance` of the
/// chord from sample `i` to sample `j` (the output edge that will join two centers there).
fn chord_ok(a: &Arc, i: usize, j: usize, tolerance: f64) -> bool {
    if !tolerance.is_finite() {
        return true;
    }
    let (p, q) = (a.points[i], a.points[j]);
    a.points[i + 1..j]
        .iter()
        .all(|&x| mesh::geometry::segment_distance(p, q, x) <= tolerance)
}

/// Balls along one curve (its corner balls are already placed), marching from the start:
/// each new center is the farthest curve sample that still makes a valid link with the last
/// ball (and keeps the curve within the chord tolerance of their edge), with the radius
/// function's value there as radius; near the end, the sample that links to both the last
/// ball and the end ball closes the chain. `limits` is (minimum radius, chord tolerance).
fn place_on_curve(
    k: usize,
    a: &Arc,
    rho: &[f64],
    (min_radius, chord_tolerance): (f64, f64),
    protection: &mut Protection,
) -> Chain {
    let corner_radius = a
        .ends
        .map(|[s, e]| [protection.balls[s].radius, protection.balls[e].radius]);
    let max_radius = rho.iter().copied().fold(min_radius, f64::max);
    let corner_ends = a.ends.is_some();
    let n = a.points.len();
    let length = a.length();
    // The start ball and the end ball (the same one for a closed curve).
    let (r_start, r_end) = match corner_radius {
        Some([r0, r1]) => (r0, r1),
        None => {
            let r = closed_start_radius(a, rho, min_radius, chord_tolerance);
            (r, r)
        }
    };
    let end = *a.points.last().expect("curves have points");
    let mut placed: Vec<(usize, f64)> = vec![(0, r_start)];
    loop {
        let (i, r) = *placed.last().expect("the start is placed");
        let (t, c) = (a.arc[i], a.points[i]);
        let from = (t, c, r);
        let end_ball = (length, end, r_end);
        if placed.len() > 1
            && link_ok(c, r, end, r_end, corner_ends)
            && covered(a, from, end_ball)
            && chord_ok(a, i, n - 1, chord_tolerance)
        {
            break;
        }
        let first = placed.len() == 1;
        let mut farthest: Option<(usize, f64)> = None;
        let mut closing: Option<(usize, f64, f64)> = None;
        // Index loop: samples, arc lengths and radii are parallel arrays.
        #[allow(clippy::needless_range_loop)]
        for j in i + 1..n - 1 {
            let p = a.points[j];
            let d = p.distance(c);
            if d > 2.0 * (r + max_radius) {
                break;
            }
            let to_end = p.distance(end);
            let rr = rho[j].min(RADIUS_CAP * d).max(min_radius);
            // A ball that does not close the chain is not the end ball's neighbour, so it
            // must not meet the end ball (the check's disjointness), with a margin. (Only in
            // the second half: the end of a loop is its start.) Shrinking it to fit instead
            // leaves the ball that must close the chain too little to link to.
            let clear_of_end = a.arc[j] < 0.5 * length || rr < END_CLEARANCE * (to_end - r_end);
            let bends = !chord_ok(a, i, j, chord_tolerance);
            if bends && farthest.is_some() {
                // The chord only gets worse farther along a bend.
                break;
            }
            if clear_of_end
                && !bends
                && link_ok(c, r, p, rr, first && corner_ends)
                && covered(a, from, (a.arc[j], p, rr))
            {
                farthest = Some((j, rr));
            }
            // Could this sample be the last ball before the end?
            let rc = rho[j]
                .min(RADIUS_CAP * d)
                .min(RADIUS_CAP * to_end)
                .max(min_radius);
            let p_ball = (a.arc[j], p, rc);
            if link_ok(c, r, p, rc, first && corner_ends)
                && link_ok(p, rc, end, r_end, corner_ends)
                && covered(a, from, p_ball)
                && covered(a, p_ball, end_ball)
                && !bends
                && chord_ok(a, j, n - 1, chord_tolerance)
            {
                // Prefer the most balanced split of the remaining arc.
                let margin = (r + rc - d).min(rc + r_end - to_end);
                if closing.is_none_or(|(_, _, m)| margin > m) {
                    closing = Some((j, rc, margin));
                }
            }
        }
        match (closing, farthest) {
            (Some((j, rc, _)), _) => {
                placed.push((j, rc));
                break;
            }
            (None, Some(next)) => placed.push(next),
            (None, None) if i + 1 < n - 1 => {
                // Nothing links: take the next sample and let the check report the gap (a
                // feature finer than the minimum size).
                let p = a.points[i + 1];
                placed.push((
                    i + 1,
                    rho[i + 1].min(RADIUS_CAP * p.distance(c)).max(min_radius),
                ));
            }
            (None, None) => break,
        }
    }
    let mut ids = Vec::with_capacity(placed.len() + 1);
    let mut ball_arc = Vec::with_capacity(placed.len() + 1);
    for (m, &(j, r)) in placed.iter().enumerate() {
        ball_arc.push(a.arc[j]);
        if m == 0 {
            if let Some([s, _]) = a.ends {
                ids.push(s as u32);
                continue;
            }
        }
        ids.push(protection.balls.len() as u32);
        protection.balls.push(Ball {
            center: a.points[j],
            radius: r,
            kind: BallKind::Curve(k as u32),
        });
    }
    if let Some([_, e]) = a.ends {
        ids.push(e as u32);
        ball_arc.push(length);
    }
    Chain {
        balls: ids,
        closed: a.closed,
        samples: a.points.clone(),
        sample_arc: a.arc.clone(),
        ball_arc,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bucketed_caps_allow_what_scanning_every_cap_allows() {
        // A deterministic spread of caps and points over a box 20 maximum radii wide.
        let max_radius = 0.05;
        let at = |i: usize, k: u64| {
            let h = (i as u64 + 1)
                .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .rotate_left(k as u32 * 17);
            (h % 10_000) as f64 / 10_000.0
        };
        let caps: Vec<(DVec3, f64)> = (0..400)
            .map(|i| (DVec3::new(at(i, 1), at(i, 2), at(i, 3)), 0.08 * at(i, 4)))
            .collect();
        let grid = Caps::new(&caps, max_radius);
        for i in 0..2000 {
            let p = DVec3::new(at(i + 7, 5), at(i + 7, 6), at(i + 7, 7)) * 1.2 - 0.1;
            for r in [max_radius, 0.3 * max_radius, 1e-4] {
                let scanned = caps
                    .iter()
                    .fold(r, |r, &(q, c)| r.min(c + GRADING * p.distance(q)));
                assert_eq!(grid.capped(p, r), scanned, "{p:?} {r}");
            }
            // Above the grid's radius every cap is scanned.
            let scanned = caps
                .iter()
                .fold(1.0, |r: f64, &(q, c)| r.min(c + GRADING * p.distance(q)));
            assert_eq!(grid.capped(p, 1.0), scanned);
        }
    }
}
