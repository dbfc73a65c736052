//! [`TopologyQueries`] for implicit surfaces.
//!
//! Every query is a small system of equations — `f = 0` plus one or two equations in the
//! gradient — on a polygon (2 unknowns) or in a box (3 unknowns). It is solved by
//! subdivision: a square or cube is discarded when `|f(center)| > L · radius` (L the
//! surface's Lipschitz bound over the box, so the surface provably misses it) or when it
//! lies outside the polygon or cell; the others are split down to a leaf size. A leaf is
//! kept only if each extra equation changes sign over its corners and center (sign-change
//! bracketing) — and only if, at its center, the normal is within 30° of the zero set of
//! the first gradient equation (a normal cannot turn further inside one leaf unless the
//! surface curves at the leaf's scale) —, and Newton's method — analytic gradient of f, central finite differences
//! for the other rows — is run from its center; a root is accepted when Newton converges
//! inside the (1.5× enlarged) leaf.
//!
//! # Resolution
//! The leaf size is `scale / 6` clamped to `[diag / 4096, diag / 128]` (diag the bbox
//! diagonal; `scale` the cell's [`ConvexCell::scale`] or a polygon's diameter); height
//! critical points use `diag / 192` over the whole bbox. The surface itself
//! is never missed (Lipschitz culling); a zero set of the extra equations that enters and
//! leaves a leaf between two corners of the same sign can be. Tangential contacts of a
//! polygon with the surface (a degenerate, non-generic case) are reported only when
//! Newton still converges there.

use glam::DVec3;

use super::{push_unique, solve2, solve3, ConvexCell, PolygonFrame, SurfacePoint, TopologyQueries};
use crate::implicit::ImplicitSurface;
use crate::surface::{Aabb, Surface, TopologyOracle};

/// Where [`ImplicitTopology::volume_roots`] searches: a box, clipped to a Voronoi cell when
/// one is given.
#[derive(Clone, Copy)]
struct Region<'a> {
    root: Aabb,
    cell: Option<&'a ConvexCell>,
}

const SQRT2: f64 = std::f64::consts::SQRT_2;
const SQRT3: f64 = 1.732_050_807_568_877_2;

impl TopologyOracle for ImplicitSurface {
    fn topology_queries(&self) -> Box<dyn TopologyQueries + '_> {
        Box::new(ImplicitTopology::new(self))
    }
}

enum Cull {
    Out,
    Straddles,
    Keep,
}

/// The topology queries of an [`ImplicitSurface`] (stateless; cheap to build).
pub struct ImplicitTopology<'a> {
    s: &'a ImplicitSurface,
    diag: f64,
}

impl<'a> ImplicitTopology<'a> {
    /// Queries on `surface`.
    pub fn new(surface: &'a ImplicitSurface) -> Self {
        let d = surface.bbox().diagonal();
        ImplicitTopology {
            s: surface,
            diag: if d.is_finite() && d > 0.0 { d } else { 1.0 },
        }
    }

    fn leaf_size(&self, scale: f64) -> f64 {
        let lo = self.diag / 4096.0;
        let hi = self.diag / 128.0;
        if scale > 0.0 && scale.is_finite() {
            (scale / 6.0).clamp(lo, hi)
        } else {
            hi
        }
    }

    /// Whether the surface can meet the ball of radius `r` around `c` (box `b`). The
    /// surface lies inside its bbox, and Lipschitz bounds hold only there: a box sticking
    /// out of the bbox is kept (and split further) unless it misses the bbox.
    fn cull(&self, b: &Aabb, c: DVec3, r: f64) -> Cull {
        let sb = self.s.bbox();
        if b.max.cmplt(sb.min).any() || b.min.cmpgt(sb.max).any() {
            return Cull::Out;
        }
        if !(b.min.cmpge(sb.min).all() && b.max.cmple(sb.max).all()) {
            return Cull::Straddles;
        }
        let fc = self.s.value(c);
        if !fc.is_finite() || fc.abs() > self.s.lipschitz_bound(b) * r {
            Cull::Out
        } else {
            Cull::Keep
        }
    }

    fn grad_dot(&self, p: DVec3, w: DVec3) -> f64 {
        self.s.gradient(p).dot(w)
    }

