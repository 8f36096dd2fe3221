//! Reading an input file only when it is a regular file of bounded size: never a device, FIFO
//! or a file of the kernel's pseudo file systems (which could block or never end), so that a
//! path from a stranger's URDF or a command line cannot hang the program or exhaust its memory.
//! The URDF loader and the mesh reader both read through it.

use std::io::Read;
use std::path::Path;

/// Why a file was not read by [`read_regular`].
#[derive(Debug)]
pub(crate) enum Refusal {
    /// Not a regular file, or under /proc, /sys or /dev.
    NotRegular,
    /// Larger than the limit: its size, bytes.
    TooLarge(u64),
    /// The operating system's error.
    Io(std::io::Error),
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NotRegular => write!(
                f,
                "not a regular file (devices, FIFOs and /proc, /sys, /dev are never read)"
            ),
            Self::TooLarge(size) => write!(f, "{size} bytes, beyond the limit"),
            Self::Io(e) => write!(f, "{e}"),
        }
    }
}

/// The bytes of the regular file at `path`, at most `limit` of them: never a device, FIFO or
/// a file of the kernel's pseudo file systems (which could block or never end), and the cap
/// holds even if the file grows between the check and the read.
pub(crate) fn read_regular(path: &Path, limit: u64) -> Result<Vec<u8>, Refusal> {
    let canonical = std::fs::canonicalize(path).map_err(Refusal::Io)?;
    if ["/proc", "/sys", "/dev"]
        .iter()
        .any(|root| canonical.starts_with(root))
    {
        return Err(Refusal::NotRegular);
    }
    let meta = std::fs::metadata(&canonical).map_err(Refusal::Io)?;
    if !meta.is_file() {
        return Err(Refusal::NotRegular);
    }
    if meta.len() > limit {
        return Err(Refusal::TooLarge(meta.len()));
    }
    let file = std::fs::File::open(&canonical).map_err(Refusal::Io)?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(Refusal::Io)?;
    if bytes.len() as u64 > limit {
        return Err(Refusal::TooLarge(bytes.len() as u64));
    }
    Ok(bytes)
}
