//! The lower-dimensional state: points kept pending until four affinely independent ones exist,
//! then the first tetrahedron and the insertion of the pending rest.

use glam::DVec3;

use crate::hilbert;
use crate::insert::{Changes, InsertOutcome};
use crate::predicates::{self, orient3d};
use crate::rng::XorShift;
use crate::storage::{point_key, FACET, INF};
use crate::{Triangulation, VertexId};

impl Triangulation {
    /// Lower-dimensional state: keep the point pending until 4 affinely independent points exist.
    /// `w` is the weight (stored only when the triangulation is weighted). Pending points are
    /// never hidden: hiding is decided when the first tetrahedron is built.
    pub(crate) fn insert_low_dim(
        &mut self,
        p: DVec3,
        w: f64,
        changes: Option<&mut Changes>,
    ) -> InsertOutcome {
        if let Some(&u) = self.pending_index.get(&point_key(p)) {
            return InsertOutcome::Duplicate(VertexId(u));
        }
        let v = self.push_vertex(p);
        if self.weighted {
            self.weights.push(w);
        }
        self.pending.push(v);
        self.pending_index.insert(point_key(p), v);
        if self.extend_basis(v) {
            let hidden = self.build_from_pending();
            if let Some(ch) = changes {
                ch.created.extend(self.tets());
                ch.hidden.extend(hidden.into_iter().map(VertexId));
            }
        }
        InsertOutcome::Inserted(VertexId(v))
    }

    /// Adds `v` to the affine basis if it raises the dimension; returns true at dimension 3.
    pub(crate) fn extend_basis(&mut self, v: u32) -> bool {
        let p = self.points[v as usize];
        let b: Vec<DVec3> = self
            .basis
            .iter()
            .map(|&u| self.points[u as usize])
            .collect();
        let raises = match b.len() {
            0 => true,
            1 => b[0] != p,
            2 => !predicates::collinear(b[0], b[1], p),
            _ => orient3d(b[0], b[1], b[2], p) != 0.0,
        };
        if raises {
            self.basis.push(v);
            self.dim = self.basis.len() as i32 - 1;
        }
        self.dim == 3
    }

    /// Builds the first tetrahedron from the basis and inserts the other pending vertices.
    /// Returns the pending vertices that ended up hidden (weighted triangulations only; the
    /// four basis vertices span the hull of the first tetrahedron and so are never hidden by
    /// its construction, but later pending points may hide them).
    pub(crate) fn build_from_pending(&mut self) -> Vec<u32> {
        let mut b = [self.basis[0], self.basis[1], self.basis[2], self.basis[3]];
        let pb = b.map(|v| self.points[v as usize]);
        if orient3d(pb[0], pb[1], pb[2], pb[3]) < 0.0 {
            b.swap(0, 1);
        }
        let t0 = self.alloc_tet();
        self.tets[t0 as usize].v = b;
        let mut ids = [t0; 5];
        for f in 0..4 {
            let fv = FACET[f].map(|k| b[k]);
            let t = self.alloc_tet();
            // Swap two vertices so that the infinite tet is oriented outward.
            self.tets[t as usize].v = [fv[1], fv[0], fv[2], INF];
            ids[f + 1] = t;
        }
        self.link_by_matching(&ids);
        self.n_finite_tets = 1;
        self.inf_tet = ids[1];
        for &v in &b {
            self.vtet[v as usize] = t0;
        }
        self.last_tet = t0;
        let basis = std::mem::take(&mut self.basis);
        self.pending_index = Default::default();
        let mut rest: Vec<u32> = std::mem::take(&mut self.pending)
            .into_iter()
            .filter(|v| !basis.contains(v))
            .collect();
        rest.sort_unstable();
        // Spatial order keeps the walks short (the perturbation does not depend on the order).
        let rest_pts: Vec<DVec3> = rest.iter().map(|&v| self.points[v as usize]).collect();
        let (order, _) = hilbert::brio_hilbert_order(&rest_pts, 7);
        let rest: Vec<u32> = order.iter().map(|&k| rest[k as usize]).collect();
        let mut rng = XorShift(self.rng);
        let mut hidden = Vec::new();
        for v in rest {
            let p = self.points[v as usize];
            let t = self.walk(p, self.last_tet, &mut rng);
            if self.weighted {
                if !self.insert_weighted_at(v, t) {
                    hidden.push(v);
                }
                hidden.extend_from_slice(&self.hid);
            } else {
                self.insert_vertex_at(v, t);
            }
        }
        self.rng = rng.0;
        // Insertions only hide, never reveal, so every listed vertex is still hidden.
        hidden
    }

    /// Links the given tets by brute-force facet matching (tiny sets only).
    fn link_by_matching(&mut self, ids: &[u32]) {
        for (i, &a) in ids.iter().enumerate() {
            for fa in 0..4 {
                let mut ka = FACET[fa].map(|k| self.tets[a as usize].v[k]);
                ka.sort_unstable();
                for &b in &ids[i + 1..] {
                    for fb in 0..4 {
                        let mut kb = FACET[fb].map(|k| self.tets[b as usize].v[k]);
                        kb.sort_unstable();
                        if ka == kb {
                            self.tets[a as usize].n[fa] = 4 * b + fb as u32;
                            self.tets[b as usize].n[fb] = 4 * a + fa as u32;
                        }
                    }
                }
            }
        }
    }
}
