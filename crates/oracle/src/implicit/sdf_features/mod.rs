//! Sharp features of an [`Sdf`] tree's zero set, as [`mesh::Features`] for protection.
//!
//! Where the creases of a CSG tree are:
//!
//! * **primitive creases**: a cuboid's 12 edges (and its 8 corners), a cylinder's two rim
//!   circles; spheres, tori, capsules and rounded boxes are smooth;
//! * **crossings**: where the zero sets of two primitives meet on the result's boundary
//!   (union, intersection, difference), the curves `{a = 0, b = 0}`;
//!
//! each kept only where it lies on the tree's surface *and* both sides of it belong to the
//! surface (see the `clip` module).
//!
//! # Method: smooth patches
//!
//! Every primitive is split into smooth patches: a cuboid into its 6 face planes (each with
//! its rectangle as domain), a cylinder into its side and two caps, any other primitive is
//! one patch (its own smooth distance). Crossings are traced patch against patch on the
//! patches' *extended* smooth functions (a face's whole plane, the side's infinite cylinder)
//! with a predictor–corrector, then clipped to the patches' domains and to the tree's surface
//! like any other candidate curve. We chose this over tracing on the full (kinked) SDFs:
//! on smooth functions Newton's projection onto two zero sets converges quadratically and
//! the tangent `∇a × ∇b` is continuous, so the tracer needs no kink detection; a crossing's
//! kinks are exactly where it leaves a patch's domain, found by bisection like every other
//! end, and those ends coincide with the primitive creases (box edges, rims) they sit on, so
//! welding makes them shared corners.
//!
//! # Limits
//!
//! Crossings are seeded on a grid of [`SEED_CELLS`] cells along the overlap of the two
//! primitives' boxes: a crossing loop that fits in one cell may be missed. Tangential
//! meetings (parallel normals) stop a trace. Smooth unions keep no crease inside their blend
//! (see the `clip` module). Curves that cross without either ending at the crossing get no
//! corner there (CSG makes none: where two creases meet, a third surface ends a crossing).

mod clip;
mod trace;

use glam::{DQuat, DVec3};
use mesh::Features;

use super::crease_curves::{assemble, Piece};
use super::sdf::Sdf;
use crate::surface::Aabb;

/// Grid cells along the longest side of the overlap of two primitives' boxes, for seeding
/// their crossings.
pub const SEED_CELLS: usize = 48;

impl Sdf {
    /// The sharp features of the tree's zero set: primitive creases and the crossings of
    /// primitives' surfaces, kept where they lie on the result's surface, a crossing in
    /// pieces (between corners) where the result's normals on its two sides differ by more
    /// than `angle_deg` somewhere (0° flat, 180° a knife edge: the convention of
    /// [`mesh::detect_features`]; box edges and cylinder rims are 90°, kept below 90°). Ends of curves are corners, shared bitwise by every curve that ends there, as
    /// [`mesh::Features`] requires; see the module docs for the method and its limits.
    ///
    /// ```
    /// use glam::DVec3;
    /// use oracle::implicit::sdf::Sdf;
    ///
    /// let f = Sdf::cuboid(DVec3::splat(0.8)).difference(Sdf::sphere(1.0)).features(60.0);
    /// // The cube's 12 edges and 8 corners, and the sphere's circle on each face.
    /// assert_eq!((f.curves.len(), f.corners.len()), (18, 8));
    /// assert_eq!(f.curves.iter().filter(|c| c.closed).count(), 6);
    /// ```
    pub fn features(&self, angle_deg: f64) -> Features {
        let ctx = Ctx::new(self, angle_deg);
        let mut candidates = ctx.primitive_creases();
        candidates.extend(trace::crossings(&ctx));
        let pieces: Vec<Piece> = candidates.iter().flat_map(|c| ctx.clip(c)).collect();
        assemble(pieces, ctx.weld, angle_deg)
    }
}

/// A similarity: `world = s·(q·local) + t`.
#[derive(Copy, Clone, Debug)]
struct Xform {
    s: f64,
    q: DQuat,
    t: DVec3,
}

impl Xform {
    const IDENTITY: Xform = Xform {
        s: 1.0,
        q: DQuat::IDENTITY,
        t: DVec3::ZERO,
    };

    fn to_world(self, p: DVec3) -> DVec3 {
        self.s * (self.q * p) + self.t
    }

    fn to_local(self, p: DVec3) -> DVec3 {
        self.q.inverse() * (p - self.t) / self.s
    }

    /// The child's frame of a node `Translate(child, v)` in this frame.
    fn translate(&self, v: DVec3) -> Xform {
        Xform {
            t: self.to_world(v),
            ..*self
        }
    }

