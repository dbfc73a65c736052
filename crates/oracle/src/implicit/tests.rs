use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::builtin;
use super::sdf::Sdf;
use super::*;
use crate::surface::{Aabb, CrossingKind, Surface};

fn rng() -> Pcg64 {
    Pcg64::seed_from_u64(7)
}

fn rand_point(r: &mut Pcg64, b: &Aabb) -> DVec3 {
    DVec3::new(
        r.gen_range(b.min.x..b.max.x),
        r.gen_range(b.min.y..b.max.y),
        r.gen_range(b.min.z..b.max.z),
    )
}

fn crossings(s: &ImplicitSurface, a: DVec3, b: DVec3) -> Vec<Crossing> {
    let mut out = Vec::new();
    s.segment_crossings(a, b, &mut out);
    out
}

/// Reference crossings by dense sampling and bisection.
fn brute_force(s: &ImplicitSurface, a: DVec3, b: DVec3, n: usize) -> Vec<f64> {
    let g = |t: f64| s.value(a + t * (b - a));
    let mut ts = Vec::new();
    let mut t0 = 0.0;
    let mut f0 = g(0.0);
    for i in 1..=n {
        let t1 = i as f64 / n as f64;
        let f1 = g(t1);
        if (f0 < 0.0) != (f1 < 0.0) {
            let (mut lo, mut hi, flo) = (t0, t1, f0);
            for _ in 0..80 {
                let m = 0.5 * (lo + hi);
                if (g(m) < 0.0) == (flo < 0.0) {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            ts.push(0.5 * (lo + hi));
        }
        t0 = t1;
        f0 = f1;
    }
    ts
}

/// Where the segment `a + t (b − a)`, `t ∈ [0, 1]`, meets the sphere of radius `radius`
/// about the origin, in increasing t, or `None` when the line is within `tangent_tol`
/// (on the discriminant) of touching it.
fn segment_sphere_params(a: DVec3, b: DVec3, radius: f64, tangent_tol: f64) -> Option<Vec<f64>> {
    let d = b - a;
    // |a + t d|² = radius².
    let (qa, qb, qc) = (d.dot(d), 2.0 * a.dot(d), a.dot(a) - radius * radius);
    let disc = qb * qb - 4.0 * qa * qc;
    if disc.abs() < tangent_tol {
        return None;
    }
    let mut ts = Vec::new();
    if disc > 0.0 {
        for t in [
            (-qb - disc.sqrt()) / (2.0 * qa),
            (-qb + disc.sqrt()) / (2.0 * qa),
        ] {
            if (0.0..=1.0).contains(&t) {
                ts.push(t);
            }
        }
    }
    Some(ts)
}

#[test]
fn sphere_segments_match_analytic() {
    let s = builtin::sphere();
    let mut r = rng();
    let b = s.bbox().expanded(0.5);
    let mut checked = 0;
    for _ in 0..400 {
        let (a, e) = (rand_point(&mut r, &b), rand_point(&mut r, &b));
        let d = e - a;
        let Some(expect) = segment_sphere_params(a, e, 1.0, 1e-6) else {
            continue; // near-tangent lines are tested separately
        };
        let got = crossings(&s, a, e);
        assert_eq!(
            got.len(),
            expect.len(),
            "segment {a} {e}: {got:?} vs {expect:?}"
        );
        for (c, t) in got.iter().zip(&expect) {
            assert!((c.t - t).abs() * d.length() < 1e-10, "{} vs {t}", c.t);
            assert!((c.point.length() - 1.0).abs() < 1e-10);
            assert!((c.normal - c.point).length() < 1e-9);
            assert_eq!(c.kind, CrossingKind::Transversal);
        }
        checked += expect.len();
    }
    assert!(checked > 200, "{checked}");
}

/// A thin spherical shell (radii 0.5 and 0.51) as an exact SDF: its Lipschitz bound 1
/// equals the slope along radial lines, so the root finder splits radial segments at the
/// ends of the core between its margins, which are exactly the roots (f = 0 at a split
/// point). Every crossing of the two close spheres must be found once, radial or along
/// chords.
#[test]
fn thin_shell_crossings_are_all_found() {
    let (r_in, r_out) = (0.5, 0.51);
    let s = Sdf::sphere(r_out)
        .difference(Sdf::sphere(r_in))
        .into_surface();
    let mut r = rng();
    // Radial segments from the center: exactly the two spheres.
    for _ in 0..100 {
        let dir = DVec3::new(
            r.gen_range(-1.0..1.0),
            r.gen_range(-1.0..1.0),
            r.gen_range(-1.0..1.0),
        )
        .normalize();
        let got = crossings(&s, DVec3::ZERO, dir);
        assert_eq!(got.len(), 2, "radial {dir}: {got:?}");
        assert!((got[0].point.length() - r_in).abs() < 1e-10, "{got:?}");
        assert!((got[1].point.length() - r_out).abs() < 1e-10, "{got:?}");
        assert!(got.iter().all(|c| c.kind == CrossingKind::Transversal));
    }
    // Random chords: the analytic crossings of both spheres.
    let b = Aabb::new(DVec3::splat(-0.7), DVec3::splat(0.7));
    let mut checked = 0;
    'segments: for _ in 0..400 {
        let (a, e) = (rand_point(&mut r, &b), rand_point(&mut r, &b));
        let d = e - a;
        let mut expect = Vec::new();
        for radius in [r_in, r_out] {
            let Some(ts) = segment_sphere_params(a, e, radius, 1e-4) else {
                continue 'segments; // near-tangent chords are not this test's subject
            };
            expect.extend(ts);
        }
        expect.sort_by(f64::total_cmp);
        let got = crossings(&s, a, e);
        assert_eq!(
            got.len(),
            expect.len(),
            "chord {a} {e}: {got:?} vs {expect:?}"
        );
        for (c, t) in got.iter().zip(&expect) {
            assert!((c.t - t).abs() * d.length() < 1e-9, "{} vs {t}", c.t);
        }
        checked += expect.len();
    }
    assert!(checked > 100, "{checked}");
}

/// `clearance(p)` never exceeds the distance from p to the surface (exact for the
/// sphere and the torus), and is not trivially small.
#[test]
fn clearance_is_a_surface_free_radius() {
    // Each surface with its exact distance function.
    type Case = (ImplicitSurface, fn(DVec3) -> f64);
    let cases: [Case; 2] = [
        (builtin::sphere(), |p: DVec3| (p.length() - 1.0).abs()),
        (builtin::torus(), |p: DVec3| {
            let rho = (p.x * p.x + p.y * p.y).sqrt();
            (((rho - builtin::TORUS_MAJOR).powi(2) + p.z * p.z).sqrt() - builtin::TORUS_MINOR).abs()
        }),
    ];
    let mut r = rng();
    for (s, dist) in cases {
        let b = s.bbox().expanded(0.5);
        let (mut sum_ratio, mut n) = (0.0, 0);
        for _ in 0..2000 {
            let p = rand_point(&mut r, &b);
            let c = s.clearance(p);
            let d = dist(p);
            assert!(c >= 0.0 && c <= d * (1.0 + 1e-12) + 1e-12, "{p}: {c} > {d}");
            if d > 0.0 {
                sum_ratio += c / d;
                n += 1;
            }
        }
        assert!(sum_ratio / n as f64 > 0.2, "{}", sum_ratio / n as f64);
    }
}

/// A segment from a point 1e13 away (a flat tet's circumcenter) into the sphere: the
/// crossing must still lie on the surface to the usual precision.
#[test]
fn crossings_of_a_segment_from_far_away_are_on_the_surface() {
    let s = builtin::sphere();
    let a = DVec3::new(-5531573647949.037, 3784760917017.757, 8006225016768.134);
    let b = DVec3::new(-0.6111728662888921, 0.413008536984258, 0.6751975088004464);
    let got = crossings(&s, a, b);
    assert_eq!(got.len(), 1, "{got:?}");
    assert!((got[0].point.length() - 1.0).abs() < 1e-10, "{:?}", got[0]);
    assert!((0.0..=1.0).contains(&got[0].t));
}

#[test]
fn torus_axis_and_tube_crossings() {
    let s = builtin::torus();
    let got = crossings(&s, DVec3::new(-2.0, 0.0, 0.0), DVec3::new(2.0, 0.0, 0.0));
    let xs: Vec<f64> = got.iter().map(|c| c.point.x).collect();
    let expect = [-1.35, -0.65, 0.65, 1.35];
    assert_eq!(xs.len(), 4, "{got:?}");
    for (x, e) in xs.iter().zip(expect) {
        assert!((x - e).abs() < 1e-10, "{x} vs {e}");
    }
    // Through the tube: both crossings inside one short segment.
    let got = crossings(&s, DVec3::new(0.6, 0.0, 0.01), DVec3::new(1.4, 0.0, -0.01));
    assert_eq!(got.len(), 2, "{got:?}");
    assert!(got[0].t < got[1].t);
    for c in &got {
        assert!(s.value(c.point).abs() < 1e-10);
        assert_eq!(c.kind, CrossingKind::Transversal);
    }
    // Outward normals: at x ≈ 0.65 it points to −x, at 1.35 to +x.
    assert!(got[0].normal.x < -0.99 && got[1].normal.x > 0.99);
}

#[test]
fn torus_and_genus2_random_segments_match_brute_force() {
    for (s, n) in [(builtin::torus(), 60), (builtin::genus2(), 60)] {
        let mut r = rng();
        let b = s.bbox();
        let mut total = 0;
        for _ in 0..n {
            let (a, e) = (rand_point(&mut r, &b), rand_point(&mut r, &b));
            let reference = brute_force(&s, a, e, 20_000);
            let got = crossings(&s, a, e);
            let got_t: Vec<f64> = got.iter().map(|c| c.t).collect();
            assert_eq!(
                got_t.len(),
                reference.len(),
                "{a} {e}: {got_t:?} vs {reference:?}"
            );
            for (x, y) in got_t.iter().zip(&reference) {
                assert!((x - y).abs() < 1e-9, "{x} vs {y}");
            }
            for c in &got {
                assert!(s.value(c.point).abs() < 1e-9);
                assert!((c.normal.length() - 1.0).abs() < 1e-12);
            }
            total += got.len();
        }
        assert!(total > 20, "{total}");
    }
}

#[test]
fn tangential_contacts() {
    let s = builtin::sphere();
    // Tangent to the sphere at (0, 0, 1), asymmetric so no sample lands on the contact.
    let got = crossings(&s, DVec3::new(-0.7, 0.0, 1.0), DVec3::new(1.3, 0.0, 1.0));
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!(got[0].kind, CrossingKind::Tangential);
    assert!((got[0].point - DVec3::Z).length() < 1e-6, "{:?}", got[0]);
    assert!((got[0].normal - DVec3::Z).length() < 1e-6);
    // Symmetric: the midpoint sample is exactly on the contact.
    let got = crossings(&s, DVec3::new(-1.0, 0.0, 1.0), DVec3::new(1.0, 0.0, 1.0));
    assert_eq!(got.len(), 1);
    assert_eq!(got[0].kind, CrossingKind::Tangential);
    // Slightly above: nothing; slightly below: two close transversal crossings.
    assert!(crossings(
        &s,
        DVec3::new(-0.7, 0.0, 1.0 + 1e-6),
        DVec3::new(1.3, 0.0, 1.0 + 1e-6)
    )
    .is_empty());
    let got = crossings(
        &s,
        DVec3::new(-0.7, 0.0, 1.0 - 1e-6),
        DVec3::new(1.3, 0.0, 1.0 - 1e-6),
    );
    assert_eq!(got.len(), 2, "{got:?}");
    assert!(got.iter().all(|c| c.kind == CrossingKind::Transversal));
    assert!((got[0].point.x + (2e-6f64 - 1e-12).sqrt()).abs() < 1e-9);
    // Torus: a line over the top of the tube touches it at (1, 0, 0.35).
    let t = builtin::torus();
    let got = crossings(&t, DVec3::new(0.3, 0.0, 0.35), DVec3::new(1.9, 0.0, 0.35));
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!(got[0].kind, CrossingKind::Tangential);
    assert!((got[0].point - DVec3::new(1.0, 0.0, 0.35)).length() < 1e-6);
}

#[test]
fn rays_from_inside() {
    let s = builtin::sphere();
    let mut r = rng();
    let mut out = Vec::new();
    for _ in 0..200 {
        let o = rand_point(&mut r, &Aabb::new(DVec3::splat(-0.55), DVec3::splat(0.55)));
        let d = rand_point(&mut r, &Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0))) * 3.0;
        s.ray_crossings(o, d, &mut out);
        assert_eq!(out.len(), 1, "{o} {d}: {out:?}");
        let c = out[0];
        assert!((c.point.length() - 1.0).abs() < 1e-10);
        assert!((o + c.t * d - c.point).length() < 1e-12);
        assert!(c.t > 0.0);
    }
    // From inside the torus tube along −x: leaves the tube, crosses the hole, the other tube.
    let t = builtin::torus();
    t.ray_crossings(
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(-2.0, 0.0, 0.0),
        &mut out,
    );
    let ts: Vec<f64> = out.iter().map(|c| c.t).collect();
    let expect = [0.35 / 2.0, 1.65 / 2.0, 2.35 / 2.0];
    assert_eq!(ts.len(), 3, "{out:?}");
    for (a, b) in ts.iter().zip(expect) {
        assert!((a - b).abs() < 1e-10);
    }
    // A ray that misses the bbox.
    s.ray_crossings(DVec3::new(5.0, 5.0, 5.0), DVec3::X, &mut out);
    assert!(out.is_empty());
}

