//! Keeping the parts of candidate curves that are creases of the tree's surface.
//!
//! A point of a candidate is kept when the tree's value there is zero (it is on the result's
//! surface) and the primitives the candidate comes from are among the *deciding* leaves of
//! the tree at that point: a min/max node is decided by the child with the smaller/larger
//! value, or by both when they tie. That is the rule "a curve of A survives a union where
//! b > 0, an intersection where b < 0, ..." for whole trees: `max(a, min(b, c))` at a point
//! with `a = b = 0 > c` is zero, but c decides the inner min, so the crossing of A and B is
//! not on the result's surface there (C fills it). Inside a smooth union's blend
//! (`|a − b| < k`) nothing is kept: the blend rounds its children's creases off. Crossings
//! are kept where both patches' domains hold, in pieces whose two sides' normals differ by
//! more than the feature angle somewhere (see [`Ctx::clip`]).
//!
//! Coplanar faces (boxes side by side, bars of a cross) tie everywhere on their common
//! plane, so the rule above would keep a box edge lying inside the flat union of two faces.
//! The crease's sheets are therefore probed a hair ([`Ctx::keep_sheets`]) away from the
//! point: a primitive edge needs both of its faces on the surface there, a crossing one
//! side of each of its two patches.
//!
//! Where a candidate stops being kept it is cut by bisection along it (projected back onto
//! it at each step), so its pieces end exactly where the rule changes.

use glam::DVec3;

use super::{Ctx, Sdf};
use crate::implicit::crease_curves::{cut_to, newton2, Keep, Piece};

/// A curve that may hold creases, densely sampled.
pub(super) struct Candidate {
    /// Points on the curve, in order (a closed curve does not repeat its first point).
    pub points: Vec<DVec3>,
    /// Whether the last point joins the first.
    pub closed: bool,
    /// What the curve is.
    pub on: On,
}

/// What a candidate curve is: how to project onto it, which leaves must decide.
#[derive(Copy, Clone, Debug)]
pub(super) enum On {
    /// A straight crease (a box edge) of leaf `leaf`; its two faces run from it along
    /// `sheets`.
    Line { leaf: usize, sheets: [DVec3; 2] },
    /// A circular crease (a cylinder rim) of leaf `leaf`, on the cap at `side` (±1) along
    /// `axis` (the cap runs inwards, the side towards −side·axis).
    Circle {
        leaf: usize,
        center: DVec3,
        axis: DVec3,
        radius: f64,
        side: f64,
    },
    /// The crossing of two patches of different leaves.
    Crossing { p: usize, q: usize },
}

/// Spacing of the points where candidates are tested, as a fraction of the bbox diagonal: a
/// kept piece shorter than that may be missed (the default minimum size of a run is the same
/// fraction: protection could not resolve it anyway).
const SAMPLING: f64 = 1e-3;

/// Bisection steps for a cut (the parameter ends up within 2^-60 of the change).
const BISECTIONS: usize = 60;

