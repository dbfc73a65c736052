//! Vertex removal: delete the star of the vertex and fill the hole with the tetrahedra of the
//! Delaunay triangulation of its link that lie inside the hole.

use std::collections::{HashMap, HashSet};

use glam::DVec3;

use crate::predicates::orient3d;
use crate::rng::XorShift;
use crate::storage::{point_key, DEAD, FACET, INF, NONE, OTHER2};
use crate::{Changes, Del3dError, TetId, Triangulation, VertexId};

/// Sorted triple plus the parity of the sort, so that the two sides of a facet differ.
fn oriented_key(mut t: [u32; 3]) -> ([u32; 3], bool) {
    let mut odd = false;
    if t[0] > t[1] {
        t.swap(0, 1);
        odd = !odd;
    }
    if t[1] > t[2] {
        t.swap(1, 2);
        odd = !odd;
    }
    if t[0] > t[1] {
        t.swap(0, 1);
        odd = !odd;
    }
    (t, odd)
}

impl Triangulation {
    /// Removes the finite vertex `v`; `changes` is cleared first, then lists the removed and
    /// created tetrahedra.
    ///
    /// # Errors
    /// [`Del3dError::InvalidVertex`] when `v` is infinite, unknown or already removed.
    ///
    /// # Guarantees
    /// The result is the perturbed Delaunay triangulation of the remaining vertices (the hole is
    /// filled with the triangulation of the link built with the same vertex indices, hence the
    /// same perturbation), degenerate cospherical links and hull vertices included. When the
    /// remaining vertices are coplanar the triangulation returns to the lower-dimensional state.
    ///
    /// In a weighted triangulation the link is triangulated with its weights (the regular
    /// triangulation of the link), then the hidden vertices that lie in the removed star are
    /// inserted again: those that get a power cell back are listed in `changes.revealed`, and
    /// `removed` / `created` describe the net change of the whole operation. Removing a hidden
    /// vertex only forgets it (no tet changes).
    pub fn remove(&mut self, v: VertexId, changes: &mut Changes) -> Result<(), Del3dError> {
        changes.clear();
        if !self.is_vertex_alive(v) {
            return Err(Del3dError::InvalidVertex(v));
        }
        let vi = v.0;
        if self.hidden.contains(&vi) {
            self.unhide_vertex(vi);
            self.kill_vertex(vi);
            return Ok(());
        }
        if self.dim < 3 {
            self.pending.retain(|&u| u != vi);
            self.pending_index
                .remove(&point_key(self.points[vi as usize]));
            self.kill_vertex(vi);
            self.recompute_basis();
            return Ok(());
        }
        let mut star: Vec<TetId> = Vec::new();
        self.incident_tets(v, &mut star);
        let star: Vec<u32> = star.into_iter().map(|t| t.0).collect();
        let mut link: Vec<u32> = Vec::with_capacity(star.len());
        let mut finite_in_star = 0usize;
        for &s in &star {
            let tv = self.tets[s as usize].v;
            if !tv.contains(&INF) {
                finite_in_star += 1;
            }
            link.extend(tv.iter().copied().filter(|&u| u != vi && u != INF));
        }
        link.sort_unstable();
        link.dedup();
        let sub = self.link_triangulation(&link)?;
        // Hidden vertices whose place the star covers may get a power cell back.
        let revealable = self.hidden_in_star(&star);
        if sub.dim < 3 {
            if finite_in_star == self.n_finite_tets {
                self.drop_to_low_dim(vi, changes);
            } else {
                self.glue_flat_link(vi, &star, changes);
                self.reveal(&revealable, changes);
            }
            return Ok(());
        }
        // Hole boundary facets, oriented as seen from the hole.
        let mut boundary: HashMap<([u32; 3], bool), u32> = HashMap::with_capacity(star.len());
        for &s in &star {
            let tv = self.tets[s as usize].v;
            let iv = tv.iter().position(|&u| u == vi).unwrap_or(0);
            let tri = FACET[iv].map(|k| tv[k]);
            boundary.insert(oriented_key(tri), self.tets[s as usize].n[iv]);
        }
        let to_global = |u: u32| if u == INF { INF } else { link[u as usize] };
        // Seeds: sub tets with a hole boundary facet on the hole side.
        let nsub = sub.tets.len();
        let mut map = vec![NONE; nsub];
        let mut hole: Vec<u32> = Vec::new();
        let mut matched = 0usize;
        for k in 0..nsub as u32 {
            let tv = sub.tets[k as usize].v;
            if tv[0] == DEAD {
                continue;
            }
            for j in 0..4 {
                let tri = FACET[j].map(|i| to_global(tv[i]));
                if boundary.contains_key(&oriented_key(tri)) {
                    matched += 1;
                    if map[k as usize] == NONE {
                        map[k as usize] = 0;
                        hole.push(k);
                    }
                }
            }
        }
        if matched != boundary.len() {
            return Err(Del3dError::Internal(
                "removal: hole boundary not found in the link triangulation",
            ));
        }
        // Flood inside the hole.
        let mut i = 0;
        while i < hole.len() {
            let k = hole[i];
            i += 1;
            let tv = sub.tets[k as usize].v;
            for j in 0..4 {
                let tri = FACET[j].map(|i| to_global(tv[i]));
                if boundary.contains_key(&oriented_key(tri)) {
                    continue;
                }
                let n = sub.tets[k as usize].n[j] >> 2;
                if map[n as usize] == NONE {
                    map[n as usize] = 0;
                    hole.push(n);
                }
            }
        }
        // Commit: allocate, then link.
        changes.removed.extend(star.iter().map(|&t| TetId(t)));
        for &s in &star {
            if !self.tets[s as usize].v.contains(&INF) {
                self.n_finite_tets -= 1;
            }
        }
        let mut reuse = star.iter().copied();
        for &k in &hole {
            let t = reuse.next().unwrap_or_else(|| self.alloc_tet());
            map[k as usize] = t;
            changes.created.push(TetId(t));
        }
        for s in reuse {
            self.free_tet(s);
        }
        for &k in &hole {
            let t = map[k as usize];
            let tv = sub.tets[k as usize].v.map(to_global);
            self.tets[t as usize].v = tv;
            let mut finite = true;
            for j in 0..4 {
                if tv[j] == INF {
                    finite = false;
                    self.inf_tet = t;
                } else {
                    self.vtet[tv[j] as usize] = t;
                }
                let tri = FACET[j].map(|i| tv[i]);
                if let Some(&outer) = boundary.get(&oriented_key(tri)) {
                    self.tets[t as usize].n[j] = outer;
                    self.tets[(outer >> 2) as usize].n[(outer & 3) as usize] = 4 * t + j as u32;
                } else {
                    let nc = sub.tets[k as usize].n[j];
                    self.tets[t as usize].n[j] = 4 * map[(nc >> 2) as usize] + (nc & 3);
                }
            }
            if finite {
                self.n_finite_tets += 1;
            }
        }
        self.last_tet = changes.created.first().map(|t| t.0).unwrap_or(NONE);
        self.kill_vertex(vi);
        self.reveal(&revealable, changes);
        Ok(())
    }

