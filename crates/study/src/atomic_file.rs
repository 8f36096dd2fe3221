//! Writing a file whole or not at all, never over an existing one.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path`, which must not exist: first to a temporary file beside it, synced,
/// then linked into place (atomic, and refused if `path` appeared meanwhile), so that a reader
/// never sees a half-written file and an existing file is never replaced.
pub(crate) fn write_new(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if path.exists() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::AlreadyExists,
            "the file exists; remove it or choose another name",
        ));
    }
    let temporary = temporary_beside(path);
    let result = (|| {
        let mut file = std::fs::File::create_new(&temporary)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        match std::fs::hard_link(&temporary, path) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                "the file exists; remove it or choose another name",
            )),
            // A file system without hard links: rename, having checked just before.
            Err(_) if !path.exists() => std::fs::rename(&temporary, path),
            Err(e) => Err(e),
        }
    })();
    let _ = std::fs::remove_file(&temporary);
    result
}

fn temporary_beside(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "file".into());
    path.with_file_name(format!(".{name}.{}.partial", std::process::id()))
}
