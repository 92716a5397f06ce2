//! Building harness executables with Verilator (with an on-disk cache) and
//! running them.
//!
//! # Cache layout
//!
//! ```text
//! <cache_root>/
//!   <key>/                 one finished build, <key> = SHA-256 (hex) of the inputs
//!     harness.cpp          generated harness
//!     Makefile             generated Makefile (`make VECTORS=... SEED=...` works here)
//!     spec.json            the Harness spec
//!     rtl/*.v              copies of the RTL that was built
//!     obj_dir/             Verilator output (object files removed after the build)
//!     build.log            verilator + compiler output
//!     build.json           key, top, verilator version, flags, build seconds
//!     V<top>               the executable
//!     complete             marker, written last
//!   .locks/<key>.lock      per-key file lock held while building
//!   .runtime-<hash>/       precompiled Verilator runtime (verilated*.o), reused by
//!                          every build with the same Verilator, compiler and flags
//!   .tmp-<key>-<pid>-<n>/  build in progress (renamed to <key> when done)
//!   .failed-<key>/         the last failed build of <key>, for its log
//! ```
//!
//! The key covers the harness C++ text, the Makefile text, every RTL file
//! (name and bytes, in order), the `verilator --version` string and the
//! flags ([`crate::harness::VERILATOR_FLAGS`]).  A build happens in a fresh
//! temporary directory that is renamed into place, so readers never see a
//! half-built entry, and a per-key lock makes concurrent builders (threads
//! or processes) wait for the first one instead of building twice.

use std::fs::{self, File, OpenOptions};
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;
use std::time::Instant;

use sha2::{Digest, Sha256};

use serde::{Deserialize, Serialize};

pub use crate::bench::{CycleOutcome, StreamField, StreamOutcome};
use crate::bench::{parse_cycle_result, parse_stream_result, BenchOptions, ResultLine};
use crate::harness::{makefile, pch_makefile, HARNESS_CPP, MAKEFILE, MODEL_MAKE_FLAGS, PCH_HPP, TRACE_FLAG, VERILATOR_FLAGS};
use crate::spec::{Harness, TbSpec};
use crate::vectors::{
    got_stream_file, read_out_stream, read_status, write_got_status, write_got_stream, Beat,
    GOT_STATUS_FILE,
};
use crate::word::Word;
use crate::CosimError;

/// Marker file written last into a finished cache entry.
pub const COMPLETE_MARKER: &str = "complete";

/// Environment variable overriding [`default_cache_root`].
pub const CACHE_ENV: &str = "SLAMHDL_VERILATOR_CACHE";

/// Where Verilator builds are cached: `$SLAMHDL_VERILATOR_CACHE` if set,
/// else the user's cache directory, `$XDG_CACHE_HOME/slamhdl/verilator`
/// (`$XDG_CACHE_HOME` defaulting to `~/.cache`), else
/// `<temporary directory>/slamhdl-cache-<uid>/verilator`. Never a path
/// inside the source tree or a build directory of the binary.
pub fn default_cache_root() -> PathBuf {
    if let Some(p) = std::env::var_os(CACHE_ENV).filter(|p| !p.is_empty()) {
        return PathBuf::from(p);
    }
    if let Some(x) = std::env::var_os("XDG_CACHE_HOME").filter(|p| !p.is_empty()).map(PathBuf::from) {
        if x.is_absolute() {
            return x.join("slamhdl").join("verilator");
        }
    }
    if let Some(h) = std::env::var_os("HOME").filter(|p| !p.is_empty()) {
        return PathBuf::from(h).join(".cache").join("slamhdl").join("verilator");
    }
    // SAFETY: getuid(2) cannot fail.
    let uid = unsafe { libc::getuid() };
    std::env::temp_dir().join(format!("slamhdl-cache-{uid}")).join("verilator")
}

