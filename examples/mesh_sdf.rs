//! Mesh a signed distance function written as a Rust closure, through the library API.
//!
//! ```text
//! cargo run --release --example mesh_sdf -- [OUTPUT]      # default: sdf.obj
//! ```
//!
//! The shape: two overlapping balls with a cylindrical hole drilled through both
//! (genus 1). Any closure `f(p) -> f64` that is negative inside works; giving its
//! Lipschitz constant (1 for a true signed distance) lets the oracle find every
//! crossing of a segment without missing thin parts.

use std::path::PathBuf;

use glam::DVec3;
use oracle::implicit::ImplicitSurface;
use oracle::Aabb;
use surfmesh::{mesh_surface, DelSmSurf1Params, MeshingParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let output = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "sdf.obj".into()));

    let sdf = |p: DVec3| {
        let left = (p - DVec3::new(-0.45, 0.0, 0.0)).length() - 0.7;
        let right = (p - DVec3::new(0.45, 0.0, 0.0)).length() - 0.6;
        let balls = left.min(right);
        // A hole of radius 0.25 along the y axis.
        let hole = 0.25 - (p.x * p.x + p.z * p.z).sqrt();
        balls.max(hole)
    };
    let bbox = Aabb::new(DVec3::new(-1.3, -0.9, -0.9), DVec3::new(1.2, 0.9, 0.9));
    let surface = ImplicitSurface::new(sdf, bbox).with_lipschitz(1.0);

    // Ball radius <= 0.06, surface distance <= 0.003, angles >= 30 degrees.
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_uniform_size(0.06)
            .with_distance(0.003),
    );
    let (mesh, report) = mesh_surface(&surface, &params, &mut |_| {})?;

    meshio::write_mesh(&output, &mesh)?;
    println!(
        "{}",
        serde_json::json!({
            "output": output.display().to_string(),
            "vertices": report.vertices,
            "faces": report.faces,
            "seconds": report.seconds,
            "complete": report.complete,
            "closed": report.closed,
            "manifold": report.manifold,
            "genus": report.genus,
            "min_angle_deg": report.min_angle_deg,
        })
    );
    Ok(())
}
