//! Atomic output: a whole directory, or one file, appears complete or not at all.
//!
//! ```no_run
//! use std::path::Path;
//! use slamhdl_config::atomic::AtomicDir;
//!
//! # fn main() -> std::io::Result<()> {
//! let mut out = AtomicDir::begin(Path::new("rtl-out/fast_vga"))?;
//! out.write("rtl/fast_vga_top.sv", b"module fast_vga_top; endmodule\n")?;
//! out.write("constraints/fast_vga.xdc", b"create_clock -period 10.000 [get_ports clk]\n")?;
//! // Keep the resources.json that an earlier `report` wrote, unless written anew.
//! out.commit_preserving(&["resources.json"])?;
//! # Ok(())
//! # }
//! ```
//!
//! If generation fails before `commit`, dropping the [`AtomicDir`] removes
//! the temporary directory and the old output stays as it was.
//!
//! The replacement is two renames in the same parent directory (old aside,
//! new in), so there is a short moment without `final_dir`, but never a
//! directory with a mix of old and new files. Files are not fsynced: this
//! protects against errors and interruptions of the program, not against
//! power loss.

use std::collections::BTreeSet;
use std::ffi::OsString;
use std::fs;
use std::io::{self, Write};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// `parent/.{name}.{tag}-{pid}-{counter}`, a fresh sibling name.
fn sibling(parent: &Path, name: &std::ffi::OsStr, tag: &str) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut s = OsString::from(".");
    s.push(name);
    s.push(format!(".{tag}-{}-{n}", std::process::id()));
    parent.join(s)
}

/// The parent directory and file name of `path` (`.` for a bare name).
fn split(path: &Path) -> io::Result<(PathBuf, OsString)> {
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("`{}` has no final name component", path.display()),
        )
    })?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((parent, name.to_os_string()))
}

/// Checks that `rel` is a relative path that stays inside its base: only
/// normal components (and `.`), at least one, no `..`, no root or prefix.
pub fn check_relative(rel: &Path) -> io::Result<PathBuf> {
    let mut clean = PathBuf::new();
    for c in rel.components() {
        match c {
            Component::Normal(p) => clean.push(p),
            Component::CurDir => {}
            Component::ParentDir | Component::RootDir | Component::Prefix(_) => {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!(
                        "output path `{}` must be relative and must not contain `..`",
                        rel.display()
                    ),
                ))
            }
        }
    }
    if clean.as_os_str().is_empty() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("output path `{}` names no file", rel.display()),
        ));
    }
    Ok(clean)
}

/// Writes `bytes` to `path` atomically: to a temporary file in the same
/// directory (`.{name}.tmp-{pid}-{n}`), flushed and synced, then renamed over
/// `path`. Creates the parent directory if needed. On error the temporary
/// file is removed and `path` is untouched.
pub fn write_file_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let (parent, name) = split(path)?;
    fs::create_dir_all(&parent)?;
    let tmp = sibling(&parent, &name, "tmp");
    let result = (|| {
        let mut f = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        if path.is_dir() {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!("`{}` is a directory", path.display()),
            ));
        }
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// A directory being written, which replaces `final_dir` only on
/// [`AtomicDir::commit`]. Dropping it without committing removes everything
/// it wrote.
#[derive(Debug)]
pub struct AtomicDir {
    final_dir: PathBuf,
    tmp: PathBuf,
    written: BTreeSet<PathBuf>,
    done: bool,
}

