//! DelSmSurf1 (Boissonnat–Oudot): refine restricted facets whose surface
//! Delaunay balls are too large, too skinny or too far from the surface,
//! then refine around non-manifold vertices until the output is a closed
//! 2-manifold.
//!
//! Three stages, in priority order: the criteria ([`criteria_stage`]), the
//! manifold repair ([`manifold_stage`]) and, once both hold, the coverage
//! check ([`coverage_stage`]), all run by the [`Driver`] from an initial
//! sample ([`initial`]).

mod coverage_stage;
mod criteria_stage;
mod initial;
mod manifold_stage;

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use glam::DVec3;
use oracle::{Surface, TriMesh};

use self::coverage_stage::{Coverage, CoverageStage};
use self::criteria_stage::{CriteriaSet, CriteriaStage};
use self::manifold_stage::ManifoldStage;
use crate::params::{ResolvedDelSmSurf1, SizeBound};
use crate::refine::{Driver, RunEnd, Stage};
use crate::report::{Progress, Report};
use crate::restricted::RestrictedDelaunay;
use crate::MeshingError;

/// How often (in insertions) the progress callback is called.
const PROGRESS_EVERY: usize = 512;

/// What a DelSmSurf1 run reads from its (resolved) parameters — read here,
/// once, at the start of the run; nothing after this looks at them.
struct Settings {
    criteria: CriteriaSet,
    features: Option<std::sync::Arc<mesh::Features>>,
    /// The distance bound, which also bounds how far feature curves stray from the output
    /// edges that follow them.
    distance: Option<f64>,
    /// Radius caps of protecting balls (center, radius) from failed protected runs.
    ball_caps: Vec<(DVec3, f64)>,
    angle_deg: f64,
    max_vertices: usize,
    seed: u64,
    allow_boundary: bool,
    check_coverage: bool,
}

impl Settings {
    fn new(params: &ResolvedDelSmSurf1) -> Self {
        Settings {
            criteria: CriteriaSet::new(params),
            features: params.features.clone(),
            distance: params.distance,
            ball_caps: Vec::new(),
            angle_deg: params.angle_deg,
            max_vertices: params.max_vertices,
            seed: params.seed,
            allow_boundary: params.allow_boundary,
            check_coverage: params.check_coverage,
        }
    }
}

/// Run DelSmSurf1 on `surface`; `cancel`, when set, stops the run between
/// two operations. `witnesses` is an even spread of surface points (the run's samples,
/// see [`crate::thin`]) that the coverage stage checks every attempt's output against.
///
/// With sharp-feature protection, a run that ends incomplete for a reason other than the
/// budget or cancellation (a ball vertex whose facets cannot become a disk at the minimum
/// size, a missing link) is run again with the balls there halved, up to [`BALL_RETRIES`]
/// times while each retry has at most half the topological defects (boundary and
/// non-manifold edges and vertices) of the one before; a retry with no fewer defects ends
/// the retries without a fallback (below). If the retries made progress but still fail, the
/// coarser features of [`ResolvedDelSmSurf1::coarse_features`], when given, are protected
/// instead, with the same retries and fallback (`report.protection.coarsened` says why; when
/// their runs fail too, the first protected attempt is kept if it has no more defects than
/// the one they leave). Otherwise the surface is meshed once more without protection;
/// `report.protection.abandoned` says why. When that run
/// stops incomplete too, the protected output is kept unless it has more than twice the defects:
/// it also keeps the features, and the failure was then not the protection's doing.
///
/// A run whose restricted facets are still not a closed manifold (parts of the surface closer
/// than the minimum size) is then sealed ([`crate::seal`]): the output is the manifold boundary
/// of the tets labelled inside, and `report.sealed` says how much that changed.
pub(crate) fn run<S: Surface + ?Sized>(
    surface: &S,
    params: &ResolvedDelSmSurf1,
    witnesses: &[DVec3],
    progress: &mut dyn FnMut(Progress),
    cancel: Option<&AtomicBool>,
) -> Result<(TriMesh, Report), MeshingError> {
    let attempt = run_attempts(surface, params, witnesses, progress, cancel)?;
    Ok(seal_if_needed(
        surface,
        attempt,
        params.angle_deg,
        params.min_size,
    ))
}

