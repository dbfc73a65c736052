//! Remesh a loaded triangle mesh with a custom sizing field and a custom criterion.
//!
//! ```text
//! cargo run --release --example remesh_custom -- [INPUT] [OUTPUT]
//! ```
//!
//! INPUT defaults to `../shared/meshes/spot.obj`, OUTPUT to `spot-custom.obj`.
//! The sizing field makes triangles four times smaller at the top of the model (+y)
//! than at the bottom; the extra criterion bounds the edge length of the triangles
//! inside a ball around the model's front (+z) end.

use std::path::PathBuf;
use std::sync::Arc;

use glam::DVec3;
use oracle::{MeshSurface, Surface};
use surfmesh::criteria::{FacetCriterion, FacetView};
use surfmesh::{mesh_surface, DelSmSurf1Params, MeshingParams, SizeSpec};

/// Refines triangles with an edge longer than `max_edge` inside a region (here a
/// ball): the built-in criteria bound ball radii, this one bounds edges, only where
/// it is asked to.
#[derive(Debug)]
struct MaxEdgeIn {
    center: DVec3,
    radius: f64,
    max_edge: f64,
}

impl FacetCriterion for MaxEdgeIn {
    fn name(&self) -> &'static str {
        "max-edge-in-region"
    }

    fn badness(&self, f: &FacetView<'_>) -> Option<f64> {
        if (f.ball.center - self.center).length() > self.radius {
            return None;
        }
        let [a, b, c] = f.corners;
        let longest = (b - a).length().max((c - b).length()).max((a - c).length());
        (longest > self.max_edge).then(|| longest / self.max_edge)
    }

    fn ball_independent(&self) -> bool {
        true
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let input = args.next().map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/meshes/spot.obj")
    });
    let output = PathBuf::from(args.next().unwrap_or_else(|| "spot-custom.obj".into()));

    let mesh = meshio::read_mesh(&input)?;
    let surface = MeshSurface::new(mesh)?;
    // The input policy the CLI applies: a closed, manifold, self-intersection-free mesh.
    if let Err(refusal) = surface.report().check_meshable(false) {
        return Err(format!("{}: {refusal}", input.display()).into());
    }
    let bbox = surface.bbox();
    let diag = bbox.diagonal();
    let (ymin, ymax) = (bbox.min.y, bbox.max.y);

    // Size: diag/40 at the bottom (y = min) down to diag/160 at the top (y = max).
    let field = move |p: DVec3| {
        let t = ((p.y - ymin) / (ymax - ymin)).clamp(0.0, 1.0);
        diag / 40.0 * (1.0 - 0.75 * t)
    };
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_size(SizeSpec::Field(Arc::new(field)))
            .with_distance(diag / 1000.0)
            .with_criterion(Arc::new(MaxEdgeIn {
                center: DVec3::new(bbox.center().x, bbox.center().y, bbox.max.z),
                radius: 0.25 * diag,
                max_edge: diag / 150.0,
            })),
    );

    let (out, report) = mesh_surface(&surface, &params, &mut |_| {})?;
    meshio::write_mesh(&output, &out)?;
    println!(
        "{}",
        serde_json::json!({
            "input": input.display().to_string(),
            "output": output.display().to_string(),
            "vertices": report.vertices,
            "faces": report.faces,
            "seconds": report.seconds,
            "complete": report.complete,
            "closed": report.closed,
            "manifold": report.manifold,
            "genus": report.genus,
            "insertions": report.insertions,
        })
    );
    Ok(())
}
