//! `--features ANGLE|off|FILE`: which sharp features `remesh` protects.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use std::time::Instant;

use glam::DVec3;
use mesh::{FeatureOptions, Features, TriMesh};
use oracle::{CreaseOptions, WindingSolid};
use serde_json::{json, Value};

use crate::error::CliError;

/// The default feature angle, degrees (CGAL's `detect_features` default).
pub const DEFAULT_FEATURE_ANGLE: f64 = 60.0;

/// What `--features` asked for.
#[derive(Clone, Debug, PartialEq)]
pub enum FeatureArg {
    /// Detect creases sharper than this many degrees (and boundaries of open inputs).
    Angle(f64),
    /// No protection.
    Off,
    /// Polylines from a file (CGAL's `.polylines.txt`: per line, a count then x y z each).
    File(PathBuf),
}

impl FromStr for FeatureArg {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        if s.eq_ignore_ascii_case("off") || s.eq_ignore_ascii_case("none") {
            return Ok(FeatureArg::Off);
        }
        if let Ok(a) = s.parse::<f64>() {
            if !(a > 0.0 && a < 180.0) {
                return Err(format!(
                    "the feature angle must be in (0, 180) degrees, got {s} (or 'off', or a \
                     polylines file)"
                ));
            }
            return Ok(FeatureArg::Angle(a));
        }
        Ok(FeatureArg::File(PathBuf::from(s)))
    }
}

impl FeatureArg {
    /// The value as it would be typed again (for `batch`'s child processes).
    pub fn to_arg(&self) -> String {
        match self {
            FeatureArg::Angle(a) => a.to_string(),
            FeatureArg::Off => "off".into(),
            FeatureArg::File(p) => p.display().to_string(),
        }
    }

    /// The cone points of an exact mesh input (`mesh::cone_points`) this argument selects:
    /// vertices where the surface comes to a point without a sharp edge (a cone tessellated
    /// as a fan), sharp at the feature angle on spheres of a quarter, half and all of the
    /// feature scale `length` (the size bound), so that a scan's pointed noise is none. None
    /// for a file's features and for `off`. Points of the creases that end up protected are
    /// left out by [`with_corners`]: a tip whose little creases the resolution drops as noise
    /// is a cone point all the same.
    pub fn cone_points(&self, mesh: &TriMesh, length: Option<f64>) -> Vec<DVec3> {
        match (self, length) {
            (FeatureArg::Angle(angle), Some(length)) => {
                mesh::cone_points::cone_points(mesh, *angle, 0.5 * length, &[])
            }
            _ => Vec::new(),
        }
    }

    /// The features of `mesh` this argument selects (`None` for `off` or when there are
    /// none), and its JSON description.
    ///
    /// # Errors
    /// An unreadable or malformed polylines file (exit 2).
    pub fn resolve(
        &self,
        mesh: &TriMesh,
        boundary: bool,
    ) -> Result<(Option<Features>, Value), CliError> {
        self.resolve_with(|angle_deg| {
            let options = FeatureOptions {
                angle_deg,
                boundary,
            };
            (mesh::detect_features(mesh, &options), json!({}))
        })
    }

    /// The features of the winding-number solid's boundary this argument selects: for an
    /// angle, its creases (see [`oracle::solid_creases`]), described with what the search
    /// found and how long it took. `size` is the run's size bound, if uniform: steps across
    /// cracks narrower than it are no creases ([`CreaseOptions::film_scale`]).
    ///
    /// # Errors
    /// An unreadable or malformed polylines file (exit 2).
    pub fn resolve_solid(
        &self,
        solid: &WindingSolid,
        size: Option<f64>,
    ) -> Result<(Option<Features>, Value), CliError> {
        self.resolve_with(|angle_deg| {
            let start = Instant::now();
            let options = CreaseOptions {
                angle_deg,
                film_scale: size.unwrap_or(0.0),
                ..Default::default()
            };
            let (features, r) = oracle::crease_features(solid, &options);
            let examples: Vec<[f64; 3]> = r.contact_examples.iter().map(|p| p.to_array()).collect();
            let described = json!({
                "creases_of": "winding_number_solid",
                "edge_pieces": r.edge_pieces,
                "crack_steps": r.crack_steps,
                "crossing_pairs": r.crossing_pairs,
                "crossing_pieces": r.crossing_pieces,
                "contact_pieces": r.contact_pieces,
                "contact_length": r.contact_length,
                "contact_examples": examples,
                "pairs_complete": r.pairs_complete,
                "seconds": start.elapsed().as_secs_f64(),
            });
            (features, described)
        })
    }

