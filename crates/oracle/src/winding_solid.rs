//! [`WindingSolid`]: the boundary of the solid `{ p : w(p) ≥ ½ }` of a triangle
//! soup, `w` its generalized winding number, as a [`Surface`].
//!
//! A dirty mesh (overlapping or touching shells, flipped or duplicate faces,
//! holes) has no inside of its own, but its winding number still says where it
//! encloses space (Jacobson, Kavan & Sorkine-Hornung 2013). The boundary of
//! that solid is a closed surface, so the mesher, which does not know the
//! difference, gives a closed output.
//!
//! Crossings of a segment:
//! * at the soup's triangles, located exactly by the mesh surface's BVH tests;
//!   a triangle hit is a crossing only where the indicator `[w ≥ ½]` differs on
//!   its two sides, so inner walls of overlapping shells, duplicate faces and
//!   the insides of self-intersections give none;
//! * between triangle hits `w` is smooth (harmonic). For a soup without
//!   boundary edges it is constant there; with holes, a piece between hits that
//!   may meet a film is sampled at its ends and middle and sign changes of
//!   `w − ½` are located by regula falsi, with the normal from `−∇w` (central
//!   differences). Two crossings of the ½ level inside one piece between samples
//!   are not seen: the guarantee "every crossing is counted" holds at the
//!   triangles, not in the films that span holes. Pieces that a bound from caps
//!   over the holes (the `winding_films` module) keeps away from every film are
//!   not sampled, and the same bound gives the clearance off the films; near the
//!   holes, `w` is followed along the segment as an interval (its exact jumps at
//!   the triangles, a bound of its slope between them), and only pieces that the
//!   interval cannot place on one side of ½ are sampled.

use glam::DVec3;
use mesh::{Aabb, TriMesh};
use rayon::prelude::*;

use crate::mesh_surface::{MeshSurface, MeshSurfaceError, INSIDE_RAYS};
use crate::surface::{Crossing, CrossingKind, Surface};
use crate::winding::{FastWinding, WindingParams};
use crate::winding_films::FilmBound;

/// The boundary of a soup's winding-number solid (see the module docs).
pub struct WindingSolid {
    surface: MeshSurface,
    winding: FastWinding,
    /// Whether the soup has a boundary (open edges, non-manifold edges of odd use, faces of
    /// opposite orientation meeting): then `w` varies between triangles.
    open: bool,
    /// Where films (`w = ½` off the triangles) can be.
    films: FilmBound,
    bbox: Aabb,
    seeds: Vec<DVec3>,
    /// Offset used to look at both sides of a triangle, and the step of the
    /// gradient's central differences.
    probe: f64,
    /// Where parts of the solid touch ([`Surface::contact_segments`]), found on first use.
    contacts: std::sync::OnceLock<Vec<[DVec3; 2]>>,
}

impl std::fmt::Debug for WindingSolid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WindingSolid")
            .field("surface", &self.surface)
            .field("open", &self.open)
            .field("seeds", &self.seeds.len())
            .finish()
    }
}

/// At most this many steps locate a crossing of `w = ½` between triangles (bisection would
/// reach 2^-40 of the piece).
const ROOT_STEPS: usize = 40;

/// How far from ½, beyond what the slope bound allows, `w` must be at a piece's middle for
/// the piece to be left unsampled: ten times the fast evaluation's error.
const SLOPE_MARGIN: f64 = 0.01;

impl WindingSolid {
    /// The solid of `mesh` (any soup with in-range indices and finite
    /// coordinates), with the fast winding number's accuracy `params`.
    ///
    /// # Errors
    /// The errors of [`MeshSurface::new`] (no triangles, bad indices or
    /// coordinates). An empty solid is not an error here: check
    /// [`WindingSolid::is_empty`].
    pub fn new(mesh: TriMesh, params: WindingParams) -> Result<Self, MeshSurfaceError> {
        Ok(Self::from_mesh_surface(MeshSurface::new(mesh)?, params))
    }

    /// The solid of a mesh surface already built (its welded, cleaned and
    /// oriented triangles; its BVH answers the triangle tests).
    pub fn from_mesh_surface(surface: MeshSurface, params: WindingParams) -> Self {
        let m = surface.mesh();
        // The mesh surface's BVH is over the same triangles: no second build.
        let winding =
            FastWinding::with_bvh(&m.positions, &m.triangles, surface.bvh().clone(), params);
        let films = FilmBound::new(m);
        let open = films.any();
        let diag = surface.bbox().diagonal();
        let bbox = surface.bbox().expanded(1e-3 * diag);
        let mut solid = WindingSolid {
            surface,
            winding,
            open,
            films,
            bbox,
            seeds: Vec::new(),
            probe: 1e-7 * diag,
            contacts: std::sync::OnceLock::new(),
        };
        solid.seeds = solid.boundary_seeds();
        solid
    }

