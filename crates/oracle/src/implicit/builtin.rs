//! Built-in implicit surfaces with exactly the formulas of the CGAL anchor
//! (`shared/anchors/cgal/README.md`), plus named SDF shapes for the CLI.
//!
//! Each built-in has a bbox slightly larger than the surface, an analytic gradient and
//! a Lipschitz bound valid over its bbox (also as a tighter per-box bound).
//!
//! Exact local feature sizes, for tests of lfs estimators: [`SPHERE_LFS`] (1 everywhere on
//! `sphere`) and [`TORUS_LFS`] (0.35 everywhere on `torus`: its medial axis is the core
//! circle, 0.35 away, and the z-axis, at least 0.65 away); see [`exact_lfs`].

use glam::DVec3;

use super::sdf::Sdf;
use super::ImplicitSurface;
use crate::surface::Aabb;

/// Names [`by_name`] knows.
pub const NAMES: &[&str] = &[
    "sphere",
    "torus",
    "genus2",
    "tanglecube",
    "sdf-sphere",
    "sdf-torus",
    "box",
    "rounded-box",
    "capsule",
    "cylinder",
    "cube-minus-sphere",
    "three-spheres",
];

/// Torus major radius (distance from the z-axis to the tube center).
pub const TORUS_MAJOR: f64 = 1.0;
/// Torus minor (tube) radius.
pub const TORUS_MINOR: f64 = 0.35;
/// Exact local feature size of [`sphere`] at every surface point.
pub const SPHERE_LFS: f64 = 1.0;
/// Exact local feature size of [`torus`] at every surface point.
pub const TORUS_LFS: f64 = 0.35;
/// Soft-min radius of [`genus2`].
pub const GENUS2_K: f64 = 0.1;

/// The exact (constant) local feature size on the surface of a built-in, where it is
/// constant: `sphere` → 1, `torus` → 0.35 (also for `sdf-sphere` and `sdf-torus`).
pub fn exact_lfs(name: &str) -> Option<f64> {
    match name {
        "sphere" | "sdf-sphere" => Some(SPHERE_LFS),
        "torus" | "sdf-torus" => Some(TORUS_LFS),
        _ => None,
    }
}

/// A built-in surface by name (see [`NAMES`]).
pub fn by_name(name: &str) -> Option<ImplicitSurface> {
    if let Some(tree) = sdf_tree(name) {
        return Some(tree.into_surface());
    }
    Some(match name {
        "sphere" => sphere(),
        "torus" => torus(),
        "genus2" => genus2(),
        "tanglecube" => tanglecube(),
        _ => return None,
    })
}

/// The [`Sdf`] tree of a built-in that is one (`sdf-sphere`, `box`, `cube-minus-sphere`,
/// ...; [`by_name`] meshes its [`Sdf::into_surface`]); `None` for the others and unknown
/// names. Its sharp features are [`Sdf::features`].
pub fn sdf_tree(name: &str) -> Option<Sdf> {
    Some(match name {
        "sdf-sphere" => Sdf::sphere(1.0),
        "sdf-torus" => Sdf::torus(TORUS_MAJOR, TORUS_MINOR),
        "box" => Sdf::cuboid(DVec3::new(0.8, 0.6, 0.4)),
        "rounded-box" => Sdf::rounded_box(DVec3::new(0.8, 0.6, 0.4), 0.15),
        "capsule" => Sdf::capsule(DVec3::new(-0.7, 0.0, 0.0), DVec3::new(0.7, 0.0, 0.0), 0.3),
        "cylinder" => Sdf::cylinder(0.5, 0.8),
        "cube-minus-sphere" => Sdf::cuboid(DVec3::splat(0.8)).difference(Sdf::sphere(1.0)),
        "three-spheres" => three_spheres(),
        _ => return None,
    })
}

/// Three disjoint spheres (a test of seeding every component).
pub fn three_spheres() -> Sdf {
    Sdf::sphere(0.5)
        .translate(DVec3::new(-1.6, 0.0, 0.0))
        .union(Sdf::sphere(0.7))
        .union(Sdf::sphere(0.3).translate(DVec3::new(1.4, 0.3, 0.2)))
}

/// Max of |p| over a box.
fn max_norm(b: &Aabb) -> f64 {
    b.min.abs().max(b.max.abs()).length()
}

/// Max of |x| over [lo, hi].
fn max_abs(lo: f64, hi: f64) -> f64 {
    lo.abs().max(hi.abs())
}

/// Min of |x| over [lo, hi].
fn min_abs(lo: f64, hi: f64) -> f64 {
    if lo <= 0.0 && hi >= 0.0 {
        0.0
    } else {
        lo.abs().min(hi.abs())
    }
}

/// `sphere`: x² + y² + z² − 1 (genus 0). Bbox [−1.1, 1.1]³, |∇f| = 2|p|.
pub fn sphere() -> ImplicitSurface {
    let bbox = Aabb::new(DVec3::splat(-1.1), DVec3::splat(1.1));
    ImplicitSurface::new(|p: DVec3| p.x * p.x + p.y * p.y + p.z * p.z - 1.0, bbox)
        .with_gradient(|p: DVec3| 2.0 * p)
        .with_lipschitz(2.0 * max_norm(&bbox))
        .with_local_lipschitz(|b: &Aabb| 2.0 * max_norm(b))
}

