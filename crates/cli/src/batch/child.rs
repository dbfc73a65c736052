//! One model's process: spawned with a memory cap, killed at the time cap, its
//! stdout and stderr collected.

use std::ffi::OsString;
use std::io::Read;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// The caps of every model's process.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Wall-clock time before the process is killed.
    pub timeout: Option<Duration>,
    /// Address-space cap (RLIMIT_AS) in bytes; unix only.
    pub memory_bytes: Option<u64>,
}

/// How a model's process ended.
#[derive(Debug)]
pub enum Ending {
    /// It exited by itself (or was killed by a signal it did not get from us).
    Exited(ExitStatus),
    /// It ran past the time cap and was killed.
    TimedOut,
    /// It could not be started.
    SpawnFailed(std::io::Error),
}

/// A finished process: how it ended, what it printed, how long it took.
#[derive(Debug)]
pub struct Finished {
    pub ending: Ending,
    pub stdout: String,
    pub stderr: String,
    pub seconds: f64,
}

/// Runs `exe args` under `limits` and waits for it (stdin closed).
pub fn run(exe: &Path, args: &[OsString], limits: Limits) -> Finished {
    let start = Instant::now();
    let mut cmd = Command::new(exe);
    cmd.args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if let Some(bytes) = limits.memory_bytes {
        cap_memory(&mut cmd, bytes);
    }
    let mut child = match cmd.spawn() {
        Ok(c) => c,
        Err(e) => {
            return Finished {
                ending: Ending::SpawnFailed(e),
                stdout: String::new(),
                stderr: String::new(),
                seconds: start.elapsed().as_secs_f64(),
            }
        }
    };
    // Drain both pipes on their own threads: a child blocked on a full pipe would
    // otherwise look like a hang and hit the time cap.
    let out = drain(child.stdout.take());
    let err = drain(child.stderr.take());
    let ending = wait(&mut child, start, limits.timeout);
    let seconds = start.elapsed().as_secs_f64();
    Finished {
        ending,
        stdout: out.join().unwrap_or_default(),
        stderr: err.join().unwrap_or_default(),
        seconds,
    }
}

/// Reads a pipe to its end on a new thread.
fn drain(pipe: Option<impl Read + Send + 'static>) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        let mut bytes = Vec::new();
        if let Some(mut p) = pipe {
            let _ = p.read_to_end(&mut bytes);
        }
        String::from_utf8_lossy(&bytes).into_owned()
    })
}

/// Waits for `child`, killing it once `timeout` has passed since `start`.
fn wait(child: &mut Child, start: Instant, timeout: Option<Duration>) -> Ending {
    // Poll: std has no wait with a timeout. Short sleeps first, so quick models are
    // not held back, then at most 50 ms, so a kill lands within 50 ms of the cap.
    let mut nap = Duration::from_millis(1);
    loop {
        match child.try_wait() {
            Ok(Some(status)) => return Ending::Exited(status),
            Ok(None) => {}
            Err(e) => {
                let _ = child.kill();
                let _ = child.wait();
                return Ending::SpawnFailed(e);
            }
        }
        if timeout.is_some_and(|t| start.elapsed() >= t) {
            let _ = child.kill();
            let _ = child.wait();
            return Ending::TimedOut;
        }
        std::thread::sleep(nap);
        nap = (nap * 2).min(Duration::from_millis(50));
    }
}

/// Caps the child's address space: an allocation beyond it fails in the child (which
/// then aborts with "memory allocation of N bytes failed") instead of pushing the
/// machine into swap or the OOM killer, which could pick another model's process.
#[cfg(unix)]
fn cap_memory(cmd: &mut Command, bytes: u64) {
    use std::os::unix::process::CommandExt;
    let limit = libc::rlimit {
        rlim_cur: bytes as libc::rlim_t,
        rlim_max: bytes as libc::rlim_t,
    };
    // SAFETY: the closure runs in the forked child before exec and calls only
    // setrlimit, which is async-signal-safe; it allocates nothing and takes no lock.
    unsafe {
        cmd.pre_exec(move || {
            if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
}

/// No address-space cap outside unix (documented under `--memory`).
#[cfg(not(unix))]
fn cap_memory(_cmd: &mut Command, _bytes: u64) {}

/// The signal that killed the process, if one did.
pub fn signal(status: &ExitStatus) -> Option<i32> {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        status.signal()
    }
    #[cfg(not(unix))]
    {
        let _ = status;
        None
    }
}
