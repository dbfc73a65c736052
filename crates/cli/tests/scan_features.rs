//! A scan-like mesh with one sharp crease that its triangles cut across, remeshed at the
//! default settings and with `--feature-scale`: both closed, manifold and of the right
//! genus; the scale drops the band's spurs and specks and keeps the rest as detected. A noisy
//! scan's creases are resolved at the size bound by default.

mod common;

use std::path::Path;

use common::{json_ok, surfmesh};

/// The sphere centres of the lens: ±D on z. The crease is the circle of radius
/// `sqrt(1 − D²)` in z = 0, where the normals of the two spheres differ by 135°.
const D: f64 = 0.92388;

/// Remeshes `input` into `output` with `extra` flags: complete, closed, manifold, one
/// component of `genus`, in the report and by `surfmesh check`; returns the report.
fn remesh_ok(input: &Path, output: &Path, extra: &[&str], genus: u64) -> serde_json::Value {
    let mut args = vec![
        "remesh",
        input.to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(extra);
    let what = output.display().to_string();
    let run = json_ok(&surfmesh(args), &what);
    for key in ["complete", "closed", "manifold"] {
        assert_eq!(run[key], true, "{what} {key}: {run}");
    }
    assert_eq!(
        (run["genus"].as_u64(), run["components"].as_u64()),
        (Some(genus), Some(1)),
        "{what}"
    );
    let check = common::check(output);
    assert_eq!(check["genus"], genus, "{check}");
    run
}

#[test]
fn a_crease_cut_across_by_the_triangles_keeps_its_band_at_a_feature_scale() {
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
    let remesh = |name: &str, extra: &[&str]| {
        let mut args = vec!["--write-features"];
        args.extend_from_slice(extra);
        remesh_ok(&fine, &dir.path().join(name), &args, 0)
    };
    // By default every detected crease is protected.
    let all = remesh("all.obj", &[]);
    let f = &all["params"]["features"];
    assert_eq!(f["resolution"], serde_json::Value::Null, "{f}");
    let detected = f["curves"].as_u64().unwrap();
    assert!(detected > 100, "{f}");
    // The band is not noise (most of its length is in pieces larger than the size bound), so
    // the resolved curves are only the fallback, should protecting every curve fail.
    let coarse = f["coarse_curves"].as_u64().unwrap();
    assert!(coarse > 0 && coarse < detected, "{f}");
    assert!(f["large_length_share"].as_f64().unwrap() >= 0.5, "{f}");
    // At the size bound, the band's spurs, specks and little loops go.
    let resolved = remesh("resolved.obj", &["--feature-scale", "2%"]);
    let f = &resolved["params"]["features"];
    assert_eq!(f["detected_curves"].as_u64(), Some(detected), "{f}");
    let r = &f["resolution"];
    let dropped = [
        "components_dropped",
        "unsharp_dropped",
        "spurs_dropped",
        "cycles_broken",
    ]
    .iter()
    .map(|k| r[k].as_u64().unwrap())
    .sum::<u64>();
    assert!(dropped > 0, "{r}");
    let kept = f["curves"].as_u64().unwrap();
    assert!(kept > 0 && kept < detected, "{f}");
    let p = &resolved["protection"];
    let placed = p["curves"].as_u64().unwrap() + p["curves_unprotected"].as_u64().unwrap();
    assert_eq!(placed, kept, "{p}");
    // What is kept is kept point for point: every written point is a point of the crease
    // band, within two of the input's triangles (0.006 across) of the true circle.
    let text = std::fs::read_to_string(dir.path().join("resolved.obj.polylines.txt")).unwrap();
    let radius = (1.0 - D * D).sqrt();
    for line in text.lines() {
        let values: Vec<f64> = line
            .split_whitespace()
            .skip(1)
            .map(|t| t.parse().unwrap())
            .collect();
        for q in values.chunks_exact(3) {
            let off = ((q[0].hypot(q[1]) - radius).powi(2) + q[2] * q[2]).sqrt();
            assert!(off < 0.012, "{q:?} is {off} off the crease");
        }
    }
}

#[test]
fn a_feature_scale_without_detected_creases_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.obj");
    let spot = common::meshes().join("spot.obj");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "remesh",
            spot.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--feature-scale",
            "2%",
        ];
        args.extend_from_slice(extra);
        surfmesh(args)
    };
    let err = common::assert_error(&run(&["--features", "off"]), 2, "--features off");
    assert!(
        err.contains("--feature-scale") && err.contains("--features ANGLE"),
        "{err}"
    );
    let err = common::assert_error(&run(&["--allow-open"]), 2, "--allow-open");
    assert!(err.contains("--allow-open"), "{err}");
    assert!(!out.exists(), "nothing is written for a refused run");
}

