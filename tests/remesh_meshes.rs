//! End-to-end remeshing of the closed test meshes of ../shared/meshes:
//! the output must be a closed manifold with the input's genus and
//! component count, with a uniform size and with an lfs-relative size.

use std::path::PathBuf;
use std::sync::Arc;

use oracle::{MeshSurface, Surface};
use surfmesh::{mesh_surface, DelSmSurf1Params, MeshingParams};

fn shared_mesh(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/meshes")
        .join(name)
}

fn load(name: &str) -> MeshSurface {
    let mesh = meshio::read_mesh(&shared_mesh(name)).expect("test mesh loads");
    MeshSurface::new(mesh).expect("mesh surface builds")
}

fn check_remesh(name: &str, genus: i64, lfs_relative: bool) {
    let surface = load(name);
    let diag = surface.bbox().diagonal();
    let params = if lfs_relative {
        let lfs = oracle::PoleFeatureSize::build(
            &surface,
            &oracle::LfsParams::default().with_min_size(diag / 200.0),
        )
        .expect("lfs estimate builds");
        DelSmSurf1Params::default().with_lfs_size(0.5, Arc::new(lfs))
    } else {
        DelSmSurf1Params::default().with_uniform_size(diag / 40.0)
    };
    let params = MeshingParams::new(params.with_distance(diag / 500.0));
    let (mesh, report) = mesh_surface(&surface, &params, &mut |_| {}).expect("meshing runs");
    eprintln!(
        "{name} lfs={lfs_relative}: {} vertices in {:.2} s, min angle {:.2}",
        report.vertices, report.seconds, report.min_angle_deg
    );
    assert!(report.closed && report.manifold, "{name}: {report:?}");
    mesh.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(report.genus, Some(genus), "{name}: genus");
    assert_eq!(report.components, 1, "{name}: components");
}

#[test]
fn spot_uniform() {
    check_remesh("spot.obj", 0, false);
}

#[test]
fn spot_lfs() {
    check_remesh("spot.obj", 0, true);
}

#[test]
fn rocker_arm_uniform() {
    check_remesh("rocker-arm.obj", 1, false);
}

#[test]
fn rocker_arm_lfs() {
    check_remesh("rocker-arm.obj", 1, true);
}

#[test]
fn fandisk_uniform() {
    check_remesh("fandisk.obj", 0, false);
}

#[test]
fn fandisk_lfs() {
    check_remesh("fandisk.obj", 0, true);
}

#[test]
fn open_bunny_gives_a_manifold_with_boundary_when_allowed() {
    let surface = load("stanford-bunny.obj");
    assert!(!surface.is_closed());
    let diag = surface.bbox().diagonal();
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_uniform_size(diag / 40.0)
            .with_distance(diag / 500.0)
            .with_allow_boundary(true),
    );
    let (mesh, report) = mesh_surface(&surface, &params, &mut |_| {}).expect("meshing runs");
    eprintln!("bunny: {report:?}");
    assert!(report.complete, "{:?}", report.stop_reason);
    assert!(report.manifold);
    let topo = mesh.topology();
    assert!(topo.edge_manifold && topo.vertex_manifold);
    assert!(topo.boundary_loops >= 1, "the bunny's holes stay open");
    assert_eq!(topo.components, 1);
}
