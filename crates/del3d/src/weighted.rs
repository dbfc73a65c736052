//! Weighted points: regular (power) triangulations, hidden vertices and power centers.
//!
//! A weighted point `(p, w)` lifts to `(p, |p|² − w)`; the regular triangulation is the
//! projection of the lower convex hull of the lifted points. A point whose lift lies above
//! that hull has no power cell: it is *hidden* — stored, alive, but in no tetrahedron.
//!
//! Insertion is still Bowyer–Watson: the tetrahedra in conflict with the new point (power
//! test, `predicates::power_test_sos`) are the lower-hull facets its lift sees, a connected
//! region star-shaped from the point. What changes is that the region may swallow vertices
//! (those with every incident tetrahedron in conflict: they end up hidden), and that it may be
//! empty (the new point is hidden). The perturbation is the unweighted one (by vertex index),
//! so a triangulation whose weights are all zero is exactly the Delaunay triangulation.

use glam::DVec3;

use crate::insert::{Changes, InsertOutcome};
use crate::predicates::{self, coplanar_power_sos, orient3d, power_test_sos};
use crate::storage::{point_key, INF, NONE};
use crate::{Del3dError, TetId, Triangulation, VertexId};

impl Triangulation {
    /// Inserts the weighted point `(p, w)` (the ball of center `p` and squared radius `w`, any
    /// finite `w`, negative included), walking from `hint`. `changes` is cleared first, then
    /// lists the removed and created tetrahedra and the vertices the new point hides.
    ///
    /// Inserting a weight 0 into a triangulation that is not yet weighted is exactly
    /// [`Triangulation::insert`]; the first nonzero weight makes the triangulation weighted
    /// for good ([`Triangulation::is_weighted`]).
    ///
    /// # Errors
    /// [`Del3dError::NonFinitePoint`] for NaN / infinite coordinates,
    /// [`Del3dError::NonFiniteWeight`] for a NaN / infinite weight.
    ///
    /// # Guarantees
    /// After the call the triangulation is the regular triangulation of the symbolically
    /// perturbed weighted points (unique: it does not depend on the insertion order for a
    /// given assignment of ids). A point at exactly the place of an existing vertex, hidden or
    /// not, returns [`InsertOutcome::Duplicate`] and changes nothing, *whatever the two
    /// weights* (the first point at a place wins; remove it and insert again to change its
    /// weight). A point in conflict with no tetrahedron returns [`InsertOutcome::Hidden`].
    /// While `dimension() < 3` points stay pending and are never hidden; hiding is decided
    /// when the first tetrahedron is built (then reported in `changes.hidden`).
    ///
    /// # References
    /// Edelsbrunner & Shah, *Incremental topological flipping works for regular
    /// triangulations* (1996); Devillers & Teillaud, *Perturbations for Delaunay and weighted
    /// Delaunay 3D triangulations* (2011).
    pub fn insert_weighted(
        &mut self,
        p: DVec3,
        w: f64,
        hint: Option<TetId>,
        changes: &mut Changes,
    ) -> Result<InsertOutcome, Del3dError> {
        changes.clear();
        if !w.is_finite() {
            return Err(Del3dError::NonFiniteWeight { weight: w });
        }
        if w == 0.0 && !self.weighted {
            return self.insert_impl(p, hint, Some(changes));
        }
        self.make_weighted();
        self.insert_weighted_impl(p, w + 0.0, hint, Some(changes))
    }

    /// Weight of vertex `v` (0 for points inserted without one, and for unknown ids).
    pub fn weight(&self, v: VertexId) -> f64 {
        self.weights.get(v.index()).copied().unwrap_or(0.0)
    }

    /// True once any nonzero weight was inserted (it stays true after that vertex is removed).
    pub fn is_weighted(&self) -> bool {
        self.weighted
    }

    /// True when `v` is alive but hidden: it has no tetrahedron ([`Triangulation::vertex_tet`]
    /// is [`TetId::NONE`], [`Triangulation::incident_tets`] is empty) until a removal reveals
    /// it. Hidden vertices count as alive ([`Triangulation::is_vertex_alive`]; they can be
    /// removed) but not in [`Triangulation::num_vertices`].
    pub fn is_vertex_hidden(&self, v: VertexId) -> bool {
        self.hidden.contains(&v.0)
    }

