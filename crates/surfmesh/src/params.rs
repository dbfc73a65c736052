//! Meshing parameters: one type per algorithm (so an option the chosen
//! algorithm would ignore cannot be set), the settings both share, and the
//! one place where defaults are filled in and values are checked.
//!
//! A caller describes a run with [`MeshingParams`]; [`MeshingParams::resolve`]
//! turns it, for one surface, into [`ResolvedParams`]: lengths in model units,
//! defaults applied, every value checked. [`crate::mesh_surface`] does this
//! itself; a front end (the CLI) calls it too, to refuse bad values before any
//! work and to report what the run used.

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

use glam::DVec3;
use oracle::FeatureSize;

use crate::criteria::{Distance, FacetCriterion, FieldSize, LfsSize, Shape, UniformSize};
use crate::MeshingError;

/// Default size bound (DelSmSurf1), used when neither a size nor a distance
/// bound is given: 1/50 of the bounding-box diagonal.
pub const DEFAULT_SIZE: Length = Length::Relative(1.0 / 50.0);

/// Default distance bound (DelSmSurf1), used together with [`DEFAULT_SIZE`].
pub const DEFAULT_DISTANCE: Length = Length::Relative(1.0 / 1000.0);

/// Default minimum size of both algorithms: fine enough for any detail a user
/// meshes at sizes above it, coarse enough that a sharp crease, which no
/// refinement makes smooth, stops the run quickly with a reason instead of
/// filling the vertex budget.
pub const DEFAULT_MIN_SIZE: Length = Length::Relative(1e-3);

/// Largest angle bound accepted: Delaunay refinement is guaranteed to
/// terminate only for minimum angles up to 30°.
pub const MAX_ANGLE_DEG: f64 = 30.0;

/// A length: in model units, or a fraction of the surface's bounding-box
/// diagonal, so one setting fits surfaces of any scale.
///
/// Parses from `"0.02"` (absolute) and `"2%"` (2% of the diagonal).
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Length {
    /// In model units.
    Absolute(f64),
    /// A fraction of the bounding-box diagonal (`2%` is `Relative(0.02)`).
    Relative(f64),
}

impl Length {
    /// The length in model units for a surface with this bounding-box diagonal.
    pub fn resolve(self, bbox_diagonal: f64) -> f64 {
        match self {
            Length::Absolute(x) => x,
            Length::Relative(f) => f * bbox_diagonal,
        }
    }
}

impl From<f64> for Length {
    fn from(x: f64) -> Self {
        Length::Absolute(x)
    }
}

impl fmt::Display for Length {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Length::Absolute(x) => write!(f, "{x}"),
            Length::Relative(r) => write!(f, "{}% of the bounding-box diagonal", r * 100.0),
        }
    }
}

/// Why a string is not a [`Length`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{input:?} is not a number or a percentage like 2%")]
pub struct ParseLengthError {
    /// The text that did not parse.
    pub input: String,
}

impl FromStr for Length {
    type Err = ParseLengthError;

    /// `"0.02"` is absolute, `"2%"` a percentage of the diagonal (whitespace
    /// around the number and before `%` is ignored). Only the syntax is
    /// checked here; [`MeshingParams::resolve`] decides which values a
    /// parameter accepts.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        let (num, relative) = match t.strip_suffix('%') {
            Some(n) => (n.trim(), true),
            None => (t, false),
        };
        let x: f64 = num.parse().map_err(|_| ParseLengthError {
            input: s.to_string(),
        })?;
        Ok(if relative {
            Length::Relative(x / 100.0)
        } else {
            Length::Absolute(x)
        })
    }
}

/// A bound on the radius of surface Delaunay balls (DelSmSurf1).
#[derive(Clone)]
pub enum SizeSpec {
    /// Every ball radius at most this length.
    Uniform(Length),
    /// Ball radius at most `eps * lfs(c)`, `c` the ball center, and at most
    /// `max` where given (the smaller bound wins). Boissonnat–Oudot prove the
    /// topology for `eps <= 0.09`.
    LfsRelative {
        /// The factor ε.
        eps: f64,
        /// The local feature size estimate the bound is relative to.
        lfs: Arc<dyn FeatureSize>,
        /// An optional uniform cap on the bound.
        max: Option<Length>,
    },
    /// Ball radius at most `h(c)` for a user sizing field (in model units).
    Field(Arc<dyn Fn(DVec3) -> f64 + Send + Sync>),
}