impl AtomicDir {
    /// Starts writing a replacement for `final_dir`: creates its parent if
    /// needed and an empty temporary sibling `.{name}.tmp-{pid}-{n}`.
    /// Fails if `final_dir` exists and is not a directory.
    pub fn begin(final_dir: &Path) -> io::Result<Self> {
        let (parent, name) = split(final_dir)?;
        if final_dir.exists() && !final_dir.is_dir() {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!("`{}` exists and is not a directory", final_dir.display()),
            ));
        }
        fs::create_dir_all(&parent)?;
        loop {
            let tmp = sibling(&parent, &name, "tmp");
            match fs::create_dir(&tmp) {
                Ok(()) => {
                    return Ok(AtomicDir {
                        final_dir: final_dir.to_path_buf(),
                        tmp,
                        written: BTreeSet::new(),
                        done: false,
                    })
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(e),
            }
        }
    }

    /// The directory that [`AtomicDir::commit`] will replace.
    pub fn final_dir(&self) -> &Path {
        &self.final_dir
    }

    /// The temporary directory being written (for tools that must write
    /// into it themselves; prefer [`AtomicDir::write`]).
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// The relative paths written so far, sorted.
    pub fn written(&self) -> impl Iterator<Item = &Path> {
        self.written.iter().map(PathBuf::as_path)
    }

    /// Writes `bytes` to `rel_path` inside the directory, creating
    /// subdirectories. `rel_path` must be relative without `..`
    /// (`InvalidInput` otherwise). Writing the same path again replaces it.
    pub fn write(&mut self, rel_path: impl AsRef<Path>, bytes: impl AsRef<[u8]>) -> io::Result<()> {
        let rel = check_relative(rel_path.as_ref())?;
        let full = self.tmp.join(&rel);
        if let Some(parent) = full.parent() {
            fs::create_dir_all(parent)?;
        }
        fs::write(&full, bytes.as_ref())?;
        self.written.insert(rel);
        Ok(())
    }

    /// Replaces `final_dir` by the written directory. On error `final_dir`
    /// is as it was before (old contents, or absent) and the temporary
    /// directory is removed.
    pub fn commit(self) -> io::Result<()> {
        self.commit_preserving::<&str>(&[])
    }

    /// Like [`AtomicDir::commit`], but first copies each of `keep` (paths
    /// relative to `final_dir`, e.g. `"resources.json"`) from the old
    /// `final_dir` into the new one, if it exists there as a file and was not
    /// written anew.
    pub fn commit_preserving<P: AsRef<Path>>(mut self, keep: &[P]) -> io::Result<()> {
        if !self.tmp.is_dir() {
            return Err(io::Error::new(
                io::ErrorKind::NotFound,
                format!(
                    "the temporary output directory `{}` has disappeared; `{}` is unchanged",
                    self.tmp.display(),
                    self.final_dir.display()
                ),
            ));
        }
        let old_exists = self.final_dir.is_dir();
        if old_exists {
            for k in keep {
                let rel = check_relative(k.as_ref())?;
                if self.written.contains(&rel) {
                    continue;
                }
                let src = self.final_dir.join(&rel);
                if !src.is_file() {
                    continue;
                }
                let dst = self.tmp.join(&rel);
                if let Some(parent) = dst.parent() {
                    fs::create_dir_all(parent)?;
                }
                fs::copy(&src, &dst)?;
            }
        } else if self.final_dir.exists() {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!(
                    "`{}` exists and is not a directory",
                    self.final_dir.display()
                ),
            ));
        }

        if !old_exists {
            fs::rename(&self.tmp, &self.final_dir)?;
            self.done = true;
            return Ok(());
        }

        let (parent, name) = split(&self.final_dir)?;
        let aside = sibling(&parent, &name, "old");
        swap_in(&self.tmp, &self.final_dir, &aside)?;
        self.done = true;
        Ok(())
    }
}

/// Moves `final_dir` aside to `aside`, `new` into `final_dir`, then removes
/// `aside`. If `new` cannot be moved in, `final_dir` is restored.
fn swap_in(new: &Path, final_dir: &Path, aside: &Path) -> io::Result<()> {
    fs::rename(final_dir, aside)?;
    if let Err(e) = fs::rename(new, final_dir) {
        return match fs::rename(aside, final_dir) {
            Ok(()) => Err(e),
            Err(e2) => Err(io::Error::new(
                e.kind(),
                format!(
                    "cannot move the new output into `{}` ({e}), and cannot restore the old one \
                     ({e2}); it is kept at `{}`",
                    final_dir.display(),
                    aside.display()
                ),
            )),
        };
    }
    // The new output is in place; failing to delete the old one is not an
    // error of the commit.
    let _ = fs::remove_dir_all(aside);
    Ok(())
}

impl Drop for AtomicDir {
    fn drop(&mut self) {
        if !self.done {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swap_in_restores_old_dir_when_new_cannot_be_moved_in() {
        let root = std::env::temp_dir().join(format!("slamhdl-config-swap-{}", std::process::id()));
        let _ = fs::remove_dir_all(&root);
        let final_dir = root.join("out");
        fs::create_dir_all(&final_dir).unwrap();
        fs::write(final_dir.join("top.sv"), "old").unwrap();
        let aside = root.join(".out.old-test");
        let missing_new = root.join(".out.tmp-missing");
        let e = swap_in(&missing_new, &final_dir, &aside).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::NotFound);
        assert_eq!(fs::read_to_string(final_dir.join("top.sv")).unwrap(), "old");
        assert!(!aside.exists());

        // and the success path removes the old directory
        let new = root.join(".out.tmp-new");
        fs::create_dir_all(&new).unwrap();
        fs::write(new.join("top.sv"), "new").unwrap();
        swap_in(&new, &final_dir, &aside).unwrap();
        assert_eq!(fs::read_to_string(final_dir.join("top.sv")).unwrap(), "new");
        assert!(!aside.exists() && !new.exists());
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn relative_paths() {
        assert_eq!(
            check_relative(Path::new("./a/./b")).unwrap(),
            PathBuf::from("a/b")
        );
        for bad in ["..", "../x", "a/../b", "/x", "", "."] {
            assert!(check_relative(Path::new(bad)).is_err(), "{bad}");
        }
    }
}