/// `torus`: (√(x²+y²) − 1)² + z² − 0.35² (R = 1, r = 0.35, axis z; genus 1; not an SDF).
/// Bbox [−1.45, 1.45]² × [−0.45, 0.45]; |∇f| = 2·dist(p, core circle).
pub fn torus() -> ImplicitSurface {
    let e = TORUS_MAJOR + TORUS_MINOR + 0.1;
    let bbox = Aabb::new(
        DVec3::new(-e, -e, -TORUS_MINOR - 0.1),
        DVec3::new(e, e, TORUS_MINOR + 0.1),
    );
    let bound = |b: &Aabb| {
        // ρ = distance to the z-axis ranges over [ρmin, ρmax] on the box.
        let rho_min =
            DVec3::new(min_abs(b.min.x, b.max.x), min_abs(b.min.y, b.max.y), 0.0).length();
        let rho_max =
            DVec3::new(max_abs(b.min.x, b.max.x), max_abs(b.min.y, b.max.y), 0.0).length();
        let dr = (rho_min - TORUS_MAJOR)
            .abs()
            .max((rho_max - TORUS_MAJOR).abs());
        let dz = max_abs(b.min.z, b.max.z);
        2.0 * (dr * dr + dz * dz).sqrt()
    };
    ImplicitSurface::new(
        |p: DVec3| {
            let q = (p.x * p.x + p.y * p.y).sqrt() - TORUS_MAJOR;
            q * q + p.z * p.z - TORUS_MINOR * TORUS_MINOR
        },
        bbox,
    )
    .with_gradient(|p: DVec3| {
        let rho = (p.x * p.x + p.y * p.y).sqrt();
        let (gx, gy) = if rho > 0.0 {
            let s = 2.0 * (rho - TORUS_MAJOR) / rho;
            (s * p.x, s * p.y)
        } else {
            (0.0, 0.0)
        };
        DVec3::new(gx, gy, 2.0 * p.z)
    })
    .with_lipschitz(bound(&bbox))
    .with_local_lipschitz(bound)
}

/// The torus SDF t(u) of `genus2`, centred at x = cx, and its gradient.
fn torus_sdf(p: DVec3, cx: f64) -> (f64, DVec3) {
    let u = p.x - cx;
    let q = (u * u + p.y * p.y).sqrt();
    let w = q - TORUS_MAJOR;
    let d = (w * w + p.z * p.z).sqrt();
    let v = d - TORUS_MINOR;
    let grad = if d > 0.0 && q > 0.0 {
        DVec3::new(w / d * u / q, w / d * p.y / q, p.z / d)
    } else if d > 0.0 {
        DVec3::new(0.0, 0.0, p.z / d)
    } else {
        DVec3::ZERO
    };
    (v, grad)
}

/// `genus2`: min(a,b) − k·ln(1 + e^(−|a−b|/k)) with a = t(x−1.1), b = t(x+1.1),
/// t(u) = √((√(u²+y²) − 1)² + z²) − 0.35, k = 0.1 (soft-min union of two torus SDFs).
/// Bbox [−2.55, 2.55] × [−1.45, 1.45] × [−0.5, 0.5]. Lipschitz 1: the gradient is a convex
/// combination of two unit-length SDF gradients.
pub fn genus2() -> ImplicitSurface {
    let bbox = Aabb::new(DVec3::new(-2.55, -1.45, -0.5), DVec3::new(2.55, 1.45, 0.5));
    ImplicitSurface::new(
        |p: DVec3| {
            let a = torus_sdf(p, 1.1).0;
            let b = torus_sdf(p, -1.1).0;
            a.min(b) - GENUS2_K * (-(a - b).abs() / GENUS2_K).exp().ln_1p()
        },
        bbox,
    )
    .with_gradient(|p: DVec3| {
        let (a, ga) = torus_sdf(p, 1.1);
        let (b, gb) = torus_sdf(p, -1.1);
        // Weight of a: e^(−a/k) / (e^(−a/k) + e^(−b/k)) = 1 / (1 + e^((a−b)/k)), stably.
        let x = (a - b) / GENUS2_K;
        let wa = if x > 0.0 {
            let e = (-x).exp();
            e / (1.0 + e)
        } else {
            1.0 / (1.0 + x.exp())
        };
        wa * ga + (1.0 - wa) * gb
    })
    .with_lipschitz(1.0)
}

/// `tanglecube`: x⁴ − 5x² + y⁴ − 5y² + z⁴ − 5z² + 11.8 (genus 5; the origin is outside).
/// Bbox [−2.4, 2.4]³; per-box bound from max |4u³ − 10u| per axis.
pub fn tanglecube() -> ImplicitSurface {
    let bbox = Aabb::new(DVec3::splat(-2.4), DVec3::splat(2.4));
    // max of |4u³ − 10u| over [lo, hi]: at the ends or at the critical points ±√(5/6).
    fn axis_bound(lo: f64, hi: f64) -> f64 {
        let d = |u: f64| (4.0 * u * u * u - 10.0 * u).abs();
        let c = (5.0f64 / 6.0).sqrt();
        let mut m = d(lo).max(d(hi));
        for u in [c, -c] {
            if u > lo && u < hi {
                m = m.max(d(u));
            }
        }
        m
    }
    let bound = |b: &Aabb| {
        DVec3::new(
            axis_bound(b.min.x, b.max.x),
            axis_bound(b.min.y, b.max.y),
            axis_bound(b.min.z, b.max.z),
        )
        .length()
    };
    ImplicitSurface::new(
        |p: DVec3| {
            let (x2, y2, z2) = (p.x * p.x, p.y * p.y, p.z * p.z);
            x2 * x2 - 5.0 * x2 + y2 * y2 - 5.0 * y2 + z2 * z2 - 5.0 * z2 + 11.8
        },
        bbox,
    )
    .with_gradient(|p: DVec3| {
        let d = |u: f64| 4.0 * u * u * u - 10.0 * u;
        DVec3::new(d(p.x), d(p.y), d(p.z))
    })
    .with_lipschitz(bound(&bbox))
    .with_local_lipschitz(bound)
}