impl fmt::Debug for SizeSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SizeSpec::Uniform(h) => write!(f, "Uniform({h:?})"),
            SizeSpec::LfsRelative { eps, max, .. } => {
                write!(f, "LfsRelative {{ eps: {eps}, max: {max:?} }}")
            }
            SizeSpec::Field(_) => write!(f, "Field(..)"),
        }
    }
}

impl SizeSpec {
    /// An lfs-relative bound `eps * lfs(c)` without a cap.
    pub fn lfs_relative(eps: f64, lfs: Arc<dyn FeatureSize>) -> Self {
        SizeSpec::LfsRelative {
            eps,
            lfs,
            max: None,
        }
    }

    /// Checks an lfs factor as [`MeshingParams::resolve`] does, so that a
    /// caller can refuse a bad value before it pays for a feature-size estimate.
    ///
    /// # Errors
    /// [`MeshingError::InvalidParameter`] unless `eps` is positive and finite.
    pub fn check_eps(eps: f64) -> Result<f64, MeshingError> {
        positive("eps", eps, "number")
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

impl Algorithm {
    /// The lower-case name (`"delsmsurf1"`), as the CLI spells it.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::DelSmSurf1 => "delsmsurf1",
            Algorithm::DelSmSurf2 => "delsmsurf2",
        }
    }
}

/// The parameters of DelSmSurf1 (Boissonnat–Oudot).
#[derive(Clone, Debug)]
pub struct DelSmSurf1Params {
    /// Minimum triangle angle in degrees (shape criterion), in `[0, 30]`
    /// (Delaunay refinement terminates up to 30°); 0 disables the criterion.
    pub angle_deg: f64,
    /// Bound on the surface Delaunay ball radius. With neither `size` nor
    /// `distance` set, [`DEFAULT_SIZE`] and [`DEFAULT_DISTANCE`] are used.
    pub size: Option<SizeSpec>,
    /// Approximation bound: distance from a facet's circumcenter to its surface
    /// Delaunay ball center (CGAL's `distance_bound`).
    pub distance: Option<Length>,
    /// Extra user criteria, evaluated beside the built-in ones.
    pub extra_criteria: Vec<Arc<dyn FacetCriterion>>,
    /// Accept vertices whose restricted facets form an open fan, so an open
    /// input surface (a scan with holes) gives a manifold mesh with boundary
    /// instead of endless refinement at its border (CGAL's
    /// `Manifold_with_boundary_tag`). Off by default: closed output.
    pub allow_boundary: bool,
    /// Also refine facets whose dual Voronoi edge meets the surface more than
    /// once or tangentially — the first condition of the topological ball
    /// property. It catches thin parts and handles that a too-coarse size
    /// bound would close over (a thin torus meshed as a sphere). On by
    /// default; off gives plain Boissonnat–Oudot.
    pub check_dual_edges: bool,
    /// Once the criteria hold, check that every part of the surface has a
    /// sample within about twice the size bound (witness points spread over
    /// the surface by the oracle) and insert the farthest uncovered
    /// witnesses. It catches pieces that the restricted triangulation never
    /// saw: a thin tube through a large Voronoi facet. Needs a size bound; on
    /// by default.
    pub check_coverage: bool,
    /// Sharp features to protect: every curve comes out as a chain of mesh edges on it,
    /// every corner as a mesh vertex ([`mesh::detect_features`] finds them on a triangle
    /// mesh). `None`: no protection (creases are rounded off at the size bound).
    pub features: Option<Arc<mesh::Features>>,
    /// Fewer, coarser features to protect instead when protecting [`features`] fails (its
    /// protected runs stop incomplete however its balls are refined), before protection is
    /// given up: the CLI passes the detected creases as the size bound resolves them
    /// ([`mesh::feature_resolution::at_resolution`]), without the noise and the zigzag
    /// fragments whose balls cannot separate. `None`: straight to the unprotected run.
    ///
    /// [`features`]: DelSmSurf1Params::features
    pub coarse_features: Option<Arc<mesh::Features>>,
}

