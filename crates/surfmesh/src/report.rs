//! What a meshing run reports: counts, timings, quality, topology, and
//! whether it completed.

use std::collections::BTreeMap;

use mesh::MeshSummary;

/// Summary of one meshing run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// Output vertices.
    pub vertices: usize,
    /// Output triangles.
    pub faces: usize,
    /// Wall-clock seconds of the run (sampling, refinement, extraction).
    pub seconds: f64,
    /// Whether every criterion holds and the output is a closed 2-manifold.
    pub complete: bool,
    /// Why the run stopped early, or what is left unmet, when not complete.
    pub stop_reason: Option<String>,
    /// Inserted points by reason (`initial`, `size`, `shape`, `distance`,
    /// `manifold`, DelSmSurf2's subroutine names, user criteria names).
    pub insertions: BTreeMap<String, usize>,
    /// Restricted facets left unrefined because their ball was below the
    /// minimum size.
    pub skipped_below_min_size: usize,
    /// Smallest triangle angle, degrees.
    pub min_angle_deg: f64,
    /// Largest triangle radius–edge ratio (circumradius / shortest edge).
    pub max_radius_edge: f64,
    /// Genus (sum over components) when the output is a closed manifold.
    pub genus: Option<i64>,
    /// Connected components of the output.
    pub components: usize,
    /// Every edge has two triangles.
    pub closed: bool,
    /// Edge- and vertex-manifold.
    pub manifold: bool,
    /// Everything the reports print about the output mesh (topology, quality, box),
    /// computed once when the run ends; the fields above are read from it.
    pub output: MeshSummary,
    /// What sharp-feature protection did, when features were given.
    pub protection: Option<ProtectionReport>,
    /// Set when the restricted facets at the minimum size were not a closed 2-manifold and
    /// the output was sealed from the tetrahedra instead (see [`SealReport`]).
    pub sealed: Option<SealReport>,
    /// Whether the output has the genus and components of the input, when the surface knows
    /// its own ([`oracle::Surface::known_topology`]: a closed, manifold input mesh). A run
    /// whose output differs is not complete: the guarantee did not hold at this size.
    pub topology_matches_input: Option<bool>,
}

/// What sealing did: where parts of the surface come closer than the minimum size (features
/// the sampling cannot resolve), the restricted facets can be non-manifold or open, and the
/// output is then the boundary of the Delaunay tetrahedra labelled inside, made manifold. The
/// output is closed, manifold, outward and free of self-intersections; at the changed places
/// the parts may be joined or separated (the topology there is the sampling's, not
/// necessarily the input's), and the distance and angle bounds need not hold.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SealReport {
    /// Why the restricted facets were not used as they were (the refinement's stop reason).
    pub reason: String,
    /// Vertices where the labelled boundary was pinched (an edge with four facets, two fans
    /// at a vertex) before relabelling.
    pub pinched_vertices: usize,
    /// Tetrahedra whose label was changed to resolve the pinches.
    pub tets_relabeled: usize,
    /// Whether the pinches had to be filled (tets turned inside only) after the two-way
    /// relabelling did not settle.
    pub filled: bool,
    /// Output triangles that are not restricted facets plus restricted facets left out.
    pub triangles_changed: usize,
    /// Largest distance from the centroid of an output triangle that is not a restricted
    /// facet to the surface.
    pub max_distance_changed: f64,
    /// Smallest angle of the output triangles that are restricted facets and have no vertex
    /// at a protecting ball, degrees: the angle bound applies to these.
    pub min_angle_unchanged_deg: f64,
}

/// What the protection of sharp features did in a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ProtectionReport {
    /// Feature curves protected.
    pub curves: usize,
    /// Corners protected.
    pub corners: usize,
    /// Protecting balls (weighted points) placed.
    pub balls: usize,
    /// Ball conditions (overlap of consecutive balls, disjointness of the others, no hidden
    /// ball) that placement could not meet at the minimum size: features closer together
    /// than that, or input angles below a few degrees.
    pub ball_conditions_unmet: usize,
    /// Feature curves left unprotected (rounded like the rest of the surface) because their
    /// balls could not meet those conditions at the minimum size; not counted in `curves`.
    pub curves_unprotected: usize,
    /// Consecutive ball pairs along the curves: each should be an output edge.
    pub links: usize,
    /// Of those, the pairs that are not joined by an output edge.
    pub links_missing: usize,
    /// Corners that are not output vertices.
    pub corners_missing: usize,
    /// Output triangles under the angle bound.
    pub triangles_below_angle: usize,
    /// Of those, the ones with a vertex at a protecting ball's center (where a small input
    /// angle leaves no room for the bound).
    pub triangles_below_angle_at_balls: usize,
    /// Smallest angle of the triangles without a ball vertex, degrees.
    pub min_angle_away_from_balls_deg: f64,
    /// Set when the protected run could not complete and the output comes from a run without
    /// protection (creases rounded off): why. The links, corners and angles above then
    /// describe that output (its links and corners are mostly missing, no triangle is at a
    /// ball), the curves and balls the protection that was abandoned.
    pub abandoned: Option<String>,
    /// Set when the protection of the features as given could not complete and coarser ones
    /// ([`crate::DelSmSurf1Params::coarse_features`]) were protected instead: why. The counts
    /// above are the coarser features'.
    pub coarsened: Option<String>,
}

/// Progress of a running refinement, for progress bars.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Progress {
    /// Current phase (`"initial"`, `"refine"`, `"manifold"`, `"topology"`, ...).
    pub phase: &'static str,
    /// Vertices inserted so far.
    pub vertices: usize,
    /// Current restricted facets.
    pub restricted_facets: usize,
    /// Refinement candidates waiting.
    pub queued: usize,
    /// The vertex budget.
    pub max_vertices: usize,
}
