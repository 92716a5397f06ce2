//! An output plan: every output of a command, validated before the work and
//! committed together after it (the rules are in the crate doc).
//!
//! ```no_run
//! use std::path::Path;
//! use slamhdl_io::Outputs;
//!
//! # fn main() -> Result<(), String> {
//! let mut plan = Outputs::new("fast", false);
//! plan.input("IMAGE", Path::new("img.pgm"))?;
//! let corners = plan.file("--corners", Path::new("corners.csv"))?;
//! let rtl = plan.dir("--out", Path::new("rtl-out/x"), |rel: &str| rel.ends_with(".v"))?;
//! // ... the work ...
//! let mut staged = plan.stage();
//! staged.file(corners, b"x,y,score\n".to_vec());
//! staged.dir(rtl, vec![("x_top.v".into(), b"module x_top; endmodule\n".to_vec())]);
//! staged.commit()?;
//! # Ok(())
//! # }
//! ```

use std::collections::BTreeSet;
use std::fs;
use std::io::{self, Write};
use std::path::{Component, Path, PathBuf};

use crate::manifest::{Manifest, MANIFEST};
use crate::paths::{self, blocking_ancestor, kind, link_target, resolve, show, Kind};
use crate::scratch;

/// A file output of a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FileOut(usize);

/// A directory output of a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DirOut(usize);

#[derive(Debug)]
struct Input {
    label: String,
    given: PathBuf,
    resolved: PathBuf,
}

#[derive(Debug)]
struct FileSpec {
    label: String,
    given: PathBuf,
    resolved: PathBuf,
    kind: Kind,
}

struct DirSpec {
    label: String,
    given: PathBuf,
    resolved: PathBuf,
    /// The manifest found there, if any.
    old: Option<Manifest>,
    may_write: Box<dyn Fn(&str) -> bool>,
}

/// Every output of one command (see the module doc).
pub struct Outputs {
    command: String,
    force: bool,
    inputs: Vec<Input>,
    files: Vec<FileSpec>,
    dirs: Vec<DirSpec>,
}

/// Relative path of `p` inside `dir` with `/` separators, if it is inside.
fn inside(dir: &Path, p: &Path) -> Option<String> {
    let rel = p.strip_prefix(dir).ok()?;
    let parts: Vec<String> = rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
    Some(parts.join("/"))
}

/// Every file (and symbolic link) under `dir`, as relative paths, sorted.
fn list_files(dir: &Path) -> io::Result<Vec<String>> {
    let mut out = Vec::new();
    let mut stack = vec![(dir.to_path_buf(), String::new())];
    while let Some((d, prefix)) = stack.pop() {
        for e in fs::read_dir(&d)? {
            let e = e?;
            let name = e.file_name().to_string_lossy().into_owned();
            let rel = if prefix.is_empty() { name } else { format!("{prefix}/{name}") };
            if e.file_type()?.is_dir() {
                stack.push((e.path(), rel));
            } else {
                out.push(rel);
            }
        }
    }
    out.sort();
    Ok(out)
}

fn writable(dir: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let Ok(c) = std::ffi::CString::new(dir.as_os_str().as_bytes()) else { return false };
    // SAFETY: access(2) on a NUL-terminated path.
    unsafe { libc::access(c.as_ptr(), libc::W_OK | libc::X_OK) == 0 }
}

/// The nearest existing ancestor of `p` (itself excluded).
fn existing_ancestor(p: &Path) -> PathBuf {
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    for a in abs.ancestors().skip(1) {
        if a.is_dir() {
            return a.to_path_buf();
        }
    }
    PathBuf::from("/")
}

/// Checks that `rel` is a relative path that stays inside its base.
pub fn check_relative(rel: &str) -> Result<PathBuf, String> {
    let mut clean = PathBuf::new();
    for c in Path::new(rel).components() {
        match c {
            Component::Normal(p) => clean.push(p),
            Component::CurDir => {}
            _ => return Err(format!("output path `{rel}` must be relative and must not contain `..`")),
        }
    }
    if clean.as_os_str().is_empty() {
        return Err(format!("output path `{rel}` names no file"));
    }
    Ok(clean)
}

