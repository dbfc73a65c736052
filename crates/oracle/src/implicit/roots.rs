//! Root finding along a line that cannot skip a crossing (given a valid Lipschitz bound).
//!
//! See the module docs of [`super`] for the method and its guarantee.

use glam::DVec3;
use smallvec::SmallVec;

use super::{inside, ImplicitSurface};
use crate::surface::{Aabb, CrossingKind};

/// A crossing in segment parameters.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RawCrossing {
    pub t: f64,
    pub kind: CrossingKind,
    /// Whether the line goes from outside to inside here (meaningful for transversal ones).
    pub entering: bool,
}

#[derive(Clone, Copy, Debug)]
enum Leaf {
    /// A short interval with a sign change.
    Bracket { t0: f64, f0: f64, t1: f64, f1: f64 },
    /// A short same-sign interval that the Lipschitz test could not discard.
    Suspect { t0: f64, f0: f64, t1: f64, f1: f64 },
}

/// Intervals processed per query before the splitting gives up refining (a guard
/// against pathological fields; normal queries use a few dozen).
const MAX_INTERVALS: usize = 1 << 18;

/// Crossings found along one query; a query rarely has more than a few.
pub(crate) type Found = SmallVec<[RawCrossing; 4]>;

/// An interval of the subdivision: ends, values, depth, and the Lipschitz bound
/// inherited from the interval it was computed on (valid on every sub-interval).
#[derive(Clone, Copy)]
struct Interval {
    t0: f64,
    f0: f64,
    t1: f64,
    f1: f64,
    depth: u32,
    bound: f64,
    /// Length (in t) of the interval the bound was computed on; NaN before any.
    bound_span: f64,
}

/// All crossings of `a + t d`, `t ∈ [t_lo, t_hi]`, sorted by t and deduplicated.
///
/// Works without heap allocation in the common case (small inline stacks): the
/// mesher calls this for every new Delaunay facet.
pub(crate) fn find_crossings(
    s: &ImplicitSurface,
    a: DVec3,
    d: DVec3,
    t_lo: f64,
    t_hi: f64,
) -> Found {
    let mut found = Found::new();
    let len = d.length();
    if !(len > 0.0) || !(t_hi >= t_lo) {
        return found;
    }
    let diag = s.bbox.diagonal();
    let g = |t: f64| s.value(a + t * d);
    let tol_t = (s.root_tol() / len).max(f64::EPSILON * t_hi.abs().max(1.0));
    let tan_tol = s.params.tangent_tolerance * diag;

    let leaves = subdivide(s, a, d, t_lo, t_hi);

    let mut i = 0;
    while i < leaves.len() {
        match leaves[i] {
            Leaf::Bracket { t0, f0, t1, f1 } => {
                let t = refine_root(&g, t0, f0, t1, f1, tol_t);
                found.push(RawCrossing {
                    t,
                    kind: CrossingKind::Transversal,
                    entering: !inside(f0),
                });
                i += 1;
            }
            Leaf::Suspect { t0, f0, .. } => {
                // Gather the run of adjacent suspects into nodes (t, f).
                let mut nodes: SmallVec<[(f64, f64); 16]> = SmallVec::new();
                nodes.push((t0, f0));
                let mut j = i;
                while j < leaves.len() {
                    match leaves[j] {
                        Leaf::Suspect { t0, t1, f1, .. } if t0 == nodes[nodes.len() - 1].0 => {
                            nodes.push((t1, f1));
                            j += 1;
                        }
                        _ => break,
                    }
                }
                let bracket_left =
                    i > 0 && matches!(leaves[i - 1], Leaf::Bracket { t1, .. } if t1 == nodes[0].0);
                let bracket_right = j < leaves.len()
                    && matches!(leaves[j], Leaf::Bracket { t0, .. } if t0 == nodes[nodes.len() - 1].0);
                examine_run(
                    s,
                    &g,
                    a,
                    d,
                    &nodes,
                    (bracket_left, bracket_right),
                    (t_lo, t_hi),
                    tol_t,
                    tan_tol,
                    &mut found,
                );
                i = j;
            }
        }
    }

    found.sort_by(|x, y| x.t.total_cmp(&y.t));
    dedup(&mut found, 4.0 * tol_t);
    found
}

