//! `implicit` protects the creases of the built-ins that are SDF trees and of expressions:
//! cube-minus-sphere completes at the default settings with its edges and circles kept, and
//! so do CSG parts written as expressions with abs, min and max; `--features` and
//! `--write-features` behave as for `remesh`.

mod common;

use std::path::Path;

use common::{assert_error, json_ok, surfmesh};
use serde_json::Value;

fn implicit(surface: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["implicit", surface, "-o", out.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    surfmesh(args)
}

/// Complete, closed, manifold, with every feature link and corner in the output and the
/// angle bound away from the protecting balls.
fn assert_protected(run: &Value, what: &str) {
    assert_eq!(run["complete"], true, "{what}: {run}");
    assert_eq!(run["closed"], true, "{what}: {run}");
    assert_eq!(run["manifold"], true, "{what}: {run}");
    let p = &run["protection"];
    assert!(p.is_object(), "{what}: {run}");
    assert_eq!(p["abandoned"], Value::Null, "{what}: {p}");
    assert_eq!(p["links_missing"], 0, "{what}: {p}");
    assert_eq!(p["corners_missing"], 0, "{what}: {p}");
    let away = p["min_angle_away_from_balls_deg"].as_f64().unwrap();
    assert!(away >= 30.0 - 1e-6, "{what}: {p}");
}

#[test]
fn cube_minus_sphere_completes_with_its_creases_at_the_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cms.obj");
    let run = json_ok(
        &implicit("cube-minus-sphere", &out, &["--write-features"]),
        "cube-minus-sphere",
    );
    assert_protected(&run, "cube-minus-sphere");
    // One component: the cube's 12 edges are a frame around the cavity, which opens
    // through the 6 faces; a thickened graph of 8 vertices and 12 edges has genus
    // 12 − 8 + 1 = 5.
    assert_eq!(run["components"], 1, "{run}");
    assert_eq!(run["genus"], 5, "{run}");
    let f = &run["params"]["features"];
    assert_eq!(f["source"], "angle 60", "{f}");
    // The 12 edges and 6 circles, 8 corners (see Sdf::features).
    assert_eq!(
        (f["curves"].as_u64(), f["corners"].as_u64()),
        (Some(18), Some(8))
    );
    assert_eq!(run["protection"]["curves"], 18);
    // --write-features wrote the same curves beside the output.
    let text = std::fs::read_to_string(dir.path().join("cms.obj.polylines.txt")).unwrap();
    assert_eq!(text.lines().count(), 18);
    let check = common::check(&out);
    assert_eq!(check["genus"], 5, "{check}");
}

#[test]
fn features_off_and_features_from_a_file() {
    let dir = tempfile::tempdir().unwrap();
    // Off: no protection (a box's edges are rounded at the size bound).
    let out = dir.path().join("box.obj");
    let run = json_ok(
        &implicit("box", &out, &["--features", "off", "--size", "5%"]),
        "box off",
    );
    assert_eq!(run["params"]["features"]["source"], "off");
    assert!(run["protection"].is_null(), "{run}");
    // The box's own features, written, then given to the same box as an expression: a
    // file works for any implicit surface.
    let run = json_ok(
        &implicit("box", &out, &["--size", "5%", "--write-features"]),
        "box",
    );
    assert_protected(&run, "box");
    let file = dir.path().join("box.obj.polylines.txt");
    let expr = "max(abs(x) - 0.8, max(abs(y) - 0.6, abs(z) - 0.4))";
    let args = [
        "--bbox",
        "-1,-1,-1,1,1,1",
        "--size",
        "5%",
        "--features",
        file.to_str().unwrap(),
    ];
    let run = json_ok(&implicit(expr, &out, &args), "box expression");
    assert_protected(&run, "box expression");
    assert_eq!(run["protection"]["corners"], 8, "{run}");
    // Without a file the expression's own creases are found, by default: the same 12
    // edges and 8 corners.
    let args = ["--bbox", "-1,-1,-1,1,1,1", "--size", "5%"];
    let run = json_ok(&implicit(expr, &out, &args), "expression");
    assert_protected(&run, "expression");
    let f = &run["params"]["features"];
    assert_eq!(f["source"], "angle 60", "{f}");
    assert_eq!(
        (f["curves"].as_u64(), f["corners"].as_u64()),
        (Some(12), Some(8))
    );
    // A smooth expression has none, by default or asked for.
    let sphere = "x^2 + y^2 + z^2 - 0.5";
    let run = json_ok(&implicit(sphere, &out, &args), "smooth expression");
    assert_eq!(run["params"]["features"]["source"], "off");
    let asked = [&args[..], &["--features", "60"]].concat();
    let run = json_ok(&implicit(sphere, &out, &asked), "smooth expression, asked");
    assert_eq!(run["params"]["features"]["curves"], 0, "{run}");
    assert!(run["protection"].is_null(), "{run}");
}

