//! Turning command-line words into surfaces: built-in names, expressions, bounding boxes.

use std::sync::Arc;

use glam::DVec3;
use oracle::implicit::{builtin, ImplicitSurface};
use oracle::{Aabb, FeatureSize, LfsParams, MeshSurface, PoleFeatureSize, Surface};

use crate::error::CliError;

/// Parses `xmin,ymin,zmin,xmax,ymax,zmax`.
pub fn parse_bbox(s: &str) -> Result<Aabb, CliError> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let hint = "give six numbers: --bbox xmin,ymin,zmin,xmax,ymax,zmax, e.g. --bbox -1,-1,-1,1,1,1";
    if parts.len() != 6 {
        return Err(CliError::input_msg(format!(
            "--bbox {s:?}: expected 6 comma-separated numbers, found {}",
            parts.len()
        ))
        .hint(hint));
    }
    let mut v = [0.0; 6];
    for (k, p) in parts.iter().enumerate() {
        v[k] = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                CliError::input_msg(format!("--bbox {s:?}: {p:?} is not a finite number"))
                    .hint(hint)
            })?;
    }
    let (min, max) = (DVec3::new(v[0], v[1], v[2]), DVec3::new(v[3], v[4], v[5]));
    if !(min.cmplt(max).all()) {
        return Err(CliError::input_msg(format!(
            "--bbox {s:?}: each minimum must be smaller than its maximum"
        ))
        .hint(hint));
    }
    Ok(Aabb::new(min, max))
}

/// The built-in surfaces with a one-line description, for `--list` and help.
pub fn builtin_list() -> Vec<(&'static str, String)> {
    builtin::NAMES
        .iter()
        .map(|&name| {
            let about = builtin::by_name(name)
                .map(|s| {
                    let b = s.bbox();
                    format!(
                        "bbox [{:.3}, {:.3}, {:.3}] .. [{:.3}, {:.3}, {:.3}]",
                        b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z
                    )
                })
                .unwrap_or_default();
            (name, about)
        })
        .collect()
}

/// A built-in surface by name, or an expression in x, y, z (negative inside) over `bbox`.
pub fn implicit(spec: &str, bbox: Option<&str>) -> Result<ImplicitSurface, CliError> {
    let bbox = bbox.map(parse_bbox).transpose()?;
    if let Some(s) = builtin::by_name(spec.trim()) {
        if bbox.is_some() {
            eprintln!(
                "warning: --bbox is ignored for the built-in surface {spec:?} (it has its own)"
            );
        }
        return Ok(s);
    }
    let names = builtin::NAMES.join(", ");
    let looks_like_name = !spec.is_empty()
        && spec
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        && !spec.contains(['x', 'y', 'z']);
    if looks_like_name {
        return Err(CliError::input_msg(format!(
            "{spec:?} is neither a built-in surface nor an expression in x, y, z"
        ))
        .hint(format!("built-ins: {names}")));
    }
    let Some(bbox) = bbox else {
        return Err(
            CliError::input_msg(format!("the expression {spec:?} needs a bounding box")).hint(
                format!("add --bbox xmin,ymin,zmin,xmax,ymax,zmax; or use a built-in: {names}"),
            ),
        );
    };
    let surface = ImplicitSurface::from_expression(spec, bbox).map_err(|e| {
        CliError::input_msg(format!("cannot parse the expression {spec:?}: {e}")).hint(
            "use x, y, z, numbers, + - * / ^ (or **), parentheses and functions like sqrt, sin, cos, abs, min, max; f < 0 inside",
        )
    })?;
    check_closed_in_bbox(&surface, "expression")?;
    Ok(surface)
}

/// Refuses a field that is negative (inside) somewhere on its bounding box
/// (`what` names it in the message: "expression", "function").
///
/// # Errors
/// Bad input (exit code 2), with the point and a hint.
pub fn check_closed_in_bbox(surface: &ImplicitSurface, what: &str) -> Result<(), CliError> {
    if let Some(p) = surface.inside_on_boundary(64) {
        return Err(CliError::input_msg(format!(
            "the {what} is negative (inside) at ({:.4}, {:.4}, {:.4}) on the bounding box: the surface is not closed inside --bbox",
            p.x, p.y, p.z
        ))
        .hint(format!("enlarge --bbox until the {what} is positive on all of its boundary (an unbounded surface needs clipping, e.g. max(f, box))")));
    }
    Ok(())
}

/// About `n` points on an implicit surface (octree sampling reaches every component).
pub fn implicit_samples(surface: &ImplicitSurface, n: usize, seed: u64) -> Vec<DVec3> {
    oracle::sample_surface(surface, n, seed)
        .into_iter()
        .map(|(p, _)| p)
        .collect()
}

/// Fraction of the bounding-box diagonal below which the lfs estimate is floored:
/// at sharp edges the medial axis touches the surface (lfs = 0), and `--eps` alone
/// would refine there without end.
pub const LFS_FLOOR_FRACTION: f64 = 1.0 / 200.0;

fn lfs_params(surface: &dyn Surface) -> LfsParams {
    LfsParams::default().with_min_size(surface.bbox().diagonal() * LFS_FLOOR_FRACTION)
}

/// The Voronoi-pole local feature size estimate of a mesh, for `--eps`.
pub fn mesh_feature_size(surface: &MeshSurface) -> Result<Arc<dyn FeatureSize>, CliError> {
    let lfs = PoleFeatureSize::for_mesh(surface, &lfs_params(surface))
        .map_err(|e| CliError::failure(anyhow::anyhow!("local feature size estimate: {e}")))?;
    Ok(Arc::new(lfs))
}

/// The local feature size of an implicit surface, for `--eps` (Voronoi poles of samples).
pub fn implicit_feature_size(surface: &ImplicitSurface) -> Result<Arc<dyn FeatureSize>, CliError> {
    let lfs = PoleFeatureSize::build(surface, &lfs_params(surface))
        .map_err(|e| CliError::failure(anyhow::anyhow!("local feature size estimate: {e}")))?;
    Ok(Arc::new(lfs))
}
