//! Topology (the survey's procedure) on constructed samples: one violation
//! per subroutine, each found first and repaired.

use std::cell::Cell;

use glam::DVec3;
use oracle::implicit::{builtin, sdf::Sdf};
use oracle::{Surface, TopologyOracle, TriMesh};

use super::sample::Sample;
use super::silhouette::SILHOUETTE;
use super::topo_disk::TOPO_DISK;
use super::vor_edge::VOR_EDGE;
use super::vor_facet::VOR_FACET;
use super::Topology;
use crate::output::extract_mesh;
use crate::refine::{Driver, Insertion, Operation, Stage, StepPlan};
use crate::report::{Progress, Report};
use crate::MeshingError;

/// The subroutines that can fire (which subroutine found what).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Subroutine {
    /// A Voronoi edge meets the surface tangentially or more than once.
    VorEdge,
    /// A vertex's restricted triangles are not one disk.
    TopoDisk,
    /// A Voronoi facet meets the surface tangentially or in a closed curve.
    VorFacet,
    /// A Voronoi cell meets the silhouette in its site's normal direction.
    Silhouette,
}

fn subroutine_of(name: &str) -> Subroutine {
    match name {
        VOR_EDGE => Subroutine::VorEdge,
        TOPO_DISK => Subroutine::TopoDisk,
        VOR_FACET => Subroutine::VorFacet,
        SILHOUETTE => Subroutine::Silhouette,
        other => panic!("not a Topology subroutine: {other}"),
    }
}

/// What [`run_topology`] saw and did.
#[derive(Clone, Debug)]
struct TopologyRun {
    /// The first subroutine that fired on the given sample, and the point it returned.
    first: Option<(Subroutine, DVec3)>,
    /// Insertions by subroutine during the repair.
    insertions: std::collections::BTreeMap<String, usize>,
    /// Whether Topology ran until no subroutine fired (within the insertion limit).
    repaired: bool,
    /// The restricted Delaunay triangulation afterwards.
    mesh: TriMesh,
}

/// A stage that notes the first violation any stage of a run finds.
struct First<'s, 'a> {
    inner: &'s mut dyn Stage<Sample<'a>>,
    first: &'s Cell<Option<(Subroutine, DVec3)>>,
}

impl<'a> Stage<Sample<'a>> for First<'_, 'a> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn rescan(&mut self, m: &Sample<'a>) {
        self.inner.rescan(m)
    }
    fn plan(&mut self, m: &Sample<'a>) -> StepPlan {
        self.inner.plan(m)
    }
    fn next_violation(&mut self, m: &Sample<'a>) -> Option<Operation> {
        let op = self.inner.next_violation(m)?;
        if let (None, Operation::Insert(Insertion { point, .. })) = (self.first.get(), op) {
            self.first.set(Some((subroutine_of(self.name()), point)));
        }
        Some(op)
    }
    fn applied(&mut self, op: &Operation) {
        self.inner.applied(op)
    }
    fn react(&mut self, m: &Sample<'a>) {
        self.inner.react(m)
    }
    fn queued(&self) -> usize {
        self.inner.queued()
    }
    fn budget_stop(&self, max: usize, queued: usize, op: &Operation) -> Option<String> {
        self.inner.budget_stop(max, queued, op)
    }
    fn changes(&self) -> usize {
        self.inner.changes()
    }
    fn report(&self, report: &mut Report) {
        self.inner.report(report)
    }
}

