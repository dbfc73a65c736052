//! Repairs that keep the surface where it is well defined.
//!
//! Real meshes carry defects that do not change the surface they describe: a
//! zero-area "cap" (three distinct, collinear corners) left by a CAD tessellator,
//! or a shell whose faces point every which way. Deleting a cap opens a closed
//! mesh; flipping its longest edge removes it and keeps the mesh closed. A shell
//! that can be oriented is oriented consistently, then outward (cavities, the
//! shells inside an odd number of others, inward), so the inside is defined.

use std::collections::HashSet;

use glam::DVec3;

use crate::edges::{EdgeTable, NONE};
use crate::TriMesh;

/// What [`repair`] did ([`flip_zero_area_faces`], then [`orient_shells`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RepairReport {
    /// Zero-area faces removed by flipping their longest edge (caps).
    pub caps_flipped: usize,
    /// Zero-area faces left because no flip could remove them (a boundary or
    /// non-manifold longest edge, or a flip that would duplicate an edge).
    pub zero_area_left: usize,
    /// Faces whose orientation was reversed to agree with their shell.
    pub faces_reoriented: usize,
    /// Shells (edge-connected face sets) found.
    pub shells: usize,
    /// Shells that cannot be oriented consistently (a Möbius-like band, or
    /// faces meeting along a non-manifold edge in a twisted way).
    pub non_orientable_shells: usize,
    /// Closed shells turned inside out so that they point outward (or inward,
    /// for cavities).
    pub shells_inverted: usize,
}

/// Flips zero-area caps away, then orients every shell (see the module docs).
pub fn repair(mesh: &mut TriMesh) -> RepairReport {
    let (caps_flipped, zero_area_left) = flip_zero_area_faces(mesh);
    RepairReport {
        caps_flipped,
        zero_area_left,
        ..orient_shells(mesh)
    }
}

fn positions_of(positions: &[DVec3], t: [u32; 3]) -> [DVec3; 3] {
    t.map(|i| positions[i as usize])
}

/// Zero area, with three distinct corners: a cap or a needle whose
/// corners are collinear. (A repeated index is a collapsed edge, removed with
/// the other degenerate faces.)
///
/// Up to `sin_tolerance`: the sine of the triangle's smallest angle is at most it (0: exactly
/// zero area in f64).
fn is_cap_within(positions: &[DVec3], t: [u32; 3], sin_tolerance: f64) -> bool {
    let [a, b, c] = positions_of(positions, t);
    if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
        return false;
    }
    let cross = (b - a).cross(c - a).length();
    if sin_tolerance == 0.0 {
        return cross == 0.0;
    }
    // |cross| is the product of two sides and the sine between them; the smallest angle is
    // opposite the shortest side, between the two longest.
    let mut sides = [(b - a).length(), (c - b).length(), (a - c).length()];
    sides.sort_by(f64::total_cmp);
    cross <= sin_tolerance * sides[1] * sides[2]
}

fn edge_key(a: u32, b: u32) -> [u32; 2] {
    [a.min(b), a.max(b)]
}

/// Whether the table (sorted by endpoints) has the edge `key`.
fn has_edge(table: &EdgeTable, key: [u32; 2]) -> bool {
    table.edges().binary_search(&key).is_ok()
}

/// Removes zero-area faces with distinct corners by flipping their longest
/// edge, so that a closed mesh stays closed: the cap `a b c` with `c` on `ab`
/// and its neighbour `b a d` become `c a d` and `b c d`. A flip that makes
/// another zero-area face is followed by a flip of that one in the next pass,
/// a bounded number of passes.
///
/// Returns (caps flipped, zero-area faces that could not be flipped).
pub fn flip_zero_area_faces(mesh: &mut TriMesh) -> (usize, usize) {
    flip_caps(mesh, 0.0)
}