/// The cache the project's own tests use: `$SLAMHDL_VERILATOR_CACHE` if set,
/// else `<target dir>/verilator-cache`, where the target dir is
/// `$CARGO_TARGET_DIR` or `<workspace root>/target` (found from this
/// crate's manifest directory). Not for the `slamhdl` binary.
pub fn test_cache_root() -> PathBuf {
    if let Some(p) = std::env::var_os(CACHE_ENV).filter(|p| !p.is_empty()) {
        return PathBuf::from(p);
    }
    let ws = workspace_root();
    if let Some(t) = std::env::var_os("CARGO_TARGET_DIR") {
        let t = PathBuf::from(t);
        let t = if t.is_absolute() { t } else { ws.join(t) };
        return t.join("verilator-cache");
    }
    ws.join("target").join("verilator-cache")
}

fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    for dir in manifest.ancestors() {
        let toml = dir.join("Cargo.toml");
        if let Ok(text) = fs::read_to_string(&toml) {
            if text.lines().any(|l| l.trim() == "[workspace]") {
                return dir.to_path_buf();
            }
        }
    }
    manifest.to_path_buf()
}

fn verilator_cmd() -> String {
    std::env::var("VERILATOR").unwrap_or_else(|_| "verilator".to_string())
}

/// The first line of `verilator --version` (queried once per process).
pub fn verilator_version() -> Result<String, CosimError> {
    static VERSION: OnceLock<Result<String, String>> = OnceLock::new();
    VERSION
        .get_or_init(|| {
            let cmd = verilator_cmd();
            match Command::new(&cmd)
                .arg("--version")
                .stdin(Stdio::null())
                .output()
            {
                Ok(o) if o.status.success() => {
                    let s = String::from_utf8_lossy(&o.stdout);
                    Ok(s.lines().next().unwrap_or("").trim().to_string())
                }
                Ok(o) => Err(format!("`{cmd} --version` exited with {}", o.status)),
                Err(e) => Err(format!("cannot run `{cmd}`: {e}")),
            }
        })
        .clone()
        .map_err(|detail| CosimError::ToolMissing {
            tool: "verilator".into(),
            detail,
        })
}

/// The first line of `$CXX --version` (`g++` by default; queried once).
fn cxx_version() -> String {
    static VERSION: OnceLock<String> = OnceLock::new();
    VERSION
        .get_or_init(|| {
            let cxx = std::env::var("CXX").unwrap_or_else(|_| "g++".to_string());
            match Command::new(&cxx)
                .arg("--version")
                .stdin(Stdio::null())
                .output()
            {
                Ok(o) => String::from_utf8_lossy(&o.stdout)
                    .lines()
                    .next()
                    .unwrap_or("")
                    .trim()
                    .to_string(),
                Err(_) => format!("{cxx}: unavailable"),
            }
        })
        .clone()
}

/// Directory of the precompiled, design-independent Verilator runtime
/// objects (`verilated*.o`) for this Verilator, compiler and flag set.
fn runtime_dir(cache_root: &Path, version: &str, trace: bool) -> PathBuf {
    let mut h = Sha256::new();
    let flags = format!(
        "{}{}\u{1e}{}",
        VERILATOR_FLAGS.join("\u{1f}"),
        if trace { TRACE_FLAG } else { "" },
        MODEL_MAKE_FLAGS.join("\u{1f}")
    );
    for part in ["slamhdl-cosim runtime v1", version, &cxx_version(), &flags] {
        h.update((part.len() as u64).to_le_bytes());
        h.update(part.as_bytes());
    }
    let hex: String = h
        .finalize()
        .iter()
        .take(8)
        .map(|b| format!("{b:02x}"))
        .collect();
    cache_root.join(format!(".runtime-{hex}"))
}

