//! The library tour of README.md ("The library"), compiled by `cargo test`;
//! tests/readme_example.rs checks that the README shows exactly this code.
//!
//! ```sh
//! cargo run --release --example library_tour
//! ```

use std::error::Error;

fn main() -> Result<(), Box<dyn Error>> {
    use std::sync::Arc;

    use oracle::implicit::builtin;
    use surfmesh::{mesh_surface, DelSmSurf1Params, DelSmSurf2Params, Length, MeshingParams};

    // An implicit surface: a built-in, an SDF tree, a closure or an expression.
    // Each algorithm has its own parameters; lengths are absolute or relative to the
    // bounding-box diagonal ("2%".parse::<Length>()).
    let torus = builtin::torus();
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_angle(30.0)
            .with_uniform_size(0.05)
            .with_distance(0.005),
    );
    let (mesh, report) = mesh_surface(&torus, &params, &mut |_progress| {})?;
    assert!(report.complete && report.genus == Some(1));
    mesh.validate()?; // closed, edge- and vertex-manifold, consistently oriented, outward

    // A triangle mesh with an lfs-relative size.
    let input = meshio::read_mesh("../shared/meshes/rocker-arm.obj".as_ref())?;
    let surface = oracle::MeshSurface::new(input)?; // welds, cleans, reports defects
    let lfs = oracle::PoleFeatureSize::build(&surface, &oracle::LfsParams::default())?;
    let params = MeshingParams::new(DelSmSurf1Params::default().with_lfs_size(0.5, Arc::new(lfs)))
        .with_min_size("0.05%".parse::<Length>()?);
    let (mesh, report) = mesh_surface(&surface, &params, &mut |_| {})?;
    assert!(report.closed && report.genus == Some(1));
    meshio::write_mesh("rocker.glb".as_ref(), &mesh)?; // atomic write

    // DelSmSurf2: topology from the topological ball property, no size bound; λ bounds
    // the radius-edge ratio (1 + λ) and the roughness.
    let params = MeshingParams::new(DelSmSurf2Params::default().with_lambda(0.5)).with_seed(1);
    let (mesh, report) = mesh_surface(&torus, &params, &mut |_| {})?;
    println!(
        "DelSmSurf2: {} vertices, complete: {}",
        report.vertices, report.complete
    );
    drop(mesh);
    Ok(())
}
