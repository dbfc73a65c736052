//! Where the winding-number solid of a soup with holes can have films: a bound from caps over
//! the soup's boundary.
//!
//! Let `S` be the soup as an oriented 2-chain and `∂S` its boundary: the directed edges whose
//! uses do not cancel (open edges, odd non-manifold edges, edges between faces of opposite
//! orientation). Cap every connected part `γ` of `∂S` with the cone `C` from a point `c` over
//! `−γ`. Then `S + ΣC` has no boundary, so its winding number is an integer off its triangles,
//! and `w_S = k − Σ w_C`. A point off the triangles where `w_S = ½` therefore has
//! `|Σ w_C| ≥ ½`. A triangle of area `a` at distance `d` subtends a solid angle of at most
//! `a / d²`, so `|w_C(p)| ≤ A / (4π d²)` for a cap of area `A` inside a ball at distance `d`
//! from `p`. Far from every cap, no film can pass: segments there need no sampling of `w`
//! between their triangle hits, and balls there are clear of the solid's boundary as far as
//! the films go.
//!
//! Off the triangles `w_S` is smooth, and its gradient depends on `∂S` alone: the solid angle
//! of a surface changes with the viewpoint as the field of a unit current along its boundary
//! (Biot–Savart), so `|∇w_S(p)| ≤ (1/4π) Σ_e |m_e| len_e / dist(p, e)²` over the chain's edges
//! `e` of multiplicity `m_e`. [`FilmBound::slope_bound`] gives that bound over a segment, so one
//! evaluation of `w` rules out a film on the whole segment when `w` is far enough from ½.

use std::collections::HashMap;

use glam::DVec3;
use mesh::geometry::segment_distance;
use mesh::TriMesh;

/// Above this many caps the bound is not used (every piece is sampled): fully unwelded
/// soups have a boundary loop per triangle, and the bound would cost more than it saves.
const MAX_CAPS: usize = 1024;

/// An undirected edge `(min, max)` of the boundary chain and its net multiplicity along it.
type ChainEdge = ((u32, u32), i64);

/// One cap: a ball containing it (and its boundary part), its area, and its boundary part.
#[derive(Clone, Debug)]
struct Cap {
    center: DVec3,
    radius: f64,
    area: f64,
    /// `Σ |m_e| len_e` over the boundary part's edges.
    length: f64,
    /// The boundary part's edges: their ends and `|m_e|`.
    edges: Vec<(DVec3, DVec3, f64)>,
}

/// The caps over a soup's boundary (see the module docs).
#[derive(Clone, Debug)]
pub(crate) struct FilmBound {
    caps: Vec<Cap>,
    /// More caps than [`MAX_CAPS`]: films may be anywhere.
    unbounded: bool,
}

