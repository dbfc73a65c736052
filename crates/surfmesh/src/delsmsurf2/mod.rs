//! DelSmSurf2 (Cheng, Dey, Ramos & Ray): refinement driven by violations of the
//! topological ball property, with no local feature size.
//!
//! SampleTopology seeds the sample with the critical points of a height function (plus
//! one point per component), runs Topology — VorEdge, TopoDisk, VorFacet and Silhouette,
//! in that order, inserting the point the first firing subroutine returns — until none
//! fires, then deletes the seeds one by one, running Topology after each. Quality(λ) and
//! Smooth(λ) follow, Topology running again after every insertion they make.
//!
//! Work is kept in one queue per subroutine. After an insertion of `v` only what it
//! changed is queued again: the new restricted facets (VorEdge, Quality, Smooth), the
//! vertices whose restricted facets changed (TopoDisk), the Delaunay edges of the new
//! tets — the Voronoi facets that changed — (VorFacet) and the vertices of the new tets —
//! the Voronoi cells that changed — (Silhouette). A removal queues the same around the
//! removed vertex's former neighbours. Each queue is filled by one full scan when its
//! phase starts.
//!
//! Eight far points (the corners of a box 2 bbox diagonals out) are inserted first, so
//! every Voronoi cell of a surface sample is bounded and no surface point lies in a
//! corner's cell; they never appear in the output.
//!
//! Each subroutine is a [`Stage`] in a module of its own, run by the [`Driver`] in two
//! phases: `topology` (the four Topology stages, then the seed removal) and `refine`
//! (the four again, then Quality and Smooth). The [`Sample`] holds the triangulation
//! and the change reports the stages react to.

mod coarsen;
mod quality;
mod sample;
mod seeds;
mod silhouette;
mod smooth;
mod topo_disk;
mod vor_edge;
mod vor_facet;
mod voronoi;

#[cfg(test)]
mod tests;

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use oracle::{TopologyOracle, TriMesh};

use self::coarsen::{coarsen_unresolved, COARSENED};
use self::quality::Quality;
use self::sample::Sample;
use self::seeds::{insert_seeds, SeedRemoval, SEED};
use self::silhouette::Silhouette;
use self::smooth::Smooth;
use self::topo_disk::TopoDisk;
use self::vor_edge::VorEdge;
use self::vor_facet::VorFacet;
use crate::params::ResolvedDelSmSurf2;
use crate::refine::{count_insertions, Driver, RunEnd, Stage};
use crate::report::{Progress, Report};
use crate::MeshingError;

/// How often (in insertions) the progress callback is called.
const PROGRESS_EVERY: usize = 256;

/// What a DelSmSurf2 run reads from its (resolved) parameters — read here,
/// once, at the start of the run; nothing after this looks at them.
struct Settings {
    lambda: f64,
    min_size: f64,
    max_vertices: usize,
    seed: u64,
}

impl Settings {
    fn new(params: &ResolvedDelSmSurf2) -> Self {
        Settings {
            lambda: params.lambda,
            min_size: params.min_size,
            max_vertices: params.max_vertices,
            seed: params.seed,
        }
    }
}

/// Topology's four subroutines, in the survey's order.
struct Topology {
    vor_edge: VorEdge,
    topo_disk: TopoDisk,
    vor_facet: VorFacet,
    silhouette: Silhouette,
}

impl Topology {
    fn new(min_size: f64) -> Self {
        Topology {
            vor_edge: VorEdge::new(min_size),
            topo_disk: TopoDisk::new(min_size),
            vor_facet: VorFacet::new(min_size),
            silhouette: Silhouette::new(min_size),
        }
    }

    fn stages<'a>(&mut self) -> Vec<&mut dyn Stage<Sample<'a>>> {
        vec![
            &mut self.vor_edge,
            &mut self.topo_disk,
            &mut self.vor_facet,
            &mut self.silhouette,
        ]
    }

    /// Topology repairs skipped below the minimum size.
    fn skipped(&self) -> usize {
        let stages: [&dyn Stage<Sample<'_>>; 4] = [
            &self.vor_edge,
            &self.topo_disk,
            &self.vor_facet,
            &self.silhouette,
        ];
        stages.iter().map(|s| s.below_min_size()).sum()
    }
}

/// Run DelSmSurf2 on `surface`; `cancel`, when set, stops the run between
/// two operations.
pub(crate) fn run(
    surface: &dyn TopologyOracle,
    params: &ResolvedDelSmSurf2,
    progress: &mut dyn FnMut(Progress),
    cancel: Option<&AtomicBool>,
) -> Result<(TriMesh, Report), MeshingError> {
    let start = Instant::now();
    let settings = Settings::new(params);
    let mut report = Report::default();
    let mut m = Sample::new(surface);
    m.insert_corners()?;
    let mut topology = Topology::new(settings.min_size);
    let seeded = insert_seeds(&mut m, surface, settings.seed, &mut topology.stages())?;
    count_insertions(&mut report, SEED, seeded);
    let mut driver = Driver::new(settings.max_vertices, PROGRESS_EVERY, progress, cancel);

    // Topology until no subroutine fires, deleting the seeds one by one.
    let mut removal = SeedRemoval::new(&m);
    let mut stop = {
        let mut stages = topology.stages();
        m.prepare_rescan();
        Driver::rescan(&m, &mut stages);
        let queued = stages.iter().map(|s| s.queued()).sum();
        driver.progress("seed", &m, queued);
        stages.push(&mut removal);
        driver.run("topology", &mut m, &mut stages)?
    };
    // Then Quality(λ) and Smooth(λ), Topology still first.
    let mut quality = Quality::new(settings.lambda, settings.min_size);
    let mut smooth = Smooth::new(settings.lambda, settings.min_size);
    if stop.is_none() {
        let mut stages = topology.stages();
        stages.push(&mut quality);
        stages.push(&mut smooth);
        m.prepare_rescan();
        Driver::rescan(&m, &mut stages);
        stop = driver.run("refine", &mut m, &mut stages)?;
    }
    for s in topology.stages() {
        s.report(&mut report);
    }
    let finishing: [&dyn Stage<Sample<'_>>; 3] = [&removal, &quality, &smooth];
    for s in finishing {
        s.report(&mut report);
    }
    let topo_skipped = topology.skipped();

    // Topology left parts unresolved (repairs below the minimum size): coarsen them
    // until the output is a 2-manifold again.
    let mut coarsened = 0;
    if stop.is_none() && topo_skipped > 0 {
        let budget = m.num_sites();
        coarsened = coarsen_unresolved(&mut m, budget)?;
        if coarsened > 0 {
            report.insertions.insert(COARSENED.into(), coarsened);
        }
    }
    let min_size = settings.min_size;
    let unmet = |report: &Report| {
        if topo_skipped > 0 {
            return Some(format!(
                "{} topology repairs skipped: their points were closer than min_size = {} to the sample{}",
                topo_skipped,
                min_size,
                if coarsened > 0 {
                    format!(" ({coarsened} crowded non-manifold sites removed there)")
                } else {
                    String::new()
                }
            ));
        }
        (!(report.closed && report.manifold)).then(|| {
            "output is not a closed 2-manifold (topology violations below the minimum size)".into()
        })
    };
    let end = RunEnd {
        start,
        stop,
        below_min_size: quality.below_min_size() + smooth.below_min_size(),
    };
    Ok(driver.finish(&m.rd, &m, report, end, unmet))
}
