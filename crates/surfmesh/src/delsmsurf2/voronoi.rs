//! The Voronoi facets and cells of the sample, as VorFacet and Silhouette
//! query them.

use del3d::{TetId, Triangulation, VertexId};
use glam::DVec3;
use oracle::topology::ConvexCell;

use super::sample::Sample;

/// The Voronoi polygon of the Delaunay edge `ab` (circumcenters of the tets
/// around it, in order) and a tet of the edge; `None` if the edge is gone or
/// the polygon is unbounded.
pub(super) fn voronoi_polygon(
    dt: &Triangulation,
    a: VertexId,
    b: VertexId,
    start: Option<TetId>,
    tets: &mut Vec<TetId>,
    ring: &mut Vec<TetId>,
) -> Option<(Vec<DVec3>, TetId)> {
    let start = match start {
        Some(t) => t,
        None => {
            dt.incident_tets(a, tets);
            *tets.iter().find(|&&t| dt.tet_vertices(t).contains(&b))?
        }
    };
    dt.tets_around_edge(start, a, b, ring);
    if ring.iter().any(|&t| dt.is_infinite_tet(t)) {
        return None;
    }
    let mut poly: Vec<DVec3> = ring.iter().map(|&t| dt.circumcenter(t)).collect();
    poly.dedup();
    while poly.len() > 1 && poly[0] == poly[poly.len() - 1] {
        poly.pop();
    }
    (poly.len() >= 3).then_some((poly, start))
}

/// The Voronoi cell of `p` as half-spaces, its box and its scale (the median
/// distance to its neighbours among the sites), with the neighbours and a
/// tet shared with each; `None` when the cell is unbounded.
pub(super) fn voronoi_cell(
    m: &Sample<'_>,
    p: VertexId,
    tets: &mut Vec<TetId>,
) -> Option<(ConvexCell, Vec<(VertexId, TetId)>)> {
    let dt = m.rd.triangulation();
    let pp = dt.point(p);
    dt.incident_tets(p, tets);
    if tets.iter().any(|&t| dt.is_infinite_tet(t)) {
        return None;
    }
    let bbox = oracle::Aabb::from_points(tets.iter().map(|&t| dt.circumcenter(t)))?;
    let mut nb: Vec<(VertexId, TetId)> = tets
        .iter()
        .flat_map(|&t| dt.tet_vertices(t).map(|w| (w, t)))
        .filter(|&(w, _)| w != p)
        .collect();
    nb.sort_unstable_by_key(|x| x.0);
    nb.dedup_by_key(|x| x.0);
    let mut planes = Vec::with_capacity(nb.len());
    let mut dists = Vec::new();
    for &(w, _) in &nb {
        let pw = dt.point(w);
        let n = pw - pp;
        planes.push((n, 0.5 * (pw.length_squared() - pp.length_squared())));
        if !m.info(w).corner {
            dists.push(n.length());
        }
    }
    dists.sort_by(f64::total_cmp);
    let scale = dists.get(dists.len() / 2).copied().unwrap_or(0.0);
    Some((
        ConvexCell {
            planes,
            bbox: Some(bbox),
            scale,
        },
        nb,
    ))
}