    /// Resolves the argument, `detect` giving the features of an angle and extra fields
    /// of their description.
    fn resolve_with(
        &self,
        detect: impl FnOnce(f64) -> (Features, Value),
    ) -> Result<(Option<Features>, Value), CliError> {
        let (features, source, mut described) = match self {
            FeatureArg::Off => return Ok((None, json!({ "source": "off" }))),
            FeatureArg::Angle(a) => {
                let (features, extra) = detect(*a);
                (features, json!(format!("angle {a}")), extra)
            }
            FeatureArg::File(path) => (
                read_polylines(path)?,
                json!(path.display().to_string()),
                json!({}),
            ),
        };
        described["source"] = source;
        described["curves"] = json!(features.curves.len());
        described["corners"] = json!(features.corners.len());
        Ok(((!features.is_empty()).then_some(features), described))
    }
}

/// Puts what [`mesh::feature_resolution::at_resolution`] did into the features' JSON
/// description: `curves` and `corners` become the resolved counts, the detected ones move to
/// `detected_curves` and `detected_corners`, and `resolution` holds the report.
pub fn describe_resolution(
    described: &mut Value,
    kept: &Features,
    report: &mesh::feature_resolution::ResolutionReport,
) {
    described["detected_curves"] = described["curves"].clone();
    described["detected_corners"] = described["corners"].clone();
    described["curves"] = json!(kept.curves.len());
    described["corners"] = json!(kept.corners.len());
    described["resolution"] = json!({
        "length": report.resolution,
        "components_dropped": report.components_dropped,
        "unsharp_dropped": report.unsharp_dropped,
        "spurs_dropped": report.spurs_dropped,
        "cycles_broken": report.cycles_broken,
        "corners_dropped": report.corners_dropped,
    });
}

/// What `implicit` protects: the creases of the surface's SDF tree (the built-ins that are
/// trees) or of its expression, what `--features` asked for, and where `--write-features`
/// writes.
#[derive(Clone, Debug, Default)]
pub struct ImplicitFeatures {
    /// The surface's SDF tree, whose creases `--features ANGLE` (the default) detects.
    pub tree: Option<oracle::implicit::Sdf>,
    /// The surface's expression, whose creases (where its smooth pieces meet at `abs`,
    /// `min`, `max`, `clamp`) and cone points `--features ANGLE` detects: the default when
    /// it has such kinks or functions that are not smooth everywhere (`sqrt`, ...).
    pub expression: Option<oracle::implicit::Expr>,
    /// `--features`, if given.
    pub requested: Option<FeatureArg>,
    /// Where the protected curves are written (`--write-features`: beside the output).
    pub write_to: Option<PathBuf>,
}

impl ImplicitFeatures {
    /// The defaults for the surface `spec` names: its tree when it is a built-in SDF tree,
    /// its expression when it is one.
    pub fn for_spec(spec: &str) -> Self {
        let spec = spec.trim();
        let builtin = oracle::implicit::builtin::NAMES.contains(&spec);
        ImplicitFeatures {
            tree: oracle::implicit::builtin::sdf_tree(spec),
            expression: (!builtin)
                .then(|| oracle::implicit::Expr::parse(spec).ok())
                .flatten(),
            ..Default::default()
        }
    }

    /// Whether features can be found without a file: a tree, or an expression with kinks
    /// (its creases) or functions that are not smooth everywhere (its cone points; an
    /// expression with neither has no features). What decides the default `--features`.
    pub fn detectable(&self) -> bool {
        self.tree.is_some()
            || self
                .expression
                .as_ref()
                .is_some_and(|e| e.kinks() > 0 || e.has_singular_functions())
    }

