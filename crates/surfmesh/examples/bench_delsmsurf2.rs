//! Benchmark: DelSmSurf2 beside DelSmSurf1 at matching quality. One JSON line per
//! surface: vertices, seconds, genus/components and DelSmSurf2's insertions by
//! subroutine; DelSmSurf1 runs with the angle bound DelSmSurf2 guarantees,
//! arcsin(1/(2+2λ)), and its default size (bbox diagonal / 40).
//!
//! ```sh
//! cargo run --profile fast -p surfmesh --example bench_delsmsurf2 -- [--lambda 0.5] [--surface all]
//! ```
//! Surfaces: sphere, torus, genus2, tanglecube, thin_torus (R = 1, r = 0.05),
//! two_spheres (0.02 apart), capsule (length 2, radius 0.04).

mod common;

use glam::DVec3;
use oracle::implicit::{builtin, sdf::Sdf, ImplicitSurface};
use surfmesh::{mesh_surface, DelSmSurf1Params, DelSmSurf2Params, Length, MeshingParams};

use common::arg;

fn surface(name: &str) -> Option<ImplicitSurface> {
    Some(match name {
        "thin_torus" => Sdf::torus(1.0, 0.05).into_surface(),
        "two_spheres" => Sdf::sphere(0.5)
            .translate(DVec3::new(-0.51, 0.0, 0.0))
            .union(Sdf::sphere(0.5).translate(DVec3::new(0.51, 0.0, 0.0)))
            .into_surface(),
        "capsule" => {
            Sdf::capsule(DVec3::new(-1.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0), 0.04).into_surface()
        }
        other => builtin::by_name(other)?,
    })
}

/// `--mesh PATH [--min-size F] [--out OUT]`: DelSmSurf2 alone on a mesh surface (F
/// relative to the bbox diagonal), with the input's topology beside the output's.
fn run_mesh(path: &str, lambda: f64, min_size: f64, out_path: &str) {
    let m = meshio::read_mesh(std::path::Path::new(path)).expect("mesh reads");
    let s = oracle::MeshSurface::new(m).expect("mesh surface");
    let want = s.report().topology.clone();
    let diag = oracle::Surface::bbox(&s).diagonal();
    let p = MeshingParams::new(DelSmSurf2Params::default().with_lambda(lambda))
        .with_min_size(min_size * diag);
    let (out, r) = mesh_surface(&s, &p, &mut |_| {}).expect("DelSmSurf2 runs");
    if !out_path.is_empty() {
        meshio::write_mesh(std::path::Path::new(out_path), &out).expect("output writes");
    }
    let line = serde_json::json!({
        "mesh": path, "lambda": lambda, "min_size": min_size,
        "input": { "genus": want.genus, "components": want.components },
        "delsmsurf2": {
            "vertices": r.vertices, "seconds": r.seconds, "complete": r.complete,
            "closed": r.closed, "manifold": r.manifold,
            "genus": r.genus, "components": r.components, "min_angle_deg": r.min_angle_deg,
            "insertions": r.insertions, "stop_reason": r.stop_reason,
        },
    });
    println!("{line}");
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let lambda: f64 = arg(&args, "--lambda", 0.5);
    let mesh: String = arg(&args, "--mesh", String::new());
    if !mesh.is_empty() {
        run_mesh(
            &mesh,
            lambda,
            arg(&args, "--min-size", 1e-3),
            &arg(&args, "--out", String::new()),
        );
        return;
    }
    let which: String = arg(&args, "--surface", "all".to_string());
    let names: Vec<String> = if which == "all" {
        [
            "sphere",
            "torus",
            "genus2",
            "tanglecube",
            "thin_torus",
            "two_spheres",
            "capsule",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    } else {
        which.split(',').map(|s| s.to_string()).collect()
    };
    let angle = (1.0 / (2.0 + 2.0 * lambda)).asin().to_degrees();
    for name in names {
        let Some(s) = surface(&name) else {
            eprintln!("unknown surface {name}");
            continue;
        };
        let p2 = MeshingParams::new(DelSmSurf2Params::default().with_lambda(lambda));
        let (_, r2) = mesh_surface(&s, &p2, &mut |_| {}).expect("DelSmSurf2 runs");
        // DelSmSurf1 with a size bound only, as coarse as its topology guards allow.
        let p1 = MeshingParams::new(
            DelSmSurf1Params::default()
                .with_angle(angle)
                .with_uniform_size(Length::Relative(1.0 / 40.0)),
        );
        let (_, r1) = mesh_surface(&s, &p1, &mut |_| {}).expect("DelSmSurf1 runs");
        let line = serde_json::json!({
            "surface": name,
            "lambda": lambda,
            "angle_bound_deg": angle,
            "delsmsurf2": {
                "vertices": r2.vertices, "seconds": r2.seconds, "complete": r2.complete,
                "genus": r2.genus, "components": r2.components, "min_angle_deg": r2.min_angle_deg,
                "insertions": r2.insertions,
            },
            "delsmsurf1": {
                "vertices": r1.vertices, "seconds": r1.seconds, "complete": r1.complete,
                "genus": r1.genus, "components": r1.components, "min_angle_deg": r1.min_angle_deg,
            },
        });
        println!("{line}");
    }
}
