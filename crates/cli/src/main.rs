//! `surfmesh`: remesh triangle meshes, mesh implicit surfaces, check meshes.
//!
//! Exit codes: 0 success; 1 failure (meshing or writing failed); 2 bad input or
//! usage (unreadable/malformed file, open or non-manifold input, bad expression or
//! bounding box, bad option); 3 the mesher stopped early (vertex budget): the output
//! was written but is marked incomplete.

use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

use surfmesh_cli::error::{self, CliError};
use surfmesh_cli::{batch, check, mesh_cmd, BatchArgs, CheckArgs, ImplicitArgs, RemeshArgs};

const AFTER_HELP: &str = "\
Formats (chosen by extension, case-insensitive): .obj .gltf .glb .ply .off .stl (read and write).

Exit codes:
  0  success
  1  failure: meshing or writing the output failed
  2  bad input or usage: missing/unreadable/malformed file, unknown extension, empty mesh,
     NaN/inf coordinates, faces indexing missing vertices, open (see remesh --allow-open)
     or non-manifold or self-intersecting input,
     an expression that does not parse, a bounding box without surface, a surface mostly
     thinner than --min-size (a plate, parts pressed together), OUTPUT == INPUT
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
    /// Remesh every mesh of a folder or a list file, each model in its own process
    /// with a time and a memory cap; resumable.
    #[command(after_help = batch::AFTER_HELP)]
    Batch(BatchArgs),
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
    let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
    if let Some(e) = unknown_implicit_flag(&argv) {
        e.exit();
    }
    let cli = Cli::parse_from(argv);
    let json = match &cli.command {
        Command::Remesh(a) => a.opts.json,
        Command::Implicit(a) => a.opts.json,
        Command::Check(a) => a.json,
        Command::Batch(a) => a.opts.json,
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

/// An unknown `--flag` after `implicit`, as clap would report it. The SURFACE
/// positional takes values that start with `-`, so clap would take a mistyped flag
/// for the surface and complain about the real surface instead; this check runs
/// first. Known flags come from the clap definition itself.
fn unknown_implicit_flag(argv: &[std::ffi::OsString]) -> Option<clap::Error> {
    // The subcommand is the first argument (surfmesh has no global options).
    if argv.get(1).is_none_or(|a| a != "implicit") {
        return None;
    }
    let mut cli = Cli::command();
    cli.build(); // names the subcommand `surfmesh implicit` in its usage line
    let implicit = cli.find_subcommand_mut("implicit")?;
    let known: Vec<String> = implicit
        .get_arguments()
        .filter_map(|a| a.get_long().map(str::to_string))
        .chain(["help".to_string()])
        .collect();
    for arg in argv[2..].iter().map(|a| a.to_string_lossy()) {
        if arg == "--" {
            break;
        }
        let Some(word) = arg.strip_prefix("--") else {
            continue;
        };
        let name = word.split('=').next().unwrap_or_default();
        if name.starts_with(|c: char| c.is_ascii_alphabetic()) && !known.iter().any(|k| k == name) {
            return Some(implicit.error(
                clap::error::ErrorKind::UnknownArgument,
                format!("unexpected argument '{arg}' found (see surfmesh implicit --help)"),
            ));
        }
    }
    None
}

fn run(cli: Cli) -> Result<u8, CliError> {
    match cli.command {
        Command::Remesh(args) => mesh_cmd::remesh(&args),
        Command::Implicit(args) => mesh_cmd::implicit(&args),
        Command::Check(args) => check::run(&args),
        Command::Batch(args) => batch::run(&args),
    }
}
