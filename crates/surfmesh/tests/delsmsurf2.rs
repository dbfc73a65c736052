//! DelSmSurf2 end to end: topology without lfs on surfaces where a size-driven sampler
//! easily goes wrong, mesh surfaces, λ sweep. (One constructed violation per
//! subroutine: the unit tests of `delsmsurf2`.)

use glam::DVec3;
use oracle::implicit::{builtin, sdf::Sdf};
use oracle::{MeshSurface, Surface, TriMesh};
use surfmesh::{mesh_surface, DelSmSurf2Params, MeshingError, MeshingParams, Report};

mod common;
use common::DefaultsOnly;

fn params(lambda: f64, seed: u64) -> MeshingParams {
    MeshingParams::new(DelSmSurf2Params::default().with_lambda(lambda))
        .with_seed(seed)
        .with_max_vertices(20_000)
}

fn mesh(s: &dyn Surface, p: &MeshingParams) -> (TriMesh, Report) {
    mesh_surface(s, p, &mut |_| {}).expect("DelSmSurf2 runs")
}

/// Closed, manifold, the expected genus and components, every seed.
fn check_topology(name: &str, s: &dyn Surface, lambda: f64, genus: i64, components: usize) {
    for seed in [0, 1, 2] {
        let (m, r) = mesh(s, &params(lambda, seed));
        eprintln!(
            "{name} seed {seed}: {} vertices, {:.2}s, {:?}",
            r.vertices, r.seconds, r.insertions
        );
        assert!(r.complete, "{name} seed {seed}: {:?}", r.stop_reason);
        assert!(r.closed && r.manifold, "{name} seed {seed}: {r:?}");
        assert!(
            m.validate().is_ok(),
            "{name} seed {seed}: {:?}",
            m.validate()
        );
        assert_eq!(r.components, components, "{name} seed {seed}");
        assert_eq!(r.genus, Some(genus), "{name} seed {seed}");
        assert_eq!(
            r.insertions.get("seed"),
            r.insertions.get("seed_removed"),
            "{name}: every seed is deleted"
        );
        // Every output vertex is on the surface.
        let tol = 1e-6 * s.bbox().diagonal();
        for &p in &m.positions {
            assert!(
                s.closest_point(p).0.distance(p) < tol,
                "{name}: vertex {p} off the surface"
            );
        }
    }
}

#[test]
fn thin_torus_has_genus_one() {
    check_topology(
        "thin torus",
        &Sdf::torus(1.0, 0.05).into_surface(),
        1.5,
        1,
        1,
    );
}

#[test]
fn two_spheres_002_apart_stay_two() {
    let s = Sdf::sphere(0.5)
        .translate(DVec3::new(-0.51, 0.0, 0.0))
        .union(Sdf::sphere(0.5).translate(DVec3::new(0.51, 0.0, 0.0)))
        .into_surface();
    check_topology("two spheres", &s, 1.5, 0, 2);
}

#[test]
fn genus2_and_tanglecube() {
    check_topology("genus2", &builtin::genus2(), 1.5, 2, 1);
    check_topology("tanglecube", &builtin::tanglecube(), 1.5, 5, 1);
}

#[test]
fn long_thin_capsule_is_a_sphere() {
    let s =
        Sdf::capsule(DVec3::new(-1.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0), 0.04).into_surface();
    check_topology("capsule", &s, 1.5, 0, 1);
}

