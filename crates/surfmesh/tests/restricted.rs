//! Properties of the restricted Delaunay triangulation itself: every surface
//! Delaunay ball is centered on the surface, passes through its facet's three
//! vertices and holds no sample point — also where many tets are near-flat
//! (all samples on spheres, mirrored so that many are nearly cocircular).

use glam::DVec3;
use oracle::implicit::ImplicitSurface;
use oracle::{Aabb, Surface};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use surfmesh::RestrictedDelaunay;

mod common;
use common::DefaultsOnly;

fn two_spheres() -> ImplicitSurface {
    let f = |p: DVec3| (p.length() - 1.0).min((p - DVec3::new(3.0, 0.0, 0.0)).length() - 1.0);
    ImplicitSurface::new(
        f,
        Aabb::new(DVec3::new(-1.5, -1.5, -1.5), DVec3::new(4.5, 1.5, 1.5)),
    )
    .with_lipschitz(1.0)
}

#[test]
fn surface_delaunay_balls_are_empty_and_circumscribe_their_facet() {
    let s = two_spheres();
    let mut rng = Pcg64::seed_from_u64(7);
    let mut rd = RestrictedDelaunay::new(&s);
    let mut points = Vec::new();
    // Latitude rings (many exactly cocircular points: near-flat tets with
    // ill-conditioned circumcenters) plus random directions.
    let mut dirs = Vec::new();
    for i in 1..12 {
        let theta = std::f64::consts::PI * i as f64 / 12.0;
        for j in 0..24 {
            let phi = std::f64::consts::TAU * j as f64 / 24.0;
            dirs.push(DVec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ));
        }
    }
    for _ in 0..200 {
        dirs.push(
            DVec3::new(
                rng.gen::<f64>() - 0.5,
                rng.gen::<f64>() - 0.5,
                rng.gen::<f64>() - 0.5,
            )
            .normalize(),
        );
    }
    for d in dirs {
        // The same direction on both spheres: mirrored, nearly cocircular sets.
        for c in [DVec3::ZERO, DVec3::new(3.0, 0.0, 0.0)] {
            let p = c + d;
            rd.insert(p, None).expect("finite point");
            points.push(p);
        }
    }
    assert!(rd.num_restricted_facets() > 500);
    rd.triangulation()
        .validate()
        .expect("valid Delaunay triangulation");
    let dt = rd.triangulation();
    for (_, f) in rd.facets() {
        let corners = f.vertices.map(|v| dt.point(v));
        for ball in &f.balls {
            let r = ball.radius();
            let (q, _) = s.closest_point(ball.center);
            assert!(
                (q - ball.center).length() < 1e-9,
                "ball center off the surface"
            );
            for c in corners {
                let d = (c - ball.center).length();
                assert!(
                    (d - r).abs() <= 1e-9 * r.max(1.0),
                    "facet vertex at {d}, radius {r}"
                );
            }
            for p in &points {
                let d = (*p - ball.center).length();
                assert!(
                    d >= r * (1.0 - 1e-6),
                    "sample {p} inside a surface Delaunay ball: {d} < {r}"
                );
            }
        }
    }
}

/// Skipping facets whose dual edge lies in two surface-free balls (one
/// clearance query per tet) must give exactly the restricted facets that
/// testing every dual edge gives, on a sample that puts many tets near the
/// surface: surface points and, one in ten, points off the surface.
fn check_clearance_culling<S: Surface>(surface: &S) {
    // The same surface without the clearance shortcut (the trait's default).
    let without = DefaultsOnly(surface);
    let mut rng = Pcg64::seed_from_u64(11);
    let mut a = RestrictedDelaunay::new(surface);
    let mut b = RestrictedDelaunay::new(&without);
    let bb = surface.bbox();
    let mut clear = 0;
    for i in 0..3000 {
        let x = DVec3::new(
            rng.gen_range(bb.min.x..bb.max.x),
            rng.gen_range(bb.min.y..bb.max.y),
            rng.gen_range(bb.min.z..bb.max.z),
        );
        let p = if i % 10 == 0 {
            x
        } else {
            surface.closest_point(x).0
        };
        a.insert(p, None).expect("finite point");
        b.insert(p, None).expect("finite point");
        clear += (surface.clearance(x) > 0.0) as usize;
    }
    assert!(
        clear > 300,
        "the surface hardly reports clearances: {clear}"
    );
    let (ka, kb) = (facet_keys(&a), facet_keys(&b));
    assert!(ka.len() > 1000, "{}", ka.len());
    assert_eq!(ka, kb);
}

#[test]
fn clearance_culling_keeps_every_restricted_facet() {
    let torus = oracle::implicit::builtin::torus();
    check_clearance_culling(&torus);
    // The same torus as a triangle mesh (its own remesh): the grid clearance.
    let params =
        surfmesh::MeshingParams::new(surfmesh::DelSmSurf1Params::default().with_uniform_size(0.05));
    let (mesh, _) = surfmesh::mesh_surface(&torus, &params, &mut |_| {}).expect("meshing");
    let mesh_torus = oracle::MeshSurface::new(mesh).expect("a clean mesh");
    check_clearance_culling(&mesh_torus);
}

/// The restricted facets as sorted vertex triples with their ball counts.
fn facet_keys<S: Surface + ?Sized>(rd: &RestrictedDelaunay<'_, S>) -> Vec<([u32; 3], usize)> {
    let mut v: Vec<([u32; 3], usize)> = rd
        .facets()
        .map(|(_, f)| {
            let mut k = f.vertices.map(|v| v.0);
            k.sort_unstable();
            (k, f.balls.len())
        })
        .collect();
    v.sort_unstable();
    v
}
