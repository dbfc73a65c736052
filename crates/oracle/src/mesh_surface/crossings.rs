//! Crossings of a segment with the mesh: the exact test of one face, and the merging
//! of the hits at a shared edge or vertex into one crossing whose kind the symbolic
//! perturbation decides (see the module docs of [`super`]).

use glam::DVec3;

use super::{orient, MeshSurface};
use crate::surface::{Crossing, CrossingKind, Surface};

/// The mesh feature a query line meets: a face interior, an edge, or a vertex.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Feature {
    Face,
    Edge(u32, u32),
    Vertex(u32),
}

/// One face hit of a query line, before edge/vertex hits are merged.
#[derive(Copy, Clone, Debug)]
struct FeatureHit {
    t: f64,
    face: u32,
    feature: Feature,
    /// Whether the perturbed line crosses the face interior.
    perturbed: bool,
    /// Whether the segment passes from the face's front (the side its normal points to) to
    /// its back: the winding number of the faces grows by one across it.
    entering: bool,
}

/// Two generic directions for the symbolic perturbation of query lines. Any directions
/// not parallel to mesh edges work; these avoid the axes and simple diagonals that
/// CAD-like meshes are made of.
const PERTURB_1: DVec3 = DVec3::new(
    0.866_025_403_784_438_6,
    0.412_310_562_561_766,
    0.282_842_712_474_619,
);

const PERTURB_2: DVec3 = DVec3::new(
    -0.301_511_344_577_763_6,
    0.904_534_033_733_290_9,
    0.301_511_344_577_763_6,
);

impl MeshSurface {
    /// The exact test of one face against the line through `a`, `b`, restricted to the
    /// closed segment. `None` when they do not meet (or the face's plane holds the segment).
    #[inline]
    fn face_hit(&self, f: usize, a: DVec3, b: DVec3) -> Option<FeatureHit> {
        let p = self.tri(f);
        let sa = orient(p[0], p[1], p[2], a);
        let sb = orient(p[0], p[1], p[2], b);
        if (sa > 0.0 && sb > 0.0) || (sa < 0.0 && sb < 0.0) || (sa == 0.0 && sb == 0.0) {
            return None;
        }
        // e[k]: orientation of the edge opposite corner k against the line.
        let e = [
            orient(p[1], p[2], a, b),
            orient(p[2], p[0], a, b),
            orient(p[0], p[1], a, b),
        ];
        let pos = e.iter().any(|&x| x > 0.0);
        let neg = e.iter().any(|&x| x < 0.0);
        if (pos && neg) || !(pos || neg) {
            return None;
        }
        let tri = self.mesh.triangles[f];
        let zeros = e.iter().filter(|&&x| x == 0.0).count();
        let feature = match zeros {
            0 => Feature::Face,
            1 => {
                let k = e.iter().position(|&x| x == 0.0).unwrap_or(0);
                let (u, v) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
                Feature::Edge(u.min(v), u.max(v))
            }
            _ => {
                // Two zero edges meet at the corner that is not opposite either of them.
                let k = e.iter().position(|&x| x != 0.0).unwrap_or(0);
                Feature::Vertex(tri[k])
            }
        };
        let perturbed = if zeros == 0 {
            true
        } else {
            let ab = a - b;
            let sign = |k: usize| -> f64 {
                if e[k] != 0.0 {
                    return e[k];
                }
                // d/dε orient3d(pi, pj, a + εw, b + εw) = w · ((pi − pj) × (a − b)).
                let (pi, pj) = (p[(k + 1) % 3], p[(k + 2) % 3]);
                let c = (pi - pj).cross(ab);
                let c1 = PERTURB_1.dot(c);
                if c1 != 0.0 {
                    return c1;
                }
                PERTURB_2.dot(c)
            };
            let s = [sign(0), sign(1), sign(2)];
            (s[0] > 0.0 && s[1] > 0.0 && s[2] > 0.0) || (s[0] < 0.0 && s[1] < 0.0 && s[2] < 0.0)
        };
        let t = if sa == 0.0 {
            0.0
        } else if sb == 0.0 {
            1.0
        } else {
            (sa / (sa - sb)).clamp(0.0, 1.0)
        };
        // orient3d is positive behind the face (the side its normal points away from).
        let entering = if sb != 0.0 { sb > 0.0 } else { sa < 0.0 };
        Some(FeatureHit {
            t,
            face: f as u32,
            feature,
            perturbed,
            entering,
        })
    }