impl FilmBound {
    /// The caps of `mesh`'s boundary chain.
    pub fn new(mesh: &TriMesh) -> Self {
        // Net multiplicity of each undirected edge, counted along (min, max).
        let mut net: HashMap<(u32, u32), i64> = HashMap::new();
        for t in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if a == b {
                    continue;
                }
                let (key, sign) = if a < b { ((a, b), 1) } else { ((b, a), -1) };
                *net.entry(key).or_default() += sign;
            }
        }
        let boundary: Vec<ChainEdge> = net.into_iter().filter(|(_, m)| *m != 0).collect();
        // Connected parts of the boundary graph (each one is a cycle: the net flow at every
        // vertex is zero, a local property).
        let mut parts = mesh::UnionFind::new(mesh.positions.len());
        for &((a, b), _) in &boundary {
            parts.union(a, b);
        }
        let mut groups: HashMap<u32, Vec<ChainEdge>> = HashMap::new();
        for e in boundary {
            groups.entry(parts.find(e.0 .0)).or_default().push(e);
        }
        if groups.len() > MAX_CAPS {
            return FilmBound {
                caps: Vec::new(),
                unbounded: true,
            };
        }
        let p = |v: u32| mesh.positions[v as usize];
        let caps = groups
            .into_values()
            .map(|edges| {
                let n = 2 * edges.len();
                let center = edges.iter().map(|&((a, b), _)| p(a) + p(b)).sum::<DVec3>() / n as f64;
                let radius = edges
                    .iter()
                    .flat_map(|&((a, b), _)| [p(a), p(b)])
                    .map(|q| q.distance(center))
                    .fold(0.0, f64::max);
                let area = edges
                    .iter()
                    .map(|&((a, b), m)| {
                        0.5 * m.unsigned_abs() as f64
                            * (p(a) - center).cross(p(b) - center).length()
                    })
                    .sum();
                let edges: Vec<(DVec3, DVec3, f64)> = edges
                    .iter()
                    .map(|&((a, b), m)| (p(a), p(b), m.unsigned_abs() as f64))
                    .collect();
                let length = edges.iter().map(|&(a, b, m)| m * a.distance(b)).sum();
                Cap {
                    center,
                    radius,
                    area,
                    length,
                    edges,
                }
            })
            .collect();
        FilmBound {
            caps,
            unbounded: false,
        }
    }

    /// Whether the soup has a boundary at all (else `w` is an integer off the triangles, up
    /// to the fast evaluation's error).
    pub fn any(&self) -> bool {
        self.unbounded || !self.caps.is_empty()
    }

    /// Whether a film (`w = ½` off the triangles) may meet the segment `[a, b]`.
    pub fn may_meet_segment(&self, a: DVec3, b: DVec3) -> bool {
        if self.unbounded {
            return true;
        }
        let reach: f64 = self
            .caps
            .iter()
            .map(|c| {
                let d = (segment_distance(a, b, c.center) - c.radius).max(0.0);
                c.area / (4.0 * std::f64::consts::PI * d * d)
            })
            .sum();
        // A margin for the fast evaluation's error.
        reach >= 0.45
    }

    /// An upper bound of `|∇w|` over the segment `[a, b]`, for a segment that meets no
    /// triangle (see the module docs); infinite when the segment may touch the boundary chain
    /// or the soup has too many boundary parts for the bound ([`MAX_CAPS`]).
    pub fn slope_bound(&self, a: DVec3, b: DVec3) -> f64 {
        if self.unbounded {
            return f64::INFINITY;
        }
        let mid = 0.5 * (a + b);
        let half = 0.5 * a.distance(b);
        let mut sum = 0.0;
        for cap in &self.caps {
            // The whole part at the distance of its ball; edge by edge where that is not
            // enough (the segment near or inside the ball): a part's share below 1e-3 per
            // unit of the half-length costs one distance.
            let d = mid.distance(cap.center) - cap.radius - half;
            let whole = if d > 0.0 {
                cap.length / (d * d)
            } else {
                f64::INFINITY
            };
            if whole * half <= 4e-3 * std::f64::consts::PI {
                sum += whole;
                continue;
            }
            let mut edges = 0.0;
            for &(p, q, m) in &cap.edges {
                let d = segment_distance(p, q, mid) - half;
                if d <= 0.0 {
                    return f64::INFINITY;
                }
                edges += m * p.distance(q) / (d * d);
            }
            sum += edges.min(whole);
        }
        sum / (4.0 * std::f64::consts::PI)
    }

    /// A radius around `p` that no film enters (0 when one may be near).
    pub fn clearance(&self, p: DVec3) -> f64 {
        if self.unbounded {
            return 0.0;
        }
        if self.caps.is_empty() {
            return f64::INFINITY;
        }
        // Every cap's share of the ½ (less a margin) must stay below 1/(2n) over the ball:
        // (d − r)² > n·A / (2π·0.9).
        let n = self.caps.len() as f64;
        self.caps
            .iter()
            .map(|c| {
                let d = p.distance(c.center) - c.radius;
                d - (n * c.area / (2.0 * std::f64::consts::PI * 0.9)).sqrt()
            })
            .fold(f64::INFINITY, f64::min)
            .max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::winding::{FastWinding, WindingParams};

    /// A unit cube's surface without its top (z = 1) face: one square hole.
    fn open_box() -> TriMesh {
        let mut m = TriMesh::cuboid(DVec3::ZERO, DVec3::ONE);
        let top = |t: &[u32; 3]| t.iter().all(|&i| m.positions[i as usize].z == 1.0);
        let kept: Vec<[u32; 3]> = m.triangles.iter().filter(|t| !top(t)).copied().collect();
        m.triangles = kept;
        m
    }

    #[test]
    fn where_the_bound_rules_films_out_the_winding_number_is_far_from_a_half() {
        let m = open_box();
        let films = FilmBound::new(&m);
        assert!(films.any());
        let w = FastWinding::new(&m.positions, &m.triangles, WindingParams::default());
        // Random points around the box: wherever the bound says "clear" at some radius, no
        // point of that ball has w near ½.
        let mut rng = del3d::rng::SplitMix64::new(12345);
        let mut next = || rng.next_f64();
        let mut cleared = 0;
        for _ in 0..2000 {
            let p = DVec3::new(next(), next(), next()) * 8.0 - DVec3::splat(3.5);
            let r = films.clearance(p);
            if r > 0.0 {
                cleared += 1;
                let q =
                    p + (DVec3::new(next(), next(), next()) - 0.5).normalize_or_zero() * r * next();
                let wq = w.winding_number(q);
                assert!((wq - 0.5).abs() > 0.02, "w({q}) = {wq} within a clear ball");
            }
        }
        assert!(cleared > 500, "the bound clears something: {cleared}");
        // Right above the hole's center the film passes: never cleared.
        assert_eq!(films.clearance(DVec3::new(0.5, 0.5, 1.0)), 0.0);
        assert!(films.may_meet_segment(DVec3::new(0.5, 0.5, 0.5), DVec3::new(0.5, 0.5, 1.5)));
        assert!(!films.may_meet_segment(DVec3::new(20.0, 0.0, 0.0), DVec3::new(21.0, 0.0, 0.0)));
    }

    #[test]
    fn the_slope_bound_bounds_how_much_w_changes_along_a_segment_off_the_triangles() {
        let m = open_box();
        let films = FilmBound::new(&m);
        let w = FastWinding::new(&m.positions, &m.triangles, WindingParams::default());
        let mut rng = del3d::rng::SplitMix64::new(777);
        let mut next = || rng.next_f64();
        // Segments in the column over the box's floor (inside the box and above its hole),
        // which meets no triangle: w there runs from 1 deep inside to 0 high above, through
        // the film.
        let mut point = || {
            DVec3::new(
                0.05 + 0.9 * next(),
                0.05 + 0.9 * next(),
                0.05 + 3.0 * next(),
            )
        };
        let (mut finite, mut clear) = (0, 0);
        for i in 0..3000 {
            let a = point();
            // Short segments (as a mesh's dual edges are), some long ones.
            let b = if i % 3 == 0 {
                point()
            } else {
                a + 0.05 * (point() - a)
            };
            let slope = films.slope_bound(a, b);
            assert!(slope >= 0.0);
            if !slope.is_finite() {
                continue;
            }
            finite += 1;
            let (wa, wb) = (w.winding_number(a), w.winding_number(b));
            let mid = w.winding_number(0.5 * (a + b));
            let allowed = slope * 0.5 * a.distance(b) + 2e-3;
            assert!(
                (wa - mid).abs() <= allowed,
                "{a} {b}: {wa} {mid} slope {slope}"
            );
            assert!(
                (wb - mid).abs() <= allowed,
                "{a} {b}: {wb} {mid} slope {slope}"
            );
            if (mid - 0.5).abs() > allowed + 0.01 {
                clear += 1;
            }
        }
        // Finite for segments that keep off the rim (most short ones), and tight enough to
        // clear most of them of a film.
        assert!(finite > 2000, "{finite}");
        assert!(clear > 1500, "{clear} of {finite}");
    }

    #[test]
    fn a_closed_soup_has_no_films() {
        let films = FilmBound::new(&TriMesh::cuboid(DVec3::ZERO, DVec3::ONE));
        assert!(!films.any());
        assert_eq!(films.clearance(DVec3::splat(0.5)), f64::INFINITY);
        assert_eq!(films.slope_bound(DVec3::ZERO, DVec3::ONE), 0.0);
    }
}
