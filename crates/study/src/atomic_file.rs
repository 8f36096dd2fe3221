//! Writing a file whole or not at all: to a temporary file of this process's own beside it,
//! synced, then moved into place, so that a reader never sees a half-written file and the
//! temporary is removed whatever happens.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path`, which must not exist: the temporary is linked into place (atomic,
/// and refused if `path` appeared meanwhile), so that an existing file is never replaced.
pub fn write_new(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let exists = || {
        std::io::Error::new(
            std::io::ErrorKind::AlreadyExists,
            "the file exists; remove it or choose another name",
        )
    };
    if path.exists() {
        return Err(exists());
    }
    write_then(path, bytes, |temporary| {
        match std::fs::hard_link(temporary, path) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(exists()),
            // A file system without hard links: rename, having checked just before.
            Err(_) if !path.exists() => std::fs::rename(temporary, path),
            Err(e) => Err(e),
        }
    })
}

/// Writes `bytes` to `path`, replacing what is there (renamed into place: atomic).
pub fn write_replacing(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_then(path, bytes, |temporary| std::fs::rename(temporary, path))
}

/// Writes the temporary beside `path`, syncs it, hands it to `place`, and removes it if it is
/// still there.
fn write_then(
    path: &Path,
    bytes: &[u8],
    place: impl FnOnce(&Path) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let temporary = temporary_beside(path);
    let result = (|| {
        let mut file = std::fs::File::create_new(&temporary)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        place(&temporary)
    })();
    let _ = std::fs::remove_file(&temporary);
    result
}

/// A name of this process's own (and of this call's), so that two writers of one path never
/// share a temporary.
fn temporary_beside(path: &Path) -> PathBuf {
    static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let unique = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "file".into());
    path.with_file_name(format!(".{name}.{}.{unique}.partial", std::process::id()))
}
