//! Implicit surfaces `{x : f(x) = 0}` with `f < 0` inside, as a [`Surface`].
//!
//! ```
//! use glam::DVec3;
//! use oracle::{implicit::ImplicitSurface, Aabb, CrossingKind, Surface};
//!
//! let sphere = ImplicitSurface::new(|p: DVec3| p.length_squared() - 1.0,
//!                                   Aabb::new(DVec3::splat(-1.5), DVec3::splat(1.5)))
//!     .with_gradient(|p: DVec3| 2.0 * p)
//!     .with_lipschitz(2.0 * 1.5 * 3f64.sqrt());
//! let mut hits = Vec::new();
//! sphere.segment_crossings(DVec3::new(-2.0, 0.0, 0.0), DVec3::new(2.0, 0.0, 0.0), &mut hits);
//! assert_eq!(hits.len(), 2);
//! assert!((hits[0].point.x + 1.0).abs() < 1e-10);
//! assert_eq!(hits[0].kind, CrossingKind::Transversal);
//! ```
//!
//! # Guarantees
//!
//! Root finding cannot skip a crossing as long as the Lipschitz bound is valid: an
//! interval of a query segment is discarded only when `|f(t0)| + |f(t1)| > L·ℓ`
//! (ℓ its spatial length, L a bound on `|∇f|` over its box), which proves that f has no
//! zero there. Intervals that cannot be discarded are split down to
//! [`ImplicitParams::min_interval`] × bbox diagonal — at the midpoint, or, when the
//! margins `|f(t0)|/L` and `|f(t1)|/L` next to the ends (where f cannot vanish) leave
//! at most a quarter of the interval, into those two margins and the core between
//! them. Sign changes are then refined by a
//! safeguarded Illinois (regula falsi) iteration to [`ImplicitParams::root_tolerance`]
//! × bbox diagonal, and runs of undecided same-sign intervals are searched for a minimum
//! of |f|: a minimum of the other sign gives two crossings, a minimum within the
//! tangency tolerance gives one [`CrossingKind::Tangential`](crate::surface::CrossingKind::Tangential) crossing. Two crossings
//! closer than the minimum interval may merge into one (or into a tangential contact).
//!
//! When no Lipschitz bound is given it is *estimated*: |∇f| is sampled at the nodes and
//! cell centers of a 16³ grid over the bbox, each cell takes the maximum over itself and
//! its 26 neighbours, times a safety factor 2, floored by 5 % of the global maximum and
//! by the sampled value range over the bbox diagonal. Features thinner than the sampling
//! grid with a gradient much steeper than anywhere sampled can defeat the estimate;
//! give a bound ([`ImplicitSurface::with_lipschitz`]) when one is known.
//!
//! A field may also declare a *range* over a box ([`ImplicitSurface::with_range`]; an
//! expression's comes from interval arithmetic, [`Expr::range`]). An interval the
//! Lipschitz test cannot discard is discarded when f's range over its box is positive, or
//! negative and defined: this proves no zero too, and unlike the Lipschitz test it holds
//! where f is flat at its zeros (`(x²+y²+z²−1)³`, whose values next to the sphere are the
//! cube of the distance). Seed cells are culled the same way.

// `!(a <= b)` is deliberate throughout: it is true for NaN, which must count as "no
// proof" (or as "no information") in the culling tests.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod batch;
pub mod builtin;
mod crease_curves;
pub mod expr;
mod expr_features;
mod roots;
pub mod sdf;
pub mod sdf_features;
mod seeds;

use std::fmt;
use std::sync::{Arc, OnceLock};

use glam::DVec3;
use rayon::prelude::*;

use crate::surface::{Aabb, Crossing, Surface};

pub use expr::{Expr, ExprError};
pub use sdf::Sdf;

