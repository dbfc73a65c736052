//! Signed distance primitives, CSG and transforms, composable as an [`Sdf`] tree.
//!
//! Primitives are exact signed distances; union, intersection, difference, the
//! polynomial smooth union and rigid motions / uniform scales keep the Lipschitz constant
//! at 1, so every tree converts into an [`ImplicitSurface`] with Lipschitz bound 1.
//! (Intersections and differences are distance *bounds*, not exact distances, which is
//! all the root finder needs.)
//!
//! ```
//! use glam::DVec3;
//! use oracle::implicit::sdf::Sdf;
//! use oracle::Surface;
//!
//! let shape = Sdf::cuboid(DVec3::splat(0.8)).difference(Sdf::sphere(1.0));
//! assert!(shape.eval(DVec3::ZERO) > 0.0);           // the center is carved out
//! assert!(shape.eval(DVec3::splat(0.75)) < 0.0);    // the corners remain
//! let surface = shape.into_surface();
//! assert!(surface.is_inside(DVec3::splat(0.75)));
//! ```

use glam::{DQuat, DVec3};

use super::ImplicitSurface;
use crate::surface::Aabb;

/// A signed distance tree (negative inside).
#[derive(Clone, Debug, PartialEq)]
pub enum Sdf {
    /// Sphere of `radius` at the origin.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// Axis-aligned box centred at the origin.
    Cuboid {
        /// Half extents.
        half: DVec3,
    },
    /// Axis-aligned box with rounded edges, centred at the origin.
    RoundedBox {
        /// Half extents of the whole (rounded) box.
        half: DVec3,
        /// Rounding radius (clamped to the smallest half extent).
        radius: f64,
    },
    /// Torus around the z-axis.
    Torus {
        /// Distance from the axis to the tube center.
        major: f64,
        /// Tube radius.
        minor: f64,
    },
    /// Capsule: points within `radius` of the segment `[a, b]`.
    Capsule {
        /// Segment start.
        a: DVec3,
        /// Segment end.
        b: DVec3,
        /// Radius.
        radius: f64,
    },
    /// Capped cylinder along the z-axis, centred at the origin.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Half of the height.
        half_height: f64,
    },
    /// Union (min).
    Union(Box<Sdf>, Box<Sdf>),
    /// Intersection (max).
    Intersection(Box<Sdf>, Box<Sdf>),
    /// Difference: the first minus the second (max(a, −b)).
    Difference(Box<Sdf>, Box<Sdf>),
    /// Polynomial smooth union with blend radius `k` (the value drops by at most k/4).
    SmoothUnion(Box<Sdf>, Box<Sdf>, f64),
    /// The child moved by a vector.
    Translate(Box<Sdf>, DVec3),
    /// The child rotated by a unit quaternion.
    Rotate(Box<Sdf>, DQuat),
    /// The child scaled uniformly by a positive factor.
    Scale(Box<Sdf>, f64),
}

impl Sdf {
    /// Sphere of `radius` at the origin.
    pub fn sphere(radius: f64) -> Self {
        Sdf::Sphere { radius }
    }
    /// Axis-aligned box with half extents `half`.
    pub fn cuboid(half: DVec3) -> Self {
        Sdf::Cuboid { half }
    }
    /// Rounded box with outer half extents `half` and rounding radius `radius`.
    pub fn rounded_box(half: DVec3, radius: f64) -> Self {
        Sdf::RoundedBox { half, radius }
    }
    /// Torus around the z-axis.
    pub fn torus(major: f64, minor: f64) -> Self {
        Sdf::Torus { major, minor }
    }
    /// Capsule around the segment `[a, b]`.
    pub fn capsule(a: DVec3, b: DVec3, radius: f64) -> Self {
        Sdf::Capsule { a, b, radius }
    }
    /// Capped cylinder along z.
    pub fn cylinder(radius: f64, half_height: f64) -> Self {
        Sdf::Cylinder {
            radius,
            half_height,
        }
    }
    /// Union with `other`.
    pub fn union(self, other: Sdf) -> Self {
        Sdf::Union(Box::new(self), Box::new(other))
    }
    /// Intersection with `other`.
    pub fn intersection(self, other: Sdf) -> Self {
        Sdf::Intersection(Box::new(self), Box::new(other))
    }
    /// `self` minus `other`.
    pub fn difference(self, other: Sdf) -> Self {
        Sdf::Difference(Box::new(self), Box::new(other))
    }
    /// Smooth union with blend radius `k`.
    pub fn smooth_union(self, other: Sdf, k: f64) -> Self {
        Sdf::SmoothUnion(Box::new(self), Box::new(other), k.abs())
    }
    /// Moved by `t`.
    pub fn translate(self, t: DVec3) -> Self {
        Sdf::Translate(Box::new(self), t)
    }
    /// Rotated by `q` (normalised here).
    pub fn rotate(self, q: DQuat) -> Self {
        Sdf::Rotate(Box::new(self), q.normalize())
    }
    /// Rotated by `angle` radians around `axis`.
    pub fn rotate_axis_angle(self, axis: DVec3, angle: f64) -> Self {
        self.rotate(DQuat::from_axis_angle(axis.normalize_or(DVec3::Z), angle))
    }
    /// Scaled uniformly by `s` (its absolute value; 0 is replaced by 1).
    pub fn scale(self, s: f64) -> Self {
        let s = if s == 0.0 || !s.is_finite() {
            1.0
        } else {
            s.abs()
        };
        Sdf::Scale(Box::new(self), s)
    }