impl Ctx<'_> {
    /// The tree's value at `p`, with the deciding leaves pushed onto `out`; `None` inside
    /// a smooth union's blend.
    fn decide(&self, p: DVec3, out: &mut Vec<usize>) -> Option<f64> {
        let mut next = 0;
        let (v, blended) = decide(self.tree, p, self.tol, &mut next, out);
        (!blended).then_some(v)
    }

    /// Whether the point `x` of a candidate is kept (see the module docs).
    fn keep(&self, on: &On, x: DVec3) -> bool {
        self.keep_point(on, x) && self.keep_sheets(on, x)
    }

    /// The part of [`Ctx::keep`] at `x` itself: on the surface, the candidate's leaves
    /// deciding, in the patches' domains, not nearly flat (sharper than a quarter of the
    /// feature angle: see [`Ctx::clip`]). Where it changes along a candidate
    /// the cut is exact (it is what bisection tests).
    fn keep_point(&self, on: &On, x: DVec3) -> bool {
        let mut deciding = Vec::new();
        match self.decide(x, &mut deciding) {
            Some(v) if v.abs() <= self.tol => {}
            _ => return false,
        }
        match *on {
            On::Line { leaf, .. } | On::Circle { leaf, .. } => deciding.contains(&leaf),
            On::Crossing { p, q } => {
                let (lp, lq) = (self.patches[p].leaf, self.patches[q].leaf);
                deciding.contains(&lp)
                    && deciding.contains(&lq)
                    && self.in_domain(p, x)
                    && self.in_domain(q, x)
                    && self.sharp(p, q, x, self.cos_floor)
            }
        }
    }

    /// The part of [`Ctx::keep`] next to `x`: the crease's sheets, probed a hair away from
    /// it, are where a crease needs them (a primitive's two faces both on the surface; one
    /// side of each patch of a crossing, see [`Ctx::one_side`]). Only coplanar faces make
    /// this differ from [`Ctx::keep_point`]; cuts where it alone changes are good to the
    /// probe distance.
    fn keep_sheets(&self, on: &On, x: DVec3) -> bool {
        let d = self.probe;
        match *on {
            On::Line { leaf, sheets } => sheets
                .iter()
                .all(|&u| self.sheet_kept(leaf, None, x + d * u)),
            On::Circle {
                leaf,
                center,
                axis,
                side,
                ..
            } => {
                let v = x - center;
                let inwards = -(v - axis * v.dot(axis)).normalize_or_zero();
                self.sheet_kept(leaf, None, x + d * inwards)
                    && self.sheet_kept(leaf, None, x - d * side * axis)
            }
            On::Crossing { p, q } => self.one_side(p, q, x) && self.one_side(q, p, x),
        }
    }

    /// Whether the point `y` of a sheet of leaf `leaf` (of patch `patch`, if given) is on
    /// the result's surface, with the leaf deciding there.
    fn sheet_kept(&self, leaf: usize, patch: Option<usize>, y: DVec3) -> bool {
        let mut deciding = Vec::new();
        match self.decide(y, &mut deciding) {
            Some(v) if v.abs() <= self.tol => {
                deciding.contains(&leaf) && patch.is_none_or(|p| self.in_domain(p, y))
            }
            _ => false,
        }
    }

    /// Whether patch `p`'s sheet is on the result's surface on exactly one side of its
    /// crossing with patch `q` at `x`: a crease has one sheet of each; a sheet kept on both
    /// sides (or none) is a seam or nothing, and where faces are coplanar, crossings and
    /// primitive edges inside the flat part are dropped this way.
    fn one_side(&self, p: usize, q: usize, x: DVec3) -> bool {
        let np = self.gradient(p, x);
        let along = np.cross(self.gradient(q, x)).cross(np).normalize_or_zero();
        let leaf = self.patches[p].leaf;
        let kept = [1.0, -1.0]
            .into_iter()
            .filter(|s| {
                let y = x + s * self.probe * along;
                // Back onto the patch (a curved sheet leaves its tangent plane).
                let g = self.gradient(p, y);
                let y = y - self.value(p, y) * g / g.length_squared().max(f64::MIN_POSITIVE);
                self.sheet_kept(leaf, Some(p), y)
            })
            .count();
        kept == 1
    }

    /// Whether the result's outward normals from patches `p` and `q` at `x` differ by more
    /// than the angle whose cosine is `cos`. A leaf's outward normal is its gradient,
    /// reversed once per difference it is subtracted in.
    fn sharp(&self, p: usize, q: usize, x: DVec3, cos: f64) -> bool {
        let sign = |patch: usize| self.leaf_sign(self.patches[patch].leaf);
        let np = sign(p) * self.gradient(p, x).normalize_or_zero();
        let nq = sign(q) * self.gradient(q, x).normalize_or_zero();
        np.dot(nq) < cos
    }

    /// +1, or −1 when leaf `leaf` is subtracted an odd number of times.
    fn leaf_sign(&self, leaf: usize) -> f64 {
        let mut next = 0;
        leaf_sign(self.tree, leaf, &mut next, 1.0).unwrap_or(1.0)
    }

    /// The point of the candidate nearest to `x` (which is near it).
    pub(super) fn project(&self, on: &On, x: DVec3) -> DVec3 {
        match *on {
            On::Line { .. } => x,
            On::Circle {
                center,
                axis,
                radius,
                ..
            } => {
                let v = x - center;
                let v = v - axis * v.dot(axis);
                if v == DVec3::ZERO {
                    x
                } else {
                    center + radius * v.normalize()
                }
            }
            On::Crossing { p, q } => newton2(&self.pair(p, q), x, self.diag).unwrap_or(x),
        }
    }

    /// The kept pieces of a candidate, cut where they stop being kept; of a crossing, the
    /// pieces that are sharper than the feature angle somewhere. A crossing's sharpness
    /// varies along it: cutting it where it drops below the feature angle would leave a
    /// free end in the middle of a crease, a corner where nothing turns and the crease goes
    /// on unprotected next to a ball (the mesher stalls there), so a sharp piece is kept
    /// whole, cut only where its sides are nearly flat ([`Ctx::keep_point`]'s floor).
    pub(super) fn clip(&self, c: &Candidate) -> Vec<Piece> {
        let pieces = self.pieces(c);
        match c.on {
            On::Crossing { p, q } => pieces
                .into_iter()
                .filter(|piece| {
                    piece
                        .points
                        .iter()
                        .any(|&x| self.sharp(p, q, x, self.cos_angle))
                })
                .collect(),
            _ => pieces,
        }
    }

    /// The pieces of a candidate where [`Ctx::keep`] holds, tested at points at most
    /// [`SAMPLING`] × the bbox diagonal apart.
    fn pieces(&self, c: &Candidate) -> Vec<Piece> {
        let keep = KeepOn {
            ctx: self,
            on: c.on,
        };
        cut_to(&keep, &c.points, c.closed, SAMPLING * self.diag, BISECTIONS)
    }
}

