//! `surfmesh`: remesh triangle meshes, mesh implicit surfaces, check meshes.
//!
//! Exit codes: 0 success; 1 failure (meshing or writing failed); 2 bad input or
//! usage (unreadable/malformed file, open or non-manifold input, bad expression or
//! bounding box, bad option); 3 the mesher stopped early (vertex budget): the output
//! was written but is marked incomplete.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use surfmesh_cli::error::{self, CliError};
use surfmesh_cli::{check, mesh_cmd, CheckArgs, ImplicitArgs, RemeshArgs};

const AFTER_HELP: &str = "\
Formats (chosen by extension, case-insensitive): .obj .gltf .glb .ply .off .stl (read and write).

Exit codes:
  0  success
  1  failure: meshing or writing the output failed
  2  bad input or usage: missing/unreadable/malformed file, unknown extension, empty mesh,
     NaN/inf coordinates, faces indexing missing vertices, open (see remesh --allow-open)
     or non-manifold or self-intersecting input,
     an expression that does not parse, a bounding box without surface, OUTPUT == INPUT
  3  the mesher stopped early (--max-vertices reached): OUTPUT was written, marked incomplete

Examples:
  surfmesh implicit torus -o torus.obj
  surfmesh implicit 'x*x + y*y + z*z - 1' --bbox -1.5,-1.5,-1.5,1.5,1.5,1.5 -o sphere.glb
  surfmesh remesh spot.obj -o spot-remeshed.obj --size 0.02
  surfmesh check spot-remeshed.obj --reference spot.obj --json";

/// Restricted Delaunay surface meshing: high-quality, closed, manifold triangle meshes
/// from triangle meshes and implicit surfaces.
#[derive(Parser, Debug)]
#[command(name = "surfmesh", version, about, after_help = AFTER_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Remesh a closed, manifold triangle mesh (OBJ, glTF/GLB, PLY, OFF, STL).
    #[command(after_help = AFTER_HELP)]
    Remesh(RemeshArgs),
    /// Mesh an implicit surface: a built-in name or an expression f(x,y,z) < 0 inside.
    #[command(after_help = AFTER_HELP)]
    Implicit(ImplicitArgs),
    /// Report on a mesh: topology, quality, and distances to a reference.
    #[command(after_help = AFTER_HELP)]
    Check(CheckArgs),
}

fn main() -> ExitCode {
    // Never crash with a backtrace: a panic (a bug) is reported as one line, exit code 1.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        let loc = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!("error: internal error: {msg}{loc} (please report this bug)");
    }));
    let cli = Cli::parse();
    let json = match &cli.command {
        Command::Remesh(a) => a.opts.json,
        Command::Implicit(a) => a.opts.json,
        Command::Check(a) => a.json,
    };
    let result = std::panic::catch_unwind(|| run(cli));
    let (code, line) = match result {
        Ok(Ok(code)) => return ExitCode::from(code),
        Ok(Err(e)) => {
            e.print();
            (e.code, e.line())
        }
        Err(_) => (error::EXIT_FAILURE, "error: internal error".to_string()),
    };
    if json {
        // --json promises one JSON object on stdout, failures included.
        let msg = line.strip_prefix("error: ").unwrap_or(&line);
        println!("{}", serde_json::json!({ "error": msg, "exit_code": code }));
    }
    ExitCode::from(code)
}

fn run(cli: Cli) -> Result<u8, CliError> {
    match cli.command {
        Command::Remesh(args) => mesh_cmd::remesh(&args),
        Command::Implicit(args) => mesh_cmd::implicit(&args),
        Command::Check(args) => check::run(&args),
    }
}
