//! End-to-end meshing runs of the built binary, checked back through `surfmesh check`.

mod common;

use std::ffi::OsStr;
use std::path::Path;
use std::process::Output;

use common::*;
use serde_json::Value;

const FORMATS: [&str; 6] = ["obj", "glb", "gltf", "ply", "off", "stl"];

fn b(v: &Value, k: &str) -> bool {
    v[k].as_bool()
        .unwrap_or_else(|| panic!("{k} missing in {v}"))
}

fn assert_good_mesh(v: &Value, what: &str) {
    assert!(b(v, "closed"), "{what}: not closed: {v}");
    assert!(b(v, "manifold"), "{what}: not manifold: {v}");
    assert!(v["vertices"].as_u64().unwrap() >= 4, "{what}: {v}");
}

fn built_ins() -> Vec<String> {
    let o = surfmesh(["implicit", "--list"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let names: Vec<String> = stdout(&o)
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(String::from))
        .collect();
    for must in ["sphere", "torus", "genus2", "tanglecube"] {
        assert!(
            names.iter().any(|n| n == must),
            "{must} missing from --list: {names:?}"
        );
    }
    names
}

/// `surfmesh implicit SURFACE -o OUT ARGS...`.
fn implicit(surface: &str, out: &Path, args: &[&str]) -> Output {
    let mut all: Vec<&OsStr> = vec![
        "implicit".as_ref(),
        surface.as_ref(),
        "-o".as_ref(),
        out.as_os_str(),
    ];
    all.extend(args.iter().map(OsStr::new));
    surfmesh(all)
}

/// `surfmesh remesh INPUT -o OUT ARGS...`.
fn remesh(input: &Path, out: &Path, args: &[&str]) -> Output {
    let mut all: Vec<&OsStr> = vec![
        "remesh".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ];
    all.extend(args.iter().map(OsStr::new));
    surfmesh(all)
}

/// Asserts the JSON report of a run stopped early says so, and that its output was still written.
fn assert_incomplete(run: &Value, out: &Path, what: &str) {
    assert_eq!(run["complete"], false, "{what}: {run}");
    assert!(run["stop_reason"].is_string(), "{what}: {run}");
    assert!(
        out.exists(),
        "{what}: the incomplete output is still written"
    );
}

/// Expected genus and components of the built-ins whose topology a coarse run must get.
fn expected_topology(name: &str) -> Option<(i64, u64)> {
    Some(match name {
        "sphere" | "sdf-sphere" | "box" | "rounded-box" | "capsule" | "cylinder" => (0, 1),
        "torus" | "sdf-torus" => (1, 1),
        "genus2" => (2, 1),
        "tanglecube" => (5, 1),
        "three-spheres" => (0, 3),
        // The cube's 12 edges around one cavity open through the 6 faces.
        "cube-minus-sphere" => (5, 1),
        _ => return None,
    })
}

/// Built-ins with sharp edges where the mesher may not meet every criterion within the
/// vertex budget. For them the CLI contract is still checked: bounded time, and an
/// incomplete run says so (exit code 3, `complete: false`, a `stop_reason`) instead of
/// passing for a finished mesh. Empty since the creases of the SDF built-ins are
/// protected (cube-minus-sphere was here).
const SHARP: &[&str] = &[];

#[test]
fn every_built_in_surface() {
    let dir = tempfile::tempdir().unwrap();
    for name in built_ins() {
        let out = dir.path().join(format!("{name}.obj"));
        let mut args = vec!["--size", "5%", "--max-vertices", "20000", "--json"];
        // A distance bound makes the edges of the cylinder refine without end.
        if name != "cylinder" && !SHARP.contains(&name.as_str()) {
            args.extend(["--distance", "0.5%"]);
        }
        let o = implicit(&name, &out, &args);
        if SHARP.contains(&name.as_str()) && o.status.code() == Some(3) {
            assert_incomplete(&one_json(&o, &name), &out, &name);
            continue;
        }
        let run = json_ok(&o, &name);
        assert!(b(&run, "complete"), "{name}: {run}");
        assert_good_mesh(&run, &name);
        for k in [
            "vertices",
            "faces",
            "seconds",
            "genus",
            "components",
            "min_angle_deg",
            "stop_reason",
            "insertions",
            "max_radius_edge",
        ] {
            assert!(run.get(k).is_some(), "{name}: {k} missing: {run}");
        }
        // Triangles at protecting balls are exempt from the angle bound.
        let min_angle = match run.get("protection") {
            Some(p) if p.is_object() => &p["min_angle_away_from_balls_deg"],
            _ => &run["min_angle_deg"],
        };
        if run["skipped_below_min_size"] == 0 {
            assert!(min_angle.as_f64().unwrap() >= 29.9, "{name}: {run}");
        }
        let chk = check(&out);
        assert_good_mesh(&chk, &name);
        assert_eq!(chk["genus"], run["genus"], "{name}");
        assert_eq!(chk["orientation"], "outward", "{name}");
        if let Some((genus, components)) = expected_topology(&name) {
            assert_eq!(chk["genus"].as_i64(), Some(genus), "{name}: {chk}");
            assert_eq!(
                chk["components"].as_u64(),
                Some(components),
                "{name}: {chk}"
            );
        }
    }
}

#[test]
fn implicit_expression_and_distance_check() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ball.ply");
    let o = surfmesh([
        "implicit",
        "x^2 + y^2 + z^2 - 1",
        "--bbox",
        "-1.5,-1.5,-1.5,1.5,1.5,1.5",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "0.15",
        "--distance",
        "0.01",
        "--json",
    ]);
    let run = json_ok(&o, "expression");
    assert_good_mesh(&run, "expression");
    assert_eq!(run["genus"].as_i64(), Some(0));
    let o = surfmesh([
        "check",
        out.to_str().unwrap(),
        "--implicit",
        "sphere",
        "--json",
        "--samples",
        "3000",
    ]);
    let chk = json_ok(&o, "check --implicit");
    let d = &chk["distance"];
    let h = d["hausdorff"].as_f64().unwrap();
    assert!(h > 0.0 && h < 0.05, "Hausdorff to the unit sphere: {d}");
    assert!(d["rms"].as_f64().unwrap() <= h);
    assert!(d["hausdorff_relative"].as_f64().unwrap() < 0.02, "{d}");
}

