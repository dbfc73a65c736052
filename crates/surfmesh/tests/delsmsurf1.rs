//! End-to-end DelSmSurf1 runs on surfaces with known answers.

use glam::DVec3;
use oracle::implicit::builtin;
use oracle::{Surface, TriMesh};
use surfmesh::{mesh_surface, DelSmSurf1Params, Length, MeshingParams, Report};

fn run(surface: &dyn Surface, params: impl Into<MeshingParams>) -> (TriMesh, Report) {
    mesh_surface(surface, &params.into(), &mut |_| {}).expect("meshing runs")
}

/// Largest distance from dense samples of the mesh triangles to the surface.
fn mesh_to_surface_distance(mesh: &TriMesh, surface: &dyn Surface) -> f64 {
    let mut worst: f64 = 0.0;
    const K: usize = 6;
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        for i in 0..=K {
            for j in 0..=(K - i) {
                let (u, v) = (i as f64 / K as f64, j as f64 / K as f64);
                let p = a + u * (b - a) + v * (c - a);
                let (q, _) = surface.closest_point(p);
                worst = worst.max((p - q).length());
            }
        }
    }
    worst
}

fn assert_good(name: &str, surface: &dyn Surface, genus: i64, size: f64, hausdorff_bound: f64) {
    let params = DelSmSurf1Params::default()
        .with_angle(30.0)
        .with_uniform_size(size)
        .with_distance(0.005);
    let (mesh, report) = run(surface, params);
    assert!(
        report.complete,
        "{name}: incomplete: {:?}",
        report.stop_reason
    );
    mesh.validate()
        .unwrap_or_else(|e| panic!("{name}: invalid mesh: {e}"));
    assert!(report.closed && report.manifold, "{name}: {report:?}");
    assert_eq!(report.genus, Some(genus), "{name}: genus");
    assert_eq!(report.components, 1, "{name}: components");
    assert!(
        report.min_angle_deg >= 30.0 - 1e-6,
        "{name}: min angle {}",
        report.min_angle_deg
    );
    for p in &mesh.positions {
        let (q, _) = surface.closest_point(*p);
        assert!(
            (*p - q).length() < 1e-9,
            "{name}: vertex {p} is off the surface"
        );
    }
    let h = mesh_to_surface_distance(&mesh, surface);
    assert!(
        h <= hausdorff_bound,
        "{name}: Hausdorff {h} above {hausdorff_bound}"
    );
}

// Hausdorff bounds: CGAL's Surface_mesher at the same criteria
// (../shared/anchors/cgal/README.md).
#[test]
fn sphere_is_a_genus_0_manifold_with_30_degree_angles() {
    assert_good("sphere", &builtin::sphere(), 0, 0.05, 1.25e-3);
}

#[test]
fn torus_is_genus_1() {
    assert_good("torus", &builtin::torus(), 1, 0.05, 3.54e-3);
}

#[test]
fn genus2_is_genus_2() {
    assert_good("genus2", &builtin::genus2(), 2, 0.05, 5.10e-3);
}

#[test]
fn tanglecube_is_genus_5() {
    assert_good("tanglecube", &builtin::tanglecube(), 5, 0.05, 5.39e-3);
}

#[test]
fn three_disjoint_spheres_give_three_closed_components() {
    use oracle::implicit::ImplicitSurface;
    use oracle::Aabb;
    let centers = [
        DVec3::new(-3.0, 0.0, 0.0),
        DVec3::ZERO,
        DVec3::new(2.5, 1.0, 0.0),
    ];
    let f = move |p: DVec3| {
        centers
            .iter()
            .map(|c| (p - *c).length() - 0.8)
            .fold(f64::INFINITY, f64::min)
    };
    let s = ImplicitSurface::new(
        f,
        Aabb::new(DVec3::new(-4.0, -1.0, -1.0), DVec3::new(3.5, 2.0, 1.0)),
    )
    .with_lipschitz(1.0);
    let params = DelSmSurf1Params::default()
        .with_uniform_size(0.15)
        .with_distance(0.02);
    let (mesh, report) = run(&s, params);
    assert!(report.complete, "{:?}", report.stop_reason);
    assert_eq!(report.components, 3);
    assert_eq!(report.genus, Some(0));
    mesh.validate().unwrap();
}