impl Outputs {
    /// An empty plan for `command` (its name in manifests, e.g. `generate`);
    /// `force` is the command's `--force`.
    pub fn new(command: &str, force: bool) -> Outputs {
        Outputs { command: command.to_string(), force, inputs: Vec::new(), files: Vec::new(), dirs: Vec::new() }
    }

    /// Records an input of the command (`label` names it in messages, e.g.
    /// `--events` or `IMAGE`): no output may be it.
    pub fn input(&mut self, label: &str, path: &Path) -> Result<(), String> {
        let resolved = resolve(path);
        for f in &self.files {
            if f.resolved == resolved && !matches!(f.kind, Kind::Stdout | Kind::Stream) {
                return Err(same_as_input(&f.label, &f.given, label, path));
            }
        }
        for d in &self.dirs {
            if let Some(rel) = inside(&d.resolved, &resolved) {
                if rel.is_empty() || (d.may_write)(&rel) {
                    return Err(dir_overwrites_input(&d.label, &d.given, label, path));
                }
            }
        }
        self.inputs.push(Input { label: label.into(), given: path.into(), resolved });
        Ok(())
    }

    /// Adds a file output (`label` is its flag, e.g. `--corners`), checked
    /// now: see the crate doc.
    pub fn file(&mut self, label: &str, path: &Path) -> Result<FileOut, String> {
        let k = kind(path);
        match k {
            Kind::Dir => return Err(format!("cannot write output file {}: it is a directory ({label})", show(path))),
            Kind::Stdout => {
                if let Some(f) = self.files.iter().find(|f| f.kind == Kind::Stdout) {
                    return Err(format!(
                        "{label} {} and {} {} both write standard output; give one of them a file",
                        show(path),
                        f.label,
                        show(&f.given)
                    ));
                }
            }
            Kind::Stream => {}
            Kind::File | Kind::Missing => {
                let target = link_target(path).map_err(|e| format!("cannot write output file {}: {e}", show(path)))?;
                if let Some(a) = blocking_ancestor(&target) {
                    let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(path);
                    return Err(format!(
                        "cannot create output directory {}: {} is a file ({label} {})",
                        show(parent),
                        show(&a),
                        show(path)
                    ));
                }
                let anc = existing_ancestor(&target);
                if !writable(&anc) {
                    return Err(format!(
                        "cannot write output file {}: the directory {} is not writable ({label})",
                        show(path),
                        show(&anc)
                    ));
                }
            }
        }
        let resolved = if k == Kind::Stdout { PathBuf::from("-") } else { resolve(path) };
        if !matches!(k, Kind::Stdout | Kind::Stream) {
            for i in &self.inputs {
                if i.resolved == resolved {
                    return Err(same_as_input(label, path, &i.label, &i.given));
                }
            }
            for f in &self.files {
                if f.resolved == resolved {
                    return Err(format!(
                        "{label} {} and {} {} name the same file; give each output its own path",
                        show(path),
                        f.label,
                        show(&f.given)
                    ));
                }
            }
            for d in &self.dirs {
                if let Some(rel) = inside(&d.resolved, &resolved) {
                    if (d.may_write)(&rel) {
                        return Err(format!(
                            "{label} {} is also a file that {} {} writes; give it another path",
                            show(path),
                            d.label,
                            show(&d.given)
                        ));
                    }
                }
            }
        }
        if k == Kind::Stdout {
            crate::msg::set_stdout_is_output();
        }
        self.files.push(FileSpec { label: label.into(), given: path.into(), resolved, kind: k });
        Ok(FileOut(self.files.len() - 1))
    }

    /// Adds a directory output (`label` is its flag, e.g. `--out`) into which
    /// the command writes the relative paths for which `may_write` holds
    /// (with `/` separators), checked now: see the crate doc.
    pub fn dir(&mut self, label: &str, path: &Path, may_write: impl Fn(&str) -> bool + 'static) -> Result<DirOut, String> {
        self.dir_with(label, path, may_write, &[])
    }