/// The protected attempts, then the unprotected one if they all fail (see [`run`]): the
/// output to keep, before sealing.
fn run_attempts<S: Surface + ?Sized>(
    surface: &S,
    params: &ResolvedDelSmSurf1,
    witnesses: &[DVec3],
    progress: &mut dyn FnMut(Progress),
    cancel: Option<&AtomicBool>,
) -> Result<Attempt, MeshingError> {
    let mut caps: Vec<(DVec3, f64)> = Vec::new();
    let mut attempt = run_once(surface, params, witnesses, &caps, progress, cancel)?;
    let mut seconds = attempt.report.seconds;
    // Refine the balls where the protected run failed: shrink those next to the output's
    // defects and to missing links (a sliver of the solid thinner than a ball, two sheets
    // closer than the ball's radius) and run again. Of the failed attempts, the one with
    // the fewest defects is kept. A retry with no fewer defects shows that the balls are not
    // what fails (parts of the surface closer than the minimum size): no more retries, and no
    // unprotected run either — sealing the best attempt then keeps its features.
    let mut best_failed: Option<Attempt> = None;
    let mut balls_fail = true;
    for _ in 0..BALL_RETRIES {
        if attempt.report.complete || attempt.limited {
            break;
        }
        let Some(protection) = &attempt.protection else {
            break;
        };
        let shrink =
            crate::protect::balls_to_shrink(protection, &attempt.mesh, 0.5 * params.min_size);
        if shrink.is_empty() {
            break;
        }
        caps.extend(shrink);
        let next = run_once(surface, params, witnesses, &caps, progress, cancel)?;
        seconds += next.report.seconds;
        let (before, after) = (defects(&attempt.report), defects(&next.report));
        let failed = std::mem::replace(&mut attempt, next);
        if best_failed
            .as_ref()
            .is_none_or(|b| before < defects(&b.report))
        {
            best_failed = Some(failed);
        }
        if attempt.report.complete {
            continue;
        }
        if after >= before {
            balls_fail = false;
            break;
        }
        // A retry that does not halve the defects is not converging on a protection that
        // holds: another one costs a whole run for little (a noisy scan: 853, 480, then 475
        // defects in three protected runs of 56, 50 and 81 s), so go on to the fallback.
        if 2 * after > before {
            break;
        }
    }
    if !attempt.report.complete && !attempt.limited {
        if let Some(best) = best_failed {
            if defects(&best.report) < defects(&attempt.report) {
                attempt = best;
            }
        }
    }
    attempt.report.seconds = seconds;
    if attempt.report.complete || params.features.is_none() || attempt.limited || !balls_fail {
        return Ok(attempt);
    }
    if let Some(coarse) = &params.coarse_features {
        return run_coarser(
            surface, params, witnesses, coarse, attempt, progress, cancel,
        );
    }
    let unprotected = ResolvedDelSmSurf1 {
        features: None,
        coarse_features: None,
        ..params.clone()
    };
    let mut second = run_once(surface, &unprotected, witnesses, &[], progress, cancel)?;
    // Without protection the run fails too: parts of the surface closer than the minimum
    // size, whatever the balls. Both outputs are then sealed; the protected one keeps the
    // features, so it stays unless its defects are clearly the protection's (more than
    // twice as many: 300 small cubes, some overlapping, had 29 and 20, and comparing the
    // counts alone threw away 3598 protected curves for nine defects sealing mends anyway).
    if !second.report.complete
        && !second.limited
        && defects(&attempt.report) <= 2 * defects(&second.report)
    {
        attempt.report.seconds += second.report.seconds;
        return Ok(attempt);
    }
    // The counts describe the output: the unprotected one's links, corners and angles.
    let mut protection = match &attempt.protection {
        Some(p) => crate::protect::describe(p, &second.mesh, params.angle_deg).0,
        None => attempt.report.protection.take().unwrap_or_default(),
    };
    protection.abandoned = Some(format!(
        "the protected run stopped incomplete ({}); meshed again without protection",
        attempt
            .report
            .stop_reason
            .as_deref()
            .unwrap_or("no reason given")
    ));
    second.report.protection = Some(protection);
    second.report.seconds += attempt.report.seconds;
    Ok(second)
}

