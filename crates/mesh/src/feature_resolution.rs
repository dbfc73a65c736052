//! Detected features at the resolution of the output.
//!
//! Edge-by-edge detection ([`crate::detect_features`]) is exact on a clean CAD tessellation,
//! but on a scan it also finds noise: single edges turned sharp by the scanner's noise, in
//! specks, in spurs off the real creases and in little loops along them. Protected as they
//! are, each gets balls far smaller than the size bound (thin triangles, many vertices), and
//! noise that folds the scan through itself adds crossing curves of its own.
//!
//! [`at_resolution`] keeps what the output can resolve at a length `r` (the size bound):
//! - a connected set of feature curves whose extent is under `r` is dropped (noise specks,
//!   the tiny loops where noise folds a scan through itself);
//! - with the surface given, a branch (a path between junctions and ends) that is not sharp
//!   at scale `r` is dropped: along it, the mean normals of the surface's faces within `r` on
//!   its two sides must differ by at least half the feature angle (noise makes single edges
//!   sharp, but averages out over the disc; a crease does not);
//! - a spur, a branch from a junction to a loose end shorter than `r`, is dropped, again and
//!   again, so junctions that only held spurs become ordinary curve points;
//! - a branch shorter than `r` between two junctions is dropped where it closes a cycle
//!   shorter than `2 r` (the ladders and little loops of a band of sharp edges), longest
//!   first.
//!
//! What is kept is kept point for point, and its corners are found by the same rule as
//! before: the features move nowhere. A crease that the input's triangles cut across stays
//! the zigzag of input edges it is: I tried straightening such zigzags (Douglas–Peucker at
//! `r / 4`), joining the pieces of a broken band, and finding corners only where a turn holds
//! over an arc of `r`. That protected a scan's crease as one curve with a third of the
//! vertices, but moved it up to `r / 4` off the input's sharp edges (ten times farther from
//! them on average) and worsened the normals next to it, so it was left out.
//!
//! On a clean tessellation none of this changes anything unless the features themselves are
//! smaller than `r`; untouched features are returned exactly as given (the test meshes' and
//! the CAD parts' outputs are bit for bit the same).

use std::collections::HashMap;

use glam::DVec3;

use crate::features::{chain_edges, edge_adjacency};
use crate::{Features, TriMesh, UnionFind};

/// What [`at_resolution`] changed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ResolutionReport {
    /// The length `r` features were resolved at.
    pub resolution: f64,
    /// Connected feature sets dropped for being smaller than `r`.
    pub components_dropped: usize,
    /// Branches dropped for not being sharp at the resolution (with a surface given).
    pub unsharp_dropped: usize,
    /// Spurs (junction to loose end, shorter than `r`) dropped.
    pub spurs_dropped: usize,
    /// Branches between junctions dropped because they closed a cycle shorter than `2 r`.
    pub cycles_broken: usize,
    /// Corners the edge-by-edge rule had that the resolved features do not (zigzag turns,
    /// the junctions of dropped spurs, the ends of joined gaps, dropped sets' corners).
    pub corners_dropped: usize,
}

impl ResolutionReport {
    /// Whether anything was dropped.
    pub fn changed(&self) -> bool {
        self.components_dropped
            + self.unsharp_dropped
            + self.spurs_dropped
            + self.cycles_broken
            + self.corners_dropped
            > 0
    }
}

/// The feature graph: points welded bitwise (curves share their end corners exactly), and
/// the segments between consecutive curve points.
struct Graph {
    points: Vec<DVec3>,
    edges: Vec<[u32; 2]>,
    alive: Vec<bool>,
}

