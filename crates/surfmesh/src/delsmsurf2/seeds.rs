//! SampleTopology's seeds: the critical points of a height function plus one
//! point on every component, inserted first and deleted one by one once
//! Topology holds (the seed removal stage, last in the topology phase).

use del3d::VertexId;
use glam::DVec3;
use oracle::topology::SurfacePoint;
use oracle::TopologyOracle;

use super::sample::Sample;
use crate::refine::{Driver, Operation, Stage, StepPlan};
use crate::MeshingError;

/// Seed insertions' name in reports.
pub(super) const SEED: &str = "seed";
/// Seed removals' name in reports.
pub(super) const SEED_REMOVED: &str = "seed_removed";

/// A unit direction from the run's seed, away from the coordinate axes (height functions
/// along an axis are degenerate on surfaces of revolution).
fn seed_direction(seed: u64) -> DVec3 {
    let mut x = seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(0x2545_F491_4F6C_DD1D);
    let mut next = || {
        x ^= x >> 33;
        x = x.wrapping_mul(0xff51_afd7_ed55_8ccd);
        x ^= x >> 33;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let theta = 0.3 + 0.9 * next();
    let phi = std::f64::consts::TAU * next();
    DVec3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    )
}

/// Insert the seeds (each with its change report to `stages`): how many
/// were inserted.
///
/// # Errors
/// No seed at all ([`MeshingError::NoSurface`]), or a kernel failure.
pub(super) fn insert_seeds<'a>(
    m: &mut Sample<'a>,
    surface: &dyn TopologyOracle,
    seed: u64,
    stages: &mut [&mut dyn Stage<Sample<'a>>],
) -> Result<usize, MeshingError> {
    let mut seeds: Vec<SurfacePoint> = Vec::new();
    m.q.height_critical_points(seed_direction(seed), &mut seeds);
    for p in surface.seed_points() {
        let (q, n) = surface.closest_point(p);
        if q.is_finite() {
            seeds.push(SurfacePoint {
                point: q,
                normal: n,
            });
        }
    }
    if seeds.is_empty() {
        return Err(MeshingError::NoSurface);
    }
    let mut inserted = 0;
    for s in &seeds {
        if m.insert(s.point, s.normal, true, false)?.is_some() {
            inserted += 1;
            Driver::react(m, stages);
        }
    }
    Ok(inserted)
}

/// Deletes the seeds one at a time (SampleTopology step 3), when every
/// Topology subroutine is satisfied.
pub(super) struct SeedRemoval {
    seeds: Vec<VertexId>,
    cursor: usize,
    removed: usize,
}

impl SeedRemoval {
    /// The seeds of `m`, in id order.
    pub fn new(m: &Sample<'_>) -> Self {
        SeedRemoval {
            seeds: m.vertex_ids().filter(|&v| m.info(v).seed).collect(),
            cursor: 0,
            removed: 0,
        }
    }
}

impl<'a> Stage<Sample<'a>> for SeedRemoval {
    fn name(&self) -> &'static str {
        SEED_REMOVED
    }
    fn plan(&mut self, _m: &Sample<'a>) -> StepPlan {
        StepPlan::Single
    }
    fn next_violation(&mut self, m: &Sample<'a>) -> Option<Operation> {
        while self.cursor < self.seeds.len() {
            let v = self.seeds[self.cursor];
            self.cursor += 1;
            if m.is_site(v) && m.info(v).seed {
                return Some(Operation::Remove(v));
            }
        }
        None
    }
    fn applied(&mut self, _op: &Operation) {
        self.removed += 1;
    }
    /// Never asked: removals do not count against the budget.
    fn budget_stop(&self, _max: usize, _queued: usize, _op: &Operation) -> Option<String> {
        None
    }
    fn changes(&self) -> usize {
        self.removed
    }
}
