//! Tracing the crossing of two sheets by predictor–corrector.
//!
//! From a seed on both zero sets, a trace steps along the tangent `∇a × ∇b`, projects back
//! onto both zero sets, and shortens the step when the projection fails or the tangent turns
//! by more than [`MAX_TURN_DEG`] (the polyline then follows the curve to a small fraction of
//! its radius of curvature: protection places its balls on the polyline). A trace ends when
//! it comes back to its seed (a closed curve), leaves the bounds, or the sheets meet
//! tangentially; an open trace is traced from the seed the other way too.

use glam::DVec3;
use mesh::geometry::segment_distance;

use super::TwoSheets;
use crate::surface::Aabb;

/// Largest turn of the tangent between consecutive points of a trace.
const MAX_TURN_DEG: f64 = 2.0;
/// Longest step of a trace, as a fraction of the bbox diagonal.
const MAX_STEP: f64 = 1.0 / 300.0;
/// Steps of one trace at most (a safeguard: a trace across the bbox takes ~300 at full step).
const MAX_STEPS: usize = 200_000;

/// Gauss–Newton projection of `x` onto both sheets' zero sets (the minimum-norm step
/// `x ← x − Jᵀ(JJᵀ)⁻¹ r` for the residual `r = (a(x), b(x))`); `None` when it does not
/// converge or the sheets are tangent there. `diag` scales the tolerances.
pub(in crate::implicit) fn newton2(s: &impl TwoSheets, mut x: DVec3, diag: f64) -> Option<DVec3> {
    let goal = 1e-14 * diag;
    for _ in 0..40 {
        let ([ra, rb], [ga, gb]) = s.values_and_gradients(x);
        if !(ra.is_finite() && rb.is_finite()) {
            return None;
        }
        if ra.abs().max(rb.abs()) <= goal {
            return Some(x);
        }
        let (a, b, d) = (ga.dot(ga), ga.dot(gb), gb.dot(gb));
        let det = a * d - b * b;
        if !(det > 1e-12 * a * d) {
            return None;
        }
        let la = (d * ra - b * rb) / det;
        let lb = (a * rb - b * ra) / det;
        let step = la * ga + lb * gb;
        if !(step.length() <= 0.1 * diag) {
            return None;
        }
        x -= step;
    }
    let [ra, rb] = s.values(x);
    (ra.abs().max(rb.abs()) <= 1e3 * goal).then_some(x)
}

/// The unit tangent `∇a × ∇b` at `x`, `None` where the sheets are (nearly) tangent.
fn tangent(s: &impl TwoSheets, x: DVec3) -> Option<DVec3> {
    let [ga, gb] = s.gradients(x);
    let t = ga.normalize_or_zero().cross(gb.normalize_or_zero());
    (t.length() > 1e-6).then(|| t.normalize())
}

/// The crossing of the two sheets through `seed`, within `bounds`: its points and whether
/// it closes.
pub(in crate::implicit) fn trace(
    s: &impl TwoSheets,
    seed: DVec3,
    bounds: &Aabb,
    diag: f64,
) -> (Vec<DVec3>, bool) {
    let Some(t0) = tangent(s, seed) else {
        return (Vec::new(), false);
    };
    let (forward, closed) = march(s, seed, t0, bounds, diag);
    if closed {
        return (forward, true);
    }
    let (mut backward, _) = march(s, seed, -t0, bounds, diag);
    backward.reverse();
    backward.pop();
    backward.extend(forward);
    (backward, false)
}

/// One direction of [`trace`]: from `start` along `dir` first.
fn march(
    s: &impl TwoSheets,
    start: DVec3,
    dir: DVec3,
    bounds: &Aabb,
    diag: f64,
) -> (Vec<DVec3>, bool) {
    let h_max = MAX_STEP * diag;
    let h_min = 1e-7 * diag;
    let cos_turn = MAX_TURN_DEG.to_radians().cos();
    let mut points = vec![start];
    let (mut x, mut t) = (start, dir);
    let mut h = h_max;
    let mut travelled = 0.0;
    for _ in 0..MAX_STEPS {
        // Predict, correct, and check; halve the step until it passes.
        let next = loop {
            let y = newton2(s, x + h * t, diag);
            let ty = y
                .and_then(|y| tangent(s, y))
                .map(|ty| if ty.dot(t) < 0.0 { -ty } else { ty });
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

/// Whether `x` is within `d` of the polyline `points` (its segments, open).
pub(in crate::implicit) fn near_polyline(points: &[DVec3], x: DVec3, d: f64) -> bool {
    points
        .windows(2)
        .any(|w| segment_distance(w[0], w[1], x) < d)
        || points.iter().any(|p| p.distance(x) < d)
}