    /// The generalized winding number at `p` (fast evaluation).
    pub fn winding_number(&self, p: DVec3) -> f64 {
        self.winding.winding_number(p)
    }

    /// Whether the solid is empty: no triangle has `w ≥ ½` on one side only
    /// (a single open sheet, say). Such an input has no inside to mesh.
    pub fn is_empty(&self) -> bool {
        self.seeds.is_empty()
    }

    /// The share of the input's area that bounds the solid clearly: faces whose two sides
    /// have `w ≥ ¾` and `w ≤ ¼` (a closed shell's faces, 1 and 0; a face near a small hole,
    /// nearly so). An open sheet's faces have `w` near `±½` on their two sides, so that `w`
    /// crosses `½` only by a little, in slivers along the sheet's concave bends: there is
    /// no inside to speak of, and the share is near 0. Estimated from up to
    /// [`ENCLOSURE_SAMPLES`] faces picked by area (stratified along the faces' cumulative
    /// area, so the estimate is deterministic).
    pub fn enclosure(&self) -> f64 {
        let m = self.surface.mesh();
        let nf = m.triangles.len();
        let areas: Vec<f64> = (0..nf).map(|f| self.surface.face_area(f)).collect();
        let total: f64 = areas.iter().sum();
        if total.is_nan() || total <= 0.0 {
            return 0.0;
        }
        let k = ENCLOSURE_SAMPLES.min(nf);
        let mut picks = Vec::with_capacity(k);
        let mut acc = 0.0;
        let mut next = 0usize;
        for (f, &a) in areas.iter().enumerate() {
            acc += a;
            while next < k && (next as f64 + 0.5) / k as f64 * total <= acc {
                picks.push(f);
                next += 1;
            }
        }
        let clear = picks
            .par_iter()
            .filter(|&&f| {
                let [a, b, c] = m.triangle_positions(f);
                let n = self.surface.face_normals()[f];
                if n == DVec3::ZERO {
                    return false;
                }
                let centroid = (a + b + c) / 3.0;
                let w0 = self.winding_number(centroid - self.probe * n);
                let w1 = self.winding_number(centroid + self.probe * n);
                w0.max(w1) >= 0.75 && w0.min(w1) <= 0.25
            })
            .count();
        clear as f64 / picks.len().max(1) as f64
    }

    /// Whether the soup has open edges, so that `w` also changes away from its triangles
    /// (films spanning holes).
    pub fn is_open(&self) -> bool {
        self.open
    }

    /// Keeps the contact pieces a default crease analysis found, for
    /// [`Surface::contact_segments`] (the first ones kept stay).
    pub(crate) fn remember_contacts(&self, contacts: &[[DVec3; 2]]) {
        let _ = self.contacts.set(contacts.to_vec());
    }

    /// The mesh surface of the soup (its report says what it is made of).
    pub fn mesh_surface(&self) -> &MeshSurface {
        &self.surface
    }

    fn inside(&self, p: DVec3) -> bool {
        self.inside_by_jumps(p)
            .unwrap_or_else(|| self.winding.winding_number(p) >= 0.5)
    }

    /// Whether face `f` separates inside from outside at its centroid.
    fn straddles(&self, f: usize) -> bool {
        let [a, b, c] = self.surface.mesh().triangle_positions(f);
        let n = self.surface.face_normals()[f];
        let centroid = (a + b + c) / 3.0;
        n != DVec3::ZERO
            && self.inside(centroid - self.probe * n) != self.inside(centroid + self.probe * n)
    }

    /// Per edge-connected component, the centroid of its largest face that
    /// separates inside from outside (components inside the solid or outside
    /// it contribute nothing: they are not on its boundary).
    fn boundary_seeds(&self) -> Vec<DVec3> {
        let m = self.surface.mesh();
        self.surface
            .largest_face_per_component(|f| self.straddles(f))
            .into_iter()
            .map(|f| {
                let [a, b, c] = m.triangle_positions(f);
                (a + b + c) / 3.0
            })
            .collect()
    }