/// A scalar field `f: R³ → R`, negative inside.
pub type ScalarField = Arc<dyn Fn(DVec3) -> f64 + Send + Sync>;
/// A scalar field evaluated at many points in one call: `out[i] = f(points[i])`
/// (`out` has the length of `points`). For fields whose per-call cost dwarfs the
/// per-point cost, such as a Python function over numpy arrays; see
/// [`ImplicitSurface::from_batch_field`].
pub type BatchField = Arc<dyn Fn(&[DVec3], &mut [f64]) + Send + Sync>;
/// The gradient of a scalar field.
pub type GradientField = Arc<dyn Fn(DVec3) -> DVec3 + Send + Sync>;
/// An upper bound of `|∇f|` over a box (the box may be degenerate or partly outside the bbox).
pub type LocalLipschitz = Arc<dyn Fn(&Aabb) -> f64 + Send + Sync>;
/// An enclosure of the field's values over a box (see [`ImplicitSurface::with_range`]).
pub type RangeBound = Arc<dyn Fn(&Aabb) -> expr::ValueRange + Send + Sync>;

/// Tolerances and resolutions of the implicit-surface queries, all relative to the
/// bbox diagonal where they are lengths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImplicitParams {
    /// Undecided intervals are split down to this length (relative to the bbox diagonal).
    /// Two crossings of one segment closer than this may be reported as one. Default 1e-4.
    pub min_interval: f64,
    /// Accuracy of a transversal crossing along the query (relative). Default 1e-12.
    pub root_tolerance: f64,
    /// A same-sign minimum of |f| whose distance to the surface (|f|/|∇f|) is below this
    /// (relative) is a tangential contact. Default 1e-9.
    pub tangent_tolerance: f64,
    /// Cells of the seed grid along the longest bbox axis. Default 64.
    pub seed_resolution: usize,
    /// Octree levels by which undecided seed cells are refined. Default 2.
    pub seed_subdivision: u32,
}

impl Default for ImplicitParams {
    fn default() -> Self {
        ImplicitParams {
            min_interval: 1e-4,
            root_tolerance: 1e-12,
            tangent_tolerance: 1e-9,
            seed_resolution: 64,
            seed_subdivision: 2,
        }
    }
}

impl ImplicitParams {
    /// Sets [`ImplicitParams::min_interval`].
    pub fn with_min_interval(mut self, v: f64) -> Self {
        self.min_interval = v;
        self
    }
    /// Sets [`ImplicitParams::root_tolerance`].
    pub fn with_root_tolerance(mut self, v: f64) -> Self {
        self.root_tolerance = v;
        self
    }
    /// Sets [`ImplicitParams::tangent_tolerance`].
    pub fn with_tangent_tolerance(mut self, v: f64) -> Self {
        self.tangent_tolerance = v;
        self
    }
    /// Sets [`ImplicitParams::seed_resolution`].
    pub fn with_seed_resolution(mut self, n: usize) -> Self {
        self.seed_resolution = n;
        self
    }
    /// Sets [`ImplicitParams::seed_subdivision`].
    pub fn with_seed_subdivision(mut self, levels: u32) -> Self {
        self.seed_subdivision = levels;
        self
    }
}

/// An implicit surface: the zero set of `f` inside `bbox`, `f < 0` inside.
///
/// Cheap to clone (the closures are shared).
#[derive(Clone)]
pub struct ImplicitSurface {
    f: ScalarField,
    /// The same field, batched, when the caller gave one (else `values` loops over `f`).
    batch: Option<BatchField>,
    gradient: Option<GradientField>,
    bbox: Aabb,
    lipschitz: Option<f64>,
    local_lipschitz: Option<LocalLipschitz>,
    range: Option<RangeBound>,
    params: ImplicitParams,
    estimate: Arc<OnceLock<LipschitzGrid>>,
    seeds: Arc<OnceLock<Vec<DVec3>>>,
}

impl fmt::Debug for ImplicitSurface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ImplicitSurface")
            .field("bbox", &self.bbox)
            .field("analytic_gradient", &self.gradient.is_some())
            .field("lipschitz", &self.lipschitz)
            .field("local_lipschitz", &self.local_lipschitz.is_some())
            .field("range", &self.range.is_some())
            .field("params", &self.params)
            .finish()
    }
}

