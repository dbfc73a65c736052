//! Test meshes shared by the integration tests of this crate.

use glam::DVec3;
use oracle::TriMesh;
use rand::Rng;
use rand_pcg::Pcg64;

/// Regular octahedron with vertices at `center ± r` along the axes, outward-oriented.
pub fn octahedron(center: DVec3, r: f64) -> TriMesh {
    let p = vec![
        center + r * DVec3::X,
        center - r * DVec3::X,
        center + r * DVec3::Y,
        center - r * DVec3::Y,
        center + r * DVec3::Z,
        center - r * DVec3::Z,
    ];
    let t = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    TriMesh::new(p, t)
}

/// Subdivided octahedron projected to the unit sphere (closed, convex, all vertices on it).
pub fn icosphere(levels: usize) -> TriMesh {
    let mut m = octahedron(DVec3::ZERO, 1.0);
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut tris = Vec::new();
        let mut pos = m.positions.clone();
        let mut midpoint = |a: u32, b: u32, pos: &mut Vec<DVec3>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                pos.push((0.5 * (pos[a as usize] + pos[b as usize])).normalize());
                (pos.len() - 1) as u32
            })
        };
        for &[a, b, c] in &m.triangles {
            let ab = midpoint(a, b, &mut pos);
            let bc = midpoint(b, c, &mut pos);
            let ca = midpoint(c, a, &mut pos);
            tris.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        m = TriMesh::new(pos, tris);
    }
    m
}

/// A uniformly random unit vector (rejection sampling in the unit ball).
pub fn random_unit(rng: &mut Pcg64) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        let l = v.length();
        if l > 0.1 && l <= 1.0 {
            return v / l;
        }
    }
}
