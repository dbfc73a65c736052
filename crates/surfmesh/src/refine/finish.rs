//! The end of every run, whatever the algorithm: the output mesh, its
//! description, the checks that decide whether the run is complete, timing
//! and the final progress report.

use std::time::Instant;

use oracle::{Surface, TriMesh};

use super::driver::Driver;
use super::stage::Refinement;
use crate::output::{describe_mesh, extract_mesh};
use crate::report::Report;
use crate::restricted::RestrictedDelaunay;

/// How a run's refinement ended.
pub(crate) struct RunEnd {
    /// When the run started (parameters included).
    pub start: Instant,
    /// Why refinement stopped early, if it did.
    pub stop: Option<String>,
    /// Candidates left unrefined below the minimum size (the report's
    /// `skipped_below_min_size`).
    pub below_min_size: usize,
}

impl Driver<'_> {
    /// Extract the output from `rd`, describe it in `report`, and decide
    /// whether the run is complete: the stop reason of refinement, else an
    /// empty output, else the first of the algorithm's own checks (`unmet`,
    /// which sees the described report).
    pub fn finish<S: Surface + ?Sized, M: Refinement + ?Sized>(
        &mut self,
        rd: &RestrictedDelaunay<'_, S>,
        mesh_state: &M,
        mut report: Report,
        end: RunEnd,
        unmet: impl FnOnce(&Report) -> Option<String>,
    ) -> (TriMesh, Report) {
        let mesh = extract_mesh(rd);
        describe_mesh(&mesh, &mut report);
        report.skipped_below_min_size = end.below_min_size;
        let mut stop = end.stop;
        if mesh.triangles.is_empty() && stop.is_none() {
            stop = Some("no restricted facets: the sample never saw the surface".into());
        }
        if stop.is_none() {
            stop = unmet(&report);
        }
        report.complete = stop.is_none();
        report.stop_reason = stop;
        report.seconds = end.start.elapsed().as_secs_f64();
        self.progress("done", mesh_state, 0);
        (mesh, report)
    }
}
