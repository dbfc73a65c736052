//! Read-only queries: counts, vertices and tetrahedra, adjacency, circumcentres and Voronoi
//! duals.

use glam::DVec3;

use crate::predicates;
use crate::storage::{is_even, DEAD, FACET, INF, NONE, OTHER2};
use crate::{Facet, TetId, Triangulation, VertexId};

/// The Voronoi dual of a facet.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Dual {
    /// Segment between the circumcenters of the two finite tetrahedra.
    Segment(DVec3, DVec3),
    /// Ray from the circumcenter of the finite tetrahedron along the unit outward normal of the
    /// hull facet.
    Ray {
        /// Circumcenter of the finite tetrahedron.
        origin: DVec3,
        /// Unit direction.
        direction: DVec3,
    },
}

impl Triangulation {
    /// Number of live finite vertices of the triangulation (hidden vertices of a weighted
    /// triangulation excluded: see [`Triangulation::num_hidden_vertices`]).
    pub fn num_vertices(&self) -> usize {
        self.n_vertices
    }

    /// Number of live finite tetrahedra.
    pub fn num_finite_tets(&self) -> usize {
        self.n_finite_tets
    }

    /// -1 when empty; 0, 1, 2 while fewer than 4 affinely independent points exist (no
    /// tetrahedra yet); 3 otherwise.
    pub fn dimension(&self) -> i32 {
        self.dim
    }

    /// Coordinates of a vertex. Panics on [`VertexId::INFINITE`] (internal misuse).
    pub fn point(&self, v: VertexId) -> DVec3 {
        self.points[v.index()]
    }

    /// True when `v` is a live finite vertex (hidden vertices included: they exist and can be
    /// removed, but have no tetrahedra; see [`Triangulation::is_vertex_hidden`]).
    pub fn is_vertex_alive(&self, v: VertexId) -> bool {
        !v.is_infinite() && self.alive_v.get(v.index()).copied().unwrap_or(false)
    }

    /// True when `t` is a live tetrahedron.
    pub fn is_tet_alive(&self, t: TetId) -> bool {
        self.tets.get(t.index()).is_some_and(|t| t.v[0] != DEAD)
    }

    /// The four vertices of `t`.
    pub fn tet_vertices(&self, t: TetId) -> [VertexId; 4] {
        self.tets[t.index()].v.map(VertexId)
    }

    /// True when `t` has the infinite vertex.
    pub fn is_infinite_tet(&self, t: TetId) -> bool {
        self.tets[t.index()].v.contains(&INF)
    }

