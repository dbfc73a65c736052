//! A scan-like mesh with one sharp crease that its triangles cut across: remeshed at the
//! default settings, the jagged band of sharp edges comes out as the one crease curve it is,
//! protected, and the output is closed, manifold and of the right genus.

mod common;

use common::{json_ok, surfmesh};

/// The sphere centres of the lens: ±D on z. The crease is the circle of radius
/// `sqrt(1 − D²)` in z = 0, where the normals of the two spheres differ by 135°.
const D: f64 = 0.92388;

#[test]
fn a_crease_cut_across_by_the_triangles_is_protected_as_one_curve() {
    let dir = tempfile::tempdir().unwrap();
    let fine = dir.path().join("lens-fine.obj");
    // A fine mesh of the lens with the crease left unprotected: the restricted Delaunay
    // facets cut across it, as a scanner's triangles do.
    let expr = format!("max(sqrt(x*x+y*y+(z-{D})^2)-1, sqrt(x*x+y*y+(z+{D})^2)-1)");
    let made = surfmesh([
        "implicit",
        expr.as_str(),
        "--bbox",
        "-0.45,-0.45,-0.12,0.45,0.45,0.12",
        "--size",
        "0.006",
        "--features",
        "off",
        "-o",
        fine.to_str().unwrap(),
        "--json",
    ]);
    json_ok(&made, "the fine lens");
    let out = dir.path().join("lens.obj");
    let run = json_ok(
        &surfmesh([
            "remesh",
            fine.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--json",
            "--write-features",
        ]),
        "remesh of the lens",
    );
    for key in ["complete", "closed", "manifold"] {
        assert_eq!(run[key], true, "{key}: {run}");
    }
    assert_eq!(
        (run["genus"].as_u64(), run["components"].as_u64()),
        (Some(0), Some(1))
    );
    let f = &run["params"]["features"];
    // Edge by edge, the band is hundreds of pieces between corners...
    assert!(f["detected_corners"].as_u64().unwrap() > 100, "{f}");
    // ... at the size bound, one closed curve.
    assert_eq!(
        (f["curves"].as_u64(), f["corners"].as_u64()),
        (Some(1), Some(0)),
        "{f}"
    );
    let p = &run["protection"];
    assert_eq!(p["abandoned"], serde_json::Value::Null, "{p}");
    assert_eq!(p["curves_unprotected"], 0, "{p}");
    // The band is not a crease at the scale of the balls everywhere: where the restricted
    // facets could not be made a manifold the output was sealed, and a few links went with it.
    let (links, missing) = (
        p["links"].as_u64().unwrap(),
        p["links_missing"].as_u64().unwrap(),
    );
    assert!(links > 100 && missing * 10 <= links, "{p}");
    // The protected curve follows the crease: all its points within the input's band (its
    // triangles are 0.006 across) of the true circle, and as long as the circle to 3%.
    let text = std::fs::read_to_string(dir.path().join("lens.obj.polylines.txt")).unwrap();
    let values: Vec<f64> = text
        .split_whitespace()
        .skip(1)
        .map(|t| t.parse().unwrap())
        .collect();
    let radius = (1.0 - D * D).sqrt();
    let points: Vec<[f64; 3]> = values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    for q in &points {
        let off = ((q[0].hypot(q[1]) - radius).powi(2) + q[2] * q[2]).sqrt();
        assert!(off < 0.008, "{q:?} is {off} off the crease");
    }
    let length: f64 = points
        .windows(2)
        .map(|w| {
            ((w[1][0] - w[0][0]).powi(2)
                + (w[1][1] - w[0][1]).powi(2)
                + (w[1][2] - w[0][2]).powi(2))
            .sqrt()
        })
        .sum();
    let circle = std::f64::consts::TAU * radius;
    assert!(
        (length / circle - 1.0).abs() < 0.03,
        "{length} against {circle}"
    );
    let check = common::check(&out);
    assert_eq!(check["genus"], 0, "{check}");
}
