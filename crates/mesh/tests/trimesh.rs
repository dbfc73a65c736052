//! The diagnostics and clean-up operations of [`TriMesh`] on small meshes whose
//! answers are known: cubes, tori, bow-ties, soups.

use glam::DVec3;
use mesh::{MeshDefect, TriMesh};

/// Orients every triangle of a convex mesh away from the centroid.
fn orient_convex(positions: &[DVec3], tris: &mut [[u32; 3]]) {
    let c = positions.iter().copied().sum::<DVec3>() / positions.len() as f64;
    for t in tris {
        let [a, b, d] = t.map(|i| positions[i as usize]);
        if (b - a).cross(d - a).dot(a - c) < 0.0 {
            t.swap(1, 2);
        }
    }
}

fn cube_at(offset: DVec3) -> TriMesh {
    let positions: Vec<DVec3> = (0..8)
        .map(|i| offset + DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64))
        .collect();
    let mut tris = vec![
        [0, 1, 3],
        [0, 3, 2],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 3, 7],
        [2, 7, 6],
        [0, 2, 6],
        [0, 6, 4],
        [1, 3, 7],
        [1, 7, 5],
    ];
    orient_convex(&positions, &mut tris);
    TriMesh::new(positions, tris)
}

fn cube() -> TriMesh {
    cube_at(DVec3::ZERO)
}

fn torus_grid(nu: u32, nv: u32) -> TriMesh {
    let (r_big, r_small) = (1.0, 0.35);
    let mut positions = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let u = i as f64 / nu as f64 * std::f64::consts::TAU;
            let v = j as f64 / nv as f64 * std::f64::consts::TAU;
            let rho = r_big + r_small * v.cos();
            positions.push(DVec3::new(rho * u.cos(), rho * u.sin(), r_small * v.sin()));
        }
    }
    let id = |i: u32, j: u32| (i % nu) * nv + (j % nv);
    let mut tris = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriMesh::new(positions, tris)
}

fn concat(a: &TriMesh, b: &TriMesh) -> TriMesh {
    let off = a.positions.len() as u32;
    let mut m = a.clone();
    m.positions.extend_from_slice(&b.positions);
    m.triangles
        .extend(b.triangles.iter().map(|t| t.map(|i| i + off)));
    m
}

#[test]
fn cube_is_valid_genus0() {
    let m = cube();
    let t = m.topology();
    assert_eq!((t.vertices, t.edges, t.faces), (8, 18, 12));
    assert_eq!(t.euler_characteristic, 2);
    assert_eq!(t.genus, Some(0));
    assert_eq!(t.components, 1);
    assert!(t.closed && t.edge_manifold && t.vertex_manifold && t.consistently_oriented);
    assert!((t.signed_volume - 1.0).abs() < 1e-12);
    assert!(t.outward);
    assert_eq!(m.validate(), Ok(()));
    let b = m.bbox();
    assert_eq!((b.min, b.max), (DVec3::ZERO, DVec3::ONE));
    // Vertex normal at the corner (1,1,1) points along the diagonal.
    let vn = m.vertex_normals()[7];
    assert!((vn - DVec3::ONE.normalize()).length() < 1e-12, "{vn}");
}

#[test]
fn inward_cube_is_rejected() {
    let mut m = cube();
    for t in &mut m.triangles {
        t.swap(1, 2);
    }
    assert!(m.topology().consistently_oriented);
    assert!(matches!(
        m.validate(),
        Err(MeshDefect::InwardOriented { .. })
    ));
}

#[test]
fn torus_grid_has_genus1() {
    let m = torus_grid(24, 12);
    let t = m.topology();
    assert_eq!(t.euler_characteristic, 0);
    assert_eq!(t.genus, Some(1));
    assert!(t.consistently_oriented && t.outward, "{t:?}");
    assert_eq!(m.validate(), Ok(()));
    let q = m.quality();
    assert!(q.min_angle_deg > 0.0 && q.max_angle_deg < 180.0);
    assert!((q.mean_angle_deg - 60.0).abs() < 1e-9);
}

#[test]
fn open_mesh_has_one_loop() {
    let mut m = cube();
    // Drop the two triangles of the z = 1 face (vertices 4..8).
    m.triangles.retain(|t| !t.iter().all(|&i| i >= 4));
    assert_eq!(m.triangles.len(), 10);
    let t = m.topology();
    assert!(!t.closed);
    assert_eq!(t.boundary_edges, 4);
    assert_eq!(t.boundary_loops, 1);
    assert_eq!(t.genus, None);
    let loops = m.boundary_loops();
    assert_eq!(loops.len(), 1);
    let mut l = loops[0].clone();
    l.sort_unstable();
    assert_eq!(l, vec![4, 5, 6, 7]);
    assert!(matches!(
        m.validate(),
        Err(MeshDefect::Open {
            boundary_edges: 4,
            boundary_loops: 1,
            ..
        })
    ));
}

#[test]
fn three_faces_on_one_edge() {
    let positions = vec![
        DVec3::ZERO,
        DVec3::Z,
        DVec3::X,
        DVec3::Y,
        DVec3::new(-1.0, -1.0, 0.0),
    ];
    let m = TriMesh::new(positions, vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]]);
    let t = m.topology();
    assert_eq!(t.non_manifold_edges, 1);
    assert_eq!(t.non_manifold_edge_list, vec![[0, 1]]);
    assert!(!t.edge_manifold && !t.consistently_oriented);
    // The mesh is also open, and validate reports that first.
    assert!(matches!(m.validate(), Err(MeshDefect::Open { .. })));
}