impl Default for DelSmSurf1Params {
    fn default() -> Self {
        DelSmSurf1Params {
            angle_deg: MAX_ANGLE_DEG,
            size: None,
            distance: None,
            extra_criteria: Vec::new(),
            allow_boundary: false,
            check_dual_edges: true,
            check_coverage: true,
            features: None,
            coarse_features: None,
        }
    }
}

impl DelSmSurf1Params {
    /// Protect these sharp features (see [`DelSmSurf1Params::features`]).
    pub fn with_features(mut self, features: mesh::Features) -> Self {
        self.features = (!features.is_empty()).then(|| Arc::new(features));
        self
    }

    /// Protect these instead when protecting the features fails (see
    /// [`DelSmSurf1Params::coarse_features`]).
    pub fn with_coarse_features(mut self, features: mesh::Features) -> Self {
        self.coarse_features = (!features.is_empty()).then(|| Arc::new(features));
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
    /// Uniform ball radius bound (a plain `f64` is in model units).
    pub fn with_uniform_size(self, h: impl Into<Length>) -> Self {
        self.with_size(SizeSpec::Uniform(h.into()))
    }
    /// Ball radius bound `eps * lfs(c)`.
    pub fn with_lfs_size(self, eps: f64, lfs: Arc<dyn FeatureSize>) -> Self {
        self.with_size(SizeSpec::lfs_relative(eps, lfs))
    }
    /// Approximation (distance) bound (a plain `f64` is in model units).
    pub fn with_distance(mut self, d: impl Into<Length>) -> Self {
        self.distance = Some(d.into());
        self
    }
    /// Accept a manifold with boundary (for open inputs).
    pub fn with_allow_boundary(mut self, allow: bool) -> Self {
        self.allow_boundary = allow;
        self
    }
    /// Turn the dual-edge (VorEdge) topology check on or off.
    pub fn with_check_dual_edges(mut self, check: bool) -> Self {
        self.check_dual_edges = check;
        self
    }
    /// Turn the coverage check on or off.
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

/// The parameters of DelSmSurf2 (Cheng–Dey–Ramos–Ray): the topology is driven
/// by the topological ball property, so its only bound is λ.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct DelSmSurf2Params {
    /// Quality/smoothness parameter λ (radius–edge ratio ≤ 1 + λ, roughness ≤ λ);
    /// positive.
    pub lambda: f64,
}

impl Default for DelSmSurf2Params {
    fn default() -> Self {
        DelSmSurf2Params { lambda: 0.3 }
    }
}

impl DelSmSurf2Params {
    /// λ.
    pub fn with_lambda(mut self, lambda: f64) -> Self {
        self.lambda = lambda;
        self
    }
}

/// Which algorithm runs, with its own parameters.
#[derive(Clone, Debug)]
pub enum AlgorithmParams {
    /// Run DelSmSurf1.
    DelSmSurf1(DelSmSurf1Params),
    /// Run DelSmSurf2.
    DelSmSurf2(DelSmSurf2Params),
}

impl AlgorithmParams {
    /// Which algorithm these parameters are for.
    pub fn algorithm(&self) -> Algorithm {
        match self {
            AlgorithmParams::DelSmSurf1(_) => Algorithm::DelSmSurf1,
            AlgorithmParams::DelSmSurf2(_) => Algorithm::DelSmSurf2,
        }
    }
}

impl From<DelSmSurf1Params> for AlgorithmParams {
    fn from(p: DelSmSurf1Params) -> Self {
        AlgorithmParams::DelSmSurf1(p)
    }
}

impl From<DelSmSurf2Params> for AlgorithmParams {
    fn from(p: DelSmSurf2Params) -> Self {
        AlgorithmParams::DelSmSurf2(p)
    }
}

/// Everything a meshing run needs besides the surface: the algorithm with its
/// parameters, and the guards both algorithms share.
#[derive(Clone, Debug)]
pub struct MeshingParams {
    /// The algorithm and its parameters.
    pub algorithm: AlgorithmParams,
    /// Balls smaller than this are never refined (default [`DEFAULT_MIN_SIZE`]).
    pub min_size: Option<Length>,
    /// Stop (with `complete: false`) once this many vertices are inserted; at least 4.
    pub max_vertices: usize,
    /// Seed for the randomised parts (initial sample orientation, height directions).
    pub seed: u64,
}

impl Default for MeshingParams {
    /// DelSmSurf1 with its defaults.
    fn default() -> Self {
        MeshingParams::new(DelSmSurf1Params::default())
    }
}

impl From<DelSmSurf1Params> for MeshingParams {
    fn from(p: DelSmSurf1Params) -> Self {
        MeshingParams::new(p)
    }
}

impl From<DelSmSurf2Params> for MeshingParams {
    fn from(p: DelSmSurf2Params) -> Self {
        MeshingParams::new(p)
    }
}

impl MeshingParams {
    /// Run `algorithm` with the default shared settings.
    pub fn new(algorithm: impl Into<AlgorithmParams>) -> Self {
        MeshingParams {
            algorithm: algorithm.into(),
            min_size: None,
            max_vertices: 5_000_000,
            seed: 0,
        }
    }
    /// Smallest ball the refinement may refine (a plain `f64` is in model units).
    pub fn with_min_size(mut self, min_size: impl Into<Length>) -> Self {
        self.min_size = Some(min_size.into());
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

    /// Fills in the defaults and checks every value, for a surface whose
    /// bounding box has this diagonal.
    ///
    /// # Errors
    /// [`MeshingError::InvalidParameter`], naming the option, for an angle
    /// outside `[0, 30]`, a size, eps, distance, λ or minimum size that is not
    /// positive and finite, or fewer than 4 vertices allowed.
    pub fn resolve(&self, bbox_diagonal: f64) -> Result<ResolvedParams, MeshingError> {
        let min_size = self.min_size.unwrap_or(DEFAULT_MIN_SIZE);
        let min_size = positive_length("min_size", min_size, bbox_diagonal)?;
        if self.max_vertices < 4 {
            return Err(MeshingError::InvalidParameter(format!(
                "max_vertices must be at least 4, got {}",
                self.max_vertices
            )));
        }
        Ok(match &self.algorithm {
            AlgorithmParams::DelSmSurf1(p) => ResolvedParams::DelSmSurf1(resolve_delsmsurf1(
                p,
                bbox_diagonal,
                min_size,
                self.max_vertices,
                self.seed,
            )?),
            AlgorithmParams::DelSmSurf2(p) => ResolvedParams::DelSmSurf2(ResolvedDelSmSurf2 {
                lambda: positive("lambda", p.lambda, "number")?,
                min_size,
                max_vertices: self.max_vertices,
                seed: self.seed,
            }),
        })
    }
}

/// `value` if positive and finite, else an error naming `option`.
fn positive(option: &str, value: f64, what: &str) -> Result<f64, MeshingError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(MeshingError::InvalidParameter(format!(
            "{option} must be a positive {what}, got {value}"
        )))
    }
}