    fn rotate(&self, r: DQuat) -> Xform {
        Xform {
            q: (self.q * r).normalize(),
            ..*self
        }
    }

    fn scale(&self, s: f64) -> Xform {
        Xform {
            s: self.s * s,
            ..*self
        }
    }
}

/// A primitive of the tree, numbered in depth-first order.
struct Leaf<'a> {
    sdf: &'a Sdf,
    xf: Xform,
}

/// The smooth pieces of a primitive, in its own frame.
#[derive(Copy, Clone, Debug)]
enum Shape {
    /// A box face `side·p[axis] = half[axis]`, within `|p[k]| ≤ half[k]` for the other k.
    Face { axis: usize, side: f64, half: DVec3 },
    /// A cylinder's side `ρ = r`, within `|z| ≤ h`.
    Side { r: f64, h: f64 },
    /// A cylinder's cap `side·z = h`, within `ρ ≤ r`.
    Cap { side: f64, r: f64, h: f64 },
    /// A smooth primitive: its own distance everywhere.
    Smooth,
}

/// One smooth patch of leaf `leaf`.
#[derive(Copy, Clone, Debug)]
struct Patch {
    leaf: usize,
    shape: Shape,
}

/// What feature extraction reads: the tree, its leaves and patches, the tolerances.
struct Ctx<'a> {
    tree: &'a Sdf,
    leaves: Vec<Leaf<'a>>,
    patches: Vec<Patch>,
    /// The tree's bbox.
    bbox: Aabb,
    diag: f64,
    /// |value| below which a point is on a surface (and two values tie).
    tol: f64,
    /// How far from a curve its sheets are probed (see [`clip`]).
    probe: f64,
    /// Distance below which curve ends are the same corner.
    weld: f64,
    /// cos of the feature angle: a crossing is kept where it is sharper somewhere.
    cos_angle: f64,
    /// cos of a quarter of the feature angle: crossings are cut where they are flatter.
    cos_floor: f64,
    /// Whether 90° creases (box edges, rims) are sharp enough.
    right_angles: bool,
}

impl<'a> Ctx<'a> {
    fn new(tree: &'a Sdf, angle_deg: f64) -> Self {
        let mut leaves = Vec::new();
        flatten(tree, Xform::IDENTITY, &mut leaves);
        let patches = leaves
            .iter()
            .enumerate()
            .flat_map(|(i, l)| {
                shapes(l.sdf)
                    .into_iter()
                    .map(move |shape| Patch { leaf: i, shape })
            })
            .collect();
        let bbox = tree.bbox();
        let diag = bbox.diagonal().max(f64::MIN_POSITIVE);
        Ctx {
            tree,
            leaves,
            patches,
            bbox,
            diag,
            tol: 1e-11 * diag,
            probe: 1e-7 * diag,
            weld: 1e-6 * diag,
            cos_angle: mesh::features::cos_limit(angle_deg),
            cos_floor: (0.25 * angle_deg).to_radians().cos(),
            right_angles: angle_deg < 90.0,
        }
    }

    /// A patch's (extended) function in world space: a distance, like the tree's values.
    fn value(&self, patch: usize, p: DVec3) -> f64 {
        let Patch { leaf, shape } = self.patches[patch];
        let l = &self.leaves[leaf];
        let q = l.xf.to_local(p);
        let v = match shape {
            Shape::Face { axis, side, half } => side * q[axis] - half[axis],
            Shape::Side { r, .. } => (q.x * q.x + q.y * q.y).sqrt() - r,
            Shape::Cap { side, h, .. } => side * q.z - h,
            Shape::Smooth => l.sdf.eval(q),
        };
        l.xf.s * v
    }

    /// Central-difference gradient of a patch's function (the patches are smooth).
    fn gradient(&self, patch: usize, p: DVec3) -> DVec3 {
        let h = 1e-7 * self.diag;
        let d =
            |e: DVec3| (self.value(patch, p + h * e) - self.value(patch, p - h * e)) / (2.0 * h);
        DVec3::new(d(DVec3::X), d(DVec3::Y), d(DVec3::Z))
    }

    /// A box around leaf `leaf`'s surface, in world space.
    fn leaf_box(&self, leaf: usize) -> Aabb {
        let l = &self.leaves[leaf];
        let b = l.sdf.bbox();
        let corners = (0..8).map(|k| {
            let pick = |bit: usize, axis: usize| {
                if k & bit != 0 {
                    b.max[axis]
                } else {
                    b.min[axis]
                }
            };
            l.xf.to_world(DVec3::new(pick(1, 0), pick(2, 1), pick(4, 2)))
        });
        Aabb::from_points(corners).unwrap_or(b)
    }

