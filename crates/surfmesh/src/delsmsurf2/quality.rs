//! Quality(λ): a restricted triangle whose radius–edge ratio exceeds 1 + λ;
//! insert the centre of its largest surface Delaunay ball.

use std::collections::VecDeque;

use super::sample::{ball_violation, Sample};
use crate::geometry::radius_edge_ratio;
use crate::refine::Operation;

/// Quality's name in reports.
pub(super) const QUALITY: &str = "quality";

/// Restricted facets to check, with the stamp they had when queued.
pub(super) struct Quality {
    lambda: f64,
    min_size: f64,
    queue: VecDeque<(u32, u32)>,
    skipped: usize,
    inserted: usize,
}

impl Quality {
    pub fn new(lambda: f64, min_size: f64) -> Self {
        Quality {
            lambda,
            min_size,
            queue: VecDeque::new(),
            skipped: 0,
            inserted: 0,
        }
    }

    // A NaN ratio is no violation.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn check(&mut self, m: &Sample<'_>, slot: u32, stamp: u32) -> Option<Operation> {
        let f = m.rd.facet(slot)?;
        if f.stamp != stamp || f.stuck {
            return None;
        }
        let dt = m.rd.triangulation();
        let [a, b, c] = f.vertices.map(|v| dt.point(v));
        if !(radius_edge_ratio(a, b, c) > 1.0 + self.lambda) {
            return None;
        }
        ball_violation(
            f.largest_ball(),
            self.min_size,
            &mut self.skipped,
            f.facet.tet,
            slot,
        )
    }
}

super::vor_edge::facet_queue_stage!(Quality, QUALITY);