    /// The features this selects within `bbox` (`None` for `off` or when there are none),
    /// and their JSON description; `default` is what applies without `--features`.
    ///
    /// # Errors
    /// An angle for a surface without an SDF tree or an expression, or an unreadable or
    /// malformed polylines file (exit 2).
    pub fn resolve(
        &self,
        default: &FeatureArg,
        bbox: &oracle::Aabb,
    ) -> Result<(Option<Features>, Value), CliError> {
        let arg = self.requested.as_ref().unwrap_or(default);
        let start = std::time::Instant::now();
        let (features, source) = match arg {
            FeatureArg::Off => return Ok((None, json!({ "source": "off" }))),
            FeatureArg::Angle(a) => {
                let found = match (&self.tree, &self.expression) {
                    (Some(tree), _) => tree.features(*a),
                    (None, Some(expr)) => expr.features(bbox, *a),
                    (None, None) => {
                        return Err(CliError::input_msg(format!(
                            "--features {a}: the creases of this surface are not known (only \
                             expressions and the built-ins that are SDF trees have them)"
                        ))
                        .hint("give the creases as a polylines FILE, or drop --features"))
                    }
                };
                (found, json!(format!("angle {a}")))
            }
            FeatureArg::File(path) => (read_polylines(path)?, json!(path.display().to_string())),
        };
        let described = json!({
            "source": source,
            "curves": features.curves.len(),
            "corners": features.corners.len(),
            "seconds": start.elapsed().as_secs_f64(),
        });
        Ok(((!features.is_empty()).then_some(features), described))
    }
}

fn read_polylines(path: &Path) -> Result<Features, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        CliError::input_msg(format!(
            "cannot read the features file {}: {e}",
            path.display()
        ))
        .hint("--features takes an angle in degrees, 'off', or a polylines file")
    })?;
    let polylines = mesh::features::parse_polylines(&text)
        .map_err(|e| CliError::input_msg(format!("{}: {e}", path.display())))?;
    Ok(Features::from_polylines(polylines))
}

/// The polylines file written beside the output mesh: `<output>.polylines.txt`.
pub fn path_beside(output: &Path) -> PathBuf {
    let mut name = output.as_os_str().to_owned();
    name.push(".polylines.txt");
    PathBuf::from(name)
}

/// Writes the protected features to `path` (CGAL's polylines format).
///
/// # Errors
/// The file cannot be written (exit 1).
pub fn write_polylines_file(path: &Path, features: &Features) -> Result<(), CliError> {
    let mut text = Vec::new();
    mesh::features::write_polylines(features, &mut text)
        .and_then(|_| std::fs::write(path, &text))
        .map_err(|e| CliError::failure(anyhow::anyhow!("cannot write {}: {e}", path.display())))
}

/// `features` with the points `corners` added as corners without curves, but for those on
/// its curves or corners already.
pub fn with_corners(mut features: Features, corners: &[DVec3]) -> Features {
    let bits = |p: &DVec3| p.to_array().map(f64::to_bits);
    let taken: std::collections::HashSet<[u64; 3]> = features
        .corners
        .iter()
        .chain(features.curves.iter().flat_map(|c| c.points.iter()))
        .map(bits)
        .collect();
    let new: Vec<DVec3> = corners
        .iter()
        .copied()
        .filter(|c| !taken.contains(&bits(c)))
        .collect();
    features.corners.extend(new);
    features
}

/// A closed crease without corners, of at least this many edges, is not noise however small
/// against the size bound: the rim of a rod or of a hole drawn with 16 segments. Noise breaks
/// into open fragments between corners; no such loop is among the 675 curves of the noisy
/// torus above, nor the bunny's, the rocker arm's or a noisier bunny's 5248. Without this, a
/// rod a hundred times longer than thick (its two rims, all its creases, smaller than the size
/// bound) was taken for noise and its rims were rounded.
pub const LOOP_EDGES: usize = 8;

/// The length of the closed creases of at least [`LOOP_EDGES`] edges.
pub fn loop_length(features: &Features) -> f64 {
    features
        .curves
        .iter()
        .filter(|c| c.closed && c.points.len() >= LOOP_EDGES)
        .map(|c| c.length())
        .sum()
}