impl ImplicitSurface {
    /// The surface `f = 0` inside `bbox` (which must contain the whole surface).
    pub fn new<F>(f: F, bbox: Aabb) -> Self
    where
        F: Fn(DVec3) -> f64 + Send + Sync + 'static,
    {
        Self::from_field(Arc::new(f), bbox)
    }

    /// [`ImplicitSurface::new`] from a shared field.
    pub fn from_field(f: ScalarField, bbox: Aabb) -> Self {
        ImplicitSurface {
            f,
            batch: None,
            gradient: None,
            bbox,
            lipschitz: None,
            local_lipschitz: None,
            range: None,
            params: ImplicitParams::default(),
            estimate: Arc::new(OnceLock::new()),
            seeds: Arc::new(OnceLock::new()),
        }
    }

    fn reset_caches(mut self) -> Self {
        self.estimate = Arc::new(OnceLock::new());
        self.seeds = Arc::new(OnceLock::new());
        self
    }

    /// Uses an analytic gradient instead of central finite differences.
    pub fn with_gradient<G>(mut self, g: G) -> Self
    where
        G: Fn(DVec3) -> DVec3 + Send + Sync + 'static,
    {
        self.gradient = Some(Arc::new(g));
        self.reset_caches()
    }

    /// Declares a Lipschitz bound `L ≥ |∇f|` valid over the whole bbox (1 for a signed
    /// distance function). Non-finite or non-positive values are ignored.
    pub fn with_lipschitz(mut self, l: f64) -> Self {
        self.lipschitz = (l.is_finite() && l > 0.0).then_some(l);
        self.reset_caches()
    }

    /// Declares a local Lipschitz bound: `bound(box) ≥ |∇f|` over `box ∩ bbox`.
    /// Takes precedence over [`ImplicitSurface::with_lipschitz`] (the smaller of the two is used).
    pub fn with_local_lipschitz<B>(mut self, bound: B) -> Self
    where
        B: Fn(&Aabb) -> f64 + Send + Sync + 'static,
    {
        self.local_lipschitz = Some(Arc::new(bound));
        self.reset_caches()
    }

    /// Declares an enclosure of f over a box: `range(box)` holds every value f takes at a
    /// point of the box that is a number ([`expr::ValueRange`]). The root finder then
    /// drops the pieces of a segment over which f keeps one sign, where the Lipschitz test
    /// cannot (f flat at its zeros, such as `(x²+y²+z²−1)³`). Expressions get one from
    /// interval arithmetic ([`Expr::range`]).
    pub fn with_range<R>(mut self, range: R) -> Self
    where
        R: Fn(&Aabb) -> expr::ValueRange + Send + Sync + 'static,
    {
        self.range = Some(Arc::new(range));
        // The seed grid's culling uses the range.
        self.reset_caches()
    }

    /// Whether f provably keeps one side over the box `b`: positive (outside) at every
    /// point, or negative (inside) and defined at every point, by the declared range.
    /// False when no range was declared.
    pub(crate) fn one_side_over(&self, b: &Aabb) -> bool {
        let Some(range) = &self.range else {
            return false;
        };
        let r = range(b);
        r.lo > 0.0 || (r.hi < 0.0 && !r.maybe_nan)
    }

    /// Replaces the query tolerances and resolutions.
    pub fn with_params(mut self, params: ImplicitParams) -> Self {
        self.params = params;
        self.reset_caches()
    }

    /// The query tolerances and resolutions.
    pub fn params(&self) -> &ImplicitParams {
        &self.params
    }

    /// The declared global Lipschitz bound, if any.
    pub fn lipschitz(&self) -> Option<f64> {
        self.lipschitz
    }

    /// f(p).
    #[inline]
    pub fn value(&self, p: DVec3) -> f64 {
        (self.f)(p)
    }

