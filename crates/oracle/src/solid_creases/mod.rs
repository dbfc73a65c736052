//! The sharp creases of a [`WindingSolid`]'s boundary, as [`Features`] to protect.
//!
//! The boundary of `{ w ≥ ½ }` is made of pieces of the input's triangles (and, for open
//! inputs, of films spanning holes). It turns sharply where
//! * it follows an input edge whose two faces meet at an angle (the input's own creases),
//!   and only where the edge is on the boundary: where a cube's edge runs inside another
//!   overlapping cube, it is not;
//! * it passes from one triangle to another that crosses it (the intersection curves of
//!   overlapping or self-intersecting shells), where the solid is a wedge there rather than
//!   a flat continuation across the crossing;
//! * a film leaves an open edge of the input at an angle.
//!
//! Every such curve is cut into *pieces* (input edges split where other triangles cross
//! them and where overlapping edges end, chords of crossing triangle pairs split where a
//! third triangle crosses them); on a piece the solid's cross-section is one wedge, so one
//! small circle of probes of `w` around its midpoint classifies it (see `geometry::classify`).
//! The crease pieces are welded and chained into curves between corners with
//! [`mesh::features::chain_edges`].

mod geometry;
mod overlaps;
#[cfg(test)]
mod tests;

use std::collections::HashMap;

use glam::DVec3;
use mesh::{EdgeTable, Features};
use rayon::prelude::*;

use crate::mesh_surface::MeshSurfaceParams;
use crate::surface::Surface;
use crate::WindingSolid;
use geometry::{classify, crossing_segment, Around, CutPoint};

/// What [`crease_features`] looks for.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CreaseOptions {
    /// Feature angle in degrees: a crease whose boundary turns by more (0° flat, 180° a knife
    /// edge) is a feature, and a curve turning by more at a point gets a corner there.
    pub angle_deg: f64,
    /// At most this many candidate triangle pairs are tested for crossings.
    pub pair_budget: usize,
    /// The scale at which a crease at an open edge must still be one (0: no check). Where
    /// the boundary leaves an open edge onto a film, the film may span a crack between
    /// patches that do not quite meet (T-junctions whose vertices moved, mismatched seams):
    /// seen from this far away, the boundary passes from the patch on one side to the patch
    /// on the other, and turns only as much as they do. The run's size bound is a good value:
    /// a step narrower than an output edge is no shape the output can keep.
    pub film_scale: f64,
}

impl Default for CreaseOptions {
    fn default() -> Self {
        CreaseOptions {
            angle_deg: 60.0,
            pair_budget: MeshSurfaceParams::default().self_intersection_budget,
            film_scale: 0.0,
        }
    }
}

/// What [`crease_features`] found, for the run's report.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CreaseReport {
    /// Pieces of input edges on the boundary that are creases.
    pub edge_pieces: usize,
    /// Pieces of open edges where the boundary turns onto a film, but turns by no more
    /// than the angle seen from [`CreaseOptions::film_scale`] away: steps across cracks,
    /// not protected.
    pub crack_steps: usize,
    /// Crossing triangle pairs, and the pieces of their chords that are creases.
    pub crossing_pairs: usize,
    /// Pieces of crossing chords that are creases of the boundary.
    pub crossing_pieces: usize,
    /// Pieces (edges or chords) where parts of the solid touch: four or more inside/outside
    /// changes around them, so the boundary is not a manifold there. Not protected.
    pub contact_pieces: usize,
    /// Total length of those contact pieces.
    pub contact_length: f64,
    /// Up to 20 midpoints of contact pieces, to look at.
    pub contact_examples: Vec<DVec3>,
    /// Every contact piece, as its two ends.
    pub contacts: Vec<[DVec3; 2]>,
    /// Whether every crossing pair was found (the pair budget was not reached).
    pub pairs_complete: bool,
}

/// A piece of curve to classify: its ends and the triangles' half-planes at it.
struct Piece {
    a: DVec3,
    b: DVec3,
    sheets: Vec<DVec3>,
    from_edge: bool,
}

/// The creases of `solid`'s boundary sharper than `options.angle_deg`, chained into curves
/// with their corners, and what was found on the way (see the module docs).
pub fn crease_features(solid: &WindingSolid, options: &CreaseOptions) -> (Features, CreaseReport) {
    let (features, report) = analyse(solid, options);
    // The contacts are what sealing asks the solid for (`Surface::contact_segments`); with
    // the default angle and budget they are the ones it would find itself (`film_scale`
    // changes only creases), so it need not run the analysis again.
    let defaults = CreaseOptions::default();
    if options.angle_deg == defaults.angle_deg && options.pair_budget == defaults.pair_budget {
        solid.remember_contacts(&report.contacts);
    }
    (features, report)
}

