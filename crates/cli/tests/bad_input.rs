//! Every bad input gets one clear error line, its exit code, and no output file.

mod common;

use common::*;

fn no_outputs(dir: &std::path::Path) {
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("out"))
        .collect();
    assert!(left.is_empty(), "output files were left: {left:?}");
    let tmp: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(tmp.is_empty(), "temporary files were left: {tmp:?}");
}

/// Writes `content` to `dir/name` and runs `remesh` on it.
fn remesh_file(dir: &std::path::Path, name: &str, content: &[u8]) -> std::process::Output {
    let input = dir.join(name);
    std::fs::write(&input, content).unwrap();
    surfmesh([
        "remesh".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        dir.join("out.obj").as_os_str(),
        "--quiet".as_ref(),
    ])
}

#[test]
fn bad_mesh_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let tri = b"v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("malformed.obj", b"v 0 0 0\nv 1 zz 0\nf 1 2 3\n".to_vec(), "line 2"),
        ("empty.obj", Vec::new(), "no triangles"),
        ("points.obj", tri.to_vec(), "no triangles"),
        ("nan.obj", b"v 0 0 0\nv NaN 0 0\nv 0 1 0\nf 1 2 3\n".to_vec(), "non-finite"),
        ("inf.off", b"OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n".to_vec(), "non-finite"),
        ("index.obj", [&tri[..], b"f 1 2 7\n"].concat(), "vertex 7"),
        ("index.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n".to_vec(), "vertex 5"),
        ("truncated.stl", {
            let mut b = vec![0u8; 84];
            b[80] = 10; // announces 10 triangles
            b.extend_from_slice(&[0u8; 120]);
            b
        }, "truncated"),
        ("truncated.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0".to_vec(), "truncated"),
        ("garbage.glb", b"glTF\x02\x00\x00\x00\x10\x00".to_vec(), "GLB"),
        ("notjson.gltf", b"{ \"asset\": [".to_vec(), "malformed"),
    ];
    for (name, content, expect) in cases {
        let o = remesh_file(d, name, &content);
        let err = assert_error(&o, 2, name);
        assert!(
            err.contains(name),
            "{name}: the error names the file: {err}"
        );
        assert!(
            err.to_lowercase().contains(&expect.to_lowercase()),
            "{name}: expected {expect:?} in: {err}"
        );
        no_outputs(d);
    }
}

#[test]
fn missing_file_unknown_extensions_and_same_path() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let spot = meshes().join("spot.obj");
    let out = d.join("out.obj");

    let o = surfmesh([
        "remesh".as_ref(),
        d.join("nope.obj").as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    let err = assert_error(&o, 2, "missing");
    assert!(err.contains("no such file"), "{err}");

    std::fs::write(d.join("m.fbx"), "x").unwrap();
    let o = surfmesh([
        "remesh".as_ref(),
        d.join("m.fbx").as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    let err = assert_error(&o, 2, "unknown input extension");
    assert!(err.contains(".fbx") && err.contains(".obj"), "{err}");

    let o = surfmesh([
        "remesh".as_ref(),
        spot.as_os_str(),
        "-o".as_ref(),
        d.join("out.xyz").as_os_str(),
    ]);
    let err = assert_error(&o, 2, "unknown output extension");
    assert!(err.contains(".xyz"), "{err}");

    let o = surfmesh(["implicit", "sphere", "-o", d.join("out").to_str().unwrap()]);
    assert_error(&o, 2, "output without extension");

    let o = surfmesh([
        "remesh".as_ref(),
        spot.as_os_str(),
        "-o".as_ref(),
        d.join("no/dir/out.obj").as_os_str(),
    ]);
    let err = assert_error(&o, 2, "missing output directory");
    assert!(err.contains("does not exist"), "{err}");

    // Output == input (through a different spelling of the same path).
    let input = d.join("in.off");
    std::fs::write(
        &input,
        "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
    )
    .unwrap();
    let before = std::fs::read(&input).unwrap();
    let same = d.join(".").join("in.off");
    let o = surfmesh([
        "remesh".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        same.as_os_str(),
    ]);
    let err = assert_error(&o, 2, "same path");
    assert!(err.contains("input"), "{err}");
    assert_eq!(
        std::fs::read(&input).unwrap(),
        before,
        "the input is untouched"
    );
    no_outputs(d);
}

#[test]
fn bad_expressions_and_boxes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("out.obj");
    let out = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["x*x + y*y + z*z - 1"], "--bbox"),
        (vec!["x*x + (y*y - 1", "--bbox", "-2,-2,-2,2,2,2"], "parse"),
        (
            vec!["x**2 + foo(y) - 1", "--bbox", "-2,-2,-2,2,2,2"],
            "parse",
        ),
        (
            vec!["x*x + y*y + z*z - 1", "--bbox", "5,5,5,6,6,6"],
            "surface",
        ),
        (vec!["x*x + y*y + z*z - 1", "--bbox", "1,2,3"], "6"),
        (
            vec!["x*x + y*y + z*z - 1", "--bbox", "1,1,1,0,0,0"],
            "smaller",
        ),
        (vec!["no-such-builtin"], "built-in"),
        // Undefined outside the ball (and positive inside): the hint names the NaN.
        (
            vec!["-sqrt(1 - x*x - y*y - z*z)", "--bbox", "-2,-2,-2,2,2,2"],
            "undefined (NaN) at",
        ),
    ];
    for (args, expect) in cases {
        let mut all = vec!["implicit"];
        all.extend(&args);
        all.extend(["-o", out, "--quiet"]);
        let o = surfmesh(&all);
        let err = assert_error(&o, 2, &format!("{args:?}"));
        assert!(
            err.contains(expect),
            "{args:?}: expected {expect:?} in: {err}"
        );
        no_outputs(d);
    }
}

