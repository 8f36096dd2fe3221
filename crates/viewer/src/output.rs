//! Where the recording goes. Everything is first logged into memory, so that nothing depends
//! on a viewer: then it is saved to a file (written whole, then moved into place), or streamed
//! to a viewer that has been seen to listen, or, when none answers, saved instead.

use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use rerun::log::LogMsg;
use rerun::sink::{GrpcSink, LogSink, MemorySinkStorage};

/// Where a recording goes.
#[derive(Clone, Debug)]
pub enum Target {
    /// Saved to this file.
    Save(PathBuf),
    /// Streamed to a viewer spawned for it (saved to the fallback when none starts).
    Spawn,
    /// Streamed to the viewer at this URL (`rerun+http://host:port/proxy`).
    Connect(String),
    /// Spawn a viewer if one is on PATH, else save to this path.
    Auto(PathBuf),
}

/// Whether an executable named `name` is on PATH.
pub(crate) fn on_path(name: &str) -> bool {
    std::env::var_os("PATH").is_some_and(|paths| {
        std::env::split_paths(&paths).any(|dir| {
            let candidate = dir.join(name);
            candidate.is_file()
        })
    })
}

/// Encodes messages as an .rrd file's bytes.
pub(crate) fn encode(msgs: &[LogMsg]) -> Result<Vec<u8>> {
    rerun::external::re_log_encoding::Encoder::encode(msgs.iter().map(Ok))
        .context("cannot encode the recording")
}

/// Writes `bytes` to `path` whole or not at all (see [`study::atomic_file`]), creating its
/// folder, so that `path` is either absent or complete.
pub(crate) fn write_atomic(bytes: &[u8], path: &Path) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the folder {}", dir.display()))?;
    study::atomic_file::write_replacing(path, bytes)
        .with_context(|| format!("cannot write the recording to {}", path.display()))
}

/// The host:port of a `rerun+http://host:port/proxy` URL.
fn socket_of(url: &str) -> Result<SocketAddr> {
    let rest = url
        .strip_prefix("rerun+http://")
        .or_else(|| url.strip_prefix("rerun+https://"))
        .or_else(|| url.strip_prefix("rerun://"))
        .with_context(|| {
            format!("--connect {url}: expected a URL like rerun+http://127.0.0.1:9876/proxy")
        })?;
    let authority = rest.split('/').next().unwrap_or(rest);
    authority
        .to_socket_addrs()
        .ok()
        .and_then(|mut a| a.next())
        .with_context(|| {
            format!("--connect {url}: cannot resolve `{authority}` (expected host:port)")
        })
}

/// Whether process `pid` still runs. On Linux from /proc (an exited child that nobody reaped
/// is a zombie, state Z); elsewhere it is assumed to run.
fn running(pid: u32) -> bool {
    if !cfg!(target_os = "linux") {
        return true;
    }
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        // The state follows the parenthesised command name.
        Ok(stat) => stat
            .rsplit(')')
            .next()
            .and_then(|rest| rest.split_whitespace().next())
            .is_some_and(|state| state != "Z" && state != "X"),
        Err(_) => false,
    }
}

/// How waiting for a viewer ended.
enum Listening {
    Yes,
    TimedOut,
    Exited,
}

/// Waits up to `timeout` for something to listen at `addr`, giving up early when the process
/// that should listen has exited.
fn wait_for_listener(addr: SocketAddr, timeout: Duration, pid: Option<u32>) -> Listening {
    let deadline = Instant::now() + timeout;
    loop {
        if TcpStream::connect_timeout(&addr, Duration::from_millis(300)).is_ok() {
            return Listening::Yes;
        }
        if pid.is_some_and(|pid| !running(pid)) {
            return Listening::Exited;
        }
        if Instant::now() >= deadline {
            return Listening::TimedOut;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Streams `msgs` to the viewer at `url` and closes the stream; an error when the viewer does
/// not take them within `timeout`.
///
/// Everything happens on a helper thread, waited for at most `timeout`: rerun's gRPC sink
/// blocks in `send_all` on a full channel (a peer that accepts TCP but never reads gRPC), and in
/// its destructor until every message is sent. A flush only says that the messages were handed
/// to the HTTP/2 stream; dropping the sink closes the stream and waits for the server's reply,
/// which is when the viewer has every chunk (a process that ends before that loses the tail
/// of the recording, and the server logs an h2 protocol error). When the wait expires the
/// helper is abandoned, the caller saves the recording instead, and the process ends.
fn stream(url: &str, msgs: Vec<LogMsg>, timeout: Duration) -> Result<()> {
    let uri: rerun::external::re_uri::ProxyUri = url
        .parse()
        .with_context(|| format!("--connect {url}: not a Rerun proxy URL"))?;
    let (done_tx, done_rx) = std::sync::mpsc::channel();
    let deadline = Instant::now() + timeout;
    std::thread::Builder::new()
        .name("grpc_stream".into())
        .spawn(move || {
            let sink = GrpcSink::new(uri);
            sink.send_all(msgs);
            let left = deadline.saturating_duration_since(Instant::now());
            let flushed = sink.flush_blocking(left).map_err(|e| e.to_string());
            if flushed.is_ok() {
                // Closes the stream: returns once the server has answered.
                drop(sink);
            } else {
                // Dropping would block until the unsent messages go: abandoned instead.
                std::mem::forget(sink);
            }
            // The receiver may have given up already.
            let _ = done_tx.send(flushed);
        })
        .context("cannot start the thread that streams the recording")?;
    let waited = done_rx.recv_timeout(deadline.saturating_duration_since(Instant::now()));
    match waited {
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => Err(anyhow::anyhow!(
            "the viewer at {url} did not take the recording: {e}"
        )),
        Err(_) => Err(anyhow::anyhow!(
            "the viewer at {url} did not take the recording within {timeout:?}"
        )),
    }
}

/// Whether `rerun --version` answers within `timeout` (rerun's `spawn` runs it and waits
/// without a limit; a `rerun` that hangs would hang the viewer). The child is killed when it
/// does not.
fn rerun_answers(timeout: Duration) -> Result<(), String> {
    let mut child = std::process::Command::new("rerun")
        .arg("--version")
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .map_err(|e| format!("cannot run `rerun --version`: {e}"))?;
    let deadline = Instant::now() + timeout;
    loop {
        match child.try_wait() {
            Ok(Some(_)) => return Ok(()),
            Ok(None) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(20)),
            _ => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!(
                    "`rerun --version` did not answer within {timeout:?}"
                ));
            }
        }
    }
}

