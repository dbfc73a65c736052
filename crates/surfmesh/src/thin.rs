//! The check, before refinement, that the surface is not mostly thinner than the minimum
//! size: a plate, a coin or two parts pressed together whose two sides are closer than
//! `min_size` over most of their area.
//!
//! The restricted Delaunay facets of such a surface join its two sides until the samples are
//! about as close as the sides are (the dual edges of one side's facets cross the other side
//! too), and no refinement goes below the minimum size: the run refines the whole thin area
//! to the minimum size, stops with non-manifold vertices everywhere, and sealing rebuilds
//! most of the output. A disc 0.002 thick in a box of diagonal 3.4 took 169 s for that
//! (200755 Voronoi-edge and 14485 manifold insertions, 80186 vertices pinched by sealing).
//! Two inside tests at each of the run's surface samples tell it in milliseconds (inside
//! tests, not crossing queries: a crossing query is a root finding, dozens of evaluations of
//! a field that may be a Python function), and the fix (a smaller `--min-size`, or a thicker
//! part) is the user's to choose: the sampling the thin parts need is as fine as their
//! thickness, millions of vertices for that disc.
//!
//! Only surfaces whose thin area is both most of the surface and large at the minimum size
//! are refused: where a thin part is small or a minor share of the surface (two boxes a gap
//! apart on one face pair, a tiny part in a big box), the run costs little more and its
//! output, complete or sealed, is usually what the user wants.

use glam::DVec3;
use oracle::Surface;
use rayon::prelude::*;

/// Surface samples a run takes (once: DelSmSurf1's coverage witnesses are the same points).
pub(crate) const SAMPLES: usize = 2000;
/// A probe starts this share of its length off the sample, clear of the sample's own sheet.
const SKIP: f64 = 0.02;
/// Crossing queries that measure the gap (at an even pick of the thin samples).
const GAP_QUERIES: usize = 64;
/// A crossing counts as another sheet when the surface there faces the probe at least this
/// much (|cos|; see [`other_sheet_along`]).
const FACING: f64 = 0.5;
/// Refused when at least this share of the samples is thin ...
const THIN_SHARE: f64 = 0.5;
/// ... and refining the thin area to the minimum size would take at least this many
/// vertices (thin area / min_size²).
const THIN_VERTICES: f64 = 50_000.0;

/// Where the surface is thinner than the minimum size: the share of its area (of the
/// samples) whose other side or another part is within `min_size` along the normal, and
/// how far the other side is.
#[derive(Clone, Debug)]
pub(crate) struct Thinness {
    /// Share of the samples with another sheet within `min_size` along the normal.
    pub share: f64,
    /// Estimated area of the thin part of the surface.
    pub thin_area: f64,
    /// The median distance to the other sheet over (an even pick of) the thin samples.
    pub median_gap: f64,
    /// A thin sample.
    pub example: DVec3,
}

/// Measure how much of `surface` is thinner than `min_size` (see the module's doc) at
/// `samples` (points and outward normals, evenly spread: `oracle::lfs::sample_surface`);
/// `None` when nothing is, or there are too few samples to say.
pub(crate) fn measure<S: Surface + ?Sized>(
    surface: &S,
    samples: &[(DVec3, DVec3)],
    min_size: f64,
) -> Option<Thinness> {
    if !(min_size > 0.0 && min_size.is_finite()) {
        return None;
    }
    if samples.len() < 16 {
        return None;
    }
    if !surface.bounds_a_solid() {
        return None;
    }
    // Thin samples by inside tests along the normal; the gap by a crossing query, only at an
    // even pick of the thin ones.
    let thin_at: Vec<bool> = samples
        .par_iter()
        .map(|&(p, n)| other_side_within(surface, p, n, min_size))
        .collect();
    let thin: Vec<&(DVec3, DVec3)> = samples
        .iter()
        .zip(&thin_at)
        .filter_map(|(s, &t)| t.then_some(s))
        .collect();
    let first = thin.first()?.0;
    let stride = thin.len().div_ceil(GAP_QUERIES);
    let mut gaps: Vec<(f64, DVec3)> = thin
        .par_iter()
        .step_by(stride)
        .filter_map(|&&(p, n)| Some((nearest_other_sheet(surface, p, n, min_size)?, p)))
        .collect();
    gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (median_gap, example) = gaps
        .get(gaps.len() / 2)
        .copied()
        .unwrap_or((min_size, first));
    let share = thin.len() as f64 / samples.len() as f64;
    Some(Thinness {
        share,
        thin_area: share * sampled_area(samples),
        median_gap,
        example,
    })
}