#[test]
fn bow_tie_vertex() {
    // Two tetrahedra touching at one vertex.
    let tet = |o: DVec3| {
        let p = vec![o, o + DVec3::X, o + DVec3::Y, o + DVec3::Z];
        let mut t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        orient_convex(&p, &mut t);
        TriMesh::new(p, t)
    };
    let a = tet(DVec3::ZERO);
    // The point reflection of `a` through its vertex X meets `a` only at X.
    let mut b = a.clone();
    for p in &mut b.positions {
        *p = 2.0 * DVec3::X - *p;
    }
    for t in &mut b.triangles {
        t.swap(1, 2); // a point reflection flips orientation
    }
    let m = concat(&a, &b);
    let m = m.merge_duplicate_positions();
    assert_eq!(m.positions.len(), 7);
    let t = m.topology();
    assert!(t.closed && t.edge_manifold);
    assert_eq!(t.non_manifold_vertices, 1);
    assert!(!t.vertex_manifold);
    assert_eq!(t.components, 1);
    assert_eq!(t.genus, None);
    assert!(matches!(
        m.validate(),
        Err(MeshDefect::NonManifoldVertex { fans: 2, .. })
    ));
}

#[test]
fn flipped_face_is_detected() {
    let mut m = cube();
    m.triangles[5].swap(0, 1);
    let t = m.topology();
    assert!(t.closed && t.edge_manifold && t.vertex_manifold);
    assert!(!t.consistently_oriented);
    assert_eq!(t.misoriented_edges, 3);
    assert!(matches!(
        m.validate(),
        Err(MeshDefect::InconsistentOrientation { count: 3, .. })
    ));
}

#[test]
fn two_components_sum_genus() {
    let m = concat(&cube(), &cube_at(DVec3::splat(3.0)));
    let t = m.topology();
    assert_eq!(t.components, 2);
    assert_eq!(t.genus, Some(0));
    assert_eq!(t.euler_characteristic, 4);
    let m = concat(&torus_grid(16, 8), &cube_at(DVec3::splat(3.0)));
    let t = m.topology();
    assert_eq!(t.components, 2);
    assert_eq!(t.genus, Some(1));
    assert_eq!(m.validate(), Ok(()));
}

#[test]
fn check_indices_names_the_problem() {
    let mut m = cube();
    m.triangles[3][2] = 8;
    assert_eq!(
        m.check_indices(),
        Err(MeshDefect::IndexOutOfRange {
            face: 3,
            corner: 2,
            index: 8,
            num_vertices: 8
        })
    );
    let mut m = cube();
    m.positions[6].y = f64::NAN;
    assert!(matches!(
        m.check_indices(),
        Err(MeshDefect::NonFinitePosition { vertex: 6, .. })
    ));
    assert!(cube().check_indices().is_ok());
}

#[test]
fn welding_a_soup() {
    let c = cube();
    let mut soup = TriMesh::default();
    for t in &c.triangles {
        let base = soup.positions.len() as u32;
        for &i in t {
            soup.positions.push(c.positions[i as usize]);
        }
        soup.triangles.push([base, base + 1, base + 2]);
    }
    // An unused vertex and a -0.0 coordinate must not survive as separate vertices.
    soup.positions.push(DVec3::splat(9.0));
    soup.positions[0] = DVec3::new(-0.0, soup.positions[0].y, soup.positions[0].z);
    assert!(!soup.topology().closed);
    let m = soup.merge_duplicate_positions();
    assert_eq!(m.positions.len(), 8);
    assert_eq!(m.triangles.len(), 12);
    assert_eq!(m.validate(), Ok(()));
}

#[test]
fn degenerate_and_duplicate_faces() {
    let mut m = cube();
    m.positions.push(DVec3::new(0.5, 0.0, 0.0)); // on edge 0-1
    let t0 = m.triangles[0];
    m.triangles.push([t0[1], t0[2], t0[0]]); // rotation
    m.triangles.push([t0[0], t0[2], t0[1]]); // flipped
    m.triangles.push([0, 0, 3]); // repeated index
    m.triangles.push([0, 1, 8]); // collinear
    assert_eq!(m.remove_degenerate_and_duplicate_faces(), (2, 2));
    assert_eq!(m.triangles, cube().triangles);
}

#[test]
fn quality_of_equilateral_and_right_triangles() {
    let h = 3f64.sqrt() / 2.0;
    let m = TriMesh::new(
        vec![DVec3::ZERO, DVec3::X, DVec3::new(0.5, h, 0.0)],
        vec![[0, 1, 2]],
    );
    let q = m.quality();
    assert!((q.min_angle_deg - 60.0).abs() < 1e-9);
    assert!((q.max_angle_deg - 60.0).abs() < 1e-9);
    assert!((q.max_radius_edge_ratio - 1.0 / 3f64.sqrt()).abs() < 1e-12);
    assert_eq!(q.share_below_30, 0.0);
    let m = TriMesh::new(
        vec![
            DVec3::ZERO,
            DVec3::new(4.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2]],
    );
    let q = m.quality();
    assert!((q.max_angle_deg - 90.0).abs() < 1e-9);
    assert!((q.min_angle_deg - 0.25f64.atan().to_degrees()).abs() < 1e-9);
    // Right triangle: R = hypotenuse / 2.
    assert!((q.max_radius_edge_ratio - 17f64.sqrt() / 2.0).abs() < 1e-12);
    assert_eq!(q.share_below_30, 1.0);
    let n = m.face_normals();
    assert!((n[0] - DVec3::Z).length() < 1e-15);
}
