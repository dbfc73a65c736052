//! JSON and human-readable reports.

use std::collections::BTreeMap;

use mesh::MeshSummary;
use oracle::{InputDefect, InputRefusal, MeshInputReport};
use serde_json::{json, Value};

/// Topology and quality of a mesh as JSON fields (shared by meshing runs and `check`).
pub fn mesh_fields(summary: &MeshSummary) -> serde_json::Map<String, Value> {
    let t = &summary.topology;
    let q = &summary.quality;
    let manifold = summary.manifold();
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
        "vertices": summary.vertices,
        "faces": summary.faces,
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
        "bbox_diagonal": finite(summary.bbox.diagonal()),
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
        "caps_flipped": r.caps_flipped,
        "faces_reoriented": r.faces_reoriented,
        "non_orientable_shells": r.non_orientable_shells,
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
        "defects": defect_lines(r),
    })
}

/// The defects of an input, one line each (the `defects` JSON field).
pub fn defect_lines(r: &MeshInputReport) -> Vec<String> {
    r.defects().iter().map(InputDefect::to_string).collect()
}

/// How to repair the defects that refuse an input, as one hint line.
pub fn refusal_hints(refusal: &InputRefusal) -> String {
    let has = |f: fn(&InputDefect) -> bool| refusal.blocking().any(f);
    let mut hints = Vec::new();
    if has(|d| matches!(d, InputDefect::Open { .. })) {
        hints.push("close the holes (e.g. MeshLab: Filters > Remeshing > Close Holes, or Blender: Select > All by Trait > Non Manifold, then F to fill), or pass --allow-open to get a remeshed surface with boundary");
    }
    if has(|d| {
        matches!(
            d,
            InputDefect::NonManifoldEdges { .. } | InputDefect::NonManifoldVertices { .. }
        )
    }) {
        hints.push("split or remove non-manifold edges and vertices (MeshLab: Filters > Cleaning and Repairing > Repair non Manifold Edges/Vertices)");
    }
    if has(|d| matches!(d, InputDefect::SelfIntersections { .. })) {
        hints.push("resolve self-intersections (e.g. a boolean union of the overlapping parts)");
    }
    if has(|d| matches!(d, InputDefect::MisorientedEdges { .. })) {
        // Reading reorients every shell it can, so what is left cannot be oriented as it is.
        hints.push("those faces stay misoriented after every shell was reoriented: a shell that cannot be oriented (a Möbius strip) or one joined through non-manifold edges has no inside as it is; cut it where the orientation flips");
    }
    hints.push(
        "or mesh the boundary of the input's winding-number solid instead (--input auto, the \
         default, or --input solid): closed whatever the defects, its creases protected",
    );
    hints.push("`surfmesh check` shows the full report");
    hints.join("; ")
}

/// The report of a meshing run (`remesh` / `implicit`), as one JSON object.
pub fn run_json(
    command: &str,
    output: Option<&std::path::Path>,
    report: &surfmesh::Report,
    params: Value,
    extra: BTreeMap<&str, Value>,
) -> Value {
    let mut m = mesh_fields(&report.output);
    m.insert("command".into(), json!(command));
    m.insert(
        "output".into(),
        json!(output.map(|p| p.display().to_string())),
    );
    m.insert("seconds".into(), json!(report.seconds));
    m.insert("complete".into(), json!(report.complete));
    m.insert("stop_reason".into(), json!(report.stop_reason));
    m.insert(
        "topology_matches_input".into(),
        json!(report.topology_matches_input),
    );
    m.insert("insertions".into(), json!(report.insertions));
    m.insert(
        "skipped_below_min_size".into(),
        json!(report.skipped_below_min_size),
    );
    m.insert("params".into(), params);
    if let Some(p) = &report.protection {
        m.insert(
            "protection".into(),
            json!({
                "curves": p.curves,
                "corners": p.corners,
                "balls": p.balls,
                "ball_conditions_unmet": p.ball_conditions_unmet,
                "curves_unprotected": p.curves_unprotected,
                "links": p.links,
                "links_missing": p.links_missing,
                "corners_missing": p.corners_missing,
                "triangles_below_angle": p.triangles_below_angle,
                "triangles_below_angle_at_balls": p.triangles_below_angle_at_balls,
                "min_angle_away_from_balls_deg": p.min_angle_away_from_balls_deg,
                "abandoned": p.abandoned,
                "coarsened": p.coarsened,
            }),
        );
    }
    if let Some(s) = &report.sealed {
        m.insert(
            "sealed".into(),
            json!({
                "reason": s.reason,
                "pinched_vertices": s.pinched_vertices,
                "tets_relabeled": s.tets_relabeled,
                "filled": s.filled,
                "triangles_changed": s.triangles_changed,
                "max_distance_changed": s.max_distance_changed,
                "min_angle_unchanged_deg": s.min_angle_unchanged_deg,
            }),
        );
    }
    for (k, v) in extra {
        m.insert(k.into(), v);
    }
    Value::Object(m)
}

/// A short human summary of a meshing run.
pub fn run_summary(output: &std::path::Path, report: &surfmesh::Report) -> String {
    let t = &report.output.topology;
    let q = &report.output.quality;
    let mut s = format!(
        "wrote {}: {} vertices, {} triangles in {:.2} s\n  {}, {}, {} component{}, genus {}\n  min angle {:.1}°, max radius-edge ratio {:.2}",
        output.display(),
        report.output.vertices,
        report.output.faces,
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
    if let Some(sealed) = &report.sealed {
        s.push_str(&format!(
            "\n  warning: sealed from the tetrahedra ({}): {} triangles differ from the restricted \
             facets, up to {:.3e} from the surface; parts closer than the minimum size may be \
             joined or separated there",
            sealed.reason, sealed.triangles_changed, sealed.max_distance_changed
        ));
    }
    if let Some(p) = report.protection.as_ref().filter(|_| report.complete) {
        if p.links_missing > 0 || p.corners_missing > 0 {
            s.push_str(&format!(
                "\n  warning: {} of {} feature links and {} of {} corners are not in the output \
                 (features closer than the minimum size, or sealed)",
                p.links_missing, p.links, p.corners_missing, p.corners
            ));
        }
    }
    if !report.complete {
        s.push_str(&format!(
            "\n  INCOMPLETE: {}",
            report.stop_reason.as_deref().unwrap_or("stopped early")
        ));
    }
    s
}
