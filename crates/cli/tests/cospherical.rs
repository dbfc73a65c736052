//! Spheres whose samples are all (nearly) cospherical: every tet of coplanar
//! samples is flat, its circumcenter can lie anywhere on its axis, and a dual
//! edge then reached a crossing on the far side of the sphere — a "surface
//! Delaunay ball" with a sample at its center. Refining it inserted a vertex
//! a few ulps from that sample and the run stopped non-manifold at the
//! minimum size. Which boxes and sizes hit this depended on rounding, not on
//! the scale: the unit sphere at 5 % failed as well as the user's 0.05 one.

mod common;

use common::*;

/// `(expression, bbox half-width, size)`: each stopped non-manifold before.
const CASES: [(&str, &str, &str); 3] = [
    ("x^2+y^2+z^2-0.0025", "0.06", "10%"),
    ("x^2+y^2+z^2-1", "1.2", "5%"),
    ("x^2+y^2+z^2-1e-6", "0.0012", "5%"),
];

#[test]
fn cospherical_samples_give_a_closed_genus_0_manifold_at_any_scale() {
    let dir = tempfile::tempdir().expect("temp dir");
    for (i, (expr, h, size)) in CASES.into_iter().enumerate() {
        let what = format!("{expr} in ±{h} at {size}");
        let out = dir.path().join(format!("s{i}.obj"));
        let bbox = format!("--bbox=-{h},-{h},-{h},{h},{h},{h}");
        let o = surfmesh([
            "implicit",
            expr,
            &bbox,
            "--size",
            size,
            "-o",
            out.to_str().expect("utf-8 path"),
            "--json",
        ]);
        let run = json_ok(&o, &what);
        assert_eq!(run["complete"], true, "{what}: {run}");
        for k in ["closed", "manifold"] {
            assert_eq!(run[k], true, "{what}: {k}: {run}");
        }
        assert_eq!(run["genus"].as_i64(), Some(0), "{what}: {run}");
        let angle = run["params"]["angle_deg"].as_f64().expect("angle bound");
        assert!(angle >= 30.0, "{what}: the default angle bound: {run}");
        let min_angle = run["min_angle_deg"].as_f64().expect("min angle");
        assert!(min_angle >= angle - 1e-9, "{what}: min angle {min_angle}");
        let chk = check(&out);
        for k in ["closed", "manifold"] {
            assert_eq!(chk[k], true, "{what}: check: {k}: {chk}");
        }
        assert_eq!(chk["genus"].as_i64(), Some(0), "{what}: check: {chk}");
        assert_eq!(
            chk["non_manifold_vertices"].as_u64(),
            Some(0),
            "{what}: {chk}"
        );
    }
}
