//! Facet criteria: small value types that say whether, and how badly, a
//! restricted facet violates a bound.
//!
//! Every criterion sees the facet's corners and one of its surface Delaunay
//! balls and answers with an optional *badness*: `None` when the ball is
//! fine, `Some(b)` with `b > 1` the factor by which the bound is exceeded.
//! The refinement queue pops the largest badness first.

use std::fmt;
use std::sync::Arc;

use glam::DVec3;
use oracle::FeatureSize;

use crate::geometry::{radius_edge_ratio, triangle_circumcenter};
use crate::params::lfs_bound;

/// A surface Delaunay ball of a restricted facet: centered on the surface at
/// a crossing of the facet's dual Voronoi edge, through the facet's vertices.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SurfaceBall {
    /// Center, on the surface.
    pub center: DVec3,
    /// Unit outward surface normal at the center.
    pub normal: DVec3,
    /// Squared radius.
    pub squared_radius: f64,
    /// Whether the dual edge only touches the surface here.
    pub tangential: bool,
}

impl SurfaceBall {
    /// Radius of the ball.
    pub fn radius(&self) -> f64 {
        self.squared_radius.sqrt()
    }
}

/// What a criterion sees of one restricted facet.
#[derive(Copy, Clone, Debug)]
pub struct FacetView<'a> {
    /// The three corners (on the surface).
    pub corners: [DVec3; 3],
    /// The corners' weights: the squared radii of protecting balls, 0 for ordinary vertices.
    pub weights: [f64; 3],
    /// The ball being judged.
    pub ball: &'a SurfaceBall,
}

/// One refinement criterion.
pub trait FacetCriterion: Send + Sync + fmt::Debug {
    /// Short name, used to count insertions by reason in the report.
    fn name(&self) -> &'static str;
    /// `None` when the facet satisfies the criterion for this ball, else
    /// `Some(badness)` with `badness > 1`.
    fn badness(&self, facet: &FacetView<'_>) -> Option<f64>;
    /// Whether the criterion judges the triangle alone, independent of the
    /// ball (then only the largest ball is refined for it).
    fn ball_independent(&self) -> bool {
        false
    }
}

fn exceed(value: f64, bound: f64) -> Option<f64> {
    (value > bound).then(|| {
        if bound > 0.0 {
            value / bound
        } else {
            f64::INFINITY
        }
    })
}

/// Size: ball radius above a uniform bound.
#[derive(Copy, Clone, Debug)]
pub(crate) struct UniformSize(pub f64);

impl FacetCriterion for UniformSize {
    fn name(&self) -> &'static str {
        "size"
    }
    fn badness(&self, f: &FacetView<'_>) -> Option<f64> {
        exceed(f.ball.radius(), self.0)
    }
}

/// Size: ball radius above `eps * lfs(center)`, or above `max` where that is smaller.
#[derive(Clone)]
pub(crate) struct LfsSize {
    /// The factor ε.
    pub eps: f64,
    /// The feature size estimate.
    pub lfs: Arc<dyn FeatureSize>,
    /// A uniform cap on the bound.
    pub max: Option<f64>,
}

impl fmt::Debug for LfsSize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "LfsSize({}, max {:?})", self.eps, self.max)
    }
}

impl FacetCriterion for LfsSize {
    fn name(&self) -> &'static str {
        "size"
    }
    fn badness(&self, f: &FacetView<'_>) -> Option<f64> {
        let bound = lfs_bound(self.eps, self.lfs.as_ref(), self.max, f.ball.center);
        exceed(f.ball.radius(), bound)
    }
}

/// Size: ball radius above a user sizing field `h(center)`.
#[derive(Clone)]
pub(crate) struct FieldSize(pub Arc<dyn Fn(DVec3) -> f64 + Send + Sync>);

impl fmt::Debug for FieldSize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "FieldSize(..)")
    }
}

impl FacetCriterion for FieldSize {
    fn name(&self) -> &'static str {
        "size"
    }
    fn badness(&self, f: &FacetView<'_>) -> Option<f64> {
        exceed(f.ball.radius(), (self.0)(f.ball.center))
    }
}