/// Subdivides `[t_lo, t_hi]` along `a + t d` until every piece is culled by the Lipschitz
/// bound, brackets a sign change, or is too small to decide (a suspect); returns the leaves
/// sorted by t. `d` is non-zero and `t_lo <= t_hi` (checked by [`find_crossings`]).
#[inline]
fn subdivide(s: &ImplicitSurface, a: DVec3, d: DVec3, t_lo: f64, t_hi: f64) -> SmallVec<[Leaf; 8]> {
    let len = d.length();
    let g = |t: f64| s.value(a + t * d);
    let min_len = s.params.min_interval * s.bbox.diagonal();
    // Depth first and left first, so leaves come out sorted by t.
    let mut leaves: SmallVec<[Leaf; 8]> = SmallVec::new();
    let mut stack: SmallVec<[Interval; 64]> = SmallVec::new();
    let (f_lo, f_hi) = s.value_pair(a + t_lo * d, a + t_hi * d);
    stack.push(Interval {
        t0: t_lo,
        f0: f_lo,
        t1: t_hi,
        f1: f_hi,
        depth: 0,
        bound: f64::NAN,
        bound_span: f64::NAN,
    });
    // A fresh local bound over the interval's own box (its children inherit it).
    let refresh_bound = |iv: &mut Interval| {
        iv.bound = s.lipschitz_bound(&Aabb::new(a + iv.t0 * d, a + iv.t1 * d));
        iv.bound_span = iv.t1 - iv.t0;
    };
    let mut processed = 0usize;
    while let Some(mut iv) = stack.pop() {
        let Interval {
            t0,
            f0,
            t1,
            f1,
            depth,
            ..
        } = iv;
        processed += 1;
        let ell = (t1 - t0) * len;
        let stop = ell <= min_len || depth >= 60 || processed >= MAX_INTERVALS;
        let same_sign = inside(f0) == inside(f1);
        if same_sign {
            // NaN counts as outside, and a NaN value says nothing about its neighbourhood:
            // an interval with NaN at both ends is taken to hold no surface (a region where
            // f is undefined, `sqrt` of a negative number); with NaN at one end it is split
            // until its finite end's side is found, since surface may lie between (an inside
            // region next to the undefined one), and dropped at the stop length (a jump to
            // NaN is no zero of f, and the bracket beside it, if any, was found).
            let nan = (f0.is_nan(), f1.is_nan());
            if nan.0 && nan.1 {
                continue;
            }
            if nan.0 || nan.1 {
                if !stop {
                    push_halves(&mut stack, iv, &g);
                }
                continue;
            }
            // No zero when |f0| + |f1| > L ℓ. A bound over a box is valid over every
            // sub-box: try the ancestor's bound first, and compute a fresh (tighter) local
            // one only when that fails. A NaN bound proves nothing.
            let sum = f0.abs() + f1.abs();
            if sum == 0.0 && plateau(&g, t0, t1) {
                // f is exactly 0 all along (`min(0, g)` outside g's solid): no bound can
                // cull it, and splitting it down to the stop length cost thousands of
                // evaluations per query. Zero counts as outside, so a plateau is no surface.
                continue;
            }
            let culls = |bound: f64| sum > bound * ell * (1.0 + 1e-12);
            if iv.bound.is_finite() && culls(iv.bound) {
                continue;
            }
            if !(t1 - t0 >= iv.bound_span) {
                refresh_bound(&mut iv);
                if culls(iv.bound) {
                    continue;
                }
            }
            // f flat next to its zeros (a power of a distance): the Lipschitz test fails
            // down to the stop length, the range over the piece's box does not.
            if s.one_side_over(&Aabb::new(a + t0 * d, a + t1 * d)) {
                continue;
            }
            if stop {
                leaves.push(Leaf::Suspect { t0, f0, t1, f1 });
                continue;
            }
        } else if stop {
            leaves.push(Leaf::Bracket { t0, f0, t1, f1 });
            continue;
        } else if !(t1 - t0 >= iv.bound_span) {
            // A sign change: the margins below need the tightest bound available.
            refresh_bound(&mut iv);
        }
        // Undecided. |f(t)| ≥ |f0| − L·len·|t − t0| > 0 near t0 (and likewise near
        // t1), so zeros can only lie in the core between those two margins. When the
        // bound is close to the slope of f along the line — a distance-like field
        // crossed near its normal, as a dual edge usually is — the core is a small
        // fraction of the interval, and two evaluations at its ends shrink the interval
        // far more than two bisections would.
        let scale = iv.bound * len;
        let ta = t0 + f0.abs() / scale;
        let tb = t1 - f1.abs() / scale;
        if ta > t0 && tb < t1 && ta < tb && tb - ta <= 0.25 * (t1 - t0) {
            let (fa, fb) = s.value_pair(a + ta * d, a + tb * d);
            // The three pieces tile [t0, t1], so the leaves stay in order and
            // adjacent as with bisection. The margins only choose split points:
            // the outer pieces are tested like any other interval (and pass the
            // test at once when the bound holds), so no crossing depends on them.
            let piece = |t0, f0, t1, f1| Interval {
                t0,
                f0,
                t1,
                f1,
                depth: depth + 1,
                ..iv
            };
            stack.push(piece(tb, fb, t1, f1));
            stack.push(piece(ta, fa, tb, fb));
            stack.push(piece(t0, f0, ta, fa));
            continue;
        }
        push_halves(&mut stack, iv, &g);
    }
    leaves
}

