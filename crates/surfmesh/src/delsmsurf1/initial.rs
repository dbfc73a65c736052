//! The initial sample: a small patch of surface points around a seed on
//! every connected component, so every component has restricted facets from
//! the start (the role of the paper's persistent triangles).

use del3d::InsertOutcome;
use glam::DVec3;
use oracle::Surface;

use crate::restricted::RestrictedDelaunay;
use crate::MeshingError;

/// Insert the initial sample (and, if it does not span three dimensions,
/// the spanning points): the number of vertices inserted.
///
/// # Errors
/// No seed point, samples that stay flat, or a kernel failure.
pub(super) fn insert_initial_sample<S: Surface + ?Sized>(
    rd: &mut RestrictedDelaunay<'_, S>,
    spacing: &dyn Fn(DVec3) -> f64,
    seed: u64,
    min_size: f64,
) -> Result<usize, MeshingError> {
    let surface = rd.surface();
    let initial = initial_sample(surface, spacing, seed, min_size);
    if initial.is_empty() {
        return Err(MeshingError::NoSurface);
    }
    let mut spread = Spread {
        kept: Vec::with_capacity(initial.len()),
        min_size,
        inserted: 0,
    };
    spread.insert(rd, initial)?;
    if rd.triangulation().dimension() < 3 {
        spread.insert(rd, spanning_points(surface))?;
    }
    if rd.triangulation().dimension() < 3 {
        return Err(MeshingError::InvalidParameter(format!(
            "the surface is smaller than the minimum size {:.3e}: its samples do not span three \
             dimensions; lower the minimum size (--min-size) or the bounding box",
            min_size
        )));
    }
    Ok(spread.inserted)
}

/// Initial points kept at least the minimum size apart: a ring wider than a
/// small component projects several points onto nearly the same spot, and
/// near-duplicates would give needle triangles no refinement removes.
struct Spread {
    kept: Vec<DVec3>,
    min_size: f64,
    inserted: usize,
}

impl Spread {
    fn insert<S: Surface + ?Sized>(
        &mut self,
        rd: &mut RestrictedDelaunay<'_, S>,
        points: Vec<DVec3>,
    ) -> Result<(), MeshingError> {
        for p in points {
            let far = self.kept.iter().all(|q| (*q - p).length() >= self.min_size);
            if far {
                self.kept.push(p);
                if let InsertOutcome::Inserted(_) = rd.insert(p, None)? {
                    self.inserted += 1;
                }
            }
        }
        Ok(())
    }
}

/// Points on the surface to start refinement from.
///
/// Around each seed `s` (one per component, from [`Surface::seed_points`])
/// the surface is sampled on a ring of `RING` points at tangential distance
/// `spacing(s)`, projected back onto the surface along the normal. A flat
/// ring around a surface point has Voronoi edges that cross the surface near
/// `s`, so the component is seen by the restricted triangulation at once.
/// A component smaller than the spacing (a speck, a thin bar) is missed by the
/// projecting segments, so a ring point that finds no surface is tried again at
/// half the distance, down to `min_size`: one seed without neighbours has no
/// restricted facet, and the component would be lost.
pub(super) fn initial_sample<S: Surface + ?Sized>(
    surface: &S,
    spacing: &dyn Fn(DVec3) -> f64,
    seed: u64,
    min_size: f64,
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
        for k in 0..RING {
            let theta = phase + std::f64::consts::TAU * k as f64 / RING as f64;
            let dir = theta.cos() * t1 + theta.sin() * t2;
            let mut rho = spacing(p);
            // At most 30 halvings (a billionth of the spacing), whatever `min_size` is.
            for _ in 0..30 {
                let q = p + rho * dir;
                surface.segment_crossings(q - rho * n, q + rho * n, &mut crossings);
                let nearest = crossings.iter().min_by(|a, b| {
                    (a.point - q)
                        .length_squared()
                        .total_cmp(&(b.point - q).length_squared())
                });
                if let Some(c) = nearest {
                    points.push(c.point);
                    break;
                }
                rho *= 0.5;
                if rho < min_size {
                    break;
                }
            }
        }
    }
    points
}

/// Extra surface points along lines through the bounding box, used only
/// when the initial sample does not span three dimensions (e.g. a planar
/// patch): the crossings of the three axis-parallel lines through the box
/// center and of the four main diagonals.
pub(super) fn spanning_points<S: Surface + ?Sized>(surface: &S) -> Vec<DVec3> {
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