/// `length` in model units if positive and finite, else an error naming `option`.
fn positive_length(option: &str, length: Length, diag: f64) -> Result<f64, MeshingError> {
    let x = length.resolve(diag);
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(MeshingError::InvalidParameter(format!(
            "{option} must be a positive length, got {length}"
        )))
    }
}

fn resolve_delsmsurf1(
    p: &DelSmSurf1Params,
    diag: f64,
    min_size: f64,
    max_vertices: usize,
    seed: u64,
) -> Result<ResolvedDelSmSurf1, MeshingError> {
    let a = p.angle_deg;
    if !(0.0..=MAX_ANGLE_DEG).contains(&a) {
        return Err(MeshingError::InvalidParameter(format!(
            "angle must be between 0 and {MAX_ANGLE_DEG} degrees, got {a}: Delaunay refinement \
             is guaranteed to terminate only for angle bounds up to {MAX_ANGLE_DEG}°"
        )));
    }
    let defaults_used = p.size.is_none() && p.distance.is_none();
    let (size, distance) = if defaults_used {
        (
            Some(SizeSpec::Uniform(DEFAULT_SIZE)),
            Some(DEFAULT_DISTANCE),
        )
    } else {
        (p.size.clone(), p.distance)
    };
    let size = match size {
        None => None,
        Some(SizeSpec::Uniform(h)) => Some(SizeBound::Uniform(positive_length("size", h, diag)?)),
        Some(SizeSpec::LfsRelative { eps, lfs, max }) => Some(SizeBound::LfsRelative {
            eps: SizeSpec::check_eps(eps)?,
            lfs,
            max: max.map(|h| positive_length("size", h, diag)).transpose()?,
        }),
        Some(SizeSpec::Field(h)) => Some(SizeBound::Field(h)),
    };
    let distance = distance
        .map(|d| positive_length("distance", d, diag))
        .transpose()?;
    Ok(ResolvedDelSmSurf1 {
        angle_deg: a,
        size,
        distance,
        defaults_used,
        extra_criteria: p.extra_criteria.clone(),
        allow_boundary: p.allow_boundary,
        check_dual_edges: p.check_dual_edges,
        check_coverage: p.check_coverage,
        features: p.features.clone(),
        coarse_features: p.features.as_ref().and(p.coarse_features.clone()),
        min_size,
        max_vertices,
        seed,
    })
}