/// Bisects `iv`: its two halves go on the stack, the left one on top (leaves come out sorted).
fn push_halves(stack: &mut SmallVec<[Interval; 64]>, iv: Interval, g: &impl Fn(f64) -> f64) {
    let tm = 0.5 * (iv.t0 + iv.t1);
    let fm = g(tm);
    let depth = iv.depth + 1;
    stack.push(Interval {
        t0: tm,
        f0: fm,
        depth,
        ..iv
    });
    stack.push(Interval {
        t1: tm,
        f1: fm,
        depth,
        ..iv
    });
}

/// Whether `g` is exactly 0 at [`PLATEAU_PROBES`] evenly spaced points inside `[t0, t1]`
/// (its ends are): a plateau of zeros, not a surface. Exact zeros at many points are not
/// generic, so this takes only fields that are 0 on a whole region.
fn plateau(g: &impl Fn(f64) -> f64, t0: f64, t1: f64) -> bool {
    (1..=PLATEAU_PROBES).all(|k| g(t0 + (t1 - t0) * k as f64 / (PLATEAU_PROBES + 1) as f64) == 0.0)
}

/// Interior probes of [`plateau`].
const PLATEAU_PROBES: usize = 7;

/// Looks for a same-sign minimum of |f| in a run of undecided intervals.
#[allow(clippy::too_many_arguments)]
fn examine_run(
    s: &ImplicitSurface,
    g: &impl Fn(f64) -> f64,
    a: DVec3,
    d: DVec3,
    nodes: &[(f64, f64)],
    bracket_sides: (bool, bool),
    ends: (f64, f64),
    tol_t: f64,
    tan_tol: f64,
    found: &mut Found,
) {
    let outside = !inside(nodes[0].1);
    let sigma = if outside { 1.0 } else { -1.0 };
    let h = |t: f64| sigma * g(t);
    // Search around the best node that is a local minimum of σf among the nodes. An end
    // node next to a bracket is only the approach to that bracket's root (the values fall
    // towards it), so it is not a candidate: skipping it avoids a needless minimisation
    // beside every transversal crossing.
    let last = nodes.len() - 1;
    let hv = |i: usize| sigma * nodes[i].1;
    let candidate = |i: usize| {
        let left_ok = if i == 0 {
            !bracket_sides.0
        } else {
            hv(i) <= hv(i - 1)
        };
        let right_ok = if i == last {
            !bracket_sides.1
        } else {
            hv(i) <= hv(i + 1)
        };
        left_ok && right_ok
    };
    let Some(k) = (0..nodes.len())
        .filter(|&i| candidate(i))
        .min_by(|&x, &y| hv(x).total_cmp(&hv(y)))
    else {
        return;
    };
    let lo = nodes[k.saturating_sub(1)].0;
    let hi = nodes[(k + 1).min(nodes.len() - 1)].0;
    let (t_star, m) = golden_min(&h, lo, hi, tol_t);
    if m < 0.0 {
        // The line dips to the other side: two crossings around the minimiser.
        let (f_lo, f_hi, f_star) = (g(lo), g(hi), g(t_star));
        if inside(f_lo) != inside(f_star) {
            let t = refine_root(g, lo, f_lo, t_star, f_star, tol_t);
            found.push(RawCrossing {
                t,
                kind: CrossingKind::Transversal,
                entering: outside,
            });
        }
        if inside(f_hi) != inside(f_star) {
            let t = refine_root(g, t_star, f_star, hi, f_hi, tol_t);
            found.push(RawCrossing {
                t,
                kind: CrossingKind::Transversal,
                entering: !outside,
            });
        }
        return;
    }
    let p = a + t_star * d;
    let grad = s.gradient(p);
    let gl = grad.length();
    // A minimum of 0 where the gradient vanishes too is a flat touch (or a plateau of
    // zeros), not a grazed surface: nothing there is inside.
    if !(m <= gl * tan_tol) || !(gl > 0.0) {
        return;
    }
    let first = nodes[0].0;
    let last = nodes[nodes.len() - 1].0;
    let near = |t: f64| (t_star - t).abs() <= 2.0 * tol_t;
    if (near(first) && bracket_sides.0) || (near(last) && bracket_sides.1) {
        // Only the approach to a neighbouring transversal root.
        return;
    }
    let at_end = near(ends.0) || near(ends.1);
    let along = if gl > 0.0 {
        grad.dot(d.normalize_or_zero()) / gl
    } else {
        0.0
    };
    let kind = if at_end && along.abs() > 1e-3 {
        CrossingKind::Transversal
    } else {
        CrossingKind::Tangential
    };
    found.push(RawCrossing {
        t: t_star,
        kind,
        entering: along < 0.0,
    });
}