/// Remeshes `model` to every format, reads each output back through `check` and, for
/// one of them, measures the distance to the input.
fn remesh_model(model: &str, genus: i64) {
    let dir = tempfile::tempdir().unwrap();
    let input = meshes().join(model);
    let input_check = check(&input);
    assert_eq!(
        input_check["genus"].as_i64(),
        Some(genus),
        "{model}: {input_check}"
    );
    for ext in FORMATS {
        let out = dir.path().join(format!("out.{ext}"));
        let o = remesh(
            &input,
            &out,
            &["--size", "3%", "--distance", "0.3%", "--json"],
        );
        let run = json_ok(&o, &format!("{model} -> {ext}"));
        assert!(b(&run, "complete"), "{model} -> {ext}: {run}");
        assert_good_mesh(&run, model);
        assert!(run["input_report"].is_object(), "{run}");
        let chk = check(&out);
        assert_good_mesh(&chk, &format!("{model} -> {ext}"));
        assert_eq!(
            chk["genus"].as_i64(),
            Some(genus),
            "{model} -> {ext}: {chk}"
        );
        assert_eq!(
            chk["components"].as_u64(),
            Some(1),
            "{model} -> {ext}: {chk}"
        );
        assert_eq!(chk["vertices"], run["vertices"], "{model} -> {ext}");
        assert_eq!(chk["faces"], run["faces"], "{model} -> {ext}");
    }
    let out = dir.path().join("out.obj");
    let o = surfmesh([
        "check".as_ref(),
        out.as_os_str(),
        "--reference".as_ref(),
        input.as_os_str(),
        "--samples".as_ref(),
        "3000".as_ref(),
        "--json".as_ref(),
    ]);
    let chk = json_ok(&o, "check --reference");
    let rel = chk["distance"]["hausdorff_relative"].as_f64().unwrap();
    assert!(
        rel > 0.0 && rel < 0.03,
        "{model}: relative Hausdorff {rel}: {chk}"
    );
}