/// Whether the surface's other side or another part is within `min_size` of the surface
/// point `p` along its outward normal `n`: `min_size` inward is outside again, or as far
/// outward is inside. (Two inside tests; a thin plate against another part can hide the
/// plate from one sample, not from most.)
fn other_side_within<S: Surface + ?Sized>(surface: &S, p: DVec3, n: DVec3, min_size: f64) -> bool {
    let n = n.normalize_or_zero();
    n != DVec3::ZERO
        && (!surface.is_inside(p - min_size * n) || surface.is_inside(p + min_size * n))
}

/// The distance from `p` along ±`n` to the nearest crossing within `min_size` that faces
/// the probe, if any.
fn nearest_other_sheet<S: Surface + ?Sized>(
    surface: &S,
    p: DVec3,
    n: DVec3,
    min_size: f64,
) -> Option<f64> {
    let n = n.normalize_or_zero();
    let mut crossings = Vec::new();
    [n, -n]
        .into_iter()
        .filter_map(|dir| {
            other_sheet_along(surface, p, dir, SKIP * min_size, min_size, &mut crossings)
        })
        .reduce(f64::min)
}

/// The distance from `p` along the unit `dir` to the first crossing between `skip` and
/// `reach` where the surface faces the probe (|cos| ≥ [`FACING`]), if any: another sheet of
/// the surface than the one at `p`. A probe leaving at a small angle to a curved face through
/// `p` meets that face again obliquely (its normal at 90° − α to the probe), and one running
/// along a face that meets `p`'s at an edge grazes it; a sheet across a wall or a gap faces the
/// probe. `crossings` is scratch.
pub(crate) fn other_sheet_along<S: Surface + ?Sized>(
    surface: &S,
    p: DVec3,
    dir: DVec3,
    skip: f64,
    reach: f64,
    crossings: &mut Vec<oracle::Crossing>,
) -> Option<f64> {
    surface.segment_crossings(p + skip * dir, p + reach * dir, crossings);
    let c = crossings
        .iter()
        .find(|c| c.normal.dot(dir).abs() >= FACING)?;
    Some(skip + c.t * (reach - skip))
}

impl Thinness {
    /// Whether the run should not start: most of the surface is thin, and its thin area
    /// would take [`THIN_VERTICES`] vertices at the minimum size.
    pub fn refuses(&self, min_size: f64) -> bool {
        self.share >= THIN_SHARE && self.thin_area / (min_size * min_size) >= THIN_VERTICES
    }
}

/// The area of the surface the samples cover, from their spacing: each stands for
/// [`AREA_PER_NEAREST_SQUARED`] times the squared distance to its nearest neighbour.
fn sampled_area(samples: &[(DVec3, DVec3)]) -> f64 {
    let nearest: Vec<f64> = samples
        .par_iter()
        .enumerate()
        .map(|(i, (p, _))| {
            samples
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, (q, _))| p.distance_squared(*q))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    nearest
        .iter()
        .filter(|d2| d2.is_finite())
        .map(|d2| AREA_PER_NEAREST_SQUARED * d2)
        .sum()
}

/// Surface area per sample over its squared nearest-neighbour distance. A hexagonal packing
/// has √3/2 ≈ 0.87, uniform random points π; the samples, random points thinned to a
/// minimum spacing, fall between: 1.6 on a sphere and 2.0 on a thin disc (measured with
/// [`SAMPLES`] samples), so 1.8 is within 15% on both (the thresholds need a factor of two).
const AREA_PER_NEAREST_SQUARED: f64 = 1.8;