/// A size bound in model units: a [`SizeSpec`] resolved for one surface.
#[derive(Clone)]
pub enum SizeBound {
    /// Every ball radius at most `h`.
    Uniform(f64),
    /// Ball radius at most `eps * lfs(c)`, and at most `max` where given.
    LfsRelative {
        /// The factor ε.
        eps: f64,
        /// The local feature size estimate.
        lfs: Arc<dyn FeatureSize>,
        /// The uniform cap, in model units.
        max: Option<f64>,
    },
    /// Ball radius at most `h(c)`.
    Field(Arc<dyn Fn(DVec3) -> f64 + Send + Sync>),
}

impl fmt::Debug for SizeBound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SizeBound::Uniform(h) => write!(f, "Uniform({h})"),
            SizeBound::LfsRelative { eps, max, .. } => {
                write!(f, "LfsRelative {{ eps: {eps}, max: {max:?} }}")
            }
            SizeBound::Field(_) => write!(f, "Field(..)"),
        }
    }
}

impl SizeBound {
    /// The bound at `p`.
    pub fn at(&self, p: DVec3) -> f64 {
        match self {
            SizeBound::Uniform(h) => *h,
            SizeBound::LfsRelative { eps, lfs, max } => lfs_bound(*eps, lfs.as_ref(), *max, p),
            SizeBound::Field(h) => h(p),
        }
    }

    /// The size criterion that enforces this bound.
    fn criterion(&self) -> Arc<dyn FacetCriterion> {
        match self {
            SizeBound::Uniform(h) => Arc::new(UniformSize(*h)),
            SizeBound::LfsRelative { eps, lfs, max } => Arc::new(LfsSize {
                eps: *eps,
                lfs: lfs.clone(),
                max: *max,
            }),
            SizeBound::Field(h) => Arc::new(FieldSize(h.clone())),
        }
    }
}

/// `eps * lfs(p)`, capped by `max`: the one formula of the lfs-relative bound,
/// shared by the size criterion and the initial spacing.
pub(crate) fn lfs_bound(eps: f64, lfs: &dyn FeatureSize, max: Option<f64>, p: DVec3) -> f64 {
    match max {
        Some(h) => h.min(eps * lfs.lfs(p)),
        None => eps * lfs.lfs(p),
    }
}

