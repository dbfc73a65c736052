//! `surfmesh batch`: remesh every model of a folder or a list, each in its own
//! process (the same executable, `surfmesh remesh ... --json`) with a time and a
//! memory cap, so a model that crashes, loops or exhausts memory costs one line of
//! results and nothing else. Resumable: a model whose output and report exist is
//! skipped.

mod child;
mod inputs;
mod results;

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use surfmesh::Length;

use crate::error::CliError;
use crate::{AlgoArg, BatchArgs, InputMode, MeshOpts, RemeshOpts};
use child::Limits;
use inputs::Model;
use results::{Outcome, Results, Status};

/// The `batch` part of `--help`.
pub const AFTER_HELP: &str = "\
Each model runs as `surfmesh remesh IN -o OUT --json` with the remesh options given here, in
its own process, at most --jobs at a time. For every model, one JSON line is appended to
OUT_DIR/results.jsonl as it finishes: input, output, status (ok, incomplete, error, timeout,
memory, skipped), exit_code, seconds, and report (the remesh --json object) or error.
A model whose output and report already exist is skipped, so an interrupted batch resumes
where it stopped (delete OUT_DIR, or choose another, after changing options).

Exit codes: 0 every model ok (or skipped with a complete report); 1 some model failed,
stopped early or timed out; 2 bad INPUT, OUT_DIR or options (nothing meshed).

Examples:
  surfmesh batch models/ -o remeshed/ --size 1% --jobs 2
  surfmesh batch list.txt -o out/ --timeout 120 --memory 2048 --format ply";

/// Entry point of `surfmesh batch`. Each model runs in a child process of the
/// current executable (`<current exe> remesh ... --json`), so only the `surfmesh`
/// binary can call this; other front ends (the Python module) have their own batch.
pub fn run(args: &BatchArgs) -> Result<u8, CliError> {
    let start = Instant::now();
    let ext = check_args(args)?;
    let out_dir = prepare_out_dir(&args.output, &args.input)?;
    let models = inputs::collect(&args.input, &out_dir, &ext)?;
    let mut results = Results::open(&out_dir, models.len(), args.opts.quiet)?;
    let (skipped, todo): (Vec<_>, Vec<_>) = models
        .into_iter()
        .map(|m| (results::existing_report(&m), m))
        .partition(|(report, _)| report.is_some());
    for (report, model) in skipped {
        results.record(&model, Outcome::skipped(report.unwrap_or_default()));
    }
    let exe = std::env::current_exe().map_err(|e| {
        CliError::failure(anyhow::anyhow!(
            "cannot find the surfmesh executable to run the models: {e}"
        ))
    })?;
    let (jobs, threads) = plan(args.jobs, args.opts.threads, todo.len());
    let forwarded = forwarded_args(&args.remesh, &args.opts, threads);
    let limits = Limits {
        timeout: (args.timeout > 0.0).then(|| Duration::from_secs_f64(args.timeout)),
        memory_bytes: (args.memory > 0).then(|| args.memory.saturating_mul(1 << 20)),
    };
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<(usize, Outcome)>();
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let (todo, next, exe, forwarded) = (&todo, &next, &exe, &forwarded);
            scope.spawn(move || loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some((_, model)) = todo.get(i) else { break };
                let outcome = mesh_one(exe, model, forwarded, limits, args.timeout, args.memory);
                if tx.send((i, outcome)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        // The one writer of results.jsonl and of the progress lines: lines never interleave.
        for (i, outcome) in rx {
            results.record(&todo[i].1, outcome);
        }
    });
    Ok(results.finish(start.elapsed().as_secs_f64(), jobs, threads, args.opts.json))
}

/// Checks the options before any model runs; returns the output extension.
fn check_args(args: &BatchArgs) -> Result<String, CliError> {
    let format = args.format.trim_start_matches('.');
    let format = meshio::Format::from_extension(format).ok_or_else(|| {
        CliError::input_msg(format!("--format {:?} is not a mesh format", args.format))
            .hint("one of obj, gltf, glb, ply, off, stl")
    })?;
    if !args.timeout.is_finite() || args.timeout < 0.0 {
        return Err(CliError::input_msg(format!(
            "--timeout must be a number of seconds >= 0 (0 = no limit), got {}",
            args.timeout
        )));
    }
    if args.jobs == Some(0) {
        return Err(CliError::input_msg("--jobs must be at least 1"));
    }
    if args.opts.threads == Some(0) {
        return Err(CliError::input_msg("--threads must be at least 1"));
    }
    crate::mesh_cmd::check_options(&args.opts, args.remesh.allow_open)?;
    Ok(format.extension().to_string())
}

/// Creates OUT_DIR if needed and checks it is a writable folder other than INPUT.
fn prepare_out_dir(out_dir: &Path, input: &Path) -> Result<PathBuf, CliError> {
    let bad = |what: String| {
        CliError::input_msg(format!("OUT_DIR {}: {what}", out_dir.display()))
            .hint("choose a folder you can write to with -o")
    };
    if out_dir.exists() && !out_dir.is_dir() {
        return Err(bad("exists and is not a folder".into()));
    }
    std::fs::create_dir_all(out_dir).map_err(|e| bad(format!("cannot be created: {e}")))?;
    let same = matches!(
        (std::fs::canonicalize(out_dir), std::fs::canonicalize(input)),
        (Ok(a), Ok(b)) if a == b
    );
    if same {
        return Err(CliError::input_msg(format!(
            "OUT_DIR {} is INPUT_DIR: the outputs would replace the inputs",
            out_dir.display()
        ))
        .hint("choose another -o folder (a sub-folder of INPUT_DIR is fine: it is not searched)"));
    }
    Ok(out_dir.to_path_buf())
}