/// [`crease_features`] without keeping the contacts in the solid (what the solid itself
/// runs to find them: it keeps them).
pub(crate) fn analyse(solid: &WindingSolid, options: &CreaseOptions) -> (Features, CreaseReport) {
    let surface = solid.mesh_surface();
    let m = surface.mesh();
    let normals = surface.face_normals();
    let diag = surface.bbox().diagonal();
    let (pairs, tested) = surface.intersecting_pairs(options.pair_budget);
    let mut report = CreaseReport {
        crossing_pairs: pairs.len(),
        pairs_complete: tested < options.pair_budget,
        ..Default::default()
    };
    // Chords of the crossing pairs, and where they cut input edges.
    let chords: Vec<Option<[CutPoint; 2]>> = pairs
        .par_iter()
        .map(|&[f, g]| {
            let (f, g) = (f as usize, g as usize);
            crossing_segment(
                &m.positions,
                m.triangles[f],
                normals[f],
                m.triangles[g],
                normals[g],
            )
        })
        .collect();
    let mut edge_cuts: HashMap<[u32; 2], Vec<DVec3>> = HashMap::new();
    for c in chords.iter().flatten() {
        for end in c {
            if let Some(e) = end.edge {
                edge_cuts.entry(e).or_default().push(end.point);
            }
        }
    }
    let cos_limit = mesh::features::cos_limit(options.angle_deg);
    let mut pieces =
        overlaps::split_overlaps(edge_pieces(solid, &edge_cuts, cos_limit), 1e-9 * diag);
    pieces.extend(chord_pieces(solid, &pairs, &chords));
    let probe: f64 = 1e-6 * diag;
    let smooth = solid.is_open();
    let inside = |p: DVec3| solid.winding_number(p) >= 0.5;
    let classes: Vec<(Around, bool)> = pieces
        .par_iter()
        .map(|piece| {
            let len = (piece.b - piece.a).length();
            // Split points can round onto each other: such a piece is no curve.
            if !(len > 0.0 && len.is_finite()) {
                return (Around::Flat, false);
            }
            let dir = (piece.b - piece.a) / len;
            let r = probe.min(0.1 * len);
            // Between two sheets w is constant without holes; with holes, only a lone sheet
            // (an open edge) can have a film leaving it that the samples must find.
            let lone = smooth && piece.sheets.len() == 1;
            let mid = 0.5 * (piece.a + piece.b);
            let near = classify(mid, dir, &piece.sheets, r, lone, &inside);
            let sharp = matches!(near, Around::Crease(deg) if deg > options.angle_deg);
            if lone && sharp && options.film_scale > r {
                // Only a clear verdict from afar (the two sides of one wedge, gentle)
                // overrides: other parts within the scale make it no verdict at all.
                let far = classify(mid, dir, &piece.sheets, options.film_scale, true, &inside);
                if matches!(far, Around::Crease(deg) if deg <= options.angle_deg) {
                    return (near, true);
                }
            }
            (near, false)
        })
        .collect();
    let mut creases = Vec::new();
    for (piece, (class, crack_step)) in pieces.iter().zip(classes) {
        match class {
            Around::Crease(deg) if deg > options.angle_deg && crack_step => {
                report.crack_steps += 1;
            }
            Around::Crease(deg) if deg > options.angle_deg => {
                if piece.from_edge {
                    report.edge_pieces += 1;
                } else {
                    report.crossing_pieces += 1;
                }
                creases.push([piece.a, piece.b]);
            }
            Around::Contact => {
                report.contact_pieces += 1;
                report.contact_length += (piece.b - piece.a).length();
                report.contacts.push([piece.a, piece.b]);
                if report.contact_examples.len() < 20 {
                    report.contact_examples.push(0.5 * (piece.a + piece.b));
                }
            }
            _ => {}
        }
    }
    (chain(&creases, 1e-9 * diag, options.angle_deg), report)
}

/// The unit direction, perpendicular to the edge `a → b`, from the edge into the triangle
/// whose third vertex is `c`.
fn into_face(a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let d = (b - a).normalize_or_zero();
    let v = c - a;
    (v - v.dot(d) * d).normalize_or_zero()
}

/// Pieces of the input edges that may be creases: open edges, edges of three or more
/// faces, and edges whose faces' half-planes meet at an angle sharper than the limit
/// (`cos_limit` the cosine of the feature angle), each split where a crossing chord ends
/// on it (`edge_cuts`), since the boundary may leave the edge there.
fn edge_pieces(
    solid: &WindingSolid,
    edge_cuts: &HashMap<[u32; 2], Vec<DVec3>>,
    cos_limit: f64,
) -> Vec<Piece> {
    let m = solid.mesh_surface().mesh();
    let table = EdgeTable::new(m.num_vertices(), &m.triangles);
    let mut out = Vec::new();
    for e in 0..table.len() as u32 {
        let [u, v] = table.edge(e);
        let (a, b) = (m.positions[u as usize], m.positions[v as usize]);
        if a == b {
            continue;
        }
        let sheets: Vec<DVec3> = table
            .uses(e)
            .iter()
            .map(|use_| {
                let t = m.triangles[use_.face as usize];
                let c = t[(use_.corner as usize + 2) % 3];
                into_face(a, b, m.positions[c as usize])
            })
            .filter(|s| *s != DVec3::ZERO)
            .collect();
        // Two half-planes at an angle φ between them: the boundary, whichever side is
        // inside, turns by 180° − φ, whatever the faces' orientation says.
        let candidate = match sheets.as_slice() {
            [] => false,
            [s, t] => -s.dot(*t) < cos_limit,
            _ => true,
        };
        if !candidate {
            continue;
        }
        let mut cuts = edge_cuts
            .get(&[u.min(v), u.max(v)])
            .cloned()
            .unwrap_or_default();
        let d = b - a;
        cuts.sort_by(|p, q| d.dot(*p - a).total_cmp(&d.dot(*q - a)));
        let mut points = vec![a];
        points.extend(cuts);
        points.push(b);
        points.dedup();
        for w in points.windows(2) {
            out.push(Piece {
                a: w[0],
                b: w[1],
                sheets: sheets.clone(),
                from_edge: true,
            });
        }
    }
    out
}