/// After `failed`, the protection of every curve of `params.features`, failed: the attempts
/// with `coarse` protected instead ([`ResolvedDelSmSurf1::coarse_features`]; the unprotected
/// run if those fail too), whose report says that the features were coarsened, and why.
/// Noise and the zigzag fragments of a crease band that the triangles of a scan cut across
/// give balls that cannot separate at the minimum size; the creases the size bound resolves
/// can still be kept (a lens whose 135° crease is such a band: 170 curves fail, the 121
/// resolved ones hold).
fn run_coarser<S: Surface + ?Sized>(
    surface: &S,
    params: &ResolvedDelSmSurf1,
    witnesses: &[DVec3],
    coarse: &std::sync::Arc<mesh::Features>,
    mut failed: Attempt,
    progress: &mut dyn FnMut(Progress),
    cancel: Option<&AtomicBool>,
) -> Result<Attempt, MeshingError> {
    let coarser = ResolvedDelSmSurf1 {
        features: Some(coarse.clone()),
        coarse_features: None,
        ..params.clone()
    };
    let mut next = run_attempts(surface, &coarser, witnesses, progress, cancel)?;
    next.report.seconds += failed.report.seconds;
    // All of them failed: sealing then mends the output with the fewest defects, and the
    // finer protection keeps more of the features.
    if !next.report.complete && !next.limited && defects(&failed.report) <= defects(&next.report) {
        failed.report.seconds = next.report.seconds;
        return Ok(failed);
    }
    let curves = params.features.as_ref().map_or(0, |f| f.curves.len());
    let first = format!(
        "with all {curves} curves the protected run stopped incomplete ({})",
        failed
            .report
            .stop_reason
            .as_deref()
            .unwrap_or("no reason given")
    );
    if let Some(p) = next.report.protection.as_mut() {
        match p.abandoned.take() {
            Some(then) => {
                p.abandoned = Some(format!(
                    "{first}; with the {} curves the size bound resolves, {then}",
                    coarse.curves.len()
                ))
            }
            None => {
                p.coarsened = Some(format!(
                    "{first}; the {} curves the size bound resolves were protected instead",
                    coarse.curves.len()
                ))
            }
        }
    }
    Ok(next)
}