    /// The shared scalar field.
    pub fn field(&self) -> &ScalarField {
        &self.f
    }

    /// ∇f(p): analytic when given, else central differences with step 1e-7 × bbox diagonal.
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        if let Some(g) = &self.gradient {
            return g(p);
        }
        if self.batch.is_some() {
            // The six probes in one call.
            return self.gradients(&[p])[0];
        }
        let h = self.fd_step();
        let f = &self.f;
        DVec3::new(
            f(p + DVec3::X * h) - f(p - DVec3::X * h),
            f(p + DVec3::Y * h) - f(p - DVec3::Y * h),
            f(p + DVec3::Z * h) - f(p - DVec3::Z * h),
        ) / (2.0 * h)
    }

    fn fd_step(&self) -> f64 {
        let d = self.bbox.diagonal();
        if d.is_finite() && d > 0.0 {
            1e-7 * d
        } else {
            1e-7
        }
    }

    /// Unit outward normal ∇f/|∇f| at p (zero where the gradient vanishes).
    pub fn normal(&self, p: DVec3) -> DVec3 {
        let g = self.gradient(p);
        let n = g.normalize_or_zero();
        if n == DVec3::ZERO && self.gradient.is_some() {
            // The analytic gradient is singular here; finite differences may still see a slope.
            let h = self.fd_step();
            let f = &self.f;
            return DVec3::new(
                f(p + DVec3::X * h) - f(p - DVec3::X * h),
                f(p + DVec3::Y * h) - f(p - DVec3::Y * h),
                f(p + DVec3::Z * h) - f(p - DVec3::Z * h),
            )
            .normalize_or_zero();
        }
        n
    }

    /// The Lipschitz bound the root finder uses over `b`: the declared local bound, the
    /// declared global one, or the estimate (see the module docs), in that order.
    pub fn lipschitz_bound(&self, b: &Aabb) -> f64 {
        let local = self.local_lipschitz.as_ref().map(|l| l(b));
        match (local, self.lipschitz) {
            (Some(l), Some(g)) if l.is_finite() => l.min(g),
            (Some(l), None) if l.is_finite() => l,
            (_, Some(g)) => g,
            _ => self.estimate().bound(b),
        }
    }

    fn estimate(&self) -> &LipschitzGrid {
        // Not `get_or_init`: the build runs under rayon, and a worker waiting inside it may
        // steal another query of this surface that needs the estimate — a re-entrant
        // `get_or_init` would deadlock. A rare duplicate build is harmless.
        if let Some(e) = self.estimate.get() {
            return e;
        }
        let e = LipschitzGrid::build(self);
        let _ = self.estimate.set(e);
        self.estimate.get().expect("set above")
    }

    /// Absolute distance tolerance of crossings.
    pub(crate) fn root_tol(&self) -> f64 {
        self.params.root_tolerance * self.bbox.diagonal()
    }

    /// A point of the bounding box's boundary where f < 0, if the `n × n`
    /// sample grid of some face finds one: then the inside reaches the box and
    /// the surface is not closed inside it (an unbounded surface such as an
    /// infinite cylinder, or a box too small). `None` when every sample is
    /// outside (f ≥ 0); a thin sliver of inside between samples can escape.
    pub fn inside_on_boundary(&self, n: usize) -> Option<DVec3> {
        let n = n.max(2);
        let (lo, hi) = (self.bbox.min, self.bbox.max);
        let mut points = Vec::with_capacity(n * n);
        let mut values = vec![0.0; n * n];
        for axis in 0..3 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for side in [lo[axis], hi[axis]] {
                // One face's grid in one batch (one call for a batched field).
                points.clear();
                for i in 0..n {
                    for j in 0..n {
                        let mut p = DVec3::ZERO;
                        p[axis] = side;
                        p[u] = lo[u] + (hi[u] - lo[u]) * i as f64 / (n - 1) as f64;
                        p[v] = lo[v] + (hi[v] - lo[v]) * j as f64 / (n - 1) as f64;
                        points.push(p);
                    }
                }
                self.values(&points, &mut values);
                if let Some(k) = values.iter().position(|&f| f < 0.0) {
                    return Some(points[k]);
                }
            }
        }
        None
    }

    /// Seed points computed at a given grid resolution and subdivision depth
    /// (see [`Surface::seed_points`] for the guarantee).
    pub fn seed_points_with(&self, resolution: usize, subdivision: u32) -> Vec<DVec3> {
        seeds::seed_points(self, resolution, subdivision)
    }

    /// Crossings of `a + t (b - a)` for `t ∈ [t_lo, t_hi]` (unclipped), appended to `out`.
    fn crossings_on(&self, a: DVec3, b: DVec3, t_lo: f64, t_hi: f64, out: &mut Vec<Crossing>) {
        let d = b - a;
        let raw = roots::find_crossings(self, a, d, t_lo, t_hi);
        let dir = d.normalize_or_zero();
        for r in raw {
            let point = a + r.t * d;
            let mut normal = self.normal(point);
            if normal == DVec3::ZERO {
                normal = if r.entering { -dir } else { dir };
            }
            out.push(Crossing {
                t: r.t,
                point,
                normal,
                kind: r.kind,
            });
        }
    }

    /// The bbox, grown by a hair so a surface touching it is still inside.
    fn query_box(&self) -> Aabb {
        let d = self.bbox.diagonal();
        self.bbox
            .expanded(if d.is_finite() { 1e-9 * d } else { 0.0 })
    }

    /// Newton projection of `p` onto f = 0 (`q ← q − f ∇f/|∇f|²`, backtracking so |f|
    /// decreases); `None` when it does not converge near the bbox.
    pub fn newton_project(&self, p: DVec3) -> Option<DVec3> {
        let tol = self.root_tol().max(f64::MIN_POSITIVE);
        let diag = self.bbox.diagonal();
        let qb = self.bbox.expanded(0.5 * diag);
        let mut q = p;
        let mut fq = self.value(q);
        if !fq.is_finite() {
            return None;
        }
        // Newton converges linearly on a zero of multiplicity m ((x²+y²+z²−1)³: m = 3), each
        // step 1 − 1/m of the one before; m times the step, once two ratios agree, restores
        // quadratic convergence.
        let (mut previous_step, mut previous_ratio) = (f64::INFINITY, f64::NAN);
        for _ in 0..64 {
            if fq == 0.0 {
                return qb.contains(q).then_some(q);
            }
            let g = self.gradient(q);
            let gg = g.length_squared();
            if !(gg > 0.0) || !gg.is_finite() {
                return None;
            }
            if fq.abs() <= gg.sqrt() * tol {
                return qb.contains(q).then_some(q);
            }
            let mut step = -fq * g / gg;
            let newton = step.length();
            let ratio = newton / previous_step;
            let steady = (ratio - previous_ratio).abs() < 0.05;
            (previous_step, previous_ratio) = (newton, ratio);
            if steady && ratio > 0.4 && ratio < 0.9 {
                step *= (1.0 / (1.0 - ratio)).round().clamp(1.0, 8.0);
            }
            let sl = step.length();
            if sl > 0.25 * diag {
                step *= 0.25 * diag / sl;
            }
            let mut accepted = false;
            for _ in 0..30 {
                let qn = q + step;
                let fnew = self.value(qn);
                if fnew.abs() < fq.abs() {
                    q = qn;
                    fq = fnew;
                    accepted = true;
                    break;
                }
                step *= 0.5;
            }
            if !accepted || !qb.contains(q) {
                return None;
            }
        }
        None
    }

    /// Slides a surface point `q` towards the foot point of `p`: the closest point is
    /// where `p − q` is parallel to the normal, so the tangential part of `p − q` is
    /// added and the result projected back, while the distance to `p` decreases.
    fn refine_foot(&self, p: DVec3, mut q: DVec3) -> DVec3 {
        let tol = self.root_tol().max(f64::MIN_POSITIVE);
        let mut dist = q.distance(p);
        for _ in 0..50 {
            let n = self.normal(q);
            if n == DVec3::ZERO {
                break;
            }
            let v = p - q;
            let mut tangential = v - v.dot(n) * n;
            if tangential.length() <= tol {
                break;
            }
            let mut improved = false;
            for _ in 0..8 {
                if let Some(qn) = self.newton_project(q + tangential) {
                    let dn = qn.distance(p);
                    if dn < dist {
                        q = qn;
                        dist = dn;
                        improved = true;
                        break;
                    }
                }
                tangential *= 0.5;
            }
            if !improved {
                break;
            }
        }
        q
    }

    fn first_crossing_along(&self, p: DVec3, dir: DVec3) -> Option<DVec3> {
        let mut out = Vec::new();
        self.ray_crossings(p, dir, &mut out);
        out.first().map(|c| c.point)
    }
}

