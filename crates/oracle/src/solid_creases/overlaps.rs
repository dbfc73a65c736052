//! Input edges that overlap along a line without sharing their ends: two cubes of a soup
//! that share half an edge, boxes stacked with an offset. Each edge alone sees only its own
//! faces' half-planes, and its midpoint may sit at the other edge's end, so the solid's
//! cross-section there (a contact, a crease of the union) is misread. Such pieces are split
//! at each other's ends and the coinciding parts merged, with all their half-planes.

use std::collections::HashMap;

use glam::DVec3;

use super::Piece;

/// `pieces` (of input edges) with the pieces that lie on one line split at each other's
/// ends, and the pieces that then coincide merged into one with the half-planes of all.
/// `tolerance` is how far an end may be from another piece's line and still split it.
pub(super) fn split_overlaps(pieces: Vec<Piece>, tolerance: f64) -> Vec<Piece> {
    let mut lines: HashMap<[i64; 6], Vec<usize>> = HashMap::new();
    for (k, p) in pieces.iter().enumerate() {
        if let Some(key) = line_key(p.a, p.b, tolerance) {
            lines.entry(key).or_default().push(k);
        }
    }
    let mut split: Vec<Option<Vec<Piece>>> = (0..pieces.len()).map(|_| None).collect();
    for group in lines.values().filter(|g| g.len() > 1) {
        let ends: Vec<DVec3> = group
            .iter()
            .flat_map(|&k| [pieces[k].a, pieces[k].b])
            .collect();
        for &k in group {
            let p = &pieces[k];
            let d = p.b - p.a;
            let len = d.length();
            let dir = d / len;
            let mut cuts: Vec<(f64, DVec3)> = ends
                .iter()
                .map(|&e| (dir.dot(e - p.a), e))
                .filter(|&(t, e)| {
                    t > tolerance && t < len - tolerance && (p.a + t * dir).distance(e) <= tolerance
                })
                .collect();
            if cuts.is_empty() {
                continue;
            }
            cuts.sort_by(|x, y| x.0.total_cmp(&y.0));
            cuts.dedup_by(|x, y| x.1 == y.1);
            let mut points = vec![p.a];
            points.extend(cuts.iter().map(|c| c.1));
            points.push(p.b);
            split[k] = Some(
                points
                    .windows(2)
                    .map(|w| Piece {
                        a: w[0],
                        b: w[1],
                        sheets: p.sheets.clone(),
                        from_edge: p.from_edge,
                    })
                    .collect(),
            );
        }
    }
    // Merge the pieces with the same two ends (bitwise: the cuts are the other pieces' own
    // end points), keeping the first's place.
    let mut out: Vec<Piece> = Vec::with_capacity(pieces.len());
    let mut index: HashMap<[u64; 6], usize> = HashMap::new();
    for (p, s) in pieces.into_iter().zip(split) {
        for piece in s.unwrap_or_else(|| vec![p]) {
            let key = ends_key(piece.a, piece.b);
            match index.get(&key) {
                Some(&i) => {
                    let merged = &mut out[i].sheets;
                    for s in piece.sheets {
                        if !merged.contains(&s) {
                            merged.push(s);
                        }
                    }
                }
                None => {
                    index.insert(key, out.len());
                    out.push(piece);
                }
            }
        }
    }
    out
}

/// The line through `a` and `b`, quantised: its direction (the sign making the largest
/// component positive) and its point nearest the origin. `None` for a point.
fn line_key(a: DVec3, b: DVec3, tolerance: f64) -> Option<[i64; 6]> {
    let d = (b - a).normalize_or_zero();
    if d == DVec3::ZERO {
        return None;
    }
    let big = if d.x.abs() >= d.y.abs() && d.x.abs() >= d.z.abs() {
        d.x
    } else if d.y.abs() >= d.z.abs() {
        d.y
    } else {
        d.z
    };
    let d = if big < 0.0 { -d } else { d };
    let foot = a - a.dot(d) * d;
    let q = |x: f64, step: f64| (x / step).round() as i64;
    Some([
        q(d.x, 1e-7),
        q(d.y, 1e-7),
        q(d.z, 1e-7),
        q(foot.x, 4.0 * tolerance),
        q(foot.y, 4.0 * tolerance),
        q(foot.z, 4.0 * tolerance),
    ])
}

/// The two ends as bits, in a fixed order.
fn ends_key(a: DVec3, b: DVec3) -> [u64; 6] {
    let (a, b) = (
        a.to_array().map(f64::to_bits),
        b.to_array().map(f64::to_bits),
    );
    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
    [lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]]
}