impl Graph {
    fn new(features: &Features) -> Self {
        let mut index: HashMap<[u64; 3], u32> = HashMap::new();
        let mut points = Vec::new();
        let mut id = |p: DVec3| -> u32 {
            *index
                .entry([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
                .or_insert_with(|| {
                    points.push(p);
                    (points.len() - 1) as u32
                })
        };
        let mut seen = std::collections::HashSet::new();
        let mut edges = Vec::new();
        for c in &features.curves {
            let ids: Vec<u32> = c.points.iter().map(|&p| id(p)).collect();
            let closing = (c.closed && ids.len() > 2).then(|| [ids[ids.len() - 1], ids[0]]);
            for [a, b] in ids.windows(2).map(|w| [w[0], w[1]]).chain(closing) {
                if a != b && seen.insert((a.min(b), a.max(b))) {
                    edges.push([a, b]);
                }
            }
        }
        let alive = vec![true; edges.len()];
        Graph {
            points,
            edges,
            alive,
        }
    }

    fn live_edges(&self) -> Vec<[u32; 2]> {
        (0..self.edges.len())
            .filter(|&k| self.alive[k])
            .map(|k| self.edges[k])
            .collect()
    }

    fn adjacency(&self) -> Vec<Vec<(u32, u32)>> {
        let mut adjacency = edge_adjacency(self.points.len(), &self.edges);
        for list in &mut adjacency {
            list.retain(|&(_, e)| self.alive[e as usize]);
        }
        adjacency
    }

    fn length(&self, e: u32) -> f64 {
        let [a, b] = self.edges[e as usize];
        (self.points[a as usize] - self.points[b as usize]).length()
    }
}

/// A maximal path through degree-two points: its edges, its two end points (equal for a
/// loop) and its length.
struct Branch {
    edges: Vec<u32>,
    ends: [u32; 2],
    length: f64,
}

/// The branches of the live graph, between points whose degree is not two.
fn branches(graph: &Graph, adjacency: &[Vec<(u32, u32)>]) -> Vec<Branch> {
    let mut used = vec![false; graph.edges.len()];
    let mut out = Vec::new();
    let walk = |start: u32, first: (u32, u32), used: &mut Vec<bool>| {
        let (mut cur, mut edge) = first;
        let mut edges = Vec::new();
        let mut length = 0.0;
        loop {
            used[edge as usize] = true;
            edges.push(edge);
            length += graph.length(edge);
            if cur == start || adjacency[cur as usize].len() != 2 {
                return Branch {
                    edges,
                    ends: [start, cur],
                    length,
                };
            }
            match adjacency[cur as usize]
                .iter()
                .find(|&&(_, e)| !used[e as usize])
            {
                Some(&(w, e)) => (cur, edge) = (w, e),
                None => {
                    return Branch {
                        edges,
                        ends: [start, cur],
                        length,
                    }
                }
            }
        }
    };
    for v in 0..graph.points.len() as u32 {
        if adjacency[v as usize].len() == 2 {
            continue;
        }
        for &step in &adjacency[v as usize] {
            if !used[step.1 as usize] {
                let b = walk(v, step, &mut used);
                out.push(b);
            }
        }
    }
    // Loops of degree-two points only.
    for v in 0..graph.points.len() as u32 {
        if let Some(&step) = adjacency[v as usize]
            .iter()
            .find(|&&(_, e)| !used[e as usize])
        {
            let b = walk(v, step, &mut used);
            out.push(b);
        }
    }
    out
}

/// Drops the connected sets of edges whose bounding box diagonal is under `r`.
fn drop_small_components(graph: &mut Graph, r: f64) -> usize {
    let mut sets = UnionFind::new(graph.points.len());
    for (k, &[a, b]) in graph.edges.iter().enumerate() {
        if graph.alive[k] {
            sets.union(a, b);
        }
    }
    let mut boxes: HashMap<u32, (DVec3, DVec3)> = HashMap::new();
    for (k, &[a, _]) in graph.edges.iter().enumerate() {
        if !graph.alive[k] {
            continue;
        }
        let root = sets.find(a);
        for p in graph.edges[k].map(|v| graph.points[v as usize]) {
            let b = boxes.entry(root).or_insert((p, p));
            *b = (b.0.min(p), b.1.max(p));
        }
    }
    let small: std::collections::HashSet<u32> = boxes
        .iter()
        .filter(|(_, (lo, hi))| (*hi - *lo).length() < r)
        .map(|(&root, _)| root)
        .collect();
    for k in 0..graph.edges.len() {
        if graph.alive[k] && small.contains(&sets.find(graph.edges[k][0])) {
            graph.alive[k] = false;
        }
    }
    small.len()
}

/// Drops spurs shorter than `max_len`, again and again until none is left.
fn drop_spurs(graph: &mut Graph, max_len: f64) -> usize {
    let mut dropped = 0;
    // Each round drops every current spur; a junction left with two branches merges them,
    // which may make a new, longer spur. The bound only guards against pathological graphs.
    for _ in 0..256 {
        let adjacency = graph.adjacency();
        let degree = |v: u32| adjacency[v as usize].len();
        let spurs: Vec<Branch> = branches(graph, &adjacency)
            .into_iter()
            .filter(|b| {
                let (d0, d1) = (degree(b.ends[0]), degree(b.ends[1]));
                b.length < max_len && d0.min(d1) == 1 && d0.max(d1) >= 3
            })
            .collect();
        if spurs.is_empty() {
            break;
        }
        for b in &spurs {
            for &e in &b.edges {
                graph.alive[e as usize] = false;
            }
        }
        dropped += spurs.len();
    }
    dropped
}

/// Face centroids, area-weighted normals (length = area) and a grid of cell `cell` over
/// the centroids, for the side normals of [`drop_unsharp_branches`].
struct FaceGrid {
    centroids: Vec<DVec3>,
    weighted_normals: Vec<DVec3>,
    cell: f64,
    cells: HashMap<[i64; 3], Vec<u32>>,
}

impl FaceGrid {
    fn new(mesh: &TriMesh, cell: f64) -> Self {
        let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
        let mut centroids = Vec::with_capacity(mesh.triangles.len());
        let mut weighted_normals = Vec::with_capacity(mesh.triangles.len());
        for (f, t) in mesh.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
            let centroid = (a + b + c) / 3.0;
            centroids.push(centroid);
            weighted_normals.push(0.5 * (b - a).cross(c - a));
            cells
                .entry((centroid / cell).floor().as_i64vec3().to_array())
                .or_default()
                .push(f as u32);
        }
        FaceGrid {
            centroids,
            weighted_normals,
            cell,
            cells,
        }
    }

    /// The faces whose centroid is within `radius` (at most the cell) of `p`.
    fn near(&self, p: DVec3, radius: f64) -> impl Iterator<Item = u32> + '_ {
        let [x, y, z] = (p / self.cell).floor().as_i64vec3().to_array();
        (-1..=1)
            .flat_map(move |dx| {
                (-1..=1).flat_map(move |dy| (-1..=1).map(move |dz| [x + dx, y + dy, z + dz]))
            })
            .filter_map(|k| self.cells.get(&k))
            .flatten()
            .copied()
            .filter(move |&f| (self.centroids[f as usize] - p).length() <= radius)
    }

