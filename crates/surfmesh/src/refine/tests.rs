//! The driver on a toy triangulation: stage order, batches, the vertex
//! budget and cancellation.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};

use del3d::VertexId;
use glam::DVec3;

use super::*;
use crate::report::{Progress, Report};
use crate::MeshingError;

/// A "triangulation" that records what the driver does to it. A point whose
/// x is negative counts as a duplicate.
#[derive(Default)]
struct Toy {
    vertices: usize,
    /// Every event in order: `+x` insertion, `=x` duplicate, `[` and `]`
    /// batch bounds, `stuck s`.
    log: Vec<String>,
}

impl Refinement for Toy {
    fn num_vertices(&self) -> usize {
        self.vertices
    }
    fn num_restricted_facets(&self) -> usize {
        0
    }
    fn begin_batch(&mut self) {
        self.log.push("[".into());
    }
    fn insert_deferred(&mut self, ins: &Insertion) -> Result<bool, MeshingError> {
        if ins.point.x < 0.0 {
            self.log.push(format!("={}", ins.point.x));
            return Ok(false);
        }
        self.vertices += 1;
        self.log.push(format!("+{}", ins.point.x));
        Ok(true)
    }
    fn remove_deferred(&mut self, _v: VertexId) -> Result<(), MeshingError> {
        self.vertices -= 1;
        self.log.push("-".into());
        Ok(())
    }
    fn finish_batch(&mut self) {
        self.log.push("]".into());
    }
    fn mark_stuck(&mut self, slot: u32) {
        self.log.push(format!("stuck {slot}"));
    }
}

/// A stage that proposes its queued x coordinates, plans steps as told, and
/// queues `on_react` (once) after the first change report it sees.
struct Scripted {
    name: &'static str,
    plan: StepPlan,
    queue: VecDeque<f64>,
    on_react: Vec<f64>,
    reactions: usize,
    applied: usize,
}

impl Scripted {
    fn new(name: &'static str, plan: StepPlan, queue: &[f64]) -> Self {
        Scripted {
            name,
            plan,
            queue: queue.iter().copied().collect(),
            on_react: Vec::new(),
            reactions: 0,
            applied: 0,
        }
    }
}

impl Stage<Toy> for Scripted {
    fn name(&self) -> &'static str {
        self.name
    }
    fn plan(&mut self, _: &Toy) -> StepPlan {
        if self.queue.is_empty() {
            StepPlan::Idle
        } else {
            self.plan.clone()
        }
    }
    fn next_violation(&mut self, _: &Toy) -> Option<Operation> {
        let x = self.queue.pop_front()?;
        Some(Operation::Insert(Insertion {
            point: DVec3::new(x, 0.0, 0.0),
            normal: DVec3::ZERO,
            hint: None,
            slot: Some(x.abs() as u32),
        }))
    }
    fn applied(&mut self, _: &Operation) {
        self.applied += 1;
    }
    fn react(&mut self, _: &Toy) {
        self.reactions += 1;
        self.queue.extend(self.on_react.drain(..));
    }
    fn queued(&self) -> usize {
        self.queue.len()
    }
    fn budget_stop(&self, max: usize, queued: usize, _: &Operation) -> Option<String> {
        Some(format!("{} hit {max} with {queued} queued", self.name))
    }
    fn changes(&self) -> usize {
        self.applied
    }
}

fn run(
    toy: &mut Toy,
    stages: &mut [&mut dyn Stage<Toy>],
    max_vertices: usize,
    cancel: Option<&AtomicBool>,
) -> Option<String> {
    let mut progress = |_: Progress| {};
    let mut driver = Driver::new(max_vertices, 1000, &mut progress, cancel);
    driver.run("test", toy, stages).expect("no kernel errors")
}

fn insertions(toy: &Toy) -> Vec<&str> {
    toy.log
        .iter()
        .filter(|e| e.starts_with('+'))
        .map(|e| e.as_str())
        .collect()
}

#[test]
fn a_stage_runs_only_when_the_stages_before_it_have_nothing() {
    let mut toy = Toy::default();
    let mut a = Scripted::new("a", StepPlan::Single, &[1.0, 2.0]);
    let mut b = Scripted::new("b", StepPlan::Single, &[10.0, 11.0]);
    let mut c = Scripted::new("c", StepPlan::Single, &[20.0]);
    let stop = {
        let mut stages: [&mut dyn Stage<Toy>; 3] = [&mut a, &mut b, &mut c];
        run(&mut toy, &mut stages, 100, None)
    };
    assert_eq!(stop, None);
    assert_eq!(insertions(&toy), ["+1", "+2", "+10", "+11", "+20"]);
    // Every stage saw every change report.
    assert_eq!((a.reactions, b.reactions, c.reactions), (5, 5, 5));
}