    /// Roots of `f = 0, ∇f · w = 0` in the polygon.
    fn plane_roots(&self, polygon: &[DVec3], w: DVec3, out: &mut Vec<SurfacePoint>) {
        out.clear();
        let Some(frame) = PolygonFrame::new(polygon) else {
            return;
        };
        let leaf = self.leaf_size(frame.diameter());
        let cs0 = 0.5 * (frame.min[0] + frame.max[0]);
        let ct0 = 0.5 * (frame.min[1] + frame.max[1]);
        let h0 = 0.5 * (frame.max[0] - frame.min[0]).max(frame.max[1] - frame.min[1]);
        let ext_dir = frame.u.abs() + frame.v.abs();
        let mut stack = vec![(cs0, ct0, h0.max(leaf * 0.5))];
        while let Some((cs, ct, h)) = stack.pop() {
            let r = h * SQRT2;
            if frame.violation(cs, ct) > r {
                continue;
            }
            let c3 = frame.to3(cs, ct);
            let ext = ext_dir * h;
            let b = Aabb {
                min: c3 - ext,
                max: c3 + ext,
            };
            if let Cull::Out = self.cull(&b, c3, r) {
                continue;
            }
            if h > leaf {
                let q = 0.5 * h;
                for (ds, dt) in [(-q, -q), (q, -q), (-q, q), (q, q)] {
                    stack.push((cs + ds, ct + dt, q));
                }
                continue;
            }
            // Resolution rule: where the normal is more than 30° away from the zero set of
            // the second equation at the center, it cannot turn there within a leaf
            // unless the surface curves at the leaf's scale.
            let gc = self.s.gradient(c3);
            if gc.dot(w).abs() > 0.5 * gc.length() * w.length() {
                continue;
            }
            // Sign-change bracketing of the second equation.
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for (ds, dt) in [(0.0, 0.0), (-h, -h), (h, -h), (-h, h), (h, h)] {
                let g = self.grad_dot(frame.to3(cs + ds, ct + dt), w);
                lo = lo.min(g);
                hi = hi.max(g);
            }
            if !(lo <= 0.0 && hi >= 0.0) {
                continue;
            }
            if let Some((s, t)) = self.newton2(&frame, w, cs, ct, h) {
                if (s - cs).abs() <= 1.5 * h
                    && (t - ct).abs() <= 1.5 * h
                    && frame.violation(s, t) <= 1e-9 * self.diag
                {
                    let p = frame.to3(s, t);
                    push_unique(
                        out,
                        SurfacePoint {
                            point: p,
                            normal: self.s.normal(p),
                        },
                        0.5 * leaf,
                    );
                }
            }
        }
    }

    fn newton2(
        &self,
        frame: &PolygonFrame,
        w: DVec3,
        s0: f64,
        t0: f64,
        h: f64,
    ) -> Option<(f64, f64)> {
        let (mut s, mut t) = (s0, t0);
        let tol = 1e-11 * self.diag;
        let delta = 1e-3 * h;
        for _ in 0..24 {
            let x = frame.to3(s, t);
            let f = self.s.value(x);
            let g = self.s.gradient(x);
            let r2 = g.dot(w);
            let dgs = (self.grad_dot(x + delta * frame.u, w)
                - self.grad_dot(x - delta * frame.u, w))
                / (2.0 * delta);
            let dgt = (self.grad_dot(x + delta * frame.v, w)
                - self.grad_dot(x - delta * frame.v, w))
                / (2.0 * delta);
            let step = solve2([[g.dot(frame.u), g.dot(frame.v)], [dgs, dgt]], [-f, -r2])?;
            let mut len = (step[0] * step[0] + step[1] * step[1]).sqrt();
            let mut k = 1.0;
            if len > 2.0 * h {
                k = 2.0 * h / len;
                len = 2.0 * h;
            }
            s += k * step[0];
            t += k * step[1];
            if !(s.is_finite() && t.is_finite())
                || (s - s0).abs() > 4.0 * h
                || (t - t0).abs() > 4.0 * h
            {
                return None;
            }
            if len <= tol {
                let x = frame.to3(s, t);
                let gl = self.s.gradient(x).length();
                return (self.s.value(x).abs() <= 1e-7 * self.diag * gl.max(1e-300))
                    .then_some((s, t));
            }
        }
        None
    }

