//! The command-line arguments of `remesh`, `implicit`, `check` and `batch` (clap),
//! shared with front ends that build them without parsing a command line (the Python module).

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use surfmesh::Length;

/// What `remesh` meshes (see `--input`).
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum InputMode {
    /// The input surface where it is clean, its winding-number solid otherwise.
    Auto,
    /// The input surface; dirty inputs are refused.
    Exact,
    /// The boundary of the input's winding-number solid.
    Solid,
}

/// Which refinement algorithm to run.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum AlgoArg {
    /// Boissonnat–Oudot: size, shape and distance criteria, then a manifold pass.
    Delsmsurf1,
    /// Cheng–Dey–Ramos–Ray: refinement driven by the topological ball property.
    Delsmsurf2,
}

/// A length flag: a number in model units, or a percentage of the bounding-box
/// diagonal (`2%`); the library decides which values are allowed.
fn parse_length(s: &str) -> Result<Length, String> {
    s.parse::<Length>().map_err(|e| e.to_string())
}

/// A surface argument, which may start with `-` (`-0.1*ln(...)`): refuses only what
/// is a mistyped or misplaced flag (`--bogus`), which would otherwise be taken for the
/// surface. An expression cannot start with `--` followed by a letter.
fn parse_surface(s: &str) -> Result<String, String> {
    match s.strip_prefix("--") {
        Some(word) if word.starts_with(|c: char| c.is_ascii_alphabetic()) => Err(format!(
            "{s} is not an option here (see --help), and a surface cannot start with --"
        )),
        _ => Ok(s.to_string()),
    }
}