#[test]
fn estimated_lipschitz_finds_the_same_crossings() {
    // The sphere again, without gradient or bound.
    let plain = ImplicitSurface::new(
        |p: DVec3| p.length_squared() - 1.0,
        builtin::sphere().bbox(),
    );
    let exact = builtin::sphere();
    let mut r = rng();
    let b = exact.bbox();
    for _ in 0..100 {
        let (a, e) = (rand_point(&mut r, &b), rand_point(&mut r, &b));
        let x = crossings(&plain, a, e);
        let y = crossings(&exact, a, e);
        assert_eq!(x.len(), y.len());
        for (c, d) in x.iter().zip(&y) {
            assert!((c.t - d.t).abs() < 1e-10);
            assert!((c.normal - d.normal).length() < 1e-6);
        }
    }
}

#[test]
fn batch_equals_sequential() {
    let s = builtin::genus2();
    let mut r = rng();
    let b = s.bbox();
    let segs: Vec<(DVec3, DVec3)> = (0..200)
        .map(|_| (rand_point(&mut r, &b), rand_point(&mut r, &b)))
        .collect();
    let mut batch = Vec::new();
    s.segment_crossings_batch(&segs, &mut batch);
    assert_eq!(batch.len(), segs.len());
    for (i, &(a, e)) in segs.iter().enumerate() {
        assert_eq!(batch[i], crossings(&s, a, e));
    }
}