impl Surface for ImplicitSurface {
    fn bbox(&self) -> Aabb {
        self.bbox
    }

    fn as_topology_oracle(&self) -> Option<&dyn crate::TopologyOracle> {
        Some(self)
    }

    fn segment_crossings(&self, a: DVec3, b: DVec3, out: &mut Vec<Crossing>) {
        out.clear();
        if !a.is_finite() || !b.is_finite() {
            return;
        }
        if let Some((t0, t1)) = self.query_box().clip_line(a, b - a, 0.0, 1.0) {
            // Search the clipped piece as a segment of its own: parametrised over
            // a far endpoint (1e12 away), t would resolve no better than 1e-4 in
            // space and the crossings would fall off the surface.
            let d = b - a;
            let (p, q) = (a + t0 * d, a + t1 * d);
            self.crossings_on(p, q, 0.0, 1.0, out);
            for c in out.iter_mut() {
                c.t = t0 + c.t * (t1 - t0);
            }
        }
    }

    fn ray_crossings(&self, origin: DVec3, direction: DVec3, out: &mut Vec<Crossing>) {
        out.clear();
        if !origin.is_finite() || !direction.is_finite() || direction == DVec3::ZERO {
            return;
        }
        if let Some((t0, t1)) = self
            .query_box()
            .clip_line(origin, direction, 0.0, f64::INFINITY)
        {
            if t1.is_finite() {
                // Parametrise the clipped piece as a segment, then map back to ray units.
                let a = origin + t0 * direction;
                let b = origin + t1 * direction;
                self.crossings_on(a, b, 0.0, 1.0, out);
                for c in out.iter_mut() {
                    c.t = t0 + c.t * (t1 - t0);
                }
            }
        }
    }