fn runtime_objects(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(dir)
        .map(|rd| {
            rd.flatten()
                .map(|e| e.path())
                .filter(|p| {
                    let n = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
                    n.starts_with("verilated") && n.ends_with(".o")
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The precompiled header's source in the runtime directory
/// (`slamhdl_pch.h`, [`PCH_HPP`]), written through a temporary name when it
/// is missing or different; `None` when it cannot be written (the build then
/// goes without it). The path has no spaces or the Makefile could not pass
/// it: such a cache also goes without.
fn ensure_pch_header(runtime: &Path) -> Option<PathBuf> {
    let h = runtime.join("slamhdl_pch.h");
    if h.to_string_lossy().contains(char::is_whitespace) || fs::create_dir_all(runtime).is_err() {
        return None;
    }
    if fs::read(&h).ok().as_deref() == Some(PCH_HPP.as_bytes()) {
        return Some(h);
    }
    let n = TMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = runtime.join(format!(".slamhdl_pch.h-{}-{n}", std::process::id()));
    if fs::write(&tmp, PCH_HPP).is_ok() && fs::rename(&tmp, &h).is_ok() {
        // a changed header makes any older .gch stale
        let _ = fs::remove_file(h.with_extension("h.gch"));
        return Some(h);
    }
    let _ = fs::remove_file(&tmp);
    None
}

/// Adds runtime objects compiled by a successful build to the runtime
/// cache (each through a temporary name and a rename, so readers only see
/// complete files).  Best effort.
fn harvest_runtime(obj_dir: &Path, runtime: &Path) {
    if fs::create_dir_all(runtime).is_err() {
        return;
    }
    for src in runtime_objects(obj_dir) {
        let Some(name) = src.file_name() else {
            continue;
        };
        let dst = runtime.join(name);
        if dst.exists() {
            continue;
        }
        let n = TMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = runtime.join(format!(
            ".{}-{}-{n}",
            name.to_string_lossy(),
            std::process::id()
        ));
        if fs::copy(&src, &tmp).is_ok() && fs::rename(&tmp, &dst).is_err() {
            let _ = fs::remove_file(&tmp);
        }
    }
}

struct RtlFile {
    name: String,
    bytes: Vec<u8>,
}

fn read_rtl(rtl_files: &[PathBuf]) -> Result<Vec<RtlFile>, CosimError> {
    if rtl_files.is_empty() {
        return Err(CosimError::Spec("no RTL files given".into()));
    }
    let mut out: Vec<RtlFile> = Vec::new();
    for p in rtl_files {
        let name = p
            .file_name()
            .and_then(|n| n.to_str())
            .filter(|n| {
                !n.is_empty()
                    && !n.starts_with('.')
                    && n.chars()
                        .all(|c| c.is_ascii_alphanumeric() || "_.-+".contains(c))
            })
            .ok_or_else(|| {
                CosimError::Spec(format!(
                    "RTL file name {} must be a plain file name ([A-Za-z0-9_.+-])",
                    p.display()
                ))
            })?
            .to_string();
        if out.iter().any(|f| f.name == name) {
            return Err(CosimError::Spec(format!(
                "two RTL files are named `{name}` (they are copied into one directory)"
            )));
        }
        let bytes = fs::read(p).map_err(|e| CosimError::io(p, e))?;
        out.push(RtlFile { name, bytes });
    }
    Ok(out)
}

fn cache_key(cpp: &str, mk: &str, rtl: &[RtlFile], version: &str, trace: bool) -> String {
    fn field(h: &mut Sha256, tag: &str, bytes: &[u8]) {
        h.update(tag.as_bytes());
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(bytes);
    }
    let mut h = Sha256::new();
    field(&mut h, "slamhdl-cosim build v1", b"");
    field(&mut h, "harness", cpp.as_bytes());
    field(&mut h, "makefile", mk.as_bytes());
    for f in rtl {
        field(&mut h, "rtl-name", f.name.as_bytes());
        field(&mut h, "rtl-bytes", &f.bytes);
    }
    field(&mut h, "verilator", version.as_bytes());
    field(&mut h, "cxx", cxx_version().as_bytes());
    field(&mut h, "flags", VERILATOR_FLAGS.join("\u{1f}").as_bytes());
    if trace {
        field(&mut h, "trace", TRACE_FLAG.as_bytes());
    }
    field(
        &mut h,
        "make-flags",
        MODEL_MAKE_FLAGS.join("\u{1f}").as_bytes(),
    );
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

fn is_complete(entry: &Path, exe_name: &str) -> bool {
    entry.join(COMPLETE_MARKER).is_file() && entry.join(exe_name).is_file()
}

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

fn io_ctx<T>(path: &Path, r: std::io::Result<T>) -> Result<T, CosimError> {
    r.map_err(|e| CosimError::io(path, e))
}

/// Builds (or finds in the cache) the harness executable for `harness`
/// and the Verilog `rtl_files`, and returns the path of the executable
/// (`<cache_root>/<key>/V<top>`).
pub fn build(
    harness: &Harness,
    rtl_files: &[PathBuf],
    cache_root: &Path,
) -> Result<PathBuf, CosimError> {
    build_with(harness, rtl_files, cache_root, false)
}

/// [`build`], with trace support (`--trace-fst`) when `trace`: the
/// harness's `--fst FILE` then writes a waveform. A traced build is cached
/// apart from the untraced one.
pub fn build_with(
    harness: &Harness,
    rtl_files: &[PathBuf],
    cache_root: &Path,
    trace: bool,
) -> Result<PathBuf, CosimError> {
    harness.validate()?;
    let top = harness.top().to_string();
    let exe_name = format!("V{top}");
    let cpp = crate::harness::harness_cpp(harness);
    let mk = makefile(&top, "rtl", HARNESS_CPP);
    let rtl = read_rtl(rtl_files)?;
    let version = verilator_version()?;
    let key = cache_key(&cpp, &mk, &rtl, &version, trace);
    // Absolute, so that the returned executable and the paths handed to
    // make do not depend on the current directory.
    let cache_root = &io_ctx(cache_root, std::path::absolute(cache_root))?;
    let entry = cache_root.join(&key);
    if is_complete(&entry, &exe_name) {
        return Ok(entry.join(exe_name));
    }

    let locks = cache_root.join(".locks");
    io_ctx(&locks, fs::create_dir_all(&locks))?;
    let lock_path = locks.join(format!("{key}.lock"));
    let lock = io_ctx(
        &lock_path,
        OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path),
    )?;
    io_ctx(&lock_path, lock.lock())?;
    let result = build_locked(
        harness, &top, &exe_name, &cpp, &mk, &rtl, &version, &key, cache_root, trace,
    );
    drop(lock);
    result
}

#[allow(clippy::too_many_arguments)]
fn build_locked(
    harness: &Harness,
    top: &str,
    exe_name: &str,
    cpp: &str,
    mk: &str,
    rtl: &[RtlFile],
    version: &str,
    key: &str,
    cache_root: &Path,
    trace: bool,
) -> Result<PathBuf, CosimError> {
    let entry = cache_root.join(key);
    // Someone else may have finished while we waited for the lock.
    if is_complete(&entry, exe_name) {
        return Ok(entry.join(exe_name));
    }
    // Leftovers of killed builders of this key (nobody else can be building
    // it: we hold its lock).
    if entry.exists() {
        io_ctx(&entry, fs::remove_dir_all(&entry))?;
    }
    if let Ok(rd) = fs::read_dir(cache_root) {
        let prefix = format!(".tmp-{key}-");
        for e in rd.flatten() {
            if e.file_name().to_string_lossy().starts_with(&prefix) {
                let _ = fs::remove_dir_all(e.path());
            }
        }
    }

    let n = TMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    // Tracked: removed on error, on drop and on SIGINT/SIGTERM, so an
    // interrupted build leaves nothing a later run could take for an entry.
    let tmp_dir = io_ctx(cache_root, slamhdl_io::scratch::TrackedDir::create(cache_root.join(format!(".tmp-{key}-{}-{n}", std::process::id()))))?;
    let tmp = tmp_dir.path().to_path_buf();
    let rtl_dir = tmp.join("rtl");
    io_ctx(&rtl_dir, fs::create_dir_all(&rtl_dir))?;
    let write = |p: PathBuf, bytes: &[u8]| io_ctx(&p, fs::write(&p, bytes));
    write(tmp.join(HARNESS_CPP), cpp.as_bytes())?;
    write(tmp.join(MAKEFILE), mk.as_bytes())?;
    let spec_json = serde_json::to_string_pretty(harness).unwrap_or_default();
    write(tmp.join("spec.json"), spec_json.as_bytes())?;
    for f in rtl {
        write(rtl_dir.join(&f.name), &f.bytes)?;
    }

    let obj_dir = tmp.join("obj_dir");
    io_ctx(&obj_dir, fs::create_dir_all(&obj_dir))?;
    let runtime = runtime_dir(cache_root, version, trace);
    // In a fresh cache the first builder compiles the runtime objects while
    // holding this lock; concurrent builders wait for them instead of
    // compiling them too.
    let runtime_lock = if runtime_objects(&runtime).is_empty() {
        let name = runtime
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let p = cache_root.join(".locks").join(format!("{name}.lock"));
        let f = io_ctx(
            &p,
            OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(&p),
        )?;
        io_ctx(&p, f.lock())?;
        if runtime_objects(&runtime).is_empty() {
            Some(f)
        } else {
            None
        }
    } else {
        None
    };

    let have_runtime = !runtime_objects(&runtime).is_empty();
    // The precompiled header of this runtime: its header is written once;
    // a build that finds no `.gch` makes it (from its own obj_dir, with the
    // model's flags) before compiling; a `.gch` the compiler finds invalid
    // is simply not used (it reads the header instead).
    let pch = ensure_pch_header(&runtime);
    let pch_mk = match &pch {
        Some(h) if !h.with_extension("h.gch").is_file() => {
            let p = tmp.join("pch.mk");
            write(p.clone(), pch_makefile(&h.to_string_lossy()).as_bytes())?;
            Some(p)
        }
        _ => None,
    };
    // A stream bench with AXI master ports links the DRAM model's library
    // (crate::memory), built by cargo if needed.
    let dram_lib = match harness {
        Harness::Stream(s) if !s.axi.is_empty() => Some(slamhdl_dram::library().map_err(|e| CosimError::ToolMissing {
            tool: "the slamhdl-dram library".into(),
            detail: e.to_string(),
        })?),
        _ => None,
    };

    let log_path = tmp.join("build.log");
    let log = io_ctx(&log_path, File::create(&log_path))?;
    let log2 = io_ctx(&log_path, log.try_clone())?;
    let rtl_arg: Vec<String> = rtl.iter().map(|f| format!("rtl/{}", f.name)).collect();
    let started = Instant::now();
    let spin = slamhdl_io::msg::spinner(format!("verilator: building V{top} (cached in {})", cache_root.display()));
    let status = slamhdl_io::scratch::status(Command::new("make")
        .arg("-C")
        .arg(&tmp)
        .arg("build")
        .arg(format!("RTL_FILES={}", rtl_arg.join(" ")))
        .arg(format!("VERILATOR={}", verilator_cmd()))
        .args(have_runtime.then(|| format!("RUNTIME_DIR={}", runtime.display())))
        .args(pch.as_ref().map(|h| format!("PCH={}", h.display())))
        .args(pch_mk.as_ref().map(|m| format!("PCH_MK={}", m.display())))
        .args(trace.then_some("TRACE=1"))
        .args(dram_lib.as_ref().map(|l| format!("DRAM_LIB={}", l.display())))
        .env_remove("MAKEFLAGS")
        .env_remove("MFLAGS")
        .env_remove("MAKELEVEL")
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(log2))
        .map_err(|e| CosimError::ToolMissing {
            tool: "make".into(),
            detail: e.to_string(),
        })?;
    spin.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();
    let built = obj_dir.join(exe_name);
    if !status.success() || !built.is_file() {
        let failed = cache_root.join(format!(".failed-{key}"));
        let _ = fs::remove_dir_all(&failed);
        let log = match tmp_dir.rename_to(&failed) {
            Ok(()) => failed.join("build.log"),
            Err(_) => log_path,
        };
        let tail = log_tail(&log, 40);
        return Err(CosimError::Build {
            top: top.to_string(),
            log,
            tail,
        });
    }
    harvest_runtime(&obj_dir, &runtime);
    drop(runtime_lock);
    // The objects are not needed any more (the Makefile's executable only
    // depends on the harness and the RTL); dropping them keeps entries small.
    if let Ok(rd) = fs::read_dir(&obj_dir) {
        for e in rd.flatten() {
            let p = e.path();
            if matches!(p.extension().and_then(|x| x.to_str()), Some("o" | "a")) {
                let _ = fs::remove_file(p);
            }
        }
    }
    let exe = tmp.join(exe_name);
    if fs::hard_link(&built, &exe).is_err() {
        io_ctx(&exe, fs::copy(&built, &exe).map(|_| ()))?;
    }
    let info = serde_json::json!({
        "key": key,
        "top": top,
        "verilator": version,
        "verilator_flags": VERILATOR_FLAGS,
        "model_make_flags": MODEL_MAKE_FLAGS,
        "precompiled_runtime": have_runtime,
        "build_seconds": (seconds * 1000.0).round() / 1000.0,
    });
    write(
        tmp.join("build.json"),
        serde_json::to_string_pretty(&info)
            .unwrap_or_default()
            .as_bytes(),
    )?;
    write(tmp.join(COMPLETE_MARKER), format!("{key}\n").as_bytes())?;

    match tmp_dir.rename_to(&entry) {
        Ok(()) => Ok(entry.join(exe_name)),
        Err(e) => {
            // Another builder (without our lock, e.g. an older cache user)
            // won the race: use theirs (our directory is removed on drop).
            if is_complete(&entry, exe_name) {
                Ok(entry.join(exe_name))
            } else {
                Err(CosimError::io(&entry, e))
            }
        }
    }
}

fn log_tail(path: &Path, lines: usize) -> String {
    let mut text = String::new();
    if let Ok(mut f) = File::open(path) {
        let mut bytes = Vec::new();
        let _ = f.read_to_end(&mut bytes);
        text = String::from_utf8_lossy(&bytes).into_owned();
    }
    tail_lines(&text, lines)
}

fn tail_lines(text: &str, lines: usize) -> String {
    let v: Vec<&str> = text.lines().collect();
    v[v.len().saturating_sub(lines)..].join("\n")
}

// ---------------------------------------------------------------------------
// Running

/// A stream-bench run of the Verilator harness: the vectors directory and
/// the bench's options (`trace` is the FST written when the run fails).
#[derive(Debug, Clone, PartialEq)]
pub struct StreamRun {
    pub vectors: PathBuf,
    pub bench: BenchOptions,
}

impl StreamRun {
    /// The default options ([`BenchOptions::default`]).
    pub fn new(vectors: impl Into<PathBuf>) -> Self {
        StreamRun { vectors: vectors.into(), bench: BenchOptions::default() }
    }

    pub fn run(&self, exe: &Path) -> Result<StreamOutcome, CosimError> {
        Ok(self.run_harness(exe, false)?.0)
    }

    /// Runs with `--capture` and reads back what the harness captured:
    /// every output stream's received beats (a counted stream's first N, a
    /// compared stream's up to and including the first mismatching one) and
    /// the status outputs' values when the run stopped.  The vectors
    /// directory may mix compared (`out_`) and counted (`count_`) streams;
    /// stale `got_` files are removed before the run.
    pub fn run_capture(
        &self,
        exe: &Path,
        spec: &TbSpec,
    ) -> Result<(StreamOutcome, Captured), CosimError> {
        Captured::remove_files(spec, &self.vectors)?;
        let (outcome, dram) = self.run_harness(exe, true)?;
        let mut captured = Captured::read_dir(spec, &self.vectors)?;
        captured.dram = dram;
        Ok((outcome, captured))
    }

    fn run_harness(&self, exe: &Path, capture: bool) -> Result<(StreamOutcome, Option<crate::memory::DramReport>), CosimError> {
        let o = &self.bench;
        o.validate()?;
        let has_dram = crate::memory::prepare_run(&self.vectors, o)?;
        let mut cmd = Command::new(exe);
        cmd.arg("--vectors")
            .arg(&self.vectors)
            .arg("--seed")
            .arg(o.seed.to_string())
            .arg("--idle")
            .arg(format!("{}", o.idle))
            .arg("--stall")
            .arg(format!("{}", o.stall))
            .arg("--max-cycles")
            .arg(o.max_cycles.to_string())
            .arg("--reset-cycles")
            .arg(o.reset_cycles.to_string());
        if let Some(f) = &o.trace {
            cmd.arg("--fst").arg(f);
        }
        if capture || o.capture {
            cmd.arg("--capture");
        }
        let (code, stdout, output) = run_harness(exe, cmd)?;
        let Some(r) = parse_stream_result(&stdout) else {
            return Err(abnormal(exe, code, &output));
        };
        if (code == Some(0)) != r.outcome.is_pass() || !matches!(code, Some(0) | Some(1)) {
            return Err(abnormal(exe, code, &output));
        }
        if has_dram {
            let (outcome, report) = crate::memory::finish_run(&self.vectors, r.outcome, o.seed)?;
            return Ok((outcome, Some(report)));
        }
        Ok((r.outcome, None))
    }
}

/// All options of a cycle-bench run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CycleRun {
    pub vectors: PathBuf,
    pub fst: Option<PathBuf>,
    pub reset_cycles: u64,
}

impl CycleRun {
    /// No FST, 2 reset cycles.
    pub fn new(vectors: impl Into<PathBuf>) -> Self {
        CycleRun {
            vectors: vectors.into(),
            fst: None,
            reset_cycles: 2,
        }
    }

    pub fn run(&self, exe: &Path) -> Result<CycleOutcome, CosimError> {
        let mut cmd = Command::new(exe);
        cmd.arg("--vectors")
            .arg(&self.vectors)
            .arg("--reset-cycles")
            .arg(self.reset_cycles.to_string());
        if let Some(f) = &self.fst {
            cmd.arg("--fst").arg(f);
        }
        let (code, stdout, output) = run_harness(exe, cmd)?;
        let Some(ResultLine { outcome, .. }) = parse_cycle_result(&stdout) else {
            return Err(abnormal(exe, code, &output));
        };
        if (code == Some(0)) != outcome.is_pass() || !matches!(code, Some(0) | Some(1)) {
            return Err(abnormal(exe, code, &output));
        }
        Ok(outcome)
    }
}

/// Runs a stream harness built by [`build`] (reset held for 2 cycles).
pub fn run_stream(
    exe: &Path,
    vectors_dir: &Path,
    seed: u64,
    idle: f64,
    stall: f64,
    fst: Option<&Path>,
    max_cycles: u64,
) -> Result<StreamOutcome, CosimError> {
    let bench = BenchOptions { max_cycles, trace: fst.map(Path::to_path_buf), ..BenchOptions::schedule(seed, idle, stall) };
    StreamRun { vectors: vectors_dir.to_path_buf(), bench }.run(exe)
}

/// Runs a stream harness built by [`build`] in capture mode (reset held for
/// 2 cycles, no FST): for the output streams with a `count_` file instead
/// of an `out_` file (see [`crate::vectors::CaptureVectors`]) the first N
/// beats are captured instead of compared, and the outcome comes with what
/// was captured (see [`StreamRun::run_capture`]).  The run ends as a
/// compare run does: PASS once every counted beat arrived, every input beat
/// was accepted and 64 more cycles brought no extra beat; `TIMEOUT` when
/// fewer beats arrive, `MISMATCH ... field=extra` when more do.
pub fn run_stream_capture(
    exe: &Path,
    spec: &TbSpec,
    vectors_dir: &Path,
    seed: u64,
    idle: f64,
    stall: f64,
    max_cycles: u64,
) -> Result<(StreamOutcome, Captured), CosimError> {
    let bench = BenchOptions { max_cycles, ..BenchOptions::schedule(seed, idle, stall) };
    StreamRun { vectors: vectors_dir.to_path_buf(), bench }.run_capture(exe, spec)
}

/// What a capture run received.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Captured {
    /// `beats[j]`: the beats captured on `spec.out_streams[j]`, in order
    /// (`sideband` empty).
    pub beats: Vec<Vec<Beat>>,
    /// `status[k]`: the value of `spec.status[k]` when the run stopped.
    pub status: Vec<Word>,
    /// `(step, value)` of every `sample` step of the control script, in
    /// order ([`crate::control`]).
    pub control: Vec<(usize, Word)>,
    /// The DRAM model's report, for a spec with AXI master ports.
    pub dram: Option<crate::memory::DramReport>,
}

impl Captured {
    /// Reads the `got_` files of every output stream and `got_status.txt`.
    pub fn read_dir(spec: &TbSpec, dir: &Path) -> Result<Self, CosimError> {
        let mut c = Captured::default();
        for port in &spec.out_streams {
            c.beats
                .push(read_out_stream(&dir.join(got_stream_file(&port.prefix)), port)?);
        }
        c.status = read_status(&dir.join(GOT_STATUS_FILE), &spec.status)?;
        let control = dir.join(crate::control::GOT_CONTROL_FILE);
        if control.exists() {
            let text = fs::read_to_string(&control).map_err(|e| CosimError::io(&control, e))?;
            c.control = crate::control::parse_got_control(&control, &text)?;
        }
        Ok(c)
    }

    /// Writes the `got_` files and `got_status.txt` into `dir` (created if
    /// missing), byte for byte as the harness writes them, e.g. for a
    /// capture of the DSL simulator.
    pub fn write_dir(&self, spec: &TbSpec, dir: &Path) -> Result<(), CosimError> {
        if self.beats.len() != spec.out_streams.len() {
            return Err(CosimError::Vector {
                path: dir.to_path_buf(),
                line: 0,
                msg: format!(
                    "{} captured beat lists for {} output streams",
                    self.beats.len(),
                    spec.out_streams.len()
                ),
            });
        }
        fs::create_dir_all(dir).map_err(|e| CosimError::io(dir, e))?;
        for (port, beats) in spec.out_streams.iter().zip(&self.beats) {
            write_got_stream(&dir.join(got_stream_file(&port.prefix)), port, beats)?;
        }
        write_got_status(&dir.join(GOT_STATUS_FILE), &spec.status, &self.status)
    }

    fn remove_files(spec: &TbSpec, dir: &Path) -> Result<(), CosimError> {
        let names = spec
            .out_streams
            .iter()
            .map(|p| got_stream_file(&p.prefix))
            .chain([GOT_STATUS_FILE.to_string(), crate::control::GOT_CONTROL_FILE.to_string()]);
        for name in names {
            let p = dir.join(name);
            match fs::remove_file(&p) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(CosimError::io(&p, e)),
            }
        }
        Ok(())
    }
}

/// Runs a cycle harness built by [`build`] (reset held for 2 cycles).
pub fn run_cycle(
    exe: &Path,
    vectors_dir: &Path,
    fst: Option<&Path>,
) -> Result<CycleOutcome, CosimError> {
    CycleRun {
        vectors: vectors_dir.to_path_buf(),
        fst: fst.map(Path::to_path_buf),
        reset_cycles: 2,
    }
    .run(exe)
}

/// Exit code, stdout, and a tail of stderr + stdout for error messages.
fn run_harness(exe: &Path, mut cmd: Command) -> Result<(Option<i32>, String, String), CosimError> {
    let name = exe.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let spin = slamhdl_io::msg::spinner(format!("verilator: running {name}"));
    let out = slamhdl_io::scratch::output(&mut cmd).map_err(|e| CosimError::io(exe, e))?;
    spin.finish_and_clear();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let output = format!(
        "--- stderr ---\n{}\n--- stdout ---\n{}",
        tail_lines(&stderr, 20),
        tail_lines(&stdout, 20)
    );
    Ok((out.status.code(), stdout, output))
}

fn abnormal(exe: &Path, code: Option<i32>, output: &str) -> CosimError {
    CosimError::Run {
        exe: exe.to_path_buf(),
        status: code.map_or("killed by a signal".into(), |c| format!("exit code {c}")),
        output: output.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cache_root_is_under_target() {
        if std::env::var_os(CACHE_ENV).is_none() {
            assert!(test_cache_root().ends_with("verilator-cache"));
            assert!(default_cache_root().ends_with("slamhdl/verilator"));
        }
    }
}