#[test]
fn closest_points() {
    let s = builtin::sphere();
    let mut r = rng();
    for _ in 0..100 {
        let p = rand_point(&mut r, &s.bbox());
        let (q, n) = s.closest_point(p);
        assert!((q - p.normalize()).length() < 1e-10, "{p} -> {q}");
        assert!((n - q).length() < 1e-9);
    }
    // The center has no gradient: any point on the sphere will do.
    let (q, _) = s.closest_point(DVec3::ZERO);
    assert!((q.length() - 1.0).abs() < 1e-10, "{q}");
    let t = builtin::torus();
    for _ in 0..100 {
        let p = rand_point(&mut r, &t.bbox());
        let rho = DVec3::new(p.x, p.y, 0.0);
        if rho.length() < 0.1 {
            continue;
        }
        let core = rho.normalize();
        let expect = core + (p - core).normalize() * 0.35;
        let (q, n) = t.closest_point(p);
        assert!(
            (q - expect).length() < 1e-9,
            "{p} -> {q}, expected {expect}"
        );
        assert!((n - (p - core).normalize()).length() < 1e-6 || (p - core).length() < 1e-3);
    }
    let g = builtin::genus2();
    for _ in 0..50 {
        let p = rand_point(&mut r, &g.bbox());
        let (q, n) = g.closest_point(p);
        assert!(g.value(q).abs() < 1e-10, "{p} -> {q}: {}", g.value(q));
        assert!((n.length() - 1.0).abs() < 1e-9);
    }
}

