//! `surfmesh remesh` and `surfmesh implicit`.

use glam::DVec3;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use oracle::implicit::ImplicitSurface;
use oracle::winding::WindingParams;
use oracle::{FeatureSize, MeshSurface, Surface, WindingSolid};
use serde_json::{json, Value};
use surfmesh::{
    AlgorithmParams, DelSmSurf1Params, DelSmSurf2Params, MeshingError, MeshingParams,
    ResolvedParams, SizeBound, SizeSpec,
};

use crate::error::{CliError, EXIT_INCOMPLETE};
use crate::features::{FeatureArg, ImplicitFeatures};
use crate::progress::Bar;
use crate::report::{input_report_json, refusal_hints, run_json, run_summary};
use crate::surfaces;
use crate::{AlgoArg, ImplicitArgs, InputMode, MeshOpts, RemeshArgs};

/// Checks the output path before any work: known extension, existing directory,
/// and not the input file.
pub fn check_output(output: &Path, input: Option<&Path>) -> Result<(), CliError> {
    meshio::Format::from_path(output).map_err(CliError::from)?;
    let dir = match output.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(CliError::input_msg(format!(
            "{}: the output directory {} does not exist",
            output.display(),
            dir.display()
        ))
        .hint("create it first, or choose another -o path"));
    }
    if output.is_dir() {
        return Err(CliError::input_msg(format!(
            "{}: the output path is a directory",
            output.display()
        )));
    }
    if let Some(input) = input {
        let same = match (std::fs::canonicalize(input), canonical_output(output)) {
            (Ok(a), Some(b)) => a == b,
            _ => false,
        };
        if same {
            return Err(CliError::input_msg(format!(
                "the output {} is the input file; refusing to overwrite it",
                output.display()
            ))
            .hint("choose another -o path"));
        }
    }
    Ok(())
}

/// The canonical path `output` will have (its directory canonicalised; the file may not exist yet).
fn canonical_output(output: &Path) -> Option<PathBuf> {
    if let Ok(p) = std::fs::canonicalize(output) {
        return Some(p);
    }
    let name = output.file_name()?;
    let dir = match output.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(std::fs::canonicalize(dir).ok()?.join(name))
}