/// The attempt's output, sealed from its tetrahedra ([`crate::seal`]) when its restricted
/// facets are not a closed 2-manifold: the output is then closed and manifold, and the report
/// says where and how much it departs from the restricted facets. A run cut short by the
/// budget or cancellation is returned as it is.
fn seal_if_needed<S: Surface + ?Sized>(
    surface: &S,
    attempt: Attempt,
    angle_deg: f64,
    min_size: f64,
) -> (TriMesh, Report) {
    let Attempt {
        mesh,
        mut report,
        protection,
        unsealed,
        ..
    } = attempt;
    let Some(unsealed) = unsealed.filter(|_| !report.complete) else {
        return (mesh, report);
    };
    let start = Instant::now();
    let Some(sealed) = crate::seal::seal(&unsealed, surface, min_size) else {
        return (mesh, report);
    };
    let unsealed_report = report.clone();
    crate::output::describe_mesh(&sealed.mesh, &mut report);
    if !(report.closed && report.manifold) {
        // Cannot happen (the boundary of a union of tets, made manifold); keep the honest
        // incomplete output rather than a wrong claim.
        return (mesh, unsealed_report);
    }
    let mut ball_vertices = Default::default();
    if let Some(p) = &protection {
        let abandoned = report.protection.take().and_then(|r| r.abandoned);
        let (mut described, balls) = crate::protect::describe(p, &sealed.mesh, angle_deg);
        described.abandoned = abandoned;
        // Links and corners missing here are where the features come closer than the
        // minimum size allows balls to separate, or where sealing changed the facets (the
        // retries above could not place them): counted in the report, as the angles below.
        report.protection = Some(described);
        ball_vertices = balls;
    }
    // The angle bound as in an unsealed run: facets left below the minimum size may be under
    // it, and the run did not deliver what was asked if that shows anywhere but at the
    // triangles sealing changed and at protecting balls (both counted in the report).
    let min_angle_unchanged_deg = sealed
        .mesh
        .triangles
        .iter()
        .zip(&sealed.changed)
        .filter(|(t, changed)| !**changed && !t.iter().any(|v| ball_vertices.contains(v)))
        .map(|(t, _)| mesh::quality::min_angle_deg(t.map(|i| sealed.mesh.positions[i as usize])))
        .fold(180.0, f64::min);
    let skipped = report.skipped_below_min_size;
    let stop =
        (skipped > 0 && angle_deg > 0.0 && min_angle_unchanged_deg < angle_deg - 1e-9).then(|| {
            format!(
                "{skipped} facets were below the minimum size and left unrefined; away from the \
                 sealed triangles and the protecting balls the smallest angle is \
                 {min_angle_unchanged_deg:.2}° (a detail below the minimum size: lower \
                 --min-size)"
            )
        });
    // Sealing mends a few places (a contact, a pinch below the minimum size). When it changed
    // more triangles (made or dropped) than it output, the surface is closer to itself than
    // the minimum size nearly everywhere and the output is the labelling's, not the surface's:
    // a disc 0.002 thick came out as 3708 closed bubbles at a minimum size of 0.0034 (2.6
    // changed per output triangle), and as three specks of 60 triangles at 0.0068. The most a
    // mend changed so far: 0.58 per output triangle, two cubes sharing an edge, joined along a
    // tube of tets.
    let (changed, faces) = (sealed.triangles_changed, sealed.mesh.triangles.len());
    let stop = stop.or_else(|| {
        (changed > faces).then(|| {
            format!(
                "sealing changed {changed} triangles for an output of {faces}: the surface comes \
                 closer to itself than the minimum size {min_size:.3e} over most of it (a plate \
                 or a gap thinner than that?): lower --min-size"
            )
        })
    });
    report.sealed = Some(crate::report::SealReport {
        reason: report.stop_reason.take().unwrap_or_default(),
        pinched_vertices: sealed.pinched_vertices,
        tets_relabeled: sealed.tets_relabeled,
        filled: sealed.filled,
        triangles_changed: sealed.triangles_changed,
        max_distance_changed: sealed.max_distance_changed,
        min_angle_unchanged_deg,
    });
    report.complete = stop.is_none();
    report.stop_reason = stop;
    report.seconds += start.elapsed().as_secs_f64();
    (sealed.mesh, report)
}

/// Protected runs after the first one, each with the balls at the failures shrunk.
const BALL_RETRIES: usize = 2;

/// One run's output: the mesh, its report, whether cancellation or the vertex budget cut it
/// short, and the protecting balls it used.
struct Attempt {
    mesh: TriMesh,
    report: Report,
    limited: bool,
    protection: Option<crate::protect::Protection>,
    /// The triangulation, kept when the output is not a closed manifold (for sealing).
    unsealed: Option<crate::seal::Unsealed>,
}

/// Boundary edges, non-manifold edges and non-manifold vertices of a run's output.
fn defects(report: &Report) -> usize {
    let t = &report.output.topology;
    t.boundary_edges + t.non_manifold_edges + t.non_manifold_vertices
}

/// One DelSmSurf1 run (see [`run`]), protecting balls capped by `ball_caps` (center,
/// radius: radii grow away from a cap at the placement's grading slope).
fn run_once<S: Surface + ?Sized>(
    surface: &S,
    params: &ResolvedDelSmSurf1,
    witnesses: &[DVec3],
    ball_caps: &[(DVec3, f64)],
    progress: &mut dyn FnMut(Progress),
    cancel: Option<&AtomicBool>,
) -> Result<Attempt, MeshingError> {
    let start = Instant::now();
    let mut settings = Settings::new(params);
    settings.ball_caps = ball_caps.to_vec();
    // The coverage witnesses are only needed once the criteria hold.
    let wanted = settings.check_coverage && settings.criteria.size.is_some();
    let coverage = wanted.then(|| Coverage::new(witnesses.to_vec()));
    refine(surface, settings, progress, cancel, coverage, start)
}

