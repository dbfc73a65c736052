//! The initial sample: a small patch of surface points around a seed on
//! every connected component, so every component has restricted facets from
//! the start (the role of the paper's persistent triangles).

use glam::DVec3;
use oracle::Surface;

/// Points on the surface to start refinement from.
///
/// Around each seed `s` (one per component, from [`Surface::seed_points`])
/// the surface is sampled on a ring of `RING` points at tangential distance
/// `spacing(s)`, projected back onto the surface along the normal. A flat
/// ring around a surface point has Voronoi edges that cross the surface near
/// `s`, so the component is seen by the restricted triangulation at once.
pub fn initial_sample<S: Surface + ?Sized>(
    surface: &S,
    spacing: &dyn Fn(DVec3) -> f64,
    seed: u64,
) -> Vec<DVec3> {
    const RING: usize = 6;
    let mut points = Vec::new();
    let mut crossings = Vec::new();
    let phase = (seed % 1000) as f64 * 0.618_033_988_749_895;
    for s in surface.seed_points() {
        let (p, n) = surface.closest_point(s);
        if !p.is_finite() {
            continue;
        }
        points.push(p);
        let n = if n.length_squared() > 0.0 {
            n.normalize()
        } else {
            DVec3::Z
        };
        let (t1, t2) = n.any_orthonormal_pair();
        let rho = spacing(p);
        for k in 0..RING {
            let theta = phase + std::f64::consts::TAU * k as f64 / RING as f64;
            let q = p + rho * (theta.cos() * t1 + theta.sin() * t2);
            surface.segment_crossings(q - rho * n, q + rho * n, &mut crossings);
            if let Some(c) = crossings.iter().min_by(|a, b| {
                (a.point - q)
                    .length_squared()
                    .total_cmp(&(b.point - q).length_squared())
            }) {
                points.push(c.point);
            }
        }
    }
    points
}

/// Extra surface points along lines through the bounding box, used only
/// when the initial sample does not span three dimensions (e.g. a planar
/// patch): the crossings of the three axis-parallel lines through the box
/// center and of the four main diagonals.
pub fn spanning_points<S: Surface + ?Sized>(surface: &S) -> Vec<DVec3> {
    let b = surface.bbox();
    let c = b.center();
    let h = 0.5 * (b.max - b.min);
    let mut out = Vec::new();
    let mut crossings = Vec::new();
    let dirs = [
        DVec3::X,
        DVec3::Y,
        DVec3::Z,
        DVec3::new(1.0, 1.0, 1.0),
        DVec3::new(1.0, 1.0, -1.0),
        DVec3::new(1.0, -1.0, 1.0),
        DVec3::new(-1.0, 1.0, 1.0),
    ];
    for d in dirs {
        let d = d * h;
        surface.segment_crossings(c - d, c + d, &mut crossings);
        out.extend(crossings.iter().map(|x| x.point));
    }
    out
}