    /// [`Outputs::dir`] for a directory that other slamhdl commands also
    /// write into: the files named in `companions` (e.g. `resources.json`,
    /// which `report` writes beside `generate`'s RTL) count as slamhdl's
    /// when deciding whether the directory is owned, but this command
    /// neither writes nor removes them.
    pub fn dir_with(
        &mut self,
        label: &str,
        path: &Path,
        may_write: impl Fn(&str) -> bool + 'static,
        companions: &[&str],
    ) -> Result<DirOut, String> {
        let writes = &may_write;
        let owned_pred = |rel: &str| writes(rel) || companions.contains(&rel);
        let k = kind(path);
        match k {
            Kind::Dir | Kind::Missing => {}
            _ => {
                return Err(format!("cannot create output directory {}: {} is a file ({label})", show(path), show(path)))
            }
        }
        if let Some(a) = blocking_ancestor(path) {
            return Err(format!("cannot create output directory {}: {} is a file ({label})", show(path), show(&a)));
        }
        let anc = if k == Kind::Dir { path.to_path_buf() } else { existing_ancestor(path) };
        if !writable(&anc) {
            return Err(format!(
                "cannot write output directory {}: {} is not writable ({label})",
                show(path),
                show(&anc)
            ));
        }
        let resolved = resolve(path);
        for i in &self.inputs {
            if let Some(rel) = inside(&resolved, &i.resolved) {
                if rel.is_empty() || writes(&rel) {
                    return Err(dir_overwrites_input(label, path, &i.label, &i.given));
                }
            }
        }
        for f in &self.files {
            if let Some(rel) = inside(&resolved, &f.resolved) {
                if writes(&rel) {
                    return Err(format!(
                        "{} {} is also a file that {label} {} writes; give it another path",
                        f.label,
                        show(&f.given),
                        show(path)
                    ));
                }
            }
        }
        for d in &self.dirs {
            let nested = inside(&d.resolved, &resolved).or_else(|| inside(&resolved, &d.resolved));
            if let Some(rel) = nested {
                return Err(if rel.is_empty() {
                    format!(
                        "{label} {} and {} {} name the same directory; give each output its own directory",
                        show(path),
                        d.label,
                        show(&d.given)
                    )
                } else {
                    format!(
                        "{label} {} and {} {} are nested directories; give each output a directory of its own",
                        show(path),
                        d.label,
                        show(&d.given)
                    )
                });
            }
        }
        let mut old = None;
        if k == Kind::Dir {
            old = Manifest::read(path).map_err(|e| format!("{e} (this file is slamhdl's record of its outputs; remove it and give --force, or choose another directory)"))?;
            match &old {
                Some(m) => {
                    let edited: Vec<String> = m.edited(path).into_iter().filter(|r| writes(r)).collect();
                    if !edited.is_empty() && !self.force {
                        return Err(format!(
                            "{}/{} was changed since slamhdl wrote it (its SHA-256 differs from {}/{MANIFEST}){}; \
                             this run would overwrite it: move your changes away, or give --force to overwrite",
                            show(path),
                            edited[0],
                            show(path),
                            if edited.len() > 1 { format!(", and {} more file(s)", edited.len() - 1) } else { String::new() }
                        ));
                    }
                }
                None => {
                    let files = list_files(path).map_err(|e| format!("cannot read output directory {}: {e}", show(path)))?;
                    let foreign: Vec<&String> = files.iter().filter(|f| !owned_pred(f)).collect();
                    if !foreign.is_empty() && !self.force {
                        return Err(format!(
                            "output directory {} ({label}) is not empty and was not written by slamhdl: it has no {MANIFEST} \
                             and holds {} file(s) this command does not write (e.g. {}); choose a new or empty directory, \
                             or give --force to write slamhdl's files beside them (nothing else is touched)",
                            show(path),
                            foreign.len(),
                            foreign[0]
                        ));
                    }
                }
            }
        }
        self.dirs.push(DirSpec { label: label.into(), given: path.into(), resolved, old, may_write: Box::new(may_write) });
        Ok(DirOut(self.dirs.len() - 1))
    }

    /// Starts collecting the outputs' contents.
    pub fn stage(self) -> Staged {
        let nf = self.files.len();
        let nd = self.dirs.len();
        Staged { plan: self, files: vec![None; nf], dirs: (0..nd).map(|_| None).collect() }
    }
}

fn same_as_input(out_label: &str, out: &Path, in_label: &str, input: &Path) -> String {
    format!(
        "{out_label} {} is the input {in_label} {} of this command; give the output another path",
        show(out),
        show(input)
    )
}