#[test]
fn remesh_spot() {
    remesh_model("spot.obj", 0);
}

#[test]
fn remesh_rocker_arm() {
    remesh_model("rocker-arm.obj", 1);
}

#[test]
fn remesh_fandisk() {
    remesh_model("fandisk.obj", 0);
}

#[test]
fn glb_round_trip_and_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("torus.glb");
    // No size options at all: the documented defaults apply.
    let o = implicit("torus", &glb, &["--json", "--size", "5%"]);
    let run = json_ok(&o, "torus.glb");
    assert_eq!(run["genus"].as_i64(), Some(1));
    // The GLB written is a valid remesh input; remeshing it again keeps the topology.
    let obj = dir.path().join("again.obj");
    let o = remesh(&glb, &obj, &["--json"]);
    let again = json_ok(&o, "remesh torus.glb");
    assert_eq!(again["params"]["defaults_used"], true, "{again}");
    assert_eq!(again["genus"].as_i64(), Some(1), "{again}");
    let chk = check(&obj);
    assert_good_mesh(&chk, "again.obj");
    let chk_glb = check(&glb);
    assert_eq!(chk_glb["vertices"], run["vertices"]);
    assert_eq!(chk_glb["faces"], run["faces"]);
}

#[test]
fn human_summary_and_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.off");
    let o = implicit("sphere", &out, &["--size", "10%"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("wrote") && text.contains("closed") && text.contains("genus 0"),
        "{text}"
    );
    let o = implicit("sphere", &out, &["--size", "10%", "--quiet"]);
    assert!(o.status.success());
    assert!(
        stdout(&o).is_empty() && stderr(&o).is_empty(),
        "--quiet prints nothing"
    );
    let o = surfmesh(["check", out.to_str().unwrap()]);
    assert!(stdout(&o).contains("genus: 0"), "{}", stdout(&o));
    assert!(Path::new(&out).exists());
}

#[test]
fn vertex_budget_marks_incomplete() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.obj");
    let o = implicit(
        "torus",
        &out,
        &["--size", "0.5%", "--max-vertices", "300", "--json"],
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert_incomplete(&one_json(&o, "budget"), &out, "budget");
}

#[test]
fn open_bunny_with_allow_open() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bunny.ply");
    let input = meshes().join("stanford-bunny.obj");
    let o = remesh(&input, &out, &["--allow-open", "--size", "3%", "--json"]);
    let run = json_ok(&o, "bunny --allow-open");
    assert!(b(&run, "complete"), "{run}");
    assert!(b(&run, "manifold"), "{run}");
    assert!(!b(&run, "closed"), "the holes stay open: {run}");
    assert_eq!(run["params"]["allow_open"], true);
    assert_eq!(run["input_report"]["boundary_loops"], 5, "{run}");
    let chk = check(&out);
    assert!(b(&chk, "manifold"), "{chk}");
    assert!(chk["boundary_loops"].as_u64().unwrap() >= 1, "{chk}");
    assert_eq!(chk["components"], 1, "{chk}");
    assert_eq!(chk["orientation"], "consistent", "{chk}");
}

#[test]
fn an_open_tube_keeps_its_two_rims_and_no_hole_between() {
    // A tube of 48 long slivers (as trimesh writes a cylinder without its caps): the
    // restricted Delaunay triangulation once left out one facet in the middle, and its three
    // vertices were taken for boundary vertices: a third boundary loop, reported complete.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("tube.obj");
    let mut obj = String::new();
    for i in 0..48 {
        let a = std::f64::consts::TAU * i as f64 / 48.0;
        for z in [-1.0, 1.0] {
            obj += &format!("v {:.8} {:.8} {z:.8}\n", 0.5 * a.cos(), 0.5 * a.sin());
        }
    }
    for i in 0..48 {
        let (a, b) = (2 * i + 1, 2 * ((i + 1) % 48) + 1);
        obj += &format!("f {a} {b} {}\nf {} {b} {}\n", a + 1, a + 1, b + 1);
    }
    std::fs::write(&input, obj).unwrap();
    let out = dir.path().join("tube-out.obj");
    let args = ["--allow-open", "--input", "exact", "--json"];
    let run = json_ok(&remesh(&input, &out, &args), "open tube");
    assert!(b(&run, "complete"), "{run}");
    assert_eq!(run["input_report"]["boundary_loops"], 2, "{run}");
    let chk = check(&out);
    assert!(b(&chk, "manifold"), "{chk}");
    assert_eq!(chk["boundary_loops"], 2, "{chk}");
    assert_eq!(chk["components"], 1, "{chk}");
    // Both rims are protected boundary curves, kept whole.
    assert_eq!(run["protection"]["curves"], 2, "{run}");
    assert_eq!(run["protection"]["links_missing"], 0, "{run}");
}

