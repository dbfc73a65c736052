//! Evaluating an implicit field at many points at once.
//!
//! Every query of [`ImplicitSurface`] that needs the field at several
//! independent points asks for them together through [`ImplicitSurface::values`]:
//! the seed grid (one batch for all its nodes, one per refined cell), the
//! Lipschitz estimate (nodes, cell centers, and the six finite-difference
//! neighbours of each), the bounding-box test, the two ends of each
//! interval the root finder opens, and the six probes of each
//! finite-difference gradient (normals, Newton projection). A field given as a [`BatchField`] answers
//! each of those with one call; a per-point field answers them with a loop
//! (in parallel for large batches), exactly as before.

use glam::DVec3;
use rayon::prelude::*;

use super::{Aabb, BatchField, ImplicitSurface, ScalarField};
use std::sync::Arc;

/// Batches at least this large are evaluated in parallel when the field is per-point.
const PARALLEL_BATCH: usize = 1024;

impl ImplicitSurface {
    /// The surface `f = 0` inside `bbox` of a field evaluated in batches
    /// (`out[i] = f(points[i])`). Queries that need many independent values
    /// gather them into one call (see the module docs); the sequential parts of
    /// root finding call it with one or two points. The field must be pure: it
    /// is called from several threads, in any order.
    pub fn from_batch_field(batch: BatchField, bbox: Aabb) -> Self {
        let one = batch.clone();
        let f: ScalarField = Arc::new(move |p: DVec3| {
            let mut v = [f64::NAN];
            one(&[p], &mut v);
            v[0]
        });
        let mut s = Self::from_field(f, bbox);
        s.batch = Some(batch);
        s
    }

    /// Whether the field was given as a [`BatchField`].
    pub fn has_batch_field(&self) -> bool {
        self.batch.is_some()
    }

    /// `out[i] = f(points[i])`: one call of a batched field, else a loop over
    /// the per-point field (in parallel from 1024 points on).
    ///
    /// # Panics
    /// When `out` and `points` differ in length.
    pub fn values(&self, points: &[DVec3], out: &mut [f64]) {
        assert_eq!(points.len(), out.len(), "one output per point");
        match &self.batch {
            Some(batch) => batch(points, out),
            None if points.len() >= PARALLEL_BATCH => out
                .par_iter_mut()
                .zip(points)
                .with_min_len(PARALLEL_BATCH)
                .for_each(|(o, &p)| *o = (self.f)(p)),
            None => {
                for (o, &p) in out.iter_mut().zip(points) {
                    *o = (self.f)(p);
                }
            }
        }
    }

    /// `(f(p), f(q))`, in one call of a batched field.
    #[inline]
    pub(crate) fn value_pair(&self, p: DVec3, q: DVec3) -> (f64, f64) {
        match &self.batch {
            Some(batch) => {
                let mut v = [0.0; 2];
                batch(&[p, q], &mut v);
                (v[0], v[1])
            }
            None => ((self.f)(p), (self.f)(q)),
        }
    }

    /// ∇f at every point ([`ImplicitSurface::gradient`] of each): the analytic
    /// gradient when given, else central differences whose `6 × points.len()`
    /// values are one batch.
    pub fn gradients(&self, points: &[DVec3]) -> Vec<DVec3> {
        if self.gradient.is_some() || self.batch.is_none() {
            return points.par_iter().map(|&p| self.gradient(p)).collect();
        }
        // (`gradient` itself comes here for a batched field: no recursion back.)
        let h = self.fd_step();
        let axes = [DVec3::X, DVec3::Y, DVec3::Z];
        let probes: Vec<DVec3> = points
            .iter()
            .flat_map(|&p| axes.into_iter().flat_map(move |e| [p + e * h, p - e * h]))
            .collect();
        let mut v = vec![0.0; probes.len()];
        self.values(&probes, &mut v);
        v.chunks_exact(6)
            .map(|c| DVec3::new(c[0] - c[1], c[2] - c[3], c[4] - c[5]) / (2.0 * h))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::Surface;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn counted_sphere(calls: Arc<AtomicUsize>, points: Arc<AtomicUsize>) -> ImplicitSurface {
        let batch: BatchField = Arc::new(move |ps: &[DVec3], out: &mut [f64]| {
            calls.fetch_add(1, Ordering::Relaxed);
            points.fetch_add(ps.len(), Ordering::Relaxed);
            for (o, p) in out.iter_mut().zip(ps) {
                *o = p.length() - 1.0;
            }
        });
        ImplicitSurface::from_batch_field(batch, Aabb::new(DVec3::splat(-1.5), DVec3::splat(1.5)))
    }

    #[test]
    fn a_batched_field_answers_like_the_same_per_point_field() {
        let (calls, points) = (Arc::default(), Arc::default());
        let batched = counted_sphere(Arc::clone(&calls), Arc::clone(&points));
        let plain = ImplicitSurface::new(
            |p: DVec3| p.length() - 1.0,
            Aabb::new(DVec3::splat(-1.5), DVec3::splat(1.5)),
        );
        assert!(batched.has_batch_field() && !plain.has_batch_field());
        let seeds = batched.seed_points();
        assert_eq!(seeds, plain.seed_points());
        assert!(!seeds.is_empty());
        let (a, b) = (DVec3::new(-2.0, 0.1, 0.0), DVec3::new(2.0, 0.1, 0.0));
        let (mut x, mut y) = (Vec::new(), Vec::new());
        batched.segment_crossings(a, b, &mut x);
        plain.segment_crossings(a, b, &mut y);
        assert_eq!(x.len(), 2);
        assert_eq!(
            x.iter().map(|c| c.t).collect::<Vec<_>>(),
            y.iter().map(|c| c.t).collect::<Vec<_>>()
        );
        let q = [DVec3::new(0.3, 0.2, 0.1), DVec3::new(1.0, 1.0, 1.0)];
        for (g, p) in batched.gradients(&q).iter().zip(q) {
            assert!((*g - plain.gradient(p)).length() < 1e-12);
        }
        // The seed grid (65³ nodes) and the Lipschitz estimate came in few calls.
        let (c, n) = (
            calls.load(Ordering::Relaxed),
            points.load(Ordering::Relaxed),
        );
        assert!(n > 65 * 65 * 65, "{n} points");
        assert!(c * 50 < n, "{c} calls for {n} points");
    }
}
