//! Sharp features of a triangle mesh: crease edges chained into curves, and corners.
//!
//! An edge is a *feature edge* when the normals of its two faces differ by the feature angle or
//! more (CGAL's `detect_features` convention: 0° is flat, 180° a knife edge; "or more" within
//! [`ANGLE_TOLERANCE_DEG`], see [`cos_limit`]), when it
//! is used by one face only (a boundary, if asked for) or by three or more (sheets meeting
//! along a seam). Feature edges are chained into [`FeatureCurve`]s between *corners*: a corner
//! is a vertex where the number of feature edges is not two (a curve's end, or a junction of
//! three or more curves), or where a curve turns by the feature angle or more. Closed chains
//! without a corner stay closed curves.

use glam::DVec3;

use crate::{EdgeTable, TriMesh};

/// One feature curve: a polyline of points on the input's sharp edges.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureCurve {
    /// The polyline's points, in order. An open curve runs from one corner to another (both
    /// ends are in [`Features::corners`]); a closed curve's last point joins its first and is
    /// not repeated.
    pub points: Vec<DVec3>,
    /// Whether the curve is a loop without corners.
    pub closed: bool,
}

impl FeatureCurve {
    /// Whether the curve is open and `p` is one of its ends (a corner it ends at).
    pub fn ends_at(&self, p: DVec3) -> bool {
        !self.closed && (self.points.first() == Some(&p) || self.points.last() == Some(&p))
    }

    /// Length of the polyline (the closing segment included for closed curves).
    pub fn length(&self) -> f64 {
        let open: f64 = self.points.windows(2).map(|w| (w[1] - w[0]).length()).sum();
        match (self.closed, self.points.first(), self.points.last()) {
            (true, Some(a), Some(b)) => open + (*a - *b).length(),
            _ => open,
        }
    }
}

/// The sharp features of a surface: curves and corners.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Features {
    /// Feature curves (polylines).
    pub curves: Vec<FeatureCurve>,
    /// Corner points: every open curve starts and ends at one.
    pub corners: Vec<DVec3>,
}

impl Features {
    /// Whether there is nothing to protect.
    pub fn is_empty(&self) -> bool {
        self.curves.is_empty() && self.corners.is_empty()
    }

    /// Total length of the curves.
    pub fn total_length(&self) -> f64 {
        self.curves.iter().map(FeatureCurve::length).sum()
    }

    /// Features given as polylines (e.g. read from a file): each polyline is a curve, closed
    /// when its first and last points coincide; the ends of open polylines, and points shared
    /// by several polylines' ends, are corners.
    pub fn from_polylines(polylines: Vec<Vec<DVec3>>) -> Self {
        let mut features = Features::default();
        for mut points in polylines {
            points.dedup();
            if points.len() < 2 {
                continue;
            }
            let closed = points.len() > 2 && points.first() == points.last();
            if closed {
                points.pop();
            } else {
                for end in [points[0], points[points.len() - 1]] {
                    if !features.corners.contains(&end) {
                        features.corners.push(end);
                    }
                }
            }
            features.curves.push(FeatureCurve { points, closed });
        }
        features
    }
}

/// How close to the feature angle an angle counts as reaching it, in degrees.
///
/// An edge of a hexagonal prism turns by exactly 60°, the default feature angle, and so does its
/// outline at every corner; computed from rounded coordinates (an STL's `f32`s) those angles
/// come out a few 1e-6° above or below 60°, and a strict comparison kept some of the six edges
/// and rounded the others. Angles within this tolerance below the feature angle count as
/// reaching it, so such edges are all features whatever the rounding; it is far below any angle
/// a user would tell apart from the one asked for.
pub const ANGLE_TOLERANCE_DEG: f64 = 0.01;

/// The cosine below which two unit vectors differ by the feature angle `angle_deg` or more
/// (within [`ANGLE_TOLERANCE_DEG`]): compare `a.dot(b) < cos_limit(angle)`.
pub fn cos_limit(angle_deg: f64) -> f64 {
    (angle_deg - ANGLE_TOLERANCE_DEG)
        .max(0.0)
        .to_radians()
        .cos()
}

