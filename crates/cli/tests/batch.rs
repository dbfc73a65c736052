//! End-to-end tests of `surfmesh batch`: every model in its own process, one line
//! per model in results.jsonl, resumable, time and memory caps, clear usage errors.

mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::{assert_error, stderr, surfmesh};
use serde_json::Value;

/// Writes a smooth closed mesh (a coarse `surfmesh implicit` run) to `path`.
fn write_model(path: &Path, surface: &str, size: &str) {
    write_model_with(path, surface, &["--size", size]);
}

fn write_model_with(path: &Path, surface: &str, args: &[&str]) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let mut a = vec!["implicit", surface, "-o", path.to_str().unwrap(), "--quiet"];
    a.extend_from_slice(args);
    let o = surfmesh(a);
    assert!(
        o.status.success(),
        "writing {}: {}",
        path.display(),
        stderr(&o)
    );
}

/// An OBJ whose face refers to a vertex the file does not have.
fn write_broken(path: &Path) {
    std::fs::write(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap();
}

/// A folder with three good models (one in a sub-folder, two sharing a stem) and,
/// with `broken`, one broken file.
fn corpus(dir: &Path, broken: bool) -> PathBuf {
    let input = dir.join("in");
    write_model(&input.join("ball.obj"), "sphere", "10%");
    write_model(&input.join("ring.ply"), "torus", "10%");
    write_model(&input.join("ring.off"), "torus", "12%");
    write_model(&input.join("deep/g2.stl"), "genus2", "10%");
    std::fs::write(input.join("notes.txt"), "not a mesh\n").unwrap();
    std::fs::write(input.join(".hidden.obj"), "garbage\n").unwrap();
    if broken {
        write_broken(&input.join("broken.obj"));
    }
    input
}

fn batch(args: &[&Path], extra: &[&str]) -> std::process::Output {
    let mut a: Vec<std::ffi::OsString> = vec!["batch".into()];
    a.push(args[0].into());
    a.push("-o".into());
    a.push(args[1].into());
    a.extend(extra.iter().map(Into::into));
    surfmesh(a)
}

/// The lines of OUT_DIR/results.jsonl, each one JSON object.
fn results(out: &Path) -> Vec<Value> {
    let text = std::fs::read_to_string(out.join("results.jsonl")).unwrap();
    text.lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

fn by_input<'a>(lines: &'a [Value], name: &str) -> Vec<&'a Value> {
    lines
        .iter()
        .filter(|l| l["input"].as_str().unwrap().ends_with(name))
        .collect()
}