/// DelSmSurf1's parameters checked and resolved for one surface.
#[derive(Clone, Debug)]
pub struct ResolvedDelSmSurf1 {
    /// Minimum angle bound in degrees (0: no shape criterion).
    pub angle_deg: f64,
    /// The size bound in force (the caller's, or the default).
    pub size: Option<SizeBound>,
    /// The distance bound in model units, if any.
    pub distance: Option<f64>,
    /// Whether the default size and distance were used (neither was given).
    pub defaults_used: bool,
    /// Extra user criteria.
    pub extra_criteria: Vec<Arc<dyn FacetCriterion>>,
    /// Accept a manifold with boundary.
    pub allow_boundary: bool,
    /// Refine facets whose dual edge meets the surface more than once.
    pub check_dual_edges: bool,
    /// Sharp features to protect.
    pub features: Option<Arc<mesh::Features>>,
    /// Coarser features to protect when protecting `features` fails.
    pub coarse_features: Option<Arc<mesh::Features>>,
    /// Check that every part of the surface has a nearby sample.
    pub check_coverage: bool,
    /// Smallest ball refined, in model units.
    pub min_size: f64,
    /// Vertex budget.
    pub max_vertices: usize,
    /// Random seed.
    pub seed: u64,
}

impl ResolvedDelSmSurf1 {
    /// The refinement criteria of the run, in evaluation order: size, shape,
    /// distance, then the caller's.
    pub fn criteria(&self) -> Vec<Arc<dyn FacetCriterion>> {
        let mut criteria: Vec<Arc<dyn FacetCriterion>> = Vec::new();
        criteria.extend(self.size.as_ref().map(SizeBound::criterion));
        if self.angle_deg > 0.0 {
            criteria.push(Arc::new(Shape::from_min_angle_deg(self.angle_deg)));
        }
        if let Some(d) = self.distance {
            criteria.push(Arc::new(Distance(d)));
        }
        criteria.extend(self.extra_criteria.iter().cloned());
        criteria
    }
}

/// DelSmSurf2's parameters checked and resolved for one surface.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ResolvedDelSmSurf2 {
    /// λ.
    pub lambda: f64,
    /// Smallest ball refined, in model units.
    pub min_size: f64,
    /// Vertex budget.
    pub max_vertices: usize,
    /// Random seed.
    pub seed: u64,
}

/// The parameters of a run checked and resolved for one surface.
#[derive(Clone, Debug)]
pub enum ResolvedParams {
    /// A DelSmSurf1 run.
    DelSmSurf1(ResolvedDelSmSurf1),
    /// A DelSmSurf2 run.
    DelSmSurf2(ResolvedDelSmSurf2),
}