    fn clearance(&self, p: DVec3) -> f64 {
        if !p.is_finite() {
            return 0.0;
        }
        // The surface lies in the query box; crossings are only searched there.
        let gap = self.query_box().distance(p);
        if gap > 0.0 {
            return gap;
        }
        let v = self.value(p).abs();
        if !v.is_finite() {
            return 0.0;
        }
        // |f(x)| ≥ |f(p)| − L|x − p| > 0 for |x − p| < |f(p)|/L, inside the (convex)
        // box where L holds. The bound over the whole box gives a first radius r; the
        // bound over the box of radius 2r around p, often tighter, may give up to 2r.
        let r = v / self.lipschitz_bound(&self.bbox);
        if !(r > 0.0) || !r.is_finite() {
            return 0.0;
        }
        let near = Aabb::new(p, p).expanded(2.0 * r);
        // `max` keeps r when the local bound gives NaN.
        r.max((v / self.lipschitz_bound(&near)).min(2.0 * r))
    }

    fn segment_crossings_batch(&self, segments: &[(DVec3, DVec3)], out: &mut Vec<Vec<Crossing>>) {
        out.resize_with(segments.len(), Vec::new);
        out.truncate(segments.len());
        if segments.len() < 64 {
            for (o, &(a, b)) in out.iter_mut().zip(segments) {
                self.segment_crossings(a, b, o);
            }
        } else {
            out.par_iter_mut()
                .zip(segments.par_iter())
                .with_min_len(16)
                .for_each(|(o, &(a, b))| self.segment_crossings(a, b, o));
        }
    }

