//! Inputs as other tools write them: remeshed after a tolerant weld and the
//! repairs, with the report saying what was done.

mod common;

use std::fmt::Write as _;

use common::{assert_error, json_ok, surfmesh};

/// `surfmesh remesh INPUT -o OUT EXTRA...`.
fn remesh(input: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let mut args: Vec<&std::ffi::OsStr> = vec![
        "remesh".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ];
    args.extend(extra.iter().map(std::ffi::OsStr::new));
    surfmesh(args)
}

/// A UV sphere written as a soup: every face has its own three vertex copies,
/// each moved by up to `jitter` of the bounding-box diagonal (as CAD exports
/// round each copy on its own), and every third face reversed.
fn jittered_soup(jitter: f64) -> String {
    let (nu, nv) = (16u32, 8u32);
    let mut p = vec![[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
    for i in 1..nv {
        let th = std::f64::consts::PI * i as f64 / nv as f64;
        for j in 0..nu {
            let ph = std::f64::consts::TAU * j as f64 / nu as f64;
            p.push([th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]);
        }
    }
    let ring = |i: u32, j: u32| (2 + (i - 1) * nu + (j % nu)) as usize;
    let mut t = Vec::new();
    for j in 0..nu {
        t.push([0, ring(1, j), ring(1, j + 1)]);
        t.push([1, ring(nv - 1, j + 1), ring(nv - 1, j)]);
    }
    for i in 1..nv - 1 {
        for j in 0..nu {
            t.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            t.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
    let diag = 2.0 * 3f64.sqrt();
    let mut s = format!("OFF\n{} {} 0\n", 3 * t.len(), t.len());
    let mut k = 0u64;
    for f in &t {
        for &i in f {
            k += 1;
            // A deterministic offset in [-1, 1] per coordinate.
            let off = |c: u64| ((k * 7919 + c * 104729) % 2001) as f64 / 1000.0 - 1.0;
            let q: Vec<f64> = (0..3)
                .map(|c| p[i][c] + jitter * diag * off(c as u64))
                .collect();
            writeln!(s, "{:.17e} {:.17e} {:.17e}", q[0], q[1], q[2]).unwrap();
        }
    }
    for (f, _) in t.iter().enumerate() {
        let (a, b, c) = (3 * f, 3 * f + 1, 3 * f + 2);
        if f % 3 == 0 {
            writeln!(s, "3 {a} {c} {b}").unwrap();
        } else {
            writeln!(s, "3 {a} {b} {c}").unwrap();
        }
    }
    s
}

#[test]
fn a_jittered_inconsistent_soup_is_welded_repaired_and_remeshed() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("soup.off");
    std::fs::write(&input, jittered_soup(1e-13)).unwrap();
    let out = dir.path().join("out.obj");
    let v = json_ok(&remesh(&input, &out, &["--json"]), "remesh of the soup");
    assert_eq!(v["complete"], true, "{v}");
    assert_eq!(v["closed"], true, "{v}");
    assert_eq!(v["genus"], 0, "{v}");
    let r = &v["input_report"];
    assert!(
        r["read"]["merged_within_tolerance"].as_u64().unwrap() > 0,
        "{r}"
    );
    assert!(r["faces_reoriented"].as_u64().unwrap() > 0, "{r}");

    // An exact weld leaves the copies apart: refused as open, with a hint.
    let o = remesh(&input, &out, &["--weld-tolerance", "0", "--input", "exact"]);
    let err = assert_error(&o, 2, "exact weld");
    assert!(err.contains("open") && err.contains("hint"), "{err}");
}

#[test]
fn an_open_sheet_has_no_solid_to_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("sheet.obj");
    std::fs::write(
        &input,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n",
    )
    .unwrap();
    let out = dir.path().join("out.obj");
    let o = remesh(&input, &out, &["--input", "solid"]);
    let err = assert_error(&o, 2, "solid of an open sheet");
    assert!(
        err.contains("encloses no volume") && err.contains("--allow-open"),
        "{err}"
    );
    assert!(!out.exists(), "no output is written");
}

#[test]
fn a_wavy_open_sheet_is_refused_as_enclosing_almost_no_volume() {
    // z = 0.15 sin(3x) cos(2y) over a 40 × 40 grid: its winding number crosses 1/2 by a
    // little in its concave bends, so its solid is not empty, only slivers (meshing them gave
    // genus 19 in 13 components after 36 s).
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("wavy.obj");
    let n = 40;
    let mut obj = String::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (
                i as f64 / n as f64 * 2.0 - 1.0,
                j as f64 / n as f64 * 2.0 - 1.0,
            );
            let z = 0.15 * (3.0 * x).sin() * (2.0 * y).cos();
            obj.push_str(&format!("v {x} {y} {z}\n"));
        }
    }
    for j in 0..n {
        for i in 0..n {
            let v = |a: usize, b: usize| 1 + a + (n + 1) * b;
            let (a, b, c, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
            obj.push_str(&format!("f {a} {b} {c}\nf {a} {c} {d}\n"));
        }
    }
    std::fs::write(&input, obj).unwrap();
    let out = dir.path().join("out.obj");
    let o = remesh(&input, &out, &[]);
    let err = assert_error(&o, 2, "solid of a wavy sheet");
    assert!(
        err.contains("encloses almost no volume") && err.contains("--allow-open"),
        "{err}"
    );
    assert!(!out.exists(), "no output is written");
    // As the hint says, it is a surface with boundary.
    let o = remesh(&input, &out, &["--allow-open", "--input", "exact"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A unit cube with its low corner at `lo` (12 triangles, outward).
fn unit_cube(lo: [f64; 3]) -> mesh::TriMesh {
    let lo = glam::DVec3::from_array(lo);
    mesh::TriMesh::cuboid(lo, lo + glam::DVec3::ONE)
}

/// Writes `parts` to `path` as one soup (the cubes are not merged).
fn write_soup(path: &std::path::Path, parts: &[mesh::TriMesh]) {
    let mut soup = mesh::TriMesh::new(Vec::new(), Vec::new());
    for part in parts {
        let o = soup.positions.len() as u32;
        soup.positions.extend(&part.positions);
        soup.triangles
            .extend(part.triangles.iter().map(|t| t.map(|v| v + o)));
    }
    meshio::write_mesh(path, &soup).unwrap();
}

/// Two unit cubes overlapping at a corner.
fn overlapping_cubes() -> [mesh::TriMesh; 2] {
    [unit_cube([0.0, 0.0, 0.0]), unit_cube([0.5, 0.3, 0.4])]
}

#[test]
fn the_solid_of_overlapping_cubes_protects_its_creases_by_default() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("cubes.obj");
    write_soup(&input, &overlapping_cubes());
    let out = dir.path().join("out.obj");
    let run = |extra: &[&str]| {
        remesh(
            &input,
            &out,
            &[&["--input", "solid", "--json"], extra].concat(),
        )
    };
    let o = run(&["--write-features"]);
    let r = json_ok(&o, "protected solid of two cubes");
    let f = &r["params"]["features"];
    assert_eq!(f["creases_of"], "winding_number_solid", "{f}");
    assert_eq!(f["source"], "angle 60");
    // 12 + 12 cube edges less the 6 parts inside the other cube's box, split where they
    // enter it, plus the crossing loop's pieces: many curves, 20 corners.
    assert_eq!(f["corners"], 20, "{f}");
    assert!(f["crossing_pieces"].as_u64().unwrap() > 0, "{f}");
    assert_eq!(f["contact_pieces"], 0, "{f}");
    assert!(
        r["protection"]["balls"].as_u64().unwrap() > 0,
        "{}",
        r["protection"]
    );
    // The protected run itself completed (no fallback to an unprotected one).
    assert!(
        r["protection"]["abandoned"].is_null(),
        "{}",
        r["protection"]
    );
    assert_eq!(r["input_report"]["meshed_as"], "winding_number_solid");
    assert!(
        r["complete"].as_bool().unwrap() && r["closed"].as_bool().unwrap(),
        "{r}"
    );
    let mut polylines = out.as_os_str().to_owned();
    polylines.push(".polylines.txt");
    assert!(std::path::Path::new(&polylines).exists());
    // --features off is honoured.
    let off = json_ok(&run(&["--features", "off"]), "unprotected solid");
    assert_eq!(off["params"]["features"]["source"], "off");
    assert!(off["protection"].is_null());
}

#[test]
fn auto_is_the_default_clean_input_is_meshed_exactly_and_dirty_as_the_solid() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("cubes.obj");
    write_soup(&input, &overlapping_cubes());
    let out = dir.path().join("out.obj");
    let dirty = json_ok(
        &remesh(&input, &out, &["--json"]),
        "overlapping cubes, default input mode",
    );
    assert_eq!(dirty["input_report"]["meshed_as"], "winding_number_solid");
    assert!(dirty["input_report"]["solid_because"].is_string());
    assert!(dirty["complete"].as_bool().unwrap() && dirty["closed"].as_bool().unwrap());
    // One cube alone is clean: the surface itself, with its input edges as features.
    let one = dir.path().join("cube.obj");
    write_soup(&one, &overlapping_cubes()[..1]);
    let clean = json_ok(
        &remesh(&one, &out, &["--json"]),
        "one cube, default input mode",
    );
    assert_eq!(clean["input_report"]["meshed_as"], "surface");
    assert!(clean["params"]["features"]["creases_of"].is_null());
    assert_eq!(clean["params"]["features"]["curves"], 12);
}

#[test]
fn two_spheres_a_hair_apart_are_sealed_closed_and_the_report_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let sphere = dir.path().join("sphere.obj");
    let o = surfmesh([
        "implicit".as_ref(),
        "sphere".as_ref(),
        "--size".as_ref(),
        "0.03".as_ref(),
        "-o".as_ref(),
        sphere.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let one = meshio::read_mesh(&sphere).unwrap();
    let extent = one.positions.iter().map(|p| p.x).fold(f64::MIN, f64::max);
    // The second copy 1e-4 away: far below the default minimum size (1e-3 of the diagonal).
    // Two disjoint closed spheres are a clean input, meshed as the surface itself: sealing
    // serves exact mesh surfaces as well as winding-number solids.
    let mut other = one.clone();
    for p in &mut other.positions {
        p.x += 2.0 * extent + 1e-4;
    }
    let input = dir.path().join("two.obj");
    write_soup(&input, &[one, other]);
    let out = dir.path().join("out.obj");
    let run = remesh(&input, &out, &["--json"]);
    // Sealing joins the spheres where they nearly touch: one component where the input has
    // two, so the run is not complete (exit code 3), and says why.
    assert_eq!(run.status.code(), Some(3), "{}", common::stderr(&run));
    let r = common::one_json(&run, "two spheres a hair apart");
    assert_eq!(r["complete"], false, "{r}");
    assert_eq!(r["topology_matches_input"], false, "{r}");
    assert_eq!(r["components"], 1, "{r}");
    let why = r["stop_reason"].as_str().unwrap();
    assert!(why.contains("--min-size"), "{why}");
    assert!(
        r["closed"].as_bool().unwrap() && r["manifold"].as_bool().unwrap(),
        "{r}"
    );
    let sealed = &r["sealed"];
    assert!(
        sealed["triangles_changed"].as_u64().unwrap() > 0,
        "{sealed}"
    );
    assert!(
        sealed["reason"].as_str().unwrap().contains("manifold"),
        "{sealed}"
    );
    // The output checks out independently: closed, manifold, no self-intersections.
    let report = common::check(&out);
    assert_eq!(report["self_intersecting_pairs"], 0, "{report}");
    assert!(report["closed"].as_bool().unwrap() && report["manifold"].as_bool().unwrap());
    // Human mode says it in one warning line.
    let human = remesh(&input, &out, &[]);
    assert_eq!(human.status.code(), Some(3));
    let text = common::stdout(&human) + &common::stderr(&human);
    assert!(
        text.contains("warning: sealed from the tetrahedra"),
        "{text}"
    );
}

/// A 2 × 1 × 1 box whose top face is a 4 × 4 grid of squares (two triangles each) while
/// its side faces are two triangles each: the top rim's 12 grid vertices touch the sides'
/// edges without being their vertices (T-junctions), as when an editor or a CAD exporter
/// subdivides one face alone.
fn box_with_a_finer_top() -> mesh::TriMesh {
    let (sx, n) = (2.0, 4usize);
    let mut m = mesh::TriMesh::cuboid(glam::DVec3::ZERO, glam::DVec3::new(sx, 1.0, 1.0));
    // Drop the two top triangles (all three vertices at z = 1).
    m.triangles
        .retain(|t| !t.iter().all(|&v| m.positions[v as usize].z == 1.0));
    let mut grid = |i: usize, j: usize| {
        let p = glam::DVec3::new(sx * i as f64 / n as f64, j as f64 / n as f64, 1.0);
        match m.positions.iter().position(|&q| q == p) {
            Some(v) => v as u32,
            None => {
                m.positions.push(p);
                (m.positions.len() - 1) as u32
            }
        }
    };
    let mut top = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (
                grid(i, j),
                grid(i + 1, j),
                grid(i + 1, j + 1),
                grid(i, j + 1),
            );
            // Outward (+z): counter-clockwise seen from above.
            top.push([a, b, c]);
            top.push([a, c, d]);
        }
    }
    m.triangles.extend(top);
    m
}

#[test]
fn t_junctions_are_split_and_the_part_is_meshed_as_the_surface_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("box.obj");
    meshio::write_mesh(&input, &box_with_a_finer_top()).unwrap();
    let out = dir.path().join("out.obj");
    let v = json_ok(&remesh(&input, &out, &["--json"]), "box with T-junctions");
    let r = &v["input_report"];
    assert_eq!(r["read"]["t_junction_vertices"], 12, "{r}");
    assert_eq!(r["meshed_as"], "surface", "{r}");
    assert!(
        v["complete"].as_bool().unwrap() && v["closed"].as_bool().unwrap(),
        "{v}"
    );
    assert_eq!(v["genus"], 0, "{v}");
    // The box's own creases, not the rim pieces between T-vertices: 12 edges, 8 corners.
    assert_eq!(v["params"]["features"]["curves"], 12, "{v}");
    assert_eq!(v["params"]["features"]["corners"], 8, "{v}");
    let mesh = meshio::read_mesh(&out).unwrap();
    for corner in
        mesh::TriMesh::cuboid(glam::DVec3::ZERO, glam::DVec3::new(2.0, 1.0, 1.0)).positions
    {
        let nearest = mesh
            .positions
            .iter()
            .map(|p| p.distance(corner))
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-9,
            "corner {corner} is {nearest} from the output"
        );
    }
    // An explicit weld tolerance is the whole repair: the T-junctions stay, and the input
    // is meshed as a dirty soup's solid.
    let exact = json_ok(
        &remesh(&input, &out, &["--json", "--weld-tolerance", "0"]),
        "box with T-junctions, no repair",
    );
    assert_eq!(exact["input_report"]["read"]["t_junction_vertices"], 0);
    assert_eq!(exact["input_report"]["meshed_as"], "winding_number_solid");
}

