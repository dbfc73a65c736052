//! `surfmesh check`: topology, quality and distances of a mesh.

use glam::DVec3;
use oracle::implicit::ImplicitSurface;
use oracle::{MeshSurface, Surface};
use rayon::prelude::*;
use serde_json::{json, Value};

use crate::error::CliError;
use crate::report::{defect_lines, finite, mesh_fields};
use crate::surfaces;
use crate::CheckArgs;

/// Distances between two surfaces, from samples both ways.
struct Distances {
    /// max over samples of A of d(a, B).
    a_to_b_max: f64,
    /// RMS over samples of A of d(a, B).
    a_to_b_rms: f64,
    b_to_a_max: f64,
    b_to_a_rms: f64,
    samples: usize,
}

fn one_way(points: &[DVec3], target: &dyn Surface) -> (f64, f64) {
    let (max, sum2) = points
        .par_iter()
        .map(|&p| {
            let d = (target.closest_point(p).0 - p).length();
            (d, d * d)
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1 + b.1));
    (max, (sum2 / points.len().max(1) as f64).sqrt())
}

/// Points on a mesh: its vertices plus `n` area-weighted samples.
fn mesh_samples(s: &MeshSurface, n: usize, seed: u64) -> Vec<DVec3> {
    let mut pts = s.mesh().positions.clone();
    pts.extend(s.sample_points(n, seed));
    pts
}

/// What `check` measures distances to.
pub enum Reference {
    /// A mesh, named for the report.
    Mesh(String, mesh::TriMesh),
    /// An implicit surface, named (built-in name or expression) for the report.
    Implicit(String, ImplicitSurface),
}

/// `surfmesh check MESH`.
pub fn run(args: &CheckArgs) -> Result<u8, CliError> {
    let mesh = meshio::read_mesh(&args.mesh)?;
    let reference = if let Some(reference) = &args.reference {
        let name = reference.display().to_string();
        Some(Reference::Mesh(name, meshio::read_mesh(reference)?))
    } else if let Some(spec) = &args.implicit {
        let implicit = surfaces::implicit(spec, args.bbox.as_deref())?;
        Some(Reference::Implicit(spec.clone(), implicit))
    } else {
        None
    };
    let out = check_report(
        &args.mesh.display().to_string(),
        mesh,
        reference,
        args.samples,
    )?;
    if args.json {
        println!("{out}");
    } else {
        println!("{}", human(&out));
    }
    Ok(0)
}

