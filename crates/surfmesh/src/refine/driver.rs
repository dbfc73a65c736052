//! The refinement driver: serves the stages in priority order and owns what
//! is common to every algorithm — the vertex budget, cancellation, progress
//! and the reasons a run stops.

use std::sync::atomic::{AtomicBool, Ordering};

use super::stage::{Insertion, Operation, Refinement, Stage, StepPlan};
use crate::report::Progress;
use crate::MeshingError;

/// Runs refinement stages; one per meshing run (its progress count spans
/// every phase of the run).
pub(crate) struct Driver<'a> {
    max_vertices: usize,
    progress_every: usize,
    progress: &'a mut dyn FnMut(Progress),
    cancel: Option<&'a AtomicBool>,
    since_progress: usize,
    /// Whether cancellation or the vertex budget ended a step.
    limited: bool,
}

/// How one step ended.
enum Step {
    /// The stage had no violation after all.
    Empty,
    /// The step ran; this many operations changed the triangulation.
    Done(usize),
    /// The run must stop.
    Stopped(String),
}

/// A limit hit before an operation.
enum Limit {
    Stop(String),
    EndStep,
}

/// The stop reason of a cancelled run.
pub(crate) const CANCELLED: &str = "cancelled";

impl<'a> Driver<'a> {
    /// A driver that stops insertions at `max_vertices` (as the mesh counts
    /// them), reports progress every `progress_every` changes and checks
    /// `cancel` between operations.
    pub fn new(
        max_vertices: usize,
        progress_every: usize,
        progress: &'a mut dyn FnMut(Progress),
        cancel: Option<&'a AtomicBool>,
    ) -> Self {
        Driver {
            max_vertices,
            progress_every,
            progress,
            cancel,
            since_progress: 0,
            limited: false,
        }
    }

    /// Whether the run was cut short by cancellation or the vertex budget (rather than
    /// ending, or stopping because a stage could go no further).
    pub fn limited(&self) -> bool {
        self.limited
    }

    /// Report progress now.
    pub fn progress<M: Refinement + ?Sized>(
        &mut self,
        phase: &'static str,
        mesh: &M,
        queued: usize,
    ) {
        (self.progress)(Progress {
            phase,
            vertices: mesh.num_vertices(),
            restricted_facets: mesh.num_restricted_facets(),
            queued,
            max_vertices: self.max_vertices,
        });
    }

    /// Fill every stage's queues from the whole triangulation.
    pub fn rescan<M: ?Sized>(mesh: &M, stages: &mut [&mut dyn Stage<M>]) {
        for s in stages.iter_mut() {
            s.rescan(mesh);
        }
    }

    /// Let every stage react to the last change report.
    pub fn react<M: ?Sized>(mesh: &M, stages: &mut [&mut dyn Stage<M>]) {
        for s in stages.iter_mut() {
            s.react(mesh);
        }
    }

    /// Run `stages` (first = highest priority) until none has work: the
    /// stop reason, or `None` when every stage is satisfied.
    ///
    /// # Errors
    /// A kernel failure.
    pub fn run<M: Refinement + ?Sized>(
        &mut self,
        phase: &'static str,
        mesh: &mut M,
        stages: &mut [&mut dyn Stage<M>],
    ) -> Result<Option<String>, MeshingError> {
        'steps: loop {
            for i in 0..stages.len() {
                let plan = stages[i].plan(mesh);
                let step = match plan {
                    StepPlan::Idle => continue,
                    StepPlan::Stop(reason) => return Ok(Some(reason)),
                    plan => self.step(mesh, stages, i, &plan)?,
                };
                match step {
                    Step::Empty => continue,
                    Step::Stopped(reason) => return Ok(Some(reason)),
                    Step::Done(changed) => {
                        self.since_progress += changed;
                        if self.since_progress >= self.progress_every {
                            self.since_progress = 0;
                            let queued = stages.iter().map(|s| s.queued()).sum();
                            self.progress(phase, mesh, queued);
                        }
                        continue 'steps;
                    }
                }
            }
            return Ok(None);
        }
    }

    /// One step of stage `i`, run as `plan` says.
    fn step<M: Refinement + ?Sized>(
        &mut self,
        mesh: &mut M,
        stages: &mut [&mut dyn Stage<M>],
        i: usize,
        plan: &StepPlan,
    ) -> Result<Step, MeshingError> {
        let Some(mut op) = stages[i].next_violation(mesh) else {
            return Ok(Step::Empty);
        };
        let mut changed = 0;
        let mut stop = None;
        // Whether a batch is open (begun, not finished).
        let mut open = false;
        loop {
            match self.limit(mesh, stages, i, &op) {
                Some(Limit::Stop(reason)) => {
                    self.limited = true;
                    stop = Some(reason);
                    break;
                }
                Some(Limit::EndStep) => {
                    self.limited = true;
                    break;
                }
                None => {}
            }
            if !open {
                mesh.begin_batch();
                open = true;
            }
            if apply(mesh, &mut *stages[i], &op)? {
                stages[i].applied(&op);
                changed += 1;
            }
            match *plan {
                StepPlan::Batch(n) if changed >= n => break,
                StepPlan::Batch(_) => {}
                StepPlan::Sequence => {
                    mesh.finish_batch();
                    open = false;
                    Self::react(mesh, stages);
                }
                _ => break,
            }
            match stages[i].next_violation(mesh) {
                Some(next) => op = next,
                None => break,
            }
        }
        if open {
            mesh.finish_batch();
            Self::react(mesh, stages);
        }
        Ok(match stop {
            Some(reason) => Step::Stopped(reason),
            None => Step::Done(changed),
        })
    }

    /// Cancellation, or the vertex budget for an insertion.
    fn limit<M: Refinement + ?Sized>(
        &self,
        mesh: &M,
        stages: &[&mut dyn Stage<M>],
        i: usize,
        op: &Operation,
    ) -> Option<Limit> {
        if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Some(Limit::Stop(CANCELLED.into()));
        }
        if matches!(op, Operation::Insert(_)) && mesh.num_vertices() >= self.max_vertices {
            let queued = stages.iter().map(|s| s.queued()).sum();
            return Some(match stages[i].budget_stop(self.max_vertices, queued, op) {
                Some(reason) => Limit::Stop(reason),
                None => Limit::EndStep,
            });
        }
        None
    }
}

/// Apply `op` inside an open batch: whether it changed the triangulation. An
/// insertion at an existing vertex tries the stage's fallback point, then
/// marks the facet it refines stuck.
fn apply<M: Refinement + ?Sized>(
    mesh: &mut M,
    stage: &mut dyn Stage<M>,
    op: &Operation,
) -> Result<bool, MeshingError> {
    match op {
        Operation::Remove(v) => {
            mesh.remove_deferred(*v)?;
            Ok(true)
        }
        Operation::Insert(ins) => {
            if mesh.insert_deferred(ins)? {
                return Ok(true);
            }
            if let Some(point) = stage.fallback(mesh, ins) {
                if mesh.insert_deferred(&Insertion { point, ..*ins })? {
                    return Ok(true);
                }
            }
            if let Some(slot) = ins.slot {
                mesh.mark_stuck(slot);
            }
            Ok(false)
        }
    }
}
