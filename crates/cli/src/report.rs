//! JSON and human-readable reports.

use std::collections::BTreeMap;

use oracle::{MeshInputReport, TriMesh};
use serde_json::{json, Value};

/// Topology and quality of a mesh as JSON fields (shared by meshing runs and `check`).
pub fn mesh_fields(mesh: &TriMesh) -> serde_json::Map<String, Value> {
    let t = mesh.topology();
    let q = mesh.quality();
    let manifold = t.edge_manifold && t.vertex_manifold;
    let orientation = if !t.consistently_oriented {
        "inconsistent"
    } else if !t.closed {
        "consistent"
    } else if t.outward {
        "outward"
    } else {
        "inward"
    };
    let v = json!({
        "vertices": mesh.positions.len(),
        "faces": mesh.triangles.len(),
        "closed": t.closed,
        "manifold": manifold,
        "edge_manifold": t.edge_manifold,
        "vertex_manifold": t.vertex_manifold,
        "components": t.components,
        "genus": t.genus,
        "euler_characteristic": t.euler_characteristic,
        "boundary_edges": t.boundary_edges,
        "boundary_loops": t.boundary_loops,
        "non_manifold_edges": t.non_manifold_edges,
        "non_manifold_vertices": t.non_manifold_vertices,
        "orientation": orientation,
        "consistently_oriented": t.consistently_oriented,
        "min_angle_deg": finite(q.min_angle_deg),
        "mean_angle_deg": finite(q.mean_angle_deg),
        "max_radius_edge": finite(q.max_radius_edge_ratio),
        "bbox_diagonal": finite(mesh.bbox().diagonal()),
    });
    match v {
        Value::Object(m) => m,
        _ => serde_json::Map::new(),
    }
}

/// JSON has no NaN/inf: such values become `null`.
pub fn finite(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

/// The input report of a remesh run.
pub fn input_report_json(r: &MeshInputReport) -> Value {
    let t = &r.topology;
    json!({
        "input_vertices": r.input_vertices,
        "input_faces": r.input_faces,
        "merged_vertices": r.merged_vertices,
        "unused_vertices": r.unused_vertices,
        "degenerate_faces": r.degenerate_faces,
        "duplicate_faces": r.duplicate_faces,
        "flipped": r.flipped,
        "vertices": t.vertices,
        "faces": t.faces,
        "closed": t.closed,
        "manifold": t.edge_manifold && t.vertex_manifold,
        "boundary_loops": t.boundary_loops,
        "boundary_edges": t.boundary_edges,
        "non_manifold_edges": t.non_manifold_edges,
        "non_manifold_vertices": t.non_manifold_vertices,
        "misoriented_edges": t.misoriented_edges,
        "components": t.components,
        "genus": t.genus,
        "self_intersecting_pairs": r.self_intersections.pairs,
        "self_intersection_check_complete": r.self_intersections.complete,
        "defects": r.defects(),
    })
}

/// The report of a meshing run (`remesh` / `implicit`), as one JSON object.
pub fn run_json(
    command: &str,
    output: &std::path::Path,
    mesh: &TriMesh,
    report: &surfmesh::Report,
    params: Value,
    extra: BTreeMap<&str, Value>,
) -> Value {
    let mut m = mesh_fields(mesh);
    m.insert("command".into(), json!(command));
    m.insert("output".into(), json!(output.display().to_string()));
    m.insert("seconds".into(), json!(report.seconds));
    m.insert("complete".into(), json!(report.complete));
    m.insert("stop_reason".into(), json!(report.stop_reason));
    m.insert("insertions".into(), json!(report.insertions));
    m.insert(
        "skipped_below_min_size".into(),
        json!(report.skipped_below_min_size),
    );
    m.insert("params".into(), params);
    for (k, v) in extra {
        m.insert(k.into(), v);
    }
    Value::Object(m)
}

/// A short human summary of a meshing run.
pub fn run_summary(output: &std::path::Path, mesh: &TriMesh, report: &surfmesh::Report) -> String {
    let t = mesh.topology();
    let q = mesh.quality();
    let mut s = format!(
        "wrote {}: {} vertices, {} triangles in {:.2} s\n  {}, {}, {} component{}, genus {}\n  min angle {:.1}°, max radius-edge ratio {:.2}",
        output.display(),
        mesh.positions.len(),
        mesh.triangles.len(),
        report.seconds,
        if t.closed { "closed" } else { "OPEN" },
        if t.edge_manifold && t.vertex_manifold { "manifold" } else { "NON-MANIFOLD" },
        t.components,
        if t.components == 1 { "" } else { "s" },
        t.genus.map(|g| g.to_string()).unwrap_or_else(|| "n/a".into()),
        q.min_angle_deg,
        q.max_radius_edge_ratio,
    );
    if report.skipped_below_min_size > 0 {
        s.push_str(&format!(
            "\n  note: {} facets were below the minimum size and left unrefined (angles there may be below the bound; see --min-size)",
            report.skipped_below_min_size
        ));
    }
    if !report.complete {
        s.push_str(&format!(
            "\n  INCOMPLETE: {}",
            report.stop_reason.as_deref().unwrap_or("stopped early")
        ));
    }
    s
}