/// The `check --json` object of `mesh` (named `label`): topology, quality,
/// clean-up counts, self-intersections, and with a reference the two-sided
/// distances from `samples` random points per side (at least 100).
///
/// # Errors
/// A mesh the oracle cannot build a surface of (bad input, exit code 2).
pub fn check_report(
    label: &str,
    mesh: mesh::TriMesh,
    reference: Option<Reference>,
    samples: usize,
) -> Result<Value, CliError> {
    let mut out = mesh_fields(&mesh.summary());
    out.insert("mesh".into(), json!(label));
    // A MeshSurface adds clean-up counts and the self-intersection check.
    let diag = mesh.bbox().diagonal();
    let surface =
        MeshSurface::new(mesh).map_err(|e| CliError::input_msg(format!("{label}: {e}")))?;
    let r = surface.report();
    out.insert("degenerate_faces".into(), json!(r.degenerate_faces));
    out.insert("duplicate_faces".into(), json!(r.duplicate_faces));
    out.insert(
        "self_intersecting_pairs".into(),
        json!(r.self_intersections.pairs),
    );
    out.insert(
        "self_intersection_check_complete".into(),
        json!(r.self_intersections.complete),
    );
    out.insert("defects".into(), json!(defect_lines(r)));

    let n = samples.max(100);
    let distances = match reference {
        Some(Reference::Mesh(name, ref_mesh)) => {
            let ref_surface = MeshSurface::new(ref_mesh)
                .map_err(|e| CliError::input_msg(format!("{name}: {e}")))?;
            let a = mesh_samples(&surface, n, 1);
            let b = mesh_samples(&ref_surface, n, 2);
            let ref_diag = ref_surface.bbox().diagonal();
            Some((name, ref_diag, distances(&a, &ref_surface, &b, &surface)))
        }
        Some(Reference::Implicit(name, implicit)) => {
            let a = mesh_samples(&surface, n, 1);
            let b = surfaces::implicit_samples(&implicit, n, 2);
            Some((name, diag, distances(&a, &implicit, &b, &surface)))
        }
        None => None,
    };
    if let Some((name, diag, d)) = &distances {
        let haus = d.a_to_b_max.max(d.b_to_a_max);
        let rms = ((d.a_to_b_rms.powi(2) + d.b_to_a_rms.powi(2)) / 2.0).sqrt();
        out.insert(
            "distance".into(),
            json!({
                "reference": name,
                "hausdorff": finite(haus),
                "rms": finite(rms),
                "hausdorff_relative": finite(haus / diag),
                "rms_relative": finite(rms / diag),
                "mesh_to_reference_max": finite(d.a_to_b_max),
                "mesh_to_reference_rms": finite(d.a_to_b_rms),
                "reference_to_mesh_max": finite(d.b_to_a_max),
                "reference_to_mesh_rms": finite(d.b_to_a_rms),
                "reference_bbox_diagonal": finite(*diag),
                "samples_per_direction": d.samples,
            }),
        );
    }
    Ok(Value::Object(out))
}

fn distances(
    a: &[DVec3],
    b_surface: &dyn Surface,
    b: &[DVec3],
    a_surface: &dyn Surface,
) -> Distances {
    let (a_to_b_max, a_to_b_rms) = one_way(a, b_surface);
    let (b_to_a_max, b_to_a_rms) = one_way(b, a_surface);
    Distances {
        a_to_b_max,
        a_to_b_rms,
        b_to_a_max,
        b_to_a_rms,
        samples: a.len().min(b.len()),
    }
}

fn human(v: &Value) -> String {
    let g = |k: &str| v.get(k).cloned().unwrap_or(Value::Null);
    let yes = |k: &str| {
        if g(k).as_bool() == Some(true) {
            "yes"
        } else {
            "NO"
        }
    };
    let num = |k: &str, p: usize| {
        g(k).as_f64()
            .map(|x| format!("{x:.p$}"))
            .unwrap_or_else(|| "n/a".into())
    };
    let mut s = format!(
        "{}: {} vertices, {} faces\n  closed: {} ({} boundary loops)\n  manifold: edges {} ({} non-manifold), vertices {} ({} non-manifold)\n  components: {}, genus: {}, orientation: {}\n  self-intersecting face pairs: {}\n  angles: min {}°, mean {}°; max radius-edge ratio {}",
        g("mesh").as_str().unwrap_or(""),
        g("vertices"),
        g("faces"),
        yes("closed"),
        g("boundary_loops"),
        yes("edge_manifold"),
        g("non_manifold_edges"),
        yes("vertex_manifold"),
        g("non_manifold_vertices"),
        g("components"),
        g("genus").as_i64().map(|x| x.to_string()).unwrap_or_else(|| "n/a".into()),
        g("orientation").as_str().unwrap_or(""),
        g("self_intersecting_pairs"),
        num("min_angle_deg", 2),
        num("mean_angle_deg", 2),
        num("max_radius_edge", 3),
    );
    if let Some(d) = v.get("distance") {
        let f = |k: &str| d.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN);
        s.push_str(&format!(
            "\n  distance to {}: Hausdorff {:.6} ({:.4}% of bbox diagonal), RMS {:.6} ({:.4}%)",
            d.get("reference").and_then(Value::as_str).unwrap_or(""),
            f("hausdorff"),
            100.0 * f("hausdorff_relative"),
            f("rms"),
            100.0 * f("rms_relative"),
        ));
    }
    s
}
