//! Cone points of a triangle mesh: vertices where the surface comes to a point without a
//! crease, such as the tip of a cone tessellated as a fan of many thin triangles (no edge
//! there is sharp, so [`crate::detect_features`] finds no corner and the tip is cut off at
//! the size bound).
//!
//! Around a cone's tip the angles of the faces at the tip add up to Σ = 2π sin α (α the
//! half-angle), less than the 2π of a smooth point, and the normals of opposite sides differ
//! by 180° − 2α. The tip is a corner when that is the feature angle θ or more: Σ ≤ 2π cos(θ/2)
//! (within [`crate::features::ANGLE_TOLERANCE_DEG`]). Scan noise makes single vertices as
//! pointed, so the same must hold at three scales: Σ measured as the length of the surface's
//! intersection with a sphere of radius `scale` (and half and twice it) around the vertex (the
//! faces reached from it inside the sphere), divided by the radius. A real tip keeps its angle at every scale up to
//! its height; noise flattens out within a few of its faces. A part that the sphere holds
//! whole (no crossing) is too small to count.

use glam::DVec3;
use rayon::prelude::*;

use crate::{EdgeTable, TriMesh};

/// The spheres' radii, per `scale`, on which a cone point must be sharp.
const SCALES: [f64; 3] = [0.5, 1.0, 2.0];

/// The cone points of `mesh` sharp at the feature angle `angle_deg` on the spheres of radius
/// half, once and twice `scale` around them (see the module docs). Vertices on the boundary, on a non-manifold
/// edge or next to a zero-area face are none, nor are the points of `skip` (the detected
/// creases' curves and corners, which protection has already).
pub fn cone_points(mesh: &TriMesh, angle_deg: f64, scale: f64, skip: &[DVec3]) -> Vec<DVec3> {
    if !(scale > 0.0 && scale.is_finite()) {
        return Vec::new();
    }
    let n = mesh.num_vertices();
    let table = EdgeTable::new(n, &mesh.triangles);
    let mut faces_at: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (f, t) in mesh.triangles.iter().enumerate() {
        for &v in t {
            if let Some(list) = faces_at.get_mut(v as usize) {
                list.push(f as u32);
            }
        }
    }
    // Every edge at a vertex used by two faces: no boundary, no seam.
    let mut closed = vec![true; n];
    for e in 0..table.len() as u32 {
        if table.uses(e).len() != 2 {
            for v in table.edge(e) {
                closed[v as usize] = false;
            }
        }
    }
    let limit = std::f64::consts::TAU
        * (0.5 * (angle_deg - crate::features::ANGLE_TOLERANCE_DEG).max(0.0))
            .to_radians()
            .cos();
    let skip: rustc_hash::FxHashSet<[u64; 3]> = skip
        .iter()
        .map(|p| p.to_array().map(f64::to_bits))
        .collect();
    (0..n)
        .into_par_iter()
        .filter(|&v| closed[v] && !faces_at[v].is_empty())
        .filter_map(|v| {
            let p = mesh.positions[v];
            if skip.contains(&p.to_array().map(f64::to_bits)) {
                return None;
            }
            let at_vertex = angle_sum(mesh, v as u32, &faces_at[v])?;
            if at_vertex > limit {
                return None;
            }
            // At half, once and twice the scale: noise can look pointed at one scale by
            // chance (two vertices of the noisy torus, 308° and 309° at the vertex, were 311°
            // and 297° at the scale but 366° and 365° at twice it). No crossing: the part
            // around the vertex is smaller than the sphere.
            SCALES
                .iter()
                .all(|&k| {
                    let at = sphere_angle(mesh, &table, p, k * scale, &faces_at[v]);
                    at > 0.0 && at <= limit
                })
                .then_some(p)
        })
        .collect()
}

/// The sum of the angles at vertex `v` of its faces `faces`; None where one is degenerate.
fn angle_sum(mesh: &TriMesh, v: u32, faces: &[u32]) -> Option<f64> {
    let mut sum = 0.0;
    for &f in faces {
        let t = mesh.triangles[f as usize];
        let k = t.iter().position(|&i| i == v)?;
        let p = mesh.positions[v as usize];
        let a = mesh.positions[t[(k + 1) % 3] as usize] - p;
        let b = mesh.positions[t[(k + 2) % 3] as usize] - p;
        let angle = a.angle_between(b);
        if !(angle > 0.0 && angle.is_finite()) {
            return None;
        }
        sum += angle;
    }
    Some(sum)
}

/// The length of the surface's intersection with the sphere of radius `rho` about `center`,
/// divided by `rho`: over the faces reached from `start` (edge to edge) that meet the
/// sphere, each crossed along the chord between the points where its edges cross it. A
/// smooth point gives about 2π, a cone's tip 2π sin α.
fn sphere_angle(mesh: &TriMesh, table: &EdgeTable, center: DVec3, rho: f64, start: &[u32]) -> f64 {
    let inside = |i: u32| mesh.positions[i as usize].distance_squared(center) < rho * rho;
    let mut seen: rustc_hash::FxHashSet<u32> = start.iter().copied().collect();
    let mut queue: Vec<u32> = start.to_vec();
    let mut length = 0.0;
    while let Some(f) = queue.pop() {
        let t = mesh.triangles[f as usize];
        let crossings: Vec<DVec3> = (0..3)
            .flat_map(|k| {
                let (a, b) = (
                    mesh.positions[t[k] as usize],
                    mesh.positions[t[(k + 1) % 3] as usize],
                );
                sphere_crossings(a, b, center, rho)
            })
            .collect();
        if let [x, y] = crossings.as_slice() {
            length += x.distance(*y);
        }
        // Faces that reach into the sphere lead on to their neighbours.
        if crossings.is_empty() && !t.iter().any(|&i| inside(i)) {
            continue;
        }
        for e in table.face_edges(f as usize) {
            if e == crate::edges::NONE {
                continue;
            }
            for u in table.uses(e) {
                if seen.insert(u.face) {
                    queue.push(u.face);
                }
            }
        }
    }
    length / rho
}