#[test]
fn delsmsurf2_on_built_ins() {
    let dir = tempfile::tempdir().unwrap();
    for (name, genus) in [("sphere", 0), ("torus", 1)] {
        let out = dir.path().join(format!("{name}.glb"));
        let o = implicit(name, &out, &["--algo", "delsmsurf2", "--json"]);
        let run = json_ok(&o, &format!("delsmsurf2 {name}"));
        assert_eq!(run["params"]["algorithm"], "delsmsurf2");
        assert!(b(&run, "complete"), "{name}: {run}");
        let chk = check(&out);
        assert_good_mesh(&chk, name);
        assert_eq!(chk["genus"].as_i64(), Some(genus), "{name}: {chk}");
    }
}

#[test]
fn lfs_relative_size() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("torus.off");
    let o = implicit("torus", &out, &["--eps", "0.4", "--json"]);
    let run = json_ok(&o, "--eps");
    assert_eq!(run["params"]["eps"], 0.4);
    assert!(run["params"]["size"].is_null(), "{run}");
    assert!(b(&run, "complete"), "{run}");
    assert_eq!(check(&out)["genus"].as_i64(), Some(1));
    // --eps and --size together: the smaller bound wins, so more vertices than --eps alone.
    let o = implicit("torus", &out, &["--eps", "0.4", "--size", "1.5%", "--json"]);
    let both = json_ok(&o, "--eps --size");
    assert!(
        both["vertices"].as_u64() > run["vertices"].as_u64(),
        "{both} vs {run}"
    );
}

