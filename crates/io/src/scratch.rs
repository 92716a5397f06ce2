//! Temporary files and directories that never outlive the command, and the
//! child processes it waits for.
//!
//! Everything slamhdl creates only for the duration of a run (a staged
//! output, a work directory for a Verilator build or Yosys, a cache entry
//! being built) is *tracked*: it is created through this module, under one
//! lock, and recorded. It is removed when its guard is dropped (on success
//! and on error), and by [`install_signal_cleanup`]'s handler on SIGINT or
//! SIGTERM, which also terminates the tracked child processes (each started
//! in its own process group, so `make`'s compilers go too) and then exits
//! with status 128 + the signal number.
//!
//! The lock closes the races: once the handler has started, no new tracked
//! path can be created ([`create_dir`] and [`create_file`] fail), and a
//! commit holding [`commit_lock`] finishes before the handler removes
//! anything.

use std::collections::BTreeSet;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard, OnceLock};

#[derive(Default)]
struct Registry {
    /// Tracked paths (files or directories), removed by the handler.
    paths: BTreeSet<PathBuf>,
    /// Process-group ids of running children.
    children: BTreeSet<i32>,
    /// Set by the handler: nothing new may be created.
    terminating: bool,
}

fn registry() -> MutexGuard<'static, Registry> {
    static R: OnceLock<Mutex<Registry>> = OnceLock::new();
    let m = R.get_or_init(|| Mutex::new(Registry::default()));
    m.lock().unwrap_or_else(|p| p.into_inner())
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A fresh name `.{stem}.{tag}-{pid}-{n}` (hidden, unique in this process).
pub fn fresh_name(stem: &str, tag: &str) -> String {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    format!(".{stem}.{tag}-{}-{n}", std::process::id())
}

fn interrupted() -> io::Error {
    io::Error::new(io::ErrorKind::Interrupted, "slamhdl is stopping (interrupted)")
}

/// Creates the directory `path` (not its parents) and tracks it.
pub fn create_dir(path: &Path) -> io::Result<()> {
    let mut r = registry();
    if r.terminating {
        return Err(interrupted());
    }
    fs::create_dir(path)?;
    r.paths.insert(path.to_path_buf());
    Ok(())
}

/// Creates the new file `path` (it must not exist), tracks it and returns it
/// open for writing.
pub fn create_file(path: &Path) -> io::Result<fs::File> {
    let mut r = registry();
    if r.terminating {
        return Err(interrupted());
    }
    let f = fs::OpenOptions::new().write(true).create_new(true).open(path)?;
    r.paths.insert(path.to_path_buf());
    Ok(f)
}

/// Stops tracking `path` (it was renamed into place, or removed).
pub fn untrack(path: &Path) {
    registry().paths.remove(path);
}

/// Removes `path` (file or directory tree) and stops tracking it.
pub fn remove(path: &Path) {
    let mut r = registry();
    remove_path(path);
    r.paths.remove(path);
}

fn remove_path(p: &Path) {
    match fs::symlink_metadata(p) {
        Ok(m) if m.is_dir() => {
            let _ = fs::remove_dir_all(p);
        }
        Ok(_) => {
            let _ = fs::remove_file(p);
        }
        Err(_) => {}
    }
}

/// Holds off the signal handler while a commit renames staged files into
/// place, so that a commit is never cut in half by SIGINT. Tracked paths
/// renamed into place are untracked through the guard.
pub fn commit_lock() -> CommitGuard {
    CommitGuard(registry())
}

/// See [`commit_lock`].
pub struct CommitGuard(MutexGuard<'static, Registry>);

impl CommitGuard {
    /// Stops tracking `path`.
    pub fn untrack(&mut self, path: &Path) {
        self.0.paths.remove(path);
    }
}

/// A scratch directory under the system's temporary directory
/// (`$TMPDIR/slamhdl-<pid>-<n>`), removed when dropped, on error and on
/// SIGINT/SIGTERM.
#[derive(Debug)]
pub struct Scratch {
    path: PathBuf,
}

impl Scratch {
    /// Creates a fresh scratch directory.
    pub fn new() -> io::Result<Scratch> {
        let base = std::env::temp_dir();
        loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let path = base.join(format!("slamhdl-{}-{n}", std::process::id()));
            match create_dir(&path) {
                Ok(()) => return Ok(Scratch { path }),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => {
                    return Err(io::Error::new(
                        e.kind(),
                        format!("cannot create a scratch directory in {}: {e}", base.display()),
                    ))
                }
            }
        }
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        remove(&self.path);
    }
}

/// A tracked directory at a chosen path (for example a cache entry being
/// built), removed when dropped unless [`TrackedDir::keep`] is called.
#[derive(Debug)]
pub struct TrackedDir {
    path: PathBuf,
    keep: bool,
}