fn assert_on_surface(s: &ImplicitSurface, seeds: &[DVec3]) {
    for &p in seeds {
        assert!(
            s.value(p).abs() < 1e-9 * s.gradient(p).length().max(1.0),
            "{p}: {}",
            s.value(p)
        );
    }
}

#[test]
fn seeds_on_every_component() {
    let spheres = builtin::three_spheres();
    let s = spheres.into_surface();
    let seeds = s.seed_points();
    assert_on_surface(&s, &seeds);
    assert_eq!(seeds.len(), 3, "{seeds:?}");
    let centers = [
        DVec3::new(-1.6, 0.0, 0.0),
        DVec3::ZERO,
        DVec3::new(1.4, 0.3, 0.2),
    ];
    let radii = [0.5, 0.7, 0.3];
    for (c, r) in centers.iter().zip(radii) {
        assert!(
            seeds.iter().any(|p| ((*p - *c).length() - r).abs() < 1e-9),
            "no seed on the sphere at {c}: {seeds:?}"
        );
    }
    for (surface, name) in [
        (builtin::sphere(), "sphere"),
        (builtin::torus(), "torus"),
        (builtin::genus2(), "genus2"),
        (builtin::tanglecube(), "tanglecube"),
    ] {
        let seeds = surface.seed_points();
        assert_on_surface(&surface, &seeds);
        assert_eq!(seeds.len(), 1, "{name}: {seeds:?}");
    }
}