    /// The angle in degrees between the mean normals of the faces within `radius` of `p`
    /// on either side of the plane through `p` spanned by the curve direction `t` and the
    /// faces' mean normal; `None` where one side has no face (a boundary) or the plane is
    /// undefined.
    fn side_angle(&self, p: DVec3, t: DVec3, radius: f64) -> Option<f64> {
        let near: Vec<u32> = self.near(p, radius).collect();
        let mean: DVec3 = near
            .iter()
            .map(|&f| self.weighted_normals[f as usize])
            .sum();
        let split = t.cross(mean).normalize_or_zero();
        if split == DVec3::ZERO {
            return None;
        }
        let (mut plus, mut minus) = (DVec3::ZERO, DVec3::ZERO);
        for &f in &near {
            if (self.centroids[f as usize] - p).dot(split) >= 0.0 {
                plus += self.weighted_normals[f as usize];
            } else {
                minus += self.weighted_normals[f as usize];
            }
        }
        if plus == DVec3::ZERO || minus == DVec3::ZERO {
            return None;
        }
        Some(plus.angle_between(minus).to_degrees())
    }
}

/// Drops the branches that are not sharp at scale `r`: along each, every `r / 2`, the mean
/// normals of `mesh`'s faces within `r` on the two sides of the curve are compared, and a
/// branch whose median angle is under half the feature angle goes. Noise makes single edges
/// sharp, but its normals average out over a disc of the output's size; a crease's do not.
/// Samples with faces on one side only (boundaries) count as sharp.
fn drop_unsharp_branches(graph: &mut Graph, mesh: &TriMesh, r: f64, angle_deg: f64) -> usize {
    let faces = FaceGrid::new(mesh, r);
    let adjacency = graph.adjacency();
    let mut dropped = 0;
    for b in branches(graph, &adjacency) {
        let path = branch_points(graph, &b);
        let mut angles: Vec<f64> = samples_along(&path, r / 2.0)
            .into_iter()
            .map(|(p, t)| faces.side_angle(p, t, r).unwrap_or(180.0))
            .collect();
        angles.sort_by(f64::total_cmp);
        if angles.is_empty() || angles[angles.len() / 2] >= angle_deg / 2.0 {
            continue;
        }
        for &e in &b.edges {
            graph.alive[e as usize] = false;
        }
        dropped += 1;
    }
    dropped
}

