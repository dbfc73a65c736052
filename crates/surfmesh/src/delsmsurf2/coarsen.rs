//! Coarsening where Topology could not finish.

use std::collections::HashSet;

use del3d::VertexId;

use super::sample::{Sample, VertexInfo};
use crate::MeshingError;

/// Name of the removals in reports (not an insertion).
pub(super) const COARSENED: &str = "coarsened";

/// The sites whose restricted facets are not one disk (TopoDisk's test).
fn non_manifold_sites(m: &Sample<'_>) -> Vec<VertexId> {
    m.vertex_ids()
        .filter(|&v| m.is_site(v) && !m.rd.vertex_is_manifold(v))
        .collect()
}

/// Distance from `v` to its nearest Delaunay neighbour among the sites.
fn spacing(m: &mut Sample<'_>, v: VertexId) -> f64 {
    let pv = m.rd.triangulation().point(v);
    let nb = m.neighbors(v);
    nb.into_iter()
        .filter(|&w| w != v && m.is_site(w))
        .map(|w| m.rd.triangulation().point(w).distance(pv))
        .fold(f64::INFINITY, f64::min)
}

/// Coarsen where Topology could not finish. A topology repair skipped below the
/// minimum size leaves a part of the surface thinner than the sample can resolve (a
/// crevice, a sharp fold), and the repairs made around it before the floor was
/// reached crowd the sample there, which is what makes the restricted Delaunay
/// triangulation non-manifold: at spacing `min_size` both sides of the thin part are
/// sampled and their facets and the facets bridging them are all restricted. So
/// remove, one at a time, the most crowded non-manifold site (smallest distance to a
/// neighbour; never a seed-free corner) until every site is a disk or `max_removals`
/// removals were made. Returns the number of removals.
///
/// # Errors
/// A kernel failure.
pub(super) fn coarsen_unresolved(
    m: &mut Sample<'_>,
    max_removals: usize,
) -> Result<usize, MeshingError> {
    let mut removed = 0;
    // Only the sites whose restricted facets a removal touched can change status.
    let mut bad: HashSet<VertexId> = non_manifold_sites(m).into_iter().collect();
    while removed < max_removals {
        let mut best: Option<(f64, VertexId)> = None;
        let cand: Vec<VertexId> = bad.iter().copied().collect();
        for v in cand {
            let sp = spacing(m, v);
            if best.is_none_or(|(b, w)| sp < b || (sp == b && v < w)) {
                best = Some((sp, v));
            }
        }
        let Some((_, v)) = best else { break };
        m.rd.remove(v)?;
        m.set_info(v, VertexInfo::default());
        removed += 1;
        bad.remove(&v);
        for i in 0..m.rd.touched_vertices().len() {
            let w = m.rd.touched_vertices()[i];
            if m.is_site(w) && !m.rd.vertex_is_manifold(w) {
                bad.insert(w);
            } else {
                bad.remove(&w);
            }
        }
    }
    Ok(removed)
}
