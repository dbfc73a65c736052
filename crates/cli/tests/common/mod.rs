//! Helpers for the end-to-end tests: run the built `surfmesh` binary.

#![allow(dead_code)]

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

/// `../shared/meshes` relative to the repository root.
pub fn meshes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/meshes")
}

/// Longest a single run may take before the test fails (a hang must not stall CI).
pub const TIMEOUT: Duration = Duration::from_secs(120);

/// Runs `surfmesh ARGS` (stdin closed, stderr not a terminal), killed after [`TIMEOUT`].
pub fn surfmesh<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let args: Vec<std::ffi::OsString> = args.into_iter().map(|a| a.as_ref().to_owned()).collect();
    let mut child = Command::new(env!("CARGO_BIN_EXE_surfmesh"))
        .args(&args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run surfmesh");
    // Drain the pipes on threads so a chatty child cannot block on a full pipe.
    let mut out = child.stdout.take().expect("stdout");
    let mut err = child.stderr.take().expect("stderr");
    let t_out = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = out.read_to_end(&mut v);
        v
    });
    let t_err = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = err.read_to_end(&mut v);
        v
    });
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("surfmesh {args:?} did not finish within {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output {
        status,
        stdout: t_out.join().expect("stdout thread"),
        stderr: t_err.join().expect("stderr thread"),
    }
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts success and parses stdout as exactly one JSON object.
pub fn json_ok(o: &Output, what: &str) -> Value {
    assert!(
        o.status.success(),
        "{what}: exit {:?}\nstderr: {}\nstdout: {}",
        o.status.code(),
        stderr(o),
        stdout(o)
    );
    one_json(o, what)
}

/// Parses stdout as exactly one JSON object (nothing else on stdout).
pub fn one_json(o: &Output, what: &str) -> Value {
    let text = stdout(o);
    let v: Value = serde_json::from_str(text.trim())
        .unwrap_or_else(|e| panic!("{what}: stdout is not one JSON object ({e}): {text}"));
    assert!(v.is_object(), "{what}: {text}");
    v
}

/// `surfmesh check FILE --json`.
pub fn check(file: &Path) -> Value {
    let o = surfmesh(["check".as_ref(), file.as_os_str(), "--json".as_ref()]);
    json_ok(&o, &format!("check {}", file.display()))
}

/// Asserts a clean one-line error with the exit code, and returns stderr.
pub fn assert_error(o: &Output, code: i32, what: &str) -> String {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(code),
        "{what}: wrong exit code; stderr: {err}; stdout: {}",
        stdout(o)
    );
    let lines: Vec<&str> = err.lines().filter(|l| !l.starts_with("warning:")).collect();
    assert_eq!(
        lines.len(),
        1,
        "{what}: expected one error line, got: {err}"
    );
    assert!(lines[0].starts_with("error: "), "{what}: {err}");
    assert!(
        !err.contains("internal error") && !err.contains("panicked"),
        "{what}: {err}"
    );
    err
}