    /// Crossings of the closed segment `[a, b]` with `t ∈ [0, 1]`, appended to `out`
    /// (unsorted), edge and vertex contacts merged.
    pub(super) fn collect_crossings(&self, a: DVec3, b: DVec3, out: &mut Vec<Crossing>) {
        self.visit_contacts(a, b, |c, _| out.push(c));
    }

    /// Every contact of the closed segment `[a, b]` with the faces (unsorted, edge and vertex
    /// contacts merged, as [`Surface::segment_crossings`] reports them), each with the change
    /// of the faces' winding number across it along the segment: the faces the perturbed line
    /// crosses there, +1 for each it enters from the front, −1 for each it leaves. Exact
    /// whatever the soup (duplicate, opposite or non-manifold faces add up).
    pub(crate) fn visit_contacts(&self, a: DVec3, b: DVec3, mut sink: impl FnMut(Crossing, i32)) {
        let d = b - a;
        let mut shared: Vec<FeatureHit> = Vec::new();
        self.for_each_candidate_on_segment(a, d, |f| {
            if let Some(h) = self.face_hit(f, a, b) {
                if h.feature == Feature::Face {
                    sink(
                        Crossing {
                            t: h.t,
                            point: a + h.t * d,
                            normal: self.face_normals[f],
                            kind: CrossingKind::Transversal,
                        },
                        if h.entering { 1 } else { -1 },
                    );
                } else {
                    shared.push(h);
                }
            }
        });
        if shared.is_empty() {
            return;
        }
        // Group the hits on the same edge or vertex (each meets the line in one point).
        shared.sort_by_key(|h| match h.feature {
            Feature::Face => (0u8, 0u32, 0u32),
            Feature::Edge(u, v) => (1, u, v),
            Feature::Vertex(v) => (2, v, 0),
        });
        let mut i = 0;
        while i < shared.len() {
            let mut j = i + 1;
            while j < shared.len() && shared[j].feature == shared[i].feature {
                j += 1;
            }
            let group = &shared[i..j];
            let crossed = group.iter().filter(|h| h.perturbed).count();
            let t = group.iter().map(|h| h.t).sum::<f64>() / group.len() as f64;
            let (point, normal) = match group[0].feature {
                Feature::Vertex(v) => (
                    self.mesh.positions[v as usize],
                    self.vertex_normals[v as usize],
                ),
                _ => {
                    let n = group
                        .iter()
                        .map(|h| self.face_normals[h.face as usize])
                        .sum::<DVec3>();
                    (
                        a + t * d,
                        n.try_normalize()
                            .unwrap_or(self.face_normals[group[0].face as usize]),
                    )
                }
            };
            let jump = group
                .iter()
                .filter(|h| h.perturbed)
                .map(|h| if h.entering { 1 } else { -1 })
                .sum();
            sink(
                Crossing {
                    t,
                    point,
                    normal,
                    kind: if crossed % 2 == 1 {
                        CrossingKind::Transversal
                    } else {
                        CrossingKind::Tangential
                    },
                },
                jump,
            );
            i = j;
        }
    }

    /// Parity of the transversal crossings of the ray from `p` along `dir`; `None` when
    /// `p` lies on the surface.
    pub(super) fn ray_parity(
        &self,
        p: DVec3,
        dir: DVec3,
        scratch: &mut Vec<Crossing>,
    ) -> Option<bool> {
        self.ray_crossings(p, dir, scratch);
        let mut odd = false;
        for c in scratch.iter() {
            if c.t == 0.0 {
                return None;
            }
            if c.kind == CrossingKind::Transversal {
                odd = !odd;
            }
        }
        Some(odd)
    }

    /// Whether the closed segment `[a, b]` (with `a != b`) meets some face.
    pub(super) fn segment_meets_some_face(&self, a: DVec3, b: DVec3) -> bool {
        let mut hit = false;
        let d = b - a;
        self.for_each_candidate_on_segment(a, d, |f| {
            if !hit && self.face_hit(f, a, b).is_some() {
                hit = true;
            }
        });
        hit
    }
}