/// What [`detect_features`] treats as a feature.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct FeatureOptions {
    /// Feature angle in degrees: edges whose face normals differ by this or more are creases,
    /// and curves turning by this or more at a vertex get a corner there (see [`cos_limit`]).
    pub angle_deg: f64,
    /// Whether boundary edges (one face) are features.
    pub boundary: bool,
}

impl Default for FeatureOptions {
    fn default() -> Self {
        FeatureOptions {
            angle_deg: 60.0,
            boundary: true,
        }
    }
}

/// The feature edges of `mesh` as vertex pairs (see the module doc).
pub fn feature_edges(mesh: &TriMesh, options: &FeatureOptions) -> Vec<[u32; 2]> {
    let table = EdgeTable::new(mesh.num_vertices(), &mesh.triangles);
    let normals = mesh.face_normals();
    let cos_limit = cos_limit(options.angle_deg);
    let mut out = Vec::new();
    for e in 0..table.len() as u32 {
        let uses = table.uses(e);
        let sharp = match uses.len() {
            1 => options.boundary,
            2 => {
                let (n0, n1) = (
                    normals[uses[0].face as usize],
                    normals[uses[1].face as usize],
                );
                // A zero-area face has no normal: it decides nothing.
                if n0 == DVec3::ZERO || n1 == DVec3::ZERO {
                    false
                } else if uses[0].forward == uses[1].forward {
                    // Inconsistently oriented neighbours: compare the unsigned planes.
                    n0.dot(n1).abs() < cos_limit
                } else {
                    n0.dot(n1) < cos_limit
                }
            }
            _ => true,
        };
        if sharp {
            out.push(table.edge(e));
        }
    }
    out
}

/// The feature curves and corners of `mesh` (see the module doc).
pub fn detect_features(mesh: &TriMesh, options: &FeatureOptions) -> Features {
    chain_edges(
        &mesh.positions,
        &feature_edges(mesh, options),
        options.angle_deg,
    )
}

/// Chains `edges` (vertex pairs over `positions`) into curves between corners; a vertex of
/// degree two whose edges turn by `angle_deg` or more is a corner too.
pub fn chain_edges(positions: &[DVec3], edges: &[[u32; 2]], angle_deg: f64) -> Features {
    let n = positions.len();
    let adjacency = edge_adjacency(n, edges);
    let cos_turn = cos_limit(angle_deg);
    let is_corner: Vec<bool> = (0..n)
        .map(|v| match adjacency[v].as_slice() {
            [] => false,
            [(a, _), (b, _)] => {
                let p = positions[v];
                let (d0, d1) = (
                    (p - positions[*a as usize]).normalize_or_zero(),
                    (positions[*b as usize] - p).normalize_or_zero(),
                );
                d0.dot(d1) < cos_turn
            }
            _ => true,
        })
        .collect();
    let mut used = vec![false; edges.len()];
    let mut features = Features::default();
    let walk = |start: u32, first: (u32, u32), used: &mut Vec<bool>| -> (Vec<u32>, bool) {
        let mut chain = vec![start];
        let (mut prev, (mut cur, mut edge)) = (start, first);
        loop {
            used[edge as usize] = true;
            if cur == start {
                return (chain, true);
            }
            chain.push(cur);
            if is_corner[cur as usize] {
                return (chain, false);
            }
            let next = adjacency[cur as usize]
                .iter()
                .copied()
                .find(|&(w, e)| !used[e as usize] && (w != prev || e != edge));
            match next {
                Some((w, e)) => {
                    (prev, cur, edge) = (cur, w, e);
                }
                None => return (chain, false),
            }
        }
    };
    for v in 0..n as u32 {
        if !is_corner[v as usize] {
            continue;
        }
        features.corners.push(positions[v as usize]);
        for &step in &adjacency[v as usize] {
            if used[step.1 as usize] {
                continue;
            }
            let (mut chain, back_home) = walk(v, step, &mut used);
            if back_home {
                // A loop through one corner: an open curve from the corner to itself.
                chain.push(v);
            }
            let points = chain.iter().map(|&i| positions[i as usize]).collect();
            features.curves.push(FeatureCurve {
                points,
                closed: false,
            });
        }
    }
    // What is left are loops through degree-two vertices only.
    for k in 0..edges.len() {
        if used[k] {
            continue;
        }
        let [a, b] = edges[k];
        let (chain, closed) = walk(a, (b, k as u32), &mut used);
        let points = chain.iter().map(|&i| positions[i as usize]).collect();
        features.curves.push(FeatureCurve { points, closed });
    }
    features
}

