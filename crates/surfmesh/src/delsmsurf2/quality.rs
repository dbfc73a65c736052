//! Quality(λ): a restricted triangle whose radius–edge ratio exceeds 1 + λ;
//! insert the centre of its largest surface Delaunay ball.

use std::collections::VecDeque;

use super::sample::{ball_violation, budget_message, Sample};
use super::vor_edge::{queue_all, queue_created};
use crate::geometry::radius_edge_ratio;
use crate::refine::{Operation, Stage, StepPlan};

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

impl<'a> Stage<Sample<'a>> for Quality {
    fn name(&self) -> &'static str {
        QUALITY
    }
    fn rescan(&mut self, m: &Sample<'a>) {
        queue_all(m, &mut self.queue);
    }
    fn plan(&mut self, _m: &Sample<'a>) -> StepPlan {
        StepPlan::Single
    }
    fn next_violation(&mut self, m: &Sample<'a>) -> Option<Operation> {
        while let Some((s, st)) = self.queue.pop_front() {
            if let Some(x) = self.check(m, s, st) {
                return Some(x);
            }
        }
        None
    }
    fn applied(&mut self, _op: &Operation) {
        self.inserted += 1;
    }
    fn react(&mut self, m: &Sample<'a>) {
        queue_created(m, &mut self.queue);
    }
    fn queued(&self) -> usize {
        self.queue.len()
    }
    fn budget_stop(&self, max: usize, queued: usize, _op: &Operation) -> Option<String> {
        Some(budget_message(max, queued, QUALITY))
    }
    fn below_min_size(&self) -> usize {
        self.skipped
    }
    fn changes(&self) -> usize {
        self.inserted
    }
}