    /// The outward normal of the solid where `w` crosses ½ away from the triangles.
    fn gradient_normal(&self, p: DVec3) -> DVec3 {
        // Wide enough that the fast evaluation's small jumps (where a node
        // switches between its expansion and its triangles) do not dominate.
        let h = self.probe * 1e3;
        let g = DVec3::new(
            self.winding_number(p + DVec3::X * h) - self.winding_number(p - DVec3::X * h),
            self.winding_number(p + DVec3::Y * h) - self.winding_number(p - DVec3::Y * h),
            self.winding_number(p + DVec3::Z * h) - self.winding_number(p - DVec3::Z * h),
        );
        (-g).normalize_or_zero()
    }

    /// Crossings of `[a, b]` when a film may be on every ray the jumps could use: the
    /// triangle contacts with their exact jumps, and `w` tracked along the segment as an
    /// interval. Across a contact away from the soup's boundary `w` changes by its jump;
    /// between contacts by at most [`FilmBound::slope_bound`] times the length. `w` is
    /// evaluated only where the interval does not tell which side of ½ the segment is on
    /// (mostly once per segment; testing both sides of every contact and the middle of every
    /// piece took several evaluations), and the pieces it cannot clear of a film are sampled.
    fn crossings_by_tracking(&self, a: DVec3, b: DVec3, out: &mut Vec<Crossing>) {
        let d = b - a;
        let mut contacts: Vec<(Crossing, i32)> = Vec::new();
        self.surface
            .visit_contacts(a, b, |c, jump| contacts.push((c, jump)));
        contacts.sort_by(|x, y| x.0.t.total_cmp(&y.0.t));
        let known = |t: f64| Range::around(self.winding_number(a + t * d));
        let mut w: Option<Range> = None;
        let mut prev_t = 0.0;
        let mut i = 0;
        loop {
            let next_t = contacts.get(i).map_or(1.0, |c| c.0.t);
            if next_t > prev_t {
                w = self.track_piece(a, d, [prev_t, next_t], w, out);
            }
            let Some(&(h, _)) = contacts.get(i) else {
                break;
            };
            let (j, jump) = contact_group(&contacts, i, 1.0);
            // Where w must be evaluated: just before and after the contact, a small fraction
            // of the gap to the neighbouring one, so the probe never jumps over a triangle.
            let after = contacts.get(j).map_or(1.0, |x| x.0.t);
            let before_t = (h.t - 1e-6 * (h.t - prev_t).max(0.0) - f64::EPSILON).max(0.0);
            let after_t = (h.t + 1e-6 * (after - h.t).max(0.0) + f64::EPSILON).min(1.0);
            let before = w
                .filter(|r| r.side().is_some())
                .unwrap_or_else(|| known(before_t));
            // Between the probes w changes by the jump and the smooth part, bounded off the
            // boundary chain; through a chain vertex or edge (an open fan: a scale-free
            // fraction of a turn, not the perturbed line's whole jump) the bound is infinite.
            let (p_before, p_after) = (a + before_t * d, a + after_t * d);
            let across = self.films.slope_bound(p_before, p_after) * p_before.distance(p_after);
            let shifted = before.shifted(jump as f64).widened(across);
            let behind = shifted.side().map_or_else(|| known(after_t), |_| shifted);
            let (was_in, is_in) = (before.decide(), behind.decide());
            w = Some(behind);
            if was_in != is_in {
                out.push(transversal(&h, h.t, d, was_in));
            }
            prev_t = h.t;
            i = j;
        }
    }

