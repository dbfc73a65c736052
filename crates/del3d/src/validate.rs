//! Combinatorial and geometric self-check.

use crate::predicates::orient3d;
use crate::storage::{point_key, DEAD, FACET, INF, NONE};
use crate::{TetId, Triangulation, VertexId};

/// A violated invariant found by [`Triangulation::validate`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ValidationError {
    /// Neighbour links are not mutual, point to a dead tet, or the mirror index is wrong.
    #[error("bad neighbour link at tet {tet:?} face {face}")]
    BadNeighbor {
        /// The tetrahedron.
        tet: TetId,
        /// The local face.
        face: usize,
    },
    /// Two tets sharing a facet do not have the same three vertices on it.
    #[error("tets across face {face} of {tet:?} do not share the facet's vertices")]
    FacetMismatch {
        /// The tetrahedron.
        tet: TetId,
        /// The local face.
        face: usize,
    },
    /// A finite tet is not positively oriented (exact test), or a tet has repeated / invalid
    /// vertices or more than one infinite vertex.
    #[error("tet {0:?} is degenerate, badly oriented or has invalid vertices")]
    BadTet(TetId),
    /// The vertex → tet map is wrong.
    #[error("vertex {0:?} has a bad incident tet")]
    BadVertexTet(VertexId),
    /// A facet is not locally Delaunay under the perturbed in-sphere (or hull convexity) test.
    #[error("facet {face} of tet {tet:?} is not locally Delaunay")]
    NotDelaunay {
        /// The tetrahedron.
        tet: TetId,
        /// The local face.
        face: usize,
    },
    /// Stored counters disagree with the arrays.
    #[error("counter mismatch: {0}")]
    Counts(String),
    /// A vertex marked hidden is in conflict with the tet containing it (it should be a
    /// vertex), or its hidden bookkeeping is inconsistent.
    #[error("vertex {0:?} is marked hidden but is not")]
    NotHidden(VertexId),
}

impl Triangulation {
    /// Checks every invariant: mutual neighbour links with correct mirror indices, every finite
    /// tet positively oriented (exact), hull closed (every facet has two tets), vertex → tet
    /// valid, counters right, and every facet locally Delaunay under the perturbed in-sphere test
    /// (for infinite tets: hull convexity, with the perturbed in-circle test for coplanar hull
    /// facets).
    ///
    /// In a weighted triangulation the local test is the perturbed power test (local
    /// regularity, which implies global regularity), no tet uses a hidden vertex, and every
    /// hidden vertex is in conflict with no tet: the tet that contains it says no (which, the
    /// lifted triangulation being convex, rules out every tet).
    ///
    /// # Errors
    /// The first violated invariant.
    pub fn validate(&self) -> Result<(), ValidationError> {
        let nt = self.tets.len();
        if self.dim < 3 {
            if self.tets.iter().any(|t| t.v[0] != DEAD) {
                return Err(ValidationError::Counts(
                    "tets exist in a lower-dimensional state".into(),
                ));
            }
            if self.pending.len() != self.n_vertices
                || self.pending_index.len() != self.n_vertices
                || !self.hidden.is_empty()
            {
                return Err(ValidationError::Counts("pending vertices".into()));
            }
            return Ok(());
        }
        let mut finite = 0usize;
        for t in 0..nt {
            let tv = self.tets[t].v;
            if tv[0] == DEAD {
                continue;
            }
            let tid = TetId(t as u32);
            let ninf = tv.iter().filter(|&&v| v == INF).count();
            if ninf > 1 {
                return Err(ValidationError::BadTet(tid));
            }
            for i in 0..4 {
                if tv[i] != INF
                    && (tv[i] as usize >= self.points.len()
                        || !self.alive_v[tv[i] as usize]
                        || self.hidden.contains(&tv[i]))
                {
                    return Err(ValidationError::BadTet(tid));
                }
                for j in i + 1..4 {
                    if tv[i] == tv[j] {
                        return Err(ValidationError::BadTet(tid));
                    }
                }
            }
            if ninf == 0 {
                finite += 1;
                let p = tv.map(|v| self.points[v as usize]);
                if orient3d(p[0], p[1], p[2], p[3]) <= 0.0 {
                    return Err(ValidationError::BadTet(tid));
                }
            }
            for f in 0..4 {
                let nc = self.tets[t].n[f];
                if nc == NONE || (nc >> 2) as usize >= nt {
                    return Err(ValidationError::BadNeighbor { tet: tid, face: f });
                }
                let (n, nf) = ((nc >> 2) as usize, (nc & 3) as usize);
                if self.tets[n].v[0] == DEAD
                    || self.tets[n].n[nf] != 4 * t as u32 + f as u32
                    || n == t
                {
                    return Err(ValidationError::BadNeighbor { tet: tid, face: f });
                }
                let mut a = FACET[f].map(|k| tv[k]);
                let mut b = FACET[nf].map(|k| self.tets[n].v[k]);
                a.sort_unstable();
                b.sort_unstable();
                if a != b {
                    return Err(ValidationError::FacetMismatch { tet: tid, face: f });
                }
                // Local Delaunay: the opposite vertex of the neighbour is not in conflict.
                let w = self.tets[n].v[nf];
                if w != INF && self.conflicts(t as u32, w) {
                    return Err(ValidationError::NotDelaunay { tet: tid, face: f });
                }
                if ninf == 1 && tv[f] == INF && w == INF {
                    return Err(ValidationError::FacetMismatch { tet: tid, face: f });
                }
            }
        }
        if finite != self.n_finite_tets {
            return Err(ValidationError::Counts(format!(
                "finite tets {finite} != stored {}",
                self.n_finite_tets
            )));
        }
        let mut alive = 0usize;
        for v in 0..self.points.len() {
            if !self.alive_v[v] {
                continue;
            }
            alive += 1;
            if self.hidden.contains(&(v as u32)) {
                self.check_hidden(v as u32)?;
                continue;
            }
            let t = self.vtet[v];
            if t == NONE || t as usize >= nt || !self.tets[t as usize].v.contains(&(v as u32)) {
                return Err(ValidationError::BadVertexTet(VertexId(v as u32)));
            }
        }
        if alive != self.n_vertices + self.hidden.len()
            || self.hidden_index.len() != self.hidden.len()
            || (!self.weighted && !self.hidden.is_empty())
            || (self.weighted && self.weights.len() != self.points.len())
        {
            return Err(ValidationError::Counts("alive / hidden vertices".into()));
        }
        if self.inf_tet == NONE
            || self.inf_tet as usize >= nt
            || !self.tets[self.inf_tet as usize].v.contains(&INF)
        {
            return Err(ValidationError::BadVertexTet(VertexId::INFINITE));
        }
        Ok(())
    }
}