/// For each vertex, its neighbours along `edges` with the index of the edge.
pub(crate) fn edge_adjacency(n: usize, edges: &[[u32; 2]]) -> Vec<Vec<(u32, u32)>> {
    let mut adjacency: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
    for (k, &[a, b]) in edges.iter().enumerate() {
        adjacency[a as usize].push((b, k as u32));
        adjacency[b as usize].push((a, k as u32));
    }
    adjacency
}

/// Writes `features` in CGAL's polylines format: one line per curve, the number of points
/// then their coordinates (a closed curve repeats its first point at the end).
pub fn write_polylines(features: &Features, out: &mut dyn std::io::Write) -> std::io::Result<()> {
    for c in &features.curves {
        let mut pts = c.points.clone();
        if c.closed {
            pts.push(c.points[0]);
        }
        write!(out, "{}", pts.len())?;
        for p in pts {
            write!(out, " {} {} {}", p.x, p.y, p.z)?;
        }
        writeln!(out)?;
    }
    Ok(())
}

/// Parses CGAL's polylines format (see [`write_polylines`]); blank lines and lines starting
/// with `#` are skipped.
///
/// # Errors
/// A message naming the line when a count or a coordinate does not parse, or the count does
/// not match the coordinates.
pub fn parse_polylines(text: &str) -> Result<Vec<Vec<DVec3>>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut tokens = line.split_whitespace();
        let count: usize = tokens
            .next()
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| format!("line {}: expected the number of points first", i + 1))?;
        let values: Vec<f64> = tokens
            .map(|t| t.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("line {}: a coordinate is not a number", i + 1))?;
        if values.len() != 3 * count {
            return Err(format!(
                "line {}: {count} points need {} coordinates, found {}",
                i + 1,
                3 * count,
                values.len()
            ));
        }
        let points: Vec<DVec3> = values
            .chunks_exact(3)
            .map(|c| DVec3::new(c[0], c[1], c[2]))
            .collect();
        if points.iter().any(|p| !p.is_finite()) {
            return Err(format!("line {}: a coordinate is not finite", i + 1));
        }
        out.push(points);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube [0,1]^3.
    fn cube() -> TriMesh {
        TriMesh::cuboid(DVec3::ZERO, DVec3::ONE)
    }

    #[test]
    fn a_cube_has_twelve_crease_curves_and_eight_corners() {
        let f = detect_features(&cube(), &FeatureOptions::default());
        assert_eq!(f.corners.len(), 8);
        assert_eq!(f.curves.len(), 12);
        assert!(f.curves.iter().all(|c| !c.closed && c.points.len() == 2));
        // The face diagonals are flat: no curve is longer than an edge.
        assert!(f.curves.iter().all(|c| (c.length() - 1.0).abs() < 1e-12));
        // Above 90° nothing on a cube is sharp.
        let none = detect_features(
            &cube(),
            &FeatureOptions {
                angle_deg: 91.0,
                boundary: true,
            },
        );
        assert!(none.is_empty());
    }

    #[test]
    fn a_smooth_closed_crease_is_one_closed_curve() {
        // A cylinder cap rim: a ring of 16 quads (side) plus a fan (top), top rim sharp.
        let n = 16;
        let mut p = Vec::new();
        for k in 0..n {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            p.push(DVec3::new(a.cos(), a.sin(), 0.0));
            p.push(DVec3::new(a.cos(), a.sin(), 1.0));
        }
        p.push(DVec3::new(0.0, 0.0, 1.0));
        let c = (2 * n) as u32;
        let mut t = Vec::new();
        for k in 0..n as u32 {
            let (b0, t0, b1, t1) = (2 * k, 2 * k + 1, (2 * k + 2) % c, (2 * k + 3) % c);
            t.push([b0, b1, t1]);
            t.push([b0, t1, t0]);
            t.push([t0, t1, c]);
        }
        let mesh = TriMesh::new(p, t);
        let f = detect_features(
            &mesh,
            &FeatureOptions {
                angle_deg: 60.0,
                boundary: false,
            },
        );
        assert!(f.corners.is_empty(), "{:?}", f.corners);
        assert_eq!(f.curves.len(), 1);
        assert!(f.curves[0].closed);
        assert_eq!(f.curves[0].points.len(), n);
        // With the open bottom as a feature too: two loops.
        let both = detect_features(&mesh, &FeatureOptions::default());
        assert_eq!(both.curves.len(), 2);
    }

    /// A closed hexagonal prism (radius 1, height 0.8) turned by `turn` about a skew axis, its
    /// coordinates rounded to `f32` as an STL stores them.
    fn hexagonal_prism(turn: f64) -> TriMesh {
        let rotation = glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), turn);
        let mut p = Vec::new();
        for k in 0..6 {
            let a = std::f64::consts::TAU * k as f64 / 6.0;
            for z in [0.0, 0.8] {
                p.push(DVec3::new(a.cos(), a.sin(), z));
            }
        }
        p.push(DVec3::new(0.0, 0.0, 0.0));
        p.push(DVec3::new(0.0, 0.0, 0.8));
        let p = p
            .into_iter()
            .map(|q| (rotation * q).as_vec3().as_dvec3())
            .collect();
        let mut t = Vec::new();
        for k in 0..6u32 {
            let (b0, t0, b1, t1) = (2 * k, 2 * k + 1, (2 * k + 2) % 12, (2 * k + 3) % 12);
            t.extend([[b0, b1, t1], [b0, t1, t0], [t0, t1, 13], [b1, b0, 12]]);
        }
        TriMesh::new(p, t)
    }

    #[test]
    fn every_edge_of_a_hexagonal_prism_is_sharp_at_60_degrees() {
        // Its faces meet at exactly 60° and its outlines turn by exactly 60°: rounding put the
        // normals' angles a little above or below 60°, and a strict comparison found 2 of the
        // 6 side edges and 4 of the 12 corners on a hexagonal nut.
        for k in 0..24 {
            let f = detect_features(
                &hexagonal_prism(0.37 * k as f64),
                &FeatureOptions::default(),
            );
            assert_eq!((f.curves.len(), f.corners.len()), (18, 12), "turn {k}");
        }
        // Just above 60° only the rims (90°) are, two loops without corners.
        let above = FeatureOptions {
            angle_deg: 60.1,
            boundary: true,
        };
        let f = detect_features(&hexagonal_prism(1.0), &above);
        assert!(f.corners.is_empty(), "{:?}", f.corners);
        assert_eq!(f.curves.len(), 2);
        assert!(f.curves.iter().all(|c| c.closed && c.points.len() == 6));
    }

    #[test]
    fn polylines_round_trip_and_bad_lines_are_named() {
        let f = detect_features(&cube(), &FeatureOptions::default());
        let mut text = Vec::new();
        write_polylines(&f, &mut text).unwrap();
        let back =
            Features::from_polylines(parse_polylines(std::str::from_utf8(&text).unwrap()).unwrap());
        assert_eq!(back.curves.len(), 12);
        assert_eq!(back.corners.len(), 8);
        let err = parse_polylines("# c\n2 0 0 0 1 1\n").unwrap_err();
        assert!(err.contains("line 2"), "{err}");
    }
}