/// Sizes rayon's global pool from `--threads`.
pub fn set_threads(opts: &MeshOpts) -> Result<(), CliError> {
    if let Some(n) = opts.threads {
        if n == 0 {
            return Err(CliError::input_msg("--threads must be at least 1"));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(CliError::failure)?;
    }
    Ok(())
}

/// What the user asked for, and what the library resolved it to (for the report).
#[derive(Clone)]
struct Resolved {
    params: MeshingParams,
    json: Value,
}

/// Refuses a flag the chosen algorithm would ignore (before any work).
fn check_flags_apply(opts: &MeshOpts, allow_open: bool) -> Result<(), CliError> {
    let (algo, flags, hint) = match opts.algo {
        AlgoArg::Delsmsurf1 => (
            "delsmsurf1",
            vec![("--lambda", opts.lambda.is_some())],
            "--lambda is DelSmSurf2's parameter: add --algo delsmsurf2, or drop it",
        ),
        AlgoArg::Delsmsurf2 => (
            "delsmsurf2",
            vec![
                ("--size", opts.size.is_some()),
                ("--eps", opts.eps.is_some()),
                ("--distance", opts.distance.is_some()),
                ("--angle", opts.angle.is_some()),
                ("--allow-open", allow_open),
            ],
            "DelSmSurf2 has no size, distance or angle bound and needs a closed input; \
             its quality parameter is --lambda. Drop the flag, or use --algo delsmsurf1",
        ),
    };
    match flags.iter().find(|(_, given)| *given) {
        None => Ok(()),
        Some((flag, _)) => {
            Err(CliError::input_msg(format!("{flag} does not apply to --algo {algo}")).hint(hint))
        }
    }
}

/// Checks the meshing options without a surface, as `batch` does before it starts
/// any model: the flags apply to the algorithm and the library accepts the values.
/// The checks do not depend on the bounding box (a relative length is valid for one
/// diagonal when it is for all), so a unit diagonal stands in for the models'.
pub fn check_options(opts: &MeshOpts, allow_open: bool) -> Result<(), CliError> {
    check_flags_apply(opts, allow_open)?;
    if let Some(e) = opts.eps {
        SizeSpec::check_eps(e).map_err(meshing_error)?;
    }
    // --eps needs a surface for its feature size; its value was checked above.
    let without_eps = MeshOpts {
        eps: None,
        ..opts.clone()
    };
    resolve(&without_eps, 1.0, allow_open, || {
        Err(CliError::failure(anyhow::anyhow!(
            "no feature size without a surface"
        )))
    })?;
    Ok(())
}

/// Builds the meshing parameters; the library fills in the defaults and checks the values.
/// `lfs` is called only when DelSmSurf1 gets `--eps`, after every other value passed.
fn resolve(
    opts: &MeshOpts,
    diag: f64,
    allow_open: bool,
    lfs: impl FnOnce() -> Result<Arc<dyn FeatureSize>, CliError>,
) -> Result<Resolved, CliError> {
    let algorithm: AlgorithmParams = match opts.algo {
        AlgoArg::Delsmsurf1 => {
            let mut p = DelSmSurf1Params::default().with_allow_boundary(allow_open);
            if let Some(a) = opts.angle {
                p = p.with_angle(a);
            }
            if let Some(h) = opts.size {
                p = p.with_uniform_size(h);
            }
            if let Some(d) = opts.distance {
                p = p.with_distance(d);
            }
            p.into()
        }
        AlgoArg::Delsmsurf2 => {
            let mut p = DelSmSurf2Params::default();
            if let Some(l) = opts.lambda {
                p = p.with_lambda(l);
            }
            p.into()
        }
    };
    let mut params = MeshingParams::new(algorithm).with_seed(opts.seed);
    if let Some(m) = opts.min_size {
        params = params.with_min_size(m);
    }
    if let Some(n) = opts.max_vertices {
        params = params.with_max_vertices(n);
    }
    let mut resolved = params.resolve(diag).map_err(meshing_error)?;
    if let (Some(e), AlgorithmParams::DelSmSurf1(p)) = (opts.eps, &mut params.algorithm) {
        // Both --eps and --size: the smaller bound wins everywhere.
        SizeSpec::check_eps(e).map_err(meshing_error)?;
        p.size = Some(SizeSpec::LfsRelative {
            eps: e,
            lfs: lfs()?,
            max: opts.size,
        });
        resolved = params.resolve(diag).map_err(meshing_error)?;
    }
    let json = params_json(&resolved, diag);
    Ok(Resolved { params, json })
}

/// The `params` object of the JSON report: what the run used. Options that do not
/// apply to the algorithm are null.
fn params_json(resolved: &ResolvedParams, diag: f64) -> Value {
    let (mut angle, mut size, mut eps, mut distance, mut lambda) = (None, None, None, None, None);
    let mut defaults_used = false;
    match resolved {
        ResolvedParams::DelSmSurf1(p) => {
            angle = Some(p.angle_deg);
            (size, eps) = match &p.size {
                Some(SizeBound::Uniform(h)) => (Some(*h), None),
                Some(SizeBound::LfsRelative { eps, max, .. }) => (*max, Some(*eps)),
                Some(SizeBound::Field(_)) | None => (None, None),
            };
            distance = p.distance;
            defaults_used = p.defaults_used;
        }
        ResolvedParams::DelSmSurf2(p) => lambda = Some(p.lambda),
    }
    json!({
        "algorithm": resolved.algorithm().name(),
        "angle_deg": angle,
        "size": size,
        "eps": eps,
        "distance": distance,
        "lambda": lambda,
        "min_size": resolved.min_size(),
        "max_vertices": resolved.max_vertices(),
        "seed": resolved.seed(),
        "defaults_used": defaults_used,
        "bbox_diagonal": diag,
    })
}

fn meshing_error(e: MeshingError) -> CliError {
    match e {
        MeshingError::NoSurface => CliError::input(e).hint(
            "the bounding box must contain the surface: check --bbox, or that the expression is negative inside",
        ),
        MeshingError::InvalidParameter(_) => CliError::input(e),
        MeshingError::Unsupported(_) => CliError::input(e),
        MeshingError::ThinnerThanMinSize {
            median_gap,
            thin_area,
            ..
        } => {
            // Separating the two sides takes samples about as close as the sides are.
            let vertices = thin_area / (median_gap * median_gap);
            let hint = format!(
                "lower --min-size to {:.3e} (half the gap) to mesh the thin part as it is: it \
                 then needs samples about as close as its sides, of the order of {:.1e} \
                 vertices; or thicken the part, or move the parts apart",
                0.5 * median_gap,
                vertices
            );
            CliError::input(e).hint(hint)
        }
        other => CliError::failure(other),
    }
}

/// Why no surface point was found, from the inside test on a grid over the bounding box:
/// every sample on one side says which mistake it is (the sign of the expression, or a box
/// inside the solid).
fn no_surface_error(surface: &dyn Surface, undefined: Option<&Undefined>) -> CliError {
    let mut inside = 0;
    for p in box_grid(surface.bbox()) {
        inside += usize::from(surface.is_inside(p));
    }
    let samples = (GRID + 1).pow(3);
    let e = CliError::input(MeshingError::NoSurface);
    if let Some(u) = undefined {
        let p = u.example;
        e.hint(format!(
            "the expression is undefined (NaN) at {} of {samples} samples of a grid over the \
             bounding box, e.g. at ({:.4}, {:.4}, {:.4}), and undefined counts as outside: a \
             sqrt or log of a negative number, or 0/0? Write the expression so that it is \
             defined (and positive) outside the solid",
            u.samples, p.x, p.y, p.z
        ))
    } else if inside == 0 {
        e.hint(format!(
            "all {samples} samples of a grid over the bounding box are outside: the surface \
             does not cross the box (an expression must be negative inside, positive outside)"
        ))
    } else if inside == samples {
        e.hint(format!(
            "all {samples} samples of a grid over the bounding box are inside: the box lies \
             within the solid; enlarge --bbox, or check the expression's sign"
        ))
    } else {
        e.hint(format!(
            "{inside} of {samples} samples of a grid over the bounding box are inside, but no \
             crossing was found: a part thinner than the grid's spacing?"
        ))
    }
}

/// Samples per axis, less one, of the grid over the bounding box that explains a surface not
/// found.
const GRID: usize = 16;

/// The points of a `(GRID + 1)³` grid over `b`.
fn box_grid(b: mesh::Aabb) -> impl Iterator<Item = DVec3> {
    (0..(GRID + 1).pow(3)).map(move |n| {
        let (i, j, k) = (
            n % (GRID + 1),
            n / (GRID + 1) % (GRID + 1),
            n / (GRID + 1).pow(2),
        );
        let t = DVec3::new(i as f64, j as f64, k as f64) / GRID as f64;
        b.min + t * (b.max - b.min)
    })
}

/// Where an implicit surface's expression is NaN on the grid of [`box_grid`].
#[derive(Clone, Copy, Debug)]
struct Undefined {
    samples: usize,
    example: DVec3,
}

impl Undefined {
    fn find(surface: &ImplicitSurface) -> Option<Self> {
        let points: Vec<DVec3> = box_grid(surface.bbox()).collect();
        let mut values = vec![0.0; points.len()];
        surface.values(&points, &mut values);
        let nan: Vec<DVec3> = points
            .iter()
            .zip(&values)
            .filter(|(_, v)| v.is_nan())
            .map(|(p, _)| *p)
            .collect();
        nan.first().map(|&example| Undefined {
            samples: nan.len(),
            example,
        })
    }
}

/// A meshing run ready to start: the surface, the checked parameters, and the
/// report's fields about the input. The CLI and the Python module build one
/// with [`remesh_job`] or [`implicit_job`], run it, and report on it.
pub struct Job {
    /// `"remesh"` or `"implicit"` (the report's `command`).
    pub command: &'static str,
    /// What is meshed: the input surface, its winding-number solid, or an implicit surface.
    pub surface: Box<dyn Surface>,
    resolved: Resolved,
    extra: BTreeMap<&'static str, Value>,
    /// Where an implicit surface's expression is NaN (named when no surface is found).
    undefined: Option<Undefined>,
}

impl Job {
    /// The parameters the run uses.
    pub fn params(&self) -> &MeshingParams {
        &self.resolved.params
    }

    /// Meshes the surface; `cancel`, once set, stops the run early (the report
    /// then says `complete: false`, `stop_reason: "cancelled"`).
    ///
    /// # Errors
    /// The library's errors, as bad input (exit code 2) or failures (1).
    pub fn run(
        &self,
        progress: &mut (dyn FnMut(surfmesh::Progress) + Send),
        cancel: Option<&AtomicBool>,
    ) -> Result<(mesh::TriMesh, surfmesh::Report), CliError> {
        surfmesh::mesh_surface_cancellable(
            self.surface.as_ref(),
            &self.resolved.params,
            progress,
            cancel,
        )
        .map_err(|e| match e {
            MeshingError::NoSurface => {
                no_surface_error(self.surface.as_ref(), self.undefined.as_ref())
            }
            e => meshing_error(e),
        })
    }

    /// The JSON report of a finished run (`--json`); `output` is the written file, if any.
    pub fn report_json(&self, output: Option<&Path>, report: &surfmesh::Report) -> Value {
        let extra = self.extra.clone();
        run_json(
            self.command,
            output,
            report,
            self.resolved.json.clone(),
            extra,
        )
    }
}

/// Runs the job, writes the output, prints the report.
fn mesh_and_write(job: &Job, opts: &MeshOpts, output: &Path) -> Result<u8, CliError> {
    let bar = Bar::new(!opts.quiet);
    bar.message("meshing");
    let (mesh, report) = job.run(&mut |p| bar.update(&p), None)?;
    if mesh.triangles.is_empty() {
        // Nothing to write: say why rather than fail in the writer.
        let why = report.stop_reason.as_deref().unwrap_or("no reason given");
        return Err(CliError::failure(anyhow::anyhow!(
            "the mesher produced no triangles ({why}); {} was not written",
            output.display()
        ))
        .hint(match opts.algo {
            AlgoArg::Delsmsurf2 => {
                "DelSmSurf2 needs a smooth surface; for sharp edges and corners use delsmsurf1 \
                 (the default), which protects them. Otherwise a smaller --size lets the sample \
                 find a thin surface"
            }
            AlgoArg::Delsmsurf1 => {
                "a smaller --size (or --min-size) lets the sample find a surface thinner or \
                 smaller than the size bound"
            }
        }));
    }
    bar.message(format!("writing {}", output.display()));
    meshio::write_mesh(output, &mesh).map_err(|e| {
        let mut e = CliError::from(e);
        e.code = crate::error::EXIT_FAILURE;
        e
    })?;
    bar.finish();
    if opts.json {
        println!("{}", job.report_json(Some(output), &report));
    } else if !opts.quiet {
        println!("{}", run_summary(output, &report));
    }
    if !report.complete {
        if !opts.json && !opts.quiet {
            eprintln!(
                "warning: the run stopped early ({}); the output is incomplete",
                report.stop_reason.as_deref().unwrap_or("no reason given")
            );
        }
        return Ok(EXIT_INCOMPLETE);
    }
    Ok(0)
}

/// What the features are detected on: the input mesh, or its winding-number solid.
enum FeatureSource<'a> {
    /// The input's sharp edges (and its boundary with `--allow-open`).
    Mesh(&'a mesh::TriMesh, bool),
    /// The creases of the solid's boundary.
    Solid(&'a WindingSolid),
}

/// Below this share of the detected creases' length left once the pieces smaller than the
/// size bound are dropped (sets of curves smaller than it, spurs and little cycles shorter:
/// [`mesh::feature_resolution::at_resolution`] without its sharpness test), the detected
/// creases are taken for the noise of a scan, and only the ones the size bound resolves (with
/// the sharpness test) are protected. Clean CAD exports and fandisk keep all of their
/// length, suzanne 98%, the teapot's solid 86%, the cow 80%, a crease band cut across by a
/// scan's triangles 78–89%; the bunny and the rocker arm, scans, keep 29% and 30% (specks of
/// sharp edges), and noisy scans 11–43% (a torus with noise of 0.1% of its diagonal: 19%, 675
/// curves of noise). The sharpness test stays out of this share: the mean normal over a
/// narrow tube cancels out, and the teapot's spout–body crease would count as noise. Closed
/// creases of [`crate::features::LOOP_EDGES`] edges or more count as large whatever their size.
const NOISE_SHARE: f64 = 0.5;

/// Puts the features `--features` selects on `source` into the DelSmSurf1 parameters and
/// the report; returns them. Detected creases are kept as `scale` (`--feature-scale`)
/// resolves them ([`mesh::feature_resolution::at_resolution`]); without it, as the size bound
/// resolves them when most of their length is in pieces smaller than it ([`NOISE_SHARE`]), and
/// otherwise all of them, with the resolved ones as the fallback should their protection
/// fail ([`surfmesh::DelSmSurf1Params::coarse_features`]).
fn protect_features(
    requested: Option<&FeatureArg>,
    opts: &MeshOpts,
    source: FeatureSource<'_>,
    scale: Option<f64>,
    resolved: &mut Resolved,
) -> Result<Option<mesh::Features>, CliError> {
    let default = default_features(opts, true);
    check_features_apply(opts, requested)?;
    let arg = requested.cloned().unwrap_or(default);
    let (mut features, mut described) = match source {
        FeatureSource::Mesh(mesh, boundary) => arg.resolve(mesh, boundary)?,
        FeatureSource::Solid(solid) => arg.resolve_solid(solid, resolved.json["size"].as_f64())?,
    };
    let cones = match source {
        FeatureSource::Mesh(mesh, _) => {
            arg.cone_points(mesh, scale.or(resolved.json["size"].as_f64()))
        }
        FeatureSource::Solid(_) => Vec::new(),
    };
    if let (FeatureArg::Angle(_), FeatureSource::Mesh(..)) = (&arg, &source) {
        described["cone_points"] = json!(0);
    }
    // Detected creases are kept as the scale resolves them. A file's curves are the user's,
    // and an open input's boundary curves must all stay: both are taken as given.
    let faces = match source {
        FeatureSource::Mesh(mesh, false) => Some(mesh),
        FeatureSource::Mesh(_, true) => None,
        FeatureSource::Solid(solid) => Some(solid.mesh_surface().mesh()),
    };
    let (FeatureArg::Angle(angle), Some(found), Some(faces)) = (&arg, &features, faces) else {
        return Ok(use_features(features, described, resolved, &cones));
    };
    let size = resolved.json["size"].as_f64();
    let Some(length) = scale.or(size) else {
        return Ok(use_features(features, described, resolved, &cones));
    };
    // The share of the detected length in pieces at least as large as the size bound, or in
    // loops of many edges (kept or not).
    let share = scale.is_none().then(|| {
        let (large, _) = mesh::feature_resolution::at_resolution(found, length, *angle, None);
        let dropped_loops =
            (crate::features::loop_length(found) - crate::features::loop_length(&large)).max(0.0);
        (large.total_length() + dropped_loops) / found.total_length().max(f64::MIN_POSITIVE)
    });
    described["large_length_share"] = json!(share);
    let (kept, report) =
        mesh::feature_resolution::at_resolution(found, length, *angle, Some(faces));
    if share.is_none_or(|share| share < NOISE_SHARE) {
        crate::features::describe_resolution(&mut described, &kept, &report);
        described["resolution"]["auto"] = json!(scale.is_none());
        features = (!kept.is_empty()).then_some(kept);
        return Ok(use_features(features, described, resolved, &cones));
    }
    let coarse = (report.changed() && !kept.is_empty()).then_some(kept);
    described["coarse_curves"] = json!(coarse.as_ref().map(|k| k.curves.len()));
    let features = use_features(features, described, resolved, &cones);
    if let (Some(k), AlgorithmParams::DelSmSurf1(p)) = (coarse, &mut resolved.params.algorithm) {
        *p = std::mem::take(p).with_coarse_features(crate::features::with_corners(k, &cones));
    }
    Ok(features)
}

/// Refuses `--feature-scale` where there are no detected creases for it to act on: with
/// `--features off` or a polylines file, with DelSmSurf2, and with `--allow-open` (whose
/// boundary curves must all be protected).
fn check_feature_scale(
    scale: Option<surfmesh::Length>,
    features: Option<&FeatureArg>,
    opts: &MeshOpts,
    allow_open: bool,
) -> Result<(), CliError> {
    if scale.is_none() {
        return Ok(());
    }
    let arg = features.cloned().unwrap_or(default_features(opts, true));
    if !matches!(arg, FeatureArg::Angle(_)) {
        return Err(CliError::input_msg(
            "--feature-scale applies to detected creases, and there are none to detect here",
        )
        .hint("use it with --features ANGLE (the default with delsmsurf1), or drop it"));
    }
    if allow_open {
        return Err(CliError::input_msg(
            "--feature-scale does not apply with --allow-open: every boundary curve is protected",
        )
        .hint("drop --feature-scale, or mesh the closed winding-number solid (--input solid)"));
    }
    Ok(())
}

/// `--features` without the flag: the default angle with DelSmSurf1 when `detectable`, off
/// otherwise.
fn default_features(opts: &MeshOpts, detectable: bool) -> FeatureArg {
    match opts.algo {
        AlgoArg::Delsmsurf1 if detectable => {
            FeatureArg::Angle(crate::features::DEFAULT_FEATURE_ANGLE)
        }
        _ => FeatureArg::Off,
    }
}

/// Refuses `--features` (other than `off`) with DelSmSurf2, which has no protection.
fn check_features_apply(opts: &MeshOpts, requested: Option<&FeatureArg>) -> Result<(), CliError> {
    if let (AlgoArg::Delsmsurf2, Some(f)) = (opts.algo, requested) {
        if *f != FeatureArg::Off {
            return Err(CliError::input_msg("--features does not apply to --algo delsmsurf2")
                .hint("DelSmSurf2 has no feature protection: drop --features, or use --algo delsmsurf1"));
        }
    }
    Ok(())
}

/// Puts resolved features into the DelSmSurf1 parameters and their description into the
/// report's `params.features`; returns them.
fn use_features(
    features: Option<mesh::Features>,
    mut described: Value,
    resolved: &mut Resolved,
    cones: &[DVec3],
) -> Option<mesh::Features> {
    let features = match features {
        None if cones.is_empty() => None,
        f => {
            // Cone points on a kept curve or corner are protected already.
            let before = f.as_ref().map_or(0, |f| f.corners.len());
            let f = crate::features::with_corners(f.unwrap_or_default(), cones);
            described["cone_points"] = json!(f.corners.len() - before);
            Some(f)
        }
    };
    resolved.json["features"] = described;
    if let (Some(f), AlgorithmParams::DelSmSurf1(p)) = (&features, &mut resolved.params.algorithm) {
        *p = std::mem::take(p).with_features(f.clone());
    }
    features
}

/// `surfmesh remesh INPUT -o OUTPUT`.
pub fn remesh(args: &RemeshArgs) -> Result<u8, CliError> {
    let opts = &args.opts;
    check_flags_apply(opts, args.remesh.allow_open)?;
    check_output(&args.output, Some(&args.input))?;
    meshio::Format::from_path(&args.input)?;
    set_threads(opts)?;
    let (mesh, read) = read_for_remesh(args)?;
    let job = remesh_job(
        mesh,
        &read,
        &args.input,
        opts,
        args.remesh.allow_open,
        args.remesh.input_mode,
        args.remesh.features.as_ref(),
        args.remesh.feature_scale,
        args.remesh
            .write_features
            .then(|| crate::features::path_beside(&args.output))
            .as_deref(),
    )?;
    mesh_and_write(&job, opts, &args.output)
}

/// The remesh run of a mesh read (and welded) from `input`: the input's
/// defects decide, with `mode`, whether the surface itself or its
/// winding-number solid is meshed; the report gets the input's fields.
/// `features` selects the protected features (`None`: the default for the input and
/// algorithm) and `write_features`, when given, is the polylines file they are written to.
///
/// # Errors
/// A flag that does not apply, a refused input (with repair hints), an empty
/// solid, or a bad parameter: bad input (exit code 2).
// The command line's remesh options one by one, shared with the Python module.
#[allow(clippy::too_many_arguments)]
pub fn remesh_job(
    mesh: mesh::TriMesh,
    read: &meshio::ReadReport,
    input: &Path,
    opts: &MeshOpts,
    allow_open: bool,
    mode: InputMode,
    features: Option<&FeatureArg>,
    feature_scale: Option<surfmesh::Length>,
    write_features: Option<&Path>,
) -> Result<Job, CliError> {
    check_flags_apply(opts, allow_open)?;
    check_feature_scale(feature_scale, features, opts, allow_open)?;
    let surface = MeshSurface::new(mesh)
        .map_err(|e| CliError::input_msg(format!("{}: {e}", input.display())))?;
    let report = surface.report();
    let refusal = report.check_meshable(allow_open).err();
    let solid_because = match (mode, &refusal) {
        (InputMode::Exact, Some(refusal)) => {
            return Err(
                CliError::input_msg(format!("{}: {refusal}", input.display()))
                    .hint(refusal_hints(refusal)),
            );
        }
        (InputMode::Exact, None) | (InputMode::Auto, None) => None,
        (InputMode::Auto, Some(refusal)) => Some(refusal.to_string()),
        (InputMode::Solid, _) => Some("--input solid".to_string()),
    };
    let diag = surface.bbox().diagonal();
    let scale = feature_scale.map(|l| l.resolve(diag));
    let mut resolved = resolve(opts, diag, allow_open, || {
        surfaces::mesh_feature_size(&surface)
    })?;
    resolved.json["allow_open"] = json!(allow_open);
    let mut extra = BTreeMap::new();
    extra.insert("input", json!(input.display().to_string()));
    let mut input_report = input_report_json(report);
    input_report["meshed_as"] = json!(if solid_because.is_some() {
        "winding_number_solid"
    } else {
        "surface"
    });
    input_report["solid_because"] = json!(solid_because);
    input_report["read"] = json!({
        "file_vertices": read.file_vertices,
        "merged_identical": read.merged_identical,
        "merged_within_tolerance": read.merged_within_tolerance,
        "weld_distance": read.weld_distance,
        "merged_in_cracks": read.merged_in_cracks,
        "crack_weld_distance": read.crack_weld_distance,
        "t_junction_vertices": read.t_junction_vertices,
    });
    extra.insert("input_report", input_report);
    if !opts.quiet && !opts.json && read.merged_within_tolerance > 0 {
        eprintln!(
            "note: {} vertices welded to a neighbour within {:.3e} (--weld-tolerance)",
            read.merged_within_tolerance, read.weld_distance
        );
    }
    if !opts.quiet && !opts.json && read.merged_in_cracks > 0 {
        eprintln!(
            "note: {} boundary vertices welded to another within {:.3e} to close cracks",
            read.merged_in_cracks, read.crack_weld_distance
        );
    }
    if !opts.quiet && !opts.json && read.t_junction_vertices > 0 {
        eprintln!(
            "note: {} vertices lay on another triangle's open edge (T-junctions); those edges \
             were split at them",
            read.t_junction_vertices
        );
    }
    let job = |surface: Box<dyn Surface>, resolved: Resolved, extra| Job {
        command: "remesh",
        surface,
        resolved,
        extra,
        undefined: None,
    };
    let Some(why) = solid_because else {
        let source = FeatureSource::Mesh(surface.mesh(), allow_open);
        let protected = protect_features(features, opts, source, scale, &mut resolved)?;
        write_features_beside(protected.as_ref(), write_features, opts)?;
        return Ok(job(Box::new(surface), resolved, extra));
    };
    let solid = WindingSolid::from_mesh_surface(surface, WindingParams::default());
    if solid.is_empty() {
        return Err(CliError::input_msg(format!(
            "{}: the input encloses no volume: its winding-number solid {{ w >= 1/2 }} is empty \
             (a single open sheet?)",
            input.display()
        ))
        .hint("pass --allow-open --input exact to remesh it as a surface with boundary"));
    }
    // An open sheet that is not flat has a solid too, but only slivers where w creeps over
    // 1/2 along its concave bends: meshing them takes long and gives junk of high genus.
    let enclosure = solid.enclosure();
    if enclosure < MIN_ENCLOSURE {
        return Err(CliError::input_msg(format!(
            "{}: the input encloses almost no volume: {:.1}% of its area has the winding \
             number near 1 on one side and near 0 on the other (an open sheet, or open sheets, \
             rather than the skin of a solid)",
            input.display(),
            100.0 * enclosure
        ))
        .hint("pass --allow-open --input exact to remesh it as a surface with boundary"));
    }
    if let Some(report) = extra.get_mut("input_report") {
        report["solid_enclosure"] = json!(enclosure);
    }
    if !opts.quiet && !opts.json && enclosure < NOTE_ENCLOSURE {
        eprintln!(
            "note: only {:.0}% of the input's area bounds its winding-number solid clearly; the \
             rest (open sheets?) gives slivers of solid at most",
            100.0 * enclosure
        );
    }
    if !opts.quiet && !opts.json {
        eprintln!("note: meshing the boundary of the input's winding-number solid ({why})");
    }
    let source = FeatureSource::Solid(&solid);
    let protected = protect_features(features, opts, source, scale, &mut resolved)?;
    let contacts = &resolved.json["features"]["contact_pieces"];
    if !opts.quiet && !opts.json && contacts.as_u64().is_some_and(|n| n > 0) {
        let at = &resolved.json["features"]["contact_examples"][0];
        eprintln!(
            "note: parts of the solid touch along {contacts} curve pieces (e.g. at {at}): its \
             boundary is not a manifold there, and the run may stop incomplete"
        );
    }
    write_features_beside(protected.as_ref(), write_features, opts)?;
    Ok(job(Box::new(solid), resolved, extra))
}

/// Below this share of the input's area bounding the winding-number solid clearly
/// ([`WindingSolid::enclosure`]), the input is refused as having no inside: open sheets
/// give 0, closed and holed solids 0.7 to 1 (overlapping shells and inner walls lower it).
const MIN_ENCLOSURE: f64 = 0.05;
/// Below this share a note says that the rest of the input bounds no solid.
const NOTE_ENCLOSURE: f64 = 0.5;

/// `--write-features`: writes the protected curves to `path` (the CLI's is beside the output).
fn write_features_beside(
    features: Option<&mesh::Features>,
    path: Option<&Path>,
    opts: &MeshOpts,
) -> Result<(), CliError> {
    if let (Some(f), Some(path)) = (features, path) {
        crate::features::write_polylines_file(path, f)?;
        if !opts.quiet && !opts.json {
            eprintln!("note: feature curves written to {}", path.display());
        }
    }
    Ok(())
}

/// Reads the input with the weld tolerance of the command line. A relative
/// tolerance is what meshio takes; an absolute one is converted with the
/// diagonal of a first, exactly welded read.
fn read_for_remesh(args: &RemeshArgs) -> Result<(mesh::TriMesh, meshio::ReadReport), CliError> {
    let fraction = match args.remesh.weld_tolerance {
        None => meshio::DEFAULT_WELD_TOLERANCE,
        Some(surfmesh::Length::Relative(f)) => f,
        Some(surfmesh::Length::Absolute(d)) => {
            let exact = meshio::read_mesh_with(
                &args.input,
                &meshio::ReadOptions::default().with_weld_tolerance(0.0),
            )?;
            let diag = exact.0.bbox().diagonal();
            if diag > 0.0 {
                d / diag
            } else {
                0.0
            }
        }
    };
    // An explicit tolerance is taken as the whole weld: no crack closing beyond it.
    let options = meshio::ReadOptions::default()
        .with_weld_tolerance(fraction)
        .with_close_cracks(args.remesh.weld_tolerance.is_none());
    Ok(meshio::read_mesh_with(&args.input, &options)?)
}

/// `surfmesh implicit SURFACE -o OUTPUT`.
pub fn implicit(args: &ImplicitArgs) -> Result<u8, CliError> {
    if args.list {
        for (name, about) in surfaces::builtin_list() {
            println!("{name:<18} {about}");
        }
        return Ok(0);
    }
    let opts = &args.opts;
    check_flags_apply(opts, false)?;
    let spec = args.surface.as_deref().unwrap_or_default();
    let output = args
        .output
        .as_deref()
        .ok_or_else(|| CliError::input_msg("-o OUTPUT is required"))?;
    check_output(output, None)?;
    set_threads(opts)?;
    let surface = surfaces::implicit(spec, args.bbox.as_deref())?;
    let features = ImplicitFeatures {
        requested: args.features.clone(),
        write_to: args
            .write_features
            .then(|| crate::features::path_beside(output)),
        ..ImplicitFeatures::for_spec(spec)
    };
    let job = implicit_job(surface, spec, opts, &features)?;
    mesh_and_write(&job, opts, output)
}

/// The run of an implicit surface; `spec` is what the report names it
/// (the built-in name or the expression); `features` says which sharp features are
/// protected (by default the creases of a built-in SDF tree, with DelSmSurf1).
///
/// # Errors
/// A flag that does not apply, a bad parameter, `--features ANGLE` for a surface without an
/// SDF tree or a bad features file: bad input (exit code 2).
pub fn implicit_job(
    surface: ImplicitSurface,
    spec: &str,
    opts: &MeshOpts,
    features: &ImplicitFeatures,
) -> Result<Job, CliError> {
    check_flags_apply(opts, false)?;
    check_features_apply(opts, features.requested.as_ref())?;
    let diag = surface.bbox().diagonal();
    let mut resolved = resolve(opts, diag, false, || {
        surfaces::implicit_feature_size(&surface)
    })?;
    let default = default_features(opts, features.detectable());
    let (found, described) = features.resolve(&default, &surface.bbox())?;
    let protected = use_features(found, described, &mut resolved, &[]);
    write_features_beside(protected.as_ref(), features.write_to.as_deref(), opts)?;
    let mut extra = BTreeMap::new();
    extra.insert("surface", json!(spec));
    let b = surface.bbox();
    extra.insert(
        "bbox",
        json!([b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z]),
    );
    let undefined = Undefined::find(&surface);
    if let Some(u) = &undefined {
        extra.insert("undefined_samples", json!(u.samples));
    }
    Ok(Job {
        command: "implicit",
        surface: Box::new(surface),
        resolved,
        extra,
        undefined,
    })
}
