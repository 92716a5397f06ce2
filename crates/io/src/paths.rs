//! What an output path is, and which file it really names.

use std::fs;
use std::io;
use std::os::unix::fs::{FileTypeExt, MetadataExt};
use std::path::{Component, Path, PathBuf};

/// What an output path names now.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Nothing yet (or a dangling link): it will be created.
    Missing,
    /// A regular file (possibly through links).
    File,
    /// A directory (possibly through links).
    Dir,
    /// A character device, FIFO or socket: written as a stream.
    Stream,
    /// `-`, or the file or device that standard output already is.
    Stdout,
}

/// Whether `p` is `-` (standard output).
pub fn is_dash(p: &Path) -> bool {
    p.as_os_str() == "-"
}

fn stdout_identity() -> Option<(u64, u64)> {
    // SAFETY: fstat on fd 1 with a zeroed struct it fills.
    unsafe {
        let mut st: libc::stat = std::mem::zeroed();
        if libc::fstat(1, &mut st) == 0 {
            Some((st.st_dev as u64, st.st_ino as u64))
        } else {
            None
        }
    }
}

/// Classifies `p` (links followed).
pub fn kind(p: &Path) -> Kind {
    if is_dash(p) {
        return Kind::Stdout;
    }
    match fs::metadata(p) {
        Err(_) => Kind::Missing,
        Ok(m) => {
            if stdout_identity() == Some((m.dev(), m.ino())) && !m.is_dir() {
                return Kind::Stdout;
            }
            let t = m.file_type();
            if t.is_dir() {
                Kind::Dir
            } else if t.is_char_device() || t.is_fifo() || t.is_socket() || t.is_block_device() {
                Kind::Stream
            } else {
                Kind::File
            }
        }
    }
}

/// Lexically removes `.` and resolves `..` against earlier components.
fn normalize(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// Follows the chain of symbolic links at `p` itself (not its parents) to
/// the path it finally names, which may not exist (a dangling link).
/// At most 40 links, as the kernel.
pub fn link_target(p: &Path) -> io::Result<PathBuf> {
    let mut cur = p.to_path_buf();
    for _ in 0..40 {
        match fs::symlink_metadata(&cur) {
            Ok(m) if m.file_type().is_symlink() => {
                let t = fs::read_link(&cur)?;
                cur = if t.is_absolute() {
                    t
                } else {
                    cur.parent().unwrap_or_else(|| Path::new(".")).join(t)
                };
            }
            _ => return Ok(cur),
        }
    }
    Err(io::Error::new(io::ErrorKind::InvalidInput, format!("{}: too many levels of symbolic links", p.display())))
}

/// The absolute, link-free path that `p` names, for comparing paths. An
/// existing path is canonicalized; for one that does not exist yet, the
/// dangling link chain is followed and the nearest existing ancestor is
/// canonicalized, with the rest appended.
pub fn resolve(p: &Path) -> PathBuf {
    if let Ok(c) = fs::canonicalize(p) {
        return c;
    }
    let target = link_target(p).unwrap_or_else(|_| p.to_path_buf());
    let abs = std::path::absolute(&target).unwrap_or(target);
    let abs = normalize(&abs);
    let mut rest = Vec::new();
    let mut cur = abs.as_path();
    loop {
        if let Ok(c) = fs::canonicalize(cur) {
            let mut out = c;
            for r in rest.iter().rev() {
                out.push(r);
            }
            return normalize(&out);
        }
        match (cur.parent(), cur.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                cur = parent;
            }
            _ => return abs,
        }
    }
}

/// The first ancestor of `p` (from the root down, `p` excluded) that exists
/// but is not a directory, if any: then `p` cannot be created.
pub fn blocking_ancestor(p: &Path) -> Option<PathBuf> {
    let mut ancestors: Vec<&Path> = p.ancestors().skip(1).filter(|a| !a.as_os_str().is_empty()).collect();
    ancestors.reverse();
    for a in ancestors {
        match fs::metadata(a) {
            Ok(m) if !m.is_dir() => return Some(a.to_path_buf()),
            Ok(_) => {}
            Err(_) => return None,
        }
    }
    None
}

/// `path` as it is shown in messages (as given, `.` for an empty path).
pub fn show(p: &Path) -> String {
    if p.as_os_str().is_empty() {
        ".".into()
    } else {
        p.display().to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolve_follows_links_and_missing_parts() {
        let d = tempfile::tempdir().unwrap();
        let root = fs::canonicalize(d.path()).unwrap();
        fs::create_dir(root.join("a")).unwrap();
        std::os::unix::fs::symlink(root.join("a"), root.join("l")).unwrap();
        assert_eq!(resolve(&root.join("l/x/y.csv")), root.join("a/x/y.csv"));
        std::os::unix::fs::symlink("a/target.csv", root.join("dangling")).unwrap();
        assert_eq!(resolve(&root.join("dangling")), root.join("a/target.csv"));
        assert_eq!(link_target(&root.join("dangling")).unwrap(), root.join("a/target.csv"));
        assert_eq!(resolve(&root.join("a/../a/./z")), root.join("a/z"));
    }

    #[test]
    fn kinds_and_blocking_ancestors() {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("afile");
        fs::write(&f, "x").unwrap();
        assert_eq!(kind(&f), Kind::File);
        assert_eq!(kind(d.path()), Kind::Dir);
        assert_eq!(kind(&d.path().join("nope")), Kind::Missing);
        assert_eq!(kind(Path::new("-")), Kind::Stdout);
        assert_eq!(kind(Path::new("/dev/null")), Kind::Stream);
        assert_eq!(blocking_ancestor(&f.join("sub/c.csv")), Some(f.clone()));
        assert_eq!(blocking_ancestor(&d.path().join("x/y")), None);
    }
}