/// Options shared by `remesh` and `implicit`.
#[derive(Args, Debug, Clone)]
pub struct MeshOpts {
    /// Refinement algorithm.
    #[arg(long, value_enum, default_value_t = AlgoArg::Delsmsurf1)]
    pub algo: AlgoArg,
    /// DelSmSurf1: minimum triangle angle in degrees, 0 to 30 (Delaunay refinement is
    /// guaranteed to terminate up to 30; 0 = off). Default: 30.
    #[arg(long, value_name = "DEG")]
    pub angle: Option<f64>,
    /// DelSmSurf1: bound on the surface Delaunay ball radius (≈ triangle size): a length,
    /// or a percentage of the bounding-box diagonal such as `2%`.
    /// Default when none of --size/--eps/--distance is given: 2% (diagonal / 50).
    #[arg(long, value_name = "H", value_parser = parse_length)]
    pub size: Option<Length>,
    /// DelSmSurf1: size relative to the local feature size: ball radius ≤ E·lfs (0.09
    /// guarantees topology).
    /// lfs is estimated from Voronoi poles of surface samples and floored at 0.5% of the
    /// bounding-box diagonal (sharp edges have lfs 0). Combined with --size, the smaller wins.
    #[arg(long, value_name = "E")]
    pub eps: Option<f64>,
    /// DelSmSurf1: approximation bound (facet circumcenter to surface distance): a length
    /// or a percentage of the bounding-box diagonal.
    /// Default when none of --size/--eps/--distance is given: 0.1% (diagonal / 1000).
    #[arg(long, value_name = "D", value_parser = parse_length)]
    pub distance: Option<Length>,
    /// DelSmSurf2: quality parameter λ (radius–edge ratio ≤ 1+λ). Default: 0.3.
    #[arg(long, value_name = "L")]
    pub lambda: Option<f64>,
    /// Never refine balls smaller than this (a length or a percentage of the
    /// bounding-box diagonal; default: 0.1%).
    #[arg(long, value_name = "H", value_parser = parse_length)]
    pub min_size: Option<Length>,
    /// Stop once this many vertices are inserted (output marked incomplete, exit code 3).
    #[arg(long, value_name = "N")]
    pub max_vertices: Option<usize>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Seed of the randomised parts (runs are reproducible for a given seed).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub seed: u64,
    /// No progress bar and no summary (errors are still printed).
    #[arg(short, long)]
    pub quiet: bool,
    /// Print exactly one JSON object with the run's report on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The options of `remesh` that are not meshing parameters (shared with `batch`).
#[derive(Args, Debug, Clone)]
pub struct RemeshOpts {
    /// Accept an open (but otherwise manifold, non-self-intersecting) input, such as a
    /// scan with holes, and produce a manifold mesh with boundary. Without it, open
    /// inputs are refused with an explanation. DelSmSurf1 only.
    #[arg(long)]
    pub allow_open: bool,
    /// Weld vertices closer than this to one another: a length or a percentage of the
    /// bounding-box diagonal (CAD exports repeat a vertex per face with rounding
    /// differences). Default: 1e-4% (1e-6 of the diagonal), and then boundary vertices
    /// within 1e-2% of one another where that closes at least half of the boundary edges
    /// (cracks); a value given here is the whole weld, and 0 welds identical positions
    /// only.
    #[arg(long, value_name = "D", value_parser = parse_length)]
    pub weld_tolerance: Option<surfmesh::Length>,
    /// What to mesh. `exact`: the input surface itself (refused, with its defects
    /// listed, unless it is closed, manifold and free of self-intersections, or open
    /// with --allow-open). `solid`: the boundary of the input's winding-number solid
    /// { w >= 1/2 }, closed whatever the input (overlapping shells, holes, flipped or
    /// duplicate faces), its creases protected like the input's sharp edges (see
    /// --features). `auto` (the default): exact where the input allows it, the solid
    /// otherwise; a clean input is meshed exactly as with `exact`. Where parts of the
    /// solid come within about --min-size of each other (near-touching shells, an open
    /// end lying on another part) the run can still stop incomplete (exit code 3).
    #[arg(long = "input", value_enum, default_value_t = InputMode::Auto)]
    pub input_mode: InputMode,
    /// Sharp features to keep: ANGLE (degrees) protects every edge whose faces' normals
    /// differ by ANGLE or more (within 0.01°), chained into curves, plus the boundary with
    /// --allow-open, and the tips of cones that no sharp edge reaches (a cone tessellated as a
    /// fan: vertices whose faces' normals differ by ANGLE or more on spheres of a quarter,
    /// half and all of the size bound, or of --feature-scale, around them); `off` rounds
    /// creases off at the size bound; FILE reads polylines (CGAL's .polylines.txt: per line a
    /// point count, then x y z per point). Protected curves come out as chains of mesh edges
    /// and their corners and tips as vertices. For the winding-number
    /// solid (--input solid, or auto on a dirty input) ANGLE selects the creases of the
    /// solid's boundary instead: sharp input edges where they are on the boundary, and the
    /// curves where crossing triangles make the boundary turn by more than ANGLE. Default:
    /// 60 with delsmsurf1; delsmsurf2 has no protection.
    #[arg(long, value_name = "ANGLE|off|FILE")]
    pub features: Option<crate::features::FeatureArg>,
    /// Protect only the detected creases the output can resolve at this length (a length
    /// or a percentage of the bounding-box diagonal; the --size is a good value): sets of
    /// curves smaller than it, spurs shorter than it, the little loops of a band of sharp
    /// edges, and curves sharp only at the input's scale (the mean normals of the faces
    /// within this length on their two sides differ by less than half the feature angle)
    /// are not protected. For noisy scans, whose noise makes single edges sharp. Default:
    /// the size bound when most of the detected creases' length is in pieces smaller than
    /// it (a scan's noise; the report's features.resolution.auto says so), otherwise every detected
    /// crease is protected, and the resolved ones only if that fails. 0 protects every
    /// detected crease.
    #[arg(long, value_name = "L", value_parser = parse_length)]
    pub feature_scale: Option<surfmesh::Length>,
    /// Also write the protected feature curves beside the output, as
    /// OUTPUT.polylines.txt.
    #[arg(long)]
    pub write_features: bool,
}

/// `surfmesh remesh`.
#[derive(Args, Debug)]
pub struct RemeshArgs {
    /// Input triangle mesh (must be closed and manifold).
    pub input: PathBuf,
    /// Output mesh; the format follows the extension.
    #[arg(short, long, value_name = "OUTPUT")]
    pub output: PathBuf,
    #[command(flatten)]
    pub remesh: RemeshOpts,
    #[command(flatten)]
    pub opts: MeshOpts,
}

/// `surfmesh implicit`.
#[derive(Args, Debug)]
pub struct ImplicitArgs {
    /// A built-in surface (sphere, torus, genus2, tanglecube, and the SDF primitives;
    /// see --list) or an expression in x, y, z that is negative inside, e.g.
    /// 'x^2 + y^2 + z^2 - 1' (needs --bbox). An expression may start with `-`
    /// ('-0.1*ln(...)'): it is taken for the surface unless it is a flag of this command.
    // Hyphen values: clap still parses `-o`, `-q`, `-h` and every known long flag as
    // flags; a leading `-` followed by anything else (`-x*y`, `-0.1*...`, `-1`) is the
    // surface. An unknown `--word` would land here too: parse_surface refuses it.
    #[arg(
        required_unless_present = "list",
        allow_hyphen_values = true,
        value_parser = parse_surface
    )]
    pub surface: Option<String>,
    /// Bounding box xmin,ymin,zmin,xmax,ymax,zmax (required for expressions).
    #[arg(
        long,
        value_name = "XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX",
        allow_hyphen_values = true
    )]
    pub bbox: Option<String>,
    /// Output mesh; the format follows the extension.
    #[arg(short, long, value_name = "OUTPUT", required_unless_present = "list")]
    pub output: Option<PathBuf>,
    /// List the built-in surfaces and exit.
    #[arg(long)]
    pub list: bool,
    /// Sharp features to keep: ANGLE (degrees) protects the creases whose two sides' normals
    /// differ by ANGLE or more: of a built-in SDF tree (box edges, cylinder rims, and where
    /// the surfaces of a union, intersection or difference meet), or of an expression (where
    /// its smooth pieces meet at abs, min, max or clamp: 'max(abs(x), abs(y), abs(z)) - 1' has
    /// a cube's edges and corners; and its cone points, such as the tip of
    /// 'max(sqrt(x^2 + y^2) - (1 - z), -z)'); `off` rounds creases off at the size bound; FILE reads
    /// polylines (CGAL's .polylines.txt: per line a point count, then x y z per point), for
    /// any surface. Protected curves come out as chains of mesh edges and their corners as
    /// vertices. Default: 60 with delsmsurf1 for the built-ins that are SDF trees (box,
    /// cylinder, cube-minus-sphere, ...) and for expressions with abs, min, max or clamp or a
    /// function that is not smooth everywhere (sqrt, pow, hypot, ...); off for the other
    /// built-ins (smooth); delsmsurf2 has no protection.
    #[arg(long, value_name = "ANGLE|off|FILE")]
    pub features: Option<crate::features::FeatureArg>,
    /// Also write the protected feature curves beside the output, as
    /// OUTPUT.polylines.txt.
    #[arg(long)]
    pub write_features: bool,
    #[command(flatten)]
    pub opts: MeshOpts,
}

