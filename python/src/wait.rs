//! Work off the interpreter: a run or sweep goes on a worker thread while the calling thread,
//! detached (so that other Python threads and the runs' Python controllers go on), checks for
//! Ctrl-C every 50 ms and, on one, stops the work at its next control sample and raises
//! `KeyboardInterrupt`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::prelude::*;

use crate::error::message;

/// `work(interrupt)` on a worker thread; its result, or the signal's exception when Ctrl-C came
/// first (the work then sees `interrupt` set and stops).
pub(crate) fn detached<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<T> {
    let interrupt = AtomicBool::new(false);
    let (done, finished) = mpsc::channel::<()>();
    // Shared with the detached waits (a receiver is Send, not Sync).
    let finished = std::sync::Mutex::new(finished);
    std::thread::scope(|scope| {
        let interrupt = &interrupt;
        let handle = scope.spawn(move || {
            let out = work(interrupt);
            let _ = done.send(());
            out
        });
        let mut signal: Option<PyErr> = None;
        loop {
            let over = py.detach(|| match finished.lock() {
                Ok(rx) => match rx.recv_timeout(Duration::from_millis(50)) {
                    Ok(()) | Err(mpsc::RecvTimeoutError::Disconnected) => true,
                    Err(mpsc::RecvTimeoutError::Timeout) => false,
                },
                Err(_) => true,
            });
            if over {
                break;
            }
            if signal.is_none()
                && let Err(e) = py.check_signals()
            {
                interrupt.store(true, Ordering::SeqCst);
                signal = Some(e);
            }
        }
        let out = py
            .detach(|| handle.join())
            .map_err(|_| message("a run panicked (a bug: please report it)"))?;
        match signal {
            Some(e) => Err(e),
            None => Ok(out),
        }
    })
}