/// [`flip_zero_area_faces`] for the faces whose smallest angle has a sine of at most
/// `sin_tolerance` (0: exactly zero area): caps whose middle corner lies a rounding error off
/// the long edge, which a flip replaces by the two triangles of the neighbour it splits.
pub fn flip_caps(mesh: &mut TriMesh, sin_tolerance: f64) -> (usize, usize) {
    let is_cap = |positions: &[DVec3], t: [u32; 3]| is_cap_within(positions, t, sin_tolerance);
    let positions = &mesh.positions;
    let triangles = &mut mesh.triangles;
    let mut flipped = 0;
    for _ in 0..8 {
        let caps: Vec<usize> = (0..triangles.len())
            .filter(|&f| is_cap(positions, triangles[f]))
            .collect();
        if caps.is_empty() {
            break;
        }
        // One table per pass; faces and edges a flip of this pass touched are
        // left for the next pass, so the table never answers for a stale face.
        let table = EdgeTable::new(positions.len(), triangles);
        let mut touched: HashSet<usize> = HashSet::new();
        let mut created: HashSet<[u32; 2]> = HashSet::new();
        let before = flipped;
        for f in caps {
            if touched.contains(&f) {
                continue;
            }
            let t = triangles[f];
            let p = positions_of(positions, t);
            // Rotate so that a→b is the longest edge and c the middle corner.
            let len = |k: usize| (p[(k + 1) % 3] - p[k]).length_squared();
            let k = (0..3)
                .max_by(|&i, &j| len(i).total_cmp(&len(j)))
                .unwrap_or(0);
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let e = table.face_edges(f)[k];
            if e == NONE || table.uses(e).len() != 2 {
                continue; // a boundary or non-manifold longest edge
            }
            let [g0, g1] = table.two_faces(e);
            let g = if g0 as usize == f { g1 } else { g0 } as usize;
            if touched.contains(&g) {
                continue;
            }
            let n = triangles[g];
            // The neighbour must traverse b→a (consistent orientation).
            let Some(m) = (0..3).find(|&m| n[m] == b && n[(m + 1) % 3] == a) else {
                continue;
            };
            let d = n[(m + 2) % 3];
            let cd = edge_key(c, d);
            if d == c || has_edge(&table, cd) || created.contains(&cd) {
                continue; // the flip would duplicate an edge
            }
            triangles[f] = [c, a, d];
            triangles[g] = [b, c, d];
            touched.extend([f, g]);
            created.insert(cd);
            flipped += 1;
        }
        if flipped == before {
            break;
        }
    }
    let left = triangles.iter().filter(|&&t| is_cap(positions, t)).count();
    (flipped, left)
}

/// Orients every shell consistently and closed ones outward; see the module
/// docs. Faces meet "consistently" across a manifold edge when they traverse it
/// in opposite directions; non-manifold edges do not propagate orientation.
/// Fills the orientation fields of the report (the cap fields stay 0).
pub fn orient_shells(mesh: &mut TriMesh) -> RepairReport {
    let positions = &mesh.positions;
    let triangles = &mut mesh.triangles;
    let mut report = RepairReport::default();
    let edges = EdgeTable::new(positions.len(), triangles);
    let nf = triangles.len();
    // flip[f]: whether face f must be reversed; shell[f]: its shell.
    let mut flip = vec![false; nf];
    let mut shell = vec![u32::MAX; nf];
    let mut shells: Vec<Vec<u32>> = Vec::new();
    let mut closed: Vec<bool> = Vec::new();
    let directed = |t: [u32; 3], u: u32, v: u32| (0..3).any(|k| t[k] == u && t[(k + 1) % 3] == v);
    for seed in 0..nf {
        if shell[seed] != u32::MAX {
            continue;
        }
        let id = shells.len() as u32;
        let mut members = vec![seed as u32];
        let mut is_closed = true;
        let mut orientable = true;
        shell[seed] = id;
        let mut i = 0;
        while i < members.len() {
            let f = members[i] as usize;
            i += 1;
            let t = triangles[f];
            for k in 0..3 {
                let (u, v) = (t[k], t[(k + 1) % 3]);
                let e = edges.face_edges(f)[k];
                if e == NONE || edges.uses(e).len() != 2 {
                    // A boundary edge opens the shell; a non-manifold one leaves
                    // its inside undefined: neither gets the volume rule.
                    is_closed = false;
                    continue;
                }
                let [g0, g1] = edges.two_faces(e);
                let g = if g0 as usize == f { g1 } else { g0 } as usize;
                // After its own flip, f traverses u→v (or v→u); g must go the other way.
                let g_same_dir = directed(triangles[g], u, v);
                // f ends up traversing u→v unless flipped; g must end up opposite.
                let want_flip = g_same_dir ^ flip[f];
                if shell[g] == u32::MAX {
                    shell[g] = id;
                    flip[g] = want_flip;
                    members.push(g as u32);
                } else if flip[g] != want_flip {
                    orientable = false;
                }
            }
        }
        if !orientable {
            // Keep the file's orientation for a shell that has none of its own.
            for &f in &members {
                flip[f as usize] = false;
            }
            report.non_orientable_shells += 1;
        } else {
            // The majority of the file's faces keeps its orientation.
            let reversed = members.iter().filter(|&&f| flip[f as usize]).count();
            if 2 * reversed > members.len() {
                for &f in &members {
                    flip[f as usize] = !flip[f as usize];
                }
            }
        }
        closed.push(is_closed && orientable);
        shells.push(members);
    }
    for f in 0..nf {
        if flip[f] {
            let t = triangles[f];
            triangles[f] = [t[0], t[2], t[1]];
            report.faces_reoriented += 1;
        }
    }
    report.shells = shells.len();
    report.shells_inverted = point_closed_shells_outward(positions, triangles, &shells, &closed);
    report
}