    /// The signed distance (bound) at `p`.
    pub fn eval(&self, p: DVec3) -> f64 {
        match self {
            Sdf::Sphere { radius } => p.length() - radius,
            Sdf::Cuboid { half } => box_sdf(p, *half),
            Sdf::RoundedBox { half, radius } => {
                let r = radius.clamp(0.0, half.min_element().max(0.0));
                box_sdf(p, *half - DVec3::splat(r)) - r
            }
            Sdf::Torus { major, minor } => {
                let q = (p.x * p.x + p.y * p.y).sqrt() - major;
                (q * q + p.z * p.z).sqrt() - minor
            }
            Sdf::Capsule { a, b, radius } => {
                let pa = p - *a;
                let ba = *b - *a;
                let bb = ba.length_squared();
                let h = if bb > 0.0 {
                    (pa.dot(ba) / bb).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (pa - ba * h).length() - radius
            }
            Sdf::Cylinder {
                radius,
                half_height,
            } => {
                let dx = (p.x * p.x + p.y * p.y).sqrt() - radius;
                let dz = p.z.abs() - half_height;
                dx.max(dz).min(0.0) + (dx.max(0.0).powi(2) + dz.max(0.0).powi(2)).sqrt()
            }
            Sdf::Union(a, b) => a.eval(p).min(b.eval(p)),
            Sdf::Intersection(a, b) => a.eval(p).max(b.eval(p)),
            Sdf::Difference(a, b) => a.eval(p).max(-b.eval(p)),
            Sdf::SmoothUnion(a, b, k) => {
                let (da, db) = (a.eval(p), b.eval(p));
                if *k <= 0.0 {
                    return da.min(db);
                }
                let h = (0.5 + 0.5 * (db - da) / k).clamp(0.0, 1.0);
                db + (da - db) * h - k * h * (1.0 - h)
            }
            Sdf::Translate(c, t) => c.eval(p - *t),
            Sdf::Rotate(c, q) => c.eval(q.inverse() * p),
            Sdf::Scale(c, s) => s * c.eval(p / *s),
        }
    }

    /// A box containing the zero set (the surface) of the tree.
    pub fn bbox(&self) -> Aabb {
        match self {
            Sdf::Sphere { radius } => {
                let r = radius.abs();
                Aabb::new(DVec3::splat(-r), DVec3::splat(r))
            }
            Sdf::Cuboid { half } | Sdf::RoundedBox { half, .. } => {
                Aabb::new(-half.abs(), half.abs())
            }
            Sdf::Torus { major, minor } => {
                let e = major.abs() + minor.abs();
                Aabb::new(
                    DVec3::new(-e, -e, -minor.abs()),
                    DVec3::new(e, e, minor.abs()),
                )
            }
            Sdf::Capsule { a, b, radius } => Aabb::new(a.min(*b), a.max(*b)).expanded(radius.abs()),
            Sdf::Cylinder {
                radius,
                half_height,
            } => {
                let e = DVec3::new(radius.abs(), radius.abs(), half_height.abs());
                Aabb::new(-e, e)
            }
            Sdf::Union(a, b) => union_box(a.bbox(), b.bbox()),
            Sdf::Intersection(a, b) => {
                let (x, y) = (a.bbox(), b.bbox());
                let (lo, hi) = (x.min.max(y.min), x.max.min(y.max));
                if lo.cmple(hi).all() {
                    Aabb { min: lo, max: hi }
                } else {
                    // Empty intersection: a degenerate box (no surface).
                    Aabb { min: lo, max: lo }
                }
            }
            Sdf::Difference(a, _) => a.bbox(),
            Sdf::SmoothUnion(a, b, k) => union_box(a.bbox(), b.bbox()).expanded(0.25 * k),
            Sdf::Translate(c, t) => {
                let b = c.bbox();
                Aabb::new(b.min + *t, b.max + *t)
            }
            Sdf::Rotate(c, q) => {
                let b = c.bbox();
                let corners = (0..8).map(|i| {
                    let pick =
                        |bit: usize, k: usize| if i & bit != 0 { b.max[k] } else { b.min[k] };
                    *q * DVec3::new(pick(1, 0), pick(2, 1), pick(4, 2))
                });
                Aabb::from_points(corners).unwrap_or(b)
            }
            Sdf::Scale(c, s) => {
                let b = c.bbox();
                Aabb::new(b.min * *s, b.max * *s)
            }
        }
    }

    /// An [`ImplicitSurface`] of this tree: Lipschitz bound 1, gradient by finite
    /// differences, bbox = [`Sdf::bbox`] grown by 5 % of its diagonal (by 1e-3 only when
    /// that diagonal is zero: a margin of fixed length would dwarf a small shape, and every
    /// meshing tolerance is relative to the grown box's diagonal).
    pub fn into_surface(self) -> ImplicitSurface {
        let b = self.bbox();
        let d = b.diagonal();
        let bbox = b.expanded(if d > 0.0 { 0.05 * d } else { 1e-3 });
        ImplicitSurface::new(move |p| self.eval(p), bbox).with_lipschitz(1.0)
    }
}

fn union_box(a: Aabb, b: Aabb) -> Aabb {
    Aabb {
        min: a.min.min(b.min),
        max: a.max.max(b.max),
    }
}

fn box_sdf(p: DVec3, half: DVec3) -> f64 {
    let q = p.abs() - half;
    q.max(DVec3::ZERO).length() + q.max_element().min(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_are_distances() {
        assert!((Sdf::sphere(2.0).eval(DVec3::new(3.0, 0.0, 0.0)) - 1.0).abs() < 1e-15);
        let b = Sdf::cuboid(DVec3::new(1.0, 2.0, 3.0));
        assert!((b.eval(DVec3::new(2.0, 0.0, 0.0)) - 1.0).abs() < 1e-15);
        assert!((b.eval(DVec3::new(2.0, 3.0, 0.0)) - 2f64.sqrt()).abs() < 1e-15);
        assert!((b.eval(DVec3::ZERO) + 1.0).abs() < 1e-15);
        let rb = Sdf::rounded_box(DVec3::ONE, 0.25);
        assert!((rb.eval(DVec3::new(1.0, 0.0, 0.0))).abs() < 1e-15);
        let corner = DVec3::splat(0.75) + DVec3::ONE.normalize() * 0.25;
        assert!(rb.eval(corner).abs() < 1e-12);
        let t = Sdf::torus(1.0, 0.35);
        assert!((t.eval(DVec3::new(1.35, 0.0, 0.0))).abs() < 1e-15);
        assert!((t.eval(DVec3::ZERO) - 0.65).abs() < 1e-15);
        let c = Sdf::capsule(DVec3::ZERO, DVec3::X, 0.5);
        assert!((c.eval(DVec3::new(0.5, 1.0, 0.0)) - 0.5).abs() < 1e-15);
        assert!((c.eval(DVec3::new(2.0, 0.0, 0.0)) - 0.5).abs() < 1e-15);
        let cy = Sdf::cylinder(1.0, 2.0);
        assert!((cy.eval(DVec3::new(0.0, 0.0, 3.0)) - 1.0).abs() < 1e-15);
        assert!((cy.eval(DVec3::new(2.0, 0.0, 0.0)) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn csg_and_transforms() {
        let s = Sdf::sphere(1.0)
            .translate(DVec3::new(2.0, 0.0, 0.0))
            .rotate_axis_angle(DVec3::Z, std::f64::consts::FRAC_PI_2)
            .scale(2.0);
        // Center moved to (0, 2, 0), then scaled to (0, 4, 0) with radius 2.
        assert!((s.eval(DVec3::new(0.0, 4.0, 0.0)) + 2.0).abs() < 1e-12);
        assert!(s.eval(DVec3::new(0.0, 6.0, 0.0)).abs() < 1e-12);
        let b = s.bbox();
        assert!(
            (b.min - DVec3::new(-2.0, 2.0, -2.0)).length() < 1e-12,
            "{b:?}"
        );
        let u = Sdf::sphere(1.0).union(Sdf::sphere(1.0).translate(DVec3::X * 3.0));
        assert!(u.eval(DVec3::X * 3.0) < 0.0 && u.eval(DVec3::ZERO) < 0.0);
        assert!(u.eval(DVec3::X * 1.5) > 0.0);
        let i = Sdf::sphere(1.0).intersection(Sdf::sphere(1.0).translate(DVec3::X));
        assert!(i.eval(DVec3::X * 0.5) < 0.0 && i.eval(DVec3::X * -0.5) > 0.0);
        let su = Sdf::sphere(1.0).smooth_union(Sdf::sphere(1.0).translate(DVec3::X * 2.0), 0.5);
        // The blend fills the neck at x = 1.
        assert!(su.eval(DVec3::new(1.0, 0.1, 0.0)) < 0.0);
        assert!(su.eval(DVec3::new(1.0, 0.0, 0.0)) >= -0.125 - 1e-12);
    }

    #[test]
    fn the_surface_box_margin_scales_with_the_shape() {
        use crate::Surface;
        for r in [1e-6, 1.0, 1e6] {
            let b = Sdf::sphere(r).into_surface().bbox();
            let want = r * (1.0 + 0.05 * 2.0 * 3f64.sqrt());
            assert!(
                (b.max - DVec3::splat(want)).abs().max_element() < 1e-12 * want,
                "radius {r}: {b:?}"
            );
        }
    }
}