impl ResolvedParams {
    /// Which algorithm runs.
    pub fn algorithm(&self) -> Algorithm {
        match self {
            ResolvedParams::DelSmSurf1(_) => Algorithm::DelSmSurf1,
            ResolvedParams::DelSmSurf2(_) => Algorithm::DelSmSurf2,
        }
    }
    /// Smallest ball refined, in model units.
    pub fn min_size(&self) -> f64 {
        match self {
            ResolvedParams::DelSmSurf1(p) => p.min_size,
            ResolvedParams::DelSmSurf2(p) => p.min_size,
        }
    }
    /// Vertex budget.
    pub fn max_vertices(&self) -> usize {
        match self {
            ResolvedParams::DelSmSurf1(p) => p.max_vertices,
            ResolvedParams::DelSmSurf2(p) => p.max_vertices,
        }
    }
    /// Random seed.
    pub fn seed(&self) -> u64 {
        match self {
            ResolvedParams::DelSmSurf1(p) => p.seed,
            ResolvedParams::DelSmSurf2(p) => p.seed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(p: MeshingParams) -> String {
        match p.resolve(2.0) {
            Err(MeshingError::InvalidParameter(m)) => m,
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
    }

    #[test]
    fn lengths_parse_as_absolute_or_percent_of_the_diagonal() {
        assert_eq!("0.02".parse(), Ok(Length::Absolute(0.02)));
        assert_eq!(" 2% ".parse(), Ok(Length::Relative(0.02)));
        assert_eq!("0.1 %".parse(), Ok(Length::Relative(0.1 / 100.0)));
        assert_eq!("1e-3".parse(), Ok(Length::Absolute(1e-3)));
        assert!("two".parse::<Length>().is_err());
        assert!("%".parse::<Length>().is_err());
        assert!("".parse::<Length>().is_err());
        let e = "2 cm".parse::<Length>().unwrap_err();
        assert!(e.to_string().contains("\"2 cm\""), "{e}");
        // x% of a diagonal d is x / 100 * d, in that order.
        let d = 3.7;
        assert_eq!("7%".parse::<Length>().unwrap().resolve(d), 7.0 / 100.0 * d);
        assert_eq!(Length::Absolute(0.5).resolve(d), 0.5);
    }

    #[test]
    fn defaults_apply_only_without_size_and_distance() {
        let d = 3.0;
        let ResolvedParams::DelSmSurf1(r) = MeshingParams::default().resolve(d).unwrap() else {
            panic!()
        };
        assert!(r.defaults_used);
        assert!(matches!(r.size, Some(SizeBound::Uniform(h)) if h == d * (1.0 / 50.0)));
        assert_eq!(r.distance, Some(d * (1.0 / 1000.0)));
        assert_eq!(r.min_size, 1e-3 * d);
        assert_eq!(r.angle_deg, 30.0);
        let only_distance = MeshingParams::new(DelSmSurf1Params::default().with_distance(0.1));
        let ResolvedParams::DelSmSurf1(r) = only_distance.resolve(d).unwrap() else {
            panic!()
        };
        assert!(!r.defaults_used && r.size.is_none());
        assert_eq!(r.distance, Some(0.1));
        let only_size = MeshingParams::new(
            DelSmSurf1Params::default().with_uniform_size(Length::Relative(0.1)),
        );
        let ResolvedParams::DelSmSurf1(r) = only_size.resolve(d).unwrap() else {
            panic!()
        };
        assert!(matches!(r.size, Some(SizeBound::Uniform(h)) if h == 0.1 * d));
        assert_eq!(r.distance, None);
        let two = MeshingParams::new(DelSmSurf2Params::default());
        assert_eq!(two.resolve(d).unwrap().min_size(), 1e-3 * d);
    }

    #[test]
    fn each_bad_value_is_refused_with_its_option_named() {
        let one = |p: DelSmSurf1Params| MeshingParams::new(p);
        let m = err(one(DelSmSurf1Params::default().with_angle(31.0)));
        assert!(m.contains("angle") && m.contains("terminate"), "{m}");
        assert!(err(one(DelSmSurf1Params::default().with_angle(-1.0))).contains("angle"));
        assert!(err(one(DelSmSurf1Params::default().with_angle(f64::NAN))).contains("angle"));
        for bad in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            let m = err(one(DelSmSurf1Params::default().with_uniform_size(bad)));
            assert!(m.starts_with("size "), "{m}");
            let m = err(one(DelSmSurf1Params::default().with_distance(bad)));
            assert!(m.starts_with("distance "), "{m}");
            let m = err(MeshingParams::default().with_min_size(bad));
            assert!(m.starts_with("min_size "), "{m}");
            let m = err(MeshingParams::new(
                DelSmSurf2Params::default().with_lambda(bad),
            ));
            assert!(m.starts_with("lambda "), "{m}");
            let m = SizeSpec::check_eps(bad).unwrap_err().to_string();
            assert!(m.contains("eps "), "{m}");
        }
        let m = err(one(
            DelSmSurf1Params::default().with_uniform_size(Length::Relative(-0.02))
        ));
        assert!(m.contains("-2% of the bounding-box diagonal"), "{m}");
        let m = err(MeshingParams::default().with_max_vertices(3));
        assert!(m.starts_with("max_vertices "), "{m}");
        assert!(MeshingParams::default()
            .with_max_vertices(4)
            .resolve(1.0)
            .is_ok());
        assert!(one(DelSmSurf1Params::default().with_angle(0.0))
            .resolve(1.0)
            .is_ok());
    }
}
