//! Writing a file whole or not at all: to a temporary file of this process's own beside it,
//! synced, then moved into place, so that a reader never sees a half-written file and the
//! temporary is removed whatever happens.
//!
//! What a path names decides how it is written: a regular file (or a name that does not exist
//! yet) by the temporary and the move; a symbolic link is followed, so that the file it points
//! to is replaced and the link stays; a character device (`/dev/null`, a terminal) is written
//! through, never replaced by a regular file, so that output can be discarded; a folder, FIFO,
//! socket or block device is refused (a FIFO with no reader would block for ever).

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

/// What an output path names, once symbolic links are followed.
enum Target {
    /// A regular file, or a name that does not exist yet: written by a temporary and a move.
    File(PathBuf),
    /// A character device: written through.
    Device(PathBuf),
}

/// Resolves `path` as the module says: follows symbolic links, and refuses what is neither a
/// regular file, a new name nor a character device.
fn resolve(path: &Path) -> std::io::Result<Target> {
    use std::os::unix::fs::FileTypeExt;
    let refuse = |kind: std::io::ErrorKind, what: &str| std::io::Error::new(kind, what.to_string());
    let resolved = match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.file_type().is_symlink() => match std::fs::canonicalize(path) {
            Ok(target) => target,
            // A link to a file not written yet: its target, in a folder that must exist.
            Err(_) => {
                let to = std::fs::read_link(path)?;
                let to = path.parent().unwrap_or(Path::new(".")).join(to);
                let folder_exists = to
                    .parent()
                    .is_some_and(|d| d.as_os_str().is_empty() || d.is_dir());
                if !folder_exists || std::fs::symlink_metadata(&to).is_ok() {
                    return Err(refuse(
                        std::io::ErrorKind::NotFound,
                        "a symbolic link into a folder that does not exist (or a loop of links): give the file's own path",
                    ));
                }
                to
            }
        },
        _ => path.to_path_buf(),
    };
    let meta = match std::fs::metadata(&resolved) {
        Ok(meta) => meta,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Target::File(resolved)),
        Err(e) => return Err(e),
    };
    let kind = meta.file_type();
    if kind.is_file() {
        Ok(Target::File(resolved))
    } else if kind.is_char_device() {
        Ok(Target::Device(resolved))
    } else if kind.is_dir() {
        Err(refuse(
            std::io::ErrorKind::IsADirectory,
            "the path is a folder; expected a file name",
        ))
    } else {
        Err(refuse(
            std::io::ErrorKind::InvalidInput,
            "a FIFO, socket or block device: refused (expected a file name, or a character device such as /dev/null)",
        ))
    }
}

/// Whether `path` (its links followed) is a character device, which [`write_replacing`] writes
/// through instead of replacing.
pub fn writes_through(path: &Path) -> bool {
    matches!(resolve(path), Ok(Target::Device(_)))
}

/// Writes `bytes` to `path`, replacing what is there (renamed into place: atomic); a symbolic
/// link is followed, a character device written through (see the module's documentation).
pub fn write_replacing(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_set_replacing(&[(path, bytes)])
}

/// Writes several files as one set, each as [`write_replacing`] would: every temporary is
/// written and synced first, and only then is each moved into place, so that a failure while
/// writing (a full disk) replaces none of them and never leaves a new file beside an old one
/// of the same set.
pub fn write_set_replacing(files: &[(&Path, &[u8])]) -> std::io::Result<()> {
    let mut ready: Vec<(PathBuf, Option<PathBuf>)> = Vec::with_capacity(files.len());
    let result = (|| {
        for (path, bytes) in files {
            match resolve(path)? {
                // Written through last, with the moves: nothing to prepare.
                Target::Device(device) => ready.push((device, None)),
                Target::File(file) => {
                    let temporary = temporary_beside(&file);
                    ready.push((file, Some(temporary.clone())));
                    let mut out = std::fs::File::create_new(&temporary)?;
                    out.write_all(bytes)?;
                    out.sync_all()?;
                }
            }
        }
        for ((target, temporary), (_, bytes)) in ready.iter().zip(files) {
            match temporary {
                Some(temporary) => std::fs::rename(temporary, target)?,
                None => {
                    let mut out = std::fs::OpenOptions::new().write(true).open(target)?;
                    out.write_all(bytes)?;
                    out.flush()?;
                }
            }
        }
        Ok(())
    })();
    for temporary in ready.iter().filter_map(|(_, t)| t.as_ref()) {
        let _ = std::fs::remove_file(temporary);
    }
    result
}

/// Checks, before a long computation, that `path` can be written later: its folder exists (it
/// is created if not) and a temporary file can be made there (and is removed at once).
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let path = match resolve(path)? {
        // A device is written through: it must open for writing, its folder is not written.
        Target::Device(device) => {
            return std::fs::OpenOptions::new()
                .write(true)
                .open(device)
                .map(drop);
        }
        Target::File(file) => file,
    };
    let temporary = temporary_beside(&path);
    std::fs::File::create_new(&temporary)?;
    std::fs::remove_file(&temporary)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("atomic_file_{tag}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_device_is_written_through_and_a_link_followed() {
        use std::os::unix::fs::FileTypeExt;
        check_writable(Path::new("/dev/null")).unwrap();
        write_replacing(Path::new("/dev/null"), b"discarded").unwrap();
        let kind = std::fs::metadata("/dev/null").unwrap().file_type();
        assert!(kind.is_char_device(), "/dev/null is still a device");

        let d = dir("link");
        let target = d.join("target.txt");
        std::fs::write(&target, "old").unwrap();
        let link = d.join("link.txt");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        check_writable(&link).unwrap();
        write_replacing(&link, b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        // A link to a file not there yet: the file is written where the link points.
        let ahead = d.join("ahead.txt");
        std::os::unix::fs::symlink("later.txt", &ahead).unwrap();
        write_replacing(&ahead, b"later").unwrap();
        assert_eq!(
            std::fs::read_to_string(d.join("later.txt")).unwrap(),
            "later"
        );
        assert!(
            std::fs::symlink_metadata(&ahead)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        let dangling = d.join("dangling.txt");
        std::os::unix::fs::symlink(d.join("nowhere/x"), &dangling).unwrap();
        let e = write_replacing(&dangling, b"x").unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_fifo_or_a_folder_is_refused_at_once() {
        let d = dir("fifo");
        let fifo = d.join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = write_replacing(&fifo, b"x").unwrap_err();
            assert!(e.to_string().contains("FIFO"), "{e}");
            assert!(check_writable(&fifo).is_err());
        }
        let e = write_replacing(&d, b"x").unwrap_err();
        assert!(e.to_string().contains("folder"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
