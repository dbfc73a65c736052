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
