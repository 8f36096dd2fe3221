//! A lock on an output file for as long as a run writes it, so that two runs into one output
//! folder at once cannot replace each other's results: the second is refused at its start,
//! naming the first's process.
//!
//! The lock is an advisory `flock` on a hidden file beside the output (`.NAME.lock`), taken
//! without waiting. The operating system releases it when the process ends however it ends
//! (a crash or SIGKILL included), so a lock is never stale; the file itself stays, as cargo's
//! `.cargo-lock` does, because removing it while held would let a third run lock a new file
//! while a second still waits on the old one.

use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// A held lock; released when dropped.
#[derive(Debug)]
pub struct OutputLock {
    /// The open lock file: the lock lives as long as it.
    _file: std::fs::File,
    path: PathBuf,
}

impl OutputLock {
    /// Locks `output` (a file that this run writes) through `.NAME.lock` beside it, or says why
    /// not: another process holds it (its PID, as it wrote it, is in the message), or the lock
    /// file cannot be made.
    pub fn acquire(output: &Path) -> std::io::Result<Self> {
        let name = output
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "output".into());
        let path = output.with_file_name(format!(".{name}.lock"));
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                return Err(std::io::Error::new(
                    std::io::ErrorKind::WouldBlock,
                    format!(
                        "another run ({}) is writing {} now (its lock is {}): wait for it, or choose another output",
                        if holder.is_empty() {
                            "a process that has not written its PID yet".to_string()
                        } else {
                            holder.to_string()
                        },
                        output.display(),
                        path.display()
                    ),
                ));
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(e),
        }
        file.set_len(0)?;
        file.rewind()?;
        writeln!(file, "PID {}", std::process::id())?;
        file.flush()?;
        Ok(Self { _file: file, path })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_on_one_output_is_refused_until_the_first_is_dropped() {
        let dir = std::env::temp_dir().join(format!("output_lock_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let output = dir.join("results.csv");
        let first = OutputLock::acquire(&output).unwrap();
        // A second open file description: flock excludes it even within one process.
        let e = OutputLock::acquire(&output).unwrap_err();
        let message = e.to_string();
        assert!(
            message.contains(&format!("PID {}", std::process::id()))
                && message.contains("results.csv"),
            "{message}"
        );
        assert_eq!(first.path(), dir.join(".results.csv.lock"));
        drop(first);
        let again = OutputLock::acquire(&output);
        assert!(again.is_ok(), "{again:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