    /// Roots of `f = 0, g2 = 0, g3 = 0` in `region`, leaves of size `leaf`.
    fn volume_roots(
        &self,
        region: Region<'_>,
        leaf: f64,
        w2: DVec3,
        g3: &dyn Fn(DVec3) -> f64,
        jac_step: f64,
        out: &mut Vec<SurfacePoint>,
    ) {
        let s = self.s;
        let g2 = &move |p: DVec3| s.gradient(p).dot(w2);
        let Region { root, cell } = region;
        let c0 = root.center();
        let h0 = 0.5 * (root.max - root.min).max_element();
        if !(h0.is_finite() && c0.is_finite()) {
            return;
        }
        let mut stack = vec![(c0, h0.max(0.5 * leaf))];
        let corners = |c: DVec3, h: f64| {
            let mut v = [c; 9];
            for (i, item) in v.iter_mut().enumerate().skip(1) {
                let k = i - 1;
                let sx = if k & 1 == 0 { -h } else { h };
                let sy = if k & 2 == 0 { -h } else { h };
                let sz = if k & 4 == 0 { -h } else { h };
                *item = c + DVec3::new(sx, sy, sz);
            }
            v
        };
        while let Some((c, h)) = stack.pop() {
            let r = h * SQRT3;
            if let Some(cell) = cell {
                if cell.violation(c) > r {
                    continue;
                }
            }
            let b = Aabb::new(c, c).expanded(h);
            if let Cull::Out = self.cull(&b, c, r) {
                continue;
            }
            if h > leaf {
                let q = 0.5 * h;
                for k in 0..8 {
                    let d = DVec3::new(
                        if k & 1 == 0 { -q } else { q },
                        if k & 2 == 0 { -q } else { q },
                        if k & 4 == 0 { -q } else { q },
                    );
                    stack.push((c + d, q));
                }
                continue;
            }
            // The resolution rule of `plane_roots`, for the first gradient equation.
            let gc = self.s.gradient(c);
            if gc.dot(w2).abs() > 0.5 * gc.length() * w2.length() {
                continue;
            }
            let pts = corners(c, h);
            let brackets = |g: &dyn Fn(DVec3) -> f64| {
                let mut lo = f64::INFINITY;
                let mut hi = f64::NEG_INFINITY;
                for p in &pts {
                    let v = g(*p);
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
                lo <= 0.0 && hi >= 0.0
            };
            if !brackets(g2) || !brackets(g3) {
                continue;
            }
            let Some(x) = self.newton3(c, h, g2, g3, jac_step) else {
                continue;
            };
            if (x - c).abs().max_element() > 1.5 * h {
                continue;
            }
            if let Some(cell) = cell {
                if !cell.contains(x, 1e-9 * self.diag) {
                    continue;
                }
            }
            push_unique(
                out,
                SurfacePoint {
                    point: x,
                    normal: self.s.normal(x),
                },
                0.5 * leaf,
            );
        }
    }

    fn newton3(
        &self,
        x0: DVec3,
        h: f64,
        g2: &dyn Fn(DVec3) -> f64,
        g3: &dyn Fn(DVec3) -> f64,
        jac_step: f64,
    ) -> Option<DVec3> {
        let mut x = x0;
        let tol = 1e-10 * self.diag;
        let fd = |g: &dyn Fn(DVec3) -> f64, x: DVec3| {
            DVec3::new(
                g(x + DVec3::X * jac_step) - g(x - DVec3::X * jac_step),
                g(x + DVec3::Y * jac_step) - g(x - DVec3::Y * jac_step),
                g(x + DVec3::Z * jac_step) - g(x - DVec3::Z * jac_step),
            ) / (2.0 * jac_step)
        };
        for _ in 0..30 {
            let rows = [self.s.gradient(x), fd(g2, x), fd(g3, x)];
            let step = solve3(rows, [-self.s.value(x), -g2(x), -g3(x)])?;
            let len = step.length();
            let k = if len > 2.0 * h { 2.0 * h / len } else { 1.0 };
            x += k * step;
            if !x.is_finite() || (x - x0).abs().max_element() > 4.0 * h {
                return None;
            }
            if len <= tol.max(1e-6 * jac_step) {
                let gl = self.s.gradient(x).length();
                return (self.s.value(x).abs() <= 1e-7 * self.diag * gl.max(1e-300)).then_some(x);
            }
        }
        None
    }
}

impl TopologyQueries for ImplicitTopology<'_> {
    fn height_critical_points(&self, d: DVec3, out: &mut Vec<SurfacePoint>) {
        out.clear();
        let Some(d) = d.try_normalize() else { return };
        let (a, b) = d.any_orthonormal_pair();
        let leaf = self.diag / 192.0;
        let s = self.s;
        let g3 = move |p: DVec3| s.gradient(p).dot(b);
        self.volume_roots(
            Region {
                root: s.bbox(),
                cell: None,
            },
            leaf,
            a,
            &g3,
            1e-3 * leaf,
            out,
        );
    }

    fn section_critical_points(&self, polygon: &[DVec3], d: DVec3, out: &mut Vec<SurfacePoint>) {
        out.clear();
        let Some(frame) = PolygonFrame::new(polygon) else {
            return;
        };
        // The tangent of the section curve is n_Π × ∇f; it is orthogonal to d where
        // ∇f · (d × n_Π) = 0.
        let d_in = d - d.dot(frame.normal) * frame.normal;
        let Some(d_in) = d_in.try_normalize() else {
            return;
        };
        let w = d_in.cross(frame.normal);
        self.plane_roots(polygon, w, out);
    }

    fn silhouette_plane_points(&self, polygon: &[DVec3], d: DVec3, out: &mut Vec<SurfacePoint>) {
        out.clear();
        let Some(d) = d.try_normalize() else { return };
        self.plane_roots(polygon, d, out);
    }