/// A candidate's [`Keep`] test: [`Ctx::keep`] on it.
struct KeepOn<'a, 'b> {
    ctx: &'a Ctx<'b>,
    on: On,
}

impl Keep for KeepOn<'_, '_> {
    fn keep(&self, x: DVec3) -> bool {
        self.ctx.keep(&self.on, x)
    }
    fn keep_point(&self, x: DVec3) -> bool {
        self.ctx.keep_point(&self.on, x)
    }
    fn project(&self, x: DVec3) -> DVec3 {
        self.ctx.project(&self.on, x)
    }
}

/// See [`Ctx::decide`]: returns the value and whether a blend decides it; `next` numbers the
/// leaves depth first, as [`super::flatten`] does.
fn decide(node: &Sdf, p: DVec3, tol: f64, next: &mut usize, out: &mut Vec<usize>) -> (f64, bool) {
    match node {
        Sdf::Union(a, b) | Sdf::Intersection(a, b) | Sdf::Difference(a, b) => {
            let mark = out.len();
            let (va, blend_a) = decide(a, p, tol, next, out);
            let mid = out.len();
            let (vb, blend_b) = decide(b, p, tol, next, out);
            let vb = if matches!(node, Sdf::Difference(..)) {
                -vb
            } else {
                vb
            };
            let smaller = matches!(node, Sdf::Union(..));
            let (use_a, use_b) = if (va - vb).abs() <= tol {
                (true, true)
            } else {
                let a_wins = (va < vb) == smaller;
                (a_wins, !a_wins)
            };
            let from_b: Vec<usize> = out.drain(mid..).collect();
            if !use_a {
                out.truncate(mark);
            }
            if use_b {
                out.extend(from_b);
            }
            let v = if smaller { va.min(vb) } else { va.max(vb) };
            (v, (use_a && blend_a) || (use_b && blend_b))
        }
        Sdf::SmoothUnion(a, b, k) => {
            let mark = out.len();
            let (va, blend_a) = decide(a, p, tol, next, out);
            let mid = out.len();
            let (vb, blend_b) = decide(b, p, tol, next, out);
            if (va - vb).abs() < *k {
                out.truncate(mark);
                return (node.eval(p), true);
            }
            let from_b: Vec<usize> = out.drain(mid..).collect();
            if va < vb {
                (va, blend_a)
            } else {
                out.truncate(mark);
                out.extend(from_b);
                (vb, blend_b)
            }
        }
        Sdf::Translate(c, t) => decide(c, p - *t, tol, next, out),
        Sdf::Rotate(c, q) => decide(c, q.inverse() * p, tol, next, out),
        Sdf::Scale(c, s) => {
            let (v, blend) = decide(c, p / *s, tol / *s, next, out);
            (v * *s, blend)
        }
        _ => {
            out.push(*next);
            *next += 1;
            (node.eval(p), false)
        }
    }
}

/// The sign of leaf `leaf` under `node` (see [`Ctx::leaf_sign`]), `None` when it is not there.
fn leaf_sign(node: &Sdf, leaf: usize, next: &mut usize, sign: f64) -> Option<f64> {
    match node {
        Sdf::Union(a, b) | Sdf::Intersection(a, b) | Sdf::SmoothUnion(a, b, _) => {
            leaf_sign(a, leaf, next, sign).or_else(|| leaf_sign(b, leaf, next, sign))
        }
        Sdf::Difference(a, b) => {
            leaf_sign(a, leaf, next, sign).or_else(|| leaf_sign(b, leaf, next, -sign))
        }
        Sdf::Translate(c, _) | Sdf::Rotate(c, _) | Sdf::Scale(c, _) => {
            leaf_sign(c, leaf, next, sign)
        }
        _ => {
            let me = *next;
            *next += 1;
            (me == leaf).then_some(sign)
        }
    }
}
