//! Output files written whole or not at all.

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The temporary file an output is written to before it is renamed into
/// place: `<path>.radsense-partial`.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".radsense-partial");
    PathBuf::from(s)
}

/// Write `bytes` to `path` through [`partial_path`] and a rename, so that
/// a reader never finds a partial file at `path` (a failed write removes
/// the temporary and leaves `path` as it was).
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
    let tmp = partial_path(path);
    let done = std::fs::File::create(&tmp)
        .and_then(|f| {
            let mut w = BufWriter::new(f);
            write(&mut w)?;
            w.into_inner().map_err(|e| e.into_error())?.sync_all()
        })
        .and_then(|()| std::fs::rename(&tmp, path));
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}
