//! Output files that never destroy anything (docs/formats.md, "Output
//! files").
//!
//! - A regular file (or a new one) is written to a uniquely named
//!   temporary in its own directory (`.<name>.radsense-<pid>-<random>.tmp`,
//!   the `tempfile` crate), synced and renamed over it: a reader sees the
//!   old file or the whole new one, and two runs writing the same path
//!   leave one complete file. The temporary is registered with
//!   [`crate::run::interrupt`], so SIGINT or SIGTERM removes it, and stale
//!   temporaries of dead processes are swept before each write.
//! - Anything else, and a symbolic link, is written through as `cp` or
//!   `tee` would: a device, a FIFO, `/dev/stdout`, a link's target. It is
//!   never replaced.
//! - A read-only file is refused, and so is a directory.

use crate::run::interrupt::Temporary;
use std::io::{self, BufWriter, Write};

/// Bytes buffered before a write(2): outputs of a million rows are ~1 GB.
const WRITE_BUFFER: usize = 1 << 20;
use std::path::{Path, PathBuf};

/// What a path names when an output is written to it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// Nothing yet, or a regular file: replaced through a temporary.
    Replace,
    /// A symbolic link, device, FIFO or socket: written through.
    Through,
}

/// How `path` will be written, or why it cannot be.
fn kind(path: &Path) -> io::Result<Kind> {
    let link = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Kind::Replace),
        Err(e) => return Err(e),
    };
    if link.file_type().is_symlink() {
        // The target decides whether it can be written (a dangling link
        // is created through, like `cp` does).
        if let Ok(m) = std::fs::metadata(path) {
            refuse(path, &m)?;
        }
        return Ok(Kind::Through);
    }
    refuse(path, &link)?;
    Ok(if link.is_file() {
        Kind::Replace
    } else {
        Kind::Through
    })
}

/// A directory or a read-only regular file cannot be an output.
fn refuse(path: &Path, m: &std::fs::Metadata) -> io::Result<()> {
    if m.is_dir() {
        return Err(io::Error::other(format!(
            "{} is a directory",
            path.display()
        )));
    }
    if m.is_file() && m.permissions().readonly() {
        return Err(io::Error::new(
            io::ErrorKind::PermissionDenied,
            "the file is read-only (not overwritten)",
        ));
    }
    Ok(())
}

/// The directory a new file at `path` goes in (`.` for a bare name).
fn directory(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Checks, before any work is done, that `path` can be written: not a
/// directory, not a read-only file, and for a file that will be replaced,
/// a directory that exists and in which a file can be created (tried with
/// an anonymous temporary). Devices, FIFOs and links are checked when they
/// are opened.
pub fn check_writable(path: &Path) -> io::Result<()> {
    if path.file_name().is_none() {
        return Err(io::Error::other("expected a file name"));
    }
    if kind(path)? == Kind::Through {
        return Ok(());
    }
    let dir = directory(path);
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => {
            return Err(io::Error::other(format!(
                "{} is not a directory",
                dir.display()
            )))
        }
        Err(e) => {
            return Err(io::Error::new(
                e.kind(),
                format!("directory {}: {e}", dir.display()),
            ))
        }
    }
    tempfile::tempfile_in(dir).map(drop).map_err(|e| {
        io::Error::new(
            e.kind(),
            format!("cannot create files in {}: {e}", dir.display()),
        )
    })
}

/// Whether two output paths name the same file: equal once their
/// directories are resolved (the files need not exist yet).
pub fn same_file(a: &Path, b: &Path) -> bool {
    let resolve = |p: &Path| -> Option<PathBuf> {
        if let Ok(c) = std::fs::canonicalize(p) {
            return Some(c);
        }
        let dir = std::fs::canonicalize(directory(p)).ok()?;
        Some(dir.join(p.file_name()?))
    };
    match (resolve(a), resolve(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// Write `bytes` to `path` (see the module documentation): a reader never
/// finds a partial regular file at `path`, and a failed write leaves it as
/// it was.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomically_with(path, &mut |w| w.write_all(bytes))
}

/// [`write_atomically`] for output that `write` streams into a buffered
/// writer, so that a large output (a megapixel camera's measurement
/// vector) is never held in memory whole.
pub fn write_atomically_with(
    path: &Path,
    write: &mut dyn FnMut(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    if kind(path)? == Kind::Through {
        let regular = std::fs::metadata(path).is_ok_and(|m| m.is_file());
        let f = std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(regular)
            .open(path)?;
        let mut w = BufWriter::with_capacity(WRITE_BUFFER, f);
        write(&mut w)?;
        return w.flush();
    }
    let dir = directory(path);
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::other("expected a file name"))?
        .to_string_lossy()
        .into_owned();
    let prefix = temporary_prefix(&name);
    sweep_stale(dir, &prefix);
    let own = format!("{prefix}{}-", std::process::id());
    let tmp = temporary_builder(&own).tempfile_in(dir)?;
    let _guard = Temporary::new(tmp.path());
    {
        let mut w = BufWriter::with_capacity(WRITE_BUFFER, Writeback::new(tmp.as_file()));
        write(&mut w)?;
        w.flush()?;
    }
    tmp.as_file().sync_all()?;
    if let Ok(m) = std::fs::metadata(path) {
        // Keep an existing file's mode (the temporary's is the default).
        let _ = tmp.as_file().set_permissions(m.permissions());
    }
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// Bytes written to a file after which the kernel is asked to start
/// writing them to disk (Linux).
const WRITEBACK: u64 = 32 << 20;

/// A file writer that starts the disk writes of what it has written
/// every [`WRITEBACK`] bytes, so that the `fsync` before the rename (a
/// reader must never find a partial file in place, even after a crash)
/// does not wait for the whole of a large output at the end: for a
/// 640 MB camera vector it waited 0.6 s (docs/performance.md, issue 10).
struct Writeback<'a> {
    file: &'a std::fs::File,
    written: u64,
    started: u64,
}

impl<'a> Writeback<'a> {
    fn new(file: &'a std::fs::File) -> Self {
        Writeback {
            file,
            written: 0,
            started: 0,
        }
    }
}

impl Write for Writeback<'_> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = (&mut &*self.file).write(buf)?;
        self.written += n as u64;
        if self.written - self.started >= WRITEBACK {
            start_writeback(self.file, self.started, self.written - self.started);
            self.started = self.written;
        }
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        (&mut &*self.file).flush()
    }
}