#[cfg(test)]
mod tests {
    use super::*;
    use oracle::implicit::ImplicitSurface;
    use oracle::Aabb;

    fn thinness(s: &ImplicitSurface, min_size: f64) -> Option<Thinness> {
        measure(s, &oracle::lfs::sample_surface(s, SAMPLES, 0), min_size)
    }

    fn surface(expr: &str, half: [f64; 3]) -> ImplicitSurface {
        let h = DVec3::from_array(half);
        ImplicitSurface::from_expression(expr, Aabb::new(-h, h)).unwrap()
    }

    #[test]
    fn the_sampled_areas_of_a_sphere_and_a_disc_are_within_a_third() {
        let s = surface("x^2+y^2+z^2-1", [1.3; 3]);
        let area = sampled_area(&oracle::lfs::sample_surface(&s, SAMPLES, 0));
        let exact = 4.0 * std::f64::consts::PI;
        assert!(
            area > 0.75 * exact && area < 1.33 * exact,
            "{area} for {exact}"
        );
        let disc = surface("max(sqrt(x^2+y^2)-1, abs(z)-0.001)", [1.2, 1.2, 0.2]);
        let area = sampled_area(&oracle::lfs::sample_surface(&disc, SAMPLES, 0));
        let exact = 2.0 * std::f64::consts::PI * (1.0 + 0.002);
        assert!(
            area > 0.75 * exact && area < 1.33 * exact,
            "{area} for {exact}"
        );
    }

    #[test]
    fn a_disc_thinner_than_the_minimum_size_is_refused_a_thicker_one_is_not() {
        // A disc of radius 1, 0.002 thick; the box's diagonal is about 3.4, so the default
        // minimum size (0.1% of it) is 3.4e-3.
        let disc = |t: f64| {
            surface(
                &format!("max(sqrt(x^2+y^2)-1, abs(z)-{})", 0.5 * t),
                [1.2, 1.2, 0.2],
            )
        };
        let min_size = 1e-3 * disc(0.002).bbox().diagonal();
        let thin = thinness(&disc(0.002), min_size).expect("the disc is thin");
        assert!(thin.share > 0.9, "{thin:?}");
        assert!((thin.median_gap - 0.002).abs() < 2e-4, "{thin:?}");
        assert!(thin.example.z.abs() < 0.002, "{thin:?}");
        assert!(thin.refuses(min_size), "{thin:?}");
        // Twice the minimum size thick: no sample finds the other side.
        assert!(thinness(&disc(2.0 * min_size), min_size).is_none());
        // The same disc at a minimum size below its thickness.
        assert!(thinness(&disc(0.002), 0.5 * 0.002).is_none());
    }

    #[test]
    fn a_small_thin_part_or_a_thin_minor_share_is_not_refused() {
        // A sphere of radius 1 in a box 1400 wide: thinner than the minimum size (2.4)
        // everywhere, but a few vertices at that size cover it.
        let tiny = surface("x^2+y^2+z^2-1", [700.0; 3]);
        let min_size = 1e-3 * tiny.bbox().diagonal();
        let t = thinness(&tiny, min_size).expect("thin everywhere");
        assert!(t.share > 0.9 && !t.refuses(min_size), "{t:?}");
        // Two unit cubes 0.002 apart face to face: a sixth of their area is thin.
        let pair = surface(
            "min(max(abs(x+0.501),abs(y),abs(z))-0.5, max(abs(x-0.501),abs(y),abs(z))-0.5)",
            [1.3, 0.7, 0.7],
        );
        let min_size = 1e-3 * pair.bbox().diagonal();
        let t = thinness(&pair, min_size).expect("the facing sides are thin");
        assert!(t.share > 0.05 && t.share < 0.3, "{t:?}");
        assert!(!t.refuses(min_size), "{t:?}");
    }
}