#[test]
fn work_found_by_a_reaction_runs_before_lower_stages() {
    let mut toy = Toy::default();
    // a has nothing at first; its first change report (b's first insertion)
    // queues 5, which must come before b's second point.
    let mut a = Scripted::new("a", StepPlan::Single, &[]);
    a.on_react = vec![5.0];
    let mut b = Scripted::new("b", StepPlan::Single, &[10.0, 11.0]);
    let stop = {
        let mut stages: [&mut dyn Stage<Toy>; 2] = [&mut a, &mut b];
        run(&mut toy, &mut stages, 100, None)
    };
    assert_eq!(stop, None);
    assert_eq!(insertions(&toy), ["+10", "+5", "+11"]);
    let mut report = Report::default();
    a.report(&mut report);
    b.report(&mut report);
    assert_eq!(report.insertions.get("a"), Some(&1));
    assert_eq!(report.insertions.get("b"), Some(&2));
}

#[test]
fn a_batch_counts_only_changes_and_has_one_change_report() {
    let mut toy = Toy::default();
    // Batches of two changes; -3 is a duplicate (marked stuck, not counted).
    let mut a = Scripted::new("a", StepPlan::Batch(2), &[1.0, -3.0, 2.0, 4.0, 5.0]);
    let stop = {
        let mut stages: [&mut dyn Stage<Toy>; 1] = [&mut a];
        run(&mut toy, &mut stages, 100, None)
    };
    assert_eq!(stop, None);
    assert_eq!(toy.log.join(" "), "[ +1 =-3 stuck 3 +2 ] [ +4 +5 ]");
    assert_eq!(a.reactions, 2);
    assert_eq!(a.applied, 4);
}

#[test]
fn a_sequence_reports_every_operation_on_its_own() {
    let mut toy = Toy::default();
    let mut a = Scripted::new("a", StepPlan::Sequence, &[1.0, 2.0, 3.0]);
    let stop = {
        let mut stages: [&mut dyn Stage<Toy>; 1] = [&mut a];
        run(&mut toy, &mut stages, 100, None)
    };
    assert_eq!(stop, None);
    assert_eq!(toy.log.join(" "), "[ +1 ] [ +2 ] [ +3 ]");
    assert_eq!(a.reactions, 3);
}

#[test]
fn the_vertex_budget_stops_insertions_with_the_stage_reason() {
    let mut toy = Toy::default();
    let mut a = Scripted::new("a", StepPlan::Batch(10), &[1.0, 2.0, 3.0, 4.0, 5.0]);
    let stop = {
        let mut stages: [&mut dyn Stage<Toy>; 1] = [&mut a];
        run(&mut toy, &mut stages, 3, None)
    };
    // The fourth point was popped, so one is left queued.
    assert_eq!(stop.as_deref(), Some("a hit 3 with 1 queued"));
    assert_eq!(toy.vertices, 3);
    // The batch that hit the budget was still finished and reported.
    assert_eq!(toy.log.join(" "), "[ +1 +2 +3 ]");
    assert_eq!(a.reactions, 1);
}

#[test]
fn cancellation_stops_between_operations() {
    let cancel = AtomicBool::new(true);
    let mut toy = Toy::default();
    let mut a = Scripted::new("a", StepPlan::Single, &[1.0, 2.0]);
    let stop = {
        let mut stages: [&mut dyn Stage<Toy>; 1] = [&mut a];
        run(&mut toy, &mut stages, 100, Some(&cancel))
    };
    assert_eq!(stop.as_deref(), Some(CANCELLED));
    assert!(toy.log.is_empty());

    // Cancelled from the progress callback (here after every change).
    let cancel = AtomicBool::new(false);
    let mut toy = Toy::default();
    let mut a = Scripted::new("a", StepPlan::Single, &[1.0, 2.0, 3.0]);
    let mut progress = |_: Progress| cancel.store(true, Ordering::Relaxed);
    let stop = {
        let mut driver = Driver::new(100, 1, &mut progress, Some(&cancel));
        let mut stages: [&mut dyn Stage<Toy>; 1] = [&mut a];
        driver.run("test", &mut toy, &mut stages).expect("runs")
    };
    assert_eq!(stop.as_deref(), Some(CANCELLED));
    assert_eq!(toy.log.join(" "), "[ +1 ]");
}

#[test]
fn a_stage_that_cannot_go_on_stops_the_run() {
    struct Stuck;
    impl Stage<Toy> for Stuck {
        fn name(&self) -> &'static str {
            "stuck"
        }
        fn plan(&mut self, _: &Toy) -> StepPlan {
            StepPlan::Stop("cannot repair".into())
        }
        fn next_violation(&mut self, _: &Toy) -> Option<Operation> {
            None
        }
        fn applied(&mut self, _: &Operation) {}
        fn budget_stop(&self, _: usize, _: usize, _: &Operation) -> Option<String> {
            None
        }
        fn changes(&self) -> usize {
            0
        }
    }
    let mut toy = Toy::default();
    let mut a = Scripted::new("a", StepPlan::Single, &[1.0]);
    let mut s = Stuck;
    let stop = {
        let mut stages: [&mut dyn Stage<Toy>; 2] = [&mut a, &mut s];
        run(&mut toy, &mut stages, 100, None)
    };
    // a ran first; the stop came when the driver reached the stuck stage.
    assert_eq!(stop.as_deref(), Some("cannot repair"));
    assert_eq!(toy.log.join(" "), "[ +1 ]");
}