/// Signed volume of a shell, about its first vertex (for accuracy far from the origin).
fn shell_volume(positions: &[DVec3], triangles: &[[u32; 3]], members: &[u32]) -> f64 {
    let Some(&f0) = members.first() else {
        return 0.0;
    };
    let o = positions[triangles[f0 as usize][0] as usize];
    members
        .iter()
        .map(|&f| {
            let [a, b, c] = positions_of(positions, triangles[f as usize]).map(|p| p - o);
            a.dot(b.cross(c))
        })
        .sum::<f64>()
        / 6.0
}

/// The winding number of a closed shell at `q` (exact solid-angle sum).
fn shell_winding(positions: &[DVec3], triangles: &[[u32; 3]], members: &[u32], q: DVec3) -> f64 {
    members
        .iter()
        .map(|&f| {
            let [a, b, c] = positions_of(positions, triangles[f as usize]);
            crate::winding::triangle_winding(q, a, b, c)
        })
        .sum()
}

/// Largest number of closed shells for which nesting is computed (each pair
/// costs one winding-number sum); beyond it every closed shell points outward.
const NESTING_LIMIT: usize = 64;

/// Turns closed shells so that their signed volume is positive, or negative
/// for shells nested inside an odd number of others (cavities). Returns how
/// many shells were inverted.
fn point_closed_shells_outward(
    positions: &[DVec3],
    triangles: &mut [[u32; 3]],
    shells: &[Vec<u32>],
    closed: &[bool],
) -> usize {
    let closed_ids: Vec<usize> = (0..shells.len()).filter(|&s| closed[s]).collect();
    // First every closed shell outward, so that winding numbers are +1 inside.
    let mut inverted = vec![false; shells.len()];
    for &s in &closed_ids {
        if shell_volume(positions, triangles, &shells[s]) < 0.0 {
            invert(triangles, &shells[s]);
            inverted[s] = true;
        }
    }
    if closed_ids.len() > 1 && closed_ids.len() <= NESTING_LIMIT {
        let depth: Vec<usize> = closed_ids
            .iter()
            .map(|&s| {
                let samples = shell_samples(positions, triangles, &shells[s]);
                // Nested only when every sample is inside: shells that
                // intersect or touch the other one are not cavities of it.
                closed_ids
                    .iter()
                    .filter(|&&o| o != s)
                    .filter(|&&o| {
                        samples
                            .iter()
                            .all(|&q| shell_winding(positions, triangles, &shells[o], q) > 0.5)
                    })
                    .count()
            })
            .collect();
        for (k, &s) in closed_ids.iter().enumerate() {
            if depth[k] % 2 == 1 {
                invert(triangles, &shells[s]);
                inverted[s] = !inverted[s];
            }
        }
    }
    inverted.iter().filter(|&&x| x).count()
}