#[test]
fn a_broken_file_costs_one_error_line_and_every_other_model_is_meshed() {
    let dir = tempfile::tempdir().unwrap();
    let input = corpus(dir.path(), true);
    let out = dir.path().join("out");
    let o = batch(&[&input, &out], &["--size", "5%", "--jobs", "2"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let lines = results(&out);
    assert_eq!(
        lines.len(),
        5,
        "hidden files and notes.txt are not models: {lines:?}"
    );
    let broken = by_input(&lines, "broken.obj");
    assert_eq!(broken.len(), 1);
    assert_eq!(broken[0]["status"], "error");
    assert_eq!(broken[0]["exit_code"], 2);
    assert!(
        broken[0]["error"].as_str().unwrap().contains("vertex 7"),
        "{}",
        broken[0]
    );
    assert!(!Path::new(broken[0]["output"].as_str().unwrap()).exists());
    // The four good models: ok, with the outputs named after the relative paths
    // (ring.ply and ring.off share a stem and keep their extension).
    let expect = [
        ("ball.obj", "out/ball.obj", 0),
        ("ring.ply", "out/ring.ply.obj", 1),
        ("ring.off", "out/ring.off.obj", 1),
        ("deep/g2.stl", "out/deep/g2.obj", 2),
    ];
    for (name, output, genus) in expect {
        let l = by_input(&lines, name)[0];
        assert_eq!(l["status"], "ok", "{l}");
        assert_eq!(l["exit_code"], 0);
        assert!(l["output"].as_str().unwrap().ends_with(output), "{l}");
        let report = &l["report"];
        assert_eq!(report["genus"], genus, "{name}: {report}");
        assert_eq!(report["closed"], true);
        assert_eq!(report["complete"], true);
        // The remesh options were forwarded: 5% of the diagonal.
        let diag = report["params"]["bbox_diagonal"].as_f64().unwrap();
        let size = report["params"]["size"].as_f64().unwrap();
        assert!((size - 0.05 * diag).abs() < 1e-9 * diag, "{report}");
        let on_disk: Value = serde_json::from_str(
            &std::fs::read_to_string(l["report_file"].as_str().unwrap()).unwrap(),
        )
        .unwrap();
        assert_eq!(&on_disk, report);
        let check = common::check(Path::new(l["output"].as_str().unwrap()));
        assert_eq!(check["manifold"], true, "{check}");
    }
    // One progress line per model and a summary with the counts.
    assert_eq!(
        err.lines().filter(|l| l.starts_with('[')).count(),
        5,
        "{err}"
    );
    assert!(
        err.contains("5 models") && err.contains("4 ok, 1 error"),
        "{err}"
    );
    assert!(
        !err.contains("panicked") && !err.contains("internal error"),
        "{err}"
    );
}

#[test]
fn a_second_run_skips_what_is_done_and_retries_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let input = corpus(dir.path(), true);
    let out = dir.path().join("out");
    let first = batch(&[&input, &out], &["--size", "8%"]);
    assert_eq!(first.status.code(), Some(1), "{}", stderr(&first));
    let ball = out.join("ball.obj");
    let mtime = std::fs::metadata(&ball).unwrap().modified().unwrap();
    let start = Instant::now();
    let second = batch(&[&input, &out], &["--size", "8%", "--json"]);
    assert_eq!(second.status.code(), Some(1), "the broken file still fails");
    let summary = common::one_json(&second, "batch --json");
    assert_eq!(summary["skipped"], 4, "{summary}");
    assert_eq!(summary["error"], 1, "{summary}");
    assert_eq!(summary["exit_code"], 1);
    assert!(start.elapsed() < Duration::from_secs(20));
    assert_eq!(std::fs::metadata(&ball).unwrap().modified().unwrap(), mtime);
    let lines = results(&out);
    assert_eq!(lines.len(), 10, "results.jsonl is appended to");
    let skipped: Vec<_> = lines[5..]
        .iter()
        .filter(|l| l["status"] == "skipped")
        .collect();
    assert_eq!(skipped.len(), 4);
    assert!(skipped.iter().all(|l| l["report"]["complete"] == true));
    // Once the broken file is gone, nothing fails: exit code 0. A model whose report
    // was lost is meshed again.
    std::fs::remove_file(input.join("broken.obj")).unwrap();
    std::fs::remove_file(out.join("ring.off.report.json")).unwrap();
    let third = batch(&[&input, &out], &["--size", "8%", "--quiet"]);
    assert_eq!(third.status.code(), Some(0), "{}", stderr(&third));
    assert_eq!(
        stderr(&third),
        "",
        "--quiet prints nothing when all is well"
    );
    let lines = results(&out);
    let last: Vec<_> = lines[10..]
        .iter()
        .map(|l| l["status"].as_str().unwrap())
        .collect();
    assert_eq!(
        last.iter().filter(|s| **s == "skipped").count(),
        3,
        "{last:?}"
    );
    assert_eq!(last.iter().filter(|s| **s == "ok").count(), 1, "{last:?}");
    assert!(out.join("ring.off.report.json").is_file());
}

#[test]
fn a_list_file_names_outputs_relative_to_the_folder_its_models_share() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    write_model(&models.join("a/ball.obj"), "sphere", "10%");
    write_model(&models.join("b/ball.obj"), "sphere", "12%");
    let lists = dir.path().join("lists");
    std::fs::create_dir_all(&lists).unwrap();
    let list = lists.join("todo.txt");
    std::fs::write(
        &list,
        "# two balls of the same name, one twice, one missing\n\n\
         ../models/a/ball.obj\n  ../models/./b/ball.obj  \n../models/a/../a/ball.obj\n\
         ../models/a/missing.obj\r\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = batch(&[&list, &out], &["--size", "10%", "--format", "ply"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let lines = results(&out);
    assert_eq!(lines.len(), 3, "the duplicate is meshed once: {lines:?}");
    assert_eq!(by_input(&lines, "missing.obj")[0]["status"], "error");
    for name in ["a/ball", "b/ball"] {
        let l = by_input(&lines, &format!("{name}.obj"))[0];
        assert_eq!(l["status"], "ok", "{l}");
        assert!(out.join(format!("{name}.ply")).is_file());
        assert!(out.join(format!("{name}.report.json")).is_file());
    }
}

#[test]
fn a_model_past_the_time_cap_is_killed() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    write_model(&input.join("ball.obj"), "sphere", "5%");
    let out = dir.path().join("out");
    let start = Instant::now();
    // 0.2% of the diagonal: hundreds of thousands of triangles, many seconds.
    let o = batch(&[&input, &out], &["--size", "0.2%", "--timeout", "0.3"]);
    assert!(
        start.elapsed() < Duration::from_secs(15),
        "{:?}",
        start.elapsed()
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let l = &results(&out)[0];
    assert_eq!(l["status"], "timeout", "{l}");
    assert!(l["seconds"].as_f64().unwrap() < 5.0, "{l}");
    assert!(l["error"].as_str().unwrap().contains("--timeout"), "{l}");
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        ["results.jsonl"],
        "no output, report or temporary file is left"
    );
}