#[test]
fn a_mesh_remeshed_into_another_topology_is_reported_incomplete() {
    // A torus of tube radius 0.02 as a mesh (genus 1): at a size four times the tube's radius
    // the sampling joins the tube across (genus 0), which the input's own topology shows.
    let dir = tempfile::tempdir().unwrap();
    let torus = dir.path().join("thin-torus.obj");
    let o = implicit(
        "sqrt((sqrt(x^2+y^2)-1)^2+z^2)-0.02",
        &torus,
        &["--bbox", "-1.1,-1.1,-0.1,1.1,1.1,0.1", "--size", "0.012"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.path().join("out.obj");
    let coarse = remesh(&torus, &out, &["--size", "0.08", "--json"]);
    assert_eq!(coarse.status.code(), Some(3), "{}", stderr(&coarse));
    let run = one_json(&coarse, "thin torus, coarse");
    assert_incomplete(&run, &out, "thin torus, coarse");
    assert_eq!(run["topology_matches_input"], false, "{run}");
    assert!(
        run["stop_reason"]
            .as_str()
            .unwrap()
            .contains("input genus 1"),
        "{run}"
    );
    // Fine enough, the same input keeps its genus, and the report says it was checked.
    let fine = json_ok(
        &remesh(&torus, &out, &["--size", "0.03", "--json"]),
        "thin torus",
    );
    assert_eq!(fine["complete"], true, "{fine}");
    assert_eq!(fine["topology_matches_input"], true, "{fine}");
    assert_eq!(fine["genus"], 1, "{fine}");
}

/// Two 20-unit boxes a quarter unit apart (five minimum sizes at the defaults), written out as
/// an OBJ of 24 triangles. Not `mesh::TriMesh::cuboid`: with its diagonals the old clearance
/// test happened to pass; these are the faces of the sweep's file that failed (checked: this
/// test fails with the old rule).
fn two_boxes_apart(gap: f64) -> String {
    let mut obj = String::new();
    for x0 in [0.0, 20.0 + gap] {
        for i in 0..8 {
            let (x, y, z) = (
                x0 + 20.0 * (i >> 2) as f64,
                20 * ((i >> 1) & 1),
                20 * (i & 1),
            );
            obj += &format!("v {x} {y} {z}\n");
        }
    }
    for base in [0, 8] {
        for [a, b, c] in [
            [1, 2, 4],
            [1, 4, 3],
            [5, 7, 8],
            [5, 8, 6],
            [1, 5, 6],
            [1, 6, 2],
            [3, 4, 8],
            [3, 8, 7],
            [1, 3, 7],
            [1, 7, 5],
            [2, 6, 8],
            [2, 8, 4],
        ] {
            obj += &format!("f {} {} {}\n", a + base, b + base, c + base);
        }
    }
    obj
}

#[test]
fn two_boxes_a_few_minimum_sizes_apart_keep_their_edges_at_the_defaults() {
    // The faces of the boxes' hull are flat; the ball centers along their edges are a few ulps
    // off the plane, so the slivers on the face have circumcenters 1e16 away. Their dual
    // segments were once taken for clear of the surface by rounding: holes inside the far box's
    // faces, and the protection abandoned.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("boxes.obj");
    std::fs::write(&input, two_boxes_apart(0.25)).unwrap();
    let out = dir.path().join("out.obj");
    let run = json_ok(&remesh(&input, &out, &["--json"]), "two boxes");
    assert_eq!(run["complete"], true, "{run}");
    assert_good_mesh(&run, "two boxes");
    assert_eq!(
        (run["genus"].as_i64(), run["components"].as_u64()),
        (Some(0), Some(2))
    );
    let p = &run["protection"];
    assert!(p["abandoned"].is_null(), "{p}");
    assert_eq!(
        (p["curves"].as_u64(), p["corners"].as_u64()),
        (Some(24), Some(16)),
        "{p}"
    );
    assert_eq!(
        (p["links_missing"].as_u64(), p["corners_missing"].as_u64()),
        (Some(0), Some(0))
    );
    let check = check(&out);
    assert_eq!(
        (check["genus"].as_i64(), check["components"].as_u64()),
        (Some(0), Some(2)),
        "{check}"
    );
}

#[test]
fn a_disc_thinner_than_the_minimum_size_is_refused_before_refinement_with_the_fix() {
    // 0.002 thick: the two faces cannot be told apart at the minimum size (0.0068 here, and
    // 0.0034 at the defaults). Refinement to the minimum size over the whole disc ended with
    // three specks of it (60 triangles, once reported complete; later reported incomplete
    // after 4.6 s, and 169 s at the defaults): now refused before it starts.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("disc.obj");
    for min_size in [&["--min-size", "0.2%"][..], &[]] {
        let mut args = vec!["--bbox=-1.2,-1.2,-0.2,1.2,1.2,0.2", "--json"];
        args.extend_from_slice(min_size);
        let o = implicit("max(sqrt(x^2+y^2)-1, abs(z)-0.001)", &out, &args);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let error = one_json(&o, "thin disc")["error"]
            .as_str()
            .unwrap()
            .to_owned();
        assert!(
            error.contains("thinner than the minimum size")
                && error.contains("a median 2.000e-3 apart")
                && error.contains("lower --min-size to 1.000e-3"),
            "{error}"
        );
        assert!(!out.exists(), "no output for a refused run");
    }
    // Below half the gap it is meshed (not refused; stopped here by the vertex budget).
    let o = implicit(
        "max(sqrt(x^2+y^2)-1, abs(z)-0.001)",
        &out,
        &[
            "--bbox=-1.2,-1.2,-0.2,1.2,1.2,0.2",
            "--min-size",
            "0.001",
            "--max-vertices",
            "2000",
            "--json",
        ],
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(out.exists());
}
