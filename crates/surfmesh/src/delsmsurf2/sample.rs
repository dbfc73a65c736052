//! DelSmSurf2's sample: the restricted Delaunay triangulation, what the run
//! knows of each vertex, and what the last operation changed in the Voronoi
//! diagram (the Voronoi facets and cells the stages re-check).

use std::collections::HashSet;

use del3d::{InsertOutcome, TetId, VertexId};
use glam::DVec3;
use oracle::topology::TopologyQueries;
use oracle::TopologyOracle;

use crate::criteria::SurfaceBall;
use crate::refine::{Insertion, Operation, Refinement};
use crate::restricted::RestrictedDelaunay;
use crate::MeshingError;

/// What the run knows of one vertex.
#[derive(Copy, Clone, Debug, Default)]
pub(super) struct VertexInfo {
    /// Inserted by SampleTopology's seeding, deleted once Topology holds.
    pub seed: bool,
    /// One of the eight far points: never a site, never in the output.
    pub corner: bool,
    /// The surface normal at the vertex.
    pub normal: DVec3,
}

/// What the last operation was, for the stages' reactions.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(super) enum Change {
    /// This vertex was inserted: the cells that changed are its own and its
    /// neighbours'.
    Inserted(VertexId),
    /// This vertex was removed: the cells that changed are its former
    /// neighbours'.
    Removed(VertexId),
    /// No operation: a phase starts, every site and Voronoi facet is new.
    Rescan,
}

/// The sample being refined.
pub(super) struct Sample<'a> {
    pub rd: RestrictedDelaunay<'a, dyn TopologyOracle + 'a>,
    pub q: Box<dyn TopologyQueries + 'a>,
    info: Vec<VertexInfo>,
    change: Change,
    /// The Delaunay edges (dual Voronoi facets) the last change touched,
    /// sorted, with a tet of each.
    changed_edges: Vec<(VertexId, VertexId, TetId)>,
    /// The vertices whose Voronoi cells the last change touched (see
    /// [`Change`]).
    changed_cells: Vec<VertexId>,
    tets: Vec<TetId>,
}

/// The edge `ab` with its smaller vertex first.
pub(super) fn edge_key(a: VertexId, b: VertexId) -> (VertexId, VertexId) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

/// The insertion of the centre of `ball`, a surface ball of the restricted
/// facet in `slot` (a facet of tet `tet`); `None`, counted in `skipped`, when
/// the ball's radius is below `min_size`.
pub(super) fn ball_violation(
    ball: &SurfaceBall,
    min_size: f64,
    skipped: &mut usize,
    tet: TetId,
    slot: u32,
) -> Option<Operation> {
    if ball.squared_radius.sqrt() < min_size {
        *skipped += 1;
        return None;
    }
    Some(Operation::Insert(Insertion {
        point: ball.center,
        normal: ball.normal,
        hint: Some(tet),
        slot: Some(slot),
    }))
}

/// The stop reason of DelSmSurf2's stages at the vertex budget.
pub(super) fn budget_message(max_vertices: usize, queued: usize, fired: &str) -> String {
    format!(
        "vertex budget of {max_vertices} reached with {} items still to check ({fired} fired)",
        queued + 1
    )
}

impl<'a> Sample<'a> {
    pub fn new(surface: &'a dyn TopologyOracle) -> Self {
        Sample {
            rd: RestrictedDelaunay::new(surface),
            q: surface.topology_queries(),
            info: Vec::new(),
            change: Change::Rescan,
            changed_edges: Vec::new(),
            changed_cells: Vec::new(),
            tets: Vec::new(),
        }
    }

    pub fn info(&self, v: VertexId) -> VertexInfo {
        self.info.get(v.index()).copied().unwrap_or_default()
    }

    /// A live sample point (not the infinite vertex, not a far corner).
    pub fn is_site(&self, v: VertexId) -> bool {
        !v.is_infinite() && self.rd.triangulation().is_vertex_alive(v) && !self.info(v).corner
    }

    pub fn set_info(&mut self, v: VertexId, info: VertexInfo) {
        if self.info.len() <= v.index() {
            self.info.resize(v.index() + 1, VertexInfo::default());
        }
        self.info[v.index()] = info;
    }

    /// Every vertex id ever used (ids are dense and never reused).
    pub fn vertex_ids(&self) -> impl Iterator<Item = VertexId> {
        (0..self.info.len() as u32).map(VertexId)
    }

    pub fn num_sites(&self) -> usize {
        self.rd.triangulation().num_vertices().saturating_sub(8)
    }

    pub fn change(&self) -> Change {
        self.change
    }

    pub fn changed_edges(&self) -> &[(VertexId, VertexId, TetId)] {
        &self.changed_edges
    }

    pub fn changed_cells(&self) -> &[VertexId] {
        &self.changed_cells
    }

    /// Insert a point outside the driver (far corners, seeds): the new
    /// vertex, `None` for a duplicate. A corner leaves no change report.
    pub fn insert(
        &mut self,
        p: DVec3,
        normal: DVec3,
        seed: bool,
        corner: bool,
    ) -> Result<Option<VertexId>, MeshingError> {
        match self.rd.insert(p, None)? {
            InsertOutcome::Inserted(v) => {
                self.set_info(
                    v,
                    VertexInfo {
                        seed,
                        corner,
                        normal,
                    },
                );
                if !corner {
                    self.note_insertion(v);
                }
                Ok(Some(v))
            }
            // A hidden point (weighted triangulations only) is not a vertex: not inserted.
            InsertOutcome::Duplicate(_) | InsertOutcome::Hidden(_) => Ok(None),
        }
    }

