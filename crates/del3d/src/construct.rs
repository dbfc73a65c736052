//! Construction from a point set: BRIO rounds in Hilbert order, the large rounds optionally in
//! parallel.

use glam::DVec3;

use crate::hilbert;
use crate::insert::InsertOutcome;
use crate::{Del3dError, Triangulation, VertexId};

/// `from_points` goes parallel from this many points on (when the machine has several cores).
const PARALLEL_MIN_POINTS: usize = 200_000;
/// Smallest BRIO round worth a parallel phase.
const PARALLEL_MIN_ROUND: usize = 8192;

impl Triangulation {
    /// Builds the triangulation of `points` with BRIO rounds over a Hilbert order.
    ///
    /// Returns the [`VertexId`] of each input point; exact duplicates map to the same id.
    ///
    /// # Errors
    /// [`Del3dError::NonFinitePoint`] naming the first point with NaN or infinite coordinates.
    ///
    /// # Guarantees
    /// The result is the Delaunay triangulation of the symbolically perturbed points (valid
    /// for any input, degenerate ones included); fewer than four affinely independent points
    /// give the documented lower-dimensional state.
    pub fn from_points(points: &[DVec3]) -> Result<(Self, Vec<VertexId>), Del3dError> {
        let threads = if points.len() >= PARALLEL_MIN_POINTS {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
                .min(8)
        } else {
            1
        };
        Self::from_points_with_threads(points, threads)
    }

    /// [`Triangulation::from_points`] with an explicit number of threads (1 = sequential).
    ///
    /// Large BRIO rounds are inserted by `threads` threads, each along its own stretch of the
    /// Hilbert order, with per-tet locks; points whose cavity meets another thread's are
    /// inserted sequentially afterwards. The result is the same triangulation as the sequential
    /// build (the perturbed Delaunay triangulation is unique); only tet ids differ.
    ///
    /// # Errors
    /// As [`Triangulation::from_points`].
    pub fn from_points_with_threads(
        points: &[DVec3],
        threads: usize,
    ) -> Result<(Self, Vec<VertexId>), Del3dError> {
        for (i, p) in points.iter().enumerate() {
            if !p.is_finite() {
                return Err(Del3dError::NonFinitePoint {
                    index: Some(i),
                    point: *p,
                });
            }
        }
        if points.len() >= (u32::MAX / 16) as usize {
            return Err(Del3dError::CapacityExceeded);
        }
        let threads = threads.clamp(1, 63);
        let mut dt = Triangulation::new();
        let n = points.len();
        dt.points.reserve_exact(n);
        dt.vtet.reserve_exact(n);
        dt.alive_v.reserve_exact(n);
        // Points on a sphere need about 5 tets per point, uniform points 6.8: start low and
        // let `alloc_tet` extrapolate from the ratio seen so far when it runs out.
        let est = n * 11 / 2 + 64;
        dt.tets.reserve_exact(est);
        dt.flags.reserve_exact(est);
        dt.expected_vertices = n;
        let (order, rounds) = hilbert::brio_hilbert_order(points, 1);
        // Gather in insertion order first: the random reads overlap in a tight loop.
        let sorted: Vec<DVec3> = order.iter().map(|&i| points[i as usize]).collect();
        let mut ids = vec![VertexId::INFINITE; n];
        for (s, e) in rounds {
            if threads > 1
                && dt.dim == 3
                && e - s >= PARALLEL_MIN_ROUND
                && dt.n_vertices >= PARALLEL_MIN_ROUND / 4
            {
                let base = dt.points.len() as u32;
                for k in s..e {
                    let v = dt.push_vertex(sorted[k]);
                    ids[order[k] as usize] = VertexId(v);
                }
                let round: Vec<u32> = (base..base + (e - s) as u32).collect();
                for (v, u) in dt.insert_parallel(&round, threads) {
                    let k = s + (v - base) as usize;
                    ids[order[k] as usize] = VertexId(u);
                }
                continue;
            }
            for k in s..e {
                let out = dt.insert_impl(sorted[k], None, None)?;
                ids[order[k] as usize] = match out {
                    // Unweighted points are never hidden; the arm keeps the match total.
                    InsertOutcome::Inserted(v)
                    | InsertOutcome::Duplicate(v)
                    | InsertOutcome::Hidden(v) => v,
                };
            }
        }
        dt.expected_vertices = 0;
        Ok((dt, ids))
    }
}
