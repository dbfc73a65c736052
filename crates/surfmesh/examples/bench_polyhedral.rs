//! Benchmark: remesh a closed triangle mesh and print one JSON line
//! (the polyhedral counterpart of CGAL's `cgal_polyhedral`).
//!
//! ```sh
//! cargo run --release -p surfmesh --example bench_polyhedral -- \
//!     --in mesh.off --size 0.05 --distance 0.005 [--angle 30] [--repeat 3]
//! ```
//! `domain_seconds` is the set-up CGAL's polyhedral domain also does
//! (welding, clean-up, topology, BVH); `check_seconds` is surfmesh's
//! input self-intersection check, which CGAL does not do (the CLI runs it
//! to reject bad inputs); `seconds` is the median `mesh_surface` time.

mod common;

use std::path::PathBuf;
use std::time::Instant;

use oracle::{MeshSurface, MeshSurfaceParams};
use surfmesh::{mesh_surface, DelSmSurf1Params, MeshingParams};

use common::arg;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let input: PathBuf = arg(&args, "--in", PathBuf::new());
    let size: f64 = arg(&args, "--size", 0.05);
    let distance: f64 = arg(&args, "--distance", 0.005);
    let angle: f64 = arg(&args, "--angle", 30.0);
    let repeat: usize = arg(&args, "--repeat", 1).max(1);
    let mesh = match meshio::read_mesh(&input) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let in_faces = mesh.triangles.len();
    let t0 = Instant::now();
    let no_check = MeshSurfaceParams::default().with_self_intersection_budget(0);
    let surface = match MeshSurface::with_params(mesh.clone(), &no_check) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let domain_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let checked = MeshSurface::new(mesh).map(|s| s.report().self_intersections.pairs);
    let check_seconds = (t1.elapsed().as_secs_f64() - domain_seconds).max(0.0);
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_angle(angle)
            .with_uniform_size(size)
            .with_distance(distance),
    );
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeat {
        let (_, report) = mesh_surface(&surface, &params, &mut |_| {}).expect("meshing");
        times.push(report.seconds);
        last = Some(report);
    }
    times.sort_by(f64::total_cmp);
    let report = last.expect("one run");
    println!(
        "{}",
        serde_json::json!({
            "input": input.display().to_string(), "in_faces": in_faces,
            "size": size, "distance": distance, "angle": angle,
            "vertices": report.vertices, "faces": report.faces,
            "seconds": times[times.len() / 2], "domain_seconds": domain_seconds,
            "check_seconds": check_seconds, "self_intersecting_pairs": checked.ok(), "repeat": repeat,
            "min_angle_deg": report.min_angle_deg, "genus": report.genus,
            "closed": report.closed, "manifold": report.manifold, "complete": report.complete,
        })
    );
}
