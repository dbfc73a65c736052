//! Restricted Delaunay surface meshing.
//!
//! surfmesh samples points on a surface, keeps their 3D Delaunay
//! triangulation ([`del3d`]), and outputs the Delaunay facets whose dual
//! Voronoi edge crosses the surface. Refinement inserts surface Delaunay
//! ball centers of facets that are too big, too skinny, too far from the
//! surface or that break the manifold property, until none is left.
//!
//! ```
//! use oracle::implicit::builtin;
//! use surfmesh::{mesh_surface, DelSmSurf1Params, Length, MeshingParams};
//!
//! let sphere = builtin::sphere();
//! // Lengths in model units, or as a fraction of the bounding-box diagonal.
//! let params = MeshingParams::new(
//!     DelSmSurf1Params::default()
//!         .with_uniform_size(0.3)
//!         .with_distance("1%".parse::<Length>().unwrap()),
//! );
//! let (mesh, report) = mesh_surface(&sphere, &params, &mut |_| {}).unwrap();
//! assert!(report.complete && report.closed && report.manifold);
//! assert_eq!(report.genus, Some(0));
//! assert!(mesh.validate().is_ok());
//! ```

#![warn(missing_docs)]

pub mod criteria;
mod delsmsurf1;
mod delsmsurf2;
mod geometry;
mod output;
pub mod params;
mod protect;
mod refine;
pub mod report;
mod restricted;
mod seal;
mod thin;

pub use criteria::{FacetCriterion, FacetView, SurfaceBall};
pub use oracle::TriMesh;
pub use params::{
    Algorithm, AlgorithmParams, DelSmSurf1Params, DelSmSurf2Params, Length, MeshingParams,
    ResolvedParams, SizeBound, SizeSpec,
};
pub use report::{Progress, ProtectionReport, Report, SealReport};

use std::sync::atomic::AtomicBool;

use oracle::Surface;

/// The `stop_reason` of a run stopped through the `cancel` flag of
/// [`mesh_surface_cancellable`].
pub const CANCELLED: &str = refine::CANCELLED;

/// Why a meshing run could not start or continue.
#[derive(Debug, thiserror::Error)]
pub enum MeshingError {
    /// A parameter is out of range.
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
    /// The surface oracle found no surface point to start from.
    #[error("no surface found: no point of it in the bounding box to start from")]
    NoSurface,
    /// The Delaunay kernel rejected an operation.
    #[error("triangulation error: {0}")]
    Triangulation(#[from] del3d::Del3dError),
    /// The requested algorithm is not available for this input.
    #[error("{0}")]
    Unsupported(String),
    /// Most of the surface is thinner than the minimum size: its two sides (a plate), or two
    /// parts, are closer than `min_size` there. Refinement cannot separate them, so a run would
    /// refine all of that area to the minimum size and still stop without a manifold. Checked
    /// before refinement by inside tests one minimum size along the normals of the run's 2000
    /// surface samples; only surfaces whose thin area is most of them and would take more
    /// than 50000 vertices at the minimum size are refused.
    #[error(
        "the surface is thinner than the minimum size {min_size:.3e} over {:.0}% of its \
         area: its two sides, or two parts, are a median {median_gap:.3e} apart there (e.g. at \
         ({:.4}, {:.4}, {:.4})), and refinement cannot separate sides closer than the minimum \
         size",
        100.0 * share, at[0], at[1], at[2]
    )]
    ThinnerThanMinSize {
        /// Share of the surface's area (of its samples) that is thin.
        share: f64,
        /// Median distance between the two sides over the thin samples.
        median_gap: f64,
        /// A thin sample.
        at: [f64; 3],
        /// The run's minimum size.
        min_size: f64,
        /// Estimated area of the thin part.
        thin_area: f64,
    },
}

/// Mesh `surface` with the algorithm and criteria of `params`.
///
/// The parameters are checked and their defaults filled in by
/// [`MeshingParams::resolve`] against the surface's bounding-box diagonal.
/// `progress` is called now and then with counts (for progress bars), from a
/// thread of rayon's global pool (the run happens there), hence `Send`.
///
/// The surface comes as a trait object, so the mesher is compiled once, here, and not again
/// in every crate that calls it with a surface type of its own: each oracle query (a field
/// evaluation, a BVH traversal) costs far more than the virtual call.
///
/// # Guarantees
/// On return with `report.complete == true`: the mesh is closed, edge- and
/// vertex-manifold, consistently oriented with outward normals; every vertex
/// lies on the surface (to the oracle's root-finding precision); every
/// triangle meets the angle bound (≤ 30° is guaranteed to terminate), and
/// every surface Delaunay ball meets the size and distance bounds, except
/// balls below `min_size`, which are counted in
/// `report.skipped_below_min_size`. The topology (genus, components) is the
/// surface's when the size bound is below 0.09·lfs (Boissonnat–Oudot); the
/// manifold pass alone does not imply it for coarser sizes.
///
/// # Errors
/// Invalid parameters, a surface without seed points, or a kernel failure.
///
/// # References
/// Boissonnat & Oudot, Provably good sampling and meshing of surfaces (2005);
/// the survey's DelSmSurf1.
pub fn mesh_surface(
    surface: &dyn Surface,
    params: &MeshingParams,
    progress: &mut (dyn FnMut(Progress) + Send),
) -> Result<(TriMesh, Report), MeshingError> {
    mesh_surface_cancellable(surface, params, progress, None)
}