#[test]
fn lambda_sweep_bounds_the_angles_and_grows_the_mesh() {
    let s = builtin::genus2();
    let mut last = 0;
    for lambda in [1.0, 0.5, 0.3] {
        let (m, r) = mesh(&s, &params(lambda, 0));
        assert!(r.complete, "λ = {lambda}: {:?}", r.stop_reason);
        assert_eq!(r.genus, Some(2));
        let bound = (1.0 / (2.0 + 2.0 * lambda)).asin().to_degrees();
        assert!(
            r.min_angle_deg >= bound - 1e-9,
            "λ = {lambda}: min angle {} < {bound}",
            r.min_angle_deg
        );
        assert!(
            r.max_radius_edge <= 1.0 + lambda + 1e-9,
            "λ = {lambda}: {}",
            r.max_radius_edge
        );
        // Smooth: every edge's roughness (π − dihedral) is at most λ.
        let normals = m.face_normals();
        let mut edges: std::collections::HashMap<(u32, u32), Vec<usize>> = Default::default();
        for (f, t) in m.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                edges.entry((a.min(b), a.max(b))).or_default().push(f);
            }
        }
        for fs in edges.values() {
            let g = normals[fs[0]].angle_between(normals[fs[1]]);
            assert!(g <= lambda + 1e-6, "λ = {lambda}: roughness {g}");
        }
        assert!(
            r.vertices > last,
            "λ = {lambda}: {} vertices, not more than {last}",
            r.vertices
        );
        last = r.vertices;
    }
}

#[test]
fn a_surface_without_a_topology_oracle_is_refused_clearly() {
    let err = mesh_surface(
        &DefaultsOnly(&builtin::sphere()),
        &params(0.5, 0),
        &mut |_| {},
    )
    .unwrap_err();
    match err {
        MeshingError::Unsupported(msg) => assert!(msg.contains("TopologyOracle"), "{msg}"),
        e => panic!("unexpected error {e}"),
    }
}

#[test]
fn vertex_budget_stops_with_complete_false() {
    let (_, r) = mesh(
        &builtin::tanglecube(),
        &params(0.3, 0).with_max_vertices(60),
    );
    assert!(!r.complete);
    assert!(r.stop_reason.unwrap().contains("budget"));
}

fn mesh_input(name: &str) -> MeshSurface {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/meshes")
        .join(name);
    MeshSurface::new(meshio::read_mesh(&path).expect("mesh reads")).expect("mesh surface")
}

fn check_mesh_surface(name: &str, lambda: f64, min_size: f64) {
    let s = mesh_input(name);
    let want = s.report().topology.clone();
    let diag = s.bbox().diagonal();
    let p = params(lambda, 0).with_min_size(min_size * diag);
    let (m, r) = mesh(&s, &p);
    eprintln!(
        "{name}: {} vertices, {:.2}s, {:?} {:?}",
        r.vertices, r.seconds, r.insertions, r.stop_reason
    );
    assert!(r.closed && r.manifold, "{name}: {r:?}");
    assert!(m.validate().is_ok(), "{name}");
    assert_eq!(r.components, want.components, "{name}");
    assert_eq!(r.genus, want.genus, "{name}");
}

#[test]
fn spot_keeps_its_topology() {
    check_mesh_surface("spot.obj", 1.5, 4e-3);
}

/// rocker-arm has a sharp, narrow crevice (a 44° V-groove about 0.4% of the diagonal
/// deep) that no sample above the minimum size resolves: Topology's repairs there stop
/// at the floor, and the crowded sites they leave are coarsened away. The output must
/// still be a closed manifold of the input's genus, with the unfinished repairs reported.
#[test]
fn rocker_arm_keeps_its_topology() {
    let s = mesh_input("rocker-arm.obj");
    let want = s.report().topology.clone();
    assert_eq!((want.genus, want.components), (Some(1), 1));
    let diag = s.bbox().diagonal();
    let (m, r) = mesh(&s, &params(1.5, 0).with_min_size(4e-3 * diag));
    eprintln!(
        "rocker-arm: {} vertices, {:.2}s, {:?} {:?}",
        r.vertices, r.seconds, r.insertions, r.stop_reason
    );
    assert!(r.closed && r.manifold, "{r:?}");
    assert!(m.validate().is_ok());
    assert_eq!(r.components, 1);
    assert_eq!(r.genus, Some(1));
    if !r.complete {
        assert!(r.stop_reason.is_some());
    }
}

#[test]
fn fandisk_keeps_its_topology() {
    check_mesh_surface("fandisk.obj", 1.5, 1e-2);
}