    /// The piece `[t0, t1]` of `a + t d`, which no triangle meets, given what is known of
    /// `w` at its start: the crossings of `w = ½` in it (pushed to `out`) and what is known
    /// of `w` at its end.
    fn track_piece(
        &self,
        a: DVec3,
        d: DVec3,
        [t0, t1]: [f64; 2],
        start: Option<Range>,
        out: &mut Vec<Crossing>,
    ) -> Option<Range> {
        let (p0, p1) = (a + t0 * d, a + t1 * d);
        if !self.films.may_meet_segment(p0, p1) {
            // No film: w keeps its side of ½ (its value may change).
            return start.and_then(|r| r.side()).map(Range::beyond_half);
        }
        let grow = self.films.slope_bound(p0, p1) * (t1 - t0) * d.length();
        if let Some(r) = start
            .map(|r| r.widened(grow))
            .filter(|r| r.side().is_some())
        {
            return Some(r);
        }
        // One evaluation at the middle rules out most pieces near a hole (98% of those of
        // a scan with holes).
        let f = |t: f64| self.winding_number(a + t * d) - 0.5;
        let mid_t = 0.5 * (t0 + t1);
        let mid = f(mid_t);
        let cleared = Range::around(mid + 0.5).widened(0.5 * grow);
        if cleared.side().is_some() {
            return Some(cleared);
        }
        let margin = 1e-6 * (t1 - t0);
        let ts = [t0 + margin, mid_t, t1 - margin];
        let vals = [f(ts[0]), mid, f(ts[2])];
        for k in 0..2 {
            if (vals[k] >= 0.0) == (vals[k + 1] >= 0.0) {
                continue;
            }
            // Down to a thousandth of the probe offset: far below any mesh size.
            let tolerance = 1e-3 * self.probe / d.length();
            let t = bracketed_root(f, [ts[k], ts[k + 1]], [vals[k], vals[k + 1]], tolerance);
            let point = a + t * d;
            out.push(Crossing {
                t,
                point,
                normal: self.gradient_normal(point),
                kind: CrossingKind::Transversal,
            });
        }
        Some(Range::around(vals[2] + 0.5))
    }
}

/// What is known of `w` at a point: `lo ≤ w ≤ hi` (bounds may be infinite).
#[derive(Clone, Copy, Debug)]
struct Range {
    lo: f64,
    hi: f64,
}

impl Range {
    /// A fast evaluation `w`: within [`SLOPE_MARGIN`] of it.
    fn around(w: f64) -> Self {
        Range {
            lo: w - SLOPE_MARGIN,
            hi: w + SLOPE_MARGIN,
        }
    }

    /// All values on one side of ½: `w ≥ ½` (inside) or `w < ½`.
    fn beyond_half(inside: bool) -> Self {
        if inside {
            Range {
                lo: 0.5,
                hi: f64::INFINITY,
            }
        } else {
            Range {
                lo: f64::NEG_INFINITY,
                hi: 0.5 - f64::EPSILON,
            }
        }
    }

    /// Which side of ½ the range is on, if one.
    fn side(self) -> Option<bool> {
        if self.lo >= 0.5 {
            Some(true)
        } else if self.hi < 0.5 {
            Some(false)
        } else {
            None
        }
    }

    /// Inside or not: the side, else the middle's (a fast evaluation near ½).
    fn decide(self) -> bool {
        self.side().unwrap_or(0.5 * (self.lo + self.hi) >= 0.5)
    }

    fn shifted(self, by: f64) -> Self {
        Range {
            lo: self.lo + by,
            hi: self.hi + by,
        }
    }

    fn widened(self, by: f64) -> Self {
        Range {
            lo: self.lo - by,
            hi: self.hi + by,
        }
    }
}

/// The contacts at the parameter of `contacts[i]` (sorted by parameter), which are one
/// (coincident faces, shells meeting): parameters within 1e-12 once scaled by `scale` (the
/// segment's length in units of the contacts' segment). The index past them, and their
/// summed jump.
fn contact_group(contacts: &[(Crossing, i32)], i: usize, scale: f64) -> (usize, i64) {
    let t = contacts[i].0.t;
    let mut jump = 0i64;
    let mut j = i;
    while j < contacts.len() && (contacts[j].0.t - t) * scale <= 1e-12 {
        jump += contacts[j].1 as i64;
        j += 1;
    }
    (j, jump)
}

/// The solid's crossing at contact `c` (parameter `t` on the segment along `d`), with the
/// outward normal: along the travel when leaving the solid (`was_in`).
fn transversal(c: &Crossing, t: f64, d: DVec3, was_in: bool) -> Crossing {
    let normal = if (c.normal.dot(d) > 0.0) != was_in {
        -c.normal
    } else {
        c.normal
    };
    Crossing {
        t,
        point: c.point,
        normal,
        kind: CrossingKind::Transversal,
    }
}

