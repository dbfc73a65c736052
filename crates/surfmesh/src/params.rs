//! Meshing parameters: which algorithm, which criteria, which guards.

use std::fmt;
use std::sync::Arc;

use glam::DVec3;

use crate::criteria::FacetCriterion;

/// A bound on the radius of surface Delaunay balls.
#[derive(Clone)]
pub enum SizeSpec {
    /// Every ball radius at most `h` (absolute units).
    Uniform(f64),
    /// Ball radius at most `eps * lfs(c)`, `c` the ball center; needs a
    /// [`oracle::FeatureSize`]. Boissonnat–Oudot prove the topology for `eps <= 0.09`.
    LfsRelative(f64),
    /// Ball radius at most `h(c)` for a user sizing field.
    Field(Arc<dyn Fn(DVec3) -> f64 + Send + Sync>),
}

impl fmt::Debug for SizeSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SizeSpec::Uniform(h) => write!(f, "Uniform({h})"),
            SizeSpec::LfsRelative(e) => write!(f, "LfsRelative({e})"),
            SizeSpec::Field(_) => write!(f, "Field(..)"),
        }
    }
}

/// The refinement algorithm.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum Algorithm {
    /// Boissonnat–Oudot: size/shape/distance criteria, then a manifold pass.
    #[default]
    DelSmSurf1,
    /// Cheng–Dey–Ramos–Ray: topological-ball-property violations drive refinement.
    DelSmSurf2,
}

/// Everything a meshing run needs besides the surface.
#[derive(Clone, Debug)]
pub struct MeshingParams {
    /// Which algorithm to run.
    pub algorithm: Algorithm,
    /// Minimum triangle angle in degrees (shape criterion). Values up to 30° are
    /// guaranteed to terminate; 0 disables the criterion.
    pub angle_deg: f64,
    /// Bound on the surface Delaunay ball radius. With neither `size` nor
    /// `distance` set, a uniform size of 1/40 of the bounding-box diagonal is used.
    pub size: Option<SizeSpec>,
    /// Approximation bound: distance from a facet's circumcenter to its surface
    /// Delaunay ball center (CGAL's `distance_bound`).
    pub distance: Option<f64>,
    /// DelSmSurf2 quality/smoothness parameter λ (radius–edge ratio ≤ 1 + λ,
    /// roughness ≤ λ).
    pub lambda: f64,
    /// Balls smaller than this are never refined by the size/shape/distance
    /// criteria nor by the manifold repair (default: 1e-3 of the bounding-box
    /// diagonal: fine enough for any detail a user meshes at sizes above it,
    /// coarse enough that a sharp crease, which no refinement makes smooth,
    /// stops the run quickly with a reason instead of filling the budget).
    pub min_size: Option<f64>,
    /// Stop (with `complete: false`) once this many vertices are inserted.
    pub max_vertices: usize,
    /// Seed for the randomised parts (initial sample orientation).
    pub seed: u64,
    /// Extra user criteria, evaluated beside the built-in ones.
    pub extra_criteria: Vec<Arc<dyn FacetCriterion>>,
    /// Accept vertices whose restricted facets form an open fan, so an open
    /// input surface (a scan with holes) gives a manifold mesh with boundary
    /// instead of endless refinement at its border (CGAL's
    /// `Manifold_with_boundary_tag`). Off by default: closed output.
    pub allow_boundary: bool,
    /// DelSmSurf1 also refines facets whose dual Voronoi edge meets the
    /// surface more than once or tangentially — the first condition of the
    /// topological ball property. It catches thin parts and handles that a
    /// too-coarse size bound would close over (a thin torus meshed as a
    /// sphere). On by default; off gives plain Boissonnat–Oudot.
    pub check_dual_edges: bool,
    /// Once the criteria hold, DelSmSurf1 checks that every part of the
    /// surface has a sample within about twice the size bound (witness
    /// points spread over the surface by the oracle) and inserts the
    /// farthest uncovered witnesses. It catches pieces that the restricted
    /// triangulation never saw: a thin tube through a large Voronoi facet.
    /// Needs a size bound; on by default.
    pub check_coverage: bool,
}

impl Default for MeshingParams {
    fn default() -> Self {
        MeshingParams {
            algorithm: Algorithm::DelSmSurf1,
            angle_deg: 30.0,
            size: None,
            distance: None,
            lambda: 0.3,
            min_size: None,
            max_vertices: 5_000_000,
            seed: 0,
            extra_criteria: Vec::new(),
            allow_boundary: false,
            check_dual_edges: true,
            check_coverage: true,
        }
    }
}

impl MeshingParams {
    /// Use this algorithm.
    pub fn with_algorithm(mut self, algorithm: Algorithm) -> Self {
        self.algorithm = algorithm;
        self
    }
    /// Minimum angle bound in degrees.
    pub fn with_angle(mut self, angle_deg: f64) -> Self {
        self.angle_deg = angle_deg;
        self
    }
    /// Ball radius bound.
    pub fn with_size(mut self, size: SizeSpec) -> Self {
        self.size = Some(size);
        self
    }
    /// Uniform ball radius bound `h`.
    pub fn with_uniform_size(self, h: f64) -> Self {
        self.with_size(SizeSpec::Uniform(h))
    }
    /// Approximation (distance) bound.
    pub fn with_distance(mut self, d: f64) -> Self {
        self.distance = Some(d);
        self
    }
    /// DelSmSurf2's λ.
    pub fn with_lambda(mut self, lambda: f64) -> Self {
        self.lambda = lambda;
        self
    }
    /// Smallest ball the criteria may refine.
    pub fn with_min_size(mut self, min_size: f64) -> Self {
        self.min_size = Some(min_size);
        self
    }
    /// Vertex budget.
    pub fn with_max_vertices(mut self, n: usize) -> Self {
        self.max_vertices = n;
        self
    }
    /// Random seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Accept a manifold with boundary (for open inputs).
    pub fn with_allow_boundary(mut self, allow: bool) -> Self {
        self.allow_boundary = allow;
        self
    }
    /// Turn DelSmSurf1's dual-edge (VorEdge) topology check on or off.
    pub fn with_check_dual_edges(mut self, check: bool) -> Self {
        self.check_dual_edges = check;
        self
    }
    /// Turn DelSmSurf1's coverage check on or off.
    pub fn with_check_coverage(mut self, check: bool) -> Self {
        self.check_coverage = check;
        self
    }
    /// Add a user criterion.
    pub fn with_criterion(mut self, c: Arc<dyn FacetCriterion>) -> Self {
        self.extra_criteria.push(c);
        self
    }
}
