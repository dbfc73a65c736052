//! Meshing parameters on the command line: flags that do not apply to the chosen
//! algorithm are refused, values are checked by the library, and the CLI's defaults are
//! the library's.

mod common;

use std::path::Path;

use common::*;
use oracle::implicit::builtin;
use surfmesh::{mesh_surface, MeshingParams};

fn implicit(name: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "implicit".to_string(),
        name.to_string(),
        "-o".to_string(),
        out.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    surfmesh(args)
}

#[test]
fn a_flag_the_algorithm_does_not_use_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.obj");
    let cases: [(&[&str], &str); 5] = [
        (&["--algo", "delsmsurf2", "--size", "2%"], "--size"),
        (&["--algo", "delsmsurf2", "--eps", "0.3"], "--eps"),
        (
            &["--algo", "delsmsurf2", "--distance", "0.01"],
            "--distance",
        ),
        (&["--algo", "delsmsurf2", "--angle", "20"], "--angle"),
        (&["--lambda", "0.5"], "--lambda"),
    ];
    for (flags, flag) in cases {
        let o = implicit("sphere", &out, flags);
        let err = assert_error(&o, 2, flag);
        assert!(err.contains(flag), "{flags:?}: names the flag: {err}");
        let algo = if flag == "--lambda" {
            "delsmsurf1"
        } else {
            "delsmsurf2"
        };
        assert!(err.contains(algo), "{flags:?}: names the algorithm: {err}");
        assert!(!out.exists(), "{flags:?}: nothing written");
    }
    let o = surfmesh([
        "remesh".as_ref(),
        meshes().join("stanford-bunny.obj").as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--allow-open".as_ref(),
        "--algo".as_ref(),
        "delsmsurf2".as_ref(),
    ]);
    let err = assert_error(&o, 2, "--allow-open with delsmsurf2");
    assert!(
        err.contains("--allow-open") && err.contains("delsmsurf2"),
        "{err}"
    );
}

#[test]
fn out_of_range_values_are_refused_by_the_library_with_the_option_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.obj");
    let cases: [(&[&str], &str); 7] = [
        (&["--angle", "45"], "angle"),
        (&["--angle=-1"], "angle"),
        (&["--size", "0"], "size"),
        (&["--distance", "0%"], "distance"),
        (&["--eps", "0"], "eps"),
        (&["--min-size", "0"], "min_size"),
        (&["--algo", "delsmsurf2", "--lambda", "0"], "lambda"),
    ];
    for (flags, option) in cases {
        let o = implicit("sphere", &out, flags);
        let err = assert_error(&o, 2, option);
        assert!(err.contains(option), "{flags:?}: {err}");
        assert!(!out.exists(), "{flags:?}: nothing written");
    }
    // Above 30° the refusal says why.
    let err = assert_error(&implicit("sphere", &out, &["--angle", "31"]), 2, "31");
    assert!(err.contains("30") && err.contains("terminate"), "{err}");
    let o = implicit("sphere", &out, &["--max-vertices", "3"]);
    assert!(assert_error(&o, 2, "max").contains("max_vertices"));
    // A length that is not a number is a parse error (clap's, exit code 2).
    let o = implicit("sphere", &out, &["--size", "2cm"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("percentage"), "{}", stderr(&o));
}

#[test]
fn the_cli_defaults_are_the_library_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("torus.obj");
    let cli = json_ok(&implicit("torus", &out, &["--json"]), "defaults");
    let torus = builtin::torus();
    let (_, lib) = mesh_surface(&torus, &MeshingParams::default(), &mut |_| {}).unwrap();
    assert_eq!(cli["vertices"].as_u64(), Some(lib.vertices as u64), "{cli}");
    assert_eq!(cli["params"]["defaults_used"], true);
    // The defaults are 2% and 0.1% of the diagonal, exactly.
    let explicit = implicit(
        "torus",
        &out,
        &["--size", "2%", "--distance", "0.1%", "--json"],
    );
    let explicit = json_ok(&explicit, "2% 0.1%");
    assert_eq!(explicit["vertices"], cli["vertices"]);
    assert_eq!(explicit["params"]["size"], cli["params"]["size"]);
    assert_eq!(explicit["params"]["distance"], cli["params"]["distance"]);
    assert_eq!(explicit["params"]["defaults_used"], false);
    let diag = cli["params"]["bbox_diagonal"].as_f64().unwrap();
    assert_eq!(cli["params"]["size"].as_f64(), Some(2.0 / 100.0 * diag));
    assert_eq!(cli["params"]["min_size"].as_f64(), Some(1e-3 * diag));
    assert_eq!(cli["params"]["angle_deg"], 30.0);
    assert!(cli["params"]["lambda"].is_null());
}

#[test]
fn delsmsurf2_reports_only_its_own_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sphere.obj");
    let o = implicit("sphere", &out, &["--algo", "delsmsurf2", "--json"]);
    let run = json_ok(&o, "delsmsurf2");
    let p = &run["params"];
    assert_eq!(p["algorithm"], "delsmsurf2");
    assert_eq!(p["lambda"], 0.3);
    for key in ["size", "eps", "distance", "angle_deg"] {
        assert!(p[key].is_null(), "{key}: {p}");
    }
    assert_eq!(p["defaults_used"], false);
}