#[test]
fn seeds_find_a_component_smaller_than_a_cell() {
    // A sphere of radius 0.05 in a grid of 0.25 cells, centred in a cell: no grid node is
    // inside, so only the refinement of undecided cells can find it.
    let big = Sdf::sphere(0.5).translate(DVec3::new(-1.0, 0.0, 0.0));
    let tiny = Sdf::sphere(0.05).translate(DVec3::new(1.125, 0.125, 0.125));
    let s = ImplicitSurface::new(
        move |p| big.eval(p).min(tiny.eval(p)),
        Aabb::new(DVec3::splat(-2.0), DVec3::splat(2.0)),
    )
    .with_lipschitz(1.0)
    .with_params(ImplicitParams::default().with_seed_resolution(16));
    let seeds = s.seed_points();
    assert_on_surface(&s, &seeds);
    assert_eq!(seeds.len(), 2, "{seeds:?}");
    assert!(seeds
        .iter()
        .any(|p| (*p - DVec3::new(1.125, 0.125, 0.125)).length() < 0.051));
    // Without refinement it is missed (the test can fail).
    let coarse = s.seed_points_with(16, 0);
    assert_eq!(coarse.len(), 1);
}

#[test]
fn expressions_match_builtins() {
    let b = builtin::sphere().bbox();
    let e = ImplicitSurface::from_expression("x^2 + y^2 + z^2 - 1", b).unwrap();
    let t = ImplicitSurface::from_expression(
        "x^4 - 5*x^2 + y^4 - 5*y^2 + z^4 - 5*z^2 + 11.8",
        builtin::tanglecube().bbox(),
    )
    .unwrap();
    let mut r = rng();
    for (expr, native) in [(&e, builtin::sphere()), (&t, builtin::tanglecube())] {
        for _ in 0..200 {
            let p = rand_point(&mut r, &native.bbox());
            let (x, y) = (expr.value(p), native.value(p));
            assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{x} vs {y}");
        }
        for _ in 0..30 {
            let (a, c) = (
                rand_point(&mut r, &native.bbox()),
                rand_point(&mut r, &native.bbox()),
            );
            let x = crossings(expr, a, c);
            let y = crossings(&native, a, c);
            assert_eq!(x.len(), y.len(), "{a} {c}");
            for (u, v) in x.iter().zip(&y) {
                assert!((u.t - v.t).abs() < 1e-9);
                assert!((u.normal - v.normal).length() < 1e-5);
            }
        }
    }
    assert_eq!(t.seed_points().len(), 1);
    assert!(ImplicitSurface::from_expression("x^2 + y^2 + (z - 1", b).is_err());
}