    fn silhouette_critical_points(
        &self,
        cell: &ConvexCell,
        d: DVec3,
        d2: DVec3,
        out: &mut Vec<SurfacePoint>,
    ) {
        out.clear();
        let Some(d) = d.try_normalize() else { return };
        let Some(d2) = (d2 - d2.dot(d) * d).try_normalize() else {
            return;
        };
        let root = match cell.bbox {
            Some(b) => Aabb {
                min: b.min.max(self.s.bbox().min),
                max: b.max.min(self.s.bbox().max),
            },
            None => self.s.bbox(),
        };
        if !(root.min.cmple(root.max).all()) {
            return;
        }
        let leaf = self.leaf_size(cell.scale);
        let eps = 1e-2 * leaf;
        let s = self.s;
        // J_d = {f = 0, g = ∇f·d = 0}; its tangent is ∇f × ∇g with ∇g = H d; critical in
        // direction d2 where d2 · (∇f × H d) = 0.
        let g3 = move |p: DVec3| {
            let hd = (s.gradient(p + eps * d) - s.gradient(p - eps * d)) / (2.0 * eps);
            d2.dot(s.gradient(p).cross(hd))
        };
        self.volume_roots(
            Region {
                root,
                cell: Some(cell),
            },
            leaf,
            d,
            &g3,
            5e-2 * leaf,
            out,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::implicit::builtin;

    fn square(center: DVec3, e1: DVec3, e2: DVec3) -> Vec<DVec3> {
        vec![
            center - e1 - e2,
            center + e1 - e2,
            center + e1 + e2,
            center - e1 + e2,
        ]
    }

    #[test]
    fn sphere_height_critical_points_are_the_poles() {
        let s = builtin::sphere();
        let q = s.topology_queries();
        let mut out = Vec::new();
        let d = DVec3::new(0.3, -0.2, 1.0).normalize();
        q.height_critical_points(d, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        for p in &out {
            assert!((p.point.abs() - d.abs()).length() < 1e-6, "{p:?}");
        }
    }

    #[test]
    fn torus_height_critical_points_are_four() {
        let s = builtin::torus();
        let q = s.topology_queries();
        let mut out = Vec::new();
        // A tilted height on a torus is a Morse function with 4 critical points.
        q.height_critical_points(DVec3::new(0.4, 0.1, 1.0), &mut out);
        assert_eq!(out.len(), 4, "{out:?}");
    }

    #[test]
    fn section_of_a_sphere_by_a_plane_has_two_critical_points() {
        let s = builtin::sphere();
        let q = s.topology_queries();
        let mut out = Vec::new();
        // Plane z = 0.5 cuts a circle of radius √0.75; critical points in x are (±r, 0).
        let poly = square(DVec3::new(0.0, 0.0, 0.5), DVec3::X, DVec3::Y);
        q.section_critical_points(&poly, DVec3::X, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        for p in &out {
            assert!((p.point.x.abs() - 0.75f64.sqrt()).abs() < 1e-6 && p.point.y.abs() < 1e-6);
        }
        // A polygon covering only part of the circle holds one.
        let half = square(DVec3::new(0.5, 0.0, 0.5), 0.5 * DVec3::X, DVec3::Y);
        q.section_critical_points(&half, DVec3::X, &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        // A plane missing the sphere has none.
        let far = square(DVec3::new(0.0, 0.0, 1.05), DVec3::X, DVec3::Y);
        q.section_critical_points(&far, DVec3::X, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn silhouette_of_a_sphere_on_a_plane_and_in_a_cell() {
        let s = builtin::sphere();
        let q = s.topology_queries();
        let mut out = Vec::new();
        // J_z is the equator; the plane x = 0.5 meets it at (0.5, ±√0.75, 0).
        let poly = square(DVec3::new(0.5, 0.0, 0.0), 1.2 * DVec3::Y, 1.2 * DVec3::Z);
        q.silhouette_plane_points(&poly, DVec3::Z, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        for p in &out {
            assert!(p.point.z.abs() < 1e-6 && p.normal.z.abs() < 1e-6);
        }
        // The equator's critical points in direction x are (±1, 0, 0): a cell around the
        // whole sphere holds both, a cell around (1, 0, 0) one.
        let all = ConvexCell {
            planes: vec![],
            bbox: Some(s.bbox()),
            scale: 0.5,
        };
        q.silhouette_critical_points(&all, DVec3::Z, DVec3::X, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        let right = ConvexCell {
            planes: vec![(-DVec3::X, -0.5)],
            bbox: Some(s.bbox()),
            scale: 0.5,
        };
        q.silhouette_critical_points(&right, DVec3::Z, DVec3::X, &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!((out[0].point - DVec3::X).length() < 1e-5, "{out:?}");
    }
}