    /// The triangulation of the link vertices, inserted in increasing order of their global
    /// ids (local ids then keep the perturbation order), with their weights when weighted.
    /// A link vertex is a vertex of the regular triangulation of a superset, hence never
    /// hidden in this one.
    fn link_triangulation(&self, link: &[u32]) -> Result<Triangulation, Del3dError> {
        let mut sub = Triangulation::new();
        for &u in link {
            let p = self.points[u as usize];
            let w = if self.weighted {
                self.weights[u as usize]
            } else {
                0.0
            };
            if w != 0.0 {
                sub.make_weighted();
            }
            if sub.weighted {
                sub.insert_weighted_impl(p, w, None, None)?;
            } else {
                sub.insert_impl(p, None, None)?;
            }
        }
        Ok(sub)
    }

    fn kill_vertex(&mut self, v: u32) {
        self.alive_v[v as usize] = false;
        self.vtet[v as usize] = NONE;
        self.n_vertices -= 1;
    }

    fn recompute_basis(&mut self) {
        self.basis.clear();
        self.dim = -1;
        let pending = self.pending.clone();
        for u in pending {
            self.extend_basis(u);
        }
    }

    /// The remaining vertices are coplanar: back to the lower-dimensional state. Hidden
    /// vertices become pending like the others; when one of them lies off the plane the first
    /// tetrahedron is built again at once (and may hide some of them again).
    fn drop_to_low_dim(&mut self, v: u32, changes: &mut Changes) {
        changes.removed.extend(self.tets());
        self.tets.clear();
        self.flags.clear();
        self.free.clear();
        self.n_finite_tets = 0;
        self.inf_tet = NONE;
        self.last_tet = NONE;
        self.kill_vertex(v);
        let was_hidden: Vec<u32> = std::mem::take(&mut self.hidden).into_iter().collect();
        self.hidden_index.clear();
        self.n_vertices += was_hidden.len();
        self.pending = (0..self.points.len() as u32)
            .filter(|&u| self.alive_v[u as usize])
            .collect();
        for u in self.pending.clone() {
            self.vtet[u as usize] = NONE;
            self.pending_index
                .insert(point_key(self.points[u as usize]), u);
        }
        self.recompute_basis();
        if self.dim == 3 {
            let hidden = self.build_from_pending();
            changes.created.extend(self.tets());
            changes.hidden.extend(
                hidden
                    .iter()
                    .filter(|u| !was_hidden.contains(u))
                    .map(|&u| VertexId(u)),
            );
        }
        changes.revealed.extend(
            was_hidden
                .iter()
                .filter(|&&u| !self.hidden.contains(&u))
                .map(|&u| VertexId(u)),
        );
    }