/// Topology on a given sample: the points are inserted (after the eight far
/// corners; their normals from [`oracle::Surface::closest_point`]), the whole
/// diagram is checked, and the points the subroutines return are inserted
/// until none fires or `max_insertions` were made.
fn run_topology(
    surface: &dyn TopologyOracle,
    points: &[DVec3],
    max_insertions: usize,
) -> Result<TopologyRun, MeshingError> {
    let mut m = Sample::new(surface);
    m.insert_corners()?;
    let mut topology = Topology::new(0.0);
    for &p in points {
        let (_, n) = surface.closest_point(p);
        if m.insert(p, n, false, false)?.is_some() {
            Driver::react(&m, &mut topology.stages());
        }
    }
    m.prepare_rescan();
    Driver::rescan(&m, &mut topology.stages());
    let first = Cell::new(None);
    let mut progress = |_: Progress| {};
    let mut driver = Driver::new(
        m.num_sites() + max_insertions,
        usize::MAX,
        &mut progress,
        None,
    );
    let mut report = Report::default();
    let stop = {
        let mut wrapped: Vec<First<'_, '_>> = topology
            .stages()
            .into_iter()
            .map(|inner| First {
                inner,
                first: &first,
            })
            .collect();
        let mut stages: Vec<&mut dyn Stage<Sample<'_>>> = wrapped
            .iter_mut()
            .map(|s| s as &mut dyn Stage<Sample<'_>>)
            .collect();
        let stop = driver.run("topology", &mut m, &mut stages)?;
        for s in &stages {
            s.report(&mut report);
        }
        stop
    };
    Ok(TopologyRun {
        first: first.get(),
        insertions: report.insertions,
        repaired: stop.is_none(),
        mesh: extract_mesh(&m.rd),
    })
}

fn oracle_of(s: &dyn Surface) -> &dyn TopologyOracle {
    s.as_topology_oracle()
        .expect("implicit surfaces have a topology oracle")
}

/// After a repair: no subroutine fires, and the restricted triangulation is a closed
/// manifold of the right genus and components.
fn assert_repaired(
    name: &str,
    s: &dyn Surface,
    pts: &[DVec3],
    want: Subroutine,
    genus: i64,
    comps: usize,
) {
    let run = run_topology(oracle_of(s), pts, 5000).expect("topology runs");
    assert_eq!(
        run.first.map(|f| f.0),
        Some(want),
        "{name}: first violation {:?}",
        run.first
    );
    let fired = match want {
        Subroutine::VorEdge => "vor_edge",
        Subroutine::TopoDisk => "topo_disk",
        Subroutine::VorFacet => "vor_facet",
        Subroutine::Silhouette => "silhouette",
    };
    assert!(
        run.insertions.get(fired).copied().unwrap_or(0) >= 1,
        "{name}: {:?}",
        run.insertions
    );
    assert!(
        run.repaired,
        "{name}: still violating after {:?}",
        run.insertions
    );
    let t = run.mesh.topology();
    assert!(
        t.closed && t.edge_manifold && t.vertex_manifold,
        "{name}: {t:?}"
    );
    assert_eq!((t.genus, t.components), (Some(genus), comps), "{name}");
}

#[test]
fn vor_edge_fires_on_a_voronoi_edge_crossing_twice() {
    // Three points around the north pole of the unit sphere: the dual Voronoi edge of
    // their triangle runs along the axis through the whole sphere, crossing it twice.
    let s = builtin::sphere();
    let pts: Vec<DVec3> = (0..3)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 3.0;
            DVec3::new(0.3 * a.cos(), 0.3 * a.sin(), 0.91f64.sqrt())
        })
        .collect();
    assert_repaired("sphere", &s, &pts, Subroutine::VorEdge, 0, 1);
}

#[test]
fn silhouette_fires_on_a_voronoi_cell_containing_a_handle() {
    // One sample on a torus: its Voronoi cell holds the whole torus (a handle), no
    // Voronoi edge or facet meets it; only Silhouette can see it.
    let s = builtin::torus();
    let (p, _) = s.closest_point(DVec3::new(1.4, 0.0, 0.0));
    assert_repaired("torus", &s, &[p], Subroutine::Silhouette, 1, 1);
}

#[test]
fn vor_facet_fires_on_a_voronoi_facet_meeting_the_surface_in_a_closed_curve() {
    // The poles of a sphere: the Voronoi facet between them is the equatorial plane,
    // which meets the sphere in a closed curve while no Voronoi edge meets it at all.
    let s = builtin::sphere();
    assert_repaired(
        "sphere",
        &s,
        &[DVec3::Z, -DVec3::Z],
        Subroutine::VorFacet,
        0,
        1,
    );
}

#[test]
fn topo_disk_fires_on_a_vertex_whose_triangles_form_two_disks() {
    // A sample of two nearby spheres that sees both across the gap: the facets between
    // them make some vertex's restricted triangles two disks (or a non-manifold fan)
    // while every Voronoi edge crosses once. Found by a small deterministic search.
    let s = Sdf::sphere(0.5)
        .translate(DVec3::new(-0.53, 0.0, 0.0))
        .union(Sdf::sphere(0.5).translate(DVec3::new(0.53, 0.0, 0.0)))
        .into_surface();
    let o = oracle_of(&s);
    let mut found = None;
    'search: for seed in 0..200u64 {
        let mut x = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut rnd = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut pts = Vec::new();
        for _ in 0..24 {
            let q = DVec3::new(rnd(), rnd(), rnd()).normalize_or_zero();
            let c = if rnd() > 0.0 { 0.53 } else { -0.53 };
            pts.push(DVec3::new(c, 0.0, 0.0) + 0.5 * q);
        }
        let run = run_topology(o, &pts, 0).expect("runs");
        if run.first.map(|f| f.0) == Some(Subroutine::TopoDisk) {
            found = Some(pts);
            break 'search;
        }
    }
    let pts = found.expect("some sample has a TopoDisk violation first");
    assert_repaired("two spheres", &s, &pts, Subroutine::TopoDisk, 0, 2);
}

#[test]
fn a_failed_removal_is_a_triangulation_error_not_a_skip() {
    use crate::refine::Refinement;
    let s = builtin::sphere();
    let mut m = Sample::new(oracle_of(&s));
    m.insert_corners().expect("corners");
    m.begin_batch();
    let err = m
        .remove_deferred(del3d::VertexId(1000))
        .expect_err("no such vertex");
    m.finish_batch();
    assert!(matches!(err, MeshingError::Triangulation(_)), "{err}");
}