    /// Live tetrahedra, infinite ones included.
    pub fn tets(&self) -> impl Iterator<Item = TetId> + '_ {
        self.tets
            .iter()
            .enumerate()
            .filter(|(_, t)| t.v[0] != DEAD)
            .map(|(i, _)| TetId(i as u32))
    }

    /// The tetrahedron across the face of `t` opposite local vertex `lf`.
    pub fn neighbor(&self, t: TetId, lf: usize) -> TetId {
        TetId(self.tets[t.index()].n[lf] >> 2)
    }

    /// The same facet seen from the other tetrahedron.
    pub fn mirror_facet(&self, f: Facet) -> Facet {
        let n = self.tets[f.tet.index()].n[f.lf as usize];
        Facet {
            tet: TetId(n >> 2),
            lf: (n & 3) as u8,
        }
    }

    /// The 3 vertices of facet `f`, counter-clockwise seen from outside `f.tet`: with
    /// `(a, b, c)` returned and `d` the opposite vertex, `orient3d(a, b, c, d) > 0` and the
    /// normal `(b − a) × (c − a)` points away from `d`. May contain [`VertexId::INFINITE`].
    pub fn facet_vertices(&self, f: Facet) -> [VertexId; 3] {
        let tv = self.tets[f.tet.index()].v;
        FACET[f.lf as usize].map(|k| VertexId(tv[k]))
    }

    /// Circumcenter of a finite tetrahedron (computed relative to its first vertex); in a
    /// weighted triangulation its power center ([`Triangulation::power_center`]), which is the
    /// same point, bit for bit, when the tetrahedron's four weights are zero.
    pub fn circumcenter(&self, t: TetId) -> DVec3 {
        if self.weighted {
            return self.power_center(t);
        }
        let p = self.tets[t.index()].v.map(|v| self.points[v as usize]);
        predicates::circumcenter(p[0], p[1], p[2], p[3])
    }

    /// The Voronoi dual of facet `f`: the segment between the circumcenters of its two
    /// tetrahedra, or a ray from the finite one along the hull facet's unit outward normal.
    ///
    /// For a facet that contains the infinite vertex (not a real triangle) the result is a ray
    /// from the midpoint of its finite edge along the mean outward normal of the two hull
    /// facets at that edge.
    ///
    /// In a weighted triangulation this is the power diagram's dual: circumcenters are power
    /// centers ([`Triangulation::circumcenter`]), a hull facet's ray runs along the facet's
    /// power line (it passes through [`predicates::power_center_facet`] of the facet), and the
    /// midpoint of an edge is its power center ([`predicates::power_center_edge`]) when one of
    /// its weights is nonzero. With zero weights everything is the unweighted value.
    pub fn facet_dual(&self, f: Facet) -> Dual {
        let m = self.mirror_facet(f);
        let a_inf = self.is_infinite_tet(f.tet);
        let b_inf = self.is_infinite_tet(m.tet);
        match (a_inf, b_inf) {
            (false, false) => Dual::Segment(self.circumcenter(f.tet), self.circumcenter(m.tet)),
            (false, true) | (true, false) => {
                let fin = if a_inf { m } else { f };
                let v = self.facet_vertices(fin).map(|v| self.points[v.index()]);
                let n = (v[1] - v[0]).cross(v[2] - v[0]);
                Dual::Ray {
                    origin: self.circumcenter(fin.tet),
                    direction: n.normalize_or_zero(),
                }
            }
            (true, true) => {
                let normal = |t: TetId| {
                    let i = self.inf_pos(t.0).unwrap_or(3);
                    let fv = self.facet_vertices(Facet {
                        tet: t,
                        lf: i as u8,
                    });
                    let p = fv.map(|v| self.points[v.index()]);
                    // Listed so that the normal points into the hull: flip it.
                    -(p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero()
                };
                let fv: Vec<DVec3> = self
                    .facet_vertices(f)
                    .iter()
                    .filter(|v| !v.is_infinite())
                    .map(|v| self.points[v.index()])
                    .collect();
                let origin = if fv.len() == 2 {
                    self.edge_center(f, fv[0], fv[1])
                } else {
                    DVec3::ZERO
                };
                Dual::Ray {
                    origin,
                    direction: (normal(f.tet) + normal(m.tet)).normalize_or_zero(),
                }
            }
        }
    }

    /// Midpoint of the finite edge `a, b` of the facet `f` (which holds the infinite vertex),
    /// or its power center when one of its weights is nonzero.
    fn edge_center(&self, f: Facet, a: DVec3, b: DVec3) -> DVec3 {
        if self.weighted {
            let w: Vec<f64> = self
                .facet_vertices(f)
                .iter()
                .filter(|v| !v.is_infinite())
                .map(|&v| self.weight(v))
                .collect();
            if w[0] != 0.0 || w[1] != 0.0 {
                return predicates::power_center_edge(a, w[0], b, w[1]);
            }
        }
        (a + b) * 0.5
    }

    /// Tets around edge `(a, b)` in rotational order, starting with `start` (any tet containing
    /// both); infinite tets are included. `out` is cleared first.
    pub fn tets_around_edge(&self, start: TetId, a: VertexId, b: VertexId, out: &mut Vec<TetId>) {
        out.clear();
        let mut t = start.0;
        loop {
            out.push(TetId(t));
            let tv = self.tets[t as usize].v;
            let (Some(ia), Some(ib)) = (
                tv.iter().position(|&v| v == a.0),
                tv.iter().position(|&v| v == b.0),
            ) else {
                return;
            };
            let (i, j) = OTHER2[ia][ib];
            // Cross the face opposite the third vertex of the even permutation (a, b, c, d).
            let c = if is_even([ia, ib, i, j]) { i } else { j };
            t = self.tets[t as usize].n[c] >> 2;
            if t == start.0 || out.len() > self.tets.len() {
                return;
            }
        }
    }

    /// All live tets incident to `v` (infinite ones included). `out` is cleared first.
    /// `VertexId::INFINITE` gives the infinite tets.
    pub fn incident_tets(&self, v: VertexId, out: &mut Vec<TetId>) {
        out.clear();
        if self.dim < 3 {
            return;
        }
        let start = self.vertex_tet(v);
        if start == TetId::NONE || !self.is_tet_alive(start) {
            return;
        }
        let mut seen = std::collections::HashSet::new();
        let mut use_set = false;
        out.push(start);
        let mut i = 0;
        while i < out.len() {
            let t = out[i].0;
            i += 1;
            let tv = self.tets[t as usize].v;
            for f in 0..4 {
                if tv[f] == v.0 {
                    continue;
                }
                let n = TetId(self.tets[t as usize].n[f] >> 2);
                if !use_set && out.len() > 48 {
                    use_set = true;
                    seen.extend(out.iter().copied());
                }
                let known = if use_set {
                    !seen.insert(n)
                } else {
                    out.contains(&n)
                };
                if !known {
                    out.push(n);
                }
            }
        }
    }

    /// Some tet incident to `v` ([`TetId::NONE`] while `dimension() < 3`, for dead vertices and
    /// for hidden ones).
    pub fn vertex_tet(&self, v: VertexId) -> TetId {
        if v.is_infinite() {
            return TetId(self.inf_tet);
        }
        TetId(self.vtet.get(v.index()).copied().unwrap_or(NONE))
    }
}