/// Workers and threads per model: together about the number of cores. Without
/// either flag, one single-threaded process per core (processes scale better than
/// threads inside one model), but never more workers than models, so a batch of
/// one model still uses every core.
fn plan(jobs: Option<usize>, threads: Option<usize>, models: usize) -> (usize, usize) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = jobs
        .unwrap_or_else(|| threads.map_or(cores, |t| (cores / t).max(1)))
        .min(models.max(1));
    let threads = threads.unwrap_or((cores / jobs).max(1));
    (jobs, threads)
}

/// The arguments every model's `surfmesh remesh` gets after INPUT -o OUTPUT.
fn forwarded_args(remesh: &RemeshOpts, opts: &MeshOpts, threads: usize) -> Vec<OsString> {
    let mut a: Vec<String> = vec!["--json".into(), "--quiet".into()];
    let mut push = |flag: &str, value: String| {
        a.push(flag.into());
        a.push(value);
    };
    push("--threads", threads.to_string());
    push("--seed", opts.seed.to_string());
    push(
        "--algo",
        match opts.algo {
            AlgoArg::Delsmsurf1 => "delsmsurf1",
            AlgoArg::Delsmsurf2 => "delsmsurf2",
        }
        .into(),
    );
    push(
        "--input",
        match remesh.input_mode {
            InputMode::Auto => "auto",
            InputMode::Exact => "exact",
            InputMode::Solid => "solid",
        }
        .into(),
    );
    let lengths = [
        ("--size", opts.size),
        ("--distance", opts.distance),
        ("--min-size", opts.min_size),
        ("--weld-tolerance", remesh.weld_tolerance),
        ("--feature-scale", remesh.feature_scale),
    ];
    for (flag, value) in lengths {
        if let Some(v) = value {
            push(flag, length_arg(v));
        }
    }
    let numbers = [
        ("--angle", opts.angle),
        ("--eps", opts.eps),
        ("--lambda", opts.lambda),
    ];
    for (flag, value) in numbers {
        if let Some(v) = value {
            push(flag, v.to_string());
        }
    }
    if let Some(n) = opts.max_vertices {
        push("--max-vertices", n.to_string());
    }
    if let Some(f) = &remesh.features {
        push("--features", f.to_arg());
    }
    if remesh.allow_open {
        a.push("--allow-open".into());
    }
    if remesh.write_features {
        a.push("--write-features".into());
    }
    a.into_iter().map(OsString::from).collect()
}

/// A length as the command line writes it, parsing back to the same value: `2%` is
/// stored as 0.02, and 0.02 * 100 need not print as 2, so the shortest percentage
/// that parses back exactly is chosen.
fn length_arg(length: Length) -> String {
    match length {
        Length::Absolute(x) => x.to_string(),
        Length::Relative(r) => (0..=17)
            .map(|digits| format!("{:.*}%", digits, r * 100.0))
            .chain(std::iter::once(format!("{}%", r * 100.0)))
            .find(|s| s.parse::<Length>().ok() == Some(length))
            .unwrap_or_else(|| format!("{}%", r * 100.0)),
    }
}

/// Meshes one model in its own process and says how it went.
fn mesh_one(
    exe: &Path,
    model: &Model,
    forwarded: &[OsString],
    limits: Limits,
    timeout: f64,
    memory_mb: u64,
) -> Outcome {
    if let Some(dir) = model.output.parent() {
        if let Err(e) = std::fs::create_dir_all(dir) {
            return Outcome::failed(
                Status::Error,
                None,
                0.0,
                format!("cannot create {}: {e}", dir.display()),
            );
        }
    }
    let mut args: Vec<OsString> = vec![
        "remesh".into(),
        model.input.clone().into_os_string(),
        "-o".into(),
        model.output.clone().into_os_string(),
    ];
    args.extend_from_slice(forwarded);
    let finished = child::run(exe, &args, limits);
    let outcome = results::classify(finished, timeout, memory_mb);
    match outcome.status {
        Status::Ok | Status::Incomplete => results::write_report(model, outcome),
        Status::Timeout | Status::Memory => {
            results::remove_partial_output(&model.output);
            outcome
        }
        _ => outcome,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_are_forwarded_exactly() {
        for s in [
            "2%", "0.1%", "1e-4%", "0.3%", "7.77%", "0.02", "1e-9", "33.3333%",
        ] {
            let l: Length = s.parse().unwrap();
            let back: Length = length_arg(l).parse().unwrap();
            assert_eq!(back, l, "{s} -> {}", length_arg(l));
        }
        assert_eq!(length_arg("2%".parse().unwrap()), "2%");
    }

    #[test]
    fn jobs_times_threads_fit_the_cores_and_never_exceed_the_models() {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        assert_eq!(plan(None, None, 1000), (cores, 1));
        assert_eq!(plan(None, None, 1), (1, cores));
        assert_eq!(plan(Some(3), Some(5), 2), (2, 5));
        assert_eq!(plan(None, Some(cores), 10), (1, cores));
    }
}