#[cfg(unix)]
#[test]
fn a_model_past_the_memory_cap_fails_alone() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    write_model(&input.join("big.obj"), "sphere", "5%");
    // A sphere of radius 0.05, for which the absolute size below is a coarse 10%.
    write_model_with(
        &input.join("small.obj"),
        "x^2 + y^2 + z^2 - 0.0025",
        &[
            "--bbox",
            "-0.075,-0.075,-0.075,0.075,0.075,0.075",
            "--size",
            "10%",
        ],
    );
    let out = dir.path().join("out");
    // 100 MB of address space: enough to start and mesh the small model, far too
    // little for the big one (size 0.01 is 0.3% of its diagonal).
    let o = batch(
        &[&input, &out],
        &[
            "--size",
            "0.01",
            "--memory",
            "100",
            "--threads",
            "1",
            "--jobs",
            "1",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let lines = results(&out);
    let big = by_input(&lines, "big.obj")[0];
    assert_eq!(big["status"], "memory", "{big}");
    assert!(big["error"].as_str().unwrap().contains("100 MB"), "{big}");
    let small = by_input(&lines, "small.obj")[0];
    assert_eq!(small["status"], "ok", "{small}");
}

#[test]
fn an_incomplete_model_counts_as_a_failure_even_when_resumed() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    write_model(&input.join("ball.obj"), "sphere", "10%");
    let out = dir.path().join("out");
    for run in 0..2 {
        let o = batch(&[&input, &out], &["--size", "2%", "--max-vertices", "20"]);
        assert_eq!(o.status.code(), Some(1), "run {run}: {}", stderr(&o));
    }
    let lines = results(&out);
    assert_eq!(lines[0]["status"], "incomplete", "{}", lines[0]);
    assert_eq!(lines[0]["exit_code"], 3);
    assert_eq!(lines[0]["report"]["params"]["max_vertices"], 20);
    assert_eq!(lines[1]["status"], "skipped");
    assert_eq!(lines[1]["report"]["complete"], false);
}

#[test]
fn an_output_folder_inside_the_input_folder_is_not_searched() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    write_model(&input.join("ball.obj"), "sphere", "10%");
    let out = input.join("remeshed");
    for _ in 0..2 {
        let o = batch(&[&input, &out], &["--size", "10%"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    let lines = results(&out);
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert_eq!(lines[1]["status"], "skipped");
}

#[test]
fn bad_input_output_or_options_exit_2_before_any_model_runs() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in");
    write_model(&input.join("ball.obj"), "sphere", "10%");
    let out = dir.path().join("out");
    let file = dir.path().join("file.txt");
    std::fs::write(&file, "").unwrap();
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let missing = dir.path().join("missing");
    let mesh = input.join("ball.obj");
    let under_file = file.join("sub");
    let cases: Vec<(&Path, &Path, Vec<&str>, &str)> = vec![
        (&missing, &out, vec![], "missing"),
        (&empty, &out, vec![], "no mesh files"),
        (&file, &out, vec![], "no mesh files"),
        (&mesh, &out, vec![], "is a mesh"),
        (&input, &file, vec![], "not a folder"),
        (&input, &under_file, vec![], "cannot be created"),
        (&input, &input, vec![], "is INPUT_DIR"),
        (&input, &out, vec!["--angle", "45"], "angle"),
        (&input, &out, vec!["--lambda", "0.3"], "--lambda"),
        (&input, &out, vec!["--format", "xyz"], "--format"),
        (&input, &out, vec!["--timeout=-1"], "--timeout"),
        (&input, &out, vec!["--jobs", "0"], "--jobs"),
        (&input, &out, vec!["--eps=-1"], "eps"),
    ];
    for (i, o, extra, needle) in cases {
        let what = format!("batch {} -o {} {extra:?}", i.display(), o.display());
        let run = batch(&[i, o], &extra);
        let err = assert_error(&run, 2, &what);
        assert!(err.contains(needle), "{what}: {err}");
        assert!(!out.join("results.jsonl").exists(), "{what}: nothing ran");
    }
    // --json: the error is one JSON object on stdout too.
    let run = batch(&[&missing, &out], &["--json"]);
    assert_eq!(common::one_json(&run, "batch --json")["exit_code"], 2);
}