#[test]
fn named_surfaces_work() {
    for &name in builtin::NAMES {
        let s = builtin::by_name(name).unwrap_or_else(|| panic!("{name}"));
        let seeds = s.seed_points();
        assert!(!seeds.is_empty(), "{name}");
        assert_on_surface(&s, &seeds);
        let expected = if name == "three-spheres" { 3 } else { 1 };
        assert_eq!(seeds.len(), expected, "{name}");
        // A ray from the seed along its outward normal, started just inside, exits once there.
        let n = s.normal(seeds[0]);
        let diag = s.bbox().diagonal();
        let mut out = Vec::new();
        s.segment_crossings(
            seeds[0] - n * 1e-3 * diag,
            seeds[0] + n * 1e-3 * diag,
            &mut out,
        );
        assert_eq!(out.len(), 1, "{name}: {out:?}");
        assert!((out[0].point - seeds[0]).length() < 1e-9 * diag, "{name}");
        let (q, _) = s.closest_point(seeds[0] + n * 1e-2 * diag);
        assert!(
            (q - seeds[0]).length() < 1e-6 * diag,
            "{name}: {q} vs {}",
            seeds[0]
        );
    }
    assert!(builtin::by_name("nope").is_none());
    assert_eq!(builtin::exact_lfs("torus"), Some(0.35));
}

#[test]
fn lipschitz_bounds_of_builtins_hold() {
    // Sampled |∇f| never exceeds the declared local bound of a small box around the sample.
    let mut r = rng();
    for s in [
        builtin::sphere(),
        builtin::torus(),
        builtin::genus2(),
        builtin::tanglecube(),
    ] {
        let b = s.bbox();
        let global = s.lipschitz().unwrap();
        for _ in 0..2000 {
            let p = rand_point(&mut r, &b);
            let g = s.gradient(p).length();
            let local =
                s.lipschitz_bound(&Aabb::new(p - DVec3::splat(1e-3), p + DVec3::splat(1e-3)));
            assert!(
                g <= local * (1.0 + 1e-9) && g <= global * (1.0 + 1e-9),
                "{p}: {g} > {local}"
            );
        }
    }
}

#[test]
fn an_undefined_region_counts_as_outside_and_hides_no_crossing_beside_it() {
    // sqrt(r² − 1/4) − 1/2: NaN for r < 1/2, negative up to r = √2/2, positive beyond. The
    // solid { f < 0 } is the shell between the two radii: a line through the center meets
    // the outer sphere (a zero) and the inner one (the jump to NaN, which counts as outside)
    // twice each. Intervals with one NaN end used to be culled, and the line met nothing.
    let s = ImplicitSurface::from_expression(
        "sqrt(x^2+y^2+z^2-0.25)-0.5",
        Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0)),
    )
    .unwrap();
    let (a, b) = (DVec3::new(-1.0, 0.01, 0.02), DVec3::new(1.0, 0.01, 0.02));
    let mut out = Vec::new();
    s.segment_crossings(a, b, &mut out);
    let radii: Vec<f64> = out.iter().map(|c| c.point.length()).collect();
    assert_eq!(radii.len(), 4, "{radii:?}");
    let outer = 0.5f64.sqrt();
    for (r, want) in radii.iter().zip([outer, 0.5, 0.5, outer]) {
        assert!((r - want).abs() < 1e-3, "{radii:?}");
    }
    // A line inside the undefined core meets nothing.
    s.segment_crossings(
        DVec3::new(-0.4, 0.0, 0.0),
        DVec3::new(0.4, 0.0, 0.0),
        &mut out,
    );
    assert!(out.is_empty(), "{out:?}");
}

