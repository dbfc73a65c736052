//! Geometry of the crease search: the segment where two triangles cross, and what the
//! solid looks like on a small circle around a curve.

use glam::DVec3;

/// A point where a triangle's edge crosses another triangle's plane, with the edge (its
/// vertex indices, smaller first) when the point is inside the edge rather than at a vertex.
#[derive(Copy, Clone, Debug)]
pub(super) struct CutPoint {
    pub point: DVec3,
    pub edge: Option<[u32; 2]>,
}

/// Where the boundary of triangle `tri` (vertex indices into `positions`) meets the plane
/// `n · x = c`: usually two points. `None` when the triangle has an edge in the plane (a
/// contact along an edge, which the crease search leaves to the input edges).
///
/// The point on an edge is interpolated from the edge's smaller-index vertex, so the two
/// triangles sharing the edge compute it bitwise identically against the same plane: the
/// crease curves of neighbouring pairs meet exactly there.
fn plane_cut(positions: &[DVec3], tri: [u32; 3], n: DVec3, c: f64) -> Option<Vec<CutPoint>> {
    let s = tri.map(|v| n.dot(positions[v as usize]) - c);
    if s.iter().filter(|&&x| x == 0.0).count() >= 2 {
        return None;
    }
    let mut out = Vec::with_capacity(3);
    for k in 0..3 {
        if s[k] == 0.0 {
            out.push(CutPoint {
                point: positions[tri[k] as usize],
                edge: None,
            });
        }
        let j = (k + 1) % 3;
        if (s[k] < 0.0 && s[j] > 0.0) || (s[k] > 0.0 && s[j] < 0.0) {
            let (lo, hi, slo, shi) = if tri[k] < tri[j] {
                (tri[k], tri[j], s[k], s[j])
            } else {
                (tri[j], tri[k], s[j], s[k])
            };
            let t = slo / (slo - shi);
            let (a, b) = (positions[lo as usize], positions[hi as usize]);
            out.push(CutPoint {
                point: a + t * (b - a),
                edge: Some([lo, hi]),
            });
        }
    }
    Some(out)
}

/// The segment where triangles `t1` and `t2` (unit normals `n1`, `n2`) cross, as its two
/// end points (each on an edge of one of the triangles, inside the other). `None` for
/// parallel planes, an edge lying in the other's plane, or a single touching point.
pub(super) fn crossing_segment(
    positions: &[DVec3],
    t1: [u32; 3],
    n1: DVec3,
    t2: [u32; 3],
    n2: DVec3,
) -> Option<[CutPoint; 2]> {
    let d = n1.cross(n2);
    if d.length_squared() < 1e-24 {
        return None;
    }
    let cut1 = plane_cut(positions, t1, n2, n2.dot(positions[t2[0] as usize]))?;
    let cut2 = plane_cut(positions, t2, n1, n1.dot(positions[t1[0] as usize]))?;
    let extremes = |cut: &[CutPoint]| -> Option<(CutPoint, CutPoint)> {
        let lo = cut
            .iter()
            .min_by(|a, b| d.dot(a.point).total_cmp(&d.dot(b.point)))?;
        let hi = cut
            .iter()
            .max_by(|a, b| d.dot(a.point).total_cmp(&d.dot(b.point)))?;
        Some((*lo, *hi))
    };
    let (lo1, hi1) = extremes(&cut1)?;
    let (lo2, hi2) = extremes(&cut2)?;
    // The overlap of the two chords along the line of the planes: its ends are chord ends.
    let lo = if d.dot(lo1.point) >= d.dot(lo2.point) {
        lo1
    } else {
        lo2
    };
    let hi = if d.dot(hi1.point) <= d.dot(hi2.point) {
        hi1
    } else {
        hi2
    };
    (d.dot(hi.point) > d.dot(lo.point)).then_some([lo, hi])
}

/// What the solid is like around a piece of curve.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(super) enum Around {
    /// The boundary does not pass here, or passes without turning by more than the angle.
    Flat,
    /// The boundary turns here by this many degrees (0 flat, 180 a knife edge).
    Crease(f64),
    /// Four or more inside/outside changes around the curve: solid parts touch along it
    /// (the boundary is not a manifold here).
    Contact,
}

