//! `surfmesh remesh` and `surfmesh implicit`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use oracle::{FeatureSize, MeshSurface, Surface};
use serde_json::{json, Value};
use surfmesh::{Algorithm, MeshingError, MeshingParams, SizeSpec};

use crate::error::{CliError, EXIT_INCOMPLETE};
use crate::progress::Bar;
use crate::report::{input_report_json, refusal_hints, run_json, run_summary};
use crate::surfaces;
use crate::{AlgoArg, ImplicitArgs, MeshOpts, RemeshArgs};

/// Default size bound: this fraction of the bounding-box diagonal.
pub const DEFAULT_SIZE_FRACTION: f64 = 1.0 / 50.0;
/// Default distance bound: this fraction of the bounding-box diagonal.
pub const DEFAULT_DISTANCE_FRACTION: f64 = 1.0 / 1000.0;

/// Checks the output path before any work: known extension, existing directory,
/// and not the input file.
fn check_output(output: &Path, input: Option<&Path>) -> Result<(), CliError> {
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

fn positive(name: &str, v: Option<f64>) -> Result<Option<f64>, CliError> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(CliError::input_msg(format!(
            "{name} must be a positive number, got {x}"
        ))),
        _ => Ok(v),
    }
}

fn set_threads(opts: &MeshOpts) -> Result<(), CliError> {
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

/// What the user asked for, resolved against the surface's scale.
struct Resolved {
    params: MeshingParams,
    json: Value,
}

/// Builds the meshing parameters. `lfs` is called only when `--eps` is given.
fn resolve(
    opts: &MeshOpts,
    diag: f64,
    lfs: impl FnOnce() -> Result<Arc<dyn FeatureSize>, CliError>,
) -> Result<(Resolved, Option<Arc<dyn FeatureSize>>), CliError> {
    let size = opts.size.map(|l| l.resolve(diag));
    let eps = positive("--eps", opts.eps)?;
    let distance = opts.distance.map(|l| l.resolve(diag));
    let min_size = opts.min_size.map(|l| l.resolve(diag));
    let lambda = positive("--lambda", opts.lambda)?;
    if !(opts.angle.is_finite() && (0.0..=60.0).contains(&opts.angle)) {
        return Err(CliError::input_msg(format!(
            "--angle must be between 0 and 60 degrees, got {}",
            opts.angle
        ))
        .hint("30 or less is guaranteed to terminate"));
    }
    let defaults = size.is_none() && eps.is_none() && distance.is_none();
    let (size, distance) = if defaults {
        (
            Some(diag * DEFAULT_SIZE_FRACTION),
            Some(diag * DEFAULT_DISTANCE_FRACTION),
        )
    } else {
        (size, distance)
    };
    let mut params = MeshingParams::default()
        .with_algorithm(match opts.algo {
            AlgoArg::Delsmsurf1 => Algorithm::DelSmSurf1,
            AlgoArg::Delsmsurf2 => Algorithm::DelSmSurf2,
        })
        .with_angle(opts.angle)
        .with_seed(opts.seed);
    let mut feature_size = None;
    match (size, eps) {
        (Some(h), None) => params = params.with_uniform_size(h),
        (None, Some(e)) => {
            feature_size = Some(lfs()?);
            params = params.with_size(SizeSpec::LfsRelative(e));
        }
        (Some(h), Some(e)) => {
            // Both: the smaller bound wins everywhere.
            let f = lfs()?;
            feature_size = Some(f.clone());
            params = params.with_size(SizeSpec::Field(Arc::new(move |p| h.min(e * f.lfs(p)))));
        }
        (None, None) => {}
    }
    if let Some(d) = distance {
        params = params.with_distance(d);
    }
    if let Some(m) = min_size {
        params = params.with_min_size(m);
    }
    if let Some(l) = lambda {
        params = params.with_lambda(l);
    }
    if let Some(n) = opts.max_vertices {
        if n < 4 {
            return Err(CliError::input_msg("--max-vertices must be at least 4"));
        }
        params = params.with_max_vertices(n);
    }
    let json = json!({
        "algorithm": format!("{:?}", opts.algo).to_lowercase(),
        "angle_deg": opts.angle,
        "size": size,
        "eps": eps,
        "distance": distance,
        "lambda": params.lambda,
        "min_size": min_size,
        "max_vertices": params.max_vertices,
        "seed": opts.seed,
        "defaults_used": defaults,
        "bbox_diagonal": diag,
    });
    Ok((Resolved { params, json }, feature_size))
}

fn meshing_error(e: MeshingError) -> CliError {
    match e {
        MeshingError::NoSurface => CliError::input(e).hint(
            "the bounding box must contain the surface: check --bbox, or that the expression is negative inside",
        ),
        MeshingError::InvalidParameter(_) => CliError::input(e),
        MeshingError::Unsupported(_) => CliError::input(e),
        other => CliError::failure(other),
    }
}

/// Runs the mesher on `surface`, writes the output, prints the report.
fn mesh_and_write(
    command: &str,
    surface: &dyn Surface,
    lfs: Option<Arc<dyn FeatureSize>>,
    resolved: Resolved,
    opts: &MeshOpts,
    output: &Path,
    extra: BTreeMap<&str, Value>,
) -> Result<u8, CliError> {
    let bar = Bar::new(!opts.quiet);
    bar.message("meshing");
    let result = surfmesh::mesh_surface(surface, lfs, &resolved.params, &mut |p| bar.update(&p));
    let (mesh, report) = result.map_err(meshing_error)?;
    bar.message(format!("writing {}", output.display()));
    meshio::write_mesh(output, &mesh).map_err(|e| {
        let mut e = CliError::from(e);
        e.code = crate::error::EXIT_FAILURE;
        e
    })?;
    bar.finish();
    if opts.json {
        let v = run_json(command, output, &report, resolved.json, extra);
        println!("{v}");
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

/// `surfmesh remesh INPUT -o OUTPUT`.
pub fn remesh(args: &RemeshArgs) -> Result<u8, CliError> {
    let opts = &args.opts;
    check_output(&args.output, Some(&args.input))?;
    meshio::Format::from_path(&args.input)?;
    set_threads(opts)?;
    let mesh = meshio::read_mesh(&args.input)?;
    let surface = MeshSurface::new(mesh)
        .map_err(|e| CliError::input_msg(format!("{}: {e}", args.input.display())))?;
    let report = surface.report();
    if let Err(refusal) = report.check_meshable(args.allow_open) {
        return Err(
            CliError::input_msg(format!("{}: {refusal}", args.input.display()))
                .hint(refusal_hints(&refusal)),
        );
    }
    let diag = surface.bbox().diagonal();
    let (mut resolved, lfs) = resolve(opts, diag, || surfaces::mesh_feature_size(&surface))?;
    resolved.params = resolved.params.with_allow_boundary(args.allow_open);
    resolved.json["allow_open"] = json!(args.allow_open);
    let mut extra = BTreeMap::new();
    extra.insert("input", json!(args.input.display().to_string()));
    extra.insert("input_report", input_report_json(report));
    mesh_and_write("remesh", &surface, lfs, resolved, opts, &args.output, extra)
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
    let spec = args.surface.as_deref().unwrap_or_default();
    let output = args
        .output
        .as_deref()
        .ok_or_else(|| CliError::input_msg("-o OUTPUT is required"))?;
    check_output(output, None)?;
    set_threads(opts)?;
    let surface = surfaces::implicit(spec, args.bbox.as_deref())?;
    let diag = surface.bbox().diagonal();
    let (resolved, lfs) = resolve(opts, diag, || surfaces::implicit_feature_size(&surface))?;
    let mut extra = BTreeMap::new();
    extra.insert("surface", json!(spec));
    let b = surface.bbox();
    extra.insert(
        "bbox",
        json!([b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z]),
    );
    mesh_and_write("implicit", &surface, lfs, resolved, opts, output, extra)
}