    /// The eight far points: the corners of a box two bbox diagonals out, so
    /// every Voronoi cell of a surface sample is bounded and no surface
    /// point lies in a corner's cell.
    pub fn insert_corners(&mut self) -> Result<(), MeshingError> {
        let b = self.rd.surface().bbox();
        let c = b.center();
        let r = 2.0 * b.diagonal().max(f64::MIN_POSITIVE);
        for k in 0..8 {
            let s = DVec3::new(
                if k & 1 == 0 { -r } else { r },
                if k & 2 == 0 { -r } else { r },
                if k & 4 == 0 { -r } else { r },
            );
            self.insert(c + s, DVec3::ZERO, false, true)?;
        }
        Ok(())
    }

    /// The finite Delaunay neighbours of `v`, and `v` itself.
    pub fn neighbors(&mut self, v: VertexId) -> Vec<VertexId> {
        self.rd.triangulation().incident_tets(v, &mut self.tets);
        let mut out: Vec<VertexId> = self
            .tets
            .iter()
            .flat_map(|&t| self.rd.triangulation().tet_vertices(t))
            .filter(|&w| !w.is_infinite())
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Make the change report of a rescan: every site, and the Voronoi
    /// facets between sites.
    pub fn prepare_rescan(&mut self) {
        let sites: Vec<VertexId> = self.vertex_ids().filter(|&v| self.is_site(v)).collect();
        self.note_region(Change::Rescan, sites);
    }

    /// Record what the insertion of `v` changed (cheaper than
    /// [`Self::note_region`]: the created tets are the tets of `v`). The
    /// Voronoi facets that changed are those of the edges of the created
    /// tets — the new edges `vw` and the edges of the cavity's boundary,
    /// whose ring of tets changed; the cells that changed are `v`'s and its
    /// neighbours'.
    fn note_insertion(&mut self, v: VertexId) {
        let mut tets = std::mem::take(&mut self.tets);
        self.rd.triangulation().incident_tets(v, &mut tets);
        let mut edges = std::mem::take(&mut self.changed_edges);
        edges.clear();
        edges.reserve(6 * tets.len());
        let mut nb = std::mem::take(&mut self.changed_cells);
        nb.clear();
        for &t in &tets {
            let tv = self.rd.triangulation().tet_vertices(t);
            for i in 0..4 {
                if !self.is_site(tv[i]) {
                    continue;
                }
                if tv[i] != v {
                    nb.push(tv[i]);
                }
                for j in i + 1..4 {
                    if self.is_site(tv[j]) {
                        let (a, b) = edge_key(tv[i], tv[j]);
                        edges.push((a, b, t));
                    }
                }
            }
        }
        self.tets = tets;
        edges.sort_unstable_by_key(|e| (e.0, e.1));
        edges.dedup_by_key(|e| (e.0, e.1));
        nb.sort_unstable();
        nb.dedup();
        self.changed_edges = edges;
        self.changed_cells = nb;
        self.change = Change::Inserted(v);
    }

    /// Record a change whose cells are `around` (a removed vertex's former
    /// neighbours, or every site): the Voronoi facets between them changed.
    fn note_region(&mut self, change: Change, around: Vec<VertexId>) {
        let set: HashSet<VertexId> = around.iter().copied().collect();
        let mut edges = std::mem::take(&mut self.changed_edges);
        edges.clear();
        for &v in &around {
            if !self.is_site(v) {
                continue;
            }
            self.rd.triangulation().incident_tets(v, &mut self.tets);
            for &t in &self.tets {
                for w in self.rd.triangulation().tet_vertices(t) {
                    if w != v && set.contains(&w) {
                        let (a, b) = edge_key(v, w);
                        edges.push((a, b, t));
                    }
                }
            }
        }
        edges.sort_unstable_by_key(|e| (e.0, e.1));
        edges.dedup_by_key(|e| (e.0, e.1));
        self.changed_edges = edges;
        self.changed_cells = around;
        self.change = change;
    }
}

impl Refinement for Sample<'_> {
    /// Sites only: the far corners are not part of the budget.
    fn num_vertices(&self) -> usize {
        self.num_sites()
    }
    fn num_restricted_facets(&self) -> usize {
        self.rd.num_restricted_facets()
    }
    fn begin_batch(&mut self) {
        self.rd.begin_batch();
    }
    fn insert_deferred(&mut self, ins: &Insertion) -> Result<bool, MeshingError> {
        match self.rd.insert_deferred(ins.point, ins.hint)? {
            InsertOutcome::Inserted(v) => {
                let info = VertexInfo {
                    seed: false,
                    corner: false,
                    normal: ins.normal,
                };
                self.set_info(v, info);
                self.note_insertion(v);
                Ok(true)
            }
            // A hidden point (weighted triangulations only) is not a vertex: not inserted.
            InsertOutcome::Duplicate(_) | InsertOutcome::Hidden(_) => Ok(false),
        }
    }
    fn remove_deferred(&mut self, v: VertexId) -> Result<(), MeshingError> {
        let around: Vec<VertexId> = self.neighbors(v).into_iter().filter(|&w| w != v).collect();
        self.rd.remove_deferred(v)?;
        self.set_info(v, VertexInfo::default());
        self.note_region(Change::Removed(v), around);
        Ok(())
    }
    fn finish_batch(&mut self) {
        self.rd.finish_batch();
    }
    fn mark_stuck(&mut self, slot: u32) {
        self.rd.mark_stuck(slot);
    }
}
