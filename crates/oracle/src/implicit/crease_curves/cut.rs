//! Cutting a traced candidate curve to the pieces where it is a crease.

use glam::DVec3;

use super::Piece;

/// Where a candidate curve is a crease, as its finder tests it.
pub(in crate::implicit) trait Keep {
    /// Whether the point `x` of the candidate is kept.
    fn keep(&self, x: DVec3) -> bool;
    /// The part of [`Keep::keep`] decided at `x` itself; where it changes along the
    /// candidate the cut is exact (the rest, probed next to `x`, is good to the probe).
    fn keep_point(&self, x: DVec3) -> bool;
    /// The point of the candidate nearest to `x` (which is near it).
    fn project(&self, x: DVec3) -> DVec3;
}

/// The pieces of the candidate `points` (closing if `closed`) where `k` keeps it, tested at
/// points at most `step` apart and cut where that changes, by `bisections` halvings of the
/// segment where it does.
pub(in crate::implicit) fn cut_to(
    k: &impl Keep,
    points: &[DVec3],
    closed: bool,
    step: f64,
    bisections: usize,
) -> Vec<Piece> {
    let points = densified(k, points, closed, step);
    let n = points.len();
    if n < 2 {
        return Vec::new();
    }
    let kept: Vec<bool> = points.iter().map(|&x| k.keep(x)).collect();
    if kept.iter().all(|&b| b) {
        return vec![Piece { points, closed }];
    }
    if !kept.iter().any(|&b| b) {
        return Vec::new();
    }
    // Walk from a dropped point (a closed curve: around once from there).
    let start = if closed {
        kept.iter()
            .position(|&b| !b)
            .expect("some point is dropped")
    } else {
        0
    };
    let steps = if closed { n } else { n - 1 };
    let mut pieces = Vec::new();
    let mut current: Option<Vec<DVec3>> = kept[start].then(|| vec![points[start]]);
    for s in 0..steps {
        let (i, j) = ((start + s) % n, (start + s + 1) % n);
        let (a, b) = (points[i], points[j]);
        match (kept[i], kept[j]) {
            (true, true) => current.as_mut().expect("a piece is open").push(b),
            (false, false) => {}
            (true, false) => {
                let mut piece = current.take().expect("a piece is open");
                piece.push(cut(k, a, b, bisections));
                pieces.push(piece);
            }
            (false, true) => current = Some(vec![cut(k, b, a, bisections), b]),
        }
    }
    pieces.extend(current);
    pieces
        .into_iter()
        .map(|points| Piece {
            points,
            closed: false,
        })
        .collect()
}

/// `points` with points added (projected onto the candidate) so that none is more than
/// `step` from the next.
fn densified(k: &impl Keep, points: &[DVec3], closed: bool, step: f64) -> Vec<DVec3> {
    let n = points.len();
    let segments = if closed { n } else { n.saturating_sub(1) };
    let mut out = Vec::with_capacity(n);
    for s in 0..segments {
        let (a, b) = (points[s], points[(s + 1) % n]);
        out.push(a);
        let m = (a.distance(b) / step).ceil().clamp(1.0, 1e5) as usize;
        for i in 1..m {
            out.push(k.project(a.lerp(b, i as f64 / m as f64)));
        }
    }
    if !closed {
        out.extend(points.last());
    }
    out
}

/// The point between `inside` (kept) and `outside` (dropped) where the candidate stops
/// being kept, by bisection on the segment with each midpoint projected onto the curve:
/// on [`Keep::keep_point`] when that changes between the two (an exact cut), else on
/// [`Keep::keep`].
fn cut(k: &impl Keep, inside: DVec3, outside: DVec3, bisections: usize) -> DVec3 {
    let exact = !k.keep_point(outside);
    let test = |x: DVec3| {
        if exact {
            k.keep_point(x)
        } else {
            k.keep(x)
        }
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut best = inside;
    for _ in 0..bisections {
        let mid = 0.5 * (lo + hi);
        let x = k.project(inside.lerp(outside, mid));
        if test(x) {
            lo = mid;
            best = x;
        } else {
            hi = mid;
        }
    }
    best
}