#[test]
fn a_vertex_budget_stops_the_run_and_says_so() {
    let params = MeshingParams::new(DelSmSurf1Params::default().with_uniform_size(0.01))
        .with_max_vertices(300);
    let (_, report) = run(&builtin::torus(), params);
    assert!(!report.complete);
    assert!(report
        .stop_reason
        .as_deref()
        .unwrap_or("")
        .contains("budget"));
    assert!(report.vertices <= 300);
}

#[test]
fn finer_sizes_give_more_vertices_and_smaller_error() {
    let s = builtin::sphere();
    let coarse = run(
        &s,
        DelSmSurf1Params::default()
            .with_uniform_size(0.2)
            .with_distance(0.02),
    );
    let fine = run(
        &s,
        DelSmSurf1Params::default()
            .with_uniform_size(0.05)
            .with_distance(0.005),
    );
    assert!(fine.1.vertices > 4 * coarse.1.vertices);
    assert!(mesh_to_surface_distance(&fine.0, &s) < mesh_to_surface_distance(&coarse.0, &s));
}

#[test]
fn an_open_surface_stops_at_the_minimum_size_instead_of_looping() {
    use oracle::MeshSurface;
    // A box without its lid: the rim vertices can never get a closed fan, so
    // the manifold repair must give up at the minimum size and say so.
    let positions = (0..8)
        .map(|i| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64))
        .collect();
    let triangles = vec![
        [0, 2, 1],
        [1, 2, 3], // bottom
        [0, 1, 5],
        [0, 5, 4], // y = 0
        [2, 6, 7],
        [2, 7, 3], // y = 1
        [0, 4, 6],
        [0, 6, 2], // x = 0
        [1, 3, 7],
        [1, 7, 5], // x = 1
    ];
    let s = MeshSurface::new(TriMesh::new(positions, triangles))
        .expect("an open box is a valid mesh surface");
    let params = MeshingParams::new(DelSmSurf1Params::default().with_uniform_size(0.2))
        .with_min_size(0.02)
        .with_max_vertices(100_000);
    let (_, report) = run(&s, params);
    assert!(!report.complete);
    assert!(
        report.vertices < 100_000,
        "stopped by the minimum size, not the budget"
    );
    let reason = report.stop_reason.unwrap_or_default();
    assert!(reason.contains("minimum size"), "{reason}");
}

#[test]
fn a_thin_torus_keeps_its_handle_at_a_coarse_size_thanks_to_the_topology_checks() {
    use oracle::implicit::ImplicitSurface;
    use oracle::Aabb;
    // R = 1, r = 0.03: a size of 1/40 of the diagonal (~0.08) is larger
    // than the tube's diameter, so size alone cannot see the handle. (At
    // r = 0.05 the initial ring alone now finds it.) Coverage inserts the
    // witnesses whose nearest sample is on no restricted facet until the tube
    // is meshed.
    let f = |p: DVec3| {
        let q = (p.x * p.x + p.y * p.y).sqrt() - 1.0;
        (q * q + p.z * p.z).sqrt() - 0.03
    };
    let s = ImplicitSurface::new(
        f,
        Aabb::new(DVec3::new(-1.1, -1.1, -0.1), DVec3::new(1.1, 1.1, 0.1)),
    )
    .with_lipschitz(1.0);
    let coarse = DelSmSurf1Params::default().with_uniform_size(Length::Relative(1.0 / 40.0));
    let (mesh, report) = run(&s, coarse.clone());
    assert!(report.complete, "{:?}", report.stop_reason);
    assert_eq!(report.genus, Some(1), "{report:?}");
    mesh.validate().unwrap();
    // Plain Boissonnat–Oudot at the same size sees only a bubble of the tube:
    // the checks are what helps.
    let plain_params = coarse
        .with_check_dual_edges(false)
        .with_check_coverage(false);
    let (_, plain) = run(&s, plain_params);
    assert_ne!(plain.genus, Some(1), "{plain:?}");
}