/// A root of `f` in `[lo, hi]` where `f` changes sign (`values` at the ends), to within
/// `tolerance` (or after [`ROOT_STEPS`] steps): regula falsi with the Illinois modification
/// (the value kept at an end that stays twice is halved), which converges superlinearly on
/// the smooth `w` between triangles (5–8 evaluations where bisection needs 30) and keeps the
/// bracket where the fast evaluation jumps (its far-field switches).
fn bracketed_root(
    f: impl Fn(f64) -> f64,
    [mut lo, mut hi]: [f64; 2],
    [mut flo, mut fhi]: [f64; 2],
    tolerance: f64,
) -> f64 {
    let mut kept = 0i8;
    for _ in 0..ROOT_STEPS {
        if hi - lo <= tolerance {
            break;
        }
        let secant = (lo * fhi - hi * flo) / (fhi - flo);
        // Rounding can put the secant point on (or past) an end: bisect then.
        let t = if secant > lo && secant < hi {
            secant
        } else {
            0.5 * (lo + hi)
        };
        let ft = f(t);
        if ft == 0.0 {
            return t;
        }
        if (ft >= 0.0) == (flo >= 0.0) {
            lo = t;
            flo = ft;
            if kept == 1 {
                fhi *= 0.5;
            }
            kept = 1;
        } else {
            hi = t;
            fhi = ft;
            if kept == -1 {
                flo *= 0.5;
            }
            kept = -1;
        }
    }
    0.5 * (lo + hi)
}

/// Faces sampled by [`WindingSolid::enclosure`].
pub const ENCLOSURE_SAMPLES: usize = 1024;

impl WindingSolid {
    /// Crossings of `[a, b]` from the integer part of the winding number, when no film can
    /// meet the ray from `a` through `b` (always for a soup without boundary), or the segment
    /// and another ray from `a`: then
    /// `w = k − w_caps` with `|w_caps| < ½` all along it (see the `winding_films` module), the
    /// segment is inside exactly where `k ≥ 1`, and `k` changes only at the triangles, by the
    /// exact jumps of their contacts, down to 0 past the box. No evaluation of `w` at all, and
    /// exact whatever the soup. `false` (nothing written) when a film may be on the rays.
    fn crossings_by_jumps(&self, a: DVec3, b: DVec3, out: &mut Vec<Crossing>) -> bool {
        let d = b - a;
        let mut contacts: Vec<(Crossing, i32)> = Vec::new();
        let (mut k, far_t) = if let Some(far_t) = self.past_the_box(a, d) {
            self.surface
                .visit_contacts(a, a + far_t * d, |c, jump| contacts.push((c, jump)));
            // k at `a`: what the jumps bring down to 0 past the box.
            (-contacts.iter().map(|c| c.1 as i64).sum::<i64>(), far_t)
        } else if !self.films.may_meet_segment(a, b) {
            // A film may be on the ray past `b` but not on the segment: k at `a` from a ray
            // that misses the films, then the jumps on the segment itself.
            let Some(k) = self.k_at(a) else {
                return false;
            };
            self.surface
                .visit_contacts(a, b, |c, jump| contacts.push((c, jump)));
            (k, 1.0)
        } else {
            return false;
        };
        contacts.sort_by(|x, y| x.0.t.total_cmp(&y.0.t));
        let mut i = 0;
        while i < contacts.len() {
            let (c, _) = contacts[i];
            let (j, jump) = contact_group(&contacts, i, far_t);
            let t = c.t * far_t;
            if t > 1.0 {
                break;
            }
            let was_in = k >= 1;
            k += jump;
            if was_in != (k >= 1) {
                out.push(transversal(&c, t, d, was_in));
            }
            i = j;
        }
        true
    }

    /// A parameter `s ≥ 1` with `p + s d` past the soup's box, when no film can meet the ray
    /// from `p` along `d` up to there (nor beyond: the bound is checked well past the box).
    fn past_the_box(&self, p: DVec3, d: DVec3) -> Option<f64> {
        let exit = self
            .bbox
            .clip_line(p, d, 0.0, f64::INFINITY)
            .map_or(0.0, |(_, t1)| t1);
        let s = exit.max(1.0) * (1.0 + 1e-6) + 1e-9;
        if self.open {
            let beyond = p + (s + 10.0 * self.bbox.diagonal() / d.length()) * d;
            if self.films.may_meet_segment(p, beyond) {
                return None;
            }
        }
        Some(s)
    }

    /// `[w(p) ≥ ½]` from the jumps along a ray to past the box, when no film is on it.
    fn inside_by_jumps(&self, p: DVec3) -> Option<bool> {
        self.k_at(p).map(|k| k >= 1)
    }

    /// The integer part `k` of the winding number at `p` from the first of the
    /// [`INSIDE_RAYS`] that no film may meet ([`Self::k_along`]).
    fn k_at(&self, p: DVec3) -> Option<i64> {
        // Any direction gives the same exact count; a generic one rarely meets an edge. The
        // others serve where a film may be on the first (near a hole, or past it).
        INSIDE_RAYS.iter().find_map(|&dir| self.k_along(p, dir))
    }

