//! What became of each model: its status, the line in `results.jsonl`, the report
//! file, the progress line and the summary.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde_json::{json, Map, Value};

use super::child::{self, Ending, Finished};
use super::inputs::Model;
use crate::error::{CliError, EXIT_INCOMPLETE};

/// A model's status in `results.jsonl`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Meshed, complete.
    Ok,
    /// Meshed, but the mesher stopped early (exit code 3); output and report written.
    Incomplete,
    /// The model's process failed: bad input, meshing failure, crash.
    Error,
    /// Killed at the time cap.
    Timeout,
    /// An allocation failed under the memory cap.
    Memory,
    /// Output and report were there already.
    Skipped,
}

impl Status {
    const ALL: [Status; 6] = [
        Status::Ok,
        Status::Incomplete,
        Status::Error,
        Status::Timeout,
        Status::Memory,
        Status::Skipped,
    ];

    /// The name in `results.jsonl` and the summary.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Incomplete => "incomplete",
            Status::Error => "error",
            Status::Timeout => "timeout",
            Status::Memory => "memory",
            Status::Skipped => "skipped",
        }
    }
}

/// How one model went.
#[derive(Debug)]
pub struct Outcome {
    pub status: Status,
    pub exit_code: Option<i32>,
    /// The signal that ended the process (unix), when one did.
    pub signal: Option<i32>,
    pub seconds: f64,
    /// The `remesh --json` object (ok, incomplete, skipped).
    pub report: Option<Value>,
    /// What went wrong (error, timeout, memory).
    pub error: Option<String>,
}

impl Outcome {
    /// A model that did not produce a report.
    pub fn failed(status: Status, exit_code: Option<i32>, seconds: f64, error: String) -> Self {
        Outcome {
            status,
            exit_code,
            signal: None,
            seconds,
            report: None,
            error: Some(error),
        }
    }

    /// A model meshed by an earlier run, with the report found on disk.
    pub fn skipped(report: Value) -> Self {
        Outcome {
            status: Status::Skipped,
            exit_code: None,
            signal: None,
            seconds: 0.0,
            report: Some(report),
            error: None,
        }
    }

    /// Whether the model counts as succeeded for the exit code: ok, or skipped with
    /// a complete report (an earlier incomplete run still counts as incomplete).
    fn succeeded(&self) -> bool {
        match self.status {
            Status::Ok => true,
            Status::Skipped => {
                self.report.as_ref().and_then(|r| r["complete"].as_bool()) != Some(false)
            }
            _ => false,
        }
    }
}

/// Stderr lines kept in an error message, at most.
const ERROR_LINES: usize = 5;

/// The status of a finished process. `timeout` and `memory_mb` are the caps, for messages.
pub fn classify(f: Finished, timeout: f64, memory_mb: u64) -> Outcome {
    let status = match f.ending {
        Ending::SpawnFailed(e) => {
            return Outcome::failed(
                Status::Error,
                None,
                f.seconds,
                format!("cannot run surfmesh: {e}"),
            )
        }
        Ending::TimedOut => {
            return Outcome::failed(
                Status::Timeout,
                None,
                f.seconds,
                format!("timed out: killed after {timeout} s (--timeout)"),
            )
        }
        Ending::Exited(status) => status,
    };
    let code = status.code();
    let signal = child::signal(&status);
    // `remesh --json` prints one JSON object on stdout, failures included.
    let json = f
        .stdout
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .and_then(|l| serde_json::from_str::<Value>(l).ok())
        .filter(Value::is_object);
    let reported_error = json.as_ref().and_then(|j| j.get("error")).map(|e| match e {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    });
    // Rust aborts with this line when an allocation fails (here: under RLIMIT_AS).
    let oom = f
        .stderr
        .lines()
        .find(|l| l.starts_with("memory allocation of"));
    let (status, report, error) = match (code, json, reported_error, oom) {
        (_, _, _, Some(line)) => (
            Status::Memory,
            None,
            Some(format!(
                "out of memory under the --memory cap of {memory_mb} MB ({line})"
            )),
        ),
        (Some(0), Some(j), None, None) => (Status::Ok, Some(j), None),
        (Some(c), Some(j), None, None) if c == i32::from(EXIT_INCOMPLETE) => {
            (Status::Incomplete, Some(j), None)
        }
        (_, _, Some(e), None) => (Status::Error, None, Some(e)),
        (_, _, None, None) => (
            Status::Error,
            None,
            Some(stderr_message(&f.stderr, &status)),
        ),
    };
    Outcome {
        status,
        exit_code: code,
        signal,
        seconds: f.seconds,
        report,
        error,
    }
}