#[test]
fn tiny_components_give_clean_triangles_or_a_clear_error() {
    use oracle::implicit::ImplicitSurface;
    use oracle::Aabb;
    let bbox = Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0));
    // Radius 0.01 in a box of diagonal 3.5: the initial ring is wider than the
    // sphere; its projections must not leave near-duplicate vertices.
    let small = ImplicitSurface::new(|p: DVec3| p.length() - 0.01, bbox).with_lipschitz(1.0);
    let (mesh, report) = run(&small, MeshingParams::default());
    assert!(report.complete, "{:?}", report.stop_reason);
    assert!(report.min_angle_deg >= 30.0, "{report:?}");
    mesh.validate().unwrap();
    // Radius 0.001, below the default minimum size (1e-3 of the diagonal): an error.
    let tiny = ImplicitSurface::new(|p: DVec3| p.length() - 0.001, bbox).with_lipschitz(1.0);
    let err = mesh_surface(&tiny, &MeshingParams::default(), &mut |_| {}).unwrap_err();
    assert!(err.to_string().contains("minimum size"), "{err}");
}

#[test]
fn a_cloud_of_specks_smaller_than_the_size_gives_one_component_per_speck() {
    use oracle::implicit::ImplicitSurface;
    use oracle::Aabb;
    // Nine spheres of radius 0.02 (below the default size, 2% of the diagonal 1.73), 0.022
    // apart: 1.4 seed cells (1/64 of the box). The initial ring around each seed must shrink
    // to meet its speck, and the seeds' clustering must not join neighbours.
    let centers: Vec<DVec3> = (0..9)
        .map(|k| {
            let (i, j) = ((k % 3) as f64 - 1.0, (k / 3) as f64 - 1.0);
            DVec3::new(0.062 * i, 0.062 * j, 0.01 * (k as f64 - 4.0))
        })
        .collect();
    let f = move |p: DVec3| {
        centers
            .iter()
            .map(|c| (p - *c).length() - 0.02)
            .fold(f64::INFINITY, f64::min)
    };
    let s = ImplicitSurface::new(f, Aabb::new(DVec3::splat(-0.5), DVec3::splat(0.5)));
    let (mesh, report) = run(&s, MeshingParams::default());
    assert!(report.complete, "{:?}", report.stop_reason);
    assert!(report.closed && report.manifold, "{report:?}");
    assert_eq!(report.components, 9, "{report:?}");
    assert_eq!(report.genus, Some(0));
    mesh.validate().unwrap();
}

#[test]
fn mirrored_spheres_with_nearly_flat_tets_keep_every_angle_above_30() {
    use oracle::implicit::ImplicitSurface;
    use oracle::Aabb;
    // Two unit spheres 3 apart, as an expression (no analytic gradient): the
    // mirrored samples make many near-flat tets whose circumcenters are
    // ill-conditioned. Twice they led refinement to insert points next to
    // existing vertices (needle triangles, non-manifold edges).
    let s = ImplicitSurface::from_expression(
        "min(x^2+y^2+z^2-1, (x-3)^2+y^2+z^2-1)",
        Aabb::new(DVec3::new(-1.5, -1.5, -1.5), DVec3::new(4.5, 1.5, 1.5)),
    )
    .unwrap();
    let params = DelSmSurf1Params::default()
        .with_uniform_size(0.1)
        .with_distance(0.01);
    let (mesh, report) = run(&s, params);
    assert!(report.complete, "{:?}", report.stop_reason);
    assert_eq!(report.skipped_below_min_size, 0);
    assert!(report.min_angle_deg >= 30.0, "{report:?}");
    assert_eq!(report.components, 2);
    mesh.validate().unwrap();
}