    /// Whether `p` (on the patch's extended surface) lies in the patch's domain.
    fn in_domain(&self, patch: usize, p: DVec3) -> bool {
        let Patch { leaf, shape } = self.patches[patch];
        let l = &self.leaves[leaf];
        let q = l.xf.to_local(p);
        let slack = self.tol / l.xf.s;
        match shape {
            Shape::Face { axis, half, .. } => {
                (0..3).all(|k| k == axis || q[k].abs() <= half[k] + slack)
            }
            Shape::Side { h, .. } => q.z.abs() <= h + slack,
            Shape::Cap { r, .. } => (q.x * q.x + q.y * q.y).sqrt() <= r + slack,
            Shape::Smooth => true,
        }
    }

    /// The cuboids' edges and the cylinders' rims, as candidate curves.
    fn primitive_creases(&self) -> Vec<clip::Candidate> {
        let mut out = Vec::new();
        if !self.right_angles {
            return out;
        }
        let step = self.diag / 400.0;
        for (i, l) in self.leaves.iter().enumerate() {
            match *l.sdf {
                Sdf::Cuboid { half } => {
                    let half = half.abs();
                    for axis in 0..3 {
                        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                            let mut a = DVec3::ZERO;
                            a[u] = su * half[u];
                            a[v] = sv * half[v];
                            let mut b = a;
                            a[axis] = -half[axis];
                            b[axis] = half[axis];
                            // The u-face runs from the edge towards −v, the v-face towards −u.
                            let (mut du, mut dv) = (DVec3::ZERO, DVec3::ZERO);
                            du[v] = -sv;
                            dv[u] = -su;
                            let sheets = [l.xf.q * du, l.xf.q * dv];
                            let (a, b) = (l.xf.to_world(a), l.xf.to_world(b));
                            let n = ((a - b).length() / step).ceil().max(1.0) as usize;
                            let points = (0..=n).map(|k| a.lerp(b, k as f64 / n as f64)).collect();
                            out.push(clip::Candidate {
                                points,
                                closed: false,
                                on: clip::On::Line { leaf: i, sheets },
                            });
                        }
                    }
                }
                Sdf::Cylinder {
                    radius,
                    half_height,
                } => {
                    let (r, h) = (radius.abs(), half_height.abs());
                    let n_steps =
                        ((std::f64::consts::TAU * r * l.xf.s / step).ceil() as usize).max(360);
                    for side in [-1.0, 1.0] {
                        let local = |k: usize| {
                            let a = std::f64::consts::TAU * k as f64 / n_steps as f64;
                            DVec3::new(r * a.cos(), r * a.sin(), side * h)
                        };
                        let points = (0..n_steps).map(|k| l.xf.to_world(local(k))).collect();
                        out.push(clip::Candidate {
                            points,
                            closed: true,
                            on: clip::On::Circle {
                                leaf: i,
                                center: l.xf.to_world(DVec3::new(0.0, 0.0, side * h)),
                                axis: l.xf.q * DVec3::Z,
                                radius: r * l.xf.s,
                                side,
                            },
                        });
                    }
                }
                _ => {}
            }
        }
        out
    }
}

/// The tree's primitives with their frames, depth first (the numbering [`clip`] uses).
fn flatten<'a>(node: &'a Sdf, xf: Xform, out: &mut Vec<Leaf<'a>>) {
    match node {
        Sdf::Union(a, b)
        | Sdf::Intersection(a, b)
        | Sdf::Difference(a, b)
        | Sdf::SmoothUnion(a, b, _) => {
            flatten(a, xf, out);
            flatten(b, xf, out);
        }
        Sdf::Translate(c, t) => flatten(c, xf.translate(*t), out),
        Sdf::Rotate(c, q) => flatten(c, xf.rotate(*q), out),
        Sdf::Scale(c, s) => flatten(c, xf.scale(*s), out),
        _ => out.push(Leaf { sdf: node, xf }),
    }
}

/// The smooth patches of a primitive.
fn shapes(sdf: &Sdf) -> Vec<Shape> {
    match *sdf {
        Sdf::Cuboid { half } => {
            let half = half.abs();
            (0..3)
                .flat_map(|axis| [-1.0, 1.0].map(|side| Shape::Face { axis, side, half }))
                .collect()
        }
        Sdf::Cylinder {
            radius,
            half_height,
        } => {
            let (r, h) = (radius.abs(), half_height.abs());
            vec![
                Shape::Side { r, h },
                Shape::Cap { side: -1.0, r, h },
                Shape::Cap { side: 1.0, r, h },
            ]
        }
        _ => vec![Shape::Smooth],
    }
}

#[cfg(test)]
mod tests;