    /// The hidden vertices in the closure of the star's tets (an infinite tet stands for the
    /// closed half-space beyond its hull facet): the only ones a removal can reveal, since the
    /// lifted lower hull does not change elsewhere.
    fn hidden_in_star(&self, star: &[u32]) -> Vec<u32> {
        if self.hidden.is_empty() {
            return Vec::new();
        }
        let inside = |s: u32, p: DVec3| {
            let tv = self.tets[s as usize].v;
            if let Some(i) = tv.iter().position(|&u| u == INF) {
                let f = FACET[i].map(|k| self.points[tv[k] as usize]);
                return orient3d(f[0], f[1], f[2], p) >= 0.0;
            }
            let q = tv.map(|u| self.points[u as usize]);
            (0..4).all(|k| {
                let mut r = q;
                r[k] = p;
                orient3d(r[0], r[1], r[2], r[3]) >= 0.0
            })
        };
        // Hidden points lie in the closed hull, where the star is covered by the box of its
        // finite vertices (an infinite tet meets the hull only in its hull facet): a cheap
        // first cut before the exact containment tests.
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for &s in star {
            for &u in self.tets[s as usize].v.iter().filter(|&&u| u != INF) {
                lo = lo.min(self.points[u as usize]);
                hi = hi.max(self.points[u as usize]);
            }
        }
        self.hidden
            .iter()
            .copied()
            .filter(|&h| {
                let p = self.points[h as usize];
                p.cmpge(lo).all() && p.cmple(hi).all() && star.iter().any(|&s| inside(s, p))
            })
            .collect()
    }

    /// Inserts the hidden vertices `cands` again after a removal (those still without a power
    /// cell are hidden again), folding their cavities into `changes` so that it reports the net
    /// change of the whole operation.
    fn reveal(&mut self, cands: &[u32], changes: &mut Changes) {
        if cands.is_empty() {
            return;
        }
        let mut created: HashSet<u32> = changes.created.iter().map(|t| t.0).collect();
        let mut removed: HashSet<u32> = changes.removed.iter().map(|t| t.0).collect();
        let mut newly_hidden: Vec<u32> = Vec::new();
        let mut rng = XorShift(self.rng);
        for &h in cands {
            self.unhide_vertex(h);
            let start = if self.is_tet_alive(TetId(self.last_tet)) {
                self.last_tet
            } else {
                self.inf_tet
            };
            let t0 = self.walk(self.points[h as usize], start, &mut rng);
            if !self.insert_weighted_at(h, t0) {
                continue;
            }
            for &t in &self.cavity {
                // A tet made earlier in this operation is simply gone; an older one is removed.
                if !created.remove(&t) && removed.insert(t) {
                    changes.removed.push(TetId(t));
                }
            }
            for &t in &self.new_tets {
                created.insert(t);
                changes.created.push(TetId(t));
            }
            newly_hidden.extend(self.hid.iter().filter(|u| !cands.contains(u)));
        }
        self.rng = rng.0;
        // Keep each surviving created tet once, at its first place.
        changes.created.retain(|t| created.remove(&t.0));
        changes.revealed.extend(
            cands
                .iter()
                .filter(|&&u| !self.hidden.contains(&u))
                .map(|&u| VertexId(u)),
        );
        changes.hidden.extend(
            newly_hidden
                .into_iter()
                .filter(|u| self.hidden.contains(u))
                .map(VertexId),
        );
    }