/// `surfmesh check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Mesh to report on.
    pub mesh: PathBuf,
    /// Reference mesh: report Hausdorff and RMS distances between MESH and it.
    #[arg(long, value_name = "INPUT", conflicts_with = "implicit")]
    pub reference: Option<PathBuf>,
    /// Reference implicit surface (built-in name or expression with --bbox; it may
    /// start with `-`).
    #[arg(
        long,
        value_name = "SURFACE",
        allow_hyphen_values = true,
        value_parser = parse_surface
    )]
    pub implicit: Option<String>,
    /// Bounding box for an --implicit expression.
    #[arg(
        long,
        value_name = "XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX",
        allow_hyphen_values = true
    )]
    pub bbox: Option<String>,
    /// Sample points per direction for the distances.
    #[arg(long, value_name = "N", default_value_t = 20_000)]
    pub samples: usize,
    /// Print exactly one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `surfmesh batch`.
// The field docs are also the --help text, where `<relative path>` reads as a
// placeholder, not HTML.
#[allow(rustdoc::invalid_html_tags)]
#[derive(Args, Debug)]
pub struct BatchArgs {
    /// A folder (searched recursively for .obj .gltf .glb .ply .off .stl files; hidden
    /// entries and OUT_DIR skipped) or a text file listing one mesh per line (blank
    /// lines and `#` comments skipped; relative paths are relative to the list file).
    #[arg(value_name = "INPUT_DIR|LIST_FILE")]
    pub input: PathBuf,
    /// Output folder (created if missing): OUT_DIR/<relative path>.<format>, the report
    /// beside it as <relative path>.report.json, and results.jsonl.
    #[arg(short, long, value_name = "OUT_DIR")]
    pub output: PathBuf,
    /// Models meshed at once, each in its own process. Default: the number of cores
    /// (at most the number of models); --threads defaults to cores / jobs.
    #[arg(short, long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Wall-clock seconds a model may take before its process is killed (status
    /// `timeout`); 0 = no limit.
    #[arg(long, value_name = "SECS", default_value_t = 600.0)]
    pub timeout: f64,
    /// Address-space cap of each model's process in MB (RLIMIT_AS, unix only; status
    /// `memory` when an allocation fails under it); 0 = no cap. Address space is larger
    /// than resident memory: leave room for thread stacks and allocator arenas.
    #[arg(long, value_name = "MB", default_value_t = 4096)]
    pub memory: u64,
    /// Output format, by extension: obj, gltf, glb, ply, off or stl.
    #[arg(long, value_name = "EXT", default_value = "obj")]
    pub format: String,
    #[command(flatten)]
    pub remesh: RemeshOpts,
    #[command(flatten)]
    pub opts: MeshOpts,
}
