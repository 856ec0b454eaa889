//! Files that are either whole or absent: written to a temporary file beside their
//! place, synced, renamed into place, the folder synced.

use std::path::Path;

use anyhow::Context;

use super::records::GraspRecord;

/// Writes records as JSON Lines: to a temporary file, synced, then renamed into
/// place, so that the file is either whole or absent.
pub fn write_records_atomically(path: &Path, records: &[GraspRecord]) -> anyhow::Result<()> {
    let mut text = String::new();
    for r in records {
        text.push_str(&serde_json::to_string(r)?);
        text.push('\n');
    }
    write_atomically(path, text.as_bytes())
}

/// Writes bytes to a temporary file beside `path`, syncs it, renames it into place
/// and syncs the folder.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    write_parts_atomically(path, &[bytes])
}

/// [`write_atomically`] of the parts one after another.
pub fn write_parts_atomically(path: &Path, parts: &[&[u8]]) -> anyhow::Result<()> {
    use std::io::Write;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    // A name no other writer uses: this process's id and a number of its own.
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let tmp = dir.join(format!(
        ".{}.{}-{}.tmp",
        path.file_name().and_then(|n| n.to_str()).unwrap_or("out"),
        std::process::id(),
        NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    ));
    let written = (|| -> anyhow::Result<()> {
        let mut f = std::fs::File::create(&tmp).with_context(|| format!("cannot write {}", tmp.display()))?;
        for bytes in parts {
            f.write_all(bytes)
                .with_context(|| format!("cannot write {}", tmp.display()))?;
        }
        f.sync_all().with_context(|| format!("cannot sync {}", tmp.display()))?;
        std::fs::rename(&tmp, path).with_context(|| format!("cannot move {} to {}", tmp.display(), path.display()))
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written?;
    // The rename is durable once the folder is synced. Some filesystems (SMB/CIFS,
    // some FUSE ones) cannot sync a folder at all: that is not an error of this write.
    match std::fs::File::open(dir).and_then(|d| d.sync_all()) {
        Err(e) if e.kind() == std::io::ErrorKind::Unsupported || e.raw_os_error() == Some(libc_einval()) => Ok(()),
        other => other.with_context(|| format!("cannot sync folder {}", dir.display())),
    }
}

/// EINVAL, what Linux answers for a folder whose filesystem cannot sync it.
fn libc_einval() -> i32 {
    #[cfg(unix)]
    return libc::EINVAL;
    #[cfg(not(unix))]
    return i32::MIN;
}