/// DelSmSurf1's refinement (see [`run`]): the initial sample, then the
/// stages, then the output.
fn refine<S: Surface + ?Sized>(
    surface: &S,
    settings: Settings,
    progress: &mut dyn FnMut(Progress),
    cancel: Option<&AtomicBool>,
    coverage: Option<Coverage>,
    start: Instant,
) -> Result<Attempt, MeshingError> {
    let mut report = Report::default();
    let mut rd = RestrictedDelaunay::new(surface);
    let min_size = settings.criteria.min_size;
    // No criterion refines a ball below the minimum size, so a point a thousandth of it
    // from a vertex is a copy of that vertex, computed apart.
    rd.set_merge_distance((1e-3 * min_size).max(1e-9 * surface.bbox().diagonal()));
    let size = settings.criteria.size.clone();
    let spacing = initial_spacing(surface, size.as_ref());
    // Protecting balls first: the initial sample's points that fall inside one are hidden.
    let protection = settings.features.as_deref().map(|f| {
        let max_radius = BALL_PER_SIZE * spacing(surface.bbox().center());
        let chord_tolerance = settings.distance.map(|d| CHORD_PER_DISTANCE * d);
        let radii = (max_radius, 0.5 * min_size);
        let mut caps = crate::protect::thickness_caps(surface, f, max_radius, radii.1);
        caps.extend(crate::protect::cone_tip_caps(
            surface,
            f,
            max_radius,
            radii.1,
            settings.distance,
        ));
        caps.extend_from_slice(&settings.ball_caps);
        crate::protect::place_balls(f, radii, chord_tolerance, &caps)
    });
    if let Some(p) = &protection {
        let balls = crate::protect::insert_balls(&mut rd, p)?;
        *report.insertions.entry("protection".into()).or_default() += balls;
    }
    let inserted = initial::insert_initial_sample(&mut rd, &spacing, settings.seed, min_size)?;
    *report.insertions.entry("initial".into()).or_default() += inserted;
    let mut driver = Driver::new(settings.max_vertices, PROGRESS_EVERY, progress, cancel);
    driver.progress("initial", &rd, 0);

    let Settings {
        criteria,
        angle_deg,
        allow_boundary,
        ..
    } = settings;
    let mut criteria = CriteriaStage::new(criteria);
    let mut manifold = ManifoldStage::new(min_size, allow_boundary);
    let mut coverage = coverage.map(|c| CoverageStage::new(c, size.clone(), min_size));
    let stop = {
        let mut stages: Vec<&mut dyn Stage<RestrictedDelaunay<'_, S>>> =
            vec![&mut criteria, &mut manifold];
        if let Some(c) = coverage.as_mut() {
            stages.push(c);
        }
        Driver::rescan(&rd, &mut stages);
        let stop = driver.run("refine", &mut rd, &mut stages)?;
        for s in &stages {
            s.report(&mut report);
        }
        stop
    };
    let skipped = criteria.skipped();
    let end = RunEnd {
        start,
        stop,
        below_min_size: skipped,
    };
    let protected = protection.is_some();
    let unmet = |report: &Report| {
        if !report.manifold {
            return Some("output is not a 2-manifold".into());
        }
        if !report.closed && !allow_boundary {
            return Some("output is not closed".into());
        }
        // Facets below the minimum size are left as they are; when that
        // leaves the output under the angle bound, the run did not deliver
        // what was asked.
        // (With protection, triangles at protecting balls are exempt: checked below.)
        if skipped > 0 && angle_deg > 0.0 && !protected && report.min_angle_deg < angle_deg - 1e-9 {
            return Some(format!(
                "{skipped} facets were below the minimum size {:.3e} and left unrefined; the \
                 smallest angle is {:.2}° (a sharp feature or a detail below the minimum size: \
                 lower --min-size)",
                min_size, report.min_angle_deg
            ));
        }
        // A facet whose refinement point already is a vertex stays as it
        // is: say so if it still violates a criterion.
        let stuck_bad = rd.facets().filter(|(_, f)| f.stuck).count();
        (stuck_bad > 0).then(|| {
            format!(
                "{stuck_bad} facets violate a criterion but cannot be refined (their refinement \
                 point is already a vertex; a sharp feature?)"
            )
        })
    };
    let (mesh, mut report) = driver.finish(&rd, &rd, report, end, unmet);
    if let Some(p) = &protection {
        let (described, _) = crate::protect::describe(p, &mesh, angle_deg);
        if report.complete && (described.links_missing > 0 || described.corners_missing > 0) {
            report.complete = false;
            report.stop_reason = Some(format!(
                "{} of {} feature links and {} of {} corners are not in the output (protecting \
                 balls too large for the features here: lower --size)",
                described.links_missing,
                described.links,
                described.corners_missing,
                described.corners
            ));
        }
        let away = described.min_angle_away_from_balls_deg;
        if report.complete && skipped > 0 && angle_deg > 0.0 && away < angle_deg - 1e-9 {
            report.complete = false;
            report.stop_reason = Some(format!(
                "{skipped} facets were below the minimum size {min_size:.3e} and left \
                 unrefined; away from the protecting balls the smallest angle is {away:.2}° (a \
                 detail below the minimum size: lower --min-size)"
            ));
        }
        report.protection = Some(described);
    }
    let limited = driver.limited();
    let open = !report.manifold || (!report.closed && !allow_boundary);
    let unsealed = (open && !limited && !allow_boundary && surface.bounds_a_solid()).then(|| {
        let (dt, restricted) = rd.into_parts();
        crate::seal::Unsealed { dt, restricted }
    });
    Ok(Attempt {
        mesh,
        report,
        limited,
        protection,
        unsealed,
    })
}