fn dir_overwrites_input(out_label: &str, out: &Path, in_label: &str, input: &Path) -> String {
    format!(
        "{out_label} {} would overwrite the input {in_label} {}; give the output another directory",
        show(out),
        show(input)
    )
}

/// The contents of a plan's outputs, committed together by [`Staged::commit`].
pub struct Staged {
    plan: Outputs,
    files: Vec<Option<Vec<u8>>>,
    dirs: Vec<Option<DirFiles>>,
}

/// The files of one output directory: name and contents.
type DirFiles = Vec<(String, Vec<u8>)>;

/// Paths created while staging, removed again when the commit fails.
#[derive(Default)]
struct Undo {
    temps: Vec<PathBuf>,
    dirs: Vec<PathBuf>,
}

impl Undo {
    fn run(&mut self) {
        for t in self.temps.drain(..) {
            scratch::remove(&t);
        }
        for d in self.dirs.drain(..).rev() {
            let _ = fs::remove_dir(&d);
            scratch::untrack(&d);
        }
    }

    /// Creates the missing directories of `dir` (tracked).
    fn mkdirs(&mut self, dir: &Path) -> Result<(), String> {
        let mut missing = Vec::new();
        for a in dir.ancestors() {
            if a.as_os_str().is_empty() || a.is_dir() {
                break;
            }
            missing.push(a.to_path_buf());
        }
        for d in missing.into_iter().rev() {
            match scratch::create_dir(&d) {
                Ok(()) => self.dirs.push(d),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists && d.is_dir() => {}
                Err(e) => {
                    let why = match blocking_ancestor(&d.join("x")) {
                        Some(a) => format!("{} is a file", show(&a)),
                        None => e.to_string(),
                    };
                    return Err(format!("cannot create output directory {}: {why}", show(&d)));
                }
            }
        }
        Ok(())
    }

    /// Writes `bytes` to a tracked temporary file beside `dest`; returns it.
    fn temp_beside(&mut self, dest: &Path, bytes: &[u8]) -> Result<PathBuf, String> {
        let parent = dest.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        self.mkdirs(parent)?;
        if dest.is_dir() {
            return Err(format!("cannot write output file {}: it is a directory", show(dest)));
        }
        let stem = dest.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let tmp = parent.join(scratch::fresh_name(&stem, "tmp"));
        let mut f = scratch::create_file(&tmp).map_err(|e| format!("cannot write output file {}: {e}", show(dest)))?;
        self.temps.push(tmp.clone());
        f.write_all(bytes)
            .and_then(|_| f.sync_all())
            .map_err(|e| format!("cannot write output file {}: {e}", show(dest)))?;
        // Keep an existing file's permission bits.
        if let Ok(m) = fs::metadata(dest) {
            let _ = fs::set_permissions(&tmp, m.permissions());
        }
        Ok(tmp)
    }
}

impl Staged {
    /// The contents of a file output.
    pub fn file(&mut self, id: FileOut, bytes: Vec<u8>) {
        self.files[id.0] = Some(bytes);
    }

    /// The files of a directory output (relative paths with `/`).
    pub fn dir(&mut self, id: DirOut, files: Vec<(String, Vec<u8>)>) {
        self.dirs[id.0] = Some(files);
    }

    /// Stages every output beside its destination, then (holding off
    /// SIGINT) writes the streams and renames everything into place. On
    /// error nothing of this run is left and earlier files are intact.
    pub fn commit(self) -> Result<(), String> {
        let mut undo = Undo::default();
        match self.stage_all(&mut undo) {
            Ok(plan) => {
                let r = finish(plan, &mut undo);
                if r.is_err() {
                    undo.run();
                }
                r
            }
            Err(e) => {
                undo.run();
                Err(e)
            }
        }
    }

