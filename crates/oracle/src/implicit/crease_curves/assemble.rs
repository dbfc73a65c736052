//! From clipped pieces to [`Features`] with the invariants protection relies on: every open
//! curve starts and ends at a corner, bitwise equal to it; no corner lies inside a curve;
//! closed curves have no corner.
//!
//! Steps: drop points closer than the weld distance to their neighbours (a cut lands
//! anywhere between two samples), weld curve ends closer than the weld distance into one
//! exact point, split curves where a corner lies on their interior (a closed curve becomes
//! an open one from that corner to itself), and split where a curve turns by more than the
//! feature angle.

use glam::DVec3;
use mesh::{FeatureCurve, Features, UnionFind};

use super::Piece;
use mesh::geometry::segment_distance;

/// Pieces with the same ends closer than this many weld distances everywhere are one curve
/// found twice (coplanar faces: a box edge and the crossing of the two faces that meet
/// there, sampled differently).
const DUPLICATE: f64 = 100.0;

/// See the module docs; `weld` is the distance below which points are the same.
pub(in crate::implicit) fn assemble(pieces: Vec<Piece>, weld: f64, angle_deg: f64) -> Features {
    let mut pieces: Vec<Piece> = pieces
        .into_iter()
        .map(|p| clean(p, weld))
        .filter(|p| long_enough(p, weld))
        .collect();
    weld_ends(&mut pieces, weld);
    let corners = ends(&pieces);
    split_at_corners(&mut pieces, &corners, weld);
    let pieces: Vec<Piece> = pieces.into_iter().map(|p| clean(p, weld)).collect();
    let pieces = drop_duplicates(pieces, DUPLICATE * weld);
    let cos_turn = mesh::features::cos_limit(angle_deg);
    let pieces: Vec<Piece> = pieces
        .into_iter()
        .flat_map(|p| split_at_turns(p, cos_turn))
        .filter(|p| long_enough(p, weld))
        .collect();
    let corners = ends(&pieces);
    Features {
        curves: pieces
            .into_iter()
            .map(|p| FeatureCurve {
                points: p.points,
                closed: p.closed,
            })
            .collect(),
        corners,
    }
}

fn long_enough(p: &Piece, weld: f64) -> bool {
    let length: f64 = p.points.windows(2).map(|w| w[0].distance(w[1])).sum();
    p.points.len() >= if p.closed { 3 } else { 2 } && length > 2.0 * weld
}

/// `p` without interior points within `weld` of the previous point kept or of the last point
/// (the ends stay, exactly).
fn clean(mut p: Piece, weld: f64) -> Piece {
    let n = p.points.len();
    if n < 3 {
        return p;
    }
    let last = p.points[n - 1];
    let mut out = vec![p.points[0]];
    for &x in &p.points[1..n - 1] {
        if x.distance(*out.last().expect("not empty")) > weld
            && (p.closed || x.distance(last) > weld)
        {
            out.push(x);
        }
    }
    if p.closed {
        if last.distance(out[0]) > weld && last.distance(*out.last().expect("not empty")) > weld {
            out.push(last);
        }
    } else {
        out.push(last);
    }
    p.points = out;
    p
}

/// Makes the ends of open pieces within `weld` of one another the same point (the first of
/// their cluster).
fn weld_ends(pieces: &mut [Piece], weld: f64) {
    let slots: Vec<(usize, usize)> = (0..pieces.len())
        .filter(|&i| !pieces[i].closed)
        .flat_map(|i| [(i, 0), (i, pieces[i].points.len() - 1)])
        .collect();
    let at = |pieces: &[Piece], s: (usize, usize)| pieces[s.0].points[s.1];
    let mut uf = UnionFind::new(slots.len());
    for a in 0..slots.len() {
        for b in a + 1..slots.len() {
            if at(pieces, slots[a]).distance(at(pieces, slots[b])) < weld {
                uf.union(a as u32, b as u32);
            }
        }
    }
    let reps: Vec<DVec3> = (0..slots.len())
        .map(|a| at(pieces, slots[uf.find(a as u32) as usize]))
        .collect();
    for (a, &(i, k)) in slots.iter().enumerate() {
        pieces[i].points[k] = reps[a];
    }
}

/// The distinct ends of open pieces, in order of appearance.
fn ends(pieces: &[Piece]) -> Vec<DVec3> {
    let mut out: Vec<DVec3> = Vec::new();
    for p in pieces.iter().filter(|p| !p.closed) {
        for e in [p.points[0], *p.points.last().expect("pieces have points")] {
            if !out.contains(&e) {
                out.push(e);
            }
        }
    }
    out
}