/// Largest protecting ball radius per unit of the size bound: consecutive ball centers are
/// then about one size bound apart (CGAL's `edge_size`).
const BALL_PER_SIZE: f64 = 0.55;
/// How far a feature curve may stray from the output edge between two consecutive ball
/// centers, as a share of the distance bound (the facets' own approximation error adds to
/// it across the crease).
const CHORD_PER_DISTANCE: f64 = 0.5;

/// Spacing of the initial ring around each seed: the size bound there,
/// capped at a twentieth of the bounding-box diagonal.
fn initial_spacing<'a, S: Surface + ?Sized>(
    surface: &S,
    size: Option<&'a SizeBound>,
) -> impl Fn(DVec3) -> f64 + 'a {
    let cap = surface.bbox().diagonal() / 20.0;
    move |p: DVec3| match size.map(|s| s.at(p)) {
        Some(h) if h.is_finite() && h > 0.0 => h.min(cap),
        _ => cap,
    }
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::Ordering;

    use super::*;

    #[test]
    fn a_cancelled_run_stops_incomplete_with_the_reason_cancelled() {
        let sphere = oracle::implicit::builtin::sphere();
        let params = match crate::MeshingParams::new(
            crate::DelSmSurf1Params::default().with_uniform_size(0.1),
        )
        .resolve(sphere.bbox().diagonal())
        {
            Ok(crate::ResolvedParams::DelSmSurf1(p)) => p,
            other => panic!("{other:?}"),
        };
        let cancel = AtomicBool::new(false);
        // Cancel as soon as the initial sample is in.
        let mut progress = |p: Progress| {
            if p.phase == "initial" {
                cancel.store(true, Ordering::Relaxed);
            }
        };
        let (_, r) = run(&sphere, &params, &[], &mut progress, Some(&cancel)).expect("runs");
        assert!(!r.complete);
        assert_eq!(r.stop_reason.as_deref(), Some(crate::refine::CANCELLED));
        assert_eq!(r.insertions.keys().collect::<Vec<_>>(), ["initial"]);
        let (_, full) = run(&sphere, &params, &[], &mut |_| {}, None).expect("runs");
        assert!(full.complete && full.vertices > r.vertices, "{full:?}");
    }
}
