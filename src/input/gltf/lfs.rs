//! Git LFS pointer files (docs/gltf.md, "Errors"): a repository that keeps
//! its binaries in Git LFS checks out, without `git lfs pull`, a small text
//! file in place of each `.bin`, `.glb` or image. Reading one as data gives
//! a meaningless error ("too short", "not a valid glTF file"); it is named
//! for what it is instead.

/// The first line of every Git LFS pointer file (git-lfs spec v1).
const LFS_HEADER: &[u8] = b"version https://git-lfs.github.com/spec/v1";

/// `Err` with a message naming `what` (a file, or `buffers[i]`) when
/// `bytes` is a Git LFS pointer, with the size of the real file if the
/// pointer gives it.
pub(crate) fn check(bytes: &[u8], what: &str) -> Result<(), String> {
    if !bytes.starts_with(LFS_HEADER) {
        return Ok(());
    }
    let size = String::from_utf8_lossy(bytes)
        .lines()
        .find_map(|l| l.strip_prefix("size ").map(|s| s.trim().to_string()));
    let size = size.map_or(String::new(), |s| format!(" of {s} bytes"));
    Err(format!(
        "{what} is a Git LFS pointer file, not the data itself: the real file{size} was not downloaded (run `git lfs pull` in its repository)"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pointers_are_recognised_and_data_is_not() {
        let pointer =
            b"version https://git-lfs.github.com/spec/v1\noid sha256:4d7a2146\nsize 12345\n";
        let e = check(pointer, "scenes/room.bin").expect_err("a pointer");
        assert!(
            e.contains("scenes/room.bin is a Git LFS pointer") && e.contains("12345 bytes"),
            "{e}"
        );
        assert!(check(b"glTF\x02\0\0\0", "x.glb").is_ok());
        assert!(check(b"", "x.bin").is_ok());
    }
}