/// [`mesh_surface`] that another thread can stop: once `cancel` is set the
/// refinement stops between two operations and returns what it has, with
/// `report.complete == false` and `report.stop_reason == Some(CANCELLED)`
/// (the output is still a valid, possibly coarse, extraction). Front ends set
/// it on Ctrl-C or when a caller's callback failed.
///
/// # Errors
/// As [`mesh_surface`].
pub fn mesh_surface_cancellable(
    surface: &dyn Surface,
    params: &MeshingParams,
    progress: &mut (dyn FnMut(Progress) + Send),
    cancel: Option<&AtomicBool>,
) -> Result<(TriMesh, Report), MeshingError> {
    let resolved = params.resolve(surface.bbox().diagonal())?;
    let min_size = resolved.min_size();
    // One even spread of surface points per run: the thin check probes them, and DelSmSurf1
    // takes them as its coverage witnesses.
    let samples = oracle::lfs::sample_surface(surface, thin::SAMPLES, resolved.seed());
    if let Some(thin) = thin::measure(surface, &samples, min_size) {
        if thin.refuses(min_size) {
            return Err(MeshingError::ThinnerThanMinSize {
                share: thin.share,
                median_gap: thin.median_gap,
                at: thin.example.to_array(),
                min_size,
                thin_area: thin.thin_area,
            });
        }
    }
    // Run on a worker of rayon's pool, not on the calling thread: parallel
    // batches forked from outside the pool would leave the caller blocked
    // while the pool's workers (as many as cores) spin up, so the caller's
    // sequential work and the workers' spinning would share the cores.
    // Inside the pool the driver is one of the workers and the others steal
    // halves of its batches.
    let run = rayon::scope(|_| match &resolved {
        ResolvedParams::DelSmSurf1(p) => {
            let witnesses: Vec<glam::DVec3> = samples.iter().map(|s| s.0).collect();
            delsmsurf1::run(surface, p, &witnesses, progress, cancel)
        }
        ResolvedParams::DelSmSurf2(p) => match surface.as_topology_oracle() {
            Some(oracle) => delsmsurf2::run(oracle, p, progress, cancel),
            None => Err(MeshingError::Unsupported(
                "DelSmSurf2 needs a surface with a topology oracle (implement \
                 oracle::TopologyOracle and return Some(self) from \
                 Surface::as_topology_oracle), or use --algo delsmsurf1"
                    .into(),
            )),
        },
    });
    run.map(|(mesh, mut report)| {
        check_topology(surface, &mut report);
        (mesh, report)
    })
}

/// Compares a closed, manifold output's topology with the one the surface knows; a run whose
/// output differs is not complete (a part thinner or smaller than the size bound, whose
/// sampling missed it or joined it across).
fn check_topology<S: Surface + ?Sized>(surface: &S, report: &mut Report) {
    let (Some(want), Some(genus)) = (surface.known_topology(), report.genus) else {
        return;
    };
    if !(report.closed && report.manifold) {
        return;
    }
    let matches = genus == want.genus && report.components == want.components;
    report.topology_matches_input = Some(matches);
    if !matches && report.complete {
        let why = if report.sealed.is_some() {
            "parts closer than the minimum size were joined or separated by sealing (a smaller \
             --min-size resolves them)"
        } else if report.skipped_below_min_size > 0 {
            "a part thinner or smaller than the size bound was not resolved (a smaller --size \
             resolves it; facets were left at the minimum size, so a smaller --min-size too)"
        } else {
            "a part thinner or smaller than the size bound was not resolved (a smaller --size \
             resolves it)"
        };
        report.complete = false;
        report.stop_reason = Some(format!(
            "the output has genus {genus} in {} component(s), the input genus {} in {}: {why}",
            report.components, want.genus, want.components
        ));
    }
}
