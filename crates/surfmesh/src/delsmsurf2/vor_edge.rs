//! VorEdge: a Voronoi edge (the dual of a restricted facet) that meets the
//! surface tangentially or more than once; insert the tangential crossing,
//! else the farthest one.

use std::collections::VecDeque;

use super::sample::{ball_violation, budget_message, Sample};
use crate::refine::{Operation, Stage, StepPlan};

/// VorEdge's name in reports.
pub(super) const VOR_EDGE: &str = "vor_edge";

/// Restricted facets to check, with the stamp they had when queued.
pub(super) struct VorEdge {
    min_size: f64,
    queue: VecDeque<(u32, u32)>,
    skipped: usize,
    inserted: usize,
}

impl VorEdge {
    pub fn new(min_size: f64) -> Self {
        VorEdge {
            min_size,
            queue: VecDeque::new(),
            skipped: 0,
            inserted: 0,
        }
    }

    fn check(&mut self, m: &Sample<'_>, slot: u32, stamp: u32) -> Option<Operation> {
        let f = m.rd.facet(slot)?;
        if f.stamp != stamp || f.stuck {
            return None;
        }
        let ball = if let Some(b) = f.balls.iter().find(|b| b.tangential) {
            b
        } else if f.balls.len() >= 2 {
            f.largest_ball()
        } else {
            return None;
        };
        ball_violation(ball, self.min_size, &mut self.skipped, f.facet.tet, slot)
    }
}

/// Queue every restricted facet `m`'s last operation created.
pub(super) fn queue_created(m: &Sample<'_>, queue: &mut VecDeque<(u32, u32)>) {
    for &s in m.rd.created_facets() {
        if let Some(f) = m.rd.facet(s) {
            queue.push_back((s, f.stamp));
        }
    }
}

/// Queue every restricted facet, then (as a rescan's change report) those the
/// last operation created.
pub(super) fn queue_all(m: &Sample<'_>, queue: &mut VecDeque<(u32, u32)>) {
    for (s, f) in m.rd.facets() {
        queue.push_back((s, f.stamp));
    }
    queue_created(m, queue);
}

impl<'a> Stage<Sample<'a>> for VorEdge {
    fn name(&self) -> &'static str {
        VOR_EDGE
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
        Some(budget_message(max, queued, VOR_EDGE))
    }
    fn below_min_size(&self) -> usize {
        self.skipped
    }
    fn changes(&self) -> usize {
        self.inserted
    }
}