#[test]
fn complete_means_the_angle_bound_holds_even_on_sharp_inputs() {
    use oracle::MeshSurface;
    // Two unit cubes (sharp edges and corners, no feature protection): the run
    // may stop short at the minimum size, but it may not call itself complete
    // with triangles under the bound.
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for off in [0.0, 3.0] {
        let b = positions.len() as u32;
        for i in 0..8 {
            positions.push(DVec3::new(
                (i & 1) as f64 + off,
                ((i >> 1) & 1) as f64,
                (i >> 2) as f64,
            ));
        }
        for t in [
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 5],
            [0, 5, 4],
            [2, 6, 7],
            [2, 7, 3],
            [0, 4, 6],
            [0, 6, 2],
            [1, 3, 7],
            [1, 7, 5],
        ] {
            triangles.push(t.map(|k| k + b));
        }
    }
    let s = MeshSurface::new(TriMesh::new(positions, triangles)).unwrap();
    let params = DelSmSurf1Params::default()
        .with_uniform_size(0.085)
        .with_distance(0.0042);
    let (mesh, report) = run(&s, params);
    assert_eq!(report.components, 2);
    if report.complete {
        assert!(report.min_angle_deg >= 30.0 - 1e-9, "{report:?}");
        mesh.validate().unwrap();
    } else {
        let reason = report.stop_reason.unwrap_or_default();
        assert!(!reason.is_empty());
        assert!(
            report.min_angle_deg < 30.0 || !report.manifold || !report.closed,
            "{reason}"
        );
    }
}

/// A coarse sphere (size 5% of the CLI's box diagonal, distance 0.5%): its
/// samples are cospherical up to rounding, and flat tets there have
/// circumcenters 1e12 away. A dual edge to such a point, handed to the oracle
/// unclipped, gave crossings 1e-4 off the surface and a run that ended in
/// needles and non-manifold edges; dual edges are now clipped to the box in
/// the facet's frame. Every vertex must be on the sphere, the run complete.
#[test]
fn a_coarse_sphere_keeps_every_vertex_on_the_surface() {
    let s = builtin::sphere();
    let params = MeshingParams::new(
        DelSmSurf1Params::default()
            .with_angle(30.0)
            .with_uniform_size(0.190_525_588_832_576_53)
            .with_distance(0.019_052_558_883_257_655),
    )
    .with_min_size(0.003_810_511_776_651_530_6)
    .with_max_vertices(20_000);
    let (mesh, report) = run(&s, params);
    for p in &mesh.positions {
        assert!((p.length() - 1.0).abs() < 1e-9, "vertex {p} off the sphere");
    }
    assert!(report.complete, "{:?}", report.stop_reason);
    mesh.validate().expect("closed, manifold, oriented");
    assert!(
        report.min_angle_deg >= 30.0 - 1e-9,
        "{}",
        report.min_angle_deg
    );
}

#[test]
fn a_mesh_with_a_part_smaller_than_the_size_keeps_the_part() {
    use oracle::MeshSurface;
    // The unit sphere as a mesh, and a copy of radius 0.08 beside it, below the default
    // size (2% of the diagonal, 0.1). The initial ring around the small part's seed used to
    // miss it, so its seed stayed alone, without restricted facets, and the part was dropped
    // without a word. (The ring now shrinks to meet it; coverage would catch it too.)
    let sphere = run(
        &builtin::sphere(),
        DelSmSurf1Params::default()
            .with_uniform_size(Length::Relative(0.03))
            .with_distance(Length::Relative(0.002)),
    )
    .0;
    let n = sphere.positions.len() as u32;
    let mut positions = sphere.positions.clone();
    positions.extend(
        sphere
            .positions
            .iter()
            .map(|p| *p * 0.08 + DVec3::new(3.0, 0.5, 0.0)),
    );
    let mut triangles = sphere.triangles.clone();
    triangles.extend(sphere.triangles.iter().map(|t| t.map(|i| i + n)));
    let input = MeshSurface::new(TriMesh::new(positions, triangles)).expect("a clean mesh");
    let (mesh, report) = run(&input, MeshingParams::default());
    assert!(report.complete, "{:?}", report.stop_reason);
    assert!(report.closed && report.manifold, "{report:?}");
    assert_eq!(report.components, 2, "{report:?}");
    assert_eq!(report.genus, Some(0));
    mesh.validate().unwrap();
}