#[test]
fn components_a_cell_and_a_half_apart_get_a_seed_each() {
    // Two spheres of radius 0.1 whose gap is 1.4 cells of a 16-cell grid: cells of the two
    // meet across faces that may hold surface, but the surface crosses none of them.
    let cell = 2.0 / 16.0;
    let gap = 1.4 * cell;
    let c = 0.1 + 0.5 * gap;
    let s = ImplicitSurface::new(
        move |p: DVec3| {
            let a = (p - DVec3::new(-c, 0.013, 0.021)).length() - 0.1;
            let b = (p - DVec3::new(c, 0.013, 0.021)).length() - 0.1;
            a.min(b)
        },
        Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0)),
    )
    .with_params(ImplicitParams::default().with_seed_resolution(16));
    let seeds = s.seed_points();
    assert_on_surface(&s, &seeds);
    assert!(
        seeds.iter().any(|p| p.x < 0.0) && seeds.iter().any(|p| p.x > 0.0),
        "{seeds:?}"
    );
}

#[test]
fn a_plateau_of_zeros_is_outside_and_no_surface() {
    // min(0, r² − 1/2): negative in the ball of radius √2/2, exactly 0 outside it. Zero
    // counts as outside, so the surface is the sphere; the plateau used to give tangential
    // "crossings" wherever a query ran through it, and refinement filled it with vertices.
    let s = ImplicitSurface::from_expression(
        "min(0, x^2+y^2+z^2-0.5)",
        Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0)),
    )
    .unwrap();
    let mut out = Vec::new();
    s.segment_crossings(
        DVec3::new(-1.0, 0.01, 0.02),
        DVec3::new(1.0, 0.01, 0.02),
        &mut out,
    );
    assert_eq!(out.len(), 2, "{out:?}");
    for c in &out {
        assert_eq!(c.kind, CrossingKind::Transversal);
        assert!((c.point.length() - 0.5f64.sqrt()).abs() < 1e-6, "{c:?}");
    }
    s.segment_crossings(
        DVec3::new(0.8, -0.9, 0.3),
        DVec3::new(0.85, 0.9, -0.2),
        &mut out,
    );
    assert!(out.is_empty(), "{out:?}");
}

/// `(x²+y²+z²−1)³` is flat at the sphere (a triple zero): the Lipschitz test cannot cull the
/// pieces of a segment next to a crossing, and splitting them to the minimum interval took
/// thousands of evaluations per segment. The expression's interval ranges cull them: the
/// crossings are the sphere's, one per side, at a cost near a plain sphere's.
#[test]
fn a_triple_zero_costs_few_evaluations_by_interval_ranges() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;
    let bbox = Aabb::new(DVec3::splat(-1.3), DVec3::splat(1.3));
    let count = |src: &str| {
        let e = Expr::parse(src).unwrap();
        let calls = Arc::new(AtomicUsize::new(0));
        let (c, ranges) = (calls.clone(), e.clone());
        let s = ImplicitSurface::new(
            move |p| {
                c.fetch_add(1, Ordering::Relaxed);
                e.eval(p)
            },
            bbox,
        );
        (s, ranges, calls)
    };
    let mut totals = Vec::new();
    for with_range in [false, true] {
        let (s, ranges, calls) = count("(x^2+y^2+z^2-1)^3");
        let s = if with_range {
            s.with_range(move |b| ranges.range(b))
        } else {
            s
        };
        let _ = s.lipschitz_bound(&bbox); // the estimate's grid, not counted below
        calls.store(0, Ordering::Relaxed);
        let mut r = rng();
        let mut out = Vec::new();
        for _ in 0..50 {
            let dir = DVec3::new(
                r.gen_range(-1.0..1.0),
                r.gen_range(-1.0..1.0),
                r.gen_range(-1.0..1.0),
            )
            .normalize();
            let a = DVec3::new(r.gen_range(-0.3..0.3), r.gen_range(-0.3..0.3), 0.0);
            s.segment_crossings(a - 1.5 * dir, a + 1.5 * dir, &mut out);
            let on_sphere: Vec<&Crossing> = out
                .iter()
                .filter(|c| c.kind == CrossingKind::Transversal)
                .collect();
            assert_eq!(on_sphere.len(), 2, "{out:?}");
            assert!(on_sphere
                .iter()
                .all(|c| (c.point.length() - 1.0).abs() < 1e-6));
        }
        totals.push(calls.load(Ordering::Relaxed));
    }
    // Measured: 99841 evaluations over the 50 segments without ranges, 7881 with.
    assert!(totals[1] * 5 < totals[0], "{totals:?}");
}