impl Triangulation {
    /// The perturbed conflict test of vertex `w` with tet `t`, weighted when the triangulation
    /// is.
    fn conflicts(&self, t: u32, w: u32) -> bool {
        let p = self.points[w as usize];
        if self.weighted {
            self.in_conflict_w(t, p, self.weights[w as usize], w)
        } else {
            self.in_conflict(t, p, w)
        }
    }

    /// A hidden vertex has no tet, is indexed by its place, and conflicts with no tet.
    fn check_hidden(&self, h: u32) -> Result<(), ValidationError> {
        let bad = Err(ValidationError::NotHidden(VertexId(h)));
        let p = self.points[h as usize];
        if self.vtet[h as usize] != NONE
            || self.hidden_index.get(&point_key(p)) != Some(&h)
            || !self.alive_v[h as usize]
        {
            return bad;
        }
        let t = self.locate(p, None);
        if t == TetId::NONE || self.conflicts(t.0, h) {
            return bad;
        }
        // A point at a vertex's place would be a duplicate, not a hidden vertex.
        if self.tets[t.index()]
            .v
            .iter()
            .any(|&u| u != INF && self.points[u as usize] == p)
        {
            return bad;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn sample() -> Triangulation {
        let mut s = 12345u64;
        let mut r = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let pts: Vec<DVec3> = (0..200).map(|_| DVec3::new(r(), r(), r())).collect();
        Triangulation::from_points(&pts).unwrap().0
    }

    #[test]
    fn validate_detects_corruption() {
        let dt = sample();
        dt.validate().unwrap();
        let t = (0..dt.tets.len())
            .find(|&t| dt.tets[t].v[0] != DEAD && !dt.tets[t].v.contains(&INF))
            .unwrap();
        // Flipped orientation.
        let mut bad = dt.clone();
        bad.tets[t].v.swap(0, 1);
        assert!(bad.validate().is_err());
        // Broken neighbour link.
        let mut bad = dt.clone();
        bad.tets[t].n[0] = bad.tets[t].n[1];
        assert!(bad.validate().is_err());
        // Moving a vertex a little breaks the empty-sphere property somewhere.
        let mut found = false;
        for v in 0..dt.points.len() {
            let mut bad = dt.clone();
            bad.points[v] += DVec3::new(0.01, -0.01, 0.005);
            if let Err(ValidationError::NotDelaunay { .. }) = bad.validate() {
                found = true;
                break;
            }
        }
        assert!(found);
        // Wrong counter.
        let mut bad = dt.clone();
        bad.n_finite_tets += 1;
        assert!(matches!(bad.validate(), Err(ValidationError::Counts(_))));
        // Wrong vertex -> tet.
        let mut bad = dt;
        let v = bad.tets[t].v[0] as usize;
        let other = (0..bad.tets.len())
            .find(|&u| bad.tets[u].v[0] != DEAD && !bad.tets[u].v.contains(&(v as u32)))
            .unwrap();
        bad.vtet[v] = other as u32;
        assert!(matches!(
            bad.validate(),
            Err(ValidationError::BadVertexTet(_))
        ));
    }
}