/// Golden-section minimisation of `h` on `[lo, hi]`; returns the best point seen.
fn golden_min(h: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, tol: f64) -> (f64, f64) {
    const R: f64 = 0.618_033_988_749_894_9;
    let mut best = (lo, h(lo));
    let hv = h(hi);
    if hv < best.1 {
        best = (hi, hv);
    }
    let mut x1 = hi - R * (hi - lo);
    let mut x2 = lo + R * (hi - lo);
    let mut h1 = h(x1);
    let mut h2 = h(x2);
    for _ in 0..200 {
        if h1 < best.1 {
            best = (x1, h1);
        }
        if h2 < best.1 {
            best = (x2, h2);
        }
        if hi - lo <= tol || best.1 < 0.0 {
            break;
        }
        if h1 <= h2 {
            hi = x2;
            x2 = x1;
            h2 = h1;
            x1 = hi - R * (hi - lo);
            h1 = h(x1);
        } else {
            lo = x1;
            x1 = x2;
            h1 = h2;
            x2 = lo + R * (hi - lo);
            h2 = h(x2);
        }
    }
    best
}

/// Refines a bracketed root (`inside(f0) != inside(f1)`) by the Illinois variant of regula
/// falsi, with bisection whenever the bracket fails to halve over three steps.
pub(crate) fn refine_root(
    g: &impl Fn(f64) -> f64,
    mut t0: f64,
    mut f0: f64,
    mut t1: f64,
    mut f1: f64,
    tol: f64,
) -> f64 {
    // Real values at the bracket ends (f0/f1 get halved by the Illinois rule).
    let (mut r0, mut r1) = (f0, f1);
    let mut side = 0i8;
    let mut width_mark = t1 - t0;
    for it in 0..300 {
        let w = t1 - t0;
        if !(w > tol) {
            break;
        }
        if it % 3 == 0 {
            if it > 0 && w > 0.5 * width_mark {
                // Stagnating: force a bisection step this round.
                side = 0;
                let tm = 0.5 * (t0 + t1);
                let fm = g(tm);
                if fm == 0.0 && r0 != 0.0 && r1 != 0.0 {
                    return tm;
                }
                if inside(fm) == inside(r0) {
                    t0 = tm;
                    f0 = fm;
                    r0 = fm;
                } else {
                    t1 = tm;
                    f1 = fm;
                    r1 = fm;
                }
                width_mark = t1 - t0;
                continue;
            }
            width_mark = w;
        }
        let mut tm = (t0 * f1 - t1 * f0) / (f1 - f0);
        if !(tm > t0 && tm < t1) {
            tm = 0.5 * (t0 + t1);
        }
        let fm = g(tm);
        // An exact zero is the root, unless the outside end is 0 too: then f may be 0 on a
        // whole stretch (a plateau, `min(0, g)`), which counts as outside, and the root is
        // where the inside ends.
        if fm == 0.0 && r0 != 0.0 && r1 != 0.0 {
            return tm;
        }
        if inside(fm) == inside(r0) {
            t0 = tm;
            f0 = fm;
            r0 = fm;
            if side == -1 {
                f1 *= 0.5;
            }
            side = -1;
        } else {
            t1 = tm;
            f1 = fm;
            r1 = fm;
            if side == 1 {
                f0 *= 0.5;
            }
            side = 1;
        }
    }
    // Linear interpolation of the real end values, kept inside the bracket.
    let t = (t0 * r1 - t1 * r0) / (r1 - r0);
    if t >= t0 && t <= t1 {
        t
    } else if r0.abs() <= r1.abs() {
        t0
    } else {
        t1
    }
}

/// Merges crossings closer than `tol` (in t): an in/out pair of transversal crossings
/// becomes one tangential contact; a tangential contact next to a transversal crossing
/// is absorbed by it.
fn dedup(v: &mut Found, tol: f64) {
    if v.len() < 2 {
        return;
    }
    let mut out = Found::new();
    for &c in v.iter() {
        if let Some(last) = out.last_mut() {
            if c.t - last.t <= tol {
                match (last.kind, c.kind) {
                    (CrossingKind::Transversal, CrossingKind::Transversal)
                        if last.entering != c.entering =>
                    {
                        last.kind = CrossingKind::Tangential;
                        last.t = 0.5 * (last.t + c.t);
                    }
                    (CrossingKind::Tangential, CrossingKind::Transversal) => *last = c,
                    _ => {}
                }
                continue;
            }
        }
        out.push(c);
    }
    *v = out;
}