    /// The integer part `k` of the winding number at `p` (see [`Self::crossings_by_jumps`])
    /// from the jumps along the ray from `p` along `dir`: `None` when a film may meet the ray
    /// or `p` is on a triangle.
    fn k_along(&self, p: DVec3, dir: DVec3) -> Option<i64> {
        let s = self.past_the_box(p, dir)?;
        let mut k = 0i64;
        let mut on_surface = false;
        self.surface.visit_contacts(p, p + s * dir, |c, jump| {
            on_surface |= c.t == 0.0;
            k -= jump as i64;
        });
        (!on_surface).then_some(k)
    }
}

impl Surface for WindingSolid {
    fn bbox(&self) -> Aabb {
        self.bbox
    }

    /// The contact pieces of the crease analysis ([`crate::crease_features`]): those of its
    /// first run with the default angle and budget (the CLI's feature detection), or of a
    /// run on the first call (a run that needs sealing asks).
    fn contact_segments(&self) -> Vec<[DVec3; 2]> {
        self.contacts
            .get_or_init(|| {
                // Not `crease_features`, which would keep them in this cell while it is
                // being filled.
                crate::solid_creases::analyse(self, &crate::CreaseOptions::default())
                    .1
                    .contacts
            })
            .clone()
    }

    fn segment_crossings(&self, a: DVec3, b: DVec3, out: &mut Vec<Crossing>) {
        out.clear();
        if a == b || !(a.is_finite() && b.is_finite()) {
            return;
        }
        if self.crossings_by_jumps(a, b, out) {
            return;
        }
        self.crossings_by_tracking(a, b, out);
        out.sort_by(|x, y| x.t.total_cmp(&y.t));
    }

    fn ray_crossings(&self, origin: DVec3, direction: DVec3, out: &mut Vec<Crossing>) {
        out.clear();
        if direction == DVec3::ZERO || !(direction.is_finite() && origin.is_finite()) {
            return;
        }
        let Some((_, t1)) = self.bbox.clip_line(origin, direction, 0.0, f64::INFINITY) else {
            return;
        };
        if t1 <= 0.0 {
            return;
        }
        self.segment_crossings(origin, origin + t1 * direction, out);
        for c in out.iter_mut() {
            c.t *= t1;
        }
    }

    fn clearance(&self, p: DVec3) -> f64 {
        // The solid's boundary lies on the triangles and on the films spanning holes.
        let triangles = self.surface.clearance(p);
        if self.open {
            triangles.min(self.films.clearance(p))
        } else {
            triangles
        }
    }

    fn closest_point(&self, p: DVec3) -> (DVec3, DVec3) {
        // The nearest triangle point (it may be on an inner wall, which is
        // not on the boundary: an approximation), its normal turned outward.
        let (q, n) = self.surface.closest_point(p);
        if n != DVec3::ZERO && self.inside(q + self.probe * n) && !self.inside(q - self.probe * n) {
            return (q, -n);
        }
        (q, n)
    }

    fn is_inside(&self, p: DVec3) -> bool {
        self.inside(p)
    }

    fn seed_points(&self) -> Vec<DVec3> {
        self.seeds.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bracketed_root_is_found_in_a_few_steps_and_a_jump_stays_bracketed() {
        let count = std::cell::Cell::new(0);
        // A smooth function like w − ½ across a film: far fewer steps than bisection's 30.
        let f = |t: f64| {
            count.set(count.get() + 1);
            (3.0 * t).tanh() - 0.2 + 0.3 * t * t
        };
        let tolerance = 1e-12;
        let t = bracketed_root(f, [-1.0, 2.0], [f(-1.0), f(2.0)], tolerance);
        let calls = count.get() - 2;
        assert!(f(t - tolerance) * f(t + tolerance) <= 0.0, "{t}");
        assert!(calls <= 12, "{calls} evaluations");
        // A jump (the fast evaluation's far-field switch): the root is the jump, to within
        // the tolerance, whatever the secant does.
        let step = |t: f64| if t < 0.3 { -0.4 } else { 0.1 + t };
        let t = bracketed_root(step, [0.0, 1.0], [step(0.0), step(1.0)], 1e-9);
        assert!((t - 0.3).abs() < 1e-9, "{t}");
    }
}