#[test]
fn a_noisy_scans_creases_are_noise_and_only_the_resolved_ones_are_protected() {
    let dir = tempfile::tempdir().unwrap();
    let fine = dir.path().join("torus-fine.obj");
    let noisy = dir.path().join("torus-noisy.obj");
    json_ok(
        &surfmesh([
            "implicit",
            "torus",
            "--size",
            "1%",
            "--features",
            "off",
            "-o",
            fine.to_str().unwrap(),
            "--json",
        ]),
        "the fine torus",
    );
    // Every vertex moved by up to ±0.015 (0.4% of the diagonal, a third of an edge) on each
    // axis, from a fixed hash: edges turned sharp by noise alone, as a scanner's are.
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut noise = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        0.015 * (2.0 * (state >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
    };
    let text: String = std::fs::read_to_string(&fine)
        .unwrap()
        .lines()
        .map(|line| match line.strip_prefix("v ") {
            Some(xyz) => {
                let p: Vec<f64> = xyz.split_whitespace().map(|t| t.parse().unwrap()).collect();
                format!(
                    "v {} {} {}\n",
                    p[0] + noise(),
                    p[1] + noise(),
                    p[2] + noise()
                )
            }
            None => format!("{line}\n"),
        })
        .collect();
    std::fs::write(&noisy, text).unwrap();
    let remesh = |name: &str, extra: &[&str]| remesh_ok(&noisy, &dir.path().join(name), extra, 1);
    // At the defaults, the creases are mostly noise at the size bound: only what it resolves
    // is protected, and the report says it chose so.
    let auto = remesh("auto.obj", &[]);
    let f = &auto["params"]["features"];
    let r = &f["resolution"];
    assert_eq!(r["auto"], true, "{f}");
    assert!(f["large_length_share"].as_f64().unwrap() < 0.5, "{f}");
    let detected = f["detected_curves"].as_u64().unwrap();
    let kept = f["curves"].as_u64().unwrap();
    assert!(detected > 100 && kept * 10 < detected, "{f}");
    // A feature scale of 0 protects every detected crease: a ball for each fragment of noise,
    // and thin triangles at them.
    let all = remesh("all.obj", &["--feature-scale", "0"]);
    let f = &all["params"]["features"];
    assert_eq!(f["resolution"]["auto"], false, "{f}");
    assert_eq!(f["curves"].as_u64(), Some(detected), "{f}");
    let below = |run: &serde_json::Value| run["protection"]["triangles_below_angle"].as_u64();
    assert!(
        below(&auto) < below(&all),
        "{} {}",
        auto["protection"],
        all["protection"]
    );
}

#[test]
fn a_thin_rods_rims_are_not_noise() {
    // A rod 100 long and 1 thick, its section a 16-gon, its caps fans: its only creases are
    // the two rims, both smaller than the default size bound (2% of the diagonal, 2 here).
    // They are closed and have many edges, so they are protected as detected.
    const N: usize = 16;
    let mut obj = String::new();
    for z in [0.0, 100.0] {
        for k in 0..N {
            let a = std::f64::consts::TAU * k as f64 / N as f64;
            obj += &format!("v {} {} {z}\n", 0.5 * a.cos(), 0.5 * a.sin());
        }
    }
    for k in 0..N {
        let (a, b) = (k + 1, (k + 1) % N + 1);
        obj += &format!("f {a} {b} {}\nf {a} {} {}\n", b + N, b + N, a + N);
    }
    for k in 1..N - 1 {
        obj += &format!("f 1 {} {}\n", k + 2, k + 1);
        obj += &format!("f {} {} {}\n", N + 1, N + k + 1, N + k + 2);
    }
    let dir = tempfile::tempdir().unwrap();
    let rod = dir.path().join("rod.obj");
    std::fs::write(&rod, obj).unwrap();
    let run = remesh_ok(&rod, &dir.path().join("out.obj"), &[], 0);
    let f = &run["params"]["features"];
    assert_eq!(f["curves"].as_u64(), Some(2), "{f}");
    assert_eq!(f["large_length_share"].as_f64(), Some(1.0), "{f}");
    let p = &run["protection"];
    assert!(p["abandoned"].is_null(), "{p}");
    assert_eq!(p["links_missing"].as_u64(), Some(0), "{p}");
}

#[test]
fn a_cone_tessellated_as_a_fan_keeps_its_tip() {
    // A cone of half-angle 15° and height 1 (tip at z = 1), 64 segments and 20 rings, on a
    // flat base: no edge at the tip is sharp (neighbouring faces differ by 5°), so no crease
    // ends there. It was cut off 3.5e-3 below the tip (0.28% of the diagonal, against the
    // distance bound's 0.1%); as a cone point it is an output vertex.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("cone.obj");
    let (n, rings) = (64usize, 20usize);
    let tan = 15f64.to_radians().tan();
    let mut obj = String::from("v 0 0 1\n");
    for r in 1..=rings {
        let h = r as f64 / rings as f64;
        for k in 0..n {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            obj += &format!(
                "v {} {} {}\n",
                h * tan * a.cos(),
                h * tan * a.sin(),
                1.0 - h
            );
        }
    }
    obj += "v 0 0 0\n";
    // OBJ indices from 1: the tip is 1, ring r's k-th vertex 2 + (r - 1) n + k, the base 2 + rings n.
    let ring = |r: usize, k: usize| 2 + (r - 1) * n + k % n;
    let base = 2 + rings * n;
    for k in 0..n {
        obj += &format!("f 1 {} {}\n", ring(1, k), ring(1, k + 1));
        for r in 1..rings {
            let (a, b, c, d) = (
                ring(r, k),
                ring(r, k + 1),
                ring(r + 1, k + 1),
                ring(r + 1, k),
            );
            obj += &format!("f {a} {d} {c}\nf {a} {c} {b}\n");
        }
        obj += &format!("f {} {base} {}\n", ring(rings, k), ring(rings, k + 1));
    }
    std::fs::write(&input, obj).unwrap();
    let output = dir.path().join("out.obj");
    let run = remesh_ok(&input, &output, &[], 0);
    assert_eq!(run["params"]["features"]["cone_points"], 1, "{run}");
    let text = std::fs::read_to_string(&output).unwrap();
    let nearest = text
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            (v[0] * v[0] + v[1] * v[1] + (v[2] - 1.0).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest < 1e-9,
        "the tip is {nearest} from the nearest output vertex"
    );
}
