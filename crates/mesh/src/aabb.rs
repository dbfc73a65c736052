//! [`Aabb`], the axis-aligned box every bounding-box question uses.

use glam::DVec3;

/// An axis-aligned bounding box.
///
/// `Default` is the degenerate box at the origin, the box of an empty mesh
/// ([`crate::TriMesh::bbox`]).
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Aabb {
    /// Minimum corner.
    pub min: DVec3,
    /// Maximum corner.
    pub max: DVec3,
}

impl Aabb {
    /// A box from its two corners (taken component-wise, so any two opposite corners work).
    #[inline]
    pub fn new(a: DVec3, b: DVec3) -> Self {
        Aabb {
            min: a.min(b),
            max: a.max(b),
        }
    }

    /// The smallest box holding every point; `None` for an empty iterator.
    pub fn from_points<I: IntoIterator<Item = DVec3>>(points: I) -> Option<Self> {
        let mut it = points.into_iter();
        let first = it.next()?;
        let (min, max) = it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
        Some(Aabb { min, max })
    }

    /// Length of the diagonal.
    #[inline]
    pub fn diagonal(&self) -> f64 {
        (self.max - self.min).length()
    }

    /// Distance from `p` to the box (0 inside it, and 0 for a NaN `p`).
    #[inline]
    pub fn distance(&self, p: DVec3) -> f64 {
        (self.min - p).max(p - self.max).max(DVec3::ZERO).length()
    }

    /// Squared distance from `p` to the box (0 inside it): the bound a nearest-point
    /// search compares with its best squared distance, without a square root.
    #[inline]
    pub fn squared_distance(&self, p: DVec3) -> f64 {
        let q = p.clamp(self.min, self.max);
        (p - q).length_squared()
    }

    /// Center point.
    #[inline]
    pub fn center(&self) -> DVec3 {
        0.5 * (self.min + self.max)
    }

    /// The box grown by `d` on every side: the one way every crate grows a box by a
    /// margin (a clip box around a surface, a query box around a polygon, a cube
    /// around a point as `Aabb::new(p, p).expanded(r)`).
    #[inline]
    pub fn expanded(&self, d: f64) -> Self {
        Aabb {
            min: self.min - DVec3::splat(d),
            max: self.max + DVec3::splat(d),
        }
    }

    /// Whether `p` lies in the closed box.
    #[inline]
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// Whether the closed boxes share a point.
    #[inline]
    pub fn overlaps(&self, other: &Aabb) -> bool {
        !(self.min.cmpgt(other.max).any() || self.max.cmplt(other.min).any())
    }

    /// The parameter interval `[t0, t1]` of `origin + t * direction` inside the box,
    /// intersected with `[t_min, t_max]`; `None` when the line misses the box there.
    pub fn clip_line(
        &self,
        origin: DVec3,
        direction: DVec3,
        t_min: f64,
        t_max: f64,
    ) -> Option<(f64, f64)> {
        let mut t0 = t_min;
        let mut t1 = t_max;
        for k in 0..3 {
            let o = origin[k];
            let d = direction[k];
            if d == 0.0 {
                if o < self.min[k] || o > self.max[k] {
                    return None;
                }
                continue;
            }
            let inv = 1.0 / d;
            let (mut a, mut b) = ((self.min[k] - o) * inv, (self.max[k] - o) * inv);
            if a > b {
                std::mem::swap(&mut a, &mut b);
            }
            t0 = t0.max(a);
            t1 = t1.min(b);
            if t0 > t1 {
                return None;
            }
        }
        Some((t0, t1))
    }

    /// Whether the segment `a + t d`, `t ∈ [0, 1]`, meets the box, with `inv_d = 1 / d`
    /// computed once per segment by the caller (a BVH walk tests one segment against
    /// many boxes).
    ///
    /// Slightly generous (`t` may stray 1e-12 beyond `[0, 1]`, the interval may be
    /// empty by 1e-12): a false positive costs a triangle test, a false negative would
    /// lose a crossing.
    #[inline]
    pub fn meets_segment(&self, a: DVec3, d: DVec3, inv_d: DVec3) -> bool {
        let (lo, hi) = (self.min, self.max);
        let mut t0 = -1e-12f64;
        let mut t1 = 1.0f64 + 1e-12;
        for k in 0..3 {
            if d[k] == 0.0 {
                if a[k] < lo[k] || a[k] > hi[k] {
                    return false;
                }
                continue;
            }
            let (mut ta, mut tb) = ((lo[k] - a[k]) * inv_d[k], (hi[k] - a[k]) * inv_d[k]);
            if ta > tb {
                std::mem::swap(&mut ta, &mut tb);
            }
            t0 = t0.max(ta);
            t1 = t1.min(tb);
            if t0 > t1 + 1e-12 {
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_agree_and_vanish_inside() {
        let b = Aabb::new(DVec3::ONE, DVec3::ZERO);
        assert_eq!((b.min, b.max), (DVec3::ZERO, DVec3::ONE));
        for p in [
            DVec3::new(2.0, 0.5, -1.0),
            DVec3::new(-3.0, 4.0, 0.25),
            DVec3::splat(0.5),
        ] {
            assert_eq!(b.squared_distance(p).sqrt(), b.distance(p), "{p}");
        }
        assert_eq!(b.distance(DVec3::splat(0.5)), 0.0);
        assert_eq!(b.squared_distance(DVec3::new(3.0, 0.0, 0.0)), 4.0);
    }

    #[test]
    fn segments_meet_or_miss_the_box() {
        let b = Aabb::new(DVec3::ZERO, DVec3::ONE);
        let seg = |a: DVec3, c: DVec3| {
            let d = c - a;
            b.meets_segment(a, d, DVec3::ONE / d)
        };
        assert!(seg(DVec3::splat(-1.0), DVec3::splat(2.0)));
        assert!(seg(DVec3::new(0.5, 0.5, -1.0), DVec3::new(0.5, 0.5, 2.0)));
        // Stops short of the box.
        assert!(!seg(DVec3::splat(-2.0), DVec3::splat(-0.5)));
        // Parallel to an axis, outside the slab.
        assert!(!seg(DVec3::new(2.0, 0.5, -1.0), DVec3::new(2.0, 0.5, 2.0)));
        // Ends exactly on a face.
        assert!(seg(DVec3::new(0.5, 0.5, -1.0), DVec3::new(0.5, 0.5, 0.0)));
    }

    #[test]
    fn expanded_overlaps_and_clips() {
        let b = Aabb::new(DVec3::ZERO, DVec3::ONE);
        let c = Aabb::new(DVec3::splat(1.5), DVec3::splat(2.0));
        assert!(!b.overlaps(&c));
        assert!(b.expanded(0.5).overlaps(&c));
        assert_eq!(
            Aabb::new(DVec3::X, DVec3::X).expanded(1.0).min,
            DVec3::new(0.0, -1.0, -1.0)
        );
        let (t0, t1) = b
            .clip_line(DVec3::new(-1.0, 0.5, 0.5), DVec3::X, 0.0, f64::INFINITY)
            .unwrap();
        assert_eq!((t0, t1), (1.0, 2.0));
        assert!(b.contains(b.center()));
    }
}