/// An error message from a failed process's stderr: its `error:` lines, else its
/// first lines, else the exit status.
fn stderr_message(stderr: &str, status: &std::process::ExitStatus) -> String {
    let lines: Vec<&str> = stderr
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let errors: Vec<&str> = lines
        .iter()
        .copied()
        .filter(|l| l.starts_with("error:"))
        .collect();
    let chosen = if errors.is_empty() { lines } else { errors };
    if chosen.is_empty() {
        return format!("surfmesh remesh {status} without a report");
    }
    let text = chosen[..chosen.len().min(ERROR_LINES)].join("; ");
    text.strip_prefix("error: ").unwrap_or(&text).to_string()
}

/// Writes the outcome's report next to its output (atomically: a report file that
/// exists is whole, since resuming trusts it); a failed write turns it into an error.
pub fn write_report(model: &Model, mut outcome: Outcome) -> Outcome {
    let Some(report) = &outcome.report else {
        return outcome;
    };
    let mut tmp = model.report.clone().into_os_string();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let text = serde_json::to_string_pretty(report).unwrap_or_default() + "\n";
    let written = std::fs::write(&tmp, text).and_then(|()| std::fs::rename(&tmp, &model.report));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        outcome.status = Status::Error;
        outcome.error = Some(format!("cannot write {}: {e}", model.report.display()));
    }
    outcome
}

/// The report of an earlier run of this model, when its output and a readable
/// report are both there (a model killed between the two is meshed again).
pub fn existing_report(model: &Model) -> Option<Value> {
    if !model.output.is_file() {
        return None;
    }
    let text = std::fs::read_to_string(&model.report).ok()?;
    serde_json::from_str::<Value>(&text)
        .ok()
        .filter(Value::is_object)
}

