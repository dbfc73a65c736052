//! Protection in a meshing run: the balls go into the triangulation first, and the output
//! is checked against them at the end.

use std::collections::{HashMap, HashSet};

use glam::DVec3;
use oracle::{Surface, TriMesh};

use super::{BallKind, Protection};
use crate::report::ProtectionReport;
use crate::restricted::RestrictedDelaunay;
use crate::MeshingError;

/// Inserts every protecting ball as a weighted point (weight = squared radius); returns how
/// many became vertices.
///
/// # Errors
/// A kernel failure (a non-finite ball).
pub(crate) fn insert_balls<S: Surface + ?Sized>(
    rd: &mut RestrictedDelaunay<'_, S>,
    protection: &Protection,
) -> Result<usize, MeshingError> {
    let mut inserted = 0;
    rd.begin_batch();
    for b in &protection.balls {
        let out = rd.insert_weighted_deferred(b.center, b.radius * b.radius, None)?;
        if let del3d::InsertOutcome::Inserted(_) = out {
            inserted += 1;
        }
    }
    rd.finish_batch();
    Ok(inserted)
}

/// What the output made of the protection: links present, corners present, triangles under
/// the angle bound next to balls and elsewhere.
pub(crate) fn describe(
    protection: &Protection,
    mesh: &TriMesh,
    angle_deg: f64,
) -> ProtectionReport {
    let key = |p: DVec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let index: HashMap<[u64; 3], u32> = mesh
        .positions
        .iter()
        .enumerate()
        .map(|(i, &p)| (key(p), i as u32))
        .collect();
    // The table lists edges sorted by (smaller, larger) vertex: a link is a binary search.
    let edges = mesh::EdgeTable::new(mesh.num_vertices(), &mesh.triangles);
    let vertex_of = |ball: u32| {
        index
            .get(&key(protection.balls[ball as usize].center))
            .copied()
    };
    let (mut links, mut links_missing) = (0, 0);
    for chain in &protection.chains {
        for (_, [a, b]) in chain.links() {
            links += 1;
            let present = match (vertex_of(a), vertex_of(b)) {
                (Some(x), Some(y)) => edges.edges().binary_search(&[x.min(y), x.max(y)]).is_ok(),
                _ => false,
            };
            if !present {
                links_missing += 1;
            }
        }
    }
    let corners: Vec<u32> = (0..protection.balls.len() as u32)
        .filter(|&b| protection.balls[b as usize].kind == BallKind::Corner)
        .collect();
    let corners_missing = corners.iter().filter(|&&c| vertex_of(c).is_none()).count();
    let ball_vertex: HashSet<u32> = (0..protection.balls.len() as u32)
        .filter_map(vertex_of)
        .collect();
    let (mut below, mut below_at_balls) = (0, 0);
    let mut min_away = f64::INFINITY;
    for t in &mesh.triangles {
        let angle = mesh::quality::min_angle_deg(t.map(|i| mesh.positions[i as usize]));
        let at_ball = t.iter().any(|v| ball_vertex.contains(v));
        if !at_ball {
            min_away = min_away.min(angle);
        }
        if angle < angle_deg - 1e-9 {
            below += 1;
            if at_ball {
                below_at_balls += 1;
            }
        }
    }
    ProtectionReport {
        curves: protection.chains.len(),
        corners: corners.len(),
        balls: protection.balls.len(),
        ball_conditions_unmet: protection.unmet,
        curves_unprotected: protection.curves_dropped,
        links,
        links_missing,
        corners_missing,
        triangles_below_angle: below,
        triangles_below_angle_at_balls: below_at_balls,
        min_angle_away_from_balls_deg: if min_away.is_finite() {
            min_away
        } else {
            180.0
        },
        abandoned: None,
    }
}