/// Splits pieces where a corner lies on their interior (within `weld`, and farther than that
/// from the piece's own ends), inserting the corner exactly.
fn split_at_corners(pieces: &mut Vec<Piece>, corners: &[DVec3], weld: f64) {
    let mut i = 0;
    while i < pieces.len() {
        let hit = corners
            .iter()
            .find_map(|&c| interior_hit(&pieces[i], c, weld).map(|k| (c, k)));
        let Some((c, k)) = hit else {
            i += 1;
            continue;
        };
        // The corner goes between points k and k + 1.
        let p = pieces.swap_remove(i);
        if p.closed {
            let n = p.points.len();
            let mut points = vec![c];
            points.extend((1..=n).map(|m| p.points[(k + m) % n]));
            points.push(c);
            pieces.push(Piece {
                points,
                closed: false,
            });
        } else {
            let mut first = p.points[..=k].to_vec();
            first.push(c);
            let mut second = vec![c];
            second.extend_from_slice(&p.points[k + 1..]);
            pieces.push(Piece {
                points: first,
                closed: false,
            });
            pieces.push(Piece {
                points: second,
                closed: false,
            });
        }
        // The pieces now at i and at the end are checked again (another corner may lie on
        // them too).
    }
}

/// The segment `k` (points k, k + 1; for a closed piece k + 1 wraps) of `p` that passes
/// within `weld` of `c`, when `c` is not at one of `p`'s ends.
fn interior_hit(p: &Piece, c: DVec3, weld: f64) -> Option<usize> {
    let n = p.points.len();
    let segments = if p.closed { n } else { n - 1 };
    if !p.closed && (p.points[0].distance(c) <= weld || p.points[n - 1].distance(c) <= weld) {
        return None;
    }
    (0..segments).find(|&k| segment_distance(p.points[k], p.points[(k + 1) % n], c) < weld)
}

/// `p` split at its points where the polyline turns by the feature angle or more.
fn split_at_turns(p: Piece, cos_turn: f64) -> Vec<Piece> {
    let n = p.points.len();
    let turns = |i: usize| {
        let (a, b, c) = (
            p.points[(i + n - 1) % n],
            p.points[i],
            p.points[(i + 1) % n],
        );
        (b - a).normalize_or_zero().dot((c - b).normalize_or_zero()) < cos_turn
    };
    let candidates: Vec<usize> = if p.closed {
        (0..n).collect()
    } else {
        (1..n.saturating_sub(1)).collect()
    };
    let at: Vec<usize> = candidates.into_iter().filter(|&i| turns(i)).collect();
    if at.is_empty() || n < 3 {
        return vec![p];
    }
    let points = if p.closed {
        // Start at the first turn, and come back to it.
        let s = at[0];
        (0..=n).map(|m| p.points[(s + m) % n]).collect()
    } else {
        p.points.clone()
    };
    let cuts: Vec<usize> = if p.closed {
        at.iter().map(|&i| (i + n - at[0]) % n).chain([n]).collect()
    } else {
        at.iter().copied().chain([n - 1]).collect()
    };
    let mut out = Vec::new();
    let mut from = 0;
    for &to in &cuts {
        if to > from {
            out.push(Piece {
                points: points[from..=to].to_vec(),
                closed: false,
            });
        }
        from = to;
    }
    out
}

/// `pieces` without the ones that repeat an earlier piece: the same ends (both closed, or
/// the same two corners) and every point of each within `tol` of the other.
fn drop_duplicates(pieces: Vec<Piece>, tol: f64) -> Vec<Piece> {
    let ends = |p: &Piece| {
        let (a, b) = (p.points[0], *p.points.last().expect("pieces have points"));
        (!p.closed).then_some([a, b])
    };
    let near = |p: &Piece, q: &Piece| {
        let n = q.points.len();
        let segments = if q.closed { n } else { n - 1 };
        p.points.iter().all(|&x| {
            (0..segments).any(|k| segment_distance(q.points[k], q.points[(k + 1) % n], x) < tol)
        })
    };
    let mut kept: Vec<Piece> = Vec::new();
    for p in pieces {
        let repeats = kept.iter().any(|q| {
            let same_ends = match (ends(&p), ends(q)) {
                (None, None) => true,
                (Some([a, b]), Some([c, d])) => (a == c && b == d) || (a == d && b == c),
                _ => false,
            };
            same_ends && near(&p, q) && near(q, &p)
        });
        if !repeats {
            kept.push(p);
        }
    }
    kept
}