/// A coarse unit-sphere mesh whose faces with `x > 0.3` are split in four, the new edge
/// midpoints pushed out onto the sphere: where a split face meets an unsplit one, the
/// midpoint leaves the unsplit face's edge, and a thin crack opens (a graded mesh written
/// by a tool that refines and projects without mending its neighbours).
fn sphere_with_projected_t_junctions(dir: &std::path::Path) -> mesh::TriMesh {
    let coarse = dir.join("coarse.obj");
    let o = surfmesh([
        "implicit".as_ref(),
        "sphere".as_ref(),
        "--size".as_ref(),
        "0.4".as_ref(),
        "-o".as_ref(),
        coarse.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let m = meshio::read_mesh(&coarse).unwrap();
    let mut positions = m.positions.clone();
    let mut mid = std::collections::HashMap::new();
    let mut midpoint = |a: u32, b: u32, positions: &mut Vec<glam::DVec3>| {
        *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let p = 0.5 * (positions[a as usize] + positions[b as usize]);
            positions.push(p.normalize());
            (positions.len() - 1) as u32
        })
    };
    let mut triangles = Vec::new();
    for &[a, b, c] in &m.triangles {
        let centre =
            (m.positions[a as usize] + m.positions[b as usize] + m.positions[c as usize]) / 3.0;
        if centre.x <= 0.3 {
            triangles.push([a, b, c]);
            continue;
        }
        let (ab, bc, ca) = (
            midpoint(a, b, &mut positions),
            midpoint(b, c, &mut positions),
            midpoint(c, a, &mut positions),
        );
        triangles.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    mesh::TriMesh::new(positions, triangles)
}

#[test]
fn cracks_at_projected_t_junctions_close_smoothly_without_creases() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("graded.obj");
    meshio::write_mesh(&input, &sphere_with_projected_t_junctions(dir.path())).unwrap();
    let out = dir.path().join("out.obj");
    let v = json_ok(&remesh(&input, &out, &["--json"]), "sphere with cracks");
    assert_eq!(
        v["input_report"]["meshed_as"], "winding_number_solid",
        "{v}"
    );
    // The cracks are steps of about 0.02 (the sagitta of an edge 0.4 long) between patches
    // of one smooth sphere: up close the solid turns by a right angle there, seen from the
    // size (2% of the diagonal, 0.07) not at all, so nothing is protected.
    let features = &v["params"]["features"];
    assert!(features["crack_steps"].as_u64().unwrap() > 0, "{features}");
    assert_eq!(features["curves"], 0, "{features}");
    assert!(
        v["complete"].as_bool().unwrap() && v["closed"].as_bool().unwrap(),
        "{v}"
    );
    assert_eq!(v["genus"], 0, "{v}");
    assert_eq!(v["components"], 1, "{v}");
    // Unprotected, every triangle meets the default angle bound.
    assert!(v["min_angle_deg"].as_f64().unwrap() >= 29.9, "{v}");
}

