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
/// the angle bound next to balls and elsewhere; and the output vertices at ball centers.
pub(crate) fn describe(
    protection: &Protection,
    mesh: &TriMesh,
    angle_deg: f64,
) -> (ProtectionReport, HashSet<u32>) {
    let output = BallsInOutput::new(protection, mesh);
    let vertex_of = |ball: u32| output.vertex_of(ball);
    let (mut links, mut links_missing) = (0, 0);
    for chain in &protection.chains {
        for (_, [a, b]) in chain.links() {
            links += 1;
            if !output.linked(a, b) {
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
    let report = ProtectionReport {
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
        coarsened: None,
    };
    (report, ball_vertex)
}

/// Where a protected run failed, the radius caps for the next one: half the radius of every
/// ball next to a defect of the output (a vertex of a boundary or non-manifold edge, within
/// two radii of its center) or at the end of a missing link. Balls already at `min_radius`
/// cannot shrink and give none.
pub(crate) fn balls_to_shrink(
    protection: &Protection,
    mesh: &TriMesh,
    min_radius: f64,
) -> Vec<(DVec3, f64)> {
    let output = BallsInOutput::new(protection, mesh);
    let edges = &output.edges;
    let mut bad_vertices: Vec<DVec3> = Vec::new();
    for e in 0..edges.len() as u32 {
        if edges.uses(e).len() != 2 {
            bad_vertices.extend(edges.edge(e).map(|v| mesh.positions[v as usize]));
        }
    }
    let mut shrink: HashSet<u32> = HashSet::new();
    for chain in &protection.chains {
        for (_, [a, b]) in chain.links() {
            if !output.linked(a, b) {
                shrink.extend([a, b]);
            }
        }
    }
    for (i, ball) in protection.balls.iter().enumerate() {
        let reach = 2.0 * ball.radius;
        if bad_vertices
            .iter()
            .any(|p| p.distance(ball.center) <= reach)
        {
            shrink.insert(i as u32);
        }
    }
    let mut caps: Vec<(DVec3, f64)> = shrink
        .into_iter()
        .map(|b| protection.balls[b as usize])
        .filter(|b| 0.5 * b.radius >= min_radius)
        .map(|b| (b.center, 0.5 * b.radius))
        .collect();
    caps.sort_by(|a, b| a.1.total_cmp(&b.1));
    caps
}

/// Where the balls ended up in an output mesh: the vertex at each ball's center (bitwise),
/// and whether two balls are joined by an edge.
struct BallsInOutput<'a> {
    protection: &'a Protection,
    index: HashMap<[u64; 3], u32>,
    /// Sorted by (smaller, larger) vertex: a link is a binary search.
    edges: mesh::EdgeTable,
}

impl<'a> BallsInOutput<'a> {
    fn new(protection: &'a Protection, mesh: &TriMesh) -> Self {
        let index = mesh
            .positions
            .iter()
            .enumerate()
            .map(|(i, &p)| (bits(p), i as u32))
            .collect();
        BallsInOutput {
            protection,
            index,
            edges: mesh::EdgeTable::new(mesh.num_vertices(), &mesh.triangles),
        }
    }

    /// The output vertex at ball `b`'s center, if there is one.
    fn vertex_of(&self, b: u32) -> Option<u32> {
        let center = self.protection.balls[b as usize].center;
        self.index.get(&bits(center)).copied()
    }

    /// Whether balls `a` and `b` are joined by an output edge.
    fn linked(&self, a: u32, b: u32) -> bool {
        match (self.vertex_of(a), self.vertex_of(b)) {
            (Some(x), Some(y)) => self
                .edges
                .edges()
                .binary_search(&[x.min(y), x.max(y)])
                .is_ok(),
            _ => false,
        }
    }
}

/// A point's coordinates as bits, for exact lookups.
fn bits(p: DVec3) -> [u64; 3] {
    [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
}
