//! An expression that is negative on its bounding box is refused up front.

use std::process::Command;

#[test]
fn an_unbounded_expression_is_refused_with_a_hint_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cyl.obj");
    let o = Command::new(env!("CARGO_BIN_EXE_surfmesh"))
        .args([
            "implicit",
            "x^2 + y^2 - 1",
            "--bbox",
            "-1.5,-1.5,-1.5,1.5,1.5,1.5",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("not closed inside --bbox"), "{err}");
    assert!(err.contains("hint"), "{err}");
    assert!(!out.exists());
}