    /// `v` is a hull vertex whose finite link vertices are coplanar: the facets facing `v`
    /// become hull facets.
    fn glue_flat_link(&mut self, v: u32, star: &[u32], changes: &mut Changes) {
        changes.removed.extend(star.iter().map(|&t| TetId(t)));
        let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        let mut pair_up = |edges: &mut HashMap<(u32, u32), u32>, a: u32, b: u32, code: u32| {
            let key = (a.min(b), a.max(b));
            if let Some(o) = edges.remove(&key) {
                pairs.push((o, code));
            } else {
                edges.insert(key, code);
            }
        };
        let mut created = Vec::new();
        let mut infinite_star = Vec::new();
        for &s in star {
            let tv = self.tets[s as usize].v;
            let iv = tv.iter().position(|&u| u == v).unwrap_or(0);
            if tv.contains(&INF) {
                infinite_star.push((s, iv));
            } else {
                self.n_finite_tets -= 1;
                created.push((s, iv));
            }
        }
        // Outer infinite tets across the star's infinite facets keep their place.
        for &(s, iv) in &infinite_star {
            let tv = self.tets[s as usize].v;
            let ip = tv.iter().position(|&u| u == INF).unwrap_or(0);
            let (a, b) = OTHER2[iv][ip];
            pair_up(&mut edges, tv[a], tv[b], self.tets[s as usize].n[iv]);
        }
        for &(s, iv) in &created {
            // Same slot: replace v by the infinite vertex (orientation stays right).
            let mut tv = self.tets[s as usize].v;
            tv[iv] = INF;
            self.tets[s as usize].v = tv;
            for j in 0..4 {
                if j == iv {
                    continue;
                }
                let (a, b) = OTHER2[iv][j];
                pair_up(&mut edges, tv[a], tv[b], 4 * s + j as u32);
            }
            for &u in &tv {
                if u != INF {
                    self.vtet[u as usize] = s;
                }
            }
            self.inf_tet = s;
            changes.created.push(TetId(s));
        }
        for (a, b) in pairs {
            self.tets[(a >> 2) as usize].n[(a & 3) as usize] = b;
            self.tets[(b >> 2) as usize].n[(b & 3) as usize] = a;
        }
        for &(s, _) in &infinite_star {
            self.free_tet(s);
        }
        self.last_tet = self.inf_tet;
        self.kill_vertex(v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oriented_keys_distinguish_sides() {
        assert_eq!(oriented_key([1, 2, 3]), oriented_key([2, 3, 1]));
        assert_ne!(oriented_key([1, 2, 3]), oriented_key([2, 1, 3]));
    }

    #[test]
    fn remove_pyramid_apex_keeps_base() {
        // Square base (cocircular), apex above, one point below: removing the apex leaves a
        // flat link on the hull.
        let pts = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.5, 0.5, 1.0),
            DVec3::new(0.5, 0.5, -1.0),
        ];
        let mut dt = Triangulation::new();
        let mut ch = Changes::default();
        for p in pts {
            dt.insert(p, None, &mut ch).unwrap();
        }
        dt.validate().unwrap();
        dt.remove(VertexId(4), &mut ch).unwrap();
        dt.validate().unwrap();
        assert_eq!(dt.num_vertices(), 5);
        assert_eq!(dt.num_finite_tets(), 2);
        dt.remove(VertexId(5), &mut ch).unwrap();
        assert_eq!(dt.dimension(), 2);
        dt.validate().unwrap();
        dt.insert(DVec3::new(0.2, 0.3, 0.7), None, &mut ch).unwrap();
        assert_eq!(dt.dimension(), 3);
        dt.validate().unwrap();
    }
}