/// Spawns a viewer with rerun's `spawn`, on a helper thread waited for at most `timeout`:
/// its port and, for a new process, its pid.
fn spawn_viewer(timeout: Duration) -> Result<(u16, Option<u32>), String> {
    rerun_answers(timeout.min(Duration::from_secs(5)))?;
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::Builder::new()
        .name("spawn_viewer".into())
        .spawn(move || {
            let spawned = rerun::spawn(&rerun::SpawnOptions::default())
                .map(|info| (info.port, info.child_pid))
                .map_err(|e| e.to_string());
            let _ = tx.send(spawned);
        })
        .map_err(|e| format!("cannot start a thread: {e}"))?;
    rx.recv_timeout(timeout)
        .map_err(|_| format!("rerun's spawn did not return within {timeout:?}"))?
}

/// Sends the recording in `storage` where `target` says (saved to `fallback` when no viewer
/// takes it within `timeout`); returns what happened, for the user.
pub fn deliver(
    storage: &MemorySinkStorage,
    target: &Target,
    fallback: &Path,
    timeout: Duration,
) -> Result<String> {
    let msgs = storage.take();
    // The encoded recording is kept until a viewer has taken it: nothing is lost.
    let bytes = encode(&msgs)?;
    let saved = |path: &Path, why: Option<String>| -> Result<String> {
        write_atomic(&bytes, path)?;
        let size = bytes.len() as f64 / 1e6;
        let lead = why.map(|w| format!("{w}\n")).unwrap_or_default();
        if study::atomic_file::writes_through(path) {
            return Ok(format!(
                "{lead}wrote the recording ({size:.1} MB) to the device {}",
                path.display()
            ));
        }
        Ok(format!(
            "{lead}saved the recording ({size:.1} MB) to {}; open it with:\n  rerun {}",
            path.display(),
            path.display()
        ))
    };
    let no_viewer = "no `rerun` executable on PATH (pip install rerun-sdk==0.36.3)";
    let url = match target {
        Target::Save(path) => return saved(path, None),
        Target::Auto(path) if !on_path("rerun") => return saved(path, Some(no_viewer.into())),
        Target::Spawn if !on_path("rerun") => {
            return saved(fallback, Some(format!("--spawn: {no_viewer}")));
        }
        Target::Auto(_) | Target::Spawn => {
            let (port, child_pid) = match spawn_viewer(timeout) {
                Ok(spawned) => spawned,
                Err(e) => return saved(fallback, Some(format!("could not spawn a viewer: {e}"))),
            };
            let addr = SocketAddr::from(([127, 0, 0, 1], port));
            let why = match wait_for_listener(addr, timeout, child_pid) {
                Listening::Yes => None,
                Listening::Exited => Some(format!(
                    "the spawned viewer exited before listening on {addr} (no display?)"
                )),
                Listening::TimedOut => Some(format!(
                    "the spawned viewer did not listen on {addr} within {timeout:?}"
                )),
            };
            if let Some(why) = why {
                return saved(fallback, Some(why));
            }
            format!("rerun+http://{addr}/proxy")
        }
        Target::Connect(url) => {
            let addr = socket_of(url)?;
            if !matches!(
                wait_for_listener(addr, Duration::from_secs(2).min(timeout), None),
                Listening::Yes
            ) {
                return saved(fallback, Some(format!("no viewer answers at {url}")));
            }
            url.clone()
        }
    };
    match stream(&url, msgs, timeout) {
        Ok(()) => Ok(format!("streamed the recording to the viewer at {url}")),
        Err(e) => saved(fallback, Some(e.to_string())),
    }
}