#[test]
fn open_and_non_manifold_inputs_are_explained() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        ("stanford-bunny.obj", "boundary loops"),
        ("suzanne.obj", "non-manifold"),
        ("cow.obj", "non-manifold vert"),
        ("teapot.obj", "boundary loops"),
    ];
    // The default (auto) meshes their winding-number solid instead; exact mode refuses.
    for (name, expect) in cases {
        let o = surfmesh([
            "remesh".as_ref(),
            meshes().join(name).as_os_str(),
            "-o".as_ref(),
            d.join("out.obj").as_os_str(),
            "--input".as_ref(),
            "exact".as_ref(),
        ]);
        let err = assert_error(&o, 2, name);
        assert!(
            err.contains(expect),
            "{name}: expected {expect:?} in: {err}"
        );
        assert!(err.contains("hint:"), "{name}: says what to do: {err}");
        no_outputs(d);
    }
    // The bunny has exactly 5 holes.
    let o = surfmesh([
        "remesh".as_ref(),
        meshes().join("stanford-bunny.obj").as_os_str(),
        "-o".as_ref(),
        d.join("out.obj").as_os_str(),
        "--input".as_ref(),
        "exact".as_ref(),
    ]);
    assert!(stderr(&o).contains("in 5 boundary loops"), "{}", stderr(&o));
    assert!(stderr(&o).contains("--allow-open"), "{}", stderr(&o));
    // --allow-open waives only the boundary: a self-intersecting, non-manifold input is
    // still refused.
    let o = surfmesh([
        "remesh".as_ref(),
        meshes().join("teapot.obj").as_os_str(),
        "-o".as_ref(),
        d.join("out.obj").as_os_str(),
        "--allow-open".as_ref(),
        "--input".as_ref(),
        "exact".as_ref(),
    ]);
    let err = assert_error(&o, 2, "teapot --allow-open");
    assert!(err.contains("self-intersecting"), "{err}");
    no_outputs(d);
}

#[test]
fn help_documents_exit_codes_and_formats() {
    let o = surfmesh(["--help"]);
    assert!(o.status.success());
    let text = stdout(&o);
    assert!(
        text.contains("Exit codes") && text.contains(".glb"),
        "{text}"
    );
    for sub in ["remesh", "implicit", "check"] {
        let o = surfmesh([sub, "--help"]);
        assert!(o.status.success(), "{sub}");
        assert!(stdout(&o).contains("Exit codes"), "{sub}");
    }
    // With --json, a failure is still one JSON object on stdout.
    let o = surfmesh(["implicit", "nonsense-name", "-o", "out.obj", "--json"]);
    assert_eq!(o.status.code(), Some(2));
    let v = one_json(&o, "json error");
    assert_eq!(v["exit_code"], 2);
    assert!(
        v["error"].as_str().unwrap().contains("nonsense-name"),
        "{v}"
    );
    // A usage error is exit code 2, too.
    let o = surfmesh(["remesh"]);
    assert_eq!(o.status.code(), Some(2));
}