/// The points of the segment `[a, b]` at distance `rho` from `center` (none, one or two).
fn sphere_crossings(a: DVec3, b: DVec3, center: DVec3, rho: f64) -> impl Iterator<Item = DVec3> {
    // |a + t d − c|² = ρ²: t² |d|² + 2 t d·(a − c) + |a − c|² − ρ² = 0.
    let d = b - a;
    let m = a - center;
    let (qa, qb, qc) = (
        d.length_squared(),
        2.0 * d.dot(m),
        m.length_squared() - rho * rho,
    );
    let disc = qb * qb - 4.0 * qa * qc;
    let roots = if qa > 0.0 && disc >= 0.0 {
        let s = disc.sqrt();
        [(-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa)]
    } else {
        [f64::NAN; 2]
    };
    // A root at an end is counted on the segment that starts there only.
    roots
        .into_iter()
        .filter(|t| (0.0..1.0).contains(t))
        .map(move |t| a + t * d)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cone of half-angle `alpha` (degrees) and height 1 over a disc, tip at the origin
    /// pointing down, as a fan of `n` triangles with a ring every `1 / rings` of the height
    /// and a flat base.
    fn cone(alpha: f64, n: usize, rings: usize) -> TriMesh {
        let tan = alpha.to_radians().tan();
        let mut p = vec![DVec3::ZERO];
        for r in 1..=rings {
            let h = r as f64 / rings as f64;
            for k in 0..n {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                p.push(DVec3::new(h * tan * a.cos(), h * tan * a.sin(), h));
            }
        }
        p.push(DVec3::new(0.0, 0.0, 1.0));
        let ring = |r: usize, k: usize| (1 + (r - 1) * n + k % n) as u32;
        let mut t = Vec::new();
        for k in 0..n {
            t.push([0, ring(1, k + 1), ring(1, k)]);
            for r in 1..rings {
                let (a, b, c, d) = (
                    ring(r, k),
                    ring(r, k + 1),
                    ring(r + 1, k + 1),
                    ring(r + 1, k),
                );
                t.extend([[a, b, c], [a, c, d]]);
            }
            t.push([ring(rings, k), ring(rings, k + 1), (p.len() - 1) as u32]);
        }
        TriMesh::new(p, t)
    }

    /// The cone points of `m` at `scale`, past its detected creases (as protection asks).
    fn found(m: &TriMesh, scale: f64) -> Vec<DVec3> {
        let f = crate::detect_features(m, &crate::FeatureOptions::default());
        let skip: Vec<DVec3> = f
            .corners
            .iter()
            .copied()
            .chain(f.curves.iter().flat_map(|c| c.points.clone()))
            .collect();
        cone_points(m, 60.0, scale, &skip)
    }

    #[test]
    fn a_sharp_cone_tip_is_a_cone_point_and_a_blunt_one_is_not() {
        for alpha in [10.0, 30.0, 55.0] {
            assert_eq!(
                found(&cone(alpha, 64, 10), 0.3),
                vec![DVec3::ZERO],
                "half-angle {alpha}"
            );
        }
        // At 65° the sides' normals differ by 50°, under the feature angle.
        assert!(found(&cone(65.0, 64, 10), 0.3).is_empty());
        // A skipped point (a detected corner) is not found again.
        assert!(cone_points(&cone(30.0, 64, 10), 60.0, 0.3, &[DVec3::ZERO]).is_empty());
    }

    #[test]
    fn a_spike_of_noise_is_no_cone_point_at_a_larger_scale() {
        // A slab whose top grid (spacing 0.1) has one vertex raised 0.08 into a spike one
        // ring wide: no edge of it is sharp at 60°, but its faces' angles add up to less
        // than 2π cos 30°.
        let n = 21;
        let mut p = Vec::new();
        for z in [0.0, -1.0] {
            for j in 0..n {
                for i in 0..n {
                    p.push(DVec3::new(i as f64 * 0.1, j as f64 * 0.1, z));
                }
            }
        }
        let spike = (n / 2) * n + n / 2;
        p[spike].z = 0.08;
        let (nn, off) = (n as u32, (n * n) as u32);
        let mut t = Vec::new();
        for j in 0..nn - 1 {
            for i in 0..nn - 1 {
                let a = j * nn + i;
                t.extend([[a, a + 1, a + 1 + nn], [a, a + 1 + nn, a + nn]]);
                t.extend([
                    [a + off, a + 1 + nn + off, a + 1 + off],
                    [a + off, a + nn + off, a + 1 + nn + off],
                ]);
            }
        }
        let rim: Vec<u32> = (0..nn)
            .chain((1..nn).map(|j| j * nn + nn - 1))
            .chain((0..nn - 1).rev().map(|i| (nn - 1) * nn + i))
            .chain((1..nn - 1).rev().map(|j| j * nn))
            .collect();
        for k in 0..rim.len() {
            let (a, b) = (rim[k], rim[(k + 1) % rim.len()]);
            t.extend([[b, a, a + off], [b, a + off, b + off]]);
        }
        let m = TriMesh::new(p, t);
        assert!(m.summary().manifold(), "the slab is closed");
        // At the spike's own scale it is a cone point; five rings out the slab is flat.
        assert_eq!(found(&m, 0.05), vec![DVec3::new(1.0, 1.0, 0.08)]);
        assert!(found(&m, 0.5).is_empty());
    }
}