/// The solid around point `m` of a curve with unit direction `dir`: `sheets` are the unit
/// directions (perpendicular to `dir`) of the half-planes of the triangles that end or pass
/// at `m`, the only places where `inside` jumps when `smooth` is false; with `smooth` the
/// solid may also change between sheets (films over holes), so every sector is sampled
/// every few degrees and a change there is bisected. `inside` is probed on the circle of
/// radius `r` around `m`.
pub(super) fn classify(
    m: DVec3,
    dir: DVec3,
    sheets: &[DVec3],
    r: f64,
    smooth: bool,
    inside: &dyn Fn(DVec3) -> bool,
) -> Around {
    let Some(&first) = sheets.first() else {
        return Around::Flat;
    };
    let e1 = first;
    let e2 = dir.cross(e1);
    let tau = std::f64::consts::TAU;
    let mut angles: Vec<f64> = sheets
        .iter()
        .map(|s| s.dot(e2).atan2(s.dot(e1)).rem_euclid(tau))
        .collect();
    angles.sort_by(f64::total_cmp);
    angles.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let at = |theta: f64| inside(m + r * (theta.cos() * e1 + theta.sin() * e2));
    // Samples (angle, state) in increasing angle; a change between two samples that
    // straddle a sheet happens at the sheet.
    let mut samples: Vec<(f64, bool)> = Vec::new();
    for (k, &a) in angles.iter().enumerate() {
        let b = angles.get(k + 1).copied().unwrap_or(angles[0] + tau);
        if !smooth {
            samples.push((0.5 * (a + b), at(0.5 * (a + b))));
            continue;
        }
        let steps = (((b - a) / 10f64.to_radians()).ceil() as usize).max(2);
        let margin = 1e-3 * (b - a);
        for i in 0..=steps {
            let t = a + margin + (b - a - 2.0 * margin) * i as f64 / steps as f64;
            samples.push((t, at(t)));
        }
    }
    let n = samples.len();
    let mut changes = Vec::new();
    for i in 0..n {
        let (ta, sa) = samples[i];
        let (mut tb, sb) = samples[(i + 1) % n];
        if i + 1 == n {
            tb += tau;
        }
        if sa == sb {
            continue;
        }
        let sheet = angles
            .iter()
            .flat_map(|&s| [s, s + tau])
            .find(|&s| s > ta && s < tb);
        let where_ = match sheet {
            Some(s) => s,
            None => {
                let (mut lo, mut hi) = (ta, tb);
                for _ in 0..20 {
                    let mid = 0.5 * (lo + hi);
                    if at(mid) == sa {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                0.5 * (lo + hi)
            }
        };
        changes.push((where_, sb));
    }
    match changes.len() {
        0 => Around::Flat,
        2 => {
            // The inside arc runs from the change into the inside to the other change.
            let (enter, leave) = if changes[0].1 {
                (changes[0].0, changes[1].0)
            } else {
                (changes[1].0, changes[0].0)
            };
            let arc = (leave - enter).rem_euclid(tau);
            Around::Crease((std::f64::consts::PI - arc).abs().to_degrees())
        }
        _ => Around::Contact,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_triangles_give_their_common_chord() {
        let p = vec![
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, -0.5, -1.0),
            DVec3::new(0.0, -0.5, 1.0),
            DVec3::new(0.0, 2.0, 0.5),
        ];
        let [a, b] = crossing_segment(&p, [0, 1, 2], DVec3::Z, [3, 4, 5], DVec3::X).unwrap();
        // On the line x = 0, z = 0, from y = -0.5 (the second triangle's edge 3-4) to the
        // first triangle's vertex 2, which is in the second's plane.
        let (lo, hi) = if a.point.y < b.point.y {
            (a, b)
        } else {
            (b, a)
        };
        assert!((lo.point - DVec3::new(0.0, -0.5, 0.0)).length() < 1e-12);
        assert_eq!(lo.edge, Some([3, 4]));
        assert_eq!(hi.point, DVec3::new(0.0, 1.0, 0.0));
        assert_eq!(hi.edge, None);
    }

    #[test]
    fn a_right_angle_wedge_is_a_ninety_degree_crease() {
        // The quadrant y > 0, z > 0 around the x axis.
        let inside = |p: DVec3| p.y > 0.0 && p.z > 0.0;
        let got = classify(
            DVec3::ZERO,
            DVec3::X,
            &[DVec3::Y, DVec3::Z],
            1e-3,
            false,
            &inside,
        );
        assert_eq!(got, Around::Crease(90.0));
        // The same with sampling between the sheets.
        let Around::Crease(a) = classify(
            DVec3::ZERO,
            DVec3::X,
            &[DVec3::Y, DVec3::Z],
            1e-3,
            true,
            &inside,
        ) else {
            panic!()
        };
        assert!((a - 90.0).abs() < 1e-9);
        // Two opposite quadrants: a contact.
        let touching = |p: DVec3| p.y * p.z > 0.0;
        let sheets = [DVec3::Y, DVec3::Z, -DVec3::Y, -DVec3::Z];
        assert_eq!(
            classify(DVec3::ZERO, DVec3::X, &sheets, 1e-3, false, &touching),
            Around::Contact
        );
        // A half space is flat.
        let half = |p: DVec3| p.z > 0.0;
        assert_eq!(
            classify(DVec3::ZERO, DVec3::X, &sheets, 1e-3, false, &half),
            Around::Crease(0.0)
        );
    }

    #[test]
    fn a_film_leaving_a_sheet_is_found_between_samples() {
        // One sheet (the half-plane y > 0 of z = 0); inside is the wedge between it and the
        // direction at 120°, found by bisection.
        let inside = |p: DVec3| {
            let t = p.z.atan2(p.y).rem_euclid(std::f64::consts::TAU);
            t < 120f64.to_radians()
        };
        let Around::Crease(a) = classify(DVec3::ZERO, DVec3::X, &[DVec3::Y], 1e-3, true, &inside)
        else {
            panic!()
        };
        assert!((a - 60.0).abs() < 1e-3, "{a}");
    }
}