/// A drilled block written as an expression (a box minus three orthogonal cylinders, genus
/// 5): complete at the defaults with its creases protected, the box's 8 corners output
/// vertices and every written crease point on two of the part's surfaces.
#[test]
fn a_csg_part_written_as_an_expression_keeps_its_creases_at_the_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("drilled.obj");
    let expr = "max(max(abs(x), abs(y), abs(z)) - 0.5, 0.2 - sqrt(x^2 + y^2), \
                0.2 - sqrt(y^2 + z^2), 0.2 - sqrt(x^2 + z^2))";
    let args = ["--bbox", "-1,-1,-1,1,1,1", "--write-features"];
    let run = json_ok(&implicit(expr, &out, &args), "drilled block");
    assert_protected(&run, "drilled block");
    assert_eq!(run["genus"], 5, "{run}");
    // The box's 12 edges; a rim where each hole opens (6 closed curves); inside, where the
    // holes meet, the 6 ellipses of the cylinders' pairwise crossings, cut in two at the 8
    // points where all three meet: 30 curves, 8 + 8 corners.
    let f = &run["params"]["features"];
    assert_eq!(
        (f["curves"].as_u64(), f["corners"].as_u64()),
        (Some(30), Some(16)),
        "{f}"
    );
    let check = common::check(&out);
    assert_eq!(check["genus"], 5, "{check}");
    let verts = obj_vertices(&out);
    for corner in [-0.5f64, 0.5].iter().flat_map(|&a| {
        [-0.5f64, 0.5]
            .iter()
            .flat_map(move |&b| [-0.5f64, 0.5].map(move |c| [a, b, c]))
    }) {
        assert_vertex_at(&verts, corner);
    }
    // Every written curve point is on two box faces, on a face and a hole, or on two holes.
    let text = std::fs::read_to_string(dir.path().join("drilled.obj.polylines.txt")).unwrap();
    assert_eq!(text.lines().count(), 30);
    for line in text.lines() {
        let v: Vec<f64> = line
            .split_whitespace()
            .skip(1)
            .map(|t| t.parse().unwrap())
            .collect();
        for p in v.chunks(3) {
            let on_faces = p.iter().filter(|c| (c.abs() - 0.5).abs() < 1e-6).count();
            let on_holes = [(0, 1), (1, 2), (0, 2)]
                .iter()
                .filter(|&&(i, j)| ((p[i].powi(2) + p[j].powi(2)).sqrt() - 0.2).abs() < 1e-6)
                .count();
            assert!(on_faces + on_holes >= 2, "{p:?} is on no crease");
        }
    }
}

/// The report of meshing `expr` at the defaults in the box [-1.5, 1.5]³ into `out`.
fn in_box_of_3(expr: &str, out: &Path) -> Value {
    let args = ["--bbox", "-1.5,-1.5,-1.5,1.5,1.5,1.5"];
    json_ok(&implicit(expr, out, &args), expr)
}