/// Pieces of the crossing chords: each chord split where a third triangle that crosses
/// both of its triangles crosses it (the solid's cross-section changes there).
fn chord_pieces(
    solid: &WindingSolid,
    pairs: &[[u32; 2]],
    chords: &[Option<[CutPoint; 2]>],
) -> Vec<Piece> {
    let surface = solid.mesh_surface();
    let m = surface.mesh();
    let normals = surface.face_normals();
    let mut partners: HashMap<u32, Vec<u32>> = HashMap::new();
    for &[f, g] in pairs {
        partners.entry(f).or_default().push(g);
        partners.entry(g).or_default().push(f);
    }
    let mut out = Vec::new();
    for (&[f, g], chord) in pairs.iter().zip(chords) {
        let Some([a, b]) = chord else { continue };
        let (a, b) = (a.point, b.point);
        let d = b - a;
        let dir = d.normalize_or_zero();
        if dir == DVec3::ZERO {
            continue;
        }
        let mut ts = vec![0.0, 1.0];
        for &h in &partners[&f] {
            if h == g || !partners[&g].contains(&h) {
                continue;
            }
            // Where the chord's line meets h's plane, if inside h.
            let n = normals[h as usize];
            let tri = m.triangle_positions(h as usize);
            let denom = n.dot(d);
            if denom == 0.0 {
                continue;
            }
            let t = n.dot(tri[0] - a) / denom;
            if t > 0.0 && t < 1.0 && inside_triangle(a + t * d, tri, n) {
                ts.push(t);
            }
        }
        ts.sort_by(f64::total_cmp);
        ts.dedup();
        let sheets = [f, g]
            .into_iter()
            .flat_map(|t| {
                let s = normals[t as usize].cross(dir).normalize_or_zero();
                [s, -s]
            })
            .filter(|s| *s != DVec3::ZERO)
            .collect::<Vec<_>>();
        let at = |t: f64| if t == 1.0 { b } else { a + t * d };
        for w in ts.windows(2) {
            out.push(Piece {
                a: at(w[0]),
                b: at(w[1]),
                sheets: sheets.clone(),
                from_edge: false,
            });
        }
    }
    out
}

/// Whether `p`, in the plane of `tri` (unit normal `n`), is inside it (boundary included).
fn inside_triangle(p: DVec3, tri: [DVec3; 3], n: DVec3) -> bool {
    (0..3).all(|k| {
        let (a, b) = (tri[k], tri[(k + 1) % 3]);
        (b - a).cross(p - a).dot(n) >= 0.0
    })
}

/// Welds the ends of `segments` closer than `tol` (chords of neighbouring pairs share ends
/// only up to rounding) and chains the result into curves between corners.
fn chain(segments: &[[DVec3; 2]], tol: f64, angle_deg: f64) -> Features {
    let cell = tol.max(f64::MIN_POSITIVE);
    let key = |p: DVec3| (p / cell).floor().as_i64vec3();
    let mut grid: HashMap<glam::I64Vec3, Vec<u32>> = HashMap::new();
    let mut points: Vec<DVec3> = Vec::new();
    let mut weld = |p: DVec3| -> u32 {
        let k = key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let n = k + glam::I64Vec3::new(dx, dy, dz);
                    if let Some(ids) = grid.get(&n) {
                        if let Some(&i) = ids
                            .iter()
                            .find(|&&i| (points[i as usize] - p).length() <= tol)
                        {
                            return i;
                        }
                    }
                }
            }
        }
        let i = points.len() as u32;
        points.push(p);
        grid.entry(k).or_default().push(i);
        i
    };
    let mut edges: Vec<[u32; 2]> = segments
        .iter()
        .map(|[a, b]| {
            let (i, j) = (weld(*a), weld(*b));
            [i.min(j), i.max(j)]
        })
        .filter(|[i, j]| i != j)
        .collect();
    edges.sort_unstable();
    edges.dedup();
    mesh::features::chain_edges(&points, &edges, angle_deg)
}