#[test]
fn cubes_sharing_an_edge_are_joined_along_the_whole_edge() {
    // Diagonal neighbours: the edge x = y = 1 has four faces. The solid's boundary is no
    // manifold there; sealing joined the cubes at some places along the edge and not at
    // others, and each partial bridge was a handle (genus 8).
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("cubes.obj");
    write_soup(
        &input,
        &[unit_cube([0.0, 0.0, 0.0]), unit_cube([1.0, 1.0, 0.0])],
    );
    let out = dir.path().join("out.obj");
    let v = json_ok(&remesh(&input, &out, &["--json"]), "cubes sharing an edge");
    assert_eq!(v["params"]["features"]["contact_pieces"], 1, "{v}");
    assert!(v["complete"].as_bool().unwrap(), "{v}");
    assert!(v["sealed"].is_object(), "{v}");
    let report = common::check(&out);
    assert!(
        report["closed"].as_bool().unwrap() && report["manifold"].as_bool().unwrap(),
        "{report}"
    );
    assert_eq!(report["self_intersecting_pairs"], 0, "{report}");
    assert_eq!(report["genus"], 0, "{report}");
    assert_eq!(report["components"], 1, "{report}");
    // The join stays at the edge: nothing of the output is farther from the input than a
    // few minimum sizes (the default minimum size is 1e-3 of the diagonal, 3.3e-3 here).
    let max = v["sealed"]["max_distance_changed"].as_f64().unwrap();
    assert!(max < 0.02, "{max}");
    // No degenerate triangle: tet facets through three samples of the bottom face on one line
    // (up to 1e-18 off the plane) came out as caps of 0° and 1.5e-6°, flipped away now.
    assert!(v["min_angle_deg"].as_f64().unwrap() > 1.0, "{v}");
    // Without feature detection the solid finds its contacts itself when sealing asks.
    let off = json_ok(
        &remesh(&input, &out, &["--json", "--features", "off"]),
        "cubes sharing an edge, --features off",
    );
    assert!(off["sealed"].is_object(), "{off}");
    assert_eq!(off["genus"], 0, "{off}");
    assert_eq!(off["components"], 1, "{off}");
}