/// Removes the temporary file of a write the kill interrupted (meshio writes
/// `.NAME.XXXXXX.tmp` next to the output, then renames it).
pub fn remove_partial_output(output: &Path) {
    let (Some(dir), Some(name)) = (output.parent(), output.file_name()) else {
        return;
    };
    let prefix = format!(".{}.", name.to_string_lossy());
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.filter_map(Result::ok) {
        let n = entry.file_name().to_string_lossy().into_owned();
        if n.starts_with(&prefix) && n.ends_with(".tmp") {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// `results.jsonl`, the counts and the progress lines of one batch run.
pub struct Results {
    file: File,
    path: PathBuf,
    total: usize,
    done: usize,
    counts: [usize; 6],
    failed: usize,
    quiet: bool,
    /// The first failure to append to `results.jsonl` (the batch goes on; exit code 1).
    write_error: Option<String>,
}

impl Results {
    /// Opens `OUT_DIR/results.jsonl` for appending (earlier runs' lines stay).
    ///
    /// # Errors
    /// Exit code 2 when it cannot be opened: OUT_DIR is not writable.
    pub fn open(out_dir: &Path, total: usize, quiet: bool) -> Result<Self, CliError> {
        let path = out_dir.join("results.jsonl");
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| {
                CliError::input_msg(format!("cannot write {}: {e}", path.display()))
                    .hint("choose a folder you can write to with -o")
            })?;
        Ok(Results {
            file,
            path,
            total,
            done: 0,
            counts: [0; 6],
            failed: 0,
            quiet,
            write_error: None,
        })
    }

    /// Appends the model's line to `results.jsonl` and prints its progress line.
    pub fn record(&mut self, model: &Model, outcome: Outcome) {
        self.done += 1;
        let k = Status::ALL
            .iter()
            .position(|s| *s == outcome.status)
            .unwrap_or(0);
        self.counts[k] += 1;
        if !outcome.succeeded() {
            self.failed += 1;
        }
        let line = result_line(model, &outcome).to_string() + "\n";
        // One write per line: appends of whole lines do not interleave with
        // another batch writing to the same file.
        let written = self
            .file
            .write_all(line.as_bytes())
            .and_then(|()| self.file.flush());
        if let (Err(e), None) = (written, &self.write_error) {
            eprintln!("error: cannot append to {}: {e}", self.path.display());
            self.write_error = Some(e.to_string());
        }
        let failure = matches!(
            outcome.status,
            Status::Error | Status::Timeout | Status::Memory
        );
        if !self.quiet || failure {
            eprintln!("{}", self.progress_line(model, &outcome));
        }
    }

    fn progress_line(&self, model: &Model, o: &Outcome) -> String {
        let width = self.total.to_string().len();
        let report = o.report.as_ref();
        let detail = match (o.status, report) {
            (Status::Skipped, _) => "output and report exist".to_string(),
            (Status::Ok | Status::Incomplete, Some(r)) => {
                let mut d = format!(
                    "{} vertices, min angle {:.1}°",
                    r["vertices"],
                    r["min_angle_deg"].as_f64().unwrap_or(f64::NAN)
                );
                if o.status == Status::Incomplete {
                    d.push_str(&format!(
                        "; stopped early: {}",
                        r["stop_reason"].as_str().unwrap_or("no reason given")
                    ));
                }
                d
            }
            _ => o.error.clone().unwrap_or_default(),
        };
        format!(
            "[{:>width$}/{}] {:<10} {} ({:.2} s): {}",
            self.done,
            self.total,
            o.status.as_str(),
            model.name,
            o.seconds,
            detail
        )
    }

    /// Prints the summary (stderr; also one JSON object on stdout with `json`) and
    /// returns the exit code: 0 when every model succeeded, 1 otherwise.
    pub fn finish(self, seconds: f64, jobs: usize, threads: usize, json: bool) -> u8 {
        let code = u8::from(self.failed > 0 || self.write_error.is_some());
        let counts: Vec<String> = Status::ALL
            .iter()
            .zip(self.counts)
            .filter(|(_, n)| *n > 0)
            .map(|(s, n)| format!("{n} {}", s.as_str()))
            .collect();
        if !self.quiet {
            eprintln!(
                "batch: {} model{} in {seconds:.2} s ({jobs} job{} x {threads} thread{}): {}; results in {}",
                self.total,
                if self.total == 1 { "" } else { "s" },
                if jobs == 1 { "" } else { "s" },
                if threads == 1 { "" } else { "s" },
                counts.join(", "),
                self.path.display()
            );
        }
        if json {
            let mut m = Map::new();
            m.insert("models".into(), json!(self.total));
            for (s, n) in Status::ALL.iter().zip(self.counts) {
                m.insert(s.as_str().into(), json!(n));
            }
            m.insert("seconds".into(), json!(seconds));
            m.insert("jobs".into(), json!(jobs));
            m.insert("threads".into(), json!(threads));
            m.insert("results".into(), json!(self.path.display().to_string()));
            m.insert("exit_code".into(), json!(code));
            println!("{}", Value::Object(m));
        }
        code
    }
}

/// The model's line in `results.jsonl`.
fn result_line(model: &Model, o: &Outcome) -> Value {
    let mut m = Map::new();
    m.insert("input".into(), json!(model.input.display().to_string()));
    m.insert("output".into(), json!(model.output.display().to_string()));
    m.insert(
        "report_file".into(),
        json!(model.report.display().to_string()),
    );
    m.insert("status".into(), json!(o.status.as_str()));
    m.insert("exit_code".into(), json!(o.exit_code));
    if let Some(s) = o.signal {
        m.insert("signal".into(), json!(s));
    }
    m.insert("seconds".into(), json!(o.seconds));
    if let Some(r) = &o.report {
        m.insert("report".into(), r.clone());
    }
    if let Some(e) = &o.error {
        m.insert("error".into(), json!(e));
    }
    Value::Object(m)
}
