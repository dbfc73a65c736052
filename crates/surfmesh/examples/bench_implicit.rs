//! Benchmark: mesh the built-in implicit surfaces and print one JSON line
//! per run (vertices, faces, seconds, min angle, Hausdorff estimate).
//!
//! ```sh
//! cargo run --release -p surfmesh --example bench_implicit -- \
//!     --surface all --size 0.05 --distance 0.005 [--angle 30] [--repeat 3]
//! ```
//! `seconds` is the median over `--repeat` runs of the whole `mesh_surface`
//! call (initial sample, refinement, manifold pass, extraction).

mod common;

use glam::DVec3;
use oracle::implicit::builtin;
use oracle::{Surface, TriMesh};
use surfmesh::{mesh_surface, DelSmSurf1Params, MeshingParams};

use common::arg;

/// Mesh-to-surface distance over dense barycentric samples of every triangle.
fn hausdorff_mesh_to_surface(mesh: &TriMesh, surface: &dyn Surface) -> f64 {
    const K: usize = 4;
    let mut worst: f64 = 0.0;
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        for i in 0..=K {
            for j in 0..=(K - i) {
                let p: DVec3 =
                    a + (i as f64 / K as f64) * (b - a) + (j as f64 / K as f64) * (c - a);
                worst = worst.max((surface.closest_point(p).0 - p).length());
            }
        }
    }
    worst
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which: String = arg(&args, "--surface", "all".to_string());
    let size: f64 = arg(&args, "--size", 0.05);
    let distance: f64 = arg(&args, "--distance", 0.005);
    let angle: f64 = arg(&args, "--angle", 30.0);
    let repeat: usize = arg(&args, "--repeat", 1).max(1);
    let names: Vec<&str> = if which == "all" {
        vec!["sphere", "torus", "genus2", "tanglecube"]
    } else {
        vec![which.as_str()]
    };
    for name in names {
        let Some(surface) = builtin::by_name(name) else {
            eprintln!("unknown surface {name}");
            std::process::exit(2);
        };
        let params = MeshingParams::new(
            DelSmSurf1Params::default()
                .with_angle(angle)
                .with_uniform_size(size)
                .with_distance(distance),
        );
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..repeat {
            let (mesh, report) = mesh_surface(&surface, &params, &mut |_| {}).expect("meshing");
            times.push(report.seconds);
            last = Some((mesh, report));
        }
        times.sort_by(f64::total_cmp);
        let (mesh, report) = last.expect("at least one run");
        let h = hausdorff_mesh_to_surface(&mesh, &surface);
        println!(
            "{}",
            serde_json::json!({
                "surface": name, "size": size, "distance": distance, "angle": angle,
                "vertices": report.vertices, "faces": report.faces,
                "seconds": times[times.len() / 2], "repeat": repeat,
                "min_angle_deg": report.min_angle_deg, "max_radius_edge": report.max_radius_edge,
                "genus": report.genus, "complete": report.complete,
                "hausdorff_mesh_to_surface": h,
                "insertions": report.insertions,
            })
        );
    }
}