    fn stage_all(self, undo: &mut Undo) -> Result<Commit, String> {
        let mut c = Commit::default();
        let force = self.plan.force;
        for (spec, bytes) in self.plan.files.iter().zip(self.files) {
            let Some(bytes) = bytes else { continue };
            match kind(&spec.given) {
                Kind::Stdout | Kind::Stream => c.streams.push((spec.given.clone(), bytes)),
                Kind::Dir => return Err(format!("cannot write output file {}: it is a directory", show(&spec.given))),
                Kind::File | Kind::Missing => {
                    let dest = link_target(&spec.given).map_err(|e| format!("cannot write output file {}: {e}", show(&spec.given)))?;
                    let tmp = undo.temp_beside(&dest, &bytes)?;
                    c.renames.push((tmp, dest));
                }
            }
        }
        for (spec, files) in self.plan.dirs.iter().zip(self.dirs) {
            let Some(files) = files else { continue };
            let root = &spec.given;
            undo.mkdirs(root)?;
            let mut names = BTreeSet::new();
            for (rel, bytes) in &files {
                let clean = check_relative(rel)?;
                if rel == MANIFEST {
                    return Err(format!("internal: an output is named {MANIFEST}"));
                }
                let dest = link_target(&root.join(&clean)).map_err(|e| format!("cannot write output file {}/{rel}: {e}", show(root)))?;
                let tmp = undo.temp_beside(&dest, bytes)?;
                c.renames.push((tmp, dest));
                names.insert(rel.clone());
            }
            let mut manifest = spec.old.clone().unwrap_or_default();
            let previous = manifest.files_of(&self.plan.command);
            manifest.sections.remove(&self.plan.command);
            // Another command's entry for a file this run writes is now ours.
            for section in manifest.sections.values_mut() {
                section.retain(|rel, _| !names.contains(rel) && root.join(rel).is_file());
            }
            manifest.sections.insert(
                self.plan.command.clone(),
                Manifest::of("", files.iter().map(|(p, b)| (p.as_str(), b.as_slice()))).files_of(""),
            );
            if let Some(old) = &spec.old {
                let edited: BTreeSet<String> = old.edited(root).into_iter().collect();
                for rel in previous.keys() {
                    if names.contains(rel) {
                        continue;
                    }
                    if edited.contains(rel) && !force {
                        crate::msg::warn(format!(
                            "{}/{rel} is no longer produced but was changed since slamhdl wrote it: kept",
                            show(root)
                        ));
                        continue;
                    }
                    c.removals.push((root.clone(), rel.clone()));
                }
            }
            let tmp = undo.temp_beside(&root.join(MANIFEST), manifest.to_text().as_bytes())?;
            c.renames.push((tmp, root.join(MANIFEST)));
        }
        Ok(c)
    }
}

#[derive(Default)]
struct Commit {
    streams: Vec<(PathBuf, Vec<u8>)>,
    renames: Vec<(PathBuf, PathBuf)>,
    removals: Vec<(PathBuf, String)>,
}

/// Writes the streams and renames the staged files into place, holding off
/// the signal handler. On success the directories created while staging
/// are outputs now, no longer temporaries.
fn finish(c: Commit, undo: &mut Undo) -> Result<(), String> {
    let mut guard = scratch::commit_lock();
    for (p, bytes) in &c.streams {
        let r = if paths::is_dash(p) || kind(p) == Kind::Stdout {
            let mut out = io::stdout().lock();
            out.write_all(bytes).and_then(|_| out.flush())
        } else {
            fs::OpenOptions::new().write(true).open(p).and_then(|mut f| f.write_all(bytes))
        };
        r.map_err(|e| format!("cannot write output {}: {e}", show(p)))?;
    }
    for (done, (tmp, dest)) in c.renames.iter().enumerate() {
        if let Err(e) = fs::rename(tmp, dest) {
            return Err(format!(
                "cannot move the new {} into place: {e}{}",
                show(dest),
                if done > 0 { format!(" ({done} other output file(s) of this run were already in place)") } else { String::new() }
            ));
        }
        guard.untrack(tmp);
    }
    for d in undo.dirs.drain(..) {
        guard.untrack(&d);
    }
    for (root, rel) in &c.removals {
        let p = root.join(rel);
        let _ = fs::remove_file(&p);
        // Remove the directories this left empty, up to the output directory.
        let mut d = p.parent();
        while let Some(dir) = d {
            if dir == root.as_path() || fs::remove_dir(dir).is_err() {
                break;
            }
            d = dir.parent();
        }
    }
    Ok(())
}
