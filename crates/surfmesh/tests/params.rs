//! `mesh_surface` refuses bad parameters before any work, naming the option, and its
//! defaults are the documented ones.

use std::sync::Arc;

use glam::DVec3;
use oracle::implicit::builtin;
use oracle::{FeatureSize, Surface};
use surfmesh::{
    mesh_surface, DelSmSurf1Params, DelSmSurf2Params, Length, MeshingError, MeshingParams, SizeSpec,
};

/// A feature size that must never be asked: validation comes first.
struct Unreachable;

impl FeatureSize for Unreachable {
    fn lfs(&self, _: DVec3) -> f64 {
        panic!("the lfs estimate was queried for invalid parameters")
    }
}

fn refused(params: impl Into<MeshingParams>) -> String {
    let sphere = builtin::sphere();
    match mesh_surface(&sphere, &params.into(), &mut |_| {}) {
        Err(MeshingError::InvalidParameter(m)) => m,
        Err(e) => panic!("expected InvalidParameter, got {e}"),
        Ok(_) => panic!("expected InvalidParameter, got a mesh"),
    }
}

#[test]
fn each_bad_value_is_refused_with_the_option_named() {
    let one = DelSmSurf1Params::default;
    let m = refused(one().with_angle(30.5));
    assert!(m.starts_with("angle ") && m.contains("terminate"), "{m}");
    assert!(refused(one().with_angle(-5.0)).starts_with("angle "));
    for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert!(refused(one().with_uniform_size(bad)).starts_with("size "));
        assert!(refused(one().with_uniform_size(Length::Relative(bad))).starts_with("size "));
        assert!(refused(one().with_distance(bad)).starts_with("distance "));
        let lfs = one().with_lfs_size(bad, Arc::new(Unreachable));
        assert!(refused(lfs).starts_with("eps "));
        let capped = one().with_size(SizeSpec::LfsRelative {
            eps: 0.3,
            lfs: Arc::new(Unreachable),
            max: Some(Length::Absolute(bad)),
        });
        assert!(refused(capped).starts_with("size "));
        let m = refused(MeshingParams::default().with_min_size(bad));
        assert!(m.starts_with("min_size "), "{m}");
        let two = MeshingParams::new(DelSmSurf2Params::default().with_lambda(bad));
        assert!(refused(two).starts_with("lambda "));
        let two = MeshingParams::new(DelSmSurf2Params::default()).with_min_size(bad);
        assert!(refused(two).starts_with("min_size "));
    }
    let m = refused(MeshingParams::default().with_max_vertices(3));
    assert!(m.starts_with("max_vertices "), "{m}");
}

#[test]
fn default_parameters_resolve_to_the_documented_defaults() {
    let torus = builtin::torus();
    let d = torus.bbox().diagonal();
    let surfmesh::ResolvedParams::DelSmSurf1(r) = MeshingParams::default().resolve(d).unwrap()
    else {
        panic!("the default algorithm is DelSmSurf1")
    };
    assert!(r.defaults_used);
    assert!(matches!(r.size, Some(surfmesh::SizeBound::Uniform(h)) if h == 0.02 * d));
    assert_eq!(r.distance, Some(0.001 * d));
    assert_eq!(r.min_size, 0.001 * d);
    assert_eq!(r.angle_deg, 30.0);
    // Giving the defaults explicitly meshes the same.
    let (_, implicit_defaults) =
        mesh_surface(&torus, &MeshingParams::default(), &mut |_| {}).unwrap();
    let explicit = DelSmSurf1Params::default()
        .with_uniform_size("2%".parse::<Length>().unwrap())
        .with_distance("0.1%".parse::<Length>().unwrap());
    let (_, explicit) = mesh_surface(&torus, &explicit.into(), &mut |_| {}).unwrap();
    assert_eq!(implicit_defaults.vertices, explicit.vertices);
    assert!(implicit_defaults.complete);
}