/// The points of a branch in order, from `ends[0]`.
fn branch_points(graph: &Graph, b: &Branch) -> Vec<DVec3> {
    let mut out = vec![graph.points[b.ends[0] as usize]];
    let mut cur = b.ends[0];
    for &e in &b.edges {
        let [x, y] = graph.edges[e as usize];
        cur = if x == cur { y } else { x };
        out.push(graph.points[cur as usize]);
    }
    out
}

/// Points every `step` of arc along `path` (at least its middle one), each with the path's
/// direction there over an arc of `step` either side.
fn samples_along(path: &[DVec3], step: f64) -> Vec<(DVec3, DVec3)> {
    let mut arc = vec![0.0];
    for w in path.windows(2) {
        arc.push(arc[arc.len() - 1] + (w[1] - w[0]).length());
    }
    let total = arc[arc.len() - 1];
    let at = |s: f64| -> DVec3 {
        let s = s.clamp(0.0, total);
        let i = arc.partition_point(|&a| a < s).clamp(1, path.len() - 1);
        let span = arc[i] - arc[i - 1];
        let t = if span > 0.0 {
            (s - arc[i - 1]) / span
        } else {
            0.0
        };
        path[i - 1].lerp(path[i], t)
    };
    let n = (total / step).floor() as usize;
    let first = 0.5 * (total - n as f64 * step);
    (0..=n)
        .map(|k| first + k as f64 * step)
        .filter_map(|s| {
            let t = (at(s + step) - at(s - step)).normalize_or_zero();
            (t != DVec3::ZERO).then_some((at(s), t))
        })
        .collect()
}

/// Drops the branches shorter than `max_len` between two junctions that close a cycle
/// shorter than `2 max_len` (the ladders and little loops of a jagged crease band), longest
/// first.
fn break_small_cycles(graph: &mut Graph, max_len: f64) -> usize {
    let adjacency = graph.adjacency();
    let mut candidates: Vec<Branch> = branches(graph, &adjacency)
        .into_iter()
        .filter(|b| {
            b.length < max_len
                && b.ends[0] != b.ends[1]
                && b.ends.iter().all(|&v| adjacency[v as usize].len() >= 3)
        })
        .collect();
    candidates.sort_by(|a, b| b.length.total_cmp(&a.length));
    let mut dropped = 0;
    for b in candidates {
        for &e in &b.edges {
            graph.alive[e as usize] = false;
        }
        let budget = 2.0 * max_len - b.length;
        if path_shorter_than(graph, &adjacency, b.ends[0], b.ends[1], budget) {
            dropped += 1;
        } else {
            for &e in &b.edges {
                graph.alive[e as usize] = true;
            }
        }
    }
    dropped
}