impl TrackedDir {
    /// Creates `path` (its parent must exist) and tracks it.
    pub fn create(path: PathBuf) -> io::Result<TrackedDir> {
        create_dir(&path)?;
        Ok(TrackedDir { path, keep: false })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the directory to `to` and stops tracking it; on error it
    /// stays tracked (and is removed when dropped).
    pub fn rename_to(mut self, to: &Path) -> io::Result<()> {
        let mut g = commit_lock();
        fs::rename(&self.path, to)?;
        g.untrack(&self.path);
        self.keep = true;
        Ok(())
    }
}

impl Drop for TrackedDir {
    fn drop(&mut self) {
        if !self.keep {
            remove(&self.path);
        }
    }
}

/// Runs `cmd` to completion in its own process group, tracked so that the
/// signal handler terminates it (and its children); returns its output.
pub fn output(cmd: &mut Command) -> io::Result<Output> {
    let child = spawn(cmd.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()))?;
    let pid = child.id() as i32;
    let r = child.wait_with_output();
    registry().children.remove(&pid);
    r
}

/// Like [`output`] for a command whose standard streams the caller set.
pub fn status(cmd: &mut Command) -> io::Result<ExitStatus> {
    let mut child = spawn(cmd)?;
    let pid = child.id() as i32;
    let r = child.wait();
    registry().children.remove(&pid);
    r
}

fn spawn(cmd: &mut Command) -> io::Result<Child> {
    use std::os::unix::process::CommandExt;
    let mut r = registry();
    if r.terminating {
        return Err(interrupted());
    }
    let child = cmd.process_group(0).spawn()?;
    r.children.insert(child.id() as i32);
    Ok(child)
}

/// Runs the cleanup of a terminating process: terminates the tracked child
/// process groups, waits briefly for them, and removes every tracked path.
/// Afterwards nothing new can be tracked.
pub fn cleanup_all() {
    let mut r = registry();
    r.terminating = true;
    for &pg in &r.children {
        // SAFETY: kill(2) with a negative pid signals a process group.
        unsafe {
            libc::kill(-pg, libc::SIGTERM);
        }
    }
    if !r.children.is_empty() {
        // Give the children a moment to stop writing into tracked directories.
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(2);
        for &pg in &r.children {
            loop {
                // SAFETY: kill(pid, 0) only checks that the group still exists.
                let alive = unsafe { libc::kill(-pg, 0) } == 0;
                if !alive || std::time::Instant::now() > deadline {
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            // SAFETY: as above; SIGKILL for what did not stop.
            unsafe {
                libc::kill(-pg, libc::SIGKILL);
            }
        }
    }
    let paths: Vec<PathBuf> = r.paths.iter().cloned().collect();
    for p in paths.iter().rev() {
        remove_path(p);
    }
    r.paths.clear();
}

/// Called by a command's main thread before it reports its result: when
/// the signal handler has started, the result (for example "yosys failed"
/// because the handler stopped it) is not the command's to report; the
/// thread waits for the handler to exit the process with 128 + the signal.
pub fn wait_if_interrupted() {
    let terminating = registry().terminating;
    if terminating {
        loop {
            std::thread::sleep(std::time::Duration::from_secs(1));
        }
    }
}

/// Installs the SIGINT/SIGTERM handler (once; later calls do nothing): it
/// runs [`cleanup_all`], prints `interrupted` on standard error and exits
/// with 128 + the signal number.
pub fn install_signal_cleanup() -> io::Result<()> {
    static INSTALLED: OnceLock<()> = OnceLock::new();
    if INSTALLED.get().is_some() {
        return Ok(());
    }
    let mut signals = signal_hook::iterator::Signals::new([signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM])?;
    let _ = INSTALLED.set(());
    std::thread::Builder::new().name("slamhdl-signals".into()).spawn(move || {
        if let Some(sig) = signals.forever().next() {
            cleanup_all();
            eprintln!("error: interrupted (signal {sig}); temporary files removed, no output written");
            std::process::exit(128 + sig);
        }
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scratch_is_removed_on_drop_and_tracked_dir_on_error() {
        let s = Scratch::new().unwrap();
        let p = s.path().to_path_buf();
        fs::write(p.join("x"), "1").unwrap();
        assert!(p.is_dir());
        drop(s);
        assert!(!p.exists());

        let base = tempfile::tempdir().unwrap();
        let t = TrackedDir::create(base.path().join("entry.tmp")).unwrap();
        let tp = t.path().to_path_buf();
        drop(t);
        assert!(!tp.exists());
        let t = TrackedDir::create(base.path().join("entry.tmp")).unwrap();
        t.rename_to(&base.path().join("entry")).unwrap();
        assert!(base.path().join("entry").is_dir());
    }

    #[test]
    fn output_runs_a_command() {
        let o = output(Command::new("sh").arg("-c").arg("echo hi")).unwrap();
        assert!(o.status.success());
        assert_eq!(String::from_utf8_lossy(&o.stdout), "hi\n");
    }
}