/// Ask the kernel to start writing `len` bytes from `offset` of `file`
/// to disk, without waiting (a hint: a failure only leaves the work to
/// the `fsync`).
#[cfg(target_os = "linux")]
fn start_writeback(file: &std::fs::File, offset: u64, len: u64) {
    use std::os::fd::AsRawFd;
    // SAFETY: sync_file_range reads no memory of ours; the descriptor is
    // open for as long as `file` is borrowed.
    unsafe {
        libc::sync_file_range(
            file.as_raw_fd(),
            offset as libc::off64_t,
            len as libc::off64_t,
            libc::SYNC_FILE_RANGE_WRITE,
        );
    }
}

/// Elsewhere the `fsync` does all of it.
#[cfg(not(target_os = "linux"))]
fn start_writeback(_: &std::fs::File, _: u64, _: u64) {}

/// An output written to its temporary but not yet in place (see
/// [`stage`]); dropping it removes the temporary.
pub struct Staged {
    path: PathBuf,
    how: StagedHow,
}

enum StagedHow {
    Temporary(tempfile::NamedTempFile, Temporary),
    Through(Vec<u8>),
}

/// Write `bytes` for `path` without putting them in place yet, so that
/// several files can be put in place together ([`Staged::commit`]) or not
/// at all. A device, FIFO or link keeps the bytes until the commit.
pub fn stage(path: &Path, bytes: &[u8]) -> io::Result<Staged> {
    if kind(path)? == Kind::Through {
        return Ok(Staged {
            path: path.to_path_buf(),
            how: StagedHow::Through(bytes.to_vec()),
        });
    }
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::other("expected a file name"))?
        .to_string_lossy()
        .into_owned();
    let prefix = temporary_prefix(&name);
    let dir = directory(path);
    sweep_stale(dir, &prefix);
    let own = format!("{prefix}{}-", std::process::id());
    let mut tmp = temporary_builder(&own).tempfile_in(dir)?;
    let guard = Temporary::new(tmp.path());
    tmp.as_file_mut().write_all(bytes)?;
    tmp.as_file().sync_all()?;
    Ok(Staged {
        path: path.to_path_buf(),
        how: StagedHow::Temporary(tmp, guard),
    })
}

impl Staged {
    /// Put the file in place (a rename, or the write through).
    pub fn commit(self) -> io::Result<()> {
        match self.how {
            StagedHow::Temporary(tmp, _guard) => {
                if let Ok(m) = std::fs::metadata(&self.path) {
                    let _ = tmp.as_file().set_permissions(m.permissions());
                }
                tmp.persist(&self.path).map(drop).map_err(|e| e.error)
            }
            StagedHow::Through(bytes) => {
                write_atomically_with(&self.path, &mut |w| w.write_all(&bytes))
            }
        }
    }
}

/// The start of the name of every temporary for an output named `name`.
pub fn temporary_prefix(name: &str) -> String {
    format!(".{name}.radsense-")
}

/// A builder for the temporaries: mode 0666 before the umask on Unix,
/// like any newly created file (tempfile's default is 0600).
fn temporary_builder(prefix: &str) -> tempfile::Builder<'_, '_> {
    let mut b = tempfile::Builder::new();
    b.prefix(prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b
}

/// Removes temporaries `<prefix><pid>-*.tmp` in `dir` whose process no
/// longer runs (killed by a signal that could not be caught). Only on
/// Linux, where `/proc/<pid>` says whether a process runs.
fn sweep_stale(dir: &Path, prefix: &str) {
    if !cfg!(target_os = "linux") {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(rest) = name.to_str().and_then(|n| n.strip_prefix(prefix)) else {
            continue;
        };
        let Some((pid, _)) = rest.split_once('-') else {
            continue;
        };
        if !rest.ends_with(".tmp") || pid.parse::<u32>().is_err() {
            continue;
        }
        if !Path::new("/proc").join(pid).exists() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}
