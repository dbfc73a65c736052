//! An implicit expression may start with `-` without `--` before it, while real
//! flags keep working and unknown ones are still refused as flags.

mod common;

use common::{assert_error, json_ok, stderr, surfmesh};

/// A smooth union (soft minimum) of two balls: negative inside, starts with `-`.
const SOFT_UNION: &str =
    "-0.1*ln(exp(-((x-0.5)^2+y^2+z^2-0.36)/0.1)+exp(-((x+0.5)^2+y^2+z^2-0.36)/0.1))";
const BOX: &str = "-1.5,-1.2,-1.2,1.5,1.2,1.2";

#[test]
fn an_expression_that_starts_with_minus_is_the_surface() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("u.obj");
    let out = out.to_str().unwrap();
    // Before the flags, after them, and between -o and its neighbours.
    let orders: [Vec<&str>; 3] = [
        vec![SOFT_UNION, "--bbox", BOX, "-o", out],
        vec!["-o", out, "--bbox", BOX, SOFT_UNION],
        vec!["-q", "-o", out, SOFT_UNION, "--bbox", BOX],
    ];
    for args in orders {
        let mut a = vec!["implicit"];
        a.extend(&args);
        a.extend(["--size", "5%", "--json"]);
        let v = json_ok(&surfmesh(&a), &format!("{args:?}"));
        assert_eq!(v["surface"], SOFT_UNION, "{v}");
        assert_eq!(v["closed"], true);
        assert_eq!(v["components"], 1, "the two balls are joined: {v}");
        assert_eq!(v["genus"], 0);
    }
    // The same for the reference surface of `check`.
    let o = surfmesh([
        "check",
        out,
        "--implicit",
        SOFT_UNION,
        "--bbox",
        BOX,
        "--samples",
        "2000",
        "--json",
    ]);
    let v = json_ok(&o, "check --implicit -...");
    assert_eq!(v["distance"]["reference"], SOFT_UNION, "{v}");
    let h = v["distance"]["hausdorff_relative"].as_f64().unwrap();
    // A coarse mesh (5%), but of this surface: against the unit sphere it is 0.2.
    assert!(h < 0.05, "the mesh of the expression lies near it: {v}");
}

#[test]
fn real_flags_still_parse_and_unknown_ones_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.obj");
    let out = out.to_str().unwrap();
    // Short flags are flags, not expressions.
    let o = surfmesh(["implicit", "-q", "torus", "-o", out, "--size", "10%"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(common::stdout(&o), "", "-q was taken as --quiet");
    // An unknown long flag is reported as such, wherever it is.
    for args in [
        vec!["--bogus", "torus", "-o", out],
        vec!["torus", "--bogus", "-o", out],
        vec!["torus", "-o", out, "--bogus=3"],
        vec!["--bogus", "-o", out],
    ] {
        let mut a = vec!["implicit"];
        a.extend(&args);
        let o = surfmesh(&a);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("unexpected argument '--bogus"),
            "{args:?}: {err}"
        );
        assert!(
            !err.contains("'torus'"),
            "{args:?}: blames the surface: {err}"
        );
    }
    // A flag-looking reference surface of `check` is refused, not taken as an expression.
    let o = surfmesh(["check", out, "--implicit", "--json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--json is not an option here"),
        "{}",
        stderr(&o)
    );
    // `-1` is a (constant) expression: refused by the surface checks, not by the parser.
    let o = surfmesh(["implicit", "-1", "--bbox", "-1,-1,-1,1,1,1", "-o", out]);
    let err = assert_error(&o, 2, "implicit -1");
    assert!(err.contains("\"-1\""), "{err}");
    assert!(!err.contains("unexpected argument"), "{err}");
}