    /// Newton projection `q ← q − f ∇f/|∇f|²` (backtracking so |f| decreases), or when it
    /// fails the nearest of the first crossings along ±∇f (then along the axes, then the
    /// seeds); then the point slides along the surface until `p − q` is normal to it
    /// (a local foot point: the global closest point when p is near the surface).
    fn closest_point(&self, p: DVec3) -> (DVec3, DVec3) {
        if let Some(q) = self.newton_project(p) {
            let q = self.refine_foot(p, q);
            return (q, self.normal(q));
        }
        // Fallback: crossings along the gradient line and the axes; keep the nearest.
        let fp = self.value(p);
        let g = self.gradient(p).normalize_or_zero();
        let down = if fp > 0.0 { -g } else { g };
        let mut best: Option<DVec3> = None;
        let consider = |best: &mut Option<DVec3>, c: Option<DVec3>| {
            if let Some(c) = c {
                if best.is_none_or(|b| c.distance_squared(p) < b.distance_squared(p)) {
                    *best = Some(c);
                }
            }
        };
        if down != DVec3::ZERO {
            consider(&mut best, self.first_crossing_along(p, down));
            consider(&mut best, self.first_crossing_along(p, -down));
        }
        if best.is_none() {
            for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
                consider(&mut best, self.first_crossing_along(p, axis));
                consider(&mut best, self.first_crossing_along(p, -axis));
            }
        }
        if best.is_none() {
            for &s in self.seed_points().iter() {
                consider(&mut best, Some(s));
            }
        }
        let q = match best {
            Some(q) => self.refine_foot(p, q),
            None => p,
        };
        (q, self.normal(q))
    }

    fn is_inside(&self, p: DVec3) -> bool {
        self.value(p) < 0.0
    }

    /// One point per cluster of surface cells of a grid over the bbox
    /// ([`ImplicitParams::seed_resolution`] cells along the longest axis).
    ///
    /// # Guarantees
    /// With a valid Lipschitz bound, a cell is discarded only when it provably holds no
    /// surface. Every component that crosses an edge of the grid gets a seed; so does a
    /// component hidden inside cells (crossing no grid edge) that crosses an edge of the
    /// [`ImplicitParams::seed_subdivision`]-times refined grid, provided it lies more than
    /// one cell away from other surface. Cells are clustered through the faces whose corners
    /// differ in sign (hidden cells also through faces that may hold surface), so components
    /// that cross no common cell get separate seeds, and a component may get more than one.
    /// Components smaller than a refined cell may be missed, and components that cross a
    /// common cell (two cells for hidden ones) may share one seed: raise the resolution for
    /// such surfaces. Seeds lie on f = 0 to the root tolerance (bisection on a sign-change
    /// edge). Computed once and cached.
    fn seed_points(&self) -> Vec<DVec3> {
        // get/set rather than get_or_init, for the re-entrancy reason given in `estimate`.
        if let Some(s) = self.seeds.get() {
            return s.clone();
        }
        let s = seeds::seed_points(
            self,
            self.params.seed_resolution,
            self.params.seed_subdivision,
        );
        let _ = self.seeds.set(s.clone());
        s
    }
}

/// Estimated local Lipschitz bounds on a coarse grid over the bbox (see the module docs).
#[derive(Clone, Debug)]
struct LipschitzGrid {
    min: DVec3,
    cell: DVec3,
    n: usize,
    bounds: Vec<f64>,
    global: f64,
}

impl LipschitzGrid {
    const N: usize = 16;
    const SAFETY: f64 = 2.0;