    /// The hidden vertices, in increasing id order.
    pub fn hidden_vertices(&self) -> impl Iterator<Item = VertexId> + '_ {
        self.hidden.iter().map(|&v| VertexId(v))
    }

    /// Number of hidden vertices.
    pub fn num_hidden_vertices(&self) -> usize {
        self.hidden.len()
    }

    /// Power center (orthocenter) of a finite tetrahedron: the point with the same power
    /// `|x − p_i|² − w_i` to its four weighted vertices. With zero weights it is the
    /// circumcenter, bit for bit ([`Triangulation::circumcenter`]).
    pub fn power_center(&self, t: TetId) -> DVec3 {
        let tv = self.tets[t.index()].v;
        let p = tv.map(|v| self.points[v as usize]);
        let w = tv.map(|v| self.weight(VertexId(v)));
        predicates::power_center(p[0], w[0], p[1], w[1], p[2], w[2], p[3], w[3])
    }

    /// Switches to the weighted representation (one weight per point, zeros so far).
    pub(crate) fn make_weighted(&mut self) {
        self.weighted = true;
        self.weights.resize(self.points.len(), 0.0);
    }

    /// `insert_weighted` after the argument checks, for a weighted triangulation.
    pub(crate) fn insert_weighted_impl(
        &mut self,
        p: DVec3,
        w: f64,
        hint: Option<TetId>,
        changes: Option<&mut Changes>,
    ) -> Result<InsertOutcome, Del3dError> {
        debug_assert!(self.weighted && self.weights.len() == self.points.len());
        self.check_new_point(p)?;
        if self.dim < 3 {
            return Ok(self.insert_low_dim(p, w, changes));
        }
        if let Some(&h) = self.hidden_index.get(&point_key(p)) {
            return Ok(InsertOutcome::Duplicate(VertexId(h)));
        }
        let t0 = match self.locate_new_point(p, hint) {
            Ok(t0) => t0,
            Err(v) => return Ok(InsertOutcome::Duplicate(v)),
        };
        let v = self.push_vertex(p);
        self.weights.push(w);
        if !self.insert_weighted_at(v, t0) {
            return Ok(InsertOutcome::Hidden(VertexId(v)));
        }
        if let Some(ch) = changes {
            ch.removed.extend(self.cavity.iter().map(|&t| TetId(t)));
            ch.created.extend(self.new_tets.iter().map(|&t| TetId(t)));
            ch.hidden.extend(self.hid.iter().map(|&u| VertexId(u)));
        }
        Ok(InsertOutcome::Inserted(VertexId(v)))
    }

    /// Perturbed power test of vertex `qi` (at `q`, weight `wq`) against tet `t`. With all
    /// five weights zero this is exactly the unweighted `in_conflict`.
    #[inline]
    pub(crate) fn in_conflict_w(&self, t: u32, q: DVec3, wq: f64, qi: u32) -> bool {
        let tv = self.tets[t as usize].v;
        if tv.contains(&INF) {
            return self.in_conflict_infinite_w(t, q, wq, qi);
        }
        let w = tv.map(|v| self.weights[v as usize]);
        if w == [0.0; 4] && wq == 0.0 {
            return self.in_conflict(t, q, qi);
        }
        let p = tv.map(|v| self.points[v as usize]);
        power_test_sos(p, w, tv, q, wq, qi)
    }

    /// Infinite tet: in conflict when `q` is strictly beyond the hull facet, or in its plane
    /// and in conflict with the facet's orthocircle (the weighted in-circle test).
    fn in_conflict_infinite_w(&self, t: u32, q: DVec3, wq: f64, qi: u32) -> bool {
        let (i, fi, fp) = self.hull_facet(t);
        let o = orient3d(fp[0], fp[1], fp[2], q);
        if o != 0.0 {
            return o > 0.0;
        }
        let fw = fi.map(|v| self.weights[v as usize]);
        coplanar_power_sos(fp, fw, fi, q, wq, qi, self.behind_hull_facet(t, i))
    }

    /// Inserts the existing vertex `v` (not in any tet) whose location tet is `t0`. Returns
    /// false, and hides `v`, when `v` is in conflict with no tet: `t0` contains `v`, and the
    /// lifted triangulation is convex, so conflict with any tet implies conflict with `t0`.
    /// Otherwise fills `self.cavity` (removed), `self.new_tets` (created) and `self.hid` (the
    /// vertices inside the cavity, now hidden).
    pub(crate) fn insert_weighted_at(&mut self, v: u32, t0: u32) -> bool {
        let q = self.points[v as usize];
        let wq = self.weights[v as usize];
        self.hid.clear();
        if !self.in_conflict_w(t0, q, wq, v) {
            self.hide_vertex(v);
            return false;
        }
        self.collect_cavity(t0, |dt, n| dt.in_conflict_w(n, q, wq, v));
        // Vertices of the cavity that are not on its boundary lose every tet. Their vertex →
        // tet entries still name cavity slots, which the star below frees or reuses for tets
        // without them, so they are found after the fill.
        let mut inner: Vec<u32> = Vec::new();
        for &t in &self.cavity {
            inner.extend(self.tets[t as usize].v.iter().filter(|&&u| u != INF));
        }
        inner.sort_unstable();
        inner.dedup();
        self.fill_boundary(v);
        for u in inner {
            let t = self.vtet[u as usize];
            if !self.tets[t as usize].v.contains(&u) {
                self.hide_vertex(u);
                self.hid.push(u);
            }
        }
        true
    }

    /// Marks the alive vertex `v` hidden (it has no tets any more).
    pub(crate) fn hide_vertex(&mut self, v: u32) {
        self.vtet[v as usize] = NONE;
        self.hidden.insert(v);
        self.hidden_index
            .insert(point_key(self.points[v as usize]), v);
        self.n_vertices -= 1;
    }

    /// Clears the hidden mark of `v` (the caller inserts it next, or kills it).
    pub(crate) fn unhide_vertex(&mut self, v: u32) {
        self.hidden.remove(&v);
        self.hidden_index
            .remove(&point_key(self.points[v as usize]));
        self.n_vertices += 1;
    }
}