/// Meshes `expr` as [`in_box_of_3`] does and asserts that the run is protected
/// ([`assert_protected`]), one component of genus 0, with `(curves, corners)` features.
fn protected_ball_in_box_of_3(expr: &str, out: &Path, features: (u64, u64)) {
    let run = in_box_of_3(expr, out);
    assert_protected(&run, expr);
    assert_eq!(
        (run["genus"].as_i64(), run["components"].as_i64()),
        (Some(0), Some(1)),
        "{expr}: {run}"
    );
    let f = &run["params"]["features"];
    assert_eq!(
        (f["curves"].as_u64(), f["corners"].as_u64()),
        (Some(features.0), Some(features.1)),
        "{expr}: {f}"
    );
}

/// Asserts that one of `verts` is at `corner` (within 1e-6).
fn assert_vertex_at(verts: &[[f64; 3]], corner: [f64; 3]) {
    let nearest = verts
        .iter()
        .map(|v| {
            (0..3)
                .map(|k| (v[k] - corner[k]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(f64::INFINITY, f64::min);
    assert!(nearest < 1e-6, "corner {corner:?} is no vertex ({nearest})");
}

/// The vertices of an OBJ file.
fn obj_vertices(path: &Path) -> Vec<[f64; 3]> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

#[test]
fn an_octahedron_from_a_sum_of_abs_keeps_its_edges_and_ends() {
    // Every crease of |x| + |y| + |z| = 1 is where a coordinate changes sign, so the
    // coverage witnesses near an edge lie inside its protecting balls, where insertions
    // are hidden: the coverage pass once proposed the same refused witness forever.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("octahedron.obj");
    protected_ball_in_box_of_3("abs(x) + abs(y) + abs(z) - 1", &out, (12, 6));
    let verts = obj_vertices(&out);
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let mut corner = [0.0; 3];
            corner[axis] = sign;
            assert_vertex_at(&verts, corner);
        }
    }
}

#[test]
fn a_sphere_cut_by_an_oblique_plane_keeps_its_rim() {
    // The balls along the rim circle are symmetric about its axis, so Voronoi edges of many
    // facets meet at one Voronoi vertex on the sphere's far pole; their crossings, computed
    // apart, differed in their last bits and came in as five vertices 1e-15 apart, whose
    // facets no refinement could shape: the protected run failed and the rim was dropped.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cut.obj");
    let run = in_box_of_3("max(x^2 + y^2 + z^2 - 1, x + y + z - 0.5)", &out);
    assert_protected(&run, "cut sphere");
    assert_eq!(run["protection"]["curves"], 1, "{run}");
    assert_eq!(run["genus"], 0, "{run}");
    let min = run["min_angle_deg"].as_f64().unwrap();
    assert!(min > 1.0, "{run}");
}

/// A lemon with two tips of half-angle 26.6° and no kink (`4 sqrt(x² + y²) + z² = 1`): its
/// tips are found as cone points, protected, and come out as vertices.
#[test]
fn cone_points_of_an_expression_are_output_vertices_at_the_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("lemon.obj");
    protected_ball_in_box_of_3("4 * sqrt(x^2 + y^2) + z^2 - 1", &out, (0, 2));
    let verts = obj_vertices(&out);
    assert_vertex_at(&verts, [0.0, 0.0, 1.0]);
    assert_vertex_at(&verts, [0.0, 0.0, -1.0]);
    let check = common::check(&out);
    assert_eq!(check["genus"], 0, "{check}");
}

/// The triangles (vertex indices, from 0) of an OBJ file of triangles.
fn obj_triangles(path: &Path) -> Vec<[usize; 3]> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter_map(|l| l.strip_prefix("f "))
        .map(|l| {
            let v: Vec<usize> = l
                .split_whitespace()
                .map(|t| t.split('/').next().unwrap().parse::<usize>().unwrap() - 1)
                .collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

/// The smallest angle of a triangle, in degrees.
fn min_angle_deg(p: [[f64; 3]; 3]) -> f64 {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    (0..3)
        .map(|k| {
            let (u, v) = (sub(p[(k + 1) % 3], p[k]), sub(p[(k + 2) % 3], p[k]));
            (dot(u, v) / (dot(u, u) * dot(v, v)).sqrt())
                .acos()
                .to_degrees()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_thin_cone_tip_gets_a_fan_of_a_few_wide_triangles() {
    // The spindle's tips have a half-angle of 16.7°, so the angles around each add up to
    // 104°. With balls as large as the size bound allows, the distance bound wanted many
    // points on the ring around each ball: fans of 8 and 6 triangles, the thinnest 7°. A ball
    // sized for a ring of three points gives three triangles of about 35° at the tip.
    let spindle = "max(sqrt(x^2+y^2) - 0.3*(1-abs(z)), abs(z) - 1)";
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("spindle.obj");
    let run = json_ok(
        &implicit(spindle, &out, &["--bbox", "-0.5,-0.5,-1.2,0.5,0.5,1.2"]),
        "spindle",
    );
    assert_protected(&run, "spindle");
    assert_eq!(run["genus"], 0, "{run}");
    let verts = obj_vertices(&out);
    let triangles = obj_triangles(&out);
    for tip in [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]] {
        assert_vertex_at(&verts, tip);
        let at = (0..verts.len())
            .min_by(|&a, &b| {
                let d = |v: [f64; 3]| (0..3).map(|k| (v[k] - tip[k]).powi(2)).sum::<f64>();
                d(verts[a]).total_cmp(&d(verts[b]))
            })
            .unwrap();
        let fan: Vec<f64> = triangles
            .iter()
            .filter(|t| t.contains(&at))
            .map(|t| min_angle_deg(t.map(|i| verts[i])))
            .collect();
        assert!((3..=4).contains(&fan.len()), "tip {tip:?}: fan {fan:?}");
        assert!(fan.iter().all(|&a| a >= 20.0), "tip {tip:?}: fan {fan:?}");
    }
}

#[test]
fn an_angle_needs_a_tree_or_an_expression_and_delsmsurf2_has_no_protection() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.obj");
    let err = assert_error(
        &implicit("tanglecube", &out, &["--features", "60"]),
        2,
        "a built-in that is no tree, with an angle",
    );
    assert!(err.contains("--features"), "{err}");
    let err = assert_error(
        &implicit(
            "cube-minus-sphere",
            &out,
            &["--algo", "delsmsurf2", "--features", "60"],
        ),
        2,
        "delsmsurf2 with features",
    );
    assert!(err.contains("delsmsurf2"), "{err}");
    assert!(!out.exists());
}

#[test]
fn a_thin_walled_cup_keeps_its_balls_clear_of_the_other_wall() {
    // A cup of radius 0.5 with a wall 0.01 thick and a floor 0.05 thick: the floor's inner
    // crease is 0.01 from the outer wall but 0.05 from the nearest other crease. Balls sized
    // by the other creases alone (radius 0.019) reached through the wall: the run stopped
    // with 61 defects, and sealing left triangles of 3° away from the balls.
    let cup = "max(max(sqrt(x^2+y^2)-0.5, abs(z)-0.5), -max(sqrt(x^2+y^2)-0.49, abs(z-0.55)-0.5))";
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cup.obj");
    let run = json_ok(
        &implicit(cup, &out, &["--bbox", "-0.6,-0.6,-0.6,0.6,0.6,0.6"]),
        "thin-walled cup",
    );
    assert_protected(&run, "thin-walled cup");
    assert_eq!(run["sealed"], Value::Null, "{run}");
    assert_eq!(run["genus"], 0, "{run}");
    assert_eq!(run["components"], 1, "{run}");
    // The rim's two circles and the outer bottom and inner floor circles.
    assert_eq!(run["protection"]["curves"], 4, "{run}");
}