    fn build(s: &ImplicitSurface) -> Self {
        let n = Self::N;
        let b = s.bbox;
        let ext = b.max - b.min;
        let cell = ext / n as f64;
        let node =
            |i: usize, j: usize, k: usize| b.min + DVec3::new(i as f64, j as f64, k as f64) * cell;
        let m = n + 1;
        // Gradient norms and values at nodes and centers, each set in one batch.
        let nodes: Vec<DVec3> = (0..m * m * m)
            .map(|idx| node(idx % m, (idx / m) % m, idx / (m * m)))
            .collect();
        let centers: Vec<DVec3> = (0..n * n * n)
            .map(|idx| node(idx % n, (idx / n) % n, idx / (n * n)) + 0.5 * cell)
            .collect();
        let mut values = vec![0.0; nodes.len()];
        s.values(&nodes, &mut values);
        let node_gradients = s.gradients(&nodes);
        let center_gradients = s.gradients(&centers);
        let samples: Vec<(f64, f64, f64)> = (0..m * m * m)
            .map(|idx| {
                let (i, j, k) = (idx % m, (idx / m) % m, idx / (m * m));
                let gc = if i < n && j < n && k < n {
                    center_gradients[i + n * (j + n * k)].length()
                } else {
                    0.0
                };
                (clean(node_gradients[idx].length()), clean(gc), values[idx])
            })
            .collect();
        let (mut fmin, mut fmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for &(_, _, fv) in &samples {
            if fv.is_finite() {
                fmin = fmin.min(fv);
                fmax = fmax.max(fv);
            }
        }
        let mut raw = vec![0.0f64; n * n * n];
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let mut v = samples[i + m * (j + m * k)].1;
                    for c in 0..8 {
                        let (di, dj, dk) = (c & 1, (c >> 1) & 1, c >> 2);
                        v = v.max(samples[(i + di) + m * ((j + dj) + m * (k + dk))].0);
                    }
                    raw[i + n * (j + n * k)] = v;
                }
            }
        }
        let mut bounds = vec![0.0f64; n * n * n];
        let mut global = 0.0f64;
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let mut v = 0.0f64;
                    for dk in k.saturating_sub(1)..(k + 2).min(n) {
                        for dj in j.saturating_sub(1)..(j + 2).min(n) {
                            for di in i.saturating_sub(1)..(i + 2).min(n) {
                                v = v.max(raw[di + n * (dj + n * dk)]);
                            }
                        }
                    }
                    bounds[i + n * (j + n * k)] = Self::SAFETY * v;
                    global = global.max(Self::SAFETY * v);
                }
            }
        }
        let diag = b.diagonal();
        let range_floor = if fmax > fmin && diag > 0.0 {
            (fmax - fmin) / diag
        } else {
            0.0
        };
        let floor = (0.05 * global).max(range_floor).max(1e-12);
        for v in &mut bounds {
            *v = v.max(floor);
        }
        LipschitzGrid {
            min: b.min,
            cell,
            n,
            bounds,
            global: global.max(floor),
        }
    }

    fn bound(&self, b: &Aabb) -> f64 {
        let n = self.n as i64;
        let idx = |p: DVec3| {
            let r = (p - self.min) / self.cell;
            [r.x, r.y, r.z].map(|v| {
                if v.is_finite() {
                    (v.floor() as i64).clamp(0, n - 1)
                } else {
                    0
                }
            })
        };
        let lo = idx(b.min);
        let hi = idx(b.max);
        let count = (hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1);
        if count > 64 || self.cell.min_element() <= 0.0 {
            return self.global;
        }
        let mut v = 0.0f64;
        for k in lo[2]..=hi[2] {
            for j in lo[1]..=hi[1] {
                for i in lo[0]..=hi[0] {
                    v = v.max(self.bounds[(i + n * (j + n * k)) as usize]);
                }
            }
        }
        v
    }
}

fn clean(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

/// Whether `p` is classified inside (`f < 0`); NaN counts as outside.
#[inline]
pub(crate) fn inside(v: f64) -> bool {
    v < 0.0
}

#[cfg(test)]
mod tests;
