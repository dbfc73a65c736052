//! VorEdge: a Voronoi edge (the dual of a restricted facet) that meets the
//! surface tangentially or more than once; insert the tangential crossing,
//! else the farthest one.

use std::collections::VecDeque;

use super::sample::{ball_violation, Sample};
use crate::refine::Operation;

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

/// The `Stage` impl of a stage that checks queued restricted facets one at a
/// time, in queue order (VorEdge, Quality): the type has the fields
/// `queue` (slot and stamp), `inserted` and `skipped` and a method `check`.
macro_rules! facet_queue_stage {
    ($ty:ident, $name:expr) => {
        impl<'a> $crate::refine::Stage<Sample<'a>> for $ty {
            fn name(&self) -> &'static str {
                $name
            }
            fn rescan(&mut self, m: &Sample<'a>) {
                $crate::delsmsurf2::vor_edge::queue_all(m, &mut self.queue);
            }
            fn plan(&mut self, _m: &Sample<'a>) -> $crate::refine::StepPlan {
                $crate::refine::StepPlan::Single
            }
            fn next_violation(&mut self, m: &Sample<'a>) -> Option<$crate::refine::Operation> {
                while let Some((s, st)) = self.queue.pop_front() {
                    if let Some(x) = self.check(m, s, st) {
                        return Some(x);
                    }
                }
                None
            }
            fn applied(&mut self, _op: &$crate::refine::Operation) {
                self.inserted += 1;
            }
            fn react(&mut self, m: &Sample<'a>) {
                $crate::delsmsurf2::vor_edge::queue_created(m, &mut self.queue);
            }
            fn queued(&self) -> usize {
                self.queue.len()
            }
            fn budget_stop(
                &self,
                max: usize,
                queued: usize,
                _op: &$crate::refine::Operation,
            ) -> Option<String> {
                Some($crate::delsmsurf2::sample::budget_message(
                    max, queued, $name,
                ))
            }
            fn below_min_size(&self) -> usize {
                self.skipped
            }
            fn changes(&self) -> usize {
                self.inserted
            }
        }
    };
}
pub(super) use facet_queue_stage;

facet_queue_stage!(VorEdge, VOR_EDGE);