/// Whether the live graph has a path from `a` to `b` shorter than `limit` (Dijkstra,
/// stopped at `limit`); `adjacency` may hold edges dropped since it was built, which are
/// skipped.
fn path_shorter_than(
    graph: &Graph,
    adjacency: &[Vec<(u32, u32)>],
    a: u32,
    b: u32,
    limit: f64,
) -> bool {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let mut best: HashMap<u32, f64> = HashMap::from([(a, 0.0)]);
    // Distances are non-negative, so their bits order as the values do.
    let mut heap = BinaryHeap::from([Reverse((0u64, a))]);
    while let Some(Reverse((bits, v))) = heap.pop() {
        let d = f64::from_bits(bits);
        if v == b {
            return true;
        }
        if d > best[&v] {
            continue;
        }
        for &(w, e) in adjacency[v as usize]
            .iter()
            .filter(|&&(_, e)| graph.alive[e as usize])
        {
            let dw = d + graph.length(e);
            if dw < limit && best.get(&w).is_none_or(|&old| dw < old) {
                best.insert(w, dw);
                heap.push(Reverse((dw.to_bits(), w)));
            }
        }
    }
    false
}

/// `features` as the output can resolve them at length `resolution` (see the module doc);
/// `angle_deg` is the feature angle corners were detected with, `surface` the mesh they were
/// detected on (for the sharpness test; `None` skips it). A resolution of 0 (or not finite)
/// returns the features unchanged.
pub fn at_resolution(
    features: &Features,
    resolution: f64,
    angle_deg: f64,
    surface: Option<&TriMesh>,
) -> (Features, ResolutionReport) {
    let mut report = ResolutionReport {
        resolution,
        ..Default::default()
    };
    if !(resolution > 0.0 && resolution.is_finite()) || features.curves.is_empty() {
        return (features.clone(), report);
    }
    let mut graph = Graph::new(features);
    report.components_dropped = drop_small_components(&mut graph, resolution);
    if let Some(mesh) = surface {
        report.unsharp_dropped = drop_unsharp_branches(&mut graph, mesh, resolution, angle_deg);
        report.components_dropped += drop_small_components(&mut graph, resolution);
    }
    report.spurs_dropped = drop_spurs(&mut graph, resolution);
    report.cycles_broken = break_small_cycles(&mut graph, resolution);
    report.spurs_dropped += drop_spurs(&mut graph, resolution);
    let mut out = chain_edges(&graph.points, &graph.live_edges(), angle_deg);
    // Corners without a curve (given on their own) stay.
    let all_points: std::collections::HashSet<[u64; 3]> = graph
        .points
        .iter()
        .map(|p| p.to_array().map(f64::to_bits))
        .collect();
    for &c in &features.corners {
        if !all_points.contains(&c.to_array().map(f64::to_bits)) && !out.corners.contains(&c) {
            out.corners.push(c);
        }
    }
    report.corners_dropped = features.corners.len().saturating_sub(out.corners.len());
    let untouched = report.components_dropped
        + report.unsharp_dropped
        + report.spurs_dropped
        + report.cycles_broken
        == 0
        && out.curves.len() == features.curves.len()
        && out.corners.len() == features.corners.len()
        && out.corners.iter().all(|c| features.corners.contains(c));
    if untouched {
        // The same curves, perhaps chained from other ends: the caller's, as they were.
        return (features.clone(), report);
    }
    (out, report)
}