/// Points on a shell to test its nesting with: the centroid of its largest
/// face and up to 16 of its vertices spread over its faces.
fn shell_samples(positions: &[DVec3], triangles: &[[u32; 3]], members: &[u32]) -> Vec<DVec3> {
    let area = |f: u32| {
        let [a, b, c] = positions_of(positions, triangles[f as usize]);
        (b - a).cross(c - a).length()
    };
    let Some(f) = members
        .iter()
        .copied()
        .max_by(|&x, &y| area(x).total_cmp(&area(y)))
    else {
        return Vec::new();
    };
    let [a, b, c] = positions_of(positions, triangles[f as usize]);
    let mut samples = vec![(a + b + c) / 3.0];
    let stride = members.len().div_ceil(16).max(1);
    samples.extend(
        members
            .iter()
            .step_by(stride)
            .map(|&g| positions[triangles[g as usize][0] as usize]),
    );
    samples
}

fn invert(triangles: &mut [[u32; 3]], members: &[u32]) {
    for &f in members {
        let t = triangles[f as usize];
        triangles[f as usize] = [t[0], t[2], t[1]];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// An axis-aligned cube of side `s` at `o`, outward.
    fn cube(o: DVec3, s: f64) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let m = TriMesh::cuboid(o, o + DVec3::splat(s));
        (m.positions, m.triangles)
    }

    fn orient(p: &[DVec3], t: &mut Vec<[u32; 3]>) -> RepairReport {
        let mut m = TriMesh::new(p.to_vec(), std::mem::take(t));
        let r = orient_shells(&mut m);
        *t = m.triangles;
        r
    }

    fn volume(p: &[DVec3], t: &[[u32; 3]]) -> f64 {
        t.iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| p[i as usize]);
                a.dot(b.cross(c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// Every edge has two faces traversing it in opposite directions.
    fn closed_and_consistent(t: &[[u32; 3]]) -> bool {
        let mut dir: HashMap<(u32, u32), i32> = HashMap::new();
        for f in t {
            for k in 0..3 {
                *dir.entry((f[k], f[(k + 1) % 3])).or_default() += 1;
            }
        }
        dir.iter()
            .all(|(&(u, v), &n)| n == 1 && dir.get(&(v, u)) == Some(&1))
    }

    #[test]
    fn a_cap_is_flipped_away_and_the_mesh_stays_closed() {
        let (mut p, t) = cube(DVec3::ZERO, 1.0);
        // Split face [0, 2, 3] at the midpoint m of its edge 0→2 (x = 0 side):
        // [0, m, 3] and [m, 2, 3]; the cap [0, 2, m] closes the T-junction
        // against the other face on edge 0–2, [0, 4, 6, 2]'s triangle [0, 6, 2].
        let m = p.len() as u32;
        p.push(0.5 * (p[0] + p[2]));
        let mut t: Vec<[u32; 3]> = t.into_iter().filter(|f| *f != [0, 2, 3]).collect();
        t.extend([[0, m, 3], [m, 2, 3], [0, 2, m]]);
        assert!(closed_and_consistent(&t));
        let v0 = volume(&p, &t);
        let mut m = TriMesh::new(p.clone(), t);
        let (flipped, left) = flip_zero_area_faces(&mut m);
        let t = m.triangles;
        assert_eq!((flipped, left), (1, 0));
        assert!(closed_and_consistent(&t), "{t:?}");
        assert!(t.iter().all(|&f| !is_cap_within(&p, f, 0.0)));
        assert!((volume(&p, &t) - v0).abs() < 1e-15);
    }

    #[test]
    fn a_cap_a_rounding_error_off_its_long_edge_is_flipped_within_a_tolerance() {
        let (mut p, t) = cube(DVec3::ZERO, 1.0);
        // As above, with the middle corner 1e-18 off the edge (a sealed cube's cap).
        let m = p.len() as u32;
        p.push(0.5 * (p[0] + p[2]) + DVec3::new(1e-18, 0.0, 0.0));
        let mut t: Vec<[u32; 3]> = t.into_iter().filter(|f| *f != [0, 2, 3]).collect();
        t.extend([[0, m, 3], [m, 2, 3], [0, 2, m]]);
        let mut exact = TriMesh::new(p.clone(), t.clone());
        assert_eq!(flip_zero_area_faces(&mut exact), (0, 0));
        let mut m = TriMesh::new(p.clone(), t);
        assert_eq!(flip_caps(&mut m, 1e-6), (1, 0));
        assert!(closed_and_consistent(&m.triangles), "{:?}", m.triangles);
        assert!(m.triangles.iter().all(|&f| !is_cap_within(&p, f, 1e-6)));
    }

    #[test]
    fn flipped_faces_are_reoriented_and_the_shell_points_outward() {
        let (p, mut t) = cube(DVec3::new(3.0, -2.0, 1.0), 2.0);
        for f in [1, 4, 5, 9] {
            t[f] = [t[f][0], t[f][2], t[f][1]];
        }
        let r = orient(&p, &mut t);
        assert!(closed_and_consistent(&t));
        assert!(volume(&p, &t) > 0.0);
        assert_eq!(r.faces_reoriented, 4);
        assert_eq!(
            (r.shells, r.non_orientable_shells, r.shells_inverted),
            (1, 0, 0)
        );

        // The whole cube inside out: the majority rule keeps it, the volume rule inverts it.
        let (p, mut t) = cube(DVec3::ZERO, 1.0);
        for f in &mut t {
            *f = [f[0], f[2], f[1]];
        }
        let r = orient(&p, &mut t);
        assert!(volume(&p, &t) > 0.0);
        assert_eq!(r.shells_inverted, 1);
    }

    #[test]
    fn overlapping_shells_both_point_outward() {
        let (mut p, mut t) = cube(DVec3::ZERO, 2.0);
        let (q, u) = cube(DVec3::ONE, 2.0);
        let off = p.len() as u32;
        p.extend(q);
        t.extend(u.iter().map(|f| f.map(|i| i + off)));
        let r = orient(&p, &mut t);
        assert_eq!(r.shells_inverted, 0);
        assert!(volume(&p, &t[..12]) > 0.0 && volume(&p, &t[12..]) > 0.0);
    }

    #[test]
    fn a_cavity_points_inward() {
        let (mut p, mut t) = cube(DVec3::ZERO, 3.0);
        let (q, u) = cube(DVec3::ONE, 1.0);
        let off = p.len() as u32;
        p.extend(q);
        t.extend(u.iter().map(|f| f.map(|i| i + off)));
        let r = orient(&p, &mut t);
        assert_eq!(r.shells, 2);
        assert_eq!(r.shells_inverted, 1);
        assert!(volume(&p, &t[..12]) > 0.0);
        assert!(volume(&p, &t[12..]) < 0.0, "the inner cube bounds a cavity");
    }

    #[test]
    fn an_open_shell_keeps_the_majority_orientation() {
        let (p, t) = cube(DVec3::ZERO, 1.0);
        let mut open: Vec<[u32; 3]> = t[..10].to_vec(); // one side missing
        open[3] = [open[3][0], open[3][2], open[3][1]];
        let r = orient(&p, &mut open);
        assert_eq!(r.faces_reoriented, 1);
        assert_eq!(open[..], t[..10]);
    }

    #[test]
    fn a_moebius_band_is_reported_and_left_alone() {
        // A strip of 2k triangles around a circle, its ends glued with a half twist.
        let k = 12u32;
        let mut p = Vec::new();
        for i in 0..k {
            let a = std::f64::consts::TAU * i as f64 / k as f64;
            let tw = a / 2.0;
            let c = DVec3::new(a.cos(), a.sin(), 0.0);
            let w = 0.3 * (tw.cos() * c + tw.sin() * DVec3::Z);
            p.push(c - w);
            p.push(c + w);
        }
        let mut t = Vec::new();
        for i in 0..k {
            let (a, b) = (2 * i, 2 * i + 1);
            let (c, d) = if i + 1 < k {
                (2 * i + 2, 2 * i + 3)
            } else {
                (1, 0)
            };
            t.push([a, c, b]);
            t.push([b, c, d]);
        }
        let before = t.clone();
        let r = orient(&p, &mut t);
        assert_eq!(r.non_orientable_shells, 1);
        assert_eq!(t, before);
    }
}