/// Shape: the triangle's radius–edge ratio above `1 / (2 sin(angle))`, i.e. its
/// smallest angle below `angle`. Delaunay refinement terminates for angles up
/// to 30° (ratio bound 1).
#[derive(Copy, Clone, Debug)]
pub(crate) struct Shape {
    /// Largest allowed circumradius / shortest edge.
    pub max_radius_edge: f64,
}

impl Shape {
    /// The shape criterion for a minimum angle in degrees.
    pub fn from_min_angle_deg(angle_deg: f64) -> Self {
        Shape {
            max_radius_edge: 1.0 / (2.0 * angle_deg.to_radians().sin()),
        }
    }
}

impl FacetCriterion for Shape {
    fn name(&self) -> &'static str {
        "shape"
    }
    fn badness(&self, f: &FacetView<'_>) -> Option<f64> {
        // A facet at a protecting ball whose surface Delaunay ball (power radius) is smaller
        // than that protecting ball is shaped by the ball: its vertices off the ball sit
        // just outside it, and its refinement point would too, crowding points against the
        // ball without end where the surface folds back near the feature (a knife edge, a
        // cavity meeting a face at 37°: meshes refined to the minimum size around every
        // ball). Its shape is the protection's business (counted in the report, exempt from
        // the angle bound like every triangle at a ball).
        let heaviest = f.weights.iter().copied().fold(0.0, f64::max);
        if heaviest > 0.0 && f.ball.squared_radius < heaviest {
            return None;
        }
        let [a, b, c] = f.corners;
        exceed(radius_edge_ratio(a, b, c), self.max_radius_edge)
    }
    fn ball_independent(&self) -> bool {
        true
    }
}

/// Approximation: distance from the facet's circumcenter to the ball center
/// above a bound (CGAL's `distance_bound`).
#[derive(Copy, Clone, Debug)]
pub(crate) struct Distance(pub f64);

impl FacetCriterion for Distance {
    fn name(&self) -> &'static str {
        "distance"
    }
    fn badness(&self, f: &FacetView<'_>) -> Option<f64> {
        let [a, b, c] = f.corners;
        // The dual edge passes through the facet's weighted circumcenter (its power
        // center), the circumcenter when no corner is weighted.
        let cc = if f.weights == [0.0; 3] {
            triangle_circumcenter(a, b, c)
        } else {
            let [wa, wb, wc] = f.weights;
            del3d::predicates::power_center_facet(a, wa, b, wb, c, wc)
        };
        exceed((cc - f.ball.center).length(), self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ball(center: DVec3, r: f64) -> SurfaceBall {
        SurfaceBall {
            center,
            normal: DVec3::Z,
            squared_radius: r * r,
            tangential: false,
        }
    }

    #[test]
    fn equilateral_triangle_passes_30_degrees_and_a_sliver_fails() {
        let shape = Shape::from_min_angle_deg(30.0);
        let s3 = 3f64.sqrt();
        let eq = [DVec3::ZERO, DVec3::X, DVec3::new(0.5, s3 / 2.0, 0.0)];
        let b = ball(DVec3::new(0.5, s3 / 6.0, 0.0), 1.0 / s3);
        assert!(shape
            .badness(&FacetView {
                corners: eq,
                weights: [0.0; 3],
                ball: &b
            })
            .is_none());
        let thin = [DVec3::ZERO, DVec3::X, DVec3::new(0.5, 0.05, 0.0)];
        let bad = shape.badness(&FacetView {
            corners: thin,
            weights: [0.0; 3],
            ball: &b,
        });
        assert!(bad.unwrap() > 1.0);
    }

    #[test]
    fn size_and_distance_report_their_excess_ratio() {
        let corners = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let b = ball(DVec3::new(0.5, 0.5, 0.3), 0.8);
        let v = FacetView {
            corners,
            weights: [0.0; 3],
            ball: &b,
        };
        assert!((UniformSize(0.4).badness(&v).unwrap() - 2.0).abs() < 1e-12);
        assert!(UniformSize(0.9).badness(&v).is_none());
        assert!((Distance(0.1).badness(&v).unwrap() - 3.0).abs() < 1e-9);
        assert!(Distance(0.31).badness(&v).is_none());
    }
}
