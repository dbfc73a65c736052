//! Radius caps where another sheet of the surface passes close to a feature curve: a thin
//! wall's inner crease, the two rims of a thin plate's edge seen from the middle of a face.
//!
//! Placement keeps balls away from *other features*; a ball must also stay clear of the
//! surface that is not incident to its curve, or its weighted point screens that sheet's
//! samples and the restricted Delaunay facets there cannot form a disk (DelPSC's balls are
//! sized by the local feature size of the whole complex, not of the curves alone). A thin
//! cup's floor crease, 0.01 from the outer wall and 0.05 from the nearest other curve, got
//! balls of radius 0.019 that reached through the wall: 61 defects, and sealing.
//!
//! The distance to the other sheets is probed by segments leaving the curve in its normal
//! plane: segments that start on the curve cross its incident faces only there, so the
//! first crossing further out is another sheet.

use glam::DVec3;
use mesh::Features;
use oracle::Surface;
use rayon::prelude::*;

use super::placement::FEATURE_GAP;

/// Directions probed around the curve at each sample.
const DIRECTIONS: usize = 12;
/// Curve samples within this many maximum radii of a corner get no cap.
const CORNER_REACH: f64 = 2.0;

/// The radius caps (point, radius) along `features`' curves where another sheet of `surface`
/// comes closer than `max_radius / FEATURE_GAP`: [`FEATURE_GAP`] times that distance, at
/// least `min_radius`. Crossings nearer than `min_radius` are not counted (a probe grazing
/// an incident face).
pub(crate) fn thickness_caps<S: Surface + ?Sized>(
    surface: &S,
    features: &Features,
    max_radius: f64,
    min_radius: f64,
) -> Vec<(DVec3, f64)> {
    let reach = max_radius / FEATURE_GAP;
    let step = 0.5 * max_radius;
    let mut samples: Vec<(DVec3, DVec3)> = Vec::new();
    for c in &features.curves {
        let mut pts = c.points.clone();
        if c.closed && pts.len() > 1 {
            pts.push(pts[0]);
        }
        for w in pts.windows(2) {
            let d = w[1] - w[0];
            let len = d.length();
            if len.is_nan() || len <= 0.0 {
                continue;
            }
            let n = (len / step).ceil().max(1.0) as usize;
            samples.extend((0..n).map(|i| (w[0] + d * (i as f64 / n as f64), d / len)));
        }
    }
    // Near a corner the other curves' faces come close by design (the sides of a sharp
    // corner): placement sizes those balls from the corner (see `corner_balls`).
    let near_corner = |p: DVec3| {
        features
            .corners
            .iter()
            .any(|c| c.distance(p) < CORNER_REACH * max_radius)
    };
    samples
        .par_iter()
        .filter(|(p, _)| !near_corner(*p))
        .filter_map(|&(p, tangent)| {
            let d = nearest_other_sheet(surface, p, tangent, reach, min_radius)?;
            Some((p, (FEATURE_GAP * d).max(min_radius)))
        })
        .collect()
}

/// The distance from `p` (on a curve with unit `tangent`) to the nearest other sheet between
/// `skip` and `reach` along directions perpendicular to the tangent, if any
/// ([`crate::thin::other_sheet_along`]: crossings where the surface faces the probe).
fn nearest_other_sheet<S: Surface + ?Sized>(
    surface: &S,
    p: DVec3,
    tangent: DVec3,
    reach: f64,
    skip: f64,
) -> Option<f64> {
    let (u, v) = tangent.any_orthonormal_pair();
    let mut crossings = Vec::new();
    let mut nearest: Option<f64> = None;
    for k in 0..DIRECTIONS {
        // Offset from the frame's axes, so that a probe does not run along a face through
        // the curve (axis-aligned parts put faces on the axes).
        let theta = (k as f64 + 0.37) * std::f64::consts::TAU / DIRECTIONS as f64;
        let dir = theta.cos() * u + theta.sin() * v;
        if let Some(d) =
            crate::thin::other_sheet_along(surface, p, dir, skip, reach, &mut crossings)
        {
            nearest = Some(nearest.map_or(d, |n: f64| n.min(d)));
        }
    }
    nearest
}
